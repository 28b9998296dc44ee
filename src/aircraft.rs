//! `wingslevel.Aircraft`: parameter sets (presets, TOML) with read access to every value.

use crate::errors::BindResult;
use pyo3::exceptions::{PyAttributeError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Arc, Mutex};
use wingslevel::AircraftParams;
use wingslevel::dynamics::Dynamics;
use wingslevel::params::PRESETS;

/// An aircraft parameter set.
#[pyclass(name = "Aircraft", module = "wingslevel._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyAircraft {
    pub inner: AircraftParams,
    /// The models built from these parameters, one per integration step
    /// ([`PyAircraft::model`]), shared by this object's clones.
    models: Arc<Mutex<Vec<Arc<Dynamics>>>>,
}

fn value_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => (*i as f64).into_pyobject(py)?.into_any(),
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, value_to_py(py, x)?)?;
            }
            d.into_any()
        }
        other => other.to_string().into_pyobject(py)?.into_any(),
    })
}

impl PyAircraft {
    /// An aircraft object for the (validated) parameter set `inner`.
    pub fn new(inner: AircraftParams) -> Self {
        PyAircraft {
            inner,
            models: Arc::default(),
        }
    }

    /// The model of this aircraft stepped with `dt` seconds, built once per `dt` and then
    /// shared: the simulators and environments built from one `Aircraft` object hold one
    /// model (~0.9 kB each otherwise), and a batch of them is known to fly one aircraft
    /// without comparing parameters ([`Dynamics::same_model`]).
    pub fn model(&self, dt: f64) -> wingslevel::Result<Arc<Dynamics>> {
        let mut models = self.models.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(m) = models.iter().find(|m| m.dt().to_bits() == dt.to_bits()) {
            return Ok(Arc::clone(m));
        }
        let m = Arc::new(Dynamics::new(self.inner.clone(), dt)?);
        models.push(Arc::clone(&m));
        Ok(m)
    }

    fn table(&self) -> toml::Table {
        match toml::Value::try_from(&self.inner) {
            Ok(toml::Value::Table(t)) => t,
            _ => toml::Table::new(),
        }
    }
}

#[pymethods]
impl PyAircraft {
    /// A built-in parameter set by name (see `Aircraft.presets()`).
    #[staticmethod]
    fn preset(name: &str) -> BindResult<Self> {
        Ok(PyAircraft::new(AircraftParams::preset(name)?))
    }

    /// Names of the built-in parameter sets.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        PRESETS.to_vec()
    }

    /// Parse and validate a TOML parameter file's text.
    #[staticmethod]
    fn from_toml(text: &str) -> BindResult<Self> {
        Ok(PyAircraft::new(AircraftParams::from_toml(text)?))
    }

    /// The parameter set as TOML text (round-trips through `from_toml`).
    fn to_toml(&self) -> BindResult<String> {
        Ok(self.inner.to_toml()?)
    }

    /// The parameter set as a nested dict `{group: {key: value}}`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value_to_py(py, &toml::Value::Table(self.table()))
    }

    /// Name of the set.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// `aircraft["group.key"]`: one parameter.
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let t = self.table();
        let (g, k) = key
            .split_once('.')
            .ok_or_else(|| PyKeyError::new_err(format!("use 'group.key', got {key:?}")))?;
        t.get(g)
            .and_then(|v| v.as_table())
            .and_then(|tt| tt.get(k))
            .map(|v| value_to_py(py, v))
            .unwrap_or_else(|| Err(PyKeyError::new_err(format!("no parameter {key:?}"))))
    }

    /// Attribute access: a group name gives a dict of that group; a key that is unique
    /// across groups (for example `jx`, `c_l_alpha`, `c_n_delta_r`) gives its value.
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let t = self.table();
        if let Some(v) = t.get(name) {
            return value_to_py(py, v);
        }
        let hits: Vec<(&String, &toml::Value)> = t
            .iter()
            .filter_map(|(g, v)| v.as_table().and_then(|tt| tt.get(name)).map(|x| (g, x)))
            .collect();
        match hits.as_slice() {
            [(_, v)] => value_to_py(py, v),
            [] => Err(PyAttributeError::new_err(format!(
                "Aircraft has no parameter {name:?}"
            ))),
            many => Err(PyAttributeError::new_err(format!(
                "{name:?} is ambiguous; use one of {}",
                many.iter()
                    .map(|(g, _)| format!("aircraft[\"{g}.{name}\"]"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }
    }

    fn __repr__(&self) -> String {
        format!("Aircraft(name={:?})", self.inner.name)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    /// Pickled as its TOML text (floats written exactly), rebuilt by `Aircraft.from_toml`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let text = self.inner.to_toml().map_err(crate::errors::BindError)?;
        crate::pickling::Ctor::new("Aircraft.from_toml", move |py| crate::py_tuple!(py; text))
            .reduce(py)
    }
}

/// Electrical power drawn by the motor of `aircraft` (W) at each airspeed `va` (m/s) and
/// throttle `delta_t` (2nd-edition motor model: `P = V_in i`, `V_in = V_max delta_t`,
/// `i = (V_in - K_Q Omega) / R`); `None` for the first-edition propulsion model.
#[pyfunction]
pub fn motor_power(
    aircraft: &PyAircraft,
    va: Vec<f64>,
    delta_t: Vec<f64>,
) -> pyo3::PyResult<Option<Vec<f64>>> {
    if va.len() != delta_t.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "`va` and `delta_t` must have the same length, got {} and {}",
            va.len(),
            delta_t.len()
        )));
    }
    let p = &aircraft.inner;
    let mut out = Vec::with_capacity(va.len());
    for (&v, &d) in va.iter().zip(&delta_t) {
        match wingslevel::dynamics::propulsion::electrical_power(&p.propulsion, p.air.rho, v, d) {
            Some(w) => out.push(w),
            None => return Ok(None),
        }
    }
    Ok(Some(out))
}
