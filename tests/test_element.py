"""The frame element and the part model against closed forms."""

import numpy as np
import pytest
import scipy.linalg as sla

from flexlv.fem import BeamComponent, frame_element, line_mass_matrices, point_mass_matrix, rigid_body_shapes
from flexlv.fem.element import AXIAL_IDX, BENDING_IDX, COMPONENTS
from flexlv.fem.component import QUANTITIES
from conftest import single_beam_vehicle

E, A, I, RHO = 70e9, 0.01, 1e-5, 2700.0


def rigid_element_modes(l):
    # w, u, theta per node: transverse translation, axial translation, rotation about node 1
    return np.array([
        [1, 0, 0, 1, 0, 0],
        [0, 1, 0, 0, 1, 0],
        [0, 0, 1, l, 0, 1],
    ], dtype=float).T


def test_element_stiffness_symmetric_psd_with_rigid_null_space():
    l = 0.7
    K, M = frame_element(E, A, I, RHO, l)
    assert np.allclose(K, K.T, rtol=0, atol=1e-9 * abs(K).max())
    assert np.allclose(M, M.T)
    ev = np.linalg.eigvalsh(K)
    assert ev.min() > -1e-9 * ev.max()
    assert np.sum(ev < 1e-9 * ev.max()) == 3  # exactly three zero eigenvalues
    R = rigid_element_modes(l)
    assert np.abs(K @ R).max() < 1e-9 * abs(K).max()
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_element_mass_integrates_translation_and_rotary_inertia():
    l = 1.3
    _, M = frame_element(E, A, I, RHO, l)
    R = rigid_element_modes(l)
    # transverse and axial translation: the element mass rho A l
    assert R[:, 0] @ M @ R[:, 0] == pytest.approx(RHO * A * l, rel=1e-13)
    assert R[:, 1] @ M @ R[:, 1] == pytest.approx(RHO * A * l, rel=1e-13)
    # rigid rotation about node 1: rho A l^3 / 3 (translation) + rho I l (rotary)
    assert R[:, 2] @ M @ R[:, 2] == pytest.approx(RHO * A * l**3 / 3 + RHO * I * l, rel=1e-13)
    _, M0 = frame_element(E, A, I, RHO, l, rotary_inertia=False)
    assert R[:, 2] @ M0 @ R[:, 2] == pytest.approx(RHO * A * l**3 / 3, rel=1e-13)


def _free_free_frequencies(n_el, rotary_inertia=False, L=10.0):
    """Bending and axial free-free frequencies (Hz) of a uniform beam."""
    from flexlv.fem.element import DOFS_PER_NODE
    Ke, Me = frame_element(E, A, I, RHO, L / n_el, rotary_inertia=rotary_inertia)
    n = DOFS_PER_NODE * (n_el + 1)
    K = np.zeros((n, n)); M = np.zeros((n, n))
    for e in range(n_el):
        s = slice(3 * e, 3 * e + 6)
        K[s, s] += Ke; M[s, s] += Me
    w = np.r_[0:n:3, 2:n:3]  # bending DoFs
    u = np.arange(1, n, 3)
    fb = np.sqrt(np.abs(sla.eigvalsh(K[np.ix_(w, w)], M[np.ix_(w, w)]))) / (2 * np.pi)
    fa = np.sqrt(np.abs(sla.eigvalsh(K[np.ix_(u, u)], M[np.ix_(u, u)]))) / (2 * np.pi)
    return fb[2:5], fa[1:4]  # first three elastic of each (2 and 1 rigid modes)


BETA_L = np.array([4.730040745, 7.853204624, 10.99560784])


def test_free_free_bending_converges_at_fourth_order():
    L = 10.0
    exact = BETA_L**2 / (2 * np.pi * L**2) * np.sqrt(E * I / (RHO * A))
    errs = []
    for n_el in (8, 16, 32):
        fb, _ = _free_free_frequencies(n_el, L=L)
        assert np.all(fb >= exact * (1 - 1e-12))  # consistent mass: upper bounds
        errs.append(np.abs(fb / exact - 1))
    errs = np.array(errs)
    assert errs[-1].max() < 1e-5
    rate = np.log2(errs[:-1] / errs[1:])
    assert np.all(rate > 3.8) and np.all(rate < 4.3)  # Hermite cubic: O(h^4)


def test_free_free_axial_converges_at_second_order():
    L = 10.0
    c = np.sqrt(E / RHO)
    exact = np.arange(1, 4) * c / (2 * L)
    errs = []
    for n_el in (16, 32, 64):
        _, fa = _free_free_frequencies(n_el, L=L)
        assert np.all(fa >= exact)
        errs.append(np.abs(fa / exact - 1))
    errs = np.array(errs)
    rate = np.log2(errs[:-1] / errs[1:])
    assert np.all(rate > 1.9) and np.all(rate < 2.1)  # linear bar, consistent mass: O(h^2)


def _gauss_integral(f, l, n=6):
    """int_0^l f(x) dz by Gauss-Legendre in the local coordinate x = z / l (exact for polynomials of degree < 2n)."""
    g, w = np.polynomial.legendre.leggauss(n)
    x = (g + 1) / 2
    return l / 2 * sum(wk * f(xk) for xk, wk in zip(x, w))


def test_rotary_inertia_term_is_exactly_rho_I_over_30l_and_the_integral_of_its_shape_functions():
    l = 1.7
    _, M1 = frame_element(E, A, I, RHO, l)
    _, M0 = frame_element(E, A, I, RHO, l, rotary_inertia=False)
    formula = RHO * I / (30 * l) * np.array([
        [36, 3 * l, -36, 3 * l], [3 * l, 4 * l**2, -3 * l, -l**2],
        [-36, -3 * l, 36, -3 * l], [3 * l, -l**2, -3 * l, 4 * l**2]])
    diff = (M1 - M0)[np.ix_(BENDING_IDX, BENDING_IDX)]
    # exact to the round-off of the subtraction (observed 1.1e-15 against entries of M of 17)
    eps = 4 * np.finfo(float).eps * np.abs(M1).max()
    assert np.abs(diff - formula).max() <= eps
    assert np.all((M1 - M0)[np.ix_(AXIAL_IDX, AXIAL_IDX)] == 0)
    # second route: int rho I N_theta^T N_theta dz with N_theta = dN_w/dz written out here
    def n_theta(x):
        return np.array([(-6 * x + 6 * x**2) / l, 1 - 4 * x + 3 * x**2, (6 * x - 6 * x**2) / l, -2 * x + 3 * x**2])
    quad = _gauss_integral(lambda x: RHO * I * np.outer(n_theta(x), n_theta(x)), l)
    assert np.abs(diff - quad).max() <= eps


def test_line_mass_over_a_whole_element_is_the_consistent_translational_mass():
    l = 0.9
    _, M0 = frame_element(E, A, I, RHO, l, rotary_inertia=False)
    Ml = line_mass_matrices(RHO * A, l)
    assert np.abs(Ml - M0).max() <= 1e-14 * np.abs(M0).max()
    # split at x = 0.3: the two pieces add up to the whole
    assert np.allclose(line_mass_matrices(RHO * A, l, 0.0, 0.3) + line_mass_matrices(RHO * A, l, 0.3, 1.0), M0,
                       rtol=0, atol=1e-14 * np.abs(M0).max())


def test_point_mass_at_a_node_loads_only_that_node():
    l, m, J = 2.0, 5.0, 3.0
    P = point_mass_matrix(m, J, l, 1.0)
    expected = np.zeros((6, 6))
    expected[3, 3] = expected[4, 4] = m
    expected[5, 5] = J
    assert np.abs(P - expected).max() < 1e-15
    # between nodes: a rigid translation sees the whole mass, a rigid rotation about node 1 sees m x^2 l^2 + J
    x = 0.3
    P = point_mass_matrix(m, J, l, x)
    R = rigid_element_modes(l)
    assert R[:, 0] @ P @ R[:, 0] == pytest.approx(m, rel=1e-14)
    assert R[:, 1] @ P @ R[:, 1] == pytest.approx(m, rel=1e-14)
    assert R[:, 2] @ P @ R[:, 2] == pytest.approx(m * (x * l)**2 + J, rel=1e-14)


def test_rigid_body_shapes_follow_the_dof_layout():
    z = np.array([0.0, 1.5, 4.0])
    r = rigid_body_shapes(z, 1.0)
    assert r.shape == (9, 3)
    w, u, th = (COMPONENTS.index(c) for c in ("w", "u", "theta"))
    assert np.all(r[u::3, 0] == 1) and np.all(r[w::3, 0] == 0) and np.all(r[th::3, 0] == 0)
    assert np.all(r[w::3, 1] == 1) and np.all(r[u::3, 1] == 0)
    assert np.allclose(r[w::3, 2], z - 1.0) and np.all(r[th::3, 2] == 1) and np.all(r[u::3, 2] == 0)


def test_component_matches_element_assembly_and_interpolates_hermite_exactly():
    comp = BeamComponent(single_beam_vehicle(n_elements=5, length=5.0).parts[0])
    K = comp.K.toarray()
    assert np.allclose(K, K.T)
    # a cubic w(z) and linear u(z) are represented exactly by the element
    z = comp.node_z
    w = lambda s: 0.1 * s**3 - 0.4 * s**2 + s - 2
    dw = lambda s: 0.3 * s**2 - 0.8 * s + 1
    u = lambda s: 3 * s + 1
    x = np.zeros(comp.n_dofs)
    x[0::3], x[1::3], x[2::3] = w(z), u(z), dw(z)
    for zz in (0.0, 0.37, 1.0, 2.5, 4.99, 5.0):
        for q, f in (("w", w), ("u", u), ("theta", dw)):
            idx, wt = comp.interpolation(zz, q)
            # a global cubic is cubic on every element, so Hermite interpolation is exact
            assert wt @ x[idx] == pytest.approx(f(zz), rel=1e-12, abs=1e-12)
    assert set(QUANTITIES) == {"w", "u", "theta"}
