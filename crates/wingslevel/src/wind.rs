//! Wind: a steady wind in NED plus Dryden turbulence in body axes.
//!
//! # Model
//! The wind fed to [`crate::Dynamics::step`] is `wind_ned = steady_ned + R_b^i * gust_body`
//! (Beard & McLain, *Small Unmanned Aircraft*, 2012, sec. 4.4). The gust components
//! (u_g, v_g, w_g) lie along the body x, y, z axes and are white noise shaped by the Dryden
//! transfer functions, with a = Va / L:
//!
//! ```text
//! H_u(s) = sigma_u sqrt(2 Va / (pi L_u)) / (s + Va/L_u)
//! H_v(s) = sigma_v sqrt(3 Va / (pi L_v)) (s + Va/(sqrt(3) L_v)) / (s + Va/L_v)^2
//! H_w(s) = sigma_w sqrt(3 Va / (pi L_w)) (s + Va/(sqrt(3) L_w)) / (s + Va/L_w)^2
//! ```
//!
//! The book's gains carry `1/sqrt(pi)` because its spectra are one-sided in omega (rad/s):
//! `Phi_u(omega) = sigma_u^2 (2 L_u / (pi Va)) / (1 + (L_u omega / Va)^2)`, and
//! `Phi_v(omega) = sigma_v^2 (L_v / (pi Va)) (1 + 3 (L_v omega / Va)^2) / (1 + (L_v omega / Va)^2)^2`,
//! each with `integral_0^inf Phi d omega = sigma^2`. Here the shaping filters are driven
//! by noise normalised so that the output standard deviation is exactly `sigma` and the
//! spectrum is exactly `Phi` above (see [`DrydenParams::psd`]); the autocorrelations are
//! `R_u(tau) = sigma_u^2 exp(-a tau)` and `R_v(tau) = sigma_v^2 (1 - a tau / 2) exp(-a tau)`
//! (see [`DrydenParams::autocorrelation`]).
//!
//! # Discretisation (exact for any step)
//! Each filter is written in a time-normalised state space whose stationary covariance
//! does not depend on Va (with `h = Va dt / L`):
//!
//! * u: `x' = -a x + sqrt(2a) n(t)`, `u_g = sigma_u x`; `x_{k+1} = e^{-h} x_k + sqrt(1 - e^{-2h}) N(0,1)`.
//! * v, w: `x1' = -a x1 + sqrt(2a) n(t)`, `x2' = -a x2 + a x1`,
//!   `v_g = sigma_v sqrt(3/2) (x1 - (1 - 1/sqrt(3)) x2)`, which has the transfer function
//!   `H_v` (times `sqrt(pi)`). The transition is `Phi = e^{-h} [[1, 0], [h, 1]]` and the
//!   discrete noise covariance is the exact integral
//!   `Q = 2 int_0^h e^{-2s} [[1, s], [s, s^2]] ds` (the exact integral
//!   `int_0^dt e^{A t} B B^T e^{A^T t} dt` of the continuous white noise; no Euler or
//!   Tustin approximation), sampled through its Cholesky factor.
//!
//! Since `P = Phi P Phi^T + Q` holds with the continuous stationary covariance
//! (`1` for u, `[[1, 1/2], [1/2, 1/2]]` for v and w), the output variance is `sigma^2` for
//! every `dt` and every airspeed, and the states start drawn from that stationary law (no
//! start-up transient). A change of airspeed changes only the correlation time. For
//! `Va <= 0` (or non-finite `Va` or `dt`) the gust is frozen at its last value (Taylor's
//! frozen field seen at zero airspeed): never NaN.
//!
//! # Randomness
//! Each axis owns a [`rand_pcg::Pcg64`] seeded with `seed_from_u64` of a seed derived from
//! the user's seed by a SplitMix64 mix of `(seed, axis)`. The same seed gives a
//! bit-identical sequence; every call to [`DrydenGusts::step`] consumes exactly one normal
//! draw for u and two for v and w, whatever `Va` and `dt`, so runs with the same seed share
//! their noise step by step (common random numbers) even if their airspeeds differ.

use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, check_positive};
use crate::lane::Lane;

mod lanes;

/// Turbulence intensity of the Dryden table (Beard & McLain, Table 4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GustIntensity {
    /// No turbulence (all sigmas zero).
    None,
    /// Light turbulence.
    Light,
    /// Moderate turbulence.
    Moderate,
}

impl GustIntensity {
    /// The names [`GustIntensity::from_name`] reads, in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["none", "light", "moderate"];

    /// From its name, one of [`GustIntensity::NAMES`] (an error naming `gusts`).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "none" => Ok(GustIntensity::None),
            "light" => Ok(GustIntensity::Light),
            "moderate" => Ok(GustIntensity::Moderate),
            other => Err(Error::argument(
                "gusts",
                format!("{other:?}"),
                "'none', 'light' or 'moderate'",
            )),
        }
    }
}

/// Altitude row of the Dryden table (Beard & McLain, Table 4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum AltitudeBand {
    /// The book's "low altitude" row, 50 m AGL.
    Low,
    /// The book's "medium altitude" row, 600 m AGL.
    Medium,
}

impl AltitudeBand {
    /// AGL (m) at which [`AltitudeBand::from_agl`] switches from the 50 m row to the 600 m row.
    pub const SWITCH_AGL_M: f64 = 300.0;

    /// Choose the table row from the height above ground: `agl_m < 300` gives
    /// [`AltitudeBand::Low`] (the 50 m row), `agl_m >= 300` gives [`AltitudeBand::Medium`]
    /// (the 600 m row). The book gives two rows only; no interpolation is made, so that the
    /// values used are always ones the book prints. Errors on negative or non-finite AGL.
    pub fn from_agl(agl_m: f64) -> Result<Self> {
        if !(agl_m.is_finite() && agl_m >= 0.0) {
            return Err(Error::argument("agl_m", agl_m, "a finite height >= 0 m"));
        }
        Ok(if agl_m < Self::SWITCH_AGL_M {
            AltitudeBand::Low
        } else {
            AltitudeBand::Medium
        })
    }

    /// The altitude (m AGL) of the book's row: 50 or 600.
    pub fn table_altitude_m(self) -> f64 {
        match self {
            AltitudeBand::Low => 50.0,
            AltitudeBand::Medium => 600.0,
        }
    }
}

/// Dryden gust parameters: turbulence scale lengths (m) and intensities (m/s) per body axis.
///
/// Beard & McLain, Table 4.1 (what [`DrydenParams::from_band`] returns):
///
/// | row                     | L_u = L_v (m) | L_w (m) | sigma_u = sigma_v (m/s) | sigma_w (m/s) |
/// |-------------------------|---------------|---------|-------------------------|---------------|
/// | 50 m, light             | 200           | 50      | 1.06                    | 0.7           |
/// | 50 m, moderate          | 200           | 50      | 2.12                    | 1.4           |
/// | 600 m, light            | 533           | 533     | 1.5                     | 1.5           |
/// | 600 m, moderate         | 533           | 533     | 3.0                     | 3.0           |
///
/// [`GustIntensity::None`] keeps the row's lengths with all sigmas zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrydenParams {
    /// Longitudinal scale length L_u (m), > 0.
    pub l_u: f64,
    /// Lateral scale length L_v (m), > 0.
    pub l_v: f64,
    /// Vertical scale length L_w (m), > 0.
    pub l_w: f64,
    /// Longitudinal intensity sigma_u (m/s), >= 0.
    pub sigma_u: f64,
    /// Lateral intensity sigma_v (m/s), >= 0.
    pub sigma_v: f64,
    /// Vertical intensity sigma_w (m/s), >= 0.
    pub sigma_w: f64,
}

impl DrydenParams {
    /// Custom values, validated (see [`DrydenParams::validate`]).
    pub fn new(
        l_u: f64,
        l_v: f64,
        l_w: f64,
        sigma_u: f64,
        sigma_v: f64,
        sigma_w: f64,
    ) -> Result<Self> {
        let p = DrydenParams {
            l_u,
            l_v,
            l_w,
            sigma_u,
            sigma_v,
            sigma_w,
        };
        p.validate()?;
        Ok(p)
    }

    /// The book's table row for an intensity and altitude band (table in the type's docs).
    pub fn from_band(intensity: GustIntensity, band: AltitudeBand) -> Self {
        let (l_uv, l_w, s_uv, s_w) = match (band, intensity) {
            (AltitudeBand::Low, GustIntensity::None) => (200.0, 50.0, 0.0, 0.0),
            (AltitudeBand::Low, GustIntensity::Light) => (200.0, 50.0, 1.06, 0.7),
            (AltitudeBand::Low, GustIntensity::Moderate) => (200.0, 50.0, 2.12, 1.4),
            (AltitudeBand::Medium, GustIntensity::None) => (533.0, 533.0, 0.0, 0.0),
            (AltitudeBand::Medium, GustIntensity::Light) => (533.0, 533.0, 1.5, 1.5),
            (AltitudeBand::Medium, GustIntensity::Moderate) => (533.0, 533.0, 3.0, 3.0),
        };
        DrydenParams {
            l_u: l_uv,
            l_v: l_uv,
            l_w,
            sigma_u: s_uv,
            sigma_v: s_uv,
            sigma_w: s_w,
        }
    }

    /// The table row for an intensity at a height above ground, the row chosen by
    /// [`AltitudeBand::from_agl`] (below 300 m AGL the 50 m row, else the 600 m row).
    pub fn from_agl(intensity: GustIntensity, agl_m: f64) -> Result<Self> {
        Ok(Self::from_band(intensity, AltitudeBand::from_agl(agl_m)?))
    }

    /// Check every length is finite and > 0 and every sigma finite and >= 0; the error
    /// names the field (`l_u`, ..., `sigma_w`).
    pub fn validate(&self) -> Result<()> {
        for (name, l) in [("l_u", self.l_u), ("l_v", self.l_v), ("l_w", self.l_w)] {
            check_positive(name, l)?;
        }
        for (name, s) in [
            ("sigma_u", self.sigma_u),
            ("sigma_v", self.sigma_v),
            ("sigma_w", self.sigma_w),
        ] {
            if !(s.is_finite() && s >= 0.0) {
                return Err(Error::argument(name, s, "a finite intensity >= 0 m/s"));
            }
        }
        Ok(())
    }

    /// Analytic one-sided Dryden PSD (m^2/s^2 per rad/s) of (u, v, w) at angular frequency
    /// `omega_rad_s >= 0` and airspeed `va > 0`, normalised so that
    /// `integral_0^inf Phi(omega) d omega = sigma^2` (the book's sec. 4.4 convention).
    pub fn psd(&self, va: f64, omega_rad_s: f64) -> Result<Vector3<f64>> {
        check_positive("va", va)?;
        if !(omega_rad_s.is_finite() && omega_rad_s >= 0.0) {
            return Err(Error::argument(
                "omega_rad_s",
                omega_rad_s,
                "a finite frequency >= 0 rad/s",
            ));
        }
        let long = |sigma: f64, l: f64| {
            let x = l * omega_rad_s / va;
            sigma * sigma * 2.0 * l / (std::f64::consts::PI * va) / (1.0 + x * x)
        };
        let lat = |sigma: f64, l: f64| {
            let x2 = (l * omega_rad_s / va).powi(2);
            sigma * sigma * l / (std::f64::consts::PI * va) * (1.0 + 3.0 * x2) / (1.0 + x2).powi(2)
        };
        Ok(Vector3::new(
            long(self.sigma_u, self.l_u),
            lat(self.sigma_v, self.l_v),
            lat(self.sigma_w, self.l_w),
        ))
    }

    /// Analytic autocorrelation (m^2/s^2) of (u, v, w) at time lag `tau_s` for a steady
    /// airspeed `va > 0`: `sigma_u^2 exp(-Va|tau|/L_u)` and
    /// `sigma^2 (1 - Va|tau|/(2L)) exp(-Va|tau|/L)` for v and w.
    pub fn autocorrelation(&self, va: f64, tau_s: f64) -> Result<Vector3<f64>> {
        check_positive("va", va)?;
        if !tau_s.is_finite() {
            return Err(Error::argument("tau_s", tau_s, "a finite lag in s"));
        }
        let t = tau_s.abs();
        let lat = |sigma: f64, l: f64| {
            let x = va * t / l;
            sigma * sigma * (1.0 - 0.5 * x) * (-x).exp()
        };
        Ok(Vector3::new(
            self.sigma_u * self.sigma_u * (-va * t / self.l_u).exp(),
            lat(self.sigma_v, self.l_v),
            lat(self.sigma_w, self.l_w),
        ))
    }
}

/// `1 - 1/sqrt(3)`: weight of the second state in the v and w output maps.
const LAT_C: f64 = 1.0 - 0.577_350_269_189_625_8;
/// `sqrt(3/2)`: gain of the v and w output maps.
const LAT_GAIN: f64 = 1.224_744_871_391_589;
/// Beyond this `h = Va dt / L` the filters forget their state completely (`e^{-h}` = 0
/// to double precision); also avoids `0 * inf` for absurd steps.
const H_FORGET: f64 = 50.0;

/// `e^{-h}` for `h >= 0`, and exactly 0 from [`H_FORGET`] on: the decay of every filter
/// (the crate's exp kernel, [`crate::math::exp`], within 1 ulp of libm).
#[inline]
fn decay(h: f64) -> f64 {
    if h >= H_FORGET {
        0.0
    } else {
        crate::math::exp(-h)
    }
}

/// Exact discretisation of the time-normalised first-order filter over `h = a dt >= 0`:
/// returns `(phi, q)` with `phi = e^{-h}`, `q = 1 - e^{-2h}`.
#[cfg(test)]
fn first_order(h: f64) -> (f64, f64) {
    first_order_e(h, decay(h))
}

/// [`first_order`] with `e = decay(h)` given.
#[inline]
fn first_order_e(h: f64, e: f64) -> (f64, f64) {
    if h >= H_FORGET {
        (0.0, 1.0)
    } else {
        (e, -(-2.0 * h).exp_m1())
    }
}

/// `1 / j` for `j` = 0..64 (entry 0 unused): the series of [`second_order_q`] multiplies
/// by these instead of dividing (a division costs several multiplications' time).
const INV: [f64; 64] = {
    let mut t = [0.0; 64];
    let mut j = 1;
    while j < 64 {
        t[j] = 1.0 / j as f64;
        j += 1;
    }
    t
};

/// Up to this `h` [`second_order_q`] sums [`SERIES_FIXED_TERMS`] terms without tests:
/// `(2h)^n / n!` is then below 3e-21 at the last term.
const SERIES_FIXED_H: f64 = 0.02;
/// Terms of the fixed-length series.
const SERIES_FIXED_TERMS: usize = 11;
/// Up to this `h` (the book's rows at airspeeds to ~30 m/s with dt = 0.01 s) the
/// fixed-length series needs only [`SERIES_SHORT_TERMS`] terms: `(2h)^n / n!` is below
/// 1.1e-20 at the first term left out, so the sum keeps its bits (unit test).
const SERIES_SHORT_H: f64 = 0.006;
/// Terms of the short fixed-length series.
const SERIES_SHORT_TERMS: usize = 8;

/// The first `N` terms of the series of [`second_order_q`], without tests, for one `h` or
/// several in lanes (the same operations lane by lane; see [`lanes`]).
#[inline(always)]
fn second_order_q_terms<L: Lane, const N: usize>(h: L) -> [L; 3] {
    let hk = [h, h * h, h * h * h];
    let mut q = [L::splat(0.0); 3];
    let mut p = L::splat(2.0);
    for n in 0..N {
        for k in 0..3 {
            q[k] = q[k] + p * hk[k] * INV[n + k + 1];
        }
        // `-2 h / (n + 1)`, as `-2.0 * h * INV[n + 1]` (IEEE products commute).
        p = p * (h * -2.0 * INV[n + 1]);
    }
    q
}

/// `2 int_0^h s^k e^{-2s} ds` for k = 0, 1, 2 (the discrete noise covariance entries of
/// the second-order filter), accurate for every `h >= 0`.
fn second_order_q(h: f64) -> [f64; 3] {
    if h >= H_FORGET {
        return [1.0, 0.5, 0.5];
    }
    if h < 0.5 {
        // Alternating series 2 sum_n (-2)^n h^(n+k+1) / (n! (n+k+1)); no cancellation for
        // small h, where the closed forms lose digits. The three k share
        // p_n = 2 (-2h)^n / n!: term (k, n) = p_n h^(k+1) / (n+k+1). Summed until every
        // new term is below 1e-18 of its sum.
        if h <= SERIES_FIXED_H {
            // The usual case (Va dt / L <= 0.02): a fixed number of terms, no tests and no
            // mispredicted loop exit. Terms past the adaptive stop are below 1e-18 of
            // their sum (less than half an ulp) and leave it unchanged, so this gives
            // the adaptive loop's bits (unit test).
            return if h <= SERIES_SHORT_H {
                second_order_q_terms::<f64, SERIES_SHORT_TERMS>(h)
            } else {
                second_order_q_terms::<f64, SERIES_FIXED_TERMS>(h)
            };
        }
        let hk = [h, h * h, h * h * h];
        let mut q = [0.0; 3];
        let mut p = 2.0;
        for n in 0..60 {
            let mut done = true;
            for k in 0..3 {
                let term = p * hk[k] * INV[n + k + 1];
                q[k] += term;
                done &= term.abs() <= 1e-18 * q[k].abs();
            }
            if done {
                break;
            }
            p *= -2.0 * h * INV[n + 1];
        }
        q
    } else {
        let e2 = (-2.0 * h).exp();
        [
            -(-2.0 * h).exp_m1(),
            0.5 * (1.0 - e2 * (1.0 + 2.0 * h)),
            0.5 * (1.0 - e2 * (1.0 + 2.0 * h + 2.0 * h * h)),
        ]
    }
}

/// Cholesky factor `(l11, l21, l22)` of the symmetric 2x2 matrix `[[q11, q12], [q12, q22]]`,
/// clamped at zero for round-off (one matrix, or several in lanes).
#[inline(always)]
fn cholesky2<L: Lane>(q: [L; 3]) -> (L, L, L) {
    let zero = L::splat(0.0);
    let l11 = q[0].max(zero).sqrt();
    let l21 = L::select(l11.gt(zero), q[1] / l11, zero);
    let l22 = (q[2] - l21 * l21).max(zero).sqrt();
    (l11, l21, l22)
}

/// SplitMix64 finaliser: derives the per-axis seeds from the user's seed.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of axis `axis` (0 = u, 1 = v, 2 = w) derived from the user's `seed`.
fn axis_seed(seed: u64, axis: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ axis.wrapping_mul(0xD1B5_4A32_D192_ED03).wrapping_add(axis))
}

/// Dryden gust generator: filter states and one RNG per body axis.
///
/// `Clone` copies the RNG state too, so a clone continues with the identical sequence.
#[derive(Debug, Clone)]
pub struct DrydenGusts {
    params: DrydenParams,
    seed: u64,
    /// u filter state (unit stationary variance).
    x_u: f64,
    /// v filter states (stationary covariance [[1, 1/2], [1/2, 1/2]]).
    x_v: [f64; 2],
    /// w filter states (as v).
    x_w: [f64; 2],
    rngs: [Pcg64; 3],
}

impl DrydenGusts {
    /// A generator with validated `params`, its states drawn from the stationary
    /// distribution using `seed`.
    pub fn new(params: DrydenParams, seed: u64) -> Result<Self> {
        params.validate()?;
        let mut g = DrydenGusts {
            params,
            seed,
            x_u: 0.0,
            x_v: [0.0; 2],
            x_w: [0.0; 2],
            rngs: [
                Pcg64::seed_from_u64(axis_seed(seed, 0)),
                Pcg64::seed_from_u64(axis_seed(seed, 1)),
                Pcg64::seed_from_u64(axis_seed(seed, 2)),
            ],
        };
        g.reset(seed);
        Ok(g)
    }

    /// Re-seed and redraw the states from the stationary distribution: after `reset(s)`
    /// the sequence is bit-identical to that of a fresh `DrydenGusts::new(params, s)`.
    pub fn reset(&mut self, seed: u64) {
        self.seed = seed;
        for (axis, rng) in self.rngs.iter_mut().enumerate() {
            *rng = Pcg64::seed_from_u64(axis_seed(seed, axis as u64));
        }
        let [ru, rv, rw] = &mut self.rngs;
        self.x_u = normal(ru);
        // Cholesky factor of [[1, 1/2], [1/2, 1/2]] is [[1, 0], [1/2, 1/2]].
        let stationary = |rng: &mut Pcg64| {
            let (n1, n2) = (normal(rng), normal(rng));
            [n1, 0.5 * (n1 + n2)]
        };
        self.x_v = stationary(rv);
        self.x_w = stationary(rw);
    }

    /// The parameters in use.
    pub fn params(&self) -> &DrydenParams {
        &self.params
    }

    /// The seed given to [`DrydenGusts::new`] or the last [`DrydenGusts::reset`].
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Replace the parameters (e.g. on an altitude band change), keeping the normalised
    /// filter states: the gust jumps by the ratio of the sigmas, and its correlation time
    /// changes from the next step on.
    pub fn set_params(&mut self, params: DrydenParams) -> Result<()> {
        params.validate()?;
        self.params = params;
        Ok(())
    }

    /// The current body-frame gust (u_g, v_g, w_g) in m/s, without stepping.
    pub fn gust_body(&self) -> Vector3<f64> {
        let p = &self.params;
        let [u, v, w] = gust_of(
            [p.sigma_u, p.sigma_v, p.sigma_w],
            self.x_u,
            self.x_v,
            self.x_w,
        );
        Vector3::new(u, v, w)
    }

    /// Advance the filters by `dt` (s) at airspeed `va` (m/s) and return the new body-frame
    /// gust (u_g, v_g, w_g) in m/s. Exact for any `dt`. With `va <= 0`, `dt <= 0` or either
    /// non-finite the gust is held (frozen); the random draws are consumed all the same.
    pub fn step(&mut self, va: f64, dt: f64) -> Vector3<f64> {
        let s = if va.is_finite() && va > 0.0 && dt.is_finite() && dt > 0.0 {
            va * dt
        } else {
            0.0
        };
        let [ru, rv, rw] = &mut self.rngs;
        let p = &self.params;
        let (hu, hv, hw) = (s / p.l_u, s / p.l_v, s / p.l_w);
        // The book's rows have L_u = L_v (low altitude) or all three equal (medium): equal
        // h give bitwise equal decays and covariances, worked out once.
        let ev = decay(hv);
        let eu = if hu.to_bits() == hv.to_bits() {
            ev
        } else {
            decay(hu)
        };
        let qv = second_order_q(hv);
        let lv = cholesky2(qv);
        let (ew, lw) = if hw.to_bits() == hv.to_bits() {
            (ev, lv)
        } else {
            (decay(hw), cholesky2(second_order_q(hw)))
        };
        // The u filter's noise variance 1 - e^{-2h} is the first entry of the second-order
        // covariance at the same h (2 int_0^h e^{-2s} ds), already summed when h_u = h_v.
        let qu = if hu.to_bits() == hv.to_bits() {
            Some(qv[0])
        } else {
            None
        };
        step_longitudinal_e(&mut self.x_u, hu, eu, qu, normal(ru));
        step_lateral_e(&mut self.x_v, hv, ev, lv, normal(rv), normal(rv));
        step_lateral_e(&mut self.x_w, hw, ew, lw, normal(rw), normal(rw));
        self.gust_body()
    }
}

/// One exact step of the time-normalised first-order (u) filter over `h = a dt`.
#[cfg(test)]
fn step_longitudinal(x: &mut f64, h: f64, n: f64) {
    step_longitudinal_e(x, h, decay(h), None, n);
}

/// [`step_longitudinal`] with `e = decay(h)` given, and the noise variance
/// `q = 1 - e^{-2h}` if known (`second_order_q(h)[0]`; `None`: from [`first_order_e`]).
#[inline]
fn step_longitudinal_e(x: &mut f64, h: f64, e: f64, q: Option<f64>, n: f64) {
    if h.is_nan() || h <= 0.0 {
        return;
    }
    let (phi, q) = match q {
        Some(q) if h < H_FORGET => (e, q),
        _ => first_order_e(h, e),
    };
    *x = longitudinal_update(*x, phi, q, n);
}

/// The first-order filter's new state from decay `phi`, noise variance `q` and draw `n`.
#[inline(always)]
fn longitudinal_update<L: Lane>(x: L, phi: L, q: L, n: L) -> L {
    phi * x + q.sqrt() * n
}

/// One exact step of the time-normalised second-order (v or w) filter over `h = a dt`.
#[cfg(test)]
fn step_lateral(x: &mut [f64; 2], h: f64, n1: f64, n2: f64) {
    step_lateral_e(x, h, decay(h), cholesky2(second_order_q(h)), n1, n2);
}

/// [`step_lateral`] with `e = decay(h)` and `l = cholesky2(second_order_q(h))` given.
#[inline]
fn step_lateral_e(x: &mut [f64; 2], h: f64, e: f64, l: (f64, f64, f64), n1: f64, n2: f64) {
    if h.is_nan() || h <= 0.0 {
        return;
    }
    let hh = if h >= H_FORGET { 0.0 } else { h };
    *x = lateral_update(*x, hh, e, l, n1, n2);
}

/// The second-order filter's new states: `Phi x + L n` with `Phi = e [[1, 0], [hh, 1]]`
/// (`hh = h`, or 0 once the filter forgets) and `l` the Cholesky factor of its noise.
#[inline(always)]
fn lateral_update<L: Lane>(x: [L; 2], hh: L, e: L, l: (L, L, L), n1: L, n2: L) -> [L; 2] {
    let (l11, l21, l22) = l;
    let x1 = e * x[0];
    let x2 = e * (hh * x[0] + x[1]);
    [x1 + l11 * n1, x2 + l21 * n1 + l22 * n2]
}

/// The body-frame gust of the filter states (`sigma`: u, v, w intensities).
#[inline(always)]
fn gust_of<L: Lane>(sigma: [L; 3], x_u: L, x_v: [L; 2], x_w: [L; 2]) -> [L; 3] {
    let lat = |x: [L; 2]| (x[0] - x[1] * LAT_C) * LAT_GAIN;
    [sigma[0] * x_u, sigma[1] * lat(x_v), sigma[2] * lat(x_w)]
}

/// One standard normal draw.
#[inline]
fn normal(rng: &mut Pcg64) -> f64 {
    StandardNormal.sample(rng)
}

/// Total wind: steady NED wind plus optional Dryden gusts in body axes.
#[derive(Debug, Clone, Default)]
pub struct WindModel {
    /// Steady wind velocity in NED (m/s): the air's velocity over the ground, so a wind
    /// blowing from west to east at 3 m/s is `(0, 3, 0)`.
    pub steady_ned: Vector3<f64>,
    /// Dryden gusts, or `None` for a steady wind only.
    pub gusts: Option<DrydenGusts>,
}

impl WindModel {
    /// No wind at all.
    pub fn calm() -> Self {
        Self::default()
    }

    /// A steady wind only; errors (`steady_ned`) if a component is not finite.
    pub fn steady(steady_ned: Vector3<f64>) -> Result<Self> {
        check_finite_ned(&steady_ned)?;
        Ok(WindModel {
            steady_ned,
            gusts: None,
        })
    }

    /// A steady wind plus Dryden gusts with custom (validated) parameters.
    pub fn with_gusts(steady_ned: Vector3<f64>, params: DrydenParams, seed: u64) -> Result<Self> {
        check_finite_ned(&steady_ned)?;
        Ok(WindModel {
            steady_ned,
            gusts: Some(DrydenGusts::new(params, seed)?),
        })
    }

    /// A steady wind plus the book's gusts for `intensity` at `agl_m` (row chosen by
    /// [`AltitudeBand::from_agl`]); [`GustIntensity::None`] gives `gusts: None`.
    pub fn from_table(
        steady_ned: Vector3<f64>,
        intensity: GustIntensity,
        agl_m: f64,
        seed: u64,
    ) -> Result<Self> {
        let params = DrydenParams::from_agl(intensity, agl_m)?;
        if intensity == GustIntensity::None {
            Self::steady(steady_ned)
        } else {
            Self::with_gusts(steady_ned, params, seed)
        }
    }

    /// Steady NED wind of `speed_mps` blowing FROM the compass direction `from_rad`
    /// (0 = from north, pi/2 = from east), level: `-speed (cos, sin, 0)`.
    pub fn ned_from_speed_direction(speed_mps: f64, from_rad: f64) -> Vector3<f64> {
        -speed_mps * Vector3::new(from_rad.cos(), from_rad.sin(), 0.0)
    }

    /// Advance the gusts by `dt` at airspeed `va` and return the TOTAL wind in NED,
    /// `steady_ned + r_body_to_ned * gust_body`, the `wind_ned` argument of
    /// [`crate::Dynamics::step`]. Without gusts this is exactly `steady_ned`.
    pub fn sample(&mut self, r_body_to_ned: &Matrix3<f64>, va: f64, dt: f64) -> Vector3<f64> {
        match &mut self.gusts {
            None => self.steady_ned,
            Some(g) => self.steady_ned + r_body_to_ned * g.step(va, dt),
        }
    }

    /// The current body-frame gust (zero without gusts).
    pub fn gust_body(&self) -> Vector3<f64> {
        self.gusts
            .as_ref()
            .map_or_else(Vector3::zeros, DrydenGusts::gust_body)
    }

    /// Re-seed the gusts for a reproducible re-run (no effect without gusts).
    pub fn reset(&mut self, seed: u64) {
        if let Some(g) = &mut self.gusts {
            g.reset(seed);
        }
    }
}

fn check_finite_ned(v: &Vector3<f64>) -> Result<()> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(Error::argument(
            "steady_ned",
            format!("[{}, {}, {}]", v[0], v[1], v[2]),
            "three finite components (m/s)",
        ))
    }
}

#[cfg(test)]
mod tests;
