"""Frequency comparison of the reduced models with the FEM (Table 1, Fig. 3) and
the convergence of each method with model size."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cms.reduce import build_model
from .cms.registry import get_method, method_names, model_names
from .errors import FlexlvError
from .vehicle import Vehicle

__all__ = ["FrequencyComparison", "compare_frequencies", "ConvergenceStudy", "convergence_study",
           "CBScanRow", "CraigBamptonScan", "craig_bampton_scan", "CB_VARIANTS", "CB_HZ_CONVERSIONS",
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
        """Return the frequency ratios omega'/omega_0 of one model against the FEM.

        Parameters
        ----------
        method : str
            One of :attr:`methods` (another name raises ``FlexlvError`` naming the valid ones).

        Returns
        -------
        ndarray, shape (n_modes,)
            Ratio per mode; NaN for the rigid modes, whose omega_0 is 0.

        Examples
        --------
        >>> c = FrequencyComparison({"fem": np.array([0.0, 2.0]), "x": np.array([0.0, 2.2])},
        ...                         {"fem": 10, "x": 4}, 2)
        >>> c.ratio("x").round(12).tolist()
        [nan, 1.1]
        """
        if method not in self.natural_freq:
            raise FlexlvError(f"no frequencies for method {method!r}; have: {', '.join(self.natural_freq)}")
        f0 = self.natural_freq["fem"]
        f = self.natural_freq[method]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(f0 > 0, f / np.where(f0 > 0, f0, 1.0), np.nan)


def compare_frequencies(vehicle: Vehicle, methods=None, n_modes: int = 30,
                        keep=None, models: dict | None = None) -> FrequencyComparison:
    """Lowest ``n_modes`` frequencies of the FEM and the given reduced models.

    Parameters
    ----------
    vehicle : Vehicle
    methods : sequence of str, optional
        Model names (``fem`` and registered synthesis methods, default: all of
        :func:`~flexlv.cms.registry.model_names`); ``fem`` is always included as
        the reference.
    n_modes : int
        Modes compared (rigid ones included).
    keep : optional
        Retained modes, as in :func:`flexlv.reduce`.
    models : dict, optional
        Already-built models by method, reused instead of rebuilt.

    Returns
    -------
    FrequencyComparison
    """
    methods = model_names() if methods is None else methods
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
                      methods=None) -> ConvergenceStudy:
    """Frequency error of every method as the retained modes grow.

    Each part keeps ``round(fraction * n_dofs)`` component modes, clipped to
    the method's own limits (:meth:`~flexlv.cms.base.SynthesisMethod.min_retained`,
    :meth:`~flexlv.cms.base.SynthesisMethod.max_retained`): the double-compatible
    method cannot keep every mode (its residual flexibility needs deleted modes
    that move every interface DoF), the fixed-interface counts stop at the
    number of internal DoFs.

    Parameters
    ----------
    vehicle : Vehicle
    fractions : sequence of float
        Fractions of each part's DoFs kept.
    n_modes : int
        Elastic modes compared.
    methods : sequence of str, optional
        Synthesis methods (default: every registered one).

    Returns
    -------
    ConvergenceStudy
    """
    methods = method_names() if methods is None else tuple(methods)
    fem = build_model(vehicle, "fem")
    n_rig = fem.n_rigid
    f0 = fem.frequencies(n_modes + n_rig)[n_rig:]
    from .fem.assembly import PartsFE
    parts = PartsFE(vehicle)
    rows = []
    for method in methods:
        synthesis = get_method(method)
        caps, floors = synthesis.max_retained(parts), synthesis.min_retained(parts)
        seen = set()
        for frac in fractions:
            keep = {p.name: min(max(floors[p.name], int(round(frac * p.n_dofs))), caps[p.name])
                    for p in vehicle.parts}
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


# ------------------------------------------------------- Craig-Bampton scan
#: Boundary variants of the Craig-Bampton scan: name -> (description, clamped node components,
#: joint kind of the structure, rotary inertia in the element).
CB_VARIANTS = {
    "textbook": ("Craig-Bampton, hinge boundary (joint w, u clamped): flexlv's fixed-interface method",
                 ("w", "u"), None, True),
    "rotations-clamped": ("Craig-Bampton with the interface rotations clamped too (rigid-joint boundary; "
                          "the hinges still free the rotations in the assembly)", ("w", "u", "theta"), None, True),
    "no-rotary-inertia": ("textbook Craig-Bampton on an element without rotary inertia "
                          "(frame_element(rotary_inertia=False))", ("w", "u"), None, False),
    "rigid-joints": ("Craig-Bampton of the structure with rigid (moment-carrying) joints instead of hinges",
                     ("w", "u", "theta"), "rigid", True),
}
#: Conversions from rad/s to Hz tried on every row: the exact one, and the two-digit pi of hand work.
CB_HZ_CONVERSIONS = {"2 pi": 1.0, "2 x 3.14": np.pi / 3.14}
#: Default grid of the scan (fixed-interface modes kept per booster and by the core).  Dense where the
#: published column is sensitive (few modes), sparse above; about 580 models per variant, each one
#: generalised eigenproblem of at most 256 coordinates: ~0.5 s per variant on one core.
CB_BOOSTER_GRID = tuple(range(1, 11)) + (12, 14, 17, 20, 25, 30, 36, 44)
CB_CORE_GRID = tuple(range(1, 21)) + tuple(range(22, 41, 2)) + (45, 50, 56, 64, 72, 84, 100, 120, 140, 164)


@dataclass(frozen=True)
class CBScanRow:
    """One Craig-Bampton model of the scan, compared with a reference column.

    Attributes
    ----------
    variant : str
        Key of :data:`CB_VARIANTS`.
    hz_conversion : str
        Key of :data:`CB_HZ_CONVERSIONS`.
    booster_modes, core_modes : int
        Fixed-interface modes kept per booster (every non-main part) and by the core (main part).
    n_dofs : int
        Model size: kept modes plus independent boundary DoFs.
    max_rel_diff, median_rel_diff : float
        ``max`` and median of ``|f / f_ref - 1|`` over the compared (elastic) modes.
    """

    variant: str
    hz_conversion: str
    booster_modes: int
    core_modes: int
    n_dofs: int
    max_rel_diff: float
    median_rel_diff: float


@dataclass(frozen=True)
class CraigBamptonScan:
    """Scan of Craig-Bampton retained counts and variants against a reference column (evidence, not a fit).

    Attributes
    ----------
    rows : tuple of CBScanRow
        Every model scanned, every variant and conversion.
    modes : tuple of int
        First and last compared mode (1-based, inclusive): 4-30 for the paper.
    reference : str
        What the rows are compared with.
    booster_grid, core_grid : tuple of int
        The retained counts scanned (capped per variant at the part's internal DoFs).
    """

    rows: tuple[CBScanRow, ...]
    modes: tuple[int, int]
    reference: str
    booster_grid: tuple[int, ...]
    core_grid: tuple[int, ...]

    def best(self, n: int = 5, key: str = "max_rel_diff", variant: str | None = None,
             hz_conversion: str | None = None) -> list[CBScanRow]:
        """Return the ``n`` rows with the smallest ``key``, optionally of one variant and conversion.

        Parameters
        ----------
        n : int
            Number of rows returned (fewer if fewer match).
        key : str
            :class:`CBScanRow` field sorted on: ``"max_rel_diff"`` or
            ``"median_rel_diff"``; ties go to the smaller model.
        variant : str, optional
            Keep only rows of this key of :data:`CB_VARIANTS`.
        hz_conversion : str, optional
            Keep only rows of this key of :data:`CB_HZ_CONVERSIONS`.

        Returns
        -------
        list of CBScanRow
            Ascending in ``key``, then in ``n_dofs``.

        Examples
        --------
        >>> rows = (CBScanRow("a", "2 pi", 4, 20, 30, 1e-3, 1e-4), CBScanRow("a", "2 pi", 6, 20, 34, 5e-4, 2e-4))
        >>> scan = CraigBamptonScan(rows, (4, 30), "toy", (4, 6), (20,))
        >>> [r.booster_modes for r in scan.best(1)], [r.booster_modes for r in scan.best(1, "median_rel_diff")]
        ([6], [4])
        """
        sel = [r for r in self.rows if (variant is None or r.variant == variant)
               and (hz_conversion is None or r.hz_conversion == hz_conversion)]
        return sorted(sel, key=lambda r: (getattr(r, key), r.n_dofs))[:n]

    def row(self, variant: str, booster_modes: int, core_modes: int, hz_conversion: str = "2 pi") -> CBScanRow:
        """Return the scanned row of given retained counts.

        Parameters
        ----------
        variant : str
            Key of :data:`CB_VARIANTS`.
        booster_modes, core_modes : int
            Fixed-interface modes kept per booster and by the core.
        hz_conversion : str
            Key of :data:`CB_HZ_CONVERSIONS`.

        Returns
        -------
        CBScanRow

        Raises
        ------
        FlexlvError
            If the scan holds no such row.

        Examples
        --------
        >>> scan = CraigBamptonScan((CBScanRow("a", "2 pi", 4, 20, 30, 1e-3, 1e-4),), (4, 30), "toy", (4,), (20,))
        >>> scan.row("a", 4, 20).n_dofs
        30
        >>> scan.row("a", 5, 20)
        Traceback (most recent call last):
        ...
        flexlv.errors.FlexlvError: no scanned row a 5/20 (2 pi); add the counts to the scan grid
        """
        for r in self.rows:
            if (r.variant, r.booster_modes, r.core_modes, r.hz_conversion) == \
                    (variant, booster_modes, core_modes, hz_conversion):
                return r
        raise FlexlvError(f"no scanned row {variant} {booster_modes}/{core_modes} ({hz_conversion}); "
                          f"add the counts to the scan grid")

    def to_json(self) -> str:
        import json
        from dataclasses import asdict
        return json.dumps({"reference": self.reference, "modes": list(self.modes),
                           "booster_grid": list(self.booster_grid), "core_grid": list(self.core_grid),
                           "variants": {k: v[0] for k, v in CB_VARIANTS.items()},
                           "hz_conversions": dict(CB_HZ_CONVERSIONS),
                           "rows": [asdict(r) for r in self.rows]}, indent=1)

    CSV_HEADERS = ("variant", "hz_conversion", "booster_modes", "core_modes", "dofs", "max_rel_diff",
                   "median_rel_diff")

    def csv_rows(self) -> list[list]:
        return [[r.variant, r.hz_conversion, r.booster_modes, r.core_modes, r.n_dofs, r.max_rel_diff,
                 r.median_rel_diff] for r in self.rows]


def _part_matrices_no_rotary_inertia(part) -> tuple[np.ndarray, np.ndarray]:
    from .fem.element import DOFS_PER_NODE, frame_element
    Ke, Me = frame_element(part.E_Pa, part.A_m2, part.I_m4, part.density_kg_m3, part.element_length_m,
                           rotary_inertia=False)
    K = np.zeros((part.n_dofs, part.n_dofs))
    M = np.zeros_like(K)
    for e in range(part.n_elements):
        s = slice(DOFS_PER_NODE * e, DOFS_PER_NODE * e + 6)
        K[s, s] += Ke
        M[s, s] += Me
    return K, M


@dataclass(frozen=True)
class _CBBasis:
    """Every fixed-interface mode of every part plus the constraint modes, projected once.

    Keeping the lowest ``k_i`` fixed-interface modes of part i is the submatrix on those columns and
    the boundary columns: one small eigenproblem per scanned model, no re-projection.
    """

    M: np.ndarray
    K: np.ndarray
    starts: tuple[int, ...]
    n_internal: tuple[int, ...]
    n_boundary: int

    def frequencies(self, counts, n_modes: int) -> np.ndarray:
        import scipy.linalg as sla
        n_eta = sum(self.n_internal)
        idx = np.concatenate([np.arange(s, s + k) for s, k in zip(self.starts, counts)]
                             + [np.arange(n_eta, n_eta + self.n_boundary)])
        lam = sla.eigh(self.K[np.ix_(idx, idx)], self.M[np.ix_(idx, idx)], eigvals_only=True,
                       subset_by_index=[0, n_modes - 1])
        return np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)


def _cb_basis(vehicle: Vehicle, components, rotary_inertia: bool) -> _CBBasis:
    import scipy.linalg as sla
    from .fem.assembly import PartsFE
    from .fem.element import COMPONENTS, DOFS_PER_NODE
    parts = PartsFE(vehicle)
    rep = parts.representative
    per_part, keys = [], []
    for i, (p, comp) in enumerate(zip(vehicle.parts, parts.components)):
        K, M = (comp.K.toarray(), comp.M.toarray()) if rotary_inertia else _part_matrices_no_rotary_inertia(p)
        nodes = sorted({p.node_at(j.z_m) for j in vehicle.joints if p.name in (j.part_a, j.part_b)})
        b = np.array([DOFS_PER_NODE * n + COMPONENTS.index(c) for n in nodes for c in components], dtype=int)
        ii = np.setdiff1d(np.arange(p.n_dofs), b)
        _, Phi = sla.eigh(K[np.ix_(ii, ii)], M[np.ix_(ii, ii)])
        Psi = -np.linalg.solve(K[np.ix_(ii, ii)], K[np.ix_(ii, b)])
        off = int(parts.offsets[i])
        per_part.append((off, b, ii, Phi, Psi, K, M))
        keys += [int(rep[off + j]) for j in b]  # a clamped DoF not joined to another is its own boundary DoF
    bnd = {r: k for k, r in enumerate(sorted(set(keys)))}
    n_eta = sum(x[2].size for x in per_part)
    R = np.zeros((parts.n_dofs, n_eta + len(bnd)))
    Mp = np.zeros((parts.n_dofs, parts.n_dofs))
    Kp = np.zeros_like(Mp)
    starts, c = [], 0
    for off, b, ii, Phi, Psi, K, M in per_part:
        starts.append(c)
        R[off + ii, c:c + ii.size] = Phi
        for jj, j in enumerate(b):
            col = n_eta + bnd[int(rep[off + j])]
            R[off + ii, col] += Psi[:, jj]
            R[off + j, col] = 1.0
        sl = slice(off, off + K.shape[0])
        Kp[sl, sl] = K
        Mp[sl, sl] = M
        c += ii.size
    return _CBBasis(R.T @ Mp @ R, R.T @ Kp @ R, tuple(starts), tuple(x[2].size for x in per_part), len(bnd))


def craig_bampton_scan(vehicle: Vehicle, reference_hz=None, modes: tuple[int, int] = (4, 30),
                       booster_grid=CB_BOOSTER_GRID, core_grid=CB_CORE_GRID, variants=tuple(CB_VARIANTS),
                       reference: str | None = None) -> CraigBamptonScan:
    """Which Craig-Bampton model, if any, gives a reference frequency column: a scan, never a fit.

    For each variant of :data:`CB_VARIANTS` and each pair (booster count k1, core count k2) of the
    grid, every booster (every part but the main one) keeps its lowest k1 fixed-interface modes and
    the main part its lowest k2, plus all constraint modes; the frequencies of modes
    ``modes[0]..modes[1]`` are compared with the reference, with the exact rad/s -> Hz conversion and
    with pi taken as 3.14 (:data:`CB_HZ_CONVERSIONS`).  Nothing is adjusted: each row is a model
    defined by its counts.

    Parameters
    ----------
    vehicle : Vehicle
    reference_hz : array_like, optional
        Reference frequencies of modes 1.. (Hz).  Default: the paper's published fixed-interface
        column (:func:`flexlv.published.paper_table1`).
    modes : (int, int)
        First and last compared mode, 1-based inclusive (default 4-30: the elastic modes of Table 1).
    booster_grid, core_grid : sequence of int
        Counts scanned; capped per variant at each part's internal DoFs.
    variants : sequence of str
        Keys of :data:`CB_VARIANTS`.
    reference : str, optional
        Description of the reference (for the report).

    Returns
    -------
    CraigBamptonScan
    """
    import dataclasses
    if reference_hz is None:
        from .published import paper_table1
        t = paper_table1()
        reference_hz = t.natural_freq["fixed-interface"]
        reference = reference or f"published fixed-interface column, {t.source}"
    ref = np.asarray(reference_hz, dtype=float)
    first, last = modes
    if not (1 <= first <= last <= ref.size):
        raise FlexlvError(f"modes must satisfy 1 <= first <= last <= {ref.size} (the reference's length), "
                          f"got {modes}")
    ref = ref[first - 1:last]
    if np.any(ref <= 0):
        raise FlexlvError("the compared reference modes must be positive (elastic) frequencies; "
                          "start `modes` after the rigid modes")
    main = vehicle.main_part
    boosters = [p.name for p in vehicle.parts if p.name != main]
    rows = []
    for name in variants:
        if name not in CB_VARIANTS:
            raise FlexlvError(f"unknown Craig-Bampton variant {name!r}; use any of {', '.join(CB_VARIANTS)}")
        _, components, joint_kind, rot = CB_VARIANTS[name]
        v = vehicle if joint_kind is None else dataclasses.replace(
            vehicle, joints=tuple(dataclasses.replace(j, kind=joint_kind) for j in vehicle.joints))
        basis = _cb_basis(v, components, rot)
        cap = dict(zip(v.part_names, basis.n_internal))
        seen = set()
        for k1 in booster_grid:
            for k2 in core_grid:
                counts = [min(k2 if n == main else k1, cap[n]) for n in v.part_names]
                key = tuple(counts)
                size = sum(counts) + basis.n_boundary
                if key in seen or size < last:
                    continue
                seen.add(key)
                f = basis.frequencies(counts, last)[first - 1:]
                for conv, factor in CB_HZ_CONVERSIONS.items():
                    e = np.abs(f * factor / ref - 1.0)
                    rows.append(CBScanRow(name, conv, counts[v.part_names.index(boosters[0])] if boosters else 0,
                                          counts[v.part_names.index(main)], size, float(e.max()),
                                          float(np.median(e))))
    return CraigBamptonScan(tuple(rows), (first, last), reference or "given reference column",
                            tuple(booster_grid), tuple(core_grid))
