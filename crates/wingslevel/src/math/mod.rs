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

use crate::lane::{Lane, component_loop_fence};

/// libm's `f` in the lanes `m` of `x`, the others kept: the kernels' way out of their
/// domain. Out of line and cold on purpose: inlined, the `f64` kernels turned the guarded
/// call into an unconditional one (LLVM treats `exp` as a speculatable intrinsic and
/// replaced the branch by a select), which cost the scalar step four libm `exp` calls
/// (~200 instructions) per step.
#[cold]
#[inline(never)]
pub(crate) fn libm_where<L: Lane>(x: L, m: L::Mask, f: fn(f64) -> f64) -> L {
    x.map_where(m, f)
}

/// [`libm_where`] of a function of two arguments (`f(y, x)` in the lanes `m`, else `r`).
#[cold]
#[inline(never)]
pub(crate) fn libm_where2<L: Lane>(y: L, x: L, m: L::Mask, r: L, f: fn(f64, f64) -> f64) -> L {
    L::select(m, y.zip(x, f), r)
}

/// `c[0] + c[1] z + c[2] z^2 + ...`, by Estrin's scheme: neighbouring terms are paired,
/// `c[2i] + c[2i+1] z`, then the pairs with `z^2`, then those with `z^4`, and so on, so
/// the dependency chain is `log2(N)` multiply-adds deep instead of Horner's `N - 1`. The
/// kernels are on the critical path of every derivative of the step (the angle of attack,
/// the stall blend, the sideslip), where the latency is the cost; the order of operations
/// is fixed, so every lane and the `f64` path give the same bits.
#[inline(always)]
pub(crate) fn poly<L: Lane, const N: usize>(z: L, c: &[f64; N]) -> L {
    const { assert!(N >= 1 && N <= 16, "poly: 1 to 16 coefficients") };
    // Four levels at most (N <= 16), each with bounds known at compile time, so the whole
    // scheme unrolls into straight-line code.
    let mut t = [L::splat(0.0); 16];
    // Level 1: the pairs of coefficients.
    for i in 0..N / 2 {
        component_loop_fence::<L>();
        t[i] = L::splat(c[2 * i + 1]) * z + c[2 * i];
    }
    if N % 2 == 1 {
        t[N / 2] = L::splat(c[N - 1]);
    }
    // Levels 2 to 4, written out with their sizes as constants (a loop over the levels
    // kept `n` a run-time value: the compiler left it rolled, ~60 scalar instructions of
    // loop control per call in the AVX2 group step).
    let n1 = const { N.div_ceil(2) };
    let n2 = const { N.div_ceil(4) };
    let n3 = const { N.div_ceil(8) };
    let z2 = z * z;
    estrin_level(&mut t, n1, z2);
    let z4 = z2 * z2;
    estrin_level(&mut t, n2, z4);
    estrin_level(&mut t, n3, z4 * z4);
    t[0]
}

/// One level of [`poly`]'s scheme on the `n` partial sums in `t` (nothing when `n` is 1):
/// `t[i] = t[2i] + t[2i+1] zp`, the odd last one carried. `t[2i]`, `t[2i+1]` are read
/// before `t[i]` is written, as `2i >= i`.
#[inline(always)]
fn estrin_level<L: Lane>(t: &mut [L; 16], n: usize, zp: L) {
    if n > 1 {
        for i in 0..n / 2 {
            component_loop_fence::<L>();
            t[i] = t[2 * i] + t[2 * i + 1] * zp;
        }
        if n % 2 == 1 {
            t[n / 2] = t[n - 1];
        }
    }
}

/// Sine and cosine, lane by lane (libm; see the module docs).
#[inline(always)]
pub fn sin_cos<L: Lane>(x: L) -> (L, L) {
    (x.map(f64::sin), x.map(f64::cos))
}

#[cfg(test)]
mod tests;
