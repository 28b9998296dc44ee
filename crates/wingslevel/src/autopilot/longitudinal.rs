//! The longitudinal channel shared by every autopilot (Beard & McLain ch. 6): altitude PI
//! to a pitch command, pitch PD on the elevator, airspeed PI on the throttle, each about
//! the trim values.

use super::gains::Gains;
use super::pid::{Integrator, sat, sat_sign};

/// Longitudinal limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonLimits {
    /// Pitch command limit about trim, rad.
    pub theta_max: f64,
    /// Elevator travel, rad.
    pub delta_e_max: f64,
}

/// Longitudinal controller state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Longitudinal {
    alt_int: Integrator,
    va_int: Integrator,
}

/// Output of one longitudinal update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonOutput {
    /// Elevator, rad.
    pub delta_e: f64,
    /// Throttle, 0..1.
    pub delta_t: f64,
    /// Pitch command, rad.
    pub theta_c: f64,
}

/// Trim references the channel works about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonTrim {
    /// Trim pitch, rad.
    pub theta: f64,
    /// Trim elevator, rad.
    pub delta_e: f64,
    /// Trim throttle.
    pub delta_t: f64,
}

impl Longitudinal {
    /// One update from altitude `h` (m, up), airspeed `va`, pitch `theta` and rate `q`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn update(
        &mut self,
        g: &Gains,
        lim: &LonLimits,
        trim: &LonTrim,
        h_c: f64,
        va_c: f64,
        h: f64,
        va: f64,
        theta: f64,
        q: f64,
        dt: f64,
    ) -> LonOutput {
        // Altitude error clipped so a large step climbs at the limit rather than winding up.
        let e_h = (h_c - h).clamp(-50.0, 50.0);
        let raw_p = g.altitude_kp * e_h;
        let i_lim = if g.altitude_ki.abs() > 0.0 {
            lim.theta_max / g.altitude_ki.abs()
        } else {
            0.0
        };
        let unsat = raw_p + g.altitude_ki * self.alt_int.value;
        let ss = sat_sign(unsat, lim.theta_max);
        let i = self
            .alt_int
            .update(e_h, dt, i_lim, ss, g.altitude_ki.signum());
        let theta_c = trim.theta + sat(raw_p + g.altitude_ki * i, lim.theta_max);

        let de_raw = trim.delta_e + g.pitch_kp * (theta_c - theta) - g.pitch_kd * q;
        let delta_e = sat(de_raw, lim.delta_e_max);

        let e_v = va_c - va;
        let t_unsat = trim.delta_t + g.airspeed_kp * e_v + g.airspeed_ki * self.va_int.value;
        let t_ss = if t_unsat > 1.0 {
            1.0
        } else if t_unsat < 0.0 {
            -1.0
        } else {
            0.0
        };
        let vi_lim = if g.airspeed_ki.abs() > 0.0 {
            1.0 / g.airspeed_ki.abs()
        } else {
            0.0
        };
        let vi = self
            .va_int
            .update(e_v, dt, vi_lim, t_ss, g.airspeed_ki.signum());
        let delta_t = (trim.delta_t + g.airspeed_kp * e_v + g.airspeed_ki * vi).clamp(0.0, 1.0);
        LonOutput {
            delta_e,
            delta_t,
            theta_c,
        }
    }

    /// Zero the integrators.
    pub fn reset(&mut self) {
        *self = Longitudinal::default();
    }
}
