//! The error covariance of the error-state filter ([`super::Estimator`]), written once over
//! the lane type: one filter (`f64`) or the filters of a closed-loop group, one per lane
//! ([`crate::lane::F4`]).
//!
//! The covariance work (the propagation `P += dt (F P + P F^T) + dt^2 F P F^T + Q` and the
//! sequential scalar updates) is about nine tenths of a filter step and is the same
//! sequence of operations for every filter, whatever its state: in a group it runs in
//! lanes, lane `l` doing exactly the operations of filter `l` alone, in the same order
//! (so a filter in a group gives the bits it gives alone). The order is that of the
//! products of the nalgebra matrices the filter was first written with: an entry of a
//! product is `a0 b0`, then `a1 b1 + that`, then `a2 b2 + that`; a column accumulation
//! starts from `+0`; a sum of terms starts from `-0` (as `Iterator::sum`).

use super::{IBA, IBG, IGM, ITH, IV, N};
use crate::lane::Lane;

/// The error covariance, by columns: `c[j][i]` is `P(i, j)`. Both triangles are kept
/// (exactly symmetric: every write sets an entry and its mirror).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance<L> {
    pub(super) c: [[L; N]; N],
}

/// The rows of a product by `F` that are not zero ([`kept_row`]), by columns within a
/// row: scratch of [`Covariance::propagate`].
pub(super) type Products<L> = [[L; N]; 12];

/// The blocks of the error-state Jacobian `F` over one step that are not zero or the
/// identity, of one filter or of a group's (rows by columns).
#[derive(Debug, Clone, Copy)]
pub(super) struct Jacobian<L> {
    /// `d(dv')/d(dtheta) = -R [f]x`.
    pub a_th: [[L; 3]; 3],
    /// The body-to-NED rotation `R` (`d(dv')/d(dba) = -R`).
    pub r: [[L; 3]; 3],
    /// `d(dtheta')/d(dtheta) = -[w]x`.
    pub neg_w_x: [[L; 3]; 3],
    /// `d(dgm')/d(dgm) = -1 / tau` (GPS drift).
    pub neg_inv_tau: L,
}

/// Where row `i` of a product by `F` is kept ([`Jacobian::times`]: the rows of `dp`,
/// `dv`, `dtheta` and the GPS drift, in that order), or `None` for a row that is zero
/// (those of the biases, the wind and the heading bias).
#[inline(always)]
const fn kept_row(i: usize) -> Option<usize> {
    match i {
        0..=8 => Some(i),
        17..=19 => Some(i - 8),
        _ => None,
    }
}

/// Entry `(i, c)` of the 3 x 3 block `a` times rows `k0..k0 + 3` of `m`, in nalgebra's
/// order.
#[inline(always)]
fn block_times<L: Lane>(
    a: &[[L; 3]; 3],
    m: &impl Fn(usize, usize) -> L,
    k0: usize,
    i: usize,
    c: usize,
) -> L {
    let mut y = a[i][0] * m(k0, c);
    y = a[i][1] * m(k0 + 1, c) + y;
    a[i][2] * m(k0 + 2, c) + y
}

impl<L: Lane> Jacobian<L> {
    /// The rows of `F m` that are not zero ([`kept_row`]) into `fm`, `m(k, c)` the entry `(k, c)` of `m` (the
    /// other rows of `F m` are zero).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // entry (row, c) of four row blocks at once
    fn times(&self, m: impl Fn(usize, usize) -> L, fm: &mut Products<L>) {
        for c in 0..N {
            for i in 0..3 {
                fm[i][c] = m(IV + i, c);
                fm[3 + i][c] =
                    block_times(&self.a_th, &m, ITH, i, c) - block_times(&self.r, &m, IBA, i, c);
                fm[6 + i][c] = block_times(&self.neg_w_x, &m, ITH, i, c) - m(IBG + i, c);
                fm[9 + i][c] = m(IGM + i, c) * self.neg_inv_tau;
            }
        }
    }
}

/// Entry `(i, j)` of a product by `F` kept as [`Jacobian::times`] gives it: zero in the
/// zero rows.
#[inline(always)]
fn entry<L: Lane>(fm: &Products<L>, i: usize, j: usize) -> Option<L> {
    kept_row(i).map(|r| fm[r][j])
}

/// `a + b` of two entries of a product by `F`, a zero row's entry being `+0` (added as
/// such: `+0 + -0` is `+0`).
#[inline(always)]
fn sum<L: Lane>(a: Option<L>, b: Option<L>) -> L {
    match (a, b) {
        (Some(a), Some(b)) => a + b,
        (Some(v), None) | (None, Some(v)) => v + 0.0,
        (None, None) => L::splat(0.0),
    }
}

impl<L: Lane> Covariance<L> {
    /// `P(i, j)`.
    #[inline(always)]
    pub(super) fn at(&self, i: usize, j: usize) -> L {
        self.c[j][i]
    }

    /// Propagate over one step of `dt` s: `P <- P + dt (F P + P F^T) + dt^2 F P F^T + Q`
    /// (the first-order `(I + F dt) P (I + F dt)^T + Q`, whose `dt^2` term keeps `P`
    /// positive semi-definite), `qd` the diagonal of `Q`; `fp` and `fpf` are scratch
    /// (every entry written before it is read).
    #[inline(always)]
    pub(super) fn propagate(
        &mut self,
        f: &Jacobian<L>,
        qd: &[L; N],
        dt: f64,
        fp: &mut Products<L>,
        fpf: &mut Products<L>,
    ) {
        // P by rows is P itself: it is kept exactly symmetric, so entry (k, c), `c[c][k]`,
        // is `c[k][c]`.
        f.times(|k, c| self.c[k][c], fp);
        // F (F P)^T: entry (k, c) of (F P)^T is entry (c, k) of F P.
        let fp = &*fp;
        f.times(|k, c| entry(fp, c, k).unwrap_or(L::splat(0.0)), fpf);
        let fpf = &*fpf;
        let dt2 = dt * dt;
        for j in 0..N {
            for i in j..N {
                let v = self.c[j][i]
                    + sum(entry(fp, i, j), entry(fp, j, i)) * dt
                    + sum(entry(fpf, i, j), entry(fpf, j, i)) * 0.5 * dt2;
                self.c[j][i] = v;
                self.c[i][j] = v;
            }
        }
        for (i, q) in qd.iter().enumerate() {
            self.c[i][i] = self.c[i][i] + *q;
        }
    }

    /// One scalar measurement `y = H dx + n`, `n ~ N(0, r)`, with `H` zero but at the
    /// entries `h` (the same indices in every lane), in the lanes `active`: `P <- P -
    /// P H^T H P / s` with `s = H P H^T + r`, returned with the gain `K = P H^T / s` and
    /// the lanes it was applied in (`active` where `s` is positive and finite; the other
    /// lanes keep `P`).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // entries (i, j) and (j, i) together
    pub(super) fn update(&mut self, h: &[(usize, L)], r: L, active: L::Mask) -> ([L; N], L::Mask) {
        let mut ph = [L::splat(0.0); N];
        for &(j, hj) in h {
            for (i, p) in ph.iter_mut().enumerate() {
                *p = hj * self.c[j][i] + *p;
            }
        }
        let mut s = L::splat(-0.0);
        for &(j, hj) in h {
            s = s + hj * ph[j];
        }
        let s = s + r;
        let ok = active & s.gt(L::splat(0.0)) & s.abs().lt(L::splat(f64::INFINITY));
        let mut k = ph;
        for v in k.iter_mut() {
            *v = *v / s;
        }
        if !L::any(ok) {
            return (k, ok);
        }
        let all = !L::any(!ok);
        for j in 0..N {
            for i in j..N {
                let old = self.c[j][i];
                let mut v = old - ph[i] * k[j];
                if !all {
                    v = L::select(ok, v, old);
                }
                self.c[j][i] = v;
                self.c[i][j] = v;
            }
        }
        (k, ok)
    }
}
