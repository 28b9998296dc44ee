//! Many environments stepped (or reset) in parallel ([`step_many`]).

use super::observation::Outcome;
use super::options::ResetParams;
use super::survey::{SurveyEnv, step_group};
use crate::error::Result;
use crate::lane::LANES;
use crate::prefetch::prefetch;
use rayon::prelude::*;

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
        // Resets one by one (in index order, for the first error), steps in groups of
        // `LANES` through the one closed-loop step over a group.
        // The group being formed, in three parallel buffers reused by every flush.
        let mut group: Vec<&mut SurveyEnv> = Vec::with_capacity(LANES);
        let mut outs: Vec<&mut Outcome> = Vec::with_capacity(LANES);
        let mut acts: Vec<&[f64]> = Vec::with_capacity(LANES);
        let flush = |group: &mut Vec<&mut SurveyEnv>,
                     outs: &mut Vec<&mut Outcome>,
                     acts: &mut Vec<&[f64]>| {
            let res = step_group(group, acts);
            for (o, r) in outs.drain(..).zip(res) {
                *o = r;
            }
            group.clear();
            acts.clear();
        };
        // Each call streams every environment through the cache: load the next group's
        // while this one computes (a hint only, see `prefetch`).
        let (ahead, len) = (es.as_ptr(), es.len());
        for (j, (e, o)) in es.iter_mut().zip(os.iter_mut()).enumerate() {
            let i = k * CHUNK + j;
            if j % LANES == 0 && j + LANES < len {
                prefetch(ahead.wrapping_add(j + LANES), LANES.min(len - j - LANES));
            }
            match &resets[i] {
                Some(r) => match e.reset(r) {
                    Ok(v) => *o = v,
                    Err(err) => {
                        if first.is_ok() {
                            first = Err(err);
                        }
                    }
                },
                None => {
                    group.push(e);
                    outs.push(o);
                    acts.push(&actions[i * dim..(i + 1) * dim]);
                    if group.len() == LANES {
                        flush(&mut group, &mut outs, &mut acts);
                    }
                }
            }
        }
        if !group.is_empty() {
            flush(&mut group, &mut outs, &mut acts);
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
