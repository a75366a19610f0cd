"""Section loads (bending moment, shear, axial force) along every part, from a modal response.

Two methods recover the loads at the nodes of each part (``docs/loads.md``):

* ``"mode-displacement"``: the element end forces of the retained elastic
  modes, ``K_e u_e`` of the element just above the station, plus that one
  element's own inertia ``M_e a_e`` (its fixed-end term, so that both methods
  tend to the same finite-element section load);
* ``"mode-acceleration"`` (force summation): the applied forces minus the
  inertia forces (rigid body plus retained elastic modes) summed over the
  free body above the station, with the joint forces that the part's equation
  of motion gives at its interfaces, evaluated with the mode-acceleration
  displacement (inertia-relief static response plus the modal acceleration
  correction).  ``route="element-stiffness"`` gives the same loads as
  ``K_e u_MA`` (the classic mode-acceleration form): a second route, for
  checks.

Both are linear in the applied forces ``F`` and the elastic modal
coordinates: a :class:`LoadTransformation` holds the load transformation
matrices (pyyeti's LTMs) so that ``loads = F_ltm @ F + acc @ eta_ddot + vel @
eta_dot + disp @ eta``.

Sign convention: at a station z of a part, the loads are those that the part
below the cut (z' <= z, the station's own node included) exerts on the part
above it (z' > z): shear ``V`` along +w (N), axial force ``N`` along +u (N),
bending moment ``M`` about the cut in the +theta sense (N m).  Nodal loads at
the station's node (a point force, a joint force, a lumped mass on the node)
belong to the lower side; the top node of a part therefore carries no load.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import control
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .damping import modal_damping_coefficients
from .errors import FlexlvError, check_int_range
from .fem.component import BeamComponent
from .fem.element import (DOFS_PER_NODE, frame_element, line_mass_matrices, point_mass_matrix,
                          rigid_body_shapes)
from .model import StructuralModel
from .vehicle.parts import NODE_TOL

__all__ = ["gimbal_force_convergence", "LoadTransformation", "LoadHistory", "LoadEnvelope", "ModeConvergence", "load_transformation",
           "load_history", "section_loads", "static_section_loads", "load_envelope", "mode_convergence",
           "point_force", "line_force", "LineForce", "load_label", "METHODS", "QUANTITIES", "LOAD_UNITS"]

#: Load recovery methods (the names of issue 15).
METHODS = ("mode-displacement", "mode-acceleration")
#: Routes of the mode-acceleration method (equal for the FEM to round-off).
_ROUTES = ("force-summation", "element-stiffness")
#: Section load quantities: bending moment, shear force, axial force.
QUANTITIES = ("M", "V", "N")
LOAD_UNITS = {"M": "N m", "V": "N", "N": "N"}
#: Row of the element end force (w, u, theta order) and rigid shape (axial, transverse, pitch) of each quantity.
_END_ROW = {"V": 0, "N": 1, "M": 2}
_RIGID_COL = {"N": 0, "V": 1, "M": 2}


def load_label(quantity: str, part: str, z_m: float) -> str:
    """Signal name of a section load: ``M_core_z10``, ``V_booster1_z3p5``.

    Parameters
    ----------
    quantity : str
        ``"M"``, ``"V"`` or ``"N"``.
    part : str
        Part name.
    z_m : float
        Station (m); a decimal point is spelled ``p`` (python-control refuses ``.``).

    Returns
    -------
    str

    Examples
    --------
    >>> load_label("M", "core", 10.0), load_label("V", "booster1", 3.5)
    ('M_core_z10', 'V_booster1_z3p5')
    """
    return f"{quantity}_{part}_z{z_m:g}".replace(".", "p")


def _dense(A) -> np.ndarray:
    return np.asarray(A.toarray() if sp.issparse(A) else A, dtype=float)


# ----------------------------------------------------------------- element data
def _element_matrices(comp: BeamComponent) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and mass of every element of a part, (n_el, 6, 6) each.

    The added masses are split element by element as the component builds them;
    a lumped mass on a node belongs to the element below that node (the lower
    side of a cut there), one on the bottom node to no element.
    """
    p = comp.part
    z = comp.node_z
    l_el = np.diff(z)
    n_el = l_el.size
    Ke = np.zeros((n_el, 6, 6))
    Me = np.zeros((n_el, 6, 6))
    first = 0
    for s in p.sections:
        K, M = frame_element(s.E_Pa, s.A_m2, s.I_m4, s.density_kg_m3, s.element_length_m,
                             rotary_inertia=comp.rotary_inertia)
        Ke[first:first + s.n_elements] = K
        Me[first:first + s.n_elements] = M
        first += s.n_elements
    for d in comp.distributed_masses:
        lo = max(0, int(np.searchsorted(z, d.z_from_m, side="right")) - 1)
        hi = min(n_el, int(np.searchsorted(z, d.z_to_m, side="left")))
        elems = np.arange(lo, hi)
        x0 = np.clip((d.z_from_m - z[elems]) / l_el[elems], 0.0, 1.0)
        x1 = np.clip((d.z_to_m - z[elems]) / l_el[elems], 0.0, 1.0)
        keep = x1 > x0
        if keep.any():
            Me[elems[keep]] += line_mass_matrices(d.mass_per_length_kg_m, l_el[elems[keep]], x0[keep], x1[keep])
    tol = NODE_TOL * max(p.length_m, 1.0)
    for m in comp.lumped_masses:
        on_node = np.flatnonzero(np.abs(z - m.z_m) <= tol)
        if on_node.size:
            k = int(on_node[0])
            if k == 0:
                continue  # on the bottom node: below every cut of the part
            Me[k - 1] += point_mass_matrix(m.mass_kg, m.pitch_inertia_kg_m2, l_el[k - 1], 1.0)
        else:
            e = int(np.clip(np.searchsorted(z, m.z_m, side="right") - 1, 0, n_el - 1))
            Me[e] += point_mass_matrix(m.mass_kg, m.pitch_inertia_kg_m2, l_el[e], (m.z_m - z[e]) / l_el[e])
    return Ke, Me


def _bottom_node_mass(comp: BeamComponent) -> np.ndarray:
    """(3, 3) mass of the lumped masses on a part's bottom node."""
    z = comp.node_z
    tol = NODE_TOL * max(comp.part.length_m, 1.0)
    out = np.zeros((3, 3))
    for m in comp.lumped_masses:
        if abs(m.z_m - z[0]) <= tol:
            out += point_mass_matrix(m.mass_kg, m.pitch_inertia_kg_m2, z[1] - z[0], 0.0)[:3, :3]
    return out


def _check_mass_split(comp: BeamComponent, Me: np.ndarray) -> None:
    """The element masses (and the bottom node's lumped masses) must sum to the part's mass matrix."""
    n_el = Me.shape[0]
    idx = DOFS_PER_NODE * np.arange(n_el)[:, None] + np.arange(6)[None, :]
    rows = np.repeat(idx, 6, axis=1).ravel()
    cols = np.tile(idx, (1, 6)).ravel()
    total = sp.coo_array((Me.reshape(n_el, -1).ravel(), (rows, cols)), shape=(comp.n_dofs,) * 2).tocsr()
    bottom = sp.coo_array(_bottom_node_mass(comp), shape=(3, 3))
    total = total + sp.block_diag([bottom, sp.csr_array((comp.n_dofs - 3, comp.n_dofs - 3))])
    diff = abs(sp.csr_array(total) - sp.csr_array(comp.M)).max()
    if diff > 1e-12 * abs(comp.M).max():
        raise FlexlvError(f"internal: the element mass split of part {comp.part.name!r} does not sum to its "
                          f"mass matrix (difference {diff:.3g} kg)")


def _end_forces(G: np.ndarray) -> np.ndarray:
    """(n_nodes, 3, c): the bottom-node rows (w, u, theta) of each element's force, zero at the top node."""
    out = np.zeros((G.shape[0] + 1, 3, G.shape[2]))
    out[:-1] = G[:, :3]
    return out


def _nodal_resultants(G: np.ndarray, z: np.ndarray) -> np.ndarray:
    """(n_nodes, 3, c): resultant (axial, transverse, moment about z_k) of the nodal loads strictly above each node k."""
    Gn = np.asarray(G).reshape(z.size, DOFS_PER_NODE, -1)
    parts = np.stack([Gn[:, 1], Gn[:, 0], z[:, None] * Gn[:, 0] + Gn[:, 2]], axis=1)   # N, T, moment about 0
    above = np.zeros_like(parts)
    above[:-1] = np.cumsum(parts[::-1], axis=0)[::-1][1:]
    above[:, 2] -= z[:, None] * above[:, 1]
    return above


def _element_resultants(Ge: np.ndarray, z: np.ndarray) -> np.ndarray:
    """(n_nodes, 3, c): resultant (axial, transverse, moment about z_k) of the element forces of elements e >= k."""
    parts = np.stack([Ge[:, 1] + Ge[:, 4], Ge[:, 0] + Ge[:, 3],
                      z[:-1, None] * Ge[:, 0] + z[1:, None] * Ge[:, 3] + Ge[:, 2] + Ge[:, 5]], axis=1)
    above = np.zeros((z.size,) + parts.shape[1:])
    above[:-1] = np.cumsum(parts[::-1], axis=0)[::-1]
    above[:, 2] -= z[:, None] * above[:, 1]
    return above


# ----------------------------------------------------------------- stations
def _node_of(comp: BeamComponent, z_m: float) -> int:
    z = comp.node_z
    k = int(np.argmin(np.abs(z - z_m)))
    if abs(z[k] - z_m) > NODE_TOL * max(comp.part.length_m, 1.0):
        below = z[z <= z_m]
        above = z[z >= z_m]
        near = ", ".join(f"{v:g}" for v in (below[-1:].tolist() + above[:1].tolist()))
        raise FlexlvError(f"load station z = {z_m:g} m on part {comp.part.name!r} is not a node: section loads "
                          f"are recovered at nodes; use a node station (nearest: {near} m) or refine the mesh")
    return k


def _stations(model: StructuralModel, parts, stations) -> list[tuple[int, int]]:
    """(part index, node index) of every station, in order."""
    pf = model.parts
    if stations is not None:
        if parts is not None:
            raise FlexlvError("give parts= (every node of those parts) or stations= ((part, z_m) pairs), not both")
        out = []
        for item in stations:
            try:
                part, z = item
                z = float(z)
            except (TypeError, ValueError):
                raise FlexlvError(f"stations must be (part, z_m) pairs, got {item!r}") from None
            i = pf.part_idx(part)
            out.append((i, _node_of(pf.components[i], z)))
        if not out:
            raise FlexlvError("stations is empty; give at least one (part, z_m) pair")
        return out
    names = pf.vehicle.part_names if parts is None else ([parts] if isinstance(parts, str) else list(parts))
    if not names:
        raise FlexlvError("parts is empty; give at least one part name")
    out = []
    for name in names:
        i = pf.part_idx(name)
        out += [(i, k) for k in range(pf.components[i].part.n_nodes)]
    return out


# ----------------------------------------------------------------- inputs
def point_force(model: StructuralModel, part: str, z_m: float, component: str = "w") -> np.ndarray:
    """Part-space load vector of a unit point force (or moment) at a station of a part.

    Parameters
    ----------
    model : StructuralModel
    part : str
        Part name.
    z_m : float
        Station (m) on the part; between nodes the force is spread by the
        element's shape functions (consistent nodal loads).
    component : str
        ``"w"`` transverse force, ``"u"`` axial force (N), ``"theta"`` moment (N m).

    Returns
    -------
    ndarray, shape (n_part_dofs,)

    Examples
    --------
    >>> import flexlv
    >>> f = point_force(flexlv.fem_model(flexlv.example_vehicle("single_beam")), "beam", 30.0)
    >>> int(f.argmax()), float(f.sum())
    (90, 1.0)
    """
    pf = model.parts
    i = pf.part_idx(part)
    idx, wts = pf.components[i].interpolation(float(z_m), component)
    out = np.zeros(pf.n_dofs)
    out[pf.offsets[i] + idx] = wts
    return out


@dataclass(frozen=True, eq=False)
class LineForce:
    """A distributed force as element loads: consistent nodal loads kept element by element.

    Kept per element so that a cut at a node takes the share of the element
    above it (a plain nodal vector puts the whole nodal load on the lower
    side: an O(element length) error for a distributed load).  Sums and
    scalings (``f1 + f2``, ``2.0 * f``) give LineForces.

    Attributes
    ----------
    element_loads : dict part index -> ndarray (n_elements, 6)
        Consistent element loads (N, N m) in ``[w1, u1, theta1, w2, u2, theta2]`` order.
    vector : ndarray (n_part_dofs,)
        Their assembled part-space nodal load.
    """

    element_loads: dict
    vector: np.ndarray

    def __add__(self, other: "LineForce") -> "LineForce":
        if not isinstance(other, LineForce):
            return NotImplemented
        loads = {k: v.copy() for k, v in self.element_loads.items()}
        for k, v in other.element_loads.items():
            loads[k] = loads[k] + v if k in loads else v.copy()
        return LineForce(loads, self.vector + other.vector)

    def __mul__(self, scale: float) -> "LineForce":
        return LineForce({k: float(scale) * v for k, v in self.element_loads.items()}, float(scale) * self.vector)

    __rmul__ = __mul__


def line_force(model: StructuralModel, part: str, z_from_m: float, z_to_m: float, force_per_length_N_m=1.0,
               component: str = "w") -> LineForce:
    """Consistent part-space load vector of a distributed force over a stretch of a part.

    ``int N^T q(z) dz`` over ``[z_from_m, z_to_m]`` with ``q`` constant or
    varying linearly between its two end values, integrated exactly (Gauss):
    the nodal loads of an aerodynamic normal-force distribution, say.

    Parameters
    ----------
    model : StructuralModel
    part : str
        Part name.
    z_from_m, z_to_m : float
        The stretch (m), inside the part, ``z_from_m < z_to_m``.
    force_per_length_N_m : float or (float, float)
        ``q`` (N/m), or its values at ``z_from_m`` and ``z_to_m``.
    component : {"w", "u"}
        Transverse or axial force.

    Returns
    -------
    LineForce
        Give it as an input in ``forces={name: line_force(...)}``.

    Examples
    --------
    >>> import flexlv
    >>> f = line_force(flexlv.fem_model(flexlv.example_vehicle("single_beam")), "beam", 0.0, 30.0, 2.0)
    >>> round(float(f.vector[0::3].sum()), 9)     # the resultant: 2 N/m over 30 m
    60.0
    """
    from .fem.element import GAUSS_POINTS, shape_functions
    if component not in ("w", "u"):
        raise FlexlvError(f"line_force component must be 'w' or 'u', got {component!r}")
    pf = model.parts
    i = pf.part_idx(part)
    comp = pf.components[i]
    p = comp.part
    z0, z1 = float(z_from_m), float(z_to_m)
    if not (p.contains(z0) and p.contains(z1) and z0 < z1):
        raise FlexlvError(f"line_force stretch [{z0:g}, {z1:g}] m must be increasing and inside part {part!r} "
                          f"[{p.z_bottom_m:g}, {p.z_top_m:g}] m")
    # other shapes were numpy's broadcast ValueError, a traceback (found by the mutation triage)
    if np.ndim(force_per_length_N_m) and np.shape(force_per_length_N_m) not in ((1,), (2,)):  # pragma: no mutate
        raise FlexlvError(f"force_per_length_N_m must be a finite number or two (N/m), "  # pragma: no mutate
                          f"got {force_per_length_N_m!r}")  # pragma: no mutate
    q = np.broadcast_to(np.asarray(force_per_length_N_m, dtype=float), (2,)) if np.ndim(force_per_length_N_m) \
        else np.array([float(force_per_length_N_m)] * 2)
    if q.shape != (2,) or not np.all(np.isfinite(q)):
        raise FlexlvError(f"force_per_length_N_m must be a finite number or two (N/m), got {force_per_length_N_m!r}")
    z = comp.node_z
    row = ("w", "u").index(component)
    g, gw = np.polynomial.legendre.leggauss(GAUSS_POINTS)
    elem = np.zeros((z.size - 1, 6))
    for e in range(z.size - 1):
        a, b = max(z0, z[e]), min(z1, z[e + 1])
        if b <= a:
            continue
        l = z[e + 1] - z[e]
        zg = a + (b - a) * (g + 1) / 2
        qg = q[0] + (q[1] - q[0]) * (zg - z0) / (z1 - z0)
        N = shape_functions((zg - z[e]) / l, l)[:, row, :]          # (n_gauss, 6)
        elem[e] = (b - a) / 2 * (gw * qg) @ N
    out = np.zeros(pf.n_dofs)
    out[pf.part_slice(i)] = _assemble_vector(elem, comp.n_dofs)
    return LineForce({i: elem}, out)


def _assemble_vector(elem: np.ndarray, n_dofs: int, first: int = 0) -> np.ndarray:
    out = np.zeros(n_dofs)
    for e in range(first, elem.shape[0]):
        out[DOFS_PER_NODE * e:DOFS_PER_NODE * e + 6] += elem[e]
    return out


def _input_loads(model: StructuralModel, inputs, forces) -> tuple[np.ndarray, tuple[str, ...], list]:
    """Part-space load matrix (n_part_dofs, n_inputs), the input names, and each input's element loads (or {})."""
    pf = model.parts
    Bp, names = pf.engine_loads()
    cols = {n: Bp[:, k] for k, n in enumerate(names)}
    if model.vehicle.engines:
        cols["delta"] = sum(e.thrust_N * cols[f"{e.name}_lat"] for e in model.vehicle.engines)
    if inputs is None:
        inputs = list(names) if forces is None else []
    elif isinstance(inputs, str):
        inputs = [inputs]
    out_cols, out_names, out_elem = [], [], []
    for n in inputs:
        if n not in cols:
            raise FlexlvError(f"unknown load input {n!r}; valid inputs: {', '.join(cols) or '(none)'}, "
                              f"or give your own part-space vectors as forces={{name: vector}}")
        out_cols.append(cols[n])
        out_names.append(n)
        out_elem.append({})
    for n, v in (forces or {}).items():
        out_elem.append(v.element_loads if isinstance(v, LineForce) else {})
        v = np.asarray(v.vector if isinstance(v, LineForce) else v, dtype=float)
        if v.shape != (pf.n_dofs,) or not np.all(np.isfinite(v)):
            raise FlexlvError(f"forces[{n!r}] must be a finite part-space vector of {pf.n_dofs} values "
                              f"(flexlv.loads.point_force builds one) or a LineForce, got shape {v.shape}")
        if n in out_names:
            raise FlexlvError(f"forces[{n!r}] repeats an input name; give each input once")
        out_cols.append(v)
        out_names.append(str(n))
    if not out_cols:
        raise FlexlvError("no load input: give inputs=[...] (engine components or 'delta') or forces={name: vector}")
    return np.column_stack(out_cols), tuple(out_names), out_elem


# ----------------------------------------------------------------- model pieces
def _rigid_modes(model: StructuralModel) -> np.ndarray:
    Tg = model.rigid_body_modes()
    if Tg is None:  # a model without the vehicle's rigid motions: its eigen-solution's rigid modes
        basis = model.modal_analysis(min(model.n_dofs, 10))
        Tg = basis.shapes[:, :basis.n_rigid]
    return np.asarray(Tg)


def _inertia_relief_static(model: StructuralModel, Tg: np.ndarray, B: np.ndarray) -> np.ndarray:
    """x with K x = P b, x M-orthogonal to the rigid modes, for every column b of B (a saddle-point solve)."""
    M, K = model.M, model.K
    MTg = np.asarray(M @ Tg)
    Pb = B - MTg @ (Tg.T @ B)
    n, r = model.n_dofs, Tg.shape[1]
    rhs = np.vstack([Pb, np.zeros((r, B.shape[1]))])
    if sp.issparse(K):
        A = sp.bmat([[sp.csc_array(K), sp.csc_array(MTg)], [sp.csc_array(MTg.T), None]], format="csc")
        x = spla.splu(A).solve(rhs)
    else:
        A = np.block([[np.asarray(K), MTg], [MTg.T, np.zeros((r, r))]])
        x = sla.solve(A, rhs)
    return np.asarray(x)[:n]


def _joint_forces(pf, U: np.ndarray, A: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Part-space joint forces on every part, one column per (U, A, F) column.

    From the parts' equations of motion, ``lambda = K_p u + M_p a - f`` at the
    interface DoFs, written ``lambda = C^T t`` (action equals reaction).  For
    a reduced model the part equations hold only in the reduced sense, so
    ``t`` is then corrected (least change) until every part's free body is
    in equilibrium with its own applied and inertia forces; for the FEM the
    correction is round-off.  A statically determinate joint force (the
    lateral hinge forces of a booster) is then exact whatever the model.
    """
    C = pf.constraint_matrix()
    if C.shape[0] == 0:
        return np.zeros_like(F, dtype=float)
    res = pf.K @ U + pf.M @ A - F
    CC = (C @ C.T).toarray()
    t = np.linalg.solve(CC, C @ res)
    blocks = []
    for i, comp in enumerate(pf.components):
        row = np.zeros((3, pf.n_dofs))
        row[:, pf.part_slice(i)] = rigid_body_shapes(comp.node_z, 0.0).T
        blocks.append(row)
    Rb = np.vstack(blocks)                          # rigid resultants of each part (about z = 0)
    E = np.asarray((C @ Rb.T).T)                    # Rb C^T
    e = -Rb @ (F - pf.M @ A)
    # the vehicle's own equilibrium makes three rows redundant: a least-squares (minimum-norm) correction
    t = t + np.linalg.lstsq(E, e - E @ t, rcond=1e-10)[0]
    return np.asarray(C.T @ t)


@dataclass(frozen=True, eq=False)
class LoadTransformation:
    """Load transformation matrices: section loads from forces and modal coordinates.

    ``loads = F @ f + acc @ eta_ddot + vel @ eta_dot + disp @ eta`` with
    ``f`` the input forces (``input_names``, N) and ``eta`` the retained
    elastic modal coordinates (mass-normalised modes ``mode_labels``).  The
    rigid-body accelerations are those of the free vehicle under ``f``
    (inside ``F``); the modal damping force of a mode is distributed like its
    inertia (``vel = acc * damp``).

    Attributes
    ----------
    method : str
        ``"mode-displacement"`` or ``"mode-acceleration"``.
    route : str
        ``"force-summation"`` or ``"element-stiffness"`` (mode acceleration),
        ``"element-stiffness"`` for mode displacement.
    model_method : str
        The structural model's method (``"fem"``, ``"double-compatible"``...).
    labels : tuple of str
        One per load row: ``M_core_z10`` (:func:`load_label`).
    quantity, part : tuple of str
        Per row: ``"M"``, ``"V"`` or ``"N"``; the part name.
    z_m : ndarray
        Per row: the station (m).
    input_names, mode_labels : tuple of str
    freq_rad, damp : ndarray (n_modes,)
        Retained elastic modes' frequencies (rad/s) and damping coefficients 2 zeta omega (1/s).
    modal_force : ndarray (n_modes, n_inputs)
        ``Phi_e^T B``: the modal force per unit input.
    F, acc, vel, disp : ndarray
        (n_loads, n_inputs) and (n_loads, n_modes) each; units N or N m per unit input / modal coordinate.
    """

    method: str
    route: str
    model_method: str
    labels: tuple[str, ...]
    quantity: tuple[str, ...]
    part: tuple[str, ...]
    z_m: np.ndarray
    input_names: tuple[str, ...]
    mode_labels: tuple[str, ...]
    freq_rad: np.ndarray
    damp: np.ndarray
    modal_force: np.ndarray
    F: np.ndarray
    acc: np.ndarray
    vel: np.ndarray
    disp: np.ndarray

    @property
    def n_loads(self) -> int:
        return len(self.labels)

    @property
    def n_modes(self) -> int:
        return self.freq_rad.size

    @cached_property
    def _row_of(self) -> dict:
        return {n: k for k, n in enumerate(self.labels)}

    def index(self, labels) -> np.ndarray:
        """Row indices of load labels.

        Parameters
        ----------
        labels : str or sequence of str
            Load labels (``M_core_z10``); ``z10.5`` is accepted for ``z10p5``.

        Returns
        -------
        ndarray of int
        """
        labels = [labels] if isinstance(labels, str) else list(labels)
        out = []
        for n in labels:
            key = n.replace(".", "p")
            if key not in self._row_of:
                raise FlexlvError(f"unknown load {n!r}; loads are <M|V|N>_<part>_z<station> at the nodes, "
                                  f"e.g. {self.labels[0]}")
            out.append(self._row_of[key])
        return np.array(out, dtype=int)

    def select(self, labels=None, quantity: str | None = None, part: str | None = None) -> "LoadTransformation":
        """The transformation of some of the loads only.

        Parameters
        ----------
        labels : sequence of str, optional
            Load labels to keep.
        quantity : str, optional
            Keep one quantity (``"M"``, ``"V"``, ``"N"``).
        part : str, optional
            Keep one part.

        Returns
        -------
        LoadTransformation
        """
        keep = np.ones(self.n_loads, bool) if labels is None else np.isin(np.arange(self.n_loads), self.index(labels))
        if quantity is not None:
            keep &= np.array(self.quantity) == quantity
        if part is not None:
            keep &= np.array(self.part) == part
        idx = np.flatnonzero(keep)
        if idx.size == 0:
            raise FlexlvError(f"no load matches (labels={labels!r}, quantity={quantity!r}, part={part!r})")
        return LoadTransformation(self.method, self.route, self.model_method,
                                  tuple(self.labels[i] for i in idx), tuple(self.quantity[i] for i in idx),
                                  tuple(self.part[i] for i in idx), self.z_m[idx], self.input_names,
                                  self.mode_labels, self.freq_rad, self.damp, self.modal_force,
                                  self.F[idx], self.acc[idx], self.vel[idx], self.disp[idx])

    def loads(self, forces, eta_ddot=None, eta_dot=None, eta=None) -> np.ndarray:
        """Section loads from forces and modal coordinates.

        Parameters
        ----------
        forces : array_like, shape (n_inputs,) or (n_inputs, n_times)
            Input forces (N), rows ``input_names``.
        eta_ddot, eta_dot, eta : array_like, shape (n_modes,) or (n_modes, n_times), optional
            Elastic modal accelerations, rates and coordinates (zero when omitted).

        Returns
        -------
        ndarray, shape (n_loads,) or (n_loads, n_times)
            N and N m.
        """
        f = np.asarray(forces, dtype=float)
        if f.shape[:1] != (len(self.input_names),):
            raise FlexlvError(f"forces must have one row per input ({', '.join(self.input_names)}), got shape {f.shape}")
        out = self.F @ f
        for name, mat, val in (("eta_ddot", self.acc, eta_ddot), ("eta_dot", self.vel, eta_dot),
                               ("eta", self.disp, eta)):
            if val is None:
                continue
            v = np.asarray(val, dtype=float)
            if v.shape != (self.n_modes,) + f.shape[1:]:
                raise FlexlvError(f"{name} must have shape {(self.n_modes,) + f.shape[1:]} (retained modes"
                                  f"{', times' if f.ndim > 1 else ''}), got {v.shape}")
            out = out + mat @ v
        return out

    def quasi_static(self, forces) -> np.ndarray:
        """Loads under a constant load in steady inertia relief: ``eta = Phi^T f / omega^2``, no modal motion.

        Parameters
        ----------
        forces : array_like, shape (n_inputs,) or (n_inputs, n_cases)

        Returns
        -------
        ndarray, shape (n_loads,) or (n_loads, n_cases)
        """
        f = np.asarray(forces, dtype=float)
        eta = (self.modal_force @ f) / (self.freq_rad**2).reshape((-1,) + (1,) * (f.ndim - 1))
        return self.loads(f, eta=eta)

    def to_statespace(self, name: str | None = None) -> control.StateSpace:
        """The loads as outputs of the retained elastic modes: a python-control system.

        States ``[omega eta; eta_dot]`` named as :func:`flexlv.plant`'s
        (``omega_eta_<mode>``, ``etadot_<mode>``), inputs ``input_names``,
        outputs the load labels: ``eta_ddot = Phi^T B f - c eta_dot - omega^2 eta``
        substituted into the transformation.  Put it in parallel with a plant,
        or in a closed loop, to get the loads of a response by name.

        Parameters
        ----------
        name : str, optional
            System name (default ``loads_<method>``).

        Returns
        -------
        control.StateSpace
        """
        w, c = self.freq_rad, self.damp
        n = self.n_modes
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.diag(w)
        A[n:, :n] = -np.diag(w)
        A[n:, n:] = -np.diag(c)
        B = np.vstack([np.zeros_like(self.modal_force), self.modal_force])
        C = np.hstack([(self.disp - self.acc * w**2) / w, self.vel - self.acc * c])
        D = self.F + self.acc @ self.modal_force
        states = [f"omega_eta_{m}" for m in self.mode_labels] + [f"etadot_{m}" for m in self.mode_labels]
        return control.ss(A, B, C, D, inputs=list(self.input_names), outputs=list(self.labels), states=states,
                          name=name or f"loads_{self.method}")

    def to_json(self) -> dict:
        """Plain-JSON description (labels, inputs, modes; matrices as nested lists)."""
        return {"method": self.method, "route": self.route, "model_method": self.model_method,
                "labels": list(self.labels), "input_names": list(self.input_names),
                "mode_labels": list(self.mode_labels), "freq_rad": self.freq_rad.tolist(),
                "F": self.F.tolist(), "acc": self.acc.tolist(), "vel": self.vel.tolist(), "disp": self.disp.tolist()}


def load_transformation(model: StructuralModel, *, method: str = "mode-acceleration", n_modes: int | None = None,
                        parts=None, stations=None, quantities: Sequence[str] = ("M", "V"), inputs=None,
                        forces: Mapping[str, np.ndarray] | None = None, damping=None,
                        route: str = "force-summation") -> LoadTransformation:
    """Load transformation matrices of the section loads at the nodes of a vehicle's parts.

    Parameters
    ----------
    model : StructuralModel
        FEM or reduced model (loads are recovered from its part-space displacements).
    method : {"mode-displacement", "mode-acceleration"}
        See the module docstring and ``docs/loads.md``.
    n_modes : int, optional
        Retained elastic modes (default: every elastic mode of ``model.modal_analysis()``).
    parts : str or sequence of str, optional
        Parts whose every node is a station (default: all parts).
    stations : sequence of (part, z_m), optional
        Node stations instead of ``parts``.
    quantities : sequence of {"M", "V", "N"}
        Bending moment (N m), shear (N), axial force (N).
    inputs : sequence of str, optional
        Engine thrust components (``F1_lat``...) or ``"delta"`` (rad, all engines at nominal
        thrust); default: every engine component (none when ``forces`` is given).
    forces : mapping name -> ndarray (n_part_dofs,), optional
        Further inputs (N per unit input): part-space nodal vectors (point forces,
        :func:`point_force`) or :class:`LineForce` (distributed forces, :func:`line_force`;
        e.g. aerodynamic normal force), kept element by element.
    damping : None, float, sequence or Rayleigh
        Modal damping of the elastic modes (gives ``vel``).
    route : {"force-summation", "element-stiffness"}
        Mode acceleration only: the free-body sum (default) or ``K_e u_MA``; equal for the FEM.

    Returns
    -------
    LoadTransformation

    Raises
    ------
    FlexlvError
        For an unknown method, route, quantity, input, part or a station that is not a node.

    Examples
    --------
    >>> import flexlv
    >>> fem = flexlv.fem_model(flexlv.example_vehicle("single_beam"))
    >>> ltm = load_transformation(fem, stations=[("beam", 0.0), ("beam", 15.0)], inputs=["main_lat"])
    >>> ltm.labels, ltm.quasi_static([1.0])[[0, 1, 2]].round(6).tolist()   # V(0+) = F; M(L/2) = -F L/8
    (('M_beam_z0', 'V_beam_z0', 'M_beam_z15', 'V_beam_z15'), [0.0, 1.0, -3.75])
    """
    if method not in METHODS:
        raise FlexlvError(f"unknown load method {method!r}; use one of {', '.join(METHODS)}")
    if route not in _ROUTES:
        raise FlexlvError(f"unknown route {route!r}; use one of {', '.join(_ROUTES)}")
    if method == "mode-displacement":
        route = "element-stiffness"
    quantities = [quantities] if isinstance(quantities, str) else list(quantities)
    for q in quantities:
        if q not in QUANTITIES:
            raise FlexlvError(f"unknown load quantity {q!r}; use some of {', '.join(QUANTITIES)}")
    pf = model.parts
    where = _stations(model, parts, stations)
    Fp, in_names, elem_loads = _input_loads(model, inputs, forces)

    n_rigid = model.n_rigid
    if n_modes is None:
        basis = model.modal_analysis()
    else:
        if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 0:
            raise FlexlvError(f"n_modes must be a non-negative integer (retained elastic modes), got {n_modes!r}")
        if n_rigid + n_modes > model.n_dofs:
            raise FlexlvError(f"n_modes = {n_modes} elastic modes asked, the {model.method} model has "
                              f"{model.n_dofs - n_rigid}; ask for at most that many")
        basis = model.modal_analysis(max(n_rigid + int(n_modes), 1))
    Phi = basis.shapes[:, basis.n_rigid:]
    freq = basis.freq_rad[basis.n_rigid:]
    damp = modal_damping_coefficients(freq, 0, damping) if freq.size else np.zeros(0)
    Tg = _rigid_modes(model)
    R = model.recovery
    B = np.asarray(R.T @ Fp)                      # generalised forces, model coordinates
    acc_F = Tg @ (Tg.T @ B)                       # rigid-body acceleration per unit input
    if method == "mode-acceleration":
        X_s = _inertia_relief_static(model, Tg, B)  # static displacement per unit input
        X_eta = -Phi / freq**2                      # correction per unit eta_ddot
        if route == "force-summation":
            Rd = R if sp.issparse(R) else np.asarray(R)
            lam_F = _joint_forces(pf, np.asarray(Rd @ X_s), np.asarray(Rd @ acc_F), Fp)
            lam_eta = _joint_forces(pf, np.asarray(Rd @ X_eta), np.asarray(Rd @ Phi), np.zeros((pf.n_dofs, Phi.shape[1])))

    # per part, loads at every node, (n_nodes, 3, columns) with rows (N, V, M) of the free-body sums
    # or (V, N, M) = (w, u, theta) rows of the element end force; then the stations are picked
    per_part: dict[int, dict] = {}
    for i in dict.fromkeys(i for i, _ in where):
        comp = pf.components[i]
        sl = pf.part_slice(i)
        Ke, Me = _element_matrices(comp)
        _check_mass_split(comp, Me)
        z = comp.node_z
        n_el = z.size - 1
        gather = DOFS_PER_NODE * np.arange(n_el)[:, None] + np.arange(6)[None, :]
        Rp = sp.csr_array(R)[sl] if sp.issparse(R) else np.asarray(R)[sl]
        Y = np.asarray(Rp @ Phi)[gather]                 # (n_el, 6, n_modes): modal displacements per element
        Ya = np.asarray(Rp @ acc_F)[gather]              # rigid acceleration per unit input
        el_F = np.zeros((n_el, 6, len(in_names)))        # element (distributed) loads of the inputs
        for c, el in enumerate(elem_loads):
            if i in el:
                el_F[:, :, c] = el[i]
        inertia_eta = Me @ Y
        inertia_F = Me @ Ya - el_F                       # element force demand of the inputs: M a - f
        if route == "element-stiffness":
            if method == "mode-displacement":
                out = {"disp": _end_forces(Ke @ Y), "acc": _end_forces(inertia_eta), "F": _end_forces(inertia_F)}
            else:
                Xs = np.asarray(Rp @ X_s)[gather]
                Xe = np.asarray(Rp @ X_eta)[gather]
                out = {"disp": _end_forces(0 * Y), "acc": _end_forces(Ke @ Xe + inertia_eta),
                       "F": _end_forces(Ke @ Xs + inertia_F)}
            out["row"] = _END_ROW
        else:
            nodal_F = Fp[sl] - np.stack([_assemble_vector(el_F[:, :, c], comp.n_dofs)
                                         for c in range(len(in_names))], axis=1)
            out = {"disp": np.zeros((z.size, 3, Phi.shape[1])),
                   "acc": _element_resultants(inertia_eta, z) - _nodal_resultants(lam_eta[sl], z),
                   "F": _element_resultants(inertia_F, z) - _nodal_resultants(nodal_F + lam_F[sl], z),
                   "row": _RIGID_COL}
        per_part[i] = out
    rows_F, rows_acc, rows_disp, labels, qty, part_of, zs = [], [], [], [], [], [], []
    for i, k in where:
        comp = pf.components[i]
        out = per_part[i]
        z_k = float(comp.node_z[k])
        for q in quantities:
            j = out["row"][q]
            rows_F.append(out["F"][k, j])
            rows_acc.append(out["acc"][k, j])
            rows_disp.append(out["disp"][k, j])
            labels.append(load_label(q, comp.part.name, z_k))
            qty.append(q)
            part_of.append(comp.part.name)
            zs.append(z_k)
    acc = np.array(rows_acc).reshape(len(labels), Phi.shape[1])
    return LoadTransformation(method=method, route=route, model_method=model.method, labels=tuple(labels),
                              quantity=tuple(qty), part=tuple(part_of), z_m=np.array(zs),
                              input_names=in_names, mode_labels=tuple(basis.labels[basis.n_rigid:]),
                              freq_rad=freq, damp=damp, modal_force=Phi.T @ B,
                              F=np.array(rows_F).reshape(len(labels), len(in_names)), acc=acc, vel=acc * damp,
                              disp=np.array(rows_disp).reshape(len(labels), Phi.shape[1]))


# ----------------------------------------------------------------- histories
@dataclass(frozen=True, eq=False)
class LoadHistory:
    """Section-load histories (or one static case: a single sample at t = 0).

    Attributes
    ----------
    time_s : ndarray (n_times,)
    labels, quantity, part : tuple of str
        Per load (see :class:`LoadTransformation`).
    z_m : ndarray (n_loads,)
    values : ndarray (n_loads, n_times)
        N (shear, axial force) and N m (bending moment).
    method : str
    """

    time_s: np.ndarray
    labels: tuple[str, ...]
    quantity: tuple[str, ...]
    part: tuple[str, ...]
    z_m: np.ndarray
    values: np.ndarray
    method: str

    def signal(self, label: str) -> np.ndarray:
        """History of one load by name (``M_core_z10``; ``z10.5`` for ``z10p5`` is accepted).

        Parameters
        ----------
        label : str

        Returns
        -------
        ndarray (n_times,)
        """
        key = label.replace(".", "p")
        if key not in self.labels:
            raise FlexlvError(f"unknown load {label!r}; loads are <M|V|N>_<part>_z<station>, e.g. {self.labels[0]}")
        return self.values[self.labels.index(key)]

    def diagram(self, quantity: str = "M", part: str | None = None, sample: int = -1) -> tuple[np.ndarray, np.ndarray]:
        """Stations and values of one quantity along one part at one sample.

        Parameters
        ----------
        quantity : str
            ``"M"``, ``"V"`` or ``"N"``.
        part : str, optional
            Default: the first part with loads.
        sample : int
            Time index (default the last).

        Returns
        -------
        z_m, values : ndarray
        """
        part = self.part[0] if part is None else part
        idx = [k for k in range(len(self.labels)) if self.quantity[k] == quantity and self.part[k] == part]
        if not idx:
            raise FlexlvError(f"no {quantity!r} loads on part {part!r}; parts: {', '.join(dict.fromkeys(self.part))}, "
                              f"quantities: {', '.join(dict.fromkeys(self.quantity))}")
        # an index past the history was numpy's bare IndexError (found by the mutation triage)
        n_t = self.values.shape[1]  # pragma: no mutate
        check_int_range(int(sample) if isinstance(sample, np.integer) else sample, "sample", -n_t, n_t - 1,  # pragma: no mutate
                        "the history's last time index")  # pragma: no mutate
        return self.z_m[idx], self.values[idx, sample]

    def peak(self) -> dict:
        """Largest absolute value of each load: ``{label: (value, time_s)}`` (signed value)."""
        k = np.abs(self.values).argmax(axis=1)
        return {n: (float(self.values[i, k[i]]), float(self.time_s[k[i]])) for i, n in enumerate(self.labels)}

    def to_response(self) -> control.TimeResponseData:
        """The histories as a python-control ``TimeResponseData`` with the load labels as outputs."""
        return control.TimeResponseData(self.time_s, self.values, output_labels=list(self.labels), issiso=False)

    def to_json(self) -> dict:
        """Plain-JSON form."""
        return {"method": self.method, "time_s": self.time_s.tolist(), "labels": list(self.labels),
                "values": self.values.tolist()}


def _match_state(labels: list[str], name: str) -> int | None:
    if name in labels:
        return labels.index(name)
    hits = [k for k, s in enumerate(labels) if s.endswith("_" + name) or s.endswith("." + name)]
    if len(hits) > 1:
        raise FlexlvError(f"state {name!r} appears {len(hits)} times in the response "
                          f"({', '.join(labels[k] for k in hits)}); give eta and eta_dot as arrays")
    return hits[0] if hits else None


def _history_forces(ltm: LoadTransformation, forces, response, n_t: int) -> np.ndarray:
    if forces is None:
        if response is None:
            raise FlexlvError(f"give the input forces: forces=array ({len(ltm.input_names)}, n_times) with rows "
                              f"{', '.join(ltm.input_names)} (N), or a mapping name -> history")
        labels = list(response.input_labels or [])
        U = getattr(response, "u", None)
        U = None if U is None else np.atleast_2d(np.asarray(U, dtype=float))
        missing = [n for n in ltm.input_names if n not in labels]
        if U is None or missing:
            raise FlexlvError(f"the response has no input(s) {', '.join(missing or ltm.input_names)}; pass "
                              f"forces= (a mapping name -> history, N) for the loads' inputs")
        return U[[labels.index(n) for n in ltm.input_names]]
    if isinstance(forces, Mapping):
        unknown = [n for n in forces if n not in ltm.input_names]
        if unknown:
            raise FlexlvError(f"forces names unknown input(s) {', '.join(map(repr, unknown))}; the loads' inputs are "
                              f"{', '.join(ltm.input_names)}")
        out = np.zeros((len(ltm.input_names), n_t))
        for n, v in forces.items():
            out[ltm.input_names.index(n)] = np.broadcast_to(np.asarray(v, dtype=float), (n_t,))
        return out
    f = np.asarray(forces, dtype=float)
    f = f[:, None] * np.ones(n_t) if f.ndim == 1 else f
    if f.shape != (len(ltm.input_names), n_t):
        raise FlexlvError(f"forces must have shape ({len(ltm.input_names)}, {n_t}) (inputs "
                          f"{', '.join(ltm.input_names)}; times), got {f.shape}")
    return f


def load_history(ltm: LoadTransformation, response: control.TimeResponseData | None = None, *, time=None,
                 forces=None, eta=None, eta_dot=None, eta_ddot=None) -> LoadHistory:
    """Section-load histories from a response of the flexible plant, or from arrays.

    Parameters
    ----------
    ltm : LoadTransformation
    response : control.TimeResponseData, optional
        A response with the modal states of :func:`flexlv.plant` (``omega_eta_<mode>``,
        ``etadot_<mode>``, possibly prefixed by a system name, as in a closed loop;
        ``return_x=True``) and, unless ``forces`` is given, the inputs ``ltm.input_names``.
    time : array_like, optional
        Time grid (s) when no response is given.
    forces : array_like or mapping, optional
        Input forces (N): (n_inputs, n_times), or a mapping name -> history.
    eta, eta_dot, eta_ddot : array_like (n_modes, n_times), optional
        Elastic modal coordinates, rates and accelerations; a missing ``eta_ddot`` comes from
        the modal equations ``eta_ddot = Phi^T B f - c eta_dot - omega^2 eta``.

    Returns
    -------
    LoadHistory

    Raises
    ------
    FlexlvError
        If a mode or input is missing or an array has the wrong shape.
    """
    if response is not None:
        T = np.asarray(response.time, dtype=float)
        labels = list(response.state_labels or [])
        X = getattr(response, "x", None)  # the raw array: python-control 0.10's .states fails when there are none
        X = None if X is None else np.atleast_2d(np.asarray(X, dtype=float))
        if eta is None:
            if X is None or not labels:
                raise FlexlvError("the response has no states: run it with return_x=True, or pass eta= and eta_dot=")
            eta_r, dot_r, missing = [], [], []
            for lab, w in zip(ltm.mode_labels, ltm.freq_rad):
                i = _match_state(labels, f"omega_eta_{lab}")
                j = _match_state(labels, f"etadot_{lab}")
                if i is None or j is None:
                    missing.append(lab)
                    continue
                eta_r.append(X[i] / w)
                dot_r.append(X[j])
            if missing:
                raise FlexlvError(f"the response lacks the states of retained mode(s) {', '.join(missing[:6])}"
                                  f"{'...' if len(missing) > 6 else ''}; build the plant with the same modes "
                                  f"(minimal=False, n_modes matching) or load_transformation(n_modes=...) fewer")
            eta, eta_dot = np.array(eta_r).reshape(-1, T.size), np.array(dot_r).reshape(-1, T.size)
    else:
        if time is None:
            raise FlexlvError("give a response or the time grid time=... (s) with the arrays")
        T = np.asarray(time, dtype=float)
    n_t = T.size
    f = _history_forces(ltm, forces, response, n_t)
    shape = (ltm.n_modes, n_t)
    eta = np.zeros(shape) if eta is None else np.asarray(eta, dtype=float)
    eta_dot = np.zeros(shape) if eta_dot is None else np.asarray(eta_dot, dtype=float)
    for name, v in (("eta", eta), ("eta_dot", eta_dot)):
        if v.shape != shape:
            raise FlexlvError(f"{name} must have shape {shape} (retained modes, times), got {v.shape}")
    if eta_ddot is None:
        eta_ddot = ltm.modal_force @ f - ltm.damp[:, None] * eta_dot - ltm.freq_rad[:, None] ** 2 * eta
    values = ltm.loads(f, eta_ddot, eta_dot, eta)
    return LoadHistory(T, ltm.labels, ltm.quantity, ltm.part, ltm.z_m, values, ltm.method)


def section_loads(model: StructuralModel, response: control.TimeResponseData | None = None, *,
                  method: str = "mode-acceleration", n_modes: int | None = None, parts=None, stations=None,
                  quantities: Sequence[str] = ("M", "V"), inputs=None, forces=None, damping=None, time=None,
                  input_forces=None, eta=None, eta_dot=None, eta_ddot=None) -> LoadHistory:
    """Bending moment and shear along the parts from a modal response: :func:`load_transformation` + :func:`load_history`.

    Parameters
    ----------
    model : StructuralModel
    response : control.TimeResponseData, optional
        As :func:`load_history`.
    method, n_modes, parts, stations, quantities, inputs, forces, damping
        As :func:`load_transformation` (``forces``: part-space input vectors).
    time, input_forces, eta, eta_dot, eta_ddot
        As :func:`load_history` (``input_forces`` is its ``forces``: the input histories).

    Returns
    -------
    LoadHistory
    """
    ltm = load_transformation(model, method=method, n_modes=n_modes, parts=parts, stations=stations,
                              quantities=quantities, inputs=inputs, forces=forces, damping=damping)
    return load_history(ltm, response, time=time, forces=input_forces, eta=eta, eta_dot=eta_dot, eta_ddot=eta_ddot)


def static_section_loads(model: StructuralModel, load: Mapping[str, float], *, method: str = "mode-acceleration",
                         n_modes: int | None = None, parts=None, stations=None,
                         quantities: Sequence[str] = ("M", "V"), forces=None) -> LoadHistory:
    """Section loads under a constant load on the free vehicle (steady inertia relief).

    Parameters
    ----------
    model : StructuralModel
    load : mapping name -> float
        Input values (N, or rad for ``delta``): engine components or names of ``forces``.
    method, n_modes, parts, stations, quantities, forces
        As :func:`load_transformation`.

    Returns
    -------
    LoadHistory
        One sample (t = 0).

    Examples
    --------
    >>> import flexlv
    >>> fem = flexlv.fem_model(flexlv.example_vehicle("single_beam"))
    >>> s = static_section_loads(fem, {"main_lat": 1e3}, stations=[("beam", 0.0)])
    >>> round(float(s.signal("V_beam_z0")[0]), 6)         # the force below the cut carries the whole vehicle
    1000.0
    """
    if not isinstance(load, Mapping) or not load:
        raise FlexlvError("load must be a non-empty mapping input name -> value, e.g. {'F2_lat': 1e4}")
    inputs = [n for n in load if not (forces and n in forces)]
    ltm = load_transformation(model, method=method, n_modes=n_modes, parts=parts, stations=stations,
                              quantities=quantities, inputs=inputs, forces=forces)
    f = np.array([float(load.get(n, 0.0)) for n in ltm.input_names])
    return LoadHistory(np.zeros(1), ltm.labels, ltm.quantity, ltm.part, ltm.z_m, ltm.quasi_static(f)[:, None],
                       ltm.method)


# ----------------------------------------------------------------- envelopes
@dataclass(frozen=True, eq=False)
class LoadEnvelope:
    """Maximum and minimum of each section load over several cases.

    Attributes
    ----------
    labels, quantity, part : tuple of str
    z_m : ndarray
    max, min : ndarray (n_loads,)
        N or N m.
    max_case, min_case : tuple of str
        The case that gives each extreme.
    case_names : tuple of str
    """

    labels: tuple[str, ...]
    quantity: tuple[str, ...]
    part: tuple[str, ...]
    z_m: np.ndarray
    max: np.ndarray
    min: np.ndarray
    max_case: tuple[str, ...]
    min_case: tuple[str, ...]
    case_names: tuple[str, ...]

    def worst(self, quantity: str = "M", part: str | None = None) -> tuple[str, float, str]:
        """(label, signed value, case) of the largest absolute value of one quantity.

        Parameters
        ----------
        quantity : str
        part : str, optional
            Restrict to one part.

        Returns
        -------
        tuple
        """
        idx = [k for k in range(len(self.labels)) if self.quantity[k] == quantity and (part is None or self.part[k] == part)]
        if not idx:
            raise FlexlvError(f"no {quantity!r} loads{'' if part is None else f' on part {part!r}'} in the envelope")
        k_hi = max(idx, key=lambda k: abs(self.max[k]))
        k_lo = max(idx, key=lambda k: abs(self.min[k]))
        if abs(self.max[k_hi]) >= abs(self.min[k_lo]):
            return self.labels[k_hi], float(self.max[k_hi]), self.max_case[k_hi]
        return self.labels[k_lo], float(self.min[k_lo]), self.min_case[k_lo]

    def to_json(self) -> dict:
        """Plain-JSON form."""
        return {"labels": list(self.labels), "max": self.max.tolist(), "min": self.min.tolist(),
                "max_case": list(self.max_case), "min_case": list(self.min_case), "case_names": list(self.case_names)}

    def plot(self, ax=None, quantity: str = "M", parts=None):
        """Envelope versus station (:func:`flexlv.loads_plots.envelope_figure`).

        Parameters
        ----------
        ax : matplotlib Axes, optional
        quantity : str
        parts : sequence of str, optional

        Returns
        -------
        flexlv.plots.FigureHandles
        """
        from .loads_plots import envelope_figure
        return envelope_figure(self, ax=ax, quantity=quantity, parts=parts)


def load_envelope(cases: Mapping[str, LoadHistory]) -> LoadEnvelope:
    """Envelope (max and min over time and cases) of section-load histories.

    Parameters
    ----------
    cases : mapping case name -> LoadHistory
        Histories of the same loads (same labels), e.g. one per gust length.

    Returns
    -------
    LoadEnvelope

    Raises
    ------
    FlexlvError
        If there is no case or the cases' loads differ.
    """
    if not isinstance(cases, Mapping) or not cases:
        raise FlexlvError("cases must be a non-empty mapping case name -> LoadHistory")
    names = tuple(cases)
    first = cases[names[0]]
    for n in names:
        if not isinstance(cases[n], LoadHistory):
            raise FlexlvError(f"case {n!r} is a {type(cases[n]).__name__}, not a LoadHistory")
        if cases[n].labels != first.labels:
            raise FlexlvError(f"case {n!r} has other loads than case {names[0]!r}; recover every case with the "
                              f"same load transformation")
    hi = np.array([cases[n].values.max(axis=1) for n in names])
    lo = np.array([cases[n].values.min(axis=1) for n in names])
    ih, il = hi.argmax(axis=0), lo.argmin(axis=0)
    cols = np.arange(hi.shape[1])
    return LoadEnvelope(first.labels, first.quantity, first.part, first.z_m, hi[ih, cols], lo[il, cols],
                        tuple(names[i] for i in ih), tuple(names[i] for i in il), names)


# ----------------------------------------------------------------- convergence
@dataclass(frozen=True)
class ModeConvergence:
    """Error of quasi-static section loads versus the number of retained modes, by both methods.

    Attributes
    ----------
    n_modes : ndarray of int
    labels : tuple of str
        The loads compared.
    reference : ndarray (n_loads,)
        Mode acceleration with every elastic mode, or the caller's (N m / N).
    errors : dict method -> ndarray (n_cases,)
        ``max |S_n - S_ref| / max |S_ref|`` over the loads.
    load : dict
        The load amplitude (input name -> value).
    model_method : str
    forcing_freq_rad : float
        0 for a constant load (steady inertia relief), else the harmonic forcing frequency (rad/s).
    """

    n_modes: np.ndarray
    labels: tuple[str, ...]
    reference: np.ndarray
    errors: dict
    load: dict
    model_method: str
    forcing_freq_rad: float = 0.0

    def to_json(self) -> dict:
        """Plain-JSON form."""
        return {"n_modes": self.n_modes.tolist(), "labels": list(self.labels), "reference": self.reference.tolist(),
                "errors": {k: v.tolist() for k, v in self.errors.items()}, "load": dict(self.load),
                "model_method": self.model_method, "forcing_freq_rad": self.forcing_freq_rad}

    def plot(self, ax=None):
        """Error versus retained modes, log scale (:func:`flexlv.loads_plots.convergence_figure`).

        Parameters
        ----------
        ax : matplotlib Axes, optional

        Returns
        -------
        flexlv.plots.FigureHandles
        """
        from .loads_plots import convergence_figure
        return convergence_figure(self, ax=ax)


def mode_convergence(model: StructuralModel, load: Mapping[str, float], n_modes: Sequence[int], *,
                     stations=None, parts=None, quantities: Sequence[str] = ("M",), forces=None,
                     forcing_freq_rad: float = 0.0, reference=None) -> ModeConvergence:
    """Convergence of both methods with the retained modes, for a constant or harmonic load on the free vehicle.

    The loads with ``n`` retained modes use the first ``n`` columns of the
    transformations of every elastic mode (a mode's column does not depend on
    the others): ``S_n = F f + acc[:, :n] eta_ddot[:n] + disp[:, :n] eta[:n]``
    with the steady undamped response ``eta_i = phi_i^T f / (omega_i^2 - Omega^2)``,
    ``eta_ddot = -Omega^2 eta`` (Omega = 0: steady inertia relief).

    Parameters
    ----------
    model : StructuralModel
    load : mapping name -> float
        The load amplitude (as :func:`static_section_loads`).
    n_modes : sequence of int
        Retained elastic mode counts to try.
    stations, parts, quantities, forces
        As :func:`load_transformation`.
    forcing_freq_rad : float
        Forcing frequency Omega (rad/s), away from the natural frequencies.
    reference : array_like (n_loads,), optional
        Reference loads (default: mode acceleration with every elastic mode).

    Returns
    -------
    ModeConvergence
    """
    counts = np.array(sorted({int(n) for n in n_modes}), dtype=int)
    if counts.size == 0:
        raise FlexlvError("n_modes is empty; give the retained mode counts to compare")
    if not isinstance(load, Mapping) or not load:
        raise FlexlvError("load must be a non-empty mapping input name -> value, e.g. {'F2_lat': 1e4}")
    inputs = [n for n in load if not (forces and n in forces)]
    kw = dict(stations=stations, parts=parts, quantities=quantities, inputs=inputs, forces=forces)
    ltms = {m: load_transformation(model, method=m, **kw) for m in METHODS}
    first = ltms[METHODS[0]]
    if counts[0] < 0 or counts[-1] > first.n_modes:
        raise FlexlvError(f"n_modes must lie in [0, {first.n_modes}] (the model's elastic modes), got {counts.tolist()}")
    W2 = float(forcing_freq_rad) ** 2
    gap = np.abs(first.freq_rad**2 - W2)
    if gap.size and gap.min() <= 1e-6 * max(W2, 1e-300):
        raise FlexlvError(f"forcing_freq_rad = {forcing_freq_rad:g} rad/s is at a natural frequency: no steady response")
    f = np.array([float(load.get(n, 0.0)) for n in first.input_names])
    eta = (first.modal_force @ f) / (first.freq_rad**2 - W2)
    eta_ddot = -W2 * eta

    def truncated(ltm, n):
        return ltm.F @ f + ltm.acc[:, :n] @ eta_ddot[:n] + ltm.disp[:, :n] @ eta[:n]

    ref = truncated(ltms["mode-acceleration"], first.n_modes) if reference is None else np.asarray(reference, float)
    if ref.shape != (first.n_loads,):
        raise FlexlvError(f"reference must have one value per load ({first.n_loads}), got shape {ref.shape}")
    scale = np.abs(ref).max()
    if scale == 0:
        raise FlexlvError("the load gives no section load at these stations; choose other stations or another load")
    errors = {m: np.array([np.abs(truncated(ltms[m], int(n)) - ref).max() / scale for n in counts]) for m in METHODS}
    return ModeConvergence(counts, first.labels, ref, errors, {k: float(v) for k, v in load.items()},
                           model.method, float(forcing_freq_rad))


def gimbal_force_convergence(vehicle, force_N: float = 1e5, forcing_ratio: float = 0.5) -> ModeConvergence:
    """Section-moment error of both methods against retained modes, for a harmonic lateral force at the gimbal.

    The FE model of ``vehicle`` (a static vehicle, e.g. a frozen flight time) is loaded by a lateral force on
    the main part's first engine at ``forcing_ratio`` times the first elastic frequency: mode acceleration
    (force summation) converges much faster than mode displacement (the figure of the max-Q report).

    Parameters
    ----------
    vehicle : Vehicle
        A static vehicle with an engine on its main part.
    force_N : float
        Force amplitude (N).
    forcing_ratio : float
        Forcing frequency over the first elastic frequency.

    Returns
    -------
    ModeConvergence
    """
    from .fem import fem_model
    engines = [e.name for e in vehicle.engines if e.part == vehicle.main_part]
    if not engines:
        raise FlexlvError(f"vehicle {vehicle.name!r} has no engine on its main part {vehicle.main_part!r}")
    fem = fem_model(vehicle)
    basis = fem.modal_analysis()
    n_el = basis.n_modes - basis.n_rigid
    counts = sorted({n for n in (1, 2, 5, 10, 20, 40, 80, n_el) if n <= n_el})
    return mode_convergence(fem, {f"{engines[0]}_lat": float(force_N)}, counts, parts=[vehicle.main_part],
                            forcing_freq_rad=forcing_ratio * float(basis.freq_rad[basis.n_rigid]))
