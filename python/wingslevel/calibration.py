"""Calibrate the paper's three flight profiles to its flight tables (``wingslevel calibrate``).

What is fitted (the unknowns the paper leaves open, shared by the three flights):

* ``side_force_scale`` in [0.2, 1.0]: factor on every C_Y term of the Aerosonde standing
  in for the unpublished Minion. The paper: the Minion "had considerably smaller C_Y terms"
  than the Aerosonde, so at most 1; its RATC sideslip was "200-400 % higher" than the
  Aerosonde simulation's, which for the same turn (side force ~ C_Y beta) points to a scale
  of about 1/5 to 1/2, hence the lower bound 0.2;
* ``roll_beta_scale`` in [0.25, 1.25]: factor on the Aerosonde's dihedral effect
  ``C_ell_beta`` = -0.13 (rolling moment per sideslip). RATC holds its corrections with
  sideslip, so ``C_ell_beta beta`` is the steady rolling moment its roll loop must hold;
  the paper's roll loop is a PD (see below), which holds a steady moment only with a
  steady roll error, so this term sets RATC's roll mean in the orbit. The paper gives no
  Minion coefficient. Lower bound: the Zagi flying wing of Beard & McLain (appendix E,
  no dihedral, no fin), -0.0285 = 0.22 of the Aerosonde's, rounded up since the Minion
  has a fin and rudder; upper bound 1.25 (*assumed*: more dihedral than the Aerosonde, a
  high-wing trainer);
* ``gust_scale`` in [0.25, 2.0]: Dryden intensity as a multiple of "light" (the paper:
  light winds). 2 is "moderate" at low altitude (Beard & McLain table 4.1: 2.12 against
  1.06 m/s), the most that
  "light" can stretch to; a quarter of light is nearly calm air;
* ``roll_wn`` in [5, 15] rad/s: the roll-loop natural frequency. The paper lowered it in
  hardware from its simulation design after oscillations, so at most the simulation
  design's 15 rad/s; below 5 rad/s the Beard & McLain bandwidth separation (course loop
  at roll_wn / w_chi, w_chi 10) leaves a course loop slower than 0.5 rad/s;
* ``heading_wn`` in [6, 20] rad/s: RATC heading-loop natural frequency. The paper: "the
  RATC yaw natural frequency was kept high instead of being lowered like the roll loop",
  so at least the simulation design's 6 rad/s. It also says the yaw natural frequency was
  "nearly double that of the roll controller"; on the stand-in airframe (with the servos
  and the VN200 estimate below) the heading loop oscillates from about 12 rad/s (roll std
  17-23 deg on flight 1 at roll wn 9.3 / heading wn 12.1, 7 / 13.3, 12 / 19.2), so the
  ratio is not imposed: the fit can only stay below it;
* ``k_orbit`` in [1, 12]: the orbit follower's gain (not stated by the paper; 1 is a
  sluggish capture of the 300 m orbits, 12 at the edge of the roll loop's bandwidth).

* ``roll_ki_per_kp`` in [0, 2.5] 1/s: the roll loop's integral gain as a share of its
  proportional gain (``roll_ki = roll_ki_per_kp * roll_kp``, the PI zero; 0 is a PD). The
  paper designs its autopilot "based on the methods found in" Beard & McLain 2012, whose
  roll-attitude hold (chapter 6) has an optional integrator ``k_i_phi`` to reject the
  steady rolling-moment disturbance ``d_phi2``, chosen small by root locus; the paper does
  not say whether its hardware kept it. In RATC that disturbance is the dihedral moment
  ``C_ell_beta beta`` of the skid, so the integrator decides RATC's roll mean in turns: a
  PD holds it with a standing bank, an integrator trims it out. The flight tables identify
  it (RATC roll means of -0.8 to 2.6 deg with sideslips of 6-10 deg). Upper bound: half
  the lowest ``roll_wn`` (5 rad/s), keeping the PI zero well below the loop's natural
  frequency, as the book's small ``k_i_phi`` does. The same share is flown by both schemes
  and all flights (one roll loop).

What is set by rule, not fitted:

* the servos (``actuators``): the paper gives no servo data, and a servo lag moves AOTC's
  rows only (0.10 s instead of 0.05 s: AOTC's roll up on every flight, RATC's nearly
  unchanged, objective 3.50 -> 4.04 on seeds 1-2), so it cannot serve the RATC rows that
  miss; the servos are fixed from typical figures rather than fitted: first-order lag ``tau_s = 0.05`` s (a
  small-signal bandwidth of about 3 Hz, the typical figure for standard hobby servos;
  *assumed*, no servo datasheet states a time constant); rate limit 160 deg/s at the
  surface (a standard servo's no-load speed, 0.19 s / 60 deg at 6 V on the Futaba S3003
  datasheet, = 316 deg/s at the shaft, halved by a linkage giving +-30 deg of surface for
  +-60 deg of shaft, *assumed*); transport delay 0.01 s (half the 20 ms frame of the
  standard 50 Hz servo PWM: the mean wait for the next pulse);
* common: 150 m AGL, 3 m/s wind from the west, airspeed 25 m/s, line gain k_path 0.02
  1/m; sensors "vn200" (the paper's aircraft flew on a VN200 IMU/GPS estimate, so the
  autopilot and guidance fly on the onboard EKF and the table cells are computed from the
  estimate, as the paper's were from onboard data);
* plan geometry from the paper's AOTC roll cells, by a two-state model of AOTC flight
  (a fraction f of the time in turns at bank phi_t, the rest wings level): with the row's
  roll mean m and std s, ``f = m^2 / (m^2 + s^2)``, ``phi_t = (m^2 + s^2) / |m|``, turn
  radius ``R = V^2 / (g tan phi_t)`` and straight legs sized so the turns take the fraction
  f of a lap (figure-eight squares; rectangle of aspect 2:1). The circle's radius comes
  from its AOTC roll the same way. These AOTC roll cells are consumed by the rule and not
  in the objective;
* flight 1: no slewing; "course gains lowered": k_path x 0.75 and the AOTC course loop
  bandwidth x 0.75 (``w_chi`` 10 -> 13.3);
* flight 2: the base settings;
* flight 3: slewing on (20 deg/s, about three times the fillet turn rate); "path and RATC
  gains increased": k_path x 1.5 and the RATC heading wn x 1.25.

Objective: the sum over the four main segments (flight 1 halves, flight 2, flight 3; 8 rows)
of ``w (log(sim / paper))^2`` for the cells img150 RMS and img450 RMS (weight 1), RATC roll
RMS (weight 1), lateral std (weight 0.25: the simulated AOTC's estimated lateral error
stays far tighter than the paper's, see the report's unmatched cells) and the one main
sideslip cell the paper prints (flight 1 second half, RATC, beta std, weight 1; it bounds
the skid that ``side_force_scale`` sets): 29 cells, 7 fitted unknowns + 5 geometry values
by rule, against the paper's 66 independent printed cells of those rows. The 12 AOTC / RATC
ratios of roll RMS, img150 RMS and img450 RMS on the four main segments (the paper's
finding) enter too, weight 1 each (:data:`RATIO_WEIGHTS`): they are functions of the RMS
cells, so they weight the contrast between the schemes rather than add information.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wingslevel import _core
from wingslevel.compare import MAIN_SEGMENTS, flight_table, fly, paper_tables, ratio_table
from wingslevel.errors import ParameterError
from wingslevel.profiles import Profile, data_dir
from wingslevel.sim import Simulator

__all__ = [
    "PARAMETERS",
    "CalibrationResult",
    "Parameter",
    "calibrate",
    "geometry_rule",
    "paper_profiles",
    "roll_ki_per_kp",
]

G = _core.G_DEFAULT
VA = 25.0
COMMAND = "wingslevel calibrate --write"


@dataclass(frozen=True)
class Parameter:
    """One fitted unknown: name, bounds, start and what it stands for."""

    name: str
    lo: float
    hi: float
    start: float
    doc: str


#: The fitted unknowns (shared by the three flights).
PARAMETERS: tuple[Parameter, ...] = (
    Parameter(
        "side_force_scale", 0.2, 1.0, 0.8, "factor on every C_Y of the Aerosonde (paper: < 1)"
    ),
    Parameter(
        "roll_beta_scale",
        0.25,
        1.25,
        0.6,
        "factor on the Aerosonde's C_ell_beta -0.13 (dihedral effect; small UAVs -0.03..-0.16)",
    ),
    Parameter("gust_scale", 0.25, 2.0, 0.55, "Dryden intensity / light (2 = moderate)"),
    Parameter("roll_wn", 5.0, 15.0, 7.9, "roll-loop wn, rad/s (<= the 15 of the sim design)"),
    Parameter("heading_wn", 6.0, 20.0, 6.6, "RATC heading wn (flights 1-2), rad/s (>= 6)"),
    Parameter("k_orbit", 1.0, 12.0, 6.0, "orbit-follower gain"),
    Parameter(
        "roll_ki_per_kp",
        0.0,
        2.5,
        0.3,
        "roll-loop integral gain / roll_kp, 1/s (0 = PD; Beard & McLain 2012 ch. 6 k_i_phi)",
    ),
)

#: Servo dynamics of every surface, fixed by rule from typical figures (see the module
#: notes): the table cells do not constrain them.
ACTUATORS = {"tau_s": 0.05, "rate_limit_deg_s": 160.0, "delay_s": 0.01}

#: The sensor class of the paper's aircraft (the paper: a VN200 IMU/GPS), set by rule.
SENSORS = "vn200"

#: Nelder-Mead's initial step, as a share of each unknown's range.
SIMPLEX_STEP = 0.15

#: Objective cells and weights (per main row; RATC rows only for roll).
WEIGHTS = {
    "img150_rms_m": 1.0,
    "img450_rms_m": 1.0,
    "roll_rms_deg": 1.0,
    "lat_std_m": 0.25,
    "beta_std_deg": 1.0,
}


def geometry_rule(paper: pd.DataFrame | None = None) -> dict[int, dict[str, float]]:
    """Plan geometry of each flight from the paper's AOTC roll mean and std (two-state rule).

    Parameters
    ----------
    paper : pandas.DataFrame, optional
        The paper's tables (default the shipped copy).

    Returns
    -------
    dict
        Flight to plan keys (``side_m`` / ``fillet_radius_m``, ``radius_m``, ``length_m`` /
        ``width_m`` / ``fillet_radius_m``).
    """
    p = paper_tables() if paper is None else paper
    out: dict[int, dict[str, float]] = {}
    for fl, segs in ((1, ("first_half", "second_half")), (2, ("whole",)), (3, ("whole",))):
        rows = p[(p.flight == fl) & (p.controller == "AOTC") & p.segment.isin(segs)]
        m = float(np.mean(np.abs(rows.roll_mean_deg)))
        s = float(np.mean(rows.roll_std_deg))
        f = m * m / (m * m + s * s)
        phi_t = math.radians((m * m + s * s) / m)
        r = _core.min_turn_radius(VA, phi_t, G)
        if fl == 1:
            side = 2 * r + 2 * math.pi * r * (1 - f) / f / 4
            out[1] = {"side_m": round(side, 1), "fillet_radius_m": round(r, 1)}
        elif fl == 2:
            out[2] = {"radius_m": round(r, 1)}
        else:
            lw = 4 * r + math.pi * r * (1 - f) / f
            out[3] = {
                "length_m": round(2 * lw / 3, 1),
                "width_m": round(lw / 3, 1),
                "fillet_radius_m": round(r, 1),
            }
    return out


def paper_profiles(
    values: dict[str, float], seeds: Sequence[int] = (1, 2, 3, 4, 5)
) -> list[Profile]:
    """The three flight profiles for given fitted values (rules as in the module notes).

    Parameters
    ----------
    values : dict
        One value per :data:`PARAMETERS` name.
    seeds : sequence of int
        ``run.seeds`` of the profiles.

    Returns
    -------
    list of Profile
    """
    missing = [p.name for p in PARAMETERS if p.name not in values]
    if missing:
        raise ParameterError(f"`values` lacks {missing}")
    geo = geometry_rule()
    sf, rb, gs, rw, hw, ko, kr = (float(values[p.name]) for p in PARAMETERS)
    out = []
    for fl in (1, 2, 3):
        kind = {1: "figure_eight", 2: "circle", 3: "rectangle"}[fl]
        laps = {1: 2.0, 2: 4.0, 3: 3.0}[fl]
        segs = {1: ["first_half", "second_half"], 2: ["whole"], 3: ["whole", "gopro"]}[fl]
        k_path = 0.02 * {1: 0.75, 2: 1.0, 3: 1.5}[fl]
        aotc: dict[str, Any] = {"roll_wn": rw}
        ratc: dict[str, Any] = {"roll_wn": rw, "heading_wn": hw * (1.25 if fl == 3 else 1.0)}
        if fl == 1:
            aotc["w_chi"] = 10.0 / 0.75
        if fl == 3:
            aotc["slew_rate_deg_s"] = 20.0
            ratc["slew_rate_deg_s"] = 20.0
        desc = {
            1: "Paper flight 1 (10/28/2015): square figure-eight, no slewing, course gains lowered",
            2: "Paper flight 2 (10/28/2015): large circle",
            3: "Paper flight 3 (11/23/2015): rectangle, slewing on, path and RATC gains increased, GoPro segment",
        }[fl]
        d: dict[str, Any] = {
            "name": f"paper/flight{fl}",
            "description": desc,
            "paper": {"flight": fl, "segments": segs},
            "airframe": {
                "preset": "aerosonde",
                "side_force_scale": round(sf, 4),
                "roll_beta_scale": round(rb, 4),
                "stands_in_for": (
                    "the paper's Minion (parameters unpublished; its side force was much "
                    "smaller than the Aerosonde's)"
                ),
            },
            "actuators": dict(ACTUATORS),
            "sensors": {"preset": SENSORS},
            "wind": {"speed_mps": 3.0, "from_deg": 270.0, "gusts": round(gs, 4)},
            "plan": {
                "kind": kind,
                "airspeed_mps": VA,
                "altitude_m": 150.0,
                **geo[fl],
                "clockwise": True,
                "laps": laps,
            },
            "guidance": {"chi_inf_deg": 60.0, "k_path": k_path, "k_orbit": round(ko, 4)},
            "autopilot": {
                "scheme": "ratc",
                "aotc": {k: round(v, 4) if isinstance(v, float) else v for k, v in aotc.items()},
                "ratc": {k: round(v, 4) if isinstance(v, float) else v for k, v in ratc.items()},
            },
            "run": {"seed": int(seeds[0]), "seeds": [int(s) for s in seeds], "duration_s": 1800.0},
            "stats": {"warmup_s": 60.0, "agl_m": [150.0, 450.0]},
        }
        # The roll integral as a share of each scheme's synthesised roll_kp (which depends
        # on roll_wn and the trim only, not on the integral).
        for scheme in ("aotc", "ratc"):
            kp = _roll_kp(Profile(d), scheme)
            d["autopilot"][scheme]["roll_ki"] = round(kr * kp, 6)
        out.append(Profile(d))
    return out


def _roll_kp(profile: Profile, scheme: str) -> float:
    """The roll loop's proportional gain that ``scheme`` of ``profile`` synthesises."""
    return float(Simulator.from_profile(profile, scheme).gains()["roll_kp"])


def roll_ki_per_kp(profile: Profile, scheme: str = "ratc") -> float:
    """The ``roll_ki_per_kp`` a profile flies: its ``roll_ki`` over the synthesised ``roll_kp``.

    Parameters
    ----------
    profile : Profile
    scheme : {"aotc", "ratc"}

    Returns
    -------
    float
        1/s (0 for a PD roll loop).
    """
    ki = float(profile["autopilot"][scheme]["roll_ki"])
    return ki / _roll_kp(profile.replace(**{f"autopilot.{scheme}.roll_ki": 0.0}), scheme)


#: The paper's finding, the AOTC / RATC ratios of the four main segments, also enter the
#: objective (weight each). They are functions of the RMS cells, not further cells: they
#: weight the contrast between the schemes that the paper reports.
RATIO_WEIGHTS = {"roll_rms": 1.0, "img150_rms": 1.0, "img450_rms": 1.0}


def _objective_terms(
    per_seed: pd.DataFrame, flights: Sequence[int]
) -> tuple[np.ndarray, list[str]]:
    """Weighted log residuals of the cells and of the ratios of ``flights``."""
    r1, n1 = _residuals(flight_table(per_seed), flights)
    r2, n2 = _ratio_residuals(ratio_table(per_seed), flights)
    return np.concatenate([r1, r2]), n1 + n2


def _ratio_residuals(ratios: pd.DataFrame, flights: Sequence[int]) -> tuple[np.ndarray, list[str]]:
    """Weighted log residuals of the AOTC / RATC ratios of the main segments of ``flights``."""
    res = []
    names = []
    for fl, seg in MAIN_SEGMENTS:
        if fl not in flights:
            continue
        r = ratios[(ratios.flight == fl) & (ratios.segment == seg)].iloc[0]
        for q, w in RATIO_WEIGHTS.items():
            res.append(math.sqrt(w) * math.log(max(r[f"{q}_sim"], 1e-9) / r[f"{q}_paper"]))
            names.append(f"#{fl} AOTC/RATC {seg} {q}")
    return np.array(res), names


def _residuals(table: pd.DataFrame, flights: Sequence[int]) -> tuple[np.ndarray, list[str]]:
    """Weighted log residuals of the objective cells of ``flights``."""
    res = []
    names = []
    for fl, seg in MAIN_SEGMENTS:
        if fl not in flights:
            continue
        for c in ("AOTC", "RATC"):
            r = table[(table.flight == fl) & (table.segment == seg) & (table.controller == c)]
            r = r.iloc[0]
            for q, w in WEIGHTS.items():
                if q == "roll_rms_deg" and c == "AOTC":
                    continue  # consumed by the geometry rule
                sim, pap = r[f"{q}_sim"], r[f"{q}_paper"]
                if not np.isfinite(pap):
                    continue  # the paper prints sideslip for one main row only
                res.append(math.sqrt(w) * math.log(max(sim, 1e-9) / pap))
                names.append(f"#{fl} {c} {seg} {q}")
    return np.array(res), names


@dataclass
class CalibrationResult:
    """Output of :func:`calibrate`.

    Attributes
    ----------
    values : dict
        Fitted value per unknown.
    sigma : dict
        1-sigma uncertainty per unknown from the objective's curvature (NaN: not
        constrained by the cells).
    objective : float
        Final objective (sum of weighted squared log residuals).
    n_cells, n_parameters, n_rule : int
        Objective table cells, fitted unknowns, values set by the geometry rule.
    residuals : pandas.DataFrame
        Cell, weighted log residual and sim / paper.
    loo : pandas.DataFrame
        Leave-one-flight-out predictions: held-out flight's cells (sim, paper, ratio)
        with the values fitted on the other two.
    loo_values : dict
        Held-out flight to the values fitted without it.
    evaluations : int
    elapsed_s : float
    n_ratios : int
        AOTC / RATC ratios in the objective besides the cells (functions of them).
    profiles : list of Profile
        The calibrated ``paper`` profiles.
    """

    values: dict[str, float]
    sigma: dict[str, float]
    objective: float
    n_cells: int
    n_parameters: int
    n_rule: int
    residuals: pd.DataFrame
    loo: pd.DataFrame
    loo_values: dict[int, dict[str, float]] = field(default_factory=dict)
    evaluations: int = 0
    elapsed_s: float = 0.0
    profiles: list[Profile] = field(default_factory=list)
    n_ratios: int = 0


def _fit(
    flights: Sequence[int],
    seeds: Sequence[int],
    budget: int,
    start: dict[str, float] | None = None,
    log: Callable[[str], None] | None = None,
) -> tuple[dict[str, float], float, int, Callable[[np.ndarray], float]]:
    """Nelder-Mead on the unit box of :data:`PARAMETERS` (scipy.optimize.minimize)."""
    from scipy.optimize import minimize

    lo = np.array([p.lo for p in PARAMETERS])
    hi = np.array([p.hi for p in PARAMETERS])
    x0 = np.array([(start or {}).get(p.name, p.start) for p in PARAMETERS])
    count = [0]
    cache: dict[tuple[float, ...], float] = {}

    def values(u: np.ndarray) -> dict[str, float]:
        x = lo + np.clip(u, 0.0, 1.0) * (hi - lo)
        return {p.name: float(v) for p, v in zip(PARAMETERS, x, strict=True)}

    def obj(u: np.ndarray) -> float:
        key = tuple(np.round(np.clip(u, 0, 1), 10))
        if key in cache:
            return cache[key]
        count[0] += 1
        v = values(u)
        profs = [p for p in paper_profiles(v, seeds) if p.flight in flights]
        per_seed, _, _, _ = fly(profs, seeds)
        r, _ = _objective_terms(per_seed, flights)
        j = float(np.sum(r**2))
        cache[key] = j
        if log is not None:
            log(
                f"flights {''.join(map(str, flights))} eval {count[0]}: objective {j:.4f} at "
                + ", ".join(f"{k} {x:.4g}" for k, x in v.items())
            )
        return j

    u0 = (x0 - lo) / (hi - lo)
    # Initial simplex: a step of SIMPLEX_STEP of each range (inwards at a bound), so a
    # short budget explores the box rather than 5 % around the start (scipy's default).
    simplex = [u0.copy()]
    for i in range(len(u0)):
        v = u0.copy()
        v[i] = v[i] + SIMPLEX_STEP if v[i] + SIMPLEX_STEP <= 1.0 else v[i] - SIMPLEX_STEP
        simplex.append(v)
    res = minimize(
        obj,
        u0,
        method="Nelder-Mead",
        bounds=[(0.0, 1.0)] * len(PARAMETERS),
        options={
            "maxfev": budget,
            "xatol": 1e-3,
            "fatol": 1e-4,
            "initial_simplex": np.array(simplex),
        },
    )
    return values(res.x), float(res.fun), count[0], obj


def calibrate(
    budget: int = 60,
    seeds: Sequence[int] = (1, 2, 3),
    loo: bool = True,
    loo_budget: int | None = None,
    start: dict[str, float] | None = None,
    uncertainty: bool = True,
    log: Callable[[str], None] | None = None,
) -> CalibrationResult:
    """Fit :data:`PARAMETERS` to the paper's tables and predict each flight left out.

    Parameters
    ----------
    budget : int
        Objective evaluations of the main fit (each flies 3 flights x 2 schemes x seeds).
    seeds : sequence of int
        Gust seeds of every evaluation (the same in all: common random numbers).
    loo : bool
        Also run the leave-one-flight-out fits.
    loo_budget : int, optional
        Evaluations of each leave-one-out fit (default ``budget // 2``).
    start : dict, optional
        Start values (default :data:`PARAMETERS` starts).
    uncertainty : bool
        Estimate each unknown's 1-sigma from the objective's curvature (2 evaluations per
        unknown); off: NaN.
    log : callable, optional
        Called with one line per objective evaluation (progress).

    Returns
    -------
    CalibrationResult
    """
    if budget < 1:
        raise ParameterError(f"`budget` must be >= 1 evaluation, got {budget}")
    if not list(seeds):
        raise ParameterError("`seeds` must name at least one seed")
    t0 = time.perf_counter()
    vals, _, n, obj = _fit((1, 2, 3), seeds, budget, start, log)
    # Objective profile: curvature along each unknown at the optimum (unit box, step h).
    lo = np.array([p.lo for p in PARAMETERS])
    hi = np.array([p.hi for p in PARAMETERS])
    u = (np.array([vals[p.name] for p in PARAMETERS]) - lo) / (hi - lo)
    profs = paper_profiles(vals, seeds)
    per_seed, _, _, _ = fly(profs, seeds)
    r, names = _objective_terms(per_seed, (1, 2, 3))
    n_ratios = sum(1 for c in names if "AOTC/RATC" in c)
    dof = max(len(r) - len(PARAMETERS), 1)
    s2 = float(np.sum(r**2)) / dof
    sigma: dict[str, float] = {}
    h = 0.05
    for i, p in enumerate(PARAMETERS):
        if not uncertainty:
            sigma[p.name] = math.nan
            continue
        up, dn = u.copy(), u.copy()
        up[i] = min(u[i] + h, 1.0)
        dn[i] = max(u[i] - h, 0.0)
        jp, jm, j0 = obj(up), obj(dn), obj(u)
        hp, hm = up[i] - u[i], u[i] - dn[i]
        c = 2 * (hm * (jp - j0) + hp * (jm - j0)) / (hp * hm * (hp + hm))  # d2J/du2
        sigma[p.name] = (
            float(math.sqrt(2 * s2 / c) * (p.hi - p.lo))
            if c > 0 and hp > 0 and hm > 0
            else math.nan
        )
    n += 2 * len(PARAMETERS) if uncertainty else 0
    resid = pd.DataFrame({"cell": names, "weighted_log_residual": r})
    w_all = {**WEIGHTS, **RATIO_WEIGHTS}
    resid["sim_over_paper"] = np.exp(r / np.sqrt([w_all[c.split()[-1]] for c in names]))
    loo_rows = []
    loo_values: dict[int, dict[str, float]] = {}
    if loo:
        for held in (1, 2, 3):
            train = tuple(f for f in (1, 2, 3) if f != held)
            v, _, k, _ = _fit(train, seeds, loo_budget or max(budget // 2, 1), vals, log)
            n += k
            loo_values[held] = v
            prof = [p for p in paper_profiles(v, seeds) if p.flight == held]
            ps, _, _, _ = fly(prof, seeds)
            tb = flight_table(ps)
            for _, row in tb.iterrows():
                for q in ("img150_rms_m", "img450_rms_m", "roll_rms_deg", "lat_std_m"):
                    loo_rows.append(
                        {
                            "held_out": held,
                            "segment": row.segment,
                            "controller": row.controller,
                            "quantity": q,
                            "sim": row[f"{q}_sim"],
                            "paper": row[f"{q}_paper"],
                        }
                    )
            for _, row in ratio_table(ps).iterrows():
                for q in ("roll_rms", "img150_rms", "img450_rms"):
                    loo_rows.append(
                        {
                            "held_out": held,
                            "segment": row.segment,
                            "controller": "AOTC/RATC",
                            "quantity": q,
                            "sim": row[f"{q}_sim"],
                            "paper": row[f"{q}_paper"],
                        }
                    )
    loo_df = pd.DataFrame(
        loo_rows, columns=["held_out", "segment", "controller", "quantity", "sim", "paper"]
    )
    loo_df["sim_over_paper"] = loo_df["sim"] / loo_df["paper"]
    return CalibrationResult(
        vals,
        sigma,
        float(np.sum(r**2)),
        len(r) - n_ratios,
        len(PARAMETERS),
        5,
        resid,
        loo_df,
        loo_values,
        n,
        time.perf_counter() - t0,
        paper_profiles(vals),
        n_ratios,
    )


def format_result(res: CalibrationResult) -> str:
    """A text report of a calibration.

    Parameters
    ----------
    res : CalibrationResult

    Returns
    -------
    str
    """
    lines = [
        f"Calibration: {res.n_parameters} fitted unknowns + {res.n_rule} geometry values by "
        f"rule, {res.n_cells} objective cells (the paper prints 66 independent cells on the "
        f"8 main rows) and the {res.n_ratios} AOTC/RATC ratios of them; objective {res.objective:.4f}; {res.evaluations} evaluations in "
        f"{res.elapsed_s:.0f} s",
        "Fitted (1 sigma from the objective's curvature):",
    ]
    for p in PARAMETERS:
        s = res.sigma.get(p.name, math.nan)
        lines.append(
            f"  {p.name:<18}{res.values[p.name]:8.3f} ± {s:6.3f}   in [{p.lo:g}, {p.hi:g}]  {p.doc}"
        )
    lines.append("Residuals (sim / paper; cells, then the ratios):")
    for _, r in res.residuals.iterrows():
        lines.append(f"  {r.cell:<40} x{r.sim_over_paper:5.2f}")
    if len(res.loo):
        lines.append(
            "Leave-one-flight-out: shared unknowns fitted on the other two flights, the "
            "held-out flight's own settings from the paper's description (rules):"
        )
        for held, v in res.loo_values.items():
            lines.append(
                f"  without flight {held}: " + ", ".join(f"{k} {x:.3g}" for k, x in v.items())
            )
        for _, r in res.loo.iterrows():
            lines.append(
                f"  predict #{r.held_out} {r.segment:<12}{r.controller:<10}{r.quantity:<14}"
                f"{r.sim:8.2f} | paper {r.paper:7.2f}  x{r.sim_over_paper:4.2f}"
            )
    lat = res.residuals[res.residuals.cell.str.contains("AOTC .* lat_std_m", regex=True)]
    lines.append(
        "Cells not matched and why: AOTC lateral std (sim / paper "
        f"x{lat.sim_over_paper.min():.2f}-{lat.sim_over_paper.max():.2f}, from the "
        f"{SENSORS} estimate): the autopilot flies on the estimate and holds the estimated "
        "position on the track, so the estimated lateral error (what onboard data shows) "
        "stays small; GPS drift moves the true track, not the estimated one. The paper's "
        "larger AOTC lateral scatter needs a disturbance the estimate sees (e.g. the paper's "
        "wind variation or its hardware roll oscillation), which the shared unknowns do not "
        "supply; flight 2 / RATC img450 RMS: the paper prints 26.3 m, its mean and std give "
        "23.4 m, used here."
    )
    beta = res.residuals[res.residuals.cell.str.contains("beta_std_deg")]
    circle = res.residuals[res.residuals.cell == "#2 RATC whole img150_rms_m"]
    if len(beta) and len(circle):
        lines.append(
            "RATC sideslip std (flight 1 second half, the one printed, x"
            f"{beta.sim_over_paper.iloc[0]:.2f}) with side_force_scale "
            f"{res.values['side_force_scale']:.3g} of its upper bound 1: the paper says the "
            "Minion's C_Y was considerably smaller, but on this stand-in a smaller C_Y widens "
            "RATC's skid in every turn (more dihedral roll on flight 1, a larger offset "
            "outside the circle, R tan(beta) / k_orbit) while the scatter of GPS course "
            "minus heading hardly grows, so the cells do not support it; flight 2 / RATC "
            f"img150 RMS (x{circle.sim_over_paper.iloc[0]:.2f}): at 150 m that row is mostly "
            "the lateral error, and RATC sits outside the orbit by that skid offset where the "
            "paper's sits 2.3 m inside (lateral means are reported, not fitted)."
        )
    return "\n".join(lines)


def write_profiles(
    profiles: Sequence[Profile], res: CalibrationResult, root: Path, command: str = COMMAND
) -> list[Path]:
    """Write calibrated profiles as TOML (tomli-w) with a header naming the command.

    Parameters
    ----------
    profiles : sequence of Profile
    res : CalibrationResult
    root : Path
        Folder of the ``paper`` set (``.../profiles/data/paper``).
    command : str
        The command line that regenerates them (written into each file).

    Returns
    -------
    list of Path
    """
    root.mkdir(parents=True, exist_ok=True)
    files = []
    fitted = ", ".join(
        f"{p.name} {res.values[p.name]:.3g} ± {res.sigma.get(p.name, math.nan):.2g}"
        for p in PARAMETERS
    )
    for p in profiles:
        prof = p.replace(
            **{
                "calibration.command": command,
                "calibration.note": (
                    f"fitted by wingslevel.calibration ({res.n_parameters} unknowns on "
                    f"{res.n_cells} cells and {res.n_ratios} ratios, objective "
                    f"{res.objective:.3f}): {fitted}; "
                    "geometry by the two-state rule from the paper's AOTC roll cells; "
                    "per-flight settings by the rules in wingslevel.calibration"
                ),
            }
        )
        header = (
            f"# {p['description']}\n# Generated by `{command}` (wingslevel.calibration); edit a "
            "copy, not this file.\n"
        )
        path = root / f"flight{p.flight}.toml"
        path.write_text(header + prof.to_toml())
        files.append(path)
    return files


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``wingslevel calibrate``.

    Parameters
    ----------
    argv : sequence of str, optional

    Returns
    -------
    int
    """
    ap = argparse.ArgumentParser(prog="wingslevel calibrate", description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=60, help="objective evaluations (main fit)")
    ap.add_argument("--loo-budget", type=int, default=None, help="evaluations per LOFO fit")
    ap.add_argument("--seeds", type=int, default=3, help="gust seeds per evaluation")
    ap.add_argument("--no-loo", action="store_true", help="skip leave-one-flight-out")
    ap.add_argument(
        "--write",
        action="store_true",
        help="write the shipped paper profiles (wingslevel/profiles/data/paper)",
    )
    ap.add_argument("--out", type=Path, default=None, help="write the profiles here instead")
    ap.add_argument(
        "--progress", action="store_true", help="print every objective evaluation to stderr"
    )
    ap.add_argument(
        "--start",
        default=None,
        help="start values NAME=VALUE,... (e.g. to resume from a --progress line)",
    )
    ap.add_argument("--no-sigma", action="store_true", help="skip the curvature uncertainty (NaN)")
    a = ap.parse_args(argv)
    if a.budget < 1 or a.seeds < 1:
        ap.error("--budget and --seeds must be >= 1")
    start: dict[str, float] | None = None
    if a.start:
        names = {p.name: p for p in PARAMETERS}
        start = {}
        for item in a.start.split(","):
            k, _, v = item.partition("=")
            k = k.strip()
            if k not in names:
                ap.error(f"--start: unknown unknown {k!r} (one of {sorted(names)})")
            try:
                x = float(v)
            except ValueError:
                ap.error(f"--start: {k} needs a number, got {v!r}")
            if not names[k].lo <= x <= names[k].hi:
                ap.error(f"--start: {k} = {x} outside [{names[k].lo:g}, {names[k].hi:g}]")
            start[k] = x

    def log(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    res = calibrate(
        a.budget,
        tuple(range(1, a.seeds + 1)),
        not a.no_loo,
        a.loo_budget,
        start=start,
        uncertainty=not a.no_sigma,
        log=log if a.progress else None,
    )
    print(format_result(res))
    if a.write or a.out is not None:
        root = a.out if a.out is not None else data_dir() / "paper"
        args = list(sys.argv[1:] if argv is None else argv)
        files = write_profiles(res.profiles, res, root, " ".join(["wingslevel calibrate", *args]))
        print("wrote " + ", ".join(str(f) for f in files))
    return 0
