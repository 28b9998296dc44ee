//! Guidance: path following (Beard & McLain ch. 10) and path management (ch. 11).
//!
//! Data flow of one step: [`PathManager::update`] picks the active segment of a [`Plan`]
//! from the aircraft position and returns a [`PathCommand`]; [`Follower::course_command`]
//! turns it into a course command `chi_c`. One manager serves every lateral autopilot,
//! so AOTC and RATC fly the identical command sequence (the paper's "RATC switch").
//!
//! Conventions (see `docs/physics.md`):
//! - positions are NED in m; courses are measured from north towards east, in rad;
//! - guidance is horizontal: the down component of positions is ignored by the lateral
//!   geometry, and the altitude command `h_c` (positive up, `-p_d`) is constant per plan;
//! - every lateral error is **positive when the aircraft is to the right of the direction
//!   of travel**: `e_py` for lines, `lambda (r_d - d)` (= minus the paper's `e_orbit`) for
//!   orbits and fillets, so the error does not flip sign at a line/arc switch;
//! - `lambda = +1` is a clockwise orbit seen from above (right turns), `-1` anticlockwise.

pub mod dubins;
pub mod follower_cache;
pub mod legs;
pub mod line;
pub mod manager;
pub mod orbit;
pub mod plans;

pub use dubins::{DubinsKind, DubinsPath, dubins_candidates, dubins_path};
pub use follower_cache::FollowerCache;
pub use legs::{Leg, LegGeometry, LegPlan, LegPlanOptions, SegmentCommand, legs_plan};
pub use line::{line_course_command, line_errors};
pub use manager::{PathManager, Segment, SegmentEnd};
pub use orbit::{orbit_course_command, orbit_error};
pub use plans::{Circle, Direction, FigureEight, Plan, Rectangle, Route, WaypointMode};

use crate::error::{Error, Result, check_positive};
use nalgebra::Vector3;

/// What a segment is, for reporting and per-segment statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SegmentKind {
    /// A straight line.
    Line,
    /// An orbit arc used as a corner: a fillet between two lines or a Dubins arc.
    Fillet,
    /// A full orbit (a circle flown for some turns or forever).
    Orbit,
}

/// A geometric path the follower can track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Path {
    /// A straight line through `origin` along the horizontal unit vector `dir`.
    Line {
        /// A point on the line, NED (m); the segment's start.
        origin: Vector3<f64>,
        /// Unit direction of travel, horizontal (`dir.z == 0`).
        dir: Vector3<f64>,
    },
    /// A circle, flown clockwise (`lambda = +1`) or anticlockwise (`-1`) seen from above.
    Orbit {
        /// Centre, NED (m).
        center: Vector3<f64>,
        /// Radius (m), > 0.
        radius: f64,
        /// `+1` clockwise, `-1` anticlockwise.
        lambda: f64,
    },
}

/// What the manager asks of the follower and the longitudinal autopilot for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathCommand {
    /// The path to follow.
    pub path: Path,
    /// What the active segment is.
    pub kind: SegmentKind,
    /// Index of the active segment in [`PathManager::segments`].
    pub index: usize,
    /// Airspeed command (m/s).
    pub va_c: f64,
    /// Altitude command (m, positive up, `-p_d`).
    pub h_c: f64,
}

/// A horizontal position and course: a Dubins configuration or a start pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position, NED (m).
    pub position: Vector3<f64>,
    /// Course over ground (rad, from north towards east).
    pub course: f64,
}

impl Pose {
    /// A pose from north, east, down (m) and course (rad).
    pub fn new(north: f64, east: f64, down: f64, course: f64) -> Self {
        Pose {
            position: Vector3::new(north, east, down),
            course,
        }
    }
}

/// Horizontal unit vector of course `chi`.
#[inline]
pub fn course_dir(chi: f64) -> Vector3<f64> {
    Vector3::new(chi.cos(), chi.sin(), 0.0)
}

/// Course (rad, in (-pi, pi]) of the horizontal part of `v`.
#[inline]
pub fn course_of(v: &Vector3<f64>) -> f64 {
    crate::state::course_of(v.x, v.y)
}

/// Right-positive lateral error of `pos` from `path` (m): `e_py` for a line,
/// `lambda (r_d - d)` for an orbit.
pub fn lateral_error(path: &Path, pos: &Vector3<f64>) -> f64 {
    match *path {
        Path::Line { origin, dir } => line_errors(&origin, &dir, pos).1,
        Path::Orbit {
            center,
            radius,
            lambda,
        } => orbit_error(&center, radius, lambda, pos),
    }
}

/// Path-following gains (Beard ch. 10) and the course command of a [`PathCommand`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Follower {
    /// Approach angle far from a line (rad), in (0, pi/2].
    pub chi_inf: f64,
    /// Line gain (1/m), > 0: how sharply the approach turns onto the line.
    pub k_path: f64,
    /// Orbit gain (dimensionless), > 0.
    pub k_orbit: f64,
}

impl Default for Follower {
    /// `chi_inf` = 60 deg, `k_path` = 0.02 1/m, `k_orbit` = 2.0: gentle enough for the
    /// 25 m/s Aerosonde with a course loop of about 1 s time constant.
    fn default() -> Self {
        Follower {
            chi_inf: 60f64.to_radians(),
            k_path: 0.02,
            k_orbit: 2.0,
        }
    }
}

impl Follower {
    /// Validated gains.
    pub fn new(chi_inf: f64, k_path: f64, k_orbit: f64) -> Result<Self> {
        let f = Follower {
            chi_inf,
            k_path,
            k_orbit,
        };
        f.validate()?;
        Ok(f)
    }

    /// Refuse non-finite or out-of-range gains.
    pub fn validate(&self) -> Result<()> {
        if !(self.chi_inf.is_finite()
            && self.chi_inf > 0.0
            && self.chi_inf <= std::f64::consts::FRAC_PI_2)
        {
            return Err(Error::argument(
                "chi_inf",
                self.chi_inf,
                "an angle in (0, pi/2] rad",
            ));
        }
        check_positive("k_path", self.k_path)?;
        check_positive("k_orbit", self.k_orbit)?;
        Ok(())
    }

    /// Course command `chi_c` (rad) for `cmd` at position `pos` with current course `chi`.
    ///
    /// The result is *not* wrapped to (-pi, pi]: like Beard's algorithms it is kept near
    /// `chi` (the path course is unwrapped towards `chi` first), so `chi_c - chi` is the
    /// turn to make. Compare with [`crate::state::wrap_pi`] if in doubt.
    #[inline]
    pub fn course_command(&self, cmd: &PathCommand, pos: &Vector3<f64>, chi: f64) -> f64 {
        match cmd.path {
            Path::Line { origin, dir } => {
                line_course_command(&origin, &dir, pos, chi, self.chi_inf, self.k_path)
            }
            Path::Orbit {
                center,
                radius,
                lambda,
            } => orbit_course_command(&center, radius, lambda, pos, chi, self.k_orbit),
        }
    }
}
