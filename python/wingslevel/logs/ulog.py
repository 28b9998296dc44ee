"""Read PX4 ULog files (``.ulg``) through pyulog into a :class:`~wingslevel.logs.FlightLog`.

Topics used (every one optional; what is absent leaves its frame out):

- ``vehicle_attitude`` (quaternion ``q``, Hamilton w-x-y-z, body FRD to NED) -> roll,
  pitch, yaw; body rates from ``vehicle_angular_velocity.xyz`` (PX4 >= 1.11), else
  ``vehicle_attitude.rollspeed`` etc. (older logs), else ``sensor_combined.gyro_rad``,
  interpolated onto the attitude time stamps.
- ``vehicle_global_position`` (lat/lon deg, alt m AMSL), else ``vehicle_gps_position`` /
  ``sensor_gps`` (1e-7 deg, mm), else ``vehicle_local_position`` (x/y/z about its
  ``ref_lat``/``ref_lon``/``ref_alt``) -> ``position``; ``vehicle_local_position`` also
  gives the groundspeed (``hypot(vx, vy)``).
- ``airspeed_validated.true_airspeed_m_s``, else ``airspeed.true_airspeed_m_s``.
- ``vehicle_status``: ``nav_state`` -> modes (PX4 navigation-state names); ``vehicle_type``
  (or the older ``is_rotary_wing``) with ``is_vtol`` -> :attr:`FlightLog.vehicle` and the
  ``vehicle_phase`` frame (``fixed_wing`` 1/0), with which a fit of a VTOL keeps only its
  fixed-wing flight.
- ``mission.current_seq`` -> ``mission_current``; mission items from
  ``navigator_mission_item`` when logged. PX4 keeps the plan in dataman, which a ULog does
  not hold; the navigator publishes each item when it starts it, so the mission is the
  items flown (``latitude``/``longitude`` float32: about 0.4 m), and without the topic it
  is empty with a note.

Surfaces, in this order:

1. PX4 control allocation (v1.13+): ``actuator_servos.control[i]`` (normalised -1..1) of
   servo ``i`` with the ``CA_SV_CSi_TYPE`` / ``CA_SV_CSi_TRQ_R|P|Y`` parameters. Each
   surface is the torque-weighted sum ``sum_i trq_i * s_i / sum_i |trq_i|`` over the
   servos, so a left/right aileron pair (``TRQ_R`` -0.5 / +0.5), elevons and V-tails all
   give one aileron / elevator / rudder in -1..1; times the throw gives radians. Signs are
   PX4's torque signs: positive aileron rolls right, positive elevator pitches up, positive
   rudder yaws the nose right (the ArduPilot convention of :mod:`.servo`).
2. A user mapping ``servo_functions`` (``{output: "aileron"}``, 1-based) on
   ``actuator_outputs`` (PWM), with ``PWM_MAIN_MINn`` / ``PWM_MAIN_MAXn`` (else
   ``PWM_MIN`` / ``PWM_MAX``, else 1000 / 2000) and the centre as trim, and
   ``PWM_MAIN_REVn``.
3. Otherwise no surfaces, with the reason in the notes (pre-1.13 PX4 mixed in a mixer
   file named by ``SYS_AUTOSTART``, which the log does not contain).
"""

from __future__ import annotations

import os
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wingslevel.errors import LogFormatError, ParameterError

from ._geo import to_latlon
from .derived import _euler_rates, _mode_intervals
from .flight_log import FlightLog
from .local_frame import _add_local_frame, _choose_home
from .mission import mission_frame
from .quiet import _quiet
from .servo import ServoChannel, function_number, throws_rad

NAV_STATE_NAMES: dict[int, str] = {
    0: "MANUAL",
    1: "ALTCTL",
    2: "POSCTL",
    3: "AUTO_MISSION",
    4: "AUTO_LOITER",
    5: "AUTO_RTL",
    6: "AUTO_RCRECOVER",
    7: "AUTO_RTGS",
    8: "AUTO_LANDENGFAIL",
    9: "AUTO_LANDGPSFAIL",
    10: "ACRO",
    12: "DESCEND",
    13: "TERMINATION",
    14: "OFFBOARD",
    15: "STAB",
    16: "RATTITUDE",
    17: "AUTO_TAKEOFF",
    18: "AUTO_LAND",
    19: "AUTO_FOLLOW_TARGET",
    20: "AUTO_PRECLAND",
    21: "ORBIT",
    22: "AUTO_VTOL_TAKEOFF",
}
"""PX4 ``vehicle_status.nav_state`` names."""

# CA_SV_CSi_TYPE values (PX4 control allocator)
SURFACE_TYPES: dict[int, str] = {
    1: "left aileron",
    2: "right aileron",
    3: "elevator",
    4: "rudder",
    5: "left elevon",
    6: "right elevon",
    7: "left v-tail",
    8: "right v-tail",
    9: "left flap",
    10: "right flap",
    11: "airbrake",
    12: "custom",
    13: "left a-tail",
    14: "right a-tail",
    15: "single channel aileron",
    16: "steering wheel",
    17: "left spoiler",
    18: "right spoiler",
}
_AXIS_OF = {"aileron": "R", "elevator": "P", "rudder": "Y"}
_VEHICLE_TYPE = {1: "rotary wing", 2: "fixed wing", 3: "rover"}
_MULTICOPTER_MAV_TYPES = {2, 3, 4, 13, 14, 15}
_VTOL_MAV_TYPES = {19, 20, 21, 22, 23}

_TOPICS = [
    "vehicle_attitude",
    "vehicle_angular_velocity",
    "sensor_combined",
    "vehicle_global_position",
    "vehicle_gps_position",
    "sensor_gps",
    "vehicle_local_position",
    "airspeed_validated",
    "airspeed",
    "vehicle_status",
    "mission",
    "navigator_mission_item",
    "actuator_servos",
    "actuator_outputs",
]


def _topic(u: Any, name: str) -> dict[str, np.ndarray] | None:
    """Instance 0 of a topic as a dict of arrays, or None."""
    for d in u.data_list:
        if d.name == name and d.multi_id == 0 and len(d.data["timestamp"]):
            return d.data
    return None


def _t(d: Mapping[str, np.ndarray]) -> np.ndarray:
    return np.asarray(d["timestamp"], dtype=float) * 1e-6


def _frame(t: np.ndarray, cols: Mapping[str, np.ndarray]) -> pd.DataFrame:
    f = pd.DataFrame({k: np.asarray(v, dtype=float) for k, v in cols.items()})
    f.index = pd.Index(t, name="t_s")
    f = f[~f.index.duplicated(keep="last")]
    return f.sort_index()


def _interp(t: np.ndarray, src_t: np.ndarray, v: np.ndarray) -> np.ndarray:
    order = np.argsort(src_t, kind="stable")
    return np.interp(t, src_t[order], np.asarray(v, dtype=float)[order])


# --------------------------------------------------------------------------- frames


def _body_rates(
    u: Any, att: Mapping[str, np.ndarray], t: np.ndarray, notes: list[str], name: str
) -> list[np.ndarray] | None:
    """p, q, r on the attitude stamps from the best topic that has them (module notes)."""
    av = _topic(u, "vehicle_angular_velocity")
    if av is not None:
        return [_interp(t, _t(av), av[f"xyz[{k}]"]) for k in range(3)]
    if "rollspeed" in att:
        return [np.asarray(att[c], dtype=float) for c in ("rollspeed", "pitchspeed", "yawspeed")]
    sc = _topic(u, "sensor_combined")
    if sc is not None:
        notes.append(f"{name}: body rates from sensor_combined (raw gyro, not the estimate)")
        return [_interp(t, _t(sc), sc[f"gyro_rad[{k}]"]) for k in range(3)]
    notes.append(f"{name}: no body rates logged; rate frames are NaN")
    return None


def _attitude(u: Any, notes: list[str], name: str) -> pd.DataFrame | None:
    att = _topic(u, "vehicle_attitude")
    if att is None:
        return None
    t = _t(att)
    w, x, y, z = (np.asarray(att[f"q[{i}]"], dtype=float) for i in range(4))
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    cols = {"roll": roll, "pitch": pitch, "yaw": yaw}
    rates = _body_rates(u, att, t, notes, name)
    for k, new in enumerate(("rollspeed", "pitchspeed", "yawspeed")):
        cols[new] = np.full(t.size, np.nan) if rates is None else rates[k]
    return _euler_rates(_frame(t, cols))


def _position(u: Any) -> tuple[pd.DataFrame | None, pd.DataFrame | None, str]:
    """(position with lat/lon/alt, groundspeed, source)."""
    lp = _topic(u, "vehicle_local_position")
    gs = None
    if lp is not None:
        gs = _frame(_t(lp), {"groundspeed": np.hypot(lp["vx"], lp["vy"])})
    gp = _topic(u, "vehicle_global_position")
    if gp is not None:
        return (
            _frame(_t(gp), {"lat": gp["lat"], "lon": gp["lon"], "alt": gp["alt"]}),
            gs,
            ("vehicle_global_position"),
        )
    for topic, klat, klon, kalt, scale in (
        ("vehicle_gps_position", "lat", "lon", "alt", (1e-7, 1e-3)),
        ("sensor_gps", "latitude_deg", "longitude_deg", "altitude_msl_m", (1.0, 1.0)),
    ):
        g = _topic(u, topic)
        if g is not None and klat in g:
            fix = {
                "lat": np.asarray(g[klat], float) * scale[0],
                "lon": np.asarray(g[klon], float) * scale[0],
                "alt": np.asarray(g[kalt], float) * scale[1],
            }
            return _frame(_t(g), fix), gs, topic
    if lp is not None and not _has_global_ref(lp):
        d = -np.asarray(lp["z"], float)
        nan = np.full(d.size, np.nan)
        local = {"lat": nan, "lon": nan, "alt": nan, "n": lp["x"], "e": lp["y"], "d": lp["z"]}
        return _frame(_t(lp), local), gs, "vehicle_local_position (no global reference)"
    if lp is not None:
        lat, lon = to_latlon(
            np.asarray(lp["x"], float),
            np.asarray(lp["y"], float),
            float(lp["ref_lat"][-1]),
            float(lp["ref_lon"][-1]),
        )
        alt = float(lp["ref_alt"][-1]) - np.asarray(lp["z"], float)
        return _frame(_t(lp), {"lat": lat, "lon": lon, "alt": alt}), gs, "vehicle_local_position"
    return None, gs, "none"


def _has_global_ref(lp: Mapping[str, np.ndarray]) -> bool:
    """Whether the local position has a valid lat/lon origin (``ref_timestamp`` > 0)."""
    if "ref_lat" not in lp:
        return False
    if "ref_timestamp" in lp and not np.any(np.asarray(lp["ref_timestamp"]) > 0):
        return False
    return bool(abs(float(lp["ref_lat"][-1])) > 1e-9 or abs(float(lp["ref_lon"][-1])) > 1e-9)


def _home_candidates(u: Any) -> list[tuple[str, tuple[float, float, float]]]:
    """The estimator's local origin (``vehicle_local_position.ref_*``) when it is valid."""
    lp = _topic(u, "vehicle_local_position")
    if lp is None or not _has_global_ref(lp) or "ref_alt" not in lp:
        return []
    ref = (float(lp["ref_lat"][-1]), float(lp["ref_lon"][-1]), float(lp["ref_alt"][-1]))
    return [("vehicle_local_position reference", ref)]


def _airspeed(u: Any) -> pd.DataFrame | None:
    for topic in ("airspeed_validated", "airspeed"):
        a = _topic(u, topic)
        if a is not None and "true_airspeed_m_s" in a:
            f = _frame(_t(a), {"airspeed": a["true_airspeed_m_s"]})
            f = f[np.isfinite(f["airspeed"])]
            if len(f):
                return f
    return None


def _modes(u: Any, t_end: float) -> pd.DataFrame:
    vs = _topic(u, "vehicle_status")
    if vs is None or "nav_state" not in vs:
        return _mode_intervals(np.array([]), np.array([]), [], t_end)
    nums = np.asarray(vs["nav_state"], dtype=int)
    names = [NAV_STATE_NAMES.get(int(n), f"NAV_STATE{int(n)}") for n in nums]
    return _mode_intervals(_t(vs), nums, names, t_end)


def _vehicle(u: Any, params: Mapping[str, float]) -> tuple[str, str]:
    """(vehicle class, what it was read from) from vehicle_status and MAV_TYPE."""
    mav_type = int(params.get("MAV_TYPE", -1))
    vs = _topic(u, "vehicle_status")
    if vs is not None and ("vehicle_type" in vs or "is_rotary_wing" in vs):
        if "vehicle_type" in vs:
            kinds = {_VEHICLE_TYPE.get(int(v), f"type {int(v)}") for v in vs["vehicle_type"]}
            field_name = "vehicle_status.vehicle_type"
        else:
            kinds = {"rotary wing" if v else "fixed wing" for v in vs["is_rotary_wing"]}
            field_name = "vehicle_status.is_rotary_wing"
        vtol = bool(np.any(vs["is_vtol"])) if "is_vtol" in vs else mav_type in _VTOL_MAV_TYPES
        what = f"{field_name} {' / '.join(sorted(kinds))} for the whole log, MAV_TYPE {mav_type}"
        if kinds == {"rotary wing"}:
            if vtol:
                what += " (a VTOL that never transitioned to fixed-wing flight)"
            return "multicopter", what
        if kinds == {"fixed wing"}:
            return "fixed_wing", what
        if "fixed wing" in kinds:
            return "vtol", what.replace("for the whole log", "(both phases)")
        return "unknown", what
    if mav_type == 1:
        return "fixed_wing", "MAV_TYPE 1"
    if mav_type in _MULTICOPTER_MAV_TYPES:
        return "multicopter", f"MAV_TYPE {mav_type}"
    if mav_type in _VTOL_MAV_TYPES:
        return "vtol", f"MAV_TYPE {mav_type}"
    return "unknown", "no vehicle_status and no MAV_TYPE"


def _phase(u: Any) -> pd.DataFrame | None:
    """``fixed_wing`` (1/0) at each vehicle_status sample, for a VTOL's flight phases."""
    vs = _topic(u, "vehicle_status")
    if vs is None:
        return None
    if "vehicle_type" in vs:
        fw = np.asarray(vs["vehicle_type"]) == 2
    elif "is_rotary_wing" in vs:
        fw = np.asarray(vs["is_rotary_wing"]) == 0
    else:
        return None
    return _frame(_t(vs), {"fixed_wing": fw.astype(float)})


def _mission(u: Any, frames: dict[str, pd.DataFrame], notes: list[str], name: str) -> list:
    m = _topic(u, "mission")
    if m is not None and "current_seq" in m:
        frames["mission_current"] = _frame(_t(m), {"seq": m["current_seq"]})
    items = _topic(u, "navigator_mission_item")
    rows: dict[int, dict] = {}
    if items is not None and "sequence_current" in items:
        n = len(items["timestamp"])

        def col(key: str, default: float = 0.0) -> np.ndarray:
            return np.asarray(items[key], dtype=float) if key in items else np.full(n, default)

        seq, cmd, frame = col("sequence_current"), col("nav_cmd"), col("frame")
        lat, lon, alt = col("latitude"), col("longitude"), col("altitude")
        prm = [col(k) for k in ("time_inside", "acceptance_radius", "loiter_radius", "yaw")]
        for k in range(n):  # the last time an item was started wins
            rows[int(seq[k])] = {
                "seq": int(seq[k]),
                "command": int(cmd[k]),
                "frame": int(frame[k]),
                "lat": float(lat[k]),
                "lon": float(lon[k]),
                "alt": float(alt[k]),
                **{f"param{j + 1}": float(prm[j][k]) for j in range(4)},
                "_t": float(items["timestamp"][k]) * 1e-6,
            }
    elif m is not None and "count" in m and int(np.max(m["count"])) > 0:
        notes.append(
            f"{name}: the mission has {int(np.max(m['count']))} items but they are in PX4's "
            "dataman, not in the log (no navigator_mission_item topic); mission left empty"
        )
    return [rows[k] for k in sorted(rows)]


# --------------------------------------------------------------------------- surfaces


def _allocation_surfaces(
    u: Any, params: Mapping[str, float], throws: Mapping[str, float]
) -> tuple[pd.DataFrame | None, str]:
    """Surfaces from actuator_servos and the CA_SV_CS* parameters (control allocation)."""
    count = int(params.get("CA_SV_CS_COUNT", 0))
    srv = _topic(u, "actuator_servos")
    if count <= 0:
        return None, "no control-allocation surfaces (CA_SV_CS_COUNT absent or 0)"
    if srv is None:
        return None, f"CA_SV_CS_COUNT = {count} but no actuator_servos topic in the log"
    t = _t(srv)
    out: dict[str, np.ndarray] = {}
    for surface, axis in _AXIS_OF.items():
        num = np.zeros(t.size)
        den = 0.0
        for i in range(count):
            trq = float(params.get(f"CA_SV_CS{i}_TRQ_{axis}", 0.0))
            key = f"control[{i}]"
            if trq == 0.0 or key not in srv:
                continue
            num += trq * np.asarray(srv[key], dtype=float)
            den += abs(trq)
        if den > 0.0:
            out[surface] = num / den * throws[surface]
    if not out:
        return None, "the CA_SV_CS* surfaces have no roll, pitch or yaw torque"
    types = ", ".join(
        SURFACE_TYPES.get(int(params.get(f"CA_SV_CS{i}_TYPE", 0)), "none") for i in range(count)
    )
    return _frame(t, out), f"control allocation (actuator_servos; CA_SV_CS types: {types})"


def _pwm_channel(params: Mapping[str, float], ch: int, fn: int, label: str) -> ServoChannel:
    lo = float(params.get(f"PWM_MAIN_MIN{ch}", -1))
    hi = float(params.get(f"PWM_MAIN_MAX{ch}", -1))
    lo = lo if lo > 0 else float(params.get("PWM_MIN", 1000))
    hi = hi if hi > 0 else float(params.get("PWM_MAX", 2000))
    rev = bool(int(params.get(f"PWM_MAIN_REV{ch}", 0)))
    return ServoChannel(ch, fn, label, lo, 0.5 * (lo + hi), hi, rev, "user")


def _user_surfaces(
    u: Any,
    params: Mapping[str, float],
    servo_functions: Mapping[int, int | str],
    throws: Mapping[str, float],
) -> tuple[pd.DataFrame | None, dict[int, ServoChannel], str]:
    """Surfaces from actuator_outputs (PWM) through the user's output -> surface map."""
    from .servo import function_name

    ao = _topic(u, "actuator_outputs")
    if ao is None:
        return None, {}, "servo_functions given but the log has no actuator_outputs"
    t = _t(ao)
    out: dict[str, np.ndarray] = {}
    chans: dict[int, ServoChannel] = {}
    for ch, fn in servo_functions.items():
        num = function_number(fn, int(ch))
        label = function_name(num)
        key = f"output[{int(ch) - 1}]"
        if key not in ao:
            raise ParameterError(f"servo_functions: output {ch} is not in actuator_outputs (1-16)")
        c = _pwm_channel(params, int(ch), num, label)
        chans[int(ch)] = c
        if label in throws or label == "throttle":
            v = c.to_normalized(np.asarray(ao[key], dtype=float))
            out[label] = v if label == "throttle" else v * throws[label]
    return _frame(t, out) if out else None, chans, "user mapping on actuator_outputs"


# --------------------------------------------------------------------------- entry


def read_ulog(
    path: str | os.PathLike[str],
    *,
    servo_functions: Mapping[int, int | str] | None = None,
    throws_deg: Mapping[str, float] | float | None = None,
    home: tuple[float, float, float] | None = None,
    info: list[str] | None = None,
    on_damage: str = "raise",
):  # -> FlightLog (import cycle with .load)
    """Load a PX4 ULog (module notes); :func:`wingslevel.logs.load` calls this for ``.ulg``.

    Parameters
    ----------
    path : path-like
        The ``.ulg`` file.
    servo_functions : mapping, optional
        Output (1-based, ``actuator_outputs``) -> surface (``"aileron"``, ``"rudder"``, ...);
        used instead of the control-allocation mapping.
    throws_deg : float or mapping, optional
        Deflection at full normalised output, degrees (default 45).
    home : tuple, optional
        Home ``(lat, lon, alt)`` for the local frame (default: the estimator's origin
        ``vehicle_local_position.ref_*``, else the first position fix).
    info : list of str, optional
        Receives the informational notes (which topics and mapping were used); the
        returned log's ``notes`` hold only the assumptions that limit its use (which
        :func:`~wingslevel.logs.load` issues as warnings).
    on_damage : {"raise", "warn"}
        A file pyulog reports as corrupt: raise (default) or keep what it read, with a note.

    Returns
    -------
    FlightLog
        ``format == "ulog"``.

    Raises
    ------
    LogFormatError
        If pyulog cannot parse the file, it holds no data, or it is corrupt (``on_damage``).
    """
    from pyulog import ULog

    p = Path(path)
    try:
        with _quiet() as said:
            u = ULog(str(p), _TOPICS)
    except Exception as exc:
        raise LogFormatError(f"{p.name}: cannot parse as a PX4 ULog: {exc}") from exc
    notes: list[str] = []
    if not any(len(d.data["timestamp"]) for d in u.data_list):
        raise LogFormatError(f"{p.name}: a ULog header but no data messages {_said(said)}")
    if u.file_corruption:
        msg = f"{p.name}: corrupt: pyulog skipped damaged data {_said(said)}"
        if on_damage == "raise":
            raise LogFormatError(msg + " (pass on_damage='warn' to load what is readable)")
        notes.append(msg)
    params = {str(k): float(v) for k, v in u.initial_parameters.items()}
    for _, k, v in u.changed_parameters:
        params[str(k)] = float(v)
    frames: dict[str, pd.DataFrame] = {}
    att = _attitude(u, notes, p.name)
    if att is not None:
        frames["attitude"] = att
    pos, gs, pos_source = _position(u)
    if pos is not None:
        frames["position"] = pos
    if gs is not None:
        frames["groundspeed"] = gs
    asp = _airspeed(u)
    if asp is not None:
        frames["airspeed"] = asp
    thr = throws_rad(throws_deg)
    channels: dict[int, ServoChannel] = {}
    if servo_functions:
        surf, channels, how = _user_surfaces(u, params, servo_functions, thr)
    else:
        surf, how = _allocation_surfaces(u, params, thr)
        if surf is None:
            how += (
                "; no surface mapping (PX4 before 1.13 mixes in a mixer file that the log "
                "does not hold): pass servo_functions={output: 'aileron', ...}"
            )
    info = info if info is not None else []
    if surf is not None:
        frames["surfaces"] = surf
        info.append(f"{p.name}: surfaces: {how}")
    else:
        notes.append(f"{p.name}: no surfaces: {how}")
    mission = mission_frame(_mission(u, frames, info, p.name))
    home, home_source = _choose_home(frames, mission, _home_candidates(u), home, False)
    _add_local_frame(frames, mission, home)
    t_end = (u.last_timestamp or u.start_timestamp) * 1e-6
    vehicle, vehicle_source = _vehicle(u, params)
    phase = _phase(u)
    if phase is not None:
        frames["vehicle_phase"] = phase
    counts = Counter({d.name: len(d.data["timestamp"]) for d in u.data_list if d.multi_id == 0})
    ver = u.msg_info_dict.get("ver_sw")
    firmware = f"{u.msg_info_dict.get('sys_name', 'PX4')} {ver}" if ver else None
    return FlightLog(
        path=p,
        format="ulog",
        params=params,
        modes=_modes(u, t_end),
        mission=mission,
        home=home,
        home_source=f"first {pos_source} fix"
        if home_source == "first position fix"
        else home_source,
        servo_channels=channels,
        counts=dict(counts),
        notes=notes,
        firmware=firmware,
        mission_source="navigator_mission_item" if len(mission) else "none",
        frames=frames,
        vehicle=vehicle,
        vehicle_source=vehicle_source,
    )


def _said(buf: Any) -> str:
    """pyulog's own printed explanation, in parentheses (or nothing)."""
    text = " ".join(buf.getvalue().split())
    return f"({text})" if text else ""


def is_ulog(head: bytes) -> bool:
    """Whether the first bytes are a ULog header (``ULog\\x01\\x12\\x35``)."""
    return head[:7] == b"ULog\x01\x12\x35"


__all__ = ["NAV_STATE_NAMES", "SURFACE_TYPES", "is_ulog", "read_ulog"]
