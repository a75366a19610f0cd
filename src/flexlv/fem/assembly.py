"""Assembly of the part FE models, joints by exact elimination, load and output maps.

All parts' DoFs stacked in vehicle order form the *part space* (264 DoFs for
the paper's vehicle).  Every structural model -- the assembled FEM and each
reduced model -- maps its own coordinates ``q`` into part space through its
recovery matrix, ``u = R q``; loads and outputs are defined once, in part
space, by :class:`PartsFE`, and carried to any model through ``R``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from ..errors import FlexlvError
from ..limits import check_mesh
from ..model import StructuralModel
from ..vehicle import Vehicle
from .component import BeamComponent
from .element import COMPONENTS, rigid_body_shapes

__all__ = ["PartsFE", "fem_model", "DOF_SUFFIX"]

#: Suffixes of the engine input components.
DOF_SUFFIX = {"lat": "w", "ax": "u"}


def _union_find_groups(n: int, pairs: list[tuple[int, int]]) -> np.ndarray:
    """Representative (smallest index) of each element's equality group."""
    parent = np.arange(n)

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in pairs:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    return np.array([find(i) for i in range(n)])


@dataclass(frozen=True, eq=False)
class PartsFE:
    """The FE models of all parts of a vehicle, and the maps shared by every model.

    Attributes
    ----------
    vehicle : Vehicle
    components : tuple of BeamComponent
        One per part, in vehicle order.
    offsets : ndarray of int
        ``offsets[i]`` is the first part-space index of part ``i``.
    """

    vehicle: Vehicle

    @cached_property
    def components(self) -> tuple[BeamComponent, ...]:
        v = self.vehicle
        return tuple(BeamComponent(p, v.lumped_masses_on(p.name), v.distributed_masses_on(p.name))
                     for p in v.parts)

    @cached_property
    def offsets(self) -> np.ndarray:
        return np.concatenate([[0], np.cumsum([c.n_dofs for c in self.components])])

    @property
    def n_dofs(self) -> int:
        """Number of part-space DoFs (sum over parts)."""
        return int(self.offsets[-1])

    @cached_property
    def M(self) -> sp.csr_array:
        """Block-diagonal part-space mass matrix (kg)."""
        return sp.csr_array(sp.block_diag([c.M for c in self.components], format="csr"))

    @cached_property
    def K(self) -> sp.csr_array:
        """Block-diagonal part-space stiffness matrix (N/m)."""
        return sp.csr_array(sp.block_diag([c.K for c in self.components], format="csr"))

    def part_idx(self, name: str) -> int:
        """Return the index of a part in vehicle order.

        Parameters
        ----------
        name : str
            Part name.

        Returns
        -------
        int
            Position of the part in ``vehicle.parts`` (and in
            :attr:`components`).

        Raises
        ------
        VehicleError
            If no part has that name (the message lists the valid names).

        Examples
        --------
        >>> import flexlv
        >>> PartsFE(flexlv.paper_vehicle()).part_idx("core")
        1
        """
        self.vehicle.part(name)  # raises with the list of valid names
        return self.vehicle.part_names.index(name)

    def part_slice(self, part_idx: int) -> slice:
        """Return the part-space index range of one part's DoFs.

        Parameters
        ----------
        part_idx : int
            Index of the part in vehicle order (:meth:`part_idx`).

        Returns
        -------
        slice
            ``offsets[part_idx]:offsets[part_idx + 1]``.

        Examples
        --------
        >>> import flexlv
        >>> PartsFE(flexlv.paper_vehicle()).part_slice(1)   # the core follows booster 1's 16 nodes
        slice(48, 216, None)
        """
        return slice(int(self.offsets[part_idx]), int(self.offsets[part_idx + 1]))

    def global_idx(self, part: str, node_idx: int, component: str) -> int:
        """Return the part-space index of one nodal DoF.

        Parameters
        ----------
        part : str
            Part name.
        node_idx : int
            Node index on the part, 0 at its bottom.
        component : str
            ``"w"``, ``"u"`` or ``"theta"``.

        Returns
        -------
        int
            Index of the DoF in part space.

        Raises
        ------
        VehicleError
            If the part is unknown.

        Examples
        --------
        >>> import flexlv
        >>> PartsFE(flexlv.paper_vehicle()).global_idx("core", 55, "theta")   # the core's last DoF
        215
        """
        i = self.part_idx(part)
        return int(self.offsets[i]) + self.components[i].dof_idx(node_idx, component)

    def dof_labels(self) -> tuple[str, ...]:
        """Labels ``part:node:component`` of every part-space DoF."""
        return tuple(f"{c.part.name}:{k}:{comp}" for c in self.components
                     for k in range(c.part.n_nodes) for comp in COMPONENTS)

    # ------------------------------------------------------------ interfaces
    @cached_property
    def joint_pairs(self) -> tuple[tuple[int, int], ...]:
        """Pairs of part-space DoFs that the joints make equal."""
        pairs = []
        for j in self.vehicle.joints:
            na = self.vehicle.part(j.part_a).node_at(j.z_m)
            nb = self.vehicle.part(j.part_b).node_at(j.z_m)
            for comp in j.shared_components:
                pairs.append((self.global_idx(j.part_a, na, comp), self.global_idx(j.part_b, nb, comp)))
        return tuple(pairs)

    @cached_property
    def representative(self) -> np.ndarray:
        """For each part-space DoF, the smallest DoF index it is joined to."""
        return _union_find_groups(self.n_dofs, list(self.joint_pairs))

    def interface_dofs(self, part_idx: int) -> np.ndarray:
        """Return the local indices of one part's DoFs that take part in a joint.

        Parameters
        ----------
        part_idx : int
            Index of the part in vehicle order (:meth:`part_idx`).

        Returns
        -------
        ndarray of int
            Ascending indices into the part's own DoF vector.

        Examples
        --------
        >>> import flexlv
        >>> PartsFE(flexlv.paper_vehicle()).interface_dofs(0).tolist()   # w, u at z = 1 m and 14 m
        [3, 4, 42, 43]
        """
        sl = self.part_slice(part_idx)
        joined = np.zeros(self.n_dofs, dtype=bool)
        for a, b in self.joint_pairs:
            joined[a] = joined[b] = True
        return np.flatnonzero(joined[sl])

    def constraint_matrix(self) -> sp.csr_array:
        """Signed Boolean C with C u = 0 the displacement compatibility.

        One row per independent equality: each joined DoF minus the
        representative of its group (so a DoF shared by three parts gives two
        rows, as in Eqs. 16-17 of the paper).
        """
        rep = self.representative
        members = np.flatnonzero(rep != np.arange(self.n_dofs))
        n_c = members.size
        rows = np.concatenate([np.arange(n_c), np.arange(n_c)])
        cols = np.concatenate([members, rep[members]])
        vals = np.concatenate([np.ones(n_c), -np.ones(n_c)])
        return sp.csr_array(sp.coo_array((vals, (rows, cols)), shape=(n_c, self.n_dofs)))

    @cached_property
    def independent_dofs(self) -> np.ndarray:
        """Part-space indices kept as independent DoFs of the assembled FEM."""
        return np.flatnonzero(self.representative == np.arange(self.n_dofs))

    def elimination_matrix(self) -> sp.csr_array:
        """Boolean L (part DoFs x independent DoFs) with u = L x satisfying every joint."""
        indep = self.independent_dofs
        col_of = -np.ones(self.n_dofs, dtype=int)
        col_of[indep] = np.arange(indep.size)
        cols = col_of[self.representative]
        return sp.csr_array(sp.coo_array((np.ones(self.n_dofs), (np.arange(self.n_dofs), cols)),
                                         shape=(self.n_dofs, indep.size)))

    # ------------------------------------------------------ loads and outputs
    def resolve_station(self, station: str | float) -> tuple[str, float, str]:
        """Resolve a named station, or a bare ``z`` on the main part, to a part and station.

        Parameters
        ----------
        station : str or float
            A station name of the vehicle (``cg`` included), or a ``z`` (m) on
            the main part given as a number or a numeric string.

        Returns
        -------
        part : str
            Part name.
        z_m : float
            Station (m).
        label : str
            The station's name, or ``"z<z>"`` (``%g``) for a bare ``z``.

        Raises
        ------
        VehicleError
            If a name is not a station of the vehicle.
        FlexlvError
            If a bare ``z`` lies outside the main part.

        Examples
        --------
        >>> import flexlv
        >>> pf = PartsFE(flexlv.paper_vehicle())
        >>> pf.resolve_station("nose"), pf.resolve_station(30.5)
        (('core', 55.0, 'nose'), ('core', 30.5, 'z30.5'))
        """
        v = self.vehicle
        if isinstance(station, str):
            try:
                z = float(station)
            except ValueError:
                s = v.station(station)
                return s.part, s.z_m, s.name
            station = z
        z = float(station)
        main = v.part(v.main_part)
        if not main.contains(z):
            raise FlexlvError(
                f"station z = {z:g} m is outside the vehicle's main part {main.name!r} "
                f"[{main.z_bottom_m:g}, {main.z_top_m:g}] m; give a z inside it or a named station "
                f"({', '.join(s.name for s in v.all_stations())})"
            )
        return main.name, z, f"z{z:g}"

    def output_row(self, quantity: str, station: str | float) -> np.ndarray:
        """Return the part-space row vector that reads one displacement at one station.

        Parameters
        ----------
        quantity : str
            ``"w"`` (m), ``"u"`` (m) or ``"theta"`` (rad).
        station : str or float
            As :meth:`resolve_station`.

        Returns
        -------
        ndarray, shape (n_dofs,)
            ``c`` with ``quantity`` at ``station`` = ``c @ u`` (the element's
            shape functions between nodes).

        Raises
        ------
        FlexlvError
            If the quantity or station is unknown or off the part.

        Examples
        --------
        Midway between two nodes ``w`` is the Hermite mean of the end values
        and rotations:

        >>> import flexlv, numpy as np
        >>> c = PartsFE(flexlv.paper_vehicle()).output_row("w", 30.5)
        >>> np.flatnonzero(c).tolist(), c[np.flatnonzero(c)].tolist()
        ([138, 140, 141, 143], [0.5, 0.125, 0.5, -0.125])
        """
        part, z, _ = self.resolve_station(station)
        return self._row_on_part(part, z, quantity)

    def engine_loads(self) -> tuple[np.ndarray, tuple[str, ...]]:
        """Unit-force load matrix of the engines' thrust components.

        Returns
        -------
        B : ndarray, shape (n_dofs, 2 * n_engines)
            Part-space load of a 1 N transverse (``<engine>_lat``) and axial
            (``<engine>_ax``) force at each engine's station (consistent
            nodal loads: the transpose of the interpolation).
        names : tuple of str
            ``("F1_lat", "F1_ax", "F2_lat", ...)``.
        """
        cols, names = [], []
        for e in self.vehicle.engines:
            for suffix, q in DOF_SUFFIX.items():
                cols.append(self._row_on_part(e.part, e.z_m, q))
                names.append(f"{e.name}_{suffix}")
        B = np.column_stack(cols) if cols else np.zeros((self.n_dofs, 0))
        return B, tuple(names)

    def _row_on_part(self, part: str, z_m: float, quantity: str) -> np.ndarray:
        i = self.part_idx(part)
        idx, weights = self.components[i].interpolation(z_m, quantity)
        row = np.zeros(self.n_dofs)
        row[self.offsets[i] + idx] = weights
        return row

    def rigid_body_shapes(self) -> np.ndarray:
        """Part-space rigid-body shapes: axial, transverse, pitch about the mass centre.

        Pitch by a small angle phi moves a point at station z by
        w = phi (z - z_cg) and rotates every section by theta = phi
        (:func:`~flexlv.fem.element.rigid_body_shapes`).
        """
        z_cg = self.vehicle.mass_centre_z_m
        return np.vstack([rigid_body_shapes(c.node_z, z_cg) for c in self.components])


def fem_model(vehicle: Vehicle):
    """The assembled finite-element model of a vehicle.

    Joints are applied by exact elimination of the shared DoFs: the model's
    coordinates are the independent part-space DoFs (256 for the paper's
    vehicle, from 264), ``M = L^T M_p L`` and ``K = L^T K_p L`` with the
    Boolean elimination matrix ``L`` as recovery matrix.

    Parameters
    ----------
    vehicle : Vehicle

    Returns
    -------
    StructuralModel
        With sparse ``M`` and ``K`` (kg, N/m), ``method="fem"``.

    Examples
    --------
    >>> import flexlv
    >>> fem = flexlv.fem_model(flexlv.paper_vehicle())
    >>> fem.n_dofs, fem.n_rigid
    (256, 3)
    >>> round(float(fem.frequencies(4)[3]), 2)
    6.26
    """
    check_mesh(vehicle)
    parts = PartsFE(vehicle)
    L = parts.elimination_matrix()
    M = sp.csr_array(L.T @ parts.M @ L)
    K = sp.csr_array(L.T @ parts.K @ L)
    labels = tuple(np.array(parts.dof_labels())[parts.independent_dofs])
    return StructuralModel(M=M, K=K, recovery=L, parts=parts, method="fem",
                           coordinate_labels=labels,
                           details={"part_dofs": parts.n_dofs, "eliminated_dofs": parts.n_dofs - L.shape[1]})
