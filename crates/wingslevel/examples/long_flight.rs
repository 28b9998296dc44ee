//! One simulator flown for a long time with every step recorded, as `Simulator.run(600)`
//! does from Python (issue 11's 10-minute-flight aim): RATC on the endless 300 m circle,
//! no wind. Prints the median of 11 flights in ms and ns per step.
//!
//! `cargo run --release -p wingslevel --example long_flight [SECONDS]`
//!
//! `long_flight SECONDS profile K` instead makes K flights and prints nothing (for
//! callgrind: instructions per step are the difference of two K over the difference of
//! their step counts).

#[path = "../tests/support/simulators.rs"]
#[allow(dead_code)] // the example uses one of its simulators
mod simulators;
mod support;

use simulators::{circle_plan, sim};
use support::{count_arg, median};
use wingslevel::autopilot::AutopilotConfig;
use wingslevel::wind::WindModel;

fn main() {
    let seconds = count_arg(1, 600) as f64;
    let mut s = sim(
        AutopilotConfig::ratc(),
        &circle_plan(None),
        WindModel::calm(),
        0,
    );
    let steps = (seconds / s.dynamics().dt()).round() as usize;
    let mut fly = || {
        s.reset(0, None).unwrap();
        let (h, _) = s.run(seconds, false, 1).unwrap();
        assert_eq!(h.len(), steps);
    };
    if std::env::args().nth(2).as_deref() == Some("profile") {
        for _ in 0..count_arg(3, 1) {
            fly();
        }
        return;
    }
    let times: Vec<f64> = (0..11)
        .map(|_| {
            let t0 = std::time::Instant::now();
            fly();
            t0.elapsed().as_secs_f64()
        })
        .collect();
    let t = median(times);
    println!(
        "{seconds} s flight ({steps} steps, every one recorded): {:.2} ms, {:.0} ns/step",
        t * 1e3,
        t * 1e9 / steps as f64
    );
}
