"""Margins of the attitude loop from its frequency response, band by band, and a Nyquist count."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ..errors import FlexlvError
from ..pitch_plant import PitchPlant
from ..plant import ModalPlant
from .closed_loop import closed_loop_poles
from .design import Autopilot, DesignTargets
from .loop_margins import StabilityMargins, loop_margins

__all__ = ["margin_grid", "loop_frequency_response", "loop_transfer", "LoopMargins", "BendingModeMargin",
           "MarginReport", "margins", "nyquist_unstable_poles"]


def _eval_tf(G: control.TransferFunction, omega: np.ndarray) -> np.ndarray:
    return np.asarray(G(1j * omega)).reshape(-1)


def margin_grid(plant: PitchPlant, fmax_hz: float = 200.0, n_base: int = 4000, n_mode: int = 161) -> np.ndarray:
    """Build the margin analysis grid: log-spaced, plus a dense cluster at every bending mode.

    Parameters
    ----------
    plant : PitchPlant
        The pitch plant; its bending modes (``plant.modal.freq_rad[1:]``,
        rad/s, and damping coefficients, 1/s) place the clusters.
    fmax_hz : float
        Top of the log-spaced grid (Hz); modes above it get no cluster.
    n_base : int
        Points of the log-spaced grid from 1e-3 rad/s to ``fmax_hz``.
    n_mode : int
        Points of each mode's cluster, spanning +-15 half-power half-widths
        (``c_i / 2``, at least 1e-6 omega_i) about the mode.

    Returns
    -------
    ndarray
        Sorted, unique, positive frequencies (rad/s).

    Examples
    --------
    >>> import flexlv, numpy as np
    >>> from flexlv.pitch_plant import pitch_plant
    >>> p = pitch_plant(flexlv.reduce(flexlv.paper_vehicle(), "double-compatible"))
    >>> w = margin_grid(p)
    >>> float(w.min()), bool(np.all(np.diff(w) > 0))
    (0.001, True)
    """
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

    Parameters
    ----------
    plant : PitchPlant
        The pitch plant (outputs ``theta_s``, ``q_s`` per rad of ``delta``).
    autopilot : Autopilot
        Gains, bending filter ``F`` and actuator ``A``.
    omega : ndarray
        Frequencies (rad/s).
    rigid_only : bool
        Keep only the rigid pitch mode of the plant (actuator, delay and
        filter kept).

    Returns
    -------
    ndarray of complex, shape (n_freq,)
        The dimensionless loop transfer L(j omega).

    Examples
    --------
    At low frequency the rigid loop is (Kp + Kd s) / s^2, about -Kp / omega^2:

    >>> import flexlv, numpy as np
    >>> from flexlv.pitch_plant import pitch_plant
    >>> from flexlv.autopilot.design import design_autopilot
    >>> p = pitch_plant(flexlv.reduce(flexlv.paper_vehicle(), "double-compatible"))
    >>> ap = design_autopilot(p)                                    # Kp = 1 s^-2
    >>> L = loop_frequency_response(p, ap, np.array([1e-3]), rigid_only=True)
    >>> round(float(L.real[0] / (-ap.kp / 1e-3**2)), 6)
    1.0
    """
    from ..modal_response import modal_frf
    mp = _rigid(plant.modal) if rigid_only else plant.modal
    H = modal_frf(mp, omega)[:, 0, :]
    A = _eval_tf(autopilot.actuator.transfer_function(), omega)
    F = _eval_tf(autopilot.filter_tf(), omega)
    return autopilot.gain * (autopilot.kp * H[0] + autopilot.kd * H[1]) * A * F


def loop_transfer(plant: PitchPlant, autopilot: Autopilot, rigid_only: bool = False) -> control.StateSpace:
    """The return ratio broken at the actuator input as a state space: L = F A g (Kp P_theta + Kd P_q).

    The LTI form of :func:`loop_frequency_response` (the same loop, same
    sign), for :func:`flexlv.autopilot.loop_margins`.

    Parameters
    ----------
    plant : PitchPlant
        The pitch plant (outputs ``theta_s``, ``q_s`` per rad of ``delta``).
    autopilot : Autopilot
        Gains, bending filter ``F`` and actuator ``A``.
    rigid_only : bool
        Keep only the rigid pitch mode of the plant.

    Returns
    -------
    control.StateSpace
        SISO, dimensionless.

    Examples
    --------
    >>> import flexlv, numpy as np
    >>> from flexlv.pitch_plant import pitch_plant
    >>> from flexlv.autopilot.design import design_autopilot
    >>> p = pitch_plant(flexlv.reduce(flexlv.paper_vehicle(), "double-compatible"))
    >>> ap = design_autopilot(p)
    >>> L = loop_transfer(p, ap)
    >>> w = np.array([0.5, 3.0])
    >>> bool(np.allclose(L(1j * w), loop_frequency_response(p, ap, w), rtol=1e-9))
    True
    """
    mp = _rigid(plant.modal) if rigid_only else plant.modal
    A, B, C, D = mp.state_space_matrices()
    P = control.ss(A, B, C[:2], D[:2])
    K = control.ss([], [], [], [[autopilot.gain * autopilot.kp, autopilot.gain * autopilot.kd]])
    return control.ss(autopilot.filter_tf()) * control.ss(autopilot.actuator.transfer_function()) * (K * P)


def _rigid(mp: ModalPlant) -> ModalPlant:
    return ModalPlant(mp.freq_rad[:1], mp.damp[:1], mp.B[:1], mp.C[:, :1], mp.order, 1, mp.input_names,
                      mp.output_names, mp.mode_labels[:1], mp.method)


@dataclass(frozen=True)
class LoopMargins:
    """Classical margins of one loop in the rigid-body band.

    Attributes
    ----------
    gain_margin_db : float
        Smallest gain margin (dB) at the phase crossovers above the gain
        crossover (``inf`` when there is none).
    phase_margin_deg : float
        Smallest phase margin (deg) over the gain crossovers.
    delay_margin_s : float
        Smallest phase margin / crossover frequency (s).
    crossover_rad_s : float
        Gain crossover of the smallest phase margin (rad/s).
    """

    gain_margin_db: float
    phase_margin_deg: float
    delay_margin_s: float
    crossover_rad_s: float

    def to_json(self) -> dict:
        return {"gain_margin_db": self.gain_margin_db, "phase_margin_deg": self.phase_margin_deg,
                "delay_margin_s": self.delay_margin_s, "crossover_rad_s": self.crossover_rad_s}


@dataclass(frozen=True)
class BendingModeMargin:
    """How one bending mode is stabilised in the full loop.

    Attributes
    ----------
    freq_hz : float
        Natural frequency (Hz).
    label : str
    stabilised_by : {"gain", "phase"}
        ``"gain"`` when the loop gain stays below 0 dB around the mode.
    loop_gain_db : float
        Peak of abs(L) (dB) within +-15 half-power bandwidths of the mode.
    phase_margin_deg : float or None
        Smallest phase margin at the gain crossings near the mode (None when
        gain-stabilised).
    meets_target : bool
    """

    freq_hz: float
    label: str
    stabilised_by: str
    loop_gain_db: float
    phase_margin_deg: float | None
    meets_target: bool

    def to_json(self) -> dict:
        return {"freq_hz": self.freq_hz, "label": self.label, "stabilised_by": self.stabilised_by,
                "loop_gain_db": self.loop_gain_db, "phase_margin_deg": self.phase_margin_deg,
                "meets_target": self.meets_target}


@dataclass(frozen=True)
class MarginReport:
    """Margins of the attitude loop.

    Attributes
    ----------
    rigid_only : LoopMargins
        Margins of the loop with the bending modes removed from the plant
        (rigid pitch, actuator, delay and bending filter kept).
    full_loop : LoopMargins
        The same margins read from the full loop's frequency response (every
        bending mode in the plant), over frequencies below half the first
        bending frequency.
    modes : tuple of BendingModeMargin
        Per bending mode up to ``targets.bending_max_hz``.
    closed_loop_stable : bool
        From the closed-loop poles of the interconnected system.
    max_pole_real : float
        Largest real part of the closed-loop poles (1/s).
    targets_met : bool
        Every target of ``targets`` met by the full loop and every mode.
    targets : DesignTargets
    loop : StabilityMargins or None
        Every crossing of the full loop (:func:`~flexlv.autopilot.loop_margins.loop_margins`),
        its delay margin, min abs(1 + L) and Nyquist count.
    """

    rigid_only: LoopMargins
    full_loop: LoopMargins
    modes: tuple
    closed_loop_stable: bool
    max_pole_real: float
    targets_met: bool
    targets: DesignTargets
    loop: StabilityMargins | None = None

    def to_json(self) -> dict:
        d = {"rigid_only": self.rigid_only.to_json(), "full_loop": self.full_loop.to_json(),
             "modes": [m.to_json() for m in self.modes], "closed_loop_stable": self.closed_loop_stable,
             "max_pole_real": self.max_pole_real, "targets_met": self.targets_met}
        if self.loop is not None:
            d["loop"] = self.loop.to_json()
        return d


def _band_margins(sm: StabilityMargins, band_top: float, what: str) -> LoopMargins:
    """Gain, phase and delay margins of the crossings of a :func:`loop_margins` result below ``band_top``.

    The phase margin is the smallest over the gain crossovers in the band; the
    gain margin the smallest over the phase crossovers between the last gain
    crossover and ``band_top`` (the rigid-body gain margin).
    """
    pms = [(w, p) for w, p in sm.phase_margins if w < band_top]
    if not pms:
        raise FlexlvError(f"the {what} has no gain crossover; check the autopilot gains")
    wc, pm = min(pms, key=lambda x: x[1])
    dm = min(np.radians(p) / w for w, p in pms) if pm > 0 else 0.0
    gms = [g for w, g in sm.gain_margins if pms[-1][0] < w < band_top]
    return LoopMargins(float(min(gms)) if gms else float("inf"), float(pm), float(dm), float(wc))


def margins(plant: PitchPlant, autopilot: Autopilot, targets: DesignTargets | None = None,
            omega: np.ndarray | None = None) -> MarginReport:
    """Rigid-body and band-by-band bending margins, and the closed-loop verdict.

    Parameters
    ----------
    plant : PitchPlant
    autopilot : Autopilot
    targets : DesignTargets, optional
        Default :class:`DesignTargets`.
    omega : ndarray, optional
        Analysis grid (rad/s) of the bending modes; default :func:`margin_grid`
        up to max(200 Hz, 1.5 x ``targets.bending_max_hz``).  When given, it
        also replaces :func:`loop_margins`' own grid for the rigid-body band.

    Notes
    -----
    The rigid-only and full-loop margins are read from :func:`loop_margins`
    on the state-space loop (:func:`loop_transfer`): crossings are refined
    on the exact response, not interpolated on the grid.

    Returns
    -------
    MarginReport
    """
    targets = targets or DesignTargets()
    if plant.n_bending and np.any(plant.modal.damp[1:] <= 0):
        # an undamped mode has an infinite loop gain at its frequency: no margin can be read there
        raise FlexlvError("the bending modes are undamped (damping ratio 0): the loop gain is infinite at each "
                          "mode and no margin exists; give a bending damping ratio > 0 (e.g. 0.005)")
    user_omega = omega
    omega = margin_grid(plant, fmax_hz=max(200.0, 1.5 * targets.bending_max_hz)) if omega is None else omega
    for f in autopilot.filters:
        if 2 * np.pi * f.freq_hz >= omega.max():
            raise FlexlvError(f"filter frequency {f.freq_hz:g} Hz is above the analysis grid "
                              f"(up to {omega.max() / (2 * np.pi):g} Hz); lower it or widen the grid")
    # crossings refined on the exact LTI loop; a user grid replaces loop_margins' own (pole/zero-clustered) one
    grid = None if user_omega is None else omega
    rigid = _band_margins(loop_margins(loop_transfer(plant, autopilot, rigid_only=True), grid), np.inf,
                          "rigid-body loop")
    whole = loop_margins(loop_transfer(plant, autopilot), grid)
    band_top = 0.5 * plant.modal.freq_rad[1] if plant.n_bending else np.inf
    full = _band_margins(whole, band_top, "full loop below half the first bending frequency")
    # bending modes on the full loop, band by band
    L = loop_frequency_response(plant, autopilot, omega)
    mag = np.abs(L)
    modes = []
    for wi, ci, lab in zip(plant.modal.freq_rad[1:], plant.modal.damp[1:], plant.modal.mode_labels[1:]):
        if wi > 2 * np.pi * targets.bending_max_hz:
            continue
        half = max(ci / 2, 1e-6 * wi)
        band = (omega >= wi - 15 * half) & (omega <= wi + 15 * half)
        # a user grid may miss a mode's band: say so rather than fail in numpy (the guard is not mutated so that
        # the mutation run's names of this function stay those of docs/mutation.md)
        if not band.any():  # pragma: no mutate
            raise FlexlvError(f"margins: omega has no point within 15 half-bandwidths of mode {lab} ({wi:g} rad/s, "
                              f"band {wi - 15 * half:g} to {wi + 15 * half:g} rad/s); add points there to omega, "
                              f"or leave omega out for the default grid")
        peak_db = float(20 * np.log10(mag[band].max()))
        freq_hz = float(wi / (2 * np.pi))
        if peak_db < 0:
            modes.append(BendingModeMargin(freq_hz, lab, "gain", peak_db, None,
                                           bool(-peak_db >= targets.bending_gain_margin_db)))
        else:
            # the refined gain crossovers of the whole loop that lie in the mode's band
            pmi = [abs(pm) for w, pm in whole.phase_margins if wi - 15 * half <= w <= wi + 15 * half]
            p = float(min(pmi)) if pmi else 0.0
            modes.append(BendingModeMargin(freq_hz, lab, "phase", peak_db, p,
                                           bool(p >= targets.bending_phase_margin_deg)))
    poles = closed_loop_poles(plant, autopilot)
    max_re = float(poles.real.max())
    stable = bool(max_re < -1e-9)
    met = (stable and full.gain_margin_db >= targets.gain_margin_db
           and full.phase_margin_deg >= targets.phase_margin_deg
           and full.delay_margin_s >= targets.delay_margin_s and all(m.meets_target for m in modes))
    return MarginReport(rigid, full, tuple(modes), stable, max_re, bool(met), targets, whole)


def nyquist_unstable_poles(plant: PitchPlant, autopilot: Autopilot, omega: np.ndarray | None = None) -> int:
    """Closed-loop right-half-plane poles by the Nyquist criterion, from the loop FRF alone.

    The contour runs up the imaginary axis with a small indentation around
    the rigid pitch double pole at s = 0 (where L ~ K/s^2 turns by -360 deg);
    the open loop has no other right-half-plane pole, so the closed loop has
    Z = -(winding of 1 + L)/360 unstable poles.  An independent check of the
    pole computation.

    Parameters
    ----------
    plant : PitchPlant
        The pitch plant.
    autopilot : Autopilot
        The attitude law closing the loop.
    omega : ndarray, optional
        Frequencies (rad/s) of the contour; default :func:`margin_grid`,
        extended by 400 log-spaced points to 1000 times its top.

    Returns
    -------
    int
        Number of closed-loop poles in the right half-plane.

    Examples
    --------
    Without its bending filter the loop of the paper vehicle is destabilised
    by the first bending mode (as the closed-loop poles say too):

    >>> import flexlv
    >>> from flexlv.pitch_plant import pitch_plant
    >>> from flexlv.autopilot.design import design_autopilot
    >>> p = pitch_plant(flexlv.reduce(flexlv.paper_vehicle(), "double-compatible"))
    >>> ap = design_autopilot(p)
    >>> nyquist_unstable_poles(p, ap), nyquist_unstable_poles(p, ap.without_filter())
    (0, 2)
    """
    omega = margin_grid(plant) if omega is None else omega
    omega = np.concatenate([omega, np.logspace(np.log10(omega.max()) + 0.01, np.log10(omega.max()) + 3, 400)])
    one_plus_L = 1.0 + loop_frequency_response(plant, autopilot, omega)
    dphi = np.unwrap(np.angle(one_plus_L))
    winding_deg = 2 * np.degrees(dphi[-1] - dphi[0]) - 360.0
    return int(round(-winding_deg / 360.0))
