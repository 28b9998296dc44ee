//! Four-quadrant arc tangent over lanes.
//!
//! With `n = min(|y|, |x|)`, `d = max(|y|, |x|)`: `atan(n / d)` for `n / d <= tan(pi/8)`,
//! else `pi/4 + atan(t)` with `t = (n - d) / (n + d)` (one division either way), where
//! `atan(t) = t + t z P(z)`, `z = t^2 <= tan(pi/8)^2`, `P` of degree 12. The octant is
//! restored as `(c_lo +- atan) + c_hi` with `c in {0, pi/4, pi/2, 3pi/4, pi}` split in
//! two doubles. Error bound: 2 ulp against libm (`f64::atan2`), tested on dense grids in
//! `math::tests`. Zeros, infinities and NaN fall back to `f64::atan2`.

use super::poly;
use crate::lane::Lane;

/// Coefficients of `P` (lowest degree first), from `tools/math_coefficients.py`.
const ATAN_P: [f64; 13] = [
    -0.3333333333333333,
    0.19999999999999993,
    -0.14285714285711518,
    0.11111111110754729,
    -0.0909090906700999,
    0.07692306736000173,
    -0.06666642020055166,
    0.058819252531928636,
    -0.05258041554297779,
    0.04719395030027433,
    -0.04104436265755082,
    0.030635704112969498,
    -0.01391822929102443,
];

/// `tan(pi / 8)`.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// `pi / 4`, `pi / 2` and `pi`, each as `hi + lo`.
const PI_4_HI: f64 = std::f64::consts::FRAC_PI_4;
const PI_4_LO: f64 = 3.061_616_997_868_383e-17;
const PI_2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PI_2_LO: f64 = 6.123_233_995_736_766e-17;
const PI_HI: f64 = std::f64::consts::PI;
const PI_LO: f64 = 1.224_646_799_147_353_2e-16;

/// Arc tangent, lane by lane: [`atan2`]`(x, 1)` (the same bound).
#[inline(always)]
pub fn atan<L: Lane>(x: L) -> L {
    atan2(x, L::splat(1.0))
}

/// Four-quadrant arc tangent of `y / x`, lane by lane (see the module docs).
#[inline(always)]
pub fn atan2<L: Lane>(y: L, x: L) -> L {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay.gt(ax);
    let n = L::select(swap, ax, ay);
    let d = L::select(swap, ay, ax);
    let big = n.gt(d * TAN_PI_8);
    let t = L::select(big, n - d, n) / L::select(big, n + d, d);
    let z = t * t;
    let a = t * z * poly(z, &ATAN_P) + t;
    let zero = L::splat(0.0);
    let x_neg = L::splat(1.0).copysign(x).lt(zero);
    // atan(n / d) = a + (pi/4 if big); the octant: swap -> pi/2 - that; x < 0 -> pi - that.
    let (base_hi, base_lo) = (
        L::select(big, L::splat(PI_4_HI), zero),
        L::select(big, L::splat(PI_4_LO), zero),
    );
    let flip = (swap & !x_neg) | (!swap & x_neg); // the angle enters negated
    let (c_hi, c_lo) = {
        // offset in units of the split constants: none, pi/2 (swap), pi (x < 0), pi/2 (both)
        let half = swap;
        let full = x_neg & !swap;
        (
            L::select(
                full,
                L::splat(PI_HI),
                L::select(half, L::splat(PI_2_HI), zero),
            ),
            L::select(
                full,
                L::splat(PI_LO),
                L::select(half, L::splat(PI_2_LO), zero),
            ),
        )
    };
    let angle = L::select(flip, -a, a);
    let b_hi = L::select(flip, -base_hi, base_hi);
    let b_lo = L::select(flip, -base_lo, base_lo);
    // Small terms first, the large ones last.
    let r = ((c_lo + b_lo) + angle) + (b_hi + c_hi);
    let r = r.copysign(y);
    let out = !(d.gt(zero) & d.lt(L::splat(f64::INFINITY))) | !n.ge(zero);
    if L::any(out) {
        super::libm_where2(y, x, out, r, f64::atan2)
    } else {
        r
    }
}
