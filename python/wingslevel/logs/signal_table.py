"""The signals of a table (a DataFrame) as the frames of a :class:`~wingslevel.logs.FlightLog`.

What ``FlightLog.from_frame`` (and :func:`~wingslevel.logs.frame.log_from_frame`) build a log
from; the signals, their units and the rules are described in :mod:`wingslevel.logs.frame`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np
import pandas as pd

from wingslevel.errors import ParameterError

from ._geo import to_local_ne
from .derived import _body_rates_from_angles, _euler_rates, _mode_intervals

SIGNAL_GROUPS: dict[str, str | None] = {
    "t": "time",
    "roll": "angle",
    "pitch": "angle",
    "yaw": "angle",
    "p": "rate",
    "q": "rate",
    "r": "rate",
    "aileron": "angle",
    "elevator": "angle",
    "rudder": "angle",
    "throttle": None,
    "airspeed": "speed",
    "groundspeed": "speed",
    "beta": "angle",
    "lat": None,
    "lon": None,
    "alt": None,
    "n": None,
    "e": None,
    "mode": None,
}
"""Canonical signal names and their unit group (``None``: fixed unit, see :mod:`wingslevel.logs.frame`)."""

UNIT_FACTORS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "rate": {"rad/s": 1.0, "deg/s": math.pi / 180.0},
    "speed": {"m/s": 1.0, "km/h": 1.0 / 3.6, "kn": 1852.0 / 3600.0},
}
"""Allowed units per group and their factor to SI (s, rad, rad/s, m/s)."""


def _resolve_columns(df: pd.DataFrame, columns: Mapping[str, str] | None) -> dict[str, str]:
    """Canonical signal -> frame column (explicit mapping first, then same-named columns)."""
    cols: dict[str, str] = {}
    for sig, col in (columns or {}).items():
        if sig not in SIGNAL_GROUPS:
            raise ParameterError(
                f"columns: unknown signal {sig!r} (known: {', '.join(SIGNAL_GROUPS)})"
            )
        if col not in df.columns:
            raise ParameterError(
                f"columns: {sig}={col!r} but the frame has no column {col!r} "
                f"(has {list(df.columns)})"
            )
        cols[sig] = col
    for sig in SIGNAL_GROUPS:
        if sig not in cols and sig in df.columns:
            cols[sig] = sig
    return cols


def _factor(sig: str, units: Mapping[str, str]) -> float:
    """SI factor of a signal (``units`` already checked by :func:`_check_units`)."""
    group = SIGNAL_GROUPS[sig]
    if group is None:
        return 1.0
    unit = units.get(sig, units.get(group))
    return 1.0 if unit is None else UNIT_FACTORS[group][unit]


def _check_units(units: Mapping[str, str]) -> None:
    for key, unit in units.items():
        if key not in SIGNAL_GROUPS and key not in UNIT_FACTORS:
            raise ParameterError(
                f"units: unknown key {key!r} (a unit group {', '.join(UNIT_FACTORS)} "
                "or a signal name)"
            )
        group = key if key in UNIT_FACTORS else SIGNAL_GROUPS[key]
        if group is None:
            raise ParameterError(f"units: {key} has a fixed unit (see wingslevel.logs.frame)")
        if unit not in UNIT_FACTORS[group]:
            raise ParameterError(
                f"units: {key}={unit!r} is not allowed (allowed: {', '.join(UNIT_FACTORS[group])})"
            )


def _signals(
    df: pd.DataFrame, cols: Mapping[str, str], units: Mapping[str, str]
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Time (s, sorted, unique) and every numeric signal in SI units on it."""
    t = np.asarray(df[cols["t"]], dtype=float) * _factor("t", units)
    if not np.all(np.isfinite(t)):
        raise ParameterError(f"column {cols['t']!r} (time) has non-finite values")
    order = np.argsort(t, kind="stable")
    t = t[order]
    keep = np.concatenate([np.diff(t) > 0, [True]])  # last of equal stamps wins
    out: dict[str, np.ndarray] = {}
    for sig, col in cols.items():
        if sig in ("t", "mode"):
            continue
        try:
            v = np.asarray(df[col], dtype=float)[order]
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"column {col!r} ({sig}) is not numeric: {exc}") from exc
        out[sig] = v[keep] * _factor(sig, units)
    if "mode" in cols:
        out["mode"] = np.asarray(df[cols["mode"]].astype(str))[order][keep]
    return t[keep], out


def _attitude(t: np.ndarray, s: dict[str, np.ndarray], notes: list[str]) -> pd.DataFrame:
    idx = pd.Index(t, name="t_s")
    att = pd.DataFrame(index=idx)
    for sig in ("roll", "pitch", "yaw"):
        if sig in s:
            att[sig] = s[sig]
        else:
            att[sig] = 0.0
            notes.append(f"no {sig} signal: taken as 0 (level flight)")
    have_rates = all(k in s for k in ("p", "r"))
    if have_rates:
        att["rollspeed"] = s["p"]
        att["pitchspeed"] = s.get("q", np.zeros_like(t))
        att["yawspeed"] = s["r"]
    else:
        notes.append("no body rates p/r: derived by differentiating the angles")
        att = _body_rates_from_angles(att)
    return _euler_rates(att)


def _position(
    t: np.ndarray,
    s: dict[str, np.ndarray],
    home: tuple[float, float, float] | None,
) -> tuple[pd.DataFrame | None, tuple[float, float, float] | None, str]:
    idx = pd.Index(t, name="t_s")
    if "lat" in s and "lon" in s:
        pos = pd.DataFrame({"lat": s["lat"], "lon": s["lon"]}, index=idx)
        pos["alt"] = s.get("alt", np.zeros_like(t))
        ok = np.isfinite(pos["lat"]) & np.isfinite(pos["lon"])
        if home is None and ok.any():
            r = pos[ok].iloc[0]
            home, source = (float(r["lat"]), float(r["lon"]), float(r["alt"])), "first position"
        else:
            source = "user" if home is not None else "none"
        if home is not None:
            n, e = to_local_ne(pos["lat"], pos["lon"], home[0], home[1])
            pos["n"], pos["e"], pos["d"] = n, e, -(pos["alt"].to_numpy() - home[2])
        return pos, home, source
    if "n" in s and "e" in s:
        pos = pd.DataFrame({"n": s["n"], "e": s["e"]}, index=idx)
        pos["d"] = -s["alt"] if "alt" in s else 0.0
        return pos, home, "local frame of the data"
    return None, home, "none"


def _modes(t: np.ndarray, s: dict[str, np.ndarray]) -> pd.DataFrame:
    if "mode" not in s or not t.size:
        return _mode_intervals(np.array([]), np.array([]), [], float(t[-1]) if t.size else 0.0)
    names = [str(m) for m in s["mode"]]
    codes = {m: k for k, m in enumerate(dict.fromkeys(names))}
    return _mode_intervals(t, np.asarray([codes[m] for m in names]), names, float(t[-1]))


class TableFrames(NamedTuple):
    """What a table of signals gives a FlightLog: its frames, modes, home and notes."""

    frames: dict[str, pd.DataFrame]
    modes: pd.DataFrame
    home: tuple[float, float, float] | None
    home_source: str
    notes: list[str]
    rows: int


def table_frames(
    df: pd.DataFrame,
    *,
    columns: Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    home: tuple[float, float, float] | None = None,
) -> TableFrames:
    """The frames of a FlightLog from a DataFrame of time-stamped signals.

    Parameters
    ----------
    df : DataFrame
        One row per sample (see :func:`~wingslevel.logs.frame.log_from_frame`).
    columns : mapping of str to str, optional
        Canonical signal -> column of ``df``.
    units : mapping of str to str, optional
        Unit per group or per signal.
    home : (lat, lon, alt) tuple, optional
        Home for the local frame when ``lat``/``lon`` are given (default: the first fix).

    Returns
    -------
    TableFrames
        Frames ``attitude``, and when the signals are there ``surfaces``, ``airspeed``,
        ``groundspeed``, ``sideslip``, ``position``; the notes are not yet prefixed with
        the log's name.

    Raises
    ------
    ParameterError
        For an unknown signal or unit, a column that is missing or not numeric, or a frame
        without time or without rates / angles.
    """
    if not isinstance(df, pd.DataFrame):
        raise ParameterError(f"df must be a pandas DataFrame, got {type(df).__name__}")
    units = dict(units or {})
    _check_units(units)
    cols = _resolve_columns(df, columns)
    if "t" not in cols:
        raise ParameterError(
            "the frame needs a time column: name it 't' or map it, e.g. columns={'t': 'time'}"
        )
    if not ({"p", "r"} <= cols.keys() or {"roll", "yaw"} <= cols.keys()):
        raise ParameterError(
            "the frame needs the body rates p and r or the angles roll and yaw "
            f"(found signals {sorted(cols)})"
        )
    t, s = _signals(df, cols, units)
    notes: list[str] = []
    idx = pd.Index(t, name="t_s")
    frames: dict[str, pd.DataFrame] = {"attitude": _attitude(t, s, notes)}
    surf = {k: s[k] for k in ("aileron", "elevator", "rudder", "throttle") if k in s}
    if surf:
        frames["surfaces"] = pd.DataFrame(surf, index=idx)
    for sig in ("airspeed", "groundspeed"):
        if sig in s:
            frames[sig] = pd.DataFrame({sig: s[sig]}, index=idx)
    if "beta" in s:
        frames["sideslip"] = pd.DataFrame({"ssa": s["beta"]}, index=idx)
    pos, home, home_source = _position(t, s, home)
    if pos is not None:
        frames["position"] = pos
    return TableFrames(frames, _modes(t, s), home, home_source, notes, int(t.size))
