//! Criterion benchmark of batched open-loop steps: N aircraft near the 25 m/s trim (the
//! examples' open-loop fleet, `examples/support/mod.rs`) stepped once by
//! `wingslevel::batch::step_many` (rayon over chunks of 256), N = 1 .. 65,536; at N = 4,096
//! also the flat-row forms, unchecked and checked (`step_many_flat`,
//! `step_many_flat_checked`, which `Dynamics.step_batch` uses).
//! Throughput is in aircraft-steps per second.

#[path = "../examples/support/mod.rs"]
mod support;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;
use support::{open_loop_fleet, trimmed_aerosonde};
use wingslevel::batch::{step_many, step_many_flat, step_many_flat_checked};

fn bench_batch(c: &mut Criterion) {
    let (d, t) = trimmed_aerosonde();
    let mut g = c.benchmark_group("batch");
    for n in [1usize, 16, 256, 4096, 65536] {
        let (xs, us, ws) = open_loop_fleet(&t, n);
        g.throughput(Throughput::Elements(n as u64));
        // In place on the same buffer: the fleet keeps flying, step after step, as in a
        // simulation loop (no allocation or copy in the timed region).
        let mut buf = xs.clone();
        g.bench_with_input(BenchmarkId::new("step_many", n), &n, |b, _| {
            b.iter(|| step_many(&d, &mut buf, &us, None))
        });
        let mut buf = xs.clone();
        g.bench_with_input(BenchmarkId::new("step_many_wind", n), &n, |b, _| {
            b.iter(|| step_many(&d, &mut buf, &us, Some(&ws)))
        });
        if n == 4096 {
            // Flat rows (the numpy layout), unchecked and with every row checked as
            // `Dynamics.step_batch` checks them: the cost of the checks.
            let flat = |v: &[f64]| v.to_vec();
            let xf: Vec<f64> = xs.iter().flat_map(|x| x.iter().copied()).collect();
            let uf: Vec<f64> = us.iter().flat_map(|u| u.to_array()).collect();
            let wf: Vec<f64> = ws.iter().flat_map(|w| w.iter().copied()).collect();
            let mut buf = flat(&xf);
            g.bench_with_input(BenchmarkId::new("step_many_flat_wind", n), &n, |b, _| {
                b.iter(|| step_many_flat(&d, &mut buf, &uf, Some(&wf)))
            });
            let mut buf = flat(&xf);
            g.bench_with_input(
                BenchmarkId::new("step_many_flat_checked_wind", n),
                &n,
                |b, _| {
                    b.iter(|| {
                        step_many_flat_checked(&d, &mut buf, &uf, Some(&wf)).expect("accepted")
                    })
                },
            );
            // The same from a fresh copy each time, to show the state is not degenerate.
            g.bench_with_input(BenchmarkId::new("step_many_fresh", n), &n, |b, _| {
                b.iter_batched_ref(
                    || xs.clone(),
                    |s| step_many(&d, s, &us, None),
                    BatchSize::LargeInput,
                )
            });
        }
    }
    g.finish();
}

fn config() -> Criterion {
    // The benchmark machine has 2 cores shared with other work: short, modest runs.
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_batch
}
criterion_main!(benches);
