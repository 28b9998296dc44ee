//! Transcendental functions over [`Lane`]s, the ones the model needs, as polynomial
//! kernels with a stated and tested error bound (against libm, the `f64` methods of std):
//!
//! | function | method | bound (tested) | fallback to libm |
//! |---|---|---|---|
//! | [`exp`] | Cody-Waite + degree-10 polynomial + exponent bits | 1 ulp on [-708, 709] | outside, NaN |
//! | [`atan2`] | octant reduction + degree-12 polynomial in `t^2` | 2 ulp | zeros, infinities, NaN |
//! | [`atan`] | [`atan2`]`(x, 1)` | 2 ulp | as [`atan2`] |
//! | [`asin`] | half-angle above 1/2 + degree-14 polynomial in `x^2` | 2 ulp on [-1, 1] | NaN, `\|x\| > 1` |
//! | [`sin_cos`] | libm lane by lane | exact to libm | - |
//!
//! The `f64` path and the packed lanes run the same kernels (the same operations in the
//! same order, no fused multiply-add), so one aircraft stepped alone and in a batch give
//! the same bits. The closed loop's own per-step calls use them too: the Euler angles and
//! course of the state, the line and orbit followers' arc tangents, the gusts' decay. Fallback lanes are computed by libm, lane by lane, only when
//! [`Lane::any`] lane needs it. The coefficients come from
//! `crates/wingslevel/tools/math_coefficients.py` (Chebyshev interpolants, mpmath).
//!
//! `sin_cos` is not a kernel: the step evaluates it only for the degenerate lanes of the
//! aerodynamics (zero `u_r, w_r`, airspeed below `VA_MIN`), where alpha is `+-0` or
//! `+-pi`, under an [`Lane::any`] guard, so a kernel would not be faster.

mod asin;
mod atan2;
mod exp;

pub use asin::asin;
pub use atan2::{atan, atan2};
pub use exp::{EXP_MAX, EXP_MIN, exp};

use crate::lane::Lane;

/// `c[0] + z (c[1] + z (c[2] + ...))`, Horner's scheme.
#[inline(always)]
pub(crate) fn poly<L: Lane, const N: usize>(z: L, c: &[f64; N]) -> L {
    let mut acc = L::splat(c[N - 1]);
    for &ci in c[..N - 1].iter().rev() {
        acc = acc * z + ci;
    }
    acc
}

/// Sine and cosine, lane by lane (libm; see the module docs).
#[inline(always)]
pub fn sin_cos<L: Lane>(x: L) -> (L, L) {
    (x.map(f64::sin), x.map(f64::cos))
}

#[cfg(test)]
mod tests;
