"""Vehicle description: the shipped file and clear errors for bad input."""

import pytest

import flexlv
from flexlv import Vehicle, VehicleError


def test_paper_vehicle_is_the_papers(vehicle):
    assert vehicle.part_names == ("booster1", "core", "booster3")
    core = vehicle.part("core")
    assert (core.length_m, core.n_elements, core.E_Pa, core.A_m2) == (55.0, 55, 72e9, 1.2177)
    # density is the input, 2710 exactly (docs/design.md); structural masses are rho A L
    assert all(p.density_kg_m3 == 2710.0 for p in vehicle.parts)
    assert core.mass_kg == 2710.0 * 1.2177 * 55.0
    assert vehicle.part("booster1").mass_kg == 2710.0 * 0.5454 * 15.0
    # the paper's printed masses agree to their five printed figures (the file's mass_kg check passed)
    assert round(core.mass_kg, -1) == 1.8150e5 and round(vehicle.part("booster1").mass_kg) == 2.2171e4
    total = 2710.0 * (1.2177 * 55.0 + 2 * 0.5454 * 15.0)
    assert vehicle.mass_kg == pytest.approx(total, rel=1e-14)
    assert vehicle.thrust_N == pytest.approx(5.9296e6, rel=1e-14)
    # Eq. (27): 23.57 m as printed in the paper, from the hand sum
    zcg = 2710.0 * (1.2177 * 55.0 * 27.5 + 2 * 0.5454 * 15.0 * 7.5) / total
    assert vehicle.mass_centre_z_m == pytest.approx(zcg, rel=1e-14)
    assert round(vehicle.mass_centre_z_m, 2) == 23.57
    assert {s.name for s in vehicle.all_stations()} >= {"gimbal", "cg", "nose", "joint_lower", "joint_upper"}
    assert len(vehicle.joints) == 4 and all(j.kind == "hinge" for j in vehicle.joints)


def test_paper_study_is_the_papers_choices(vehicle):
    s = vehicle.study_settings()
    assert s.n_modes == 30
    assert s.stations == ("gimbal", "joint_lower", "joint_upper", "cg", "nose")
    assert s.frf_input == "delta" and s.frf_outputs == ("w_cg", "w_nose")
    assert s.frf_band_hz == (0.5, 200.0) and s.frf_damping == 0.02 and s.flight_damping == 0.01
    assert s.flight_outputs == ("w_cg", "w_nose", "w_joint_lower", "w_joint_upper", "w_gimbal", "u_nose",
                                "u_gimbal", "wbar_vehicle")
    assert s.zoom_window_s == (120.0, 130.0) and s.sensor_z_m == 15.0
    assert vehicle.study == s  # the file sets every field


def test_study_defaults_derive_from_the_vehicle(write_vehicle):
    text = flexlv.PAPER_VEHICLE_FILE.read_text().split("[study]")[0]
    v = Vehicle.from_toml(write_vehicle(text=text))
    s = v.study_settings()
    assert v.study == flexlv.vehicle.StudySettings()
    assert s.n_modes is None and s.zoom_window_s is None and s.sensor_z_m is None
    assert s.stations == ("gimbal", "joint_lower", "joint_upper", "nose", "cg")
    assert s.frf_outputs == ("w_cg", "w_nose")
    assert s.flight_outputs == ("w_gimbal", "w_joint_lower", "w_joint_upper", "w_nose", "w_cg", "u_gimbal",
                                "u_nose", "wbar_vehicle")
    assert (s.frf_input, s.frf_band_hz, s.frf_damping, s.flight_damping) == ("delta", (0.5, 200.0), 0.02, 0.01)


def test_printed_mass_sig_figs():
    from flexlv.vehicle import significant_figures
    assert significant_figures("2.2171e4") == (5, 0)
    assert significant_figures("1.8150e5") == (5, 1)
    assert significant_figures("22170") == (4, 1)  # trailing zeros of a bare integer: not significant
    assert significant_figures("0.00120") == (3, -5)
    assert significant_figures("-3.0") == (2, -1)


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
    line = path.read_text().splitlines().index("length_m = = 55.0") + 1
    with pytest.raises(VehicleError, match=rf"not valid TOML.*line {line}\b") as info:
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


# ----------------------------------------------------------- input validation at the edge (issue 11)
LUMP = '\n[[lumped_masses]]\nname = "payload"\npart = "core"\nz_m = {z}\nmass_kg = {m}\npitch_inertia_kg_m2 = {J}\n'
DIST = ('\n[[distributed_masses]]\nname = "{name}"\npart = "core"\nz_from_m = {a}\nz_to_m = {b}\n'
        'mass_per_length_kg_m = {mu}\n')


def _before_trajectory(extra):
    return ("[trajectory]", extra + "\n[trajectory]")


@pytest.mark.parametrize("edit,match", [
    (("mass_kg = 2.2171e4", "mass_kg = 2.2172e4"),
     r"parts\[0\] \('booster1'\)\.mass_kg.* = 2\.2172e4 kg disagrees with .* = 22170\.51 kg at its 5 printed"),
    (("density_kg_m3 = 2710.0\nmass_kg = 1.8150e5", "mass_kg = 1.8150e5"),
     r"parts\[1\] \('core'\).*gives mass_kg but no density_kg_m3.*add density_kg_m3"),
    (("E_Pa = 72.0e9\nA_m2 = 1.2177", "E_Pa = 1e308\nA_m2 = 1.2177"),
     r"parts\[1\] \('core'\)\.E_Pa.*outside \[1e\+06, 2e\+12\]: Young's modulus"),
    (("I_m4 = 1.5902", "I_m4 = 1e-300"), r"parts\[1\] \('core'\)\.I_m4.*radius of gyration.*slender"),
    (("I_m4 = 1.5902", "I_m4 = 1e4"), r"parts\[1\] \('core'\)\.I_m4.*thicker than long"),
    (("A_m2 = 1.2177\nI_m4 = 1.5902\ndensity_kg_m3 = 2710.0\nmass_kg = 1.8150e5",
      "A_m2 = 1e6\nI_m4 = 1.5902\ndensity_kg_m3 = 2710.0\n#"), r"parts\[1\] \('core'\)\.A_m2.*section size.*not a beam"),
    (("density_kg_m3 = 2710.0\nmass_kg = 1.8150e5", "density_kg_m3 = 2.71e6"),
     r"parts\[1\] \('core'\)\.density_kg_m3.*outside.*density of a solid"),
    (("n_elements = 55", "n_elements = 5500000"), r"parts\[1\] \('core'\)\.n_elements.*more than 1000000"),
    (("thrust_N = 2.9616e6", "thrust_N = 1e12"), r"engines\[1\] \('F2'\)\.thrust_N.*outside"),
    (("pitch_times_s = [0.0, 7.0, 87.0, 160.0]", "pitch_times_s = 5.0"),
     r"pitch program times_s.* must be a list of times \(s\), got 5\.0"),
    (('name = "nose"', 'name = "gimbal"'), r"station names.* must be unique; repeated: gimbal"),
    (('name = "nose"', 'name = "core"'), r"name 'core'.* is used by a part and a station"),
    (('name = "nose"', 'name = "z30"'), r"stations\[3\]\.name.* = 'z30' is reserved for bare stations"),
    (('name = "nose"', 'name = "no-se"'), r"stations\[3\]\.name.*letters, digits and '_'"),
    (('name = "F3"', 'name = "F1"'), r"engine names.* must be unique; repeated: F1"),
    (_before_trajectory('[[joints]]\nparts = ["core", "booster1"]\nz_m = 14.0\ntype = "rigid"\n'),
     r"joints\[4\].*joins 'core' and 'booster1' at z = 14 m, as joints\[1\] already does"),
    (_before_trajectory(LUMP.format(z=56.0, m=1000.0, J=0.0)),
     r"lumped_masses\[0\] \('payload'\)\.z_m.* = 56 m is outside part 'core' \[0, 55\] m"),
    (_before_trajectory(LUMP.format(z=50.0, m=-1000.0, J=0.0)), r"lumped_masses\[0\] \('payload'\)\.mass_kg.*positive"),
    (_before_trajectory(LUMP.format(z=50.0, m=1000.0, J=-5.0)),
     r"lumped_masses\[0\] \('payload'\)\.pitch_inertia_kg_m2.*must not be negative"),
    (_before_trajectory(DIST.format(name="lox", a=20.0, b=10.0, mu=100.0)),
     r"distributed_masses\[0\] \('lox'\).*z_to_m = 10 m must be above z_from_m = 20 m"),
    (_before_trajectory(DIST.format(name="lox", a=2.0, b=10.0, mu=-100.0)),
     r"distributed_masses\[0\] \('lox'\)\.mass_per_length_kg_m.*positive"),
    (_before_trajectory(DIST.format(name="lox", a=2.0, b=10.0, mu=100.0) + DIST.format(name="lox", a=5.0, b=12.0, mu=50.0)),
     r"distributed mass names.* must be unique; repeated: lox"),
    (("stations = [\"gimbal\",", "stations = [\"tail\","), r"study\.stations.* names unknown station 'tail'"),
    (('frf_outputs = ["w_cg", "w_nose"]', 'frf_outputs = ["w_cg", "w_tail"]'),
     r"study\.frf_outputs.* has output 'w_tail': unknown station 'tail'"),
    (('frf_outputs = ["w_cg", "w_nose"]', 'frf_outputs = ["w_cg", "q_nose"]'),
     r"study\.frf_outputs.* has output 'q_nose': use <quantity>_<station>"),
    (('frf_outputs = ["w_cg", "w_nose"]', 'frf_outputs = ["w_cg", "w_z70"]'),
     r"study\.frf_outputs.* 'w_z70': z = 70 m is outside the main part 'core'"),
    (("frf_band_hz = [0.5, 200.0]", "frf_band_hz = [200.0, 0.5]"), r"study\.frf_band_hz.* 0 < fmin < fmax"),
    (("frf_damping = 0.02", "frf_damping = 1.5"), r"study\.frf_damping.* = 1\.5 must be a damping ratio"),
    (("zoom_window_s = [120.0, 130.0]", "zoom_window_s = [120.0, 170.0]"),
     r"study\.zoom_window_s.* must satisfy 0 <= t0 < t1 <= 160 s"),
    (("sensor_z_m = 15.0", "sensor_z_m = 60.0"), r"study\.sensor_z_m.* = 60 m is outside the main part 'core'"),
    (("n_modes = 30", "n_modes = 0"), r"study\.n_modes.* must be a positive integer"),
    (("n_modes = 30", "n_modes = 30\nmodes = 3"), r"\[study\].* has unknown field\(s\) modes"),
    (('frf_input = "delta"', 'frf_input = "F9_lat"'), r"study\.frf_input.* = 'F9_lat' is not an input"),
])
def test_bad_definitions_are_refused_with_field_and_file(write_vehicle, edit, match):
    path = write_vehicle(*edit)
    with pytest.raises(VehicleError, match=match) as info:
        Vehicle.from_toml(path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_part_connected_to_nothing_is_refused(write_vehicle):
    text = flexlv.PAPER_VEHICLE_FILE.read_text()
    for z in ("1.0", "14.0"):
        text = text.replace(f'[[joints]]\nparts = ["booster3", "core"]\nz_m = {z}\ntype = "hinge"\n', "")
    path = write_vehicle(text=text)
    with pytest.raises(VehicleError, match=r"part\(s\) 'booster3' in .* are connected to nothing") as info:
        Vehicle.from_toml(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("content,match", [
    (b"\xff\xfe\x00b\x00i\x00n", r"is not UTF-8 text \(byte 0xff at offset 0\)"),
    (b"[vehicle]\x00\x00\x00", r"is a binary file"),
])
def test_binary_or_non_utf8_file_is_one_line(tmp_path, content, match):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(VehicleError, match=match) as info:
        Vehicle.from_toml(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("segments,match", [
    ('length_m = 11.0\n[[parts.segments]]\nlength_m = 10.0\nn_elements = 10\nA_m2 = 1.0\n',
     r"parts\[0\] \('beam'\)\.length_m.* = 11\.0 contradicts its segments \(sum 10\)"),
    ('[[parts.segments]]\nlength_m = 10.0\nn_elements = 10\n',
     r"parts\[0\] \('beam'\)\.segments\[0\].* has no A_m2; give it in the segment or in the part"),
    ('[[parts.segments]]\nlength_m = 10.0\nn_elements = 10\nA_m2 = 1.0\nmass_kg = 2.8e4\n',
     r"parts\[0\] \('beam'\)\.segments\[0\]\.mass_kg.* = 2\.8e4 kg disagrees"),
    ('[[parts.segments]]\nlength_m = 10.0\nn_elements = 10\nA_m2 = 1.0\nI_m4 = 1e-40\n',
     r"parts\[0\] \('beam'\)\.segments\[0\]\.I_m4.*radius of gyration"),
])
def test_bad_segments_are_refused(tmp_path, segments, match):
    path = tmp_path / "seg.toml"
    path.write_text('[[parts]]\nname = "beam"\nE_Pa = 72e9\nI_m4 = 0.5\ndensity_kg_m3 = 2710.0\n' + segments)
    with pytest.raises(VehicleError, match=match) as info:
        Vehicle.from_toml(path)
    assert str(path) in str(info.value)


def test_the_documented_example_file_loads(tmp_path):
    import re
    from pathlib import Path
    doc = (Path(__file__).parents[1] / "docs" / "vehicle-file.md").read_text()
    path = tmp_path / "doc.toml"
    path.write_text(re.search(r"```toml\n(.*?)```", doc, re.S).group(1))
    v = Vehicle.from_toml(path)
    assert v.part("core").is_stepped and flexlv.fem_model(v).n_rigid == 3
    # 2710 (1.2 * 20 + 0.6 * 10) + 3000 * 16 + 4000
    assert v.mass_kg == pytest.approx(2710.0 * 30.0 + 48000.0 + 4000.0, rel=1e-14)
