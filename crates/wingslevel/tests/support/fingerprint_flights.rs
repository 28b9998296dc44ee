//! The flights of the closed-loop fingerprint (shared by `tests/fingerprint.rs`, which
//! asserts it, and `examples/closed_loop_fingerprint.rs`, which prints it and times a
//! flight; the simulators are `simulators.rs`'s): a fixed set covering the code paths of the closed-loop step (AOTC / RATC /
//! blended, sideslip hold, slewing, calm / steady / gusty wind, lines, fillets, orbits),
//! and the FNV-1a hash of every recorded bit of their histories.
//!
//! FNV-1a is written out (offset basis 0xcbf29ce484222325, prime 0x100000001b3, over
//! little-endian bytes), so the value does not depend on the Rust version.

use super::simulators::{circle_plan, light_gusts, sim};
use nalgebra::Vector3;
use wingslevel::autopilot::{AotcRudder, AutopilotConfig, SlewConfig};
use wingslevel::guidance::plans::{Direction, FigureEight, Rectangle};
use wingslevel::sim::{History, Simulator};
use wingslevel::wind::WindModel;

/// FNV-1a, 64 bit.
pub struct Fnv1a64(u64);

impl Fnv1a64 {
    pub fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    pub fn write_bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    pub fn write_u64(&mut self, v: u64) {
        self.write_bytes(&v.to_le_bytes());
    }
    pub fn finish(&self) -> u64 {
        self.0
    }
}

pub fn hash_history(h: &History, s: &mut Fnv1a64) {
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
        s.write_u64(col.len() as u64);
        for v in col.iter() {
            s.write_u64(v.to_bits());
        }
    }
    for v in &h.segment {
        s.write_bytes(&v.to_le_bytes());
    }
    s.write_bytes(&h.kind);
}

/// The flights: (name, simulator, duration s), each flown to its plan's end or duration.
pub fn cases() -> Vec<(&'static str, Simulator, f64)> {
    let eight = FigureEight::default().plan().unwrap();
    let circle = circle_plan;
    let rect = Rectangle {
        heading_rad: 0.3,
        direction: Direction::CounterClockwise,
        repeat: true,
        ..Rectangle::default()
    }
    .plan()
    .unwrap();
    let gusty = light_gusts;
    let steady = WindModel::steady(Vector3::new(1.0, -2.0, 0.0)).unwrap();
    let mut slew = AutopilotConfig::ratc();
    slew.slew = Some(SlewConfig::new(0.3, 0.5).unwrap());
    let mut aotc_beta = AutopilotConfig::aotc();
    aotc_beta.aotc_rudder = AotcRudder::SideslipHold;
    vec![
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
    ]
}
