//! The closed-loop simulator for Python (`Simulator`) and its history dicts.

use super::autopilot_specs::PyAutopilotSpec;
use super::plans::PyPlan;
use super::wind::PyWind;
use crate::aircraft::PyAircraft;
use crate::errors::ParameterError;
use crate::errors::{BindError, BindResult};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use wingslevel::autopilot::Autopilot;
use wingslevel::guidance::{Follower, PathManager};
use wingslevel::sim::{COMMAND_NAMES, History, RunEnd, Simulator};
use wingslevel::wind::WindModel;

/// Closed-loop simulator of one aircraft flying a plan: path manager, path follower,
/// autopilot (gains synthesised at the plan's airspeed), wind and the RK4 model of
/// `Dynamics` (same state and input layouts), stepped every `dt` s.
///
/// The aircraft starts trimmed straight and level on the plan's first segment, crabbed
/// into the steady wind (no initial sideslip). Plans whose turns are tighter than
/// `va^2 / (g tan phi_max)` are refused. `run` releases the interpreter and stops on
/// Ctrl-C; a simulator runs one flight at a time (not shared between threads).
/// Lateral errors in the histories are positive right of the track (m).
#[pyclass(name = "Simulator", module = "wingslevel._core")]
pub struct PySimulator {
    pub inner: Simulator,
    pub autopilot_name: String,
    pub plan_label: String,
    pub aircraft_name: String,
    /// The gust seed given at construction (or the wind's), used by `reset()`.
    pub seed: u64,
}

/// Borrow a simulator for a run or a reset, with a message that says what is wrong when
/// another thread (or the same call) is using it.
fn borrow_sim<'py>(slf: &Bound<'py, PySimulator>) -> PyResult<PyRefMut<'py, PySimulator>> {
    slf.try_borrow_mut().map_err(|_| {
        crate::errors::ConcurrentUseError::new_err(
            "this Simulator is in use by another thread (a Simulator flies one run at a \
             time and is not shared between threads: build one per thread, or fly many \
             with wingslevel.run_batch)",
        )
    })
}

pub(super) fn end_name(end: RunEnd) -> &'static str {
    match end {
        RunEnd::Duration => "duration",
        RunEnd::PlanFinished => "plan_finished",
    }
}

pub(super) fn history_to_dict<'py>(
    py: Python<'py>,
    h: History,
    end: RunEnd,
) -> PyResult<Bound<'py, PyDict>> {
    let n = h.len();
    let d = PyDict::new(py);
    // Without sensors the paper's sideslip estimate is that of ideal ones (with sensors
    // it comes with the estimated columns below).
    if h.est.chi.is_empty() {
        d.set_item("beta_est", PyArray1::from_vec(py, h.beta_est()))?;
    }
    d.set_item("t", PyArray1::from_vec(py, h.t))?;
    d.set_item("state", PyArray1::from_vec(py, h.state).reshape([n, 13])?)?;
    d.set_item("inputs", PyArray1::from_vec(py, h.inputs).reshape([n, 4])?)?;
    d.set_item("euler", PyArray1::from_vec(py, h.euler).reshape([n, 3])?)?;
    d.set_item("va", PyArray1::from_vec(py, h.va))?;
    d.set_item("alpha", PyArray1::from_vec(py, h.alpha))?;
    d.set_item("beta", PyArray1::from_vec(py, h.beta))?;
    d.set_item("chi", PyArray1::from_vec(py, h.chi))?;
    d.set_item(
        "commands",
        PyArray1::from_vec(py, h.commands).reshape([n, 6])?,
    )?;
    d.set_item("command_names", COMMAND_NAMES.to_vec())?;
    d.set_item("segment", PyArray1::from_vec(py, h.segment))?;
    d.set_item("kind", PyArray1::from_vec(py, h.kind))?;
    d.set_item("lateral_error", PyArray1::from_vec(py, h.lateral_error))?;
    d.set_item(
        "wind_ned",
        PyArray1::from_vec(py, h.wind_ned).reshape([n, 3])?,
    )?;
    if !h.est.chi.is_empty() {
        let e = h.est;
        d.set_item(
            "est_euler",
            PyArray1::from_vec(py, e.euler).reshape([n, 3])?,
        )?;
        d.set_item("est_chi", PyArray1::from_vec(py, e.chi))?;
        d.set_item(
            "est_position",
            PyArray1::from_vec(py, e.position).reshape([n, 3])?,
        )?;
        d.set_item("est_va", PyArray1::from_vec(py, e.va))?;
        d.set_item("est_beta", PyArray1::from_vec(py, e.beta))?;
        d.set_item("beta_est", PyArray1::from_vec(py, e.beta_gps))?;
        d.set_item("est_lateral_error", PyArray1::from_vec(py, e.lateral_error))?;
    }
    d.set_item("end", end_name(end))?;
    Ok(d)
}

impl PySimulator {
    /// The survey scheme's events at or after time `t0` (s), as the dicts of `events`.
    pub(super) fn events_since<'py>(
        &self,
        py: Python<'py>,
        t0: f64,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .autopilot()
            .survey_events()
            .iter()
            .filter(|e| e.t >= t0)
            .map(|e| {
                let d = PyDict::new(py);
                d.set_item("t_s", e.t)?;
                d.set_item("kind", e.kind.name())?;
                d.set_item("segment", e.segment)?;
                d.set_item("reason", &e.reason)?;
                Ok(d)
            })
            .collect()
    }
}

#[pymethods]
impl PySimulator {
    /// Build a simulator: the autopilot's gains are synthesised for `aircraft` at the plan's
    /// airspeed; the aircraft starts trimmed on the plan's first segment.
    #[new]
    #[pyo3(signature = (aircraft, autopilot, plan, wind = None, dt = 0.01, chi_inf = None, k_path = None, k_orbit = None, seed = None, sensors = None, actuators = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        aircraft: &PyAircraft,
        autopilot: &PyAutopilotSpec,
        plan: &PyPlan,
        wind: Option<&PyWind>,
        dt: f64,
        chi_inf: Option<f64>,
        k_path: Option<f64>,
        k_orbit: Option<f64>,
        seed: Option<u64>,
        sensors: Option<&Bound<'_, PyAny>>,
        actuators: Option<&crate::sensors::PyActuators>,
    ) -> BindResult<Self> {
        let mut f = Follower::default();
        if let Some(v) = chi_inf {
            f.chi_inf = v;
        }
        if let Some(v) = k_path {
            f.k_path = v;
        }
        if let Some(v) = k_orbit {
            f.k_orbit = v;
        }
        f.validate()?;
        let (w, wseed) = match wind {
            Some(w) => (w.inner.clone(), w.seed),
            None => (WindModel::calm(), 0),
        };
        let seed = seed.unwrap_or(wseed);
        let dynm = aircraft.model(dt)?;
        let mut sim = Simulator::designed(dynm, &autopilot.inner, &plan.inner, f, w, seed)?;
        if let Some(s) = sensors {
            sim.set_sensors(crate::sensors::suite_of(s)?)?;
        }
        sim.set_actuators(actuators.map(|a| a.inner))?;
        Ok(PySimulator {
            seed,
            inner: sim,
            autopilot_name: autopilot.name.clone(),
            plan_label: plan.label.clone(),
            aircraft_name: aircraft.inner.name.clone(),
        })
    }

    /// Restart at the plan start (or at `state`), gusts reseeded with `seed` (by default
    /// the simulator's own seed, so that `reset()` repeats the flight bit for bit).
    #[pyo3(signature = (seed = None, state = None))]
    fn reset(slf: &Bound<'_, Self>, seed: Option<u64>, state: Option<Vec<f64>>) -> PyResult<()> {
        let mut this = borrow_sim(slf)?;
        let x = match state {
            Some(v) => {
                if v.len() != 13 {
                    return Err(ParameterError::new_err(format!(
                        "`state` must have 13 values, got {}",
                        v.len()
                    )));
                }
                Some(wingslevel::State::from_column_slice(&v))
            }
            None => None,
        };
        let s = seed.unwrap_or(this.seed);
        this.inner.reset(s, x).map_err(BindError)?;
        Ok(())
    }

    /// Fly for `duration` s (or until the plan ends when `until_plan_end`), recording every
    /// `record_every`-th step; returns a dict of numpy arrays (wrapped by `FlightResult`).
    #[pyo3(signature = (duration, until_plan_end = true, record_every = 1))]
    fn run<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
        duration: f64,
        until_plan_end: bool,
        record_every: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut this = borrow_sim(slf)?;
        let sim = &mut this.inner;
        let steps = duration / sim.dynamics().dt();
        let (h, end) = crate::detach::detach(py, steps, |stop| {
            sim.run_stoppable(duration, until_plan_end, record_every, stop)
        })?;
        history_to_dict(py, h, end)
    }

    /// Time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    /// Current state.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.state().as_slice())
    }
    /// Integration step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dynamics().dt()
    }
    /// Whether the plan has been flown to its end.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.manager().finished()
    }
    /// Name of the autopilot.
    #[getter]
    fn autopilot_name(&self) -> &str {
        &self.autopilot_name
    }
    /// Label of the plan.
    #[getter]
    fn plan_label(&self) -> &str {
        &self.plan_label
    }
    /// Name of the aircraft.
    #[getter]
    fn aircraft_name(&self) -> &str {
        &self.aircraft_name
    }
    /// The survey scheme's events since the last reset (list of dicts with `t_s`, `kind`,
    /// `segment`, `reason`; empty for the other schemes).
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.events_since(py, f64::NEG_INFINITY)
    }
    /// Gains in use.
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (k, v) in self.inner.autopilot().gains().named() {
            out.set_item(k, v)?;
        }
        Ok(out)
    }
    /// Make `steps` steps from the current state (the steps of `run`, bit for bit),
    /// recording every `record_every`-th; with `hold_inputs` `(delta_e, delta_a, delta_r,
    /// delta_t)` the surfaces are held there instead of the autopilot's.
    #[pyo3(signature = (steps, until_plan_end = false, record_every = 1, hold_inputs = None))]
    fn run_steps<'py>(
        &mut self,
        py: Python<'py>,
        steps: usize,
        until_plan_end: bool,
        record_every: usize,
        hold_inputs: Option<(f64, f64, f64, f64)>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let hold = match hold_inputs {
            Some((e, a, r, t)) => {
                if !([e, a, r, t].iter().all(|v| v.is_finite()) && (0.0..=1.0).contains(&t)) {
                    return Err(ParameterError::new_err(format!(
                        "`hold_inputs` must be finite (delta_e, delta_a, delta_r, delta_t) with \
                         delta_t in [0, 1], got ({e}, {a}, {r}, {t})"
                    )));
                }
                Some(wingslevel::Inputs {
                    delta_e: e,
                    delta_a: a,
                    delta_r: r,
                    delta_t: t,
                })
            }
            None => None,
        };
        let sim = &mut self.inner;
        let (h, end) = py
            .detach(|| sim.run_steps(steps, until_plan_end, record_every, hold))
            .map_err(BindError)?;
        history_to_dict(py, h, end)
    }
    /// Replace the autopilot in flight, its gains synthesised at `va` (default the current
    /// airspeed command); `carry_states` continues the controller states.
    #[pyo3(signature = (autopilot, va = None, carry_states = true))]
    fn set_autopilot(
        &mut self,
        autopilot: &PyAutopilotSpec,
        va: Option<f64>,
        carry_states: bool,
    ) -> BindResult<()> {
        let va = va.unwrap_or_else(|| self.inner.manager().command().va_c);
        let ap = Autopilot::design_spec(self.inner.dynamics(), va, &autopilot.inner)?;
        self.inner.set_autopilot(ap, carry_states);
        self.autopilot_name = autopilot.name.clone();
        Ok(())
    }
    /// Change some gains in flight (a dict name -> value; the others kept).
    fn set_gains(&mut self, gains: Bound<'_, PyDict>) -> PyResult<()> {
        let mut g = *self.inner.autopilot().gains();
        for (k, val) in gains.iter() {
            let key: String = k.extract()?;
            g.set(&key, val.extract()?).map_err(BindError)?;
        }
        self.inner.set_gains(g).map_err(BindError)?;
        Ok(())
    }
    /// Replace the wind from the next step on.
    fn set_wind(&mut self, wind: &PyWind) {
        self.inner.set_wind(wind.inner.clone());
    }
    /// Fly `plan` from the current state from the next step on.
    fn set_plan(&mut self, plan: &PyPlan) -> BindResult<()> {
        self.inner.set_plan(PathManager::new(&plan.inner)?);
        self.plan_label = plan.label.clone();
        Ok(())
    }
    /// Index of the active segment of the plan.
    #[getter]
    fn active_segment(&self) -> usize {
        self.inner.manager().active()
    }
}
