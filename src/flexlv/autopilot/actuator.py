"""TVC actuator: second-order servo with a transport delay (Pade)."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ..errors import FlexlvError

__all__ = ["Actuator"]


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
