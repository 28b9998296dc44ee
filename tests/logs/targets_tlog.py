"""A generated telemetry log without a mission (a stand-in for the GPL CanberraUAV Porter log).

The aircraft is flown by wingslevel's own closed loop (AOTC round a 500 m x 300 m rectangle,
3 m/s crosswind, light gusts) and written with pymavlink's encoders, with the features of
the Porter log the loader has to handle:

- pre-3.8 servo parameters: ``RCn_MIN/TRIM/MAX/REV`` and ``RCMAP_*`` (no ``SERVOn_*``),
  output 1 reversed (``RC1_REV = -1``) with an asymmetric range; some parameters sent twice
  (a GCS re-request), so there are more PARAM_VALUE messages than names;
- the flight-mode sequence FBWA -> MANUAL -> AUTO in the autopilot's HEARTBEAT, with a GCS
  HEARTBEAT (type 6) interleaved that must not count;
- GCS time stamps that run 4.5 times faster than the boot clock (a replayed stream): the
  time base must come from ``time_boot_ms``;
- ATTITUDE at 2 Hz, SERVO_OUTPUT_RAW at 1 Hz, HOME_POSITION, RANGEFINDER (AGL);
- no MISSION_ITEM: the waypoints are only in POSITION_TARGET_GLOBAL_INT and MISSION_CURRENT
  (target numbers 3..6), with NAV_CONTROLLER_OUTPUT's left-positive ``xtrack_error``.

:func:`write_targets_tlog` returns what it wrote (counts, parameters, mode times, the
waypoints and the commanded surfaces), so tests compare the loader with the writer.
"""

from __future__ import annotations

import math
import struct
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
from tlog_flight import active_waypoint, attitude_and_position, fly_polygon, latlon

HOME = (-35.3632, 149.1652, 585.0)
RECT = [(0.0, 0.0), (500.0, 0.0), (500.0, 300.0), (0.0, 300.0)]  # MISSION_CURRENT 3..6
AGL_M = 120.0
BOOT0 = 70.0  # boot clock of the first sample, s
GCS_SPEEDUP = 4.5
THROW = math.radians(45.0)
# output: (MIN, TRIM, MAX, REV)
RC = {1: (1211, 1518, 1825, -1), 2: (1144, 1489, 1840, 1), 3: (1100, 1100, 1900, 1)}
RC |= {4: (1035, 1495, 1955, 1)}
PARAMS = {
    "KFF_RDDRMIX": 0.3,
    "RLL2SRV_P": 2.1,
    "RLL2SRV_I": 0.4,
    "RLL2SRV_D": 0.146,
    "NAVL1_PERIOD": 15.0,
    "WP_RADIUS": 150.0,
    "LIM_ROLL_CD": 4500.0,
    "RCMAP_ROLL": 1.0,
    "RCMAP_PITCH": 2.0,
    "RCMAP_THROTTLE": 3.0,
    "RCMAP_YAW": 4.0,
}
for _ch, (_lo, _tr, _hi, _rev) in RC.items():
    PARAMS |= {f"RC{_ch}_MIN": _lo, f"RC{_ch}_TRIM": _tr, f"RC{_ch}_MAX": _hi}
    PARAMS |= {f"RC{_ch}_REV": float(_rev)}
RESENT = ("RLL2SRV_P", "RC1_REV", "WP_RADIUS")
# (mode name, ArduPlane custom mode, start as a fraction of the flight)
MODES = (("FBWA", 5, 0.0), ("MANUAL", 0, 0.3), ("AUTO", 10, 0.55))


def pwm_of(x: float, ch: int) -> int:
    """PWM of a normalised output x in [-1, 1] on output ch (RCn_REV = -1 flips it)."""
    lo, tr, hi, rev = RC[ch]
    x = max(-1.0, min(1.0, x)) * rev
    return round(tr + x * (hi - tr) if x >= 0 else tr + x * (tr - lo))


def write_targets_tlog(path: Path, seconds: float = 420.0, seed: int = 4) -> dict[str, Any]:
    """Fly the rectangle and write the log; return what was written."""
    from pymavlink.dialects.v20 import ardupilotmega as mav2

    r = fly_polygon(RECT, 90.0, AGL_M, seconds, seed, 50)
    mav = mav2.MAVLink(None, srcSystem=1, srcComponent=1)
    gcs = mav2.MAVLink(None, srcSystem=255, srcComponent=190)
    out: list[bytes] = []
    counts: Counter = Counter()
    span = float(r.t[-1] - r.t[0])

    def add(tb: float, msg: Any, link: Any = mav) -> None:
        stamp = 1.5e9 + (tb - BOOT0) / GCS_SPEEDUP  # the GCS clock: a fast replay
        out.append(struct.pack(">Q", int(stamp * 1e6)) + msg.pack(link))
        counts[msg.get_type()] += 1  # every packet in the file, the GCS's included

    names = list(PARAMS) + list(RESENT)
    for k, name in enumerate(names):
        add(BOOT0, mav.param_value_encode(name.encode(), PARAMS[name], 9, len(PARAMS), k))
    add(
        BOOT0,
        mav.home_position_encode(
            round(HOME[0] * 1e7), round(HOME[1] * 1e7), round(HOME[2] * 1000), 0, 0, 0,
            [1.0, 0.0, 0.0, 0.0], 0, 0, 0,
        ),
    )  # fmt: skip
    starts = [BOOT0 + f * span for _, _, f in MODES]
    surfaces: dict[str, list[float]] = {"t": [], "aileron": [], "servo1": []}
    last_hb = -math.inf
    first_beat: dict[str, float] = {}
    for i, t in enumerate(r.t):
        tb = BOOT0 + float(t - r.t[0])
        ms = round(tb * 1000)
        k = max(j for j, s in enumerate(starts) if tb >= s)
        mode, custom, _ = MODES[k]
        if tb - last_hb >= 1.0:
            add(tb, mav.heartbeat_encode(1, 3, 1 | 16 | 128, custom, 4, 3))
            first_beat.setdefault(mode, tb)
            add(tb, gcs.heartbeat_encode(6, 8, 0, 0, 0, 3), link=gcs)  # the GCS's own
            last_hb = tb
        msgs, (n, e, d), _ = attitude_and_position(mav, r, i, ms, HOME)
        for msg in msgs:
            add(tb, msg)
        add(tb, mav.rangefinder_encode(-d, 0.0))
        if i % 2 == 0:  # servos at 1 Hz
            de, da, dr, dt_ = (float(v) for v in r.inputs[i])
            raw = [pwm_of(da / THROW, 1), pwm_of(de / THROW, 2), pwm_of(2 * dt_ - 1, 3)]
            raw += [pwm_of(dr / THROW, 4)] + [0] * 12
            add(tb, mav.servo_output_raw_encode(round(tb * 1e6) & 0xFFFFFFFF, 0, *raw))
            surfaces["t"].append(tb)
            surfaces["aileron"].append(da)
            surfaces["servo1"].append(raw[0])
        target, nav = active_waypoint(mav, RECT, int(r.segment[i]), n, e)
        add(tb, mav.mission_current_encode(3 + target))
        tl = latlon(HOME, *RECT[target]) if mode == "AUTO" else (0.0, 0.0)
        add(
            tb,
            mav.position_target_global_int_encode(
                ms, 6, 0b110111111000, round(tl[0] * 1e7), round(tl[1] * 1e7),
                AGL_M + HOME[2], 0, 0, 0, 0, 0, 0, 0, 0,
            ),
        )  # fmt: skip
        add(tb, nav)
    Path(path).write_bytes(b"".join(out))
    return {
        "counts": dict(counts),
        "boot_span_s": span,
        "mode_starts": dict(zip([m for m, _, _ in MODES], starts, strict=True)),
        "first_beat": first_beat,  # the first HEARTBEAT sent in each mode
        "end_s": BOOT0 + span,
        "waypoints": {3 + k: latlon(HOME, n, e) for k, (n, e) in enumerate(RECT)},
        "surfaces": {k: np.asarray(v) for k, v in surfaces.items()},
        "agl_max": float(-r.state[:, 2].min()),
    }
