//! The 13-value state, the 4 inputs, and the frame and quaternion helpers.
//!
//! State layout: `(p_n, p_e, p_d, u, v, w, e0, e1, e2, e3, p, q, r)`: NED position (m),
//! ground-relative velocity in body axes (m/s), unit attitude quaternion scalar first
//! (body to NED), body rates (rad/s). nalgebra stores quaternions vector-first; the one
//! conversion lives in [`quat_of`] and [`set_quat`].

use crate::error::{Error, Result};
use crate::lane::Lane;
use crate::math;
use nalgebra::{Matrix3, SVector, UnitQuaternion, Vector3};

/// The 13-value state vector.
pub type State = SVector<f64, 13>;

/// Index of `p_n` in [`State`].
pub const PN: usize = 0;
/// Index of `p_e`.
pub const PE: usize = 1;
/// Index of `p_d`.
pub const PD: usize = 2;
/// Index of `u`.
pub const U: usize = 3;
/// Index of `v`.
pub const V: usize = 4;
/// Index of `w`.
pub const W: usize = 5;
/// Index of the quaternion scalar part `e0`.
pub const E0: usize = 6;
/// Index of `e1`.
pub const E1: usize = 7;
/// Index of `e2`.
pub const E2: usize = 8;
/// Index of `e3`.
pub const E3: usize = 9;
/// Index of `p`.
pub const P: usize = 10;
/// Index of `q`.
pub const Q: usize = 11;
/// Index of `r`.
pub const R: usize = 12;

/// Names of the state entries, in order.
pub const STATE_NAMES: [&str; 13] = [
    "p_n", "p_e", "p_d", "u", "v", "w", "e0", "e1", "e2", "e3", "p", "q", "r",
];

/// Control inputs: surfaces in rad, throttle in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// Elevator, rad.
    pub delta_e: f64,
    /// Aileron, rad.
    pub delta_a: f64,
    /// Rudder, rad.
    pub delta_r: f64,
    /// Throttle, 0..1.
    pub delta_t: f64,
}

/// Names of the inputs, in array order.
pub const INPUT_NAMES: [&str; 4] = ["delta_e", "delta_a", "delta_r", "delta_t"];

impl Inputs {
    /// From `[delta_e, delta_a, delta_r, delta_t]`.
    pub fn from_array(a: [f64; 4]) -> Self {
        Inputs {
            delta_e: a[0],
            delta_a: a[1],
            delta_r: a[2],
            delta_t: a[3],
        }
    }

    /// As `[delta_e, delta_a, delta_r, delta_t]`.
    pub fn to_array(self) -> [f64; 4] {
        [self.delta_e, self.delta_a, self.delta_r, self.delta_t]
    }

    /// Refuse non-finite inputs and throttle outside [0, 1].
    pub fn validate(&self) -> Result<()> {
        for (name, v) in INPUT_NAMES.iter().zip(self.to_array()) {
            if !v.is_finite() {
                return Err(Error::argument(name, v, "a finite number"));
            }
        }
        if !(0.0..=1.0).contains(&self.delta_t) {
            return Err(Error::argument(
                "delta_t",
                self.delta_t,
                "a throttle in [0, 1]",
            ));
        }
        Ok(())
    }
}

/// The attitude quaternion of a state (body to NED).
#[inline]
pub fn quat_of(x: &State) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(nalgebra::Quaternion::new(x[E0], x[E1], x[E2], x[E3]))
}

/// Write a quaternion into a state, scalar first.
#[inline]
pub fn set_quat(x: &mut State, q: &UnitQuaternion<f64>) {
    x[E0] = q.w;
    x[E1] = q.i;
    x[E2] = q.j;
    x[E3] = q.k;
}

/// Rotation matrix body to NED, `R_b^i`, from the (not necessarily normalised) quaternion
/// entries of a state ([`rotation_lanes`] of one aircraft).
#[inline]
pub fn rotation_body_to_ned(x: &State) -> Matrix3<f64> {
    let entries: &[f64; 13] = x.as_slice().try_into().expect("a state has 13 entries");
    let r = rotation_lanes(entries);
    Matrix3::from_fn(|i, j| r[i][j])
}

/// The rotation body to NED of one state or several in lock step, row-major: the
/// products of the (not necessarily normalised) quaternion entries, written out so the
/// stepper does not normalise twice.
#[inline(always)]
pub fn rotation_lanes<L: Lane>(x: &[L; 13]) -> [[L; 3]; 3] {
    let (e0, e1, e2, e3) = (x[E0], x[E1], x[E2], x[E3]);
    [
        [
            e1 * e1 + e0 * e0 - e2 * e2 - e3 * e3,
            (e1 * e2 - e3 * e0) * 2.0,
            (e1 * e3 + e2 * e0) * 2.0,
        ],
        [
            (e1 * e2 + e3 * e0) * 2.0,
            e2 * e2 + e0 * e0 - e1 * e1 - e3 * e3,
            (e2 * e3 - e1 * e0) * 2.0,
        ],
        [
            (e1 * e3 - e2 * e0) * 2.0,
            (e2 * e3 + e1 * e0) * 2.0,
            e3 * e3 + e0 * e0 - e1 * e1 - e2 * e2,
        ],
    ]
}

/// Quaternion (scalar first) from Euler 3-2-1 angles.
pub fn quat_from_euler(phi: f64, theta: f64, psi: f64) -> [f64; 4] {
    let (sp, cp) = (0.5 * phi).sin_cos();
    let (st, ct) = (0.5 * theta).sin_cos();
    let (ss, cs) = (0.5 * psi).sin_cos();
    [
        cs * ct * cp + ss * st * sp,
        cs * ct * sp - ss * st * cp,
        cs * st * cp + ss * ct * sp,
        ss * ct * cp - cs * st * sp,
    ]
}

/// Euler 3-2-1 angles `(phi, theta, psi)` from a scalar-first quaternion.
///
/// The arc tangents and the arc sine are the crate's kernels ([`crate::math`], within 2
/// ulp of libm), as in [`euler_from_quat_lanes`], so one state and a lane of several give
/// the same bits.
#[inline]
pub fn euler_from_quat(e: [f64; 4]) -> (f64, f64, f64) {
    euler_from_quat_lanes(e)
}

/// [`euler_from_quat`] lane by lane: `e[k]` holds quaternion entry `k` of each lane.
#[inline(always)]
pub fn euler_from_quat_lanes<L: Lane>(e: [L; 4]) -> (L, L, L) {
    let a = EulerArguments::of(e);
    let phi = math::atan2(a.phi.0, a.phi.1);
    let theta = math::asin(a.sin_theta);
    let psi = math::atan2(a.psi.0, a.psi.1);
    (phi, theta, psi)
}

/// The kernels' arguments of [`euler_from_quat_lanes`], for callers that evaluate the
/// kernels together with others in lanes: roll `atan2(phi.0, phi.1)`, pitch
/// `asin(sin_theta)`, yaw `atan2(psi.0, psi.1)`.
#[derive(Debug, Clone, Copy)]
pub struct EulerArguments<L> {
    /// `(y, x)` of the roll angle's arc tangent.
    pub phi: (L, L),
    /// The sine of the pitch angle, clamped to [-1, 1].
    pub sin_theta: L,
    /// `(y, x)` of the yaw angle's arc tangent.
    pub psi: (L, L),
}

impl<L: Lane> EulerArguments<L> {
    /// The arguments for the quaternion `e` (normalised first).
    #[inline(always)]
    pub fn of(e: [L; 4]) -> Self {
        let n = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3]).sqrt();
        let (e0, e1, e2, e3) = (e[0] / n, e[1] / n, e[2] / n, e[3] / n);
        EulerArguments {
            phi: (
                (e0 * e1 + e2 * e3) * 2.0,
                e0 * e0 + e3 * e3 - e1 * e1 - e2 * e2,
            ),
            sin_theta: ((e0 * e2 - e1 * e3) * 2.0).clamp(-1.0, 1.0),
            psi: (
                (e0 * e3 + e1 * e2) * 2.0,
                e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3,
            ),
        }
    }
}

/// Course over ground `atan2(v_e, v_n)` of the NED velocity `(v_n, v_e)`, with the
/// crate's arc tangent kernel ([`crate::math::atan2`]).
#[inline(always)]
pub fn course_of<L: Lane>(v_n: L, v_e: L) -> L {
    math::atan2(v_e, v_n)
}

/// Euler angles of a state.
#[inline]
pub fn euler(x: &State) -> (f64, f64, f64) {
    euler_from_quat([x[E0], x[E1], x[E2], x[E3]])
}

/// Build a state from position, body velocity, Euler angles and body rates.
pub fn state_from_euler(
    pos_ned: Vector3<f64>,
    uvw: Vector3<f64>,
    phi: f64,
    theta: f64,
    psi: f64,
    pqr: Vector3<f64>,
) -> State {
    let e = quat_from_euler(phi, theta, psi);
    let mut x = State::zeros();
    x[PN] = pos_ned.x;
    x[PE] = pos_ned.y;
    x[PD] = pos_ned.z;
    x[U] = uvw.x;
    x[V] = uvw.y;
    x[W] = uvw.z;
    x.as_mut_slice()[E0..=E3].copy_from_slice(&e);
    x[P] = pqr.x;
    x[Q] = pqr.y;
    x[R] = pqr.z;
    x
}

/// Whether [`validate_state`] accepts the state `x` (13 values in the [`State`] layout):
/// every entry finite ([`all_finite`]) and the quaternion's squared norm at least 1e-12
/// ([`quat_norm_ok`]). The test alone, without forming an error, for batches
/// ([`crate::batch::step_many_flat_checked`]).
#[inline]
pub fn state_ok(x: &[f64; 13]) -> bool {
    all_finite(x) && quat_norm_ok(x)
}

/// Whether the quaternion of the finite state `x` has a squared norm of at least 1e-12
/// (the part of [`state_ok`] besides finiteness; a NaN is refused).
#[inline]
pub fn quat_norm_ok(x: &[f64; 13]) -> bool {
    let n2 = x[E0] * x[E0] + x[E1] * x[E1] + x[E2] * x[E2] + x[E3] * x[E3];
    n2 >= 1e-12
}

/// Whether every value of `v` is finite: one pass without branches, in vector registers.
/// `v * 0` is (signed) zero for a finite value and NaN for an infinite or NaN one, and a
/// NaN stays in a sum, so eight running sums of those products are all zero exactly when
/// every value is finite.
#[inline]
pub fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 8];
    let mut blocks = v.chunks_exact(8);
    for b in &mut blocks {
        for i in 0..8 {
            acc[i] += b[i] * 0.0;
        }
    }
    for (a, x) in acc.iter_mut().zip(blocks.remainder()) {
        *a += x * 0.0;
    }
    acc.iter().fold(0.0, |s, a| s + a) == 0.0
}

/// Refuse a state that cannot be flown: non-finite entries or a (near) zero quaternion.
pub fn validate_state(x: &State) -> Result<()> {
    if state_ok(&x.data.0[0]) {
        return Ok(());
    }
    for (i, v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(Error::State {
                name: STATE_NAMES[i].into(),
                reason: format!("must be finite, got {v}"),
            });
        }
    }
    let n2 = x[E0] * x[E0] + x[E1] * x[E1] + x[E2] * x[E2] + x[E3] * x[E3];
    if n2 < 1e-12 {
        return Err(Error::State {
            name: "e0..e3".into(),
            reason: "the attitude quaternion has zero norm".into(),
        });
    }
    Ok(())
}

/// Wrap an angle to (-pi, pi] (lane by lane for a group's lanes).
#[inline(always)]
pub fn wrap_pi<L: Lane>(a: L) -> L {
    use std::f64::consts::{PI, TAU};
    // For |a| < 2 pi, `a % TAU` is `a` exactly, so `rem_euclid` reduces to the one
    // conditional addition below: the same result bit for bit without the `fmod` call
    // (the common case: differences of angles already in (-pi, pi]). Larger angles (and
    // NaN) go through `rem_euclid`.
    let small = a.abs().lt(L::splat(TAU));
    let mut w = L::select(a.lt(L::splat(0.0)), a + TAU, a);
    if L::any(!small) {
        w = L::select(small, w, a.map(|v| v.rem_euclid(TAU)));
    }
    L::select(w.gt(L::splat(PI)), w - TAU, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_is_every_value_finite() {
        // Every length up to past two blocks of eight, the odd value at every place,
        // among finite values of every size (the largest, the smallest subnormal, -0).
        let finite = [
            1.0,
            -0.0,
            f64::MAX,
            -f64::MAX,
            5e-324,
            -3.5,
            1e300,
            0.0,
            7.0,
        ];
        for n in 0..20 {
            let v: Vec<f64> = (0..n).map(|i| finite[i % finite.len()]).collect();
            assert!(all_finite(&v), "n = {n}");
            assert_eq!(all_finite(&v), v.iter().all(|x| x.is_finite()));
            for i in 0..n {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN] {
                    let mut w = v.clone();
                    w[i] = bad;
                    assert!(!all_finite(&w), "n = {n}, value {bad} at {i}");
                }
            }
        }
    }

    #[test]
    fn euler_quaternion_round_trip() {
        for &(phi, theta, psi) in &[
            (0.1, -0.2, 0.3),
            (-1.2, 0.7, -2.9),
            (3.0, -1.4, 1.0),
            (0.0, 0.0, 3.1),
        ] {
            let e = quat_from_euler(phi, theta, psi);
            let (a, b, c) = euler_from_quat(e);
            assert!((a - phi).abs() < 1e-12 && (b - theta).abs() < 1e-12);
            assert!((wrap_pi(c - psi)).abs() < 1e-12);
        }
    }

    #[test]
    fn rotation_matches_euler_matrix_of_physics_md() {
        let (phi, th, ps) = (0.3_f64, -0.25_f64, 1.1_f64);
        let x = state_from_euler(
            Vector3::zeros(),
            Vector3::zeros(),
            phi,
            th,
            ps,
            Vector3::zeros(),
        );
        let r = rotation_body_to_ned(&x);
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = th.sin_cos();
        let (ss, cs) = ps.sin_cos();
        let expect = Matrix3::new(
            ct * cs,
            sf * st * cs - cf * ss,
            cf * st * cs + sf * ss, //
            ct * ss,
            sf * st * ss + cf * cs,
            cf * st * ss - sf * cs, //
            -st,
            sf * ct,
            cf * ct,
        );
        assert!((r - expect).abs().max() < 1e-14);
        // nalgebra's quaternion agrees with the hand-written matrix (scalar-first order)
        let q = quat_of(&x);
        assert!((q.to_rotation_matrix().into_inner() - expect).abs().max() < 1e-14);
    }

    #[test]
    fn wrap_fast_path_matches_rem_euclid_bitwise() {
        use std::f64::consts::{PI, TAU};
        let slow = |a: f64| {
            let mut w = a.rem_euclid(TAU);
            if w > PI {
                w -= TAU;
            }
            w
        };
        let mut v = vec![
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            -1e-17,
            PI,
            -PI,
            TAU,
            -TAU,
            f64::NAN,
            f64::INFINITY,
        ];
        v.extend([TAU, PI, 1.0].iter().flat_map(|&x| {
            let up = f64::from_bits(x.to_bits() + 1);
            let dn = f64::from_bits(x.to_bits() - 1);
            [up, dn, -up, -dn]
        }));
        let mut s = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..100_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            v.push((s as f64 / u64::MAX as f64 - 0.5) * 30.0);
        }
        for a in v {
            assert_eq!(wrap_pi(a).to_bits(), slow(a).to_bits(), "{a:e}");
        }
    }

    #[test]
    fn wrap_is_half_open() {
        use std::f64::consts::PI;
        assert!((wrap_pi(PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    }
}
