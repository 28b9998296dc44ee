//! The 6-DOF fixed-wing model: forces and moments, equations of motion and the RK4 step.

pub mod aero;
pub mod gravity;
pub mod propulsion;
pub mod rigid_body;

pub use aero::{AirData, AirLanes};

use crate::error::{Error, Result};
use crate::integrate::{rk4_combine, rk4_stage};
use crate::lane::{F4, Lane, V3, Vec3, mat_t_vec};
use crate::params::AircraftParams;
use crate::state::{self, Inputs, State};
use nalgebra::{Matrix3, Vector3};
use rigid_body::RigidBody;
use std::sync::atomic::{AtomicU64, Ordering};

/// Force and moment in body axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcesMoments {
    /// Total force (aerodynamics, thrust, gravity), N.
    pub force: Vector3<f64>,
    /// Total moment about the centre of gravity, N m.
    pub moment: Vector3<f64>,
}

impl ForcesMoments {
    /// As `[fx, fy, fz, l, m, n]`.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.force.x,
            self.force.y,
            self.force.z,
            self.moment.x,
            self.moment.y,
            self.moment.z,
        ]
    }
}

/// Smallest integration step accepted, s: 10 µs, a thousand times finer than the fastest
/// mode of the model needs (roll subsidence, tens of rad/s, is resolved by 1 ms steps).
/// Below it, runs take unbounded time for no accuracy (and `t += dt` loses the step in
/// round-off: at dt = 1e-300 time never advances).
pub const DT_MIN: f64 = 1e-5;

/// Largest integration step accepted, s.
pub const DT_MAX: f64 = 1.0;

/// The aircraft model with a fixed integration step.
#[derive(Debug, Clone)]
pub struct Dynamics {
    params: AircraftParams,
    body: RigidBody,
    aero: aero::AeroModel,
    prop: propulsion::PropulsionModel,
    weight: f64,
    ar: f64,
    dt: f64,
    /// Identity of this construction, shared by its clones ([`Dynamics::same_model`]).
    model_id: u64,
}

/// The identity the next [`Dynamics::new`] takes.
static NEXT_MODEL_ID: AtomicU64 = AtomicU64::new(0);

impl Dynamics {
    /// A model of the (validated) aircraft `params` stepped with `dt` seconds, in
    /// [[`DT_MIN`], [`DT_MAX`]].
    pub fn new(params: AircraftParams, dt: f64) -> Result<Self> {
        params.validate()?;
        if !(dt.is_finite() && (DT_MIN..=DT_MAX).contains(&dt)) {
            return Err(Error::argument(
                "dt",
                dt,
                &format!("a step in [{DT_MIN:e}, {DT_MAX}] s"),
            ));
        }
        let body = RigidBody::new(&params);
        let ar = params.aspect_ratio();
        let aero = aero::AeroModel::new(&params, ar);
        let prop = propulsion::PropulsionModel::new(&params.propulsion, params.air.rho);
        let weight = params.mass.m * params.air.g;
        Ok(Dynamics {
            params,
            body,
            aero,
            prop,
            weight,
            ar,
            dt,
            model_id: NEXT_MODEL_ID.fetch_add(1, Ordering::Relaxed),
        })
    }

    /// Whether `other` is the same model: the same parameter set and step, so that the two
    /// can be stepped in lanes together. Immediate for clones of one model (a model never
    /// changes after [`Dynamics::new`], and clones share its identity); other models are
    /// compared parameter by parameter. The vector environments, whose models are clones
    /// of one, ask this at every step.
    #[inline]
    pub fn same_model(&self, other: &Dynamics) -> bool {
        self.model_id == other.model_id || (self.dt == other.dt && self.params == other.params)
    }

    /// The parameter set.
    pub fn params(&self) -> &AircraftParams {
        &self.params
    }

    /// The integration step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Aspect ratio.
    pub fn aspect_ratio(&self) -> f64 {
        self.ar
    }

    /// Precomputed inertia data.
    pub fn rigid_body(&self) -> &RigidBody {
        &self.body
    }

    /// Air data of a state in a wind given in NED, m/s.
    #[inline]
    pub fn air_data(&self, x: &State, wind_ned: &Vector3<f64>) -> AirData {
        let x = lanes_of(x);
        air_lanes(&x, &state::rotation_lanes(&x), &vec3(wind_ned)).into()
    }

    /// Total body force and moment (aerodynamics, propulsion, gravity).
    #[inline]
    pub fn forces_moments(&self, x: &State, u: &Inputs, wind_ned: &Vector3<f64>) -> ForcesMoments {
        let x = lanes_of(x);
        let r = state::rotation_lanes(&x);
        let air = air_lanes(&x, &r, &vec3(wind_ned));
        let (force, moment) = self.forces_moments_lanes(&x, &r, &air, &u.to_array());
        ForcesMoments {
            force: Vector3::from(force),
            moment: Vector3::from(moment),
        }
    }

    /// [`Dynamics::forces_moments`] of one aircraft or several in lock step, with the
    /// rotation body to NED (row-major, [`state::rotation_lanes`]) and the air data
    /// ([`air_lanes`]) of `x` formed; inputs `[delta_e, delta_a, delta_r, delta_t]`.
    #[inline(always)]
    pub fn forces_moments_lanes<L: Lane>(
        &self,
        x: &[L; 13],
        r: &[[L; 3]; 3],
        air: &AirLanes<L>,
        u: &[L; 4],
    ) -> (Vec3<L>, Vec3<L>) {
        let pqr = [x[state::P], x[state::Q], x[state::R]];
        let (fa, ma) = self
            .aero
            .forces_moments_lanes(&self.params, air, &pqr, &[u[0], u[1], u[2]]);
        let (thrust, torque) = self.prop.thrust_torque_lanes(air.va, u[3]);
        // The quaternion may be slightly off unit length inside an RK4 stage; gravity uses
        // the same (unnormalised) rotation as the kinematics, whose error RK4 controls.
        let fg = gravity::gravity_lanes(r, self.weight);
        // `+ 0.0` as nalgebra's `fa + fg + (thrust, 0, 0)` does (it turns -0 into +0).
        let force = [
            fa[0] + fg[0] + thrust,
            fa[1] + fg[1] + 0.0,
            fa[2] + fg[2] + 0.0,
        ];
        let moment = [ma[0] + -torque, ma[1] + 0.0, ma[2] + 0.0];
        (force, moment)
    }

    /// Time derivative of the state.
    #[inline]
    pub fn derivatives(&self, x: &State, u: &Inputs, wind_ned: &Vector3<f64>) -> State {
        State::from(self.derivatives_lanes(&lanes_of(x), &u.to_array(), &vec3(wind_ned)))
    }

    /// [`Dynamics::derivatives`] of one aircraft or several in lock step.
    #[inline(always)]
    pub fn derivatives_lanes<L: Lane>(
        &self,
        x: &[L; 13],
        u: &[L; 4],
        wind_ned: &Vec3<L>,
    ) -> [L; 13] {
        let r = state::rotation_lanes(x);
        let air = air_lanes(x, &r, wind_ned);
        self.derivatives_lanes_ra(x, &r, &air, u)
    }

    /// [`Dynamics::derivatives_lanes`] with the rotation (row-major) and air data formed.
    #[inline(always)]
    fn derivatives_lanes_ra<L: Lane>(
        &self,
        x: &[L; 13],
        r: &[[L; 3]; 3],
        air: &AirLanes<L>,
        u: &[L; 4],
    ) -> [L; 13] {
        let (force, moment) = self.forces_moments_lanes(x, r, air, u);
        self.body.derivatives_lanes(x, r, &force, &moment)
    }

    /// One classical RK4 step of `dt` (forces re-evaluated at every stage, inputs and wind
    /// held over the step), then the quaternion renormalised.
    ///
    /// Run on the level of [`crate::lane::isa::active`], as [`Dynamics::step_from`]: the
    /// result does not depend on it.
    #[inline]
    pub fn step(&self, x: &State, u: &Inputs, wind_ned: &Vector3<f64>) -> State {
        self.step_on(crate::lane::isa::active(), x, u, wind_ned)
    }

    /// [`Dynamics::step`] on `isa` when the processor has it, else on the SSE2 baseline:
    /// the rotation and air data of `x` formed first (as [`Dynamics::step_lanes`] forms
    /// them), then [`Dynamics::step_from_on`].
    pub(crate) fn step_on(
        &self,
        isa: crate::lane::isa::Isa,
        x: &State,
        u: &Inputs,
        wind_ned: &Vector3<f64>,
    ) -> State {
        // What `step_lanes` forms first, formed here (outside the level's copy).
        let xl = lanes_of(x);
        let r = state::rotation_lanes(&xl);
        let air: AirData = air_lanes(&xl, &r, &vec3(wind_ned)).into();
        self.step_from_on(isa, x, &Matrix3::from_fn(|i, j| r[i][j]), &air, u, wind_ned)
    }

    /// [`Dynamics::step`] with `r_bi`, the rotation body to NED of `x`
    /// ([`state::rotation_body_to_ned`]), and `air`, the air data of `x` in `wind_ned`
    /// ([`Dynamics::air_data`]), already formed (the closed loop has them). They are used
    /// for the first RK4 stage; given exactly those values the result is bit-identical to
    /// [`Dynamics::step`].
    ///
    /// Compiled for AVX2 as well as for the SSE2 baseline, and run on the level the batched
    /// steppers use ([`crate::lane::isa::active`]). The scalar operations are the same IEEE
    /// operations in the same order on both (no FMA), so the result is the same; the AVX2
    /// copy takes fewer instructions (three-operand forms, fewer register copies: a
    /// recorded closed-loop step of one aircraft, 5,130 -> 4,396 instructions).
    #[inline]
    pub fn step_from(
        &self,
        x: &State,
        r_bi: &Matrix3<f64>,
        air: &AirData,
        u: &Inputs,
        wind_ned: &Vector3<f64>,
    ) -> State {
        self.step_from_on(crate::lane::isa::active(), x, r_bi, air, u, wind_ned)
    }

    /// [`Dynamics::step_from`] compiled for `isa` when the processor has it, else for the
    /// SSE2 baseline.
    pub(crate) fn step_from_on(
        &self,
        isa: crate::lane::isa::Isa,
        x: &State,
        r_bi: &Matrix3<f64>,
        air: &AirData,
        u: &Inputs,
        wind_ned: &Vector3<f64>,
    ) -> State {
        let x = &lanes_of(x);
        let r = &rigid_body::rows(r_bi);
        let air = &AirLanes::from(air);
        let u = &u.to_array();
        let w = &vec3(wind_ned);
        State::from(crate::lane::isa::on_level!(isa, |
            d: &Dynamics = self,
            x: &[f64; 13] = x,
            r: &[[f64; 3]; 3] = r,
            air: &AirLanes<f64> = air,
            u: &[f64; 4] = u,
            w: &Vec3<f64> = w,
        | -> [f64; 13] { d.step_lanes_from(x, r, air, u, w) }))
    }

    /// [`Dynamics::step`] of one aircraft (`L = f64`) or several in lock step (`L` =
    /// [`F4`], [`crate::lane::F8`]): states as 13 lanes, inputs as `[delta_e, delta_a,
    /// delta_r, delta_t]` lanes, NED wind lanes. Every lane is bit-identical to
    /// [`Dynamics::step`] of that aircraft alone (one implementation; see [`crate::lane`]).
    #[inline(always)]
    pub fn step_lanes<L: Lane>(&self, x: &[L; 13], u: &[L; 4], wind_ned: &Vec3<L>) -> [L; 13] {
        let r = state::rotation_lanes(x);
        let air = air_lanes(x, &r, wind_ned);
        self.step_lanes_from(x, &r, &air, u, wind_ned)
    }

    /// [`Dynamics::step_lanes`] with the rotation (row-major) and air data of `x` already
    /// formed (as [`Dynamics::step_from`]): bit-identical given exactly those values.
    #[inline(always)]
    pub fn step_lanes_from<L: Lane>(
        &self,
        x: &[L; 13],
        r: &[[L; 3]; 3],
        air: &AirLanes<L>,
        u: &[L; 4],
        wind_ned: &Vec3<L>,
    ) -> [L; 13] {
        // The stages of `integrate::rk4_lanes_from` written out, without its closure (which
        // would be compiled for the baseline instruction set and called out of line from
        // the AVX2 / AVX-512 batch functions: see there).
        let h = self.dt;
        let k1 = self.derivatives_lanes_ra(x, r, air, u);
        let k2 = self.derivatives_lanes(&rk4_stage(x, &k1, 0.5 * h), u, wind_ned);
        let k3 = self.derivatives_lanes(&rk4_stage(x, &k2, 0.5 * h), u, wind_ned);
        let k4 = self.derivatives_lanes(&rk4_stage(x, &k3, h), u, wind_ned);
        let mut next = rk4_combine(x, &k1, &k2, &k3, &k4, h);
        normalize_quat_lanes(&mut next);
        next
    }

    /// [`Dynamics::step_lanes_from`] of four aircraft (the RK4 of a closed-loop group), on
    /// the instruction-set level the batched steppers use ([`crate::lane::isa::active`]).
    #[inline]
    pub(crate) fn step4_from(
        &self,
        x: &[F4; 13],
        r: &[[F4; 3]; 3],
        air: &Air4,
        u: &[F4; 4],
        wind_ned: &V3,
    ) -> [F4; 13] {
        self.step4_from_on(crate::lane::isa::active(), x, r, air, u, wind_ned)
    }

    /// [`Dynamics::step4_from`] compiled for `isa` when the processor has it (AVX2 registers
    /// hold the four lanes; the AVX-512 level uses them too), else for the SSE2 baseline.
    /// Bit-identical across levels: the same operations in the same order, no FMA
    /// ([`crate::lane::isa`]).
    pub(crate) fn step4_from_on(
        &self,
        isa: crate::lane::isa::Isa,
        x: &[F4; 13],
        r: &[[F4; 3]; 3],
        air: &Air4,
        u: &[F4; 4],
        wind_ned: &V3,
    ) -> [F4; 13] {
        crate::lane::isa::on_level!(isa, |
            d: &Dynamics = self,
            x: &[F4; 13] = x,
            r: &[[F4; 3]; 3] = r,
            air: &Air4 = air,
            u: &[F4; 4] = u,
            w: &V3 = wind_ned,
        | -> [F4; 13] { d.step_lanes_from(x, r, air, u, w) })
    }

    /// [`Dynamics::step`] with the state, inputs and wind checked first and the result
    /// checked after: the form for user-facing calls.
    ///
    /// Surface deflections beyond the aircraft's limits ([`Dynamics::check_inputs`]) are
    /// refused, not saturated: the model is fitted within them, and a caller who meant to
    /// saturate says so by clipping. A step whose attitude quaternion comes out zero or
    /// non-finite (body rates so large that the attitude cannot be integrated) is a
    /// [`Error::State`] naming the rates.
    pub fn step_checked(&self, x: &State, u: &Inputs, wind_ned: &Vector3<f64>) -> Result<State> {
        state::validate_state(x)?;
        self.check_inputs(u)?;
        check_wind(wind_ned)?;
        let next = self.step(x, u, wind_ned);
        self.check_next(x, &next)?;
        Ok(next)
    }

    /// The checks of [`Dynamics::step_checked`] on the state `next` stepped from `x`.
    pub fn check_next(&self, x: &State, next: &State) -> Result<()> {
        if state::state_ok(&next.data.0[0]) {
            return Ok(());
        }
        if !next.iter().all(|v| v.is_finite()) {
            return Err(Error::Diverged {
                time_s: self.dt,
                reason: "the step produced a non-finite state".into(),
            });
        }
        if state::validate_state(next).is_err() {
            return Err(Error::State {
                name: "p, q, r".into(),
                reason: format!(
                    "body rates ({:e}, {:e}, {:e}) rad/s are too large to integrate the \
                     attitude over dt = {} s (the quaternion comes out zero)",
                    x[state::P],
                    x[state::Q],
                    x[state::R],
                    self.dt
                ),
            });
        }
        Ok(())
    }

    /// Whether [`Dynamics::check_inputs`] accepts the inputs `u` (`delta_e, delta_a,
    /// delta_r, delta_t`): all finite and [`Dynamics::inputs_in_limits`]. The test alone,
    /// without forming an error, for batches.
    #[inline]
    pub fn inputs_ok(&self, u: &[f64; 4]) -> bool {
        state::all_finite(u) && self.inputs_in_limits(u)
    }

    /// Whether the finite inputs `u` have the throttle in [0, 1] and every surface within
    /// the aircraft's limits (the part of [`Dynamics::inputs_ok`] besides finiteness; a NaN
    /// is refused).
    #[inline]
    pub fn inputs_in_limits(&self, u: &[f64; 4]) -> bool {
        let l = &self.params.limits;
        (0.0..=1.0).contains(&u[3])
            & (u[0].abs() <= l.delta_e_max)
            & (u[1].abs() <= l.delta_a_max)
            & (u[2].abs() <= l.delta_r_max)
    }

    /// Inputs finite, throttle in [0, 1] and every surface within the aircraft's limits
    /// (`limits.delta_e_max` etc., symmetric), the error naming the input and its limit.
    pub fn check_inputs(&self, u: &Inputs) -> Result<()> {
        if self.inputs_ok(&u.to_array()) {
            return Ok(());
        }
        u.validate()?;
        let l = &self.params.limits;
        for (name, key, v, max) in [
            ("delta_e", "delta_e_max", u.delta_e, l.delta_e_max),
            ("delta_a", "delta_a_max", u.delta_a, l.delta_a_max),
            ("delta_r", "delta_r_max", u.delta_r, l.delta_r_max),
        ] {
            if v.abs() > max {
                return Err(Error::argument(
                    name,
                    v,
                    &format!(
                        "a deflection within the aircraft's limit +-{max:.4} rad \
                         (limits.{key}); clip it to saturate"
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Air data of four aircraft ([`AirData`] lane by lane).
pub(crate) type Air4 = AirLanes<F4>;

/// The 13 entries of a state as lanes of one aircraft.
#[inline(always)]
fn lanes_of(x: &State) -> [f64; 13] {
    std::array::from_fn(|i| x[i])
}

/// The entries of a 3-vector as an array.
#[inline(always)]
fn vec3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// [`Dynamics::air_data`] of one state or several (rotation `r` row-major).
#[inline(always)]
pub fn air_lanes<L: Lane>(x: &[L; 13], r: &[[L; 3]; 3], wind_ned: &Vec3<L>) -> AirLanes<L> {
    // `AirData::from_body_air_velocity(uvw - r^T wind)`.
    let rtw = mat_t_vec(r, wind_ned);
    AirLanes::from_body_air_velocity([
        x[state::U] - rtw[0],
        x[state::V] - rtw[1],
        x[state::W] - rtw[2],
    ])
}

/// [`air_lanes`] of four aircraft compiled for `isa` when the processor has it (AVX2
/// registers hold the four lanes), else for the SSE2 baseline; bit-identical across levels.
pub(crate) fn air4_on(isa: crate::lane::isa::Isa, x: &[F4; 13], r: &[[F4; 3]; 3], w: &V3) -> Air4 {
    crate::lane::isa::on_level!(isa, |
        x: &[F4; 13] = x,
        r: &[[F4; 3]; 3] = r,
        w: &V3 = w,
    | -> Air4 { air_lanes(x, r, w) })
}

/// [`normalize_quat`] of one state or several in lock step.
#[inline(always)]
pub fn normalize_quat_lanes<L: Lane>(x: &mut [L; 13]) {
    use state::{E0, E1, E2, E3};
    let n = (x[E0] * x[E0] + x[E1] * x[E1] + x[E2] * x[E2] + x[E3] * x[E3]).sqrt();
    let positive = n.gt(L::splat(0.0));
    for e in &mut x[E0..=E3] {
        *e = L::select(positive, *e / n, *e);
    }
}

/// Refuse a non-finite wind vector.
pub fn check_wind(wind_ned: &Vector3<f64>) -> Result<()> {
    for (name, v) in ["wind_n", "wind_e", "wind_d"].iter().zip(wind_ned.iter()) {
        if !v.is_finite() {
            return Err(Error::argument(name, v, "a finite wind component in m/s"));
        }
    }
    Ok(())
}

/// Renormalise the quaternion entries of a state in place ([`normalize_quat_lanes`] of
/// one aircraft).
#[inline]
pub fn normalize_quat(x: &mut State) {
    let entries: &mut [f64; 13] = x.as_mut_slice().try_into().expect("a state has 13 entries");
    normalize_quat_lanes(entries);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::LANES;
    use crate::lane::isa::Isa;
    use crate::params::Propulsion;

    /// The closed loop's four-lane RK4 ([`Dynamics::step4_from`]) forced on every level
    /// this processor has, against [`Dynamics::step_from`] of each aircraft, bit for bit.
    #[test]
    fn step4_from_is_bit_identical_on_every_isa_level() {
        let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        let t = crate::trim(&d, 25.0, 0.0, f64::INFINITY).unwrap();
        let mut xs = [t.state; LANES];
        let mut us = [t.inputs; LANES];
        let ws: [Vector3<f64>; LANES] =
            std::array::from_fn(|l| Vector3::new(l as f64, 3.0 - l as f64, 0.2 * l as f64));
        for l in 0..LANES {
            xs[l][state::V] += 0.7 * l as f64;
            xs[l][state::P] -= 0.1 * l as f64;
            xs[l][state::E1] += 0.05 * l as f64;
            normalize_quat(&mut xs[l]);
            us[l].delta_a += 0.02 * l as f64;
        }
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        let x4: [F4; 13] = std::array::from_fn(|c| lane(&|l| xs[l][c]));
        let u4: [F4; 4] = std::array::from_fn(|c| lane(&|l| us[l].to_array()[c]));
        let w4: V3 = std::array::from_fn(|c| lane(&|l| ws[l][c]));
        let rs: [Matrix3<f64>; LANES] =
            std::array::from_fn(|l| state::rotation_body_to_ned(&xs[l]));
        let airs: [AirData; LANES] = std::array::from_fn(|l| d.air_data(&xs[l], &ws[l]));
        let r4: [[F4; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| lane(&|l| rs[l][(i, j)])));
        let air4 = Air4 {
            va: lane(&|l| airs[l].va),
            alpha: lane(&|l| airs[l].alpha),
            beta: lane(&|l| airs[l].beta),
            v_air: std::array::from_fn(|c| lane(&|l| airs[l].v_air[c])),
        };
        let levels = Isa::available();
        assert!(levels.contains(&Isa::Sse2));
        // The scalar step on the SSE2 baseline is the reference; the four-lane step and the
        // scalar step on every level must give its bits.
        for level in levels {
            let got = d.step4_from_on(level, &x4, &r4, &air4, &u4, &w4);
            for l in 0..LANES {
                let want = d.step_from_on(Isa::Sse2, &xs[l], &rs[l], &airs[l], &us[l], &ws[l]);
                let scalar = d.step_from_on(level, &xs[l], &rs[l], &airs[l], &us[l], &ws[l]);
                let plain = d.step_on(level, &xs[l], &us[l], &ws[l]);
                for c in 0..13 {
                    for (what, v) in [
                        ("lanes", got[c].0[l]),
                        ("scalar", scalar[c]),
                        ("step", plain[c]),
                    ] {
                        assert_eq!(
                            v.to_bits(),
                            want[c].to_bits(),
                            "{what} on {}, lane {l}, entry {c}",
                            level.name()
                        );
                    }
                }
            }
        }
    }

    /// [`air4_on`] on every level against [`Dynamics::air_data`] of each state bit for bit,
    /// in winds that reach the small-airspeed branch (alpha, beta forced to 0).
    #[test]
    fn air4_on_every_level_is_bit_identical_to_air_data() {
        let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        let xs: [State; LANES] = std::array::from_fn(|l| {
            let v = Vector3::new(24.0 - 3.0 * l as f64, 1.5 * l as f64 - 2.0, 0.8);
            state::state_from_euler(
                Vector3::zeros(),
                v,
                0.3 * l as f64 - 0.4,
                0.05 * l as f64,
                1.1 * l as f64,
                Vector3::zeros(),
            )
        });
        let rs: [Matrix3<f64>; LANES] =
            std::array::from_fn(|l| state::rotation_body_to_ned(&xs[l]));
        // Lane 3: the wind carries the aircraft along (air-relative speed ~0).
        let ws: [Vector3<f64>; LANES] = std::array::from_fn(|l| {
            if l == 3 {
                rs[l] * Vector3::new(xs[l][state::U], xs[l][state::V], xs[l][state::W])
            } else {
                Vector3::new(1.0 - l as f64, 3.0, 0.4 * l as f64)
            }
        });
        let x4: [F4; 13] = std::array::from_fn(|c| F4(std::array::from_fn(|l| xs[l][c])));
        let r4: [[F4; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| F4(std::array::from_fn(|l| rs[l][(i, j)])))
        });
        let w4: V3 = std::array::from_fn(|c| F4(std::array::from_fn(|l| ws[l][c])));
        for level in Isa::available() {
            let got = air4_on(level, &x4, &r4, &w4);
            for l in 0..LANES {
                let (g, want) = (got.lane(l), d.air_data(&xs[l], &ws[l]));
                let bits = |a: &AirData| {
                    [a.va, a.alpha, a.beta, a.v_air.x, a.v_air.y, a.v_air.z].map(f64::to_bits)
                };
                assert_eq!(bits(&g), bits(&want), "{}, lane {l}", level.name());
            }
        }
    }

    #[test]
    fn same_model_for_clones_and_equal_models_only() {
        let a = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        assert!(a.same_model(&a.clone()));
        // Built separately from the same parameters and step: compared and found equal.
        assert!(a.same_model(&Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap()));
        assert!(!a.same_model(&Dynamics::new(AircraftParams::aerosonde(), 0.02).unwrap()));
        let mut p = AircraftParams::aerosonde();
        p.mass.m *= 1.01;
        assert!(!a.same_model(&Dynamics::new(p, 0.01).unwrap()));
        let weak = AircraftParams::aerosonde_weak_sideforce();
        assert!(!a.same_model(&Dynamics::new(weak, 0.01).unwrap()));
    }

    /// Lanes of [`Dynamics::step_lanes`] against [`Dynamics::step`] bit for bit, over states
    /// that reach every branch: deep stall and reversed flow (the blend's fallback at
    /// M = 150), near-zero airspeed (alpha, beta forced to 0; sin/cos fallback),
    /// hovering in a matching wind, both propulsion models.
    #[test]
    fn step4_lanes_are_bit_identical_to_step() {
        let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut simple = AircraftParams::aerosonde();
        simple.propulsion = Propulsion::Simple {
            s_prop: 0.2027,
            c_prop: 1.0,
            k_motor: 80.0,
            k_tp: 0.0,
            k_omega: 0.0,
        };
        let mut steep = AircraftParams::aerosonde();
        steep.stall.m = 150.0;
        let (mut slow, mut stalled) = (0, 0);
        for params in [AircraftParams::aerosonde(), simple, steep] {
            let d = Dynamics::new(params, 0.01).unwrap();
            let t = crate::trim(&d, 25.0, 0.0, f64::INFINITY).unwrap();
            for case in 0..400 {
                let mut xs = [t.state; LANES];
                let mut us = [t.inputs; LANES];
                let mut ws = [Vector3::zeros(); LANES];
                for l in 0..LANES {
                    let x = &mut xs[l];
                    let scale = match case % 4 {
                        0 => 1.0,  // near trim
                        1 => 80.0, // anything, incl. stall and reversed flow
                        _ => 0.0,
                    };
                    for v in x.iter_mut().take(6).skip(3) {
                        *v += scale * rnd();
                    }
                    for i in state::E0..=state::E3 {
                        x[i] += 0.5 * rnd();
                    }
                    for i in state::P..=state::R {
                        x[i] += 2.0 * rnd();
                    }
                    normalize_quat(x);
                    us[l].delta_e += 0.3 * rnd();
                    us[l].delta_a += 0.3 * rnd();
                    us[l].delta_r += 0.3 * rnd();
                    us[l].delta_t = 0.5 + rnd();
                    if case % 4 == 2 {
                        // the air moves with the aircraft: va ~ 0 (below VA_MIN for some)
                        let r = state::rotation_body_to_ned(x);
                        let v = r * Vector3::new(x[state::U], x[state::V], x[state::W]);
                        ws[l] = v + Vector3::new(1e-7, -1e-7, 0.0) * (l as f64 - 1.0);
                    } else if case % 4 == 3 {
                        ws[l] = Vector3::new(5.0 * rnd(), 5.0 * rnd(), rnd());
                    }
                }
                let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
                let x4: [F4; 13] = std::array::from_fn(|c| lane(&|l| xs[l][c]));
                let u4: [F4; 4] = std::array::from_fn(|c| lane(&|l| us[l].to_array()[c]));
                let w4: V3 = std::array::from_fn(|c| lane(&|l| ws[l][c]));
                let got = d.step_lanes(&x4, &u4, &w4);
                for l in 0..LANES {
                    let air = d.air_data(&xs[l], &ws[l]);
                    slow += usize::from(air.va < aero::VA_MIN);
                    stalled += usize::from(air.alpha.abs() > 2.0);
                    let want = d.step_on(Isa::Sse2, &xs[l], &us[l], &ws[l]);
                    for c in 0..13 {
                        assert_eq!(
                            got[c].0[l].to_bits(),
                            want[c].to_bits(),
                            "case {case}, lane {l}, entry {c}: {} vs {}",
                            got[c].0[l],
                            want[c]
                        );
                    }
                    // The scalar step compiled for each level (stall, reversed flow and
                    // small-airspeed branches included).
                    for level in Isa::available() {
                        let on = d.step_on(level, &xs[l], &us[l], &ws[l]);
                        for c in 0..13 {
                            assert_eq!(
                                on[c].to_bits(),
                                want[c].to_bits(),
                                "case {case}, {}, lane {l}, entry {c}",
                                level.name()
                            );
                        }
                    }
                }
            }
        }
        assert!(
            slow > 100 && stalled > 50,
            "branches reached: {slow} slow, {stalled} stalled"
        );
    }
}
