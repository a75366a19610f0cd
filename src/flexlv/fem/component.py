"""Finite-element model of one beam part (a substructure), with its added masses."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from ..errors import FlexlvError
from ..vehicle import DistributedMass, LumpedMass, Part
from .element import (COMPONENTS, DOFS_PER_NODE, frame_element, line_mass_matrices, point_mass_matrix,
                      rigid_body_shapes, shape_functions)

__all__ = ["BeamComponent", "QUANTITIES"]

#: Output quantities and the node component each one interpolates.
QUANTITIES = ("w", "u", "theta")
_EL = 2 * DOFS_PER_NODE  # DoFs per element


def _coo(mats: np.ndarray, elems: np.ndarray, n: int) -> sp.coo_array:
    """Sparse sum of 6x6 element matrices ``mats[k]`` placed on elements ``elems[k]``."""
    idx = DOFS_PER_NODE * elems[:, None] + np.arange(_EL)[None, :]
    rows = np.repeat(idx, _EL, axis=1).ravel()
    cols = np.tile(idx, (1, _EL)).ravel()
    return sp.coo_array((mats.reshape(len(elems), -1).ravel(), (rows, cols)), shape=(n, n))


@dataclass(frozen=True, eq=False)
class BeamComponent:
    """The FE model of one :class:`~flexlv.vehicle.Part` (uniform or stepped) and the masses it carries.

    Attributes
    ----------
    part : Part
    lumped_masses, distributed_masses : tuple
        The vehicle's added masses on this part (``Vehicle.lumped_masses_on``).
    rotary_inertia : bool
        Include the sections' consistent rotary inertia (the paper's element;
        off only for Euler-Bernoulli checks).
    K, M : scipy.sparse.csr_array, shape (n_dofs, n_dofs)
        Stiffness (N/m) and consistent mass (kg) matrices, DoFs ordered node
        by node as (w, u, theta).

    Examples
    --------
    >>> import flexlv
    >>> core = BeamComponent(flexlv.paper_vehicle().part("core"))
    >>> core.n_dofs, core.dof_idx(14, "w")
    (168, 42)
    """

    part: Part
    lumped_masses: tuple[LumpedMass, ...] = ()
    distributed_masses: tuple[DistributedMass, ...] = ()
    rotary_inertia: bool = True

    @property
    def n_dofs(self) -> int:
        return self.part.n_dofs

    @property
    def node_z(self) -> np.ndarray:
        """Node stations (m)."""
        return self.part.node_stations_m

    def _structural(self, which: int) -> sp.coo_array:
        p = self.part
        blocks, first = [], 0
        for s in p.sections:
            mats = frame_element(s.E_Pa, s.A_m2, s.I_m4, s.density_kg_m3, s.element_length_m,
                                 rotary_inertia=self.rotary_inertia)
            # all elements of a segment are identical: one tiled pattern
            elems = first + np.arange(s.n_elements)
            blocks.append(_coo(np.broadcast_to(mats[which], (s.n_elements, _EL, _EL)), elems, p.n_dofs))
            first += s.n_elements
        return blocks[0] if len(blocks) == 1 else sum(blocks[1:], blocks[0])

    def _added_mass(self) -> sp.coo_array | None:
        z = self.node_z
        l_el = np.diff(z)
        n = self.n_dofs
        parts = []
        for d in self.distributed_masses:
            lo = max(0, int(np.searchsorted(z, d.z_from_m, side="right")) - 1)
            hi = min(l_el.size, int(np.searchsorted(z, d.z_to_m, side="left")))
            elems = np.arange(lo, hi)
            x0 = np.clip((d.z_from_m - z[elems]) / l_el[elems], 0.0, 1.0)
            x1 = np.clip((d.z_to_m - z[elems]) / l_el[elems], 0.0, 1.0)
            keep = x1 > x0
            elems, x0, x1 = elems[keep], x0[keep], x1[keep]
            if elems.size:
                parts.append(_coo(line_mass_matrices(d.mass_per_length_kg_m, l_el[elems], x0, x1), elems, n))
        for m in self.lumped_masses:
            e, x = self._locate(m.z_m)
            parts.append(_coo(point_mass_matrix(m.mass_kg, m.pitch_inertia_kg_m2, l_el[e], x)[None], np.array([e]), n))
        if not parts:
            return None
        return sum(parts[1:], parts[0])

    @cached_property
    def K(self) -> sp.csr_array:
        return sp.csr_array(self._structural(0))

    @cached_property
    def M(self) -> sp.csr_array:
        M = self._structural(1)
        added = self._added_mass()
        return sp.csr_array(M if added is None else M + added)

    def dof_idx(self, node_idx: int, component: str) -> int:
        """Return the index of one nodal DoF in the component's DoF vector.

        Parameters
        ----------
        node_idx : int
            Node index, 0 at the bottom of the part.
        component : str
            ``"w"``, ``"u"`` or ``"theta"`` (a ValueError otherwise).

        Returns
        -------
        int
            ``3 * node_idx`` plus 0, 1 or 2 for ``w``, ``u``, ``theta``.

        Examples
        --------
        >>> import flexlv
        >>> BeamComponent(flexlv.paper_vehicle().part("core")).dof_idx(2, "u")
        7
        """
        return DOFS_PER_NODE * node_idx + COMPONENTS.index(component)

    def _locate(self, z_m: float) -> tuple[int, float]:
        """Element containing ``z_m`` and the local coordinate there (works on non-uniform meshes)."""
        z = self.node_z
        n_el = z.size - 1
        e = int(np.clip(np.searchsorted(z, z_m, side="right") - 1, 0, n_el - 1))
        x = float(np.clip((z_m - z[e]) / (z[e + 1] - z[e]), 0.0, 1.0))
        return e, x

    def interpolation(self, z_m: float, quantity: str) -> tuple[np.ndarray, np.ndarray]:
        """DoF indices and weights giving ``quantity`` at station ``z_m``.

        ``w`` and ``theta`` use the element's Hermite cubic (theta = dw/dz),
        ``u`` its linear shape functions, so that stations between nodes are
        read exactly as the element represents them.

        Parameters
        ----------
        z_m : float
            Station (m) on the part (ends included).
        quantity : str
            ``"w"`` (m), ``"u"`` (m) or ``"theta"`` (rad).

        Returns
        -------
        dof_idx : ndarray of int
            Indices (into the component's DoFs) of the element's DoFs that
            carry ``quantity``: 4 for ``w`` and ``theta``, 2 for ``u``.
        weights : ndarray of float
            Shape-function values there: ``quantity = weights @ u[dof_idx]``.

        Raises
        ------
        FlexlvError
            If ``quantity`` is unknown or ``z_m`` is outside the part.

        Examples
        --------
        >>> import flexlv
        >>> idx, wts = BeamComponent(flexlv.paper_vehicle().part("core")).interpolation(30.5, "u")
        >>> idx.tolist(), wts.tolist()                  # linear: half of each end of element 30
        ([91, 94], [0.5, 0.5])
        """
        p = self.part
        if quantity not in QUANTITIES:
            raise FlexlvError(f"unknown quantity {quantity!r}; use one of {', '.join(QUANTITIES)}")
        if not p.contains(z_m):
            raise FlexlvError(
                f"station z = {z_m} m is outside part {p.name!r} [{p.z_bottom_m:g}, {p.z_top_m:g}] m"
            )
        e, x = self._locate(z_m)
        row = shape_functions(x, self.node_z[e + 1] - self.node_z[e])[QUANTITIES.index(quantity)]
        cols = np.array([1, 4]) if quantity == "u" else np.array([0, 2, 3, 5])
        return DOFS_PER_NODE * e + cols, row[cols]

    # ------------------------------------------------------------ rigid body
    @cached_property
    def mass_kg(self) -> float:
        """Total mass from the mass matrix (kg): structure plus added masses."""
        r = rigid_body_shapes(self.node_z, 0.0)[:, 1]
        return float(r @ (self.M @ r))

    @cached_property
    def mass_centre_z_m(self) -> float:
        """Station of the component's mass centre (m), from its mass matrix."""
        r = rigid_body_shapes(self.node_z, 0.0)
        return float(r[:, 1] @ (self.M @ r[:, 2])) / self.mass_kg

    def rigid_body_modes(self) -> np.ndarray:
        """Mass-normalised, mutually M-orthogonal rigid modes: axial, transverse, pitch about the mass centre.

        Returns
        -------
        ndarray, shape (n_dofs, 3)
        """
        r = rigid_body_shapes(self.node_z, self.mass_centre_z_m)
        return r / np.sqrt(np.einsum("ij,ij->j", r, self.M @ r))
