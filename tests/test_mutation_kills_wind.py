"""Mutation kills for flexlv.aero.wind (issue 16): profile table, 1-cosine gusts, Dryden spectra and records.

References written in the tests, independent of the module: the stated construction of the design profile
(breakpoints 0, 1 km, peak band, back-off, top; speeds 0 at the ground, power law below 1 km), the 1-cosine
closed form v = (A/2)(1 - cos(2 pi V (t - t0) / L)) of MIL-F-8785C 3.7.5, the MIL-F-8785C scale length
L_v = h / (0.177 + 0.000823 h)^1.2 ft (10 ft floor, linear 1000-2000 ft, 1750 ft above), the Dryden filter's
documented signal names, the stationary identity of an exactly sampled white-noise process
(Qd = P - Ad P Ad^T, Qd = Gd Gd^T with Gd lower triangular), and a second route for the record (the recursion
x[k+1] = Ad x[k] + Gd e[k] from x[0] = chol(P) z, written here).  Every bad argument must raise a FlexlvError
whose message starts with the field's name (the bad-input standard), so the regexes below are anchored.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexlv.aero.wind import (
    FT,
    design_wind_profile,
    dryden_discretisation,
    dryden_filter,
    dryden_psd,
    dryden_scale_length_m,
    dryden_turbulence,
    gust_sweep,
    one_minus_cosine_gust,
)
from flexlv.errors import FlexlvError


def _gust(t, a, length, v, t0):
    """The MIL-F-8785C 1-cosine shape, written independently of the module."""
    x = v * (np.asarray(t, float) - t0)
    return np.where((x >= 0) & (x <= length), 0.5 * a * (1.0 - np.cos(2.0 * np.pi * x / length)), 0.0)


# ---------------------------------------------------------------- design profile

def test_profile_breakpoint_table_and_its_json():
    p = design_wind_profile()
    # the documented defaults: 0, 1 km, peak band 10.5-13.5 km, back-off to 20 km, top 80 km; speeds 0 at the
    # ground (power law), 10 at 1 km, 75 in the band, 25 above
    assert p.altitude_m.tolist() == [0.0, 1000.0, 10500.0, 13500.0, 20000.0, 80000.0]
    assert p.speed_m_s.tolist() == [0.0, 10.0, 75.0, 75.0, 25.0, 25.0]
    d = p.to_json()
    assert set(d) == {"altitude_m", "speed_m_s", "surface_exponent", "source"}
    assert d["altitude_m"] == p.altitude_m.tolist() and d["speed_m_s"] == p.speed_m_s.tolist()
    assert d["surface_exponent"] == 1.0 / 7.0 and d["source"] == p.source
    # the provenance statement the module notes require: representative numbers, the shape's source, not sourced
    assert p.source.startswith("representative") and "NASA-HDBK-1001" in p.source
    assert p.source.endswith("not sourced design criteria)")
    # along() is speed_at() on an altitude history
    z = np.array([0.0, 500.0, 1000.0, 12000.0, 90000.0])
    np.testing.assert_array_equal(p.along(z), p.speed_at(z))
    # a numpy long double accepted as a speed must not leak into the arrays: to_json stays plain JSON
    q = design_wind_profile(peak_speed_m_s=np.longdouble(80.0), upper_speed_m_s=np.longdouble(20.0))
    assert q.speed_m_s.dtype == np.float64
    json.dumps(q.to_json())


@pytest.mark.parametrize("field", ["peak_base_m", "peak_top_m", "upper_base_m", "top_m", "speed_1km_m_s",
                                   "peak_speed_m_s", "upper_speed_m_s", "surface_exponent"])
def test_profile_refusals_name_the_field(field):
    with pytest.raises(FlexlvError, match=f"^{field} must be > 0"):
        design_wind_profile(**{field: -1.0})


@pytest.mark.parametrize("field, value, previous", [("peak_base_m", 1000.0, 1000.0),
                                                    ("peak_top_m", 10500.0, 10500.0),
                                                    ("upper_base_m", 13500.0, 13500.0),
                                                    ("top_m", 20000.0, 20000.0)])
def test_profile_refuses_a_breakpoint_equal_to_the_previous_one(field, value, previous):
    with pytest.raises(FlexlvError, match=rf"^design_wind_profile\(\): {field} = {value:g} m must lie above the "
                                          rf"previous breakpoint \({previous:g} m\)"):
        design_wind_profile(**{field: value})


def test_profile_refuses_a_missing_altitude():
    # None in an altitude list is NaN for a float array: refused with the field named, not a TypeError
    with pytest.raises(FlexlvError, match="altitude_m must be finite"):
        design_wind_profile().speed_at([1000.0, None])


# ---------------------------------------------------------------- 1-cosine gusts

def test_gust_default_entry_time_is_zero():
    t = np.linspace(0.0, 2.0, 201)
    np.testing.assert_allclose(one_minus_cosine_gust(t, 4.0, 150.0, 100.0), _gust(t, 4.0, 150.0, 100.0, 0.0),
                               rtol=0, atol=1e-14)   # observed 0


@pytest.mark.parametrize("kwargs, message", [({"amplitude_m_s": np.nan}, "^amplitude_m_s must be a finite"),
                                             ({"length_m": -1.0}, "^length_m must be > 0"),
                                             ({"speed_m_s": 0.0}, "^speed_m_s must be > 0"),
                                             ({"start_s": np.inf}, "^start_s must be a finite")])
def test_gust_refusals_name_the_field(kwargs, message):
    args = {"amplitude_m_s": 5.0, "length_m": 100.0, "speed_m_s": 100.0, "start_s": 0.0} | kwargs
    with pytest.raises(FlexlvError, match=message):
        one_minus_cosine_gust([0.0, 1.0], **args)


def test_gust_sweep_signals_json_and_edges():
    t = np.linspace(0.0, 2.5, 251)
    lengths = [0.5, 100.0, 200.0]
    s = gust_sweep(t, -3.0, lengths, 100.0, 0.5, response=lambda tt, u: 2.0 * u)
    for sig, length in zip(s.signals, lengths):
        np.testing.assert_allclose(sig, _gust(t, -3.0, length, 100.0, 0.5), rtol=0, atol=1e-14)   # observed 0
    np.testing.assert_allclose(s.peaks, 6.0 * np.array([np.max(np.abs(_gust(t, 1.0, L, 100.0, 0.5)))
                                                        for L in lengths]), rtol=1e-14)
    assert s.amplitude_m_s == -3.0 and s.speed_m_s == 100.0 and s.start_s == 0.5
    d = s.to_json()
    assert d == {"lengths_m": lengths, "amplitude_m_s": -3.0, "speed_m_s": 100.0, "start_s": 0.5,
                 "peaks": s.peaks.tolist(), "worst_length_m": s.worst_length_m}
    # no response: peaks None, no worst length in the JSON
    s0 = gust_sweep(t, 2.0, [100.0], 100.0)
    assert s0.start_s == 0.0     # the documented default entry time
    np.testing.assert_allclose(s0.signals[0], _gust(t, 2.0, 100.0, 100.0, 0.0), rtol=0, atol=1e-14)   # observed 0
    assert s0.to_json() == {"lengths_m": [100.0], "amplitude_m_s": 2.0, "speed_m_s": 100.0, "start_s": 0.0,
                            "peaks": None}
    # a gust that ends exactly at the last time, or between the last two, fits the grid
    tt = np.linspace(0.0, 1.0, 101)
    gust_sweep(tt, 1.0, [100.0], 100.0)                  # ends at 1.0 s = t[-1]
    gust_sweep(tt, 1.0, [99.5], 100.0)                   # ends at 0.995 s, after t[-2] = 0.99 s


@pytest.mark.parametrize("lengths", [[100.0, None], [100.0, np.nan], [-100.0], [0.0], [], [[100.0]], 100.0])
def test_gust_sweep_refuses_bad_lengths_naming_them(lengths):
    with pytest.raises(FlexlvError, match=r"^gust_sweep\(\): lengths_m must be positive"):
        gust_sweep(np.linspace(0.0, 3.0, 31), 1.0, lengths, 100.0)


@pytest.mark.parametrize("kwargs, message", [({"speed_m_s": -1.0}, "^speed_m_s must be > 0"),
                                             ({"start_s": np.nan}, "^start_s must be a finite"),
                                             ({"t": [0.0]}, "^time grid t must be")])
def test_gust_sweep_refusals_name_the_field(kwargs, message):
    args = {"t": np.linspace(0.0, 3.0, 31), "amplitude_m_s": 1.0, "lengths_m": [100.0], "speed_m_s": 100.0} | kwargs
    with pytest.raises(FlexlvError, match=message):
        gust_sweep(**args)


# ---------------------------------------------------------------- Dryden

def _lv_ft(h_ft):
    """MIL-F-8785C lateral scale length (ft) at h (ft), written independently of the module."""
    if h_ft <= 1000.0:
        h_ft = max(h_ft, 10.0)
        return h_ft / (0.177 + 0.000823 * h_ft) ** 1.2
    return 1000.0 + 750.0 * (min(h_ft, 2000.0) - 1000.0) / 1000.0   # L(1000 ft) = 1000 ft exactly


@pytest.mark.parametrize("h_ft", [0.0, 5.0, 10.0, 1000.5, 1999.0, 2000.5, 2100.0])
def test_scale_length_floor_and_band_edges(h_ft):
    # the linear band has slope 0.75 while the low-altitude formula's is ~0.0123 at 1000 ft: 1000.5 ft tells
    # them apart by 0.37 ft; past 2000 ft the value is held at 1750 ft
    assert dryden_scale_length_m(h_ft * FT) == pytest.approx(_lv_ft(h_ft) * FT, rel=1e-14)   # observed 0


def test_scale_length_refusal_names_the_field():
    with pytest.raises(FlexlvError, match="^altitude_m must be a finite"):
        dryden_scale_length_m(np.nan)


@pytest.mark.parametrize("field", ["speed_m_s", "scale_length_m", "sigma_m_s"])
def test_psd_and_filter_refusals_name_the_field(field):
    args = {"speed_m_s": 300.0, "scale_length_m": 500.0, "sigma_m_s": 1.0} | {field: -2.0}
    with pytest.raises(FlexlvError, match=f"^{field} must be > 0"):
        dryden_psd([0.0, 1.0], **args)
    with pytest.raises(FlexlvError, match=f"^{field} must be > 0"):
        dryden_filter(**args)


def test_filter_signal_names():
    h = dryden_filter(300.0, 500.0, 1.0)
    # documented: input ``noise``, output ``v_gust``; the system's name addresses it in interconnections
    assert h.input_labels == ["noise"] and h.output_labels == ["v_gust"] and h.name == "dryden"


def test_discretisation_noise_factor_is_the_lower_cholesky_factor_of_the_step_covariance():
    h = dryden_filter(200.0, 300.0, 1.3)
    ad, gd, _c, p = dryden_discretisation(h, 0.2)
    # stationarity of the exactly sampled process: P = Ad P Ad^T + Qd, so Qd = P - Ad P Ad^T
    qd = p - ad @ p @ ad.T
    np.testing.assert_allclose(gd @ gd.T, qd, rtol=0, atol=4e-15 * np.abs(qd).max())   # observed 3.6e-16 rel
    assert np.allclose(np.triu(gd, 1), 0.0)


@pytest.fixture(scope="module")
def record():
    t = 5.0 + 0.05 * np.arange(40)     # t[0] != 0 makes t[1] + t[0] differ from the step
    return t, dryden_turbulence(t, 250.0, 300.0, sigma_m_s=1.7, seed=11, scale_length_m=120.0)


def test_record_equals_the_recursion_from_a_stationary_start(record):
    t, rec = record
    assert rec.scale_length_m == 120.0            # the override, not the altitude's 1750 ft
    assert rec.sigma_m_s == 1.7 and rec.speed_m_s == 250.0 and rec.altitude_m == 300.0 and rec.seed == 11
    ad, gd, c, p = dryden_discretisation(dryden_filter(250.0, 120.0, 1.7), 0.05)
    # second route: the documented construction, x0 from the stationary distribution chol(P) z, then
    # x[k+1] = Ad x[k] + Gd e[k], y = C x, all normals from default_rng(seed) (x0's draw first)
    rng = np.random.default_rng(11)
    x = np.linalg.cholesky(p) @ rng.standard_normal(2)
    e = rng.standard_normal((gd.shape[1], t.size))
    y = []
    for k in range(t.size):
        y.append((c @ x).item())
        x = ad @ x + gd @ e[:, k]
    np.testing.assert_allclose(rec.v_m_s, y, rtol=0, atol=5e-14)   # observed 7.0e-15 (sigma 1.7 m/s)
    assert rec.v_m_s[0] != 0.0     # stationary from the first sample, not started at rest


def test_record_json(record):
    _t, rec = record
    d = rec.to_json()
    assert set(d) == {"sigma_m_s", "scale_length_m", "speed_m_s", "altitude_m", "seed", "n_samples", "dt_s",
                      "sample_rms_m_s"}
    assert (d["sigma_m_s"], d["scale_length_m"], d["speed_m_s"], d["altitude_m"], d["seed"], d["n_samples"]) == \
        (1.7, 120.0, 250.0, 300.0, 11, 40)
    assert d["dt_s"] == pytest.approx(0.05, rel=3e-14)   # observed 3.6e-15 (5.05 - 5.0)
    assert d["sample_rms_m_s"] == pytest.approx(np.sqrt(np.sum(rec.v_m_s * rec.v_m_s) / 40), rel=1e-14)
    json.dumps(d)


def test_record_on_the_shortest_grid_and_uniformity_tolerance():
    rec = dryden_turbulence([0.0, 0.1], 250.0, 300.0, sigma_m_s=1.0, seed=1)   # one step: dt has one entry
    assert rec.v_m_s.shape == (2,)
    # the documented uniformity check is relative 1e-9 with no absolute slack: a 1 ms grid with one step
    # 5e-9 s (5e-6 relative) longer is refused
    t = 1e-3 * np.arange(20)
    t[5:] += 5e-9
    with pytest.raises(FlexlvError, match="uniform"):
        dryden_turbulence(t, 250.0, 300.0, sigma_m_s=1.0)


@pytest.mark.parametrize("kwargs, message", [({"scale_length_m": -1.0}, "^scale_length_m must be > 0"),
                                             ({"t": [0.0]}, "^time grid t must be")])
def test_turbulence_refusals_name_the_field(kwargs, message):
    args = {"t": [0.0, 0.1, 0.2], "speed_m_s": 250.0, "altitude_m": 300.0, "sigma_m_s": 1.0} | kwargs
    with pytest.raises(FlexlvError, match=message):
        dryden_turbulence(**args)


# a NaN time used to give 0 m/s silently (found by the mutation triage, fixed in wind.py)
def test_gust_refuses_a_nan_time():
    for bad in ([0.0, np.nan], [np.inf]):
        with pytest.raises(FlexlvError, match=r"^one_minus_cosine_gust\(\): t must be finite"):
            one_minus_cosine_gust(bad, 5.0, 100.0, 100.0)
