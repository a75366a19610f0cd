"""Double-compatible free-interface modal synthesis (the paper, Eqs. 5-25).

Each part keeps its lowest free-free modes Phi_k and represents its deleted
modes by their static contribution, the residual flexibility
Psi_d = Phi_d K_d^-1 Phi_d^T B_f of the interface forces (Eq. 11):
``u_i = Phi_ik p_ik + Psi_id f_iJ``.  Displacement compatibility at the joints
(Eqs. 16-17) and force equilibrium (Eq. 20) then fix the interface forces as
linear functions of the retained modal coordinates (Eqs. 18-22), which are the
independent coordinates q of the system (Eq. 23).

General form used here (any number of parts and joints): write the interface
forces as ``f = C^T lambda`` with C the signed Boolean compatibility matrix
(``C u = 0``); every such f is self-equilibrated, which is Eq. (20) for each
group of joined DoFs.  Compatibility ``C (Phi_k p + G C^T lambda) = 0`` with
``G = blockdiag(Phi_id Lambda_d^-1 Phi_id^T)`` gives
``lambda = -(C G C^T)^-1 C Phi_k p``, hence the recovery
``R = Phi_k - G C^T (C G C^T)^-1 C Phi_k`` (the paper's ``[Phi_k Psi] S``).
For the paper's vehicle this is Eqs. (18)-(24) exactly; a test compares the two.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..errors import FlexlvError
from ..fem.assembly import PartsFE
from ..eigen import DENSE_LIMIT
from .common import component_free_modes, residual_flexibility, retained_free_modes
from .synthesis import block_modes, project

__all__ = ["double_compatible", "largest_admissible_retained"]

#: Smallest admissible reciprocal condition number of B_i Psi_id.
SINGULAR_RCOND = 1e-12


def _rcond(BPsi: np.ndarray) -> float:
    ev = np.linalg.eigvalsh(0.5 * (BPsi + BPsi.T))
    return float(ev[0] / ev[-1]) if ev[-1] > 0 else 0.0


def largest_admissible_retained(parts: PartsFE) -> dict[str, int]:
    """Largest retained-mode count per part for which B Psi_d is non-singular.

    Keeping more modes deletes fewer, and B Psi_d at the interface DoFs only
    loses rank as modes are added to the retained set, so every smaller count
    is admissible too.  Bending and axial motion of a straight beam decouple:
    the deleted modes must include at least as many bending modes as the
    interface has transverse DoFs and as many axial modes as it has axial
    DoFs, which is why the limit is usually well below ``n_dofs - n_interface``.
    Parts without joints have no limit (all their modes).
    """
    out = {}
    for i, comp in enumerate(parts.components):
        J = parts.interface_dofs(i)
        if J.size == 0:
            out[comp.part.name] = comp.n_dofs
            continue
        modes = component_free_modes(comp, comp.n_dofs)  # all modes (dense route)
        lam, phi = modes.lam, modes.shapes[J, :]
        G = np.zeros((J.size, J.size))
        best = 0
        # add deleted modes from the top of the spectrum down
        for k in range(comp.n_dofs - 1, modes.n_rigid - 1, -1):
            G += np.outer(phi[:, k], phi[:, k]) / lam[k]
            if _rcond(G) > SINGULAR_RCOND:
                best = k
                break
        out[comp.part.name] = best
    return out


def double_compatible(parts: PartsFE, retained: dict):
    """Reduce by double-compatible free-interface synthesis.

    Parameters
    ----------
    parts : PartsFE
    retained : dict
        Part name -> retained mode count (or ``("cutoff", f_hz)``).

    Returns
    -------
    ReducedModel
        Size = total retained modes (76 for the paper's vehicle).
    """
    comps = parts.components
    C = parts.constraint_matrix().toarray()
    blocks, labels, kept = [], [], {}
    GCt = np.zeros((parts.n_dofs, C.shape[0]))
    for i, comp in enumerate(comps):
        name = comp.part.name
        modes = retained_free_modes(comp, retained[name], "double-compatible")
        J = parts.interface_dofs(i)
        n_kept = modes.lam.size
        if J.size:
            n_deleted = comp.n_dofs - n_kept
            max_keep = comp.n_dofs - J.size
            if n_deleted < J.size:
                raise FlexlvError(
                    f"part {name!r}: keeping {n_kept} of {comp.n_dofs} modes leaves {n_deleted} deleted modes "
                    f"for {J.size} interface DoFs, so the residual flexibility B Psi_d is singular; "
                    f"keep at most {max_keep} modes of this part"
                )
            G = residual_flexibility(comp, modes, J)
            rc = _rcond(G[J, :])
            if rc <= SINGULAR_RCOND:
                if comp.n_dofs <= DENSE_LIMIT:
                    max_keep = largest_admissible_retained(parts)[name]
                raise FlexlvError(
                    f"part {name!r}: keeping {n_kept} modes makes the residual flexibility B Psi_d at its "
                    f"{J.size} interface DoFs singular (reciprocal condition {rc:.1e}): the deleted modes "
                    f"must move every interface DoF; keep at most {max_keep} modes of this part"
                )
            sl = parts.part_slice(i)
            cols = sl.start + J
            GCt[sl, :] = G @ C[:, cols].T
        blocks.append(modes.shapes)
        kept[name] = n_kept
        labels += [f"{name}:{'rigid' if k < modes.n_rigid else 'mode'}{k + 1}" for k in range(n_kept)]
    Phi_k = block_modes(parts, blocks)
    if C.shape[0]:
        A = C @ GCt
        R = Phi_k - GCt @ sla.solve(A, C @ Phi_k, assume_a="sym")
    else:
        R = Phi_k
    return project(parts, R, "double-compatible", labels, {
        "retained_modes": kept,
        "size_rule": "sum of the retained free-free modes (interface forces eliminated)",
    })
