//! The 6-DOF fixed-wing model: forces and moments, equations of motion and the RK4 step.

pub mod aero;
pub mod gravity;
pub mod propulsion;
pub mod rigid_body;

pub use aero::AirData;

use crate::error::{Error, Result};
use crate::integrate::{rk4, rk4_from};
use crate::params::AircraftParams;
use crate::state::{self, Inputs, State};
use nalgebra::Matrix3;
use nalgebra::{SVector, Vector3};
use rigid_body::RigidBody;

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
}

impl Dynamics {
    /// A model of the (validated) aircraft `params` stepped with `dt` seconds.
    pub fn new(params: AircraftParams, dt: f64) -> Result<Self> {
        params.validate()?;
        if !(dt.is_finite() && dt > 0.0 && dt <= 1.0) {
            return Err(Error::argument("dt", dt, "a step in (0, 1] s"));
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
        })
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
        let r_bi = state::rotation_body_to_ned(x);
        let uvw = Vector3::new(x[state::U], x[state::V], x[state::W]);
        AirData::from_body_air_velocity(uvw - r_bi.transpose() * wind_ned)
    }

    /// Total body force and moment (aerodynamics, propulsion, gravity).
    #[inline]
    pub fn forces_moments(&self, x: &State, u: &Inputs, wind_ned: &Vector3<f64>) -> ForcesMoments {
        self.forces_moments_r(x, &state::rotation_body_to_ned(x), u, wind_ned)
    }

    /// [`Dynamics::forces_moments`] with the rotation body to NED of `x` already formed.
    #[inline]
    fn forces_moments_r(
        &self,
        x: &State,
        r_bi: &Matrix3<f64>,
        u: &Inputs,
        wind_ned: &Vector3<f64>,
    ) -> ForcesMoments {
        let uvw = Vector3::new(x[state::U], x[state::V], x[state::W]);
        let air = AirData::from_body_air_velocity(uvw - r_bi.transpose() * wind_ned);
        self.forces_moments_ra(x, r_bi, &air, u)
    }

    /// [`Dynamics::forces_moments_r`] with the air data of `x` in the wind also formed.
    #[inline]
    fn forces_moments_ra(
        &self,
        x: &State,
        r_bi: &Matrix3<f64>,
        air: &AirData,
        u: &Inputs,
    ) -> ForcesMoments {
        let air = *air;
        let pqr = Vector3::new(x[state::P], x[state::Q], x[state::R]);
        let (fa, ma) = self.aero.forces_moments(&self.params, &air, &pqr, u);
        let (thrust, torque) = self.prop.thrust_torque(air.va, u.delta_t);
        // The quaternion may be slightly off unit length inside an RK4 stage; gravity uses
        // the same (unnormalised) rotation as the kinematics, whose error RK4 controls.
        let w = self.weight;
        let fg = Vector3::new(r_bi[(2, 0)] * w, r_bi[(2, 1)] * w, r_bi[(2, 2)] * w);
        ForcesMoments {
            force: fa + fg + Vector3::new(thrust, 0.0, 0.0),
            moment: ma + Vector3::new(-torque, 0.0, 0.0),
        }
    }

    /// Time derivative of the state.
    #[inline]
    pub fn derivatives(&self, x: &State, u: &Inputs, wind_ned: &Vector3<f64>) -> State {
        let r_bi = state::rotation_body_to_ned(x);
        let fm = self.forces_moments_r(x, &r_bi, u, wind_ned);
        self.body
            .derivatives_with_rotation(x, &r_bi, &fm.force, &fm.moment)
    }

    /// One classical RK4 step of `dt` (forces re-evaluated at every stage, inputs and wind
    /// held over the step), then the quaternion renormalised.
    #[inline]
    pub fn step(&self, x: &State, u: &Inputs, wind_ned: &Vector3<f64>) -> State {
        let mut next = rk4(
            |s: &SVector<f64, 13>| self.derivatives(s, u, wind_ned),
            x,
            self.dt,
        );
        normalize_quat(&mut next);
        next
    }

    /// [`Dynamics::step`] with `r_bi`, the rotation body to NED of `x`
    /// ([`state::rotation_body_to_ned`]), and `air`, the air data of `x` in `wind_ned`
    /// ([`Dynamics::air_data`]), already formed (the closed loop has them). They are used
    /// for the first RK4 stage; given exactly those values the result is bit-identical to
    /// [`Dynamics::step`].
    #[inline]
    pub fn step_from(
        &self,
        x: &State,
        r_bi: &Matrix3<f64>,
        air: &AirData,
        u: &Inputs,
        wind_ned: &Vector3<f64>,
    ) -> State {
        let fm = self.forces_moments_ra(x, r_bi, air, u);
        let k1 = self
            .body
            .derivatives_with_rotation(x, r_bi, &fm.force, &fm.moment);
        let mut next = rk4_from(
            |s: &SVector<f64, 13>| self.derivatives(s, u, wind_ned),
            x,
            k1,
            self.dt,
        );
        normalize_quat(&mut next);
        next
    }

    /// [`Dynamics::step`] with the state, inputs and wind checked first and the result
    /// checked after: the form for user-facing calls.
    pub fn step_checked(&self, x: &State, u: &Inputs, wind_ned: &Vector3<f64>) -> Result<State> {
        state::validate_state(x)?;
        u.validate()?;
        check_wind(wind_ned)?;
        let next = self.step(x, u, wind_ned);
        if next.iter().all(|v| v.is_finite()) {
            Ok(next)
        } else {
            Err(Error::Diverged {
                time_s: self.dt,
                reason: "the step produced a non-finite state".into(),
            })
        }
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

/// Renormalise the quaternion entries of a state in place.
#[inline]
pub fn normalize_quat(x: &mut State) {
    let n = (x[state::E0] * x[state::E0]
        + x[state::E1] * x[state::E1]
        + x[state::E2] * x[state::E2]
        + x[state::E3] * x[state::E3])
        .sqrt();
    if n > 0.0 {
        for i in state::E0..=state::E3 {
            x[i] /= n;
        }
    }
}
