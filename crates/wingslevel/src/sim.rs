//! The closed-loop simulator: path manager -> path follower -> (slew) -> autopilot ->
//! wind -> RK4 -> errors, all in Rust, with time histories recorded as columns.

use crate::autopilot::{Autopilot, Measured};
use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::guidance::{Follower, PathManager, SegmentKind, lateral_error};
use crate::state::{self, Inputs, State};
use crate::trim::trim;
use crate::wind::WindModel;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Numeric code of a segment kind in recorded histories: line 0, fillet 1, orbit 2.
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
}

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

    fn with_capacity(n: usize) -> Self {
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
        }
    }

    fn push(&mut self, r: &StepRecord) {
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
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunEnd {
    /// The requested duration elapsed.
    Duration,
    /// The plan was flown to its end.
    PlanFinished,
}

/// A closed-loop simulation of one aircraft.
#[derive(Debug, Clone)]
pub struct Simulator {
    dynamics: Dynamics,
    autopilot: Autopilot,
    manager: PathManager,
    follower: Follower,
    wind: WindModel,
    seed: u64,
    x: State,
    t: f64,
    last: Option<StepRecord>,
}

impl Simulator {
    /// A simulator starting on the plan's first segment at trim (straight and level at the
    /// plan's airspeed, heading along the path).
    pub fn new(
        dynamics: Dynamics,
        autopilot: Autopilot,
        manager: PathManager,
        follower: Follower,
        wind: WindModel,
        seed: u64,
    ) -> Result<Self> {
        follower.validate()?;
        let x0 = start_state(&dynamics, &manager)?;
        let mut s = Simulator {
            dynamics,
            autopilot,
            manager,
            follower,
            wind,
            seed,
            x: x0,
            t: 0.0,
            last: None,
        };
        s.reset(seed, None)?;
        Ok(s)
    }

    /// Restart: plan, autopilot and wind reset, gusts reseeded, state at the plan start
    /// (or `state` if given).
    pub fn reset(&mut self, seed: u64, state: Option<State>) -> Result<()> {
        self.seed = seed;
        self.manager.reset();
        self.autopilot.reset();
        self.wind.reset(seed);
        self.x = match state {
            Some(x) => {
                state::validate_state(&x)?;
                x
            }
            None => start_state(&self.dynamics, &self.manager)?,
        };
        self.t = 0.0;
        self.last = None;
        Ok(())
    }

    /// Current state.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The path manager.
    pub fn manager(&self) -> &PathManager {
        &self.manager
    }

    /// The autopilot.
    pub fn autopilot(&self) -> &Autopilot {
        &self.autopilot
    }

    /// The dynamics.
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// The most recent step's record.
    pub fn last(&self) -> Option<&StepRecord> {
        self.last.as_ref()
    }

    /// One closed-loop step of `dt`. `override_inputs` replaces (all of) the autopilot's
    /// inputs when given (for agents acting on the surfaces).
    pub fn step_with(
        &mut self,
        override_inputs: Option<&dyn Fn(&Inputs) -> Inputs>,
    ) -> Result<StepRecord> {
        let dt = self.dynamics.dt();
        let pos = Vector3::new(self.x[state::PN], self.x[state::PE], self.x[state::PD]);
        let cmd = self.manager.update(&pos);
        let r_bi = state::rotation_body_to_ned(&self.x);
        let air_prev = self.dynamics.air_data(&self.x, &self.wind.steady_ned);
        let wind = self.wind.sample(&r_bi, air_prev.va, dt);
        let air = self.dynamics.air_data(&self.x, &wind);
        let m = Measured::from_state(&self.x, &air);
        let chi_c = self.follower.course_command(&cmd, &pos, m.chi);
        let out = self.autopilot.update(chi_c, cmd.h_c, cmd.va_c, &m, dt);
        let inputs = match override_inputs {
            Some(f) => f(&out.inputs),
            None => out.inputs,
        };
        let next = self.dynamics.step(&self.x, &inputs, &wind);
        self.t += dt;
        if !next.iter().all(|v| v.is_finite()) {
            return Err(Error::Diverged {
                time_s: self.t,
                reason: "non-finite state".into(),
            });
        }
        self.x = next;
        let air1 = self.dynamics.air_data(&self.x, &wind);
        let m1 = Measured::from_state(&self.x, &air1);
        let pos1 = Vector3::new(self.x[state::PN], self.x[state::PE], self.x[state::PD]);
        let rec = StepRecord {
            t: self.t,
            state: self.x,
            inputs,
            euler: [m1.phi, m1.theta, m1.psi],
            va: air1.va,
            alpha: air1.alpha,
            beta: air1.beta,
            chi: m1.chi,
            chi_c: out.chi_c,
            phi_c: out.phi_c,
            psi_c: out.psi_c,
            theta_c: out.theta_c,
            h_c: cmd.h_c,
            va_c: cmd.va_c,
            segment: cmd.index,
            kind: kind_code(cmd.kind),
            lateral_error: lateral_error(&cmd.path, &pos1),
            wind_ned: wind,
        };
        self.last = Some(rec);
        Ok(rec)
    }

    /// One step with the autopilot's inputs.
    #[inline]
    pub fn step(&mut self) -> Result<StepRecord> {
        self.step_with(None)
    }

    /// Run for `duration` seconds or until the plan ends (if `stop_at_plan_end`), recording
    /// every `record_every`-th step (>= 1) plus the initial sample.
    pub fn run(
        &mut self,
        duration: f64,
        stop_at_plan_end: bool,
        record_every: usize,
    ) -> Result<(History, RunEnd)> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(Error::argument("duration", duration, "a duration > 0 s"));
        }
        if record_every == 0 {
            return Err(Error::argument("record_every", 0, "an integer >= 1"));
        }
        let dt = self.dynamics.dt();
        let n = (duration / dt).round() as usize;
        let mut h = History::with_capacity(n / record_every + 2);
        let mut end = RunEnd::Duration;
        for k in 0..n {
            let rec = self.step()?;
            if (k + 1) % record_every == 0 {
                h.push(&rec);
            }
            if stop_at_plan_end && self.manager.finished() {
                if (k + 1) % record_every != 0 {
                    h.push(&rec);
                }
                end = RunEnd::PlanFinished;
                break;
            }
            let alt = -self.x[state::PD];
            if alt < -1000.0 || rec.va > 200.0 {
                return Err(Error::Diverged {
                    time_s: self.t,
                    reason: format!(
                        "left the envelope (altitude {alt:.0} m, airspeed {:.0} m/s)",
                        rec.va
                    ),
                });
            }
        }
        Ok((h, end))
    }
}

/// Run every simulator in `sims` with [`Simulator::run`]`(duration, stop_at_plan_end,
/// record_every)` in parallel on the current rayon pool (use `pool.install` to choose one).
///
/// Each simulator is advanced independently from its own state (no shared mutable data,
/// no reductions across runs), so result `i` is bit-identical to calling `sims[i].run(..)`
/// alone, whatever the number of threads. Results keep the order of `sims`.
pub fn run_batch(
    sims: &mut [Simulator],
    duration: f64,
    stop_at_plan_end: bool,
    record_every: usize,
) -> Vec<Result<(History, RunEnd)>> {
    sims.par_iter_mut()
        .map(|s| s.run(duration, stop_at_plan_end, record_every))
        .collect()
}

/// Trimmed straight-and-level state at the plan start, heading along the first segment.
pub fn start_state(dynamics: &Dynamics, manager: &PathManager) -> Result<State> {
    let start = manager.start();
    let va = manager.command().va_c;
    let t = trim(dynamics, va, 0.0, f64::INFINITY)?;
    let (phi, theta, _) = state::euler(&t.state);
    Ok(state::state_from_euler(
        start.position,
        Vector3::new(t.state[state::U], t.state[state::V], t.state[state::W]),
        phi,
        theta,
        start.course,
        Vector3::zeros(),
    ))
}
