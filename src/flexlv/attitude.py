"""Closed-loop attitude control (one import for the whole topic).

The pieces live in :mod:`flexlv.pitch_plant` (the plant), :mod:`flexlv.autopilot`
(actuator, filters, design, margins, closed loop) and
:mod:`flexlv.studies.attitude` (the study and its robustness sweep); this
module gathers their public names.

Examples
--------
>>> import flexlv
>>> from flexlv.attitude import pitch_plant, design_autopilot, margins
>>> dc = flexlv.reduce(flexlv.paper_vehicle(), "double-compatible")
>>> p = pitch_plant(dc, sensor_z=15.0)
>>> report = margins(p, design_autopilot(p))
>>> report.closed_loop_stable
True
"""

from .autopilot import *  # noqa: F401,F403
from .autopilot import __all__ as _autopilot_all
from .pitch_plant import DEFAULT_SENSOR_Z, PitchPlant, pitch_plant
from .studies.attitude import AttitudeStudy, RobustnessCase, attitude_study, robustness_sweep

__all__ = list(_autopilot_all) + ["PitchPlant", "pitch_plant", "DEFAULT_SENSOR_Z", "AttitudeStudy",
                                  "RobustnessCase", "attitude_study", "robustness_sweep"]
