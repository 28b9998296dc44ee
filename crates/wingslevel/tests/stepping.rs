//! The stepping API of issue 14: `Simulator::run_steps` continues a flight bit for bit,
//! and wind, gains, plan and autopilot can be changed between calls.

mod support;

use nalgebra::{Vector2, Vector3};
use support::simulators::{self, DT, light_gusts};
use wingslevel::autopilot::{Autopilot, AutopilotConfig};
use wingslevel::design::DesignSpec;
use wingslevel::guidance::PathManager;
use wingslevel::guidance::plans::{Circle, Direction, Rectangle};
use wingslevel::sim::{History, Simulator};
use wingslevel::wind::WindModel;
use wingslevel::{Inputs, trim};

/// AOTC on the default rectangle (flown once), in [`light_gusts`] or calm air, seed 3.
fn sim(gusts: bool) -> Simulator {
    let wind = if gusts {
        light_gusts(3)
    } else {
        WindModel::calm()
    };
    let plan = Rectangle::default().plan().unwrap();
    simulators::sim(AutopilotConfig::aotc(), &plan, wind, 3)
}

fn bits(h: &History) -> Vec<u64> {
    h.t.iter()
        .chain(&h.state)
        .chain(&h.inputs)
        .chain(&h.commands)
        .chain(&h.lateral_error)
        .chain(&h.wind_ned)
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn steps_in_pieces_equal_one_run_bit_for_bit() {
    for gusts in [false, true] {
        let mut whole = sim(gusts);
        let (h_run, _) = whole.run(7.0 * 130.0 * DT, false, 1).unwrap();
        let mut pieces = sim(gusts);
        let mut h = History::default();
        for _ in 0..7 {
            let (part, _) = pieces.run_steps(130, false, 1, None).unwrap();
            assert_eq!(part.len(), 130);
            h.append(part);
        }
        assert_eq!(h.len(), h_run.len());
        assert_eq!(bits(&h), bits(&h_run), "gusts {gusts}");
        assert_eq!(whole.state(), pieces.state());
    }
}

#[test]
fn wind_change_takes_effect_at_the_next_step() {
    let mut s = sim(false);
    s.run_steps(200, false, 1, None).unwrap();
    let w = Vector3::new(4.0, -2.0, 0.0);
    let mut twin = s.clone();
    s.set_wind(WindModel::steady(w).unwrap());
    let (h, _) = s.run_steps(1, false, 1, None).unwrap();
    assert_eq!(&h.wind_ned[..], w.as_slice());
    // The state after that one step differs from the calm twin's, the one before it not.
    let (hc, _) = twin.run_steps(1, false, 1, None).unwrap();
    assert_eq!(&hc.wind_ned[..], &[0.0, 0.0, 0.0]);
    assert_ne!(&h.state[..], &hc.state[..]);
    // Airspeed changed by the wind's part along the flight at once.
    assert!(
        (h.va[0] - hc.va[0]).abs() > 0.5,
        "{} vs {}",
        h.va[0],
        hc.va[0]
    );
}

#[test]
fn gain_change_alters_the_next_steps_only() {
    let mut a = sim(false);
    a.run_steps(300, false, 1, None).unwrap();
    let mut b = a.clone();
    let mut g = *a.autopilot().gains();
    g.roll_kp *= 3.0;
    b.set_gains(g).unwrap();
    assert_eq!(b.autopilot().gains().roll_kp, g.roll_kp);
    let (ha, _) = a.run_steps(600, false, 1, None).unwrap();
    let (hb, _) = b.run_steps(600, false, 1, None).unwrap();
    assert_ne!(bits(&ha), bits(&hb));
    let mut bad = g;
    bad.roll_kp = f64::NAN;
    assert!(b.set_gains(bad).is_err());
    assert_eq!(b.autopilot().gains().roll_kp, g.roll_kp);
}

#[test]
fn held_inputs_are_applied_and_plans_switch_in_flight() {
    let mut s = sim(false);
    s.run_steps(100, false, 1, None).unwrap();
    let t = trim(s.dynamics(), 25.0, 0.0, f64::INFINITY).unwrap();
    let u: Inputs = t.inputs;
    let (h, _) = s.run_steps(50, false, 1, Some(u)).unwrap();
    for k in 0..50 {
        assert_eq!(&h.inputs[4 * k..4 * k + 4], &u.to_array());
    }
    // A loiter plan from the current state: time and state continue.
    let t0 = s.time();
    let x0 = *s.state();
    let orbit = Circle {
        center: Vector2::new(x0[0] + 300.0, x0[1]),
        radius_m: 200.0,
        direction: Direction::Clockwise,
        turns: None,
        altitude_m: 150.0,
        airspeed_mps: 25.0,
    }
    .plan()
    .unwrap();
    s.set_plan(PathManager::new(&orbit).unwrap());
    let (h, _) = s.run_steps(3000, false, 1, None).unwrap();
    assert!((h.t[0] - (t0 + DT)).abs() < 1e-9);
    assert!(h.kind.iter().all(|&k| k == 2), "orbit segments only");
    let tail = &h.lateral_error[2000..];
    let worst = tail.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(worst < 15.0, "orbit captured within 15 m, worst {worst}");
}

#[test]
fn autopilot_switch_keeps_state_and_time() {
    let mut s = sim(false);
    s.run_steps(200, false, 1, None).unwrap();
    let x = *s.state();
    let ratc = Autopilot::design(
        s.dynamics(),
        25.0,
        &DesignSpec::default(),
        AutopilotConfig::ratc(),
    )
    .unwrap();
    s.set_autopilot(ratc, true);
    assert_eq!(s.autopilot().config().kappa, 1.0);
    assert_eq!(*s.state(), x);
    let (h, _) = s.run_steps(10, false, 1, None).unwrap();
    assert!((h.t[0] - 201.0 * DT).abs() < 1e-9);
    assert!(s.run_steps(1, false, 0, None).is_err());
}
