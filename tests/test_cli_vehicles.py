"""Every study command on vehicles that are not the paper's (issue 12, item 6).

``reproduce``, ``response``, ``bode``, ``margins`` and ``attitude`` run on the four example vehicles (a single
beam, a two-part vehicle without a ``nose`` station, five parts with mixed joints, a stepped core with tanks and
lumped masses; ``reproduce`` on the first and third here, the other two's reports in
tests/test_any_vehicle.py) and exit 0, and what they print and write is named by each vehicle's own stations.  The
independent check is the vehicle file itself: the expected signal names are derived here from its stations and
its ``[study]`` table (``Vehicle.study_settings()``), and a station the vehicle does not have (the paper's
``nose`` on the two-part vehicle) must appear nowhere.
"""

import functools
import json

import pytest

import flexlv
from flexlv.cli import STEPS_PER_PERIOD, main
from flexlv.vehicle import example_vehicle, example_vehicle_file

VEHICLES = ("single_beam", "two_part", "five_part", "stepped_tanks")

def _param(name, *marks):
    return pytest.param(name, marks=marks, id=name)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def vfile(name) -> str:
    return str(example_vehicle_file(name))


def station_names(name) -> set[str]:
    return {s.name for s in example_vehicle(name).all_stations()}


def assert_own_stations(name, signals) -> None:
    """Every ``<quantity>_<station>`` signal reads one of the vehicle's own stations (or the whole vehicle)."""
    own = station_names(name) | {"vehicle"}
    for s in signals:
        assert s.partition("_")[2] in own, (name, s, sorted(own))


def assert_no_foreign_station(name, text: str) -> None:
    """A paper station the vehicle does not have appears nowhere (the two-part vehicle has no nose)."""
    if "nose" not in station_names(name):
        assert "w_nose" not in text and "u_nose" not in text


@pytest.fixture(autouse=True)
def one_robustness_case(monkeypatch):
    """One robustness case instead of 27 (the full box is tests/test_cli.py's attitude test)."""
    import flexlv.studies.attitude as amod
    monkeypatch.setattr(amod, "robustness_sweep", functools.partial(
        amod.robustness_sweep, freq_scales=(1.0,), dampings=(0.005,), effectiveness=(1.0,)))


def coarse_dt(name) -> float:
    """The coarsest --dt the response command accepts: 1/STEPS_PER_PERIOD of the FEM's first elastic period."""
    fem = flexlv.fem_model(example_vehicle(name))
    f1 = float(fem.frequencies(fem.n_rigid + 1)[-1])
    return float(f"{0.99 / (STEPS_PER_PERIOD * f1):.3g}")


# two_part and stepped_tanks: their reports are rendered by tests/test_any_vehicle.py
# (test_reproduce_writes_a_report_for_the_vehicle: the vehicle's own outputs, no w_nose) and their studies run there;
# running the whole command on them here too cost 15 s of the suite's budget for no further check.
@pytest.mark.parametrize("name", [_param("single_beam"), _param("five_part")])
def test_reproduce(name, tmp_path, capsys):
    out = tmp_path / "rep"
    code, stdout, err = run(capsys, "reproduce", "--no-hinf", "--vehicle", vfile(name), "--out", str(out))
    assert code == 0, err
    report = (out / "report.md").read_text()
    assert example_vehicle(name).name in report or example_vehicle(name).name in stdout
    assert_no_foreign_station(name, report)


@pytest.mark.parametrize("name,methods", [
    pytest.param("single_beam", "all", id="single_beam-all"),
    pytest.param("single_beam", "fem,free-interface,double-compatible", id="single_beam-no-fixed-interface"),
    pytest.param("two_part", "all", id="two_part"),
    pytest.param("five_part", "all", id="five_part"),
    pytest.param("stepped_tanks", "all", id="stepped_tanks"),
])
def test_response(name, methods, tmp_path, capsys):
    out = tmp_path / "resp"
    code, stdout, err = run(capsys, "response", "--vehicle", vfile(name), "--methods", methods,
                            "--dt", str(coarse_dt(name)), "--csv-dt", "1", "--out", str(out), "--format", "json")
    assert code == 0, err
    data = json.loads(stdout)
    study = example_vehicle(name).study_settings()
    assert data["damping"] == study.flight_damping
    assert {s["output"] for s in data["summary"]} == set(study.flight_outputs)
    assert_own_stations(name, study.flight_outputs)
    header = (out / "response.csv").read_text().splitlines()[0]
    assert header.split(",")[1:] == [f"{m}:{o}_m" for m in {s["method"]: 0 for s in data["summary"]}
                                     for o in study.flight_outputs]
    assert_no_foreign_station(name, stdout + header)


@pytest.mark.parametrize("name,methods", [
    pytest.param("single_beam", "all", id="single_beam-all"),
    pytest.param("single_beam", "fem,free-interface,double-compatible", id="single_beam-no-fixed-interface"),
    pytest.param("two_part", "all", id="two_part"),
    pytest.param("five_part", "all", id="five_part"),
    pytest.param("stepped_tanks", "all", id="stepped_tanks"),
])
def test_bode(name, methods, tmp_path, capsys):
    png = tmp_path / "bode.png"
    code, stdout, err = run(capsys, "bode", "--no-hinf", "--vehicle", vfile(name), "--methods", methods,
                            "--n-freq", "200", "--out", str(png), "--format", "json")
    assert code == 0, err
    data = json.loads(stdout)
    study = example_vehicle(name).study_settings()
    assert (data["input"], data["output"], data["damping"]) == (study.frf_input, study.frf_outputs[0],
                                                                study.frf_damping)
    assert data["band_hz"] == list(study.frf_band_hz)
    assert_own_stations(name, [data["output"]])
    expected = [m for m in ("fem", "free-interface", "fixed-interface", "double-compatible")
                if methods == "all" or m in methods.split(",")]
    assert [e["method"] for e in data["errors"]] == expected[1:]
    assert all(e["peak_normalised_error"] >= 0 for e in data["errors"])
    csv = png.with_suffix(".csv").read_text().splitlines()
    assert len(csv) == 201 and csv[0].split(",")[1::2] == [f"{m}_magnitude" for m in expected]
    assert_no_foreign_station(name, stdout)


@pytest.mark.parametrize("name", VEHICLES)
def test_margins(name, capsys):
    code, stdout, err = run(capsys, "margins", "--vehicle", vfile(name), "--format", "json")
    assert code in (0, 1), err
    data = json.loads(stdout)
    assert data["closed_loop_stable"] is True
    if code == 1:  # a missed target: the output says which
        missed = [m["label"] for m in data["modes"] if not m["meets_target"]]
        assert not data["targets_met"] and missed, data
    else:
        assert data["targets_met"] is True
    assert_no_foreign_station(name, stdout)


@pytest.mark.parametrize("name", [_param("single_beam"), _param("two_part"),
                                  _param("five_part"), _param("stepped_tanks")])
def test_attitude(name, tmp_path, capsys):
    out = tmp_path / "att"
    code, stdout, err = run(capsys, "attitude", "--vehicle", vfile(name), "--dt", "0.005", "--out", str(out),
                            "--format", "json")
    assert code == 0, err
    data = json.loads(stdout)
    assert data["robustness"]["cases"] == 1
    assert_own_stations(name, data["flight"]["peak_deflection_mm"])
    assert_own_stations(name, data["flight"]["paper_program_peak_deflection_mm"])
    assert_no_foreign_station(name, stdout)
    assert (out / "attitude.json").exists()


def test_a_station_the_vehicle_lacks_is_one_line_naming_its_own(tmp_path, capsys):
    code, _, err = run(capsys, "bode", "--vehicle", vfile("two_part"), "--output", "w_nose", "--methods", "fem",
                       "--no-hinf", "--out", str(tmp_path / "b.png"))
    assert code == 2 and err.count("\n") == 1 and "unknown station 'nose'" in err
    assert "aft, interstage, stage2_top, cg" in err  # the vehicle's own stations, from its file
    code, _, err = run(capsys, "bode", "--vehicle", vfile("two_part"), "--fmin", "160", "--methods", "fem",
                       "--no-hinf", "--out", str(tmp_path / "b.png"))
    assert code == 2 and "fmax (150 Hz)" in err and "frf_band_hz" in err  # the band's end from its [study]
