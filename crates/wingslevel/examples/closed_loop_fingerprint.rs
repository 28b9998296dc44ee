//! Fingerprint of closed-loop histories (the FNV-1a hash of every recorded bit) of the
//! flights `tests/fingerprint.rs` asserts (the same set, from
//! `tests/support/fingerprint_flights.rs` and `simulators.rs`; `TOTAL` is its `EXPECTED_TOTAL`), plus a timing
//! of a 10-minute flight. Used to check that optimisations change no bit, and as a small
//! binary to profile (`valgrind --tool=callgrind`).
//!
//! `cargo run --release -p wingslevel --example closed_loop_fingerprint [seconds [profile | profile-gusty]]`

#[path = "../tests/support/mod.rs"]
mod flights;

use flights::fingerprint_flights::{Fnv1a64, cases, hash_history};
use flights::simulators::{circle_plan, light_gusts, sim};
use std::time::Instant;
use wingslevel::autopilot::AutopilotConfig;
use wingslevel::wind::WindModel;

fn main() {
    let secs: f64 = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(0.0);
    let mode = std::env::args().nth(2);
    if let Some(mode @ ("profile" | "profile-gusty")) = mode.as_deref() {
        // one flight only, for callgrind: calm, or 3 m/s from the west + light gusts
        let wind = if mode == "profile" {
            WindModel::calm()
        } else {
            light_gusts(1)
        };
        let mut s = sim(AutopilotConfig::ratc(), &circle_plan(None), wind, 0);
        let (h, _) = s.run(secs, true, 1).unwrap();
        println!("{} samples", h.len());
        return;
    }
    let cases = cases();
    let mut total = Fnv1a64::new();
    for (name, mut s, dur) in cases {
        let mut hs = Fnv1a64::new();
        for rec in [1usize, 7] {
            s.reset(5, None).unwrap();
            let (h, end) = s.run(dur, true, rec).unwrap();
            hash_history(&h, &mut hs);
            hash_history(&h, &mut total);
            if rec == 1 {
                print!("{name:24} n={:6} end={end:?} ", h.len());
            }
        }
        println!("{:016x}", hs.finish());
    }
    println!("TOTAL {:016x}", total.finish());
    if secs > 0.0 {
        // Best of 7, alternating every-step recording and one sample a second, so that
        // the recording's share is measured in the same run.
        let mut s = sim(
            AutopilotConfig::ratc(),
            &circle_plan(None),
            WindModel::calm(),
            0,
        );
        let mut best = [f64::INFINITY; 2];
        for _ in 0..7 {
            for (b, rec) in best.iter_mut().zip([1usize, 100]) {
                s.reset(0, None).unwrap();
                let t0 = Instant::now();
                let (h, _) = s.run(secs, true, rec).unwrap();
                let el = t0.elapsed().as_secs_f64();
                std::hint::black_box(&h);
                *b = b.min(el);
            }
        }
        let n = (secs / 0.01).round();
        for (b, rec) in best.iter().zip([1, 100]) {
            println!(
                "ratc circle calm {secs} s, record_every {rec}: best {:.2} ms, {:.0} ns/step",
                b * 1e3,
                b / n * 1e9
            );
        }
    }
}
