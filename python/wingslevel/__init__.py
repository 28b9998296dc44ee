"""wingslevel: fixed-wing UAV flight control for aerial imaging.

A fast 6-DOF Rust core (RK4, quaternion attitude, wind and gusts), trim, linear models and
gain synthesis, the aileron-only (AOTC) and rudder-augmented (RATC) lateral autopilots of
Fisher & Sharma, image-error analysis, and the Python tools around them.

Units are SI (m, s, kg, rad) everywhere; degrees appear only in printed tables and plots.
Units, keyword names, sign conventions and segment kinds are stated once in
:mod:`wingslevel.conventions`.
"""

from __future__ import annotations

from wingslevel import autopilots, conventions, design, dispatch, envs, plans, profiles
from wingslevel._core import (
    Actuators,
    Aircraft,
    AutopilotSpec,
    Dynamics,
    LinearModel,
    Plan,
    Sensors,
    Trim,
    Wind,
    __version__,
    linear_model,
    ratc_gains,
    roll_gains,
    synthesize,
    trim,
)
from wingslevel.autopilot_params import export_params
from wingslevel.calibration import calibrate
from wingslevel.dispatch import isa, isa_levels, set_isa
from wingslevel.errors import (
    ArgumentError,
    ConcurrentUseError,
    LogDamageWarning,
    LogFormatError,
    MissionFormatError,
    ParameterError,
    SimulationDiverged,
    StateError,
    SynthesisError,
    WingslevelError,
    WingslevelMemoryError,
    WingslevelTypeError,
    WingslevelWarning,
)
from wingslevel.sim import FlightResult, Simulator, run_batch
from wingslevel.sweeps import sweep
from wingslevel.tuning import tune

__all__ = [
    "Actuators",
    "Aircraft",
    "ArgumentError",
    "AutopilotSpec",
    "ConcurrentUseError",
    "Dynamics",
    "FlightResult",
    "LinearModel",
    "LogDamageWarning",
    "LogFormatError",
    "MissionFormatError",
    "ParameterError",
    "Plan",
    "Sensors",
    "SimulationDiverged",
    "Simulator",
    "StateError",
    "SynthesisError",
    "Trim",
    "Wind",
    "WingslevelError",
    "WingslevelMemoryError",
    "WingslevelTypeError",
    "WingslevelWarning",
    "__version__",
    "autopilots",
    "calibrate",
    "conventions",
    "design",
    "dispatch",
    "envs",
    "export_params",
    "isa",
    "isa_levels",
    "linear_model",
    "missions",
    "plans",
    "profiles",
    "ratc_gains",
    "roll_gains",
    "run_batch",
    "serve",
    "set_isa",
    "sweep",
    "sweeps",
    "synthesize",
    "trim",
    "tune",
]


def __getattr__(name: str) -> object:
    # wingslevel.missions (pandas, shapely, pymap3d) is imported on first use
    if name == "missions":
        import importlib

        return importlib.import_module("wingslevel.missions")
    # wingslevel.serve (pymavlink) likewise
    if name == "serve":
        import importlib

        return importlib.import_module("wingslevel.serve")
    raise AttributeError(f"module 'wingslevel' has no attribute {name!r}")
