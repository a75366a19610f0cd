"""Normal-force-slope distribution: slender-body theory closed forms, the [aero] dict, nodal lumping."""

import numpy as np
import pytest

from flexlv.aero import AeroTable, slender_body_distribution
from flexlv.errors import FlexlvError

R = 1.245 / 2   # any radius: the results are ratios
S_REF = np.pi * R ** 2


def test_conical_nose_on_a_cylinder_matches_slender_body_theory():
    # cylinder z in [0, 45], cone of length 10 to a tip at z = 55 (flow from the top)
    t = slender_body_distribution([0.0, 45.0, 55.0], [R, R, 0.0])
    assert t.cn_alpha(0.0) == pytest.approx(2.0, abs=1e-12)                  # 2 per rad on the base area
    assert t.centre_of_pressure_z_m(0.0) == pytest.approx(55.0 - 2.0 / 3.0 * 10.0, abs=1e-12)
    cyl = [c for c in t.components if c.z_range_m == (0.0, 45.0)][0]
    assert cyl.cn_alpha_per_rad == (0.0,)                                     # the cylinder carries none


def test_any_nose_profile_obeys_the_volume_identity():
    # slender body: x_cp = l - V/S_base from the tip, C_N_alpha = 2 S_base/S_ref, whatever the shape
    zt = np.linspace(0.0, 8.0, 41)
    r = R * np.sqrt(zt[::-1] / 8.0)          # a paraboloid-like nose, piecewise linear between stations
    z = 40.0 + zt
    t = slender_body_distribution(z, r, reference_area_m2=2.0)
    vol = np.sum(np.pi * np.diff(z) * (r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2) / 3.0)  # frustum volumes
    s_base = np.pi * R ** 2
    assert t.cn_alpha(0.3) == pytest.approx(2 * s_base / 2.0, rel=1e-12)
    x_cp = 8.0 - vol / s_base
    assert t.centre_of_pressure_z_m(0.3) == pytest.approx(48.0 - x_cp, abs=1e-12)


def test_flare_and_boat_tail_signs_and_frustum_centre_of_pressure():
    r2 = 1.5 * R
    # cylinder [20, 40] of radius R, flare going down from R (z = 20) to r2 (z = 15), cylinder r2 below
    t = slender_body_distribution([0.0, 15.0, 20.0, 40.0], [r2, r2, R, R], reference_area_m2=S_REF)
    flare = 2 * np.pi * (r2 ** 2 - R ** 2) / S_REF
    assert t.cn_alpha(0.0) == pytest.approx(flare, rel=1e-12)
    assert flare > 0
    # frustum r = R + k x, x from its front (z = 20) rearward: x_cp = (R L^2/2 + k L^3/3)/(R L + k L^2/2)
    L, k = 5.0, (r2 - R) / 5.0
    x_cp = (R * L ** 2 / 2 + k * L ** 3 / 3) / (R * L + k * L ** 2 / 2)
    assert t.centre_of_pressure_z_m(0.0) == pytest.approx(20.0 - x_cp, abs=1e-12)
    # a boat-tail (radius shrinking rearward) is the same with the opposite sign
    b = slender_body_distribution([0.0, 5.0, 30.0], [R, r2, r2], reference_area_m2=S_REF)
    assert b.cn_alpha(0.0) == pytest.approx(-flare, rel=1e-12)


def test_cylinder_alone_has_no_normal_force_and_no_centre_of_pressure():
    t = slender_body_distribution([0.0, 50.0], [R, R])
    assert t.cn_alpha(1.0) == 0.0
    with pytest.raises(FlexlvError, match="undefined"):
        t.centre_of_pressure_z_m(1.0)


def test_nodal_forces_keep_the_resultant_and_the_moment():
    t = slender_body_distribution([0.0, 15.0, 20.0, 45.0, 55.0], [1.5 * R, 1.5 * R, R, R, 0.0])
    d = t.normal_force_distribution(0.0, 3.0e4)
    z = np.linspace(0.0, 55.0, 13)           # nodes that do not coincide with the inner segment ends
    f = d.nodal_forces(z)
    assert f.sum() == pytest.approx(3.0e4 * t.reference_area_m2 * t.cn_alpha(0.0), rel=1e-12)
    assert d.total_N_per_rad == pytest.approx(f.sum(), rel=1e-12)
    for zr in (0.0, 23.57):
        assert np.sum(f * (z - zr)) == pytest.approx(d.moment_N_m_per_rad(zr), rel=1e-12)
    cp = t.centre_of_pressure_z_m(0.0)
    assert d.moment_N_m_per_rad(cp) == pytest.approx(0.0, abs=1e-9 * abs(d.total_N_per_rad))


EXAMPLE = {
    "reference_area_m2": 1.2177,
    "mach": [0.0, 0.8, 1.2, 2.0],
    "components": [
        {"name": "core nose", "z_m": 51.67, "cn_alpha_per_rad": [2.0, 2.1, 2.4, 2.2]},
        {"name": "booster noses", "z_m": 14.0, "part": "booster1", "cn_alpha_per_rad": 0.6},
        {"name": "body", "z_range_m": [0.0, 50.0], "weights": [1.0, 3.0], "cn_alpha_per_rad": [0.0, 0.1, 0.3, 0.4]},
    ],
}


def test_table_from_a_dict_interpolates_in_mach_and_round_trips():
    t = AeroTable.from_dict(EXAMPLE, source="vehicle.toml")
    # hand values at Mach 1.0: nose 2.25, boosters 0.6, body 0.2; body centroid 50 (1 + 2*3)/(3*4) = 29.1667
    zb = 50.0 * 7.0 / 12.0
    assert t.cn_alpha(1.0) == pytest.approx(2.25 + 0.6 + 0.2, rel=1e-14)
    assert t.centre_of_pressure_z_m(1.0) == pytest.approx((2.25 * 51.67 + 0.6 * 14.0 + 0.2 * zb) / 3.05, rel=1e-14)
    assert t.centre_of_pressure(1.0) == t.centre_of_pressure_z_m(1.0)
    assert t.cn_alpha(5.0) == pytest.approx(t.cn_alpha(2.0))     # end values held beyond the table
    np.testing.assert_allclose(t.cn_alpha([0.0, 2.0]), [2.6, 3.2])
    assert AeroTable.from_dict(t.to_dict()) == AeroTable(t.reference_area_m2, t.mach, t.components)
    d = t.normal_force_distribution(1.0, 5.0e4)
    ends = d.line_load_ends_N_per_rad_m[2]
    assert ends[1] == pytest.approx(3 * ends[0])
    assert 0.5 * (ends[0] + ends[1]) * 50.0 == pytest.approx(5.0e4 * 1.2177 * 0.2, rel=1e-12)


@pytest.mark.parametrize("change, field", [
    (lambda d: d.pop("reference_area_m2"), "aero.reference_area_m2"),
    (lambda d: d.update(mach=[0.0, 0.0, 1.0, 2.0]), "aero.mach"),
    (lambda d: d.update(drag=1), "aero.drag"),
    (lambda d: d["components"][0].update(cn_alpha_per_rad=[1.0, 2.0]), "aero.components[0].cn_alpha_per_rad"),
    (lambda d: d["components"][1].update(z_range_m=[1.0, 2.0]), "aero.components[1]"),
    (lambda d: d["components"][2].update(z_range_m=[50.0, 0.0]), "aero.components[2]"),
    (lambda d: d["components"][2].update(weights=[-1.0, 1.0]), "aero.components[2]"),
    (lambda d: d["components"][0].update(z_m="top"), "aero.components[0].z_m"),
    (lambda d: d["components"][0].update(colour="red"), "aero.components[0].colour"),
])
def test_bad_dict_fields_are_named_with_the_file(change, field):
    import copy

    d = copy.deepcopy(EXAMPLE)
    change(d)
    with pytest.raises(FlexlvError) as e:
        AeroTable.from_dict(d, source="my_vehicle.toml")
    msg = str(e.value)
    assert field in msg and "my_vehicle.toml" in msg and "\n" not in msg


def test_bad_flight_condition_inputs():
    t = AeroTable.from_dict(EXAMPLE)
    with pytest.raises(FlexlvError, match="Mach"):
        t.cn_alpha(-0.1)
    with pytest.raises(FlexlvError, match="q_bar"):
        t.normal_force_distribution(1.0, -1.0)
    with pytest.raises(FlexlvError, match="outside the nodes"):
        t.normal_force_distribution(1.0, 1.0).nodal_forces([0.0, 20.0])


def test_distribution_figure_draws_into_a_given_axes():
    import matplotlib.pyplot as plt

    t = AeroTable.from_dict(EXAMPLE)
    fig, ax = plt.subplots()
    h = t.plot(mach=[0.8, 2.0], ax=ax)
    assert h.figure is fig and {"M=0.8", "M=2", "cp"} <= set(h.lines) and len(h.lines["cp"]) == 2
    plt.close(fig)


def test_the_documented_toml_example_loads():
    import re
    import tomllib
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "aerodynamics.md").read_text()
    block = re.search(r"```toml\n(.*?)```", doc, re.S).group(1)
    t = AeroTable.from_dict(tomllib.loads(block)["aero"], source="docs/aerodynamics.md")
    assert len(t.components) == 4 and t.components[1].part == "booster1"
    # hand sum at Mach 0.8: 2.05 + 0.9 + 0.3 + 0.05
    assert t.cn_alpha(0.8) == pytest.approx(3.3, rel=1e-14)
