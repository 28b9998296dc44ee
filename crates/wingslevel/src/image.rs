//! Image-error model (the paper's eq:FOVerror1) and the camera footprint.
//!
//! # Sign conventions
//! - The library counts lateral (cross-track) error **positive when the aircraft is right of
//!   the desired track** (right of the direction of travel), see `docs/physics.md`.
//! - A camera fixed along body +z (the belly) looks to the **left** when the aircraft banks
//!   right (`phi > 0`): for `theta = 0` and heading on track, the image centre lies
//!   `h tan(phi)` left of the point below the aircraft. The right-positive image-centre
//!   offset from the track is therefore `e_right - h_agl tan(phi)`
//!   ([`Convention::RightPositive`]).
//! - The paper writes `Error_total = Error_lateral + h tan(phi)` with lateral error counted
//!   positive to the left, which is exactly `-(right-positive offset)`
//!   ([`Convention::Paper`]). Standard deviation and RMS agree between the two; only the sign
//!   of the mean flips.
//! - Nose up (`theta > 0`) turns the belly forward, so a belly camera's image centre moves
//!   **ahead** of the aircraft by `h tan(theta)` (wings level).
//!
//! # Contents
//! - [`image_error`] / [`image_error_checked`]: the scalar model.
//! - [`Camera`]: the geometric footprint (boresight fixed in body axes, optional mounting
//!   tilts, full attitude, flat ground) giving [`GroundOffset`] (north, east) and
//!   [`TrackOffset`] (along, cross-track).
//!
//! Its summary statistics (mean, population standard deviation, RMS) are in
//! [`crate::stats`].

use crate::error::{Error, Result};
use crate::state::{State, rotation_body_to_ned};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;

// ---------------------------------------------------------------------------------------
// Scalar model
// ---------------------------------------------------------------------------------------

/// Sign convention of an image-error value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Convention {
    /// Library convention: positive when the image centre is right of the desired track,
    /// `e_right - h tan(phi)`.
    #[default]
    RightPositive,
    /// The paper's eq:FOVerror1, `Error_lateral + h tan(phi)` with lateral error positive to
    /// the left: the negative of [`Convention::RightPositive`].
    Paper,
}

impl Convention {
    /// Express a right-positive value in this convention (identity or sign flip).
    #[inline]
    pub fn from_right_positive(self, right_positive: f64) -> f64 {
        match self {
            Convention::RightPositive => right_positive,
            Convention::Paper => -right_positive,
        }
    }

    /// Convert a value given in this convention back to right-positive.
    #[inline]
    pub fn to_right_positive(self, value: f64) -> f64 {
        // the map is its own inverse
        self.from_right_positive(value)
    }
}

/// Scalar image-centre error (eq:FOVerror1), no validation (hot path).
///
/// `e_right`: the aircraft's lateral error from the desired track, m, **right-positive**
/// (library convention, whatever `conv` is); `phi`: roll angle, rad, positive right wing
/// down; `agl_m`: height above flat ground, m. Returns `e_right - agl_m tan(phi)` for
/// [`Convention::RightPositive`] and its negative for [`Convention::Paper`]. Pitch and yaw
/// are neglected as in the paper; see [`Camera`] for the full geometry.
#[inline]
pub fn image_error(e_right: f64, phi: f64, agl_m: f64, conv: Convention) -> f64 {
    conv.from_right_positive(e_right - agl_m * phi.tan())
}

/// [`image_error`] with its arguments checked: `e_right` finite, `phi` finite with
/// `|phi| < pi/2`, `agl_m` finite and `>= 0`. Never returns NaN or infinity.
pub fn image_error_checked(e_right: f64, phi: f64, agl_m: f64, conv: Convention) -> Result<f64> {
    if !e_right.is_finite() {
        return Err(Error::argument("e_right", e_right, "a finite number (m)"));
    }
    if !(phi.is_finite() && phi.abs() < FRAC_PI_2) {
        return Err(Error::argument(
            "phi",
            phi,
            "a finite roll angle with |phi| < pi/2 (rad)",
        ));
    }
    check_agl(agl_m)?;
    let v = image_error(e_right, phi, agl_m, conv);
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::argument(
            "phi",
            phi,
            "a roll angle whose image error is finite",
        ))
    }
}

#[inline]
fn check_agl(agl_m: f64) -> Result<()> {
    if agl_m.is_finite() && agl_m >= 0.0 {
        Ok(())
    } else {
        Err(Error::argument(
            "agl_m",
            agl_m,
            "a finite height above ground >= 0 (m)",
        ))
    }
}

// ---------------------------------------------------------------------------------------
// Geometric footprint
// ---------------------------------------------------------------------------------------

/// Smallest accepted downward (NED z) component of the unit boresight. Below it the
/// boresight is treated as at or above the horizon and the footprint is an error; at the
/// limit the offset is at most `1e6 * agl_m`, so results are always finite.
pub const MIN_DOWN_COMPONENT: f64 = 1e-6;

/// Offset of the image centre on flat ground from the point directly below the aircraft,
/// in NED axes, m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GroundOffset {
    /// North component, m.
    pub north: f64,
    /// East component, m.
    pub east: f64,
}

/// An offset resolved along and across a track direction, m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackOffset {
    /// Along-track component, positive in the direction of travel.
    pub along: f64,
    /// Cross-track component, positive to the right of the direction of travel.
    pub cross: f64,
}

impl GroundOffset {
    /// Resolve along a track of course angle `chi` (rad, from north, positive towards east):
    /// `along = n cos(chi) + e sin(chi)`, `cross = -n sin(chi) + e cos(chi)` (right-positive).
    #[inline]
    pub fn to_track(self, chi: f64) -> TrackOffset {
        let (s, c) = chi.sin_cos();
        TrackOffset {
            along: self.north * c + self.east * s,
            cross: -self.north * s + self.east * c,
        }
    }
}

impl TrackOffset {
    /// Add the aircraft's own right-positive lateral error `e_right` (m) to the cross-track
    /// part, giving the image centre's offset from the desired track.
    #[inline]
    pub fn with_lateral(self, e_right: f64) -> TrackOffset {
        TrackOffset {
            along: self.along,
            cross: self.cross + e_right,
        }
    }

    /// The cross-track part in the chosen sign convention.
    #[inline]
    pub fn cross_in(self, conv: Convention) -> f64 {
        conv.from_right_positive(self.cross)
    }
}

/// A camera rigidly mounted on the airframe, described by its unit boresight in body axes.
///
/// The default ([`Camera::nadir`]) looks straight down body +z. Mounting tilts
/// ([`Camera::with_mount`]) use the **same signs as the aircraft's own roll and pitch**:
/// the boresight is `R_y(pitch_tilt) R_x(roll_tilt) [0, 0, 1]`, so `roll_tilt > 0` points
/// the camera to the left (as banking right does), `pitch_tilt > 0` points it forward (as
/// nose up does), and `roll_tilt = -phi` cancels a steady bank `phi` at `theta = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    boresight: Vector3<f64>,
}

impl Default for Camera {
    fn default() -> Self {
        Camera::nadir()
    }
}

impl Camera {
    /// Camera along body +z (straight down through the belly).
    pub const fn nadir() -> Self {
        Camera {
            boresight: Vector3::new(0.0, 0.0, 1.0),
        }
    }

    /// Camera tilted from body +z by `pitch_tilt` and `roll_tilt` (rad, signs as documented
    /// on [`Camera`]). Both must be finite.
    pub fn with_mount(pitch_tilt: f64, roll_tilt: f64) -> Result<Self> {
        if !pitch_tilt.is_finite() {
            return Err(Error::argument(
                "pitch_tilt",
                pitch_tilt,
                "a finite angle (rad)",
            ));
        }
        if !roll_tilt.is_finite() {
            return Err(Error::argument(
                "roll_tilt",
                roll_tilt,
                "a finite angle (rad)",
            ));
        }
        let (sp, cp) = pitch_tilt.sin_cos();
        let (sr, cr) = roll_tilt.sin_cos();
        Ok(Camera {
            boresight: Vector3::new(sp * cr, -sr, cp * cr),
        })
    }

    /// Camera along an arbitrary body-axis direction (normalised here; must be finite and
    /// non-zero).
    pub fn from_boresight(boresight_body: Vector3<f64>) -> Result<Self> {
        let n = boresight_body.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(Error::argument(
                "boresight_body",
                format!("{boresight_body:?}"),
                "a finite, non-zero vector",
            ));
        }
        Ok(Camera {
            boresight: boresight_body / n,
        })
    }

    /// The unit boresight in body axes.
    #[inline]
    pub fn boresight_body(&self) -> Vector3<f64> {
        self.boresight
    }

    /// Ground offset of the image centre for the rotation body to NED `r_body_to_ned`
    /// (may carry a positive scale, e.g. from an unnormalised quaternion: only direction
    /// matters) and height `agl_m` above flat ground.
    ///
    /// Errors: `agl_m` not finite or negative; non-finite rotation; boresight at or above
    /// the horizon (downward component below [`MIN_DOWN_COMPONENT`] of its length).
    #[inline]
    pub fn ground_offset(&self, r_body_to_ned: &Matrix3<f64>, agl_m: f64) -> Result<GroundOffset> {
        check_agl(agl_m)?;
        let d = r_body_to_ned * self.boresight;
        let len = d.norm();
        if !(len.is_finite() && len > 0.0) {
            return Err(Error::argument(
                "r_body_to_ned",
                "non-finite or singular",
                "a finite rotation matrix",
            ));
        }
        if d.z <= MIN_DOWN_COMPONENT * len {
            return Err(Error::argument(
                "attitude",
                format!("boresight down component {:.3e}", d.z / len),
                "a boresight pointing below the horizon",
            ));
        }
        let k = agl_m / d.z;
        Ok(GroundOffset {
            north: k * d.x,
            east: k * d.y,
        })
    }

    /// [`Camera::ground_offset`] for a unit attitude quaternion (body to NED).
    #[inline]
    pub fn ground_offset_quat(&self, q: &UnitQuaternion<f64>, agl_m: f64) -> Result<GroundOffset> {
        self.ground_offset(q.to_rotation_matrix().matrix(), agl_m)
    }

    /// [`Camera::ground_offset`] for Euler 3-2-1 angles (rad).
    #[inline]
    pub fn ground_offset_euler(
        &self,
        phi: f64,
        theta: f64,
        psi: f64,
        agl_m: f64,
    ) -> Result<GroundOffset> {
        self.ground_offset(&rotation_from_euler(phi, theta, psi), agl_m)
    }

    /// [`Camera::ground_offset`] for the attitude of a [`State`] (quaternion entries, need
    /// not be normalised).
    #[inline]
    pub fn ground_offset_state(&self, x: &State, agl_m: f64) -> Result<GroundOffset> {
        self.ground_offset(&rotation_body_to_ned(x), agl_m)
    }

    /// Image-centre offset from the desired track: the footprint resolved along the track of
    /// course `chi` (rad) plus the aircraft's own right-positive lateral error `e_right` (m).
    /// `cross` is right-positive; use [`TrackOffset::cross_in`] for the paper's sign.
    #[inline]
    pub fn image_offset(
        &self,
        r_body_to_ned: &Matrix3<f64>,
        agl_m: f64,
        chi: f64,
        e_right: f64,
    ) -> Result<TrackOffset> {
        if !chi.is_finite() {
            return Err(Error::argument("chi", chi, "a finite course angle (rad)"));
        }
        if !e_right.is_finite() {
            return Err(Error::argument("e_right", e_right, "a finite number (m)"));
        }
        Ok(self
            .ground_offset(r_body_to_ned, agl_m)?
            .to_track(chi)
            .with_lateral(e_right))
    }
}

/// Rotation body to NED from Euler 3-2-1 angles (the standard 3-2-1 matrix of docs/physics.md).
#[inline]
fn rotation_from_euler(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (ss, cs) = psi.sin_cos();
    Matrix3::new(
        ct * cs,
        sf * st * cs - cf * ss,
        cf * st * cs + sf * ss,
        ct * ss,
        sf * st * ss + cf * cs,
        cf * st * ss - sf * cs,
        -st,
        sf * ct,
        cf * ct,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::{quat_from_euler, state_from_euler};
    use nalgebra::Quaternion;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn bank_right_moves_image_left_by_h_tan_phi() {
        let cam = Camera::nadir();
        for &h in &[0.0, 50.0, 150.0, 450.0] {
            for &phi_deg in &[-40.0, -11.5, -1.0, 0.0, 2.0, 11.5, 30.0, 60.0] {
                let phi: f64 = phi_deg * DEG;
                for &chi in &[0.0, 0.7, -2.5, 3.0] {
                    let t = cam
                        .ground_offset_euler(phi, 0.0, chi, h)
                        .unwrap()
                        .to_track(chi);
                    assert!(close(t.cross, -h * phi.tan(), 1e-9 * (1.0 + h)), "{t:?}");
                    assert!(close(t.along, 0.0, 1e-9 * (1.0 + h)), "{t:?}");
                    if phi > 0.0 && h > 0.0 {
                        assert!(t.cross < 0.0, "bank right must put the image left");
                    }
                }
            }
        }
    }

    #[test]
    fn nose_up_moves_image_forward_by_h_tan_theta() {
        // R_y(theta) [0,0,1] = [sin theta, 0, cos theta]: nose up turns the belly forward.
        let cam = Camera::nadir();
        for &h in &[10.0, 150.0, 450.0] {
            for &th_deg in &[-20.0, -3.0, 5.0, 15.0] {
                let th: f64 = th_deg * DEG;
                for &chi in &[0.0, 1.2, -3.0] {
                    let t = cam
                        .ground_offset_euler(0.0, th, chi, h)
                        .unwrap()
                        .to_track(chi);
                    assert!(close(t.along, h * th.tan(), 1e-9 * h), "{t:?}");
                    assert!(close(t.cross, 0.0, 1e-9 * h), "{t:?}");
                    assert_eq!(t.along > 0.0, th > 0.0, "nose up -> image ahead");
                }
            }
        }
    }

    #[test]
    fn roll_and_pitch_closed_form() {
        // 3-2-1: d = (cf st, -sf, cf ct): north = h tan(theta), east = -h tan(phi)/cos(theta)
        let cam = Camera::nadir();
        let (phi, th, h) = (0.4_f64, -0.2_f64, 300.0);
        let g = cam.ground_offset_euler(phi, th, 0.0, h).unwrap();
        assert!(close(g.north, h * th.tan(), 1e-9));
        assert!(close(g.east, -h * phi.tan() / th.cos(), 1e-9));
    }

    #[test]
    fn heading_offset_rotates_the_footprint() {
        let cam = Camera::nadir();
        let (phi, h) = (20.0 * DEG, 200.0);
        let b = h * f64::tan(phi);
        for &chi in &[0.0, 1.0, -2.0, 3.1] {
            for &delta in &[-0.5, 0.1, 0.3, FRAC_PI_2] {
                let t = cam
                    .ground_offset_euler(phi, 0.0, chi + delta, h)
                    .unwrap()
                    .to_track(chi);
                // heading-frame offset (forward 0, right -b) rotated by delta
                assert!(close(t.along, b * f64::sin(delta), 1e-9), "{t:?}");
                assert!(close(t.cross, -b * f64::cos(delta), 1e-9), "{t:?}");
            }
        }
        // north-east values for a heading due east, banked right: image to the north
        let g = cam.ground_offset_euler(phi, 0.0, 90.0 * DEG, h).unwrap();
        assert!(close(g.north, b, 1e-9) && close(g.east, 0.0, 1e-9), "{g:?}");
    }

    #[test]
    fn footprint_matches_scalar_formula() {
        let cam = Camera::nadir();
        for &(e, phi, h, chi) in &[
            (3.0, 0.2, 150.0, 0.3),
            (-7.2, -0.15, 450.0, -2.0),
            (0.0, 0.0, 100.0, 1.0),
            (12.0, 0.5, 0.0, 3.0),
        ] {
            let r = rotation_from_euler(phi, 0.0, chi);
            let t = cam.image_offset(&r, h, chi, e).unwrap();
            for conv in [Convention::RightPositive, Convention::Paper] {
                let s = image_error(e, phi, h, conv);
                assert!(close(t.cross_in(conv), s, 1e-9), "{t:?} {s}");
            }
        }
    }

    #[test]
    fn attitude_inputs_agree() {
        let cam = Camera::with_mount(0.1, -0.05).unwrap();
        let (phi, th, psi, h) = (0.3, 0.1, -1.3, 250.0);
        let e = quat_from_euler(phi, th, psi);
        let q = UnitQuaternion::new_normalize(Quaternion::new(e[0], e[1], e[2], e[3]));
        let a = cam.ground_offset_euler(phi, th, psi, h).unwrap();
        let b = cam.ground_offset_quat(&q, h).unwrap();
        let mut x = state_from_euler(
            Vector3::zeros(),
            Vector3::zeros(),
            phi,
            th,
            psi,
            Vector3::zeros(),
        );
        // an unnormalised quaternion gives the same ground point
        for i in crate::state::E0..=crate::state::E3 {
            x[i] *= 1.7;
        }
        let c = cam.ground_offset_state(&x, h).unwrap();
        for o in [b, c] {
            assert!(close(a.north, o.north, 1e-8) && close(a.east, o.east, 1e-8));
        }
    }

    #[test]
    fn mount_signs_follow_attitude_signs() {
        let h = 150.0;
        // roll tilt alone: like a bank
        let cam = Camera::with_mount(0.0, 0.2).unwrap();
        let t = cam
            .ground_offset_euler(0.0, 0.0, 0.0, h)
            .unwrap()
            .to_track(0.0);
        assert!(close(t.cross, -h * 0.2f64.tan(), 1e-9) && close(t.along, 0.0, 1e-9));
        // roll tilt adds to bank at theta = 0
        let t = cam
            .ground_offset_euler(0.1, 0.0, 0.0, h)
            .unwrap()
            .to_track(0.0);
        assert!(close(t.cross, -h * 0.3f64.tan(), 1e-9));
        // roll tilt = -phi cancels the bank
        let cam = Camera::with_mount(0.0, -0.25).unwrap();
        let t = cam.ground_offset_euler(0.25, 0.0, 0.7, h).unwrap();
        assert!(
            close(t.north, 0.0, 1e-9) && close(t.east, 0.0, 1e-9),
            "{t:?}"
        );
        // pitch tilt alone: forward
        let cam = Camera::with_mount(0.1, 0.0).unwrap();
        let t = cam
            .ground_offset_euler(0.0, 0.0, 0.0, h)
            .unwrap()
            .to_track(0.0);
        assert!(close(t.along, h * 0.1f64.tan(), 1e-9) && close(t.cross, 0.0, 1e-9));
        // nose-down pitch tilt cancels nose up
        let cam = Camera::with_mount(-0.08, 0.0).unwrap();
        let t = cam.ground_offset_euler(0.0, 0.08, 0.0, h).unwrap();
        assert!(close(t.north, 0.0, 1e-9), "{t:?}");
        assert!((cam.boresight_body().norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn conventions_are_opposite_and_match_worked_example() {
        for &(e, phi, h) in &[(1.0, 0.1, 150.0), (-4.0, -0.3, 450.0), (0.0, 0.0, 10.0)] {
            let rp = image_error(e, phi, h, Convention::RightPositive);
            let pa = image_error(e, phi, h, Convention::Paper);
            assert_eq!(pa, -rp);
            assert!(close(rp, e - h * f64::tan(phi), 1e-12));
            assert_eq!(Convention::Paper.to_right_positive(pa), rp);
        }
        // The paper's flight 2 AOTC, lateral mean -0.04 m in the paper's (left-positive)
        // sign, i.e. e_right = +0.04; roll 11.5 deg at 450 m -> +91.5 m in the paper's sign.
        let v = image_error_checked(0.04, 11.5 * DEG, 450.0, Convention::Paper).unwrap();
        assert!(close(v, -0.04 + 450.0 * (11.5 * DEG).tan(), 1e-12));
        assert!(close(v, 91.5, 0.05), "{v}");
        let r = image_error_checked(0.04, 11.5 * DEG, 450.0, Convention::RightPositive).unwrap();
        assert!(close(r, -91.5, 0.05), "{r}");
    }

    #[test]
    fn bad_input_and_horizon_are_errors() {
        let c = Convention::RightPositive;
        assert!(image_error_checked(0.0, 0.1, -1.0, c).is_err());
        assert!(image_error_checked(0.0, 0.1, f64::NAN, c).is_err());
        assert!(image_error_checked(0.0, 0.1, f64::INFINITY, c).is_err());
        assert!(image_error_checked(f64::NAN, 0.1, 100.0, c).is_err());
        assert!(image_error_checked(0.0, FRAC_PI_2, 100.0, c).is_err());
        assert!(image_error_checked(0.0, f64::NAN, 100.0, c).is_err());
        assert!(image_error_checked(0.0, 0.1, 0.0, c).is_ok());

        let cam = Camera::nadir();
        // boresight on the horizon (bank 90 deg) and above it (inverted, nose up 100 deg)
        for &(phi, th) in &[(FRAC_PI_2, 0.0), (0.0, FRAC_PI_2), (2.0, 0.0), (0.0, -1.8)] {
            let r = cam.ground_offset_euler(phi, th, 0.3, 100.0);
            assert!(r.is_err(), "{phi} {th}: {r:?}");
        }
        // just below the horizon: finite
        let g = cam.ground_offset_euler(1.5, 0.0, 0.0, 100.0).unwrap();
        assert!(g.east.is_finite() && g.east < 0.0);
        assert!(cam.ground_offset_euler(0.1, 0.0, 0.0, -5.0).is_err());
        assert!(cam.ground_offset_euler(0.1, 0.0, 0.0, f64::NAN).is_err());
        assert!(
            cam.ground_offset(&Matrix3::from_element(f64::NAN), 10.0)
                .is_err()
        );
        assert!(cam.ground_offset(&Matrix3::zeros(), 10.0).is_err());
        let r = Matrix3::identity();
        assert!(cam.image_offset(&r, 10.0, f64::NAN, 0.0).is_err());
        assert!(cam.image_offset(&r, 10.0, 0.0, f64::INFINITY).is_err());
        assert!(Camera::with_mount(f64::NAN, 0.0).is_err());
        assert!(Camera::with_mount(0.0, f64::INFINITY).is_err());
        assert!(Camera::from_boresight(Vector3::zeros()).is_err());
        // a camera looking out the right wing never hits the ground when wings are level
        let side = Camera::from_boresight(Vector3::new(0.0, 1.0, 0.0)).unwrap();
        assert!(side.ground_offset(&r, 100.0).is_err());
        // ... but does when banked right by 60 deg: 100 tan(30 deg) to the right
        let g = side
            .ground_offset_euler(60.0 * DEG, 0.0, 0.0, 100.0)
            .unwrap();
        assert!(close(g.east, 100.0 / (60.0 * DEG).tan(), 1e-9), "{g:?}");
    }
}
