"""The paper's reproduction as a study: one function per section, each returning a typed result.

Sections (each a frozen dataclass with ``to_json()`` and, where it has
figures, ``figures()`` returning ``{file stem: matplotlib Figure}``):

=====================  ==========================  ===========================================
function               result                      what
=====================  ==========================  ===========================================
:func:`models`         :class:`ModelSizes`         the FEM and every reduction, and their sizes
:func:`frequency_table` :class:`FrequencyTable`    Table 1 (beside the published one), Fig. 3
:func:`convergence`    :class:`ConvergenceResult`  frequency error against retained modes
:func:`cb_scan`        :class:`CBScanResult`       Craig-Bampton scan against the published column
:func:`frf_comparison` :class:`FrfComparison`      Fig. 4: FRFs of every model, errors vs the FEM
:func:`trajectory`     :class:`TrajectoryResult`   Figs. 7, 9, 11: the point-mass ascent
:func:`flight`         :class:`FlightResult`       Fig. 10: elastic response in flight
:func:`paper_study`    :class:`PaperStudy`         all of them
=====================  ==========================  ===========================================

Every analysis choice comes from ``vehicle.study_settings()`` (the vehicle
file's ``[study]`` table, else defaults derived from the vehicle), so the
study runs on any valid vehicle.  A section that cannot apply (no engines: no
gimbal input and no trajectory; not the paper's vehicle: no published
columns) is a :class:`NotApplicable` saying why, never an exception.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import FlexlvError

__all__ = ["NotApplicable", "ModelSizes", "FrequencyTable", "ConvergenceResult", "CBScanResult", "FrfComparison",
           "TrajectoryResult", "FlightResult", "PaperStudy", "models", "frequency_table", "convergence", "cb_scan",
           "frf_comparison", "trajectory", "flight", "paper_study", "table_modes", "DEFAULT_TABLE_MODES",
           "DEFAULT_N_FREQ", "PUBLISHED_MATCH_RTOL"]

#: Modes of the frequency table when the vehicle's study does not say: at most this many, capped by the
#: smallest model.
DEFAULT_TABLE_MODES = 30
#: Frequencies of the FRF grid (log-spaced over the study's band).
DEFAULT_N_FREQ = 2000
#: The vehicle is the paper's when its FEM elastic frequencies agree with the published FEM column to this.
PUBLISHED_MATCH_RTOL = 1e-3


def _nan_if_none(x) -> float:
    return float("nan") if x is None else float(x)


def _json_float(x):
    """A float for JSON: None for NaN and infinities."""
    x = float(x)
    return x if np.isfinite(x) else None


@dataclass(frozen=True)
class NotApplicable:
    """A section that cannot apply to this vehicle.

    Attributes
    ----------
    section : str
        The section's name.
    reason : str
        Why (for the report: "not applicable: <reason>").
    """

    section: str
    reason: str

    applicable = False

    def to_json(self) -> dict:
        """``{"section", "applicable": False, "reason"}``."""
        return {"section": self.section, "applicable": False, "reason": self.reason}

    def figures(self) -> dict:
        """No figures."""
        return {}


# ------------------------------------------------------------------ models
@dataclass(frozen=True)
class ModelSizes:
    """The FEM and every reduced model of the vehicle.

    Attributes
    ----------
    models : dict
        Method -> StructuralModel, for every method that applies (``fem`` first).
    not_applicable : dict
        Method -> why it cannot be built for this vehicle.
    """

    models: dict
    not_applicable: dict

    applicable = True
    HEADERS = ("model", "DoFs", "why this size")

    def rows(self) -> list[list]:
        """``[method, DoFs, size rule]`` per model."""
        return [[m, mdl.n_dofs, mdl.details.get("size_rule", "independent FE DoFs after the joints")]
                for m, mdl in self.models.items()]

    def to_json(self) -> dict:
        """Sizes by method, and the methods that do not apply with their reasons."""
        return {"section": "models", "applicable": True,
                "models": [{"method": r[0], "dofs": r[1], "size_rule": r[2]} for r in self.rows()],
                "not_applicable": dict(self.not_applicable)}


def models(vehicle) -> ModelSizes:
    """Build the FEM and every reduced model of ``vehicle`` (:func:`flexlv.cms.registry.model_names`).

    Parameters
    ----------
    vehicle : Vehicle

    Returns
    -------
    ModelSizes
        A reduction that cannot be built for this vehicle (for example the
        fixed-interface method on a part no interface holds) is listed in
        ``not_applicable`` with the reduction's own message.

    Raises
    ------
    FlexlvError
        If the FE model itself cannot be built.
    """
    from ..cms.reduce import build_model
    from ..cms.registry import model_names
    built, skipped = {}, {}
    for m in model_names():
        try:
            built[m] = build_model(vehicle, m)
        except FlexlvError as e:
            if m == "fem":
                raise
            skipped[m] = str(e)
    return ModelSizes(built, skipped)


# ------------------------------------------------------- Table 1, Fig. 3
def table_modes(vehicle, model_sizes: ModelSizes) -> tuple[int, str | None]:
    """Modes of the frequency table, and a note when the study's count had to be capped.

    The vehicle's ``study_settings().n_modes`` if given, else
    ``min(DEFAULT_TABLE_MODES, n_dofs of the smallest model)``; never more
    than the smallest model has.

    Parameters
    ----------
    vehicle : Vehicle
    model_sizes : ModelSizes
        Its models (:func:`models`).

    Returns
    -------
    n_modes : int
    note : str or None
        Why the study's count was capped, if it was.
    """
    smallest = min(mdl.n_dofs for mdl in model_sizes.models.values())
    asked = vehicle.study_settings().n_modes
    if asked is None:
        return min(DEFAULT_TABLE_MODES, smallest), None
    if asked > smallest:
        small = min(model_sizes.models, key=lambda m: model_sizes.models[m].n_dofs)
        return smallest, (f"study.n_modes = {asked} is more than the {small} model's {smallest} DoFs: "
                          f"the table shows {smallest} modes")
    return asked, None


@dataclass(frozen=True)
class FrequencyTable:
    """Table 1 and Fig. 3: every model's natural frequencies, beside the published ones for the paper's vehicle.

    Attributes
    ----------
    comparison : FrequencyComparison
        Lowest ``n_modes`` frequencies (Hz) of every model.
    n_rigid : int
        Rigid modes (ratio undefined).
    published : PublishedTable1 or None
        The paper's Table 1, when this is the paper's vehicle (its FEM elastic
        frequencies agree with the published FEM column to
        :data:`PUBLISHED_MATCH_RTOL`); else None.
    n_published : int
        Modes compared with the published columns (0 when not the paper's).
    note : str or None
        Why the mode count was capped, if it was.
    """

    comparison: object
    n_rigid: int
    published: object
    n_published: int
    note: str | None

    applicable = True

    @property
    def n_modes(self) -> int:
        return self.comparison.n_modes

    @property
    def methods(self) -> tuple[str, ...]:
        return self.comparison.methods

    @property
    def is_paper_vehicle(self) -> bool:
        return self.published is not None

    def _published(self, m: str, k: int) -> float:
        if self.published is None or k >= self.n_published or m not in self.published.natural_freq:
            return float("nan")
        return float(self.published.natural_freq[m][k])

    def table(self) -> tuple[list[str], list[list]]:
        """Headers and rows: per method, flexlv's frequency, the published one and ``flexlv/published - 1``."""
        headers = ["mode"]
        for m in self.methods:
            headers += [f"{m} flexlv (Hz)", f"{m} published (Hz)", f"{m} flexlv/published - 1"]
        rows = []
        for k in range(self.n_modes):
            row = [k + 1]
            for m in self.methods:
                f, p = float(self.comparison.natural_freq[m][k]), self._published(m, k)
                row += [f, p, f / p - 1.0 if p > 0 else float("nan")]
            rows.append(row)
        return headers, rows

    def ratio_table(self) -> tuple[list[str], list[list]]:
        """omega'/omega_0 of every reduced model, flexlv's and published (Fig. 3's data)."""
        red = [m for m in self.methods if m != "fem"]
        headers = ["mode"] + [f"{m} ratio" for m in red] + [f"{m} published ratio" for m in red]
        pub_ratio = {m: (self.published.ratio(m) if self.published is not None and m in self.published.natural_freq
                         else None) for m in red}
        rows = [[k + 1] + [float(self.comparison.ratio(m)[k]) for m in red]
                + [float(pub_ratio[m][k]) if pub_ratio[m] is not None and k < self.n_published else float("nan")
                   for m in red] for k in range(self.n_modes)]
        return headers, rows

    def frequency_ratio_table(self) -> tuple[list[str], list[list]]:
        """The earlier ``table1_frequencies.csv`` layout: FEM, then each method and its ratio."""
        red = [m for m in self.methods if m != "fem"]
        headers = ["mode", "FEM (Hz)"]
        for m in red:
            headers += [f"{m} (Hz)", f"{m} ratio"]
        rows = [[k + 1, float(self.comparison.natural_freq["fem"][k])]
                + [v for m in red for v in (float(self.comparison.natural_freq[m][k]), float(self.comparison.ratio(m)[k]))]
                for k in range(self.n_modes)]
        return headers, rows

    ERROR_HEADERS = ("method", "DoFs", "max abs(ratio - 1)", "median abs(ratio - 1)", "worst mode",
                     "max abs(flexlv/published - 1)", "median abs(flexlv/published - 1)")

    def error_rows(self) -> list[list]:
        """Per method: errors of the ratio against our FEM, and differences from the published column."""
        n_rig, n_pub = self.n_rigid, self.n_published
        rows = []
        for m in self.methods:
            if self.published is not None and m in self.published.natural_freq and n_pub > n_rig:
                e_pub = np.abs(self.comparison.natural_freq[m][n_rig:n_pub]
                               / self.published.natural_freq[m][n_rig:n_pub] - 1)
                pub_max, pub_med = float(e_pub.max()), float(np.median(e_pub))
            else:
                pub_max = pub_med = float("nan")
            if m == "fem" or self.n_modes <= n_rig:
                rows.append([m, self.comparison.dofs[m], float("nan"), float("nan"), "-", pub_max, pub_med])
                continue
            e = np.abs(self.comparison.ratio(m)[n_rig:] - 1)
            rows.append([m, self.comparison.dofs[m], float(e.max()), float(np.median(e)), int(np.argmax(e)) + n_rig + 1,
                         pub_max, pub_med])
        return rows

    def to_json(self) -> dict:
        """Frequencies by method, the published ones (paper's vehicle only), and the error table."""
        keys = ["method", "dofs", "max_rel_error", "median_rel_error", "worst_mode", "max_rel_diff_published",
                "median_rel_diff_published"]
        return {"section": "table1", "applicable": True, "n_modes": self.n_modes, "n_rigid": self.n_rigid,
                "note": self.note, "paper_vehicle": self.is_paper_vehicle, "n_published": self.n_published,
                "natural_freq_hz": {m: [float(f) for f in self.comparison.natural_freq[m]] for m in self.methods},
                "published_hz": None if self.published is None else
                {m: [float(f) for f in self.published.natural_freq[m][:self.n_published]]
                 for m in self.methods if m in self.published.natural_freq},
                "errors": [{k: (_json_float(v) if isinstance(v, float) else v) for k, v in zip(keys, r)}
                           for r in self.error_rows()]}

    def figures(self) -> dict:
        """``{"fig3_frequency_ratio": Fig. 3}`` (published ratios overlaid for the paper's vehicle)."""
        from .. import plots
        return {"fig3_frequency_ratio": plots.frequency_ratio_figure(self.comparison, published=self.published)}


def frequency_table(vehicle, model_sizes: ModelSizes | None = None, n_modes: int | None = None) -> FrequencyTable:
    """Table 1 and Fig. 3 of a vehicle.

    Parameters
    ----------
    vehicle : Vehicle
    model_sizes : ModelSizes, optional
        Models already built by :func:`models` (built here when not given).
    n_modes : int, optional
        Modes in the table; default :func:`table_modes`.

    Returns
    -------
    FrequencyTable
    """
    from ..comparison import compare_frequencies
    from ..published import paper_table1
    model_sizes = model_sizes or models(vehicle)
    note = None
    if n_modes is None:
        n_modes, note = table_modes(vehicle, model_sizes)
    cmp = compare_frequencies(vehicle, tuple(model_sizes.models), n_modes, models=model_sizes.models)
    n_rig = model_sizes.models["fem"].n_rigid
    pub = paper_table1()
    n_pub = min(n_modes, pub.n_modes)
    # the published values belong to the paper's vehicle only: recognised by its FEM frequencies
    paper_like = n_rig == 3 and n_pub > n_rig and bool(np.all(
        np.abs(cmp.natural_freq["fem"][n_rig:n_pub] / pub.natural_freq["fem"][n_rig:n_pub] - 1)
        < PUBLISHED_MATCH_RTOL))
    return FrequencyTable(cmp, n_rig, pub if paper_like else None, n_pub if paper_like else 0, note)


# ------------------------------------------------------------ convergence
@dataclass(frozen=True)
class ConvergenceResult:
    """Frequency error of each synthesis method against model size.

    Attributes
    ----------
    study : ConvergenceStudy
        Rows of every method that applies.
    not_applicable : dict
        Method -> why its convergence study could not run on this vehicle.
    """

    study: object
    not_applicable: dict

    applicable = True
    HEADERS = ("method", "retained", "DoFs", "max rel. error", "median rel. error")
    CSV_HEADERS = ("method", "retained", "dofs", "max_rel_error", "median_rel_error")

    @property
    def n_modes(self) -> int:
        return self.study.n_modes

    def rows(self) -> list[list]:
        """``[method, retained per part, DoFs, max, median]`` per model of the study."""
        return [[r["method"], " ".join(f"{k}={v}" for k, v in r["retained"].items()), r["dofs"],
                 r["max_rel_error"], r["median_rel_error"]] for r in self.study.rows]

    def to_json(self) -> dict:
        """The study's rows and the methods that do not apply."""
        return {"section": "convergence", "applicable": True, "n_modes": self.n_modes,
                "rows": [dict(r) for r in self.study.rows], "not_applicable": dict(self.not_applicable)}

    def figures(self) -> dict:
        """``{"convergence": figure}``."""
        from .. import plots
        return {"convergence": plots.convergence_figure(self.study)}


def convergence(vehicle, n_modes: int, methods=None) -> ConvergenceResult | NotApplicable:
    """Convergence of every synthesis method with retained modes (:func:`flexlv.comparison.convergence_study`).

    Parameters
    ----------
    vehicle : Vehicle
    n_modes : int
        Elastic modes compared with the FEM.
    methods : sequence of str, optional
        Default: every synthesis method.

    Returns
    -------
    ConvergenceResult, or NotApplicable when no method could run
        A method whose study raises on this vehicle is left out, with the
        reason in ``not_applicable``.
    """
    from ..cms.registry import model_names
    from ..comparison import ConvergenceStudy, convergence_study
    rows, skipped = [], {}
    for m in ([m for m in model_names() if m != "fem"] if methods is None else methods):
        try:
            rows += convergence_study(vehicle, n_modes=n_modes, methods=(m,)).rows
        except FlexlvError as e:
            skipped[m] = str(e)
    if not rows:
        return NotApplicable("convergence", "no synthesis method could run: "
                             + "; ".join(f"{m}: {r}" for m, r in skipped.items()))
    return ConvergenceResult(ConvergenceStudy(rows, n_modes), skipped)


# ---------------------------------------------------- Craig-Bampton scan
@dataclass(frozen=True)
class CBScanResult:
    """The scan of Craig-Bampton retained counts against the published fixed-interface column.

    Attributes
    ----------
    scan : CraigBamptonScan
        Every scanned row (:func:`flexlv.comparison.craig_bampton_scan`).
    file_counts : CBScanRow or None
        The textbook row at the vehicle file's retained counts (None when
        outside the grid).
    """

    scan: object
    file_counts: object

    applicable = True
    HEADERS = ("variant", "Hz conversion", "k1 (booster)", "k2 (core)", "DoFs", "max abs(ours/published - 1)",
               "median abs(ours/published - 1)", "row")

    def best_rows(self) -> list[list]:
        """The best row of every variant and conversion, then the vehicle file's counts."""
        from ..comparison import CB_HZ_CONVERSIONS, CB_VARIANTS
        rows = []
        for variant in CB_VARIANTS:
            for conv in CB_HZ_CONVERSIONS:
                for r in self.scan.best(1, variant=variant, hz_conversion=conv):
                    rows.append([variant, conv, r.booster_modes, r.core_modes, r.n_dofs, r.max_rel_diff,
                                 r.median_rel_diff, "best of the grid"])
        if self.file_counts is not None:
            r = self.file_counts
            rows.append(["textbook", r.hz_conversion, r.booster_modes, r.core_modes, r.n_dofs, r.max_rel_diff,
                         r.median_rel_diff, "the vehicle file's counts (flexlv's fixed-interface model)"])
        return rows

    @property
    def best(self):
        """The best row of the whole scan."""
        return self.scan.best(1)[0]

    @property
    def best_textbook(self):
        """The best textbook row with the exact Hz conversion."""
        return self.scan.best(1, variant="textbook", hz_conversion="2 pi")[0]

    def to_json(self) -> dict:
        """Grid, compared modes, the best rows and the file's counts (all rows: ``scan.csv_rows()``)."""
        keys = ["variant", "hz_conversion", "booster_modes", "core_modes", "dofs", "max_rel_diff",
                "median_rel_diff", "row"]
        return {"section": "cb_scan", "applicable": True, "reference": self.scan.reference,
                "modes": list(self.scan.modes), "n_rows": len(self.scan.rows),
                "booster_grid": list(self.scan.booster_grid), "core_grid": list(self.scan.core_grid),
                "best": [dict(zip(keys, r)) for r in self.best_rows()]}


def cb_scan(vehicle, table: FrequencyTable) -> CBScanResult | NotApplicable:
    """The Craig-Bampton scan (:func:`flexlv.comparison.craig_bampton_scan`): only for the paper's vehicle.

    Parameters
    ----------
    vehicle : Vehicle
    table : FrequencyTable
        Its :func:`frequency_table` (says whether this is the paper's vehicle).

    Returns
    -------
    CBScanResult, or NotApplicable for any other vehicle
    """
    from ..comparison import craig_bampton_scan
    if not table.is_paper_vehicle:
        return NotApplicable("cb_scan", "the published fixed-interface column belongs to the paper's vehicle; "
                                        f"this vehicle's FEM frequencies differ from the published FEM column by "
                                        f"more than {PUBLISHED_MATCH_RTOL:g}")
    scan = craig_bampton_scan(vehicle, modes=(table.n_rigid + 1, table.n_published))
    counts = {p.name: p.retained_modes for p in vehicle.parts}
    k2 = counts.get(vehicle.main_part)
    k1 = next((c for n, c in counts.items() if n != vehicle.main_part), None)
    try:
        row = scan.row("textbook", k1, k2)
    except FlexlvError:
        row = None  # counts outside the grid
    return CBScanResult(scan, row)


# -------------------------------------------------------------- Fig. 4
def _units(input: str, output: str) -> str:
    from ..plant import QUANTITY_UNITS
    q = output.partition("_")[0]
    unit = "m" if q in ("wbar", "ubar") else QUANTITY_UNITS.get(q, "?")
    return f"{unit}/{'rad' if input == 'delta' else 'N'}"


@dataclass(frozen=True)
class FrfComparison:
    """Fig. 4: the frequency responses of every model on the study's paths, and their errors against the FEM.

    Attributes
    ----------
    input : str
        Plant input (the study's ``frf_input``).
    outputs : tuple of str
        Plant outputs (the study's ``frf_outputs``).
    band_hz : (float, float)
    damping : float
        Modal damping ratio of the flexible plants.
    omega : ndarray
        Frequencies (rad/s).
    responses : dict
        Output -> {method -> ``control.FrequencyResponseData``}.
    errors : dict
        Output -> list of :class:`~flexlv.frf.FrfError`.
    dofs : dict
        Method -> model size.
    """

    input: str
    outputs: tuple
    band_hz: tuple
    damping: float
    omega: np.ndarray
    responses: dict
    errors: dict
    dofs: dict

    applicable = True
    HEADERS = ("input", "output", "method", "peak-normalised error", "median rel. magnitude error", "H-inf relative")

    def rows(self) -> list[list]:
        """One row per output and reduced model."""
        return [[self.input, o, e.method, e.peak_normalised_error, e.median_rel_mag_error, _nan_if_none(e.hinf_rel)]
                for o in self.outputs for e in self.errors[o]]

    def figure_stem(self, output: str) -> str:
        """File stem of the Bode figure of ``output``.

        Parameters
        ----------
        output : str
        """
        return f"fig4_bode_{self.input}_{output}"

    def to_json(self) -> dict:
        """Path, band, damping and the error measures."""
        return {"section": "frf", "applicable": True, "input": self.input, "outputs": list(self.outputs),
                "band_hz": list(self.band_hz), "damping": self.damping, "n_freq": int(self.omega.size),
                "errors": {o: [{"method": e.method, "peak_normalised_error": e.peak_normalised_error,
                                "median_rel_mag_error": e.median_rel_mag_error, "hinf_diff": e.hinf_diff,
                                "hinf_rel": e.hinf_rel} for e in self.errors[o]] for o in self.outputs}}

    def figures(self) -> dict:
        """One Bode figure per output: ``{"fig4_bode_<input>_<output>": figure}``."""
        from .. import plots
        return {self.figure_stem(o): plots.bode_figure(self.responses[o], self.input, o, self.errors[o],
                                                       self.damping, _units(self.input, o), self.dofs)
                for o in self.outputs}


def frf_comparison(model_sizes: ModelSizes, hinf: bool = True, n_freq: int = DEFAULT_N_FREQ,
                   solver: str = "modal") -> FrfComparison | NotApplicable:
    """Fig. 4 of a vehicle: FRFs of every model on the study's input/outputs, band and damping.

    Parameters
    ----------
    model_sizes : ModelSizes
        The models (:func:`models`); the FEM is the reference.
    hinf : bool
        Also the H-infinity norms of the differences (slycot).
    n_freq : int
        Frequencies of the log grid over the study's ``frf_band_hz``.
    solver : {"modal", "python-control"}

    Returns
    -------
    FrfComparison, or NotApplicable when the vehicle has no engines and the input is ``delta``
    """
    from ..frf import compare_frequency_responses, frequency_grid
    mdl = model_sizes.models
    vehicle = mdl["fem"].vehicle
    s = vehicle.study_settings()
    if s.frf_input == "delta" and not vehicle.engines:
        return NotApplicable("frf", f"vehicle {vehicle.name!r} has no engines: there is no gimbal input delta")
    omega = frequency_grid(s.frf_band_hz[0], s.frf_band_hz[1], n_freq)
    responses, errors = {}, {}
    for o in s.frf_outputs:
        responses[o], errors[o] = compare_frequency_responses(mdl, s.frf_input, o, omega, damping=s.frf_damping,
                                                              hinf=hinf, solver=solver)
    return FrfComparison(s.frf_input, tuple(s.frf_outputs), tuple(s.frf_band_hz), float(s.frf_damping), omega,
                         responses, errors, {m: x.n_dofs for m, x in mdl.items()})


# ------------------------------------------------------ Figs. 7, 9, 11
@dataclass(frozen=True)
class TrajectoryResult:
    """Figs. 7, 9, 11: the point-mass ascent.

    Attributes
    ----------
    ascent : Ascent
    """

    ascent: object

    applicable = True

    @property
    def times(self) -> list[float]:
        """Times (s) of the table: the pitch program's breakpoints and the end."""
        return sorted(set(float(t) for t in self.ascent.parameters.pitch_program.times_s) | {float(self.ascent.t[-1])})

    def rows(self) -> list[list[float]]:
        """State at :attr:`times` (:func:`flexlv.summary.trajectory_rows`)."""
        from ..summary import trajectory_rows
        return trajectory_rows(self.ascent, self.times)

    @property
    def csv_stem(self) -> str:
        return f"trajectory_{float(self.ascent.t[-1]):g}s"

    def to_json(self) -> dict:
        """Parameters and the state at the table's times (km, deg)."""
        from ..summary import TRAJ_HEADERS
        p = self.ascent.parameters
        return {"section": "trajectory", "applicable": True, "mass_kg": p.mass_kg, "thrust_N": p.thrust_N,
                "gravity_m_s2": p.gravity_m_s2, "headers": list(TRAJ_HEADERS), "rows": self.rows()}

    def figures(self) -> dict:
        """``fig7_pitch``, ``fig9_gamma_delta``, ``fig11_distances``."""
        from .. import plots
        return {"fig7_pitch": plots.pitch_figure(self.ascent),
                "fig9_gamma_delta": plots.flight_angles_figure(self.ascent),
                "fig11_distances": plots.distances_figure(self.ascent)}


def trajectory(vehicle, t=None) -> TrajectoryResult | NotApplicable:
    """The ascent of ``vehicle`` (:func:`flexlv.ascent`).

    Parameters
    ----------
    vehicle : Vehicle
    t : array_like, optional
        Time grid (s); default that of :func:`flexlv.ascent`.

    Returns
    -------
    TrajectoryResult, or NotApplicable when the vehicle cannot fly one (no engines, or too little thrust)
    """
    from ..trajectory import ascent
    try:
        return TrajectoryResult(ascent(t, vehicle=vehicle))
    except FlexlvError as e:
        return NotApplicable("trajectory", str(e))


# ------------------------------------------------------------- Fig. 10
@dataclass(frozen=True)
class FlightResult:
    """Fig. 10: the elastic response of every model in flight.

    Attributes
    ----------
    responses : dict
        Method -> ``control.TimeResponseData`` (the study's ``flight_outputs``, m).
    output : str
        Output of the deflection figure (``w_cg`` when among the outputs).
    zoom_window_s : (float, float)
        Window of the zoomed panel (the study's ``zoom_window_s``, else the
        last 10 % of the flight).
    station_outputs : tuple of str
        Outputs of the station figure (``w`` at the study's stations).
    damping : float
        Modal damping ratio.
    dt_s : float
        Time step (s).
    solver : str
    """

    responses: dict
    output: str
    zoom_window_s: tuple
    station_outputs: tuple
    damping: float
    dt_s: float
    solver: str

    applicable = True

    def summary(self) -> tuple[list[str], list[list]]:
        """Peak deflections (:func:`flexlv.summary.response_summary`)."""
        from ..summary import response_summary
        return response_summary(self.responses)

    @property
    def outputs(self) -> tuple[str, ...]:
        return tuple(next(iter(self.responses.values())).output_labels)

    def to_json(self) -> dict:
        """Choices and the peak table."""
        _, rows = self.summary()
        keys = ["method", "output", "peak_mm", "signed_peak_mm", "rel_error_vs_fem"]
        return {"section": "flight", "applicable": True, "outputs": list(self.outputs), "damping": self.damping,
                "dt_s": self.dt_s, "solver": self.solver, "zoom_window_s": list(self.zoom_window_s),
                "summary": [{k: (_json_float(v) if isinstance(v, float) else v) for k, v in zip(keys, r)}
                            for r in rows]}

    def figures(self) -> dict:
        """``fig10_deflection`` and ``stations`` (the first model's response)."""
        from .. import plots
        title = None if self.output == "w_cg" else \
            f"Transverse elastic deflection {self.output} (paper Fig. 10; rigid-body motion removed)"
        first = next(iter(self.responses.values()))
        return {"fig10_deflection": plots.deflection_figure(self.responses, output=self.output,
                                                            zoom=self.zoom_window_s, title=title),
                "stations": plots.stations_figure(first, outputs=self.station_outputs)}


def flight(model_sizes: ModelSizes, traj: TrajectoryResult | NotApplicable, dt_s: float | None = None,
           solver: str = "modal") -> FlightResult | NotApplicable:
    """Fig. 10 of a vehicle: :func:`flexlv.flight_response` of every model on the trajectory's delta(t).

    Parameters
    ----------
    model_sizes : ModelSizes
    traj : TrajectoryResult or NotApplicable
        The :func:`trajectory` section.
    dt_s : float, optional
        Time step (s); default :data:`flexlv.response.DEFAULT_FLIGHT_DT_S`.
    solver : {"modal", "python-control"}

    Returns
    -------
    FlightResult, or NotApplicable when there is no trajectory
    """
    from ..response import DEFAULT_FLIGHT_DT_S, flight_response
    if isinstance(traj, NotApplicable):
        return NotApplicable("flight", f"no trajectory: {traj.reason}")
    dt_s = DEFAULT_FLIGHT_DT_S if dt_s is None else float(dt_s)
    vehicle = model_sizes.models["fem"].vehicle
    s = vehicle.study_settings()
    responses = {m: flight_response(mdl, traj.ascent, dt_s=dt_s, damping=s.flight_damping,
                                    outputs=s.flight_outputs, solver=solver)
                 for m, mdl in model_sizes.models.items()}
    outputs = list(s.flight_outputs)
    w_out = [o for o in outputs if o.startswith("w_")]
    output = "w_cg" if "w_cg" in outputs else (w_out[0] if w_out else outputs[0])
    t0, t1 = float(traj.ascent.t[0]), float(traj.ascent.t[-1])
    zoom = tuple(s.zoom_window_s) if s.zoom_window_s else (t0 + 0.9 * (t1 - t0), t1)
    stations = tuple(f"w_{st}" for st in s.stations if f"w_{st}" in outputs) or tuple(w_out)
    return FlightResult(responses, output, zoom, stations, float(s.flight_damping), dt_s, solver)


# ------------------------------------------------------------ the whole study
@dataclass(frozen=True)
class PaperStudy:
    """Every section of the paper's reproduction for one vehicle (see :func:`paper_study`).

    Attributes
    ----------
    vehicle_name : str
    models : ModelSizes
    table1 : FrequencyTable
    convergence : ConvergenceResult or NotApplicable
    cb_scan : CBScanResult or NotApplicable
    frf : FrfComparison or NotApplicable
    trajectory : TrajectoryResult or NotApplicable
    flight : FlightResult or NotApplicable
    timings : tuple of (str, float)
        Wall time (s) of each stage.
    """

    vehicle_name: str
    models: ModelSizes
    table1: FrequencyTable
    convergence: object
    cb_scan: object
    frf: object
    trajectory: object
    flight: object
    timings: tuple

    SECTIONS = ("models", "table1", "convergence", "cb_scan", "frf", "trajectory", "flight")

    def sections(self) -> dict:
        """Section name -> result, in report order."""
        return {k: getattr(self, k) for k in self.SECTIONS}

    def to_json(self) -> dict:
        """Every section's ``to_json()``, by section name."""
        return {"vehicle": self.vehicle_name, **{k: v.to_json() for k, v in self.sections().items()},
                "timings_s": {k: t for k, t in self.timings}}

    def figures(self) -> dict:
        """Every section's figures, by file stem."""
        out = {}
        for v in self.sections().values():
            if hasattr(v, "figures"):
                out.update(v.figures())
        return out


def paper_study(vehicle, hinf: bool = True, progress: Callable[[str], None] | None = None, *,
                dt_s: float | None = None, n_freq: int = DEFAULT_N_FREQ, solver: str = "modal") -> PaperStudy:
    """The paper's reproduction on any vehicle: every section, choices from ``vehicle.study_settings()``.

    Parameters
    ----------
    vehicle : Vehicle
    hinf : bool
        Include the H-infinity norms of the FRF errors (slycot).
    progress : callable, optional
        Called with one line per finished stage, ``"<stage> (<seconds> s)"``.
    dt_s : float, optional
        Time step of the flight response (s); default 1 ms.
    n_freq : int
        Frequencies of the FRF grid.
    solver : {"modal", "python-control"}
        Solver of the FRFs and the flight response.

    Returns
    -------
    PaperStudy
    """
    from ..frf import check_solver
    solver = check_solver(solver)
    say = progress or (lambda s: None)
    timings = []
    clock = [_time.perf_counter()]

    def stage(name: str) -> None:
        now = _time.perf_counter()
        timings.append((name, now - clock[0]))
        say(f"{name} ({now - clock[0]:.2f} s)")
        clock[0] = now

    ms = models(vehicle)
    stage("FE model and the reductions")
    table = frequency_table(vehicle, ms)
    stage("Table 1 and Fig. 3")
    scan = cb_scan(vehicle, table)
    stage("Craig-Bampton scan")
    conv = convergence(vehicle, table.n_modes)
    stage("convergence study")
    frf = frf_comparison(ms, hinf=hinf, n_freq=n_freq, solver=solver)
    stage("Fig. 4 frequency responses")
    traj = trajectory(vehicle)
    stage("trajectory, Figs. 7, 9, 11")
    fl = flight(ms, traj, dt_s=dt_s, solver=solver)
    stage("flight responses, Fig. 10")
    return PaperStudy(vehicle.name, ms, table, conv, scan, frf, traj, fl, tuple(timings))
