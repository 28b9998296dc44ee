//! The longitudinal channel shared by every autopilot (Beard & McLain ch. 6): altitude PI
//! to a pitch command, pitch PD on the elevator, airspeed PI on the throttle, each about
//! the trim values.

use super::gains::Gains;
use super::pid::{Integrator, clamp, sat, sat_sign};
use crate::lane::{Lane, lanes_of};

/// Longitudinal limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonLimits<L = f64> {
    /// Pitch command limit about trim, rad.
    pub theta_max: L,
    /// Elevator travel, rad.
    pub delta_e_max: L,
}

/// Longitudinal controller state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Longitudinal<L = f64> {
    alt_int: Integrator<L>,
    va_int: Integrator<L>,
}

/// Output of one longitudinal update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonOutput<L = f64> {
    /// Elevator, rad.
    pub delta_e: L,
    /// Throttle, 0..1.
    pub delta_t: L,
    /// Pitch command, rad.
    pub theta_c: L,
}

/// Trim references the channel works about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonTrim<L = f64> {
    /// Trim pitch, rad.
    pub theta: L,
    /// Trim elevator, rad.
    pub delta_e: L,
    /// Trim throttle.
    pub delta_t: L,
}

lanes_of!(LonLimits {
    theta_max,
    delta_e_max
});
lanes_of!(LonTrim {
    theta,
    delta_e,
    delta_t
});
lanes_of!(Longitudinal {} nested { alt_int: Integrator, va_int: Integrator });

impl<L: Lane> Longitudinal<L> {
    /// One update from altitude `h` (m, up), airspeed `va`, pitch `theta` and rate `q`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn update(
        &mut self,
        g: &Gains<L>,
        lim: &LonLimits<L>,
        trim: &LonTrim<L>,
        h_c: L,
        va_c: L,
        h: L,
        va: L,
        theta: L,
        q: L,
        dt: L,
    ) -> LonOutput<L> {
        let (zero, one) = (L::splat(0.0), L::splat(1.0));
        // Altitude error clipped so a large step climbs at the limit rather than winding up.
        let e_h = clamp(h_c - h, L::splat(-50.0), L::splat(50.0));
        let raw_p = g.altitude_kp * e_h;
        let i_lim = L::select(
            g.altitude_ki.abs().gt(zero),
            lim.theta_max / g.altitude_ki.abs(),
            zero,
        );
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
        let t_ss = L::select(
            t_unsat.gt(one),
            one,
            L::select(t_unsat.lt(zero), -one, zero),
        );
        let vi_lim = L::select(
            g.airspeed_ki.abs().gt(zero),
            one / g.airspeed_ki.abs(),
            zero,
        );
        let vi = self
            .va_int
            .update(e_v, dt, vi_lim, t_ss, g.airspeed_ki.signum());
        let delta_t = clamp(
            trim.delta_t + g.airspeed_kp * e_v + g.airspeed_ki * vi,
            zero,
            one,
        );
        LonOutput {
            delta_e,
            delta_t,
            theta_c,
        }
    }

    /// Zero the integrators.
    pub fn reset(&mut self) {
        self.alt_int.reset();
        self.va_int.reset();
    }
}
