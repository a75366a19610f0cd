"""Mutation kills for flexlv.flight.ltv (issue 16): interpolated_response against independent references.

References, all independent of the module's integrator: scipy's DOP853 (rtol 1e-12) on the 2-state LTV
oscillator with the matrices interpolated and held beyond the ends as the docstring states (a second route
written here); python-control's ``forced_response`` of each frozen system (a frozen run, a block of ``hold_s``
with the block's mid-time matrices); the closed form ``t^k / k!`` of a chain of integrators (its exponential
is a polynomial, so every Taylor coefficient of the small-matrix exponential shows); the poles of one
oscillator ``-zeta w +- j w sqrt(1 - zeta^2)``.  The other tests check documented contracts: a frozen run costs
one discretisation, the system names ``<name>_t<time>``, and the refusals (each message names the field).
"""

from __future__ import annotations

from itertools import pairwise
from math import factorial

import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexlv.errors import FlexlvError
from flexlv.flight import frozen_modal_systems, interpolated_response, ltv

_P = {"k": 4.0, "c": 0.3, "b": 1.0, "cy": (1.0, 0.2), "d": 0.05}
_Q = {"k": 9.0, "c": 0.6, "b": 1.5, "cy": (0.8, -0.1), "d": 0.1}


def _osc(k, c, b, cy, d):
    """One oscillator p'' + c p' + k p = b u, y = cy . [p, p'] + d u."""
    return control.ss([[0.0, 1.0], [-k, -c]], [[0.0], [b]], [list(cy)], [[d]], inputs="u", outputs="y",
                      states=["p", "v"])


def _u(t):
    return 1.0 + 0.5 * np.sin(2.0 * t)


def _dop853(times, params, T, x0):
    """The LTV system integrated by DOP853, matrices linear between frozen times and held beyond the ends."""
    mats = [(np.array([[0.0, 1.0], [-p["k"], -p["c"]]]), np.array([0.0, p["b"]]), np.array(p["cy"]), p["d"])
            for p in params]

    def at(t):
        j = min(max(np.searchsorted(times, t, side="right") - 1, 0), len(times) - 2)
        s = min(max((t - times[j]) / (times[j + 1] - times[j]), 0.0), 1.0)
        return [(1 - s) * a + s * b for a, b in zip(mats[j], mats[j + 1])]

    def rhs(t, x):
        A, B, _, _ = at(t)
        return A @ x + B * _u(t)

    # piecewise between the kinks of A(t) (the frozen times), so that the adaptive steps need not find them
    edges = np.unique(np.r_[T[0], [t for t in times if T[0] < t < T[-1]], T[-1]])
    X, x = [], np.asarray(x0, float)
    for a, b in pairwise(edges):
        sel = (T >= a) & ((T < b) if b < T[-1] else (T <= b))
        sol = solve_ivp(rhs, (a, b), x, method="DOP853", rtol=1e-11, atol=1e-13, dense_output=True)
        X.append(sol.sol(T[sel]))
        x = sol.y[:, -1]
    X = np.hstack(X)
    y = np.array([c @ X[:, i] + d * _u(t) for i, t in enumerate(T) for c, d in [at(t)[2:]]])
    return X, y


@pytest.mark.parametrize("names", [("P", "Q", "Q"), ("P", "P", "Q")])
def test_held_ends_and_three_frozen_times_against_dop853(names):
    """Times before the first and after the last frozen time hold the end systems (outside='hold').

    P, Q, Q: a varying first segment, a frozen last one; P, P, Q: a frozen first segment, a varying last one.
    """
    params = [{"P": _P, "Q": _Q}[n] for n in names]
    times = np.array([1.0, 2.0, 3.0])
    T = np.linspace(0.0, 4.0, 401)
    x0 = [0.2, -0.1]
    r = interpolated_response(times, [_osc(**p) for p in params], T, _u(T), X0=x0, outside="hold")
    X, y = _dop853(times, params, T, x0)
    err_x, err_y = np.abs(np.asarray(r.states) - X).max(), np.abs(np.asarray(r.outputs) - y).max()
    assert err_x < 1e-4 and err_y < 1e-4, (err_x, err_y)  # O(h^2) at h = 10 ms: observed 3.0e-5, 9.3e-6


def test_a_frozen_run_costs_one_discretisation(monkeypatch):
    """The module's contract: a discretisation is re-used while the matrices do not change."""
    calls = []
    orig = ltv._foh
    monkeypatch.setattr(ltv, "_foh", lambda *a: calls.append(1) or orig(*a))
    P, Q = _osc(**_P), _osc(**_Q)
    T = np.linspace(0.0, 1.0, 101)
    ref = control.forced_response(P, T, _u(T), X0=[0.2, -0.1])
    for systems in ([P, P.copy(), P.copy()], [P, P, Q]):
        calls.clear()
        r = interpolated_response([0.0, 1.0, 2.0], systems, T, _u(T), X0=[0.2, -0.1])
        assert len(calls) == 1
        assert np.abs(r.outputs - ref.outputs).max() < 1e-14  # observed 1.0e-15


def test_chain_of_integrators_is_a_polynomial():
    """x_1^(14) = u = 1 from rest: x_i(t) = t^(15-i) / (15-i)!; e^(Ah) and the hold terms are polynomials in h."""
    n = 14
    A = np.diag(np.ones(n - 1), 1)
    B = np.zeros((n, 1))
    B[-1] = 1.0
    sys = control.ss(A, B, np.eye(n), np.zeros((n, 1)))
    T = np.linspace(0.0, 2.0, 5)
    r = interpolated_response([0.0], [sys], T, 1.0)
    exact = np.array([T ** (n - i) / factorial(n - i) for i in range(n)])
    rel = np.abs(r.states[:, 1:] - exact[:, 1:]) / exact[:, 1:]
    # observed 4.0e-16; the bound is above scipy's expm (2.1e-14 here), the other exact exponential the module
    # may take; a wrong Taylor coefficient of degree 13 or 14 gives 2.4e-4
    assert rel.max() < 1e-13, rel.max()


def test_coupling_through_unit_entries_and_blocks_of_different_sizes():
    """A 2x2 block coupled only by entries equal to 1, and a 1-state block beside it: as forced_response."""
    T = np.linspace(0.0, 2.0, 41)
    U = _u(T)
    dense = control.ss([[-2.0, 1.0], [1.0, -3.0]], [[1.0], [0.5]], [[1.0, 2.0]], [[0.0]])
    mixed = control.ss([[-2.0, 1.0, 0.0], [1.0, -3.0, 0.0], [0.0, 0.0, -1.0]], [[1.0], [0.5], [2.0]],
                       [[1.0, 2.0, -1.0]], [[0.1]])
    for sys in (dense, mixed):
        ref = control.forced_response(sys, T, U, X0=0.3)
        r = interpolated_response([0.0], [sys], T, U, X0=0.3)
        assert np.abs(r.outputs - ref.outputs).max() < 6e-14, np.abs(r.outputs - ref.outputs).max()  # obs. 6.0e-15


def test_hold_blocks_start_at_the_first_sample():
    """hold_s blocks are [T0 + i hold, T0 + (i+1) hold), matrices at each block's mid-time (T0 != 0).

    Reference: forced_response of the block's system, chained from block to block (within a block the
    matrices are constant, so the step is forced_response's exact first-order hold).
    """
    P, Q = _osc(**_P), _osc(**_Q)
    T = 0.0625 * (1 + np.arange(25))          # exact binary steps: 4 steps per block of 0.25 s
    U = _u(T)
    r = interpolated_response([0.0, 2.0], [P, Q], T, U, X0=[0.2, -0.1], hold_s=0.25)
    x, X = np.array([0.2, -0.1]), [np.array([0.2, -0.1])]
    for a in range(0, 24, 4):
        b = a + 4
        s = 0.5 * (T[a] + T[b]) / 2.0
        blk = control.ss((1 - s) * P.A + s * Q.A, (1 - s) * P.B + s * Q.B, np.eye(2), np.zeros((2, 1)))
        resp = control.forced_response(blk, T[a:b + 1], U[a:b + 1], X0=x)
        X.extend(resp.states.T[1:])
        x = resp.states[:, -1]
    X = np.array(X).T
    err = np.abs(r.states - X).max()
    assert err < 5e-15, err  # observed 4.7e-16


def test_a_single_input_given_as_a_row():
    """U of shape (1, n_times) for one input is the documented (n_inputs, n_times) form."""
    P = _osc(**_P)
    T = np.linspace(0.0, 1.0, 11)
    row = interpolated_response([0.0], [P], T, _u(T)[None, :])
    flat = interpolated_response([0.0], [P], T, _u(T))
    assert np.array_equal(row.outputs, flat.outputs)


def test_refusals_name_the_field():
    P = _osc(**_P)
    T = np.linspace(0.0, 1.0, 11)
    with pytest.raises(FlexlvError, match="times_s contains non-finite"):
        interpolated_response([0.0, None], [P, P], T, 0.0, outside="hold")
    with pytest.raises(FlexlvError, match="times_s must be a 1-D"):
        interpolated_response([[0.0, 1.0]], [P, P], T, 0.0)
    with pytest.raises(FlexlvError, match=r"times_s\[2\] = 0.4 s follows 0.5 s"):
        interpolated_response([0.0, 0.5, 0.4], [P, P, P], T, 0.0, outside="hold")
    # an unspecified timebase (dt = None) is not taken for continuous time
    loose = control.ss(P.A, P.B, P.C, P.D, dt=None, inputs="u", outputs="y", states=["p", "v"])
    with pytest.raises(FlexlvError, match=r"systems\[1\] .*dt = None"):
        interpolated_response([0.0, 1.0], [P, loose], T, 0.0)
    three = control.ss(np.diag([-1.0, -2.0, -3.0]), np.ones((3, 1)), np.ones((1, 3)), [[0.0]], inputs="u",
                       outputs="y")
    with pytest.raises(FlexlvError, match=r"systems\[1\] .*: 3 states instead of 2"):
        interpolated_response([0.0, 1.0], [P, three], T, 0.0)
    with pytest.raises(FlexlvError, match="inputs U contain non-finite"):
        interpolated_response([0.0], [P], T, [0.0] * 10 + [None])
    with pytest.raises(FlexlvError, match="hold_s must be a positive"):
        interpolated_response([0.0], [P], T, 0.0, hold_s=0.0)


_DATA = {"times_s": [0.0, 2.5], "freq_rad": [[3.0, 0.5], [4.0, 0.6]], "input_gain": [[[1.0], [0.2]], [[1.1], [0.3]]],
         "output_shape": [[[1.0, 0.5]], [[0.9, 0.4]]], "mode_labels": ["m1", "m2"]}


def _data(**change):
    return {**_DATA, **change}


def test_frozen_modal_systems_defaults_and_names():
    """Default damping 1 %: poles -zeta w +- j w sqrt(1 - zeta^2); names <name>_t<time> with '.' -> 'p'."""
    times, systems = frozen_modal_systems(_data(), ["u"], ["y"])
    assert [s.name for s in systems] == ["frozen_t0", "frozen_t2p5"]
    assert times.dtype == float
    for k, s in enumerate(systems):
        w = np.repeat(_DATA["freq_rad"][k], 2)
        poles = np.linalg.eigvals(s.A)
        assert np.allclose(np.sort(np.abs(poles)), np.sort(w), rtol=1e-12)
        assert np.allclose(-poles.real / np.abs(poles), 0.01, rtol=1e-9)
    _, named = frozen_modal_systems(_data(), ["u"], ["y"], name="flight")
    assert named[1].name == "flight_t2p5"


def test_frozen_modal_systems_refusals_name_the_mode_and_field():
    ok = frozen_modal_systems(_data(freq_rad=[[3.0, 0.5], [4.0, 0.6]]), ["u"], ["y"])  # 0.5 rad/s is a frequency
    assert len(ok[1]) == 2
    for bad in (0.0, -1.0, np.inf, None):
        with pytest.raises(FlexlvError, match=r"freq_rad'\] of mode 'm1' at t = 2.5 s"):
            frozen_modal_systems(_data(freq_rad=[[3.0, 0.5], [bad, 0.6]]), ["u"], ["y"])
    with pytest.raises(FlexlvError, match=r"freq_rad'\] of mode 'm2' at t = 2.5 s"):
        frozen_modal_systems(_data(freq_rad=[[3.0, 0.5], [4.0, -0.6]]), ["u"], ["y"])
    with pytest.raises(FlexlvError, match="modal_data lacks mode_labels"):
        frozen_modal_systems({k: v for k, v in _DATA.items() if k != "mode_labels"}, ["u"], ["y"])
    with pytest.raises(FlexlvError, match=r"modal_data\['freq_rad'\] has shape"):
        frozen_modal_systems(_data(freq_rad=[[3.0], [4.0]]), ["u"], ["y"])
    with pytest.raises(FlexlvError, match=r"modal_data\['output_shape'\] has shape"):
        frozen_modal_systems(_data(), ["u"], ["y", "y2"])
    # a missing frozen time ends in the LTV response's refusal, not a traceback on the way
    times, systems = frozen_modal_systems(_data(times_s=[0.0, None]), ["u"], ["y"])
    with pytest.raises(FlexlvError, match="times_s contains non-finite"):
        interpolated_response(times, systems, np.linspace(0.0, 1.0, 3), 0.0)


# NaN outputs came out silently (found by the mutation triage, fixed in _check_systems)
def test_a_non_finite_frozen_matrix_is_refused():
    bad = control.ss([[0.0, 1.0], [-4.0, -0.3]], [[0.0], [np.nan]], [[1.0, 0.0]], [[0.0]], inputs="u", outputs="y",
                     states=["p", "v"])
    with pytest.raises(FlexlvError, match=r"^systems\[1\] \(t = 1 s\) has non-finite entries"):
        interpolated_response([0.0, 1.0], [_osc(**_P), bad], np.linspace(0.0, 1.0, 5), 1.0)


# NaN matrices came out silently (found by the mutation triage, fixed in frozen_modal_systems)
def test_frozen_modal_systems_refuse_a_non_finite_gain():
    with pytest.raises(FlexlvError, match=r"^modal_data\['input_gain'\] has non-finite entries .* at t = "):
        frozen_modal_systems(_data(input_gain=[[[1.0], [0.2]], [[np.nan], [0.3]]]), ["u"], ["y"])
