"""Stepped parts and added masses: the mesh, the FE matrices and the mass bookkeeping."""

import numpy as np
import pytest
import scipy.linalg as sla

import flexlv
from flexlv.fem import BeamComponent, rigid_body_shapes
from flexlv.fem.assembly import PartsFE
from flexlv.vehicle import DistributedMass, LumpedMass, Part, Segment, Vehicle

E, RHO = 72e9, 2710.0


def test_equal_segments_are_the_uniform_part():
    uniform = Part("core", 55.0, 55, E, 1.2177, 1.5902, RHO)
    stepped = Part.stepped("core", [Segment(20.0, 20, E, 1.2177, 1.5902, RHO), Segment(35.0, 35, E, 1.2177, 1.5902, RHO)])
    assert (stepped.length_m, stepped.n_elements, stepped.E_Pa, stepped.A_m2) == (55.0, 55, E, 1.2177)
    assert stepped.element_length_m == 1.0
    assert np.array_equal(stepped.node_stations_m, uniform.node_stations_m)
    cu, cs = BeamComponent(uniform), BeamComponent(stepped)
    for a, b in ((cu.M, cs.M), (cu.K, cs.K)):
        assert np.abs((a - b).toarray()).max() <= 1e-12 * abs(a).max()
    fu = sla.eigvalsh(cu.K.toarray(), cu.M.toarray())
    fs = sla.eigvalsh(cs.K.toarray(), cs.M.toarray())
    assert np.allclose(fs[3:], fu[3:], rtol=1e-12)


def test_stepped_mesh_api():
    p = Part.stepped("core", [Segment(2.0, 4, E, 1.6, 2.2, RHO), Segment(8.0, 8, E, 1.2, 1.5, 2800.0)], z_bottom_m=3.0)
    assert p.is_stepped and p.n_elements == 12 and p.n_nodes == 13 and p.n_dofs == 39
    assert p.A_m2 is None and p.density_kg_m3 is None and p.E_Pa == E and p.element_length_m is None
    assert p.z_top_m == 13.0
    assert np.allclose(p.node_stations_m, np.r_[3.0 + 0.5 * np.arange(4), 5.0 + np.arange(9)])
    assert p.node_at(4.5) == 3 and p.node_at(6.0) == 5 and p.node_at(5.25) is None
    assert p.contains(13.0) and not p.contains(13.1)
    assert p.mass_kg == pytest.approx(RHO * 1.6 * 2.0 + 2800.0 * 1.2 * 8.0, rel=1e-15)
    r = p.refined(3)
    assert [s.n_elements for s in r.segments] == [12, 24] and r.node_at(6.0) == 15
    with pytest.raises(flexlv.VehicleError, match="length_m = 11.0 contradicts its segments"):
        Part("core", 11.0, segments=p.segments)


def test_hermite_interpolation_is_exact_on_a_non_uniform_mesh():
    p = Part.stepped("b", [Segment(1.0, 3, E, 0.1, 0.01, RHO), Segment(2.0, 2, E, 0.1, 0.01, RHO),
                          Segment(1.5, 5, E, 0.1, 0.01, RHO)])
    comp = BeamComponent(p)
    z = comp.node_z
    w = lambda s: 0.2 * s**3 - 0.7 * s**2 + s - 1
    dw = lambda s: 0.6 * s**2 - 1.4 * s + 1
    u = lambda s: -2 * s + 0.5
    x = np.zeros(comp.n_dofs)
    x[0::3], x[1::3], x[2::3] = w(z), u(z), dw(z)
    for zz in (0.0, 0.2, 1.0, 1.7, 3.0, 3.01, 4.49, 4.5):
        for q, f in (("w", w), ("u", u), ("theta", dw)):
            idx, wt = comp.interpolation(zz, q)
            assert wt @ x[idx] == pytest.approx(f(zz), rel=1e-12, abs=1e-12)


def loaded_vehicle():
    core = Part.stepped("core", [Segment(2.0, 2, E, 1.6, 2.2, RHO), Segment(18.0, 9, E, 1.2, 1.5, RHO),
                                 Segment(10.0, 20, 70e9, 0.8, 0.7, 2800.0)])
    booster = Part("booster", 15.0, 15, E, 0.5454, 0.3215, RHO)
    dist = (DistributedMass("lox", "core", 2.3, 19.1, 3000.0), DistributedMass("fuel", "core", 19.1, 27.77, 1200.0),
            DistributedMass("prop", "booster", 0.5, 13.5, 700.0))
    lumped = (LumpedMass("engine", "core", 0.0, 3000.0, 2500.0), LumpedMass("payload", "core", 28.9, 5000.0, 9000.0),
              LumpedMass("b_engine", "booster", 0.6, 900.0, 400.0))
    joints = (flexlv.Joint("booster", "core", 1.0), flexlv.Joint("booster", "core", 14.0))
    return Vehicle("loaded", (core, booster), joints=joints, lumped_masses=lumped, distributed_masses=dist)


def hand_sums(v):
    """Mass (kg), first and second moments about z = 0, summed term by term (structure, tanks, lumps)."""
    m = s1 = s2 = 0.0
    segs = [("core", 0.0, 2.0, RHO * 1.6, RHO * 2.2), ("core", 2.0, 20.0, RHO * 1.2, RHO * 1.5),
            ("core", 20.0, 30.0, 2800.0 * 0.8, 2800.0 * 0.7), ("booster", 0.0, 15.0, RHO * 0.5454, RHO * 0.3215)]
    for _, a, b, mu, rho_i in segs:
        m += mu * (b - a)
        s1 += mu * (b * b - a * a) / 2
        s2 += mu * (b**3 - a**3) / 3 + rho_i * (b - a)  # the sections' rotary inertia, rho I per length
    for a, b, mu in ((2.3, 19.1, 3000.0), (19.1, 27.77, 1200.0), (0.5, 13.5, 700.0)):
        m += mu * (b - a)
        s1 += mu * (b * b - a * a) / 2
        s2 += mu * (b**3 - a**3) / 3
    for z, mass, J in ((0.0, 3000.0, 2500.0), (28.9, 5000.0, 9000.0), (0.6, 900.0, 400.0)):
        m += mass
        s1 += mass * z
        s2 += mass * z * z + J
    return m, s1, s2


def test_mass_properties_from_the_fe_mass_matrix_equal_hand_sums():
    v = loaded_vehicle()
    m, s1, s2 = hand_sums(v)
    zcg = s1 / m
    Jcg = s2 - m * zcg**2
    parts = PartsFE(v)
    Mp = parts.M
    z_nodes = np.concatenate([c.node_z for c in parts.components])
    r0 = rigid_body_shapes(z_nodes, 0.0)  # translations and pitch about z = 0, in part space
    assert r0[:, 1] @ Mp @ r0[:, 1] == pytest.approx(m, rel=1e-12)
    assert r0[:, 0] @ Mp @ r0[:, 0] == pytest.approx(m, rel=1e-12)
    assert r0[:, 1] @ Mp @ r0[:, 2] == pytest.approx(s1, rel=1e-12)
    assert r0[:, 2] @ Mp @ r0[:, 2] == pytest.approx(s2, rel=1e-12)
    # the vehicle's own arithmetic, and the shapes about the mass centre
    assert v.mass_kg == pytest.approx(m, rel=1e-12)
    assert v.mass_centre_z_m == pytest.approx(zcg, rel=1e-12)
    assert v.pitch_inertia_kg_m2 == pytest.approx(Jcg, rel=1e-12)
    r = parts.rigid_body_shapes()
    assert r[:, 2] @ Mp @ r[:, 2] == pytest.approx(Jcg, rel=1e-12)
    assert abs(r[:, 1] @ Mp @ r[:, 2]) < 1e-12 * m * 30.0
    # each component's rigid modes are mass-normalised and mutually M-orthogonal
    for c in parts.components:
        R = c.rigid_body_modes()
        assert np.abs(R.T @ c.M @ R - np.eye(3)).max() < 1e-13
        assert np.abs(c.K @ R).max() < 1e-12 * abs(c.K).max()


def test_loaded_vehicle_fem_has_three_rigid_modes_and_every_method_synthesises():
    from flexlv.cms import reduce
    v = loaded_vehicle()
    fem = flexlv.fem_model(v)
    assert fem.n_rigid == 3
    f0 = fem.frequencies(12)
    r = reduce(v, "double-compatible")
    assert r.n_rigid == 3
    f = r.frequencies(12)
    assert np.all(f[3:] >= f0[3:] * (1 - 1e-9))


def test_added_masses_lower_the_frequencies():
    v = loaded_vehicle()
    bare = Vehicle("bare", v.parts, joints=v.joints)
    f_bare = flexlv.fem_model(bare).frequencies(10)[3:]
    f_loaded = flexlv.fem_model(v).frequencies(10)[3:]
    assert np.all(f_loaded < f_bare)


def test_refined_keeps_masses_and_mass_properties():
    v = loaded_vehicle()
    v3 = v.refined(3)
    assert v3.part("core").n_elements == 3 * v.part("core").n_elements
    assert v3.mass_kg == pytest.approx(v.mass_kg, rel=1e-14)
    r = PartsFE(v3).rigid_body_shapes()
    assert r[:, 1] @ PartsFE(v3).M @ r[:, 1] == pytest.approx(v.mass_kg, rel=1e-12)


def test_stepped_part_from_a_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("""
[[parts]]
name = "core"
E_Pa = 72.0e9
density_kg_m3 = 2710.0
I_m4 = 1.0
mass_kg = 3.270e4

[[parts.segments]]
length_m = 10.0
n_elements = 10
A_m2 = 1.0

[[parts.segments]]
length_m = 5.0
n_elements = 10
A_m2 = 0.4
I_m4 = 0.3
density_kg_m3 = 2800.0
""")
    v = Vehicle.from_toml(path)
    p = v.part("core")
    assert [s.A_m2 for s in p.segments] == [1.0, 0.4]
    assert [s.I_m4 for s in p.segments] == [1.0, 0.3]  # part-level value is the default
    assert [s.density_kg_m3 for s in p.segments] == [2710.0, 2800.0]
    assert p.mass_kg == pytest.approx(2710.0 * 10.0 + 2800.0 * 0.4 * 5.0, rel=1e-15)
