//! Autopilot specifications for Python (`AutopilotSpec`, `autopilot_spec`, `survey_spec`):
//! arguments converted, errors naming them.

use crate::aircraft::PyAircraft;
use crate::errors::ParameterError;
use crate::errors::{BindError, BindResult};
use crate::pickling::Ctor;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use wingslevel::autopilot::SurveyConfig;
use wingslevel::autopilot::{
    AotcRudder, Autopilot, AutopilotConfig, AutopilotSpec, Gains, SlewConfig,
};
use wingslevel::design::{DesignSpec, LoopSpec};
use wingslevel::{Dynamics, Error};

/// An autopilot specification: the lateral scheme, design targets (or explicit gains) and
/// options. Gains are synthesised for the aircraft when a simulator is built.
#[pyclass(
    name = "AutopilotSpec",
    module = "wingslevel._core",
    frozen,
    from_py_object
)]
#[derive(Clone)]
pub struct PyAutopilotSpec {
    /// The core specification (checked).
    pub inner: AutopilotSpec,
    /// Display name (the core's default unless the user gave one).
    pub name: String,
    /// The `autopilot_spec` arguments that built it, for pickling.
    pub ctor: Ctor,
}

/// A core argument error re-told with the user's keyword `name` and what it sets.
fn renamed(e: Error, name: &str, what: &str) -> PyErr {
    match e {
        Error::Argument {
            value, expected, ..
        } => ParameterError::new_err(format!(
            "invalid argument `{name}` = {value} ({what}): {expected}"
        )),
        other => BindError(other).into(),
    }
}

/// A core argument error whose argument is named `core`, re-named `keyword` (the Python
/// keyword that sets it); other errors as they are.
fn keyword(e: Error, core: &str, keyword: &str) -> BindError {
    BindError(match e {
        Error::Argument {
            name,
            value,
            expected,
        } if name == core => Error::Argument {
            name: keyword.to_string(),
            value,
            expected,
        },
        other => other,
    })
}

/// The design targets of one loop (`{prefix}_wn`, `{prefix}_zeta`), errors naming them.
fn loop_spec(
    prefix: &str,
    wn: Option<f64>,
    zeta: Option<f64>,
    base: LoopSpec,
) -> PyResult<LoopSpec> {
    let wn = wn.unwrap_or(base.omega_n);
    LoopSpec::new(wn, base.zeta).map_err(|e| {
        renamed(
            e,
            &format!("{prefix}_wn"),
            &format!("{prefix} loop natural frequency, rad/s"),
        )
    })?;
    LoopSpec::new(wn, zeta.unwrap_or(base.zeta)).map_err(|e| {
        renamed(
            e,
            &format!("{prefix}_zeta"),
            &format!("{prefix} loop damping ratio"),
        )
    })
}

fn gains_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Gains> {
    let mut g = Gains::default();
    for (k, val) in d.iter() {
        let key: String = k.extract()?;
        g.set(&key, val.extract()?).map_err(BindError)?;
    }
    Ok(g)
}

/// Build an autopilot specification (see `wingslevel.autopilots` for the documented API).
#[pyfunction]
#[pyo3(signature = (kappa, roll_wn = None, roll_zeta = None, course_zeta = None, w_chi = None, heading_wn = None, heading_zeta = None, phi_max_rad = None, aotc_rudder = "yaw_damper", slew_rate = None, slew_tau = 0.0, roll_ki = 0.0, course_compensation = false, moment_compensation = false, gains = None, name = None))]
#[allow(clippy::too_many_arguments)]
pub fn autopilot_spec(
    kappa: f64,
    roll_wn: Option<f64>,
    roll_zeta: Option<f64>,
    course_zeta: Option<f64>,
    w_chi: Option<f64>,
    heading_wn: Option<f64>,
    heading_zeta: Option<f64>,
    phi_max_rad: Option<f64>,
    aotc_rudder: &str,
    slew_rate: Option<f64>,
    slew_tau: f64,
    roll_ki: f64,
    course_compensation: bool,
    moment_compensation: bool,
    gains: Option<Bound<'_, PyDict>>,
    name: Option<String>,
) -> PyResult<PyAutopilotSpec> {
    let mut cfg = AutopilotConfig::blended(kappa).map_err(BindError)?;
    cfg.aotc_rudder = AotcRudder::from_name(aotc_rudder).map_err(BindError)?;
    if let Some(p) = phi_max_rad {
        cfg.phi_max = p;
    }
    // The core checks the values; its errors are re-named with the keywords.
    match slew_rate {
        Some(r) => {
            let slew = SlewConfig::new(r, slew_tau)
                .map_err(|e| keyword(e, "rate_max", "slew_rate_rad_s"))
                .map_err(|e| keyword(e.0, "tau", "slew_tau_s"))?;
            cfg.slew = Some(slew);
        }
        None => SlewConfig::check_tau(slew_tau).map_err(|e| keyword(e, "tau", "slew_tau_s"))?,
    }
    cfg.course_compensation = course_compensation;
    cfg.moment_compensation = moment_compensation;
    let mut spec = DesignSpec::default();
    spec.roll = loop_spec("roll", roll_wn, roll_zeta, spec.roll)?;
    spec.heading = loop_spec("heading", heading_wn, heading_zeta, spec.heading)?;
    if let Some(z) = course_zeta {
        LoopSpec::new(1.0, z).map_err(|e| renamed(e, "course_zeta", "course loop"))?;
        spec.course_zeta = z;
    }
    if let Some(w) = w_chi {
        spec.w_chi = w;
    }
    let gains = gains.map(|d| gains_from_dict(&d)).transpose()?;
    let inner = AutopilotSpec::new(cfg, spec, gains, roll_ki)
        .map_err(|e| keyword(e, "phi_max", "phi_max_rad"))?;
    let name = name.unwrap_or_else(|| inner.default_name());
    let rudder = aotc_rudder.to_string();
    let gain_list: Option<Vec<(String, f64)>> = inner
        .gains
        .map(|g| g.named().iter().map(|(k, v)| (k.to_string(), *v)).collect());
    let n = name.clone();
    let ctor = Ctor::new("autopilot_spec", move |py| {
        let gains = match &gain_list {
            Some(l) => Some(pyo3::types::PyDict::from_sequence(
                &pyo3::types::PyList::new(py, l)?.into_any(),
            )?),
            None => None,
        };
        crate::py_tuple!(py; kappa, roll_wn, roll_zeta, course_zeta, w_chi, heading_wn,
            heading_zeta, phi_max_rad, rudder, slew_rate, slew_tau, roll_ki,
            course_compensation, moment_compensation, gains, n)
    });
    Ok(PyAutopilotSpec { inner, name, ctor })
}

/// The survey-aware scheme on `base` (whose `kappa` is then set by the supervisor; see
/// `wingslevel::autopilot::survey`). Angles in rad, times in s.
#[pyfunction]
#[pyo3(signature = (base, ramp_s, heading_error_off, heading_error_on, sideslip_off, sideslip_on, rudder_sat_fraction, rudder_sat_s, engage_s, max_handbacks, name = None))]
#[allow(clippy::too_many_arguments)]
pub fn survey_spec(
    base: &PyAutopilotSpec,
    ramp_s: f64,
    heading_error_off: f64,
    heading_error_on: f64,
    sideslip_off: f64,
    sideslip_on: f64,
    rudder_sat_fraction: f64,
    rudder_sat_s: f64,
    engage_s: f64,
    max_handbacks: u32,
    name: Option<String>,
) -> BindResult<PyAutopilotSpec> {
    let cfg = SurveyConfig {
        ramp_s,
        heading_error_off,
        heading_error_on,
        sideslip_off,
        sideslip_on,
        rudder_sat_fraction,
        rudder_sat_s,
        engage_s,
        max_handbacks,
    };
    let mut spec = base.clone();
    spec.inner = base.inner.with_survey(cfg)?;
    spec.name = name.unwrap_or_else(|| spec.inner.default_name());
    // Pickled as this call on the base spec (which pickles by its own call).
    let base_c = base.clone();
    let name_c = spec.name.clone();
    spec.ctor = Ctor::new("survey_spec", move |py| {
        let b = Bound::new(py, base_c.clone())?;
        crate::py_tuple!(py; b, ramp_s, heading_error_off, heading_error_on, sideslip_off,
            sideslip_on, rudder_sat_fraction, rudder_sat_s, engage_s, max_handbacks,
            Some(name_c.clone()))
    });
    Ok(spec)
}

#[pymethods]
impl PyAutopilotSpec {
    /// Display name (AOTC, RATC, blended(kappa=...)).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// Share of the course correction on the rudder.
    #[getter]
    fn kappa(&self) -> f64 {
        self.inner.config.kappa
    }
    /// Whether course slewing is on.
    #[getter]
    fn slewing(&self) -> bool {
        self.inner.config.slew.is_some()
    }
    /// The gains this specification gives on `aircraft` at airspeed `va`, as a dict.
    #[pyo3(signature = (aircraft, va = 25.0))]
    fn gains<'py>(
        &self,
        py: Python<'py>,
        aircraft: &PyAircraft,
        va: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = Dynamics::new(aircraft.inner.clone(), 0.01).map_err(BindError)?;
        let ap = Autopilot::design_spec(&d, va, &self.inner).map_err(BindError)?;
        let out = PyDict::new(py);
        for (k, v) in ap.gains().named() {
            out.set_item(k, v)?;
        }
        Ok(out)
    }
    /// Pickled as the `autopilot_spec` call that built it.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        self.ctor.reduce(py)
    }
    fn __repr__(&self) -> String {
        format!(
            "AutopilotSpec({}, kappa={}, slewing={})",
            self.name,
            self.inner.config.kappa,
            self.inner.config.slew.is_some()
        )
    }
}
