"""The closed attitude loop (control.interconnect), its poles, and the closed-loop flight."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ..errors import FlexlvError
from ..model import StructuralModel
from ..pitch_plant import PitchPlant
from .design import Autopilot

__all__ = ["closed_loop", "closed_loop_poles", "closed_loop_flight", "ClosedLoopFlight"]


@dataclass(frozen=True)
class ClosedLoopFlight:
    """The closed-loop powered flight (see :func:`closed_loop_flight`).

    Attributes
    ----------
    time : ndarray
        Time (s).
    theta_cmd, theta : ndarray
        Commanded and sensed attitude (rad), both from the initial attitude.
    delta : ndarray
        Gimbal angle (rad).
    deflections : control.TimeResponseData
        Elastic response of the flexible plant (rigid motion removed) to the
        thrust components of ``delta`` (:func:`flexlv.response.flight_response`
        with ``delta=``; m, the vehicle's ``study_settings().flight_outputs`` by name).
    iteration_changes : tuple of float
        Largest change of the gimbal nonlinearity ``sin(delta) - delta`` (rad)
        in each fixed-point pass: it must fall.
    """

    time: np.ndarray
    theta_cmd: np.ndarray
    theta: np.ndarray
    delta: np.ndarray
    deflections: control.TimeResponseData
    iteration_changes: tuple

    @property
    def tracking_error(self) -> np.ndarray:
        """theta_cmd - theta (rad)."""
        return self.theta_cmd - self.theta


def closed_loop(plant: PitchPlant, autopilot: Autopilot) -> control.StateSpace:
    """The attitude loop by ``control.interconnect``.

    Parameters
    ----------
    plant : PitchPlant
    autopilot : Autopilot

    Returns
    -------
    control.StateSpace
        Inputs ``theta_cmd, q_cmd`` (rad, rad/s) and ``delta_nl`` (an additive
        gimbal-angle disturbance, rad); outputs ``theta_s, q_s, accel,
        delta_act, delta_cmd``.
    """
    veh = plant.system()
    act = autopilot.actuator.system()
    ap = autopilot.controller()
    sumblk = control.summing_junction(inputs=["delta_act", "delta_nl"], output="delta_in", name="nl_sum")
    act = control.ss(act, inputs="delta_cmd", outputs="delta_act", name="actuator")
    veh = control.ss(veh.A, veh.B, veh.C, veh.D, inputs="delta_in", outputs=["theta_s", "q_s", "accel"],
                     states=veh.state_labels, name="vehicle")
    return control.interconnect([veh, act, ap, sumblk], inputs=["theta_cmd", "q_cmd", "delta_nl"],
                                outputs=["theta_s", "q_s", "accel", "delta_act", "delta_cmd"], name="closed_loop")


def closed_loop_poles(plant: PitchPlant, autopilot: Autopilot) -> np.ndarray:
    """Poles of the closed loop (eigenvalues of the interconnected A, 1/s).

    Parameters
    ----------
    plant : PitchPlant
    autopilot : Autopilot

    Returns
    -------
    ndarray of complex
    """
    return np.linalg.eigvals(closed_loop(plant, autopilot).A)


# ------------------------------------------------------------------ flight
def closed_loop_flight(model: StructuralModel, autopilot: Autopilot, plant: PitchPlant, trajectory=None,
                       dt_s: float = 2e-3, n_iter: int = 3):
    """Track the pitch program over the powered flight, thrust at its true inclination.

    The loop is linear except for the thrust components F sin(delta),
    F cos(delta).  The lateral nonlinearity enters the loop as the gimbal
    disturbance ``delta_nl = sin(delta) - delta``, found by fixed-point
    iteration of exact linear simulations (``control.forced_response``;
    each pass shrinks the error by ~delta^2).  The elastic deflections are
    then the flexible plant's response (rigid motion removed) to the thrust
    components of the resulting delta(t).

    Parameters
    ----------
    model : StructuralModel
        The structural model whose elastic deflections are computed.
    autopilot : Autopilot
    plant : PitchPlant
        The pitch plant the loop is closed on.
    trajectory : Ascent, optional
        Source of the pitch program (default: the ascent of the model's vehicle).
    dt_s : float
        Time step (s).
    n_iter : int
        Fixed-point passes (at least 2, so that the nonlinearity is fed back).

    Returns
    -------
    ClosedLoopFlight
    """
    from ..response import flight_response, flight_time_grid
    from ..trajectory import ascent, pitch_angle
    for f in autopilot.filters:
        if f.freq_hz >= 0.5 / dt_s:
            raise FlexlvError(f"filter frequency {f.freq_hz:g} Hz is above the Nyquist frequency "
                              f"{0.5 / dt_s:g} Hz of the time step {dt_s:g} s; use a smaller dt")
    if isinstance(n_iter, bool) or not isinstance(n_iter, int) or n_iter < 2:
        raise FlexlvError(f"n_iter must be an integer >= 2 (fixed-point passes), got {n_iter!r}")
    if trajectory is None:
        trajectory = ascent(vehicle=model.vehicle)
    T = flight_time_grid(float(trajectory.t[-1]), dt_s)
    prog = trajectory.parameters.pitch_program
    theta_cmd = pitch_angle(prog, T) - pitch_angle(prog, np.array([0.0]))[0]
    # the program's rate: constant on each segment (the kinks fall on grid points)
    seg_rate = np.diff(np.deg2rad(prog.theta_deg)) / np.diff(prog.times_s)
    k = np.clip(np.searchsorted(prog.times_s, T, side="right") - 1, 0, len(seg_rate) - 1)
    q_cmd = np.where((T >= prog.times_s[0]) & (T < prog.times_s[-1]), seg_rate[k], 0.0)
    sys = closed_loop(plant, autopilot)
    nl = np.zeros_like(T)
    history = []
    for _ in range(n_iter):
        r = control.forced_response(sys, T, np.vstack([theta_cmd, q_cmd, nl]))
        delta = r.outputs["delta_act"] + nl
        new_nl = np.sin(delta) - delta
        history.append(float(np.abs(new_nl - nl).max()))
        nl = new_nl
    theta = r.outputs["theta_s"]
    # the elastic deflections: the flight response to this delta(t), outputs from the vehicle's study
    defl = flight_response(model, delta=delta, time=T, damping=float(plant.modal.damping_ratio[1]),
                           outputs=model.vehicle.study_settings().flight_outputs, solver="modal")
    return ClosedLoopFlight(T, theta_cmd, np.asarray(theta), np.asarray(delta), defl, tuple(history))
