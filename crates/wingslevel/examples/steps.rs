//! Steps the trimmed Aerosonde N times (for instruction counts under callgrind).

mod support;

use std::hint::black_box;
use support::{count_arg, trimmed_aerosonde, west_wind};

fn main() {
    let n = count_arg(1, 10_000);
    let (d, t) = trimmed_aerosonde();
    let wind = west_wind();
    let mut x = t.state;
    for _ in 0..n {
        x = d.step(black_box(&x), black_box(&t.inputs), black_box(&wind));
    }
    println!("{}", x[0]);
}
