//! Python bindings of the wingslevel core (`wingslevel._core`). Glue only: every number is
//! computed in the `wingslevel` crate.

mod aircraft;
mod analysis;
mod closedloop;
mod compensation;
mod convert;
mod detach;
mod dispatch;
mod dynamics;
mod envs;
mod errors;
mod image_stats;
mod imaging;
mod pickling;
mod sensors;

use pyo3::prelude::*;

/// The native module behind the `wingslevel` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<aircraft::PyAircraft>()?;
    m.add_class::<dynamics::PyDynamics>()?;
    m.add_class::<analysis::PyTrim>()?;
    m.add_class::<analysis::PyLinearModel>()?;
    m.add_function(wrap_pyfunction!(analysis::trim, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::linear_model, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::ratc_gains, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::roll_gains, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::synthesize, m)?)?;
    m.add_function(wrap_pyfunction!(imaging::footprint, m)?)?;
    m.add_class::<closedloop::PyPlan>()?;
    m.add_class::<closedloop::PyWind>()?;
    m.add_class::<closedloop::PyAutopilotSpec>()?;
    m.add_class::<closedloop::PySimulator>()?;
    m.add_class::<sensors::PyActuators>()?;
    m.add_class::<sensors::PySensors>()?;
    m.add_function(wrap_pyfunction!(closedloop::plan_figure_eight, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::plan_circle, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::min_turn_radius, m)?)?;
    m.add("G_DEFAULT", wingslevel::params::G_DEFAULT)?;
    m.add("KIND_NAMES", wingslevel::sim::KIND_NAMES.to_vec())?;
    m.add_function(wrap_pyfunction!(closedloop::plan_rectangle, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::plan_waypoints, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::plan_dubins, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::autopilot_spec, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::survey_spec, m)?)?;
    m.add_function(wrap_pyfunction!(aircraft::motor_power, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::run_batch, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::_plan_from_legs, m)?)?;
    m.add_function(wrap_pyfunction!(closedloop::run_batch_stacked, m)?)?;
    m.add_class::<envs::PySurveyEnv>()?;
    m.add_class::<envs::PySurveyEnvBatch>()?;
    m.add_function(wrap_pyfunction!(closedloop::plan_legs, m)?)?;
    image_stats::register(m)?;
    m.add_function(wrap_pyfunction!(compensation::moment_compensation, m)?)?;
    dispatch::register(m)?;
    Ok(())
}
