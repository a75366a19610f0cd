"""Single uniform beams against closed-form frequency equations (Euler-Bernoulli and Rayleigh beams).

Each beam is a one-part vehicle (no joints) meshed through ``Vehicle.refined``;
boundary conditions other than free-free are imposed on the part's component
matrices in the test.  The planar beam's bending (w, theta) and axial (u) DoFs
do not couple, so the bending block is solved on its own.
"""

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.optimize import brentq

import flexlv
from flexlv.vehicle import LumpedMass
from flexlv.fem import BeamComponent, rigid_body_shapes

E, RHO = 70e9, 2700.0
BETA_L_FREE = np.array([4.730040745, 7.853204624, 10.99560784, 14.13716549, 17.27875966])


def beam(n_elements, length=10.0, A=0.01, I=1e-6, masses=()):
    part = flexlv.Part("beam", length, n_elements, E, A, I, RHO)
    return flexlv.Vehicle("beam", (part,), lumped_masses=masses)


def bending_frequencies_hz(comp, fixed_w_nodes=(), fixed_nodes=()):
    """Bending frequencies (Hz) of a component with w (and theta) removed at some nodes."""
    n_nodes = comp.part.n_nodes
    drop = {3 * k for k in fixed_w_nodes} | {3 * k for k in fixed_nodes} | {3 * k + 2 for k in fixed_nodes}
    keep = [i for k in range(n_nodes) for i in (3 * k, 3 * k + 2) if i not in drop]
    K = comp.K.toarray()[np.ix_(keep, keep)]
    M = comp.M.toarray()[np.ix_(keep, keep)]
    lam = sla.eigvalsh(K, M)
    return np.sqrt(np.abs(lam)) / (2 * np.pi)


def rates(errs):
    errs = np.asarray(errs)
    return np.log2(errs[:-1] / errs[1:])


def test_free_free_euler_bernoulli_first_five_converge_at_fourth_order():
    v, L, A, I = beam(10), 10.0, 0.01, 1e-6
    exact = BETA_L_FREE**2 / (2 * np.pi * L**2) * np.sqrt(E * I / (RHO * A))
    errs = []
    for k in (1, 2, 4):
        comp = BeamComponent(v.refined(k).parts[0], rotary_inertia=False)
        f = bending_frequencies_hz(comp)
        assert np.all(f[:2] < 1e-4 * f[2])  # two rigid bending modes: translation, pitch
        assert np.all(f[2:7] >= exact * (1 - 1e-12))  # consistent mass: upper bounds
        errs.append(f[2:7] / exact - 1)
    errs = np.array(errs)
    assert errs[-1].max() < 4e-5  # observed 2.4e-5 (mode 5, 40 elements)
    r = rates(errs)
    # Hermite cubic: O(h^4); observed 3.78-3.96 from 10 to 20 elements, 3.95-3.99 from 20 to 40
    assert np.all(r > 3.7) and np.all(r[-1] > 3.9) and np.all(r < 4.1)


def rayleigh_free_free_det(omega, L, A, I):
    """Determinant of the free-free Rayleigh beam's boundary conditions (EI w'' = 0, EI w''' + rho I w^2 w' = 0)."""
    a, b, c = E * I, RHO * I * omega**2, RHO * A * omega**2
    root = np.sqrt(b**2 + 4 * a * c)
    # EI w'''' + rho I w^2 w'' - rho A w^2 w = 0: s^2 = (-b +- root) / 2a
    al, be = np.sqrt((root - b) / (2 * a)), np.sqrt((root + b) / (2 * a))

    def rows(z):
        ch, sh, co, si = np.cosh(al * z), np.sinh(al * z), np.cos(be * z), np.sin(be * z)
        d1 = np.array([al * sh, al * ch, -be * si, be * co])
        d2 = np.array([al**2 * ch, al**2 * sh, -be**2 * co, -be**2 * si])
        d3 = np.array([al**3 * sh, al**3 * ch, be**3 * si, -be**3 * co])
        return [d2, a * d3 + b * d1]

    return np.linalg.det(np.array(rows(0.0) + rows(L)))


def test_free_free_rayleigh_beam_with_rotary_inertia_converges_to_its_closed_form():
    # r/L = 0.02: rotary inertia lowers mode 5 by about 8 %, far above the discretisation error
    L, A, I = 10.0, 0.01, 4e-4
    omega_eb = BETA_L_FREE**2 / L**2 * np.sqrt(E * I / (RHO * A))
    grid = np.linspace(0.5 * omega_eb[0], 1.001 * omega_eb[-1], 4000)
    d = np.array([rayleigh_free_free_det(w, L, A, I) for w in grid])
    brackets = np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))
    exact = np.array([brentq(rayleigh_free_free_det, grid[k], grid[k + 1], args=(L, A, I), xtol=1e-12)
                      for k in brackets[:5]]) / (2 * np.pi)
    assert np.all(exact < omega_eb / (2 * np.pi)) and exact[-1] < 0.95 * omega_eb[-1] / (2 * np.pi)
    v = beam(10, L, A, I)
    errs = []
    for k in (1, 2, 4):
        f = bending_frequencies_hz(BeamComponent(v.refined(k).parts[0]))  # rotary inertia on: the default
        assert np.all(f[2:7] >= exact * (1 - 1e-12))
        errs.append(f[2:7] / exact - 1)
    assert np.max(errs[-1]) < 4e-5  # observed 2.2e-5 (mode 5, 40 elements)
    r = rates(errs)
    assert np.all(r > 3.7) and np.all(r[-1] > 3.9) and np.all(r < 4.1)  # observed 3.79-3.99, as above


def pinned_pinned(n_el, A, I, L=10.0, rotary_inertia=True):
    comp = BeamComponent(beam(n_el, L, A, I).parts[0], rotary_inertia=rotary_inertia)
    return bending_frequencies_hz(comp, fixed_w_nodes=(0, n_el))[:5]


def test_pinned_pinned_rayleigh_beam_closed_form():
    L, A, I = 10.0, 0.01, 4e-4
    k = np.arange(1, 6) * np.pi / L
    exact = np.sqrt(E * I * k**4 / (RHO * A + RHO * I * k**2)) / (2 * np.pi)
    errs = []
    for n_el in (10, 20, 40):
        f = pinned_pinned(n_el, A, I, L)
        assert np.all(f >= exact * (1 - 1e-12))
        errs.append(f / exact - 1)
    assert np.max(errs[-1]) < 3e-5  # observed 1.6e-5 (mode 5, 40 elements)
    r = rates(errs)
    assert np.all(r > 3.8) and np.all(r < 4.2)


def test_rotary_inertia_shift_is_the_rayleigh_correction():
    # with and without the rotary-inertia term, on one mesh: the ratio is the closed form's
    # 1/sqrt(1 + r^2 k^2) (the discretisation errors of the two runs nearly cancel)
    L, A, I = 10.0, 0.01, 4e-4
    k = np.arange(1, 6) * np.pi / L
    expected = 1 / np.sqrt(1 + I / A * k**2)
    ratio = pinned_pinned(80, A, I, L) / pinned_pinned(80, A, I, L, rotary_inertia=False)
    assert 1 - expected[-1] > 0.04  # the effect tested is large: 4.6 % on mode 5
    assert np.abs(ratio / expected - 1).max() < 1e-7  # observed 1.1e-8


def tip_mass_equation(bl, mu):
    return 1 + np.cos(bl) * np.cosh(bl) + mu * bl * (np.cos(bl) * np.sinh(bl) - np.sin(bl) * np.cosh(bl))


def test_cantilever_with_tip_mass_closed_form():
    L, A, I = 10.0, 0.01, 1e-6
    m_beam = RHO * A * L
    m_tip = 0.7 * m_beam
    mu = m_tip / m_beam
    grid = np.linspace(0.5, 12.0, 5000)
    g = tip_mass_equation(grid, mu)
    br = np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:]))
    bl = np.array([brentq(tip_mass_equation, grid[k], grid[k + 1], args=(mu,), xtol=1e-14) for k in br[:3]])
    assert bl[0] < 1.8751  # the tip mass lowers the bare cantilever's 1.8751
    exact = bl**2 / (2 * np.pi * L**2) * np.sqrt(E * I / (RHO * A))
    tip = LumpedMass("tip", "beam", L, m_tip)
    errs = []
    for n_el in (5, 10, 20):  # finer meshes reach the eigen-solver's round-off on mode 1 (1e-9)
        comp = BeamComponent(beam(n_el, L, A, I).parts[0], lumped_masses=(tip,), rotary_inertia=False)
        f = bending_frequencies_hz(comp, fixed_nodes=(0,))[:3]
        errs.append(f / exact - 1)
    assert np.all(np.array(errs) >= -1e-12)
    assert np.max(errs[-1]) < 2e-5  # observed 1.1e-5 (mode 3, 20 elements)
    assert np.all(rates(errs) > 3.8)


def test_rigid_rotation_about_any_point_stores_no_strain_energy_and_the_right_kinetic_energy():
    L, A, I = 10.0, 0.01, 4e-4
    comp = BeamComponent(beam(7, L, A, I).parts[0])
    for z0 in (-3.0, 2.2, 10.0):
        r = rigid_body_shapes(comp.node_z, z0)
        assert np.abs(comp.K @ r).max() < 1e-12 * abs(comp.K).max() * np.abs(r).max()
        pitch = r[:, 2]
        # int rho A (z - z0)^2 dz + rho I L: translation about z0 plus the sections' own rotation
        expected = RHO * A * ((L - z0)**3 + z0**3) / 3 + RHO * I * L
        assert pitch @ comp.M @ pitch == pytest.approx(expected, rel=1e-13)


def test_vehicle_fem_of_a_single_beam_is_its_component():
    # the assembled one-part FEM has the component's bending and axial frequencies, and three rigid modes
    v = beam(12)
    fem = flexlv.fem_model(v)
    assert fem.n_rigid == 3
    comp = BeamComponent(v.parts[0])
    lam = sla.eigvalsh(comp.K.toarray(), comp.M.toarray())
    ref = np.sqrt(np.abs(lam[3:9])) / (2 * np.pi)
    assert np.allclose(fem.frequencies(9)[3:], ref, rtol=1e-9)
