//! Closed-loop batch throughput in one process: `sim::run_batch` (lock-step groups of
//! four, dynamics in lanes) against the per-simulator parallel loop it replaced
//! (`par_iter_mut().map(|s| s.run(..))`), on 1 and 2 threads, alternating the two so both
//! see the same machine load. The fleet is the criterion bench's: N aircraft on a 300 m
//! circle, 3 m/s wind + light gusts (own seed each), flown 1 s (100 steps) further per
//! call, one sample recorded. Prints medians of 11.
//!
//! `cargo run --release -p wingslevel --example closed_loop_batch [N]`
//!
//! `closed_loop_batch N profile K [THREADS]` instead makes K calls of `run_batch` alone,
//! on one thread unless THREADS is given (for callgrind: instructions per aircraft-step
//! are the difference of two K over the difference of their N * 100 * K; for wall time,
//! `time` two K).
//!
//! With `WINGSLEVEL_EXAMPLE_SENSORS=vn200` (or `hobby`) the fleet flies on those sensors
//! and the estimator.

#[path = "../tests/support/simulators.rs"]
#[allow(dead_code)] // the example uses its fleet
mod simulators;
mod support;

use rayon::prelude::*;
use simulators::circle_fleet;
use support::{count_arg, median, ns_per_step, pool, same_bits};
use wingslevel::sensors::SensorSuite;
use wingslevel::sim::{Simulator, run_batch};

/// The fleet of `n`, on the sensors `WINGSLEVEL_EXAMPLE_SENSORS` names (default: ideal).
fn fleet(n: usize) -> Vec<Simulator> {
    let mut f = circle_fleet(n);
    if let Ok(name) = std::env::var("WINGSLEVEL_EXAMPLE_SENSORS") {
        let suite = SensorSuite::preset(&name).expect("a sensor preset");
        for s in &mut f {
            s.set_sensors(suite).expect("sensors");
        }
    }
    f
}

fn main() {
    let n = count_arg(1, 1024);
    if std::env::args().nth(2).as_deref() == Some("profile") {
        let k = count_arg(3, 1);
        let pool = pool(count_arg(4, 1));
        let mut a = fleet(n);
        pool.install(|| {
            for _ in 0..k {
                let r = run_batch(&mut a, 1.0, false, 100);
                assert!(r.iter().all(Result::is_ok));
            }
        });
        return;
    }
    for threads in [1usize, 2] {
        let pool = pool(threads);
        let (mut a, mut b) = (fleet(n), fleet(n));
        let (mut ta, mut tb) = (Vec::new(), Vec::new());
        for _ in 0..11 {
            pool.install(|| {
                let (mut ra, mut rb) = (Vec::new(), Vec::new());
                ta.push(ns_per_step(n * 100, || {
                    ra = run_batch(&mut a, 1.0, false, 100);
                }));
                tb.push(ns_per_step(n * 100, || {
                    rb = b.par_iter_mut().map(|s| s.run(1.0, false, 100)).collect();
                }));
                for (p, q) in ra.iter().zip(&rb) {
                    let (p, q) = (&p.as_ref().unwrap().0, &q.as_ref().unwrap().0);
                    assert!(
                        same_bits(&p.state, &q.state),
                        "lock-step and single runs differ"
                    );
                }
            });
        }
        let (ma, mb) = (median(ta), median(tb));
        println!(
            "N = {n}, {threads} thread(s): run_batch {ma:.0} ns/aircraft-step ({:.2} M/s), per-simulator loop {mb:.0} ns ({:.2} M/s), ratio {:.3}",
            1e3 / ma,
            1e3 / mb,
            ma / mb
        );
    }
}
