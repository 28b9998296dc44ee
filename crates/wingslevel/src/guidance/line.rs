//! Straight-line following (Beard & McLain ch. 10, eq:pathline of the paper).

use crate::lane::Lane;
use nalgebra::Vector3;
use std::f64::consts::FRAC_2_PI;

/// Along-track and cross-track errors `(e_px, e_py)` (m) of `pos` from the line through
/// `origin` along `dir`: `e_p = R_inertial^path (p - r)` (eq:pathline).
///
/// Only the horizontal parts are used; `dir` need not be unit length. `e_px` is the
/// distance travelled past `origin`, `e_py` is **positive when the aircraft is to the
/// right** of the direction of travel and its magnitude is the distance to the line.
#[inline]
pub fn line_errors(origin: &Vector3<f64>, dir: &Vector3<f64>, pos: &Vector3<f64>) -> (f64, f64) {
    LineFrame::new(dir).errors(origin, pos)
}

/// The course of a line direction and its sine and cosine, formed once per segment so
/// the follower and the error need no `atan2` or `sin_cos` per step. [`line_errors`] and
/// [`line_course_command`] are these methods with a frame made on the spot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LineFrame {
    chi_q: f64,
    sin: f64,
    cos: f64,
}

impl LineFrame {
    #[inline]
    pub(crate) fn new(dir: &Vector3<f64>) -> Self {
        let chi_q = dir.y.atan2(dir.x);
        let (sin, cos) = chi_q.sin_cos();
        LineFrame { chi_q, sin, cos }
    }

    /// `(e_px, e_py)` of [`line_errors`].
    #[inline]
    pub(crate) fn errors(&self, origin: &Vector3<f64>, pos: &Vector3<f64>) -> (f64, f64) {
        let (s, c) = (self.sin, self.cos);
        let dn = pos.x - origin.x;
        let de = pos.y - origin.y;
        (c * dn + s * de, -s * dn + c * de)
    }

    /// The course command of [`line_course_command`].
    #[inline]
    pub(crate) fn course_command(
        &self,
        origin: &Vector3<f64>,
        pos: &Vector3<f64>,
        chi: f64,
        chi_inf: f64,
        k_path: f64,
    ) -> f64 {
        let (_, e_py) = self.errors(origin, pos);
        line_course(self.chi_q, e_py, chi, chi_inf, k_path)
    }

    /// The line's course `chi_q`, rad.
    #[inline]
    pub(crate) fn course(&self) -> f64 {
        self.chi_q
    }
}

/// The line follower's law (eq. 10.8 of Beard & McLain): the course command for a line of
/// course `chi_q` at cross-track error `e_py`, flying course `chi` (the line's course is
/// unwrapped to within pi of it); lane by lane for a group's lanes.
#[inline(always)]
pub(crate) fn line_course<L: Lane>(chi_q: L, e_py: L, chi: L, chi_inf: L, k_path: L) -> L {
    let chi_q = chi + crate::state::wrap_pi(chi_q - chi);
    chi_q - chi_inf * FRAC_2_PI * crate::math::atan(k_path * e_py)
}

/// Course command of the line follower:
/// `chi_c = chi_q - chi_inf (2/pi) atan(k_path e_py)`, with the line course `chi_q`
/// unwrapped to within pi of the current course `chi` (the result is near `chi`).
#[inline]
pub fn line_course_command(
    origin: &Vector3<f64>,
    dir: &Vector3<f64>,
    pos: &Vector3<f64>,
    chi: f64,
    chi_inf: f64,
    k_path: f64,
) -> f64 {
    LineFrame::new(dir).course_command(origin, pos, chi, chi_inf, k_path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn right_of_north_line_is_positive_and_equals_distance() {
        let o = Vector3::new(10.0, -5.0, -150.0);
        let north = Vector3::new(1.0, 0.0, 0.0);
        let (ex, ey) = line_errors(&o, &north, &Vector3::new(40.0, 7.0, -150.0));
        assert!((ex - 30.0).abs() < 1e-12 && (ey - 12.0).abs() < 1e-12);
        let (_, ey) = line_errors(&o, &north, &Vector3::new(40.0, -20.0, -150.0));
        assert!((ey + 15.0).abs() < 1e-12);
        // an oblique line: |e_py| is the distance to the line, sign right-positive
        let d = Vector3::new(1.0, 1.0, 0.0); // north-east, not unit length
        let p = Vector3::new(0.0, 10.0, 0.0); // east of the origin: right of NE travel
        let (ex, ey) = line_errors(&Vector3::zeros(), &d, &p);
        assert!((ey - 10.0 * FRAC_PI_4.cos()).abs() < 1e-12);
        assert!((ex - 10.0 * FRAC_PI_4.sin()).abs() < 1e-12);
    }

    #[test]
    fn follower_on_line_and_far_right() {
        let o = Vector3::zeros();
        let east = Vector3::new(0.0, 1.0, 0.0);
        let chi_inf = 1.0;
        let on = line_course_command(&o, &east, &Vector3::new(0.0, 50.0, 0.0), 0.3, chi_inf, 0.02);
        assert!((on - FRAC_PI_2).abs() < 1e-12);
        // far to the right of an east-bound line is south of it
        let far = line_course_command(&o, &east, &Vector3::new(-1e7, 0.0, 0.0), 1.5, chi_inf, 0.02);
        assert!((far - (FRAC_PI_2 - chi_inf)).abs() < 1e-5);
        let far_left =
            line_course_command(&o, &east, &Vector3::new(1e7, 0.0, 0.0), 1.5, chi_inf, 0.02);
        assert!((far_left - (FRAC_PI_2 + chi_inf)).abs() < 1e-5);
    }

    #[test]
    fn line_course_is_unwrapped_near_current_course() {
        // south-bound line, aircraft course just below -pi: command stays near chi
        let south = Vector3::new(-1.0, 0.0, 0.0);
        let chi = -PI + 0.1;
        let c = line_course_command(&Vector3::zeros(), &south, &Vector3::zeros(), chi, 1.0, 0.02);
        assert!((c - (-PI)).abs() < 1e-12, "{c}");
        let chi = PI - 0.1;
        let c = line_course_command(&Vector3::zeros(), &south, &Vector3::zeros(), chi, 1.0, 0.02);
        assert!((c - PI).abs() < 1e-12, "{c}");
    }
}
