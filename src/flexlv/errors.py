"""Exceptions raised by flexlv for bad input.

Every error raised on a user's input is a :class:`FlexlvError`, a subclass of
:class:`ValueError`, whose message names the offending field (and the file,
when the input came from one) and says what to change.  The command line
turns these into a one-line message and exit status 2.
"""

from __future__ import annotations

__all__ = ["FlexlvError", "VehicleError"]


class FlexlvError(ValueError):
    """Bad input to flexlv: the message says which field and what to change."""


class VehicleError(FlexlvError):
    """An invalid vehicle description (field, file and fix in the message)."""
