"""Tests written to kill surviving mutants of ``flexlv.aeroelastic`` along the flight (issue 16, docs/mutation.md).

``AeroelasticPlant`` (``to_json``, ``mode_poles``, ``nodal_alpha``, ``unstable_poles``), ``aeroelastic_pitch_plant``,
``pitch_coefficients_along_flight``, ``_flight_point`` and ``CoefficientsAlongFlight``; the survivors of
``aeroelastic_plant``, ``aero_matrices``, ``nodal_normal_forces`` and ``_sensor`` are in
``tests/test_mutation_kills_aeroelastic.py``.

References are independent of the code under test: eigenvalues and eigenvectors of the state matrix (numpy),
the flight conditions of the ascent (``flight_conditions``), the axial-force table ``C_A(Mach) q_bar S``, the
geometric rigid rotation about the mass centre, the documented contracts (defaults, JSON keys, refusals).
"""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest

import flexlv
import flexlv.trajectory
from flexlv.aero import flight_conditions
from flexlv.aeroelastic import (
    aeroelastic_pitch_plant,
    aeroelastic_plant,
    pitch_coefficients_along_flight,
)

T = 60.0   # s: supersonic (Mach 1.06), q_bar 37 kPa, both boosters on


@pytest.fixture(scope="module", autouse=True)
def fast_ascent():
    """``flexlv.trajectory.ascent`` at rtol 1e-8, memoised on (vehicle, drag) for this file only.

    The functions under test fly their default ascent with ``ascent(vehicle=..., drag=...)``; the drag ascent
    at the default rtol 1e-12 takes 0.65 s, at 1e-8 0.13 s, and the tests compare with the same call.
    """
    real = flexlv.trajectory.ascent
    cache = {}

    def fly(*args, **kw):
        if args or set(kw) - {"vehicle", "drag"}:
            return real(*args, **kw)
        key = (id(kw.get("vehicle")), repr(kw.get("drag", "default")))
        if key not in cache:
            cache[key] = real(rtol=1e-8, **kw)
        return cache[key]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(flexlv.trajectory, "ascent", fly)
        yield fly


@pytest.fixture(scope="module")
def vehicle():
    return flexlv.example_vehicle("paper_flight")


@pytest.fixture(scope="module")
def free_ascent(vehicle, fast_ascent):
    return fast_ascent(vehicle=vehicle)


@pytest.fixture(scope="module")
def drag_ascent(vehicle, fast_ascent):
    return fast_ascent(vehicle=vehicle, drag=True)


@pytest.fixture(scope="module")
def plant4(vehicle, free_ascent):
    """Four bending modes (mode4, 5, 7, 8: 31, 95, 175, 201 rad/s), heavily damped so that the poles are far
    from the imaginary axis; modes 7 and 8 damped at 0.8 and 0.7532 put their poles on nearly one ray from the
    origin, 24 rad/s apart (a hard case for telling the two apart)."""
    return aeroelastic_pitch_plant(vehicle, T, n_modes=4, ascent=free_ascent, damping=[0.5, 0.5, 0.8, 0.7532])


def _conditions(ascent, t):
    c = flight_conditions(ascent)
    return (c.q_bar_at(t), c.mach_at(t), float(np.interp(t, c.t, c.speed_m_s)),
            float(np.interp(t, c.t, c.altitude_m)))


def _axial(vehicle, mach, q_bar):
    tab = vehicle.axial_force
    return float(np.interp(mach, tab.mach, tab.ca)) * q_bar * tab.reference_area_m2


# ------------------------------------------------------------------ the flight point

def test_default_ascent_with_drag_and_the_axial_force(vehicle, drag_ascent, free_ascent):
    """No ascent given, drag=True: the conditions are the drag ascent's, A = C_A(M) q_bar S (table interpolated)."""
    p = aeroelastic_pitch_plant(vehicle, T, n_modes=1, drag=True)
    q, mach, V, alt = _conditions(drag_ascent, T)
    assert (p.q_bar_Pa, p.mach, p.speed_m_s, p.altitude_m, p.time_s) == pytest.approx((q, mach, V, alt, T),
                                                                                        rel=1e-12)
    assert abs(p.q_bar_Pa / _conditions(free_ascent, T)[0] - 1) > 1e-3   # drag changes the trajectory: not the free one
    assert p.coefficients.axial_force_N == pytest.approx(_axial(vehicle, mach, q), rel=1e-12)   # observed 0
    assert p.coefficients.axial_force_N > 1e4
    # the coefficient form's a4 = -(T - A)/m (coefficient-plant docs)
    c = p.coefficients
    assert c.a4 == pytest.approx(-(c.thrust_N - c.axial_force_N) / c.mass_kg, rel=1e-12)


def test_given_ascent_and_every_argument_reaches_the_plant(vehicle, drag_ascent):
    """An explicit ascent is used as given (here the drag ascent with drag=False: no axial force)."""
    p = aeroelastic_pitch_plant(vehicle, T, "free-interface", 1, drag_ascent, sensor_z_m=20.0, damping=0.02,
                                pitch_damping=False)
    q, mach, V, alt = _conditions(drag_ascent, T)
    assert (p.q_bar_Pa, p.mach, p.speed_m_s, p.altitude_m) == pytest.approx((q, mach, V, alt), rel=1e-12)
    assert p.coefficients.axial_force_N == 0.0
    assert p.model.method == "free-interface" and p.coefficients.method == "free-interface"
    assert len(p.mode_labels) == 1 and len(p.coefficients.modes) == 1
    assert p.coefficients.modes[0].damping == 0.02
    assert p.coefficients.sensor_z_m == 20.0
    assert p.pitch_damping is False and p.elastic_aero is True
    assert np.all(p.damping[:, 1] == 0.0)     # no pitch-rate column at all (structure has no rigid damping)


def test_defaults_are_the_full_plant(plant4):
    assert plant4.elastic_aero is True and plant4.pitch_damping is True
    assert plant4.model.method == "double-compatible"
    assert plant4.damping[1, 1] > 0           # the pitch-rate (aerodynamic) damping is in
    assert plant4.stiffness[2, 3] != 0        # an elastic aero term is in (mode on mode)


def test_flight_point_refusals(vehicle, free_ascent):
    with pytest.raises(flexlv.FlexlvError, match=r"^t_s must be a finite number"):
        aeroelastic_pitch_plant(vehicle, math.nan, ascent=free_ascent)
    with pytest.raises(flexlv.FlexlvError, match=r"^t_s must be a finite number, got True"):
        aeroelastic_pitch_plant(vehicle, True, n_modes=0, ascent=free_ascent)
    # at liftoff V = 0: refused, naming the time and the fix
    with pytest.raises(flexlv.FlexlvError, match=r"t_s = 0 s: the speed is 0 m/s.*choose a later time"):
        aeroelastic_pitch_plant(vehicle, 0.0, n_modes=0, ascent=free_ascent)


def test_a_slow_speed_after_liftoff_is_accepted(vehicle, free_ascent):
    """V > 0 is the whole condition: 0.25 m/s at t = 0.1 s gives a plant."""
    c = flight_conditions(free_ascent)
    p = aeroelastic_pitch_plant(vehicle, 0.1, n_modes=0, ascent=free_ascent)
    assert p.speed_m_s == pytest.approx(float(np.interp(0.1, c.t, c.speed_m_s)), rel=1e-12)
    assert 0 < p.speed_m_s < 1                # observed 0.252 m/s


# ------------------------------------------------------------------ poles

def _share_poles(plant, system):
    """The docstring's rule: for each mode, the upper-half-plane eigenvalue with the largest eigenvector share
    on that mode's eta, etadot states."""
    lam, vec = np.linalg.eig(system.A)
    states = list(plant.system.state_labels)
    up = np.flatnonzero(lam.imag > 0)
    out = {}
    for lab in plant.mode_labels:
        rows = [states.index(f"eta_{lab}"), states.index(f"etadot_{lab}")]
        share = np.linalg.norm(vec[rows][:, up], axis=0) / np.linalg.norm(vec[:, up], axis=0)
        p = lam[up[np.argmax(share)]]
        out[lab] = (abs(p) / (2 * np.pi), -p.real / abs(p))
    return out


def test_mode_poles_are_the_eigenvalues_of_each_mode(plant4):
    got = plant4.mode_poles()
    ref = _share_poles(plant4, plant4.system)
    assert list(got) == list(plant4.mode_labels)
    for lab in plant4.mode_labels:
        assert got[lab] == pytest.approx(ref[lab], rel=1e-12)     # observed 0 (the same eigenvalue)
    # the frequencies are distinct: every mode got its own pole
    assert len({round(f, 6) for f, _ in got.values()}) == 4
    # a system given is the one used: scaling A by 1.01 scales every eigenvalue, keeps every damping ratio
    sys = plant4.system
    scaled = control.ss(1.01 * sys.A, sys.B, sys.C, sys.D)
    got2 = plant4.mode_poles(scaled)
    for lab in plant4.mode_labels:
        assert got2[lab][0] == pytest.approx(1.01 * got[lab][0], rel=1e-12)
        assert got2[lab][1] == pytest.approx(got[lab][1], rel=1e-12)


def test_mode_poles_take_pole_pairs_only(plant4):
    """A system with one pole pair (-0.1 +- 0.5j) and a real pole: the pair is every mode's pole (a real pole
    is no pair, a slow pair is a pair)."""
    A = np.zeros((3, 3))
    A[:2, :2] = [[-0.1, 0.5], [-0.5, -0.1]]
    A[2, 2] = -20.0
    sys = control.ss(A, np.ones((3, 1)), np.ones((1, 3)), 0.0)
    wn = math.hypot(0.1, 0.5)
    for f, zeta in plant4.mode_poles(sys).values():
        assert f == pytest.approx(wn / (2 * np.pi), rel=1e-12) and zeta == pytest.approx(0.1 / wn, rel=1e-12)


def test_unstable_poles_are_the_right_half_plane_eigenvalues(plant4):
    lam = np.linalg.eigvals(plant4.system.A)
    # the drift z has no restoring force: one eigenvalue is 0 in exact arithmetic (observed +3e-14), not unstable
    ref = np.sort(lam[lam.real > 1e-9].real)[::-1]
    got = plant4.unstable_poles()
    assert got.size == ref.size == 2              # observed 0.362, 0.0508 1/s: the rigid divergence and drift
    np.testing.assert_allclose(got.real, ref, rtol=1e-12)
    assert np.all(got.imag == 0)


# ------------------------------------------------------------------ nodal alpha, JSON

def test_nodal_alpha_stations_and_parts(plant4):
    na = plant4.nodal_alpha()
    z, part = na["z_m"], na["part"]
    # the geometric rigid rotation about the mass centre (plant coordinate theta) is w = (z - z_cg) theta
    zc = plant4.coefficients.mass_centre_z_m
    np.testing.assert_allclose(z - zc, plant4.part_shapes[na["w_dofs"], 1], rtol=0, atol=1e-12)   # observed 3e-14
    parts = {p.name: p for p in plant4.model.vehicle.parts}
    assert isinstance(part, tuple) and len(part) == z.size and set(part) == set(parts)
    for name, p in parts.items():
        zs = z[np.array(part) == name]
        assert zs.size == p.n_elements + 1
        assert zs.min() == pytest.approx(p.z_bottom_m) and zs.max() == pytest.approx(p.z_bottom_m + p.length_m)


def test_plant_json_key_by_key(plant4):
    js = plant4.to_json()
    json.dumps(js, allow_nan=False)
    p = plant4
    expected = {"time_s": T, "mach": p.mach, "q_bar_Pa": p.q_bar_Pa, "speed_m_s": p.speed_m_s,
                "altitude_m": p.altitude_m, "elastic_aero": True, "pitch_damping": True,
                "coefficients": p.coefficients.to_json(), "mode_labels": list(p.mode_labels),
                "mode_indices": [int(i) for i in p.mode_indices], "n_states": 2 * (2 + 4),
                "outputs": ["theta", "q", "z", "zdot", "alpha"] + [f"eta_{m}" for m in p.mode_labels]
                + [f"etadot_{m}" for m in p.mode_labels]}
    assert set(js) == set(expected) | {"unstable_poles", "mode_poles"}
    for k, v in expected.items():
        assert js[k] == v, k
    lam = np.linalg.eigvals(p.system.A)
    up = np.sort(lam[lam.real > 1e-9].real)[::-1]
    np.testing.assert_allclose(np.array(js["unstable_poles"]), np.column_stack([up, 0 * up]), rtol=1e-12)
    ref = _share_poles(p, p.system)
    assert set(js["mode_poles"]) == set(p.mode_labels)
    for lab, (f, zeta) in js["mode_poles"].items():
        assert [f, zeta] == pytest.approx(list(ref[lab]), rel=1e-12)


def test_plant_json_of_a_plant_without_a_flight_time(plant4):
    """time and altitude NaN (not from an ascent) are null in the JSON (NaN is no JSON)."""
    p = plant4
    q = aeroelastic_plant(p.model, p.model.vehicle.aero, speed_m_s=p.speed_m_s, q_bar_Pa=p.q_bar_Pa, mach=p.mach,
                          sensor_z_m=15.0, n_modes=0)
    js = q.to_json()
    assert js["time_s"] is None and js["altitude_m"] is None and js["mach"] == p.mach
    json.dumps(js, allow_nan=False)


# ------------------------------------------------------------------ along the flight

def test_along_the_flight_is_the_single_point_plant(vehicle, drag_ascent):
    """Default ascent with drag, one time: the coefficients are the single-point plant's, rigid body only."""
    along = pitch_coefficients_along_flight(vehicle, [T], drag=True)
    assert along.times_s.tolist() == [T] and len(along.coefficients) == 1
    assert along.max_q_time_s == flight_conditions(drag_ascent).max_q_time_s
    ref = aeroelastic_pitch_plant(vehicle, T, n_modes=0, ascent=drag_ascent, drag=True).coefficients
    c = along.coefficients[0]
    assert c.modes == () or len(c.modes) == 0
    q, mach, _, _ = _conditions(drag_ascent, T)
    assert c.axial_force_N == pytest.approx(_axial(vehicle, mach, q), rel=1e-12) and c.q_bar_Pa == q
    js = along.to_json()
    keys = ("A6", "K1", "a1", "a3", "a4", "V", "q_bar_Pa", "cn_alpha_per_rad", "centre_of_pressure_z_m",
            "mass_centre_z_m", "mass_kg", "pitch_inertia_kg_m2", "thrust_N", "axial_force_N")
    assert set(js) == set(keys) | {"times_s", "max_q_time_s", "instability_root_rad_s"}
    json.dumps(js, allow_nan=False)
    for k in keys:
        assert js[k] == pytest.approx([getattr(ref, k)], rel=1e-12), k     # observed equal
    assert js["times_s"] == [T] and js["max_q_time_s"] == along.max_q_time_s
    assert js["instability_root_rad_s"] == pytest.approx([ref.instability_root_rad_s], rel=1e-12)


def test_along_the_flight_given_ascent_and_method(vehicle, drag_ascent, free_ascent):
    """An explicit ascent is used as given (the drag one, drag=False: no axial force); the method is the model's."""
    along = pitch_coefficients_along_flight(vehicle, T, drag_ascent, method="fem")     # a scalar time
    c = along.coefficients[0]
    assert c.q_bar_Pa == pytest.approx(_conditions(drag_ascent, T)[0], rel=1e-12)
    assert c.axial_force_N == 0.0 and c.method == "fem"
    other = pitch_coefficients_along_flight(vehicle, [T], free_ascent, method="free-interface")
    c2 = other.coefficients[0]
    assert c2.method == "free-interface" and len(c2.modes) == 0
    assert c2.q_bar_Pa == pytest.approx(_conditions(free_ascent, T)[0], rel=1e-12)


@pytest.mark.parametrize("times", [None, [[30.0, 60.0]], [], [math.nan], [60.0, None]])
def test_along_the_flight_refuses_bad_times(vehicle, free_ascent, times):
    with pytest.raises(flexlv.FlexlvError, match="^times must be finite flight times"):
        pitch_coefficients_along_flight(vehicle, times, free_ascent)


def test_along_the_flight_plot_draws_on_the_axes_given(vehicle, free_ascent):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    along = pitch_coefficients_along_flight(vehicle, [T], free_ascent)
    fig, axes = plt.subplots(1, 2)
    try:
        h = along.plot(axes=axes)
        assert h.figure is fig and tuple(h.axes) == tuple(axes)
    finally:
        plt.close("all")
