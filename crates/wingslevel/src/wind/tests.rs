//! Tests of the wind model: table, validation, exact discretisation, statistics (std,
//! autocorrelation, PSD), determinism and the steady / frozen edge cases.

use super::*;
use std::f64::consts::PI;

/// Test parameters with distinct lengths and sigmas per axis, so that an axis swap or a
/// wrong length shows. Short lengths keep the statistical tests fast: with Va = 25 the
/// correlation times are 0.8, 1.2 and 1.6 s.
fn test_params() -> DrydenParams {
    DrydenParams::new(20.0, 30.0, 40.0, 1.0, 1.5, 2.0).unwrap()
}

fn simulate(params: DrydenParams, va: f64, dt: f64, n: usize, seed: u64) -> Vec<Vector3<f64>> {
    let mut g = DrydenGusts::new(params, seed).unwrap();
    (0..n).map(|_| g.step(va, dt)).collect()
}

fn axis(xs: &[Vector3<f64>], i: usize) -> Vec<f64> {
    xs.iter().map(|v| v[i]).collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn std(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
}

/// Biased autocovariance estimate at integer lag `k` (mean removed).
fn autocov(x: &[f64], k: usize) -> f64 {
    let m = mean(x);
    let n = x.len();
    (0..n - k).map(|i| (x[i] - m) * (x[i + k] - m)).sum::<f64>() / (n - k) as f64
}

fn arg_name(e: Error) -> String {
    match e {
        Error::Argument { name, .. } => name,
        other => panic!("expected Error::Argument, got {other:?}"),
    }
}

// ---------------------------------------------------------------- table and validation

#[test]
fn table_rows_match_beard_mclain_table_4_1() {
    use AltitudeBand::*;
    use GustIntensity::*;
    let row = |i, b| {
        let p = DrydenParams::from_band(i, b);
        [p.l_u, p.l_v, p.l_w, p.sigma_u, p.sigma_v, p.sigma_w]
    };
    assert_eq!(row(Light, Low), [200.0, 200.0, 50.0, 1.06, 1.06, 0.7]);
    assert_eq!(row(Moderate, Low), [200.0, 200.0, 50.0, 2.12, 2.12, 1.4]);
    assert_eq!(row(Light, Medium), [533.0, 533.0, 533.0, 1.5, 1.5, 1.5]);
    assert_eq!(row(Moderate, Medium), [533.0, 533.0, 533.0, 3.0, 3.0, 3.0]);
    assert_eq!(row(None, Low), [200.0, 200.0, 50.0, 0.0, 0.0, 0.0]);
    assert_eq!(row(None, Medium), [533.0, 533.0, 533.0, 0.0, 0.0, 0.0]);
    for b in [Low, Medium] {
        for i in [None, Light, Moderate] {
            DrydenParams::from_band(i, b).validate().unwrap();
        }
    }
}

#[test]
fn altitude_band_switches_at_300_m() {
    assert_eq!(AltitudeBand::from_agl(0.0).unwrap(), AltitudeBand::Low);
    assert_eq!(AltitudeBand::from_agl(150.0).unwrap(), AltitudeBand::Low);
    assert_eq!(AltitudeBand::from_agl(299.9).unwrap(), AltitudeBand::Low);
    assert_eq!(AltitudeBand::from_agl(300.0).unwrap(), AltitudeBand::Medium);
    assert_eq!(
        AltitudeBand::from_agl(2000.0).unwrap(),
        AltitudeBand::Medium
    );
    assert_eq!(AltitudeBand::Low.table_altitude_m(), 50.0);
    assert_eq!(AltitudeBand::Medium.table_altitude_m(), 600.0);
    let p = DrydenParams::from_agl(GustIntensity::Light, 150.0).unwrap();
    assert_eq!(p.l_w, 50.0);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(arg_name(AltitudeBand::from_agl(bad).unwrap_err()), "agl_m");
        assert_eq!(
            arg_name(
                WindModel::from_table(Vector3::zeros(), GustIntensity::Light, bad, 1).unwrap_err()
            ),
            "agl_m"
        );
    }
}

#[test]
fn validation_names_the_field() {
    let ok = [20.0, 30.0, 40.0, 1.0, 1.5, 2.0];
    let names = ["l_u", "l_v", "l_w", "sigma_u", "sigma_v", "sigma_w"];
    for (i, name) in names.iter().enumerate() {
        let bads: &[f64] = if i < 3 {
            &[0.0, -5.0, f64::NAN, f64::INFINITY]
        } else {
            &[-0.1, f64::NAN, f64::INFINITY]
        };
        for &bad in bads {
            let mut v = ok;
            v[i] = bad;
            let e = DrydenParams::new(v[0], v[1], v[2], v[3], v[4], v[5]).unwrap_err();
            assert_eq!(arg_name(e), *name, "value {bad}");
            // Hand-built (public fields) parameters are caught by the generator too.
            let p = DrydenParams {
                l_u: v[0],
                l_v: v[1],
                l_w: v[2],
                sigma_u: v[3],
                sigma_v: v[4],
                sigma_w: v[5],
            };
            assert_eq!(arg_name(DrydenGusts::new(p, 0).unwrap_err()), *name);
            let mut g = DrydenGusts::new(test_params(), 0).unwrap();
            assert_eq!(arg_name(g.set_params(p).unwrap_err()), *name);
        }
    }
    // Zero sigma is allowed (no turbulence on that axis).
    DrydenParams::new(1.0, 1.0, 1.0, 0.0, 0.0, 0.0).unwrap();
    let e = WindModel::steady(Vector3::new(1.0, f64::NAN, 0.0)).unwrap_err();
    assert_eq!(arg_name(e), "steady_ned");
    let e =
        WindModel::with_gusts(Vector3::new(f64::INFINITY, 0.0, 0.0), test_params(), 0).unwrap_err();
    assert_eq!(arg_name(e), "steady_ned");
    assert_eq!(arg_name(test_params().psd(0.0, 1.0).unwrap_err()), "va");
    assert_eq!(
        arg_name(test_params().psd(25.0, -1.0).unwrap_err()),
        "omega_rad_s"
    );
    assert_eq!(
        arg_name(test_params().autocorrelation(-1.0, 1.0).unwrap_err()),
        "va"
    );
}

// ---------------------------------------------------------------- exact discretisation

/// Simpson quadrature of `2 int_0^h s^k e^{-2s} ds`.
fn q_quadrature(h: f64, k: i32) -> f64 {
    let n = 20_000;
    let dx = h / n as f64;
    let f = |s: f64| 2.0 * s.powi(k) * (-2.0 * s).exp();
    let mut sum = f(0.0) + f(h);
    for i in 1..n {
        sum += f(i as f64 * dx) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * dx / 3.0
}

#[test]
fn discrete_noise_covariance_is_the_exact_integral() {
    for h in [1e-4, 1e-2, 0.2, 0.49999, 0.5, 0.8, 3.0, 20.0] {
        let q = second_order_q(h);
        for (k, &qk) in q.iter().enumerate() {
            let exact = q_quadrature(h, k as i32);
            let rel = (qk - exact).abs() / exact;
            assert!(
                rel < 1e-9,
                "h = {h}, k = {k}: {qk} vs {exact} (rel {rel:e})"
            );
        }
        let (phi, q0) = first_order(h);
        assert!((phi - (-h).exp()).abs() < 1e-15);
        assert!((q0 - q[0]).abs() < 1e-14 * q[0].max(1e-300) + 1e-300);
    }
    // Tiny h: leading terms 2h, h^2, 2h^3/3 without cancellation; Cholesky stays real.
    let h = 1e-7;
    let q = second_order_q(h);
    assert!((q[0] / (2.0 * h) - 1.0).abs() < 1e-6);
    assert!((q[1] / (h * h) - 1.0).abs() < 1e-6);
    assert!((q[2] / (2.0 * h * h * h / 3.0) - 1.0).abs() < 1e-6);
    let (_, _, l22) = cholesky2(q);
    assert!((l22 * l22 / (h * h * h / 6.0) - 1.0).abs() < 1e-5, "{l22}");
}

/// The series of `second_order_q` as it was first written (two divisions per term, one
/// pass per k): the division-free single pass agrees with it to a few ulp.
#[test]
fn noise_covariance_series_matches_the_divided_form() {
    let reference = |h: f64| {
        let mut q = [0.0; 3];
        for (k, qk) in q.iter_mut().enumerate() {
            let mut c = 2.0 * h.powi(k as i32 + 1);
            let mut sum = 0.0;
            for n in 0..60 {
                let term = c / (n + k + 1) as f64;
                sum += term;
                if term.abs() <= 1e-18 * sum.abs() {
                    break;
                }
                c *= -2.0 * h / (n + 1) as f64;
            }
            *qk = sum;
        }
        q
    };
    let mut worst = 0.0f64;
    for i in 0..20_000 {
        // log-spaced 1e-9 .. 0.5
        let h = 1e-9 * (0.5e9f64).powf(i as f64 / 20_000.0);
        let (a, b) = (second_order_q(h), reference(h));
        for k in 0..3 {
            worst = worst.max((a[k] - b[k]).abs() / b[k]);
        }
    }
    assert!(worst < 1e-15, "worst relative difference {worst:e}");
}

/// The fixed-length series used for small `h` gives exactly the bits of the adaptive one.
#[test]
fn fixed_length_series_has_the_adaptive_bits() {
    let adaptive = |h: f64| {
        let hk = [h, h * h, h * h * h];
        let mut q = [0.0; 3];
        let mut p = 2.0;
        for n in 0..60 {
            let mut done = true;
            for k in 0..3 {
                let term = p * hk[k] * INV[n + k + 1];
                q[k] += term;
                done &= term.abs() <= 1e-18 * q[k].abs();
            }
            if done {
                break;
            }
            p *= -2.0 * h * INV[n + 1];
        }
        q
    };
    let n = 400_000;
    for i in 0..=n {
        // log-spaced 1e-12 .. SERIES_FIXED_H, plus the bound itself
        let h = 1e-12 * (SERIES_FIXED_H / 1e-12).powf(i as f64 / n as f64);
        let h = if i == n { SERIES_FIXED_H } else { h };
        let (a, b) = (second_order_q(h), adaptive(h));
        for k in 0..3 {
            assert_eq!(a[k].to_bits(), b[k].to_bits(), "h = {h:e}, k = {k}");
        }
    }
    // Linear sweeps of the short series' range and across its bound, and the floats
    // next to both bounds.
    let mut hs: Vec<f64> = (1..=200_000)
        .map(|i| SERIES_SHORT_H * i as f64 / 200_000.0)
        .chain((0..=20_000).map(|i| SERIES_SHORT_H * (0.99 + 0.02 * i as f64 / 20_000.0)))
        .collect();
    for b in [SERIES_SHORT_H, SERIES_FIXED_H] {
        let u = b.to_bits();
        hs.extend((u - 50..=u + 50).map(f64::from_bits));
    }
    for h in hs {
        let (a, b) = (second_order_q(h), adaptive(h));
        for k in 0..3 {
            assert_eq!(a[k].to_bits(), b[k].to_bits(), "h = {h:e}, k = {k}");
        }
    }
}

/// `P = Phi P Phi^T + Q` with the continuous stationary covariance for every step: the
/// discrete output variance is sigma^2 exactly, whatever `dt`.
#[test]
fn stationary_covariance_is_invariant_for_any_step() {
    let p = [[1.0, 0.5], [0.5, 0.5]];
    for h in [1e-6, 1e-3, 0.05, 0.5, 1.0, 5.0, 49.0, 60.0] {
        let (e, hh) = if h >= H_FORGET {
            (0.0, 0.0)
        } else {
            ((-h).exp(), h)
        };
        let phi = [[e, 0.0], [e * hh, e]];
        let q = second_order_q(h);
        let qm = [[q[0], q[1]], [q[1], q[2]]];
        for i in 0..2 {
            for j in 0..2 {
                let mut fpf = 0.0;
                for a in 0..2 {
                    for b in 0..2 {
                        fpf += phi[i][a] * p[a][b] * phi[j][b];
                    }
                }
                assert!(
                    (fpf + qm[i][j] - p[i][j]).abs() < 1e-13,
                    "h = {h}, ({i},{j})"
                );
            }
        }
        let (phi1, q1) = first_order(h);
        assert!((phi1 * phi1 + q1 - 1.0).abs() < 1e-15);
    }
    // Output map: C P C^T = 1.
    let c = [LAT_GAIN, -LAT_GAIN * LAT_C];
    let var = c[0] * c[0] * p[0][0] + 2.0 * c[0] * c[1] * p[0][1] + c[1] * c[1] * p[1][1];
    assert!((var - 1.0).abs() < 1e-14, "{var}");
}

/// The step functions themselves (not only the formulas): their linear maps from state
/// and noise, `x' = Phi x + L n`, satisfy `Phi P Phi^T + L L^T = P`, so the output std is
/// sigma for every step size. An Euler (`q = 2h`) or a Tustin discretisation fails here.
#[test]
fn step_functions_preserve_stationary_covariance_for_any_dt() {
    let p = [[1.0, 0.5], [0.5, 0.5]];
    let va = 25.0;
    for dt in [1e-4, 0.01, 0.05, 0.1, 0.5, 1.0, 5.0] {
        for l in [20.0, 50.0, 200.0, 533.0] {
            let h = va * dt / l;
            // u
            let mut x = 1.0;
            step_longitudinal(&mut x, h, 0.0);
            let phi = x;
            let mut x = 0.0;
            step_longitudinal(&mut x, h, 1.0);
            assert!((phi * phi + x * x - 1.0).abs() < 1e-13, "u: dt {dt}, L {l}");
            // v, w: columns of Phi (n = 0) and of L (x = 0)
            let col = |x0: [f64; 2], n1: f64, n2: f64| {
                let mut x = x0;
                step_lateral(&mut x, h, n1, n2);
                x
            };
            let (f0, f1) = (col([1.0, 0.0], 0.0, 0.0), col([0.0, 1.0], 0.0, 0.0));
            let (g0, g1) = (col([0.0; 2], 1.0, 0.0), col([0.0; 2], 0.0, 1.0));
            let phi = [[f0[0], f1[0]], [f0[1], f1[1]]];
            let lm = [[g0[0], g1[0]], [g0[1], g1[1]]];
            for i in 0..2 {
                for j in 0..2 {
                    let mut v = 0.0;
                    for a in 0..2 {
                        v += lm[i][a] * lm[j][a];
                        for b in 0..2 {
                            v += phi[i][a] * p[a][b] * phi[j][b];
                        }
                    }
                    assert!(
                        (v - p[i][j]).abs() < 1e-12,
                        "v: dt {dt}, L {l}, ({i},{j}): {v}"
                    );
                }
            }
        }
    }
}

/// The state-space realisation has the book's transfer function: |H(j omega)|^2 / pi
/// equals the one-sided Dryden PSD, for u and for v / w.
#[test]
fn realisation_matches_dryden_transfer_functions() {
    let p = test_params();
    let va = 25.0;
    for omega in [0.0, 0.1, 0.7, 2.0, 15.0] {
        let psd = p.psd(va, omega).unwrap();
        // u: H = sigma sqrt(2a) / (s + a)
        let a = va / p.l_u;
        let h2 = p.sigma_u.powi(2) * 2.0 * a / (omega * omega + a * a);
        assert!((h2 / PI / psd[0] - 1.0).abs() < 1e-12);
        // v: x1 = sqrt(2a)/(s+a) n, x2 = a/(s+a) x1, y = sigma G (x1 - c x2)
        // => H = sigma G sqrt(2a) ((s + a) - c a) / (s + a)^2, evaluated at s = j omega.
        for (l, sigma, idx) in [(p.l_v, p.sigma_v, 1), (p.l_w, p.sigma_w, 2)] {
            let a = va / l;
            let num2 = (a - LAT_C * a).powi(2) + omega * omega; // |j omega + a (1 - c)|^2
            let den2 = (omega * omega + a * a).powi(2);
            let h2 = (sigma * LAT_GAIN).powi(2) * 2.0 * a * num2 / den2;
            assert!((h2 / PI / psd[idx] - 1.0).abs() < 1e-12, "omega {omega}");
            // and the book's zero: a (1 - c) = a / sqrt(3)
            assert!((a * (1.0 - LAT_C) - a / 3f64.sqrt()).abs() < 1e-14);
        }
    }
    // Integral of the one-sided PSD is sigma^2 (trapezoid on a log grid + tails).
    let n = 200_000;
    let (w0, w1) = (1e-6f64, 1e5f64);
    let mut total = Vector3::zeros();
    let mut prev = (w0, p.psd(va, w0).unwrap());
    for i in 1..=n {
        let w = w0 * (w1 / w0).powf(i as f64 / n as f64);
        let f = p.psd(va, w).unwrap();
        total += 0.5 * (f + prev.1) * (w - prev.0);
        prev = (w, f);
    }
    for (i, s) in [p.sigma_u, p.sigma_v, p.sigma_w].iter().enumerate() {
        assert!(
            (total[i] / (s * s) - 1.0).abs() < 2e-3,
            "axis {i}: {}",
            total[i]
        );
    }
}

// ---------------------------------------------------------------- statistics

/// Run at one step size: std of each axis within 3.5 % of sigma, mean near zero,
/// normalised autocorrelation within 0.04 of the analytic Dryden one at a tau / L = 0.25,
/// 0.5, 1, 2, axes uncorrelated. Statistical error (1 sigma) of the std is about 1 % for
/// T = 1e4 s and these correlation times.
fn check_std_and_autocorrelation(dt: f64, n: usize, seed: u64) {
    let p = test_params();
    let va = 25.0;
    let xs = simulate(p, va, dt, n, seed);
    let sig = [p.sigma_u, p.sigma_v, p.sigma_w];
    let ls = [p.l_u, p.l_v, p.l_w];
    let chans: Vec<Vec<f64>> = (0..3).map(|i| axis(&xs, i)).collect();
    for i in 0..3 {
        let x = &chans[i];
        let s = std(x);
        let m = mean(x);
        eprintln!(
            "dt {dt}: axis {i}: std {s:.4} (sigma {}), ratio {:.4}, mean {m:.4}",
            sig[i],
            s / sig[i]
        );
        assert!(
            (s / sig[i] - 1.0).abs() < 0.035,
            "dt {dt} axis {i}: std {s} vs {}",
            sig[i]
        );
        assert!(m.abs() < 0.1 * sig[i], "axis {i}: mean {m}");
        let r0 = autocov(x, 0);
        for xl in [0.25, 0.5, 1.0, 2.0] {
            let tau = xl * ls[i] / va;
            let k = (tau / dt).round() as usize;
            let tau = k as f64 * dt;
            let rho = autocov(x, k) / r0;
            let exact = p.autocorrelation(va, tau).unwrap()[i] / (sig[i] * sig[i]);
            eprintln!("  tau {tau:.3} s: rho {rho:.4}, analytic {exact:.4}");
            assert!(
                (rho - exact).abs() < 0.04,
                "dt {dt} axis {i} tau {tau}: {rho} vs {exact}"
            );
        }
    }
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let (a, b) = (&chans[i], &chans[j]);
        let (ma, mb) = (mean(a), mean(b));
        let c = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - ma) * (y - mb))
            .sum::<f64>()
            / a.len() as f64
            / (std(a) * std(b));
        assert!(c.abs() < 0.05, "axes {i},{j} correlated: {c}");
    }
}

#[test]
fn std_and_autocorrelation_dt_0_01() {
    check_std_and_autocorrelation(0.01, 1_000_000, 7);
}

#[test]
fn std_and_autocorrelation_dt_0_05() {
    check_std_and_autocorrelation(0.05, 200_000, 8);
}

/// Welch-style PSD (Hann window, 100 s segments, no overlap) at low and high bands against
/// the analytic one-sided Dryden PSD; band means within 10 % (low) and 15 % (high).
/// u and v differ by 2x at omega -> 0, so a u-shaped lateral filter fails here.
#[test]
fn psd_matches_dryden() {
    let p = test_params();
    let (va, dt, n) = (25.0, 0.05, 200_000);
    let xs = simulate(p, va, dt, n, 11);
    let m = 2000; // 100 s segments, bin spacing 2 pi / 100 = 0.0628 rad/s
    let win: Vec<f64> = (0..m)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / m as f64).cos())
        .collect();
    let w2: f64 = win.iter().map(|w| w * w).sum();
    let nseg = n / m;
    let d_omega = 2.0 * PI / (m as f64 * dt);
    let bands = [(2usize, 16usize, 0.10), (40, 64, 0.15)];
    for i in 0..3 {
        let x = axis(&xs, i);
        for &(k0, k1, tol) in &bands {
            let mut ratio_sum = 0.0;
            for k in k0..=k1 {
                let omega = k as f64 * d_omega;
                let (c, s): (Vec<f64>, Vec<f64>) = (0..m)
                    .map(|j| {
                        let ph = omega * j as f64 * dt;
                        (win[j] * ph.cos(), win[j] * ph.sin())
                    })
                    .unzip();
                let mut est = 0.0;
                for seg in 0..nseg {
                    let xs = &x[seg * m..(seg + 1) * m];
                    let mu = mean(xs);
                    let re: f64 = xs.iter().zip(&c).map(|(v, c)| (v - mu) * c).sum();
                    let im: f64 = xs.iter().zip(&s).map(|(v, s)| (v - mu) * s).sum();
                    // one-sided in omega: Phi = dt |X|^2 / (pi sum w^2)
                    est += dt * (re * re + im * im) / (PI * w2);
                }
                est /= nseg as f64;
                ratio_sum += est / p.psd(va, omega).unwrap()[i];
            }
            let ratio = ratio_sum / (k1 - k0 + 1) as f64;
            eprintln!(
                "axis {i}: omega {:.2}..{:.2} rad/s: PSD estimate / analytic = {ratio:.4}",
                k0 as f64 * d_omega,
                k1 as f64 * d_omega
            );
            assert!(
                (ratio - 1.0).abs() < tol,
                "axis {i} band {k0}..{k1}: ratio {ratio}"
            );
        }
    }
}

/// Changing the airspeed changes the correlation time only, not the variance.
#[test]
fn std_holds_when_airspeed_varies() {
    let p = test_params();
    let mut g = DrydenGusts::new(p, 3).unwrap();
    let dt = 0.05;
    let xs: Vec<Vector3<f64>> = (0..200_000)
        .map(|k| {
            let va = if (k / 200) % 2 == 0 { 15.0 } else { 35.0 };
            g.step(va, dt)
        })
        .collect();
    for (i, s) in [p.sigma_u, p.sigma_v, p.sigma_w].iter().enumerate() {
        let r = std(&axis(&xs, i)) / s;
        eprintln!("varying Va: axis {i}: std / sigma = {r:.4}");
        assert!((r - 1.0).abs() < 0.04, "axis {i}: {r}");
    }
}

/// Long run with the book's 50 m light row (correlation time 8 s for u, hence slow).
#[test]
#[ignore = "long statistical run (5e6 steps); the fast tests above cover the same physics"]
fn std_table_light_low_long() {
    let p = DrydenParams::from_band(GustIntensity::Light, AltitudeBand::Low);
    let xs = simulate(p, 25.0, 0.01, 5_000_000, 5);
    for (i, s) in [p.sigma_u, p.sigma_v, p.sigma_w].iter().enumerate() {
        let r = std(&axis(&xs, i)) / s;
        eprintln!("table light 50 m: axis {i}: std / sigma = {r:.4}");
        assert!((r - 1.0).abs() < 0.03, "axis {i}: {r}");
    }
}

// ---------------------------------------------------------------- determinism

fn bits(xs: &[Vector3<f64>]) -> Vec<[u64; 3]> {
    xs.iter()
        .map(|v| [v[0].to_bits(), v[1].to_bits(), v[2].to_bits()])
        .collect()
}

#[test]
fn same_seed_is_bit_identical_and_reset_reproduces() {
    let p = test_params();
    let a = simulate(p, 25.0, 0.01, 3000, 42);
    let b = simulate(p, 25.0, 0.01, 3000, 42);
    assert_eq!(bits(&a), bits(&b));
    let c = simulate(p, 25.0, 0.01, 3000, 43);
    assert!(
        a.iter().zip(&c).all(|(x, y)| x != y),
        "different seeds must differ at every step"
    );

    let mut g = DrydenGusts::new(p, 42).unwrap();
    let first: Vec<_> = (0..3000).map(|_| g.step(25.0, 0.01)).collect();
    assert_eq!(bits(&first), bits(&a));
    g.reset(42);
    assert_eq!(g.seed(), 42);
    let again: Vec<_> = (0..3000).map(|_| g.step(25.0, 0.01)).collect();
    assert_eq!(bits(&again), bits(&a));

    // A clone continues with the identical sequence.
    let mut h = g.clone();
    for _ in 0..100 {
        assert_eq!(g.step(20.0, 0.02), h.step(20.0, 0.02));
    }

    // WindModel::reset reproduces the total wind.
    let r = Matrix3::identity();
    let mut w = WindModel::with_gusts(Vector3::new(1.0, 2.0, 0.0), p, 9).unwrap();
    let s1: Vec<_> = (0..500).map(|_| w.sample(&r, 25.0, 0.01)).collect();
    w.reset(9);
    let s2: Vec<_> = (0..500).map(|_| w.sample(&r, 25.0, 0.01)).collect();
    assert_eq!(bits(&s1), bits(&s2));
}

#[test]
fn axes_use_independent_streams() {
    // Same parameters on every axis: the three sequences must still differ.
    let p = DrydenParams::new(30.0, 30.0, 30.0, 1.0, 1.0, 1.0).unwrap();
    let xs = simulate(p, 25.0, 0.01, 100, 1);
    assert!(
        xs.iter()
            .all(|v| v[0] != v[1] && v[1] != v[2] && v[0] != v[2])
    );
    // Seeds derived per axis are distinct and deterministic.
    let s: Vec<u64> = (0..3).map(|a| axis_seed(123, a)).collect();
    assert!(s[0] != s[1] && s[1] != s[2] && s[0] != s[2]);
    assert_eq!(s, (0..3).map(|a| axis_seed(123, a)).collect::<Vec<_>>());
}

#[test]
fn gusts_are_clone_and_send() {
    fn assert_clone_send<T: Clone + Send + 'static>() {}
    assert_clone_send::<DrydenGusts>();
    assert_clone_send::<WindModel>();
}

#[test]
fn gust_intensity_names_read_back_and_others_are_refused_naming_gusts() {
    let all = [
        GustIntensity::None,
        GustIntensity::Light,
        GustIntensity::Moderate,
    ];
    for (name, g) in GustIntensity::NAMES.iter().zip(all) {
        assert_eq!(GustIntensity::from_name(name).unwrap(), g);
    }
    let e = GustIntensity::from_name("severe").unwrap_err().to_string();
    assert!(e.contains("`gusts`") && e.contains("severe"), "{e}");
}

// ---------------------------------------------------------------- steady, none, frozen

#[test]
fn steady_only_is_exact_and_none_intensity_has_no_gusts() {
    let steady = Vector3::new(0.3, 3.0, -0.1);
    let r = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let mut w = WindModel::steady(steady).unwrap();
    for va in [25.0, 0.0, f64::NAN] {
        assert_eq!(w.sample(&r, va, 0.01), steady);
    }
    assert_eq!(w.gust_body(), Vector3::zeros());
    let mut w = WindModel::from_table(steady, GustIntensity::None, 150.0, 1).unwrap();
    assert!(w.gusts.is_none());
    assert_eq!(w.sample(&r, 25.0, 0.01), steady);
    // Zero sigmas: gusts exactly zero, total exactly steady.
    let p = DrydenParams::from_band(GustIntensity::None, AltitudeBand::Low);
    let mut w = WindModel::with_gusts(steady, p, 1).unwrap();
    for _ in 0..100 {
        assert_eq!(w.sample(&r, 25.0, 0.01), steady);
    }
    assert_eq!(WindModel::calm().sample(&r, 25.0, 0.01), Vector3::zeros());
    // Light at 150 m AGL uses the 50 m row.
    let w = WindModel::from_table(steady, GustIntensity::Light, 150.0, 1).unwrap();
    assert_eq!(w.gusts.unwrap().params().sigma_w, 0.7);
    // From west (270 deg) at 3 m/s blows east.
    let v = WindModel::ned_from_speed_direction(3.0, 1.5 * PI);
    assert!((v - Vector3::new(0.0, 3.0, 0.0)).norm() < 1e-12);
}

#[test]
fn sample_rotates_body_gust_into_ned() {
    let p = test_params();
    let steady = Vector3::new(1.0, -2.0, 0.5);
    let (phi, theta, psi) = (0.3, -0.2, 2.0);
    let r = *nalgebra::Rotation3::from_euler_angles(phi, theta, psi).matrix();
    let mut w = WindModel::with_gusts(steady, p, 5).unwrap();
    let mut g = DrydenGusts::new(p, 5).unwrap();
    for _ in 0..200 {
        let total = w.sample(&r, 25.0, 0.02);
        let gb = g.step(25.0, 0.02);
        assert!((total - steady - r * gb).norm() < 1e-12);
        assert_eq!(w.gust_body(), gb);
    }
    // A pure body-x gust under 90 deg yaw appears along east.
    let yaw90 = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let only_u = DrydenParams::new(20.0, 30.0, 40.0, 1.0, 0.0, 0.0).unwrap();
    let mut w = WindModel::with_gusts(Vector3::zeros(), only_u, 2).unwrap();
    let v = w.sample(&yaw90, 25.0, 0.01);
    assert_eq!(v[0], 0.0);
    assert!(v[1].abs() > 0.0);
    assert_eq!(v[1], w.gust_body()[0]);
}

#[test]
fn zero_or_bad_airspeed_and_step_freeze_the_gust() {
    let mut g = DrydenGusts::new(test_params(), 4).unwrap();
    let before = g.step(25.0, 0.01);
    for (va, dt) in [
        (0.0, 0.01),
        (-5.0, 0.01),
        (f64::NAN, 0.01),
        (f64::INFINITY, 0.01),
        (25.0, 0.0),
        (25.0, -1.0),
        (25.0, f64::NAN),
    ] {
        assert_eq!(g.step(va, dt), before, "va {va}, dt {dt}");
    }
    // Tiny airspeed: nearly frozen, finite.
    let v = g.step(1e-9, 0.01);
    assert!((v - before).norm() < 1e-3 && v.iter().all(|c| c.is_finite()));
    // Absurdly long step: state forgotten, fresh stationary draw, still finite.
    for _ in 0..10 {
        assert!(g.step(1e300, 1e10).iter().all(|c| c.is_finite()));
    }
}
