"""Component mode synthesis: the three methods against the FEM, invariants and limits."""

import numpy as np
import pytest
import scipy.linalg as sla

import flexlv
from flexlv import FlexlvError
from flexlv.cms import method_names, reduce
from flexlv.cms.common import component_free_modes, residual_flexibility
from flexlv.cms.double_compatible import largest_admissible_retained
from flexlv.fem.assembly import PartsFE

N_COMPARE = 30


def test_sizes_at_the_papers_retained_modes(reduced):
    assert reduced["double-compatible"].n_dofs == 76
    assert reduced["free-interface"].n_dofs == 68  # 76 - 8 interface constraints
    assert reduced["fixed-interface"].n_dofs == 80  # 76 fixed-interface modes + 4 interface DoFs
    for m in reduced.values():
        assert m.retained_modes == {"booster1": 10, "core": 56, "booster3": 10}


@pytest.mark.parametrize("method", method_names())
def test_reduced_matrices_symmetric_definite_three_rigid_modes(reduced, method):
    r = reduced[method]
    assert np.array_equal(r.M, r.M.T) and np.array_equal(r.K, r.K.T)
    assert np.linalg.eigvalsh(r.M).min() > 0
    lam = sla.eigvalsh(r.K, r.M)
    assert np.sum(lam < 1e-9 * lam.max()) == 3 and lam.min() > -1e-9 * lam.max()
    assert r.n_rigid == 3
    assert r.modal_analysis().labels[:3] == ("rigid_axial", "rigid_transverse", "rigid_pitch")


@pytest.mark.parametrize("method", method_names())
def test_recovery_satisfies_joint_compatibility_exactly(reduced, method):
    r = reduced[method]
    C = r.parts.constraint_matrix()
    assert np.abs(C @ r.recovery).max() < 1e-12 * np.abs(r.recovery).max()


@pytest.mark.parametrize("method", method_names())
def test_rayleigh_ritz_upper_bound(fem, reduced, method):
    f0 = fem.frequencies(N_COMPARE)
    f = reduced[method].frequencies(N_COMPARE)
    assert np.all(f[3:] >= f0[3:] * (1 - 1e-9))


def test_double_compatible_beats_free_interface_over_first_thirty(fem, reduced):
    f0 = fem.frequencies(N_COMPARE)[3:]
    err = {m: np.abs(reduced[m].frequencies(N_COMPARE)[3:] / f0 - 1) for m in method_names()}
    assert err["double-compatible"].max() < err["free-interface"].max() / 100
    assert np.all(err["double-compatible"] <= err["free-interface"] + 1e-12)
    # regression pins of this implementation's own results (not published values):
    assert err["double-compatible"].max() == pytest.approx(7.313e-5, rel=0.01)  # the published column itself: mode 21, 198.7450271 / 198.7304932 - 1
    assert err["free-interface"].max() == pytest.approx(5.64e-2, rel=0.01)
    assert err["fixed-interface"].max() == pytest.approx(1.82e-3, rel=0.01)


@pytest.mark.parametrize("method", ["free-interface", "fixed-interface"])
def test_all_modes_retained_reproduce_the_fem(vehicle, fem, method):
    if method == "free-interface":
        keep = {p.name: p.n_dofs for p in vehicle.parts}
    else:  # every fixed-interface mode: n_dofs minus the 4 interface DoFs
        keep = {p.name: p.n_dofs - 4 for p in vehicle.parts}
    r = reduce(vehicle, method, keep=keep)
    assert r.n_dofs == 256
    f0 = fem.frequencies()
    f = r.frequencies()
    assert np.allclose(f[3:], f0[3:], rtol=1e-9)


def test_double_compatible_converges_to_round_off_at_its_largest_set(vehicle, fem):
    cap = largest_admissible_retained(PartsFE(vehicle))
    assert cap == {"booster1": 32, "core": 114, "booster3": 32}  # regression pin, see docstring
    f0 = fem.frequencies(N_COMPARE)[3:]
    errs = []
    for frac in (0.2, 1 / 3, 0.5, 0.6, 1.0):
        keep = {p.name: min(round(frac * p.n_dofs), cap[p.name]) for p in vehicle.parts}
        f = reduce(vehicle, "double-compatible", keep=keep).frequencies(N_COMPARE)[3:]
        errs.append(np.abs(f / f0 - 1).max())
    assert all(b < a for a, b in zip(errs, errs[1:]))  # falls steadily
    assert errs[-1] < 1e-9  # round-off at the largest admissible set
    # one mode more and B Psi_d is singular
    with pytest.raises(FlexlvError, match=r"booster1.*singular.*keep at most 32"):
        reduce(vehicle, "double-compatible", keep={"booster1": 33})


def test_general_synthesis_equals_the_papers_explicit_equations(vehicle, reduced):
    """Eqs. (18)-(25) written out for the three-body case of the paper."""
    parts = PartsFE(vehicle)
    Phi, Psi, B = [], [], []
    Bp, _ = parts.engine_loads()
    for i, comp in enumerate(parts.components):
        modes = component_free_modes(comp, comp.part.retained_modes)
        J = parts.interface_dofs(i)
        Phi.append(modes.shapes)
        Psi.append(residual_flexibility(comp, modes, J))
        B.append(J)
    inv = np.linalg.inv
    B1P1, B2P2, B3P3 = (Psi[i][B[i]] for i in range(3))
    B1F1, B2F2, B3F3 = (Phi[i][B[i]] for i in range(3))
    # interface DoFs are listed node by node (w, u) for every part: same order on both sides
    Pi2 = inv(B1P1) @ B2P2 + np.eye(4) + inv(B3P3) @ B2P2
    D2 = inv(Pi2) @ np.hstack([inv(B1P1) @ B1F1, -(inv(B1P1) + inv(B3P3)) @ B2F2, inv(B3P3) @ B3F3])
    n1, n2, n3 = (p.shape[1] for p in Phi)
    D1 = np.hstack([-inv(B1P1) @ B1F1, inv(B1P1) @ B2F2, np.zeros((4, n3))]) + inv(B1P1) @ B2P2 @ D2
    D3 = np.hstack([np.zeros((4, n1)), inv(B3P3) @ B2F2, -inv(B3P3) @ B3F3]) + inv(B3P3) @ B2P2 @ D2
    nq = n1 + n2 + n3
    E = lambda a, b: np.eye(nq)[a:b]  # selects p_ik from q
    S = np.vstack([E(0, n1), D1, E(n1, n1 + n2), D2, E(n1 + n2, nq), D3])  # Eq. (24)
    blocks = [np.hstack([Phi[i], Psi[i]]) for i in range(3)]
    Mbar = sla.block_diag(*[b.T @ parts.components[i].M @ b for i, b in enumerate(blocks)])
    Kbar = sla.block_diag(*[b.T @ parts.components[i].K @ b for i, b in enumerate(blocks)])
    Bbar = np.vstack([blocks[i].T @ Bp[parts.part_slice(i)] for i in range(3)])
    M, K, Bq = S.T @ Mbar @ S, S.T @ Kbar @ S, S.T @ Bbar  # Eq. (25)
    dc = reduced["double-compatible"]
    assert np.allclose(dc.M, M, rtol=0, atol=1e-10 * np.abs(M).max())
    assert np.allclose(dc.K, K, rtol=0, atol=1e-10 * np.abs(K).max())
    assert np.allclose(dc.B, Bq, rtol=0, atol=1e-10 * np.abs(Bq).max())
    # the interface forces of the paper balance (Eq. 20): Delta1 + Delta2 + Delta3 = 0
    assert np.abs(D1 + D2 + D3).max() < 1e-9 * np.abs(D2).max()


def test_residual_flexibility_static_route_equals_deleted_modes(vehicle):
    from flexlv.cms.common import ComponentModes
    parts = PartsFE(vehicle)
    comp = parts.components[1]
    J = parts.interface_dofs(1)
    modes = component_free_modes(comp, 56)
    dense = residual_flexibility(comp, modes, J)
    static = residual_flexibility(comp, ComponentModes(modes.lam, modes.shapes, modes.n_rigid), J)
    # the static route subtracts the retained modes' flexibility from the total elastic
    # flexibility (~1e3 larger here): about three digits cancel
    assert np.allclose(static, dense, rtol=0, atol=1e-6 * np.abs(dense).max())


def test_cutoff_frequency_selects_modes(vehicle):
    r = reduce(vehicle, "double-compatible", cutoff_hz=300.0)
    assert all(k >= 3 for k in r.retained_modes.values())
    parts = PartsFE(vehicle)
    for i, comp in enumerate(parts.components):
        m = component_free_modes(comp, comp.n_dofs)
        k = r.retained_modes[comp.part.name]
        f = np.sqrt(m.lam) / (2 * np.pi)
        assert f[k - 1] <= 300.0 < f[k]


@pytest.mark.parametrize("kwargs,match", [
    (dict(method="double-compatible", keep={"core": 200}), "cannot keep 200 modes of part 'core': it has only 168"),
    (dict(method="free-interface", keep=0), "keep at least 1 mode"),
    (dict(method="double-compatible", keep={"booster1": 2}), "keep at least its 3 rigid modes"),
    (dict(method="double-compatible", keep={"core": 150}), "core.*singular.*keep at most 114"),
    (dict(method="guyan"), "unknown reduction method 'guyan'"),
    (dict(method="fixed-interface", keep={"booster1": 45}), "with its 4 interface DoFs fixed it has 44"),
    (dict(method="free-interface", keep={"stage": 4}), "unknown part 'stage'"),
])
def test_bad_retained_sets_are_clear_errors(vehicle, kwargs, match):
    with pytest.raises(FlexlvError, match=match):
        reduce(vehicle, **kwargs)


def test_any_number_of_parts_and_joints(tmp_path):
    """Five parts, hinges and rigid joints at different stations: every method still synthesises."""
    text = flexlv.PAPER_VEHICLE_FILE.read_text()
    pod = """
[[parts]]
name = "{name}"
length_m = 8.0
n_elements = 8
E_Pa = 72.0e9
A_m2 = 0.2
I_m4 = 0.05
density_kg_m3 = 2710.0
z_bottom_m = 20.0
retained_modes = 8
"""
    joint = """
[[joints]]
parts = ["{name}", "core"]
z_m = {z}
type = "{kind}"
"""
    extra = pod.format(name="pod2") + pod.format(name="pod4") + "".join(
        joint.format(name=n, z=z, kind=k) for n, z, k in
        (("pod2", 21.0, "rigid"), ("pod2", 27.0, "hinge"), ("pod4", 21.0, "hinge"), ("pod4", 27.0, "hinge")))
    text = text.replace("[trajectory]", extra + "\n[trajectory]")
    path = tmp_path / "five.toml"
    path.write_text(text)
    v = flexlv.Vehicle.from_toml(path)
    fem = flexlv.fem_model(v)
    assert fem.n_dofs == 264 + 2 * 27 - 8 - (3 + 2 + 2 + 2)
    assert fem.n_rigid == 3
    f0 = fem.frequencies(20)
    for method, size in (("double-compatible", 92), ("free-interface", 92 - 17), ("fixed-interface", None)):
        r = reduce(v, method)
        assert r.n_rigid == 3
        if size is not None:
            assert r.n_dofs == size
        f = r.frequencies(20)
        assert np.all(f[3:] >= f0[3:] * (1 - 1e-9))
        if method == "double-compatible":
            # observed 2.5e-6 (the synthesis error of the pods' 8 modes); ~10x margin
            assert np.abs(f[3:] / f0[3:] - 1).max() < 2.5e-5


def _limit_of(vehicle, keep):
    with pytest.raises(FlexlvError) as exc:
        reduce(vehicle, "double-compatible", keep=keep)
    msg = str(exc.value)
    m = __import__("re").search(r"keep at most (\d+) modes", msg)
    assert m, msg
    return int(m.group(1)), msg


@pytest.mark.parametrize("part,ask", [("core", 150), ("core", 166), ("booster1", 40)])
def test_double_compatible_limit_message_keeps_its_word(vehicle, part, ask):
    """The count the refusal names is admissible, one more is refused, and the message is coherent."""
    limit, msg = _limit_of(vehicle, {part: ask})
    assert "reciprocal condition -" not in msg  # a condition number is never negative
    reduce(vehicle, "double-compatible", keep={part: limit})
    again, _ = _limit_of(vehicle, {part: limit + 1})
    assert again == limit


def test_double_compatible_limit_on_the_static_route(vehicle, monkeypatch):
    """Forced onto the large-part route (Lanczos modes, static residual flexibility), the limit is the dense one."""
    import importlib
    common = importlib.import_module("flexlv.cms.common")
    dc = importlib.import_module("flexlv.cms.double_compatible")  # the module (the package re-exports the function)
    monkeypatch.setattr(common, "DENSE_LIMIT", 100)
    monkeypatch.setattr(dc, "DENSE_LIMIT", 100)
    limit, msg = _limit_of(vehicle, {"core": 150})
    assert limit == 114  # the dense route's limit (test above), reached by a second computation
    assert "reciprocal condition -" not in msg
    reduce(vehicle, "double-compatible", keep={"core": limit})
    assert _limit_of(vehicle, {"core": limit + 1})[0] == limit
