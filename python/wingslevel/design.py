"""Transfer functions and state-space models for control design (python-control).

Every function takes a :class:`wingslevel.LinearModel` (the Rust linearisation about a trim)
and returns a :class:`control.TransferFunction` or :class:`control.StateSpace` with named
inputs and outputs, so the models can be combined with ``control.interconnect`` by name.

Lateral (the paper's eq:gen51 - eq:gen81 and eq:coordTurn - eq:coordTurn4):

* yaw from rudder, eq:gen71a: ``psi / delta_r = a_psi2 / (s (s + a_psi1))``;
* RATC heading loop, eq:gen81: ``delta_r = k_p (psi_c - psi) - k_d r``, so
  ``psi / psi_c = k_p a_psi2 / (s^2 + (a_psi1 + a_psi2 k_d) s + k_p a_psi2)``;
* roll from aileron: ``phi / delta_a = a_phi2 / (s (s + a_phi1))`` with the same PD loop;
* AOTC course, eq:coordTurn4: ``chi / phi = g / (V_g s)``, a PI on the course error giving
  the bank command of the closed roll loop (successive loop closure);
* sideslip from rudder: ``beta / delta_r = a_beta2 / (s + a_beta1)``;
* the RATC heading loop around the full linearised lateral model
  (:func:`ratc_lateral_closed_loop`): what the airframe does with the eq:gen61c gains once
  the weathercock and dihedral moments that eq:gen51 lumps into ``d_psi`` are back in, with
  or without the autopilot's moment compensation.

Longitudinal (Beard & McLain ch. 5 - 6): pitch ``theta / delta_e = a_theta3 / (s^2 +
a_theta1 s + a_theta2)`` with a PD loop on the measured rate, altitude ``h / theta = V_a / s``
with a PI on the altitude error giving the pitch command, airspeed ``V_a / delta_t = a_V2 /
(s + a_V1)`` with a PI on throttle.

The closed loops are built with :func:`control.feedback` from the plant and the controller
structure; the PD loops also have a closed form (``*_closed_form``) for cross-checking.
The derivative acts on the measured rate, not on the error, which is why eq:gen81 has no
zero: a PD loop is ``k_p * feedback(P, k_p + k_d s)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from wingslevel import _core
from wingslevel._core import ratc_gains, roll_gains
from wingslevel.errors import ArgumentError, ParameterError

if TYPE_CHECKING:
    import control as ct
else:
    from wingslevel._lazy import lazy_module

    # python-control (with scipy.signal) takes seconds to import; every CLI command
    # imports this module through ``wingslevel``, few of them design loops.
    ct = lazy_module("control")

if TYPE_CHECKING:
    from wingslevel._core import Aircraft, LinearModel

__all__ = [
    "G",
    "airspeed_closed_loop",
    "airspeed_plant",
    "altitude_closed_loop",
    "course_closed_loop",
    "course_plant",
    "design_heading",
    "design_roll",
    "heading_closed_form",
    "heading_closed_loop",
    "lateral_ss",
    "longitudinal_ss",
    "pitch_closed_form",
    "pitch_closed_loop",
    "pitch_plant",
    "ratc_lateral_closed_loop",
    "roll_closed_form",
    "roll_closed_loop",
    "roll_plant",
    "second_order",
    "second_order_poles",
    "sideslip_plant",
    "step_info_second_order",
    "yaw_plant",
]

G: float = _core.G_DEFAULT
"""Gravitational acceleration used by default, m/s^2 (the Rust core's value)."""


# --------------------------------------------------------------------------- validation


def _finite(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise ValueError naming ``name`` if not finite."""
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ArgumentError(f"invalid argument `{name}` = {value!r}: a finite number") from exc
    if not math.isfinite(v):
        raise ArgumentError(f"invalid argument `{name}` = {v}: a finite number")
    return v


def _positive(name: str, value: float, what: str) -> float:
    """Return ``value`` as a float, or raise ValueError naming ``name`` unless finite > 0."""
    v = _finite(name, value)
    if not v > 0.0:
        raise ArgumentError(f"invalid argument `{name}` = {v}: {what}")
    return v


def _spec(omega_n: float, zeta: float) -> tuple[float, float]:
    """Check a second-order design target (the same rule as the Rust ``LoopSpec``)."""
    wn = _positive("omega_n", omega_n, "a natural frequency > 0 rad/s")
    z = _positive("zeta", zeta, "a damping ratio in (0, 10]")
    if z > 10.0:
        raise ArgumentError(f"invalid argument `zeta` = {z}: a damping ratio in (0, 10]")
    return wn, z


def _named(sys: ct.TransferFunction, inputs: str, outputs: str, name: str) -> ct.TransferFunction:
    """Copy of a SISO transfer function with signal and system names."""
    return ct.tf(sys, inputs=inputs, outputs=outputs, name=name)


def _pd_on_measurement(plant: ct.TransferFunction, k_p: float, k_d: float) -> ct.TransferFunction:
    """Close ``u = k_p (y_c - y) - k_d dy/dt`` around ``plant`` with :func:`control.feedback`.

    Equivalent block diagram: reference gain ``k_p`` in series with
    ``plant / (1 + plant (k_p + k_d s))``; the derivative sees only the measurement.
    """
    measurement = ct.tf([k_d, k_p], [1.0])
    return k_p * ct.feedback(plant, measurement)


def _pi(k_p: float, k_i: float) -> ct.TransferFunction:
    """PI controller ``k_p + k_i / s``."""
    return ct.tf([k_p, k_i], [1.0, 0.0])


# --------------------------------------------------------------------------- references


def second_order(omega_n: float, zeta: float) -> ct.TransferFunction:
    """Second-order reference model ``omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2)``.

    Parameters
    ----------
    omega_n : float
        Natural frequency, rad/s (> 0).
    zeta : float
        Damping ratio, in (0, 10].

    Returns
    -------
    control.TransferFunction
        Input ``r``, output ``y``.

    Raises
    ------
    ValueError
        If ``omega_n`` or ``zeta`` is out of range (the message names the argument).
    """
    wn, z = _spec(omega_n, zeta)
    return ct.tf(
        [wn * wn], [1.0, 2.0 * z * wn, wn * wn], inputs="r", outputs="y", name="second_order"
    )


def second_order_poles(omega_n: float, zeta: float) -> NDArray[np.complex128]:
    """Roots of ``s^2 + 2 zeta omega_n s + omega_n^2``, sorted by (real, imaginary) part.

    Parameters
    ----------
    omega_n : float
        Natural frequency, rad/s (> 0).
    zeta : float
        Damping ratio, in (0, 10].

    Returns
    -------
    numpy.ndarray
        Two complex poles.
    """
    wn, z = _spec(omega_n, zeta)
    disc = z * z - 1.0
    if disc >= 0.0:
        d = wn * math.sqrt(disc)
        poles = [complex(-z * wn - d, 0.0), complex(-z * wn + d, 0.0)]
    else:
        d = wn * math.sqrt(-disc)
        poles = [complex(-z * wn, -d), complex(-z * wn, d)]
    return np.array(poles, dtype=np.complex128)


def step_info_second_order(
    omega_n: float,
    zeta: float,
    settling_threshold: float = 0.02,
    rise_time_limits: tuple[float, float] = (0.1, 0.9),
) -> dict[str, float]:
    """Exact step-response characteristics of :func:`second_order`.

    The keys and definitions are those of :func:`control.step_info`, evaluated on the
    analytic step response instead of a sampled one, so a sampled ``control.step_info``
    (or a simulation) converges to these values as its time step shrinks.

    Parameters
    ----------
    omega_n : float
        Natural frequency, rad/s (> 0).
    zeta : float
        Damping ratio, in (0, 10].
    settling_threshold : float, optional
        Relative band for the settling time (default 2 %).
    rise_time_limits : tuple of float, optional
        Fractions of the final value that bound the rise time (default 10 % - 90 %).

    Returns
    -------
    dict
        ``RiseTime``, ``SettlingTime``, ``SettlingMin``, ``SettlingMax``, ``Overshoot``
        (percent, ``100 exp(-zeta pi / sqrt(1 - zeta^2))`` when underdamped), ``Undershoot``,
        ``Peak``, ``PeakTime`` (``pi / omega_d``; ``inf`` when ``zeta >= 1``, where the
        response only approaches its final value) and ``SteadyStateValue`` (1).
    """
    wn, z = _spec(omega_n, zeta)
    eps = _positive("settling_threshold", settling_threshold, "a relative band in (0, 1)")
    if eps >= 1.0:
        raise ArgumentError(
            f"invalid argument `settling_threshold` = {eps}: a relative band in (0, 1)"
        )
    lo, hi = (_finite("rise_time_limits", x) for x in rise_time_limits)
    if not 0.0 < lo < hi < 1.0:
        raise ArgumentError(
            f"invalid argument `rise_time_limits` = {rise_time_limits!r}: 0 < low < high < 1"
        )

    def y(t: float) -> float:
        a = z * wn
        if z < 1.0:
            wd = wn * math.sqrt(1.0 - z * z)
            return 1.0 - math.exp(-a * t) * (
                math.cos(wd * t) + z / math.sqrt(1.0 - z * z) * math.sin(wd * t)
            )
        if z == 1.0:
            return 1.0 - math.exp(-wn * t) * (1.0 + wn * t)
        r = wn * math.sqrt(z * z - 1.0)
        p1, p2 = -a + r, -a - r  # p2 < p1 < 0
        return 1.0 + (p2 * math.exp(p1 * t) - p1 * math.exp(p2 * t)) / (p1 - p2)

    # y rises monotonically up to the first peak (underdamped) or for ever (otherwise).
    if z < 1.0:
        wd = wn * math.sqrt(1.0 - z * z)
        t_peak = math.pi / wd
        overshoot = math.exp(-z * math.pi / math.sqrt(1.0 - z * z))
        peak, rise_end = 1.0 + overshoot, t_peak
        # Lowest value after the rise: y(t_high) or the first trough, y(2 pi / wd).
        settling_min = min(hi, 1.0 - overshoot * overshoot)
    else:
        t_peak, overshoot, peak = math.inf, 0.0, 1.0
        rise_end = 1.0 / wn
        while y(rise_end) < max(hi, 1.0 - eps):
            rise_end *= 2.0
        settling_min = hi

    def root(f: Callable[[float], float], a: float, b: float) -> float:
        from scipy.optimize import brentq

        return float(brentq(f, a, b, xtol=1e-14, rtol=4.0 * np.finfo(float).eps))

    t_lo = root(lambda t: y(t) - lo, 0.0, rise_end)
    t_hi = root(lambda t: y(t) - hi, 0.0, rise_end)

    # Settling time: the last time |y - 1| = eps.
    if z < 1.0:
        # |y - 1| peaks at t = k pi / wd with value overshoot^k and falls to 0 between
        # peaks, so the last crossing lies after the last peak that is >= eps.
        def outside(t: float) -> float:
            return abs(y(t) - 1.0) - eps

        k = max(0, math.floor(math.log(eps) / math.log(overshoot)))
        while k > 0 and outside(k * t_peak) < 0.0:
            k -= 1
        while outside((k + 1) * t_peak) >= 0.0:
            k += 1
        settling_time = root(outside, k * t_peak, (k + 1) * t_peak)
    else:
        settling_time = root(lambda t: y(t) - (1.0 - eps), 0.0, rise_end)

    return {
        "RiseTime": t_hi - t_lo,
        "SettlingTime": settling_time,
        "SettlingMin": settling_min,
        "SettlingMax": peak,
        "Overshoot": 100.0 * overshoot,
        "Undershoot": 0.0,
        "Peak": peak,
        "PeakTime": t_peak,
        "SteadyStateValue": 1.0,
    }


# --------------------------------------------------------------------------- lateral


def yaw_plant(lm: LinearModel) -> ct.TransferFunction:
    """Yaw from rudder, eq:gen71a: ``psi / delta_r = a_psi2 / (s (s + a_psi1))``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.

    Returns
    -------
    control.TransferFunction
        Input ``delta_r``, output ``psi``.
    """
    return ct.tf(
        [lm.a_psi2], [1.0, lm.a_psi1, 0.0], inputs="delta_r", outputs="psi", name="yaw_plant"
    )


def heading_closed_loop(lm: LinearModel, k_p: float, k_d: float) -> ct.TransferFunction:
    """RATC heading loop (eq:gen81), built with :func:`control.feedback`.

    ``delta_r = k_p (psi_c - psi) - k_d r`` around :func:`yaw_plant`.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    k_p, k_d : float
        Heading gains (negative on the Aerosonde, where ``a_psi2 < 0``).

    Returns
    -------
    control.TransferFunction
        Input ``psi_c``, output ``psi``.
    """
    k_p, k_d = _finite("k_p", k_p), _finite("k_d", k_d)
    t = _pd_on_measurement(yaw_plant(lm), k_p, k_d)
    return _named(t, "psi_c", "psi", "heading_closed_loop")


def heading_closed_form(lm: LinearModel, k_p: float, k_d: float) -> ct.TransferFunction:
    """Eq:gen81 as printed: ``k_p a_psi2 / (s^2 + (a_psi1 + a_psi2 k_d) s + k_p a_psi2)``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    k_p, k_d : float
        Heading gains.

    Returns
    -------
    control.TransferFunction
        Input ``psi_c``, output ``psi``.
    """
    k_p, k_d = _finite("k_p", k_p), _finite("k_d", k_d)
    a1, a2 = lm.a_psi1, lm.a_psi2
    return ct.tf(
        [k_p * a2],
        [1.0, a1 + a2 * k_d, k_p * a2],
        inputs="psi_c",
        outputs="psi",
        name="heading_closed_form",
    )


def roll_plant(lm: LinearModel) -> ct.TransferFunction:
    """Roll from aileron: ``phi / delta_a = a_phi2 / (s (s + a_phi1))``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.

    Returns
    -------
    control.TransferFunction
        Input ``delta_a``, output ``phi``.
    """
    return ct.tf(
        [lm.a_phi2], [1.0, lm.a_phi1, 0.0], inputs="delta_a", outputs="phi", name="roll_plant"
    )


def roll_closed_loop(lm: LinearModel, k_p: float, k_d: float) -> ct.TransferFunction:
    """Roll loop ``delta_a = k_p (phi_c - phi) - k_d p``, built with :func:`control.feedback`.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    k_p, k_d : float
        Roll gains.

    Returns
    -------
    control.TransferFunction
        Input ``phi_c``, output ``phi``.
    """
    k_p, k_d = _finite("k_p", k_p), _finite("k_d", k_d)
    t = _pd_on_measurement(roll_plant(lm), k_p, k_d)
    return _named(t, "phi_c", "phi", "roll_closed_loop")


def roll_closed_form(lm: LinearModel, k_p: float, k_d: float) -> ct.TransferFunction:
    """Closed roll loop ``k_p a_phi2 / (s^2 + (a_phi1 + a_phi2 k_d) s + k_p a_phi2)``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    k_p, k_d : float
        Roll gains.

    Returns
    -------
    control.TransferFunction
        Input ``phi_c``, output ``phi``.
    """
    k_p, k_d = _finite("k_p", k_p), _finite("k_d", k_d)
    a1, a2 = lm.a_phi1, lm.a_phi2
    return ct.tf(
        [k_p * a2],
        [1.0, a1 + a2 * k_d, k_p * a2],
        inputs="phi_c",
        outputs="phi",
        name="roll_closed_form",
    )


def course_plant(vg: float, g: float = G) -> ct.TransferFunction:
    """Course from bank in a coordinated turn, eq:coordTurn4: ``chi / phi = g / (V_g s)``.

    Parameters
    ----------
    vg : float
        Ground speed, m/s (> 0).
    g : float, optional
        Gravitational acceleration, m/s^2 (> 0).

    Returns
    -------
    control.TransferFunction
        Input ``phi``, output ``chi``.
    """
    vg = _positive("vg", vg, "a ground speed > 0 m/s")
    g = _positive("g", g, "a gravitational acceleration > 0 m/s^2")
    return ct.tf([g / vg], [1.0, 0.0], inputs="phi", outputs="chi", name="course_plant")


def course_closed_loop(
    lm: LinearModel,
    roll_kp: float,
    roll_kd: float,
    course_kp: float,
    course_ki: float,
    vg: float,
    g: float = G,
) -> ct.TransferFunction:
    """AOTC course loop by successive loop closure.

    ``phi_c = course_kp e + course_ki int(e)`` with ``e = chi_c - chi``, fed to the closed
    roll loop (:func:`roll_closed_loop`), whose bank drives :func:`course_plant`. No bank
    limit (linear model).

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    roll_kp, roll_kd : float
        Roll-loop gains.
    course_kp, course_ki : float
        Course PI gains (rad of bank per rad of course error, and per rad s).
    vg : float
        Ground speed, m/s (> 0); ``lm.va`` with no wind.
    g : float, optional
        Gravitational acceleration, m/s^2.

    Returns
    -------
    control.TransferFunction
        Input ``chi_c``, output ``chi`` (fourth order).
    """
    course_kp, course_ki = _finite("course_kp", course_kp), _finite("course_ki", course_ki)
    roll = roll_closed_loop(lm, roll_kp, roll_kd)
    loop = _pi(course_kp, course_ki) * roll * course_plant(vg, g)
    return _named(ct.feedback(loop, 1.0), "chi_c", "chi", "course_closed_loop")


def sideslip_plant(lm: LinearModel) -> ct.TransferFunction:
    """Sideslip from rudder: ``beta / delta_r = a_beta2 / (s + a_beta1)``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.

    Returns
    -------
    control.TransferFunction
        Input ``delta_r``, output ``beta``.
    """
    return ct.tf(
        [lm.a_beta2], [1.0, lm.a_beta1], inputs="delta_r", outputs="beta", name="sideslip_plant"
    )


# --------------------------------------------------------------------------- longitudinal


def pitch_plant(lm: LinearModel) -> ct.TransferFunction:
    """Pitch from elevator: ``theta / delta_e = a_theta3 / (s^2 + a_theta1 s + a_theta2)``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.

    Returns
    -------
    control.TransferFunction
        Input ``delta_e``, output ``theta``.
    """
    return ct.tf(
        [lm.a_theta3],
        [1.0, lm.a_theta1, lm.a_theta2],
        inputs="delta_e",
        outputs="theta",
        name="pitch_plant",
    )


def pitch_closed_loop(lm: LinearModel, k_p: float, k_d: float) -> ct.TransferFunction:
    """Pitch loop ``delta_e = k_p (theta_c - theta) - k_d q``, built with feedback.

    Its DC gain ``k_p a_theta3 / (a_theta2 + k_p a_theta3)`` is not 1 (Beard's
    ``K_theta_DC``); the altitude loop above it accounts for that.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    k_p, k_d : float
        Pitch gains (negative on the Aerosonde, where ``a_theta3 < 0``).

    Returns
    -------
    control.TransferFunction
        Input ``theta_c``, output ``theta``.
    """
    k_p, k_d = _finite("k_p", k_p), _finite("k_d", k_d)
    t = _pd_on_measurement(pitch_plant(lm), k_p, k_d)
    return _named(t, "theta_c", "theta", "pitch_closed_loop")


def pitch_closed_form(lm: LinearModel, k_p: float, k_d: float) -> ct.TransferFunction:
    """Closed pitch loop ``k_p a3 / (s^2 + (a1 + k_d a3) s + (a2 + k_p a3))``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    k_p, k_d : float
        Pitch gains.

    Returns
    -------
    control.TransferFunction
        Input ``theta_c``, output ``theta``.
    """
    k_p, k_d = _finite("k_p", k_p), _finite("k_d", k_d)
    a1, a2, a3 = lm.a_theta1, lm.a_theta2, lm.a_theta3
    return ct.tf(
        [k_p * a3],
        [1.0, a1 + k_d * a3, a2 + k_p * a3],
        inputs="theta_c",
        outputs="theta",
        name="pitch_closed_form",
    )


def altitude_closed_loop(
    lm: LinearModel,
    pitch_kp: float,
    pitch_kd: float,
    altitude_kp: float,
    altitude_ki: float,
) -> ct.TransferFunction:
    """Altitude loop by successive loop closure.

    ``theta_c = altitude_kp e + altitude_ki int(e)`` with ``e = h_c - h``, fed to the closed
    pitch loop, whose pitch drives ``h / theta = V_a / s`` (level flight, ``V_a = lm.va``).

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    pitch_kp, pitch_kd : float
        Pitch-loop gains.
    altitude_kp, altitude_ki : float
        Altitude PI gains (rad per m, rad per m s).

    Returns
    -------
    control.TransferFunction
        Input ``h_c``, output ``h`` (fourth order).
    """
    altitude_kp = _finite("altitude_kp", altitude_kp)
    altitude_ki = _finite("altitude_ki", altitude_ki)
    va = _positive("lm.va", lm.va, "an airspeed > 0 m/s")
    h_from_theta = ct.tf([va], [1.0, 0.0])
    loop = _pi(altitude_kp, altitude_ki) * pitch_closed_loop(lm, pitch_kp, pitch_kd) * h_from_theta
    return _named(ct.feedback(loop, 1.0), "h_c", "h", "altitude_closed_loop")


def airspeed_plant(lm: LinearModel) -> ct.TransferFunction:
    """Airspeed from throttle: ``V_a / delta_t = a_V2 / (s + a_V1)``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.

    Returns
    -------
    control.TransferFunction
        Input ``delta_t``, output ``va``.
    """
    return ct.tf([lm.a_v2], [1.0, lm.a_v1], inputs="delta_t", outputs="va", name="airspeed_plant")


def airspeed_closed_loop(lm: LinearModel, k_p: float, k_i: float) -> ct.TransferFunction:
    """Airspeed loop ``delta_t = k_p e + k_i int(e)``, ``e = va_c - va``.

    Closed: ``a_V2 (k_p s + k_i) / (s^2 + (a_V1 + a_V2 k_p) s + a_V2 k_i)``.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    k_p, k_i : float
        Throttle PI gains.

    Returns
    -------
    control.TransferFunction
        Input ``va_c``, output ``va``.
    """
    k_p, k_i = _finite("k_p", k_p), _finite("k_i", k_i)
    loop = _pi(k_p, k_i) * airspeed_plant(lm)
    return _named(ct.feedback(loop, 1.0), "va_c", "va", "airspeed_closed_loop")


# --------------------------------------------------------------------------- state space


def lateral_ss(lm: LinearModel) -> ct.StateSpace:
    """Lateral state-space model, all states as outputs.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.

    Returns
    -------
    control.StateSpace
        States and outputs ``(v, p, r, phi, psi)``, inputs ``(delta_a, delta_r)``.
    """
    a, b = lm.lateral_ss()
    states, inputs, _, _ = lm.names()
    n = len(states)
    return ct.ss(
        a,
        b,
        np.eye(n),
        np.zeros((n, len(inputs))),
        states=list(states),
        inputs=list(inputs),
        outputs=list(states),
        name="lateral",
    )


def longitudinal_ss(lm: LinearModel) -> ct.StateSpace:
    """Longitudinal state-space model, all states as outputs.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.

    Returns
    -------
    control.StateSpace
        States and outputs ``(u, w, q, theta, h)``, inputs ``(delta_e, delta_t)``.
    """
    a, b = lm.longitudinal_ss()
    _, _, states, inputs = lm.names()
    n = len(states)
    return ct.ss(
        a,
        b,
        np.eye(n),
        np.zeros((n, len(inputs))),
        states=list(states),
        inputs=list(inputs),
        outputs=list(states),
        name="longitudinal",
    )


def ratc_lateral_closed_loop(
    lm: LinearModel,
    k_p: float,
    k_d: float,
    k_p_phi: float,
    k_d_phi: float,
    *,
    moment_compensation: bool = False,
    aircraft: Aircraft | None = None,
) -> ct.StateSpace:
    """RATC around the full linearised lateral model: heading PD on the rudder, wings held
    level by the roll PD.

    ``delta_r = k_p (psi_c - psi) - k_d r`` and ``delta_a = -k_p_phi phi - k_d_phi p``
    (deviations from trim) close :func:`lateral_ss`. Unlike :func:`heading_closed_loop`
    (eq:gen81, the paper's ``d_psi = 0``), this keeps every coupling of the linear model:
    on the Aerosonde the weathercock term ``C_n_beta beta`` leaves a slow pole next to the
    zero at the side-force pole, and a heading step stalls near 70-90 % of the command
    before it creeps on.

    With ``moment_compensation`` the loop includes the autopilot option of the same name,
    the autopilot's own law (``wingslevel._core.moment_compensation`` of ``aircraft``, not a
    copy): the rudder cancels the ``beta``, ``p`` and ``delta_a`` terms of the
    yaw-acceleration row, the aileron the ``beta``, ``r`` and ``delta_r`` terms of the
    roll-acceleration row (``beta = v / V_a``). The heading response is then eq:gen81 up to
    the small ``1/cos(theta)`` of the Euler-rate kinematics.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    k_p, k_d : float
        Heading gains (eq:gen61c).
    k_p_phi, k_d_phi : float
        Roll gains.
    moment_compensation : bool
        Close the loop with the moment feed-forward.
    aircraft : Aircraft, optional
        The airframe of ``lm``; needed with ``moment_compensation``.

    Returns
    -------
    control.StateSpace
        Input ``psi_c``; outputs ``psi``, ``phi`` (rad), ``beta`` (rad, ``v / V_a``),
        ``delta_a``, ``delta_r`` (rad, about trim); states ``(v, p, r, phi, psi)``.

    Raises
    ------
    ValueError
        If a gain is not finite.
    """
    k_p, k_d = _finite("k_p", k_p), _finite("k_d", k_d)
    k_p_phi, k_d_phi = _finite("k_p_phi", k_p_phi), _finite("k_d_phi", k_d_phi)
    a, b = (np.asarray(m, dtype=float) for m in lm.lateral_ss())
    iv, ip, ir, iphi, ipsi = range(5)
    # loop outputs u = K x + L psi_c (rows delta_a, delta_r)
    k = np.zeros((2, 5))
    k[0, ip], k[0, iphi] = -k_d_phi, -k_p_phi
    k[1, ir], k[1, ipsi] = -k_d, -k_p
    ell = np.array([[0.0], [k_p]])
    if moment_compensation:
        if aircraft is None:
            raise ParameterError(
                "`aircraft` is needed with moment_compensation=True (the compensation is the "
                "autopilot's own, wingslevel._core.moment_compensation, for that airframe)"
            )

        # The autopilot's compensation (Rust, autopilot::compensation) is linear in
        # (u_a, u_r, beta, p, r) at the trim airspeed: read its matrix column by column,
        # u_total = G_u u + g_beta v / V_a + g_p p + g_r r.
        def column(u_a: float, u_r: float, beta: float, p: float, r: float) -> NDArray[Any]:
            da, dr = _core.moment_compensation(aircraft, u_a, u_r, beta, p, r, lm.va, 1.0)
            return np.array([da, dr])

        g_u = np.column_stack([column(1, 0, 0, 0, 0), column(0, 1, 0, 0, 0)])
        f = np.zeros((2, 5))
        f[:, iv] = column(0, 0, 1, 0, 0) / lm.va
        f[:, ip] = column(0, 0, 0, 1, 0)
        f[:, ir] = column(0, 0, 0, 0, 1)
        k, ell = g_u @ k + f, g_u @ ell
    a_cl = a + b @ k
    b_cl = b @ ell
    c = np.vstack([np.eye(5)[ipsi], np.eye(5)[iphi], np.eye(5)[iv] / lm.va, k])
    d = np.vstack([np.zeros((3, 1)), ell])
    states, _, _, _ = lm.names()
    return ct.ss(
        a_cl,
        b_cl,
        c,
        d,
        states=list(states),
        inputs=["psi_c"],
        outputs=["psi", "phi", "beta", "delta_a", "delta_r"],
        name="ratc_lateral_closed_loop",
    )


# --------------------------------------------------------------------------- design


def design_heading(
    lm: LinearModel, omega_n: float, zeta: float
) -> tuple[float, float, ct.TransferFunction]:
    """RATC heading gains (eq:gen61c, :func:`wingslevel.ratc_gains`) and the closed loop.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    omega_n : float
        Heading-loop natural frequency, rad/s (> 0).
    zeta : float
        Heading-loop damping ratio, in (0, 10].

    Returns
    -------
    k_p, k_d : float
        Heading gains.
    closed_loop : control.TransferFunction
        :func:`heading_closed_loop` with these gains.

    Raises
    ------
    ValueError
        If ``omega_n`` or ``zeta`` is out of range, or the plant has ``a_psi2 = 0``.
    """
    k_p, k_d = ratc_gains(lm.a_psi1, lm.a_psi2, omega_n, zeta)
    return k_p, k_d, heading_closed_loop(lm, k_p, k_d)


def design_roll(
    lm: LinearModel, omega_n: float, zeta: float
) -> tuple[float, float, ct.TransferFunction]:
    """Roll gains (:func:`wingslevel.roll_gains`) and the closed roll loop.

    Parameters
    ----------
    lm : LinearModel
        Linear model at the trim.
    omega_n : float
        Roll-loop natural frequency, rad/s (> 0).
    zeta : float
        Roll-loop damping ratio, in (0, 10].

    Returns
    -------
    k_p, k_d : float
        Roll gains.
    closed_loop : control.TransferFunction
        :func:`roll_closed_loop` with these gains.

    Raises
    ------
    ValueError
        If ``omega_n`` or ``zeta`` is out of range, or the plant has ``a_phi2 = 0``.
    """
    k_p, k_d = roll_gains(lm.a_phi1, lm.a_phi2, omega_n, zeta)
    return k_p, k_d, roll_closed_loop(lm, k_p, k_d)
