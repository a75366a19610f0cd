"""The double-compatible method by the paper's explicit equations (5)-(25), with Psi_d computed here.

Independent of flexlv's synthesis code: only the element matrices (``flexlv.fem.element.frame_element``)
come from flexlv.  Each part's full free-free modal decomposition (``scipy.linalg.eigh(K, M)``, all of its
DoFs) gives the retained modes Phi_k (rigid ones included) and the deleted ones Phi_d, Lambda_d; the residual
flexibility is Psi_d = Phi_d Lambda_d^-1 Phi_d^T B_f (Eq. 11, mass-normalised modes so K~_d = Lambda_d).  The
vehicle is rebuilt from DESIGN.md section 1 with rho = 2710 kg/m^3 exactly (not read from the shipped file).
Substructures in the paper's order: 1 = booster1, 2 = core, 3 = booster3; every part's interface DoFs are
listed node by node (z = 1 m: w, u; z = 14 m: w, u), so B_1, B_2, B_3 pick the same physical coordinates.
"""

import numpy as np
import pytest
import scipy.linalg as sla

import flexlv
from flexlv.fem.element import frame_element

E_PA, RHO = 72.0e9, 2710.0  # DESIGN.md section 1: rho = 2710 exactly
#: name -> (length m, elements, A m^2, I m^4, retained free-free modes of the paper)
PAPER_PARTS = {
    "booster1": (15.0, 15, 0.5454, 0.3215, 10),
    "core": (55.0, 55, 1.2177, 1.5902, 56),
    "booster3": (15.0, 15, 0.5454, 0.3215, 10),
}
JOINT_NODES = (1, 14)
#: interface DoFs of every part (hinges: w and u of each joint node, DoF 3*node + component)
J = np.array([3 * node + c for node in JOINT_NODES for c in (0, 1)])
ELASTIC = slice(3, 30)

# Table 1 of the paper, double-compatible and FEM columns, modes 1-30, exactly as printed (Hz)
PUBLISHED_DC_HZ = np.array([
    0.0, 0.0, 0.0, 6.257547462, 16.99514124, 33.70499731, 35.87814300, 40.89685361, 42.06611261,
    57.06375905, 83.51310319, 93.99668478, 111.8030459, 133.9019423, 139.6003216, 144.6581231,
    147.5340427, 184.7522816, 187.1891129, 198.7407411, 198.7450271, 225.5192746, 229.7168851,
    263.9479459, 271.5873021, 274.3506962, 283.2114193, 311.2567856, 332.6633551, 359.9278455])
PUBLISHED_FEM_HZ = np.array([
    0.0, 0.0, 0.0, 6.257547462, 16.99514124, 33.70499731, 35.87814297, 40.89685357, 42.06611251,
    57.06375905, 83.51310303, 93.99667682, 111.8030430, 133.9019266, 139.6003092, 144.6580930,
    147.5340332, 184.7522475, 187.1890999, 198.7304932, 198.7304932, 225.5192127, 229.7160809,
    263.9473163, 271.5858569, 274.3502620, 283.2090256, 311.2561249, 332.6624587, 359.9277858])


def part_matrices(length_m, n_elements, A_m2, I_m4):
    """Assembled K (N/m) and M (kg) of one uniform free-free part, DoF 3*node + (w, u, theta)."""
    Ke, Me = frame_element(E_PA, A_m2, I_m4, RHO, length_m / n_elements)
    n = 3 * (n_elements + 1)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_elements):
        s = slice(3 * e, 3 * e + 6)
        K[s, s] += Ke
        M[s, s] += Me
    return K, M


def substructure(name):
    """K, M, Phi_k, Phi_d, Lambda_d, B_f and Psi_d (Eqs. 5-11) of one part from its full modal decomposition."""
    length, n_el, A, I, k = PAPER_PARTS[name]
    K, M = part_matrices(length, n_el, A, I)
    lam, X = sla.eigh(K, M)  # every mode, mass-normalised: X^T M X = I, X^T K X = diag(lam)
    Phi_k, Phi_d, lam_d = X[:, :k], X[:, k:], lam[k:]
    B_f = np.eye(K.shape[0])[:, J]  # Boolean matrix of the interface force f_J
    Psi_d = Phi_d @ np.diag(1.0 / lam_d) @ Phi_d.T @ B_f  # Eq. (11)
    return {"K": K, "M": M, "lam": lam, "Phi_k": Phi_k, "Psi_d": Psi_d, "B_f": B_f}


SUB = [substructure(name) for name in PAPER_PARTS]


def explicit_S():
    """Delta_1, Delta_2, Delta_3 (Eqs. 21-22) and S (Eq. 24), written as the paper prints them."""
    inv = np.linalg.inv
    B1P1, B2P2, B3P3 = (s["Psi_d"][J] for s in SUB)  # B_i Psi_id
    B1F1, B2F2, B3F3 = (s["Phi_k"][J] for s in SUB)  # B_i Phi_ik
    n1, n2, n3 = (s["Phi_k"].shape[1] for s in SUB)
    Pi2 = inv(B1P1) @ B2P2 + np.eye(4) + inv(B3P3) @ B2P2
    D2 = inv(Pi2) @ np.hstack([inv(B1P1) @ B1F1, -inv(B1P1) @ B2F2 - inv(B3P3) @ B2F2, inv(B3P3) @ B3F3])
    D1 = np.hstack([-inv(B1P1) @ B1F1, inv(B1P1) @ B2F2, np.zeros((4, n3))]) + inv(B1P1) @ B2P2 @ D2
    D3 = np.hstack([np.zeros((4, n1)), inv(B3P3) @ B2F2, -inv(B3P3) @ B3F3]) + inv(B3P3) @ B2P2 @ D2
    I = np.eye(n1 + n2 + n3)
    S = np.vstack([I[:n1], D1, I[n1:n1 + n2], D2, I[n1 + n2:], D3])  # p_bar = [p1k f1J p2k f2J p3k f3J]
    return (D1, D2, D3), S


def synthesised(S):
    """M, K of Eq. (25) from the substructure equations (12)-(13)."""
    blocks = [np.hstack([s["Phi_k"], s["Psi_d"]]) for s in SUB]
    Mbar = sla.block_diag(*[b.T @ s["M"] @ b for b, s in zip(blocks, SUB)])
    Kbar = sla.block_diag(*[b.T @ s["K"] @ b for b, s in zip(blocks, SUB)])
    return S.T @ Mbar @ S, S.T @ Kbar @ S


def paper_vehicle_2710():
    """The paper's vehicle as flexlv objects, built from DESIGN.md section 1 (not from the shipped file)."""
    parts = tuple(flexlv.Part(name, L, n, E_PA, A, I, RHO, 0.0, k) for name, (L, n, A, I, k) in PAPER_PARTS.items())
    joints = tuple(flexlv.Joint(b, "core", float(z), "hinge") for b in ("booster1", "booster3") for z in JOINT_NODES)
    return flexlv.Vehicle("paper vehicle, rho = 2710", parts, joints, main_part="core")


@pytest.mark.parametrize("i", range(3))
def test_residual_flexibility_is_the_static_response_to_the_interface_forces(i):
    s = SUB[i]
    K, M, Phi_k, Psi_d, B_f = s["K"], s["M"], s["Phi_k"], s["Psi_d"], s["B_f"]
    assert np.sum(s["lam"] < 1e-12 * s["lam"].max()) == 3  # free-free: three rigid modes, all in Phi_k
    # Eq. (12): the residual modes are M- and K-orthogonal to the kept ones (block-diagonal M_bar, K_bar)
    assert np.abs(Phi_k.T @ M @ Psi_d).max() < 2e-13 * np.abs(Psi_d).max()  # observed 2.3e-14
    assert np.abs(Phi_k.T @ K @ Psi_d).max() < 5e-16  # observed 5.3e-17 (K Psi_d is O(1))
    # static meaning, not the modal sum: K Psi_d = (I - M Phi_k Phi_k^T) B_f, the unit interface loads with
    # the kept modes' share taken out (since Phi Phi^T = M^-1 over the complete set)
    assert np.abs(K @ Psi_d - (B_f - M @ Phi_k @ Phi_k.T @ B_f)).max() < 5e-14  # observed 3.3e-15
    G = Psi_d[J]  # B Psi_d: symmetric positive definite, as Eqs. (18)-(19) need its inverse
    assert np.abs(G - G.T).max() < 1e-16 * np.abs(G).max()  # observed 3.7e-18: round-off of the product
    assert np.linalg.eigvalsh(0.5 * (G + G.T)).min() > 0


def test_interface_forces_balance_and_displacements_match():
    (D1, D2, D3), S = explicit_S()
    # Eq. (20): f1J + f2J + f3J = 0 for every q
    assert np.abs(D1 + D2 + D3).max() < 3e-15 * np.abs(D2).max()  # observed 3.4e-16
    # Eqs. (14)-(17) through S of Eq. (24): u_iJ = B_i [Phi_ik Psi_id] p_bar_i agree for every q
    rows = np.cumsum([0] + [s["Phi_k"].shape[1] + 4 for s in SUB])
    u = [(np.hstack([s["Phi_k"], s["Psi_d"]]) @ S[rows[i]:rows[i + 1]])[J] for i, s in enumerate(SUB)]
    assert np.abs(u[0] - u[1]).max() < 3e-15 * np.abs(u[1]).max()  # observed 3.5e-16
    assert np.abs(u[2] - u[1]).max() < 3e-15 * np.abs(u[1]).max()


def test_explicit_deltas_equal_a_direct_solve_of_the_interface_conditions():
    # second elimination route: the 12 interface forces from one linear solve of Eqs. (16), (17), (20)
    (D1, D2, D3), _ = explicit_S()
    P = [s["Psi_d"][J] for s in SUB]
    F = [s["Phi_k"][J] for s in SUB]
    Z, I4 = np.zeros((4, 4)), np.eye(4)
    A = np.block([[P[0], -P[1], Z], [Z, -P[1], P[2]], [I4, I4, I4]])
    n1, n2, n3 = (f.shape[1] for f in F)
    C = np.block([[-F[0], F[1], np.zeros((4, n3))], [np.zeros((4, n1)), F[1], -F[2]], [np.zeros((4, n1 + n2 + n3))]])
    D = np.linalg.solve(A, C)
    Dx = np.vstack([D1, D2, D3])
    assert np.abs(D - Dx).max() < 5e-15 * np.abs(Dx).max()  # observed 5.5e-16


def test_explicit_equations_equal_flexlv_and_the_published_double_compatible_column():
    _, S = explicit_S()
    M, K = synthesised(S)
    assert M.shape == (76, 76)  # 10 + 56 + 10 kept modes: the interface forces are eliminated
    lam = sla.eigvalsh(K, M)
    assert np.sum(lam < 1e-12 * lam.max()) == 3  # observed: rigid <= 2.2e-16, first elastic 2.6e-5 of lam_max
    f = np.sqrt(np.clip(lam, 0.0, None))[:30] / (2 * np.pi)
    r = flexlv.reduce(paper_vehicle_2710(), "double-compatible")
    assert r.n_dofs == 76
    f_flexlv = r.frequencies(30)
    assert np.abs(f[ELASTIC] / f_flexlv[ELASTIC] - 1).max() < 3e-11  # observed 2.8e-12
    assert np.abs(f[ELASTIC] / PUBLISHED_DC_HZ[ELASTIC] - 1).max() < 1e-9  # observed 2.5e-10 (printed digits)
    # a compatible Ritz model of the hinged FEM: never below the published FEM column (to its printed digits)
    assert np.all(f[ELASTIC] >= PUBLISHED_FEM_HZ[ELASTIC] * (1 - 1e-9))  # observed closest: +9.9e-12
