"""Designed or fitted gains as ArduPlane (``.param``) and PX4 (``.params``) parameters.

Only gains with a real counterpart are exported; each value says how it was converted.
The others are listed with the nearest route to fly them, never mapped onto a parameter
that means something else.

Conventions
-----------
wingslevel's laws (``crates/wingslevel/src/autopilot``) act about trim, in radians, with
Beard & McLain's surface signs (a positive ``delta_r`` yaws left, a positive ``delta_e``
pitches down; ``delta_a`` rolls right):

- roll: ``delta_a = kp (phi_c - phi) - kd p`` (+ ``ki`` times the integral of the error);
- pitch: ``delta_e = kp (theta_c - theta) - kd q``;
- AOTC yaw damper: ``delta_r = kr * washout(r)`` (washout pole ``yaw_damper_pole``);
- RATC heading: ``delta_r = kp (psi_c - psi) - kd r``; course: a PI from course error to
  bank command.

Autopilots use "positive aileron rolls right, elevator pitches up, rudder yaws right", so
``gains_to_autopilot_signs`` flips the pitch and rudder gains of a design. Gains fitted
from a log (``wingslevel fit``) are already in autopilot signs (``signs="autopilot"``).

ArduPlane (``AP_RollController`` / ``AP_PitchController`` with ``AC_PID``, and
``AP_YawController``) works in degrees with a "notional" surface output of +-45 deg (4500
centi-degrees) = full servo throw. With ``c = throw_deg / 45`` (real surface degrees per
notional degree) and the airspeed scaler ``SCALING_SPEED / airspeed`` equal to 1 at the
design airspeed (``SCALING_SPEED`` is set to it), the roll law is
``delta = c [FF + P] / TCONST * e_phi - c P p``, hence ``P = kd / c`` and
``FF = kp TCONST / c - P``; the yaw damper is ``delta_rudder = -c DAMP hp(r)``, hence
``DAMP = kr / c``.

PX4 (``fw_rate_control`` and the attitude controller) works in rad/s with a normalised
torque command -1..1 that the control allocation turns into full servo travel (a standard
plane: the two ailerons with ``CA_SV_CS0/1_TRQ_R`` = -0.5/+0.5 give full aileron for a
roll command of 1). With the throw ``t`` (rad at full travel) and the airspeed scaling
``FW_AIRSPD_TRIM / airspeed`` equal to 1 at ``FW_AIRSPD_TRIM`` (set to the design airspeed),
``delta = t (FF + P) / FW_R_TC * e_phi - t P p``, hence ``FW_RR_P = kd / t`` and
``FW_RR_FF = kp FW_R_TC / t - FW_RR_P``; the yaw damper is ``FW_YR_P = kr / t``.

The time constant is free (both laws have one gain more than the PD): it is the
autopilot's default (ArduPlane 0.5 s, PX4 0.4 s) unless given; when that would make the
feed-forward negative it becomes ``kd / kp`` (feed-forward 0). Rate feedback must be
>= 0 on both autopilots: a design with ``kd < 0`` (the airframe's own damping already
exceeds the target) exports ``P = 0`` and the report gives the damping that results.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from wingslevel import autopilots
from wingslevel._core import Aircraft, synthesize
from wingslevel.errors import ParameterError

__all__ = [
    "ArduParam",
    "ParamExport",
    "export_params",
    "gains_to_autopilot_signs",
    "main",
    "read_ardupilot_params",
    "read_qgc_params",
]

ARDUPLANE_TCONST_DEFAULT = 0.5
"""``RLL2SRV_TCONST`` / ``PTCH2SRV_TCONST`` default (s)."""
PX4_TC_DEFAULT = 0.4
"""``FW_R_TC`` / ``FW_P_TC`` default (s)."""
NOTIONAL_THROW_DEG = 45.0
"""ArduPilot's notional full surface deflection (4500 centi-degrees)."""
MAV_PARAM_TYPE_REAL32 = 9
"""QGC ``.params`` type column for float parameters."""


@dataclass(frozen=True)
class ArduParam:
    """One exported parameter: name, value and how the value was obtained."""

    name: str
    value: float
    comment: str


@dataclass
class ParamExport:
    """Parameters for ArduPlane and PX4, and the gains that have no counterpart.

    Attributes
    ----------
    ardupilot, px4 : list of ArduParam
        Exported parameters.
    unmapped : list of (str, float, str)
        Gain name, value and the nearest route to fly it.
    notes : list of str
        Assumptions and departures (negative damping clamped, washout pole, ...).
    """

    ardupilot: list[ArduParam] = field(default_factory=list)
    px4: list[ArduParam] = field(default_factory=list)
    unmapped: list[tuple[str, float, str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def _header(self, title: str) -> list[str]:
        lines = [f"# {title}, written by wingslevel export-params"]
        lines += [f"# note: {n}" for n in self.notes]
        for name, value, route in self.unmapped:
            lines.append(f"# no counterpart: {name} = {value:.6g} -- {route}")
        return lines

    def ardupilot_text(self) -> str:
        """The ArduPlane ``.param`` file (``NAME,VALUE`` lines, ``#`` comments)."""
        lines = self._header("ArduPlane parameters")
        for p in self.ardupilot:
            lines.append(f"# {p.name}: {p.comment}")
            lines.append(f"{p.name},{p.value:.6g}")
        return "\n".join(lines) + "\n"

    def px4_text(self, sysid: int = 1, compid: int = 1) -> str:
        """The PX4 ``.params`` file in QGroundControl's format (tab separated
        ``vehicle-id component-id name value type``)."""
        lines = self._header("PX4 parameters (QGroundControl .params)")
        lines.append("# MAV ID\tCOMPONENT ID\tPARAM NAME\tVALUE (FLOAT)\tTYPE")
        for p in self.px4:
            lines.append(f"# {p.name}: {p.comment}")
            lines.append(f"{sysid}\t{compid}\t{p.name}\t{p.value:.9g}\t{MAV_PARAM_TYPE_REAL32}")
        return "\n".join(lines) + "\n"

    def write(self, ardupilot: str | Path | None = None, px4: str | Path | None = None) -> None:
        """Write either or both files."""
        if ardupilot is not None:
            Path(ardupilot).write_text(self.ardupilot_text())
        if px4 is not None:
            Path(px4).write_text(self.px4_text())


def gains_to_autopilot_signs(gains: Mapping[str, float]) -> dict[str, float]:
    """Design gains (simulation signs) -> autopilot signs (pitch and rudder laws flipped).

    Parameters
    ----------
    gains : mapping
        As ``spec.gains(aircraft)``.

    Returns
    -------
    dict
        Same names; ``pitch_*``, ``heading_*``, ``yaw_damper_kr`` and ``sideslip_*`` negated.
    """
    flip = (
        "pitch_kp",
        "pitch_kd",
        "heading_kp",
        "heading_kd",
        "yaw_damper_kr",
        "sideslip_kp",
        "sideslip_ki",
    )
    return {k: (-v if k in flip else v) for k, v in gains.items()}


@dataclass(frozen=True)
class _RateLaw:
    """PD (+I) on angle with rate damping as one autopilot's angle+rate loop."""

    p: float
    ff: float
    i: float
    tau: float
    clamped: bool


def _rate_law(kp: float, kd: float, ki: float, c: float, tau: float) -> _RateLaw:
    """``delta = c[(FF + P) e / tau - P rate] + c I/tau * int(e)`` solved for the gains."""
    if not kp > 0:
        raise ParameterError(
            f"the angle gain kp must be > 0 in autopilot signs to export, got {kp:.6g}"
        )
    clamped = kd < 0.0
    p = max(kd, 0.0) / c
    ff = kp * tau / c - p
    if ff < 0.0:
        tau = kd / kp
        ff = 0.0
    return _RateLaw(p=p, ff=ff, i=ki * tau / c, tau=tau, clamped=clamped)


def _damping_note(axis: str, loop: Mapping[str, float] | None, kp: float, kd: float) -> str:
    """What damping a clamped (P = 0) loop gets, from its design (omega_n, zeta)."""
    if loop is None:
        return (
            f"{axis}: kd = {kd:.4g} < 0 (the airframe's own damping exceeds the target); "
            "rate feedback cannot be negative, so P = 0"
        )
    wn, zeta = loop["omega_n"], loop["zeta"]
    # kp = wn^2 / a2 and kd = (2 zeta wn - a1) / a2 (eq:gen61c) give the plant damping a1
    a1 = 2.0 * zeta * wn - kd * wn * wn / kp
    return (
        f"{axis}: design kd = {kd:.4g} < 0 (plant damping a1 = {a1:.4g} 1/s exceeds "
        f"2 zeta wn = {2 * zeta * wn:.4g}); rate feedback cannot be negative, so P = 0: the "
        f"loop flies wn = {wn:.4g} rad/s with zeta = {a1 / (2 * wn):.3f} instead of {zeta:.3f}"
    )


def _roll_pitch(
    out: ParamExport,
    axis: str,
    g: Mapping[str, float],
    throw_deg: float,
    tconst: tuple[float | None, float | None],
    design: Mapping[str, Mapping[str, float]] | None,
) -> None:
    kp, kd, ki = g[f"{axis}_kp"], g[f"{axis}_kd"], g.get(f"{axis}_ki", 0.0)
    c_ap = throw_deg / NOTIONAL_THROW_DEG
    t_px = math.radians(throw_deg)
    ap = _rate_law(kp, kd, ki, c_ap, tconst[0] or ARDUPLANE_TCONST_DEFAULT)
    px = _rate_law(kp, kd, ki, t_px, tconst[1] or PX4_TC_DEFAULT)
    if ap.clamped:
        loop = None if design is None or axis not in design else _design_loop(design[axis])
        out.notes.append(_damping_note(axis, loop, kp, kd))
    surf = "aileron" if axis == "roll" else "elevator"
    rate = "p" if axis == "roll" else "q"
    e = "e_phi" if axis == "roll" else "e_theta"
    prefix = {
        "roll": ("RLL2SRV", "RLL_RATE", "FW_R_TC", "FW_RR"),
        "pitch": ("PTCH2SRV", "PTCH_RATE", "FW_P_TC", "FW_PR"),
    }[axis]
    two, rate_pfx, px_tc, px_rate = prefix
    cs = f"c = throw/45 = {throw_deg:g}/45 = {c_ap:.6g}"
    out.ardupilot += [
        ArduParam(f"{two}_TCONST", ap.tau, f"s; {e}/TCONST is the rate demand"),
        ArduParam(
            f"{rate_pfx}_P",
            ap.p,
            f"P = kd/c = {max(kd, 0):.6g}/{c_ap:.6g}; {cs} "
            f"({surf} deg per notional deg, 45 notional deg = full servo)",
        ),
        ArduParam(
            f"{rate_pfx}_FF",
            ap.ff,
            f"FF = kp*TCONST/c - P = {kp:.6g}*{ap.tau:.6g}/"
            f"{c_ap:.6g} - {ap.p:.6g}; deg/s demand -> notional deg",
        ),
        ArduParam(
            f"{rate_pfx}_I",
            ap.i,
            f"I = ki*TCONST/c (ki = {ki:.6g}); ArduPlane "
            f"integrates the rate error e/TCONST - {rate}, not the angle error",
        ),
        ArduParam(f"{rate_pfx}_D", 0.0, "no derivative of the rate error in the PD law"),
    ]
    ts = f"t = throw = {throw_deg:g} deg = {t_px:.6g} rad at full normalised output"
    out.px4 += [
        ArduParam(px_tc, px.tau, f"s; {e}/{px_tc} is the rate setpoint"),
        ArduParam(f"{px_rate}_P", px.p, f"P = kd/t = {max(kd, 0):.6g}/{t_px:.6g}; {ts}"),
        ArduParam(
            f"{px_rate}_FF",
            px.ff,
            f"FF = kp*TC/t - P = {kp:.6g}*{px.tau:.6g}/"
            f"{t_px:.6g} - {px.p:.6g}; rad/s setpoint -> normalised",
        ),
        ArduParam(f"{px_rate}_I", px.i, f"I = ki*TC/t (ki = {ki:.6g}), on the rate error"),
        ArduParam(f"{px_rate}_D", 0.0, "no derivative of the rate error in the PD law"),
    ]


def _design_loop(loop: Mapping[str, object]) -> dict[str, float]:
    return {
        "omega_n": float(loop["omega_n"]),  # type: ignore[arg-type]
        "zeta": float(loop["zeta"]),  # type: ignore[arg-type]
    }


def _yaw(
    out: ParamExport, g: Mapping[str, float], kappa: float, throw_deg: float, damper: bool
) -> None:
    """The AOTC share's yaw damper; RATC's heading PD has no counterpart."""
    kr = (1.0 - kappa) * g.get("yaw_damper_kr", 0.0)  # autopilot signs: rudder = kr hp(r)
    c_ap = throw_deg / NOTIONAL_THROW_DEG
    t_px = math.radians(throw_deg)
    # autopilot sign: rudder = -kr_ap * hp(r) with kr_ap = -(sim kr) already flipped -> damp
    damp = -kr / c_ap
    yr = -kr / t_px
    if kappa < 1.0 and damper and "yaw_damper_kr" in g:
        pole = g.get("yaw_damper_pole", float("nan"))
        out.notes.append(
            f"yaw damper: wingslevel washes r out at {pole:.3g} rad/s; ArduPlane's "
            "YAW2SRV high-pass is fixed at 0.2 rad/s (after removing the coordinated-turn "
            "rate, YAW2SRV_RLL = 1) and PX4 damps r against the coordinated-turn setpoint"
        )
        out.ardupilot += [
            ArduParam(
                "YAW2SRV_DAMP",
                max(damp, 0.0),
                f"DAMP = -kr/c = {-kr:.6g}/{c_ap:.6g} "
                f"(ArduPlane: rudder = -c DAMP hp(r), nose right positive; kr times "
                f"1 - kappa = {1 - kappa:g}); c = throw/45 = {throw_deg:g}/45",
            ),
            ArduParam("YAW2SRV_RLL", 1.0, "coordinated-turn rate removed before the damper"),
            ArduParam("YAW2SRV_SLIP", 0.0, "no lateral-acceleration feedback in the AOTC law"),
            ArduParam("YAW2SRV_INT", 0.0, "no integrator in the AOTC law"),
        ]
        out.px4 += [
            ArduParam(
                "FW_YR_P",
                max(yr, 0.0),
                f"P = -kr/t = {-kr:.6g}/{t_px:.6g} (rudder "
                f"throw {throw_deg:g} deg; times 1 - kappa = {1 - kappa:g})",
            ),
            ArduParam("FW_YR_FF", 0.0, "the damper has no yaw-rate feed-forward"),
            ArduParam("FW_YR_I", 0.0, "no integrator in the AOTC law"),
        ]
    if kappa > 0.0:
        route = (
            "RATC's rudder heading loop has no ArduPlane or PX4 parameter (their rudder "
            "only damps yaw and coordinates turns). Nearest route: an ArduPilot Lua "
            "script driving the rudder (SRV_Channels:set_output_scaled for k_rudder) "
            "with this PD, or a PX4 module / offboard rate setpoints"
        )
        for k in ("heading_kp", "heading_kd"):
            if k in g:
                out.unmapped.append((k, kappa * g[k], route))


def _unmapped_outer(out: ParamExport, g: Mapping[str, float], kappa: float, damper: bool) -> None:
    if kappa < 1.0:
        for k in ("course_kp", "course_ki"):
            if k in g:
                out.unmapped.append(
                    (
                        k,
                        g[k],
                        "a course-error PI to bank; ArduPlane's L1 (NAVL1_PERIOD, "
                        "NAVL1_DAMPING) and PX4's NPFG close the cross-track loop with "
                        "their own law, so no value is equivalent: fly it from a Lua script "
                        "or companion computer commanding bank (GUIDED / offboard)",
                    )
                )
    for k in ("sideslip_kp", "sideslip_ki"):
        if k in g and g[k] != 0.0 and kappa < 1.0 and not damper:
            out.unmapped.append(
                (k, g[k], "sideslip feedback; YAW2SRV_SLIP uses lateral acceleration, not beta")
            )
    for k in ("altitude_kp", "altitude_ki", "airspeed_kp", "airspeed_ki"):
        if k in g:
            out.unmapped.append((k, g[k], "energy control is TECS on both autopilots"))


def export_params(
    gains: Mapping[str, float],
    *,
    va: float,
    kappa: float = 1.0,
    signs: str = "simulation",
    throws_deg: Mapping[str, float] | float = 30.0,
    tconst: Mapping[str, float] | None = None,
    design: Mapping[str, Mapping[str, object]] | None = None,
    aotc_rudder: str = "yaw_damper",
) -> ParamExport:
    """Convert gains to ArduPlane and PX4 parameters (module notes).

    Parameters
    ----------
    gains : mapping
        ``roll_kp``, ``roll_kd`` (``roll_ki``), optionally ``pitch_*``,
        ``yaw_damper_kr``/``yaw_damper_pole``, ``heading_*``, ``course_*``, ... as
        ``AutopilotSpec.gains(aircraft)`` names them.
    va : float
        Design airspeed (m/s): ``SCALING_SPEED`` and ``FW_AIRSPD_TRIM``.
    kappa : float
        Rudder share of the scheme: 0 AOTC, 1 RATC (default), between for a blend.
    signs : {"simulation", "autopilot"}
        Sign convention of ``gains``: a design (``wl.synthesize``) or a fit from a log.
    throws_deg : float or mapping
        Surface deflection at full servo travel, degrees (per surface ``aileron``,
        ``elevator``, ``rudder``); default 30 (the Aerosonde's ``delta_max``).
    tconst : mapping, optional
        Time constants ``{"ardupilot": s, "px4": s}`` (default 0.5 / 0.4).
    design : mapping, optional
        ``wl.synthesize`` output; used to state the damping of a clamped loop.
    aotc_rudder : {"yaw_damper", "sideslip_hold"}
        The rudder law of the AOTC share (as in ``wl.autopilots.blended``): the yaw
        damper is exported, sideslip hold has no counterpart.

    Returns
    -------
    ParamExport

    Raises
    ------
    ParameterError
        For a bad airspeed, throw, kappa or sign convention, or a missing roll gain.
    """
    if not (math.isfinite(va) and va > 0):
        raise ParameterError(f"va must be a positive airspeed in m/s, got {va}")
    if not 0.0 <= kappa <= 1.0:
        raise ParameterError(f"kappa must be in [0, 1], got {kappa}")
    if aotc_rudder not in ("yaw_damper", "sideslip_hold"):
        raise ParameterError(
            f"aotc_rudder must be 'yaw_damper' or 'sideslip_hold', got {aotc_rudder!r}"
        )
    if signs not in ("simulation", "autopilot"):
        raise ParameterError(f"signs must be 'simulation' or 'autopilot', got {signs!r}")
    th = dict.fromkeys(("aileron", "elevator", "rudder"), 30.0)
    if isinstance(throws_deg, Mapping):
        th.update({k: float(v) for k, v in throws_deg.items()})
    else:
        th = dict.fromkeys(th, float(throws_deg))
    for k, v in th.items():
        if not (math.isfinite(v) and 0 < v <= 90):
            raise ParameterError(f"throws_deg[{k!r}] must be in (0, 90] degrees, got {v}")
    if "roll_kp" not in gains or "roll_kd" not in gains:
        raise ParameterError("gains need roll_kp and roll_kd")
    g = gains_to_autopilot_signs(gains) if signs == "simulation" else dict(gains)
    tc = tconst or {}
    tcs = (tc.get("ardupilot"), tc.get("px4"))
    out = ParamExport()
    out.ardupilot.append(
        ArduParam(
            "SCALING_SPEED",
            va,
            "m/s; the design airspeed, where the surface-speed "
            "scaler SCALING_SPEED/airspeed is 1 (P scales with its square, FF with it)",
        )
    )
    out.px4.append(
        ArduParam(
            "FW_AIRSPD_TRIM",
            va,
            "m/s; the design airspeed, where the rate-control "
            "airspeed scaling FW_AIRSPD_TRIM/airspeed is 1 (it is also the cruise speed)",
        )
    )
    _roll_pitch(out, "roll", g, th["aileron"], tcs, design)  # type: ignore[arg-type]
    if "pitch_kp" in g and "pitch_kd" in g:
        _roll_pitch(out, "pitch", g, th["elevator"], tcs, design)  # type: ignore[arg-type]
    damper = aotc_rudder == "yaw_damper"
    _yaw(out, g, kappa, th["rudder"], damper)
    _unmapped_outer(out, g, kappa, damper)
    return out


# --------------------------------------------------------------------------- reading back


def read_ardupilot_params(text: str) -> dict[str, float]:
    """Parse an ArduPilot parameter file (``NAME,VALUE`` or ``NAME VALUE``; ``#`` comments).

    Raises
    ------
    ParameterError
        For a line that is not a name and a number.
    """
    out: dict[str, float] = {}
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.replace(",", " ").split()
        if len(parts) != 2:
            raise ParameterError(f"line {n}: expected NAME,VALUE, got {raw!r}")
        try:
            out[parts[0]] = float(parts[1])
        except ValueError as exc:
            raise ParameterError(f"line {n}: value is not a number: {raw!r}") from exc
    return out


def read_qgc_params(text: str) -> dict[str, tuple[int, int, float, int]]:
    """Parse a QGroundControl ``.params`` file: name -> (sysid, compid, value, type).

    Raises
    ------
    ParameterError
        For a line without the five tab-separated fields.
    """
    out: dict[str, tuple[int, int, float, int]] = {}
    for n, raw in enumerate(text.splitlines(), 1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        f = raw.split("\t")
        if len(f) != 5:
            raise ParameterError(f"line {n}: expected 5 tab-separated fields, got {raw!r}")
        out[f[2]] = (int(f[0]), int(f[1]), float(f[3]), int(f[4]))
    return out


# --------------------------------------------------------------------------- command line


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="wingslevel export-params",
        description="Write designed (wl.synthesize) or fitted (a log) gains as an ArduPlane "
        ".param and a PX4 .params file; gains without a counterpart are listed.",
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument("--aircraft", default="aerosonde", help="preset to design for")
    src.add_argument("--fit", type=Path, default=None, help="fit the roll model from a log/CSV")
    p.add_argument("--scheme", default="ratc", help="aotc, ratc or a rudder share in [0, 1]")
    p.add_argument("--aotc-rudder", choices=("yaw_damper", "sideslip_hold"), default="yaw_damper")
    p.add_argument("--va", type=float, default=25.0, help="design airspeed, m/s (default 25)")
    p.add_argument("--wn", type=float, default=None, help="--fit: roll design wn, rad/s")
    p.add_argument("--zeta", type=float, default=0.707, help="--fit: roll design zeta")
    p.add_argument(
        "--heading-wn",
        type=float,
        default=None,
        help="--fit: also fit yaw and "
        "list the heading PD for this wn (rad/s); it has no counterpart",
    )
    p.add_argument("--heading-zeta", type=float, default=0.9, help="--fit: heading zeta")
    p.add_argument("--columns", default=None, help="--fit CSV: signal=column pairs")
    p.add_argument("--units", default=None, help="--fit CSV: group=unit pairs")
    p.add_argument(
        "--throw",
        type=float,
        default=None,
        help="surface throw, deg (default: the aircraft's delta_max, or 30)",
    )
    p.add_argument("--ardupilot", type=Path, default=Path("wingslevel.param"))
    p.add_argument("--px4", type=Path, default=Path("wingslevel.params"))
    return p


def _kappa(scheme: str) -> float:
    named = {"aotc": 0.0, "ratc": 1.0}
    if scheme.lower() in named:
        return named[scheme.lower()]
    try:
        return float(scheme)
    except ValueError as exc:
        raise ParameterError(
            f"--scheme must be aotc, ratc or a number in [0, 1], got {scheme!r}"
        ) from exc


def _designed(args: argparse.Namespace) -> tuple[dict[str, float], dict, dict[str, float], str]:
    kappa = _kappa(args.scheme)
    ac = Aircraft.preset(args.aircraft)
    spec = autopilots.blended(kappa, aotc_rudder=args.aotc_rudder)
    design = synthesize(ac, args.va, spec)
    lim = ac.to_dict()["limits"]
    throws = {s: args.throw or math.degrees(lim[f"delta_{s[0]}_max"]) for s in _SURFACES}
    return dict(spec.gains(ac, args.va)), design, throws, "simulation"


_SURFACES = ("aileron", "elevator", "rudder")


def _fitted(args: argparse.Namespace) -> tuple[dict[str, float], None, dict[str, float], str]:
    from wingslevel.logs import FlightLog, fit_log, load

    if args.wn is None:
        raise ParameterError("--fit needs --wn (the roll design natural frequency, rad/s)")
    from wingslevel.logs.cli import _pairs

    if args.fit.suffix.lower() in (".csv", ".mat"):
        from wingslevel.logs.frame import read_table

        cols, units = _pairs(args.columns, "--columns"), _pairs(args.units, "--units")
        log = FlightLog.from_frame(
            read_table(args.fit), columns=cols, units=units, name=args.fit.name
        )
    else:
        log = load(args.fit)
    kp, kd = fit_log(log, "roll").require().gains(args.wn, args.zeta)
    gains = {"roll_kp": kp, "roll_kd": kd}
    if args.heading_wn is not None:
        hp, hd = fit_log(log, "yaw").require().gains(args.heading_wn, args.heading_zeta)
        gains |= {"heading_kp": hp, "heading_kd": hd}
    return gains, None, {"aileron": args.throw or 30.0}, "autopilot"


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``wingslevel export-params``.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments after ``export-params``.

    Returns
    -------
    int
        0 written, 1 bad arguments or a fit that failed.
    """
    args = _parser().parse_args(list(argv) if argv is not None else None)
    try:
        if args.fit is not None:
            gains, design, throw, signs = _fitted(args)
            kappa = 1.0 if "heading_kp" in gains else 0.0
        else:
            gains, design, throw, signs = _designed(args)
            kappa = _kappa(args.scheme)
        exp = export_params(
            gains,
            va=args.va,
            kappa=kappa,
            signs=signs,
            throws_deg=throw,
            design=design,
            aotc_rudder=args.aotc_rudder,
        )
        exp.write(args.ardupilot, args.px4)
    except (ValueError, ArithmeticError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"ArduPlane: {len(exp.ardupilot)} parameters -> {args.ardupilot}")
    print(f"PX4: {len(exp.px4)} parameters -> {args.px4}")
    for n in exp.notes:
        print(f"note: {n}")
    for name, value, route in exp.unmapped:
        print(f"no counterpart: {name} = {value:.6g}: {route}")
    return 0
