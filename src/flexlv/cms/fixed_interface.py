"""Fixed-interface (Craig-Bampton) modal synthesis.

Each part is described by its fixed-interface normal modes (interface DoFs
clamped) and one static constraint mode per interface DoF.  Across a hinge
the interface DoFs are the shared translations (w, u): the rotations at the
joint stay internal DoFs of each part.  The interface DoFs of the parts are
identified through the joints, so the model size is the number of kept
fixed-interface modes plus the number of independent interface DoFs
(56 + 10 + 10 + 4 = 80 for the paper's vehicle).
"""

from __future__ import annotations

import numpy as np

from ..fem.assembly import PartsFE
from .base import Recovery, SynthesisMethod
from .common import fixed_interface_modes

__all__ = ["FixedInterface"]


class FixedInterface(SynthesisMethod):
    """Fixed-interface (Craig-Bampton) synthesis (see the module docstring)."""

    name = "fixed-interface"
    label = "fixed-interface (Craig-Bampton)"
    style = dict(color="tab:orange", marker="s", linestyle="-.")
    retained_counts = "fixed-interface normal modes"

    def recovery(self, parts: PartsFE, retained: dict) -> Recovery:
        """Fixed-interface modes plus one constraint mode per independent interface DoF.

        Parameters
        ----------
        parts : PartsFE
        retained : dict

        Returns
        -------
        Recovery
        """
        rep = parts.representative
        per_part = []
        boundary_reps: list[int] = []
        for i, comp in enumerate(parts.components):
            b = parts.interface_dofs(i)
            internal, lam, Phi, Psi = fixed_interface_modes(comp, b, retained[comp.part.name])
            off = int(parts.offsets[i])
            per_part.append((off, b, internal, Phi, Psi))
            boundary_reps += [int(rep[off + j]) for j in b]
        bnd = sorted(set(boundary_reps))
        bcol = {r: k for k, r in enumerate(bnd)}
        n_eta = sum(p[3].shape[1] for p in per_part)
        R = np.zeros((parts.n_dofs, n_eta + len(bnd)))
        labels, kept = [], {}
        c = 0
        names = parts.vehicle.part_names
        for (off, b, internal, Phi, Psi), name in zip(per_part, names):
            k = Phi.shape[1]
            R[off + internal, c:c + k] = Phi
            cols = [n_eta + bcol[int(rep[off + j])] for j in b]
            for jj, col in enumerate(cols):
                R[off + internal, col] += Psi[:, jj]
                R[off + b[jj], col] = 1.0
            labels += [f"{name}:fixed_mode{m + 1}" for m in range(k)]
            kept[name] = k
            c += k
        dof_labels = parts.dof_labels()
        labels += [f"interface:{dof_labels[r]}" for r in bnd]
        return Recovery(R, tuple(labels), {
            "retained_modes": kept,
            "interface_dofs": len(bnd),
            "size_rule": f"kept fixed-interface modes ({n_eta}) plus independent interface DoFs ({len(bnd)})",
        })

    def max_retained(self, parts: PartsFE) -> dict[str, int]:
        """Every internal DoF of each part (its DoFs less its interface DoFs).

        Parameters
        ----------
        parts : PartsFE

        Returns
        -------
        dict
        """
        return {c.part.name: c.n_dofs - parts.interface_dofs(i).size for i, c in enumerate(parts.components)}

    def min_retained(self, parts: PartsFE) -> dict[str, int]:
        """One fixed-interface mode per part (none are rigid when the joints hold the part).

        Parameters
        ----------
        parts : PartsFE

        Returns
        -------
        dict
        """
        return {c.part.name: 1 for c in parts.components}
