//! numpy <-> core conversions with shape and value checks that name the argument.

use crate::errors::ParameterError;
use nalgebra::Vector3;
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use std::borrow::Cow;
use wingslevel::state::{self, Inputs, State};

/// A non-finite value in the argument `name`: a `StateError` for states (a state that
/// cannot be flown), a `ParameterError` for anything else.
fn bad_value(name: &str, msg: String) -> PyErr {
    if name == "state" || name == "states" {
        crate::errors::StateError::new_err(msg)
    } else {
        ParameterError::new_err(msg)
    }
}

/// A 1-D float array of exactly `n` finite values.
pub fn vec_n<const N: usize>(
    name: &str,
    a: &PyArrayLike1<'_, f64, AllowTypeChange>,
) -> PyResult<[f64; N]> {
    let view = a.as_array();
    if view.len() != N {
        return Err(ParameterError::new_err(format!(
            "`{name}` must have shape ({N},), got shape ({},)",
            view.len()
        )));
    }
    let mut out = [0.0; N];
    for (i, v) in view.iter().enumerate() {
        if !v.is_finite() {
            return Err(bad_value(
                name,
                format!("`{name}`[{i}] must be finite, got {v}"),
            ));
        }
        out[i] = *v;
    }
    Ok(out)
}

/// A state from a 13-vector.
pub fn state_arg(a: &PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<State> {
    let v = vec_n::<13>("state", a)?;
    let x = State::from_column_slice(&v);
    state::validate_state(&x).map_err(crate::errors::BindError)?;
    Ok(x)
}

/// Inputs from a 4-vector.
pub fn inputs_arg(a: &PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<Inputs> {
    let u = Inputs::from_array(vec_n::<4>("inputs", a)?);
    u.validate().map_err(crate::errors::BindError)?;
    Ok(u)
}

/// A NED wind 3-vector, zero when absent.
pub fn wind_arg(a: Option<&PyArrayLike1<'_, f64, AllowTypeChange>>) -> PyResult<Vector3<f64>> {
    match a {
        None => Ok(Vector3::zeros()),
        Some(a) => Ok(Vector3::from(vec_n::<3>("wind_ned", a)?)),
    }
}

/// A 2-D array of shape (n, cols) as a row-major Vec, checked finite.
pub fn matrix_rows(
    name: &str,
    a: &PyArrayLike2<'_, f64, AllowTypeChange>,
    cols: usize,
) -> PyResult<(usize, Vec<f64>)> {
    matrix_slice(name, a, cols).map(|(n, rows)| (n, rows.into_owned()))
}

/// A 2-D array of shape (n, cols) as row-major values, checked finite: the array's own
/// memory when it is C-contiguous, else a copy.
pub fn matrix_slice<'a>(
    name: &str,
    a: &'a PyArrayLike2<'_, f64, AllowTypeChange>,
    cols: usize,
) -> PyResult<(usize, Cow<'a, [f64]>)> {
    let view = a.as_array();
    let (n, c) = view.dim();
    if c != cols {
        return Err(ParameterError::new_err(format!(
            "`{name}` must have shape (N, {cols}), got ({n}, {c})"
        )));
    }
    let data: Cow<'a, [f64]> = match view.to_slice() {
        Some(s) => Cow::Borrowed(s),
        None => Cow::Owned(view.iter().copied().collect()),
    };
    if let Some(i) = first_non_finite(&data) {
        return Err(bad_value(
            name,
            format!(
                "`{name}`[{}, {}] must be finite, got {}",
                i / cols,
                i % cols,
                data[i]
            ),
        ));
    }
    Ok((n, data))
}

/// The index of the first value of `v` that is not finite (one branch-free pass,
/// [`state::all_finite`], in the usual case that all are; the search only then).
pub fn first_non_finite(v: &[f64]) -> Option<usize> {
    if state::all_finite(v) {
        None
    } else {
        v.iter().position(|x| !x.is_finite())
    }
}

/// A new 1-D numpy array from a slice.
pub fn to_py1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// The `(state, inputs, wind_ned)` triple of the single-aircraft calls, checked.
pub fn step_args(
    state: &PyArrayLike1<'_, f64, AllowTypeChange>,
    inputs: &PyArrayLike1<'_, f64, AllowTypeChange>,
    wind_ned: Option<&PyArrayLike1<'_, f64, AllowTypeChange>>,
) -> PyResult<(State, Inputs, Vector3<f64>)> {
    Ok((state_arg(state)?, inputs_arg(inputs)?, wind_arg(wind_ned)?))
}
