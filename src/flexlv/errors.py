"""Exceptions raised by flexlv for bad input.

Every error raised on a user's input is a :class:`FlexlvError`, a subclass of
:class:`ValueError`, whose message names the offending field (and the file,
when the input came from one) and says what to change.  The command line
turns these into a one-line message and exit status 2.
"""

from __future__ import annotations

__all__ = ["FlexlvError", "VehicleError", "check_time_grid", "check_finite", "check_positive", "check_range",
           "check_int_range", "check_choice", "check_nonempty", "check_sample_count"]


class FlexlvError(ValueError):
    """Bad input to flexlv: the message says which field and what to change."""


class VehicleError(FlexlvError):
    """An invalid vehicle description (field, file and fix in the message)."""


def check_time_grid(t, name: str = "t"):
    """A 1-D, finite, strictly increasing time grid (s) as a float array, or a FlexlvError naming the sample."""
    import numpy as np

    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise FlexlvError(f"time grid {name} must be a 1-D array of at least two times (s)")
    if not np.all(np.isfinite(t)):
        raise FlexlvError(f"time grid {name} contains non-finite values")
    d = np.diff(t)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0])
        raise FlexlvError(f"time grid must be strictly increasing: {name}[{k + 1}] = {t[k + 1]:g} s "
                          f"follows {t[k]:g} s")
    return t


# Small checks for scalar options and arguments (the CLI names the option, e.g. "--dt").
def check_finite(value, name: str) -> float:
    """``value`` as a finite float, or a FlexlvError naming ``name``."""
    import math

    try:
        x = float(value)
    except (TypeError, ValueError):
        raise FlexlvError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise FlexlvError(f"{name} must be a finite number, got {value!r}")
    return x


def check_positive(value, name: str, unit: str = "", allow_zero: bool = False) -> float:
    """A finite value > 0 (or >= 0 with ``allow_zero``); ``unit`` is only for the message."""
    x = check_finite(value, name)
    if x < 0 or (x == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise FlexlvError(f"{name} must be {bound}{' ' + unit if unit else ''}, got {x:g}")
    return x


def check_range(value, name: str, lo: float, hi: float, unit: str = "", hi_open: bool = False) -> float:
    """A finite value in ``[lo, hi]`` (``[lo, hi)`` with ``hi_open``)."""
    x = check_finite(value, name)
    if x < lo or x > hi or (hi_open and x == hi):
        u = f" {unit}" if unit else ""
        raise FlexlvError(f"{name} must be in [{lo:g}, {hi:g}{')' if hi_open else ']'}{u}, got {x:g}")
    return x


def check_int_range(value, name: str, lo: int = 1, hi: int | None = None, what: str = "") -> int:
    """An integer in ``[lo, hi]``; ``what`` says what the limit ``hi`` is (e.g. "the model's DoFs")."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise FlexlvError(f"{name} must be an integer, got {value!r}")
    if value < lo:
        raise FlexlvError(f"{name} must be an integer >= {lo}, got {value}")
    if hi is not None and value > hi:
        raise FlexlvError(f"{name} must be at most {hi}{' (' + what + ')' if what else ''}, got {value}")
    return value


def check_choice(value, name: str, choices) -> str:
    """One of ``choices`` (the message lists them)."""
    if value not in choices:
        raise FlexlvError(f"{name}: unknown value {value!r}; use one of {', '.join(map(str, choices))}")
    return value


def check_nonempty(value: str, name: str, hint: str = "") -> str:
    """A string that is not empty or blank."""
    if not isinstance(value, str) or not value.strip():
        raise FlexlvError(f"{name} is empty{'; ' + hint if hint else ''}")
    return value


def check_sample_count(n_samples: int, name: str, limit: int, fix: str) -> int:
    """At most ``limit`` samples of a grid, or a FlexlvError with the size and ``fix`` (what to change)."""
    if n_samples > limit:
        raise FlexlvError(f"{name} would need {n_samples:,} samples, more than the limit of {limit:,}; {fix}")
    return n_samples
