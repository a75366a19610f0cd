"""Bending filters: second-order notch and low-pass sections, and the default filter."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import control
import numpy as np

from ..errors import FlexlvError

if TYPE_CHECKING:
    from ..pitch_plant import PitchPlant

__all__ = ["FilterSection", "default_bending_filter"]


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



def default_bending_filter(plant: PitchPlant, notch_depth_db: float = 30.0, lowpass_hz: float | None = None):
    """Notch on the first bending mode plus a second-order low-pass.

    The low-pass (default: at 0.3 times the first bending frequency, damping
    0.5) gain-stabilises the higher modes; the wide notch (zeta 1.0, 30 dB at
    the first bending frequency) the first one.  Chosen, among the few
    variants tried, for the most robust margins over the robustness box
    (README: 21 of 27 cases meet every target, all 27 stable).

    Parameters
    ----------
    plant : PitchPlant
        The pitch plant; its first bending mode (``plant.modal.freq_rad[1]``,
        rad/s) sets the notch frequency.
    notch_depth_db : float
        Attenuation of the notch at the first bending frequency (dB, > 0).
    lowpass_hz : float, optional
        Corner frequency of the low-pass (Hz); default 0.3 times the first
        bending frequency.

    Returns
    -------
    tuple of FilterSection
        ``(notch, lowpass)``.

    Raises
    ------
    FlexlvError
        If a section is invalid (non-positive depth or frequency).

    Examples
    --------
    >>> import flexlv
    >>> from flexlv.pitch_plant import pitch_plant
    >>> p = pitch_plant(flexlv.reduce(flexlv.paper_vehicle(), "double-compatible"))
    >>> notch, lowpass = default_bending_filter(p)
    >>> round(float(notch.freq_hz), 4), round(float(lowpass.freq_hz), 4)   # Table 1 mode 4: 6.2575 Hz
    (6.2575, 1.8773)
    """
    f1 = plant.modal.freq_rad[1] / (2 * np.pi)
    lp = 0.3 * f1 if lowpass_hz is None else lowpass_hz
    return (FilterSection("notch", f1, zeta=1.0, depth_db=notch_depth_db), FilterSection("lowpass", lp, zeta=0.5))
