"""Planar frame element: 2-node bar plus Hermite (Rayleigh) beam.

Node DoFs in the paper's order: transverse displacement ``w`` (m), axial
displacement ``u`` (m), rotation ``theta`` = dw/dz (rad).  The element DoF
vector is ``[w1, u1, theta1, w2, u2, theta2]``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["frame_element", "BENDING_IDX", "AXIAL_IDX", "DOFS_PER_NODE", "COMPONENTS"]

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
        Rayleigh beam (DESIGN.md section 1: needed to match the paper).

    Returns
    -------
    K, M : ndarray, shape (6, 6)
        Element stiffness (N/m) and mass (kg) matrices.

    Examples
    --------
    >>> K, M = frame_element(72e9, 1.2177, 1.5902, 2710.0, 1.0)
    >>> bool(np.allclose(K, K.T)), round(M[[1, 4]][:, [1, 4]].sum(), 3)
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
