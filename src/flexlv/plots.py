"""The figures: every function takes computed results and returns a matplotlib Figure.

Nothing here computes dynamics; it only draws what the numerical modules
returned, with units, legends and titles.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["frequency_ratio_figure", "convergence_figure", "bode_figure", "pitch_figure", "flight_angles_figure",
           "distances_figure", "deflection_figure", "stations_figure", "loop_figure", "pole_map_figure",
           "closed_loop_flight_figure", "robustness_figure", "METHOD_STYLE", "save"]

#: One colour and marker per model, used by every figure.
METHOD_STYLE = {
    "fem": dict(color="black", marker="", linestyle="-", label="FEM"),
    "free-interface": dict(color="tab:blue", marker="o", linestyle="--", label="free-interface"),
    "fixed-interface": dict(color="tab:orange", marker="s", linestyle="-.", label="fixed-interface (Craig-Bampton)"),
    "double-compatible": dict(color="tab:green", marker="^", linestyle=":", label="double-compatible"),
}


def _style(method: str, dofs: int | None = None) -> dict:
    st = dict(METHOD_STYLE.get(method, dict(label=method)))
    if dofs is not None:
        st["label"] = f"{st['label']} ({dofs} DoFs)"
    return st


def save(fig, path) -> None:
    """Write a figure as PNG and close it."""
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def frequency_ratio_figure(comparison, zoom=(0.999, 1.01), published=None):
    """Fig. 3: omega'/omega_0 against mode number, full view and zoom.

    Parameters
    ----------
    comparison : FrequencyComparison
    zoom : tuple of float
        Ratio range of the zoomed panel (Fig. 3b).
    published : PublishedTable1, optional
        Overlay the published ratios (published method / published FEM) as
        unfilled markers, legend "published".
    """
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    n = comparison.n_modes
    modes = np.arange(1, n + 1)
    for ax in axes:
        for m in comparison.methods:
            if m == "fem":
                continue
            st = _style(m, comparison.dofs[m])
            ax.plot(modes, comparison.ratio(m), markersize=4, **st)
            if published is not None and m in published.natural_freq:
                k = min(n, published.n_modes)
                ax.plot(modes[:k], published.ratio(m)[:k], linestyle="none", marker="x", markersize=7,
                        color=st.get("color"), label=f"{METHOD_STYLE.get(m, {}).get('label', m)}: published")
        ax.axhline(1.0, color="black", linewidth=0.8)
        ax.set_xlabel("mode number (first three are rigid: ratio undefined)")
        ax.set_ylabel(r"frequency ratio $\omega'/\omega_0$ (-)")
        ax.grid(True, alpha=0.3)
    axes[0].set_title(f"(a) reduced model / FEM, first {n} modes")
    axes[1].set_ylim(*zoom)
    axes[1].set_title(f"(b) zoom: ratio in [{zoom[0]:g}, {zoom[1]:g}]")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.suptitle("Natural-frequency ratio of the synthesised models to the FEM (paper Fig. 3)")
    fig.tight_layout()
    return fig


def convergence_figure(study):
    """Max and median relative frequency error (first N elastic modes) against model size."""
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for m in METHOD_STYLE:
        rows = [r for r in study.rows if r["method"] == m]
        if not rows:
            continue
        st = _style(m)
        d = [r["dofs"] for r in rows]
        ax.semilogy(d, [max(r["max_rel_error"], 1e-16) for r in rows], color=st["color"],
                    marker=st["marker"], linestyle="-", label=f"{st['label']}: max")
        ax.semilogy(d, [max(r["median_rel_error"], 1e-16) for r in rows], color=st["color"],
                    marker=st["marker"], linestyle=":", alpha=0.6, label=f"{st['label']}: median")
    ax.set_xlabel("reduced model size (DoFs)")
    ax.set_ylabel(rf"relative frequency error $|\omega'/\omega_0 - 1|$, first {study.n_modes} elastic modes")
    ax.set_title("Convergence of the synthesis methods with retained modes")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def bode_figure(responses: dict, input: str, output: str, errors=(), damping=None, units: str = "",
                dofs: dict | None = None):
    """Fig. 4: Bode comparison of the FEM and reduced models on one path (control.bode_plot).

    Parameters
    ----------
    responses : dict
        Method -> ``control.FrequencyResponseData``.
    input, output : str
        Signal names, for the title and labels.
    errors : sequence of FrfError
        Printed in the legend.
    units : str
        Units of the path's gain, e.g. ``"m/rad"``.
    dofs : dict, optional
        Method -> model size, for the legend.
    """
    import control

    err = {e.method: e for e in errors}
    fig = plt.figure(figsize=(9, 7))
    for m, resp in responses.items():
        st = _style(m, (dofs or {}).get(m))
        label = st["label"]
        if m in err:
            label += f" (H-inf rel. err. {err[m].hinf_rel:.1e})" if err[m].hinf_rel is not None else \
                f" (peak-norm. err. {err[m].peak_normalised_error:.1e})"
        control.bode_plot(resp, Hz=True, dB=True, label=label, color=st.get("color"),
                          linestyle=st.get("linestyle", "-") if m != "fem" else "-",
                          linewidth=2.2 if m == "fem" else 1.2, title="", deg=True)
    axes = fig.axes
    mag_unit = f" ({units})" if units else ""
    axes[0].set_ylabel(f"|{output} / {input}|, dB re 1{mag_unit}")
    axes[1].set_ylabel("phase (deg)")
    axes[1].set_xlabel("frequency (Hz)")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower left")
    zeta = f", modal damping {damping:g}" if damping is not None else ""
    fig.suptitle(f"Frequency response {input} -> {output}, flexible plant: FEM vs reduced models{zeta} "
                 "(paper Fig. 4)", fontsize=10)
    return fig


def pitch_figure(traj):
    """Fig. 7: the pitch program theta(t)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(traj.t, np.degrees(traj.theta), color="tab:blue")
    bp = traj.parameters.pitch_program
    ax.plot(bp.times_s, bp.theta_deg, "o", color="tab:red", label="program breakpoints")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(r"pitch angle $\theta$ (deg)")
    ax.set_title(r"Pitch program $\theta(t)$ (paper Fig. 7)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def flight_angles_figure(traj):
    """Fig. 9: (a) flight-path angle gamma, (b) thrust-vector angle delta = theta - gamma."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    axes[0].plot(traj.t, np.degrees(traj.gamma), label=r"$\gamma$ (velocity)")
    axes[0].plot(traj.t, np.degrees(traj.theta), "--", color="gray", label=r"$\theta$ (thrust)")
    axes[0].set_ylabel("angle from horizontal (deg)")
    axes[0].set_title(r"(a) flight-path angle $\gamma$")
    axes[1].plot(traj.t, np.degrees(traj.delta), color="tab:red")
    axes[1].axhline(0, color="black", linewidth=0.7)
    axes[1].set_ylabel(r"$\delta = \theta - \gamma$ (deg)")
    axes[1].set_title(r"(b) thrust-vector angle $\delta$")
    for ax in axes:
        ax.set_xlabel("time t (s)")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.suptitle("Flight-path and thrust-vector angles of the ascent (paper Fig. 9)")
    fig.tight_layout()
    return fig


def distances_figure(traj):
    """Fig. 11: downrange x and altitude y against time."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(traj.t, traj.x / 1e3, label="downrange x")
    ax.plot(traj.t, traj.y / 1e3, label="altitude y")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("distance (km)")
    ax.set_title(f"Horizontal and vertical distance (paper Fig. 11): x = {traj.x[-1] / 1e3:.1f} km, "
                 f"y = {traj.y[-1] / 1e3:.1f} km at {traj.t[-1]:g} s", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def deflection_figure(responses: dict, output: str = "w_cg", zoom=(120.0, 130.0), title: str | None = None):
    """Fig. 10: elastic deflection history, (a) whole flight, (b) zoom.

    Parameters
    ----------
    responses : dict
        Method -> ``control.TimeResponseData`` with ``output`` among its outputs.
    output : str
        Output label, in metres; plotted in mm.
    zoom : tuple of float
        Time window (s) of panel (b).
    """
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
    for m, r in responses.items():
        k = list(r.output_labels).index(output)
        y = np.atleast_2d(r.outputs)[k] * 1e3
        st = _style(m)
        for ax in axes:
            sel = slice(None) if ax is axes[0] else (r.time >= zoom[0]) & (r.time <= zoom[1])
            ax.plot(r.time[sel], y[sel], color=st.get("color"), linestyle=st.get("linestyle", "-") if m != "fem" else "-",
                    linewidth=1.8 if m == "fem" else 1.0, label=st["label"])
    axes[0].set_title("(a) powered flight")
    axes[1].set_title(f"(b) zoom on [{zoom[0]:g}, {zoom[1]:g}] s")
    for ax in axes:
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(f"{output} elastic deflection (mm)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title or f"Transverse elastic deflection {output} at the mass-centre station "
                          f"(paper Fig. 10; rigid-body motion removed)", fontsize=10)
    fig.tight_layout()
    return fig


def stations_figure(response, outputs=("w_gimbal", "w_joint_lower", "w_joint_upper", "w_cg", "w_nose")):
    """Elastic deflections at several stations, and the axial shortening, over the flight."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
    labels = list(response.output_labels)
    Y = np.atleast_2d(response.outputs)
    for o in outputs:
        if o in labels:
            axes[0].plot(response.time, Y[labels.index(o)] * 1e3, label=o, linewidth=0.9)
    axes[0].set_ylabel("transverse elastic deflection (mm)")
    axes[0].set_title("(a) transverse deflection by station")
    if "u_nose" in labels and "u_gimbal" in labels:
        shortening = (Y[labels.index("u_gimbal")] - Y[labels.index("u_nose")]) * 1e3
        axes[1].plot(response.time, shortening, color="tab:purple")
    axes[1].set_ylabel("axial shortening u_gimbal - u_nose (mm)")
    axes[1].set_title("(b) axial compression of the core under thrust")
    for ax in axes:
        ax.set_xlabel("time t (s)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"Elastic response in flight ({response.sysname})", fontsize=10)
    fig.tight_layout()
    return fig


def loop_figure(omega, L, report, title: str = ""):
    """Bode and Nichols plots of the attitude loop with the margins marked."""
    f = omega / (2 * np.pi)
    mag_db = 20 * np.log10(np.abs(L))
    ph = np.degrees(np.unwrap(np.angle(L)))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    axes[0].semilogx(f, mag_db, color="tab:blue")
    axes[0].axhline(0, color="black", lw=0.8)
    axes[0].set_ylabel("|L| (dB)")
    axes[1].semilogx(f, ph, color="tab:blue")
    for k in range(-3, 2):
        axes[1].axhline(-180 + 360 * k, color="gray", lw=0.6, ls=":")
    axes[1].set_ylabel("phase of L (deg)")
    for ax in axes[:2]:
        ax.set_xlabel("frequency (Hz)")
        ax.grid(True, which="both", alpha=0.3)
    wc = report.full_loop.crossover_rad_s / (2 * np.pi)
    axes[0].axvline(wc, color="tab:green", ls="--", label=f"crossover {wc:.2f} Hz")
    for m in report.modes:
        c = "tab:orange" if m.stabilised_by == "gain" else "tab:red"
        axes[0].plot(m.freq_hz, m.loop_gain_db, "v", color=c)
    axes[0].plot([], [], "v", color="tab:orange", label="bending peak, gain-stabilised")
    axes[0].plot([], [], "v", color="tab:red", label="bending peak, phase-stabilised")
    axes[0].legend(fontsize=7)
    pw = _wrap_phase(ph)
    jumps = np.flatnonzero(np.abs(np.diff(pw)) > 180) + 1  # break the curve where the phase wraps
    axes[2].plot(np.insert(pw, jumps, np.nan), np.insert(mag_db, jumps, np.nan), color="tab:blue", lw=0.8)
    axes[2].plot([-180], [0], "r+", markersize=14, mew=2, label="critical point")
    axes[2].set_xlabel("phase of L (deg, wrapped to [-360, 0))")
    axes[2].set_ylabel("|L| (dB)")
    axes[2].set_ylim(max(-80, mag_db.min()), min(60, mag_db.max() + 5))
    axes[2].grid(True, alpha=0.3)
    r = report.full_loop
    axes[2].set_title(f"Nichols: GM {r.gain_margin_db:.1f} dB, PM {r.phase_margin_deg:.1f} deg, "
                      f"DM {r.delay_margin_s * 1e3:.0f} ms (full loop, rigid band)", fontsize=9)
    axes[2].legend(fontsize=8)
    fig.suptitle(title or "Attitude loop broken at the actuator input", fontsize=10)
    fig.tight_layout()
    return fig


def _wrap_phase(ph_deg):
    return (np.asarray(ph_deg) % 360.0) - 360.0


def pole_map_figure(poles: dict, title: str = "Closed-loop poles"):
    """Closed-loop pole maps, one panel per case (e.g. with and without the bending filter)."""
    fig, axes = plt.subplots(1, len(poles), figsize=(6 * len(poles), 4.6), squeeze=False)
    for ax, (name, p) in zip(axes[0], poles.items()):
        unstable = p.real > 0
        ax.plot(p.real[~unstable], p.imag[~unstable] / (2 * np.pi), "x", color="tab:blue", label="stable")
        if unstable.any():
            ax.plot(p.real[unstable], p.imag[unstable] / (2 * np.pi), "x", color="tab:red", mew=2,
                    label=f"unstable ({int(unstable.sum())})")
        ax.axvline(0, color="black", lw=0.8)
        ax.set_xlim(-8, max(1, 1.2 * p.real.max()))
        ax.set_ylim(-2, 60)
        ax.set_xlabel("real part (1/s)")
        ax.set_ylabel("imaginary part (Hz)")
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def closed_loop_flight_figure(result, open_loop_t, open_loop_delta, open_loop_response):
    """Closed-loop flight against the paper's open-loop delta = theta - gamma program.

    Parameters
    ----------
    result : ClosedLoopFlight
    open_loop_t, open_loop_delta : ndarray
        Time (s) and delta (rad) of the open-loop program.
    open_loop_response : control.TimeResponseData
        Elastic response to the open-loop program.
    """
    t = result.time
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5))
    axes[0, 0].plot(t, np.degrees(result.theta_cmd), label="command (pitch program)")
    axes[0, 0].plot(t, np.degrees(result.theta), "--", label="sensed attitude")
    axes[0, 0].set_ylabel("attitude change from lift-off (deg)")
    axes[0, 0].set_title("(a) attitude tracking")
    axes[0, 1].plot(t, np.degrees(result.tracking_error), color="tab:red")
    axes[0, 1].set_ylabel("tracking error (deg)")
    axes[0, 1].set_title("(b) attitude-tracking error")
    axes[1, 0].plot(t, np.degrees(result.delta), label="closed loop: gimbal angle")
    axes[1, 0].plot(open_loop_t, np.degrees(open_loop_delta), "--", label=r"paper: $\delta=\theta-\gamma$")
    axes[1, 0].set_ylabel(r"$\delta$ (deg)")
    axes[1, 0].set_title("(c) thrust-vector angle")
    d = result.deflections
    shown = [o for o in d.output_labels if o.startswith("w_")][:2]
    for o in shown:
        axes[1, 1].plot(d.time, d.outputs[o] * 1e3, label=f"closed loop, {o}")
    if shown and shown[0] in open_loop_response.output_labels:
        axes[1, 1].plot(open_loop_response.time, open_loop_response.outputs[shown[0]] * 1e3, "--",
                        label=f"paper program, {shown[0]}")
    axes[1, 1].set_ylabel("elastic deflection (mm)")
    axes[1, 1].set_title("(d) elastic deflections")
    for ax in axes.ravel():
        ax.set_xlabel("time t (s)")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle("Closed-loop flight of the flexible vehicle vs the paper's open-loop thrust program", fontsize=10)
    fig.tight_layout()
    return fig


def robustness_figure(cases):
    """Smallest bending gain margin and rigid-band margins over the robustness box.

    Parameters
    ----------
    cases : sequence of RobustnessCase
    """
    rows = [c.row() for c in cases]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
    labels = [f"f x{r['freq_scale']:g}\nz {r['bending_damping'] * 100:g}%\nk x{r['effectiveness']:g}" for r in rows]
    x = np.arange(len(rows))
    gm_b = [min(r["min_bending_gain_margin_db"], 60) for r in rows]
    colors = ["tab:green" if r["targets_met"] else ("tab:orange" if r["closed_loop_stable"] else "tab:red") for r in rows]
    axes[0].bar(x, gm_b, color=colors)
    axes[0].axhline(12, color="black", ls="--", lw=0.8, label="target 12 dB")
    axes[0].set_ylabel("smallest bending gain margin (dB)")
    axes[0].set_title("bending modes (green: all targets met; orange: stable, a target missed; red: unstable)",
                      fontsize=8)
    axes[0].legend(fontsize=8)
    axes[1].plot(x, [r["gain_margin_db"] for r in rows], "o-", label="GM (dB), full loop")
    axes[1].plot(x, [r["phase_margin_deg"] for r in rows], "s-", label="PM (deg), full loop")
    axes[1].plot(x, [r["delay_margin_s"] * 100 for r in rows], "^-", label="delay margin (x10 ms)")
    axes[1].set_title("rigid-band margins of the full loop", fontsize=9)
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.set_xticks(x)
        ax.set_xticklabels(labels, fontsize=5)
        ax.grid(True, alpha=0.3)
    fig.suptitle("Robustness: bending frequency +-20 %, bending damping 0.25-2 %, control effectiveness +-30 %",
                 fontsize=10)
    fig.tight_layout()
    return fig
