"""The figures: every function takes computed results and returns a matplotlib Figure.

Nothing here computes dynamics; it only draws what the numerical modules
returned, with units, legends and titles.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # files only; notebooks switch back with %matplotlib inline
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["frequency_ratio_figure", "convergence_figure", "bode_figure", "METHOD_STYLE", "save"]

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


def frequency_ratio_figure(comparison, zoom=(0.999, 1.01)):
    """Fig. 3: omega'/omega_0 against mode number, full view and zoom.

    Parameters
    ----------
    comparison : FrequencyComparison
    zoom : tuple of float
        Ratio range of the zoomed panel (Fig. 3b).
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
