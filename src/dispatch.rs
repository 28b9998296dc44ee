//! The instruction-set level of the core's lane code, for Python: which levels this
//! processor has, which one runs, and forcing one (`wingslevel.set_isa`).

use crate::errors::BindError;
use pyo3::prelude::*;
use wingslevel::lane::isa::{self, Isa};

/// The level the core runs on now (`"sse2"`, `"avx2"` or `"avx512"`).
#[pyfunction]
pub fn isa_active() -> &'static str {
    isa::active().name()
}

/// The levels this processor can run, lowest first.
#[pyfunction]
pub fn isa_levels() -> Vec<&'static str> {
    Isa::available().into_iter().map(Isa::name).collect()
}

/// Force the level for the whole process (`None`: back to `WINGSLEVEL_ISA` or the
/// preferred level). An unknown name, or a level this processor lacks, is refused.
#[pyfunction]
#[pyo3(signature = (isa))]
pub fn set_isa(isa: Option<&str>) -> PyResult<()> {
    let level = isa
        .map(|name| Isa::parse("isa", name))
        .transpose()
        .map_err(BindError)?;
    isa::set_isa(level).map_err(BindError)?;
    Ok(())
}

/// Why `WINGSLEVEL_ISA` is not honoured, or `None` (the warning `wingslevel` gives at import).
#[pyfunction]
pub fn isa_env_problem() -> Option<String> {
    isa::env_problem()
}

/// Add the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(isa_active, m)?)?;
    m.add_function(wrap_pyfunction!(isa_levels, m)?)?;
    m.add_function(wrap_pyfunction!(set_isa, m)?)?;
    m.add_function(wrap_pyfunction!(isa_env_problem, m)?)?;
    Ok(())
}
