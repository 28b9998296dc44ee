//! Criterion benchmarks of the closed loop (guidance -> autopilot -> wind -> RK4 ->
//! errors -> history), Aerosonde, dt = 0.01 s, RATC on a 300 m circle flown for ever:
//!
//! - `closed_loop/step/{calm,gusty}`: one `Simulator::step` (the aircraft keeps flying
//!   its orbit from one iteration to the next); gusty = 3 m/s from the west + light Dryden.
//! - `closed_loop/flight_600s`: `Simulator::run(600 s)` in calm air, every step recorded
//!   (60,000 samples): the "10-minute flight".
//! - `closed_loop_batch/run_batch/N`, N = 1 .. 65,536 distinct aircraft (own circle
//!   centre, own gust seed, 3 m/s wind + light gusts), each flown 1 s (100 steps) further
//!   per iteration by `sim::run_batch`, recording one sample per aircraft; throughput in
//!   aircraft-steps per second.

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use nalgebra::{Vector2, Vector3};
use std::time::Duration;
use wingslevel::autopilot::{Autopilot, AutopilotConfig};
use wingslevel::design::DesignSpec;
use wingslevel::guidance::plans::{Circle, Direction};
use wingslevel::guidance::{Follower, PathManager};
use wingslevel::sim::{Simulator, run_batch};
use wingslevel::state;
use wingslevel::wind::{GustIntensity, WindModel};
use wingslevel::{AircraftParams, Dynamics};

const DT: f64 = 0.01;
const BATCH_FLIGHT_S: f64 = 1.0;

fn gusty(seed: u64) -> WindModel {
    WindModel::from_table(
        Vector3::new(0.0, 3.0, 0.0),
        GustIntensity::Light,
        150.0,
        seed,
    )
    .unwrap()
}

fn circle_sim(center: (f64, f64), wind: WindModel, seed: u64) -> Simulator {
    let d = Dynamics::new(AircraftParams::aerosonde(), DT).unwrap();
    let ap = Autopilot::design(&d, 25.0, &DesignSpec::default(), AutopilotConfig::ratc()).unwrap();
    let plan = Circle {
        center: Vector2::new(center.0, center.1),
        radius_m: 300.0,
        direction: Direction::Clockwise,
        turns: None,
        altitude_m: 150.0,
        airspeed_mps: 25.0,
    }
    .plan()
    .unwrap();
    let m = PathManager::new(&plan).unwrap();
    Simulator::new(d, ap, m, Follower::default(), wind, seed).unwrap()
}

/// `n` distinct aircraft: clones of one designed simulator, each moved to its own circle
/// start (offset north) with its own gust seed and a small sideslip.
fn fleet(n: usize) -> Vec<Simulator> {
    let proto = circle_sim((0.0, 0.0), gusty(0), 0);
    (0..n)
        .map(|i| {
            let mut s = proto.clone();
            let mut x = *proto.state();
            x[state::PN] += (i % 7) as f64; // the plan's circle stays put: a slight offset
            x[state::V] = 0.1 * ((i % 17) as f64 - 8.0);
            s.reset(i as u64, Some(x)).unwrap();
            s
        })
        .collect()
}

fn bench_single(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop");
    g.throughput(Throughput::Elements(1));
    let mut calm = circle_sim((0.0, 0.0), WindModel::calm(), 0);
    g.bench_function("step/calm", |b| b.iter(|| calm.step().unwrap()));
    let mut windy = circle_sim((0.0, 0.0), gusty(7), 7);
    g.bench_function("step/gusty", |b| b.iter(|| windy.step().unwrap()));

    let mut flight = circle_sim((0.0, 0.0), WindModel::calm(), 0);
    g.throughput(Throughput::Elements((600.0 / DT) as u64));
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10);
    g.bench_function("flight_600s", |b| {
        b.iter(|| {
            flight.reset(0, None).unwrap();
            let (h, _) = flight.run(600.0, false, 1).unwrap();
            assert_eq!(h.len(), 60_000);
            h
        })
    });
    g.finish();
}

fn bench_batch(c: &mut Criterion) {
    let steps = (BATCH_FLIGHT_S / DT).round() as usize;
    let mut g = c.benchmark_group("closed_loop_batch");
    g.sampling_mode(SamplingMode::Flat);
    for n in [1usize, 16, 256, 4096, 65536] {
        let mut sims = fleet(n);
        g.throughput(Throughput::Elements((n * steps) as u64));
        g.sample_size(if n >= 4096 { 10 } else { 20 });
        g.bench_with_input(BenchmarkId::new("run_batch", n), &n, |b, _| {
            b.iter(|| {
                let r = run_batch(&mut sims, BATCH_FLIGHT_S, false, steps);
                assert!(
                    r.iter()
                        .all(|r| r.as_ref().is_ok_and(|(h, _)| h.len() == 1))
                );
                r
            })
        });
    }
    g.finish();
}

fn config() -> Criterion {
    // The benchmark machine has 2 cores shared with other work: short, modest runs.
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_single, bench_batch
}
criterion_main!(benches);
