//! Small controller building blocks: saturation, an integrator with anti-windup and a
//! washout filter, each updating with an explicit `dt`. Written over a [`Lane`] type, so
//! one aircraft (`f64`) and a group's lanes ([`crate::lane::F4`]) run the same
//! operations; the updates of the lane forms take a mask of the lanes they act on, the
//! others keep their state (a branch that one aircraft takes or not).

use crate::lane::{Lane, lanes_of};

/// Clamp `v` to `[lo, hi]`, lane by lane as [`f64::clamp`] (a NaN stays NaN; unlike
/// `f64::clamp` it does not check `lo <= hi`).
#[inline(always)]
pub fn clamp<L: Lane>(v: L, lo: L, hi: L) -> L {
    L::select(v.lt(lo), lo, L::select(v.gt(hi), hi, v))
}

/// Clamp `v` to `[-limit, limit]`.
#[inline(always)]
pub fn sat<L: Lane>(v: L, limit: L) -> L {
    clamp(v, -limit, limit)
}

/// Sign of a saturation: +1 at the upper limit, -1 at the lower, 0 inside.
#[inline(always)]
pub fn sat_sign<L: Lane>(raw: L, limit: L) -> L {
    let (one, zero) = (L::splat(1.0), L::splat(0.0));
    L::select(raw.gt(limit), one, L::select(raw.lt(-limit), -one, zero))
}

/// A trapezoidal integrator whose state is clamped to `[-limit, limit]` and which stops
/// integrating in the direction that would deepen an output saturation (conditional
/// integration, the book's anti-windup).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Integrator<L = f64> {
    /// Integrated value.
    pub value: L,
    /// The error of the previous update.
    pub prev: L,
}
lanes_of!(Integrator { value, prev });

impl<L: Lane> Integrator<L> {
    /// Integrate `error` over `dt`, unless `saturated_sign` (the sign of a saturated output,
    /// 0 when not saturated) matches the sign of `error * gain_sign`.
    #[inline(always)]
    pub fn update(&mut self, error: L, dt: L, limit: L, saturated_sign: L, gain_sign: L) -> L {
        let (integrate, next) = self.next(error, dt, limit, saturated_sign, gain_sign);
        self.value = L::select(integrate, next, self.value);
        self.prev = error;
        self.value
    }

    /// [`Integrator::update`] in the lanes where `on` holds; the other lanes keep their
    /// state (and return it).
    #[inline(always)]
    pub fn update_where(
        &mut self,
        on: L::Mask,
        error: L,
        dt: L,
        limit: L,
        saturated_sign: L,
        gain_sign: L,
    ) -> L {
        let (integrate, next) = self.next(error, dt, limit, saturated_sign, gain_sign);
        self.value = L::select(on & integrate, next, self.value);
        self.prev = L::select(on, error, self.prev);
        self.value
    }

    /// Whether the update integrates, and the value if it does.
    #[inline(always)]
    fn next(&self, error: L, dt: L, limit: L, saturated_sign: L, gain_sign: L) -> (L::Mask, L) {
        let grows = (error * gain_sign).signum();
        let integrate = saturated_sign.eq(L::splat(0.0)) | !grows.eq(saturated_sign);
        let next = sat(self.value + dt * 0.5 * (error + self.prev), limit);
        (integrate, next)
    }

    /// Reset to zero.
    pub fn reset(&mut self) {
        *self = Integrator {
            value: L::splat(0.0),
            prev: L::splat(0.0),
        };
    }
}

/// First-order washout (high-pass) `s / (s + p)`, discretised with Tustin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Washout<L = f64> {
    prev_in: L,
    prev_out: L,
}
lanes_of!(Washout { prev_in, prev_out });

impl<L: Lane> Washout<L> {
    /// Filter one sample in the lanes where `on` holds (the others keep their state; every
    /// lane returns the filtered value).
    #[inline(always)]
    pub fn update_where(&mut self, on: L::Mask, x: L, pole: L, dt: L) -> L {
        let a = L::splat(2.0) / dt;
        let y = (a * (x - self.prev_in) + (a - pole) * self.prev_out) / (a + pole);
        self.prev_in = L::select(on, x, self.prev_in);
        self.prev_out = L::select(on, y, self.prev_out);
        y
    }

    /// Reset to zero.
    pub fn reset(&mut self) {
        *self = Washout {
            prev_in: L::splat(0.0),
            prev_out: L::splat(0.0),
        };
    }
}

impl Washout {
    /// Filter one sample.
    #[inline]
    pub fn update(&mut self, x: f64, pole: f64, dt: f64) -> f64 {
        self.update_where(true, x, pole, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrator_integrates_and_holds_when_saturated() {
        let mut i = Integrator::default();
        for _ in 0..100 {
            i.update(1.0, 0.01, 10.0, 0.0, 1.0);
        }
        assert!((i.value - 0.995).abs() < 1e-12); // trapezoid from a zero start
        let v = i.value;
        i.update(1.0, 0.01, 10.0, 1.0, 1.0);
        assert_eq!(i.value, v, "no growth into the saturation");
        // the trapezoid averages the previous error (+1) with the new one (-1): the first
        // unwinding step adds 0, the next one decreases the state
        i.update(-1.0, 0.01, 10.0, 1.0, 1.0);
        assert_eq!(i.value, v, "trapezoid of +1 and -1");
        i.update(-1.0, 0.01, 10.0, 1.0, 1.0);
        assert!(i.value < v, "unwinds out of it");
    }

    #[test]
    fn washout_blocks_dc() {
        let mut w = Washout::default();
        let mut y = 0.0;
        for _ in 0..5000 {
            y = w.update(1.0, 0.5, 0.01);
        }
        assert!(y.abs() < 1e-9);
    }
}
