"""Autopilot specifications: AOTC, RATC and the blend between them.

An :class:`AutopilotSpec` names the lateral scheme and its design targets; the gains are
synthesised for the aircraft and trim airspeed when a :class:`~wingslevel.Simulator` is
built (``spec.gains(aircraft)`` shows them). Explicit gains may be given instead.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from wingslevel import _core
from wingslevel._core import AutopilotSpec
from wingslevel.conventions import renamed
from wingslevel.errors import ParameterError

__all__ = ["AutopilotSpec", "aotc", "blended", "ratc", "survey"]


@renamed(phi_max_deg=("phi_max_rad", "deg->rad"), slew_rate_deg_s=("slew_rate_rad_s", "deg->rad"))
def blended(
    kappa: float,
    *,
    roll_wn: float | None = None,
    roll_zeta: float | None = None,
    heading_wn: float | None = None,
    heading_zeta: float | None = None,
    course_zeta: float | None = None,
    w_chi: float | None = None,
    phi_max_rad: float | None = None,
    aotc_rudder: str = "yaw_damper",
    slew_rate_rad_s: float | None = None,
    slew_tau_s: float = 0.0,
    roll_ki: float = 0.0,
    course_compensation: bool = False,
    moment_compensation: bool = False,
    gains: Mapping[str, float] | None = None,
    name: str | None = None,
) -> AutopilotSpec:
    """A lateral autopilot giving a share ``kappa`` of the course correction to the rudder.

    ``kappa = 0`` is AOTC (bank to steer), ``kappa = 1`` is RATC (wings level, rudder
    heading loop of eq:gen81 with the gains of eq:gen61c).

    Parameters
    ----------
    kappa : float
        Rudder share in [0, 1].
    roll_wn, roll_zeta : float, optional
        Roll-loop design (default 15 rad/s, 0.707).
    heading_wn, heading_zeta : float, optional
        RATC heading-loop design (default 6 rad/s, 0.9).
    course_zeta, w_chi : float, optional
        AOTC course loop damping (default 1.0) and roll/course bandwidth separation
        (default 10, at least 1).
    phi_max_rad : float, optional
        Bank-command limit, rad, in (0, 1.5) (default 45 deg). ``phi_max_deg`` (degrees) is its
        deprecated alias.
    aotc_rudder : {"yaw_damper", "sideslip_hold"}
        Rudder law of the AOTC share.
    slew_rate_rad_s : float, optional
        Course-command rate limit, rad/s, > 0; ``None`` turns slewing off.
        ``slew_rate_deg_s`` (deg/s) is its deprecated alias.
    slew_tau_s : float
        Optional first-order attenuation of course steps, s, >= 0 (0 = off).
    roll_ki : float
        Optional roll integral gain, delta_a per rad s (0 = a PD roll loop): Beard &
        McLain 2012's ``k_i_phi``, which trims out a steady rolling moment (in RATC, the
        dihedral moment of the skid) instead of holding it with a standing bank. The
        calibrated ``paper`` profiles fly one (``roll_ki_per_kp`` in
        :mod:`wingslevel.calibration`).
    course_compensation : bool
        Command the rudder heading loop with ``psi_c = chi_c - (chi - psi)`` instead of the
        paper's ``psi_c = chi_c``: removes RATC's steady offset from sideslip in turns and
        crab in crosswind (an option beyond the paper).
    moment_compensation : bool
        Cancel the lateral disturbance moments that the roll model and eq:gen51 leave out
        (``d_phi``, ``d_psi``: the dihedral and weathercock sideslip terms, the cross-rate
        and cross-control terms) with aileron and rudder feed-forward, so both loops fly
        the second-order responses they were designed for. Without it the weathercock
        moment stalls a heading step of the full Aerosonde near 70-90 % of the command
        (see :func:`wingslevel.design.ratc_lateral_closed_loop`). The rudder part is scaled
        by ``kappa``; the AOTC rudder law is left as designed. An option beyond the paper,
        and not for every airframe: it also removes the weathercock's natural sideslip
        stiffness, and on ``aerosonde_weak_sideforce`` (RATC turns need 30-45 deg of
        sideslip) the rudder saturates for a third or more of the rectangle and the
        lateral error reaches about 180 m.
    gains : mapping, optional
        Explicit gains (names as in ``spec.gains(aircraft)``); loops not named are zero.
    name : str, optional
        Display name.

    Returns
    -------
    AutopilotSpec
    """
    # The core checks every value (its errors name these keywords).
    return _core.autopilot_spec(
        float(kappa),
        roll_wn=roll_wn,
        roll_zeta=roll_zeta,
        course_zeta=course_zeta,
        w_chi=w_chi,
        heading_wn=heading_wn,
        heading_zeta=heading_zeta,
        phi_max_rad=None if phi_max_rad is None else float(phi_max_rad),
        aotc_rudder=aotc_rudder,
        slew_rate=None if slew_rate_rad_s is None else float(slew_rate_rad_s),
        slew_tau=slew_tau_s,
        roll_ki=roll_ki,
        course_compensation=course_compensation,
        moment_compensation=moment_compensation,
        gains=None if gains is None else {str(k): float(v) for k, v in gains.items()},
        name=name,
    )


def aotc(**kwargs: object) -> AutopilotSpec:
    """Aileron-only trajectory correction: ``blended(0.0, **kwargs)``.

    Parameters
    ----------
    **kwargs
        Options of :func:`blended`.

    Returns
    -------
    AutopilotSpec
    """
    return blended(0.0, **kwargs)  # type: ignore[arg-type]


def ratc(**kwargs: object) -> AutopilotSpec:
    """Rudder augmented trajectory correction: ``blended(1.0, **kwargs)``.

    Parameters
    ----------
    **kwargs
        Options of :func:`blended`.

    Returns
    -------
    AutopilotSpec
    """
    return blended(1.0, **kwargs)  # type: ignore[arg-type]


@renamed(
    heading_error_off_deg=("heading_error_off_rad", "deg->rad"),
    heading_error_on_deg=("heading_error_on_rad", "deg->rad"),
    sideslip_off_deg=("sideslip_off_rad", "deg->rad"),
    sideslip_on_deg=("sideslip_on_rad", "deg->rad"),
)
def survey(
    *,
    ramp_s: float = 2.0,
    heading_error_off_rad: float = math.radians(20.0),
    heading_error_on_rad: float = math.radians(8.0),
    sideslip_off_rad: float = math.radians(12.0),
    sideslip_on_rad: float = math.radians(5.0),
    rudder_sat_fraction: float = 0.95,
    rudder_sat_s: float = 1.0,
    engage_s: float = 2.0,
    max_handbacks: int = 3,
    course_compensation: bool = True,
    moment_compensation: bool = True,
    aotc_rudder: str = "sideslip_hold",
    name: str | None = None,
    **kwargs: object,
) -> AutopilotSpec:
    """The survey-aware scheme: RATC on imaging lines, AOTC in turns and on transit legs.

    The rudder share ``kappa`` of :func:`blended` is set each step by a supervisor. On the
    straight part of an imaging leg (a plan segment tagged ``imaging`` that is a line and
    not a fillet or Dubins transition, e.g. from :mod:`wingslevel.missions`) RATC engages
    once the heading error and sideslip have stayed below their ``on`` thresholds for
    ``engage_s``; everywhere else the aircraft flies AOTC, bank to turn with a
    sideslip-cancelling rudder (``aotc_rudder="sideslip_hold"``, as real stacks fly it):
    that rudder loop is what RATC retargets. On plans without tags (the built-in plans)
    the scheme is AOTC throughout.

    Hand-overs are bumpless: ``kappa`` ramps linearly over ``ramp_s`` (so bank command and
    rudder blend move continuously), the course integrator restarts at zero and the
    sideslip-hold integrator takes the rudder RATC was holding. In RATC, a heading error
    above ``heading_error_off_rad``, a sideslip above ``sideslip_off_rad`` or the rudder at
    ``rudder_sat_fraction`` of its limit for ``rudder_sat_s`` hands back to the ailerons;
    RATC re-engages only below the lower ``on`` thresholds (hysteresis). After
    ``max_handbacks`` hand-backs on one imaging line RATC aborts itself there (a line cut
    into collinear segments, such as QGC's turnaround, entry and exit waypoints with the
    camera on through them, is one line: the engage dwell and the count run on across its
    pieces). Every switch is recorded in :attr:`FlightResult.events`.

    Parameters
    ----------
    ramp_s : float
        Time of a full ``kappa`` ramp, s, in [0, 60] (0 = a hard switch).
    heading_error_off_rad, heading_error_on_rad : float
        Hand-back and engage thresholds of the rudder loop's heading error, rad
        (default 20 and 8 deg; ``on <= off``). The ``*_deg`` names (degrees) are
        deprecated aliases.
    sideslip_off_rad, sideslip_on_rad : float
        Hand-back and engage thresholds of the sideslip, rad (default 12 and 5 deg;
        ``on <= off``).
    rudder_sat_fraction : float
        Share of the rudder limit counted as saturated, in (0, 1].
    rudder_sat_s : float
        Time at saturation before a hand-back, s.
    engage_s : float
        Time the engage conditions must hold before RATC (re-)engages, s.
    max_handbacks : int
        Hand-backs on one imaging line after which RATC is aborted there (>= 1).
    course_compensation : bool
        RATC's heading command ``psi_c = chi_c - (chi - psi)`` (default ``True``): the
        paper's ``psi_c = chi_c`` (``False``) carries the crab angle as a standing
        offset, which on photo legs in a crosswind is worse than AOTC (issue 10's table:
        AOTC 6.5 m, paper's RATC 9.3 m, RATC with course compensation 1.6 m).
    moment_compensation : bool
        Cancel the modelled lateral disturbance moments (see :func:`blended`); default
        ``True`` because it is what brings the scheme's photo offsets below half of AOTC's
        here: on a 1.2 km lawnmower at 450 m AGL in 3 m/s crosswind with light gusts
        (3 seeds, straight legs, 10 s after switches left out) the median
        ``|centre_offset_m|`` was 6.1 m for AOTC, 3.6 m for this scheme without and 2.5 m
        with it. Turn it off on airframes with little side force (see :func:`blended`).
    aotc_rudder : {"sideslip_hold", "yaw_damper"}
        Rudder law of the AOTC share.
    name : str, optional
        Display name.
    **kwargs
        Other options of :func:`blended` (loop designs, limits, gains, slewing).

    Returns
    -------
    AutopilotSpec
    """
    if int(max_handbacks) != max_handbacks or max_handbacks < 1:
        raise ParameterError(f"`max_handbacks` must be an integer >= 1, got {max_handbacks!r}")
    base = blended(
        0.0,
        aotc_rudder=aotc_rudder,
        course_compensation=course_compensation,
        moment_compensation=moment_compensation,
        **kwargs,  # type: ignore[arg-type]
    )
    try:
        return _core.survey_spec(
            base,
            float(ramp_s),
            float(heading_error_off_rad),
            float(heading_error_on_rad),
            float(sideslip_off_rad),
            float(sideslip_on_rad),
            float(rudder_sat_fraction),
            float(rudder_sat_s),
            float(engage_s),
            int(max_handbacks),
            name=name,
        )
    except ValueError as e:
        raise ParameterError(
            f"survey(): {e} (the angle thresholds are given in radians, as `*_rad`)"
        ) from e
