"""``load(path) -> Mission``: read a ground-station mission and make it flyable."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

from wingslevel import _core
from wingslevel.errors import ArgumentError, MissionFormatError
from wingslevel.missions.geodesy import geodetic_to_ned
from wingslevel.missions.model import CameraSpec, Home, Mission, MissionItem
from wingslevel.missions.plan_json import parse_plan
from wingslevel.missions.sequence import sequence_legs
from wingslevel.missions.wpl import HEADER, parse_wpl

__all__ = ["LEG_COLUMNS", "detect_format", "load", "min_turn_radius"]

#: Columns of :attr:`Mission.legs`.
LEG_COLUMNS = [
    "seq",
    "kind",
    "command",
    "start_n",
    "start_e",
    "end_n",
    "end_e",
    "center_n",
    "center_e",
    "radius_m",
    "turns",
    "altitude_m",
    "airspeed_mps",
    "imaging",
    "trigger_m",
    "interval_s",
    "shoot_at_start",
]


def min_turn_radius(
    airspeed_mps: float, max_bank_deg: float = 35.0, wind_mps: float = 0.0
) -> float:
    """Smallest turn radius a fixed wing holds over the ground: ``(Va + W)^2 / (g tan phi)``
    (the core's :func:`wingslevel._core.min_turn_radius` at the downwind ground speed, with
    the presets' gravity).

    Parameters
    ----------
    airspeed_mps : float
        Airspeed, m/s.
    max_bank_deg : float
        Bank limit used for planning, degrees.
    wind_mps : float
        Wind speed (the downwind ground speed sets the radius), m/s.

    Returns
    -------
    float
        Metres.

    Raises
    ------
    ParameterError
        If the airspeed is not > 0 or the bank limit not in (0, 90) degrees.
    """
    if not 0.0 < max_bank_deg < 90.0:
        # (Named here: the core names the bank in radians.)
        raise ArgumentError(f"`max_bank_deg` = {max_bank_deg}: a bank limit in (0, 90) deg")
    v = float(airspeed_mps) + abs(float(wind_mps))
    return float(_core.min_turn_radius(v, math.radians(max_bank_deg)))


def detect_format(text: str) -> str:
    """``"qgc_plan"`` or ``"wpl110"`` from the content (not the file extension).

    Parameters
    ----------
    text : str
        File content.

    Returns
    -------
    str

    Raises
    ------
    MissionFormatError
        Neither format.
    """
    s = text.removeprefix("\ufeff").lstrip()
    if s.startswith("{"):
        return "qgc_plan"
    first = s.splitlines()[0].strip() if s else ""
    if first == HEADER:
        return "wpl110"
    if first.startswith("QGC WPL"):
        raise MissionFormatError(f"header {first!r}: only {HEADER!r} text missions are supported")
    raise MissionFormatError(
        f"first line {first[:40]!r}: neither a QGC .plan (JSON) nor a {HEADER!r} mission"
    )


def load(
    path: str | os.PathLike[str],
    *,
    airspeed_mps: float = 25.0,
    agl_m: float | None = None,
    terrain: Callable[[float, float], float] | None = None,
    home: tuple[float, float, float] | None = None,
    max_loops: int | None = None,
    max_duration_s: float = 3 * 3600.0,
    fillet_radius_m: float = 120.0,
    min_turn_radius_m: float | None = None,
    loiter_radius_m: float | None = None,
    wind_mps: float = 0.0,
) -> Mission:
    """Read a QGroundControl ``.plan`` or ``QGC WPL 110`` mission and build its plan.

    Parameters
    ----------
    path : str or path-like
        Mission file; the format is detected from the content.
    airspeed_mps : float
        Cruise airspeed until the mission changes it (the Aerosonde's 25 m/s).
    agl_m : float, optional
        Fly every leg at this height above home instead of the mission's altitudes.
    terrain : callable, optional
        ``terrain(lat, lon) -> ground AMSL m``; without it terrain-relative altitudes are
        taken over flat ground at home's altitude (said in :attr:`Mission.notes`).
    home : tuple of float, optional
        ``(lat, lon, alt_amsl)`` replacing the file's home (row 0 / plannedHomePosition).
    max_loops : int, optional
        Times a DO_JUMP "for ever" is taken before the mission is ended there; default
        (``None``): endless loops are unrolled to outlast ``max_duration_s``.
    max_duration_s : float
        The flight's duration limit, s (default 3 h): endless DO_JUMP loops are unrolled
        until a lower bound of their flying time passes it (plus 10 % and 120 s).
    fillet_radius_m : float
        Corner fillet radius where it fits, m.
    min_turn_radius_m : float, optional
        The airframe's minimum turn radius; default :func:`min_turn_radius` at the
        cruise airspeed plus ``wind_mps``, 35 degrees of bank.
    loiter_radius_m : float, optional
        Radius of loiters that give none (default: the larger of 80 m and the minimum turn
        radius).
    wind_mps : float
        Wind speed allowed for in the default minimum turn radius, m/s.

    Returns
    -------
    Mission

    Raises
    ------
    MissionFormatError
        Unreadable or malformed file, or an item the flight reaches that cannot be flown
        (the message names the item).
    """
    p = os.fspath(path)
    name = os.path.basename(p)
    with open(p, encoding="utf-8", newline="") as fh:
        text = fh.read()
    if not (math.isfinite(airspeed_mps) and airspeed_mps > 0):
        raise ArgumentError(f"`airspeed_mps` must be a finite speed > 0 m/s, got {airspeed_mps}")
    if agl_m is not None and not (math.isfinite(agl_m) and agl_m > 0):
        raise ArgumentError(f"`agl_m` must be a finite height > 0 m, got {agl_m}")
    if max_loops is not None and not (isinstance(max_loops, int) and max_loops >= 0):
        raise ArgumentError(f"`max_loops` must be an integer >= 0 or None, got {max_loops!r}")
    if not (math.isfinite(max_duration_s) and max_duration_s > 0):
        raise ArgumentError(f"`max_duration_s` must be a finite time > 0 s, got {max_duration_s}")
    fmt = detect_format(text)
    notes: list[str] = []
    polygons_ll: list[list[tuple[float, float]]] = []
    vehicle_type: int | None = None
    camera: CameraSpec | None = None
    items: list[MissionItem]
    if fmt == "qgc_plan":
        pf = parse_plan(text, name)
        h, items, camera, polygons_ll, vehicle_type = (
            pf.home,
            pf.items,
            pf.camera,
            pf.polygons,
            pf.vehicle_type,
        )
        notes.extend(pf.notes)
        if vehicle_type is not None and vehicle_type != 1:
            notes.append(
                f"vehicleType {vehicle_type} (not a fixed wing): the stored items are flown by "
                "a fixed wing"
            )
    else:
        h, items = parse_wpl(text, name)
    if home is not None:
        h = Home(float(home[0]), float(home[1]), float(home[2]))
        notes.append(f"home overridden: {h.lat:.7f}, {h.lon:.7f}, {h.alt_amsl:.1f} m AMSL")
    r_min = (
        min_turn_radius(airspeed_mps, wind_mps=wind_mps)
        if min_turn_radius_m is None
        else float(min_turn_radius_m)
    )
    r_loiter = max(80.0, r_min) if loiter_radius_m is None else float(loiter_radius_m)
    seqd = sequence_legs(
        items,
        h,
        airspeed_mps=airspeed_mps,
        loiter_radius_m=r_loiter,
        max_loops=max_loops,
        terrain=terrain,
        agl_m=agl_m,
        max_duration_s=max_duration_s,
        wind_mps=wind_mps,
    )
    notes.extend(seqd.notes)
    if agl_m is not None:
        notes.append(f"every leg flown at {agl_m:g} m above home (--agl-m), not the mission's")
    if camera is None:
        camera = CameraSpec(assumed="no camera in the file: the default camera (APS-C, 20 mm)")
        if any(leg["imaging"] for leg in seqd.legs):
            notes.append(camera.assumed)
    plan = None
    if seqd.legs:
        try:
            plan, plan_notes = _core.plan_legs(
                [_core_leg(leg) for leg in seqd.legs],
                fillet_radius_m=max(fillet_radius_m, r_min),
                min_turn_radius_m=r_min,
            )
        except ValueError as err:
            raise MissionFormatError(f"{name}: the legs cannot be flown: {err}") from err
        notes.append(f"minimum turn radius {r_min:.1f} m (Dubins transitions and smallest fillet)")
        notes.extend(plan_notes)
    else:
        notes.append("no leg to fly: every navigation item was skipped or the list is empty")
    polys = []
    for poly in polygons_ll:
        la, lo = zip(*poly, strict=True)
        n, e, _ = geodetic_to_ned(la, lo, [h.alt_amsl] * len(la), h.as_tuple())
        polys.append(np.column_stack([n, e]))
    return Mission(
        path=p,
        format=fmt,
        home=h,
        items=items,
        plan=plan,
        legs=_legs_frame(seqd.legs),
        camera=camera,
        survey_polygons=polys,
        notes=notes,
        skipped=seqd.skipped,
        vehicle_type=vehicle_type,
        end=seqd.end,
    )


def _core_leg(leg: dict[str, Any]) -> dict[str, Any]:
    keys = ["kind", "altitude_m", "airspeed_mps", "seq", "imaging"]
    keys += (
        ["start", "end"] if leg["kind"] == "line" else ["center", "radius_m", "clockwise", "turns"]
    )
    return {k: leg[k] for k in keys}


def _legs_frame(legs: list[dict[str, Any]]) -> pd.DataFrame:
    rows = []
    nan = float("nan")
    for leg in legs:
        s = leg.get("start", (nan, nan))
        e = leg.get("end", (nan, nan))
        c = leg.get("center", (nan, nan))
        t = leg.get("turns", nan)
        rows.append(
            {
                "seq": leg["seq"],
                "kind": leg["mission_kind"],
                "command": leg["command"],
                "start_n": s[0],
                "start_e": s[1],
                "end_n": e[0],
                "end_e": e[1],
                "center_n": c[0],
                "center_e": c[1],
                "radius_m": leg.get("radius_m", nan),
                "turns": float("inf") if leg["kind"] == "orbit" and t is None else t,
                "altitude_m": leg["altitude_m"],
                "airspeed_mps": leg["airspeed_mps"],
                "imaging": bool(leg["imaging"]),
                "trigger_m": leg["trigger_m"],
                "interval_s": leg["interval_s"],
                "shoot_at_start": bool(leg["shoot_at_start"]),
                "clockwise": leg.get("clockwise", True),
            }
        )
    return pd.DataFrame(rows, columns=[*LEG_COLUMNS, "clockwise"])
