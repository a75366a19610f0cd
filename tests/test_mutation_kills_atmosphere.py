"""Mutation kills for flexlv.aero.atmosphere (issue 16): range rules, shapes, interpolation and the max-Q vertex.

References: the geopotential conversion's closed form (H = r0 z / (r0 + z), so z = r0 gives H = r0 / 2), the
documented range [-5004, 81020] m (its edges accepted, beyond refused with the field named), q_bar = rho V^2 / 2
with the density of the standard's sea-level value 1.225 kg/m^3, and a constructed ascent whose dynamic pressure is
an exact parabola in time (the speed is chosen so), whose vertex the three-point parabola must then find exactly.
"""

from __future__ import annotations

import importlib
import json

import numpy as np
import pytest

from flexlv.errors import FlexlvError

# the module, not the function flexlv.aero.atmosphere that the package exports under the same name
atm = importlib.import_module("flexlv.aero.atmosphere")
R0 = 6_356_766.0


class _Ascent:
    def __init__(self, t, y, speed):
        self.t, self.y, self.speed = np.asarray(t, float), np.asarray(y, float), np.asarray(speed, float)


def test_geopotential_conversion_closed_form():
    assert float(atm.geopotential_altitude(R0)) == pytest.approx(R0 / 2, rel=1e-15)
    assert float(atm.geometric_altitude(R0 / 2)) == pytest.approx(R0, rel=1e-15)
    assert float(atm.geopotential_altitude(-R0 / 2)) == pytest.approx(-R0, rel=1e-15)
    assert float(atm.geometric_altitude(-R0)) == pytest.approx(-R0 / 2, rel=1e-15)
    assert atm.geopotential_altitude([[1, 2, 3]]).shape == (1, 3)      # integers accepted, shape kept
    assert atm.geometric_altitude(1000).dtype == float


def test_range_edges_are_accepted_and_beyond_refused():
    lo, hi = atm.ALTITUDE_RANGE_M
    assert (lo, hi) == (-5004.0, 81020.0)
    s = atm.atmosphere([lo, hi])
    assert np.all(np.isfinite(s.density_kg_m3)) and np.all(s.density_kg_m3 > 0)
    for bad in (lo - 0.5, hi + 0.5):
        with pytest.raises(FlexlvError, match=r"altitude_m = .* m is outside the standard atmosphere's range"):
            atm.atmosphere([0.0, bad, 0.0])
    for bad in (np.inf, -np.inf):
        with pytest.raises(FlexlvError, match="altitude_m contains non-finite altitudes"):
            atm.atmosphere(bad)


def test_state_keeps_the_altitudes_shape_and_its_json():
    z = np.array([[0.0, 1000.0, 2000.0], [5000.0, 11000.0, 20000.0]])
    s = atm.atmosphere(z)
    for k in ("altitude_m", "temperature_K", "pressure_Pa", "density_kg_m3", "speed_of_sound_m_s"):
        assert getattr(s, k).shape == (2, 3) and getattr(s, k).dtype == float, k
    assert np.array_equal(s.altitude_m, z)
    flat = atm.atmosphere(z.ravel())
    assert np.array_equal(s.temperature_K.ravel(), flat.temperature_K)
    assert float(s.density_kg_m3[0, 0]) == pytest.approx(1.225, rel=1e-6)
    assert float(s.speed_of_sound_m_s[0, 0]) == pytest.approx(340.294, rel=1e-5)
    assert float(s.pressure_Pa[0, 0]) == pytest.approx(101325.0, rel=1e-9)
    assert float(s.temperature_K[0, 0]) == 288.15
    assert atm.atmosphere(0.0).temperature_K.shape == ()
    d = s.to_json()
    assert set(d) == {"altitude_m", "temperature_K", "pressure_Pa", "density_kg_m3", "speed_of_sound_m_s"}
    assert d["altitude_m"] == z.tolist() and d["pressure_Pa"] == s.pressure_Pa.tolist()
    assert json.loads(json.dumps(d)) == d


def test_mach_and_q_bar_broadcast_speed_against_altitude():
    v = np.array([100.0, 200.0, 300.0])
    np.testing.assert_allclose(atm.dynamic_pressure(v, 0.0), 0.5 * 1.225 * v**2, rtol=1e-6)
    np.testing.assert_allclose(atm.mach(v, 0.0), v / 340.294, rtol=1e-5)
    z = np.array([0.0, 5000.0, 10000.0])
    rho = atm.atmosphere(z).density_kg_m3
    np.testing.assert_allclose(atm.dynamic_pressure(250, z), 0.5 * rho * 250.0**2, rtol=1e-14)
    np.testing.assert_allclose(atm.mach(250, z), 250.0 / atm.atmosphere(z).speed_of_sound_m_s, rtol=1e-14)


def _parabolic_ascent(t, t_star=41.3, q_star=5.2e4, curv=30.0, climb=200.0):
    """Altitude climbing linearly; speed chosen so that q_bar(t) = q_star - curv (t - t_star)^2 exactly."""
    z = 1000.0 + climb * t
    q = q_star - curv * (t - t_star) ** 2
    rho = atm.atmosphere(z).density_kg_m3
    return _Ascent(t, z, np.sqrt(2 * q / rho)), z


def test_max_q_is_the_vertex_of_an_exact_parabola():
    t = np.arange(0.0, 81.0, 2.0)
    asc, z = _parabolic_ascent(t)
    fc = atm.flight_conditions(asc)
    assert fc.max_q_time_s == pytest.approx(41.3, abs=1e-9)       # observed ~1e-12
    assert fc.max_q_Pa == pytest.approx(5.2e4, rel=1e-12)
    assert fc.max_q_altitude_m == pytest.approx(1000.0 + 200.0 * 41.3, rel=1e-12)
    m = asc.speed / atm.atmosphere(z).speed_of_sound_m_s
    assert fc.max_q_mach == pytest.approx(np.interp(41.3, t, m), rel=1e-10)
    np.testing.assert_allclose(fc.q_bar_Pa, 5.2e4 - 30.0 * (t - 41.3) ** 2, rtol=1e-12)
    np.testing.assert_allclose(fc.mach, m, rtol=1e-14)
    assert fc.in_atmosphere.all() and fc.in_atmosphere.dtype == bool
    # the vertex on the other side of the discrete maximum
    fc2 = atm.flight_conditions(_parabolic_ascent(t, t_star=40.7)[0])
    assert fc2.max_q_time_s == pytest.approx(40.7, abs=1e-9)
    # three samples are enough
    fc3 = atm.flight_conditions(_parabolic_ascent(np.array([40.0, 41.0, 42.0]), t_star=41.2)[0])
    assert fc3.max_q_time_s == pytest.approx(41.2, abs=1e-9)


def test_vertex_of_an_asymmetric_top_on_an_uneven_grid():
    # q = 2e4, 3e4, 2.9e4 at x = -1, 0, +1 about the discrete maximum: c1 = 4500, c2 = -5500, so the vertex is at
    # x = 4500 / 11000 and q_max = 3e4 + 4500^2 / (4 * 5500); the outer samples (lower) do not enter
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.5])
    q = np.array([1e4, 2e4, 3e4, 2.9e4, 1e4])
    rho = float(atm.atmosphere(2000.0).density_kg_m3)
    fc = atm.flight_conditions(_Ascent(t, np.full(5, 2000.0), np.sqrt(2 * q / rho)))
    assert fc.max_q_time_s == pytest.approx(2.0 + 4500.0 / 11000.0, rel=1e-12)
    assert fc.max_q_Pa == pytest.approx(3e4 + 4500.0**2 / (4 * 5500.0), rel=1e-12)


def test_ascent_above_the_range_gives_nan_and_interpolation_rules():
    t = np.arange(0.0, 101.0, 1.0)
    z = 1000.0 * t
    v = 10.0 * t * (100.0 - t) / 50.0
    fc = atm.flight_conditions(_Ascent(t, z, v))
    inside = z <= 81020.0
    assert np.array_equal(fc.in_atmosphere, inside)
    assert np.all(np.isnan(fc.mach[~inside])) and np.all(np.isfinite(fc.mach[inside]))
    d = fc.to_json()
    assert d["q_bar_Pa"][-1] is None and d["mach"][-1] is None and d["q_bar_Pa"][0] == 0.0
    assert set(d) == {"max_q_time_s", "max_q_Pa", "max_q_mach", "max_q_altitude_m", "t", "altitude_m",
                      "speed_m_s", "mach", "q_bar_Pa"}
    assert d["t"] == t.tolist() and d["speed_m_s"] == v.tolist() and d["altitude_m"] == z.tolist()
    assert d["max_q_mach"] == fc.max_q_mach and d["max_q_altitude_m"] == fc.max_q_altitude_m
    assert d["max_q_time_s"] == fc.max_q_time_s
    json.dumps(d, allow_nan=False)
    # interpolation at the grid's ends and between samples
    assert fc.q_bar_at(0.0) == 0.0
    assert fc.mach_at(0.5) == pytest.approx(0.5 * (fc.mach[0] + fc.mach[1]), rel=1e-12)
    assert isinstance(fc.mach_at(3.0), float)
    np.testing.assert_allclose(fc.q_bar_at([1.0, 2.5]), [fc.q_bar_Pa[1], 0.5 * (fc.q_bar_Pa[2] + fc.q_bar_Pa[3])])
    for bad in (-0.1, 100.1, np.nan):
        with pytest.raises(FlexlvError, match="outside the ascent's time grid"):
            fc.mach_at(bad)
    with pytest.raises(FlexlvError, match=r"^q_bar_at\(\): t_s = .* outside"):
        fc.q_bar_at([1.0, 200.0])
    with pytest.raises(FlexlvError, match=r"^mach_at\(\): at t_s = 100.0 the vehicle is above"):
        fc.mach_at(100.0)
    fc.mach_at(81.0)   # the last sample inside


def test_flight_conditions_refusals():
    t = np.arange(0.0, 10.0)
    with pytest.raises(FlexlvError, match="one length >= 3"):
        atm.flight_conditions(_Ascent(t, t, t[:-1]))
    with pytest.raises(FlexlvError, match="one length >= 3"):
        atm.flight_conditions(_Ascent(t[:2], t[:2], t[:2]))
    with pytest.raises(FlexlvError, match="one length >= 3"):
        atm.flight_conditions(_Ascent(np.ones((3, 3)), np.ones((3, 3)), np.ones((3, 3))))
    with pytest.raises(FlexlvError, match="no ascent sample within"):
        atm.flight_conditions(_Ascent(t, 9e4 + t, t))
    up = 100.0 * t
    with pytest.raises(FlexlvError, match=r"at the edge of the evaluated ascent \(t = 9 s\)"):
        atm.flight_conditions(_Ascent(t, up, 10.0 + 10.0 * t))         # still accelerating at the end
    with pytest.raises(FlexlvError, match=r"at the edge of the evaluated ascent \(t = 0 s\)"):
        atm.flight_conditions(_Ascent(t, up, 100.0 - 10.0 * t))        # slowing down from the start
    # the maximum at the last sample inside the range is not bracketed either
    z = np.array([7.9e4, 8.0e4, 8.1e4, 8.2e4, 8.3e4])
    with pytest.raises(FlexlvError, match=r"edge of the evaluated ascent \(t = 2 s\)"):
        atm.flight_conditions(_Ascent(np.arange(5.0), z, [1e3, 2e3, 3e3, 4e3, 5e3]))
    z = np.array([-6e3, -4.9e3, -4.8e3, -4.7e3, 0.0])
    with pytest.raises(FlexlvError, match=r"edge of the evaluated ascent \(t = 1 s\)"):
        atm.flight_conditions(_Ascent(np.arange(5.0), z, [5e3, 4e3, 3e3, 2e3, 1e3]))


def test_a_near_flat_top_keeps_max_q_within_the_bracket():
    # three samples whose q_bar differ by an ulp or two: least squares' round-off (~1e-11 of 5e4 Pa) then puts the
    # raw vertex 2.8 and -3.8 steps away; the max-Q time must stay within the samples around the discrete maximum
    up = np.nextafter
    for v0, v, h, t1 in ((195.329113036592, None, 0.01, 76.70442970741993),
                         (294.845059491552, "down", 0.5, 31.516814951006626)):
        v1 = up(v0, 2000.0)
        vv = [v0, v1, v1] if v is None else [v0, v1, v0]
        t = t1 + h * np.arange(-2.0, 3.0)
        fc = atm.flight_conditions(_Ascent(t, np.full(5, 3000.0), [v0 - 50.0, *vv, v0 - 50.0]))
        assert t1 - h <= fc.max_q_time_s <= t1 + h, (fc.max_q_time_s - t1) / h
        assert fc.max_q_Pa == pytest.approx(float(np.max(fc.q_bar_Pa)), rel=1e-12)


def test_integer_histories_give_float_results_and_the_range_edges_are_inside():
    t = np.arange(0, 81)                            # integer seconds, metres and m/s, as a user may give them
    z = 1000 * t
    v = 10 * t * (80 - t) // 40
    asc = _Ascent([], [], [])
    asc.t, asc.y, asc.speed = t, z, v               # bypass _Ascent's float conversion
    fc = atm.flight_conditions(asc)
    for k in ("t", "altitude_m", "speed_m_s", "mach", "q_bar_Pa"):
        assert getattr(fc, k).dtype == float, k
    np.testing.assert_allclose(fc.q_bar_Pa, 0.5 * atm.atmosphere(z.astype(float)).density_kg_m3 * v.astype(float)**2,
                               rtol=1e-14)
    # a sample exactly at either edge of the range is evaluated
    lo, hi = atm.ALTITUDE_RANGE_M
    fc = atm.flight_conditions(_Ascent([0.0, 1.0, 2.0, 3.0], [lo, lo + 10.0, hi - 10.0, hi], [10.0, 20.0, 10.0, 5.0]))
    assert fc.in_atmosphere.all() and np.isfinite(fc.mach).all()


def test_a_missing_value_is_refused_not_a_traceback():
    # None becomes NaN under the float conversion and is refused with the field named (not a TypeError)
    with pytest.raises(FlexlvError, match="altitude_m contains non-finite altitudes"):
        atm.atmosphere([0.0, None])
    fc = atm.flight_conditions(_Ascent(np.arange(5.0), np.full(5, 100.0), [1.0, 2.0, 3.0, 2.0, 1.0]))
    with pytest.raises(FlexlvError, match=r"q_bar_at\(\): t_s = None is outside"):
        fc.q_bar_at(None)
