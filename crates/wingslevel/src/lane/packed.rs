//! The packed lane types: `[f64; N]` combined lane by lane with `#[inline(always)]`
//! loops, which the compiler packs into the vector registers of the instruction set the
//! calling function is compiled for (see [`super::isa`]).

use super::Lane;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `[expr(i) for i in 0..n]` as a plain loop into an initialised array (`init` of the
/// element type): no closure, so nothing is left out of line in the `#[target_feature]`
/// callers (closures are compiled for the baseline instruction set; see
/// [`crate::integrate::rk4_lanes_from`]).
macro_rules! each {
    ($n:literal, $init:expr, |$i:ident| $e:expr) => {{
        let mut r = [$init; $n];
        for $i in 0..$n {
            r[$i] = $e;
        }
        r
    }};
}

macro_rules! packed {
    ($name:ident, $mask:ident, $n:literal, $doc:literal, $mdoc:literal) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name(pub [f64; $n]);

        impl Default for $name {
            /// All lanes zero.
            #[inline(always)]
            fn default() -> Self {
                $name([0.0; $n])
            }
        }

        #[doc = $mdoc]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $mask(pub [bool; $n]);

        impl $name {
            /// All lanes `v`.
            #[inline(always)]
            pub fn splat(v: f64) -> Self {
                $name([v; $n])
            }

            /// `f` applied to each lane.
            #[inline(always)]
            pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
                $name(each!($n, 0.0, |i| f(self.0[i])))
            }

            /// `f` applied to each pair of lanes.
            #[inline(always)]
            pub fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
                $name(each!($n, 0.0, |i| f(self.0[i], o.0[i])))
            }

            /// Square root of each lane.
            #[inline(always)]
            pub fn sqrt(self) -> Self {
                $name(each!($n, 0.0, |i| self.0[i].sqrt()))
            }
        }

        impl std::ops::BitAnd for $mask {
            type Output = $mask;
            #[inline(always)]
            fn bitand(self, o: $mask) -> $mask {
                $mask(each!($n, false, |i| self.0[i] & o.0[i]))
            }
        }
        impl std::ops::BitOr for $mask {
            type Output = $mask;
            #[inline(always)]
            fn bitor(self, o: $mask) -> $mask {
                $mask(each!($n, false, |i| self.0[i] | o.0[i]))
            }
        }
        impl std::ops::Not for $mask {
            type Output = $mask;
            #[inline(always)]
            fn not(self) -> $mask {
                $mask(each!($n, false, |i| !self.0[i]))
            }
        }

        packed!(@op $name, $n, Add, add, +);
        packed!(@op $name, $n, Sub, sub, -);
        packed!(@op $name, $n, Mul, mul, *);
        packed!(@op $name, $n, Div, div, /);

        impl Neg for $name {
            type Output = $name;
            #[inline(always)]
            fn neg(self) -> $name {
                $name(each!($n, 0.0, |i| -self.0[i]))
            }
        }

        impl Lane for $name {
            type Mask = $mask;
            type Bits = [u64; $n];
            const WIDTH: usize = $n;

            #[inline(always)]
            fn splat(v: f64) -> Self {
                $name([v; $n])
            }
            #[inline(always)]
            fn lane(self, i: usize) -> f64 {
                self.0[i]
            }
            #[inline(always)]
            fn put(&mut self, i: usize, v: f64) {
                self.0[i] = v;
            }
            #[inline(always)]
            fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
                let mut f = f;
                $name(each!($n, 0.0, |i| f(i)))
            }
            #[inline(always)]
            fn map(self, f: impl Fn(f64) -> f64) -> Self {
                $name(each!($n, 0.0, |i| f(self.0[i])))
            }
            #[inline(always)]
            fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
                $name(each!($n, 0.0, |i| f(self.0[i], o.0[i])))
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $name(each!($n, 0.0, |i| self.0[i].sqrt()))
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $name(each!($n, 0.0, |i| self.0[i].abs()))
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                $name(each!($n, 0.0, |i| self.0[i].max(o.0[i])))
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                $name(each!($n, 0.0, |i| self.0[i].min(o.0[i])))
            }
            #[inline(always)]
            fn clamp(self, lo: f64, hi: f64) -> Self {
                $name(each!($n, 0.0, |i| self.0[i].clamp(lo, hi)))
            }
            #[inline(always)]
            fn signum(self) -> Self {
                $name(each!($n, 0.0, |i| self.0[i].signum()))
            }
            #[inline(always)]
            fn copysign(self, sign: Self) -> Self {
                $name(each!($n, 0.0, |i| self.0[i].copysign(sign.0[i])))
            }
            #[inline(always)]
            fn lt(self, o: Self) -> $mask {
                $mask(each!($n, false, |i| self.0[i] < o.0[i]))
            }
            #[inline(always)]
            fn le(self, o: Self) -> $mask {
                $mask(each!($n, false, |i| self.0[i] <= o.0[i]))
            }
            #[inline(always)]
            fn gt(self, o: Self) -> $mask {
                $mask(each!($n, false, |i| self.0[i] > o.0[i]))
            }
            #[inline(always)]
            fn ge(self, o: Self) -> $mask {
                $mask(each!($n, false, |i| self.0[i] >= o.0[i]))
            }
            #[inline(always)]
            fn eq(self, o: Self) -> $mask {
                $mask(each!($n, false, |i| self.0[i] == o.0[i]))
            }
            #[inline(always)]
            fn select(m: $mask, a: Self, b: Self) -> Self {
                $name(each!($n, 0.0, |i| if m.0[i] { a.0[i] } else { b.0[i] }))
            }
            #[inline(always)]
            fn any(m: $mask) -> bool {
                let mut acc = false;
                for i in 0..$n {
                    acc |= m.0[i];
                }
                acc
            }
            #[inline(always)]
            fn map_where(self, m: $mask, f: impl Fn(f64) -> f64) -> Self {
                $name(each!($n, 0.0, |i| if m.0[i] { f(self.0[i]) } else { self.0[i] }))
            }
            #[inline(always)]
            fn to_bits(self) -> [u64; $n] {
                each!($n, 0u64, |i| self.0[i].to_bits())
            }
            #[inline(always)]
            fn from_bits(b: [u64; $n]) -> Self {
                $name(each!($n, 0.0, |i| f64::from_bits(b[i])))
            }
            #[inline(always)]
            fn add_shl52(a: [u64; $n], b: [u64; $n]) -> [u64; $n] {
                each!($n, 0u64, |i| a[i].wrapping_add(b[i] << 52))
            }
        }
    };
    (@op $name:ident, $n:literal, $tr:ident, $m:ident, $op:tt) => {
        impl $tr for $name {
            type Output = $name;
            #[inline(always)]
            fn $m(self, o: $name) -> $name {
                $name(each!($n, 0.0, |i| self.0[i] $op o.0[i]))
            }
        }
        impl $tr<f64> for $name {
            type Output = $name;
            #[inline(always)]
            fn $m(self, o: f64) -> $name {
                $name(each!($n, 0.0, |i| self.0[i] $op o))
            }
        }
        impl $tr<$name> for f64 {
            type Output = $name;
            #[inline(always)]
            fn $m(self, o: $name) -> $name {
                $name(each!($n, 0.0, |i| self $op o.0[i]))
            }
        }
    };
}

packed!(
    F4,
    M4,
    4,
    "Four `f64` lanes, combined lane by lane (one AVX2 register, two SSE2 registers).",
    "Per-lane booleans of [`F4`]."
);
packed!(
    F8,
    M8,
    8,
    "Eight `f64` lanes, combined lane by lane (one AVX-512 register).",
    "Per-lane booleans of [`F8`]."
);
