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

__all__ = ["frequency_grid", "plant_frequency_response", "FrfError", "frf_error", "compare_frequency_responses"]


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


def plant_frequency_response(model, omega: np.ndarray, input: str, output: str, damping=0.02,
                             rigid_body: bool = False) -> control.FrequencyResponseData:
    """FRF of one input/output path by python-control's ``frequency_response``.

    The path's plant is built with only the modes the input excites and the
    output sees (:meth:`~flexlv.plant.ModalPlant.pruned`).
    """
    mp = modal_plant(model, [input], [output], damping, rigid_body).pruned()
    sys = mp.to_statespace(name=model.method)
    return control.frequency_response(sys, omega)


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
              ref_sys: control.StateSpace | None = None, sys: control.StateSpace | None = None) -> FrfError:
    """Compare ``other`` with the reference FRF (same frequency grid)."""
    H0 = np.asarray(ref.complex).ravel()
    H = np.asarray(other.complex).ravel()
    if H.shape != H0.shape:
        raise FlexlvError("FRFs to compare must be on the same frequency grid")
    peak = np.abs(H - H0).max() / np.abs(H0).max()
    med = float(np.median(np.abs(np.abs(H) - np.abs(H0)) / np.abs(H0)))
    hd = hr = None
    if ref_sys is not None and sys is not None:
        hd = float(control.norm(sys - ref_sys, p="inf"))
        hr = hd / float(control.norm(ref_sys, p="inf"))
    return FrfError(method, float(peak), med, hd, hr)


def compare_frequency_responses(models: dict, input: str, output: str, omega: np.ndarray,
                                damping=0.02, hinf: bool = True):
    """FRFs of every model on one path, and each reduced model's error against the FEM.

    Parameters
    ----------
    models : dict
        Method -> structural model; must contain ``"fem"`` to compute errors.
    input, output : str
        Signal names as in :func:`flexlv.plant`.
    omega : ndarray
        Frequencies (rad/s).
    damping : float
        Modal damping ratio of the flexible plants.
    hinf : bool
        Also compute the H-infinity norms (slycot; about a second per model).

    Returns
    -------
    responses : dict
        Method -> ``control.FrequencyResponseData``.
    errors : list of FrfError
    """
    systems, responses = {}, {}
    for m, model in models.items():
        mp = modal_plant(model, [input], [output], damping, rigid_body=False).pruned()
        systems[m] = mp.to_statespace(name=m)
        responses[m] = control.frequency_response(systems[m], omega)
    errors = []
    if "fem" in models:
        for m in models:
            if m == "fem":
                continue
            errors.append(frf_error(responses["fem"], responses[m], m,
                                    systems["fem"] if hinf else None, systems[m] if hinf else None))
    return responses, errors
