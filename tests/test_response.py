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


@pytest.mark.parametrize("name", ["python-control", "forced_response"])  # the second is the old alias
def test_python_control_and_modal_solver_agree(reduced, short_traj, name):
    model = reduced["double-compatible"]
    a = flight_response(model, short_traj, dt_s=2e-3, solver=name, t_final_s=10.0)
    b = flight_response(model, short_traj, dt_s=2e-3, solver="modal", t_final_s=10.0)
    assert isinstance(a, control.TimeResponseData) and isinstance(b, control.TimeResponseData)
    assert list(a.output_labels) == list(b.output_labels)
    scale = np.abs(a.outputs).max(axis=1, keepdims=True)
    assert np.all(np.abs(a.outputs - b.outputs) <= 3e-13 * scale + 1e-18)  # observed 2.7e-14 relative


def test_user_delta_equals_the_trajectory_route_exactly(reduced, short_traj):
    # second route: the trajectory's own delta(t), given by hand on the response grid
    model = reduced["double-compatible"]
    ref = flight_response(model, short_traj, dt_s=2e-3, t_final_s=10.0)
    T = flight_time_grid(10.0, 2e-3)
    p = short_traj.parameters
    traj = ascent(T, vehicle=model.vehicle, mass_kg=p.mass_kg, thrust_N=p.thrust_N, gravity_m_s2=p.gravity_m_s2,
                  pitch_program=p.pitch_program)
    mine = flight_response(model, delta=traj.delta, time=T)
    assert np.array_equal(mine.time, ref.time) and np.array_equal(mine.outputs, ref.outputs)
    assert list(mine.output_labels) == list(model.vehicle.study_settings().flight_outputs)
    # the same thrust given as components: as an array, and as a mapping in another order
    U, names = thrust_inputs(model.vehicle, traj.delta)
    assert np.array_equal(flight_response(model, thrust=U, time=T).outputs, ref.outputs)
    by_name = {n: U[k] for k, n in reversed(list(enumerate(names)))}
    r = flight_response(model, thrust=by_name, time=T, solver="python-control")
    assert list(r.input_labels) == list(reversed(names))
    assert np.abs(r.outputs - ref.outputs).max() <= 3e-13 * np.abs(ref.outputs).max()  # observed 2.6e-14


def test_thrust_history_of_some_inputs_is_linear(reduced):
    # superposition: the response to F2_lat alone plus the response to F1_lat alone = both together
    model = reduced["double-compatible"]
    T = flight_time_grid(2.0, 1e-3)
    f1, f2 = 1e5 * np.sin(3 * T), 2e5 * T
    a = flight_response(model, thrust={"F1_lat": f1}, time=T, outputs=["w_cg", "w_nose"])
    b = flight_response(model, thrust={"F2_lat": f2}, time=T, outputs=["w_cg", "w_nose"])
    c = flight_response(model, thrust={"F1_lat": f1, "F2_lat": f2}, time=T, outputs=["w_cg", "w_nose"])
    assert np.abs(a.outputs + b.outputs - c.outputs).max() < 1e-12 * np.abs(c.outputs).max()  # observed 1e-13


def test_closed_loop_deflections_are_the_flight_response_of_their_delta(reduced):
    # the closed-loop flight's deflections: the earlier route (modal_forced_response on the thrust of delta),
    # written here, against what closed_loop_flight returns (now flight_response(delta=...))
    from flexlv.attitude import design_autopilot, pitch_plant
    from flexlv.autopilot.closed_loop import closed_loop_flight
    from flexlv.modal_response import modal_forced_response
    model = reduced["double-compatible"]
    p = pitch_plant(model, 15.0)
    traj = ascent(np.linspace(0.0, 20.0, 201), vehicle=model.vehicle)
    r = closed_loop_flight(model, design_autopilot(p), p, traj, dt_s=5e-3)
    U, names = thrust_inputs(model.vehicle, r.delta)
    outs = list(model.vehicle.study_settings().flight_outputs)
    old = modal_forced_response(model, r.time, U, inputs=list(names), outputs=outs,
                                damping=float(p.modal.damping_ratio[1]), rigid_body=False)
    assert list(r.deflections.output_labels) == outs
    assert np.array_equal(r.deflections.outputs, old.outputs)


def test_bad_histories_are_refused(reduced):
    model = reduced["double-compatible"]
    T = flight_time_grid(1.0, 1e-2)
    with pytest.raises(FlexlvError, match="pass time="):
        flight_response(model, delta=np.zeros(T.size))
    with pytest.raises(FlexlvError, match="not both"):
        flight_response(model, delta=np.zeros(T.size), thrust=np.zeros((6, T.size)), time=T)
    with pytest.raises(FlexlvError, match="one value per time sample"):
        flight_response(model, delta=np.zeros(T.size - 1), time=T)
    with pytest.raises(FlexlvError, match=r"shape \(n_thrust_inputs, n_times\) = \(6, 101\)"):
        flight_response(model, thrust=np.zeros((2, T.size)), time=T)
    with pytest.raises(FlexlvError, match="unknown input 'F9_lat'.*F1_lat"):
        flight_response(model, thrust={"F9_lat": np.zeros(T.size)}, time=T)
    with pytest.raises(FlexlvError, match="non-finite"):
        flight_response(model, delta=np.full(T.size, np.nan), time=T)
    with pytest.raises(FlexlvError, match="strictly increasing"):
        flight_response(model, delta=np.zeros(3), time=[0.0, 0.2, 0.1])
    with pytest.raises(FlexlvError, match="'modal', 'python-control'"):
        flight_response(model, delta=np.zeros(T.size), time=T, solver="euler")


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
