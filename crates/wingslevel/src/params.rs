//! Aircraft parameter sets: the TOML schema, validation and the built-in presets.
//!
//! A parameter file has one table per group (`mass`, `geometry`, `air`, `lift`, `drag`,
//! `pitch`, `stall`, `side_force`, `roll`, `yaw`, `propulsion`, `limits`), SI units and
//! angles in radians. Unknown keys and missing keys are refused with the key's name;
//! physically impossible values are refused by [`AircraftParams::validate`].

use crate::error::{Error, Result};
use nalgebra::{Matrix3, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// Gravitational acceleration of every preset, m/s^2 (Beard & McLain's value).
pub const G_DEFAULT: f64 = 9.81;

/// Mass and inertia (kg, kg m^2). The tensor is
/// `[[jx, -jxy, -jxz], [-jxy, jy, -jyz], [-jxz, -jyz, jz]]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mass {
    /// Mass, kg.
    pub m: f64,
    /// Moment of inertia about body x, kg m^2.
    pub jx: f64,
    /// Moment of inertia about body y, kg m^2.
    pub jy: f64,
    /// Moment of inertia about body z, kg m^2.
    pub jz: f64,
    /// Product of inertia xy, kg m^2.
    pub jxy: f64,
    /// Product of inertia xz, kg m^2.
    pub jxz: f64,
    /// Product of inertia yz, kg m^2.
    pub jyz: f64,
}

/// Wing geometry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Wing area, m^2.
    pub s: f64,
    /// Wing span, m.
    pub b: f64,
    /// Mean aerodynamic chord, m.
    pub c: f64,
}

/// Atmosphere and gravity, plus the Oswald efficiency of the drag polar.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Air {
    /// Air density, kg/m^3.
    pub rho: f64,
    /// Gravitational acceleration, m/s^2.
    pub g: f64,
    /// Oswald efficiency factor.
    pub e: f64,
}

/// Lift coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lift {
    /// Lift at zero angle of attack.
    pub c_l_0: f64,
    /// Lift slope, 1/rad.
    pub c_l_alpha: f64,
    /// Lift due to pitch rate (per c q / 2Va).
    pub c_l_q: f64,
    /// Lift due to elevator, 1/rad.
    pub c_l_delta_e: f64,
}

/// Drag coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drag {
    /// Parasitic drag of the polar `C_D = C_D_p + C_L^2 / (pi e AR)`.
    pub c_d_p: f64,
    /// Drag due to pitch rate.
    pub c_d_q: f64,
    /// Drag due to elevator, 1/rad.
    pub c_d_delta_e: f64,
    /// Linear-drag intercept used only by the airspeed model `a_V1`.
    pub c_d_0: f64,
    /// Linear-drag slope used only by the airspeed model `a_V1`.
    pub c_d_alpha: f64,
}

/// Pitching-moment coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pitch {
    /// Pitching moment at zero alpha.
    pub c_m_0: f64,
    /// Pitch stiffness, 1/rad.
    pub c_m_alpha: f64,
    /// Pitch damping.
    pub c_m_q: f64,
    /// Elevator effectiveness, 1/rad.
    pub c_m_delta_e: f64,
}

/// Stall blending (sigmoid) parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stall {
    /// Transition rate of the sigmoid, 1/rad.
    pub m: f64,
    /// Stall angle of attack, rad.
    pub alpha0: f64,
}

/// Side-force coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideForce {
    /// Side force at zero sideslip.
    pub c_y_0: f64,
    /// Side force due to sideslip, 1/rad.
    pub c_y_beta: f64,
    /// Side force due to roll rate.
    pub c_y_p: f64,
    /// Side force due to yaw rate.
    pub c_y_r: f64,
    /// Side force due to aileron, 1/rad.
    pub c_y_delta_a: f64,
    /// Side force due to rudder, 1/rad.
    pub c_y_delta_r: f64,
}

/// Rolling-moment coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Roll {
    /// Rolling moment at zero sideslip.
    pub c_ell_0: f64,
    /// Dihedral effect, 1/rad.
    pub c_ell_beta: f64,
    /// Roll damping.
    pub c_ell_p: f64,
    /// Roll due to yaw rate.
    pub c_ell_r: f64,
    /// Aileron effectiveness, 1/rad.
    pub c_ell_delta_a: f64,
    /// Roll due to rudder, 1/rad.
    pub c_ell_delta_r: f64,
}

/// Yawing-moment coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Yaw {
    /// Yawing moment at zero sideslip.
    pub c_n_0: f64,
    /// Weathercock stability, 1/rad.
    pub c_n_beta: f64,
    /// Yaw due to roll rate.
    pub c_n_p: f64,
    /// Yaw damping.
    pub c_n_r: f64,
    /// Adverse yaw of the aileron, 1/rad.
    pub c_n_delta_a: f64,
    /// Rudder effectiveness, 1/rad.
    pub c_n_delta_r: f64,
}

/// Propulsion model, tagged by `model` in the TOML table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Propulsion {
    /// The book's second-edition motor and propeller model.
    Motor {
        /// Propeller diameter, m.
        d_prop: f64,
        /// Thrust coefficient polynomial in advance ratio J: c_t0 + c_t1 J + c_t2 J^2.
        c_t0: f64,
        /// Linear term of C_T(J).
        c_t1: f64,
        /// Quadratic term of C_T(J).
        c_t2: f64,
        /// Torque coefficient polynomial: c_q0 + c_q1 J + c_q2 J^2.
        c_q0: f64,
        /// Linear term of C_Q(J).
        c_q1: f64,
        /// Quadratic term of C_Q(J).
        c_q2: f64,
        /// Motor speed constant, V s/rad.
        kv: f64,
        /// Motor torque constant, N m/A.
        kq: f64,
        /// Motor winding resistance, ohm.
        r_motor: f64,
        /// No-load current, A.
        i0: f64,
        /// Battery voltage at full throttle, V.
        v_max: f64,
    },
    /// The book's first-edition model `T = 0.5 rho S_prop C_prop ((k_motor dt)^2 - Va^2)`,
    /// with propeller torque `-k_tp (k_omega dt)^2`.
    Simple {
        /// Propeller disc area, m^2.
        s_prop: f64,
        /// Propeller efficiency coefficient.
        c_prop: f64,
        /// Motor constant, m/s.
        k_motor: f64,
        /// Propeller torque constant.
        k_tp: f64,
        /// Propeller speed constant.
        k_omega: f64,
    },
}

/// Control-surface limits (rad). Commands beyond these are clipped by the autopilots.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Elevator travel, rad (symmetric).
    pub delta_e_max: f64,
    /// Aileron travel, rad (symmetric).
    pub delta_a_max: f64,
    /// Rudder travel, rad (symmetric).
    pub delta_r_max: f64,
}

/// A complete aircraft parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftParams {
    /// Name of the set (a preset name or a user label).
    pub name: String,
    /// Mass and inertia.
    pub mass: Mass,
    /// Geometry.
    pub geometry: Geometry,
    /// Atmosphere.
    pub air: Air,
    /// Lift.
    pub lift: Lift,
    /// Drag.
    pub drag: Drag,
    /// Pitching moment.
    pub pitch: Pitch,
    /// Stall model.
    pub stall: Stall,
    /// Side force.
    pub side_force: SideForce,
    /// Rolling moment.
    pub roll: Roll,
    /// Yawing moment.
    pub yaw: Yaw,
    /// Propulsion.
    pub propulsion: Propulsion,
    /// Surface limits.
    pub limits: Limits,
}

/// Names of the built-in presets.
pub const PRESETS: &[&str] = &["aerosonde", "aerosonde_weak_sideforce"];

impl AircraftParams {
    /// The Aerosonde of Beard & McLain's current reference simulator (2nd-edition
    /// propulsion model).
    pub fn aerosonde() -> Self {
        AircraftParams {
            name: "aerosonde".into(),
            mass: Mass {
                m: 11.0,
                jx: 0.8244,
                jy: 1.135,
                jz: 1.759,
                jxy: 0.0,
                jxz: 0.1204,
                jyz: 0.0,
            },
            geometry: Geometry {
                s: 0.55,
                b: 2.8956,
                c: 0.18994,
            },
            air: Air {
                rho: 1.2682,
                g: G_DEFAULT,
                e: 0.9,
            },
            lift: Lift {
                c_l_0: 0.23,
                c_l_alpha: 5.61,
                c_l_q: 7.95,
                c_l_delta_e: 0.13,
            },
            drag: Drag {
                c_d_p: 0.0,
                c_d_q: 0.0,
                c_d_delta_e: 0.0135,
                c_d_0: 0.043,
                c_d_alpha: 0.03,
            },
            pitch: Pitch {
                c_m_0: 0.0135,
                c_m_alpha: -2.74,
                c_m_q: -38.21,
                c_m_delta_e: -0.99,
            },
            stall: Stall {
                m: 50.0,
                alpha0: 0.47,
            },
            side_force: SideForce {
                c_y_0: 0.0,
                c_y_beta: -0.98,
                c_y_p: 0.0,
                c_y_r: 0.0,
                c_y_delta_a: 0.075,
                c_y_delta_r: 0.19,
            },
            roll: Roll {
                c_ell_0: 0.0,
                c_ell_beta: -0.13,
                c_ell_p: -0.51,
                c_ell_r: 0.25,
                c_ell_delta_a: 0.17,
                c_ell_delta_r: 0.0024,
            },
            yaw: Yaw {
                c_n_0: 0.0,
                c_n_beta: 0.073,
                c_n_p: 0.069,
                c_n_r: -0.095,
                c_n_delta_a: -0.011,
                c_n_delta_r: -0.069,
            },
            propulsion: Propulsion::Motor {
                d_prop: 0.508,
                c_t0: 0.09357,
                c_t1: -0.06044,
                c_t2: -0.1079,
                c_q0: 0.005230,
                c_q1: 0.004970,
                c_q2: -0.01664,
                kv: 60.0 / (2.0 * std::f64::consts::PI * 145.0),
                kq: 60.0 / (2.0 * std::f64::consts::PI * 145.0),
                r_motor: 0.042,
                i0: 1.5,
                v_max: 44.4,
            },
            limits: Limits {
                delta_e_max: 30f64.to_radians(),
                delta_a_max: 30f64.to_radians(),
                delta_r_max: 30f64.to_radians(),
            },
        }
    }

    /// The Aerosonde with every side-force coefficient scaled by 0.3: the stand-in for the
    /// paper's flight airframe (the Minion), whose side force was much smaller.
    pub fn aerosonde_weak_sideforce() -> Self {
        let mut p = Self::aerosonde();
        p.name = "aerosonde_weak_sideforce".into();
        let sf = &mut p.side_force;
        for c in [
            &mut sf.c_y_0,
            &mut sf.c_y_beta,
            &mut sf.c_y_p,
            &mut sf.c_y_r,
            &mut sf.c_y_delta_a,
            &mut sf.c_y_delta_r,
        ] {
            *c *= 0.3;
        }
        p
    }

    /// A built-in preset by name (see [`PRESETS`]).
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "aerosonde" => Ok(Self::aerosonde()),
            "aerosonde_weak_sideforce" => Ok(Self::aerosonde_weak_sideforce()),
            _ => Err(Error::UnknownPreset {
                name: name.to_string(),
                known: PRESETS.join(", "),
            }),
        }
    }

    /// Parse and validate a TOML parameter file.
    pub fn from_toml(text: &str) -> Result<Self> {
        let p: AircraftParams =
            toml::from_str(text).map_err(|e| Error::ParameterFile(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// Serialise to TOML text (round-trips through [`AircraftParams::from_toml`]).
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::ParameterFile(e.to_string()))
    }

    /// The inertia tensor `J` in body axes.
    pub fn inertia(&self) -> Matrix3<f64> {
        let m = &self.mass;
        Matrix3::new(
            m.jx, -m.jxy, -m.jxz, //
            -m.jxy, m.jy, -m.jyz, //
            -m.jxz, -m.jyz, m.jz,
        )
    }

    /// Aspect ratio `b^2 / S`.
    pub fn aspect_ratio(&self) -> f64 {
        self.geometry.b * self.geometry.b / self.geometry.s
    }

    /// Refuse impossible or non-finite values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        let finite = |name: &str, v: f64| -> Result<()> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::parameter(name, format!("must be finite, got {v}")))
            }
        };
        let positive = |name: &str, v: f64| -> Result<()> {
            finite(name, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(Error::parameter(name, format!("must be > 0, got {v}")))
            }
        };
        // Every number must be finite: walk the flattened table.
        for (k, v) in self.flat()? {
            finite(&k, v)?;
        }
        positive("mass.m", self.mass.m)?;
        positive("mass.jx", self.mass.jx)?;
        positive("mass.jy", self.mass.jy)?;
        positive("mass.jz", self.mass.jz)?;
        let eig = SymmetricEigen::new(self.inertia()).eigenvalues;
        if eig.iter().any(|&l| l <= 0.0) {
            return Err(Error::parameter(
                "mass",
                format!(
                    "the inertia tensor must be positive definite; its eigenvalues are {:.6}, {:.6}, {:.6}",
                    eig[0], eig[1], eig[2]
                ),
            ));
        }
        // Principal moments of a rigid body obey the triangle inequality.
        let mut e = [eig[0], eig[1], eig[2]];
        e.sort_by(|a, b| a.total_cmp(b));
        if e[0] + e[1] < e[2] * (1.0 - 1e-12) {
            return Err(Error::parameter(
                "mass",
                format!(
                    "principal moments {:.6}, {:.6}, {:.6} violate the triangle inequality of a rigid body",
                    e[0], e[1], e[2]
                ),
            ));
        }
        positive("geometry.s", self.geometry.s)?;
        positive("geometry.b", self.geometry.b)?;
        positive("geometry.c", self.geometry.c)?;
        positive("air.rho", self.air.rho)?;
        positive("air.g", self.air.g)?;
        positive("air.e", self.air.e)?;
        if self.air.e > 1.0 {
            return Err(Error::parameter(
                "air.e",
                format!("Oswald efficiency must be in (0, 1], got {}", self.air.e),
            ));
        }
        positive("stall.m", self.stall.m)?;
        if !(self.stall.alpha0 > 0.0 && self.stall.alpha0 < std::f64::consts::FRAC_PI_2) {
            return Err(Error::parameter(
                "stall.alpha0",
                format!("must be in (0, pi/2), got {}", self.stall.alpha0),
            ));
        }
        // sigma(alpha) evaluates exp(M (|alpha| + alpha0)) for |alpha| <= pi: keep it finite.
        let stall_arg = self.stall.m * (std::f64::consts::PI + self.stall.alpha0);
        if stall_arg > 700.0 {
            return Err(Error::parameter(
                "stall.m",
                format!(
                    "stall.m * (pi + stall.alpha0) must be at most 700 (the blend's exponential \
                     overflows beyond), got {stall_arg}"
                ),
            ));
        }
        if self.drag.c_d_p < 0.0 {
            return Err(Error::parameter(
                "drag.c_d_p",
                format!("must be >= 0, got {}", self.drag.c_d_p),
            ));
        }
        for (name, v) in [
            ("limits.delta_e_max", self.limits.delta_e_max),
            ("limits.delta_a_max", self.limits.delta_a_max),
            ("limits.delta_r_max", self.limits.delta_r_max),
        ] {
            if !(v > 0.0 && v <= std::f64::consts::FRAC_PI_2) {
                return Err(Error::parameter(
                    name,
                    format!("must be in (0, pi/2], got {v}"),
                ));
            }
        }
        match self.propulsion {
            Propulsion::Motor {
                d_prop,
                kv,
                kq,
                r_motor,
                i0,
                v_max,
                c_q0,
                ..
            } => {
                positive("propulsion.d_prop", d_prop)?;
                positive("propulsion.kv", kv)?;
                positive("propulsion.kq", kq)?;
                positive("propulsion.r_motor", r_motor)?;
                positive("propulsion.v_max", v_max)?;
                positive("propulsion.c_q0", c_q0)?;
                if i0 < 0.0 {
                    return Err(Error::parameter(
                        "propulsion.i0",
                        format!("must be >= 0, got {i0}"),
                    ));
                }
            }
            Propulsion::Simple {
                s_prop,
                c_prop,
                k_motor,
                ..
            } => {
                positive("propulsion.s_prop", s_prop)?;
                positive("propulsion.c_prop", c_prop)?;
                positive("propulsion.k_motor", k_motor)?;
            }
        }
        Ok(())
    }

    /// Every numeric parameter as (`group.key`, value), in file order.
    pub fn flat(&self) -> Result<Vec<(String, f64)>> {
        let value = toml::Value::try_from(self).map_err(|e| Error::ParameterFile(e.to_string()))?;
        let mut out = Vec::new();
        if let toml::Value::Table(t) = value {
            for (group, v) in t {
                if let toml::Value::Table(inner) = v {
                    for (k, x) in inner {
                        let num = match x {
                            toml::Value::Float(f) => Some(f),
                            toml::Value::Integer(i) => Some(i as f64),
                            _ => None,
                        };
                        if let Some(f) = num {
                            out.push((format!("{group}.{k}"), f));
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_round_trip_through_toml() {
        for name in PRESETS {
            let p = AircraftParams::preset(name).unwrap();
            let text = p.to_toml().unwrap();
            let q = AircraftParams::from_toml(&text).unwrap();
            assert_eq!(p, q, "{name}");
        }
    }

    #[test]
    fn weak_sideforce_scales_only_side_force() {
        let a = AircraftParams::aerosonde();
        let w = AircraftParams::aerosonde_weak_sideforce();
        assert!((w.side_force.c_y_beta - 0.3 * a.side_force.c_y_beta).abs() < 1e-15);
        assert!((w.side_force.c_y_delta_r - 0.3 * a.side_force.c_y_delta_r).abs() < 1e-15);
        assert_eq!(a.roll, w.roll);
        assert_eq!(a.yaw, w.yaw);
    }

    fn edit(f: impl Fn(&str) -> String) -> Result<AircraftParams> {
        let text = AircraftParams::aerosonde().to_toml().unwrap();
        AircraftParams::from_toml(&f(&text))
    }

    #[test]
    fn stall_steepness_that_overflows_the_blend_is_refused() {
        let mut p = AircraftParams::aerosonde();
        p.stall.m = 250.0; // 250 (pi + 0.47) = 903 > 700
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("stall.m") && e.contains("700"), "{e}");
        p.stall.m = 150.0; // 541: finite everywhere
        p.validate().unwrap();
        let sigma = crate::dynamics::aero::stall_sigma(&p, std::f64::consts::PI);
        assert!(sigma.is_finite() && (sigma - 1.0).abs() < 1e-12, "{sigma}");
    }

    #[test]
    fn unknown_key_is_named() {
        let e = edit(|t| t.replace("[mass]\n", "[mass]\nwingspan = 3.0\n")).unwrap_err();
        assert!(e.to_string().contains("wingspan"), "{e}");
    }

    #[test]
    fn missing_key_is_named() {
        let e = edit(|t| t.replace("c_l_alpha = 5.61\n", "")).unwrap_err();
        assert!(e.to_string().contains("c_l_alpha"), "{e}");
    }

    #[test]
    fn impossible_values_are_refused() {
        let e = edit(|t| t.replace("m = 11.0", "m = -1.0")).unwrap_err();
        assert!(
            matches!(e, Error::Parameter { ref name, .. } if name == "mass.m"),
            "{e}"
        );
        let e = edit(|t| t.replace("jxz = 0.1204", "jxz = 5.0")).unwrap_err();
        assert!(e.to_string().contains("positive definite"), "{e}");
        let e = edit(|t| t.replace("rho = 1.2682", "rho = 0.0")).unwrap_err();
        assert!(e.to_string().contains("air.rho"), "{e}");
        let e = edit(|t| t.replace("s = 0.55", "s = -0.55")).unwrap_err();
        assert!(e.to_string().contains("geometry.s"), "{e}");
        let e = edit(|t| t.replace("jz = 1.759", "jz = 4.0")).unwrap_err();
        assert!(e.to_string().contains("triangle"), "{e}");
        let e = edit(|t| t.replace("model = \"motor\"", "model = \"jet\"")).unwrap_err();
        assert!(e.to_string().contains("jet"), "{e}");
        let e = edit(|t| t.replace("e = 0.9", "e = nan")).unwrap_err();
        assert!(e.to_string().contains("air.e"), "{e}");
    }

    #[test]
    fn unknown_preset_lists_known_ones() {
        let e = AircraftParams::preset("cessna").unwrap_err();
        assert!(e.to_string().contains("aerosonde_weak_sideforce"), "{e}");
    }
}
