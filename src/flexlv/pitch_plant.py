"""The free-flying pitch-plane plant of a structural model: gimbal angle in, sensors out."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from .errors import FlexlvError
from .model import StructuralModel
from .plant import ModalPlant, modal_plant

__all__ = ["PitchPlant", "pitch_plant", "DEFAULT_SENSOR_Z"]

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

    Returns
    -------
    PitchPlant
        Rigid pitch plus the bending modes that the gimbal excites and the
        sensors see.

    Raises
    ------
    FlexlvError
        If ``effectiveness`` or ``freq_scale`` is not positive, a sensor
        station is off the main part, or the model lacks the vehicle's three
        rigid modes.

    Examples
    --------
    >>> import flexlv
    >>> p = pitch_plant(flexlv.reduce(flexlv.paper_vehicle(), "double-compatible"))
    >>> p.modal.mode_labels[0], round(float(p.modal.freq_rad[1] / (2 * np.pi)), 4)   # Table 1 mode 4
    ('rigid_pitch', 6.2575)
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
