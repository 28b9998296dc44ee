//! Aerodynamic forces and moments (Beard & McLain ch. 4): lift and drag with stall
//! blending, the lateral terms of the paper's eq:r1 and eq:r2, and the air data.

use crate::lane::{Lane, Vec3};
use crate::params::AircraftParams;
use crate::state::Inputs;
use nalgebra::Vector3;

/// Air-relative quantities at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirData {
    /// Airspeed, m/s.
    pub va: f64,
    /// Angle of attack, rad.
    pub alpha: f64,
    /// Sideslip, rad.
    pub beta: f64,
    /// Air-relative velocity in body axes (u_r, v_r, w_r), m/s.
    pub v_air: Vector3<f64>,
}

/// [`AirData`] of one aircraft or several in lock step (lanes `L`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirLanes<L> {
    /// Airspeed, m/s.
    pub va: L,
    /// Angle of attack, rad.
    pub alpha: L,
    /// Sideslip, rad.
    pub beta: L,
    /// Air-relative velocity in body axes (u_r, v_r, w_r), m/s.
    pub v_air: Vec3<L>,
}

impl<L: Lane> AirLanes<L> {
    /// The air data of lane `i` (`i < L::WIDTH`).
    #[inline]
    pub fn lane(&self, i: usize) -> AirData {
        AirData {
            va: self.va.lane(i),
            alpha: self.alpha.lane(i),
            beta: self.beta.lane(i),
            v_air: Vector3::new(
                self.v_air[0].lane(i),
                self.v_air[1].lane(i),
                self.v_air[2].lane(i),
            ),
        }
    }

    /// Air data from the air-relative body velocity: below [`VA_MIN`] alpha and beta are
    /// zero (a NaN airspeed is not).
    #[inline(always)]
    pub fn from_body_air_velocity(v_air: Vec3<L>) -> Self {
        let va = Self::airspeed(&v_air);
        let alpha = v_air[2].atan2(v_air[0]);
        let beta = Self::sideslip_sine(&v_air, va).asin();
        Self::from_angles(v_air, va, alpha, beta)
    }

    /// The airspeed `|v_air|` of [`AirLanes::from_body_air_velocity`].
    #[inline(always)]
    pub fn airspeed(v_air: &Vec3<L>) -> L {
        (v_air[0] * v_air[0] + v_air[1] * v_air[1] + v_air[2] * v_air[2]).sqrt()
    }

    /// The sine of the sideslip, `v_r / va` clamped to [-1, 1]: the arc sine's argument in
    /// [`AirLanes::from_body_air_velocity`].
    #[inline(always)]
    pub fn sideslip_sine(v_air: &Vec3<L>, va: L) -> L {
        (v_air[1] / va).clamp(-1.0, 1.0)
    }

    /// [`AirLanes::from_body_air_velocity`] once its kernels are evaluated: `alpha` =
    /// `atan2(w_r, u_r)`, `beta` = `asin` of [`AirLanes::sideslip_sine`] (both replaced by
    /// zero below [`VA_MIN`]), for callers that evaluate the kernels with others in lanes.
    #[inline(always)]
    pub fn from_angles(v_air: Vec3<L>, va: L, alpha: L, beta: L) -> Self {
        let slow = va.lt(L::splat(VA_MIN));
        let zero = L::splat(0.0);
        AirLanes {
            va,
            alpha: L::select(slow, zero, alpha),
            beta: L::select(slow, zero, beta),
            v_air,
        }
    }
}

impl From<AirLanes<f64>> for AirData {
    fn from(a: AirLanes<f64>) -> Self {
        AirData {
            va: a.va,
            alpha: a.alpha,
            beta: a.beta,
            v_air: Vector3::from(a.v_air),
        }
    }
}

impl From<&AirData> for AirLanes<f64> {
    fn from(a: &AirData) -> Self {
        AirLanes {
            va: a.va,
            alpha: a.alpha,
            beta: a.beta,
            v_air: [a.v_air.x, a.v_air.y, a.v_air.z],
        }
    }
}

/// Below this airspeed (m/s) alpha and beta are reported as zero; forces vanish smoothly.
pub const VA_MIN: f64 = 1e-6;

impl AirData {
    /// Air data from the air-relative body velocity.
    #[inline]
    pub fn from_body_air_velocity(v_air: Vector3<f64>) -> Self {
        AirLanes::from_body_air_velocity([v_air.x, v_air.y, v_air.z]).into()
    }
}

/// The stall blending function sigma(alpha) of docs/physics.md (0 attached, 1 flat plate).
#[inline]
pub fn stall_sigma(p: &AircraftParams, alpha: f64) -> f64 {
    stall_sigma_folded(
        p.stall.m,
        p.stall.alpha0,
        (2.0 * p.stall.m * p.stall.alpha0).exp(),
        alpha,
    )
}

/// [`stall_sigma`] with `exp_2ma0 = exp(2 M alpha0)`, a constant of the aircraft, given.
#[inline(always)]
fn stall_sigma_folded<L: Lane>(m: f64, a0: f64, exp_2ma0: f64, alpha: L) -> L {
    // e1 = exp(-M (alpha - alpha0)) = exp(2 M alpha0) / e2: one exponential instead of two.
    // For |alpha| <= pi and M alpha0 <= ~300 every term stays inside f64 range.
    let e2 = ((alpha + a0) * m).exp();
    // Numerator and denominator times e2: (e2 + K + e2^2) / ((e2 + K) (1 + e2)) with
    // K = exp(2 M alpha0), one division on the critical path instead of two.
    let sigma = (e2 + exp_2ma0 + e2 * e2) / ((e2 + exp_2ma0) * (e2 + 1.0));
    // Far beyond stall (or an extreme M alpha0): e2^2 could overflow.
    let far = !(e2.lt(L::splat(1e150)) & L::splat(exp_2ma0).lt(L::splat(1e150)));
    if L::any(far) {
        let e1 = L::splat(exp_2ma0) / e2;
        let plain = (e1 + 1.0 + e2) / ((e1 + 1.0) * (e2 + 1.0));
        L::select(far, plain, sigma)
    } else {
        sigma
    }
}

/// Lift coefficient C_L(alpha) with stall blending: the model's ([`AeroModel`]), with the
/// sine and cosine of `alpha` formed from it.
#[inline]
pub fn c_lift(p: &AircraftParams, alpha: f64) -> f64 {
    let (sa, ca) = Lane::sin_cos(alpha);
    lift_coefficient(p, stall_sigma(p, alpha), alpha, sa, ca)
}

/// Drag coefficient C_D(alpha) of the parabolic polar: the model's ([`AeroModel`]) for an
/// aspect ratio `ar`.
#[inline]
pub fn c_drag(p: &AircraftParams, ar: f64, alpha: f64) -> f64 {
    drag_coefficient(p, inv_pi_e_ar(p, ar), alpha)
}

/// `1 / (pi e AR)`, the induced-drag factor of the polar.
#[inline]
fn inv_pi_e_ar(p: &AircraftParams, ar: f64) -> f64 {
    1.0 / (std::f64::consts::PI * p.air.e * ar)
}

/// `C_L0 + C_L_alpha alpha`, the attached-flow lift line.
#[inline(always)]
fn linear_lift<L: Lane>(p: &AircraftParams, alpha: L) -> L {
    alpha * p.lift.c_l_alpha + p.lift.c_l_0
}

/// The stall-blended lift coefficient at `alpha` (its sine `sa` and cosine `ca`) with the
/// blend `sigma` ([`stall_sigma`]): the lift line when attached, a flat plate's
/// `2 sign(alpha) sin^2 cos` beyond stall.
#[inline(always)]
fn lift_coefficient<L: Lane>(p: &AircraftParams, sigma: L, alpha: L, sa: L, ca: L) -> L {
    (L::splat(1.0) - sigma) * linear_lift(p, alpha) + sigma * 2.0 * alpha.signum() * sa * sa * ca
}

/// The parabolic polar's drag coefficient at `alpha`, `inv_pi_e_ar` = [`inv_pi_e_ar`].
#[inline(always)]
fn drag_coefficient<L: Lane>(p: &AircraftParams, inv_pi_e_ar: f64, alpha: L) -> L {
    let lin = linear_lift(p, alpha);
    lin * lin * inv_pi_e_ar + p.drag.c_d_p
}

/// The aerodynamic model of one aircraft with its constant sub-products folded once, so
/// the RK4 stages do not recompute them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroModel {
    /// `rho S / 2`: `q_bar S = half_rho_s Va^2`.
    half_rho_s: f64,
    /// `rho S / 4`: `q_bar S / (2 Va) = quarter_rho_s Va`.
    quarter_rho_s: f64,
    /// `1 / (pi e AR)`.
    inv_pi_e_ar: f64,
    /// `exp(2 M alpha0)` of the stall blend.
    exp_2ma0: f64,
}

impl AeroModel {
    /// Fold the constants of `p` (aspect ratio `ar`).
    pub fn new(p: &AircraftParams, ar: f64) -> Self {
        let rho = p.air.rho;
        AeroModel {
            half_rho_s: 0.5 * rho * p.geometry.s,
            quarter_rho_s: 0.25 * rho * p.geometry.s,
            inv_pi_e_ar: inv_pi_e_ar(p, ar),
            exp_2ma0: (2.0 * p.stall.m * p.stall.alpha0).exp(),
        }
    }

    /// Aerodynamic force and moment in body axes (no thrust, no gravity).
    ///
    /// Rate terms are written as `q_bar S * (b / 2Va) * p = 0.25 rho Va S b p`, which stays
    /// finite as Va -> 0.
    #[inline]
    pub fn forces_moments(
        &self,
        p: &AircraftParams,
        air: &AirData,
        pqr: &Vector3<f64>,
        u: &Inputs,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (f, m) = self.forces_moments_lanes(
            p,
            &AirLanes::from(air),
            &[pqr.x, pqr.y, pqr.z],
            &[u.delta_e, u.delta_a, u.delta_r],
        );
        (Vector3::from(f), Vector3::from(m))
    }

    /// [`AeroModel::forces_moments`] of one aircraft or several in lock step: air data
    /// `air`, body rates `pqr`, surfaces `[delta_e, delta_a, delta_r]`.
    #[inline(always)]
    pub fn forces_moments_lanes<L: Lane>(
        &self,
        p: &AircraftParams,
        air: &AirLanes<L>,
        pqr: &Vec3<L>,
        surfaces: &Vec3<L>,
    ) -> (Vec3<L>, Vec3<L>) {
        let (b, c) = (p.geometry.b, p.geometry.c);
        let [de, da, dr] = *surfaces;
        let va = air.va;
        let qs = va * self.half_rho_s * va; // q_bar S
        let rs = va * self.quarter_rho_s; // q_bar S / (2 Va)
        let (alpha, beta) = (air.alpha, air.beta);
        let [pr, qr, rr] = *pqr;
        let v_air = &air.v_air;
        // sin and cos of alpha = atan2(w_r, u_r) straight from the velocity components.
        let uw = (v_air[0] * v_air[0] + v_air[2] * v_air[2]).sqrt();
        let inv_uw = L::splat(1.0) / uw;
        let (mut sa, mut ca) = (v_air[2] * inv_uw, v_air[0] * inv_uw);
        let degenerate = !(uw.gt(L::splat(0.0)) & va.ge(L::splat(VA_MIN)));
        if L::any(degenerate) {
            let (s, co) = alpha.sin_cos();
            sa = L::select(degenerate, s, sa);
            ca = L::select(degenerate, co, ca);
        }

        let sigma = stall_sigma_folded(p.stall.m, p.stall.alpha0, self.exp_2ma0, alpha);
        let c_l = lift_coefficient(p, sigma, alpha, sa, ca);
        let c_d = drag_coefficient(p, self.inv_pi_e_ar, alpha);

        let lift = qs * (c_l + de * p.lift.c_l_delta_e) + rs * c * p.lift.c_l_q * qr;
        let drag = qs * (c_d + de * p.drag.c_d_delta_e) + rs * c * p.drag.c_d_q * qr;
        let fx = -ca * drag + sa * lift;
        let fz = -sa * drag - ca * lift;

        let sf = &p.side_force;
        let fy = qs * (beta * sf.c_y_beta + sf.c_y_0 + da * sf.c_y_delta_a + dr * sf.c_y_delta_r)
            + rs * b * (pr * sf.c_y_p + rr * sf.c_y_r);
        let rl = &p.roll;
        let l = qs
            * b
            * (beta * rl.c_ell_beta + rl.c_ell_0 + da * rl.c_ell_delta_a + dr * rl.c_ell_delta_r)
            + rs * b * b * (pr * rl.c_ell_p + rr * rl.c_ell_r);
        let pm = &p.pitch;
        let mm = qs * c * (alpha * pm.c_m_alpha + pm.c_m_0 + de * pm.c_m_delta_e)
            + rs * c * c * pm.c_m_q * qr;
        let yw = &p.yaw;
        let n =
            qs * b * (beta * yw.c_n_beta + yw.c_n_0 + da * yw.c_n_delta_a + dr * yw.c_n_delta_r)
                + rs * b * b * (pr * yw.c_n_p + rr * yw.c_n_r);
        ([fx, fy, fz], [l, mm, n])
    }
}

/// Aerodynamic force and moment in body axes for a one-off evaluation
/// (`AeroModel::new(p, ar).forces_moments(..)`).
#[inline]
pub fn aero_forces_moments(
    p: &AircraftParams,
    ar: f64,
    air: &AirData,
    pqr: &Vector3<f64>,
    u: &Inputs,
) -> (Vector3<f64>, Vector3<f64>) {
    AeroModel::new(p, ar).forces_moments(p, air, pqr, u)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blend as docs/physics.md writes it, with two exponentials and two divisions.
    fn sigma_textbook(p: &AircraftParams, alpha: f64) -> f64 {
        let (m, a0) = (p.stall.m, p.stall.alpha0);
        let e1 = (-m * (alpha - a0)).exp();
        let e2 = (m * (alpha + a0)).exp();
        (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2))
    }

    #[test]
    fn stall_sigma_matches_the_textbook_form() {
        // M (|alpha| + alpha0) must stay below ~709 (exp overflow, both forms).
        let mut p = AircraftParams::aerosonde();
        for m in [p.stall.m, 5.0, 150.0] {
            p.stall.m = m;
            let mut worst = 0.0f64;
            for i in 0..=20_000 {
                let alpha = -std::f64::consts::PI + i as f64 * (std::f64::consts::TAU / 20_000.0);
                let (a, b) = (stall_sigma(&p, alpha), sigma_textbook(&p, alpha));
                assert!(
                    a.is_finite() && (0.0..=1.0).contains(&a),
                    "M {m}, alpha {alpha}: {a}"
                );
                worst = worst.max((a - b).abs() / b.max(f64::MIN_POSITIVE));
            }
            // exp(x) amplifies the rounding of its argument x ~ M alpha by |x|: the two forms
            // round their arguments differently, so the bound grows with M.
            let bound = 4e-16 * (1.0 + m * (std::f64::consts::PI + p.stall.alpha0));
            assert!(
                worst < bound,
                "M = {m}: worst relative difference {worst:e}"
            );
        }
    }
}
