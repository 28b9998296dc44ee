"""The home of a log and the local north-east-down frame about it."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ._geo import to_local_ne


def _choose_home(
    frames: dict[str, pd.DataFrame],
    mission: pd.DataFrame,
    home_candidates: list[tuple[str, tuple[float, float, float]]],
    home: tuple[float, float, float] | None,
    item0_is_home: bool = True,
) -> tuple[tuple[float, float, float] | None, str]:
    """The home for the local frame and where it came from (user, mission item 0 when the
    autopilot keeps home there as ArduPilot does, the log's own home candidates in order,
    then the first position fix)."""
    if home is not None:
        return (float(home[0]), float(home[1]), float(home[2])), "user"
    cands = list(home_candidates)
    if item0_is_home and len(mission) and mission.iloc[0]["seq"] == 0:
        r0 = mission.iloc[0]
        if abs(r0["lat"]) > 1e-6 or abs(r0["lon"]) > 1e-6:
            cands.insert(
                0, ("mission item 0", (float(r0["lat"]), float(r0["lon"]), float(r0["alt"])))
            )
    pos = frames.get("position")
    if pos is not None and len(pos):
        ok = pos[(pos["lat"].abs() > 1e-6) | (pos["lon"].abs() > 1e-6)]
        if len(ok):
            r = ok.iloc[0]
            cands.append(
                ("first position fix", (float(r["lat"]), float(r["lon"]), float(r["alt"])))
            )
    if cands:
        source, chosen = cands[0]
        return chosen, source
    return None, "none"


def _add_local_frame(
    frames: dict[str, pd.DataFrame],
    mission: pd.DataFrame,
    home: tuple[float, float, float] | None,
) -> None:
    """Add local ``n``/``e``/``d`` about ``home`` to the position frame and the mission."""
    if home is None:
        return
    pos = frames.get("position")
    if pos is not None and len(pos):
        n, e = to_local_ne(pos["lat"], pos["lon"], home[0], home[1])
        pos["n"], pos["e"], pos["d"] = n, e, -(pos["alt"].to_numpy() - home[2])
    if len(mission):
        n, e = to_local_ne(mission["lat"], mission["lon"], home[0], home[1])
        has_pos = (mission["lat"].abs() > 1e-9) | (mission["lon"].abs() > 1e-9)
        mission["n"] = np.where(has_pos, n, np.nan)
        mission["e"] = np.where(has_pos, e, np.nan)
