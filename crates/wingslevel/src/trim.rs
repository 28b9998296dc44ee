//! Trim: wings-level straight, climbing and coordinated turning flight with zero sideslip.
//!
//! Unknowns `(alpha, phi, delta_e, delta_a, delta_r, delta_t)`; equations: the six body
//! accelerations `(u, v, w, p, q, r)_dot = 0` in still air, with `beta = 0`, the flight-path
//! angle `gamma` imposed through theta and the turn rate `Va cos(gamma) / R` imposed through
//! the body rates. The bank is free, so a straight trim cancels the small side force of the
//! propeller torque and the aileron/rudder trims (docs/physics.md). Solved by Newton's
//! method with a central-difference Jacobian to a residual below 1e-10.

use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::state::{self, Inputs, State};
use nalgebra::{Matrix6, Vector3, Vector6};

/// A trimmed flight condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// Trimmed state (at the origin, heading north).
    pub state: State,
    /// Trimmed inputs.
    pub inputs: Inputs,
    /// Airspeed, m/s.
    pub va: f64,
    /// Flight-path angle, rad (positive climbing).
    pub gamma: f64,
    /// Turn radius, m (positive clockwise seen from above; infinite for straight flight).
    pub radius: f64,
    /// Angle of attack, rad.
    pub alpha: f64,
    /// Sideslip, rad (zero by construction).
    pub beta: f64,
    /// Bank, rad.
    pub phi: f64,
    /// Pitch, rad.
    pub theta: f64,
    /// Euclidean norm of the six body accelerations at the solution (m/s^2, rad/s^2).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

impl Trim {
    /// The inputs of this trim beyond the aircraft's limits, as `(input, value, limit)`
    /// with `limit` the parameter exceeded (`limits.delta_e_max` etc., or the throttle's
    /// `1`): a trim with any is a condition the airframe cannot hold.
    pub fn limit_violations(
        &self,
        params: &crate::AircraftParams,
    ) -> Vec<(&'static str, f64, String)> {
        let l = &params.limits;
        let u = &self.inputs;
        let mut out = Vec::new();
        for (name, key, v, max) in [
            ("delta_e", "limits.delta_e_max", u.delta_e, l.delta_e_max),
            ("delta_a", "limits.delta_a_max", u.delta_a, l.delta_a_max),
            ("delta_r", "limits.delta_r_max", u.delta_r, l.delta_r_max),
        ] {
            if v.abs() > max {
                out.push((name, v, format!("{key} = {max:.4} rad")));
            }
        }
        if !(0.0..=1.0).contains(&u.delta_t) {
            out.push(("delta_t", u.delta_t, "a throttle in [0, 1]".to_string()));
        }
        out
    }
}

impl Trim {
    /// `Ok` if the airframe can hold this trim, else a [`Error::Synthesis`] naming every
    /// input beyond its limit ([`Trim::limit_violations`]) and the flight condition.
    pub fn check_limits(&self, params: &crate::AircraftParams) -> Result<()> {
        let bad = self.limit_violations(params);
        if bad.is_empty() {
            return Ok(());
        }
        let what: Vec<String> = bad
            .iter()
            .map(|(n, v, l)| format!("{n} = {v:.4} beyond {l}"))
            .collect();
        Err(Error::Synthesis(format!(
            "the trim at va = {} m/s, gamma = {} rad, radius = {} m needs {}; the airframe \
             cannot hold it (pass strict=False to get it flagged)",
            self.va,
            self.gamma,
            self.radius,
            what.join(", ")
        )))
    }
}

/// Build the trim state for given unknowns.
fn trim_state(va: f64, gamma: f64, radius: f64, alpha: f64, phi: f64) -> (State, f64) {
    let (sa, ca) = alpha.sin_cos();
    // sin(gamma) = sin(theta) cos(alpha) - cos(theta) cos(phi) sin(alpha)  (beta = 0)
    let a = ca;
    let b = phi.cos() * sa;
    let n = (a * a + b * b).sqrt();
    let theta = b.atan2(a) + (gamma.sin() / n).clamp(-1.0, 1.0).asin();
    let psi_dot = if radius.is_infinite() {
        0.0
    } else {
        va * gamma.cos() / radius
    };
    let (st, ct) = theta.sin_cos();
    let (sf, cf) = phi.sin_cos();
    let pqr = Vector3::new(-st, sf * ct, cf * ct) * psi_dot;
    let x = state::state_from_euler(
        Vector3::zeros(),
        Vector3::new(va * ca, 0.0, va * sa),
        phi,
        theta,
        0.0,
        pqr,
    );
    (x, theta)
}

fn residual(dynm: &Dynamics, va: f64, gamma: f64, radius: f64, z: &Vector6<f64>) -> Vector6<f64> {
    let (x, _) = trim_state(va, gamma, radius, z[0], z[1]);
    let u = Inputs::from_array([z[2], z[3], z[4], z[5]]);
    let d = dynm.derivatives(&x, &u, &Vector3::zeros());
    Vector6::new(
        d[state::U],
        d[state::V],
        d[state::W],
        d[state::P],
        d[state::Q],
        d[state::R],
    )
}

/// Trim the aircraft at airspeed `va` (m/s), flight-path angle `gamma` (rad) and signed turn
/// radius `radius` (m; `f64::INFINITY` for straight flight; positive = clockwise from above).
pub fn trim(dynm: &Dynamics, va: f64, gamma: f64, radius: f64) -> Result<Trim> {
    if !(va.is_finite() && va > 0.0 && va <= 200.0) {
        return Err(Error::argument("va", va, "an airspeed in (0, 200] m/s"));
    }
    if !(gamma.is_finite() && gamma.abs() < 0.5) {
        return Err(Error::argument(
            "gamma",
            gamma,
            "a flight-path angle in (-0.5, 0.5) rad",
        ));
    }
    if radius.is_nan() || radius == 0.0 || (radius.is_finite() && radius.abs() < 1.0) {
        return Err(Error::argument(
            "radius",
            radius,
            "a turn radius with |radius| >= 1 m, or inf for straight flight",
        ));
    }
    let p = dynm.params();
    let g = p.air.g;
    let phi0 = if radius.is_infinite() {
        0.0
    } else {
        (va * va * gamma.cos() / (g * radius)).atan()
    };
    let mut z = Vector6::new(0.05, phi0, -0.1, 0.0, 0.0, 0.5);
    let mut r = residual(dynm, va, gamma, radius, &z);
    let mut iterations = 0;
    let tol = 1e-12;
    while r.norm() > tol && iterations < 60 {
        iterations += 1;
        let mut jac = Matrix6::zeros();
        for k in 0..6 {
            let h = 1e-7 * (1.0 + z[k].abs());
            let mut zp = z;
            let mut zm = z;
            zp[k] += h;
            zm[k] -= h;
            let col = (residual(dynm, va, gamma, radius, &zp)
                - residual(dynm, va, gamma, radius, &zm))
                / (2.0 * h);
            jac.set_column(k, &col);
        }
        let step = jac
            .lu()
            .solve(&(-r))
            .ok_or_else(|| Error::Synthesis("trim Jacobian is singular".into()))?;
        // Damped Newton: halve the step until the residual decreases.
        let mut lambda = 1.0;
        let r0 = r.norm();
        loop {
            let zn = z + step * lambda;
            let rn = residual(dynm, va, gamma, radius, &zn);
            if rn.norm() < r0 || lambda < 1e-6 {
                z = zn;
                r = rn;
                break;
            }
            lambda *= 0.5;
        }
        if !z.iter().all(|v| v.is_finite()) {
            break;
        }
    }
    let res = r.norm();
    if res.is_nan() || res > 1e-10 {
        return Err(Error::Synthesis(format!(
            "trim at va = {va} m/s, gamma = {gamma} rad, radius = {radius} m did not converge \
             (residual {res:.3e} after {iterations} iterations)"
        )));
    }
    let alpha = z[0];
    if alpha.abs() >= p.stall.alpha0 {
        return Err(Error::Synthesis(format!(
            "trim needs alpha = {alpha:.3} rad, beyond the stall angle {:.3} rad: airspeed too low",
            p.stall.alpha0
        )));
    }
    if !(0.0..=1.0).contains(&z[5]) {
        return Err(Error::Synthesis(format!(
            "trim needs throttle {:.3}, outside [0, 1]: the condition cannot be flown",
            z[5]
        )));
    }
    let (x, theta) = trim_state(va, gamma, radius, alpha, z[1]);
    Ok(Trim {
        state: x,
        inputs: Inputs::from_array([z[2], z[3], z[4], z[5]]),
        va,
        gamma,
        radius,
        alpha,
        beta: 0.0,
        phi: z[1],
        theta,
        residual: res,
        iterations,
    })
}
