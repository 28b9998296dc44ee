//! The path manager (Beard & McLain ch. 11): turns a [`Plan`] into a list of segments at
//! construction and, every step, advances along it by half-plane switching.
//!
//! All modes reduce to one [`Segment`] list, so `update` is a few dot products and never
//! allocates. Arcs whose exit half plane the aircraft may start inside (a Dubins turn of
//! more than half a circle) are *armed* first, as in Beard's Alg. 8: the switch happens
//! only after the aircraft has been behind the half plane.

use super::dubins::dubins_path;
use super::legs::SegmentCommand;
use super::plans::{Plan, Route, WaypointMode};
use super::{Path, PathCommand, Pose, SegmentKind, course_dir, course_of};
use crate::error::{Error, Result, check_positive, check_range};
use crate::state::{State, state_from_euler, wrap_pi};
use nalgebra::Vector3;
use std::f64::consts::{PI, TAU};

/// Turns smaller than this (rad) count as straight through: no fillet, no course step.
pub const STRAIGHT_TURN_RAD: f64 = 1e-6;

/// When a segment is done.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentEnd {
    /// When `(p - point) . normal >= 0` (horizontal); if `arm`, only after the aircraft
    /// has been at `(p - point) . normal <= 0` since the segment began.
    HalfPlane {
        /// A point on the boundary, NED (m).
        point: Vector3<f64>,
        /// Unit normal pointing into the "done" side (horizontal).
        normal: Vector3<f64>,
        /// Require being behind the boundary first.
        arm: bool,
    },
    /// An orbit done after this many turns around its centre (> 0).
    Turns(f64),
    /// Never done (an orbit for ever).
    Never,
}

/// One piece of a plan: a path, what it is, and when it ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// The path to follow.
    pub path: Path,
    /// Line, fillet (corner arc) or orbit.
    pub kind: SegmentKind,
    /// The switching condition.
    pub end: SegmentEnd,
}

/// The one path manager of every autopilot: `Clone + Send + Sync`, no allocation per step.
#[derive(Debug, Clone)]
pub struct PathManager {
    segments: Vec<Segment>,
    start: Pose,
    va_c: f64,
    h_c: f64,
    /// Per-segment `(va_c, h_c)`: the plan's pair everywhere, except for a
    /// [`Route::Segments`] plan, which carries its own per segment.
    cmds: Vec<(f64, f64)>,
    repeat: bool,
    /// Per segment: a straight part of an imaging leg (line, camera on, not a transition);
    /// empty (all `false`) for plans other than [`Route::Segments`].
    imaging_lines: Vec<bool>,
    active: usize,
    lap: usize,
    finished: bool,
    armed: bool,
    swept: f64,
    last_gamma: Option<f64>,
}

#[inline]
fn horiz(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, v.y, 0.0)
}

fn finite_points(name: &str, pts: impl Iterator<Item = Vector3<f64>>) -> Result<()> {
    for (i, p) in pts.enumerate() {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(Error::argument(
                name,
                format!("entry {i} = ({}, {}, {})", p.x, p.y, p.z),
                "finite coordinates",
            ));
        }
    }
    Ok(())
}

struct Corner {
    turn: f64,
    trim: f64,
}

fn waypoint_segments(
    points: &[Vector3<f64>],
    mode: WaypointMode,
    repeat: bool,
) -> Result<(Vec<Segment>, Pose)> {
    finite_points("points", points.iter().copied())?;
    let mut n = points.len();
    if repeat && n >= 2 && horiz(points[0] - points[n - 1]).norm() < 1e-6 {
        n -= 1; // a closed list: the last point is the first
    }
    let pts = &points[..n];
    let need = if repeat { 3 } else { 2 };
    if n < need {
        return Err(Error::argument(
            "points",
            format!("{n} distinct waypoints"),
            "at least 2 waypoints (3 if the plan repeats)",
        ));
    }
    let radius = match mode {
        WaypointMode::Lines => None,
        WaypointMode::Fillets { radius_m } => Some(check_positive("radius_m", radius_m)?),
    };
    let nlegs = if repeat { n } else { n - 1 };
    let mut q = Vec::with_capacity(nlegs);
    let mut len = Vec::with_capacity(nlegs);
    for i in 0..nlegs {
        let j = (i + 1) % n;
        let d = horiz(pts[j] - pts[i]);
        let l = d.norm();
        if !(l.is_finite() && (d / l).iter().all(|v| v.is_finite())) {
            return Err(Error::argument(
                "points",
                format!("waypoints {i} and {j}"),
                &format!(
                    "coordinates whose leg has a finite length and direction: the leg from \
                     ({:e}, {:e}) to ({:e}, {:e}) overflows",
                    pts[i].x, pts[i].y, pts[j].x, pts[j].y
                ),
            ));
        }
        if l < 1e-6 {
            return Err(Error::argument(
                "points",
                format!("waypoints {i} and {j} at the same position"),
                "consecutive waypoints at distinct horizontal positions",
            ));
        }
        q.push(d / l);
        len.push(l);
    }
    // corner at waypoint j between leg j-1 (in) and leg j (out)
    let corner = |j: usize| -> Option<Corner> {
        if !repeat && (j == 0 || j == n - 1) {
            return None;
        }
        let (qi, qo) = (q[(j + nlegs - 1) % nlegs], q[j]);
        let turn = (qi.x * qo.y - qi.y * qo.x).atan2(qi.dot(&qo));
        let trim = match radius {
            Some(r) if turn.abs() >= STRAIGHT_TURN_RAD => r * (0.5 * turn.abs()).tan(),
            _ => 0.0,
        };
        Some(Corner { turn, trim })
    };
    for j in 0..n {
        if let Some(c) = corner(j) {
            if c.turn.abs() > PI - STRAIGHT_TURN_RAD {
                return Err(Error::argument(
                    "points",
                    format!("waypoint {j} reverses the direction of flight"),
                    "legs that turn by less than 180 deg",
                ));
            }
        }
    }
    let trim_at = |j: usize| corner(j).map_or(0.0, |c| c.trim);
    for (i, &l) in len.iter().enumerate() {
        let j = (i + 1) % n;
        let needed = trim_at(i) + trim_at(j);
        if needed > l + 1e-9 {
            return Err(Error::argument(
                "radius_m",
                radius.unwrap_or(0.0),
                &format!(
                    "a fillet radius whose arcs fit the legs: leg {i} (waypoint {i} to {j}) \
                     is {l:.1} m long but its fillets need {needed:.1} m"
                ),
            ));
        }
    }
    let mut segs = Vec::with_capacity(2 * nlegs);
    for i in 0..nlegs {
        let j = (i + 1) % n;
        let w = pts[j];
        let line = Path::Line {
            origin: pts[i],
            dir: q[i],
        };
        let half = |point, normal, arm| SegmentEnd::HalfPlane { point, normal, arm };
        let mut push_line = |end| {
            segs.push(Segment {
                path: line,
                kind: SegmentKind::Line,
                end,
            })
        };
        match corner(j) {
            None => push_line(half(w, q[i], false)),
            Some(c) if c.turn.abs() < STRAIGHT_TURN_RAD => push_line(half(w, q[i], false)),
            Some(_) if radius.is_none() => {
                push_line(half(w, (q[i] + q[j]).normalize(), false));
            }
            Some(c) => {
                let r = radius.unwrap_or(0.0);
                let (qi, qo) = (q[i], q[j]);
                push_line(half(w - c.trim * qi, qi, false));
                let center = w + (r / (0.5 * c.turn).cos()) * (qo - qi).normalize();
                segs.push(Segment {
                    path: Path::Orbit {
                        center,
                        radius: r,
                        lambda: c.turn.signum(),
                    },
                    kind: SegmentKind::Fillet,
                    end: half(w + c.trim * qo, qo, true),
                });
            }
        }
    }
    let start = Pose {
        position: pts[0] + trim_at(0) * q[0],
        course: course_of(&q[0]),
    };
    Ok((segs, start))
}

/// Append the segments of one Dubins path (start arc, line, end arc; empty pieces left
/// out) to `segs`. Arcs are [`SegmentKind::Fillet`] and armed.
pub(crate) fn push_dubins(segs: &mut Vec<Segment>, p: &super::DubinsPath) {
    let radius = p.radius;
    if p.sweep_start > 0.0 {
        segs.push(Segment {
            path: Path::Orbit {
                center: p.center_start,
                radius,
                lambda: p.lambda_start,
            },
            kind: SegmentKind::Fillet,
            end: SegmentEnd::HalfPlane {
                point: p.z1,
                normal: p.q,
                arm: true,
            },
        });
    }
    if p.line_length > 1e-9 {
        segs.push(Segment {
            path: Path::Line {
                origin: p.z1,
                dir: p.q,
            },
            kind: SegmentKind::Line,
            end: SegmentEnd::HalfPlane {
                point: p.z2,
                normal: p.q,
                arm: false,
            },
        });
    }
    if p.sweep_end > 0.0 {
        segs.push(Segment {
            path: Path::Orbit {
                center: p.center_end,
                radius,
                lambda: p.lambda_end,
            },
            kind: SegmentKind::Fillet,
            end: SegmentEnd::HalfPlane {
                point: p.end.position,
                normal: course_dir(p.end.course),
                arm: true,
            },
        });
    }
}

fn dubins_segments(poses: &[Pose], radius: f64, repeat: bool) -> Result<(Vec<Segment>, Pose)> {
    check_positive("radius_m", radius)?;
    finite_points("poses", poses.iter().map(|p| p.position))?;
    for (i, p) in poses.iter().enumerate() {
        if !p.course.is_finite() {
            return Err(Error::argument(
                "poses",
                format!("course {i} = {}", p.course),
                "finite",
            ));
        }
    }
    let mut n = poses.len();
    if repeat
        && n >= 2
        && horiz(poses[0].position - poses[n - 1].position).norm() < 1e-6
        && wrap_pi(poses[0].course - poses[n - 1].course).abs() < 1e-9
    {
        n -= 1;
    }
    if n < 2 {
        return Err(Error::argument(
            "poses",
            format!("{n} distinct configurations"),
            "at least 2",
        ));
    }
    let npairs = if repeat { n } else { n - 1 };
    let mut segs = Vec::with_capacity(3 * npairs);
    for i in 0..npairs {
        let j = (i + 1) % n;
        let p = dubins_path(&poses[i], &poses[j], radius)?;
        if p.length < 1e-6 {
            return Err(Error::argument(
                "poses",
                format!("configurations {i} and {j} coincide"),
                "consecutive configurations that differ",
            ));
        }
        push_dubins(&mut segs, &p);
    }
    Ok((segs, poses[0]))
}

/// Check a pre-built segment list and its commands; `(va_c, h_c)` per segment.
fn prebuilt_commands(
    segments: &[Segment],
    commands: &[SegmentCommand],
    start: &Pose,
) -> Result<Vec<(f64, f64)>> {
    if segments.is_empty() || segments.len() != commands.len() {
        return Err(Error::argument(
            "segments",
            format!("{} segments, {} commands", segments.len(), commands.len()),
            "at least one segment and one command per segment",
        ));
    }
    finite_points("start", std::iter::once(start.position))?;
    let mut out = Vec::with_capacity(commands.len());
    for (i, c) in commands.iter().enumerate() {
        let va = check_positive(&format!("airspeed_mps of segment {i}"), c.airspeed_mps)?;
        let h = check_range(
            &format!("altitude_m of segment {i}"),
            c.altitude_m,
            -1.0e4,
            1.0e5,
        )?;
        out.push((va, h));
    }
    Ok(out)
}

impl PathManager {
    /// Build the segment list of `plan`; every geometry error surfaces here (too few or
    /// coincident waypoints, a reversal, legs too short for their fillets, bad radii).
    pub fn new(plan: &Plan) -> Result<Self> {
        let va_c = check_positive("airspeed_mps", plan.airspeed_mps)?;
        let h_c = check_range("altitude_m", plan.altitude_m, -1.0e4, 1.0e5)?;
        let (segments, start) = match &plan.route {
            Route::Waypoints { points, mode } => waypoint_segments(points, *mode, plan.repeat)?,
            Route::Dubins { poses, radius_m } => dubins_segments(poses, *radius_m, plan.repeat)?,
            Route::Orbit {
                center,
                radius_m,
                direction,
                turns,
            } => {
                finite_points("center", std::iter::once(*center))?;
                let r = check_positive("radius_m", *radius_m)?;
                let end = match turns {
                    Some(t) => SegmentEnd::Turns(check_positive("turns", *t)?),
                    None => SegmentEnd::Never,
                };
                let lambda = direction.lambda();
                let seg = Segment {
                    path: Path::Orbit {
                        center: *center,
                        radius: r,
                        lambda,
                    },
                    kind: SegmentKind::Orbit,
                    end,
                };
                let start = Pose {
                    position: center + Vector3::new(r, 0.0, 0.0),
                    course: lambda * 0.5 * PI,
                };
                (vec![seg], start)
            }
            Route::Segments {
                segments,
                commands,
                start,
            } => {
                let cmds = prebuilt_commands(segments, commands, start)?;
                let (va0, h0) = cmds[0];
                let imaging_lines = segments
                    .iter()
                    .zip(commands)
                    .map(|(s, c)| s.kind == SegmentKind::Line && c.imaging && !c.transition)
                    .collect();
                return Ok(PathManager {
                    segments: segments.clone(),
                    start: *start,
                    va_c: va0,
                    h_c: h0,
                    cmds,
                    repeat: plan.repeat,
                    imaging_lines,
                    active: 0,
                    lap: 0,
                    finished: false,
                    armed: false,
                    swept: 0.0,
                    last_gamma: None,
                });
            }
        };
        let cmds = vec![(va_c, h_c); segments.len()];
        Ok(PathManager {
            segments,
            start,
            va_c,
            h_c,
            cmds,
            repeat: plan.repeat,
            imaging_lines: Vec::new(),
            active: 0,
            lap: 0,
            finished: false,
            armed: false,
            swept: 0.0,
            last_gamma: None,
        })
    }

    /// Advance the active segment for the aircraft at `pos` (NED, m) and return the
    /// command. Once finished, the last segment keeps being commanded.
    pub fn update(&mut self, pos: &Vector3<f64>) -> PathCommand {
        // bounded: at most one pass over the plan per step
        for _ in 0..self.segments.len() {
            if self.finished || !self.segment_done(pos) {
                break;
            }
            if self.active + 1 < self.segments.len() {
                self.active += 1;
            } else if self.repeat {
                self.active = 0;
                self.lap += 1;
            } else {
                self.finished = true;
            }
            self.armed = false;
            self.swept = 0.0;
            self.last_gamma = None;
        }
        self.command()
    }

    fn segment_done(&mut self, pos: &Vector3<f64>) -> bool {
        let seg = &self.segments[self.active];
        match seg.end {
            SegmentEnd::HalfPlane { point, normal, arm } => {
                let s = (pos.x - point.x) * normal.x + (pos.y - point.y) * normal.y;
                if arm && !self.armed {
                    if s <= 0.0 {
                        self.armed = true;
                    } else {
                        return false;
                    }
                }
                s >= 0.0
            }
            SegmentEnd::Turns(turns) => {
                let Path::Orbit { center, lambda, .. } = seg.path else {
                    return false;
                };
                let gamma = crate::math::atan2(pos.y - center.y, pos.x - center.x);
                if let Some(last) = self.last_gamma {
                    self.swept += lambda * wrap_pi(gamma - last);
                }
                self.last_gamma = Some(gamma);
                self.swept >= turns * TAU
            }
            SegmentEnd::Never => false,
        }
    }

    /// Whether the active segment is a straight part of an imaging leg (a line with the
    /// camera on that is not a fillet or Dubins transition): where the survey scheme flies
    /// RATC.
    #[inline]
    pub fn imaging_line(&self) -> bool {
        self.imaging_lines
            .get(self.active)
            .copied()
            .unwrap_or(false)
    }

    /// The command for the active segment, without updating.
    pub fn command(&self) -> PathCommand {
        let seg = &self.segments[self.active];
        let (va_c, h_c) = self.cmds[self.active];
        PathCommand {
            path: seg.path,
            kind: seg.kind,
            index: self.active,
            va_c,
            h_c,
        }
    }

    /// True once a plan flown once has passed its end (never for a repeating plan or an
    /// orbit for ever).
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Whether the plan can end at all: flown once, and no orbit for ever.
    pub fn can_finish(&self) -> bool {
        !self.repeat && self.segments.iter().all(|s| s.end != SegmentEnd::Never)
    }

    /// Index of the active segment.
    pub fn active(&self) -> usize {
        self.active
    }

    /// Completed laps of a repeating plan.
    pub fn lap(&self) -> usize {
        self.lap
    }

    /// The segments, in flying order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Start again at the first segment.
    pub fn reset(&mut self) {
        self.active = 0;
        self.lap = 0;
        self.finished = false;
        self.armed = false;
        self.swept = 0.0;
        self.last_gamma = None;
    }

    /// Where an aircraft starts on the path, and its course there (on the first segment;
    /// down component `-h_c`).
    pub fn start(&self) -> Pose {
        let mut p = self.start;
        p.position.z = -self.h_c;
        p
    }

    /// A wings-level state at [`start`](Self::start): heading = course, body velocity
    /// `(va_c, 0, 0)`, no rates.
    pub fn initial_state(&self) -> State {
        let s = self.start();
        state_from_euler(
            s.position,
            Vector3::new(self.va_c, 0.0, 0.0),
            0.0,
            0.0,
            s.course,
            Vector3::zeros(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync + Clone>() {}

    #[test]
    fn manager_is_send_sync_clone() {
        assert_send_sync::<PathManager>();
    }

    #[test]
    fn fillets_are_tangent_to_both_legs() {
        use crate::guidance::{lateral_error, line_errors};
        let r = 80.0;
        for deg in [
            -170.0f64, -120.0, -90.0, -30.0, -1.0, 1.0, 45.0, 90.0, 135.0, 170.0,
        ] {
            let t = deg.to_radians();
            let pts = vec![
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(3000.0, 0.0, 0.0),
                Vector3::new(3000.0 + 3000.0 * t.cos(), 3000.0 * t.sin(), 0.0),
            ];
            let (segs, _) =
                waypoint_segments(&pts, WaypointMode::Fillets { radius_m: r }, false).unwrap();
            let kinds: Vec<_> = segs.iter().map(|s| s.kind).collect();
            assert_eq!(
                kinds,
                [SegmentKind::Line, SegmentKind::Fillet, SegmentKind::Line]
            );
            let Path::Orbit { center, lambda, .. } = segs[1].path else {
                panic!()
            };
            assert_eq!(lambda, t.signum(), "right turns are clockwise");
            for line in [segs[0].path, segs[2].path] {
                let Path::Line { origin, dir } = line else {
                    panic!()
                };
                // centre on the turning side, one radius from the line
                let (_, e) = line_errors(&origin, &dir, &center);
                assert!((e - lambda * r).abs() < 1e-6, "{deg}: {e}");
            }
            let SegmentEnd::HalfPlane { point: entry, .. } = segs[0].end else {
                panic!()
            };
            let SegmentEnd::HalfPlane { point: exit, .. } = segs[1].end else {
                panic!()
            };
            assert!(lateral_error(&segs[1].path, &entry).abs() < 1e-6);
            assert!(lateral_error(&segs[1].path, &exit).abs() < 1e-6);
            assert!(lateral_error(&segs[0].path, &entry).abs() < 1e-6);
            assert!(lateral_error(&segs[2].path, &exit).abs() < 1e-6);
        }
    }
}
