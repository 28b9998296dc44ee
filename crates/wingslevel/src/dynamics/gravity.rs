//! Gravity in body axes: `m g R_b^i^T (0, 0, 1)`, the third row of `R_b^i`.

use crate::lane::{Lane, Vec3};
use nalgebra::{Matrix3, Vector3};

/// Weight vector in body axes for mass `m`, gravity `g` and rotation body to NED `r_bi`
/// ([`gravity_lanes`] of one aircraft).
#[inline]
pub fn gravity_body(m: f64, g: f64, r_bi: &Matrix3<f64>) -> Vector3<f64> {
    let rows = std::array::from_fn(|i| std::array::from_fn(|j| r_bi[(i, j)]));
    Vector3::from(gravity_lanes(&rows, m * g))
}

/// Weight vector in body axes of one aircraft or several in lock step: `weight` (`m g`,
/// N) times the third row of the rotation body to NED `r` (row-major).
#[inline(always)]
pub fn gravity_lanes<L: Lane>(r: &[[L; 3]; 3], weight: f64) -> Vec3<L> {
    [r[2][0] * weight, r[2][1] * weight, r[2][2] * weight]
}
