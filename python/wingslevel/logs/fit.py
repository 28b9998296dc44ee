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

Sideslip-augmented model (optional)
-----------------------------------
eq:gen51 lumps into ``d`` the terms ``(1/2) rho Va^2 S b (C_r_beta beta + C_r_p b p/(2Va)
+ C_r_delta_a delta_a)``. The rudder's side force makes sideslip, so the weathercock term
correlates with the rudder and biases ``a1`` (see ``tests/logs/test_nonlinear_synthetic.py``).
When the log carries sideslip (AOA_SSA / DataFlash AOA) the yaw fit can regress it out::

    psi_ddot = -a1 psi_dot + a2 delta_r + c_beta beta [+ c_p p + c_da delta_a] + d

with ``c_beta = (1/2) rho Va^2 S b C_r_beta``. ``beta`` alone is not enough: at the
frequencies where sideslip is measurable the roll rate (driven by the rudder through
``C_ell_beta beta``) and the aileron feedback that holds the wings level carry
``C_r_p p`` and ``C_r_delta_a delta_a`` terms of the same size, so by default (``cross=
"auto"``) they come in with ``beta``: that is the whole yaw-moment equation of the linear
model. The roll fit can take ``c_beta beta + c_r r + c_dr delta_r`` likewise (off by
default). ``beta="auto"`` (the yaw default) uses the sideslip only when it is excited (its
state-variable-filtered standard deviation at least 5x that of its white-noise floor
filtered alike), not collinear with the other regressors (VIF <= 10) and ``c_beta`` is
determined (95 % interval within +-50 %); otherwise it fits eq:gen51 and says why in
:attr:`FitResult.notes`. ``beta=True`` insists, and those failures refuse the fit.
High-frequency rudder excitation (above the dutch roll) makes sideslip only through the
side force, ``beta ~ Y_dr delta_r / (j omega Va)``: hundredths of a degree, in phase with
``r`` (the very collinearity that biases ``a1``), and below any sideslip sensor; such a
log gives the base model under ``"auto"``. Excitation through the dutch roll (0.2-8 Hz)
makes degrees of sideslip, and the augmented fit then recovers ``a_psi1``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Literal, NamedTuple

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from wingslevel._core import Aircraft
from wingslevel._core import ratc_gains as _core_ratc_gains
from wingslevel.errors import IdentifiabilityError, ParameterError, WingslevelError

from .flight_log import _NEEDS

if TYPE_CHECKING:
    from .flight_log import FlightLog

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
    model: str = ""
    terms: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def augmented(self) -> bool:
        """Whether the sideslip term is in the fitted model."""
        return "c_beta" in self.raw

    def sideslip_derivative(
        self, *, rho: float, va: float, s: float, b: float
    ) -> tuple[float, tuple[float, float]]:
        """``C_r_beta`` (yaw) or ``C_p_beta`` (roll) implied by ``c_beta``, with its 95 % CI.

        ``c_beta / ((1/2) rho Va^2 S b)``; NaN when the sideslip term was not fitted or
        the fit is not identifiable.
        """
        nan = float("nan")
        qsb = 0.5 * rho * va * va * s * b
        cb = self.terms.get("c_beta", nan)
        lo, hi = self.ci.get("c_beta", (nan, nan))
        return cb / qsb, (lo / qsb, hi / qsb)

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
        model = self.model or _model_string(self.axis, ())
        lines = [f"{self.axis} model: {model}"]
        lines.append(
            f"  samples {self.n} at {self.fs_hz:.1f} Hz; filter lam {self.diagnostics.get('lam', float('nan')):.1f} rad/s"
        )
        if self.identifiable:
            for k in ("a1", "a2", *self.terms, "d"):
                lo, hi = self.ci.get(k, (float("nan"), float("nan")))
                v = self.terms[k] if k in self.terms else getattr(self, k)
                lines.append(f"  {k} = {v:+.5g}   95% CI [{lo:+.5g}, {hi:+.5g}]")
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
        if "snr_beta" in dg:
            lines.append(
                "  sideslip: filtered SNR {:.1f}; VIF rate {:.1f}, input {:.1f}, beta {:.1f}".format(
                    dg["snr_beta"],
                    dg.get("vif_rate", float("nan")),
                    dg.get("vif_u", float("nan")),
                    dg.get("vif_beta", float("nan")),
                )
            )
        lines.extend(f"  note: {n}" for n in self.notes)
        return "\n".join(lines)


def gains_from_fit(a1: float, a2: float, omega_n: float, zeta: float) -> tuple[float, float]:
    """PD gains placing the closed loop at ``s^2 + 2 zeta omega_n s + omega_n^2`` (eq:gen61c).

    ``k_p = omega_n^2 / a2``, ``k_d = (2 zeta omega_n - a1) / a2``; the closed loop of
    ``a2 / (s (s + a1))`` under ``u = k_p (x_c - x) - k_d x_dot`` is
    ``s^2 + (a1 + a2 k_d) s + a2 k_p``. Works for the yaw (RATC) and the roll loop alike.
    This is :func:`wingslevel.ratc_gains` (one implementation, one set of ranges).

    Parameters
    ----------
    a1, a2 : float
        Plant coefficients (finite, ``a2 != 0``).
    omega_n : float
        Design natural frequency (rad/s, > 0).
    zeta : float
        Design damping ratio, in (0, 10].

    Returns
    -------
    k_p, k_d : float
        Proportional and derivative gains.

    Raises
    ------
    ParameterError
        For non-finite inputs, ``a2 == 0``, ``omega_n <= 0`` or ``zeta`` outside (0, 10],
        naming the argument (``a_psi1`` / ``a_psi2`` are the core's names of ``a1`` / ``a2``).
    """
    try:
        k_p, k_d = _core_ratc_gains(a1, a2, omega_n, zeta)
    except WingslevelError:
        raise
    except (TypeError, ValueError) as exc:
        raise ParameterError(str(exc)) from exc
    return float(k_p), float(k_d)


ratc_gains = _core_ratc_gains
"""The core :func:`wingslevel.ratc_gains` (the same object; :func:`gains_from_fit` wraps it)."""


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


_TERMS = {
    # name, symbol of the regressor in the model string
    "yaw": (("c_beta", "beta"), ("c_p", "p"), ("c_da", "delta_a")),
    "roll": (("c_beta", "beta"), ("c_r", "r"), ("c_dr", "delta_r")),
}

BetaMode = Literal["auto"] | bool


def _model_string(axis: Axis, terms: tuple[str, ...]) -> str:
    sym = "psi" if axis == "yaw" else "phi"
    u = "delta_r" if axis == "yaw" else "delta_a"
    sym_of = dict(_TERMS[axis])
    extra = "".join(f" + {k} {sym_of[k]}" for k in terms)
    return f"{sym}_ddot = -a1 {sym}_dot + a2 {u}{extra} + d"


def _identifiability(
    *,
    uu: np.ndarray,
    x: np.ndarray,
    X: np.ndarray,
    n: int,
    lam_v: float,
    hac_lags: int,
    diag_b: dict[str, float],
    fs: float,
    bw: float,
    gs: np.ndarray | None,
    ug: np.ndarray,
    og: np.ndarray | None,
    names: tuple[str, str],
    fitted: tuple[tuple[float, float], tuple[float, float]],
) -> tuple[dict[str, float], list[str]]:
    """The diagnostics of one axis fit and the reasons (if any) it does not identify:
    sample rate, ground, excitation of input and rate, collinearity with the other surface,
    and the width of the a1 / a2 intervals. ``fitted`` is ``((a1, half), (a2, half))``."""
    nan = float("nan")
    u_name, o_name = names
    (a1, h1), (a2, h2) = fitted
    reasons: list[str] = []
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
        **diag_b,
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
    for name, val, h in (("a1", a1, h1), ("a2", a2, h2)):
        if not (math.isfinite(h) and abs(h) <= REL_CI_MAX * abs(val)):
            reasons.append(f"{name} poorly determined: {val:+.4g} +- {h:.3g} (95 %)")
    return diag, reasons


@dataclass(frozen=True)
class _Series:
    """The per-sample inputs of one axis fit (time, rate, input and the optional signals)."""

    t: NDArray[np.float64]
    rate: np.ndarray
    u: np.ndarray
    other: np.ndarray | None
    beta: np.ndarray | None
    other_rate: np.ndarray | None

    def take(self, idx: np.ndarray) -> _Series:
        """The same series at the samples ``idx`` (a boolean mask or an index array)."""
        return _Series(
            t=self.t[idx],
            rate=self.rate[idx],
            u=self.u[idx],
            other=None if self.other is None else self.other[idx],
            beta=None if self.beta is None else self.beta[idx],
            other_rate=None if self.other_rate is None else self.other_rate[idx],
        )


class _SideslipChoice(NamedTuple):
    """Whether the fit may use the sideslip (``beta``, else None) and the cross terms."""

    beta: np.ndarray | None
    cross: bool


@dataclass(frozen=True)
class _Filtered:
    """The samples on a uniform grid and the state-variable-filtered base regression.

    ``y`` is the filtered derivative of the rate, ``X`` the columns ``-F x``, ``F u`` and
    ``F 1``, both past the filter transient (``keep`` on the grid ``tg``).
    """

    tg: np.ndarray
    keep: np.ndarray
    ug: np.ndarray
    og: np.ndarray | None
    fs_data: float
    fs: float
    lam_v: float
    y: np.ndarray
    X: np.ndarray
    n: int


class _Augmentation(NamedTuple):
    """The filtered optional regressors by term name and their sideslip diagnostics."""

    columns: dict[str, np.ndarray]
    diag: dict[str, float]


class _Model(NamedTuple):
    """The chosen model: its optional terms (in column order) and its regressor matrix."""

    terms: tuple[str, ...]
    X: np.ndarray


@dataclass(frozen=True)
class _Regression:
    """The least-squares numbers of the final regression and its quality measures."""

    a1: float
    a2: float
    d: float
    half: np.ndarray
    term_vals: dict[str, float]
    term_half: dict[str, float]
    r2: float
    lb_p: float
    bw: float


def _choose_sideslip(
    ts: np.ndarray,
    bet: np.ndarray | None,
    oth: np.ndarray | None,
    orate: np.ndarray | None,
    *,
    axis: Axis,
    use_beta: BetaMode,
    cross: BetaMode,
    notes: list[str],
    forced: list[str],
) -> _SideslipChoice:
    """Decide whether the sideslip and the cross terms can enter the fit.

    The sideslip is dropped when ``use_beta`` is False, when the data have none, or when
    it covers less than 90 % of the samples; the cross terms need the sideslip, the other
    rate and the other surface. Why a requested term is dropped is appended to ``forced``
    (reasons that refuse the fit) or, under ``"auto"``, to ``notes``.
    """
    if use_beta is True and (bet is None or not np.isfinite(bet).any()):
        forced.append("sideslip term requested but the data have no sideslip (AOA_SSA / AOA)")
    if bet is not None and use_beta is not False and not forced:
        ok = np.isfinite(bet) & np.isfinite(ts)
        share = float(ok.mean()) if ok.size else 0.0
        if share < 0.9:
            msg = f"sideslip covers only {100 * share:.0f} % of the samples (need 90 %)"
            (forced if use_beta is True else notes).append(msg + "; sideslip term not fitted")
            bet = None
    if bet is None or use_beta is False:
        bet = None
    want_cross = bet is not None and cross is not False
    if want_cross and (orate is None or oth is None):
        if cross is True:
            forced.append(
                f"cross terms requested but the data lack the {'p' if axis == 'yaw' else 'r'} "
                "rate or the other surface"
            )
        want_cross = False
    return _SideslipChoice(bet, want_cross)


def _usable_samples(s: _Series, want_cross: bool) -> _Series:
    """The samples where every signal the fit uses is finite.

    The other rate is kept only with the cross terms (``want_cross``), and then also has to
    be finite; the sideslip and the other surface, when given, always do.
    """
    good = np.isfinite(s.t) & np.isfinite(s.rate) & np.isfinite(s.u)
    if s.other is not None:
        good &= np.isfinite(s.other)
    if s.beta is not None:
        good &= np.isfinite(s.beta)
    if want_cross and s.other_rate is not None:
        good &= np.isfinite(s.other_rate)
    if not want_cross:
        s = replace(s, other_rate=None)
    return s.take(good)


def _filtered_regressors(s: _Series, fs_hz: float | None, lam: float | None) -> _Filtered:
    """Resample the sorted samples on a uniform grid and filter the base regression.

    The grid step is the median time step (the data rate ``fs_data``); ``fs`` is ``fs_hz``
    when given, else the data rate; the filter bandwidth ``lam_v`` is ``lam`` when given,
    else ``2 pi fs_data / 8``. Samples within ``6 / lam_v`` of the start are dropped.
    """
    nan = float("nan")
    ts, x, uu, oth = s.t, s.rate, s.u, s.other
    dt = np.diff(ts)
    dt_med = float(np.median(dt[dt > 0])) if np.any(dt > 0) else nan
    fs_data = 1.0 / dt_med if dt_med > 0 else nan
    fs = float(fs_hz) if fs_hz is not None else fs_data
    # uniform grid at the data rate
    tg = ts[0] + dt_med * np.arange(math.floor((ts[-1] - ts[0]) / dt_med) + 1)
    xg = np.interp(tg, ts, x)
    ug = np.interp(tg, ts, uu)
    og = None if oth is None else np.interp(tg, ts, oth)
    lam_v = float(lam) if lam is not None else 2.0 * math.pi * fs_data / 8.0
    fx, sfx = _svf(tg, xg, lam_v)
    fu, _ = _svf(tg, ug, lam_v)
    f1, _ = _svf(tg, np.ones_like(tg), lam_v)
    keep = tg - tg[0] >= 6.0 / lam_v
    y = sfx[keep]
    X = np.column_stack([-fx[keep], fu[keep], f1[keep]])
    return _Filtered(
        tg=tg,
        keep=keep,
        ug=ug,
        og=og,
        fs_data=fs_data,
        fs=fs,
        lam_v=lam_v,
        y=y,
        X=X,
        n=int(y.size),
    )


def _sideslip_regressors(s: _Series, f: _Filtered, axis: Axis, want_cross: bool) -> _Augmentation:
    """The optional regressors, filtered like the base ones (none without sideslip).

    ``c_beta`` is the filtered sideslip, with its filtered SNR (against its white-noise
    floor filtered alike), standard deviation and noise floor in the diagnostics; with the
    cross terms, the filtered other rate and other surface follow it.
    """
    names = [k for k, _ in _TERMS[axis]]
    extra: dict[str, np.ndarray] = {}
    diag_b: dict[str, float] = {}
    bet, orate, og = s.beta, s.other_rate, f.og
    tg, ts, keep, lam_v = f.tg, s.t, f.keep, f.lam_v
    if bet is not None:
        fb = _svf(tg, np.interp(tg, ts, bet), lam_v)[0][keep]
        nb = _noise_floor(bet)
        # white noise of variance nb^2 at fs_data leaves variance nb^2 lam / (4 fs) after F
        nb_f = nb * math.sqrt(lam_v / (4.0 * f.fs_data))
        snr_b = float(np.std(fb) / nb_f) if nb_f > 0 else (math.inf if np.std(fb) > 0 else 0.0)
        diag_b.update(snr_beta=snr_b, std_beta=float(np.std(bet)), noise_beta=nb)
        extra["c_beta"] = fb
        if want_cross and orate is not None and og is not None:
            extra[names[1]] = _svf(tg, np.interp(tg, ts, orate), lam_v)[0][keep]
            extra[names[2]] = _svf(tg, og, lam_v)[0][keep]
    return _Augmentation(extra, diag_b)


def _regress(
    xm: np.ndarray, y: np.ndarray, hac_lags: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least squares of ``y`` on ``xm``: coefficients, residuals and 95 % HAC half-widths."""
    th, *_ = np.linalg.lstsq(xm, y, rcond=None)
    e = y - xm @ th
    return th, e, 1.96 * np.sqrt(np.maximum(np.diag(_hac_cov(xm, e, hac_lags)), 0.0))


def _augmented_problems(
    Xa: np.ndarray,
    extra: Mapping[str, np.ndarray],
    diag_b: dict[str, float],
    y: np.ndarray,
    hac_lags: int,
) -> list[str]:
    """Why the sideslip-augmented regression ``Xa`` does not identify (empty when it does).

    Fits it, adds the VIF of every non-constant regressor to ``diag_b`` (``vif_rate``,
    ``vif_u``, ``vif_beta``, ...) and checks that the sideslip is excited, the regressors
    are not collinear and ``c_beta`` is determined within +-50 %.
    """
    th_a, _, half_a = _regress(Xa, y, hac_lags)
    vifs = _vif([Xa[:, j] for j in range(Xa.shape[1] - 1)])
    vif_names = ["rate", "u", *("beta" if k == "c_beta" else k[2:] for k in extra)]
    diag_b.update({f"vif_{nm}": v for nm, v in zip(vif_names, vifs, strict=True)})
    problems = []
    if not diag_b["snr_beta"] >= SNR_MIN:
        problems.append(
            f"sideslip not excited: filtered SNR {diag_b['snr_beta']:.1f} < {SNR_MIN:g} "
            f"(std {math.degrees(diag_b['std_beta']):.3g} deg, noise "
            f"{math.degrees(diag_b['noise_beta']):.3g} deg)"
        )
    worst = max(range(len(vifs)), key=lambda j: vifs[j])
    if vifs[worst] > VIF_MAX:
        problems.append(
            f"augmented regressors collinear: VIF {vif_names[worst]} {vifs[worst]:.1f} "
            f"> {VIF_MAX:g}"
        )
    cb, hb = float(th_a[2]), float(half_a[2])
    if not (math.isfinite(hb) and hb <= REL_CI_MAX * abs(cb)):
        problems.append(f"c_beta poorly determined: {cb:+.4g} +- {hb:.3g} (95 %)")
    return problems


def _choose_model(
    f: _Filtered,
    aug: _Augmentation,
    hac_lags: int,
    use_beta: BetaMode,
    notes: list[str],
    forced: list[str],
) -> _Model:
    """The base model eq:gen51, or the sideslip-augmented one when it identifies.

    Under ``use_beta="auto"`` an augmented model with problems falls back to the base model
    with a note; otherwise (``use_beta=True``) it is kept and its problems are appended to
    ``forced``, so they refuse the fit.
    """
    terms: tuple[str, ...] = ()
    X = f.X
    extra = aug.columns
    if extra:
        Xa = np.column_stack([X[:, :2], *extra.values(), X[:, 2]])
        problems = _augmented_problems(Xa, extra, aug.diag, f.y, hac_lags)
        if problems and use_beta == "auto":
            notes.append(
                "sideslip logged but not used (" + "; ".join(problems) + "); fitted eq:gen51"
            )
        else:
            forced.extend(problems)
            terms = tuple(extra)
            X = Xa
    return _Model(terms, X)


def _final_regression(model: _Model, f: _Filtered, hac_lags: int) -> _Regression:
    """Fit the chosen model: coefficients, HAC half-widths, R^2, Ljung-Box p and bandwidth.

    The whiteness test runs on the residuals decimated to the filter's correlation time
    (every ``ceil(3 fs_data / lam)``-th sample).
    """
    nan = float("nan")
    y, terms = f.y, model.terms
    theta, res, half = _regress(model.X, y, hac_lags)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res**2)) / ss_tot if ss_tot > 0 else nan
    dec = max(1, math.ceil(3.0 * f.fs_data / f.lam_v))
    rd = res[::dec]
    lb_p = _ljung_box(rd, max(1, min(20, rd.size // 5)))
    a1, a2, d = float(theta[0]), float(theta[1]), float(theta[-1])
    term_vals = {k: float(theta[2 + j]) for j, k in enumerate(terms)}
    term_half = {k: float(half[2 + j]) for j, k in enumerate(terms)}
    bw = abs(a1) / (2.0 * math.pi)
    return _Regression(
        a1=a1,
        a2=a2,
        d=d,
        half=half,
        term_vals=term_vals,
        term_half=term_half,
        r2=r2,
        lb_p=lb_p,
        bw=bw,
    )


def _fit_result(
    axis: Axis,
    reg: _Regression,
    terms: tuple[str, ...],
    *,
    reasons: list[str],
    notes: list[str],
    diag: dict[str, float],
    fs: float,
    n: int,
) -> FitResult:
    """The :class:`FitResult` of a fit; coefficients and intervals are NaN if ``reasons``."""
    nan = float("nan")
    ident = not reasons
    keys = ("a1", "a2", *terms, "d")
    vals = (reg.a1, reg.a2, *reg.term_vals.values(), reg.d)
    halves = (reg.half[0], reg.half[1], *reg.term_half.values(), reg.half[-1])
    ci = {
        k: ((v - h, v + h) if ident else (nan, nan))
        for k, v, h in zip(keys, vals, halves, strict=True)
    }
    return FitResult(
        axis=axis,
        a1=reg.a1 if ident else nan,
        a2=reg.a2 if ident else nan,
        d=reg.d if ident else nan,
        ci=ci,
        r2=reg.r2,
        ljung_box_p=reg.lb_p,
        white=bool(reg.lb_p > 0.01),
        fs_hz=fs,
        bandwidth_hz=reg.bw,
        n=n,
        identifiable=ident,
        reasons=reasons,
        raw=dict(zip(keys, vals, strict=True)),
        diagnostics=diag,
        model=_model_string(axis, terms),
        terms={k: (v if ident else nan) for k, v in reg.term_vals.items()},
        notes=notes,
    )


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
    beta: ArrayLike | None = None,
    other_rate: ArrayLike | None = None,
    use_beta: BetaMode = "auto",
    cross: BetaMode = "auto",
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
        The other surface (aileron for yaw, rudder for roll), for the collinearity check
        (and a regressor of the augmented model).
    groundspeed : array_like, optional
        Groundspeed (m/s), for the ground check.
    fs_hz : float, optional
        Effective sample rate when the inputs were logged slower than ``t`` suggests
        (default: from the median step of ``t``).
    lam : float, optional
        SVF bandwidth in rad/s (default ``2 pi fs / 8``).
    beta : array_like, optional
        Sideslip (rad) on ``t``; NaN where not logged.
    other_rate : array_like, optional
        The other body rate (``p`` for yaw, ``r`` for roll), rad/s, for the augmented model.
    use_beta : "auto" or bool
        Add ``c_beta beta`` (module notes): ``"auto"`` when ``beta`` is given and identifies
        (else the base model, with a note); ``True`` insists (a log without sideslip, or
        sideslip that does not identify, is refused); ``False`` never.
    cross : "auto" or bool
        With the sideslip term, also add the other rate and the other surface (the rest
        of ``d``); ``"auto"``: when they are given.

    Returns
    -------
    FitResult
        Coefficients, intervals, quality and identifiability.
    """
    if axis not in ("yaw", "roll"):
        raise ParameterError(f"axis must be 'yaw' or 'roll', got {axis!r}")
    if use_beta not in ("auto", True, False) or cross not in ("auto", True, False):
        raise ParameterError(
            f"use_beta and cross must be 'auto', True or False, got {use_beta!r}, {cross!r}"
        )
    ts: NDArray[np.float64] = np.asarray(t, dtype=float)
    x = np.asarray(rate, dtype=float)
    uu = np.asarray(u, dtype=float)
    oth = None if other is None else np.asarray(other, dtype=float)
    gs = None if groundspeed is None else np.asarray(groundspeed, dtype=float)
    bet = None if beta is None else np.asarray(beta, dtype=float)
    orate = None if other_rate is None else np.asarray(other_rate, dtype=float)
    notes: list[str] = []
    forced: list[str] = []  # reasons that refuse a fit with use_beta=True
    side = _choose_sideslip(
        ts, bet, oth, orate, axis=axis, use_beta=use_beta, cross=cross, notes=notes, forced=forced
    )
    s = _usable_samples(_Series(ts, x, uu, oth, side.beta, orate), side.cross)
    if s.t.size < MIN_SAMPLES:
        return _refused(axis, s.t.size, [f"only {s.t.size} usable samples (need {MIN_SAMPLES})"])
    s = s.take(np.argsort(s.t))
    f = _filtered_regressors(s, fs_hz, lam)
    if f.n < MIN_SAMPLES:
        return _refused(axis, f.n, [f"record too short: {f.n} samples after the filter transient"])
    hac_lags = max(1, math.ceil(4.0 * f.fs_data / f.lam_v))
    aug = _sideslip_regressors(s, f, axis, side.cross)
    model = _choose_model(f, aug, hac_lags, use_beta, notes, forced)
    reg = _final_regression(model, f, hac_lags)
    diag, checks = _identifiability(
        uu=s.u,
        x=s.rate,
        X=model.X,
        n=f.n,
        lam_v=f.lam_v,
        hac_lags=hac_lags,
        diag_b=aug.diag,
        fs=f.fs,
        bw=reg.bw,
        gs=gs,
        ug=f.ug,
        og=f.og,
        names=("rudder", "aileron") if axis == "yaw" else ("aileron", "rudder"),
        fitted=((reg.a1, reg.half[0]), (reg.a2, reg.half[1])),
    )
    return _fit_result(
        axis, reg, model.terms, reasons=[*checks, *forced], notes=notes, diag=diag, fs=f.fs, n=f.n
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
_OTHER_RATE = {"yaw": "p", "roll": "r"}
_BETA_DEFAULT: dict[str, BetaMode] = {"yaw": "auto", "roll": False}


def _fit_frame(
    data: pd.DataFrame | FlightLog,
    axis: Axis,
    beta: BetaMode | None = None,
    cross: BetaMode = "auto",
    **kw: object,
) -> FitResult:
    mode = _BETA_DEFAULT[axis] if beta is None else beta
    if not isinstance(data, pd.DataFrame):
        return fit_log(data, axis, beta=mode, cross=cross, **kw)  # type: ignore[arg-type]
    rate_col, u_col, o_col = _COLS[axis]
    for c in (rate_col, u_col):
        if c not in data:
            raise ParameterError(
                f"fit_{axis}: data needs a {c!r} column (has {list(data.columns)})"
            )
    t = data["t_s"].to_numpy() if "t_s" in data else data.index.to_numpy(dtype=float)
    r_col = _OTHER_RATE[axis]
    return fit_axis(
        t,
        data[rate_col].to_numpy(),
        data[u_col].to_numpy(),
        axis=axis,
        other=data[o_col].to_numpy() if o_col in data else None,
        groundspeed=data["groundspeed"].to_numpy() if "groundspeed" in data else None,
        beta=data["beta"].to_numpy() if "beta" in data else None,
        other_rate=data[r_col].to_numpy() if r_col in data else None,
        use_beta=mode,
        cross=cross,
        **kw,  # type: ignore[arg-type]
    )


def fit_yaw(
    data: pd.DataFrame | FlightLog,
    *,
    beta: BetaMode = "auto",
    cross: BetaMode = "auto",
    **kw: object,
) -> FitResult:
    """Fit ``psi_ddot = -a_psi1 psi_dot + a_psi2 delta_r [+ c_beta beta + c_p p + c_da delta_a] + d``.

    Parameters
    ----------
    data : DataFrame or FlightLog
        A frame indexed by time (or with ``t_s``) with ``psi_dot`` and ``rudder`` columns,
        optionally ``aileron``, ``groundspeed``, ``beta`` (sideslip, rad) and ``p`` (roll
        rate, rad/s); or a loaded log (see :func:`fit_log`).
    beta : "auto" or bool
        The sideslip term (module notes): ``"auto"`` (default) when the data carry
        sideslip that identifies it, ``True`` insists, ``False`` fits eq:gen51 as is.
    cross : "auto" or bool
        With the sideslip term, also the roll-rate and aileron terms (default when given).
    **kw
        Passed to :func:`fit_axis` (``fs_hz``, ``lam``) or :func:`fit_log`.

    Returns
    -------
    FitResult
        ``a1`` = a_psi1, ``a2`` = a_psi2; ``terms["c_beta"]`` etc. when augmented
        (:attr:`FitResult.model` says which model was fitted).
    """
    return _fit_frame(data, "yaw", beta, cross, **kw)


def fit_roll(
    data: pd.DataFrame | FlightLog,
    *,
    beta: BetaMode = False,
    cross: BetaMode = "auto",
    **kw: object,
) -> FitResult:
    """Fit ``phi_ddot = -a_phi1 phi_dot + a_phi2 delta_a + d`` (columns ``phi_dot``, ``aileron``).

    ``beta`` (default ``False``: the base model) adds ``c_beta beta`` (``C_p_beta``) and,
    with ``cross``, ``c_r r + c_dr delta_r`` (columns ``beta``, ``r``, ``rudder``). See
    :func:`fit_yaw` for the parameters.
    """
    return _fit_frame(data, "roll", beta, cross, **kw)


def log_fit_frame(log: FlightLog) -> tuple[pd.DataFrame, float]:
    """Rates, surfaces, sideslip and groundspeed of a log on the attitude time base.

    Returns
    -------
    frame : DataFrame
        ``phi_dot``, ``psi_dot``, ``p``, ``r`` (body rates), ``aileron``, ``rudder`` (when
        present), ``beta`` (sideslip, when logged; NaN outside its span), ``groundspeed``.
    fs_hz : float
        The lower of the attitude and servo sample rates.
    """
    att = log.attitude
    surf = log.surfaces
    t = att.index.to_numpy(dtype=float)
    ts = surf.index.to_numpy(dtype=float)
    frame = pd.DataFrame(
        {
            "phi_dot": att["phi_dot"].to_numpy(),
            "psi_dot": att["psi_dot"].to_numpy(),
            "p": att["rollspeed"].to_numpy(),
            "r": att["yawspeed"].to_numpy(),
        },
        index=att.index,
    )
    for c in ("aileron", "rudder"):
        if c in surf:
            frame[c] = np.interp(t, ts, surf[c].to_numpy(), left=np.nan, right=np.nan)
    if log.has("sideslip"):
        ss = log.sideslip
        frame["beta"] = np.interp(
            t, ss.index.to_numpy(dtype=float), ss["ssa"].to_numpy(), left=np.nan, right=np.nan
        )
    if log.has("groundspeed"):
        g = log.groundspeed
        frame["groundspeed"] = np.interp(
            t, g.index.to_numpy(dtype=float), g["groundspeed"].to_numpy()
        )
    fs = min(log.rate_hz("attitude"), log.rate_hz("surfaces"))
    return frame, fs


def _aircraft_constants(aircraft: object) -> tuple[float, float, float]:
    """``(rho, S, b)`` from an ``Aircraft``, its ``to_dict()`` or a preset name."""
    if isinstance(aircraft, str):
        aircraft = Aircraft.preset(aircraft)
    d = aircraft if isinstance(aircraft, Mapping) else aircraft.to_dict()  # type: ignore[attr-defined]
    try:
        return float(d["air"]["rho"]), float(d["geometry"]["s"]), float(d["geometry"]["b"])
    except (KeyError, TypeError) as exc:
        raise ParameterError(f"aircraft needs air.rho, geometry.s and geometry.b: {exc}") from exc


def _fixed_wing_phase(log: FlightLog, t: np.ndarray) -> np.ndarray:
    """Whether each time is in fixed-wing flight (the last ``vehicle_phase`` sample holds)."""
    ph = log.frame("vehicle_phase")
    tp = ph.index.to_numpy(dtype=float)
    k = np.searchsorted(tp, t, side="right") - 1
    fw = ph["fixed_wing"].to_numpy() > 0.5
    return (k >= 0) & fw[np.clip(k, 0, None)]


def fit_log(
    log: FlightLog,
    axis: Axis = "yaw",
    *,
    modes: tuple[str, ...] | None = None,
    lam: float | None = None,
    beta: BetaMode | None = None,
    cross: BetaMode = "auto",
    aircraft: object | None = None,
) -> FitResult:
    """Fit one axis from a loaded log.

    Parameters
    ----------
    log : FlightLog
        The log (needs attitude and servo outputs; sideslip from AOA_SSA / AOA is used
        when present, see ``beta``).
    axis : {"yaw", "roll"}
        Which model.
    modes : tuple of str, optional
        Keep only samples in these flight modes (default: all). A mode the log never
        enters raises :class:`ParameterError` listing the log's modes. A VTOL log
        (``vehicle == "vtol"``) keeps only its fixed-wing phases (``vehicle_phase``).
    lam : float, optional
        SVF bandwidth (rad/s).
    beta : "auto" or bool, optional
        The sideslip term (module notes); default ``"auto"`` for yaw, ``False`` for roll.
    cross : "auto" or bool
        With the sideslip term, also the other rate and surface.
    aircraft : Aircraft, mapping or str, optional
        With it (``air.rho``, ``geometry.s``, ``geometry.b``), an augmented fit also reports
        the implied ``C_r_beta`` (yaw) / ``C_p_beta`` (roll) in ``terms`` and ``ci``, at the
        log's median airspeed.

    Returns
    -------
    FitResult
        Not identifiable (with the reason) when the log lacks servo outputs or a rudder /
        aileron channel.
    """
    mode = _BETA_DEFAULT[axis] if beta is None else beta
    rate_col, u_col, o_col = _COLS[axis]
    ground: list[str] = []
    if log.has("groundspeed"):
        g = float(np.nanmedian(log.groundspeed["groundspeed"].to_numpy()))
        if not g >= GROUND_SPEED_MS:
            ground.append(f"on the ground: median groundspeed {g:.2f} m/s (< {GROUND_SPEED_MS:g})")
    if log.vehicle == "multicopter":
        return _refused(
            axis,
            0,
            [
                f"not a fixed-wing aircraft: the log is from a multicopter "
                f"({log.vehicle_source}); the eq:gen51 models need aileron and rudder",
                *ground,
            ],
        )
    missing = [n for n in ("attitude", "surfaces") if not log.has(n)]
    if missing:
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
        have = list(dict.fromkeys(str(m) for m in log.modes["mode"]))
        unknown = [m for m in modes if m not in have]
        if unknown:
            raise ParameterError(
                f"`modes` = {tuple(modes)!r}: the log has no {', '.join(map(repr, unknown))} "
                f"mode; its modes are {', '.join(have) if have else '(none logged)'}"
            )
        frame = frame[np.isin(log.mode_at(frame.index), list(modes))]
    if log.vehicle == "vtol" and log.has("vehicle_phase"):
        frame = frame[_fixed_wing_phase(log, frame.index.to_numpy(dtype=float))]
    t = frame.index.to_numpy(dtype=float)
    r_col = _OTHER_RATE[axis]
    res = fit_axis(
        t,
        frame[rate_col].to_numpy(),
        frame[u_col].to_numpy(),
        axis=axis,
        other=frame[o_col].to_numpy() if o_col in frame else None,
        groundspeed=frame["groundspeed"].to_numpy() if "groundspeed" in frame else None,
        fs_hz=fs,
        lam=lam,
        beta=frame["beta"].to_numpy() if "beta" in frame else None,
        other_rate=frame[r_col].to_numpy(),
        use_beta=mode,
        cross=cross,
    )
    if not res.identifiable and ground and not any("ground" in r for r in res.reasons):
        res.reasons.extend(ground)  # samples dropped as on the ground: say so
    if aircraft is not None and res.augmented and log.has("airspeed"):
        rho, s, b = _aircraft_constants(aircraft)
        va = float(np.nanmedian(log.airspeed["airspeed"].to_numpy()))
        name = "C_r_beta" if axis == "yaw" else "C_p_beta"
        v, ci = res.sideslip_derivative(rho=rho, va=va, s=s, b=b)
        res.terms[name] = v
        res.ci[name] = ci
        res.diagnostics["va_median"] = va
    return res
