"""Component mode synthesis: one base class (:mod:`.base`), one file per method, a registry.

The built-in methods are registered here, in the order tables and figures list them.  A new method is
one file with a :class:`~flexlv.cms.base.SynthesisMethod` subclass and one
``flexlv.cms.registry.register(MyMethod())``.
"""

from . import registry
from .base import Recovery, SynthesisMethod
from .common import ReducedModel
from .double_compatible import DoubleCompatible
from .fixed_interface import FixedInterface
from .free_interface import FreeInterface
from .reduce import build_model, reduce
from .registry import get_method, method_names, model_names, register

for _method in (FreeInterface(), FixedInterface(), DoubleCompatible()):
    register(_method)

__all__ = ["reduce", "build_model", "ReducedModel", "SynthesisMethod", "Recovery", "registry", "register",
           "get_method", "method_names", "model_names", "FreeInterface", "FixedInterface", "DoubleCompatible"]
