//! Course-command slewing (the paper's "Special Considerations"): before the command enters
//! the yaw or course loop its rate of change is limited to `rate_max`, and steps may also be
//! attenuated by a first-order filter of time constant `tau`. This is what removed the roll
//! spikes at path switches in the paper's flight 3.

use super::pid::clamp;
use crate::error::{Error, Result};
use crate::lane::{Lane, lanes_of};
use crate::state::wrap_pi;

/// Slewing settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlewConfig {
    /// Maximum rate of change of the course command, rad/s.
    pub rate_max: f64,
    /// Time constant of the optional step attenuation, s (0 = off).
    pub tau: f64,
}

impl SlewConfig {
    /// Checked constructor: `rate_max > 0`, `tau >= 0`.
    pub fn new(rate_max: f64, tau: f64) -> Result<Self> {
        if !(rate_max.is_finite() && rate_max > 0.0) {
            return Err(Error::argument("rate_max", rate_max, "a rate > 0 rad/s"));
        }
        Self::check_tau(tau)?;
        Ok(SlewConfig { rate_max, tau })
    }

    /// Refuse a smoothing time constant `tau` that is not finite and >= 0 s (as
    /// [`SlewConfig::new`] does).
    pub fn check_tau(tau: f64) -> Result<()> {
        if !(tau.is_finite() && tau >= 0.0) {
            return Err(Error::argument("tau", tau, "a time constant >= 0 s"));
        }
        Ok(())
    }
}

/// Slew state: the command actually passed on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Slew<L = f64> {
    /// The last command passed on (meaningless before the first).
    out: L,
    /// 1 once a command has been passed on, else 0.
    started: L,
}
lanes_of!(Slew { out, started });

impl<L: Lane> Slew<L> {
    /// Pass `chi_c` through the rate limit `rate_max` (rad/s) and the attenuation of time
    /// constant `tau` (s, 0 = off), angles wrapped, in the lanes where `on` holds; the
    /// other lanes keep their state and return `chi_c`.
    #[inline(always)]
    pub fn update_where(&mut self, on: L::Mask, chi_c: L, rate_max: L, tau: L, dt: L) -> L {
        let zero = L::splat(0.0);
        let started = self.started.gt(zero);
        let mut delta = wrap_pi(chi_c - self.out);
        let attenuated = tau.gt(zero);
        if L::any(on & started & attenuated) {
            // `1 - e^(-dt/tau)` by libm, as the settings are rarely on.
            let keep = (-dt / tau).map(f64::exp);
            delta = L::select(attenuated, delta * (L::splat(1.0) - keep), delta);
        }
        let max = rate_max * dt;
        let next = wrap_pi(self.out + clamp(delta, -max, max));
        let passed = L::select(started, next, chi_c);
        self.out = L::select(on, passed, self.out);
        self.started = L::select(on, L::splat(1.0), self.started);
        L::select(on, passed, chi_c)
    }

    /// Forget the previous command (the next one passes unchanged).
    pub fn reset(&mut self) {
        *self = Slew {
            out: L::splat(0.0),
            started: L::splat(0.0),
        };
    }
}

impl Slew {
    /// Pass `chi_c` through the rate limit (and attenuation); angles wrapped.
    #[inline]
    pub fn update(&mut self, chi_c: f64, cfg: &SlewConfig, dt: f64) -> f64 {
        self.update_where(true, chi_c, cfg.rate_max, cfg.tau, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_limit_turns_a_step_into_a_ramp() {
        let cfg = SlewConfig::new(0.5, 0.0).unwrap();
        let mut s = Slew::default();
        s.update(0.0, &cfg, 0.01);
        let mut y = 0.0;
        for k in 1..=100 {
            y = s.update(1.0, &cfg, 0.01);
            if k == 50 {
                assert!((y - 0.25).abs() < 1e-12);
            }
        }
        assert!((y - 0.5).abs() < 1e-12);
        for _ in 0..200 {
            y = s.update(1.0, &cfg, 0.01);
        }
        assert!((y - 1.0).abs() < 1e-12);
    }

    #[test]
    fn slews_the_short_way_round() {
        let cfg = SlewConfig::new(1.0, 0.0).unwrap();
        let mut s = Slew::default();
        s.update(3.1, &cfg, 0.01);
        let y = s.update(-3.1, &cfg, 0.01);
        // from 3.1 towards -3.1 through pi: increases by 0.01 and wraps
        assert!((wrap_pi(y - 3.11)).abs() < 1e-12);
    }

    #[test]
    fn bad_config_is_refused() {
        assert!(SlewConfig::new(0.0, 0.0).is_err());
        assert!(SlewConfig::new(1.0, -1.0).is_err());
    }
}
