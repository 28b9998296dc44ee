"""A generated telemetry log of an AUTO racetrack mission (a stand-in for the GPL CMAC log).

The aircraft is flown by wingslevel's own closed loop (AOTC, a 390 m x 150 m racetrack
with 70 m fillets, 3 m/s crosswind, light gusts) and written with pymavlink's encoders at
3.3 Hz, as a GCS would log a telemetry stream: HEARTBEAT (fixed wing, AUTO), ATTITUDE,
GLOBAL_POSITION_INT, SERVO_OUTPUT_RAW (no SERVOn_* parameters, as in the CMAC log; output
4 is an aileron->rudder mix, 0.43 x output 1), NAV_CONTROLLER_OUTPUT (ArduPilot's
left-positive xtrack_error, computed here from the racetrack geometry), MISSION_CURRENT,
TERRAIN_REPORT (AGL), AOA_SSA and the mission (home, takeoff, four waypoints, DO_JUMP).
The message counts are returned, so tests compare the loader with what was written.
"""

from __future__ import annotations

import math
import struct
from collections import Counter
from pathlib import Path

import numpy as np
from tlog_flight import active_waypoint, attitude_and_position, fly_polygon, latlon

HOME = (-35.3629, 149.1654, 584.0)
RACETRACK = [(0.0, 0.0), (390.0, 0.0), (390.0, 150.0), (0.0, 150.0)]  # seq 2..5
AGL_M = 150.0
RATE_DIV = 30  # record every 30th 0.01 s step: 3.33 Hz


def write_mission_tlog(path: Path, seconds: float = 240.0, seed: int = 2) -> Counter:
    """Fly the racetrack and write the log; return the message counts written."""
    from pymavlink.dialects.v20 import ardupilotmega as mav2

    r = fly_polygon(RACETRACK, 70.0, AGL_M, seconds, seed, RATE_DIV)
    mav = mav2.MAVLink(None, srcSystem=1, srcComponent=1)
    rng = np.random.default_rng(seed)
    out: list[bytes] = []
    counts: Counter = Counter()
    boot0 = 1190.0

    def add(t: float, msg: object) -> None:
        out.append(struct.pack(">Q", int((1.5e9 + t) * 1e6)) + msg.pack(mav))  # type: ignore[attr-defined]
        counts[msg.get_type()] += 1  # type: ignore[attr-defined]

    # the mission, as a GCS download gives it
    items = [(0, 16, 0, *HOME[:2], 0.0, 0.0), (1, 22, 3, *HOME[:2], 50.0, 0.0)]
    for k, (n, e) in enumerate(RACETRACK):
        items.append((2 + k, 16, 3, *latlon(HOME, n, e), AGL_M, 0.0))
    items.append((6, 177, 3, 0.0, 0.0, 0.0, 2.0))  # DO_JUMP to 2
    for seq, cmd, frame, lat, lon, alt, p1 in items:
        add(boot0, mav.mission_item_encode(1, 1, seq, frame, cmd, 0, 1, p1, 0, 0, 0, lat, lon, alt))
    throw = math.radians(45.0)
    last_hb = -1.0
    for i, t in enumerate(r.t):
        tb = boot0 + float(t)
        ms = round(tb * 1000)
        if tb - last_hb >= 1.0:
            add(tb, mav.heartbeat_encode(1, 3, 217, 10, 4, 3))  # fixed wing, ArduPilot, AUTO
            last_hb = tb
        msgs, (n, e, d), (lat, lon) = attitude_and_position(mav, r, i, ms, HOME)
        for msg in msgs:
            add(tb, msg)
        de, da, _, dt_ = (float(v) for v in r.inputs[i])
        ail = 1500 + round(400 * da / throw)
        rud = 1500 + round(0.43 * (ail - 1500) + rng.normal(0, 1.0))
        raw = [ail, 1500 + round(400 * de / throw), 1100 + round(800 * dt_), rud] + [0] * 12
        add(tb, mav.servo_output_raw_encode(round(tb * 1e6) & 0xFFFFFFFF, 0, *raw))
        target, nav = active_waypoint(mav, RACETRACK, int(r.segment[i]), n, e)
        add(tb, mav.mission_current_encode(2 + target))
        add(tb, nav)
        add(tb, mav.terrain_report_encode(round(lat * 1e7), round(lon * 1e7), 0, 0.0, -d, 0, 0))
        add(
            tb,
            mav.aoa_ssa_encode(round(tb * 1e6), math.degrees(r.alpha[i]), math.degrees(r.beta[i])),
        )
    Path(path).write_bytes(b"".join(out))
    return counts
