"""Mutation kills for ``propellant`` (``flexlv.vehicle.propellant``, ``flexlv.flight.depletion``), issue 16 item 5.

Independent references: the mass, first and second moments of a small two-part vehicle (structure, file
distributed masses, lumped masses with their own pitch inertia, liquid columns) summed by hand in the test from
the file's numbers; the linear drain of hand-made burn schedules (flow = F / (Isp g0), cut-offs at the stated
burn times, tanks empty exactly when the burn time is load / flow); the documented contracts (a scalar time gives
a float, bad input is a FlexlvError / VehicleError naming the field, ``column_top_m`` is exactly ``z_to_m`` when
full).  Triage: ``docs/mutation/propellant.md``.
"""

import math

import numpy as np
import pytest

import flexlv
from flexlv.flight import (
    MassProperties,
    mass_flow_kg_s,
    mass_properties,
    remaining_propellant_kg,
    thrust_N,
)
from flexlv.vehicle import G0_M_S2, Vehicle
from flexlv.vehicle.elements import Engine
from flexlv.vehicle.propellant import Jettison, Tank, burn_schedule, flight_mass_moments

# ------------------------------------------------------------------------------ a small two-part vehicle
TEXT = """
[vehicle]
name = "k"
main_part = "core"

[[parts]]
name = "core"
length_m = 30.0
n_elements = 10
E_Pa = 72e9
A_m2 = 1.0
I_m4 = 0.5
density_kg_m3 = 2710.0

[[parts]]
name = "side"
length_m = 12.0
n_elements = 4
E_Pa = 72e9
A_m2 = 0.3
I_m4 = 0.1
density_kg_m3 = 2710.0

[[joints]]
parts = ["side", "core"]
z_m = 3.0

[[joints]]
parts = ["side", "core"]
z_m = 9.0

[[distributed_masses]]
name = "dc"
part = "core"
z_from_m = 2.5
z_to_m = 7.5
mass_per_length_kg_m = 40.0

[[distributed_masses]]
name = "ds"
part = "side"
z_from_m = 1.5
z_to_m = 4.5
mass_per_length_kg_m = 25.0

[[lumped_masses]]
name = "lc"
part = "core"
z_m = 12.5
mass_kg = 300.0
pitch_inertia_kg_m2 = 70.0

[[lumped_masses]]
name = "ls"
part = "side"
z_m = 6.5
mass_kg = 500.0
pitch_inertia_kg_m2 = 40.0

[[tanks]]
name = "ct"
part = "core"
z_from_m = 1.0
z_to_m = 21.0
propellant_kg = 100000.0

[[engines]]
name = "main"
part = "core"
thrust_N = 2.0e6
isp_s = 300.0

[[tanks]]
name = "st"
part = "side"
z_from_m = 1.0
z_to_m = 11.0
propellant_kg = 20000.0

[[engines]]
name = "aux"
part = "side"
thrust_N = 1.0e6
burn_time_s = 40.0

[[jettisons]]
part = "side"
at_s = 30.0
"""
T_JET = 30.0  # the side part leaves with 5000 kg of propellant still in its tank (it burns 40 s)
F_MAIN = 2.0e6 / (300.0 * 9.80665)
F_AUX = 20000.0 / 40.0


@pytest.fixture(scope="module")
def veh(tmp_path_factory):
    path = tmp_path_factory.mktemp("kills_propellant") / "k.toml"
    path.write_text(TEXT)
    return Vehicle.from_toml(path)


def column(mu, a, b):
    """Mass and moments about z = 0 of a uniform line mass mu on [a, b]."""
    return mu * (b - a), mu * (b**2 - a**2) / 2, mu * (b**3 - a**3) / 3


def by_hand(t):
    """m, s1, s2 of the vehicle of TEXT at time t, summed from the file's numbers (the core has z in [0, 30],
    the side [0, 12]; beam: rho A on [0, L] plus rho I L in the second moment)."""
    items = [column(2710.0 * 1.0, 0.0, 30.0), (0.0, 0.0, 2710.0 * 0.5 * 30.0), column(40.0, 2.5, 7.5),
             (300.0, 300.0 * 12.5, 300.0 * 12.5**2 + 70.0)]
    r_core = 100000.0 - F_MAIN * t
    items.append(column(100000.0 / 20.0, 1.0, 1.0 + r_core / (100000.0 / 20.0)))
    if t < T_JET:
        items += [column(2710.0 * 0.3, 0.0, 12.0), (0.0, 0.0, 2710.0 * 0.1 * 12.0), column(25.0, 1.5, 4.5),
                  (500.0, 500.0 * 6.5, 500.0 * 6.5**2 + 40.0)]
        r_side = 20000.0 - F_AUX * t
        items.append(column(20000.0 / 10.0, 1.0, 1.0 + r_side / (20000.0 / 10.0)))
    return tuple(sum(x[k] for x in items) for k in range(3))


def test_mass_moments_are_the_sum_of_structure_masses_and_liquid_columns(veh):
    ts = np.array([0.0, 12.0, T_JET * (1 - 1e-12), T_JET, 90.0])
    m, s1, s2 = flight_mass_moments(veh, ts)
    assert m.dtype == s1.dtype == s2.dtype == np.float64
    for k, t in enumerate(ts):
        ref = by_hand(t)
        # observed: 0 (the same sums in another order would differ by round-off, ~1e-16)
        assert (m[k], s1[k], s2[k]) == pytest.approx(ref, rel=1e-13)
        assert flight_mass_moments(veh, float(t)) == pytest.approx(ref, rel=1e-13)
    # the same through mass_properties: mass centre and pitch inertia about it
    mh, s1h, s2h = by_hand(12.0)
    mp = mass_properties(veh, 12.0)
    assert (mp.mass_kg, mp.mass_centre_z_m, mp.pitch_inertia_kg_m2) == pytest.approx(
        (mh, s1h / mh, s2h - s1h**2 / mh), rel=1e-12)
    # at liftoff the static vehicle's own bookkeeping (core.py, a second implementation) agrees
    assert flight_mass_moments(veh, 0.0) == pytest.approx(veh.mass_moments(), rel=1e-13)


def test_a_part_jettisoned_while_burning_leaves_with_its_remaining_propellant(veh):
    t_before = T_JET * (1 - 1e-12)
    before = remaining_propellant_kg(veh, t_before)["st"]
    assert before == pytest.approx(20000.0 - F_AUX * t_before, rel=1e-13)  # 5000 kg still in the tank; observed 0
    rem = remaining_propellant_kg(veh, [T_JET, 35.0])
    assert np.array_equal(rem["st"], [0.0, 0.0])
    assert remaining_propellant_kg(veh, T_JET)["st"] == 0.0
    drop = mass_properties(veh, t_before).mass_kg - mass_properties(veh, T_JET).mass_kg
    # side structure + its distributed and lumped masses + what is left in its tank (+ 3e-8 kg of the core's
    # propellant burnt in the last 3e-11 s: observed relative difference 2.3e-12)
    assert drop == pytest.approx(2710.0 * 0.3 * 12.0 + 25.0 * 3.0 + 500.0 + 5000.0, rel=2e-11)


def test_scalar_times_give_floats_and_json_is_plain(veh):
    for x in (thrust_N(veh, 3.0), mass_flow_kg_s(veh, 3.0), remaining_propellant_kg(veh, 3.0)["ct"],
              *flight_mass_moments(veh, 3.0)):
        assert type(x) is float  # the built-in float, not a 0-d array nor a numpy scalar
    assert mass_flow_kg_s(veh, 3.0) == pytest.approx(F_MAIN + F_AUX, rel=1e-14)
    assert isinstance(thrust_N(veh, [3.0, 50.0]), np.ndarray)
    mp = MassProperties(np.float64(2.0), np.float64(3.5), np.float64(7.0))
    js = mp.to_json()
    assert js == {"mass_kg": 2.0, "mass_centre_z_m": 3.5, "pitch_inertia_kg_m2": 7.0}
    assert all(type(v) is float for v in js.values())


def test_bad_times_are_flexlv_errors_naming_t_s(veh):
    end = veh.flight_end_s
    assert end == pytest.approx(100000.0 / F_MAIN, rel=1e-14)
    # the message names the first time outside the flight, not one at its very end
    with pytest.raises(flexlv.FlexlvError, match=r"frozen time t_s = 10000 s is outside the flight"):
        thrust_N(veh, [end, 1e4])
    for bad in ("abc", None, [1.0, "x"]):
        with pytest.raises(flexlv.FlexlvError, match=r"frozen time t_s"):
            thrust_N(veh, bad)
    with pytest.raises(flexlv.FlexlvError, match="one time"):
        mass_properties(veh, [0.0, 1.0])


# ------------------------------------------------------------------------------ burn schedules by hand
F1 = 1.0e6 / (300.0 * G0_M_S2)  # flow of a 1 MN, Isp 300 s engine (kg/s)


def eng(name, burn=None, isp=300.0, part="core", thrust=1.0e6):
    return Engine(name, part, 0.0, thrust, isp, burn)


def tank(load, part="core"):
    return Tank(f"t_{part}", part, 0.0, 10.0, load)


def test_two_cutoffs_with_propellant_left():
    sch = burn_schedule([eng("A", 20.0), eng("B", 30.0)], [tank(1e5)], [Jettison("side", at_s=0.5)])
    assert sch.stops_s == {"A": 20.0, "B": 30.0}
    pb = sch.parts["core"]
    assert pb.part == "core" and pb.load_kg == 1e5 and pb.burnout_s == 30.0
    assert pb.times_s == (0.0, 20.0, 30.0)
    r20 = 1e5 - 2 * F1 * 20.0
    assert pb.remaining_kg == pytest.approx((1e5, r20, r20 - F1 * 10.0), rel=1e-14)  # observed exact
    # every time something changes, the early jettison included
    assert sch.breakpoints_s() == (0.5, 20.0, 30.0)


def test_a_residue_below_one_kilogram_stays():
    load = F1 * 50.0 + 0.5  # half a kilogram left at the cut-off, far from "empty" (0.5 / F1 = 1.5 ms)
    pb = burn_schedule([eng("A", 50.0)], [tank(load)], []).parts["core"]
    assert pb.times_s == (0.0, 50.0)
    assert pb.remaining_kg[1] == pytest.approx(0.5, abs=1e-10)  # observed exact; round-off of a 17 t load is 4e-12 kg


def test_a_burn_time_equal_to_load_over_flow_empties_the_tank_exactly():
    f2 = 2.0e6 / (300.0 * G0_M_S2)
    t_dry = 1e5 / f2
    burn = t_dry * (1 - 3e-10)  # within BURN_TIME_RTOL = 1e-9 of the dry time: 3e-5 kg residue is round-off
    sch = burn_schedule([eng("A", burn, thrust=2.0e6)], [tank(1e5)], [])
    pb = sch.parts["core"]
    assert pb.times_s == (0.0, burn) and pb.remaining_kg == (1e5, 0.0)
    assert pb.remaining(burn) == 0.0 and sch.stops_s["A"] == burn


def test_tank_empty_at_one_engines_cutoff_stops_the_others_there():
    load = 2 * F1 * 20.0
    sch = burn_schedule([eng("A", 20.0), eng("B")], [tank(load)], [])
    pb = sch.parts["core"]
    assert sch.stops_s == {"A": 20.0, "B": 20.0}
    assert pb.times_s == (0.0, 20.0) and pb.remaining_kg == (load, 0.0) and pb.burnout_s == 20.0


# this was accepted, B silently stopped at 20 s (found by the mutation triage, fixed in burn_schedule)
def test_a_burn_time_past_the_dry_time_is_refused_even_at_another_cutoff():
    load = 2 * F1 * 20.0  # empty at 20 s, when A cuts off; B claims 50 s
    with pytest.raises(flexlv.VehicleError, match=r"engines\[1\] \('B'\).burn_time_s = 50 s is longer .* 20 s"):
        burn_schedule([eng("A", 20.0), eng("B", 50.0)], [tank(load)], [])


def test_schedule_refusals_name_the_field():
    with pytest.raises(flexlv.VehicleError) as exc:
        burn_schedule([eng("x", None, part="side")], [tank(1e5)], [], source="v.toml")
    assert str(exc.value).startswith("engines[0] ('x').isp_s in v.toml: part 'side' has no [[tanks]]")
    with pytest.raises(flexlv.VehicleError) as exc:
        burn_schedule([eng("A"), eng("x", 10.0, isp=None, part="side")], [tank(1e5)], [])
    assert str(exc.value).startswith("engines[1] ('x').burn_time_s: part 'side' has no [[tanks]]")
    # a burn time alone needs the engine to be the only one of its part
    with pytest.raises(flexlv.VehicleError, match=r"engines\[1\] \('B'\).burn_time_s: .*give isp_s"):
        burn_schedule([eng("A"), eng("B", 10.0, isp=None)], [tank(1e5)], [])
    # too long a burn: the message says how much propellant the engine would need
    with pytest.raises(flexlv.VehicleError) as exc:
        burn_schedule([eng("A", 200.0)], [tank(1e4)], [])
    assert f"would need {200.0 * F1:g} kg" in str(exc.value)  # 67985.9 kg


def test_the_column_top_is_exactly_the_tank_top_when_full():
    tk = Tank("t", "core", 0.3, 0.9, 1.0)
    assert 0.3 + (0.9 - 0.3) * 1.0 != 0.9  # the interpolation formula would miss the top by round-off
    assert tk.column_top_m(1.0) == 0.9 and tk.column_top_m(1.5) == 0.9
    assert tk.column_top_m(0.5) == pytest.approx(0.6, rel=1e-15)  # observed 1.9e-16
    assert math.isclose(tk.column_top_m(0.0), 0.3)
