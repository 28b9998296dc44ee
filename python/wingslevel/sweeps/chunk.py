"""Fly one chunk of a sweep: configurations in, statistics rows out (runs on a worker)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import pandas as pd

from wingslevel.compare import segment_masks, window_stats
from wingslevel.profiles import Profile, aircraft_for, build_simulator
from wingslevel.sim import run_batch

__all__ = ["limit_threads", "run_chunk"]


def limit_threads(n: int) -> None:
    """Pin the Rust thread pool of this process to ``n`` threads (process-pool initializer;
    takes effect if no batch has run in this process yet).

    Parameters
    ----------
    n : int
    """
    os.environ["RAYON_NUM_THREADS"] = str(int(n))


def run_chunk(
    tasks: Sequence[dict[str, Any]], keep_history: bool = False
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Rebuild the flights of ``tasks`` from their profiles, fly them with
    :func:`wingslevel.run_batch` (one batch per duration) and keep their statistics.

    Parameters
    ----------
    tasks : sequence of dict
        :meth:`FlightConfig.task` of each flight.
    keep_history : bool
        Also return the :class:`~wingslevel.FlightResult` of each flight.

    Returns
    -------
    rows : pandas.DataFrame
        One row per flight and statistics window: ``config_id``, ``flight``, ``segment``,
        ``controller``, ``seed``, the statistics of
        :func:`wingslevel.compare.window_stats` (with ``rudder_sat_share``),
        ``duration_s`` (time in the segment), ``window_start_s``, ``window_end_s``,
        ``warnings`` (``"; "``-joined, empty when none).
    histories : dict
        ``config_id`` to FlightResult (empty unless ``keep_history``).
    """
    profs = [Profile.from_dict(t["profile"]) for t in tasks]
    sims = [
        build_simulator(p, t["scheme"], seed=t["seed"]) for p, t in zip(profs, tasks, strict=True)
    ]
    limits = {}
    for p in profs:
        a = p["airframe"]
        key = (a["preset"], a["side_force_scale"], a["roll_beta_scale"])
        if key not in limits:
            limits[key] = aircraft_for(p).to_dict()["limits"]["delta_r_max"]
    results: list[Any] = [None] * len(tasks)
    durations = [float(t["duration_s"]) for t in tasks]
    for d in sorted(set(durations)):
        idx = [i for i, x in enumerate(durations) if x == d]
        out = run_batch([sims[i] for i in idx], d, until_plan_end=False)
        for i, r in zip(idx, out, strict=True):
            results[i] = r
    rows = []
    hist: dict[str, Any] = {}
    for p, t, r in zip(profs, tasks, results, strict=True):
        a = p["airframe"]
        masks, win, warns = segment_masks(r, p)
        for seg, m in masks.items():
            st: dict[str, Any] = {
                "config_id": t["id"],
                "flight": p.name,
                "segment": seg,
                "controller": t["scheme"].upper(),
                "seed": int(t["seed"]),
            }
            st.update(
                window_stats(
                    r,
                    m,
                    p["stats"]["agl_m"],
                    limits[(a["preset"], a["side_force_scale"], a["roll_beta_scale"])],
                )
            )
            st.update(
                duration_s=float(m.sum()) * float(p["run"]["dt"]),
                window_start_s=win[0],
                window_end_s=win[1],
                warnings="; ".join(warns),
            )
            rows.append(st)
        if keep_history:
            hist[t["id"]] = r
    return pd.DataFrame(rows), hist
