"""The exact modal responses against python-control on the same plants."""

import control
import numpy as np
import pytest

from flexlv import FlexlvError
from flexlv.modal_response import modal_forced_response, modal_frequency_response
from flexlv.plant import Rayleigh, plant

OUTS = ["w_cg", "wdot_nose", "uddot_nose", "theta_joint_upper", "wddot_cg"]


@pytest.fixture(scope="module")
def inputs_2s():
    T = np.linspace(0.0, 2.0, 2001)
    rng = np.random.default_rng(7)
    U = np.cumsum(rng.standard_normal((6, T.size)), axis=1) * 1e4 + 1e5  # non-zero at t = 0
    return T, U


@pytest.mark.parametrize("method", ["fem", "double-compatible"])
@pytest.mark.parametrize("rigid_body", [True, False])
@pytest.mark.parametrize("damping", [None, 0.02, Rayleigh(0.1, 1e-4)])
def test_time_response_equals_forced_response(fem, reduced, inputs_2s, method, rigid_body, damping):
    model = fem if method == "fem" else reduced[method]
    T, U = inputs_2s
    ref = control.forced_response(plant(model, outputs=OUTS, damping=damping, rigid_body=rigid_body), T, U)
    got = modal_forced_response(model, T, U, outputs=OUTS, damping=damping, rigid_body=rigid_body)
    assert list(got.output_labels) == OUTS and got.outputs.shape == ref.outputs.shape
    scale = np.abs(ref.outputs).max(axis=1, keepdims=True)
    assert np.all(np.abs(got.outputs - ref.outputs) <= 1e-8 * scale)


def test_pruning_changes_nothing(fem, inputs_2s):
    T, U = inputs_2s
    a = modal_forced_response(fem, T, U, outputs=OUTS, damping=0.01, prune=True)
    b = modal_forced_response(fem, T, U, outputs=OUTS, damping=0.01, prune=False)
    assert np.allclose(a.outputs, b.outputs, rtol=0, atol=1e-12 * np.abs(b.outputs).max())


def test_non_uniform_grid_is_refused(fem):
    T = np.r_[np.linspace(0, 1, 11), 1.05]
    with pytest.raises(FlexlvError, match="needs a uniform time grid.*forced_response"):
        modal_forced_response(fem, T, np.ones((6, T.size)))
    with pytest.raises(FlexlvError, match="strictly increasing"):
        modal_forced_response(fem, np.array([0.0, 0.2, 0.1]), np.ones((6, 3)))
    with pytest.raises(FlexlvError, match="inputs U must have shape"):
        modal_forced_response(fem, np.linspace(0, 1, 5), np.ones((6, 4)))


@pytest.mark.parametrize("rigid_body", [True, False])
@pytest.mark.parametrize("damping", [None, 0.02])
def test_frequency_response_equals_python_control_on_reduced_plants(reduced, rigid_body, damping):
    omega = 2 * np.pi * np.logspace(-0.5, 2.5, 300)
    omega = omega[np.min(np.abs(omega[:, None] - 2 * np.pi * reduced["double-compatible"].frequencies()[None, :]),
                         axis=1) > 1e-3] if damping is None else omega  # keep off undamped poles
    for model in reduced.values():
        sys = plant(model, outputs=OUTS, damping=damping, rigid_body=rigid_body)
        ref = control.frequency_response(sys, omega)
        got = modal_frequency_response(model, omega, outputs=OUTS, damping=damping, rigid_body=rigid_body)
        assert isinstance(got, control.FrequencyResponseData)
        H0, H = np.asarray(ref.complex), np.asarray(got.complex)
        scale = np.abs(H0).max(axis=2, keepdims=True)
        # lateral outputs see lateral inputs only and axial outputs axial inputs: the
        # cross terms are zero but for round-off in both evaluations
        axial_out = np.array([o.startswith("u") for o in OUTS])[:, None]
        axial_in = np.array([i.endswith("_ax") for i in sys.input_labels])[None, :]
        coupled = (axial_out == axial_in)[:, :, None]
        assert np.all((np.abs(H - H0) <= 1e-8 * scale)[np.broadcast_to(coupled, H.shape)])


def test_reduced_frequency_response_equals_direct_solve(reduced):
    model = reduced["double-compatible"]
    zeta = 0.02
    omega = 2 * np.pi * np.array([0.7, 6.0, 23.0, 150.0, 900.0])
    outs = ["w_cg", "wddot_cg", "u_nose"]
    got = np.asarray(modal_frequency_response(model, omega, outputs=outs, damping=zeta, rigid_body=True).complex)
    basis = model.modal_analysis()
    Phi, w = basis.shapes, basis.freq_rad
    c = np.where(w > 0, 2 * zeta * w, 0.0)
    C = model.M @ Phi @ np.diag(c) @ Phi.T @ model.M  # the modal damping matrix
    B, _ = model.engine_loads()
    rows = np.array([model.output_matrix(q, s) for q, s in (("w", "cg"), ("w", "cg"), ("u", "nose"))])
    for k, wk in enumerate(omega):
        X = np.linalg.solve(model.K - wk**2 * model.M + 1j * wk * C, B)
        H = rows @ X
        H[1] *= -(wk**2)
        scale = np.abs(H).max(axis=1, keepdims=True)
        assert np.all(np.abs(got[:, :, k] - H) <= 1e-9 * scale)


@pytest.mark.parametrize("rigid_body", [True, False])
def test_frequency_response_equals_python_control_on_the_fem_plant(fem, rigid_body):
    omega = 2 * np.pi * np.logspace(np.log10(0.5), np.log10(200.0), 400)
    kw = dict(outputs=OUTS, damping=0.02, rigid_body=rigid_body)
    H0 = np.asarray(control.frequency_response(plant(fem, **kw), omega).complex)
    H = np.asarray(modal_frequency_response(fem, omega, **kw).complex)
    scale = np.abs(H0).max(axis=2, keepdims=True)
    axial_out = np.array([o.startswith("u") for o in OUTS])[:, None, None]
    axial_in = np.array([i.endswith("_ax") for i in plant(fem, **kw).input_labels])[None, :, None]
    coupled = np.broadcast_to(axial_out == axial_in, H.shape)
    assert np.all((np.abs(H - H0) <= 1e-8 * scale)[coupled])


def test_frequency_response_on_the_fem_plant(fem):
    """The modal FRF against a direct solve of (K - w^2 M + j w C) x = b, and python-control's
    evaluation of the (balanced) plant within its own error against the same solve."""
    alpha, beta = 0.0, 2e-4
    omega = 2 * np.pi * np.array([0.7, 6.0, 23.0, 150.0])
    outs = ["w_cg", "w_nose", "theta_cg"]
    got = modal_frequency_response(fem, omega, inputs=["F2_lat"], outputs=outs, damping=Rayleigh(alpha, beta))
    ref = control.frequency_response(plant(fem, inputs=["F2_lat"], outputs=outs, damping=Rayleigh(alpha, beta)), omega)
    M, K = fem.M.toarray(), fem.K.toarray()
    B, names = fem.engine_loads()
    rows = np.array([fem.output_matrix(q, s) for q, s in (("w", "cg"), ("w", "nose"), ("theta", "cg"))])
    direct = np.array([rows @ np.linalg.solve(K - w**2 * M + 1j * w * (alpha * M + beta * K), B[:, 2])
                       for w in omega]).T
    H = np.asarray(got.complex)[:, 0, :]
    # the direct solve itself loses ~eps * cond(K - w^2 M) ~ 1e-9 at 0.7 Hz (rigid modes undamped)
    assert np.allclose(H, direct, rtol=1e-8, atol=0)
    # python-control's (slycot) evaluation of the balanced plant against the same direct solve:
    # observed 3.8e-9 (a plain [eta; eta_dot] realisation loses ~1e-6 here)
    err_pc = np.abs(np.asarray(ref.complex)[:, 0, :] - direct) / np.abs(direct)
    assert err_pc.max() < 4e-8


def test_frequency_response_bad_input(fem):
    with pytest.raises(FlexlvError, match="non-negative frequencies"):
        modal_frequency_response(fem, np.array([-1.0, 2.0]))
