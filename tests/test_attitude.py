"""Closed-loop attitude control: margins, verdicts, filters, sensors, flight, robustness."""

import control
import numpy as np
import pytest

from flexlv import FlexlvError
from flexlv.attitude import (Actuator, DesignTargets, FilterSection, closed_loop, closed_loop_flight,
                             closed_loop_poles, design_autopilot, margins,
                             nyquist_unstable_poles, pitch_plant, robustness_sweep)
from flexlv.published import paper_table1
from flexlv.trajectory import ascent


@pytest.fixture(scope="module")
def dc(reduced):
    return reduced["double-compatible"]


@pytest.mark.parametrize("method", ["fem", "double-compatible"])
def test_default_design_meets_the_targets(fem, reduced, method):
    model = fem if method == "fem" else reduced[method]
    p = pitch_plant(model)
    rep = margins(p, design_autopilot(p))
    t = DesignTargets()
    assert rep.closed_loop_stable and rep.targets_met
    for r in (rep.rigid_only, rep.full_loop):
        assert r.gain_margin_db >= t.gain_margin_db and r.phase_margin_deg >= t.phase_margin_deg
        assert r.delay_margin_s >= t.delay_margin_s
    # the loop sees the bending modes of the vehicle up to 100 Hz: the published FEM modes 4, 5, 6, 8, 10, 11
    # (7 and 9 are axial; independent reference: the paper's Table 1)
    published = paper_table1().natural_freq["fem"][[3, 4, 5, 7, 9, 10]]
    assert np.allclose([m.freq_hz for m in rep.modes], published, rtol=1e-6)  # observed 7e-9 (DC vs FEM)
    for m in rep.modes:
        assert (m.stabilised_by == "gain" and -m.loop_gain_db >= 12) or \
               (m.stabilised_by == "phase" and m.phase_margin_deg >= 30)


def test_reduced_and_fem_margins_agree(fem, dc):
    a = margins(pitch_plant(fem), design_autopilot(pitch_plant(fem)))
    b = margins(pitch_plant(dc), design_autopilot(pitch_plant(dc)))
    for k in ("gain_margin_db", "phase_margin_deg", "delay_margin_s"):
        assert getattr(a.rigid_only, k) == pytest.approx(getattr(b.rigid_only, k), rel=1e-8)
        # the FEM keeps high modes the reduction truncates: their quasi-static share of the low band (1.8e-6 observed)
        assert getattr(a.full_loop, k) == pytest.approx(getattr(b.full_loop, k), rel=1e-5)
    for ma, mb in zip(a.modes, b.modes):
        assert ma.loop_gain_db == pytest.approx(mb.loop_gain_db, abs=1e-3)


def test_delay_margin_is_a_real_delay_margin(dc):
    # adding a delay just below the delay margin keeps the loop stable, just above destabilises it
    p = pitch_plant(dc)
    ap = design_autopilot(p)
    dm = margins(p, ap).full_loop.delay_margin_s
    from dataclasses import replace
    base = ap.actuator.delay_s
    for extra, stable in ((0.9 * dm, True), (1.15 * dm, False)):
        ap2 = replace(ap, actuator=replace(ap.actuator, delay_s=base + extra, pade_order=6))
        assert bool(np.all(closed_loop_poles(p, ap2).real < 0)) is stable


def test_gain_margin_is_a_real_gain_margin(dc):
    p = pitch_plant(dc)
    ap = design_autopilot(p)
    gm = margins(p, ap).full_loop.gain_margin_db
    from dataclasses import replace
    for factor, stable in ((10 ** (0.95 * gm / 20), True), (10 ** (1.05 * gm / 20), False)):
        poles = closed_loop_poles(p, replace(ap, gain=ap.gain * factor))
        assert bool(np.all(poles.real < 0)) is stable


@pytest.mark.parametrize("sensor_z", [5.0, 15.0, 30.0, 45.0, 55.0])
@pytest.mark.parametrize("filtered", [True, False])
def test_poles_nyquist_and_feedback_agree(dc, sensor_z, filtered):
    p = pitch_plant(dc, sensor_z)
    ap = design_autopilot(p)
    ap = ap if filtered else ap.without_filter()
    poles = closed_loop_poles(p, ap)
    n_rhp = int(np.sum(poles.real > 0))
    assert nyquist_unstable_poles(p, ap) == n_rhp  # the FRF-only route
    # control.feedback on the loop assembled in the other order gives the same poles
    veh = p.system()
    Ploop = veh[["theta_s", "q_s"], "delta"]
    K = control.ss([], [], [], [[ap.gain * ap.kp, ap.gain * ap.kd]])
    L = control.ss(ap.filter_tf()) * control.ss(ap.actuator.transfer_function()) * (K * Ploop)
    fb = np.sort_complex(np.linalg.eigvals(control.feedback(L, 1).A))
    assert np.allclose(fb, np.sort_complex(poles), rtol=1e-6, atol=1e-8)
    assert margins(p, ap).closed_loop_stable is (n_rhp == 0)


def test_without_filter_the_bending_mode_destabilises_the_loop(dc):
    p = pitch_plant(dc)  # sensors at 15 m
    ap = design_autopilot(p)
    bad = margins(p, ap.without_filter())
    good = margins(p, ap)
    assert not bad.closed_loop_stable and bad.max_pole_real > 0.01
    first = bad.modes[0]
    assert first.loop_gain_db > 0 and first.freq_hz == pytest.approx(paper_table1().natural_freq["fem"][3], rel=1e-6)
    assert good.closed_loop_stable and good.targets_met


def test_notch_depth_at_design_frequency():
    for depth in (10.0, 20.0, 30.0):
        f = FilterSection("notch", 6.0, zeta=0.7, depth_db=depth)
        H = f.transfer_function()(2j * np.pi * 6.0)
        assert 20 * np.log10(abs(H)) == pytest.approx(-depth, abs=1e-9)
        assert abs(f.transfer_function()(2j * np.pi * 0.01)) == pytest.approx(1.0, abs=1e-4)
    lp = FilterSection("lowpass", 3.0, zeta=0.5).transfer_function()
    assert abs(lp(2j * np.pi * 3.0)) == pytest.approx(1.0, rel=1e-12)  # 1/(2 zeta) at w_n


def test_sensor_outputs_are_the_mode_slopes(dc):
    p = pitch_plant(dc, 15.0)
    basis = dc.modal_analysis()
    h = 1e-4
    for k, label in enumerate(p.modal.mode_labels[1:6], start=1):
        j = basis.labels.index(label)
        phi = basis.shapes[:, j]
        slope_fd = (dc.output_matrix("w", 15.0 + h) @ phi - dc.output_matrix("w", 15.0 - h) @ phi) / (2 * h)
        assert p.modal.C[0, k] == pytest.approx(slope_fd, rel=1e-6)
        assert p.modal.C[1, k] == p.modal.C[0, k]  # the rate gyro sees the same slope
    # the rigid pitch mode is seen as a unit rotation per unit pitch coordinate
    assert p.modal.C[0, 0] == pytest.approx(dc.output_matrix("theta", 15.0) @ basis.shapes[:, 2])


def test_control_effectiveness_is_thrust_times_arm_over_inertia(dc, vehicle):
    p = pitch_plant(dc)
    T = dc.rigid_body_modes()[:, 2]  # mass-normalised pitch mode
    # I = (1 / (theta of the mass-normalised pitch mode))^2
    theta_per_q = dc.output_matrix("theta", "cg") @ T
    inertia = 1.0 / theta_per_q**2
    assert p.mu == pytest.approx(vehicle.thrust_N * vehicle.mass_centre_z_m / inertia, rel=1e-10)


def test_closed_loop_flight_tracks_the_program(dc):
    traj = ascent(np.linspace(0.0, 40.0, 401), vehicle=dc.vehicle)
    p = pitch_plant(dc)
    ap = design_autopilot(p)
    r = closed_loop_flight(dc, ap, p, traj, dt_s=5e-3)
    ch = r.iteration_changes
    # the fixed point iterates: the first pass meets a real nonlinearity, each pass shrinks it by ~delta^2
    assert ch[0] > 1e-7 and ch[1] < 1e-3 * ch[0] and ch[-1] < 1e-12
    # the returned delta is a fixed point: sin(delta) - delta fed back reproduces delta
    sys = closed_loop(p, ap)
    q_cmd = np.diff(r.theta_cmd) / np.diff(r.time)  # forward differences: exact on the linear segments
    q_cmd = np.r_[q_cmd, q_cmd[-1]]
    nl = np.sin(r.delta) - r.delta
    again = control.forced_response(sys, r.time, np.vstack([r.theta_cmd, q_cmd, nl]))
    assert np.abs(again.outputs["delta_act"] + nl - r.delta).max() < 1e-9 * np.abs(r.delta).max()
    assert np.degrees(np.abs(r.tracking_error).max()) < 1.5
    assert np.degrees(np.abs(r.delta).max()) < 1.0
    assert np.degrees(np.abs(r.theta[-1] - r.theta_cmd[-1])) < 0.05
    # second route for the elastic deflections: python-control's forced_response on the flexible plant,
    # driven by the thrust components of the returned delta(t)
    from flexlv import plant
    from flexlv.response import thrust_inputs
    d = r.deflections
    U, names = thrust_inputs(dc.vehicle, r.delta)
    sys_f = plant(dc, inputs=list(names), outputs=["w_cg", "w_nose", "wbar_vehicle"],
                  damping=float(p.modal.damping_ratio[1]), rigid_body=False)
    ref = control.forced_response(sys_f, r.time, U)
    for o in ("w_cg", "w_nose"):
        scale = np.abs(ref.outputs[o]).max()
        assert scale > 1e-6  # a real deflection (m)
        assert np.abs(d.outputs[o] - ref.outputs[o]).max() < 1e-8 * scale  # observed ~1e-12
    assert np.abs(d.outputs["wbar_vehicle"]).max() < 1e-12 * np.abs(d.outputs["w_cg"]).max() + 1e-15


def test_robustness_sweep_box(dc):
    p = pitch_plant(dc)
    ap = design_autopilot(p)
    cases = robustness_sweep(dc, ap, 15.0)
    assert len(cases) == 27
    assert {(c.freq_scale, c.bending_damping, c.effectiveness) for c in cases} == {
        (f, z, e) for f in (0.8, 1.0, 1.2) for z in (0.0025, 0.005, 0.02) for e in (0.7, 1.0, 1.3)}
    f1 = p.modal.freq_rad[1] / (2 * np.pi)
    for c in cases:
        # every axis moves what it claims: frequency, damping ratio and effectiveness of the plant
        assert c.plant_first_bending_hz == pytest.approx(c.freq_scale * f1, rel=1e-12)
        assert c.plant_bending_damping == pytest.approx(c.bending_damping, rel=1e-12)
        assert c.plant_mu == pytest.approx(c.effectiveness * p.mu, rel=1e-12)
        # effectiveness scales the loop gain: the rigid-only gain margin moves by exactly -20 log10(eff)
        same = [o for o in cases if o.freq_scale == c.freq_scale and o.bending_damping == c.bending_damping
                and o.effectiveness == 1.0][0]
        assert c.margins.rigid_only.gain_margin_db == pytest.approx(
            same.margins.rigid_only.gain_margin_db - 20 * np.log10(c.effectiveness), abs=1e-6)
    nominal = [c for c in cases if (c.freq_scale, c.bending_damping, c.effectiveness) == (1.0, 0.005, 1.0)][0]
    assert nominal.margins.targets_met
    assert nominal.margins.full_loop.gain_margin_db == pytest.approx(margins(p, ap).full_loop.gain_margin_db)
    # the damping axis changes the bending peaks: more damping, lower first-mode loop gain
    lo = [c for c in cases if (c.freq_scale, c.bending_damping, c.effectiveness) == (1.0, 0.0025, 1.0)][0]
    hi = [c for c in cases if (c.freq_scale, c.bending_damping, c.effectiveness) == (1.0, 0.02, 1.0)][0]
    assert hi.margins.modes[0].loop_gain_db < nominal.margins.modes[0].loop_gain_db < lo.margins.modes[0].loop_gain_db


@pytest.mark.parametrize("call,match", [
    (lambda dc: pitch_plant(dc, 60.0), "outside the vehicle's main part"),
    (lambda dc: Actuator(bandwidth_rad_s=0.0), "actuator bandwidth must be positive"),
    (lambda dc: Actuator(bandwidth_rad_s=-5.0), "actuator bandwidth must be positive"),
    (lambda dc: FilterSection("notch", -1.0), "filter frequency must be positive"),
    (lambda dc: FilterSection("bandpass", 3.0), "filter kind must be"),
    (lambda dc: design_autopilot(pitch_plant(dc), crossover_rad_s=0.0), "crossover frequency must be positive"),
])
def test_bad_attitude_input(dc, call, match):
    with pytest.raises(FlexlvError, match=match):
        call(dc)


def test_filter_above_nyquist_or_grid_is_refused(dc):
    p = pitch_plant(dc)
    ap = design_autopilot(p, filters=(FilterSection("lowpass", 150.0),))
    with pytest.raises(FlexlvError, match="above the Nyquist frequency 100 Hz"):
        closed_loop_flight(dc, ap, p, ascent(np.linspace(0, 5, 51), vehicle=dc.vehicle), dt_s=5e-3)
    ap = design_autopilot(p, filters=(FilterSection("lowpass", 500.0),))
    with pytest.raises(FlexlvError, match="above the analysis grid"):
        margins(p, ap)


def test_undamped_bending_modes_have_no_margin(dc):
    p = pitch_plant(dc, bending_damping=0.0)
    with pytest.raises(FlexlvError, match="undamped .* no margin exists; give a bending damping ratio > 0"):
        margins(p, design_autopilot(p))
