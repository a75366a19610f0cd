"""Eigen-solution checks: residual bound, M-orthogonality, Sturm count, and the solvers' own use of them."""

import ast
import pathlib

import numpy as np
import pytest
import scipy.linalg as sla

import flexlv
from flexlv import FlexlvError
from flexlv.eigen import (EIGENVALUE_RTOL, dense_modes, relative_residuals, sparse_lowest_modes, split_rigid,
                          sturm_count, verify_modes, omega2_scale)

SRC = pathlib.Path(flexlv.__file__).parent


@pytest.fixture(scope="module")
def fem_modes(fem):
    basis = fem.modal_analysis()
    return fem, basis.freq_rad**2, basis.shapes, basis.n_rigid


def test_checks_pass_on_the_paper_fem(fem_modes):
    fem, lam, vec, n_rigid = fem_modes
    check = verify_modes(fem.K, fem.M, lam, vec, n_rigid, "paper FEM")
    # observed: max eta 8.0e-12 over all 256 modes, orthogonality 2.0e-15
    assert check.residual.max() < 1e-10
    assert check.orthogonality < 2e-14
    assert np.all(check.residual[:3] == 0)  # rigid modes are exact shapes, not residual-checked


def test_residual_equals_the_eigenvalue_error_of_an_exact_mode(fem_modes):
    """For an exact mode phi and a wrong omega^2 = lam (1 + d), r = -d lam M phi, so eta = |d| exactly."""
    fem, lam, vec, n_rigid = fem_modes
    sel = [0, 1, 2, 3]
    wrong = lam[sel].copy()
    wrong[3] *= 1 + 1e-3
    eta = relative_residuals(fem.K, fem.M, wrong, vec[:, sel], n_rigid)
    assert eta[3] == pytest.approx(1e-3, rel=1e-6)
    with pytest.raises(FlexlvError, match=r"mode 4 .*relative residual 1\.0e-03 > the accepted"):
        verify_modes(fem.K, fem.M, wrong, vec[:, sel], n_rigid, "perturbed")


def test_a_perturbed_vector_is_refused(fem_modes):
    fem, lam, vec, n_rigid = fem_modes
    x = vec[:, 3] + 0.01 * vec[:, 4]
    x /= np.sqrt(x @ (fem.M @ x))
    V = np.column_stack([vec[:, :3], x])
    rq = x @ (fem.K @ x)  # the Rayleigh quotient: the best omega^2 for this vector
    lam_x = np.concatenate([lam[:3], [rq]])
    # mixing in 1 % of mode 5 (omega^2 7.4x larger) gives eta ~ 0.01 (lam5 / lam4 - 1) / sqrt(lam5 / lam4)
    ratio = lam[4] / lam[3]
    eta = relative_residuals(fem.K, fem.M, lam_x, V, n_rigid)[3]
    assert eta == pytest.approx(0.01 * (ratio - 1) / np.sqrt(ratio), rel=0.02)
    with pytest.raises(FlexlvError, match="energy-norm relative residual"):
        verify_modes(fem.K, fem.M, lam_x, V, n_rigid, "perturbed")


def test_lost_orthogonality_is_refused(fem_modes):
    fem, lam, vec, n_rigid = fem_modes
    V = vec[:, :6].copy()
    V[:, 5] += 1e-4 * V[:, 4]
    with pytest.raises(FlexlvError, match=r"not mass-orthonormal \(max \|Phi\^T M Phi - I\| = 1\.0e-04"):
        verify_modes(fem.K, fem.M, lam[:6], V, n_rigid, "bent")


def test_sturm_count_on_the_dense_paper_fem(fem_modes):
    fem, lam, vec, n_rigid = fem_modes
    # reference: a second route, the eigenvalues of the dense pencil from LAPACK directly
    ref = sla.eigh(fem.K.toarray(), fem.M.toarray(), eigvals_only=True)
    K, M = fem.K.toarray(), fem.M.toarray()
    for k in (3, 4, 10, 30, 100):
        sigma = 0.5 * (ref[k - 1] + ref[k])
        assert sturm_count(K, M, sigma) == k == np.sum(lam < sigma)
    assert sturm_count(K, M, -1.0) == 0


def test_sturm_count_on_a_refined_sparse_model(vehicle):
    fem = flexlv.fem_model(vehicle.refined(10))  # 2551 DoFs: the sparse route
    K, M = fem.K, fem.M
    lam, vec = sparse_lowest_modes(K, M, 15)
    for k in (4, 8, 14):
        sigma = 0.5 * (lam[k - 1] + lam[k])
        assert sturm_count(K, M, sigma) == k
    # a solver that skipped mode 6 is caught
    lam, vec, n_rigid = split_rigid(lam, vec, M, fem.rigid_body_modes(), 1e-12 * omega2_scale(K, M))
    keep = [i for i in range(14) if i != 5]
    with pytest.raises(FlexlvError, match=r"Sturm count 13 eigenvalues .* found 12: it skipped 1 mode"):
        verify_modes(K, M, lam[keep[:-1]], vec[:, keep[:-1]], n_rigid, "skipping solver", lam_next=lam[keep[-1]])
    # the same modes without the gap pass, with the count recorded
    check = verify_modes(K, M, lam[:13], vec[:, :13], n_rigid, "refined", lam_next=lam[13])
    assert check.sturm_count == 13


def test_dense_modes_split_blocks_like_the_full_solve(fem):
    lam, _ = dense_modes(fem.K, fem.M)
    ref = sla.eigh(fem.K.toarray(), fem.M.toarray(), eigvals_only=True)
    assert np.allclose(lam[3:], ref[3:], rtol=1e-10)


def test_model_refuses_an_inaccurate_solution(vehicle, monkeypatch):
    """A tolerance tighter than the round-off of the 30x mesh (eta 5.9e-7 observed) makes its modes refused."""
    import importlib
    model_mod = importlib.import_module("flexlv.model")
    fem = flexlv.fem_model(vehicle.refined(30))
    real = model_mod.verify_modes
    monkeypatch.setattr(model_mod, "verify_modes", lambda *a, **k: real(*a, **{**k, "rtol": 1e-8}))
    with pytest.raises(FlexlvError, match=r"fem model \(7651 DoFs\): mode 4 .*relative residual"):
        fem.frequencies(8)
    assert EIGENVALUE_RTOL == 1e-4


def _imports(path):
    tree = ast.parse(path.read_text())
    return tree, [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]


MINE = ["model.py", "eigen.py", "limits.py", "damping.py", "threads.py", *(f"cms/{p.name}" for p in (SRC / "cms").glob("*.py"))]


def test_no_private_imports_in_the_dynamics_modules():
    # scoped to the eigen/model/cms modules (issue 13's whole-package check belongs with the lead)
    offenders = []
    for path in (SRC / m for m in MINE):
        _, nodes = _imports(path)
        for n in nodes:
            if isinstance(n, ast.ImportFrom):
                offenders += [f"{path.relative_to(SRC)}: from {n.module} import {a.name}"
                              for a in n.names if a.name.startswith("_") and a.name != "__version__"]
    assert offenders == []


def test_model_does_not_import_fem_at_run_time():
    """fem.assembly may import flexlv.model at top level: model imports flexlv.fem only for type checking."""
    tree, _ = _imports(SRC / "model.py")
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert not any("fem" in (n.module or "") for n in top if isinstance(n, ast.ImportFrom))
    assert not any("fem" in a.name for n in top if isinstance(n, ast.Import) for a in n.names)
