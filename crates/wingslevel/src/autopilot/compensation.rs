//! Feed-forward cancellation of the lateral disturbance moments that the roll model
//! `phi/delta_a = a_phi2 / (s (s + a_phi1))` and the yaw model eq:gen51
//! (`psi_ddot = -a_psi1 psi_dot + a_psi2 delta_r + d_psi`) leave out.
//!
//! In body axes the roll and yaw accelerations are (Beard & McLain eq. 5.9-5.10)
//!
//! ```text
//! p_dot = Gamma_1 p q - Gamma_2 q r + q_bar S b (C_p_0 + C_p_beta beta + C_p_p b p / 2Va
//!         + C_p_r b r / 2Va + C_p_delta_a delta_a + C_p_delta_r delta_r)
//! r_dot = Gamma_7 p q - Gamma_1 q r + q_bar S b (C_r_0 + C_r_beta beta + C_r_p b p / 2Va
//!         + C_r_r b r / 2Va + C_r_delta_a delta_a + C_r_delta_r delta_r)
//! ```
//!
//! The designs keep the damping (`C_p_p`, `C_r_r`) and control power (`C_p_delta_a`,
//! `C_r_delta_r`) terms; `d_phi` and `d_psi` collect the sideslip terms (dihedral
//! `C_ell_beta` and weathercock `C_n_beta` through the Gammas), the cross-rate terms and
//! the cross-control terms. On the Aerosonde the weathercock part of `d_psi` is as large as
//! the designed heading stiffness (`q_bar S b C_r_beta` about 20 s^-2 against
//! `omega_n_psi^2` = 36 s^-2), so the plain heading PD does not give eq:gen81.
//!
//! The compensation adds surface deflections that cancel the aerodynamic parts of `d_phi`
//! and `d_psi` about trim. Dividing by the control-power coefficient removes the dynamic
//! pressure, so the cancellation holds at any airspeed:
//!
//! ```text
//! delta_a - delta_a* = u_a - (C_p_beta beta + C_p_r b r / 2Va + C_p_delta_r (delta_r - delta_r*)) / C_p_delta_a
//! delta_r - delta_r* = u_r - kappa (C_r_beta beta + C_r_p b p / 2Va + C_r_delta_a (delta_a - delta_a*)) / C_r_delta_r
//! ```
//!
//! with `u_a`, `u_r` the loop outputs and `kappa` the rudder share of the blended law (the
//! yaw cancellation belongs to the RATC heading loop; the AOTC rudder's yaw damper or
//! sideslip hold is left as designed). The two lines are coupled through the
//! cross-control terms and are solved together. The trim values (`C_p_0`, `C_r_0`,
//! propeller torque) are already in `delta_a*`, `delta_r*`; the small inertial terms
//! (`Gamma_1 p q` ...) are not cancelled. Surface saturation still applies afterwards, so
//! the cancellation is exact only while the surfaces are inside their limits; the aileron
//! is recomputed for the rudder actually commanded after the rudder's saturation (the
//! rudder's cross term keeps the unsaturated aileron, a second-order effect).
//!
//! Assumptions: the law feeds back the air-relative sideslip and the body rates as the
//! simulator knows them (no sensor model); a real aircraft needs a sideslip vane or an
//! estimate. The loop gains are designed at the trim airspeed, so the "designed response"
//! holds there, while the cancellation itself holds at any airspeed.

use super::Measured;
use crate::dynamics::rigid_body::gammas;
use crate::error::{Error, Result};
use crate::lane::{Lane, lanes_of};
use crate::params::AircraftParams;

/// Smallest accepted `1 - kappa (C_p_delta_r C_r_delta_a) / (C_p_delta_a C_r_delta_r)`: below
/// it the cross-control coupling makes the two-surface cancellation ill-conditioned.
const MIN_DETERMINANT: f64 = 0.5;

/// The moment-coefficient ratios of the cancellation, folded once per aircraft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentCompensation<L = f64> {
    /// Half span `b / 2`, m.
    half_b: L,
    /// `C_p_beta / C_p_delta_a`.
    roll_beta: L,
    /// `C_p_r / C_p_delta_a`.
    roll_r: L,
    /// `C_p_delta_r / C_p_delta_a`.
    roll_dr: L,
    /// `C_r_beta / C_r_delta_r`.
    yaw_beta: L,
    /// `C_r_p / C_r_delta_r`.
    yaw_p: L,
    /// `C_r_delta_a / C_r_delta_r`.
    yaw_da: L,
}

/// The deflections (about trim) that one update commands after cancellation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compensated<L = f64> {
    /// Aileron about trim, rad.
    pub delta_a: L,
    /// Rudder about trim, rad.
    pub delta_r: L,
}

lanes_of!(MomentCompensation {
    half_b,
    roll_beta,
    roll_r,
    roll_dr,
    yaw_beta,
    yaw_p,
    yaw_da,
});

impl MomentCompensation {
    /// The cancellation coefficients of `params`; refuses an airframe without roll or yaw
    /// control power, or whose cross-control coupling leaves the pair unsolvable.
    pub fn new(params: &AircraftParams) -> Result<Self> {
        let g = gammas(params);
        let (roll, yaw) = (&params.roll, &params.yaw);
        let c_p = |ell: f64, n: f64| g[3] * ell + g[4] * n;
        let c_r = |ell: f64, n: f64| g[4] * ell + g[8] * n;
        let c_p_da = c_p(roll.c_ell_delta_a, yaw.c_n_delta_a);
        let c_r_dr = c_r(roll.c_ell_delta_r, yaw.c_n_delta_r);
        if !(c_p_da.is_finite() && c_p_da.abs() > 1e-9) {
            return Err(Error::argument(
                "C_p_delta_a",
                c_p_da,
                "a non-zero roll control power for moment compensation",
            ));
        }
        if !(c_r_dr.is_finite() && c_r_dr.abs() > 1e-9) {
            return Err(Error::argument(
                "C_r_delta_r",
                c_r_dr,
                "a non-zero yaw control power for moment compensation",
            ));
        }
        let mc = MomentCompensation {
            half_b: 0.5 * params.geometry.b,
            roll_beta: c_p(roll.c_ell_beta, yaw.c_n_beta) / c_p_da,
            roll_r: c_p(roll.c_ell_r, yaw.c_n_r) / c_p_da,
            roll_dr: c_p(roll.c_ell_delta_r, yaw.c_n_delta_r) / c_p_da,
            yaw_beta: c_r(roll.c_ell_beta, yaw.c_n_beta) / c_r_dr,
            yaw_p: c_r(roll.c_ell_p, yaw.c_n_p) / c_r_dr,
            yaw_da: c_r(roll.c_ell_delta_a, yaw.c_n_delta_a) / c_r_dr,
        };
        let det = mc.determinant(1.0);
        if det.is_nan() || det < MIN_DETERMINANT {
            return Err(Error::argument(
                "cross-control coupling 1 - (C_p_delta_r C_r_delta_a)/(C_p_delta_a C_r_delta_r)",
                det,
                "at least 0.5 for moment compensation",
            ));
        }
        Ok(mc)
    }

    /// The aileron and rudder about trim (rad) for the loop outputs `u_a`, `u_r` (rad) at
    /// sideslip `beta` (rad), body rates `p`, `r` (rad/s), airspeed `va` (m/s) and rudder
    /// share `kappa` ([`MomentCompensation::apply`] of those measurements alone); an error
    /// naming the first argument that is not finite.
    #[allow(clippy::too_many_arguments)]
    pub fn surfaces(
        &self,
        u_a: f64,
        u_r: f64,
        beta: f64,
        p: f64,
        r: f64,
        va: f64,
        kappa: f64,
    ) -> Result<Compensated> {
        for (name, v) in [
            ("u_a", u_a),
            ("u_r", u_r),
            ("beta", beta),
            ("p", p),
            ("r", r),
            ("va", va),
            ("kappa", kappa),
        ] {
            if !v.is_finite() {
                return Err(Error::argument(name, v, "a finite number"));
            }
        }
        let m = Measured {
            phi: 0.0,
            theta: 0.0,
            psi: 0.0,
            p,
            q: 0.0,
            r,
            va,
            beta,
            chi: 0.0,
            vg: va,
            h: 0.0,
        };
        Ok(self.apply(u_a, u_r, kappa, &m))
    }

    /// No cancellation (every ratio zero): the settings of an autopilot without it.
    pub(crate) fn none() -> Self {
        MomentCompensation {
            half_b: 0.0,
            roll_beta: 0.0,
            roll_r: 0.0,
            roll_dr: 0.0,
            yaw_beta: 0.0,
            yaw_p: 0.0,
            yaw_da: 0.0,
        }
    }
}

impl<L: Lane> MomentCompensation<L> {
    #[inline(always)]
    fn determinant(&self, kappa: L) -> L {
        L::splat(1.0) - kappa * self.roll_dr * self.yaw_da
    }

    /// `b / (2 Va)` of the rate terms (0 below 1 m/s).
    #[inline(always)]
    fn rate_factor(&self, m: &Measured<L>) -> L {
        L::select(m.va.gt(L::splat(1.0)), self.half_b / m.va, L::splat(0.0))
    }

    /// Aileron feed-forward of the sideslip and yaw-rate rolling moments, rad.
    #[inline(always)]
    fn roll_feedforward(&self, m: &Measured<L>) -> L {
        -(self.roll_beta * m.beta + self.roll_r * self.rate_factor(m) * m.r)
    }

    /// Cancel the modelled disturbance moments: `u_a`, `u_r` are the roll and rudder loop
    /// outputs about trim (rad), `kappa` the rudder share; sideslip, rates and airspeed
    /// come from `m`.
    #[inline(always)]
    pub fn apply(&self, u_a: L, u_r: L, kappa: L, m: &Measured<L>) -> Compensated<L> {
        let f_a = self.roll_feedforward(m);
        let f_r = -kappa * (self.yaw_beta * m.beta + self.yaw_p * self.rate_factor(m) * m.p);
        // delta_a = u_a + f_a - roll_dr delta_r, delta_r = u_r + f_r - kappa yaw_da delta_a
        let delta_a = (u_a + f_a - self.roll_dr * (u_r + f_r)) / self.determinant(kappa);
        let delta_r = u_r + f_r - kappa * self.yaw_da * delta_a;
        Compensated { delta_a, delta_r }
    }

    /// The aileron about trim for the roll-loop output `u_a` once the rudder about trim is
    /// known (`rudder`, e.g. after its saturation): the first line of the pair alone.
    #[inline(always)]
    pub fn aileron_for(&self, u_a: L, rudder: L, m: &Measured<L>) -> L {
        u_a + self.roll_feedforward(m) - self.roll_dr * rudder
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Dynamics;
    use crate::state::{self, Inputs};
    use nalgebra::Vector3;

    /// `surfaces` is linear in the loop outputs, sideslip and rates at a fixed airspeed
    /// (zero in, zero out), and names an argument that is not finite.
    #[test]
    fn surfaces_are_linear_and_refuse_non_finite_arguments() {
        let mc = MomentCompensation::new(&AircraftParams::aerosonde()).unwrap();
        let zero = mc.surfaces(0.0, 0.0, 0.0, 0.0, 0.0, 25.0, 1.0).unwrap();
        assert_eq!((zero.delta_a, zero.delta_r), (0.0, 0.0));
        let a = mc
            .surfaces(0.01, -0.02, 0.03, 0.1, -0.05, 25.0, 1.0)
            .unwrap();
        let b = mc
            .surfaces(0.02, -0.04, 0.06, 0.2, -0.1, 25.0, 1.0)
            .unwrap();
        assert!((b.delta_a - 2.0 * a.delta_a).abs() < 1e-15);
        assert!((b.delta_r - 2.0 * a.delta_r).abs() < 1e-15);
        let e = mc
            .surfaces(0.0, 0.0, f64::NAN, 0.0, 0.0, 25.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`beta`"), "{e}");
    }

    /// With the compensation applied, the body roll and yaw accelerations of the nonlinear
    /// model equal those of the decoupled models (damping + control power only), for a
    /// state with sideslip and cross rates: an independent check of every coefficient.
    #[test]
    fn cancels_the_disturbance_moments_of_the_force_model() {
        let params = AircraftParams::aerosonde();
        let dynm = Dynamics::new(params.clone(), 0.01).unwrap();
        let mc = MomentCompensation::new(&params).unwrap();
        let g = gammas(&params);
        let (beta, p, r, va) = (0.12f64, 0.3, -0.2, 24.0);
        // body velocity with that sideslip, alpha 0.05
        let v = Vector3::new(
            va * beta.cos() * 0.05f64.cos(),
            va * beta.sin(),
            va * beta.cos() * 0.05f64.sin(),
        );
        let x =
            state::state_from_euler(Vector3::zeros(), v, 0.0, 0.05, 0.0, Vector3::new(p, 0.0, r));
        let (u_a, u_r) = (0.02, -0.03);
        let m = Measured {
            phi: 0.0,
            theta: 0.05,
            psi: 0.0,
            p,
            q: 0.0,
            r,
            va,
            beta,
            chi: 0.0,
            vg: va,
            h: 0.0,
        };
        let c = mc.apply(u_a, u_r, 1.0, &m);
        let inputs = Inputs {
            delta_e: 0.0,
            delta_a: c.delta_a,
            delta_r: c.delta_r,
            delta_t: 0.0,
        };
        let d = dynm.derivatives(&x, &inputs, &Vector3::zeros());
        // reference: same airspeed and alpha, no sideslip, no rates, surfaces at zero, so
        // the constant terms (C_p_0, C_r_0, propeller torque) drop out of the difference
        let v0 = Vector3::new(va * 0.05f64.cos(), 0.0, va * 0.05f64.sin());
        let x0 = state::state_from_euler(Vector3::zeros(), v0, 0.0, 0.05, 0.0, Vector3::zeros());
        let d_ref = dynm.derivatives(
            &x0,
            &Inputs {
                delta_a: 0.0,
                delta_r: 0.0,
                ..inputs
            },
            &Vector3::zeros(),
        );
        let (roll, yaw) = (&params.roll, &params.yaw);
        let qsb = 0.5 * params.air.rho * va * va * params.geometry.s * params.geometry.b;
        let bb = params.geometry.b / (2.0 * va);
        let c_p_p = g[3] * roll.c_ell_p + g[4] * yaw.c_n_p;
        let c_p_da = g[3] * roll.c_ell_delta_a + g[4] * yaw.c_n_delta_a;
        let c_r_r = g[4] * roll.c_ell_r + g[8] * yaw.c_n_r;
        let c_r_dr = g[4] * roll.c_ell_delta_r + g[8] * yaw.c_n_delta_r;
        // q = 0: the inertial cross terms vanish
        let p_dot = qsb * (c_p_p * bb * p + c_p_da * u_a);
        let r_dot = qsb * (c_r_r * bb * r + c_r_dr * u_r);
        let (dp, dr) = (d[state::P] - d_ref[state::P], d[state::R] - d_ref[state::R]);
        assert!(
            (dp - p_dot).abs() < 1e-9 * (1.0 + p_dot.abs()),
            "{dp} {p_dot}"
        );
        assert!(
            (dr - r_dot).abs() < 1e-9 * (1.0 + r_dot.abs()),
            "{dr} {r_dot}"
        );
        // and without it they differ by the sideslip terms (the test can fail)
        let plain = Inputs {
            delta_a: u_a,
            delta_r: u_r,
            ..inputs
        };
        let d0 = dynm.derivatives(&x, &plain, &Vector3::zeros());
        assert!((d0[state::R] - d_ref[state::R] - r_dot).abs() > 1.0);
    }

    #[test]
    fn refuses_an_airframe_without_rudder_power() {
        let mut params = AircraftParams::aerosonde();
        params.yaw.c_n_delta_r = 0.0;
        params.roll.c_ell_delta_r = 0.0;
        let err = MomentCompensation::new(&params).unwrap_err().to_string();
        assert!(err.contains("C_r_delta_r"), "{err}");
    }
}
