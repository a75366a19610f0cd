"""Time and frequency responses of the plants.

Frequency responses come from python-control's ``frequency_response`` on the
plants of :mod:`flexlv.plant` and are returned as python-control
``FrequencyResponseData``; comparison measures between a reduced model and
the FEM are computed here, the H-infinity norm by python-control/slycot.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from .errors import FlexlvError
from .plant import modal_plant

__all__ = ["frequency_grid", "FrfError", "frf_error", "compare_frequency_responses"]


def frequency_grid(fmin_hz: float = 0.5, fmax_hz: float = 200.0, n_freq: int = 2000) -> np.ndarray:
    """Log-spaced circular frequencies (rad/s) from ``fmin_hz`` to ``fmax_hz``."""
    for name, v in (("fmin", fmin_hz), ("fmax", fmax_hz)):
        if not np.isfinite(v) or v <= 0:
            raise FlexlvError(f"{name} must be a positive frequency in Hz, got {v!r}")
    if not fmin_hz < fmax_hz:
        raise FlexlvError(f"fmin ({fmin_hz:g} Hz) must be below fmax ({fmax_hz:g} Hz)")
    if isinstance(n_freq, bool) or not isinstance(n_freq, (int, np.integer)) or n_freq < 2:
        raise FlexlvError(f"number of frequencies must be an integer >= 2, got {n_freq!r}")
    return 2 * np.pi * np.logspace(np.log10(fmin_hz), np.log10(fmax_hz), int(n_freq))


@dataclass(frozen=True)
class FrfError:
    """Error measures of a reduced model's FRF against the FEM's on one path.

    Attributes
    ----------
    peak_normalised_error : float
        ``max_w |H(w) - H0(w)| / max_w |H0(w)|`` over the band: the complex
        error relative to the FEM's peak (robust at anti-resonances).
    median_rel_mag_error : float
        Median over the band of ``| |H| - |H0| | / |H0|``.
    hinf_diff : float or None
        H-infinity norm of the difference system (whole frequency axis,
        slycot AB13DD through ``control.norm``), in the path's units.
    hinf_rel : float or None
        ``hinf_diff / ||G0||_inf``.
    """

    method: str
    peak_normalised_error: float
    median_rel_mag_error: float
    hinf_diff: float | None
    hinf_rel: float | None


def frf_error(ref: control.FrequencyResponseData, other: control.FrequencyResponseData, method: str,
              ref_sys: control.StateSpace | None = None, sys: control.StateSpace | None = None,
              ref_hinf: float | None = None) -> FrfError:
    """Compare ``other`` with the reference FRF (same frequency grid).

    ``ref_hinf`` (the reference's own H-infinity norm) is computed when not given.
    """
    H0 = np.asarray(ref.complex).ravel()
    H = np.asarray(other.complex).ravel()
    if H.shape != H0.shape:
        raise FlexlvError("FRFs to compare must be on the same frequency grid")
    peak = np.abs(H - H0).max() / np.abs(H0).max()
    med = float(np.median(np.abs(np.abs(H) - np.abs(H0)) / np.abs(H0)))
    hd = hr = None
    if ref_sys is not None and sys is not None:
        hd = float(control.norm(sys - ref_sys, p="inf"))
        hr = hd / (ref_hinf if ref_hinf is not None else float(control.norm(ref_sys, p="inf")))
    return FrfError(method, float(peak), med, hd, hr)


def compare_frequency_responses(models: dict, input: str, output: str, omega: np.ndarray,
                                damping=0.02, hinf: bool = True, solver: str = "modal"):
    """FRFs of every model on one path, and each reduced model's error against the FEM.

    Parameters
    ----------
    models : dict
        Method -> structural model; must contain ``"fem"`` to compute errors.
    input, output : str
        Signal names as in :func:`flexlv.plant` (``w_z30.5`` is accepted and
        named ``w_z30p5`` in the responses).
    omega : ndarray
        Frequencies (rad/s).
    damping : float
        Modal damping ratio of the flexible plants.
    hinf : bool
        Also compute the H-infinity norms (slycot; about a second per model).
    solver : {"modal", "python-control"}
        Modal superposition (:func:`~flexlv.modal_response.modal_frf`,
        default) or python-control's ``frequency_response`` on the plant.

    Returns
    -------
    responses : dict
        Method -> ``control.FrequencyResponseData``.
    errors : list of FrfError
    """
    from .modal_response import modal_frf
    if solver not in ("modal", "python-control"):
        raise FlexlvError(f"solver must be 'modal' or 'python-control', got {solver!r}")
    systems, responses = {}, {}
    for m, model in models.items():
        mp = modal_plant(model, [input], [output], damping, rigid_body=False, minimal=True)
        systems[m] = mp.to_statespace(name=m)
        if solver == "modal":
            responses[m] = control.FrequencyResponseData(modal_frf(mp, omega), omega, name=m,
                                                         inputs=list(mp.input_names), outputs=list(mp.output_names))
        else:
            responses[m] = control.frequency_response(systems[m], omega)
    errors = []
    if "fem" in models:
        ref_hinf = float(control.norm(systems["fem"], p="inf")) if hinf else None
        for m in models:
            if m == "fem":
                continue
            errors.append(frf_error(responses["fem"], responses[m], m,
                                    systems["fem"] if hinf else None, systems[m] if hinf else None, ref_hinf))
    return responses, errors


# ------------------------------------------------------------------ flight
#: Default time step of the flight response (s): 10 samples per period up to
#: 100 Hz.  The integration itself is exact for the piecewise-linear thrust
#: (first-order hold) at any step, so modes above that are not integrated with
#: error -- only sampled coarsely.
DEFAULT_FLIGHT_DT_S = 1e-3
#: Default modal damping ratio of the flight response.
DEFAULT_FLIGHT_DAMPING = 0.01
#: Default outputs of the flight response.
FLIGHT_OUTPUTS = ("w_cg", "w_nose", "w_joint_lower", "w_joint_upper", "w_gimbal",
                  "u_nose", "u_gimbal", "wbar_vehicle")


def thrust_inputs(vehicle, delta: np.ndarray, small_angle: bool = False) -> tuple[np.ndarray, tuple[str, ...]]:
    """Engine thrust components for a thrust-vector angle history.

    Every engine is inclined by ``delta`` (rad): transverse ``F sin(delta)``,
    axial ``F cos(delta)`` (``small_angle``: ``F delta`` and ``F``).

    Returns
    -------
    U : ndarray, shape (2 * n_engines, n_times)
        Rows ``F1_lat, F1_ax, F2_lat, ...`` (N).
    names : tuple of str
    """
    rows, names = [], []
    s = delta if small_angle else np.sin(delta)
    c = np.ones_like(delta) if small_angle else np.cos(delta)
    for e in vehicle.engines:
        rows += [e.thrust_N * s, e.thrust_N * c]
        names += [f"{e.name}_lat", f"{e.name}_ax"]
    return np.array(rows), tuple(names)


def flight_time_grid(t_final_s: float, dt_s: float = DEFAULT_FLIGHT_DT_S) -> np.ndarray:
    """Uniform grid 0..t_final with step dt (s)."""
    if not np.isfinite(dt_s) or dt_s <= 0:
        raise FlexlvError(f"time step must be positive, got {dt_s!r} s")
    if not np.isfinite(t_final_s) or t_final_s <= 0:
        raise FlexlvError(f"final time must be positive, got {t_final_s!r} s")
    n = int(round(t_final_s / dt_s))
    return np.linspace(0.0, n * dt_s, n + 1)


def flight_response(model, trajectory=None, dt_s: float = DEFAULT_FLIGHT_DT_S,
                    damping=DEFAULT_FLIGHT_DAMPING, outputs=FLIGHT_OUTPUTS, solver: str = "forced_response",
                    small_angle: bool = False, t_final_s: float | None = None) -> control.TimeResponseData:
    """Elastic response of the vehicle to the thrust program of the ascent.

    The thrust of every engine is applied with its true inclination delta(t)
    of the trajectory (``F sin(delta)``, ``F cos(delta)``) to the flexible
    plant (rigid-body motion removed, Eqs. 28-32) of ``model``.

    Parameters
    ----------
    model : StructuralModel
        FEM or reduced model.
    trajectory : Ascent, optional
        Default: :func:`flexlv.ascent` of the model's vehicle.  It is
        re-evaluated on the response grid.
    dt_s : float
        Time step (s); default 1 ms (see :data:`DEFAULT_FLIGHT_DT_S`).
    damping : float, sequence, Rayleigh or None
        Modal damping of the elastic modes (default 1 %).
    outputs : sequence of str
        Plant outputs (default: transverse deflection at the mass-centre
        station, nose, joints and gimbal, axial displacement at nose and
        gimbal, and the mass-weighted mean ``wbar_vehicle`` of Eq. 27).
    solver : {"forced_response", "modal"}
        python-control's ``forced_response`` on the state-space plant, or
        the exact modal recurrence (:func:`modal_forced_response`).
    small_angle : bool
        Linearised thrust components (``F delta``, ``F``).
    t_final_s : float, optional
        End time (default: end of the trajectory).

    Returns
    -------
    control.TimeResponseData
        Named outputs (m), inputs = the six thrust components (N).
    """
    from .trajectory import ascent
    if trajectory is None:
        trajectory = ascent(vehicle=model.vehicle)
    t_end = float(trajectory.t[-1]) if t_final_s is None else float(t_final_s)
    T = flight_time_grid(t_end, dt_s)
    traj = ascent(T, vehicle=model.vehicle, **{
        "mass_kg": trajectory.parameters.mass_kg, "thrust_N": trajectory.parameters.thrust_N,
        "gravity_m_s2": trajectory.parameters.gravity_m_s2, "pitch_program": trajectory.parameters.pitch_program})
    U, names = thrust_inputs(model.vehicle, traj.delta, small_angle)
    if solver == "modal":
        from .modal_response import modal_forced_response
        return modal_forced_response(model, T, U, inputs=list(names), outputs=list(outputs), damping=damping,
                                     rigid_body=False)
    if solver != "forced_response":
        raise FlexlvError(f"solver must be 'forced_response' or 'modal', got {solver!r}")
    from .plant import plant
    sys = plant(model, inputs=list(names), outputs=list(outputs), damping=damping, rigid_body=False)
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
    from .plant import _output_row, _parse_output, inertia_relief_projector
    M = np.asarray(model.M.toarray() if hasattr(model.M, "toarray") else model.M)
    K = np.asarray(model.K.toarray() if hasattr(model.K, "toarray") else model.K)
    B, _ = model.engine_loads()
    Tg = model.rigid_body_modes()
    b = inertia_relief_projector(model) @ (B @ np.asarray(load, dtype=float))
    n = K.shape[0]
    A = np.block([[K, M @ Tg], [Tg.T @ M, np.zeros((Tg.shape[1], Tg.shape[1]))]])
    x = np.linalg.solve(A, np.r_[b, np.zeros(Tg.shape[1])])[:n]
    return np.array([_output_row(model, *_parse_output(o)[:2]) @ x for o in outputs])
