"""Refined meshes: sparse assembly, Lanczos component modes, static residual flexibility."""

import numpy as np
import pytest
import scipy.sparse as sp

import flexlv
from flexlv.cms.common import component_free_modes
from flexlv.fem.assembly import PartsFE
from flexlv.model import DENSE_LIMIT


@pytest.fixture(scope="module")
def fine100(vehicle):
    v = vehicle.refined(100)
    return v, flexlv.reduce(v, "double-compatible"), flexlv.fem_model(v)


def test_refined_models_are_sparse_and_sized(fine100):
    v, dc, fem = fine100
    assert sum(p.n_dofs for p in v.parts) == 25509 and fem.n_dofs == 25501
    assert sp.issparse(fem.M) and sp.issparse(fem.K)
    assert dc.n_dofs == 76 and dc.retained_modes == {"booster1": 10, "core": 56, "booster3": 10}
    parts = PartsFE(v)
    assert all(c.n_dofs > DENSE_LIMIT for c in parts.components)  # every part takes the sparse route


def test_refined_reduction_follows_the_refined_fem(vehicle, fine100):
    _, dc, fem = fine100
    f_dc, f_fem = dc.frequencies(13)[3:], fem.frequencies(13)[3:]
    # round-off of the 100x mesh is ~1e-5 (README): the reduction agrees with the refined FEM to that level
    assert np.all(np.abs(f_dc / f_fem - 1) < 5e-5)
    # the reduction follows the refinement: where the coarse mesh's discretisation error is large
    # (the axial modes, linear bar elements: 1.1e-4 and 5.5e-4 here) the reduced model moves with the FEM
    f1 = flexlv.fem_model(vehicle).frequencies(13)[3:]
    moved = np.abs(f_fem / f1 - 1) > 5e-5
    assert moved.sum() >= 2
    assert np.all(np.abs(f_dc / f_fem - 1)[moved] < 0.01 * np.abs(f_fem / f1 - 1)[moved])


def test_sparse_component_modes_match_dense(vehicle):
    # a part just above the dense limit, solved both ways
    v = vehicle.refined(7)  # core: 386 nodes, 1158 DoFs
    comp = PartsFE(v).components[1]
    assert comp.n_dofs > DENSE_LIMIT
    sparse = component_free_modes(comp, 20)
    import scipy.linalg as sla
    lam = sla.eigh(comp.K.toarray(), comp.M.toarray(), eigvals_only=True, subset_by_index=[0, 19])
    assert sparse.n_rigid == 3 and np.all(sparse.lam[:3] == 0)
    assert np.allclose(sparse.lam[3:], lam[3:], rtol=1e-7)
    Phi = sparse.shapes
    assert np.allclose(Phi.T @ (comp.M @ Phi), np.eye(20), atol=1e-8)


def test_refined_fem_frequencies_decrease_with_refinement(vehicle):
    f = [flexlv.fem_model(vehicle.refined(k)).frequencies(8)[3:] for k in (1, 2, 4)]
    # nested Ritz spaces: each refinement lowers every frequency (to round-off)
    assert np.all(f[1] <= f[0] * (1 + 1e-9)) and np.all(f[2] <= f[1] * (1 + 1e-9))


# ---------------------------------------------------------------- fine meshes: right or refused
import dataclasses
import subprocess
import sys

from flexlv import FlexlvError
from flexlv.limits import check_mesh, mesh_estimate


@pytest.fixture(scope="module")
def converged_f1(vehicle):
    """First elastic frequency of the converged FE model: Richardson extrapolation (h^4) of the 1x and 2x meshes.

    Both meshes are far from round-off (eta ~1e-11), and their difference is 2.9e-8 relative,
    so the extrapolated value is converged to ~1e-11 for this vehicle's density.
    """
    f1, f2 = (flexlv.fem_model(vehicle.refined(k)).frequencies(4)[3] for k in (1, 2))
    return f2 + (f2 - f1) / 15


def test_an_accepted_refinement_is_within_1e4_of_the_converged_value(vehicle, fine100, converged_f1):
    # the coarse mesh against the paper's published FEM value (its density rounds the printed masses:
    # 2710.06 here, so 6e-6 relative; H1's exact 2710 brings it to ~1e-10)
    assert flexlv.fem_model(vehicle).frequencies(4)[3] == pytest.approx(6.257547462, rel=1e-5)
    _, dc, fem = fine100
    check_mesh(fem.vehicle)  # accepted
    # observed 3.6e-6 (FEM) and ~3e-6 (double-compatible) at 100x; the promise is 1e-4
    assert abs(fem.frequencies(8)[3] / converged_f1 - 1) < 1e-4
    assert abs(dc.frequencies(8)[3] / converged_f1 - 1) < 1e-4


def test_check_mesh_boundary_follows_the_measurements(vehicle):
    """Accepted where the measured error is small, refused from where it reached 1e-4.

    regression pin of the calibration (limits.C_ROUNDOFF): measured first-mode errors 3.6e-6 at 100x,
    3.3e-6 at 120x, 1.3e-4 at 150x, 2.9e-3 at 500x (benchmarks/run.py --accuracy prints the table).
    """
    assert mesh_estimate(vehicle.refined(100)).predicted_residual < 1e-4
    for k in (150, 500, 1000):
        with pytest.raises(FlexlvError, match=r"too fine to solve accurately.*core"):
            check_mesh(vehicle.refined(k))


def test_huge_meshes_are_refused_before_assembly(vehicle, monkeypatch):
    core = vehicle.part("core")
    # beyond the description's own limit (MAX_ELEMENTS per part): refused when the part is built
    with pytest.raises(FlexlvError, match=r"n_elements.*5500000 is more than 1000000 elements"):
        dataclasses.replace(vehicle, parts=tuple(
            dataclasses.replace(p, n_elements=5_500_000) if p.name == "core" else p for p in vehicle.parts))
    # within it but far too fine: refused by the estimate, before any assembly
    huge = dataclasses.replace(vehicle, parts=tuple(
        dataclasses.replace(p, n_elements=550_000) if p.name == "core" else p for p in vehicle.parts))
    est = mesh_estimate(huge)
    assert est.n_dofs == 3 * (550_001 + 2 * 16) and est.memory_bytes > 3e9
    with pytest.raises(FlexlvError, match=r"too large for this machine: .* GiB|too fine"):
        check_mesh(huge)
    with pytest.raises(FlexlvError, match="too large for this machine|too fine"):
        flexlv.reduce(huge, "double-compatible")  # refused before any assembly (no time for one here)
    with pytest.raises(FlexlvError, match="too large for this machine|too fine"):
        flexlv.fem_model(huge)
    # the memory limit on its own: a machine with 10 MiB free refuses even the 30x mesh
    import importlib
    limits = importlib.import_module("flexlv.limits")
    monkeypatch.setattr(limits, "available_memory_bytes", lambda: 10 * 2**20)
    with pytest.raises(FlexlvError, match=r"7659 DoFs need about 2\d MiB .* only 10 MiB is available"):
        check_mesh(vehicle.refined(30))
    assert core.n_elements == 55


def test_cli_refuses_refine_1000_in_one_line():
    r = subprocess.run([sys.executable, "-m", "flexlv", "modes", "--refine", "1000", "-n", "5"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("flexlv: error: ") and "too fine" in lines[0]
