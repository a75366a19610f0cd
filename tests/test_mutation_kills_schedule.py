"""Tests written to kill surviving mutants of ``flexlv.autopilot.schedule``'s scheduled autopilot (issue 16).

``ScheduledAutopilot`` (``at``, ``fixed``, ``rows``, ``to_json``), ``schedule_autopilot``, ``bending_filter``,
``flight_plants`` and the JSON helpers; the margin schedule's are in
``tests/test_mutation_kills_schedule_margins.py``.  See docs/mutation/schedule.md.

Checked against: linear interpolation between frozen times written here (on hand-made designs whose
gains, filter frequencies and non-interpolated fields all differ), the documented switch and nearest
rules of :meth:`ScheduledAutopilot.at` and :meth:`~ScheduledAutopilot.fixed`, the frozen limit (a schedule
of one point is the design of its one plant, held), the plant's own modes and damping ratio (closed form
``damp = 2 zeta w``), the notch's closed-form attenuation at its centre, the documented tracking rule (the
notch follows the tracked mode even when a lower mode appears), and the JSON contract (the attributes, in
plain JSON types with no NaN or infinity).
"""

import json
from dataclasses import replace

import numpy as np
import pytest

import flexlv
from flexlv import FlexlvError
from flexlv.autopilot import Actuator, Autopilot, design_autopilot, flight_plants, schedule_autopilot
from flexlv.autopilot.filters import FilterSection
from flexlv.autopilot.schedule import ScheduledAutopilot, _json_clean, _plain, bending_filter
from flexlv.flight import flight_models
from flexlv.pitch_plant import pitch_plant


@pytest.fixture(scope="module")
def two():
    """The strap-on flight at two frozen times (propellant burnt between them: mu and f1 change)."""
    fm = flight_models(flexlv.example_vehicle("paper_flight"), [0.0, 50.0], n_modes=3)
    return fm, flight_plants(fm)


def _f1(plant) -> float:
    """The plant's first bending frequency (Hz), straight from its modal data."""
    return float(plant.modal.freq_rad[1] / (2 * np.pi))


def _with_bending_hz(plant, f_hz):
    """The plant with its bending frequencies replaced (Hz), e.g. to put a new mode below the tracked one."""
    freq = plant.modal.freq_rad.copy()
    freq[1:1 + len(f_hz)] = 2 * np.pi * np.asarray(f_hz)
    return replace(plant, modal=replace(plant.modal, freq_rad=freq))


# ------------------------------------------------------------------------------------- JSON helpers
def test_plain_json_types_with_infinities_as_strings_and_nan_as_null():
    d = {"a": np.float64(1.5), "b": [np.inf, -np.inf, (np.nan, 2.0)], "c": {"d": float("-inf"), "e": "x"},
         "f": 3, "g": None, "h": True}
    clean = _json_clean(d)
    assert clean == {"a": 1.5, "b": ["inf", "-inf", [None, 2.0]], "c": {"d": "-inf", "e": "x"}, "f": 3,
                     "g": None, "h": True}
    assert type(clean["a"]) is float
    assert json.loads(json.dumps(clean, allow_nan=False)) == clean   # strict JSON: no NaN/Infinity tokens
    assert _plain(np.float32(0.25)) == 0.25 and _plain(-2.0) == -2.0 and _plain("inf") == "inf"


# ------------------------------------------------------------------------------------- bending filter
def test_bending_filter_defaults_are_the_documented_recipe():
    notch, low = bending_filter("default", 5.0)
    assert (notch.kind, notch.freq_hz, notch.zeta, notch.depth_db) == ("notch", 5.0, 1.0, 30.0)
    assert (low.kind, low.freq_hz, low.zeta) == ("lowpass", pytest.approx(1.5, rel=1e-15), 0.5)
    # closed form: the notch's gain at its centre is zeta_z/zeta = 10^(-depth/20), i.e. -30 dB
    w = 2 * np.pi * 5.0
    h = complex(np.asarray(notch.transfer_function()(1j * w)).reshape(-1)[0])
    assert 20 * np.log10(abs(h)) == pytest.approx(-30.0, abs=1e-9)
    assert bending_filter("notch", 5.0, 12.0) == (FilterSection("notch", 5.0, zeta=1.0, depth_db=12.0),)


# ------------------------------------------------------------------------------------- flight plants
def test_flight_plants_are_each_times_pitch_plant_with_the_given_damping(two):
    fm, _ = two
    plants = flight_plants(fm, bending_damping=0.02)
    assert len(plants) == 2
    for p, m in zip(plants, fm.models):
        ref = pitch_plant(m, 15.0, bending_damping=0.02)   # paper_flight's [study] sensor_z_m = 15 m
        assert p.mu == ref.mu and np.array_equal(p.modal.freq_rad, ref.modal.freq_rad)
        # closed form: damp = 2 zeta w for every bending mode
        assert np.allclose(p.modal.damp[1:] / p.modal.freq_rad[1:], 2 * 0.02, rtol=1e-12, atol=0)
    assert plants[1].mu > 1.1 * plants[0].mu        # 50 s has its own plant (observed 1.39 vs 1.19)


def test_one_frozen_time_is_the_fixed_design_of_its_plant():
    # the frozen limit: a schedule of one point is design_autopilot on that plant, held at every query
    v = flexlv.example_vehicle("paper_flight")
    fm = flight_models(v, [0.0], n_modes=3)
    (p,) = flight_plants(fm)                          # the default station: the liftoff vehicle's 15 m
    assert p.sensor_z_m == 15.0
    sa = schedule_autopilot(fm)
    ref = design_autopilot(p, filters=bending_filter("default", _f1(p)))
    assert sa.autopilots == (ref,)
    assert sa.at(0.0) == ref and sa.fixed() == ref and sa.fixed(80.0) == ref
    assert sa.notch_source == ("tracked",) and sa.notch_track == "mode1" and sa.switch_times_s == ()


# ------------------------------------------------------------------------------------- schedule_autopilot
def test_schedule_options_reach_every_design(two):
    fm, plants = two
    act = Actuator(bandwidth_rad_s=40.0, damping=0.5, delay_s=0.01)
    sa = schedule_autopilot(fm, notch_depth_db=20.0, actuator=act, filter_kind="notch")   # plants by default
    f1 = [_f1(p) for p in plants]
    for k, ap in enumerate(sa.autopilots):
        assert ap.actuator == act
        assert ap.filters == (FilterSection("notch", f1[k], zeta=1.0, depth_db=20.0),)
        assert ap.gain * plants[k].mu == pytest.approx(-1.0, rel=1e-14)
    assert sa.first_bending_hz.dtype == np.float64 and sa.first_bending_hz.tolist() == f1
    assert sa.filter_kind == "notch" and schedule_autopilot(fm, plants).filter_kind == "default"
    assert sa.mu.tolist() == [p.mu for p in plants]


def test_custom_filters_get_the_given_plant_and_the_notch_frequency(two):
    fm, _ = two
    plants = flight_plants(fm, sensor_z_m=20.0)      # not the default station: the design must use these
    seen = []

    def filters(p, f):
        seen.append((p, f))
        return (FilterSection("notch", f, zeta=0.8, depth_db=p.sensor_z_m),)

    sa = schedule_autopilot(fm, plants, filters=filters)
    assert [p for p, _ in seen] == list(plants) and all(a is b for (a, _), b in zip(seen, plants))
    assert [f for _, f in seen] == [_f1(p) for p in plants]
    assert [ap.filters[0].depth_db for ap in sa.autopilots] == [20.0, 20.0]
    assert sa.filter_kind == "custom" and sa.to_json()["filter_kind"] == "custom"


def test_plants_and_times_without_flight(two):
    _, plants = two
    sp = schedule_autopilot(None, plants, times_s=[0, 50])     # integer seconds
    assert sp.times_s.dtype == np.float64 and sp.switch_times_s == ()
    assert sp.notch_source == ("plant", "plant") and sp.notch_track is None
    a, b = sp.autopilots
    assert sp.at(10.0).gain == pytest.approx(a.gain + 0.2 * (b.gain - a.gain), rel=1e-14)
    assert sp.to_json()["switch_times_s"] == []


def test_notch_stays_on_the_tracked_mode_when_a_lower_mode_appears(two):
    fm, plants = two
    f_track = fm.natural_freq[:, 0]                   # "mode1": the liftoff plant's first bending mode
    # at 50 s a new mode at 2 Hz below the tracked one: the notch follows the track, not the lowest mode
    p1 = _with_bending_hz(plants[1], [2.0, _f1(plants[1])])
    sa = schedule_autopilot(fm, (plants[0], p1))
    assert sa.notch_track == "mode1" and sa.notch_source == ("tracked", "tracked")
    assert sa.first_bending_hz[1] == pytest.approx(f_track[1], rel=1e-9)
    # the first plant's first bending mode is the flight's second track: the notch follows that track
    p0 = _with_bending_hz(plants[0], [fm.natural_freq[0, 1]])
    p1 = _with_bending_hz(plants[1], [fm.natural_freq[1, 1]])
    sb = schedule_autopilot(fm, (p0, p1))
    assert sb.notch_track == "mode2" and sb.notch_source == ("tracked", "tracked")


def test_tracking_match_is_relative(two):
    fm, _ = two
    # frequencies by another route agreeing to 2e-7 relative (within the match) are the tracked mode
    plants = flight_plants(fm)
    near = tuple(_with_bending_hz(p, p.modal.freq_rad[1:] / (2 * np.pi) * (1 + 2e-7)) for p in plants)
    sa = schedule_autopilot(fm, near)
    assert sa.notch_track == "mode1" and sa.notch_source == ("tracked", "tracked")
    assert sa.first_bending_hz.tolist() == [_f1(p) for p in near]
    # plants 10 % off every track: no tracking at all, each plant's own first bending mode
    off = tuple(_with_bending_hz(p, p.modal.freq_rad[1:] / (2 * np.pi) * 1.1) for p in plants)
    so = schedule_autopilot(fm, off)
    assert so.notch_track is None and so.notch_source == ("plant", "plant")
    assert so.first_bending_hz.tolist() == [_f1(p) for p in off]
    # tracked at liftoff, but the 50 s plant is 10 % off the track: that time falls back to its plant
    sm = schedule_autopilot(fm, (plants[0], off[1]))
    assert sm.notch_track == "mode1" and sm.notch_source == ("tracked", "plant")
    assert sm.first_bending_hz[1] == _f1(off[1])


def test_a_plant_without_bending_mode_is_a_named_error(two):
    fm, plants = two
    rigid = pitch_plant(fm.models[1], 15.0, n_modes=3)     # the three rigid modes only
    assert rigid.n_bending == 0
    with pytest.raises(FlexlvError, match="frozen time 50 s: the pitch plant has no bending mode"):
        schedule_autopilot(fm, (plants[0], rigid))          # tracked, then a time with nothing to track
    with pytest.raises(FlexlvError, match="frozen time 50 s: the pitch plant has no bending mode"):
        schedule_autopilot(None, (plants[0], rigid), times_s=[0.0, 50.0])


# ------------------------------------------------------------------------------------- at / fixed
def _ap(kp, kd, gain, f, zeta, depth):
    return Autopilot(kp, kd, gain, filters=(FilterSection("notch", f, zeta=zeta, depth_db=depth),
                                            FilterSection("lowpass", 0.3 * f, zeta=zeta / 2)))


def _hand_schedule(times, aps, switches=()):
    n = len(times)
    return ScheduledAutopilot(times_s=np.asarray(times, dtype=float), autopilots=tuple(aps), mu=np.ones(n),
                              first_bending_hz=np.array([a.filters[0].freq_hz for a in aps]), notch_track=None,
                              notch_source=("plant",) * n, switch_times_s=tuple(switches), filter_kind="custom")


@pytest.fixture(scope="module")
def hand():
    # every field differs between the designs, the interpolated ones and the held ones (zeta, depth)
    aps = (_ap(1.0, 1.4, -0.8, 5.0, 1.0, 30.0), _ap(2.0, 1.0, -0.6, 6.0, 0.8, 25.0),
           _ap(1.5, 2.0, -1.0, 7.0, 0.6, 20.0), _ap(4.0, 3.0, -0.5, 9.0, 0.4, 15.0))
    return _hand_schedule([10.0, 20.0, 40.0, 60.0], aps)


def _lerp_ref(a, b, w):
    """Linear interpolation written out: gains and frequencies, damping and depth from the earlier design."""
    def f(x, y):
        return (1 - w) * x + w * y
    return (f(a.kp, b.kp), f(a.kd, b.kd), f(a.gain, b.gain), [f(fa.freq_hz, fb.freq_hz) for fa, fb in
                                                                 zip(a.filters, b.filters)],
            [(s.kind, s.zeta, s.depth_db) for s in a.filters])


def _fields(ap):
    return (ap.kp, ap.kd, ap.gain, [s.freq_hz for s in ap.filters], [(s.kind, s.zeta, s.depth_db)
                                                                      for s in ap.filters])


@pytest.mark.parametrize("t, k, w", [(12.5, 0, 0.25), (30.0, 1, 0.5), (55.0, 2, 0.75)])
def test_at_interpolates_linearly_between_frozen_times(hand, t, k, w):
    got = _fields(hand.at(t))
    ref = _lerp_ref(hand.autopilots[k], hand.autopilots[k + 1], w)
    assert got[:3] == pytest.approx(ref[:3], rel=1e-14) and got[3] == pytest.approx(ref[3], rel=1e-14)
    assert got[4] == ref[4]


def test_at_frozen_times_is_that_times_design(hand):
    for t, ap in zip(hand.times_s, hand.autopilots):
        assert hand.at(t) == ap
    for t in (9.999, 60.001):
        with pytest.raises(FlexlvError, match="outside the schedule"):
            hand.at(t)


def test_at_holds_across_a_switch(hand):
    s = _hand_schedule(hand.times_s, hand.autopilots, switches=(30.0, 40.0))
    a0, a1, a2, a3 = s.autopilots
    # before the switch the last design before it, at and after it the first design at or after it
    assert s.at(29.0) == a1 and s.at(30.0) == a2 and s.at(35.0) == a2 and s.at(21.0) == a1
    # a switch at the start of an interval does not stop interpolation inside it
    assert s.at(50.0).kp == pytest.approx(0.5 * (a2.kp + a3.kp), rel=1e-14)
    assert s.at(15.0).kd == pytest.approx(0.5 * (a0.kd + a1.kd), rel=1e-14)


def test_at_picks_the_nearest_design_when_the_filters_differ(hand):
    a = _ap(1.0, 1.4, -0.8, 5.0, 1.0, 30.0)
    b = Autopilot(2.0, 1.0, -0.6, filters=(FilterSection("notch", 6.0, zeta=1.0, depth_db=30.0),))
    c = Autopilot(2.0, 1.0, -0.6, filters=(FilterSection("lowpass", 6.0),))
    for other in (b, c):
        s = _hand_schedule([0.0, 10.0], [a, other])
        # no section to interpolate: the nearer design; the midpoint goes to the later one (as at a switch)
        assert s.at(2.5) == a and s.at(5.0) == other and s.at(7.5) == other


def test_fixed_is_the_nearest_frozen_design(hand):
    s = _hand_schedule([0.0, 0.8, 30.0], hand.autopilots[:3])
    assert s.fixed() == s.autopilots[0]                 # default: liftoff
    assert s.fixed(0.7) == s.autopilots[1] and s.fixed(30.0) == s.autopilots[2] and s.fixed(16.0) == s.autopilots[2]
    assert hand.fixed(60.0) == hand.autopilots[3] and hand.fixed(21.0) == hand.autopilots[1]


# ------------------------------------------------------------------------------------- rows / JSON
def test_rows_and_json_hold_the_attributes(hand):
    s = _hand_schedule(hand.times_s, hand.autopilots, switches=(40.0,))
    s = replace(s, mu=np.array([1.25, 1.5, 2.0, 4.0]), notch_track="mode1",
                notch_source=("tracked", "tracked", "plant", "plant"), filter_kind="default")
    rows = s.rows()
    js = json.loads(json.dumps(s.to_json(), allow_nan=False))
    assert set(js) == {"filter_kind", "notch_track", "switch_times_s", "rows", "filters"}
    assert (js["filter_kind"], js["notch_track"], js["switch_times_s"]) == ("default", "mode1", [40.0])
    assert js["rows"] == rows and len(rows) == 4
    for k, (row, ap) in enumerate(zip(rows, s.autopilots)):
        assert row == {"t_s": s.times_s[k], "mu_per_s2": s.mu[k], "gain": ap.gain, "kp": ap.kp, "kd": ap.kd,
                       "notch_source": s.notch_source[k], "notch_hz": ap.filters[0].freq_hz,
                       "lowpass_hz": ap.filters[1].freq_hz}
        assert js["filters"][k] == [{"kind": f.kind, "freq_hz": f.freq_hz, "zeta": f.zeta, "depth_db": f.depth_db}
                                    for f in ap.filters]
