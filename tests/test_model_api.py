"""Model API: reduce(vehicle, "fem"), .B of every model, damping_matrix, the BLAS thread policy."""

import numpy as np
import pytest
import scipy.sparse as sp

import flexlv
from flexlv import FlexlvError
from flexlv.cms import model_names, reduce
from flexlv.damping import Rayleigh
from flexlv import threads


@pytest.fixture(scope="module")
def models(vehicle, fem, reduced):
    return {"fem": fem, **reduced}


def test_reduce_fem_is_the_fem(vehicle, fem):
    r = reduce(vehicle, "fem")
    assert r.method == "fem" and r.n_dofs == fem.n_dofs == 256
    assert (abs(r.K - fem.K)).max() == 0 and (abs(r.M - fem.M)).max() == 0
    with pytest.raises(FlexlvError, match="not to fem"):
        reduce(vehicle, "fem", keep=10)


@pytest.mark.parametrize("method", model_names())
def test_B_is_the_projected_engine_load(vehicle, models, method):
    m = models[method]
    Bp, names = m.parts.engine_loads()
    assert m.input_names == names and m.B.shape == (m.n_dofs, len(names))
    assert np.allclose(m.B, m.recovery.T @ Bp, rtol=0, atol=1e-14 * np.abs(m.B).max())
    # independent: the generalised force of a unit transverse thrust on the rigid transverse mode
    # is that mode's displacement at the engine, 1 / sqrt(total mass); axial likewise
    rigid = m.rigid_body_modes()
    lat, ax = names.index("F1_lat"), names.index("F1_ax")
    mass = sum(p.mass_kg for p in vehicle.parts)
    assert (m.B.T @ rigid)[lat, 1] == pytest.approx(1 / np.sqrt(mass), rel=1e-10)
    assert (m.B.T @ rigid)[ax, 0] == pytest.approx(1 / np.sqrt(mass), rel=1e-10)


@pytest.mark.parametrize("method", ["fem", "double-compatible"])
def test_modal_damping_matrix_is_diagonal_in_the_modes(models, method):
    m = models[method]
    basis = m.modal_analysis(m.n_dofs)
    C = m.damping_matrix(0.02)
    Phi, w = basis.shapes, basis.freq_rad
    modal = Phi.T @ C @ Phi
    expected = np.diag(np.r_[np.zeros(basis.n_rigid), 2 * 0.02 * w[basis.n_rigid:]])
    assert np.abs(modal - expected).max() < 1e-9 * expected.max()
    assert np.allclose(C, C.T, rtol=0, atol=1e-14 * np.abs(C).max())
    # the rigid motions are undamped: C r = 0 for the vehicle's rigid shapes
    assert np.abs(C @ m.rigid_body_modes()).max() < 1e-8 * np.abs(C).max()
    # one ratio per elastic mode
    zeta = np.linspace(0.01, 0.05, m.n_dofs - basis.n_rigid)
    modal = Phi.T @ m.damping_matrix(zeta) @ Phi
    assert np.allclose(np.diag(modal)[basis.n_rigid:], 2 * zeta * w[basis.n_rigid:], rtol=1e-9)


@pytest.mark.parametrize("method", model_names())
def test_rayleigh_damping_matrix(models, method):
    m = models[method]
    C = m.damping_matrix(Rayleigh(alpha=0.1, beta=1e-4))
    assert sp.issparse(C) == sp.issparse(m.M)
    d = C - (0.1 * m.M + 1e-4 * m.K)
    assert abs(d).max() <= 1e-15 * abs(C).max()
    basis = m.modal_analysis(10)
    modal = basis.shapes.T @ (C @ basis.shapes)
    assert np.allclose(np.diag(modal), 0.1 + 1e-4 * basis.freq_rad**2, rtol=1e-9)
    # the plant's Rayleigh (flexlv.plant) is accepted too
    from flexlv.plant import Rayleigh as PlantRayleigh  # the same class once plant imports it from damping
    Cp = m.damping_matrix(PlantRayleigh(0.1, 1e-4))
    assert abs(Cp - C).max() == 0


def test_damping_matrix_refusals(vehicle, models):
    with pytest.raises(FlexlvError, match=r"one ratio per elastic mode \(73\)"):
        models["double-compatible"].damping_matrix([0.02, 0.03])
    with pytest.raises(FlexlvError, match="Rayleigh damping alpha must be >= 0"):
        models["fem"].damping_matrix(Rayleigh(alpha=-1.0))
    big = flexlv.fem_model(vehicle.refined(10))  # 2551 DoFs: sparse
    with pytest.raises(FlexlvError, match="modal damping needs all 2551 modes.*Rayleigh"):
        big.damping_matrix(0.02)
    assert sp.issparse(big.damping_matrix(Rayleigh(beta=1e-4)))
    assert abs(big.damping_matrix(None)).max() == 0


def test_thread_policy(monkeypatch):
    from threadpoolctl import threadpool_info

    def blas_threads_now():
        return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]

    monkeypatch.delenv(threads.ENV_VAR, raising=False)
    threads.set_blas_threads(None)
    assert threads.blas_thread_limit() == threads.DEFAULT_THREADS == 1
    monkeypatch.setenv(threads.ENV_VAR, "2")
    assert threads.blas_thread_limit() == 2
    monkeypatch.setenv(threads.ENV_VAR, "none")
    assert threads.blas_thread_limit() is None
    monkeypatch.setenv(threads.ENV_VAR, "lots")
    with pytest.raises(FlexlvError, match="FLEXLV_THREADS must be a positive number"):
        threads.blas_thread_limit()
    threads.set_blas_threads(1)  # the function wins over the environment
    try:
        assert threads.blas_thread_limit() == 1
        before = blas_threads_now()
        with threads.blas_threads():
            assert all(n == 1 for n in blas_threads_now())
            with threads.blas_threads():  # nested: no change
                assert all(n == 1 for n in blas_threads_now())
        assert blas_threads_now() == before  # restored
        with pytest.raises(FlexlvError, match="set_blas_threads"):
            threads.set_blas_threads(-2)
    finally:
        threads.set_blas_threads(None)
