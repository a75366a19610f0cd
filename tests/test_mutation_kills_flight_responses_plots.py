"""Tests written to kill surviving mutants of ``flexlv.flight.responses``' figures and frozen pitch plants (issue 16).

``TimeVaryingClosedLoop.plot``, ``TimeVaryingFlightResponse.plot`` and ``frozen_pitch_plants``; the other
survivors of the module are in ``tests/test_mutation_kills_flight_responses.py`` (docs/mutation.md).

The figures are checked against their documented contract (axes given are used, the returned handles, one panel
per output, titles, axis labels with units, legend entries, the plotted data read back equal to the result's
arrays), on small results built directly from their dataclasses (the figures read nothing else). The frozen
pitch plants are checked against the second route the docstring names: :func:`flexlv.pitch_plant` of the
frozen-time model, field by field and by frequency response.
"""

from __future__ import annotations

from types import SimpleNamespace

import control
import matplotlib.pyplot as plt
import numpy as np
import pytest

import flexlv
from flexlv.errors import FlexlvError
from flexlv.flight import flight_models
from flexlv.flight.responses import (
    JettisonMapping,
    TimeVaryingClosedLoop,
    TimeVaryingFlightResponse,
    frozen_pitch_plants,
)
from flexlv.pitch_plant import pitch_plant

# ------------------------------------------------------------------ flight response figure
LABELS = ["w_nose", "wbar_vehicle", "theta_nose", "u_nose", "w_cg"]


@pytest.fixture(scope="module")
def flight_result():
    """Two phases (jettison at 2 s), five outputs of distinct values, 4 frozen points in all."""
    t1, t2 = np.linspace(0.0, 2.0, 5), np.linspace(2.0, 3.0, 3)
    rows = lambda t: np.vstack([(i + 1) * np.sin(t + i) for i in range(len(LABELS))])
    phases = tuple(control.TimeResponseData(t, rows(t) * (1 + 10 * p), output_labels=LABELS, issiso=False)
                   for p, t in enumerate((t1, t2)))
    jet = (JettisonMapping(2.0, 4, 3, 1e-3, 2e-3),)
    return TimeVaryingFlightResponse(phases, (np.array([0.0, 2.0]), np.array([2.0, 2.5, 3.0])),
                                     (("mode1",), ("mode1",)), jet, "double-compatible", 1)


def _check_flight_figure(r, h, names):
    assert list(h.lines) == names + ["jettison"]
    assert len(h.axes) == len(names) and len(h.figure.axes) == len(names)  # one panel per output, no spare
    assert all(ax.figure is h.figure for ax in h.axes)
    for ax, n in zip(h.axes, names):
        i = r.output_labels.index(n)
        assert len(h.lines[n]) == len(r.phases)
        for line, p in zip(h.lines[n], r.phases):
            assert line.axes is ax
            assert np.array_equal(line.get_xydata(), np.column_stack([p.time, p.outputs[i]]))
        assert ax.get_ylabel() == (f"{n} (m)" if n[0] in "wu" else f"{n} (rad)")
        assert ax is h.axes[0] or ax.get_shared_x_axes().joined(ax, h.axes[0])  # one flight-time axis for all panels
    jets = h.lines["jettison"]
    assert isinstance(jets, tuple) and len(jets) == len(names) * len(r.jettisons)
    for line, ax in zip(jets, h.axes):
        assert line.axes is ax and np.allclose(line.get_xdata(), r.jettisons[0].time_s)
    assert h.axes[-1].get_xlabel() == "flight time (s)"
    assert all(ax.get_xlabel() == "" for ax in h.axes[:-1])
    assert h.axes[0].get_title() == ("Elastic flight response, frozen-time double-compatible plants "
                                     "interpolated (5 frozen points)")
    assert all(ax.get_title() == "" for ax in h.axes[1:])


def test_flight_response_plot_default_outputs(flight_result):
    """Default: every lateral displacement ``w_*`` (not wbar_vehicle, not rotations), data = the phases' rows."""
    h = flight_result.plot()
    _check_flight_figure(flight_result, h, ["w_nose", "w_cg"])
    plt.close(h.figure)


def test_flight_response_plot_given_outputs_and_axes(flight_result):
    """Named outputs on axes passed in: those axes are used, units by kind (m for w_/u_, rad otherwise)."""
    names = ["u_nose", "theta_nose", "w_cg"]
    fig, ax = plt.subplots(3, 1, sharex=True)
    h = flight_result.plot(outputs=names, axes=ax)
    assert h.figure is fig and list(h.axes) == list(ax)
    _check_flight_figure(flight_result, h, names)
    plt.close(fig)
    fig, ax = plt.subplots()  # a single output on a single axis
    h = flight_result.plot(outputs=["w_nose"], axes=[ax])
    assert h.figure is fig and h.axes == (ax,)
    _check_flight_figure(flight_result, h, ["w_nose"])
    with pytest.raises(FlexlvError, match="give 2 axes"):
        flight_result.plot(outputs=["w_nose", "w_cg"], axes=[ax])
    with pytest.raises(FlexlvError, match="unknown output 'w_tail'"):
        flight_result.plot(outputs=["w_tail"])
    plt.close(fig)


# ------------------------------------------------------------------ closed-loop figure
def _loop(t, scale):
    return SimpleNamespace(time=t, theta_cmd=scale * 0.02 * t, theta=scale * 0.015 * t ** 1.1,
                           delta=scale * 0.01 * np.cos(t))


@pytest.fixture(scope="module")
def closed_loop():
    t = np.linspace(0.0, 4.0, 9)
    a, ref = _loop(t, 1.0), _loop(np.linspace(0.5, 4.0, 6), 1.3)  # times off the sample indices
    mk = lambda reference, t_ref: TimeVaryingClosedLoop(t, a.theta_cmd, a.theta, a.delta, None,
                                                        np.array([0.0, 2.0, 4.0]), (), (), (), reference, t_ref)
    return mk(ref, 30.0), mk(None, None)


def _check_loop_figure(r, h):
    assert h.figure is not None and len(h.axes) == 2 and len(h.figure.axes) == 2
    assert all(ax.figure is h.figure for ax in h.axes)
    assert h.axes[0].get_shared_x_axes().joined(h.axes[0], h.axes[1])
    routes = [("time-varying", r)] + ([("frozen", r.reference)] if r.reference is not None else [])
    assert list(h.lines) == [k for k, _ in routes]
    for key, x in routes:
        err, dl = h.lines[key]
        assert err.axes is h.axes[0] and dl.axes is h.axes[1]
        assert np.allclose(err.get_xydata(), np.column_stack([x.time, np.degrees(x.theta_cmd - x.theta)]))
        assert np.allclose(dl.get_xydata(), np.column_stack([x.time, np.degrees(x.delta)]))
    names = ["time-varying"] + (["frozen at 30 s"] if r.reference is not None else [])
    for ax in h.axes:
        assert [t.get_text() for t in ax.get_legend().get_texts()] == names
    assert h.axes[0].get_ylabel() == "theta_cmd - theta (deg)"
    assert h.axes[1].get_ylabel() == "delta (deg)"
    assert h.axes[1].get_xlabel() == "flight time (s)" and h.axes[0].get_xlabel() == ""
    assert h.axes[0].get_title() == "Closed-loop flight on 3 frozen-time loops, interpolated"
    assert h.axes[1].get_title() == ""


def test_closed_loop_plot(closed_loop):
    """Tracking error and gimbal angle in degrees, the frozen-at-t_ref loop beside them, legends naming both."""
    with_ref, without = closed_loop
    for r in (with_ref, without):
        h = r.plot()
        _check_loop_figure(r, h)
        plt.close(h.figure)
    fig, ax = plt.subplots(1, 2, sharex=True)
    h = with_ref.plot(axes=ax)
    assert h.figure is fig and list(h.axes) == list(ax)
    _check_loop_figure(with_ref, h)
    with pytest.raises(FlexlvError, match="give 2 axes, got 3"):
        with_ref.plot(axes=[ax[0], ax[1], ax[0]])
    with pytest.raises(FlexlvError, match="give 2 axes, got 1"):
        with_ref.plot(axes=[ax[0]])
    plt.close(fig)


# ------------------------------------------------------------------ frozen pitch plants
@pytest.fixture(scope="module")
def frozen_models():
    v = flexlv.example_vehicle("paper_flight")
    return flight_models(v, [0.0, 40.0], n_modes=4)


def _same_plant(q, p):
    """``q`` equals ``p`` (pitch_plant's) in every field; the frequency response agrees too."""
    assert q.modal.n_modes == p.modal.n_modes and q.modal.n_rigid == p.modal.n_rigid == 1
    for f in ("freq_rad", "damp", "B", "C", "order"):
        a, b = np.asarray(getattr(q.modal, f)), np.asarray(getattr(p.modal, f))
        assert a.shape == b.shape and np.allclose(a, b, rtol=1e-9, atol=1e-12 * np.abs(b).max()), f
    assert q.modal.input_names == p.modal.input_names == ("delta",)
    assert q.modal.output_names == p.modal.output_names == ("theta_s", "q_s", "accel")
    assert q.modal.method == p.modal.method
    assert q.sensor_z_m == p.sensor_z_m and q.accel_z_m == p.accel_z_m
    assert np.isclose(q.mu, p.mu, rtol=1e-9) and np.isclose(q.accel_feedthrough, p.accel_feedthrough, rtol=1e-9)
    w = np.logspace(-1, 2.5, 25)
    fq, fp = q.system()(1j * w), p.system()(1j * w)
    assert np.abs(fq - fp).max() < 1e-9 * np.abs(fp).max()  # observed 6e-17
    assert q.modal.C[0, 0] > 0  # the rigid pitch mode: positive attitude at the sensor


def test_frozen_pitch_plants_equal_pitch_plant(frozen_models):
    """Each frozen plant is flexlv.pitch_plant of that time's model (defaults, and every argument given)."""
    fm = frozen_models
    default = frozen_pitch_plants(fm)
    assert len(default) == 2
    for k, q in enumerate(default):  # the defaults are pitch_plant's; every complete track (4) considered
        _same_plant(q, pitch_plant(fm.models[k], n_modes=3 + fm.tracking.complete_tracks().size))
    for k, q in enumerate(frozen_pitch_plants(fm, sensor_z=20.0, accel_z=25.0, bending_damping=0.02, n_modes=2)):
        _same_plant(q, pitch_plant(fm.models[k], sensor_z=20.0, accel_z=25.0, bending_damping=0.02, n_modes=5))


class _Flipped:
    """FlightModels whose aligned data has the rigid pitch mode's sign reversed (an eigenvector's sign is free)."""

    def __init__(self, fm, swap_rigid=False):
        self._fm, self._swap = fm, swap_rigid

    def __getattr__(self, name):
        return getattr(self._fm, name)

    def aligned_modal_data(self, *args, **kwargs):
        d = dict(self._fm.aligned_modal_data(*args, **kwargs))
        g, s = np.array(d["input_gain"]), np.array(d["output_shape"])
        if self._swap:  # rigid modes out of the documented order (transverse before axial)
            idx = [1, 0] + list(range(2, g.shape[1]))
            g, s = g[:, idx], s[:, :, idx]
            d["mode_labels"] = [d["mode_labels"][i] for i in idx]
        else:
            g[:, 2] *= -1.0
            s[:, :, 2] *= -1.0
        d["input_gain"], d["output_shape"] = g, s
        return d


def test_frozen_pitch_plants_fix_the_rigid_sign(frozen_models):
    """The rigid pitch mode's sign is fixed by the attitude at the sensor: a flipped eigenvector gives the same plant;
    rigid modes out of the vehicle's order are refused."""
    for q, p in zip(frozen_pitch_plants(_Flipped(frozen_models), n_modes=2),
                    frozen_pitch_plants(frozen_models, n_modes=2)):
        _same_plant(q, p)
    with pytest.raises(FlexlvError, match="three rigid modes"):
        frozen_pitch_plants(_Flipped(frozen_models, swap_rigid=True))


class _Edited(_Flipped):
    """FlightModels whose aligned data has one mode unseen by the attitude and rate sensors at some frozen times
    (a rotation node at the sensor) and, optionally, one time's gimbal gains scaled (units are arbitrary)."""

    def __init__(self, fm, label, unseen_at, gain_scale_at=None):
        super().__init__(fm)
        self._label, self._unseen, self._scale = label, unseen_at, gain_scale_at

    def aligned_modal_data(self, *args, **kwargs):
        d = dict(self._fm.aligned_modal_data(*args, **kwargs))
        g, s = np.array(d["input_gain"]), np.array(d["output_shape"])
        j = list(d["mode_labels"]).index(self._label)
        for k in self._unseen:
            s[k, :2, j] = 0.0  # the accelerometer row keeps seeing it
        if self._scale is not None:
            k, c = self._scale
            g[k] *= c
        d["input_gain"], d["output_shape"] = g, s
        return d


def test_frozen_pitch_plants_keep_the_modes_pitch_plant_keeps(frozen_models):
    """pitch_plant's rule at each frozen time (excited by the gimbal and seen by the attitude/rate sensors,
    relative to that time's largest coupling), a mode kept when it is coupled at any time."""
    fm = frozen_models
    labels = frozen_pitch_plants(fm, n_modes=4)[0].modal.mode_labels
    assert labels == ("rigid_pitch", "mode1", "mode2", "mode4")
    unseen = frozen_pitch_plants(_Edited(fm, "mode2", unseen_at=[0, 1]), n_modes=4)
    assert all(q.modal.mode_labels == ("rigid_pitch", "mode1", "mode4") for q in unseen)
    # seen at 40 s only, where the gains are 1e-14 of those at 0 s: the per-time relative rule still keeps it
    once = frozen_pitch_plants(_Edited(fm, "mode2", unseen_at=[0], gain_scale_at=(1, 1e-14)), n_modes=4)
    assert all(q.modal.mode_labels == labels for q in once)
