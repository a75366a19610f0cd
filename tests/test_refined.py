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
