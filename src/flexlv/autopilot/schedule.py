"""An attitude autopilot scheduled on flight time, and the margins of a design along the flight.

At each frozen flight time the pitch plant of the frozen model is built
(:func:`flight_plants`) and the PD autopilot is designed on it
(:func:`schedule_autopilot`): the gain ``-1/mu(t)`` follows the control
effectiveness, the normalised gains ``Kp``, ``Kd`` stay those of the rigid
closed-loop pole placement, and the bending filter follows the first bending
mode tracked (by MAC) along the flight.  :func:`margin_schedule` evaluates
any design (scheduled, or one autopilot held fixed) at every frozen time with
:func:`flexlv.autopilot.margins`; :func:`first_failure` finds where a design
first misses a target or goes unstable.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Sequence

import numpy as np

from ..errors import FlexlvError
from ..pitch_plant import PitchPlant, pitch_plant
from .actuator import Actuator
from .design import Autopilot, DesignTargets, design_autopilot
from .filters import FilterSection
from .margins import MarginReport, margins

__all__ = ["FILTER_KINDS", "flight_plants", "bending_filter", "ScheduledAutopilot", "schedule_autopilot",
           "MarginSchedule", "margin_schedule", "MarginFailure", "first_failure"]

#: Bending-filter recipes of :func:`bending_filter`.
FILTER_KINDS = ("default", "notch")


def _plain(x):
    if isinstance(x, (float, np.floating)):
        return float(x) if np.isfinite(x) else (None if np.isnan(x) else ("inf" if x > 0 else "-inf"))
    return x


def flight_plants(flight, sensor_z_m: float | None = None, bending_damping: float = 0.005) -> tuple:
    """The pitch plant of every frozen model of a flight.

    Parameters
    ----------
    flight : FlightModels
        From :func:`flexlv.flight.flight_models`.
    sensor_z_m : float, optional
        Attitude/rate sensor station (m, on the main part).  Default: the
        liftoff vehicle's ``[study] sensor_z_m``, else the attitude study's
        default.  The same station is used at every time: the main part is
        never jettisoned, so the station stays on the vehicle.
    bending_damping : float
        Modal damping ratio of the bending modes.

    Returns
    -------
    tuple of PitchPlant
        One per frozen time; a model shared by consecutive times (an
        unchanged vehicle) shares its plant.

    Raises
    ------
    FlexlvError
        If the station is off the main part at some time (the message names
        the time).
    """
    from ..studies.attitude import default_sensor_z
    z = default_sensor_z(flight.vehicles[0]) if sensor_z_m is None else float(sensor_z_m)
    plants: list[PitchPlant] = []
    for k, m in enumerate(flight.models):
        if k and m is flight.models[k - 1]:
            plants.append(plants[-1])
            continue
        try:
            plants.append(pitch_plant(m, z, bending_damping=bending_damping))
        except FlexlvError as exc:
            raise FlexlvError(f"frozen time {flight.times_s[k]:g} s: {exc}") from None
    return tuple(plants)


def bending_filter(kind: str, first_bending_hz: float, notch_depth_db: float = 30.0) -> tuple:
    """The bending filter of a design, centred on a first bending frequency.

    Parameters
    ----------
    kind : {"default", "notch"}
        ``"default"``: :func:`~flexlv.autopilot.default_bending_filter`'s
        recipe (a notch of damping 1.0 at ``f1`` plus a second-order low-pass
        at 0.3 ``f1``, damping 0.5).  ``"notch"``: the same notch alone (no
        low-pass: the common phase-keeping alternative, the higher modes are
        left to the structure's own attenuation).
    first_bending_hz : float
        Notch centre (Hz).
    notch_depth_db : float
        Notch attenuation at its centre (dB).

    Returns
    -------
    tuple of FilterSection

    Raises
    ------
    FlexlvError
        If ``kind`` is unknown or a section is invalid.

    Examples
    --------
    >>> [(s.kind, round(s.freq_hz, 3)) for s in bending_filter("default", 5.0)]
    [('notch', 5.0), ('lowpass', 1.5)]
    """
    if kind not in FILTER_KINDS:
        raise FlexlvError(f"bending filter kind must be one of {', '.join(FILTER_KINDS)}, got {kind!r}")
    notch = FilterSection("notch", first_bending_hz, zeta=1.0, depth_db=notch_depth_db)
    if kind == "notch":
        return (notch,)
    return (notch, FilterSection("lowpass", 0.3 * first_bending_hz, zeta=0.5))


@dataclass(frozen=True, eq=False)
class ScheduledAutopilot:
    """One PD autopilot per frozen flight time (see :func:`schedule_autopilot`).

    Attributes
    ----------
    times_s : ndarray, shape (n_times,)
        Frozen times (s).
    autopilots : tuple of Autopilot
        The design at each time.
    mu : ndarray, shape (n_times,)
        Control effectiveness of the plant at each time (1/s^2 per rad);
        ``gain = -1/mu``.
    first_bending_hz : ndarray, shape (n_times,)
        The notch centre at each time (Hz): the tracked first bending mode.
    notch_track : str or None
        Label of the tracked mode the notch follows (None without tracking).
    notch_source : tuple of str
        Per time, where the notch frequency came from: ``"tracked"`` (the
        tracked mode, found in the plant), or ``"plant"`` (the plant's first
        bending mode: no tracking given, or the track ended, e.g. at a
        jettison).
    switch_times_s : tuple of float
        Times where the vehicle changes topology (jettisons): :meth:`at`
        never interpolates across them.
    filter_kind : str
        The filter recipe (:data:`FILTER_KINDS`), or ``"custom"`` when
        :func:`schedule_autopilot` was given ``filters=``.
    """

    times_s: np.ndarray
    autopilots: tuple
    mu: np.ndarray
    first_bending_hz: np.ndarray
    notch_track: str | None
    notch_source: tuple
    switch_times_s: tuple
    filter_kind: str

    @property
    def n_times(self) -> int:
        return int(self.times_s.size)

    def fixed(self, t_s: float = 0.0) -> Autopilot:
        """The design of the frozen time ``t_s`` (the nearest frozen time), to be held all flight.

        Parameters
        ----------
        t_s : float
            Flight time (s).

        Returns
        -------
        Autopilot
        """
        return self.autopilots[int(np.argmin(np.abs(self.times_s - t_s)))]

    def at(self, t_s: float) -> Autopilot:
        """The autopilot at any flight time: gains and filter frequencies interpolated linearly.

        Between two frozen times ``kp``, ``kd``, ``gain`` and each filter
        section's frequency are interpolated linearly (damping and depth are
        the earlier point's).  Across a topology change (a time in
        :attr:`switch_times_s` between the neighbours) nothing is
        interpolated: before the switch the last design before it holds, at
        and after it the first design at or after it.

        Parameters
        ----------
        t_s : float
            Flight time (s), within ``[times_s[0], times_s[-1]]``.

        Returns
        -------
        Autopilot

        Raises
        ------
        FlexlvError
            If ``t_s`` is outside the scheduled times.
        """
        t = float(t_s)
        t0, t1 = float(self.times_s[0]), float(self.times_s[-1])
        if not (t0 <= t <= t1):
            raise FlexlvError(f"scheduled autopilot: time {t:g} s is outside the schedule [{t0:g}, {t1:g}] s")
        k = int(np.searchsorted(self.times_s, t, side="right")) - 1
        if k >= self.n_times - 1 or t == self.times_s[k]:
            return self.autopilots[min(k, self.n_times - 1)]
        ta, tb = float(self.times_s[k]), float(self.times_s[k + 1])
        a, b = self.autopilots[k], self.autopilots[k + 1]
        switches = [s for s in self.switch_times_s if ta < s <= tb]
        if switches:
            return a if t < switches[0] else b
        w = (t - ta) / (tb - ta)
        if len(a.filters) != len(b.filters) or any(fa.kind != fb.kind for fa, fb in zip(a.filters, b.filters)):
            return a if w < 0.5 else b
        lerp = (lambda x, y: x + w * (y - x))   # exact where the neighbours agree
        filters = tuple(replace(fa, freq_hz=lerp(fa.freq_hz, fb.freq_hz)) for fa, fb in zip(a.filters, b.filters))
        return replace(a, kp=lerp(a.kp, b.kp), kd=lerp(a.kd, b.kd), gain=lerp(a.gain, b.gain), filters=filters)

    def rows(self) -> list[dict]:
        """One row per frozen time: ``t_s``, ``mu_per_s2``, ``gain``, ``kp``, ``kd``, filter sections (Hz)."""
        out = []
        for t, ap, mu, src in zip(self.times_s, self.autopilots, self.mu, self.notch_source):
            row = {"t_s": float(t), "mu_per_s2": float(mu), "gain": float(ap.gain), "kp": float(ap.kp),
                   "kd": float(ap.kd), "notch_source": src}
            for f in ap.filters:
                row[f"{f.kind}_hz"] = float(f.freq_hz)
            out.append(row)
        return out

    def to_json(self) -> dict:
        """Plain-JSON schedule: times, mu, gains, filter sections per time."""
        return {"filter_kind": self.filter_kind, "notch_track": self.notch_track,
                "switch_times_s": [float(s) for s in self.switch_times_s],
                "rows": [{k: _plain(v) for k, v in r.items()} for r in self.rows()],
                "filters": [[{"kind": f.kind, "freq_hz": float(f.freq_hz), "zeta": float(f.zeta),
                              "depth_db": float(f.depth_db)} for f in ap.filters] for ap in self.autopilots]}


def _plant_first_bending_hz(plant: PitchPlant) -> float:
    if not plant.n_bending:
        raise FlexlvError("the pitch plant has no bending mode: no bending filter to schedule "
                          "(use filters=() through design_autopilot)")
    return float(plant.modal.freq_rad[1] / (2 * np.pi))


def schedule_autopilot(flight, plants: Sequence[PitchPlant] | None = None, *, times_s=None,
                       crossover_rad_s: float = 1.0, damping: float = 0.7, filter_kind: str = "default",
                       notch_depth_db: float = 30.0, actuator: Actuator | None = None,
                       filters: Callable | None = None) -> ScheduledAutopilot:
    """Design the PD autopilot and its bending filter at every frozen flight time.

    At each time: ``gain = -1/mu(t)`` from that time's plant, ``Kp = wc^2``,
    ``Kd = 2 zeta wc`` (as :func:`~flexlv.autopilot.design_autopilot`), and
    the bending filter centred on the first bending mode, followed along the
    flight by the mode tracking of ``flight`` (the track of the plant's first
    bending mode at the first time).  Where that track does not reach a time
    (it ended at a jettison) the plant's own first bending mode is used and
    the row says so (:attr:`ScheduledAutopilot.notch_source`).

    Parameters
    ----------
    flight : FlightModels or None
        Frozen-time models (:func:`flexlv.flight.flight_models`).  None:
        give ``plants`` and ``times_s`` (no tracking: the notch follows each
        plant's first bending mode).
    plants : sequence of PitchPlant, optional
        The plants at the frozen times; default :func:`flight_plants` ``(flight)``.
    times_s : array_like, optional
        Frozen times (s) when ``flight`` is None.
    crossover_rad_s : float
        Rigid-body closed-loop natural frequency (rad/s).
    damping : float
        Rigid-body closed-loop damping ratio.
    filter_kind : {"default", "notch"}
        Bending-filter recipe (:func:`bending_filter`).
    notch_depth_db : float
        Notch depth (dB).
    actuator : Actuator, optional
        Default :class:`Actuator` ``()``.
    filters : callable, optional
        ``filters(plant, first_bending_hz) -> tuple of FilterSection``:
        overrides ``filter_kind``.

    Returns
    -------
    ScheduledAutopilot

    Raises
    ------
    FlexlvError
        If plants and times disagree in number, a plant has no bending mode
        or no pitch authority.

    Examples
    --------
    A vehicle without propellant: the same design at every time.

    >>> import flexlv
    >>> from flexlv.flight import flight_models
    >>> sa = schedule_autopilot(flight_models(flexlv.paper_vehicle(), [0.0, 50.0], n_modes=3))
    >>> [round(f.freq_hz, 4) for f in sa.at(25.0).filters], sa.autopilots[0] == sa.autopilots[1]
    ([6.2575, 1.8773], True)
    """
    if flight is None:
        if plants is None or times_s is None:
            raise FlexlvError("schedule_autopilot: give frozen-time models (flight), or plants and times_s")
        times = np.asarray(times_s, dtype=float)
        switches: tuple = ()
    else:
        times = np.asarray(flight.times_s, dtype=float)
        switches = tuple(float(times[c.time_index]) for c in flight.tracking.topology_changes)
        plants = flight_plants(flight) if plants is None else plants
    plants = tuple(plants)
    if len(plants) != times.size:
        raise FlexlvError(f"schedule_autopilot: {len(plants)} plants for {times.size} frozen times")
    if filters is None and filter_kind not in FILTER_KINDS:
        raise FlexlvError(f"filter_kind must be one of {', '.join(FILTER_KINDS)}, got {filter_kind!r}")
    track = None
    if flight is not None:
        # the track holding the plant's first bending mode at the first time
        f0 = _plant_first_bending_hz(plants[0])
        fk = flight.natural_freq[0]
        j = int(np.nanargmin(np.abs(fk - f0)))
        if abs(fk[j] - f0) <= 1e-6 * f0:
            track = j
    f1, source, aps = [], [], []
    for k, p in enumerate(plants):
        f_plant = p.modal.freq_rad[1:] / (2 * np.pi) if p.n_bending else np.zeros(0)
        f, src = None, "plant"
        if track is not None:
            ft = flight.natural_freq[k, track]
            if np.isfinite(ft) and f_plant.size:
                i = int(np.argmin(np.abs(f_plant - ft)))
                if abs(f_plant[i] - ft) <= 1e-6 * ft:
                    # the plant's value of the tracked mode: identical numbers to the loop it filters
                    f, src = float(f_plant[i]), "tracked"
        if f is None:
            try:
                f = _plant_first_bending_hz(p)
            except FlexlvError as exc:
                raise FlexlvError(f"frozen time {times[k]:g} s: {exc}") from None
        secs = filters(p, f) if filters is not None else bending_filter(filter_kind, f, notch_depth_db)
        try:
            aps.append(design_autopilot(p, crossover_rad_s=crossover_rad_s, damping=damping, filters=secs,
                                        actuator=actuator))
        except FlexlvError as exc:
            raise FlexlvError(f"frozen time {times[k]:g} s: {exc}") from None
        f1.append(f)
        source.append(src)
    return ScheduledAutopilot(times_s=times.copy(), autopilots=tuple(aps), mu=np.array([p.mu for p in plants]),
                              first_bending_hz=np.array(f1),
                              notch_track=None if track is None else flight.labels[track],
                              notch_source=tuple(source), switch_times_s=switches,
                              filter_kind="custom" if filters is not None else filter_kind)


# ------------------------------------------------------------------------------------------------ margins
@dataclass(frozen=True)
class MarginFailure:
    """Where a design first fails along the flight.

    Attributes
    ----------
    time_s : float
        First frozen time where a target is missed (or the loop is unstable).
    time_index : int
    criteria : tuple of (str, float, float)
        Each missed criterion at that time: name, value, target (``"stable"``:
        value = largest closed-loop pole real part (1/s), target 0).
    first_unstable_s : float or None
        First frozen time with a right-half-plane closed-loop pole.
    """

    time_s: float
    time_index: int
    criteria: tuple
    first_unstable_s: float | None

    def to_json(self) -> dict:
        return {"time_s": self.time_s, "time_index": self.time_index, "first_unstable_s": self.first_unstable_s,
                "criteria": [{"name": n, "value": _plain(v), "target": _plain(t)} for n, v, t in self.criteria]}


def _missed(rep: MarginReport) -> list:
    tg, fl = rep.targets, rep.full_loop
    out = []
    if not rep.closed_loop_stable:
        out.append(("stable", rep.max_pole_real, 0.0))
    for name, v, t in (("gain_margin_db", fl.gain_margin_db, tg.gain_margin_db),
                       ("phase_margin_deg", fl.phase_margin_deg, tg.phase_margin_deg),
                       ("delay_margin_s", fl.delay_margin_s, tg.delay_margin_s)):
        if not v >= t:
            out.append((name, float(v), float(t)))
    for i, m in enumerate(rep.modes):
        if not m.meets_target:
            if m.stabilised_by == "gain":
                out.append((f"bending{i + 1}_gain_margin_db", -m.loop_gain_db, tg.bending_gain_margin_db))
            else:
                out.append((f"bending{i + 1}_phase_margin_deg", m.phase_margin_deg, tg.bending_phase_margin_deg))
    return out


@dataclass(frozen=True, eq=False)
class MarginSchedule:
    """Margins of one design at every frozen flight time (see :func:`margin_schedule`).

    Attributes
    ----------
    times_s : ndarray, shape (n_times,)
    reports : tuple of MarginReport
        :func:`flexlv.autopilot.margins` at each time.
    label : str
        Name of the design (``"scheduled"``, ``"fixed at 0 s"``, ...).
    targets : DesignTargets
    mu : ndarray, shape (n_times,)
        Plant control effectiveness (1/s^2 per rad).
    gains : ndarray, shape (n_times,)
        The autopilot gain used at each time.
    """

    times_s: np.ndarray
    reports: tuple
    label: str
    targets: DesignTargets
    mu: np.ndarray
    gains: np.ndarray

    @property
    def n_times(self) -> int:
        return int(self.times_s.size)

    def _rigid(self, attr):
        return np.array([getattr(r.full_loop, attr) for r in self.reports])

    @property
    def gain_margin_db(self) -> np.ndarray:
        """Rigid-band gain margin of the full loop (dB) per time."""
        return self._rigid("gain_margin_db")

    @property
    def phase_margin_deg(self) -> np.ndarray:
        """Rigid-band phase margin of the full loop (deg) per time."""
        return self._rigid("phase_margin_deg")

    @property
    def delay_margin_s(self) -> np.ndarray:
        """Rigid-band delay margin (s) per time."""
        return self._rigid("delay_margin_s")

    @property
    def closed_loop_stable(self) -> np.ndarray:
        return np.array([r.closed_loop_stable for r in self.reports])

    @property
    def targets_met(self) -> np.ndarray:
        return np.array([r.targets_met for r in self.reports])

    @property
    def max_pole_real(self) -> np.ndarray:
        """Largest closed-loop pole real part (1/s) per time."""
        return np.array([r.max_pole_real for r in self.reports])

    @property
    def n_bending(self) -> int:
        """Most bending modes reported at any time."""
        return max((len(r.modes) for r in self.reports), default=0)

    def bending(self, quantity: str) -> np.ndarray:
        """A per-mode quantity versus time, modes in the plant's frequency order.

        Parameters
        ----------
        quantity : {"freq_hz", "loop_gain_db", "gain_margin_db", "phase_margin_deg", "phase"}
            ``gain_margin_db`` = -peak loop gain (dB, positive when
            gain-stabilised); ``phase_margin_deg``: of the phase-stabilised
            modes (nan for the others); ``phase``: 1.0 where phase-stabilised.

        Returns
        -------
        ndarray, shape (n_times, n_bending)
            nan where a time has fewer modes.
        """
        out = np.full((self.n_times, self.n_bending), np.nan)
        for k, r in enumerate(self.reports):
            for i, m in enumerate(r.modes):
                if quantity == "freq_hz":
                    v = m.freq_hz
                elif quantity == "loop_gain_db":
                    v = m.loop_gain_db
                elif quantity == "gain_margin_db":
                    v = -m.loop_gain_db
                elif quantity == "phase_margin_deg":
                    v = m.phase_margin_deg if m.stabilised_by == "phase" else np.nan
                elif quantity == "phase":
                    v = float(m.stabilised_by == "phase")
                else:
                    raise FlexlvError(f"unknown bending quantity {quantity!r}; use freq_hz, loop_gain_db, "
                                      "gain_margin_db, phase_margin_deg or phase")
                out[k, i] = v
        return out

    def rows(self, n_bending: int = 3) -> list[dict]:
        """One row per frozen time, for a person to scan.

        Parameters
        ----------
        n_bending : int
            Bending modes shown (lowest first).

        Returns
        -------
        list of dict
            ``t_s``, ``mu``, ``gain_margin_db``, ``phase_margin_deg``,
            ``delay_margin_s``; per mode ``b<i>_hz`` and ``b<i>`` (``"G 23.1 dB"``:
            gain-stabilised with that margin; ``"P 45 deg"``: phase-stabilised
            with that phase margin); ``stable``, ``targets_met``, ``missed``.
        """
        out = []
        for t, r, mu in zip(self.times_s, self.reports, self.mu):
            fl = r.full_loop
            row = {"t_s": float(t), "mu": float(mu), "gain_margin_db": float(fl.gain_margin_db),
                   "phase_margin_deg": float(fl.phase_margin_deg), "delay_margin_s": float(fl.delay_margin_s)}
            for i, m in enumerate(r.modes[:n_bending]):
                row[f"b{i + 1}_hz"] = float(m.freq_hz)
                row[f"b{i + 1}"] = (f"G {-m.loop_gain_db:.1f} dB" if m.stabilised_by == "gain"
                                    else f"P {m.phase_margin_deg:.0f} deg")
            row.update(stable=bool(r.closed_loop_stable), targets_met=bool(r.targets_met),
                       missed=", ".join(n for n, _, _ in _missed(r)))
            out.append(row)
        return out

    def text(self, n_bending: int = 3) -> str:
        """:meth:`rows` as an aligned plain-text table.

        Parameters
        ----------
        n_bending : int
            Bending modes shown (lowest first).

        Returns
        -------
        str
        """
        rows = self.rows(n_bending)
        keys = list(dict.fromkeys(k for r in rows for k in r))

        def fmt(v):
            if isinstance(v, bool):
                return "yes" if v else "NO"
            if isinstance(v, float):
                return "inf" if v == np.inf else f"{v:.4g}" if abs(v) < 1e4 else f"{v:.3e}"
            return str(v)

        cells = [[fmt(r.get(k, "")) for k in keys] for r in rows]
        w = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(keys)]
        lines = ["  ".join(k.rjust(w[i]) for i, k in enumerate(keys))]
        lines += ["  ".join(c[i].rjust(w[i]) for i in range(len(keys))) for c in cells]
        return f"{self.label}\n" + "\n".join(lines)

    def failure(self) -> MarginFailure | None:
        """:func:`first_failure` of this schedule."""
        return first_failure(self)

    def to_json(self) -> dict:
        """Plain-JSON table: per time the margin report and the gain used."""
        return {"label": self.label, "times_s": [float(t) for t in self.times_s],
                "mu": [float(m) for m in self.mu], "gains": [float(g) for g in self.gains],
                "targets": {k: float(v) for k, v in vars(self.targets).items()},
                "rows": [{k: _plain(v) for k, v in r.items()} for r in self.rows(self.n_bending)],
                "reports": [_json_clean(r.to_json()) for r in self.reports],
                "failure": None if self.failure() is None else self.failure().to_json()}

    def plot(self, axes=None, others=()):
        """Margins versus flight time with the targets (:func:`flexlv.studies.flight_plots.margin_schedule_figure`).

        Parameters
        ----------
        axes : sequence of 6 Axes, optional
        others : sequence of MarginSchedule
            Further designs drawn on the same panels (e.g. the fixed design).

        Returns
        -------
        FigureHandles
        """
        from ..studies.flight_plots import margin_schedule_figure
        return margin_schedule_figure((self, *others), axes=axes)


def _json_clean(d):
    if isinstance(d, dict):
        return {k: _json_clean(v) for k, v in d.items()}
    if isinstance(d, (list, tuple)):
        return [_json_clean(v) for v in d]
    return _plain(d)


def margin_schedule(plants: Sequence[PitchPlant], autopilots, times_s, targets: DesignTargets | None = None,
                    label: str | None = None, omega=None) -> MarginSchedule:
    """Margins of a design at every frozen flight time.

    Parameters
    ----------
    plants : sequence of PitchPlant
        The plant at each frozen time (:func:`flight_plants`).
    autopilots : ScheduledAutopilot, sequence of Autopilot, or Autopilot
        A schedule (one design per time), or one autopilot held fixed all flight.
    times_s : array_like
        Frozen times (s), one per plant.
    targets : DesignTargets, optional
        Default :class:`DesignTargets` ``()``.
    label : str, optional
        Name of the design in tables and legends (default ``"scheduled"`` or ``"fixed"``).
    omega : callable or None, optional
        ``omega(plant) -> grid`` (rad/s) for :func:`margins`; default its own grid.

    Returns
    -------
    MarginSchedule

    Raises
    ------
    FlexlvError
        If the numbers of plants, autopilots and times disagree (or anything
        :func:`margins` raises, with the frozen time named).
    """
    times = np.asarray(times_s, dtype=float)
    plants = tuple(plants)
    if isinstance(autopilots, ScheduledAutopilot):
        aps, default_label = autopilots.autopilots, "scheduled"
    elif isinstance(autopilots, Autopilot):
        aps, default_label = (autopilots,) * len(plants), "fixed"
    else:
        aps, default_label = tuple(autopilots), "scheduled"
    if not (len(plants) == len(aps) == times.size):
        raise FlexlvError(f"margin_schedule: {len(plants)} plants, {len(aps)} autopilots and {times.size} "
                          "frozen times; give one of each per time")
    targets = targets or DesignTargets()
    reports: list[MarginReport] = []
    for k, (p, ap) in enumerate(zip(plants, aps)):
        if k and p is plants[k - 1] and ap is aps[k - 1]:
            reports.append(reports[-1])   # unchanged vehicle and design: same report
            continue
        try:
            reports.append(margins(p, ap, targets, omega=None if omega is None else omega(p)))
        except FlexlvError as exc:
            raise FlexlvError(f"frozen time {times[k]:g} s: {exc}") from None
    return MarginSchedule(times_s=times.copy(), reports=tuple(reports), label=label or default_label,
                          targets=targets, mu=np.array([p.mu for p in plants]),
                          gains=np.array([ap.gain for ap in aps]))


def first_failure(schedule: MarginSchedule) -> MarginFailure | None:
    """The first frozen time where a design misses a target or is unstable.

    Parameters
    ----------
    schedule : MarginSchedule

    Returns
    -------
    MarginFailure or None
        None when every target is met at every time.
    """
    bad = np.flatnonzero(~schedule.targets_met)
    if not bad.size:
        return None
    k = int(bad[0])
    unstable = np.flatnonzero(~schedule.closed_loop_stable)
    return MarginFailure(float(schedule.times_s[k]), k, tuple(_missed(schedule.reports[k])),
                         float(schedule.times_s[unstable[0]]) if unstable.size else None)
