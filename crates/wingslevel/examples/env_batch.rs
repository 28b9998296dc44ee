//! Vector-environment throughput in one process: `env::EnvBatch::step` over N `ImageSurvey`
//! environments (assisted actions, zeros; decimation 2; AOTC on the endless 300 m circle,
//! calm air), the same with every group's laws written back after each step (as before the
//! batch held them in lanes between steps), and `sim::run_batch` of the same simulators
//! flown the same 0.02 s per call, on 1 and 2 threads, alternating the three so all see the
//! same machine load. The difference to `run_batch` is what the environment adds to the
//! closed-loop step (actions, observation, reward) plus what short calls cost the batch.
//! Prints medians of 11 rounds, in ns per aircraft-step (an env step is two).
//!
//! `cargo run --release -p wingslevel --example env_batch [N]`
//!
//! `env_batch N profile K [release]` instead makes K calls of `EnvBatch::step` alone on one
//! thread, with `release` writing the laws back after each (for callgrind: instructions per
//! env step are the difference of two K over N times the difference of the K).

#[path = "../tests/support/simulators.rs"]
#[allow(dead_code)] // the example uses a few of the fleet builders
mod simulators;
mod support;

use simulators::{circle_plan, sim};
use support::{count_arg, median, ns_per_step, pool};
use wingslevel::autopilot::AutopilotConfig;
use wingslevel::env::{ActionMode, EnvBatch, EnvConfig, Outcome, SurveyEnv};
use wingslevel::sim::run_batch;
use wingslevel::wind::WindModel;

const ROUNDS: usize = 11;
const CALLS: usize = 20;

fn envs(n: usize) -> Vec<SurveyEnv> {
    let s = sim(
        AutopilotConfig::aotc(),
        &circle_plan(None),
        WindModel::calm(),
        0,
    );
    let cfg = EnvConfig {
        action_mode: ActionMode::Assisted,
        ..EnvConfig::default()
    };
    let e = SurveyEnv::new(s, cfg).unwrap();
    vec![e; n]
}

fn main() {
    let n = count_arg(1, 4096);
    let proto = envs(1).remove(0);
    let dim = proto.action_dim();
    let decimation = proto.config().decimation;
    let acts = vec![0.0; n * dim];
    let resets = vec![None; n];
    let mut out = vec![Outcome::default(); n];
    if std::env::args().nth(2).as_deref() == Some("profile") {
        let k = count_arg(3, 1);
        let release = std::env::args().nth(4).as_deref() == Some("release");
        let mut e = EnvBatch::new(envs(n)).unwrap();
        pool(1).install(|| {
            for _ in 0..k {
                e.step(0, &acts, &resets, &mut out).unwrap();
                if release {
                    e.envs_mut();
                }
            }
        });
        return;
    }
    let agent_dt = proto.simulator().dynamics().dt() * decimation as f64;
    println!("{}", support::load_average());
    for threads in [1usize, 2] {
        let pool = pool(threads);
        let mut e = EnvBatch::new(envs(n)).unwrap();
        let mut sims: Vec<_> = (0..n).map(|_| proto.simulator().clone()).collect();
        let (mut te, mut tr, mut tb) = (Vec::new(), Vec::new(), Vec::new());
        let steps = n * CALLS * decimation;
        for _ in 0..ROUNDS {
            pool.install(|| {
                te.push(ns_per_step(steps, || {
                    for _ in 0..CALLS {
                        e.step(0, &acts, &resets, &mut out).unwrap();
                    }
                }));
                tr.push(ns_per_step(steps, || {
                    for _ in 0..CALLS {
                        e.step(0, &acts, &resets, &mut out).unwrap();
                        e.envs_mut();
                    }
                }));
                tb.push(ns_per_step(steps, || {
                    for _ in 0..CALLS {
                        let r = run_batch(&mut sims, agent_dt, false, 1);
                        assert!(r.iter().all(Result::is_ok));
                    }
                }));
            });
        }
        let (me, mr, mb) = (median(te), median(tr), median(tb));
        println!(
            "N = {n}, {threads} thread(s): EnvBatch::step {me:.0} ns/aircraft-step ({:.2} M \
             env-steps/s); with the laws written back after every step {mr:.0} ns (ratio \
             held/released {:.3}); run_batch of {agent_dt} s per call {mb:.0} ns, ratio {:.2}",
            1e3 / (me * decimation as f64),
            me / mr,
            me / mb
        );
    }
}
