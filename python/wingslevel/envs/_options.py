"""Option parsing shared by the single and the vector ``ImageSurvey`` environments."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from wingslevel import _core, autopilots, plans
from wingslevel._core import Aircraft, AutopilotSpec, Plan, Wind
from wingslevel.conventions import KIND_NAMES
from wingslevel.errors import ArgumentError

__all__ = ["KIND_NAMES", "OBS_NAMES", "build_core", "draw_reset"]

#: Observation entry names (see :class:`wingslevel.envs.ImageSurveyEnv`).
OBS_NAMES: tuple[str, ...] = tuple(_core.SurveyEnvCore.obs_names())
#: Failure names by code (code 0: no failure).
FAILURE_NAMES: tuple[str, ...] = tuple(_core.SurveyEnvCore.failure_names())

_PLANS: dict[str, Callable[[], Plan]] = {
    "figure_eight": plans.figure_eight,
    "circle": plans.circle,
    "rectangle": plans.rectangle,
}
_AUTOPILOTS = {"aotc": autopilots.aotc, "ratc": autopilots.ratc}


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ArgumentError(f"`{name}` must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ArgumentError(f"`{name}` must be finite, got {v}")
    return v


def build_core(
    aircraft: str | Aircraft,
    autopilot: str | AutopilotSpec,
    plan: str | Plan,
    wind_mps: float,
    gusts: str,
    dt: float,
    **task: Any,
) -> _core.SurveyEnvCore:
    """Build the Rust core of an ``ImageSurvey`` environment from its options.

    See :class:`wingslevel.envs.ImageSurveyEnv` for the options (the defaults are those of
    its signature, which :class:`wingslevel.envs.ImageSurveyVectorEnv` shares).

    Returns
    -------
    wingslevel._core.SurveyEnvCore

    Raises
    ------
    ValueError
        On an unknown option or a bad value, naming the option.
    """
    if isinstance(aircraft, str):
        if aircraft not in Aircraft.presets():
            raise ArgumentError(f"`aircraft` must be one of {Aircraft.presets()}, got {aircraft!r}")
        aircraft = Aircraft.preset(aircraft)
    elif not isinstance(aircraft, Aircraft):
        raise ArgumentError(f"`aircraft` must be a preset name or an Aircraft, got {aircraft!r}")
    if isinstance(autopilot, str):
        if autopilot not in _AUTOPILOTS:
            raise ArgumentError(
                f"`autopilot` must be one of {sorted(_AUTOPILOTS)}, got {autopilot!r}"
            )
        autopilot = _AUTOPILOTS[autopilot]()
    elif not isinstance(autopilot, AutopilotSpec):
        raise ArgumentError(
            f"`autopilot` must be 'aotc', 'ratc' or an AutopilotSpec, got {autopilot!r}"
        )
    if isinstance(plan, str):
        if plan not in _PLANS:
            raise ArgumentError(f"`plan` must be one of {sorted(_PLANS)} or a Plan, got {plan!r}")
        plan = _PLANS[plan]()
    elif not isinstance(plan, Plan):
        raise ArgumentError(f"`plan` must be a plan name or a wingslevel Plan, got {plan!r}")
    w = _number("wind_mps", wind_mps)
    dt = _number("dt", dt)
    # The core checks the gust name, the step and the task options (it defaults those for
    # the aircraft and the plan), naming the option.
    wind = Wind((0.0, w, 0.0), gusts, 0, max(plan.altitude_m, 1.0))
    return _core.SurveyEnvCore(aircraft, autopilot, plan, wind, dt, task)


def draw_reset(rng: np.random.Generator) -> tuple[int, tuple[float, float, float]]:
    """The random draws of one reset, in a fixed order: gust seed, then three uniforms.

    Parameters
    ----------
    rng : numpy.random.Generator
        The environment's ``np_random``.

    Returns
    -------
    tuple
        ``(gust_seed, (n_lateral, n_course, n_bank))``.
    """
    seed = int(rng.integers(0, 2**63 - 1))
    u = rng.uniform(-1.0, 1.0, size=3)
    return seed, (float(u[0]), float(u[1]), float(u[2]))
