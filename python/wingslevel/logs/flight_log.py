"""The :class:`FlightLog`: a flight log's frames on the autopilot boot clock.

:func:`~wingslevel.logs.load` reads one from a ``.tlog``, DataFlash ``.bin`` or PX4 ``.ulg``
file, :meth:`FlightLog.from_frame` (:mod:`wingslevel.logs.frame`) from a table of signals.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd

from wingslevel.errors import MissingMessageError

from .mission import mission_frame
from .servo import ServoChannel
from .signal_table import table_frames

__all__ = ["FlightLog"]

#: Frame -> the message types (tlog, DataFlash) that provide it, named when a log lacks it.
_NEEDS: dict[str, tuple[str, ...]] = {
    "attitude": ("ATTITUDE", "ATT"),
    "position": ("GLOBAL_POSITION_INT", "POS", "GPS"),
    "airspeed": ("VFR_HUD", "ARSP", "CTUN"),
    "groundspeed": ("VFR_HUD", "GPS"),
    "agl": ("TERRAIN_REPORT", "RANGEFINDER", "TERR", "RFND"),
    "servos": ("SERVO_OUTPUT_RAW", "RCOU"),
    "surfaces": ("SERVO_OUTPUT_RAW", "RCOU"),
    "nav": ("NAV_CONTROLLER_OUTPUT", "NTUN"),
    "mission_current": ("MISSION_CURRENT",),
    "targets": ("POSITION_TARGET_GLOBAL_INT",),
    "sideslip": ("AOA_SSA", "AOA"),
}


@dataclass
class FlightLog:
    """A loaded flight log: DataFrames on the autopilot boot clock (index ``t_s``).

    Frames that the log cannot provide raise :class:`MissingMessageError` naming the message
    types that would have provided them; :meth:`has` tells without raising.

    Attributes
    ----------
    path : Path
        The file.
    format : {"tlog", "dataflash", "ulog", "frame"}
        Log format (``"frame"``: built by :meth:`from_frame`).
    params : dict
        Parameters by name (last value logged).
    modes : DataFrame
        Flight-mode intervals: ``start``, ``end`` (s), ``mode`` (name), ``mode_num``.
    mission : DataFrame
        Mission items (``seq``, ``command``, ``name``, ``frame``, ``lat``, ``lon``, ``alt``,
        ``param1..4``, ``n``, ``e``); empty when the log holds none (``mission_source``
        says where it came from).
    home : tuple of float or None
        Home ``(lat_deg, lon_deg, alt_m_amsl)`` used for the local frame.
    home_source : str
        Where the home came from.
    servo_channels : dict
        Channel -> :class:`ServoChannel` used for the surfaces.
    counts : dict
        Message counts by type (all types, not just those loaded).
    notes : list of str
        Assumptions and repairs made while loading (also issued as warnings).
    firmware : str or None
        Firmware string when logged.
    vehicle : str
        ``"fixed_wing"``, ``"multicopter"``, ``"vtol"`` or ``"unknown"`` (not determined);
        a fit refuses a multicopter.
    vehicle_source : str
        What ``vehicle`` was read from.
    """

    path: Path
    format: Literal["tlog", "dataflash", "ulog", "frame"]
    params: dict[str, float]
    modes: pd.DataFrame
    mission: pd.DataFrame
    home: tuple[float, float, float] | None
    home_source: str
    servo_channels: dict[int, ServoChannel]
    counts: dict[str, int]
    notes: list[str] = field(default_factory=list)
    firmware: str | None = None
    mission_source: str = "none"
    frames: dict[str, pd.DataFrame] = field(default_factory=dict, repr=False)
    vehicle: str = "unknown"
    vehicle_source: str = ""

    @classmethod
    def from_frame(
        cls,
        df: pd.DataFrame,
        *,
        columns: Mapping[str, str] | None = None,
        units: Mapping[str, str] | None = None,
        home: tuple[float, float, float] | None = None,
        name: str = "frame",
    ) -> FlightLog:
        """A log from a DataFrame of time-stamped signals: see :mod:`wingslevel.logs.frame`.

        Parameters
        ----------
        df : DataFrame
            One row per sample.
        columns : mapping, optional
            Canonical signal (``t``, ``roll``, ``p``, ``aileron``, ...) -> column of ``df``.
        units : mapping, optional
            Unit per group (``time``, ``angle``, ``rate``, ``speed``) or per signal.
        home : tuple, optional
            Home ``(lat, lon, alt)`` for the local frame.
        name : str
            Name reported as the log's ``path``.

        Returns
        -------
        FlightLog
            With ``format == "frame"``.
        """
        parts = table_frames(df, columns=columns, units=units, home=home)
        return cls(
            path=Path(name),
            format="frame",
            params={},
            modes=parts.modes,
            mission=mission_frame([]),
            home=parts.home,
            home_source=parts.home_source,
            servo_channels={},
            counts={"rows": parts.rows},
            notes=[f"{name}: {n}" for n in parts.notes],
            frames=parts.frames,
        )

    def __repr__(self) -> str:
        """A one-line summary: file, format, time span, modes (not the frames)."""
        modes = (
            ",".join(dict.fromkeys(str(m) for m in self.modes["mode"])) if len(self.modes) else ""
        )
        try:
            span = f"{self.t_start:.1f}..{self.t_end:.1f} s"
        except ValueError:  # a log without a time base
            span = "no time base"
        return (
            f"FlightLog({self.path.name!r}, format={self.format!r}, t={span}, "
            f"modes=[{modes}], messages={sum(self.counts.values())}, notes={len(self.notes)})"
        )

    def has(self, name: str) -> bool:
        """Whether the log provides the frame ``name`` (``"agl"``, ``"surfaces"``, ...)."""
        f = self.frames.get(name)
        return f is not None and len(f) > 0

    def frame(self, name: str) -> pd.DataFrame:
        """The frame ``name``; raise :class:`MissingMessageError` when the log lacks it.

        Parameters
        ----------
        name : str
            One of ``attitude``, ``position``, ``airspeed``, ``groundspeed``, ``agl``,
            ``servos``, ``surfaces``, ``nav``, ``mission_current``, ``targets``,
            ``statustext``, ``sideslip``.

        Returns
        -------
        DataFrame
            Indexed by ``t_s``.
        """
        if self.has(name):
            return self.frames[name]
        need = _NEEDS.get(name, ())
        kinds = " or ".join(need) if need else "the needed messages"
        raise MissingMessageError(
            f"{self.path.name}: no {name} data: the log has no {kinds} messages", need
        )

    attitude = property(lambda self: self.frame("attitude"), doc="Attitude and rates (rad).")
    position = property(lambda self: self.frame("position"), doc="lat/lon/alt and local n/e/d.")
    airspeed = property(lambda self: self.frame("airspeed"), doc="Airspeed (m/s).")
    groundspeed = property(lambda self: self.frame("groundspeed"), doc="Groundspeed (m/s).")
    agl = property(lambda self: self.frame("agl"), doc="Height above ground (m).")
    servos = property(lambda self: self.frame("servos"), doc="Raw PWM per channel (us).")
    surfaces = property(lambda self: self.frame("surfaces"), doc="Surface deflections (rad).")
    nav = property(lambda self: self.frame("nav"), doc="Navigation controller output.")
    sideslip = property(
        lambda self: self.frame("sideslip"),
        doc="Angle of attack ``aoa`` and sideslip ``ssa`` (rad; AOA_SSA / DataFlash AOA).",
    )

    @property
    def t_start(self) -> float:
        """First boot-clock time in the log (s)."""
        return float(min(f.index.min() for f in self.frames.values() if len(f)))

    @property
    def t_end(self) -> float:
        """Last boot-clock time in the log (s)."""
        return float(max(f.index.max() for f in self.frames.values() if len(f)))

    def rate_hz(self, name: str) -> float:
        """Median sample rate of a frame in Hz."""
        idx = np.asarray(self.frame(name).index, dtype=float)
        dt = np.diff(idx)
        dt = dt[dt > 0]
        return float(1.0 / np.median(dt)) if dt.size else float("nan")

    def mode_at(self, t: np.ndarray | pd.Index) -> np.ndarray:
        """Mode name at each time (``""`` outside any interval)."""
        t = np.asarray(t, dtype=float)
        out = np.full(t.shape, "", dtype=object)
        for row in self.modes.itertuples():
            out[(t >= row.start) & (t <= row.end)] = row.mode
        return out
