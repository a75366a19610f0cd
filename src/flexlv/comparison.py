"""Frequency comparison of the reduced models with the FEM (Table 1, Fig. 3) and
the convergence of each method with model size."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cms.common import METHODS
from .cms.reduce import ALL_METHODS, build_model
from .errors import FlexlvError
from .vehicle import Vehicle

__all__ = ["FrequencyComparison", "compare_frequencies", "ConvergenceStudy", "convergence_study",
           "DEFAULT_FRACTIONS"]


@dataclass(frozen=True)
class FrequencyComparison:
    """Natural frequencies of several models of one vehicle.

    Attributes
    ----------
    natural_freq : dict
        Method -> lowest ``n_modes`` frequencies (Hz).
    dofs : dict
        Method -> model size.
    """

    natural_freq: dict[str, np.ndarray]
    dofs: dict[str, int]
    n_modes: int

    @property
    def methods(self) -> tuple[str, ...]:
        return tuple(self.natural_freq)

    def ratio(self, method: str) -> np.ndarray:
        """omega'/omega_0 against the FEM (NaN for the rigid modes, whose omega_0 is 0)."""
        f0 = self.natural_freq["fem"]
        f = self.natural_freq[method]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(f0 > 0, f / np.where(f0 > 0, f0, 1.0), np.nan)


def compare_frequencies(vehicle: Vehicle, methods=ALL_METHODS, n_modes: int = 30,
                        keep=None, models: dict | None = None) -> FrequencyComparison:
    """Lowest ``n_modes`` frequencies of the FEM and the given reduced models.

    Parameters
    ----------
    vehicle : Vehicle
    methods : sequence of str
        Any of ``fem``, ``free-interface``, ``fixed-interface``,
        ``double-compatible``; ``fem`` is always included as the reference.
    n_modes : int
    keep : optional
        Retained modes, as in :func:`flexlv.reduce`.
    models : dict, optional
        Already-built models by method, reused instead of rebuilt.
    """
    methods = ["fem"] + [m for m in methods if m != "fem"]
    models = dict(models or {})
    freqs, dofs = {}, {}
    for m in methods:
        if m not in models:
            models[m] = build_model(vehicle, m, keep=keep if m != "fem" else None)
        model = models[m]
        if n_modes > model.n_dofs:
            raise FlexlvError(f"asked for {n_modes} modes but the {m} model has only {model.n_dofs} DoFs; "
                              f"ask for at most {model.n_dofs}")
        freqs[m] = model.frequencies(n_modes)
        dofs[m] = model.n_dofs
    return FrequencyComparison(freqs, dofs, n_modes)


#: Fractions of each part's DoFs kept in the default convergence study.
DEFAULT_FRACTIONS = (0.15, 0.2, 0.25, 1 / 3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)


@dataclass(frozen=True)
class ConvergenceStudy:
    """Frequency error of each method against retained modes.

    Attributes
    ----------
    rows : list of dict
        One per (method, retained set): ``method, fraction, retained`` (per
        part), ``dofs``, ``max_rel_error`` and ``median_rel_error`` over the
        first ``n_modes`` elastic modes.
    """

    rows: list[dict]
    n_modes: int


def convergence_study(vehicle: Vehicle, fractions=DEFAULT_FRACTIONS, n_modes: int = 30,
                      methods=METHODS) -> ConvergenceStudy:
    """Frequency error of every method as the retained modes grow.

    Each part keeps ``round(fraction * n_dofs)`` component modes (at least
    its 3 rigid modes).  The double-compatible method cannot keep every mode
    -- its residual flexibility needs at least as many deleted modes as the
    part has interface DoFs -- so its counts are capped at its largest
    admissible set, ``n_dofs - n_interface`` per part; the fixed-interface
    counts are capped at the number of internal DoFs.
    """
    fem = build_model(vehicle, "fem")
    n_rig = fem.n_rigid
    f0 = fem.frequencies(n_modes + n_rig)[n_rig:]
    from .cms.double_compatible import largest_admissible_retained
    from .fem.assembly import PartsFE
    parts = PartsFE(vehicle)
    n_iface = {p.name: parts.interface_dofs(i).size for i, p in enumerate(vehicle.parts)}
    dc_cap = largest_admissible_retained(parts) if "double-compatible" in methods else {}
    rows = []
    for method in methods:
        seen = set()
        for frac in fractions:
            keep = {}
            for p in vehicle.parts:
                k = max(3, int(round(frac * p.n_dofs)))
                cap = {"free-interface": p.n_dofs, "fixed-interface": p.n_dofs - n_iface[p.name],
                       "double-compatible": dc_cap.get(p.name)}[method]
                keep[p.name] = min(k, cap)
            key = tuple(keep.values())
            if key in seen:
                continue
            seen.add(key)
            model = build_model(vehicle, method, keep=keep)
            if model.n_dofs < n_modes + n_rig:
                continue
            f = model.frequencies(n_modes + n_rig)[n_rig:]
            err = np.abs(f / f0 - 1.0)
            rows.append({"method": method, "fraction": float(frac), "retained": dict(keep),
                         "dofs": model.n_dofs, "max_rel_error": float(err.max()),
                         "median_rel_error": float(np.median(err))})
    return ConvergenceStudy(rows, n_modes)
