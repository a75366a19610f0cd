"""The structural model shared by the FEM and every reduced model.

A :class:`StructuralModel` carries its mass and stiffness matrices, the
recovery matrix from its coordinates to the part-space DoFs, the labels of its
coordinates and the vehicle's part models; everything downstream (plants,
responses) takes "a structural model" and never asks which method built it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .damping import modal_damping_coefficients, Rayleigh
from .eigen import (DENSE_LIMIT, dense_modes, omega2_scale, sparse_lowest_modes, split_rigid,  # noqa: F401
                    verify_modes)
from .errors import FlexlvError
from .threads import blas_threads
from .vehicle import Vehicle

if TYPE_CHECKING:  # fem.assembly imports this module: no import of flexlv.fem at run time
    from .fem.assembly import PartsFE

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
#: (:data:`DENSE_LIMIT`, the size above which sparse Lanczos is used, lives in :mod:`flexlv.eigen`.)
#: Names of the rigid-body modes, in order.
RIGID_LABELS = ("rigid_axial", "rigid_transverse", "rigid_pitch")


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
        with blas_threads():
            basis = self._solve_modes(int(n_modes), float(rigid_tol))
        self._cache[key] = basis
        return basis

    def _solve_modes(self, n_modes: int, rigid_tol: float) -> ModalBasis:
        n = self.n_dofs
        what = f"{self.method} model ({n} DoFs)"
        rigid = self.rigid_body_modes()
        if n <= DENSE_LIMIT:
            full = ("eig",)
            if full not in self._cache:
                self._cache[full] = dense_modes(self.K, self.M)
            lam_all, vec_all = self._cache[full]
            lam, vec = lam_all[:n_modes], vec_all[:, :n_modes]
            lam_next = float(lam_all[n_modes]) if n_modes < n else None
        else:
            lam, vec = sparse_lowest_modes(self.K, self.M, n_modes, n_extra=1)
            lam_next = float(lam[n_modes]) if lam.size > n_modes else None
            lam, vec = lam[:n_modes], vec[:, :n_modes]
        lam, vec, n_rigid = split_rigid(lam, vec, self.M, rigid, rigid_tol * omega2_scale(self.K, self.M))
        verify_modes(self.K, self.M, lam, vec, n_rigid, what, lam_next=lam_next)
        labels = [f"mode{k + 1}" for k in range(lam.size)]
        if n_rigid == 3 and rigid is not None:
            labels[:3] = RIGID_LABELS
        return ModalBasis(freq_rad=np.sqrt(np.maximum(lam, 0.0)), shapes=vec, n_rigid=n_rigid,
                          rigid_tol=float(rigid_tol), labels=tuple(labels))

    @property
    def n_rigid(self) -> int:
        """Number of rigid-body modes (default tolerance)."""
        return self.modal_analysis(min(self.n_dofs, 10)).n_rigid

    def frequencies(self, n: int | None = None, rigid_tol: float = RIGID_TOL) -> np.ndarray:
        """Return the lowest ``n`` natural frequencies (Hz), rigid modes exactly 0.

        Parameters
        ----------
        n : int, optional
            How many (default: all for dense models, 60 for sparse ones; see
            :meth:`modal_analysis`).
        rigid_tol : float
            A mode is rigid when omega^2 < rigid_tol * max(K_ii / M_ii)
            (see :data:`RIGID_TOL`).

        Returns
        -------
        ndarray, shape (n,)
            Ascending natural frequencies (Hz).

        Raises
        ------
        FlexlvError
            If ``n`` is not an integer in [1, n_dofs], ``rigid_tol`` is not
            positive, or the eigen-solution fails its checks.

        Examples
        --------
        >>> import flexlv
        >>> from flexlv.fem.assembly import fem_model
        >>> fem_model(flexlv.paper_vehicle()).frequencies(5).round(4).tolist()   # Table 1: 0, 0, 0, 6.2575, 16.9951
        [0.0, 0.0, 0.0, 6.2575, 16.9951]
        """
        return self.modal_analysis(n, rigid_tol).natural_freq

    def modes(self, n: int | None = None, rigid_tol: float = RIGID_TOL) -> np.ndarray:
        """Return the lowest ``n`` mass-normalised mode shapes.

        Parameters
        ----------
        n : int, optional
            How many (default: all for dense models, 60 for sparse ones; see
            :meth:`modal_analysis`).
        rigid_tol : float
            A mode is rigid when omega^2 < rigid_tol * max(K_ii / M_ii)
            (see :data:`RIGID_TOL`).

        Returns
        -------
        ndarray, shape (n_dofs, n)
            Modes as columns in the model's coordinates, ``Phi^T M Phi = I``.

        Raises
        ------
        FlexlvError
            As :meth:`frequencies`.

        Examples
        --------
        >>> import flexlv, numpy as np
        >>> from flexlv.fem.assembly import fem_model
        >>> m = fem_model(flexlv.paper_vehicle())
        >>> Phi = m.modes(4)
        >>> Phi.shape, bool(np.allclose(Phi.T @ (m.M @ Phi), np.eye(4)))
        ((256, 4), True)
        """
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
        """Return the row vector that reads one displacement at one station from the model's coordinates.

        Parameters
        ----------
        quantity : str
            ``"w"`` (transverse displacement, m), ``"u"`` (axial
            displacement, m) or ``"theta"`` (rotation, rad).
        station : str or float
            A named station (``"nose"``, ``"cg"``, ...) or a bare ``z`` (m) on
            the main part.

        Returns
        -------
        ndarray, shape (n_dofs,)
            ``c`` with ``quantity`` at ``station`` = ``c @ q``.

        Raises
        ------
        FlexlvError
            If the quantity or station is unknown or ``z`` is off the main
            part.

        Examples
        --------
        >>> import flexlv
        >>> from flexlv.fem.assembly import fem_model
        >>> fem_model(flexlv.paper_vehicle()).output_matrix("w", "nose").shape
        (256,)
        """
        return self.parts.output_row(quantity, station) @ self.recovery

    def engine_loads(self) -> tuple[np.ndarray, tuple[str, ...]]:
        """Generalised load matrix ``B = R^T B_p`` of the engine thrust components.

        This is the paper's B-bar of Eq. (25) for a reduced model.
        """
        Bp, names = self.parts.engine_loads()
        return np.asarray(self.recovery.T @ Bp), names

    @property
    def B(self) -> np.ndarray:
        """Engine load matrix ``B = R^T B_p`` (n_dofs x 2 n_engines), unit thrust components.

        Columns in the order of :meth:`engine_loads` (``F1_lat, F1_ax, ...``).
        Dense for every model (the FEM's too: it has only 2 columns per engine,
        so a dense array costs less than its sparse ``M`` and ``K``).
        """
        return self.engine_loads()[0]

    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the columns of :attr:`B`."""
        return self.parts.engine_loads()[1]

    def damping_matrix(self, damping) -> Any:
        """Viscous damping matrix ``C`` (N s/m) in the model's coordinates.

        Parameters
        ----------
        damping : None, float, sequence of float, or Rayleigh
            The plant's damping specs (:func:`flexlv.damping.modal_damping_coefficients`):
            None (zero), one modal damping ratio for every elastic mode, one
            per elastic mode (``n_dofs - n_rigid`` of them), or
            ``Rayleigh(alpha, beta)``.

        Returns
        -------
        ndarray or scipy.sparse array
            Rayleigh: ``alpha M + beta K`` (sparse for the sparse FEM).
            Modal: ``C = M Phi diag(2 zeta_i omega_i) Phi^T M``, so that
            ``Phi^T C Phi = diag(2 zeta omega)`` with the rigid modes undamped.
            The modal form needs every mode, so it is built for dense models
            only (the reductions and FEMs up to ``DENSE_LIMIT`` DoFs); a sparse
            model accepts Rayleigh damping or None.
        """
        if damping is None:
            return sp.csr_array(self.M.shape) if sp.issparse(self.M) else np.zeros(self.M.shape)
        if isinstance(damping, Rayleigh):
            modal_damping_coefficients(np.zeros(1), 0, damping)  # validates alpha, beta
            C = damping.alpha * self.M + damping.beta * self.K
            return sp.csr_array(C) if sp.issparse(C) else C
        if self.n_dofs > DENSE_LIMIT:
            raise FlexlvError(
                f"modal damping needs all {self.n_dofs} modes of this {self.method} model (more than "
                f"{DENSE_LIMIT}): give Rayleigh(alpha, beta) damping, or use a reduced model")
        basis = self.modal_analysis(self.n_dofs)
        c = modal_damping_coefficients(basis.freq_rad, basis.n_rigid, damping)
        M = self.M.toarray() if sp.issparse(self.M) else np.asarray(self.M)
        MPhi = M @ basis.shapes
        C = (MPhi * c) @ MPhi.T
        return 0.5 * (C + C.T)

    def part_displacements(self, q: np.ndarray) -> np.ndarray:
        """Return the part-space displacements ``u = R q`` of model coordinates.

        Parameters
        ----------
        q : ndarray, shape (n_dofs,) or (n_dofs, k)
            Model coordinates (one column per sample or mode).

        Returns
        -------
        ndarray, shape (n_part_dofs,) or (n_part_dofs, k)
            Displacements (m) and rotations (rad) of every part's nodes, rows
            in part-space order (:meth:`PartsFE.dof_labels`).

        Examples
        --------
        >>> import flexlv, numpy as np
        >>> from flexlv.fem.assembly import fem_model
        >>> m = fem_model(flexlv.paper_vehicle())   # 264 part DoFs, 8 removed by the joints
        >>> m.part_displacements(np.zeros(m.n_dofs)).shape
        (264,)
        """
        return np.asarray(self.recovery @ q)
