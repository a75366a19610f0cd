"""Mutation kill tests for flexlv.flight.responses (part: closed_loop); see docs/mutation/flight_responses.md.

``time_varying_closed_loop`` and the phase helpers it and the open-loop response stand on: ``phase_spans``,
``phase_frozen_times``, ``_flight_delta``, ``_phase_plants``.

The closed loop is checked against its documented contract: the frozen times (default every 5 s to the end of the
first phase), the commands fed to the interpolated loops (the pitch program's angle from its initial value and its
piecewise-constant rate, 0 outside the program: a closed form of a chosen program), the time grid (0 to the last
frozen time, or the whole phase for one frozen time), the ``hold_s`` rule ("as time_varying_flight_response":
default DEFAULT_HOLD_S, 0 = every step), the arguments forwarded to the deflections and to the frozen reference loop
(same frozen times, method, bending damping, time step, passes, span), the fixed-point history's definition
(largest change of sin(delta) - delta per pass), and the refusals of bad input. Spies (monkeypatch) record what
reaches ``interpolated_response``, ``time_varying_flight_response`` and ``closed_loop_flight``; most calls stop at a
spy, so only one full (small: 2 frozen times, 2 modes, 8.25 s at 50 ms) run is made; the frozen models are built
once per distinct request (a memo in front of ``flight_models``).
"""

from __future__ import annotations

import dataclasses
import functools
from types import SimpleNamespace

import numpy as np
import pytest

import flexlv
import flexlv.autopilot
from flexlv.errors import FlexlvError
from flexlv.flight import responses as R
from flexlv.flight.responses import (
    DEFAULT_HOLD_S,
    JETTISON_PRE_S,
    _flight_delta,
    _phase_plants,
    phase_frozen_times,
    phase_spans,
    time_varying_closed_loop,
)
from flexlv.vehicle.core import PitchProgram

FLIGHT = flexlv.example_vehicle("paper_flight")
JET = FLIGHT.jettison_times_s[0]
END = FLIGHT.flight_end_s
B_MODEL = JET - JETTISON_PRE_S  # the first phase's last model time (phase_spans' documented rule)

_REAL_FM = R.flight_models
_FM_CACHE: dict = {}


def _memo_fm(vehicle, times, method="double-compatible", n_modes=None, **kw):
    """flight_models, built once per (vehicle, times, method, n_modes) request (FlightModels is immutable)."""
    key = (id(vehicle), tuple(np.asarray(times, float).tolist()), method, n_modes, tuple(sorted(kw.items())))
    if key not in _FM_CACHE:
        _FM_CACHE[key] = _REAL_FM(vehicle, times, method=method, n_modes=n_modes, **kw)
    return _FM_CACHE[key]


def _short_errors(test):
    """Report an exception escaping the code as a one-line failure of the test itself.

    Formatting a traceback through the mutation run's mutated copy of responses.py (every mutant inline) takes
    pytest ~13 s per failure; the rechecks kill ~40 mutants that way. A passing test is unaffected.
    """
    @functools.wraps(test)
    def run(*args, **kwargs):
        try:
            return test(*args, **kwargs)
        except AssertionError:
            raise
        except Exception as e:  # noqa: BLE001 - turned into the test's own failure, with its type and message
            raise AssertionError(f"{type(e).__name__}: {e}"[:2000]) from None
    return run


class _Stop(Exception):
    """Raised by a spy that ends the run once it has recorded its call."""


def _stopper(calls):
    def spy(*args, **kwargs):
        calls.append((args, kwargs))
        raise _Stop
    return spy


def _recorder(calls, real, result=None):
    def spy(*args, **kwargs):
        out = real(*args, **kwargs) if real is not None else result
        calls.append((args, kwargs, out))
        return out
    return spy


# ------------------------------------------------------------------ phase_spans
@_short_errors
def test_phase_spans_of_the_flight_and_its_windows():
    assert phase_spans(FLIGHT) == [(0.0, JET, B_MODEL), (JET, END, END)]  # the docstring: from 0, split at the jettison
    # a window starting at the jettison is one phase (no empty phase before it)
    assert phase_spans(FLIGHT, JET, END) == [(JET, END, END)]
    # a window ending at the jettison is one phase (no empty phase after it)
    assert len(phase_spans(FLIGHT, 0.0, JET)) == 1
    # a static vehicle (no flight_end_s, no jettison_times_s attributes): one phase, given its end
    assert phase_spans(SimpleNamespace(), 2.0, 10.0) == [(2.0, 10.0, 10.0)]
    for t0, t1 in [(-1.0, 5.0), (np.nan, 5.0), (0.0, END + 0.5), (5.0, 5.0), (6.0, 5.0)]:
        with pytest.raises(FlexlvError, match="window"):
            phase_spans(FLIGHT, t0, t1)
    with pytest.raises(FlexlvError, match="window"):  # a static vehicle has no end: the window must give one
        phase_spans(SimpleNamespace())


@_short_errors
def test_phase_spans_window_ending_at_the_jettison_ends_before_it():
    """A bug the triage found (b_model was the jettison instant itself), fixed; failed on the old code."""
    # at the jettison instant the jettisoned parts are gone (paper_flight: 3 parts before, 1 at t_j)
    assert len(FLIGHT.at_time(JET).parts) < len(FLIGHT.at_time(B_MODEL).parts)
    assert phase_spans(FLIGHT, 0.0, JET) == [(0.0, JET, B_MODEL)]
    # a hair after the jettison it is a cut: the short last phase keeps the post-jettison model at its end, never
    # one before its own start (the fix's first form, with a 1e-9 s tolerance, gave t1 - 1e-6 there)
    t1 = JET + 5e-10
    assert phase_spans(FLIGHT, 0.0, t1) == [(0.0, JET, B_MODEL), (JET, t1, t1)]
    assert phase_spans(FLIGHT, 0.0, JET - 5e-10)[-1][2] == JET - 5e-10  # before the jettison: the vehicle is whole


# ------------------------------------------------------------------ phase_frozen_times
@_short_errors
def test_phase_frozen_times_uniform():
    # ceil((b - a) / spacing) + 1 equally spaced points, both ends included (docstring)
    assert np.allclose(phase_frozen_times(100.0, 112.0, 5.0), [100.0, 104.0, 108.0, 112.0], rtol=0, atol=1e-12)
    assert np.allclose(phase_frozen_times(0.0, 12.0), [0.0, 4.0, 8.0, 12.0], rtol=0, atol=1e-12)  # default 5 s
    assert np.array_equal(phase_frozen_times(0.0, 3.0, 5.0), [0.0, 3.0])  # one spacing: the two ends only
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(FlexlvError, match="spacing_s"):
            phase_frozen_times(0.0, 10.0, bad)


@_short_errors
def test_phase_frozen_times_given():
    # the ends, and the given times strictly inside the phase
    assert np.array_equal(phase_frozen_times(0.0, 10.0, times_s=[0.5, 5.0, 9.5]), [0.0, 0.5, 5.0, 9.5, 10.0])
    t = phase_frozen_times(0.0, 10.0, times_s=[-3.0, -5e-10, 4.0, 10.0 + 5e-10, 20.0])
    assert np.array_equal(t, [0.0, 4.0, 10.0])  # outside the phase (even by 5e-10 s) dropped
    t = phase_frozen_times(0, 10, times_s=[5])  # integer times: still times in s (float), as the uniform branch
    assert t.dtype == np.float64 and t.tolist() == [0.0, 5.0, 10.0]


# ------------------------------------------------------------------ _flight_delta
@_short_errors
def test_flight_delta_interpolates_and_refuses_a_short_trajectory():
    traj = SimpleNamespace(t=np.array([1.0, 2.0, 3.0]), delta=np.array([0.1, 0.2, 0.4]))
    assert np.allclose(_flight_delta(None, np.array([1.0, 1.5, 2.5, 3.0]), traj), [0.1, 0.15, 0.3, 0.4],
                       rtol=0, atol=1e-15)
    for T in ([0.5, 1.5, 2.0], [1.0, 2.0, 3.5], [0.5, 2.0, 3.5]):
        with pytest.raises(FlexlvError, match="trajectory spans"):
            _flight_delta(None, np.array(T), traj)


# ------------------------------------------------------------------ _phase_plants
@_short_errors
def test_phase_plants_models_and_systems():
    v = flexlv.paper_vehicle()
    _U, names = R.thrust_inputs(v, np.zeros(3))
    fm, times, systems, n_use = _phase_plants(v, [0.0, 10.0], "free-interface", list(names), ["w_nose"], 0.01, 2)
    assert fm.method == "free-interface" and n_use == 2
    assert fm.n_modes == 2 + R._TRACK_BUFFER  # tracked with the buffer above the modes used
    assert np.array_equal(times, [0.0, 10.0]) and len(systems) == 2
    assert all(s.nstates == 2 * n_use for s in systems)  # [omega eta; eta'] of the n_use modes only
    # a model too small for the buffer: tracks only the modes used, with the method asked for
    n_all = fm.models[0].n_dofs - 3
    fm2, _, _systems2, n2 = _phase_plants(v, [0.0, 10.0], "free-interface", list(names), ["w_nose"], 0.01, n_all - 1)
    assert fm2.method == "free-interface" and fm2.n_modes == n_all - 1 and n2 == n_all - 1


# ------------------------------------------------------------------ time_varying_closed_loop: refusals, frozen times
@_short_errors
def test_closed_loop_refusals_and_frozen_times(monkeypatch):
    calls = []
    monkeypatch.setattr(R, "flight_models", _stopper(calls))
    for n_iter in (1, 2.5, True, "3"):
        with pytest.raises(FlexlvError, match="n_iter"):
            time_varying_closed_loop(FLIGHT, times_s=[0.0, 1.0], n_iter=n_iter)
    for times in ([], [[0.0, 5.0]], [1.0, 2.0]):
        with pytest.raises(FlexlvError, match="start at 0"):
            time_varying_closed_loop(FLIGHT, times_s=times)
    for times in ([0.0, 1.0, B_MODEL + 0.5], [0.0, B_MODEL + 0.5], [0.0, JET]):
        with pytest.raises(FlexlvError, match="beyond the first flight phase"):
            time_varying_closed_loop(FLIGHT, times_s=times)
    # accepted: n_iter = 2, the phase's last model time, a single frozen time; default: every 5 s over the phase
    for kw, expect in [({"times_s": [0.0, 1.0], "n_iter": 2}, [0.0, 1.0]),
                       ({"times_s": [0.0, B_MODEL]}, [0.0, B_MODEL]), ({"times_s": [0.0]}, [0.0]),
                       ({}, np.linspace(0.0, B_MODEL, int(np.ceil(B_MODEL / 5.0)) + 1))]:
        calls.clear()
        with pytest.raises(_Stop):
            time_varying_closed_loop(FLIGHT, method="free-interface", n_modes=2, **kw)
        (args, kwargs), = calls
        assert np.allclose(args[1], expect, rtol=0, atol=1e-9) and len(args[1]) == len(expect), args[1]
        assert kwargs == {"method": "free-interface", "n_modes": 2}
    assert len(calls[0][0][1]) == 22  # 101.77 s every <= 5 s


# ------------------------------------------------------------------ one frozen time: grid, hold_s, forwarding
@pytest.fixture
def spies(monkeypatch):
    s = SimpleNamespace(irs=[], tvfr=[], ref=[])
    monkeypatch.setattr(R, "flight_models", _memo_fm)
    monkeypatch.setattr(R, "interpolated_response", _recorder(s.irs, R.interpolated_response))
    monkeypatch.setattr(R, "time_varying_flight_response", _recorder(s.tvfr, None, "deflections"))
    monkeypatch.setattr(flexlv.autopilot, "closed_loop_flight", _stopper(s.ref))
    return s


@pytest.fixture(scope="module")
def one():
    """One frozen time (t = 0, 2 modes) and its designed autopilot without the bending filter, so that a 1 s
    step is allowed (no filter to stay below the Nyquist frequency of): the loop then runs the whole first phase
    (101.77 s) in 102 steps."""
    fm = _memo_fm(FLIGHT, [0.0], method="double-compatible", n_modes=2)
    plant, = R.frozen_pitch_plants(fm, n_modes=2)
    return SimpleNamespace(fm=fm, kw={"times_s": [0.0], "n_modes": 2, "dt_s": 1.0,
                                      "autopilots": [flexlv.autopilot.design_autopilot(plant).without_filter()]})


@_short_errors
def test_closed_loop_one_frozen_time_defaults(spies, one):
    with pytest.raises(_Stop):  # stopped at the reference loop
        time_varying_closed_loop(FLIGHT, **one.kw)
    assert len(spies.irs) == 3  # n_iter default 3 passes
    T = spies.irs[0][0][2]
    # one frozen time: the loop runs over the whole first phase, on a uniform grid of step <= dt
    assert T[0] == 0.0 and T[-1] == pytest.approx(B_MODEL, abs=1e-9) and np.ptp(np.diff(T)) < 1e-9
    assert np.diff(T).max() <= 1.0 + 1e-12
    assert all(k["hold_s"] == DEFAULT_HOLD_S for _, k, _ in spies.irs)
    (_, kw, _), = spies.tvfr
    # the deflections: the same frozen times, method, bending damping (default 0.005), modes, delta, grid, hold
    assert np.array_equal(kw["times_s"], [0.0]) and kw["method"] == "double-compatible"
    assert kw["damping"] == 0.005 and kw["n_modes"] == 2 and kw["hold_s"] == DEFAULT_HOLD_S
    assert kw["time"] is T
    last = spies.irs[-1]
    assert np.array_equal(kw["delta"], np.asarray(last[2].outputs["delta_act"]) + last[0][3][2])
    # the reference: the loop frozen at the first frozen time, same step and passes, trajectory cut to the run
    (args, kw), = spies.ref
    assert args[0] is one.fm.models[0] and args[1] is one.kw["autopilots"][0] and kw["dt_s"] == 1.0
    assert kw["n_iter"] == 3
    assert kw["trajectory"].t[-1] == pytest.approx(B_MODEL, abs=1e-9)


@pytest.mark.parametrize("hold, to_loop, to_deflections", [(0, None, 0), (0.5, 0.5, 0.5)])
@_short_errors
def test_closed_loop_hold_rule(spies, one, hold, to_loop, to_deflections):
    # "as time_varying_flight_response": 0 re-evaluates at every step (None to interpolated_response)
    with pytest.raises(_Stop):
        time_varying_closed_loop(FLIGHT, hold_s=hold, **one.kw)
    assert [k["hold_s"] for _, k, _ in spies.irs] == [to_loop] * 3
    assert spies.tvfr[0][1]["hold_s"] == to_deflections


@_short_errors
def test_closed_loop_t_ref(spies, one):
    with pytest.raises(FlexlvError, match="not a frozen time"):
        time_varying_closed_loop(FLIGHT, t_ref_s=0.5, **one.kw)
    r = time_varying_closed_loop(FLIGHT, t_ref_s=np.nan, **{**one.kw, "times_s": [0]})
    assert r.reference is None and r.t_ref_s is None and not spies.ref
    assert r.frozen_times_s.dtype == np.float64 and r.frozen_times_s.tolist() == [0.0]  # an integer time given


@_short_errors
def test_closed_loop_plants_keep_n_modes_tracks(monkeypatch):
    """``n_modes``: the elastic tracks considered. Over the whole first phase with 3 modes, 4 tracks are complete
    (one enters the lowest three on the way; observed) and the 4th is coupled: the plants must still use the first 3."""
    plants = []
    monkeypatch.setattr(R, "flight_models", _memo_fm)
    monkeypatch.setattr(R, "frozen_pitch_plants", _recorder(plants, R.frozen_pitch_plants))
    monkeypatch.setattr(R, "interpolated_response", _stopper([]))
    with pytest.raises(_Stop):
        time_varying_closed_loop(FLIGHT, times_s=[0.0, B_MODEL], n_modes=3, dt_s=0.05)
    fm = _memo_fm(FLIGHT, [0.0, B_MODEL], method="double-compatible", n_modes=3)
    assert fm.tracking.complete_tracks().size == 4  # the case this test is for
    allowed = {"rigid_pitch"} | {fm.labels[t] for t in fm.tracking.complete_tracks()[:3]}
    (_, _, out), = plants
    assert len(out) == 2 and all(set(p.modal.mode_labels) <= allowed for p in out), [p.modal.mode_labels for p in out]


# ------------------------------------------------------------------ the commands: a chosen pitch program
@_short_errors
def test_closed_loop_commands_follow_the_pitch_program(monkeypatch):
    calls = []
    monkeypatch.setattr(R, "flight_models", _memo_fm)
    monkeypatch.setattr(R, "interpolated_response", _stopper(calls))
    T = np.linspace(0.0, 8.25, 166)  # the documented grid: 0 to the last frozen time, step <= dt (0.05 s)
    bp = T[[0, 10, 20, 30]]  # breakpoints on grid points: 0, 0.5, 1.0, 1.5 s
    deg = (90.0, 89.0, 88.5, 88.4)  # rates -2, -1, -0.2 deg/s; constant after 1.5 s
    traj = SimpleNamespace(parameters=SimpleNamespace(pitch_program=PitchProgram(tuple(bp), deg)))
    with pytest.raises(_Stop):
        time_varying_closed_loop(FLIGHT, times_s=[0.0, 8.25], method="free-interface", n_modes=2, dt_s=0.05,
                                 trajectory=traj)
    (args, _), = calls
    assert np.allclose(args[2], T, rtol=0, atol=1e-12)
    U = args[3]
    theta_cmd = np.deg2rad(np.interp(T, bp, deg) - 90.0)  # from the initial attitude
    rate = np.deg2rad(np.select([T < bp[1], T < bp[2], T < bp[3]], [-2.0, -1.0, -0.2], 0.0))
    assert np.allclose(U[0], theta_cmd, rtol=0, atol=1e-13)
    assert U[1].dtype == float and np.allclose(U[1], rate, rtol=0, atol=1e-13)  # 0 from the program's end on
    assert np.array_equal(U[2], np.zeros(T.size))  # first pass: no nonlinearity yet


# ------------------------------------------------------------------ one full run
@pytest.fixture(scope="module")
def run():
    with pytest.MonkeyPatch.context() as mp:
        irs = []
        mp.setattr(R, "flight_models", _memo_fm)
        mp.setattr(R, "interpolated_response", _recorder(irs, R.interpolated_response))
        try:  # an error here is reported by the tests as their failure (see _short_errors)
            r = time_varying_closed_loop(FLIGHT, times_s=[0.0, 8.25], method="free-interface", dt_s=0.05, n_modes=2,
                                         sensor_z=20.0, bending_damping=0.02, n_iter=2, t_ref_s=8.25)
        except Exception as e:  # noqa: BLE001
            return e
    return r, irs


@_short_errors
def test_closed_loop_run(run):
    if isinstance(run, Exception):
        raise run
    r, irs = run
    T = np.linspace(0.0, 8.25, 166)
    assert np.allclose(r.time, T, rtol=0, atol=1e-12) and np.array_equal(r.frozen_times_s, [0.0, 8.25])
    assert isinstance(r.plants, tuple) and len(r.plants) == 2 and len(r.autopilots) == 2
    for p in r.plants:
        assert p.modal.method == "free-interface" and p.sensor_z_m == 20.0 and p.accel_z_m == 20.0
        assert np.allclose(p.modal.damping_ratio[1:], 0.02, rtol=1e-12)
    assert np.array_equal(r.deflections.frozen_times_s[0], [0.0, 8.25]) and r.deflections.method == "free-interface"
    # the fixed-point history: largest change of sin(delta) - delta per pass (the pitch-over starts at 7 s)
    loops = [c for c in irs if list(c[0][1][0].input_labels) == ["theta_cmd", "q_cmd", "delta_nl"]]
    assert len(loops) == 2 and len(r.iteration_changes) == 2  # n_iter passes (the other call: the deflections)
    nl = np.zeros(T.size)
    for (args, _, out), change in zip(loops, r.iteration_changes):
        assert np.array_equal(args[3][2], nl)
        delta = np.asarray(out.outputs["delta_act"]) + nl
        new = np.sin(delta) - delta
        assert change == np.abs(new - nl).max()
        nl = new
    assert np.array_equal(r.delta, delta) and np.abs(r.delta).max() > 1e-4  # observed 0.018 rad
    assert r.iteration_changes[1] < 1e-3 * r.iteration_changes[0]  # a contraction (observed ratio 1.6e-4)
    # the reference: frozen at t_ref = 8.25 s, over the same grid and passes
    assert r.t_ref_s == 8.25 and r.reference is not None
    assert r.reference.time.shape == r.time.shape and np.allclose(r.reference.time, r.time, rtol=0, atol=1e-12)
    assert len(r.reference.iteration_changes) == 2


@_short_errors
def test_closed_loop_autopilot_checks(run, monkeypatch):
    if isinstance(run, Exception):
        raise run
    r, _ = run
    monkeypatch.setattr(R, "flight_models", _memo_fm)
    monkeypatch.setattr(R, "interpolated_response", _stopper([]))
    kw = {"times_s": [0.0, 8.25], "method": "free-interface", "dt_s": 0.05, "n_modes": 2, "sensor_z": 20.0,
          "bending_damping": 0.02}
    a0, a1 = r.autopilots
    with pytest.raises(FlexlvError, match=r"autopilots\[1\] \(t = 8.25 s\)"):  # names the odd one
        time_varying_closed_loop(FLIGHT, autopilots=[a0, dataclasses.replace(a1, filters=a1.filters[:1])], **kw)
    nyquist = 0.5 / 0.05
    for f in (nyquist, 1.2 * nyquist):  # at or above the Nyquist frequency: refused
        lp = dataclasses.replace(a1.filters[1], freq_hz=f)
        with pytest.raises(FlexlvError, match="Nyquist"):
            time_varying_closed_loop(FLIGHT, autopilots=[a0, dataclasses.replace(a1, filters=(a1.filters[0], lp))],
                                     **kw)
