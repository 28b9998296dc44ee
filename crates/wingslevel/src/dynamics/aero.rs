//! Aerodynamic forces and moments (Beard & McLain ch. 4): lift and drag with stall
//! blending, the lateral terms of the paper's eq:r1 and eq:r2, and the air data.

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
    let m = p.stall.m;
    let a0 = p.stall.alpha0;
    // Written with exp of bounded arguments: for |alpha| < pi/2 and M = 50 the exponents
    // stay below ~100, well inside f64 range.
    let e1 = (-m * (alpha - a0)).exp();
    let e2 = (m * (alpha + a0)).exp();
    (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2))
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

/// Aerodynamic force and moment in body axes (no thrust, no gravity).
///
/// `ar` is the aspect ratio, `pqr` the body rates. Rate terms are written as
/// `q_bar S * (b / 2Va) * p = 0.25 rho Va S b p`, which stays finite as Va -> 0.
#[inline]
pub fn aero_forces_moments(
    p: &AircraftParams,
    ar: f64,
    air: &AirData,
    pqr: &Vector3<f64>,
    u: &Inputs,
) -> (Vector3<f64>, Vector3<f64>) {
    let rho = p.air.rho;
    let s = p.geometry.s;
    let b = p.geometry.b;
    let c = p.geometry.c;
    let va = air.va;
    let qs = 0.5 * rho * va * va * s; // q_bar S
    let rs = 0.25 * rho * va * s; // q_bar S / (2 Va)
    let (alpha, beta) = (air.alpha, air.beta);
    let (pr, qr, rr) = (pqr.x, pqr.y, pqr.z);

    let lift =
        qs * (c_lift(p, alpha) + p.lift.c_l_delta_e * u.delta_e) + rs * c * p.lift.c_l_q * qr;
    let drag =
        qs * (c_drag(p, ar, alpha) + p.drag.c_d_delta_e * u.delta_e) + rs * c * p.drag.c_d_q * qr;
    let (sa, ca) = alpha.sin_cos();
    let fx = -ca * drag + sa * lift;
    let fz = -sa * drag - ca * lift;

    let sf = &p.side_force;
    let fy = qs
        * (sf.c_y_0 + sf.c_y_beta * beta + sf.c_y_delta_a * u.delta_a + sf.c_y_delta_r * u.delta_r)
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
        * (yw.c_n_0 + yw.c_n_beta * beta + yw.c_n_delta_a * u.delta_a + yw.c_n_delta_r * u.delta_r)
        + rs * b * b * (yw.c_n_p * pr + yw.c_n_r * rr);

    (Vector3::new(fx, fy, fz), Vector3::new(l, m, n))
}
