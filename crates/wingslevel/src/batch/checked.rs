//! A batch step with the checks of [`Dynamics::step_checked`] on every row
//! ([`step_many_flat_checked`]): the form the Python binding's `Dynamics.step_batch` uses.
//!
//! The checks run inside the same parallel pass as the step, chunk by chunk. Each chunk
//! first tests all of its values for finiteness in one pass ([`all_finite`]) and each row
//! for the rest (quaternion norm, input limits); these are the predicates the detailed
//! validators themselves start with ([`crate::state::state_ok`], [`Dynamics::inputs_ok`]).
//! Only a chunk that fails them is checked row by row with the detailed checks, which
//! decide, and an error is kept only for its first refused row of each check.

use super::{CHUNK, chunk_rows, flat_rows, step_rows_flat_on};
use crate::dynamics::{Dynamics, check_wind};
use crate::error::Error;
use crate::lane::isa::{self, Isa};
use crate::state::{Inputs, State, all_finite, quat_norm_ok, validate_state};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Which check refused a row of [`step_many_flat_checked`], in the order they apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RowCheck {
    /// The state before the step ([`validate_state`]).
    State,
    /// The inputs ([`Dynamics::check_inputs`]).
    Inputs,
    /// The wind ([`check_wind`]).
    Wind,
    /// The state after the step ([`Dynamics::check_next`]).
    Next,
}

/// A row refused by [`step_many_flat_checked`]: its index, the check and the error that
/// check gives for that row alone.
#[derive(Debug, thiserror::Error)]
#[error("row {row} ({check:?}): {error}")]
pub struct RowError {
    /// The row (0-based).
    pub row: usize,
    /// The check that refused it.
    pub check: RowCheck,
    /// The error of that check for that row.
    #[source]
    pub error: Error,
}

/// [`super::step_many_flat`] with every row checked as [`Dynamics::step_checked`] checks
/// one aircraft: the states, then the inputs, then the winds before the step, and the new
/// states after it.
///
/// A refused batch changes nothing: if any row is refused, every row of `states` is left
/// as it was. The error is the first refused row (lowest index) of the first check, in
/// the order of [`RowCheck`], that refuses any row: the same row and error as checking
/// every state, then every input, then every wind, stepping, and then checking every new
/// state, one row at a time. An accepted batch is bit-identical to
/// [`super::step_many_flat`].
///
/// # Panics
/// As [`super::step_many_flat`], if the slices do not have one row per state.
pub fn step_many_flat_checked(
    d: &Dynamics,
    states: &mut [f64],
    inputs: &[f64],
    winds: Option<&[f64]>,
) -> Result<(), RowError> {
    step_many_flat_checked_on(isa::active(), d, states, inputs, winds)
}

/// [`step_many_flat_checked`] on the instruction-set level `isa` (as
/// [`super::step_many_on`]).
///
/// # Panics
/// As [`step_many_flat_checked`].
pub fn step_many_flat_checked_on(
    isa: Isa,
    d: &Dynamics,
    states: &mut [f64],
    inputs: &[f64],
    winds: Option<&[f64]>,
) -> Result<(), RowError> {
    let n = flat_rows(states, inputs, winds);
    let body = |(k, xs): (usize, &mut [f64])| {
        let (i0, us, ws) = chunk_rows(k, xs, inputs, winds);
        check_and_step(isa, d, i0, xs, us, ws)
    };
    let mut chunks: Vec<Chunk> = if n <= CHUNK {
        states
            .chunks_mut(13 * CHUNK)
            .enumerate()
            .map(body)
            .collect()
    } else {
        states
            .par_chunks_mut(13 * CHUNK)
            .enumerate()
            .map(body)
            .collect()
    };
    // The first refusal in the order of the checks, then of the rows (the chunks are in
    // row order, and each holds its own first refusal of each check).
    let first = chunks
        .iter_mut()
        .flat_map(|c| c.refused.iter_mut())
        .filter(|r| r.is_some())
        .min_by_key(|r| r.as_ref().map(|e| (e.check, e.row)));
    let Some(refusal) = first.and_then(Option::take) else {
        return Ok(());
    };
    // Refused: every stepped chunk back as it was.
    for (xs, c) in states.chunks_mut(13 * CHUNK).zip(&chunks) {
        if let Some(before) = &c.before {
            xs.copy_from_slice(before);
        }
    }
    Err(refusal)
}

/// What one chunk of [`step_many_flat_checked`] found: its first refused row of each check
/// (in the order of [`RowCheck`]), and its rows as they were if it was stepped.
struct Chunk {
    refused: [Option<RowError>; 4],
    before: Option<Vec<f64>>,
}

/// Check the rows of one chunk (its first row is row `i0` of the batch) and, if none is
/// refused, step them and check the new states.
fn check_and_step(
    isa: Isa,
    d: &Dynamics,
    i0: usize,
    xs: &mut [f64],
    us: &[f64],
    ws: Option<&[f64]>,
) -> Chunk {
    let mut refused: [Option<RowError>; 4] = Default::default();
    // The quick tests decide only that every row passes; where they do not, the detailed
    // checks decide, row by row.
    if !accepted(d, xs, us, ws) {
        refuse_rows(d, i0, xs, us, ws, &mut refused);
        if refused.iter().any(Option::is_some) {
            return Chunk {
                refused,
                before: None,
            };
        }
    }
    let before = xs.to_vec();
    step_rows_flat_on(isa, d, xs, us, ws);
    if !(all_finite(xs) && rows(xs).all(quat_norm_ok)) {
        for (j, (next, x)) in rows(xs).zip(rows(&before)).enumerate() {
            if let Err(e) = d.check_next(&State::from(*x), &State::from(*next)) {
                refused[RowCheck::Next as usize].get_or_insert(RowError {
                    row: i0 + j,
                    check: RowCheck::Next,
                    error: e,
                });
            }
        }
    }
    Chunk {
        refused,
        before: Some(before),
    }
}

/// The rows of 13 values of a chunk of states.
fn rows(xs: &[f64]) -> impl Iterator<Item = &[f64; 13]> {
    xs.chunks_exact(13)
        .map(|r| r.try_into().expect("rows of 13"))
}

/// Whether every row of a chunk passes the checks before the step: the same tests as
/// [`crate::state::state_ok`], [`Dynamics::inputs_ok`] and [`check_wind`] row by row, with the
/// finiteness of the whole chunk tested in one pass.
fn accepted(d: &Dynamics, xs: &[f64], us: &[f64], ws: Option<&[f64]>) -> bool {
    all_finite(xs)
        && all_finite(us)
        && ws.is_none_or(all_finite)
        && rows(xs).all(quat_norm_ok)
        && us
            .chunks_exact(4)
            .all(|u| d.inputs_in_limits(u.try_into().expect("rows of 4")))
}

/// The first refused row of each check before the step, with its error, by the detailed
/// checks (for a chunk that is not [`accepted`]).
fn refuse_rows(
    d: &Dynamics,
    i0: usize,
    xs: &[f64],
    us: &[f64],
    ws: Option<&[f64]>,
    refused: &mut [Option<RowError>; 4],
) {
    let mut refuse = |check: RowCheck, j: usize, error: Error| {
        refused[check as usize].get_or_insert(RowError {
            row: i0 + j,
            check,
            error,
        });
    };
    for (j, x) in rows(xs).enumerate() {
        if let Err(e) = validate_state(&State::from(*x)) {
            refuse(RowCheck::State, j, e);
        }
        let u = Inputs::from_array(std::array::from_fn(|c| us[4 * j + c]));
        if let Err(e) = d.check_inputs(&u) {
            refuse(RowCheck::Inputs, j, e);
        }
        if let Some(w) = ws {
            let w = Vector3::new(w[3 * j], w[3 * j + 1], w[3 * j + 2]);
            if let Err(e) = check_wind(&w) {
                refuse(RowCheck::Wind, j, e);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AircraftParams;
    use crate::trim::trim;

    /// A batch of `n` trimmed aircraft, spread out, with their inputs and winds.
    fn batch(n: usize) -> (Dynamics, Vec<f64>, Vec<f64>, Vec<f64>) {
        let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).expect("dynamics");
        let t = trim(&d, 25.0, 0.0, f64::INFINITY).expect("trim");
        let mut xs = Vec::with_capacity(13 * n);
        let mut us = Vec::with_capacity(4 * n);
        let mut ws = Vec::with_capacity(3 * n);
        for i in 0..n {
            let mut x = t.state;
            x[0] = i as f64;
            x[10] = 0.01 * (i % 7) as f64;
            xs.extend_from_slice(x.as_slice());
            us.extend_from_slice(&t.inputs.to_array());
            ws.extend_from_slice(&[0.0, 0.5 * (i % 5) as f64, 0.0]);
        }
        (d, xs, us, ws)
    }

    /// Row by row, as the checks are specified: every state, every input, every wind,
    /// the step, every new state.
    fn one_by_one(d: &Dynamics, xs: &[f64], us: &[f64], ws: &[f64]) -> Result<Vec<f64>, RowError> {
        let n = xs.len() / 13;
        let x = |i: usize| State::from_column_slice(&xs[13 * i..13 * i + 13]);
        let u = |i: usize| Inputs::from_array(std::array::from_fn(|c| us[4 * i + c]));
        let w = |i: usize| Vector3::from_column_slice(&ws[3 * i..3 * i + 3]);
        let fail = |row, check, error| RowError { row, check, error };
        for i in 0..n {
            validate_state(&x(i)).map_err(|e| fail(i, RowCheck::State, e))?;
        }
        for i in 0..n {
            d.check_inputs(&u(i))
                .map_err(|e| fail(i, RowCheck::Inputs, e))?;
        }
        for i in 0..n {
            check_wind(&w(i)).map_err(|e| fail(i, RowCheck::Wind, e))?;
        }
        let mut out = Vec::with_capacity(xs.len());
        for i in 0..n {
            let next = d.step(&x(i), &u(i), &w(i));
            d.check_next(&x(i), &next)
                .map_err(|e| fail(i, RowCheck::Next, e))?;
            out.extend_from_slice(next.as_slice());
        }
        Ok(out)
    }

    /// The batch against the row-by-row reference: the same bits when accepted; when
    /// refused, the same row, check and message, and the states untouched.
    fn agree(d: &Dynamics, xs: &[f64], us: &[f64], ws: &[f64]) {
        let expected = one_by_one(d, xs, us, ws);
        for isa in Isa::available() {
            let mut got = xs.to_vec();
            let r = step_many_flat_checked_on(isa, d, &mut got, us, Some(ws));
            match (&expected, r) {
                (Ok(e), Ok(())) => assert!(
                    e.iter().zip(&got).all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{isa:?}: accepted batch differs from the rows stepped alone"
                ),
                (Err(e), Err(g)) => {
                    assert_eq!((e.row, e.check), (g.row, g.check), "{isa:?}");
                    assert_eq!(e.error.to_string(), g.error.to_string(), "{isa:?}");
                    assert!(
                        xs.iter().zip(&got).all(|(a, b)| a.to_bits() == b.to_bits()),
                        "{isa:?}: a refused batch changed the states"
                    );
                }
                (e, g) => panic!("{isa:?}: expected {e:?}, got {g:?}"),
            }
        }
    }

    #[test]
    fn accepted_batches_are_the_unchecked_step() {
        // Below and above one chunk, and a ragged last chunk and group.
        for n in [1, 5, CHUNK, 2 * CHUNK + 7] {
            let (d, xs, us, ws) = batch(n);
            agree(&d, &xs, &us, &ws);
            let mut a = xs.clone();
            let mut b = xs.clone();
            step_many_flat_checked(&d, &mut a, &us, Some(&ws)).expect("accepted");
            super::super::step_many_flat(&d, &mut b, &us, Some(&ws));
            assert!(a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
    }

    #[test]
    fn refusals_are_those_of_the_rows_checked_in_order() {
        let n = 3 * CHUNK + 5;
        let (d, xs, us, ws) = batch(n);
        let limit = d.params().limits.delta_a_max;
        // (row, column, value) edits of states (13), inputs (4) or winds (3).
        type Edit = (&'static str, usize, usize, f64);
        let cases: Vec<Vec<Edit>> = vec![
            vec![("x", 700, 4, f64::NAN)],
            vec![
                ("x", 9, 6, 0.0),
                ("x", 9, 7, 0.0),
                ("x", 9, 8, 0.0),
                ("x", 9, 9, 0.0),
            ],
            vec![("u", 3, 3, 1.5)],
            vec![("u", 600, 1, 2.0 * limit)],
            vec![("u", 772, 0, f64::INFINITY)],
            vec![("w", 2, 1, f64::NAN)],
            // A later row's bad state comes before an earlier row's bad input or wind.
            vec![
                ("u", 1, 1, 2.0 * limit),
                ("x", 770, 0, f64::NAN),
                ("w", 0, 0, f64::NAN),
            ],
            // The first refused row of the first check, across chunks.
            vec![
                ("u", 771, 3, -0.1),
                ("u", 300, 3, 2.0),
                ("u", 299, 2, f64::NAN),
            ],
            // Rates too large to integrate: refused after the step.
            vec![("x", 500, 10, 1e200), ("x", 20, 11, 1e200)],
        ];
        for edits in cases {
            let (mut x, mut u, mut w) = (xs.clone(), us.clone(), ws.clone());
            for &(what, row, col, v) in &edits {
                match what {
                    "x" => x[13 * row + col] = v,
                    "u" => u[4 * row + col] = v,
                    _ => w[3 * row + col] = v,
                }
            }
            assert!(one_by_one(&d, &x, &u, &w).is_err(), "{edits:?} is refused");
            agree(&d, &x, &u, &w);
        }
    }
}
