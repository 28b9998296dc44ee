//! Fingerprint of closed-loop histories (a hash of every recorded bit) for a set of
//! flights covering the code paths of `Simulator::step` (AOTC / RATC / blended, yaw damper
//! and sideslip hold, slewing, calm / steady / gusty wind, lines, fillets, orbits), plus a
//! timing of a 10-minute flight. Used to check that optimisations change no bit, and as a
//! small binary to profile (`valgrind --tool=callgrind`).
//!
//! `cargo run --release -p wingslevel --example closed_loop_fingerprint [seconds [profile | profile-gusty]]`

use nalgebra::{Vector2, Vector3};
use std::hash::Hasher;
use std::time::Instant;
use wingslevel::autopilot::{AotcRudder, Autopilot, AutopilotConfig, SlewConfig};
use wingslevel::design::DesignSpec;
use wingslevel::guidance::plans::{Circle, Direction, FigureEight, Rectangle};
use wingslevel::guidance::{Follower, PathManager, Plan};
use wingslevel::sim::{History, Simulator};
use wingslevel::wind::{GustIntensity, WindModel};
use wingslevel::{AircraftParams, Dynamics};

fn sim(cfg: AutopilotConfig, plan: &Plan, wind: WindModel, seed: u64) -> Simulator {
    let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let ap = Autopilot::design(&d, 25.0, &DesignSpec::default(), cfg).unwrap();
    Simulator::new(
        d,
        ap,
        PathManager::new(plan).unwrap(),
        Follower::default(),
        wind,
        seed,
    )
    .unwrap()
}

fn hash_history(h: &History, s: &mut std::collections::hash_map::DefaultHasher) {
    for col in [
        &h.t,
        &h.state,
        &h.inputs,
        &h.euler,
        &h.va,
        &h.alpha,
        &h.beta,
        &h.chi,
        &h.commands,
        &h.lateral_error,
        &h.wind_ned,
    ] {
        s.write_usize(col.len());
        for v in col.iter() {
            s.write_u64(v.to_bits());
        }
    }
    for v in &h.segment {
        s.write_u32(*v);
    }
    s.write(&h.kind);
}

fn circle_plan(turns: Option<f64>) -> Plan {
    Circle {
        center: Vector2::new(0.0, 0.0),
        radius_m: 300.0,
        direction: Direction::Clockwise,
        turns,
        altitude_m: 150.0,
        airspeed_mps: 25.0,
    }
    .plan()
    .unwrap()
}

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
            WindModel::from_table(Vector3::new(0.0, 3.0, 0.0), GustIntensity::Light, 150.0, 1)
                .unwrap()
        };
        let mut s = sim(AutopilotConfig::ratc(), &circle_plan(None), wind, 0);
        let (h, _) = s.run(secs, true, 1).unwrap();
        println!("{} samples", h.len());
        return;
    }
    let c = Vector2::new(0.0, 0.0);
    let eight = FigureEight {
        center: c,
        side_m: 500.0,
        fillet_radius_m: 120.0,
        altitude_m: 150.0,
        airspeed_mps: 25.0,
        repeat: false,
    }
    .plan()
    .unwrap();
    let circle = circle_plan;
    let rect = Rectangle {
        center: c,
        length_m: 800.0,
        width_m: 400.0,
        heading_rad: 0.3,
        direction: Direction::CounterClockwise,
        fillet_radius_m: 120.0,
        altitude_m: 150.0,
        airspeed_mps: 25.0,
        repeat: true,
    }
    .plan()
    .unwrap();
    let gusty = |seed| {
        WindModel::from_table(
            Vector3::new(0.0, 3.0, 0.0),
            GustIntensity::Light,
            150.0,
            seed,
        )
        .unwrap()
    };
    let steady = WindModel::steady(Vector3::new(1.0, -2.0, 0.0)).unwrap();
    let mut slew = AutopilotConfig::ratc();
    slew.slew = Some(SlewConfig::new(0.3, 0.5).unwrap());
    let mut aotc_beta = AutopilotConfig::aotc();
    aotc_beta.aotc_rudder = AotcRudder::SideslipHold;
    let cases: Vec<(&str, Simulator, f64)> = vec![
        (
            "ratc circle calm",
            sim(AutopilotConfig::ratc(), &circle(None), WindModel::calm(), 0),
            120.0,
        ),
        (
            "aotc eight gusty",
            sim(AutopilotConfig::aotc(), &eight, gusty(7), 7),
            400.0,
        ),
        (
            "ratc eight gusty",
            sim(AutopilotConfig::ratc(), &eight, gusty(3), 3),
            400.0,
        ),
        (
            "ratc slew rect gusty",
            sim(slew, &rect, gusty(11), 11),
            200.0,
        ),
        (
            "aotc-beta rect steady",
            sim(aotc_beta, &rect, steady.clone(), 0),
            200.0,
        ),
        (
            "blend circle2 steady",
            sim(
                AutopilotConfig::blended(0.5).unwrap(),
                &circle(Some(2.0)),
                steady,
                0,
            ),
            400.0,
        ),
    ];
    let mut total = std::collections::hash_map::DefaultHasher::new();
    for (name, mut s, dur) in cases {
        let mut hs = std::collections::hash_map::DefaultHasher::new();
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
        let mut s = sim(AutopilotConfig::ratc(), &circle(None), WindModel::calm(), 0);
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
