//! A batch whose flights record straight into one stacked [`History`]
//! ([`run_batch_stacked`]), each into its own block of rows (`HistoryRows`).
//!
//! When every flight of a batch is sure to fly its whole duration (no plan end can stop it
//! early), the number of samples each records is known before it starts: one per
//! `record_every` steps. The stacked history is then reserved once, cut into one block of
//! rows per flight, and each flight writes its samples into its block while it flies. A
//! caller that wants the flights stacked (the Python binding hands a batch to Python as
//! one set of columns) then needs no history per flight and no copy into the stack: at
//! 4,096 flights recorded every 10th step over 1 s, that was 82,000 allocations and a copy
//! of 11.7 MB into fresh memory on the calling thread after the flights.
//!
//! The reservation is not written until the flights write it, so its pages are mapped in
//! by the threads that fly (in parallel), not by the caller. The columns take their length
//! only once every flight has written every one of its rows.

use super::batch::fly_batch;
use super::history::{EST_SAMPLE_BYTES, History, SAMPLE_BYTES};
use super::record::StepRecord;
use super::run_loop::{MAX_HISTORY_BYTES, RunLoop, planned_samples};
use super::simulator::Simulator;
use crate::error::{Error, Result};
use crate::lane::LANES;
use crate::stop::StopFlag;
use std::mem::MaybeUninit;

/// The histories of a batch stacked in one [`History`]: flight `i` is rows
/// `offsets[i]..offsets[i + 1]` (every flight flew its whole duration:
/// [`super::RunEnd::Duration`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StackedRun {
    /// Every flight's samples, flight after flight (with the estimated columns when the
    /// flights fly on sensors).
    pub history: History,
    /// Where each flight's rows start, and the total last (one more entry than flights).
    pub offsets: Vec<usize>,
}

/// The samples each of `sims` records in a run of `duration` (the arguments of
/// [`super::run_batch`]), when they are all known before the run: no plan end can stop a
/// flight early, and either every flight or none flies on sensors (so that the stacked
/// history has the estimated columns for all rows or for none). `None` otherwise, and
/// for arguments a run refuses (the run reports those).
pub fn planned_rows(
    sims: &[&mut Simulator],
    duration: f64,
    stop_at_plan_end: bool,
    record_every: usize,
) -> Option<Vec<usize>> {
    let sensors = sims.first().is_some_and(|s| s.sensing.is_some());
    sims.iter()
        .map(|s| {
            (s.sensing.is_some() == sensors)
                .then(|| planned_samples(s, duration, stop_at_plan_end, record_every))
                .flatten()
        })
        .collect()
}

/// [`super::run_batch_stoppable`] with the histories recorded straight into one stacked
/// history ([`StackedRun`]; see the module), when [`planned_rows`] knows every flight's
/// samples ahead; `None` (nothing flown) when it does not. The flights are flown exactly
/// as by `run_batch_stoppable` (the same groups, the same bits); the error is the first
/// failure in the order of `sims`. A stacked history too large is refused before any
/// flight starts ([`Error::Memory`]): naming `duration` above [`MAX_HISTORY_BYTES`], and
/// `record_every` when the memory cannot be had.
pub fn run_batch_stacked(
    sims: &mut [&mut Simulator],
    duration: f64,
    stop_at_plan_end: bool,
    record_every: usize,
    stop: &StopFlag,
) -> Option<Result<StackedRun>> {
    let rows = planned_rows(sims, duration, stop_at_plan_end, record_every)?;
    let sensors = sims.first().is_some_and(|s| s.sensing.is_some());
    Some(fly_stacked(
        sims,
        &rows,
        sensors,
        duration,
        stop_at_plan_end,
        record_every,
        stop,
    ))
}

/// [`run_batch_stacked`] once the rows of each flight (`rows`) are known.
fn fly_stacked(
    sims: &mut [&mut Simulator],
    rows: &[usize],
    sensors: bool,
    duration: f64,
    stop_at_plan_end: bool,
    record_every: usize,
    stop: &StopFlag,
) -> Result<StackedRun> {
    let mut offsets = Vec::with_capacity(rows.len() + 1);
    offsets.push(0usize);
    for r in rows {
        // Saturating: a total beyond `usize` is refused below as too large.
        let last: usize = *offsets.last().expect("one offset");
        offsets.push(last.saturating_add(*r));
    }
    let total = *offsets.last().expect("one offset");
    let per_sample = SAMPLE_BYTES + if sensors { EST_SAMPLE_BYTES } else { 0 };
    if total.saturating_mul(per_sample) > MAX_HISTORY_BYTES {
        return Err(Error::memory(
            "duration",
            duration,
            &format!(
                "a batch whose stacked history fits in {} GiB: its {} flights record \
                 {total:.3e} samples of {per_sample} bytes; shorten `duration` or raise \
                 `record_every`",
                MAX_HISTORY_BYTES >> 30,
                rows.len(),
            ),
        ));
    }
    let mut history = History::default();
    if !try_reserve(&mut history, total, sensors) {
        return Err(Error::memory(
            "record_every",
            record_every,
            &format!(
                "a stacked history that fits in memory: the batch records {total} samples; \
                 raise `record_every` or shorten `duration`"
            ),
        ));
    }
    let mut written = vec![0usize; rows.len()];
    let mut unused = 0;
    let results = {
        let mut spare = HistoryRows::spare(&mut history, sensors, &mut unused);
        let mut blocks: Vec<HistoryRows<'_>> = Vec::with_capacity(rows.len());
        for (&r, w) in rows.iter().zip(written.iter_mut()) {
            blocks.push(spare.take_front(r, w));
        }
        let mut blocks = blocks.into_iter();
        let groups: Vec<Vec<HistoryRows<'_>>> = (0..sims.len().div_ceil(LANES))
            .map(|_| blocks.by_ref().take(LANES).collect())
            .collect();
        fly_batch(sims, groups, |s, block| {
            RunLoop::into_rows(s, duration, stop_at_plan_end, record_every, stop, block)
        })
    };
    for r in results {
        r?;
    }
    assert!(
        written.iter().zip(rows).all(|(w, r)| w == r),
        "every flight flown to its end records its planned samples"
    );
    // SAFETY: every column holds at least `total` rows of spare capacity (reserved above);
    // flight `i` wrote every element of rows `offsets[i]..offsets[i + 1]` of every column
    // (its block, `written[i]` = `rows[i]` rows, checked above), and the blocks cover rows
    // `0..total` without gaps, so the first `total` rows of each column are initialised.
    // The estimated columns were reserved and written only when `sensors`.
    unsafe { set_rows(&mut history, total, sensors) };
    Ok(StackedRun { history, offsets })
}

/// Reserve exactly `n` rows in every column of the empty `h` (the estimated ones too with
/// `sensors`), or `false` if the memory cannot be had.
fn try_reserve(h: &mut History, n: usize, sensors: bool) -> bool {
    fn col<T>(v: &mut Vec<T>, n: usize, width: usize) -> bool {
        n.checked_mul(width)
            .is_some_and(|m| v.try_reserve_exact(m).is_ok())
    }
    let e = &mut h.est;
    col(&mut h.t, n, 1)
        && col(&mut h.state, n, 13)
        && col(&mut h.inputs, n, 4)
        && col(&mut h.euler, n, 3)
        && col(&mut h.va, n, 1)
        && col(&mut h.alpha, n, 1)
        && col(&mut h.beta, n, 1)
        && col(&mut h.chi, n, 1)
        && col(&mut h.commands, n, 6)
        && col(&mut h.segment, n, 1)
        && col(&mut h.kind, n, 1)
        && col(&mut h.lateral_error, n, 1)
        && col(&mut h.wind_ned, n, 3)
        && (!sensors
            || col(&mut e.euler, n, 3)
                && col(&mut e.chi, n, 1)
                && col(&mut e.position, n, 3)
                && col(&mut e.va, n, 1)
                && col(&mut e.beta, n, 1)
                && col(&mut e.beta_gps, n, 1)
                && col(&mut e.lateral_error, n, 1))
}

/// Give every column of `h` (the estimated ones with `sensors`) the length of `n` rows.
///
/// # Safety
/// The first `n` rows of each of those columns must be initialised (within capacity).
unsafe fn set_rows(h: &mut History, n: usize, sensors: bool) {
    // SAFETY: the caller's contract, column by column.
    unsafe {
        h.t.set_len(n);
        h.state.set_len(13 * n);
        h.inputs.set_len(4 * n);
        h.euler.set_len(3 * n);
        h.va.set_len(n);
        h.alpha.set_len(n);
        h.beta.set_len(n);
        h.chi.set_len(n);
        h.commands.set_len(6 * n);
        h.segment.set_len(n);
        h.kind.set_len(n);
        h.lateral_error.set_len(n);
        h.wind_ned.set_len(3 * n);
        if sensors {
            let e = &mut h.est;
            e.euler.set_len(3 * n);
            e.chi.set_len(n);
            e.position.set_len(3 * n);
            e.va.set_len(n);
            e.beta.set_len(n);
            e.beta_gps.set_len(n);
            e.lateral_error.set_len(n);
        }
    }
}

/// A block of rows of a stacked history, not yet written, that one flight fills sample by
/// sample ([`HistoryRows::push`]); how many it wrote is kept in `written` for the batch to
/// check.
pub(super) struct HistoryRows<'a> {
    t: &'a mut [MaybeUninit<f64>],
    state: &'a mut [MaybeUninit<f64>],
    inputs: &'a mut [MaybeUninit<f64>],
    euler: &'a mut [MaybeUninit<f64>],
    va: &'a mut [MaybeUninit<f64>],
    alpha: &'a mut [MaybeUninit<f64>],
    beta: &'a mut [MaybeUninit<f64>],
    chi: &'a mut [MaybeUninit<f64>],
    commands: &'a mut [MaybeUninit<f64>],
    segment: &'a mut [MaybeUninit<u32>],
    kind: &'a mut [MaybeUninit<u8>],
    lateral_error: &'a mut [MaybeUninit<f64>],
    wind_ned: &'a mut [MaybeUninit<f64>],
    est_euler: &'a mut [MaybeUninit<f64>],
    est_chi: &'a mut [MaybeUninit<f64>],
    est_position: &'a mut [MaybeUninit<f64>],
    est_va: &'a mut [MaybeUninit<f64>],
    est_beta: &'a mut [MaybeUninit<f64>],
    est_beta_gps: &'a mut [MaybeUninit<f64>],
    est_lateral_error: &'a mut [MaybeUninit<f64>],
    /// Whether the block has the estimated columns.
    sensors: bool,
    /// Rows written so far (the next row to write).
    written: &'a mut usize,
}

/// The first `n` elements of `s`, the rest left in `s`.
fn cut<'a, T>(s: &mut &'a mut [MaybeUninit<T>], n: usize) -> &'a mut [MaybeUninit<T>] {
    let (front, rest) = std::mem::take(s).split_at_mut(n);
    *s = rest;
    front
}

/// Write `v` as row `row` of the column `col` (`v.len()` values per row).
#[inline(always)]
fn put<T: Copy>(col: &mut [MaybeUninit<T>], row: usize, v: &[T]) {
    let w = v.len();
    for (d, s) in col[row * w..(row + 1) * w].iter_mut().zip(v) {
        d.write(*s);
    }
}

impl<'a> HistoryRows<'a> {
    /// The whole spare capacity of `h` as one block (the estimated columns with
    /// `sensors`), to be cut into the flights' blocks with [`Spare::take_front`]
    /// (`unused`: its own count of rows written, never written).
    fn spare(h: &'a mut History, sensors: bool, unused: &'a mut usize) -> Spare<'a> {
        let e = &mut h.est;
        Spare(HistoryRows {
            t: h.t.spare_capacity_mut(),
            state: h.state.spare_capacity_mut(),
            inputs: h.inputs.spare_capacity_mut(),
            euler: h.euler.spare_capacity_mut(),
            va: h.va.spare_capacity_mut(),
            alpha: h.alpha.spare_capacity_mut(),
            beta: h.beta.spare_capacity_mut(),
            chi: h.chi.spare_capacity_mut(),
            commands: h.commands.spare_capacity_mut(),
            segment: h.segment.spare_capacity_mut(),
            kind: h.kind.spare_capacity_mut(),
            lateral_error: h.lateral_error.spare_capacity_mut(),
            wind_ned: h.wind_ned.spare_capacity_mut(),
            est_euler: e.euler.spare_capacity_mut(),
            est_chi: e.chi.spare_capacity_mut(),
            est_position: e.position.spare_capacity_mut(),
            est_va: e.va.spare_capacity_mut(),
            est_beta: e.beta.spare_capacity_mut(),
            est_beta_gps: e.beta_gps.spare_capacity_mut(),
            est_lateral_error: e.lateral_error.spare_capacity_mut(),
            sensors,
            written: unused,
        })
    }

    /// Write `r` as the next row of the block.
    ///
    /// # Panics
    /// If the block is full (a flight records more samples than it was planned to).
    pub(super) fn push(&mut self, r: &StepRecord) {
        let i = *self.written;
        assert!(
            i < self.t.len(),
            "a flight recorded more samples than planned"
        );
        put(self.t, i, &[r.t]);
        put(self.state, i, r.state.as_slice());
        put(self.inputs, i, &r.inputs.to_array());
        put(self.euler, i, &r.euler);
        put(self.va, i, &[r.va]);
        put(self.alpha, i, &[r.alpha]);
        put(self.beta, i, &[r.beta]);
        put(self.chi, i, &[r.chi]);
        put(
            self.commands,
            i,
            &[r.chi_c, r.phi_c, r.psi_c, r.theta_c, r.h_c, r.va_c],
        );
        put(self.segment, i, &[r.segment as u32]);
        put(self.kind, i, &[r.kind]);
        put(self.lateral_error, i, &[r.lateral_error]);
        put(self.wind_ned, i, r.wind_ned.as_slice());
        if self.sensors {
            let e = r
                .est
                .as_ref()
                .expect("a flight on sensors records its estimate");
            put(self.est_euler, i, &e.euler);
            put(self.est_chi, i, &[e.chi]);
            put(self.est_position, i, &e.pos);
            put(self.est_va, i, &[e.va]);
            put(self.est_beta, i, &[e.beta]);
            put(self.est_beta_gps, i, &[e.beta_gps]);
            put(self.est_lateral_error, i, &[e.lateral_error]);
        }
        *self.written = i + 1;
    }
}

/// What is left of a stacked history's spare capacity while it is cut into blocks.
struct Spare<'a>(HistoryRows<'a>);

impl<'a> Spare<'a> {
    /// The next `n` rows as one flight's block, its count of rows written kept in
    /// `written`.
    fn take_front(&mut self, n: usize, written: &'a mut usize) -> HistoryRows<'a> {
        let s = &mut self.0;
        let e = if s.sensors { n } else { 0 };
        HistoryRows {
            t: cut(&mut s.t, n),
            state: cut(&mut s.state, 13 * n),
            inputs: cut(&mut s.inputs, 4 * n),
            euler: cut(&mut s.euler, 3 * n),
            va: cut(&mut s.va, n),
            alpha: cut(&mut s.alpha, n),
            beta: cut(&mut s.beta, n),
            chi: cut(&mut s.chi, n),
            commands: cut(&mut s.commands, 6 * n),
            segment: cut(&mut s.segment, n),
            kind: cut(&mut s.kind, n),
            lateral_error: cut(&mut s.lateral_error, n),
            wind_ned: cut(&mut s.wind_ned, 3 * n),
            est_euler: cut(&mut s.est_euler, 3 * e),
            est_chi: cut(&mut s.est_chi, e),
            est_position: cut(&mut s.est_position, 3 * e),
            est_va: cut(&mut s.est_va, e),
            est_beta: cut(&mut s.est_beta, e),
            est_beta_gps: cut(&mut s.est_beta_gps, e),
            est_lateral_error: cut(&mut s.est_lateral_error, e),
            sensors: s.sensors,
            written,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::autopilot::AutopilotConfig;
    use crate::guidance::plans::Circle;
    use crate::sensors::SensorSuite;
    use crate::state;
    use crate::stop::NEVER;
    use crate::test_fixtures::{designed_sim, history_bits, light_gusts, thread_pool};
    use crate::wind::WindModel;

    /// RATC on a 200 m circle, `turns` times (`None`: for ever), at step `dt`, in light
    /// gusts or calm air.
    fn circle(dt: f64, turns: Option<f64>, gusts: bool, seed: u64) -> Simulator {
        let plan = Circle {
            radius_m: 200.0,
            turns,
            ..Circle::default()
        }
        .plan()
        .unwrap();
        let wind = if gusts {
            light_gusts(seed)
        } else {
            WindModel::calm()
        };
        designed_sim(dt, AutopilotConfig::ratc(), &plan, wind, seed)
    }

    /// Each simulator's own run, appended flight after flight, and the offsets of its rows.
    fn own_runs_stacked(
        mut sims: Vec<Simulator>,
        duration: f64,
        stop: bool,
        every: usize,
    ) -> (History, Vec<usize>) {
        let mut all = History::default();
        let mut offsets = vec![0];
        for s in &mut sims {
            all.append(s.run(duration, stop, every).unwrap().0);
            offsets.push(all.len());
        }
        (all, offsets)
    }

    fn stacked(
        sims: &mut [Simulator],
        duration: f64,
        stop: bool,
        every: usize,
    ) -> Option<Result<StackedRun>> {
        let mut refs: Vec<&mut Simulator> = sims.iter_mut().collect();
        run_batch_stacked(&mut refs, duration, stop, every, &NEVER)
    }

    /// A ragged batch (11 flights: two groups of four and one of three), gusty and calm,
    /// one simulator with another step (its group flies one by one), plans that never end
    /// or are not to stop the run: the stacked history holds, bit for bit, every
    /// simulator's own run in its rows, on 1 and 2 threads, for samples at every step and
    /// at every 7th (not a divisor of the steps).
    #[test]
    fn stacked_rows_hold_the_bits_of_each_own_run() {
        let make = || -> Vec<Simulator> {
            let mut v: Vec<Simulator> = (0..11)
                .map(|i| {
                    let turns = if i % 2 == 0 { None } else { Some(0.05) };
                    circle(0.01, turns, i % 3 != 0, i as u64)
                })
                .collect();
            v[5] = circle(0.02, None, true, 5);
            v
        };
        for every in [1, 7] {
            // Stopping at the plan's end is asked only where no plan can end.
            let stop = every == 7;
            let mut own = make();
            if stop {
                own = own.into_iter().step_by(2).collect();
            }
            let n = own.len();
            let (all, offsets) = own_runs_stacked(own, 2.0, stop, every);
            for threads in [1, 2] {
                let mut sims = make();
                if stop {
                    sims = sims.into_iter().step_by(2).collect();
                }
                let got = thread_pool(threads)
                    .install(|| stacked(&mut sims, 2.0, stop, every))
                    .expect("the rows are known ahead")
                    .unwrap();
                assert_eq!(got.offsets, offsets, "every {every}, {threads} thread(s)");
                assert_eq!(got.offsets.len(), n + 1);
                assert_eq!(
                    history_bits(&got.history),
                    history_bits(&all),
                    "every {every}, {threads} thread(s)"
                );
                assert!(got.history.est.chi.is_empty());
            }
        }
        // 200 steps recorded every 7th: 28 rows; the 0.02 s simulator's 100 steps: 14.
        let (_, offsets) = own_runs_stacked(make(), 2.0, false, 7);
        assert_eq!(offsets[1], 28);
        assert_eq!(offsets[6] - offsets[5], 14);
    }

    /// Flights on sensors (endless circles: no plan end, even when asked to stop at it)
    /// stack their estimated columns too, bit for bit those of their own runs.
    #[test]
    fn flights_on_sensors_stack_their_estimates() {
        let make = || -> Vec<Simulator> {
            (0..5)
                .map(|i: u64| {
                    let mut s = circle(0.01, None, true, i);
                    let suite = if i % 2 == 0 { "vn200" } else { "hobby" };
                    s.set_sensors(SensorSuite::preset(suite).unwrap()).unwrap();
                    s
                })
                .collect()
        };
        let (all, offsets) = own_runs_stacked(make(), 5.0, true, 3);
        let mut sims = make();
        let got = stacked(&mut sims, 5.0, true, 3).unwrap().unwrap();
        assert_eq!(got.offsets, offsets);
        assert_eq!(offsets[5], 5 * 166);
        assert_eq!(history_bits(&got.history), history_bits(&all));
        assert_eq!(got.history.est, all.est);
        assert_eq!(got.history.est.chi.len(), 5 * 166);
    }

    /// The rows are known ahead only when no plan end can stop a flight early and the
    /// flights all fly on sensors or none does; refused arguments are left to the run.
    #[test]
    fn rows_are_planned_only_when_sure() {
        let plan = |sims: &mut [Simulator], stop: bool, every: usize| {
            let refs: Vec<&mut Simulator> = sims.iter_mut().collect();
            planned_rows(&refs, 1.0, stop, every)
        };
        let mut ends = vec![
            circle(0.01, None, false, 0),
            circle(0.01, Some(1.0), false, 1),
        ];
        assert_eq!(plan(&mut ends, false, 10), Some(vec![10, 10]));
        assert_eq!(plan(&mut ends, true, 10), None, "the second plan can end");
        assert_eq!(plan(&mut ends[..1], true, 3), Some(vec![33]));
        assert_eq!(
            plan(&mut ends, false, 0),
            None,
            "record_every = 0 is the run's error"
        );
        assert!(stacked(&mut ends, 1.0, true, 1).is_none(), "nothing flown");
        assert_eq!(ends[1].time(), 0.0);
        let mut mixed = vec![circle(0.01, None, false, 0), circle(0.01, None, false, 1)];
        mixed[1]
            .set_sensors(SensorSuite::preset("vn200").unwrap())
            .unwrap();
        assert_eq!(
            plan(&mut mixed, false, 1),
            None,
            "sensors on one flight only"
        );
        assert_eq!(plan(&mut [], false, 1), Some(vec![]));
        let empty = stacked(&mut [], 1.0, false, 1).unwrap().unwrap();
        assert_eq!((empty.history.len(), empty.offsets), (0, vec![0]));
    }

    /// A flight that diverges makes the batch's error (the first in the order of the
    /// simulators, as its own run reports it); a stacked history beyond the memory limit
    /// is refused before any flight starts.
    #[test]
    fn failures_are_the_batchs_errors() {
        let make = || -> Vec<Simulator> {
            (0..6)
                .map(|i| {
                    let mut s = circle(0.01, None, true, i);
                    if i == 2 || i == 4 {
                        let mut x = *s.state();
                        x[state::U] = 1e200 * (i as f64);
                        s.reset(i, Some(x)).unwrap();
                    }
                    s
                })
                .collect()
        };
        let own = make().swap_remove(2).run(1.0, false, 1).unwrap_err();
        let mut sims = make();
        let err = stacked(&mut sims, 1.0, false, 1).unwrap().unwrap_err();
        assert_eq!(err, own);
        assert!(err.to_string().contains("non-finite"), "{err}");

        // At 1e300 s each flight's samples saturate at usize::MAX, and so does their sum.
        let mut sims = vec![circle(0.01, None, false, 0); 3];
        for duration in [1e12, 1e300] {
            let err = stacked(&mut sims, duration, false, 1).unwrap().unwrap_err();
            assert!(
                matches!(&err, Error::Memory { name, .. } if name == "duration"),
                "{err}"
            );
            assert_eq!(sims[0].time(), 0.0, "refused before flying");
        }
    }
}
