//! The timing harness the speed examples share: the Aerosonde trimmed for level flight at
//! 25 m/s (dt = 0.01 s), an open-loop fleet near that trim, counts from the command line,
//! rayon pools of a given size, timings in ns per aircraft-step and their medians, and the
//! bit-for-bit comparison of fleets.
//!
//! Included by each example with `mod support;` (Cargo builds only `examples/*.rs` and
//! `examples/*/main.rs` as examples, so this is no example of its own).

#![allow(dead_code)] // each example uses part of it

use nalgebra::Vector3;
use std::time::Instant;
use wingslevel::state::{self, State};
use wingslevel::{AircraftParams, Dynamics, Inputs, Trim};

/// The count given as command-line argument `position` (1 = the first), else `default`.
///
/// # Panics
/// If the argument is not a whole number.
pub fn count_arg(position: usize, default: usize) -> usize {
    std::env::args().nth(position).map_or(default, |a| {
        a.parse()
            .unwrap_or_else(|e| panic!("argument {position} ({a:?}): a count expected, {e}"))
    })
}

/// The Aerosonde at dt = 0.01 s and its trim for level flight at 25 m/s.
pub fn trimmed_aerosonde() -> (Dynamics, Trim) {
    let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let t = wingslevel::trim(&d, 25.0, 0.0, f64::INFINITY).unwrap();
    (d, t)
}

/// The steady wind of the timings: 3 m/s from the west (NED).
pub fn west_wind() -> Vector3<f64> {
    Vector3::new(0.0, 3.0, 0.0)
}

/// `n` aircraft at the trim, aircraft `i` moved `i` m north with a small sideslip
/// (0.1 * (i mod 17 - 8) m/s), all with the trim's inputs in [`west_wind`].
pub fn open_loop_fleet(t: &Trim, n: usize) -> (Vec<State>, Vec<Inputs>, Vec<Vector3<f64>>) {
    let xs = (0..n)
        .map(|i| {
            let mut x = t.state;
            x[state::PN] = i as f64;
            x[state::V] = 0.1 * ((i % 17) as f64 - 8.0);
            x
        })
        .collect();
    (xs, vec![t.inputs; n], vec![west_wind(); n])
}

/// A rayon pool of `threads` threads.
pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// Runs `f` once and returns its time in ns per step, `f` making `steps` steps.
pub fn ns_per_step(steps: usize, f: impl FnOnce()) -> f64 {
    let t0 = Instant::now();
    f();
    t0.elapsed().as_secs_f64() * 1e9 / steps as f64
}

/// The median (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Whether the two slices hold the same bits.
pub fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(u, v)| u.to_bits() == v.to_bits())
}

/// Whether the two fleets hold the same bits.
pub fn same_states(a: &[State], b: &[State]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| same_bits(p.as_slice(), q.as_slice()))
}

/// The machine's load averages (`/proc/loadavg`), to print beside timings.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .trim()
        .to_owned()
}
