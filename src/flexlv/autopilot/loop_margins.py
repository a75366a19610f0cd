"""Stability margins of any SISO loop: every crossing, signed gain margins, delay margin, Nyquist count.

Why not ``control.stability_margins`` (measured, python-control 0.10.2): on
flexlv's own attitude loop (paper vehicle, double-compatible model, default
autopilot; the 80-state ``StateSpace`` L = F A K P of
:func:`flexlv.autopilot.margins.loop_transfer`) it raises
``numpy.linalg.LinAlgError: Array must not contain infs or NaNs``, for the
``StateSpace`` and for ``control.tf(L)`` alike: it converts the loop to a
polynomial transfer function whose coefficients overflow with 36 lightly
damped modes.  On small loops it works (with ``returnall=True`` it lists the
crossings of the conditionally stable test loop of tests/test_loop_margins.py
as gain *ratios*, 0.269 for the -11.4 dB low-frequency margin), and on an
``FRD`` of the attitude loop it returns the right smallest margins (14.63 dB,
49.70 deg); ``control.nyquist_response`` counted the attitude loop right
(0 with the bending filter, 2 without), so the issue's remark on its count
was not reproduced here.  This module builds its grid from the loop's own
poles and zeros, refines every crossing by a root finder on the exact
response, signs the gain margins, and counts the encirclements on the full
Nyquist contour with explicit indentations.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import control
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ..errors import FlexlvError

__all__ = ["StabilityMargins", "loop_margins"]

#: abs(L) below which the response is not refined and no phase crossover is listed (a gain margin above 100 dB):
#: there the phase of a high-order loop is round-off (the block sum cancels to 1e-16 of its terms).
NEGLIGIBLE_GAIN = 1e-5

#: Relative tolerance (of the largest root magnitude) under which a pole counts as lying on the imaginary axis:
#: above the split of a computed double pole (sqrt(eps) ~ 1.5e-8; measured 2.8e-9 for control.ss of 1/s^2 loops).
AXIS_TOL = 1e-7


@dataclass(frozen=True)
class StabilityMargins:
    """Margins of a SISO loop L in negative feedback (closed loop 1 / (1 + L)).

    Attributes
    ----------
    gain_margins : tuple of (float, float)
        One ``(frequency_rad, margin_db)`` pair per phase crossover (L on the
        negative real axis), in increasing frequency.  Signed: ``margin_db > 0``
        means the loop gain can rise by that much before the crossing reaches
        -1; ``margin_db < 0`` means it can fall by that much (the
        low-frequency gain margin of a conditionally stable loop).  A loop
        without integrator whose L(0) is negative real (an unstable plant
        under PD) has its first phase crossover at frequency 0.  Crossings
        where abs(L) < 1e-5 (margins above 100 dB) are not listed.
    phase_margins : tuple of (float, float)
        One ``(frequency_rad, margin_deg)`` pair per gain crossover (abs(L) = 1),
        in increasing frequency; ``margin_deg = 180 + arg L`` wrapped to
        (-180, 180].
    delay_margin_s : float
        Smallest pure delay (s) that brings a gain crossover onto -1: the
        minimum over the gain crossovers of the phase lag needed, wrapped to
        [0, 360) deg, over the frequency; ``inf`` without a gain crossover.
    min_return_difference : (float, float)
        ``(frequency_rad, value)`` of the smallest abs(1 + L) on the imaginary axis.
    encirclements : int
        Net counter-clockwise encirclements of -1 by L along the full Nyquist
        contour (indented to the right of the imaginary-axis poles).
    open_loop_unstable_poles : int
        Open-loop poles in the open right half-plane (P).
    closed_loop_stable : bool
        ``encirclements == open_loop_unstable_poles`` (Nyquist: Z = N_cw + P
        = 0) and the locus does not touch -1.

    Notes
    -----
    The sampled frequency response used is kept for :meth:`plot` (not a field).
    """

    gain_margins: tuple
    phase_margins: tuple
    delay_margin_s: float
    min_return_difference: tuple
    encirclements: int
    open_loop_unstable_poles: int
    closed_loop_stable: bool

    @property
    def frequency_response(self) -> tuple[np.ndarray, np.ndarray]:
        """``(omega, L)``: the sampled grid (rad/s) and L(j omega) the margins were read from."""
        frf = getattr(self, "_frf", None)
        if frf is None:
            raise FlexlvError("this StabilityMargins carries no frequency response (built by hand, not by "
                              "loop_margins); call flexlv.loop_margins(L) to get one")
        return frf

    def to_json(self) -> dict:
        """Plain-JSON dict of the fields (``inf`` delay margin as the string ``"inf"``)."""
        d = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, tuple):
                v = [list(map(float, x)) for x in v] if v and isinstance(v[0], tuple) else [float(x) for x in v]
            elif isinstance(v, float) and not np.isfinite(v):
                v = "inf" if v > 0 else "nan"
            d[f.name] = v
        return d

    def table(self) -> str:
        """A readable multi-line table of every crossing and the verdict."""
        lines = ["phase crossovers (gain margins):"]
        lines += [f"  {w:12.6g} rad/s  {w / (2 * np.pi):10.5g} Hz  GM {g:+9.3f} dB" for w, g in self.gain_margins] \
            or ["  none"]
        lines.append("gain crossovers (phase margins):")
        lines += [f"  {w:12.6g} rad/s  {w / (2 * np.pi):10.5g} Hz  PM {p:+9.3f} deg" for w, p in self.phase_margins] \
            or ["  none"]
        w, r = self.min_return_difference
        verdict = "stable" if self.closed_loop_stable else "UNSTABLE"
        lines += [f"delay margin: {self.delay_margin_s * 1e3:.4g} ms",
                  f"min |1 + L|: {r:.4g} at {w:.6g} rad/s",
                  f"encirclements of -1 (ccw): {self.encirclements}, open-loop unstable poles: "
                  f"{self.open_loop_unstable_poles} -> closed loop {verdict}"]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def plot(self, ax=None, kind: str = "nyquist", title: str = ""):
        """Nyquist or Nichols plot with the crossings marked (:mod:`flexlv.autopilot.margin_plots`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into; default a new figure.
        kind : {"nyquist", "nichols"}
        title : str
            Axes title (default: the kind and the verdict).

        Returns
        -------
        flexlv.plots.FigureHandles
        """
        from .margin_plots import margins_figure
        return margins_figure(self, ax=ax, kind=kind, title=title)


# ------------------------------------------------------------------ evaluation
def _block_schur(A: np.ndarray):
    """(block-diagonal form, transformation, block sizes) of A by slycot ``mb03rd`` at one fixed pmax.

    ``control.bdschur`` searches pmax by bisection until the form is
    non-defective, which never happens with a double integrator: 34 calls,
    0.8 s on the 290-state FEM loop.  One call with transformation entries
    bounded by 1e3 (condition 649 on the attitude loops, blocks of size <= 2;
    checked: <= 1e6, else ``control.bdschur``).
    """
    from scipy.linalg import schur
    from slycot import mb03rd
    As, Ts = schur(A)
    Am, T, sizes, _ = mb03rd(A.shape[0], As, Ts, pmax=1e3)
    if np.linalg.cond(T) > 1e6:
        Am, T, sizes = control.bdschur(A, condmax=1e6)
    return Am, T, np.asarray(sizes, dtype=int)


class _BlockDiagonal:
    """Exact evaluation of a SISO state space C (sI - A)^-1 B + D in block-diagonal Schur form.

    ``control.frequency_response`` on a ``StateSpace`` goes through slycot
    ``tb05ad`` frequency by frequency: measured 0.7 ms per frequency on the
    290-state FEM attitude loop (23 s for one call of :func:`loop_margins`).
    A block-diagonal Schur form splits A once into small blocks (a Jordan
    block such as the rigid pitch double integrator stays one block), after
    which every frequency costs a few operations per block, vectorised.
    """

    def __init__(self, sys: control.StateSpace):
        A, B, C = np.asarray(sys.A, float), np.asarray(sys.B, float), np.asarray(sys.C, float)
        self.D = complex(np.asarray(sys.D).reshape(-1)[0]) if np.size(sys.D) else 0.0
        if A.shape[0] == 0:
            self.one = self.two = None
            self.big = []
            return
        Am, T, sizes = _block_schur(A)
        b = np.linalg.solve(T, B[:, 0])
        c = C[0] @ T
        starts = np.r_[0, np.cumsum(sizes)[:-1]].astype(int)
        one = [k for k, m in zip(starts, sizes) if m == 1]
        two = [k for k, m in zip(starts, sizes) if m == 2]
        self.one = (Am[one, one], c[one] * b[one]) if one else None
        if two:
            k = np.array(two)
            a11, a12, a21, a22 = Am[k, k], Am[k, k + 1], Am[k + 1, k], Am[k + 1, k + 1]
            c1, c2, b1, b2 = c[k], c[k + 1], b[k], b[k + 1]
            # c^T adj(sI - A) b = s (c1 b1 + c2 b2) + (c1 a12 b2 + c2 a21 b1 - c1 a22 b1 - c2 a11 b2)
            self.two = (a11 + a22, a11 * a22 - a12 * a21, c1 * b1 + c2 * b2,
                        c1 * a12 * b2 + c2 * a21 * b1 - c1 * a22 * b1 - c2 * a11 * b2)
        else:
            self.two = None
        self.big = [(Am[k:k + m, k:k + m], c[k:k + m], b[k:k + m]) for k, m in zip(starts, sizes) if m > 2]

    def __call__(self, s: np.ndarray) -> np.ndarray:
        out = np.full(s.shape, self.D, dtype=complex)
        for lo in range(0, s.size, 2048):
            x = s[lo:lo + 2048, None]
            acc = np.zeros(x.shape[0], complex)
            if self.one is not None:
                a, cb = self.one
                acc += np.sum(cb / (x - a), axis=1)
            if self.two is not None:
                tr, det, n1, n0 = self.two
                acc += np.sum((n1 * x + n0) / (x * x - tr * x + det), axis=1)
            for Ab, cb, bb in self.big:
                M = x[:, :, None] * np.eye(Ab.shape[0]) - Ab
                acc += np.linalg.solve(M, np.broadcast_to(bb, (x.shape[0], bb.size))[..., None])[..., 0] @ cb
            out[lo:lo + 2048] += acc
        return out


class _Loop:
    """Exact (LTI) or interpolated (FRD) evaluation of a SISO loop."""

    def __init__(self, L):
        if not isinstance(L, (control.StateSpace, control.TransferFunction, control.FrequencyResponseData)):
            raise FlexlvError(f"loop_margins: L must be a python-control StateSpace, TransferFunction or FRD, got "
                              f"{type(L).__name__}")
        if L.ninputs != 1 or L.noutputs != 1:
            raise FlexlvError(f"loop_margins: L must be SISO, got {L.noutputs} outputs x {L.ninputs} inputs; "
                              "select one loop, e.g. L[0, 0]")
        self.frd = isinstance(L, control.FrequencyResponseData)
        if not self.frd and control.isdtime(L, strict=True):
            raise FlexlvError("loop_margins: L must be continuous-time (dt = 0); convert a discrete loop first")
        self.L = L
        if self.frd:
            w = np.asarray(L.omega, dtype=float)
            H = np.asarray(L.complex).reshape(-1)
            if w.size < 8 or np.any(w <= 0) or not np.all(np.isfinite(H)):
                raise FlexlvError("loop_margins: the FRD needs at least 8 positive frequencies with finite values")
            self.w, self.H = w, H
            self._lw, self._lm = np.log(w), np.log(np.abs(H))
            self._ph = np.unwrap(np.angle(H))
            return
        if isinstance(L, control.TransferFunction):
            num, den = L.num[0][0], L.den[0][0]
            n_num, n_den = len(np.trim_zeros(num, "f")), len(np.trim_zeros(den, "f"))
            if n_num > n_den:
                raise FlexlvError("loop_margins: L is improper (numerator degree above denominator degree)")
        self._fast = _BlockDiagonal(L) if isinstance(L, control.StateSpace) else None
        self.poles = np.asarray(control.poles(L), dtype=complex)
        self.zeros = np.asarray(control.zeros(L), dtype=complex) if self.poles.size else np.array([], complex)
        self.zeros = self.zeros[np.isfinite(self.zeros)]

    def at(self, s) -> np.ndarray:
        """L at complex points s (LTI: exact; FRD: interpolated on the imaginary axis)."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        if self.frd:
            lw = np.log(np.abs(s.imag))
            return np.exp(np.interp(lw, self._lw, self._lm) + 1j * np.interp(lw, self._lw, self._ph))
        if self._fast is not None:
            return self._fast(s)
        return np.asarray(self.L(s), dtype=complex).reshape(-1)

    def jw(self, w) -> np.ndarray:
        w = np.atleast_1d(np.asarray(w, dtype=float))
        if self.frd or self._fast is not None:
            return self.at(1j * w)
        return np.asarray(control.frequency_response(self.L, w).complex, dtype=complex).reshape(-1)


def _roots_scale(lp: _Loop) -> float:
    r = np.concatenate([lp.poles, lp.zeros])
    r = np.abs(r[np.isfinite(r)])
    return float(r.max()) if r.size and r.max() > 0 else 1.0


def _axis_poles(lp: _Loop) -> tuple[int, np.ndarray]:
    """Number of poles at the origin and the distinct positive frequencies of the other imaginary-axis poles."""
    tol = AXIS_TOL * _roots_scale(lp)
    p = lp.poles
    n0 = int(np.sum(np.abs(p) <= tol))
    wa = np.sort(p[(np.abs(p.real) <= tol) & (p.imag > tol)].imag)
    if wa.size:
        wa = wa[np.r_[True, np.diff(wa) > tol]]
    return n0, wa


def _grid(lp: _Loop, n_base: int, n_cluster: int) -> np.ndarray:
    """Log base grid over every pole and zero, clustered at each lightly damped one."""
    r = np.concatenate([lp.poles, lp.zeros])
    r = r[np.isfinite(r) & (np.abs(r) > AXIS_TOL * _roots_scale(lp))]
    wn = np.abs(r)
    lo, hi = (wn.min() / 100, wn.max() * 100) if wn.size else (1e-2, 1e2)
    n = max(n_base, int(200 * np.log10(hi / lo)))
    parts = [np.logspace(np.log10(lo), np.log10(hi), n)]
    zeta = -r.real / np.maximum(wn, 1e-300)
    lin = np.linspace(-10, 10, n_cluster)
    far = np.logspace(1, 2.5, n_cluster // 4)
    for ri, zi in zip(r, zeta):
        if ri.imag <= 0 or abs(zi) >= 0.3:
            continue
        half = max(abs(ri.real), 1e-9 * abs(ri))  # half-power half-width zeta omega_n
        parts.append(ri.imag + half * np.concatenate([lin, far, -far]))
    w = np.unique(np.concatenate(parts))
    return w[w > 0]


def _refine(lp: _Loop, w: np.ndarray, H: np.ndarray, max_deg=10.0, max_dlog=0.25, passes=8, cap=400_000):
    """Insert points where arg L or log abs(L) jumps between neighbours (LTI only)."""
    for _ in range(passes):
        d_ang = np.abs(np.angle(H[1:] / H[:-1]))
        d_mag = np.abs(np.diff(np.log(np.abs(H))))
        big = np.maximum(np.abs(H[1:]), np.abs(H[:-1])) > NEGLIGIBLE_GAIN
        bad = np.flatnonzero(((d_ang > np.radians(max_deg)) | (d_mag > max_dlog)) & big)
        if not bad.size or w.size + 4 * bad.size > cap:
            break
        t = np.linspace(0, 1, 6)[1:-1]
        new = np.exp(np.log(w[bad])[:, None] + t[None, :] * np.log(w[bad + 1] / w[bad])[:, None]).ravel()
        Hn = lp.jw(new)
        w = np.concatenate([w, new])
        H = np.concatenate([H, Hn])
        k = np.argsort(w)
        w, H = w[k], H[k]
    return w, H


def _root(f, a: float, b: float) -> float | None:
    """Root of f in [a, b]; None when f has one sign at the exact ends (a grid sign change at round-off level)."""
    fa, fb = f(a), f(b)
    if fa == 0 or fb == 0:
        return a if fa == 0 else b
    if fa * fb > 0:
        return None
    return float(brentq(f, a, b, xtol=1e-13 * a, rtol=4 * np.finfo(float).eps, maxiter=200))


def _crossovers(lp: _Loop, w, H, axis_w):
    """Refined gain crossovers (abs L = 1) and phase crossovers (L on the negative real axis)."""
    def straddles(a, b):
        return np.any((axis_w > a) & (axis_w < b))

    def logmag(x):
        return float(np.log(np.abs(lp.jw(x)[0])))

    def sin_arg(x):
        v = lp.jw(x)[0]
        return float(v.imag / np.abs(v))

    lm = np.log(np.abs(H))
    sg = np.flatnonzero(np.sign(lm[:-1]) * np.sign(lm[1:]) < 0)
    wc = sorted({x for x in [_root(logmag, w[k], w[k + 1]) for k in sg] + list(w[lm == 0]) if x is not None})
    wc = [float(x) for x in wc]
    im = H.imag / np.abs(H)
    sp = np.flatnonzero((np.sign(im[:-1]) * np.sign(im[1:]) <= 0) & ((H.real[:-1] < 0) | (H.real[1:] < 0))
                        & (np.maximum(np.abs(H[:-1]), np.abs(H[1:])) > NEGLIGIBLE_GAIN))
    wp = []
    for k in sp:
        if straddles(w[k], w[k + 1]):
            continue
        # added after the mutation triage (docs/mutation/loop_margins.md), no-mutate so the mutant names hold:
        # samples on the negative real axis one after another (L real over an interval) are one crossover
        if k > 0 and im[k] == 0 and im[k - 1] == 0 and H.real[k - 1] < 0:  # pragma: no mutate
            continue  # pragma: no mutate
        x = float(w[k]) if im[k] == 0 else _root(sin_arg, w[k], w[k + 1])
        # and L is infinite at an imaginary-axis pole: a root found within round-off of one is not a crossover
        if x is not None and np.any(np.abs(axis_w - x) <= 1e-9 * x):  # pragma: no mutate
            continue  # pragma: no mutate
        if x is not None and lp.jw(x)[0].real < -NEGLIGIBLE_GAIN and (not wp or x > wp[-1] * (1 + 1e-12)):
            wp.append(x)
    return wc, wp


def _min_return_difference(lp: _Loop, w, H):
    r = np.abs(1 + H)
    k = int(np.argmin(r))
    if lp.frd or k in (0, w.size - 1):
        return float(w[k]), float(r[k])
    res = minimize_scalar(lambda lx: float(np.abs(1 + lp.jw(np.exp(lx))[0])), bounds=(np.log(w[k - 1]),
                          np.log(w[k + 1])), method="bounded", options={"xatol": 1e-12})
    return (float(np.exp(res.x)), float(res.fun)) if res.fun < r[k] else (float(w[k]), float(r[k]))


# ------------------------------------------------------------------ Nyquist count
def _winding_lti(lp: _Loop, w, H, n0: int, axis_w: np.ndarray) -> int:
    """Net ccw encirclements of -1 along the Nyquist contour (upper half, doubled by conjugate symmetry).

    The upper half runs from the real axis (s = eps when poles sit at the
    origin, else s = 0) up the imaginary axis with a semicircle to the right
    of every imaginary-axis pole, then along a quarter circle of radius R back
    to the real axis.  Both ends are real, so twice the change of arg(1 + L)
    is the winding of the whole (clockwise) contour: P - Z encirclements.
    """
    scale = _roots_scale(lp)
    roots = np.concatenate([lp.poles, lp.zeros])

    def radius(centre: complex) -> float:
        # small against the nearest other root (a weakly coupled undamped mode has a closed-loop pole close
        # by: 1e-3 of the distance missed one at 3e-4), large against the numerical spread of the axis poles
        d = np.abs(roots - centre)
        other = d[d > AXIS_TOL * scale]
        near = other.min() if other.size else max(abs(centre), 1.0)
        spread = d[d <= AXIS_TOL * scale].max(initial=0.0)
        return float(np.clip(1e3 * spread, 1e-6 * near, 1e-3 * near))

    R = 1e3 * max(scale, w.max())
    arc = np.linspace(0, 1, 33)
    segs = []  # (s(t) for t in [0, 1], initial t, L at those t or None)
    stops = [0.0]
    if n0:
        e0 = radius(0.0)
        segs.append((lambda t: e0 * np.exp(0.5j * np.pi * t), arc, None))
        stops = [e0]
    for wa in axis_w:
        e = radius(1j * wa)
        stops += [wa - e, wa + e]
    stops.append(R)
    for j in range(0, len(stops), 2):
        a, b = stops[j], stops[j + 1]
        inside = (w > a) & (w < b)
        top = w[inside].max() if inside.any() else max(a, b * 1e-6)
        tail = np.geomspace(top, b, 40)[1:-1]
        pts = np.r_[a, w[inside], tail, b]
        f0 = np.r_[lp.at(1j * a), H[inside], lp.at(1j * tail), lp.at(1j * b)]
        tt = np.linspace(0, 1, pts.size)
        segs.append((lambda t, pts=pts, tt=tt: 1j * np.interp(t, tt, pts), tt, f0))
        if j + 2 < len(stops):
            c, e = 0.5 * (stops[j + 1] + stops[j + 2]), 0.5 * (stops[j + 2] - stops[j + 1])
            segs.append((lambda t, c=c, e=e: 1j * c + e * np.exp(1j * np.pi * (t - 0.5)), arc, None))
    segs.append((lambda t: R * np.exp(0.5j * np.pi * (1 - t)), arc, None))
    total = 0.0
    for s_of, t, Lt in segs:
        f = 1 + (lp.at(s_of(t)) if Lt is None else Lt)
        for _ in range(40):
            bad = np.flatnonzero(np.abs(np.angle(f[1:] / f[:-1])) > 0.3)
            if not bad.size:
                break
            tn = 0.5 * (t[bad] + t[bad + 1])
            t = np.concatenate([t, tn])
            f = np.concatenate([f, 1 + lp.at(s_of(tn))])
            k = np.argsort(t)
            t, f = t[k], f[k]
        total += float(np.sum(np.angle(f[1:] / f[:-1])))
    return int(round(total / np.pi))


def _winding_frd(lp: _Loop) -> int:
    """Encirclements from FRD samples, closing the ends on the real axis (see :func:`loop_margins`)."""
    H = lp.H
    f = 1 + H
    ang = np.unwrap(np.angle(f))
    slope = (lp._lm[1] - lp._lm[0]) / (lp._lw[1] - lp._lw[0])
    n_int = max(0, int(round(-slope)))  # integrators at the low end
    start = np.pi * np.round((ang[0] + n_int * np.pi / 2) / np.pi) if abs(H[0]) > 1 else \
        np.pi * np.round(ang[0] / np.pi)
    end = np.pi * np.round(ang[-1] / np.pi)
    return int(round(2 * (end - start) / (2 * np.pi)))


# ------------------------------------------------------------------ the function
def loop_margins(L, omega=None, *, n_base: int = 2000, n_cluster: int = 81,
                 open_loop_unstable_poles: int | None = None) -> StabilityMargins:
    """Every gain and phase crossover, the delay margin, min abs(1+L) and the Nyquist count of a SISO loop.

    Negative-feedback convention: the closed loop is L / (1 + L), critical
    point -1.

    Parameters
    ----------
    L : control.StateSpace, control.TransferFunction or control.FRD
        Continuous-time SISO loop transfer function (dimensionless).
    omega : array_like, optional
        Frequencies (rad/s, > 0).  LTI: replaces the automatic grid (still
        refined where the response jumps, crossings still found exactly).
        FRD: ignored (the FRD's own grid is used).  Default for LTI: a
        log-spaced grid from 1/100 of the smallest to 100 times the largest
        pole/zero magnitude (at least ``n_base`` points, 200 per decade),
        plus ``n_cluster`` points within +-10 half-power half-widths
        (zeta omega_n) and a geometric tail to +-300 of each lightly damped
        (zeta < 0.3) pole and zero of L; then points are inserted wherever
        arg L moves by more than 10 deg or abs(L) by more than 2.2 dB between
        neighbours.
    n_base, n_cluster : int
        Grid sizes (see ``omega``).
    open_loop_unstable_poles : int, optional
        P, the open-loop right-half-plane poles: needed for an FRD (default 0
        there); for LTI it is counted from the poles of L and this must match.

    Returns
    -------
    StabilityMargins

    Raises
    ------
    FlexlvError
        If L is not a continuous-time SISO python-control system, is
        improper, or the frequency data are invalid.

    Notes
    -----
    LTI accuracy: every crossing is the root (``scipy.optimize.brentq``,
    relative tolerance 1e-13) of log abs(L(j omega)) or sin arg L(j omega)
    evaluated exactly at trial frequencies, bracketed on the grid; the
    Nyquist count evaluates L on the whole contour, with semicircles around
    every imaginary-axis pole (radius 1e-6 of the distance to the nearest other
    root, or 1e3 times the numerical spread of the pole when larger),
    refined until arg(1 + L) moves < 0.3 rad per step.  The count is wrong if
    a closed-loop pole lies inside such a semicircle (an undamped mode
    coupled to the loop by less than about 1e-6 of its frequency).  Poles
    nearer the axis than 1e-7 times the largest root magnitude count as on it.

    FRD accuracy is lower: crossings are roots of the linear interpolant of
    log abs(L) and the unwrapped phase in log omega (a lightly damped mode
    between two samples is missed), min abs(1 + L) is a sample, and the
    count closes the ends on the real axis assuming the grid starts below
    all dynamics (integrators read from the low-end slope) and ends where
    abs(L) << 1.

    Examples
    --------
    A conditionally stable loop: an unstable rigid pitch 1/(s^2 - 1) with PD
    and a lag has a low-frequency (negative) and a high-frequency gain margin:

    >>> import control, flexlv
    >>> L = control.tf([4.0, 8.0], [1.0, 0.0, -1.0]) * control.tf([20.0], [1.0, 20.0])
    >>> m = flexlv.autopilot.loop_margins(L)
    >>> [round(g, 2) for _, g in m.gain_margins], m.open_loop_unstable_poles, m.closed_loop_stable
    ([-18.06], 1, True)
    """
    for name, v in (("n_base", n_base), ("n_cluster", n_cluster)):
        if not isinstance(v, (int, np.integer)) or v < 4:
            raise FlexlvError(f"loop_margins: {name} must be an integer >= 4 (grid points), got {v!r}")
    lp = _Loop(L)
    if lp.frd:
        w, H = lp.w, lp.H
        wc, wp = _crossovers(lp, w, H, np.array([]))
        n0, axis_w = 0, np.array([])
        P = 0 if open_loop_unstable_poles is None else int(open_loop_unstable_poles)
        N = _winding_frd(lp)
    else:
        n0, axis_w = _axis_poles(lp)
        tol = AXIS_TOL * _roots_scale(lp)
        P = int(np.sum(lp.poles.real > tol))
        if open_loop_unstable_poles is not None and int(open_loop_unstable_poles) != P:
            raise FlexlvError(f"loop_margins: open_loop_unstable_poles={open_loop_unstable_poles} but L has {P} "
                              "right-half-plane poles; omit the argument for an LTI loop")
        if omega is None:
            w = _grid(lp, n_base, n_cluster)
        else:
            w = np.unique(np.asarray(omega, dtype=float).ravel())
            if w.size < 2 or not np.all(np.isfinite(w)) or w[0] <= 0:
                raise FlexlvError("loop_margins: omega must hold at least 2 finite positive frequencies (rad/s)")
        if axis_w.size:  # L is infinite on an undamped pole: keep the samples off it
            near = np.min(np.abs(w[:, None] - axis_w[None, :]), axis=1) < 1e-9 * w
            w = w[~near]
        H = lp.jw(w)
        if not np.all(np.isfinite(H)):
            raise FlexlvError("loop_margins: L(j omega) is not finite on the grid (a pole on the imaginary axis "
                              "at a grid frequency); give omega avoiding it")
        w, H = _refine(lp, w, H)
        wc, wp = _crossovers(lp, w, H, axis_w)
        if not n0:  # L(0) finite: on the negative real axis it is a phase crossover at omega = 0
            L0 = lp.at(0.0)[0]
            if L0.real < 0 and abs(L0.imag) <= 1e-12 * abs(L0):
                # the grid's first sample still on the axis is the same crossover (added after the mutation
                # triage, no-mutate so the mutant names hold)
                if wp and wp[0] == w[0] and H[0].imag == 0:  # pragma: no mutate
                    wp = wp[1:]  # pragma: no mutate
                wp = [0.0] + wp
        N = _winding_lti(lp, w, H, n0, axis_w)
    Hc = lp.jw(np.array(wc)) if wc else np.array([])
    pm = [float((np.degrees(np.angle(h)) + 180.0 + 180.0) % 360.0 - 180.0) for h in Hc]
    pm = [180.0 if p == -180.0 else p for p in pm]
    lag = [np.radians((np.degrees(np.angle(h)) + 180.0) % 360.0) for h in Hc]
    dm = float(min(g / x for g, x in zip(lag, wc))) if wc else float("inf")
    gm = [(float(x), float(-20 * np.log10(np.abs(lp.at(1j * x)[0])))) for x in wp]
    rd = _min_return_difference(lp, w, H)
    stable = bool(N == P and rd[1] > 1e-12)
    out = StabilityMargins(tuple(gm), tuple((float(x), p) for x, p in zip(wc, pm)), dm, rd, int(N), P, stable)
    object.__setattr__(out, "_frf", (w, H))
    return out
