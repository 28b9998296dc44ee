"""Automatic gain tuning for minimum image error (``wl.tune``, ``wingslevel tune``).

Searches the roll and heading (or course) loop designs, the guidance gains, the slew rate
and the blend share for the smallest image-error RMS at a chosen AGL, over a set of winds
and seeds on every plan of a profile set, with :func:`scipy.optimize.differential_evolution`
(fixed seed, deferred updating, the population of a generation flown as one
:func:`wingslevel.sweep`, so it scales out on the same executors).

Constraints, each per plan (defaults of :class:`Limits` in brackets):

* image-error RMS at the AGL (no worse than the start: every plan improves or stays);
* aerodynamic sideslip RMS, ``hypot(beta_aero_mean, beta_aero_std)`` (at most 20 % above
  the start's);
* rudder-saturated share of the window (at most 15 %, or the start's if higher);
* lateral-error RMS, ``hypot(lat_mean, lat_std)`` (no worse than the start);
* roll-loop stability margins from python-control on the loop model of
  :mod:`wingslevel.design`: the PD roll loop broken at the aileron,
  ``L(s) = (k_p + k_d s) a_phi2 / (s (s + a_phi1))`` (the derivative acts on the measured
  rate), gain margin >= 6 dB and phase margin >= 45 deg by default.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wingslevel import design
from wingslevel._core import linear_model, roll_gains, trim
from wingslevel.conventions import renamed
from wingslevel.errors import ParameterError
from wingslevel.profiles import Profile, aircraft_for, build_simulator, load_set
from wingslevel.sweeps.sweep import sweep

__all__ = [
    "DEFAULTS",
    "Limits",
    "Parameter",
    "TuneResult",
    "parameters_for",
    "roll_margins",
    "tune",
]

#: Library defaults of the loop designs (used when a profile leaves a gain unset).
DEFAULTS: dict[str, float] = {
    "roll_wn": 15.0,
    "roll_zeta": 0.707,
    "heading_wn": 6.0,
    "heading_zeta": 0.9,
    "course_zeta": 1.0,
    "w_chi": 10.0,
    "slew_rate_deg_s": 0.0,
}

#: Slew rates below this are "slewing off" (0), deg/s.
SLEW_OFF_BELOW = 1.0


@dataclass(frozen=True)
class Parameter:
    """One searched value.

    Attributes
    ----------
    key : str
        Dotted profile key, e.g. ``"autopilot.ratc.roll_wn"``.
    lo, hi : float
        Search range.
    """

    key: str
    lo: float
    hi: float


def parameters_for(scheme: str) -> list[Parameter]:
    """The default search space of a scheme.

    Parameters
    ----------
    scheme : {"aotc", "ratc", "blended"}

    Returns
    -------
    list of Parameter
    """
    if scheme not in ("aotc", "ratc", "blended"):
        raise ParameterError(f"`scheme` must be 'aotc', 'ratc' or 'blended', got {scheme!r}")
    a = f"autopilot.{scheme}"
    ps = [Parameter(f"{a}.roll_wn", 5.0, 25.0), Parameter(f"{a}.roll_zeta", 0.5, 1.5)]
    if scheme in ("ratc", "blended"):
        ps += [Parameter(f"{a}.heading_wn", 1.5, 12.0), Parameter(f"{a}.heading_zeta", 0.5, 1.5)]
    if scheme in ("aotc", "blended"):
        ps += [Parameter(f"{a}.course_zeta", 0.5, 2.0), Parameter(f"{a}.w_chi", 3.0, 30.0)]
    ps += [
        Parameter("guidance.k_path", 0.005, 0.08),
        Parameter("guidance.k_orbit", 0.5, 10.0),
        Parameter(f"{a}.slew_rate_deg_s", 0.0, 60.0),
    ]
    if scheme == "blended":
        ps.append(Parameter("autopilot.kappa", 0.0, 1.0))
    return ps


@dataclass(frozen=True)
class Limits:
    """Constraint limits per plan (means over winds and seeds).

    Attributes
    ----------
    img_rms_m : float or None
        Image-error RMS at the AGL (``None``: the start's, so no plan gets worse).
    beta_rms_deg : float or None
        Aerodynamic sideslip RMS (``None``: the start's x ``1 + beta_slack``).
    beta_slack : float
        Allowed relative rise of the sideslip RMS over the start's (default 20 %).
    rudder_sat_share : float or None
        Share of the window with the rudder saturated (``None``: 15 %, or the start's
        share if higher).
    lat_rms_m : float or None
        Lateral-error RMS (``None``: the start's).
    gain_margin_db, phase_margin_deg : float
        Lower limits of the roll loop's margins.
    """

    img_rms_m: float | None = None
    beta_rms_deg: float | None = None
    beta_slack: float = 0.2
    rudder_sat_share: float | None = None
    lat_rms_m: float | None = None
    gain_margin_db: float = 6.0
    phase_margin_deg: float = 45.0

    def resolve(self, start: dict[str, float]) -> dict[str, float]:
        """The limits of one plan given the start's metrics.

        Parameters
        ----------
        start : dict
            ``img_rms_m``, ``beta_rms_deg``, ``rudder_sat_share``, ``lat_rms_m`` of the
            start on the plan.

        Returns
        -------
        dict
        """
        return {
            "img_rms_m": start["img_rms_m"] if self.img_rms_m is None else self.img_rms_m,
            "beta_rms_deg": start["beta_rms_deg"] * (1 + self.beta_slack)
            if self.beta_rms_deg is None
            else self.beta_rms_deg,
            "rudder_sat_share": max(0.15, start["rudder_sat_share"])
            if self.rudder_sat_share is None
            else self.rudder_sat_share,
            "lat_rms_m": start["lat_rms_m"] if self.lat_rms_m is None else self.lat_rms_m,
            "gain_margin_db": self.gain_margin_db,
            "phase_margin_deg": self.phase_margin_deg,
        }


def _value(p: Profile, key: str) -> float:
    parts = key.split(".")
    v: Any = p
    for k in parts:
        v = v.get(k) if isinstance(v, dict | Profile) else None
    if v is None:
        v = DEFAULTS[parts[-1]]
    return float(v)


def roll_margins(profile: Profile, roll_wn: float, roll_zeta: float) -> tuple[float, float]:
    """Gain margin (dB, ``inf`` when the phase never crosses -180 deg) and phase margin
    (deg) of the roll loop designed for ``(roll_wn, roll_zeta)`` on the profile's airframe
    at its airspeed (python-control ``stability_margins``).

    Parameters
    ----------
    profile : Profile
    roll_wn, roll_zeta : float

    Returns
    -------
    tuple of float
    """
    import control as ct

    lm = _linear_model(profile)
    kp, kd = roll_gains(lm.a_phi1, lm.a_phi2, roll_wn, roll_zeta)
    gm, pm, *_ = ct.stability_margins(ct.tf([kd, kp], [1.0]) * design.roll_plant(lm))
    return (math.inf if not np.isfinite(gm) else 20 * math.log10(gm)), float(pm)


_LM: dict[tuple[Any, ...], Any] = {}


def _linear_model(p: Profile) -> Any:
    a = p["airframe"]
    key = (a["preset"], a["side_force_scale"], a["roll_beta_scale"], p["plan"]["airspeed_mps"])
    if key not in _LM:
        ac = aircraft_for(p)
        _LM[key] = linear_model(ac, trim(ac, p["plan"]["airspeed_mps"]))
    return _LM[key]


@dataclass
class TuneResult:
    """Output of :func:`tune`.

    Attributes
    ----------
    start, best : dict
        Parameter values (dotted keys) of the starting design and of the chosen point.
    per_plan : pandas.DataFrame
        Per plan: the metrics of the start and of the chosen point (``*_start``,
        ``*_tuned``), and the image-RMS ratio tuned / start.
    evaluations : pandas.DataFrame
        Every candidate flown: parameters, objective, per-plan metrics, ``feasible``.
    pareto : pandas.DataFrame
        Non-dominated candidates (mean image RMS vs mean sideslip RMS over plans) among
        those meeting every other constraint.
    profiles : list of Profile
        The chosen point applied to each profile (accepted by ``compare`` and
        ``Simulator.from_profile``).
    poles : pandas.DataFrame
        Closed-loop poles of the chosen gains per plan and loop (python-control).
    limits : dict
        Limits applied per plan.
    agl_m : float
        Height of the image error tuned for, m (``agl`` is its deprecated alias).
    """

    start: dict[str, float]
    best: dict[str, float]
    per_plan: pd.DataFrame
    evaluations: pd.DataFrame
    pareto: pd.DataFrame
    profiles: list[Profile]
    poles: pd.DataFrame
    limits: dict[str, dict[str, float]] = field(default_factory=dict)
    agl_m: float = 450.0

    @property
    def agl(self) -> float:
        """Deprecated alias of :attr:`agl_m`."""
        import warnings

        warnings.warn(
            "TuneResult.agl is deprecated, use TuneResult.agl_m; the old name goes in the next "
            "minor version",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.agl_m

    def plot_pareto(self, ax: Any = None) -> Any:
        """Image-error RMS against sideslip RMS: every candidate, the front, start, chosen.

        Parameters
        ----------
        ax : matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        e = self.evaluations
        ax.scatter(e.beta_rms_deg, e.img_rms_m, s=10, c="0.7", label="candidates")
        f = self.pareto.sort_values("beta_rms_deg")
        ax.plot(f.beta_rms_deg, f.img_rms_m, "o-", color="C0", label="Pareto front")
        for name, d, m in (("start", self.start, "s"), ("chosen", self.best, "*")):
            r = e[e._key == _key(d)].iloc[0]
            ax.plot(r.beta_rms_deg, r.img_rms_m, m, ms=12, label=name)
        ax.set_xlabel("sideslip RMS, mean over plans [deg]")
        ax.set_ylabel(f"image-error RMS at {self.agl_m:g} m, mean over plans [m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
        return ax.figure

    def write(self, out_dir: str | Path) -> list[Path]:
        """Write ``pareto.csv``, ``evaluations.csv``, ``per_plan.csv``, ``poles.csv``,
        ``pareto.png`` and one tuned profile TOML per plan (``<name>-tuned.toml``, ``/`` as
        ``_``).

        Parameters
        ----------
        out_dir : path

        Returns
        -------
        list of Path
        """
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = []
        for name, df in (
            ("pareto", self.pareto),
            ("evaluations", self.evaluations.drop(columns="_key")),
            ("per_plan", self.per_plan),
            ("poles", self.poles.astype({"pole": str})),
        ):
            files.append(out / f"{name}.csv")
            df.to_csv(files[-1], index=False)
        fig = self.plot_pareto()
        files.append(out / "pareto.png")
        fig.savefig(files[-1], dpi=80)
        plt.close(fig)
        for p in self.profiles:
            files.append(out / f"{p.name.replace('/', '_')}.toml")
            files[-1].write_text(p.to_toml())
        return files


def _key(d: dict[str, float]) -> tuple[float, ...]:
    return tuple(round(float(v), 12) for v in d.values())


def _snap(params: Sequence[Parameter], x: np.ndarray) -> dict[str, float]:
    out = {}
    for p, v in zip(params, x, strict=True):
        v = float(np.clip(v, p.lo, p.hi))
        if p.key.endswith("slew_rate_deg_s") and v < SLEW_OFF_BELOW:
            v = 0.0
        out[p.key] = v
    return out


@renamed(agl="agl_m")
def tune(
    profile: str | Path | Profile | Sequence[Profile] = "designed",
    scheme: str | None = None,
    agl_m: float = 450.0,
    winds: Sequence[tuple[float, float]] = ((3.0, 270.0), (6.0, 0.0)),
    seeds: Sequence[int] = (1, 2),
    budget: int = 60,
    popsize: int = 1,
    parameters: Sequence[Parameter] | None = None,
    limits: Limits | None = None,
    duration_s: float | None = None,
    executor: object = None,
    seed: int = 0,
    progress: bool = False,
) -> TuneResult:
    """Tune the gains of one scheme for minimum image-error RMS at ``agl_m``.

    Parameters
    ----------
    profile : str, Path, Profile or list of Profile
        The plans and the starting design (default ``"designed"``: the textbook design on
        the paper's three plans).
    scheme : {"aotc", "ratc", "blended"}, optional
        Scheme tuned (default the first profile's ``autopilot.scheme``).
    agl_m : float
        Height of the image error, m (``agl`` is its deprecated alias).
    winds : sequence of (speed m/s, from deg)
        Steady winds flown (the profiles' gusts are kept).
    seeds : sequence of int
        Gust seeds flown at every wind (the same for every candidate).
    budget : int
        Candidates flown at most (each flies plans x winds x seeds flights).
    popsize : int
        Population multiplier of differential evolution (population = popsize x number of
        parameters, at least 5).
    parameters : sequence of Parameter, optional
        Search space (default :func:`parameters_for`).
    limits : Limits, optional
        Constraint limits (default :class:`Limits`: image and lateral RMS no worse than the
        start on each plan, sideslip RMS at most 20 % above it, rudder saturated at most
        15 % of the time, roll margins 6 dB and 45 deg).
    duration_s : float, optional
        Cap the flights at this time (``run.duration_s``), s.
    executor : optional
        As in :func:`wingslevel.sweep`.
    seed : int
        Seed of the optimiser.
    progress : bool
        Progress bar of each generation's sweep.

    Returns
    -------
    TuneResult

    Raises
    ------
    ParameterError
        Bad scheme, winds, seeds, budget or AGL.
    """
    from scipy.optimize import NonlinearConstraint, differential_evolution

    profs = list(profile) if isinstance(profile, list | tuple) else load_set(profile)  # type: ignore[arg-type]
    scheme = scheme or profs[0]["autopilot"]["scheme"]
    params = list(parameters or parameters_for(scheme))
    if not (math.isfinite(agl_m) and 0 < agl_m <= 10000):
        raise ParameterError(f"`agl_m` must be in (0, 10000] m, got {agl_m!r}")
    if not winds or not seeds:
        raise ParameterError("`winds` and `seeds` must each name at least one value")
    if budget < 2:
        raise ParameterError(f"`budget` must be at least 2 candidates, got {budget!r}")
    lim = limits or Limits()
    fixed: dict[str, Any] = {
        "paper.segments": ["whole"],
        "stats.agl_m": [float(agl_m)],
        "autopilot.scheme": scheme,
    }
    if duration_s is not None:
        fixed["run.duration_s"] = float(duration_s)
    base = [p.replace(**fixed) for p in profs]
    names = [p.name for p in base]
    start = _snap(params, np.array([_value(base[0], p.key) for p in params]))
    tag = f"img{float(agl_m):g}_rms_m"
    cache: dict[tuple[float, ...], dict[str, Any]] = {}
    order: list[dict[str, Any]] = []

    def metrics(cands: list[dict[str, float]]) -> None:
        new = [c for c in cands if _key(c) not in cache]
        new = list({_key(c): c for c in new}.values())
        if not new:
            return
        grid = [
            {**c, "wind.speed_mps": float(w), "wind.from_deg": float(d), "run.seed": int(s)}
            for c in new
            for w, d in winds
            for s in seeds
        ]
        df = sweep(grid, base, executor=executor, progress=progress)
        df["beta_rms_deg"] = np.hypot(df.beta_aero_mean_deg, df.beta_aero_std_deg)
        keys = [p.key for p in params]
        g = df.groupby(["flight", *keys], sort=False)[
            [tag, "beta_rms_deg", "rudder_sat_share", "lat_rms_m"]
        ].mean()
        for c in new:
            row: dict[str, Any] = dict(c)
            for n in names:
                m = g.loc[(n, *c.values())]
                row[f"{n}:img_rms_m"] = float(m[tag])
                row[f"{n}:beta_rms_deg"] = float(m.beta_rms_deg)
                row[f"{n}:rudder_sat_share"] = float(m.rudder_sat_share)
                row[f"{n}:lat_rms_m"] = float(m.lat_rms_m)
                wn = c.get(
                    f"autopilot.{scheme}.roll_wn", _value(base[0], f"autopilot.{scheme}.roll_wn")
                )
                zt = c.get(
                    f"autopilot.{scheme}.roll_zeta",
                    _value(base[0], f"autopilot.{scheme}.roll_zeta"),
                )
                gm, pm = roll_margins(base[names.index(n)], wn, zt)
                row[f"{n}:gain_margin_db"] = gm
                row[f"{n}:phase_margin_deg"] = pm
            for q in ("img_rms_m", "beta_rms_deg", "rudder_sat_share", "lat_rms_m"):
                row[q] = float(np.mean([row[f"{n}:{q}"] for n in names]))
            cache[_key(c)] = row
            order.append(row)

    metrics([start])
    s0 = cache[_key(start)]
    qs = ("img_rms_m", "beta_rms_deg", "rudder_sat_share", "lat_rms_m")
    limit_of = {n: lim.resolve({q: s0[f"{n}:{q}"] for q in qs}) for n in names}

    def violations(row: dict[str, Any]) -> list[float]:
        v = []
        for n in names:
            L = limit_of[n]
            for q in ("img_rms_m", "beta_rms_deg", "rudder_sat_share", "lat_rms_m"):
                # Relative excess (absolute for a zero limit, e.g. no rudder saturation).
                den = L[q] if L[q] > 0 else 1.0
                v.append((row[f"{n}:{q}"] - L[q]) / den)
            v.append((L["gain_margin_db"] - row[f"{n}:gain_margin_db"]) / L["gain_margin_db"])
            v.append((L["phase_margin_deg"] - row[f"{n}:phase_margin_deg"]) / L["phase_margin_deg"])
        return [float(np.clip(x, -1e6, 1e6)) for x in v]

    def objective_value(row: dict[str, Any]) -> float:
        # Mean over plans of the image RMS relative to the start: plans weigh equally.
        return float(np.mean([row[f"{n}:img_rms_m"] / s0[f"{n}:img_rms_m"] for n in names]))

    def cands_of(x: np.ndarray) -> list[dict[str, float]]:
        x = np.asarray(x, float)
        x = x[:, None] if x.ndim == 1 else x
        return [_snap(params, x[:, j]) for j in range(x.shape[1])]

    def obj(x: np.ndarray) -> np.ndarray:
        cs = cands_of(x)
        metrics(cs)
        return np.array([objective_value(cache[_key(c)]) for c in cs])

    def con(x: np.ndarray) -> np.ndarray:
        cs = cands_of(x)
        metrics(cs)
        return np.array([violations(cache[_key(c)]) for c in cs]).T

    n = len(params)
    pop = max(5, popsize * n)
    maxiter = max(1, budget // pop - 1)
    differential_evolution(
        obj,
        [(p.lo, p.hi) for p in params],
        x0=np.array(list(start.values())),
        popsize=max(1, -(-pop // n)),
        maxiter=maxiter,
        rng=seed,
        vectorized=True,
        updating="deferred",
        polish=False,
        init="sobol" if pop >= 2 else "latinhypercube",
        tol=0.0,
        constraints=NonlinearConstraint(con, -np.inf, 0.0),
    )
    ev = pd.DataFrame(order)
    ev["objective"] = [objective_value(r) for r in order]
    viol = np.array([violations(r) for r in order])
    ev["feasible"] = (viol <= 0).all(axis=1)
    ev["_key"] = [_key({p.key: r[p.key] for p in params}) for r in order]
    # The chosen point: the best feasible candidate (the start is feasible by default).
    feas = ev[ev.feasible]
    best_row = (feas if len(feas) else ev).sort_values("objective", kind="stable").iloc[0]
    best = {p.key: float(best_row[p.key]) for p in params}
    # Pareto front: every constraint but the sideslip one met.
    nb = len(names)
    per = viol.reshape(len(order), nb, 6)
    other = np.delete(per, 1, axis=2).reshape(len(order), -1)
    cand = ev[(other <= 0).all(axis=1)]
    pts = cand[["img_rms_m", "beta_rms_deg"]].to_numpy()
    keep = [
        not np.any(np.all(pts <= pts[i], axis=1) & np.any(pts < pts[i], axis=1))
        for i in range(len(pts))
    ]
    pareto = cand[keep].sort_values("beta_rms_deg").drop(columns="_key").reset_index(drop=True)
    tuned = [
        p.replace(**best).replace(
            **{
                "name": f"{p.name}-tuned",
                "description": f"{p['description']} -- tuned by wingslevel tune at {agl_m:g} m",
            }
        )
        for p in profs
    ]
    # The given segments and AGLs of each profile are kept (tuning flew 'whole' only).
    rows = []
    for plan_name in names:
        rows.append(
            {
                "plan": plan_name,
                **{
                    f"{q}_start": s0[f"{plan_name}:{q}"]
                    for q in ("img_rms_m", "beta_rms_deg", "rudder_sat_share", "lat_rms_m")
                },
                **{
                    f"{q}_tuned": best_row[f"{plan_name}:{q}"]
                    for q in ("img_rms_m", "beta_rms_deg", "rudder_sat_share", "lat_rms_m")
                },
                "img_rms_ratio": best_row[f"{plan_name}:img_rms_m"] / s0[f"{plan_name}:img_rms_m"],
                "gain_margin_db": best_row[f"{plan_name}:gain_margin_db"],
                "phase_margin_deg": best_row[f"{plan_name}:phase_margin_deg"],
            }
        )
    return TuneResult(
        start,
        best,
        pd.DataFrame(rows),
        ev,
        pareto,
        tuned,
        designed_poles(tuned, scheme),
        limit_of,
        float(agl_m),
    )


def designed_poles(profiles: Sequence[Profile], scheme: str) -> pd.DataFrame:
    """Closed-loop poles of each profile's gains (the Simulator's synthesised gains on the
    loop models of :mod:`wingslevel.design`): roll, and the RATC heading loop and/or the
    AOTC course loop (successive loop closure around the roll loop).

    Parameters
    ----------
    profiles : sequence of Profile
    scheme : str

    Returns
    -------
    pandas.DataFrame
        ``plan``, ``loop``, ``pole`` (complex), ``wn`` (rad/s), ``zeta``.
    """
    import control as ct

    rows = []
    for p in profiles:
        lm = _linear_model(p)
        g = build_simulator(p, scheme).gains()
        loops = {"roll": design.roll_closed_loop(lm, g["roll_kp"], g["roll_kd"])}
        if scheme in ("ratc", "blended"):
            loops["heading"] = design.heading_closed_loop(lm, g["heading_kp"], g["heading_kd"])
        if scheme in ("aotc", "blended"):
            va = p["plan"]["airspeed_mps"]
            loops["course"] = design.course_closed_loop(
                lm, g["roll_kp"], g["roll_kd"], g["course_kp"], g["course_ki"], va
            )
        for name, sys_ in loops.items():
            for s in np.sort_complex(ct.poles(sys_)):
                wn = abs(s)
                rows.append(
                    {
                        "plan": p.name,
                        "loop": name,
                        "pole": complex(s),
                        "wn": float(wn),
                        "zeta": float(-s.real / wn) if wn > 0 else 1.0,
                    }
                )
    return pd.DataFrame(rows)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``wingslevel tune``.

    Parameters
    ----------
    argv : sequence of str, optional

    Returns
    -------
    int
        Exit code.
    """
    ap = argparse.ArgumentParser(prog="wingslevel tune", description=__doc__.splitlines()[0])
    ap.add_argument("--profile", default="designed", help="profile set, name or TOML path")
    ap.add_argument("--scheme", default=None, choices=("aotc", "ratc", "blended"))
    ap.add_argument("--agl", type=float, default=450.0, help="image-error height, m")
    ap.add_argument(
        "--wind",
        action="append",
        default=None,
        metavar="SPEED@FROM",
        help="steady wind m/s @ from-deg, repeatable (default 3@270 and 6@0)",
    )
    ap.add_argument("--seeds", type=int, default=2, help="gust seeds 1..N")
    ap.add_argument("--budget", type=int, default=60, help="candidates flown at most")
    ap.add_argument("--duration", type=float, default=None, help="cap flights at this time, s")
    ap.add_argument("--seed", type=int, default=0, help="optimiser seed")
    ap.add_argument("--out", type=Path, default=Path("tune-out"), help="output folder")
    a = ap.parse_args(argv)
    try:
        winds = [tuple(float(v) for v in w.split("@")) for w in a.wind] if a.wind else None
    except ValueError:
        ap.error("--wind must be SPEED@FROM, e.g. 6@270")
    if winds and any(len(w) != 2 for w in winds):
        ap.error("--wind must be SPEED@FROM, e.g. 6@270")
    if a.seeds < 1:
        ap.error("--seeds must be >= 1")
    try:
        res = tune(
            a.profile,
            a.scheme,
            a.agl,
            winds or ((3.0, 270.0), (6.0, 0.0)),  # type: ignore[arg-type]
            list(range(1, a.seeds + 1)),
            a.budget,
            duration_s=a.duration,
            seed=a.seed,
            progress=sys.stderr.isatty(),
        )
    except ParameterError as e:
        print(f"wingslevel tune: {e}", file=sys.stderr)
        return 2
    with pd.option_context("display.width", 160, "display.max_columns", 20):
        print("chosen point:", {k: round(v, 4) for k, v in res.best.items()})
        print(res.per_plan.round(3).to_string(index=False))
        print("\nPareto front (image RMS vs sideslip RMS, means over plans):")
        print(res.pareto[[*res.best, "img_rms_m", "beta_rms_deg"]].round(3).to_string(index=False))
        print("\ndesigned poles of the chosen gains:")
        print(res.poles.round(3).to_string(index=False))
    files = res.write(a.out)
    print(f"wrote {len(files)} files to {a.out}/: " + ", ".join(f.name for f in files))
    return 0
