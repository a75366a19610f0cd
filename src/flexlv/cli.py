"""The ``flexlv`` command.

Every sub-command reads the vehicle (the paper's by default), runs the
numerics of the package and prints a table (or CSV / JSON for scripts) or
writes figures.  Errors in the user's input print one line and exit with
status 2; ``--help`` documents every option.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .errors import FlexlvError

__all__ = ["main", "build_parser"]

FORMATS = ("table", "csv", "json")


def _vehicle(args):
    from .vehicle import Vehicle, paper_vehicle
    vehicle = Vehicle.from_toml(args.vehicle) if args.vehicle else paper_vehicle()
    refine = getattr(args, "refine", 1)
    return vehicle.refined(refine) if refine != 1 else vehicle


def _parse_keep(text: str | None):
    """``56`` (every part) or ``core=56,booster1=10``."""
    if text is None:
        return None
    text = text.strip()
    try:
        return int(text)
    except ValueError:
        pass
    out = {}
    for item in text.split(","):
        name, sep, val = item.partition("=")
        if not sep:
            raise FlexlvError(f"--keep {text!r}: give a count (56) or part=count pairs (core=56,booster1=10)")
        try:
            out[name.strip()] = int(val)
        except ValueError:
            raise FlexlvError(f"--keep: count for part {name.strip()!r} must be an integer, got {val!r}") from None
    return out


def _methods(text: str) -> list[str]:
    from .cms.reduce import ALL_METHODS
    if text == "all":
        return list(ALL_METHODS)
    ms = [m.strip() for m in text.split(",") if m.strip()]
    for m in ms:
        if m not in ALL_METHODS:
            raise FlexlvError(f"unknown method {m!r}; use one of {', '.join(ALL_METHODS)} or all")
    return ms


def _add_vehicle(p):
    p.add_argument("--vehicle", metavar="FILE", help="vehicle TOML file (default: the paper's vehicle)")
    p.add_argument("--refine", type=int, default=1, metavar="N",
                   help="multiply every part's element count by N (default: 1)")


def _add_format(p):
    p.add_argument("--format", default="table", choices=FORMATS, help="output format (default: table)")


def _write_text(path: Path, text: str) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    except OSError as exc:
        raise FlexlvError(f"cannot write {path}: {exc.strerror or exc}; choose a writable --out") from None


# ----------------------------------------------------------------- commands
def cmd_modes(args) -> int:
    from .comparison import compare_frequencies
    from .tables import csv_text, format_table
    vehicle = _vehicle(args)
    methods = _methods(args.method)
    keep = _parse_keep(args.keep)
    if args.n < 1:
        raise FlexlvError(f"-n must be a positive number of modes, got {args.n}")
    from .cms.reduce import build_model
    models = {m: build_model(vehicle, m, keep=keep if m != "fem" else None) for m in set(methods) | {"fem"}}
    cmp = compare_frequencies(vehicle, methods, args.n, models=models)
    if args.format == "json":
        items = [{"method": m, "frequencies_hz": [float(x) for x in cmp.natural_freq[m]],
                  "dofs": int(cmp.dofs[m])} for m in methods]
        print(json.dumps(items[0] if len(items) == 1 else items, indent=2))
        return 0
    headers = ["mode"]
    cols = []
    for m in methods:
        headers.append(f"{m} (Hz)")
        cols.append(cmp.natural_freq[m])
        if m != "fem":
            headers.append(f"{m} ratio")
            cols.append(cmp.ratio(m))
    rows = [[k + 1] + [float(c[k]) for c in cols] for k in range(args.n)]
    if args.format == "csv":
        sys.stdout.write(csv_text(headers, rows))
        return 0
    sizes = ", ".join(f"{m} {cmp.dofs[m]}" for m in methods)
    print(f"Natural frequencies of {vehicle.name} (DoFs: {sizes}); ratio = omega'/omega_0 against the FEM")
    print(format_table(headers, rows, digits=8))
    return 0


def cmd_convergence(args) -> int:
    from .comparison import convergence_study
    from .tables import csv_text, format_table
    study = convergence_study(_vehicle(args), n_modes=args.n)
    if args.format == "json":
        print(json.dumps({"n_modes": study.n_modes, "rows": study.rows}, indent=2))
        return 0
    headers = ["method", "retained per part", "dofs", "max rel error", "median rel error"]
    rows = [[r["method"], " ".join(f"{k}={v}" for k, v in r["retained"].items()), r["dofs"],
             r["max_rel_error"], r["median_rel_error"]] for r in study.rows]
    if args.format == "csv":
        sys.stdout.write(csv_text(headers, rows))
    else:
        print(f"Frequency error over the first {study.n_modes} elastic modes against retained modes")
        print(format_table(headers, rows, digits=3))
    return 0


def cmd_plot(args) -> int:
    from . import plots
    vehicle = _vehicle(args)
    out = Path(args.out) if args.out else Path(f"{args.figure}.png")
    if args.figure == "frequency-ratio":
        from .comparison import compare_frequencies
        fig = plots.frequency_ratio_figure(compare_frequencies(vehicle, n_modes=args.n))
    elif args.figure == "convergence":
        from .comparison import convergence_study
        fig = plots.convergence_figure(convergence_study(vehicle, n_modes=args.n))
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        plots.save(fig, out)
    except OSError as exc:
        raise FlexlvError(f"cannot write {out}: {exc.strerror or exc}; choose a writable --out") from None
    print(f"wrote {out}")
    return 0


def _models(vehicle, methods, keep=None):
    from .cms.reduce import build_model
    return {m: build_model(vehicle, m, keep=keep if m != "fem" else None) for m in methods}


def _units(input: str, output: str) -> str:
    from .plant import QUANTITY_UNITS
    q = output.partition("_")[0]
    return f"{QUANTITY_UNITS.get(q, '?')}/{'rad' if input == 'delta' else 'N'}"


def cmd_bode(args) -> int:
    from . import plots
    from .response import compare_frequency_responses, frequency_grid
    from .tables import csv_text, format_table
    vehicle = _vehicle(args)
    methods = _methods(args.methods)
    if args.damping < 0:
        raise FlexlvError(f"--damping must be >= 0 (a modal damping ratio), got {args.damping:g}")
    omega = frequency_grid(args.fmin, args.fmax, args.n_freq)
    models = _models(vehicle, methods, _parse_keep(args.keep))
    responses, errors = compare_frequency_responses(models, args.input, args.output, omega,
                                                    damping=args.damping, hinf=not args.no_hinf,
                                                    solver=args.solver)
    out = Path(args.out)
    fig = plots.bode_figure(responses, args.input, args.output, errors, args.damping,
                            _units(args.input, args.output), {m: mdl.n_dofs for m, mdl in models.items()})
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        plots.save(fig, out)
    except OSError as exc:
        raise FlexlvError(f"cannot write {out}: {exc.strerror or exc}; choose a writable --out") from None
    import numpy as np
    headers = ["frequency_hz"]
    cols = []
    for m, r in responses.items():
        H = np.asarray(r.complex).ravel()
        headers += [f"{m}_magnitude", f"{m}_phase_deg"]
        cols += [np.abs(H), np.degrees(np.unwrap(np.angle(H)))]
    rows = [[float(omega[k] / (2 * np.pi))] + [float(c[k]) for c in cols] for k in range(omega.size)]
    csv_path = out.with_suffix(".csv")
    _write_text(csv_path, csv_text(headers, rows))
    err_headers = ["method", "peak-normalised error", "median rel. magnitude error", "H-inf of difference",
                   "H-inf relative"]
    err_rows = [[e.method, e.peak_normalised_error, e.median_rel_mag_error,
                 float("nan") if e.hinf_diff is None else e.hinf_diff,
                 float("nan") if e.hinf_rel is None else e.hinf_rel] for e in errors]
    if args.format == "json":
        print(json.dumps({"input": args.input, "output": args.output, "png": str(out), "csv": str(csv_path),
                          "errors": [e.__dict__ for e in errors]}, indent=2))
    else:
        print(f"FRF {args.input} -> {args.output}, {args.fmin:g}-{args.fmax:g} Hz, {omega.size} frequencies, "
              f"modal damping {args.damping:g}, flexible plants; errors against the FEM:")
        print("  peak-normalised error = max|H - H0| / max|H0| over the band; "
              "H-inf = ||G - G0||_inf over all frequencies (slycot)")
        print(format_table(err_headers, err_rows, digits=3))
        print(f"wrote {out} and {csv_path}")
    return 0


def cmd_poles(args) -> int:
    import numpy as np
    from .plant import modal_plant
    from .tables import csv_text, format_table
    vehicle = _vehicle(args)
    model = _models(vehicle, [args.method], _parse_keep(args.keep))[args.method]
    if args.damping < 0:
        raise FlexlvError(f"--damping must be >= 0 (a modal damping ratio), got {args.damping:g}")
    mp = modal_plant(model, inputs=args.inputs.split(",") if args.inputs else None,
                     outputs=args.outputs.split(",") if args.outputs else None,
                     damping=args.damping, rigid_body=not args.flexible)
    n = min(args.n, mp.n_modes) if args.n else mp.n_modes
    wn, c = mp.freq_rad[:n], mp.damp[:n]
    disc = np.sqrt((wn**2 - (c / 2) ** 2).astype(complex))
    poles = -c / 2 + 1j * disc
    zeta = mp.damping_ratio[:n]
    dc = mp.dc_gain()
    if args.format == "json":
        print(json.dumps({
            "method": args.method, "dofs": model.n_dofs, "rigid_body": not args.flexible,
            "modes": [{"label": mp.mode_labels[k], "natural_freq_hz": float(wn[k] / (2 * np.pi)),
                       "damping_ratio": None if np.isnan(zeta[k]) else float(zeta[k]),
                       "pole": [float(poles[k].real), float(poles[k].imag)]} for k in range(n)],
            "dc_gain": {"inputs": list(mp.input_names), "outputs": list(mp.output_names),
                        "matrix": dc.tolist(), "note": "static gain of the elastic modes"},
        }, indent=2))
        return 0
    headers = ["mode", "label", "natural freq (Hz)", "damping ratio", "pole real (1/s)", "pole imag (rad/s)"]
    rows = [[k + 1, mp.mode_labels[k], float(wn[k] / (2 * np.pi)), float(zeta[k]), float(poles[k].real),
             float(poles[k].imag)] for k in range(n)]
    if args.format == "csv":
        sys.stdout.write(csv_text(headers, rows))
        return 0
    kind = "flexible plant (rigid modes removed, Eq. 32)" if args.flexible else "free-flying plant"
    print(f"Poles of the {args.method} {kind}: each row is the pair -zeta*wn +/- j*wn*sqrt(1-zeta^2)")
    print(format_table(headers, rows, digits=7))
    print("\nStatic gain of the elastic modes (output per unit input):")
    print(format_table(["output"] + list(mp.input_names),
                       [[o] + [float(x) for x in dc[i]] for i, o in enumerate(mp.output_names)], digits=4))
    return 0


def _out_dir(path: str) -> Path:
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".flexlv-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise FlexlvError(f"cannot write into {out}: {exc.strerror or exc}; choose a writable --out") from None
    return out


def cmd_trajectory(args) -> int:
    import numpy as np
    from . import plots
    from .summary import TRAJ_HEADERS, trajectory_rows
    from .tables import csv_text, format_table
    from .trajectory import ascent
    vehicle = _vehicle(args)
    if not args.dt > 0:
        raise FlexlvError(f"--dt must be a positive time step in s, got {args.dt:g}")
    t_end = vehicle.pitch_program.times_s[-1]
    traj = ascent(np.linspace(0.0, t_end, int(round(t_end / args.dt)) + 1), vehicle=vehicle)
    out = _out_dir(args.out)
    for name, fig in (("fig7_pitch.png", plots.pitch_figure(traj)), ("fig9_gamma_delta.png", plots.flight_angles_figure(traj)),
                      ("fig11_distances.png", plots.distances_figure(traj))):
        plots.save(fig, out / name)
    headers = ["t_s", "x_m", "y_m", "vx_m_s", "vy_m_s", "theta_rad", "gamma_rad", "delta_rad"]
    rows = np.column_stack([traj.t, traj.x, traj.y, traj.vx, traj.vy, traj.theta, traj.gamma, traj.delta])
    _write_text(out / "trajectory.csv", csv_text(headers, rows.tolist()))
    key = trajectory_rows(traj, sorted(set(list(vehicle.pitch_program.times_s) + [t_end])))
    if args.format == "json":
        print(json.dumps({"final": dict(zip(["t_s", "x_km", "y_km", "speed_m_s", "theta_deg", "gamma_deg", "delta_deg"],
                                            key[-1])), "out": str(out)}, indent=2))
    elif args.format == "csv":
        sys.stdout.write(csv_text(TRAJ_HEADERS, key))
    else:
        p = traj.parameters
        print(f"Point-mass ascent: m = {p.mass_kg:g} kg, F = {p.thrust_N:g} N, g = {p.gravity_m_s2:g} m/s^2")
        print(format_table(TRAJ_HEADERS, key, digits=6))
        print(f"wrote {out}/fig7_pitch.png, fig9_gamma_delta.png, fig11_distances.png, trajectory.csv")
    return 0


def cmd_response(args) -> int:
    import time
    import numpy as np
    from . import plots
    from .summary import response_summary
    from .response import flight_response
    from .tables import csv_text, format_table
    from .trajectory import ascent
    vehicle = _vehicle(args)
    methods = _methods(args.methods)
    if args.damping < 0:
        raise FlexlvError(f"--damping must be >= 0 (a modal damping ratio), got {args.damping:g}")
    out = _out_dir(args.out)
    traj = ascent(vehicle=vehicle)
    responses, timing = {}, {}
    for m in methods:
        t0 = time.perf_counter()
        model = _models(vehicle, [m], _parse_keep(args.keep))[m]
        responses[m] = flight_response(model, traj, dt_s=args.dt, damping=args.damping, solver=args.solver)
        timing[m] = time.perf_counter() - t0
        if args.format == "table":
            print(f"  {m}: {model.n_dofs} DoFs, {responses[m].time.size} steps, {timing[m]:.2f} s ({args.solver})",
                  file=sys.stderr, flush=True)
    plots.save(plots.deflection_figure(responses), out / "fig10_deflection.png")
    plots.save(plots.stations_figure(responses[methods[0]]), out / "stations.png")
    every = max(1, int(round(args.csv_dt / args.dt)))
    headers, cols = ["t_s"], [responses[methods[0]].time[::every]]
    for m, r in responses.items():
        for k, o in enumerate(r.output_labels):
            headers.append(f"{m}:{o}_m")
            cols.append(np.atleast_2d(r.outputs)[k][::every])
    _write_text(out / "response.csv", csv_text(headers, np.column_stack(cols).tolist()))
    sh, srows = response_summary(responses)
    if args.format == "json":
        print(json.dumps({"dt_s": args.dt, "damping": args.damping, "solver": args.solver,
                          "seconds": timing, "summary": [dict(zip(["method", "output", "peak_mm", "signed_peak_mm",
                                                                   "rel_error_vs_fem"], r)) for r in srows]},
                         indent=2, default=lambda x: None))
    else:
        print(f"Elastic response in flight: dt = {args.dt:g} s, modal damping {args.damping:g}, solver {args.solver}; "
              f"wbar_vehicle is Eq. (27) on the elastic field (zero by construction)")
        print(format_table(sh, srows, digits=4))
        print(f"wrote {out}/fig10_deflection.png, stations.png, response.csv (every {args.csv_dt:g} s)")
    return 0


def cmd_reproduce(args) -> int:
    import time
    from .report import reproduce
    vehicle = _vehicle(args)
    t0 = time.perf_counter()
    print(f"flexlv reproduce: {vehicle.name} -> {args.out}", flush=True)
    path = reproduce(vehicle, args.out, progress=lambda s: print(f"  {s}", flush=True), hinf=not args.no_hinf)
    print(f"done in {time.perf_counter() - t0:.1f} s; report: {path}")
    return 0


def _attitude_setup(args):
    from .attitude import Actuator, DesignTargets, design_autopilot, pitch_plant
    vehicle = _vehicle(args)
    model = _models(vehicle, [args.method], _parse_keep(getattr(args, "keep", None)))[args.method]
    if args.bending_damping < 0:
        raise FlexlvError(f"--bending-damping must be >= 0, got {args.bending_damping:g}")
    plant = pitch_plant(model, args.sensor_z, bending_damping=args.bending_damping)
    actuator = Actuator(bandwidth_rad_s=args.actuator_bandwidth, damping=args.actuator_damping, delay_s=args.delay)
    ap = design_autopilot(plant, crossover_rad_s=args.crossover, actuator=actuator)
    if args.no_filter:
        ap = ap.without_filter()
    return vehicle, model, plant, ap, DesignTargets(bending_max_hz=args.bending_max_hz)


def _margin_rows(rep):
    rows = []
    for m in rep.modes:
        rows.append([round(m["freq_hz"], 4), m["label"], m["stabilised_by"], m["loop_gain_db"],
                     float("nan") if m["phase_margin_deg"] is None else m["phase_margin_deg"],
                     "yes" if m["meets_target"] else "NO"])
    return rows


def cmd_margins(args) -> int:
    from . import plots
    from .attitude import loop_frequency_response, margin_grid, margins
    from .tables import format_table
    _, model, plant, ap, targets = _attitude_setup(args)
    rep = margins(plant, ap, targets)
    if args.plot:
        omega = margin_grid(plant)
        fig = plots.loop_figure(omega, loop_frequency_response(plant, ap, omega), rep,
                                f"Attitude loop, {args.method} model, sensors at z = {args.sensor_z:g} m"
                                f"{', no bending filter' if args.no_filter else ''}")
        try:
            plots.save(fig, Path(args.plot))
        except OSError as exc:
            raise FlexlvError(f"cannot write {args.plot}: {exc.strerror or exc}") from None
    if args.format == "json":
        out = rep.to_json()
        out["targets_met"] = rep.targets_met
        print(json.dumps(out, indent=2, default=lambda x: None))
        return 0 if rep.targets_met or args.no_filter else 1
    r = rep.rigid
    t = rep.targets
    print(f"Attitude loop of the {args.method} model ({plant.n_bending} bending modes seen), sensors at "
          f"z = {args.sensor_z:g} m, PD crossover {args.crossover:g} rad/s, "
          f"{'no bending filter' if args.no_filter else 'bending filter: ' + ', '.join(f'{f.kind} {f.freq_hz:.2f} Hz' for f in ap.filters)}")
    print(format_table(["rigid-body margin", "value", "target"], [
        ["gain margin (dB)", r["gain_margin_db"], f">= {t.gain_margin_db:g}"],
        ["phase margin (deg)", r["phase_margin_deg"], f">= {t.phase_margin_deg:g}"],
        ["delay margin (s)", r["delay_margin_s"], f">= {t.delay_margin_s:g}"],
        ["crossover (rad/s)", r["crossover_rad_s"], "-"]], digits=4))
    print(f"\nBending modes up to {t.bending_max_hz:g} Hz (gain-stabilised: >= {t.bending_gain_margin_db:g} dB "
          f"below 0 dB; phase-stabilised: >= {t.bending_phase_margin_deg:g} deg):")
    print(format_table(["freq (Hz)", "mode", "stabilised by", "loop gain (dB)", "phase margin (deg)", "meets target"],
                       _margin_rows(rep), digits=4))
    print(f"\nclosed loop {'STABLE' if rep.closed_loop_stable else 'UNSTABLE'} (largest pole real part "
          f"{rep.max_pole_real:.3g} 1/s); targets {'met' if rep.targets_met else 'NOT met'}")
    return 0 if rep.targets_met or args.no_filter else 1


def cmd_attitude(args) -> int:
    import time
    import numpy as np
    from . import plots
    from .attitude import (closed_loop_flight, closed_loop_poles, loop_frequency_response, margin_grid, margins,
                           robustness_sweep)
    from .response import flight_response
    from .tables import csv_text, format_table
    from .trajectory import ascent
    vehicle, model, plant, ap, targets = _attitude_setup(args)
    out = _out_dir(args.out)
    t0 = time.perf_counter()
    rep = margins(plant, ap, targets)
    rep0 = margins(plant, ap.without_filter(), targets)
    omega = margin_grid(plant)
    plots.save(plots.loop_figure(omega, loop_frequency_response(plant, ap, omega), rep,
                                 f"Attitude loop with bending filter, {args.method}, z = {args.sensor_z:g} m"),
               out / "loop_filtered.png")
    plots.save(plots.loop_figure(omega, loop_frequency_response(plant, ap.without_filter(), omega), rep0,
                                 f"Attitude loop WITHOUT bending filter, {args.method}, z = {args.sensor_z:g} m"),
               out / "loop_unfiltered.png")
    plots.save(plots.pole_map_figure({
        f"without bending filter: {'stable' if rep0.closed_loop_stable else 'UNSTABLE'}": closed_loop_poles(plant, ap.without_filter()),
        f"with bending filter: {'stable' if rep.closed_loop_stable else 'UNSTABLE'}": closed_loop_poles(plant, ap)},
        f"Closed-loop poles, sensors at z = {args.sensor_z:g} m ({args.method})"), out / "poles.png")
    print(f"  margins and pole maps ({time.perf_counter() - t0:.1f} s)", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    traj = ascent(vehicle=vehicle)
    flight = closed_loop_flight(model, ap, plant, traj, dt_s=args.dt)
    open_loop = flight_response(model, traj, solver="modal")
    plots.save(plots.closed_loop_flight_figure(flight, traj, open_loop), out / "closed_loop_flight.png")
    print(f"  closed-loop flight ({time.perf_counter() - t0:.1f} s)", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    rows = robustness_sweep(model, ap, args.sensor_z, targets=targets)
    plots.save(plots.robustness_figure(rows), out / "robustness.png")
    keys = list(rows[0])
    _write_text(out / "robustness.csv", csv_text(keys, [[r[k] for k in keys] for r in rows]))
    print(f"  robustness sweep, {len(rows)} cases ({time.perf_counter() - t0:.1f} s)", file=sys.stderr, flush=True)

    def worst(key):
        return min(rows, key=lambda r: r[key])

    d = flight["deflections"]
    lab = list(d.output_labels)
    ol = list(open_loop.output_labels)
    summary = {
        "margins": rep.to_json(), "margins_without_filter": rep0.to_json(), "targets_met": rep.targets_met,
        "flight": {"max_tracking_error_deg": float(np.degrees(np.abs(flight["tracking_error"]).max())),
                   "max_gimbal_deg": float(np.degrees(np.abs(flight["delta"]).max())),
                   "paper_max_delta_deg": float(np.degrees(np.abs(traj.delta).max())),
                   "peak_w_cg_mm": float(np.abs(d.outputs[lab.index("w_cg")]).max() * 1e3),
                   "peak_w_nose_mm": float(np.abs(d.outputs[lab.index("w_nose")]).max() * 1e3),
                   "paper_program_peak_w_cg_mm": float(np.abs(open_loop.outputs[ol.index("w_cg")]).max() * 1e3)},
        "robustness": {"cases": len(rows), "all_stable": all(r["closed_loop_stable"] for r in rows),
                       "targets_met": sum(r["targets_met"] for r in rows),
                       "worst_bending_gain_margin": worst("min_bending_gain_margin_db"),
                       "worst_phase_margin": worst("phase_margin_deg"), "worst_gain_margin": worst("gain_margin_db")},
    }
    (out / "attitude.json").write_text(json.dumps(summary, indent=2, default=lambda x: None))
    if args.format == "json":
        print(json.dumps(summary, indent=2, default=lambda x: None))
        return 0
    f = summary["flight"]
    print(f"rigid margins: GM {rep.rigid['gain_margin_db']:.1f} dB, PM {rep.rigid['phase_margin_deg']:.1f} deg, "
          f"DM {rep.rigid['delay_margin_s'] * 1e3:.0f} ms; closed loop with filter "
          f"{'stable' if rep.closed_loop_stable else 'UNSTABLE'}, without "
          f"{'stable' if rep0.closed_loop_stable else 'UNSTABLE'} (largest real part {rep0.max_pole_real:.3g} 1/s)")
    print(f"closed-loop flight: tracking error <= {f['max_tracking_error_deg']:.3f} deg, gimbal <= "
          f"{f['max_gimbal_deg']:.3f} deg (paper's delta up to {f['paper_max_delta_deg']:.1f} deg); w_cg peak "
          f"{f['peak_w_cg_mm']:.3f} mm (paper program: {f['paper_program_peak_w_cg_mm']:.2f} mm)")
    wb = summary["robustness"]["worst_bending_gain_margin"]
    print(f"robustness: {len(rows)} cases, all stable: {summary['robustness']['all_stable']}, targets met in "
          f"{summary['robustness']['targets_met']}; worst bending gain margin {wb['min_bending_gain_margin_db']:.1f} dB at "
          f"frequency x{wb['freq_scale']:g}, damping {wb['bending_damping'] * 100:g} %, effectiveness x{wb['effectiveness']:g}")
    print(format_table(["freq x", "damping", "effect. x", "GM (dB)", "PM (deg)", "DM (s)", "min bend GM (dB)",
                        "min bend PM (deg)", "stable", "targets"],
                       [[r["freq_scale"], r["bending_damping"], r["effectiveness"], r["gain_margin_db"],
                         r["phase_margin_deg"], r["delay_margin_s"], r["min_bending_gain_margin_db"],
                         r["min_bending_phase_margin_deg"], r["closed_loop_stable"], r["targets_met"]] for r in rows],
                       digits=3))
    print(f"wrote {out}/loop_filtered.png, loop_unfiltered.png, poles.png, closed_loop_flight.png, robustness.png, "
          f"robustness.csv, attitude.json")
    return 0


# ------------------------------------------------------------------ parser
def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    parser = argparse.ArgumentParser(
        prog="flexlv",
        description="Dynamic modelling and control of a flexible strap-on launch vehicle "
                    "(FEM, component mode synthesis, python-control plants, ascent response).",
    )
    parser.add_argument("--version", action="version", version=f"flexlv {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("reproduce", help="rebuild the paper's results into a report (the main job)",
                       description="Rebuild Table 1 and Figs. 3, 4, 7, 9, 10, 11 of the paper, with CSV tables, "
                                   "into report.md and a self-contained report.html.")
    _add_vehicle(p)
    p.add_argument("--out", default="flexlv-report", help="report folder (default: ./flexlv-report)")
    p.add_argument("--no-hinf", action="store_true", help="skip the H-infinity norms (slycot)")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("modes", help="natural frequencies of the FEM and the reduced models (Table 1)",
                       description="Print the first N natural frequencies (Hz) of a model; with several "
                                   "methods also the ratio omega'/omega_0 to the FEM.")
    _add_vehicle(p)
    p.add_argument("--method", default="fem",
                   help="fem, free-interface, fixed-interface, double-compatible, a comma list, or all "
                        "(default: fem)")
    p.add_argument("-n", type=int, default=30, help="number of modes (default: 30)")
    p.add_argument("--keep", help="retained modes: one count for every part or part=count pairs "
                                  "(default: the vehicle file's, the paper's 56/10/10)")
    _add_format(p)
    p.set_defaults(func=cmd_modes)

    p = sub.add_parser("convergence", help="frequency error of each method against retained modes")
    _add_vehicle(p)
    p.add_argument("-n", type=int, default=30, help="elastic modes compared (default: 30)")
    _add_format(p)
    p.set_defaults(func=cmd_convergence)

    p = sub.add_parser("bode", help="FRF of the FEM and reduced models on one path (Fig. 4): PNG + CSV",
                       description="Bode comparison of the flexible plants of the FEM and the reduced models "
                                   "on one input/output path, with error measures against the FEM.")
    _add_vehicle(p)
    p.add_argument("--methods", default="all", help="comma list of models or all (default: all)")
    p.add_argument("--input", default="delta", help="input signal (default: delta, the gimbal angle)")
    p.add_argument("--output", default="w_nose", help="output signal (default: w_nose)")
    p.add_argument("--damping", type=float, default=0.02, help="modal damping ratio (default: 0.02)")
    p.add_argument("--fmin", type=float, default=0.5, help="lowest frequency, Hz (default: 0.5)")
    p.add_argument("--fmax", type=float, default=200.0, help="highest frequency, Hz (default: 200)")
    p.add_argument("--n-freq", type=int, default=2000, help="number of frequencies (default: 2000)")
    p.add_argument("--keep", help="retained modes of the reductions (see flexlv modes --help)")
    p.add_argument("--no-hinf", action="store_true", help="skip the H-infinity norms (slycot)")
    p.add_argument("--solver", default="modal", choices=("modal", "python-control"),
                   help="modal superposition (default) or control.frequency_response (cross-check)")
    p.add_argument("--out", default="bode.png", help="PNG path; the CSV is written beside it (default: bode.png)")
    _add_format(p)
    p.set_defaults(func=cmd_bode)

    p = sub.add_parser("poles", help="poles, natural frequencies, damping ratios and static gains of a plant")
    _add_vehicle(p)
    p.add_argument("--method", default="fem", help="fem, free-interface, fixed-interface or double-compatible")
    p.add_argument("--damping", type=float, default=0.0, help="modal damping ratio (default: 0)")
    p.add_argument("--flexible", action="store_true", help="the flexible plant (rigid modes removed)")
    p.add_argument("--inputs", help="comma list of inputs (default: every thrust component)")
    p.add_argument("--outputs", help="comma list of outputs (default: w, u, theta at every station)")
    p.add_argument("-n", type=int, default=None, help="number of modes listed (default: all)")
    p.add_argument("--keep", help="retained modes of the reductions")
    _add_format(p)
    p.set_defaults(func=cmd_poles)

    p = sub.add_parser("trajectory", help="point-mass ascent, gamma and delta (Figs. 7, 9, 11)")
    _add_vehicle(p)
    p.add_argument("--dt", type=float, default=0.1, help="sampling of the CSV and figures, s (default: 0.1)")
    p.add_argument("--out", default="flexlv-trajectory", help="output folder (default: ./flexlv-trajectory)")
    _add_format(p)
    p.set_defaults(func=cmd_trajectory)

    p = sub.add_parser("response", help="elastic response of the vehicle in flight (Fig. 10)",
                       description="Apply the thrust program delta(t) of the ascent, with its true inclination, "
                                   "to the flexible plant of each model and write the deflection histories.")
    _add_vehicle(p)
    p.add_argument("--methods", default="all", help="comma list of models or all (default: all)")
    p.add_argument("--solver", default="modal", choices=("modal", "forced_response"),
                   help="exact modal recurrence (default) or python-control's forced_response (cross-check)")
    p.add_argument("--dt", type=float, default=1e-3, help="time step, s (default: 0.001)")
    p.add_argument("--damping", type=float, default=0.01, help="modal damping ratio (default: 0.01)")
    p.add_argument("--csv-dt", type=float, default=0.01, help="sampling of the CSV, s (default: 0.01)")
    p.add_argument("--keep", help="retained modes of the reductions")
    p.add_argument("--out", default="flexlv-response", help="output folder (default: ./flexlv-response)")
    _add_format(p)
    p.set_defaults(func=cmd_response)

    def add_attitude(p):
        _add_vehicle(p)
        p.add_argument("--method", default="double-compatible", help="structural model (default: double-compatible)")
        p.add_argument("--sensor-z", type=float, default=15.0, help="attitude/rate sensor station, m (default: 15)")
        p.add_argument("--crossover", type=float, default=1.0, help="rigid-body loop frequency, rad/s (default: 1.0)")
        p.add_argument("--bending-damping", type=float, default=0.005, help="bending modal damping (default: 0.005)")
        p.add_argument("--actuator-bandwidth", type=float, default=70.0, help="TVC actuator, rad/s (default: 70)")
        p.add_argument("--actuator-damping", type=float, default=0.7, help="TVC actuator damping (default: 0.7)")
        p.add_argument("--delay", type=float, default=0.02, help="transport delay, s (default: 0.02)")
        p.add_argument("--bending-max-hz", type=float, default=100.0, help="bending modes checked up to, Hz (default: 100)")
        p.add_argument("--no-filter", action="store_true", help="without the bending filter")
        p.add_argument("--keep", help="retained modes of the reductions")

    p = sub.add_parser("margins", help="attitude-loop stability margins, band by band",
                       description="Rigid-body gain, phase and delay margins and, for every bending mode, whether "
                                   "it is gain- or phase-stabilised. Exit status 1 if a target is missed "
                                   "(with the filter).")
    add_attitude(p)
    p.add_argument("--plot", metavar="FILE", help="also write the Bode/Nichols figure (PNG)")
    _add_format(p)
    p.set_defaults(func=cmd_margins)

    p = sub.add_parser("attitude", help="closed-loop attitude-control study: margins, poles, flight, robustness")
    add_attitude(p)
    p.add_argument("--dt", type=float, default=2e-3, help="closed-loop flight time step, s (default: 0.002)")
    p.add_argument("--out", default="flexlv-attitude", help="output folder (default: ./flexlv-attitude)")
    _add_format(p)
    p.set_defaults(func=cmd_attitude)

    p = sub.add_parser("plot", help="write a figure as PNG")
    p.add_argument("figure", choices=("frequency-ratio", "convergence"), help="which figure")
    _add_vehicle(p)
    p.add_argument("-n", type=int, default=30, help="modes compared (default: 30)")
    p.add_argument("--out", metavar="FILE", help="PNG path (default: ./<figure>.png)")
    p.set_defaults(func=cmd_plot)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")  # the command line only writes files
    try:
        return int(args.func(args) or 0)
    except FlexlvError as exc:
        print(f"flexlv: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `flexlv modes | head`
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
