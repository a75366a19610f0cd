"""flexlv: dynamic modelling and control of a flexible strap-on launch vehicle.

Data flows one way: vehicle description -> FE model -> reduced model ->
plant -> responses -> figures and reports.
"""

from .errors import FlexlvError, VehicleError
from .vehicle import PAPER_VEHICLE_FILE, Engine, Joint, Part, PitchProgram, Station, Vehicle, paper_vehicle
from .fem import fem_model
from .model import ModalBasis, StructuralModel

__version__ = "0.1.0"

__all__ = [
    "FlexlvError", "VehicleError",
    "Vehicle", "Part", "Joint", "Engine", "Station", "PitchProgram", "paper_vehicle", "PAPER_VEHICLE_FILE",
    "fem_model", "StructuralModel", "ModalBasis",
]
