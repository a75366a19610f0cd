"""Propellant of a vehicle in flight: tanks, engine mass flows, burn schedules and jettisons (pure data and
closed forms).

Model (``docs/vehicle-file.md``, "Propellant and flight"):

* A tank is a z-range of a part holding ``propellant_kg`` at a uniform line density
  ``propellant_kg / (z_to_m - z_from_m)``.  It drains as a liquid column: what remains fills the bottom of
  the tank, ``[z_from_m, z_from_m + remaining / line density]``.
* The engines of a part draw from the tanks of that part, **in proportion to their loads** (every tank of a
  part keeps the same fraction of its load, as the oxidiser and fuel tanks of a bipropellant stage do).
* An engine's mass flow is ``thrust_N / (isp_s g0)`` (``g0 = 9.80665 m/s^2``) or, given only
  ``burn_time_s``, the part's load over that time (the engine must then be the only one on its part).
  Given both, the engine burns at ``thrust / (isp g0)`` and shuts down at ``burn_time_s``, which may not be
  later than the part's propellant lasts.  Every engine of a part stops when the part's tanks are empty.
* An engine burns on the closed interval ``[0, stop]``; a jettisoned part is gone from its jettison time on
  (half-open ``[t_j, ...)``).  The drain is linear between the engines' stop times: every quantity here is a
  closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import VehicleError
from ._checks import where

__all__ = ["Tank", "Jettison", "PartBurn", "BurnSchedule", "burn_schedule", "G0_M_S2", "JETTISON_EVENTS",
           "BURN_TIME_RTOL", "tank_remaining_kg", "flight_mass_moments", "flight_thrust_N", "flight_mass_flow_kg_s"]

#: Standard gravity of the specific impulse (m/s^2), by definition.
G0_M_S2 = 9.80665
#: Events a part can be jettisoned at.
JETTISON_EVENTS = ("burnout",)
#: Relative slack between a stated burn time and the time the propellant lasts (round-off of load / flow).
BURN_TIME_RTOL = 1e-9


@dataclass(frozen=True)
class Tank:
    """A propellant tank: the stretch ``[z_from_m, z_to_m]`` of ``part`` holding ``propellant_kg`` at liftoff.

    Parameters
    ----------
    name : str
        Unique name; the frozen-time vehicle carries what remains as ``DistributedMass("propellant_<name>")``.
    part : str
        The part the tank belongs to (its engines drain it).
    z_from_m, z_to_m : float
        Bottom and top of the tank (m), inside the part.
    propellant_kg : float
        Propellant loaded at liftoff (kg), > 0.
    """

    name: str
    part: str
    z_from_m: float
    z_to_m: float
    propellant_kg: float

    @property
    def length_m(self) -> float:
        """Tank length (m)."""
        return self.z_to_m - self.z_from_m

    @property
    def mass_per_length_kg_m(self) -> float:
        """Line density of the liquid (kg/m): load over length, uniform."""
        return self.propellant_kg / (self.z_to_m - self.z_from_m)

    def column_top_m(self, fraction: float) -> float:
        """Top of the liquid column (m) when ``fraction`` of the load remains (exactly ``z_to_m`` when full).

        Parameters
        ----------
        fraction : float
            Remaining fraction of the load, in [0, 1].
        """
        if fraction >= 1.0:
            return self.z_to_m
        return self.z_from_m + (self.z_to_m - self.z_from_m) * fraction


@dataclass(frozen=True)
class Jettison:
    """A part dropped in flight, with its joints, engines, stations, masses and tanks.

    Parameters
    ----------
    part : str
        The part jettisoned (not the main part).
    at_s : float or None
        Jettison time (s); exactly one of ``at_s`` and ``event``.
    event : str or None
        ``"burnout"``: when the part's engines stop (its tanks are empty).
    """

    part: str
    at_s: float | None = None
    event: str | None = None


@dataclass(frozen=True)
class PartBurn:
    """The closed-form drain of one part's propellant.

    Attributes
    ----------
    part : str
    load_kg : float
        Propellant at liftoff, all the part's tanks (kg).
    times_s : tuple of float
        Breakpoints of the linear drain (s), from 0; constant after the last.
    remaining_kg : tuple of float
        The part's propellant at each breakpoint (kg); 0 at the end when the tanks run dry.
    burnout_s : float
        When the part's last engine stops (s).
    """

    part: str
    load_kg: float
    times_s: tuple[float, ...]
    remaining_kg: tuple[float, ...]
    burnout_s: float

    def remaining(self, t_s):
        """Propellant left in the part's tanks at ``t_s`` (kg), before any jettison.

        Parameters
        ----------
        t_s : float or array_like
            Time (s).
        """
        return np.interp(t_s, self.times_s, self.remaining_kg)


@dataclass(frozen=True)
class BurnSchedule:
    """Every engine's flow and stop time, every part's drain and every jettison time of a vehicle.

    Attributes
    ----------
    flows_kg_s : dict
        Engine name -> mass flow (kg/s) while it burns (0 for an engine without propellant data).
    stops_s : dict
        Engine name -> stop time (s), ``inf`` for an engine that never stops.
    parts : dict
        Part name -> :class:`PartBurn`, for each part with tanks.
    jettison_s : dict
        Part name -> jettison time (s).
    """

    flows_kg_s: dict
    stops_s: dict
    parts: dict
    jettison_s: dict

    def present(self, part: str, t_s):
        """Whether ``part`` is still on the vehicle at ``t_s`` (gone from its jettison time on).

        Parameters
        ----------
        part : str
        t_s : float or array_like
        """
        return np.asarray(t_s) < self.jettison_s.get(part, math.inf)

    def burning(self, engine, t_s):
        """Whether ``engine`` (an :class:`~flexlv.vehicle.Engine`) burns at ``t_s``: ``t <= stop``, part present.

        Parameters
        ----------
        engine : Engine
        t_s : float or array_like
        """
        return (np.asarray(t_s) <= self.stops_s[engine.name]) & self.present(engine.part, t_s)

    def breakpoints_s(self) -> tuple[float, ...]:
        """Every time (s) at which a flow, a thrust or the topology changes (finite ones, sorted)."""
        ts = set()
        for pb in self.parts.values():
            ts.update(pb.times_s[1:])
        ts.update(t for t in self.stops_s.values() if math.isfinite(t))
        ts.update(self.jettison_s.values())
        return tuple(sorted(t for t in ts if t > 0))


def burn_schedule(engines, tanks, jettisons, source: str | None = None) -> BurnSchedule:
    """Work out each engine's flow and stop time, each part's linear drain and each jettison time.

    Parameters
    ----------
    engines : sequence of Engine
    tanks : sequence of Tank
        Already checked each on its own (part, range, load).
    jettisons : sequence of Jettison
        Already checked each on its own (part, one of ``at_s`` / ``event``).
    source : str, optional
        The vehicle file, named in error messages.

    Returns
    -------
    BurnSchedule

    Raises
    ------
    VehicleError
        An engine with ``isp_s`` or ``burn_time_s`` on a part without tanks; an engine without either on a
        part with tanks; a tank no engine drains; ``burn_time_s`` alone on a part with several engines; a
        ``burn_time_s`` later than the part's propellant lasts; a burnout jettison of a part that never
        burns out.
    """
    w = where(source)
    loads: dict[str, float] = {}
    for tk in tanks:
        loads[tk.part] = loads.get(tk.part, 0.0) + float(tk.propellant_kg)
    flows: dict[str, float] = {}
    stops: dict[str, float] = {}
    by_part: dict[str, list] = {}
    for i, e in enumerate(engines):
        tag = f"engines[{i}] ({e.name!r})"
        fed = e.isp_s is not None or e.burn_time_s is not None
        if fed and e.part not in loads:
            key = "isp_s" if e.isp_s is not None else "burn_time_s"
            raise VehicleError(f"{tag}.{key}{w}: part {e.part!r} has no [[tanks]] to feed the engine; add a tank "
                               f"on {e.part!r} or leave out isp_s and burn_time_s")
        if not fed and e.part in loads:
            raise VehicleError(f"{tag}{w} is on part {e.part!r}, which has [[tanks]], but gives neither isp_s nor "
                               f"burn_time_s; give its specific impulse (isp_s) or its burn time (burn_time_s)")
        if not fed:
            flows[e.name], stops[e.name] = 0.0, math.inf
        else:
            by_part.setdefault(e.part, []).append((i, e))
    for tk_part in loads:
        if tk_part not in by_part:
            i, name = next((i, t.name) for i, t in enumerate(tanks) if t.part == tk_part)
            raise VehicleError(f"tanks[{i}] ({name!r}).part{w} = {tk_part!r}: no engine on that part drains it; add "
                               f"[[engines]] with isp_s or burn_time_s there, or carry the propellant as "
                               f"[[distributed_masses]]")
    parts: dict[str, PartBurn] = {}
    for part, ies in by_part.items():
        load = loads[part]
        cut = {}
        for i, e in ies:
            if e.isp_s is not None:
                flows[e.name] = e.thrust_N / (e.isp_s * G0_M_S2)
                cut[e.name] = math.inf if e.burn_time_s is None else float(e.burn_time_s)
            else:
                if len(ies) > 1:
                    raise VehicleError(f"engines[{i}] ({e.name!r}).burn_time_s{w}: a burn time alone sets the "
                                       f"flow of the only engine of a part, and part {part!r} has {len(ies)}; "
                                       f"give isp_s for each engine")
                flows[e.name] = load / e.burn_time_s
                cut[e.name] = float(e.burn_time_s)
        times, remaining = [0.0], [load]
        t, p = 0.0, load
        active = {e.name for _, e in ies}
        while active:
            rate = sum(flows[n] for n in active)
            t_next_cut = min(cut[n] for n in active)
            t_dry = t + p / rate
            if t_dry < t_next_cut * (1 - BURN_TIME_RTOL):
                late = [(i, e) for i, e in ies if e.name in active and math.isfinite(cut[e.name])]
                if late:
                    i, e = late[0]
                    need = e.burn_time_s * flows[e.name]
                    raise VehicleError(
                        f"engines[{i}] ({e.name!r}).burn_time_s{w} = {e.burn_time_s:g} s is longer than the "
                        f"propellant of part {part!r} allows: {load:g} kg lasts {t_dry:g} s at "
                        f"{rate:g} kg/s (this engine alone would need {need:g} kg); shorten burn_time_s, "
                        f"or load more propellant")
                for n in active:
                    stops[n] = t_dry
                times.append(t_dry)
                remaining.append(0.0)
                break
            # some engines cut off (a stated burn time reached, with propellant left or just empty)
            done = {n for n in active if cut[n] <= t_next_cut * (1 + BURN_TIME_RTOL)}
            p = max(p - rate * (t_next_cut - t), 0.0)
            if abs(t_dry - t_next_cut) <= BURN_TIME_RTOL * t_next_cut:
                p = 0.0  # burn time = load / flow: empty exactly, not a round-off residue
            t = t_next_cut
            for n in done:
                stops[n] = t
            active -= done
            times.append(t)
            remaining.append(p)
            if p == 0.0:
                # an engine still stated to burn past the dry time (no-mutate: added after the mutation triage,
                # docs/mutation/propellant.md, so the function's mutant names still hold)
                hi = t * (1 + BURN_TIME_RTOL)  # pragma: no mutate
                late = [(i, e) for i, e in ies if e.name in active and hi < cut[e.name] < math.inf]  # pragma: no mutate
                if late:  # pragma: no mutate
                    i, e = late[0]  # pragma: no mutate
                    raise VehicleError(
                        f"engines[{i}] ({e.name!r}).burn_time_s{w} = {e.burn_time_s:g} s is longer than the "
                        f"propellant of part {part!r} allows: {load:g} kg lasts {t:g} s at these flows; shorten "
                        f"burn_time_s, or load more propellant")
                for n in active:
                    stops[n] = t
                break
        parts[part] = PartBurn(part, load, tuple(times), tuple(remaining),
                               max(stops[e.name] for _, e in ies))
    jet: dict[str, float] = {}
    for i, j in enumerate(jettisons):
        if j.event is not None:
            if j.part not in parts:
                raise VehicleError(f"jettisons[{i}].event{w} = 'burnout': part {j.part!r} never burns out (it has "
                                   f"no tanks); give at_s instead")
            jet[j.part] = parts[j.part].burnout_s
        else:
            jet[j.part] = float(j.at_s)
    return BurnSchedule(flows, stops, parts, jet)


# ----------------------------------------------------------------- closed forms along the flight (vectorised)
def tank_remaining_kg(vehicle, t_s) -> dict:
    """Propellant left in each tank at ``t_s`` (kg): the part's drain times the tank's share of its load.

    Parameters
    ----------
    vehicle : Vehicle
    t_s : float or array_like
        Time (s); no range check (see :func:`flexlv.flight.depletion.remaining_propellant_kg`).

    Returns
    -------
    dict
        Tank name -> remaining mass (kg, float or array like ``t_s``); 0 once the tank's part is jettisoned.
    """
    sch = vehicle.burn_schedule
    out = {}
    for tk in vehicle.tanks:
        pb = sch.parts[tk.part]
        out[tk.name] = np.where(sch.present(tk.part, t_s), tk.propellant_kg * (pb.remaining(t_s) / pb.load_kg), 0.0)
    return out


def flight_mass_moments(vehicle, t_s):
    """Mass (kg) and first (kg m) and second (kg m^2) moments about z = 0 at ``t_s``, by bookkeeping.

    Structure (with rotary inertia rho I), lumped masses (with their own pitch inertia) and the file's
    distributed masses of the parts still on the vehicle, plus each tank's liquid column
    ``[z_from, z_from + remaining / line density]`` (translational, as a distributed mass).

    Parameters
    ----------
    vehicle : Vehicle
    t_s : float or array_like
        Time (s).

    Returns
    -------
    m, s1, s2 : float or ndarray
    """
    t = np.asarray(t_s, dtype=float)
    sch = vehicle.burn_schedule
    m = np.zeros_like(t)
    s1 = np.zeros_like(t)
    s2 = np.zeros_like(t)
    for p in vehicle.parts:
        a0, b0, c0 = p.mass_moments()
        for d in vehicle.distributed_masses:
            if d.part == p.name:
                mu, a, b = d.mass_per_length_kg_m, d.z_from_m, d.z_to_m
                a0 += mu * (b - a)
                b0 += mu * (b**2 - a**2) / 2
                c0 += mu * (b**3 - a**3) / 3
        for lm in vehicle.lumped_masses:
            if lm.part == p.name:
                a0 += lm.mass_kg
                b0 += lm.mass_kg * lm.z_m
                c0 += lm.mass_kg * lm.z_m**2 + lm.pitch_inertia_kg_m2
        on = sch.present(p.name, t)
        m, s1, s2 = m + np.where(on, a0, 0.0), s1 + np.where(on, b0, 0.0), s2 + np.where(on, c0, 0.0)
    rem = tank_remaining_kg(vehicle, t)
    for tk in vehicle.tanks:
        r = rem[tk.name]
        mu, a = tk.mass_per_length_kg_m, tk.z_from_m
        b = a + r / mu
        m = m + r
        s1 = s1 + mu * (b**2 - a**2) / 2
        s2 = s2 + mu * (b**3 - a**3) / 3
    if np.ndim(t_s) == 0:
        return float(m), float(s1), float(s2)
    return m, s1, s2


def _sum_over_burning(vehicle, t_s, value):
    """Sum over the engines burning at ``t_s`` of ``value(engine, burn_schedule)`` (float for a scalar time)."""
    sch = vehicle.burn_schedule
    t = np.asarray(t_s, dtype=float)
    f = np.zeros_like(t)
    for e in vehicle.engines:
        f = f + np.where(sch.burning(e, t), value(e, sch), 0.0)
    return float(f) if np.ndim(t_s) == 0 else f


def flight_thrust_N(vehicle, t_s):
    """Total thrust (N) of the engines burning at ``t_s`` (an engine burns on ``[0, stop]``, its part present).

    Parameters
    ----------
    vehicle : Vehicle
    t_s : float or array_like
        Time (s).
    """
    return _sum_over_burning(vehicle, t_s, lambda e, sch: e.thrust_N)


def flight_mass_flow_kg_s(vehicle, t_s):
    """Total propellant mass flow (kg/s, positive) at ``t_s``: the flows of the engines burning then.

    Parameters
    ----------
    vehicle : Vehicle
    t_s : float or array_like
        Time (s).
    """
    return _sum_over_burning(vehicle, t_s, lambda e, sch: sch.flows_kg_s[e.name])
