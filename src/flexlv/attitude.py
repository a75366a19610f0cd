"""Closed-loop attitude control of the flexible vehicle (beyond the paper).

The pitch-plane loop: the gimbal angle delta of all engines (through a TVC
actuator with transport delay) drives the free-flying vehicle; attitude and
rate sensors at a station see the rigid pitch plus the local mode slopes; a
PD autopilot with a bending filter closes the loop.  Margins are computed
band by band from the loop frequency response on a grid clustered at every
lightly damped mode (python-control's ``stability_margins`` goes through a
transfer-function conversion that is unreliable with dozens of lightly damped
modes), and cross-checked against the closed-loop poles of the
``control.interconnect`` system.

Conventions: the plant's pitch gain is negative (a lateral thrust force below
the mass centre pitches the nose the other way: theta'' = -mu delta, with
mu = F z_cg / I the control effectiveness); the autopilot's gain sign absorbs
it, so that the return ratio L(s) ~ (Kp + Kd s)/s^2 at low frequency.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import control
import numpy as np

from .errors import FlexlvError
from .model import StructuralModel
from .plant import ModalPlant, modal_plant

__all__ = ["Actuator", "FilterSection", "Autopilot", "DesignTargets", "PitchPlant", "pitch_plant",
           "design_autopilot", "default_bending_filter", "loop_frequency_response", "margins", "MarginReport",
           "closed_loop", "closed_loop_poles", "nyquist_unstable_poles", "DEFAULT_SENSOR_Z", "closed_loop_flight", "robustness_sweep", "margin_grid"]


# ------------------------------------------------------------------ blocks
@dataclass(frozen=True)
class Actuator:
    """TVC actuator: second order, with a transport delay by Pade approximation.

    Parameters
    ----------
    bandwidth_rad_s : float
        Natural frequency (rad/s).
    damping : float
    delay_s : float
        Transport delay (s); 0 for none.
    pade_order : int
    """

    bandwidth_rad_s: float = 70.0
    damping: float = 0.7
    delay_s: float = 0.02
    pade_order: int = 2

    def __post_init__(self) -> None:
        if not np.isfinite(self.bandwidth_rad_s) or self.bandwidth_rad_s <= 0:
            raise FlexlvError(f"actuator bandwidth must be positive (rad/s), got {self.bandwidth_rad_s!r}")
        if not np.isfinite(self.damping) or self.damping <= 0:
            raise FlexlvError(f"actuator damping must be positive, got {self.damping!r}")
        if not np.isfinite(self.delay_s) or self.delay_s < 0:
            raise FlexlvError(f"actuator delay must be >= 0 s, got {self.delay_s!r}")
        if not isinstance(self.pade_order, int) or self.pade_order < 1:
            raise FlexlvError(f"Pade order must be a positive integer, got {self.pade_order!r}")

    def transfer_function(self) -> control.TransferFunction:
        w, z = self.bandwidth_rad_s, self.damping
        G = control.tf([w * w], [1.0, 2 * z * w, w * w])
        if self.delay_s > 0:
            G = G * control.tf(*control.pade(self.delay_s, self.pade_order))
        return G

    def system(self) -> control.StateSpace:
        """``delta_cmd`` (rad) -> ``delta`` (rad)."""
        return control.ss(self.transfer_function(), inputs="delta_cmd", outputs="delta", name="actuator")


@dataclass(frozen=True)
class FilterSection:
    """One second-order filter section.

    ``kind="notch"``: (s^2 + 2 zeta_z w s + w^2)/(s^2 + 2 zeta w s + w^2) with
    zeta_z = zeta 10^(-depth_db/20), i.e. ``depth_db`` of attenuation at
    ``freq_hz`` exactly.  ``kind="lowpass"``: w^2/(s^2 + 2 zeta w s + w^2).
    """

    kind: str
    freq_hz: float
    zeta: float = 0.5
    depth_db: float = 20.0

    def __post_init__(self) -> None:
        if self.kind not in ("notch", "lowpass"):
            raise FlexlvError(f"filter kind must be 'notch' or 'lowpass', got {self.kind!r}")
        if not np.isfinite(self.freq_hz) or self.freq_hz <= 0:
            raise FlexlvError(f"filter frequency must be positive (Hz), got {self.freq_hz!r}")
        if not 0 < self.zeta < 5:
            raise FlexlvError(f"filter damping must be in (0, 5), got {self.zeta!r}")
        if self.kind == "notch" and not self.depth_db > 0:
            raise FlexlvError(f"notch depth must be positive (dB), got {self.depth_db!r}")

    def transfer_function(self) -> control.TransferFunction:
        w = 2 * np.pi * self.freq_hz
        den = [1.0, 2 * self.zeta * w, w * w]
        if self.kind == "lowpass":
            return control.tf([w * w], den)
        zz = self.zeta * 10 ** (-self.depth_db / 20)
        return control.tf([1.0, 2 * zz * w, w * w], den)


@dataclass(frozen=True)
class DesignTargets:
    """Stability-margin targets of the attitude loop."""

    gain_margin_db: float = 6.0
    phase_margin_deg: float = 30.0
    delay_margin_s: float = 0.1
    bending_gain_margin_db: float = 12.0
    bending_phase_margin_deg: float = 30.0
    bending_max_hz: float = 100.0


@dataclass(frozen=True)
class Autopilot:
    """PD attitude law with a bending filter: u = g (Kp (theta_cmd - theta_s) + Kd (q_cmd - q_s)), delta_cmd = F(s) u.

    The rate command ``q_cmd`` (the derivative of the attitude program) makes
    a ramp in attitude track with no steady error.

    Attributes
    ----------
    kp : float
        Attitude gain (1/s^2 after the effectiveness normalisation).
    kd : float
        Rate gain (1/s).
    gain : float
        ``-1/mu``: turns the normalised law into a gimbal angle (rad per rad/s^2).
    filters : tuple of FilterSection
    actuator : Actuator
    """

    kp: float
    kd: float
    gain: float
    filters: tuple[FilterSection, ...] = ()
    actuator: Actuator = field(default_factory=Actuator)

    def filter_tf(self) -> control.TransferFunction:
        F = control.tf([1.0], [1.0])
        for f in self.filters:
            F = F * f.transfer_function()
        return F

    def without_filter(self) -> "Autopilot":
        return replace(self, filters=())

    def controller(self) -> control.StateSpace:
        """Inputs ``theta_cmd, q_cmd, theta_s, q_s`` (rad, rad/s) -> output ``delta_cmd`` (rad)."""
        g = self.gain
        pd = control.ss([], [], [], [[g * self.kp, g * self.kd, -g * self.kp, -g * self.kd]],
                        inputs=["theta_cmd", "q_cmd", "theta_s", "q_s"], outputs="u", name="pd")
        filt = control.ss(self.filter_tf(), inputs="u", outputs="delta_cmd", name="bending_filter")
        return control.interconnect([pd, filt], inputs=["theta_cmd", "q_cmd", "theta_s", "q_s"],
                                    outputs="delta_cmd", name="autopilot")


# ------------------------------------------------------------------ plant
#: Default sensor station (m): near the upper joint, where the loop without
#: bending filter is destabilised by the first bending mode.
DEFAULT_SENSOR_Z = 15.0


@dataclass(frozen=True)
class PitchPlant:
    """Pitch-plane plant from the gimbal angle to the sensors.

    Attributes
    ----------
    modal : ModalPlant
        Rigid pitch plus every elastic mode the loop sees; outputs
        ``theta_s, q_s`` (rotation and rate at the sensor) and ``accel``
        (lateral acceleration at ``accel_z_m``, m/s^2).
    accel_feedthrough : float
        Lateral acceleration of the rigid translation per unit delta
        (m/s^2/rad), a pure feed-through (the translation has no state here).
    mu : float
        Control effectiveness F z_cg / I (1/s^2 per rad).
    sensor_z_m, accel_z_m : float
    """

    modal: ModalPlant
    accel_feedthrough: float
    mu: float
    sensor_z_m: float
    accel_z_m: float

    def system(self) -> control.StateSpace:
        """``delta`` -> ``theta_s, q_s, accel`` with named states."""
        A, B, C, D = self.modal.state_space_matrices()
        D = D.copy()
        D[2, 0] += self.accel_feedthrough
        return control.ss(A, B, C, D, inputs="delta", outputs=["theta_s", "q_s", "accel"],
                          states=self.modal.state_labels(), name="vehicle")

    @property
    def n_bending(self) -> int:
        return self.modal.n_modes - self.modal.n_rigid


def pitch_plant(model: StructuralModel, sensor_z: float = DEFAULT_SENSOR_Z, accel_z: float | None = None,
                bending_damping: float = 0.005, effectiveness: float = 1.0, freq_scale: float = 1.0,
                n_modes: int | None = None) -> PitchPlant:
    """The free-flying pitch-plane plant of a structural model.

    Parameters
    ----------
    model : StructuralModel
        FEM or reduced model.
    sensor_z : float
        Station (m) of the attitude and rate sensors (on the main part).
    accel_z : float, optional
        Station of the lateral accelerometer (default: the sensor station).
    bending_damping : float
        Modal damping ratio of the bending modes (default 0.5 %).
    effectiveness : float
        Scale of the thrust-vector control effectiveness (robustness studies).
    freq_scale : float
        Scale of every bending frequency (robustness studies).
    n_modes : int, optional
        Structural modes used (default: all of a dense model).
    """
    for name, v in (("effectiveness", effectiveness), ("freq_scale", freq_scale)):
        if not np.isfinite(v) or v <= 0:
            raise FlexlvError(f"{name} must be positive, got {v!r}")
    accel_z = sensor_z if accel_z is None else accel_z
    outs = [f"theta_z{sensor_z:g}", f"thetadot_z{sensor_z:g}", f"wddot_z{accel_z:g}"]
    try:
        full = modal_plant(model, inputs=["delta"], outputs=outs, damping=bending_damping, rigid_body=True,
                           n_modes=n_modes)
    except FlexlvError as exc:
        raise FlexlvError(f"sensor station: {exc}") from None
    labels = list(full.mode_labels)
    if full.n_rigid != 3 or labels[:3] != ["rigid_axial", "rigid_transverse", "rigid_pitch"]:
        raise FlexlvError("the pitch plant needs a model with the vehicle's three rigid modes")
    coupling = np.abs(full.B[:, 0]) * np.linalg.norm(full.C[:2], axis=0)
    keep = [2] + [k for k in range(3, full.n_modes) if coupling[k] > 1e-12 * coupling.max()]
    freq = full.freq_rad[keep].copy()
    freq[1:] *= freq_scale
    damp = full.damp[keep].copy()
    damp[1:] *= freq_scale  # same damping ratio at the scaled frequency
    mp = ModalPlant(freq_rad=freq, damp=damp, B=full.B[keep] * effectiveness, C=full.C[:, keep], order=full.order,
                    n_rigid=1, input_names=("delta",), output_names=("theta_s", "q_s", "accel"),
                    mode_labels=tuple(labels[k] for k in keep), method=full.method)
    accel_ff = float(full.C[2, 1] * full.B[1, 0]) * effectiveness
    mu = -float(full.C[0, 2] * full.B[2, 0]) * effectiveness  # theta'' = -mu delta (rigid pitch)
    return PitchPlant(mp, accel_ff, mu, float(sensor_z), float(accel_z))


# ------------------------------------------------------------------ design
def default_bending_filter(plant: PitchPlant, notch_depth_db: float = 30.0, lowpass_hz: float | None = None):
    """Notch on the first bending mode plus a second-order low-pass.

    The low-pass (default: at 0.3 times the first bending frequency, damping
    0.5) gain-stabilises the higher modes; the wide notch (zeta 1.0, 30 dB at
    the first bending frequency) the first one.  Chosen, among the few
    variants tried, for the most robust margins over the robustness box
    (README: 21 of 27 cases meet every target, all 27 stable).
    """
    f1 = plant.modal.freq_rad[1] / (2 * np.pi)
    lp = 0.3 * f1 if lowpass_hz is None else lowpass_hz
    return (FilterSection("notch", f1, zeta=1.0, depth_db=notch_depth_db), FilterSection("lowpass", lp, zeta=0.5))


def design_autopilot(plant: PitchPlant, crossover_rad_s: float = 1.0, damping: float = 0.7,
                     filters=None, actuator: Actuator | None = None) -> Autopilot:
    """A PD autopilot placing the rigid-body closed-loop poles, with a bending filter.

    Kp = wc^2, Kd = 2 zeta wc on the normalised rigid plant theta'' = u
    (gain -1/mu), so the rigid loop crosses over near ``crossover_rad_s``.

    Parameters
    ----------
    plant : PitchPlant
    crossover_rad_s : float
        Rigid-body closed-loop natural frequency (rad/s).
    damping : float
        Rigid-body closed-loop damping ratio.
    filters : tuple of FilterSection, optional
        Default: :func:`default_bending_filter`.  ``()`` for none.
    actuator : Actuator, optional
    """
    if not np.isfinite(crossover_rad_s) or crossover_rad_s <= 0:
        raise FlexlvError(f"crossover frequency must be positive (rad/s), got {crossover_rad_s!r}")
    if plant.mu <= 0:
        raise FlexlvError("the gimbal has no pitch authority on this vehicle (mu <= 0)")
    filters = default_bending_filter(plant) if filters is None else tuple(filters)
    return Autopilot(kp=crossover_rad_s**2, kd=2 * damping * crossover_rad_s, gain=-1.0 / plant.mu,
                     filters=filters, actuator=actuator or Actuator())


# ------------------------------------------------------------------ analysis
def _eval_tf(G: control.TransferFunction, omega: np.ndarray) -> np.ndarray:
    return np.asarray(G(1j * omega)).reshape(-1)


def margin_grid(plant: PitchPlant, fmax_hz: float = 200.0, n_base: int = 4000, n_mode: int = 161) -> np.ndarray:
    """Frequencies (rad/s): log-spaced, plus a dense cluster (+-15 half-power bandwidths) at every mode."""
    w = [np.logspace(-3, np.log10(2 * np.pi * fmax_hz), n_base)]
    for wi, ci in zip(plant.modal.freq_rad[1:], plant.modal.damp[1:]):
        if wi > 2 * np.pi * fmax_hz:
            continue
        half = max(ci / 2, 1e-6 * wi)  # half-power half-width zeta wi
        w.append(wi + half * np.linspace(-15, 15, n_mode))
    w = np.unique(np.concatenate(w))
    return w[w > 0]


def loop_frequency_response(plant: PitchPlant, autopilot: Autopilot, omega: np.ndarray, rigid_only: bool = False):
    """Return ratio L(jw) broken at the actuator input.

    ``L = g (Kp P_theta + Kd P_q) A F``: with this sign the loop is a standard
    negative-feedback loop (Nyquist about -1).
    """
    from .modal_response import modal_frf
    mp = plant.modal
    if rigid_only:
        mp = ModalPlant(mp.freq_rad[:1], mp.damp[:1], mp.B[:1], mp.C[:, :1], mp.order, 1, mp.input_names,
                        mp.output_names, mp.mode_labels[:1], mp.method)
    H = modal_frf(mp, omega)[:, 0, :]
    A = _eval_tf(autopilot.actuator.transfer_function(), omega)
    F = _eval_tf(autopilot.filter_tf(), omega)
    return autopilot.gain * (autopilot.kp * H[0] + autopilot.kd * H[1]) * A * F


def _crossings(x: np.ndarray, y: np.ndarray, level: float) -> list[tuple[int, float]]:
    """Indices k and interpolated abscissae where y crosses ``level`` between k and k+1."""
    s = y - level
    idx = np.flatnonzero(np.sign(s[:-1]) * np.sign(s[1:]) < 0)
    out = []
    for k in idx:
        t = s[k] / (s[k] - s[k + 1])
        out.append((int(k), float(x[k] + t * (x[k + 1] - x[k]))))
    return out


def _wrap180(deg: np.ndarray) -> np.ndarray:
    return (np.asarray(deg) + 180.0) % 360.0 - 180.0


@dataclass(frozen=True)
class MarginReport:
    """Margins of the attitude loop.

    Attributes
    ----------
    rigid : dict
        ``gain_margin_db`` (at the phase crossover above the rigid-body
        crossover), ``phase_margin_deg``, ``delay_margin_s``,
        ``crossover_rad_s``, of the rigid-body loop.
    modes : list of dict
        Per bending mode up to ``bending_max_hz``: ``freq_hz``,
        ``stabilised_by`` (``"gain"`` or ``"phase"``), ``loop_gain_db``
        (peak of |L| near the mode), ``phase_margin_deg`` (at the gain
        crossings near the mode; None when gain-stabilised), ``meets_target``.
    closed_loop_stable : bool
        From the closed-loop poles of the interconnected system.
    max_pole_real : float
        Largest real part of the closed-loop poles (1/s).
    targets_met : bool
    """

    rigid: dict
    modes: list
    closed_loop_stable: bool
    max_pole_real: float
    targets_met: bool
    targets: DesignTargets

    def to_json(self) -> dict:
        return {"rigid": {k: self.rigid[k] for k in ("gain_margin_db", "phase_margin_deg", "delay_margin_s")},
                "modes": [{k: m[k] for k in ("freq_hz", "stabilised_by", "loop_gain_db", "phase_margin_deg")}
                          for m in self.modes],
                "closed_loop_stable": self.closed_loop_stable}


def margins(plant: PitchPlant, autopilot: Autopilot, targets: DesignTargets | None = None,
            omega: np.ndarray | None = None) -> MarginReport:
    """Rigid-body and band-by-band bending margins, and the closed-loop verdict."""
    targets = targets or DesignTargets()
    omega = margin_grid(plant, fmax_hz=max(200.0, 1.5 * targets.bending_max_hz)) if omega is None else omega
    for f in autopilot.filters:
        if 2 * np.pi * f.freq_hz >= omega.max():
            raise FlexlvError(f"filter frequency {f.freq_hz:g} Hz is above the analysis grid "
                              f"(up to {omega.max() / (2 * np.pi):g} Hz); lower it or widen the grid")
    # rigid-body loop
    Lr = loop_frequency_response(plant, autopilot, omega, rigid_only=True)
    mag_r = np.abs(Lr)
    ph_r = np.degrees(np.unwrap(np.angle(Lr)))
    gx = _crossings(np.log(omega), np.log(mag_r), 0.0)
    if not gx:
        raise FlexlvError("the rigid-body loop has no gain crossover on the grid; check the autopilot gains")
    wc = [float(np.exp(x)) for _, x in gx]
    pms = [float(_wrap180(np.interp(np.log(w), np.log(omega), ph_r)) + 180.0) for w in wc]
    pms = [pm if pm <= 180 else pm - 360 for pm in pms]
    k_pm = int(np.argmin(pms))
    pm = pms[k_pm]
    dm = min(np.radians(p) / w for p, w in zip(pms, wc)) if pm > 0 else 0.0
    gms = []
    for lev in range(-5, 2):
        for _, x in _crossings(np.log(omega), ph_r, -180.0 + 360.0 * lev):
            w = float(np.exp(x))
            if w > wc[-1]:
                gms.append(-20 * np.log10(np.interp(x, np.log(omega), mag_r)))
    gm = float(min(gms)) if gms else float("inf")
    rigid = {"gain_margin_db": gm, "phase_margin_deg": pm, "delay_margin_s": float(dm), "crossover_rad_s": wc[k_pm]}
    # bending modes on the full loop
    L = loop_frequency_response(plant, autopilot, omega)
    mag = np.abs(L)
    ph = np.degrees(np.unwrap(np.angle(L)))
    modes = []
    for wi, ci, lab in zip(plant.modal.freq_rad[1:], plant.modal.damp[1:], plant.modal.mode_labels[1:]):
        if wi > 2 * np.pi * targets.bending_max_hz:
            continue
        half = max(ci / 2, 1e-6 * wi)
        band = (omega >= wi - 15 * half) & (omega <= wi + 15 * half)
        peak_db = float(20 * np.log10(mag[band].max()))
        entry = {"freq_hz": float(wi / (2 * np.pi)), "label": lab, "loop_gain_db": peak_db}
        if peak_db < 0:
            entry.update(stabilised_by="gain", phase_margin_deg=None,
                         meets_target=bool(-peak_db >= targets.bending_gain_margin_db))
        else:
            ob, mb, pb = omega[band], mag[band], ph[band]
            cross = _crossings(np.log(ob), np.log(mb), 0.0)
            pmi = [float(abs(_wrap180(np.interp(x, np.log(ob), pb) + 180.0))) for _, x in cross]
            p = min(pmi) if pmi else 0.0
            entry.update(stabilised_by="phase", phase_margin_deg=p,
                         meets_target=bool(p >= targets.bending_phase_margin_deg))
        modes.append(entry)
    poles = closed_loop_poles(plant, autopilot)
    max_re = float(poles.real.max())
    stable = bool(max_re < -1e-9)
    met = (stable and gm >= targets.gain_margin_db and pm >= targets.phase_margin_deg
           and dm >= targets.delay_margin_s and all(m["meets_target"] for m in modes))
    return MarginReport(rigid, modes, stable, max_re, bool(met), targets)


def nyquist_unstable_poles(plant: PitchPlant, autopilot: Autopilot, omega: np.ndarray | None = None) -> int:
    """Closed-loop right-half-plane poles by the Nyquist criterion, from the loop FRF alone.

    The contour runs up the imaginary axis with a small indentation around
    the rigid pitch double pole at s = 0 (where L ~ K/s^2 turns by -360 deg);
    the open loop has no other right-half-plane pole, so the closed loop has
    Z = -(winding of 1 + L)/360 unstable poles.  An independent check of the
    pole computation.
    """
    omega = margin_grid(plant) if omega is None else omega
    omega = np.concatenate([omega, np.logspace(np.log10(omega.max()) + 0.01, np.log10(omega.max()) + 3, 400)])
    one_plus_L = 1.0 + loop_frequency_response(plant, autopilot, omega)
    dphi = np.unwrap(np.angle(one_plus_L))
    winding_deg = 2 * np.degrees(dphi[-1] - dphi[0]) - 360.0
    return int(round(-winding_deg / 360.0))


def closed_loop(plant: PitchPlant, autopilot: Autopilot) -> control.StateSpace:
    """The attitude loop by ``control.interconnect``: inputs ``theta_cmd, q_cmd`` (and ``delta_nl``, an
    additive gimbal-angle disturbance), outputs ``theta_s, q_s, accel, delta_act, delta_cmd``."""
    veh = plant.system()
    act = autopilot.actuator.system()
    ap = autopilot.controller()
    sumblk = control.summing_junction(inputs=["delta_act", "delta_nl"], output="delta_in", name="nl_sum")
    act = control.ss(act, inputs="delta_cmd", outputs="delta_act", name="actuator")
    veh = control.ss(veh.A, veh.B, veh.C, veh.D, inputs="delta_in", outputs=["theta_s", "q_s", "accel"],
                     states=veh.state_labels, name="vehicle")
    return control.interconnect([veh, act, ap, sumblk], inputs=["theta_cmd", "q_cmd", "delta_nl"],
                                outputs=["theta_s", "q_s", "accel", "delta_act", "delta_cmd"], name="closed_loop")


def closed_loop_poles(plant: PitchPlant, autopilot: Autopilot) -> np.ndarray:
    """Poles of the closed loop (eigenvalues of the interconnected A)."""
    return np.linalg.eigvals(closed_loop(plant, autopilot).A)


# ------------------------------------------------------------------ flight
def closed_loop_flight(model: StructuralModel, autopilot: Autopilot, plant: PitchPlant, trajectory=None,
                       dt_s: float = 2e-3, n_iter: int = 3):
    """Track the pitch program over the powered flight, thrust at its true inclination.

    The loop is linear except for the thrust components F sin(delta),
    F cos(delta).  The lateral nonlinearity enters the loop as the gimbal
    disturbance ``delta_nl = sin(delta) - delta``, found by fixed-point
    iteration of exact linear simulations (``control.forced_response``;
    each pass shrinks the error by ~delta^2).  The elastic deflections are
    then the flexible plant's response (rigid motion removed) to the thrust
    components of the resulting delta(t).

    Returns
    -------
    dict
        ``time``, ``theta_cmd``, ``theta`` (sensed attitude, rad, from the
        initial attitude), ``delta`` (gimbal angle, rad), ``tracking_error``,
        ``deflections`` (``control.TimeResponseData`` of the elastic
        response), ``iterations`` (max change of delta per pass).
    """
    from .response import flight_response, flight_time_grid, thrust_inputs
    from .trajectory import ascent, pitch_angle
    for f in autopilot.filters:
        if f.freq_hz >= 0.5 / dt_s:
            raise FlexlvError(f"filter frequency {f.freq_hz:g} Hz is above the Nyquist frequency "
                              f"{0.5 / dt_s:g} Hz of the time step {dt_s:g} s; use a smaller dt")
    if trajectory is None:
        trajectory = ascent(vehicle=model.vehicle)
    T = flight_time_grid(float(trajectory.t[-1]), dt_s)
    prog = trajectory.parameters.pitch_program
    theta_cmd = pitch_angle(prog, T) - pitch_angle(prog, np.array([0.0]))[0]
    # the program's rate: constant on each segment (the kinks fall on grid points)
    seg_rate = np.diff(np.deg2rad(prog.theta_deg)) / np.diff(prog.times_s)
    k = np.clip(np.searchsorted(prog.times_s, T, side="right") - 1, 0, len(seg_rate) - 1)
    q_cmd = np.where((T >= prog.times_s[0]) & (T < prog.times_s[-1]), seg_rate[k], 0.0)
    sys = closed_loop(plant, autopilot)
    nl = np.zeros_like(T)
    history = []
    for _ in range(n_iter):
        r = control.forced_response(sys, T, np.vstack([theta_cmd, q_cmd, nl]))
        delta = r.outputs[list(r.output_labels).index("delta_act")] + nl
        new_nl = np.sin(delta) - delta
        history.append(float(np.abs(new_nl - nl).max()))
        nl = new_nl
    theta = r.outputs[list(r.output_labels).index("theta_s")]
    U, names = thrust_inputs(model.vehicle, delta)
    from .modal_response import modal_forced_response
    from .response import FLIGHT_OUTPUTS
    defl = modal_forced_response(model, T, U, inputs=list(names), outputs=list(FLIGHT_OUTPUTS),
                                 damping=float(plant.modal.damping_ratio[1]), rigid_body=False)
    return {"time": T, "theta_cmd": theta_cmd, "theta": theta, "delta": delta, "tracking_error": theta_cmd - theta,
            "deflections": defl, "iterations": history}


# ------------------------------------------------------------------ robustness
def robustness_sweep(model: StructuralModel, autopilot: Autopilot, sensor_z: float,
                     freq_scales=(0.8, 1.0, 1.2), dampings=(0.0025, 0.005, 0.02), effectiveness=(0.7, 1.0, 1.3),
                     targets: DesignTargets | None = None) -> list[dict]:
    """Margins over a box of bending frequency, bending damping and control effectiveness.

    The autopilot is held fixed (designed on the nominal plant).  Each row:
    the parameters, the rigid margins, the smallest bending gain margin (dB,
    gain-stabilised modes) and phase margin (phase-stabilised modes), and
    the closed-loop verdict.
    """
    rows = []
    for fs in freq_scales:
        for z in dampings:
            for eff in effectiveness:
                p = pitch_plant(model, sensor_z, bending_damping=z, effectiveness=eff, freq_scale=fs)
                rep = margins(p, autopilot, targets)
                gain_modes = [-m["loop_gain_db"] for m in rep.modes if m["stabilised_by"] == "gain"]
                phase_modes = [m["phase_margin_deg"] for m in rep.modes if m["stabilised_by"] == "phase"]
                rows.append({"freq_scale": fs, "bending_damping": z, "effectiveness": eff,
                             "gain_margin_db": rep.rigid["gain_margin_db"],
                             "phase_margin_deg": rep.rigid["phase_margin_deg"],
                             "delay_margin_s": rep.rigid["delay_margin_s"],
                             "min_bending_gain_margin_db": min(gain_modes) if gain_modes else float("inf"),
                             "min_bending_phase_margin_deg": min(phase_modes) if phase_modes else float("inf"),
                             "closed_loop_stable": rep.closed_loop_stable, "targets_met": rep.targets_met})
    return rows
