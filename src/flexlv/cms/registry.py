"""The registry of synthesis methods: every stage that lists methods reads it.

:func:`flexlv.reduce`, the command line's method choices, the convergence
study's caps, the figures' styles, the report and the test parametrisation
all ask the registry, so a new method is one file and one :func:`register`.

Examples
--------
>>> from flexlv.cms import registry
>>> registry.method_names()
('free-interface', 'fixed-interface', 'double-compatible')
>>> registry.model_names()[0]
'fem'
"""

from __future__ import annotations

from contextlib import contextmanager

from ..errors import FlexlvError
from .base import SynthesisMethod

__all__ = ["register", "unregister", "registered", "get_method", "method_names", "model_names"]

_METHODS: dict[str, SynthesisMethod] = {}


def register(method: SynthesisMethod) -> SynthesisMethod:
    """Make a synthesis method available by its name.

    Parameters
    ----------
    method : SynthesisMethod
        An instance; its ``name`` must be new and not ``"fem"``.

    Returns
    -------
    SynthesisMethod
        The same instance.
    """
    if not isinstance(method, SynthesisMethod):
        raise FlexlvError(f"register() takes a SynthesisMethod instance, got {type(method).__name__}")
    name = getattr(method, "name", None)
    if not isinstance(name, str) or not name or name == "fem" or "," in name:
        raise FlexlvError(f"a synthesis method needs a non-empty name other than 'fem' (no commas), got {name!r}")
    if name in _METHODS:
        raise FlexlvError(f"a synthesis method named {name!r} is already registered")
    _METHODS[name] = method
    return method


def unregister(name: str) -> None:
    """Remove a registered method.

    Parameters
    ----------
    name : str
    """
    get_method(name)
    del _METHODS[name]


@contextmanager
def registered(method: SynthesisMethod):
    """Register ``method`` for the duration of a ``with`` block (tests, experiments).

    Parameters
    ----------
    method : SynthesisMethod
    """
    register(method)
    try:
        yield method
    finally:
        _METHODS.pop(method.name, None)


def get_method(name: str) -> SynthesisMethod:
    """The registered method called ``name``.

    Parameters
    ----------
    name : str

    Returns
    -------
    SynthesisMethod
    """
    try:
        return _METHODS[name]
    except KeyError:
        raise FlexlvError(f"unknown reduction method {name!r}; use one of {', '.join(model_names())}") from None


def method_names() -> tuple[str, ...]:
    """Names of the registered synthesis methods, in registration order."""
    return tuple(_METHODS)


def model_names() -> tuple[str, ...]:
    """Every model name: ``"fem"`` (the assembled FE model), then the synthesis methods."""
    return ("fem",) + method_names()
