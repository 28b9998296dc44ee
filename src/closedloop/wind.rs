//! Wind for Python: steady NED vector plus optional Dryden gusts (`Wind`).

use crate::errors::{BindError, BindResult};
use crate::pickling::Ctor;
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use wingslevel::wind::{DrydenParams, GustIntensity, WindModel};

/// Wind: steady NED vector plus optional Dryden gusts.
#[pyclass(name = "Wind", module = "wingslevel._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyWind {
    pub inner: WindModel,
    pub seed: u64,
    pub gusts: String,
    /// The constructor and arguments that built it, for pickling.
    pub ctor: Ctor,
}

#[pymethods]
impl PyWind {
    /// `steady_ned` (m/s, the direction the air moves to: 3 m/s from the west is
    /// `(0, 3, 0)`), `gusts` one of "none", "light", "moderate" (Beard & McLain's Dryden
    /// table; the altitude band from `agl_m`), `seed` for the gust noise.
    #[new]
    #[pyo3(signature = (steady_ned = (0.0, 0.0, 0.0), gusts = "none", seed = 0, agl_m = 150.0))]
    #[pyo3(text_signature = "(steady_ned=(0.0, 0.0, 0.0), gusts='none', seed=0, agl_m=150.0)")]
    fn new(steady_ned: (f64, f64, f64), gusts: &str, seed: u64, agl_m: f64) -> PyResult<Self> {
        let steady = Vector3::new(steady_ned.0, steady_ned.1, steady_ned.2);
        wingslevel::dynamics::check_wind(&steady).map_err(BindError)?;
        let intensity = GustIntensity::from_name(gusts).map_err(BindError)?;
        let inner = WindModel::from_table(steady, intensity, agl_m, seed).map_err(BindError)?;
        let g = gusts.to_string();
        Ok(PyWind {
            inner,
            seed,
            gusts: gusts.to_string(),
            ctor: Ctor::new(
                "Wind",
                move |py| crate::py_tuple!(py; steady_ned, g, seed, agl_m),
            ),
        })
    }

    /// Custom Dryden scales and intensities.
    #[staticmethod]
    #[pyo3(signature = (steady_ned, lengths_m, sigmas_mps, seed = 0))]
    fn dryden(
        steady_ned: (f64, f64, f64),
        lengths_m: (f64, f64, f64),
        sigmas_mps: (f64, f64, f64),
        seed: u64,
    ) -> BindResult<Self> {
        let p = DrydenParams::new(
            lengths_m.0,
            lengths_m.1,
            lengths_m.2,
            sigmas_mps.0,
            sigmas_mps.1,
            sigmas_mps.2,
        )?;
        let steady = Vector3::new(steady_ned.0, steady_ned.1, steady_ned.2);
        Ok(PyWind {
            inner: WindModel::with_gusts(steady, p, seed)?,
            seed,
            gusts: "custom".into(),
            ctor: Ctor::new(
                "Wind.dryden",
                move |py| crate::py_tuple!(py; steady_ned, lengths_m, sigmas_mps, seed),
            ),
        })
    }

    /// Steady part, NED m/s.
    #[getter]
    fn steady_ned(&self) -> (f64, f64, f64) {
        let s = self.inner.steady_ned;
        (s.x, s.y, s.z)
    }
    /// Gust setting.
    #[getter]
    fn gusts(&self) -> &str {
        &self.gusts
    }
    /// Gust seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }
    /// Pickled as the constructor call that built it (gust filters start afresh, as
    /// every simulator resets them).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.ctor.reduce(py)
    }
    fn __repr__(&self) -> String {
        let s = self.inner.steady_ned;
        format!(
            "Wind(steady_ned=({}, {}, {}), gusts={:?}, seed={})",
            s.x, s.y, s.z, self.gusts, self.seed
        )
    }
}
