//! The sensor layer of the closed loop: sensors sampled on the true state at the end of
//! every step, the estimator run on them, and the measurements the guidance and the
//! autopilot of the next step read from the estimate.

use crate::autopilot::Measured;
use crate::dynamics::gravity::gravity_body;
use crate::dynamics::{AirData, Dynamics};
use crate::error::Result;
use crate::estimator::{BeardCh8, Estimate, Estimator, EstimatorKind};
use crate::guidance::{Path, lateral_error};
use crate::sensors::{Readings, SensorConfig, Sensors};
use crate::state::{self, Inputs, State, wrap_pi};
use nalgebra::{Matrix3, Vector3};

/// Estimated quantities recorded with a step (beside the truth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstRecord {
    /// Estimated Euler angles (phi, theta, psi), rad.
    pub euler: [f64; 3],
    /// Estimated course, rad.
    pub chi: f64,
    /// Estimated position NED, m.
    pub pos: [f64; 3],
    /// Airspeed as measured (pitot), m/s.
    pub va: f64,
    /// Sideslip of the estimated air-relative velocity, rad (what the autopilot reads).
    pub beta: f64,
    /// The paper's sideslip estimate: last GPS course minus estimated (IMU) heading,
    /// wrapped to (-pi, pi], rad.
    pub beta_gps: f64,
    /// Lateral error of the estimated position from the active segment, right-positive, m.
    pub lateral_error: f64,
}

/// The estimator a [`Sensing`] runs ([`EstimatorKind`]).
#[derive(Debug, Clone)]
pub enum Filter {
    /// The 21-state error-state EKF.
    ErrorState(Box<Estimator>),
    /// Beard & McLain's chapter-8 baseline.
    BeardCh8(Box<BeardCh8>),
}

impl Filter {
    fn step(&mut self, y: &Readings) {
        match self {
            Filter::ErrorState(f) => f.step(y),
            Filter::BeardCh8(f) => f.step(y),
        }
    }

    fn estimate(&self) -> Estimate {
        match self {
            Filter::ErrorState(f) => f.estimate(),
            Filter::BeardCh8(f) => f.estimate(),
        }
    }
}

/// Sensors and estimator of one aircraft.
#[derive(Debug, Clone)]
pub struct Sensing {
    sensors: Sensors,
    ekf: Filter,
    est: Estimate,
    gps_chi: f64,
    mass: f64,
    g: f64,
}

impl Sensing {
    /// Sensors `config` with noise from `seed` and the estimator started at `x0`, whose
    /// airspeed in the steady wind is `va0`.
    pub fn new(
        config: SensorConfig,
        dynamics: &Dynamics,
        x0: &State,
        va0: f64,
        seed: u64,
    ) -> Result<Self> {
        let p = dynamics.params();
        let (rho, g) = (p.air.rho, p.air.g);
        let sensors = Sensors::new(config, dynamics.dt(), rho, seed)?;
        let ekf = match config.estimator {
            EstimatorKind::ErrorState => {
                let mut f = Estimator::new(
                    &config,
                    dynamics.dt(),
                    rho,
                    g,
                    x0,
                    sensors.gps_delay(),
                    &sensors.gps_drift(),
                );
                f.prime(va0);
                Filter::ErrorState(Box::new(f))
            }
            EstimatorKind::BeardCh8 => {
                let mut f = BeardCh8::new(&config, dynamics.dt(), g, x0, &sensors.gps_drift());
                f.prime(va0);
                Filter::BeardCh8(Box::new(f))
            }
        };
        let est = ekf.estimate();
        Ok(Sensing {
            sensors,
            ekf,
            est,
            gps_chi: est.chi,
            mass: p.mass.m,
            g,
        })
    }

    /// The measurements the autopilot reads.
    #[inline]
    pub fn measured(&self) -> Measured {
        let e = &self.est;
        Measured {
            phi: e.euler[0],
            theta: e.euler[1],
            psi: e.euler[2],
            p: e.rates.x,
            q: e.rates.y,
            r: e.rates.z,
            va: e.va,
            beta: e.beta,
            chi: e.chi,
            vg: e.vg,
            h: -e.pos.z,
        }
    }

    /// The estimated position the guidance reads, NED.
    #[inline]
    pub fn position(&self) -> Vector3<f64> {
        self.est.pos
    }

    /// The current estimate.
    pub fn estimate(&self) -> &Estimate {
        &self.est
    }

    /// The sensors.
    pub fn sensors(&self) -> &Sensors {
        &self.sensors
    }

    /// The error-state estimator (`None` when the chapter-8 baseline runs).
    pub fn estimator(&self) -> Option<&Estimator> {
        match &self.ekf {
            Filter::ErrorState(f) => Some(f),
            Filter::BeardCh8(_) => None,
        }
    }

    /// The estimator that runs.
    pub fn filter(&self) -> &Filter {
        &self.ekf
    }

    /// Sample the sensors on the new true state `x` (rotation `r_bi`, air data `air` in the
    /// step's `wind`, surfaces `inputs` in place), run the estimator, and return what is
    /// recorded (lateral error from `path`).
    #[allow(clippy::too_many_arguments)]
    pub fn after_step(
        &mut self,
        dynamics: &Dynamics,
        x: &State,
        r_bi: &Matrix3<f64>,
        air: &AirData,
        inputs: &Inputs,
        wind: &Vector3<f64>,
        path: &Path,
    ) -> EstRecord {
        let y = self.sample(dynamics, x, r_bi, air, inputs, wind);
        self.ekf.step(&y);
        self.record(path)
    }

    /// The sensors sampled on the new true state `x` (as [`Sensing::after_step`]), before
    /// the estimator runs on them.
    pub(crate) fn sample(
        &mut self,
        dynamics: &Dynamics,
        x: &State,
        r_bi: &Matrix3<f64>,
        air: &AirData,
        inputs: &Inputs,
        wind: &Vector3<f64>,
    ) -> Readings {
        // What the accelerometers measure: the non-gravitational force per unit mass.
        let fm = dynamics.forces_moments(x, inputs, wind);
        let f = (fm.force - gravity_body(self.mass, self.g, r_bi)) / self.mass;
        let y = self.sensors.sample(x, r_bi, air.va, &f);
        if let Some(fix) = &y.gps {
            self.gps_chi = fix.chi;
        }
        y
    }

    /// The error-state filter, to be stepped with others in lanes (`None` for the
    /// chapter-8 baseline).
    pub(crate) fn error_state_mut(&mut self) -> Option<&mut Estimator> {
        match &mut self.ekf {
            Filter::ErrorState(f) => Some(f),
            Filter::BeardCh8(_) => None,
        }
    }

    /// Run the estimator on the readings `y` of [`Sensing::sample`].
    pub(crate) fn filter_step(&mut self, y: &Readings) {
        self.ekf.step(y);
    }

    /// After the estimator has run: the new estimate, and what is recorded (lateral
    /// error from `path`).
    pub(crate) fn record(&mut self, path: &Path) -> EstRecord {
        self.est = self.ekf.estimate();
        let e = &self.est;
        EstRecord {
            euler: e.euler,
            chi: e.chi,
            pos: [e.pos.x, e.pos.y, e.pos.z],
            va: e.va,
            beta: e.beta,
            beta_gps: wrap_pi(self.gps_chi - e.euler[2]),
            lateral_error: lateral_error(path, &e.pos),
        }
    }
}

/// The true airspeed of `x` in the steady wind `wind` (to prime the estimator).
pub fn airspeed(x: &State, wind: &Vector3<f64>) -> f64 {
    let r = state::rotation_body_to_ned(x);
    let uvw = Vector3::new(x[state::U], x[state::V], x[state::W]);
    AirData::from_body_air_velocity(uvw - r.transpose() * wind).va
}
