//! Criterion benchmark of one open-loop RK4 step from a real trim (Aerosonde, 25 m/s,
//! wings level, dt = 0.01 s), in still air and in a steady crosswind.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use wingslevel::{AircraftParams, Dynamics};

fn bench_step(c: &mut Criterion) {
    let dynm = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let t = wingslevel::trim(&dynm, 25.0, 0.0, f64::INFINITY).unwrap();
    let (x, u) = (t.state, t.inputs);
    let calm = nalgebra::Vector3::zeros();
    let wind = nalgebra::Vector3::new(0.0, 3.0, 0.0);
    let mut g = c.benchmark_group("step");
    g.throughput(Throughput::Elements(1));
    g.bench_function("single/calm", |b| {
        b.iter(|| dynm.step(black_box(&x), black_box(&u), black_box(&calm)))
    });
    g.bench_function("single/crosswind", |b| {
        b.iter(|| dynm.step(black_box(&x), black_box(&u), black_box(&wind)))
    });
    g.finish();
}

fn config() -> Criterion {
    // The benchmark machine has 2 cores shared with other work: short, modest runs.
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_step
}
criterion_main!(benches);
