"""Mutation kills for loop_margins (issue 16): closed-form loops, documented grid and refinement rules, FRD counts.

References written here, independent of the module: closed-form crossovers of k / (s (s + a) (s + b)),
k / (s (s + 1)^3), k / s and a first-order lead; closed-loop poles (np.roots of den + g num) for every gain
margin and every Nyquist count; the documented grid (docstring of ``loop_margins``) built in the test; the
documented refinement rule checked on the returned response.
"""

import json
import warnings

import control
import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from flexlv.autopilot import StabilityMargins, loop_margins

S = control.tf("s")


def _roots_cl(L, gain=1.0):
    num, den = np.asarray(L.num[0][0], float), np.asarray(L.den[0][0], float)
    n = max(num.size, den.size)
    return np.roots(np.pad(den, (n - den.size, 0)) + gain * np.pad(num, (n - num.size, 0)))


def _n_rhp(L):
    return int(np.sum(_roots_cl(L).real > 1e-9))


def _check_gain_margins_on_axis(L, m, rel=1e-8):
    """Each gain margin scales L so that a closed-loop pole sits at j omega (omega > 0) or at 0."""
    for w, g in m.gain_margins:
        r = _roots_cl(L, 10 ** (g / 20))
        assert np.min(np.abs(r - 1j * w)) < rel * max(w, 1.0), (w, g)


def _third_order(c, a):
    """k / (s (s + a) (s + 2a)) with k = c a^3: phase crossover a sqrt 2, GM 20 log10(6 / c)."""
    return c * a**3 / (S * (S + a) * (S + 2 * a))


@pytest.mark.parametrize("a", [1e-8, 1e-3, 1.0, 1e3])
def test_third_order_loop_closed_form_at_every_frequency_scale(a):
    # (a = 1e-8: every root below 1e-7 rad/s, so the axis tolerance must be relative; tf only, control.ss of this
    # transfer function is itself inaccurate)
    for c, form in ((3.0, "tf"), (3.0, "ss"), (9.0, "tf")) if a > 1e-8 else ((3.0, "tf"), (9.0, "tf")):
        L = _third_order(c, a)
        m = loop_margins(L if form == "tf" else control.ss(L))
        (wp, gm), = m.gain_margins
        assert wp == pytest.approx(a * np.sqrt(2), rel=1e-10)  # observed 1e-15
        assert gm == pytest.approx(20 * np.log10(6 / c), abs=1e-9)
        # gain crossover: x (x + 1) (x + 4) = c^2 with x = (w / a)^2
        x = next(r.real for r in np.roots([1, 5, 4, -c * c]) if abs(r.imag) < 1e-12 and r.real > 0)
        wc = a * np.sqrt(x)
        pm = 90 - np.degrees(np.arctan(wc / a) + np.arctan(wc / (2 * a)))
        (w1, p1), = m.phase_margins
        assert w1 == pytest.approx(wc, rel=1e-10) and p1 == pytest.approx(pm, abs=1e-8)
        assert m.delay_margin_s == pytest.approx(np.radians(pm % 360) / wc, rel=1e-9)
        Z = _n_rhp(L)
        assert (Z, m.encirclements, m.closed_loop_stable) == ((0, 0, True) if c < 6 else (2, -2, False))
        w = m.frequency_response[0]
        # documented grid: 1/100 of the smallest to 100 x the largest non-zero root magnitude
        assert w[0] == pytest.approx(a / 100, rel=1e-12) and w[-1] == pytest.approx(200 * a, rel=1e-12)


def test_triple_lag_with_an_integrator_in_block_form():
    # the ss realisation of (s + 1)^-3 is one defective 3 x 3 block (the `big` path), next to a 1 x 1 block at 0
    k = 0.5
    L = k / (S * (S + 1) ** 3)
    for sys in (control.ss(L), L):
        m = loop_margins(sys)
        (wp, gm), = m.gain_margins
        assert wp == pytest.approx(1 / np.sqrt(3), rel=1e-9)  # 3 atan w = 90 deg
        assert gm == pytest.approx(20 * np.log10(8 / (9 * k)), abs=1e-8)
        x = next(r.real for r in np.roots([1, 3, 3, 1, -k * k]) if abs(r.imag) < 1e-9 and r.real > 0)
        (wc, pm), = m.phase_margins
        assert wc == pytest.approx(np.sqrt(x), rel=1e-9)
        assert pm == pytest.approx(90 - 3 * np.degrees(np.arctan(np.sqrt(x))), abs=1e-7)
        assert m.encirclements == 0 and m.closed_loop_stable
    w, H = m.frequency_response
    ref = k / (1j * w * (1j * w + 1) ** 3)
    m_ss = loop_margins(control.ss(L))
    w2, H2 = m_ss.frequency_response
    assert np.allclose(H2, k / (1j * w2 * (1j * w2 + 1) ** 3), rtol=1e-9, atol=0)  # observed ~1e-14
    assert np.allclose(H, ref, rtol=1e-12, atol=0)
    # a lone 3 x 3 block
    m3 = loop_margins(control.ss(8.0 / (S + 1) ** 3 * 0.5))
    (wp, gm), = m3.gain_margins
    assert wp == pytest.approx(np.sqrt(3), rel=1e-9) and gm == pytest.approx(20 * np.log10(2.0), abs=1e-8)


def test_lead_with_feedthrough_and_first_order_state_spaces():
    # L = 0.5 + 3 / (s + 1): |L| = 1 at w^2 = 15; D = 0.5 in the state space
    L = (0.5 * S + 3.5) / (S + 1)
    w0 = np.sqrt(15.0)
    pm = 180 + np.degrees(np.arctan(0.5 * w0 / 3.5) - np.arctan(w0))
    for sys in (L, control.ss(L)):
        m = loop_margins(sys)
        (wc, p), = m.phase_margins
        assert wc == pytest.approx(w0, rel=1e-10) and p == pytest.approx(pm, abs=1e-8)
        assert m.gain_margins == () and m.closed_loop_stable
    # one state: 20 / (s + 10), |L| = 1 at sqrt(300), PM = 120 deg
    for sys in (20 / (S + 10), control.ss(20 / (S + 10))):
        m = loop_margins(sys)
        (wc, p), = m.phase_margins
        assert wc == pytest.approx(np.sqrt(300), rel=1e-10) and p == pytest.approx(120.0, abs=1e-8)
        assert m.delay_margin_s == pytest.approx(np.radians(120.0) / np.sqrt(300), rel=1e-10)
        w = m.frequency_response[0]
        assert w[0] == pytest.approx(0.1, rel=1e-12) and w[-1] == pytest.approx(1000.0, rel=1e-12)
    # no state at all: a static gain
    for sys in (control.ss([], [], [], [[0.5]]), control.tf([0.5], [1.0])):
        m = loop_margins(sys)
        assert m.gain_margins == m.phase_margins == () and m.closed_loop_stable
        assert m.min_return_difference[1] == pytest.approx(1.5, rel=1e-14)


def test_crossings_exactly_on_grid_points():
    # 10 / (s (s + 1) (s + 4)): L(2j) = -1/2 exactly (Horner on 2j is exact), GM = 20 log10 2
    L = 10 / (S * (S + 1) * (S + 4))
    m = loop_margins(L, omega=np.r_[np.logspace(-1, 1, 41), 2.0])
    assert m.gain_margins == ((2.0, pytest.approx(20 * np.log10(2.0), abs=1e-12)),)
    # a crossing in the last interval of a two-point grid (nothing to refine)
    m = loop_margins(L, omega=[1.9, 2.1])
    assert m.gain_margins == ((pytest.approx(2.0, rel=1e-13), pytest.approx(20 * np.log10(2.0), abs=1e-10)),)
    # 2 / s: |L(2j)| = 1 exactly on the grid; PM 90 deg, delay margin (pi / 2) / 2
    for om in ([1.0, 2.0, 4.0], [1.9, 2.1], [1.5, 2.0]):
        m = loop_margins(2 / S, omega=om)
        assert m.phase_margins == ((pytest.approx(2.0, rel=1e-13), pytest.approx(90.0, abs=1e-10)),)
        assert m.delay_margin_s == pytest.approx(np.pi / 4, rel=1e-12)


def _undamped(K, sign, wm=30.0):
    return K * (1.0 + 1.4 * S) / (S / 25 + 1) ** 2 * (1 / S**2 - sign * 0.02 / (S**2 + wm * wm))


def test_gain_margins_of_loops_with_an_undamped_mode_put_closed_loop_poles_on_the_axis():
    # (the state space of the sign -1 loop is left out: it lists a spurious -207 dB crossing at the pole, see
    # /work/notes/mut-loop_margins.md)
    # (wm = 5: the crossing at 24 rad/s lies above the undamped pole)
    for K, sign, wm, forms in ((1.0, 1.0, 30.0, "tf ss"), (40.0, 1.0, 30.0, "tf ss"), (1.0, -1.0, 30.0, "tf"),
                               (1.0, -1.0, 5.0, "tf"), (1.0, 1.0, 5.0, "tf")):
        L = _undamped(K, sign, wm)
        for sys in [L if f == "tf" else control.ss(L) for f in forms.split()]:
            m = loop_margins(sys)
            assert all(abs(w - wm) > 1e-6 for w, _ in m.gain_margins)  # the pole itself is no crossing
            _check_gain_margins_on_axis(L, m, rel=1e-6)
            # brute force: phase crossovers of the dense response, away from the pole
            w = np.r_[np.logspace(-2, 3, 40_001)]
            w = w[np.abs(w - wm) > 1e-3]
            H = control.frequency_response(L, w).complex.ravel()
            k = np.flatnonzero((np.sign(H.imag[:-1]) != np.sign(H.imag[1:])) & (H.real[:-1] < -1e-5)
                               & (H.real[1:] < -1e-5))
            assert len(m.gain_margins) == k.size


def test_gain_margins_above_100_db_are_not_listed():
    # docstring: crossings where abs(L) < 1e-5 are not listed; k / (s (s + 1) (s + 2)) has GM 20 log10(6 / k)
    for gm, listed in ((100.1, False), (99.9, True)):
        m = loop_margins(6 * 10 ** (-gm / 20) / (S * (S + 1) * (S + 2)), omega=[1.0, 1.4, 1.43, 2.0])
        assert m.gain_margins == (((np.sqrt(2), pytest.approx(gm, abs=1e-9)),) if listed else ())


def _cluster(r, n_cluster):
    half = max(abs(r.real), 1e-9 * abs(r))
    far = np.logspace(1, 2.5, n_cluster // 4)
    return r.imag + half * np.concatenate([np.linspace(-10, 10, n_cluster), far, -far])


@pytest.mark.parametrize("n_base,n_cluster", [(4, 81), (2000, 41), (None, None)])
def test_grid_is_the_documented_one(n_base, n_cluster):
    # |L| < 1e-5 everywhere: nothing is refined, so the kept grid is exactly the documented automatic grid
    num = 1e-7 * (S**2 + 2 * 0.02 * 3 * S + 9) * (S**2 + 25)
    den = ((S**2 + 2 * 0.01 * 20 * S + 400) * (S + 1) * (S**2 + 2 * 0.4 * 0.5 * S + 0.25) * (S + 300)
           * (S**2 + 2 * 0.05 * 0.7 * S + 0.49))
    L = num / den
    if n_base is None:  # the defaults of the signature
        m, n_base, n_cluster = loop_margins(L), 2000, 81
    else:
        m = loop_margins(L, n_base=n_base, n_cluster=n_cluster)
    w = m.frequency_response[0]
    r = np.r_[np.roots(np.asarray(L.num[0][0])), np.roots(np.asarray(L.den[0][0]))]
    wn = np.abs(r)
    lo, hi = wn.min() / 100, wn.max() * 100
    parts = [np.logspace(np.log10(lo), np.log10(hi), max(n_base, int(200 * np.log10(hi / lo))))]
    light = [x for x in r if x.imag > 0 and -x.real < 0.3 * abs(x)]
    # 3 rad/s zero, 5 rad/s undamped zero, 20 and 0.7 rad/s poles (not the zeta 0.4 one at 0.5 rad/s)
    assert len(light) == 4
    parts += [_cluster(x, n_cluster) for x in light]
    ref = np.unique(np.concatenate(parts))
    ref = ref[ref > 0]
    assert w.size == ref.size
    assert np.allclose(w, ref, rtol=1e-12, atol=0)
    assert m.gain_margins == m.phase_margins == () and m.closed_loop_stable


def test_grid_starts_at_the_smallest_non_zero_root():
    # control.ss splits the double pole at 0 into ~1e-8; it must not set the grid's lower end
    L = control.ss(3.0 * (1 + S / 10) / S**2 / (1 + S / 100))
    w = loop_margins(L).frequency_response[0]
    assert w[0] == pytest.approx(0.1, rel=1e-6) and w[-1] == pytest.approx(1e4, rel=1e-6)


def test_refinement_rule_holds_on_the_returned_response():
    # docstring: points are inserted wherever arg L moves by > 10 deg or abs(L) by > 0.25 (2.2 dB) between neighbours
    K = 6.0
    P = 1 / (S**2 - 4.0) + 0.05 * 4.0 / (S**2 + 2 * 0.005 * 60.0 * S + 3600.0)
    L = K * (S**2 + 6.0 * S + 4.0) / S / (S / 40 + 1) ** 2 * P
    ref = loop_margins(L)
    for om in (np.logspace(-2, 3, 12), np.logspace(-2, 3, 37)):
        m = loop_margins(L, omega=om)
        w, H = m.frequency_response
        assert np.all(np.diff(w) > 0) and np.all(np.isin(om, w))
        big = np.maximum(np.abs(H[1:]), np.abs(H[:-1])) > 1e-5
        d_ang = np.degrees(np.abs(np.angle(H[1:] / H[:-1])))
        d_mag = np.abs(np.diff(np.log(np.abs(H))))
        assert np.all(d_ang[big] <= 10.0) and np.all(d_mag[big] <= 0.25)
        assert np.allclose(np.array(m.gain_margins), np.array(ref.gain_margins), rtol=0, atol=1e-8)
        assert np.allclose(np.array(m.phase_margins), np.array(ref.phase_margins), rtol=0, atol=1e-8)
        assert m.encirclements == ref.encirclements
    # a two-point grid whose first split leaves pieces of 8.6 to 12.4 deg (one of them 10.5 deg): -4 atan(omega)
    w, H = loop_margins(0.5 / (S + 1) ** 4, omega=[0.3, 0.5733]).frequency_response
    assert np.degrees(np.abs(np.angle(H[1:] / H[:-1]))).max() <= 10.0
    # band-pass s / (s + 1)^5 on [1e-7, 1, 100]: |L| < 1e-5 at both ends, the last interval starts above it
    m = loop_margins(S / (S + 1) ** 5, omega=[1e-7, 1.0, 100.0])
    wx = np.tan(np.radians(54.0))  # 90 - 5 atan(w) = -180 deg; L(0) = 0 is no phase crossover
    assert m.gain_margins == ((pytest.approx(wx, rel=1e-12), pytest.approx(-20 * np.log10(wx / (1 + wx**2) ** 2.5),
                                                                           abs=1e-9)),)
    w, H = m.frequency_response
    big = np.maximum(np.abs(H[1:]), np.abs(H[:-1])) > 1e-5
    assert abs(H[0]) < 1e-5 and abs(H[-1]) < 1e-5 and np.all(np.degrees(np.abs(np.angle(H[1:] / H[:-1])))[big] <= 10)
    # a dense user grid (20 000 points) and a mode of zeta 1e-4 between two of them: several passes, one spot
    L = K * (S**2 + 6.0 * S + 4.0) / S / (S / 40 + 1) ** 2 * (1 / (S**2 - 4.0) + 0.2 / (S**2 + 0.012 * S + 3600.0))
    w, H = loop_margins(L, omega=np.logspace(-2, 3, 20_000)).frequency_response
    big = np.maximum(np.abs(H[1:]), np.abs(H[:-1])) > 1e-5
    assert np.degrees(np.abs(np.angle(H[1:] / H[:-1])))[big].max() <= 10.0  # observed 9.45
    assert np.abs(np.diff(np.log(np.abs(H))))[big].max() <= 0.25  # observed 0.244


# FRD counts: the grid starts below all dynamics and ends where |L| << 1 (documented assumptions)
_FRD_LOOPS = [
    3.0 / (S * (S + 1) * (S + 2)),  # type 1, stable
    9.0 / (S * (S + 1) * (S + 2)),  # type 1, Z = 2
    0.3 / (S**2 * (S + 1)),  # type 2 with a lag: Z = 2 for every gain
    2.0 * (1 + 1.4 * S) / (S / 25 + 1) ** 2 / S**2,  # type 2 with a lead: stable
    30.0 / ((S + 1) * (S + 2) * (S + 3)),  # type 0, |L(0)| = 5, stable
    80.0 / ((S + 1) * (S + 2) * (S + 3)),  # type 0, Z = 2
    3.0 / ((S + 1) * (S + 2) * (S + 3)),  # type 0, |L(0)| = 0.5
    40.0 * (S + 0.01) / ((S + 0.02) * (S + 1) * (S + 2)),  # phase lead at the low end, |L(0)| = 10
    4.0 * (S + 0.5) ** 2 / S**3 / (S / 30 + 1) ** 2,  # type 3, conditionally stable
]


def test_frd_counts_match_the_closed_loop_poles():
    w = np.logspace(-4, 4, 4000)
    for L in _FRD_LOOPS:
        Z = _n_rhp(L)
        m = loop_margins(control.frd(L, w))
        assert m.encirclements == -Z, (L, Z, m.encirclements)
        assert m.closed_loop_stable is (Z == 0)
        m_lti = loop_margins(L)
        assert m_lti.encirclements == -Z


def test_json_table_and_plot_contracts():
    import matplotlib.pyplot as plt
    L = 9.0 / (S * (S + 1) * (S + 2))  # unstable closed loop
    m = loop_margins(L)
    d = m.to_json()
    assert d["delay_margin_s"] == m.delay_margin_s and isinstance(d["delay_margin_s"], float)
    assert d["min_return_difference"] == list(m.min_return_difference)
    for v, s in ((float("inf"), "inf"), (float("nan"), "nan")):
        d = StabilityMargins((), (), v, (1.0, 1.0), 0, 0, True).to_json()
        assert d["delay_margin_s"] == s and json.dumps(d, allow_nan=False)
    lines = m.table().splitlines()
    assert lines[0] == "phase crossovers (gain margins):"
    (wp, gm), = m.gain_margins
    (wc, pm), = m.phase_margins
    assert lines[1].split() == [f"{wp:.6g}", "rad/s", f"{wp / (2 * np.pi):.5g}", "Hz", "GM", f"{gm:+.3f}", "dB"]
    assert lines[2] == "gain crossovers (phase margins):"
    assert lines[3].split() == [f"{wc:.6g}", "rad/s", f"{wc / (2 * np.pi):.5g}", "Hz", "PM", f"{pm:+.3f}", "deg"]
    assert lines[4] == f"delay margin: {m.delay_margin_s * 1e3:.4g} ms" and len(lines) == 7
    assert lines[-1].endswith("-> closed loop UNSTABLE")
    t = StabilityMargins((), (), float("inf"), (1.0, 1.0), 0, 0, True).table().splitlines()
    assert t[:4] == ["phase crossovers (gain margins):", "  none", "gain crossovers (phase margins):", "  none"]
    fig, ax = plt.subplots()
    h = m.plot(ax=ax)
    assert h.figure is fig and h.axes[0] is ax
    assert ax.get_title().startswith("Nyquist: -2 ccw") and ax.get_title().endswith("closed loop UNSTABLE")
    x, y = h.lines["gain_crossovers"][0].get_data()
    assert np.allclose(np.hypot(x, y), 1.0, atol=1e-9)
    m.plot(ax=ax, kind="nichols", title="my title")
    assert ax.get_title() == "my title"
    plt.close("all")


def test_block_form_falls_back_to_bdschur_on_an_ill_conditioned_transformation(monkeypatch):
    # fault injection: an mb03rd whose transformation has condition 1e8 must be replaced (docstring of _block_schur)
    import slycot
    real, calls = slycot.mb03rd, []

    def ill(n, A, X, pmax=1.0):  # faulty on the first call only (control.bdschur calls mb03rd too)
        Am, T, sizes, w = real(n, A, X, pmax=pmax)
        calls.append(n)
        return (Am, T @ np.diag(np.logspace(0, 8, n)), sizes, w) if len(calls) == 1 else (Am, T, sizes, w)

    monkeypatch.setattr(slycot, "mb03rd", ill)
    m = loop_margins(control.ss(_third_order(3.0, 1.0)))
    (wp, gm), = m.gain_margins
    assert wp == pytest.approx(np.sqrt(2), rel=1e-10) and gm == pytest.approx(20 * np.log10(2.0), abs=1e-9)
    assert len(calls) > 1  # the fallback ran


def test_min_return_difference_at_the_grid_ends_and_inside():
    # |1 + L| of -0.5 / (s + 1) is smallest at omega -> 0 (the grid's first point); L(0) = -0.5 is a phase
    # crossover at 0 with GM 20 log10 2; 20 / (s + 10): smallest at the last point
    m = loop_margins(-0.5 / (S + 1))
    w, H = m.frequency_response
    assert m.min_return_difference == (w[0], pytest.approx(abs(1 + H[0]), rel=1e-15))
    assert m.gain_margins == ((0.0, pytest.approx(20 * np.log10(2.0), abs=1e-12)),) and m.closed_loop_stable
    m = loop_margins(20 / (S + 10))
    w, H = m.frequency_response
    assert m.min_return_difference == (w[-1], pytest.approx(abs(1 + H[-1]), rel=1e-15))
    # 9 / (s (s + 1) (s + 2)): |1 + L|^2 = P(x) / Q(x) with x = omega^2; the minimum is a root of P'Q - PQ'
    k = 9.0
    P, Q = np.array([1, 5, 4 - 6 * k, k * k]), np.array([1, 5, 4, 0])
    xs = [r.real for r in np.roots(np.polysub(np.polymul(np.polyder(P), Q), np.polymul(P, np.polyder(Q))))
          if abs(r.imag) < 1e-9 and r.real > 0]
    x = min(xs, key=lambda x: np.polyval(P, x) / np.polyval(Q, x))
    for sys in (_third_order(k, 1.0), control.ss(_third_order(k, 1.0))):
        w, r = loop_margins(sys).min_return_difference
        assert w == pytest.approx(np.sqrt(x), rel=1e-8)  # observed 9.4e-10 (the minimum is flat)
        assert r == pytest.approx(np.sqrt(np.polyval(P, x) / np.polyval(Q, x)), rel=1e-13)  # observed 4.6e-15


def test_count_with_a_closed_loop_pole_next_to_an_undamped_open_loop_pole():
    # coupling 1e-4: the closed-loop pole is 2.9e-5 from the open-loop pole at 30j, the nearest other root
    # (the zero) 1.5e-3 away: the indentation (1e-6 of that) must stay inside
    for sign in (1.0, -1.0):
        L = (1.0 + 1.4 * S) / (S / 25 + 1) ** 2 * (1 / S**2 - sign * 1e-4 / (S**2 + 900.0))
        Z = _n_rhp(L)
        assert Z == (0 if sign > 0 else 2)
        for sys in (L, control.ss(L)):
            m = loop_margins(sys)
            assert m.encirclements == -Z and m.closed_loop_stable is (Z == 0)


def test_count_when_the_gain_is_within_1e6_of_each_margin():
    # the conditionally stable loop at each of its 4 margins, times 1 +- 1e-6: closed-loop poles ~1e-7 off the
    # axis, Z = 0, 2 or 4; arg(1 + L) then turns fast near -1 and the contour must be refined to follow it
    P = 1 / (S**2 - 4.0) + 0.2 / (S**2 + 0.6 * S + 3600.0)
    L0 = (S**2 + 6.0 * S + 4.0) / S / (S / 40 + 1) ** 2 * P
    m = loop_margins(6 * L0)
    assert len(m.gain_margins) == 4
    for i, (w, g) in enumerate(m.gain_margins):
        for d in (1e-6, -1e-6):
            L = 6 * L0 * 10 ** (g / 20) * (1 + d)
            Z = _n_rhp(L)
            for sys in (L, control.ss(L)) if i == 0 else (L,):
                mm = loop_margins(sys)
                assert mm.open_loop_unstable_poles - mm.encirclements == Z and mm.closed_loop_stable is (Z == 0)


def test_count_of_biproper_loops():
    # L(inf) = D: the large arc sees 1 + D (for D = -2 the point -1 itself); closed-loop poles from np.roots
    for L in (-2 * (S + 1) / (S + 3), -0.5 * (S + 1) / (S + 3), (S - 3) / (S + 1), 3 * (S - 1) / (S + 2)):
        Z = _n_rhp(L)
        for sys in (L, control.ss(L)):
            m = loop_margins(sys)
            assert m.open_loop_unstable_poles - m.encirclements == Z and m.closed_loop_stable is (Z == 0)


def test_documented_input_rules():
    from flexlv import FlexlvError
    L = 3.0 / (S * (S + 1) * (S + 2))
    for kw, field in (({"n_base": 3}, "n_base"), ({"n_cluster": 3}, "n_cluster"), ({"n_base": 2000.0}, "n_base")):
        with pytest.raises(FlexlvError, match=f"loop_margins: {field} must be an integer >= 4"):
            loop_margins(L, **kw)
    assert loop_margins(L, n_base=4, n_cluster=4).gain_margins[0][0] == pytest.approx(np.sqrt(2), rel=1e-10)
    for om in ([1.0], [0.0, 1.0, 2.0], [np.nan, 1.0, 2.0], [1.0, np.inf]):
        with pytest.raises(FlexlvError, match="omega must hold at least 2 finite positive"):
            loop_margins(L, omega=om)
    # FRD: at least 8 positive frequencies with finite values
    w = np.logspace(-1, 1, 8)
    assert loop_margins(control.frd(L, w)).encirclements == 0
    for ww, H in ((np.r_[0.0, w[1:]], L(1j * w)), (w, np.r_[L(1j * w[:-1]), np.inf]), (w[:7], L(1j * w[:7]))):
        with pytest.raises(FlexlvError, match="at least 8 positive frequencies with finite values"):
            loop_margins(control.frd(H, ww))
    # a timebase left unspecified (dt = None) is not a discrete-time loop
    m = loop_margins(control.tf([20.0], [1.0, 10.0], None))
    assert m.phase_margins[0][1] == pytest.approx(120.0, abs=1e-8)


def test_count_with_two_undamped_modes():
    # two undamped pairs (30 and 60 rad/s) on the double integrator: three indentations on the upper axis
    for sign in (1.0, -1.0):
        L = (1.0 + 1.4 * S) / (S / 25 + 1) ** 2 * (1 / S**2 - sign * 0.02 / (S**2 + 900.0) - 0.01 / (S**2 + 3600.0))
        Z = _n_rhp(L)
        m = loop_margins(L)
        assert m.encirclements == -Z and m.closed_loop_stable is (Z == 0)


def test_phase_crossover_at_zero_frequency_reads_L_at_zero():
    # (s - 0.5) / (s + 3): L(0) = -1/6 (a crossover at omega = 0, GM 20 log10 6) although L(1) = +1/8;
    # at gain 6 the closed loop 7 s has its pole at s = 0
    m = loop_margins((S - 0.5) / (S + 3))
    assert m.gain_margins == ((0.0, pytest.approx(20 * np.log10(6.0), abs=1e-12)),) and m.closed_loop_stable


def test_no_gain_margin_within_round_off_of_an_undamped_pole():
    # found by the mutation triage: the state-space form listed (30.00000000000028 rad/s, -206.8 dB) next to the
    # undamped pole at 30 rad/s, where |L| is infinite; the tf form did not.  Both forms must give the same list,
    # and the crossover's gain margin is -20 log10 |L(j w)| with w a root of Im L = 0 (checked here).
    L = (1 + 1.4 * S) / (S / 25 + 1) ** 2 * (1 / S**2 + 0.02 / (S**2 + 900))
    tf_gm, ss_gm = loop_margins(L).gain_margins, loop_margins(control.ss(L)).gain_margins
    assert len(tf_gm) == len(ss_gm) == 1
    (w, g), = ss_gm
    assert w == pytest.approx(tf_gm[0][0], rel=1e-9) and g == pytest.approx(tf_gm[0][1], abs=1e-9)
    Lw = complex(L(1j * w))
    assert abs(Lw.imag) <= 1e-9 * abs(Lw) and Lw.real < 0 and g == pytest.approx(-20 * np.log10(abs(Lw)), abs=1e-9)


def test_a_loop_real_and_negative_everywhere_has_one_phase_crossover():
    # found by the mutation triage: L = -2 listed every one of the grid's 2000 samples as a phase crossover.
    # Closed form: one crossover (at omega = 0), GM = -20 log10 2; 1 + L = -1 has no zero, so the loop is stable.
    m = loop_margins(control.tf(-2, 1))
    assert m.gain_margins == ((0.0, pytest.approx(-20 * np.log10(2.0), abs=1e-12)),) and m.closed_loop_stable
    # -2/(s + 1): the same single crossover at 0, and the closed loop (s - 1) is unstable
    m = loop_margins(control.tf(-2, [1, 1]))
    assert m.gain_margins == ((0.0, pytest.approx(-20 * np.log10(2.0), abs=1e-12)),) and not m.closed_loop_stable


def _notch_pair(a, b=None):
    """3 a^3 / (s (s + a) (s + 2a)) (s^2 + 1.01 b^2) / (s^2 + b^2): an undamped pole at b (default a).

    The second factor is real on the imaginary axis, (1.01 b^2 - w^2) / (b^2 - w^2), so the phase crossover of the
    third-order part stays at a sqrt 2 and its GM is 20 log10(6 / 3) - 20 log10 of that factor there.
    """
    b = a if b is None else b
    return 3 * a**3 / (S * (S + a) * (S + 2 * a)) * (S**2 + 1.01 * b * b) / (S**2 + b * b)


def _notch_pair_gm(a, b=None):
    b = a if b is None else b
    return 20 * np.log10(2.0) - 20 * np.log10((1.01 * b * b - 2 * a * a) / (b * b - 2 * a * a))


def test_phase_crossover_in_the_first_interval_of_a_grid_with_an_undamped_pole():
    # after the fix (docs/mutation/loop_margins.md): the straddle test of interval k looks at [w_k, w_k+1] only;
    # the crossover at sqrt 2 lies in the user grid's first interval [1.40, 1.43], the undamped pole (10 rad/s)
    # inside the grid but far above that interval
    L = _notch_pair(1.0, 10.0)
    m = loop_margins(L, omega=[1.40, 1.43, 3.0, 9.0, 11.0, 100.0])
    assert m.gain_margins[0] == (pytest.approx(np.sqrt(2), rel=1e-12),
                                 pytest.approx(_notch_pair_gm(1.0, 10.0), abs=1e-9))
    _check_gain_margins_on_axis(L, m)


@pytest.mark.parametrize("a", [1e-2, 10.0])
def test_user_grid_keeps_every_sample_off_an_undamped_pole(a):
    # docstring: omega replaces the automatic grid (still refined); only a sample where L is infinite (within
    # round-off, 1e-9 relative, of the undamped pole at a) is dropped.  A sample exactly at a is dropped (L(j a)
    # is inf or round-off-large in the tf form: s^2 + a^2 = 0 there; observed inf for a = 10, 7e13 for a = 0.01),
    # one 1e-6 (relative) away is kept, at both frequency scales.
    L = _notch_pair(a)
    om = a * np.array([0.1, 0.5, 1.0 - 1e-6, 1.0, 1.0 + 1e-6, 1.3, 3.0, 30.0])
    with warnings.catch_warnings():  # 0 / 0 and 1 / 0 in python-control's polynomial ratio
        warnings.simplefilter("ignore", RuntimeWarning)
        assert abs(complex(L(1j * a))) > 1e12  # the tf itself is infinite at the pole, up to round-off
    m = loop_margins(L, omega=om)
    w, H = m.frequency_response
    assert np.all(np.isfinite(H)) and not np.any(w == a)
    assert np.all(np.isin(np.delete(om, 3), w))
    assert m.gain_margins[0] == (pytest.approx(a * np.sqrt(2), rel=1e-12), pytest.approx(_notch_pair_gm(a), abs=1e-9))
    _check_gain_margins_on_axis(L, m)
