//! Four aircraft in lock step: a `[f64; 4]` value type whose arithmetic is lane by lane,
//! so that the same expression written for `f64` and for [`F4`] performs, in every lane,
//! exactly the same IEEE operations in the same order. The batched stepper
//! ([`crate::Dynamics::step4`]) is written with it: its lanes are bit-identical to
//! [`crate::Dynamics::step`], while the compiler packs the lanes into SIMD registers and
//! the processor overlaps the four dependency chains (libm calls stay one per lane).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Lanes per [`F4`].
pub const LANES: usize = 4;

/// Four `f64` lanes, combined lane by lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F4(pub [f64; LANES]);

impl F4 {
    /// All lanes `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        F4([v; LANES])
    }

    /// `f` applied to each lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        F4([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }

    /// `f` applied to each pair of lanes.
    #[inline(always)]
    pub fn zip(self, o: F4, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0, o.0);
        F4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }

    /// Square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
}

macro_rules! lane_op {
    ($tr:ident, $m:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $m(self, o: F4) -> F4 {
                let (a, b) = (self.0, o.0);
                F4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
        impl $tr<f64> for F4 {
            type Output = F4;
            #[inline(always)]
            fn $m(self, o: f64) -> F4 {
                let a = self.0;
                F4([a[0] $op o, a[1] $op o, a[2] $op o, a[3] $op o])
            }
        }
        impl $tr<F4> for f64 {
            type Output = F4;
            #[inline(always)]
            fn $m(self, o: F4) -> F4 {
                let b = o.0;
                F4([self $op b[0], self $op b[1], self $op b[2], self $op b[3]])
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        self.map(|v| -v)
    }
}

/// A 3-vector of lanes.
pub type V3 = [F4; 3];

/// `a * x` for a 3x3 matrix of lanes `a` (row-major `a[i][j]`), in nalgebra's order
/// (columns accumulated left to right: `(a_i0 x0 + a_i1 x1) + a_i2 x2`).
#[inline(always)]
pub fn mat_vec(a: &[[F4; 3]; 3], x: &V3) -> V3 {
    [
        a[0][0] * x[0] + a[0][1] * x[1] + a[0][2] * x[2],
        a[1][0] * x[0] + a[1][1] * x[1] + a[1][2] * x[2],
        a[2][0] * x[0] + a[2][1] * x[1] + a[2][2] * x[2],
    ]
}

/// `a^T * x`, same order as nalgebra's `a.transpose() * x`.
#[inline(always)]
pub fn mat_t_vec(a: &[[F4; 3]; 3], x: &V3) -> V3 {
    [
        a[0][0] * x[0] + a[1][0] * x[1] + a[2][0] * x[2],
        a[0][1] * x[0] + a[1][1] * x[1] + a[2][1] * x[2],
        a[0][2] * x[0] + a[1][2] * x[1] + a[2][2] * x[2],
    ]
}

/// `a * x` for a constant 3x3 matrix (row-major), nalgebra's order.
#[inline(always)]
pub fn const_mat_vec(a: &[[f64; 3]; 3], x: &V3) -> V3 {
    [
        a[0][0] * x[0] + a[0][1] * x[1] + a[0][2] * x[2],
        a[1][0] * x[0] + a[1][1] * x[1] + a[1][2] * x[2],
        a[2][0] * x[0] + a[2][1] * x[1] + a[2][2] * x[2],
    ]
}

/// `a x b`, nalgebra's order.
#[inline(always)]
pub fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
