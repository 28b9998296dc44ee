//! Steps the trimmed Aerosonde N times (for instruction counts under callgrind).
use std::hint::black_box;
use wingslevel::{AircraftParams, Dynamics};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(10_000);
    let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let t = wingslevel::trim(&d, 25.0, 0.0, f64::INFINITY).unwrap();
    let wind = nalgebra::Vector3::new(0.0, 3.0, 0.0);
    let mut x = t.state;
    for _ in 0..n {
        x = d.step(black_box(&x), black_box(&t.inputs), black_box(&wind));
    }
    println!("{}", x[0]);
}
