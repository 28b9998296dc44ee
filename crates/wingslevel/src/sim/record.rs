//! The record of one closed-loop step ([`StepRecord`]) and the segment-kind codes it carries.

use crate::guidance::SegmentKind;
use crate::sensing::EstRecord;
use crate::state::{Inputs, State};
use nalgebra::Vector3;

/// The names of the segment kinds, indexed by [`kind_code`].
pub const KIND_NAMES: [&str; 3] = ["line", "fillet", "orbit"];

/// Numeric code of a segment kind in recorded histories: line 0, fillet 1, orbit 2
/// ([`KIND_NAMES`]).
pub fn kind_code(k: SegmentKind) -> u8 {
    match k {
        SegmentKind::Line => 0,
        SegmentKind::Fillet => 1,
        SegmentKind::Orbit => 2,
    }
}

/// Everything known after one closed-loop step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord {
    /// Time at the end of the step, s.
    pub t: f64,
    /// State at the end of the step.
    pub state: State,
    /// Inputs applied during the step.
    pub inputs: Inputs,
    /// Euler angles (phi, theta, psi) at the end of the step, rad.
    pub euler: [f64; 3],
    /// Airspeed, m/s.
    pub va: f64,
    /// Angle of attack, rad.
    pub alpha: f64,
    /// Sideslip, rad.
    pub beta: f64,
    /// Course over ground, rad.
    pub chi: f64,
    /// Course command after slewing, rad.
    pub chi_c: f64,
    /// Bank command, rad.
    pub phi_c: f64,
    /// Heading command of the rudder loop, rad.
    pub psi_c: f64,
    /// Pitch command, rad.
    pub theta_c: f64,
    /// Altitude command, m.
    pub h_c: f64,
    /// Airspeed command, m/s.
    pub va_c: f64,
    /// Active segment index.
    pub segment: usize,
    /// Active segment kind code ([`kind_code`]).
    pub kind: u8,
    /// Lateral error from the active segment, right-positive, m.
    pub lateral_error: f64,
    /// Wind applied during the step, NED, m/s.
    pub wind_ned: Vector3<f64>,
    /// The estimate at the end of the step (`None` without sensors).
    pub est: Option<EstRecord>,
}
