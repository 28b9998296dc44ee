//! Reinforcement-learning environments for Python: the `ImageSurvey` task core
//! (`SurveyEnvCore`, one environment, one Rust call per agent step) and its batch
//! (`SurveyEnvBatch`, many environments stepped in parallel). Glue only: observation,
//! reward and termination live in `wingslevel::env`.

use crate::aircraft::PyAircraft;
use crate::closedloop::{PyAutopilotSpec, PyPlan, PyWind};
use crate::errors::{BindError, BindResult, ParameterError, WingslevelMemoryError};
use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use pyo3::{IntoPyObjectExt, intern};
use wingslevel::env::{
    CHUNK, EnvBatch, EnvConfig, FAILURE_NAMES, Info, NOISE_DIM, OBS_DIM, OBS_NAMES, OPTION_NAMES,
    Outcome, ResetParams, SurveyEnv, TaskOptions,
};
use wingslevel::guidance::Follower;
use wingslevel::sim::{KIND_NAMES, Simulator};
use wingslevel::wind::WindModel;

/// Convert one task option for `TaskOptions` (types only: defaults and ranges are the
/// core's); `None` keeps the default.
fn set_option(opts: &mut TaskOptions, key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    if v.is_none() {
        return Ok(());
    }
    let is_bool = v.is_instance_of::<pyo3::types::PyBool>();
    match key {
        "action_mode" => {
            let s: String = v.extract().map_err(|_| {
                ParameterError::new_err(format!("`action_mode` must be a string, got {v}"))
            })?;
            opts.set_action_mode(&s).map_err(BindError)?;
        }
        "decimation" => {
            let n: i64 = v.extract().ok().filter(|_| !is_bool).ok_or_else(|| {
                ParameterError::new_err(format!(
                    "`decimation` must be an integer in [1, 10000], got {v}"
                ))
            })?;
            opts.set_decimation(n).map_err(BindError)?;
        }
        _ if !OPTION_NAMES.contains(&key) => {
            return Err(ParameterError::new_err(format!(
                "unknown environment option `{key}` (options: {})",
                OPTION_NAMES.join(", ")
            )));
        }
        _ => {
            let x: f64 = v.extract().ok().filter(|_| !is_bool).ok_or_else(|| {
                ParameterError::new_err(format!("`{key}` must be a number, got {v}"))
            })?;
            opts.set_number(key, x).map_err(BindError)?;
        }
    }
    Ok(())
}

fn info_dict<'py>(py: Python<'py>, i: &Info) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "time"), i.time)?;
    d.set_item(intern!(py, "lateral_error"), i.lateral_error)?;
    d.set_item(intern!(py, "image_error"), i.image_error)?;
    d.set_item(intern!(py, "segment"), i.segment)?;
    d.set_item(
        intern!(py, "segment_kind"),
        KIND_NAMES[usize::from(i.kind).min(KIND_NAMES.len() - 1)],
    )?;
    d.set_item(
        intern!(py, "failure"),
        FAILURE_NAMES[usize::from(i.failure).min(FAILURE_NAMES.len() - 1)],
    )?;
    d.set_item(intern!(py, "gust_seed"), i.gust_seed)?;
    Ok(d)
}

/// A float action of `n` values from a numpy float32/float64 array (fast paths) or anything
/// array-like.
fn action_vec(a: &Bound<'_, PyAny>, n: usize) -> PyResult<[f64; 4]> {
    let mut out = [0.0; 4];
    let mut fill = |len: usize, get: &dyn Fn(usize) -> f64| -> PyResult<()> {
        if len != n {
            return Err(ParameterError::new_err(format!(
                "`action` must have shape ({n},), got {len} values"
            )));
        }
        for (k, o) in out.iter_mut().take(n).enumerate() {
            let v = get(k);
            if v.is_nan() {
                return Err(ParameterError::new_err(format!("`action`[{k}] is NaN")));
            }
            *o = v;
        }
        Ok(())
    };
    if let Ok(arr) = a.cast::<PyArray1<f32>>() {
        let v = arr
            .to_vec()
            .map_err(|e| ParameterError::new_err(e.to_string()))?;
        fill(v.len(), &|k| f64::from(v[k]))?;
    } else if let Ok(arr) = a.cast::<PyArray1<f64>>() {
        let v = arr
            .to_vec()
            .map_err(|e| ParameterError::new_err(e.to_string()))?;
        fill(v.len(), &|k| v[k])?;
    } else {
        let arr: PyArrayLike1<'_, f64, AllowTypeChange> = a.extract().map_err(|_| {
            ParameterError::new_err(format!("`action` must be {n} numbers, got {a}"))
        })?;
        let v = arr.as_array();
        fill(v.len(), &|k| v[k])?;
    }
    Ok(out)
}

fn noise_arg(noise: (f64, f64, f64)) -> [f64; NOISE_DIM] {
    [noise.0, noise.1, noise.2]
}

/// Core of one `ImageSurvey` environment (wrapped by `wingslevel.envs.ImageSurveyEnv`).
#[pyclass(name = "SurveyEnvCore", module = "wingslevel._core")]
#[derive(Clone)]
pub struct PySurveyEnv {
    inner: SurveyEnv,
    /// Whether `step` may be called: after `reset`, until an episode ends.
    ready: bool,
}

#[pymethods]
impl PySurveyEnv {
    /// Build from the aircraft, the autopilot flying what the agent does not, the plan, the
    /// wind, the physics step `dt` (s) and a dict of task options (see
    /// `wingslevel.envs.ImageSurveyEnv`).
    #[new]
    #[pyo3(signature = (aircraft, autopilot, plan, wind = None, dt = 0.01, options = None))]
    fn new(
        aircraft: &PyAircraft,
        autopilot: &PyAutopilotSpec,
        plan: &PyPlan,
        wind: Option<&PyWind>,
        dt: f64,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut opts =
            TaskOptions::for_flight(aircraft.inner.stall.alpha0, plan.inner.airspeed_mps);
        if let Some(d) = options {
            for (k, v) in d.iter() {
                let key: String = k.extract()?;
                set_option(&mut opts, &key, &v)?;
            }
        }
        opts.validate().map_err(BindError)?;
        let inner = build(
            aircraft,
            autopilot,
            plan,
            wind,
            dt,
            opts.follower,
            opts.config,
        )?;
        Ok(PySurveyEnv {
            inner,
            ready: false,
        })
    }

    /// Start an episode with gust seed `gust_seed` and the perturbation draws `noise`
    /// (three numbers in [-1, 1]); returns `(observation, info)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        gust_seed: u64,
        noise: (f64, f64, f64),
    ) -> PyResult<Bound<'py, PyTuple>> {
        let o = self
            .inner
            .reset(&ResetParams {
                gust_seed,
                noise: noise_arg(noise),
            })
            .map_err(BindError)?;
        self.ready = true;
        let obs = PyArray1::from_slice(py, &o.obs);
        PyTuple::new(py, [obs.into_any(), info_dict(py, &o.info)?.into_any()])
    }

    /// One agent step; returns `(observation, reward, terminated, truncated, info)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        if !self.ready {
            return Err(crate::errors::StateError::new_err(
                "the environment needs a reset: call reset() before the first step and after \
                 an episode has terminated or been truncated",
            ));
        }
        let n = self.inner.action_dim();
        let a = action_vec(action, n)?;
        let o: Outcome = self.inner.step(&a[..n]);
        if o.terminated || o.truncated {
            self.ready = false;
        }
        PyTuple::new(
            py,
            [
                PyArray1::from_slice(py, &o.obs).into_any(),
                o.reward.into_bound_py_any(py)?,
                o.terminated.into_bound_py_any(py)?,
                o.truncated.into_bound_py_any(py)?,
                info_dict(py, &o.info)?.into_any(),
            ],
        )
    }

    /// Lower observation bounds.
    #[getter]
    fn obs_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.inner.obs_bounds().0)
    }
    /// Upper observation bounds.
    #[getter]
    fn obs_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.inner.obs_bounds().1)
    }
    /// Number of action entries.
    #[getter]
    fn action_dim(&self) -> usize {
        self.inner.action_dim()
    }
    /// Agent steps before truncation.
    #[getter]
    fn max_steps(&self) -> u64 {
        self.inner.max_steps()
    }
    /// Agent step, s.
    #[getter]
    fn agent_dt(&self) -> f64 {
        self.inner.simulator().dynamics().dt() * self.inner.config().decimation as f64
    }
    /// Simulation time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.simulator().time()
    }
    /// Current 13-value state.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.state().as_slice())
    }
    /// Inputs applied in the last physics step `(delta_e, delta_a, delta_r, delta_t)`.
    #[getter]
    fn last_inputs(&self) -> Option<(f64, f64, f64, f64)> {
        self.inner.simulator().last().map(|r| {
            (
                r.inputs.delta_e,
                r.inputs.delta_a,
                r.inputs.delta_r,
                r.inputs.delta_t,
            )
        })
    }
    /// Observation entry names.
    #[staticmethod]
    fn obs_names() -> Vec<&'static str> {
        OBS_NAMES.to_vec()
    }
    /// Failure names by code (code 0, "": no failure).
    #[staticmethod]
    fn failure_names() -> Vec<&'static str> {
        FAILURE_NAMES.to_vec()
    }
}

fn build(
    aircraft: &PyAircraft,
    autopilot: &PyAutopilotSpec,
    plan: &PyPlan,
    wind: Option<&PyWind>,
    dt: f64,
    follower: Follower,
    cfg: EnvConfig,
) -> BindResult<SurveyEnv> {
    let w = match wind {
        Some(w) => w.inner.clone(),
        None => WindModel::calm(),
    };
    let dynm = aircraft.model(dt)?;
    let sim = Simulator::designed(dynm, &autopilot.inner, &plan.inner, follower, w, 0)?;
    Ok(SurveyEnv::new(sim, cfg)?)
}

/// Many copies of one `SurveyEnvCore` stepped in parallel (rayon, interpreter released);
/// results bit-identical to stepping the copies one by one.
#[pyclass(name = "SurveyEnvBatch", module = "wingslevel._core")]
pub struct PySurveyEnvBatch {
    /// The environments, their groups' autopilot laws held in lanes between steps.
    batch: EnvBatch,
    out: Vec<Outcome>,
    resets: Vec<Option<ResetParams>>,
    /// A step was stopped by Ctrl-C part way: some environments stepped, others not, so
    /// the batch must be reset before it steps again.
    interrupted: bool,
}

/// Closed-loop steps made between two looks at the stop flag in a long batch step (see
/// [`PySurveyEnvBatch::run`]): 8192 aircraft-steps take a few ms, so Ctrl-C answers well
/// inside a second even at a large decimation. Blocks hold at least 64 environments.
const STOP_EVERY_STEPS: usize = 8192;

/// Largest memory a batch of environments may take: 16 GiB.
const MAX_BATCH_BYTES: usize = 1 << 34;

type BatchResult<'py> = Bound<'py, PyTuple>;

fn outcome_arrays<'py>(py: Python<'py>, out: &[Outcome]) -> PyResult<BatchResult<'py>> {
    let n = out.len();
    let mut obs = Vec::with_capacity(n * OBS_DIM);
    let mut rew = Vec::with_capacity(n);
    let mut term = Vec::with_capacity(n);
    let mut trunc = Vec::with_capacity(n);
    let mut time = Vec::with_capacity(n);
    let mut lat = Vec::with_capacity(n);
    let mut img = Vec::with_capacity(n);
    let mut seg = Vec::with_capacity(n);
    let mut kind = Vec::with_capacity(n);
    let mut fail = Vec::with_capacity(n);
    let mut seed = Vec::with_capacity(n);
    for o in out {
        obs.extend_from_slice(&o.obs);
        rew.push(o.reward);
        term.push(o.terminated);
        trunc.push(o.truncated);
        time.push(o.info.time);
        lat.push(o.info.lateral_error);
        img.push(o.info.image_error);
        seg.push(o.info.segment as i64);
        kind.push(o.info.kind);
        fail.push(o.info.failure);
        seed.push(o.info.gust_seed as i64);
    }
    let items: Vec<Bound<'py, PyAny>> = vec![
        PyArray1::from_vec(py, obs)
            .reshape([n, OBS_DIM])?
            .into_any(),
        PyArray1::from_vec(py, rew).into_any(),
        PyArray1::from_vec(py, term).into_any(),
        PyArray1::from_vec(py, trunc).into_any(),
        PyArray1::from_vec(py, time).into_any(),
        PyArray1::from_vec(py, lat).into_any(),
        PyArray1::from_vec(py, img).into_any(),
        PyArray1::from_vec(py, seg).into_any(),
        PyArray1::from_vec(py, kind).into_any(),
        PyArray1::from_vec(py, fail).into_any(),
        PyArray1::from_vec(py, seed).into_any(),
    ];
    PyTuple::new(py, items)
}

fn noise_rows(
    noise: &PyArrayLike2<'_, f64, AllowTypeChange>,
    k: usize,
) -> PyResult<Vec<[f64; NOISE_DIM]>> {
    let v = noise.as_array();
    if v.dim() != (k, NOISE_DIM) {
        return Err(ParameterError::new_err(format!(
            "`noise` must have shape ({k}, {NOISE_DIM}), got {:?}",
            v.dim()
        )));
    }
    Ok((0..k).map(|i| [v[[i, 0]], v[[i, 1]], v[[i, 2]]]).collect())
}

#[pymethods]
impl PySurveyEnvBatch {
    /// `num_envs` copies of `template`.
    #[new]
    fn new(template: &PySurveyEnv, num_envs: usize) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(ParameterError::new_err("`num_envs` must be >= 1, got 0"));
        }
        // Refuse what cannot fit instead of aborting the process on a failed allocation.
        let per_env = std::mem::size_of::<SurveyEnv>()
            + EnvBatch::LANE_BYTES_PER_ENV
            + std::mem::size_of::<Outcome>()
            + std::mem::size_of::<Option<ResetParams>>()
            + std::mem::size_of_val(template.inner.simulator().manager().segments());
        let too_big = || {
            WingslevelMemoryError::new_err(format!(
                "`num_envs` = {num_envs} does not fit in memory: each environment takes \
                 {per_env} bytes, at most {} GiB in all are allowed",
                MAX_BATCH_BYTES >> 30
            ))
        };
        if num_envs.saturating_mul(per_env) > MAX_BATCH_BYTES {
            return Err(too_big());
        }
        let mut envs = Vec::new();
        let mut out = Vec::new();
        let mut resets = Vec::new();
        if envs.try_reserve_exact(num_envs).is_err()
            || out.try_reserve_exact(num_envs).is_err()
            || resets.try_reserve_exact(num_envs).is_err()
        {
            return Err(too_big());
        }
        envs.resize(num_envs, template.inner.clone());
        out.resize(num_envs, Outcome::default());
        resets.resize(num_envs, None);
        Ok(PySurveyEnvBatch {
            batch: EnvBatch::new(envs).map_err(BindError)?,
            out,
            resets,
            interrupted: false,
        })
    }

    /// Reset every environment: `gust_seeds` (N,), `noise` (N, 3). Returns the tuple of
    /// arrays `(obs, reward, terminated, truncated, time, lateral_error, image_error,
    /// segment, kind, failure, gust_seed)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        gust_seeds: Vec<u64>,
        noise: PyArrayLike2<'py, f64, AllowTypeChange>,
    ) -> PyResult<BatchResult<'py>> {
        let n = self.batch.len();
        if gust_seeds.len() != n {
            return Err(ParameterError::new_err(format!(
                "`gust_seeds` must have {n} values, got {}",
                gust_seeds.len()
            )));
        }
        let rows = noise_rows(&noise, n)?;
        for (i, r) in self.resets.iter_mut().enumerate() {
            *r = Some(ResetParams {
                gust_seed: gust_seeds[i],
                noise: rows[i],
            });
        }
        self.run(py, &[], true)?;
        self.interrupted = false;
        outcome_arrays(py, &self.out)
    }

    /// Step every environment with its row of `actions` (N, action_dim), except those in
    /// `reset_index`, which are reset with the matching `gust_seeds` and `noise` rows
    /// instead (next-step autoreset). Returns the arrays of `reset`. A long step watches
    /// for Ctrl-C (KeyboardInterrupt; the batch then needs a `reset`); `watch_signals =
    /// False` turns that off, to measure its cost.
    #[pyo3(signature = (actions, reset_index, gust_seeds, noise, watch_signals = true))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        reset_index: Vec<usize>,
        gust_seeds: Vec<u64>,
        noise: PyArrayLike2<'py, f64, AllowTypeChange>,
        watch_signals: bool,
    ) -> PyResult<BatchResult<'py>> {
        if self.interrupted {
            return Err(crate::errors::StateError::new_err(
                "the vector environment needs a reset: its last step was interrupted part way",
            ));
        }
        let n = self.batch.len();
        let dim = self.batch.action_dim();
        let k = reset_index.len();
        if gust_seeds.len() != k {
            return Err(ParameterError::new_err(format!(
                "`gust_seeds` must have {k} values, got {}",
                gust_seeds.len()
            )));
        }
        let rows = noise_rows(&noise, k)?;
        for (j, &i) in reset_index.iter().enumerate() {
            if i >= n {
                return Err(ParameterError::new_err(format!(
                    "`reset_index` entry {i} out of range for {n} environments"
                )));
            }
            self.resets[i] = Some(ResetParams {
                gust_seed: gust_seeds[j],
                noise: rows[j],
            });
        }
        let acts: Vec<f64> = if let Ok(a) = actions.cast::<PyArray2<f32>>() {
            check_shape(a.shape(), n, dim)?;
            let r = a.readonly();
            match r.as_slice() {
                Ok(s) => s.iter().map(|&v| f64::from(v)).collect(),
                Err(_) => r.as_array().iter().map(|&v| f64::from(v)).collect(),
            }
        } else {
            let a: PyArrayLike2<'py, f64, AllowTypeChange> = actions.extract().map_err(|_| {
                ParameterError::new_err(format!("`actions` must be an array of shape ({n}, {dim})"))
            })?;
            let v = a.as_array();
            check_shape(v.shape(), n, dim)?;
            v.iter().copied().collect()
        };
        if let Some(p) = acts.iter().position(|v| v.is_nan()) {
            self.resets.iter_mut().for_each(|r| *r = None);
            return Err(ParameterError::new_err(format!(
                "`actions`[{}, {}] is NaN",
                p / dim,
                p % dim
            )));
        }
        self.run(py, &acts, watch_signals)?;
        outcome_arrays(py, &self.out)
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }

    /// Current 13-value states, shape (N, 13).
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<f64> = self
            .batch
            .states()
            .flat_map(|x| x.iter().copied())
            .collect();
        PyArray1::from_vec(py, v).reshape([self.batch.len(), 13])
    }
}

fn check_shape(shape: &[usize], n: usize, dim: usize) -> PyResult<()> {
    if shape != [n, dim] {
        return Err(ParameterError::new_err(format!(
            "`actions` must have shape ({n}, {dim}), got {shape:?}"
        )));
    }
    Ok(())
}

impl PySurveyEnvBatch {
    /// Step (or reset) every environment. Batches of 64 or more release the interpreter;
    /// with `watch_signals`, those of at least [`crate::detach::SHORT_STEPS`] closed-loop
    /// steps also watch for Ctrl-C ([`crate::detach::detach`]), looking at the stop flag
    /// every [`STOP_EVERY_STEPS`] closed-loop steps. Environments never interact, so stepping
    /// them in blocks is bit-identical to one [`EnvBatch::step`] over all, and a failed reset is
    /// still the first error in index order.
    fn run(&mut self, py: Python<'_>, acts: &[f64], watch_signals: bool) -> PyResult<()> {
        let n = self.batch.len();
        let dim = self.batch.action_dim();
        let decimation = self.batch.config().map_or(1, |c| c.decimation.max(1));
        let zeros;
        let acts = if acts.is_empty() {
            zeros = vec![0.0; n * dim];
            &zeros[..]
        } else {
            acts
        };
        let steps = (n * decimation) as f64;
        let (batch, resets, out) = (&mut self.batch, &self.resets, &mut self.out);
        let stopped = std::sync::atomic::AtomicBool::new(false);
        // Blocks start at multiples of `CHUNK`, as `EnvBatch::step` asks.
        let block = (STOP_EVERY_STEPS / decimation)
            .max(64)
            .next_multiple_of(CHUNK);
        let r = if n < 64 {
            batch
                .step(0, acts, resets, out)
                .map_err(|e| BindError(e).into())
        } else if !watch_signals {
            py.detach(|| batch.step(0, acts, resets, out))
                .map_err(|e| BindError(e).into())
        } else {
            crate::detach::detach(py, steps, |stop| {
                let mut first = Ok(());
                for (k, (os, rs)) in out.chunks_mut(block).zip(resets.chunks(block)).enumerate() {
                    if stop.requested() {
                        stopped.store(true, std::sync::atomic::Ordering::Relaxed);
                        return Err(wingslevel::Error::Interrupted);
                    }
                    let i0 = k * block;
                    let acts = &acts[i0 * dim..(i0 + os.len()) * dim];
                    let r = batch.step(i0, acts, rs, os);
                    if first.is_ok() {
                        first = r;
                    }
                }
                first
            })
        };
        self.resets.iter_mut().for_each(|r| *r = None);
        self.interrupted = stopped.into_inner();
        r
    }
}
