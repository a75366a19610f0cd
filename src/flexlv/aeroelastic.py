"""Aerodynamic forces on the structure and the aeroelastic pitch plant at a flight time (issue 15, items 2-3).

The vehicle's normal-force-slope distribution (``Vehicle.aero``, an
:class:`~flexlv.aero.AeroTable`) is lumped onto the FE nodes of each part
(:meth:`~flexlv.aero.NormalForceDistribution.nodal_forces`, work-equivalent
hat functions): ``n_k`` (N/rad) at node k.  Each node's transverse force is
``n_k alpha_k`` with the **local** angle of attack

    alpha_k = theta_k - wdot_k / V - alpha_w,

``w_k`` and ``theta_k`` the node's transverse displacement and rotation in
part space (``u = R q``, the model's recovery: the same formulas hold for the
FE model and every reduced model).

Sign conventions (``flexlv.fem.element``): ``w`` (m) is the transverse
displacement, ``theta = dw/dz`` (rad) the section rotation, stations ``z`` up
from the gimbal plane, so a positive ``theta`` turns the nose toward ``+w``.
A positive local ``alpha`` gives a force along ``+w`` (the nose side).  A
node moving toward ``-w`` (``wdot < 0``) meets the air from ``-w``: its angle
of attack grows, hence ``- wdot/V``.  The wind ``alpha_w = v_w / V`` is the
coefficient plant's (``v_w`` along ``z = -w``).  For the rigid body
(drift ``z = -w_cg``, attitude ``theta``) this gives
``alpha_k = theta + zdot/V - thetadot (z_k - z_cg)/V - alpha_w``: the
coefficient plant's ``alpha`` plus the pitch-rate (aerodynamic damping) term.

In model coordinates ``q`` (``M q'' + C q' + K q = f``) the aerodynamic force
is ``f_a = -K_a q - C_a q' + b_w alpha_w`` with

* ``K_a = -R^T E_w diag(n) E_theta^T R`` (aerodynamic stiffness, N/m; not symmetric),
* ``C_a = R^T E_w diag(n) E_w^T R / V`` (aerodynamic damping, N s/m; symmetric, >= 0 for n >= 0),
* ``b_w = -R^T E_w n`` (N per rad of ``alpha_w``),

``E_w``, ``E_theta`` selecting the nodes' ``w`` and ``theta`` DoFs
(:func:`aero_matrices`).  Projected on the plant's coordinates
``x = (z, theta, eta_1, ...)``, ``q = Psi x`` (``Psi``: ``-`` the geometric
rigid translation, the geometric rigid rotation about the mass centre, the
mass-normalised elastic modes), they give the generalised aerodynamic
matrices ``Psi^T K_a Psi`` etc. (:func:`aeroelastic_plant`).

The rigid-rigid block of those matrices, without the pitch-rate column, is
exactly the coefficient form's ``a1``, ``A6`` terms (a test checks it to
1e-12); the rest are the "elastic aero terms": the aerodynamic force of the
rigid angle of attack on the bending modes, the modes' own slopes and lateral
velocities (on the bending modes and on the rigid body), the wind on the
modes, and the pitch-rate damping.  See docs/aeroelastic.md (every term, the max-Q numbers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
import control
import numpy as np
import scipy.sparse as sp

from .aero.atmosphere import flight_conditions
from .aero.distribution import AeroTable
from .coefficient_plant import PitchCoefficients, pitch_coefficients
from .errors import FlexlvError, check_finite
from .model import RIGID_LABELS, StructuralModel

__all__ = ["AeroMatrices", "AeroelasticPlant", "CoefficientsAlongFlight", "aero_matrices", "aeroelastic_plant",
           "aeroelastic_pitch_plant", "pitch_coefficients_along_flight", "nodal_normal_forces",
           "PLANT_OUTPUTS"]

#: The first five outputs, those of :func:`flexlv.coefficient_pitch_plant` (same meaning and signs).
PLANT_OUTPUTS = ("theta", "q", "z", "zdot", "alpha")


def nodal_normal_forces(model: StructuralModel, aero: AeroTable, mach: float, q_bar_Pa: float) -> np.ndarray:
    """Normal force per radian of local angle of attack on every part-space node (N/rad).

    Each component acts on its own part (``AeroComponent.part``, default the
    main part), lumped on that part's nodes by work-equivalent linear hat
    functions: resultant and moment about any point are the table's.

    Parameters
    ----------
    model : StructuralModel
        FEM or reduced model (its part space is the same).
    aero : AeroTable
        The normal-force-slope distribution.
    mach : float
        Mach number.
    q_bar_Pa : float
        Dynamic pressure (Pa), >= 0.

    Returns
    -------
    ndarray, shape (n_part_dofs,)
        ``n_k`` at the ``w`` DoF of each node (zero at ``u`` and ``theta``).

    Raises
    ------
    FlexlvError
        If a component names a part that the model does not have, or lies off its part.
    """
    parts = model.parts
    main = model.vehicle.main_part
    names = [p.name for p in model.vehicle.parts]
    out = np.zeros(parts.n_dofs)
    for c in aero.components:
        pn = main if c.part is None else c.part
        if pn not in names:
            raise FlexlvError(f"aero component {c.name!r} is on part {pn!r}, which vehicle "
                              f"{model.vehicle.name!r} does not have (parts: {', '.join(names)})")
    for i, comp in enumerate(parts.components):
        pn = comp.part.name
        mine = tuple(c for c in aero.components if (main if c.part is None else c.part) == pn)
        if not mine:
            continue
        dist = AeroTable(aero.reference_area_m2, aero.mach, mine).normal_force_distribution(mach, q_bar_Pa)
        f = dist.nodal_forces(comp.node_z)
        idx = int(parts.offsets[i]) + np.array([comp.dof_idx(k, "w") for k in range(comp.node_z.size)])
        out[idx] = f
    return out


def _w_theta_rows(model: StructuralModel) -> tuple[np.ndarray, np.ndarray]:
    """Part-space indices of every node's w and theta DoF (same node order)."""
    parts = model.parts
    w, th = [], []
    for i, comp in enumerate(parts.components):
        off = int(parts.offsets[i])
        for k in range(comp.node_z.size):
            w.append(off + comp.dof_idx(k, "w"))
            th.append(off + comp.dof_idx(k, "theta"))
    return np.array(w), np.array(th)


@dataclass(frozen=True)
class AeroMatrices:
    """Aerodynamic stiffness, damping and wind input in a model's coordinates at one flight condition.

    ``f_a = -stiffness @ q - damping @ q' + wind * alpha_w`` is the
    aerodynamic generalised force (module docstring for the signs).

    Attributes
    ----------
    stiffness : ndarray, shape (n_dofs, n_dofs)
        K_a (N/m, N/rad, ...): ``-R^T E_w diag(n) E_theta^T R``.
    damping : ndarray, shape (n_dofs, n_dofs)
        C_a (N s/m): ``R^T E_w diag(n) E_w^T R / V``.
    wind : ndarray, shape (n_dofs,)
        b_w (N/rad): ``-R^T E_w n``.
    nodal_force_N_per_rad : ndarray, shape (n_part_dofs,)
        n in part space (at the w DoFs).
    speed_m_s, mach, q_bar_Pa : float
    """

    stiffness: np.ndarray = field(repr=False)
    damping: np.ndarray = field(repr=False)
    wind: np.ndarray = field(repr=False)
    nodal_force_N_per_rad: np.ndarray = field(repr=False)
    speed_m_s: float = 0.0
    mach: float = 0.0
    q_bar_Pa: float = 0.0

    @property
    def total_N_per_rad(self) -> float:
        """Total normal force per radian, q_bar S C_N_alpha (N/rad)."""
        return float(self.nodal_force_N_per_rad.sum())


def aero_matrices(model: StructuralModel, aero: AeroTable, *, mach: float, q_bar_Pa: float,
                  speed_m_s: float) -> AeroMatrices:
    """Aerodynamic stiffness K_a, damping C_a and wind input b_w in a model's coordinates.

    Parameters
    ----------
    model : StructuralModel
        FEM or reduced model (through its recovery ``u = R q``).
    aero : AeroTable
        Normal-force-slope distribution (``Vehicle.aero``).
    mach : float
        Mach number.
    q_bar_Pa : float
        Dynamic pressure (Pa), >= 0.
    speed_m_s : float
        Air-relative speed V (m/s), > 0.

    Returns
    -------
    AeroMatrices

    Examples
    --------
    >>> import flexlv
    >>> v = flexlv.example_vehicle("paper_flight").at_time(60.0)
    >>> am = aero_matrices(flexlv.fem_model(v), v.aero, mach=1.5, q_bar_Pa=5.0e4, speed_m_s=450.0)
    >>> round(am.total_N_per_rad / (5.0e4 * v.aero.reference_area_m2), 12)   # C_N_alpha
    3.777777777778
    """
    V = check_finite(speed_m_s, "speed_m_s", allow_bool=False)
    if V <= 0:
        raise FlexlvError(f"speed_m_s must be > 0 m/s, got {V:g}")
    n = nodal_normal_forces(model, aero, mach, q_bar_Pa)
    iw, ith = _w_theta_rows(model)
    R = model.recovery
    R = R.toarray() if sp.issparse(R) else np.asarray(R)
    Rw, Rth = R[iw], R[ith]
    nw = n[iw]
    return AeroMatrices(stiffness=-(Rw.T * nw) @ Rth, damping=(Rw.T * nw) @ Rw / V, wind=-(Rw.T @ nw),
                        nodal_force_N_per_rad=n, speed_m_s=V, mach=float(mach), q_bar_Pa=float(q_bar_Pa))


def _rigid_shapes(model: StructuralModel) -> tuple[np.ndarray, np.ndarray]:
    """Geometric rigid translation (w = 1) and rotation about the mass centre (theta = 1) in model coordinates."""
    q = model.rigid_body_modes()
    if q is None:
        raise FlexlvError(f"the {model.method} model cannot represent the vehicle's rigid motions; the aeroelastic "
                          f"plant needs them")
    r = model.parts.rigid_body_shapes()
    back = model.part_displacements(q)
    out = []
    for j in (1, 2):
        scale = float(back[:, j] @ r[:, j] / (back[:, j] @ back[:, j]))
        out.append(q[:, j] * scale)
    return out[0], out[1]


@dataclass(frozen=True)
class AeroelasticPlant:
    """The pitch plant with aerodynamics at one flight condition: coefficient form and FE-derived.

    Attributes
    ----------
    coefficients : PitchCoefficients
        Every coefficient of the coefficient form (:func:`flexlv.coefficient_plant.pitch_coefficients`
        on the frozen model with the aero numbers).
    system : control.StateSpace
        The FE-derived plant: states ``z, zdot, theta, thetadot, eta_<m>, etadot_<m>``
        (the coefficient plant's), inputs ``delta, alpha_w``; outputs
        ``theta, q, z, zdot, alpha`` (:data:`PLANT_OUTPUTS`, the coefficient
        plant's meaning and signs) then the modal coordinates ``eta_<m>`` and
        ``etadot_<m>`` (for load recovery: ``u_parts = part_shapes @ [z, theta, eta]``).
    elastic_aero, pitch_damping : bool
        Which aerodynamic terms beyond the coefficient form ``system`` holds.
    mass, damping, stiffness : ndarray, shape (n_c, n_c)
        Second-order matrices in ``x = (z, theta, eta_1, ...)``: ``M x'' + C x' + K x = B u``.
    inputs : ndarray, shape (n_c, 2)
        B (columns ``delta``, ``alpha_w``).
    aero_stiffness, aero_damping : ndarray, shape (n_c, n_c)
        The generalised aerodynamic parts of ``stiffness`` and ``damping``
        (all terms, whatever ``elastic_aero``/``pitch_damping``).
    aero_wind : ndarray, shape (n_c,)
        The generalised wind input, all terms.
    shapes : ndarray, shape (n_dofs, n_c)
        Psi: model coordinates of each plant coordinate.
    part_shapes : ndarray, shape (n_part_dofs, n_c)
        R Psi: part-space displacements of each plant coordinate.
    mode_labels : tuple of str
        Labels of the kept bending modes (``model.modal_analysis()`` labels).
    mode_indices : tuple of int
        Their columns in ``model.modal_analysis().shapes``.
    time_s, mach, q_bar_Pa, speed_m_s, altitude_m : float
        The flight condition (time and altitude NaN when not from an ascent).
    model : StructuralModel
    nodal_force_N_per_rad : ndarray, shape (n_part_dofs,)
        n_k (N/rad) at each node's ``w`` DoF (:func:`nodal_normal_forces`); see :meth:`nodal_alpha`.
    """

    coefficients: PitchCoefficients
    system: control.StateSpace = field(repr=False)
    elastic_aero: bool
    pitch_damping: bool
    mass: np.ndarray = field(repr=False)
    damping: np.ndarray = field(repr=False)
    stiffness: np.ndarray = field(repr=False)
    inputs: np.ndarray = field(repr=False)
    aero_stiffness: np.ndarray = field(repr=False)
    aero_damping: np.ndarray = field(repr=False)
    aero_wind: np.ndarray = field(repr=False)
    shapes: np.ndarray = field(repr=False)
    part_shapes: np.ndarray = field(repr=False)
    mode_labels: tuple
    mode_indices: tuple
    time_s: float
    mach: float
    q_bar_Pa: float
    speed_m_s: float
    altitude_m: float
    model: StructuralModel = field(repr=False)
    nodal_force_N_per_rad: np.ndarray = field(default=None, repr=False)

    @property
    def coefficient_system(self) -> control.StateSpace:
        """The coefficient-form plant of :attr:`coefficients` (``coefficient_pitch_plant``)."""
        return self.coefficients.plant()

    def mode_poles(self, system: control.StateSpace | None = None) -> dict:
        """Frequency (Hz) and damping ratio of each bending mode's pole pair in a plant.

        Each mode's pole is the upper-half-plane eigenvalue of ``system.A``
        nearest the mode's structural pole (the aerodynamic terms move it
        little).  For a closed loop that moves a mode far, check the result
        against the eigenvectors.

        Parameters
        ----------
        system : control.StateSpace, optional
            Default :attr:`system`.

        Returns
        -------
        dict
            label -> (natural frequency Hz, damping ratio).
        """
        sys = self.system if system is None else system
        lam = np.linalg.eigvals(sys.A)
        lam = lam[lam.imag > 0]
        out = {}
        for m in self.coefficients.modes:
            # the structural pole moves little under the aerodynamic terms: take the nearest
            ref = complex(-m.damping * m.freq_rad, m.freq_rad * math.sqrt(max(0.0, 1 - m.damping ** 2)))
            j = int(np.argmin(np.abs(lam - ref)))
            wn = abs(lam[j])
            out[m.label] = (float(wn / (2 * np.pi)), float(-lam[j].real / wn))
        return out

    def unstable_poles(self) -> np.ndarray:
        """Poles of :attr:`system` with a positive real part (1/s), sorted by real part."""
        p = np.linalg.eigvals(self.system.A)
        p = p[p.real > 1e-12 * max(1.0, np.abs(p).max())]
        return p[np.argsort(-p.real)]

    def nodal_alpha(self) -> dict:
        """The local angle of attack at every node as outputs of :attr:`system`'s states and inputs.

        ``alpha_nodes = C @ x + D @ (delta, alpha_w)`` with ``alpha_k = theta_k
        - wdot_k / V - alpha_w`` (all terms: rigid, pitch rate, elastic), so
        that the aerodynamic nodal force is ``nodal_force_N_per_rad * alpha_nodes``
        (for load recovery by force summation).

        Returns
        -------
        dict
            ``C`` (n_nodes, n_states) (rad per state unit), ``D`` (n_nodes, 2),
            ``w_dofs`` (part-space index of each node's ``w``), ``z_m`` (node
            stations), ``part`` (node's part name), ``nodal_force_N_per_rad`` (n_k).
        """
        model = self.model
        iw, ith = _w_theta_rows(model)
        n_c = self.shapes.shape[1]
        C = np.zeros((iw.size, 2 * n_c))
        C[:, 0::2] = self.part_shapes[ith]
        C[:, 1::2] = -self.part_shapes[iw] / self.speed_m_s
        D = np.zeros((iw.size, 2))
        D[:, 1] = -1.0
        z, part = [], []
        for comp in model.parts.components:
            z.extend(comp.node_z.tolist())
            part.extend([comp.part.name] * comp.node_z.size)
        return {"C": C, "D": D, "w_dofs": iw, "z_m": np.array(z), "part": tuple(part),
                "nodal_force_N_per_rad": self.nodal_force_N_per_rad[iw]}

    def plot(self, ax=None):
        """Open-loop poles, coefficient form versus FE-derived (:func:`flexlv.aeroelastic_plots.aeroelastic_poles_figure`).

        Parameters
        ----------
        ax : Axes, optional
        """
        from .aeroelastic_plots import aeroelastic_poles_figure
        return aeroelastic_poles_figure(self, ax=ax)

    def to_json(self) -> dict:
        """The flight condition, the coefficients and the plant's size, as plain JSON types."""
        def num(x):
            return None if not np.isfinite(x) else float(x)
        poles = self.unstable_poles()
        return {"time_s": num(self.time_s), "mach": self.mach, "q_bar_Pa": self.q_bar_Pa,
                "speed_m_s": self.speed_m_s, "altitude_m": num(self.altitude_m),
                "elastic_aero": self.elastic_aero, "pitch_damping": self.pitch_damping,
                "coefficients": self.coefficients.to_json(), "mode_labels": list(self.mode_labels),
                "mode_indices": [int(i) for i in self.mode_indices], "n_states": int(self.system.nstates),
                "outputs": list(self.system.output_labels),
                "unstable_poles": [[float(p.real), float(p.imag)] for p in poles],
                "mode_poles": {k: list(v) for k, v in self.mode_poles().items()}}


def aeroelastic_plant(model: StructuralModel, aero: AeroTable, *, speed_m_s: float, q_bar_Pa: float, mach: float,
                      sensor_z_m: float, thrust_N: float | None = None, axial_force_N: float = 0.0,
                      n_modes: int | None = None, damping=0.005, elastic_aero: bool = True,
                      pitch_damping: bool = True, time_s: float = math.nan,
                      altitude_m: float = math.nan) -> AeroelasticPlant:
    """The aeroelastic pitch plant of a frozen structural model at one flight condition.

    The coefficients (``PitchCoefficients``) come from
    :func:`~flexlv.coefficient_plant.pitch_coefficients` with
    ``C_N_alpha = aero.cn_alpha(mach)``, ``x_cp = aero.centre_of_pressure_z_m(mach)``
    and ``S = aero.reference_area_m2``.  The FE-derived system is
    ``M x'' + C x' + K x = B (delta, alpha_w)`` in ``x = (z, theta, eta)``:

    * ``M = Psi^T M_fe Psi`` (diagonal: m, I about the mass centre, 1 for the
      mass-normalised modes; the off-diagonal round-off is dropped);
    * ``K = diag(0, 0, omega_i^2) + Psi^T K_a Psi + (T - A) e_z e_theta^T``:
      structure, aerodynamics, and the axial specific force tilted by the
      attitude (the coefficient form's ``a4``: a rigid-body term, as there);
    * ``C = diag(0, 0, 2 zeta_i omega_i) + Psi^T C_a Psi``;
    * ``B = [-Psi^T b_delta, Psi^T b_w]``: ``delta`` is the coefficient
      plant's (minus flexlv's), ``b_delta = sum_e T_e B_e,lat``.

    With ``elastic_aero=False`` the aerodynamic terms on the bending rows
    and columns are dropped; with ``pitch_damping=False`` the pitch-rate
    column; with both off the system equals the coefficient plant (to
    round-off).  Outputs as the coefficient plant, the sensor's ``sigma_i``,
    ``phi_i`` from the model's output rows.

    Parameters
    ----------
    model : StructuralModel
        Frozen FEM or reduced model of the vehicle at the flight time.
    aero : AeroTable
        The vehicle's normal-force-slope distribution (components on parts of ``model``).
    speed_m_s : float
        Air-relative speed V (m/s), > 0.
    q_bar_Pa : float
        Dynamic pressure (Pa), >= 0.
    mach : float
        Mach number.
    sensor_z_m : float
        Attitude sensor station on the main part (m).
    thrust_N : float, optional
        Total thrust (N); default the model's vehicle's.
    axial_force_N : float
        Axial aerodynamic force A (N, drag > 0), in ``a4``.
    n_modes : int, optional
        Bending modes kept (as ``pitch_coefficients``).
    damping : float or sequence of float
        Structural damping ratio of the kept modes.
    elastic_aero, pitch_damping : bool
        Include the aerodynamic terms beyond the coefficient form (see above).
    time_s, altitude_m : float, optional
        Recorded in the result.

    Returns
    -------
    AeroelasticPlant

    Raises
    ------
    FlexlvError
        On bad arguments (named), a component off the model's parts, or a
        model without the vehicle's rigid modes.
    """
    if not isinstance(model, StructuralModel):
        raise FlexlvError(f"aeroelastic_plant() takes a structural model, got {type(model).__name__}")
    if not isinstance(aero, AeroTable):
        raise FlexlvError(f"aero must be an AeroTable (the vehicle's [aero] section), got {type(aero).__name__}")
    for name, flag in (("elastic_aero", elastic_aero), ("pitch_damping", pitch_damping)):
        if not isinstance(flag, (bool, np.bool_)):
            raise FlexlvError(f"{name} must be True or False, got {flag!r}")
    mach = check_finite(mach, "mach", allow_bool=False)
    coef = pitch_coefficients(model, speed_m_s=speed_m_s, q_bar_Pa=q_bar_Pa, cn_alpha_per_rad=aero.cn_alpha(mach),
                              centre_of_pressure_z_m=aero.centre_of_pressure_z_m(mach),
                              reference_area_m2=aero.reference_area_m2, sensor_z_m=sensor_z_m, thrust_N=thrust_N,
                              axial_force_N=axial_force_N, n_modes=n_modes, damping=damping)
    V = coef.V
    basis = model.modal_analysis()
    labels = tuple(m.label for m in coef.modes)
    idx = tuple(basis.labels.index(lab) for lab in labels)
    if tuple(basis.labels[:3]) != RIGID_LABELS:
        raise FlexlvError("aeroelastic_plant needs a model with the vehicle's three rigid modes")
    t_shape, r_shape = _rigid_shapes(model)
    Psi = np.column_stack([-t_shape, r_shape] + [basis.shapes[:, j] for j in idx])
    n_c = Psi.shape[1]
    Mfe = model.M
    MPsi = Mfe @ Psi
    mass = np.diag(np.einsum("ij,ij->j", Psi, np.asarray(MPsi)))
    am = aero_matrices(model, aero, mach=mach, q_bar_Pa=coef.q_bar_Pa, speed_m_s=V)
    Ka = Psi.T @ am.stiffness @ Psi
    Ca = Psi.T @ am.damping @ Psi
    bw = Psi.T @ am.wind
    freq = np.array([m.freq_rad for m in coef.modes])
    zeta = np.array([m.damping for m in coef.modes])
    keep = np.ones((n_c, n_c), bool)
    if not elastic_aero:
        keep[2:, :] = keep[:, 2:] = False
    Ka_used, bw_used = np.where(keep, Ka, 0.0), bw.copy()
    Ca_used = np.where(keep, Ca, 0.0)
    if not elastic_aero:
        bw_used[2:] = 0.0
    if not pitch_damping:
        Ca_used[:, 1] = 0.0
    stiff = np.zeros((n_c, n_c))
    stiff[2:, 2:] = np.diag(freq ** 2)
    stiff += Ka_used
    stiff[0, 1] += coef.thrust_N - coef.axial_force_N  # thrust and drag tilted with the body: m a4 = -(T - A)
    damp = np.zeros((n_c, n_c))
    damp[2:, 2:] = np.diag(2 * zeta * freq)
    damp += Ca_used
    B, names = model.engine_loads()
    engines = model.vehicle.engines
    scale = coef.thrust_N / sum(e.thrust_N for e in engines)
    b_delta = sum(e.thrust_N * B[:, names.index(f"{e.name}_lat")] for e in engines) * scale
    Bg = np.column_stack([-(Psi.T @ b_delta), bw_used])

    # first-order form in the coefficient plant's state order z, zdot, theta, thetadot, eta, etadot
    minv = 1.0 / np.diag(mass)
    A = np.zeros((2 * n_c, 2 * n_c))
    pos, vel = np.arange(0, 2 * n_c, 2), np.arange(1, 2 * n_c, 2)
    A[pos, vel] = 1.0
    A[np.ix_(vel, pos)] = -minv[:, None] * stiff
    A[np.ix_(vel, vel)] = -minv[:, None] * damp
    Bss = np.zeros((2 * n_c, 2))
    Bss[vel] = minv[:, None] * Bg
    sigma = np.array([m.sensor_slope for m in coef.modes])
    phi = np.array([m.sensor_disp for m in coef.modes])
    n_m = len(labels)
    C = np.zeros((5 + 2 * n_m, 2 * n_c))
    D = np.zeros((5 + 2 * n_m, 2))
    C[0, 2] = C[1, 3] = C[2, 0] = C[3, 1] = 1.0
    C[0, pos[2:]] = C[1, vel[2:]] = sigma
    C[2, pos[2:]] = C[3, vel[2:]] = -phi
    C[4, 1], C[4, 2], D[4, 1] = 1.0 / V, 1.0, -1.0
    for i in range(n_m):
        C[5 + i, pos[2 + i]] = 1.0
        C[5 + n_m + i, vel[2 + i]] = 1.0
    states = coef.state_labels()
    outputs = list(PLANT_OUTPUTS) + [f"eta_{lab}" for lab in labels] + [f"etadot_{lab}" for lab in labels]
    sys = control.ss(A, Bss, C, D, inputs=["delta", "alpha_w"], outputs=outputs, states=states,
                     name="aeroelastic_pitch_plant")
    return AeroelasticPlant(coefficients=coef, system=sys, elastic_aero=bool(elastic_aero),
                            pitch_damping=bool(pitch_damping), mass=mass, damping=damp, stiffness=stiff, inputs=Bg,
                            aero_stiffness=Ka, aero_damping=Ca, aero_wind=bw, shapes=Psi,
                            part_shapes=np.asarray(model.part_displacements(Psi)), mode_labels=labels,
                            mode_indices=idx, time_s=float(time_s), mach=mach, q_bar_Pa=coef.q_bar_Pa,
                            speed_m_s=V, altitude_m=float(altitude_m), model=model,
                            nodal_force_N_per_rad=am.nodal_force_N_per_rad)


def _flight_point(vehicle, t_s: float, ascent, drag: bool):
    """(frozen vehicle, ascent, conditions, V, q_bar, Mach, altitude, thrust, axial force) at t_s."""
    from .flight.depletion import thrust_N
    from .trajectory import ascent as fly

    if vehicle.aero is None:
        raise FlexlvError(f"vehicle {vehicle.name!r} has no [aero] section: the aeroelastic plant needs the "
                          f"normal-force-slope distribution (docs/vehicle-file.md, [aero])")
    t = check_finite(t_s, "t_s", allow_bool=False)
    frozen = vehicle.at_time(t)  # checks t in [0, flight_end_s]
    if ascent is None:
        ascent = fly(vehicle=vehicle, drag=drag) if drag else fly(vehicle=vehicle)
    cond = flight_conditions(ascent)
    q_bar = cond.q_bar_at(t)
    mach = cond.mach_at(t)
    V = float(np.interp(t, cond.t, cond.speed_m_s))
    alt = float(np.interp(t, cond.t, cond.altitude_m))
    if not V > 0:
        raise FlexlvError(f"t_s = {t:g} s: the speed is {V:g} m/s; the plant needs V > 0 (choose a later time)")
    thrust = float(thrust_N(vehicle, t))
    axial = 0.0
    if drag:
        if vehicle.axial_force is None:
            raise FlexlvError(f"drag=True but vehicle {vehicle.name!r} has no [aero.axial] C_A table")
        axial = float(vehicle.axial_force.coefficient(mach)) * q_bar * vehicle.axial_force.reference_area_m2
    return frozen, cond, V, q_bar, mach, alt, thrust, axial


def _sensor(vehicle, sensor_z_m):
    if sensor_z_m is not None:
        return sensor_z_m
    s = vehicle.study_settings().sensor_z_m
    return 15.0 if s is None else s


def aeroelastic_pitch_plant(vehicle, t_s: float, method: str = "double-compatible", n_modes: int | None = None,
                            ascent=None, *, sensor_z_m: float | None = None, damping=0.005, drag: bool = False,
                            elastic_aero: bool = True, pitch_damping: bool = True) -> AeroelasticPlant:
    """The pitch plant with aerodynamics of a vehicle at a flight time.

    Every number is derived: the frozen vehicle ``vehicle.at_time(t_s)``
    (remaining propellant, remaining parts and their aero components), its
    FE or reduced model (``method``), q_bar, Mach and V from
    :func:`flexlv.aero.flight_conditions` of the (variable-mass) ascent, the
    thrust from the depletion bookkeeping (:func:`flexlv.flight.thrust_N`),
    C_N_alpha and x_cp from ``vehicle.aero`` at that Mach, the axial force
    ``C_A q_bar S`` when ``drag`` (then the ascent flies with drag too).

    Parameters
    ----------
    vehicle : Vehicle
        A vehicle with an ``[aero]`` section (e.g. ``example_vehicle("paper_flight")``).
    t_s : float
        Flight time (s), in ``[0, vehicle.flight_end_s]``, with V > 0.
    method : str
        ``"fem"`` or a reduction method of :func:`flexlv.reduce`.
    n_modes : int, optional
        Bending modes kept (default: all that the gimbal excites and the sensor sees).
    ascent : Ascent, optional
        The trajectory (default ``flexlv.ascent(vehicle=vehicle)``, drag-free unless ``drag``).
    sensor_z_m : float, optional
        Sensor station (default the vehicle's ``[study] sensor_z_m``, else 15 m).
    damping : float or sequence of float
        Structural damping ratio of the bending modes.
    drag : bool
        Axial drag from ``[aero.axial]`` in the ascent and in ``a4``.
    elastic_aero, pitch_damping : bool
        As :func:`aeroelastic_plant`.

    Returns
    -------
    AeroelasticPlant

    Raises
    ------
    FlexlvError
        A vehicle without ``[aero]``, a time outside the flight, a bad method or argument.

    Examples
    --------
    >>> import flexlv
    >>> p = aeroelastic_pitch_plant(flexlv.example_vehicle("paper_flight"), 60.0, n_modes=2)
    >>> p.system.input_labels, p.system.output_labels[:5]
    (['delta', 'alpha_w'], ['theta', 'q', 'z', 'zdot', 'alpha'])
    """
    from .cms import reduce
    from .fem import fem_model

    frozen, cond, V, q_bar, mach, alt, thrust, axial = _flight_point(vehicle, t_s, ascent, drag)
    if not isinstance(method, str):
        raise FlexlvError(f"method must be a string ('fem' or a reduction method), got {method!r}")
    model = fem_model(frozen) if method == "fem" else reduce(frozen, method)
    return aeroelastic_plant(model, frozen.aero, speed_m_s=V, q_bar_Pa=q_bar, mach=mach,
                             sensor_z_m=_sensor(vehicle, sensor_z_m), thrust_N=thrust, axial_force_N=axial,
                             n_modes=n_modes, damping=damping, elastic_aero=elastic_aero,
                             pitch_damping=pitch_damping, time_s=float(t_s), altitude_m=alt)


@dataclass(frozen=True)
class CoefficientsAlongFlight:
    """Rigid-body coefficients of the pitch plant versus flight time.

    Attributes
    ----------
    times_s : ndarray
        Flight times (s).
    coefficients : tuple of PitchCoefficients
        One per time (rigid body only: no bending modes).
    max_q_time_s : float
        Max-Q time of the ascent (s).
    """

    times_s: np.ndarray = field(repr=False)
    coefficients: tuple = field(repr=False)
    max_q_time_s: float = math.nan

    def _get(self, name: str) -> np.ndarray:
        return np.array([getattr(c, name) for c in self.coefficients], dtype=float)

    @property
    def A6(self) -> np.ndarray:
        """mu_alpha (1/s^2) versus time."""
        return self._get("A6")

    @property
    def K1(self) -> np.ndarray:
        """mu_c (1/s^2 per rad) versus time."""
        return self._get("K1")

    @property
    def q_bar_Pa(self) -> np.ndarray:
        """Dynamic pressure (Pa) versus time."""
        return self._get("q_bar_Pa")

    @property
    def instability_root_rad_s(self) -> np.ndarray:
        """Largest real part of the rigid poles (1/s) versus time (0 where stable)."""
        return np.array([c.instability_root_rad_s for c in self.coefficients])

    @property
    def sqrt_A6(self) -> np.ndarray:
        """sqrt(A6) (1/s) where A6 > 0, else 0: the drift-free divergence rate."""
        return np.sqrt(np.maximum(self.A6, 0.0))

    def to_json(self) -> dict:
        """Times, the max-Q time and every coefficient per time (plain JSON)."""
        keys = ("A6", "K1", "a1", "a3", "a4", "V", "q_bar_Pa", "cn_alpha_per_rad", "centre_of_pressure_z_m",
                "mass_centre_z_m", "mass_kg", "pitch_inertia_kg_m2", "thrust_N", "axial_force_N")
        d = {"times_s": [float(t) for t in self.times_s], "max_q_time_s": float(self.max_q_time_s),
             "instability_root_rad_s": self.instability_root_rad_s.tolist()}
        for k in keys:
            d[k] = self._get(k).tolist()
        return d

    def plot(self, axes=None):
        """The instability root and A6, K1 versus time (:func:`flexlv.aeroelastic_plots.instability_root_figure`).

        Parameters
        ----------
        axes : sequence of 2 Axes, optional
        """
        from .aeroelastic_plots import instability_root_figure
        return instability_root_figure(self, axes=axes)


def pitch_coefficients_along_flight(vehicle, times, ascent=None, *, drag: bool = False,
                                    method: str = "double-compatible") -> CoefficientsAlongFlight:
    """Rigid-body pitch coefficients (A6, K1, a1, a3, a4, the instability root) along the flight.

    Parameters
    ----------
    vehicle : Vehicle
        With an ``[aero]`` section.
    times : array_like
        Flight times (s), each in ``[0, flight_end_s]`` with V > 0.
    ascent : Ascent, optional
        Default ``flexlv.ascent(vehicle=vehicle)`` (drag-free unless ``drag``).
    drag : bool
        Axial drag (``[aero.axial]``) in the ascent and in ``a4``.
    method : str
        Structural model for the (unused here) modal part; the rigid
        coefficients come from the mass bookkeeping and do not depend on it.

    Returns
    -------
    CoefficientsAlongFlight

    Examples
    --------
    >>> import flexlv
    >>> c = pitch_coefficients_along_flight(flexlv.example_vehicle("paper_flight"), [30.0, 60.0])
    >>> bool(np.all(c.A6 > 0))      # centre of pressure ahead of the mass centre: unstable
    True
    """
    from .cms import reduce
    from .fem import fem_model
    from .trajectory import ascent as fly

    t = np.atleast_1d(np.asarray(times, dtype=float))
    if t.ndim != 1 or t.size < 1 or not np.all(np.isfinite(t)):
        raise FlexlvError(f"times must be finite flight times (s), got {times!r}")
    if vehicle.aero is None:
        raise FlexlvError(f"vehicle {vehicle.name!r} has no [aero] section (docs/vehicle-file.md)")
    if ascent is None:
        ascent = fly(vehicle=vehicle, drag=drag) if drag else fly(vehicle=vehicle)
    out = []
    for tk in t:
        frozen, cond, V, q_bar, mach, alt, thrust, axial = _flight_point(vehicle, float(tk), ascent, drag)
        model = fem_model(frozen) if method == "fem" else reduce(frozen, method)
        out.append(pitch_coefficients(model, speed_m_s=V, q_bar_Pa=q_bar, cn_alpha_per_rad=frozen.aero.cn_alpha(mach),
                                      centre_of_pressure_z_m=frozen.aero.centre_of_pressure_z_m(mach),
                                      reference_area_m2=frozen.aero.reference_area_m2,
                                      sensor_z_m=_sensor(vehicle, None), thrust_N=thrust, axial_force_N=axial,
                                      n_modes=0))
    return CoefficientsAlongFlight(t, tuple(out), flight_conditions(ascent).max_q_time_s)

