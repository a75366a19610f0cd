"""Tables that summarise a trajectory and a set of flight responses (CLI and report)."""

from __future__ import annotations

import numpy as np

__all__ = ["TRAJ_HEADERS", "trajectory_rows", "response_summary"]


def trajectory_rows(traj, times=None) -> list[list[float]]:
    """Trajectory state at the given times (rows under :data:`TRAJ_HEADERS`; km and deg).

    Parameters
    ----------
    traj : Ascent
    times : sequence of float, optional
        Times (s); each row is the nearest sample.  Default: the breakpoints
        of the trajectory's pitch program and its last sample.  Times outside
        the trajectory are skipped.

    Returns
    -------
    list of list of float
    """
    if times is None:
        times = sorted(set(float(t) for t in traj.parameters.pitch_program.times_s) | {float(traj.t[-1])})
    rows = []
    for t in times:
        if t < traj.t[0] or t > traj.t[-1]:
            continue
        k = int(np.argmin(np.abs(traj.t - t)))
        rows.append([float(traj.t[k]), float(traj.x[k] / 1e3), float(traj.y[k] / 1e3), float(traj.speed[k]),
                     float(np.degrees(traj.theta[k])), float(np.degrees(traj.gamma[k])),
                     float(np.degrees(traj.delta[k]))])
    return rows


#: Column headers of :func:`trajectory_rows`.
TRAJ_HEADERS = ["t (s)", "x (km)", "y (km)", "speed (m/s)", "theta (deg)", "gamma (deg)", "delta (deg)"]


def response_summary(responses: dict, reference: str = "fem"):
    """Peak elastic deflections per model, and each model's error against the reference.

    Parameters
    ----------
    responses : dict
        Method -> ``control.TimeResponseData`` (outputs in m).
    reference : str
        Method whose response is the reference of the errors.

    Returns
    -------
    headers : list of str
    rows : list of list
        ``method, output, peak abs (mm), signed peak (mm), max error / reference peak``
        (NaN for the reference and for outputs that are zero by construction).
    """
    rows = []
    ref = responses.get(reference)
    for m, r in responses.items():
        labels = list(r.output_labels)
        Y = np.atleast_2d(r.outputs)
        for k, o in enumerate(labels):
            peak = float(np.abs(Y[k]).max())
            err = float("nan")
            if ref is not None and m != reference:
                Yr = np.atleast_2d(ref.outputs)[list(ref.output_labels).index(o)]
                if np.abs(Yr).max() > 1e-9:  # not for outputs that are zero by construction
                    err = float(np.abs(Y[k] - Yr).max() / np.abs(Yr).max())
            rows.append([m, o, peak * 1e3, float(Y[k][np.abs(Y[k]).argmax()] * 1e3), err])
    return ["method", "output", "peak abs(y) (mm)", "signed peak (mm)", "max error vs FEM / FEM peak"], rows
