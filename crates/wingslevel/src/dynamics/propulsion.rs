//! Propulsion: the book's motor/propeller model (2nd edition) and the simple model of the
//! 1st edition. Thrust acts along body x; propeller torque enters the rolling moment as -Q.

use crate::params::Propulsion;
use std::f64::consts::PI;

/// Thrust (N) and propeller torque (N m) at airspeed `va` (m/s) and throttle `delta_t`.
#[inline]
pub fn thrust_torque(prop: &Propulsion, rho: f64, va: f64, delta_t: f64) -> (f64, f64) {
    match *prop {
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
            let v_in = v_max * delta_t;
            let d2 = d_prop * d_prop;
            let d3 = d2 * d_prop;
            let d4 = d3 * d_prop;
            let d5 = d4 * d_prop;
            // Torque balance of motor and propeller: a Omega^2 + b Omega + c = 0.
            let a = rho * d5 * c_q0 / (4.0 * PI * PI);
            let b = rho * d4 * c_q1 * va / (2.0 * PI) + kq * kq / r_motor;
            let c = rho * d3 * c_q2 * va * va - kq * v_in / r_motor + kq * i0;
            let disc = (b * b - 4.0 * a * c).max(0.0);
            let omega = (-b + disc.sqrt()) / (2.0 * a);
            // C_T(J) and C_Q(J) with J = 2 pi Va / (Omega D), multiplied out so that
            // Omega -> 0 stays finite.
            let thrust = rho * d4 * c_t0 * omega * omega / (4.0 * PI * PI)
                + rho * d3 * c_t1 * va * omega / (2.0 * PI)
                + rho * d2 * c_t2 * va * va;
            let torque = rho * d5 * c_q0 * omega * omega / (4.0 * PI * PI)
                + rho * d4 * c_q1 * va * omega / (2.0 * PI)
                + rho * d3 * c_q2 * va * va;
            (thrust, torque)
        }
        Propulsion::Simple {
            s_prop,
            c_prop,
            k_motor,
            k_tp,
            k_omega,
        } => {
            let vm = k_motor * delta_t;
            let thrust = 0.5 * rho * s_prop * c_prop * (vm * vm - va * va);
            let w = k_omega * delta_t;
            (thrust, k_tp * w * w)
        }
    }
}
