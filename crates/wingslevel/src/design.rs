//! Gain synthesis for every loop, in closed form from the linear models.
//!
//! Each loop is matched to a second-order design model `s^2 + 2 zeta omega_n s + omega_n^2`;
//! gains take the sign of the plant coefficient, so no sign is hard-coded. References:
//! the paper's eq:gen61c (RATC heading), Beard & McLain ch. 6 (roll, course, sideslip, pitch,
//! altitude, airspeed).

use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::linear::LinearModel;
use crate::trim::{Trim, trim};
use nalgebra::Complex;

/// A second-order design target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSpec {
    /// Natural frequency, rad/s.
    pub omega_n: f64,
    /// Damping ratio.
    pub zeta: f64,
}

impl LoopSpec {
    /// A spec after checking `omega_n > 0` and `zeta > 0` (both finite).
    pub fn new(omega_n: f64, zeta: f64) -> Result<Self> {
        if !(omega_n.is_finite() && omega_n > 0.0) {
            return Err(Error::argument(
                "omega_n",
                omega_n,
                "a natural frequency > 0 rad/s",
            ));
        }
        if !(zeta.is_finite() && zeta > 0.0 && zeta <= 10.0) {
            return Err(Error::argument("zeta", zeta, "a damping ratio in (0, 10]"));
        }
        Ok(LoopSpec { omega_n, zeta })
    }

    /// The two designed closed-loop poles.
    pub fn poles(&self) -> [Complex<f64>; 2] {
        second_order_poles(self.omega_n, self.zeta)
    }
}

/// Roots of `s^2 + 2 zeta wn s + wn^2`.
pub fn second_order_poles(omega_n: f64, zeta: f64) -> [Complex<f64>; 2] {
    let re = -zeta * omega_n;
    let disc = zeta * zeta - 1.0;
    if disc >= 0.0 {
        let d = omega_n * disc.sqrt();
        [Complex::new(re - d, 0.0), Complex::new(re + d, 0.0)]
    } else {
        let d = omega_n * (-disc).sqrt();
        [Complex::new(re, -d), Complex::new(re, d)]
    }
}

fn nonzero(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v.abs() > 1e-12 {
        Ok(v)
    } else {
        Err(Error::argument(
            name,
            v,
            "a finite, non-zero plant coefficient",
        ))
    }
}

fn finite(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::argument(name, v, "a finite number"))
    }
}

/// Proportional-derivative gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains {
    /// Proportional gain.
    pub kp: f64,
    /// Derivative (rate) gain.
    pub kd: f64,
}

/// Proportional-integral gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiGains {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain.
    pub ki: f64,
}

/// PD gains for a plant `a2 / (s (s + a1))` with the rate fed back:
/// `kp = wn^2 / a2`, `kd = (2 zeta wn - a1) / a2` (eq:gen61c).
pub fn pd_for_double_integrator(a1: f64, a2: f64, spec: LoopSpec) -> Result<PdGains> {
    let a1 = finite("a1", a1)?;
    let a2 = nonzero("a2", a2)?;
    let g = PdGains {
        kp: spec.omega_n * spec.omega_n / a2,
        kd: (2.0 * spec.zeta * spec.omega_n - a1) / a2,
    };
    finite_gains(&spec, &[("kp", g.kp), ("kd", g.kd)])?;
    Ok(g)
}

/// An error naming `omega_n` when a gain formula overflowed (huge targets or a tiny plant
/// coefficient): gains must be finite to be flown.
fn finite_gains(spec: &LoopSpec, gains: &[(&str, f64)]) -> Result<()> {
    match gains.iter().find(|(_, v)| !v.is_finite()) {
        None => Ok(()),
        Some((name, v)) => Err(Error::argument(
            "omega_n",
            spec.omega_n,
            &format!(
                "a natural frequency whose gains are finite (gain {name} = {v} with \
                 zeta = {}): lower it",
                spec.zeta
            ),
        )),
    }
}

/// An error of a loop's design within [`synthesize`], told with the loop's name.
fn in_loop(loop_name: &str) -> impl Fn(Error) -> Error + '_ {
    move |e| match e {
        Error::Argument {
            name,
            value,
            expected,
        } => Error::Synthesis(format!(
            "the {loop_name} loop: `{name}` = {value}: {expected}"
        )),
        other => other,
    }
}

/// [`finite_gains`] for a loop of [`synthesize`], the error naming the loop.
fn finite_loop(loop_name: &str, spec: &LoopSpec, gains: &[(&str, f64)]) -> Result<()> {
    finite_gains(spec, gains).map_err(|_| {
        Error::Synthesis(format!(
            "the {loop_name} loop's gains are not finite for omega_n = {:e} rad/s, zeta = {} \
             ({}): lower the loop's natural frequency",
            spec.omega_n,
            spec.zeta,
            gains
                .iter()
                .map(|(n, v)| format!("{n} = {v:e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

/// RATC heading gains of eq:gen61c: `(k_p_psi, k_d_psi)`.
pub fn ratc_gains(a_psi1: f64, a_psi2: f64, omega_n: f64, zeta: f64) -> Result<(f64, f64)> {
    let spec = LoopSpec::new(omega_n, zeta)?;
    let a1 = finite("a_psi1", a_psi1)?;
    let a2 = nonzero("a_psi2", a_psi2)?;
    let g = pd_for_double_integrator(a1, a2, spec)?;
    Ok((g.kp, g.kd))
}

/// Roll-loop gains for `phi / delta_a = a_phi2 / (s (s + a_phi1))`.
pub fn roll_gains(a_phi1: f64, a_phi2: f64, spec: LoopSpec) -> Result<PdGains> {
    let a1 = finite("a_phi1", a_phi1)?;
    let a2 = nonzero("a_phi2", a_phi2)?;
    pd_for_double_integrator(a1, a2, spec)
}

/// AOTC course PI (eq:coordTurn4, chi / phi = g / (Vg s)):
/// `kp = 2 zeta wn Vg / g`, `ki = wn^2 Vg / g`.
pub fn course_gains(vg: f64, g: f64, spec: LoopSpec) -> Result<PiGains> {
    if !(vg.is_finite() && vg > 0.0) {
        return Err(Error::argument("vg", vg, "a ground speed > 0 m/s"));
    }
    Ok(PiGains {
        kp: 2.0 * spec.zeta * spec.omega_n * vg / g,
        ki: spec.omega_n * spec.omega_n * vg / g,
    })
}

/// Sideslip hold PI for `beta / delta_r = a_beta2 / (s + a_beta1)`, with the error taken as
/// `-beta` (Beard 2nd ed.): `kp = (2 zeta wn - a_beta1) / a_beta2`, `ki = wn^2 / a_beta2`.
pub fn sideslip_gains(a_beta1: f64, a_beta2: f64, spec: LoopSpec) -> Result<PiGains> {
    let a1 = finite("a_beta1", a_beta1)?;
    let a2 = nonzero("a_beta2", a_beta2)?;
    Ok(PiGains {
        kp: (2.0 * spec.zeta * spec.omega_n - a1) / a2,
        ki: spec.omega_n * spec.omega_n / a2,
    })
}

/// Pitch PD for `theta / delta_e = a_theta3 / (s^2 + a_theta1 s + a_theta2)` and the DC gain
/// of the closed pitch loop: `(gains, K_theta_DC)`.
pub fn pitch_gains(a1: f64, a2: f64, a3: f64, spec: LoopSpec) -> Result<(PdGains, f64)> {
    let a1 = finite("a_theta1", a1)?;
    let a2 = finite("a_theta2", a2)?;
    let a3 = nonzero("a_theta3", a3)?;
    let wn = spec.omega_n;
    let kp = (wn * wn - a2) / a3;
    let kd = (2.0 * spec.zeta * wn - a1) / a3;
    let dc = kp * a3 / (a2 + kp * a3);
    Ok((PdGains { kp, kd }, dc))
}

/// Altitude-from-pitch PI: `ki = wn^2 / (K_theta_DC Va)`, `kp = 2 zeta wn / (K_theta_DC Va)`.
pub fn altitude_gains(k_theta_dc: f64, va: f64, spec: LoopSpec) -> Result<PiGains> {
    let k = nonzero("k_theta_dc", k_theta_dc)?;
    if !(va.is_finite() && va > 0.0) {
        return Err(Error::argument("va", va, "an airspeed > 0 m/s"));
    }
    Ok(PiGains {
        kp: 2.0 * spec.zeta * spec.omega_n / (k * va),
        ki: spec.omega_n * spec.omega_n / (k * va),
    })
}

/// Airspeed-from-throttle PI for `Va / delta_t = a_V2 / (s + a_V1)`:
/// `ki = wn^2 / a_V2`, `kp = (2 zeta wn - a_V1) / a_V2`.
pub fn airspeed_gains(a_v1: f64, a_v2: f64, spec: LoopSpec) -> Result<PiGains> {
    let a1 = finite("a_v1", a_v1)?;
    let a2 = nonzero("a_v2", a_v2)?;
    Ok(PiGains {
        kp: (2.0 * spec.zeta * spec.omega_n - a1) / a2,
        ki: spec.omega_n * spec.omega_n / a2,
    })
}

/// Design targets for every loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignSpec {
    /// Roll loop.
    pub roll: LoopSpec,
    /// AOTC course loop: damping; its frequency is `roll.omega_n / w_chi`.
    pub course_zeta: f64,
    /// Bandwidth separation roll / course (>= 5 recommended).
    pub w_chi: f64,
    /// RATC heading loop (eq:gen61c).
    pub heading: LoopSpec,
    /// Sideslip hold (AOTC rudder).
    pub sideslip: LoopSpec,
    /// Pitch loop.
    pub pitch: LoopSpec,
    /// Altitude loop: damping; frequency `pitch.omega_n / w_h`.
    pub altitude_zeta: f64,
    /// Bandwidth separation pitch / altitude.
    pub w_h: f64,
    /// Airspeed-throttle loop.
    pub airspeed: LoopSpec,
}

impl DesignSpec {
    /// Refuse targets [`synthesize`] cannot design to, naming the field: a bandwidth
    /// separation (`w_chi`, `w_h`) below 1 or not finite, or a loop (the given ones and the
    /// course and altitude loops they imply) that [`LoopSpec::new`] refuses.
    pub fn validate(&self) -> Result<()> {
        for (name, w) in [("w_chi", self.w_chi), ("w_h", self.w_h)] {
            if !(w.is_finite() && w >= 1.0) {
                return Err(Error::argument(name, w, "a bandwidth separation >= 1"));
            }
        }
        for l in [
            self.roll,
            self.heading,
            self.sideslip,
            self.pitch,
            self.airspeed,
        ] {
            LoopSpec::new(l.omega_n, l.zeta)?;
        }
        LoopSpec::new(self.roll.omega_n / self.w_chi, self.course_zeta)?;
        LoopSpec::new(self.pitch.omega_n / self.w_h, self.altitude_zeta)?;
        Ok(())
    }
}

impl Default for DesignSpec {
    /// Targets that fly the Aerosonde well at 25 m/s. A stiff roll loop (15 rad/s) keeps
    /// RATC's standing bank error small while the ailerons cancel `C_ell_beta beta` in a
    /// skid; the heading loop (6 rad/s) must be fast enough for `k_p_psi` to overpower the
    /// weathercock term `C_n_beta beta` that eq:gen51 treats as a disturbance, yet stay
    /// below the roll loop (the paper's flight-3 lesson). Measured with the `fly` example.
    fn default() -> Self {
        DesignSpec {
            roll: LoopSpec {
                omega_n: 15.0,
                zeta: 0.707,
            },
            course_zeta: 1.0,
            w_chi: 10.0,
            heading: LoopSpec {
                omega_n: 6.0,
                zeta: 0.9,
            },
            sideslip: LoopSpec {
                omega_n: 3.0,
                zeta: 0.9,
            },
            pitch: LoopSpec {
                omega_n: 12.0,
                zeta: 0.707,
            },
            altitude_zeta: 0.9,
            w_h: 20.0,
            airspeed: LoopSpec {
                omega_n: 1.0,
                zeta: 0.9,
            },
        }
    }
}

/// One loop's gains with its designed closed-loop poles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopDesign<G> {
    /// The gains.
    pub gains: G,
    /// The design target that produced them.
    pub spec: LoopSpec,
    /// Designed closed-loop poles.
    pub poles: [Complex<f64>; 2],
}

impl<G> LoopDesign<G> {
    fn new(gains: G, spec: LoopSpec) -> Self {
        LoopDesign {
            gains,
            spec,
            poles: spec.poles(),
        }
    }
}

/// Gains of every loop, synthesised from one linear model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSet {
    /// Roll PD (aileron).
    pub roll: LoopDesign<PdGains>,
    /// AOTC course PI (bank command).
    pub course: LoopDesign<PiGains>,
    /// RATC heading PD (rudder), eq:gen61c.
    pub heading: LoopDesign<PdGains>,
    /// Sideslip PI (rudder, AOTC).
    pub sideslip: LoopDesign<PiGains>,
    /// Pitch PD (elevator).
    pub pitch: LoopDesign<PdGains>,
    /// DC gain of the closed pitch loop.
    pub k_theta_dc: f64,
    /// Altitude PI (pitch command).
    pub altitude: LoopDesign<PiGains>,
    /// Airspeed PI (throttle).
    pub airspeed: LoopDesign<PiGains>,
}

/// The design at airspeed `va`: `dynm` trimmed straight and level there, linearised, and
/// every loop synthesised from `spec` ([`synthesize`]). Returns the trim, the linear
/// model and the gains (what [`crate::autopilot::Autopilot::design_spec`] builds on).
pub fn synthesize_at(
    dynm: &Dynamics,
    va: f64,
    spec: &DesignSpec,
) -> Result<(Trim, LinearModel, GainSet)> {
    let t = trim(dynm, va, 0.0, f64::INFINITY)?;
    let lin = LinearModel::new(dynm, &t);
    let gs = synthesize(&lin, spec, dynm.params().air.g)?;
    Ok((t, lin, gs))
}

/// Synthesise every loop from `lin` (at airspeed `lin.va`, no wind so Vg = Va).
pub fn synthesize(lin: &LinearModel, spec: &DesignSpec, g: f64) -> Result<GainSet> {
    spec.validate()?;
    let course_spec = LoopSpec::new(spec.roll.omega_n / spec.w_chi, spec.course_zeta)?;
    let (pitch, k_theta_dc) = pitch_gains(lin.a_theta1, lin.a_theta2, lin.a_theta3, spec.pitch)?;
    let alt_spec = LoopSpec::new(spec.pitch.omega_n / spec.w_h, spec.altitude_zeta)?;
    let (kp, kd) = ratc_gains(
        lin.a_psi1,
        lin.a_psi2,
        spec.heading.omega_n,
        spec.heading.zeta,
    )
    .map_err(in_loop("heading"))?;
    let roll = roll_gains(lin.a_phi1, lin.a_phi2, spec.roll).map_err(in_loop("roll"))?;
    let set = GainSet {
        roll: LoopDesign::new(roll, spec.roll),
        course: LoopDesign::new(course_gains(lin.va, g, course_spec)?, course_spec),
        heading: LoopDesign::new(PdGains { kp, kd }, spec.heading),
        sideslip: LoopDesign::new(
            sideslip_gains(lin.a_beta1, lin.a_beta2, spec.sideslip)?,
            spec.sideslip,
        ),
        pitch: LoopDesign::new(pitch, spec.pitch),
        k_theta_dc,
        altitude: LoopDesign::new(altitude_gains(k_theta_dc, lin.va, alt_spec)?, alt_spec),
        airspeed: LoopDesign::new(
            airspeed_gains(lin.a_v1, lin.a_v2, spec.airspeed)?,
            spec.airspeed,
        ),
    };
    let pd = |g: &PdGains| [("kp", g.kp), ("kd", g.kd)];
    let pi = |g: &PiGains| [("kp", g.kp), ("ki", g.ki)];
    finite_loop("roll", &set.roll.spec, &pd(&set.roll.gains))?;
    finite_loop("course", &set.course.spec, &pi(&set.course.gains))?;
    finite_loop("heading", &set.heading.spec, &pd(&set.heading.gains))?;
    finite_loop("sideslip", &set.sideslip.spec, &pi(&set.sideslip.gains))?;
    finite_loop("pitch", &set.pitch.spec, &pd(&set.pitch.gains))?;
    finite_loop("altitude", &set.altitude.spec, &pi(&set.altitude.gains))?;
    finite_loop("airspeed", &set.airspeed.spec, &pi(&set.airspeed.gains))?;
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratc_gains_place_the_closed_loop_poles() {
        // eq:gen81 denominator: s^2 + (a1 + a2 kd) s + a2 kp.
        let (a1, a2) = (1.22765, -24.8813);
        let (kp, kd) = ratc_gains(a1, a2, 1.5, 0.8).unwrap();
        assert!(kp < 0.0 && kd < 0.0, "gains take the sign of a_psi2");
        let c1 = a1 + a2 * kd;
        let c0 = a2 * kp;
        assert!((c1 - 2.0 * 0.8 * 1.5).abs() < 1e-12);
        assert!((c0 - 1.5 * 1.5).abs() < 1e-12);
    }

    #[test]
    fn bad_specs_are_refused_by_name() {
        let e = ratc_gains(1.0, -20.0, -1.0, 0.7).unwrap_err();
        assert!(e.to_string().contains("omega_n"));
        let e = ratc_gains(1.0, 0.0, 1.0, 0.7).unwrap_err();
        assert!(e.to_string().contains("a_psi2"));
        let e = ratc_gains(f64::NAN, -20.0, 1.0, 0.7).unwrap_err();
        assert!(e.to_string().contains("a_psi1"));
        let e = ratc_gains(1.0, -20.0, 1.0, 0.0).unwrap_err();
        assert!(e.to_string().contains("zeta"));
    }

    #[test]
    fn overflowing_gains_are_refused_by_name() {
        let e = ratc_gains(1.0, -20.0, 1e160, 0.7).unwrap_err();
        assert!(e.to_string().contains("omega_n"), "{e}");
        let e = roll_gains(1.0, 1e-10, LoopSpec::new(1e155, 0.7).unwrap()).unwrap_err();
        assert!(e.to_string().contains("omega_n"), "{e}");
    }

    #[test]
    fn poles_of_second_order() {
        let p = second_order_poles(2.0, 0.5);
        for s in p {
            let v = s * s + s * 2.0 * 0.5 * 2.0 + Complex::new(4.0, 0.0);
            assert!(v.norm() < 1e-12);
        }
        let p = second_order_poles(2.0, 1.5);
        assert!(p[0].im == 0.0 && p[1].im == 0.0);
    }
}
