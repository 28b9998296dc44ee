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
pub(crate) mod law;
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

use crate::design::DesignSpec;
use crate::dynamics::{AirData, Dynamics};
use crate::error::{Error, Result};
use crate::lane::lanes_of;
use crate::params::AircraftParams;
use crate::state::{self, State};
use crate::trim::Trim;
use law::{Heading, LawSettings, LawState};
use longitudinal::{LonLimits, LonTrim};
use nalgebra::Vector3;
use pid::sat;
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

/// The measurements the autopilot uses (of one aircraft, or lanes of a group's).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measured<L = f64> {
    /// Bank, rad.
    pub phi: L,
    /// Pitch, rad.
    pub theta: L,
    /// Heading, rad.
    pub psi: L,
    /// Body rates, rad/s.
    pub p: L,
    /// Pitch rate.
    pub q: L,
    /// Yaw rate.
    pub r: L,
    /// Airspeed, m/s.
    pub va: L,
    /// Sideslip, rad.
    pub beta: L,
    /// Course over ground, rad.
    pub chi: L,
    /// Ground speed, m/s.
    pub vg: L,
    /// Altitude, m (positive up).
    pub h: L,
}

lanes_of!(Measured {
    phi,
    theta,
    psi,
    p,
    q,
    r,
    va,
    beta,
    chi,
    vg,
    h,
});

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

/// A lateral + longitudinal autopilot with its integrator and filter states.
#[derive(Debug, Clone)]
pub struct Autopilot {
    cfg: AutopilotConfig,
    /// Gains, limits, trim and switches in the form the law reads ([`law`]).
    law: LawSettings,
    /// Integrator, filter and slew states.
    state: LawState,
    /// The survey supervisor setting `kappa` each step (`None`: `cfg.kappa` throughout).
    survey: Option<Box<Supervisor>>,
    /// Active segment index and whether it is an imaging line (set by the simulator).
    segment: (usize, bool),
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
        let compensation = if cfg.moment_compensation {
            Some(MomentCompensation::new(params)?)
        } else {
            None
        };
        let law = LawSettings::new(
            &gains,
            &cfg,
            LonLimits {
                theta_max: cfg.theta_max,
                delta_e_max: params.limits.delta_e_max,
            },
            LonTrim {
                theta: trim.theta,
                delta_e: trim.inputs.delta_e,
                delta_t: trim.inputs.delta_t,
            },
            (params.limits.delta_a_max, params.limits.delta_r_max),
            (trim.inputs.delta_a, trim.inputs.delta_r),
            compensation,
        );
        Ok(Autopilot {
            cfg,
            law,
            state: LawState::zero(trim.inputs.delta_r),
            survey: None,
            segment: (0, false),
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

    /// Trim at `va` (straight and level), linearise, synthesise every loop from `spec`:
    /// [`Autopilot::design_spec`] of the specification with these targets and settings
    /// (no explicit gains, no roll integrator, no survey supervisor).
    pub fn design(
        dynm: &Dynamics,
        va: f64,
        spec: &DesignSpec,
        cfg: AutopilotConfig,
    ) -> Result<Self> {
        Self::design_spec(dynm, va, &AutopilotSpec::new(cfg, *spec, None, 0.0)?)
    }

    /// The gains in use.
    pub fn gains(&self) -> &Gains {
        &self.law.gains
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
        self.law.gains = gains;
        Ok(())
    }

    /// Take the integrator, washout, longitudinal and slew states of `other`, so a switch
    /// from `other` to this autopilot in flight continues its controller states (bumpless
    /// where the gains match; a loop this autopilot does not use ignores its state).
    pub fn carry_states_from(&mut self, other: &Autopilot) {
        self.state = LawState {
            last_delta_r: self.state.last_delta_r,
            ..other.state
        };
    }

    /// Zero every integrator and filter (start of a new run).
    pub fn reset(&mut self) {
        self.state = LawState::zero(self.law.trim_delta_r);
        if let Some(s) = &mut self.survey {
            s.reset();
        }
    }

    /// The law's settings and states (read by the closed-loop groups, [`law`]).
    #[inline]
    pub(crate) fn law(&self) -> (&LawSettings, &LawState) {
        (&self.law, &self.state)
    }

    /// Replace the law's states (written back by the closed-loop groups).
    #[inline]
    pub(crate) fn set_law_state(&mut self, state: LawState) {
        self.state = state;
    }

    /// Whether a survey supervisor sets the rudder share ([`Autopilot::supervise`]).
    #[inline]
    pub(crate) fn is_supervised(&self) -> bool {
        self.survey.is_some()
    }

    /// The rudder share of this update, between the law's [`law::head`] and [`law::tail`]:
    /// `cfg.kappa`, or the survey supervisor's, which at a hand-over to AOTC also starts
    /// the receiving loops from the current state in `st` (the law's states of this
    /// update).
    #[inline]
    pub(crate) fn supervise(
        &mut self,
        st: &mut LawState,
        heading: &Heading,
        beta: f64,
        dt: f64,
    ) -> f64 {
        match &mut self.survey {
            None => self.cfg.kappa,
            Some(sup) => {
                let (law, cfg, segment) = (&self.law, &self.cfg, self.segment);
                Self::supervised(sup, law, cfg, segment, st, heading, beta, dt)
            }
        }
    }

    /// [`Autopilot::supervise`] with a supervisor, from the autopilot's parts.
    #[allow(clippy::too_many_arguments)]
    fn supervised(
        sup: &mut Supervisor,
        law: &LawSettings,
        cfg: &AutopilotConfig,
        segment: (usize, bool),
        st: &mut LawState,
        heading: &Heading,
        beta: f64,
        dt: f64,
    ) -> f64 {
        let inp = SurveyInputs {
            segment: segment.0,
            imaging_line: segment.1,
            heading_error: heading.heading_error,
            beta,
            rudder_share: st.last_delta_r.abs() / law.delta_r_max,
        };
        if sup.update(&inp, dt) == Handover::ToAotc {
            // The receiving loops start from the current state: no bank to hold (wings
            // level), and the sideslip hold takes the rudder RATC held.
            st.course_int.reset();
            let g = &law.gains;
            if cfg.aotc_rudder == AotcRudder::SideslipHold && g.sideslip_ki != 0.0 {
                let lim = law.delta_r_max / g.sideslip_ki.abs();
                let offset = st.last_delta_r - law.trim_delta_r + g.sideslip_kp * beta;
                st.beta_int.value = sat(offset / g.sideslip_ki, lim);
            }
        }
        sup.kappa
    }

    /// One update: course `chi_c` (rad), altitude `h_c` (m, up) and airspeed `va_c` commands.
    #[inline]
    pub fn update(&mut self, chi_c: f64, h_c: f64, va_c: f64, m: &Measured, dt: f64) -> ApOutput {
        let (law, st) = (&self.law, &mut self.state);
        let heading = law::head(law, st, m, chi_c, dt);
        let kappa = match &mut self.survey {
            None => self.cfg.kappa,
            Some(sup) => {
                let (cfg, segment) = (&self.cfg, self.segment);
                Self::supervised(sup, law, cfg, segment, st, &heading, m.beta, dt)
            }
        };
        law::tail(law, st, m, &heading, kappa, h_c, va_c, dt).into()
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
        let roll_ki = 0.5 * ap.gains().roll_kp;
        ap.set_gains(Gains {
            roll_ki,
            ..*ap.gains()
        })
        .unwrap();
        let (trim_a, max_a) = (ap.law.trim_delta_a, ap.law.delta_a_max);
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
