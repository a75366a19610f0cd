"""Tests written to kill surviving mutants of ``flexlv.flight.responses`` (issue 16, docs/mutation.md).

The results' ``to_json``, the jettison mapping and the small helpers; the figures' and ``frozen_pitch_plants``'
survivors are in ``tests/test_mutation_kills_flight_responses_plots.py``.

Every result here is built by hand (the dataclasses from chosen values, tiny fake frozen-model sets), so the
checks are against the documented attributes and closed forms, and the file runs in well under a second.
"""

from __future__ import annotations

import dataclasses
import json
import math
from types import SimpleNamespace

import control
import numpy as np
import pytest

from flexlv.errors import FlexlvError
from flexlv.flight.responses import (
    InterpolationErrorStudy,
    JettisonMapping,
    TimeVaryingClosedLoop,
    TimeVaryingFlightResponse,
    _carry_state,
    _cut,
    _f,
    _tracked_shapes,
    map_modal_state,
)


def _strict(d):
    """The JSON round trip with NaN/inf refused (plain JSON types only)."""
    return json.loads(json.dumps(d, allow_nan=False))


# ------------------------------------------------------------------ _f and JettisonMapping
def test_f_maps_non_finite_to_none():
    assert _f(2) == 2.0 and isinstance(_f(2), float)
    assert _f(np.float64(-0.5)) == -0.5
    assert _f(np.nan) is None and _f(np.inf) is None


def test_jettison_mapping_json_keys_and_values():
    j = _strict(JettisonMapping(np.float64(101.77), np.int64(20), np.int64(18), 3.5e-4, 0.25).to_json())
    assert j == {"time_s": 101.77, "n_modes_before": 20, "n_modes_after": 18, "residual_fraction": 3.5e-4,
                     "residual_fraction_velocity": 0.25}
    j = _strict(JettisonMapping(1.0, 1, 1, np.nan, np.inf).to_json())
    assert j["residual_fraction"] is None and j["residual_fraction_velocity"] is None


# ------------------------------------------------------------------ map_modal_state (closed form)
# post DoFs a, b, c with M = I; rigid mode [1, 1, 1]; elastic post mode (1, -1, 0).  Pre modes on a, b, c, d:
# p1 = (1, -1, 0, 5), p2 = (0, 0, 1, 7).  w = s p1 + t p2 on (a, b, c) = (s, -s, t):
# eta_post = s; w_el = (s - t/3, -s - t/3, 2t/3); residual r = (-t/3, -t/3, 2t/3);
# |r|_M / |w_el|_M = sqrt(2t^2/3) / sqrt(2s^2 + 2t^2/3) = 1/2 for s = t.
_PRE = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [5.0, 7.0]])
_PHI = np.array([[1.0], [-1.0], [0.0]])
_RIGID = np.ones((3, 1))


def test_map_modal_state_closed_form_residuals():
    s = t = 0.1  # |w_el|_M = 0.163 < 1: the residual is relative to it, not to max(norm, 1)
    eta, etadot, res = map_modal_state(_PRE, ["a", "b", "c", "d"], _PHI, ["a", "b", "c"], np.eye(3), _RIGID,
                                       np.array([s, t]), np.zeros(2))
    assert np.allclose(eta, [s], rtol=0, atol=1e-15) and np.allclose(etadot, [0.0], atol=0)
    assert abs(res[0] - 0.5) < 1e-12, res  # closed form 1/2 (observed exact to 1e-16)
    assert res[1] == 0.0  # a zero field has nothing unrepresented (no 0/0)
    # an integer state is the same state
    e2, _, r2 = map_modal_state(_PRE, ["a", "b", "c", "d"], _PHI, ["a", "b", "c"], np.eye(3), _RIGID,
                                [1, 1], [0, 0])
    assert np.allclose(e2, [1.0], rtol=0, atol=1e-15) and abs(r2[0] - 0.5) < 1e-12


def test_map_modal_state_missing_dof_named():
    with pytest.raises(FlexlvError, match="'x'.*no counterpart"):
        map_modal_state(_PRE, ["a", "b", "c", "d"], _PHI, ["a", "x", "c"], np.eye(3), _RIGID,
                        np.ones(2), np.ones(2))


# ------------------------------------------------------------------ _tracked_shapes / _carry_state on fakes
def _fake_fm(frames, labels):
    """A FlightModels stand-in: frames = [(shapes, n_rigid, recovery, dof_labels, index, signs, freq)]."""
    return SimpleNamespace(
        n_times=len(frames), labels=labels,
        bases=[SimpleNamespace(shapes=f[0], n_rigid=f[1]) for f in frames],
        models=[SimpleNamespace(recovery=f[2], parts=SimpleNamespace(dof_labels=(lambda d=f[3]: list(d)), M=np.eye(len(f[3]))))
                for f in frames],
        tracking=SimpleNamespace(complete_tracks=lambda: np.arange(len(labels)),
                                 index=np.array([f[4] for f in frames]), signs=np.array([f[5] for f in frames])),
        freq_rad=np.array([f[6] for f in frames]))


def _pre_fm():
    # 4 DoFs a..d, reduced = physical (recovery I); rigid [1,1,1,1], elastic (1, 0, 0, 5), sign -1
    shapes = np.array([[1.0, 1.0], [1.0, 0.0], [1.0, 0.0], [1.0, 5.0]])
    return _fake_fm([(shapes, 1, np.eye(4), "abcd", [0], [-1.0], [2.0])], ["p1"])


def _post_fm():
    # 3 DoFs a..c; rigid [1,1,1]; elastic q1 = (1,-1,0)/sqrt2, q2 = (1,1,-2)/sqrt6 (M-orthonormal, M = I);
    # frozen time 1 differs in everything (rigid direction, recovery, DoF order): only time 0 may be used
    s0 = np.column_stack([np.ones(3), [1, -1, 0] / np.sqrt(2), [1, 1, -2] / np.sqrt(6)])
    s1 = np.column_stack([[1.0, 0.0, 0.0], [0, 1, -1] / np.sqrt(2), [2, -1, -1] / np.sqrt(6)])
    return _fake_fm([(s0, 1, np.eye(3), "abc", [0, 1], [1.0, 1.0], [3.0, 4.0]),
                     (s1, 1, np.diag([1.0, 2.0, 3.0]), "cba", [0, 1], [1.0, 1.0], [3.5, 4.5])], ["q1", "q2"])


def test_tracked_shapes_signs_and_rigid_first():
    Phi, labels = _tracked_shapes(_pre_fm(), 0, 1)
    assert labels == ("p1",) and np.array_equal(Phi[:, 0], [-1.0, 0.0, 0.0, -5.0])  # sign -1 applied
    Phi_r, _ = _tracked_shapes(_pre_fm(), 0, 1, rigid=True)
    assert Phi_r.shape == (4, 2) and np.array_equal(Phi_r, [[1, -1], [1, 0], [1, 0], [1, -5]])


def test_carry_state_closed_form():
    """Zero displacement, velocity 0.3 along pre mode p1 (sign -1): on (a, b, c) w' = -0.3 (1, 0, 0).

    Its elastic part -0.3 (2/3, -1/3, -1/3) projects on q1 = (1, -1, 0)/sqrt2 as -0.3/sqrt2; one post mode
    leaves 0.3 (1/6, 1/6, -1/3), M-norm ratio sqrt((1/6)/(2/3)) = 1/2; the zero displacement leaves nothing.
    """
    prev = (_pre_fm(), np.array([0.0, 0.3]), ["omega_eta_p1", "etadot_p1"], 1)
    x0, m = _carry_state(prev, _post_fm(), ["omega_eta_q1", "etadot_q1"], 1, np.float64(42.0))
    assert np.allclose(x0, [0.0, -0.3 / np.sqrt(2)], rtol=0, atol=1e-14), x0
    assert (m.time_s, m.n_modes_before, m.n_modes_after) == (42.0, 1, 1)
    assert m.residual_fraction == 0.0
    assert abs(m.residual_fraction_velocity - 0.5) < 1e-12, m


# ------------------------------------------------------------------ _cut
@dataclasses.dataclass(frozen=True)
class _Traj:
    t: np.ndarray
    delta: np.ndarray
    program: np.ndarray  # not on the time grid: kept whole
    name: str = "x"


def test_cut_keeps_samples_up_to_t_end():
    t = np.array([0.0, 0.5, 1.0, 1.0 + 1e-9, 1.5])  # 1 + 1e-9: within the stated 1e-9 of t_end
    tr = _Traj(t, 10 * t, np.arange(3.0))
    c = _cut(tr, 1.0)
    assert np.array_equal(c.t, t[:4]) and np.array_equal(c.delta, 10 * t[:4])
    assert np.array_equal(c.program, np.arange(3.0)) and c.name == "x"


# ------------------------------------------------------------------ TimeVaryingFlightResponse
def _phase(t, y, inputs):
    return control.TimeResponseData(np.asarray(t, float), np.asarray(y, float), inputs=np.zeros((len(inputs), len(t))),
                                    output_labels=["w_nose", "w_tail"], input_labels=inputs)


@pytest.fixture(scope="module")
def tvfr():
    p1 = _phase([0.0, 1.0, 2.0, 3.0], [[1.0, -4.0, 2.0, 0.5], [0.0, 0.1, -0.3, 0.2]], ["F_a", "F_b"])
    p2 = _phase([3.0, 3.5, 4.0], [[0.5, 0.7, -0.6], [0.2, 9.0, 1.0]], ["F_a"])
    jm = JettisonMapping(3.0, 2, 1, 1e-3, np.nan)
    return TimeVaryingFlightResponse((p1, p2), (np.array([0.0, 3.0]), np.array([3.0, 4.0])),
                                     (("m1", "m2"), ("m1",)), (jm,), "fem", np.int64(2))


def test_flight_response_json(tvfr):
    j = _strict(tvfr.to_json())
    assert set(j) == {"method", "n_modes", "phases", "peak", "jettisons"}
    assert j["method"] == "fem" and j["n_modes"] == 2
    assert j["peak"] == {"w_nose": 4.0, "w_tail": 9.0}
    assert j["jettisons"] == [{"time_s": 3.0, "n_modes_before": 2, "n_modes_after": 1, "residual_fraction": 1e-3,
                                   "residual_fraction_velocity": None}]
    assert j["phases"] == [
        {"t_start_s": 0.0, "t_end_s": 3.0, "n_times": 4, "inputs": ["F_a", "F_b"], "frozen_times_s": [0.0, 3.0],
             "mode_labels": ["m1", "m2"], "peak": {"w_nose": 4.0, "w_tail": 0.3}},
        {"t_start_s": 3.0, "t_end_s": 4.0, "n_times": 3, "inputs": ["F_a"], "frozen_times_s": [3.0, 4.0],
             "mode_labels": ["m1"], "peak": {"w_nose": 0.7, "w_tail": 9.0}}]


# response() raised on every call (found by the mutation triage, fixed by issiso=False)
def test_flight_response_as_one_response(tvfr):
    """The phases concatenated as one python-control response (docstring of ``response``)."""
    r = tvfr.response()
    assert np.array_equal(r.time, [0, 1, 2, 3, 3, 3.5, 4])  # the jettison instant twice
    assert list(r.output_labels) == ["w_nose", "w_tail"]
    assert np.array_equal(np.asarray(r.outputs)[1], [0.0, 0.1, -0.3, 0.2, 0.2, 9.0, 1.0])
    assert np.array_equal(r.outputs, tvfr.outputs)


# ------------------------------------------------------------------ TimeVaryingClosedLoop
@pytest.fixture(scope="module")
def tvcl(tvfr):
    t = np.array([0.0, 1.0, 2.0, 4.0])
    theta_cmd = np.array([0.0, 0.1, 0.2, 0.3])
    theta = np.array([0.0, 0.08, 0.25, 0.3])  # |cmd - theta| max 0.05; |cmd + theta| max 0.6
    delta = np.array([0.0, -0.02, 0.01, 0.005])
    ap = [SimpleNamespace(kp=2.0, kd=0.5, gain=1.5), SimpleNamespace(kp=3.0, kd=0.25, gain=1.0)]
    # reference: theta 0 (so |theta - ref| max 0.3), delta 0; w_nose absent (skipped, not a stop),
    # w_tail y_ref = 2 on its grid
    ref = SimpleNamespace(time=np.array([0.0, 4.0]), theta=np.zeros(2), delta=np.zeros(2),
                          deflections=SimpleNamespace(output_labels=["w_zero", "w_tail"],
                                                      outputs={"w_zero": np.array([0.0, 1e-12]),
                                                               "w_tail": np.array([2.0, 2.0])}))
    lbl = tvfr.output_labels
    defl = dataclasses.replace(tvfr, phases=tuple(control.TimeResponseData(
        p.time, p.outputs, inputs=p.inputs, output_labels=lbl[::-1], input_labels=p.input_labels)
        for p in tvfr.phases))  # w_tail first, then w_nose (absent from the reference)
    return TimeVaryingClosedLoop(t, theta_cmd, theta, delta, defl, np.array([0.0, 4.0]), (), tuple(ap),
                                 (0.01, 1e-4), ref, np.float64(0.0))


def test_closed_loop_difference_closed_form(tvcl):
    d = tvcl.difference()
    # the row named w_tail holds (1, -4, 2, .5, .5, .7, -.6) against y_ref = 2: max |y - 2| / 2 = 6 / 2;
    # w_nose has no reference output: left out
    assert set(d) == {"theta_rad", "delta_rad", "w_tail"}, d
    assert d["theta_rad"] == pytest.approx(0.3, abs=1e-15) and d["delta_rad"] == pytest.approx(0.02, abs=1e-15)
    assert d["w_tail"] == pytest.approx(3.0, abs=1e-12)


def test_closed_loop_difference_skips_zero_reference_and_continues(tvcl):
    lbl = ["w_zero", "w_nose", "w_tail"]  # w_zero: reference peak 1e-12, treated as zero (skipped)
    ph = tuple(control.TimeResponseData(p.time, np.vstack([np.asarray(p.outputs), np.asarray(p.outputs)[:1]]),
                                        inputs=p.inputs, output_labels=lbl, input_labels=p.input_labels)
               for p in tvcl.deflections.phases)
    ref = dataclasses.replace(tvcl, deflections=dataclasses.replace(tvcl.deflections, phases=ph))
    ref = dataclasses.replace(ref, reference=SimpleNamespace(
        time=tvcl.reference.time, theta=tvcl.reference.theta, delta=tvcl.reference.delta,
        deflections=SimpleNamespace(output_labels=["w_zero", "w_tail"],
                                    outputs={"w_zero": np.array([0.0, 1e-12]), "w_tail": np.array([2.0, 2.0])})))
    d = ref.difference()
    assert set(d) == {"theta_rad", "delta_rad", "w_tail"}, d  # w_nose absent: the loop goes on to w_tail
    assert d["w_tail"] == pytest.approx(3.0, abs=1e-12)


def test_closed_loop_json(tvcl):
    j = _strict(tvcl.to_json())
    assert set(j) == {"t_end_s", "frozen_times_s", "kp", "kd", "gain", "max_tracking_error_rad",
                      "max_delta_rad", "deflection_peak", "iteration_changes", "t_ref_s",
                      "difference_from_frozen"}
    assert j["t_end_s"] == 4.0 and j["frozen_times_s"] == [0.0, 4.0]
    assert j["kp"] == [2.0, 3.0] and j["kd"] == [0.5, 0.25] and j["gain"] == [1.5, 1.0]
    assert j["max_tracking_error_rad"] == pytest.approx(0.05, abs=1e-15)
    assert j["max_delta_rad"] == 0.02
    assert j["deflection_peak"] == {"w_tail": 4.0, "w_nose": 9.0}
    assert j["iteration_changes"] == [0.01, 1e-4]
    assert j["t_ref_s"] == 0.0 and isinstance(j["t_ref_s"], float)
    assert j["difference_from_frozen"] == _strict(tvcl.difference()) and "w_tail" in j["difference_from_frozen"]
    j0 = _strict(dataclasses.replace(tvcl, reference=None, t_ref_s=None).to_json())
    assert j0["t_ref_s"] is None and j0["difference_from_frozen"] == {}


# ------------------------------------------------------------------ InterpolationErrorStudy
def test_interpolation_study_json():
    s = InterpolationErrorStudy((2.0, 1.0), (3, 5), np.array([[0.1, 0.2], [0.05, 0.01]]), ("w_tip", "w_mid"),
                                ((0, 4),), np.float64(5e-3), "fem", np.int64(12), 0.25, 1.5, (0.3, 0.4),
                                {"w_tip": np.float64(0.02), "w_mid": 0.01}, (12, 11), "note")
    j = _strict(s.to_json())
    assert set(j) == {"rows", "output_labels", "windows_s", "dt_s", "method", "n_modes", "update_dt_s",
                      "direct_time_s", "peaks", "floor_note"}
    assert j["rows"] == [{"n_points": 3, "spacing_s": 2.0, "n_modes_used": 12, "max_error": {"w_tip": 0.1, "w_mid": 0.2},
                              "time_s": 0.3},
                         {"n_points": 5, "spacing_s": 1.0, "n_modes_used": 11, "max_error": {"w_tip": 0.05, "w_mid": 0.01},
                              "time_s": 0.4}]
    assert j["output_labels"] == ["w_tip", "w_mid"] and j["windows_s"] == [[0.0, 4.0]]
    assert j["dt_s"] == 5e-3 and j["method"] == "fem" and j["n_modes"] == 12 and j["update_dt_s"] == 0.25
    assert j["direct_time_s"] == 1.5 and j["peaks"] == {"w_tip": 0.02, "w_mid": 0.01} and j["floor_note"] == "note"
    assert math.isclose(s.max_errors[0], 0.2)
