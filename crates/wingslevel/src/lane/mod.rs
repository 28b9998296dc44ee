//! One aircraft or several in lock step: the [`Lane`] trait that the physics is written
//! against, implemented for `f64` (one aircraft) and for the packed lane types
//! [`F4`] and [`F8`] (four or eight aircraft, `[f64; N]` combined lane by lane).
//!
//! # Why a home-made lane type (and not simba, wide, pulp or `std::arch`)
//!
//! - **Bit-identity is the contract.** Every lane of a packed type performs exactly the IEEE
//!   operations the `f64` implementation performs, in the same order (Rust never contracts
//!   `a * b + c` into a fused multiply-add), so one aircraft stepped alone and the same
//!   aircraft in a batch give the same bits, and so do all dispatch levels.
//! - **Run-time dispatch needs code that is compiled per instruction set.** The packed
//!   types are plain arrays whose operations are `#[inline(always)]` loops; the batched
//!   entry points ([`isa`]) are compiled once per level with `#[target_feature]` and the
//!   compiler packs the lanes into the registers of that level (2 x SSE2, 1 x AVX2 for
//!   `F4`; 1 x AVX-512 for `F8`). `wide` (and simba's `WideF64x4`, built on it) choose
//!   their instructions at *compile* time from `cfg(target_feature)`, so inside an AVX2
//!   function of a portable build they still emit SSE2; simba's transcendental functions
//!   are lane-by-lane libm calls, the cost this module removes. `pulp` does dispatch at run
//!   time, but over its own slice-oriented SIMD traits, with no transcendental functions
//!   and an API that changes between minor versions. `std::arch` intrinsics would be
//!   written once per level (three copies of the physics, the duplication this module
//!   exists to remove), and `std::simd` is not stable.
//! - **Upkeep:** about 250 lines, no dependency, no `unsafe` outside [`isa`] and
//!   [`component_loop_fence`] (an empty inline-assembly statement).
//!
//! Branches of the model (stall blend, small airspeed, clamps) are written as
//! comparisons, masks and [`Lane::select`]; rare fallbacks (out-of-range arguments of the
//! [`crate::math`] kernels, the blend's overflow branch) are taken only when
//! [`Lane::any`] lane needs them, and then lane by lane, identically for `f64`.

mod gather;
pub mod isa;
mod packed;

pub(crate) use gather::lanes_of;
pub use packed::{F4, F8};

use std::fmt::Debug;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Lanes per [`F4`].
pub const LANES: usize = 4;

/// A 3-vector of lanes.
pub type Vec3<L> = [L; 3];

/// A 3-vector of [`F4`] lanes.
pub type V3 = Vec3<F4>;

/// One `f64` or several combined lane by lane: the arithmetic the physics is written in.
///
/// Every operation acts on each lane as the same `f64` operation would, so results are
/// bit-identical lane by lane to the `f64` implementation.
pub trait Lane:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// Per-lane booleans, from the comparisons.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// Per-lane 64-bit integers (the bit patterns, for the exponent tricks of the kernels).
    type Bits: Copy;

    /// Number of lanes.
    const WIDTH: usize;

    /// All lanes `v`.
    fn splat(v: f64) -> Self;
    /// Lane `i` (`i < WIDTH`).
    fn lane(self, i: usize) -> f64;
    /// Lane `i` set to `v` (`i < WIDTH`), the others kept.
    fn put(&mut self, i: usize, v: f64);
    /// Lane `i` set to `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// `f` applied to each lane.
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// `f` applied to each pair of lanes.
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self;

    /// Square root (IEEE, correctly rounded).
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// As [`f64::max`] (a NaN lane gives the other operand).
    fn max(self, o: Self) -> Self;
    /// As [`f64::min`].
    fn min(self, o: Self) -> Self;
    /// As [`f64::clamp`] (NaN stays NaN).
    fn clamp(self, lo: f64, hi: f64) -> Self;
    /// As [`f64::signum`].
    fn signum(self) -> Self;
    /// As [`f64::copysign`].
    fn copysign(self, sign: Self) -> Self;

    /// `self < o`, lane by lane.
    fn lt(self, o: Self) -> Self::Mask;
    /// `self <= o`.
    fn le(self, o: Self) -> Self::Mask;
    /// `self > o`.
    fn gt(self, o: Self) -> Self::Mask;
    /// `self >= o`.
    fn ge(self, o: Self) -> Self::Mask;
    /// `self == o`.
    fn eq(self, o: Self) -> Self::Mask;
    /// Lanes where `m` holds take `a`, the others `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether `m` holds in any lane.
    fn any(m: Self::Mask) -> bool;
    /// `f` applied to the lanes where `m` holds, the others kept.
    fn map_where(self, m: Self::Mask, f: impl Fn(f64) -> f64) -> Self;

    /// The bit pattern of each lane ([`f64::to_bits`]).
    fn to_bits(self) -> Self::Bits;
    /// [`f64::from_bits`] of each lane.
    fn from_bits(b: Self::Bits) -> Self;
    /// `a + (b << 52)`, wrapping, lane by lane: adds the low 12 bits of `b` to the exponent
    /// field of the number whose bits are `a`.
    fn add_shl52(a: Self::Bits, b: Self::Bits) -> Self::Bits;

    /// `e^self` ([`crate::math::exp`]).
    #[inline(always)]
    fn exp(self) -> Self {
        crate::math::exp(self)
    }
    /// Four-quadrant arc tangent of `self / x` ([`crate::math::atan2`]).
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        crate::math::atan2(self, x)
    }
    /// Arc sine ([`crate::math::asin`]).
    #[inline(always)]
    fn asin(self) -> Self {
        crate::math::asin(self)
    }
    /// Sine and cosine ([`crate::math::sin_cos`]).
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        crate::math::sin_cos(self)
    }
}

impl Lane for f64 {
    type Mask = bool;
    type Bits = u64;
    const WIDTH: usize = 1;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn put(&mut self, _i: usize, v: f64) {
        *self = v;
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, o)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f64::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        f64::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn signum(self) -> Self {
        f64::signum(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn map_where(self, m: bool, f: impl Fn(f64) -> f64) -> Self {
        if m { f(self) } else { self }
    }
    #[inline(always)]
    fn to_bits(self) -> u64 {
        f64::to_bits(self)
    }
    #[inline(always)]
    fn from_bits(b: u64) -> Self {
        f64::from_bits(b)
    }
    #[inline(always)]
    fn add_shl52(a: u64, b: u64) -> u64 {
        a.wrapping_add(b << 52)
    }
}

/// Keeps LLVM's loop vectoriser out of a loop over the components of an array of packed
/// lanes (call it once in the loop body; for `f64` it does nothing).
///
/// After the lane loops of a packed operation are unrolled, a loop such as RK4's
/// `for i in 0..13 { s[i] = x[i] + k[i] * h }` has a scalar body, and with AVX-512 enabled
/// the loop vectoriser vectorises it *across components*: eight components of one lane at
/// a time, loaded with gathers and stored with scatters (measured: 191 gathers and 64
/// scatters in the AVX-512 open-loop stepper, about half of its time, which made it
/// slower than AVX2). The vectoriser refuses a loop that contains inline assembly, so an
/// empty statement here leaves the loop to the SLP vectoriser, which packs the lanes of
/// each component into one register as intended. The statement has no instructions and
/// no operands and touches no memory, stack or flags, so values stay in registers across
/// it; it does not change any result. The compiler does not unroll a loop that holds it,
/// though (measured: RK4's 13-entry loops kept their loop control and their arrays in
/// memory), so short loops of fixed length are better written out with the fence before
/// each entry, as RK4's stage and combination are (`integrate::each_entry!`).
#[inline(always)]
pub fn component_loop_fence<L: Lane>() {
    #[cfg(any(target_arch = "x86_64", target_arch = "x86", target_arch = "aarch64"))]
    if L::WIDTH > 1 {
        // SAFETY: an empty assembly statement: no instructions, no operands, and it
        // declares that it touches no memory, stack or flags.
        unsafe { std::arch::asm!("", options(nomem, nostack, preserves_flags)) };
    }
}

/// `a * x` for a 3x3 matrix of lanes `a` (row-major `a[i][j]`), in nalgebra's order
/// (columns accumulated left to right: `(a_i0 x0 + a_i1 x1) + a_i2 x2`).
#[inline(always)]
pub fn mat_vec<L: Lane>(a: &[[L; 3]; 3], x: &Vec3<L>) -> Vec3<L> {
    [
        a[0][0] * x[0] + a[0][1] * x[1] + a[0][2] * x[2],
        a[1][0] * x[0] + a[1][1] * x[1] + a[1][2] * x[2],
        a[2][0] * x[0] + a[2][1] * x[1] + a[2][2] * x[2],
    ]
}

/// `a^T * x`, same order as nalgebra's `a.transpose() * x`.
#[inline(always)]
pub fn mat_t_vec<L: Lane>(a: &[[L; 3]; 3], x: &Vec3<L>) -> Vec3<L> {
    [
        a[0][0] * x[0] + a[1][0] * x[1] + a[2][0] * x[2],
        a[0][1] * x[0] + a[1][1] * x[1] + a[2][1] * x[2],
        a[0][2] * x[0] + a[1][2] * x[1] + a[2][2] * x[2],
    ]
}

/// `a * x` for a constant 3x3 matrix (row-major), nalgebra's order.
#[inline(always)]
pub fn const_mat_vec<L: Lane>(a: &[[f64; 3]; 3], x: &Vec3<L>) -> Vec3<L> {
    [
        x[0] * a[0][0] + x[1] * a[0][1] + x[2] * a[0][2],
        x[0] * a[1][0] + x[1] * a[1][1] + x[2] * a[1][2],
        x[0] * a[2][0] + x[1] * a[2][1] + x[2] * a[2][2],
    ]
}

/// `a x b`, nalgebra's order.
#[inline(always)]
pub fn cross<L: Lane>(a: &Vec3<L>, b: &Vec3<L>) -> Vec3<L> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
