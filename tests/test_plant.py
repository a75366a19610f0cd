"""Plants: pole locations, rigid-body removal, and the FRF against a direct solve."""

import control
import numpy as np
import pytest

from flexlv import FlexlvError
from flexlv.plant import Rayleigh, inertia_relief_projector, modal_plant, plant
from flexlv.frf import compare_frequency_responses, frequency_grid

from flexlv.cms.registry import model_names

METHODS = model_names()  # every registered model: a new synthesis method is tested here with no edit


@pytest.fixture(scope="module")
def models(fem, reduced):
    return {"fem": fem, **reduced}


def sorted_upper_poles(sys):
    p = control.poles(sys)
    return np.sort_complex(p[p.imag > 0])


@pytest.mark.parametrize("method", METHODS)
def test_undamped_poles_are_the_natural_frequencies(models, method):
    assert_poles_are_the_natural_frequencies(models[method])


def assert_poles_are_the_natural_frequencies(model):
    """The free-flying plant's poles: six at the origin, the rest +-j omega; the flexible plant has none at 0."""
    sys = plant(model, damping=None)
    assert sys.nstates == 2 * model.n_dofs
    p = control.poles(sys)
    w = 2 * np.pi * model.frequencies()
    assert np.sum(np.abs(p) < 1e-9) == 6  # three rigid modes: six poles at the origin
    assert np.abs(p.real).max() < 1e-9 * np.abs(p).max()
    assert np.allclose(np.sort(np.abs(p.imag[p.imag > 0])), np.sort(w[3:]), rtol=1e-10)
    flex = plant(model, rigid_body=False)
    pf = control.poles(flex)
    assert flex.nstates == 2 * (model.n_dofs - 3)
    assert np.abs(pf).min() > 0.5 * 2 * np.pi * model.frequencies(4)[3]  # no pole at the origin


@pytest.mark.parametrize("method", ["fem", "double-compatible"])
def test_modal_damping_places_poles(models, method):
    zeta = 0.03
    model = models[method]
    sys = plant(model, damping=zeta, rigid_body=False)
    p = sorted_upper_poles(sys)
    w = np.sort(2 * np.pi * model.frequencies()[3:])
    expected = np.sort_complex(-zeta * w + 1j * w * np.sqrt(1 - zeta**2))
    assert np.allclose(p, expected, rtol=1e-9)


def test_physical_coordinates_give_the_same_poles(fem):
    # an independent route: [q; qdot] with M^-1 K, eigenvalues by python-control
    sys = plant(fem, coordinates="physical")
    p = control.poles(sys)
    w = 2 * np.pi * fem.frequencies()[3:]
    assert np.allclose(np.sort(p.imag[p.imag > 1.0]), np.sort(w), rtol=1e-7)


def test_double_compatible_first_flexible_poles_match_fem(models):
    pf = sorted_upper_poles(plant(models["fem"], rigid_body=False))[:8]
    pd = sorted_upper_poles(plant(models["double-compatible"], rigid_body=False))[:8]
    assert np.all(np.abs(pd / pf - 1) < 1e-8)


def test_projected_load_has_no_rigid_component(fem):
    P = inertia_relief_projector(fem)
    B, _ = fem.engine_loads()
    Tg = fem.rigid_body_modes()
    assert np.abs(Tg.T @ B).max() > 1e-3  # the raw thrust does accelerate the vehicle (1/sqrt(kg))
    assert np.abs(Tg.T @ (P @ B)).max() < 1e-12 * np.abs(B).max()


@pytest.mark.parametrize("rigid_body", [True, False])
@pytest.mark.parametrize("inputs,outputs", [
    (["F2_lat", "delta"], [("w", "cg"), ("theta", "nose"), ("wdot", 30.0), ("wddot", "nose")]),
    (["F1_ax", "F2_ax"], [("u", "nose"), ("udot", "gimbal"), ("uddot", "joint_upper")]),
])
@pytest.mark.parametrize("method", METHODS)
def test_plant_frf_equals_direct_second_order_solve(models, method, rigid_body, inputs, outputs):
    """python-control's evaluation of the plant against (K - w^2 M + j w C)^-1 B, in the model's coordinates.

    Lateral and axial paths are separate plants: they are decoupled, and
    python-control's evaluation of a 500-state system leaves ~1e-5 relative
    round-off in an entry that should be zero.
    """
    assert_frf_equals_direct_solve(models[method], rigid_body, inputs, outputs)


def assert_frf_equals_direct_solve(fem, rigid_body, inputs, outputs):
    """The modal plant of any structural model against a direct solve of its second-order equations."""
    alpha, beta = 0.05 if rigid_body else 0.0, 2e-4
    names_out = [f"{q}_{s if isinstance(s, str) else f'z{s:g}'}" for q, s in outputs]
    sys = plant(fem, inputs=inputs, outputs=names_out, damping=Rayleigh(alpha, beta), rigid_body=rigid_body)
    M = fem.M.toarray() if hasattr(fem.M, "toarray") else np.asarray(fem.M)
    K = fem.K.toarray() if hasattr(fem.K, "toarray") else np.asarray(fem.K)
    C = alpha * M + beta * K
    B, names = fem.engine_loads()
    thrust = {e.name: e.thrust_N for e in fem.vehicle.engines}
    cols = {n: B[:, k] for k, n in enumerate(names)}
    cols["delta"] = sum(thrust[e] * cols[f"{e}_lat"] for e in thrust)
    Bin = np.column_stack([cols[n] for n in inputs])
    if not rigid_body:
        Bin = inertia_relief_projector(fem) @ Bin
    rows = np.array([fem.output_matrix(q.removesuffix("ddot").removesuffix("dot"), s) for q, s in outputs])
    order = [2 if q.endswith("ddot") else 1 if q.endswith("dot") else 0 for q, _ in outputs]
    for f in (0.7, 6.0, 23.0, 150.0):
        w = 2 * np.pi * f
        X = np.linalg.solve(K - w**2 * M + 1j * w * C, Bin)
        H = (rows @ X) * np.array([(1j * w) ** o for o in order])[:, None]
        Hs = sys(1j * w)
        # python-control's evaluation of the balanced modal realisation (a plain [eta; eta_dot]
        # one loses ~1e-6 here in slycot's Hessenberg method)
        assert np.allclose(Hs, H, rtol=1e-8, atol=0)


def test_reduced_frf_follows_fem_below_highest_retained_frequency(models):
    omega = frequency_grid(0.5, 500.0, 600)
    sub = {m: models[m] for m in ("fem", "double-compatible", "free-interface")}
    for output in ("w_cg", "w_nose"):
        _, errors = compare_frequency_responses(sub, "delta", output, omega, damping=0.02, hinf=False)
        err = {e.method: e for e in errors}
        assert err["double-compatible"].peak_normalised_error < 1e-5
        assert err["double-compatible"].median_rel_mag_error < 1e-5
        assert err["double-compatible"].peak_normalised_error < err["free-interface"].peak_normalised_error


def test_hinf_of_difference_via_slycot(models):
    omega = frequency_grid(0.5, 200.0, 200)
    sub = {m: models[m] for m in ("fem", "double-compatible")}
    _, errors = compare_frequency_responses(sub, "F2_lat", "w_cg", omega, damping=0.02, hinf=True)
    e = errors[0]
    # observed hinf_rel 2.26e-5 (the double-compatible model's truncation error)
    assert e.hinf_diff is not None and e.hinf_rel < 2.3e-4
    # second route: the largest |G - G0| on a fine grid over six decades (modal FRF, no slycot) is the
    # H-inf norm of the difference; observed ratio 1 - 7e-6
    wf = 2 * np.pi * np.logspace(-2, 4, 40000)
    r, _ = compare_frequency_responses(sub, "F2_lat", "w_cg", wf, damping=0.02, hinf=False)
    peak = np.abs(np.asarray(r["double-compatible"].complex) - np.asarray(r["fem"].complex)).max()
    assert e.hinf_diff * (1 - 1e-4) <= peak <= e.hinf_diff * (1 + 1e-6)


def test_signals_are_named(fem):
    sys = plant(fem, inputs=["delta"], outputs=["w_gimbal", "w_nose"], rigid_body=False)
    assert sys.input_labels == ["delta"] and sys.output_labels == ["w_gimbal", "w_nose"]
    assert sys.state_labels[0] == "omega_eta_mode4" and sys.state_labels[-1].startswith("etadot_")
    sys = plant(fem)
    assert sys.input_labels == ["F1_lat", "F1_ax", "F2_lat", "F2_ax", "F3_lat", "F3_ax"]
    assert "theta_cg" in sys.output_labels and sys.state_labels[:3] == ["eta_rigid_axial", "eta_rigid_transverse", "eta_rigid_pitch"]


def test_dc_gain_is_the_inertia_relief_static_deflection(fem):
    mp = modal_plant(fem, inputs=["F2_lat"], outputs=["w_nose"], rigid_body=False)
    # independent: solve K x = P b with the rigid motion pinned, then remove its rigid part
    P = inertia_relief_projector(fem)
    B, names = fem.engine_loads()
    b = P @ B[:, names.index("F2_lat")]
    K = fem.K.toarray()
    Tg = fem.rigid_body_modes()
    M = fem.M.toarray()
    # augmented system [K  M Tg; Tg^T M  0] [x; l] = [b; 0]: x mass-orthogonal to the rigid modes
    n = K.shape[0]
    A = np.block([[K, M @ Tg], [Tg.T @ M, np.zeros((3, 3))]])
    x = np.linalg.solve(A, np.r_[b, np.zeros(3)])[:n]
    assert mp.dc_gain()[0, 0] == pytest.approx(fem.output_matrix("w", "nose") @ x, rel=1e-8)


@pytest.mark.parametrize("kwargs,match", [
    (dict(inputs=["F7_lat"]), r"unknown input 'F7_lat'; valid inputs: F1_lat, F1_ax.*delta"),
    (dict(outputs=["x_nose"]), r"unknown output 'x_nose'"),
    (dict(outputs=["w_tail"]), r"unknown station 'tail'; valid stations: gimbal"),
    (dict(outputs=["w_z60"]), r"z = 60 m is outside"),
    (dict(damping=-0.01), r"damping ratio must be >= 0"),
    (dict(damping=Rayleigh(-1.0, 0.0)), r"alpha must be >= 0"),
    (dict(coordinates="nodal"), r"coordinates must be 'modal' or 'physical'"),
])
def test_bad_plant_input(fem, kwargs, match):
    with pytest.raises(FlexlvError, match=match):
        plant(fem, **kwargs)


def test_bad_frequency_band():
    with pytest.raises(FlexlvError, match=r"fmin \(10 Hz\) must be below fmax \(5 Hz\)"):
        frequency_grid(10.0, 5.0)
    with pytest.raises(FlexlvError, match="fmin must be a positive"):
        frequency_grid(0.0, 5.0)


def test_minimal_plant_drops_the_unreachable_axial_modes_and_keeps_the_frf(models):
    dc = models["double-compatible"]
    kw = dict(inputs=["delta"], outputs=["w_nose"], damping=0.02, rigid_body=False)
    full = plant(dc, **kw)
    small = plant(dc, minimal=True, **kw)
    # the lateral path cannot reach the 38 axial modes of the 73 elastic ones: 2 x 35 states remain
    assert full.nstates == 146 and small.nstates == 70
    # control.minreal (default tolerance) keeps all 146 states of the same plant: measured 146
    omega = 2 * np.pi * np.logspace(-1, 3, 400)
    H0 = np.asarray(control.frequency_response(full, omega).complex).ravel()
    H = np.asarray(control.frequency_response(small, omega).complex).ravel()
    assert np.abs(H - H0).max() <= 1e-12 * np.abs(H0).max()  # observed 1.5e-16
    mp = modal_plant(dc, minimal=True, **kw)
    assert mp.n_modes == 35 and modal_plant(dc, **kw).n_modes == 73
    with pytest.raises(FlexlvError, match="minimal=True .* coordinates='modal'"):
        plant(dc, coordinates="physical", minimal=True)


def test_plant_names_are_unique_and_interconnect_without_warnings(models):
    import warnings
    dc = models["double-compatible"]
    a = plant(dc, inputs=["delta"], outputs=["w_nose"], damping=0.02, rigid_body=False)
    b = plant(dc, inputs=["delta"], outputs=["w_cg"], damping=0.02, rigid_body=False)
    assert a.name == "double-compatible_delta_to_w_nose_flexible" and b.name != a.name
    assert plant(dc, inputs=["delta"], outputs=["w_nose"]).name.endswith("_free")
    long = plant(dc)  # 6 inputs, 15 outputs: hashed, stable
    assert len(long.name) <= 64 and long.name == plant(dc).name and long.name.startswith("double-compatible_6in_")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sys = control.interconnect([a, b], inplist=["delta"], outlist=["w_nose", "w_cg"])
    assert sys.ninputs == 1 and sys.noutputs == 2 and sys.nstates == a.nstates + b.nstates


def test_fractional_station_is_spelled_with_p(models):
    from flexlv.plant import signal_name
    fem = models["fem"]
    sys = plant(fem, inputs=["delta"], outputs=["w_z30.5", "theta_z30p5"], rigid_body=False)
    assert sys.output_labels == ["w_z30p5", "theta_z30p5"]
    # independent: the output row at z = 30.5 m, interpolated by the element's shape functions
    mp = modal_plant(fem, inputs=["delta"], outputs=["w_z30.5"], rigid_body=False)
    basis = fem.modal_analysis()
    assert np.allclose(mp.C[0], fem.output_matrix("w", 30.5) @ basis.shapes[:, 3:], rtol=0, atol=1e-15)
    assert signal_name("w_z30.5") == "w_z30p5" and signal_name("w_nose") == "w_nose"


def test_bode_path_accepts_the_natural_fractional_name(models):
    """What ``flexlv bode --output w_z30.5`` calls: the responses, and the figure's title and label."""
    import matplotlib
    matplotlib.use("Agg")
    from flexlv import plots
    sub = {m: models[m] for m in ("fem", "double-compatible")}
    omega = frequency_grid(1.0, 50.0, 50)
    responses, errors = compare_frequency_responses(sub, "delta", "w_z30.5", omega, damping=0.02, hinf=False)
    assert all(r.output_labels == ["w_z30p5"] for r in responses.values())
    fig = plots.bode_figure(responses, "delta", "w_z30.5", errors, 0.02, "m/rad")
    assert "w_z30.5" in fig.texts[0].get_text() and "w_z30.5" in fig.axes[0].get_ylabel()
    matplotlib.pyplot.close(fig.figure)
