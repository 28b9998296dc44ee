//! Criterion benchmarks of the open-loop stepper.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use wingslevel::{AircraftParams, Dynamics, Inputs, State};

fn trimmed_like_state() -> State {
    wingslevel::state::state_from_euler(
        nalgebra::Vector3::new(0.0, 0.0, -100.0),
        nalgebra::Vector3::new(24.97, 0.0, 1.25),
        0.0,
        0.05,
        0.0,
        nalgebra::Vector3::zeros(),
    )
}

fn bench_step(c: &mut Criterion) {
    let dynm = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let x = trimmed_like_state();
    let u = Inputs::from_array([-0.125, 0.0018, -0.0003, 0.677]);
    let wind = nalgebra::Vector3::new(0.0, 3.0, 0.0);
    c.bench_function("step/single", |b| {
        b.iter(|| dynm.step(black_box(&x), black_box(&u), black_box(&wind)))
    });
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
