"""Planar frame element: 2-node bar plus Hermite (Rayleigh) beam.

Node DoFs in the paper's order: transverse displacement ``w`` (m), axial
displacement ``u`` (m), rotation ``theta`` = dw/dz (rad).  The element DoF
vector is ``[w1, u1, theta1, w2, u2, theta2]``.  This module is the one owner
of that layout: shape functions, rigid-body shapes and the added-mass matrices
are all defined here (element and conventions: ``docs/design.md``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["frame_element", "shape_functions", "rigid_body_shapes", "line_mass_matrices", "point_mass_matrix",
           "BENDING_IDX", "AXIAL_IDX", "DOFS_PER_NODE", "COMPONENTS", "GAUSS_POINTS"]

#: The three DoFs of a node, in the paper's order.
COMPONENTS = ("w", "u", "theta")
DOFS_PER_NODE = 3
#: Positions of the bending DoFs (w1, theta1, w2, theta2) in the element vector.
BENDING_IDX = np.array([0, 2, 3, 5])
#: Positions of the axial DoFs (u1, u2) in the element vector.
AXIAL_IDX = np.array([1, 4])


def frame_element(E_Pa: float, A_m2: float, I_m4: float, density_kg_m3: float,
                  length_m: float, rotary_inertia: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass matrices of one planar frame element.

    Parameters
    ----------
    E_Pa, A_m2, I_m4, density_kg_m3 : float
        Young's modulus (Pa), area (m^2), second moment of area (m^4) and
        density (kg/m^3).
    length_m : float
        Element length (m).
    rotary_inertia : bool
        Include the consistent rotary-inertia mass rho I /(30 l) [...] of a
        Rayleigh beam (``docs/design.md``: needed to match the paper's Table 1).

    Returns
    -------
    K, M : ndarray, shape (6, 6)
        Element stiffness (N/m) and mass (kg) matrices.

    Examples
    --------
    >>> K, M = frame_element(72e9, 1.2177, 1.5902, 2710.0, 1.0)
    >>> bool(np.allclose(K, K.T)), round(float(M[[1, 4]][:, [1, 4]].sum()), 3)   # axial mass = rho A l
    (True, 3299.967)
    """
    l = length_m
    EA_l = E_Pa * A_m2 / l
    EI = E_Pa * I_m4
    kb = EI / l**3 * np.array([
        [12.0, 6 * l, -12.0, 6 * l],
        [6 * l, 4 * l**2, -6 * l, 2 * l**2],
        [-12.0, -6 * l, 12.0, -6 * l],
        [6 * l, 2 * l**2, -6 * l, 4 * l**2],
    ])
    mb = density_kg_m3 * A_m2 * l / 420.0 * np.array([
        [156.0, 22 * l, 54.0, -13 * l],
        [22 * l, 4 * l**2, 13 * l, -3 * l**2],
        [54.0, 13 * l, 156.0, -22 * l],
        [-13 * l, -3 * l**2, -22 * l, 4 * l**2],
    ])
    if rotary_inertia:
        mb = mb + density_kg_m3 * I_m4 / (30.0 * l) * np.array([
            [36.0, 3 * l, -36.0, 3 * l],
            [3 * l, 4 * l**2, -3 * l, -l**2],
            [-36.0, -3 * l, 36.0, -3 * l],
            [3 * l, -l**2, -3 * l, 4 * l**2],
        ])
    ka = EA_l * np.array([[1.0, -1.0], [-1.0, 1.0]])
    ma = density_kg_m3 * A_m2 * l / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    K = np.zeros((6, 6))
    M = np.zeros((6, 6))
    K[np.ix_(BENDING_IDX, BENDING_IDX)] = kb
    M[np.ix_(BENDING_IDX, BENDING_IDX)] = mb
    K[np.ix_(AXIAL_IDX, AXIAL_IDX)] = ka
    M[np.ix_(AXIAL_IDX, AXIAL_IDX)] = ma
    return K, M


#: Gauss-Legendre points of the added-mass integrals: 4 points integrate the
#: degree-6 products of the cubic Hermite functions exactly.
GAUSS_POINTS = 4


def shape_functions(x, length_m: float) -> np.ndarray:
    """Interpolation rows of ``w``, ``u`` and ``theta`` in an element, at local coordinates ``x``.

    Parameters
    ----------
    x : float or ndarray
        Local coordinate(s) in [0, 1] (0 at node 1).
    length_m : float or ndarray
        Element length(s) (m), broadcast with ``x``.

    Returns
    -------
    ndarray, shape (..., 3, 6)
        Rows ``N_w``, ``N_u``, ``N_theta`` acting on ``[w1, u1, theta1, w2, u2, theta2]``:
        Hermite cubic for ``w``, its derivative ``theta = dw/dz``, linear for ``u``.
    """
    x = np.asarray(x, dtype=float)
    l = np.asarray(length_m, dtype=float)
    x, l = np.broadcast_arrays(x, l)
    N = np.zeros(x.shape + (3, 6))
    N[..., 0, 0] = 1 - 3 * x**2 + 2 * x**3
    N[..., 0, 2] = l * (x - 2 * x**2 + x**3)
    N[..., 0, 3] = 3 * x**2 - 2 * x**3
    N[..., 0, 5] = l * (-x**2 + x**3)
    N[..., 1, 1] = 1 - x
    N[..., 1, 4] = x
    N[..., 2, 0] = (-6 * x + 6 * x**2) / l
    N[..., 2, 2] = 1 - 4 * x + 3 * x**2
    N[..., 2, 3] = (6 * x - 6 * x**2) / l
    N[..., 2, 5] = -2 * x + 3 * x**2
    return N


def rigid_body_shapes(node_z, z_ref: float) -> np.ndarray:
    """Nodal rigid-body shapes of a beam: axial, transverse, pitch about ``z_ref``.

    A small pitch phi moves a point at station z by w = phi (z - z_ref) and
    rotates every section by theta = dw/dz = phi.

    Parameters
    ----------
    node_z : array_like
        Node stations (m), in DoF order.
    z_ref : float
        Station (m) of the pitch axis.

    Returns
    -------
    ndarray, shape (3 * n_nodes, 3)
        Columns: unit axial translation, unit transverse translation, unit pitch.
    """
    z = np.asarray(node_z, dtype=float)
    r = np.zeros((DOFS_PER_NODE * z.size, 3))
    w = DOFS_PER_NODE * np.arange(z.size)
    r[w + COMPONENTS.index("u"), 0] = 1.0
    r[w, 1] = 1.0
    r[w, 2] = z - z_ref
    r[w + COMPONENTS.index("theta"), 2] = 1.0
    return r


def line_mass_matrices(mass_per_length_kg_m, length_m, x0=0.0, x1=1.0) -> np.ndarray:
    """Consistent mass of a translational line mass over part of an element.

    ``int mu (N_w^T N_w + N_u^T N_u) dz`` over the local stretch ``[x0, x1]``
    (non-structural mass: tanks, propellant; no rotary inertia), integrated
    exactly by Gauss-Legendre quadrature.

    Parameters
    ----------
    mass_per_length_kg_m, length_m, x0, x1 : float or ndarray
        Line density (kg/m), element length (m) and the local stretch
        (0 <= x0 < x1 <= 1), broadcast together.

    Returns
    -------
    ndarray, shape (..., 6, 6)
        Element mass matrices (kg).
    """
    mu, l, a, b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                        (mass_per_length_kg_m, length_m, x0, x1)))
    g, gw = np.polynomial.legendre.leggauss(GAUSS_POINTS)
    x = a[..., None] + (b - a)[..., None] * (g + 1) / 2  # (..., n_gauss)
    N = shape_functions(x, l[..., None])[..., :2, :]  # w and u rows: translation only
    NtN = np.einsum("...gkr,...gks->...grs", N, N)
    scale = mu * l * (b - a) / 2  # dz = l dx, dx = (b - a)/2 dg
    return scale[..., None, None] * np.einsum("g,...grs->...rs", gw, NtN)


def point_mass_matrix(mass_kg: float, pitch_inertia_kg_m2: float, length_m: float, x: float) -> np.ndarray:
    """Consistent mass of a rigid point mass at local coordinate ``x`` of an element.

    ``m (N_w^T N_w + N_u^T N_u) + J N_theta^T N_theta``: exact at a node
    (the node's own DoFs only) and consistent with the element's
    interpolation in between.

    Parameters
    ----------
    mass_kg : float
    pitch_inertia_kg_m2 : float
        Pitch inertia about the mass's own centre (kg m^2).
    length_m : float
        Element length (m).
    x : float
        Local coordinate in [0, 1].

    Returns
    -------
    ndarray, shape (6, 6)
    """
    N = shape_functions(x, length_m)
    Nw, Nu, Nt = N[0], N[1], N[2]
    return mass_kg * (np.outer(Nw, Nw) + np.outer(Nu, Nu)) + pitch_inertia_kg_m2 * np.outer(Nt, Nt)
