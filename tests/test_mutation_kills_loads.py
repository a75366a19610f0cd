"""Mutation kill tests for flexlv.loads; see docs/mutation/loads.md.

Filled in by the mutation triage; each test names the mutants it kills and what it checks against.
Part "a": the element and mass helpers, the force builders and ``load_transformation`` itself.

The references are closed forms of the free vehicle in inertia relief (rigid-body accelerations from
the parts' data by hand, the section loads as the sums of the inertia and applied forces above each
cut), the resultants of the distributed forces (integrals of q), and second routes (the element-stiffness
route, the FE model for a reduced one).  Nothing below is copied from flexlv's output.
"""

import numpy as np
import pytest
import scipy.sparse as sp

import flexlv
from flexlv import FlexlvError
from flexlv import loads as L
from flexlv.loads import (
    line_force,
    load_label,
    load_transformation,
    point_force,
    static_section_loads,
)

E, A, I, RHO = 70e9, 0.05, 0.02, 2700.0


def _vehicle(lumped=(), dist=(), length=10.0, n_el=8, z_b=0.0):
    """One uniform free beam with an engine at its bottom, lumped (z, m, J) and distributed (a, b, mu) masses."""
    return flexlv.Vehicle.from_dict({
        "parts": [{"name": "b", "length_m": length, "n_elements": n_el, "E_Pa": E, "A_m2": A, "I_m4": I,
                   "density_kg_m3": RHO, "z_bottom_m": z_b}],
        "engines": [{"name": "e", "part": "b", "z_m": z_b, "thrust_N": 1e5}],
        "lumped_masses": [{"name": f"m{i}", "part": "b", "z_m": z, "mass_kg": m, "pitch_inertia_kg_m2": J}
                          for i, (z, m, J) in enumerate(lumped)],
        "distributed_masses": [{"name": f"d{i}", "part": "b", "z_from_m": a, "z_to_m": b, "mass_per_length_kg_m": mu}
                               for i, (a, b, mu) in enumerate(dist)]})


def _hand(lumped, dist, z_b, length, zs, F=1.0, z_F=None, on_node_tol=0.0):
    """V, M at the cuts zs of the free beam under a lateral force F at z_F, by hand (inertia relief).

    Rigid body: a(z) = a0 + alpha z from [[m, S], [S, I0]] [a0, alpha] = [F, F z_F] (mass, first and
    second moments about z = 0, the sections' rotary inertia rho I L and the masses' own J included).
    Section loads: inertia of everything strictly above the cut minus the applied force above it; a
    lumped mass within ``on_node_tol`` of the cut's node belongs to the lower side (the module's convention).
    """
    z_F = z_b if z_F is None else z_F
    mu_s, rI = RHO * A, RHO * I
    segs = [(z_b, z_b + length, mu_s)] + list(dist)

    def P(n, lo, hi):
        return (hi**(n + 1) - lo**(n + 1)) / (n + 1)

    m = sum(mu * P(0, a, b) for a, b, mu in segs) + sum(mm for _, mm, _ in lumped)
    S = sum(mu * P(1, a, b) for a, b, mu in segs) + sum(mm * z for z, mm, _ in lumped)
    I0 = sum(mu * P(2, a, b) for a, b, mu in segs) + rI * length + sum(mm * z * z + J for z, mm, J in lumped)
    a0, al = np.linalg.solve([[m, S], [S, I0]], [F, F * z_F])
    V, M = [], []
    for zk in zs:
        v = mo = 0.0
        for a, b, mu in segs:
            lo, hi = max(a, zk), b
            if hi > lo:
                v += mu * (a0 * P(0, lo, hi) + al * P(1, lo, hi))
                mo += mu * (a0 * (P(1, lo, hi) - zk * P(0, lo, hi)) + al * (P(2, lo, hi) - zk * P(1, lo, hi)))
        mo += rI * al * (z_b + length - zk)
        for z, mm, J in lumped:
            if z - zk > on_node_tol:
                acc = a0 + al * z
                v += mm * acc
                mo += mm * acc * (z - zk) + J * al
        if z_F > zk:
            v -= F
            mo -= F * (z_F - zk)
        V.append(v)
        M.append(mo)
    V[-1] = M[-1] = 0.0   # the top node carries no load
    return np.array(V), np.array(M)


# masses on the bottom node (two: they add), between nodes, on an interior node, in the last element, on the top node;
# tanks with ends inside elements and one from the bottom node; elements 1.25 m long (not 1)
LUMPED = [(0.0, 800.0, 20.0), (0.0, 150.0, 5.0), (3.4, 400.0, 30.0), (6.25, 500.0, 40.0), (9.6, 120.0, 3.0),
          (10.0, 300.0, 10.0)]
DIST = [(2.5, 7.3, 300.0), (0.0, 1.25, 200.0), (8.0, 9.1, 120.0)]


@pytest.fixture(scope="module")
def loaded():
    return flexlv.fem_model(_vehicle(LUMPED, DIST))


def _diagrams(model, part="b", **kw):
    ltm = load_transformation(model, inputs=["e_lat"], parts=part, **kw)
    qs = ltm.quasi_static([1.0])
    return ltm.z_m[0::2], qs[1::2], qs[0::2]


@pytest.mark.parametrize("kw", [{"n_modes": 0}, {"n_modes": 0, "route": "element-stiffness"},
                                {"method": "mode-displacement"}])
def test_added_masses_give_the_hand_diagram(loaded, kw):
    """_element_matrices (mass split, lumped-mass side of a cut, partial tanks), _rigid_modes, routes.

    Kills the element-mass mutants of ``_element_matrices`` (searchsorted sides, clip bounds, the on-node
    rule), the rigid-mode ones of ``_rigid_modes`` and ``load_transformation``.  Observed error: MA 1e-15,
    element-stiffness 1e-14, MD (all modes) ~1e-12 of F L.
    """
    z, V, M = _diagrams(loaded, **kw)
    Vh, Mh = _hand(LUMPED, DIST, 0.0, 10.0, z)
    tol = 1e-10 if kw.get("method") == "mode-displacement" else 1e-13
    assert np.abs(V - Vh).max() <= tol
    assert np.abs(M - Mh).max() <= tol * 10.0


def test_a_raised_beam_and_a_short_beam_give_the_hand_diagram():
    """A part not starting at z = 0 (the bottom-node rule compares z_m with z[0]); a 1 m part, where the node
    tolerance is NODE_TOL (a mass 1.5e-9 m above a node is above the cut; a station 1.5e-9 m off is no node).
    """
    lumped = [(5.0, 700.0, 10.0), (7.5, 300.0, 20.0)]
    dist = [(5.0, 6.0, 100.0), (8.75, 11.0, 80.0)]
    fem = flexlv.fem_model(_vehicle(lumped, dist, z_b=5.0))
    z, V, M = _diagrams(fem, n_modes=0)
    Vh, Mh = _hand(lumped, dist, 5.0, 10.0, z)
    assert np.abs(V - Vh).max() <= 1e-13 and np.abs(M - Mh).max() <= 1e-12   # observed ~1e-15
    d = 1.5e-9
    lumped = [(d, 50.0, 0.1), (0.5 + d, 30.0, 0.2)]
    short = flexlv.fem_model(_vehicle(lumped, (), length=1.0, n_el=4))
    z, V, M = _diagrams(short, n_modes=0)
    Vh, Mh = _hand(lumped, (), 0.0, 1.0, z)
    assert np.abs(V - Vh).max() <= 1e-12 and np.abs(M - Mh).max() <= 1e-12   # observed ~1e-16
    with pytest.raises(FlexlvError, match="not a node"):
        load_transformation(short, stations=[("b", 0.25 + d)], inputs=["e_lat"])


def test_a_one_element_part_with_a_bottom_mass():
    """_bottom_node_mass reads the element length z[1] - z[0]: a one-element part has no z[2]."""
    lumped = [(0.0, 200.0, 3.0)]
    fem = flexlv.fem_model(_vehicle(lumped, (), length=2.0, n_el=1))
    z, V, M = _diagrams(fem, n_modes=0)
    Vh, Mh = _hand(lumped, (), 0.0, 2.0, z)
    assert np.abs(V - Vh).max() <= 1e-13 and np.abs(M - Mh).max() <= 1e-13


def _first_at_distance(z_node, d, toward):
    """The float z with |z - z_node| == d exactly (stepping one ulp at a time from z_node + d), or None."""
    z = z_node + d
    for _ in range(64):
        if abs(z - z_node) == d:
            return z
        z = np.nextafter(z, toward) if abs(z - z_node) > d else np.nextafter(z, -toward)
    return None


def test_light_masses_within_the_node_tolerance_belong_to_the_lower_side():
    """_element_matrices / _bottom_node_mass: a mass within NODE_TOL * L of a node (here up to exactly that
    distance) is on the node: below the cut there (the module's convention), part of the bottom node's mass.

    Light masses (1 g), so that the element mass split's check passes despite bug 1 (a heavy mass there
    raises the internal error: see the xfail test below); a side error moves m a = 1e-3 kg * ~5e-4 m/s^2.
    """
    tol = 1e-9 * 10.0
    z_tol = _first_at_distance(5.0, tol, 10.0)
    z_btm = _first_at_distance(0.0, tol, 10.0)
    lumped = [(2.5 + 0.5 * tol, 1e-3, 0.0), (3.75 - 0.5 * tol, 1e-3, 0.0), (0.5 * tol, 1e-3, 0.0)]
    lumped += [(z, 1e-3, 0.0) for z in (z_tol, z_btm) if z is not None]
    fem = flexlv.fem_model(_vehicle(lumped, ()))
    z, V, M = _diagrams(fem, n_modes=0)
    Vh, Mh = _hand(lumped, (), 0.0, 10.0, z, on_node_tol=tol)
    # observed ~1e-16; the rigid-body motion of the hand uses the masses' own z (a 1e-8 m shift: 1e-17)
    assert np.abs(V - Vh).max() <= 1e-13 and np.abs(M - Mh).max() <= 1e-12


@pytest.mark.xfail(strict=True, reason="bug: a heavy lumped mass within NODE_TOL * L of a node (not on it) "
                                       "raises 'internal: the element mass split ... does not sum'")
@pytest.mark.parametrize("z_node", [6.25, 0.0])
def test_heavy_mass_within_the_node_tolerance(z_node):
    """Bug 1: the loads should be the hand diagram with the mass on the node's lower side (or on the bottom node).

    A mutant that disables the mass-split check (NaN in the bottom-node mass, a threshold of max|M|) XPASSes it.
    """
    tol = 1e-9 * 10.0
    lumped = [(z_node + 0.5 * tol, 500.0, 40.0)]
    fem = flexlv.fem_model(_vehicle(lumped, ()))
    z, V, M = _diagrams(fem, n_modes=0)
    Vh, Mh = _hand(lumped, (), 0.0, 10.0, z, on_node_tol=tol)
    assert np.abs(V - Vh).max() <= 1e-7 and np.abs(M - Mh).max() <= 1e-6   # the mass moved by 5e-9 m


def test_stations_within_the_node_tolerance_and_the_nearest_nodes_in_the_message(loaded):
    """_node_of: a station within NODE_TOL * L of a node is that node; off it the message names the two nodes."""
    tol = 1e-9 * 10.0
    ltm = load_transformation(loaded, stations=[("b", 2.5 + 0.5 * tol), ("b", 3.75 - 0.9 * tol)], inputs=["e_lat"])
    assert ltm.labels == ("M_b_z2p5", "V_b_z2p5", "M_b_z3p75", "V_b_z3p75")
    # exactly at the tolerance from the bottom node (z = tol itself): still the node (an inclusive bound)
    assert load_transformation(loaded, stations=[("b", tol)], inputs=["e_lat"]).labels[0] == "M_b_z0"
    with pytest.raises(FlexlvError, match=r"nearest: 5, 6\.25 m"):
        load_transformation(loaded, stations=[("b", 5.5)], inputs=["e_lat"])
    with pytest.raises(FlexlvError, match=r"nearest: 0, 1\.25 m"):
        load_transformation(loaded, stations=[("b", 0.3)], inputs=["e_lat"])


# ------------------------------------------------------------------ two parts, two hinges
def _pair():
    """A core (10 m, 5 elements) and a booster (z 2-8 m, 3 elements) hinged at both ends: axially indeterminate."""
    part = {"E_Pa": E, "A_m2": A, "I_m4": I, "density_kg_m3": RHO}
    return flexlv.Vehicle.from_dict({
        "parts": [dict(name="core", length_m=10.0, n_elements=5, **part),
                  dict(name="boost", length_m=6.0, n_elements=3, z_bottom_m=2.0, **part)],
        "joints": [{"parts": ["boost", "core"], "z_m": 2.0, "type": "hinge"},
                   {"parts": ["boost", "core"], "z_m": 8.0, "type": "hinge"}],
        "engines": [{"name": "c", "part": "core", "z_m": 0.0, "thrust_N": 2e5},
                    {"name": "s", "part": "boost", "z_m": 2.0, "thrust_N": 1e5}],
        "lumped_masses": [{"name": "bm", "part": "boost", "z_m": 2.0, "mass_kg": 300.0, "pitch_inertia_kg_m2": 2.0},
                          {"name": "cm", "part": "core", "z_m": 4.0, "mass_kg": 100.0}]})


@pytest.fixture(scope="module")
def pair():
    return flexlv.fem_model(_pair())


def test_joint_forces_of_an_indeterminate_pair_equal_the_element_stiffness_route(pair):
    """_joint_forces: the force summation (joint forces from the parts' equations) against K_e u_MA, M V N.

    The two hinges share the axial load in proportion to the stiffnesses: only the part equations
    (K u + M a - f) give it, so a sign error there shows in N.  Observed difference 1e-12 of the peak.
    """
    kw = {"quantities": ("M", "V", "N"), "inputs": ["c_lat", "c_ax", "s_lat", "s_ax"], "n_modes": 0}
    fs = load_transformation(pair, **kw)
    st = load_transformation(pair, route="element-stiffness", **kw)
    assert np.abs(fs.F - st.F).max() <= 1e-9 * np.abs(st.F).max()
    assert np.abs(st.F).max() > 0.1


def test_reduced_model_joint_forces_are_corrected_to_equilibrium(pair):
    """_joint_forces' least-squares correction: on a reduced model the booster's determinate loads equal the FEM's.

    The booster's lateral hinge forces follow from its own equilibrium; the reduced part equations
    hold only in the reduced sense, so without the correction the booster's M and V would be off.
    """
    from flexlv.cms import reduce
    red = reduce(pair.vehicle, "free-interface", keep=5)
    a = static_section_loads(red, {"s_lat": 1.0}, parts=["boost"])
    b = static_section_loads(pair, {"s_lat": 1.0}, parts=["boost"])
    assert np.abs(a.values - b.values).max() <= 1e-12 * np.abs(b.values).max()


# ------------------------------------------------------------------ forces
def _moments(model, vec, part=0):
    """Resultant force (w), axial (u) and moment about z = 0 of a part-space nodal load vector."""
    pf = model.parts
    z = pf.components[part].node_z
    v = vec[pf.part_slice(part)].reshape(z.size, 3)
    return v[:, 0].sum(), v[:, 1].sum(), (v[:, 0] * z + v[:, 2]).sum()


def test_line_force_resultants_of_a_linear_load(loaded):
    """line_force: int q and int q z for q linear between (z0, q0) and (z1, q1), ends inside elements (l = 1.25)."""
    z0, z1, q0, q1 = 1.7, 8.6, 40.0, -15.0
    f = line_force(loaded, "b", z0, z1, (q0, q1))
    W, U, Mz = _moments(loaded, f.vector)
    # int q dz and int q z dz of the linear q, by hand
    R = (q0 + q1) / 2 * (z1 - z0)
    slope = (q1 - q0) / (z1 - z0)
    first = q0 * (z1**2 - z0**2) / 2 + slope * ((z1**3 - z0**3) / 3 - z0 * (z1**2 - z0**2) / 2)
    assert W == pytest.approx(R, rel=1e-13) and Mz == pytest.approx(first, rel=1e-13) and U == 0.0
    # the same with [z0, z1] as a list
    assert np.array_equal(line_force(loaded, "b", z0, z1, [q0, q1]).vector, f.vector)
    # default q = 1 N/m; axial component; a stretch starting on a node
    W, U, Mz = _moments(loaded, line_force(loaded, "b", 2.5, 5.0).vector)
    assert W == pytest.approx(2.5, rel=1e-14) and Mz == pytest.approx((25.0 - 6.25) / 2, rel=1e-14)
    W, U, Mz = _moments(loaded, line_force(loaded, "b", 2.5, 5.0, 3.0, component="u").vector)
    assert U == pytest.approx(7.5, rel=1e-14) and W == 0.0
    # the element loads assemble to the vector
    assert np.allclose(L._assemble_vector(f.element_loads[0], f.vector.size), f.vector, rtol=0, atol=1e-14)


def test_line_force_bad_stretch_and_values_name_the_field(loaded):
    with pytest.raises(FlexlvError, match="inside part"):
        line_force(loaded, "b", 2.0, 12.0)
    with pytest.raises(FlexlvError, match="inside part"):
        line_force(loaded, "b", -1.0, 2.0)
    with pytest.raises(FlexlvError, match="increasing"):
        line_force(loaded, "b", 3.0, 3.0)
    with pytest.raises(FlexlvError, match="force_per_length_N_m"):
        line_force(loaded, "b", 1.0, 3.0, float("nan"))
    with pytest.raises(FlexlvError, match="force_per_length_N_m"):
        line_force(loaded, "b", 1.0, 3.0, (1.0, np.inf))
    with pytest.raises(FlexlvError, match="component"):
        line_force(loaded, "b", 1.0, 3.0, component="theta")


def test_line_force_three_values_name_the_field(loaded):
    """A bug the triage found (numpy's broadcast ValueError, a traceback), fixed; this test failed on the old code."""
    for bad in ((1.0, 2.0, 3.0), [[1.0, 2.0]], np.ones((2, 1))):
        with pytest.raises(FlexlvError, match="force_per_length_N_m"):
            line_force(loaded, "b", 1.0, 3.0, bad)
    assert np.array_equal(line_force(loaded, "b", 1.0, 3.0, [2.0]).vector, line_force(loaded, "b", 1.0, 3.0, 2.0).vector)


def test_line_force_sums_and_scalings(pair):
    """LineForce.__add__/__mul__: loads are linear in the forces (element loads and vectors add, scale)."""
    f1 = line_force(pair, "core", 0.0, 10.0, 2.0)
    f2 = line_force(pair, "core", 3.0, 5.0, (1.0, 4.0))
    f3 = line_force(pair, "boost", 2.0, 8.0, 5.0)
    s = f1 + f2 + f3
    assert isinstance(s, L.LineForce) and set(s.element_loads) == {0, 1}
    assert np.array_equal(s.vector, f1.vector + f2.vector + f3.vector)
    assert np.array_equal(s.element_loads[0], f1.element_loads[0] + f2.element_loads[0])
    assert np.array_equal(s.element_loads[1], f3.element_loads[1])
    assert np.array_equal(f1.element_loads[0], line_force(pair, "core", 0.0, 10.0, 2.0).element_loads[0])  # no aliasing
    g = 2.5 * f2
    h = f3 * -1.0
    assert np.array_equal(g.vector, 2.5 * f2.vector) and np.array_equal(g.element_loads[0], 2.5 * f2.element_loads[0])
    assert np.array_equal(h.vector, -f3.vector) and np.array_equal(h.element_loads[1], -f3.element_loads[1])
    with pytest.raises(TypeError):
        f1 + f1.vector
    # the section loads of the sum are the sum of the section loads
    kw = {"n_modes": 0, "quantities": ("M", "V", "N")}
    ltm = load_transformation(pair, forces={"a": f1, "b": f2, "c": f3, "s": s, "g": g}, **kw)
    F = ltm.F
    assert np.abs(F[:, 3] - F[:, 0] - F[:, 1] - F[:, 2]).max() <= 1e-12 * np.abs(F[:, 3]).max()
    assert np.abs(F[:, 4] - 2.5 * F[:, 1]).max() <= 1e-12 * np.abs(F[:, 4]).max()


def test_point_force_is_a_unit_force_at_the_station(pair):
    """point_force: default transverse component, unit resultant and moment z_m on the right part's DoFs."""
    f = point_force(pair, "boost", 4.0)
    W, U, Mz = _moments(pair, f, part=1)
    assert W == pytest.approx(1.0, rel=1e-14) and U == 0.0 and Mz == pytest.approx(4.0, rel=1e-14)
    assert np.abs(f[pair.parts.part_slice(0)]).max() == 0.0
    f = point_force(pair, "core", 6.0)
    assert f[pair.parts.part_slice(0)][3 * 3] == 1.0 and f.sum() == 1.0


def test_load_label_spells_the_decimal_point():
    assert load_label("M", "core", 3.5) == "M_core_z3p5"
    assert load_label("V", "b", 12.25) == "V_b_z12p25"


def test_dense():
    a = sp.csr_array(np.array([[1, 2], [0, 3]]))
    d = L._dense(a)
    assert isinstance(d, np.ndarray) and d.dtype == np.float64 and d.tolist() == [[1.0, 2.0], [0.0, 3.0]]
    d = L._dense([[1, 2]])
    assert d.dtype == np.float64 and d.tolist() == [[1.0, 2.0]]


# ------------------------------------------------------------------ load_transformation's arguments
def test_inputs_parts_and_metadata(pair):
    """Documented defaults and contracts of load_transformation: inputs, parts, quantities, n_modes, metadata."""
    vec = point_force(pair, "core", 8.0)
    ltm = load_transformation(pair, forces={"p": vec}, n_modes=0, parts="boost")
    assert ltm.input_names == ("p",)                      # no engine inputs when forces are given
    assert set(ltm.part) == {"boost"} and ltm.labels[0] == "M_boost_z2"
    assert ltm.method == "mode-acceleration" and ltm.route == "force-summation"
    assert ltm.model_method == pair.method and ltm.damp.shape == (0,) == ltm.freq_rad.shape
    ltm = load_transformation(pair, inputs="c_lat", quantities="N", stations=[("core", 2.0)], n_modes=2,
                              method="mode-displacement")
    assert ltm.input_names == ("c_lat",) and ltm.labels == ("N_core_z2",)
    assert ltm.method == "mode-displacement" and ltm.route == "element-stiffness"
    with pytest.raises(FlexlvError, match="unknown load quantity"):
        load_transformation(pair, quantities="MV")
    for bad in (-1, 2.5, True):
        with pytest.raises(FlexlvError, match="n_modes"):
            load_transformation(pair, n_modes=bad)
    n_all = pair.n_dofs - pair.n_rigid
    a = load_transformation(pair, inputs=["c_lat"], n_modes=n_all, stations=[("core", 4.0)])
    assert a.n_modes == n_all
    with pytest.raises(FlexlvError, match="n_modes"):
        load_transformation(pair, n_modes=n_all + 1)


def test_mode_acceleration_has_no_displacement_term(pair):
    """The mode-acceleration loads do not depend on eta (disp = 0) on either route."""
    for route in ("force-summation", "element-stiffness"):
        ltm = load_transformation(pair, inputs=["c_lat"], n_modes=4, route=route, quantities=("M", "V", "N"))
        assert np.all(ltm.disp == 0.0) and ltm.disp.shape == (ltm.n_loads, 4)


def test_rigid_modes_of_the_eigen_solution_when_the_model_gives_none(monkeypatch):
    """_rigid_modes' fallback: a model without rigid_body_modes() uses its eigen-solution's rigid modes.

    Same hand diagram (the rigid modes span the same space) to 6e-14 of F (the eigen-solution's rigid
    vectors carry a little more round-off than the projected ones).
    """
    fem = flexlv.fem_model(_vehicle(LUMPED, DIST))
    monkeypatch.setattr(type(fem), "rigid_body_modes", lambda self: None)
    z, V, M = _diagrams(fem, n_modes=0)
    Vh, Mh = _hand(LUMPED, DIST, 0.0, 10.0, z)
    assert np.abs(V - Vh).max() <= 5e-13 and np.abs(M - Mh).max() <= 3e-12   # observed 5.9e-14, 3.2e-13


@pytest.mark.xfail(strict=True, reason="bug: with n_modes=0 a damping sequence of the wrong length is not checked")
def test_damping_of_the_wrong_length_with_no_modes_names_the_field(pair):
    """load_transformation skips modal_damping_coefficients when no elastic mode is kept, so damping=[...]
    of any length passes silently with n_modes=0 (with n_modes=3 and two ratios it raises)."""
    with pytest.raises(FlexlvError, match="damping"):
        load_transformation(pair, inputs=["c_lat"], n_modes=0, damping=[0.02, 0.03])
