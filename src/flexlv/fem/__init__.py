"""Planar beam finite elements: element matrices, part models, assembly."""

from .assembly import PartsFE, fem_model
from .component import QUANTITIES, BeamComponent
from .element import COMPONENTS, frame_element

__all__ = ["frame_element", "COMPONENTS", "BeamComponent", "QUANTITIES", "PartsFE", "fem_model"]
