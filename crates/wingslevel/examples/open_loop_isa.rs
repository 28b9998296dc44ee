//! Open-loop speed per instruction-set level, in one process: `batch::step_many_on` on
//! every level this processor has (one thread), and one `Dynamics::step` (latency of a
//! single aircraft), alternating so that all see the same machine load. Prints medians of
//! 15 runs, in ns per aircraft-step, and the ratios to the SSE2 baseline.
//!
//! `cargo run --release -p wingslevel --example open_loop_isa [N]`

mod support;

use support::{
    count_arg, median, ns_per_step, open_loop_fleet, pool, same_states, trimmed_aerosonde,
};
use wingslevel::batch::step_many_on;
use wingslevel::lane::isa::Isa;
use wingslevel::state::State;

fn main() {
    let n = count_arg(1, 4096);
    let (d, t) = trimmed_aerosonde();
    let (xs, us, ws) = open_loop_fleet(&t, n);
    let reps = (400_000 / n).max(1);
    let levels = Isa::available();
    let pool = pool(1);
    let mut bufs: Vec<Vec<State>> = levels.iter().map(|_| xs.clone()).collect();
    let mut times: Vec<Vec<f64>> = levels.iter().map(|_| Vec::new()).collect();
    let mut single = Vec::new();
    let mut x1 = t.state;
    let steps1 = 200_000;
    for _ in 0..15 {
        pool.install(|| {
            for (k, &level) in levels.iter().enumerate() {
                times[k].push(ns_per_step(reps * n, || {
                    for _ in 0..reps {
                        step_many_on(level, &d, &mut bufs[k], &us, Some(&ws));
                    }
                }));
            }
        });
        single.push(ns_per_step(steps1, || {
            for _ in 0..steps1 {
                x1 = d.step(std::hint::black_box(&x1), &t.inputs, &ws[0]);
            }
        }));
    }
    // All levels flew the same fleet: same bits.
    for b in &bufs[1..] {
        assert!(same_states(b, &bufs[0]));
    }
    let base = median(times[0].clone());
    println!("N = {n}, one thread, medians of 15 (ns per aircraft-step):");
    for (k, level) in levels.iter().enumerate() {
        let m = median(times[k].clone());
        println!(
            "  step_many_on({:>6}): {m:7.1} ns  ({:.2} M steps/s, {:.2}x of sse2)",
            level.name(),
            1e3 / m,
            base / m
        );
    }
    println!(
        "  Dynamics::step (one aircraft, latency): {:7.1} ns",
        median(single)
    );
}
