//! Trim, linear models and gain synthesis for Python.

use crate::aircraft::PyAircraft;
use crate::convert::to_py1;
use crate::errors::BindResult;
use numpy::{PyArray1, PyArray2, ToPyArray};
use pyo3::prelude::*;
use wingslevel::design;
use wingslevel::linear::{LAT_INPUTS, LAT_STATES, LON_INPUTS, LON_STATES, LinearModel};
use wingslevel::{Dynamics, Trim};

/// A trimmed flight condition.
#[pyclass(name = "Trim", module = "wingslevel._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyTrim {
    pub inner: Trim,
    pub aircraft: wingslevel::AircraftParams,
}

#[pymethods]
impl PyTrim {
    /// Trimmed 13-value state (origin, heading north), layout as `Dynamics`:
    /// `[p_n, p_e, p_d, u, v, w, e0, e1, e2, e3, p, q, r]`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_py1(py, self.inner.state.as_slice())
    }
    /// Trimmed inputs `[delta_e, delta_a, delta_r, delta_t]` (rad, rad, rad, throttle in
    /// [0, 1]); see `limit_violations` for those beyond the aircraft's limits.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_py1(py, &self.inner.inputs.to_array())
    }
    /// Airspeed, m/s.
    #[getter]
    fn va(&self) -> f64 {
        self.inner.va
    }
    /// Flight-path angle, rad.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma
    }
    /// Signed turn radius, m (inf when straight).
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
    }
    /// Angle of attack, rad.
    #[getter]
    fn alpha(&self) -> f64 {
        self.inner.alpha
    }
    /// Sideslip, rad (0).
    #[getter]
    fn beta(&self) -> f64 {
        self.inner.beta
    }
    /// Bank, rad.
    #[getter]
    fn phi(&self) -> f64 {
        self.inner.phi
    }
    /// Pitch, rad.
    #[getter]
    fn theta(&self) -> f64 {
        self.inner.theta
    }
    /// Norm of the residual body accelerations.
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual
    }
    /// Newton iterations used.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }
    /// Inputs beyond the aircraft's limits, one `"name = value beyond limit"` each
    /// (empty for a trim the airframe can hold; only `trim(..., strict=False)` returns
    /// others).
    #[getter]
    fn limit_violations(&self) -> Vec<String> {
        self.inner
            .limit_violations(&self.aircraft)
            .iter()
            .map(|(n, v, l)| format!("{n} = {v:.4} beyond {l}"))
            .collect()
    }
    /// Pickled as `trim(aircraft, va, gamma, radius, strict=False)` (trimming is
    /// deterministic: the same solution bit for bit).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let a = crate::aircraft::PyAircraft::new(self.aircraft.clone());
        let (va, gamma, radius) = (self.inner.va, self.inner.gamma, self.inner.radius);
        crate::pickling::Ctor::new(
            "trim",
            move |py| crate::py_tuple!(py; a, va, gamma, radius, false),
        )
        .reduce(py)
    }

    fn __repr__(&self) -> String {
        let t = &self.inner;
        format!(
            "Trim(va={}, gamma={}, radius={}, alpha={:.6}, phi={:.6}, theta={:.6}, delta={:?}, residual={:.2e})",
            t.va,
            t.gamma,
            t.radius,
            t.alpha,
            t.phi,
            t.theta,
            t.inputs.to_array(),
            t.residual
        )
    }
}

/// Trim `aircraft` at airspeed `va` (m/s), flight-path angle `gamma` (rad) and signed turn
/// radius `radius` (m; positive clockwise seen from above; inf for straight flight).
///
/// A trim needing a surface beyond the aircraft's limits (`limits.delta_e_max` etc.) or a
/// throttle outside [0, 1] raises `SynthesisError` naming the input and the limit; with
/// `strict=False` it is returned instead, flagged in `Trim.limit_violations`.
#[pyfunction]
#[pyo3(signature = (aircraft, va, gamma = 0.0, radius = f64::INFINITY, strict = true))]
#[pyo3(text_signature = "(aircraft, va, gamma=0.0, radius=math.inf, strict=True)")]
pub fn trim(
    aircraft: &PyAircraft,
    va: f64,
    gamma: f64,
    radius: f64,
    strict: bool,
) -> BindResult<PyTrim> {
    let d = Dynamics::new(aircraft.inner.clone(), 0.01)?;
    let t = wingslevel::trim(&d, va, gamma, radius)?;
    if strict {
        t.check_limits(&aircraft.inner)?;
    }
    Ok(PyTrim {
        inner: t,
        aircraft: aircraft.inner.clone(),
    })
}

/// Linear model at a trim.
#[pyclass(name = "LinearModel", module = "wingslevel._core", frozen)]
pub struct PyLinearModel {
    pub inner: LinearModel,
    /// The trim it was linearised about (its aircraft included), for pickling.
    pub trim: PyTrim,
}

macro_rules! getters {
    ($($name:ident => $doc:literal),* $(,)?; $($rest:tt)*) => {
        #[pymethods]
        impl PyLinearModel {
            $(
                #[doc = $doc]
                #[getter]
                fn $name(&self) -> f64 { self.inner.$name }
            )*
            $($rest)*
        }
    };
}

getters!(
    va => "Trim airspeed, m/s.",
    a_phi1 => "Roll: phi/delta_a = a_phi2 / (s (s + a_phi1)), 1/s.",
    a_phi2 => "Roll input gain, 1/s^2.",
    a_beta1 => "Sideslip: beta/delta_r = a_beta2 / (s + a_beta1).",
    a_beta2 => "Sideslip input gain.",
    a_psi1 => "Yaw (eq:gen51): psi_ddot = -a_psi1 psi_dot + a_psi2 delta_r, 1/s.",
    a_psi2 => "Yaw input gain, 1/s^2.",
    a_theta1 => "Pitch: theta/delta_e = a_theta3 / (s^2 + a_theta1 s + a_theta2).",
    a_theta2 => "Pitch stiffness term.",
    a_theta3 => "Pitch input gain.",
    a_v1 => "Airspeed: Va_dot = -a_V1 Va + a_V2 delta_t - a_V3 (theta - alpha).",
    a_v2 => "Throttle effectiveness.",
    a_v3 => "g cos(theta - alpha).",
    dthrust_ddelta_t => "dT/d delta_t at trim, N.",
    dthrust_dva => "dT/dVa at trim, N s/m.";
    /// Lateral `(A, B)`: states (v, p, r, phi, psi), inputs (delta_a, delta_r).
    fn lateral_ss<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>) {
        (
            nalgebra_to_py(py, &self.inner.a_lat),
            nalgebra_to_py(py, &self.inner.b_lat),
        )
    }
    /// Longitudinal `(A, B)`: states (u, w, q, theta, h), inputs (delta_e, delta_t).
    fn longitudinal_ss<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>) {
        (
            nalgebra_to_py(py, &self.inner.a_lon),
            nalgebra_to_py(py, &self.inner.b_lon),
        )
    }
    /// Eigenvalues of the lateral A, sorted by real part.
    fn lateral_eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<num_complex::Complex64>> {
        PyArray1::from_vec(py, self.inner.lateral_eigenvalues())
    }
    /// Eigenvalues of the longitudinal A, sorted by real part.
    fn longitudinal_eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<num_complex::Complex64>> {
        PyArray1::from_vec(py, self.inner.longitudinal_eigenvalues())
    }
    /// Pickled as `linear_model(aircraft, trim)`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let t = self.trim.clone();
        let a = PyAircraft::new(t.aircraft.clone());
        crate::pickling::Ctor::new("linear_model", move |py| crate::py_tuple!(py; a, t))
            .reduce(py)
    }
    /// State and input names `(lat_states, lat_inputs, lon_states, lon_inputs)`.
    #[staticmethod]
    fn names() -> (
        Vec<&'static str>,
        Vec<&'static str>,
        Vec<&'static str>,
        Vec<&'static str>,
    ) {
        (
            LAT_STATES.to_vec(),
            LAT_INPUTS.to_vec(),
            LON_STATES.to_vec(),
            LON_INPUTS.to_vec(),
        )
    }
    fn __repr__(&self) -> String {
        let l = &self.inner;
        format!(
            "LinearModel(va={}, a_phi1={:.6}, a_phi2={:.6}, a_psi1={:.6}, a_psi2={:.6}, a_beta1={:.6}, a_beta2={:.6})",
            l.va, l.a_phi1, l.a_phi2, l.a_psi1, l.a_psi2, l.a_beta1, l.a_beta2
        )
    }
);

fn nalgebra_to_py<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &nalgebra::SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect();
    let a = numpy::ndarray::Array2::from_shape_fn((R, C), |(i, j)| rows[i][j]);
    a.to_pyarray(py)
}

/// The linear model of `aircraft` about `trim`.
#[pyfunction]
pub fn linear_model(aircraft: &PyAircraft, trim: &PyTrim) -> BindResult<PyLinearModel> {
    let d = Dynamics::new(aircraft.inner.clone(), 0.01)?;
    Ok(PyLinearModel {
        inner: LinearModel::new(&d, &trim.inner),
        trim: trim.clone(),
    })
}

/// RATC heading gains of eq:gen61c: `(k_p, k_d)` with `k_p = omega_n^2 / a_psi2` and
/// `k_d = (2 zeta omega_n - a_psi1) / a_psi2`.
#[pyfunction]
pub fn ratc_gains(a_psi1: f64, a_psi2: f64, omega_n: f64, zeta: f64) -> BindResult<(f64, f64)> {
    Ok(design::ratc_gains(a_psi1, a_psi2, omega_n, zeta)?)
}

/// Roll-loop PD gains `(k_p, k_d)` for `phi/delta_a = a_phi2 / (s (s + a_phi1))`.
#[pyfunction]
pub fn roll_gains(a_phi1: f64, a_phi2: f64, omega_n: f64, zeta: f64) -> BindResult<(f64, f64)> {
    let g = design::roll_gains(a_phi1, a_phi2, design::LoopSpec::new(omega_n, zeta)?)?;
    Ok((g.kp, g.kd))
}

fn loop_dict<'py>(
    py: Python<'py>,
    gains: &[(&str, f64)],
    spec: design::LoopSpec,
    poles: [num_complex::Complex64; 2],
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let d = pyo3::types::PyDict::new(py);
    let g = pyo3::types::PyDict::new(py);
    for (k, v) in gains {
        g.set_item(*k, *v)?;
    }
    d.set_item("gains", g)?;
    d.set_item("omega_n", spec.omega_n)?;
    d.set_item("zeta", spec.zeta)?;
    d.set_item("poles", PyArray1::from_vec(py, poles.to_vec()))?;
    Ok(d)
}

/// Synthesise every loop of `autopilot` (default targets when omitted) for `aircraft`
/// trimmed straight and level at `va`: a dict `{loop: {"gains", "omega_n", "zeta",
/// "poles"}}` with the designed closed-loop poles of each loop, plus `"k_theta_dc"`.
#[pyfunction]
#[pyo3(signature = (aircraft, va = 25.0, autopilot = None))]
pub fn synthesize<'py>(
    py: Python<'py>,
    aircraft: &PyAircraft,
    va: f64,
    autopilot: Option<&crate::closedloop::PyAutopilotSpec>,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let map = |e| PyErr::from(crate::errors::BindError(e));
    let d = Dynamics::new(aircraft.inner.clone(), 0.01).map_err(map)?;
    let spec = autopilot.map(|a| a.inner.design).unwrap_or_default();
    let (_, _, gs) = design::synthesize_at(&d, va, &spec).map_err(map)?;
    let out = pyo3::types::PyDict::new(py);
    let pd = |g: design::PdGains| [("kp", g.kp), ("kd", g.kd)];
    let pi = |g: design::PiGains| [("kp", g.kp), ("ki", g.ki)];
    out.set_item(
        "roll",
        loop_dict(py, &pd(gs.roll.gains), gs.roll.spec, gs.roll.poles)?,
    )?;
    out.set_item(
        "course",
        loop_dict(py, &pi(gs.course.gains), gs.course.spec, gs.course.poles)?,
    )?;
    out.set_item(
        "heading",
        loop_dict(py, &pd(gs.heading.gains), gs.heading.spec, gs.heading.poles)?,
    )?;
    out.set_item(
        "sideslip",
        loop_dict(
            py,
            &pi(gs.sideslip.gains),
            gs.sideslip.spec,
            gs.sideslip.poles,
        )?,
    )?;
    out.set_item(
        "pitch",
        loop_dict(py, &pd(gs.pitch.gains), gs.pitch.spec, gs.pitch.poles)?,
    )?;
    out.set_item(
        "altitude",
        loop_dict(
            py,
            &pi(gs.altitude.gains),
            gs.altitude.spec,
            gs.altitude.poles,
        )?,
    )?;
    out.set_item(
        "airspeed",
        loop_dict(
            py,
            &pi(gs.airspeed.gains),
            gs.airspeed.spec,
            gs.airspeed.poles,
        )?,
    )?;
    out.set_item("k_theta_dc", gs.k_theta_dc)?;
    Ok(out)
}
