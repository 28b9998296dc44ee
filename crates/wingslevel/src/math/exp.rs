//! `e^x` over lanes.
//!
//! `x = k ln 2 + r` with `k = round(x / ln 2)` (the round-to-nearest of `x log2(e) +
//! 1.5 * 2^52`, whose low mantissa bits are `k`), `|r| <= ln(2) / 2` (Cody-Waite split of
//! ln 2, exact `k ln2_hi`), `e^r = 1 + r + r^2 P(r)` with `P` of degree 10, and `2^k`
//! added to the exponent field. Error bound over `[-708, 709]`: 1 ulp against libm
//! (`f64::exp`), tested on a dense grid in `math::tests`. Outside that range (and for
//! NaN) the lanes fall back to `f64::exp` (overflow to infinity, subnormal results), so
//! the kernel is exact to the special cases of libm.

use super::poly;
use crate::lane::Lane;

/// Coefficients of `P` (lowest degree first), from `tools/math_coefficients.py`.
const EXP_P: [f64; 11] = [
    0.5,
    0.1666666666666667,
    0.04166666666666667,
    0.008333333333326141,
    0.0013888888888883752,
    0.00019841269874800493,
    2.4801587325533363e-05,
    2.7557255425746435e-06,
    2.7557273661348637e-07,
    2.510520637395701e-08,
    2.0914679376583935e-09,
];

/// Lowest argument of the polynomial path (below, `2^k` would be subnormal).
pub const EXP_MIN: f64 = -708.0;
/// Highest argument of the polynomial path (above, `2^k` could overflow).
pub const EXP_MAX: f64 = 709.0;

/// `e^x`, lane by lane (see the module docs for the method and the error bound).
#[inline(always)]
pub fn exp<L: Lane>(x: L) -> L {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // ln 2 = LN2_HI + LN2_LO, LN2_HI with 32 significant bits (k LN2_HI is exact).
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    let kd = x * LOG2E + SHIFT;
    let k = kd - SHIFT;
    let r = x - k * LN2_HI - k * LN2_LO;
    let y = (r * r * poly(r, &EXP_P) + r) + 1.0;
    let scaled = L::from_bits(L::add_shl52(y.to_bits(), kd.to_bits()));
    let out = !(x.ge(L::splat(EXP_MIN)) & x.le(L::splat(EXP_MAX)));
    if L::any(out) {
        L::select(out, super::libm_where(x, out, f64::exp), scaled)
    } else {
        scaled
    }
}
