"""``flexlv reproduce``: rebuild every result of the paper into one report folder.

The report is assembled as a list of blocks (headings, text, tables, figures)
rendered twice: Markdown (``report.md``) and a self-contained HTML page with
the figures inlined (``report.html``).  It is written into a temporary folder
beside the target and swapped into place only when complete
(:func:`flexlv.io.output.output_folder`), so a failure or an interrupt halfway
never leaves a report that looks finished, and never touches the user's files.
"""

from __future__ import annotations

import base64
import html
import platform
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from .errors import FlexlvError

__all__ = ["reproduce", "Report"]

REPORT_MARKER = "report.md"


@dataclass
class Report:
    """Blocks of a report: ``("h", level, text)``, ``("p", text)``, ``("table", headers, rows)``,
    ``("img", filename, caption)``."""

    title: str
    blocks: list = field(default_factory=list)

    def h(self, text: str, level: int = 2):
        self.blocks.append(("h", level, text))

    def p(self, text: str):
        self.blocks.append(("p", text))

    def table(self, headers, rows, digits: int = 6):
        from .tables import fmt
        self.blocks.append(("table", list(headers), [[fmt(v, digits) for v in r] for r in rows]))

    def img(self, filename: str, caption: str):
        self.blocks.append(("img", filename, caption))

    def markdown(self) -> str:
        out = [f"# {self.title}", ""]
        for b in self.blocks:
            if b[0] == "h":
                out += ["#" * b[1] + " " + b[2], ""]
            elif b[0] == "p":
                out += [b[1], ""]
            elif b[0] == "table":
                out.append("| " + " | ".join(b[1]) + " |")
                out.append("|" + "|".join("---" for _ in b[1]) + "|")
                out += ["| " + " | ".join(r) + " |" for r in b[2]]
                out.append("")
            elif b[0] == "img":
                out += [f"![{b[2]}]({b[1]})", "", f"*{b[2]}*", ""]
        return "\n".join(out)

    def html(self, folder: Path) -> str:
        body = [f"<h1>{html.escape(self.title)}</h1>"]
        for b in self.blocks:
            if b[0] == "h":
                body.append(f"<h{b[1]}>{html.escape(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                body.append(f"<p>{html.escape(b[1])}</p>")
            elif b[0] == "table":
                head = "".join(f"<th>{html.escape(h)}</th>" for h in b[1])
                rows = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in b[2])
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
            elif b[0] == "img":
                data = base64.b64encode((folder / b[1]).read_bytes()).decode("ascii")
                body.append(f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(b[2])}">'
                            f"<figcaption>{html.escape(b[2])}</figcaption></figure>")
        style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.45}"
                 "table{border-collapse:collapse;margin:1em 0;font-size:0.85em}"
                 "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}"
                 "img{max-width:100%}figcaption{font-style:italic;font-size:0.9em}")
        return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(self.title)}</title>"
                f"<style>{style}</style></head><body>{''.join(body)}</body></html>")


def _versions() -> list[list[str]]:
    import control
    import matplotlib
    import scipy
    from . import __version__
    try:
        import slycot
        sly = getattr(slycot, "__version__", "installed")
    except ImportError:  # pragma: no cover - slycot is a dependency
        sly = "not installed"
    return [["flexlv", __version__], ["python", platform.python_version()], ["numpy", np.__version__],
            ["scipy", scipy.__version__], ["control", control.__version__], ["slycot", sly],
            ["matplotlib", matplotlib.__version__]]


def _write_csv(folder: Path, name: str, headers, rows) -> None:
    from .tables import csv_text
    (folder / name).write_text(csv_text(headers, rows))


def _check_target(out: Path, force: bool = False) -> Path:
    """Refuse a report folder flexlv may not replace (rules: :mod:`flexlv.io.output`)."""
    from .io.output import check_out_dir
    return check_out_dir(out, "--out", force)


def reproduce(vehicle, out: str | Path = "flexlv-report", progress: Callable[[str], None] | None = None,
              hinf: bool = True, force: bool = False) -> Path:
    """Rebuild the paper's results (Table 1, Figs. 3, 4, 7, 9, 10, 11) into ``out``.

    The report is built in a hidden ``.NAME.partial-*`` folder beside ``out``
    and swapped in only when complete, with a manifest (``.flexlv-manifest.json``)
    of every file.  ``out`` is replaced only if it is new, empty, or an
    earlier flexlv output whose manifest still matches exactly.

    Parameters
    ----------
    vehicle : Vehicle
    out : path
        Report folder.
    progress : callable, optional
        Called with one line per finished stage.
    hinf : bool
        Include the H-infinity norms of the FRF errors (slycot).
    force : bool
        Write the report's files into a folder that is not flexlv's own,
        overwriting files of the same names and leaving every other file
        alone (never the current, a parent, the home or the root folder).

    Returns
    -------
    Path
        The report's ``report.html``.

    Raises
    ------
    FlexlvError
        If ``out`` may not be replaced; the message names the file found.
    """
    from .io.output import output_folder
    say = progress or (lambda s: None)
    with output_folder(out, "--out", force=force, command="reproduce") as tmp:
        _build(vehicle, tmp, say, hinf)
    return Path(out) / "report.html"


def _build(vehicle, folder: Path, say, hinf: bool) -> None:
    from . import plots
    from .cms.reduce import ALL_METHODS, build_model
    from .comparison import CB_HZ_CONVERSIONS, CB_VARIANTS, compare_frequencies, convergence_study
    from .response import compare_frequency_responses, flight_response, frequency_grid
    from .trajectory import ascent

    rep = Report(f"flexlv: the strap-on launch vehicle paper rebuilt ({vehicle.name})")
    clock = time.perf_counter()

    def stage(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        say(f"{name} ({now - clock:.2f} s)")
        clock = now

    from .comparison import craig_bampton_scan
    from .published import paper_table1

    pub = paper_table1()
    rep.p("Every number and figure below was computed by flexlv when this report was written, and set beside "
          f"the paper's published values where the paper prints them ({pub.source}). The FEM of this toolbox "
          "is the reference of the ratio omega'/omega_0; the published ratios are published method / published "
          "FEM.")

    # 1. models -----------------------------------------------------------
    models = {m: build_model(vehicle, m) for m in ALL_METHODS}
    stage("FE model and the three reductions")
    rep.h("1. Models")
    size_rows = [[m, models[m].n_dofs, models[m].details.get("size_rule", "independent FE DoFs after the joints")]
                 for m in ALL_METHODS]
    rep.table(["model", "DoFs", "why this size"], size_rows)
    _write_csv(folder, "model_sizes.csv", ["model", "dofs", "size_rule"], size_rows)

    # 2. Table 1 and Fig. 3 -------------------------------------------------
    n_table = min(30, min(mdl.n_dofs for mdl in models.values()))
    cmp = compare_frequencies(vehicle, ALL_METHODS, n_table, models=models)
    n_pub = min(n_table, pub.n_modes)
    n_rig = models["fem"].n_rigid
    f_fem = cmp.natural_freq["fem"][n_rig:n_pub]
    # the published values belong to the paper's vehicle only: recognised by its FEM frequencies
    paper_like = n_rig == 3 and bool(np.all(np.abs(f_fem / pub.natural_freq["fem"][n_rig:n_pub] - 1) < 1e-3))
    if not paper_like:
        n_pub = 0

    def rel(a: float, b: float) -> float:
        return a / b - 1.0 if b > 0 else float("nan")

    headers = ["mode"]
    for m in ALL_METHODS:
        headers += [f"{m} flexlv (Hz)", f"{m} published (Hz)", f"{m} flexlv/published - 1"]
    rows = []
    for k in range(n_table):
        row = [k + 1]
        for m in ALL_METHODS:
            f = float(cmp.natural_freq[m][k])
            p = float(pub.natural_freq[m][k]) if k < n_pub else float("nan")
            row += [f, p, rel(f, p)]
        rows.append(row)
    ratio_headers = ["mode"] + [f"{m} ratio" for m in ALL_METHODS[1:]] + [f"{m} published ratio" for m in ALL_METHODS[1:]]
    ratio_rows = [[k + 1] + [float(cmp.ratio(m)[k]) for m in ALL_METHODS[1:]]
                  + [float(pub.ratio(m)[k]) if k < n_pub else float("nan") for m in ALL_METHODS[1:]]
                  for k in range(n_table)]
    # table1_frequencies.csv keeps its earlier layout (FEM, then each method and its ratio) for its readers
    old_headers = ["mode", "FEM (Hz)"]
    for m in ALL_METHODS[1:]:
        old_headers += [f"{m} (Hz)", f"{m} ratio"]
    old_rows = [[k + 1, float(cmp.natural_freq["fem"][k])]
                + [v for m in ALL_METHODS[1:] for v in (float(cmp.natural_freq[m][k]), float(cmp.ratio(m)[k]))]
                for k in range(n_table)]
    _write_csv(folder, "table1_frequencies.csv", old_headers, old_rows)
    _write_csv(folder, "table1_published.csv", headers, rows)
    _write_csv(folder, "table1_ratios.csv", ratio_headers, ratio_rows)
    plots.save(plots.frequency_ratio_figure(cmp, published=pub if paper_like else None), folder / "fig3_frequency_ratio.png")
    rep.h("2. Natural frequencies (Table 1) and frequency ratio (Fig. 3)")
    rep.p("Each model's frequencies from flexlv, the paper's published value, and their relative difference "
          "(NaN for the rigid modes, printed 0 in the paper).")
    if not paper_like:
        rep.p("This vehicle is not the paper's (its FEM frequencies differ from the published FEM column by more "
              "than 1e-3): the published columns are left empty (NaN) and the Craig-Bampton scan is omitted.")
    rep.table(headers, rows, digits=10)
    err_rows = []
    for m in ALL_METHODS:
        e_pub = np.abs(cmp.natural_freq[m][n_rig:n_pub] / pub.natural_freq[m][n_rig:n_pub] - 1) \
            if paper_like else np.array([np.nan])
        if m == "fem":
            err_rows.append([m, cmp.dofs[m], float("nan"), float("nan"), "-", float(e_pub.max()),
                             float(np.median(e_pub))])
            continue
        e = np.abs(cmp.ratio(m)[n_rig:] - 1)
        err_rows.append([m, cmp.dofs[m], float(e.max()), float(np.median(e)), int(np.argmax(e)) + n_rig + 1,
                         float(e_pub.max()), float(np.median(e_pub))])
    err_headers = ["method", "DoFs", "max abs(ratio - 1)", "median abs(ratio - 1)", "worst mode",
                   "max abs(flexlv/published - 1)", "median abs(flexlv/published - 1)"]
    rep.table(err_headers, err_rows, digits=3)
    _write_csv(folder, "frequency_errors.csv", ["method", "dofs", "max_rel_error", "median_rel_error", "worst_mode",
                                                "max_rel_diff_published", "median_rel_diff_published"], err_rows)
    rep.img("fig3_frequency_ratio.png", "Fig. 3: omega'/omega_0 of the three synthesis methods (lines: flexlv; "
            "crosses: published), and zoom.")
    stage("Table 1 and Fig. 3")

    # the published fixed-interface column: what it is not, and what it is
    if paper_like:
        scan = craig_bampton_scan(vehicle, modes=(n_rig + 1, n_pub))
        _write_csv(folder, "cb_scan.csv", scan.CSV_HEADERS, scan.csv_rows())
        rep.h("2b. The published fixed-interface column: a scan of Craig-Bampton models")
        rep.p(f"Every Craig-Bampton model of a grid of retained fixed-interface modes (each booster k1 in "
              f"{min(scan.booster_grid)}-{max(scan.booster_grid)}, the core k2 in {min(scan.core_grid)}-"
              f"{max(scan.core_grid)}; {len(scan.rows) // 2} models), in four variants, compared with the published "
              f"fixed-interface column over modes {scan.modes[0]}-{scan.modes[1]}, with the exact rad/s -> Hz "
              "conversion and with pi taken as 3.14. Nothing is fitted: each row is a model defined by its counts. "
              "Variants: " + "; ".join(f"{k}: {v[0]}" for k, v in CB_VARIANTS.items()) + ". All rows: cb_scan.csv.")
        scan_rows = []
        for variant in CB_VARIANTS:
            for conv in CB_HZ_CONVERSIONS:
                for r in scan.best(1, variant=variant, hz_conversion=conv):
                    scan_rows.append([variant, conv, r.booster_modes, r.core_modes, r.n_dofs, r.max_rel_diff,
                                      r.median_rel_diff, "best of the grid"])
        paper_counts = {p.name: p.retained_modes for p in vehicle.parts}
        k2 = paper_counts.get(vehicle.main_part)
        k1 = next((c for n, c in paper_counts.items() if n != vehicle.main_part), None)
        try:
            r = scan.row("textbook", k1, k2)
            scan_rows.append(["textbook", r.hz_conversion, r.booster_modes, r.core_modes, r.n_dofs, r.max_rel_diff,
                              r.median_rel_diff, "the vehicle file's counts (flexlv's fixed-interface model)"])
        except FlexlvError:
            pass  # counts outside the grid
        rep.table(["variant", "Hz conversion", "k1 (booster)", "k2 (core)", "DoFs", "max abs(ours/published - 1)",
                   "median abs(ours/published - 1)", "row"], scan_rows, digits=3)
        best = scan.best(1)[0]
        textbook = scan.best(1, variant="textbook", hz_conversion="2 pi")[0]
        rep.p(f"Result: no textbook Craig-Bampton model (hinge boundary) of the grid reproduces the published "
              f"column: the closest is {textbook.max_rel_diff:.3g} off at its worst mode (k1 = {textbook.booster_modes}, "
              f"k2 = {textbook.core_modes}), and at the vehicle file's counts the difference reaches "
              f"{scan_rows[-1][5]:.3g}. The best row of the whole scan is variant {best.variant}, k1 = "
              f"{best.booster_modes}, k2 = {best.core_modes} ({best.n_dofs} DoFs), Hz conversion {best.hz_conversion}: "
              f"max difference {best.max_rel_diff:.2g}, median {best.median_rel_diff:.2g}.")
    stage("Craig-Bampton scan")

    study = convergence_study(vehicle, n_modes=n_table)
    conv_rows = [[r["method"], " ".join(f"{k}={v}" for k, v in r["retained"].items()), r["dofs"],
                  r["max_rel_error"], r["median_rel_error"]] for r in study.rows]
    _write_csv(folder, "convergence.csv", ["method", "retained", "dofs", "max_rel_error", "median_rel_error"], conv_rows)
    plots.save(plots.convergence_figure(study), folder / "convergence.png")
    rep.h("3. Convergence with retained modes")
    rep.p("Each part keeps the same fraction of its DoFs as component modes; the double-compatible method is "
          "capped at its largest admissible set (B Psi_d non-singular).")
    rep.table(["method", "retained", "DoFs", "max rel. error", "median rel. error"], conv_rows, digits=3)
    rep.img("convergence.png", f"Frequency error over the first {n_table} elastic modes against model size.")
    stage("convergence study")

    # 3. Fig. 4 --------------------------------------------------------------
    rep.h("4. Frequency responses (Fig. 4)")
    omega = frequency_grid(0.5, 200.0, 2000)
    frf_rows = []
    for output in ("w_cg", "w_nose"):
        responses, errors = compare_frequency_responses(models, "delta", output, omega, damping=0.02, hinf=hinf)
        fname = f"fig4_bode_delta_{output}.png"
        plots.save(plots.bode_figure(responses, "delta", output, errors, 0.02, "m/rad",
                                     {m: models[m].n_dofs for m in models}), folder / fname)
        for e in errors:
            frf_rows.append(["delta", output, e.method, e.peak_normalised_error, e.median_rel_mag_error,
                             float("nan") if e.hinf_rel is None else e.hinf_rel])
        rep.img(fname, f"Fig. 4: gimbal angle delta to {output}, flexible plants, 2 % modal damping.")
    frf_headers = ["input", "output", "method", "peak-normalised error", "median rel. magnitude error", "H-inf relative"]
    rep.table(frf_headers, frf_rows, digits=3)
    rep.p("peak-normalised error = max|H - H0| / max|H0| over 0.5-200 Hz; H-inf relative = ||G - G0||_inf / "
          "||G0||_inf over all frequencies (slycot AB13DD via control.norm).")
    _write_csv(folder, "frf_errors.csv", frf_headers, frf_rows)
    stage("Fig. 4 frequency responses")

    # 4. trajectory -----------------------------------------------------------
    traj = ascent(vehicle=vehicle)
    plots.save(plots.pitch_figure(traj), folder / "fig7_pitch.png")
    plots.save(plots.flight_angles_figure(traj), folder / "fig9_gamma_delta.png")
    plots.save(plots.distances_figure(traj), folder / "fig11_distances.png")
    from .summary import TRAJ_HEADERS, trajectory_rows
    trows = trajectory_rows(traj, sorted(set(list(vehicle.pitch_program.times_s) + [float(traj.t[-1])])))
    _write_csv(folder, "trajectory_160s.csv", TRAJ_HEADERS, trows)
    rep.h("5. Ascent trajectory (Figs. 7, 9, 11)")
    p = traj.parameters
    rep.p(f"Point mass m = {p.mass_kg:g} kg, thrust F = {p.thrust_N:g} N, flat Earth, no drag, "
          f"g = {p.gravity_m_s2:g} m/s^2 (the paper does not print g).")
    rep.table(TRAJ_HEADERS, trows)
    for f, c in (("fig7_pitch.png", "Fig. 7: pitch program."), ("fig9_gamma_delta.png", "Fig. 9: gamma and delta."),
                 ("fig11_distances.png", "Fig. 11: downrange and altitude.")):
        rep.img(f, c)
    stage("trajectory, Figs. 7, 9, 11")

    # 5. flight response ------------------------------------------------------
    responses = {m: flight_response(models[m], traj, solver="modal") for m in ALL_METHODS}
    plots.save(plots.deflection_figure(responses), folder / "fig10_deflection.png")
    plots.save(plots.stations_figure(responses["fem"]), folder / "stations.png")
    from .summary import response_summary
    sh, srows = response_summary(responses)
    _write_csv(folder, "peak_deflections.csv", sh, srows)
    rep.h("6. Elastic response in flight (Fig. 10)")
    rep.p("The thrust of every engine, inclined by delta(t), drives the flexible plant of each model (rigid-body "
          "motion removed, Eqs. 28-32; 1 % modal damping; 1 ms step, exact modal solver). w_cg is the transverse "
          "elastic deflection of the core at the mass-centre station z = "
          f"{vehicle.mass_centre_z_m:.2f} m, relative to the rigid-body (mean-axis) motion. Eq. (27) applied to the "
          "elastic field, wbar_vehicle, is zero by construction (the elastic field is mass-orthogonal to the rigid "
          "translation): the mass centre itself follows the point-mass trajectory, and what Fig. 10 can show is "
          "the structure's deflection at the mass-centre station.")
    rep.table(sh, srows, digits=4)
    rep.img("fig10_deflection.png", "Fig. 10: elastic deflection at the mass-centre station, and zoom on [120, 130] s.")
    rep.img("stations.png", "Elastic deflection at the stations (FEM) and axial shortening of the core.")
    stage("flight responses, Fig. 10")

    rep.h("7. Software")
    vers = _versions()
    rep.table(["package", "version"], vers)
    _write_csv(folder, "versions.csv", ["package", "version"], vers)
    (folder / "report.md").write_text(rep.markdown())
    (folder / "report.html").write_text(rep.html(folder))
    stage("report written")
