"""Studies: each a function returning a typed result with ``to_json()`` (and figures where it has some)."""

from .attitude import AttitudeStudy, RobustnessCase, attitude_study, robustness_sweep

__all__ = ["AttitudeStudy", "RobustnessCase", "attitude_study", "robustness_sweep"]
