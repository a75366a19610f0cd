"""Classical free-interface modal synthesis.

Each part keeps its lowest free-free modes only (no residual flexibility).
Interface displacement compatibility ``C Phi_k p = 0`` is enforced exactly on
the modal coordinates: the independent coordinates span its null space,
``p = N r``, and the recovery is ``R = Phi_k N``.  The model size is the number
of retained modes minus the number of independent constraints (76 - 8 = 68
for the paper's vehicle).
"""

from __future__ import annotations

from ..errors import FlexlvError
from ..fem.assembly import PartsFE
import scipy.linalg as sla

from .base import Recovery, SynthesisMethod
from .common import retained_free_modes
from .synthesis import block_modes

__all__ = ["FreeInterface"]


class FreeInterface(SynthesisMethod):
    """Classical free-interface synthesis (see the module docstring)."""

    name = "free-interface"
    label = "free-interface"
    style = dict(color="tab:blue", marker="o", linestyle="--")
    retained_counts = "free-free modes (3 rigid included)"

    def recovery(self, parts: PartsFE, retained: dict) -> Recovery:
        """R = Phi_k N, N a basis of the null space of C Phi_k (see :meth:`SynthesisMethod.recovery`).

        Parameters
        ----------
        parts : PartsFE
        retained : dict

        Returns
        -------
        Recovery
        """
        blocks, kept = [], {}
        for comp in parts.components:
            name = comp.part.name
            modes = retained_free_modes(comp, retained[name], "free-interface")
            blocks.append(modes.shapes)
            kept[name] = modes.lam.size
        Phi_k = block_modes(parts, blocks)
        C = parts.constraint_matrix().toarray()
        if C.shape[0]:
            N = sla.null_space(C @ Phi_k)
            if N.shape[1] == 0:
                raise FlexlvError("the retained free-interface modes admit no compatible motion; keep more modes")
            R = Phi_k @ N
        else:
            R = Phi_k
        n_constraints = Phi_k.shape[1] - R.shape[1]
        labels = [f"free-interface:{k + 1}" for k in range(R.shape[1])]
        return Recovery(R, tuple(labels), {
            "retained_modes": kept,
            "independent_constraints": n_constraints,
            "size_rule": f"retained free-free modes ({Phi_k.shape[1]}) minus independent "
                         f"interface constraints ({n_constraints})",
        })
