//! Dubins paths between two (position, course) configurations (Beard & McLain ch. 11,
//! Algorithms 7-8): a turn on a circle of radius `R`, a tangent line, a turn on a second
//! circle. The four candidates RSR, RSL, LSR and LSL are built geometrically and the
//! shortest feasible one is chosen.
//!
//! Right turns are clockwise seen from above (`lambda = +1`) and increase the course.
//! All computed points take the down component of the start position.

use super::{Pose, course_dir};
use crate::error::{Error, Result, check_positive};
use crate::state::wrap_pi;
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// Which turns a Dubins path makes: first letter the start turn, last the end turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DubinsKind {
    /// Right, straight, right.
    Rsr,
    /// Right, straight, left.
    Rsl,
    /// Left, straight, right.
    Lsr,
    /// Left, straight, left.
    Lsl,
}

impl DubinsKind {
    /// All four, in the order of [`dubins_candidates`].
    pub const ALL: [DubinsKind; 4] = [
        DubinsKind::Rsr,
        DubinsKind::Rsl,
        DubinsKind::Lsr,
        DubinsKind::Lsl,
    ];

    /// `(lambda_start, lambda_end)`: +1 for a right (clockwise) turn, -1 for left.
    pub fn lambdas(self) -> (f64, f64) {
        match self {
            DubinsKind::Rsr => (1.0, 1.0),
            DubinsKind::Rsl => (1.0, -1.0),
            DubinsKind::Lsr => (-1.0, 1.0),
            DubinsKind::Lsl => (-1.0, -1.0),
        }
    }
}

/// One Dubins path: start arc, tangent line from `z1` to `z2`, end arc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DubinsPath {
    /// Which of the four candidates.
    pub kind: DubinsKind,
    /// Turn radius (m).
    pub radius: f64,
    /// Start configuration.
    pub start: Pose,
    /// End configuration.
    pub end: Pose,
    /// Centre of the start circle.
    pub center_start: Vector3<f64>,
    /// Direction of the start turn (+1 right / clockwise).
    pub lambda_start: f64,
    /// Angle turned on the start circle (rad, in [0, 2 pi)).
    pub sweep_start: f64,
    /// Where the line begins (end of the start arc).
    pub z1: Vector3<f64>,
    /// Where the line ends (start of the end arc).
    pub z2: Vector3<f64>,
    /// Unit direction of the line.
    pub q: Vector3<f64>,
    /// Length of the line (m), >= 0.
    pub line_length: f64,
    /// Centre of the end circle.
    pub center_end: Vector3<f64>,
    /// Direction of the end turn.
    pub lambda_end: f64,
    /// Angle turned on the end circle (rad, in [0, 2 pi)).
    pub sweep_end: f64,
    /// Total length (m).
    pub length: f64,
}

/// Sweeps this close to 0 or 2 pi are treated as no turn at all.
const SWEEP_EPS: f64 = 1e-9;

fn sweep(a: f64) -> f64 {
    let s = a.rem_euclid(TAU);
    if !(SWEEP_EPS..=TAU - SWEEP_EPS).contains(&s) {
        0.0
    } else {
        s
    }
}

/// Unit vector to the right of course `chi` (horizontal).
#[inline]
fn right_of(chi: f64) -> Vector3<f64> {
    Vector3::new(-chi.sin(), chi.cos(), 0.0)
}

/// Centre of the turning circle of radius `r` at `pose` for direction `lambda`.
pub fn turn_center(pose: &Pose, r: f64, lambda: f64) -> Vector3<f64> {
    pose.position + lambda * r * right_of(pose.course)
}

/// The candidate `kind` from `start` to `end`, or `None` if it does not exist (the
/// circles of an RSL/LSR path are closer than `2 R`). `radius` must be > 0.
pub fn dubins_candidate(
    start: &Pose,
    end: &Pose,
    radius: f64,
    kind: DubinsKind,
) -> Option<DubinsPath> {
    let (l1, l2) = kind.lambdas();
    let z = start.position.z;
    let mut c1 = turn_center(start, radius, l1);
    let mut c2 = turn_center(end, radius, l2);
    c1.z = z;
    c2.z = z;
    let dc = c2 - c1;
    let ell = dc.x.hypot(dc.y);
    let theta = dc.y.atan2(dc.x);
    let (chi_u, line_length) = if l1 == l2 {
        if ell < 1e-9 * radius.max(1.0) {
            // same circle: one arc reaches the end configuration
            (end.course, 0.0)
        } else {
            (theta, ell)
        }
    } else {
        if ell < 2.0 * radius {
            return None;
        }
        let l = (ell * ell - 4.0 * radius * radius).max(0.0).sqrt();
        (theta + (2.0 * l1 * radius).atan2(l), l)
    };
    let sweep_start = sweep(l1 * (chi_u - start.course));
    let sweep_end = sweep(l2 * (end.course - chi_u));
    let z1 = c1 - l1 * radius * right_of(chi_u);
    let z2 = c2 - l2 * radius * right_of(chi_u);
    Some(DubinsPath {
        kind,
        radius,
        start: *start,
        end: *end,
        center_start: c1,
        lambda_start: l1,
        sweep_start,
        z1,
        z2,
        q: course_dir(chi_u),
        line_length,
        center_end: c2,
        lambda_end: l2,
        sweep_end,
        length: radius * (sweep_start + sweep_end) + line_length,
    })
}

/// The four candidates in the order RSR, RSL, LSR, LSL (`None` where infeasible).
pub fn dubins_candidates(start: &Pose, end: &Pose, radius: f64) -> [Option<DubinsPath>; 4] {
    DubinsKind::ALL.map(|k| dubins_candidate(start, end, radius, k))
}

/// The shortest Dubins path from `start` to `end` with turn radius `radius`.
pub fn dubins_path(start: &Pose, end: &Pose, radius: f64) -> Result<DubinsPath> {
    check_positive("radius_m", radius)?;
    for (name, p) in [("start", start), ("end", end)] {
        if !(p.position.iter().all(|v| v.is_finite()) && p.course.is_finite()) {
            return Err(Error::argument(
                name,
                format!("{:?}", p),
                "a finite position and course",
            ));
        }
    }
    dubins_candidates(start, end, radius)
        .into_iter()
        .flatten()
        .min_by(|a, b| a.length.total_cmp(&b.length))
        .ok_or_else(|| Error::argument("radius_m", radius, "a radius giving a Dubins path"))
}

impl DubinsPath {
    /// The pose after travelling `s` metres along the path (clamped to `[0, length]`).
    pub fn pose_at(&self, s: f64) -> Pose {
        let s = s.clamp(0.0, self.length);
        let r = self.radius;
        let a1 = r * self.sweep_start;
        if s <= a1 {
            return arc_pose(&self.start, self.center_start, self.lambda_start, r, s / r);
        }
        let s = s - a1;
        if s <= self.line_length {
            return Pose {
                position: self.z1 + s * self.q,
                course: wrap_pi(course_of_q(&self.q)),
            };
        }
        let s = s - self.line_length;
        let at_z2 = Pose {
            position: self.z2,
            course: course_of_q(&self.q),
        };
        arc_pose(&at_z2, self.center_end, self.lambda_end, r, s / r)
    }
}

fn course_of_q(q: &Vector3<f64>) -> f64 {
    q.y.atan2(q.x)
}

/// Pose after turning by `angle` (rad, >= 0) from `from` on the circle `center`.
fn arc_pose(from: &Pose, center: Vector3<f64>, lambda: f64, r: f64, angle: f64) -> Pose {
    let course = from.course + lambda * angle;
    Pose {
        position: center - lambda * r * right_of(course),
        course: wrap_pi(course),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const R: f64 = 100.0;

    fn case() -> (Pose, Pose) {
        // start at the origin heading north, end 4R east heading south
        (
            Pose::new(0.0, 0.0, -150.0, 0.0),
            Pose::new(0.0, 4.0 * R, -150.0, PI),
        )
    }

    #[test]
    fn four_candidate_lengths_by_hand() {
        let (s, e) = case();
        let c = dubins_candidates(&s, &e, R);
        let len = |i: usize| c[i].unwrap().length;
        // RSR: quarter turn right, 2R east, quarter turn right
        assert!((len(0) - (PI + 2.0) * R).abs() < 1e-9);
        // RSL and LSR: circles 4R apart, tangent 2 sqrt(3) R, turns 2pi/3 and 5pi/3
        let cross = (7.0 * PI / 3.0 + 2.0 * 3f64.sqrt()) * R;
        assert!((len(1) - cross).abs() < 1e-9);
        assert!((len(2) - cross).abs() < 1e-9);
        // LSL: three-quarter turns on circles 6R apart
        assert!((len(3) - (3.0 * PI + 6.0) * R).abs() < 1e-9);
        let best = dubins_path(&s, &e, R).unwrap();
        assert_eq!(best.kind, DubinsKind::Rsr);
        assert!((best.sweep_start - PI / 2.0).abs() < 1e-12);
        assert!((best.line_length - 2.0 * R).abs() < 1e-9);
    }

    #[test]
    fn chosen_is_shortest_and_joins_are_continuous() {
        let starts = [
            Pose::new(0.0, 0.0, 0.0, 0.3),
            Pose::new(50.0, -20.0, 0.0, -2.0),
            Pose::new(0.0, 0.0, 0.0, PI),
        ];
        let ends = [
            Pose::new(600.0, 300.0, 0.0, 2.5),
            Pose::new(-100.0, 150.0, 0.0, 0.0),
            Pose::new(30.0, 10.0, 0.0, -1.0),
            Pose::new(0.0, 500.0, 0.0, PI),
        ];
        for s in &starts {
            for e in &ends {
                let best = dubins_path(s, e, R).unwrap();
                for c in dubins_candidates(s, e, R).into_iter().flatten() {
                    assert!(best.length <= c.length + 1e-9);
                    check_continuity(&c);
                }
            }
        }
    }

    fn check_continuity(p: &DubinsPath) {
        let close = |a: &Pose, b: &Pose| {
            (a.position - b.position).norm() < 1e-6 && wrap_pi(a.course - b.course).abs() < 1e-9
        };
        let a1 = p.radius * p.sweep_start;
        assert!(close(&p.pose_at(0.0), &p.start));
        let z1 = Pose {
            position: p.z1,
            course: course_of_q(&p.q),
        };
        assert!(close(&p.pose_at(a1), &z1), "{:?}", p.kind);
        let z2 = Pose {
            position: p.z2,
            course: course_of_q(&p.q),
        };
        assert!(close(&p.pose_at(a1 + p.line_length), &z2));
        assert!((p.z1 + p.line_length * p.q - p.z2).norm() < 1e-6);
        assert!(
            close(&p.pose_at(p.length), &p.end),
            "{:?} {:?}",
            p.kind,
            p.pose_at(p.length)
        );
        // both tangent points lie on their circles
        assert!(((p.z1 - p.center_start).norm() - p.radius).abs() < 1e-6);
        assert!(((p.z2 - p.center_end).norm() - p.radius).abs() < 1e-6);
        // sampled path moves at unit speed (no jumps)
        let n = 200;
        let ds = p.length / n as f64;
        for i in 0..n {
            let a = p.pose_at(i as f64 * ds).position;
            let b = p.pose_at((i + 1) as f64 * ds).position;
            assert!((a - b).norm() <= ds + 1e-6);
        }
    }

    #[test]
    fn infeasible_cross_tangents_and_bad_radius() {
        let s = Pose::new(0.0, 0.0, 0.0, 0.0);
        let e = Pose::new(0.0, 50.0, 0.0, 0.0); // 50 m east, same course, R = 100
        let c = dubins_candidates(&s, &e, R);
        // RSL: centres (0, 100) and (0, -50) are 150 m apart < 2R; LSR: (0, -100) and
        // (0, 150), 250 m apart, exists
        assert!(c[1].is_none() && c[2].is_some());
        assert!(c[0].is_some() && c[3].is_some());
        assert!(dubins_path(&s, &e, 0.0).is_err());
        assert!(dubins_path(&s, &e, f64::NAN).is_err());
    }
}
