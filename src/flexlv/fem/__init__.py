"""Planar beam finite elements: element matrices, part models, assembly (``docs/design.md``)."""

from .assembly import PartsFE, fem_model
from .component import QUANTITIES, BeamComponent
from .element import (COMPONENTS, frame_element, line_mass_matrices, point_mass_matrix, rigid_body_shapes,
                      shape_functions)

__all__ = ["frame_element", "shape_functions", "rigid_body_shapes", "line_mass_matrices", "point_mass_matrix",
           "COMPONENTS", "BeamComponent", "QUANTITIES", "PartsFE", "fem_model"]
