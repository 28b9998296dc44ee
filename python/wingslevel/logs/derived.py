"""Frames derived from logged signals, the same for every log format.

Euler rates from body rates (eq:gen4), body rates differentiated from the angles when no
rates were logged, and flight-mode intervals from the mode changes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd


def _euler_rates(att: pd.DataFrame) -> pd.DataFrame:
    """Add phi_dot, theta_dot, psi_dot (eq:gen4) from body rates p, q, r."""
    phi, th = att["roll"].to_numpy(), att["pitch"].to_numpy()
    p, q, r = (att[c].to_numpy() for c in ("rollspeed", "pitchspeed", "yawspeed"))
    cth = np.cos(th)
    cth = np.where(np.abs(cth) < 1e-6, 1e-6, cth)
    att["phi_dot"] = p + (q * np.sin(phi) + r * np.cos(phi)) * np.sin(th) / cth
    att["theta_dot"] = q * np.cos(phi) - r * np.sin(phi)
    att["psi_dot"] = (q * np.sin(phi) + r * np.cos(phi)) / cth
    return att


def _body_rates_from_angles(att: pd.DataFrame) -> pd.DataFrame:
    t = att.index.to_numpy(dtype=float)
    phi = att["roll"].to_numpy()
    th = att["pitch"].to_numpy()
    psi = np.unwrap(att["yaw"].to_numpy())
    if t.size < 3:
        for c in ("rollspeed", "pitchspeed", "yawspeed"):
            att[c] = np.nan
        return att
    dphi, dth, dpsi = (np.gradient(x, t) for x in (phi, th, psi))
    att["rollspeed"] = dphi - dpsi * np.sin(th)
    att["pitchspeed"] = dth * np.cos(phi) + dpsi * np.sin(phi) * np.cos(th)
    att["yawspeed"] = -dth * np.sin(phi) + dpsi * np.cos(phi) * np.cos(th)
    return att


def _mode_intervals(
    times: np.ndarray, nums: np.ndarray, names: list[str], t_end: float
) -> pd.DataFrame:
    rows: list[dict[str, object]] = []
    for k in range(len(times)):
        if rows and rows[-1]["mode_num"] == nums[k]:
            continue
        if rows:
            rows[-1]["end"] = float(times[k])
        rows.append(
            {
                "start": float(times[k]),
                "end": t_end,
                "mode": names[k],
                "mode_num": int(nums[k]),
            }
        )
    return pd.DataFrame(rows, columns=["start", "end", "mode", "mode_num"])
