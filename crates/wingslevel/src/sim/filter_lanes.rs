//! The error-state filters of a group in lanes ([`FilterLanes`]): their covariances held
//! in the lanes of [`F4`] across the group's steps, the nominal states per filter.

use super::simulator::Simulator;
use super::step::PendingEnd;
use crate::estimator::{self, Covariance};
use crate::lane::{F4, LANES};

/// The covariances of a group's error-state filters in lanes, held across the group's
/// steps: gathering them from the filters and writing them back at every step cost about
/// 1,800 instructions per aircraft-step, a tenth of a `vn200` step. While held, the
/// covariances in the simulators' filters are stale: they are written back when another
/// set of filters steps, and by [`HeldLanes::release`](super::held::HeldLanes::release),
/// which must be called before anything reads or changes those filters (the group runs
/// call it at their end). Holds nothing by default.
#[derive(Debug, Default)]
pub struct FilterLanes {
    held: Option<HeldFilters>,
}

/// The covariances of a group's error-state filters while they are held in lanes.
#[derive(Debug)]
struct HeldFilters {
    /// The simulators (indices into the group's slice) whose filters are in lanes, lane
    /// by lane.
    members: [usize; LANES],
    n: usize,
    cov: Box<Covariance<F4>>,
}

impl FilterLanes {
    /// Whether covariances are held.
    #[inline]
    pub(super) fn holds(&self) -> bool {
        self.held.is_some()
    }

    /// Write the held covariances back into the simulators' filters (`sims`: the slice
    /// the group's steps were given) and hold nothing.
    #[cold]
    #[inline(never)]
    pub(super) fn write_back(&mut self, sims: &mut [&mut Simulator]) {
        if let Some(h) = self.held.take() {
            for (l, &i) in h.members[..h.n].iter().enumerate() {
                if let Some(f) = sims[i].sensing.as_mut().and_then(|s| s.error_state_mut()) {
                    estimator::write_back_covariance(&h.cov, l, f);
                }
            }
        }
    }

    /// The error-state filters of the group's simulators `sims[active[j]]` whose readings
    /// are pending in `pending[j]`, stepped together in lanes when there are two or more
    /// (their readings then marked as used); else left to each simulator (and nothing is
    /// held). Out of line: the closed-loop step without sensors does not carry its code.
    #[inline(never)]
    pub(super) fn step(
        &mut self,
        sims: &mut [&mut Simulator],
        active: &[usize],
        pending: &mut [Option<PendingEnd>; LANES],
    ) {
        // The members this step, in the order of `sims`.
        let mut members = [0usize; LANES];
        let mut stepped = [false; LANES];
        let mut n = 0;
        for (i, s) in sims.iter().enumerate() {
            let Some(j) = active.iter().position(|&a| a == i) else {
                continue;
            };
            let waiting = pending[j].as_ref().is_some_and(|p| p.readings.is_some());
            if waiting && s.sensing.as_ref().is_some_and(|s| s.estimator().is_some()) {
                members[n] = i;
                stepped[j] = true;
                n += 1;
            }
        }
        let other = self
            .held
            .as_ref()
            .is_some_and(|h| h.members[..h.n] != members[..n]);
        if other {
            self.write_back(sims);
        }
        if n < 2 {
            return;
        }
        let mut ests = Vec::with_capacity(LANES);
        let mut ys = Vec::with_capacity(LANES);
        for (i, s) in sims.iter_mut().enumerate() {
            if !members[..n].contains(&i) {
                continue;
            }
            let j = active
                .iter()
                .position(|&a| a == i)
                .expect("a member is active");
            let (Some(p), Some(f)) = (
                &pending[j],
                s.sensing.as_mut().and_then(|s| s.error_state_mut()),
            ) else {
                unreachable!("a member has pending readings and an error-state filter")
            };
            ests.push(f);
            ys.push(p.readings.as_ref().expect("pending readings"));
        }
        let held = match &mut self.held {
            Some(h) => h,
            None => self.held.insert(HeldFilters {
                members,
                n,
                cov: estimator::gather_covariances(&ests),
            }),
        };
        estimator::step_filters_held(&mut ests, &ys, &mut held.cov);
        drop(ys);
        for (p, used) in pending.iter_mut().zip(stepped) {
            if let (Some(p), true) = (p.as_mut(), used) {
                p.readings = None;
            }
        }
    }
}
