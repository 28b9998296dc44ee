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

/// The rows `lo..hi` of the error state in segments over which [`kept_row`] is the same
/// kind: `Some(o)` where row `i` is kept as `i - o`, `None` where it is zero.
const ROW_SEGMENTS: [(usize, usize, Option<usize>); 4] = [
    (0, 9, Some(0)),
    (9, 17, None),
    (17, 20, Some(8)),
    (20, N, None),
];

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
        // Entry (i, j), i >= j: `entry(fp, i, j)` is `fp[i - o][j]` in a segment of kept
        // rows with offset `o` and zero elsewhere, and `entry(fp, j, i)` is `fp[r][i]`
        // when row `j` is kept as `r`. Both are fixed over a segment, so each segment's
        // loop has no test per entry.
        let mut set = |i: usize, j: usize, a: Option<L>, b: Option<L>, a2, b2| {
            let v = self.c[j][i] + sum(a, b) * dt + sum(a2, b2) * 0.5 * dt2;
            self.c[j][i] = v;
            self.c[i][j] = v;
        };
        for j in 0..N {
            let rj = kept_row(j);
            for &(lo, hi, off) in &ROW_SEGMENTS {
                let lo = lo.max(j);
                match (off, rj) {
                    (Some(o), Some(r)) => {
                        for i in lo..hi {
                            let (a, b) = (fp[i - o][j], fp[r][i]);
                            set(i, j, Some(a), Some(b), Some(fpf[i - o][j]), Some(fpf[r][i]));
                        }
                    }
                    (Some(o), None) => {
                        for i in lo..hi {
                            set(i, j, Some(fp[i - o][j]), None, Some(fpf[i - o][j]), None);
                        }
                    }
                    (None, Some(r)) => {
                        for i in lo..hi {
                            set(i, j, None, Some(fp[r][i]), None, Some(fpf[r][i]));
                        }
                    }
                    (None, None) => {
                        for i in lo..hi {
                            set(i, j, None, None, None, None);
                        }
                    }
                }
            }
        }
        for (i, q) in qd.iter().enumerate() {
            self.c[i][i] = self.c[i][i] + *q;
        }
    }

    /// `P(i, j) <- keep(P(i, j), P(i, j) - ph_i k_j)` on and below the diagonal, mirrored.
    /// The entries are independent, so the column's loop is unrolled by three (each entry
    /// gets the same operations; the loop's own counting is shared).
    #[inline(always)]
    fn subtract(&mut self, ph: &[L; N], k: &[L; N], keep: impl Fn(L, L) -> L) {
        for (j, &kj) in k.iter().enumerate() {
            let mut entry = |i: usize| {
                let old = self.c[j][i];
                let v = keep(old, old - ph[i] * kj);
                self.c[j][i] = v;
                self.c[i][j] = v;
            };
            let mut i = j;
            while i + 3 <= N {
                entry(i);
                entry(i + 1);
                entry(i + 2);
                i += 3;
            }
            while i < N {
                entry(i);
                i += 1;
            }
        }
    }

    /// One scalar measurement `y = H dx + n`, `n ~ N(0, r)`, with `H` zero but at the
    /// entries `h` (the same indices in every lane), in the lanes `active`: `P <- P -
    /// P H^T H P / s` with `s = H P H^T + r`, the gain `K = P H^T / s` written into `k`
    /// (an out-parameter: returned by value, its 21 lanes were copied once more), and the
    /// lanes it was applied in returned (`active` where `s` is positive and finite; the
    /// other lanes keep `P`).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // entries (i, j) and (j, i) together
    pub(super) fn update(
        &mut self,
        h: &[(usize, L)],
        r: L,
        active: L::Mask,
        k: &mut [L; N],
    ) -> L::Mask {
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
        for (v, p) in k.iter_mut().zip(&ph) {
            *v = *p / s;
        }
        if !L::any(ok) {
            return ok;
        }
        // Two copies of the triangle loop, so that the usual one (every lane applies the
        // update) has no test per entry.
        if L::any(!ok) {
            self.subtract(&ph, k, |old, v| L::select(ok, v, old));
        } else {
            self.subtract(&ph, k, |_, v| v);
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_segments_are_kept_row() {
        let mut next = 0;
        for (lo, hi, off) in ROW_SEGMENTS {
            assert_eq!(lo, next, "the segments cover the rows in order");
            for i in lo..hi {
                assert_eq!(kept_row(i), off.map(|o| i - o), "row {i}");
            }
            next = hi;
        }
        assert_eq!(next, N);
    }
}
