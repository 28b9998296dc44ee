"""What the generated telemetry logs share (``mission_tlog``, ``targets_tlog``).

The aircraft is flown by wingslevel's own closed loop (the Aerosonde, AOTC, round a closed
polygon of waypoints with fillets, 3 m/s crosswind, light gusts); each recorded sample is
written as a GCS would log it: ATTITUDE and GLOBAL_POSITION_INT from the state, and the
active waypoint with ArduPilot's left-positive cross-track error (NAV_CONTROLLER_OUTPUT),
computed from the polygon's geometry. Positions are flat-earth offsets from the log's home.
"""

from __future__ import annotations

import math
from typing import Any

_R_EARTH = 6_378_137.0


def latlon(home: tuple[float, float, float], n: float, e: float) -> tuple[float, float]:
    """Flat-earth offset (n, e) m from ``home`` (spherical, equatorial radius)."""
    lat = home[0] + math.degrees(n / _R_EARTH)
    lon = home[1] + math.degrees(e / (_R_EARTH * math.cos(math.radians(home[0]))))
    return lat, lon


def fly_polygon(
    corners: list[tuple[float, float]],
    fillet_radius_m: float,
    agl_m: float,
    seconds: float,
    seed: int,
    record_every: int,
) -> Any:
    """AOTC round ``corners`` (repeated) in 3 m/s from the west with light gusts."""
    import wingslevel as wl

    plan = wl.plans.waypoints(
        corners, fillet_radius_m=fillet_radius_m, altitude_m=agl_m, repeat=True
    )
    wind = wl.Wind((0.0, 3.0, 0.0), "light", seed=seed)
    ac = wl.Aircraft.preset("aerosonde")
    return wl.Simulator(ac, wl.autopilots.aotc(), plan, wind).run(
        seconds, until_plan_end=False, record_every=record_every
    )


def attitude_and_position(
    mav: Any, r: Any, i: int, ms: int, home: tuple[float, float, float]
) -> tuple[list[Any], tuple[float, float, float], tuple[float, float]]:
    """ATTITUDE and GLOBAL_POSITION_INT of sample ``i``; its (n, e, d) and (lat, lon)."""
    phi, theta, psi = (float(v) for v in r.euler[i])
    p, q, rr = (float(v) for v in r.state[i, 10:13])
    n, e, d = (float(v) for v in r.state[i, :3])
    lat, lon = latlon(home, n, e)
    vn, ve = float(r.va[i] * math.cos(r.chi[i])), float(r.va[i] * math.sin(r.chi[i]))
    msgs = [
        mav.attitude_encode(ms, phi, theta, psi, p, q, rr),
        mav.global_position_int_encode(
            ms, round(lat * 1e7), round(lon * 1e7), round((home[2] - d) * 1000),
            round(-d * 1000), round(vn * 100), round(ve * 100), 0,
            round((math.degrees(r.chi[i]) % 360) * 100),
        ),
    ]  # fmt: skip
    return msgs, (n, e, d), (lat, lon)


def active_waypoint(
    mav: Any, corners: list[tuple[float, float]], segment: int, n: float, e: float
) -> tuple[int, Any]:
    """The corner flown to on ``segment`` and its NAV_CONTROLLER_OUTPUT at (n, e).

    A line ``k = 2j`` flies to corner ``j + 1``, its fillet to ``j + 2``; the cross-track
    error is ArduPilot's (left of the leg positive).
    """
    count = len(corners)
    target = (segment // 2 + 1 + segment % 2) % count
    (an, ae), (bn, be) = corners[(target - 1) % count], corners[target]
    chi = math.atan2(be - ae, bn - an)
    right = -(n - an) * math.sin(chi) + (e - ae) * math.cos(chi)
    dist = math.hypot(bn - n, be - e)
    msg = mav.nav_controller_output_encode(
        0.0, 0.0, 0, round(math.degrees(chi)) % 360, min(round(dist), 65535),
        0.0, 0.0, float(-right),
    )  # fmt: skip
    return target, msg
