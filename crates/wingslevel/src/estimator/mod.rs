//! State estimation: an error-state extended Kalman filter (a GPS/INS with magnetometer,
//! barometer and pitot aiding) on a quaternion attitude.
//!
//! # Why not the chapter-8 filters
//! Beard & McLain's chapter-8 attitude EKF predicts the accelerometers from the rates and
//! airspeed assuming `beta ~ 0` (no side force), and its position/wind filter uses the
//! wind-triangle pseudo-measurements, again with `beta = 0`. Under RATC the aircraft skids
//! at 10-20 deg for whole turns: the side force is then read as bank and the course as
//! heading, which biases roll and heading by about the sideslip. This filter makes neither
//! assumption:
//! - the accelerometer is the *input* of the velocity propagation (strapdown
//!   mechanisation, `v' = R f + g`), whatever the side force is, so no aerodynamic model
//!   enters the attitude;
//! - the tilt is corrected through GPS velocity (the accelerations the GPS sees must match
//!   `R f + g`), the heading by the magnetometer (full three-axis field, with an estimated
//!   constant heading bias) and, in manoeuvres, by GPS;
//! - the airspeed enters as its magnitude `|v - w|` (3-D, no direction assumed), which
//!   estimates the horizontal wind without the wind triangle;
//! - the sideslip given to the autopilot is `asin(v_r / |v_r|)` of the estimated
//!   air-relative velocity `R^T (v - w)`.
//!
//! # Model
//! Nominal state: position and velocity NED, attitude quaternion body to NED, gyro and
//! accelerometer biases, horizontal wind, GPS position drift (Gauss-Markov, the sensor's
//! time constant), magnetic heading bias. Error state (21): `dp, dv, dtheta` (attitude error
//! in body axes, `R_true = R exp([dtheta]x)`), `dbg, dba, dw_n, dw_e, dgm (3), dbm`.
//! Propagation every step with the IMU sample (first-order covariance propagation
//! `P += dt (F P + P F^T) + Q`, written by blocks); updates by sequential scalar
//! measurements injected at once (barometer, pitot and magnetometer every step, GPS
//! position and velocity per fix, compared with the nominal state kept from the fix's
//! time when the GPS has latency). Process and measurement noise come from the
//! [`SensorConfig`] itself, so the filter's model is the sensors' model except for what is
//! not modelled: gusts (seen by the pitot) enter as wind random walk.
//!
//! # In groups
//! The covariance work (about nine tenths of a step) is the same sequence of operations
//! for every filter; it is written once over the lane type (`covariance.rs`). A closed-loop
//! group of aircraft runs its filters' covariances in the lanes of [`F4`], the nominal
//! states (quaternion, biases, wind) filter by filter; a measurement a filter does not
//! have at a step (no GPS fix, a pitot reading below 5 m/s) leaves its lane untouched.
//! Each filter gets the bits it gets alone.

use crate::lane::isa::{self, on_level};
use crate::lane::{F4, LANES, Lane};
use crate::sensors::{Readings, SensorConfig, rot_z};
use crate::state::{self, State};
pub(crate) use covariance::Covariance;
use covariance::{Jacobian, Products};
use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, UnitQuaternion, Vector3};
use std::cell::RefCell;
use std::collections::VecDeque;

pub mod beard_ch8;
mod covariance;
#[cfg(test)]
mod tests;

pub use beard_ch8::BeardCh8;

/// Which estimator the sensors feed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EstimatorKind {
    /// The 21-state error-state EKF of this module (no `beta ~ 0` assumption).
    #[default]
    ErrorState,
    /// Beard & McLain's chapter-8 baseline ([`BeardCh8`]: attitude EKF on the
    /// accelerometer model and GPS smoother with the wind triangle, both assuming
    /// `beta ~ 0`).
    BeardCh8,
}

impl EstimatorKind {
    /// `"es_ekf"` or `"beard_ch8"`.
    pub fn from_name(name: &str) -> crate::error::Result<Self> {
        match name {
            "es_ekf" => Ok(EstimatorKind::ErrorState),
            "beard_ch8" => Ok(EstimatorKind::BeardCh8),
            _ => Err(crate::error::Error::argument(
                "estimator",
                name,
                "'es_ekf' or 'beard_ch8'",
            )),
        }
    }

    /// The name [`EstimatorKind::from_name`] reads.
    pub fn name(&self) -> &'static str {
        match self {
            EstimatorKind::ErrorState => "es_ekf",
            EstimatorKind::BeardCh8 => "beard_ch8",
        }
    }
}

/// Size of the error state.
pub const N: usize = 21;
/// Error-state index of `dp`.
pub const IP: usize = 0;
/// Index of `dv`.
pub const IV: usize = 3;
/// Index of `dtheta`.
pub const ITH: usize = 6;
/// Index of the gyro bias.
pub const IBG: usize = 9;
/// Index of the accelerometer bias.
pub const IBA: usize = 12;
/// Index of the wind (north, east).
pub const IW: usize = 15;
/// Index of the GPS drift.
pub const IGM: usize = 17;
/// Index of the magnetic heading bias.
pub const IBM: usize = 20;

type Cov = SMatrix<f64, N, N>;
type Vn = SVector<f64, N>;

/// Wind random-walk density, m/s/sqrt(s): lets the wind states follow slow changes of the
/// wind (a tuning, not a sensor figure).
pub const WIND_WALK: f64 = 0.05;
/// Airspeed deviation allowed for gusts in the pitot update, m/s (a tuning: gusts are not
/// states of the filter, so the airspeed they add is treated as measurement noise).
pub const GUST_VA_SIGMA: f64 = 0.5;
/// Smallest variance used for any noise (keeps a perfect sensor from dividing by zero).
const VAR_MIN: f64 = 1e-12;

/// What the estimator gives the guidance and the autopilot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Position NED, m.
    pub pos: Vector3<f64>,
    /// Velocity NED, m/s.
    pub vel: Vector3<f64>,
    /// Euler angles (phi, theta, psi), rad.
    pub euler: [f64; 3],
    /// Body rates, gyro minus estimated bias, rad/s.
    pub rates: Vector3<f64>,
    /// Airspeed (pitot), m/s.
    pub va: f64,
    /// Sideslip of the estimated air-relative velocity, rad.
    pub beta: f64,
    /// Course over ground, rad.
    pub chi: f64,
    /// Ground speed, m/s.
    pub vg: f64,
    /// Horizontal wind (north, east), m/s.
    pub wind: [f64; 2],
}

/// The error-state EKF.
#[derive(Debug, Clone)]
pub struct Estimator {
    dt: f64,
    g: f64,
    q: UnitQuaternion<f64>,
    p: Vector3<f64>,
    v: Vector3<f64>,
    bg: Vector3<f64>,
    ba: Vector3<f64>,
    wind: [f64; 2],
    gm: Vector3<f64>,
    bm: f64,
    cov: Covariance<f64>,
    qd: Vn,
    gm_decay: f64,
    inv_tau: f64,
    mag0: Vector3<f64>,
    r_gps: [f64; 6],
    r_baro: f64,
    r_mag: f64,
    pitot_sigma_pa: f64,
    rho: f64,
    /// Nominal (position, velocity) of the last steps, newest last, for late GPS fixes.
    past: VecDeque<(Vector3<f64>, Vector3<f64>)>,
    keep: usize,
    last_rates: Vector3<f64>,
    last_va: f64,
    /// The offsets of the current GPS fix (nominal now minus at the fix's time: position,
    /// velocity), set by its first measurement of a step.
    gps_off: (Vector3<f64>, Vector3<f64>),
}

/// One scalar measurement of a filter ([`Estimator::measurement`]): the values of `H` at
/// the indices [`SLOTS`] gives for it, the innovation and its variance.
#[derive(Debug, Clone, Copy)]
struct Scalar {
    h: [f64; 5],
    y: f64,
    r: f64,
}

/// The scalar measurements of a step, in the order they are applied, by the error-state
/// indices of their non-zero `H` entries: barometer; pitot; magnetometer x, y, z; GPS
/// position N, E, D (with the drift); GPS velocity N, E, D.
const SLOTS: [&[usize]; 11] = [
    &[IP + 2],
    &[IV, IV + 1, IV + 2, IW, IW + 1],
    &[ITH, ITH + 1, ITH + 2, IBM],
    &[ITH, ITH + 1, ITH + 2, IBM],
    &[ITH, ITH + 1, ITH + 2, IBM],
    &[IP, IGM],
    &[IP + 1, IGM + 1],
    &[IP + 2, IGM + 2],
    &[IV],
    &[IV + 1],
    &[IV + 2],
];
/// The first GPS slot of [`SLOTS`].
const GPS_SLOT: usize = 5;

impl Estimator {
    /// A filter for the sensors `c` sampled every `dt` s (air density `rho`, gravity `g`),
    /// started at the attitude and velocity of the state `x0` (as after an alignment) and
    /// at its position plus `gps_drift`, the GPS drift at the start (the position comes
    /// from the GPS: its error is the drift, which the prior states: `Var(dp) =
    /// drift^2 + (0.5 m)^2`, `Cov(dp, dgm) = -drift^2`), with the sensors' own prior on
    /// biases.
    pub fn new(
        c: &SensorConfig,
        dt: f64,
        rho: f64,
        g: f64,
        x0: &State,
        gps_delay: usize,
        gps_drift: &Vector3<f64>,
    ) -> Self {
        let var = |s: f64| (s * s).max(VAR_MIN);
        let gps_tau = c.gps.drift_tau_s;
        let mut qd = Vn::zeros();
        for i in 0..3 {
            qd[IV + i] = var(c.accel.noise_density) * dt;
            qd[ITH + i] = var(c.gyro.noise_density) * dt;
            qd[IBG + i] = var(c.gyro.bias_walk) * dt;
            qd[IBA + i] = var(c.accel.bias_walk) * dt;
            let s = if i < 2 {
                c.gps.drift_ne_m
            } else {
                c.gps.drift_d_m
            };
            qd[IGM + i] = var(s) * -(-2.0 * dt / gps_tau).exp_m1();
        }
        qd[IW] = WIND_WALK * WIND_WALK * dt;
        qd[IW + 1] = qd[IW];
        qd[IBM] = VAR_MIN * dt;
        let mut p0 = Vn::zeros();
        for i in 0..3 {
            p0[IP + i] = 1.0;
            p0[IV + i] = 0.01;
            p0[ITH + i] = var(0.5f64.to_radians());
            p0[IBG + i] = var(c.gyro.bias_sigma);
            p0[IBA + i] = var(c.accel.bias_sigma);
            let s = if i < 2 {
                c.gps.drift_ne_m
            } else {
                c.gps.drift_d_m
            };
            p0[IGM + i] = var(s);
        }
        p0[IW] = 25.0;
        p0[IW + 1] = 25.0;
        p0[IBM] = var(c.mag_bias_sigma);
        let mut cov = Cov::from_diagonal(&p0);
        for i in 0..3 {
            cov[(IP + i, IP + i)] = p0[IGM + i] + 0.25;
            cov[(IP + i, IGM + i)] = -p0[IGM + i];
            cov[(IGM + i, IP + i)] = -p0[IGM + i];
        }
        let cov = Covariance {
            c: std::array::from_fn(|j| std::array::from_fn(|i| cov[(i, j)])),
        };
        let r_bi = state::rotation_body_to_ned(x0);
        let v = r_bi * Vector3::new(x0[state::U], x0[state::V], x0[state::W]);
        let gps = &c.gps;
        Estimator {
            dt,
            g,
            q: state::quat_of(x0),
            p: Vector3::new(x0[state::PN], x0[state::PE], x0[state::PD]) + gps_drift,
            v,
            bg: Vector3::zeros(),
            ba: Vector3::zeros(),
            wind: [0.0; 2],
            gm: Vector3::zeros(),
            bm: 0.0,
            cov,
            qd,
            gm_decay: (-dt / gps_tau).exp(),
            inv_tau: 1.0 / gps_tau,
            mag0: c.mag_field_ned(),
            r_gps: [
                var(gps.white_ne_m),
                var(gps.white_ne_m),
                var(gps.white_d_m),
                var(gps.vel_ne_mps),
                var(gps.vel_ne_mps),
                var(gps.vel_d_mps),
            ],
            r_baro: var(c.baro_sigma_m),
            r_mag: var(c.mag_noise_density / dt.sqrt()),
            pitot_sigma_pa: c.pitot_sigma_pa,
            rho,
            past: VecDeque::with_capacity(gps_delay + 1),
            keep: gps_delay,
            last_rates: Vector3::new(x0[state::P], x0[state::Q], x0[state::R]),
            last_va: 0.0,
            gps_off: (Vector3::zeros(), Vector3::zeros()),
        }
    }

    /// Propagate over one step with the readings `y`, then correct with them.
    pub fn step(&mut self, y: &Readings) {
        let mut cov = self.cov;
        let zero = [[0.0; N]; 12];
        let (mut fp, mut fpf) = (zero, zero);
        step_filters(&mut [&mut *self], &[y], &mut cov, &mut fp, &mut fpf);
        self.cov = cov;
    }

    /// The nominal part of the propagation with the IMU sample (`gyro`, `accel`), and
    /// the Jacobian blocks the covariance propagation needs.
    fn propagate_nominal(&mut self, gyro: &Vector3<f64>, accel: &Vector3<f64>) -> Jacobian<f64> {
        let dt = self.dt;
        let w = gyro - self.bg;
        let f = accel - self.ba;
        let r = self.q.to_rotation_matrix().into_inner();
        let a = r * f + Vector3::new(0.0, 0.0, self.g);
        self.p += self.v * dt + a * (0.5 * dt * dt);
        self.v += a * dt;
        self.q *= UnitQuaternion::from_scaled_axis(w * dt);
        self.gm *= self.gm_decay;
        let rows = |m: &Matrix3<f64>| std::array::from_fn(|i| std::array::from_fn(|k| m[(i, k)]));
        Jacobian {
            a_th: rows(&(-r * skew(&f))),
            r: rows(&r),
            neg_w_x: rows(&-skew(&w)),
            neg_inv_tau: -self.inv_tau,
        }
    }

    /// The scalar measurement `slot` of [`SLOTS`] of the readings `y`, from the nominal
    /// state as it is now (after the measurements before it); `None` when the step has
    /// none (no pitot update below 5 m/s, GPS only with a fix).
    fn measurement(&mut self, slot: usize, y: &Readings) -> Option<Scalar> {
        let one = |h0: f64, y: f64, r: f64| Scalar {
            h: [h0, 0.0, 0.0, 0.0, 0.0],
            y,
            r,
        };
        match slot {
            0 => Some(one(-1.0, y.h_baro + self.p.z, self.r_baro)),
            1 => {
                let va_r = self.v - Vector3::new(self.wind[0], self.wind[1], 0.0);
                let n = va_r.norm();
                if n < 5.0 || y.va < 5.0 {
                    return None;
                }
                let u = va_r / n;
                let s = (self.pitot_sigma_pa / (self.rho * y.va)).powi(2)
                    + GUST_VA_SIGMA * GUST_VA_SIGMA;
                Some(Scalar {
                    h: [u.x, u.y, u.z, -u.x, -u.y],
                    y: y.va - n,
                    r: s,
                })
            }
            2..=4 => {
                let i = slot - 2;
                let rt = self.q.to_rotation_matrix().into_inner().transpose();
                let m_n = rot_z(self.bm) * self.mag0;
                let m = rt * m_n;
                let hb = rt * Vector3::new(-m_n.y, m_n.x, 0.0);
                let sk = skew(&m);
                Some(Scalar {
                    h: [sk[(i, 0)], sk[(i, 1)], sk[(i, 2)], hb[i], 0.0],
                    y: y.mag[i] - m[i],
                    r: self.r_mag,
                })
            }
            _ => {
                let fix = y.gps.as_ref()?;
                if slot == GPS_SLOT {
                    let (pp, vp) = if fix.age_steps == 0 {
                        (self.p, self.v)
                    } else {
                        // the estimate of the sample the fix describes, `age_steps`
                        // samples ago (`past` ends with the previous sample's)
                        let i = self.past.len().saturating_sub(fix.age_steps);
                        self.past.get(i).copied().unwrap_or((self.p, self.v))
                    };
                    self.gps_off = (self.p - pp, self.v - vp);
                }
                let (off_p, off_v) = self.gps_off;
                if slot < GPS_SLOT + 3 {
                    let i = slot - GPS_SLOT;
                    let pred = self.p[i] - off_p[i] + self.gm[i];
                    Some(Scalar {
                        h: [1.0, 1.0, 0.0, 0.0, 0.0],
                        y: fix.pos[i] - pred,
                        r: self.r_gps[i],
                    })
                } else {
                    let i = slot - GPS_SLOT - 3;
                    let pred = self.v[i] - off_v[i];
                    Some(one(1.0, fix.vel[i] - pred, self.r_gps[3 + i]))
                }
            }
        }
    }

    /// The end of a step with the readings `y`: the nominal states kept for late GPS
    /// fixes, the rates and airspeed reported.
    fn finish_step(&mut self, y: &Readings) {
        if self.keep > 0 {
            if self.past.len() > self.keep {
                self.past.pop_front();
            }
            self.past.push_back((self.p, self.v));
        }
        self.last_rates = y.gyro - self.bg;
        self.last_va = y.va;
    }

    fn inject(&mut self, dx: &Vn) {
        self.p += dx.fixed_rows::<3>(IP);
        self.v += dx.fixed_rows::<3>(IV);
        self.q *= UnitQuaternion::from_scaled_axis(dx.fixed_rows::<3>(ITH).into_owned());
        self.bg += dx.fixed_rows::<3>(IBG);
        self.ba += dx.fixed_rows::<3>(IBA);
        self.wind[0] += dx[IW];
        self.wind[1] += dx[IW + 1];
        self.gm += dx.fixed_rows::<3>(IGM);
        self.bm += dx[IBM];
    }

    /// Set the airspeed reported before the first pitot sample, m/s.
    pub fn prime(&mut self, va: f64) {
        self.last_va = va;
    }

    /// The current estimate.
    pub fn estimate(&self) -> Estimate {
        let e = self.q.quaternion();
        let (phi, theta, psi) = state::euler_from_quat([e.w, e.i, e.j, e.k]);
        let r = self.q.to_rotation_matrix().into_inner();
        let v_air = r.transpose() * (self.v - Vector3::new(self.wind[0], self.wind[1], 0.0));
        let n = v_air.norm();
        let beta = if n > 1e-6 {
            (v_air.y / n).clamp(-1.0, 1.0).asin()
        } else {
            0.0
        };
        Estimate {
            pos: self.p,
            vel: self.v,
            euler: [phi, theta, psi],
            rates: self.last_rates,
            va: self.last_va,
            beta,
            chi: self.v.y.atan2(self.v.x),
            vg: self.v.x.hypot(self.v.y),
            wind: self.wind,
        }
    }

    /// The error covariance.
    pub fn covariance(&self) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|i, j| self.cov.at(i, j))
    }

    /// Error of this estimate against the true state `x` (truth minus estimate): position,
    /// velocity NED and attitude error in body axes (`R_true = R exp([dtheta]x)`).
    pub fn error_of(&self, x: &State) -> SVector<f64, 9> {
        let r_bi = state::rotation_body_to_ned(x);
        let v = r_bi * Vector3::new(x[state::U], x[state::V], x[state::W]);
        let qt = UnitQuaternion::new_normalize(Quaternion::new(
            x[state::E0],
            x[state::E1],
            x[state::E2],
            x[state::E3],
        ));
        let dth = (self.q.inverse() * qt).scaled_axis();
        let p = Vector3::new(x[state::PN], x[state::PE], x[state::PD]);
        let mut e = SVector::<f64, 9>::zeros();
        e.fixed_rows_mut::<3>(0).copy_from(&(p - self.p));
        e.fixed_rows_mut::<3>(3).copy_from(&(v - self.v));
        e.fixed_rows_mut::<3>(6).copy_from(&dth);
        e
    }

    /// The estimated gyro bias, rad/s.
    pub fn gyro_bias(&self) -> Vector3<f64> {
        self.bg
    }
}

/// One step of each filter `ests[l]` with the readings `ys[l]` (at most [`LANES`]
/// filters, all with the same step), their covariances in the lanes of `cov` (lane `l`
/// that of `ests[l]`; lanes beyond repeat the first): the nominal parts filter by
/// filter, the covariance work in lanes. Each filter gets the bits it gets alone
/// ([`Estimator::step`] is this with one filter and `f64`).
#[inline(always)]
pub(crate) fn step_filters<L: Lane>(
    ests: &mut [&mut Estimator],
    ys: &[&Readings],
    cov: &mut Covariance<L>,
    fp: &mut Products<L>,
    fpf: &mut Products<L>,
) {
    let n = ests.len();
    assert!(n <= LANES.min(L::WIDTH) && ys.len() == n);
    let src = |l: usize| if l < n { l } else { 0 };
    let mut jac = [None::<Jacobian<f64>>; LANES];
    for (l, e) in ests.iter_mut().enumerate() {
        jac[l] = Some(e.propagate_nominal(&ys[l].gyro, &ys[l].accel));
    }
    // Each lane's Jacobian and noise by reference, looked up once (a closure called per
    // entry and lane, through `dyn` and the `Option`, cost ~500 instructions per
    // aircraft-step).
    let jacs: [&Jacobian<f64>; LANES] =
        std::array::from_fn(|l| jac[src(l)].as_ref().expect("propagated"));
    let jacobian = Jacobian {
        a_th: lanes3(&jacs, |j| &j.a_th),
        r: lanes3(&jacs, |j| &j.r),
        neg_w_x: lanes3(&jacs, |j| &j.neg_w_x),
        neg_inv_tau: L::from_fn(|l| jacs[l].neg_inv_tau),
    };
    let qds: [&Vn; LANES] = std::array::from_fn(|l| &ests[src(l)].qd);
    let qd: [L; N] = std::array::from_fn(|i| L::from_fn(|l| qds[l][i]));
    cov.propagate(&jacobian, &qd, ests[0].dt, fp, fpf);
    let mut k = [L::splat(0.0); N];
    for (slot, idx) in SLOTS.iter().enumerate() {
        let mut ms = [None::<Scalar>; LANES];
        for (l, e) in ests.iter_mut().enumerate() {
            ms[l] = e.measurement(slot, ys[l]);
        }
        if ms[..n].iter().all(Option::is_none) {
            continue;
        }
        let m_of = |l: usize| ms[src(l)];
        let mut h = [(0usize, L::splat(0.0)); 5];
        for (e, &j) in idx.iter().enumerate() {
            h[e] = (j, L::from_fn(|l| m_of(l).map_or(0.0, |m| m.h[e])));
        }
        let r = L::from_fn(|l| m_of(l).map_or(1.0, |m| m.r));
        let active = L::from_fn(|l| if m_of(l).is_some() { 1.0 } else { 0.0 }).gt(L::splat(0.0));
        let ok = cov.update(&h[..idx.len()], r, active, &mut k);
        let ok = L::select(ok, L::splat(1.0), L::splat(0.0));
        for (l, e) in ests.iter_mut().enumerate() {
            if let (Some(m), true) = (ms[l], ok.lane(l) == 1.0) {
                e.inject(&Vn::from_fn(|i, _| k[i].lane(l) * m.y));
            }
        }
    }
    for (l, e) in ests.iter_mut().enumerate() {
        e.finish_step(ys[l]);
    }
}

/// The 3 x 3 block `m` of the Jacobians `jacs` in lanes (lane `l` that of `jacs[l]`).
#[inline(always)]
fn lanes3<L: Lane>(
    jacs: &[&Jacobian<f64>; LANES],
    m: impl Fn(&Jacobian<f64>) -> &[[f64; 3]; 3],
) -> [[L; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|k| L::from_fn(|l| m(jacs[l])[i][k])))
}

/// The propagation's scratch of [`step_filters_held`] (about 16 KB, kept per thread rather
/// than cleared on the stack at every step).
struct Scratch {
    fp: Products<F4>,
    fpf: Products<F4>,
}

thread_local! {
    static SCRATCH: RefCell<Option<Box<Scratch>>> = const { RefCell::new(None) };
}

/// The covariances of 1 to [`LANES`] filters gathered into the lanes of [`F4`] (lane `l`
/// that of `ests[l]`, the lanes beyond repeating the first), for [`step_filters_held`].
pub(crate) fn gather_covariances(ests: &[&mut Estimator]) -> Box<Covariance<F4>> {
    let n = ests.len();
    assert!((1..=LANES).contains(&n));
    let src = |l: usize| if l < n { l } else { 0 };
    Box::new(Covariance {
        c: std::array::from_fn(|j| {
            std::array::from_fn(|i| F4::from_fn(|l| ests[src(l)].cov.c[j][i]))
        }),
    })
}

/// Lane `l` of `cov` written back into `est`'s own covariance.
pub(crate) fn write_back_covariance(cov: &Covariance<F4>, l: usize, est: &mut Estimator) {
    for (col, lanes) in est.cov.c.iter_mut().zip(&cov.c) {
        for (v, x) in col.iter_mut().zip(lanes) {
            *v = x.lane(l);
        }
    }
}

/// [`step_filters`] for 2 to [`LANES`] filters with the same step, their covariances held
/// in the lanes of `cov` ([`gather_covariances`]; while they are held there, the filters'
/// own covariances are stale), compiled for AVX2 when the processor has it.
pub(crate) fn step_filters_held(
    ests: &mut [&mut Estimator],
    ys: &[&Readings],
    cov: &mut Covariance<F4>,
) {
    SCRATCH.with_borrow_mut(|slot| {
        let g = slot.get_or_insert_with(|| {
            let zero = [[F4::splat(0.0); N]; 12];
            Box::new(Scratch {
                fp: zero,
                fpf: zero,
            })
        });
        on_level!(isa::active(), |ests: &mut [&mut Estimator] = ests,
                                  ys: &[&Readings] = ys,
                                  cov: &mut Covariance<F4> = cov,
                                  g: &mut Scratch = g| -> () {
            step_filters(ests, ys, cov, &mut g.fp, &mut g.fpf);
        })
    })
}

/// [`step_filters`] for 2 to [`LANES`] filters with the same step, in the lanes of
/// [`F4`]: their covariances gathered into lanes, stepped ([`step_filters_held`]), and
/// written back.
#[cfg(test)]
pub(crate) fn step_filters_in_lanes(ests: &mut [&mut Estimator], ys: &[&Readings]) {
    let mut cov = gather_covariances(ests);
    step_filters_held(ests, ys, &mut cov);
    for (l, e) in ests.iter_mut().enumerate() {
        write_back_covariance(&cov, l, e);
    }
}

/// `[a]x`, the cross-product matrix.
#[inline]
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}
