"""Vehicle description: parts, joints, engines, stations and ascent data.

A :class:`Vehicle` is pure data.  It is read from a TOML file
(:meth:`Vehicle.from_toml`) and validated on construction, so that every later
stage (FE model, reduction, plant, trajectory) can trust it.  The paper's
vehicle ships as ``flexlv/data/paper_vehicle.toml`` (:func:`paper_vehicle`).

Conventions: SI units; stations ``z`` (m) are measured along the vehicle axis
from the gimbal plane upward; each part is a uniform planar beam meshed with
``n_elements`` equal frame elements.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from .errors import VehicleError

__all__ = [
    "Part",
    "Joint",
    "Engine",
    "Station",
    "PitchProgram",
    "Vehicle",
    "paper_vehicle",
    "PAPER_VEHICLE_FILE",
]

#: Relative tolerance used to decide whether a station falls on a node.
NODE_TOL = 1e-9

JOINT_TYPES = ("hinge", "rigid")


def _where(source: str | None) -> str:
    return f" in {source}" if source else ""


def _positive(value: Any, name: str, source: str | None, integer: bool = False) -> Any:
    ok_type = isinstance(value, int) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok_type:
        kind = "an integer" if integer else "a number"
        raise VehicleError(f"{name}{_where(source)} must be {kind}, got {value!r}")
    if not math.isfinite(value) or value <= 0:
        raise VehicleError(f"{name}{_where(source)} must be positive, got {value!r}; give a value > 0")
    return value


def _number(value: Any, name: str, source: str | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise VehicleError(f"{name}{_where(source)} must be a finite number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Part:
    """One uniform beam component (a substructure of the synthesis).

    Parameters
    ----------
    name : str
        Unique part name, e.g. ``"core"``.
    length_m : float
        Length (m).
    n_elements : int
        Number of equal frame elements.
    E_Pa : float
        Young's modulus (Pa).
    A_m2 : float
        Cross-section area (m^2).
    I_m4 : float
        Bending second moment of area (m^4).
    density_kg_m3 : float
        Density (kg/m^3).  Give either this or the part mass in the file.
    z_bottom_m : float
        Station of the bottom end (m).
    retained_modes : int or None
        Default number of free-free (or fixed-interface) modes kept for this
        part by the synthesis methods; ``None`` means one third of its DoFs.
    """

    name: str
    length_m: float
    n_elements: int
    E_Pa: float
    A_m2: float
    I_m4: float
    density_kg_m3: float
    z_bottom_m: float = 0.0
    retained_modes: int | None = None

    @property
    def mass_kg(self) -> float:
        """Total mass (kg)."""
        return self.density_kg_m3 * self.A_m2 * self.length_m

    @property
    def n_nodes(self) -> int:
        return self.n_elements + 1

    @property
    def n_dofs(self) -> int:
        """Number of DoFs (3 per node: w, u, theta)."""
        return 3 * self.n_nodes

    @property
    def element_length_m(self) -> float:
        return self.length_m / self.n_elements

    @property
    def z_top_m(self) -> float:
        return self.z_bottom_m + self.length_m

    def node_z(self, node_idx: int) -> float:
        """Station (m) of node ``node_idx`` (0 at the bottom)."""
        return self.z_bottom_m + node_idx * self.element_length_m

    def node_at(self, z_m: float) -> int | None:
        """Index of the node at station ``z_m``, or None if no node is there."""
        s = (z_m - self.z_bottom_m) / self.element_length_m
        k = round(s)
        if 0 <= k <= self.n_elements and abs(s - k) <= NODE_TOL * max(1.0, self.n_elements):
            return int(k)
        return None

    def contains(self, z_m: float) -> bool:
        tol = NODE_TOL * self.length_m
        return self.z_bottom_m - tol <= z_m <= self.z_top_m + tol


@dataclass(frozen=True)
class Joint:
    """A connection between two parts at a common station.

    ``kind="hinge"`` shares the transverse and axial translations (the
    paper's joints: interface force, no moment); ``kind="rigid"`` shares the
    rotation too.
    """

    part_a: str
    part_b: str
    z_m: float
    kind: str = "hinge"

    @property
    def shared_components(self) -> tuple[str, ...]:
        return ("w", "u") if self.kind == "hinge" else ("w", "u", "theta")


@dataclass(frozen=True)
class Engine:
    """An engine: thrust ``thrust_N`` (N) acting at station ``z_m`` of ``part``.

    The thrust is inclined by the gimbal angle delta from the axis: its
    transverse component is F sin(delta) and its axial one F cos(delta).
    """

    name: str
    part: str
    z_m: float
    thrust_N: float


@dataclass(frozen=True)
class Station:
    """A named output station ``z_m`` (m) on ``part``."""

    name: str
    part: str
    z_m: float


@dataclass(frozen=True)
class PitchProgram:
    """Piecewise-linear pitch attitude theta(t) through breakpoints.

    Parameters
    ----------
    times_s : tuple of float
        Strictly increasing breakpoint times (s).
    theta_deg : tuple of float
        Pitch angle from the horizontal at each breakpoint (deg).
    """

    times_s: tuple[float, ...] = (0.0, 7.0, 87.0, 160.0)
    theta_deg: tuple[float, ...] = (90.0, 90.0, 30.0, 30.0)

    def __post_init__(self) -> None:
        validate_pitch_program(self.times_s, self.theta_deg, None)


def validate_pitch_program(times_s, theta_deg, source: str | None) -> None:
    """Raise :class:`VehicleError` unless the breakpoints define a program."""
    where = _where(source)
    if len(times_s) < 2 or len(times_s) != len(theta_deg):
        raise VehicleError(
            f"pitch program{where}: times_s and theta_deg need the same length (>= 2), "
            f"got {len(times_s)} and {len(theta_deg)}"
        )
    for i, (t, th) in enumerate(zip(times_s, theta_deg)):
        _number(t, f"pitch program times_s[{i}]", source)
        _number(th, f"pitch program theta_deg[{i}]", source)
    for i in range(1, len(times_s)):
        if not times_s[i] > times_s[i - 1]:
            raise VehicleError(
                f"pitch program times_s{where} must be strictly increasing: "
                f"times_s[{i}] = {times_s[i]} follows {times_s[i - 1]}"
            )


@dataclass(frozen=True)
class Vehicle:
    """A complete planar vehicle description (validated on construction).

    Parameters
    ----------
    name : str
        Human-readable name.
    parts : tuple of Part
        The substructures, in synthesis order (the paper: booster 1, core,
        booster 3).
    joints : tuple of Joint
    engines : tuple of Engine
    stations : tuple of Station
        Named output stations.  A station ``"cg"`` at the mass centre on the
        main part is always added.
    main_part : str
        The part that carries the mass-centre station and bare ``z`` stations
        (default: the longest part).
    pitch_program : PitchProgram
        The ascent attitude program (Section 2 of the paper).
    gravity_m_s2 : float
        Gravitational acceleration of the flat-Earth ascent (m/s^2).
    source : str or None
        The file the description came from, for error messages.
    """

    name: str
    parts: tuple[Part, ...]
    joints: tuple[Joint, ...] = ()
    engines: tuple[Engine, ...] = ()
    stations: tuple[Station, ...] = ()
    main_part: str | None = None
    pitch_program: PitchProgram = field(default_factory=PitchProgram)
    gravity_m_s2: float = 9.81
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        self._validate()
        if self.main_part is None:
            longest = max(self.parts, key=lambda p: p.length_m)
            object.__setattr__(self, "main_part", longest.name)

    # ------------------------------------------------------------------ access
    @property
    def part_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parts)

    def part(self, name: str) -> Part:
        """The part called ``name`` (error lists the valid names)."""
        for p in self.parts:
            if p.name == name:
                return p
        raise VehicleError(
            f"unknown part {name!r}{_where(self.source)}; valid parts: {', '.join(self.part_names)}"
        )

    @property
    def mass_kg(self) -> float:
        """Total mass (kg)."""
        return sum(p.mass_kg for p in self.parts)

    @property
    def thrust_N(self) -> float:
        """Total nominal thrust (N)."""
        return sum(e.thrust_N for e in self.engines)

    @property
    def mass_centre_z_m(self) -> float:
        """Station of the mass centre (m), Eq. (27) for uniform parts."""
        return sum(p.mass_kg * (p.z_bottom_m + 0.5 * p.length_m) for p in self.parts) / self.mass_kg

    def all_stations(self) -> tuple[Station, ...]:
        """The named stations plus ``cg`` (the mass centre on the main part)."""
        named = tuple(self.stations)
        if any(s.name == "cg" for s in named):
            return named
        return named + (Station("cg", self.main_part, self.mass_centre_z_m),)

    def station(self, name: str) -> Station:
        for s in self.all_stations():
            if s.name == name:
                return s
        valid = ", ".join(s.name for s in self.all_stations())
        raise VehicleError(f"unknown station {name!r}; valid stations: {valid}, or a bare z in m")

    def refined(self, factor: int) -> "Vehicle":
        """The same vehicle with every part's element count multiplied by ``factor``.

        Joints, engines and stations stay on nodes because they sat on nodes
        of the coarse mesh.  Retained-mode counts are kept as they are.
        """
        if isinstance(factor, bool) or not isinstance(factor, int) or factor < 1:
            raise VehicleError(f"refinement factor must be an integer >= 1, got {factor!r}")
        parts = tuple(replace(p, n_elements=p.n_elements * factor) for p in self.parts)
        return replace(self, parts=parts, name=f"{self.name} (mesh x{factor})")

    # -------------------------------------------------------------- validation
    def _validate(self) -> None:
        src = self.source
        where = _where(src)
        if not self.parts:
            raise VehicleError(f"vehicle{where} has no parts; add at least one [[parts]] table")
        names = [p.name for p in self.parts]
        for i, p in enumerate(self.parts):
            tag = f"parts[{i}] ({p.name!r})"
            if not isinstance(p.name, str) or not p.name:
                raise VehicleError(f"parts[{i}].name{where} must be a non-empty string")
            _positive(p.length_m, f"{tag}.length_m", src)
            _positive(p.n_elements, f"{tag}.n_elements", src, integer=True)
            _positive(p.E_Pa, f"{tag}.E_Pa", src)
            _positive(p.A_m2, f"{tag}.A_m2", src)
            _positive(p.I_m4, f"{tag}.I_m4", src)
            _positive(p.density_kg_m3, f"{tag}.density_kg_m3 (or mass_kg)", src)
            _number(p.z_bottom_m, f"{tag}.z_bottom_m", src)
            if p.retained_modes is not None:
                _positive(p.retained_modes, f"{tag}.retained_modes", src, integer=True)
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise VehicleError(f"part names{where} must be unique; repeated: {', '.join(sorted(dup))}")
        if self.main_part is not None and self.main_part not in names:
            raise VehicleError(
                f"vehicle.main_part{where} = {self.main_part!r} is not a part; valid parts: {', '.join(names)}"
            )
        by_name = {p.name: p for p in self.parts}
        for i, j in enumerate(self.joints):
            tag = f"joints[{i}]"
            for pn in (j.part_a, j.part_b):
                if pn not in by_name:
                    raise VehicleError(
                        f"{tag}{where} names unknown part {pn!r}; valid parts: {', '.join(names)}"
                    )
            if j.part_a == j.part_b:
                raise VehicleError(f"{tag}{where} joins part {j.part_a!r} to itself; name two different parts")
            if j.kind not in JOINT_TYPES:
                raise VehicleError(f"{tag}.type{where} = {j.kind!r}; use one of {', '.join(JOINT_TYPES)}")
            _number(j.z_m, f"{tag}.z_m", src)
            for pn in (j.part_a, j.part_b):
                p = by_name[pn]
                if p.node_at(j.z_m) is None:
                    raise VehicleError(
                        f"{tag}.z_m{where} = {j.z_m} m is not a node of part {pn!r} "
                        f"(nodes every {p.element_length_m:g} m from z = {p.z_bottom_m:g} to "
                        f"{p.z_top_m:g} m); move the joint to a node or change n_elements"
                    )
        for i, e in enumerate(self.engines):
            tag = f"engines[{i}] ({e.name!r})"
            if e.part not in by_name:
                raise VehicleError(f"{tag}.part{where} names unknown part {e.part!r}; valid parts: {', '.join(names)}")
            _positive(e.thrust_N, f"{tag}.thrust_N", src)
            _number(e.z_m, f"{tag}.z_m", src)
            if not by_name[e.part].contains(e.z_m):
                p = by_name[e.part]
                raise VehicleError(
                    f"{tag}.z_m{where} = {e.z_m} m is outside part {e.part!r} "
                    f"[{p.z_bottom_m:g}, {p.z_top_m:g}] m"
                )
        enames = [e.name for e in self.engines]
        if len(set(enames)) != len(enames):
            raise VehicleError(f"engine names{where} must be unique, got {enames}")
        for i, s in enumerate(self.stations):
            tag = f"stations[{i}] ({s.name!r})"
            if s.part not in by_name:
                raise VehicleError(f"{tag}.part{where} names unknown part {s.part!r}; valid parts: {', '.join(names)}")
            _number(s.z_m, f"{tag}.z_m", src)
            if not by_name[s.part].contains(s.z_m):
                p = by_name[s.part]
                raise VehicleError(
                    f"{tag}.z_m{where} = {s.z_m} m is outside part {s.part!r} [{p.z_bottom_m:g}, {p.z_top_m:g}] m"
                )
        _positive(self.gravity_m_s2, "trajectory.gravity_m_s2", src)

    # --------------------------------------------------------------------- I/O
    @classmethod
    def from_toml(cls, path: str | Path) -> "Vehicle":
        """Read and validate a vehicle file.

        Parameters
        ----------
        path : str or Path
            A TOML file with ``[vehicle]``, ``[[parts]]``, ``[[joints]]``,
            ``[[engines]]``, ``[[stations]]`` and ``[trajectory]`` tables (see
            ``flexlv/data/paper_vehicle.toml`` for every field).

        Raises
        ------
        VehicleError
            The file is missing, is not valid TOML (the message gives the
            line), or describes an invalid vehicle (the message names the field).

        Examples
        --------
        >>> from flexlv import Vehicle, PAPER_VEHICLE_FILE
        >>> v = Vehicle.from_toml(PAPER_VEHICLE_FILE)
        >>> [p.name for p in v.parts]
        ['booster1', 'core', 'booster3']
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise VehicleError(f"cannot read vehicle file {path}: {exc.strerror or exc}") from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise VehicleError(f"vehicle file {path} is not valid TOML: {exc}") from None
        return cls.from_dict(data, source=str(path))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str | None = None) -> "Vehicle":
        """Build a vehicle from the parsed TOML mapping (see :meth:`from_toml`)."""
        where = _where(source)

        def table(d: Mapping[str, Any], tag: str, known: set[str], required: set[str]) -> dict:
            if not isinstance(d, Mapping):
                raise VehicleError(f"{tag}{where} must be a table, got {d!r}")
            unknown = set(d) - known
            if unknown:
                raise VehicleError(
                    f"{tag}{where} has unknown field(s) {', '.join(sorted(unknown))}; "
                    f"known fields: {', '.join(sorted(known))}"
                )
            missing = required - set(d)
            if missing:
                raise VehicleError(f"{tag}{where} is missing field(s) {', '.join(sorted(missing))}")
            return dict(d)

        top_known = {"vehicle", "parts", "joints", "engines", "stations", "trajectory"}
        table(data, "vehicle file", top_known, {"parts"})
        head = table(data.get("vehicle", {}), "[vehicle]", {"name", "description", "main_part"}, set())

        parts = []
        part_fields = {"name", "length_m", "n_elements", "E_Pa", "A_m2", "I_m4",
                       "density_kg_m3", "mass_kg", "z_bottom_m", "retained_modes"}
        raw_parts = data["parts"]
        if not isinstance(raw_parts, list):
            raise VehicleError(f"parts{where} must be an array of tables ([[parts]])")
        for i, raw in enumerate(raw_parts):
            d = table(raw, f"parts[{i}]", part_fields, {"name", "length_m", "n_elements", "E_Pa", "A_m2", "I_m4"})
            tag = f"parts[{i}] ({d['name']!r})"
            if ("density_kg_m3" in d) == ("mass_kg" in d):
                raise VehicleError(f"{tag}{where}: give exactly one of density_kg_m3 and mass_kg")
            L = _positive(d["length_m"], f"{tag}.length_m", source)
            A = _positive(d["A_m2"], f"{tag}.A_m2", source)
            if "mass_kg" in d:
                rho = _positive(d["mass_kg"], f"{tag}.mass_kg", source) / (A * L)
            else:
                rho = d["density_kg_m3"]
            parts.append(Part(
                name=d["name"], length_m=float(L), n_elements=d["n_elements"], E_Pa=d["E_Pa"], A_m2=float(A),
                I_m4=d["I_m4"], density_kg_m3=rho, z_bottom_m=d.get("z_bottom_m", 0.0),
                retained_modes=d.get("retained_modes"),
            ))

        joints = []
        for i, raw in enumerate(data.get("joints", [])):
            d = table(raw, f"joints[{i}]", {"parts", "z_m", "type"}, {"parts", "z_m"})
            pp = d["parts"]
            if not (isinstance(pp, list) and len(pp) == 2 and all(isinstance(x, str) for x in pp)):
                raise VehicleError(f"joints[{i}].parts{where} must be a list of two part names, got {pp!r}")
            joints.append(Joint(pp[0], pp[1], d["z_m"], d.get("type", "hinge")))

        engines = []
        for i, raw in enumerate(data.get("engines", [])):
            d = table(raw, f"engines[{i}]", {"name", "part", "z_m", "thrust_N"}, {"name", "part", "thrust_N"})
            z = d.get("z_m")
            if z is None:
                z = next((p.z_bottom_m for p in parts if p.name == d["part"]), 0.0)
            engines.append(Engine(d["name"], d["part"], z, d["thrust_N"]))

        stations = []
        for i, raw in enumerate(data.get("stations", [])):
            d = table(raw, f"stations[{i}]", {"name", "part", "z_m"}, {"name", "z_m"})
            stations.append(Station(d["name"], d.get("part", head.get("main_part") or ""), d["z_m"]))

        traj = table(data.get("trajectory", {}), "[trajectory]", {"gravity_m_s2", "pitch_times_s", "pitch_theta_deg"}, set())
        program = PitchProgram()
        if "pitch_times_s" in traj or "pitch_theta_deg" in traj:
            times = traj.get("pitch_times_s", program.times_s)
            thetas = traj.get("pitch_theta_deg", program.theta_deg)
            validate_pitch_program(times, thetas, source)
            program = PitchProgram(tuple(float(t) for t in times), tuple(float(t) for t in thetas))

        main = head.get("main_part")
        if main is None and parts:
            main = max(parts, key=lambda p: p.length_m).name
        stations = [s if s.part else replace(s, part=main) for s in stations]
        return cls(
            name=head.get("name", Path(source).stem if source else "vehicle"),
            parts=tuple(parts), joints=tuple(joints), engines=tuple(engines), stations=tuple(stations),
            main_part=main, pitch_program=program, gravity_m_s2=traj.get("gravity_m_s2", 9.81), source=source,
        )


#: Path of the shipped vehicle file of the paper.
PAPER_VEHICLE_FILE = Path(str(resources.files("flexlv") / "data" / "paper_vehicle.toml"))


def paper_vehicle() -> Vehicle:
    """The strap-on vehicle of the paper (core stage plus two boosters).

    Examples
    --------
    >>> import flexlv
    >>> v = flexlv.paper_vehicle()
    >>> round(v.mass_centre_z_m, 2)
    23.57
    """
    return Vehicle.from_toml(PAPER_VEHICLE_FILE)
