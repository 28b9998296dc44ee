//! The bookkeeping of a run ([`RunLoop`]): steps left, recording, plan end, envelope and
//! stop requests, shared by [`Simulator::run`], [`Simulator::run_steps`] and the lock-step
//! groups of [`super::run_batch`] so all follow the same rules.

use super::history::{EST_SAMPLE_BYTES, History, SAMPLE_BYTES};
use super::prefault::Prefault;
use super::record::StepRecord;
use super::simulator::Simulator;
use super::stacked::HistoryRows;
use crate::error::{Error, Result};
use crate::state;
use crate::stop::{CHECK_EVERY, StopFlag};

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunEnd {
    /// The requested duration elapsed.
    Duration,
    /// The plan was flown to its end.
    PlanFinished,
}

/// Largest history a run may have to record when nothing else (the end of the plan) is
/// sure to end it first: 64 GiB. Above, the run is refused before it starts; below, the
/// history grows with the samples kept, and a growth the memory cannot hold ends the run
/// with an error instead of aborting the process.
pub const MAX_HISTORY_BYTES: usize = 1 << 36;

/// Largest history reserved when a run starts, 64 MiB (about 220,000 samples, 37 minutes
/// at 100 Hz): a run that needs no more gets its whole history at once, with no growth
/// and no copy; a longer one starts there and grows with the samples actually kept. A
/// reservation is address space: its pages take memory only once samples are written,
/// so a plan that ends after 95 s costs 95 s of history, whatever the duration asked.
/// (A run that no plan end can stop early records its whole reservation: there a helper
/// maps the pages in ahead of the recording, [`Prefault`]; a grown history is not.)
const INITIAL_HISTORY_BYTES: usize = 1 << 26;

/// Bytes one sample of `sim`'s history takes (the estimated columns included when it flies
/// on sensors).
fn sample_bytes(sim: &Simulator) -> usize {
    match sim.sensing {
        Some(_) => SAMPLE_BYTES + EST_SAMPLE_BYTES,
        None => SAMPLE_BYTES,
    }
}

/// Whether no plan end can stop a run of `sim` early.
fn unbounded(sim: &Simulator, stop_at_plan_end: bool) -> bool {
    !(stop_at_plan_end && sim.manager.can_finish())
}

/// The steps of a run of `sim` over `duration` recorded every `record_every`-th step, or
/// the error naming the argument out of range.
fn steps_of(sim: &Simulator, duration: f64, record_every: usize) -> Result<usize> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Error::argument("duration", duration, "a duration > 0 s"));
    }
    if record_every == 0 {
        return Err(Error::argument("record_every", 0, "an integer >= 1"));
    }
    // `as` saturates: a duration beyond usize::MAX steps is usize::MAX steps.
    Ok((duration / sim.dynamics.dt()).round() as usize)
}

/// The samples a run of `sim` ([`RunLoop::new`]'s arguments) records if it flies to its
/// end, when that is sure before it starts: its plan cannot end it early (it is not to
/// stop at the plan's end, or the plan can never end), so it records every
/// `record_every`-th of its steps and nothing else. `None` otherwise, and for arguments
/// [`RunLoop::new`] refuses.
pub(super) fn planned_samples(
    sim: &Simulator,
    duration: f64,
    stop_at_plan_end: bool,
    record_every: usize,
) -> Option<usize> {
    let ends_early = stop_at_plan_end && (sim.manager.can_finish() || sim.manager.finished());
    let n = steps_of(sim, duration, record_every).ok()?;
    (!ends_early).then_some(n / record_every)
}

/// The bookkeeping of [`Simulator::run`] (steps left, recording, plan end, envelope,
/// stop requests), shared with the lock-step runs of [`run_batch`] so both follow the
/// same rules.
pub(super) struct RunLoop<'a> {
    n: usize,
    k: usize,
    record_every: usize,
    stop_at_plan_end: bool,
    /// Where the samples go.
    recording: Recording<'a>,
    /// Maps the reserved history in ahead of the recording (only a long run's history of
    /// its own).
    prefault: Prefault,
    end: RunEnd,
    stop: &'a StopFlag,
}

/// Where a run's samples go.
enum Recording<'a> {
    /// A history of its own, reserved when the run starts and grown if it must be.
    Own(History),
    /// Its block of rows in a batch's stacked history ([`super::stacked`]).
    Rows(HistoryRows<'a>),
}

impl<'a> RunLoop<'a> {
    pub(super) fn new(
        sim: &Simulator,
        duration: f64,
        stop_at_plan_end: bool,
        record_every: usize,
        stop: &'a StopFlag,
    ) -> Result<Self> {
        let n = steps_of(sim, duration, record_every)?;
        let steps = (duration / sim.dynamics.dt()).round();
        let samples = (n / record_every).saturating_add(2);
        let per_sample = sample_bytes(sim);
        if unbounded(sim, stop_at_plan_end)
            && samples.saturating_mul(per_sample) > MAX_HISTORY_BYTES
        {
            return Err(Error::memory(
                "duration",
                duration,
                &format!(
                    "a run whose history fits in {} GiB: {steps:.3e} steps of dt = {} s \
                     recorded every {record_every} need {:.3e} GiB, and the plan does not \
                     end it sooner; shorten `duration` or raise `record_every`",
                    MAX_HISTORY_BYTES >> 30,
                    sim.dynamics.dt(),
                    samples as f64 * per_sample as f64 / (1u64 << 30) as f64,
                ),
            ));
        }
        Ok(RunLoop::with_history(
            sim,
            n,
            record_every,
            stop_at_plan_end,
            samples,
            stop,
        ))
    }

    /// The bookkeeping of `steps` steps of `sim` ([`Simulator::run_steps`]).
    /// The history grows with the samples kept, as in [`RunLoop::new`].
    pub(super) fn with_steps(
        sim: &Simulator,
        steps: usize,
        stop_at_plan_end: bool,
        record_every: usize,
        stop: &'a StopFlag,
    ) -> Result<Self> {
        if record_every == 0 {
            return Err(Error::argument("record_every", 0, "an integer >= 1"));
        }
        Ok(RunLoop::with_history(
            sim,
            steps,
            record_every,
            stop_at_plan_end,
            (steps / record_every).saturating_add(2),
            stop,
        ))
    }

    /// A run of `n` steps of `sim` that may keep `samples`: its history reserved (at most
    /// [`INITIAL_HISTORY_BYTES`], the estimated columns included on sensors), and mapped in
    /// ahead ([`Prefault`]) only if the run will record all of it (no plan end can stop it
    /// early), so that a plan that ends early still takes only the memory of its samples.
    fn with_history(
        sim: &Simulator,
        n: usize,
        record_every: usize,
        stop_at_plan_end: bool,
        samples: usize,
        stop: &'a StopFlag,
    ) -> Self {
        let room = samples.min(INITIAL_HISTORY_BYTES / sample_bytes(sim));
        let h = match sim.sensing {
            Some(_) => History::with_estimates(room),
            None => History::with_capacity(room),
        };
        let fills = unbounded(sim, stop_at_plan_end);
        RunLoop {
            n,
            k: 0,
            record_every,
            stop_at_plan_end,
            prefault: if fills {
                Prefault::start(&h)
            } else {
                Prefault::default()
            },
            recording: Recording::Own(h),
            end: RunEnd::Duration,
            stop,
        }
    }

    /// [`RunLoop::new`] recording into `rows` (of a batch's stacked history) instead of a
    /// history of its own: `rows` must hold the [`planned_samples`] of the run.
    pub(super) fn into_rows(
        sim: &Simulator,
        duration: f64,
        stop_at_plan_end: bool,
        record_every: usize,
        stop: &'a StopFlag,
        rows: HistoryRows<'a>,
    ) -> Result<Self> {
        Ok(RunLoop {
            n: steps_of(sim, duration, record_every)?,
            k: 0,
            record_every,
            stop_at_plan_end,
            recording: Recording::Rows(rows),
            prefault: Prefault::default(),
            end: RunEnd::Duration,
            stop,
        })
    }

    /// Record `rec`, growing the history if full; an error naming `record_every` if the
    /// memory for it cannot be had.
    pub(super) fn record(&mut self, rec: &StepRecord) -> Result<()> {
        let h = match &mut self.recording {
            Recording::Rows(rows) => {
                rows.push(rec);
                return Ok(());
            }
            Recording::Own(h) => h,
        };
        if h.t.len() == h.t.capacity() && !grow(&mut self.prefault, h) {
            return Err(Error::memory(
                "record_every",
                self.record_every,
                &format!(
                    "a recording that fits in memory: {} samples are kept and no more fit; \
                     raise `record_every` or shorten `duration`",
                    h.len()
                ),
            ));
        }
        h.push(rec);
        Ok(())
    }

    /// Whether every step has been made.
    pub(super) fn done(&self) -> bool {
        self.k >= self.n
    }

    /// Account for the outcome of the next step of `sim` (its record in `sim.last`):
    /// `Ok(true)` if the run ends here (plan finished), an error if the step failed or
    /// left the envelope.
    pub(super) fn after(&mut self, sim: &Simulator, ended: Result<()>) -> Result<bool> {
        ended?;
        let rec = sim.last.as_ref().expect("a step was made");
        self.k += 1;
        let k = self.k;
        if k % CHECK_EVERY == 0 {
            self.stop.check()?;
        }
        if k % self.record_every == 0 {
            self.record(rec)?;
        }
        if self.stop_at_plan_end && sim.manager.finished() {
            if k % self.record_every != 0 {
                self.record(rec)?;
            }
            self.end = RunEnd::PlanFinished;
            return Ok(true);
        }
        let alt = -sim.x[state::PD];
        if alt < -1000.0 || rec.va > 200.0 {
            return Err(Error::Diverged {
                time_s: sim.t,
                reason: format!(
                    "left the envelope (altitude {alt:.0} m, airspeed {:.0} m/s)",
                    rec.va
                ),
            });
        }
        Ok(false)
    }

    /// The run's history (empty when it recorded into a batch's stacked history) and how
    /// it ended.
    pub(super) fn finish(mut self) -> (History, RunEnd) {
        self.prefault.stop();
        let h = match self.recording {
            Recording::Own(h) => h,
            Recording::Rows(_) => History::default(),
        };
        (h, self.end)
    }
}

/// Grow the history `h` ([`History::try_grow`]) once `prefault`, the helper mapping it in,
/// has stopped (growing reallocates).
#[cold]
fn grow(prefault: &mut Prefault, h: &mut History) -> bool {
    prefault.stop();
    h.try_grow()
}
