r"""Fit the yaw and roll models from logged data, check identifiability, derive gains.

Models (eq:gen51 and its roll analogue)::

    psi_ddot = -a_psi1 psi_dot + a_psi2 delta_r + d
    phi_ddot = -a_phi1 phi_dot + a_phi2 delta_a + d

Method: state-variable filter (SVF)
-----------------------------------
The logged rate ``x = psi_dot`` (or ``phi_dot``) is differentiated only once, and not
numerically: both sides of ``x' = -a1 x + a2 u + d`` are passed through the same stable
filter ``F(s) = lam^2 / (s + lam)^2``. Because ``s F(s)`` is proper, the filtered
derivative ``(sF) x`` is computed exactly from samples of ``x`` (first-order-hold
simulation, :func:`scipy.signal.lsim`), and the regression ``(sF) x = -a1 (F x) + a2 (F u)
+ d (F 1)`` holds for any ``lam``. Noise above ``lam`` is attenuated in every column alike;
there is no double (or even single) finite-difference of noisy data. Samples within
``6/lam`` of the start (filter initial transient) are dropped.

Confidence intervals are 95 % Newey-West (HAC) intervals because the filtered residuals
are coloured. Whiteness is a Ljung-Box test on the residuals decimated to the filter's
correlation time (``~3/lam``), so the filter's own colouring is not mistaken for model
error; it is reported, not used to refuse a fit.

Identifiability
---------------
A fit is refused (``identifiable=False``; the coefficients ``a1``, ``a2``, ``d`` and their
intervals are NaN, the least-squares numbers kept only in ``raw`` for diagnosis) when:
the sample rate is below 10 Hz or below 5x the fitted bandwidth ``a1 / 2 pi``; the aircraft
is on the ground (median groundspeed < 3 m/s); the input or the rate is not excited
(standard deviation below 5x its noise floor, estimated from fourth differences); the
input is collinear with the other surface (``|corr| > 0.9`` or VIF > 10, e.g. the autopilot
mixing aileron into rudder: the yaw due to aileron would be credited to the rudder); too
few samples; or a coefficient's 95 % interval is wider than +-50 % of its value.
:meth:`FitResult.require` raises :class:`IdentifiabilityError` instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from ._errors import IdentifiabilityError, ParameterError

if TYPE_CHECKING:
    from .load import FlightLog

Axis = Literal["yaw", "roll"]
MIN_RATE_HZ = 10.0
RATE_BANDWIDTH_FACTOR = 5.0
GROUND_SPEED_MS = 3.0
SNR_MIN = 5.0
COLLINEAR_CORR = 0.9
VIF_MAX = 10.0
REL_CI_MAX = 0.5
MIN_SAMPLES = 50


@dataclass
class FitResult:
    """Result of :func:`fit_yaw` / :func:`fit_roll`.

    Attributes
    ----------
    axis : {"yaw", "roll"}
        Which model.
    a1, a2, d : float
        Coefficients (NaN when not identifiable).
    ci : dict
        95 % intervals ``{"a1": (lo, hi), ...}`` (NaN when not identifiable).
    r2 : float
        Coefficient of determination of the filtered regression.
    ljung_box_p : float
        p-value of the residual whiteness test (see module notes).
    white : bool
        ``ljung_box_p > 0.01``.
    fs_hz : float
        Sample rate used.
    bandwidth_hz : float
        ``|a1| / 2 pi`` from the least-squares numbers.
    n : int
        Samples in the regression.
    identifiable : bool
        Whether the data identify the model.
    reasons : list of str
        Why not (empty when identifiable).
    raw : dict
        Least-squares ``a1``, ``a2``, ``d`` whatever the verdict (for diagnosis only).
    diagnostics : dict
        Excitation, collinearity, condition number, groundspeed, filter ``lam``.
    """

    axis: Axis
    a1: float
    a2: float
    d: float
    ci: dict[str, tuple[float, float]]
    r2: float
    ljung_box_p: float
    white: bool
    fs_hz: float
    bandwidth_hz: float
    n: int
    identifiable: bool
    reasons: list[str] = field(default_factory=list)
    raw: dict[str, float] = field(default_factory=dict)
    diagnostics: dict[str, float] = field(default_factory=dict)

    def require(self) -> FitResult:
        """Return self, or raise :class:`IdentifiabilityError` listing the reasons."""
        if not self.identifiable:
            raise IdentifiabilityError(
                f"{self.axis} model not identifiable: " + "; ".join(self.reasons)
            )
        return self

    def gains(self, omega_n: float, zeta: float) -> tuple[float, float]:
        """``(k_p, k_d)`` by eq:gen61c; raises :class:`IdentifiabilityError` if not identifiable."""
        self.require()
        return gains_from_fit(self.a1, self.a2, omega_n, zeta)

    def summary(self) -> str:
        """Human-readable multi-line summary."""
        sym = "psi" if self.axis == "yaw" else "phi"
        u = "delta_r" if self.axis == "yaw" else "delta_a"
        lines = [f"{self.axis} model: {sym}_ddot = -a1 {sym}_dot + a2 {u} + d"]
        lines.append(
            f"  samples {self.n} at {self.fs_hz:.1f} Hz; filter lam {self.diagnostics.get('lam', float('nan')):.1f} rad/s"
        )
        if self.identifiable:
            for k in ("a1", "a2", "d"):
                lo, hi = self.ci[k]
                lines.append(f"  {k} = {getattr(self, k):+.5g}   95% CI [{lo:+.5g}, {hi:+.5g}]")
        else:
            lines.append("  NOT IDENTIFIABLE:")
            lines.extend(f"    - {r}" for r in self.reasons)
        if not self.identifiable and self.raw:
            lines.append(
                "  (least-squares numbers, not to be used: "
                + ", ".join(f"{k}={v:+.4g}" for k, v in self.raw.items())
                + ")"
            )
        if not self.n:
            return "\n".join(lines)
        lines.append(
            f"  R^2 {self.r2:.4f}; residual whiteness (Ljung-Box) p = {self.ljung_box_p:.3g}"
            f" ({'white' if self.white else 'not white'})"
        )
        dg = self.diagnostics
        lines.append(
            "  excitation SNR input {:.1f}, rate {:.1f}; corr(input, other surface) {:+.3f}; "
            "VIF {:.1f}; cond {:.1f}".format(
                dg.get("snr_input", float("nan")),
                dg.get("snr_rate", float("nan")),
                dg.get("corr_other", float("nan")),
                dg.get("vif_input", float("nan")),
                dg.get("cond", float("nan")),
            )
        )
        return "\n".join(lines)


def gains_from_fit(a1: float, a2: float, omega_n: float, zeta: float) -> tuple[float, float]:
    """PD gains placing the closed loop at ``s^2 + 2 zeta omega_n s + omega_n^2`` (eq:gen61c).

    ``k_p = omega_n^2 / a2``, ``k_d = (2 zeta omega_n - a1) / a2``; the closed loop of
    ``a2 / (s (s + a1))`` under ``u = k_p (x_c - x) - k_d x_dot`` is
    ``s^2 + (a1 + a2 k_d) s + a2 k_p``. Works for the yaw (RATC) and the roll loop alike.

    Parameters
    ----------
    a1, a2 : float
        Plant coefficients (``a2 != 0``).
    omega_n : float
        Design natural frequency (rad/s, > 0).
    zeta : float
        Design damping ratio (>= 0).

    Returns
    -------
    k_p, k_d : float
        Proportional and derivative gains.

    Raises
    ------
    ParameterError
        For non-finite inputs, ``a2 == 0``, ``omega_n <= 0`` or ``zeta < 0``.
    """
    vals = (a1, a2, omega_n, zeta)
    if not all(math.isfinite(float(v)) for v in vals):
        raise ParameterError(f"gains_from_fit: non-finite input {vals}")
    if a2 == 0.0:
        raise ParameterError("gains_from_fit: a2 must be non-zero")
    if omega_n <= 0.0 or zeta < 0.0:
        raise ParameterError(
            f"gains_from_fit: need omega_n > 0 and zeta >= 0, got {omega_n}, {zeta}"
        )
    k_p = omega_n**2 / a2
    k_d = (2.0 * zeta * omega_n - a1) / a2
    return float(k_p), float(k_d)


ratc_gains = gains_from_fit


def closed_loop_poles(a1: float, a2: float, k_p: float, k_d: float) -> NDArray[np.complex128]:
    """Roots of ``s^2 + (a1 + a2 k_d) s + a2 k_p``."""
    return np.roots([1.0, a1 + a2 * k_d, a2 * k_p]).astype(complex)


def designed_poles(omega_n: float, zeta: float) -> NDArray[np.complex128]:
    """Roots of ``s^2 + 2 zeta omega_n s + omega_n^2``."""
    return np.roots([1.0, 2.0 * zeta * omega_n, omega_n**2]).astype(complex)


def check_closed_loop(
    a1: float,
    a2: float,
    k_p: float,
    k_d: float,
    omega_n: float,
    zeta: float,
    rtol: float = 1e-9,
) -> bool:
    """Whether the closed-loop poles equal the designed ones (sorted, within ``rtol``)."""
    got = np.sort_complex(closed_loop_poles(a1, a2, k_p, k_d))
    want = np.sort_complex(designed_poles(omega_n, zeta))
    return bool(np.allclose(got, want, rtol=rtol, atol=rtol * max(1.0, omega_n)))


# --------------------------------------------------------------------------- fitting


def _svf(t: np.ndarray, x: np.ndarray, lam: float) -> tuple[np.ndarray, np.ndarray]:
    from scipy import signal

    a = np.array([[-lam, 0.0], [lam, -lam]])
    b = np.array([[lam], [0.0]])
    c = np.array([[0.0, 1.0], [lam, -lam]])
    sys = signal.StateSpace(a, b, c, np.zeros((2, 1)))
    _, y, _ = signal.lsim(sys, x, t, interp=True)
    return y[:, 0], y[:, 1]


def _noise_floor(x: np.ndarray) -> float:
    """White-noise standard deviation from 4th differences (``var = 70 sigma^2`` for white noise).

    A 4th difference passes a sine at ``omega`` with gain ``(2 sin(omega h / 2))^4``, so a
    deliberate excitation at a few Hz (e.g. above the dutch roll at 50 Hz logging) is not
    mistaken for noise, as it was with 2nd differences (gain ``(omega h)^2``: any input
    above ~fs/9 read as SNR < 5 whatever its amplitude).
    """
    if x.size < 9:
        return float("nan")
    d4 = np.diff(x, 4)
    return float(np.std(d4) / math.sqrt(70.0))


def _ljung_box(res: np.ndarray, lags: int) -> float:
    from scipy import stats

    r = res - res.mean()
    n = r.size
    if n < lags + 5:
        return float("nan")
    denom = float(np.dot(r, r))
    if denom == 0.0:
        return float("nan")
    q = 0.0
    for k in range(1, lags + 1):
        rho = float(np.dot(r[k:], r[:-k])) / denom
        q += rho * rho / (n - k)
    q *= n * (n + 2)
    return float(stats.chi2.sf(q, lags))


def _hac_cov(x: np.ndarray, e: np.ndarray, lags: int) -> np.ndarray:
    xe = x * e[:, None]
    s = xe.T @ xe
    for lag in range(1, lags + 1):
        w = 1.0 - lag / (lags + 1.0)
        g = xe[lag:].T @ xe[:-lag]
        s += w * (g + g.T)
    xtx_inv = np.linalg.pinv(x.T @ x)
    return xtx_inv @ s @ xtx_inv


def _vif(cols: list[np.ndarray]) -> list[float]:
    z = np.column_stack([(c - c.mean()) / (c.std() or 1.0) for c in cols])
    out = []
    for j in range(z.shape[1]):
        others = np.delete(z, j, axis=1)
        beta, *_ = np.linalg.lstsq(others, z[:, j], rcond=None)
        res = z[:, j] - others @ beta
        r2 = 1.0 - res.var() / (z[:, j].var() or 1.0)
        out.append(float(1.0 / max(1.0 - r2, 1e-12)))
    return out


def fit_axis(
    t: ArrayLike,
    rate: ArrayLike,
    u: ArrayLike,
    *,
    axis: Axis,
    other: ArrayLike | None = None,
    groundspeed: ArrayLike | None = None,
    fs_hz: float | None = None,
    lam: float | None = None,
) -> FitResult:
    """Fit ``x' = -a1 x + a2 u + d`` for one axis (see the module notes for the method).

    Parameters
    ----------
    t : array_like
        Time (s), increasing.
    rate : array_like
        ``psi_dot`` (yaw) or ``phi_dot`` (roll), rad/s.
    u : array_like
        Rudder (yaw) or aileron (roll) deflection, rad.
    axis : {"yaw", "roll"}
        Which model (labels and messages).
    other : array_like, optional
        The other surface (aileron for yaw, rudder for roll), for the collinearity check.
    groundspeed : array_like, optional
        Groundspeed (m/s), for the ground check.
    fs_hz : float, optional
        Effective sample rate when the inputs were logged slower than ``t`` suggests
        (default: from the median step of ``t``).
    lam : float, optional
        SVF bandwidth in rad/s (default ``2 pi fs / 8``).

    Returns
    -------
    FitResult
        Coefficients, intervals, quality and identifiability.
    """
    if axis not in ("yaw", "roll"):
        raise ParameterError(f"axis must be 'yaw' or 'roll', got {axis!r}")
    t = np.asarray(t, dtype=float)
    x = np.asarray(rate, dtype=float)
    uu = np.asarray(u, dtype=float)
    oth = None if other is None else np.asarray(other, dtype=float)
    gs = None if groundspeed is None else np.asarray(groundspeed, dtype=float)
    good = np.isfinite(t) & np.isfinite(x) & np.isfinite(uu)
    if oth is not None:
        good &= np.isfinite(oth)
    t, x, uu = t[good], x[good], uu[good]
    oth = None if oth is None else oth[good]
    reasons: list[str] = []
    u_name = "rudder" if axis == "yaw" else "aileron"
    o_name = "aileron" if axis == "yaw" else "rudder"
    nan = float("nan")
    if t.size < MIN_SAMPLES:
        return _refused(axis, t.size, [f"only {t.size} usable samples (need {MIN_SAMPLES})"])
    order = np.argsort(t)
    t, x, uu = t[order], x[order], uu[order]
    oth = None if oth is None else oth[order]
    dt = np.diff(t)
    dt_med = float(np.median(dt[dt > 0])) if np.any(dt > 0) else nan
    fs_data = 1.0 / dt_med if dt_med > 0 else nan
    fs = float(fs_hz) if fs_hz is not None else fs_data
    # uniform grid at the data rate
    tg = t[0] + dt_med * np.arange(math.floor((t[-1] - t[0]) / dt_med) + 1)
    xg = np.interp(tg, t, x)
    ug = np.interp(tg, t, uu)
    og = None if oth is None else np.interp(tg, t, oth)
    lam_v = float(lam) if lam is not None else 2.0 * math.pi * fs_data / 8.0
    fx, sfx = _svf(tg, xg, lam_v)
    fu, _ = _svf(tg, ug, lam_v)
    f1, _ = _svf(tg, np.ones_like(tg), lam_v)
    keep = tg - tg[0] >= 6.0 / lam_v
    y = sfx[keep]
    X = np.column_stack([-fx[keep], fu[keep], f1[keep]])
    n = int(y.size)
    if n < MIN_SAMPLES:
        return _refused(axis, n, [f"record too short: {n} samples after the filter transient"])
    theta, *_ = np.linalg.lstsq(X, y, rcond=None)
    res = y - X @ theta
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res**2)) / ss_tot if ss_tot > 0 else nan
    hac_lags = max(1, math.ceil(4.0 * fs_data / lam_v))
    cov = _hac_cov(X, res, hac_lags)
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    half = 1.96 * se
    dec = max(1, math.ceil(3.0 * fs_data / lam_v))
    rd = res[::dec]
    lb_p = _ljung_box(rd, max(1, min(20, rd.size // 5)))
    a1, a2, d = (float(v) for v in theta)
    bw = abs(a1) / (2.0 * math.pi)

    # diagnostics
    nu, nx = _noise_floor(uu), _noise_floor(x)
    snr_u = float(np.std(uu) / nu) if nu > 0 else (math.inf if np.std(uu) > 0 else 0.0)
    snr_x = float(np.std(x) / nx) if nx > 0 else (math.inf if np.std(x) > 0 else 0.0)
    z = np.column_stack([(c - c.mean()) / (c.std() or 1.0) for c in X[:, :2].T])
    cond = float(np.linalg.cond(np.column_stack([z, np.ones(n)])))
    diag: dict[str, float] = {
        "lam": lam_v,
        "snr_input": snr_u,
        "snr_rate": snr_x,
        "cond": cond,
        "std_input": float(np.std(uu)),
        "std_rate": float(np.std(x)),
        "noise_input": nu,
        "noise_rate": nx,
        "hac_lags": float(hac_lags),
        "corr_other": nan,
        "vif_input": nan,
        "groundspeed_median": nan,
    }
    if fs < MIN_RATE_HZ:
        reasons.append(f"sample rate {fs:.2f} Hz is below {MIN_RATE_HZ:g} Hz")
    if math.isfinite(bw) and fs < RATE_BANDWIDTH_FACTOR * bw:
        reasons.append(
            f"sample rate {fs:.2f} Hz is below {RATE_BANDWIDTH_FACTOR:g}x the fitted bandwidth "
            f"{bw:.2f} Hz"
        )
    if gs is not None and gs.size:
        g = float(np.nanmedian(gs))
        diag["groundspeed_median"] = g
        if not g >= GROUND_SPEED_MS:
            reasons.append(f"on the ground: median groundspeed {g:.2f} m/s (< {GROUND_SPEED_MS:g})")
    if not snr_u >= SNR_MIN or np.std(uu) < 1e-4:
        reasons.append(
            f"{u_name} not excited: std {np.std(uu):.3g} rad vs noise {nu:.3g} (SNR {snr_u:.1f} < {SNR_MIN:g})"
        )
    if not snr_x >= SNR_MIN or np.std(x) < 1e-4:
        reasons.append(
            f"rate not excited: std {np.std(x):.3g} rad/s vs noise {nx:.3g} (SNR {snr_x:.1f} < {SNR_MIN:g})"
        )
    if og is not None and np.std(og) > 0 and np.std(ug) > 0:
        c = float(np.corrcoef(ug, og)[0, 1])
        vif = _vif([ug, og])[0]
        diag["corr_other"], diag["vif_input"] = c, vif
        if abs(c) > COLLINEAR_CORR or vif > VIF_MAX:
            reasons.append(
                f"{u_name} collinear with {o_name}: corr {c:+.3f}, VIF {vif:.1f} "
                "(e.g. the autopilot mixing aileron into rudder); their effects cannot be separated"
            )
    for name, val, h in (("a1", a1, half[0]), ("a2", a2, half[1])):
        if not (math.isfinite(h) and abs(h) <= REL_CI_MAX * abs(val)):
            reasons.append(f"{name} poorly determined: {val:+.4g} +- {h:.3g} (95 %)")
    ident = not reasons
    ci = {
        k: ((v - h, v + h) if ident else (nan, nan))
        for k, v, h in zip(("a1", "a2", "d"), (a1, a2, d), half, strict=True)
    }
    return FitResult(
        axis=axis,
        a1=a1 if ident else nan,
        a2=a2 if ident else nan,
        d=d if ident else nan,
        ci=ci,
        r2=r2,
        ljung_box_p=lb_p,
        white=bool(lb_p > 0.01),
        fs_hz=fs,
        bandwidth_hz=bw,
        n=n,
        identifiable=ident,
        reasons=reasons,
        raw={"a1": a1, "a2": a2, "d": d},
        diagnostics=diag,
    )


def _refused(axis: Axis, n: int, reasons: list[str]) -> FitResult:
    nan = float("nan")
    return FitResult(
        axis=axis,
        a1=nan,
        a2=nan,
        d=nan,
        ci={k: (nan, nan) for k in ("a1", "a2", "d")},
        r2=nan,
        ljung_box_p=nan,
        white=False,
        fs_hz=nan,
        bandwidth_hz=nan,
        n=n,
        identifiable=False,
        reasons=reasons,
        raw={},
        diagnostics={},
    )


_COLS = {
    "yaw": ("psi_dot", "rudder", "aileron"),
    "roll": ("phi_dot", "aileron", "rudder"),
}


def _fit_frame(data: pd.DataFrame | FlightLog, axis: Axis, **kw: object) -> FitResult:
    if not isinstance(data, pd.DataFrame):
        return fit_log(data, axis, **kw)  # type: ignore[arg-type]
    rate_col, u_col, o_col = _COLS[axis]
    for c in (rate_col, u_col):
        if c not in data:
            raise ParameterError(
                f"fit_{axis}: data needs a {c!r} column (has {list(data.columns)})"
            )
    t = data["t_s"].to_numpy() if "t_s" in data else data.index.to_numpy(dtype=float)
    return fit_axis(
        t,
        data[rate_col].to_numpy(),
        data[u_col].to_numpy(),
        axis=axis,
        other=data[o_col].to_numpy() if o_col in data else None,
        groundspeed=data["groundspeed"].to_numpy() if "groundspeed" in data else None,
        **kw,  # type: ignore[arg-type]
    )


def fit_yaw(data: pd.DataFrame | FlightLog, **kw: object) -> FitResult:
    """Fit ``psi_ddot = -a_psi1 psi_dot + a_psi2 delta_r + d``.

    Parameters
    ----------
    data : DataFrame or FlightLog
        A frame indexed by time (or with ``t_s``) with ``psi_dot`` and ``rudder`` columns,
        optionally ``aileron`` and ``groundspeed``; or a loaded log (see :func:`fit_log`).
    **kw
        Passed to :func:`fit_axis` (``fs_hz``, ``lam``) or :func:`fit_log`.

    Returns
    -------
    FitResult
        ``a1`` = a_psi1, ``a2`` = a_psi2.
    """
    return _fit_frame(data, "yaw", **kw)


def fit_roll(data: pd.DataFrame | FlightLog, **kw: object) -> FitResult:
    """Fit ``phi_ddot = -a_phi1 phi_dot + a_phi2 delta_a + d`` (columns ``phi_dot``, ``aileron``).

    See :func:`fit_yaw` for the parameters.
    """
    return _fit_frame(data, "roll", **kw)


def log_fit_frame(log: FlightLog) -> tuple[pd.DataFrame, float]:
    """Rates, surfaces and groundspeed of a log on the attitude time base.

    Returns
    -------
    frame : DataFrame
        ``phi_dot``, ``psi_dot``, ``aileron``, ``rudder`` (when present), ``groundspeed``.
    fs_hz : float
        The lower of the attitude and servo sample rates.
    """
    att = log.attitude
    surf = log.surfaces
    t = att.index.to_numpy(dtype=float)
    ts = surf.index.to_numpy(dtype=float)
    frame = pd.DataFrame(
        {"phi_dot": att["phi_dot"].to_numpy(), "psi_dot": att["psi_dot"].to_numpy()},
        index=att.index,
    )
    for c in ("aileron", "rudder"):
        if c in surf:
            frame[c] = np.interp(t, ts, surf[c].to_numpy(), left=np.nan, right=np.nan)
    if log.has("groundspeed"):
        g = log.groundspeed
        frame["groundspeed"] = np.interp(
            t, g.index.to_numpy(dtype=float), g["groundspeed"].to_numpy()
        )
    fs = min(log.rate_hz("attitude"), log.rate_hz("surfaces"))
    return frame, fs


def fit_log(
    log: FlightLog,
    axis: Axis = "yaw",
    *,
    modes: tuple[str, ...] | None = None,
    lam: float | None = None,
) -> FitResult:
    """Fit one axis from a loaded log.

    Parameters
    ----------
    log : FlightLog
        The log (needs attitude and servo outputs).
    axis : {"yaw", "roll"}
        Which model.
    modes : tuple of str, optional
        Keep only samples in these flight modes (default: all).
    lam : float, optional
        SVF bandwidth (rad/s).

    Returns
    -------
    FitResult
        Not identifiable (with the reason) when the log lacks servo outputs or a rudder /
        aileron channel.
    """
    rate_col, u_col, o_col = _COLS[axis]
    ground: list[str] = []
    if log.has("groundspeed"):
        g = float(np.nanmedian(log.groundspeed["groundspeed"].to_numpy()))
        if not g >= GROUND_SPEED_MS:
            ground.append(f"on the ground: median groundspeed {g:.2f} m/s (< {GROUND_SPEED_MS:g})")
    missing = [n for n in ("attitude", "surfaces") if not log.has(n)]
    if missing:
        from .load import _NEEDS

        kinds = " / ".join(t for n in missing for t in _NEEDS[n])
        return _refused(
            axis,
            0,
            [f"the log has no {' or '.join(missing)} ({kinds} messages)", *ground],
        )
    frame, fs = log_fit_frame(log)
    if u_col not in frame or frame[u_col].isna().all():
        return _refused(
            axis,
            0,
            [f"no usable {u_col} output in the log (servo mapping or PWM 0)", *ground],
        )
    if modes is not None:
        frame = frame[np.isin(log.mode_at(frame.index), list(modes))]
    t = frame.index.to_numpy(dtype=float)
    return fit_axis(
        t,
        frame[rate_col].to_numpy(),
        frame[u_col].to_numpy(),
        axis=axis,
        other=frame[o_col].to_numpy() if o_col in frame else None,
        groundspeed=frame["groundspeed"].to_numpy() if "groundspeed" in frame else None,
        fs_hz=fs,
        lam=lam,
    )
