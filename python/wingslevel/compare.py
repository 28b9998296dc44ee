"""The main job: fly the paper's three flights with AOTC and RATC and set the flight tables
side by side with the paper's (``wingslevel compare``).

By default the calibrated ``paper`` profiles fly (``wingslevel/profiles/data/paper``, made
by ``wingslevel calibrate``); ``--profile designed`` flies the textbook design (library
defaults), ``--profile PATH`` any profile file.

Sign convention everywhere in this module's tables, CSV files and figures: the paper's
(eq:FOVerror1), ``Error_total = Error_lateral + h tan(phi)`` with the lateral error positive
to the LEFT of the track. Standard deviations and RMS do not depend on it; means flip sign.
"""

from __future__ import annotations

import argparse
import importlib.resources
import io
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from wingslevel import _core
from wingslevel._core import Aircraft, Plan
from wingslevel.conventions import renamed
from wingslevel.errors import ParameterError, WingslevelError
from wingslevel.profiles import Profile, load_set
from wingslevel.profiles.build import airframe_description, gust_scale, lap_time, plan_for
from wingslevel.sim import FlightResult, Simulator, run_batch

__all__ = [
    "CONVENTION",
    "MAIN_SEGMENTS",
    "CompareResult",
    "agreement",
    "aims",
    "flight_duration",
    "flight_table",
    "format_tables",
    "paper_rms",
    "paper_tables",
    "ratio_table",
    "run_compare",
    "segment_masks",
    "window_stats",
    "write_outputs",
]

#: The sign convention of every table, CSV file and figure of this module.
CONVENTION = "paper sign convention (eq:FOVerror1: Error_total = Error_lateral + h tan(phi), lateral error positive LEFT of track)"

#: The four segments the aims count (the GoPro segment is reported, not counted).
MAIN_SEGMENTS = ((1, "first_half"), (1, "second_half"), (2, "whole"), (3, "whole"))

#: What the simulated columns are, printed with every output.
ESTIMATE_NOTE = (
    "*_sim columns come from the onboard estimate, as the paper's tables came from its "
    "onboard data: estimated roll, lateral error of the estimated position, beta = GPS "
    "course minus IMU heading (the paper's VN200 sideslip estimate); *_true = the same "
    "statistics of the true state; beta_aero_* = the aerodynamic sideslip. On sensors "
    "'ideal' the estimate is the true state and *_sim equals *_true"
)

#: Largest |lateral error| (m) inside the statistics window before a flight is flagged.
DIVERGED_M = 200.0

_QUANT = (
    "img150_mean_m img150_std_m img150_rms_m img450_mean_m img450_std_m img450_rms_m "
    "lat_mean_m lat_std_m roll_mean_deg roll_std_deg roll_rms_deg beta_mean_deg beta_std_deg"
).split()


def paper_tables() -> pd.DataFrame:
    """The paper's flight-test statistics (shipped copy of the transcribed tables).

    Returns
    -------
    pandas.DataFrame
    """
    text = (
        importlib.resources.files("wingslevel").joinpath("data/paper_flight_tables.csv").read_text()
    )
    return pd.read_csv(io.StringIO(text), comment="#")


def paper_rms(mean: float | npt.ArrayLike, std: float | npt.ArrayLike) -> Any:
    """The paper's RMS rule: ``sqrt(mean^2 + std^2)`` of a row (population std).

    Row flight 2 / RATC prints an image RMS of 26.3 m at 450 m where its own mean and std
    (6.7, 22.4) give 23.4 m; this rule is used for every row, so 23.4.

    Parameters
    ----------
    mean, std : float or array_like

    Returns
    -------
    float or ndarray
    """
    return np.hypot(mean, std)


def _paper_long() -> pd.DataFrame:
    """The paper's rows with every RMS formed by :func:`paper_rms`."""
    p = paper_tables()
    out = p[["flight", "segment", "controller"]].copy()
    for q in ("img150", "img450"):
        out[f"{q}_mean_m"] = p[f"{q}_mean_m"]
        out[f"{q}_std_m"] = p[f"{q}_std_m"]
        out[f"{q}_rms_m"] = paper_rms(p[f"{q}_mean_m"], p[f"{q}_std_m"])
    out["lat_mean_m"] = p["lat_mean_m"]
    out["lat_std_m"] = p["lat_std_m"]
    out["roll_mean_deg"] = p["roll_mean_deg"]
    out["roll_std_deg"] = p["roll_std_deg"]
    out["roll_rms_deg"] = paper_rms(p["roll_mean_deg"], p["roll_std_deg"])
    out["beta_mean_deg"] = p["beta_mean_deg"]
    out["beta_std_deg"] = p["beta_std_deg"]
    return out


def _laps_done(r: FlightResult, plan_kind: str) -> npt.NDArray[np.float64]:
    """Laps completed at each sample (integers for polygon plans, continuous on a circle)."""
    if plan_kind == "circle":
        cn, ce = r.segments[0]["center"]
        b = np.unwrap(np.arctan2(r.state[:, 1] - ce, r.state[:, 0] - cn))
        return np.abs(b - b[0]) / (2 * math.pi)
    wraps = np.concatenate([[0], np.diff(r.segment.astype(np.int64)) < 0]).astype(float)
    return np.cumsum(wraps)


def segment_masks(
    r: FlightResult, profile: Profile
) -> tuple[dict[str, npt.NDArray[np.bool_]], tuple[float, float], list[str]]:
    """Samples of each table segment of a flight, inside the statistics window.

    The window starts at ``stats.warmup_s`` and ends when ``plan.laps`` laps are flown (or
    at the end of the flight, with a warning). Segments: ``whole``; ``first_half`` /
    ``second_half`` = the figure-eight's right (first) and left square; ``gopro`` = the
    straight legs (the paper's GoPro dataset was straight-line flight of flight 3).

    Parameters
    ----------
    r : FlightResult
    profile : Profile

    Returns
    -------
    masks : dict
        Segment name to boolean mask.
    window : tuple of float
        Start and end time of the window, s.
    warnings : list of str
    """
    warnings: list[str] = []
    laps = profile["plan"]["laps"]
    done = _laps_done(r, profile["plan"]["kind"])
    reached = np.nonzero(done >= laps)[0]
    if len(reached):
        t_end = float(r.t[reached[0]])
    else:
        t_end = float(r.t[-1])
        warnings.append(
            f"plan not finished: {done[-1]:.2f} of {laps:g} laps flown in {r.t[-1]:.0f} s"
        )
    t0 = float(profile["stats"]["warmup_s"])
    win = (r.t >= t0) & (r.t <= t_end)
    if not win.any():
        win = r.t >= 0
        warnings.append(f"the statistics window [{t0:g}, {t_end:g}] s is empty: whole flight")
    nseg = len(r.segments)
    masks: dict[str, npt.NDArray[np.bool_]] = {}
    for seg in profile["paper"]["segments"]:
        if seg == "whole":
            masks[seg] = win
        elif seg == "first_half":
            masks[seg] = win & (r.segment < (nseg + 1) // 2)
        elif seg == "second_half":
            masks[seg] = win & (r.segment >= (nseg + 1) // 2)
        else:
            masks[seg] = win & (r.kind == 0)
        if not masks[seg].any():
            warnings.append(
                f"segment {seg!r} has no samples in the statistics window (the flight never "
                "reached that part of the plan): its row is NaN"
            )
    lat = r.lateral_error[win]
    if not np.all(np.isfinite(lat)) or (len(lat) and np.max(np.abs(lat)) > DIVERGED_M):
        warnings.append(
            f"errors diverged: max |lateral error| {np.nanmax(np.abs(lat)):.0f} m "
            f"> {DIVERGED_M:g} m (the figures below are not a tracking result)"
        )
    return masks, (t0, t_end), warnings


def _row(
    lat_r: npt.NDArray[np.float64],
    phi: npt.NDArray[np.float64],
    beta_cg: npt.NDArray[np.float64],
    agl_m: Sequence[float],
) -> dict[str, float]:
    """Row statistics of one source (lateral error positive right, roll, sideslip, rad), in
    the paper's convention: the one flight-table row of the Rust core
    (``wingslevel._core.flight_table``) without its sample count."""
    (row,) = _core.flight_table(
        lat_r, phi, beta_cg, [float(h) for h in agl_m], [np.arange(len(lat_r))], "paper"
    )
    return {k: float(v) for k, v in row.items() if k != "n"}


@renamed(agl="agl_m")
def window_stats(
    r: FlightResult,
    m: npt.NDArray[np.bool_],
    agl_m: Sequence[float],
    rudder_limit: float | None = None,
) -> dict[str, float]:
    """The paper-layout statistics of one flight on samples ``m``, paper sign convention.

    The one statistics path of the flight tables (:func:`fly`) and of
    :func:`wingslevel.sweep`. The plain keys come from the onboard estimate, as the paper's
    tables did: estimated roll, lateral error of the estimated position, sideslip as GPS
    course minus IMU heading (:attr:`FlightResult.beta_est`). ``true_*`` keys: the same
    from the true state (course minus heading of the truth); ``beta_aero_*``: the
    aerodynamic sideslip. On sensors "ideal" the estimate is the truth. Standard
    deviations are population (1 sigma).

    Parameters
    ----------
    r : FlightResult
    m : ndarray of bool
        Samples of the segment (see :func:`segment_masks`).
    agl_m : sequence of float
        Heights of the image error, m (``agl`` is its deprecated alias).
    rudder_limit : float, optional
        Rudder deflection limit, rad; adds ``rudder_sat_share``, the share of samples with
        ``|delta_r|`` within 0.1 % of it.

    Returns
    -------
    dict
        The flight-table schema (:mod:`wingslevel.conventions`) without ``n``:
        ``img{h}_{mean,std,rms}_m``, ``lat_{mean,std,rms}_m``, ``roll_{mean,std,rms}_deg``,
        ``beta_{mean,std}_deg``, their ``true_*`` twins, ``beta_aero_{mean,std}_deg``.
    """
    assert r.est_lateral_error is not None and r.est_euler is not None
    assert r.beta_est is not None
    out = _row(r.est_lateral_error[m], r.est_euler[m, 0], r.beta_est[m], agl_m)
    # The truth's course minus heading, wrapped to (-180, 180].
    b_true = np.angle(np.exp(1j * (r.chi[m] - r.euler[m, 2])))
    true = _row(r.lateral_error[m], r.phi[m], b_true, agl_m)
    out.update({f"true_{k}": v for k, v in true.items()})
    # The aerodynamic sideslip's statistics: the sideslip columns of the core's row of it.
    aero = _row(r.lateral_error[m], r.phi[m], r.beta[m], agl_m[:1])
    out["beta_aero_mean_deg"] = aero["beta_mean_deg"]
    out["beta_aero_std_deg"] = aero["beta_std_deg"]
    if rudder_limit is not None:
        out["rudder_sat_share"] = float(
            np.mean(np.abs(r.inputs[m, 2]) >= (1.0 - 1e-3) * float(rudder_limit))
        )
    return out


def flight_duration(profile: Profile) -> float:
    """How long a flight of ``profile`` is flown: long enough for ``plan.laps`` laps (+25 %
    for wind and capture) after the warm-up, at most ``run.duration_s``.

    Parameters
    ----------
    profile : Profile

    Returns
    -------
    float
        Seconds.
    """
    p = profile
    return float(min(p["run"]["duration_s"], 1.25 * lap_time(p) + p["stats"]["warmup_s"]))


#: First-pass flight length of :func:`fly`, as a multiple of the nominal lap time (after
#: the warm-up). The paper profiles' windows end at 0.87-0.95 of ``lap_time + warmup``
#: (the flights start on the plan), so nearly every flight finishes its laps in the first
#: pass; the rest are flown again from the start to :func:`flight_duration`.
FIRST_PASS_LAPS = 1.05


def _first_pass_duration(profile: Profile) -> float:
    """Length of a flight's first pass in :func:`fly`, s (at most :func:`flight_duration`)."""
    p = profile
    return float(min(flight_duration(p), FIRST_PASS_LAPS * lap_time(p) + p["stats"]["warmup_s"]))


def _finished(r: FlightResult, profile: Profile) -> bool:
    """Whether ``r`` flew the profile's ``plan.laps`` laps (the window of
    :func:`segment_masks` then ends inside the flight)."""
    done = _laps_done(r, profile["plan"]["kind"])
    return bool(len(done)) and bool(done[-1] >= profile["plan"]["laps"])


def _run_by_duration(
    sims: Sequence[Simulator], durations: Sequence[float], progress: bool
) -> list[FlightResult]:
    """Fly each simulator for its duration: one batch per distinct duration."""
    results: list[FlightResult | None] = [None] * len(sims)
    for d in sorted(set(durations)):
        idx = [i for i, x in enumerate(durations) if x == d]
        out = run_batch([sims[i] for i in idx], d, until_plan_end=False, progress=progress)
        for i, r in zip(idx, out, strict=True):
            results[i] = r
    done = [r for r in results if r is not None]
    assert len(done) == len(sims)
    return done


@dataclass
class CompareResult:
    """Output of :func:`run_compare`.

    Attributes
    ----------
    per_seed : pandas.DataFrame
        One row per flight, segment, controller and seed (paper convention).
    table : pandas.DataFrame
        The ``flight_tables.csv`` contract: mean over seeds (``_sim``), spread over seeds
        (``_sim_sd``), true-state values (``_true``), aerodynamic sideslip (``beta_aero_*``)
        and the paper's values (``_paper``, RMS by :func:`paper_rms`).
    ratios : pandas.DataFrame
        The ``ratios.csv`` contract: AOTC / RATC ratios, simulated (mean over seeds, with
        ``_sim_sd``) and the paper's.
    agreement : pandas.DataFrame
        Sim / paper per cell (:func:`agreement`).
    flights : dict
        Flight number to the (AOTC, RATC) results of the first seed, for figures.
    plans : dict
        Flight number to the plan flown.
    profiles : dict
        Flight number to the profile flown.
    windows : dict
        Flight number to the statistics window (start, end) s of the first seed.
    warnings : list of str
    elapsed_s : float
        Wall time of the flights.
    """

    per_seed: pd.DataFrame
    table: pd.DataFrame
    ratios: pd.DataFrame
    agreement: pd.DataFrame
    flights: dict[int, list[FlightResult]]
    plans: dict[int, Plan]
    profiles: dict[int, Profile]
    windows: dict[int, tuple[float, float]]
    warnings: list[str] = field(default_factory=list)
    elapsed_s: float = 0.0
    seeds: tuple[int, ...] = ()


def fly(
    profiles: Sequence[Profile],
    seeds: Sequence[int] | None = None,
    progress: bool = False,
) -> tuple[pd.DataFrame, dict[int, list[FlightResult]], dict[int, tuple[float, float]], list[str]]:
    """Fly AOTC and RATC of every profile for every seed; per-seed statistics.

    Parameters
    ----------
    profiles : sequence of Profile
        Each with ``paper.flight`` set (1-3) and distinct.
    seeds : sequence of int, optional
        Override every profile's ``run.seeds``.
    progress : bool
        Show a progress bar.

    Returns
    -------
    per_seed, flights, windows, warnings
    """
    jobs = []
    for p in profiles:
        if p.flight not in (1, 2, 3):
            raise ParameterError(
                f"profile {p.name!r}: `paper.flight` must be 1, 2 or 3 to be compared"
            )
        ss = list(p["run"]["seeds"] if seeds is None else seeds)
        for c in ("aotc", "ratc"):
            for s in ss:
                jobs.append((p, c.upper(), int(s)))

    def sim(job: tuple[Profile, str, int]) -> Simulator:
        p, c, s = job
        return Simulator.from_profile(p.replace(**{"run.seed": s}), c.lower())

    # First pass: just past the nominal laps (FIRST_PASS_LAPS). A flight is deterministic
    # by seed, so a flight that has not finished its laps is flown again from the start
    # to the full flight_duration: the samples up to the end of the statistics window,
    # and so every statistic, are those of one flight of flight_duration.
    results = _run_by_duration(
        [sim(j) for j in jobs], [_first_pass_duration(j[0]) for j in jobs], progress
    )
    again = [
        i
        for i, (j, r) in enumerate(zip(jobs, results, strict=True))
        if not _finished(r, j[0]) and _first_pass_duration(j[0]) < flight_duration(j[0])
    ]
    if again:
        redo = _run_by_duration(
            [sim(jobs[i]) for i in again], [flight_duration(jobs[i][0]) for i in again], progress
        )
        for i, r in zip(again, redo, strict=True):
            results[i] = r
    rows = []
    flights: dict[int, list[FlightResult]] = {}
    windows: dict[int, tuple[float, float]] = {}
    warnings: list[str] = []
    for (p, c, s), res in zip(jobs, results, strict=True):
        assert res is not None
        r = res
        agl = p["stats"]["agl_m"]
        masks, win, warns = segment_masks(r, p)
        warnings += [f"flight {p.flight} {c} seed {s}: {w}" for w in warns]
        if s == (p["run"]["seeds"] if seeds is None else seeds)[0]:
            flights.setdefault(p.flight, []).append(r)
            windows[p.flight] = win
        for seg, m in masks.items():
            st: dict[str, Any]
            if m.any():
                st = dict(window_stats(r, m, agl))
            else:  # warned by segment_masks: the same keys, no values
                st = dict.fromkeys(window_stats(r, np.ones(len(r.t), dtype=bool), agl), math.nan)
            st.update(
                flight=p.flight,
                segment=seg,
                controller=c,
                seed=s,
                # Time spent in the segment (samples x step), s.
                duration_s=float(m.sum()) * float(p["run"]["dt"]),
                window_start_s=win[0],
                window_end_s=win[1],
            )
            rows.append(st)
    return pd.DataFrame(rows), flights, windows, warnings


def flight_table(per_seed: pd.DataFrame) -> pd.DataFrame:
    """The ``flight_tables.csv`` contract from per-seed rows.

    Parameters
    ----------
    per_seed : pandas.DataFrame

    Returns
    -------
    pandas.DataFrame
        Columns ``flight``, ``segment``, ``controller``, ``duration_s``, then for every
        quantity ``_sim`` (mean over seeds), ``_sim_sd`` (std over seeds), ``_true``,
        ``_paper``; ``beta_aero_{mean,std}_deg`` (and ``_sd``); ``seeds``.
    """
    keys = ["flight", "segment", "controller"]
    g = per_seed.groupby(keys, sort=False)
    mean = g.mean(numeric_only=True)
    sd = g.std(ddof=0, numeric_only=True)
    out = mean[["duration_s"]].copy()
    for q in _QUANT:
        out[f"{q}_sim"] = mean[q]
        out[f"{q}_sim_sd"] = sd[q]
        # The same statistic from the true state (equal to _sim on sensors "ideal").
        out[f"{q}_true"] = mean[f"true_{q}"]
    for q in ("beta_aero_mean_deg", "beta_aero_std_deg"):
        out[q] = mean[q]
        out[f"{q}_sd"] = sd[q]
    out["seeds"] = g.size()
    out = out.reset_index()
    paper = _paper_long().rename(columns={q: f"{q}_paper" for q in _QUANT})
    out = out.merge(paper, on=keys, how="left")
    out["flight"] = out["flight"].astype(int)
    return out


def ratio_table(per_seed: pd.DataFrame) -> pd.DataFrame:
    """The ``ratios.csv`` contract: AOTC / RATC ratios per flight and segment.

    The simulated ratio is the mean over seeds of the per-seed ratio (AOTC and RATC of one
    seed fly the same gusts); ``_sim_sd`` is its spread over seeds. The paper's ratios use
    :func:`paper_rms`.

    Parameters
    ----------
    per_seed : pandas.DataFrame

    Returns
    -------
    pandas.DataFrame
        ``flight``, ``segment``, ``{roll_rms,lat_std,img150_rms,img450_rms}_{sim,paper}``
        and ``..._sim_sd``.
    """
    cols = {
        "roll_rms": "roll_rms_deg",
        "lat_std": "lat_std_m",
        "img150_rms": "img150_rms_m",
        "img450_rms": "img450_rms_m",
    }
    paper = _paper_long().set_index(["flight", "segment", "controller"])
    rows = []
    for (fl, seg), g in per_seed.groupby(["flight", "segment"], sort=False):
        a = g[g.controller == "AOTC"].set_index("seed")
        b = g[g.controller == "RATC"].set_index("seed")
        row: dict[str, Any] = {"flight": int(fl), "segment": seg}
        for name, col in cols.items():
            r = (a[col] / b[col]).dropna()
            row[f"{name}_sim"] = float(r.mean())
            row[f"{name}_paper"] = float(
                paper.loc[(fl, seg, "AOTC"), col] / paper.loc[(fl, seg, "RATC"), col]
            )
            row[f"{name}_sim_sd"] = float(r.std(ddof=0))
        rows.append(row)
    out = pd.DataFrame(rows)
    order = [
        "flight",
        "segment",
        *[f"{n}_{s}" for n in cols for s in ("sim", "paper")],
        *[f"{n}_sim_sd" for n in cols],
    ]
    return out[order]


#: Cells the agreement summary counts: spreads and RMS (means are reported beside the
#: paper's but not counted: several printed means are near zero, e.g. -0.04 m, where a
#: ratio says nothing).
AGREEMENT_CELLS = (
    "img150_std_m img150_rms_m img450_std_m img450_rms_m lat_std_m roll_std_deg roll_rms_deg "
    "beta_std_deg"
).split()


def agreement(table: pd.DataFrame, ratios: pd.DataFrame, tol: float = 0.25) -> pd.DataFrame:
    """Sim / paper for every counted cell and every ratio.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`flight_table`.
    ratios : pandas.DataFrame
        From :func:`ratio_table`.
    tol : float
        A cell agrees when ``|sim / paper - 1| <= tol``.

    Returns
    -------
    pandas.DataFrame
        ``kind`` (cell | ratio), ``flight``, ``segment``, ``controller`` ("AOTC/RATC" for
        ratios), ``quantity``, ``sim``, ``paper``, ``sim_over_paper``, ``within``, ``main``
        (one of the four segments the aims count).
    """
    rows = []
    main = set(MAIN_SEGMENTS)
    for _, r in table.iterrows():
        for q in AGREEMENT_CELLS:
            p = r[f"{q}_paper"]
            if pd.isna(p):
                continue
            rows.append(("cell", r.flight, r.segment, r.controller, q, r[f"{q}_sim"], p))
    for _, r in ratios.iterrows():
        for q in ("roll_rms", "lat_std", "img150_rms", "img450_rms"):
            rows.append(
                ("ratio", r.flight, r.segment, "AOTC/RATC", q, r[f"{q}_sim"], r[f"{q}_paper"])
            )
    df = pd.DataFrame(
        rows, columns=["kind", "flight", "segment", "controller", "quantity", "sim", "paper"]
    )
    df["sim_over_paper"] = df["sim"] / df["paper"]
    df["within"] = (df["sim_over_paper"] - 1).abs() <= tol
    df["main"] = [(int(f), s) in main for f, s in zip(df.flight, df.segment, strict=True)]
    return df


def aims(table: pd.DataFrame, ratios: pd.DataFrame) -> dict[str, Any]:
    """The issue's aims measured on the four main segments (GoPro not counted).

    Parameters
    ----------
    table, ratios : pandas.DataFrame

    Returns
    -------
    dict
        ``ratios_gt1`` (of 12), ``ratios_within30`` (of 12), ``img450_within35`` (of 8).
    """
    main = set(MAIN_SEGMENTS)
    rs = ratios[[(int(f), s) in main for f, s in zip(ratios.flight, ratios.segment, strict=True)]]
    vals = []
    for q in ("roll_rms", "img150_rms", "img450_rms"):
        vals += list(zip(rs[f"{q}_sim"], rs[f"{q}_paper"], strict=True))
    tb = table[[(int(f), s) in main for f, s in zip(table.flight, table.segment, strict=True)]]
    i450 = list(zip(tb.img450_rms_m_sim, tb.img450_rms_m_paper, strict=True))
    return {
        "ratios": len(vals),
        "ratios_gt1": sum(s > 1 for s, _ in vals),
        "ratios_within30": sum(abs(s / p - 1) <= 0.30 for s, p in vals),
        "img450_rows": len(i450),
        "img450_within35": sum(abs(s / p - 1) <= 0.35 for s, p in i450),
    }


def run_compare(
    profile: str | Path | Profile | Sequence[Profile] = "paper",
    seeds: Sequence[int] | None = None,
    progress: bool | None = None,
    *,
    wind_mps: float | None = None,
    gusts: str | float | None = None,
    aircraft: str | None = None,
) -> CompareResult:
    """Fly AOTC and RATC of each flight of a profile set for every seed and tabulate.

    Parameters
    ----------
    profile : str, Path, Profile or sequence of Profile
        ``"paper"`` (calibrated, default), ``"designed"``, a shipped name, a TOML path.
    seeds : sequence of int, optional
        Override the profiles' ``run.seeds``.
    progress : bool or None
        Show a tqdm bar (None: only on a terminal).
    wind_mps, gusts, aircraft : optional
        Override ``wind.speed_mps``, ``wind.gusts`` and ``airframe.preset`` (the latter
        resets ``airframe.side_force_scale`` to 1) of every profile.

    Returns
    -------
    CompareResult
    """
    profs = (
        list(profile) if isinstance(profile, list | tuple) else load_set(profile)  # type: ignore[arg-type]
    )
    if seeds is not None and not list(seeds):
        raise ParameterError("`seeds` must name at least one seed")
    upd: dict[str, Any] = {}
    if wind_mps is not None:
        upd["wind.speed_mps"] = float(wind_mps)
    if gusts is not None:
        upd["wind.gusts"] = gusts
    if aircraft is not None:
        upd.update({"airframe.preset": aircraft, "airframe.side_force_scale": 1.0})
    if upd:
        profs = [p.replace(**upd) for p in profs]
    flights_seen = [p.flight for p in profs]
    if len(set(flights_seen)) != len(flights_seen):
        raise ParameterError(f"profiles must be distinct flights, got {flights_seen}")
    show = sys.stderr.isatty() if progress is None else progress
    t0 = time.perf_counter()
    per_seed, flights, windows, warnings = fly(profs, seeds, show)
    elapsed = time.perf_counter() - t0
    table = flight_table(per_seed)
    ratios = ratio_table(per_seed)
    used = tuple(int(s) for s in (profs[0]["run"]["seeds"] if seeds is None else seeds))
    return CompareResult(
        per_seed,
        table,
        ratios,
        agreement(table, ratios),
        flights,
        {p.flight: plan_for(p) for p in profs},
        {p.flight: p for p in profs},
        windows,
        warnings,
        elapsed,
        used,
    )


def _pm(m: float, s: float) -> str:
    if m is None or (isinstance(m, float) and math.isnan(m)):
        return "-"
    return f"{m:6.1f}±{s:4.1f}"


def _actuator_text(p: Profile) -> str:
    """The profile's actuator dynamics in words."""
    a = p["actuators"]
    parts = [
        f"{k} {a[k]:g} {u}"
        for k, u in (("tau_s", "s"), ("rate_limit_deg_s", "deg/s"), ("delay_s", "s"))
        if a.get(k)
    ]
    if a.get("limit_deg"):
        parts.append(f"limit {a['limit_deg']:g} deg")
    return "(" + ", ".join(parts) + ")" if parts else "none (surfaces follow the command)"


def format_tables(res: CompareResult) -> str:
    """The flight tables as text, simulated beside the paper's values.

    Parameters
    ----------
    res : CompareResult

    Returns
    -------
    str
    """
    out = io.StringIO()
    if res.warnings:
        out.write(f"WARNING: {len(res.warnings)} warnings, listed at the end.\n")
    for f, p in sorted(res.profiles.items()):
        w = p["wind"]
        pl = p["plan"]
        win = res.windows.get(f, (math.nan, math.nan))
        out.write(
            f"Flight {f} ({p.name}): {airframe_description(p)}\n"
            f"  plan {pl['kind']} at {pl['altitude_m']:g} m AGL, {pl['airspeed_mps']:g} m/s, "
            f"{pl['laps']:g} laps; wind {w['speed_mps']:g} m/s from {w['from_deg']:g} deg, "
            f"gusts x{gust_scale(p):.3g} of Dryden light; sensors {p['sensors']['preset']}, "
            f"actuators {_actuator_text(p)}; statistics window "
            f"[{win[0]:.0f} s, {win[1]:.0f} s] (warm-up excluded)\n"
        )
        opts = [
            k for k in ("course_compensation", "moment_compensation") if p["autopilot"]["ratc"][k]
        ]
        out.write(
            f"  RATC options beyond the paper: {', '.join(opts)}\n"
            if opts
            else "  RATC as in the paper (psi_c = chi_c, no compensation)\n"
        )
    out.write(f"\nAll tables: {CONVENTION}.\n{ESTIMATE_NOTE}.\n")
    out.write(
        f"Simulated rows: mean ± std within each flight, averaged over {len(res.seeds)} seeds "
        f"{list(res.seeds)}; [brackets] = spread (std) of that statistic over the seeds.\n\n"
    )
    hdr = (
        f"{'row':<24}{'img150 mean±std':>16}{'img450 mean±std':>16}{'rms450 [seeds]':>17}"
        f"{'lateral mean±std':>17}{'roll mean±std':>15}{'beta mean±std':>15}\n"
    )
    out.write("Flight tables (m, deg; sim row then paper row)\n" + hdr)
    for _, r in res.table.iterrows():
        name = f"#{r.flight} {r.controller} ({r.segment})"
        out.write(
            f"{name:<24}{_pm(r.img150_mean_m_sim, r.img150_std_m_sim):>16}"
            f"{_pm(r.img450_mean_m_sim, r.img450_std_m_sim):>16}"
            f"{r.img450_rms_m_sim:7.1f} [{r.img450_rms_m_sim_sd:4.1f}]  "
            f"{_pm(r.lat_mean_m_sim, r.lat_std_m_sim):>15}"
            f"{_pm(r.roll_mean_deg_sim, r.roll_std_deg_sim):>15}"
            f"{_pm(r.beta_mean_deg_sim, r.beta_std_deg_sim):>15}\n"
        )
        out.write(
            f"{'   paper':<24}{_pm(r.img150_mean_m_paper, r.img150_std_m_paper):>16}"
            f"{_pm(r.img450_mean_m_paper, r.img450_std_m_paper):>16}"
            f"{r.img450_rms_m_paper:7.1f}{'*' if (r.flight, r.controller) == (2, 'RATC') else ' '}"
            f"{'':8}{_pm(r.lat_mean_m_paper, r.lat_std_m_paper):>15}"
            f"{_pm(r.roll_mean_deg_paper, r.roll_std_deg_paper):>15}"
            f"{_pm(r.beta_mean_deg_paper, r.beta_std_deg_paper):>15}\n"
        )
    out.write(
        "* paper RMS = sqrt(mean^2 + std^2) of its row: flight 2 / RATC prints 26.3 m, its "
        "mean and std give 23.4 m (used).\n"
        "beta = GPS course minus IMU heading, as the paper estimated it; aerodynamic "
        "sideslip in flight_tables.csv (beta_aero_*).\n"
    )
    out.write("\nAOTC / RATC ratios: sim [spread over seeds] | paper\n")
    out.write(
        f"{'flight':<18}{'roll RMS':>22}{'lateral std':>22}{'img150 RMS':>22}{'img450 RMS':>22}\n"
    )
    for _, r in res.ratios.iterrows():
        cells = "".join(
            f"{r[f'{q}_sim']:7.2f} [{r[f'{q}_sim_sd']:4.2f}] |{r[f'{q}_paper']:5.2f}"
            for q in ("roll_rms", "lat_std", "img150_rms", "img450_rms")
        )
        out.write(f"#{r.flight} {r.segment:<15}{cells}\n")
    ag = res.agreement
    cells = ag[ag.kind == "cell"]
    rat = ag[ag.kind == "ratio"]
    out.write("\nAgreement (sim / paper; within 25 %)\n")
    for (fl, seg), g in rat.groupby(["flight", "segment"], sort=False):
        out.write(
            f"  #{fl} {seg:<12} ratios "
            + "  ".join(
                f"{r.quantity} x{r.sim_over_paper:.2f}{'' if r.within else '!'}"
                for _, r in g.iterrows()
            )
            + "\n"
        )
    out.write(
        f"  cells (spreads and RMS of every row incl. GoPro): {int(cells.within.sum())} of "
        f"{len(cells)} within 25 %\n"
        f"  ratios: {int(rat.within.sum())} of {len(rat)} within 25 %\n"
    )
    worst = cells.assign(dev=(cells.sim_over_paper - 1).abs()).sort_values("dev").tail(5)
    out.write(
        "  furthest cells: "
        + "; ".join(
            f"#{r.flight} {r.controller} {r.segment} {r.quantity} x{r.sim_over_paper:.2f}"
            for _, r in worst.iterrows()
        )
        + "\n"
    )
    a = aims(res.table, res.ratios)
    out.write(
        f"  aims (4 main segments, GoPro not counted): ratios > 1: {a['ratios_gt1']} of "
        f"{a['ratios']}; ratios within 30 %: {a['ratios_within30']} of {a['ratios']}; "
        f"img450 RMS within 35 %: {a['img450_within35']} of {a['img450_rows']} rows\n"
    )
    out.write(
        "  lateral means (not tuned for; see the notebook 02 for the mechanisms): "
        + "; ".join(
            f"#{r.flight} {r.controller} {r.segment} {r.lat_mean_m_sim:+.1f} | {r.lat_mean_m_paper:+.1f}"
            for _, r in res.table.iterrows()
        )
        + "\n"
    )
    if res.warnings:
        out.write("\nWARNINGS\n" + "".join(f"  {w}\n" for w in res.warnings))
    return out.getvalue()


def write_outputs(res: CompareResult, out_dir: Path) -> list[Path]:
    """Write ``ratios.csv``, ``flight_tables.csv``, ``per_seed.csv``, ``agreement.csv``,
    ``tables.txt`` and one figure per flight.

    Parameters
    ----------
    res : CompareResult
    out_dir : Path
        Output folder (created).

    Returns
    -------
    list of Path
        Files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wingslevel import plots

    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    for name, df in (
        ("ratios", res.ratios),
        ("flight_tables", res.table),
        ("per_seed", res.per_seed),
        ("agreement", res.agreement),
    ):
        p = out_dir / f"{name}.csv"
        df.to_csv(p, index=False)
        files.append(p)
    p = out_dir / "tables.txt"
    p.write_text(format_tables(res))
    files.append(p)
    for f, rs in sorted(res.flights.items()):
        prof = res.profiles[f]
        fig = plots.compare_figure(rs, res.plans[f], prof["stats"]["agl_m"], convention="paper")
        fig.suptitle(
            f"Flight {f}: {rs[0].plan} ({prof.name}, seed {res.seeds[0]}); paper sign "
            "convention (lateral + left)",
            fontsize="medium",
        )
        fig.tight_layout(rect=(0, 0, 1, 0.97))
        p = out_dir / f"flight{f}_{prof['plan']['kind']}.png"
        fig.savefig(p, dpi=80)
        plt.close(fig)
        files.append(p)
    return files


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``wingslevel compare``.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit code.
    """
    ap = argparse.ArgumentParser(prog="wingslevel compare", description=__doc__.splitlines()[0])
    ap.add_argument(
        "--profile",
        default="paper",
        help="'paper' (calibrated, default), 'designed' (textbook design), a shipped name "
        "or a TOML path",
    )
    ap.add_argument("--out", type=Path, default=Path("compare-out"), help="output folder")
    ap.add_argument("--seeds", type=int, default=None, help="number of gust seeds (1..N)")
    ap.add_argument("--wind", type=float, default=None, help="override wind speed, m/s")
    ap.add_argument("--gusts", default=None, help="override gusts: a name or a scale")
    ap.add_argument("--aircraft", default=None, choices=Aircraft.presets())
    ap.add_argument("--no-figures", action="store_true", help="CSV and text only")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    if a.seeds is not None and a.seeds < 1:
        ap.error("--seeds must be >= 1")
    gusts: str | float | None = a.gusts
    if gusts is not None:
        try:
            gusts = float(gusts)
        except ValueError:
            pass
    try:
        res = run_compare(
            a.profile,
            None if a.seeds is None else list(range(1, a.seeds + 1)),
            progress=not a.quiet and None,
            wind_mps=a.wind,
            gusts=gusts,
            aircraft=a.aircraft,
        )
    except WingslevelError as e:
        print(f"wingslevel compare: {e}", file=sys.stderr)
        return 2
    print(format_tables(res))
    print(f"flights flown in {res.elapsed_s:.1f} s")
    if a.no_figures:
        res.flights = {}
    files = write_outputs(res, a.out)
    print(f"wrote {len(files)} files to {a.out}/: " + ", ".join(f.name for f in files))
    for w in res.warnings:
        print(f"warning: {w}", file=sys.stderr)
    return 0
