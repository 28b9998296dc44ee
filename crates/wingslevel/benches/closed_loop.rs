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

#[path = "../tests/support/simulators.rs"]
#[allow(dead_code)] // the bench uses part of it
mod simulators;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use simulators::{DT, circle_fleet, circle_plan, light_gusts, sim};
use std::time::Duration;
use wingslevel::autopilot::AutopilotConfig;
use wingslevel::sim::{Simulator, run_batch};
use wingslevel::wind::WindModel;

const BATCH_FLIGHT_S: f64 = 1.0;

/// RATC on the endless 300 m circle in `wind`, gust seed `seed`.
fn circle_sim(wind: WindModel, seed: u64) -> Simulator {
    sim(AutopilotConfig::ratc(), &circle_plan(None), wind, seed)
}

fn bench_single(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop");
    g.throughput(Throughput::Elements(1));
    let mut calm = circle_sim(WindModel::calm(), 0);
    g.bench_function("step/calm", |b| b.iter(|| calm.step().unwrap()));
    let mut windy = circle_sim(light_gusts(7), 7);
    g.bench_function("step/gusty", |b| b.iter(|| windy.step().unwrap()));

    let mut flight = circle_sim(WindModel::calm(), 0);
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
        let mut sims = circle_fleet(n);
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
