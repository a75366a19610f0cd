"""Every study runs on any valid vehicle, with outputs named by the vehicle's own stations (issue 12 item 6).

The four example vehicles and the paper's run the whole paper study (coarse grids), the flight response,
the FRF comparison and the attitude study; two of them are written as a report folder.
"""

import json

import control
import numpy as np
import pytest

import flexlv
from flexlv.frf import compare_frequency_responses, frequency_grid
from flexlv.studies.paper import NotApplicable, paper_study

NAMES = ["single_beam", "two_part", "five_part", "stepped_tanks", "paper"]


def _vehicle(name):
    return flexlv.paper_vehicle() if name == "paper" else flexlv.example_vehicle(name)


@pytest.fixture(scope="module")
def studies():
    """One coarse paper study per vehicle (flight dt 20 ms, 200 frequencies), shared by the tests below."""
    return {n: paper_study(_vehicle(n), hinf=False, dt_s=0.02, n_freq=200) for n in NAMES}


def _station_names(vehicle):
    return {s.name for s in vehicle.all_stations()}


def _signal_station(name):
    return None if name in ("wbar_vehicle", "ubar_vehicle") else name.partition("_")[2]


@pytest.mark.parametrize("name", NAMES)
def test_paper_study_runs_with_the_vehicles_own_names(studies, name):
    vehicle = _vehicle(name)
    s = vehicle.study_settings()
    st = studies[name]
    text = json.dumps(st.to_json())  # plain data all the way down
    assert json.loads(text)["vehicle"] == vehicle.name
    stations = _station_names(vehicle)
    # the flight response and the FRFs read exactly the study's outputs, at stations the vehicle has
    for r in st.flight.responses.values():
        assert tuple(r.output_labels) == tuple(s.flight_outputs)
    assert st.frf.outputs == tuple(s.frf_outputs) and st.frf.input == s.frf_input
    for o in list(s.flight_outputs) + list(s.frf_outputs):
        assert _signal_station(o) in stations | {None}, o
    if "nose" not in stations:
        assert "w_nose" not in text and "u_nose" not in text
    figs = st.figures()
    assert {f"fig4_bode_{s.frf_input}_{o}" for o in s.frf_outputs} <= set(figs)
    assert {"fig3_frequency_ratio", "fig7_pitch", "fig9_gamma_delta", "fig11_distances", "fig10_deflection",
            "stations", "convergence"} <= set(figs)
    import matplotlib.pyplot as plt
    plt.close("all")
    # Table 1's mode count: the study's n_modes (every example and the paper give one)
    assert st.table1.n_modes == s.n_modes
    # the published columns and the Craig-Bampton scan belong to the paper's vehicle only
    assert st.table1.is_paper_vehicle == (name == "paper")
    assert isinstance(st.cb_scan, NotApplicable) == (name != "paper")
    # the zoom window: the study's, else the last 10 % of the flight
    t_end = float(vehicle.pitch_program.times_s[-1])
    assert st.flight.zoom_window_s == (tuple(s.zoom_window_s) if s.zoom_window_s else (0.9 * t_end, t_end))


def test_names_come_from_each_vehicles_study(studies):
    # stepped_tanks' [study] names three FRF outputs; two_part has no nose: the highest station of its main
    # part is the default
    assert studies["stepped_tanks"].frf.outputs == ("w_cg", "w_fairing_top", "w_interstage")
    assert studies["two_part"].frf.outputs == ("w_cg", "w_interstage")
    assert studies["two_part"].frf.band_hz == (0.5, 150.0)
    assert studies["paper"].flight.zoom_window_s == (120.0, 130.0)
    # fixed-interface needs a part held by an interface: on the single beam it is reported, not raised
    # (it may become applicable when cms handles a part with no interface)
    sb = studies["single_beam"]
    if "fixed-interface" not in sb.models.models:
        assert "fixed-interface" in sb.models.not_applicable and "fixed-interface" in sb.convergence.not_applicable


@pytest.mark.parametrize("name", NAMES)
def test_flight_response_is_mass_orthogonal_on_every_vehicle(studies, name):
    # Eq. (27): the elastic field has no mass-weighted mean translation, to round-off (observed <= 3.1e-15 relative: fixed-interface on the paper vehicle; 1e-16 for the others)
    for m, r in studies[name].flight.responses.items():
        w = np.vstack([r.outputs[o] for o in r.output_labels if o.startswith("w_")])
        assert np.abs(w).max() > 1e-6, m  # a real deflection (m)
        assert np.abs(r.outputs["wbar_vehicle"]).max() < 2e-14 * np.abs(w).max(), m


def test_frf_solvers_agree_on_an_example_vehicle():
    # second route: python-control's frequency_response on the state-space plant vs modal superposition
    v = flexlv.example_vehicle("two_part")
    models = {m: flexlv.build_model(v, m) for m in ("fem", "double-compatible")}
    omega = frequency_grid(0.5, 150.0, 150)
    a, ea = compare_frequency_responses(models, "delta", "w_stage2_top", omega, hinf=False, solver="modal")
    b, eb = compare_frequency_responses(models, "delta", "w_stage2_top", omega, hinf=False, solver="python-control")
    for m in models:
        Ha, Hb = np.asarray(a[m].complex).ravel(), np.asarray(b[m].complex).ravel()
        assert np.abs(Ha - Hb).max() < 5e-14 * np.abs(Hb).max()  # observed 5.5e-15
    assert ea[0].peak_normalised_error == pytest.approx(eb[0].peak_normalised_error, rel=1e-8)  # observed 1e-9
    assert isinstance(a["fem"], control.FrequencyResponseData)


@pytest.mark.parametrize("name", ["single_beam", "two_part", "five_part", "stepped_tanks"])
def test_attitude_study_on_every_example(name):
    v = flexlv.example_vehicle(name)
    model = flexlv.build_model(v, "double-compatible")
    a = flexlv.attitude_study(model, robustness=False, dt_s=5e-3)
    d = a.flight.deflections
    assert tuple(d.output_labels) == tuple(v.study_settings().flight_outputs)
    assert np.all(np.isfinite(d.outputs))
    json.dumps(a.to_json(), default=lambda x: None)


@pytest.mark.parametrize("name", ["two_part", "stepped_tanks"])
def test_reproduce_writes_a_report_for_the_vehicle(studies, name, tmp_path, monkeypatch):
    import flexlv.studies.paper as paper
    from flexlv.report import reproduce
    # the study is the coarse one above: this checks the rendering and the folder on this vehicle
    monkeypatch.setattr(paper, "paper_study", lambda vehicle, hinf=True, progress=None: studies[name])
    path = reproduce(_vehicle(name), tmp_path / "rep", hinf=False)
    md = (tmp_path / "rep" / "report.md").read_text()
    assert path.is_file() and "Not applicable" in md  # the Craig-Bampton scan
    v = _vehicle(name)
    for o in v.study_settings().flight_outputs:
        assert o in md
    assert "w_nose" not in md
    assert (tmp_path / "rep" / f"fig4_bode_delta_{v.study_settings().frf_outputs[1]}.png").is_file()


def test_a_vehicle_without_engines_reports_what_cannot_apply(tmp_path):
    beam = flexlv.Vehicle("bare beam", (flexlv.Part("beam", 10.0, 10, 70e9, 0.01, 1e-5, 2700.0),))
    st = paper_study(beam, hinf=False)
    for k in ("frf", "trajectory", "flight"):
        assert isinstance(getattr(st, k), NotApplicable) and "no engines" in getattr(st, k).reason
    assert st.table1.n_modes == min(30, min(m.n_dofs for m in st.models.models.values()))
    from flexlv.report import reproduce
    reproduce(beam, tmp_path / "rep", hinf=False)
    md = (tmp_path / "rep" / "report.md").read_text()
    assert md.count("Not applicable: ") >= 4  # scan, FRF, trajectory, flight
    with pytest.raises(flexlv.FlexlvError, match="no engines"):
        flexlv.flight_response(st.models.models["fem"])
