//! Gravity in body axes: `m g R_b^i^T (0, 0, 1)`, the third row of `R_b^i`.

use nalgebra::{Matrix3, Vector3};

/// Weight vector in body axes for mass `m`, gravity `g` and rotation body to NED `r_bi`.
#[inline]
pub fn gravity_body(m: f64, g: f64, r_bi: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(r_bi[(2, 0)], r_bi[(2, 1)], r_bi[(2, 2)]) * (m * g)
}
