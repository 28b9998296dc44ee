"""Load MAVLink telemetry logs (``.tlog``), ArduPilot DataFlash logs (``.bin``) and PX4 ULogs.

Every DataFrame of a :class:`FlightLog` is indexed by ``t_s``: the autopilot's boot clock in
seconds (``time_boot_ms`` / ``time_usec`` / ``TimeUS``), never the ground station's
``_timestamp`` (which can be rewritten; see the Porter log in the data README). Telemetry
messages that carry no boot time (VFR_HUD, HEARTBEAT, NAV_CONTROLLER_OUTPUT, ...) get one
by interpolating, on their position in the stream, between the neighbouring messages of the
same autopilot that do.
"""

from __future__ import annotations

import math
import os
import warnings
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numpy as np
import pandas as pd

from wingslevel.errors import (
    LogDamageWarning,
    LogFormatError,
    MissingMessageError,
    ParameterError,
)

from . import _integrity
from .derived import _body_rates_from_angles, _euler_rates, _mode_intervals
from .flight_log import _NEEDS as _NEEDS  # re-exported: it was defined here
from .flight_log import FlightLog
from .local_frame import _add_local_frame, _choose_home
from .mission import mission_frame
from .quiet import _quiet
from .servo import ServoChannel, servo_map, surface_channels, throws_rad
from .ulog import is_ulog, read_ulog

_MAX_BAD_FRACTION = 0.01
_UINT32_US = 2**32 / 1e6

# tlog messages kept, and those whose own field is the boot clock (seconds factor).
_TLOG_TYPES = [
    "ATTITUDE",
    "GLOBAL_POSITION_INT",
    "VFR_HUD",
    "SERVO_OUTPUT_RAW",
    "NAV_CONTROLLER_OUTPUT",
    "TERRAIN_REPORT",
    "RANGEFINDER",
    "PARAM_VALUE",
    "MISSION_ITEM",
    "MISSION_ITEM_INT",
    "MISSION_COUNT",
    "MISSION_CURRENT",
    "HEARTBEAT",
    "HOME_POSITION",
    "POSITION_TARGET_GLOBAL_INT",
    "STATUSTEXT",
    "SYSTEM_TIME",
    "RC_CHANNELS",
    "SCALED_PRESSURE",
    "AUTOPILOT_VERSION",
    "AOA_SSA",
]
_TLOG_CLOCK = {
    "ATTITUDE": ("time_boot_ms", 1e-3),
    "GLOBAL_POSITION_INT": ("time_boot_ms", 1e-3),
    "POSITION_TARGET_GLOBAL_INT": ("time_boot_ms", 1e-3),
    "SYSTEM_TIME": ("time_boot_ms", 1e-3),
    "RC_CHANNELS": ("time_boot_ms", 1e-3),
    "SCALED_PRESSURE": ("time_boot_ms", 1e-3),
    "SERVO_OUTPUT_RAW": ("time_usec", 1e-6),
    "AOA_SSA": ("time_usec", 1e-6),
}
# messages whose own clock is used for their time but not as a reference for the others
_TLOG_CLOCK_NOREF = {"SERVO_OUTPUT_RAW", "AOA_SSA"}
_DF_TYPES = [
    "ATT",
    "IMU",
    "POS",
    "GPS",
    "ARSP",
    "CTUN",
    "NTUN",
    "RCOU",
    "TERR",
    "RFND",
    "MODE",
    "PARM",
    "CMD",
    "ORGN",
    "MSG",
    "VER",
    "AOA",
]
_GCS_TYPES = {6, 18, 26, 27}  # MAV_TYPE_GCS, ONBOARD_CONTROLLER, SERVO, ADSB
_MAV_AUTOPILOT_INVALID = 8


# --------------------------------------------------------------------------- reading


def _mavutil() -> Any:
    try:
        from pymavlink import mavutil
    except ImportError as exc:  # pragma: no cover - pymavlink is a dependency
        raise ImportError("wingslevel.logs needs pymavlink: pip install pymavlink") from exc
    return mavutil


def _damage(path: Path, what: str, on_damage: str, notes: list[str]) -> None:
    msg = f"{path.name}: {what}"
    if on_damage == "raise":
        raise LogFormatError(msg + " (pass on_damage='warn' to load what is readable)")
    notes.append(msg)


_TlogRecord = tuple[int, str, int, int, dict]
"""A kept tlog message: (position in the stream, type, system id, component id, fields)."""


class _TlogPackets(NamedTuple):
    """What a pass over a tlog read: messages kept, counts by type, checksum failures."""

    raw: list[_TlogRecord]
    counts: Counter
    n_bad: int


def _check_tlog_framing(
    path: Path, data: bytes, notes: list[str], on_damage: str
) -> _integrity.Integrity:
    """Walk the MAVLink framing of ``data``; raise when it holds no packet at all.

    A file of which more than 1 % of the bytes are outside any packet (corrupt) or that
    ends inside a packet (truncated) is damage, handled by :func:`_damage`.
    """
    integ = _integrity.check_tlog(data)
    if integ.records == 0:
        raise LogFormatError(f"{path.name}: no MAVLink packets found ({len(data)} bytes)")
    if integ.bad_fraction > _MAX_BAD_FRACTION:
        _damage(
            path,
            f"corrupt: {integ.bad_bytes} of {integ.size} bytes ({100 * integ.bad_fraction:.1f} %) "
            f"are not MAVLink packets, first at byte {integ.first_bad_offset}",
            on_damage,
            notes,
        )
    if integ.truncated_bytes:
        _damage(
            path,
            f"truncated: the file ends inside a packet (last {integ.truncated_bytes} bytes)",
            on_damage,
            notes,
        )
    return integ


def _parse_tlog(path: Path) -> _TlogPackets:
    """Read every message of the tlog with pymavlink, keeping those of ``_TLOG_TYPES``.

    All types are counted; ``BAD_DATA`` (checksum failures) are counted apart as
    ``n_bad``. A pymavlink failure is raised as :class:`LogFormatError`.
    """
    mavutil = _mavutil()
    counts: Counter = Counter()
    raw: list[_TlogRecord] = []
    wanted = set(_TLOG_TYPES)
    n_bad = 0
    try:
        with _quiet():
            conn = mavutil.mavmmaplog(str(path))
            i = 0
            while True:
                m = conn.recv_match(blocking=False)
                if m is None:
                    break
                mtype = m.get_type()
                counts[mtype] += 1
                i += 1
                if mtype == "BAD_DATA":
                    n_bad += 1
                    continue
                if mtype in wanted:
                    raw.append((i, mtype, m.get_srcSystem(), m.get_srcComponent(), m.to_dict()))
            conn.close()
    except LogFormatError:
        raise
    except Exception as exc:
        raise LogFormatError(
            f"{path.name}: cannot parse as a MAVLink telemetry log: {exc}"
        ) from exc
    return _TlogPackets(raw, counts, n_bad)


def _report_tlog_losses(
    path: Path,
    integ: _integrity.Integrity,
    packets: _TlogPackets,
    notes: list[str],
    on_damage: str,
) -> None:
    """Report the packets lost: as damage above 1 % checksum failures, else as a note.

    Below the corruption threshold the loss is estimated from the packets that fail their
    checksum and the runs of bytes outside any packet.
    """
    counts, n_bad = packets.counts, packets.n_bad
    total = sum(counts.values())
    if total and n_bad / total > _MAX_BAD_FRACTION:
        _damage(
            path,
            f"corrupt: {n_bad} of {total} packets fail their checksum",
            on_damage,
            notes,
        )
    else:
        # below the corruption threshold the file loads, but what was lost is reported:
        # framed packets that fail their checksum, and runs of bytes outside any packet
        crc_lost = max(0, integ.records - (total - n_bad))
        if crc_lost or integ.bad_regions:
            # a run of unframed bytes hides about (its length / the mean record length)
            # packets, and at least one
            mean_len = (integ.size - integ.bad_bytes) / max(integ.records, 1)
            hidden = max(integ.bad_regions, round(integ.bad_bytes / mean_len))
            notes.append(
                f"{path.name}: damaged: about {crc_lost + hidden} packet(s) lost "
                f"({crc_lost} fail their checksum; {integ.bad_bytes} bytes in "
                f"{integ.bad_regions} run(s) outside any packet, about {hidden} packet(s), "
                f"first at byte {integ.first_bad_offset})"
            )


def _autopilot_records(raw: list[_TlogRecord]) -> list[_TlogRecord]:
    """The messages of the autopilot: the most frequent HEARTBEAT sender that is not a GCS.

    Without such a HEARTBEAT, the system that sends the most ATTITUDE (else the first
    message's system), with the HEARTBEATs of all its components.
    """
    hb = Counter(
        (s, c)
        for _, t, s, c, d in raw
        if t == "HEARTBEAT"
        and d.get("autopilot") != _MAV_AUTOPILOT_INVALID
        and d.get("type") not in _GCS_TYPES
    )
    if hb:
        sysid, compid = hb.most_common(1)[0][0]
    else:
        by_att = Counter(s for _, t, s, _, _ in raw if t == "ATTITUDE").most_common(1)
        sysid = by_att[0][0] if by_att else raw[0][2]
        compid = None
    return [
        r
        for r in raw
        if r[2] == sysid and (r[1] != "HEARTBEAT" or compid is None or r[3] == compid)
    ]


def _boot_clock_reference(
    path: Path, raw: list[_TlogRecord], notes: list[str]
) -> tuple[np.ndarray, np.ndarray]:
    """Stream positions and boot times of the messages that carry the boot clock.

    Raise :class:`MissingMessageError` when none does; note when the clock goes back by
    more than 5 s (an autopilot reboot).
    """
    ref_i, ref_t = [], []
    for i, mtype, _, _, d in raw:
        if mtype in _TLOG_CLOCK and mtype not in _TLOG_CLOCK_NOREF:
            key, scale = _TLOG_CLOCK[mtype]
            tv = d.get(key, 0) * scale
            if tv > 0:
                ref_i.append(i)
                ref_t.append(tv)
    if not ref_t:
        raise MissingMessageError(
            f"{path.name}: no message carries the autopilot boot clock (ATTITUDE, "
            "GLOBAL_POSITION_INT, ...); cannot build a time base",
            ("ATTITUDE", "GLOBAL_POSITION_INT"),
        )
    ri = np.asarray(ref_i, dtype=float)
    rt = np.asarray(ref_t, dtype=float)
    drops = np.flatnonzero(np.diff(rt) < -5.0)
    if drops.size:
        notes.append(
            f"{path.name}: the boot clock goes back {drops.size} time(s) (autopilot reboot?); "
            "times after it are kept as logged"
        )
    return ri, rt


def _timestamped_by_type(
    raw: list[_TlogRecord], ri: np.ndarray, rt: np.ndarray
) -> dict[str, list[dict]]:
    """The messages' fields by type, each with its boot time ``_t``.

    A message's own boot-clock field is used when positive (a wrapped uint32 ``time_usec``
    of SERVO_OUTPUT_RAW unwrapped), else the time interpolated on its stream position
    between the reference points ``(ri, rt)``.
    """
    out: dict[str, list[dict]] = {}
    for i, mtype, _, _, d in raw:
        t_est = float(np.interp(i, ri, rt))
        if mtype in _TLOG_CLOCK:
            key, scale = _TLOG_CLOCK[mtype]
            tv = d.get(key, 0) * scale
            if mtype == "SERVO_OUTPUT_RAW" and tv < t_est - _UINT32_US / 2:
                tv += round((t_est - tv) / _UINT32_US) * _UINT32_US  # uint32 us wrapped
            t = tv if tv > 0 else t_est
        else:
            t = t_est
        d["_t"] = t
        out.setdefault(mtype, []).append(d)
    return out


def _read_tlog(
    path: Path, notes: list[str], on_damage: str
) -> tuple[dict[str, list[dict]], Counter]:
    data = path.read_bytes()
    integ = _check_tlog_framing(path, data, notes, on_damage)
    packets = _parse_tlog(path)
    _report_tlog_losses(path, integ, packets, notes, on_damage)
    if not packets.raw:
        raise LogFormatError(f"{path.name}: no usable MAVLink messages")
    raw = _autopilot_records(packets.raw)
    ri, rt = _boot_clock_reference(path, raw, notes)
    return _timestamped_by_type(raw, ri, rt), packets.counts


def _read_dataflash(
    path: Path, notes: list[str], on_damage: str, info: list[str]
) -> tuple[dict[str, list[dict]], Counter]:
    data = path.read_bytes()
    integ = _integrity.check_dataflash(data)
    if integ.records == 0:
        raise LogFormatError(f"{path.name}: no DataFlash messages found ({len(data)} bytes)")
    if integ.bad_fraction > _MAX_BAD_FRACTION:
        _damage(
            path,
            f"corrupt: {integ.bad_bytes} of {integ.size} bytes ({100 * integ.bad_fraction:.1f} %) "
            f"are not DataFlash messages, first at byte {integ.first_bad_offset}",
            on_damage,
            notes,
        )
    if integ.truncated_bytes:
        # the same policy as for .tlog: a file cut inside a record is damage
        _damage(
            path,
            f"truncated: ends with an incomplete message (last {integ.truncated_bytes} bytes)",
            on_damage,
            notes,
        )
    mavutil = _mavutil()
    counts: Counter = Counter()
    out: dict[str, list[dict]] = {}
    try:
        with _quiet():
            reader = mavutil.mavlink_connection(str(path), dialect="ardupilotmega")
            if hasattr(reader, "counts") and hasattr(reader, "id_to_name"):
                for mid, name in reader.id_to_name.items():
                    if 0 <= mid < len(reader.counts) and reader.counts[mid]:
                        counts[name] += reader.counts[mid]
            try:
                while True:
                    m = reader.recv_match(type=_DF_TYPES, blocking=False)
                    if m is None:
                        break
                    mtype = m.get_type()
                    d = m.to_dict()
                    d["_t"] = d.get("TimeUS", 0) * 1e-6
                    out.setdefault(mtype, []).append(d)
            finally:
                reader.close()
                fh = getattr(reader, "filehandle", None)
                if fh is not None:
                    fh.close()
    except Exception as exc:
        raise LogFormatError(f"{path.name}: cannot parse as a DataFlash log: {exc}") from exc
    if not counts:
        counts.update({k: len(v) for k, v in out.items()})
    return out, counts


# --------------------------------------------------------------------------- frames


def _df(
    rows: list[dict], cols: Mapping[str, str], scale: Mapping[str, float] | None = None
) -> pd.DataFrame:
    if not rows:
        return pd.DataFrame()
    t = np.fromiter((r["_t"] for r in rows), dtype=float, count=len(rows))
    data = {}
    for new, old in cols.items():
        v = np.asarray([r.get(old, np.nan) for r in rows], dtype=float)
        if scale and new in scale:
            v = v * scale[new]
        data[new] = v
    frame = pd.DataFrame(data, index=pd.Index(t, name="t_s"))
    frame = frame[~frame.index.duplicated(keep="last")]
    return frame.sort_index()


def _instance0(rows: list[dict], key: str = "I") -> list[dict]:
    if rows and key in rows[0]:
        return [r for r in rows if r.get(key, 0) == 0]
    return rows


def _plane_mode_name(mavutil: Any, num: int, mav_type: int | None = None) -> str:
    mapping = mavutil.mode_mapping_apm
    if mav_type is not None:
        mapping = mavutil.mode_mapping_bynumber(mav_type) or mapping
    return str(mapping.get(int(num), f"MODE{int(num)}"))


def load(
    path: str | os.PathLike[str],
    *,
    servo_functions: Mapping[int, int | str] | None = None,
    throws_deg: Mapping[str, float] | float | None = None,
    home: tuple[float, float, float] | None = None,
    on_damage: Literal["raise", "warn"] = "raise",
) -> FlightLog:
    """Load a ``.tlog``, DataFlash ``.bin`` or PX4 ULog ``.ulg`` log.

    Parameters
    ----------
    path : path-like
        The log. The format is detected from the content, not the extension.
    servo_functions : mapping of int to int or str, optional
        Output channel -> servo function (number or name, e.g. ``{4: "rudder"}``) to use
        instead of, or where the log lacks, ``SERVOn_FUNCTION`` / ``RCMAP_*``. For a ULog:
        ``actuator_outputs`` output -> surface, instead of the control-allocation mapping
        (see :mod:`wingslevel.logs.ulog`).
    throws_deg : float or mapping, optional
        Deflection in degrees at full PWM deflection, for all angle surfaces or per surface
        (``{"rudder": 30}``); default 45.
    home : (lat_deg, lon_deg, alt_m) tuple, optional
        Home for the local NED frame; default mission item 0, else HOME_POSITION / ORGN,
        else the first position fix.
    on_damage : {"raise", "warn"}
        What to do with a damaged file, the same for ``.tlog`` and DataFlash: a file that
        ends inside a record (truncated), or of which more than 1 % of the bytes or packets
        are unreadable (corrupt), raises :class:`LogFormatError` (``"raise"``, default) or
        is loaded as far as readable with a :class:`~wingslevel.errors.LogDamageWarning`
        (``"warn"``). Smaller damage (a few packets failing their checksum) always loads,
        with a ``LogDamageWarning`` that counts the lost packets.

    Returns
    -------
    FlightLog
        The loaded log.

    Raises
    ------
    LogFormatError
        If the file cannot be read, is truncated or corrupt (naming the file and the fault).
    ServoMappingError
        For an unknown servo function, naming the channel.
    """
    p = Path(path)
    if on_damage not in ("raise", "warn"):
        raise ParameterError(f"on_damage must be 'raise' or 'warn', got {on_damage!r}")
    if p.is_dir():
        raise LogFormatError(f"`path` = {str(p)!r} is a directory, not a log file")
    if not p.exists():
        raise LogFormatError(f"`path` = {str(p)!r}: no such file")
    try:
        head = p.read_bytes()[:16]
    except OSError as exc:
        raise LogFormatError(f"{p}: cannot read: {exc}") from exc
    if not head:
        raise LogFormatError(f"{p.name}: empty file")
    notes: list[str] = []  # issued as warnings
    info: list[str] = []  # recorded only
    if is_ulog(head):
        log = read_ulog(
            p,
            servo_functions=servo_functions,
            throws_deg=throws_deg,
            home=home,
            info=info,
            on_damage=on_damage,
        )
        fmt: Literal["tlog", "dataflash", "ulog"] = "ulog"
    elif _integrity.is_dataflash(head):
        fmt = "dataflash"
        raw, counts = _read_dataflash(p, notes, on_damage, info)
        log = _build_dataflash(p, raw, counts, notes, servo_functions, throws_deg, home)
    else:
        fmt = "tlog"
        raw, counts = _read_tlog(p, notes, on_damage)
        log = _build_tlog(p, raw, counts, notes, servo_functions, throws_deg, home)
    log.format = fmt
    for n in log.notes:
        damage = any(k in n for k in (": truncated", ": corrupt", ": damaged"))
        warnings.warn(n, LogDamageWarning if damage else UserWarning, stacklevel=2)
    log.notes = log.notes + info
    return log


def _ardupilot_surfaces(
    p: Path,
    frames: dict[str, pd.DataFrame],
    params: dict[str, float],
    notes: list[str],
    servo_functions: Mapping[int, int | str] | None,
    throws_deg: Mapping[str, float] | float | None,
) -> dict[int, ServoChannel]:
    """Map the servo PWM frame to surface deflections (``frames["surfaces"]``) through
    ArduPilot's ``SERVOn_*`` / ``RCn_*`` parameters; return the channel map."""
    channels, assumed = servo_map(params, servo_functions)
    servos = frames.get("servos")
    if servos is None or not len(servos):
        return channels
    if assumed:
        notes.append(f"{p.name}: servo mapping assumed: " + "; ".join(assumed))
    thr = throws_rad(throws_deg)
    surf = {}
    for name, ch in surface_channels(channels).items():
        col = f"servo{ch.channel}"
        if col not in servos:
            continue
        v = ch.to_normalized(servos[col].to_numpy())
        surf[name] = v if name == "throttle" else v * thr[name]
    frames["surfaces"] = pd.DataFrame(surf, index=servos.index)
    return channels


def _finish(
    p: Path,
    frames: dict[str, pd.DataFrame],
    params: dict[str, float],
    mission_rows: list[dict],
    home_candidates: list[tuple[str, tuple[float, float, float]]],
    home: tuple[float, float, float] | None,
    counts: Counter,
    notes: list[str],
    servo_functions: Mapping[int, int | str] | None,
    throws_deg: Mapping[str, float] | float | None,
    modes: pd.DataFrame,
    firmware: str | None,
    mission_source: str,
) -> FlightLog:
    mission = mission_frame(mission_rows)
    home, home_source = _choose_home(frames, mission, home_candidates, home)
    _add_local_frame(frames, mission, home)
    channels = _ardupilot_surfaces(p, frames, params, notes, servo_functions, throws_deg)
    return FlightLog(
        path=p,
        format="tlog",
        params=params,
        modes=modes,
        mission=mission,
        home=home,
        home_source=home_source,
        servo_channels=channels,
        counts=dict(counts),
        notes=notes,
        firmware=firmware,
        mission_source=mission_source if len(mission) else "none",
        frames=frames,
    )


def _tlog_motion_frames(raw: dict[str, list[dict]]) -> dict[str, pd.DataFrame]:
    """The attitude (with Euler rates), position, airspeed, groundspeed and HUD frames.

    From ATTITUDE, GLOBAL_POSITION_INT (scaled to deg, m, m/s) and VFR_HUD; a frame the
    log has no rows for is left out.
    """
    frames: dict[str, pd.DataFrame] = {}
    att = _df(
        raw.get("ATTITUDE", []),
        {c: c for c in ("roll", "pitch", "yaw", "rollspeed", "pitchspeed", "yawspeed")},
    )
    if len(att):
        frames["attitude"] = _euler_rates(att)
    gpi = raw.get("GLOBAL_POSITION_INT", [])
    pos = _df(
        gpi,
        {
            "lat": "lat",
            "lon": "lon",
            "alt": "alt",
            "relative_alt": "relative_alt",
            "vn": "vx",
            "ve": "vy",
            "vd": "vz",
            "hdg": "hdg",
        },
        {
            "lat": 1e-7,
            "lon": 1e-7,
            "alt": 1e-3,
            "relative_alt": 1e-3,
            "vn": 0.01,
            "ve": 0.01,
            "vd": 0.01,
            "hdg": 0.01,
        },
    )
    if len(pos):
        frames["position"] = pos
    hud = _df(
        raw.get("VFR_HUD", []),
        {
            "airspeed": "airspeed",
            "groundspeed": "groundspeed",
            "climb": "climb",
            "throttle_pct": "throttle",
            "heading_deg": "heading",
        },
    )
    if len(hud):
        frames["airspeed"] = hud[["airspeed"]].copy()
        frames["groundspeed"] = hud[["groundspeed"]].copy()
        frames["hud"] = hud
    return frames


def _tlog_aux_frames(raw: dict[str, list[dict]]) -> dict[str, pd.DataFrame]:
    """The height above ground, servo, navigation, sideslip, mission and text frames.

    From TERRAIN_REPORT / RANGEFINDER, SERVO_OUTPUT_RAW (port 0, channels never logged
    dropped), NAV_CONTROLLER_OUTPUT, AOA_SSA (to rad), MISSION_CURRENT,
    POSITION_TARGET_GLOBAL_INT and STATUSTEXT; a frame without rows is left out.
    """
    frames: dict[str, pd.DataFrame] = {}
    ter = _df(
        raw.get("TERRAIN_REPORT", []),
        {"terrain": "current_height", "terrain_height": "terrain_height"},
    )
    rng = _df(raw.get("RANGEFINDER", []), {"rangefinder": "distance"})
    frames.update(_agl(ter, rng))
    srv_rows = [r for r in raw.get("SERVO_OUTPUT_RAW", []) if r.get("port", 0) == 0]
    srv = _df(srv_rows, {f"servo{i}": f"servo{i}_raw" for i in range(1, 17)})
    if len(srv):
        srv = srv.dropna(axis=1, how="all")
        frames["servos"] = srv
    nav = _df(
        raw.get("NAV_CONTROLLER_OUTPUT", []),
        {
            c: c
            for c in (
                "nav_roll",
                "nav_pitch",
                "nav_bearing",
                "target_bearing",
                "wp_dist",
                "alt_error",
                "aspd_error",
                "xtrack_error",
            )
        },
    )
    if len(nav):
        frames["nav"] = nav
    d2r = math.pi / 180.0
    ssa = _df(raw.get("AOA_SSA", []), {"aoa": "AOA", "ssa": "SSA"}, {"aoa": d2r, "ssa": d2r})
    if len(ssa):
        frames["sideslip"] = ssa
    mc = _df(raw.get("MISSION_CURRENT", []), {"seq": "seq"})
    if len(mc):
        frames["mission_current"] = mc
    tg = _df(
        raw.get("POSITION_TARGET_GLOBAL_INT", []),
        {"lat": "lat_int", "lon": "lon_int", "alt": "alt"},
        {"lat": 1e-7, "lon": 1e-7},
    )
    if len(tg):
        frames["targets"] = tg
    st = raw.get("STATUSTEXT", [])
    if st:
        frames["statustext"] = pd.DataFrame(
            {"severity": [r["severity"] for r in st], "text": [r["text"] for r in st]},
            index=pd.Index([r["_t"] for r in st], name="t_s"),
        )
    return frames


def _tlog_mission_rows(raw: dict[str, list[dict]]) -> list[dict]:
    """The mission items of the last download, by sequence number.

    MISSION_ITEM and MISSION_ITEM_INT of the main mission (``mission_type`` 0); items after
    the last MISSION_COUNT win, and those beyond its count are dropped.
    """
    items: dict[int, dict] = {}
    for kind in ("MISSION_ITEM", "MISSION_ITEM_INT"):
        scale = 1e-7 if kind.endswith("_INT") else 1.0
        for r in raw.get(kind, []):
            if r.get("mission_type", 0) != 0:
                continue
            items[int(r["seq"])] = {
                "seq": int(r["seq"]),
                "command": int(r["command"]),
                "frame": int(r["frame"]),
                "lat": r["x"] * scale,
                "lon": r["y"] * scale,
                "alt": float(r["z"]),
                **{f"param{k}": float(r[f"param{k}"]) for k in range(1, 5)},
                "_t": r["_t"],
            }
    mcount = raw.get("MISSION_COUNT", [])
    if mcount and items:
        nmax = int(mcount[-1]["count"])
        items = {k: v for k, v in items.items() if k < nmax}
    return [items[k] for k in sorted(items)]


def _tlog_modes(
    mavutil: Any, raw: dict[str, list[dict]], frames: dict[str, pd.DataFrame]
) -> pd.DataFrame:
    """Flight-mode intervals from the autopilot's HEARTBEAT ``custom_mode``.

    Mode names follow the vehicle type of the first HEARTBEAT; the last interval ends at
    the last time in ``frames``.
    """
    hb = raw.get("HEARTBEAT", [])
    t_end = max((float(f.index.max()) for f in frames.values() if len(f)), default=0.0)
    if hb:
        mav_type = int(hb[0].get("type", 1))
        times = np.asarray([r["_t"] for r in hb])
        nums = np.asarray([int(r["custom_mode"]) for r in hb])
        names = [_plane_mode_name(mavutil, n, mav_type) for n in nums]
        return _mode_intervals(times, nums, names, t_end)
    return _mode_intervals(np.array([]), np.array([]), [], t_end)


def _build_tlog(
    p: Path,
    raw: dict[str, list[dict]],
    counts: Counter,
    notes: list[str],
    servo_functions: Mapping[int, int | str] | None,
    throws_deg: Mapping[str, float] | float | None,
    home: tuple[float, float, float] | None,
) -> FlightLog:
    mavutil = _mavutil()
    frames = _tlog_motion_frames(raw)
    frames.update(_tlog_aux_frames(raw))
    params: dict[str, float] = {}
    for r in raw.get("PARAM_VALUE", []):
        params[str(r["param_id"])] = float(r["param_value"])
    mission_rows = _tlog_mission_rows(raw)
    home_cands = []
    hp = raw.get("HOME_POSITION", [])
    if hp:
        r = hp[-1]
        home_cands.append(
            (
                "HOME_POSITION",
                (r["latitude"] * 1e-7, r["longitude"] * 1e-7, r["altitude"] * 1e-3),
            )
        )
    modes = _tlog_modes(mavutil, raw, frames)
    return _finish(
        p,
        frames,
        params,
        mission_rows,
        home_cands,
        home,
        counts,
        notes,
        servo_functions,
        throws_deg,
        modes,
        None,
        "MISSION_ITEM" if mission_rows else "none",
    )


def _agl(ter: pd.DataFrame, rng: pd.DataFrame) -> dict[str, pd.DataFrame]:
    if len(ter):
        agl = ter.copy()
        agl["agl"] = agl["terrain"]
        if len(rng):
            agl["rangefinder"] = np.interp(agl.index, rng.index, rng["rangefinder"])
        agl["source"] = "terrain"
        return {"agl": agl}
    if len(rng):
        agl = rng.copy()
        agl["agl"] = agl["rangefinder"]
        agl["source"] = "rangefinder"
        return {"agl": agl}
    return {}


def _dataflash_attitude(
    p: Path, raw: dict[str, list[dict]], notes: list[str]
) -> dict[str, pd.DataFrame]:
    """The attitude frame (rad, yaw wrapped to +-pi) with body and Euler rates.

    Body rates come from the first IMU's gyro, interpolated on the ATT times; without IMU
    messages they are derived by differentiating ATT (with a note).
    """
    d2r = math.pi / 180.0
    att = _df(
        raw.get("ATT", []),
        {"roll": "Roll", "pitch": "Pitch", "yaw": "Yaw"},
        {"roll": d2r, "pitch": d2r, "yaw": d2r},
    )
    if not len(att):
        return {}
    att["yaw"] = (att["yaw"] + math.pi) % (2 * math.pi) - math.pi
    imu = _df(_instance0(raw.get("IMU", [])), {"p": "GyrX", "q": "GyrY", "r": "GyrZ"})
    if len(imu) > 1:
        for new, old in (
            ("rollspeed", "p"),
            ("pitchspeed", "q"),
            ("yawspeed", "r"),
        ):
            att[new] = np.interp(att.index, imu.index, imu[old])
    else:
        notes.append(f"{p.name}: no IMU messages; body rates derived by differentiating ATT")
        att = _body_rates_from_angles(att)
    return {"attitude": _euler_rates(att)}


def _dataflash_position_speed(raw: dict[str, list[dict]]) -> dict[str, pd.DataFrame]:
    """The position, groundspeed and airspeed frames.

    Position from POS, else the first GPS (3D fixes when there are any); groundspeed from
    that GPS; airspeed from the first ARSP sensor, else CTUN.
    """
    frames: dict[str, pd.DataFrame] = {}
    pos = _df(
        raw.get("POS", []),
        {"lat": "Lat", "lon": "Lng", "alt": "Alt", "relative_alt": "RelHomeAlt"},
    )
    gps = _df(
        _instance0(raw.get("GPS", [])),
        {
            "lat": "Lat",
            "lon": "Lng",
            "alt": "Alt",
            "groundspeed": "Spd",
            "course_deg": "GCrs",
            "status": "Status",
        },
    )
    if len(gps):
        gps = gps[gps["status"] >= 3] if (gps["status"] >= 3).any() else gps
    if len(pos):
        frames["position"] = pos
    elif len(gps):
        frames["position"] = gps[["lat", "lon", "alt"]].copy()
    if len(gps):
        frames["groundspeed"] = gps[["groundspeed"]].copy()
    arsp = _df(_instance0(raw.get("ARSP", [])), {"airspeed": "Airspeed"})
    if not len(arsp):
        arsp = _df(raw.get("CTUN", []), {"airspeed": "Aspd"})
    if len(arsp):
        frames["airspeed"] = arsp
    return frames


def _dataflash_aux_frames(raw: dict[str, list[dict]]) -> dict[str, pd.DataFrame]:
    """The height above ground, servo, sideslip, navigation and text frames.

    From TERR / the first RFND, RCOU (every ``C<n>`` channel of the first message), AOA (to
    rad), NTUN and MSG (severity 6); a frame without rows is left out.
    """
    frames: dict[str, pd.DataFrame] = {}
    ter = _df(raw.get("TERR", []), {"terrain": "CHeight", "terrain_height": "TerrH"})
    rng = _df(_instance0(raw.get("RFND", []), "Instance"), {"rangefinder": "Dist"})
    frames.update(_agl(ter, rng))
    rcou = raw.get("RCOU", [])
    if rcou:
        ncols = max(int(k[1:]) for k in rcou[0] if k.startswith("C") and k[1:].isdigit())
        frames["servos"] = _df(rcou, {f"servo{i}": f"C{i}" for i in range(1, ncols + 1)})
    d2r = math.pi / 180.0
    aoa = _df(raw.get("AOA", []), {"aoa": "AOA", "ssa": "SSA"}, {"aoa": d2r, "ssa": d2r})
    if len(aoa):
        frames["sideslip"] = aoa
    nt = _df(
        raw.get("NTUN", []),
        {
            "wp_dist": "Dist",
            "target_bearing": "TBrg",
            "nav_bearing": "NavBrg",
            "xtrack_error": "XT",
        },
    )
    if len(nt):
        frames["nav"] = nt
    msgs = raw.get("MSG", [])
    if msgs:
        frames["statustext"] = pd.DataFrame(
            {"severity": 6, "text": [r["Message"] for r in msgs]},
            index=pd.Index([r["_t"] for r in msgs], name="t_s"),
        )
    return frames


def _dataflash_firmware(raw: dict[str, list[dict]]) -> str | None:
    """The firmware string: the last VER ``FWS``, else the first MSG naming a firmware."""
    firmware = None
    for r in raw.get("VER", []):
        firmware = str(r.get("FWS") or "") or None
    if firmware is None:
        for r in raw.get("MSG", []):
            text = str(r["Message"])
            if text.startswith(
                ("ArduPlane", "ArduCopter", "ArduRover", "ArduSub", "Rover", "Blimp")
            ):
                firmware = text
                break
    return firmware


def _dataflash_mission_rows(raw: dict[str, list[dict]]) -> list[dict]:
    """The mission items from CMD, by sequence number (the last of each number wins)."""
    items: dict[int, dict] = {}
    for r in raw.get("CMD", []):
        items[int(r["CNum"])] = {
            "seq": int(r["CNum"]),
            "command": int(r["CId"]),
            "frame": int(r.get("Frame", 0)),
            "lat": float(r["Lat"]),
            "lon": float(r["Lng"]),
            "alt": float(r["Alt"]),
            **{f"param{k}": float(r[f"Prm{k}"]) for k in range(1, 5)},
            "_t": r["_t"],
        }
    return [items[k] for k in sorted(items)]


def _dataflash_modes(
    p: Path,
    mavutil: Any,
    raw: dict[str, list[dict]],
    frames: dict[str, pd.DataFrame],
    firmware: str | None,
    notes: list[str],
) -> pd.DataFrame:
    """Flight-mode intervals from MODE, named as ArduPlane modes.

    Notes when the firmware is known not to be ArduPlane; the last interval ends at the
    last time in ``frames``.
    """
    t_end = max((float(f.index.max()) for f in frames.values() if len(f)), default=0.0)
    md = raw.get("MODE", [])
    times = np.asarray([r["_t"] for r in md])
    nums = np.asarray([int(r.get("ModeNum", r.get("Mode", 0))) for r in md])
    names = [_plane_mode_name(mavutil, n) for n in nums]
    if firmware is not None and not firmware.startswith("ArduPlane"):
        notes.append(
            f"{p.name}: firmware {firmware!r} is not ArduPlane; mode names assume ArduPlane"
        )
    return _mode_intervals(times, nums, names, t_end)


def _build_dataflash(
    p: Path,
    raw: dict[str, list[dict]],
    counts: Counter,
    notes: list[str],
    servo_functions: Mapping[int, int | str] | None,
    throws_deg: Mapping[str, float] | float | None,
    home: tuple[float, float, float] | None,
) -> FlightLog:
    mavutil = _mavutil()
    frames = _dataflash_attitude(p, raw, notes)
    frames.update(_dataflash_position_speed(raw))
    frames.update(_dataflash_aux_frames(raw))
    firmware = _dataflash_firmware(raw)
    params: dict[str, float] = {}
    for r in raw.get("PARM", []):
        params[str(r["Name"])] = float(r["Value"])
    mission_rows = _dataflash_mission_rows(raw)
    home_cands = []
    org = [r for r in raw.get("ORGN", []) if int(r.get("Type", 0)) == 1]
    if org:
        r = org[-1]
        home_cands.append(("ORGN (AHRS home)", (float(r["Lat"]), float(r["Lng"]), float(r["Alt"]))))
    modes = _dataflash_modes(p, mavutil, raw, frames, firmware, notes)
    return _finish(
        p,
        frames,
        params,
        mission_rows,
        home_cands,
        home,
        counts,
        notes,
        servo_functions,
        throws_deg,
        modes,
        firmware,
        "CMD" if mission_rows else "none",
    )
