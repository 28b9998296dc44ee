//! The designed Aerosonde simulators the integration tests fly (also included by the
//! closed-loop bench and the examples that fly the same aircraft): dt = 0.01 s, the
//! autopilot designed at 25 m/s, the 300 m circle, the 3 m/s west wind with light gusts,
//! and the bench's fleet on that circle.

use nalgebra::Vector3;
use wingslevel::autopilot::{Autopilot, AutopilotConfig};
use wingslevel::design::DesignSpec;
use wingslevel::guidance::plans::Circle;
use wingslevel::guidance::{Follower, PathManager, Plan};
use wingslevel::sim::Simulator;
use wingslevel::state;
use wingslevel::wind::{GustIntensity, WindModel};
use wingslevel::{AircraftParams, Dynamics};

/// The time step of the simulators (s).
pub const DT: f64 = 0.01;
/// The airspeed the autopilots are designed at (m/s).
pub const VA: f64 = 25.0;

/// The Aerosonde at time step `dt`.
pub fn aerosonde(dt: f64) -> Dynamics {
    Dynamics::new(AircraftParams::aerosonde(), dt).unwrap()
}

/// 3 m/s from the west (`(0, 3, 0)` NED) plus light Dryden gusts at 150 m AGL.
pub fn light_gusts(seed: u64) -> WindModel {
    WindModel::from_table(
        Vector3::new(0.0, 3.0, 0.0),
        GustIntensity::Light,
        150.0,
        seed,
    )
    .unwrap()
}

/// The Aerosonde ([`DT`]) with the autopilot `cfg` designed to `spec` at [`VA`], flying
/// `plan` with the default follower in `wind`, gust seed `seed`.
pub fn designed_sim(
    spec: &DesignSpec,
    cfg: AutopilotConfig,
    plan: &Plan,
    wind: WindModel,
    seed: u64,
) -> Simulator {
    let d = aerosonde(DT);
    let ap = Autopilot::design(&d, VA, spec, cfg).unwrap();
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

/// [`designed_sim`] with the default design spec.
pub fn sim(cfg: AutopilotConfig, plan: &Plan, wind: WindModel, seed: u64) -> Simulator {
    designed_sim(&DesignSpec::default(), cfg, plan, wind, seed)
}

/// The default 300 m clockwise circle about the origin, `turns` times (`None`: for ever).
pub fn circle_plan(turns: Option<f64>) -> Plan {
    Circle {
        turns,
        ..Circle::default()
    }
    .plan()
    .unwrap()
}

/// `n` distinct aircraft: clones of one RATC simulator on the endless circle in
/// [`light_gusts`], each moved to its own start (offset north; the plan's circle stays
/// put) with its own gust seed and a small sideslip.
pub fn circle_fleet(n: usize) -> Vec<Simulator> {
    let proto = sim(
        AutopilotConfig::ratc(),
        &circle_plan(None),
        light_gusts(0),
        0,
    );
    (0..n)
        .map(|i| {
            let mut s = proto.clone();
            let mut x = *proto.state();
            x[state::PN] += (i % 7) as f64;
            x[state::V] = 0.1 * ((i % 17) as f64 - 8.0);
            s.reset(i as u64, Some(x)).unwrap();
            s
        })
        .collect()
}
