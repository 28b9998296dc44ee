//! Per-aircraft constants of the force model, folded once in [`Dynamics::new`] so that the
//! RK4 stages do not recompute them.
//!
//! The formulas are those of [`super::aero`] and [`super::propulsion`] (which stay the
//! readable reference and are used by the linear models); only constant sub-products are
//! hoisted, divisions by constants become multiplications by reciprocals and `sin_cos(alpha)`
//! is evaluated once per stage. Results therefore agree with the reference to rounding
//! (a few ulp), not bit for bit; `tests::matches_reference_*` checks this.
//!
//! [`Dynamics::new`]: super::Dynamics::new

use super::aero::AirData;
use crate::params::{AircraftParams, Propulsion};
use crate::state::Inputs;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Constants of the propulsion models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PropCoeffs {
    /// Motor/propeller: `a W^2 + (b1 Va + b0) W + (c2 Va^2 - cv dt + c0) = 0`, then thrust
    /// `t2 W^2 + t1 Va W + t0 Va^2` and torque `a W^2 + q1 Va W + q0 Va^2`.
    Motor {
        a: f64,
        four_a: f64,
        inv_two_a: f64,
        b1: f64,
        b0: f64,
        c2: f64,
        cv: f64,
        c0: f64,
        t2: f64,
        t1: f64,
        t0: f64,
        q1: f64,
        q0: f64,
    },
    /// First-edition model: thrust `k ((km dt)^2 - Va^2)`, torque `k_tp (k_omega dt)^2`.
    Simple {
        k: f64,
        k_motor: f64,
        k_tp: f64,
        k_omega: f64,
    },
}

/// Folded constants of the aerodynamic and propulsive model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Coeffs {
    /// `rho S / 2`: `q_bar S = half_rho_s Va^2`.
    half_rho_s: f64,
    /// `rho S / 4`: `q_bar S / (2 Va) = quarter_rho_s Va`.
    quarter_rho_s: f64,
    /// `1 / (pi e AR)`.
    inv_pi_e_ar: f64,
    /// Weight `m g`, N.
    weight: f64,
    prop: PropCoeffs,
}

impl Coeffs {
    pub(crate) fn new(p: &AircraftParams, ar: f64) -> Self {
        let rho = p.air.rho;
        let prop = match p.propulsion {
            Propulsion::Motor {
                d_prop,
                c_t0,
                c_t1,
                c_t2,
                c_q0,
                c_q1,
                c_q2,
                kv: _,
                kq,
                r_motor,
                i0,
                v_max,
            } => {
                let d2 = d_prop * d_prop;
                let d3 = d2 * d_prop;
                let d4 = d3 * d_prop;
                let d5 = d4 * d_prop;
                let a = rho * d5 * c_q0 / (4.0 * PI * PI);
                PropCoeffs::Motor {
                    a,
                    four_a: 4.0 * a,
                    inv_two_a: 1.0 / (2.0 * a),
                    b1: rho * d4 * c_q1 / (2.0 * PI),
                    b0: kq * kq / r_motor,
                    c2: rho * d3 * c_q2,
                    cv: kq * v_max / r_motor,
                    c0: kq * i0,
                    t2: rho * d4 * c_t0 / (4.0 * PI * PI),
                    t1: rho * d3 * c_t1 / (2.0 * PI),
                    t0: rho * d2 * c_t2,
                    q1: rho * d4 * c_q1 / (2.0 * PI),
                    q0: rho * d3 * c_q2,
                }
            }
            Propulsion::Simple {
                s_prop,
                c_prop,
                k_motor,
                k_tp,
                k_omega,
            } => PropCoeffs::Simple {
                k: 0.5 * rho * s_prop * c_prop,
                k_motor,
                k_tp,
                k_omega,
            },
        };
        Coeffs {
            half_rho_s: 0.5 * rho * p.geometry.s,
            quarter_rho_s: 0.25 * rho * p.geometry.s,
            inv_pi_e_ar: 1.0 / (PI * p.air.e * ar),
            weight: p.mass.m * p.air.g,
            prop,
        }
    }

    /// Thrust (N) and propeller torque (N m): [`super::propulsion::thrust_torque`].
    #[inline]
    pub(crate) fn thrust_torque(&self, va: f64, delta_t: f64) -> (f64, f64) {
        match self.prop {
            PropCoeffs::Motor {
                a,
                four_a,
                inv_two_a,
                b1,
                b0,
                c2,
                cv,
                c0,
                t2,
                t1,
                t0,
                q1,
                q0,
            } => {
                let b = b1 * va + b0;
                let c = c2 * va * va - cv * delta_t + c0;
                let disc = (b * b - four_a * c).max(0.0);
                let omega = (-b + disc.sqrt()) * inv_two_a;
                let thrust = t2 * omega * omega + t1 * va * omega + t0 * va * va;
                let torque = a * omega * omega + q1 * va * omega + q0 * va * va;
                (thrust, torque)
            }
            PropCoeffs::Simple {
                k,
                k_motor,
                k_tp,
                k_omega,
            } => {
                let vm = k_motor * delta_t;
                let w = k_omega * delta_t;
                (k * (vm * vm - va * va), k_tp * w * w)
            }
        }
    }

    /// Aerodynamic force and moment in body axes:
    /// [`super::aero::aero_forces_moments`].
    #[inline]
    pub(crate) fn aero(
        &self,
        p: &AircraftParams,
        air: &AirData,
        pqr: &Vector3<f64>,
        u: &Inputs,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (b, c) = (p.geometry.b, p.geometry.c);
        let va = air.va;
        let qs = self.half_rho_s * va * va;
        let rs = self.quarter_rho_s * va;
        let (alpha, beta) = (air.alpha, air.beta);
        let (pr, qr, rr) = (pqr.x, pqr.y, pqr.z);
        let (sa, ca) = alpha.sin_cos();

        let sigma = super::aero::stall_sigma(p, alpha);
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

    /// Weight `m g`, N.
    #[inline]
    pub(crate) fn weight(&self) -> f64 {
        self.weight
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{aero, gravity, propulsion};
    use crate::state::{self, State};
    use crate::{Dynamics, ForcesMoments};

    /// The unfolded reference: the public per-term functions.
    fn reference(d: &Dynamics, x: &State, u: &Inputs, wind: &Vector3<f64>) -> ForcesMoments {
        let p = d.params();
        let air = d.air_data(x, wind);
        let pqr = Vector3::new(x[state::P], x[state::Q], x[state::R]);
        let (fa, ma) = aero::aero_forces_moments(p, d.aspect_ratio(), &air, &pqr, u);
        let (t, q) = propulsion::thrust_torque(&p.propulsion, p.air.rho, air.va, u.delta_t);
        let fg = gravity::gravity_body(p.mass.m, p.air.g, &state::rotation_body_to_ned(x));
        ForcesMoments {
            force: fa + fg + Vector3::new(t, 0.0, 0.0),
            moment: ma + Vector3::new(-q, 0.0, 0.0),
        }
    }

    /// A deterministic spread of states: airspeeds 0..60 m/s, alpha beyond stall both ways,
    /// sideslip, rates, attitudes, winds and throttles.
    fn cases() -> Vec<(State, Inputs, Vector3<f64>)> {
        let mut out = Vec::new();
        let mut k = 0u32;
        for &va in &[0.0f64, 1e-7, 0.5, 8.0, 25.0, 60.0] {
            for &alpha in &[-1.2f64, -0.3, 0.0, 0.05, 0.25, 0.45, 1.3] {
                for &beta in &[-0.4f64, 0.0, 0.2] {
                    k += 1;
                    let f = f64::from(k);
                    let v_body = Vector3::new(
                        va * alpha.cos() * beta.cos(),
                        va * beta.sin(),
                        va * alpha.sin() * beta.cos(),
                    );
                    let x = state::state_from_euler(
                        Vector3::new(f, -2.0 * f, -100.0),
                        v_body,
                        0.3 * (0.7 * f).sin(),
                        0.2 * (1.3 * f).cos(),
                        0.1 * f,
                        Vector3::new(0.4 * (0.9 * f).sin(), -0.3, 0.2 * (0.5 * f).cos()),
                    );
                    let u = Inputs::from_array([
                        0.2 * (f * 0.31).sin(),
                        0.1 * (f * 0.17).cos(),
                        -0.05,
                        (f * 0.137).fract(),
                    ]);
                    let wind = if k % 2 == 0 {
                        Vector3::zeros()
                    } else {
                        Vector3::new(2.0, -3.0, 0.5)
                    };
                    out.push((x, u, wind));
                }
            }
        }
        out
    }

    fn check(d: &Dynamics) {
        for (x, u, w) in cases() {
            let fast = d.forces_moments(&x, &u, &w).to_array();
            let slow = reference(d, &x, &u, &w).to_array();
            let scale = slow.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (a, b) in fast.iter().zip(slow.iter()) {
                assert!(
                    (a - b).abs() <= 1e-13 * scale,
                    "folded {a} vs reference {b} (scale {scale})"
                );
            }
        }
    }

    #[test]
    fn matches_reference_motor_model() {
        check(&Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap());
        check(&Dynamics::new(AircraftParams::aerosonde_weak_sideforce(), 0.01).unwrap());
    }

    #[test]
    fn matches_reference_simple_model() {
        let mut p = AircraftParams::aerosonde();
        p.propulsion = Propulsion::Simple {
            s_prop: 0.2027,
            c_prop: 1.0,
            k_motor: 80.0,
            k_tp: 0.0,
            k_omega: 0.0,
        };
        check(&Dynamics::new(p.clone(), 0.01).unwrap());
        p.propulsion = Propulsion::Simple {
            s_prop: 0.2027,
            c_prop: 1.0,
            k_motor: 80.0,
            k_tp: 1e-3,
            k_omega: 50.0,
        };
        check(&Dynamics::new(p, 0.01).unwrap());
    }
}
