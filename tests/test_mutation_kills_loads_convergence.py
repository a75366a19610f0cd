"""Mutation kill tests for flexlv.loads (part: convergence); see docs/mutation/loads.md.

Filled in by the mutation triage; each test names the mutants it kills and what it checks against.

References used here, none taken from flexlv's load recovery:

* the free-free uniform beam (``single_beam``: 30 m, 30 elements) under point forces in steady inertia
  relief: rigid-body dynamics a(z) = a0 + alpha (z - L/2) and the closed-form integrals of the inertia above
  a cut (the hand calculation of tests/test_loads.py, extended to several forces);
* a direct harmonic solve of the assembled FEM, ``(K - Omega^2 M) u = b`` (rigid modes included), with the
  section loads read from one element's end forces ``(K_e - Omega^2 M_e) u_e`` (K_e, M_e read off the
  assembled matrices of the uniform beam): "every mode kept equals the FEM";
* scipy's dense ``eigh(K, M)`` for the first elastic frequency and the Euler-Bernoulli free-free value
  (beta L)^2 sqrt(EI / (mu L^4)), beta L = 4.7300;
* hand-made LoadHistory / LoadEnvelope objects whose extremes are known by construction.
"""

import dataclasses
import json

import matplotlib
import numpy as np
import pytest
import scipy.linalg as sla

import flexlv
from flexlv import FlexlvError
from flexlv.loads import (
    LoadEnvelope,
    LoadHistory,
    gimbal_force_convergence,
    load_envelope,
    load_label,
    mode_convergence,
    point_force,
    static_section_loads,
)

matplotlib.use("Agg")
import matplotlib.pyplot as plt

F_LAT = 1.0e5   # N
P_MID = -4.0e4  # N, a point force at z = 20 m
Z_P = 20.0
STATIONS = [("beam", z) for z in (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0)]


@pytest.fixture(scope="module")
def beam():
    return flexlv.fem_model(flexlv.example_vehicle("single_beam"))


@pytest.fixture(scope="module")
def two_part():
    return flexlv.fem_model(flexlv.example_vehicle("two_part"))


@pytest.fixture(scope="module")
def gimbal_beam():
    return gimbal_force_convergence(flexlv.example_vehicle("single_beam"))


def _hand(part, forces, z):
    """V(z), M(z) of the free uniform beam in inertia relief under point forces [(P, z_p)] (lower-side rule)."""
    L, mu, rhoI = part.length_m, part.density_kg_m3 * part.A_m2, part.density_kg_m3 * part.I_m4
    m = mu * L
    J = m * L**2 / 12 + rhoI * L            # pitch inertia about the centre, rotary inertia included
    a0 = sum(P for P, _ in forces) / m
    alpha = sum(P * (zp - L / 2) for P, zp in forces) / J
    d = L - z
    a_z = a0 + alpha * (z - L / 2)
    V = mu * (a_z * d + alpha * d**2 / 2)
    M = mu * (a_z * d**2 / 2 + alpha * d**3 / 3) + rhoI * alpha * d
    for P, zp in forces:                     # an applied force above the cut (a force on the cut's node is below)
        above = zp > z + 1e-9
        V = V - P * above
        M = M - P * (zp - z) * above
    return V, M


def _element_matrices_of_uniform_beam(fem):
    """K_e, M_e (6x6) of the uniform beam, read off the assembled matrices (first and last node blocks)."""
    out = []
    for A in (fem.K.toarray(), fem.M.toarray()):
        E = np.zeros((6, 6))
        E[:3, :3], E[:3, 3:], E[3:, :3], E[3:, 3:] = A[:3, :3], A[:3, 3:6], A[3:6, :3], A[-3:, -3:]
        out.append(E)
    return out


def _direct_harmonic_moments(fem, b, W):
    """Section moments at every node (M of the element above each node; 0 at the top) from (K - W^2 M) u = b."""
    Ke, Me = _element_matrices_of_uniform_beam(fem)
    u = np.linalg.solve(fem.K.toarray() - W**2 * fem.M.toarray(), b)
    n_el = fem.n_dofs // 3 - 1
    G = np.array([(Ke - W**2 * Me) @ u[3 * k:3 * k + 6] for k in range(n_el)])
    return np.append(G[:, 2], 0.0)           # rows (w, u, theta): the moment is the theta row


# ------------------------------------------------------------------ gimbal_force_convergence
def test_gimbal_convergence_reference_is_the_direct_harmonic_fem_solution(beam, gimbal_beam):
    """Kills gimbal_force_convergence _1 (force default), _2/_30/_33 (forcing frequency), _13.._20 (counts),
    mode_convergence _50 (W2 = 2 W), _115, _116, _119, _126, _127 (result fields)."""
    c = gimbal_beam
    # forcing at half the first elastic frequency: dense eigh (second route) and the closed form (within
    # 2 %: rotary inertia and the 30 elements lower it by 1.08 %, observed)
    lam = sla.eigh(beam.K.toarray(), beam.M.toarray(), eigvals_only=True)
    w1 = float(np.sqrt(lam[3]))               # 3 rigid modes of the planar free beam
    assert c.forcing_freq_rad == pytest.approx(0.5 * w1, rel=1e-8)
    p = beam.vehicle.part("beam")
    w1_eb = 4.730040744862704**2 * np.sqrt(p.E_Pa * p.I_m4 / (p.density_kg_m3 * p.A_m2 * p.length_m**4))
    assert c.forcing_freq_rad == pytest.approx(0.5 * w1_eb, rel=2e-2)
    # the documented default amplitude, on the main part's engine
    assert c.load == {"main_lat": 1.0e5}
    # counts: 1, 2, 5, 10, 20, 40, 80 (those below the elastic mode count) and every elastic mode (90)
    assert c.n_modes.tolist() == [1, 2, 5, 10, 20, 40, 80, beam.n_dofs - 3]
    # reference (mode acceleration, every mode) = the FEM's own harmonic solution; observed 4.2e-12
    b = point_force(beam, "beam", 0.0, "w") * 1.0e5
    M_fem = _direct_harmonic_moments(beam, b, 0.5 * w1)
    assert np.abs(c.reference - M_fem).max() <= 4e-11 * np.abs(M_fem).max()
    assert c.labels == tuple(load_label("M", "beam", z) for z in range(31))
    assert c.model_method == "fem"
    # every mode kept: both methods equal the reference (MA is the reference; MD observed 1.6e-11)
    assert c.errors["mode-acceleration"][-1] == 0.0
    assert c.errors["mode-displacement"][-1] < 2e-10
    # mode acceleration converges faster at every truncation (the documented claim)
    assert np.all(c.errors["mode-acceleration"][:-1] < c.errors["mode-displacement"][:-1] / 10)


def test_gimbal_convergence_keeps_the_main_part_only(two_part):
    """Kills gimbal_force_convergence _24, _29 (parts dropped) and mode_convergence _25, _30."""
    c = gimbal_force_convergence(two_part.vehicle, force_N=2.0e4)
    z1 = two_part.vehicle.part("stage1")
    assert c.labels == tuple(load_label("M", "stage1", float(z)) for z in np.linspace(0.0, z1.length_m, 21))
    assert c.load == {"S1_lat": 2.0e4}
    lam = sla.eigh(two_part.K.toarray(), two_part.M.toarray(), eigvals_only=True)
    assert c.forcing_freq_rad == pytest.approx(0.5 * np.sqrt(lam[3]), rel=1e-8)


def test_gimbal_convergence_needs_an_engine_on_the_main_part(two_part):
    bad = dataclasses.replace(two_part.vehicle, main_part="stage2")      # the engine S1 is on stage1
    with pytest.raises(FlexlvError, match="no engine on its main part 'stage2'"):
        gimbal_force_convergence(bad)


# ------------------------------------------------------------------ mode_convergence
def test_mode_convergence_with_engine_and_point_forces_equals_the_hand_calculation(beam):
    """A load mixing an engine input and named forces, one force left out of the load (value 0).

    Kills mode_convergence _14, _17, _27, _28, _33 (inputs/forces passed on), _71, _73, _74 (missing
    inputs are 0), _87 (the caller's reference), _96, _98 (reference as float).
    """
    forces = {"p": point_force(beam, "beam", Z_P, "w"), "q": point_force(beam, "beam", 10.0, "w")}
    load = {"main_lat": F_LAT, "p": P_MID}
    part = beam.vehicle.part("beam")
    z = np.array([s[1] for s in STATIONS])
    _, M_hand = _hand(part, [(F_LAT, 0.0), (P_MID, Z_P)], z)
    c = mode_convergence(beam, load, [0, 3, 90], stations=STATIONS, forces=forces)
    # reference = MA with every mode = the closed form; observed 5.3e-16 of F L
    assert np.abs(c.reference - M_hand).max() <= 1e-14 * F_LAT * part.length_m
    assert c.errors["mode-acceleration"].max() <= 1e-13     # exact with any modes at Omega = 0; observed 0
    # the caller's reference is used: twice the closed form gives MA errors of 1/2 (up to the rounding to N m)
    ref2 = [int(np.rint(v)) * 2 for v in M_hand]              # integers: the reference is taken as floats
    c2 = mode_convergence(beam, load, [0, 3], stations=STATIONS, forces=forces, reference=ref2)
    assert c2.reference.dtype == np.float64 and c2.reference.tolist() == [float(v) for v in ref2]
    assert np.allclose(c2.errors["mode-acceleration"], 0.5, rtol=0, atol=2e-6)   # observed 2.4e-7


def test_mode_convergence_limits_and_bad_input(beam):
    """Kills mode_convergence _11 (load check), _42 (count range), _55, _56, _57 (resonance check), _103."""
    w1 = float(beam.modal_analysis().freq_rad[3])
    with pytest.raises(FlexlvError, match="load must be a non-empty mapping"):
        mode_convergence(beam, {}, [1])
    with pytest.raises(FlexlvError, match="load must be a non-empty mapping"):
        mode_convergence(beam, [("main_lat", 1.0)], [1])
    with pytest.raises(FlexlvError, match=r"n_modes must lie in \[0, 90\]"):
        mode_convergence(beam, {"main_lat": F_LAT}, [1, 91], stations=STATIONS)
    with pytest.raises(FlexlvError, match="at a natural frequency"):
        mode_convergence(beam, {"main_lat": F_LAT}, [1], stations=STATIONS, forcing_freq_rad=w1)
    with pytest.raises(FlexlvError, match="no section load"):
        mode_convergence(beam, {"main_lat": F_LAT}, [1], stations=[("beam", 30.0)])   # the top node: 0


def test_mode_convergence_near_but_off_resonance_is_valid(beam):
    """Forcing 10 % above the first mode, and 0.1 % off resonance on a very soft beam: both are steady responses.

    Kills mode_convergence _61 (threshold 1.000001 W^2) and _66 (absolute floor 1e-6 for W^2 < 1): the
    relative threshold is 1e-6 W^2. Checked against the direct harmonic FEM solution.
    """
    w1 = float(beam.modal_analysis().freq_rad[3])
    b = point_force(beam, "beam", 0.0, "w") * F_LAT
    c = mode_convergence(beam, {"main_lat": F_LAT}, [90], forcing_freq_rad=1.1 * w1)
    M_fem = _direct_harmonic_moments(beam, b, 1.1 * w1)
    assert np.abs(c.reference - M_fem).max() <= 8e-10 * np.abs(M_fem).max()   # observed 7.8e-11
    v = beam.vehicle
    # 300 m long, E = 1 MPa (the bounds' floor), 4 elements: omega_1 = 3e-3 rad/s
    soft_part = dataclasses.replace(v.parts[0], n_elements=4, length_m=300.0, E_Pa=1.0e6)
    soft = flexlv.fem_model(dataclasses.replace(v, parts=(soft_part,)))
    ws = float(soft.modal_analysis().freq_rad[3])
    assert ws < 0.01                                           # W^2 < 1e-4: far below 1
    W = 1.001 * ws
    cs = mode_convergence(soft, {"main_lat": F_LAT}, [soft.n_dofs - 3], forcing_freq_rad=W)
    M_fem = _direct_harmonic_moments(soft, point_force(soft, "beam", 0.0, "w") * F_LAT, W)
    assert np.abs(cs.reference - M_fem).max() <= 4e-10 * np.abs(M_fem).max()  # observed 3.9e-11


def test_mode_convergence_to_json_and_plot(gimbal_beam):
    """Kills ModeConvergence.to_json _1.._16 (the keys are the attribute names) and .plot _2, _4 (ax used)."""
    c = gimbal_beam
    d = json.loads(json.dumps(c.to_json()))
    assert d == {"n_modes": c.n_modes.tolist(), "labels": list(c.labels), "reference": c.reference.tolist(),
                 "errors": {k: v.tolist() for k, v in c.errors.items()}, "load": {"main_lat": 1.0e5},
                 "model_method": "fem", "forcing_freq_rad": c.forcing_freq_rad}
    fig, ax = plt.subplots()
    h = c.plot(ax=ax)
    assert h.figure is fig and h.axes == (ax,)
    assert set(h.lines) == {"mode-displacement", "mode-acceleration"}
    plt.close(fig)


# ------------------------------------------------------------------ static_section_loads
def test_static_section_loads_mixed_inputs_equal_the_hand_calculation(beam):
    """Kills static_section_loads _6, _17, _25 (inputs), _15, _23 (stations), _24 (quantities), _31, _33, _34
    (missing inputs are 0), _35, _50 (t = 0, one sample), _41 (method)."""
    forces = {"p": point_force(beam, "beam", Z_P, "w"), "q": point_force(beam, "beam", 10.0, "w")}
    s = static_section_loads(beam, {"main_lat": F_LAT, "p": P_MID}, stations=STATIONS, forces=forces,
                             quantities=("V", "M", "N"))
    assert s.labels == tuple(load_label(q, "beam", z) for _, z in STATIONS for q in ("V", "M", "N"))
    assert s.time_s.tolist() == [0.0] and s.values.shape == (3 * len(STATIONS), 1)
    assert s.method == "mode-acceleration"
    z = np.array([st[1] for st in STATIONS])
    V_hand, M_hand = _hand(beam.vehicle.part("beam"), [(F_LAT, 0.0), (P_MID, Z_P)], z)
    zs, V = s.diagram("V", "beam", 0)
    _, M = s.diagram("M", "beam", 0)
    _, N = s.diagram("N", "beam", 0)
    assert zs.tolist() == z.tolist()
    assert np.abs(V - V_hand).max() <= 1e-14 * F_LAT            # observed 7.3e-16 of F
    assert np.abs(M - M_hand).max() <= 1e-14 * F_LAT * 30.0     # observed 5.3e-16 of F L
    assert np.abs(N).max() <= 1e-14 * F_LAT                     # lateral forces: no axial force; observed 0


def test_static_section_loads_truncated_mode_displacement(beam):
    """MD with 2 modes misses the truncated modes' static response; with all modes it is the closed form.

    Kills static_section_loads _13, _21 (n_modes passed on), _20 (method passed on).
    """
    z = np.array([st[1] for st in STATIONS])
    _, M_hand = _hand(beam.vehicle.part("beam"), [(F_LAT, 0.0)], z)
    scale = F_LAT * 30.0
    kw = {"method": "mode-displacement", "stations": STATIONS, "quantities": ("M",)}
    s2 = static_section_loads(beam, {"main_lat": F_LAT}, n_modes=2, **kw)
    s_all = static_section_loads(beam, {"main_lat": F_LAT}, **kw)
    assert s2.method == "mode-displacement"
    err2 = np.abs(s2.values[:, 0] - M_hand).max() / np.abs(M_hand).max()
    assert err2 > 0.1                                           # observed 0.28 (2 of 90 modes)
    assert np.abs(s_all.values[:, 0] - M_hand).max() <= 2e-11 * scale   # observed 2.0e-12 of F L


def test_static_section_loads_parts_and_bad_load(two_part, beam):
    """Kills static_section_loads _14, _22 (parts passed on) and _3 (the load check)."""
    s = static_section_loads(two_part, {"S1_lat": F_LAT}, parts=["stage2"], quantities=("M",))
    assert s.labels == tuple(load_label("M", "stage2", float(z)) for z in np.arange(20.0, 33.0))
    with pytest.raises(FlexlvError, match="load must be a non-empty mapping"):
        static_section_loads(beam, {})


# ------------------------------------------------------------------ envelopes (hand-made objects)
def _history(values, parts=("a", "a", "b", "b"), qty=("M", "V", "M", "V"), z=(0.0, 0.0, 5.0, 5.0)):
    labels = tuple(load_label(q, p, zz) for q, p, zz in zip(qty, parts, z))
    values = np.asarray(values, float)
    return LoadHistory(np.arange(values.shape[1], dtype=float), labels, qty, parts, np.array(z), values, "x")


def test_load_envelope_of_hand_made_histories():
    """Kills load_envelope _1 (empty/non-mapping check), _7 (one case), _32 (max_case)."""
    h1 = _history([[1.0, -2.0], [3.0, 0.5], [-7.0, 4.0], [0.0, 0.0]])
    h2 = _history([[5.0, 0.0], [-1.0, 0.0], [2.0, 2.0], [1.0, -9.0]])
    env = load_envelope({"one": h1, "two": h2})
    assert env.max.tolist() == [5.0, 3.0, 4.0, 1.0] and env.min.tolist() == [-2.0, -1.0, -7.0, -9.0]
    assert env.max_case == ("two", "one", "one", "two") and env.min_case == ("one", "two", "one", "two")
    single = load_envelope({"only": h1})
    assert single.max.tolist() == [1.0, 3.0, 4.0, 0.0] and single.max_case == ("only",) * 4
    for bad in ({}, [("one", h1)]):
        with pytest.raises(FlexlvError, match="cases must be a non-empty mapping"):
            load_envelope(bad)


def _envelope(mx, mn, parts=("a", "a", "b", "b"), qty=("M", "V", "M", "V")):
    labels = tuple(f"{q}_{p}_z{k}" for k, (q, p) in enumerate(zip(qty, parts)))
    n = len(labels)
    return LoadEnvelope(labels, qty, parts, np.arange(n, dtype=float), np.array(mx, float), np.array(mn, float),
                        tuple(f"hi{k}" for k in range(n)), tuple(f"lo{k}" for k in range(n)), ("c",))


def test_envelope_worst_by_construction():
    """Kills LoadEnvelope.worst _1, _2 (default quantity M), _5, _9 (filters), _13, _15 (by |value|), _28, _26."""
    env = _envelope([2.0, 100.0, 9.0, 1.0], [-3.0, -50.0, -1.0, -200.0])
    assert env.worst() == ("M_b_z2", 9.0, "hi2")                 # the V loads (100, -200) are not moments
    assert env.worst("V") == ("V_b_z3", -200.0, "lo3")
    assert env.worst("M", part="a") == ("M_a_z0", -3.0, "lo0")
    assert env.worst("V", part="a") == ("V_a_z1", 100.0, "hi1")
    # the largest |max| is not the last index (max(idx) without a key would pick it)
    env2 = _envelope([8.0, 0.0, 1.0, 0.0], [-1.0, 0.0, -2.0, 0.0])
    assert env2.worst("M") == ("M_a_z0", 8.0, "hi0")
    # a tie between the largest maximum and the largest minimum:
    # regression pin: the maximum wins a tie (the rule `>=` of the source; both would be "largest")
    env3 = _envelope([5.0, 0.0, 1.0, 0.0], [-1.0, 0.0, -5.0, 0.0])
    assert env3.worst("M") == ("M_a_z0", 5.0, "hi0")


def test_envelope_to_json_and_plot():
    """Kills LoadEnvelope.to_json _1.._15 (the keys are the attribute names) and .plot _4, _6, _8, _9, _10."""
    env = _envelope([2.0, 100.0, 9.0, 1.0], [-3.0, -50.0, -1.0, -200.0])
    d = json.loads(json.dumps(env.to_json()))
    assert d == {"labels": list(env.labels), "max": [2.0, 100.0, 9.0, 1.0], "min": [-3.0, -50.0, -1.0, -200.0],
                 "max_case": ["hi0", "hi1", "hi2", "hi3"], "min_case": ["lo0", "lo1", "lo2", "lo3"],
                 "case_names": ["c"]}
    fig, ax = plt.subplots()
    h = env.plot(ax=ax, quantity="V", parts=["b"])
    assert h.figure is fig and h.axes == (ax,)
    assert set(h.lines) == {"b max", "b min"}
    assert h.lines["b max"][0].get_ydata().tolist() == [1.0] and h.lines["b min"][0].get_ydata().tolist() == [-200.0]
    plt.close(fig)
