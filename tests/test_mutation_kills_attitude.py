"""Tests that kill surviving mutants of the attitude autopilot (issue 16, item 5; docs/mutation.md).

actuator.py, filters.py, design.py and closed_loop.py (margins.py has its own file,
tests/test_mutation_kills_attitude_margins.py).  Each test checks a documented contract, a closed form written
here, or a second route.
"""

from dataclasses import replace

import control
import numpy as np
import pytest

import flexlv
from flexlv import FlexlvError
from flexlv.autopilot import (
    Actuator,
    FilterSection,
    closed_loop,
    closed_loop_flight,
    default_bending_filter,
    design_autopilot,
)
from flexlv.cms import reduce
from flexlv.pitch_plant import pitch_plant
from flexlv.published import paper_table1
from flexlv.response import flight_response
from flexlv.trajectory import ascent
from flexlv.vehicle import PitchProgram

# a binary time step: every breakpoint of SHORT_PROGRAM (whole seconds) is a grid point exactly; Nyquist 64 Hz
DT = 2.0 ** -7
# pitches from t = 0, a different rate on each segment, the last one not zero, and ends before the flight does
SHORT_PROGRAM = PitchProgram(times_s=(0.0, 1.0, 2.0, 3.0), theta_deg=(90.0, 89.0, 87.0, 87.5))


@pytest.fixture(scope="module")
def dc():
    return reduce(flexlv.paper_vehicle(), "double-compatible")


@pytest.fixture(scope="module")
def plant(dc):
    return pitch_plant(dc)


@pytest.fixture(scope="module")
def short_model():
    # the paper vehicle with a 3-s pitch program: its default ascent (and flight) is short; its study's zoom
    # window (120-130 s) would lie outside that program
    v = flexlv.paper_vehicle()
    v = replace(v, pitch_program=SHORT_PROGRAM, study=replace(v.study, zoom_window_s=None))
    return reduce(v, "double-compatible")


@pytest.fixture(scope="module")
def one_mode_plant(short_model):
    # rigid pitch and the first bending mode only (n_modes = 3 rigid + 1), with a non-default damping
    return pitch_plant(short_model, bending_damping=0.02, n_modes=4)


# ------------------------------------------------------------------ actuator
def test_actuator_accepts_and_refuses_what_its_fields_document():
    for ok in ({"bandwidth_rad_s": 0.5}, {"delay_s": 0.0}, {"pade_order": 1}):
        Actuator(**ok)  # a slow servo, no delay (the docstring's "0 for none"), a first-order Pade
    for bad, field in [({"damping": 0.0}, "damping"), ({"damping": -0.1}, "damping"),
                       ({"damping": np.nan}, "damping"), ({"delay_s": -0.01}, "delay"),
                       ({"delay_s": np.nan}, "delay"), ({"pade_order": 0}, "Pade order"),
                       ({"pade_order": 2.5}, "Pade order")]:
        with pytest.raises(FlexlvError, match=field):
            Actuator(**bad)


def test_actuator_is_the_second_order_servo_times_the_pade_delay():
    s = 1j * np.array([0.3, 20.0, 50.0, 140.0])
    w, z, T = 50.0, 0.6, 0.03
    servo = w * w / (s * s + 2 * z * w * s + w * w)  # the docstring's second order
    pade1 = (1 - s * T / 2) / (1 + s * T / 2)  # [1/1] and [2/2] Pade approximants of exp(-sT)
    pade2 = (1 - s * T / 2 + (s * T) ** 2 / 12) / (1 + s * T / 2 + (s * T) ** 2 / 12)
    for act, ref in [(Actuator(w, z, 0.0), servo), (Actuator(w, z, T, 1), servo * pade1),
                     (Actuator(w, z, T, 2), servo * pade2)]:
        assert np.allclose(act.transfer_function()(s), ref, rtol=3e-15, atol=0)  # observed 2.4e-16
        sys = act.system()
        assert np.allclose(np.ravel(sys(s)), ref, rtol=5e-14, atol=0)  # observed 6e-15 (state-space route)
        # the documented signals, and the name python-control addresses the block by in an interconnection
        assert (sys.input_labels, sys.output_labels, sys.name) == (["delta_cmd"], ["delta"], "actuator")


# ------------------------------------------------------------------ filters
def test_filter_section_accepts_and_refuses_what_it_documents():
    FilterSection("lowpass", 0.5)  # below 1 Hz
    FilterSection("notch", 3.0, zeta=4.9)
    FilterSection("lowpass", 3.0, depth_db=0.0)  # the depth is the notch's only
    shallow = FilterSection("notch", 3.0, depth_db=0.5)
    # the docstring's closed form: at freq_hz the notch passes zeta_z / zeta = 10^(-depth_db/20)
    assert abs(shallow.transfer_function()(2j * np.pi * 3.0)) == pytest.approx(10 ** (-0.5 / 20), rel=1e-14)  # observed 1e-16
    for bad, field in [({"freq_hz": 0.0}, "frequency"), ({"zeta": 0.0}, "damping"), ({"zeta": 5.0}, "damping"),
                       ({"zeta": 5.5}, "damping"), ({"depth_db": 0.0}, "notch depth")]:
        with pytest.raises(FlexlvError, match=field):
            FilterSection(**{"kind": "notch", "freq_hz": 3.0, **bad})


def test_default_bending_filter_is_the_documented_notch_and_lowpass(plant):
    notch, lowpass = default_bending_filter(plant)
    f1 = plant.modal.freq_rad[1] / (2 * np.pi)
    # the first bending mode is Table 1's mode 4 (its FEM column, printed to 10 digits)
    assert notch.freq_hz == pytest.approx(paper_table1().natural_freq["fem"][3], rel=4e-10)  # observed 3.9e-11
    assert (notch.kind, notch.freq_hz, notch.zeta, notch.depth_db) == ("notch", f1, 1.0, 30.0)
    assert (lowpass.kind, lowpass.freq_hz, lowpass.zeta) == ("lowpass", pytest.approx(0.3 * f1, rel=1e-15), 0.5)
    # 30 dB at the first bending frequency (docstring), from the section's response
    assert 20 * np.log10(abs(notch.transfer_function()(2j * np.pi * f1))) == pytest.approx(-30.0, abs=1e-12)  # observed 0
    deep, low = default_bending_filter(plant, notch_depth_db=40.0, lowpass_hz=2.5)
    assert 20 * np.log10(abs(deep.transfer_function()(2j * np.pi * f1))) == pytest.approx(-40.0, abs=1e-12)
    assert low.freq_hz == 2.5


# ------------------------------------------------------------------ design rule and controller
def section_response(f: FilterSection, s):
    """The FilterSection docstring's formulas, written out."""
    w = 2 * np.pi * f.freq_hz
    den = s * s + 2 * f.zeta * w * s + w * w
    if f.kind == "lowpass":
        return w * w / den
    return (s * s + 2 * f.zeta * 10 ** (-f.depth_db / 20) * w * s + w * w) / den


def test_design_rule_gains_and_the_controller_they_make(plant):
    wc, zeta = 3.0, 0.6
    servo = Actuator(bandwidth_rad_s=50.0, damping=0.6)
    ap = design_autopilot(plant, crossover_rad_s=wc, damping=zeta, actuator=servo)
    # the docstring's rule: Kp = wc^2, Kd = 2 zeta wc, gain -1/mu; the actuator given is the one used
    assert (ap.kp, ap.kd, ap.gain) == (pytest.approx(9.0), pytest.approx(3.6), pytest.approx(-1.0 / plant.mu))
    assert ap.actuator is servo and design_autopilot(plant).actuator == Actuator()
    # u = g (Kp (theta_cmd - theta_s) + Kd (q_cmd - q_s)), delta_cmd = F(s) u (the Autopilot docstring)
    s = 1j * np.array([0.5, 2 * np.pi * 1.9, 2 * np.pi * 6.3, 80.0])
    F = np.prod([section_response(f, s) for f in ap.filters], axis=0)
    K = ap.controller()
    H = K(s)
    per_input = np.array([ap.gain * c for c in (9.0, 3.6, -9.0, -3.6)])
    assert np.allclose(H[0], per_input[:, None] * F[None, :], rtol=2e-13, atol=0)  # observed 2.3e-14
    assert K.input_labels == ["theta_cmd", "q_cmd", "theta_s", "q_s"] and K.output_labels == ["delta_cmd"]
    # no filter: a pure gain row
    bare = design_autopilot(plant, crossover_rad_s=wc, damping=zeta, filters=()).controller()
    assert bare.nstates == 0 and np.allclose(bare.D, [per_input], rtol=1e-12)


def test_design_needs_pitch_authority_but_any_positive_mu(plant):
    with pytest.raises(FlexlvError, match="no pitch authority"):
        design_autopilot(replace(plant, mu=0.0))
    assert design_autopilot(replace(plant, mu=0.5)).gain == -2.0  # mu below 1 is a valid authority


def test_closed_loop_names_its_signals_blocks_and_states(plant):
    ap = design_autopilot(plant)
    cl = closed_loop(plant, ap)
    assert cl.input_labels == ["theta_cmd", "q_cmd", "delta_nl"]  # the docstring's signals
    assert cl.output_labels == ["theta_s", "q_s", "accel", "delta_act", "delta_cmd"]
    # the blocks' names address their states in the closed loop (python-control: "<block>_<state>"): the
    # vehicle's modal states keep the pitch plant's labels
    K = ap.controller()
    assert (cl.name, K.name) == ("closed_loop", "autopilot")
    assert all(lab.startswith("bending_filter_") for lab in K.state_labels)
    expected = ([f"vehicle_{x}" for x in plant.system().state_labels]
                + [f"actuator_{x}" for x in ap.actuator.system().state_labels]
                + [f"autopilot_{x}" for x in K.state_labels])
    assert sorted(cl.state_labels) == sorted(expected)


# ------------------------------------------------------------------ closed-loop flight
def program_commands(program: PitchProgram, T):
    """theta_cmd from the initial attitude (np.interp of the breakpoints) and its rate, by forward differences.

    On a grid holding every breakpoint the forward difference is the rate of the segment that starts at the
    sample, exact; the attitude is held before and after the program, so the rate there is 0.
    """
    th = np.deg2rad(np.interp(T, program.times_s, program.theta_deg))
    q = np.r_[np.diff(th) / np.diff(T), 0.0]
    return th - th[0], q


def test_closed_loop_flight_is_the_fixed_point_of_the_loop_on_the_programs_commands(short_model, one_mode_plant):
    p = one_mode_plant
    ap = design_autopilot(p)
    traj = ascent(np.linspace(0.0, 3.5, 36), vehicle=short_model.vehicle)  # beyond the program's end (3 s)
    r = closed_loop_flight(short_model, ap, p, traj, dt_s=DT, n_iter=4)
    assert r.time[-1] == 3.5 and np.allclose(np.diff(r.time), DT, rtol=1e-12, atol=0)
    assert len(r.iteration_changes) == 4
    theta_cmd, q_cmd = program_commands(SHORT_PROGRAM, r.time)
    assert np.allclose(r.theta_cmd, theta_cmd, rtol=0, atol=1e-15)
    # second route: the loop driven by these commands and by sin(delta) - delta of the returned delta; the
    # fixed-point residual is the last pass's change (observed 5e-9, 2e-12, 1e-15, 0: each ~delta^2 the last)
    nl = np.sin(r.delta) - r.delta
    again = control.forced_response(closed_loop(p, ap), r.time, np.vstack([theta_cmd, q_cmd, nl]))
    scale = np.abs(r.delta).max()
    assert scale > 1e-3  # a real gimbal motion (rad); observed 0.031
    assert np.abs(again.outputs["delta_act"] + nl - r.delta).max() < 1e-13 * scale  # observed 1.2e-14
    assert np.abs(again.outputs["theta_s"] - r.theta).max() < 1e-14 * np.abs(r.theta).max()  # observed 1.5e-15
    # the deflections: the flight response of delta, with the plant's bending damping
    ref = flight_response(short_model, delta=r.delta, time=r.time, damping=0.02,
                          outputs=short_model.vehicle.study_settings().flight_outputs)
    assert np.abs(ref.outputs).max() > 1e-4  # m; observed 1.7e-3
    assert np.allclose(r.deflections.outputs, ref.outputs, rtol=0, atol=1e-12 * np.abs(ref.outputs).max())  # observed 0


def test_closed_loop_flight_defaults_are_the_documented_ones(short_model, one_mode_plant):
    p = one_mode_plant
    ap = design_autopilot(p)
    r = closed_loop_flight(short_model, ap, p)  # default: the ascent of the model's vehicle, dt 2e-3, 3 passes
    traj = ascent(vehicle=short_model.vehicle)
    assert traj.t[-1] == 3.0
    ref = closed_loop_flight(short_model, ap, p, traj, dt_s=2e-3, n_iter=3)
    assert len(r.iteration_changes) == 3 and np.allclose(np.diff(r.time), 2e-3, rtol=1e-9, atol=0)
    assert np.array_equal(r.time, ref.time) and np.array_equal(r.delta, ref.delta)


def test_closed_loop_flight_refuses_a_filter_at_nyquist_and_too_few_passes(short_model, one_mode_plant):
    p = one_mode_plant
    traj = ascent(np.linspace(0.0, 0.5, 6), vehicle=short_model.vehicle)
    at_nyquist = design_autopilot(p, filters=(FilterSection("lowpass", 0.5 / DT),))  # 64 Hz exactly
    with pytest.raises(FlexlvError, match="Nyquist"):
        closed_loop_flight(short_model, at_nyquist, p, traj, dt_s=DT)
    for n in (1, 2.5):
        with pytest.raises(FlexlvError, match="n_iter"):
            closed_loop_flight(short_model, design_autopilot(p), p, traj, dt_s=DT, n_iter=n)
    # "at least 2" passes: 2 is allowed
    assert len(closed_loop_flight(short_model, design_autopilot(p), p, traj, dt_s=DT, n_iter=2).iteration_changes) == 2
