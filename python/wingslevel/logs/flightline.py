"""Flight-line (lateral) error against the mission legs, image error, segment statistics.

Sign conventions
----------------
``e_right`` is the cross-track error, positive when the aircraft is RIGHT of the leg
direction (from the previous waypoint to the target). The image-centre error of a
nadir camera fixed to the body is ``e_img = e_right - h * tan(roll)``: a right bank (roll > 0)
points the camera left. The paper's eq:FOVerror1, ``Error_total = Error_lateral +
h tan(phi)``, measures left-positive: ``convention="paper"`` returns ``-e_right`` and
``-(e_right - h tan(roll))``. ArduPilot's ``NAV_CONTROLLER_OUTPUT.xtrack_error`` (and
DataFlash ``NTUN.XT``) is ``A_air % AB`` in AP_L1_Control, i.e. LEFT-positive, ``-e_right``
(checked against the CMAC log in the tests).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np
import pandas as pd

from wingslevel import _core
from wingslevel.conventions import (
    DEFAULT_CONVENTION,
    LOG_KIND_NAMES,
    Convention,
    check_convention,
    renamed,
)
from wingslevel.errors import MissingMessageError, ParameterError

from .mission import mission_from_targets, nav_waypoints

if TYPE_CHECKING:
    from .flight_log import FlightLog


def cross_track(
    n: np.ndarray, e: np.ndarray, a: np.ndarray, b: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Right-positive cross-track error and along-track distance to legs A->B.

    Parameters
    ----------
    n, e : ndarray
        Aircraft north/east (m), shape (N,).
    a, b : ndarray
        Leg start and end (north, east), shape (N, 2) or (2,).

    Returns
    -------
    e_right : ndarray
        Cross-track error, positive right of the leg direction (m).
    along : ndarray
        Distance along the leg from A (m).
    length : ndarray
        Leg length (m).
    """
    a = np.broadcast_to(np.asarray(a, dtype=float), (len(n), 2))
    b = np.broadcast_to(np.asarray(b, dtype=float), (len(n), 2))
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    safe = np.where(length > 0, length, np.nan)
    un, ue = d[:, 0] / safe, d[:, 1] / safe
    wn, we = n - a[:, 0], e - a[:, 1]
    return un * we - ue * wn, un * wn + ue * we, length


def _wrap_deg(x: np.ndarray) -> np.ndarray:
    return (x + 180.0) % 360.0 - 180.0


def flightline_errors(
    log: FlightLog,
    *,
    mission: pd.DataFrame | Literal["log", "targets"] = "log",
    auto_only: bool = True,
    turn_tol_deg: float = 20.0,
) -> pd.DataFrame:
    """Lateral error against the active mission leg, per position sample.

    The active leg ends at the MISSION_CURRENT target and starts at the previous target
    flown (so DO_JUMPs are followed); without MISSION_CURRENT the nearest leg between
    consecutive NAV waypoints is used. After each waypoint change, samples are a *turn*
    until the course first comes within ``turn_tol_deg`` of the leg bearing, then *leg*.

    Parameters
    ----------
    log : FlightLog
        The loaded log.
    mission : DataFrame or {"log", "targets"}
        The mission: the log's (default), one rebuilt from POSITION_TARGET_GLOBAL_INT
        (``"targets"``, see :func:`mission_from_targets`), or a table with seq, n, e
        (``FlightLog.mission`` layout).
    auto_only : bool
        Keep only samples in AUTO.
    turn_tol_deg : float
        Course-to-bearing tolerance that ends a turn.

    Returns
    -------
    DataFrame
        Indexed by ``t_s``: ``n``, ``e``, ``from_seq``, ``to_seq``, ``leg_no`` (count of
        waypoint changes), ``e_right``, ``along``, ``leg_length``, ``roll``, ``agl``
        (NaN without AGL data), ``kind`` ("leg"/"turn"), ``segment`` (label), ``mode``.

    Raises
    ------
    MissingMessageError
        If the log has no mission (naming MISSION_ITEM / MISSION_ITEM_INT / CMD) or no
        position / attitude.
    """
    if isinstance(mission, str):
        if mission == "log":
            mis = log.mission
            if not len(mis):
                raise MissingMessageError(
                    f"{log.path.name}: the log holds no mission (no MISSION_ITEM, "
                    "MISSION_ITEM_INT or CMD messages); pass mission='targets' to rebuild "
                    "it from POSITION_TARGET_GLOBAL_INT, or a mission table",
                    ("MISSION_ITEM", "MISSION_ITEM_INT", "CMD"),
                )
        elif mission == "targets":
            mis = mission_from_targets(log)
        else:
            raise ParameterError(
                f"mission must be 'log', 'targets' or a DataFrame, got {mission!r}"
            )
    else:
        mis = mission
    wps = nav_waypoints(mis).dropna(subset=["n", "e"])
    if len(wps) < 2:
        raise ParameterError(
            f"{log.path.name}: fewer than two positioned NAV waypoints in the mission"
        )
    pos = log.position
    t = pos.index.to_numpy(dtype=float)
    n, e = pos["n"].to_numpy(), pos["e"].to_numpy()
    wp_seq = wps["seq"].to_numpy(dtype=int)
    wp_ne = {
        int(s): (float(a), float(b)) for s, a, b in zip(wp_seq, wps["n"], wps["e"], strict=True)
    }

    def prev_in_order(s: int) -> int | None:
        earlier = wp_seq[wp_seq < s]
        return int(earlier[-1]) if earlier.size else None

    to_seq = np.full(t.shape, -1)
    from_seq = np.full(t.shape, -1)
    leg_no = np.full(t.shape, -1)
    if log.has("mission_current"):
        mc = log.frame("mission_current")
        k = np.clip(np.searchsorted(mc.index.to_numpy(), t, "right") - 1, 0, len(mc) - 1)
        cur = mc["seq"].to_numpy(dtype=int)[k]
        last_target: int | None = None
        prev_target: int | None = None
        count = -1
        for i, s in enumerate(cur):
            if s not in wp_ne:
                continue
            if s != last_target:
                prev_target = last_target if last_target is not None else prev_in_order(s)
                last_target = s
                count += 1
            if prev_target is None or prev_target == s:
                continue
            to_seq[i], from_seq[i], leg_no[i] = s, prev_target, count
    else:
        legs = [(int(wp_seq[j]), int(wp_seq[j + 1])) for j in range(len(wp_seq) - 1)]
        best = np.full(t.shape, np.inf)
        for j, (s0, s1) in enumerate(legs):
            xt, al, ln = cross_track(n, e, np.array(wp_ne[s0]), np.array(wp_ne[s1]))
            inside = (al >= -0.1 * ln) & (al <= 1.1 * ln)
            score = np.where(inside, np.abs(xt), np.inf)
            better = score < best
            best[better] = score[better]
            to_seq[better], from_seq[better], leg_no[better] = s1, s0, j
    ok = to_seq >= 0
    a = np.array([wp_ne.get(int(s), (np.nan, np.nan)) for s in from_seq])
    b = np.array([wp_ne.get(int(s), (np.nan, np.nan)) for s in to_seq])
    e_right, along, length = cross_track(n, e, a, b)
    att = log.attitude
    roll = np.interp(t, att.index.to_numpy(dtype=float), att["roll"].to_numpy())
    if log.has("agl"):
        ag = log.frame("agl")
        agl = np.interp(t, ag.index.to_numpy(dtype=float), ag["agl"].to_numpy(dtype=float))
    else:
        agl = np.full(t.shape, np.nan)
    if "vn" in pos and "ve" in pos:
        course = np.degrees(np.arctan2(pos["ve"].to_numpy(), pos["vn"].to_numpy()))
    else:
        course = np.degrees(np.arctan2(np.gradient(e, t), np.gradient(n, t)))
    bearing = np.degrees(np.arctan2(b[:, 1] - a[:, 1], b[:, 0] - a[:, 0]))
    aligned = np.abs(_wrap_deg(course - bearing)) <= turn_tol_deg
    kind = np.full(t.shape, "", dtype=object)
    for leg in np.unique(leg_no[ok]):
        idx = np.flatnonzero(leg_no == leg)
        first = np.flatnonzero(aligned[idx])
        cut = idx[first[0]] if first.size else idx[-1] + 1
        kind[idx[idx < cut]] = "turn"
        kind[idx[idx >= cut]] = "leg"
    mode = log.mode_at(t)
    df = pd.DataFrame(
        {
            "n": n,
            "e": e,
            "from_seq": from_seq,
            "to_seq": to_seq,
            "leg_no": leg_no,
            "e_right": e_right,
            "along": along,
            "leg_length": length,
            "roll": roll,
            "agl": agl,
            "kind": kind,
            "mode": mode,
        },
        index=pos.index,
    )
    df["segment"] = [
        f"{k} {int(f)}->{int(s)} #{int(c)}" if k else ""
        for k, f, s, c in zip(df["kind"], df["from_seq"], df["to_seq"], df["leg_no"], strict=True)
    ]
    keep = ok
    if auto_only:
        keep = keep & (mode == "AUTO")
    return df[keep]


def lateral_error(errors: pd.DataFrame, convention: Convention = DEFAULT_CONVENTION) -> pd.Series:
    """Lateral error in the chosen convention (``"right"``: e_right; ``"paper"``: -e_right)."""
    check_convention(convention)
    s = errors["e_right"] if convention == "right" else -errors["e_right"]
    return s.rename("lateral_m")


def _heights(errors: pd.DataFrame, agl_m: float | np.ndarray | str) -> float | np.ndarray:
    if isinstance(agl_m, str):
        if agl_m != "log":
            raise ParameterError(f"`agl_m` must be a height in m or 'log', got {agl_m!r}")
        return errors["agl"].to_numpy(dtype=float)
    if isinstance(agl_m, (int, float)):
        return float(agl_m)
    return np.asarray(agl_m, dtype=float)


@renamed(agl="agl_m", agl_offset="agl_offset_m")
def image_error(
    errors: pd.DataFrame,
    agl_m: float | np.ndarray | Literal["log"] = "log",
    *,
    convention: Convention = DEFAULT_CONVENTION,
    agl_offset_m: float = 0.0,
) -> pd.Series:
    """Image-centre error ``e_right - h tan(roll)`` (eq:FOVerror1 up to the sign convention),
    computed in Rust as every image error of the package.

    Parameters
    ----------
    errors : DataFrame
        From :func:`flightline_errors`.
    agl_m : float, array or "log"
        Height above ground in metres, or ``"log"`` for the logged AGL (``agl`` is its
        deprecated alias).
    convention : {"right", "paper"}
        ``"right"`` (default): right-positive; ``"paper"``: the paper's ``Error_total``,
        the negative.
    agl_offset_m : float
        Added to the height, m (the paper re-evaluates 150 m flights at +300 m;
        ``agl_offset`` is its deprecated alias).

    Returns
    -------
    Series
        Image error in metres; NaN where the log has no height or roll.
    """
    check_convention(convention)
    h = _heights(errors, agl_m)
    h = h + float(agl_offset_m)
    v = _core.image_error(
        errors["e_right"].to_numpy(dtype=float),
        errors["roll"].to_numpy(dtype=float),
        h,
        convention,
        "propagate",
    )
    return pd.Series(v, index=errors.index, name="image_m")


@renamed(agls="agl_m")
def segment_stats(
    errors: pd.DataFrame,
    *,
    agl_m: Sequence[float | str] | float | str = ("log",),
    convention: Convention = DEFAULT_CONVENTION,
    flight: str | int | None = None,
    controller: str | None = None,
) -> pd.DataFrame:
    """Statistics per leg and per turn in the layout of ``paper_flight_tables.csv``,
    computed in Rust with the one flight-table schema of simulated flights.

    Parameters
    ----------
    errors : DataFrame
        From :func:`flightline_errors`.
    agl_m : height or sequence of heights (m) or "log"
        Heights for the image-error columns ``img<H>_mean_m`` / ``_std_m`` / ``_rms_m``
        (``imglog_*`` for the logged AGL); ``agls`` is its deprecated alias.
    convention : {"right", "paper"}
        Sign convention of the lateral and image errors (default ``"right"``); named in
        the ``convention`` column and ``DataFrame.attrs``.
    flight, controller : optional
        Values for the ``flight`` and ``controller`` columns.

    Returns
    -------
    DataFrame
        One row per segment (``kind`` "leg"/"turn") plus ``all_legs`` and ``all_turns``;
        population standard deviations; non-finite samples are left out of each quantity;
        ``beta_*`` are NaN (no sideslip in the logs). ``duration_s`` of a segment is its
        last minus its first sample time; that of ``all_legs`` / ``all_turns`` is the sum
        of its segments' durations.
    """
    check_convention(convention)
    hs = [agl_m] if isinstance(agl_m, str) or np.isscalar(agl_m) else list(agl_m)  # type: ignore[arg-type]
    tags = ["log" if isinstance(h, str) else _core.flight_table_tag(float(h)) for h in hs]
    heights = [_heights(errors, h) if isinstance(h, str) else float(h) for h in hs]
    groups: list[tuple[str, str, np.ndarray]] = []
    for seg, g in errors.groupby("segment", sort=False):
        if not seg:
            continue
        groups.append((str(seg), str(g["kind"].iloc[0]), errors.index.get_indexer(g.index)))
    for kind in LOG_KIND_NAMES:
        m = np.flatnonzero((errors["kind"] == kind).to_numpy())
        if m.size:
            groups.append((f"all_{kind}s", kind, m))
    t = errors.index.to_numpy(dtype=float)
    span = {seg: float(t[ix].max() - t[ix].min()) for seg, _, ix in groups if ix.size}
    total = {
        kind: sum(span.get(seg, 0.0) for seg, k, _ in groups if k == kind and seg[:4] != "all_")
        for kind in LOG_KIND_NAMES
    }
    table = _core.flight_table(
        errors["e_right"].to_numpy(dtype=float),
        errors["roll"].to_numpy(dtype=float),
        None,
        heights,
        [ix for _, _, ix in groups],
        convention,
        "skip",
        tags,
    )
    rows = []
    for (seg, kind, _), stats in zip(groups, table, strict=True):
        # a segment lasts from its first to its last sample; an aggregate lasts the SUM of
        # its segments (not the span from the first leg to the last, which counts the turns)
        aggregate = seg == f"all_{kind}s"
        row: dict[str, object] = {
            "flight": flight,
            "segment": seg,
            "controller": controller,
            "kind": kind,
            "convention": convention,
            "duration_s": total[kind] if aggregate else span.get(seg, 0.0),
            **stats,
        }
        rows.append(row)
    df = pd.DataFrame(rows)
    df.attrs["convention"] = convention
    return df
