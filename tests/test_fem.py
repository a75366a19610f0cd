"""The assembled FE model of the paper's vehicle."""

import numpy as np
import pytest
import scipy.sparse as sp

import flexlv
from flexlv import FlexlvError


def test_paper_fem_size_and_rigid_modes(fem):
    assert fem.details["part_dofs"] == 264
    assert fem.n_dofs == 256
    assert fem.n_rigid == 3
    f = fem.frequencies(4)
    assert np.all(f[:3] == 0)
    # the paper's published Table 1 FEM value (independent); observed relative difference 2.6e-11
    assert f[3] == pytest.approx(6.257547462, rel=1e-9)


def test_matrices_symmetric_and_definite(fem):
    M, K = fem.M.toarray(), fem.K.toarray()
    assert sp.issparse(fem.M)
    assert np.abs(M - M.T).max() == 0 and np.abs(K - K.T).max() == 0
    assert np.linalg.eigvalsh(M).min() > 0
    ev = np.linalg.eigvalsh(K)
    assert ev.min() > -1e-9 * ev.max()
    assert np.sum(np.abs(ev) < 1e-9 * ev.max()) == 3


def test_total_mass_and_mass_centre_from_the_mass_matrix(vehicle, fem):
    # the FE mass matrix, not the vehicle arithmetic: rigid translations and pitch
    r = fem.parts.rigid_body_shapes()
    Mp = fem.parts.M
    total = r[:, 1] @ Mp @ r[:, 1]
    # hand sum rho A L with rho = 2710 exactly (docs/design.md)
    assert total == pytest.approx(2710.0 * (1.2177 * 55.0 + 2 * 0.5454 * 15.0), rel=1e-13)
    assert r[:, 0] @ Mp @ r[:, 0] == pytest.approx(total, rel=1e-13)
    # first moment of the transverse translation about z_cg vanishes at the mass centre
    assert abs(r[:, 2] @ Mp @ r[:, 1]) < 1e-9 * total
    z_shape = np.zeros_like(r[:, 1])
    z_shape[0::3] = np.concatenate([c.node_z for c in fem.parts.components])
    z_shape[2::3] = 1.0
    zcg = (z_shape @ Mp @ r[:, 1]) / total
    assert zcg == pytest.approx(vehicle.mass_centre_z_m, rel=1e-13)
    assert round(zcg, 2) == 23.57


def test_rigid_modes_are_physical_and_mass_normalised(fem):
    basis = fem.modal_analysis()
    T = basis.shapes[:, :3]
    assert basis.labels[:3] == ("rigid_axial", "rigid_transverse", "rigid_pitch")
    assert np.allclose(T.T @ fem.M @ T, np.eye(3), atol=1e-12)
    assert np.abs(fem.K @ T).max() < 1e-15 * abs(fem.K).max()
    # mass orthogonality of the whole basis
    Phi = basis.shapes
    assert np.allclose(Phi.T @ (fem.M @ Phi), np.eye(fem.n_dofs), atol=1e-9)
    # K Phi = M Phi Omega^2
    lam = basis.freq_rad**2
    resid = fem.K @ Phi - fem.M @ Phi * lam
    assert np.abs(resid).max() < 1e-7 * lam.max()


def test_joints_share_translations_not_rotations(fem):
    parts = fem.parts
    rng = np.random.default_rng(1)
    u = fem.part_displacements(rng.standard_normal(fem.n_dofs))
    for booster in ("booster1", "booster3"):
        for node in (1, 14):
            for comp in ("w", "u"):
                assert u[parts.global_idx(booster, node, comp)] == u[parts.global_idx("core", node, comp)]
            assert u[parts.global_idx(booster, node, "theta")] != u[parts.global_idx("core", node, "theta")]


def test_station_map_interpolates_between_nodes(fem):
    # a rigid pitch: w = phi (z - z_cg) exactly at any station, theta = phi
    T = fem.rigid_body_modes()
    q = T[:, 2]
    phi = (fem.output_matrix("theta", "nose") @ q)
    for z in (0.0, 3.3, 23.57, 40.25, 55.0):
        assert fem.output_matrix("w", z) @ q == pytest.approx(phi * (z - fem.vehicle.mass_centre_z_m), rel=1e-12)
    with pytest.raises(FlexlvError, match="outside the vehicle's main part 'core'"):
        fem.output_matrix("w", 56.0)
    with pytest.raises(FlexlvError, match="unknown station 'tail'.*valid stations"):
        fem.output_matrix("w", "tail")


def test_engine_load_map(fem):
    B, names = fem.engine_loads()
    assert names == ("F1_lat", "F1_ax", "F2_lat", "F2_ax", "F3_lat", "F3_ax")
    r = fem.parts.rigid_body_shapes()
    Bp, _ = fem.parts.engine_loads()
    # a unit lateral force at z = 0 does unit work on the transverse translation
    # and -z_cg on the pitch (moment arm)
    assert r[:, 1] @ Bp[:, 2] == 1.0
    assert r[:, 2] @ Bp[:, 2] == pytest.approx(-fem.vehicle.mass_centre_z_m)
    assert r[:, 0] @ Bp[:, 3] == 1.0


def test_too_many_modes_is_a_clear_error(fem):
    with pytest.raises(FlexlvError, match="asked for 300 modes but the fem model has only 256 DoFs"):
        fem.frequencies(300)


def test_sparse_eigensolver_agrees_with_dense(vehicle):
    import flexlv.model as model_mod
    # 1021 DoFs, just above DENSE_LIMIT: shift-invert Lanczos.  (The 12x mesh, 3061 DoFs, made the dense reference
    # solve take 6.6 s of the suite's budget for nothing more: the route chosen is the same.)
    fem = flexlv.fem_model(vehicle.refined(4))
    assert fem.n_dofs > model_mod.DENSE_LIMIT
    f_sparse = fem.frequencies(12)
    import scipy.linalg as sla
    lam = sla.eigh(fem.K.toarray(), fem.M.toarray(), eigvals_only=True, subset_by_index=[0, 11])
    f_ref = np.sqrt(np.maximum(lam, 0)) / (2 * np.pi)
    assert np.all(f_sparse[:3] == 0)
    # both routes are limited by the refined stiffness' round-off (~eps * omega2_scale)
    assert np.allclose(f_sparse[3:], f_ref[3:], rtol=1e-6)
    # and refinement lowers the frequencies (nested Ritz spaces)
    assert np.all(f_sparse[3:] <= flexlv.fem_model(vehicle).frequencies(12)[3:] * (1 + 1e-7))
