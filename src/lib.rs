//! Python bindings of the wingslevel core (`wingslevel._core`). Glue only: every number is
//! computed in the `wingslevel` crate.

mod aircraft;
mod analysis;
mod convert;
mod dynamics;
mod errors;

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
    Ok(())
}
