//! The autopilot's moment compensation for Python (`moment_compensation`).

use crate::aircraft::PyAircraft;
use crate::errors::BindResult;
use pyo3::prelude::*;
use wingslevel::autopilot::MomentCompensation;

/// The autopilot's moment compensation (`autopilot::compensation`) of `aircraft`: the
/// aileron and rudder about trim (rad) for the loop outputs `u_a`, `u_r` (rad), sideslip
/// `beta` (rad), body rates `p`, `r` (rad/s) at airspeed `va` (m/s), rudder share `kappa`.
/// Linear in `(u_a, u_r, beta, p, r)` at a fixed airspeed.
#[pyfunction]
#[pyo3(signature = (aircraft, u_a, u_r, beta, p, r, va, kappa = 1.0))]
#[allow(clippy::too_many_arguments)]
pub fn moment_compensation(
    aircraft: &PyAircraft,
    u_a: f64,
    u_r: f64,
    beta: f64,
    p: f64,
    r: f64,
    va: f64,
    kappa: f64,
) -> BindResult<(f64, f64)> {
    let c = MomentCompensation::new(&aircraft.inner)?.surfaces(u_a, u_r, beta, p, r, va, kappa)?;
    Ok((c.delta_a, c.delta_r))
}
