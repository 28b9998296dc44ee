//! Orbit following (Beard & McLain ch. 10) and the orbit lateral error (eq:pathorbit1).

use crate::lane::Lane;
use crate::math;
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

/// Right-positive lateral error (m) of `pos` from the orbit of `center`, `radius` and
/// direction `lambda` (+1 clockwise): `lambda (r_d - d)`, `d` the horizontal distance to
/// the centre. This is minus the paper's `e_orbit` (see `docs/physics.md`): outside a clockwise
/// orbit the aircraft is to the left of its track and the error is negative.
#[inline]
pub fn orbit_error(center: &Vector3<f64>, radius: f64, lambda: f64, pos: &Vector3<f64>) -> f64 {
    lambda * (radius - centre_distance(center, pos))
}

/// Horizontal distance from `center` to `pos`, `sqrt(dn^2 + de^2)`: without
/// [`f64::hypot`]'s guard against overflow, which only distances beyond 1e150 m would need
/// (a flight leaves the envelope long before).
#[inline]
pub(crate) fn centre_distance(center: &Vector3<f64>, pos: &Vector3<f64>) -> f64 {
    let (dn, de) = (pos.x - center.x, pos.y - center.y);
    (dn * dn + de * de).sqrt()
}

/// Course command of the orbit follower:
/// `chi_c = gamma + lambda (pi/2 + atan(k_orbit (d - rho) / rho))`, with
/// `gamma = atan2(p_e - c_e, p_n - c_n)` unwrapped to within pi of the current course `chi`
/// (the arc tangents are the crate's kernels, [`crate::math`]).
#[inline]
pub fn orbit_course_command(
    center: &Vector3<f64>,
    radius: f64,
    lambda: f64,
    pos: &Vector3<f64>,
    chi: f64,
    k_orbit: f64,
) -> f64 {
    let (dn, de) = (pos.x - center.x, pos.y - center.y);
    let d = centre_distance(center, pos);
    orbit_course(dn, de, d, radius, lambda, chi, k_orbit)
}

/// The orbit follower's law (eq. 10.13 of Beard & McLain): the course command at `(dn,
/// de)` from the centre, `d` from it (`sqrt(dn^2 + de^2)`), for an orbit of `radius` flown
/// in direction `lambda` (+1 clockwise), flying course `chi` (the radial angle unwrapped
/// to within pi of it); lane by lane for a group's lanes.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn orbit_course<L: Lane>(
    dn: L,
    de: L,
    d: L,
    radius: L,
    lambda: L,
    chi: L,
    k_orbit: L,
) -> L {
    let gamma = chi + crate::state::wrap_pi(math::atan2(de, dn) - chi);
    gamma + lambda * (math::atan(k_orbit * (d - radius) / radius) + FRAC_PI_2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::wrap_pi;
    use std::f64::consts::PI;

    #[test]
    fn orbit_error_signs() {
        let c = Vector3::new(100.0, 200.0, -150.0);
        let outside = Vector3::new(100.0 + 320.0, 200.0, -150.0);
        let inside = Vector3::new(100.0, 200.0 - 250.0, -150.0);
        // clockwise: outside is left of travel -> negative, inside -> positive
        assert!((orbit_error(&c, 300.0, 1.0, &outside) + 20.0).abs() < 1e-9);
        assert!((orbit_error(&c, 300.0, 1.0, &inside) - 50.0).abs() < 1e-9);
        // anticlockwise: the opposite
        assert!((orbit_error(&c, 300.0, -1.0, &outside) - 20.0).abs() < 1e-9);
        assert!((orbit_error(&c, 300.0, -1.0, &inside) + 50.0).abs() < 1e-9);
    }

    #[test]
    fn on_circle_command_is_the_tangent() {
        let c = Vector3::zeros();
        let r = 250.0;
        for k in 0..12 {
            let g = -PI + k as f64 * PI / 6.0 + 0.01;
            let p = Vector3::new(r * g.cos(), r * g.sin(), 0.0);
            for lambda in [1.0, -1.0] {
                let tangent = g + lambda * PI / 2.0;
                let chi = tangent + 0.2;
                let cmd = orbit_course_command(&c, r, lambda, &p, chi, 2.0);
                assert!(wrap_pi(cmd - tangent).abs() < 1e-12);
                assert!((cmd - chi).abs() < PI, "command near chi");
            }
        }
        // north of the centre a clockwise orbit heads east, an anticlockwise one west
        let p = Vector3::new(r, 0.0, 0.0);
        assert!((orbit_course_command(&c, r, 1.0, &p, 1.5, 2.0) - PI / 2.0).abs() < 1e-12);
        assert!((orbit_course_command(&c, r, -1.0, &p, -1.5, 2.0) + PI / 2.0).abs() < 1e-12);
    }

    #[test]
    fn outside_turns_inwards() {
        // outside a clockwise orbit, north of centre: command turns right of east (towards
        // the centre, i.e. south-east), bounded by pi
        let c = Vector3::zeros();
        let cmd = orbit_course_command(&c, 200.0, 1.0, &Vector3::new(400.0, 0.0, 0.0), 1.5, 2.0);
        assert!(cmd > PI / 2.0 && cmd < PI);
    }
}
