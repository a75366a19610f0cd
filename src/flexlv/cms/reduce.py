"""Entry point of the component mode synthesis methods."""

from __future__ import annotations

from typing import Mapping

from ..errors import FlexlvError
from ..fem.assembly import PartsFE, fem_model
from ..limits import check_mesh
from ..threads import blas_threads
from ..vehicle import Vehicle
from .common import resolve_retained
from .registry import get_method, model_names

__all__ = ["reduce", "build_model"]


def reduce(vehicle: Vehicle, method: str = "double-compatible",
           keep: int | Mapping[str, int] | None = None,
           cutoff_hz: float | Mapping[str, float] | None = None):
    """Reduce a vehicle's FE model by component mode synthesis.

    Parameters
    ----------
    vehicle : Vehicle
    method : {"fem", "free-interface", "fixed-interface", "double-compatible"}
        ``"fem"`` returns the assembled FE model (as :func:`build_model`).
    keep : int or dict, optional
        Modes kept per part: one count for every part, or ``{part: count}``
        (parts not named keep their file default).  Default: each part's
        ``retained_modes`` from the vehicle file (the paper: core 56,
        boosters 10), else one third of its DoFs.  For the fixed-interface
        method the count is of fixed-interface normal modes.
    cutoff_hz : float or dict, optional
        Instead of counts: keep every component mode up to this frequency (Hz).

    Returns
    -------
    ReducedModel (StructuralModel for ``"fem"``)
        Sizes for the paper's defaults: double-compatible 76 (the retained
        modes), free-interface 68 (76 minus 8 interface constraints),
        fixed-interface 80 (76 fixed-interface modes plus 4 interface DoFs).

    Examples
    --------
    >>> import flexlv
    >>> dc = flexlv.reduce(flexlv.paper_vehicle(), "double-compatible")
    >>> dc.n_dofs, dc.retained_modes
    (76, {'booster1': 10, 'core': 56, 'booster3': 10})
    """
    if not isinstance(method, str):
        raise FlexlvError(f"method must be a name, one of {', '.join(model_names())}; got {method!r}")
    synthesis = get_method(method) if method != "fem" else None
    if not isinstance(vehicle, Vehicle):
        raise FlexlvError(f"reduce() takes a Vehicle, got {type(vehicle).__name__}")
    if method == "fem":
        return build_model(vehicle, "fem", keep=keep, cutoff_hz=cutoff_hz)
    check_mesh(vehicle)
    parts = PartsFE(vehicle)
    retained = resolve_retained(parts, keep, cutoff_hz)
    with blas_threads():
        return synthesis.reduce(parts, retained)


def build_model(vehicle: Vehicle, method: str, keep=None, cutoff_hz=None):
    """Build the FE model (``method="fem"``) or a reduced model: one call for every model name.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle to model.
    method : str
        ``"fem"`` or a registered synthesis method
        (:func:`~flexlv.cms.registry.model_names`).
    keep : int or dict, optional
        Retained modes, as in :func:`reduce` (not for ``"fem"``).
    cutoff_hz : float or dict, optional
        Retained-mode cut-off (Hz), as in :func:`reduce` (not for ``"fem"``).

    Returns
    -------
    StructuralModel
        The assembled FE model, or a :class:`ReducedModel`.

    Raises
    ------
    FlexlvError
        If the method is unknown, ``keep`` or ``cutoff_hz`` is given for
        ``"fem"``, the vehicle is not a :class:`Vehicle`, the mesh is refused
        by :func:`~flexlv.limits.check_mesh`, or as :func:`reduce`.

    Examples
    --------
    >>> import flexlv
    >>> build_model(flexlv.paper_vehicle(), "fem").n_dofs   # 264 part DoFs less 8 joined ones
    256
    """
    if method == "fem":
        if keep is not None or cutoff_hz is not None:
            raise FlexlvError("retained modes (keep / cutoff_hz) apply to the reduction methods, not to fem")
        if not isinstance(vehicle, Vehicle):
            raise FlexlvError(f"build_model() takes a Vehicle, got {type(vehicle).__name__}")
        check_mesh(vehicle)
        return fem_model(vehicle)
    if method not in model_names():
        raise FlexlvError(f"unknown method {method!r}; use one of {', '.join(model_names())}")
    return reduce(vehicle, method, keep=keep, cutoff_hz=cutoff_hz)
