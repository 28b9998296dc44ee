//! One `ImageSurvey` environment ([`SurveyEnv`]): reset with perturbations, the agent
//! step, observation, reward and termination.

use super::action::{ActionMode, map_inputs};
use super::observation::{
    ALT_BOUND, CURV_BOUND, Failure, Info, OBS_DIM, Outcome, RATE_BOUND, VA_BOUND,
};
use super::options::{EnvConfig, NOISE_DIM, ResetParams};
use crate::autopilot::Measured;
use crate::error::{Error, Result};
use crate::guidance::{Path, SegmentKind};
use crate::image::{Convention, image_error};
use crate::lane::LANES;
use crate::sim::group::{HeldLanes, InputOverride, same_aircraft, step_group as step_simulators};
use crate::sim::{Simulator, kind_code};
use crate::state::{self, Inputs, State, wrap_pi};
use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_2, PI};

/// One `ImageSurvey` environment.
#[derive(Debug, Clone)]
pub struct SurveyEnv {
    sim: Simulator,
    cfg: EnvConfig,
    limits: [f64; 3],
    low: [f32; OBS_DIM],
    high: [f32; OBS_DIM],
    gust_seed: u64,
    steps: u64,
    max_steps: u64,
    surfaces: [f64; 2],
    diverged: bool,
}

impl SurveyEnv {
    /// An environment around `sim` (the observation reads its follower, and the air data
    /// of the first observation its steady wind), reset with gust seed 0 and no
    /// perturbation.
    pub fn new(sim: Simulator, cfg: EnvConfig) -> Result<Self> {
        cfg.validate()?;
        let p = sim.dynamics().params();
        let limits = [
            p.limits.delta_e_max,
            p.limits.delta_a_max,
            p.limits.delta_r_max,
        ];
        let dt = sim.dynamics().dt() * cfg.decimation as f64;
        let max_steps = ((cfg.max_episode_s / dt).round() as u64).max(1);
        let img = cfg.tube_m + cfg.agl_m * cfg.phi_limit.tan();
        let rb = RATE_BOUND as f32;
        let pi = PI as f32;
        let hp = FRAC_PI_2 as f32;
        let (t, a, cb) = (cfg.tube_m as f32, ALT_BOUND as f32, CURV_BOUND as f32);
        let high = [
            pi,
            hp,
            1.0,
            1.0,
            rb,
            rb,
            rb,
            VA_BOUND as f32,
            pi,
            hp,
            t,
            a,
            img as f32,
            1.0,
            1.0,
            cb,
            1.0,
            1.0,
            1.0,
        ];
        let mut low = high.map(|h| -h);
        low[7] = 0.0;
        low[16] = 0.0;
        low[17] = 0.0;
        low[18] = 0.0;
        let mut env = SurveyEnv {
            sim,
            cfg,
            limits,
            low,
            high,
            gust_seed: 0,
            steps: 0,
            max_steps,
            surfaces: [0.0; 2],
            diverged: false,
        };
        env.reset(&ResetParams {
            gust_seed: 0,
            noise: [0.0; NOISE_DIM],
        })?;
        Ok(env)
    }

    /// The settings.
    pub fn config(&self) -> &EnvConfig {
        &self.cfg
    }

    /// The simulator.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// Lower and upper observation bounds.
    pub fn obs_bounds(&self) -> ([f32; OBS_DIM], [f32; OBS_DIM]) {
        (self.low, self.high)
    }

    /// Number of action entries.
    pub fn action_dim(&self) -> usize {
        self.cfg.action_mode.dim()
    }

    /// Agent steps before truncation.
    pub fn max_steps(&self) -> u64 {
        self.max_steps
    }

    /// Restart the episode: gusts reseeded, the aircraft trimmed at the plan start, then
    /// offset sideways by `noise[0] init_lateral_m`, turned by `noise[1] init_course_rad`
    /// and banked by `noise[2] init_bank_rad` (no perturbation at all when every product
    /// is zero: the start is then exactly [`Simulator::reset`]'s).
    pub fn reset(&mut self, r: &ResetParams) -> Result<Outcome> {
        for (i, v) in r.noise.iter().enumerate() {
            if !(v.is_finite() && v.abs() <= 1.0) {
                return Err(Error::argument(
                    &format!("noise[{i}]"),
                    v,
                    "a number in [-1, 1]",
                ));
            }
        }
        self.sim.reset(r.gust_seed, None)?;
        let dl = r.noise[0] * self.cfg.init_lateral_m;
        let dchi = r.noise[1] * self.cfg.init_course_rad;
        let dphi = r.noise[2] * self.cfg.init_bank_rad;
        if dl != 0.0 || dchi != 0.0 || dphi != 0.0 {
            let x = *self.sim.state();
            let (phi, theta, psi) = state::euler(&x);
            let pos = Vector3::new(
                x[state::PN] - dl * psi.sin(),
                x[state::PE] + dl * psi.cos(),
                x[state::PD],
            );
            let uvw = Vector3::new(x[state::U], x[state::V], x[state::W]);
            let x1 = state::state_from_euler(
                pos,
                uvw,
                phi + dphi,
                theta,
                wrap_pi(psi + dchi),
                Vector3::zeros(),
            );
            self.sim.reset(r.gust_seed, Some(x1))?;
        }
        self.gust_seed = r.gust_seed;
        self.steps = 0;
        self.diverged = false;
        self.surfaces = [0.0, 0.0];
        let (obs, info, _) = self.observe();
        Ok(Outcome {
            obs,
            reward: 0.0,
            terminated: false,
            truncated: false,
            info,
        })
    }

    /// One agent step: `action` (`action_dim()` values, each clipped to [-1, 1]; NaN is
    /// read as 0) held for `decimation` physics steps.
    pub fn step(&mut self, action: &[f64]) -> Outcome {
        // A group of one steps without lanes, so it holds nothing afterwards.
        let mut held = HeldLanes::default();
        let [o, ..] = step_envs(std::slice::from_mut(self), &[Some(action)], &mut held);
        debug_assert!(held.is_empty());
        o.expect("the environment was given an action")
    }

    /// The action clipped to [-1, 1] (NaN read as 0), padded with zeros, and its mean
    /// square.
    fn clip_action(&self, action: &[f64]) -> ([f64; 4], f64) {
        let n = self.action_dim();
        let mut a = [0.0f64; 4];
        let mut effort = 0.0;
        for (k, v) in action.iter().take(n).enumerate() {
            let c = if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) };
            a[k] = c;
            effort += c * c;
        }
        (a, effort / n as f64)
    }

    /// The outcome of an agent step whose physics steps are made, `effort` its action's
    /// mean square.
    fn finish_step(&mut self, effort: f64) -> Outcome {
        self.steps += 1;
        let (obs, mut info, failure) = self.observe();
        let finished = self.sim.manager().finished();
        let e = info.image_error / self.cfg.image_scale_m;
        let mut reward =
            self.cfg.alive_bonus - self.cfg.w_image * (e * e).min(1.0) - self.cfg.w_effort * effort;
        if let Some(f) = failure {
            reward -= self.cfg.failure_penalty;
            info.failure = f.code();
        }
        let terminated = failure.is_some() || finished;
        Outcome {
            obs,
            reward,
            terminated,
            truncated: !terminated && self.steps >= self.max_steps,
            info,
        }
    }

    /// Observation, info and failure of the current state.
    fn observe(&mut self) -> ([f32; OBS_DIM], Info, Option<Failure>) {
        let (phi, theta, chi, va, alpha, beta) = match self.sim.last() {
            Some(r) => (r.euler[0], r.euler[1], r.chi, r.va, r.alpha, r.beta),
            None => {
                let x = self.sim.state();
                let air = self.sim.dynamics().air_data(x, self.sim.steady_wind());
                let m = Measured::from_state(x, &air);
                (m.phi, m.theta, m.chi, air.va, air.alpha, air.beta)
            }
        };
        let (chi_c, e_lat) = self.sim.follower_now(chi);
        let x = self.sim.state();
        let cmd = self.sim.manager().command();
        let e_chi = wrap_pi(chi_c - chi);
        let h_err = -x[state::PD] - cmd.h_c;
        let e_img = image_error(e_lat, phi, self.cfg.agl_m, Convention::RightPositive);
        let curvature = match cmd.path {
            Path::Line { .. } => 0.0,
            Path::Orbit { radius, lambda, .. } => lambda / radius,
        };
        let kind = kind_code(cmd.kind);
        let raw = [
            phi,
            theta,
            e_chi.sin(),
            e_chi.cos(),
            x[state::P],
            x[state::Q],
            x[state::R],
            va,
            alpha,
            beta,
            e_lat,
            h_err,
            e_img,
            self.surfaces[0],
            self.surfaces[1],
            curvature,
            f64::from(cmd.kind == SegmentKind::Line),
            f64::from(cmd.kind == SegmentKind::Fillet),
            f64::from(cmd.kind == SegmentKind::Orbit),
        ];
        // NaN to 0, else `clamp(low, high)` written as two selects (what `f32::clamp` does
        // once its `low <= high` check passes, which the constructor ensures): the loop
        // then runs in vector registers.
        let mut obs = [0.0f32; OBS_DIM];
        for i in 0..OBS_DIM {
            let v = raw[i] as f32;
            let v = if v < self.low[i] { self.low[i] } else { v };
            let v = if v > self.high[i] { self.high[i] } else { v };
            obs[i] = if v.is_nan() { 0.0 } else { v };
        }
        let c = &self.cfg;
        let failure = if self.diverged || !raw.iter().all(|v| v.is_finite()) {
            Some(Failure::Diverged)
        } else if e_lat.abs() > c.tube_m {
            Some(Failure::Tube)
        } else if phi.abs() > c.phi_limit {
            Some(Failure::Bank)
        } else if alpha.abs() > c.alpha_limit {
            Some(Failure::Stall)
        } else if h_err < -c.max_altitude_loss_m {
            Some(Failure::Altitude)
        } else if va < c.va_min || va > c.va_max {
            Some(Failure::Airspeed)
        } else {
            None
        };
        let info = Info {
            time: self.sim.time(),
            lateral_error: e_lat,
            image_error: e_img,
            segment: cmd.index,
            kind,
            failure: 0,
            gust_seed: self.gust_seed,
        };
        (obs, info, failure)
    }

    /// Current state.
    pub fn state(&self) -> &State {
        self.sim.state()
    }
}

/// One agent step of each environment `envs[k]` (at most [`LANES`]) given an action
/// (`actions[k]`; `None`: it does not step, and has no outcome), the action held for
/// `decimation` closed-loop steps, made together by the one closed-loop step over a group
/// ([`crate::sim::group::step_group`]); an environment stops early when its plan ends or
/// its flight diverges. Outcome `k` is bit-identical to that environment stepped alone
/// ([`SurveyEnv::step`] is this with one environment).
///
/// The autopilots' laws of the environments that step are left in lanes in `held` (the
/// group's simulators in the order of `envs`), so that the next call on the same `envs`
/// need not gather them again: [`release`] must be called with the same `envs` before
/// anything reads or changes their autopilots (a reset does).
///
/// # Panics
/// If more than [`LANES`] environments are given, or not one entry of `actions` per
/// environment.
pub(super) fn step_envs(
    envs: &mut [SurveyEnv],
    actions: &[Option<&[f64]>],
    held: &mut HeldLanes,
) -> [Option<Outcome>; LANES] {
    let n = envs.len();
    assert!(n <= LANES && actions.len() == n);
    let mut clipped = [([0.0f64; 4], 0.0f64); LANES];
    let mut cfg = [None::<(ActionMode, [f64; 3], f64, usize)>; LANES];
    let mut flying = [false; LANES];
    let mut surfaces = [[0.0f64; 2]; LANES];
    let mut diverged = [false; LANES];
    for (k, e) in envs.iter().enumerate() {
        let Some(action) = actions[k] else { continue };
        clipped[k] = e.clip_action(action);
        cfg[k] = Some((
            e.cfg.action_mode,
            e.limits,
            e.cfg.assist_scale,
            e.cfg.decimation,
        ));
        flying[k] = !e.diverged;
        surfaces[k] = e.surfaces;
        diverged[k] = e.diverged;
    }
    let maps: [_; LANES] = std::array::from_fn(|k| {
        let a = clipped[k].0;
        let c = cfg[k];
        move |u: &Inputs| match c {
            Some((mode, limits, scale, _)) => map_inputs(mode, limits, scale, &a, u),
            None => *u,
        }
    });
    let decimation = cfg.iter().flatten().map(|c| c.3).max().unwrap_or(0);
    with_simulators(envs, |sims| {
        let share_lanes = same_aircraft(sims);
        for sub in 0..decimation {
            let mut active = [0usize; LANES];
            let mut overrides: [InputOverride; LANES] = [None; LANES];
            let mut n_active = 0;
            for k in 0..n {
                let dec_k = cfg[k].map_or(0, |c| c.3);
                if flying[k] && sub < dec_k {
                    active[n_active] = k;
                    overrides[n_active] = Some(&maps[k] as &dyn Fn(&Inputs) -> Inputs);
                    n_active += 1;
                }
            }
            if n_active == 0 {
                break;
            }
            let results = step_simulators(
                sims,
                &active[..n_active],
                &overrides[..n_active],
                share_lanes,
                held,
            );
            // By reference: moving the array into an iterator copies it.
            for (ended, &k) in results.iter().zip(&active[..n_active]) {
                let limits = cfg[k].map_or([1.0; 3], |c| c.1);
                match ended {
                    Ok(()) => {
                        let rec = sims[k].last().expect("a step was made");
                        surfaces[k] = [
                            rec.inputs.delta_a / limits[1],
                            rec.inputs.delta_r / limits[2],
                        ];
                    }
                    Err(_) => {
                        diverged[k] = true;
                        flying[k] = false;
                        continue;
                    }
                }
                if sims[k].manager().finished() {
                    flying[k] = false;
                }
            }
        }
    });
    let mut out = [None; LANES];
    for (k, e) in envs.iter_mut().enumerate() {
        if cfg[k].is_some() {
            e.surfaces = surfaces[k];
            e.diverged = diverged[k];
            out[k] = Some(e.finish_step(clipped[k].1));
        }
    }
    out
}

/// Write the autopilots' laws that `held` holds back into the environments `envs` (the
/// slice [`step_envs`] was given) and hold nothing.
pub(super) fn release(envs: &mut [SurveyEnv], held: &mut HeldLanes) {
    if !held.is_empty() {
        with_simulators(envs, |sims| held.release(sims));
    }
}

/// `f` of the environments' simulators, in their order (a group of [`LANES`] without an
/// allocation).
fn with_simulators<R>(envs: &mut [SurveyEnv], f: impl FnOnce(&mut [&mut Simulator]) -> R) -> R {
    const { assert!(LANES == 4, "the pattern below names four environments") };
    match envs {
        [a, b, c, d] => f(&mut [&mut a.sim, &mut b.sim, &mut c.sim, &mut d.sim]),
        _ => {
            let mut sims: Vec<&mut Simulator> = envs.iter_mut().map(|e| &mut e.sim).collect();
            f(&mut sims)
        }
    }
}
