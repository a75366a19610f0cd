"""The elastic response of the vehicle in flight (Fig. 10).

The thrust of every engine, inclined by the gimbal angle delta(t), drives the
flexible plant of a structural model (rigid-body motion removed, Eqs.
28-32).  delta(t) is the trajectory's ``theta - gamma``, or a history the
user gives (a closed-loop gimbal angle, say); a thrust history can be given
instead.  The exact modal recurrence (:func:`~flexlv.modal_response.modal_forced_response`)
is the default solver, python-control's ``forced_response`` the second route.

The FRF comparison is :mod:`flexlv.frf`.
"""

from __future__ import annotations

from collections.abc import Mapping

import control
import numpy as np

from .errors import FlexlvError, check_time_grid
from .frf import SOLVERS, check_solver

__all__ = ["flight_response", "thrust_inputs", "flight_time_grid", "inertia_relief_static_response",
           "DEFAULT_FLIGHT_DT_S", "SOLVERS"]

#: Default time step of the flight response (s): 10 samples per period up to
#: 100 Hz.  The integration itself is exact for the piecewise-linear thrust
#: (first-order hold) at any step, so modes above that are not integrated with
#: error -- only sampled coarsely.
DEFAULT_FLIGHT_DT_S = 1e-3


def thrust_inputs(vehicle, delta: np.ndarray, small_angle: bool = False) -> tuple[np.ndarray, tuple[str, ...]]:
    """Engine thrust components for a thrust-vector angle history.

    Every engine is inclined by ``delta`` (rad): transverse ``F sin(delta)``,
    axial ``F cos(delta)`` (``small_angle``: ``F delta`` and ``F``).

    Parameters
    ----------
    vehicle : Vehicle
    delta : ndarray
        Gimbal angle (rad).
    small_angle : bool
        Linearised components.

    Returns
    -------
    U : ndarray, shape (2 * n_engines, n_times)
        Rows ``F1_lat, F1_ax, F2_lat, ...`` (N).
    names : tuple of str
    """
    rows, names = [], []
    delta = np.asarray(delta, dtype=float)
    s = delta if small_angle else np.sin(delta)
    c = np.ones_like(delta) if small_angle else np.cos(delta)
    for e in vehicle.engines:
        rows += [e.thrust_N * s, e.thrust_N * c]
        names += [f"{e.name}_lat", f"{e.name}_ax"]
    return np.array(rows), tuple(names)


def flight_time_grid(t_final_s: float, dt_s: float = DEFAULT_FLIGHT_DT_S) -> np.ndarray:
    """Uniform grid 0..t_final with step dt (s).

    Parameters
    ----------
    t_final_s : float
        End time (s), rounded to a whole number of steps.
    dt_s : float
        Time step (s).

    Returns
    -------
    ndarray
    """
    if not np.isfinite(dt_s) or dt_s <= 0:
        raise FlexlvError(f"time step must be positive, got {dt_s!r} s")
    if not np.isfinite(t_final_s) or t_final_s <= 0:
        raise FlexlvError(f"final time must be positive, got {t_final_s!r} s")
    n = int(round(t_final_s / dt_s))
    return np.linspace(0.0, n * dt_s, n + 1)


def _history(name: str, values, n_times: int) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    if a.shape != (n_times,):
        raise FlexlvError(f"{name} must be a 1-D history with one value per time sample ({n_times}), "
                          f"got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise FlexlvError(f"{name} has non-finite values; give finite numbers")
    return a


def _thrust_history(model, thrust, T: np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:
    """(U, names) of a thrust history: rows of thrust_inputs' names, or a mapping name -> history (N)."""
    _, all_names = thrust_inputs(model.vehicle, np.zeros(1))
    if isinstance(thrust, Mapping):
        names = tuple(thrust)
        for n in names:
            if n not in all_names:
                raise FlexlvError(f"thrust names unknown input {n!r}; the thrust inputs are "
                                  f"{', '.join(all_names) or '(none: the vehicle has no engines)'}")
        if not names:
            raise FlexlvError("thrust is empty; give at least one thrust input history")
        return np.array([_history(f"thrust[{n!r}]", thrust[n], T.size) for n in names]), names
    U = np.atleast_2d(np.asarray(thrust, dtype=float))
    if U.shape != (len(all_names), T.size):
        raise FlexlvError(f"thrust must have shape (n_thrust_inputs, n_times) = ({len(all_names)}, {T.size}) "
                          f"with rows {', '.join(all_names)} (N), got {U.shape}; or give a mapping name -> history")
    if not np.all(np.isfinite(U)):
        raise FlexlvError("thrust has non-finite values; give finite numbers")
    return U, all_names


def flight_response(model, trajectory=None, dt_s: float = DEFAULT_FLIGHT_DT_S, damping=None, outputs=None,
                    solver: str = "modal", small_angle: bool = False, t_final_s: float | None = None, *,
                    delta=None, thrust=None, time=None) -> control.TimeResponseData:
    """Elastic response of the vehicle to its thrust in flight.

    The thrust of every engine, inclined by the gimbal angle delta(t)
    (``F sin(delta)``, ``F cos(delta)``), drives the flexible plant
    (rigid-body motion removed, Eqs. 28-32) of ``model``.  delta(t) is, by
    default, the trajectory's ``theta - gamma``; give ``delta`` (with its
    ``time``) to use your own, or ``thrust`` to give the thrust components
    themselves.

    Parameters
    ----------
    model : StructuralModel
        FEM or reduced model.
    trajectory : Ascent, optional
        Source of delta(t) when neither ``delta`` nor ``thrust`` is given.
        Default: :func:`flexlv.ascent` of the model's vehicle.  It is
        re-evaluated on the response grid.
    dt_s : float
        Time step (s) of the trajectory route; default 1 ms
        (:data:`DEFAULT_FLIGHT_DT_S`).
    damping : float, sequence, Rayleigh or None
        Modal damping of the elastic modes (default: the vehicle's
        ``study_settings().flight_damping``).
    outputs : sequence of str, optional
        Plant outputs (default: the vehicle's ``study_settings().flight_outputs``).
    solver : {"modal", "python-control"}
        The exact modal recurrence (:func:`~flexlv.modal_response.modal_forced_response`,
        default) or python-control's ``forced_response`` on the state-space
        plant; ``"forced_response"`` is accepted as an alias of
        ``"python-control"`` (the names of :data:`~flexlv.frf.SOLVERS`).
    small_angle : bool
        Linearised thrust components (``F delta``, ``F``).
    t_final_s : float, optional
        End time of the trajectory route (default: end of the trajectory).
    delta : array_like, optional
        Your gimbal-angle history (rad), one value per sample of ``time``.
    thrust : array_like or mapping, optional
        Your thrust history (N): an array with one row per thrust input of
        :func:`thrust_inputs` (``F1_lat, F1_ax, ...``), or a mapping from
        some of those names to histories.  Exclusive with ``delta``.
    time : array_like, optional
        Time grid (s) of ``delta`` or ``thrust`` (required with them;
        uniform for the modal solver).

    Returns
    -------
    control.TimeResponseData
        Named outputs (m), inputs = the thrust components (N).

    Raises
    ------
    FlexlvError
        For an unknown solver, a bad grid or history, or a vehicle without
        engines (no thrust to apply).
    """
    from .trajectory import ascent
    solver = check_solver(solver)
    vehicle = model.vehicle
    if not vehicle.engines:
        raise FlexlvError(f"vehicle {vehicle.name!r} has no engines: there is no thrust to drive the flight "
                          f"response; add [[engines]] to the vehicle file")
    settings = vehicle.study_settings()
    outputs = list(settings.flight_outputs if outputs is None else outputs)
    damping = settings.flight_damping if damping is None else damping
    if delta is not None or thrust is not None:
        if delta is not None and thrust is not None:
            raise FlexlvError("give delta or thrust, not both")
        if trajectory is not None:
            raise FlexlvError("give a trajectory or your own delta/thrust history, not both")
        if time is None:
            raise FlexlvError("delta and thrust need their time grid: pass time=... (s)")
        T = check_time_grid(np.asarray(time, dtype=float), "time")
        if delta is not None:
            U, names = thrust_inputs(vehicle, _history("delta", delta, T.size), small_angle)
        else:
            U, names = _thrust_history(model, thrust, T)
    else:
        if time is not None:
            raise FlexlvError("time is the grid of your delta or thrust; the trajectory route takes dt_s")
        if trajectory is None:
            trajectory = ascent(vehicle=vehicle)
        t_end = float(trajectory.t[-1]) if t_final_s is None else float(t_final_s)
        T = flight_time_grid(t_end, dt_s)
        p = trajectory.parameters
        traj = ascent(T, vehicle=vehicle, mass_kg=p.mass_kg, thrust_N=p.thrust_N, gravity_m_s2=p.gravity_m_s2,
                      pitch_program=p.pitch_program)
        U, names = thrust_inputs(vehicle, traj.delta, small_angle)
    if solver == "modal":
        from .modal_response import modal_forced_response
        return modal_forced_response(model, T, U, inputs=list(names), outputs=outputs, damping=damping,
                                     rigid_body=False)
    from .plant import plant
    sys = plant(model, inputs=list(names), outputs=outputs, damping=damping, rigid_body=False)
    return control.forced_response(sys, T, U)


def inertia_relief_static_response(model, load: np.ndarray, outputs) -> np.ndarray:
    """Static elastic deflection under a constant load, by a direct saddle-point solve.

    Solves ``[K  M T_g; T_g^T M  0] [x; l] = [P b; 0]`` with the projected load
    ``P b = (I - M T_g T_g^T) b``: the self-equilibrated load deforms the free
    structure, the deflection x is mass-orthogonal to the rigid modes.  This
    is a route independent of the modal plant (no eigenvectors of the elastic
    modes), used to check it.

    Parameters
    ----------
    model : StructuralModel
    load : ndarray (n_inputs,)
        Thrust components ``F1_lat, F1_ax, ...`` (N).
    outputs : sequence of str

    Returns
    -------
    ndarray (n_outputs,)
    """
    from .plant import inertia_relief_projector, output_rows
    M = np.asarray(model.M.toarray() if hasattr(model.M, "toarray") else model.M)
    K = np.asarray(model.K.toarray() if hasattr(model.K, "toarray") else model.K)
    B, _ = model.engine_loads()
    Tg = model.rigid_body_modes()
    b = inertia_relief_projector(model) @ (B @ np.asarray(load, dtype=float))
    n = K.shape[0]
    A = np.block([[K, M @ Tg], [Tg.T @ M, np.zeros((Tg.shape[1], Tg.shape[1]))]])
    x = np.linalg.solve(A, np.r_[b, np.zeros(Tg.shape[1])])[:n]
    return output_rows(model, outputs)[0] @ x
