//! Small controller building blocks: saturation, an integrator with anti-windup, a rate
//! limiter and a washout filter. Each updates with an explicit `dt`.

/// Clamp `v` to `[-limit, limit]`.
#[inline]
pub fn sat(v: f64, limit: f64) -> f64 {
    v.clamp(-limit, limit)
}

/// A trapezoidal integrator whose state is clamped to `[-limit, limit]` and which stops
/// integrating in the direction that would deepen an output saturation (conditional
/// integration, the book's anti-windup).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Integrator {
    /// Integrated value.
    pub value: f64,
    prev: f64,
}

impl Integrator {
    /// Integrate `error` over `dt`, unless `saturated_sign` (the sign of a saturated output,
    /// 0 when not saturated) matches the sign of `error * gain_sign`.
    #[inline]
    pub fn update(
        &mut self,
        error: f64,
        dt: f64,
        limit: f64,
        saturated_sign: f64,
        gain_sign: f64,
    ) -> f64 {
        let grows = (error * gain_sign).signum();
        if saturated_sign == 0.0 || grows != saturated_sign {
            self.value += 0.5 * dt * (error + self.prev);
            self.value = sat(self.value, limit);
        }
        self.prev = error;
        self.value
    }

    /// Reset to zero.
    pub fn reset(&mut self) {
        *self = Integrator::default();
    }
}

/// Sign of a saturation: +1 at the upper limit, -1 at the lower, 0 inside.
#[inline]
pub fn sat_sign(raw: f64, limit: f64) -> f64 {
    if raw > limit {
        1.0
    } else if raw < -limit {
        -1.0
    } else {
        0.0
    }
}

/// First-order washout (high-pass) `s / (s + p)`, discretised with Tustin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Washout {
    prev_in: f64,
    prev_out: f64,
}

impl Washout {
    /// Filter one sample.
    #[inline]
    pub fn update(&mut self, x: f64, pole: f64, dt: f64) -> f64 {
        let a = 2.0 / dt;
        let y = (a * (x - self.prev_in) + (a - pole) * self.prev_out) / (a + pole);
        self.prev_in = x;
        self.prev_out = y;
        y
    }

    /// Reset to zero.
    pub fn reset(&mut self) {
        *self = Washout::default();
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
