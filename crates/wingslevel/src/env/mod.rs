//! Reinforcement-learning environment core: the `ImageSurvey` task (fly a plan so that a
//! belly camera's image centre stays on the desired track) as observation, reward,
//! termination and action mapping on top of [`Simulator`](crate::sim::Simulator), and a batch
//! stepped in parallel ([`EnvBatch`]).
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

//!
//! Files: [`options`] (settings, reset draws), [`action`] (action modes and mapping),
//! [`observation`] (entries, bounds, failures, outcomes), [`survey`] (one environment),
//! [`batch`] (many in parallel, their laws held in lanes between steps).

pub mod action;
pub mod batch;
pub mod observation;
pub mod options;
pub mod survey;
#[cfg(test)]
mod tests;

pub use action::ActionMode;
pub use batch::{CHUNK, EnvBatch};
pub use observation::{
    ALT_BOUND, CURV_BOUND, FAILURE_NAMES, Failure, Info, OBS_DIM, OBS_NAMES, Outcome, RATE_BOUND,
    VA_BOUND,
};
pub use options::{EnvConfig, NOISE_DIM, OPTION_NAMES, ResetParams, TaskOptions};
pub use survey::SurveyEnv;
