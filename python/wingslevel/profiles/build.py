"""Build the library's objects (aircraft, wind, plan, autopilot, simulator) from a profile."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from wingslevel import _core, autopilots, plans
from wingslevel.errors import ParameterError
from wingslevel.profiles.catalog import load
from wingslevel.profiles.schema import ACTUATOR_KEYS, GUST_NAMES, SENSOR_OVERRIDES
from wingslevel.sim import Simulator

if TYPE_CHECKING:
    from wingslevel._core import Actuators, Aircraft, AutopilotSpec, Plan, Sensors, Wind
    from wingslevel.profiles.profile import Profile

__all__ = [
    "AIRFRAME_DESCRIPTIONS",
    "actuators_for",
    "aircraft_for",
    "airframe_description",
    "autopilot_for",
    "build_simulator",
    "gust_scale",
    "plan_for",
    "sensors_for",
    "wind_for",
]

#: What each preset is (printed in table headers).
AIRFRAME_DESCRIPTIONS: dict[str, str] = {
    "aerosonde": "Aerosonde (Beard & McLain, 2nd ed.), the paper's simulation airframe",
    "aerosonde_weak_sideforce": (
        "Aerosonde with every C_Y term x 0.3, a stand-in for the paper's Minion "
        "(much smaller side force; its parameters are unpublished)"
    ),
}

#: The Dryden "light" row at low altitude (Beard & McLain table 4.1, 50 m row), used to
#: scale gust intensity by a number: lengths (L_u, L_v, L_w) m and sigmas m/s.
_LIGHT_LOW = ((200.0, 200.0, 50.0), (1.06, 1.06, 0.7))


def airframe_description(profile: Profile) -> str:
    """One line naming the airframe of a profile, from the preset's description.

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    str
    """
    a = profile["airframe"]
    base = AIRFRAME_DESCRIPTIONS.get(a["preset"], a["preset"])
    s = a["side_force_scale"]
    text = base if s == 1.0 else f"{base}; every C_Y term x {s:.3g} (profile)"
    k = a["roll_beta_scale"]
    text = text if k == 1.0 else f"{text}; C_ell_beta x {k:.3g} (profile)"
    return f"{text}; stands in for {a['stands_in_for']}" if a["stands_in_for"] else text


def aircraft_for(profile: Profile) -> Aircraft:
    """The profile's airframe: the preset, with the stated parameter scales applied.

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    Aircraft
    """
    import tomli_w

    a = profile["airframe"]
    if a["preset"] not in _core.Aircraft.presets():
        raise ParameterError(
            f"`airframe.preset` must be one of {_core.Aircraft.presets()}, got {a['preset']!r}"
        )
    ac = _core.Aircraft.preset(a["preset"])
    s = a["side_force_scale"]
    k = a["roll_beta_scale"]
    if s == 1.0 and k == 1.0:
        return ac
    d = ac.to_dict()
    name = a["preset"]
    if s != 1.0:
        d["side_force"] = {c: v * s for c, v in d["side_force"].items()}
        name += f"_cy_x{s:.4g}"
    if k != 1.0:
        d["roll"]["c_ell_beta"] = d["roll"]["c_ell_beta"] * k
        name += f"_clb_x{k:.4g}"
    d["name"] = name
    return _core.Aircraft.from_toml(tomli_w.dumps(d))


def gust_scale(profile: Profile) -> float:
    """Gust intensity of the profile as a multiple of Dryden "light".

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    float
    """
    g = profile["wind"]["gusts"]
    return GUST_NAMES[g] if isinstance(g, str) else float(g)


def wind_for(profile: Profile, seed: int | None = None) -> Wind:
    """The profile's wind: steady part from ``speed_mps`` and ``from_deg`` and the gusts.

    Parameters
    ----------
    profile : Profile
    seed : int, optional
        Gust seed (default ``run.seed``).

    Returns
    -------
    Wind
    """
    w = profile["wind"]
    frm = math.radians(w["from_deg"])
    # Wind from the west (270 deg) blows toward the east: +E.
    # Cosines of whole multiples of 90 deg are snapped to 0 / +-1 so that "from 270" is
    # exactly (0, +V, 0), as the library's examples write it.
    c, s_ = (0.0 if abs(x) < 1e-12 else x for x in (math.cos(frm), math.sin(frm)))
    steady = (-w["speed_mps"] * c, -w["speed_mps"] * s_, 0.0)
    s = int(profile["run"]["seed"] if seed is None else seed)
    agl = profile["plan"]["altitude_m"]
    g = w["gusts"]
    if isinstance(g, str) and g in ("none", "light", "moderate"):
        return _core.Wind(steady, g, s, agl)
    scale = gust_scale(profile)
    if agl >= 300.0:
        raise ParameterError(
            "a numeric or 'severe' `wind.gusts` scales the low-altitude Dryden row "
            f"(below 300 m AGL); `plan.altitude_m` is {agl:g}"
        )
    (lu, lv, lw), (su, sv, sw) = _LIGHT_LOW
    return _core.Wind.dryden(steady, (lu, lv, lw), (su * scale, sv * scale, sw * scale), s)


def plan_for(profile: Profile) -> Plan:
    """The profile's plan (repeating for ``figure_eight`` and ``rectangle``, endless for
    ``circle``; the flight length is ``plan.laps``, see :func:`lap_time`).

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    Plan
    """
    p = profile["plan"]
    common = {"altitude_m": p["altitude_m"], "airspeed_mps": p["airspeed_mps"]}
    if p["kind"] == "figure_eight":
        if p["fillet_radius_m"] > p["side_m"] / 2:
            raise ParameterError(
                f"`plan.fillet_radius_m` must be at most half of `plan.side_m` "
                f"({p['side_m'] / 2:g} m), got {p['fillet_radius_m']:g}"
            )
        return plans.figure_eight(p["side_m"], p["fillet_radius_m"], repeat=True, **common)
    if p["kind"] == "circle":
        return plans.circle(p["radius_m"], clockwise=p["clockwise"], turns=None, **common)
    return plans.rectangle(
        p["length_m"],
        p["width_m"],
        math.radians(p["heading_deg"]),
        p["clockwise"],
        p["fillet_radius_m"],
        repeat=True,
        **common,
    )


def _gain_kwargs(table: dict[str, Any]) -> dict[str, Any]:
    # profile files keep degrees (keys named *_deg); the autopilot keywords take radians
    kw = dict(table)
    slew = kw.pop("slew_rate_deg_s", 0.0)
    kw["slew_rate_rad_s"] = None if not slew else math.radians(slew)
    if "phi_max_deg" in kw:
        kw["phi_max_rad"] = math.radians(kw.pop("phi_max_deg"))
    return kw


def autopilot_for(profile: Profile, scheme: str | None = None) -> AutopilotSpec:
    """The autopilot of ``scheme`` (default ``autopilot.scheme``) with its table's gains.

    Parameters
    ----------
    profile : Profile
    scheme : {"aotc", "ratc", "blended"}, optional

    Returns
    -------
    AutopilotSpec
    """
    ap = profile["autopilot"]
    s = ap["scheme"] if scheme is None else scheme
    if s == "survey":
        raise ParameterError(
            "`autopilot.scheme` = 'survey' is flown by wingslevel.envs (an agent steers); "
            "a Simulator flies 'aotc', 'ratc' or 'blended'"
        )
    if s not in ("aotc", "ratc", "blended"):
        raise ParameterError(f"`scheme` must be 'aotc', 'ratc' or 'blended', got {s!r}")
    kw = _gain_kwargs(ap[s])
    if s == "aotc":
        return autopilots.aotc(**kw)
    if s == "ratc":
        return autopilots.ratc(**kw)
    return autopilots.blended(ap["kappa"], **kw)


def lap_time(profile: Profile) -> float:
    """Nominal time of ``plan.laps`` laps at the airspeed in still air, s.

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    float
    """
    p = profile["plan"]
    if p["kind"] == "circle":
        length = 2 * math.pi * p["radius_m"]
    elif p["kind"] == "figure_eight":
        r = p["fillet_radius_m"]
        length = 2 * (4 * (p["side_m"] - 2 * r) + 2 * math.pi * r)
    else:
        r = p["fillet_radius_m"]
        length = 2 * (p["length_m"] + p["width_m"] - 4 * r) + 2 * math.pi * r
    return p["laps"] * length / p["airspeed_mps"]


def build_simulator(
    profile: Profile | str,
    scheme: str | None = None,
    plan: Plan | None = None,
    seed: int | None = None,
) -> Simulator:
    """A :class:`~wingslevel.Simulator` for one flight of a profile.

    Parameters
    ----------
    profile : Profile or str
        Profile, shipped name or path.
    scheme : {"aotc", "ratc", "blended"}, optional
        Scheme flown (default ``autopilot.scheme``).
    plan : Plan, optional
        Replace the profile's plan.
    seed : int, optional
        Gust seed (default ``run.seed``).

    Returns
    -------
    Simulator
    """
    p = load(profile)
    g = p["guidance"]
    sim = Simulator(
        aircraft_for(p),
        autopilot_for(p, scheme),
        plan_for(p) if plan is None else plan,
        wind_for(p, seed),
        p["run"]["dt"],
        chi_inf_rad=math.radians(g["chi_inf_deg"]),
        k_path=g["k_path"],
        k_orbit=g["k_orbit"],
        seed=int(p["run"]["seed"] if seed is None else seed),
        sensors=sensors_for(p),
        actuators=actuators_for(p),
    )
    return sim


def sensors_for(profile: Profile) -> str | Sensors:
    """The profile's sensors: the preset name, or a :class:`~wingslevel.Sensors` of the
    preset with the SI overrides of the ``[sensors]`` table.

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    str or Sensors
    """
    t = profile["sensors"]
    over: dict[str, Any] = {k: float(v) for k, v in t.items() if k in SENSOR_OVERRIDES}
    est = t.get("estimator", "es_ekf")
    if est != "es_ekf":
        over["estimator"] = est
    if not over:
        return str(t["preset"])
    if t["preset"] == "ideal":
        raise ParameterError(
            f"`sensors.preset` = 'ideal' flies on the true state and takes no overrides, got "
            f"{sorted(over)} (use 'vn200' or 'hobby')"
        )
    try:
        return _core.Sensors(t["preset"], **over)
    except ValueError as e:
        raise ParameterError(f"`sensors`: {e}") from e


def actuators_for(profile: Profile) -> Actuators | None:
    """The profile's actuator dynamics (the same on every surface), ``None`` when every key
    of ``[actuators]`` is zero (surfaces follow the command at once).

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    Actuators or None
    """
    a = profile["actuators"]
    if not any(a.get(k, 0.0) for k in ACTUATOR_KEYS):
        return None
    try:
        return _core.Actuators(
            tau_s=a["tau_s"],
            rate_limit_deg_s=a["rate_limit_deg_s"] or None,
            delay_s=a["delay_s"],
            limit_deg=a["limit_deg"] or None,
        )
    except ValueError as e:
        raise ParameterError(f"`actuators`: {e}") from e
