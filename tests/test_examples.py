"""The shipped example vehicles: each loads, builds an FEM with exactly three rigid modes, and derives its study."""

import numpy as np
import pytest

import flexlv
from flexlv.fem.assembly import PartsFE
from flexlv.vehicle import EXAMPLE_VEHICLES, example_vehicle, example_vehicle_file


@pytest.mark.parametrize("name", EXAMPLE_VEHICLES)
def test_example_loads_and_has_three_rigid_modes(name):
    v = example_vehicle(name)
    assert v.source == str(example_vehicle_file(name))
    fem = flexlv.fem_model(v)
    assert fem.n_rigid == 3
    f = fem.frequencies(8)
    assert np.all(f[:3] == 0) and np.all(f[3:] > 1.0)
    # the FE mass matrix carries every mass the vehicle description counts
    parts = PartsFE(v)
    r = parts.rigid_body_shapes()
    assert r[:, 1] @ parts.M @ r[:, 1] == pytest.approx(v.mass_kg, rel=1e-12)


@pytest.mark.parametrize("name", EXAMPLE_VEHICLES)
def test_example_study_names_only_its_own_stations(name):
    v = example_vehicle(name)
    s = v.study_settings()
    names = {st.name for st in v.all_stations()}
    assert set(s.stations) <= names
    parts = PartsFE(v)
    for out in s.frf_outputs + s.flight_outputs:
        if out == "wbar_vehicle":
            continue
        q, _, station = out.partition("_")
        assert station in names
        parts.output_row(q, station)  # resolves on the vehicle
    assert s.frf_input == "delta"
    if name != "two_part":  # the two-part file sets its own band
        assert s.frf_band_hz == (0.5, 200.0)


def test_two_part_defaults_derive_from_its_stations():
    v = example_vehicle("two_part")
    assert "nose" not in {s.name for s in v.all_stations()}
    s = v.study_settings()
    assert s.frf_outputs == ("w_cg", "w_interstage")  # highest named station of the main part (stage1)
    assert s.flight_outputs == ("w_aft", "w_interstage", "w_stage2_top", "w_cg", "u_aft", "u_stage2_top",
                                "wbar_vehicle")
    assert s.frf_band_hz == (0.5, 150.0)  # from the file
    assert s.n_modes == 20 and s.zoom_window_s is None and s.sensor_z_m is None


def test_stepped_example_carries_tanks_and_lumped_masses():
    v = example_vehicle("stepped_tanks")
    core = v.part("core")
    assert core.is_stepped and len(core.segments) == 5 and core.A_m2 is None and core.E_Pa == 72e9
    assert {m.name for m in v.distributed_masses} >= {"lox", "fuel"}
    assert {m.name for m in v.lumped_masses} >= {"payload", "core_engine"}
    assert v.mass_kg > v.structural_mass_kg + 70000.0


def test_unknown_example_is_refused_with_the_list():
    with pytest.raises(flexlv.VehicleError, match="unknown example vehicle 'six_part'.*single_beam"):
        example_vehicle("six_part")
