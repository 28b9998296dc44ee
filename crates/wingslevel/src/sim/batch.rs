//! Many simulators at once: lock-step groups of [`LANES`] (`fly_group`) spread over the
//! rayon pool ([`run_batch`]).

use super::group::fly_group;
use super::history::History;
use super::run_loop::{RunEnd, RunLoop};
use super::simulator::Simulator;
use crate::error::Result;
use crate::lane::LANES;
use crate::stop::{NEVER, StopFlag};
use rayon::prelude::*;

/// Fly `sims` on the rayon pool in groups of [`LANES`] in lock step ([`fly_group`]), the run
/// of each simulator set up by `run` from it and its entry of `each` (one `Vec` per
/// group, one entry per simulator of the group). Each result is bit-identical to that
/// simulator's own run, whatever the number of threads; results keep the order of `sims`.
pub(super) fn fly_batch<'a, X: Send>(
    sims: &mut [&mut Simulator],
    each: Vec<Vec<X>>,
    run: impl Fn(&Simulator, X) -> Result<RunLoop<'a>> + Sync,
) -> Vec<Result<(History, RunEnd)>> {
    assert_eq!(
        each.len(),
        sims.len().div_ceil(LANES),
        "one entry per group"
    );
    let groups: Vec<Vec<Result<(History, RunEnd)>>> = sims
        .par_chunks_mut(LANES)
        .zip(each.into_par_iter())
        .map(|(g, xs)| {
            let runs = g.iter().zip(xs).map(|(s, x)| run(s, x)).collect();
            fly_group(g, runs, &[])
        })
        .collect();
    groups.into_iter().flatten().collect()
}

/// Run every simulator in `sims` with [`Simulator::run`]`(duration, stop_at_plan_end,
/// record_every)` in parallel on the current rayon pool (use `pool.install` to choose one).
///
/// Simulators are taken in groups of [`LANES`] flown in lock step by the one closed-loop
/// step ([`super::group::step_group`]). No data are shared across simulators
/// and there are no reductions, so result `i` is bit-identical to calling
/// `sims[i].run(..)` alone, whatever the number of threads. Results keep the order of
/// `sims`.
pub fn run_batch(
    sims: &mut [Simulator],
    duration: f64,
    stop_at_plan_end: bool,
    record_every: usize,
) -> Vec<Result<(History, RunEnd)>> {
    let mut refs: Vec<&mut Simulator> = sims.iter_mut().collect();
    run_batch_refs(&mut refs, duration, stop_at_plan_end, record_every)
}

/// [`run_batch`] over simulators held by reference (as the Python binding has them).
pub fn run_batch_refs(
    sims: &mut [&mut Simulator],
    duration: f64,
    stop_at_plan_end: bool,
    record_every: usize,
) -> Vec<Result<(History, RunEnd)>> {
    run_batch_stoppable(sims, duration, stop_at_plan_end, record_every, &NEVER)
}

/// [`run_batch_refs`] whose runs end with [`Error::Interrupted`](crate::error::Error::Interrupted) soon after `stop` is set.
pub fn run_batch_stoppable(
    sims: &mut [&mut Simulator],
    duration: f64,
    stop_at_plan_end: bool,
    record_every: usize,
    stop: &StopFlag,
) -> Vec<Result<(History, RunEnd)>> {
    let each = sims.chunks(LANES).map(|g| vec![(); g.len()]).collect();
    fly_batch(sims, each, |s, ()| {
        RunLoop::new(s, duration, stop_at_plan_end, record_every, stop)
    })
}
