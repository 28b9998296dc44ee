//! The Dryden gusts of up to [`LANES`] aircraft stepped together in lanes
//! ([`WindModel::sample_lanes_gathered`]), for the one closed-loop step over a group
//! ([`crate::sim::group::step_group`]).
//!
//! The lanes run the arithmetic of [`DrydenGusts::step`] and [`WindModel::sample`] (the same
//! generic functions: [`second_order_q_terms`], [`cholesky2`], the filter updates,
//! [`gust_of`], the crate's exp kernel and [`mat_vec`]), so every lane has the bits of that
//! aircraft's own step. They cover the usual case only: every normalised step
//! `h = Va dt / L` positive and at most [`SERIES_SHORT_H`] (the book's rows at airspeeds to
//! about 30 m/s with dt = 0.01 s), and `L_u = L_v` in effect (bitwise equal `h_u`, `h_v`:
//! the low- and medium-altitude rows). Any other group is stepped aircraft by aircraft,
//! which gives the same bits.

use super::{
    DrydenGusts, SERIES_SHORT_H, SERIES_SHORT_TERMS, WindModel, cholesky2, gust_of, lateral_update,
    longitudinal_update, normal, second_order_q_terms,
};
#[cfg(test)]
use crate::lane::isa;
use crate::lane::isa::Isa;
use crate::lane::{F4, LANES, Lane, V3, mat_vec};
#[cfg(test)]
use nalgebra::{Matrix3, Vector3};

/// The normalised steps `(h_v, h_w)` of one generator at airspeed `va` over `dt` when its
/// step takes the lanes' path (see the module notes), else `None`.
#[inline]
fn lane_steps(g: &DrydenGusts, va: f64, dt: f64) -> Option<(f64, f64)> {
    // The guard of `DrydenGusts::step`: a frozen gust is stepped alone.
    if !(va.is_finite() && va > 0.0 && dt.is_finite() && dt > 0.0) {
        return None;
    }
    let s = va * dt;
    let p = &g.params;
    let (hu, hv, hw) = (s / p.l_u, s / p.l_v, s / p.l_w);
    let short = |h: f64| h > 0.0 && h <= SERIES_SHORT_H;
    (hu.to_bits() == hv.to_bits() && short(hv) && short(hw)).then_some((hv, hw))
}

/// What the lanes' arithmetic reads: steps, filter states, normal draws, intensities,
/// rotations body to NED and steady winds, one lane per aircraft.
struct GustLanes {
    hv: F4,
    hw: F4,
    /// Whether every lane has `h_w` bitwise equal to `h_v` (its decay and noise factor
    /// are then those of `h_v`, as [`DrydenGusts::step`] reuses them).
    w_is_v: bool,
    x_u: F4,
    x_v: [F4; 2],
    x_w: [F4; 2],
    /// Draws: u, v (two), w (two).
    n: [F4; 5],
    sigma: [F4; 3],
    r: [[F4; 3]; 3],
    steady: V3,
}

/// The filters' new states and the total winds (NED).
struct GustOut {
    x_u: F4,
    x_v: [F4; 2],
    x_w: [F4; 2],
    wind: V3,
}

/// One step of the filters of every lane, and the total wind: [`DrydenGusts::step`] on its
/// short-series path, then `steady + R gust` as [`WindModel::sample`].
#[inline(always)]
fn step_lanes(g: &GustLanes) -> GustOut {
    let ev = crate::math::exp(-g.hv);
    let qv = second_order_q_terms::<F4, SERIES_SHORT_TERMS>(g.hv);
    let lv = cholesky2(qv);
    let (ew, lw) = if g.w_is_v {
        (ev, lv)
    } else {
        (
            crate::math::exp(-g.hw),
            cholesky2(second_order_q_terms::<F4, SERIES_SHORT_TERMS>(g.hw)),
        )
    };
    // `h_u = h_v`: the u filter's noise variance is the first covariance entry.
    let x_u = longitudinal_update(g.x_u, ev, qv[0], g.n[0]);
    let x_v = lateral_update(g.x_v, g.hv, ev, lv, g.n[1], g.n[2]);
    let x_w = lateral_update(g.x_w, g.hw, ew, lw, g.n[3], g.n[4]);
    let gust = gust_of(g.sigma, x_u, x_v, x_w);
    let rg = mat_vec(&g.r, &gust);
    GustOut {
        x_u,
        x_v,
        x_w,
        wind: std::array::from_fn(|k| g.steady[k] + rg[k]),
    }
}

/// [`step_lanes`] compiled for `isa` when the processor has it (AVX2 registers hold the
/// four lanes), else for the SSE2 baseline; bit-identical across levels.
fn step_lanes_on(isa: Isa, g: &GustLanes) -> GustOut {
    crate::lane::isa::on_level!(isa, |g: &GustLanes = g| -> GustOut { step_lanes(g) })
}

impl WindModel {
    /// [`WindModel::sample_lanes_gathered`] with the rotations given one matrix per model
    /// and the winds returned one vector per lane (for the tests).
    #[cfg(test)]
    pub(crate) fn sample_lanes(
        models: &mut [Option<&mut WindModel>],
        r: &[Matrix3<f64>],
        va: &[f64],
        dt: f64,
    ) -> Option<[Vector3<f64>; LANES]> {
        Self::sample_lanes_on(isa::active(), models, r, va, dt)
    }

    /// [`WindModel::sample_lanes`] on the instruction-set level `isa`.
    #[cfg(test)]
    pub(crate) fn sample_lanes_on(
        isa: Isa,
        models: &mut [Option<&mut WindModel>],
        r: &[Matrix3<f64>],
        va: &[f64],
        dt: f64,
    ) -> Option<[Vector3<f64>; LANES]> {
        let n = models.len();
        assert!(r.len() == n);
        let src = |l: usize| if l < n { l } else { 0 };
        let r: [[F4; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|k| F4::from_fn(|l| r[src(l)][(i, k)])));
        let wind = Self::sample_lanes_gathered(isa, models, &r, va, dt)?;
        Some(std::array::from_fn(|l| {
            Vector3::new(wind[0].lane(l), wind[1].lane(l), wind[2].lane(l))
        }))
    }

    /// [`WindModel::sample`]`(R_j, va[j], dt)` of each `models[j]` (at most [`LANES`],
    /// every entry `Some`; `R_j` is lane `j` of the rotations body to NED `r`, row-major,
    /// whose lanes beyond the models repeat the first), the gusts of all of them stepped
    /// together in lanes, on the instruction-set level `isa` (a level the processor lacks
    /// runs on SSE2; the result does not depend on it). Lane `j` of the winds (NED)
    /// returned is bit-identical to sampling `models[j]` alone. `None`, with nothing
    /// advanced, when a model has no gusts or a step is off the lanes' path (module
    /// notes): the caller then samples each alone.
    pub(crate) fn sample_lanes_gathered(
        isa: Isa,
        models: &mut [Option<&mut WindModel>],
        r: &[[F4; 3]; 3],
        va: &[f64],
        dt: f64,
    ) -> Option<V3> {
        let n = models.len();
        assert!(n <= LANES && va.len() == n);
        if n == 0 {
            return None;
        }
        let mut hv = [0.0; LANES];
        let mut hw = [0.0; LANES];
        let mut steady = [[0.0; LANES]; 3];
        let mut gusts: [Option<&mut DrydenGusts>; LANES] = [None, None, None, None];
        for (j, m) in models.iter_mut().enumerate() {
            let m = m.as_deref_mut()?;
            for (k, c) in steady.iter_mut().enumerate() {
                c[j] = m.steady_ned[k];
            }
            let g = m.gusts.as_mut()?;
            (hv[j], hw[j]) = lane_steps(g, va[j], dt)?;
            gusts[j] = Some(g);
        }
        // Every model is on the lanes' path: draw, and gather the columns. Columns: x_u,
        // x_v (2), x_w (2), the five draws, sigma_u, sigma_v, sigma_w.
        let mut c = [[0.0; LANES]; 13];
        for (j, g) in gusts.iter_mut().take(n).enumerate() {
            let g = g.as_deref_mut().expect("set above");
            let [ru, rv, rw] = &mut g.rngs;
            // One draw for u and two each for v and w, in the order `step` makes them.
            let draws = [normal(ru), normal(rv), normal(rv), normal(rw), normal(rw)];
            let p = &g.params;
            let col = [
                g.x_u, g.x_v[0], g.x_v[1], g.x_w[0], g.x_w[1], draws[0], draws[1], draws[2],
                draws[3], draws[4], p.sigma_u, p.sigma_v, p.sigma_w,
            ];
            for (ck, v) in c.iter_mut().zip(col) {
                ck[j] = v;
            }
        }
        // Lanes beyond the models repeat the first (their results are dropped).
        for l in n..LANES {
            for ck in c.iter_mut().chain(steady.iter_mut()) {
                ck[l] = ck[0];
            }
            hv[l] = hv[0];
            hw[l] = hw[0];
        }
        let w_is_v = (0..n).all(|j| hw[j].to_bits() == hv[j].to_bits());
        let input = GustLanes {
            hv: F4(hv),
            hw: F4(hw),
            w_is_v,
            x_u: F4(c[0]),
            x_v: [F4(c[1]), F4(c[2])],
            x_w: [F4(c[3]), F4(c[4])],
            n: [F4(c[5]), F4(c[6]), F4(c[7]), F4(c[8]), F4(c[9])],
            sigma: [F4(c[10]), F4(c[11]), F4(c[12])],
            r: *r,
            steady: steady.map(F4),
        };
        let out = step_lanes_on(isa, &input);
        for (j, g) in gusts.iter_mut().take(n).enumerate() {
            let g = g.as_deref_mut().expect("set above");
            g.x_u = out.x_u.lane(j);
            g.x_v = [out.x_v[0].lane(j), out.x_v[1].lane(j)];
            g.x_w = [out.x_w[0].lane(j), out.x_w[1].lane(j)];
        }
        Some(out.wind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::{DrydenParams, GustIntensity};

    fn model(seed: u64, intensity: GustIntensity, agl: f64) -> WindModel {
        WindModel::from_table(Vector3::new(1.5, -3.0, 0.2), intensity, agl, seed).unwrap()
    }

    fn rotation(k: usize) -> Matrix3<f64> {
        let a = 0.3 + 0.7 * k as f64;
        nalgebra::Rotation3::from_euler_angles(0.2 * a.sin(), 0.1 * a.cos(), a).into_inner()
    }

    /// Groups stepped in lanes give, step by step and bit for bit, the winds and gust
    /// states of each model sampled alone: low altitude (L_w differs from L_v), medium
    /// altitude (all L equal), mixed intensities, groups of 2-4, airspeeds that vary, on
    /// every instruction-set level this processor has.
    #[test]
    fn lanes_equal_each_model_alone() {
        let levels = Isa::available();
        assert!(levels.contains(&Isa::Sse2));
        let cases = [(50.0, 4), (600.0, 4), (150.0, 3), (150.0, 2)];
        for (level, (agl, n)) in levels.iter().flat_map(|&l| cases.map(|c| (l, c))) {
            let intensities = [
                GustIntensity::Light,
                GustIntensity::Moderate,
                GustIntensity::Moderate,
                GustIntensity::Light,
            ];
            let mut a: Vec<WindModel> = (0..n)
                .map(|j| model(10 + j as u64, intensities[j], agl))
                .collect();
            let mut b = a.clone();
            for step in 0..500 {
                let r: Vec<_> = (0..n).map(|j| rotation(step + 3 * j)).collect();
                let va: Vec<f64> = (0..n)
                    .map(|j| 22.0 + 4.0 * ((step + j) as f64 * 0.05).sin())
                    .collect();
                let mut models: Vec<Option<&mut WindModel>> = a.iter_mut().map(Some).collect();
                let lanes = WindModel::sample_lanes_on(level, &mut models, &r, &va, 0.01)
                    .expect("on the lanes' path");
                for j in 0..n {
                    let alone = b[j].sample(&r[j], va[j], 0.01);
                    for k in 0..3 {
                        assert_eq!(
                            lanes[j][k].to_bits(),
                            alone[k].to_bits(),
                            "{}, step {step}",
                            level.name()
                        );
                    }
                    let (ga, gb) = (a[j].gusts.as_ref().unwrap(), b[j].gusts.as_ref().unwrap());
                    assert_eq!(ga.x_u.to_bits(), gb.x_u.to_bits());
                    assert_eq!(ga.x_w[1].to_bits(), gb.x_w[1].to_bits());
                }
            }
        }
    }

    /// Off the lanes' path (no gusts, a frozen gust at zero airspeed, a long step, or
    /// L_u != L_v) nothing is drawn or advanced and the caller is told to step alone.
    #[test]
    fn off_the_path_advances_nothing() {
        let r = [rotation(0), rotation(1)];
        let cases: [(WindModel, f64, f64); 4] = [
            (
                WindModel::steady(Vector3::new(0.0, 3.0, 0.0)).unwrap(),
                25.0,
                0.01,
            ),
            (model(1, GustIntensity::Light, 150.0), 0.0, 0.01),
            (model(1, GustIntensity::Light, 150.0), 25.0, 1.0),
            (
                WindModel::with_gusts(
                    Vector3::zeros(),
                    DrydenParams::new(100.0, 200.0, 50.0, 1.0, 1.0, 0.7).unwrap(),
                    1,
                )
                .unwrap(),
                25.0,
                0.01,
            ),
        ];
        for (odd, va, dt) in cases {
            let mut first = model(7, GustIntensity::Light, 150.0);
            let mut second = odd.clone();
            let before = (first.clone(), second.clone());
            let mut models = [Some(&mut first), Some(&mut second)];
            assert!(WindModel::sample_lanes(&mut models, &r, &[25.0, va], dt).is_none());
            // The same next sample as the untouched copies: nothing was consumed.
            let (mut f0, mut s0) = before;
            assert_eq!(
                first.sample(&r[0], 25.0, 0.01),
                f0.sample(&r[0], 25.0, 0.01)
            );
            assert_eq!(second.sample(&r[1], va, dt), s0.sample(&r[1], va, dt));
        }
    }
}
