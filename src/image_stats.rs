//! Image error and the paper-layout flight table for Python: glue over `wingslevel::image`
//! and `wingslevel::flight_table` (every number is computed there).

use crate::errors::ParameterError;
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use wingslevel::flight_table::{
    ErrorSeries, Height, HeightColumn, NonFinite, column_names, height_tag, table_row,
};
use wingslevel::image::{Convention, image_error as core_image_error, image_error_checked};

fn convention_arg(convention: &str) -> PyResult<Convention> {
    match convention {
        "right" => Ok(Convention::RightPositive),
        "paper" => Ok(Convention::Paper),
        other => Err(ParameterError::new_err(format!(
            "`convention` must be 'right' or 'paper', got {other:?}"
        ))),
    }
}

fn nonfinite_arg(nonfinite: &str) -> PyResult<NonFinite> {
    match nonfinite {
        "raise" => Ok(NonFinite::Refuse),
        "skip" => Ok(NonFinite::Skip),
        other => Err(ParameterError::new_err(format!(
            "`nonfinite` must be 'raise' or 'skip', got {other:?}"
        ))),
    }
}

/// A height argument: one float, or one value per sample.
enum HeightArg {
    Fixed(f64),
    PerSample(Vec<f64>),
}

fn height_arg(name: &str, h: &Bound<'_, PyAny>) -> PyResult<HeightArg> {
    if let Ok(v) = h.extract::<f64>() {
        return Ok(HeightArg::Fixed(v));
    }
    let a: PyArrayLike1<'_, f64, AllowTypeChange> = h.extract().map_err(|_| {
        ParameterError::new_err(format!(
            "`{name}` must be a height in m or a 1-D array of heights, got {}",
            h.get_type()
                .name()
                .map(|s| s.to_string())
                .unwrap_or_default()
        ))
    })?;
    Ok(HeightArg::PerSample(a.as_array().iter().copied().collect()))
}

impl HeightArg {
    fn as_height(&self) -> Height<'_> {
        match self {
            HeightArg::Fixed(v) => Height::Fixed(*v),
            HeightArg::PerSample(v) => Height::PerSample(v),
        }
    }
}

/// Image-centre error (eq:FOVerror1) per sample, m: `e_right - agl_m tan(phi)` for
/// `convention="right"` (positive right of the track), its negative for `"paper"`.
///
/// `lateral_error` is right-positive (m), `phi` the roll (rad), `agl_m` one height or one
/// per sample (m). `nonfinite="raise"` checks every sample (finite error and roll,
/// `|phi| < pi/2`, height finite and >= 0) and names the first bad one; `"propagate"`
/// returns NaN where an input is not finite (logs with gaps).
#[pyfunction]
#[pyo3(signature = (lateral_error, phi, agl_m, convention = "right", nonfinite = "raise"))]
pub fn image_error<'py>(
    py: Python<'py>,
    lateral_error: PyArrayLike1<'py, f64, AllowTypeChange>,
    phi: PyArrayLike1<'py, f64, AllowTypeChange>,
    agl_m: &Bound<'py, PyAny>,
    convention: &str,
    nonfinite: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let conv = convention_arg(convention)?;
    let propagate = match nonfinite {
        "raise" => false,
        "propagate" => true,
        other => {
            return Err(ParameterError::new_err(format!(
                "`nonfinite` must be 'raise' or 'propagate', got {other:?}"
            )));
        }
    };
    let lat = lateral_error.as_array();
    let phi = phi.as_array();
    let n = lat.len();
    if phi.len() != n {
        return Err(ParameterError::new_err(format!(
            "`phi` ({}) must have one value per `lateral_error` sample ({n})",
            phi.len()
        )));
    }
    let h = height_arg("agl_m", agl_m)?;
    if let HeightArg::PerSample(v) = &h
        && v.len() != n
    {
        return Err(ParameterError::new_err(format!(
            "`agl_m` ({}) must be one height or one per sample ({n})",
            v.len()
        )));
    }
    if let HeightArg::Fixed(v) = h
        && !(v.is_finite() && v >= 0.0)
    {
        return Err(ParameterError::new_err(format!(
            "`agl_m` must be a finite height >= 0 m, got {v}"
        )));
    }
    let height = h.as_height();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let hi = match height {
            Height::Fixed(v) => v,
            Height::PerSample(v) => v[i],
        };
        if propagate {
            out.push(core_image_error(lat[i], phi[i], hi, conv));
        } else {
            out.push(
                image_error_checked(lat[i], phi[i], hi, conv)
                    .map_err(|e| ParameterError::new_err(format!("sample {i}: {e}")))?,
            );
        }
    }
    Ok(PyArray1::from_vec(py, out))
}

/// The column names of a flight-table row for image-error tags `tags` (one schema for
/// simulated flights and logs).
#[pyfunction]
pub fn flight_table_columns(tags: Vec<String>) -> Vec<String> {
    column_names(&tags)
}

/// The tag `img{tag}_*` of a fixed height (Python's `f"{h:g}"`).
#[pyfunction]
pub fn flight_table_tag(agl_m: f64) -> String {
    height_tag(agl_m)
}

/// Rows of the paper-layout flight table, one dict per group of sample indices.
///
/// `lateral_error` right-positive (m), `phi` roll (rad), `beta` sideslip (rad) or None
/// (NaN columns); `heights`: per image-error column a height in m or one per sample;
/// `tags`: their names in the columns (default `f"{h:g}"`); `convention` of the lateral and
/// image errors; `nonfinite`: "raise" (simulations) or "skip" (logs: each quantity over its
/// finite samples, NaN when it has none).
#[pyfunction]
#[pyo3(signature = (lateral_error, phi, beta, heights, groups, convention = "right", nonfinite = "raise", tags = None))]
#[allow(clippy::too_many_arguments)]
pub fn flight_table<'py>(
    py: Python<'py>,
    lateral_error: PyArrayLike1<'py, f64, AllowTypeChange>,
    phi: PyArrayLike1<'py, f64, AllowTypeChange>,
    beta: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    heights: Vec<Bound<'py, PyAny>>,
    groups: Vec<PyArrayLike1<'py, i64, AllowTypeChange>>,
    convention: &str,
    nonfinite: &str,
    tags: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyList>> {
    let conv = convention_arg(convention)?;
    let nf = nonfinite_arg(nonfinite)?;
    let lat: Vec<f64> = lateral_error.as_array().iter().copied().collect();
    let phi: Vec<f64> = phi.as_array().iter().copied().collect();
    let beta: Option<Vec<f64>> = beta.map(|b| b.as_array().iter().copied().collect());
    let hs = heights
        .iter()
        .enumerate()
        .map(|(k, h)| height_arg(&format!("heights[{k}]"), h))
        .collect::<PyResult<Vec<_>>>()?;
    if let Some(t) = &tags
        && t.len() != hs.len()
    {
        return Err(ParameterError::new_err(format!(
            "`tags` ({}) must name every height ({})",
            t.len(),
            hs.len()
        )));
    }
    let columns: Vec<HeightColumn<'_>> = hs
        .iter()
        .enumerate()
        .map(|(k, h)| HeightColumn {
            tag: match (&tags, h) {
                (Some(t), _) => t[k].clone(),
                (None, HeightArg::Fixed(v)) => height_tag(*v),
                (None, HeightArg::PerSample(_)) => format!("{k}"),
            },
            height: h.as_height(),
        })
        .collect();
    let series = ErrorSeries {
        lateral_right_m: &lat,
        phi_rad: &phi,
        beta_rad: beta.as_deref(),
    };
    let out = PyList::empty(py);
    for (g, ix) in groups.iter().enumerate() {
        let ix = ix
            .as_array()
            .iter()
            .map(|&i| {
                usize::try_from(i).map_err(|_| {
                    ParameterError::new_err(format!("`groups[{g}]` holds a negative index {i}"))
                })
            })
            .collect::<PyResult<Vec<usize>>>()?;
        let row = table_row(&series, &columns, &ix, conv, nf)
            .map_err(|e| ParameterError::new_err(format!("groups[{g}]: {e}")))?;
        let d = PyDict::new(py);
        for (k, v) in row {
            if k == "n" {
                d.set_item(k, v as i64)?;
            } else {
                d.set_item(k, v)?;
            }
        }
        out.append(d)?;
    }
    Ok(out)
}

/// Register this file's functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(image_error, m)?)?;
    m.add_function(wrap_pyfunction!(flight_table, m)?)?;
    m.add_function(wrap_pyfunction!(flight_table_columns, m)?)?;
    m.add_function(wrap_pyfunction!(flight_table_tag, m)?)?;
    Ok(())
}
