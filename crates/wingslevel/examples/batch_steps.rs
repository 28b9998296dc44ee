//! Open-loop batch throughput in one process: `batch::step_many` (four aircraft per lane
//! group) against the plain loop of `Dynamics::step` it replaced, on 1 and 2 threads,
//! alternating the two so that both see the same machine load. Prints medians of 15.
//!
//! `cargo run --release -p wingslevel --example batch_steps [N]`

use nalgebra::Vector3;
use rayon::prelude::*;
use std::time::Instant;
use wingslevel::batch::{CHUNK, step_many};
use wingslevel::state::{self, State};
use wingslevel::{AircraftParams, Dynamics, Inputs};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(4096);
    let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let t = wingslevel::trim(&d, 25.0, 0.0, f64::INFINITY).unwrap();
    let xs: Vec<State> = (0..n)
        .map(|i| {
            let mut x = t.state;
            x[state::PN] = i as f64;
            x[state::V] = 0.1 * ((i % 17) as f64 - 8.0);
            x
        })
        .collect();
    let us: Vec<Inputs> = vec![t.inputs; n];
    let ws = vec![Vector3::new(0.0, 3.0, 0.0); n];
    let reps = (400_000 / n).max(1);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (mut a, mut b) = (xs.clone(), xs.clone());
        let (mut ta, mut tb) = (Vec::new(), Vec::new());
        for _ in 0..15 {
            pool.install(|| {
                let t0 = Instant::now();
                for _ in 0..reps {
                    step_many(&d, &mut a, &us, Some(&ws));
                }
                ta.push(t0.elapsed().as_secs_f64());
                let t0 = Instant::now();
                for _ in 0..reps {
                    // the previous `step_many`: one `Dynamics::step` per row, same chunks
                    b.par_chunks_mut(CHUNK).enumerate().for_each(|(k, c)| {
                        for (j, x) in c.iter_mut().enumerate() {
                            let i = k * CHUNK + j;
                            *x = d.step(x, &us[i], &ws[i]);
                        }
                    });
                }
                tb.push(t0.elapsed().as_secs_f64());
            });
        }
        assert!(
            a.iter().zip(&b).all(|(p, q)| p
                .iter()
                .zip(q.iter())
                .all(|(u, v)| u.to_bits() == v.to_bits())),
            "lanes and scalar steps differ"
        );
        let steps = (n * reps) as f64;
        let (ma, mb) = (median(ta), median(tb));
        println!(
            "N = {n}, {threads} thread(s): step_many {:.1} ns/aircraft-step ({:.2} M/s), scalar loop {:.1} ns ({:.2} M/s), ratio {:.3}",
            ma / steps * 1e9,
            steps / ma / 1e6,
            mb / steps * 1e9,
            steps / mb / 1e6,
            ma / mb
        );
    }
}
