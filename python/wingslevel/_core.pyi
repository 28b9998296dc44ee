"""Type stubs of the native module ``wingslevel._core`` (hand-written, checked by stubtest)."""

from collections.abc import Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "G_DEFAULT",
    "KIND_NAMES",
    "Actuators",
    "Aircraft",
    "AutopilotSpec",
    "Dynamics",
    "LinearModel",
    "Plan",
    "Sensors",
    "Simulator",
    "SurveyEnvBatch",
    "SurveyEnvCore",
    "Trim",
    "Wind",
    "__version__",
    "_plan_from_legs",
    "autopilot_spec",
    "flight_table",
    "flight_table_columns",
    "flight_table_tag",
    "footprint",
    "image_error",
    "isa_active",
    "isa_env_problem",
    "isa_levels",
    "linear_model",
    "min_turn_radius",
    "moment_compensation",
    "motor_power",
    "plan_circle",
    "plan_dubins",
    "plan_figure_eight",
    "plan_legs",
    "plan_rectangle",
    "plan_waypoints",
    "ratc_gains",
    "roll_gains",
    "run_batch",
    "run_batch_stacked",
    "set_isa",
    "survey_spec",
    "synthesize",
    "trim",
]

__version__: str
G_DEFAULT: float
KIND_NAMES: list[str]

_F = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike

@final
class Aircraft:
    @staticmethod
    def preset(name: str) -> Aircraft: ...
    @staticmethod
    def presets() -> list[str]: ...
    @staticmethod
    def from_toml(text: str) -> Aircraft: ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    def __getitem__(self, key: str, /) -> Any: ...
    def __getattr__(self, name: str) -> Any: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Dynamics:
    def __new__(cls, aircraft: Aircraft, dt: float = 0.01) -> Dynamics: ...
    @property
    def dt(self) -> float: ...
    @property
    def aircraft(self) -> Aircraft: ...
    def forces_moments(
        self, state: _ArrayLike, inputs: _ArrayLike, wind_ned: _ArrayLike | None = None
    ) -> _F: ...
    def derivatives(
        self, state: _ArrayLike, inputs: _ArrayLike, wind_ned: _ArrayLike | None = None
    ) -> _F: ...
    def air_data(
        self, state: _ArrayLike, wind_ned: _ArrayLike | None = None
    ) -> tuple[float, float, float]: ...
    def step(
        self, state: _ArrayLike, inputs: _ArrayLike, wind_ned: _ArrayLike | None = None
    ) -> _F: ...
    def step_batch(
        self,
        states: _ArrayLike,
        inputs: _ArrayLike,
        wind_ned: _ArrayLike | None = None,
        *,
        inplace: bool = False,
    ) -> _F: ...

@final
class Trim:
    @property
    def state(self) -> _F: ...
    @property
    def inputs(self) -> _F: ...
    @property
    def va(self) -> float: ...
    @property
    def gamma(self) -> float: ...
    @property
    def radius(self) -> float: ...
    @property
    def alpha(self) -> float: ...
    @property
    def beta(self) -> float: ...
    @property
    def phi(self) -> float: ...
    @property
    def theta(self) -> float: ...
    @property
    def residual(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def limit_violations(self) -> list[str]: ...

def trim(
    aircraft: Aircraft, va: float, gamma: float = 0.0, radius: float = ..., strict: bool = True
) -> Trim: ...

@final
class LinearModel:
    @property
    def va(self) -> float: ...
    @property
    def a_phi1(self) -> float: ...
    @property
    def a_phi2(self) -> float: ...
    @property
    def a_beta1(self) -> float: ...
    @property
    def a_beta2(self) -> float: ...
    @property
    def a_psi1(self) -> float: ...
    @property
    def a_psi2(self) -> float: ...
    @property
    def a_theta1(self) -> float: ...
    @property
    def a_theta2(self) -> float: ...
    @property
    def a_theta3(self) -> float: ...
    @property
    def a_v1(self) -> float: ...
    @property
    def a_v2(self) -> float: ...
    @property
    def a_v3(self) -> float: ...
    @property
    def dthrust_ddelta_t(self) -> float: ...
    @property
    def dthrust_dva(self) -> float: ...
    def lateral_ss(self) -> tuple[_F, _F]: ...
    def longitudinal_ss(self) -> tuple[_F, _F]: ...
    def lateral_eigenvalues(self) -> npt.NDArray[np.complex128]: ...
    def longitudinal_eigenvalues(self) -> npt.NDArray[np.complex128]: ...
    @staticmethod
    def names() -> tuple[list[str], list[str], list[str], list[str]]: ...

def linear_model(aircraft: Aircraft, trim: Trim) -> LinearModel: ...
def ratc_gains(
    a_psi1: float, a_psi2: float, omega_n: float, zeta: float
) -> tuple[float, float]: ...
def roll_gains(
    a_phi1: float, a_phi2: float, omega_n: float, zeta: float
) -> tuple[float, float]: ...

@final
class Plan:
    @property
    def label(self) -> str: ...
    @property
    def altitude_m(self) -> float: ...
    @property
    def airspeed_mps(self) -> float: ...
    def segments(self) -> list[dict[str, Any]]: ...
    def start(self) -> tuple[float, float, float]: ...

def plan_figure_eight(
    side_m: float = 500.0,
    fillet_radius_m: float = 120.0,
    center: tuple[float, float] = ...,
    altitude_m: float = 150.0,
    airspeed_mps: float = 25.0,
    repeat: bool = False,
) -> Plan: ...
def plan_circle(
    radius_m: float = 300.0,
    center: tuple[float, float] = ...,
    clockwise: bool = True,
    turns: float | None = ...,
    altitude_m: float = 150.0,
    airspeed_mps: float = 25.0,
) -> Plan: ...
def plan_rectangle(
    length_m: float = 800.0,
    width_m: float = 400.0,
    heading_rad: float = 0.0,
    clockwise: bool = True,
    fillet_radius_m: float = 120.0,
    center: tuple[float, float] = ...,
    altitude_m: float = 150.0,
    airspeed_mps: float = 25.0,
    repeat: bool = False,
) -> Plan: ...
def plan_waypoints(
    points: list[tuple[float, float]],
    fillet_radius_m: float | None = None,
    altitude_m: float = 150.0,
    airspeed_mps: float = 25.0,
    repeat: bool = False,
) -> Plan: ...
def plan_dubins(
    poses: list[tuple[float, float, float]],
    radius_m: float = 120.0,
    altitude_m: float = 150.0,
    airspeed_mps: float = 25.0,
) -> Plan: ...
def _plan_from_legs(
    legs: list[dict[str, Any]],
    fillet_radius_m: float = 120.0,
    min_turn_radius_m: float = 90.0,
) -> Plan:
    """The plan of :func:`plan_legs` without its notes (rebuilds unpickled legs plans)."""

def plan_legs(
    legs: list[dict[str, Any]],
    fillet_radius_m: float = 120.0,
    min_turn_radius_m: float = 90.0,
) -> tuple[Plan, list[str]]:
    """A plan from legs (``kind`` "line" with ``start``/``end`` or "orbit" with ``center``,
    ``radius_m``, ``clockwise``, ``turns``; all with ``altitude_m``, ``airspeed_mps``,
    ``seq``, ``imaging``), joined by feasible transitions; returns ``(plan, notes)``."""
    ...

@final
class Wind:
    def __new__(
        cls,
        steady_ned: tuple[float, float, float] = ...,
        gusts: str = "none",
        seed: int = 0,
        agl_m: float = 150.0,
    ) -> Wind: ...
    @staticmethod
    def dryden(
        steady_ned: tuple[float, float, float],
        lengths_m: tuple[float, float, float],
        sigmas_mps: tuple[float, float, float],
        seed: int = 0,
    ) -> Wind: ...
    @property
    def steady_ned(self) -> tuple[float, float, float]: ...
    @property
    def gusts(self) -> str: ...
    @property
    def seed(self) -> int: ...

@final
class Actuators:
    def __new__(
        cls,
        tau_s: float = 0.0,
        rate_limit_deg_s: float | None = None,
        delay_s: float = 0.0,
        limit_deg: float | None = None,
    ) -> Actuators: ...

@final
class Sensors:
    def __new__(
        cls,
        preset: str = "vn200",
        *,
        gyro_noise_density: float | None = None,
        gyro_bias_sigma: float | None = None,
        gyro_bias_walk: float | None = None,
        accel_noise_density: float | None = None,
        accel_bias_sigma: float | None = None,
        accel_bias_walk: float | None = None,
        baro_sigma_m: float | None = None,
        pitot_sigma_pa: float | None = None,
        mag_noise_density: float | None = None,
        mag_bias_sigma: float | None = None,
        gps_rate_hz: float | None = None,
        gps_latency_s: float | None = None,
        gps_white_ne_m: float | None = None,
        gps_drift_ne_m: float | None = None,
        gps_drift_tau_s: float | None = None,
        gps_vel_ne_mps: float | None = None,
        estimator: str | None = None,
    ) -> Sensors: ...
    @property
    def preset(self) -> str: ...
    @property
    def estimator(self) -> str: ...

@final
class AutopilotSpec:
    @property
    def name(self) -> str: ...
    @property
    def kappa(self) -> float: ...
    @property
    def slewing(self) -> bool: ...
    def gains(self, aircraft: Aircraft, va: float = 25.0) -> dict[str, float]: ...

def autopilot_spec(
    kappa: float,
    roll_wn: float | None = None,
    roll_zeta: float | None = None,
    course_zeta: float | None = None,
    w_chi: float | None = None,
    heading_wn: float | None = None,
    heading_zeta: float | None = None,
    phi_max_rad: float | None = None,
    aotc_rudder: str = "yaw_damper",
    slew_rate: float | None = None,
    slew_tau: float = 0.0,
    roll_ki: float = 0.0,
    course_compensation: bool = False,
    moment_compensation: bool = False,
    gains: dict[str, float] | None = None,
    name: str | None = None,
) -> AutopilotSpec: ...
def survey_spec(
    base: AutopilotSpec,
    ramp_s: float,
    heading_error_off: float,
    heading_error_on: float,
    sideslip_off: float,
    sideslip_on: float,
    rudder_sat_fraction: float,
    rudder_sat_s: float,
    engage_s: float,
    max_handbacks: int,
    name: str | None = None,
) -> AutopilotSpec: ...
def motor_power(
    aircraft: Aircraft, va: list[float], delta_t: list[float]
) -> list[float] | None: ...

@final
class Simulator:
    def __new__(
        cls,
        aircraft: Aircraft,
        autopilot: AutopilotSpec,
        plan: Plan,
        wind: Wind | None = None,
        dt: float = 0.01,
        chi_inf: float | None = None,
        k_path: float | None = None,
        k_orbit: float | None = None,
        seed: int | None = None,
        sensors: str | Sensors | None = None,
        actuators: Actuators | None = None,
    ) -> Simulator: ...
    def reset(self, seed: int | None = None, state: list[float] | None = None) -> None: ...
    def run(
        self, duration: float, until_plan_end: bool = True, record_every: int = 1
    ) -> dict[str, Any]: ...
    @property
    def time(self) -> float: ...
    @property
    def state(self) -> _F: ...
    @property
    def dt(self) -> float: ...
    @property
    def finished(self) -> bool: ...
    @property
    def autopilot_name(self) -> str: ...
    @property
    def plan_label(self) -> str: ...
    @property
    def aircraft_name(self) -> str: ...
    def gains(self) -> dict[str, float]: ...
    def run_steps(
        self,
        steps: int,
        until_plan_end: bool = False,
        record_every: int = 1,
        hold_inputs: tuple[float, float, float, float] | None = None,
    ) -> dict[str, Any]: ...
    def set_autopilot(
        self, autopilot: AutopilotSpec, va: float | None = None, carry_states: bool = True
    ) -> None: ...
    def set_gains(self, gains: dict[str, float]) -> None: ...
    def set_wind(self, wind: Wind) -> None: ...
    def set_plan(self, plan: Plan) -> None: ...
    @property
    def active_segment(self) -> int: ...
    def events(self) -> list[dict[str, Any]]: ...

def run_batch(
    simulators: list[Simulator], duration: float, until_plan_end: bool = True, record_every: int = 1
) -> list[dict[str, Any]]: ...
def run_batch_stacked(
    simulators: list[Simulator], duration: float, until_plan_end: bool = True, record_every: int = 1
) -> dict[str, Any] | list[dict[str, Any]]: ...
def synthesize(
    aircraft: Aircraft, va: float = 25.0, autopilot: AutopilotSpec | None = None
) -> dict[str, Any]: ...
def min_turn_radius(airspeed_mps: float, max_bank_rad: float, g_mps2: float = 9.81) -> float: ...
def footprint(
    states: _ArrayLike,
    track_course: _ArrayLike,
    lateral_error: _ArrayLike,
    agl_m: float,
    pitch_tilt: float = 0.0,
    roll_tilt: float = 0.0,
) -> _F: ...
def image_error(
    lateral_error: _ArrayLike,
    phi: _ArrayLike,
    agl_m: float | _ArrayLike,
    convention: str = "right",
    nonfinite: str = "raise",
) -> _F: ...
def flight_table(
    lateral_error: _ArrayLike,
    phi: _ArrayLike,
    beta: _ArrayLike | None,
    heights: Sequence[float | _ArrayLike],
    groups: Sequence[_ArrayLike],
    convention: str = "right",
    nonfinite: str = "raise",
    tags: Sequence[str] | None = None,
) -> list[dict[str, Any]]: ...
def flight_table_columns(tags: Sequence[str]) -> list[str]: ...
def flight_table_tag(agl_m: float) -> str: ...
def moment_compensation(
    aircraft: Aircraft,
    u_a: float,
    u_r: float,
    beta: float,
    p: float,
    r: float,
    va: float,
    kappa: float = 1.0,
) -> tuple[float, float]: ...

_F32 = npt.NDArray[np.float32]

@final
class SurveyEnvCore:
    def __new__(
        cls,
        aircraft: Aircraft,
        autopilot: AutopilotSpec,
        plan: Plan,
        wind: Wind | None = None,
        dt: float = 0.01,
        options: dict[str, Any] | None = None,
    ) -> SurveyEnvCore: ...
    def reset(
        self, gust_seed: int, noise: tuple[float, float, float]
    ) -> tuple[_F32, dict[str, Any]]: ...
    def step(self, action: Any) -> tuple[_F32, float, bool, bool, dict[str, Any]]: ...
    @property
    def obs_low(self) -> _F32: ...
    @property
    def obs_high(self) -> _F32: ...
    @property
    def action_dim(self) -> int: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def agent_dt(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def state(self) -> _F: ...
    @property
    def last_inputs(self) -> tuple[float, float, float, float] | None: ...
    @staticmethod
    def obs_names() -> list[str]: ...
    @staticmethod
    def failure_names() -> list[str]: ...

@final
class SurveyEnvBatch:
    def __new__(cls, template: SurveyEnvCore, num_envs: int) -> SurveyEnvBatch: ...
    def reset(self, gust_seeds: list[int], noise: _ArrayLike) -> tuple[npt.NDArray[Any], ...]: ...
    def step(
        self,
        actions: Any,
        reset_index: list[int],
        gust_seeds: list[int],
        noise: _ArrayLike,
        watch_signals: bool = True,
    ) -> tuple[npt.NDArray[Any], ...]: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def states(self) -> _F: ...

def isa_active() -> str: ...
def isa_env_problem() -> str | None: ...
def isa_levels() -> list[str]: ...
def set_isa(isa: str | None) -> None: ...
