//! Many simulators at once for Python (`run_batch`, `run_batch_stacked`), the interpreter
//! released.

use super::simulator::{PySimulator, end_name, history_to_dict};
use crate::errors::BindError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use wingslevel::Error;
use wingslevel::sim::{History, RunEnd, Simulator, StackedRun, planned_rows, run_batch_stoppable};
use wingslevel::stop::StopFlag;

/// Mean samples per flight up to which [`run_batch_stacked`] stacks the histories (copied
/// once into shared columns); longer histories are handed over flight by flight, where the
/// per-array cost is small beside the data and the copy would double the memory.
const STACK_MAX_MEAN_SAMPLES: usize = 1024;

/// The histories of a batch as one dict of columns over all samples, flight after flight
/// (`state` shape (total, 13), ...), plus `offsets` (flight `i` is rows
/// `offsets[i]..offsets[i + 1]`), `per_flight` (the common number of samples, or `None`
/// if they differ or there are no flights), `ends` and `command_names` (and the estimated
/// columns `est_*` when every flight has sensors): about 20 Python objects in all instead
/// of 16 to 23 per flight.
fn stack_histories<'py>(
    py: Python<'py>,
    flights: Vec<(History, RunEnd)>,
) -> PyResult<Bound<'py, PyDict>> {
    let total: usize = flights.iter().map(|(h, _)| h.len()).sum();
    let mut all = if flights.iter().any(|(h, _)| !h.est.chi.is_empty()) {
        History::with_estimates(total)
    } else {
        History::with_capacity(total)
    };
    let mut offsets = Vec::with_capacity(flights.len() + 1);
    let mut ends = Vec::with_capacity(flights.len());
    offsets.push(0usize);
    for (h, e) in flights {
        all.append(h);
        offsets.push(all.len());
        ends.push(end_name(e));
    }
    stacked_dict(py, all, offsets, ends)
}

/// The dict of [`stack_histories`] from the stacked history `all`, the `offsets` of its
/// flights' rows and how each ended (`ends`).
fn stacked_dict<'py>(
    py: Python<'py>,
    all: History,
    offsets: Vec<usize>,
    ends: Vec<&'static str>,
) -> PyResult<Bound<'py, PyDict>> {
    let per = offsets[1..]
        .iter()
        .zip(&offsets)
        .map(|(b, a)| b - a)
        .try_fold(None, |p: Option<usize>, n| match p {
            Some(q) if q != n => Err(()),
            _ => Ok(Some(n)),
        })
        .ok()
        .flatten();
    let d = history_to_dict(py, all, RunEnd::Duration)?;
    d.del_item("end")?;
    d.set_item("per_flight", per)?;
    d.set_item("offsets", offsets)?;
    d.set_item("ends", ends)?;
    Ok(d)
}

/// What a batch flown for [`run_batch_stacked`] gives.
enum Flown {
    /// Recorded straight into one stacked history (every flight's samples known ahead;
    /// boxed: a history is 20 columns).
    Stacked(Box<StackedRun>),
    /// One history per flight, or the flight's error.
    Each(Vec<wingslevel::Result<(History, RunEnd)>>),
}

/// [`run_batch`] with the results stacked (see [`stack_histories`]; with the estimated
/// columns when the flights have sensors) when the histories are short (mean at most
/// [`STACK_MAX_MEAN_SAMPLES`] samples) and either all flights or none have sensors, else
/// the list of per-flight dicts of [`run_batch`]; `wingslevel.run_batch` slices the
/// stacked columns per flight. When no plan end can stop a flight early, every flight's
/// samples are known ahead and the flights record straight into the stacked columns
/// (`wingslevel::sim::run_batch_stacked`: no history per flight, no copy); otherwise each
/// records its own history and they are copied into the stack.
/// The stacked dict also holds, per flight, the `autopilot_names`, `plan_labels` and
/// `aircraft_names` of the simulators, and their survey `events` from this run (one list,
/// flight `i`'s at `event_offsets[i]..event_offsets[i + 1]`).
#[pyfunction]
#[pyo3(signature = (simulators, duration, until_plan_end = true, record_every = 1))]
pub fn run_batch_stacked<'py>(
    py: Python<'py>,
    simulators: Vec<Bound<'py, PySimulator>>,
    duration: f64,
    until_plan_end: bool,
    record_every: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let t0s = start_times(&simulators);
    let flown = fly(py, &simulators, duration, |sims, stop| {
        // Straight into the stacked columns when every flight's samples are known ahead
        // and few enough to be stacked.
        let direct = planned_rows(sims, duration, until_plan_end, record_every)
            .is_some_and(|rows| rows.iter().sum::<usize>() <= STACK_MAX_MEAN_SAMPLES * rows.len());
        if direct
            && let Some(run) = wingslevel::sim::run_batch_stacked(
                sims,
                duration,
                until_plan_end,
                record_every,
                stop,
            )
        {
            return Ok(Flown::Stacked(Box::new(run?)));
        }
        Ok(Flown::Each(run_batch_stoppable(
            sims,
            duration,
            until_plan_end,
            record_every,
            stop,
        )))
    })?;
    let d = match flown {
        Flown::Stacked(run) => {
            let ends = vec![end_name(RunEnd::Duration); simulators.len()];
            let StackedRun { history, offsets } = *run;
            stacked_dict(py, history, offsets, ends)?
        }
        Flown::Each(results) => {
            let flights = first_error(results)?;
            let total: usize = flights.iter().map(|(h, _)| h.len()).sum();
            // The estimated columns stack only when every flight has them (or none does).
            let with_est = flights.iter().any(|(h, _)| !h.est.chi.is_empty());
            let aligned = !with_est || flights.iter().all(|(h, _)| h.est.chi.len() == h.len());
            if total > STACK_MAX_MEAN_SAMPLES * flights.len() || !aligned {
                let dicts = flight_dicts(py, &simulators, &t0s, flights)?;
                return Ok(PyList::new(py, dicts)?.into_any());
            }
            stack_histories(py, flights)?
        }
    };
    let sims: Vec<PyRef<'py, PySimulator>> = simulators.iter().map(|s| s.borrow()).collect();
    d.set_item("autopilot_names", names(py, &sims, |s| &s.autopilot_name)?)?;
    d.set_item("plan_labels", names(py, &sims, |s| &s.plan_label)?)?;
    d.set_item("aircraft_names", names(py, &sims, |s| &s.aircraft_name)?)?;
    // The events of all flights in one list, flight `i`'s at
    // `event_offsets[i]..event_offsets[i + 1]` (most flights have none: one list per
    // flight would be thousands of objects for the collector to track).
    let mut events = Vec::new();
    let mut event_offsets = Vec::with_capacity(sims.len() + 1);
    event_offsets.push(0usize);
    for (s, &t0) in sims.iter().zip(&t0s) {
        events.extend(s.events_since(py, t0)?);
        event_offsets.push(events.len());
    }
    d.set_item("events", events)?;
    d.set_item("event_offsets", event_offsets)?;
    Ok(d.into_any())
}

/// The simulators' times before a run (their events from then on belong to the run).
fn start_times(simulators: &[Bound<'_, PySimulator>]) -> Vec<f64> {
    simulators.iter().map(|s| s.borrow().inner.time()).collect()
}

/// One history dict per flight, each with the survey `events` of its run (those at or
/// after its start time in `t0s`).
fn flight_dicts<'py>(
    py: Python<'py>,
    simulators: &[Bound<'py, PySimulator>],
    t0s: &[f64],
    flights: Vec<(History, RunEnd)>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    flights
        .into_iter()
        .zip(simulators.iter().zip(t0s))
        .map(|((h, e), (s, &t0))| {
            let d = history_to_dict(py, h, e)?;
            d.set_item("events", s.borrow().events_since(py, t0)?)?;
            Ok(d)
        })
        .collect()
}

/// One name of each simulator as a list of Python strings, a run of equal names sharing
/// one string object (a batch is mostly copies of one set-up).
fn names<'py>(
    py: Python<'py>,
    sims: &[PyRef<'py, PySimulator>],
    name: impl Fn(&PySimulator) -> &String,
) -> PyResult<Bound<'py, PyList>> {
    let mut last: Option<(&str, Bound<'py, PyString>)> = None;
    let mut out = Vec::with_capacity(sims.len());
    for s in sims {
        let n = name(s).as_str();
        let obj = match &last {
            Some((l, o)) if *l == n => o.clone(),
            _ => PyString::new(py, n),
        };
        last = Some((n, obj.clone()));
        out.push(obj);
    }
    PyList::new(py, out)
}

/// Run `work` on the simulators of `simulators` (each borrowed mutably: a simulator in use
/// elsewhere, or listed twice, is refused) with the interpreter released
/// ([`crate::detach::detach`], which stops it on Ctrl-C), for a run of `duration`.
fn fly<'py, T: Send>(
    py: Python<'py>,
    simulators: &[Bound<'py, PySimulator>],
    duration: f64,
    work: impl FnOnce(&mut [&mut Simulator], &StopFlag) -> wingslevel::Result<T> + Send,
) -> PyResult<T> {
    let mut guards: Vec<PyRefMut<'py, PySimulator>> = Vec::with_capacity(simulators.len());
    for (i, s) in simulators.iter().enumerate() {
        guards.push(s.try_borrow_mut().map_err(|_| {
            pyo3::exceptions::PyRuntimeError::new_err(format!(
                "`simulators`[{i}] is in use: it appears twice in the list, or another \
                 thread is running it (a Simulator flies one run at a time; give each \
                 thread its own)"
            ))
        })?);
    }
    let mut sims: Vec<&mut Simulator> = guards.iter_mut().map(|g| &mut g.inner).collect();
    let steps: f64 = sims.iter().map(|s| duration / s.dynamics().dt()).sum();
    crate::detach::detach(py, steps, |stop| work(&mut sims, stop))
}

/// The flights of a batch, or the first failure (in input order) as the error.
fn first_error(
    results: Vec<wingslevel::Result<(History, RunEnd)>>,
) -> PyResult<Vec<(History, RunEnd)>> {
    results
        .into_iter()
        .map(|r| r.map_err(|e: Error| PyErr::from(BindError(e))))
        .collect()
}

/// Fly `simulators` with [`run_batch_stoppable`], the interpreter released; the first
/// failure (in input order) becomes the error.
fn run_batch_histories<'py>(
    py: Python<'py>,
    simulators: &[Bound<'py, PySimulator>],
    duration: f64,
    until_plan_end: bool,
    record_every: usize,
) -> PyResult<Vec<(History, RunEnd)>> {
    let results = fly(py, simulators, duration, |sims, stop| {
        Ok(run_batch_stoppable(
            sims,
            duration,
            until_plan_end,
            record_every,
            stop,
        ))
    })?;
    first_error(results)
}

/// Run many simulators in parallel (rayon, interpreter released); results in input order,
/// bit-identical to running them one by one. Each flight's dict also holds its survey
/// `events` from this run.
#[pyfunction]
#[pyo3(signature = (simulators, duration, until_plan_end = true, record_every = 1))]
pub fn run_batch<'py>(
    py: Python<'py>,
    simulators: Vec<Bound<'py, PySimulator>>,
    duration: f64,
    until_plan_end: bool,
    record_every: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let t0s = start_times(&simulators);
    let flights = run_batch_histories(py, &simulators, duration, until_plan_end, record_every)?;
    flight_dicts(py, &simulators, &t0s, flights)
}
