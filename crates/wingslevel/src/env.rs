//! Reinforcement-learning environment core: the `ImageSurvey` task (fly a plan so that a
//! belly camera's image centre stays on the desired track) as observation, reward,
//! termination and action mapping on top of [`Simulator`], and a batched [`step_many`].
//!
//! Pure Rust; the Python binding (`wingslevel.envs`) only converts arrays. Random numbers
//! (gust seed, initial perturbations) are drawn by the caller and passed in as
//! [`ResetParams`], so that a Python `np_random` stays the single source of randomness.
//!
//! # Observation ([`OBS_NAMES`], [`OBS_DIM`] values, `f32`)
//! Every entry is clipped to its bounds ([`SurveyEnv::obs_bounds`]), so observations are
//! always finite and inside the box:
//!
//! | # | name | unit | bounds |
//! |---|------|------|--------|
//! | 0 | `phi` bank | rad | +-pi |
//! | 1 | `theta` pitch | rad | +-pi/2 |
//! | 2 | `sin_course_error` sin(chi_c - chi), chi_c the path follower's command | - | +-1 |
//! | 3 | `cos_course_error` | - | +-1 |
//! | 4..6 | `p`, `q`, `r` body rates | rad/s | +-[`RATE_BOUND`] |
//! | 7 | `va` airspeed | m/s | 0 .. [`VA_BOUND`] |
//! | 8 | `alpha` angle of attack | rad | +-pi |
//! | 9 | `beta` sideslip | rad | +-pi/2 |
//! | 10 | `lateral_error` right-positive | m | +-`tube_m` |
//! | 11 | `altitude_error` h - h_c | m | +-[`ALT_BOUND`] |
//! | 12 | `image_error` at `agl_m`, right-positive | m | +-(`tube_m` + `agl_m` tan(`phi_limit`)) |
//! | 13 | `aileron` applied delta_a / delta_a_max | - | +-1 |
//! | 14 | `rudder` applied delta_r / delta_r_max | - | +-1 |
//! | 15 | `path_curvature` lambda / R (right turn positive, 0 on lines) | 1/m | +-[`CURV_BOUND`] |
//! | 16..18 | `kind_line`, `kind_fillet`, `kind_orbit` one-hot | - | 0 .. 1 |
//!
//! # Reward
//! `r = alive_bonus - w_image min((e_img / image_scale_m)^2, 1) - w_effort mean(a^2)`, with
//! `e_img = e_lat - agl_m tan(phi)` after the agent step and `a` the (clipped) action;
//! `failure_penalty` is subtracted on a failure termination.

use crate::autopilot::Measured;
use crate::error::{Error, Result};
use crate::guidance::{Follower, Path, SegmentKind, lateral_error};
use crate::image::{Convention, image_error};
use crate::sim::{Simulator, kind_code};
use crate::state::{self, Inputs, State, wrap_pi};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// Number of observation entries.
pub const OBS_DIM: usize = 19;

/// Observation entry names, in order.
pub const OBS_NAMES: [&str; OBS_DIM] = [
    "phi",
    "theta",
    "sin_course_error",
    "cos_course_error",
    "p",
    "q",
    "r",
    "va",
    "alpha",
    "beta",
    "lateral_error",
    "altitude_error",
    "image_error",
    "aileron",
    "rudder",
    "path_curvature",
    "kind_line",
    "kind_fillet",
    "kind_orbit",
];

/// Bound on the body rates in the observation, rad/s.
pub const RATE_BOUND: f64 = 10.0;
/// Upper bound on the airspeed in the observation, m/s.
pub const VA_BOUND: f64 = 100.0;
/// Bound on the altitude error in the observation, m.
pub const ALT_BOUND: f64 = 1000.0;
/// Bound on the path curvature in the observation, 1/m (radii down to 10 m).
pub const CURV_BOUND: f64 = 0.1;

/// Number of uniform [-1, 1] numbers in [`ResetParams::noise`].
pub const NOISE_DIM: usize = 3;

/// What the agent's action drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionMode {
    /// `(aileron, rudder)` in [-1, 1], scaled by the deflection limits; the autopilot flies
    /// elevator and throttle.
    Lateral,
    /// `(elevator, aileron, rudder, throttle)` in [-1, 1]; throttle mapped to [0, 1].
    All,
    /// `(aileron, rudder)` in [-1, 1] times `assist_scale` times the limits, added to the
    /// autopilot's lateral output (then saturated at the limits).
    Assisted,
}

impl ActionMode {
    /// Number of action entries.
    pub fn dim(self) -> usize {
        match self {
            ActionMode::All => 4,
            _ => 2,
        }
    }

    /// From its name: "lateral", "all" or "assisted".
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "lateral" => Ok(ActionMode::Lateral),
            "all" => Ok(ActionMode::All),
            "assisted" => Ok(ActionMode::Assisted),
            other => Err(Error::argument(
                "action_mode",
                format!("{other:?}"),
                "'lateral', 'all' or 'assisted'",
            )),
        }
    }
}

/// Why an episode failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// |lateral error| > `tube_m`.
    Tube,
    /// |phi| > `phi_limit`.
    Bank,
    /// |alpha| > `alpha_limit`.
    Stall,
    /// Altitude below the command by more than `max_altitude_loss_m`.
    Altitude,
    /// Airspeed outside [`va_min`, `va_max`].
    Airspeed,
    /// Non-finite state.
    Diverged,
}

/// Failure names, indexed by [`Failure::code`] - 1 (code 0 is "no failure", name "").
pub const FAILURE_NAMES: [&str; 7] = [
    "", "tube", "bank", "stall", "altitude", "airspeed", "diverged",
];

impl Failure {
    /// 1-based code (0 is reserved for "none").
    pub fn code(self) -> u8 {
        match self {
            Failure::Tube => 1,
            Failure::Bank => 2,
            Failure::Stall => 3,
            Failure::Altitude => 4,
            Failure::Airspeed => 5,
            Failure::Diverged => 6,
        }
    }
}

/// Task settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvConfig {
    /// What the action drives.
    pub action_mode: ActionMode,
    /// Share of the deflection limits an assisted action can add, in (0, 1].
    pub assist_scale: f64,
    /// Physics steps per agent step, >= 1.
    pub decimation: usize,
    /// Height above ground of the image-error evaluation, m.
    pub agl_m: f64,
    /// Image error giving a unit penalty, m.
    pub image_scale_m: f64,
    /// Weight of the image-error penalty.
    pub w_image: f64,
    /// Weight of the control-effort penalty.
    pub w_effort: f64,
    /// Reward per step survived.
    pub alive_bonus: f64,
    /// Subtracted on a failure termination.
    pub failure_penalty: f64,
    /// Half width of the tube around the path, m.
    pub tube_m: f64,
    /// Bank limit, rad.
    pub phi_limit: f64,
    /// Angle-of-attack limit, rad.
    pub alpha_limit: f64,
    /// Largest altitude loss below the command, m.
    pub max_altitude_loss_m: f64,
    /// Lowest airspeed, m/s.
    pub va_min: f64,
    /// Highest airspeed, m/s.
    pub va_max: f64,
    /// Episode time limit (truncation), s.
    pub max_episode_s: f64,
    /// Largest initial lateral offset, m.
    pub init_lateral_m: f64,
    /// Largest initial course (heading) offset, rad.
    pub init_course_rad: f64,
    /// Largest initial bank, rad.
    pub init_bank_rad: f64,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            action_mode: ActionMode::Lateral,
            assist_scale: 0.25,
            decimation: 2,
            agl_m: 450.0,
            image_scale_m: 50.0,
            w_image: 0.8,
            w_effort: 0.2,
            alive_bonus: 1.0,
            failure_penalty: 10.0,
            tube_m: 100.0,
            phi_limit: 60f64.to_radians(),
            alpha_limit: 0.47,
            max_altitude_loss_m: 50.0,
            va_min: 15.0,
            va_max: 40.0,
            max_episode_s: 300.0,
            init_lateral_m: 10.0,
            init_course_rad: 10f64.to_radians(),
            init_bank_rad: 5f64.to_radians(),
        }
    }
}

fn check(name: &str, v: f64, ok: bool, expected: &str) -> Result<()> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(Error::argument(name, v, expected))
    }
}

impl EnvConfig {
    /// Refuse out-of-range settings, naming the option.
    pub fn validate(&self) -> Result<()> {
        let c = self;
        check(
            "assist_scale",
            c.assist_scale,
            c.assist_scale > 0.0 && c.assist_scale <= 1.0,
            "a share of the limits in (0, 1]",
        )?;
        if c.decimation == 0 || c.decimation > 10_000 {
            return Err(Error::argument(
                "decimation",
                c.decimation,
                "an integer in [1, 10000]",
            ));
        }
        check("agl_m", c.agl_m, c.agl_m >= 0.0, "a height >= 0 m")?;
        check(
            "image_scale_m",
            c.image_scale_m,
            c.image_scale_m > 0.0,
            "a length > 0 m",
        )?;
        check("w_image", c.w_image, c.w_image >= 0.0, "a weight >= 0")?;
        check("w_effort", c.w_effort, c.w_effort >= 0.0, "a weight >= 0")?;
        check("alive_bonus", c.alive_bonus, true, "a finite number")?;
        check(
            "failure_penalty",
            c.failure_penalty,
            c.failure_penalty >= 0.0,
            "a penalty >= 0",
        )?;
        check("tube_m", c.tube_m, c.tube_m > 0.0, "a half width > 0 m")?;
        check(
            "phi_limit",
            c.phi_limit,
            c.phi_limit > 0.0 && c.phi_limit < 1.5,
            "a bank limit in (0, 1.5) rad",
        )?;
        check(
            "alpha_limit",
            c.alpha_limit,
            c.alpha_limit > 0.0 && c.alpha_limit < FRAC_PI_2,
            "an angle-of-attack limit in (0, pi/2) rad",
        )?;
        check(
            "max_altitude_loss_m",
            c.max_altitude_loss_m,
            c.max_altitude_loss_m > 0.0,
            "a height > 0 m",
        )?;
        check("va_min", c.va_min, c.va_min >= 0.0, "an airspeed >= 0 m/s")?;
        check(
            "va_max",
            c.va_max,
            c.va_max > c.va_min && c.va_max <= VA_BOUND,
            "an airspeed above va_min and at most 100 m/s",
        )?;
        check(
            "max_episode_s",
            c.max_episode_s,
            c.max_episode_s > 0.0,
            "a duration > 0 s",
        )?;
        check(
            "init_lateral_m",
            c.init_lateral_m,
            c.init_lateral_m >= 0.0 && c.init_lateral_m < c.tube_m,
            "an offset >= 0 m inside the tube",
        )?;
        check(
            "init_course_rad",
            c.init_course_rad,
            (0.0..=PI).contains(&c.init_course_rad),
            "an angle in [0, pi] rad",
        )?;
        check(
            "init_bank_rad",
            c.init_bank_rad,
            c.init_bank_rad >= 0.0 && c.init_bank_rad < c.phi_limit,
            "an angle >= 0 rad below phi_limit",
        )?;
        Ok(())
    }
}

/// The caller's random draws for a reset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResetParams {
    /// Gust seed.
    pub gust_seed: u64,
    /// Uniform [-1, 1] draws scaling the initial lateral offset, course offset and bank.
    pub noise: [f64; NOISE_DIM],
}

/// Plain values reported with every observation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Info {
    /// Simulation time, s.
    pub time: f64,
    /// Lateral error, right-positive, m (not clipped).
    pub lateral_error: f64,
    /// Image error at `agl_m`, right-positive, m (not clipped).
    pub image_error: f64,
    /// Active segment index.
    pub segment: usize,
    /// Active segment kind code (line 0, fillet 1, orbit 2).
    pub kind: u8,
    /// Failure code (0 none, see [`FAILURE_NAMES`]).
    pub failure: u8,
    /// Gust seed of the episode.
    pub gust_seed: u64,
}

/// The result of a reset or step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Observation.
    pub obs: [f32; OBS_DIM],
    /// Reward (0 after a reset).
    pub reward: f64,
    /// Episode ended (failure or plan finished).
    pub terminated: bool,
    /// Episode cut by the time limit.
    pub truncated: bool,
    /// Plain values.
    pub info: Info,
}

impl Default for Outcome {
    fn default() -> Self {
        Outcome {
            obs: [0.0; OBS_DIM],
            reward: 0.0,
            terminated: false,
            truncated: false,
            info: Info::default(),
        }
    }
}

/// Map a clipped action onto the autopilot's inputs `u`.
#[inline]
fn map_inputs(mode: ActionMode, limits: [f64; 3], scale: f64, a: &[f64; 4], u: &Inputs) -> Inputs {
    let [de, da, dr] = limits;
    match mode {
        ActionMode::Lateral => Inputs {
            delta_a: a[0] * da,
            delta_r: a[1] * dr,
            ..*u
        },
        ActionMode::All => Inputs {
            delta_e: a[0] * de,
            delta_a: a[1] * da,
            delta_r: a[2] * dr,
            delta_t: 0.5 * (a[3] + 1.0),
        },
        ActionMode::Assisted => Inputs {
            delta_a: (u.delta_a + scale * a[0] * da).clamp(-da, da),
            delta_r: (u.delta_r + scale * a[1] * dr).clamp(-dr, dr),
            ..*u
        },
    }
}

/// One `ImageSurvey` environment.
#[derive(Debug, Clone)]
pub struct SurveyEnv {
    sim: Simulator,
    follower: Follower,
    steady_wind: Vector3<f64>,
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
    /// An environment around `sim` (built with `follower` and a wind whose steady part is
    /// `steady_wind`, NED m/s: used for the air data of the first observation), reset with
    /// gust seed 0 and no perturbation.
    pub fn new(
        sim: Simulator,
        follower: Follower,
        steady_wind: Vector3<f64>,
        cfg: EnvConfig,
    ) -> Result<Self> {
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
            follower,
            steady_wind,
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
        let n = self.action_dim();
        let mut a = [0.0f64; 4];
        let mut effort = 0.0;
        for (k, v) in action.iter().take(n).enumerate() {
            let c = if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) };
            a[k] = c;
            effort += c * c;
        }
        effort /= n as f64;
        if !self.diverged {
            let (mode, limits, scale) = (self.cfg.action_mode, self.limits, self.cfg.assist_scale);
            let f = move |u: &Inputs| map_inputs(mode, limits, scale, &a, u);
            for _ in 0..self.cfg.decimation {
                match self.sim.step_with(Some(&f)) {
                    Ok(rec) => {
                        self.surfaces = [
                            rec.inputs.delta_a / self.limits[1],
                            rec.inputs.delta_r / self.limits[2],
                        ];
                    }
                    Err(_) => {
                        self.diverged = true;
                        break;
                    }
                }
                if self.sim.manager().finished() {
                    break;
                }
            }
        }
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
    fn observe(&self) -> ([f32; OBS_DIM], Info, Option<Failure>) {
        let x = self.sim.state();
        let cmd = self.sim.manager().command();
        let (phi, theta, chi, va, alpha, beta) = match self.sim.last() {
            Some(r) => (r.euler[0], r.euler[1], r.chi, r.va, r.alpha, r.beta),
            None => {
                let air = self.sim.dynamics().air_data(x, &self.steady_wind);
                let m = Measured::from_state(x, &air);
                (m.phi, m.theta, m.chi, air.va, air.alpha, air.beta)
            }
        };
        let pos = Vector3::new(x[state::PN], x[state::PE], x[state::PD]);
        let chi_c = self.follower.course_command(&cmd, &pos, chi);
        let e_chi = wrap_pi(chi_c - chi);
        let e_lat = lateral_error(&cmd.path, &pos);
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
        let mut obs = [0.0f32; OBS_DIM];
        for i in 0..OBS_DIM {
            let v = raw[i] as f32;
            obs[i] = if v.is_nan() {
                0.0
            } else {
                v.clamp(self.low[i], self.high[i])
            };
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

/// Rows per rayon task of [`step_many`].
pub const CHUNK: usize = 64;

/// Step every environment `envs[i]` with the action row `actions[i * dim .. (i + 1) * dim]`
/// (`dim` = the action dimension of the environments), or reset it instead when
/// `resets[i]` is `Some`, writing `out[i]`. Environments never interact, so the result is
/// bit-identical to stepping them one by one whatever the number of threads. A failed reset
/// (invalid noise) is returned as the first error in index order, after every other row
/// has been processed.
///
/// # Panics
/// If the slices do not have one entry (one action row) per environment.
pub fn step_many(
    envs: &mut [SurveyEnv],
    actions: &[f64],
    resets: &[Option<ResetParams>],
    out: &mut [Outcome],
) -> Result<()> {
    let n = envs.len();
    let dim = envs.first().map_or(0, |e| e.action_dim());
    assert_eq!(actions.len(), n * dim, "one action row per environment");
    assert_eq!(resets.len(), n, "one reset entry per environment");
    assert_eq!(out.len(), n, "one outcome per environment");
    let body = |(k, (es, os)): (usize, (&mut [SurveyEnv], &mut [Outcome]))| -> Result<()> {
        let mut first = Ok(());
        for (j, (e, o)) in es.iter_mut().zip(os.iter_mut()).enumerate() {
            let i = k * CHUNK + j;
            match &resets[i] {
                Some(r) => match e.reset(r) {
                    Ok(v) => *o = v,
                    Err(err) => {
                        if first.is_ok() {
                            first = Err(err);
                        }
                    }
                },
                None => *o = e.step(&actions[i * dim..(i + 1) * dim]),
            }
        }
        first
    };
    let results: Vec<Result<()>> = if n <= CHUNK {
        envs.chunks_mut(CHUNK)
            .zip(out.chunks_mut(CHUNK))
            .enumerate()
            .map(body)
            .collect()
    } else {
        envs.par_chunks_mut(CHUNK)
            .zip(out.par_chunks_mut(CHUNK))
            .enumerate()
            .map(body)
            .collect()
    };
    results.into_iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::autopilot::{Autopilot, AutopilotConfig};
    use crate::design::DesignSpec;
    use crate::dynamics::Dynamics;
    use crate::guidance::PathManager;
    use crate::guidance::plans::Rectangle;
    use crate::params::AircraftParams;
    use crate::wind::{GustIntensity, WindModel};
    use nalgebra::Vector2;

    fn env(mode: ActionMode) -> SurveyEnv {
        let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        let plan = Rectangle {
            center: Vector2::zeros(),
            length_m: 800.0,
            width_m: 400.0,
            heading_rad: 0.0,
            direction: crate::guidance::Direction::Clockwise,
            fillet_radius_m: 120.0,
            altitude_m: 150.0,
            airspeed_mps: 25.0,
            repeat: false,
        }
        .plan()
        .unwrap();
        let ap =
            Autopilot::design(&d, 25.0, &DesignSpec::default(), AutopilotConfig::aotc()).unwrap();
        let steady = Vector3::new(0.0, 3.0, 0.0);
        let w = WindModel::from_table(steady, GustIntensity::Light, 150.0, 0).unwrap();
        let f = Follower::default();
        let m = PathManager::new(&plan).unwrap();
        let sim = Simulator::new(d, ap, m, f, w, 0).unwrap();
        let cfg = EnvConfig {
            action_mode: mode,
            tube_m: 20.0,
            max_episode_s: 1.0,
            ..EnvConfig::default()
        };
        SurveyEnv::new(sim, f, steady, cfg).unwrap()
    }

    fn reset_params(i: usize) -> ResetParams {
        let f = i as f64;
        ResetParams {
            gust_seed: 1000 + i as u64,
            noise: [(0.7 * f).sin(), (1.3 * f).cos(), (0.3 * f).sin()],
        }
    }

    #[test]
    fn step_many_is_bit_identical_to_one_by_one_for_any_thread_count() {
        for mode in [ActionMode::Lateral, ActionMode::All, ActionMode::Assisted] {
            let n = 3 * CHUNK + 5;
            let dim = mode.dim();
            let base = env(mode);
            let steps = 120; // several episodes end (1 s limit, narrow tube) and reset
            let action = |k: usize, i: usize, j: usize| (0.01 * (k * 7 + i * 3 + j) as f64).sin();
            // Reference: one by one, resetting on the step after an episode ends.
            let mut refs: Vec<SurveyEnv> = (0..n).map(|_| base.clone()).collect();
            let mut want = Vec::new();
            let mut done = vec![true; n];
            for k in 0..steps {
                let mut row = Vec::new();
                for (i, e) in refs.iter_mut().enumerate() {
                    let o = if done[i] {
                        e.reset(&reset_params(i + k)).unwrap()
                    } else {
                        let a: Vec<f64> = (0..dim).map(|j| action(k, i, j)).collect();
                        e.step(&a)
                    };
                    done[i] = o.terminated || o.truncated;
                    row.push(o);
                }
                want.push(row);
            }
            assert!(want.iter().flatten().any(|o| o.terminated || o.truncated));
            for threads in [1, 2, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let mut envs: Vec<SurveyEnv> = (0..n).map(|_| base.clone()).collect();
                let mut out = vec![Outcome::default(); n];
                let mut done = vec![true; n];
                for (k, row) in want.iter().enumerate() {
                    let acts: Vec<f64> = (0..n)
                        .flat_map(|i| (0..dim).map(move |j| action(k, i, j)))
                        .collect();
                    let resets: Vec<Option<ResetParams>> = (0..n)
                        .map(|i| done[i].then(|| reset_params(i + k)))
                        .collect();
                    pool.install(|| step_many(&mut envs, &acts, &resets, &mut out))
                        .unwrap();
                    for (i, o) in out.iter().enumerate() {
                        let w = &row[i];
                        let same = o
                            .obs
                            .iter()
                            .zip(&w.obs)
                            .all(|(a, b)| a.to_bits() == b.to_bits())
                            && o.reward.to_bits() == w.reward.to_bits()
                            && o.terminated == w.terminated
                            && o.truncated == w.truncated
                            && o.info == w.info;
                        assert!(same, "mode {mode:?}, threads {threads}, step {k}, env {i}");
                        done[i] = o.terminated || o.truncated;
                    }
                }
            }
        }
    }

    #[test]
    fn observations_stay_inside_their_bounds() {
        let mut e = env(ActionMode::All);
        let (lo, hi) = e.obs_bounds();
        e.reset(&reset_params(1)).unwrap();
        for k in 0..2000 {
            let o = e.step(&[1.0, (k as f64).sin(), -1.0, 1.0]);
            for i in 0..OBS_DIM {
                assert!(o.obs[i].is_finite() && o.obs[i] >= lo[i] && o.obs[i] <= hi[i]);
            }
            if o.terminated || o.truncated {
                e.reset(&reset_params(k)).unwrap();
            }
        }
    }

    #[test]
    fn bad_settings_name_the_option() {
        let c = EnvConfig {
            tube_m: -1.0,
            ..EnvConfig::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("tube_m"));
        assert!(
            ActionMode::from_name("x")
                .unwrap_err()
                .to_string()
                .contains("action_mode")
        );
        let mut e = env(ActionMode::Lateral);
        let r = ResetParams {
            gust_seed: 0,
            noise: [2.0, 0.0, 0.0],
        };
        assert!(e.reset(&r).unwrap_err().to_string().contains("noise[0]"));
    }
}
