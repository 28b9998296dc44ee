//! Aerodynamic forces and moments (Beard & McLain ch. 4): lift and drag with stall
//! blending, the lateral terms of the paper's eq:r1 and eq:r2, and the air data.

use super::lanes::{F4, LANES, V3};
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

/// Below this airspeed (m/s) alpha and beta are reported as zero; forces vanish smoothly.
pub const VA_MIN: f64 = 1e-6;

impl AirData {
    /// Air data from the air-relative body velocity.
    #[inline]
    pub fn from_body_air_velocity(v_air: Vector3<f64>) -> Self {
        let va = v_air.norm();
        if va < VA_MIN {
            return AirData {
                va,
                alpha: 0.0,
                beta: 0.0,
                v_air,
            };
        }
        AirData {
            va,
            alpha: v_air.z.atan2(v_air.x),
            beta: (v_air.y / va).clamp(-1.0, 1.0).asin(),
            v_air,
        }
    }
}

/// The stall blending function sigma(alpha) of physics.md (0 attached, 1 flat plate).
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
#[inline]
fn stall_sigma_folded(m: f64, a0: f64, exp_2ma0: f64, alpha: f64) -> f64 {
    // e1 = exp(-M (alpha - alpha0)) = exp(2 M alpha0) / e2: one exponential instead of two.
    // For |alpha| <= pi and M alpha0 <= ~300 every term stays inside f64 range.
    let e2 = (m * (alpha + a0)).exp();
    if e2 < 1e150 && exp_2ma0 < 1e150 {
        // Numerator and denominator times e2: (e2 + K + e2^2) / ((e2 + K) (1 + e2)) with
        // K = exp(2 M alpha0), one division on the critical path instead of two.
        (e2 + exp_2ma0 + e2 * e2) / ((e2 + exp_2ma0) * (1.0 + e2))
    } else {
        // Far beyond stall (or an extreme M alpha0): e2^2 could overflow.
        let e1 = exp_2ma0 / e2;
        (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2))
    }
}

/// Lift coefficient C_L(alpha) with stall blending.
#[inline]
pub fn c_lift(p: &AircraftParams, alpha: f64) -> f64 {
    let s = stall_sigma(p, alpha);
    let lin = p.lift.c_l_0 + p.lift.c_l_alpha * alpha;
    let (sa, ca) = alpha.sin_cos();
    (1.0 - s) * lin + s * 2.0 * alpha.signum() * sa * sa * ca
}

/// Drag coefficient C_D(alpha) of the parabolic polar.
#[inline]
pub fn c_drag(p: &AircraftParams, ar: f64, alpha: f64) -> f64 {
    let lin = p.lift.c_l_0 + p.lift.c_l_alpha * alpha;
    p.drag.c_d_p + lin * lin / (std::f64::consts::PI * p.air.e * ar)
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
            inv_pi_e_ar: 1.0 / (std::f64::consts::PI * p.air.e * ar),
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
        let (b, c) = (p.geometry.b, p.geometry.c);
        let va = air.va;
        let qs = self.half_rho_s * va * va; // q_bar S
        let rs = self.quarter_rho_s * va; // q_bar S / (2 Va)
        let (alpha, beta) = (air.alpha, air.beta);
        let (pr, qr, rr) = (pqr.x, pqr.y, pqr.z);
        // sin and cos of alpha = atan2(w_r, u_r) straight from the velocity components.
        let uw = (air.v_air.x * air.v_air.x + air.v_air.z * air.v_air.z).sqrt();
        let (sa, ca) = if uw > 0.0 && va >= VA_MIN {
            let inv_uw = 1.0 / uw;
            (air.v_air.z * inv_uw, air.v_air.x * inv_uw)
        } else {
            alpha.sin_cos()
        };

        let sigma = stall_sigma_folded(p.stall.m, p.stall.alpha0, self.exp_2ma0, alpha);
        let lin = p.lift.c_l_0 + p.lift.c_l_alpha * alpha;
        let c_l = (1.0 - sigma) * lin + sigma * 2.0 * alpha.signum() * sa * sa * ca;
        let c_d = p.drag.c_d_p + lin * lin * self.inv_pi_e_ar;

        let lift = qs * (c_l + p.lift.c_l_delta_e * u.delta_e) + rs * c * p.lift.c_l_q * qr;
        let drag = qs * (c_d + p.drag.c_d_delta_e * u.delta_e) + rs * c * p.drag.c_d_q * qr;
        let fx = -ca * drag + sa * lift;
        let fz = -sa * drag - ca * lift;

        let sf = &p.side_force;
        let fy = qs
            * (sf.c_y_0
                + sf.c_y_beta * beta
                + sf.c_y_delta_a * u.delta_a
                + sf.c_y_delta_r * u.delta_r)
            + rs * b * (sf.c_y_p * pr + sf.c_y_r * rr);
        let rl = &p.roll;
        let l = qs
            * b
            * (rl.c_ell_0
                + rl.c_ell_beta * beta
                + rl.c_ell_delta_a * u.delta_a
                + rl.c_ell_delta_r * u.delta_r)
            + rs * b * b * (rl.c_ell_p * pr + rl.c_ell_r * rr);
        let pm = &p.pitch;
        let m = qs * c * (pm.c_m_0 + pm.c_m_alpha * alpha + pm.c_m_delta_e * u.delta_e)
            + rs * c * c * pm.c_m_q * qr;
        let yw = &p.yaw;
        let n = qs
            * b
            * (yw.c_n_0
                + yw.c_n_beta * beta
                + yw.c_n_delta_a * u.delta_a
                + yw.c_n_delta_r * u.delta_r)
            + rs * b * b * (yw.c_n_p * pr + yw.c_n_r * rr);
        (Vector3::new(fx, fy, fz), Vector3::new(l, m, n))
    }
}

impl AeroModel {
    /// [`AeroModel::forces_moments`] for four aircraft in lock step (air data `va`,
    /// `alpha`, `beta`, `v_air`, rates `pqr`, surfaces `de`, `da`, `dr`): the same
    /// expressions, lane by lane, so each lane is bit-identical to the scalar call.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn forces_moments4(
        &self,
        p: &AircraftParams,
        va: F4,
        alpha: F4,
        beta: F4,
        v_air: &V3,
        pqr: &V3,
        de: F4,
        da: F4,
        dr: F4,
    ) -> (V3, V3) {
        let (b, c) = (p.geometry.b, p.geometry.c);
        let qs = self.half_rho_s * va * va;
        let rs = self.quarter_rho_s * va;
        let (pr, qr, rr) = (pqr[0], pqr[1], pqr[2]);
        let uw = (v_air[0] * v_air[0] + v_air[2] * v_air[2]).sqrt();
        let inv_uw = 1.0 / uw;
        let (mut sa, mut ca) = (v_air[2] * inv_uw, v_air[0] * inv_uw);
        for i in 0..LANES {
            if !(uw.0[i] > 0.0 && va.0[i] >= VA_MIN) {
                (sa.0[i], ca.0[i]) = alpha.0[i].sin_cos();
            }
        }

        let (m, a0, k) = (p.stall.m, p.stall.alpha0, self.exp_2ma0);
        let e2 = (m * (alpha + a0)).map(f64::exp);
        let mut sigma = (e2 + k + e2 * e2) / ((e2 + k) * (1.0 + e2));
        for i in 0..LANES {
            if !(e2.0[i] < 1e150 && k < 1e150) {
                sigma.0[i] = stall_sigma_folded(m, a0, k, alpha.0[i]);
            }
        }
        let lin = p.lift.c_l_0 + p.lift.c_l_alpha * alpha;
        let c_l = (1.0 - sigma) * lin + sigma * 2.0 * alpha.map(f64::signum) * sa * sa * ca;
        let c_d = p.drag.c_d_p + lin * lin * self.inv_pi_e_ar;

        let lift = qs * (c_l + p.lift.c_l_delta_e * de) + rs * c * p.lift.c_l_q * qr;
        let drag = qs * (c_d + p.drag.c_d_delta_e * de) + rs * c * p.drag.c_d_q * qr;
        let fx = -ca * drag + sa * lift;
        let fz = -sa * drag - ca * lift;

        let sf = &p.side_force;
        let fy = qs * (sf.c_y_0 + sf.c_y_beta * beta + sf.c_y_delta_a * da + sf.c_y_delta_r * dr)
            + rs * b * (sf.c_y_p * pr + sf.c_y_r * rr);
        let rl = &p.roll;
        let l = qs
            * b
            * (rl.c_ell_0 + rl.c_ell_beta * beta + rl.c_ell_delta_a * da + rl.c_ell_delta_r * dr)
            + rs * b * b * (rl.c_ell_p * pr + rl.c_ell_r * rr);
        let pm = &p.pitch;
        let mm = qs * c * (pm.c_m_0 + pm.c_m_alpha * alpha + pm.c_m_delta_e * de)
            + rs * c * c * pm.c_m_q * qr;
        let yw = &p.yaw;
        let n =
            qs * b * (yw.c_n_0 + yw.c_n_beta * beta + yw.c_n_delta_a * da + yw.c_n_delta_r * dr)
                + rs * b * b * (yw.c_n_p * pr + yw.c_n_r * rr);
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

    /// The blend as physics.md writes it, with two exponentials and two divisions.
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
