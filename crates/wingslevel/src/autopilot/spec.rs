//! What defines an autopilot before the aircraft is known ([`AutopilotSpec`]): the lateral
//! scheme and its options, the design targets or explicit gains, the survey supervisor,
//! and the display name these give. [`Autopilot::design_spec`] builds it for an aircraft.
//! The Python binding only converts arguments into one.

use super::{AotcRudder, Autopilot, AutopilotConfig, Gains, SurveyConfig};
use crate::design::{DesignSpec, synthesize_at};
use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::trim::trim;

impl AotcRudder {
    /// From its name: "yaw_damper" or "sideslip_hold" (an error naming `aotc_rudder`).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "yaw_damper" => Ok(AotcRudder::YawDamper),
            "sideslip_hold" => Ok(AotcRudder::SideslipHold),
            other => Err(Error::argument(
                "aotc_rudder",
                format!("{other:?}"),
                "'yaw_damper' or 'sideslip_hold'",
            )),
        }
    }
}

/// An autopilot before the aircraft is known: settings, design targets, explicit gains (or
/// none: synthesised from `design` at the airspeed it is built for), the roll integrator
/// and the survey supervisor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutopilotSpec {
    /// Settings other than gains.
    pub config: AutopilotConfig,
    /// Design targets (used when `gains` is `None`).
    pub design: DesignSpec,
    /// Explicit gains (every loop left out is zero), or `None` to synthesise them.
    pub gains: Option<Gains>,
    /// Roll integrator gain added to synthesised gains (already merged into `gains`).
    pub roll_ki: f64,
    /// The survey supervisor's settings (the survey-aware scheme), if any.
    pub survey: Option<SurveyConfig>,
}

impl AutopilotSpec {
    /// A checked specification. `roll_ki` is added to the synthesised gains, or merged into
    /// explicit `gains` (a nonzero `roll_ki` in both must agree). Errors name the option.
    pub fn new(
        config: AutopilotConfig,
        design: DesignSpec,
        gains: Option<Gains>,
        roll_ki: f64,
    ) -> Result<Self> {
        config.validate()?;
        design.validate()?;
        if !roll_ki.is_finite() {
            return Err(Error::argument("roll_ki", roll_ki, "a finite gain"));
        }
        let mut gains = gains;
        if let Some(g) = gains.as_mut() {
            g.validate()?;
            if roll_ki != 0.0 {
                if g.roll_ki != 0.0 && g.roll_ki != roll_ki {
                    return Err(Error::argument(
                        "roll_ki",
                        roll_ki,
                        &format!(
                            "the value of `gains`['roll_ki'] = {} (it disagrees); give it once",
                            g.roll_ki
                        ),
                    ));
                }
                g.roll_ki = roll_ki;
            }
        }
        Ok(AutopilotSpec {
            config,
            design,
            gains,
            roll_ki,
            survey: None,
        })
    }

    /// The survey-aware scheme on this specification (checked).
    pub fn with_survey(mut self, survey: SurveyConfig) -> Result<Self> {
        survey.validate()?;
        self.survey = Some(survey);
        Ok(self)
    }

    /// The display name: "AOTC", "RATC" or "blended(kappa=...)", followed by the options
    /// beyond the paper in parentheses (so flights with and without them are told apart in
    /// tables and plot legends); the survey-aware scheme is "survey (RATC on imaging lines,
    /// ...)".
    pub fn default_name(&self) -> String {
        let c = &self.config;
        if self.survey.is_some() {
            let opts = if c.course_compensation {
                "course compensation"
            } else {
                "paper's heading command"
            };
            return format!("survey (RATC on imaging lines, {opts})");
        }
        let base = if c.kappa == 0.0 {
            "AOTC".to_string()
        } else if c.kappa == 1.0 {
            "RATC".to_string()
        } else {
            format!("blended(kappa={})", c.kappa)
        };
        let options: Vec<&str> = [
            (c.slew.is_some(), "slewing"),
            (c.course_compensation, "course compensation"),
            (c.moment_compensation, "moment compensation"),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, label)| *label)
        .collect();
        if options.is_empty() {
            base
        } else {
            format!("{base} ({})", options.join(", "))
        }
    }
}

impl Autopilot {
    /// The autopilot of `spec` for the aircraft of `dynm` at airspeed `va`: trimmed there
    /// (straight and level), with the explicit gains or gains synthesised from the design
    /// targets (plus `roll_ki`), and the survey supervisor if any.
    pub fn design_spec(dynm: &Dynamics, va: f64, spec: &AutopilotSpec) -> Result<Self> {
        let (t, gains) = match spec.gains {
            Some(g) => (trim(dynm, va, 0.0, f64::INFINITY)?, g),
            None => {
                let (t, lin, gs) = synthesize_at(dynm, va, &spec.design)?;
                let mut g = Gains::from_design(&gs, lin.a_psi2);
                g.roll_ki = spec.roll_ki;
                (t, g)
            }
        };
        let ap = Autopilot::new(gains, spec.config, dynm.params(), &t)?;
        match spec.survey {
            Some(c) => ap.with_survey(c),
            None => Ok(ap),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::autopilot::SlewConfig;
    use crate::params::AircraftParams;

    /// The names the paper uses, and the options listed in order.
    #[test]
    fn names_follow_the_scheme_and_options() {
        let d = DesignSpec::default();
        let name = |c: AutopilotConfig| AutopilotSpec::new(c, d, None, 0.0).unwrap().default_name();
        assert_eq!(name(AutopilotConfig::aotc()), "AOTC");
        assert_eq!(name(AutopilotConfig::ratc()), "RATC");
        assert_eq!(
            name(AutopilotConfig::blended(0.5).unwrap()),
            "blended(kappa=0.5)"
        );
        let mut c = AutopilotConfig::ratc();
        c.slew = Some(SlewConfig::new(0.3, 0.0).unwrap());
        c.moment_compensation = true;
        assert_eq!(name(c), "RATC (slewing, moment compensation)");
        let s = AutopilotSpec::new(AutopilotConfig::ratc(), d, None, 0.0)
            .unwrap()
            .with_survey(SurveyConfig::default())
            .unwrap();
        assert_eq!(
            s.default_name(),
            "survey (RATC on imaging lines, paper's heading command)"
        );
    }

    /// Synthesised gains equal `Autopilot::design`'s plus `roll_ki`; explicit gains are
    /// flown as given, and a disagreeing `roll_ki` is refused by name.
    #[test]
    fn gains_are_synthesised_or_explicit() {
        let dynm = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        let d = DesignSpec::default();
        let cfg = AutopilotConfig::ratc();
        let plain = Autopilot::design(&dynm, 25.0, &d, cfg).unwrap();
        let spec = AutopilotSpec::new(cfg, d, None, 0.1).unwrap();
        let ap = Autopilot::design_spec(&dynm, 25.0, &spec).unwrap();
        let mut want = *plain.gains();
        want.roll_ki = 0.1;
        assert_eq!(ap.gains(), &want);
        let g = Gains {
            roll_kp: 1.0,
            ..Gains::default()
        };
        let spec = AutopilotSpec::new(cfg, d, Some(g), 0.2).unwrap();
        let ap = Autopilot::design_spec(&dynm, 25.0, &spec).unwrap();
        assert_eq!(ap.gains().roll_kp, 1.0);
        assert_eq!(ap.gains().roll_ki, 0.2);
        assert_eq!(ap.gains().course_kp, 0.0);
        let g = Gains {
            roll_ki: 0.3,
            ..Gains::default()
        };
        let e = AutopilotSpec::new(cfg, d, Some(g), 0.2).unwrap_err();
        assert!(e.to_string().contains("roll_ki"), "{e}");
        assert!(
            AotcRudder::from_name("x")
                .unwrap_err()
                .to_string()
                .contains("aotc_rudder")
        );
    }

    /// A specification is checked when it is made, not when it is first designed: design
    /// targets `synthesize` would refuse are refused by name here too.
    #[test]
    fn design_targets_are_checked_when_the_spec_is_made() {
        let cfg = AutopilotConfig::aotc();
        let base = DesignSpec::default();
        let d = DesignSpec { w_chi: 0.5, ..base };
        let e = AutopilotSpec::new(cfg, d, None, 0.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`w_chi` = 0.5"), "{e}");
        let d = DesignSpec {
            altitude_zeta: -1.0,
            ..base
        };
        let e = AutopilotSpec::new(cfg, d, None, 0.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`zeta` = -1"), "{e}");
        let d = DesignSpec {
            w_h: f64::NAN,
            ..base
        };
        assert!(AutopilotSpec::new(cfg, d, None, 0.0).is_err());
        assert!(DesignSpec::default().validate().is_ok());
    }
}
