"""The point-mass ascent against closed forms and a second integration."""

import numpy as np
import pytest

import flexlv
from flexlv import FlexlvError, PitchProgram
from flexlv.trajectory import ascent as _ascent, pitch_angle

VEHICLE = flexlv.paper_vehicle()
M, F, G = VEHICLE.mass_kg, VEHICLE.thrust_N, VEHICLE.gravity_m_s2


def ascent(t=None, **kw):
    """The paper vehicle's ascent (ascent() itself needs a vehicle)."""
    return _ascent(t, vehicle=VEHICLE, **kw)


def closed_form(t_s: float) -> tuple[float, float, float, float]:
    """x, y, vx, vy at t of the paper's program, integrated exactly phase by phase.

    Vertical [0, 7] s and constant pitch [87, 160] s: polynomials; pitch-over [7, 87] s with
    theta = theta0 + w tau: x'' = a cos(theta0 + w tau), y'' = a sin(theta0 + w tau) - g integrate to
    sines and cosines.
    """
    a = F / M
    th0, th1 = np.pi / 2, np.deg2rad(30.0)
    w = (th1 - th0) / 80.0
    t1 = min(t_s, 7.0)
    x, y, vx, vy = 0.0, 0.5 * (a - G) * t1**2, 0.0, (a - G) * t1
    if t_s > 7.0:
        tau = min(t_s, 87.0) - 7.0
        th = th0 + w * tau
        x, y, vx, vy = (
            x + vx * tau + (a / w) * (-(np.cos(th) - np.cos(th0)) / w - np.sin(th0) * tau),
            y + vy * tau + (a / w) * (-(np.sin(th) - np.sin(th0)) / w + np.cos(th0) * tau) - 0.5 * G * tau**2,
            vx + (a / w) * (np.sin(th) - np.sin(th0)),
            vy - (a / w) * (np.cos(th) - np.cos(th0)) - G * tau)
    if t_s > 87.0:
        tau = t_s - 87.0
        ax, ay = a * np.cos(th1), a * np.sin(th1) - G
        x, y, vx, vy = x + vx * tau + 0.5 * ax * tau**2, y + vy * tau + 0.5 * ay * tau**2, vx + ax * tau, vy + ay * tau
    return x, y, vx, vy


def test_vertical_phase_is_the_closed_form():
    t = np.linspace(0, 7, 71)
    tr = ascent(t)
    a = F / M - G
    assert np.allclose(tr.y, 0.5 * a * t**2, rtol=1e-11, atol=1e-9)
    assert np.allclose(tr.vy, a * t, rtol=1e-11, atol=1e-12)
    assert np.all(tr.x == 0) and np.all(tr.vx == 0)
    assert np.all(tr.gamma == np.pi / 2)  # including t = 0, at rest
    assert np.abs(tr.delta).max() == 0.0


def test_theta_follows_the_program():
    tr = ascent(np.array([0.0, 3.0, 7.0, 47.0, 87.0, 120.0, 160.0]))
    assert np.allclose(np.degrees(tr.theta), [90, 90, 90, 60, 30, 30, 30], rtol=0, atol=1e-12)
    prog = PitchProgram((0.0, 10.0), (90.0, 80.0))
    assert np.degrees(pitch_angle(prog, np.array([5.0, 20.0]))) == pytest.approx([85.0, 80.0])


def test_constant_pitch_phase_is_the_closed_form():
    tr = ascent(np.r_[0.0, np.linspace(87.0, 160.0, 74)])
    k0 = 1  # t = 87 s
    tau = tr.t[k0:] - 87.0
    th = np.deg2rad(30.0)
    x = tr.x[k0] + tr.vx[k0] * tau + 0.5 * F / M * np.cos(th) * tau**2
    y = tr.y[k0] + tr.vy[k0] * tau + 0.5 * (F / M * np.sin(th) - G) * tau**2
    assert np.allclose(tr.x[k0:], x, rtol=1e-10)
    assert np.allclose(tr.y[k0:], y, rtol=1e-10)


def test_end_of_powered_flight_near_the_papers_numbers():
    tr = ascent()
    # the paper: about 160 km downrange and 130 km high (with its unprinted g); docs/design.md: ~140 km with g = 9.81
    assert 155e3 < tr.x[-1] < 165e3 and 135e3 < tr.y[-1] < 145e3


@pytest.mark.parametrize("t_s", [5.0, 7.0, 30.0, 87.0, 120.0, 160.0])
def test_whole_ascent_equals_the_closed_form(t_s):
    """Every phase integrates exactly: the closed form is an independent reference for x, y, vx, vy."""
    tr = ascent(np.array([0.0, t_s]))
    x, y, vx, vy = closed_form(t_s)
    got = np.array([tr.x[-1], tr.y[-1], tr.vx[-1], tr.vy[-1]])
    ref = np.array([x, y, vx, vy])
    assert np.abs(got - ref).max() <= 1e-13 * np.abs(ref).max()  # observed <= 2e-14 (DOP853, rtol 1e-12)


def test_closed_form_catches_a_one_second_shift_of_the_program():
    """The closed-form check is sharp: a pitch program shifted by 1 s moves x(160 s) by far more than its
    tolerance (the 155-165 km range check alone would not see it)."""
    shifted = PitchProgram((0.0, 8.0, 88.0, 160.0), (90.0, 90.0, 30.0, 30.0))
    tr = ascent(np.array([0.0, 160.0]), pitch_program=shifted)
    x, _, _, _ = closed_form(160.0)
    assert 155e3 < tr.x[-1] < 165e3  # passes the loose range
    assert abs(tr.x[-1] - x) > 1e6 * 1e-13 * x  # but not the closed form


def test_result_does_not_depend_on_the_tolerance():
    t = np.linspace(0, 160, 161)
    a, b = ascent(t, rtol=1e-12), ascent(t, rtol=1e-9)
    assert np.abs(a.x - b.x).max() < 1e-3 and np.abs(a.y - b.y).max() < 1e-3


def test_second_route_fixed_step_rk4():
    # an independent integrator: classical RK4 at 10 ms, steps aligned with the program's kinks
    a = F / M
    prog = PitchProgram()

    def rhs(t, s):
        th = pitch_angle(prog, t)
        return np.array([s[2], s[3], a * np.cos(th), a * np.sin(th) - G])

    h, s, t = 1e-2, np.zeros(4), 0.0
    for _ in range(16000):
        k1 = rhs(t, s); k2 = rhs(t + h / 2, s + h / 2 * k1); k3 = rhs(t + h / 2, s + h / 2 * k2); k4 = rhs(t + h, s + h * k3)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
    tr = ascent(np.array([0.0, 160.0]))
    assert s[0] == pytest.approx(tr.x[-1], rel=1e-7) and s[1] == pytest.approx(tr.y[-1], rel=1e-7)


def test_parameters_override_the_vehicle():
    tr = ascent(np.linspace(0, 7, 8), thrust_N=2 * F)
    assert tr.y[-1] == pytest.approx(0.5 * (2 * F / M - G) * 49, rel=1e-11)


@pytest.mark.parametrize("kwargs,match", [
    (dict(thrust_N=-1.0), "thrust_N must be positive"),
    (dict(mass_kg=0.0), "mass_kg must be positive"),
    (dict(thrust_N=1e6), "cannot lift"),
    (dict(t=np.array([0.0, 2.0, 1.0])), r"strictly increasing: t\[2\] = 1 s follows 2 s"),
    (dict(t=np.array([-1.0, 2.0])), "before lift-off"),
    (dict(speed=3.0), "unknown ascent parameter"),
])
def test_bad_ascent_input(kwargs, match):
    with pytest.raises(FlexlvError, match=match):
        ascent(**kwargs)


def test_ascent_needs_a_vehicle_or_every_parameter():
    with pytest.raises(FlexlvError, match="needs a vehicle, or every parameter; missing: gravity_m_s2"):
        _ascent(mass_kg=M, thrust_N=F, pitch_program=PitchProgram())
    tr = _ascent(np.array([0.0, 7.0]), mass_kg=M, thrust_N=F, gravity_m_s2=G, pitch_program=PitchProgram())
    assert tr.y[-1] == pytest.approx(0.5 * (F / M - G) * 49, rel=1e-12)


def test_pitch_program_breakpoints_must_increase():
    with pytest.raises(FlexlvError, match="strictly increasing"):
        PitchProgram((0.0, 10.0, 5.0), (90.0, 80.0, 70.0))
