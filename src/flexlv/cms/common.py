"""What every synthesis method shares: retained-mode choice, component modes,
residual flexibility, and the reduced-model type."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..eigen import DENSE_LIMIT, dense_modes, omega2_scale, sparse_lowest_modes, split_rigid, verify_modes
from ..errors import FlexlvError
from ..fem.assembly import PartsFE
from ..fem.component import BeamComponent
from ..model import StructuralModel

__all__ = ["ReducedModel", "resolve_retained", "ComponentModes", "component_free_modes", "retained_free_modes",
           "fixed_interface_modes", "residual_flexibility", "elastic_flexibility", "RIGID_TOL_PART"]

#: Relative rigid-mode tolerance of the part eigenproblems (as RIGID_TOL).
RIGID_TOL_PART = 1e-12


class ReducedModel(StructuralModel):
    """A structural model built by component mode synthesis.

    Same interface as the FE model (``M``, ``K``, ``recovery``,
    ``modal_analysis``, ``frequencies``, ``engine_loads``...), plus what was kept.
    """

    @property
    def retained_modes(self) -> dict[str, int]:
        """Component modes kept per part."""
        return dict(self.details["retained_modes"])


def resolve_retained(parts: PartsFE, keep, cutoff_hz) -> dict[str, int | tuple[str, float]]:
    """Resolve and validate the per-part retained-mode request.

    Parameters
    ----------
    parts : PartsFE
        The vehicle's part models (part names, DoFs and file defaults).
    keep : int, dict or None
        Modes kept per part: one count for every part, ``{part: count}``
        (parts not named keep their default), or None for the defaults: each
        part's ``retained_modes`` from the vehicle file, else one third of
        its DoFs.
    cutoff_hz : float, dict or None
        Instead of counts: keep every component mode up to this frequency
        (Hz), one for every part or ``{part: f_hz}`` naming every part.

    Returns
    -------
    dict
        Part name -> mode count, or part name -> ``("cutoff", f_hz)`` when
        the modes are chosen by frequency.

    Raises
    ------
    FlexlvError
        If both ``keep`` and ``cutoff_hz`` are given, a part name is unknown,
        a cut-off is not positive or is missing for a part, or a count is not
        an integer in [1, the part's DoFs].

    Examples
    --------
    >>> import flexlv
    >>> parts = PartsFE(flexlv.paper_vehicle())
    >>> resolve_retained(parts, None, None), resolve_retained(parts, {"core": 20}, None)
    ({'booster1': 10, 'core': 56, 'booster3': 10}, {'booster1': 10, 'core': 20, 'booster3': 10})
    >>> resolve_retained(parts, None, 50.0)["core"]
    ('cutoff', 50.0)
    """
    v = parts.vehicle
    names = v.part_names
    out: dict = {}
    if keep is not None and cutoff_hz is not None:
        raise FlexlvError("give either keep (mode counts) or cutoff_hz (frequency cut-off), not both")
    if cutoff_hz is not None:
        cut = cutoff_hz if isinstance(cutoff_hz, Mapping) else {n: cutoff_hz for n in names}
        for n, f in cut.items():
            v.part(n)
            if isinstance(f, bool) or not isinstance(f, (int, float)) or not f > 0:
                raise FlexlvError(f"cutoff_hz for part {n!r} must be a positive frequency in Hz, got {f!r}")
        for n in names:
            if n not in cut:
                raise FlexlvError(f"cutoff_hz gives no cut-off for part {n!r}; give one for every part")
            out[n] = ("cutoff", float(cut[n]))
        return out
    if keep is None or isinstance(keep, Mapping):
        counts = {p.name: (p.retained_modes if p.retained_modes is not None else p.n_dofs // 3) for p in v.parts}
        for n, k in (keep or {}).items():
            v.part(n)  # unknown part -> error listing valid ones
            counts[n] = k
    else:
        counts = {n: keep for n in names}
    for n, k in counts.items():
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
            raise FlexlvError(f"retained modes for part {n!r} must be an integer count, got {k!r}")
        if k < 1:
            raise FlexlvError(f"retained modes for part {n!r} is {k}; keep at least 1 mode "
                              f"(at least the part's 3 rigid modes for the free-interface methods)")
        n_dofs = v.part(n).n_dofs
        if k > n_dofs:
            raise FlexlvError(f"cannot keep {k} modes of part {n!r}: it has only {n_dofs} DoFs; keep at most {n_dofs}")
        out[n] = int(k)
    return out


@dataclass(frozen=True)
class ComponentModes:
    """Retained modes of one component, mass-normalised.

    Attributes
    ----------
    lam : ndarray
        Eigenvalues omega^2 ((rad/s)^2) of the retained modes.
    shapes : ndarray, shape (n_dofs, n_kept)
    n_rigid : int
    deleted_lam, deleted_shapes : ndarray or None
        All deleted modes, when the dense route computed them.
    """

    lam: np.ndarray
    shapes: np.ndarray
    n_rigid: int
    deleted_lam: np.ndarray | None = None
    deleted_shapes: np.ndarray | None = None


def _count_for(request, lam_all: np.ndarray | None, part_name: str, what: str) -> int:
    if isinstance(request, tuple):
        f = np.sqrt(np.maximum(lam_all, 0.0)) / (2 * np.pi)
        k = int(np.sum(f <= request[1]))
        if k == 0:
            raise FlexlvError(f"cut-off {request[1]:g} Hz keeps no {what} mode of part {part_name!r}; raise it")
        return k
    return int(request)


def _rigid_shapes(comp: BeamComponent) -> np.ndarray:
    """Mass-normalised, mutually M-orthogonal axial, transverse and pitch shapes of a part.

    The pitch is about the part's own mass centre (stepped parts and added masses included), which is what
    makes the three shapes M-orthogonal, as :func:`~flexlv.eigen.split_rigid` assumes.
    """
    return comp.rigid_body_modes()


def component_free_modes(comp: BeamComponent, request) -> ComponentModes:
    """Compute the free-free modes of a part: all of them (dense) or the lowest few (sparse).

    The three rigid modes are returned as the exact axial, transverse and
    rotation shapes (the eigen-solver's rigid block is an arbitrary basis of
    the same null space).

    Parameters
    ----------
    comp : BeamComponent
        The part's FE model.
    request : int or tuple
        Modes to keep: a count, or ``("cutoff", f_hz)`` to keep every mode up
        to ``f_hz`` (Hz; parts of at most ``DENSE_LIMIT`` DoFs only).

    Returns
    -------
    ComponentModes
        The kept modes (rigid first); for a dense part also every deleted
        mode.

    Raises
    ------
    FlexlvError
        If a cut-off keeps no mode or is given for a large part, or the
        eigen-solution fails its checks (:func:`~flexlv.eigen.verify_modes`).

    Examples
    --------
    >>> import flexlv, numpy as np
    >>> comp = PartsFE(flexlv.paper_vehicle()).components[0]       # booster 1: 48 DoFs
    >>> m = component_free_modes(comp, 10)
    >>> m.shapes.shape, m.n_rigid, m.deleted_lam.size
    ((48, 10), 3, 38)
    >>> bool(np.allclose(m.shapes.T @ (comp.M @ m.shapes), np.eye(10)))
    True
    """
    n = comp.n_dofs
    if n <= DENSE_LIMIT:
        lam, vec = dense_modes(comp.K, comp.M)  # axial and bending blocks apart: pure modes, fixed signs
        k = _count_for(request, lam, comp.part.name, "free-free")
    else:
        if isinstance(request, tuple):
            raise FlexlvError(f"part {comp.part.name!r} has {n} DoFs: give a mode count, not a cut-off, "
                              f"for parts larger than {DENSE_LIMIT} DoFs")
        k = int(request)
        lam, vec = sparse_lowest_modes(comp.K, comp.M, k, n_extra=1)
    lam, vec, n_rigid = split_rigid(lam, vec, comp.M, _rigid_shapes(comp),
                                    RIGID_TOL_PART * omega2_scale(comp.K, comp.M))
    lam_next = float(lam[k]) if lam.size > k else None
    verify_modes(comp.K, comp.M, lam[:k], vec[:, :k], min(n_rigid, k),
                 f"free-free modes of part {comp.part.name!r} ({n} DoFs)", lam_next=lam_next)
    if n <= DENSE_LIMIT:
        return ComponentModes(lam[:k], vec[:, :k], min(n_rigid, k), lam[k:], vec[:, k:])
    return ComponentModes(lam[:k], vec[:, :k], min(n_rigid, k))


def retained_free_modes(comp: BeamComponent, request, method: str) -> ComponentModes:
    """Compute the free-free modes kept for a free-interface method; the part's 3 rigid modes must be among them.

    Parameters
    ----------
    comp : BeamComponent
        The part's FE model.
    request : int or tuple
        As :func:`component_free_modes`.
    method : str
        The method's name, for the error message.

    Returns
    -------
    ComponentModes
        As :func:`component_free_modes`.

    Raises
    ------
    FlexlvError
        If fewer than the 3 rigid modes are kept, or as
        :func:`component_free_modes`.

    Examples
    --------
    >>> import flexlv
    >>> comp = PartsFE(flexlv.paper_vehicle()).components[0]
    >>> retained_free_modes(comp, 2, "free-interface")
    Traceback (most recent call last):
    ...
    flexlv.errors.FlexlvError: part 'booster1': keep at least its 3 rigid modes for the free-interface method (kept 2)
    """
    modes = component_free_modes(comp, request)
    if modes.n_rigid < 3:
        raise FlexlvError(
            f"part {comp.part.name!r}: keep at least its 3 rigid modes for the {method} method "
            f"(kept {modes.lam.size})"
        )
    return modes


def residual_flexibility(comp: BeamComponent, modes: ComponentModes, dof_idx: np.ndarray) -> np.ndarray:
    """Residual flexibility of the deleted modes at the given DoFs: Psi_d = Phi_d Lambda_d^-1 Phi_d^T B_f.

    Dense route: exactly the paper's formula from all deleted modes.  Sparse
    route (large parts): the elastic flexibility by an inertia-relief static
    solve minus the retained elastic modes' part, never forming all modes.

    Parameters
    ----------
    comp : BeamComponent
        The part's FE model.
    modes : ComponentModes
        Its retained free-free modes (the 3 rigid ones included), from
        :func:`component_free_modes`.
    dof_idx : ndarray of int
        Local indices of the DoFs loaded by unit forces (the interface DoFs).

    Returns
    -------
    ndarray, shape (n_dofs, len(dof_idx))
        Displacement of every DoF per unit force at each of ``dof_idx``
        (m/N), from the deleted modes only.

    Raises
    ------
    FlexlvError
        If the 3 rigid modes are not among the retained modes.

    Examples
    --------
    >>> import flexlv, numpy as np
    >>> parts = PartsFE(flexlv.paper_vehicle())
    >>> comp, J = parts.components[0], parts.interface_dofs(0)
    >>> m = component_free_modes(comp, 10)
    >>> Psi = residual_flexibility(comp, m, J)
    >>> x, _ = elastic_flexibility(comp, m, J)               # total = retained elastic + residual
    >>> Phi_e = m.shapes[:, 3:]
    >>> bool(np.allclose(x, Phi_e @ (Phi_e[J].T / m.lam[3:, None]) + Psi, rtol=0, atol=1e-9 * abs(Psi).max()))
    True
    """
    name = comp.part.name
    if modes.n_rigid < 3:
        raise FlexlvError(
            f"part {name!r}: the residual flexibility needs its 3 rigid modes among the retained ones "
            f"(kept {modes.lam.size}); keep at least 3 modes"
        )
    if modes.deleted_lam is not None:
        if modes.deleted_lam.size == 0:
            return np.zeros((comp.n_dofs, dof_idx.size))
        Phi_d = modes.deleted_shapes
        return Phi_d @ (Phi_d[dof_idx, :].T / modes.deleted_lam[:, None])
    x, _ = elastic_flexibility(comp, modes, dof_idx)
    Phi_e = modes.shapes[:, 3:]
    lam_e = modes.lam[3:]
    return x - Phi_e @ (Phi_e[dof_idx, :].T / lam_e[:, None])


def elastic_flexibility(comp: BeamComponent, modes: ComponentModes,
                        dof_idx: np.ndarray) -> tuple[np.ndarray, float]:
    """Total elastic flexibility of a free part at the given DoFs (inertia relief), with its round-off.

    The load is a unit force at each DoF minus its rigid-body part; the part
    is held statically determinately at node 0 and the rigid part of the
    displacement removed.  One step of iterative refinement measures the
    solve's error: on fine meshes (condition ~ (L/h)^4) it decides whether the
    small residual flexibility left after subtracting the retained modes is
    still above round-off.

    Parameters
    ----------
    comp : BeamComponent
        The part's FE model.
    modes : ComponentModes
        Its modes; only the first 3 columns (the rigid shapes) are used.
    dof_idx : ndarray of int
        Local indices of the DoFs loaded by unit forces.

    Returns
    -------
    x : ndarray, shape (n_dofs, len(dof_idx))
        Elastic displacement per unit force (m/N), M-orthogonal to the rigid
        modes.
    error : float
        Estimated max abs error of ``x[dof_idx]`` (m/N).

    Examples
    --------
    See :func:`residual_flexibility`.
    """
    n = comp.n_dofs
    F = np.zeros((n, dof_idx.size))
    F[dof_idx, np.arange(dof_idx.size)] = 1.0
    Phi_r = modes.shapes[:, :3]
    PF = F - comp.M @ (Phi_r @ (Phi_r.T @ F))
    free = np.arange(3, n)  # clamp node 0 (w, u, theta): statically determinate
    Kff = sp.csc_matrix(comp.K[free][:, free])
    lu = spla.splu(Kff)
    x = np.zeros_like(F)
    x[free] = lu.solve(PF[free])
    dx = np.zeros_like(F)
    dx[free] = lu.solve(PF[free] - Kff @ x[free])
    x -= Phi_r @ (Phi_r.T @ (comp.M @ x))
    dx -= Phi_r @ (Phi_r.T @ (comp.M @ dx))
    return x, float(np.abs(dx[dof_idx]).max())


def fixed_interface_modes(comp: BeamComponent, boundary: np.ndarray, request) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Compute Craig-Bampton component modes: fixed-interface normal modes and constraint modes.

    A part without interface DoFs gets its free-free modes
    (:func:`retained_free_modes`) and no constraint modes.

    Parameters
    ----------
    comp : BeamComponent
        The part's FE model.
    boundary : ndarray of int
        Local indices of the interface DoFs, held fixed.
    request : int or tuple
        Fixed-interface modes to keep: a count, or ``("cutoff", f_hz)``
        (Hz; parts of at most ``DENSE_LIMIT`` DoFs only).

    Returns
    -------
    internal : ndarray of int
        Local indices of the internal DoFs.
    lam : ndarray
        omega^2 ((rad/s)^2) of the kept fixed-interface modes, ascending.
    Phi : ndarray, shape (n_internal, n_kept)
        Fixed-interface normal modes (mass-normalised on M_ii).
    Psi : ndarray, shape (n_internal, n_boundary)
        Constraint modes ``-K_ii^-1 K_ib``.

    Raises
    ------
    FlexlvError
        If more modes are asked than internal DoFs, a cut-off keeps none or
        is given for a large part, the fixed part still has a rigid mode or a
        singular ``K_ii``, or the eigen-solution fails its checks.

    Examples
    --------
    >>> import flexlv, numpy as np
    >>> parts = PartsFE(flexlv.paper_vehicle())
    >>> comp, J = parts.components[0], parts.interface_dofs(0)
    >>> internal, lam, Phi, Psi = fixed_interface_modes(comp, J, 5)
    >>> internal.size, Phi.shape, Psi.shape
    (44, (44, 5), (44, 4))
    >>> K = comp.K.toarray()                                 # K_ii Psi + K_ib = 0
    >>> bool(np.allclose(K[np.ix_(internal, internal)] @ Psi, -K[np.ix_(internal, J)], atol=1e-12 * abs(K).max()))
    True
    """
    n = comp.n_dofs
    if boundary.size == 0:
        # a part with no joint (a one-part vehicle): nothing to fix, its component modes are its free-free
        # modes and it has no constraint modes -- Craig-Bampton reduces to modal truncation
        modes = retained_free_modes(comp, request, "fixed-interface")
        return np.arange(n), modes.lam, modes.shapes, np.zeros((n, 0))
    internal = np.setdiff1d(np.arange(n), boundary)
    K = comp.K
    M = comp.M
    Kii = K[internal][:, internal]
    Kib = K[internal][:, boundary]
    Mii = M[internal][:, internal]
    name = comp.part.name
    if isinstance(request, int) and request > internal.size:
        raise FlexlvError(
            f"cannot keep {request} fixed-interface modes of part {name!r}: with its {boundary.size} interface "
            f"DoFs fixed it has {internal.size}; keep at most {internal.size}"
        )
    if n <= DENSE_LIMIT:
        Kd = Kii.toarray()
        lam, vec = dense_modes(Kii, Mii)
        k = _count_for(request, lam, name, "fixed-interface")
        lam_next = float(lam[k]) if k < lam.size else None
        lam, vec = lam[:k], vec[:, :k]
        if lam[0] < RIGID_TOL_PART * omega2_scale(Kii, Mii):
            raise FlexlvError(
                f"part {name!r} is not restrained by its interface DoFs (fixed-interface rigid mode): "
                f"the fixed-interface method needs every part held by its joints"
            )
        verify_modes(Kii, Mii, lam, vec, 0, f"fixed-interface modes of part {name!r} ({internal.size} DoFs)",
                     lam_next=lam_next)
        try:
            Psi = -sla.solve(Kd, Kib.toarray(), assume_a="pos")
        except np.linalg.LinAlgError:
            raise FlexlvError(f"part {name!r}: K_ii is singular, the constraint modes do not exist") from None
    else:
        if isinstance(request, tuple):
            raise FlexlvError(f"part {name!r} is large: give a mode count, not a cut-off")
        k = int(request)
        lam, vec = sparse_lowest_modes(Kii, Mii, k, n_extra=1)
        lam_next = float(lam[k]) if lam.size > k else None
        lam, vec = lam[:k], vec[:, :k]
        verify_modes(Kii, Mii, lam, vec, 0, f"fixed-interface modes of part {name!r} ({internal.size} DoFs)",
                     lam_next=lam_next)
        Psi = -spla.splu(sp.csc_matrix(Kii)).solve(Kib.toarray())
    return internal, lam, vec, Psi
