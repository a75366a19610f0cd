"""Property tests: invariants of the FE model and the reductions over random valid vehicles (hypothesis).

Each vehicle is a main part with up to three pods, each pod held by one rigid joint or by two hinges at
different stations (so that the vehicle is connected and has no mechanism: exactly three rigid modes).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flexlv
from flexlv.cms import reduce
from flexlv.fem.assembly import PartsFE

N_EXAMPLES = 50
SETTINGS = settings(max_examples=N_EXAMPLES, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@st.composite
def vehicles(draw, min_pods=0):
    """A random connected planar vehicle of uniform beam parts (SI units, plausible materials)."""
    def part(name, n_min, n_max, z0=0.0):
        n = draw(st.integers(n_min, n_max))
        h = draw(st.floats(0.5, 3.0))
        radius = draw(st.floats(0.3, 2.0))  # thin-walled tube of radius r, wall t
        wall = draw(st.floats(0.005, 0.03))
        A = 2 * np.pi * radius * wall
        I = np.pi * radius**3 * wall
        E = draw(st.floats(50e9, 210e9))
        rho = draw(st.floats(1500.0, 8000.0))
        return flexlv.Part(name, n * h, n, E, A, I, rho, z_bottom_m=z0, retained_modes=None)

    main = part("main", 6, 12)
    h = main.length_m / main.n_elements
    parts, joints = [main], []
    for k in range(draw(st.integers(min_pods, 3))):
        n_pod = draw(st.integers(2, min(6, main.n_elements)))
        start = draw(st.integers(0, main.n_elements - n_pod))
        pod = flexlv.Part(f"pod{k}", n_pod * h, n_pod, draw(st.floats(50e9, 210e9)), main.A_m2 * 0.3,
                          main.I_m4 * 0.1, draw(st.floats(1500.0, 8000.0)), z_bottom_m=start * h)
        parts.append(pod)
        if draw(st.booleans()):
            joints.append(flexlv.Joint(pod.name, "main", pod.z_bottom_m + h * draw(st.integers(0, n_pod)), "rigid"))
        else:
            a, b = sorted(draw(st.lists(st.integers(0, n_pod), min_size=2, max_size=2, unique=True)))
            joints += [flexlv.Joint(pod.name, "main", pod.z_bottom_m + a * h, "hinge"),
                       flexlv.Joint(pod.name, "main", pod.z_bottom_m + b * h, "hinge")]
    engine = flexlv.Engine("F", "main", 0.0, 1e6)
    return flexlv.Vehicle("random", tuple(parts), tuple(joints), (engine,), main_part="main")


def _dense(a):
    return a.toarray() if hasattr(a, "toarray") else np.asarray(a)


@SETTINGS
@given(vehicles())
def test_fem_matrices_are_symmetric_and_semidefinite_with_three_rigid_modes(v):
    fem = flexlv.fem_model(v)
    M, K = _dense(fem.M), _dense(fem.K)
    assert np.array_equal(M, M.T) and np.array_equal(K, K.T)
    assert np.linalg.eigvalsh(M).min() > 0
    lam = np.linalg.eigvalsh(K)
    assert lam.min() > -1e-9 * lam.max()
    assert fem.n_rigid == 3
    basis = fem.modal_analysis()
    # the rigid modes are the geometric ones: K annihilates them
    assert np.abs(K @ basis.shapes[:, :3]).max() <= 1e-9 * np.abs(K).max()


@SETTINGS
@given(vehicles())
def test_mass_and_mass_centre_bookkeeping(v):
    fem = flexlv.fem_model(v)
    parts = PartsFE(v)
    r = parts.rigid_body_shapes()[parts.independent_dofs]
    M = _dense(fem.M)
    mass = sum(p.density_kg_m3 * p.A_m2 * p.length_m for p in v.parts)
    assert r[:, 0] @ M @ r[:, 0] == pytest.approx(mass, rel=1e-12)  # axial translation
    assert r[:, 1] @ M @ r[:, 1] == pytest.approx(mass, rel=1e-12)  # transverse translation
    # the pitch shape is about the mass centre: no coupling with the transverse translation
    assert abs(r[:, 1] @ M @ r[:, 2]) <= 1e-9 * mass * v.part("main").length_m
    zc = sum(p.density_kg_m3 * p.A_m2 * p.length_m * (p.z_bottom_m + p.length_m / 2) for p in v.parts) / mass
    assert v.mass_centre_z_m == pytest.approx(zc, rel=1e-12)


@SETTINGS
@given(vehicles(min_pods=1), st.floats(0.3, 0.9))
def test_fixed_interface_frequencies_bound_the_fem_from_above(v, frac):
    fem = flexlv.fem_model(v)
    parts = PartsFE(v)
    keep = {p.name: max(1, min(int(frac * p.n_dofs), p.n_dofs - parts.interface_dofs(i).size))
            for i, p in enumerate(v.parts)}
    cb = reduce(v, "fixed-interface", keep=keep)
    n = min(cb.n_dofs, 15)
    f0, f = fem.frequencies(n), cb.frequencies(n)
    assert np.all(f[3:] >= f0[3:] * (1 - 1e-9))  # Rayleigh-Ritz: a Ritz model never undershoots


@SETTINGS
@given(vehicles(min_pods=1))
def test_all_modes_kept_equals_the_fem(v):
    fem = flexlv.fem_model(v)
    parts = PartsFE(v)
    f0 = fem.frequencies()
    fi = reduce(v, "free-interface", keep={p.name: p.n_dofs for p in v.parts})
    cb = reduce(v, "fixed-interface",
                keep={p.name: p.n_dofs - parts.interface_dofs(i).size for i, p in enumerate(v.parts)})
    for model in (fi, cb):
        assert model.n_dofs == fem.n_dofs
        f = model.frequencies()
        assert np.abs(f[3:] / f0[3:] - 1).max() < 1e-8
