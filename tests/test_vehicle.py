"""Vehicle description: the shipped file and clear errors for bad input."""

import pytest

import flexlv
from flexlv import Vehicle, VehicleError


def test_paper_vehicle_is_the_papers(vehicle):
    assert vehicle.part_names == ("booster1", "core", "booster3")
    core = vehicle.part("core")
    assert (core.length_m, core.n_elements, core.E_Pa, core.A_m2) == (55.0, 55, 72e9, 1.2177)
    assert core.mass_kg == pytest.approx(1.8150e5, rel=1e-14)
    assert vehicle.part("booster1").mass_kg == pytest.approx(2.2171e4, rel=1e-14)
    assert vehicle.mass_kg == pytest.approx(225842.0, rel=1e-14)
    assert vehicle.thrust_N == pytest.approx(5.9296e6, rel=1e-14)
    # Eq. (27): 23.57 m as printed in the paper
    assert round(vehicle.mass_centre_z_m, 2) == 23.57
    assert {s.name for s in vehicle.all_stations()} >= {"gimbal", "cg", "nose", "joint_lower", "joint_upper"}
    assert len(vehicle.joints) == 4 and all(j.kind == "hinge" for j in vehicle.joints)


def test_refined_vehicle_keeps_joints_on_nodes(vehicle):
    v10 = vehicle.refined(10)
    assert v10.part("core").n_elements == 550
    assert v10.part("booster1").node_at(14.0) == 140
    with pytest.raises(VehicleError, match="refinement factor"):
        vehicle.refined(0)


@pytest.mark.parametrize("field,bad,match", [
    ("length_m = 55.0", "length_m = -55.0", r"parts\[1\] \('core'\)\.length_m.*must be positive"),
    ("A_m2 = 1.2177", "A_m2 = 0.0", r"A_m2.*must be positive"),
    ("E_Pa = 72.0e9\nA_m2 = 1.2177", "E_Pa = -1.0\nA_m2 = 1.2177", r"E_Pa.*must be positive"),
    ("I_m4 = 1.5902", "I_m4 = 0", r"I_m4.*must be positive"),
    ("n_elements = 55", "n_elements = 0", r"n_elements.*must be positive"),
    ("n_elements = 55", "n_elements = 5.5", r"n_elements.*must be an integer"),
    ("mass_kg = 1.8150e5", "mass_kg = -3.0", r"mass_kg.*must be positive"),
])
def test_non_positive_properties_are_refused_with_field_and_file(write_vehicle, field, bad, match):
    path = write_vehicle(field, bad)
    with pytest.raises(VehicleError, match=match) as info:
        Vehicle.from_toml(path)
    assert str(path) in str(info.value)


def test_joint_off_node_is_refused(write_vehicle):
    path = write_vehicle('z_m = 14.0\ntype = "hinge"', 'z_m = 14.5\ntype = "hinge"')
    with pytest.raises(VehicleError, match=r"joints\[1\]\.z_m.*14.5 m is not a node of part 'booster1'"):
        Vehicle.from_toml(path)


def test_joint_naming_unknown_part(write_vehicle):
    path = write_vehicle('parts = ["booster1", "core"]', 'parts = ["booster2", "core"]')
    with pytest.raises(VehicleError, match=r"joints\[0\].*unknown part 'booster2'.*valid parts: booster1, core, booster3"):
        Vehicle.from_toml(path)


def test_engine_naming_unknown_part(write_vehicle):
    path = write_vehicle('part = "core"\nz_m = 0.0\nthrust_N', 'part = "stage2"\nz_m = 0.0\nthrust_N')
    with pytest.raises(VehicleError, match=r"engines\[1\] \('F2'\)\.part.*unknown part 'stage2'"):
        Vehicle.from_toml(path)


def test_toml_syntax_error_gives_the_line(write_vehicle):
    path = write_vehicle("length_m = 55.0", "length_m = = 55.0")
    with pytest.raises(VehicleError, match=r"not valid TOML.*line 23") as info:
        Vehicle.from_toml(path)
    assert str(path) in str(info.value)


def test_unknown_field_and_missing_file(write_vehicle, tmp_path):
    path = write_vehicle("I_m4 = 1.5902", "I_m4 = 1.5902\nIyy = 3.0")
    with pytest.raises(VehicleError, match=r"parts\[1\] in .* has unknown field\(s\) Iyy"):
        Vehicle.from_toml(path)
    with pytest.raises(VehicleError, match="cannot read vehicle file"):
        Vehicle.from_toml(tmp_path / "nope.toml")


def test_pitch_program_must_increase(write_vehicle):
    path = write_vehicle("pitch_times_s = [0.0, 7.0, 87.0, 160.0]", "pitch_times_s = [0.0, 87.0, 7.0, 160.0]")
    with pytest.raises(VehicleError, match=r"pitch program times_s.*strictly increasing.*times_s\[2\] = 7.0"):
        Vehicle.from_toml(path)


def test_another_vehicle_is_just_another_file(write_vehicle):
    # rigid joints and a finer core: a different model from the same code
    text = flexlv.PAPER_VEHICLE_FILE.read_text().replace('type = "hinge"', 'type = "rigid"')
    text = text.replace("n_elements = 55", "n_elements = 110")
    v = Vehicle.from_toml(write_vehicle(text=text))
    fem = flexlv.fem_model(v)
    assert fem.n_dofs == (16 * 3) * 2 + 111 * 3 - 4 * 3
    assert fem.n_rigid == 3
