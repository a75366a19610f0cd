"""flexlv: dynamic modelling and control of a flexible strap-on launch vehicle.

Data flows one way: vehicle description -> FE model -> reduced model ->
plant -> responses -> figures and reports.

Examples
--------
>>> import flexlv
>>> vehicle = flexlv.paper_vehicle()
>>> fem = flexlv.fem_model(vehicle)                      # 256 DoFs
>>> dc = flexlv.reduce(vehicle, "double-compatible")     # 76 DoFs
>>> sys = flexlv.plant(dc, inputs=["delta"], outputs=["w_nose"], damping=0.01, rigid_body=False)
"""

from .errors import FlexlvError, VehicleError
from .vehicle import PAPER_VEHICLE_FILE, Engine, Joint, Part, PitchProgram, Station, Vehicle, paper_vehicle
from .fem import fem_model
from .model import ModalBasis, StructuralModel
from .cms import ReducedModel, build_model, reduce
from .plant import Rayleigh, modal_plant, plant
from .trajectory import Ascent, ascent
from .response import flight_response
from .modal_response import modal_forced_response, modal_frequency_response

__version__ = "0.1.0"

__all__ = [
    "FlexlvError", "VehicleError",
    "Vehicle", "Part", "Joint", "Engine", "Station", "PitchProgram", "paper_vehicle", "PAPER_VEHICLE_FILE",
    "fem_model", "StructuralModel", "ModalBasis",
    "reduce", "build_model", "ReducedModel",
    "plant", "modal_plant", "Rayleigh",
    "ascent", "Ascent", "flight_response",
    "modal_forced_response", "modal_frequency_response",
]
