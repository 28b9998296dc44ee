//! Many environments stepped (or reset) in parallel ([`EnvBatch`]), their autopilots' laws
//! held in lanes from one agent step to the next.

use super::observation::Outcome;
use super::options::{EnvConfig, ResetParams};
use super::survey::{SurveyEnv, release, step_envs};
use crate::error::{Error, Result};
use crate::lane::LANES;
use crate::prefetch::prefetch;
use crate::sim::group::HeldLanes;
use crate::state::State;
use rayon::prelude::*;

/// Rows per rayon task of [`EnvBatch::step`] (a multiple of [`LANES`]).
pub const CHUNK: usize = 64;
const _: () = assert!(CHUNK % LANES == 0);

/// Environments stepped together in fixed groups of [`LANES`] (environments `4g .. 4g + 4`),
/// each group through the one closed-loop step over a group.
///
/// The autopilots' laws of a group stay in lanes after an agent step, so that the next
/// step of the same group does not gather them again from the four autopilots (and write
/// them back at its end): about 340 of 6,450 instructions per environment step at
/// decimation 2 (`examples/env_batch`, callgrind). While held, the law states inside the
/// environments' autopilots are stale, so this type gives the environments out only
/// through [`EnvBatch::envs_mut`] and [`EnvBatch::into_envs`], which write them back
/// first; a reset in [`EnvBatch::step`] writes back its group's before it resets.
/// Results are bit-identical to stepping every environment alone
/// ([`SurveyEnv::step`]), on any number of threads.
#[derive(Debug)]
pub struct EnvBatch {
    envs: Vec<SurveyEnv>,
    /// The lanes of group `g` (environments `4g .. 4g + 4`, the last group possibly
    /// shorter).
    held: Vec<HeldLanes>,
}

impl EnvBatch {
    /// A batch of `envs`, holding nothing in lanes yet; an error if the groups' lanes do not
    /// fit in memory.
    pub fn new(envs: Vec<SurveyEnv>) -> Result<EnvBatch> {
        let groups = envs.len().div_ceil(LANES);
        let mut held = Vec::new();
        if held.try_reserve_exact(groups).is_err() {
            return Err(Error::memory(
                "num_envs",
                envs.len(),
                "a batch whose lanes fit in memory",
            ));
        }
        held.resize_with(groups, HeldLanes::default);
        Ok(EnvBatch { envs, held })
    }

    /// Bytes a batch takes per environment besides the environment itself (its share of its
    /// group's lanes).
    pub const LANE_BYTES_PER_ENV: usize = std::mem::size_of::<HeldLanes>().div_ceil(LANES);

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether the batch has no environment.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The settings of the first environment (`None` when empty).
    pub fn config(&self) -> Option<&EnvConfig> {
        self.envs.first().map(SurveyEnv::config)
    }

    /// The action dimension of the first environment (0 when empty).
    pub fn action_dim(&self) -> usize {
        self.envs.first().map_or(0, SurveyEnv::action_dim)
    }

    /// The current state of every environment's aircraft, in order (always current: only
    /// the autopilots' laws are held).
    pub fn states(&self) -> impl Iterator<Item = &State> {
        self.envs.iter().map(SurveyEnv::state)
    }

    /// The environments, every held law written back first.
    pub fn envs_mut(&mut self) -> &mut [SurveyEnv] {
        self.release_all();
        &mut self.envs
    }

    /// The environments, every held law written back first.
    pub fn into_envs(mut self) -> Vec<SurveyEnv> {
        self.release_all();
        self.envs
    }

    fn release_all(&mut self) {
        for (group, held) in self.envs.chunks_mut(LANES).zip(&mut self.held) {
            release(group, held);
        }
    }

    /// Step the environments `first .. first + out.len()` (`first` a multiple of
    /// [`CHUNK`]), environment `first + i` with the action row `actions[i * dim .. (i + 1) *
    /// dim]` (`dim` = [`EnvBatch::action_dim`]), or reset it instead when `resets[i]` is
    /// `Some`, writing `out[i]`. Environments never interact, so the result is
    /// bit-identical to stepping them one by one whatever the number of threads and however
    /// the batch is cut into calls. A failed reset (invalid noise) is returned as the first
    /// error in index order, after every other row has been processed.
    ///
    /// # Panics
    /// If `first` is not a multiple of [`CHUNK`], the range is not in the batch, or the
    /// slices do not have one entry (one action row) per environment of the range.
    pub fn step(
        &mut self,
        first: usize,
        actions: &[f64],
        resets: &[Option<ResetParams>],
        out: &mut [Outcome],
    ) -> Result<()> {
        let n = out.len();
        assert!(
            first % CHUNK == 0 && first + n <= self.envs.len(),
            "a range of the batch starting at a multiple of {CHUNK}"
        );
        let dim = self.action_dim();
        assert_eq!(actions.len(), n * dim, "one action row per environment");
        assert_eq!(resets.len(), n, "one reset entry per environment");
        let envs = &mut self.envs[first..first + n];
        let held = &mut self.held[first / LANES..(first + n).div_ceil(LANES)];
        if n <= CHUNK {
            // One chunk: on this thread.
            return step_chunk(envs, held, out, 0, actions, resets, dim);
        }
        let results: Vec<Result<()>> = envs
            .par_chunks_mut(CHUNK)
            .zip(held.par_chunks_mut(CHUNK / LANES))
            .zip(out.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(k, ((es, hs), os))| step_chunk(es, hs, os, k * CHUNK, actions, resets, dim))
            .collect();
        results.into_iter().collect()
    }
}

/// One chunk of [`EnvBatch::step`]: its environments `es` (from row `row0` of the call's
/// slices), group by group with the groups' lanes `hs`: the group's resets first (its
/// lanes written back before), then one group step of the others.
fn step_chunk(
    es: &mut [SurveyEnv],
    hs: &mut [HeldLanes],
    os: &mut [Outcome],
    row0: usize,
    actions: &[f64],
    resets: &[Option<ResetParams>],
    dim: usize,
) -> Result<()> {
    let mut first = Ok(());
    // Each call streams every environment, and every group's lanes, through the cache:
    // load the next group's while this one computes (a hint only, see `prefetch`).
    let (ahead, len) = (es.as_ptr(), es.len());
    let lanes_ahead = hs.as_ptr();
    let groups = es
        .chunks_mut(LANES)
        .zip(hs.iter_mut())
        .zip(os.chunks_mut(LANES));
    for (g, ((group, held), outs)) in groups.enumerate() {
        let j0 = g * LANES;
        if j0 + LANES < len {
            prefetch(ahead.wrapping_add(j0 + LANES), LANES.min(len - j0 - LANES));
            prefetch(lanes_ahead.wrapping_add(g + 1), 1);
        }
        let rows = row0 + j0..row0 + j0 + group.len();
        if resets[rows.clone()].iter().any(Option::is_some) {
            release(group, held);
        }
        let mut acts: [Option<&[f64]>; LANES] = [None; LANES];
        for ((j, e), o) in group.iter_mut().enumerate().zip(outs.iter_mut()) {
            let i = rows.start + j;
            match &resets[i] {
                Some(r) => match e.reset(r) {
                    Ok(v) => *o = v,
                    Err(err) => {
                        if first.is_ok() {
                            first = Err(err);
                        }
                    }
                },
                None => acts[j] = Some(&actions[i * dim..(i + 1) * dim]),
            }
        }
        if acts.iter().any(Option::is_some) {
            let res = step_envs(group, &acts[..group.len()], held);
            for (o, r) in outs.iter_mut().zip(res) {
                if let Some(r) = r {
                    *o = r;
                }
            }
        }
    }
    first
}
