"""Synthetic telemetry logs with known truth, written as real ``.tlog`` files by pymavlink.

:func:`simulate_lateral` integrates the two linear models (eq:gen51 and its roll analogue)
with rudder and aileron excited independently by multisines; :func:`write_tlog` writes
MAVLink 2 ATTITUDE, SERVO_OUTPUT_RAW, GLOBAL_POSITION_INT, VFR_HUD, HEARTBEAT (AUTO) and
PARAM_VALUE (SERVOn_FUNCTION/MIN/TRIM/MAX/REVERSED, so the loader's mapping is exercised)
with sensor noise and PWM quantization.
"""

from __future__ import annotations

import math
import os
import struct
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ._errors import ParameterError
from ._geo import to_latlon
from .servo import DEFAULT_THROW_DEG, ServoChannel, function_name

AEROSONDE = {
    "a_psi1": 1.22765,
    "a_psi2": -24.8813,
    "a_phi1": 22.6289,
    "a_phi2": 130.884,
}
"""Aerosonde lateral coefficients (the paper's / Beard & McLain's values)."""

DEFAULT_SERVOS: dict[int, tuple[int, float, float, float, int]] = {
    # channel: (function, MIN, TRIM, MAX, REVERSED)
    1: (4, 1000.0, 1520.0, 2000.0, 0),
    2: (19, 1100.0, 1500.0, 1900.0, 0),
    3: (70, 1000.0, 1000.0, 2000.0, 0),
    4: (21, 1100.0, 1480.0, 1900.0, 1),
}


@dataclass(frozen=True)
class Noise:
    """Sensor noise standard deviations (white, Gaussian)."""

    rate_rad_s: float = 0.005
    angle_rad: float = 0.002
    position_m: float = 0.3
    airspeed_m_s: float = 0.2


def _multisine(
    t: np.ndarray,
    f_lo: float,
    f_hi: float,
    n: int,
    std: float,
    rng: np.random.Generator,
) -> np.ndarray:
    freqs = np.geomspace(f_lo, f_hi, n) * rng.uniform(0.97, 1.03, n)
    phases = rng.uniform(0.0, 2.0 * math.pi, n)
    x = np.sum(np.sin(2.0 * math.pi * freqs[:, None] * t[None, :] + phases[:, None]), axis=0)
    return x * (std / (np.std(x) or 1.0))


def simulate_lateral(
    duration_s: float = 120.0,
    fs_hz: float = 50.0,
    *,
    a_psi1: float = AEROSONDE["a_psi1"],
    a_psi2: float = AEROSONDE["a_psi2"],
    a_phi1: float = AEROSONDE["a_phi1"],
    a_phi2: float = AEROSONDE["a_phi2"],
    d_psi: float = 0.02,
    rudder_std: float = 0.03,
    aileron_std: float = 0.02,
    airspeed: float = 22.0,
    seed: int = 0,
) -> pd.DataFrame:
    """Simulate the linear yaw and roll models with independent multisine inputs.

    Integration is exact for piecewise-linear inputs on a 1 kHz grid; the result is
    sampled at ``fs_hz`` (truth, no noise).

    Parameters
    ----------
    duration_s, fs_hz : float
        Record length and output rate.
    a_psi1, a_psi2, a_phi1, a_phi2 : float
        Model coefficients (default Aerosonde).
    d_psi : float
        Constant yaw disturbance (rad/s^2).
    rudder_std, aileron_std : float
        Input standard deviations (rad).
    airspeed : float
        Speed for the ground track (m/s, no wind).
    seed : int
        Random seed (phases, frequencies).

    Returns
    -------
    DataFrame
        Indexed by ``t_s`` (0-based): ``phi``, ``psi``, ``phi_dot``, ``psi_dot``,
        ``aileron``, ``rudder``, ``n``, ``e``, ``airspeed``.
    """
    if duration_s <= 0 or fs_hz <= 0:
        raise ParameterError("duration_s and fs_hz must be positive")
    rng = np.random.default_rng(seed)
    dt = 1e-3
    tf = np.arange(0.0, duration_s + dt / 2, dt)
    dr = _multisine(tf, 0.05, 3.0, 14, rudder_std, rng)
    da = _multisine(tf, 0.15, 6.0, 14, aileron_std, rng)

    def integrate(a1: float, a2: float, u: np.ndarray, d: float) -> np.ndarray:
        x = np.zeros_like(u)
        ea = math.exp(-a1 * dt)
        g0 = (1.0 - ea) / a1  # response to a constant over the step
        g1 = (dt - g0) / (a1 * dt)  # extra weight of the input slope (first-order hold)
        for k in range(u.size - 1):
            uk = a2 * u[k] + d
            slope = a2 * (u[k + 1] - u[k])
            x[k + 1] = ea * x[k] + g0 * uk + g1 * slope
        return x

    psi_dot = integrate(a_psi1, a_psi2, dr, d_psi)
    phi_dot = integrate(a_phi1, a_phi2, da, 0.0)
    psi = np.concatenate([[0.0], np.cumsum(0.5 * (psi_dot[1:] + psi_dot[:-1]) * dt)])
    phi = np.concatenate([[0.0], np.cumsum(0.5 * (phi_dot[1:] + phi_dot[:-1]) * dt)])
    n = np.concatenate([[0.0], np.cumsum(airspeed * np.cos(psi[:-1]) * dt)])
    e = np.concatenate([[0.0], np.cumsum(airspeed * np.sin(psi[:-1]) * dt)])
    step = round(1.0 / (fs_hz * dt))
    sl = slice(0, None, step)
    return pd.DataFrame(
        {
            "phi": phi[sl],
            "psi": psi[sl],
            "phi_dot": phi_dot[sl],
            "psi_dot": psi_dot[sl],
            "aileron": da[sl],
            "rudder": dr[sl],
            "n": n[sl],
            "e": e[sl],
            "airspeed": np.full(tf[sl].size, airspeed),
        },
        index=pd.Index(tf[sl], name="t_s"),
    )


def _channels(
    servos: Mapping[int, tuple[int, float, float, float, int]],
) -> dict[str, ServoChannel]:
    out = {}
    for ch, (fn, lo, trim, hi, rev) in servos.items():
        c = ServoChannel(ch, fn, function_name(fn), lo, trim, hi, bool(rev), "SERVOn")
        out[c.name] = c
    return out


def write_tlog(
    path: str | os.PathLike[str],
    truth: pd.DataFrame,
    *,
    noise: Noise | None = None,
    home: tuple[float, float, float] = (-35.3632, 149.1652, 584.0),
    relative_alt: float = 100.0,
    boot_offset_s: float = 100.0,
    gcs_time_scale: float = 0.5,
    throws_deg: float = DEFAULT_THROW_DEG,
    servos: Mapping[int, tuple[int, float, float, float, int]] | None = None,
    position_rate_hz: float = 10.0,
    seed: int = 1,
) -> None:
    """Write ``truth`` (from :func:`simulate_lateral`) as a MAVLink 2 telemetry log.

    Parameters
    ----------
    path : path-like
        Output ``.tlog``.
    truth : DataFrame
        Indexed by time (s) with ``phi``, ``psi``, ``phi_dot``, ``psi_dot``, ``aileron``,
        ``rudder``, ``n``, ``e``, ``airspeed``.
    noise : Noise, optional
        Sensor noise (default :class:`Noise`).
    home : tuple
        Home lat, lon (deg), alt (m AMSL).
    relative_alt : float
        Flight height above home (m).
    boot_offset_s : float
        Boot clock at the first sample.
    gcs_time_scale : float
        The GCS ``_timestamp`` advances this much per boot-clock second (not 1, so a loader
        that used it would get the time base wrong, as with the Porter log).
    throws_deg : float
        Deflection at full PWM deflection.
    servos : mapping, optional
        Channel -> (function, MIN, TRIM, MAX, REVERSED); default :data:`DEFAULT_SERVOS`
        (rudder on 4, reversed).
    position_rate_hz : float
        Rate of GLOBAL_POSITION_INT and VFR_HUD.
    seed : int
        Noise seed.
    """
    from pymavlink.dialects.v20 import ardupilotmega as mav2

    noise = noise or Noise()
    servos = dict(servos or DEFAULT_SERVOS)
    chans = _channels(servos)
    rng = np.random.default_rng(seed)
    mav = mav2.MAVLink(None, srcSystem=1, srcComponent=1)
    t = truth.index.to_numpy(dtype=float)
    tb = t - t[0] + boot_offset_s
    gcs0 = 1_600_000_000.0
    throw = math.radians(throws_deg)
    m = t.size
    phi = truth["phi"].to_numpy() + rng.normal(0, noise.angle_rad, m)
    psi_true = truth["psi"].to_numpy()
    yaw = (psi_true + rng.normal(0, noise.angle_rad, m) + math.pi) % (2 * math.pi) - math.pi
    pitch = rng.normal(0, noise.angle_rad, m)
    # body rates from Euler rates (theta = 0): p = phi_dot, q = psi_dot sin phi, r = psi_dot cos phi
    phi_t = truth["phi"].to_numpy()
    p = truth["phi_dot"].to_numpy() + rng.normal(0, noise.rate_rad_s, m)
    q = truth["psi_dot"].to_numpy() * np.sin(phi_t) + rng.normal(0, noise.rate_rad_s, m)
    r = truth["psi_dot"].to_numpy() * np.cos(phi_t) + rng.normal(0, noise.rate_rad_s, m)
    pwm = {}
    for name, col in (("aileron", "aileron"), ("rudder", "rudder")):
        pwm[chans[name].channel] = np.rint(
            chans[name].from_normalized(truth[col].to_numpy() / throw)
        )
    pwm[chans["elevator"].channel] = np.full(m, chans["elevator"].pwm_trim)
    pwm[chans["throttle"].channel] = np.rint(np.full(m, chans["throttle"].from_normalized(0.6)))
    lat, lon = to_latlon(
        truth["n"].to_numpy() + rng.normal(0, noise.position_m, m),
        truth["e"].to_numpy() + rng.normal(0, noise.position_m, m),
        home[0],
        home[1],
    )
    va = truth["airspeed"].to_numpy()
    vn = va * np.cos(psi_true)
    ve = va * np.sin(psi_true)
    pos_every = max(1, round((1.0 / position_rate_hz) / np.median(np.diff(t))))

    records: list[tuple[float, bytes]] = []

    def add(tboot: float, msg: object) -> None:
        records.append((gcs0 + gcs_time_scale * tboot, msg.pack(mav)))  # type: ignore[attr-defined]

    # parameters first (as a GCS download would give them)
    pnames = []
    for ch, (fn, lo, trim, hi, rev) in servos.items():
        pnames += [
            (f"SERVO{ch}_FUNCTION", fn),
            (f"SERVO{ch}_MIN", lo),
            (f"SERVO{ch}_TRIM", trim),
            (f"SERVO{ch}_MAX", hi),
            (f"SERVO{ch}_REVERSED", rev),
        ]
    for k, (name, val) in enumerate(pnames):
        add(tb[0], mav.param_value_encode(name.encode(), float(val), 4, len(pnames), k))
    next_hb = tb[0]
    for i in range(m):
        if tb[i] >= next_hb:
            add(tb[i], mav.heartbeat_encode(1, 3, 217, 10, 4, 3))  # fixed wing, ArduPilot, AUTO
            next_hb += 1.0
        ms = round(tb[i] * 1000)
        add(tb[i], mav.attitude_encode(ms, phi[i], pitch[i], yaw[i], p[i], q[i], r[i]))
        raw = [0] * 16
        for ch, v in pwm.items():
            raw[ch - 1] = int(v[i])
        add(
            tb[i],
            mav.servo_output_raw_encode(round(tb[i] * 1e6) & 0xFFFFFFFF, 0, *raw),
        )
        if i % pos_every == 0:
            add(
                tb[i],
                mav.global_position_int_encode(
                    ms,
                    round(lat[i] * 1e7),
                    round(lon[i] * 1e7),
                    round((home[2] + relative_alt) * 1000),
                    round(relative_alt * 1000),
                    round(vn[i] * 100),
                    round(ve[i] * 100),
                    0,
                    round((math.degrees(psi_true[i]) % 360) * 100),
                ),
            )
            add(
                tb[i],
                mav.vfr_hud_encode(
                    float(va[i] + rng.normal(0, noise.airspeed_m_s)),
                    float(va[i]),
                    int(math.degrees(psi_true[i]) % 360),
                    60,
                    float(home[2] + relative_alt),
                    0.0,
                ),
            )
    with open(path, "wb") as f:
        for ts, buf in records:
            f.write(struct.pack(">Q", int(ts * 1e6)))
            f.write(buf)
