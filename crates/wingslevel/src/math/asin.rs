//! Arc sine over lanes.
//!
//! For `|x| <= 1/2`, `asin(x) = x + x z P(z)` with `z = x^2`; above,
//! `asin(|x|) = pi/2 - 2 asin(s)` with `s = sqrt((1 - |x|) / 2)` (`1 - |x|` exact), the
//! same `P` on `z = s^2 <= 1/4`; `P` of degree 14, `pi/2` split in two doubles. Error
//! bound: 2 ulp against libm (`f64::asin`) over `[-1, 1]`, tested on a dense grid in
//! `math::tests`. NaN and `|x| > 1` fall back to `f64::asin` (NaN).

use super::poly;
use crate::lane::Lane;

/// Coefficients of `P` (lowest degree first), from `tools/math_coefficients.py`.
const ASIN_P: [f64; 15] = [
    0.16666666666666666,
    0.07499999999999991,
    0.0446428571428834,
    0.030381944441363808,
    0.02237215927967998,
    0.017352757477819787,
    0.013965009932053607,
    0.011549086612987425,
    0.009792751320201996,
    0.008135829925501657,
    0.00879500607648843,
    0.000380853033290726,
    0.022553563638202982,
    -0.024020544918554605,
    0.030718768995191097,
];

const PI_2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PI_2_LO: f64 = 6.123_233_995_736_766e-17;

/// Arc sine, lane by lane (see the module docs).
#[inline(always)]
pub fn asin<L: Lane>(x: L) -> L {
    let a = x.abs();
    let big = a.gt(L::splat(0.5));
    let z = L::select(big, (L::splat(1.0) - a) * 0.5, a * a);
    let s = L::select(big, z.sqrt(), a);
    let p = s * z * poly(z, &ASIN_P) + s;
    let r = L::select(big, (L::splat(PI_2_LO) - p * 2.0) + PI_2_HI, p);
    let r = r.copysign(x);
    let out = !a.le(L::splat(1.0));
    if L::any(out) {
        L::select(out, super::libm_where(x, out, f64::asin), r)
    } else {
        r
    }
}
