//! # wingslevel
//!
//! Fixed-wing UAV flight dynamics and control for aerial imaging: a 6-DOF RK4 model with
//! quaternion attitude, wind and Dryden gusts; trim; linear models; gain synthesis; aileron
//! only (AOTC), rudder augmented (RATC) and blended lateral autopilots; path following and
//! management; the image-error model of Fisher & Sharma; batched closed-loop runs.
//!
//! Units are SI throughout (m, s, kg, rad). See `docs/physics.md` in the project
//! for the equations and their sign conventions.

#![warn(missing_docs)]

pub mod actuators;
pub mod autopilot;
pub mod batch;
pub mod design;
pub mod dynamics;
pub mod env;
pub mod error;
pub mod estimator;
pub mod feasibility;
pub mod flight_table;
pub mod guidance;
pub mod image;
pub mod integrate;
pub mod lane;
pub mod linear;
pub mod math;
pub mod params;
pub mod prefetch;
pub mod sensing;
pub mod sensors;
pub mod sim;
pub mod state;
pub mod stats;
pub mod stop;
#[cfg(test)]
pub(crate) mod test_fixtures;
pub mod trim;
pub mod wind;

pub use dynamics::{Dynamics, ForcesMoments};
pub use error::{Error, Result};
pub use guidance::{Follower, PathCommand, PathManager, Plan};
pub use linear::LinearModel;
pub use params::AircraftParams;
pub use state::{Inputs, State};
pub use trim::{Trim, trim};
