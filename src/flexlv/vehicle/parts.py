"""Parts (beam substructures), uniform or stepped, and their meshes."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import VehicleError

__all__ = ["Segment", "Part", "NODE_TOL"]

#: Relative tolerance (of the part length) used to decide whether a station falls on a node.
NODE_TOL = 1e-9


@dataclass(frozen=True)
class Segment:
    """One uniform stretch of a stepped part, meshed with equal elements.

    Parameters
    ----------
    length_m : float
        Length (m).
    n_elements : int
        Number of equal frame elements.
    E_Pa, A_m2, I_m4, density_kg_m3 : float
        Young's modulus (Pa), area (m^2), bending second moment of area (m^4),
        density (kg/m^3).
    """

    length_m: float
    n_elements: int
    E_Pa: float
    A_m2: float
    I_m4: float
    density_kg_m3: float

    @property
    def element_length_m(self) -> float:
        return self.length_m / self.n_elements

    @property
    def mass_kg(self) -> float:
        """Structural mass rho A L (kg)."""
        return self.density_kg_m3 * self.A_m2 * self.length_m


_PROPS = ("E_Pa", "A_m2", "I_m4", "density_kg_m3")


@dataclass(frozen=True)
class Part:
    """One beam component (a substructure of the synthesis), uniform or stepped.

    A uniform part is given by its scalar properties (``segments`` empty);
    a stepped part by ``segments`` (bottom to top), and then ``length_m`` and
    ``n_elements`` are their sums and ``E_Pa``, ``A_m2``, ``I_m4``,
    ``density_kg_m3`` the value common to every segment, or ``None`` when the
    segments differ in it.

    Parameters
    ----------
    name : str
        Unique part name, e.g. ``"core"``.
    length_m : float
        Length (m).
    n_elements : int
        Number of frame elements (all segments).
    E_Pa : float or None
        Young's modulus (Pa).
    A_m2 : float or None
        Cross-section area (m^2).
    I_m4 : float or None
        Bending second moment of area (m^4).
    density_kg_m3 : float or None
        Density (kg/m^3).
    z_bottom_m : float
        Station of the bottom end (m).
    retained_modes : int or None
        Default number of free-free (or fixed-interface) modes kept for this
        part by the synthesis methods; ``None`` means one third of its DoFs.
    segments : tuple of Segment
        The stretches of a stepped part, bottom to top (empty: uniform part).

    Examples
    --------
    >>> p = Part.stepped("core", [Segment(20.0, 20, 72e9, 1.2, 1.6, 2710.0),
    ...                           Segment(10.0, 5, 72e9, 0.8, 0.9, 2710.0)])
    >>> p.length_m, p.n_elements, p.E_Pa, p.A_m2, p.node_z(21)
    (30.0, 25, 72000000000.0, None, 22.0)
    """

    name: str
    length_m: float | None = None
    n_elements: int | None = None
    E_Pa: float | None = None
    A_m2: float | None = None
    I_m4: float | None = None
    density_kg_m3: float | None = None
    z_bottom_m: float = 0.0
    retained_modes: int | None = None
    segments: tuple[Segment, ...] = field(default=())

    def __post_init__(self) -> None:
        if not self.segments:
            return
        object.__setattr__(self, "segments", tuple(self.segments))
        derived = {"length_m": float(sum(s.length_m for s in self.segments)),
                   "n_elements": int(sum(s.n_elements for s in self.segments))}
        for prop in _PROPS:
            vals = {getattr(s, prop) for s in self.segments}
            derived[prop] = vals.pop() if len(vals) == 1 else None
        for key, val in derived.items():
            given = getattr(self, key)
            if given is not None and given != val and not (
                    key == "length_m" and abs(given - val) <= NODE_TOL * max(abs(val), 1.0)):
                raise VehicleError(f"part {self.name!r}: {key} = {given!r} contradicts its segments ({val!r}); "
                                   f"leave it out or make them agree")
            object.__setattr__(self, key, val)

    @classmethod
    def stepped(cls, name: str, segments, z_bottom_m: float = 0.0, retained_modes: int | None = None) -> "Part":
        """A stepped part from its segments (bottom to top)."""
        return cls(name=name, z_bottom_m=z_bottom_m, retained_modes=retained_modes, segments=tuple(segments))

    # ----------------------------------------------------------------- mesh
    @property
    def is_stepped(self) -> bool:
        return bool(self.segments)

    @property
    def sections(self) -> tuple[Segment, ...]:
        """The segments of the part (one for a uniform part)."""
        if self.segments:
            return self.segments
        return (Segment(self.length_m, self.n_elements, self.E_Pa, self.A_m2, self.I_m4, self.density_kg_m3),)

    @property
    def n_nodes(self) -> int:
        return self.n_elements + 1

    @property
    def n_dofs(self) -> int:
        """Number of DoFs (3 per node: w, u, theta)."""
        return 3 * self.n_nodes

    @property
    def element_length_m(self) -> float | None:
        """Element length (m) when every element has the same length, else None (see :attr:`node_stations_m`)."""
        lengths = {s.element_length_m for s in self.sections}
        if len(lengths) == 1:
            return lengths.pop()
        return None

    @property
    def z_top_m(self) -> float:
        return self.z_bottom_m + self.length_m

    @cached_property
    def node_stations_m(self) -> np.ndarray:
        """Stations (m) of the nodes, bottom to top (read-only)."""
        if not self.segments:
            z = self.z_bottom_m + self.element_length_m * np.arange(self.n_nodes)
        else:
            pieces, z0 = [], self.z_bottom_m
            for s in self.segments:
                pieces.append(z0 + s.element_length_m * np.arange(s.n_elements))
                z0 += s.length_m
            pieces.append([self.z_top_m])
            z = np.concatenate(pieces)
        z.flags.writeable = False
        return z

    @cached_property
    def element_properties(self) -> dict[str, np.ndarray]:
        """Per-element ``E_Pa, A_m2, I_m4, density_kg_m3, length_m`` arrays (bottom to top)."""
        out = {k: np.concatenate([np.full(s.n_elements, float(getattr(s, k))) for s in self.sections])
               for k in _PROPS}
        out["length_m"] = np.diff(self.node_stations_m)
        return out

    def node_z(self, node_idx: int) -> float:
        """Return the station of one node of the part's mesh.

        Parameters
        ----------
        node_idx : int
            Node index, 0 at the bottom, ``n_elements`` at the top (negative
            indices count from the top, as in numpy).

        Returns
        -------
        float
            Station ``z`` of the node (m).

        Examples
        --------
        >>> import flexlv
        >>> flexlv.paper_vehicle().part("core").node_z(14)
        14.0
        """
        return float(self.node_stations_m[node_idx])

    def node_at(self, z_m: float) -> int | None:
        """Return the index of the node at a station, if a node is there.

        Parameters
        ----------
        z_m : float
            Station (m).

        Returns
        -------
        int or None
            Index of the nearest node if it lies within ``NODE_TOL`` times the
            part length (at least 1 m) of ``z_m``, else None.

        Examples
        --------
        >>> import flexlv
        >>> b = flexlv.paper_vehicle().part("booster1")   # 15 elements of 1 m
        >>> b.node_at(1.0), b.node_at(1.5)
        (1, None)
        """
        z = self.node_stations_m
        k = int(np.argmin(np.abs(z - z_m)))
        if abs(z[k] - z_m) <= NODE_TOL * max(self.length_m, 1.0):
            return k
        return None

    def contains(self, z_m: float) -> bool:
        """Tell whether a station lies on the part (ends included).

        Parameters
        ----------
        z_m : float
            Station (m).

        Returns
        -------
        bool
            True if ``z_bottom_m <= z_m <= z_top_m`` within ``NODE_TOL`` times
            the part length.

        Examples
        --------
        >>> import flexlv
        >>> b = flexlv.paper_vehicle().part("booster1")
        >>> b.contains(15.0), b.contains(16.0)
        (True, False)
        """
        tol = NODE_TOL * self.length_m
        return self.z_bottom_m - tol <= z_m <= self.z_top_m + tol

    # ------------------------------------------------------------- masses
    @property
    def mass_kg(self) -> float:
        """Structural mass (kg): the sum of rho A L over the segments (added masses excluded)."""
        return float(sum(s.mass_kg for s in self.sections))

    def mass_moments(self) -> tuple[float, float, float]:
        """Structural mass (kg), first moment about z = 0 (kg m), and second moment about z = 0 (kg m^2).

        The second moment includes the sections' rotary inertia (rho I per
        unit length), as the element's mass matrix does.
        """
        m = s1 = s2 = 0.0
        z0 = self.z_bottom_m
        for s in self.sections:
            mu, a, b = s.density_kg_m3 * s.A_m2, z0, z0 + s.length_m
            m += mu * (b - a)
            s1 += mu * (b**2 - a**2) / 2
            s2 += mu * (b**3 - a**3) / 3 + s.density_kg_m3 * s.I_m4 * (b - a)
            z0 = b
        return m, s1, s2

    def refined(self, factor: int) -> "Part":
        """Return the same part with every segment's element count multiplied by ``factor``.

        Parameters
        ----------
        factor : int
            Mesh refinement factor, >= 1 (not checked here:
            :meth:`Vehicle.refined` checks it).

        Returns
        -------
        Part
            The refined part; sections, bottom station and retained-mode
            count unchanged.

        Examples
        --------
        >>> import flexlv
        >>> flexlv.paper_vehicle().part("booster1").refined(3).n_elements
        45
        """
        from dataclasses import replace
        if not self.segments:
            return replace(self, n_elements=self.n_elements * factor)
        segs = tuple(replace(s, n_elements=s.n_elements * factor) for s in self.segments)
        return Part.stepped(self.name, segs, self.z_bottom_m, self.retained_modes)
