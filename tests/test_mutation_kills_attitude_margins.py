"""Tests written to kill surviving mutants of ``flexlv.autopilot.margins`` (issue 16, docs/mutation.md).

Every test runs on small hand-built pitch plants (a rigid pitch mode and a few bending modes, theta = q-row
residues chosen in the test), so that the references can be written out here: the loop
``L = g (Kp + Kd s) P_theta A F`` as a python-control transfer function or evaluated term by term,
``control.stability_margins`` of that loop (a second route to the crossings), the closed-loop poles, and the
documented rules of :func:`margin_grid` and :func:`margins`.
"""

import dataclasses
import importlib
import json

import control
import numpy as np
import pytest

from flexlv import FlexlvError
from flexlv.autopilot.actuator import Actuator
from flexlv.autopilot.closed_loop import closed_loop_poles
from flexlv.autopilot.design import Autopilot, DesignTargets
from flexlv.autopilot.filters import FilterSection
from flexlv.autopilot.loop_margins import StabilityMargins, loop_margins
from flexlv.pitch_plant import PitchPlant
from flexlv.plant import ModalPlant

# the module, not the function of the same name that flexlv.autopilot exports
M = importlib.import_module("flexlv.autopilot.margins")

MU = 2.0                # control effectiveness (1/s^2 per rad); the rigid residue of theta per delta is -MU
KP, KD = 2.25, 2.1      # Kp = wc^2, Kd = 2 zeta wc for wc = 1.5 rad/s, zeta = 0.7 (Kp != 1 on purpose)
ACT = Actuator(bandwidth_rad_s=50.0, damping=0.7, delay_s=0.02)


def plant(freqs=(), cs=(), res=(), labels=None) -> PitchPlant:
    """Rigid pitch plus bending modes ``freqs`` (rad/s), damping coefficients ``cs`` (1/s), theta residues ``res``."""
    n = 1 + len(freqs)
    labels = labels or tuple(f"mode {k}" for k in range(n))
    modal = ModalPlant(np.r_[0.0, freqs], np.r_[0.0, cs], np.r_[-MU, res].reshape(-1, 1), np.ones((3, n)),
                       np.array([0, 1, 2]), 1, ("delta",), ("theta_s", "q_s", "accel"), tuple(labels), "hand")
    return PitchPlant(modal, 0.0, MU, 0.0, 0.0)


def autopilot(kp=KP, kd=KD, filters=(), actuator=ACT) -> Autopilot:
    return Autopilot(kp, kd, -1.0 / MU, tuple(filters), actuator)


def filter_tf(f: FilterSection) -> control.TransferFunction:
    """The documented section, written out: notch zeta_z = zeta 10^(-depth/20), or w^2 / (s^2 + 2 zeta w s + w^2)."""
    w = 2 * np.pi * f.freq_hz
    den = [1.0, 2 * f.zeta * w, w * w]
    if f.kind == "lowpass":
        return control.tf([w * w], den)
    return control.tf([1.0, 2 * f.zeta * 10 ** (-f.depth_db / 20) * w, w * w], den)


def hand_loop(freqs=(), cs=(), res=(), kp=KP, kd=KD, filters=(), actuator=ACT) -> control.TransferFunction:
    """L(s) = g (Kp + Kd s) P_theta(s) A(s) F(s), with g = -1/mu and P_q = s P_theta, as a transfer function."""
    s = control.tf("s")
    P = -MU / s**2
    for w, c, r in zip(freqs, cs, res):
        P = P + r / (s**2 + c * s + w**2)
    wn, z = actuator.bandwidth_rad_s, actuator.damping
    L = (-1.0 / MU) * (kp + kd * s) * P * (wn**2 / (s**2 + 2 * z * wn * s + wn**2))
    if actuator.delay_s:
        L = L * control.tf(*control.pade(actuator.delay_s, actuator.pade_order))
    for f in filters:
        L = L * filter_tf(f)
    return L


def hand_frf(omega, freqs=(), cs=(), res=(), kp=KP, kd=KD, actuator=ACT) -> np.ndarray:
    """The same loop (no filter) evaluated term by term on the imaginary axis (for plants too big for a TF)."""
    s = 1j * np.asarray(omega, dtype=float)
    P = -MU / s**2 + sum(r / (s**2 + c * s + w**2) for w, c, r in zip(freqs, cs, res))
    wn, z = actuator.bandwidth_rad_s, actuator.damping
    num, den = control.pade(actuator.delay_s, actuator.pade_order)
    A = wn**2 / (s**2 + 2 * z * wn * s + wn**2) * np.polyval(num, s) / np.polyval(den, s)
    return (-1.0 / MU) * (kp + kd * s) * P * A


def python_control_margins(L):
    """(gain margins dB, phase crossovers, phase margins deg, gain crossovers), crossings in increasing frequency."""
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L, returnall=True)
    gm, pm, wpc, wgc = (np.atleast_1d(np.asarray(x, float)) for x in (gm, pm, wpc, wgc))
    keep = (wpc > 0) & np.isfinite(gm) & (gm > 0)
    i, k = np.argsort(wpc[keep]), np.argsort(wgc)
    return 20 * np.log10(gm[keep][i]), wpc[keep][i], pm[k], wgc[k]


# plant A: two gain-stabilised bending modes, a low-pass, the delayed actuator; stable and meets the targets
A_MODES = {"freqs": (100.0, 300.0), "cs": (2.0, 6.0), "res": (0.5, 0.3)}
A_FILTERS = (FilterSection("lowpass", 8.0, zeta=0.7),)


@pytest.fixture(scope="module")
def plant_a():
    p, ap = plant(**A_MODES), autopilot(filters=A_FILTERS)
    return p, ap, M.margins(p, ap)


def test_loop_transfer_and_frequency_response_are_the_hand_written_loop(plant_a):
    p, ap, _ = plant_a
    w = np.array([0.3, 1.5, 7.0, 99.0, 100.0, 310.0])
    full, rigid = hand_loop(**A_MODES, filters=A_FILTERS), hand_loop(filters=A_FILTERS)
    for got, ref in [(M.loop_transfer(p, ap)(1j * w), full(1j * w)),
                     (M.loop_transfer(p, ap, rigid_only=True)(1j * w), rigid(1j * w)),
                     (M.loop_frequency_response(p, ap, w), full(1j * w)),
                     (M.loop_frequency_response(p, ap, w, rigid_only=True), rigid(1j * w))]:
        assert np.allclose(got, ref, rtol=1e-10, atol=0)  # round-off: observed 2.6e-12
    # the bending modes are really in the full loop: near the first mode it differs from the rigid one
    assert abs(full(1j * 100.0) / rigid(1j * 100.0) - 1) > 0.1


def test_rigid_and_full_margins_are_python_controls(plant_a):
    _, _, rep = plant_a
    gms, wpc, pms, wgc = python_control_margins(hand_loop(filters=A_FILTERS))
    assert wgc.size == 1 and wpc.size >= 1
    r = rep.rigid_only
    # two root finders on the same loop agree to round-off (observed: pm 6e-14 deg, wc 2e-15, dm 2e-15, gm 3e-14 dB);
    # the tolerances are ~100 x that, to stay independent of the BLAS build
    assert r.phase_margin_deg == pytest.approx(pms[0], abs=1e-10)
    assert r.crossover_rad_s == pytest.approx(wgc[0], rel=1e-12)
    assert r.delay_margin_s == pytest.approx(np.radians(pms[0]) / wgc[0], rel=1e-12)
    assert r.gain_margin_db == pytest.approx(gms.min(), abs=1e-10)
    # full loop: the crossings below half the first bending frequency (50 rad/s) of the loop with the modes
    gms, wpc, pms, wgc = python_control_margins(hand_loop(**A_MODES, filters=A_FILTERS))
    f = rep.full_loop
    assert wgc[wgc < 50].size == 1
    assert f.phase_margin_deg == pytest.approx(pms[0], abs=1e-10)                    # observed 6e-14 deg
    assert f.gain_margin_db == pytest.approx(gms[(wpc > wgc[0]) & (wpc < 50)].min(), abs=1e-10)  # observed 4e-15
    assert rep.closed_loop_stable is True and rep.targets_met is True


def test_the_smallest_phase_margin_of_several_crossovers_and_no_delay_margin_when_negative():
    # a resonant low-pass (zeta 0.05 at 1 Hz) lifts |L| above 1 again: three gain crossovers, the last one unstable
    filt = (FilterSection("lowpass", 1.0, zeta=0.05),)
    rep = M.margins(plant(), autopilot(filters=filt))
    gms, wpc, pms, wgc = python_control_margins(hand_loop(filters=filt))
    assert wgc.size == 3 and np.argmin(pms) == 2 and pms.min() < 0
    r = rep.rigid_only
    assert r.phase_margin_deg == pytest.approx(pms.min(), abs=1e-10)  # round-off: observed 5e-13 deg
    assert r.crossover_rad_s == pytest.approx(wgc[2], rel=1e-12)       # observed 3e-15
    assert r.delay_margin_s == 0.0            # no delay margin of an unstable crossing
    assert r.gain_margin_db == pytest.approx(gms[wpc > wgc[-1]].min(), abs=1e-10)  # observed 5e-12 dB
    assert rep.full_loop == rep.rigid_only and rep.modes == ()   # no bending mode: the same loop, every band
    assert rep.closed_loop_stable is False and rep.max_pole_real > 0
    assert np.sum(closed_loop_poles(plant(), autopilot(filters=filt)).real > 0) > 0


def test_a_phase_margin_below_one_degree_still_has_its_delay_margin():
    rep = M.margins(plant(), autopilot(kd=0.125))
    _, _, pms, wgc = python_control_margins(hand_loop(kd=0.125))
    r = rep.rigid_only
    assert 0 < pms[0] < 1
    assert r.phase_margin_deg == pytest.approx(pms[0], abs=1e-10)                  # observed 3e-14 deg (of 0.64)
    assert r.delay_margin_s == pytest.approx(np.radians(pms[0]) / wgc[0], rel=1e-12)  # observed 5e-14
    assert r.delay_margin_s > 0


def test_a_loop_without_attitude_feedback_is_not_asymptotically_stable():
    # Kp = 0: the attitude is not fed back, the closed loop keeps the pole at s = 0 (a zero column of A)
    p, ap = plant(), autopilot(kp=0.0, kd=1.0)
    rep = M.margins(p, ap)
    assert np.min(np.abs(closed_loop_poles(p, ap))) < 1e-12   # observed 0.0
    assert abs(rep.max_pole_real) < 1e-12
    assert rep.closed_loop_stable is False
    t = DesignTargets()
    f = rep.full_loop      # every margin target is met, yet the verdict must be "not met"
    assert f.gain_margin_db >= t.gain_margin_db and f.phase_margin_deg >= t.phase_margin_deg
    assert f.delay_margin_s >= t.delay_margin_s
    assert rep.targets_met is False


def test_targets_met_needs_every_target_and_a_target_equal_to_the_margin_is_met(plant_a):
    p, ap, rep = plant_a
    f = rep.full_loop
    assert np.isfinite(f.gain_margin_db) and all(m.stabilised_by == "gain" for m in rep.modes)
    least_bending = min(-m.loop_gain_db for m in rep.modes)
    edge = DesignTargets(gain_margin_db=f.gain_margin_db, phase_margin_deg=f.phase_margin_deg,
                         delay_margin_s=f.delay_margin_s, bending_gain_margin_db=least_bending)
    at_edge = M.margins(p, ap, edge)
    assert at_edge.targets_met is True and at_edge.targets == edge
    assert all(m.meets_target is True for m in at_edge.modes)
    for change in ({"gain_margin_db": f.gain_margin_db + 0.01}, {"phase_margin_deg": f.phase_margin_deg + 0.01},
                   {"delay_margin_s": f.delay_margin_s * 1.001}, {"bending_gain_margin_db": least_bending + 0.01}):
        assert M.margins(p, ap, dataclasses.replace(edge, **change)).targets_met is False, change


def test_the_report_carries_its_targets_and_the_full_loops_crossings(plant_a):
    p, ap, rep = plant_a
    assert rep.targets == DesignTargets() and isinstance(rep.targets_met, bool)
    assert isinstance(rep.loop, StabilityMargins)
    # second route: loop_margins of the state-space loop, on its own grid (no grid given to margins)
    ref = loop_margins(M.loop_transfer(p, ap))
    assert np.array_equal(rep.loop.frequency_response[0], ref.frequency_response[0])
    assert rep.loop.phase_margins == ref.phase_margins and rep.loop.gain_margins == ref.gain_margins


def test_a_given_grid_is_the_one_the_margins_are_read_on(plant_a):
    p, ap, _ = plant_a
    w = np.logspace(-2, 3.5, 2500)
    rep = M.margins(p, ap, omega=w)
    grid = rep.loop.frequency_response[0]
    assert np.all(np.isin(w, grid))           # loop_margins only inserts points into a given grid
    assert np.array_equal(grid, loop_margins(M.loop_transfer(p, ap), w).frequency_response[0])
    # and the bending modes' peaks are read on it: the first mode's peak is the largest |L| of the grid in its band
    L = hand_frf(w, **A_MODES) * filter_tf(A_FILTERS[0])(1j * w)
    band = (w >= 100 - 15) & (w <= 100 + 15)
    assert rep.modes[0].loop_gain_db == pytest.approx(20 * np.log10(np.abs(L[band]).max()), abs=1e-9)


def test_a_given_grid_without_the_rigid_crossover_is_refused_naming_the_rigid_loop(plant_a):
    p, ap, _ = plant_a
    with pytest.raises(FlexlvError, match="the rigid-body loop has no gain crossover"):
        M.margins(p, ap, omega=np.logspace(1, 3.5, 800))


def test_a_crossover_above_half_the_first_bending_frequency_is_refused_naming_the_band():
    # the rigid loop crosses over at 2.33 rad/s; a weakly coupled mode at 3 rad/s puts the band's top at 1.5 rad/s
    p = plant((3.0,), (0.06,), (1e-6,))
    with pytest.raises(FlexlvError, match="the full loop below half the first bending frequency has no gain"):
        M.margins(p, autopilot())


def test_an_undamped_bending_mode_is_refused_also_when_it_is_not_the_last():
    p = plant((20.0, 60.0), (0.0, 0.6), (0.5, 0.3))
    with pytest.raises(FlexlvError, match="undamped"):
        M.margins(p, autopilot())


def test_the_default_grid_reaches_1_5_times_the_bending_band_and_refuses_a_filter_at_or_above_its_top():
    p = plant()
    wide = DesignTargets(bending_max_hz=200.0)          # grid to max(200, 1.5 x 200) = 300 Hz
    M.margins(p, autopilot(filters=(FilterSection("lowpass", 250.0),)), wide)
    with pytest.raises(FlexlvError, match="above the analysis grid"):
        M.margins(p, autopilot(filters=(FilterSection("lowpass", 400.0),)), wide)
    M.margins(p, autopilot(filters=(FilterSection("lowpass", 150.0),)))            # default grid: to 200 Hz
    with pytest.raises(FlexlvError, match="above the analysis grid"):
        M.margins(p, autopilot(filters=(FilterSection("lowpass", 200.5),)))
    w = np.linspace(0.01, 2 * np.pi * 150.0, 3000)        # a filter exactly at a given grid's top is refused too
    with pytest.raises(FlexlvError, match="above the analysis grid"):
        M.margins(p, autopilot(filters=(FilterSection("lowpass", 150.0),)), omega=w)


# plant B, read on a given grid: one strongly coupled mode at 20 rad/s (|L| = 8.3 dB at resonance, gain crossovers
# xa = 19.46 and xb = 20.44 rad/s) and weakly coupled modes (residue 1e-9, invisible in L) placed so that each band
# rule matters: the peak at a band's lower edge (7 rad/s) or upper edge (15 rad/s, on the 20 rad/s mode's flank),
# a band inside xa..xb holding no crossover (its edges 0.5 half-width short of xa and xb), a band whose peak is
# 0.5 dB, a damping ratio of 1e-8 (half-width floor 1e-6 omega), a mode exactly at bending_max_hz and one above it
# listed before lower ones.
WEAK = 1e-9
B_BMAX_HZ = 5.0


@pytest.fixture(scope="module")
def plant_b():
    from scipy.optimize import brentq
    strong = {"freqs": (20.0,), "cs": (0.4,), "res": (1.0,)}
    _, _, pms, wgc = python_control_margins(hand_loop(**strong))
    assert wgc.size == 3
    xa, xb = wgc[1], wgc[2]
    w_in, half_in = 0.5 * (xa + xb), (xb - xa) / 2 / 15.5
    w_half_db = brentq(lambda x: abs(hand_loop(**strong)(1j * x)) - 10 ** (0.5 / 20), 20.0, xb)  # |L| = 0.5 dB
    half_05 = (xb - w_half_db) / 15
    freqs = (7.0, 15.0, 20.0, w_in, 40.0, xb, 25.0, 2 * np.pi * B_BMAX_HZ)
    cs = (2 * 0.04 * 7.0, 2 * 0.01 * 15.0, 0.4, 2 * half_in, 0.8, 2 * half_05, 2 * 1e-8 * 25.0, 0.2)
    res = (WEAK, WEAK, 1.0, WEAK, WEAK, WEAK, WEAK, WEAK)
    half = [max(c / 2, 1e-6 * w) for w, c in zip(freqs, cs)]
    # a log grid plus every band's two edges (the 1e-8 mode gets only its edges)
    grid = np.unique(np.r_[np.logspace(-2, 3, 4000), [w + k * 15 * h for w, h in zip(freqs, half) for k in (-1, 1)]])
    p, ap, t = plant(freqs, cs, res), autopilot(), DesignTargets(bending_max_hz=B_BMAX_HZ)
    modes = {"freqs": freqs, "cs": cs, "res": res}
    return {"p": p, "ap": ap, "grid": grid, "half": half, "modes": modes, "targets": t, "crossings": (wgc, pms),
                "rep": M.margins(p, ap, t, omega=grid)}


def expected_modes(b, targets):
    """Per bending mode up to bending_max_hz, by the documented rules, from the hand-written L and crossings."""
    grid, (wgc, pms) = b["grid"], b["crossings"]
    mag = np.abs(hand_frf(grid, **b["modes"]))
    out = []
    for k, (w, h) in enumerate(zip(b["modes"]["freqs"], b["half"])):
        if w > 2 * np.pi * targets.bending_max_hz:
            continue
        lo, hi = w - 15 * h, w + 15 * h
        peak = 20 * np.log10(mag[(grid >= lo) & (grid <= hi)].max())
        if peak < 0:
            out.append((f"mode {k + 1}", w / (2 * np.pi), "gain", peak, None, bool(-peak >= targets.bending_gain_margin_db)))
        else:
            inside = np.abs(pms[(wgc >= lo) & (wgc <= hi)])
            pm = float(inside.min()) if inside.size else 0.0
            out.append((f"mode {k + 1}", w / (2 * np.pi), "phase", peak, pm, bool(pm >= targets.bending_phase_margin_deg)))
    return out


def check_modes(got, want):
    assert [m.label for m in got] == [w[0] for w in want]
    for m, (label, f, by, peak, pm, meets) in zip(got, want):
        assert m.freq_hz == pytest.approx(f, rel=1e-12) and m.stabilised_by == by, label
        assert m.loop_gain_db == pytest.approx(peak, abs=1e-12), label       # round-off: observed 7e-15 dB
        if pm is None:
            assert m.phase_margin_deg is None, label
        else:
            assert m.phase_margin_deg == pytest.approx(pm, abs=1e-4), label  # observed 1.1e-5 deg (the weak modes)
        assert m.meets_target is meets, label


def test_bending_mode_margins_follow_the_band_rules(plant_b):
    want = expected_modes(plant_b, plant_b["targets"])
    # the cases the plant was built for
    assert [w[2] for w in want] == ["gain", "gain", "phase", "phase", "phase", "gain", "gain"]
    assert want[3][4] == 0.0 and 0 < want[4][3] < 1 and "mode 5" not in [w[0] for w in want]
    check_modes(plant_b["rep"].modes, want)


def test_a_bending_target_equal_to_the_margin_is_met(plant_b):
    b = plant_b
    gain_mode, phase_mode = b["rep"].modes[5], b["rep"].modes[2]
    t = dataclasses.replace(b["targets"], bending_gain_margin_db=-gain_mode.loop_gain_db,
                            bending_phase_margin_deg=phase_mode.phase_margin_deg)
    rep = M.margins(b["p"], b["ap"], t, omega=b["grid"])
    assert rep.modes[5].meets_target is True and rep.modes[2].meets_target is True
    for m, m0 in zip(rep.modes, b["rep"].modes):
        assert dataclasses.replace(m, meets_target=None) == dataclasses.replace(m0, meets_target=None)
        assert m.meets_target is (-m.loop_gain_db >= t.bending_gain_margin_db if m.stabilised_by == "gain"
                                  else m.phase_margin_deg >= t.bending_phase_margin_deg)
    assert [m.meets_target for m in rep.modes] == [False, False, True, False, True, True, True]


def test_report_json_keys_are_the_field_names_and_round_trip(plant_b):
    rep = plant_b["rep"]
    d = json.loads(json.dumps(rep.to_json()))
    names = [f.name for f in dataclasses.fields(rep) if f.name != "targets"]
    assert list(d) == names
    assert M.LoopMargins(**d["rigid_only"]) == rep.rigid_only and M.LoopMargins(**d["full_loop"]) == rep.full_loop
    assert tuple(M.BendingModeMargin(**m) for m in d["modes"]) == rep.modes
    assert [list(m) for m in d["modes"]] == [[f.name for f in dataclasses.fields(M.BendingModeMargin)]] * len(d["modes"])
    assert (d["closed_loop_stable"], d["max_pole_real"], d["targets_met"]) == \
        (rep.closed_loop_stable, rep.max_pole_real, rep.targets_met)
    assert d["loop"] == json.loads(json.dumps(rep.loop.to_json()))
    # without the crossings the key is absent, the rest unchanged
    bare = dataclasses.replace(rep, loop=None).to_json()
    assert "loop" not in bare and bare == {k: v for k, v in rep.to_json().items() if k != "loop"}


def test_margin_grid_is_the_documented_log_grid_plus_a_cluster_at_every_mode_below_the_top():
    assert np.array_equal(M.margin_grid(plant()), np.logspace(-3, np.log10(2 * np.pi * 200.0), 4000))
    fmax = 50.0
    top = 2 * np.pi * fmax
    # 1.875 rad/s, c = 0.25: its cluster reaches 0 exactly (dropped: positive frequencies only); 377 rad/s is above
    # the top and listed before lower modes; 40 rad/s has zeta 1e-8 (half-width floor 1e-6 omega); one mode at the top
    freqs = (1.875, 100.0, 1.2 * top, 40.0, top)
    cs = (0.25, 2.0, 1.0, 2 * 1e-8 * 40.0, 3.0)
    w = M.margin_grid(plant(freqs, cs, (1.0,) * 5), fmax_hz=fmax)
    parts = [np.logspace(-3, np.log10(top), 4000)]
    parts += [wi + max(ci / 2, 1e-6 * wi) * np.linspace(-15, 15, 161) for wi, ci in zip(freqs, cs) if wi <= top]
    ref = np.unique(np.concatenate(parts))
    assert ref[0] == 0.0 and len(parts) == 5
    assert np.array_equal(w, ref[ref > 0])
    assert w.min() == 1e-3


def test_nyquist_count_uses_the_given_grid_and_the_tail_beyond_it():
    fast = Actuator(bandwidth_rad_s=1e4, damping=0.7, delay_s=0.0)
    # a strongly coupled mode at 400 Hz, zeta 0.001, destabilises the loop; the default grid (to 200 Hz, then 400
    # points per 3 decades) steps over its resonance, a grid clustered on it does not
    wi = 2 * np.pi * 400.0
    p, ap = plant((wi,), (2 * 0.001 * wi,), (50.0,)), autopilot(actuator=fast)
    n_rhp = int(np.sum(closed_loop_poles(p, ap).real > 0))
    assert n_rhp == 2
    fine = np.unique(np.r_[np.logspace(-3, 5, 4000), wi * (1 + 0.001 * np.linspace(-30, 30, 601))])
    assert M.nyquist_unstable_poles(p, ap, fine) == n_rhp
    # a mode at 300 Hz, zeta 0.02, above a given grid that stops at 200 Hz: only the contour's tail sees it
    wi = 2 * np.pi * 300.0
    p, ap = plant((wi,), (2 * 0.02 * wi,), (500.0,)), autopilot(actuator=fast)
    assert int(np.sum(closed_loop_poles(p, ap).real > 0)) == 2
    assert M.nyquist_unstable_poles(p, ap, np.logspace(-3, np.log10(2 * np.pi * 200.0), 3000)) == 2


def test_a_user_grid_that_misses_a_modes_band_is_refused_naming_omega_and_the_mode():
    # found by the mutation triage: such a grid made numpy raise "zero-size array to reduction operation" (a
    # traceback); the grid below stops at 10 rad/s, the mode's band is 20 +- 15 * 0.05 rad/s
    p = plant(freqs=(20.0,), cs=(0.1,), res=(0.3,), labels=("rigid", "bending 1"))
    omega = np.logspace(-2, 1, 400)
    with pytest.raises(FlexlvError, match=r"omega has no point within 15 half-bandwidths of mode bending 1 \(20 rad/s"):
        M.margins(p, autopilot(), omega=omega)
    # a grid that reaches the band is accepted (the default grid always does)
    M.margins(p, autopilot(), omega=np.r_[omega, np.linspace(19.0, 21.0, 201), np.logspace(1.4, 3, 200)])
