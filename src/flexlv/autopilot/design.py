"""PD attitude autopilot with bending filter, its design rule and the margin targets."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import control
import numpy as np

from ..errors import FlexlvError
from ..pitch_plant import PitchPlant
from .actuator import Actuator
from .filters import FilterSection, default_bending_filter

__all__ = ["DesignTargets", "Autopilot", "design_autopilot"]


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



def design_autopilot(plant: PitchPlant, crossover_rad_s: float = 1.0, damping: float = 0.7,
                     filters=None, actuator: Actuator | None = None) -> Autopilot:
    """A PD autopilot placing the rigid-body closed-loop poles, with a bending filter.

    Kp = wc^2, Kd = 2 zeta wc on the normalised rigid plant theta'' = u
    (gain -1/mu), so the rigid loop crosses over near ``crossover_rad_s``.

    Parameters
    ----------
    plant : PitchPlant
        The pitch plant (its control effectiveness ``mu`` sets the gain).
    crossover_rad_s : float
        Rigid-body closed-loop natural frequency (rad/s).
    damping : float
        Rigid-body closed-loop damping ratio.
    filters : tuple of FilterSection, optional
        Default: :func:`default_bending_filter`.  ``()`` for none.
    actuator : Actuator, optional
        Default :class:`Actuator` ``()``.

    Returns
    -------
    Autopilot

    Raises
    ------
    FlexlvError
        If ``crossover_rad_s`` is not positive or the gimbal has no pitch
        authority (``mu <= 0``).

    Examples
    --------
    >>> import flexlv
    >>> from flexlv.pitch_plant import pitch_plant
    >>> p = pitch_plant(flexlv.reduce(flexlv.paper_vehicle(), "double-compatible"))
    >>> ap = design_autopilot(p, crossover_rad_s=2.0, damping=0.5)
    >>> ap.kp, ap.kd                                      # wc^2, 2 zeta wc
    (4.0, 2.0)
    """
    if not np.isfinite(crossover_rad_s) or crossover_rad_s <= 0:
        raise FlexlvError(f"crossover frequency must be positive (rad/s), got {crossover_rad_s!r}")
    if plant.mu <= 0:
        raise FlexlvError("the gimbal has no pitch authority on this vehicle (mu <= 0)")
    filters = default_bending_filter(plant) if filters is None else tuple(filters)
    return Autopilot(kp=crossover_rad_s**2, kd=2 * damping * crossover_rad_s, gain=-1.0 / plant.mu,
                     filters=filters, actuator=actuator or Actuator())
