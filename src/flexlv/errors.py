"""Exceptions raised by flexlv for bad input.

Every error raised on a user's input is a :class:`FlexlvError`, a subclass of
:class:`ValueError`, whose message names the offending field (and the file,
when the input came from one) and says what to change.  The command line
turns these into a one-line message and exit status 2.
"""

from __future__ import annotations

__all__ = ["FlexlvError", "VehicleError", "check_time_grid"]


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
