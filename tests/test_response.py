"""The flight response: rigid-body removal, quasi-statics, agreement of the models."""

import control
import numpy as np
import pytest

from flexlv import FlexlvError
from flexlv.plant import inertia_relief_projector
from flexlv.response import (flight_response, flight_time_grid, inertia_relief_static_response,
                             thrust_inputs)
from flexlv.trajectory import ascent


@pytest.fixture(scope="module")
def short_traj(vehicle):
    return ascent(np.linspace(0.0, 30.0, 301), vehicle=vehicle)


def test_thrust_components_follow_delta(vehicle):
    delta = np.array([0.0, 0.1, -0.2])
    U, names = thrust_inputs(vehicle, delta)
    assert names == ("F1_lat", "F1_ax", "F2_lat", "F2_ax", "F3_lat", "F3_ax")
    assert np.allclose(U[2], 2.9616e6 * np.sin(delta)) and np.allclose(U[3], 2.9616e6 * np.cos(delta))
    Us, _ = thrust_inputs(vehicle, delta, small_angle=True)
    assert np.allclose(Us[2], 2.9616e6 * delta) and np.all(Us[3] == 2.9616e6)


def test_projected_flight_load_has_no_rigid_component(fem, short_traj):
    U, _ = thrust_inputs(fem.vehicle, short_traj.delta)
    B, _ = fem.engine_loads()
    Tg = fem.rigid_body_modes()
    load = inertia_relief_projector(fem) @ (B @ U[:, -1])
    assert np.abs(Tg.T @ load).max() < 1e-12 * np.abs(B @ U[:, -1]).max()


@pytest.mark.parametrize("method", ["fem", "double-compatible"])
def test_flexible_response_is_mass_orthogonal_to_rigid_modes(fem, reduced, short_traj, method):
    model = fem if method == "fem" else reduced[method]
    r = flight_response(model, short_traj, dt_s=1e-3, solver="modal")
    labels = list(r.output_labels)
    wbar = r.outputs[labels.index("wbar_vehicle")]  # Eq. (27) on the elastic field
    assert np.abs(wbar).max() < 1e-10 * np.abs(r.outputs[labels.index("w_nose")]).max()


def test_response_oscillates_about_the_inertia_relief_static_deflection(reduced):
    model = reduced["double-compatible"]
    T = flight_time_grid(12.0, 1e-3)
    load = np.array([1.484e6 * np.sin(0.05), 1.484e6 * np.cos(0.05), 2.9616e6 * np.sin(0.05),
                     2.9616e6 * np.cos(0.05), 1.484e6 * np.sin(0.05), 1.484e6 * np.cos(0.05)])
    U = np.repeat(load[:, None], T.size, axis=1)
    outs = ["w_cg", "w_nose", "u_nose"]
    static = inertia_relief_static_response(model, load, outs)  # saddle-point solve, no modes
    from flexlv.plant import plant
    sys = plant(model, inputs=["F1_lat", "F1_ax", "F2_lat", "F2_ax", "F3_lat", "F3_ax"], outputs=outs,
                damping=0.05, rigid_body=False)
    r = control.forced_response(sys, T, U)
    assert np.allclose(r.outputs[:, -1], static, rtol=1e-7)
    # undamped: it oscillates about the static deflection (time mean over 10 s)
    sys0 = plant(model, inputs=list(sys.input_labels), outputs=outs, damping=None, rigid_body=False)
    r0 = control.forced_response(sys0, T, U)
    assert np.allclose(r0.outputs[:, 2000:].mean(axis=1), static, rtol=0.02)
    assert np.all(np.ptp(r0.outputs[:, 2000:], axis=1) > 0.5 * np.abs(static))


def test_reduced_models_follow_the_fem(fem, reduced):
    traj = ascent(vehicle=fem.vehicle)
    ref = flight_response(fem, traj, solver="modal")
    k = list(ref.output_labels).index("w_cg")
    errs = {}
    for m, model in reduced.items():
        r = flight_response(model, traj, solver="modal")
        errs[m] = np.abs(r.outputs[k] - ref.outputs[k]).max() / np.abs(ref.outputs[k]).max()
    assert errs["double-compatible"] < 1e-5 and errs["fixed-interface"] < 1e-4 and errs["free-interface"] < 1e-4
    # regression pin: 10.47 mm peak deflection at the mass-centre station (this implementation)
    assert np.abs(ref.outputs[k]).max() == pytest.approx(0.010470, rel=1e-3)


def test_forced_response_and_modal_solver_agree(reduced, short_traj):
    model = reduced["double-compatible"]
    a = flight_response(model, short_traj, dt_s=2e-3, solver="forced_response", t_final_s=10.0)
    b = flight_response(model, short_traj, dt_s=2e-3, solver="modal", t_final_s=10.0)
    assert isinstance(a, control.TimeResponseData) and isinstance(b, control.TimeResponseData)
    assert list(a.output_labels) == list(b.output_labels)
    scale = np.abs(a.outputs).max(axis=1, keepdims=True)
    assert np.all(np.abs(a.outputs - b.outputs) <= 1e-8 * scale + 1e-15)


def test_time_step_and_damping_are_parameters(reduced, short_traj):
    model = reduced["double-compatible"]
    r = flight_response(model, short_traj, dt_s=5e-3, damping=0.03, solver="modal", t_final_s=2.0)
    assert r.time.size == 401 and r.time[1] == pytest.approx(5e-3)
    with pytest.raises(FlexlvError, match="time step must be positive"):
        flight_response(model, short_traj, dt_s=0.0)
    with pytest.raises(FlexlvError, match="solver must be"):
        flight_response(model, short_traj, solver="euler")
    with pytest.raises(FlexlvError, match="damping ratio must be >= 0"):
        flight_response(model, short_traj, damping=-0.1)
