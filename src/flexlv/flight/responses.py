"""Flight responses on the frozen-time models, with the modal data interpolated between frozen points.

:func:`time_varying_flight_response` is the open-loop elastic response of a
vehicle in flight (the paper's ``delta = theta - gamma`` of the variable-mass
ascent; the thrust of the engines burning in each phase) on frozen-time modal
plants interpolated in time (:func:`~flexlv.flight.interpolated_response`),
over the whole flight.  :func:`compare_with_direct` measures it against the
direct integration of the time-varying FE model
(:func:`~flexlv.flight.direct_response`) for several frozen-point spacings;
:func:`time_varying_closed_loop` closes the attitude loop at every frozen time
and interpolates the closed-loop matrices.

Phases and the jettison
-----------------------
A jettison changes the topology: the frozen models before and after it have
different DoFs, modes and engines, so they cannot be interpolated into each
other.  The flight is split into phases at the jettison times; every phase has
its own frozen times, which include both of its ends: a phase ending at a
jettison ``t_j`` takes its last model at ``t_j - 1e-6 s`` (the vehicle before
the separation), the next phase its first at ``t_j`` (``Vehicle.at_time``
removes the parts jettisoned at or before ``t``).

The state is carried across the jettison by its physical meaning: the
elastic displacement and velocity of the pre-jettison modes, recovered on
the surviving parts' DoFs (``w_c = (R Phi_pre eta)|_core``), are projected on
the post-jettison elastic modes in the post-jettison mass metric,

    eta_post = (Phi_post^T M_post Phi_post)^-1 Phi_post^T M_post w_c        (same for eta'),

the M-orthogonal projection on the span of the retained modes.  It is exact
for any field in that span (a field made of post-jettison modes is mapped on
its own coefficients: a test), and it drops the rigid-body part of ``w_c``
relative to the core's own mass centre automatically (the elastic modes are
M-orthogonal to the rigid ones): the elastic outputs are measured from the
mean axis of the vehicle of each phase, so they may jump by a rigid-body
amount at the separation, as they physically do.  What the retained modes
cannot represent is lost; the mapping reports it as
:attr:`JettisonMapping.residual_fraction` (the M-norm of the unrepresented
part of the core's elastic displacement, relative to the whole).  The
separation impulse and the momentum the boosters take away are not modelled.

The floor of the interpolation error
------------------------------------
Frozen-time modal plants omit the terms of the moving mode shapes
(``q = Phi(t) eta`` gives ``2 Phi^T M Phi' eta' + ...``) and, in the balanced
states ``omega eta``, the term ``omega' eta``; both are of relative size
``~|M'| / (M omega)``, which the direct route keeps (see
:mod:`flexlv.flight.ltv`, :mod:`flexlv.flight.direct`).  Adding frozen points
removes the interpolation error, not these terms: the error versus the direct
route falls with the spacing down to that floor, plus the modal truncation
(``n_modes`` tracked modes against every FE mode) and Newmark's period error
``(omega h)^2 / 12`` of the direct route.

Measured on the paper flight vehicle (benchmarks/flight_responses.py; whole
flight in two phases, FEM plants with 30 tracked modes, dt 4 ms, thrust
ramped in over 2 s from rest; largest error over the lateral outputs relative
to each one's peak): 1.6e-2, 5.8e-3, 5.8e-3, 5.0e-3, 1.5e-3, 4.6e-4 with 11,
18, 33, 62, 122, 241 frozen points (spacing 20 .. 0.625 s; at 10 s and 20 s
the MAC tracking loses 4 and 1 of the 30 modes, left out).  The floor is not
reached at 0.625 s; the error sits in the first phase, where the draining
boosters make modes veer (with 10 modes the truncation alone is 1.2e-2 at the
gimbal, hence 30 by default).
"""

from __future__ import annotations

import time as _time
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np

from ..errors import FlexlvError
from ..plant import ModalPlant, modal_damping_coefficients, signal_name
from ..plots import FigureHandles
from ..response import DEFAULT_FLIGHT_DT_S, thrust_inputs
from .direct import direct_response
from .frozen import flight_models
from .ltv import frozen_modal_systems, interpolated_response

__all__ = ["JETTISON_PRE_S", "DEFAULT_HOLD_S", "DEFAULT_FROZEN_SPACING_S", "DEFAULT_N_MODES_RESPONSE", "JettisonMapping",
           "TimeVaryingFlightResponse", "InterpolationErrorStudy", "TimeVaryingClosedLoop", "phase_spans",
           "phase_frozen_times", "map_modal_state", "time_varying_flight_response", "compare_with_direct",
           "time_varying_closed_loop", "frozen_pitch_plants", "DEFAULT_RAMP_S", "INTERPOLATION_FLOOR_NOTE"]

#: The last frozen model of a phase ending at a jettison is taken this long before it (s).
JETTISON_PRE_S = 1e-6
#: Default spacing of the frozen points (s).
DEFAULT_FROZEN_SPACING_S = 5.0
#: Elastic modes in the frozen-time plants by default: on the paper flight vehicle 10 modes leave a
#: truncation error of 1.2 % of the peak at the gimbal against every FE mode, 30 modes 8e-4.
DEFAULT_N_MODES_RESPONSE = 30
#: Default hold of the interpolated matrices in interpolated_response (s).
DEFAULT_HOLD_S = 0.01
#: Tracks followed beyond the modes used (modes entering and leaving the set).
_TRACK_BUFFER = 6


def _f(x) -> float | None:
    x = float(x)
    return x if np.isfinite(x) else None


# ---------------------------------------------------------------- phases
def phase_spans(vehicle, t_start_s: float = 0.0, t_end_s: float | None = None) -> list[tuple[float, float, float]]:
    """Flight phases between jettisons within a window: ``(start, end, last model time)`` (s).

    Parameters
    ----------
    vehicle : Vehicle
        A vehicle in flight (``jettison_times_s``, ``flight_end_s``) or a static one (one phase).
    t_start_s, t_end_s : float
        The window (s); default the whole flight.

    Returns
    -------
    list of tuple
        ``(a, b, b_model)``: the phase spans ``[a, b]``; its last frozen model
        is at ``b_model = b - JETTISON_PRE_S`` when ``b`` is a jettison, else ``b``.

    Raises
    ------
    FlexlvError
        If the window is empty or outside the flight.

    Examples
    --------
    >>> import flexlv
    >>> [round(a, 2) for a, b, _ in phase_spans(flexlv.example_vehicle("paper_flight"))]
    [0.0, 101.77]
    """
    end = float(getattr(vehicle, "flight_end_s", np.inf))
    t1 = end if t_end_s is None else float(t_end_s)
    t0 = float(t_start_s)
    if not (np.isfinite(t0) and np.isfinite(t1)) or t0 < 0 or t1 > end + 1e-9 or t1 <= t0:
        raise FlexlvError(f"window [{t0:g}, {t1:g}] s: give 0 <= start < end <= the flight end "
                          f"{end:g} s" if np.isfinite(end) else f"window [{t0:g}, {t1:g}] s: give 0 <= start < end")
    cuts = [t for t in getattr(vehicle, "jettison_times_s", ()) if t0 < t < t1]
    edges = [t0, *cuts, t1]
    spans = []
    for a, b in zip(edges[:-1], edges[1:]):
        spans.append((a, b, b - JETTISON_PRE_S if b in cuts else b))
    # a window ending at a jettison: its parts are gone at that instant, so the last model is just before it
    # (it was the jettison instant itself until the mutation triage found it).  Exact, as the cuts above: a jettison
    # a hair before t1 is a cut, and one a hair after leaves the vehicle at t1 whole
    if t1 in getattr(vehicle, "jettison_times_s", ()):  # pragma: no mutate
        spans[-1] = (spans[-1][0], t1, t1 - JETTISON_PRE_S)  # pragma: no mutate
    return spans


def phase_frozen_times(a_s: float, b_model_s: float, spacing_s: float | None = None, times_s=None) -> np.ndarray:
    """Frozen times of one phase: its two ends and every ``spacing_s`` (or the given times) in between (s).

    Parameters
    ----------
    a_s, b_model_s : float
        First and last model times of the phase (s).
    spacing_s : float, optional
        Uniform spacing (s): ``ceil((b - a) / spacing) + 1`` equally spaced points.
    times_s : array_like, optional
        Explicit frozen times (s); those strictly inside the phase are kept.

    Returns
    -------
    ndarray

    Raises
    ------
    FlexlvError
        If the spacing is not positive.
    """
    if times_s is not None:
        t = np.asarray(times_s, dtype=float)
        inner = t[(t > a_s + 1e-9) & (t < b_model_s - 1e-9)]
        return np.unique(np.r_[a_s, inner, b_model_s])
    spacing = DEFAULT_FROZEN_SPACING_S if spacing_s is None else float(spacing_s)
    if not np.isfinite(spacing) or spacing <= 0:
        raise FlexlvError(f"spacing_s (frozen-point spacing) must be a positive time (s), got {spacing_s!r}")
    n = int(np.ceil((b_model_s - a_s) / spacing - 1e-9)) + 1
    return np.linspace(a_s, b_model_s, max(n, 2))


def _tracked_shapes(fm, k: int, n_modes: int, rigid: bool = False) -> tuple[np.ndarray, tuple[str, ...]]:
    """Recovered (part DoF) shapes of the modes aligned_modal_data uses at frozen time k (rigid first if asked)."""
    tracks = fm.tracking.complete_tracks()[:n_modes]
    b, m = fm.bases[k], fm.models[k]
    cols = fm.tracking.index[k, tracks] + b.n_rigid
    Phi = b.shapes[:, cols] * fm.tracking.signs[k, tracks]
    if rigid:
        Phi = np.hstack([b.shapes[:, :b.n_rigid], Phi])
    return np.asarray(m.recovery @ Phi), tuple(fm.labels[t] for t in tracks)


@dataclass(frozen=True)
class JettisonMapping:
    """How the elastic state crossed a jettison (see the module docstring).

    Attributes
    ----------
    time_s : float
        Jettison time (s).
    n_modes_before, n_modes_after : int
        Elastic modes of the plants before and after.
    residual_fraction : float
        M-norm of the core's elastic displacement at the jettison that the
        post-jettison modes cannot represent, relative to its M-norm (0: the
        displacement is carried exactly).
    residual_fraction_velocity : float
        The same for the elastic velocity.
    """

    time_s: float
    n_modes_before: int
    n_modes_after: int
    residual_fraction: float
    residual_fraction_velocity: float

    def to_json(self) -> dict:
        """Plain-JSON fields."""
        return dict(time_s=float(self.time_s), n_modes_before=int(self.n_modes_before),
                    n_modes_after=int(self.n_modes_after), residual_fraction=_f(self.residual_fraction),
                    residual_fraction_velocity=_f(self.residual_fraction_velocity))


def map_modal_state(pre_shapes, pre_labels, post_shapes, post_labels, post_mass, post_rigid, eta, etadot):
    """Carry modal coordinates across a change of topology by mass-weighted projection.

    ``w = (Phi_pre eta)`` restricted to the surviving DoFs is projected on
    the post modes: ``eta_post = (Phi^T M Phi)^-1 Phi^T M w`` (and ``eta'``
    likewise).  Exact for any field in the span of the post modes.

    Parameters
    ----------
    pre_shapes : ndarray (n_pre_dofs, n_pre)
        Modes before, on physical DoFs named ``pre_labels``.
    pre_labels : sequence of str
        DoF labels of the rows of ``pre_shapes``.
    post_shapes : ndarray (n_post_dofs, n_post)
        Elastic modes after, on physical DoFs named ``post_labels`` (all of them among ``pre_labels``).
    post_labels : sequence of str
    post_mass : array_like or sparse (n_post_dofs, n_post_dofs)
        Mass matrix of the post DoFs (kg, kg m^2).
    post_rigid : ndarray (n_post_dofs, n_rigid)
        Rigid modes after (to measure the elastic part of the carried field).
    eta, etadot : ndarray (n_pre,)
        Modal displacement (kg^0.5 m) and velocity before.

    Returns
    -------
    eta_post, etadot_post : ndarray (n_post,)
    residuals : tuple of float
        Fraction (M-norm) of the elastic displacement and of the elastic
        velocity that the post modes do not represent.

    Raises
    ------
    FlexlvError
        If a surviving DoF is missing before the jettison.
    """
    index = {lab: i for i, lab in enumerate(pre_labels)}
    missing = [lab for lab in post_labels if lab not in index]
    if missing:
        raise FlexlvError(f"jettison state mapping: DoF {missing[0]!r} after the jettison has no counterpart "
                          f"before it; the surviving parts must keep their mesh")
    rows = np.array([index[lab] for lab in post_labels])
    M = post_mass
    Phi = np.asarray(post_shapes)
    MPhi = np.asarray(M @ Phi)
    G = Phi.T @ MPhi
    MTg = np.asarray(M @ post_rigid)
    out, res = [], []
    for x in (eta, etadot):
        w = np.asarray(pre_shapes)[rows] @ np.asarray(x, dtype=float)
        # elastic part relative to the surviving vehicle's own rigid motion
        w_el = w - post_rigid @ np.linalg.solve(post_rigid.T @ MTg, MTg.T @ w)
        c = np.linalg.solve(G, MPhi.T @ w)
        r = w_el - Phi @ c
        norm = float(np.sqrt(max(w_el @ np.asarray(M @ w_el), 0.0)))
        res.append(float(np.sqrt(max(r @ np.asarray(M @ r), 0.0))) / norm if norm > 0 else 0.0)
        out.append(c)
    return out[0], out[1], tuple(res)


# ------------------------------------------------------------- open loop
def _flight_delta(vehicle, T, trajectory):
    from ..trajectory import ascent
    if trajectory is None:
        return ascent(T, vehicle=vehicle).delta
    t, d = np.asarray(trajectory.t, dtype=float), np.asarray(trajectory.delta, dtype=float)
    if T[0] < t[0] - 1e-9 or T[-1] > t[-1] + 1e-9:
        raise FlexlvError(f"trajectory spans [{t[0]:g}, {t[-1]:g}] s, shorter than the response "
                          f"[{T[0]:g}, {T[-1]:g}] s; give a trajectory over the whole window")
    return np.interp(T, t, d)


def _window_grid(t0: float, t1: float, dt_s: float) -> np.ndarray:
    """Uniform grid from t0 to t1 with the step closest to dt_s not above it (s).

    Uniform to the last step: interpolated_response then re-uses one
    discretisation per hold block (a grid with one odd step is re-discretised at every step).
    """
    if not np.isfinite(dt_s) or dt_s <= 0:
        raise FlexlvError(f"dt_s (time step) must be positive, got {dt_s!r} s")
    n = max(int(np.ceil((t1 - t0) / dt_s - 1e-9)), 1)
    return np.linspace(t0, t1, n + 1)


def _displacement_outputs(outputs, vehicle) -> list[str]:
    outs = list(vehicle.study_settings().flight_outputs if outputs is None else
                [outputs] if isinstance(outputs, str) else outputs)
    bad = [o for o in outs if o.split("_")[0].endswith(("dot", "ddot"))]
    if bad:
        raise FlexlvError(f"outputs: {bad[0]!r} is a rate or acceleration; the frozen modal plants of the "
                          f"time-varying response give displacement outputs (w_, u_, theta_)")
    return outs


def _phase_plants(vehicle, ftimes, method, inputs, outputs, damping, n_modes):
    try:
        fm = flight_models(vehicle, ftimes, method=method, n_modes=n_modes + _TRACK_BUFFER)
    except FlexlvError:  # a small model: track only the modes used (raises again if it has too few)
        fm = flight_models(vehicle, ftimes, method=method, n_modes=n_modes)
    # a track lost between two frozen points (far apart) is left out: fewer modes, reported
    n_use = min(n_modes, fm.tracking.complete_tracks().size)
    data = fm.aligned_modal_data(inputs, outputs, n_modes=n_use, rigid_body=False)
    times, systems = frozen_modal_systems(data, inputs, [signal_name(o) for o in outputs], damping)
    return fm, times, systems, n_use


@dataclass(frozen=True, eq=False)
class TimeVaryingFlightResponse:
    """Elastic flight response on interpolated frozen-time plants (see :func:`time_varying_flight_response`).

    Attributes
    ----------
    phases : tuple of control.TimeResponseData
        One response per flight phase (inputs: the thrust components of the
        engines of that phase, N; outputs by name, m or rad; states the
        modal ``[omega eta; eta']`` of that phase's tracked modes).
    frozen_times_s : tuple of ndarray
        Frozen times of each phase (s).
    mode_labels : tuple of tuple of str
        Tracked modes of each phase.
    jettisons : tuple of JettisonMapping
        The state mapping at each jettison between phases.
    method : str
        Structural model of the frozen times.
    n_modes : int
        Elastic modes per phase.
    """

    phases: tuple
    frozen_times_s: tuple
    mode_labels: tuple
    jettisons: tuple
    method: str
    n_modes: int

    @property
    def output_labels(self) -> list[str]:
        return list(self.phases[0].output_labels)

    @property
    def time(self) -> np.ndarray:
        """Concatenated time (s); a jettison instant appears twice (before, after)."""
        return np.concatenate([p.time for p in self.phases])

    @property
    def outputs(self) -> np.ndarray:
        """Concatenated outputs (n_outputs, n_times), rows in :attr:`output_labels` order."""
        return np.hstack([p.outputs.reshape(len(self.output_labels), -1) for p in self.phases])

    def response(self) -> control.TimeResponseData:
        """The phases concatenated (outputs only) as one python-control response."""
        # issiso: python-control cannot tell without inputs ("Can't determine if system is SISO"), so every call
        # raised until the mutation triage found it
        return control.TimeResponseData(self.time, self.outputs, output_labels=self.output_labels,
                                         issiso=False,  # pragma: no mutate
                                         title="Time-varying flight response (frozen-time plants, interpolated)")

    def peak(self) -> dict:
        """Largest absolute value of each output over the flight."""
        return {n: float(np.abs(y).max()) for n, y in zip(self.output_labels, self.outputs)}

    def to_json(self) -> dict:
        """Plain-JSON summary: phases, frozen times, modes, output peaks, jettison mappings."""
        return dict(method=self.method, n_modes=int(self.n_modes),
                    phases=[dict(t_start_s=float(p.time[0]), t_end_s=float(p.time[-1]), n_times=int(p.time.size),
                                 inputs=list(p.input_labels), frozen_times_s=[float(t) for t in ft],
                                 mode_labels=list(ml),
                                 peak={n: float(np.abs(y).max()) for n, y in
                                       zip(p.output_labels, p.outputs.reshape(len(p.output_labels), -1))})
                            for p, ft, ml in zip(self.phases, self.frozen_times_s, self.mode_labels)],
                    peak=self.peak(), jettisons=[j.to_json() for j in self.jettisons])

    def plot(self, outputs: Sequence[str] | None = None, axes=None) -> FigureHandles:
        """The outputs versus flight time, one panel per output, jettisons marked.

        Parameters
        ----------
        outputs : sequence of str, optional
            Output names (default: every lateral displacement ``w_*``).
        axes : sequence of Axes, optional
            One per output.

        Returns
        -------
        FigureHandles
            ``lines``: one entry per output name, ``"jettison"``.
        """
        import matplotlib.pyplot as plt
        names = [o for o in self.output_labels if o.startswith("w_") and o != "wbar_vehicle"] \
            if outputs is None else list(outputs)
        unknown = [n for n in names if n not in self.output_labels]
        if unknown:
            raise FlexlvError(f"plot: unknown output {unknown[0]!r}; outputs are {', '.join(self.output_labels)}")
        if axes is None:
            fig, ax = plt.subplots(len(names), 1, sharex=True, figsize=(8, 1.8 * len(names) + 1), squeeze=False)
            axes = list(ax[:, 0])
        else:
            axes = list(np.ravel(axes))
            if len(axes) != len(names):
                raise FlexlvError(f"plot: give {len(names)} axes (one per output), got {len(axes)}")
            fig = axes[0].figure
        lines, jet = {}, []
        for ax, n in zip(axes, names):
            i = self.output_labels.index(n)
            lines[n] = tuple(ax.plot(p.time, p.outputs.reshape(len(self.output_labels), -1)[i], lw=0.8,
                                     color="C0")[0] for p in self.phases)
            for j in self.jettisons:
                jet.append(ax.axvline(j.time_s, color="0.5", ls="--", lw=0.8))
            ax.set_ylabel(f"{n} (m)" if n.startswith(("w_", "u_")) else f"{n} (rad)")
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("flight time (s)")
        axes[0].set_title(f"Elastic flight response, frozen-time {self.method} plants interpolated "
                          f"({sum(len(t) for t in self.frozen_times_s)} frozen points)")
        lines["jettison"] = tuple(jet)
        return FigureHandles(fig, tuple(axes), lines)


def time_varying_flight_response(vehicle, times_s=None, method: str = "double-compatible", outputs=None,
                                 damping=None, dt_s: float = DEFAULT_FLIGHT_DT_S, trajectory=None,
                                 n_modes: int = DEFAULT_N_MODES_RESPONSE, *, spacing_s: float | None = None,
                                 window_s: tuple[float, float] | None = None, delta=None, time=None,
                                 hold_s: float | None = None) -> TimeVaryingFlightResponse:
    """Open-loop elastic flight response on frozen-time plants interpolated between frozen points.

    The thrust of every engine burning in a phase, inclined by the gimbal
    angle ``delta(t)`` (default the paper's ``theta - gamma`` of the
    variable-mass ascent), drives per phase the flexible modal plants of the
    frozen times (modes tracked by MAC and sign-aligned,
    :meth:`FlightModels.aligned_modal_data`), interpolated linearly in time
    (:func:`interpolated_response`).  At a jettison the elastic state is
    mapped onto the new modes (module docstring).  Starts from rest.

    Parameters
    ----------
    vehicle : Vehicle
        Vehicle in flight (``at_time``) or a static vehicle.
    times_s : array_like, optional
        Frozen times (s); the ends of every phase are added.  Default: every
        ``spacing_s`` in each phase.
    method : str
        Structural model of the frozen times (``"fem"``, ``"double-compatible"``, ...).
    outputs : sequence of str, optional
        Displacement outputs (default the vehicle's ``study_settings().flight_outputs``).
    damping : float or sequence, optional
        Modal damping ratio of the elastic modes (default the vehicle's ``flight_damping``).
    dt_s : float
        Time step (s).
    trajectory : Ascent, optional
        Source of ``delta`` (default :func:`flexlv.ascent` of the vehicle on the grid).
    n_modes : int
        Elastic modes per phase (the first tracks complete through the phase).
    spacing_s : float, optional
        Frozen-point spacing (s) when ``times_s`` is not given (default 5 s).
    window_s : (float, float), optional
        Start and end of the response (s); default the whole flight.
    delta : array_like, optional
        Your gimbal angle (rad) on ``time`` instead of the trajectory's.
    time : array_like, optional
        Uniform time grid (s) of ``delta``.
    hold_s : float, optional
        Hold the interpolated matrices over blocks of this duration (s;
        :func:`interpolated_response`): default :data:`DEFAULT_HOLD_S` (the
        modal blocks of A commute, so only ``B(t) u`` is held, an O(hold^2)
        error: on the paper flight vehicle the output peaks change by 1e-6
        relative against re-evaluating at every step, 4 x faster); ``0``:
        re-evaluate at every step.

    Returns
    -------
    TimeVaryingFlightResponse

    Raises
    ------
    FlexlvError
        For bad frozen times, window, outputs (rate outputs) or histories,
        or fewer than ``n_modes`` modes tracked through a phase.
    """
    hold_s = DEFAULT_HOLD_S if hold_s is None else (None if hold_s == 0 else hold_s)
    if (delta is None) != (time is None):
        raise FlexlvError("delta and time go together: give both (your gimbal angle and its grid) or neither")
    if delta is not None:
        T_all = np.asarray(time, dtype=float)
        d_all = np.asarray(delta, dtype=float)
        if d_all.shape != T_all.shape or T_all.ndim != 1 or T_all.size < 2:
            raise FlexlvError(f"delta must have one value per sample of time ({T_all.size}), got {d_all.shape}")
        window = (float(T_all[0]), float(T_all[-1]))
    else:
        window = (0.0, float(getattr(vehicle, "flight_end_s", None) or trajectory.t[-1])) if window_s is None \
            else (float(window_s[0]), float(window_s[1]))
    spans = phase_spans(vehicle, *window)
    if delta is None:
        T_all = _window_grid(*window, dt_s)
        d_all = _flight_delta(vehicle, T_all, trajectory)
    at_time = getattr(vehicle, "at_time", lambda t: vehicle)
    v0 = at_time(spans[0][0])
    outs = _displacement_outputs(outputs, v0)
    damping = v0.study_settings().flight_damping if damping is None else damping
    phases, ftimes_all, labels_all, mappings = [], [], [], []
    prev = None  # (fm, final state, labels, n_modes) of the previous phase
    dt = float(np.mean(np.diff(T_all)))
    for a, b, b_model in spans:
        if len(spans) == 1 and delta is not None:
            T = T_all  # your grid as it is
        else:
            # a uniform grid per phase: one step, one discretisation per hold block in interpolated_response
            T = _window_grid(a, b, dt)
        d = np.interp(T, T_all, d_all)
        va = at_time(a)
        U, names = thrust_inputs(va, d)
        ftimes = phase_frozen_times(a, b_model, spacing_s, times_s)
        fm, times, systems, n_use = _phase_plants(vehicle, ftimes, method, list(names), outs, damping, n_modes)
        states = systems[0].state_labels
        x0 = np.zeros(len(states))
        if prev is not None:
            x0, mapping = _carry_state(prev, fm, states, n_use, a)
            mappings.append(mapping)
        r = interpolated_response(times, systems, T, U, x0, outside="hold", hold_s=hold_s)
        phases.append(r)
        ftimes_all.append(times)
        labels_all.append(tuple(fm.labels[t] for t in fm.tracking.complete_tracks()[:n_use]))
        prev = (fm, r.states[:, -1], states, n_use)
    return TimeVaryingFlightResponse(tuple(phases), tuple(ftimes_all), tuple(labels_all), tuple(mappings),
                                     method, int(n_modes))


def _modal_coordinates(x: np.ndarray, states: Sequence[str], labels: Sequence[str], freq: np.ndarray):
    """eta, eta' of modal-plant states ``[omega eta; eta']`` named by mode labels."""
    pos = {s: i for i, s in enumerate(states)}
    eta = np.array([x[pos[f"omega_eta_{lab}"]] / w for lab, w in zip(labels, freq)])
    etadot = np.array([x[pos[f"etadot_{lab}"]] for lab in labels])
    return eta, etadot


def _carry_state(prev, fm_post, post_states, n_modes, t_j):
    fm_pre, x_end, pre_states, n_pre = prev
    k = fm_pre.n_times - 1
    pre_shapes, pre_labels = _tracked_shapes(fm_pre, k, n_pre)
    freq_pre = fm_pre.freq_rad[k, fm_pre.tracking.complete_tracks()[:n_pre]]
    eta, etadot = _modal_coordinates(x_end, pre_states, pre_labels, freq_pre)
    post_shapes, post_labels = _tracked_shapes(fm_post, 0, n_modes)
    b = fm_post.bases[0]
    rigid = np.asarray(fm_post.models[0].recovery @ b.shapes[:, :b.n_rigid])
    e_post, ed_post, res = map_modal_state(pre_shapes, fm_pre.models[k].parts.dof_labels(), post_shapes,
                                           fm_post.models[0].parts.dof_labels(), fm_post.models[0].parts.M,
                                           rigid, eta, etadot)
    freq_post = fm_post.freq_rad[0, fm_post.tracking.complete_tracks()[:n_modes]]
    pos = {s: i for i, s in enumerate(post_states)}
    x0 = np.zeros(len(post_states))
    for lab, w, e, ed in zip(post_labels, freq_post, e_post, ed_post):
        x0[pos[f"omega_eta_{lab}"]] = w * e
        x0[pos[f"etadot_{lab}"]] = ed
    return x0, JettisonMapping(float(t_j), len(pre_labels), len(post_labels), res[0], res[1])


# ------------------------------------------------- against the direct route
#: Default ramp of the thrust at the start of each window of compare_with_direct (s).
DEFAULT_RAMP_S = 2.0
#: What bounds the agreement from below, stated with every study.
INTERPOLATION_FLOOR_NOTE = (
    "the error falls with the frozen spacing down to a floor that is no interpolation error: frozen modal "
    "plants omit the terms of the moving mode shapes (2 Phi^T M Phi' eta', relative size ~|M'|/(M omega)) and "
    "omega' eta of the balanced states, which the direct M(t) integration keeps; the modal truncation "
    "(n_modes tracked modes against every FE mode) and the direct route's Newmark period error (omega h)^2/12 "
    "add to it")


@dataclass(frozen=True, eq=False)
class InterpolationErrorStudy:
    """The interpolated frozen-time response against the direct time-varying FE integration (:func:`compare_with_direct`).

    Attributes
    ----------
    spacings_s : tuple of float
        Frozen-point spacing of each row (s).
    n_points : tuple of int
        Frozen points of each row, all windows together.
    errors : ndarray, shape (n_rows, n_outputs)
        Largest ``|y_interp - y_direct|`` over every window, relative to the
        peak ``|y_direct|`` of that output in that window.
    output_labels : tuple of str
    windows_s : tuple of (float, float)
        The windows compared (s), each within one flight phase; each run starts from rest at its start.
    dt_s : float
        Time step of both routes (s).
    method : str
        Structural model of the frozen plants.
    n_modes : int
        Elastic modes of the frozen plants.
    update_dt_s : float
        FE-model update interval of the direct route (s).
    direct_time_s : float
        Wall time of the direct route, all windows (s).
    interpolated_time_s : tuple of float
        Wall time of each row's frozen models, plants and interpolated runs (s).
    peaks : dict
        Peak ``|y_direct|`` of each output over the windows (m or rad).
    n_modes_used : tuple of int
        Elastic modes of each row's plants (fewest over the windows): below
        ``n_modes`` when frozen points so far apart lose a track by MAC.
    floor_note : str
        What bounds the agreement from below.
    """

    spacings_s: tuple
    n_points: tuple
    errors: np.ndarray
    output_labels: tuple
    windows_s: tuple
    dt_s: float
    method: str
    n_modes: int
    update_dt_s: float
    direct_time_s: float
    interpolated_time_s: tuple
    peaks: dict
    n_modes_used: tuple = ()
    floor_note: str = INTERPOLATION_FLOOR_NOTE

    @property
    def max_errors(self) -> np.ndarray:
        """Largest error over the outputs, per row."""
        return self.errors.max(axis=1)

    @property
    def rows(self) -> list[dict]:
        """One dict per row: ``n_points``, ``spacing_s``, ``max_error`` per output, ``time_s``."""
        used = self.n_modes_used or (self.n_modes,) * len(self.n_points)
        return [dict(n_points=int(n), spacing_s=float(s), n_modes_used=int(u),
                     max_error={o: float(e) for o, e in zip(self.output_labels, err)}, time_s=float(t))
                for n, s, u, err, t in zip(self.n_points, self.spacings_s, used, self.errors, self.interpolated_time_s)]

    def to_json(self) -> dict:
        """Plain-JSON table and settings."""
        return dict(rows=self.rows, output_labels=list(self.output_labels),
                    windows_s=[[float(a), float(b)] for a, b in self.windows_s], dt_s=float(self.dt_s),
                    method=self.method, n_modes=int(self.n_modes), update_dt_s=float(self.update_dt_s),
                    direct_time_s=float(self.direct_time_s), peaks={k: float(v) for k, v in self.peaks.items()},
                    floor_note=self.floor_note)

    def plot(self, ax=None) -> FigureHandles:
        """Error versus the number of frozen points (log-log), one line per output.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional

        Returns
        -------
        FigureHandles
            ``lines``: one entry per output name.
        """
        import matplotlib.pyplot as plt
        if ax is None:
            fig, ax = plt.subplots(figsize=(6.5, 4.5))
        else:
            fig = ax.figure
        lines = {}
        for j, name in enumerate(self.output_labels):
            lines[name] = tuple(ax.loglog(self.n_points, self.errors[:, j], marker="o", lw=1.0, label=name))
        ax.set_xlabel("frozen points (all windows)")
        ax.set_ylabel("max |interpolated - direct| / peak")
        windows = ", ".join(f"{a:g}-{b:g} s" for a, b in self.windows_s)
        ax.set_title(f"Frozen-time {self.method} plants ({self.n_modes} modes) vs direct M(t) FE\n"
                     f"windows {windows}, dt {self.dt_s * 1e3:g} ms", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        return FigureHandles(fig, (ax,), lines)


def compare_with_direct(vehicle, spacings_s: Sequence[float] = (20.0, 10.0, 5.0, 2.5), windows_s=None,
                        dt_s: float = 4e-3, method: str = "fem", outputs=None, damping=None,
                        n_modes: int = DEFAULT_N_MODES_RESPONSE, update_dt_s: float = 1.0,
                        hold_s: float | None = None, trajectory=None,
                        ramp_s: float = DEFAULT_RAMP_S) -> InterpolationErrorStudy:
    """The interpolated frozen-time response against the direct integration of M(t), for several spacings.

    In each window (split at the jettisons: the direct route runs one phase
    at a time) both routes start from rest under the same thrust (the
    engines of that phase inclined by the trajectory's ``delta``):
    :func:`~flexlv.flight.direct_response` on the FE model (updated every
    ``update_dt_s``) once, and :func:`interpolated_response` on frozen
    plants every ``spacing_s`` (both ends of each window included) per row.

    Parameters
    ----------
    vehicle : Vehicle
        Vehicle in flight or static.
    spacings_s : sequence of float
        Frozen-point spacings (s), one row each.
    windows_s : sequence of (float, float), optional
        Windows (s); default the whole flight (one per phase).
    dt_s : float
        Time step of both routes (s); 4 ms by default (with the ramped thrust
        the direct route's result changes by 1e-5 of the peak from 4 to 1 ms
        on the paper flight vehicle, 40-50 s).
    method : str
        Structural model of the frozen plants (default ``"fem"``: the
        direct route's model, so that the difference is the frozen-time
        modal approximation, not the model reduction).
    outputs : sequence of str, optional
        Displacement outputs (default the lateral ``w_*`` of the vehicle's
        ``flight_outputs``: the axial ones ring the axial modes that Newmark
        does not resolve at a few ms).
    damping : float, optional
        Modal damping ratio (default the vehicle's ``flight_damping``).
    n_modes : int
        Elastic modes of the frozen plants.
    update_dt_s : float
        FE-model update interval of the direct route (s).
    hold_s : float, optional
        As :func:`time_varying_flight_response`.
    trajectory : Ascent, optional
        Source of ``delta`` (default the ascent of the vehicle).
    ramp_s : float
        The thrust of each window is ramped in from zero over this time (s,
        ``(1 - cos) / 2``; 0 for a step).  Both routes start from rest; a
        step would ring every mode for seconds, and the direct route's
        Newmark period error ``(omega h)^2 / 12`` on that ringing (a phase
        drift of 5 % of the ringing at 6 Hz after 2.6 s at 2 ms) would
        hide the interpolation error.

    Returns
    -------
    InterpolationErrorStudy

    Raises
    ------
    FlexlvError
        For bad windows, spacings or outputs.
    """
    from ..trajectory import ascent
    hold_s = DEFAULT_HOLD_S if hold_s is None else (None if hold_s == 0 else hold_s)
    spacings = [float(s) for s in np.atleast_1d(spacings_s)]
    if not spacings or any(not np.isfinite(s) or s <= 0 for s in spacings):
        raise FlexlvError(f"spacings_s must be positive frozen-point spacings (s), got {spacings_s!r}")
    end = float(getattr(vehicle, "flight_end_s", None) or (trajectory.t[-1] if trajectory is not None else 0.0))
    wins = [(0.0, end)] if windows_s is None else [(float(a), float(b)) for a, b in windows_s]
    pieces = [p for a, b in wins for p in phase_spans(vehicle, a, b)]
    at_time = getattr(vehicle, "at_time", lambda t: vehicle)
    v0 = at_time(pieces[0][0])
    outs = [o for o in v0.study_settings().flight_outputs if o.startswith("w_")] if outputs is None else \
        _displacement_outputs(outputs, v0)
    damping = v0.study_settings().flight_damping if damping is None else damping
    t_last = max(b for _, b, _ in pieces)
    if trajectory is None:
        T_traj = _window_grid(0.0, t_last, dt_s)
        trajectory = ascent(T_traj, vehicle=vehicle)
    runs = []
    t_direct = 0.0
    for a, b, b_model in pieces:
        T = _window_grid(a, b, dt_s)
        U, names = thrust_inputs(at_time(a), _flight_delta(vehicle, T, trajectory))
        if ramp_s > 0:  # from rest: a thrust step would ring every mode, and Newmark's period error with it
            U = U * np.where(T - a < ramp_s, 0.5 * (1.0 - np.cos(np.pi * (T - a) / ramp_s)), 1.0)
        t0 = _time.perf_counter()
        ref = direct_response(lambda t, bm=b_model: at_time(min(t, bm)), T, U, outs, damping=damping,
                              update_dt_s=update_dt_s)
        t_direct += _time.perf_counter() - t0
        runs.append((a, b, b_model, T, U, names, np.asarray(ref.outputs).reshape(len(outs), -1)))
    errors, n_points, times, n_used = [], [], [], []
    for spacing in spacings:
        t0 = _time.perf_counter()
        err, n, used = np.zeros(len(outs)), 0, n_modes
        for a, b, b_model, T, U, names, Yd in runs:
            ftimes = phase_frozen_times(a, b_model, spacing)
            _, tk, systems, n_use = _phase_plants(vehicle, ftimes, method, list(names), outs, damping, n_modes)
            used = min(used, n_use)
            r = interpolated_response(tk, systems, T, U, outside="hold", hold_s=hold_s, return_states=False)
            Y = np.asarray(r.outputs).reshape(len(outs), -1)
            err = np.maximum(err, np.abs(Y - Yd).max(axis=1) / np.abs(Yd).max(axis=1))
            n += tk.size
        times.append(_time.perf_counter() - t0)
        errors.append(err)
        n_points.append(n)
        n_used.append(used)
    peaks = {o: float(max(np.abs(r[6][i]).max() for r in runs)) for i, o in enumerate(outs)}
    return InterpolationErrorStudy(tuple(spacings), tuple(n_points), np.array(errors), tuple(signal_name(o) for o in outs),
                                   tuple((a, b) for a, b, _ in pieces), float(dt_s), method, int(n_modes),
                                   float(update_dt_s), t_direct, tuple(times), peaks, tuple(n_used))


# --------------------------------------------------------------- closed loop
def frozen_pitch_plants(fm, sensor_z: float = 15.0, accel_z: float | None = None, bending_damping: float = 0.005,
                        n_modes: int | None = None) -> list:
    """Pitch plants (:class:`flexlv.PitchPlant`) at the frozen times with one state set: tracked, sign-aligned modes.

    The plant of :func:`flexlv.pitch_plant` (rigid pitch plus the bending
    modes the gimbal excites and the sensors see), built from
    :meth:`FlightModels.aligned_modal_data` so that its states mean the same
    at every time: the tracked elastic modes coupled at any frozen time, in
    track order; the rigid pitch mode's sign fixed by a positive attitude
    at the sensor.

    Parameters
    ----------
    fm : FlightModels
        Frozen-time models of one phase.
    sensor_z : float
        Attitude and rate sensor station (m, on the main part).
    accel_z : float, optional
        Accelerometer station (default the sensor's).
    bending_damping : float
        Modal damping ratio of the bending modes.
    n_modes : int, optional
        Elastic tracks considered (default every complete track).

    Returns
    -------
    list of PitchPlant

    Raises
    ------
    FlexlvError
        If a sensor station is unknown or the models lack the three rigid modes.
    """
    from ..pitch_plant import PitchPlant
    accel_z = sensor_z if accel_z is None else accel_z
    outs = [f"theta_z{sensor_z:g}", f"thetadot_z{sensor_z:g}", f"wddot_z{accel_z:g}"]
    complete = fm.tracking.complete_tracks().size
    n = complete if n_modes is None else min(int(n_modes), complete)
    data = fm.aligned_modal_data(["delta"], outs, n_modes=n, rigid_body=True)
    labels = list(data["mode_labels"])
    if data["n_rigid"] != 3 or labels[:3] != ["rigid_axial", "rigid_transverse", "rigid_pitch"]:
        raise FlexlvError("the pitch plants need models with the vehicle's three rigid modes")
    gain, shape = data["input_gain"], data["output_shape"]
    coupling = np.abs(gain[:, :, 0]) * np.linalg.norm(shape[:, :2], axis=1)  # (n_k, n_m)
    coupled = np.any(coupling > 1e-12 * coupling.max(axis=1, keepdims=True), axis=0)
    keep = [2] + [j for j in range(3, len(labels)) if coupled[j]]
    plants = []
    for k in range(data["times_s"].size):
        sign = np.ones(len(keep))
        sign[0] = 1.0 if shape[k, 0, 2] >= 0 else -1.0
        freq = data["freq_rad"][k, keep].copy()
        freq[0] = 0.0
        damp = modal_damping_coefficients(freq, 1, bending_damping)
        mp = ModalPlant(freq_rad=freq, damp=damp, B=gain[k][keep] * sign[:, None], C=shape[k][:, keep] * sign,
                        order=np.asarray(data["output_order"]), n_rigid=1, input_names=("delta",),
                        output_names=("theta_s", "q_s", "accel"), mode_labels=tuple(labels[j] for j in keep),
                        method=fm.method)
        accel_ff = float(shape[k, 2, 1] * gain[k, 1, 0])
        mu = -float(shape[k, 0, 2] * gain[k, 2, 0])
        plants.append(PitchPlant(mp, accel_ff, mu, float(sensor_z), float(accel_z)))
    return plants


@dataclass(frozen=True, eq=False)
class TimeVaryingClosedLoop:
    """Closed-loop flight on interpolated frozen-time closed loops (:func:`time_varying_closed_loop`).

    Attributes
    ----------
    time : ndarray
        Time (s).
    theta_cmd, theta, delta : ndarray
        Commanded and sensed attitude, gimbal angle (rad), from the initial attitude.
    deflections : TimeVaryingFlightResponse
        Elastic response to the thrust at ``delta`` on the frozen-time plants.
    frozen_times_s : ndarray
        Frozen times (s).
    plants : tuple of PitchPlant
    autopilots : tuple of Autopilot
    iteration_changes : tuple of float
        Largest change of ``sin(delta) - delta`` (rad) per fixed-point pass.
    reference : ClosedLoopFlight or None
        The loop frozen at ``t_ref`` (:func:`flexlv.autopilot.closed_loop_flight`).
    t_ref_s : float or None
    """

    time: np.ndarray
    theta_cmd: np.ndarray
    theta: np.ndarray
    delta: np.ndarray
    deflections: TimeVaryingFlightResponse
    frozen_times_s: np.ndarray
    plants: tuple
    autopilots: tuple
    iteration_changes: tuple
    reference: object = None
    t_ref_s: float | None = None

    def difference(self) -> dict:
        """Against the frozen-at-t_ref loop: largest ``|theta - theta_ref|``, ``|delta - delta_ref|`` (rad)
        and, per deflection output, ``max |y - y_ref|`` relative to the peak of ``y_ref``."""
        if self.reference is None:
            return {}
        ref = self.reference
        out = dict(theta_rad=float(np.abs(self.theta - np.interp(self.time, ref.time, ref.theta)).max()),
                   delta_rad=float(np.abs(self.delta - np.interp(self.time, ref.time, ref.delta)).max()))
        t, y = self.deflections.time, self.deflections.outputs
        for i, name in enumerate(self.deflections.output_labels):
            if name not in ref.deflections.output_labels:
                continue
            yr = np.asarray(ref.deflections.outputs[name])
            peak = float(np.abs(yr).max())
            if peak > 1e-12:  # wbar_vehicle: zero by construction in the flexible plant
                out[name] = float(np.abs(y[i] - np.interp(t, ref.time, yr)).max() / peak)
        return out

    def to_json(self) -> dict:
        """Plain-JSON summary: frozen times, gains, peaks, the difference against the frozen loop."""
        return dict(t_end_s=float(self.time[-1]), frozen_times_s=[float(t) for t in self.frozen_times_s],
                    kp=[float(a.kp) for a in self.autopilots], kd=[float(a.kd) for a in self.autopilots],
                    gain=[float(a.gain) for a in self.autopilots],
                    max_tracking_error_rad=float(np.abs(self.theta_cmd - self.theta).max()),
                    max_delta_rad=float(np.abs(self.delta).max()), deflection_peak=self.deflections.peak(),
                    iteration_changes=[float(x) for x in self.iteration_changes],
                    t_ref_s=None if self.t_ref_s is None else float(self.t_ref_s),
                    difference_from_frozen=self.difference())

    def plot(self, axes=None) -> FigureHandles:
        """Attitude tracking error and gimbal angle versus time, with the frozen-at-t_ref loop.

        Parameters
        ----------
        axes : sequence of 2 Axes, optional

        Returns
        -------
        FigureHandles
            ``lines``: ``"time-varying"``, ``"frozen"`` (when there is a reference).
        """
        import matplotlib.pyplot as plt
        if axes is None:
            fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5.5))
            axes = list(ax)
        else:
            axes = list(np.ravel(axes))
            if len(axes) != 2:
                raise FlexlvError(f"plot: give 2 axes, got {len(axes)}")
            fig = axes[0].figure
        lines = {"time-varying": (axes[0].plot(self.time, np.rad2deg(self.theta_cmd - self.theta), lw=0.9,
                                               label="time-varying")[0],
                                  axes[1].plot(self.time, np.rad2deg(self.delta), lw=0.9, label="time-varying")[0])}
        if self.reference is not None:
            r = self.reference
            lab = f"frozen at {self.t_ref_s:g} s"
            lines["frozen"] = (axes[0].plot(r.time, np.rad2deg(r.theta_cmd - r.theta), "--", lw=0.9, label=lab)[0],
                               axes[1].plot(r.time, np.rad2deg(r.delta), "--", lw=0.9, label=lab)[0])
        axes[0].set_ylabel("theta_cmd - theta (deg)")
        axes[1].set_ylabel("delta (deg)")
        axes[1].set_xlabel("flight time (s)")
        axes[0].set_title(f"Closed-loop flight on {len(self.frozen_times_s)} frozen-time loops, interpolated")
        for ax in axes:
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
        return FigureHandles(fig, tuple(axes), lines)


def time_varying_closed_loop(vehicle, autopilots=None, times_s=None, method: str = "double-compatible",
                             dt_s: float = 2e-3, trajectory=None, n_modes: int = DEFAULT_N_MODES_RESPONSE, *,
                             sensor_z: float = 15.0, bending_damping: float = 0.005, n_iter: int = 3,
                             t_ref_s: float | None = None, hold_s: float | None = None) -> TimeVaryingClosedLoop:
    """Closed-loop flight on the frozen-time models, the closed-loop matrices interpolated between frozen times.

    At each frozen time ``t_k`` the attitude loop
    (:func:`flexlv.autopilot.closed_loop`) of that time's pitch plant
    (:func:`frozen_pitch_plants`: tracked modes, one state set) and
    autopilot is formed; the loops (same states: plant modes, actuator,
    controller) are interpolated by :func:`interpolated_response`.  The
    gimbal nonlinearity is iterated as in
    :func:`~flexlv.autopilot.closed_loop_flight`; the deflections are
    :func:`time_varying_flight_response` to the resulting ``delta(t)``.
    The run covers ``[0, times_s[-1]]`` (the pitch program from liftoff) in
    one flight phase: frozen times beyond a jettison are refused.

    Parameters
    ----------
    vehicle : Vehicle
        Vehicle in flight or static.
    autopilots : sequence of Autopilot, optional
        One per frozen time, all with the same filter structure (e.g. the
        scheduled ones); default ``design_autopilot(plant_k)`` at each time.
    times_s : array_like, optional
        Frozen times (s), from 0; default every 5 s to the end of the first
        phase (the jettison, or the flight's end).
    method : str
        Structural model of the frozen times.
    dt_s : float
        Time step (s).
    trajectory : Ascent, optional
        Source of the pitch program (default the vehicle's ascent).
    n_modes : int
        Elastic tracks considered.
    sensor_z : float
        Sensor station (m).
    bending_damping : float
        Modal damping ratio of the bending modes (plant and deflections).
    n_iter : int
        Fixed-point passes of the gimbal nonlinearity (>= 2).
    t_ref_s : float, optional
        Also run the loop frozen at this frozen time (default the first) with
        :func:`~flexlv.autopilot.closed_loop_flight`, for the comparison; ``nan`` for none.
    hold_s : float, optional
        As :func:`time_varying_flight_response`.

    Returns
    -------
    TimeVaryingClosedLoop

    Raises
    ------
    FlexlvError
        For bad frozen times (not from 0, across a jettison), a wrong number
        of autopilots or autopilots whose loops have different states.
    """
    from ..autopilot import closed_loop, closed_loop_flight, design_autopilot
    from ..trajectory import ascent, pitch_angle
    hold_s = DEFAULT_HOLD_S if hold_s is None else (None if hold_s == 0 else hold_s)
    if isinstance(n_iter, bool) or not isinstance(n_iter, int) or n_iter < 2:
        raise FlexlvError(f"n_iter must be an integer >= 2 (fixed-point passes), got {n_iter!r}")
    (a, b, b_model), *_ = phase_spans(vehicle)
    if times_s is None:
        times = phase_frozen_times(a, b_model, DEFAULT_FROZEN_SPACING_S)
    else:
        times = np.asarray(times_s, dtype=float)
        if times.ndim != 1 or times.size < 1 or times[0] != 0.0:
            raise FlexlvError(f"times_s (frozen times) must start at 0 s (the loop runs from liftoff), got {times_s!r}")
        if times[-1] > b_model + 1e-9:
            raise FlexlvError(f"times_s: frozen time {times[-1]:g} s is beyond the first flight phase "
                              f"(ends at {b:g} s); the closed loop runs one phase: end the frozen times by {b_model:g} s")
    fm = flight_models(vehicle, times, method=method, n_modes=n_modes)
    plants = frozen_pitch_plants(fm, sensor_z=sensor_z, bending_damping=bending_damping, n_modes=n_modes)
    if autopilots is None:
        autopilots = [design_autopilot(p) for p in plants]
    autopilots = list(autopilots)
    if len(autopilots) != times.size:
        raise FlexlvError(f"autopilots: give one per frozen time ({times.size}), got {len(autopilots)}")
    loops = [closed_loop(p, ap) for p, ap in zip(plants, autopilots)]
    for k, sys in enumerate(loops):
        if list(sys.state_labels) != list(loops[0].state_labels):
            raise FlexlvError(f"autopilots[{k}] (t = {times[k]:g} s): its closed loop has {sys.nstates} states "
                              f"unlike the first's {loops[0].nstates} (or other names); the interpolated loops "
                              f"need the same filter sections at every frozen time")
    t_end = float(times[-1]) if times.size > 1 else float(b_model)
    T = _window_grid(0.0, t_end, dt_s)
    for ap in autopilots:
        for f in ap.filters:
            if f.freq_hz >= 0.5 / dt_s:
                raise FlexlvError(f"filter frequency {f.freq_hz:g} Hz is above the Nyquist frequency "
                                  f"{0.5 / dt_s:g} Hz of the time step {dt_s:g} s; use a smaller dt_s")
    if trajectory is None:
        trajectory = ascent(T, vehicle=vehicle)
    prog = trajectory.parameters.pitch_program
    theta_cmd = pitch_angle(prog, T) - pitch_angle(prog, np.array([0.0]))[0]
    seg_rate = np.diff(np.deg2rad(prog.theta_deg)) / np.diff(prog.times_s)
    j = np.clip(np.searchsorted(prog.times_s, T, side="right") - 1, 0, len(seg_rate) - 1)
    q_cmd = np.where((T >= prog.times_s[0]) & (T < prog.times_s[-1]), seg_rate[j], 0.0)
    nl = np.zeros_like(T)
    history = []
    for _ in range(n_iter):
        r = interpolated_response(times, loops, T, np.vstack([theta_cmd, q_cmd, nl]), outside="hold",
                                  hold_s=hold_s, return_states=False)
        delta = r.outputs["delta_act"] + nl
        new_nl = np.sin(delta) - delta
        history.append(float(np.abs(new_nl - nl).max()))
        nl = new_nl
    theta = np.asarray(r.outputs["theta_s"])
    defl = time_varying_flight_response(vehicle, times_s=times, method=method, damping=bending_damping,
                                        n_modes=n_modes, delta=delta, time=T, hold_s=hold_s or 0)
    reference, t_ref = None, None
    if t_ref_s is None or np.isfinite(t_ref_s):
        t_ref = float(times[0] if t_ref_s is None else t_ref_s)
        k = int(np.argmin(np.abs(times - t_ref)))
        if abs(times[k] - t_ref) > 1e-9:
            raise FlexlvError(f"t_ref_s = {t_ref:g} s is not a frozen time; give one of {times.tolist()}")
        reference = closed_loop_flight(fm.models[k], autopilots[k], plants[k], trajectory=_cut(trajectory, t_end),
                                       dt_s=dt_s, n_iter=n_iter)
    return TimeVaryingClosedLoop(T, theta_cmd, theta, np.asarray(delta), defl, times, tuple(plants),
                                 tuple(autopilots), tuple(history), reference, t_ref)


def _cut(trajectory, t_end: float):
    """The trajectory on [0, t_end] (closed_loop_flight runs to the trajectory's end)."""
    import dataclasses
    keep = trajectory.t <= t_end + 1e-9
    fields = {f.name: getattr(trajectory, f.name) for f in dataclasses.fields(trajectory)}
    return dataclasses.replace(trajectory, **{n: v[keep] for n, v in fields.items()
                                              if isinstance(v, np.ndarray) and v.shape == trajectory.t.shape})
