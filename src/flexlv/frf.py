"""Frequency responses of several models on one path, and their errors against the FEM (Fig. 4).

The FRFs are python-control ``FrequencyResponseData``: by exact modal
superposition (:func:`~flexlv.modal_response.modal_frf`, the default) or by
python-control's ``frequency_response`` on the state-space plant of
:mod:`flexlv.plant`; the H-infinity norms come from python-control/slycot.
The solver names are shared with :func:`flexlv.response.flight_response`
(:data:`SOLVERS`).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from .errors import FlexlvError
from .plant import modal_plant

__all__ = ["frequency_grid", "FrfError", "frf_error", "compare_frequency_responses", "SOLVERS", "check_solver"]

#: Solvers of the FRF comparison and the flight response: the exact modal route, and python-control
#: (``frequency_response`` / ``forced_response``) on the state-space plant.
SOLVERS = ("modal", "python-control")
#: Older spellings still accepted, mapped to a name of :data:`SOLVERS`.
SOLVER_ALIASES = {"forced_response": "python-control"}


def check_solver(solver: str) -> str:
    """The canonical name of ``solver`` (one of :data:`SOLVERS`; ``"forced_response"`` is an alias).

    Parameters
    ----------
    solver : str

    Returns
    -------
    str

    Raises
    ------
    FlexlvError
        For any other name; the message lists the valid ones.
    """
    if isinstance(solver, str):
        if solver in SOLVERS:
            return solver
        if solver in SOLVER_ALIASES:
            return SOLVER_ALIASES[solver]
    raise FlexlvError(f"solver must be one of {', '.join(repr(s) for s in SOLVERS)} "
                      f"('forced_response' is accepted for 'python-control'), got {solver!r}")


def frequency_grid(fmin_hz: float, fmax_hz: float, n_freq: int = 2000) -> np.ndarray:
    """Log-spaced circular frequencies (rad/s) from ``fmin_hz`` to ``fmax_hz``.

    Parameters
    ----------
    fmin_hz, fmax_hz : float
        Band (Hz), ``0 < fmin_hz < fmax_hz`` (a vehicle's band:
        ``vehicle.study_settings().frf_band_hz``).
    n_freq : int
        Number of frequencies (>= 2).

    Returns
    -------
    ndarray
        Frequencies (rad/s).
    """
    for name, v in (("fmin", fmin_hz), ("fmax", fmax_hz)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not np.isfinite(v) \
                or v <= 0:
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
    method : str
        The reduced model.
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

    Parameters
    ----------
    ref, other : control.FrequencyResponseData
        Reference (FEM) and compared FRFs on one path.
    method : str
        Name of the compared model.
    ref_sys, sys : control.StateSpace, optional
        Their systems: with both, the H-infinity norms are computed.
    ref_hinf : float, optional
        The reference's own H-infinity norm (computed when not given).

    Returns
    -------
    FrfError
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
                                damping=None, hinf: bool = True, solver: str = "modal"):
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
    damping : float, sequence, Rayleigh or None
        Modal damping of the flexible plants (default: the vehicle's
        ``study_settings().frf_damping``).
    hinf : bool
        Also compute the H-infinity norms (slycot; about a second per model).
    solver : {"modal", "python-control"}
        Modal superposition (:func:`~flexlv.modal_response.modal_frf`,
        default) or python-control's ``frequency_response`` on the plant
        (:data:`SOLVERS`).

    Returns
    -------
    responses : dict
        Method -> ``control.FrequencyResponseData``.
    errors : list of FrfError
    """
    from .modal_response import modal_frf
    solver = check_solver(solver)
    if not models:
        raise FlexlvError("models is empty; give at least one structural model")
    if damping is None:
        damping = next(iter(models.values())).vehicle.study_settings().frf_damping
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
