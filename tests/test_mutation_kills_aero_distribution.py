"""Mutation kills for flexlv.aero.distribution and flexlv.vehicle.aero (issue 16): independent references.

* Nodal lumping: the work-equivalent nodal forces F_j = int q(z) N_j(z) dz + sum_i F_i N_j(z_i), with the hat
  functions N_j evaluated by ``np.interp`` and the integral done here by 3-point Gauss-Legendre on every piece
  between nodes and segment ends (exact: q N_j is quadratic there), not by the module's Simpson sums.
* Slender-body theory: dC_N/dx = (2/S_ref) dS/dx, so the segments' C_N_alpha telescope to
  2 (S(bottom) - S(top)) / S_ref, a cone gives 2 per rad on its base area with its centre of pressure 2/3 of its
  length from the tip, and a step in radius is a lumped 2 (S_below - S_above) / S_ref at its station.
* The moment of the distribution by quadrature of q(z) (z - z_ref) here.
* Documented contracts: defaults (Mach [0.0], weights (1, 1), names ``"<name> segment <i>"``), return types
  (float for a scalar Mach, an array for an array), and refusals whose message names the field and the file.
"""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest

from flexlv.aero import AeroTable, slender_body_distribution
from flexlv.aero.distribution import AeroComponent
from flexlv.errors import FlexlvError, VehicleError
from flexlv.vehicle import AxialForceTable

SRC = "v.toml"
GL_X, GL_W = np.polynomial.legendre.leggauss(3)


def _msg(excinfo) -> str:
    return str(excinfo.value)


# ------------------------------------------------------------------ nodal lumping against hat functions
NODES = np.array([0.0, 1.5, 4.0, 4.5, 7.0, 10.0])      # irregular: no element has length 1
Q_BAR = 3.0e4


@pytest.fixture(scope="module")
def load_table():
    """Three segments and five lumped forces, in an order where later components load nodes already loaded."""
    return AeroTable(2.0, (0.0,), (
        AeroComponent("body", (0.0, 10.0), (0.8,), (1.0, 3.0)),       # every element, first and last included
        AeroComponent("flare", (2.0, 5.5), (0.5,), (2.0, 0.5)),       # ends between nodes
        AeroComponent("skirt", (4.0, 4.5), (0.3,), (0.0, 1.0)),       # one short element, ends on nodes
        AeroComponent("fin", (0.6,) * 2, (0.7,)),                     # first element
        AeroComponent("shoulder", (1.5,) * 2, (0.4,)),                # on a node that carries distributed load
        AeroComponent("ring", (5.0,) * 2, (0.9,)),                    # inside element 4
        AeroComponent("nose", (8.2,) * 2, (1.1,)),                    # last element
        AeroComponent("tip", (10.0,) * 2, (0.2,)),                    # on the last node
    ))


def _line_load(table, dist, i):
    """q(z) of distributed component i, from the closed form of a linear density with total q S C_N_alpha."""
    c = table.components[i]
    lo, hi = c.z_range_m
    w0, w1 = c.weights
    total = dist.force_N_per_rad[i]
    q0, q1 = 2 * total * w0 / ((hi - lo) * (w0 + w1)), 2 * total * w1 / ((hi - lo) * (w0 + w1))
    return lambda z: q0 + (q1 - q0) * (z - lo) / (hi - lo)


def _integrate(f, lo, hi, nodes):
    """int_lo^hi f(z) dz by 3-point Gauss-Legendre on each piece between the nodes (exact for quadratics)."""
    pts = np.unique(np.concatenate([[lo, hi], nodes[(nodes > lo) & (nodes < hi)]]))
    total = 0.0
    for a, b in itertools.pairwise(pts):
        x = 0.5 * (a + b) + 0.5 * (b - a) * GL_X
        total += 0.5 * (b - a) * np.sum(GL_W * f(x))
    return total


def _reference_nodal_forces(table, dist, nodes):
    n = nodes.size
    hats = [lambda z, j=j: np.interp(z, nodes, np.eye(n)[j]) for j in range(n)]
    out = np.zeros(n)
    for i, c in enumerate(table.components):
        lo, hi = c.z_range_m
        if c.lumped:
            out += dist.force_N_per_rad[i] * np.array([h(lo) for h in hats])
        else:
            q = _line_load(table, dist, i)
            out += np.array([_integrate(lambda z, h=h, q=q: q(z) * h(z), lo, hi, nodes) for h in hats])
    return out


def test_nodal_forces_are_the_hat_function_integrals_of_every_component(load_table):
    d = load_table.normal_force_distribution(0.0, Q_BAR)
    f = d.nodal_forces(NODES)
    ref = _reference_nodal_forces(load_table, d, NODES)
    # observed max difference 1.1e-11 N/rad on forces up to 6.8e4 N/rad (1.6e-16 relative, one ulp)
    np.testing.assert_allclose(f, ref, rtol=0, atol=2e-15 * np.abs(ref).max())
    assert f.sum() == pytest.approx(Q_BAR * 2.0 * load_table.cn_alpha(0.0), rel=1e-14)   # observed: exact


def test_moment_is_the_integral_of_the_line_load_times_its_lever_arm(load_table):
    d = load_table.normal_force_distribution(0.0, Q_BAR)
    for z_ref in (0.0, 4.3):
        ref = 0.0
        for i, c in enumerate(load_table.components):
            lo, hi = c.z_range_m
            if c.lumped:
                ref += d.force_N_per_rad[i] * (lo - z_ref)
            else:
                q = _line_load(load_table, d, i)
                ref += _integrate(lambda z, q=q, z_ref=z_ref: q(z) * (z - z_ref), lo, hi, NODES)
        # observed: equal to the last bit
        assert d.moment_N_m_per_rad(z_ref) == pytest.approx(ref, rel=1e-14)


def test_moment_of_a_body_with_a_cylinder_warns_of_nothing():
    # a cylinder carries zero line load at both ends (0/0 in its centroid): no RuntimeWarning may escape
    t = slender_body_distribution([0.0, 20.0, 25.0], [1.0, 1.0, 0.0])
    d = t.normal_force_distribution(0.0, 1.0e4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = d.moment_N_m_per_rad(0.0)
    # cone of length 5 to a tip at 25: cp at 25 - 2/3 * 5
    assert m == pytest.approx(1.0e4 * t.reference_area_m2 * 2.0 * (25.0 - 10.0 / 3.0), rel=1e-13)


def test_loads_stay_on_the_neighbouring_nodes_within_the_station_slack():
    z = np.array([0.0, 1.0, 3.0])
    t = AeroTable(1.0, (0.0,), (AeroComponent("low", (-5e-10,) * 2, (1.0,)),
                                AeroComponent("sliver", (-5e-10, 0.5), (1.0,)),
                                AeroComponent("top", (2.5, 3.0 + 5e-10), (1.0,))))
    d = t.normal_force_distribution(0.0, 1.0)
    f_low = AeroTable(1.0, (0.0,), t.components[:1]).normal_force_distribution(0.0, 1.0).nodal_forces(z)
    f_sliver = AeroTable(1.0, (0.0,), t.components[1:2]).normal_force_distribution(0.0, 1.0).nodal_forces(z)
    # the bottom element's nodes only: the far node gets exactly nothing
    assert f_low[2] == 0.0 and f_sliver[2] == 0.0
    # the lever rule extrapolated by 5e-10 m on the 1 m element: 1 + 5e-10 and -5e-10
    assert f_low[0] == pytest.approx(1.0 + 5e-10, rel=1e-15) and f_low[1] == pytest.approx(-5e-10, rel=1e-12)
    f = d.nodal_forces(z)
    assert f.sum() == pytest.approx(3.0, rel=1e-14)
    assert np.sum(f * z) == pytest.approx(d.moment_N_m_per_rad(0.0), rel=1e-12)


def test_station_slack_is_one_nanometre_each_side():
    z = np.array([0.0, 1.0, 3.0])

    def forces(lo, hi):
        c = AeroComponent("c", (lo, hi), (1.0,))
        return AeroTable(1.0, (0.0,), (c,)).normal_force_distribution(0.0, 1.0).nodal_forces(z)

    assert forces(0.0 - 1e-9, 0.0 - 1e-9).sum() == pytest.approx(1.0)        # exactly at the slack: inside
    assert forces(1.0, 3.0 + 1e-9).sum() == pytest.approx(1.0)
    for lo, hi in ((-2e-9, -2e-9), (1.0, 3.0 + 2e-9)):
        with pytest.raises(FlexlvError, match="outside the nodes"):
            forces(lo, hi)


@pytest.mark.parametrize("nodes", [[0.0, 1.0, 1.0, 3.0], [3.0, 0.0], [0.0], [[0.0, 1.0], [2.0, 3.0]]])
def test_nodes_must_be_strictly_increasing_and_at_least_two(nodes):
    d = AeroTable(1.0, (0.0,), (AeroComponent("c", (0.0,) * 2, (1.0,)),)).normal_force_distribution(0.0, 1.0)
    with pytest.raises(FlexlvError, match=r"z_nodes_m must be strictly increasing stations \(m\), at least two"):
        d.nodal_forces(nodes)


def test_moment_of_a_short_segment_uses_its_centroid():
    # one segment 0.4 m long, density 0 at the bottom: centroid 2/3 of the way up
    t = AeroTable(1.0, (0.0,), (AeroComponent("short", (1.0, 1.4), (1.0,), (0.0, 1.0)),))
    d = t.normal_force_distribution(0.0, 2.0)
    assert d.moment_N_m_per_rad(0.0) == pytest.approx(2.0 * (1.0 + 0.4 * 2.0 / 3.0), rel=1e-14)
    assert t.centre_of_pressure_z_m(0.0) == pytest.approx(1.0 + 0.4 * 2.0 / 3.0, rel=1e-14)


# ------------------------------------------------------------------ slender-body theory
def test_small_cone_named_and_on_its_part():
    # default S_ref = pi r^2 = 0.28 m^2 (< 1): a cone gives 2 per rad on its base, cp 2/3 of its length from the tip
    t = slender_body_distribution([0.0, 2.0], [0.3, 0.0])
    assert t.reference_area_m2 == pytest.approx(np.pi * 0.09, rel=1e-15)
    assert t.cn_alpha(0.0) == pytest.approx(2.0, rel=1e-14)
    assert t.centre_of_pressure_z_m(0.0) == pytest.approx(2.0 - 2.0 / 3.0 * 2.0, rel=1e-14)
    assert t.mach == (0.0,)                                      # documented: the single breakpoint Mach 0
    assert [c.name for c in t.components] == ["body segment 0"] and t.components[0].part is None
    n = slender_body_distribution([0.0, 2.0], [0.3, 0.0], name="nose", part="booster1")
    assert n.components[0].name == "nose segment 0" and n.components[0].part == "booster1"


def test_zero_radius_segments_are_dropped_and_the_rest_telescope():
    # a zero-radius sting [0, 2], a boat-tail to a point at z = 2, a cylinder to the top
    r = 0.8
    t = slender_body_distribution([0.0, 2.0, 5.0, 15.0], [0.0, 0.0, r, r])
    assert [c.name for c in t.components] == ["body segment 1", "body segment 2"]
    # 2 (S(bottom) - S(top)) / S_ref = 2 (0 - pi r^2) / (pi r^2)
    assert t.cn_alpha(0.0) == pytest.approx(-2.0, rel=1e-14)
    # density proportional to r, zero at z = 2: the centroid 2/3 of the way up the segment
    assert t.centre_of_pressure_z_m(0.0) == pytest.approx(2.0 + 2.0 / 3.0 * 3.0, rel=1e-14)


def test_a_step_in_radius_is_a_lumped_component_at_its_station():
    r1, r2 = 1.5, 1.0
    t = slender_body_distribution([0.0, 10.0, 10.0, 20.0, 24.0], [r1, r1, r2, r2, 0.0], reference_area_m2=2.0)
    step = [c for c in t.components if c.lumped]
    assert len(step) == 1 and step[0].z_range_m == (10.0, 10.0)
    cn_step = 2 * np.pi * (r1 ** 2 - r2 ** 2) / 2.0
    assert step[0].cn_alpha_per_rad == pytest.approx((cn_step,), rel=1e-14)
    assert t.cn_alpha(0.0) == pytest.approx(2 * np.pi * r1 ** 2 / 2.0, rel=1e-14)   # telescoped: S(bottom)
    cp = (cn_step * 10.0 + 2 * np.pi * r2 ** 2 / 2.0 * (24.0 - 4.0 * 2.0 / 3.0)) / (2 * np.pi * r1 ** 2 / 2.0)
    assert t.centre_of_pressure_z_m(0.0) == pytest.approx(cp, rel=1e-14)


def test_integer_radii_are_real_numbers():
    # 4e9 m squared overflows int64: the radii must be taken as floats, C_N_alpha = 2 pi r^2 / S_ref
    t = slender_body_distribution([0, 1], [4_000_000_000, 0], reference_area_m2=1.0)
    assert t.cn_alpha(0.0) == pytest.approx(2 * np.pi * 1.6e19, rel=1e-14)


@pytest.mark.parametrize("z, r, kw, match", [
    ([0.0, 1.0], [1.0, 1.0, 1.0], {}, "1-D of one length"),
    ([[0.0, 1.0], [2.0, 3.0]], [[1.0, 1.0], [1.0, 1.0]], {}, "1-D of one length"),
    ([0.0, 2.0, 1.0], [1.0, 1.0, 1.0], {}, "non-decreasing"),
    ([0.0, np.nan], [1.0, 1.0], {}, "non-decreasing"),
    ([0.0, 1.0], [1.0, np.nan], {}, "radius_m finite and >= 0"),
    ([0.0, 1.0], [1.0, -1.0], {}, "radius_m finite and >= 0"),
    ([0.0, 1.0], [1.0, 0.0], {"reference_area_m2": -1.0}, "reference_area_m2 must be positive"),
    ([0.0, 1.0], [1.0, 0.0], {"reference_area_m2": 0.0}, "reference_area_m2 must be positive"),
])
def test_slender_body_refusals_name_the_argument(z, r, kw, match):
    with pytest.raises(FlexlvError) as e:
        slender_body_distribution(z, r, **kw)
    assert _msg(e).startswith("slender_body_distribution(): ") and match in _msg(e)


# ------------------------------------------------------------------ the table's own checks
def _comp(**kw):
    base = {"name": "fin", "z_range_m": (1.0, 3.0), "cn_alpha_per_rad": (1.0,), "weights": (1.0, 1.0)}
    base.update(kw)
    return AeroComponent(**base)


@pytest.mark.parametrize("area, mach, comp, field", [
    (-1.0, (0.0,), _comp(), "aero.reference_area_m2"),
    (0.0, (0.0,), _comp(), "aero.reference_area_m2"),
    (1.0, (0.0, np.nan), _comp(cn_alpha_per_rad=(1.0, 1.0)), "aero.mach"),
    (1.0, (), _comp(), "aero.mach"),
    (1.0, ((0.0, 1.0),), _comp(cn_alpha_per_rad=(1.0, 1.0)), "aero.mach"),
    (1.0, (-0.5, 1.0), _comp(cn_alpha_per_rad=(1.0, 1.0)), "aero.mach"),
    (1.0, (0.0,), _comp(z_range_m=(np.nan, 5.0)), "aero.components[0].z_range_m (component 'fin')"),
    (1.0, (0.0,), _comp(weights=(-1.0, 3.0)), "aero.components[0].weights (component 'fin')"),
    (1.0, (0.0,), _comp(weights=(1.0, -0.5)), "aero.components[0].weights (component 'fin')"),
    (1.0, (0.0,), _comp(weights=(0.0, 0.0)), "aero.components[0].weights (component 'fin')"),
])
def test_table_refusals_name_the_field_and_file(area, mach, comp, field):
    with pytest.raises(FlexlvError) as e:
        AeroTable(area, mach, (comp,), source=SRC)
    assert _msg(e).startswith(f"{field} in {SRC} ")


def test_small_areas_and_one_sided_weights_are_valid():
    # a cone with its tip at the bottom: density 0 at the lower end, centroid 2/3 of the way up
    t = AeroTable(0.5, (0.0,), (_comp(weights=(0.0, 1.0)),))
    assert t.centre_of_pressure_z_m(0.0) == pytest.approx(1.0 + 2.0 * 2.0 / 3.0, rel=1e-14)
    assert t.normal_force_distribution(0.0, 4.0).total_N_per_rad == pytest.approx(4.0 * 0.5 * 1.0, rel=1e-15)


def test_scalar_mach_gives_a_float_and_an_array_gives_an_array():
    t = AeroTable(1.0, (0.0, 2.0), (AeroComponent("a", (2.0,) * 2, (1.0, 3.0)),
                                    AeroComponent("b", (6.0,) * 2, (1.0, 1.0))))
    assert type(t.cn_alpha(1.0)) is float and t.cn_alpha(1.0) == pytest.approx(3.0, rel=1e-15)
    cp = t.centre_of_pressure_z_m(1.0)
    assert type(cp) is float and cp == pytest.approx((2.0 * 2.0 + 1.0 * 6.0) / 3.0, rel=1e-15)
    arr = t.centre_of_pressure_z_m(np.array([0.0, 2.0]))
    assert isinstance(arr, np.ndarray) and arr.shape == (2,)
    np.testing.assert_allclose(arr, [4.0, (3.0 * 2.0 + 6.0) / 4.0], rtol=1e-15)


def test_a_total_that_cancels_to_round_off_has_no_centre_of_pressure():
    # 1000.1 - 1000.0 - 0.1 is zero exactly; in floats 2.3e-14, far below the components' 2000 per rad
    t = AeroTable(1.0, (0.0,), (AeroComponent("a", (1.0,) * 2, (1000.1,)),
                                AeroComponent("b", (2.0,) * 2, (-1000.0,)),
                                AeroComponent("c", (3.0,) * 2, (-0.1,))))
    with pytest.raises(FlexlvError, match="undefined"):
        t.centre_of_pressure_z_m(0.0)


def test_normal_force_distribution_carries_its_flight_condition():
    t = AeroTable(1.7, (0.0,), (_comp(),))
    d = t.normal_force_distribution(1.25, 2.0e4)
    assert (d.mach, d.q_bar_Pa, d.reference_area_m2) == (1.25, 2.0e4, 1.7)
    with pytest.raises(FlexlvError) as e:
        t.normal_force_distribution(1.25, "high")
    assert _msg(e).startswith("q_bar_Pa must be a number")


# ------------------------------------------------------------------ from_dict: defaults and refusals
def _dict(**comp):
    c = {"name": "fin", "z_range_m": [1.0, 3.0], "cn_alpha_per_rad": 1.0}
    c.update(comp)
    return {"reference_area_m2": 1.0, "mach": [0.0, 1.0], "components": [c]}


def test_from_dict_defaults():
    d = _dict()
    del d["mach"]
    del d["components"][0]["name"]
    t = AeroTable.from_dict(d)
    assert t.mach == (0.0,)                                          # documented default [0.0]
    c = t.components[0]
    assert c.name == "component 0" and c.weights == (1.0, 1.0)
    assert t.centre_of_pressure_z_m(0.0) == pytest.approx(2.0, rel=1e-15)   # uniform: the segment's middle


def _with(path, value, base=None):
    d = base if base is not None else _dict()
    if path[0] == "c":
        d["components"][0][path[1]] = value
    else:
        d[path[1]] = value
    return d


@pytest.mark.parametrize("path, value, start", [
    (("t", "reference_area_m2"), "big", f"aero.reference_area_m2 in {SRC} must be a number"),
    (("t", "mach"), 0.5, f"aero.mach in {SRC} must be a list of numbers"),
    (("t", "mach"), [0.0, "x"], f"aero.mach[1] in {SRC} must be a number"),
    (("t", "components"), 5, f"aero.components in {SRC} must be a non-empty list"),
    (("c", "name"), "", f"aero.components[0].name in {SRC} must be a non-empty string"),
    (("c", "name"), 5, f"aero.components[0].name in {SRC} must be a non-empty string"),
    (("c", "z_range_m"), ["a", 1.0], f"aero.components[0].z_range_m[0] in {SRC} must be a number"),
    (("c", "cn_alpha_per_rad"), float("nan"), f"aero.components[0].cn_alpha_per_rad in {SRC} must be finite"),
    (("c", "cn_alpha_per_rad"), [1.0, "x"], f"aero.components[0].cn_alpha_per_rad[1] in {SRC} must be a number"),
    (("c", "weights"), [1.0, "x"], f"aero.components[0].weights[1] in {SRC} must be a number"),
    (("c", "part"), "", f"aero.components[0].part in {SRC} must be a part name"),
    (("c", "part"), 5, f"aero.components[0].part in {SRC} must be a part name"),
])
def test_from_dict_refusals_name_the_field_and_file(path, value, start):
    with pytest.raises(FlexlvError) as e:
        AeroTable.from_dict(_with(path, value), source=SRC)
    assert _msg(e).startswith(start), _msg(e)


def test_a_refusal_without_a_file_names_no_file():
    with pytest.raises(FlexlvError) as e:
        AeroTable.from_dict({"components": []})
    assert _msg(e).startswith("aero.reference_area_m2 is missing")


# ------------------------------------------------------------------ vehicle/aero.py: the [aero.axial] table
def test_axial_table_keeps_tuples_interpolates_and_round_trips():
    a = AxialForceTable([0.0, 1.0, 2.0], [0.3, 0.6, 0.4], 2.0, SRC)
    assert a.mach == (0.0, 1.0, 2.0) and a.ca == (0.3, 0.6, 0.4)
    assert a == AxialForceTable((0.0, 1.0, 2.0), (0.3, 0.6, 0.4), 2.0) and hash(a) == hash(AxialForceTable(
        (0.0, 1.0, 2.0), (0.3, 0.6, 0.4), 2.0))
    # linear between breakpoints, end values held
    c = a.coefficient(1.25)
    assert type(c) is float and c == pytest.approx(0.6 + 0.25 * (0.4 - 0.6), rel=1e-15)
    arr = a.coefficient([0.5, 3.0])
    assert isinstance(arr, np.ndarray) and arr.shape == (2,)
    np.testing.assert_allclose(arr, [0.45, 0.4], rtol=1e-15)
    d = a.to_dict()
    assert d == {"mach": [0.0, 1.0, 2.0], "ca": [0.3, 0.6, 0.4]}       # the [aero.axial] keys
    assert AxialForceTable(tuple(d["mach"]), tuple(d["ca"]), 2.0) == a


@pytest.mark.parametrize("mach, ca, area, start", [
    ((-1.0,), (0.1,), 1.0, f"aero.axial.mach in {SRC} must be a non-empty list"),
    ((0.0,), (-0.1,), 1.0, f"aero.axial.ca in {SRC} must be a non-empty list"),
    ((0.0, 1.0, 1.0), (0.1, 0.1, 0.1), 1.0, f"aero.axial.mach in {SRC} must be strictly increasing"),
    ((0.0, 1.0, 0.5), (0.1, 0.1, 0.1), 1.0, f"aero.axial.mach in {SRC} must be strictly increasing"),
    ((0.0,), (0.1,), -1.0, f"aero.reference_area_m2 in {SRC} must be positive"),
])
def test_axial_table_refusals_name_the_field_and_file(mach, ca, area, start):
    with pytest.raises(VehicleError) as e:
        AxialForceTable(mach, ca, area, SRC)
    assert _msg(e).startswith(start), _msg(e)
    with pytest.raises(VehicleError) as e:
        AxialForceTable(mach, ca, area)
    assert _msg(e).startswith(start.replace(f" in {SRC}", "")), _msg(e)
