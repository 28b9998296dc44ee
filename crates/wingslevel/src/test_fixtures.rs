//! The unit tests' common fixtures (the integration tests have `tests/support/`, which
//! unit tests cannot see): rayon pools, the Aerosonde with an autopilot designed at 25 m/s, the 3 m/s
//! west wind (with light gusts), and the bits of a recorded history.

use crate::autopilot::{Autopilot, AutopilotConfig};
use crate::design::DesignSpec;
use crate::dynamics::Dynamics;
use crate::guidance::{Follower, PathManager, Plan};
use crate::params::AircraftParams;
use crate::sim::{History, Simulator};
use crate::wind::{GustIntensity, WindModel};
use nalgebra::Vector3;

/// 3 m/s from the west (`(0, 3, 0)` NED).
pub(crate) fn west_wind() -> Vector3<f64> {
    Vector3::new(0.0, 3.0, 0.0)
}

/// [`west_wind`] plus light Dryden gusts at 150 m AGL.
pub(crate) fn light_gusts(seed: u64) -> WindModel {
    WindModel::from_table(west_wind(), GustIntensity::Light, 150.0, seed).unwrap()
}

/// The Aerosonde at time step `dt` with the autopilot `cfg` designed to the default spec
/// at 25 m/s, flying `plan` with the default follower in `wind`, gust seed `seed`.
pub(crate) fn designed_sim(
    dt: f64,
    cfg: AutopilotConfig,
    plan: &Plan,
    wind: WindModel,
    seed: u64,
) -> Simulator {
    let d = Dynamics::new(AircraftParams::aerosonde(), dt).unwrap();
    let ap = Autopilot::design(&d, 25.0, &DesignSpec::default(), cfg).unwrap();
    Simulator::new(
        d,
        ap,
        PathManager::new(plan).unwrap(),
        Follower::default(),
        wind,
        seed,
    )
    .unwrap()
}

/// A rayon pool of `threads` threads.
pub(crate) fn thread_pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// Every recorded bit of `h`'s truth columns, segments and segment kinds.
pub(crate) fn history_bits(h: &History) -> Vec<u64> {
    [
        &h.t,
        &h.state,
        &h.inputs,
        &h.euler,
        &h.va,
        &h.alpha,
        &h.beta,
        &h.chi,
        &h.commands,
        &h.lateral_error,
        &h.wind_ned,
    ]
    .iter()
    .flat_map(|c| c.iter().map(|v| v.to_bits()))
    .chain(h.segment.iter().map(|&s| u64::from(s)))
    .chain(h.kind.iter().map(|&k| u64::from(k)))
    .collect()
}
