"""Mutation kill tests for flexlv.loads (part: history); see docs/mutation/loads.md.

Filled in by the mutation triage; each test names the mutants it kills and what it checks against.
The models are tiny (a 4-element free-free uniform beam, a 4 + 3 element two-stage vehicle) so that
the whole file runs in well under a second.  References: the documented label format
``<M|V|N>_<part>_z<station>`` (a decimal point spelled ``p``), the closed-form loads of a free-free
uniform beam in inertia relief, the modal equations written out here, python-control's simulation of
``LoadTransformation.to_statespace`` (a second route to the loads of the same states), and the
documented composition ``section_loads = load_transformation + load_history``.
"""

import dataclasses
import json

import control
import numpy as np
import pytest

import flexlv
from flexlv import FlexlvError
from flexlv.loads import LoadHistory, load_history, load_transformation, section_loads

F_LAT = 1.0e5  # N


# ------------------------------------------------------------------ small models
@pytest.fixture(scope="module")
def beam():
    """The single uniform beam (30 m) with 4 elements: nodes at 0, 7.5, 15, 22.5, 30 m (decimal stations)."""
    v = flexlv.example_vehicle("single_beam")
    return flexlv.fem_model(dataclasses.replace(v, parts=(dataclasses.replace(v.parts[0], n_elements=4),)))


@pytest.fixture(scope="module")
def ltm(beam):
    return load_transformation(beam, inputs=["main_lat"], n_modes=2, damping=0.05)


@pytest.fixture(scope="module")
def two():
    """The two-stage vehicle with 4 + 3 elements (no lumped payload, whose station is not a node then)."""
    v = flexlv.example_vehicle("two_part")
    parts = tuple(dataclasses.replace(p, n_elements=n, retained_modes=None) for p, n in zip(v.parts, (4, 3)))
    return flexlv.fem_model(dataclasses.replace(v, parts=parts, lumped_masses=()))


def _doc_label(q, part, z):
    """The documented label format, written out here: ``M_core_z10``, ``V_booster1_z3p5``."""
    return f"{q}_{part}_z{z:g}".replace(".", "p")


def _modal_eta_ddot(ltm, f, eta, eta_dot):
    """The modal equations of the retained modes: eta_ddot = Phi^T B f - 2 zeta omega eta_dot - omega^2 eta."""
    return ltm.modal_force @ f - ltm.damp[:, None] * eta_dot - ltm.freq_rad[:, None] ** 2 * eta


def _states_response(ltm, T, U, labels=None, input_labels=None, states=None):
    """A response with the modal states named as flexlv.plant's (optionally relabelled)."""
    sys = ltm.to_statespace()
    r = control.forced_response(sys, T, U, return_x=True)
    X = r.states if states is None else states
    return control.TimeResponseData(r.time, r.outputs, X, np.atleast_2d(U), issiso=False,
                                    state_labels=labels or sys.state_labels,
                                    input_labels=input_labels or sys.input_labels), r


# ------------------------------------------------------------------ LoadTransformation.index / select
def test_index_follows_the_documented_label_format(ltm):
    """Kills LoadTransformation.index _2.._6, _11.._13, _15.._19."""
    for k in range(ltm.n_loads):
        lab = _doc_label(ltm.quantity[k], ltm.part[k], ltm.z_m[k])
        assert ltm.labels[k] == lab
        got = ltm.index(lab)
        assert got.tolist() == [k] and got.dtype.kind == "i"
        # the docstring's "z10.5 is accepted for z10p5"
        assert ltm.index(f"{ltm.quantity[k]}_{ltm.part[k]}_z{ltm.z_m[k]:g}").tolist() == [k]
    rows = {(q, z): k for k, (q, z) in enumerate(zip(ltm.quantity, ltm.z_m))}
    assert ltm.index(["V_beam_z22.5", "M_beam_z7p5", "V_beam_z0"]).tolist() == [rows["V", 22.5], rows["M", 7.5],
                                                                                 rows["V", 0.0]]
    assert ltm.index(("M_beam_z7.5",)).tolist() == [rows["M", 7.5]]
    # no labels: an empty integer index, usable to index the matrices
    assert ltm.F[ltm.index([])].shape == (0, 1)
    with pytest.raises(FlexlvError, match="unknown load 'M_beam_z7P5'"):
        ltm.index("M_beam_z7P5")


def test_select_keeps_the_chosen_rows_and_everything_else(ltm):
    """Kills LoadTransformation.select _3, _9.._18, _20, _22.._25, _29.._41.

    Each selection is checked against the rows picked by label/quantity/part here, and the
    selected transformation's loads, quasi-static loads and load system against the full one's rows.
    """
    rng = np.random.default_rng(3)
    f, e2, e1, e0 = (rng.normal(size=(n, 4)) for n in (1, 2, 2, 2))
    full = ltm.loads(f, e2, e1, e0)
    full_ss = ltm.to_statespace().dcgain()

    def check(sel, rows):
        assert sel.labels == tuple(ltm.labels[k] for k in rows)
        assert sel.quantity == tuple(ltm.quantity[k] for k in rows)
        assert sel.part == tuple(ltm.part[k] for k in rows)
        assert np.array_equal(sel.z_m, ltm.z_m[rows])
        for name in ("method", "route", "model_method", "input_names", "mode_labels"):
            assert getattr(sel, name) == getattr(ltm, name), name
        for name in ("freq_rad", "damp", "modal_force"):
            assert np.array_equal(getattr(sel, name), getattr(ltm, name)), name
        # a matrix product of fewer rows may round differently (BLAS): observed 7.7e-18 of the largest load
        assert np.abs(sel.loads(f, e2, e1, e0) - full[rows]).max() <= 1e-16 * np.abs(full).max()
        qs = ltm.quasi_static([F_LAT])
        assert np.abs(sel.quasi_static([F_LAT]) - qs[rows]).max() <= 1e-16 * np.abs(qs).max()
        assert np.abs(sel.to_statespace().dcgain() - full_ss[rows]).max() <= 1e-15 * np.abs(full_ss).max()  # obs. 0

    q, z = np.array(ltm.quantity), ltm.z_m
    check(ltm.select(["V_beam_z22.5", "M_beam_z7p5"]), list(np.flatnonzero(((q == "M") & (z == 7.5))
                                                                          | ((q == "V") & (z == 22.5)))))
    check(ltm.select(["V_beam_z15"]), list(np.flatnonzero((q == "V") & (z == 15.0))))        # a single row
    check(ltm.select(quantity="M"), list(np.flatnonzero(q == "M")))
    check(ltm.select(part="beam"), list(range(ltm.n_loads)))
    check(ltm.select(quantity="V", part="beam"), list(np.flatnonzero(q == "V")))
    check(ltm.select(["M_beam_z0", "V_beam_z0", "M_beam_z30"], quantity="M"),
          list(np.flatnonzero((q == "M") & ((z == 0.0) | (z == 30.0)))))
    check(ltm.select(["M_beam_z0", "V_beam_z15"], part="beam"),
          list(np.flatnonzero(((q == "M") & (z == 0.0)) | ((q == "V") & (z == 15.0)))))
    with pytest.raises(FlexlvError, match="no load matches"):
        ltm.select(part="nose")
    with pytest.raises(FlexlvError, match="no load matches"):
        ltm.select(["M_beam_z0"], quantity="V")


def test_selected_quasi_static_loads_equal_the_free_beam_closed_form(beam, ltm):
    """A lateral force F at the base of the free-free uniform beam, in inertia relief (rotary inertia included).

    a(z) = F/m + alpha (z - L/2), alpha = -F L/2 / J; the loads above a cut z, d = L - z:
    V = mu (a(z) d + alpha d^2/2), M = mu (a(z) d^2/2 + alpha d^3/3) + rho I alpha d.
    Kills LoadTransformation.quasi_static and select mutants that change the rows or the modal data.
    """
    p = beam.vehicle.part("beam")
    L, mu, rhoI = p.length_m, p.density_kg_m3 * p.A_m2, p.density_kg_m3 * p.I_m4
    J = mu * L**3 / 12 + rhoI * L
    alpha = F_LAT * (0.0 - L / 2) / J
    sel = ltm.select(["V_beam_z0", "M_beam_z7.5", "V_beam_z7.5", "M_beam_z15"])
    got = sel.quasi_static([F_LAT])
    want = []
    for qq, z in zip(sel.quantity, sel.z_m):
        d, a = L - z, F_LAT / (mu * L) + alpha * (z - L / 2)
        want.append(mu * (a * d + alpha * d**2 / 2) if qq == "V" else mu * (a * d**2 / 2 + alpha * d**3 / 3) + rhoI * alpha * d)
    assert np.abs(got - want).max() <= 5e-16 * F_LAT * L     # observed 3.9e-17 of F L (MA: exact for a constant load)
    # two load cases at once (columns): the second twice the first
    two_cases = sel.quasi_static(np.array([[F_LAT, 2 * F_LAT]]))
    assert np.abs(two_cases - np.outer(want, [1.0, 2.0])).max() <= 1e-15 * F_LAT * L


# ------------------------------------------------------------------ LoadTransformation.loads / to_statespace / to_json
@pytest.mark.parametrize("name", ["eta_ddot", "eta_dot", "eta"])
def test_loads_shape_error_names_the_argument(ltm, name):
    """Kills LoadTransformation.loads _9.._14 (the argument's name in the message: our bad-input standard)."""
    with pytest.raises(FlexlvError, match=rf"^{name} must have shape \(2, 3\)"):
        ltm.loads(np.zeros((1, 3)), **{name: np.zeros((3, 3))})


def test_load_system_states_and_name_and_outputs_equal_loads_of_the_same_states(ltm):
    """Kills LoadTransformation.to_statespace _31, _39, _40, _47, _48, _51.

    The documented state names (flexlv.plant's), the documented default name, and y = C x + D u against
    LoadTransformation.loads of eta = x_1/omega, eta_dot = x_2 and eta_ddot from the modal equations.
    """
    sys = ltm.to_statespace()
    assert sys.state_labels == ["omega_eta_mode4", "omega_eta_mode5", "etadot_mode4", "etadot_mode5"]
    assert ltm.mode_labels == ("mode4", "mode5")
    assert sys.name == "loads_mode-acceleration"
    assert ltm.to_statespace("mine").name == "mine"
    rng = np.random.default_rng(5)
    x, u = rng.normal(size=(4, 3)), rng.normal(size=(1, 3)) * F_LAT
    eta, eta_dot = x[:2] / ltm.freq_rad[:, None], x[2:]
    y = sys.C @ x + sys.D @ u
    want = ltm.loads(u, _modal_eta_ddot(ltm, u, eta, eta_dot), eta_dot, eta)
    assert np.abs(y - want).max() <= 1e-14 * np.abs(want).max()   # observed 8.2e-16


def test_transformation_to_json_is_plain_json_of_the_attributes(ltm):
    """Kills LoadTransformation.to_json _1.._25 (its keys are the attribute names; plain JSON types)."""
    d = json.loads(json.dumps(ltm.to_json()))
    assert d == {"method": ltm.method, "route": ltm.route, "model_method": ltm.model_method,
                 "labels": list(ltm.labels), "input_names": list(ltm.input_names),
                 "mode_labels": list(ltm.mode_labels), "freq_rad": list(ltm.freq_rad),
                 "F": [list(r) for r in ltm.F], "acc": [list(r) for r in ltm.acc],
                 "vel": [list(r) for r in ltm.vel], "disp": [list(r) for r in ltm.disp]}
    assert d["method"] == "mode-acceleration" and d["route"] == "force-summation" and d["model_method"] == "fem"


# ------------------------------------------------------------------ LoadHistory methods (a hand-made history)
@pytest.fixture(scope="module")
def hist():
    # part "b" second, so that "the first part" is not also the second row's
    return LoadHistory(time_s=np.array([0.0, 0.5, 1.0]), labels=("M_a_z0", "M_b_z3", "V_a_z0", "M_a_z2p5"),
                       quantity=("M", "M", "V", "M"), part=("a", "b", "a", "a"), z_m=np.array([0.0, 3.0, 0.0, 2.5]),
                       values=np.array([[1.0, -3.0, 2.0], [0.0, 0.0, 0.0], [0.5, 0.2, -0.1], [-1.0, 4.0, -7.0]]),
                       method="mode-acceleration")


def test_history_peak_signal_diagram_and_json(hist):
    """Kills LoadHistory.peak _1.._7, .signal _6.._8, .diagram _1, _2, _4, _6, .to_json _1.._9 (values by hand)."""
    assert hist.peak() == {"M_a_z0": (-3.0, 0.5), "V_a_z0": (0.5, 0.0), "M_a_z2p5": (-7.0, 1.0),
                           "M_b_z3": (0.0, 0.0)}
    assert hist.signal("M_a_z2.5").tolist() == [-1.0, 4.0, -7.0]
    assert hist.signal("M_a_z2p5").tolist() == [-1.0, 4.0, -7.0]
    z, v = hist.diagram()                        # default: M along the first part, last sample
    assert z.tolist() == [0.0, 2.5] and v.tolist() == [2.0, -7.0]
    z, v = hist.diagram("M", "b", 0)
    assert z.tolist() == [3.0] and v.tolist() == [0.0]
    with pytest.raises(FlexlvError, match="no 'M' loads on part 'c'"):
        hist.diagram(part="c")
    assert json.loads(json.dumps(hist.to_json())) == {
        "method": "mode-acceleration", "time_s": [0.0, 0.5, 1.0], "labels": ["M_a_z0", "M_b_z3", "V_a_z0", "M_a_z2p5"],
        "values": [[1.0, -3.0, 2.0], [0.0, 0.0, 0.0], [0.5, 0.2, -0.1], [-1.0, 4.0, -7.0]]}


# ------------------------------------------------------------------ load_history from arrays
def test_history_from_arrays_follows_the_modal_equations(ltm):
    """Kills load_history _72, _74, _97, _132 and _history_forces _50, _53.

    The loads of given eta, eta_dot (eta_ddot from the modal equations written here, or given); a 1-D
    force is held constant; an integer time grid is kept as float seconds.
    """
    rng = np.random.default_rng(7)
    n_t = 4
    eta, eta_dot = rng.normal(size=(2, n_t)) * 1e-3, rng.normal(size=(2, n_t)) * 1e-2
    f = np.full((1, n_t), F_LAT)
    want = ltm.loads(f, _modal_eta_ddot(ltm, f, eta, eta_dot), eta_dot, eta)
    h = load_history(ltm, time=[0, 1, 2, 3], forces=np.array([F_LAT]), eta=eta, eta_dot=eta_dot)
    assert np.abs(h.values - want).max() <= 1e-15 * np.abs(want).max()   # observed 0
    assert h.time_s.dtype == np.float64 and h.time_s.tolist() == [0.0, 1.0, 2.0, 3.0]
    assert h.method == ltm.method and h.labels == ltm.labels
    # with eta_ddot given, eta_dot enters only through the damping force vel = acc * 2 zeta omega
    # (with eta_ddot from the modal equations the two eta_dot terms cancel)
    e2, e1 = rng.normal(size=(2, n_t)) * 1e2, rng.normal(size=(2, n_t)) * 10
    want2 = ltm.loads(f, e2, e1, eta)
    h2 = load_history(ltm, time=[0, 1, 2, 3], forces=f, eta=eta, eta_dot=e1, eta_ddot=e2)
    assert np.abs(h2.values - want2).max() <= 1e-15 * np.abs(want2).max()   # observed 0
    assert np.abs(want2 - ltm.loads(f, e2, None, eta)).max() > 1e-2 * np.abs(want2).max()   # eta_dot matters: 18 %


def test_history_bad_input_names_the_field(ltm):
    """Kills load_history _104.._107 and _history_forces _29 (mapping with an unknown input)."""
    T = [0.0, 1.0, 2.0]
    with pytest.raises(FlexlvError, match=r"^eta must have shape \(2, 3\)"):
        load_history(ltm, time=T, forces=np.zeros((1, 3)), eta=np.zeros((2, 2)))
    with pytest.raises(FlexlvError, match=r"^eta_dot must have shape \(2, 3\)"):
        load_history(ltm, time=T, forces=np.zeros((1, 3)), eta_dot=np.zeros((2, 2)))
    with pytest.raises(FlexlvError, match="unknown input.*'nope'"):
        load_history(ltm, time=T, forces={"nope": 1.0})


# ------------------------------------------------------------------ load_history from a response
def test_history_of_a_response_reads_the_named_states(ltm):
    """Kills load_history _4, _6 and _match_state _12 (a "." prefix, as in sys.state).

    Second route: python-control's simulation of ltm.to_statespace(); its outputs are the loads of the
    very states the history reads back by name.
    """
    T = np.arange(6)                                   # an integer time grid
    U = F_LAT * np.sin(np.arange(6.0))[None, :]
    resp, r = _states_response(ltm, T, U)
    h = load_history(ltm, resp)
    assert np.abs(h.values - r.outputs).max() <= 3e-15 * np.abs(r.outputs).max()   # observed 2.9e-16
    assert h.time_s.dtype == np.float64
    dotted, _ = _states_response(ltm, T, U, labels=[f"plant.{s}" for s in ltm.to_statespace().state_labels])
    assert np.array_equal(load_history(ltm, dotted).values, h.values)


def test_history_of_a_response_with_missing_or_ambiguous_states(ltm):
    """Kills load_history _28, _46, _49, _50 and _match_state _14, _16."""
    T = np.linspace(0.0, 1.0, 3)
    U = np.full((1, 3), F_LAT)
    X = np.zeros((4, 3))
    states = ["omega_eta_mode4", "omega_eta_mode5", "etadot_mode4", "etadot_mode5"]
    # a state named twice (two subsystems' prefixes): refuse to guess
    twice, _ = _states_response(ltm, T, U, labels=["a_omega_eta_mode4", "b_omega_eta_mode4"] + states[2:], states=X)
    with pytest.raises(FlexlvError, match="'omega_eta_mode4' appears 2 times"):
        load_history(ltm, twice)
    # mode5's states absent: the message names it
    part, _ = _states_response(ltm, T, U, labels=["omega_eta_mode4", "x1", "etadot_mode4", "x3"], states=X)
    with pytest.raises(FlexlvError, match=r"lacks the states of retained mode\(s\) mode5;"):
        load_history(ltm, part)
    # only the rates of mode4 missing
    no_rate, _ = _states_response(ltm, T, U, labels=states[:2] + ["x2", "etadot_mode5"], states=X)
    with pytest.raises(FlexlvError, match=r"retained mode\(s\) mode4;"):
        load_history(ltm, no_rate)
    # neither mode: both named
    none, _ = _states_response(ltm, T, U, labels=["x0", "x1", "x2", "x3"], states=X)
    with pytest.raises(FlexlvError, match=r"retained mode\(s\) mode4, mode5;"):
        load_history(ltm, none)
    # states without labels are not the plant's states
    bare = control.TimeResponseData(T, np.zeros((1, 3)), X, U, issiso=False)
    with pytest.raises(FlexlvError, match="the response has no states"):
        load_history(ltm, bare)


def test_history_of_a_response_without_the_input(ltm):
    """Kills _history_forces _23, _25: a response whose input is another signal."""
    T = np.linspace(0.0, 1.0, 3)
    U = np.full((1, 3), F_LAT)
    other, _ = _states_response(ltm, T, U, input_labels=["thrust"])
    with pytest.raises(FlexlvError, match="the response has no input.s. main_lat"):
        load_history(ltm, other)
    # given the force explicitly it works, and equals the same states' loads with the right input
    right, _ = _states_response(ltm, T, U)
    assert np.array_equal(load_history(ltm, other, forces={"main_lat": F_LAT}).values, load_history(ltm, right).values)


# ------------------------------------------------------------------ section_loads = load_transformation + load_history
def test_section_loads_passes_every_argument_on(two):
    """Kills section_loads _6.._8, _10, _12, _14.._19, _21, _23, _26.._28, _30, _33.._35.

    Against the documented composition, with every argument away from its default (each changes the result).
    """
    rng = np.random.default_rng(11)
    n_t = 3
    T = np.arange(n_t) * 0.1
    f = rng.normal(size=(1, n_t)) * F_LAT
    e0, e1, e2 = (rng.normal(size=(2, n_t)) for _ in range(3))
    kw = {"method": "mode-displacement", "n_modes": 2, "quantities": ("N", "M"), "inputs": ["S1_ax"], "damping": 0.1}
    ltm = load_transformation(two, parts="stage2", **kw)
    want = load_history(ltm, time=T, forces=f, eta=e0, eta_dot=e1, eta_ddot=e2)
    got = section_loads(two, parts="stage2", time=T, input_forces=f, eta=e0, eta_dot=e1, eta_ddot=e2, **kw)
    assert got.labels == want.labels == tuple(_doc_label(q, "stage2", z) for z in (20, 24, 28, 32) for q in "NM")
    assert got.method == "mode-displacement"
    assert np.array_equal(got.values, want.values) and np.abs(want.values).max() > 0
    # stations, and a response in place of the arrays
    st = [("stage1", 10.0), ("stage2", 24.0)]
    ltm_s = load_transformation(two, stations=st, n_modes=2, inputs=["S1_lat"], damping=0.1)
    resp, r = _states_response(ltm_s, T, f)
    got_s = section_loads(two, resp, stations=st, n_modes=2, inputs=["S1_lat"], damping=0.1)
    assert got_s.labels == ("M_stage1_z10", "V_stage1_z10", "M_stage2_z24", "V_stage2_z24")
    assert np.abs(got_s.values - r.outputs).max() <= 2e-15 * np.abs(r.outputs).max()   # observed 2.0e-16


def test_history_diagram_sample_out_of_range_names_the_field(hist):
    """Our bad-input standard: a sample index beyond the history (3 samples here) is a FlexlvError naming 'sample'.

    A bug the triage found (numpy's bare IndexError), fixed; this test failed on the old code.
    """
    for bad in (3, -4, 1.0, True):
        with pytest.raises(FlexlvError, match="sample"):
            hist.diagram("M", "a", bad)
    assert np.array_equal(hist.diagram("M", "a", -3)[1], hist.diagram("M", "a", 0)[1])
    assert np.array_equal(hist.diagram("M", "a", np.int64(1))[1], hist.diagram("M", "a", 1)[1])  # numpy ints index
