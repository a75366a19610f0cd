"""The sections of the paper study: typed results, the published columns only for the paper's vehicle,
the mode count from the vehicle's study, and "not applicable" instead of exceptions."""

import dataclasses
import json

import numpy as np
import pytest

import flexlv
from flexlv import FlexlvError
from flexlv.published import paper_table1
from flexlv.studies import paper


@pytest.fixture(scope="module")
def paper_models():
    return paper.models(flexlv.paper_vehicle())


def test_table1_beside_the_published_one(paper_models):
    t = paper.frequency_table(flexlv.paper_vehicle(), paper_models)
    pub = paper_table1()  # the paper's printed Table 1: independent of flexlv
    assert t.is_paper_vehicle and t.n_modes == 30 and t.n_published == 30 and t.n_rigid == 3
    headers, rows = t.table()
    assert headers[:4] == ["mode", "fem flexlv (Hz)", "fem published (Hz)", "fem flexlv/published - 1"]
    for m in ("fem", "free-interface", "double-compatible"):
        k = headers.index(f"{m} flexlv/published - 1")
        diffs = np.array([r[k] for r in rows[3:]])
        assert np.abs(diffs).max() < 1e-9, m  # issue 12: density 2710 exactly; observed ~3e-10
        assert rows[10][k - 1] == float(pub.natural_freq[m][10])
    assert all(np.isnan(r[3]) for r in rows[:3])  # rigid: printed 0, no relative difference
    err = {r[0]: r for r in t.error_rows()}
    assert err["double-compatible"][5] < 1e-9 and err["fixed-interface"][5] > 1e-3  # the published CB column
    d = json.loads(json.dumps(t.to_json()))
    assert d["paper_vehicle"] and len(d["published_hz"]["fem"]) == 30 and d["errors"][0]["max_rel_error"] is None


def test_other_vehicles_get_no_published_columns_and_no_scan():
    v = flexlv.example_vehicle("five_part")  # the paper's parts plus two pods: close, but not the paper's
    t = paper.frequency_table(v)
    assert not t.is_paper_vehicle and t.published is None and t.n_published == 0
    _, rows = t.table()
    assert all(np.isnan(r[2]) for r in rows)
    scan = paper.cb_scan(v, t)
    assert isinstance(scan, paper.NotApplicable) and "paper's vehicle" in scan.reason
    assert scan.to_json() == {"section": "cb_scan", "applicable": False, "reason": scan.reason}
    assert scan.figures() == {}


def test_mode_count_comes_from_the_study_and_is_capped_by_the_smallest_model():
    v = flexlv.example_vehicle("two_part")
    ms = paper.models(v)
    smallest = min(m.n_dofs for m in ms.models.values())  # 29: the free-interface model
    assert paper.table_modes(v, ms) == (20, None)  # its [study] n_modes
    unset = dataclasses.replace(v, study=dataclasses.replace(v.study, n_modes=None))
    assert paper.table_modes(unset, ms) == (min(30, smallest), None)
    many = dataclasses.replace(v, study=dataclasses.replace(v.study, n_modes=500))
    n, note = paper.table_modes(many, ms)
    assert n == smallest and "500" in note and str(smallest) in note
    t = paper.frequency_table(many, ms)
    assert t.n_modes == smallest and t.note == note


def test_sections_of_a_small_vehicle_are_typed_and_serialisable():
    v = flexlv.example_vehicle("single_beam")
    st = paper.paper_study(v, hinf=True, dt_s=0.05, n_freq=100)
    assert isinstance(st, paper.PaperStudy)
    types = {"models": paper.ModelSizes, "table1": paper.FrequencyTable, "convergence": paper.ConvergenceResult,
             "cb_scan": paper.NotApplicable, "frf": paper.FrfComparison, "trajectory": paper.TrajectoryResult,
             "flight": paper.FlightResult}
    for k, cls in types.items():
        assert isinstance(getattr(st, k), cls), k
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(getattr(st, k), "note", 1)
    d = json.loads(json.dumps(st.to_json()))
    assert set(d) == set(paper.PaperStudy.SECTIONS) | {"vehicle", "timings_s"}
    # the H-infinity norms were asked for: a finite relative norm per reduced model and output
    assert all(e["hinf_rel"] > 0 for o in d["frf"]["errors"].values() for e in o)
    assert d["frf"]["band_hz"] == [0.5, 200.0] and d["frf"]["damping"] == 0.02  # the generic defaults
    assert d["flight"]["damping"] == 0.01
    # trajectory table: the pitch program's breakpoints and the end
    assert [r[0] for r in d["trajectory"]["rows"]] == [0.0, 5.0, 60.0, 100.0]
    assert st.trajectory.csv_stem == "trajectory_100s"


def test_unknown_solver_is_refused_with_the_names():
    with pytest.raises(FlexlvError, match="solver must be one of 'modal', 'python-control'"):
        paper.paper_study(flexlv.example_vehicle("single_beam"), solver="rk4")
