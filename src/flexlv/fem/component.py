"""Finite-element model of one beam part (a substructure)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from ..errors import FlexlvError
from ..vehicle import Part
from .element import COMPONENTS, DOFS_PER_NODE, frame_element

__all__ = ["BeamComponent", "QUANTITIES"]

#: Output quantities and the node component each one interpolates.
QUANTITIES = ("w", "u", "theta")


@dataclass(frozen=True, eq=False)
class BeamComponent:
    """The FE model of one uniform :class:`~flexlv.vehicle.Part`.

    Attributes
    ----------
    part : Part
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

    @property
    def n_dofs(self) -> int:
        return self.part.n_dofs

    @property
    def node_z(self) -> np.ndarray:
        """Node stations (m)."""
        p = self.part
        return p.z_bottom_m + p.element_length_m * np.arange(p.n_nodes)

    def _assemble(self, which: int) -> sp.csr_array:
        p = self.part
        Ke, Me = frame_element(p.E_Pa, p.A_m2, p.I_m4, p.density_kg_m3, p.element_length_m)
        mat = (Ke, Me)[which]
        n_el = p.n_elements
        # element e couples DoFs 3e .. 3e+5: all elements are identical, so the
        # COO triplets are one tiled pattern.
        local = np.arange(6)
        starts = DOFS_PER_NODE * np.arange(n_el)
        idx = starts[:, None] + local[None, :]
        rows = np.repeat(idx, 6, axis=1).ravel()
        cols = np.tile(idx, (1, 6)).ravel()
        vals = np.tile(mat.ravel(), n_el)
        return sp.csr_array(sp.coo_array((vals, (rows, cols)), shape=(p.n_dofs, p.n_dofs)))

    @cached_property
    def K(self) -> sp.csr_array:
        return self._assemble(0)

    @cached_property
    def M(self) -> sp.csr_array:
        return self._assemble(1)

    def dof_idx(self, node_idx: int, component: str) -> int:
        """Index of DoF ``component`` (``"w"``, ``"u"`` or ``"theta"``) of node ``node_idx``."""
        return DOFS_PER_NODE * node_idx + COMPONENTS.index(component)

    def interpolation(self, z_m: float, quantity: str) -> tuple[np.ndarray, np.ndarray]:
        """DoF indices and weights giving ``quantity`` at station ``z_m``.

        ``w`` and ``theta`` use the element's Hermite cubic (theta = dw/dz),
        ``u`` its linear shape functions, so that stations between nodes are
        read exactly as the element represents them.

        Returns
        -------
        dof_idx : ndarray of int
        weights : ndarray of float
        """
        p = self.part
        if quantity not in QUANTITIES:
            raise FlexlvError(f"unknown quantity {quantity!r}; use one of {', '.join(QUANTITIES)}")
        if not p.contains(z_m):
            raise FlexlvError(
                f"station z = {z_m} m is outside part {p.name!r} [{p.z_bottom_m:g}, {p.z_top_m:g}] m"
            )
        l = p.element_length_m
        s = np.clip((z_m - p.z_bottom_m) / l, 0.0, p.n_elements)
        e = min(int(np.floor(s)), p.n_elements - 1)
        x = s - e  # local coordinate in [0, 1]
        n1, n2 = e, e + 1
        if quantity == "u":
            return (np.array([self.dof_idx(n1, "u"), self.dof_idx(n2, "u")]), np.array([1.0 - x, x]))
        idx = np.array([self.dof_idx(n1, "w"), self.dof_idx(n1, "theta"),
                        self.dof_idx(n2, "w"), self.dof_idx(n2, "theta")])
        if quantity == "w":
            weights = np.array([1 - 3 * x**2 + 2 * x**3, l * (x - 2 * x**2 + x**3),
                                3 * x**2 - 2 * x**3, l * (-x**2 + x**3)])
        else:  # theta = dw/dz
            weights = np.array([(-6 * x + 6 * x**2) / l, 1 - 4 * x + 3 * x**2,
                                (6 * x - 6 * x**2) / l, -2 * x + 3 * x**2])
        return idx, weights
