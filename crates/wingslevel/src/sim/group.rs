//! The one closed-loop step, over a group of up to [`LANES`] simulators ([`step_group`]),
//! and the run of such a group (`fly_group`).
//!
//! Every closed-loop step in the crate is made here: [`Simulator::step_with`] and
//! [`Simulator::run`] are groups of one, [`super::run_batch`] flies groups of [`LANES`],
//! and the environments ([`crate::env`]) step their groups through it too. For each
//! simulator the step is: guidance (path manager, follower with its cache), sensors and
//! estimator, autopilot, input override, servos and wind (`Simulator::begin_step`); the
//! RK4; then errors, estimate and record (`Simulator::end_step`). When two or more
//! simulators of the group fly the same aircraft with the same step, the Dryden gusts
//! (`WindModel::sample_lanes_gathered`, in the usual case of short normalised steps), the
//! followers' course commands and the autopilots' law (`control`, the law's settings and
//! states held in lanes across the steps, [`HeldLanes`]) and the RK4s (with the rotation,
//! kinematics and air data of the new states) are made in lanes
//! (`Dynamics::step4_from`, bit-identical lane by lane to [`Dynamics::step_from`]), and so
//! is the covariance work of their error-state filters (their covariances held in lanes
//! too), else
//! one by one; the path manager's switching, the sensors, the filters' nominal states and
//! the survey supervisor stay per simulator. Which path runs never changes a bit of the
//! result.

use super::control::control_lanes;
pub use super::held::HeldLanes;
use super::history::History;
use super::run_loop::{RunEnd, RunLoop};
use super::simulator::Simulator;
use super::step::{ControlInputs, PendingEnd, StepEnd, StepStart};
use crate::dynamics::{Air4, AirData, Dynamics, air4_on};
use crate::error::Result;
use crate::guidance::PathCommand;
use crate::lane::{F4, LANES, V3, isa};
use crate::state::{Inputs, State};
use crate::wind::WindModel;
use nalgebra::{Matrix3, Vector3};

/// What replaces the autopilot's inputs of one simulator in a step (`None`: its own).
pub type InputOverride<'a> = Option<&'a dyn Fn(&Inputs) -> Inputs>;

/// Whether the simulators fly the same aircraft with the same step, so that their
/// dynamics can share lanes in [`step_group`].
pub fn same_aircraft(sims: &[&mut Simulator]) -> bool {
    match sims.first() {
        Some(s0) => sims.iter().all(|s| s.dynamics.same_model(&s0.dynamics)),
        None => true,
    }
}

/// One closed-loop step of each simulator `sims[i]` (at most [`LANES`] simulators), `i` in
/// `active` (no repeats), `overrides[j]` (if `overrides` is not empty) replacing the inputs
/// of `sims[active[j]]`. `share_lanes` says that the active simulators fly the same
/// aircraft with the same step ([`same_aircraft`]). Result `j` is that of
/// `sims[active[j]]` (its record then in [`Simulator::last`]), bit-identical to the
/// simulator's step alone. The followers and autopilots of a group of two or more that
/// share lanes run in lanes, their law settings and states held in `held` across steps
/// with the same `sims` and `active`, and so do the covariances of their error-state
/// filters ([`HeldLanes`]: release it into `sims` before their autopilots or filters are
/// read or changed, and at the end).
///
/// # Panics
/// If more than [`LANES`] simulators are given, or `overrides` is neither empty nor one
/// per active simulator.
pub fn step_group(
    sims: &mut [&mut Simulator],
    active: &[usize],
    overrides: &[InputOverride<'_>],
    share_lanes: bool,
    held: &mut HeldLanes,
) -> [Result<()>; LANES] {
    let n = active.len();
    assert!(
        sims.len() <= LANES && n <= sims.len(),
        "at most {LANES} simulators in a group"
    );
    assert!(overrides.is_empty() || overrides.len() == n);
    let mut results: [Result<()>; LANES] = std::array::from_fn(|_| Ok(()));
    let over = |j: usize| overrides.get(j).copied().flatten();
    if n < 2 || !share_lanes {
        held.release(sims);
        for (j, &i) in active.iter().enumerate() {
            let s = &mut *sims[i];
            let mut start = None;
            let b = s.begin_step(&mut start, over(j));
            let next = s
                .dynamics
                .step_from(&s.x, &b.r_bi, &b.air, &b.inputs, &b.wind);
            results[j] = s.end_step(b, next);
        }
        return results;
    }
    // The winds first: the gusts of the group in lanes when all of them can be.
    let mut r_bi = [Matrix3::zeros(); LANES];
    let mut va = [0.0; LANES];
    for (j, &i) in active.iter().enumerate() {
        r_bi[j] = sims[i].start_rotation();
        if sims[i].wind.gusts.is_some() {
            va[j] = sims[i].steady_airspeed(&r_bi[j]);
        }
    }
    // Lanes beyond the active ones repeat the first (their results are dropped).
    let src = |l: usize| if l < n { l } else { 0 };
    let r: [[F4; 3]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|k| F4(std::array::from_fn(|l| r_bi[src(l)][(i, k)])))
    });
    let dt = sims[active[0]].dynamics.dt();
    let winds = {
        // Each simulator's lane (`LANES`: not active), for disjoint borrows of the models.
        let mut lane_of = [LANES; LANES];
        for (j, &i) in active.iter().enumerate() {
            lane_of[i] = j;
        }
        let mut models: [Option<&mut WindModel>; LANES] = Default::default();
        for (s, &j) in sims.iter_mut().zip(&lane_of) {
            if j < LANES {
                models[j] = Some(&mut s.wind);
            }
        }
        WindModel::sample_lanes_gathered(isa::active(), &mut models[..n], &r, &va[..n], dt)
    };
    let mut wind = [Vector3::zeros(); LANES];
    for (j, &i) in active.iter().enumerate() {
        let s = &mut *sims[i];
        wind[j] = match &winds {
            Some(w) => Vector3::new(w[0].0[j], w[1].0[j], w[2].0[j]),
            None if s.wind.gusts.is_some() => s.wind.sample(&r_bi[j], va[j], dt),
            None => s.wind.steady_ned,
        };
    }
    let x: [F4; 13] =
        std::array::from_fn(|c| F4(std::array::from_fn(|l| sims[active[src(l)]].x[c])));
    let w: V3 = match winds {
        Some(w) => w,
        None => std::array::from_fn(|c| F4(std::array::from_fn(|l| wind[src(l)][c]))),
    };
    // The start-of-step air data: in lanes when the gusts were (every step's wind is new),
    // else each step's own (without gusts, kept from the previous step's end).
    let air_lanes = winds.map(|_| air4_on(isa::active(), &x, &r, &w));
    // Guidance and sensing per simulator, the followers and autopilots in lanes, then
    // the overrides and servos per simulator.
    // (The law's inputs written straight into lanes: gathered from per-simulator copies,
    // they cost a copy and a gather each.)
    let mut inputs = ControlInputs::<F4>::default();
    let mut sensed = [None::<(PathCommand, AirData)>; LANES];
    for (j, &i) in active.iter().enumerate() {
        let air = air_lanes.as_ref().map(|a| a.lane(j));
        sensed[j] = Some(sims[i].sense(&mut inputs, j, &r_bi[j], &wind[j], air));
    }
    for l in n..LANES {
        let first = inputs.lane(0);
        inputs.set_lane(l, &first);
    }
    let outs = control_lanes(sims, active, &inputs, &mut held.laws);
    let mut starts = [None::<StepStart>; LANES];
    for (j, &i) in active.iter().enumerate() {
        let (cmd, air) = sensed[j].expect("sensed");
        sims[i].finish_start(&mut starts[j], cmd, air, r_bi[j], wind[j], outs[j], over(j));
    }
    let start = |l: usize| starts[src(l)].as_ref().expect("begun");
    let u: [F4; 4] =
        std::array::from_fn(|c| F4(std::array::from_fn(|l| start(l).inputs.to_array()[c])));
    // The air data each step formed (as `step_from` uses).
    let air = match air_lanes {
        Some(a) => a,
        None => {
            let lanes = |f: &dyn Fn(&StepStart) -> f64| F4(std::array::from_fn(|l| f(start(l))));
            Air4 {
                va: lanes(&|b| b.air.va),
                alpha: lanes(&|b| b.air.alpha),
                beta: lanes(&|b| b.air.beta),
                v_air: std::array::from_fn(|c| lanes(&|b| b.air.v_air[c])),
            }
        }
    };
    let dynamics: &Dynamics = &sims[active[0]].dynamics;
    let x4 = dynamics.step4_from(&x, &r, &air, &u, &w);
    // The end-of-step rotation, kinematics and air data, in lanes too; and whether each
    // new state is finite, checked over the lanes.
    let ends = StepEnd::of4_on(isa::active(), &x4, &w);
    let mut finite = [true; LANES];
    for c in &x4 {
        for (f, v) in finite.iter_mut().zip(c.0) {
            *f &= v.is_finite();
        }
    }
    if active.iter().all(|&i| sims[i].sensing.is_none()) {
        for (j, &i) in active.iter().enumerate() {
            let next = State::from_fn(|c, _| x4[c].0[j]);
            let b = starts[j].as_ref().expect("begun");
            results[j] = sims[i].end_step_with(b, next, finite[j], |_| ends[j]);
        }
        return results;
    }
    // With sensors: the error-state filters of the group in lanes, between the two parts
    // of each simulator's step end.
    let mut pending = [None::<PendingEnd>; LANES];
    for (j, &i) in active.iter().enumerate() {
        let next = State::from_fn(|c, _| x4[c].0[j]);
        let b = starts[j].as_ref().expect("begun");
        match sims[i].end_step_begin(b, next, finite[j], |_| ends[j]) {
            Ok(p) => pending[j] = Some(p),
            Err(e) => results[j] = Err(e),
        }
    }
    held.filters.step(sims, active, &mut pending);
    for (j, &i) in active.iter().enumerate() {
        if let Some(p) = pending[j].take() {
            sims[i].end_step_finish(starts[j].as_ref().expect("begun"), p);
        }
    }
    results
}

/// Fly the simulators `sims` (at most [`LANES`]) in lock step, `runs[i]` the bookkeeping
/// of `sims[i]`'s run (`Err`: it does not fly, the error is its result), `overrides[i]`
/// (if not empty) replacing its inputs at every step, until every run has ended. Each
/// result is bit-identical to that simulator flown alone.
pub(super) fn fly_group(
    sims: &mut [&mut Simulator],
    runs: Vec<Result<RunLoop<'_>>>,
    overrides: &[InputOverride<'_>],
) -> Vec<Result<(History, RunEnd)>> {
    let m = sims.len();
    assert!(m <= LANES && runs.len() == m);
    let share_lanes = same_aircraft(sims);
    let mut out: Vec<Option<Result<(History, RunEnd)>>> = (0..m).map(|_| None).collect();
    let mut flying: Vec<Option<RunLoop>> = Vec::with_capacity(m);
    for (i, r) in runs.into_iter().enumerate() {
        match r {
            Ok(r) => flying.push(Some(r)),
            Err(e) => {
                out[i] = Some(Err(e));
                flying.push(None);
            }
        }
    }
    let mut lane_overrides: [InputOverride<'_>; LANES] = [None; LANES];
    let mut held = HeldLanes::default();
    loop {
        for (r, o) in flying.iter_mut().zip(out.iter_mut()) {
            if r.as_ref().is_some_and(RunLoop::done) {
                *o = r.take().map(|r| Ok(r.finish()));
            }
        }
        let mut active = [0usize; LANES];
        let mut n_active = 0;
        for (i, r) in flying.iter().enumerate() {
            if r.is_some() {
                active[n_active] = i;
                lane_overrides[n_active] = overrides.get(i).copied().flatten();
                n_active += 1;
            }
        }
        if n_active == 0 {
            break;
        }
        let overrides_now = if overrides.is_empty() {
            &[][..]
        } else {
            &lane_overrides[..n_active]
        };
        let mut results = step_group(
            sims,
            &active[..n_active],
            overrides_now,
            share_lanes,
            &mut held,
        );
        // Taken one by one in place: moving the whole array into an iterator copies it.
        for (ended, &i) in results.iter_mut().zip(&active[..n_active]) {
            let ended = std::mem::replace(ended, Ok(()));
            let r = flying[i].as_mut().expect("active run");
            match r.after(sims[i], ended) {
                Ok(false) => {}
                Ok(true) => out[i] = flying[i].take().map(|r| Ok(r.finish())),
                Err(e) => {
                    out[i] = Some(Err(e));
                    flying[i] = None;
                }
            }
        }
    }
    held.release(sims);
    out.into_iter()
        .map(|o| o.expect("every run ends"))
        .collect()
}
