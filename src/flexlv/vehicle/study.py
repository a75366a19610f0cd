"""Analysis choices as data: the ``[study]`` table of a vehicle file.

Every field is optional: ``None`` means "derive it from the vehicle"
(:meth:`flexlv.vehicle.Vehicle.study_settings` fills the defaults).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

from ..errors import VehicleError
from ._checks import number, where

if TYPE_CHECKING:  # pragma: no cover
    from .core import Vehicle

__all__ = ["StudySettings", "QUANTITY_NAMES", "MEAN_OUTPUT_NAMES", "bare_station_name",
           "DEFAULT_FRF_BAND_HZ", "DEFAULT_FRF_DAMPING", "DEFAULT_FLIGHT_DAMPING", "DEFAULT_FRF_INPUT"]

#: Quantities an output signal can read at a station (``<quantity>_<station>``).
QUANTITY_NAMES = ("w", "u", "theta", "wdot", "udot", "thetadot", "wddot", "uddot", "thetaddot")
#: Whole-vehicle mean outputs.
MEAN_OUTPUT_NAMES = ("wbar_vehicle", "ubar_vehicle")
DEFAULT_FRF_BAND_HZ = (0.5, 200.0)
DEFAULT_FRF_DAMPING = 0.02
DEFAULT_FLIGHT_DAMPING = 0.01
DEFAULT_FRF_INPUT = "delta"


def bare_station_name(z_m: float) -> str:
    """Return the signal spelling of a bare station on the main part.

    Parameters
    ----------
    z_m : float
        Station (m).

    Returns
    -------
    str
        ``"z"`` followed by ``z_m`` in ``%g`` format with ``-`` spelled ``m``
        and ``.`` spelled ``p``.

    Examples
    --------
    >>> bare_station_name(30.5), bare_station_name(-2.0)
    ('z30p5', 'zm2')
    """
    s = f"{z_m:g}"
    return "z" + s.replace("-", "m").replace(".", "p")


def _parse_bare(name: str) -> float | None:
    """z (m) of a bare-station spelling (``z30p5``, ``z30.5``, ``zm2``), else None."""
    if not name.startswith("z") or len(name) < 2:
        return None
    body = name[1:].replace("p", ".")
    if body.startswith("m"):
        body = "-" + body[1:]
    try:
        z = float(body)
    except ValueError:
        return None
    return z if math.isfinite(z) else None


@dataclass(frozen=True)
class StudySettings:
    """The analysis choices of a vehicle's studies (SI units; every field optional).

    Attributes
    ----------
    n_modes : int or None
        Modes shown in frequency tables (None: the consumer caps it by the
        smallest model).
    stations : tuple of str or None
        Named stations to plot (default: every named station plus ``cg``).
    frf_input : str or None
        Input of the frequency responses (default ``"delta"``).
    frf_outputs : tuple of str or None
        Outputs of the frequency responses (default: ``w`` at ``cg`` and at
        the highest named station of the main part, else at its top).
    frf_band_hz : (float, float) or None
        Frequency band (Hz) of the responses (default 0.5-200 Hz).
    frf_damping : float or None
        Modal damping ratio of the frequency responses (default 0.02).
    flight_damping : float or None
        Modal damping ratio of the flight response (default 0.01).
    flight_outputs : tuple of str or None
        Outputs of the flight response (default: ``w`` at every station,
        ``u`` at the lowest and highest, ``wbar_vehicle``).
    zoom_window_s : (float, float) or None
        Time window (s) of the zoomed deflection plot (default: none).
    sensor_z_m : float or None
        Station (m, main part) of the attitude sensor (default: none).
    """

    n_modes: int | None = None
    stations: tuple[str, ...] | None = None
    frf_input: str | None = None
    frf_outputs: tuple[str, ...] | None = None
    frf_band_hz: tuple[float, float] | None = None
    frf_damping: float | None = None
    flight_damping: float | None = None
    flight_outputs: tuple[str, ...] | None = None
    zoom_window_s: tuple[float, float] | None = None
    sensor_z_m: float | None = None

    def __post_init__(self) -> None:
        # normalise lists (TOML arrays) to tuples; the checks against the vehicle are in validate()
        for name in ("stations", "frf_outputs", "flight_outputs", "frf_band_hz", "zoom_window_s"):
            v = getattr(self, name)
            if isinstance(v, list):
                object.__setattr__(self, name, tuple(v))

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def validate(self, vehicle: "Vehicle", source: str | None = None) -> None:
        """Check every given field against a vehicle.

        Parameters
        ----------
        vehicle : Vehicle
            The vehicle the settings belong to (its stations, engines, main
            part and pitch program bound the fields).
        source : str, optional
            File the settings came from, named in the error message.

        Returns
        -------
        None

        Raises
        ------
        VehicleError
            If a field that is not None is malformed or does not fit the
            vehicle: ``n_modes`` not a positive integer; an unknown or
            repeated station or output; an FRF input that is not ``delta`` or
            an engine's ``<engine>_lat`` / ``<engine>_ax`` (or ``delta``
            without engines); a band not ``0 < fmin < fmax`` (Hz); a damping
            ratio outside [0, 1); a zoom window outside the pitch program's
            span; a sensor station off the main part.

        Examples
        --------
        >>> import flexlv
        >>> StudySettings(frf_damping=1.5).validate(flexlv.paper_vehicle(), "v.toml")
        Traceback (most recent call last):
        ...
        flexlv.errors.VehicleError: study.frf_damping in v.toml = 1.5 must be a damping ratio in [0, 1)
        """
        w = where(source)
        station_names = [s.name for s in vehicle.all_stations()]
        if self.n_modes is not None:
            if isinstance(self.n_modes, bool) or not isinstance(self.n_modes, int) or self.n_modes < 1:
                raise VehicleError(f"study.n_modes{w} must be a positive integer, got {self.n_modes!r}")
        if self.stations is not None:
            names = _names(self.stations, "study.stations", source)
            for n in names:
                if n not in station_names:
                    raise VehicleError(f"study.stations{w} names unknown station {n!r}; "
                                       f"valid stations: {', '.join(station_names)}")
            _unique(names, "study.stations", source)
        if self.frf_input is not None:
            valid = ["delta"] + [f"{e.name}_{s}" for e in vehicle.engines for s in ("lat", "ax")]
            if not isinstance(self.frf_input, str) or self.frf_input not in valid:
                raise VehicleError(f"study.frf_input{w} = {self.frf_input!r} is not an input; "
                                   f"valid inputs: {', '.join(valid)}")
            if self.frf_input == "delta" and not vehicle.engines:
                raise VehicleError(f"study.frf_input{w} = 'delta' needs engines; the vehicle has none")
        for key in ("frf_outputs", "flight_outputs"):
            v = getattr(self, key)
            if v is not None:
                names = _names(v, f"study.{key}", source)
                for n in names:
                    _check_output(n, vehicle, f"study.{key}", source)
                _unique(names, f"study.{key}", source)
        if self.frf_band_hz is not None:
            lo, hi = _pair(self.frf_band_hz, "study.frf_band_hz", source)
            if not 0 < lo < hi:
                raise VehicleError(f"study.frf_band_hz{w} = [{lo:g}, {hi:g}] must satisfy 0 < fmin < fmax (Hz)")
        for key in ("frf_damping", "flight_damping"):
            v = getattr(self, key)
            if v is not None:
                z = number(v, f"study.{key}", source)
                if not 0 <= z < 1:
                    raise VehicleError(f"study.{key}{w} = {v!r} must be a damping ratio in [0, 1)")
        if self.zoom_window_s is not None:
            t0, t1 = _pair(self.zoom_window_s, "study.zoom_window_s", source)
            times = vehicle.pitch_program.times_s
            if not times[0] <= t0 < t1 <= times[-1]:
                raise VehicleError(f"study.zoom_window_s{w} = [{t0:g}, {t1:g}] s must satisfy "
                                   f"{times[0]:g} <= t0 < t1 <= {times[-1]:g} s (the pitch program's span)")
        if self.sensor_z_m is not None:
            z = number(self.sensor_z_m, "study.sensor_z_m", source)
            main = vehicle.part(vehicle.main_part)
            if not main.contains(z):
                raise VehicleError(f"study.sensor_z_m{w} = {z:g} m is outside the main part {main.name!r} "
                                   f"[{main.z_bottom_m:g}, {main.z_top_m:g}] m")


def _names(v: Any, name: str, source: str | None) -> tuple[str, ...]:
    if isinstance(v, str) or not isinstance(v, (list, tuple)) or not all(isinstance(x, str) for x in v):
        raise VehicleError(f"{name}{where(source)} must be a list of names, got {v!r}")
    if not v:
        raise VehicleError(f"{name}{where(source)} is empty; leave it out for the default")
    return tuple(v)


def _unique(names, name: str, source: str | None) -> None:
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise VehicleError(f"{name}{where(source)} repeats {', '.join(dup)}; give each once")


def _pair(v: Any, name: str, source: str | None) -> tuple[float, float]:
    if isinstance(v, str) or not isinstance(v, (list, tuple)) or len(v) != 2:
        raise VehicleError(f"{name}{where(source)} must be a pair [start, end], got {v!r}")
    return number(v[0], f"{name}[0]", source), number(v[1], f"{name}[1]", source)


def _check_output(name: str, vehicle: "Vehicle", field_name: str, source: str | None) -> None:
    w = where(source)
    if name in MEAN_OUTPUT_NAMES:
        return
    q, sep, st = name.partition("_")
    if not sep or q not in QUANTITY_NAMES:
        raise VehicleError(f"{field_name}{w} has output {name!r}: use <quantity>_<station> with quantity one of "
                           f"{', '.join(QUANTITY_NAMES)}, or {', '.join(MEAN_OUTPUT_NAMES)}")
    stations = [s.name for s in vehicle.all_stations()]
    if st in stations:
        return
    z = _parse_bare(st)
    if z is None:
        raise VehicleError(f"{field_name}{w} has output {name!r}: unknown station {st!r}; valid stations: "
                           f"{', '.join(stations)}, or z<metres> on the main part (e.g. z30p5)")
    main = vehicle.part(vehicle.main_part)
    if not main.contains(z):
        raise VehicleError(f"{field_name}{w} has output {name!r}: z = {z:g} m is outside the main part "
                           f"{main.name!r} [{main.z_bottom_m:g}, {main.z_top_m:g}] m")


def derived_settings(study: StudySettings, vehicle: "Vehicle") -> StudySettings:
    """``study`` with every None filled from ``vehicle`` (except n_modes)."""
    from dataclasses import replace

    all_st = vehicle.all_stations()
    named = [s for s in all_st if s.name != "cg"]
    stations = study.stations or tuple(s.name for s in all_st)
    main_named = [s for s in named if s.part == vehicle.main_part]
    main = vehicle.part(vehicle.main_part)
    top = max(main_named, key=lambda s: s.z_m).name if main_named else bare_station_name(main.z_top_m)
    frf_outputs = study.frf_outputs or tuple(dict.fromkeys(("w_cg", f"w_{top}")))
    if study.flight_outputs:
        flight = study.flight_outputs
    else:
        lo = min(all_st, key=lambda s: s.z_m).name
        hi = max(all_st, key=lambda s: s.z_m).name
        flight = tuple(dict.fromkeys([f"w_{s.name}" for s in all_st] + [f"u_{lo}", f"u_{hi}", "wbar_vehicle"]))
    return replace(
        study, stations=tuple(stations), frf_input=study.frf_input or DEFAULT_FRF_INPUT,
        frf_outputs=tuple(frf_outputs),
        frf_band_hz=tuple(study.frf_band_hz) if study.frf_band_hz else DEFAULT_FRF_BAND_HZ,
        frf_damping=DEFAULT_FRF_DAMPING if study.frf_damping is None else study.frf_damping,
        flight_damping=DEFAULT_FLIGHT_DAMPING if study.flight_damping is None else study.flight_damping,
        flight_outputs=tuple(flight),
    )
