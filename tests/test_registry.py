"""Adding a synthesis method is one file and one registration: a toy Guyan reduction, registered here only.

The toy keeps, on each part, its interface DoFs and every DoF of a few evenly spaced "master" nodes, and
condenses the rest statically (Guyan): u_s = -K_ss^-1 K_sm u_m.  Joined masters share one coordinate, as
Craig-Bampton's interface DoFs do.  Nothing outside this file knows about it, yet it appears in the modes
command, the convergence study, Fig. 3, the report and the plant checks.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.linalg as sla

import flexlv
from flexlv.cli import main
from flexlv.cms import Recovery, SynthesisMethod
from flexlv.cms.registry import registered
from flexlv.fem.assembly import PartsFE


class Guyan(SynthesisMethod):
    """Static (Guyan) condensation of each part onto its interface DoFs and a few master nodes."""

    name = "guyan"
    label = "Guyan (toy)"
    style = dict(color="tab:purple", marker="x", linestyle="-")
    retained_counts = "master nodes besides the interface nodes"

    def min_retained(self, parts):
        return {c.part.name: 2 for c in parts.components}

    def max_retained(self, parts):
        return {c.part.name: c.part.n_nodes for c in parts.components}

    def recovery(self, parts: PartsFE, retained: dict) -> Recovery:
        rep = parts.representative
        masters_of, cols = [], {}
        for i, comp in enumerate(parts.components):
            n_master = int(retained[comp.part.name])
            nodes = np.unique(np.round(np.linspace(0, comp.part.n_nodes - 1, n_master)).astype(int))
            m = np.union1d(parts.interface_dofs(i), (3 * nodes[:, None] + np.arange(3)).ravel())
            masters_of.append(m)
            off = int(parts.offsets[i])
            for j in m:
                cols.setdefault(int(rep[off + j]), len(cols))
        R = np.zeros((parts.n_dofs, len(cols)))
        for i, (comp, m) in enumerate(zip(parts.components, masters_of)):
            off = int(parts.offsets[i])
            s = np.setdiff1d(np.arange(comp.n_dofs), m)
            K = comp.K.toarray()
            T_s = -sla.solve(K[np.ix_(s, s)], K[np.ix_(s, m)], assume_a="pos")
            for jj, j in enumerate(m):
                c = cols[int(rep[off + j])]
                R[off + j, c] = 1.0
                R[off + s, c] += T_s[:, jj]
        return Recovery(R, tuple(f"master{k}" for k in range(R.shape[1])),
                        {"retained_modes": {k: int(v) for k, v in retained.items()},
                         "size_rule": "independent master DoFs"})


@pytest.fixture
def guyan():
    with registered(Guyan()) as method:
        yield method


def test_the_toy_reduces_and_bounds_the_fem_from_above(guyan, vehicle, fem):
    g = flexlv.reduce(vehicle, "guyan", keep=20)
    f0, f = fem.frequencies(12), g.frequencies(12)
    assert g.method == "guyan" and g.n_rigid == 3
    assert np.all(f[3:] >= f0[3:] * (1 - 1e-12))  # a Ritz model (static condensation) never undershoots
    assert np.abs(f[3:6] / f0[3:6] - 1).max() < 1e-2  # and is close for the low modes
    # every node a master: nothing to condense, the FEM itself
    full = flexlv.reduce(vehicle, "guyan", keep={p.name: p.n_nodes for p in vehicle.parts})
    assert full.n_dofs == fem.n_dofs
    assert np.allclose(full.frequencies(30)[3:], fem.frequencies(30)[3:], rtol=1e-9)


def test_the_toy_appears_in_the_modes_command(guyan, capsys):
    assert main(["modes", "--method", "all", "-n", "8", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [d["method"] for d in data] == ["fem", "free-interface", "fixed-interface", "double-compatible", "guyan"]
    assert main(["modes", "--method", "guyan", "--keep", "12", "-n", "6", "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["method"] == "guyan"


def test_the_toy_appears_in_the_convergence_study_and_fig3(guyan, vehicle):
    from flexlv import plots
    from flexlv.comparison import compare_frequencies, convergence_study
    study = convergence_study(vehicle, fractions=(0.1, 0.2), n_modes=10)
    rows = [r for r in study.rows if r["method"] == "guyan"]
    assert rows and all(r["max_rel_error"] > 0 for r in rows)
    cmp = compare_frequencies(vehicle, n_modes=10)
    assert "guyan" in cmp.methods
    h = plots.frequency_ratio_figure(cmp)
    assert any(line.get_label().startswith("Guyan (toy)") for line in h.axes[0].get_lines())
    h2 = plots.convergence_figure(study)
    assert any(line.get_label().startswith("Guyan (toy)") for line in h2.axes[0].get_lines())
    import matplotlib.pyplot as plt
    plt.close(h.figure)
    plt.close(h2.figure)


def test_the_toy_passes_the_plant_checks(guyan, vehicle):
    from test_plant import assert_frf_equals_direct_solve, assert_poles_are_the_natural_frequencies
    g = flexlv.reduce(vehicle, "guyan", keep=20)
    assert_poles_are_the_natural_frequencies(g)
    assert_frf_equals_direct_solve(g, False, ["F2_lat", "delta"], [("w", "cg"), ("theta", "nose")])


def test_registration_errors():
    from flexlv.cms.registry import register
    with pytest.raises(flexlv.FlexlvError, match="already registered"):
        register(flexlv.cms.DoubleCompatible())
    with pytest.raises(flexlv.FlexlvError, match="other than 'fem'"):
        class Bad(Guyan):
            name = "fem"
        register(Bad())
    with pytest.raises(flexlv.FlexlvError, match="unknown reduction method 'guyan'"):
        flexlv.reduce(flexlv.paper_vehicle(), "guyan")  # gone after the with block


def test_the_toy_appears_in_the_report(guyan, tmp_path):
    """reproduce (the report's Table 1, sizes and Fig. 3) lists every registered method."""
    from flexlv.report import reproduce
    v = flexlv.example_vehicle("two_part")  # small: the whole report in a few seconds
    html = reproduce(v, tmp_path / "report", hinf=False)
    md = (html.parent / "report.md").read_text()
    assert "guyan" in md
    sizes = (html.parent / "model_sizes.csv").read_text()
    assert "guyan" in sizes
