"""The structural model shared by the FEM and every reduced model.

A :class:`StructuralModel` carries its mass and stiffness matrices, the
recovery matrix from its coordinates to the part-space DoFs, the labels of its
coordinates and the vehicle's part models; everything downstream (plants,
responses) takes "a structural model" and never asks which method built it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .errors import FlexlvError
from .fem.assembly import PartsFE
from .vehicle import Vehicle

__all__ = ["StructuralModel", "ModalBasis", "RIGID_TOL", "DENSE_LIMIT", "RIGID_LABELS"]

#: A mode is rigid when omega^2 < RIGID_TOL * omega2_scale, with omega2_scale
#: the largest diagonal ratio K_ii / M_ii: an estimate of the largest omega^2
#: of the model that needs no full eigen-solution (the rigid modes' round-off
#: scales with it).  For the paper's FEM the scale is 7.6e8 (rad/s)^2 (the top
#: omega^2 is 1.6e9) and the first elastic omega^2 1.5e3, so the default
#: threshold (7.6e-4) sits six decades below the first elastic mode and two
#: above the rigid modes' round-off (~1e-6); for the 100x refined FEM it is 8
#: against a round-off below 1.
RIGID_TOL = 1e-12
#: Models (and parts) with more coordinates than this use sparse shift-invert
#: Lanczos for their lowest modes; below it all modes are computed densely
#: (the paper's parts and FEM, where the residual flexibility is formed
#: from the deleted modes exactly as the paper writes it).
DENSE_LIMIT = 1000
#: Names of the rigid-body modes, in order.
RIGID_LABELS = ("rigid_axial", "rigid_transverse", "rigid_pitch")


def _dense(a) -> np.ndarray:
    return a.toarray() if sp.issparse(a) else np.asarray(a)


@dataclass(frozen=True)
class ModalBasis:
    """Natural frequencies and mass-normalised mode shapes of a model.

    Attributes
    ----------
    freq_rad : ndarray
        Circular natural frequencies (rad/s), ascending; rigid modes are 0.
    shapes : ndarray, shape (n_dofs, n_modes)
        Mass-normalised modes (``shapes.T @ M @ shapes = I``).
    n_rigid : int
        Number of rigid-body modes (the first ``n_rigid`` columns).
    rigid_tol : float
        The relative tolerance that classified them.
    labels : tuple of str
        ``rigid_axial, rigid_transverse, rigid_pitch`` (when the three
        rigid modes are the vehicle's), then ``mode<k>`` for elastic modes.
    """

    freq_rad: np.ndarray
    shapes: np.ndarray
    n_rigid: int
    rigid_tol: float
    labels: tuple[str, ...]

    @property
    def natural_freq(self) -> np.ndarray:
        """Natural frequencies (Hz)."""
        return self.freq_rad / (2 * np.pi)

    @property
    def n_modes(self) -> int:
        return self.freq_rad.size



@dataclass(frozen=True, eq=False)
class StructuralModel:
    """Undamped second-order model ``M q'' + K q = B f`` of a vehicle.

    Attributes
    ----------
    M, K : ndarray or scipy.sparse array, shape (n_dofs, n_dofs)
        Mass (kg) and stiffness (N/m) matrices in the model's coordinates.
    recovery : ndarray or scipy.sparse array, shape (n_part_dofs, n_dofs)
        Part-space displacements from model coordinates, ``u = recovery @ q``.
    parts : PartsFE
        The vehicle's part FE models, loads and output maps.
    method : str
        ``"fem"``, ``"free-interface"``, ``"fixed-interface"`` or
        ``"double-compatible"``.
    coordinate_labels : tuple of str
        What each coordinate is.
    details : dict
        Method-specific facts (retained modes per part, sizes, ...).
    """

    M: Any
    K: Any
    recovery: Any
    parts: PartsFE
    method: str
    coordinate_labels: tuple[str, ...]
    details: dict = field(default_factory=dict)
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def vehicle(self) -> Vehicle:
        return self.parts.vehicle

    @property
    def n_dofs(self) -> int:
        """Number of coordinates (the model's order as a second-order system)."""
        return self.M.shape[0]

    def __repr__(self) -> str:
        return f"<StructuralModel {self.method!r}: {self.n_dofs} DoFs, vehicle {self.vehicle.name!r}>"

    # --------------------------------------------------------------- modes
    def modal_analysis(self, n_modes: int | None = None, rigid_tol: float = RIGID_TOL) -> ModalBasis:
        """Lowest ``n_modes`` natural frequencies and mass-normalised modes.

        Parameters
        ----------
        n_modes : int, optional
            How many modes (default: all for dense models, 60 for sparse ones).
        rigid_tol : float
            A mode is rigid when omega^2 < rigid_tol * max(K_ii / M_ii)
            (see :data:`RIGID_TOL`).

        Returns
        -------
        ModalBasis
            When the model has exactly three rigid modes and represents the
            vehicle's rigid motions, these are returned as the physical
            axial, transverse and pitch (about the mass centre) modes.
        """
        n = self.n_dofs
        if n_modes is None:
            n_modes = n if n <= DENSE_LIMIT else min(n, 60)
        if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
            raise FlexlvError(f"number of modes must be a positive integer, got {n_modes!r}")
        if n_modes > n:
            raise FlexlvError(
                f"asked for {n_modes} modes but the {self.method} model has only {n} DoFs; ask for at most {n}"
            )
        if not rigid_tol > 0:
            raise FlexlvError(f"rigid_tol must be positive, got {rigid_tol!r}")
        key = ("modes", int(n_modes), float(rigid_tol))
        if key in self._cache:
            return self._cache[key]
        if n <= DENSE_LIMIT:
            full = ("eig",)
            if full not in self._cache:
                self._cache[full] = _dense_modes(self.K, self.M)
            lam, vec = self._cache[full]
            lam, vec = lam[:n_modes], vec[:, :n_modes]
        else:
            lam, vec = _sparse_lowest_modes(self.K, self.M, n_modes)
        rigid = self.rigid_body_modes()
        lam, vec, n_rigid = split_rigid(lam, vec, self.M, rigid, rigid_tol * omega2_scale(self.K, self.M))
        labels = [f"mode{k + 1}" for k in range(lam.size)]
        if n_rigid == 3 and rigid is not None:
            labels[:3] = RIGID_LABELS
        basis = ModalBasis(freq_rad=np.sqrt(np.maximum(lam, 0.0)), shapes=vec, n_rigid=n_rigid,
                           rigid_tol=float(rigid_tol), labels=tuple(labels))
        self._cache[key] = basis
        return basis

    @property
    def n_rigid(self) -> int:
        """Number of rigid-body modes (default tolerance)."""
        return self.modal_analysis(min(self.n_dofs, 10)).n_rigid

    def frequencies(self, n: int | None = None, rigid_tol: float = RIGID_TOL) -> np.ndarray:
        """Lowest ``n`` natural frequencies (Hz), rigid modes exactly 0."""
        return self.modal_analysis(n, rigid_tol).natural_freq

    def modes(self, n: int | None = None, rigid_tol: float = RIGID_TOL) -> np.ndarray:
        """Lowest ``n`` mass-normalised mode shapes, shape (n_dofs, n)."""
        return self.modal_analysis(n, rigid_tol).shapes

    def rigid_body_modes(self) -> np.ndarray | None:
        """Mass-normalised axial, transverse and pitch rigid modes in model coordinates.

        Obtained by mass-weighted projection of the geometric rigid shapes
        of part space onto the model (``q = M^-1 R^T M_p r``); ``None`` when
        the model cannot represent them (then the rigid modes of the
        eigen-solution are used as they are).
        """
        key = ("rigid",)
        if key in self._cache:
            return self._cache[key]
        R = self.recovery
        r = self.parts.rigid_body_shapes()
        rhs = R.T @ (self.parts.M @ r)
        if sp.issparse(self.M):
            q = spla.splu(sp.csc_matrix(self.M)).solve(np.asarray(rhs))
        else:
            q = sla.solve(self.M, rhs, assume_a="pos")
        back = R @ q
        ok = np.linalg.norm(back - r) <= 1e-8 * np.linalg.norm(r)
        Kq = self.K @ q
        Kscale = abs(self.K).max() * np.abs(q).max()
        ok = ok and np.abs(Kq).max() <= 1e-9 * Kscale
        result = None
        if ok:
            mass = np.einsum("ij,ij->j", q, self.M @ q)
            result = q / np.sqrt(mass)
        self._cache[key] = result
        return result

    # -------------------------------------------------- loads and outputs
    def output_matrix(self, quantity: str, station: str | float) -> np.ndarray:
        """Row vector (n_dofs,) reading ``quantity`` (w, u, theta) at ``station``."""
        return self.parts.output_row(quantity, station) @ self.recovery

    def engine_loads(self) -> tuple[np.ndarray, tuple[str, ...]]:
        """Generalised load matrix ``B = R^T B_p`` of the engine thrust components.

        This is the paper's B-bar of Eq. (25) for a reduced model.
        """
        Bp, names = self.parts.engine_loads()
        return np.asarray(self.recovery.T @ Bp), names

    def part_displacements(self, q: np.ndarray) -> np.ndarray:
        """Part-space displacements ``u = R q`` (rows: part DoFs)."""
        return np.asarray(self.recovery @ q)


def split_rigid(lam: np.ndarray, vec: np.ndarray, M, rigid: np.ndarray | None,
                lam_tol: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Classify the rigid modes of an eigen-solution and clean them.

    When the exact rigid shapes ``rigid`` (mass-normalised, mutually
    mass-orthogonal) are known, the rigid modes are the computed modes lying
    in their span (M-projection > 1/2): a test on shapes, robust where the
    rigid modes' round-off in omega^2 approaches the first elastic omega^2
    (refined meshes, where that round-off grows as h^-4).  They are replaced
    by the exact shapes, the elastic modes are re-orthogonalised against them,
    and their omega^2 set to 0.  Otherwise a mode is rigid when
    ``omega^2 < lam_tol``.

    Returns
    -------
    lam, vec, n_rigid
    """
    lam = lam.copy()
    vec = vec.copy()
    n_rigid = int(np.sum(lam < lam_tol))
    if rigid is not None and rigid.shape[1] and lam.size >= rigid.shape[1]:
        proj = rigid.T @ (M @ vec)
        in_span = np.sum(proj**2, axis=0) > 0.5
        k = rigid.shape[1]
        if in_span.sum() == k and np.all(in_span[:k]):
            n_rigid = k
            vec[:, :k] = rigid
            e = vec[:, k:]
            e -= rigid @ proj[:, k:]
            vec[:, k:] = e / np.sqrt(np.einsum("ij,ij->j", e, M @ e))
    lam[:n_rigid] = 0.0
    return lam, vec, n_rigid


def omega2_scale(K, M) -> float:
    """Largest diagonal ratio K_ii / M_ii ((rad/s)^2): the scale of the model's top omega^2."""
    kd = K.diagonal() if sp.issparse(K) else np.diag(K)
    md = M.diagonal() if sp.issparse(M) else np.diag(M)
    return float(np.max(np.abs(kd) / np.maximum(np.abs(md), 1e-300)))


def _dense_modes(K, M) -> tuple[np.ndarray, np.ndarray]:
    """All modes of a small pencil, block by block when it decouples exactly.

    A sparse model whose sparsity graph splits (the planar beam's axial and
    transverse motions) is solved one block at a time: the modes are then
    exactly pure, instead of mixing wherever an axial and a bending mode are
    nearly degenerate, and the solve is cheaper.
    """
    if sp.issparse(K):
        from scipy.sparse.csgraph import connected_components
        pattern = (abs(sp.csr_array(K)) + abs(sp.csr_array(M))) != 0
        n_blocks, label = connected_components(pattern, directed=False)
        if n_blocks > 1:
            n = K.shape[0]
            lam_all = np.empty(n)
            vec_all = np.zeros((n, n))
            col = 0
            Kd, Md = _dense(K), _dense(M)
            for b in range(n_blocks):
                idx = np.flatnonzero(label == b)
                lam, vec = sla.eigh(Kd[np.ix_(idx, idx)], Md[np.ix_(idx, idx)])
                lam_all[col:col + idx.size] = lam
                vec_all[np.ix_(idx, np.arange(col, col + idx.size))] = vec
                col += idx.size
            order = np.argsort(lam_all, kind="stable")
            return lam_all[order], vec_all[:, order]
    return sla.eigh(_dense(K), _dense(M))


def _sparse_lowest_modes(K, M, n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """Lowest modes of a large sparse pencil: shift-invert Lanczos, then Rayleigh-Ritz.

    ARPACK (scipy's ``eigsh``) in shift-invert mode finds the subspace; a
    small negative shift (1e-8 of the omega^2 scale) keeps ``K - sigma M``
    non-singular with rigid modes.  On refined meshes the Lanczos eigenvalues
    carry round-off growing as h^-4 (0.3 % on the first mode of the 100x
    refined vehicle), while Rayleigh quotients of the same vectors do not, so
    the eigenvalues are re-solved on the subspace (``V^T K V``, ``V^T M V``):
    1e-5 there, and monotone under refinement.
    """
    Kc = sp.csc_matrix(K)
    Mc = sp.csc_matrix(M)
    sigma = -1e-8 * omega2_scale(Kc, Mc)
    # a fixed starting vector: ARPACK's random one would make the round-off differ run to run
    v0 = np.random.default_rng(0).standard_normal(Kc.shape[0])
    _, V = spla.eigsh(Kc, k=n_modes, M=Mc, sigma=sigma, which="LM", v0=v0)
    Kr = V.T @ (Kc @ V)
    Mr = V.T @ (Mc @ V)
    lam, Y = sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    vec = V @ Y
    vec = vec / np.sqrt(np.einsum("ij,ij->j", vec, Mc @ vec))
    return lam, vec
