//! `wingslevel.Dynamics`: the open-loop 6-DOF model, single and batched steps.

use crate::aircraft::PyAircraft;
use crate::convert::{
    first_non_finite, matrix_rows, matrix_slice, state_arg, step_args, to_py1, wind_arg,
};
use crate::errors::BindError;
use crate::errors::BindResult;
use crate::errors::ParameterError;
use numpy::{
    AllowTypeChange, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods, PyReadwriteArray2,
};
use pyo3::prelude::*;
use wingslevel::batch::RowCheck;
use wingslevel::{Dynamics, Error};

/// The 6-DOF aircraft model with a fixed RK4 step `dt` in [1e-5, 1] s.
///
/// State (13 values, SI): `[p_n, p_e, p_d, u, v, w, e0, e1, e2, e3, p, q, r]`: position
/// north, east, down (m; altitude is `-p_d`), ground velocity in body axes (m/s; the air
/// velocity is this minus the wind rotated into the body), the attitude quaternion body
/// to NED, scalar first (any non-zero norm; normalised after each step), and body rates
/// roll, pitch, yaw (rad/s, right-handed: `p` > 0 rolls right wing down).
///
/// Inputs (4 values): `[delta_e, delta_a, delta_r, delta_t]`: elevator, aileron, rudder in
/// rad (positive directions as the parameter set's coefficients imply; for the Aerosonde
/// preset, Beard & McLain's: positive elevator pitches nose down, `c_m_delta_e` < 0;
/// positive aileron rolls right wing down, `c_ell_delta_a` > 0; positive rudder yaws
/// left, `c_n_delta_r` < 0) within the aircraft's
/// `limits.delta_*_max`, and throttle in [0, 1]. `step` and `step_batch` refuse
/// deflections beyond the limits (`ParameterError`; clip to saturate); `derivatives` and
/// `forces_moments` evaluate the model at any finite deflection.
///
/// Wind `wind_ned` (3 values, m/s): the velocity of the air in NED (the direction it moves
/// to). Errors: `StateError` for a state that cannot be flown, `ParameterError` for bad
/// inputs, `SimulationDiverged` for a non-finite result.
#[pyclass(name = "Dynamics", module = "wingslevel._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyDynamics {
    pub inner: Dynamics,
}

/// Step the rows of `(N, 13)` states with the core's checked batch stepper (rayon over
/// chunks of [`wingslevel::batch::CHUNK`] rows, every row checked as `step` checks one;
/// bit-identical to stepping row by row; a refused batch leaves `states` as it was), the
/// interpreter released.
fn step_rows(
    py: Python<'_>,
    d: &Dynamics,
    states: &mut [f64],
    inputs: &[f64],
    wind: Option<&[f64]>,
) -> PyResult<()> {
    py.detach(|| wingslevel::batch::step_many_flat_checked(d, states, inputs, wind))
        .map_err(|r| match r.check {
            RowCheck::Wind => {
                ParameterError::new_err(format!("`wind_ned`[{}]: {}", r.row, r.error))
            }
            _ => row_err(r.row, r.error),
        })
}

/// A 2-D float array argument, the error naming it (pyo3 says "dimensionality mismatch").
fn array2<'py>(
    name: &str,
    a: &Bound<'py, PyAny>,
    cols: usize,
) -> PyResult<PyArrayLike2<'py, f64, AllowTypeChange>> {
    a.extract().map_err(|e| {
        let ndim = a
            .getattr("ndim")
            .and_then(|n| n.extract::<usize>())
            .map_or(String::new(), |n| format!(", got a {n}-D array"));
        crate::errors::WingslevelTypeError::new_err(format!(
            "`{name}` must be a 2-D float array of shape (N, {cols}){ndim} ({e})"
        ))
    })
}

/// A core error about row `i` of a batch, told with the row (`states`[i] ...).
fn row_err(i: usize, e: Error) -> PyErr {
    let e = match e {
        Error::State { name, reason } => Error::State {
            name: format!("states[{i}] ({name})"),
            reason,
        },
        Error::Argument {
            name,
            value,
            expected,
        } => Error::Argument {
            name: format!("inputs[{i}] ({name})"),
            value,
            expected,
        },
        Error::Diverged { time_s, reason } => Error::Diverged {
            time_s,
            reason: format!("row {i} of `states`: {reason}"),
        },
        other => other,
    };
    BindError(e).into()
}

/// An output of `derivatives`, `forces_moments` or `air_data` checked finite as `step`
/// checks its result.
fn finite_out(what: &str, v: &[f64]) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(BindError(Error::Diverged {
            time_s: 0.0,
            reason: format!(
                "{what}[{i}] = {} is not finite: the state or inputs are beyond what the \
                 model can evaluate",
                v[i]
            ),
        })
        .into()),
    }
}

#[pymethods]
impl PyDynamics {
    /// A model of `aircraft` stepped with `dt` seconds (0 < dt <= 1).
    #[new]
    #[pyo3(signature = (aircraft, dt = 0.01))]
    fn new(aircraft: &PyAircraft, dt: f64) -> BindResult<Self> {
        Ok(PyDynamics {
            inner: Dynamics::new(aircraft.inner.clone(), dt)?,
        })
    }

    /// Integration step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    /// The aircraft parameter set.
    #[getter]
    fn aircraft(&self) -> PyAircraft {
        PyAircraft::new(self.inner.params().clone())
    }

    /// Body force and moment `[fx, fy, fz, l, m, n]` (N, N m).
    #[pyo3(signature = (state, inputs, wind_ned = None))]
    fn forces_moments<'py>(
        &self,
        py: Python<'py>,
        state: PyArrayLike1<'py, f64, AllowTypeChange>,
        inputs: PyArrayLike1<'py, f64, AllowTypeChange>,
        wind_ned: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let (x, u, w) = step_args(&state, &inputs, wind_ned.as_ref())?;
        let f = self.inner.forces_moments(&x, &u, &w).to_array();
        finite_out("forces_moments", &f)?;
        Ok(to_py1(py, &f))
    }

    /// Time derivative of the 13-value state.
    #[pyo3(signature = (state, inputs, wind_ned = None))]
    fn derivatives<'py>(
        &self,
        py: Python<'py>,
        state: PyArrayLike1<'py, f64, AllowTypeChange>,
        inputs: PyArrayLike1<'py, f64, AllowTypeChange>,
        wind_ned: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let (x, u, w) = step_args(&state, &inputs, wind_ned.as_ref())?;
        let dx = self.inner.derivatives(&x, &u, &w);
        finite_out("derivatives", dx.as_slice())?;
        Ok(to_py1(py, dx.as_slice()))
    }

    /// Air data `(va, alpha, beta)` of a state in a NED wind.
    #[pyo3(signature = (state, wind_ned = None))]
    fn air_data(
        &self,
        state: PyArrayLike1<'_, f64, AllowTypeChange>,
        wind_ned: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    ) -> PyResult<(f64, f64, f64)> {
        let x = state_arg(&state)?;
        let w = wind_arg(wind_ned.as_ref())?;
        let a = self.inner.air_data(&x, &w);
        finite_out("air_data", &[a.va, a.alpha, a.beta])?;
        Ok((a.va, a.alpha, a.beta))
    }

    /// One RK4 step: the new 13-value state.
    #[pyo3(signature = (state, inputs, wind_ned = None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        state: PyArrayLike1<'py, f64, AllowTypeChange>,
        inputs: PyArrayLike1<'py, f64, AllowTypeChange>,
        wind_ned: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let (x, u, w) = step_args(&state, &inputs, wind_ned.as_ref())?;
        let next = self
            .inner
            .step_checked(&x, &u, &w)
            .map_err(crate::errors::BindError)?;
        Ok(to_py1(py, next.as_slice()))
    }

    /// One RK4 step for N aircraft at once, in parallel with the interpreter released.
    ///
    /// Returns a new `(N, 13)` array, or, with `inplace=True`, overwrites `states` (which
    /// must then be a writeable C-contiguous float64 array) and returns it.
    #[pyo3(signature = (states, inputs, wind_ned = None, *, inplace = false))]
    fn step_batch<'py>(
        &self,
        py: Python<'py>,
        states: Bound<'py, PyAny>,
        inputs: Bound<'py, PyAny>,
        wind_ned: Option<Bound<'py, PyAny>>,
        inplace: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let inputs = array2("inputs", &inputs, 4)?;
        let wind_ned = wind_ned.map(|w| array2("wind_ned", &w, 3)).transpose()?;
        let (nu, u) = matrix_slice("inputs", &inputs, 4)?;
        let wind = match &wind_ned {
            Some(w) => {
                let (nw, w) = matrix_slice("wind_ned", w, 3)?;
                if nw != nu {
                    return Err(ParameterError::new_err(format!(
                        "`wind_ned` has {nw} rows but `inputs` has {nu}"
                    )));
                }
                Some(w)
            }
            None => None,
        };
        if inplace {
            let arr = states.cast::<PyArray2<f64>>().map_err(|_| {
                crate::errors::WingslevelTypeError::new_err(
                    "`states` must be a float64 numpy array of shape (N, 13) for inplace=True",
                )
            })?;
            let mut rw: PyReadwriteArray2<f64> = arr
                .try_readwrite()
                .map_err(|e| ParameterError::new_err(format!("`states` is not writeable: {e}")))?;
            let (n, c) = rw.as_array().dim();
            if c != 13 || n != nu {
                return Err(ParameterError::new_err(format!(
                    "`states` must have shape ({nu}, 13) to match `inputs`, got ({n}, {c})"
                )));
            }
            let slice = rw.as_slice_mut().map_err(|_| {
                ParameterError::new_err("`states` must be C-contiguous for inplace=True")
            })?;
            if let Some(i) = first_non_finite(slice) {
                return Err(crate::errors::StateError::new_err(format!(
                    "`states`[{}, {}] must be finite",
                    i / 13,
                    i % 13
                )));
            }
            step_rows(py, &self.inner, slice, &u, wind.as_deref())?;
            drop(rw);
            Ok(arr.clone().into_any())
        } else {
            let like = array2("states", &states, 13)?;
            let (n, mut xs) = matrix_rows("states", &like, 13)?;
            if n != nu {
                return Err(ParameterError::new_err(format!(
                    "`states` has {n} rows but `inputs` has {nu}"
                )));
            }
            step_rows(py, &self.inner, &mut xs, &u, wind.as_deref())?;
            let out = numpy::PyArray1::from_vec(py, xs).reshape([n, 13])?;
            Ok(out.into_any())
        }
    }

    /// Pickled as `Dynamics(aircraft, dt)`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let (a, dt) = (self.aircraft(), self.inner.dt());
        crate::pickling::Ctor::new("Dynamics", move |py| crate::py_tuple!(py; a, dt)).reduce(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "Dynamics(aircraft={:?}, dt={})",
            self.inner.params().name,
            self.inner.dt()
        )
    }
}
