//! Estimator tests on closed-loop flights.

use crate::autopilot::AutopilotConfig;
use crate::guidance::plans::Circle;
use crate::sensors::SensorSuite;
use crate::sim::Simulator;
use crate::test_fixtures::{designed_sim, west_wind};
use crate::wind::WindModel;
use nalgebra::{Vector2, Vector3};

pub(crate) fn circle_sim(
    cfg: AutopilotConfig,
    radius: f64,
    wind: WindModel,
    seed: u64,
) -> Simulator {
    let plan = Circle {
        radius_m: radius,
        turns: None,
        ..Circle::default()
    }
    .plan()
    .unwrap();
    designed_sim(0.01, cfg, &plan, wind, seed)
}

use crate::sim::History;
use crate::state::wrap_pi;

fn steady() -> WindModel {
    WindModel::steady(west_wind()).unwrap()
}

fn est_bits(h: &History) -> Vec<u64> {
    let e = &h.est;
    [
        &e.euler,
        &e.chi,
        &e.position,
        &e.va,
        &e.beta,
        &e.beta_gps,
        &e.lateral_error,
        &h.state,
    ]
    .iter()
    .flat_map(|c| c.iter().map(|v| v.to_bits()))
    .collect()
}

/// Same seed, same bits (estimate and truth); another seed, other noise.
#[test]
fn sensors_are_deterministic_by_seed() {
    let run = |seed| {
        let mut s = circle_sim(AutopilotConfig::ratc(), 200.0, steady(), seed);
        s.set_sensors(SensorSuite::preset("hobby").unwrap())
            .unwrap();
        s.run(20.0, false, 5).unwrap().0
    };
    let (a, b, c) = (run(4), run(4), run(5));
    assert_eq!(a.est.chi.len(), a.len());
    assert_eq!(est_bits(&a), est_bits(&b));
    assert_ne!(est_bits(&a), est_bits(&c));
}

/// NEES of the position, velocity and attitude errors over Monte Carlo seeds (steady
/// wind, vn200): the mean over seeds at each sampled time lies inside its two-sided 99 %
/// chi-square band (9 M degrees of freedom over M seeds) at least 90 % of the time.
#[test]
fn nees_is_inside_the_chi_square_band() {
    let seeds = 10;
    let samples = 40; // one every 2 s after 20 s
    let mut nees = vec![0.0; samples];
    for seed in 0..seeds {
        let mut s = circle_sim(AutopilotConfig::aotc(), 300.0, steady(), 100 + seed);
        s.set_sensors(SensorSuite::preset("vn200").unwrap())
            .unwrap();
        for k in 0..(100 * (20 + 2 * samples)) {
            s.step().unwrap();
            if k >= 2000 && (k - 2000) % 200 == 199 {
                let est = s.sensing().unwrap().estimator().unwrap();
                let e = est.error_of(s.state());
                let c = est.covariance();
                let mut p9 = nalgebra::SMatrix::<f64, 9, 9>::zeros();
                for i in 0..9 {
                    for j in 0..9 {
                        p9[(i, j)] = c[(i, j)];
                    }
                }
                let v = (e.transpose() * p9.try_inverse().unwrap() * e)[(0, 0)];
                nees[(k - 2000) / 200] += v / seeds as f64;
            }
        }
    }
    // chi-square(90) 0.5 % and 99.5 % quantiles: 59.20 and 128.30
    let (lo, hi) = (59.20 / seeds as f64, 128.30 / seeds as f64);
    let inside = nees.iter().filter(|&&v| v >= lo && v <= hi).count();
    eprintln!("NEES per time: {nees:.2?}");
    assert!(
        inside as f64 >= 0.9 * samples as f64,
        "{inside} of {samples} inside [{lo}, {hi}]: {nees:?}"
    );
}

/// Level flight (a long straight line, steady crosswind): roll and pitch error
/// deviations are those the filter predicts (its covariance) within a factor 4 below and
/// 2 above, the heading error below twice its prediction, all below 0.5 deg with vn200.
#[test]
fn level_flight_errors_match_the_predicted_deviation() {
    let plan = crate::guidance::plans::waypoints(
        &[Vector2::new(0.0, 0.0), Vector2::new(10_000.0, 0.0)],
        crate::guidance::plans::WaypointMode::Lines,
        150.0,
        25.0,
    )
    .unwrap();
    let mut s = designed_sim(0.01, AutopilotConfig::aotc(), &plan, steady(), 3);
    s.set_sensors(SensorSuite::preset("vn200").unwrap())
        .unwrap();
    let (mut e2, mut p2, n) = ([0.0; 3], [0.0; 3], 2000);
    for k in 0..(3000 + n) {
        let r = s.step().unwrap();
        if k >= 3000 {
            let est = r.est.unwrap();
            let c = s.sensing().unwrap().estimator().unwrap().covariance();
            let err = [
                r.euler[0] - est.euler[0],
                r.euler[1] - est.euler[1],
                wrap_pi(r.euler[2] - est.euler[2]),
            ];
            for i in 0..3 {
                e2[i] += err[i] * err[i] / n as f64;
                // level: Euler errors ~ body attitude errors
                p2[i] += c[(super::ITH + i, super::ITH + i)] / n as f64;
            }
        }
    }
    for i in 0..3 {
        let (got, want) = (e2[i].sqrt(), p2[i].sqrt());
        eprintln!(
            "axis {i}: error rms {:.4} deg, predicted {:.4} deg",
            got.to_degrees(),
            want.to_degrees()
        );
        // heading: one realisation of the constant magnetic bias, so only the upper bound
        let lower = if i < 2 { 0.25 * want } else { 0.0 };
        assert!(got < 2.0 * want && got > lower, "axis {i}: {got} vs {want}");
        assert!(got < 0.5f64.to_radians());
    }
}

/// RATC on a 150 m circle skids for the whole flight; the heading estimate is not
/// pulled towards the course (its error stays well below the sideslip).
#[test]
fn heading_is_unbiased_in_a_sustained_skid() {
    let mut s = circle_sim(AutopilotConfig::ratc(), 150.0, steady(), 8);
    s.set_sensors(SensorSuite::preset("vn200").unwrap())
        .unwrap();
    let (h, _) = s.run(120.0, false, 10).unwrap();
    let SkidStats {
        bias,
        rms,
        abs_beta: beta,
        ..
    } = skid_stats(&h);
    eprintln!(
        "skid: mean |beta| {beta:.1} deg, heading error mean {bias:.3} deg, rms {rms:.3} deg"
    );
    assert!(beta > 5.0, "the flight does not skid ({beta} deg)");
    assert!(
        bias.abs() < 0.5 && rms < 1.0,
        "heading bias {bias} deg, rms {rms} deg"
    );
}

/// Heading error (truth minus estimate, deg: mean, rms) and mean sideslip (deg, signed)
/// of RATC on a 150 m circle in calm air, flown on the vn200 sensors with `kind`.
fn skid_heading_error(kind: crate::estimator::EstimatorKind) -> (f64, f64, f64) {
    let calm = WindModel::steady(Vector3::zeros()).unwrap();
    let mut s = circle_sim(AutopilotConfig::ratc(), 150.0, calm, 8);
    let mut c = crate::sensors::presets::vn200();
    c.estimator = kind;
    s.set_sensors(SensorSuite::Real(c)).unwrap();
    let (h, _) = s.run(120.0, false, 10).unwrap();
    let st = skid_stats(&h);
    (st.bias, st.rms, st.beta)
}

/// Heading error (truth minus estimate) and sideslip of a flight after its first 300
/// samples, deg.
struct SkidStats {
    /// Mean heading error.
    bias: f64,
    /// RMS heading error.
    rms: f64,
    /// Mean sideslip (signed).
    beta: f64,
    /// Mean |sideslip|.
    abs_beta: f64,
}

fn skid_stats(h: &History) -> SkidStats {
    let skip = 300;
    let n = (h.len() - skip) as f64;
    let (mut bias, mut rms, mut beta, mut abs_beta) = (0.0, 0.0, 0.0, 0.0);
    for i in skip..h.len() {
        let e = wrap_pi(h.euler[3 * i + 2] - h.est.euler[3 * i + 2]);
        bias += e / n;
        rms += e * e / n;
        beta += h.beta[i] / n;
        abs_beta += h.beta[i].abs() / n;
    }
    SkidStats {
        bias: bias.to_degrees(),
        rms: rms.sqrt().to_degrees(),
        beta: beta.to_degrees(),
        abs_beta: abs_beta.to_degrees(),
    }
}

/// The chapter-8 baseline against the error-state filter in a sustained skid (RATC on a
/// 150 m circle, calm air). The book's wind-triangle pseudo-measurements say the air
/// velocity points along the heading; in calm air it points along `psi + beta`, so the
/// model's fixed point is `psi_est = psi + beta`: heading error (truth minus estimate)
/// `-beta`, of the order of the skid angle. The error-state filter has no such term
/// (magnetometer-aided, the accelerometer is its input): its error stays near 0.
#[test]
fn chapter8_heading_is_biased_by_the_skid_and_the_es_ekf_is_not() {
    use crate::estimator::EstimatorKind;
    let (b8, r8, beta8) = skid_heading_error(EstimatorKind::BeardCh8);
    let (be, re, betae) = skid_heading_error(EstimatorKind::ErrorState);
    eprintln!(
        "ch8: beta {beta8:.2} deg, heading error {b8:.2} (rms {r8:.2}); \
         es-ekf: beta {betae:.2} deg, heading error {be:.3} (rms {re:.3})"
    );
    for beta in [beta8, betae] {
        assert!(beta.abs() > 8.0, "the flight does not skid ({beta} deg)");
    }
    // ch. 8: heading error -beta within a third of the skid (the GPS course and the
    // coordinated-turn course model pull the other way, within that)
    assert!(
        (b8 + beta8).abs() < beta8.abs() / 3.0,
        "ch8 heading error {b8} deg against -beta {}",
        -beta8
    );
    // error-state filter: well below a tenth of the skid
    assert!(
        be.abs() < 0.1 * betae.abs() && be.abs() < 0.5,
        "es-ekf {be} deg"
    );
}

/// Filters stepped together in lanes (`step_filters_in_lanes`) give, filter by filter, the bits they
/// give alone: three filters on other sensor settings, one of them reading a pitot
/// airspeed below 5 m/s at some steps (its pitot update is skipped in its lane only), GPS
/// fixes at other steps in each, with and without latency; the estimates and the
/// covariances compared at every step.
#[test]
fn filters_in_lanes_equal_filters_alone() {
    use crate::sensors::{GpsFix, Readings, presets};
    let x0 = *circle_sim(AutopilotConfig::ratc(), 200.0, steady(), 1).state();
    let configs = [presets::vn200(), presets::hobby(), presets::vn200()];
    let delays = [0usize, 3, 5];
    let mut alone: Vec<super::Estimator> = configs
        .iter()
        .zip(delays)
        .enumerate()
        .map(|(l, (c, d))| {
            let drift = Vector3::new(0.3 * l as f64, -0.2, 0.1);
            super::Estimator::new(c, 0.01, 1.2682, 9.81, &x0, d, &drift)
        })
        .collect();
    let mut grouped = alone.clone();
    let readings = |l: usize, k: usize| {
        let t = k as f64 * 0.01 + l as f64;
        let gps = ((k + 7 * l) % 20 == 0).then(|| GpsFix {
            pos: Vector3::new(25.0 * t, 3.0 * l as f64, -150.0 + 0.1 * t.sin()),
            vel: Vector3::new(25.0, 0.5 * t.cos(), 0.1),
            chi: 0.02 * t,
            vg: 25.0,
            age_steps: delays[l],
        });
        Readings {
            gyro: Vector3::new(0.01 * t.sin(), 0.02, 0.05 * l as f64),
            accel: Vector3::new(0.2, 0.3 * t.cos(), -9.75),
            mag: Vector3::new(0.6, 0.1 * l as f64, 0.75).normalize(),
            h_baro: 150.0 + 0.05 * t,
            va: if l == 1 && k % 9 < 3 {
                3.0
            } else {
                24.0 + t.sin()
            },
            gps,
        }
    };
    for k in 0..120 {
        let ys: Vec<Readings> = (0..3).map(|l| readings(l, k)).collect();
        for (e, y) in alone.iter_mut().zip(&ys) {
            e.step(y);
        }
        let mut refs: Vec<&mut super::Estimator> = grouped.iter_mut().collect();
        let yr: Vec<&Readings> = ys.iter().collect();
        super::step_filters_in_lanes(&mut refs, &yr);
        for (l, (a, g)) in alone.iter().zip(&grouped).enumerate() {
            assert_eq!(
                format!("{:?}", a.estimate()),
                format!("{:?}", g.estimate()),
                "filter {l}, step {k}"
            );
            let bits = |e: &super::Estimator| -> Vec<u64> {
                e.covariance().iter().map(|v| v.to_bits()).collect()
            };
            assert_eq!(bits(a), bits(g), "covariance of filter {l}, step {k}");
        }
    }
    // the pitot and GPS masks were exercised: the filters differ
    assert_ne!(
        format!("{:?}", grouped[0].estimate()),
        format!("{:?}", grouped[2].estimate())
    );
}
