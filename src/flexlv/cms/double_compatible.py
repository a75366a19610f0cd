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

from ..eigen import DENSE_LIMIT
from ..errors import FlexlvError
from ..fem.assembly import PartsFE
from ..threads import limit_blas_threads
from .base import Recovery, SynthesisMethod
from .common import component_free_modes, elastic_flexibility, residual_flexibility, retained_free_modes
from .synthesis import block_modes

__all__ = ["DoubleCompatible", "largest_admissible_retained"]

#: Smallest admissible reciprocal condition number of B_i Psi_id.
SINGULAR_RCOND = 1e-12
#: On the static (large-part) route the smallest eigenvalue of B_i Psi_id must
#: exceed this many times its estimated round-off, else it
#: cannot be told from zero; and a refused B Psi_d whose largest eigenvalue is
#: below this many times the static solve's error estimate is reported as lost
#: in round-off (fine meshes) rather than as structurally singular.
ROUNDOFF_MARGIN = 10.0


def _spectrum(BPsi: np.ndarray) -> tuple[float, float]:
    """Smallest and largest eigenvalue of the symmetric part of B Psi_d (m/N)."""
    ev = np.linalg.eigvalsh(0.5 * (BPsi + BPsi.T))
    return float(ev[0]), float(ev[-1])


def _admissible(BPsi: np.ndarray, noise: float = 0.0) -> bool:
    """B Psi_d is positive definite, reciprocal condition above SINGULAR_RCOND, smallest eigenvalue above noise.

    ``noise``: the static route's round-off (:func:`_static_noise`); an
    eigenvalue within ROUNDOFF_MARGIN of it cannot be told from zero.
    """
    lo, hi = _spectrum(BPsi)
    return hi > 0 and lo > SINGULAR_RCOND * hi and lo > ROUNDOFF_MARGIN * noise


def _static_noise(x_J: np.ndarray) -> float:
    """Round-off of the static-route B Psi_d = x_J - sum_j phi_j phi_j^T / lam_j (m/N).

    A difference of terms as large as ``max |x_J|``, over up to a few hundred
    modes: ~1e3 eps max|x_J|, or its measured asymmetry (zero in exact
    arithmetic, by reciprocity) if larger.  For the paper's core forced onto
    this route, the structurally zero eigenvalue at 115 kept modes comes out
    as 8e-23 or 4e-22 m/N depending on the BLAS threads, against a floor of
    2.4e-21; the admissible 114 has 1.9e-15.
    """
    return max(1e3 * np.finfo(float).eps * float(np.abs(x_J).max()), float(np.abs(x_J - x_J.T).max()))


def _largest_admissible_static(lam: np.ndarray, phi_J: np.ndarray, x_J: np.ndarray, n_rigid: int) -> int:
    """Largest count k <= len(lam) of the given retained modes for which the static-route B Psi_d is admissible.

    Deleting a retained mode adds its flexibility back: ``B Psi_d(k) = x_J - sum_{n_rigid <= j < k}
    phi_j phi_j^T / lam_j``, the same numbers :func:`residual_flexibility` forms for k kept modes.
    0 when even the rigid modes alone leave it inadmissible.
    """
    noise = _static_noise(x_J)
    G = x_J - (phi_J[:, n_rigid:] / lam[n_rigid:]) @ phi_J[:, n_rigid:].T
    for k in range(lam.size, n_rigid - 1, -1):
        if _admissible(G, noise):
            return k
        if k > n_rigid:
            G = G + np.outer(phi_J[:, k - 1], phi_J[:, k - 1]) / lam[k - 1]
    return 0


@limit_blas_threads
def largest_admissible_retained(parts: PartsFE, only: str | None = None) -> dict[str, int]:
    """Largest retained-mode count per part for which B Psi_d is non-singular.

    Keeping more modes deletes fewer, and B Psi_d at the interface DoFs only
    loses rank as modes are added to the retained set, so every smaller count
    is admissible too.  Bending and axial motion of a straight beam decouple:
    the deleted modes must include at least as many bending modes as the
    interface has transverse DoFs and as many axial modes as it has axial
    DoFs, which is why the limit is usually well below ``n_dofs - n_interface``.
    Parts without joints have no limit (all their modes).  Dense parts only
    (at most ``DENSE_LIMIT`` DoFs: every mode is computed); for a large part
    the limit below a requested count comes with the refusal of
    :func:`double_compatible`.

    Parameters
    ----------
    parts : PartsFE
        The vehicle's part models.
    only : str, optional
        Compute for this part alone (default: every part).

    Returns
    -------
    dict
        Part name -> largest admissible retained count (the part's DoFs for
        a part without joints; 0 if none is admissible).

    Raises
    ------
    FlexlvError
        If a jointed part has more than ``DENSE_LIMIT`` DoFs.

    Examples
    --------
    >>> import flexlv
    >>> from flexlv.fem.assembly import PartsFE
    >>> largest_admissible_retained(PartsFE(flexlv.paper_vehicle()), only="booster1")   # regression pin
    {'booster1': 32}
    """
    out = {}
    for i, comp in enumerate(parts.components):
        if only is not None and comp.part.name != only:
            continue
        J = parts.interface_dofs(i)
        if J.size == 0:
            out[comp.part.name] = comp.n_dofs
            continue
        if comp.n_dofs > DENSE_LIMIT:
            raise FlexlvError(f"largest_admissible_retained needs every mode of part {comp.part.name!r}, which "
                              f"has {comp.n_dofs} DoFs (more than {DENSE_LIMIT}); ask reduce() for a count "
                              f"and read the limit in its message")
        modes = component_free_modes(comp, comp.n_dofs)  # all modes (dense route)
        lam, phi = modes.lam, modes.shapes[J, :]
        G = np.zeros((J.size, J.size))
        best = 0
        # add deleted modes from the top of the spectrum down
        for k in range(comp.n_dofs - 1, modes.n_rigid - 1, -1):
            G += np.outer(phi[:, k], phi[:, k]) / lam[k]
            if _admissible(G):
                best = k
                break
        out[comp.part.name] = best
    return out


class DoubleCompatible(SynthesisMethod):
    """The paper's double-compatible free-interface synthesis (see the module docstring)."""

    name = "double-compatible"
    label = "double-compatible"
    style = dict(color="tab:green", marker="^", linestyle=":")
    retained_counts = "free-free modes (3 rigid included)"

    def recovery(self, parts: PartsFE, retained: dict) -> Recovery:
        """R = Phi_k - G C^T (C G C^T)^-1 C Phi_k; size = total retained modes (76 for the paper's vehicle).

        Parameters
        ----------
        parts : PartsFE
        retained : dict
            Part name -> retained mode count (or ``("cutoff", f_hz)``).

        Returns
        -------
        Recovery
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
                if n_deleted < J.size:
                    if comp.n_dofs <= DENSE_LIMIT:
                        limit = f"keep at most {largest_admissible_retained(parts, name)[name]} modes of this part"
                    else:
                        limit = (f"keep fewer than {comp.n_dofs - J.size + 1} modes of this part (an upper bound: "
                                 f"the residual flexibility check sets the exact limit)")
                    raise FlexlvError(
                        f"part {name!r}: keeping {n_kept} of {comp.n_dofs} modes leaves {n_deleted} deleted modes "
                        f"for {J.size} interface DoFs, so the residual flexibility B Psi_d is singular; {limit}"
                    )
                G = residual_flexibility(comp, modes, J)
                error = noise = 0.0
                if modes.deleted_lam is None:  # static route: G is a difference, mind its round-off
                    x, error = elastic_flexibility(comp, modes, J)
                    noise = _static_noise(x[J, :])
                if not _admissible(G[J, :], noise):
                    lo, hi = _spectrum(G[J, :])
                    if modes.deleted_lam is not None:
                        max_keep = largest_admissible_retained(parts, name)[name]
                    else:
                        max_keep = _largest_admissible_static(modes.lam, modes.shapes[J, :], x[J, :], modes.n_rigid)
                    if error > 0 and hi <= ROUNDOFF_MARGIN * error:
                        why = (f"is lost in round-off (eigenvalues {lo:.2e} to {hi:.2e} m/N against an estimated "
                               f"error {error:.1e} m/N of the static solve on this mesh)")
                    else:
                        why = (f"is singular (reciprocal condition {max(lo, 0.0) / hi if hi > 0 else 0.0:.1e}, "
                               f"eigenvalues {lo:.2e} to {hi:.2e} m/N): the deleted modes must move every interface DoF")
                    if max_keep >= 3:
                        fix = f"keep at most {max_keep} modes of this part"
                    else:
                        fix = ("no retained count works for this part on this mesh; use a coarser mesh "
                               "(smaller --refine or n_elements) or another method")
                    raise FlexlvError(
                        f"part {name!r}: keeping {n_kept} modes makes the residual flexibility B Psi_d at its "
                        f"{J.size} interface DoFs inadmissible: it {why}; {fix}"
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
        return Recovery(R, tuple(labels), {
            "retained_modes": kept,
            "size_rule": "sum of the retained free-free modes (interface forces eliminated)",
        })

    def max_retained(self, parts: PartsFE) -> dict[str, int]:
        """The largest admissible retained set (B Psi_d non-singular), see :func:`largest_admissible_retained`.

        Parameters
        ----------
        parts : PartsFE

        Returns
        -------
        dict
        """
        return largest_admissible_retained(parts)
