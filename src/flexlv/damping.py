"""Damping specifications shared by the plants and the structural models.

:class:`Rayleigh` and :func:`modal_damping_coefficients` are the plant's
damping specs (moved here verbatim from :mod:`flexlv.plant`, which re-exports
them), so that :meth:`flexlv.model.StructuralModel.damping_matrix` and the
plants read one definition.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import FlexlvError

__all__ = ["Rayleigh", "modal_damping_coefficients"]


@dataclass(frozen=True)
class Rayleigh:
    """Rayleigh damping C = alpha M + beta K (alpha in 1/s, beta in s).

    In modal coordinates: 2 zeta_i omega_i = alpha + beta omega_i^2.
    """

    alpha: float = 0.0
    beta: float = 0.0


def modal_damping_coefficients(freq_rad: np.ndarray, n_rigid: int, damping) -> np.ndarray:
    """Diagonal modal damping ``c_i = 2 zeta_i omega_i`` (1/s) for each mode.

    Parameters
    ----------
    freq_rad : ndarray
        Natural frequencies (rad/s), rigid modes first.
    n_rigid : int
        Number of leading rigid modes (undamped unless Rayleigh's alpha > 0).
    damping : None, float, sequence of float, or Rayleigh
        None: undamped.  A float: the same modal damping ratio zeta for every
        elastic mode.  A sequence: one zeta per elastic mode.  A
        :class:`Rayleigh`: alpha M + beta K (rigid modes get alpha).

    Returns
    -------
    ndarray, shape (n_modes,)
        Modal damping coefficients ``c_i`` (1/s).

    Raises
    ------
    FlexlvError
        If a Rayleigh coefficient is negative or not finite, the number of
        ratios is not the number of elastic modes, or a ratio is negative,
        not finite or >= 1.

    Examples
    --------
    >>> w = np.array([0.0, 10.0, 20.0])
    >>> modal_damping_coefficients(w, 1, 0.02).tolist()            # 2 zeta omega
    [0.0, 0.4, 0.8]
    >>> modal_damping_coefficients(w, 1, Rayleigh(0.0, 1e-3)).tolist()   # beta omega^2
    [0.0, 0.1, 0.4]
    """
    n = freq_rad.size
    if damping is None:
        return np.zeros(n)
    if isinstance(damping, Rayleigh):
        for name, v in (("alpha", damping.alpha), ("beta", damping.beta)):
            if not np.isfinite(v) or v < 0:
                raise FlexlvError(f"Rayleigh damping {name} must be >= 0, got {v!r}")
        return damping.alpha + damping.beta * freq_rad**2
    zeta = np.asarray(damping, dtype=float)
    if zeta.ndim == 0:
        zeta = np.full(n - n_rigid, float(zeta))
    if zeta.shape != (n - n_rigid,):
        raise FlexlvError(f"damping: give one ratio per elastic mode ({n - n_rigid}), got {zeta.size}")
    if np.any(~np.isfinite(zeta)) or np.any(zeta < 0):
        raise FlexlvError(f"damping ratio must be >= 0 (got {zeta.min():g}); use 0 for undamped")
    if np.any(zeta >= 1):
        raise FlexlvError(f"damping ratio must be below 1 for a lightly damped structure, got {zeta.max():g}")
    c = np.zeros(n)
    c[n_rigid:] = 2 * zeta * freq_rad[n_rigid:]
    return c
