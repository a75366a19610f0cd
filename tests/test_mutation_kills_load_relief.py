"""Mutation kills for flexlv.autopilot.load_relief (issue 16): the max-Q law against closed forms and hand-built loops.

References: the design rule's closed form (``kp = wc^2 + max(A6, 0)``, ``kd = 2 zeta wc``, the rigid closed loop
``s^2 + 2 zeta wc s + wc^2``), the bending filter's documented sections (notch and low-pass formulas of
:class:`FilterSection`, evaluated here by hand), and the closed loop and loop transfer evaluated here at a few
frequencies from the plant's, actuator's and controller's own frequency responses (algebra, not python-control's
interconnection).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexlv.autopilot import Actuator, FilterSection
from flexlv.autopilot import load_relief as lr
from flexlv.coefficient_plant import PitchCoefficients
from flexlv.errors import FlexlvError

MODE = {"freq_rad": 40.0, "damping": 0.01, "gimbal_force": 1e-3, "sensor_slope": 2e-4, "sensor_disp": 1e-3}
COEF = PitchCoefficients(A6=0.36, K1=2.0, a1=-0.008, a3=21.6, a4=-21.6, V=940.0, modes=[MODE])
W = np.array([0.3, 1.7, 9.0, 41.0])       # rad/s: below, near and above the crossover, at the mode


def _section(kind, f_hz, zeta, depth_db, s):
    w = 2 * np.pi * f_hz
    den = s * s + 2 * zeta * w * s + w * w
    if kind == "lowpass":
        return w * w / den
    zz = zeta * 10 ** (-depth_db / 20)
    return (s * s + 2 * zz * w * s + w * w) / den


def _law(ap, s):
    """K(s): the 1 x 3 row -(kp, kd, ka) / K1 times the product of the filter sections."""
    F = np.prod([_section(f.kind, f.freq_hz, f.zeta, f.depth_db, s) for f in ap.filters]) if ap.filters else 1.0
    return -np.array([ap.kp, ap.kd, ap.ka]) / ap.effectiveness * F


def _act(ap, s):
    return complex(ap.actuator.transfer_function()(s))


def _plant(plant, s):
    """Plant FRF (n_out, 2) at s."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C, plant.D))
    return C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D


def test_design_rule_is_the_closed_form_and_places_the_rigid_poles():
    ap = lr.unstable_plant_autopilot(COEF, crossover_rad_s=1.5, damping=0.7, ka=0.2)
    assert ap.kp == pytest.approx(1.5**2 + 0.36, rel=1e-15) and ap.kd == pytest.approx(2 * 0.7 * 1.5, rel=1e-15)
    assert ap.ka == 0.2 and isinstance(ap.ka, float) and ap.effectiveness == 2.0
    # rigid closed loop theta'' = A6 theta + K1 delta, delta = -(kp theta + kd theta') / K1
    poles = np.roots([1.0, ap.kd, ap.kp - COEF.A6])
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(np.roots([1.0, 2 * 0.7 * 1.5, 1.5**2])),
                               rtol=1e-12)
    f1 = 40.0 / (2 * np.pi)
    assert ap.filters == (FilterSection("notch", f1, zeta=1.0, depth_db=30.0),
                          FilterSection("lowpass", 0.3 * f1, zeta=0.5))
    assert ap.actuator == Actuator()
    # a stable airframe (A6 < 0) is not "helped": kp = wc^2
    stable = PitchCoefficients(A6=-0.5, K1=3.0, a1=0.0, a3=0.0, a4=0.0, V=900.0)
    ap2 = lr.unstable_plant_autopilot(stable, crossover_rad_s=2.0, damping=0.5, first_bending_hz=5.0,
                                      notch_depth_db=12.0, lowpass_ratio=0.4, actuator=Actuator(bandwidth_rad_s=50.0))
    assert ap2.kp == 4.0 and ap2.kd == 2.0 and ap2.effectiveness == 3.0
    assert ap2.filters == (FilterSection("notch", 5.0, zeta=1.0, depth_db=12.0),
                           FilterSection("lowpass", 2.0, zeta=0.5))
    assert ap2.actuator == Actuator(bandwidth_rad_s=50.0)
    # the given frequency overrides the plant's mode
    assert lr.unstable_plant_autopilot(COEF, first_bending_hz=3.0).filters[0].freq_hz == 3.0
    assert lr.unstable_plant_autopilot(stable).filters == ()


def test_design_rule_refuses_bad_numbers_naming_them():
    for name in ("crossover_rad_s", "damping"):
        for bad in (0.0, -1.0, np.nan, np.inf, True):
            with pytest.raises(FlexlvError, match=f"{name} must be > 0"):
                lr.unstable_plant_autopilot(COEF, **{name: bad})
    lr.unstable_plant_autopilot(COEF, crossover_rad_s=0.5, damping=0.5)   # below 1 is fine
    for k1 in (0.0, -2.0):
        c = PitchCoefficients(A6=0.36, K1=k1, a1=0.0, a3=0.0, a4=0.0, V=940.0)
        with pytest.raises(FlexlvError, match="no pitch authority"):
            lr.unstable_plant_autopilot(c)
    lr.unstable_plant_autopilot(PitchCoefficients(A6=0.36, K1=0.5, a1=0.0, a3=0.0, a4=0.0, V=940.0))


def test_autopilot_fields_are_validated():
    for name in ("kp", "kd", "ka", "effectiveness"):
        for bad in (np.nan, np.inf, -np.inf, True):
            kw = {"kp": 2.0, "kd": 1.0, "ka": 0.0, "effectiveness": 2.0}
            kw[name] = bad
            with pytest.raises(FlexlvError, match=f"ReliefAutopilot.{name} must be a finite number"):
                lr.ReliefAutopilot(**kw)
    for bad in (0.0, -1.0):
        with pytest.raises(FlexlvError, match=r"effectiveness \(K1\) must be > 0"):
            lr.ReliefAutopilot(kp=2.0, kd=1.0, ka=0.0, effectiveness=bad)
    lr.ReliefAutopilot(kp=-1.0, kd=-1.0, ka=-1.0, effectiveness=0.5)   # only K1's sign is a rule


def test_controller_filter_and_with_relief_are_the_documented_law():
    ap = lr.unstable_plant_autopilot(COEF, ka=0.1)
    other = ap.with_relief(3)
    assert other.ka == 3.0 and isinstance(other.ka, float)
    assert (other.kp, other.kd, other.effectiveness, other.filters, other.actuator) == \
        (ap.kp, ap.kd, ap.effectiveness, ap.filters, ap.actuator)
    for a in (ap, other, lr.ReliefAutopilot(kp=2.0, kd=1.0, ka=0.5, effectiveness=4.0)):
        K = a.controller()
        assert K.input_labels == ["theta", "q", "alpha"] and K.output_labels == ["delta_cmd"]
        F = a.filter_tf()
        for w in W:
            s = 1j * w
            np.testing.assert_allclose(np.asarray(K(s)).reshape(-1), _law(a, s), rtol=1e-9)   # observed ~1e-15
            want = np.prod([_section(f.kind, f.freq_hz, f.zeta, f.depth_db, s) for f in a.filters]) \
                if a.filters else 1.0
            assert complex(F(s)) == pytest.approx(complex(want), rel=1e-9)
        assert complex(F(0)) == pytest.approx(1.0, rel=1e-12)


def test_to_json_lists_every_field():
    ap = lr.unstable_plant_autopilot(COEF, ka=0.1)
    f1 = 40.0 / (2 * np.pi)
    assert ap.to_json() == {
        "kp": ap.kp, "kd": ap.kd, "ka": 0.1, "effectiveness": 2.0,
        "filters": [{"kind": "notch", "freq_hz": f1, "zeta": 1.0, "depth_db": 30.0},
                    {"kind": "lowpass", "freq_hz": 0.3 * f1, "zeta": 0.5, "depth_db": 20.0}],
        "actuator": {"bandwidth_rad_s": 70.0, "damping": 0.7, "delay_s": 0.02, "pade_order": 2}}


def test_actuator_rate_output_is_s_times_the_gimbal_angle():
    for act in (Actuator(), Actuator(bandwidth_rad_s=30.0, damping=0.5, delay_s=0.0)):
        sys = lr.actuator_with_rate(act)
        assert sys.input_labels == ["delta_cmd"] and sys.output_labels == ["delta", "delta_rate"]
        for w in W:
            s = 1j * w
            g = complex(act.transfer_function()(s))
            y = np.asarray(sys(s)).reshape(-1)
            assert y[0] == pytest.approx(g, rel=1e-9) and y[1] == pytest.approx(s * g, rel=1e-9)


def test_closed_loop_and_loop_transfer_by_hand():
    ap = lr.unstable_plant_autopilot(COEF, ka=0.2)
    plant = COEF.plant()
    labels = list(plant.output_labels)
    sel = [labels.index(n) for n in ("theta", "q", "alpha")]
    cl = lr.relief_closed_loop(plant, ap)
    assert cl.input_labels == ["alpha_w"] and cl.output_labels == labels + ["delta", "delta_rate"]
    assert cl.name == "maxq_closed_loop"
    cl2 = lr.relief_closed_loop(plant, ap, outputs=["alpha", "delta_cmd"])
    assert cl2.output_labels == ["alpha", "delta_cmd"]
    L = lr.relief_loop_transfer(plant, ap)
    assert L.ninputs == 1 and L.noutputs == 1
    for w in W:
        s = 1j * w
        P, A, K = _plant(plant, s), _act(ap, s), _law(ap, s)
        loop = A * (K @ P[sel, 0])                      # delta -> delta around the loop
        delta = A * (K @ P[sel, 1]) / (1 - loop)        # per unit alpha_w
        y = P[:, 0] * delta + P[:, 1]
        want = np.concatenate([y, [delta, s * delta]])
        got = np.asarray(cl(s)).reshape(-1)
        np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-12 * np.abs(want).max())   # observed ~1e-13
        assert complex(np.asarray(cl2(s)).reshape(-1)[1]) == pytest.approx(complex(K @ y[sel]), rel=1e-7)
        assert complex(np.asarray(L(s)).reshape(-1)[0]) == pytest.approx(complex(-loop), rel=1e-7)


def test_defaults_and_names_of_the_systems():
    # the documented defaults: wc = 1.5 rad/s, zeta = 0.7, no relief
    ap = lr.unstable_plant_autopilot(COEF)
    assert ap.kp == pytest.approx(1.5**2 + 0.36, rel=1e-15) and ap.kd == pytest.approx(2 * 0.7 * 1.5, rel=1e-15)
    assert ap.ka == 0.0
    # with_relief keeps a non-default actuator
    slow = lr.unstable_plant_autopilot(COEF, actuator=Actuator(bandwidth_rad_s=25.0, delay_s=0.0))
    assert slow.with_relief(0.3).actuator == Actuator(bandwidth_rad_s=25.0, delay_s=0.0)
    # names: the autopilot and its parts (its states are the bending filter's), the actuator with its rate
    K = ap.controller()
    assert K.name == "autopilot" and [s.name for s in K.syslist] == ["law", "bending_filter"]
    assert K.state_labels == [f"bending_filter_x[{i}]" for i in range(4)]
    assert lr.actuator_with_rate(Actuator()).name == "actuator"


def test_a_closed_loop_on_some_outputs_warns_about_nothing():
    import warnings

    ap = lr.unstable_plant_autopilot(COEF)
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # the unused plant outputs (z, zdot, delta_rate) are not a problem
        cl = lr.relief_closed_loop(COEF.plant(), ap, outputs=["alpha"])
    assert cl.output_labels == ["alpha"]
