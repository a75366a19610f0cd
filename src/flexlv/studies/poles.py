"""The pole table of a plant: natural frequencies, damping ratios, poles and static gains.

:func:`pole_table` computes what ``flexlv poles`` prints and returns it as a
typed result (:class:`PoleTable`) whose ``to_json()`` is the command's
``--format json`` output.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import FlexlvError, check_int_range
from ..model import StructuralModel
from ..plant import modal_plant

__all__ = ["PoleTable", "pole_table", "default_pole_outputs"]

#: Column headers of :meth:`PoleTable.rows` (table and CSV).
POLE_HEADERS = ("mode", "label", "natural freq (Hz)", "damping ratio", "pole real (1/s)", "pole imag (rad/s)")


def default_pole_outputs(vehicle) -> list[str]:
    """``w``, ``u`` and ``theta`` at each of the vehicle's study stations (its ``[study] stations``).

    For the paper's vehicle: gimbal, joint_lower, joint_upper, cg, nose.

    Parameters
    ----------
    vehicle : Vehicle

    Returns
    -------
    list of str
    """
    return [f"{q}_{s}" for s in vehicle.study_settings().stations for q in ("w", "u", "theta")]


@dataclass(frozen=True)
class PoleTable:
    """Poles of a structural plant, one row per mode (see :func:`pole_table`).

    Attributes
    ----------
    method : str
        The structural model's method.
    n_dofs : int
        Size of the structural model.
    rigid_body : bool
        True: free-flying plant (rigid modes kept); False: flexible plant (Eq. 32).
    labels : tuple of str
        Mode labels.
    natural_freq : ndarray (n,)
        Undamped natural frequencies (Hz).
    damping_ratio : ndarray (n,)
        Modal damping ratios (NaN for rigid modes).
    poles : ndarray of complex (n,)
        The upper-half-plane pole of each mode, ``-zeta wn + j wn sqrt(1 - zeta^2)`` (1/s).
    dc_gain : ndarray (n_outputs, n_inputs)
        Static gain of the elastic modes (output unit per input unit, :meth:`ModalPlant.dc_gain`).
    input_names, output_names : tuple of str
        Signals of the plant (python-control spelling).
    """

    method: str
    n_dofs: int
    rigid_body: bool
    labels: tuple[str, ...]
    natural_freq: np.ndarray
    damping_ratio: np.ndarray
    poles: np.ndarray
    dc_gain: np.ndarray
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    @property
    def n_modes(self) -> int:
        return len(self.labels)

    def rows(self) -> list[list]:
        """One row per mode under :data:`POLE_HEADERS`."""
        return [[k + 1, self.labels[k], float(self.natural_freq[k]), float(self.damping_ratio[k]),
                 float(self.poles[k].real), float(self.poles[k].imag)] for k in range(self.n_modes)]

    def to_json(self) -> dict:
        """The table as plain data (``flexlv poles --format json``)."""
        return {
            "method": self.method, "dofs": self.n_dofs, "rigid_body": self.rigid_body,
            "modes": [{"label": self.labels[k], "natural_freq_hz": float(self.natural_freq[k]),
                       "damping_ratio": None if np.isnan(self.damping_ratio[k]) else float(self.damping_ratio[k]),
                       "pole": [float(self.poles[k].real), float(self.poles[k].imag)]} for k in range(self.n_modes)],
            "dc_gain": {"inputs": list(self.input_names), "outputs": list(self.output_names),
                        "matrix": self.dc_gain.tolist(), "note": "static gain of the elastic modes"},
        }


def pole_table(model: StructuralModel, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None,
               damping=0.0, rigid_body: bool = True, n: int | None = None) -> PoleTable:
    """Poles, natural frequencies (Hz), damping ratios and static gains of a model's plant.

    Parameters
    ----------
    model : StructuralModel
        FEM or reduced model.
    inputs : sequence of str, optional
        Plant inputs (default: every engine's thrust components).
    outputs : sequence of str, optional
        Plant outputs (default: :func:`default_pole_outputs`, ``w, u, theta``
        at the vehicle's study stations).
    damping : float, sequence, Rayleigh or None
        Modal damping of the elastic modes (default 0: undamped).
    rigid_body : bool
        Keep the rigid modes (free-flying plant) or not (flexible plant).
    n : int, optional
        Modes listed, lowest first (default: all of the plant's).

    Returns
    -------
    PoleTable
    """
    if outputs is None:
        outputs = default_pole_outputs(model.vehicle)
    mp = modal_plant(model, inputs=inputs, outputs=outputs, damping=damping, rigid_body=rigid_body)
    n = mp.n_modes if n is None else check_int_range(n, "n (modes listed)", 1, mp.n_modes, "the plant's modes")
    zeta = mp.damping_ratio[:n]
    if np.any(zeta[np.isfinite(zeta)] >= 1):
        raise FlexlvError("damping ratio must be below 1: an overdamped mode has no pole pair")
    return PoleTable(method=model.method, n_dofs=int(model.n_dofs), rigid_body=bool(rigid_body),
                     labels=tuple(mp.mode_labels[:n]), natural_freq=mp.freq_rad[:n] / (2 * np.pi),
                     damping_ratio=zeta, poles=mp.mode_poles()[:n], dc_gain=mp.dc_gain(),
                     input_names=tuple(mp.input_names), output_names=tuple(mp.output_names))
