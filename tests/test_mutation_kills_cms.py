"""Tests that kill surviving mutants of flexlv.cms (issue 16, item 5; docs/mutation.md).

Each checks an independent reference: for a vehicle of one part (no joints) every method keeps exact free-free
modes, so its frequencies are the FEM's and the Euler-Bernoulli free-free closed form's; the free-interface size
rule (retained modes minus the 8 joint equalities of the paper vehicle); and the documented registry rules.
"""

import numpy as np
import pytest

import flexlv
from flexlv.cms import reduce
from flexlv.cms.reduce import build_model
from flexlv.cms.registry import get_method, register, unregister
from flexlv.errors import FlexlvError
from flexlv.fem.assembly import PartsFE

BEAM = flexlv.Vehicle("beam", (flexlv.Part("beam", 10.0, 20, 70e9, 0.01, 1e-5, 2700.0),))


@pytest.mark.parametrize("method", ["free-interface", "fixed-interface"])
def test_a_single_part_reduces_to_its_free_free_modes(method):
    # no joint: no interface DoF and no constraint, so both methods keep the part's free-free modes, whose
    # frequencies are the FEM's (exact eigenvectors) and, for the first bending mode, the free-free closed form
    # (beta L = 4.7300, Euler-Bernoulli; the FEM's rotary inertia lowers it by ~1e-5 at this slenderness)
    red = reduce(BEAM, method, keep=8)
    fem = flexlv.fem_model(BEAM)
    f_red, f_fem = red.frequencies(8), fem.frequencies(8)
    np.testing.assert_allclose(f_red[3:], f_fem[3:], rtol=1e-9)  # observed ~1e-13
    p = BEAM.parts[0]
    f1 = 4.730040745**2 / (2 * np.pi * p.length_m**2) * np.sqrt(p.E_Pa * p.I_m4 / (p.density_kg_m3 * p.A_m2))
    bending = [f for f in f_red[3:] if abs(f / f1 - 1) < 0.01]
    assert bending and bending[0] == pytest.approx(f1, rel=1e-3)
    assert red.n_dofs == 8


def test_free_interface_size_rule_and_labels():
    # the paper vehicle's joints are 8 independent equalities (PartsFE.constraint_matrix): the model has the
    # retained modes less 8 coordinates, labelled free-interface:1..n
    v = flexlv.paper_vehicle()
    red = reduce(v, "free-interface", keep=10)
    n_parts = len(v.parts)
    assert PartsFE(v).constraint_matrix().shape[0] == 8
    assert red.n_dofs == 10 * n_parts - 8
    assert red.details["independent_constraints"] == 8
    assert "size_rule" in red.details and red.details["retained_modes"] == {p.name: 10 for p in v.parts}
    assert red.coordinate_labels == tuple(f"free-interface:{k}" for k in range(1, red.n_dofs + 1))


def test_too_few_free_modes_name_the_method():
    with pytest.raises(FlexlvError, match="for the free-interface method"):
        reduce(flexlv.paper_vehicle(), "free-interface", keep=2)


def test_retained_mode_bounds_of_the_methods():
    parts = PartsFE(flexlv.paper_vehicle())
    names = [c.part.name for c in parts.components]
    # free-interface: at least the 3 rigid modes; fixed-interface: at least 1, at most the internal DoFs
    assert get_method("free-interface").min_retained(parts) == dict.fromkeys(names, 3)
    fixed = get_method("fixed-interface")
    assert fixed.min_retained(parts) == dict.fromkeys(names, 1)
    assert fixed.max_retained(parts) == {c.part.name: c.n_dofs - parts.interface_dofs(i).size
                                         for i, c in enumerate(parts.components)}
    # booster1: 16 nodes x 3 DoFs, its w and u held at the two joints (z = 1 m, 14 m)
    assert fixed.max_retained(parts)["booster1"] == 16 * 3 - 4
    assert repr(get_method("free-interface")) == f"<{type(get_method('free-interface')).__name__} 'free-interface'>"


def test_build_model_passes_method_keep_and_cutoff():
    v = flexlv.paper_vehicle()
    a = build_model(v, "free-interface", keep=6)
    assert a.method == "free-interface" and a.n_dofs == reduce(v, "free-interface", keep=6).n_dofs
    b = build_model(v, "fixed-interface", cutoff_hz=40.0)
    assert b.n_dofs == reduce(v, "fixed-interface", cutoff_hz=40.0).n_dofs
    assert b.n_dofs != reduce(v, "fixed-interface").n_dofs
    for kw in ({"keep": 3}, {"cutoff_hz": 10.0}):
        with pytest.raises(FlexlvError, match="not to fem"):
            build_model(v, "fem", **kw)


def test_register_refuses_bad_names_and_unregister_unknown():
    base = type(get_method("free-interface"))

    class Nameless(base):
        pass

    for bad in (5, "", "fem", "a,b"):
        obj = Nameless()
        Nameless.name = bad
        with pytest.raises(FlexlvError, match="non-empty name"):
            register(obj)
    with pytest.raises(FlexlvError):
        unregister("no-such-method")

    from flexlv.cms.base import SynthesisMethod

    class NoName(SynthesisMethod):  # name is only annotated on the base class: the instance has none
        def recovery(self, parts, retained):
            raise AssertionError("never built")

    with pytest.raises(FlexlvError, match="non-empty name"):
        register(NoName())

    class Custom(NoName):
        name = "custom-for-test"

    register(Custom())
    assert get_method("custom-for-test").name == "custom-for-test"
    unregister("custom-for-test")
    with pytest.raises(FlexlvError):
        get_method("custom-for-test")


def test_fixed_interface_errors_name_the_part_and_the_method():
    v = flexlv.paper_vehicle()
    with pytest.raises(FlexlvError, match="keeps no fixed-interface mode of part 'booster1'"):
        reduce(v, "fixed-interface", cutoff_hz=1e-3)
    with pytest.raises(FlexlvError, match="cannot keep 45 fixed-interface modes of part 'booster1'"):
        reduce(v, "fixed-interface", keep=45)  # 48 DoFs, 44 internal


def test_a_single_part_with_too_few_modes_names_the_fixed_interface_method():
    with pytest.raises(FlexlvError, match="for the fixed-interface method"):
        reduce(BEAM, "fixed-interface", keep=2)


def test_elastic_flexibility_solves_the_relieved_load_with_a_round_off_error_estimate():
    # K x = (I - M Phi_r Phi_r^T) F with x M-orthogonal to the rigid modes (documented), and the one-step
    # refinement's error estimate is a finite round-off number: observed 4e-22 against |x| 6e-10 (booster)
    from flexlv.cms.common import elastic_flexibility, retained_free_modes
    pf = PartsFE(flexlv.paper_vehicle())
    comp, J = pf.components[0], pf.interface_dofs(0)
    modes = retained_free_modes(comp, 10, "free-interface")
    x, err = elastic_flexibility(comp, modes, J)
    K, M, Pr = comp.K.toarray(), comp.M.toarray(), modes.shapes[:, :3]
    F = np.zeros((comp.n_dofs, J.size))
    F[J, np.arange(J.size)] = 1.0
    np.testing.assert_allclose(K @ x, F - M @ Pr @ Pr.T @ F, atol=1e-10)  # observed 2e-13
    assert np.abs(Pr.T @ M @ x).max() < 1e-18  # observed 2e-23
    assert np.isfinite(err) and 0.0 <= err < 1e-9 * np.abs(x[J]).max()


def test_double_compatible_limit_is_where_reduce_starts_refusing():
    # second route: largest_admissible_retained's count per part is accepted by reduce, one more is refused
    from flexlv.cms.double_compatible import largest_admissible_retained
    v = flexlv.paper_vehicle()
    limits = largest_admissible_retained(PartsFE(v))
    assert set(limits) == {p.name for p in v.parts}
    for part, k in limits.items():
        keep = {p.name: 3 for p in v.parts}
        keep[part] = k
        assert reduce(v, "double-compatible", keep=keep).details["retained_modes"][part] == k
        keep[part] = k + 1
        with pytest.raises(FlexlvError, match=f"part '{part}': keeping {k + 1} modes"):
            reduce(v, "double-compatible", keep=keep)


def test_fixed_interface_modes_refuse_a_solver_that_skips_a_mode(monkeypatch):
    # fault injection: an eigen-solver that loses the second fixed-interface mode must be caught by the Sturm
    # count against the next eigenvalue (eigen.verify_modes), not accepted
    from flexlv.cms import common
    true_dense = common.dense_modes

    def skipping(K, M):
        lam, vec = true_dense(K, M)
        return np.delete(lam, 1), np.delete(vec, 1, axis=1)

    monkeypatch.setattr(common, "dense_modes", skipping)
    pf = PartsFE(flexlv.paper_vehicle())
    with pytest.raises(FlexlvError, match="Sturm count .* skipped 1 mode"):
        common.fixed_interface_modes(pf.components[0], pf.interface_dofs(0), 5)


def test_fixed_interface_modes_of_a_large_part_by_the_sparse_route():
    # a core of 385 elements (1158 DoFs > DENSE_LIMIT) takes the sparse route; second route: scipy's dense eigh
    # of K_ii, M_ii, and the constraint modes solve K_ii Psi = -K_ib
    import dataclasses

    import scipy.linalg as sla

    from flexlv.cms.common import fixed_interface_modes
    v = flexlv.paper_vehicle()
    fine = dataclasses.replace(v, parts=tuple(dataclasses.replace(p, n_elements=385) if p.name == "core" else p
                                              for p in v.parts))
    pf = PartsFE(fine)
    i = pf.part_idx("core")
    comp, J = pf.components[i], pf.interface_dofs(i)
    assert comp.n_dofs > 1000
    internal, lam, Phi, Psi = fixed_interface_modes(comp, J, 5)
    K, M = comp.K.toarray(), comp.M.toarray()
    ii = np.ix_(internal, internal)
    ref = sla.eigh(K[ii], M[ii], eigvals_only=True, subset_by_index=[0, 4])
    # observed 2.6e-6 on the first mode: the dense solve's round-off at condition ~(L/h)^4 ~ 2e10
    np.testing.assert_allclose(lam, ref, rtol=2e-5)
    assert Phi.shape == (internal.size, 5) and Psi.shape == (internal.size, J.size)
    np.testing.assert_allclose(Phi.T @ M[ii] @ Phi, np.eye(5), atol=1e-9)
    assert np.abs(K[ii] @ Psi + K[np.ix_(internal, J)]).max() < 1e-12 * np.abs(K).max()  # observed 9e-16


@pytest.mark.parametrize("subset", [[3], [4], [42], [3, 4]])
@pytest.mark.parametrize("solver_sign", ["as computed", "positive round-off"])
def test_fixed_interface_modes_refuse_a_part_its_interface_does_not_restrain(monkeypatch, subset, solver_sign):
    # independent reference: holding fewer than the 3 DoFs of a joint that stop translation and rotation leaves
    # a rigid motion r with K_ii r = 0 (checked here on the FE matrices), so the fixed-interface spectrum starts
    # at omega^2 = 0 up to round-off (observed |lam_0| ~ 2e-8 against a scale of 7e8 (rad/s)^2), and the guard
    # must refuse the part whichever sign the solver's round-off takes (a solver returning |lam| is one
    # whose round-off comes out positive)
    from flexlv.cms import common
    true_dense = common.dense_modes
    if solver_sign == "positive round-off":
        def positive(K, M):
            lam, vec = true_dense(K, M)
            return np.abs(lam), vec

        monkeypatch.setattr(common, "dense_modes", positive)
    pf = PartsFE(flexlv.paper_vehicle())
    comp, J = pf.components[0], pf.interface_dofs(0)
    boundary = np.asarray(subset)
    internal = np.setdiff1d(np.arange(comp.n_dofs), boundary)
    K = comp.K.toarray()[np.ix_(internal, internal)]
    assert np.linalg.matrix_rank(K, tol=1e-9 * np.abs(K).max()) < internal.size   # a rigid motion is left
    with pytest.raises(FlexlvError, match="part 'booster1' is not restrained by its interface DoFs"):
        common.fixed_interface_modes(comp, boundary, 5)
    internal, lam, _Phi, _Psi = common.fixed_interface_modes(comp, J, 5)   # the real joint restrains it
    assert lam[0] > 1e3


def test_fixed_interface_modes_check_the_first_modes_residual(monkeypatch):
    # fault injection: a solver whose first eigenvalue is 1 % off (its mode shape exact, so still M-orthonormal
    # and ascending) must fail the residual check of mode 1: a fixed-interface part has no rigid mode to skip
    from flexlv.cms import common
    true_dense = common.dense_modes

    def off(K, M):
        lam, vec = true_dense(K, M)
        lam = lam.copy()
        lam[0] *= 1.01
        return lam, vec

    monkeypatch.setattr(common, "dense_modes", off)
    pf = PartsFE(flexlv.paper_vehicle())
    with pytest.raises(FlexlvError, match=r"mode 1 \(omega\^2 = .*relative residual"):
        common.fixed_interface_modes(pf.components[0], pf.interface_dofs(0), 5)


def _admissible_count_by_definition(lam, phi_J, x_J, n_rigid):
    # second route for double_compatible._largest_admissible_static: B Psi_d(k) formed afresh for every k from
    # its definition x_J - sum_{n_rigid <= j < k} phi_j phi_j^T / lam_j, admissible when positive definite with
    # reciprocal condition > 1e-12 and smallest eigenvalue > 10 x the round-off floor max(1e3 eps max|x_J|,
    # max|x_J - x_J^T|) (the documented SINGULAR_RCOND, ROUNDOFF_MARGIN and _static_noise)
    floor = max(1e3 * np.finfo(float).eps * np.abs(x_J).max(), np.abs(x_J - x_J.T).max())
    for k in range(lam.size, n_rigid - 1, -1):
        G = x_J - sum((np.outer(phi_J[:, j], phi_J[:, j]) / lam[j] for j in range(n_rigid, k)),
                      np.zeros_like(x_J))
        ev = np.linalg.eigvalsh(0.5 * (G + G.T))
        if ev[-1] > 0 and ev[0] > 1e-12 * ev[-1] and ev[0] > 10 * floor:
            return k
    return 0


e1, e2 = np.array([1.0, 0.0]), np.array([0.0, 1.0])


@pytest.mark.parametrize("case, expected", [
    # the retained modes move only the first interface DoF: B Psi_d is singular for every k
    ((np.array([0.0, 1.0, 2.0]), np.column_stack([e2, e1, e1]), np.diag([1.5, 0.0])), 0),
    # only the rigid modes alone leave both interface DoFs flexible: k = n_rigid = 1
    ((np.array([0.0, 1.0, 2.0]), np.column_stack([e1, e1, e2]), np.diag([1.0, 0.5])), 1),
    # the last mode adds 1e-14 m/N (below the round-off floor): k = 3 is refused, k = 2 admissible
    ((np.array([0.0, 1.0, 2.0, 1e14]), np.column_stack([e1, e1, e2, e2]), np.diag([2.0, 0.5 + 1e-14])), 2),
    # every retained mode can be kept: the flexibility they leave out is positive definite
    ((np.array([0.0, 1.0, 2.0]), np.column_stack([e1, e1, e2]), np.diag([2.0, 1.0])), 3),
])
def test_largest_admissible_static_count_is_the_definitions(case, expected):
    import flexlv.cms.double_compatible as dc
    lam, phi_J, x_J = case
    assert _admissible_count_by_definition(lam, phi_J, x_J, 1) == expected   # the cases mean what they say
    assert dc._largest_admissible_static(lam, phi_J, x_J, 1) == expected


def test_resolve_retained_follows_its_documented_rules():
    # reference: resolve_retained's docstring (counts in [1, n_dofs], integers not bools, positive cut-offs in Hz
    # given as one number or per part, default = the file's retained_modes, else a third of the part's DoFs)
    import dataclasses

    from flexlv.cms.common import resolve_retained
    v = flexlv.paper_vehicle()
    pf = PartsFE(v)
    names = v.part_names
    assert resolve_retained(pf, 1, None) == {n: 1 for n in names}            # 1 is the smallest count
    assert resolve_retained(pf, None, 0.5) == {n: ("cutoff", 0.5) for n in names}   # below 1 Hz is positive
    per_part = {n: 10.0 + i for i, n in enumerate(names)}
    assert resolve_retained(pf, None, per_part) == {n: ("cutoff", per_part[n]) for n in names}
    for bad in (0.0, -1.0, True, "50"):
        with pytest.raises(FlexlvError, match="cutoff_hz for part .* must be a positive frequency"):
            resolve_retained(pf, None, bad)
    for bad in (0, True, 2.0):
        with pytest.raises(FlexlvError, match="retained modes for part"):
            resolve_retained(pf, bad, None)
    bare = dataclasses.replace(v, parts=tuple(dataclasses.replace(p, retained_modes=None) for p in v.parts))
    assert resolve_retained(PartsFE(bare), None, None) == {p.name: p.n_dofs // 3 for p in bare.parts}


def test_a_cut_off_between_the_first_two_fixed_interface_frequencies_keeps_one_mode():
    # reference: scipy's eigh of the part's K_ii, M_ii with its joint DoFs held; a cut-off halfway between the
    # first two fixed-interface frequencies keeps exactly one mode of that part
    import scipy.linalg as sla

    from flexlv.cms.common import component_free_modes
    v = flexlv.paper_vehicle()
    pf = PartsFE(v)
    comp, J = pf.components[0], pf.interface_dofs(0)
    internal = np.setdiff1d(np.arange(comp.n_dofs), J)
    K, M = comp.K.toarray(), comp.M.toarray()
    f = np.sqrt(sla.eigh(K[np.ix_(internal, internal)], M[np.ix_(internal, internal)], eigvals_only=True,
                         subset_by_index=[0, 1])) / (2 * np.pi)
    cut = {n: 1e4 for n in v.part_names}
    cut[comp.part.name] = float(f.mean())
    model = reduce(v, "fixed-interface", cutoff_hz=cut)
    assert model.details["retained_modes"][comp.part.name] == 1
    # free-free: a cut-off of 0.1 Hz keeps the 3 rigid modes (0 Hz) and no elastic one (the first is far above)
    assert component_free_modes(comp, ("cutoff", 0.1)).lam.size == 3


def test_reduce_fem_is_the_assembled_fe_model_and_the_default_is_double_compatible():
    # reference: reduce's docstring: "fem" returns the assembled FE model (the paper vehicle's 264 part DoFs less
    # the 8 joint equalities = 256), the same as build_model(v, "fem"); the default method gives the paper's
    # double-compatible size 76
    v = flexlv.paper_vehicle()
    fem = reduce(v, "fem")
    ref = build_model(v, "fem")
    assert fem.n_dofs == ref.n_dofs == 264 - 8
    np.testing.assert_allclose(fem.frequencies(10), ref.frequencies(10), rtol=1e-12)
    assert reduce(v).n_dofs == 76


def test_a_free_free_cut_off_that_keeps_nothing_names_the_part():
    from flexlv.cms.common import component_free_modes
    pf = PartsFE(flexlv.paper_vehicle())
    # every free-free frequency is >= 0 Hz (the rigid modes are 0 Hz), so a negative cut-off keeps none
    with pytest.raises(FlexlvError, match="cut-off -1 Hz keeps no free-free mode of part 'booster1'"):
        component_free_modes(pf.components[0], ("cutoff", -1.0))


def test_free_free_modes_of_a_large_part_refuse_a_solver_that_skips_a_mode(monkeypatch):
    # fault injection on the sparse route (a 385-element core, 1158 DoFs > DENSE_LIMIT): a shift-invert solver
    # that loses the 5th mode (the 2nd elastic one) must be caught by the Sturm count against the next computed
    # eigenvalue, which needs the one extra mode asked of the solver
    import dataclasses

    from flexlv.cms import common
    v = flexlv.paper_vehicle()
    fine = dataclasses.replace(v, parts=tuple(dataclasses.replace(p, n_elements=385) if p.name == "core" else p
                                              for p in v.parts))
    pf = PartsFE(fine)
    comp = pf.components[pf.part_idx("core")]
    assert comp.n_dofs > 1000
    true_sparse = common.sparse_lowest_modes

    def skipping(K, M, k, **kw):
        lam, vec = true_sparse(K, M, k + 1, **kw)
        return np.delete(lam, 4), np.delete(vec, 4, axis=1)

    monkeypatch.setattr(common, "sparse_lowest_modes", skipping)
    with pytest.raises(FlexlvError, match="Sturm count .* skipped 1 mode"):
        common.component_free_modes(comp, 6)


@pytest.mark.parametrize("option", [{"keep": 5}, {"cutoff_hz": 50.0}])
def test_reduce_fem_refuses_a_retained_mode_option(option):
    # reference: build_model's documented rule, which reduce("fem") hands on: keep and cutoff_hz are not for "fem"
    with pytest.raises(FlexlvError, match="apply to the reduction methods, not to fem"):
        reduce(flexlv.paper_vehicle(), "fem", **option)


# ---------------------------------------------------------------------------------------------------------------
# The last 83 survivors of the full run (DoubleCompatible and FixedInterface recoveries, the refusal messages of
# the double-compatible method, the sparse route of the fixed-interface modes, residual flexibility, _spectrum).

def _fine_core_vehicle():
    # the paper vehicle with a 385-element core (1158 DoFs > DENSE_LIMIT): the core takes the sparse routes
    import dataclasses
    v = flexlv.paper_vehicle()
    return dataclasses.replace(v, parts=tuple(dataclasses.replace(p, n_elements=385) if p.name == "core" else p
                                              for p in v.parts))


@pytest.fixture(scope="module")
def fine_core():
    pf = PartsFE(_fine_core_vehicle())
    i = pf.part_idx("core")
    assert pf.components[i].n_dofs > 1000
    return pf, pf.components[i], pf.interface_dofs(i)


@pytest.fixture(scope="module")
def booster_spectrum():
    # second route for every double-compatible check on booster1: scipy's dense eigh of the free-free part, and
    # B Psi_d(k) = Phi_d[J] Lambda_d^-1 Phi_d[J]^T of its deleted modes k..n-1 (the paper's Eq. 11 at the joints)
    import scipy.linalg as sla
    pf = PartsFE(flexlv.paper_vehicle())
    comp, J = pf.components[0], pf.interface_dofs(0)
    lam, Phi = sla.eigh(comp.K.toarray(), comp.M.toarray())

    def bpsi(k):
        return (Phi[J, k:] / lam[k:]) @ Phi[J, k:].T

    return pf, comp, J, lam, Phi, bpsi


def test_spectrum_is_that_of_the_symmetric_part_and_admissibility_is_strict():
    # closed forms: the symmetric part of D + A (A antisymmetric) is D; the documented rule is strict ("above"):
    # a reciprocal condition of exactly SINGULAR_RCOND, or a smallest eigenvalue of exactly ROUNDOFF_MARGIN x the
    # noise, is refused
    import flexlv.cms.double_compatible as dc
    A = np.array([[0.0, 3.0, -1.0], [-3.0, 0.0, 2.0], [1.0, -2.0, 0.0]])
    assert dc._spectrum(np.diag([1.0, 2.0, 4.0]) + A) == (1.0, 4.0)
    assert dc._spectrum(np.diag([1e-12, 1.0])) == (1e-12, 1.0)  # exact: the eigenvalues of a diagonal
    assert dc.SINGULAR_RCOND == 1e-12 and dc.ROUNDOFF_MARGIN == 10.0
    assert not dc._admissible(np.diag([1e-12, 1.0]))
    assert dc._admissible(np.diag([2e-12, 1.0]))
    assert not dc._admissible(np.diag([1.0, 2.0]), noise=0.1)  # 10 x 0.1 == 1.0 exactly
    assert dc._admissible(np.diag([1.0, 2.0]), noise=0.09)
    assert not dc._admissible(np.zeros((2, 2))) and not dc._admissible(-np.eye(2))


def test_residual_flexibility_of_none_and_of_one_deleted_mode(booster_spectrum):
    # second route: with every mode kept the residual flexibility is zero; with one deleted it is that mode's
    # phi phi_J^T / lam (the top eigenpair of scipy's eigh; the sign of phi cancels)
    from flexlv.cms.common import component_free_modes, residual_flexibility
    _pf, comp, J, lam, Phi, _ = booster_spectrum
    n = comp.n_dofs
    zero = residual_flexibility(comp, component_free_modes(comp, n), J)
    assert zero.shape == (n, J.size) and not zero.any()
    one = residual_flexibility(comp, component_free_modes(comp, n - 1), J)
    ref = np.outer(Phi[:, -1], Phi[J, -1]) / lam[-1]
    np.testing.assert_allclose(one, ref, rtol=0, atol=1e-9 * np.abs(ref).max())  # observed ~1e-16 relative
    with pytest.raises(FlexlvError, match="part 'booster1': the residual flexibility needs its 3 rigid modes"):
        residual_flexibility(comp, component_free_modes(comp, 2), J)


def test_double_compatible_labels_details_and_method_name():
    # the documented coordinates: each part's kept free-free modes, its 3 rigid modes first (free-free beam),
    # numbered from 1 within the part; details name the retained modes, the size rule and the size
    v = flexlv.paper_vehicle()
    keep = {"booster1": 4, "core": 5, "booster3": 3}
    red = reduce(v, "double-compatible", keep=keep)
    expected = []
    for name, k in keep.items():
        expected += [f"{name}:rigid{j}" for j in (1, 2, 3)] + [f"{name}:mode{j}" for j in range(4, k + 1)]
    assert red.coordinate_labels == tuple(expected)
    assert red.n_dofs == 12 and red.details["dofs"] == 12
    assert red.details["retained_modes"] == keep and red.details["size_rule"]
    with pytest.raises(FlexlvError, match="for the double-compatible method"):
        reduce(v, "double-compatible", keep=2)


def test_fixed_interface_labels_and_details():
    # module docstring: kept fixed-interface modes plus the 4 independent interface DoFs (the w and u of the two
    # joint stations, each shared by the three parts), labelled part:fixed_mode1.. and interface:<a joint DoF>
    v = flexlv.paper_vehicle()
    keep = {"booster1": 2, "core": 3, "booster3": 1}
    red = reduce(v, "fixed-interface", keep=keep)
    pf = red.parts
    modal = [f"{n}:fixed_mode{j}" for n, k in keep.items() for j in range(1, k + 1)]
    assert red.coordinate_labels[:6] == tuple(modal)
    interface = red.coordinate_labels[6:]
    dof_labels = pf.dof_labels()
    joint_dofs = {dof_labels[int(pf.offsets[i]) + j] for i in range(len(v.parts)) for j in pf.interface_dofs(i)}
    assert len(interface) == 4 and all(lb.startswith("interface:") and lb[10:] in joint_dofs for lb in interface)
    assert red.n_dofs == 10 and red.details["dofs"] == 10 and red.details["interface_dofs"] == 4
    assert red.details["retained_modes"] == keep and red.details["size_rule"]


def test_double_compatible_on_a_single_part_keeps_its_free_free_modes():
    # no joint: no interface force to eliminate, R = Phi_k; the frequencies are the FEM's (observed ~1e-13)
    red = reduce(BEAM, "double-compatible", keep=8)
    np.testing.assert_allclose(red.frequencies(8)[3:], flexlv.fem_model(BEAM).frequencies(8)[3:], rtol=1e-9)


def test_too_many_modes_leave_fewer_deleted_modes_than_interface_dofs(booster_spectrum, monkeypatch):
    # booster1: 48 DoFs, 4 interface DoFs.  Keeping 45 leaves 3 deleted modes for 4 DoFs: refused by counting,
    # with the limit 32 (the second route: B Psi_d(32) is the last non-singular one, reciprocal condition 4e-2,
    # B Psi_d(33) has 4e-17).  Keeping 44 leaves 4: counted fine, refused by the spectrum.
    import flexlv.cms.double_compatible as dc
    _pf, comp, _J, _lam, _Phi, bpsi = booster_spectrum
    rc = [np.linalg.eigvalsh(bpsi(k)) for k in (32, 33)]
    assert rc[0][0] / rc[0][-1] > 1e-2 and rc[1][0] / rc[1][-1] < 1e-12
    v = flexlv.paper_vehicle()
    with pytest.raises(FlexlvError, match=r"part 'booster1': keeping 45 of 48 modes leaves 3 deleted modes for 4 "
                                          r"interface DoFs, .*; keep at most 32 modes of this part$"):
        reduce(v, "double-compatible", keep={"booster1": 45})
    with pytest.raises(FlexlvError, match=r"part 'booster1': keeping 44 modes makes the residual flexibility B Psi_d "
                                          r"at its 4 interface DoFs inadmissible: it is singular .*; keep at most 32 "):
        reduce(v, "double-compatible", keep={"booster1": 44})
    # dense means at most DENSE_LIMIT DoFs (largest_admissible_retained's docstring); a larger part gets the
    # counting bound n_dofs - n_interface + 1 = 45 instead of the exact limit
    monkeypatch.setattr(dc, "DENSE_LIMIT", comp.n_dofs)
    with pytest.raises(FlexlvError, match="keep at most 32 modes of this part$"):
        reduce(v, "double-compatible", keep={"booster1": 45})
    monkeypatch.setattr(dc, "DENSE_LIMIT", comp.n_dofs - 1)
    with pytest.raises(FlexlvError, match=r"keep fewer than 45 modes of this part \(an upper bound"):
        reduce(v, "double-compatible", keep={"booster1": 45})


def test_the_limit_of_a_small_part_is_found_beside_a_large_part():
    # a vehicle whose core is large (1158 DoFs, where largest_admissible_retained cannot go): booster1's refusal
    # still names its own limit, 32, the same as on the paper's mesh (booster1 is unchanged)
    v = _fine_core_vehicle()
    with pytest.raises(FlexlvError, match="leaves 3 deleted modes .*; keep at most 32 modes of this part$"):
        reduce(v, "double-compatible", keep={"booster1": 45, "core": 20})
    with pytest.raises(FlexlvError, match="keeping 33 modes makes .* inadmissible: .*; keep at most 32 modes"):
        reduce(v, "double-compatible", keep={"booster1": 33, "core": 20})


def _number(pattern, text):
    import re
    hit = re.search(pattern, text)
    assert hit, text
    return [float(g) for g in hit.groups()]


@pytest.mark.parametrize("floor, limit", [(2e-11, 3), (1e-10, 0)])
def test_refusal_reports_the_spectrum_and_the_largest_count(booster_spectrum, monkeypatch, floor, limit):
    # fault injection: a stricter admissibility (smallest eigenvalue of B Psi_d above `floor` m/N as well) makes
    # keep=10 inadmissible.  The message must report B Psi_d(10)'s spectrum (second route: 2.51e-12 to 8.53e-12
    # m/N, reciprocal condition 0.294) and the largest count the same rule admits, from the second route's
    # spectra of every count (lambda_min(3) = 4.1e-11, lambda_min(4) = 6.1e-12): 3 for 2e-11, none for 1e-10
    import flexlv.cms.double_compatible as dc
    _pf, comp, J, _lam, _Phi, bpsi = booster_spectrum
    ev = {k: np.linalg.eigvalsh(bpsi(k)) for k in range(3, comp.n_dofs - J.size + 1)}
    ok = [k for k, e in ev.items() if e[0] > floor and e[0] > 1e-12 * e[-1]]
    assert max(ok, default=0) == limit
    true_admissible = dc._admissible
    monkeypatch.setattr(dc, "_admissible", lambda B, noise=0.0: true_admissible(B, noise)
                        and np.linalg.eigvalsh(0.5 * (B + B.T))[0] > floor)
    with pytest.raises(FlexlvError) as info:
        reduce(flexlv.paper_vehicle(), "double-compatible", keep={"booster1": 10})
    msg = str(info.value)
    rcond, lo, hi = _number(r"is singular \(reciprocal condition (\S+), eigenvalues (\S+) to (\S+) m/N\)", msg)
    lo_ref, hi_ref = ev[10][0], ev[10][-1]
    np.testing.assert_allclose([lo, hi], [lo_ref, hi_ref], rtol=5e-3)  # printed to 3 digits
    assert rcond == pytest.approx(lo_ref / hi_ref, rel=0.02)            # printed to 2 digits
    if limit:
        assert msg.endswith(f"; keep at most {limit} modes of this part")
    else:
        assert msg.endswith("; no retained count works for this part on this mesh; use a coarser mesh "
                            "(smaller --refine or n_elements) or another method")


def _static_route(monkeypatch):
    # booster1 forced onto the static (large-part) route: its modes without the deleted ones, as the sparse
    # solver returns them, so that B Psi_d = x_J - (retained elastic flexibility), the same matrix in exact
    # arithmetic as the dense route's sum over the deleted modes
    import dataclasses

    import flexlv.cms.double_compatible as dc
    true_retained = dc.retained_free_modes
    monkeypatch.setattr(dc, "retained_free_modes", lambda *a: dataclasses.replace(
        true_retained(*a), deleted_lam=None, deleted_shapes=None))
    return dc


def test_static_route_refusal_is_structural_with_the_dense_limit(booster_spectrum, monkeypatch):
    # one mode above the limit: B Psi_d(33) is singular (second route: reciprocal condition 4e-17, largest
    # eigenvalue 8.5e-13 m/N, far above the static solve's error 4e-22 m/N), so the refusal must call it singular,
    # not lost in round-off, and the static route's limit is the dense route's 32
    _pf, _comp, _J, _lam, _Phi, bpsi = booster_spectrum
    _static_route(monkeypatch)
    with pytest.raises(FlexlvError) as info:
        reduce(flexlv.paper_vehicle(), "double-compatible", keep={"booster1": 33})
    msg = str(info.value)
    assert "inadmissible: it is singular (reciprocal condition" in msg and msg.endswith("keep at most 32 modes of "
                                                                                        "this part")
    _, hi = _number(r"eigenvalues (\S+) to (\S+) m/N", msg)
    assert hi == pytest.approx(np.linalg.eigvalsh(bpsi(33))[-1], rel=5e-3)


def test_static_route_refusal_within_the_solve_error_is_lost_in_round_off(booster_spectrum, monkeypatch):
    # fault injection: a static solve whose error estimate (1e-12 m/N, as on a very fine mesh) is within
    # ROUNDOFF_MARGIN of B Psi_d(33)'s largest eigenvalue (8.5e-13 m/N): the refusal must say lost in round-off
    import flexlv.cms.double_compatible as dc
    _static_route(monkeypatch)
    true_elastic = dc.elastic_flexibility
    monkeypatch.setattr(dc, "elastic_flexibility", lambda *a: (true_elastic(*a)[0], 1e-12))
    with pytest.raises(FlexlvError, match=r"inadmissible: it is lost in round-off \(eigenvalues .* m/N against an "
                                          r"estimated error 1.0e-12 m/N of the static solve on this mesh\)"):
        reduce(flexlv.paper_vehicle(), "double-compatible", keep={"booster1": 33})


def test_fixed_interface_modes_of_a_large_part_check_the_sparse_solution(fine_core, monkeypatch):
    # fault injection on the sparse route: (a) a solver that loses the 2nd mode is caught by the Sturm count
    # against the extra mode asked for, in a message naming the part; (b) a solver that returns no extra mode
    # (documented: it returns at most n - 1) gives the same modes, unchecked by Sturm; (c) a first eigenvalue 1 %
    # off (shape exact) fails the residual check of mode 1 (a held part has no rigid mode to skip)
    from flexlv.cms import common
    _pf, comp, J = fine_core
    true_sparse = common.sparse_lowest_modes
    ref = common.fixed_interface_modes(comp, J, 3)

    def skipping(K, M, k, n_extra=0):
        lam, vec = true_sparse(K, M, k + 1, n_extra)
        return np.delete(lam, 1), np.delete(vec, 1, axis=1)

    def no_extra(K, M, k, n_extra=0):
        return true_sparse(K, M, k)

    def first_off(K, M, k, n_extra=0):
        lam, vec = true_sparse(K, M, k, n_extra)
        return np.r_[1.01 * lam[0], lam[1:]], vec

    monkeypatch.setattr(common, "sparse_lowest_modes", skipping)
    with pytest.raises(FlexlvError, match=r"fixed-interface modes of part 'core' \(\d+ DoFs\): Sturm count .* "
                                          r"skipped 1 mode"):
        common.fixed_interface_modes(comp, J, 3)
    monkeypatch.setattr(common, "sparse_lowest_modes", no_extra)
    _internal, lam, _Phi, _Psi = common.fixed_interface_modes(comp, J, 3)
    np.testing.assert_array_equal(lam, ref[1])
    monkeypatch.setattr(common, "sparse_lowest_modes", first_off)
    with pytest.raises(FlexlvError, match=r"fixed-interface modes of part 'core' .*: mode 1 \(omega\^2"):
        common.fixed_interface_modes(comp, J, 3)
