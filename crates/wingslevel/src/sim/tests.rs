//! The simulator's unit tests: single runs against lock-step batches, the lane-wise step
//! ends against the scalar ones, the start in wind, the history's concatenation, sensors.

use super::batch::run_batch;
use super::history::History;
use super::run_loop::RunEnd;
use super::simulator::Simulator;
use super::start::start_state;
use super::step::{Kinematics, StepEnd, air_data_r};
use crate::lane::{F4, LANES, V3};
use crate::sensors::SensorSuite;
use crate::state;
use crate::test_fixtures::{designed_sim, history_bits, light_gusts, thread_pool};
use crate::trim::trim;
use crate::wind::WindModel;
use nalgebra::Vector3;

/// Every batch run `batch[i]` ended as the single run `single[i]` and recorded the same
/// bits (`threads`: for the message).
fn assert_runs_equal(
    batch: &[crate::error::Result<(History, RunEnd)>],
    single: &[(History, RunEnd)],
    threads: usize,
) {
    for (i, (b, s)) in batch.iter().zip(single).enumerate() {
        let (hb, eb) = b.as_ref().unwrap();
        assert_eq!(eb, &s.1, "run {i}");
        assert_eq!(
            history_bits(hb),
            history_bits(&s.0),
            "run {i}, {threads} thread(s)"
        );
    }
}

mod single_and_batch {
    use super::*;
    use crate::autopilot::AutopilotConfig;
    use crate::guidance::plans::Circle;
    use crate::wind::GustIntensity;

    fn sim(dt: f64, turns: f64, gusts: bool, seed: u64) -> Simulator {
        let wind = if gusts {
            light_gusts(seed)
        } else {
            WindModel::calm()
        };
        sim_in(dt, turns, wind, seed)
    }

    /// RATC on a 200 m clockwise circle about the origin, `turns` times.
    fn sim_in(dt: f64, turns: f64, wind: WindModel, seed: u64) -> Simulator {
        let plan = Circle {
            radius_m: 200.0,
            turns: Some(turns),
            ..Circle::default()
        }
        .plan()
        .unwrap();
        designed_sim(dt, AutopilotConfig::ratc(), &plan, wind, seed)
    }

    /// In a steady crosswind the start is trimmed for the wind: no sideslip, the trim's
    /// airspeed and angle of attack, and the ground track along the first segment.
    #[test]
    fn start_is_trimmed_for_the_wind() {
        let wind = Vector3::new(1.0, 3.0, 0.0);
        let s = sim_in(0.01, 1.0, WindModel::steady(wind).unwrap(), 0);
        let x = *s.state();
        let air = s.dynamics().air_data(&x, &wind);
        let t = trim(s.dynamics(), 25.0, 0.0, f64::INFINITY).unwrap();
        assert!(air.beta.abs() < 1e-12, "beta {}", air.beta);
        assert!((air.va - 25.0).abs() < 1e-9, "va {}", air.va);
        assert!((air.alpha - t.alpha).abs() < 1e-12);
        let v =
            state::rotation_body_to_ned(&x) * Vector3::new(x[state::U], x[state::V], x[state::W]);
        let chi = v.y.atan2(v.x);
        let want = s.manager().start().course;
        assert!(
            state::wrap_pi(chi - want).abs() < 1e-12,
            "course {chi} vs {want}"
        );
        // calm air: the old start, bit for bit
        let c = sim_in(0.01, 1.0, WindModel::calm(), 0);
        let old = start_state(c.dynamics(), c.manager()).unwrap();
        assert_eq!(c.state(), &old);
    }

    /// [`History::append`] is column-by-column concatenation.
    #[test]
    fn append_concatenates_columns() {
        let (a, _) = sim(0.01, 0.1, true, 1).run(0.5, false, 7).unwrap();
        let (b, _) = sim(0.01, 0.1, false, 2).run(0.3, false, 2).unwrap();
        let mut c = History::with_capacity(0);
        c.append(a.clone());
        c.append(b.clone());
        assert_eq!(c.len(), a.len() + b.len());
        let (ba, bb, bc) = (history_bits(&a), history_bits(&b), history_bits(&c));
        // `history_bits` lists the columns one after another: compare column by column.
        let widths = [1, 13, 4, 3, 1, 1, 1, 1, 6, 1, 3, 1, 1];
        let (mut ia, mut ib, mut ic) = (0, 0, 0);
        for w in widths {
            let (na, nb) = (w * a.len(), w * b.len());
            assert_eq!(&bc[ic..ic + na], &ba[ia..ia + na]);
            assert_eq!(&bc[ic + na..ic + na + nb], &bb[ib..ib + nb]);
            (ia, ib, ic) = (ia + na, ib + nb, ic + na + nb);
        }
        assert_eq!(ic, bc.len());
    }

    /// [`StepEnd::of4_on`] on every level against [`StepEnd::of`] bit for bit: states near
    /// trim and anywhere
    /// (incl. near-vertical attitudes, where the pitch clamp acts, and the air moving with
    /// the aircraft, below `VA_MIN`), unnormalised quaternions, random winds.
    #[test]
    fn ends_in_lanes_are_bit_identical() {
        let mut s: u64 = 0x2545_f491_4f6c_dd1d;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let t = sim(0.01, 1.0, false, 0).x;
        let (mut clamped, mut slow) = (0, 0);
        for case in 0..2000 {
            let mut xs = [t; LANES];
            let mut ws = [Vector3::zeros(); LANES];
            for l in 0..LANES {
                let x = &mut xs[l];
                for i in 0..6 {
                    x[i] += 60.0 * rnd();
                }
                for i in state::E0..=state::E3 {
                    x[i] += rnd();
                }
                if case % 5 == 0 {
                    // pitch +-90 deg: 2 (e0 e2 - e1 e3) at or beyond +-1 by round-off
                    let a = std::f64::consts::FRAC_1_SQRT_2 * (1.0 + 1e-16 * rnd());
                    x[state::E0] = a;
                    x[state::E1] = 0.0;
                    x[state::E2] = if l % 2 == 0 { a } else { -a };
                    x[state::E3] = 0.0;
                } else if case % 5 != 1 {
                    crate::dynamics::normalize_quat(x);
                }
                ws[l] = Vector3::new(10.0 * rnd(), 10.0 * rnd(), 2.0 * rnd());
                if case % 7 == 3 {
                    let r = state::rotation_body_to_ned(x);
                    ws[l] = r * Vector3::new(x[state::U], x[state::V], x[state::W])
                        + Vector3::new(1e-7, 0.0, 0.0) * rnd();
                }
            }
            let x4: [F4; 13] = std::array::from_fn(|c| F4(std::array::from_fn(|l| xs[l][c])));
            let w4: V3 = std::array::from_fn(|c| F4(std::array::from_fn(|l| ws[l][c])));
            let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
            let angles = |e: &StepEnd| {
                bits(&[
                    e.kin.phi,
                    e.kin.theta,
                    e.kin.psi,
                    e.kin.chi,
                    e.kin.vg,
                    e.air.va,
                    e.air.alpha,
                    e.air.beta,
                ])
            };
            for level in crate::lane::isa::Isa::available() {
                let got = StepEnd::of4_on(level, &x4, &w4);
                for l in 0..LANES {
                    // The scalar functions one by one: the reference of both packed forms.
                    let r_bi = state::rotation_body_to_ned(&xs[l]);
                    let want = StepEnd {
                        r_bi,
                        kin: Kinematics::of(&xs[l], &r_bi),
                        air: air_data_r(&xs[l], &r_bi, &ws[l]),
                    };
                    for g in [&got[l], &StepEnd::of_on(level, &xs[l], &ws[l])] {
                        assert_eq!(angles(g), angles(&want), "case {case}, lane {l}, {level:?}");
                        assert_eq!(bits(g.r_bi.as_slice()), bits(want.r_bi.as_slice()));
                        assert_eq!(
                            bits(g.air.v_air.as_slice()),
                            bits(want.air.v_air.as_slice())
                        );
                    }
                    clamped += usize::from(want.kin.theta.abs() == std::f64::consts::FRAC_PI_2);
                    slow += usize::from(want.air.va < crate::dynamics::aero::VA_MIN);
                }
            }
        }
        assert!(clamped > 50 && slow > 50, "{clamped} clamped, {slow} slow");
    }

    /// Lock-step groups of gusty aircraft only (different intensities, altitude rows and
    /// steady winds in one group), two groups at dt = 0.05, plans ending at different
    /// steps and a ragged last group: every result bit-identical to the simulator's own
    /// run, on 1 and 2 threads.
    #[test]
    fn lock_step_gusty_groups_are_bit_identical_to_single_runs() {
        let make = || -> Vec<Simulator> {
            (0..14)
                .map(|i| {
                    let (intensity, agl) = match i % 3 {
                        0 => (GustIntensity::Light, 150.0),
                        1 => (GustIntensity::Moderate, 150.0),
                        _ => (GustIntensity::Moderate, 600.0),
                    };
                    let steady = Vector3::new(0.5 * i as f64, 3.0, 0.0);
                    let w = WindModel::from_table(steady, intensity, agl, i as u64).unwrap();
                    let dt = if (4..12).contains(&i) { 0.05 } else { 0.01 };
                    sim_in(dt, 0.05 + 0.03 * i as f64, w, i as u64)
                })
                .collect()
        };
        let single: Vec<_> = make()
            .into_iter()
            .map(|mut s| s.run(20.0, true, 2).unwrap())
            .collect();
        for threads in [1, 2] {
            let pool = thread_pool(threads);
            let mut sims = make();
            let batch = pool.install(|| run_batch(&mut sims, 20.0, true, 2));
            assert_runs_equal(&batch, &single, threads);
        }
    }

    /// A group in which one simulator's state stops being finite (checked over the lanes):
    /// that run ends with the divergence at the step its own run does, and the others fly
    /// on with the bits of their own runs.
    #[test]
    fn a_diverging_lane_ends_alone_as_in_its_own_run() {
        let make = || -> Vec<Simulator> {
            (0..4)
                .map(|i| {
                    let mut s = sim(0.01, 1.0, true, i as u64);
                    if i == 2 {
                        let mut x = *s.state();
                        x[state::U] = 1e200;
                        s.reset(2, Some(x)).unwrap();
                    }
                    s
                })
                .collect()
        };
        let single: Vec<_> = make()
            .into_iter()
            .map(|mut s| s.run(2.0, false, 1))
            .collect();
        let err = |r: &crate::error::Result<(History, RunEnd)>| match r {
            Err(e) => e.to_string(),
            Ok(_) => "ok".into(),
        };
        assert!(
            err(&single[2]).contains("non-finite"),
            "{}",
            err(&single[2])
        );
        let mut sims = make();
        let batch = run_batch(&mut sims, 2.0, false, 1);
        assert_eq!(err(&batch[2]), err(&single[2]));
        for i in [0, 1, 3] {
            let (hb, _) = batch[i].as_ref().unwrap();
            let (hs, _) = single[i].as_ref().unwrap();
            assert_eq!(history_bits(hb), history_bits(hs), "run {i}");
        }
    }

    /// Lock-step groups with plans ending at different steps (lanes leaving the group one
    /// by one), a group broken up by a simulator with another step, a ragged last group and
    /// an argument error: every result bit-identical to the simulator's own run, on 1 and
    /// 2 threads.
    #[test]
    fn lock_step_batches_are_bit_identical_to_single_runs() {
        let make = || -> Vec<Simulator> {
            let mut v: Vec<Simulator> = (0..11)
                .map(|i| sim(0.01, 0.05 + 0.04 * i as f64, i % 3 != 0, i as u64))
                .collect();
            v[5] = sim(0.02, 0.2, true, 5);
            v
        };
        for (dur, stop, every) in [(20.0, true, 3), (2.0, false, 1), (-1.0, true, 1)] {
            let single: Vec<_> = make()
                .into_iter()
                .map(|mut s| s.run(dur, stop, every))
                .collect();
            for threads in [1, 2] {
                let pool = thread_pool(threads);
                let mut sims = make();
                let batch = pool.install(|| run_batch(&mut sims, dur, stop, every));
                assert_eq!(batch.len(), single.len());
                for (i, (b, s)) in batch.iter().zip(&single).enumerate() {
                    match (b, s) {
                        (Ok((hb, eb)), Ok((hs, es))) => {
                            assert_eq!(eb, es, "run {i}");
                            assert_eq!(
                                history_bits(hb),
                                history_bits(hs),
                                "run {i}, {threads} thread(s)"
                            );
                        }
                        (Err(_), Err(_)) => assert!(dur < 0.0),
                        _ => panic!("run {i}: batch and single runs disagree on failing"),
                    }
                }
                if dur == 20.0 {
                    let ends: Vec<_> = batch.iter().map(|r| r.as_ref().unwrap().1).collect();
                    assert!(
                        ends.contains(&RunEnd::PlanFinished) && ends.contains(&RunEnd::Duration)
                    );
                }
            }
        }
    }

    /// A long run that no plan end can stop (its reserved history mapped in ahead by the
    /// prefault helper while it records) keeps the bits of the same run that its plan
    /// could have stopped (no helper: the plan of five turns lasts longer).
    #[test]
    fn a_history_mapped_in_ahead_keeps_the_runs_bits() {
        let (dur, samples) = (160.0, 16_000);
        assert!(samples * super::super::history::SAMPLE_BYTES >= super::super::prefault::MIN_BYTES);
        let make = || sim(0.01, 5.0, true, 7);
        let (ha, ea) = make().run(dur, false, 1).unwrap();
        let (hb, eb) = make().run(dur, true, 1).unwrap();
        assert_eq!((ea, eb), (RunEnd::Duration, RunEnd::Duration));
        assert_eq!(ha.len(), samples, "one sample per step");
        assert_eq!(history_bits(&ha), history_bits(&hb));
    }
}

mod autopilots_in_lanes {
    use super::*;
    use crate::autopilot::{
        AotcRudder, Autopilot, AutopilotConfig, Gains, SlewConfig, SurveyConfig,
    };
    use crate::guidance::plans::{Direction, FigureEight, Rectangle};

    /// Eight different autopilots (every switch of the law: AOTC with the yaw damper and
    /// with the sideslip hold, RATC with slewing and attenuation, a blend with course and
    /// moment compensation, a roll integrator, the survey supervisor) in gusts on a
    /// rectangle and a figure-eight (lines, fillets and orbits, the lanes of a group on
    /// different segment kinds as they switch at different times).
    fn fleet() -> Vec<Simulator> {
        let rect = Rectangle {
            repeat: true,
            direction: Direction::CounterClockwise,
            ..Default::default()
        }
        .plan()
        .unwrap();
        let eight = FigureEight::default().plan().unwrap();
        let hold = AutopilotConfig {
            aotc_rudder: AotcRudder::SideslipHold,
            ..AutopilotConfig::aotc()
        };
        let cfgs = [
            AutopilotConfig::aotc(),
            hold,
            AutopilotConfig {
                slew: Some(SlewConfig::new(0.3, 0.5).unwrap()),
                ..AutopilotConfig::ratc()
            },
            AutopilotConfig {
                course_compensation: true,
                moment_compensation: true,
                ..AutopilotConfig::blended(0.4).unwrap()
            },
            AutopilotConfig::ratc(),
            hold,
            AutopilotConfig {
                slew: Some(SlewConfig::new(0.5, 0.0).unwrap()),
                ..hold
            },
            AutopilotConfig {
                moment_compensation: true,
                ..AutopilotConfig::ratc()
            },
        ];
        cfgs.iter()
            .enumerate()
            .map(|(i, &cfg)| {
                let plan = if i % 2 == 0 { &rect } else { &eight };
                let mut s = designed_sim(0.01, cfg, plan, light_gusts(i as u64), i as u64);
                if i == 4 {
                    let g = *s.autopilot().gains();
                    let roll_ki = 0.3 * g.roll_kp;
                    s.set_gains(Gains { roll_ki, ..g }).unwrap();
                }
                if i == 5 {
                    let ap: Autopilot = s.autopilot().clone();
                    let ap = ap.with_survey(SurveyConfig::default()).unwrap();
                    s.set_autopilot(ap, false);
                }
                s
            })
            .collect()
    }

    /// The followers' and autopilots' lanes change no bit: each flight of a lock-step batch
    /// (two groups of four) equals the simulator's own run, on 1 and 2 threads.
    #[test]
    fn mixed_autopilots_in_groups_are_bit_identical_to_single_runs() {
        let single: Vec<_> = fleet()
            .into_iter()
            .map(|mut s| s.run(60.0, true, 1).unwrap())
            .collect();
        // the flights differ from one another (the switches act)
        for i in 1..single.len() {
            assert_ne!(history_bits(&single[i].0), history_bits(&single[i - 1].0));
        }
        for threads in [1, 2] {
            let mut sims = fleet();
            let batch = thread_pool(threads).install(|| run_batch(&mut sims, 60.0, true, 1));
            assert_runs_equal(&batch, &single, threads);
            // the law states were written back: a second run continues alike
            let again: Vec<_> = sims
                .iter_mut()
                .map(|s| s.run(5.0, true, 1).unwrap())
                .collect();
            let mut alone = fleet();
            for (i, s) in alone.iter_mut().enumerate() {
                s.run(60.0, true, 1).unwrap();
                let (h, _) = s.run(5.0, true, 1).unwrap();
                assert_eq!(history_bits(&h), history_bits(&again[i].0), "rerun {i}");
            }
        }
    }
}

mod sensors {
    use super::*;
    use crate::actuators::{ActuatorConfig, Servo};
    use crate::autopilot::AutopilotConfig;
    use crate::guidance::plans::{Direction, Rectangle};

    fn rect(seed: u64) -> Simulator {
        let plan = Rectangle {
            repeat: true,
            direction: Direction::Clockwise,
            ..Default::default()
        }
        .plan()
        .unwrap();
        designed_sim(
            0.01,
            AutopilotConfig::ratc(),
            &plan,
            light_gusts(seed),
            seed,
        )
    }

    /// The "ideal" sensors and ideal servos add nothing: bit-identical flights, single and
    /// in a lock-step batch; real sensors and servos change the flight.
    #[test]
    fn ideal_sensors_and_servos_are_bit_identical() {
        let plain = rect(3).run(60.0, false, 1).unwrap().0;
        let mut s = rect(3);
        s.set_sensors(SensorSuite::preset("ideal").unwrap())
            .unwrap();
        s.set_actuators(Some(ActuatorConfig::default())).unwrap();
        let ideal = s.run(60.0, false, 1).unwrap().0;
        assert_eq!(history_bits(&plain), history_bits(&ideal));
        assert!(ideal.est.chi.is_empty());
        let mut sims: Vec<Simulator> = (0..5)
            .map(|_| {
                let mut s = rect(3);
                s.set_sensors(SensorSuite::Ideal).unwrap();
                s
            })
            .collect();
        for r in run_batch(&mut sims, 60.0, false, 1) {
            assert_eq!(history_bits(&r.unwrap().0), history_bits(&plain));
        }
        let mut v = rect(3);
        v.set_sensors(SensorSuite::preset("vn200").unwrap())
            .unwrap();
        let hv = v.run(60.0, false, 1).unwrap().0;
        assert_ne!(history_bits(&hv), history_bits(&plain));
        assert_eq!(hv.est.euler.len(), 3 * hv.len());
        let mut a = rect(3);
        a.set_actuators(Some(ActuatorConfig::surfaces(Servo {
            tau_s: 0.05,
            ..Servo::IDEAL
        })))
        .unwrap();
        assert_ne!(
            history_bits(&a.run(60.0, false, 1).unwrap().0),
            history_bits(&plain)
        );
    }

    /// The paper's sideslip estimate of a history: GPS course minus estimated heading with
    /// sensors (their own column), the true course minus the true heading without, wrapped
    /// to (-pi, pi] (the rectangle's turns cross +-pi).
    #[test]
    fn beta_est_is_course_minus_heading() {
        use std::f64::consts::PI;
        let plain = rect(3).run(60.0, false, 1).unwrap().0;
        let b = plain.beta_est();
        assert_eq!(b.len(), plain.len());
        let mut crossed = 0;
        for (i, v) in b.iter().enumerate() {
            let d = plain.chi[i] - plain.euler[3 * i + 2];
            // the same angle, reduced to (-pi, pi]
            assert!(*v > -PI && *v <= PI, "sample {i}: {v}");
            let k = ((d - v) / (2.0 * PI)).round();
            assert!((d - v - k * 2.0 * PI).abs() < 1e-12, "sample {i}");
            crossed += usize::from(k != 0.0);
        }
        assert!(crossed > 0, "no sample needed wrapping");
        let mut v = rect(3);
        v.set_sensors(SensorSuite::preset("vn200").unwrap())
            .unwrap();
        let hv = v.run(60.0, false, 1).unwrap().0;
        assert_eq!(hv.beta_est(), hv.est.beta_gps);
    }

    /// Flights with sensors and servos give the same bits alone and in a lock-step batch.
    #[test]
    fn sensor_flights_in_batches_equal_single_runs() {
        let make = |i: u64| {
            let mut s = rect(i);
            s.set_sensors(SensorSuite::preset(if i % 2 == 0 { "vn200" } else { "hobby" }).unwrap())
                .unwrap();
            s.set_actuators(Some(ActuatorConfig::surfaces(Servo {
                tau_s: 0.04,
                rate_limit: 4.0,
                delay_s: 0.02,
                ..Servo::IDEAL
            })))
            .unwrap();
            s
        };
        let single: Vec<_> = (0..5)
            .map(|i| make(i).run(20.0, false, 3).unwrap().0)
            .collect();
        let mut sims: Vec<_> = (0..5).map(make).collect();
        for (b, s) in run_batch(&mut sims, 20.0, false, 3)
            .into_iter()
            .zip(&single)
        {
            let b = b.unwrap().0;
            assert_eq!(history_bits(&b), history_bits(s));
            assert_eq!(b.est, s.est);
        }
        // The estimated columns were reserved with the others (20 s every 3 steps: 666
        // samples and room for 2 more), so recording them never grew a column.
        for h in &single {
            assert_eq!(h.len(), 666);
            assert_eq!(h.est.chi.len(), 666);
            assert_eq!(h.est.chi.capacity(), 668);
            assert_eq!(h.est.position.capacity(), 3 * 668);
        }
    }

    /// The bits of every filter's covariance (`None`: no error-state filter).
    fn covariance_bits(s: &Simulator) -> Option<Vec<u64>> {
        let e = s.sensing()?.estimator()?;
        Some(e.covariance().iter().map(|v| v.to_bits()).collect())
    }

    /// A group's error-state covariances are held in lanes across its steps and written
    /// back when the set of filters changes and at the end: in mixed groups (no sensors,
    /// the chapter-8 filter, error-state filters), with a flight that ends early (its
    /// plan), and over two batches in a row, every history, estimate and final covariance
    /// equals the single runs' bit for bit.
    #[test]
    fn held_filter_lanes_give_the_bits_of_single_runs() {
        use crate::estimator::EstimatorKind;
        use crate::guidance::plans::Circle;
        let make = |i: u64| {
            let mut s = if i == 3 {
                let plan = Circle {
                    turns: Some(0.02),
                    ..Circle::default()
                }
                .plan()
                .unwrap();
                designed_sim(0.01, AutopilotConfig::aotc(), &plan, light_gusts(i), i)
            } else {
                rect(i)
            };
            let suite = match i {
                1 => SensorSuite::Ideal,
                4 => {
                    let SensorSuite::Real(mut c) = SensorSuite::preset("hobby").unwrap() else {
                        unreachable!("hobby is a real sensor set")
                    };
                    c.estimator = EstimatorKind::BeardCh8;
                    SensorSuite::Real(c)
                }
                _ => SensorSuite::preset(if i % 2 == 0 { "vn200" } else { "hobby" }).unwrap(),
            };
            s.set_sensors(suite).unwrap();
            s
        };
        let n = 7;
        let mut single: Vec<_> = (0..n).map(make).collect();
        let mut sims: Vec<_> = (0..n).map(make).collect();
        for _ in 0..2 {
            let ones: Vec<_> = single
                .iter_mut()
                .map(|s| s.run(4.0, true, 7).unwrap().0)
                .collect();
            let batch = run_batch(&mut sims, 4.0, true, 7);
            for (k, (b, s)) in batch.into_iter().zip(&ones).enumerate() {
                let b = b.unwrap().0;
                assert_eq!(history_bits(&b), history_bits(s), "flight {k}");
                assert_eq!(b.est, s.est, "flight {k}");
            }
            for (k, (a, b)) in sims.iter().zip(&single).enumerate() {
                assert_eq!(covariance_bits(a), covariance_bits(b), "flight {k}");
            }
        }
        // The mix is what it says: one flight ended early, filters of both kinds.
        assert!(single[3].manager().finished());
        assert!(covariance_bits(&single[0]).is_some() && covariance_bits(&single[4]).is_none());
    }
}

/// `Simulator::designed` is the hand assembly (autopilot designed at the plan's airspeed,
/// manager of the plan) bit for bit, and refuses a turn tighter than the bank limit allows,
/// naming the plan keyword.
#[test]
fn a_designed_simulator_is_the_hand_assembly_and_refuses_infeasible_turns() {
    use crate::autopilot::{AutopilotConfig, AutopilotSpec};
    use crate::design::DesignSpec;
    use crate::dynamics::Dynamics;
    use crate::guidance::Follower;
    use crate::guidance::plans::Circle;
    use crate::params::AircraftParams;

    let plan = Circle::default().plan().unwrap();
    let cfg = AutopilotConfig::ratc();
    let mut hand = designed_sim(0.01, cfg, &plan, light_gusts(3), 3);
    let spec = AutopilotSpec::new(cfg, DesignSpec::default(), None, 0.0).unwrap();
    let d = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let mut built = Simulator::designed(
        d.clone(),
        &spec,
        &plan,
        Follower::default(),
        light_gusts(3),
        3,
    )
    .unwrap();
    let (a, _) = hand.run(2.0, false, 1).unwrap();
    let (b, _) = built.run(2.0, false, 1).unwrap();
    assert_eq!(history_bits(&a), history_bits(&b));
    let tight = Circle {
        radius_m: 5.0,
        ..Circle::default()
    }
    .plan()
    .unwrap();
    let e = Simulator::designed(d, &spec, &tight, Follower::default(), WindModel::calm(), 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`radius_m`"), "{e}");
}
