//! Many aircraft stepped at once: one RK4 step of the same [`Dynamics`] for every row of a
//! batch, in parallel with rayon.
//!
//! Each aircraft is stepped by [`Dynamics::step`] exactly as it would be alone, and rows
//! never interact, so the result is bit-identical to a sequential loop whatever the number
//! of threads, the chunking or the instruction set (rows are stepped in lock-step groups of
//! lanes, compiled per [`Isa`] and chosen at run time: [`crate::lane::isa`]). Batches of at most [`CHUNK`] rows are stepped on the calling
//! thread (scheduling would cost more than it saves); larger ones are split into chunks of
//! [`CHUNK`] rows run on the current rayon pool (use `ThreadPool::install` to choose it).

mod checked;

pub use checked::{RowCheck, RowError, step_many_flat_checked, step_many_flat_checked_on};

use crate::dynamics::Dynamics;
use crate::lane::isa::{self, Isa};
use crate::lane::{F4, F8, Lane};
use crate::state::{Inputs, State};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Rows per rayon task: large enough to amortise scheduling (~256 x 0.3 us), small enough
/// to balance two or more cores.
pub const CHUNK: usize = 256;

/// Step every `states[i]` by one RK4 step with `inputs[i]` and the NED wind `winds[i]`
/// (zero wind when `winds` is `None`), in place.
///
/// No checks are made on the values: validate them first (as the Python binding does) or
/// use [`Dynamics::step_checked`] row by row.
///
/// # Panics
/// If `inputs` (or `winds`) does not have one entry per state.
pub fn step_many(
    d: &Dynamics,
    states: &mut [State],
    inputs: &[Inputs],
    winds: Option<&[Vector3<f64>]>,
) {
    step_many_on(isa::active(), d, states, inputs, winds);
}

/// [`step_many`] on the instruction-set level `isa` (which this processor must have: see
/// [`Isa::is_available`]; a level it lacks runs on [`Isa::Sse2`]). The result does not
/// depend on it.
///
/// # Panics
/// As [`step_many`].
pub fn step_many_on(
    isa: Isa,
    d: &Dynamics,
    states: &mut [State],
    inputs: &[Inputs],
    winds: Option<&[Vector3<f64>]>,
) {
    assert_eq!(inputs.len(), states.len(), "one Inputs per State");
    if let Some(w) = winds {
        assert_eq!(w.len(), states.len(), "one wind per State");
    }
    let body = |(k, xs): (usize, &mut [State])| {
        let i0 = k * CHUNK;
        let us = &inputs[i0..i0 + xs.len()];
        let ws = winds.map(|w| &w[i0..i0 + xs.len()]);
        step_rows_on(isa, d, xs, us, ws);
    };
    if states.len() <= CHUNK {
        states.chunks_mut(CHUNK).enumerate().for_each(body);
    } else {
        states.par_chunks_mut(CHUNK).enumerate().for_each(body);
    }
}

/// [`step_many`] on row-major flat arrays: `states` holds N rows of 13 values (the
/// [`State`] layout), `inputs` N rows of 4 (`delta_e, delta_a, delta_r, delta_t`) and
/// `winds` N rows of 3 (NED, m/s). This is the form numpy arrays arrive in.
///
/// # Panics
/// If `states.len()` is not a multiple of 13 or the other slices do not have as many rows.
pub fn step_many_flat(d: &Dynamics, states: &mut [f64], inputs: &[f64], winds: Option<&[f64]>) {
    step_many_flat_on(isa::active(), d, states, inputs, winds);
}

/// [`step_many_flat`] on the instruction-set level `isa` (as [`step_many_on`]).
///
/// # Panics
/// As [`step_many_flat`].
pub fn step_many_flat_on(
    isa: Isa,
    d: &Dynamics,
    states: &mut [f64],
    inputs: &[f64],
    winds: Option<&[f64]>,
) {
    let n = flat_rows(states, inputs, winds);
    let body = |(k, xs): (usize, &mut [f64])| {
        let (_, us, ws) = chunk_rows(k, xs, inputs, winds);
        step_rows_flat_on(isa, d, xs, us, ws);
    };
    if n <= CHUNK {
        states.chunks_mut(13 * CHUNK).enumerate().for_each(body);
    } else {
        states.par_chunks_mut(13 * CHUNK).enumerate().for_each(body);
    }
}

/// The number of rows of flat `states` (13 values each), with one row of 4 `inputs` and
/// of 3 `winds` (if any) per state.
///
/// # Panics
/// If the slices are not rows of those lengths, as many of each.
fn flat_rows(states: &[f64], inputs: &[f64], winds: Option<&[f64]>) -> usize {
    assert_eq!(states.len() % 13, 0, "states rows of 13 values");
    let n = states.len() / 13;
    assert_eq!(
        inputs.len(),
        4 * n,
        "inputs rows of 4 values, one per state"
    );
    if let Some(w) = winds {
        assert_eq!(w.len(), 3 * n, "wind rows of 3 values, one per state");
    }
    n
}

/// The first row of chunk `k` of flat states (`xs`, [`CHUNK`] rows but the last), and the
/// inputs and winds of its rows.
fn chunk_rows<'a>(
    k: usize,
    xs: &[f64],
    inputs: &'a [f64],
    winds: Option<&'a [f64]>,
) -> (usize, &'a [f64], Option<&'a [f64]>) {
    let (i0, rows) = (k * CHUNK, xs.len() / 13);
    let us = &inputs[4 * i0..4 * (i0 + rows)];
    let ws = winds.map(|w| &w[3 * i0..3 * (i0 + rows)]);
    (i0, us, ws)
}

/// One RK4 step of one group of lanes: the physics, compiled once per level (the chunk
/// loops around it, [`step_rows`] and [`step_rows_flat`], only move rows in and out of
/// lanes and share these kernels, so the model is compiled three times for the batched
/// steppers rather than once per entry point and level).
///
/// `#[inline(never)]` keeps one copy per level: inlined into each caller it would be
/// compiled again for each, for no gain (one call per group of four or eight aircraft).
#[inline(never)]
fn group_baseline(d: &Dynamics, x: &[F4; 13], u: &[F4; 4], w: &[F4; 3]) -> [F4; 13] {
    d.step_lanes(x, u, w)
}

/// [`group_baseline`] in AVX2 registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn group_avx2(d: &Dynamics, x: &[F4; 13], u: &[F4; 4], w: &[F4; 3]) -> [F4; 13] {
    d.step_lanes(x, u, w)
}

/// [`group_baseline`] of eight lanes in AVX-512 registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline(never)]
fn group_avx512(d: &Dynamics, x: &[F8; 13], u: &[F8; 4], w: &[F8; 3]) -> [F8; 13] {
    d.step_lanes(x, u, w)
}

/// One aircraft of a ragged last group (the scalar path, compiled once).
#[inline(never)]
fn row_step(d: &Dynamics, x: &[f64; 13], u: &[f64; 4], w: &[f64; 3]) -> [f64; 13] {
    d.step_lanes(x, u, w)
}

/// `$body` with `$kernel` bound to the group kernel of `$isa` (when the processor has it,
/// else the baseline's), and `$lane` to its lane type.
macro_rules! on_level {
    ($isa:expr, $d:expr, |$lane:ident, $kernel:ident| $body:expr) => {{
        #[cfg(target_arch = "x86_64")]
        {
            if $isa == Isa::Avx512 && Isa::Avx512.is_available() {
                type $lane = F8;
                // SAFETY: the processor has AVX-512F (checked just above).
                let $kernel =
                    |x: &[F8; 13], u: &[F8; 4], w: &[F8; 3]| unsafe { group_avx512($d, x, u, w) };
                return $body;
            }
            if $isa == Isa::Avx2 && Isa::Avx2.is_available() {
                type $lane = F4;
                // SAFETY: the processor has AVX2 (checked just above).
                let $kernel =
                    |x: &[F4; 13], u: &[F4; 4], w: &[F4; 3]| unsafe { group_avx2($d, x, u, w) };
                return $body;
            }
        }
        let _ = $isa;
        type $lane = F4;
        let $kernel = |x: &[F4; 13], u: &[F4; 4], w: &[F4; 3]| group_baseline($d, x, u, w);
        $body
    }};
}

/// [`step_rows`] on the group kernel of `isa`.
fn step_rows_on(
    isa: Isa,
    d: &Dynamics,
    xs: &mut [State],
    us: &[Inputs],
    ws: Option<&[Vector3<f64>]>,
) {
    on_level!(isa, d, |L, kernel| step_rows::<L>(d, kernel, xs, us, ws))
}

/// [`step_rows_flat`] on the group kernel of `isa`.
fn step_rows_flat_on(isa: Isa, d: &Dynamics, xs: &mut [f64], us: &[f64], ws: Option<&[f64]>) {
    on_level!(isa, d, |L, kernel| step_rows_flat::<L>(
        d, kernel, xs, us, ws
    ))
}

/// One chunk of [`step_many`]: groups of `L::WIDTH` rows in lock step through `kernel`,
/// the remainder one by one.
fn step_rows<L: Lane>(
    d: &Dynamics,
    kernel: impl Fn(&[L; 13], &[L; 4], &[L; 3]) -> [L; 13],
    xs: &mut [State],
    us: &[Inputs],
    ws: Option<&[Vector3<f64>]>,
) {
    let wind = |i: usize, c: usize| ws.map_or(0.0, |w| w[i][c]);
    let mut groups = xs.chunks_exact_mut(L::WIDTH);
    let mut i = 0;
    for g in &mut groups {
        let x: [L; 13] = std::array::from_fn(|c| L::from_fn(|l| g[l][c]));
        let u: [L; 4] = std::array::from_fn(|c| L::from_fn(|l| us[i + l].to_array()[c]));
        let w: [L; 3] = std::array::from_fn(|c| L::from_fn(|l| wind(i + l, c)));
        let next = kernel(&x, &u, &w);
        for (l, xl) in g.iter_mut().enumerate() {
            for c in 0..13 {
                xl[c] = next[c].lane(l);
            }
        }
        i += L::WIDTH;
    }
    for x in groups.into_remainder() {
        let w = [wind(i, 0), wind(i, 1), wind(i, 2)];
        let next = row_step(d, &std::array::from_fn(|c| x[c]), &us[i].to_array(), &w);
        *x = State::from(next);
        i += 1;
    }
}

/// One chunk of [`step_many_flat`], as [`step_rows`].
fn step_rows_flat<L: Lane>(
    d: &Dynamics,
    kernel: impl Fn(&[L; 13], &[L; 4], &[L; 3]) -> [L; 13],
    xs: &mut [f64],
    us: &[f64],
    ws: Option<&[f64]>,
) {
    let wind = |i: usize, c: usize| ws.map_or(0.0, |w| w[3 * i + c]);
    let mut groups = xs.chunks_exact_mut(13 * L::WIDTH);
    let mut i = 0;
    for g in &mut groups {
        let x: [L; 13] = std::array::from_fn(|c| L::from_fn(|l| g[13 * l + c]));
        let u: [L; 4] = std::array::from_fn(|c| L::from_fn(|l| us[4 * (i + l) + c]));
        let w: [L; 3] = std::array::from_fn(|c| L::from_fn(|l| wind(i + l, c)));
        let next = kernel(&x, &u, &w);
        for l in 0..L::WIDTH {
            for c in 0..13 {
                g[13 * l + c] = next[c].lane(l);
            }
        }
        i += L::WIDTH;
    }
    for row in groups.into_remainder().chunks_exact_mut(13) {
        let x: [f64; 13] = std::array::from_fn(|c| row[c]);
        let u: [f64; 4] = std::array::from_fn(|c| us[4 * i + c]);
        let w = [wind(i, 0), wind(i, 1), wind(i, 2)];
        row.copy_from_slice(&row_step(d, &x, &u, &w));
        i += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AircraftParams;
    use crate::test_fixtures::thread_pool;

    /// `n` distinct aircraft near the 25 m/s trim, with their inputs and winds.
    fn fleet(d: &Dynamics, n: usize) -> (Vec<State>, Vec<Inputs>, Vec<Vector3<f64>>) {
        let t = crate::trim(d, 25.0, 0.0, f64::INFINITY).unwrap();
        let mut xs = Vec::with_capacity(n);
        let mut us = Vec::with_capacity(n);
        let mut ws = Vec::with_capacity(n);
        for i in 0..n {
            let f = i as f64;
            let mut x = t.state;
            x[crate::state::PN] = 10.0 * f;
            x[crate::state::V] = 0.5 * (0.37 * f).sin();
            x[crate::state::P] = 0.2 * (0.11 * f).cos();
            xs.push(x);
            let mut u = t.inputs;
            u.delta_a += 0.02 * (0.7 * f).sin();
            u.delta_t = (u.delta_t + 0.001 * f).min(1.0);
            us.push(u);
            ws.push(Vector3::new((0.3 * f).cos(), 3.0, -0.1 * f.sqrt()));
        }
        (xs, us, ws)
    }

    fn one_by_one(
        d: &Dynamics,
        xs: &[State],
        us: &[Inputs],
        ws: Option<&[Vector3<f64>]>,
    ) -> Vec<State> {
        (0..xs.len())
            .map(|i| d.step(&xs[i], &us[i], &ws.map_or_else(Vector3::zeros, |w| w[i])))
            .collect()
    }

    #[test]
    fn bit_identical_to_stepping_one_by_one_for_any_thread_count() {
        let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        // Below, at and above one chunk, and a ragged last chunk.
        for n in [0, 1, 7, CHUNK, CHUNK + 1, 3 * CHUNK + 17] {
            let (xs, us, ws) = fleet(&d, n);
            for winds in [None, Some(ws.as_slice())] {
                let expect = one_by_one(&d, &xs, &us, winds);
                for threads in [1, 2, 3] {
                    let mut got = xs.clone();
                    thread_pool(threads).install(|| step_many(&d, &mut got, &us, winds));
                    // Exact equality of the bits, not a tolerance.
                    let same = got.iter().zip(&expect).all(|(a, b)| {
                        a.iter()
                            .zip(b.iter())
                            .all(|(p, q)| p.to_bits() == q.to_bits())
                    });
                    assert!(
                        same,
                        "n = {n}, threads = {threads}, wind = {}",
                        winds.is_some()
                    );

                    let mut flat: Vec<f64> = xs.iter().flat_map(|x| x.iter().copied()).collect();
                    let uf: Vec<f64> = us.iter().flat_map(|u| u.to_array()).collect();
                    let wf: Vec<f64> = ws.iter().flat_map(|w| w.iter().copied()).collect();
                    let wf = winds.map(|_| wf.as_slice());
                    thread_pool(threads).install(|| step_many_flat(&d, &mut flat, &uf, wf));
                    let want: Vec<u64> = expect
                        .iter()
                        .flat_map(|x| x.iter().map(|v| v.to_bits()))
                        .collect();
                    let got: Vec<u64> = flat.iter().map(|v| v.to_bits()).collect();
                    assert_eq!(got, want, "flat: n = {n}, threads = {threads}");
                }
            }
        }
    }

    /// Every level this processor has (forced one by one) against the `f64` path, bit for
    /// bit, with ragged groups (8-lane and 4-lane remainders).
    #[test]
    fn every_available_isa_is_bit_identical_to_stepping_one_by_one() {
        let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        let (xs, us, ws) = fleet(&d, 2 * CHUNK + 13);
        let expect = one_by_one(&d, &xs, &us, Some(&ws));
        let want: Vec<u64> = expect
            .iter()
            .flat_map(|x| x.iter().map(|v| v.to_bits()))
            .collect();
        let levels = Isa::available();
        assert!(levels.contains(&Isa::Sse2));
        for level in levels {
            let mut got = xs.clone();
            step_many_on(level, &d, &mut got, &us, Some(&ws));
            let bits: Vec<u64> = got
                .iter()
                .flat_map(|x| x.iter().map(|v| v.to_bits()))
                .collect();
            assert_eq!(bits, want, "{level:?}");
            let mut flat: Vec<f64> = xs.iter().flat_map(|x| x.iter().copied()).collect();
            let uf: Vec<f64> = us.iter().flat_map(|u| u.to_array()).collect();
            let wf: Vec<f64> = ws.iter().flat_map(|w| w.iter().copied()).collect();
            step_many_flat_on(level, &d, &mut flat, &uf, Some(&wf));
            let bits: Vec<u64> = flat.iter().map(|v| v.to_bits()).collect();
            assert_eq!(bits, want, "flat, {level:?}");
        }
    }

    #[test]
    fn a_level_the_processor_lacks_is_refused() {
        for level in Isa::ALL {
            if !level.is_available() {
                let e = isa::set_isa(Some(level)).unwrap_err().to_string();
                assert!(e.contains("isa") && e.contains(level.name()), "{e}");
            }
        }
        assert!(isa::set_isa(None).is_ok());
    }

    #[test]
    #[should_panic(expected = "one Inputs per State")]
    fn mismatched_lengths_panic() {
        let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
        let (mut xs, us, _) = fleet(&d, 3);
        step_many(&d, &mut xs, &us[..2], None);
    }
}
