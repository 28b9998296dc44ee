//! Guidance invariants: a kinematic unicycle flies every plan to its end through the one
//! path manager and the default follower.
//!
//! Unicycle: constant 25 m/s, course following `chi_c` through a first-order lag of
//! `TAU` s, Euler steps of 0.01 s. Started on the path at the plan's start pose.

use nalgebra::{Vector2, Vector3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use wingslevel::Error;
use wingslevel::guidance::plans::{self, Circle, Direction, FigureEight, Rectangle};
use wingslevel::guidance::{
    Follower, Path, PathManager, Plan, Pose, SegmentKind, WaypointMode, lateral_error,
};
use wingslevel::state::wrap_pi;

const V: f64 = 25.0;
const DT: f64 = 0.01;
const TAU: f64 = 0.5;
/// Lateral-error tube (m) for plans flown with fillets, orbits or Dubins arcs.
const TUBE_M: f64 = 10.0;

/// One visited segment: (index, kind, lambda of an arc).
type Visit = (usize, SegmentKind, Option<f64>);

struct Flight {
    visits: Vec<Visit>,
    max_abs_err: f64,
    /// Largest change of the course command between two steps (rad).
    max_chi_c_step: f64,
    /// `(step, wrapped change of chi_c)` at every segment switch.
    switch_steps: Vec<f64>,
    end: Pose,
    time_s: f64,
    finished: bool,
}

fn lambda_of(path: &Path) -> Option<f64> {
    match *path {
        Path::Orbit { lambda, .. } => Some(lambda),
        Path::Line { .. } => None,
    }
}

fn fly(plan: &Plan, t_max: f64) -> Flight {
    let mut mgr = PathManager::new(plan).unwrap();
    let f = Follower::default();
    let start = mgr.start();
    let (mut pos, mut chi) = (start.position, start.course);
    let mut fl = Flight {
        visits: vec![],
        max_abs_err: 0.0,
        max_chi_c_step: 0.0,
        switch_steps: vec![],
        end: start,
        time_s: 0.0,
        finished: false,
    };
    let mut last: Option<(usize, f64)> = None;
    let mut t = 0.0;
    while t < t_max {
        let cmd = mgr.update(&pos);
        if mgr.finished() {
            fl.finished = true;
            break;
        }
        let chi_c = f.course_command(&cmd, &pos, chi);
        assert!(chi_c.is_finite());
        assert!(
            (chi_c - chi).abs() <= PI + f.chi_inf + 1e-9,
            "command near chi"
        );
        if let Some((idx, prev)) = last {
            let step = wrap_pi(chi_c - prev);
            fl.max_chi_c_step = fl.max_chi_c_step.max(step.abs());
            if idx != cmd.index {
                fl.switch_steps.push(step);
            }
        }
        if fl.visits.last().map(|v| v.0) != Some(cmd.index) {
            fl.visits.push((cmd.index, cmd.kind, lambda_of(&cmd.path)));
        }
        last = Some((cmd.index, chi_c));
        fl.max_abs_err = fl.max_abs_err.max(lateral_error(&cmd.path, &pos).abs());
        assert_eq!(cmd.va_c, plan.airspeed_mps);
        assert_eq!(cmd.h_c, plan.altitude_m);
        chi += DT * wrap_pi(chi_c - chi) / TAU;
        pos += V * DT * Vector3::new(chi.cos(), chi.sin(), 0.0);
        t += DT;
    }
    fl.end = Pose {
        position: pos,
        course: chi,
    };
    fl.time_s = t;
    fl
}

use SegmentKind::{Fillet, Line, Orbit};

fn pattern(v: &[Visit]) -> Vec<(SegmentKind, Option<f64>)> {
    v.iter().map(|&(_, k, l)| (k, l)).collect()
}

fn indices_in_order(v: &[Visit]) {
    for (i, x) in v.iter().enumerate() {
        assert_eq!(x.0, i, "segments visited in order");
    }
}

#[test]
fn figure_eight_is_flown_in_the_papers_order() {
    let fe = FigureEight::default();
    let plan = fe.plan().unwrap();
    let mgr = PathManager::new(&plan).unwrap();
    let start = mgr.start();
    assert!((start.position - Vector3::new(0.0, 0.0, -150.0)).norm() < 1e-9);
    assert!(
        (start.course - 3.0 * FRAC_PI_4).abs() < 1e-12,
        "starts heading south-east"
    );
    let fl = fly(&plan, 1000.0);
    assert!(fl.finished);
    let ccw = Some(-1.0);
    let cw = Some(1.0);
    #[rustfmt::skip]
    let expect = vec![
        (Line, None), (Fillet, ccw), (Line, None), (Fillet, ccw), (Line, None), (Fillet, ccw),
        (Line, None), (Line, None), // straight through the centre: no fillet
        (Fillet, cw), (Line, None), (Fillet, cw), (Line, None), (Fillet, cw), (Line, None),
    ];
    assert_eq!(pattern(&fl.visits), expect);
    indices_in_order(&fl.visits);
    assert_eq!(fl.visits.len(), mgr.segments().len());
    assert!(fl.max_abs_err < TUBE_M, "tube: {}", fl.max_abs_err);
    // ends at the centre heading south-east
    assert!(fl.end.position.xy().norm() < 2.0, "{:?}", fl.end.position);
    assert!(wrap_pi(fl.end.course - 3.0 * FRAC_PI_4).abs() < 0.02);
    // fillets leave no course-command step (the bisector manager steps by 90 deg)
    assert!(
        fl.max_chi_c_step < 5f64.to_radians(),
        "{}",
        fl.max_chi_c_step
    );
    // first leg is the SE one; the crossing legs head south-west
    let dir = |i: usize| match mgr.segments()[i].path {
        Path::Line { dir, .. } => dir.y.atan2(dir.x),
        _ => panic!("not a line"),
    };
    assert!((dir(0) - 3.0 * FRAC_PI_4).abs() < 1e-12);
    assert!((dir(6) + 3.0 * FRAC_PI_4).abs() < 1e-12 && (dir(7) + 3.0 * FRAC_PI_4).abs() < 1e-12);
}

#[test]
fn figure_eight_repeats_through_the_centre() {
    let plan = FigureEight {
        repeat: true,
        ..Default::default()
    }
    .plan()
    .unwrap();
    let n = PathManager::new(&plan).unwrap().segments().len();
    assert_eq!(n, 14, "the duplicated closing centre waypoint is dropped");
    let lap_s = 4.0 * 500.0 / V * 2.0; // upper bound on one lap
    let fl = fly(&plan, 2.0 * lap_s);
    assert!(!fl.finished);
    assert!(fl.visits.len() > n + 1);
    // after the last segment the first one follows, with no course step (zero turn)
    assert_eq!(fl.visits[n].0, 0);
    assert!(fl.max_chi_c_step < 5f64.to_radians());
    assert!(fl.max_abs_err < TUBE_M);
}

#[test]
fn circle_for_one_turn_and_for_ever() {
    for direction in [Direction::Clockwise, Direction::CounterClockwise] {
        let c = Circle {
            direction,
            ..Default::default()
        };
        let fl = fly(&c.plan().unwrap(), 200.0);
        assert!(fl.finished);
        let one_turn = 2.0 * PI * c.radius_m / V;
        // the lagged unicycle settles about V TAU / k_orbit = 6 m outside: 1.5 s longer
        assert!(
            (fl.time_s - one_turn).abs() < 2.0,
            "{} vs {one_turn}",
            fl.time_s
        );
        assert_eq!(pattern(&fl.visits), vec![(Orbit, Some(direction.lambda()))]);
        assert!(fl.max_abs_err < TUBE_M, "{}", fl.max_abs_err);
        // back at the start, north of the centre
        assert!(
            (fl.end.position - Vector3::new(c.radius_m, 0.0, 0.0))
                .xy()
                .norm()
                < TUBE_M
        );
    }
    let forever = Circle {
        turns: None,
        ..Default::default()
    };
    let fl = fly(&forever.plan().unwrap(), 300.0);
    assert!(!fl.finished && fl.max_abs_err < TUBE_M);
}

#[test]
fn rectangle_both_directions() {
    for (direction, lambda) in [
        (Direction::Clockwise, 1.0),
        (Direction::CounterClockwise, -1.0),
    ] {
        let r = Rectangle {
            direction,
            heading_rad: 0.5,
            ..Default::default()
        };
        let plan = r.plan().unwrap();
        let start = plan.start().unwrap();
        assert!((start.course - 0.5).abs() < 1e-12);
        let fl = fly(&plan, 1000.0);
        assert!(fl.finished);
        let mut expect = vec![(Line, None)];
        for _ in 0..4 {
            expect.push((Fillet, Some(lambda)));
            expect.push((Line, None));
        }
        assert_eq!(pattern(&fl.visits), expect);
        indices_in_order(&fl.visits);
        assert!(fl.max_abs_err < TUBE_M, "{}", fl.max_abs_err);
        assert!((fl.end.position - start.position).xy().norm() < 2.0);
        // the centre is on the turning side: clockwise keeps it to the right
        let (_, e) = wingslevel::guidance::line_errors(
            &start.position,
            &Vector3::new(0.5f64.cos(), 0.5f64.sin(), 0.0),
            &Vector3::zeros(),
        );
        assert!((e - lambda * 0.5 * r.width_m).abs() < 1e-9);
    }
}

#[test]
fn dubins_plan_is_flown_in_order() {
    let plan = plans::dubins(
        &[
            (0.0, 0.0, 0.0),
            (800.0, 600.0, FRAC_PI_2),
            (0.0, 1200.0, PI),
            (-300.0, 200.0, -FRAC_PI_2),
        ],
        150.0,
        150.0,
        V,
    )
    .unwrap();
    let mgr = PathManager::new(&plan).unwrap();
    let fl = fly(&plan, 1000.0);
    assert!(fl.finished);
    indices_in_order(&fl.visits);
    assert_eq!(fl.visits.len(), mgr.segments().len());
    assert!(fl.max_abs_err < TUBE_M, "{}", fl.max_abs_err);
    assert!(
        (fl.end.position - Vector3::new(-300.0, 200.0, 0.0))
            .xy()
            .norm()
            < 5.0
    );
    // course lag on the last arc: TAU V / R = 0.08 rad
    assert!(
        wrap_pi(fl.end.course + FRAC_PI_2).abs() < 0.1,
        "{:?}",
        fl.end
    );
}

#[test]
fn dubins_arc_longer_than_half_a_turn_is_not_cut_short() {
    // end 50 m to the right with the same course: RSR (or LSL) with a 3/4 turn at the end,
    // whose entry already lies past the exit half plane (the arming logic of Alg. 8)
    let (r, end) = (100.0, Pose::new(0.0, 50.0, -150.0, 0.0));
    let best =
        wingslevel::guidance::dubins_path(&Pose::new(0.0, 0.0, -150.0, 0.0), &end, r).unwrap();
    assert!(best.sweep_start.max(best.sweep_end) > PI);
    let plan = plans::dubins(&[(0.0, 0.0, 0.0), (0.0, 50.0, 0.0)], r, 150.0, V).unwrap();
    let mgr = PathManager::new(&plan).unwrap();
    let fl = fly(&plan, 500.0);
    assert!(fl.finished);
    assert_eq!(fl.visits.len(), mgr.segments().len());
    // flew (nearly) the whole length, not a shortcut
    assert!(
        fl.time_s * V > best.length - 20.0,
        "{} vs {}",
        fl.time_s * V,
        best.length
    );
    let miss = (fl.end.position - end.position).xy().norm();
    assert!(miss < 10.0, "{miss} {:?}", fl.end);
    assert!(fl.max_abs_err < TUBE_M);
}

#[test]
fn bisector_lines_step_the_course_command_by_the_turn_angle() {
    for turn_deg in [90.0f64, 60.0, -45.0] {
        let t = turn_deg.to_radians();
        let pts = [
            Vector2::new(0.0, 0.0),
            Vector2::new(1000.0, 0.0),
            Vector2::new(1000.0 + 1000.0 * t.cos(), 1000.0 * t.sin()),
        ];
        let plan = plans::waypoints(&pts, WaypointMode::Lines, 150.0, V).unwrap();
        let fl = fly(&plan, 200.0);
        assert!(fl.finished);
        assert_eq!(pattern(&fl.visits), vec![(Line, None), (Line, None)]);
        assert_eq!(fl.switch_steps.len(), 1);
        let step = fl.switch_steps[0];
        assert!(
            (step - t).abs() < 2f64.to_radians(),
            "step {step} vs turn {t}"
        );
    }
}

#[test]
fn collinear_waypoints_get_no_fillet() {
    let pts = [
        Vector2::new(0.0, 0.0),
        Vector2::new(500.0, 0.0),
        Vector2::new(1000.0, 0.0),
        Vector2::new(1000.0, 800.0),
    ];
    let plan = plans::waypoints(&pts, WaypointMode::Fillets { radius_m: 100.0 }, 150.0, V).unwrap();
    let mgr = PathManager::new(&plan).unwrap();
    let kinds: Vec<_> = mgr.segments().iter().map(|s| s.kind).collect();
    assert_eq!(kinds, vec![Line, Line, Fillet, Line]);
    let fl = fly(&plan, 200.0);
    assert!(fl.finished);
    // the straight-through switch leaves the command unchanged
    assert!(fl.switch_steps[0].abs() < 1e-9, "{:?}", fl.switch_steps);
    assert!(fl.max_chi_c_step < 5f64.to_radians());
}

#[test]
fn too_short_legs_and_bad_waypoints_are_errors() {
    let wp = |pts: &[(f64, f64)], mode| {
        let v: Vec<_> = pts.iter().map(|&(n, e)| Vector2::new(n, e)).collect();
        plans::waypoints(&v, mode, 150.0, V)
    };
    let fil = WaypointMode::Fillets { radius_m: 100.0 };
    // a 150 m leg between two 90 deg corners needs 200 m of fillet
    let r = wp(
        &[(0.0, 0.0), (1000.0, 0.0), (1000.0, 150.0), (0.0, 150.0)],
        fil,
    );
    assert!(
        matches!(r, Err(Error::Argument { ref name, .. }) if name == "radius_m"),
        "{r:?}"
    );
    // the same with room to spare is fine, and line mode never needs room
    assert!(
        wp(
            &[(0.0, 0.0), (1000.0, 0.0), (1000.0, 250.0), (0.0, 250.0)],
            fil
        )
        .is_ok()
    );
    let lines = WaypointMode::Lines;
    assert!(
        wp(
            &[(0.0, 0.0), (1000.0, 0.0), (1000.0, 150.0), (0.0, 150.0)],
            lines
        )
        .is_ok()
    );
    // reversal, coincident points, too few points, bad radius
    assert!(wp(&[(0.0, 0.0), (1000.0, 0.0), (0.0, 0.0)], lines).is_err());
    assert!(wp(&[(0.0, 0.0), (0.0, 0.0), (10.0, 0.0)], lines).is_err());
    assert!(wp(&[(0.0, 0.0)], lines).is_err());
    assert!(
        wp(
            &[(0.0, 0.0), (1.0, 0.0)],
            WaypointMode::Fillets { radius_m: -1.0 }
        )
        .is_err()
    );
    // figure-eight whose fillets do not fit its sides
    let fe = FigureEight {
        side_m: 200.0,
        fillet_radius_m: 120.0,
        ..Default::default()
    };
    assert!(fe.plan().is_err());
    assert!(Follower::new(0.0, 0.02, 2.0).is_err());
    assert!(Follower::new(1.0, f64::NAN, 2.0).is_err());
    assert!(Follower::default().validate().is_ok());
}

#[test]
fn initial_state_starts_on_the_path() {
    let plan = Rectangle::default().plan().unwrap();
    let x = plan.initial_state().unwrap();
    let (phi, theta, psi) = wingslevel::state::euler(&x);
    assert!(phi.abs() < 1e-12 && theta.abs() < 1e-12 && psi.abs() < 1e-12);
    assert_eq!(x[2], -150.0);
    assert_eq!(x[3], 25.0);
    let mut mgr = PathManager::new(&plan).unwrap();
    let cmd = mgr.update(&Vector3::new(x[0], x[1], x[2]));
    assert_eq!(cmd.index, 0);
    assert!(lateral_error(&cmd.path, &Vector3::new(x[0], x[1], x[2])).abs() < 1e-9);
}
