"""Mutation kills for flexlv.flight.direct (issue 16): direct_response against a second Newmark written here.

The reference integrator below is the textbook average-acceleration Newmark scheme with the effective matrix
``M(t) + h/2 C(t) + h^2/4 K`` solved exactly at every step (no Neumann series), the matrices interpolated
linearly between the update times as the module docstring states, and the rigid-body motion removed with the
inertia-relief projector ``P = I - M T_g T_g^T`` built here from the FE model's own rigid modes.  The other
tests check documented contracts: the update-time rules, the reuse of an unchanged vehicle, labels and names,
and the refusals (each message names the field).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import flexlv
import flexlv.flight.direct as direct_
from flexlv.errors import FlexlvError
from flexlv.plant import output_rows

# a small beam (6 elements, 21 DoFs) keeps every test well under a second
SMALL = dataclasses.replace(flexlv.example_vehicle("single_beam"),
                            parts=(dataclasses.replace(flexlv.example_vehicle("single_beam").parts[0],
                                                       n_elements=6),))
OUTS = ["w_tip", "wdot_middle", "wddot_tip", "theta_tip", "u_tip"]


def _draining(t_s: float, rate_per_s: float = 0.2) -> flexlv.Vehicle:
    """SMALL with 40 t of propellant over z = 2..22 m whose line density drains uniformly (M affine in t)."""
    lam = 2000.0 * (1.0 - rate_per_s * t_s)
    return dataclasses.replace(SMALL, distributed_masses=(flexlv.DistributedMass("propellant", "beam", 2.0, 22.0,
                                                                                 lam),))


def _thrust(T):
    r = np.where(T < 0.05, 0.5 * (1 - np.cos(np.pi * T / 0.05)), 1.0)
    return np.vstack([1e4 * r * (1 + 0.5 * np.sin(2 * np.pi * 7.0 * T)), 1e6 * r * (1 + 0.2 * np.cos(9.0 * T))])


def _frozen(v, damping, outputs, project=True):
    model = flexlv.fem_model(v)
    M, K = model.M.toarray(), model.K.toarray()
    C = np.asarray(model.damping_matrix(damping).toarray() if hasattr(model.damping_matrix(damping), "toarray")
                   else model.damping_matrix(damping), dtype=float)
    Tg = model.rigid_body_modes()
    B, _ = model.engine_loads()
    P = np.eye(M.shape[0]) - M @ Tg @ Tg.T       # inertia relief: T_g^T P B = 0
    rows, orders = output_rows(model, outputs)
    E = np.eye(M.shape[0]) - Tg @ Tg.T @ M       # elastic part of q: M-orthogonal to the rigid modes
    return {"M": M, "K": K, "C": C, "PB": P @ B, "rows": rows @ E if project else rows, "orders": orders}


def _reference(vehicle_at, T, U, outputs, damping, times_u, project=True):
    """Average-acceleration Newmark with an exact solve per step, matrices linear between update times."""
    fr = [_frozen(vehicle_at(float(t)), damping, outputs, project) for t in times_u]
    K = fr[0]["K"]
    n = K.shape[0]
    h = T[1] - T[0]
    d, v = np.zeros(n), np.zeros(n)
    a = np.linalg.solve(fr[0]["M"], fr[0]["PB"] @ U[:, 0])
    orders = fr[0]["orders"]
    Y = np.zeros((len(outputs), T.size))
    Y[orders == 2, 0] = (fr[0]["rows"] @ a)[orders == 2]
    D, V = np.zeros((n, T.size)), np.zeros((n, T.size))
    for k in range(1, T.size):
        j = min(max(int(np.searchsorted(times_u, T[k], side="left")) - 1, 0), len(times_u) - 2)
        s = (T[k] - times_u[j]) / (times_u[j + 1] - times_u[j])
        lin = {key: (1 - s) * fr[j][key] + s * fr[j + 1][key] for key in ("M", "C", "PB")}
        vp, dp = v + h / 2 * a, d + h * v + h * h / 4 * a
        S = lin["M"] + h / 2 * lin["C"] + h * h / 4 * K
        a = np.linalg.solve(S, lin["PB"] @ U[:, k] - lin["C"] @ vp - K @ dp)
        v, d = vp + h / 2 * a, dp + h * h / 4 * a
        D[:, k], V[:, k] = d, v
        for i, o in enumerate(orders):
            x = (d, v, a)[o]
            Y[i, k] = (1 - s) * (fr[j]["rows"][i] @ x) + s * (fr[j + 1]["rows"][i] @ x)
    return Y, D, V


def _rel(x, ref):
    # per row; a row that the projection makes ~0 (wbar_vehicle: 1e-21 m) is compared on an absolute 1e-10 floor
    scale = np.maximum(np.abs(ref).max(axis=-1, keepdims=True), 1e-10)
    return float((np.abs(x - ref) / scale).max())


@pytest.fixture(scope="module")
def drained():
    T = np.linspace(0.0, 0.6, 301)          # h = 2 ms; updates at 0, 0.25, 0.5, 0.6 (ceil of 2.4 intervals)
    U = _thrust(T)
    r = direct_.direct_response(_draining, T, U, OUTS, damping=0.02, update_dt_s=0.25, return_states=True)
    return T, U, r


def test_draining_beam_equals_an_exact_solve_newmark(drained):
    T, U, r = drained
    times_u = np.linspace(0.0, 0.6, 4)
    Y, D, V = _reference(_draining, T, U, OUTS, 0.02, times_u)
    n = D.shape[0]
    assert _rel(r.outputs, Y) < 1e-8       # observed 1.4e-12 (Neumann series truncated at 1e-10)
    assert _rel(r.states[:n], D) < 1e-8    # observed 1.0e-11
    assert _rel(r.states[n:], V) < 1e-8    # observed 2.3e-12
    assert r.title == "Direct time-varying FE response (4 model updates)"


def test_raw_coordinates_and_a_mapping_of_one_thrust_input():
    T = np.linspace(0.0, 0.3, 151)
    U = _thrust(T)
    U[1] = 0.0
    r = direct_.direct_response(_draining, T, {"main_lat": U[0]}, OUTS, damping=0.03, update_dt_s=0.1,
                                project_outputs=False)
    Y, _, _ = _reference(_draining, T, U, OUTS, 0.03, np.linspace(0.0, 0.3, 4), project=False)
    assert _rel(r.outputs, Y) < 1e-8   # observed 6.5e-12
    assert list(r.input_labels) == ["main_lat", "main_ax"] and np.array_equal(r.inputs, U)


def test_constant_vehicle_reuses_its_matrices_and_defaults_come_from_the_study_settings():
    T = np.linspace(0.0, 0.2, 101)
    U = _thrust(T)
    calls = []

    def same(t):
        calls.append(t)
        return SMALL

    r = direct_.direct_response(same, T, U, update_dt_s=0.05)
    settings = SMALL.study_settings()
    Y, _, _ = _reference(lambda t: SMALL, T, U, list(settings.flight_outputs), settings.flight_damping,
                         np.linspace(0.0, 0.2, 5))
    assert list(r.output_labels) == list(settings.flight_outputs)
    assert _rel(r.outputs, Y) < 1e-8   # observed 3e-15 (a constant mass: one term, G exact)
    assert r.title == "Direct time-varying FE response (5 model updates)"
    # a fresh equal vehicle at each time gives the same numbers as the very same object
    r2 = direct_.direct_response(lambda t: dataclasses.replace(SMALL), T, U, update_dt_s=0.05,
                                 damping=settings.flight_damping)
    assert np.array_equal(r.outputs, r2.outputs)
    one = direct_.direct_response(same, T, U, "w_tip", damping=0.0)
    assert list(one.output_labels) == ["w_tip"]


def test_update_times_rules():
    T = np.linspace(0.0, 1.0, 11)
    # an interval that divides the span exactly gives span / dt intervals (not one more)
    assert direct_._update_times(T, 0.25, None).tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert direct_._update_times(T, 0.3, None).size == 5        # ceil(3.33) = 4 intervals
    assert direct_._update_times(T, 5.0, None).tolist() == [0.0, 1.0]   # at least one interval
    u = [-0.5, 0.2, 1.0]
    assert direct_._update_times(T, 0.25, u).tolist() == u
    assert direct_._update_times(T, None, [0.0, 1.0 - 1e-10]).size == 2   # within the slack of 1e-9 s
    for bad in ([[0.0, 1.0]], [], [0.0, np.nan, 1.0], [0.0, 0.5, 0.5, 1.0], [1.0, 0.0]):
        with pytest.raises(FlexlvError, match="update_times_s must be a 1-D strictly increasing"):
            direct_._update_times(T, 0.25, bad)
    for bad in ([0.0], [0.1, 1.0], [0.0, 0.9], [0.0, 1.0 - 1e-6]):
        with pytest.raises(FlexlvError, match="must cover the time grid"):
            direct_._update_times(T, 0.25, bad)
    for bad in (0.0, -1.0, np.inf, np.nan):
        with pytest.raises(FlexlvError, match="update_dt_s must be a positive interval"):
            direct_._update_times(T, bad, None)
    # slack is relative to the span when it exceeds 1 s
    T10 = np.linspace(0.0, 100.0, 11)
    assert direct_._update_times(T10, None, [0.0, 100.0 - 5e-8]).size == 2
    with pytest.raises(FlexlvError, match="must cover"):
        direct_._update_times(T10, None, [0.0, 100.0 - 2e-7])


def test_explicit_update_times_equal_the_interval_rule():
    T = np.linspace(0.0, 0.2, 101)
    U = _thrust(T)
    a = direct_.direct_response(_draining, T, U, ["w_tip"], damping=0.01, update_dt_s=0.1)
    b = direct_.direct_response(_draining, T, U, ["w_tip"], damping=0.01, update_times_s=[0.0, 0.1, 0.2])
    assert np.array_equal(a.outputs, b.outputs)


def test_neumann_series_is_the_inverse_and_refuses_a_fast_mass_change():
    rng = np.random.default_rng(3)
    X = rng.standard_normal((5, 5))
    Sa = X @ X.T + 5 * np.eye(5)
    Sb = Sa + 0.3 * np.diag(rng.random(5))
    Q = direct_._neumann_inverse(Sa, Sb, 1e-12, 0.0, 1.0)
    for s in (0.0, 0.3, 1.0):
        sig = np.power(-(s - 0.5), np.arange(Q.shape[0]))
        inv = np.tensordot(sig, Q, axes=1)
        assert np.abs(inv - np.linalg.inv(Sa + s * (Sb - Sa))).max() < 1e-11 * np.abs(np.linalg.inv(Sa)).max()
    assert direct_._neumann_inverse(Sa, Sa, 1e-12, 0.0, 1.0).shape == (1, 5, 5)
    with pytest.raises(FlexlvError, match=r"mass changes too much between the updates at 0 and 1 s"):
        direct_._neumann_inverse(Sa, 4 * Sa, 1e-12, 0.0, 1.0)


def test_refusals_name_what_to_change():
    T = np.linspace(0.0, 0.1, 11)
    U = np.zeros((2, 11))
    with pytest.raises(FlexlvError, match="solve_rtol must be in"):
        direct_.direct_response(lambda t: SMALL, T, U, ["w_tip"], solve_rtol=1.0)
    with pytest.raises(FlexlvError, match="solve_rtol must be in"):
        direct_.direct_response(lambda t: SMALL, T, U, ["w_tip"], solve_rtol=0.0)
    no_engine = dataclasses.replace(SMALL, engines=())
    with pytest.raises(FlexlvError, match="has no engines"):
        direct_.direct_response(lambda t: no_engine, T, U, ["w_tip"])
    with pytest.raises(FlexlvError, match="thrust is empty"):
        direct_.direct_response(lambda t: SMALL, T, {}, ["w_tip"])
    with pytest.raises(FlexlvError, match=r"thrust\['main_lat'\] must have one value per time sample \(11\)"):
        direct_.direct_response(lambda t: SMALL, T, {"main_lat": np.zeros(10)}, ["w_tip"])
    with pytest.raises(FlexlvError, match="non-finite"):
        direct_.direct_response(lambda t: SMALL, T, np.full((2, 11), np.nan), ["w_tip"])
    # the mid-run vehicle is checked as well, and its FlexlvError is prefixed with the time
    with pytest.raises(FlexlvError, match=r"vehicle_at\(0.05\) must return a static flexlv Vehicle, got str"):
        direct_.direct_response(lambda t: SMALL if t == 0 else "beam", T, U, ["w_tip"], update_dt_s=0.05)

    def failing(t):
        if t > 0:
            raise FlexlvError("no propellant left")
        return SMALL

    with pytest.raises(FlexlvError, match=r"^vehicle_at\(0.1\): no propellant left$"):
        direct_.direct_response(failing, T, U, ["w_tip"])
    stiff = dataclasses.replace(SMALL, parts=(dataclasses.replace(SMALL.parts[0], E_Pa=7.1e10),))
    with pytest.raises(FlexlvError, match=r"vehicle_at\(0.1\): its stiffness differs from that at 0 s"):
        direct_.direct_response(lambda t: SMALL if t == 0 else stiff, T, U, ["w_tip"])
    slightly = dataclasses.replace(SMALL, parts=(dataclasses.replace(SMALL.parts[0], E_Pa=7e10 * (1 + 1e-14)),))
    direct_.direct_response(lambda t: SMALL if t == 0 else slightly, T, U, ["w_tip"])   # within 1e-12: the same K
    moved = dataclasses.replace(SMALL, engines=(dataclasses.replace(SMALL.engines[0], name="aux"),))
    with pytest.raises(FlexlvError, match=r"its engines \(aux_lat, aux_ax\) differ from those at 0 s"):
        direct_.direct_response(lambda t: SMALL if t == 0 else moved, T, U, ["w_tip"])
    coarse = dataclasses.replace(SMALL, parts=(dataclasses.replace(SMALL.parts[0], n_elements=5),))
    with pytest.raises(FlexlvError, match=r"its DoFs \(18\) differ from those at 0 s \(21\)"):
        direct_.direct_response(lambda t: SMALL if t == 0 else coarse, T, U, ["w_tip"])
    big = dataclasses.replace(SMALL, parts=(dataclasses.replace(SMALL.parts[0], n_elements=667),))
    with pytest.raises(FlexlvError, match=r"has 2004 DoFs \(limit 2000\)"):
        direct_.direct_response(lambda t: big, T, U, ["w_tip"])


def test_labels_and_names():
    T = np.linspace(0.0, 0.02, 11)
    r = direct_.direct_response(lambda t: SMALL, T, _thrust(T), ["w_tip", "w_z12.5"], damping=0.0,
                                return_states=True)
    labels = flexlv.fem_model(SMALL).coordinate_labels
    assert r.state_labels == [f"q_{x}" for x in labels] + [f"qdot_{x}" for x in labels]
    assert list(r.output_labels) == ["w_tip", "w_z12p5"]
    assert r.sysname == f"direct_fem_{SMALL.name}".replace(" ", "_")
    assert not r.issiso
    assert direct_.direct_response(lambda t: SMALL, T, _thrust(T), ["w_tip"], damping=0.0).x is None


def test_update_time_slack_and_edges():
    # the slack is 1e-9 s times the span (at least 1 s): both edges within it are accepted, exactly at it as well
    T = np.linspace(0.0, 1.0, 11)
    assert direct_._update_times(T, None, [0.0 + 1e-9, 1.0]).size == 2
    assert direct_._update_times(T, None, [0.0, 1.0 - 1e-9]).size == 2
    with pytest.raises(FlexlvError, match="must cover"):
        direct_._update_times(T, None, [0.0, 1.0 - 1.5e-9])
    # a grid that does not start at 0: the span, not the end time, sets the slack and the count
    T = np.linspace(100.0, 101.0, 11)
    with pytest.raises(FlexlvError, match="must cover"):
        direct_._update_times(T, None, [100.0, 101.0 - 5e-8])
    assert direct_._update_times(T, 0.25, None).tolist() == [100.0, 100.25, 100.5, 100.75, 101.0]
    T = np.linspace(0.0, 100.0, 11)
    assert direct_._update_times(T, None, [0.0, 100.0 - 9.5e-8]).size == 2    # slack 1e-7 s, not 9e-8
    with pytest.raises(FlexlvError, match="update_times_s must be a 1-D strictly increasing"):
        direct_._update_times(T, None, [0.0, None, 100.0])


def test_an_unchanged_vehicle_is_modelled_once(monkeypatch):
    calls = []
    real = direct_.fem_model

    def counting(v):
        calls.append(v)
        return real(v)

    monkeypatch.setattr(direct_, "fem_model", counting)
    T = np.linspace(0.0, 0.2, 21)
    direct_.direct_response(lambda t: SMALL, T, _thrust(T), ["w_tip"], damping=0.0, update_dt_s=0.05)
    assert len(calls) == 1                       # 5 update times, one vehicle: one FE model
    calls.clear()
    direct_.direct_response(lambda t: SMALL if t < 0.1 else dataclasses.replace(SMALL), T, _thrust(T), ["w_tip"],
                            damping=0.0, update_dt_s=0.05)
    assert len(calls) == 1                       # a new but equal vehicle after 0.1 s is the same vehicle
    calls.clear()
    direct_.direct_response(_draining, T, _thrust(T), ["w_tip"], damping=0.0, update_dt_s=0.05)
    assert len(calls) == 5


def test_the_dof_limit_is_inclusive(monkeypatch):
    v = flexlv.paper_vehicle()
    b, c, _ = v.parts
    # one booster on two hinges: 337 + 331 nodes, 3 DoFs each, less 2 x 2 joint equalities = 2000 DoFs
    v2000 = dataclasses.replace(v, parts=(dataclasses.replace(b, length_m=16.0, n_elements=336),
                                          dataclasses.replace(c, n_elements=330)),
                                joints=v.joints[:2], engines=v.engines[:2])
    assert flexlv.fem_model(v2000).n_dofs == 2000

    class Reached(Exception):
        pass

    def stop(*args):
        raise Reached

    monkeypatch.setattr(direct_, "_Frozen", stop)
    with pytest.raises(Reached):                 # 2000 DoFs pass the limit check
        direct_._frozen_models(lambda t: v2000, np.array([0.0, 1.0]), 0.0, ["w_nose"], True)


def test_thrust_inputs_refuse_unknown_names_and_missing_values():
    T = np.linspace(0.0, 0.1, 11)
    with pytest.raises(FlexlvError, match=r"thrust names unknown input 'F9_lat'; the thrust inputs are main_lat"):
        direct_.direct_response(lambda t: SMALL, T, {"main_lat": np.zeros(11), "F9_lat": np.zeros(11)}, ["w_tip"])
    hist = [0.0] * 11
    hist[3] = None
    with pytest.raises(FlexlvError, match="thrust has non-finite values"):
        direct_.direct_response(lambda t: SMALL, T, {"main_lat": hist}, ["w_tip"])
    with pytest.raises(FlexlvError, match="thrust has non-finite values"):
        direct_.direct_response(lambda t: SMALL, T, [hist, [0.0] * 11], ["w_tip"])
    r = direct_.direct_response(lambda t: SMALL, T, np.ones((2, 11), dtype=int), ["w_tip"], damping=0.0)
    assert r.inputs.dtype == float


def _bound(Sa, Sb):
    """The documented cheap bound |G dS|_2 / 2 <= sqrt(|G dS|_1 |G dS|_inf) / 2, G = ((Sa + Sb) / 2)^-1."""
    X = np.linalg.inv(0.5 * (Sa + Sb)) @ (Sb - Sa)
    return 0.5 * np.sqrt(np.abs(X).sum(axis=0).max() * np.abs(X).sum(axis=1).max())


def test_neumann_guard_and_term_count_follow_the_documented_bound():
    rng = np.random.default_rng(7)
    X = rng.standard_normal((5, 5))
    Sa = X @ X.T + 5 * np.eye(5)
    E = rng.standard_normal((5, 5))
    for scale, rtol in ((0.02, 1e-10), (0.3, 1e-10), (0.6, 1e-4), (1e-9, 1e-3), (0.01, 1e-6)):
        Sb = Sa + scale * E @ E.T
        rho = _bound(Sa, Sb)
        if rho >= 0.5:
            with pytest.raises(FlexlvError, match=rf"\(\|S\^-1 dS\| / 2 = {rho:.2f}\)"):
                direct_._neumann_inverse(Sa, Sb, rtol, 0.0, 1.0)
            continue
        n = 0                                    # the fewest terms 0..n whose remainder rho^(n+1)/(1-rho) <= rtol
        while rho ** (n + 1) / (1 - rho) > rtol:
            n += 1
        Q = direct_._neumann_inverse(Sa, Sb, rtol, 0.0, 1.0)
        assert Q.shape[0] == n + 1, (scale, rho, Q.shape[0], n + 1)
    # at exactly 1/2 the guard refuses (G dS = I exactly for Sb = 3 Sa, Sa = 2 I)
    with pytest.raises(FlexlvError, match=r"= 0.50\)"):
        direct_._neumann_inverse(2 * np.eye(3), 6 * np.eye(3), 1e-10, 0.0, 1.0)
    # a bound 0.45 (G dS = 0.9 I on 5 DoFs) is accepted, whatever a Frobenius norm (2.0) would say
    Sa = np.eye(5)
    Sb = 2.9 / 1.1 * np.eye(5)                  # G dS = 2 (k - 1) / (k + 1) I = 0.9 I
    assert _bound(Sa, Sb) == pytest.approx(0.45)
    assert direct_._neumann_inverse(Sa, Sb, 1e-3, 0.0, 1.0).shape[0] > 1
