"""Non-structural masses carried by the parts: lumped (engines, payload) and distributed (tanks)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LumpedMass", "DistributedMass"]


@dataclass(frozen=True)
class LumpedMass:
    """A rigid mass at one station of a part (engine, payload, avionics).

    It adds ``mass_kg`` to the transverse and axial motion at ``z_m`` and
    ``pitch_inertia_kg_m2`` (about its own centre, which sits on the axis) to
    the section rotation there.

    Parameters
    ----------
    name : str
    part : str
    z_m : float
        Station (m); it need not be a node.
    mass_kg : float
    pitch_inertia_kg_m2 : float
        Pitch moment of inertia about the mass's own centre (kg m^2).
    """

    name: str
    part: str
    z_m: float
    mass_kg: float
    pitch_inertia_kg_m2: float = 0.0


@dataclass(frozen=True)
class DistributedMass:
    """Non-structural mass per unit length over a stretch of a part (tank, propellant, equipment).

    Translational only: it adds to the transverse and axial inertia, not to the
    sections' rotary inertia (propellant does not turn with the section).

    Parameters
    ----------
    name : str
    part : str
    z_from_m, z_to_m : float
        The stretch (m), ``z_from_m < z_to_m``; its ends need not be nodes.
    mass_per_length_kg_m : float
        Line density (kg/m).
    """

    name: str
    part: str
    z_from_m: float
    z_to_m: float
    mass_per_length_kg_m: float

    @property
    def mass_kg(self) -> float:
        return self.mass_per_length_kg_m * (self.z_to_m - self.z_from_m)

    @property
    def length_m(self) -> float:
        return self.z_to_m - self.z_from_m
