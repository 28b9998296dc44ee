//! Open-loop batch throughput in one process: `batch::step_many` (four aircraft per lane
//! group) against the plain loop of `Dynamics::step` it replaced, on 1 and 2 threads,
//! alternating the two so that both see the same machine load. Prints medians of 15.
//!
//! `cargo run --release -p wingslevel --example batch_steps [N]`

mod support;

use rayon::prelude::*;
use support::{
    count_arg, median, ns_per_step, open_loop_fleet, pool, same_states, trimmed_aerosonde,
};
use wingslevel::batch::{CHUNK, step_many};

fn main() {
    let n = count_arg(1, 4096);
    let (d, t) = trimmed_aerosonde();
    let (xs, us, ws) = open_loop_fleet(&t, n);
    let reps = (400_000 / n).max(1);
    for threads in [1usize, 2] {
        let pool = pool(threads);
        let (mut a, mut b) = (xs.clone(), xs.clone());
        let (mut ta, mut tb) = (Vec::new(), Vec::new());
        for _ in 0..15 {
            pool.install(|| {
                ta.push(ns_per_step(n * reps, || {
                    for _ in 0..reps {
                        step_many(&d, &mut a, &us, Some(&ws));
                    }
                }));
                tb.push(ns_per_step(n * reps, || {
                    for _ in 0..reps {
                        // the previous `step_many`: one `Dynamics::step` per row, same chunks
                        b.par_chunks_mut(CHUNK).enumerate().for_each(|(k, c)| {
                            for (j, x) in c.iter_mut().enumerate() {
                                let i = k * CHUNK + j;
                                *x = d.step(x, &us[i], &ws[i]);
                            }
                        });
                    }
                }));
            });
        }
        assert!(same_states(&a, &b), "lanes and scalar steps differ");
        let (ma, mb) = (median(ta), median(tb));
        println!(
            "N = {n}, {threads} thread(s): step_many {ma:.1} ns/aircraft-step ({:.2} M/s), scalar loop {mb:.1} ns ({:.2} M/s), ratio {:.3}",
            1e3 / ma,
            1e3 / mb,
            ma / mb
        );
    }
}
