//! The column store of a flight ([`History`], with the estimated columns [`EstHistory`]).

use super::record::StepRecord;
use crate::sensing::EstRecord;

/// Column store of a flight.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    /// Time, s.
    pub t: Vec<f64>,
    /// States, 13 per sample, row-major.
    pub state: Vec<f64>,
    /// Inputs, 4 per sample.
    pub inputs: Vec<f64>,
    /// Euler angles, 3 per sample.
    pub euler: Vec<f64>,
    /// Airspeed.
    pub va: Vec<f64>,
    /// Angle of attack.
    pub alpha: Vec<f64>,
    /// Sideslip.
    pub beta: Vec<f64>,
    /// Course.
    pub chi: Vec<f64>,
    /// Commands: chi_c, phi_c, psi_c, theta_c, h_c, va_c (6 per sample).
    pub commands: Vec<f64>,
    /// Active segment index.
    pub segment: Vec<u32>,
    /// Active segment kind code.
    pub kind: Vec<u8>,
    /// Lateral error, right-positive, m.
    pub lateral_error: Vec<f64>,
    /// Wind, NED, 3 per sample.
    pub wind_ned: Vec<f64>,
    /// Estimated state columns (empty without sensors).
    pub est: EstHistory,
}

/// The estimated columns of a flight with sensors (every column empty without).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EstHistory {
    /// Estimated Euler angles, 3 per sample, rad.
    pub euler: Vec<f64>,
    /// Estimated course, rad.
    pub chi: Vec<f64>,
    /// Estimated position NED, 3 per sample, m.
    pub position: Vec<f64>,
    /// Measured airspeed, m/s.
    pub va: Vec<f64>,
    /// Estimated sideslip (estimated air-relative velocity), rad.
    pub beta: Vec<f64>,
    /// The paper's sideslip estimate, GPS course minus estimated heading, rad.
    pub beta_gps: Vec<f64>,
    /// Lateral error of the estimated position, right-positive, m.
    pub lateral_error: Vec<f64>,
}

impl EstHistory {
    /// Empty, with room for `n` samples in every column.
    pub fn with_capacity(n: usize) -> Self {
        EstHistory {
            euler: Vec::with_capacity(3 * n),
            chi: Vec::with_capacity(n),
            position: Vec::with_capacity(3 * n),
            va: Vec::with_capacity(n),
            beta: Vec::with_capacity(n),
            beta_gps: Vec::with_capacity(n),
            lateral_error: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, e: &EstRecord) {
        self.euler.extend_from_slice(&e.euler);
        self.chi.push(e.chi);
        self.position.extend_from_slice(&e.pos);
        self.va.push(e.va);
        self.beta.push(e.beta);
        self.beta_gps.push(e.beta_gps);
        self.lateral_error.push(e.lateral_error);
    }

    /// Room for `n` more samples in every column, or `false` if the memory cannot be had.
    fn try_reserve(&mut self, n: usize) -> bool {
        self.euler.try_reserve(3 * n).is_ok()
            && self.chi.try_reserve(n).is_ok()
            && self.position.try_reserve(3 * n).is_ok()
            && self.va.try_reserve(n).is_ok()
            && self.beta.try_reserve(n).is_ok()
            && self.beta_gps.try_reserve(n).is_ok()
            && self.lateral_error.try_reserve(n).is_ok()
    }

    fn append(&mut self, o: EstHistory) {
        self.euler.extend_from_slice(&o.euler);
        self.chi.extend_from_slice(&o.chi);
        self.position.extend_from_slice(&o.position);
        self.va.extend_from_slice(&o.va);
        self.beta.extend_from_slice(&o.beta);
        self.beta_gps.extend_from_slice(&o.beta_gps);
        self.lateral_error.extend_from_slice(&o.lateral_error);
    }
}

/// Names of the command columns.
pub const COMMAND_NAMES: [&str; 6] = ["chi_c", "phi_c", "psi_c", "theta_c", "h_c", "va_c"];

impl History {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether empty.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The paper's sideslip estimate, GPS course minus IMU heading wrapped to (-pi, pi],
    /// of every sample: [`EstHistory::beta_gps`] with sensors; without, what ideal sensors
    /// give, the true course minus the true heading (the same `wrap_pi(chi - psi)`).
    pub fn beta_est(&self) -> Vec<f64> {
        if self.est.beta_gps.len() == self.len() {
            return self.est.beta_gps.clone();
        }
        self.chi
            .iter()
            .zip(self.euler.chunks_exact(3))
            .map(|(chi, e)| crate::state::wrap_pi(chi - e[2]))
            .collect()
    }

    /// Empty, with room for `n` samples in every column.
    pub fn with_capacity(n: usize) -> Self {
        History {
            t: Vec::with_capacity(n),
            state: Vec::with_capacity(13 * n),
            inputs: Vec::with_capacity(4 * n),
            euler: Vec::with_capacity(3 * n),
            va: Vec::with_capacity(n),
            alpha: Vec::with_capacity(n),
            beta: Vec::with_capacity(n),
            chi: Vec::with_capacity(n),
            commands: Vec::with_capacity(6 * n),
            segment: Vec::with_capacity(n),
            kind: Vec::with_capacity(n),
            lateral_error: Vec::with_capacity(n),
            wind_ned: Vec::with_capacity(3 * n),
            est: EstHistory::default(),
        }
    }

    /// Empty, with room for `n` samples in every column, the estimated ones ([`EstHistory`])
    /// included: the history of a flight on sensors.
    pub fn with_estimates(n: usize) -> Self {
        History {
            est: EstHistory::with_capacity(n),
            ..History::with_capacity(n)
        }
    }

    /// The spare capacity of every column (reserved, not yet written), as (address, bytes):
    /// what [`super::prefault`] maps in ahead of the recording.
    pub(super) fn spare_regions(&self) -> Vec<(usize, usize)> {
        fn spare<T>(v: &Vec<T>) -> (usize, usize) {
            let size = std::mem::size_of::<T>();
            (
                v.as_ptr() as usize + v.len() * size,
                (v.capacity() - v.len()) * size,
            )
        }
        vec![
            spare(&self.t),
            spare(&self.state),
            spare(&self.inputs),
            spare(&self.euler),
            spare(&self.va),
            spare(&self.alpha),
            spare(&self.beta),
            spare(&self.chi),
            spare(&self.commands),
            spare(&self.segment),
            spare(&self.kind),
            spare(&self.lateral_error),
            spare(&self.wind_ned),
            spare(&self.est.euler),
            spare(&self.est.chi),
            spare(&self.est.position),
            spare(&self.est.va),
            spare(&self.est.beta),
            spare(&self.est.beta_gps),
            spare(&self.est.lateral_error),
        ]
    }

    /// Append the samples of `other` after those of `self` (column by column).
    pub fn append(&mut self, other: History) {
        self.t.extend_from_slice(&other.t);
        self.state.extend_from_slice(&other.state);
        self.inputs.extend_from_slice(&other.inputs);
        self.euler.extend_from_slice(&other.euler);
        self.va.extend_from_slice(&other.va);
        self.alpha.extend_from_slice(&other.alpha);
        self.beta.extend_from_slice(&other.beta);
        self.chi.extend_from_slice(&other.chi);
        self.commands.extend_from_slice(&other.commands);
        self.segment.extend_from_slice(&other.segment);
        self.kind.extend_from_slice(&other.kind);
        self.lateral_error.extend_from_slice(&other.lateral_error);
        self.wind_ned.extend_from_slice(&other.wind_ned);
        self.est.append(other.est);
    }

    /// Make room for at least one more sample in every column (doubling; the estimated
    /// ones too when they were reserved), or `false` if the memory cannot be had (instead
    /// of aborting the process).
    pub(super) fn try_grow(&mut self) -> bool {
        let n = self.t.len().max(16);
        self.t.try_reserve(n).is_ok()
            && self.state.try_reserve(13 * n).is_ok()
            && self.inputs.try_reserve(4 * n).is_ok()
            && self.euler.try_reserve(3 * n).is_ok()
            && self.va.try_reserve(n).is_ok()
            && self.alpha.try_reserve(n).is_ok()
            && self.beta.try_reserve(n).is_ok()
            && self.chi.try_reserve(n).is_ok()
            && self.commands.try_reserve(6 * n).is_ok()
            && self.segment.try_reserve(n).is_ok()
            && self.kind.try_reserve(n).is_ok()
            && self.lateral_error.try_reserve(n).is_ok()
            && self.wind_ned.try_reserve(3 * n).is_ok()
            && (self.est.chi.capacity() == 0 || self.est.try_reserve(n))
    }

    pub(super) fn push(&mut self, r: &StepRecord) {
        self.t.push(r.t);
        self.state.extend_from_slice(r.state.as_slice());
        self.inputs.extend_from_slice(&r.inputs.to_array());
        self.euler.extend_from_slice(&r.euler);
        self.va.push(r.va);
        self.alpha.push(r.alpha);
        self.beta.push(r.beta);
        self.chi.push(r.chi);
        self.commands
            .extend_from_slice(&[r.chi_c, r.phi_c, r.psi_c, r.theta_c, r.h_c, r.va_c]);
        self.segment.push(r.segment as u32);
        self.kind.push(r.kind);
        self.lateral_error.push(r.lateral_error);
        self.wind_ned.extend_from_slice(r.wind_ned.as_slice());
        if let Some(e) = &r.est {
            self.est.push(e);
        }
    }
}

/// Bytes one recorded sample takes in a [`History`].
pub const SAMPLE_BYTES: usize = 8 * (1 + 13 + 4 + 3 + 4 + 6 + 1 + 3) + 4 + 1;

/// Bytes one recorded sample adds in the estimated columns ([`EstHistory`]) of a flight
/// on sensors.
pub const EST_SAMPLE_BYTES: usize = 8 * (3 + 1 + 3 + 1 + 1 + 1 + 1);
