"""wingslevel: fixed-wing UAV flight control for aerial imaging.

A fast 6-DOF Rust core (RK4, quaternion attitude, wind and gusts), trim, linear models and
gain synthesis, the aileron-only (AOTC) and rudder-augmented (RATC) lateral autopilots of
Fisher & Sharma, image-error analysis, and the Python tools around them.

Units are SI (m, s, kg, rad) everywhere; degrees appear only in printed tables and plots.
"""

from __future__ import annotations

from wingslevel._core import (
    Aircraft,
    Dynamics,
    LinearModel,
    Trim,
    __version__,
    linear_model,
    ratc_gains,
    roll_gains,
    trim,
)
from wingslevel.errors import (
    LogFormatError,
    ParameterError,
    SimulationDiverged,
    StateError,
    SynthesisError,
    WingslevelError,
)

__all__ = [
    "Aircraft",
    "Dynamics",
    "LinearModel",
    "LogFormatError",
    "ParameterError",
    "SimulationDiverged",
    "StateError",
    "SynthesisError",
    "Trim",
    "WingslevelError",
    "__version__",
    "linear_model",
    "ratc_gains",
    "roll_gains",
    "trim",
]
