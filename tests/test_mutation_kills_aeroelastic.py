"""Mutation kills for ``flexlv.aeroelastic`` at one flight condition (issue 16, item 5; docs/mutation/aeroelastic.md).

``aeroelastic_plant``, ``aero_matrices``, ``nodal_normal_forces`` and ``_sensor``; the survivors of the methods of
``AeroelasticPlant`` and of the along-the-flight functions are in ``tests/test_mutation_kills_aeroelastic_flight.py``.

Every reference is written out in the test on a 6 m uniform beam in 3 elements (nodes at 0, 2, 4, 6 m):

* the slender-body nodal forces ``q S dC_N/dz`` of a uniform body segment and a lumped nose, integrated against
  the hat functions by hand, with the invariants sum = q S C_N_alpha and first moment = q S C_N_alpha x_cp;
* the aerodynamic stiffness, damping and wind input assembled node by node from the FE output rows
  (``K_a = -sum_k n_k c_w,k c_theta,k^T``, ``C_a = sum_k n_k c_w,k c_w,k^T / V``, ``b_w = -sum_k n_k c_w,k``);
* the generalised plant: the geometric rigid shapes written out (drift ``z = -w``, rotation about the mass centre
  at 3 m), m = rho A L, I = m L^2/12 + rho I L, the modal stiffness Phi^T K Phi, the documented masks of
  ``elastic_aero`` / ``pitch_damping``, the thrust-minus-drag term, the gimbal and wind columns, and the first-order
  system in the documented state order with the documented output rows (theta, q, z, zdot, alpha, eta, etadot);
* the limit q_bar = 0 (no aerodynamic term at all: the structural plant);
* the documented contracts: signal, state and system names, bad input naming the argument, the sensor default.
"""

from __future__ import annotations

import numpy as np
import pytest

import flexlv
from flexlv.aero import AeroTable
from flexlv.aeroelastic import (
    _sensor,
    aero_matrices,
    aeroelastic_plant,
    nodal_normal_forces,
)
from flexlv.errors import FlexlvError

L, RHO, AREA, I_SEC, E = 6.0, 2700.0, 0.01, 1e-5, 70e9
MASS = RHO * AREA * L                                   # 162 kg
INERTIA = MASS * L ** 2 / 12 + RHO * I_SEC * L          # about the mass centre, with the rotary inertia
Z_CG = L / 2
NODES = np.array([0.0, 2.0, 4.0, 6.0])
T_NOMINAL = 500.0
Q_BAR, S_REF, MACH, V = 100.0, 0.5, 1.0, 50.0
QS = Q_BAR * S_REF                                      # 50 N
# Mach breakpoints 0 and 2, evaluated at Mach 1: the nose's C_N_alpha is 2.5, the body's 0.75 (uniform on 1..4 m)
TABLE = {"reference_area_m2": S_REF, "mach": [0.0, 2.0], "components": [
    {"name": "nose", "z_m": 5.0, "cn_alpha_per_rad": [2.0, 3.0]},
    {"name": "body", "z_range_m": [1.0, 4.0], "cn_alpha_per_rad": [0.6, 0.9]}]}
CN_NOSE, CN_BODY = 2.5, 0.75


def _hand_nodal_forces():
    """Hat-function integrals of the line load and the lumped nose, node by node (N/rad)."""
    qb = QS * CN_BODY / 3.0                             # q S dC_N/dz on 1..4 m: 12.5 N/(rad m)
    nose = QS * CN_NOSE                                 # at 5 m, half-way between the nodes at 4 and 6 m
    n0 = qb * 0.25                                      # int_1^2 (2 - z)/2 dz = 1/4
    n1 = qb * (0.75 + 1.0)                              # int_1^2 z/2 dz = 3/4, plus the whole hat on 2..4: 1
    n2 = qb * 1.0 + nose / 2                            # the hat on 2..4 of node 4: 1 (the hat on 4..6 has no load)
    n3 = nose / 2
    return np.array([n0, n1, n2, n3])


def _beam(thrust=T_NOMINAL, study=None):
    part = flexlv.Part("beam", L, 3, E, AREA, I_SEC, RHO)
    kw = {} if study is None else {"study": study}
    return flexlv.Vehicle("beam", (part,), engines=(flexlv.Engine("main", "beam", 0.0, thrust),), **kw)


@pytest.fixture(scope="module")
def fem():
    return flexlv.fem_model(_beam())


@pytest.fixture(scope="module")
def table():
    return AeroTable.from_dict(TABLE)


@pytest.fixture(scope="module")
def rows(fem):
    """FE output rows of w and theta at every node (unit rows for the FE model)."""
    cw = np.array([fem.output_matrix("w", z) for z in NODES])
    ct = np.array([fem.output_matrix("theta", z) for z in NODES])
    return cw, ct


@pytest.fixture(scope="module")
def hand(fem, rows):
    """Hand-built generalised coordinates Psi = (z, theta, mode4, mode5) and aerodynamic matrices."""
    cw, ct = rows
    n = _hand_nodal_forces()
    Ka = -sum(n[k] * np.outer(cw[k], ct[k]) for k in range(4))
    Ca = sum(n[k] * np.outer(cw[k], cw[k]) for k in range(4)) / V
    bw = -(n @ cw)
    drift = -cw.sum(axis=0)                                         # z = -w: w = -1 at every node
    rotation = ((NODES - Z_CG)[:, None] * cw).sum(axis=0) + ct.sum(axis=0)   # w = z - z_cg, theta = 1
    basis = fem.modal_analysis()
    modes = [basis.shapes[:, basis.labels.index(lab)] for lab in ("mode4", "mode5")]
    Psi = np.column_stack([drift, rotation] + modes)
    K = fem.K.toarray() if hasattr(fem.K, "toarray") else np.asarray(fem.K)
    omega2 = np.array([m @ K @ m for m in modes])
    return {"n": n, "Ka": Ka, "Ca": Ca, "bw": bw, "Psi": Psi, "omega2": omega2, "gKa": Psi.T @ Ka @ Psi,
            "gCa": Psi.T @ Ca @ Psi,
            "gbw": Psi.T @ bw, "cw": cw}


def _plant(fem, table, **kw):
    args = {"speed_m_s": V, "q_bar_Pa": Q_BAR, "mach": MACH, "sensor_z_m": 2.0, "n_modes": 2}
    args.update(kw)
    return aeroelastic_plant(fem, table, **args)


@pytest.fixture(scope="module")
def full(fem, table):
    # thrust twice the nominal (every engine scaled), a drag, a damping ratio other than the default
    return _plant(fem, table, thrust_N=2 * T_NOMINAL, axial_force_N=30.0, damping=0.02, time_s=12.0,
                  altitude_m=3000.0)


def test_nodal_forces_are_the_slender_body_integrals(fem, table):
    n = nodal_normal_forces(fem, table, MACH, Q_BAR)
    cw = np.array([fem.output_matrix("w", z) for z in NODES])
    hand = _hand_nodal_forces()
    assert np.abs(n @ cw.T - hand).max() <= 1e-13 * hand.max()            # observed 0
    assert np.all(n[~cw.any(axis=0)] == 0)                                 # nothing at u and theta
    assert n.sum() == pytest.approx(QS * (CN_NOSE + CN_BODY), rel=1e-14)
    assert (n @ cw.T) @ NODES == pytest.approx(QS * (CN_NOSE * 5.0 + CN_BODY * 2.5), rel=1e-14)


def test_nodal_forces_go_to_each_components_part():
    """Two parts, the main one second: a component on the main part and one on the other part."""
    lower = flexlv.Part("lower", 6.0, 3, E, AREA, I_SEC, RHO)
    upper = flexlv.Part("upper", 3.0, 1, E, AREA, I_SEC, RHO, z_bottom_m=6.0)
    v = flexlv.Vehicle("two", (lower, upper), joints=(flexlv.Joint("lower", "upper", 6.0, "rigid"),),
                       engines=(flexlv.Engine("main", "lower", 0.0, 1.0),), main_part="upper")
    model = flexlv.fem_model(v)

    def at(part, z):
        i = [c.part.name for c in model.parts.components].index(part)
        comp = model.parts.components[i]
        return int(model.parts.offsets[i]) + comp.dof_idx(int(np.flatnonzero(comp.node_z == z)[0]), "w")

    nose = {"name": "nose", "z_m": 7.5, "cn_alpha_per_rad": 2.0}         # main part (upper): 20 N/rad at 6 and 9 m
    n = nodal_normal_forces(model, AeroTable.from_dict({"reference_area_m2": 1.0, "components": [nose]}), 0.0, 10.0)
    ref = np.zeros(model.parts.n_dofs)
    ref[[at("upper", 6.0), at("upper", 9.0)]] = 10.0
    assert np.array_equal(n, ref)
    skirt = {"name": "skirt", "z_m": 3.0, "cn_alpha_per_rad": 1.0, "part": "lower"}   # 10 N/rad at 2 and 4 m
    n = nodal_normal_forces(model, AeroTable.from_dict({"reference_area_m2": 1.0, "components": [nose, skirt]}),
                            0.0, 10.0)
    ref[[at("lower", 2.0), at("lower", 4.0)]] = 5.0
    assert np.array_equal(n, ref)


def test_aero_matrices_assembled_node_by_node(fem, table, hand):
    am = aero_matrices(fem, table, mach=MACH, q_bar_Pa=Q_BAR, speed_m_s=V)
    scale = hand["n"].max()
    assert np.abs(am.stiffness - hand["Ka"]).max() <= 1e-16 * scale       # observed 4.4e-16 N/m (scale 75 N)
    assert np.abs(am.damping - hand["Ca"]).max() <= 1e-16 * scale / V      # observed 6.9e-18 N s/m
    assert np.abs(am.wind - hand["bw"]).max() <= 1e-16 * scale             # observed 4.4e-16 N
    assert np.abs(am.nodal_force_N_per_rad @ hand["cw"].T - hand["n"]).max() <= 1e-13 * scale
    assert am.total_N_per_rad == pytest.approx(QS * (CN_NOSE + CN_BODY), rel=1e-14)
    assert (am.speed_m_s, am.mach, am.q_bar_Pa) == (V, MACH, Q_BAR)
    assert all(type(x) is float for x in (am.speed_m_s, am.mach, am.q_bar_Pa))
    # V > 0 is the only limit: a slow 0.5 m/s is valid, 0 and a bool are refused naming the argument
    slow = aero_matrices(fem, table, mach=MACH, q_bar_Pa=Q_BAR, speed_m_s=0.5)
    assert np.abs(slow.damping - hand["Ca"] * V / 0.5).max() <= 1e-15 * scale / 0.5
    for bad in (0.0, True, float("nan")):
        with pytest.raises(FlexlvError, match="^speed_m_s must"):
            aero_matrices(fem, table, mach=MACH, q_bar_Pa=Q_BAR, speed_m_s=bad)


def _first_order(M, C, K, B, V_, sigma, phi):
    """The documented first-order form, written out: states z, zdot, theta, thetadot, eta_i, etadot_i."""
    n_c = M.shape[0]
    A = np.zeros((2 * n_c, 2 * n_c))
    Bs = np.zeros((2 * n_c, 2))
    for i in range(n_c):
        A[2 * i, 2 * i + 1] = 1.0
        for j in range(n_c):
            A[2 * i + 1, 2 * j] = -K[i, j] / M[i, i]
            A[2 * i + 1, 2 * j + 1] = -C[i, j] / M[i, i]
        Bs[2 * i + 1] = B[i] / M[i, i]
    n_m = n_c - 2
    Cm = np.zeros((5 + 2 * n_m, 2 * n_c))
    Dm = np.zeros((5 + 2 * n_m, 2))
    Cm[0, 2] = Cm[1, 3] = Cm[2, 0] = Cm[3, 1] = 1.0          # theta, q, z, zdot of the rigid body
    for i in range(n_m):
        e, ed = 4 + 2 * i, 5 + 2 * i
        Cm[0, e], Cm[1, ed] = sigma[i], sigma[i]               # the sensor's rotation and rate
        Cm[2, e], Cm[3, ed] = -phi[i], -phi[i]                 # z = -w at the sensor
        Cm[5 + i, e] = 1.0
        Cm[5 + n_m + i, ed] = 1.0
    Cm[4, 1], Cm[4, 2], Dm[4, 1] = 1.0 / V_, 1.0, -1.0         # alpha = theta + zdot / V - alpha_w
    return A, Bs, Cm, Dm


def _check_plant(p, fem, hand, *, thrust, axial, zeta, K_aero, C_aero, b_wind):
    Psi = hand["Psi"]
    assert np.abs(p.shapes - Psi).max() <= 1e-13                          # observed 1.2e-14 (rigid rotation)
    assert np.abs(p.part_shapes - np.asarray(fem.part_displacements(Psi))).max() <= 1e-13
    assert np.abs(p.mass - np.diag([MASS, INERTIA, 1.0, 1.0])).max() <= 2e-14 * INERTIA   # observed 2.5e-15 rel.
    omega2 = hand["omega2"]
    K = np.zeros((4, 4))
    K[2:, 2:] = np.diag(omega2)
    K += K_aero
    K[0, 1] += thrust - axial
    C = np.zeros((4, 4))
    C[2:, 2:] = np.diag(2 * zeta * np.sqrt(omega2))
    C += C_aero
    B = np.column_stack([-thrust * Psi[np.flatnonzero(hand["cw"][0])[0]], b_wind])   # gimbal force at the base
    # relative errors observed: K 3.2e-15, C 2.5e-15, B 5.7e-16, Psi^T K_a Psi 6.1e-15, Psi^T C_a Psi 1.4e-15
    assert np.abs(p.stiffness - K).max() <= 3e-14 * np.abs(K).max()
    assert np.abs(p.damping - C).max() <= 3e-14 * np.abs(C).max()
    assert np.abs(p.inputs - B).max() <= 1e-14 * np.abs(B).max()
    assert np.abs(p.aero_stiffness - hand["gKa"]).max() <= 6e-14 * np.abs(hand["gKa"]).max()
    assert np.abs(p.aero_damping - hand["gCa"]).max() <= 3e-14 * np.abs(hand["gCa"]).max()
    assert np.abs(p.aero_wind - hand["gbw"]).max() <= 1e-14 * np.abs(hand["gbw"]).max()
    # the sensor at 2 m: rotation and w of each mode there
    modes = Psi[:, 2:].T
    sigma = np.array([m @ fem.output_matrix("theta", 2.0) for m in modes])
    phi = np.array([m @ fem.output_matrix("w", 2.0) for m in modes])
    A, Bs, Cm, Dm = _first_order(np.diag([MASS, INERTIA, 1.0, 1.0]), C, K, B, V, sigma, phi)
    sys = p.system
    assert np.abs(sys.A - A).max() <= 3e-14 * np.abs(A).max()             # observed 3.0e-15 relative
    assert np.abs(sys.B - Bs).max() <= 1e-14 * np.abs(Bs).max()           # observed 1.8e-16
    assert np.abs(sys.C - Cm).max() <= 1e-15 and np.array_equal(sys.D, Dm)   # observed 0
    assert list(sys.state_labels) == ["z", "zdot", "theta", "thetadot", "eta_mode4", "etadot_mode4",
                                      "eta_mode5", "etadot_mode5"]
    assert list(sys.input_labels) == ["delta", "alpha_w"]
    assert list(sys.output_labels) == ["theta", "q", "z", "zdot", "alpha", "eta_mode4", "eta_mode5",
                                       "etadot_mode4", "etadot_mode5"]
    assert sys.name == "aeroelastic_pitch_plant"
    assert p.mode_labels == ("mode4", "mode5")
    assert np.abs(p.nodal_force_N_per_rad @ hand["cw"].T - hand["n"]).max() <= 1e-13 * hand["n"].max()
    assert (p.mach, p.q_bar_Pa, p.speed_m_s) == (MACH, Q_BAR, V)


def test_the_plant_is_the_hand_assembled_generalised_system(full, fem, hand):
    assert full.coefficients.thrust_N == 2 * T_NOMINAL and full.coefficients.axial_force_N == 30.0
    _check_plant(full, fem, hand, thrust=2 * T_NOMINAL, axial=30.0, zeta=0.02, K_aero=hand["gKa"],
                 C_aero=hand["gCa"], b_wind=hand["gbw"])
    assert full.elastic_aero is True and full.pitch_damping is True
    assert (full.time_s, full.altitude_m) == (12.0, 3000.0)


def test_defaults_keep_every_aero_term_no_drag_the_nominal_thrust(fem, table, hand):
    p = _plant(fem, table)
    assert p.elastic_aero is True and p.pitch_damping is True
    _check_plant(p, fem, hand, thrust=T_NOMINAL, axial=0.0, zeta=0.005, K_aero=hand["gKa"], C_aero=hand["gCa"],
                 b_wind=hand["gbw"])
    assert np.isnan(p.time_s) and np.isnan(p.altitude_m)
    assert len(_plant(fem, table, n_modes=None).mode_labels) > 2   # the default keeps more than two modes here


@pytest.mark.parametrize("elastic_aero, pitch_damping", [(False, True), (True, False), (False, False)])
def test_the_documented_masks_of_the_aero_terms(fem, table, hand, elastic_aero, pitch_damping):
    p = _plant(fem, table, elastic_aero=elastic_aero, pitch_damping=pitch_damping)
    assert p.elastic_aero is elastic_aero and p.pitch_damping is pitch_damping
    K, C, b = hand["gKa"].copy(), hand["gCa"].copy(), hand["gbw"].copy()
    if not elastic_aero:                     # no aero on the bending rows and columns, no wind on the modes
        K[2:, :] = K[:, 2:] = 0.0
        C[2:, :] = C[:, 2:] = 0.0
        b[2:] = 0.0
    if not pitch_damping:                    # no pitch-rate column
        C[:, 1] = 0.0
    _check_plant(p, fem, hand, thrust=T_NOMINAL, axial=0.0, zeta=0.005, K_aero=K, C_aero=C, b_wind=b)
    # the generalised aerodynamic matrices are recorded whole, whatever the flags
    assert np.abs(p.aero_stiffness - hand["gKa"]).max() <= 6e-14 * np.abs(hand["gKa"]).max()


def test_no_air_is_the_structural_plant(fem, table, hand):
    p = _plant(fem, table, q_bar_Pa=0.0)
    assert not p.aero_stiffness.any() and not p.aero_damping.any() and not p.aero_wind.any()
    K = np.zeros((4, 4))
    K[0, 1] = T_NOMINAL                    # the thrust tilted with the attitude, the only rigid-body stiffness
    K[2:, 2:] = np.diag(hand["omega2"])    # the free-free beam's Phi^T K Phi, nothing coupling the modes
    C = np.diag([0.0, 0.0, *(0.01 * np.sqrt(hand["omega2"]))])
    assert np.abs(p.stiffness - K).max() <= 1e-14 * K.max()     # observed 0
    assert np.abs(p.damping - C).max() <= 1e-14 * C.max()       # observed 0
    assert not p.inputs[:, 1].any()        # no wind input without air


def test_bad_input_names_the_argument(fem, table):
    for kw, word in (({"elastic_aero": "no"}, "elastic_aero"), ({"pitch_damping": 1}, "pitch_damping"),
                     ({"mach": float("nan")}, "mach"), ({"mach": True}, "mach")):
        with pytest.raises(FlexlvError, match=f"^{word} must"):   # the message starts with the argument's name
            _plant(fem, table, **kw)


def test_sensor_default_is_the_study_station_else_15_m():
    assert _sensor(_beam(), None) == 15.0
    study = flexlv.vehicle.StudySettings(sensor_z_m=4.5)
    assert _sensor(_beam(study=study), None) == 4.5
    assert _sensor(_beam(study=study), 1.0) == 1.0


def test_rigid_divergence_pole_is_the_static_margin_cubic_root(fem, table):
    """Coefficient form (no elastic aero, no pitch-rate term): the divergence root of the rigid cubic, in closed form.

    With N = q S C_N_alpha and l = x_cp - x_cg the static margin (the centre of pressure ahead):
    m z'' = -N (theta + z'/V) - T theta and I theta'' = N l (theta + z'/V), so
    det = s (m I s^3 + (I N / V) s^2 - m N l s + T N l / V) (the N^2 l / V terms cancel).
    """
    N = QS * (CN_NOSE + CN_BODY)
    ell = (CN_NOSE * 5.0 + CN_BODY * 2.5) / (CN_NOSE + CN_BODY) - Z_CG
    roots = np.roots([MASS * INERTIA, INERTIA * N / V, -MASS * N * ell, T_NOMINAL * N * ell / V])
    p = _plant(fem, table, elastic_aero=False, pitch_damping=False)
    lam = np.linalg.eigvals(p.system.A)
    assert lam.real.max() == pytest.approx(roots.real.max(), rel=4e-13)   # observed 3.6e-14
    assert roots.real.max() < np.sqrt(N * ell / INERTIA)                  # the drift lag slows the pure sqrt(A6)
