//! The closed-loop simulator: path manager -> path follower -> (slew) -> autopilot ->
//! wind -> RK4 -> errors, all in Rust, with time histories recorded as columns.
//!
//! - [`record`]: what one step knows ([`StepRecord`]);
//! - [`history`]: the column store of a flight ([`History`]);
//! - [`simulator`]: one aircraft's simulator ([`Simulator`]) and its runs;
//! - `step`: the closed-loop step of one simulator, before and after its dynamics;
//! - [`group`]: the one closed-loop step over a group of lanes, and a group's run;
//! - `control`: the followers and autopilots of a group in lanes;
//! - `run_loop`: the bookkeeping shared by every run (steps, recording, plan end);
//! - [`batch`]: many simulators in lock-step groups on the rayon pool ([`run_batch`]);
//! - [`stacked`]: a batch recorded straight into one stacked history ([`run_batch_stacked`]);
//! - [`start`]: the trimmed start at the plan's first segment.

pub mod batch;
mod control;
mod filter_lanes;
pub mod group;
mod held;
pub mod history;
mod prefault;
pub mod record;
mod run_loop;
pub mod simulator;
pub mod stacked;
pub mod start;
mod step;
#[cfg(test)]
mod tests;

pub use batch::{run_batch, run_batch_refs, run_batch_stoppable};
pub use history::{COMMAND_NAMES, EstHistory, History, SAMPLE_BYTES};
pub use record::{KIND_NAMES, StepRecord, kind_code};
pub use run_loop::{MAX_HISTORY_BYTES, RunEnd};
pub use simulator::Simulator;
pub use stacked::{StackedRun, planned_rows, run_batch_stacked};
pub use start::{start_state, start_state_in_wind};
