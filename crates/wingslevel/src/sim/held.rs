//! What a group of simulators holds in lanes across its steps ([`HeldLanes`]).

use super::control::LawLanes;
use super::filter_lanes::FilterLanes;
use super::simulator::Simulator;

/// What a group's steps ([`super::group::step_group`]) hold in lanes from one step to the
/// next, for steps with the same simulators: the autopilots' laws (`LawLanes`) and the
/// error-state filters' covariances (`FilterLanes`). While held, those parts of the
/// simulators are stale: [`HeldLanes::release`] writes them back, and must be called
/// before anything reads or changes the simulators' autopilots or filters, and at the end
/// (the group runs release at their end; [`crate::env::EnvBatch`] keeps its groups' lanes
/// across agent steps and releases a group before it resets, and all of them before it
/// hands its environments out). Holds nothing by default.
#[derive(Debug, Default)]
pub struct HeldLanes {
    pub(super) laws: LawLanes,
    pub(super) filters: FilterLanes,
}

impl HeldLanes {
    /// Whether nothing is held.
    #[inline]
    pub fn is_empty(&self) -> bool {
        !self.laws.holds() && !self.filters.holds()
    }

    /// Write everything held back into the simulators (`sims`: the slice the group's
    /// steps were given) and hold nothing.
    #[inline]
    pub fn release(&mut self, sims: &mut [&mut Simulator]) {
        if self.laws.holds() {
            self.laws.write_back(sims);
        }
        if self.filters.holds() {
            self.filters.write_back(sims);
        }
    }
}
