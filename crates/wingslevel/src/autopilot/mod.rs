//! Autopilots: AOTC (aileron-only trajectory correction), RATC (rudder augmented
//! trajectory correction, the paper's scheme) and the blend between them, sharing one
//! longitudinal channel and the optional course-command slewing.
//!
//! The lateral law, with `kappa` the share of the course correction given to the rudder
//! (0 = AOTC, 1 = RATC):
//! - course error `e_chi = wrap(chi_c - chi)` (after slewing);
//! - bank command `phi_c = (1 - kappa) * sat(kp_chi e_chi + ki_chi int e_chi, phi_max)`;
//! - aileron `delta_a = delta_a* + kp_phi (phi_c - phi) - kd_phi p (+ ki_phi int)`;
//! - rudder `delta_r = delta_r* + kappa (kp_psi wrap(psi_c - psi) - kd_psi r) +
//!   (1 - kappa) delta_r_aotc`, with `psi_c = chi_c` (eq:gen81) and `delta_r_aotc` a yaw
//!   damper or a sideslip hold.
//!
//! With `moment_compensation` on, the aileron and rudder also cancel the modelled lateral
//! disturbance moments (sideslip, cross-rate and cross-control terms) that the roll model
//! and eq:gen51 leave out, so both loops fly the second-order responses they were designed
//! for (see [`compensation`]).

pub mod compensation;
pub mod gains;
pub mod longitudinal;
pub mod pid;
pub mod slew;
pub mod spec;
pub mod survey;

pub use compensation::MomentCompensation;
pub use gains::Gains;
pub use slew::SlewConfig;
pub use spec::AutopilotSpec;
pub use survey::{SurveyConfig, SurveyEvent, SurveyEventKind};

use crate::design::{DesignSpec, synthesize};
use crate::dynamics::{AirData, Dynamics};
use crate::error::{Error, Result};
use crate::linear::LinearModel;
use crate::params::AircraftParams;
use crate::state::{self, State, wrap_pi};
use crate::trim::{Trim, trim};
use longitudinal::{LonLimits, LonTrim, Longitudinal};
use nalgebra::Vector3;
use pid::{Integrator, Washout, sat, sat_sign};
use slew::Slew;
use survey::{Handover, Supervisor, SurveyInputs};

/// What the AOTC rudder does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AotcRudder {
    /// Washed-out yaw-rate damper (Beard & McLain 2nd ed.).
    #[default]
    YawDamper,
    /// Sideslip hold PI towards beta = 0.
    SideslipHold,
}

/// Autopilot settings other than gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutopilotConfig {
    /// Share of the course correction given to the rudder heading loop (0 AOTC, 1 RATC).
    pub kappa: f64,
    /// Rudder law of the AOTC share.
    pub aotc_rudder: AotcRudder,
    /// Bank-command limit, rad.
    pub phi_max: f64,
    /// Pitch-command limit about trim, rad.
    pub theta_max: f64,
    /// Course-command slewing, if on.
    pub slew: Option<SlewConfig>,
    /// Heading command of the rudder loop: `false` (the paper's eq:gen81) commands
    /// `psi_c = chi_c`, so RATC carries a steady offset wherever course and heading differ
    /// (sideslip in turns, crab in a crosswind); `true` commands
    /// `psi_c = chi_c - (chi - psi)`, removing the measured course-heading difference (an
    /// option beyond the paper, see docs/physics.md).
    pub course_compensation: bool,
    /// Cancel the lateral disturbance moments `d_phi` and `d_psi` (dihedral and
    /// weathercock sideslip terms, cross-rate and cross-control terms) by aileron and
    /// rudder feed-forward, so the roll loop and the RATC heading loop see the plants of
    /// their designs (eq:gen51 with `d_psi` = 0). Off in the paper's scheme. The rudder part
    /// is scaled by `kappa`: the AOTC rudder law is left as designed. It also removes the
    /// weathercock's natural sideslip stiffness: on an airframe with little side force
    /// (`aerosonde_weak_sideforce`), whose RATC turns need 30-45 deg of sideslip, the
    /// rudder saturates for a third or more of the rectangle and the track is lost.
    pub moment_compensation: bool,
}

impl AutopilotConfig {
    /// AOTC: bank to steer, rudder as yaw damper.
    pub fn aotc() -> Self {
        AutopilotConfig {
            kappa: 0.0,
            aotc_rudder: AotcRudder::YawDamper,
            phi_max: 45f64.to_radians(),
            theta_max: 20f64.to_radians(),
            slew: None,
            course_compensation: false,
            moment_compensation: false,
        }
    }

    /// RATC: wings held level, rudder steers the heading.
    pub fn ratc() -> Self {
        AutopilotConfig {
            kappa: 1.0,
            ..Self::aotc()
        }
    }

    /// A blend with share `kappa` in [0, 1] on the rudder.
    pub fn blended(kappa: f64) -> Result<Self> {
        let c = AutopilotConfig {
            kappa,
            ..Self::aotc()
        };
        c.validate()?;
        Ok(c)
    }

    /// Refuse out-of-range settings.
    pub fn validate(&self) -> Result<()> {
        if !(self.kappa.is_finite() && (0.0..=1.0).contains(&self.kappa)) {
            return Err(Error::argument(
                "kappa",
                self.kappa,
                "a rudder share in [0, 1]",
            ));
        }
        if !(self.phi_max > 0.0 && self.phi_max < 1.5) {
            return Err(Error::argument(
                "phi_max",
                self.phi_max,
                "a bank limit in (0, 1.5) rad",
            ));
        }
        if !(self.theta_max > 0.0 && self.theta_max < 1.0) {
            return Err(Error::argument(
                "theta_max",
                self.theta_max,
                "a pitch limit in (0, 1) rad",
            ));
        }
        Ok(())
    }
}

/// The measurements the autopilot uses (all exact: no sensor model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Bank, rad.
    pub phi: f64,
    /// Pitch, rad.
    pub theta: f64,
    /// Heading, rad.
    pub psi: f64,
    /// Body rates, rad/s.
    pub p: f64,
    /// Pitch rate.
    pub q: f64,
    /// Yaw rate.
    pub r: f64,
    /// Airspeed, m/s.
    pub va: f64,
    /// Sideslip, rad.
    pub beta: f64,
    /// Course over ground, rad.
    pub chi: f64,
    /// Ground speed, m/s.
    pub vg: f64,
    /// Altitude, m (positive up).
    pub h: f64,
}

impl Measured {
    /// From a state and its air data.
    #[inline]
    pub fn from_state(x: &State, air: &AirData) -> Self {
        let (phi, theta, psi) = state::euler(x);
        let v =
            state::rotation_body_to_ned(x) * Vector3::new(x[state::U], x[state::V], x[state::W]);
        Measured {
            phi,
            theta,
            psi,
            p: x[state::P],
            q: x[state::Q],
            r: x[state::R],
            va: air.va,
            beta: air.beta,
            chi: state::course_of(v.x, v.y),
            vg: (v.x * v.x + v.y * v.y).sqrt(),
            h: -x[state::PD],
        }
    }
}

/// Commands and inputs of one autopilot update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApOutput {
    /// Surface and throttle commands.
    pub inputs: crate::state::Inputs,
    /// Course command after slewing, rad.
    pub chi_c: f64,
    /// Bank command, rad.
    pub phi_c: f64,
    /// Heading command of the rudder loop, rad.
    pub psi_c: f64,
    /// Pitch command, rad.
    pub theta_c: f64,
}

/// Trim references of the autopilot.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TrimRef {
    lon: LonTrim,
    delta_a: f64,
    delta_r: f64,
}

/// A lateral + longitudinal autopilot with its integrator and filter states.
#[derive(Debug, Clone)]
pub struct Autopilot {
    gains: Gains,
    cfg: AutopilotConfig,
    lon_lim: LonLimits,
    delta_a_max: f64,
    delta_r_max: f64,
    trim: TrimRef,
    course_int: Integrator,
    roll_int: Integrator,
    beta_int: Integrator,
    washout: Washout,
    lon: Longitudinal,
    slew: Slew,
    compensation: Option<MomentCompensation>,
    /// The survey supervisor setting `kappa` each step (`None`: `cfg.kappa` throughout).
    survey: Option<Box<Supervisor>>,
    /// Active segment index and whether it is an imaging line (set by the simulator).
    segment: (usize, bool),
    /// Rudder of the previous update, rad.
    last_delta_r: f64,
}

impl Autopilot {
    /// An autopilot with user-supplied (or synthesised) `gains`, flying about `trim`.
    pub fn new(
        gains: Gains,
        cfg: AutopilotConfig,
        params: &AircraftParams,
        trim: &Trim,
    ) -> Result<Self> {
        gains.validate()?;
        cfg.validate()?;
        Ok(Autopilot {
            gains,
            cfg,
            lon_lim: LonLimits {
                theta_max: cfg.theta_max,
                delta_e_max: params.limits.delta_e_max,
            },
            delta_a_max: params.limits.delta_a_max,
            delta_r_max: params.limits.delta_r_max,
            trim: TrimRef {
                lon: LonTrim {
                    theta: trim.theta,
                    delta_e: trim.inputs.delta_e,
                    delta_t: trim.inputs.delta_t,
                },
                delta_a: trim.inputs.delta_a,
                delta_r: trim.inputs.delta_r,
            },
            course_int: Integrator::default(),
            roll_int: Integrator::default(),
            beta_int: Integrator::default(),
            washout: Washout::default(),
            lon: Longitudinal::default(),
            slew: Slew::default(),
            compensation: if cfg.moment_compensation {
                Some(MomentCompensation::new(params)?)
            } else {
                None
            },
            survey: None,
            segment: (0, false),
            last_delta_r: trim.inputs.delta_r,
        })
    }

    /// The survey-aware scheme (see [`survey`]): RATC on imaging lines, AOTC elsewhere,
    /// `kappa` set each step by the supervisor (`cfg.kappa` is then unused).
    pub fn with_survey(mut self, survey: SurveyConfig) -> Result<Self> {
        survey.validate()?;
        self.survey = Some(Box::new(Supervisor::new(survey)));
        Ok(self)
    }

    /// The survey settings, if this is the survey scheme.
    pub fn survey_config(&self) -> Option<&SurveyConfig> {
        self.survey.as_ref().map(|s| &s.cfg)
    }

    /// The survey events since the last reset (empty for the other schemes).
    pub fn survey_events(&self) -> &[SurveyEvent] {
        match &self.survey {
            Some(s) => &s.events,
            None => &[],
        }
    }

    /// The rudder share in use: the supervisor's after the last update, else `cfg.kappa`.
    pub fn kappa(&self) -> f64 {
        match &self.survey {
            Some(s) => s.kappa,
            None => self.cfg.kappa,
        }
    }

    /// Tell the autopilot the active segment and whether it is an imaging line (read by
    /// the survey supervisor only).
    #[inline]
    pub fn set_segment(&mut self, index: usize, imaging_line: bool) {
        self.segment = (index, imaging_line);
    }

    /// Trim at `va` (straight and level), linearise, synthesise every loop from `spec`.
    pub fn design(
        dynm: &Dynamics,
        va: f64,
        spec: &DesignSpec,
        cfg: AutopilotConfig,
    ) -> Result<Self> {
        let t = trim(dynm, va, 0.0, f64::INFINITY)?;
        let lin = LinearModel::new(dynm, &t);
        let gs = synthesize(&lin, spec, dynm.params().air.g)?;
        Self::new(Gains::from_design(&gs, lin.a_psi2), cfg, dynm.params(), &t)
    }

    /// The gains in use.
    pub fn gains(&self) -> &Gains {
        &self.gains
    }

    /// The settings in use.
    pub fn config(&self) -> &AutopilotConfig {
        &self.cfg
    }

    /// Replace the gains in flight, keeping every integrator, filter and slew state: the
    /// proportional and derivative terms change at once, an integral term becomes
    /// `ki_new * integral` (the stored integral of the error is kept, not rescaled).
    pub fn set_gains(&mut self, gains: Gains) -> Result<()> {
        gains.validate()?;
        self.gains = gains;
        Ok(())
    }

    /// Take the integrator, washout, longitudinal and slew states of `other`, so a switch
    /// from `other` to this autopilot in flight continues its controller states (bumpless
    /// where the gains match; a loop this autopilot does not use ignores its state).
    pub fn carry_states_from(&mut self, other: &Autopilot) {
        self.course_int = other.course_int;
        self.roll_int = other.roll_int;
        self.beta_int = other.beta_int;
        self.washout = other.washout;
        self.lon = other.lon;
        self.slew = other.slew;
    }

    /// Zero every integrator and filter (start of a new run).
    pub fn reset(&mut self) {
        self.course_int.reset();
        self.roll_int.reset();
        self.beta_int.reset();
        self.washout.reset();
        self.lon.reset();
        self.slew.reset();
        if let Some(s) = &mut self.survey {
            s.reset();
        }
        self.last_delta_r = self.trim.delta_r;
    }

    /// One update: course `chi_c` (rad), altitude `h_c` (m, up) and airspeed `va_c` commands.
    #[inline]
    pub fn update(&mut self, chi_c: f64, h_c: f64, va_c: f64, m: &Measured, dt: f64) -> ApOutput {
        let chi_s = match &self.cfg.slew {
            Some(cfg) => self.slew.update(chi_c, cfg, dt),
            None => chi_c,
        };
        let e_chi = wrap_pi(chi_s - m.chi);
        let psi_c = if self.cfg.course_compensation {
            wrap_pi(chi_s - wrap_pi(m.chi - m.psi))
        } else {
            chi_s
        };
        let kappa = match &mut self.survey {
            None => self.cfg.kappa,
            Some(sup) => {
                let inp = SurveyInputs {
                    segment: self.segment.0,
                    imaging_line: self.segment.1,
                    heading_error: wrap_pi(psi_c - m.psi),
                    beta: m.beta,
                    rudder_share: self.last_delta_r.abs() / self.delta_r_max,
                };
                if sup.update(&inp, dt) == Handover::ToAotc {
                    // The receiving loops start from the current state: no bank to hold
                    // (wings level), and the sideslip hold takes the rudder RATC held.
                    self.course_int.reset();
                    let g = &self.gains;
                    if self.cfg.aotc_rudder == AotcRudder::SideslipHold && g.sideslip_ki != 0.0 {
                        let lim = self.delta_r_max / g.sideslip_ki.abs();
                        let offset = self.last_delta_r - self.trim.delta_r + g.sideslip_kp * m.beta;
                        self.beta_int.value = sat(offset / g.sideslip_ki, lim);
                    }
                }
                sup.kappa
            }
        };
        let g = &self.gains;

        // Bank channel (the AOTC share).
        let phi_c = if kappa < 1.0 {
            let raw = g.course_kp * e_chi + g.course_ki * self.course_int.value;
            let lim = if g.course_ki.abs() > 0.0 {
                self.cfg.phi_max / g.course_ki.abs()
            } else {
                0.0
            };
            let ss = sat_sign(raw, self.cfg.phi_max);
            let i = self
                .course_int
                .update(e_chi, dt, lim, ss, g.course_ki.signum());
            (1.0 - kappa) * sat(g.course_kp * e_chi + g.course_ki * i, self.cfg.phi_max)
        } else {
            0.0
        };

        // Roll loop and rudder: the loop outputs about trim, with the integrators at their
        // previous values first.
        let e_phi = wrap_pi(phi_c - m.phi);
        let roll_pd = g.roll_kp * e_phi - g.roll_kd * m.p;
        let r_ratc = if kappa > 0.0 {
            g.heading_kp * wrap_pi(psi_c - m.psi) - g.heading_kd * m.r
        } else {
            0.0
        };
        let sideslip_hold = kappa < 1.0 && self.cfg.aotc_rudder == AotcRudder::SideslipHold;
        let r_aotc = if kappa < 1.0 {
            match self.cfg.aotc_rudder {
                AotcRudder::YawDamper => {
                    g.yaw_damper_kr * self.washout.update(m.r, g.yaw_damper_pole, dt)
                }
                AotcRudder::SideslipHold => -g.sideslip_kp * m.beta,
            }
        } else {
            0.0
        };
        // Deflections about trim for given integral terms: the blend, then the moment
        // compensation (which couples the two surfaces).
        let comp = self.compensation;
        let deflect = |roll_i: f64, beta_i: f64| -> (f64, f64, f64) {
            let u_a = roll_pd + roll_i;
            let u_r = kappa * r_ratc + (1.0 - kappa) * (r_aotc + beta_i);
            match &comp {
                Some(mc) => {
                    let c = mc.apply(u_a, u_r, kappa, m);
                    (u_a, c.delta_a, c.delta_r)
                }
                None => (u_a, u_a, u_r),
            }
        };
        // Conditional integration sees the saturation of the surface commands as they will
        // be sent (trim, blend and compensation included).
        let (_, a0, r0) = deflect(
            g.roll_ki * self.roll_int.value,
            g.sideslip_ki * self.beta_int.value,
        );
        let roll_i = if g.roll_ki != 0.0 {
            let ss = sat_sign(self.trim.delta_a + a0, self.delta_a_max);
            let lim = self.delta_a_max / g.roll_ki.abs();
            g.roll_ki * self.roll_int.update(e_phi, dt, lim, ss, g.roll_ki.signum())
        } else {
            0.0
        };
        let beta_i = if sideslip_hold && g.sideslip_ki != 0.0 {
            let ss = sat_sign(self.trim.delta_r + r0, self.delta_r_max);
            let lim = self.delta_r_max / g.sideslip_ki.abs();
            g.sideslip_ki
                * self
                    .beta_int
                    .update(-m.beta, dt, lim, ss, g.sideslip_ki.signum())
        } else {
            0.0
        };
        let (u_a, c_a, c_r) = deflect(roll_i, beta_i);
        let delta_r = sat(self.trim.delta_r + c_r, self.delta_r_max);
        let delta_a = match &comp {
            // The aileron cancels the cross moment of the rudder actually commanded.
            Some(mc) => sat(
                self.trim.delta_a + mc.aileron_for(u_a, delta_r - self.trim.delta_r, m),
                self.delta_a_max,
            ),
            None => sat(self.trim.delta_a + c_a, self.delta_a_max),
        };
        self.last_delta_r = delta_r;

        let lon = self.lon.update(
            g,
            &self.lon_lim,
            &self.trim.lon,
            h_c,
            va_c,
            m.h,
            m.va,
            m.theta,
            m.q,
            dt,
        );
        ApOutput {
            inputs: crate::state::Inputs {
                delta_e: lon.delta_e,
                delta_a,
                delta_r,
                delta_t: lon.delta_t,
            },
            chi_c: chi_s,
            phi_c,
            psi_c,
            theta_c: lon.theta_c,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measured(phi: f64, beta: f64) -> Measured {
        Measured {
            phi,
            theta: 0.05,
            psi: 0.0,
            p: 0.0,
            q: 0.0,
            r: 0.0,
            va: 25.0,
            beta,
            chi: 0.0,
            vg: 25.0,
            h: 150.0,
        }
    }

    /// The roll integrator's anti-windup must see the aileron as it is sent: with the
    /// moment compensation the feed-forward of a large sideslip saturates the aileron while
    /// the PD alone would not, and the integrator must then stop growing in that direction.
    #[test]
    fn roll_anti_windup_sees_the_compensated_aileron() {
        let dynm = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        let cfg = AutopilotConfig {
            moment_compensation: true,
            ..AutopilotConfig::ratc()
        };
        let mut ap = Autopilot::design(&dynm, 25.0, &DesignSpec::default(), cfg).unwrap();
        ap.gains.roll_ki = 0.5 * ap.gains.roll_kp;
        let (trim_a, max_a) = (ap.trim.delta_a, ap.delta_a_max);
        // beta 0.8 rad: the dihedral cancellation alone asks for more than the aileron
        // limit; a bank error of -0.05 rad drives the integral the same way.
        for _ in 0..2000 {
            let out = ap.update(0.0, 150.0, 25.0, &measured(-0.05, 0.8), 0.01);
            assert_eq!(out.inputs.delta_a.abs(), max_a);
        }
        // Sideslip gone, wings level: a wound-up integral would hold the aileron hard over.
        let out = ap.update(0.0, 150.0, 25.0, &measured(0.0, 0.0), 0.01);
        assert!(
            (out.inputs.delta_a - trim_a).abs() < 0.02,
            "aileron {} against trim {trim_a}",
            out.inputs.delta_a
        );
    }
}
