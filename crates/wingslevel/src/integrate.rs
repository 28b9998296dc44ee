//! Classical fourth-order Runge-Kutta with a fixed step, on nalgebra vectors ([`rk4`]) and
//! on arrays of [`Lane`]s ([`rk4_lanes_from`], the form the aircraft model is stepped in).

use crate::lane::{Lane, component_loop_fence};
use nalgebra::SVector;

/// One RK4 step of `dt` for `xdot = f(x)`; `f` is evaluated at all four stages.
#[inline]
pub fn rk4<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    x: &SVector<f64, N>,
    dt: f64,
) -> SVector<f64, N> {
    let k1 = f(x);
    rk4_from(f, x, k1, dt)
}

/// [`rk4`] with the first stage `k1 = f(x)` already evaluated.
#[inline]
pub fn rk4_from<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    x: &SVector<f64, N>,
    k1: SVector<f64, N>,
    dt: f64,
) -> SVector<f64, N> {
    let k2 = f(&(x + k1 * (0.5 * dt)));
    let k3 = f(&(x + k2 * (0.5 * dt)));
    let k4 = f(&(x + k3 * dt));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
}

/// [`rk4_from`] on an array of lanes (one aircraft or several in lock step): the same
/// operations in the same order, entry by entry ([`rk4_stage`], [`rk4_combine`]).
///
/// Hot callers compiled per instruction set (`#[target_feature]`, [`crate::lane::isa`])
/// call the stages themselves rather than this function: a closure `f` is compiled for the
/// baseline instruction set and, being large, is not inlined into the caller, so its
/// three calls would run without the caller's vector registers.
#[inline(always)]
pub fn rk4_lanes_from<L: Lane, const N: usize>(
    f: impl Fn(&[L; N]) -> [L; N],
    x: &[L; N],
    k1: [L; N],
    dt: f64,
) -> [L; N] {
    let k2 = f(&rk4_stage(x, &k1, 0.5 * dt));
    let k3 = f(&rk4_stage(x, &k2, 0.5 * dt));
    let k4 = f(&rk4_stage(x, &k3, dt));
    rk4_combine(x, &k1, &k2, &k3, &k4, dt)
}

/// `$body` for each `$i` in `0..$n` (`$n` a constant of at most 16), written out as
/// straight-line code with [`component_loop_fence`] before each: a loop over the entries
/// with the fence in it is not unrolled by the compiler (its loop control was ~40 % of the
/// instructions of RK4's stage and combination loops in the AVX2 group step), and a loop
/// without the fence is vectorised across entries under AVX-512.
macro_rules! each_entry {
    ($n:expr, $lane:ty, |$i:ident| $body:expr) => {
        each_entry!(@ $n, $lane, $i, $body; 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15)
    };
    (@ $n:expr, $lane:ty, $i:ident, $body:expr; $($k:literal)*) => {
        $(
            if $k < $n {
                let $i: usize = $k;
                component_loop_fence::<$lane>();
                $body;
            }
        )*
    };
}

/// The RK4 stage point `x + k h`, entry by entry (lanes packed per entry:
/// [`component_loop_fence`]).
#[inline(always)]
pub fn rk4_stage<L: Lane, const N: usize>(x: &[L; N], k: &[L; N], h: f64) -> [L; N] {
    const { assert!(N <= 16, "rk4_stage: at most 16 entries") };
    // Filled entry by entry from zeros, not from a copy of `x`: the copy of a large array
    // is a call to memcpy (with the combination's, four per step: 5 % of the instructions
    // of an AVX2 group step).
    let mut s = [L::splat(0.0); N];
    each_entry!(N, L, |i| s[i] = x[i] + k[i] * h);
    s
}

/// The RK4 update `x + (k1 + (k2 + k3) 2 + k4) dt / 6`, entry by entry (lanes packed per
/// entry: [`component_loop_fence`]).
#[inline(always)]
pub fn rk4_combine<L: Lane, const N: usize>(
    x: &[L; N],
    k1: &[L; N],
    k2: &[L; N],
    k3: &[L; N],
    k4: &[L; N],
    dt: f64,
) -> [L; N] {
    const { assert!(N <= 16, "rk4_combine: at most 16 entries") };
    let mut n = [L::splat(0.0); N];
    each_entry!(N, L, |i| n[i] =
        x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (dt / 6.0));
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_fourth_order_on_harmonic_oscillator() {
        // x'' = -x, exact x = cos t; global error must shrink ~16x when dt halves.
        let f = |s: &SVector<f64, 2>| SVector::<f64, 2>::new(s[1], -s[0]);
        let err = |dt: f64| {
            let n = (2.0 / dt).round() as usize;
            let mut x = SVector::<f64, 2>::new(1.0, 0.0);
            for _ in 0..n {
                x = rk4(f, &x, dt);
            }
            (x[0] - 2.0f64.cos()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }
}
