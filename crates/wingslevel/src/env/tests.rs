//! The environment's unit tests: a batch (its laws held in lanes between steps) against
//! one by one on any thread count, bounds, option errors.

use super::*;
use crate::autopilot::AutopilotConfig;
use crate::guidance::Follower;
use crate::guidance::plans::Rectangle;
use crate::params::AircraftParams;
use crate::test_fixtures::{designed_sim, light_gusts, thread_pool};

fn env(mode: ActionMode) -> SurveyEnv {
    let plan = Rectangle::default().plan().unwrap();
    let sim = designed_sim(0.01, AutopilotConfig::aotc(), &plan, light_gusts(0), 0);
    let cfg = EnvConfig {
        action_mode: mode,
        tube_m: 20.0,
        max_episode_s: 1.0,
        ..EnvConfig::default()
    };
    SurveyEnv::new(sim, cfg).unwrap()
}

fn reset_params(i: usize) -> ResetParams {
    let f = i as f64;
    ResetParams {
        gust_seed: 1000 + i as u64,
        noise: [(0.7 * f).sin(), (1.3 * f).cos(), (0.3 * f).sin()],
    }
}

#[test]
fn a_batch_is_bit_identical_to_one_by_one_for_any_thread_count_and_cut() {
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
            let pool = thread_pool(threads);
            let mut batch = EnvBatch::new((0..n).map(|_| base.clone()).collect()).unwrap();
            let mut out = vec![Outcome::default(); n];
            let mut done = vec![true; n];
            for (k, row) in want.iter().enumerate() {
                let acts: Vec<f64> = (0..n)
                    .flat_map(|i| (0..dim).map(move |j| action(k, i, j)))
                    .collect();
                let resets: Vec<Option<ResetParams>> = (0..n)
                    .map(|i| done[i].then(|| reset_params(i + k)))
                    .collect();
                // Every third step in two calls (the second from a later chunk), so that
                // the groups' lanes are kept across calls that cover other ranges.
                pool.install(|| {
                    if k % 3 == 1 {
                        let (lo, hi) = out.split_at_mut(CHUNK);
                        batch.step(0, &acts[..CHUNK * dim], &resets[..CHUNK], lo)?;
                        batch.step(CHUNK, &acts[CHUNK * dim..], &resets[CHUNK..], hi)
                    } else {
                        batch.step(0, &acts, &resets, &mut out)
                    }
                })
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
            // The laws held in lanes after the last step are written back on the way out.
            for (i, (e, r)) in batch.into_envs().iter().zip(&refs).enumerate() {
                let law = |e: &SurveyEnv| format!("{:?}", e.simulator().autopilot().law());
                assert_eq!(law(e), law(r), "mode {mode:?}, threads {threads}, env {i}");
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

/// The task's defaults are derived once: for the Aerosonde at 25 m/s they are the
/// documented ones (stall angle 0.47 rad, airspeed band 15..40 m/s); the band is capped at
/// the observation's airspeed bound; options are set by name and refused by name.
#[test]
fn task_options_are_defaulted_and_checked_by_name() {
    let p = AircraftParams::aerosonde();
    let o = TaskOptions::for_flight(p.stall.alpha0, 25.0);
    assert_eq!(o.config, EnvConfig::default());
    assert_eq!(o.follower, Follower::default());
    let fast = TaskOptions::for_flight(0.3, 80.0);
    assert_eq!((fast.config.va_min, fast.config.va_max), (48.0, VA_BOUND));
    let mut o = TaskOptions::for_flight(0.47, 25.0);
    o.set_number("tube_m", 30.0).unwrap();
    o.set_number("k_path", 0.05).unwrap();
    assert_eq!((o.config.tube_m, o.follower.k_path), (30.0, 0.05));
    let e = o.set_number("bogus", 1.0).unwrap_err().to_string();
    assert!(e.contains("bogus"), "{e}");
    assert!(
        o.set_decimation(0)
            .unwrap_err()
            .to_string()
            .contains("decimation")
    );
    o.set_number("k_orbit", -1.0).unwrap();
    assert!(o.validate().unwrap_err().to_string().contains("k_orbit"));
    for name in OPTION_NAMES
        .iter()
        .filter(|n| !["action_mode", "decimation"].contains(n))
    {
        TaskOptions::for_flight(0.47, 25.0)
            .set_number(name, 1.0)
            .unwrap();
    }
}
