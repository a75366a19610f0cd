"""Component mode synthesis: one module per method, one shared result type."""

from .common import METHODS, ReducedModel
from .double_compatible import double_compatible
from .fixed_interface import fixed_interface
from .free_interface import free_interface
from .reduce import ALL_METHODS, build_model, reduce

__all__ = ["reduce", "build_model", "ReducedModel", "METHODS", "ALL_METHODS",
           "double_compatible", "free_interface", "fixed_interface"]
