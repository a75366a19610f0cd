"""Mutation kill tests for flexlv.flight.responses (part: direct); see docs/mutation/flight_responses.md.

compare_with_direct, time_varying_flight_response, InterpolationErrorStudy.plot and the small helpers
(_window_grid, _displacement_outputs).  The model is the single-beam example draining its propellant
(plants that change in time), 2 elastic modes, windows of 0.1-0.3 s.  compare_with_direct's direct route is
replaced by a fake (a known Yd, the arguments recorded) and its clock by a counter: the study's errors,
peaks, counts and timings are then checked against values computed here from the recorded data and the
documented definitions; interpolated_response is wrapped (spied) to read the hold_s/outside the documented
mapping must give and the interpolated outputs Y.
"""

from __future__ import annotations

import dataclasses
import itertools
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pytest

import flexlv
from flexlv.errors import FlexlvError
from flexlv.flight import responses
from flexlv.flight.responses import (
    DEFAULT_HOLD_S,
    InterpolationErrorStudy,
    _displacement_outputs,
    _window_grid,
    compare_with_direct,
    time_varying_flight_response,
)
from flexlv.response import thrust_inputs

BEAM = flexlv.example_vehicle("single_beam")
LATE_STUDY = dataclasses.replace(BEAM.study, flight_damping=0.05, flight_outputs=("w_tip", "u_tip"))
W_OUTS = ("w_base", "w_middle", "w_tip", "w_cg")  # the w_ of the beam's derived flight_outputs (stations + cg)
T_LONG = np.linspace(0.0, 0.4, 81)
TRAJ = SimpleNamespace(t=T_LONG, delta=0.01 * np.sin(2 * np.pi * 3.0 * T_LONG + 0.2))


class _Beam:
    """The single beam draining (its plants change in time); optional flight end, jettisons (the same beam on
    both sides) and, from ``late_s`` on, other [study] settings (flight damping 0.05, outputs w_tip/u_tip)."""

    def __init__(self, end=0.3, jettisons=(), late_s=None):
        if end is not None:
            self.flight_end_s = end
        self.jettison_times_s = tuple(jettisons)
        self.late_s = late_s

    def at_time(self, t_s):
        v = dataclasses.replace(BEAM, distributed_masses=(
            flexlv.DistributedMass("propellant", "beam", 2.0, 22.0, 2000.0 * (1.0 - 0.5 * t_s)),))
        return dataclasses.replace(v, study=LATE_STUDY) if self.late_s is not None and t_s >= self.late_s else v


class _NotAVehicle:
    """Every attribute of the beam but at_time/flight_end_s/jettison_times_s: flight_models refuses it."""

    def __getattr__(self, k):
        if k in ("flight_end_s", "at_time", "jettison_times_s"):
            raise AttributeError(k)
        return getattr(BEAM, k)


def _ramp(s, ramp_s):
    return np.where(s < ramp_s, 0.5 * (1.0 - np.cos(np.pi * s / ramp_s)), 1.0)


@pytest.fixture(scope="module")
def spied():
    """Run the calls of this file with interpolated_response spied, direct_response faked, a counter clock."""
    rec = {"interp": [], "direct": []}
    real = responses.interpolated_response

    def spy(*a, **k):
        r = real(*a, **k)
        rec["interp"].append({"args": a, "kw": k, "Y": np.asarray(r.outputs).reshape(len(r.output_labels), -1)})
        return r

    def fake_direct(vehicle_at, T, thrust, outputs, damping=None, update_dt_s=None):
        T = np.asarray(T)
        Yd = np.array([(i + 1) * 1e-6 * np.sin(2 * np.pi * 7.0 * (T - T[0]) + 0.3 * (i + 1)) + 2e-7 * i
                       for i in range(len(outputs))])
        rec["direct"].append({"T": T, "U": np.array(thrust), "outputs": list(outputs), "damping": damping,
                                  "update_dt_s": update_dt_s, "Yd": Yd})
        return SimpleNamespace(outputs=Yd)

    def run(key, fn, *a, **k):
        rec["interp"], rec["direct"] = [], []
        out = fn(*a, **k)
        res[key] = (out, rec["interp"], rec["direct"])

    res = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(responses, "interpolated_response", spy)
        mp.setattr(responses, "direct_response", fake_direct)
        mp.setattr(responses, "_time", SimpleNamespace(perf_counter=itertools.count().__next__))
        jet = _Beam(end=0.3, jettisons=(0.1,), late_s=0.1)
        run("cmp", compare_with_direct, jet, spacings_s=(0.1, 0.05), trajectory=TRAJ, n_modes=2, ramp_s=0.03)
        run("cmp_hold0", compare_with_direct, jet, spacings_s=(0.1,), windows_s=[(0.0, 0.2)], outputs=["w_tip"],
            trajectory=TRAJ, n_modes=2, hold_s=0, dt_s=0.01, ramp_s=0.0)
        run("cmp_hold", compare_with_direct, BEAM, spacings_s=(0.1,), windows_s=[(6.0, 6.1)], outputs=["w_tip"],
            n_modes=2, hold_s=0.02, dt_s=0.01)
        run("cmp_early", compare_with_direct, BEAM, spacings_s=(0.1,), windows_s=[(0.0, 0.1)], outputs=["w_tip"],
            n_modes=2, dt_s=0.01)
        run("cmp_noend", compare_with_direct, _Beam(end=None), spacings_s=(0.2,), outputs=["w_tip"], n_modes=2,
            dt_s=0.01, trajectory=SimpleNamespace(t=T_LONG[:41], delta=TRAJ.delta[:41]))
        run("tv", time_varying_flight_response, jet, times_s=[0.05, 0.2], method="fem", outputs="w_tip",
            dt_s=0.01, trajectory=TRAJ, n_modes=2)
        G = np.array([0.0, 0.01, 0.03, 0.04, 0.06, 0.07, 0.1])
        run("tv_own_grid", time_varying_flight_response, _Beam(), method="fem", outputs=["w_tip"], n_modes=2,
            delta=0.01 * np.sin(30 * G), time=G, spacing_s=0.05, hold_s=0)
        G2 = np.linspace(0.0, 0.1, 11)
        run("tv_traj", time_varying_flight_response, _Beam(), method="fem", outputs=["w_tip"], n_modes=2,
            trajectory=SimpleNamespace(t=G2, delta=0.01 * np.sin(30 * G2)), window_s=(0.0, 0.1), dt_s=0.01,
            spacing_s=0.05, hold_s=0.02)
        run("tv_delta", time_varying_flight_response, _Beam(), method="fem", outputs=["w_tip"], n_modes=2,
            delta=0.01 * np.sin(30 * G2), time=G2, spacing_s=0.05, hold_s=0.02)
        G3 = np.linspace(0.0, 0.2, 21)
        run("tv_two_phases", time_varying_flight_response, jet, method="fem", outputs=["w_tip"], n_modes=2,
            delta=0.01 * np.sin(30 * G3), time=G3, spacing_s=0.1)
        run("tv_noend", time_varying_flight_response, _Beam(end=None), method="fem", outputs=["w_tip"], n_modes=2,
            dt_s=0.01, spacing_s=0.1, trajectory=SimpleNamespace(t=T_LONG[:41], delta=TRAJ.delta[:41]))
        yield res


def test_compare_with_direct_against_its_definitions(spied):
    """Kills compare_with_direct mutants 1, 4-8, 26, 27, 32, 33, 48, 67, 69, 80, 101, 131, 140, 162-164, 212,
    218, 219, 237, 238, 242, 245, 248, 264: windows split at the jettison and ending at the flight end (not the
    trajectory's), the default outputs (the w_ of the vehicle's flight_outputs at the window start), damping and
    update interval, the documented 4 ms default step, the ramp (1 - cos)/2 over ramp_s from each window's
    start, hold_s None -> DEFAULT_HOLD_S, the errors max|Y - Yd| / max|Yd| per output and window recomputed from
    the recorded Y and the fake's Yd, the frozen-point counts (phase_frozen_times: both ends of each phase), the
    wall times on a counter clock (one tick per measured interval)."""
    st, interp, direct = spied["cmp"]
    assert st.windows_s == ((0.0, 0.1), (0.1, 0.3))
    assert st.output_labels == W_OUTS and st.method == "fem"
    assert st.dt_s == 4e-3 and st.update_dt_s == 1.0
    assert len(direct) == 2
    for (a, b), d in zip(st.windows_s, direct):
        assert d["outputs"] == list(W_OUTS) and d["damping"] == 0.01 and d["update_dt_s"] == 1.0
        T = d["T"]
        assert T[0] == a and abs(T[-1] - b) < 1e-12 and np.diff(T).max() <= 4e-3 + 1e-12
        assert np.diff(T).min() > 4e-3 * 0.9  # uniform, the step closest to 4 ms
        U0, _ = thrust_inputs(_Beam().at_time(a), np.interp(T, TRAJ.t, TRAJ.delta))
        # ramp 0.03 s: 2 a / ramp_s = 6.7 at a = 0.1 s, not a whole number of cos periods (with 0.05 s,
        # cos(pi (T + a) / ramp_s) was cos(pi (T - a) / ramp_s) to round-off)
        np.testing.assert_allclose(d["U"], U0 * _ramp(T - a, 0.03), rtol=1e-12, atol=0)
    assert [c["kw"]["hold_s"] for c in interp] == [DEFAULT_HOLD_S] * 4
    assert all(c["kw"]["outside"] == "hold" for c in interp)
    # n_points: spacing 0.1: (0, 0.1 - 1e-6) + (0.1, 0.2, 0.3); spacing 0.05: 3 + 5
    assert st.n_points == (5, 8) and st.n_modes_used == (2, 2)
    err = np.zeros((2, 4))
    for k, c in enumerate(interp):
        Yd = direct[k % 2]["Yd"]
        err[k // 2] = np.maximum(err[k // 2], np.abs(c["Y"] - Yd).max(axis=1) / np.abs(Yd).max(axis=1))
    np.testing.assert_allclose(st.errors, err, rtol=1e-12)
    assert len(set(np.round(err[0], 12))) == 4  # the outputs' errors differ (an error over all outputs shows)
    assert st.peaks == pytest.approx({o: max(np.abs(d["Yd"][i]).max() for d in direct) for i, o in enumerate(W_OUTS)},
                                     rel=1e-12)
    assert st.direct_time_s == 2.0 and st.interpolated_time_s == (1.0, 1.0)


def test_compare_with_direct_hold_window_and_ends(spied):
    """Kills compare_with_direct mutants 7, 9-12, 24, 31, 34, 36-38, 50, 53, 86, 93-97: hold_s 0 -> every step
    (None), a positive hold_s passed on; a window inside the flight kept as given; the default trajectory is the
    vehicle's ascent from 0 s on the dt grid (delta during the pitch-over checked against flexlv.ascent on that
    grid: an ascent started at the window, or on ascent's own 0.1 s grid, differs); without flight_end_s the
    flight ends with the trajectory."""
    st, interp, direct = spied["cmp_hold0"]
    assert st.windows_s == ((0.0, 0.1), (0.1, 0.2))
    assert [c["kw"]["hold_s"] for c in interp] == [None, None]
    for (a, _), d in zip(st.windows_s, direct):  # ramp_s=0: a step, the thrust as it is
        U0, _ = thrust_inputs(_Beam().at_time(a), np.interp(d["T"], TRAJ.t, TRAJ.delta))
        np.testing.assert_allclose(d["U"], U0, rtol=1e-12, atol=0)
    st, interp, direct = spied["cmp_hold"]
    assert st.windows_s == ((6.0, 6.1),) and [c["kw"]["hold_s"] for c in interp] == [0.02]
    (d,) = direct
    # the beam pitches over from ~5 s: delta != 0 here (0.004 rad); the ascent from 0 s on the dt grid
    asc = flexlv.ascent(_window_grid(0.0, 6.1, 0.01), vehicle=BEAM)
    delta = np.interp(d["T"], asc.t, asc.delta)
    assert np.abs(delta).min() > 1e-3
    U0, _ = thrust_inputs(BEAM.at_time(6.0), delta)
    np.testing.assert_allclose(d["U"], U0 * _ramp(d["T"] - 6.0, responses.DEFAULT_RAMP_S), rtol=1e-9, atol=1e-12)
    st, _, _ = spied["cmp_early"]  # the default ascent covers a window from 0 s (it starts at 0, not 1 s)
    assert st.windows_s == ((0.0, 0.1),) and np.isfinite(st.errors).all()
    st, _, _ = spied["cmp_noend"]
    assert st.windows_s == ((0.0, 0.2),)


def test_compare_with_direct_refusals(monkeypatch):
    """Kills compare_with_direct mutants 35, 39, 57, 60, 63: no flight end, no trajectory and no window is an
    empty window (FlexlvError naming the window); an object without at_time is refused by flight_models with a
    FlexlvError, not a TypeError/AttributeError on the way."""
    monkeypatch.setattr(responses, "direct_response", lambda at, T, U, outs, **k: SimpleNamespace(
        outputs=np.ones((len(outs), len(T)))))
    with pytest.raises(FlexlvError, match="window"):
        compare_with_direct(_Beam(end=None), spacings_s=(0.1,), outputs=["w_tip"])
    with pytest.raises(FlexlvError, match="takes a vehicle"):
        compare_with_direct(_NotAVehicle(), spacings_s=(0.1,), outputs=["w_tip"], n_modes=2, dt_s=0.01,
                            trajectory=SimpleNamespace(t=T_LONG[:11], delta=TRAJ.delta[:11]))


def _damping_of(system):
    lam = np.linalg.eigvals(system.A)
    return -lam.real / np.abs(lam)


def test_time_varying_flight_response_windows_and_frozen_times(spied):
    """Kills time_varying_flight_response mutants 3-6, 39, 41-52, 87, 133, 137, 178, 185, 199 and
    _displacement_outputs 6: the default window (0, flight_end_s) (not the trajectory's end; the trajectory's
    end without flight_end_s), frozen times = the given ones plus each phase's ends, one output given as a
    string, hold_s None -> DEFAULT_HOLD_S, the damping of the vehicle at the start (eigenvalues of the frozen
    A: zeta = -Re/|lambda| = 0.01, not the late 0.05), the method."""
    r, interp, _ = spied["tv"]
    assert r.output_labels == ["w_tip"] and r.method == "fem"
    assert r.time[0] == 0.0 and abs(r.time[-1] - 0.3) < 1e-12
    assert [list(t) for t in r.frozen_times_s] == [pytest.approx([0.0, 0.05, 0.1 - 1e-6], abs=1e-12),
                                                   pytest.approx([0.1, 0.2, 0.3], abs=1e-12)]
    assert [c["kw"]["hold_s"] for c in interp] == [DEFAULT_HOLD_S] * 2
    for c in interp:
        for s in c["args"][1]:
            np.testing.assert_allclose(_damping_of(s), 0.01, rtol=1e-9)
    r, _, _ = spied["tv_noend"]
    assert r.time[0] == 0.0 and abs(r.time[-1] - 0.2) < 1e-12


def test_time_varying_flight_response_own_grid_and_routes(spied):
    """Kills time_varying_flight_response mutants 7-10, 34, 36, 37, 70, 103-106: your (non-uniform) grid used
    as it is, the frozen times from its ends; hold_s 0 -> every step, 0.02 passed on; the trajectory route and
    the delta/time route on the same grid and delta give the same response (exactly); with two phases each
    phase keeps its own span (the first ends at the jettison)."""
    r, interp, _ = spied["tv_own_grid"]
    np.testing.assert_array_equal(r.time, [0.0, 0.01, 0.03, 0.04, 0.06, 0.07, 0.1])
    assert r.frozen_times_s[0][0] == 0.0 and r.frozen_times_s[0][-1] == 0.1
    assert [c["kw"]["hold_s"] for c in interp] == [None]
    a, ia, _ = spied["tv_traj"]
    b, ib, _ = spied["tv_delta"]
    assert [c["kw"]["hold_s"] for c in ia + ib] == [0.02, 0.02]
    np.testing.assert_array_equal(a.time, b.time)
    assert np.abs(b.outputs).max() > 0
    np.testing.assert_array_equal(a.outputs, b.outputs)
    r, _, _ = spied["tv_two_phases"]
    assert r.phases[0].time[0] == 0.0 and abs(r.phases[0].time[-1] - 0.1) < 1e-12
    assert abs(r.phases[1].time[0] - 0.1) < 1e-12 and abs(r.phases[1].time[-1] - 0.2) < 1e-12


def test_time_varying_flight_response_refusals_and_short_grid():
    """Kills time_varying_flight_response mutants 25, 26, 30, 31, 77, 80, 83: delta/time of other shapes or a
    2-D grid refused naming delta; a two-sample grid is enough; an object without at_time refused by
    flight_models (FlexlvError, not a TypeError on the way)."""
    v = _Beam()
    with pytest.raises(FlexlvError, match="delta must have one value per sample"):
        time_varying_flight_response(v, delta=np.zeros(3), time=np.linspace(0, 0.1, 4), outputs=["w_tip"])
    with pytest.raises(FlexlvError, match="delta must have one value per sample"):
        time_varying_flight_response(v, delta=np.zeros((2, 3)), time=np.linspace(0, 0.1, 6).reshape(2, 3),
                                     outputs=["w_tip"])
    r = time_varying_flight_response(v, method="fem", delta=[0.0, 0.01], time=[0.0, 0.01], outputs=["w_tip"],
                                     n_modes=2)
    assert r.time.tolist() == [0.0, 0.01]
    with pytest.raises(FlexlvError, match="takes a vehicle"):
        time_varying_flight_response(_NotAVehicle(), method="fem", outputs=["w_tip"], n_modes=2, dt_s=0.01,
                                     trajectory=SimpleNamespace(t=T_LONG[:11], delta=TRAJ.delta[:11]))


def test_window_grid_and_outputs_helpers():
    """Kills _window_grid 1, 4, 17 and checks _displacement_outputs: dt_s nan, negative or 0 refused naming
    dt_s; a window shorter than one step is one step (two samples); a string is one output."""
    for bad in (np.nan, -0.01, 0.0):
        with pytest.raises(FlexlvError, match="dt_s"):
            _window_grid(0.0, 1.0, bad)
    np.testing.assert_array_equal(_window_grid(0.0, 0.005, 0.01), [0.0, 0.005])
    assert _displacement_outputs("w_tip", BEAM) == ["w_tip"]


def test_interpolation_study_plot():
    """Kills InterpolationErrorStudy.plot 6, 15-17, 20, 24-30, 32, 33, 37, 38, 52: the lines are (n_points,
    errors[:, j]) per output, legend entries the output names, the axis labels, the title with the windows and
    dt in ms, the figure of the axes given."""
    st = InterpolationErrorStudy((2.0, 1.0), (3, 5), np.array([[1e-2, 2e-2], [3e-3, 5e-3]]), ("w_tip", "w_middle"),
                                 ((0.0, 1.0), (1.0, 2.5)), 4e-3, "fem", 2, 1.0, 0.5, (0.1, 0.2),
                                 {"w_tip": 1e-3, "w_middle": 2e-3})
    fig, ax = plt.subplots()
    h = st.plot(ax=ax)
    assert h.figure is fig and h.axes == (ax,)
    for j, name in enumerate(st.output_labels):
        (line,) = h.lines[name]
        np.testing.assert_array_equal(line.get_xydata(), np.column_stack([st.n_points, st.errors[:, j]]))
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["w_tip", "w_middle"]
    assert ax.get_xlabel() == "frozen points (all windows)"
    assert ax.get_ylabel() == "max |interpolated - direct| / peak"
    assert ax.get_title() == ("Frozen-time fem plants (2 modes) vs direct M(t) FE\n"
                              "windows 0-1 s, 1-2.5 s, dt 4 ms")
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    plt.close(fig)
    h = st.plot()
    assert h.figure is h.axes[0].figure and h.figure is not None
    plt.close(h.figure)


@pytest.mark.xfail(strict=True, reason="bug: time_varying_flight_response with no window, no trajectory and a "
                   "vehicle without flight_end_s reads None.t (AttributeError) instead of refusing the window as "
                   "compare_with_direct does (its `trajectory.t[-1] if trajectory is not None else 0.0`)")
def test_flight_response_without_flight_end_or_trajectory_is_refused():
    with pytest.raises(FlexlvError, match="window|trajectory"):
        time_varying_flight_response(_Beam(end=None), method="fem", outputs=["w_tip"], n_modes=2)
