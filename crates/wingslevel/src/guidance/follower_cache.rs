//! What the path follower keeps between the steps of one aircraft ([`FollowerCache`]):
//! the frame of the active line (its course and the sine and cosine of it, formed once per
//! segment) and the horizontal distance to the active orbit's centre found by the last
//! lateral error. Each method is bit-identical to the uncached function it names.

use super::line::{LineFrame, line_course};
use super::orbit::{centre_distance, orbit_course};
use super::{Follower, Path, PathCommand};
use crate::lane::{Lane, lanes_of};
use nalgebra::Vector3;

/// What the follower's course command of one aircraft (or of a group's lanes) needs
/// besides the course flown: on a line (`line` = 1) its course and the cross-track
/// error, on an orbit (`line` = 0) the position from the centre, the distance to it and
/// the orbit; the follower's gains.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct CourseInputs<L = f64> {
    pub line: L,
    pub chi_q: L,
    pub e_py: L,
    pub chi_inf: L,
    pub k_path: L,
    pub dn: L,
    pub de: L,
    pub d: L,
    pub radius: L,
    pub lambda: L,
    pub k_orbit: L,
}
lanes_of!(CourseInputs {
    line,
    chi_q,
    e_py,
    chi_inf,
    k_path,
    dn,
    de,
    d,
    radius,
    lambda,
    k_orbit,
});

/// The follower's course command (rad) from `c` flying course `chi`: the line law in the
/// line lanes, the orbit law in the others (each computed only if a lane needs it).
#[inline(always)]
pub(crate) fn course_command<L: Lane>(c: &CourseInputs<L>, chi: L) -> L {
    let line = c.line.gt(L::splat(0.0));
    // (No closures: they would be compiled for the baseline level, out of the callers'.)
    if !L::any(!line) {
        line_course(c.chi_q, c.e_py, chi, c.chi_inf, c.k_path)
    } else if !L::any(line) {
        orbit_course(c.dn, c.de, c.d, c.radius, c.lambda, chi, c.k_orbit)
    } else {
        L::select(
            line,
            line_course(c.chi_q, c.e_py, chi, c.chi_inf, c.k_path),
            orbit_course(c.dn, c.de, c.d, c.radius, c.lambda, chi, c.k_orbit),
        )
    }
}

/// The follower's quantities kept between steps (cleared by [`FollowerCache::clear`]
/// whenever the plan, the state or the position source changes).
#[derive(Debug, Clone, Copy, Default)]
pub struct FollowerCache {
    /// The frame of the line segment of this index (segments never change).
    line: Option<(usize, LineFrame)>,
    /// Horizontal distance from the current position to the centre of the orbit segment
    /// of this index (set by [`FollowerCache::lateral_error`]).
    orbit_distance: Option<(usize, f64)>,
}

impl FollowerCache {
    /// Forget everything (the next step forms its quantities afresh).
    #[inline]
    pub fn clear(&mut self) {
        *self = FollowerCache::default();
    }

    /// The frame of the line segment `index` (direction `dir`), formed on its first step.
    #[inline]
    fn line_frame(&mut self, index: usize, dir: &Vector3<f64>) -> LineFrame {
        match self.line {
            Some((i, f)) if i == index => f,
            _ => {
                let f = LineFrame::new(dir);
                self.line = Some((index, f));
                f
            }
        }
    }

    /// [`Follower::course_command`]`(cmd, pos, chi)`, with the line frame formed once per
    /// segment and the orbit distance of `pos` taken from the last lateral error when that
    /// The follower's course command for `cmd` at `pos` flying course `chi` (rad):
    /// [`Follower::course_command`], bit for bit, with the line frame and orbit distance
    /// from the cache.
    #[inline]
    pub fn course_command(
        &mut self,
        follower: &Follower,
        cmd: &PathCommand,
        pos: &Vector3<f64>,
        chi: f64,
    ) -> f64 {
        course_command(&self.course_inputs(follower, cmd, pos), chi)
    }

    /// What the follower's course command for `cmd` at `pos` needs besides the course (the
    /// line frame and orbit distance from the cache), for [`course_command`].
    #[inline]
    pub(crate) fn course_inputs(
        &mut self,
        follower: &Follower,
        cmd: &PathCommand,
        pos: &Vector3<f64>,
    ) -> CourseInputs {
        let mut c = CourseInputs {
            line: 0.0,
            chi_q: 0.0,
            e_py: 0.0,
            chi_inf: follower.chi_inf,
            k_path: follower.k_path,
            dn: 0.0,
            de: 0.0,
            d: 0.0,
            radius: 1.0,
            lambda: 0.0,
            k_orbit: follower.k_orbit,
        };
        match cmd.path {
            Path::Line { origin, dir } => {
                let frame = self.line_frame(cmd.index, &dir);
                c.line = 1.0;
                c.chi_q = frame.course();
                c.e_py = frame.errors(&origin, pos).1;
            }
            Path::Orbit {
                center,
                radius,
                lambda,
            } => {
                c.d = match self.orbit_distance {
                    Some((i, d)) if i == cmd.index => d,
                    _ => centre_distance(&center, pos),
                };
                c.dn = pos.x - center.x;
                c.de = pos.y - center.y;
                c.radius = radius;
                c.lambda = lambda;
            }
        }
        c
    }

    /// [`super::lateral_error`]`(&cmd.path, pos)`. With `keep_orbit_distance` the orbit
    /// distance is kept for the next course command of the segment, which must then be
    /// formed at this same `pos` (a cache used with and without keeping it must be
    /// cleared in between).
    #[inline]
    pub fn lateral_error(
        &mut self,
        cmd: &PathCommand,
        pos: &Vector3<f64>,
        keep_orbit_distance: bool,
    ) -> f64 {
        match cmd.path {
            Path::Line { origin, dir } => self.line_frame(cmd.index, &dir).errors(&origin, pos).1,
            Path::Orbit {
                center,
                radius,
                lambda,
            } => {
                let d = centre_distance(&center, pos);
                if keep_orbit_distance {
                    self.orbit_distance = Some((cmd.index, d));
                }
                lambda * (radius - d)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::{SegmentKind, lateral_error};

    /// Cached course commands and lateral errors equal the uncached functions bit for bit,
    /// along a track that moves between two lines and an orbit, with the orbit distance
    /// kept by the error (read by the command at the same position) and without.
    #[test]
    fn cached_equals_uncached() {
        let f = Follower::default();
        let line = |index, chi: f64| PathCommand {
            path: Path::Line {
                origin: Vector3::new(10.0, -20.0, -100.0),
                dir: Vector3::new(chi.cos(), chi.sin(), 0.0),
            },
            kind: SegmentKind::Line,
            index,
            va_c: 25.0,
            h_c: 100.0,
        };
        let orbit = PathCommand {
            path: Path::Orbit {
                center: Vector3::new(-50.0, 30.0, -100.0),
                radius: 120.0,
                lambda: -1.0,
            },
            kind: SegmentKind::Orbit,
            index: 2,
            va_c: 25.0,
            h_c: 100.0,
        };
        let mut cache = FollowerCache::default();
        let mut n = 0;
        for k in 0..3000 {
            let cmd = match (k / 500) % 3 {
                0 => line(0, 0.7),
                1 => line(1, -2.9),
                _ => orbit,
            };
            let t = k as f64 * 0.013;
            let pos = Vector3::new(300.0 * t.sin(), 200.0 * (1.3 * t).cos(), -100.0);
            let chi = 3.0 * (0.7 * t).sin();
            // First half: the distance kept (the next command is at this position, as
            // without sensors); second half, after a clear: never kept (as with sensors).
            if k == 1500 {
                cache.clear();
            }
            let e = cache.lateral_error(&cmd, &pos, k < 1500);
            assert_eq!(e.to_bits(), lateral_error(&cmd.path, &pos).to_bits());
            let c = cache.course_command(&f, &cmd, &pos, chi);
            assert_eq!(c.to_bits(), f.course_command(&cmd, &pos, chi).to_bits());
            n += 1;
        }
        assert_eq!(n, 3000);
        cache.clear();
        assert!(cache.line.is_none() && cache.orbit_distance.is_none());
    }
}
