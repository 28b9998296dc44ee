//! Closed-loop batch throughput in one process: `sim::run_batch` (lock-step groups of
//! four, dynamics in lanes) against the per-simulator parallel loop it replaced
//! (`par_iter_mut().map(|s| s.run(..))`), on 1 and 2 threads, alternating the two so both
//! see the same machine load. The fleet is the criterion bench's: N aircraft on a 300 m
//! circle, 3 m/s wind + light gusts (own seed each), flown 1 s (100 steps) further per
//! call, one sample recorded. Prints medians of 11.
//!
//! `cargo run --release -p wingslevel --example closed_loop_batch [N]`
//!
//! `closed_loop_batch N profile K` instead makes K calls of `run_batch` alone on one
//! thread (for callgrind: instructions per aircraft-step are the difference of two K
//! over the difference of their N * 100 * K).

use nalgebra::{Vector2, Vector3};
use rayon::prelude::*;
use std::time::Instant;
use wingslevel::autopilot::{Autopilot, AutopilotConfig};
use wingslevel::design::DesignSpec;
use wingslevel::guidance::plans::{Circle, Direction};
use wingslevel::guidance::{Follower, PathManager};
use wingslevel::sim::{Simulator, run_batch};
use wingslevel::state;
use wingslevel::wind::{GustIntensity, WindModel};
use wingslevel::{AircraftParams, Dynamics};

fn fleet(n: usize) -> Vec<Simulator> {
    let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let ap = Autopilot::design(&d, 25.0, &DesignSpec::default(), AutopilotConfig::ratc()).unwrap();
    let plan = Circle {
        center: Vector2::new(0.0, 0.0),
        radius_m: 300.0,
        direction: Direction::Clockwise,
        turns: None,
        altitude_m: 150.0,
        airspeed_mps: 25.0,
    }
    .plan()
    .unwrap();
    let wind =
        WindModel::from_table(Vector3::new(0.0, 3.0, 0.0), GustIntensity::Light, 150.0, 0).unwrap();
    let proto = Simulator::new(
        d,
        ap,
        PathManager::new(&plan).unwrap(),
        Follower::default(),
        wind,
        0,
    )
    .unwrap();
    (0..n)
        .map(|i| {
            let mut s = proto.clone();
            let mut x = *proto.state();
            x[state::PN] += (i % 7) as f64;
            x[state::V] = 0.1 * ((i % 17) as f64 - 8.0);
            s.reset(i as u64, Some(x)).unwrap();
            s
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(1024);
    if std::env::args().nth(2).as_deref() == Some("profile") {
        let k: usize = std::env::args()
            .nth(3)
            .map(|a| a.parse().unwrap())
            .unwrap_or(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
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
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (mut a, mut b) = (fleet(n), fleet(n));
        let (mut ta, mut tb) = (Vec::new(), Vec::new());
        for _ in 0..11 {
            pool.install(|| {
                let t0 = Instant::now();
                let ra = run_batch(&mut a, 1.0, false, 100);
                ta.push(t0.elapsed().as_secs_f64());
                let t0 = Instant::now();
                let rb: Vec<_> = b.par_iter_mut().map(|s| s.run(1.0, false, 100)).collect();
                tb.push(t0.elapsed().as_secs_f64());
                for (p, q) in ra.iter().zip(&rb) {
                    let (p, q) = (&p.as_ref().unwrap().0, &q.as_ref().unwrap().0);
                    assert!(
                        p.state
                            .iter()
                            .zip(&q.state)
                            .all(|(u, v)| u.to_bits() == v.to_bits()),
                        "lock-step and single runs differ"
                    );
                }
            });
        }
        let steps = (n * 100) as f64;
        let (ma, mb) = (median(ta), median(tb));
        println!(
            "N = {n}, {threads} thread(s): run_batch {:.0} ns/aircraft-step ({:.2} M/s), per-simulator loop {:.0} ns ({:.2} M/s), ratio {:.3}",
            ma / steps * 1e9,
            steps / ma / 1e6,
            mb / steps * 1e9,
            steps / mb / 1e6,
            ma / mb
        );
    }
}
