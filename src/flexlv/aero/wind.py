"""Wind inputs for python-control responses: design profile, 1-cosine gusts, Dryden turbulence.

Every function returns arrays on a time grid (or a function of altitude)
that can be fed to ``control.forced_response`` as the wind input (e.g.
alpha_w = v_w / V of the pitch plant).  Wind speeds are horizontal, in the
pitch plane, in m/s.

Sources
-------
* Design profile: the construction (a scalar wind-speed envelope with a
  peak band near 10-14 km, the shear build-up below it and the back-off
  above) follows the synthetic scalar wind profiles of NASA/MSFC design
  criteria (NASA-HDBK-1001, *Terrestrial Environment (Climatic) Criteria
  Handbook for Use in Aerospace Vehicle Development*, section 2.3;
  NASA TM X-53957 and its successors).  The default NUMBERS (75 m/s between
  10.5 and 13.5 km, 10 m/s at 1 km, 25 m/s above 20 km) are REPRESENTATIVE
  of a 95th-percentile windiest-month profile at Cape Kennedy, not values
  read from those documents: a design study must replace them by its
  range's criteria (every breakpoint is a parameter).
* 1-cosine gust: the discrete-gust shape of MIL-F-8785C section 3.7.5 /
  MIL-HDBK-1797 (full 1-cosine over the gust length; amplitude and length
  are the user's).
* Dryden: MIL-F-8785C section 3.7.2-3.7.3 (and MIL-HDBK-1797, whose lateral
  form with 2 L_v is the same spectrum): lateral spectrum
  Phi_v(Omega) = sigma^2 (L/pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2, scale length
  L_v = h / (0.177 + 0.000823 h)^1.2 ft below 1000 ft, 1750 ft above 2000 ft,
  linear in between.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ..errors import FlexlvError, check_finite, check_positive, check_time_grid

__all__ = ["WindProfile", "design_wind_profile", "one_minus_cosine_gust", "GustSweep", "gust_sweep",
           "dryden_scale_length_m", "dryden_filter", "dryden_psd", "dryden_discretisation", "DrydenTurbulence",
           "dryden_turbulence", "FT"]

#: One international foot (m).
FT = 0.3048


# wind and gust arguments are numbers: a string or a bool is a mistake, not a value to convert
_positive = partial(check_positive, numbers_only=True)
_finite = partial(check_finite, numbers_only=True)


# ---------------------------------------------------------------- design profile

@dataclass(frozen=True, eq=False)
class WindProfile:
    """Wind speed versus altitude: piecewise linear between breakpoints, power law near the ground.

    Attributes
    ----------
    altitude_m : ndarray
        Breakpoint altitudes (m), increasing, the first at 0.
    speed_m_s : ndarray
        Wind speed at the breakpoints (m/s).
    surface_exponent : float
        Below the second breakpoint the speed follows a power law
        u(z) = u_1 (z / z_1)^exponent (the ground-wind shape), 0 at z = 0.
    source : str
        What the numbers are (sourced or representative).
    """

    altitude_m: np.ndarray
    speed_m_s: np.ndarray
    surface_exponent: float
    source: str

    def speed_at(self, altitude_m):
        """Wind speed (m/s) at altitudes (m); the last value is held above the last breakpoint.

        Parameters
        ----------
        altitude_m : float or array_like
            Altitude (m), >= 0.

        Returns
        -------
        ndarray
        """
        z = np.asarray(altitude_m, dtype=float)
        if not np.all(np.isfinite(z)) or np.any(z < 0):
            raise FlexlvError("wind profile altitude_m must be finite and >= 0 (m)")
        z1, u1 = self.altitude_m[1], self.speed_m_s[1]
        low = u1 * np.clip(z / z1, 0.0, 1.0) ** self.surface_exponent
        return np.where(z < z1, low, np.interp(z, self.altitude_m, self.speed_m_s))

    def along(self, altitude_m):
        """The wind speed a vehicle meets on its altitude history (an input signal on the same grid).

        Parameters
        ----------
        altitude_m : array_like
            Altitude history (m), e.g. ``ascent.y``.

        Returns
        -------
        ndarray
            Wind speed (m/s) at each sample.
        """
        return self.speed_at(altitude_m)

    def to_json(self) -> dict:
        """Plain-JSON dict of the breakpoints."""
        return {"altitude_m": self.altitude_m.tolist(), "speed_m_s": self.speed_m_s.tolist(),
                "surface_exponent": self.surface_exponent, "source": self.source}

    def plot(self, ax=None):
        """The profile (:func:`flexlv.aero.plots.wind_profile_figure`).

        Parameters
        ----------
        ax : Axes, optional
        """
        from .plots import wind_profile_figure
        return wind_profile_figure(self, ax=ax)


def design_wind_profile(*, peak_speed_m_s: float = 75.0, peak_base_m: float = 10500.0, peak_top_m: float = 13500.0,
                        speed_1km_m_s: float = 10.0, upper_speed_m_s: float = 25.0, upper_base_m: float = 20000.0,
                        top_m: float = 80000.0, surface_exponent: float = 1.0 / 7.0) -> WindProfile:
    """A synthetic high-percentile design wind profile (speed versus altitude).

    Shape: power law from 0 at the ground to ``speed_1km_m_s`` at 1 km,
    linear shear build-up to ``peak_speed_m_s`` at ``peak_base_m``, constant
    to ``peak_top_m``, linear back-off to ``upper_speed_m_s`` at
    ``upper_base_m``, constant to ``top_m``.  The shape follows the NASA/MSFC
    synthetic scalar profiles (NASA-HDBK-1001 section 2.3); the default
    numbers are representative of a 95th-percentile windiest-month profile,
    not sourced (see the module notes).

    Parameters
    ----------
    peak_speed_m_s : float
        Peak wind speed (m/s).
    peak_base_m, peak_top_m : float
        Altitude band of the peak (m).
    speed_1km_m_s : float
        Speed at 1 km (m/s), the top of the ground-wind power law.
    upper_speed_m_s : float
        Speed above ``upper_base_m`` (m/s).
    upper_base_m : float
        Altitude where the back-off ends (m).
    top_m : float
        Last breakpoint (m); the speed is held above it.
    surface_exponent : float
        Power-law exponent below 1 km.

    Returns
    -------
    WindProfile

    Examples
    --------
    >>> p = design_wind_profile()
    >>> p.speed_at([1000.0, 12000.0, 30000.0]).tolist()
    [10.0, 75.0, 25.0]
    """
    pts = [("1 km", 1000.0), ("peak_base_m", peak_base_m), ("peak_top_m", peak_top_m),
           ("upper_base_m", upper_base_m), ("top_m", top_m)]
    z = [0.0]
    for name, v in pts:
        v = _positive(v, name)
        if v <= z[-1]:
            raise FlexlvError(f"design_wind_profile(): {name} = {v:g} m must lie above the previous breakpoint "
                              f"({z[-1]:g} m); order: 1 km < peak_base_m < peak_top_m < upper_base_m < top_m")
        z.append(v)
    speeds = [0.0, _positive(speed_1km_m_s, "speed_1km_m_s"), _positive(peak_speed_m_s, "peak_speed_m_s"),
              peak_speed_m_s, _positive(upper_speed_m_s, "upper_speed_m_s"), upper_speed_m_s]
    exponent = _positive(surface_exponent, "surface_exponent")
    return WindProfile(np.array(z), np.array(speeds, dtype=float), exponent,
                       "representative synthetic scalar profile (shape: NASA-HDBK-1001 sec. 2.3; numbers are "
                       "not sourced design criteria)")


# ---------------------------------------------------------------- discrete gusts

def one_minus_cosine_gust(t, amplitude_m_s: float, length_m: float, speed_m_s: float, start_s: float = 0.0):
    """A 1-cosine discrete gust met at constant speed: v = (A/2)(1 - cos(2 pi x / L)), 0 <= x = V (t - t0) <= L.

    Parameters
    ----------
    t : array_like
        Times (s).
    amplitude_m_s : float
        Peak gust speed A (m/s); negative for a gust the other way.
    length_m : float
        Gust length L (m): the full 1-cosine; the peak is at L/2.
    speed_m_s : float
        Vehicle speed V through the frozen gust (m/s).
    start_s : float
        Time t0 at which the vehicle enters the gust (s).

    Returns
    -------
    ndarray
        Gust speed (m/s) at ``t``; zero outside the gust.  Its integral over
        time is A L / (2 V).

    Examples
    --------
    >>> one_minus_cosine_gust([0.0, 0.5, 1.0, 2.0], 10.0, 100.0, 100.0).round(12).tolist()
    [0.0, 10.0, 0.0, 0.0]
    """
    t = np.asarray(t, dtype=float)
    # no-mutate: added after the triage (docs/mutation/wind.md), so the function's mutant names still hold
    if not np.all(np.isfinite(t)):  # pragma: no mutate
        raise FlexlvError("one_minus_cosine_gust(): t must be finite times (s); a NaN or infinite time was given")
    a = _finite(amplitude_m_s, "amplitude_m_s")
    length = _positive(length_m, "length_m")
    v = _positive(speed_m_s, "speed_m_s")
    t0 = _finite(start_s, "start_s")
    x = v * (t - t0)
    inside = (x >= 0) & (x <= length)
    return np.where(inside, 0.5 * a * (1.0 - np.cos(2 * np.pi * x / length)), 0.0)


@dataclass(frozen=True, eq=False)
class GustSweep:
    """1-cosine gusts of several lengths and, optionally, the peak response to each.

    Attributes
    ----------
    t : ndarray
        Time grid (s).
    lengths_m : ndarray
        Gust lengths (m).
    signals : ndarray, shape (n_lengths, n_t)
        Gust speed histories (m/s).
    peaks : ndarray or None
        max |response| for each length (the response's units), when a
        response function was given.
    amplitude_m_s, speed_m_s, start_s : float
    """

    t: np.ndarray
    lengths_m: np.ndarray
    signals: np.ndarray = field(repr=False)
    peaks: np.ndarray | None
    amplitude_m_s: float
    speed_m_s: float
    start_s: float

    @property
    def worst_length_m(self) -> float:
        """The gust length with the largest peak response (m)."""
        if self.peaks is None:
            raise FlexlvError("gust_sweep() was called without a response function: no worst length")
        return float(self.lengths_m[int(np.argmax(self.peaks))])

    def to_json(self) -> dict:
        """Plain-JSON dict (lengths, peaks and the worst length; not the signals)."""
        out = {"lengths_m": self.lengths_m.tolist(), "amplitude_m_s": self.amplitude_m_s,
               "speed_m_s": self.speed_m_s, "start_s": self.start_s,
               "peaks": None if self.peaks is None else self.peaks.tolist()}
        if self.peaks is not None:
            out["worst_length_m"] = self.worst_length_m
        return out

    def plot(self, axes=None):
        """Gust shapes (and peak response versus length) (:func:`flexlv.aero.plots.gust_figure`).

        Parameters
        ----------
        axes : Axes or sequence of Axes, optional
        """
        from .plots import gust_figure
        return gust_figure(self, axes=axes)


def gust_sweep(t, amplitude_m_s: float, lengths_m, speed_m_s: float, start_s: float = 0.0,
               response=None) -> GustSweep:
    """1-cosine gusts swept over lengths, to find the worst one.

    Parameters
    ----------
    t : array_like
        Strictly increasing time grid (s); it should hold the longest gust.
    amplitude_m_s : float
        Peak gust speed (m/s).
    lengths_m : array_like
        Gust lengths (m), positive.
    speed_m_s : float
        Vehicle speed (m/s).
    start_s : float
        Gust entry time (s).
    response : callable, optional
        ``response(t, gust) -> array``: e.g. ``lambda t, u: control.forced_response(sys, t, u / V).outputs[k]``;
        the sweep records max |response| for each length.

    Returns
    -------
    GustSweep

    Examples
    --------
    >>> s = gust_sweep(np.linspace(0, 4, 401), 5.0, [50.0, 100.0, 200.0], 100.0,
    ...                response=lambda t, u: np.cumsum(u) * (t[1] - t[0]))
    >>> s.worst_length_m
    200.0
    """
    t = check_time_grid(t, "t")
    lengths = np.asarray(lengths_m, dtype=float)
    if lengths.ndim != 1 or lengths.size < 1 or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
        raise FlexlvError(f"gust_sweep(): lengths_m must be positive gust lengths (m), got {lengths_m!r}")
    v = _positive(speed_m_s, "speed_m_s")
    t0 = _finite(start_s, "start_s")
    if t0 + lengths.max() / v > t[-1]:
        raise FlexlvError(f"gust_sweep(): the time grid ends at {t[-1]:g} s, before the longest gust ends "
                          f"({t0 + lengths.max() / v:g} s); extend t")
    signals = np.array([one_minus_cosine_gust(t, amplitude_m_s, L, v, t0) for L in lengths])
    peaks = None
    if response is not None:
        peaks = np.array([float(np.max(np.abs(np.asarray(response(t, s), dtype=float)))) for s in signals])
    return GustSweep(t, lengths, signals, peaks, float(amplitude_m_s), v, t0)


# ---------------------------------------------------------------- Dryden turbulence

def dryden_scale_length_m(altitude_m: float) -> float:
    """MIL-F-8785C lateral Dryden scale length L_v at an altitude (m).

    Below 1000 ft, L_v = h / (0.177 + 0.000823 h)^1.2 (h in ft, at least
    10 ft); above 2000 ft, 1750 ft; linear between 1000 ft (where the
    low-altitude formula gives 1000 ft) and 2000 ft.

    Parameters
    ----------
    altitude_m : float
        Altitude above ground (m), >= 0.

    Returns
    -------
    float
        Scale length (m).

    Examples
    --------
    >>> round(dryden_scale_length_m(10000.0) / FT, 9)
    1750.0
    """
    h = _finite(altitude_m, "altitude_m")
    if h < 0:
        raise FlexlvError(f"altitude_m must be >= 0, got {altitude_m!r}")
    h_ft = max(h / FT, 10.0)
    if h_ft <= 1000.0:
        return h_ft / (0.177 + 0.000823 * h_ft) ** 1.2 * FT
    if h_ft >= 2000.0:
        return 1750.0 * FT
    low = 1000.0 / (0.177 + 0.000823 * 1000.0) ** 1.2
    return (low + (1750.0 - low) * (h_ft - 1000.0) / 1000.0) * FT


def dryden_psd(freq_rad, speed_m_s: float, scale_length_m: float, sigma_m_s: float):
    """Dryden lateral-gust power spectral density in time, one-sided (MIL-F-8785C convention).

    Phi(omega) = sigma^2 L / (pi V) (1 + 3 (L omega / V)^2) / (1 + (L omega / V)^2)^2, whose
    integral over omega in [0, inf) is sigma^2.

    Parameters
    ----------
    freq_rad : array_like
        Angular frequency omega (rad/s), >= 0.
    speed_m_s : float
        Vehicle speed V (m/s).
    scale_length_m : float
        Scale length L (m).
    sigma_m_s : float
        RMS gust speed (m/s).

    Returns
    -------
    ndarray
        PSD ((m/s)^2 per rad/s).
    """
    w = np.asarray(freq_rad, dtype=float)
    v, length, s = (_positive(speed_m_s, "speed_m_s"), _positive(scale_length_m, "scale_length_m"),
                    _positive(sigma_m_s, "sigma_m_s"))
    x2 = (length * w / v) ** 2
    return s * s * length / (np.pi * v) * (1 + 3 * x2) / (1 + x2) ** 2


def dryden_filter(speed_m_s: float, scale_length_m: float, sigma_m_s: float):
    """Dryden lateral shaping filter H(s) = sigma sqrt(tau) (1 + sqrt(3) tau s) / (1 + tau s)^2, tau = L / V.

    Driven by unit-intensity white noise (autocorrelation delta(tau), two-sided
    PSD 1), its output has the one-sided PSD |H(j omega)|^2 / pi = :func:`dryden_psd`
    and the variance sigma^2.

    Parameters
    ----------
    speed_m_s : float
        Vehicle speed V (m/s).
    scale_length_m : float
        Scale length L (m).
    sigma_m_s : float
        RMS gust speed (m/s).

    Returns
    -------
    control.TransferFunction
        Input ``noise``, output ``v_gust`` (m/s).
    """
    import control

    v, length, s = (_positive(speed_m_s, "speed_m_s"), _positive(scale_length_m, "scale_length_m"),
                    _positive(sigma_m_s, "sigma_m_s"))
    tau = length / v
    k = s * np.sqrt(tau)
    return control.tf([k * np.sqrt(3.0) * tau, k], [tau * tau, 2 * tau, 1.0], inputs="noise", outputs="v_gust",
                      name="dryden")


@dataclass(frozen=True, eq=False)
class DrydenTurbulence:
    """A Dryden lateral turbulence record on a uniform time grid.

    Attributes
    ----------
    t : ndarray
        Time (s).
    v_m_s : ndarray
        Lateral gust speed (m/s).
    sigma_m_s : float
        Target RMS (m/s).
    scale_length_m : float
        Scale length used (m).
    speed_m_s : float
        Vehicle speed (m/s).
    altitude_m : float
        Altitude of the scale length (m).
    seed : int or None
        Seed of the numpy Generator.
    filter : control.TransferFunction
        The shaping filter.
    """

    t: np.ndarray
    v_m_s: np.ndarray = field(repr=False)
    sigma_m_s: float
    scale_length_m: float
    speed_m_s: float
    altitude_m: float
    seed: int | None
    filter: object = field(repr=False)

    def to_json(self) -> dict:
        """Plain-JSON dict of the parameters and the record's sample statistics."""
        return {"sigma_m_s": self.sigma_m_s, "scale_length_m": self.scale_length_m, "speed_m_s": self.speed_m_s,
                "altitude_m": self.altitude_m, "seed": self.seed, "n_samples": int(self.t.size),
                "dt_s": float(self.t[1] - self.t[0]), "sample_rms_m_s": float(np.sqrt(np.mean(self.v_m_s ** 2)))}


def dryden_discretisation(system, dt_s: float):
    """Exact sampling of a strictly proper filter driven by unit-intensity white noise (Van Loan).

    Parameters
    ----------
    system : control.StateSpace or control.TransferFunction
        Continuous, stable, strictly proper, one input.
    dt_s : float
        Sample interval (s).

    Returns
    -------
    tuple
        ``(Ad, Gd, C, P)``: x[k+1] = Ad x[k] + Gd e[k] with e ~ N(0, I), y = C x,
        and the stationary state covariance P (A P + P A^T + B B^T = 0), so
        that the samples have exactly the continuous process's covariance.
    """
    import control
    from scipy.linalg import expm, cholesky

    ss = control.ss(system)
    a, b, c = np.asarray(ss.A), np.asarray(ss.B), np.asarray(ss.C)
    n = a.shape[0]
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n] = -a
    m[:n, n:] = b @ b.T
    m[n:, n:] = a.T
    f = expm(m * dt_s)
    ad = f[n:, n:].T
    qd = ad @ f[:n, n:]
    qd = 0.5 * (qd + qd.T)
    p = control.lyap(a, b @ b.T)
    return ad, cholesky(qd, lower=True), c, 0.5 * (p + p.T)


def dryden_turbulence(t, speed_m_s: float, altitude_m: float, *, sigma_m_s: float, seed: int | None = None,
                      scale_length_m: float | None = None) -> DrydenTurbulence:
    """Dryden lateral turbulence: seeded white noise through the Dryden shaping filter, sampled exactly.

    The continuous filter (:func:`dryden_filter`, a python-control
    TransferFunction) is sampled exactly for a white-noise input (Van Loan),
    started from its stationary distribution and run by
    ``control.forced_response`` on a discrete StateSpace driven by
    ``numpy.random.default_rng(seed)`` normals: the record is stationary from
    the first sample, has the Dryden autocorrelation at the sample times and
    the variance sigma^2 for any time step.  Frozen flight condition: one
    speed and one altitude (the max-Q case); the intensity sigma is the
    user's (MIL-F-8785C Fig. 7 gives it versus altitude and probability of
    exceedance).

    Parameters
    ----------
    t : array_like
        Uniform, strictly increasing time grid (s).
    speed_m_s : float
        Vehicle speed V (m/s).
    altitude_m : float
        Altitude (m) of the scale length (:func:`dryden_scale_length_m`).
    sigma_m_s : float
        RMS lateral gust speed (m/s).
    seed : int, optional
        Seed of the numpy Generator (reproducible records).
    scale_length_m : float, optional
        Overrides the altitude-scheduled scale length (m).

    Returns
    -------
    DrydenTurbulence
    """
    import control

    t = check_time_grid(t, "t")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-9, atol=0.0):
        raise FlexlvError("dryden_turbulence(): the time grid t must be uniform (constant step)")
    length = dryden_scale_length_m(altitude_m) if scale_length_m is None else _positive(scale_length_m,
                                                                                      "scale_length_m")
    h = dryden_filter(speed_m_s, length, sigma_m_s)
    ad, gd, c, p = dryden_discretisation(h, float(dt[0]))
    rng = np.random.default_rng(seed)
    x0 = np.linalg.cholesky(p) @ rng.standard_normal(p.shape[0])
    e = rng.standard_normal((gd.shape[1], t.size))
    sysd = control.ss(ad, gd, c, np.zeros((1, gd.shape[1])), float(dt[0]))
    y = control.forced_response(sysd, T=np.arange(t.size) * float(dt[0]), U=e, X0=x0).outputs
    return DrydenTurbulence(t, np.asarray(y, dtype=float).ravel(), float(sigma_m_s), float(length),
                            float(speed_m_s), float(altitude_m), seed, h)
