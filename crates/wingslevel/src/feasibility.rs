//! Whether an airframe and its autopilot can fly a plan's turns.
//!
//! A coordinated turn at airspeed `va` and bank `phi` has radius `va^2 / (g tan phi)`
//! (Beard & McLain eq. 9.14, no wind); the autopilot banks at most `phi_max`, so an orbit
//! or fillet tighter than `va^2 / (g tan phi_max)` cannot be tracked: the aircraft circles
//! outside it and a plan ending on turns swept "finishes" far from its path. Such plans
//! are refused before flying, with the minimum radius in the message.

use crate::error::{Error, Result};
use crate::guidance::{Path, PathManager, SegmentKind};

/// Minimum radius (m) of a coordinated level turn at airspeed `va` (m/s) and bank limit
/// `phi_max` (rad, in (0, pi/2)) under gravity `g` (m/s^2).
pub fn min_turn_radius(va: f64, phi_max: f64, g: f64) -> f64 {
    va * va / (g * phi_max.tan())
}

/// [`min_turn_radius`] with its arguments checked: an error naming `airspeed_mps` unless
/// `va` is finite and > 0, `max_bank_rad` unless `phi_max` is in (0, pi/2), `g_mps2`
/// unless `g` is finite and > 0.
pub fn min_turn_radius_checked(va: f64, phi_max: f64, g: f64) -> Result<f64> {
    if !(va.is_finite() && va > 0.0) {
        return Err(Error::argument("airspeed_mps", va, "an airspeed > 0 m/s"));
    }
    if !(phi_max > 0.0 && phi_max < std::f64::consts::FRAC_PI_2) {
        return Err(Error::argument(
            "max_bank_rad",
            phi_max,
            "a bank limit in (0, pi/2) rad",
        ));
    }
    if !(g.is_finite() && g > 0.0) {
        return Err(Error::argument("g_mps2", g, "a gravity > 0 m/s^2"));
    }
    Ok(min_turn_radius(va, phi_max, g))
}

/// `Ok` if every orbit and fillet of `manager` is at least [`min_turn_radius`] wide, else
/// an error naming the plan keyword (`radius_m` for orbits, `fillet_radius_m` for
/// fillets), the radius asked and the minimum.
pub fn check_turns(manager: &PathManager, va: f64, phi_max: f64, g: f64) -> Result<()> {
    let r_min = min_turn_radius(va, phi_max, g);
    for (i, s) in manager.segments().iter().enumerate() {
        if let Path::Orbit { radius, .. } = s.path
            && radius < r_min
        {
            let name = match s.kind {
                SegmentKind::Fillet => "fillet_radius_m",
                _ => "radius_m",
            };
            return Err(Error::argument(
                name,
                radius,
                &format!(
                    "a turn radius >= {r_min:.1} m (segment {i}): the tightest coordinated \
                     turn at the plan's airspeed {va} m/s within the autopilot's bank limit \
                     {:.1} deg is va^2 / (g tan phi_max) = {r_min:.1} m",
                    phi_max.to_degrees()
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::plans::{Circle, Direction};
    use nalgebra::Vector2;

    /// The checked radius is the formula's, and each argument out of range is named.
    #[test]
    fn checked_radius_names_its_arguments() {
        let r = min_turn_radius_checked(25.0, std::f64::consts::FRAC_PI_4, 9.81).unwrap();
        assert_eq!(r, min_turn_radius(25.0, std::f64::consts::FRAC_PI_4, 9.81));
        for (va, phi, g, name) in [
            (0.0, 0.5, 9.81, "airspeed_mps"),
            (f64::NAN, 0.5, 9.81, "airspeed_mps"),
            (25.0, std::f64::consts::FRAC_PI_2, 9.81, "max_bank_rad"),
            (25.0, 0.0, 9.81, "max_bank_rad"),
            (25.0, 0.5, -1.0, "g_mps2"),
        ] {
            let e = min_turn_radius_checked(va, phi, g).unwrap_err().to_string();
            assert!(e.contains(&format!("`{name}`")), "{e}");
        }
    }

    #[test]
    fn minimum_radius_of_a_45_degree_turn() {
        // tan 45 deg = 1: r = va^2 / g.
        let r = min_turn_radius(25.0, std::f64::consts::FRAC_PI_4, 9.81);
        assert!((r - 625.0 / 9.81).abs() < 1e-9);
    }

    #[test]
    fn tight_circles_are_refused_with_the_minimum() {
        let plan = |radius_m| {
            let p = Circle {
                center: Vector2::zeros(),
                radius_m,
                direction: Direction::Clockwise,
                turns: Some(1.0),
                altitude_m: 150.0,
                airspeed_mps: 25.0,
            }
            .plan()
            .unwrap();
            PathManager::new(&p).unwrap()
        };
        let phi = std::f64::consts::FRAC_PI_4;
        let e = check_turns(&plan(5.0), 25.0, phi, 9.81).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("radius_m") && msg.contains("63.7"), "{msg}");
        assert!(check_turns(&plan(64.0), 25.0, phi, 9.81).is_ok());
    }
}
