//! One closed-loop step: guidance, (sensors), autopilot, (servos) and wind before the
//! dynamics ([`Simulator::begin_step`], giving a [`StepStart`]), errors, estimate and record
//! after it ([`Simulator::end_step`]), with what the next step reuses.

use super::group::{HeldLanes, step_group};
use super::record::{StepRecord, kind_code};
use super::simulator::Simulator;
use crate::autopilot::{ApOutput, Measured};
use crate::dynamics::aero::AirLanes;
use crate::dynamics::{AirData, air_lanes};
use crate::error::{Error, Result};
use crate::guidance::PathCommand;
use crate::guidance::follower_cache::{CourseInputs, course_command};
use crate::lane::isa::{Isa, on_level};
use crate::lane::{F4, LANES, Lane, V3, lanes_of, mat_vec};
use crate::math;
use crate::sensing::EstRecord;
use crate::sensors::Readings;
use crate::state::rotation_lanes;
use crate::state::{self, EulerArguments, Inputs, State};
use nalgebra::{Matrix3, Vector3};

/// What the end of a step knows about the new state, for the next step: the attitude and
/// course (functions of the state alone) and the air data in the wind of that step.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepCache {
    /// Rotation body to NED of the state.
    pub(super) r_bi: Matrix3<f64>,
    pub(super) kin: Kinematics,
    pub(super) air: AirData,
    pub(super) wind: Vector3<f64>,
}

/// Euler angles and course over ground of a state: exactly the arithmetic of
/// [`Measured::from_state`], with the rotation passed in.
#[derive(Debug, Clone, Copy)]
pub(super) struct Kinematics {
    pub(super) phi: f64,
    pub(super) theta: f64,
    pub(super) psi: f64,
    pub(super) chi: f64,
    pub(super) vg: f64,
}

impl Kinematics {
    #[inline]
    pub(super) fn of(x: &State, r_bi: &Matrix3<f64>) -> Self {
        let (phi, theta, psi) = state::euler(x);
        let v = r_bi * Vector3::new(x[state::U], x[state::V], x[state::W]);
        Kinematics {
            phi,
            theta,
            psi,
            chi: state::course_of(v.x, v.y),
            vg: (v.x * v.x + v.y * v.y).sqrt(),
        }
    }

    /// The measurements of [`Measured::from_state`]`(x, air)`.
    #[inline]
    pub(super) fn measured(&self, x: &State, air: &AirData) -> Measured {
        Measured {
            phi: self.phi,
            theta: self.theta,
            psi: self.psi,
            p: x[state::P],
            q: x[state::Q],
            r: x[state::R],
            va: air.va,
            beta: air.beta,
            chi: self.chi,
            vg: self.vg,
            h: -x[state::PD],
        }
    }
}

/// [`Kinematics`] of four states (rotation `r` row-major, as [`rotation_lanes`]), lane by lane:
/// the same kernels in the same order as [`Kinematics::of`], so each lane has the bits of
/// that state alone.
#[inline(always)]
pub(super) fn kinematics4(x: &[F4; 13], r: &[[F4; 3]; 3]) -> [Kinematics; LANES] {
    use state::{E0, E1, E2, E3};
    let (phi, theta, psi) = state::euler_from_quat_lanes([x[E0], x[E1], x[E2], x[E3]]);
    // `r_bi * uvw`, course and ground speed.
    let v = mat_vec(r, &[x[state::U], x[state::V], x[state::W]]);
    let chi = state::course_of(v[0], v[1]);
    let vg = (v[0] * v[0] + v[1] * v[1]).sqrt();
    let mut k = [Kinematics {
        phi: 0.0,
        theta: 0.0,
        psi: 0.0,
        chi: 0.0,
        vg: 0.0,
    }; LANES];
    for (l, k) in k.iter_mut().enumerate() {
        *k = Kinematics {
            phi: phi.0[l],
            theta: theta.0[l],
            psi: psi.0[l],
            chi: chi.0[l],
            vg: vg.0[l],
        };
    }
    k
}

/// What [`Simulator::end_step`] forms for the state at the step's end: its rotation body
/// to NED, kinematics and air data in the step's wind.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepEnd {
    pub(super) r_bi: Matrix3<f64>,
    pub(super) kin: Kinematics,
    pub(super) air: AirData,
}

impl StepEnd {
    /// As [`Simulator::end_step`] forms them for the state `x` in `wind`: the rotation,
    /// then [`Kinematics::of`] and [`air_data_r`], bit for bit, with their four arc
    /// tangents (roll, yaw, course, angle of attack) in the four lanes of one [`F4`] call
    /// and their two arc sines (pitch, sideslip) in one more, compiled for `isa` when the
    /// processor has it (AVX2 registers hold the four lanes), else for the SSE2 baseline.
    /// Every lane runs the `f64` kernel's operations in the same order, so each angle has
    /// the bits of the scalar call (callgrind: 439 instructions per step end on AVX2,
    /// against 793 for the six scalar calls).
    pub(super) fn of_on(isa: Isa, x: &State, wind: &Vector3<f64>) -> Self {
        on_level!(isa, |x: &State = x, wind: &Vector3<f64> = wind| -> StepEnd {
            StepEnd::of_packed(x, wind)
        })
    }

    /// [`StepEnd::of_on`] on the active level.
    #[inline]
    pub(super) fn of(x: &State, wind: &Vector3<f64>) -> Self {
        Self::of_on(crate::lane::isa::active(), x, wind)
    }

    /// [`StepEnd::of_on`] on the level it was compiled for.
    #[inline(always)]
    fn of_packed(x: &State, wind: &Vector3<f64>) -> Self {
        use state::{E0, E1, E2, E3};
        let r_bi = state::rotation_body_to_ned(x);
        let uvw = Vector3::new(x[state::U], x[state::V], x[state::W]);
        let v = r_bi * uvw;
        let v_air = uvw - r_bi.transpose() * wind;
        let v_air = [v_air.x, v_air.y, v_air.z];
        let va = AirLanes::airspeed(&v_air);
        let e = EulerArguments::of([x[E0], x[E1], x[E2], x[E3]]);
        // The arc tangents of roll, yaw, course (`course_of`) and angle of attack; the arc
        // sines of pitch and sideslip (lanes 2 and 3 repeat them).
        let y = F4([e.phi.0, e.psi.0, v.y, v_air[2]]);
        let xs = F4([e.phi.1, e.psi.1, v.x, v_air[0]]);
        let [phi, psi, chi, alpha] = math::atan2(y, xs).0;
        let sb = AirLanes::sideslip_sine(&v_air, va);
        let [theta, beta, ..] = math::asin(F4([e.sin_theta, sb, e.sin_theta, sb])).0;
        StepEnd {
            r_bi,
            kin: Kinematics {
                phi,
                theta,
                psi,
                chi,
                vg: (v.x * v.x + v.y * v.y).sqrt(),
            },
            air: AirLanes::from_angles(v_air, va, alpha, beta).into(),
        }
    }

    /// [`StepEnd::of`] for four states (lanes of `x`) in four winds (lanes of `wind`), lane
    /// by lane: every lane is bit-identical to [`StepEnd::of`] of that lane alone. Compiled
    /// for `isa` when the processor has it (AVX2 registers hold the four lanes), else for
    /// the SSE2 baseline, as [`air4_on`](crate::dynamics::air4_on); bit-identical across
    /// levels.
    pub(super) fn of4_on(isa: Isa, x: &[F4; 13], wind: &V3) -> [Self; LANES] {
        on_level!(isa, |x: &[F4; 13] = x, wind: &V3 = wind| -> [StepEnd; LANES] {
            StepEnd::of4(x, wind)
        })
    }

    /// [`StepEnd::of4_on`] on the level it was compiled for.
    #[inline(always)]
    fn of4(x: &[F4; 13], wind: &V3) -> [Self; LANES] {
        let r = rotation_lanes(x);
        let air = air_lanes(x, &r, wind);
        let kin = kinematics4(x, &r);
        std::array::from_fn(|l| StepEnd {
            r_bi: Matrix3::from_fn(|i, j| r[i][j].0[l]),
            kin: kin[l],
            air: air.lane(l),
        })
    }
}

/// [`Dynamics::air_data`] with the rotation body to NED of `x` already formed.
#[inline]
pub(super) fn air_data_r(x: &State, r_bi: &Matrix3<f64>, wind_ned: &Vector3<f64>) -> AirData {
    let uvw = Vector3::new(x[state::U], x[state::V], x[state::W]);
    AirData::from_body_air_velocity(uvw - r_bi.transpose() * wind_ned)
}

#[inline]
pub(super) fn same_bits(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(p, q)| p.to_bits() == q.to_bits())
}

/// What the control law reads of the simulators of a step, lane by lane (each lane written
/// by [`Simulator::sense`]): the measurements, the follower's inputs, and the altitude and
/// airspeed commands.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ControlInputs<L = f64> {
    pub(crate) measured: Measured<L>,
    pub(crate) course: CourseInputs<L>,
    pub(crate) h_c: L,
    pub(crate) va_c: L,
}
lanes_of!(ControlInputs { h_c, va_c } nested {
    measured: Measured,
    course: CourseInputs,
});

/// What a closed-loop step has worked out before its dynamics step
/// ([`Simulator::begin_step`]): the rest is [`Simulator::end_step`].
#[derive(Debug, Clone, Copy)]
pub(super) struct StepStart {
    pub(super) cmd: PathCommand,
    /// Rotation body to NED of the state at the step's start.
    pub(super) r_bi: Matrix3<f64>,
    /// Wind held over the step, NED.
    pub(super) wind: Vector3<f64>,
    /// Air data of the state at the step's start in `wind`.
    pub(super) air: AirData,
    pub(super) out: ApOutput,
    pub(super) inputs: Inputs,
}
impl Simulator {
    /// One closed-loop step of `dt`. `override_inputs` replaces (all of) the autopilot's
    /// inputs when given (for agents acting on the surfaces).
    pub fn step_with(
        &mut self,
        override_inputs: Option<&dyn Fn(&Inputs) -> Inputs>,
    ) -> Result<StepRecord> {
        let mut held = HeldLanes::default();
        let [ended, ..] = step_group(
            &mut [&mut *self],
            &[0],
            &[override_inputs],
            false,
            &mut held,
        );
        ended?;
        Ok(*self.last.as_ref().expect("just recorded"))
    }

    /// The part of a step before the dynamics: wind ([`Simulator::start_rotation`],
    /// [`WindModel::sample`](crate::wind::WindModel::sample)), then guidance and autopilot
    /// ([`Simulator::begin_step_in`]), written into `slot` (a value of ~0.5 kB: returned by
    /// value it was copied twice per step).
    #[inline]
    pub(super) fn begin_step<'s>(
        &mut self,
        slot: &'s mut Option<StepStart>,
        override_inputs: Option<&dyn Fn(&Inputs) -> Inputs>,
    ) -> &'s StepStart {
        let r_bi = self.start_rotation();
        let wind = if self.wind.gusts.is_some() {
            let va = self.steady_airspeed(&r_bi);
            self.wind.sample(&r_bi, va, self.dynamics.dt())
        } else {
            self.wind.steady_ned
        };
        self.begin_step_in(slot, r_bi, wind, None, override_inputs)
    }

    /// The rotation body to NED of the state at the step's start: worked out at the end of
    /// the previous step for the same state when it was (the cache).
    #[inline]
    pub(super) fn start_rotation(&self) -> Matrix3<f64> {
        match &self.cache {
            Some(c) => c.r_bi,
            None => state::rotation_body_to_ned(&self.x),
        }
    }

    /// The airspeed in the steady wind alone (`r_bi`: [`Simulator::start_rotation`]), what
    /// the gust filters need.
    #[inline]
    pub(super) fn steady_airspeed(&self, r_bi: &Matrix3<f64>) -> f64 {
        let uvw = Vector3::new(self.x[state::U], self.x[state::V], self.x[state::W]);
        (uvw - r_bi.transpose() * self.wind.steady_ned).norm()
    }

    /// [`Simulator::begin_step`] once the rotation `r_bi` ([`Simulator::start_rotation`])
    /// and the step's `wind` (NED, the gusts already advanced) are known, and perhaps the
    /// air data of the state in that wind (`air`, as [`air_data_r`] forms them): guidance,
    /// (sensors), autopilot, override, (servos); written into `slot`, as
    /// [`Simulator::begin_step`].
    #[inline]
    pub(super) fn begin_step_in<'s>(
        &mut self,
        slot: &'s mut Option<StepStart>,
        r_bi: Matrix3<f64>,
        wind: Vector3<f64>,
        air: Option<AirData>,
        override_inputs: Option<&dyn Fn(&Inputs) -> Inputs>,
    ) -> &'s StepStart {
        let mut inputs = ControlInputs::<f64>::default();
        let (cmd, air) = self.sense(&mut inputs, 0, &r_bi, &wind, air);
        let chi_c = course_command(&inputs.course, inputs.measured.chi);
        let (h_c, va_c) = (inputs.h_c, inputs.va_c);
        let out = self
            .autopilot
            .update(chi_c, h_c, va_c, &inputs.measured, self.dynamics.dt());
        self.finish_start(slot, cmd, air, r_bi, wind, out, override_inputs)
    }

    /// The part of a step's start before the control law: the path command and the air
    /// data in the step's `wind` (`air` if given, else as [`air_data_r`] forms them),
    /// returned; the measurements the law reads, the follower's inputs and the commands,
    /// written into lane `j` of `inputs`.
    #[inline(always)]
    pub(super) fn sense<L: Lane>(
        &mut self,
        inputs: &mut ControlInputs<L>,
        j: usize,
        r_bi: &Matrix3<f64>,
        wind: &Vector3<f64>,
        air: Option<AirData>,
    ) -> (PathCommand, AirData) {
        // With sensors, the guidance and the autopilot read the estimate.
        let pos = match &self.sensing {
            Some(s) => s.position(),
            None => Vector3::new(self.x[state::PN], self.x[state::PE], self.x[state::PD]),
        };
        let cmd = self.manager.update(&pos);
        // What depends on the state alone (attitude, course) was worked out at the end of
        // the previous step for the same state; so were the air data in that step's wind,
        // reused when this step's wind is bitwise the same (always, without gusts).
        let air_now = |x: &State| air.unwrap_or_else(|| air_data_r(x, r_bi, wind));
        let (kin, air) = match &self.cache {
            Some(c) if same_bits(&c.wind, wind) => (c.kin, c.air),
            Some(c) => (c.kin, air_now(&self.x)),
            None => (Kinematics::of(&self.x, r_bi), air_now(&self.x)),
        };
        let m = match &self.sensing {
            Some(s) => s.measured(),
            None => kin.measured(&self.x, &air),
        };
        inputs.measured.set_lane(j, &m);
        // The follower's inputs from its cache (line frame, orbit distance).
        let course = self.guide.course_inputs(&self.follower, &cmd, &pos);
        inputs.course.set_lane(j, &course);
        inputs.h_c.put(j, cmd.h_c);
        inputs.va_c.put(j, cmd.va_c);
        self.autopilot
            .set_segment(cmd.index, self.manager.imaging_line());
        (cmd, air)
    }

    /// The part of a step's start after the control law's output `out`: the override
    /// (`override_inputs`), the servos; written into `slot` with the path command `cmd` and
    /// the air data `air` that [`Simulator::sense`] gave.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn finish_start<'s>(
        &mut self,
        slot: &'s mut Option<StepStart>,
        cmd: PathCommand,
        air: AirData,
        r_bi: Matrix3<f64>,
        wind: Vector3<f64>,
        out: ApOutput,
        override_inputs: Option<&dyn Fn(&Inputs) -> Inputs>,
    ) -> &'s StepStart {
        let inputs = match override_inputs {
            Some(f) => f(&out.inputs),
            None => out.inputs,
        };
        // The surfaces as the servos place them (`StepStart::inputs` and the record are what
        // the RK4 flies).
        let inputs = match &mut self.actuators {
            Some(a) => a.apply(&inputs),
            None => inputs,
        };
        slot.insert(StepStart {
            cmd,
            r_bi,
            wind,
            air,
            out,
            inputs,
        })
    }

    /// The part of a step after the dynamics (`next`, the state at its end): errors,
    /// record (kept as [`Simulator::last`]), what the next step reuses.
    #[inline]
    pub(super) fn end_step(&mut self, b: &StepStart, next: State) -> Result<()> {
        let finite = next.iter().all(|v| v.is_finite());
        self.end_step_with(b, next, finite, |x| StepEnd::of(x, &b.wind))
    }

    /// [`Simulator::end_step`] with what it forms for the new state given by `ends`
    /// (called with it once the state is known to be finite) and whether every component of
    /// `next` is finite (`finite`: a group finds it in lanes).
    #[inline]
    pub(super) fn end_step_with(
        &mut self,
        b: &StepStart,
        next: State,
        finite: bool,
        ends: impl FnOnce(&State) -> StepEnd,
    ) -> Result<()> {
        let e = self.end_state(b, next, finite, ends)?;
        let est = match (&mut self.sensing, &self.cache) {
            (Some(s), Some(c)) => Some(s.after_step(
                &self.dynamics,
                &self.x,
                &c.r_bi,
                &e.air,
                &b.inputs,
                &b.wind,
                &b.cmd.path,
            )),
            _ => None,
        };
        self.record_step(b, &e, est);
        Ok(())
    }

    /// The first part of [`Simulator::end_step_with`] for a simulator with sensors, whose
    /// estimator a group may run in lanes: the new state and their readings.
    pub(super) fn end_step_begin(
        &mut self,
        b: &StepStart,
        next: State,
        finite: bool,
        ends: impl FnOnce(&State) -> StepEnd,
    ) -> Result<PendingEnd> {
        let ended = self.end_state(b, next, finite, ends)?;
        let readings = match (&mut self.sensing, &self.cache) {
            (Some(s), Some(c)) => Some(s.sample(
                &self.dynamics,
                &self.x,
                &c.r_bi,
                &ended.air,
                &b.inputs,
                &b.wind,
            )),
            _ => None,
        };
        Ok(PendingEnd { ended, readings })
    }

    /// The rest of [`Simulator::end_step_begin`]: the estimator on the readings (if they
    /// are still pending), and the record.
    pub(super) fn end_step_finish(&mut self, b: &StepStart, p: PendingEnd) {
        let est = self.sensing.as_mut().map(|s| {
            if let Some(y) = &p.readings {
                s.filter_step(y);
            }
            s.record(&b.cmd.path)
        });
        self.record_step(b, &p.ended, est);
    }

    /// The new state `next` of the step begun as `b`, what the next step reuses (from
    /// `ends`) and the lateral error; an error if it is not finite (`finite`: every component is).
    #[inline(always)]
    fn end_state(
        &mut self,
        b: &StepStart,
        next: State,
        finite: bool,
        ends: impl FnOnce(&State) -> StepEnd,
    ) -> Result<Ended> {
        self.t += self.dynamics.dt();
        if !finite {
            self.cache = None;
            self.guide.clear();
            return Err(Error::Diverged {
                time_s: self.t,
                reason: "non-finite state".into(),
            });
        }
        self.x = next;
        let StepEnd {
            r_bi: r1,
            kin: kin1,
            air: air1,
        } = ends(&self.x);
        self.cache = Some(StepCache {
            r_bi: r1,
            kin: kin1,
            air: air1,
            wind: b.wind,
        });
        let pos1 = Vector3::new(self.x[state::PN], self.x[state::PE], self.x[state::PD]);
        // The orbit distance is kept for the next step's command only when that command
        // reads this (true) position: with sensors it reads the estimated one.
        let lateral_error = self
            .guide
            .lateral_error(&b.cmd, &pos1, self.sensing.is_none());
        Ok(Ended {
            kin: kin1,
            air: air1,
            lateral_error,
        })
    }

    /// The record of the step begun as `b` and ended as `e` (kept as
    /// [`Simulator::last`]), with the estimate `est` when flown on sensors.
    #[inline(always)]
    fn record_step(&mut self, b: &StepStart, e: &Ended, est: Option<EstRecord>) {
        let StepStart {
            cmd,
            wind,
            out,
            inputs,
            ..
        } = *b;
        self.last = Some(StepRecord {
            t: self.t,
            state: self.x,
            inputs,
            euler: [e.kin.phi, e.kin.theta, e.kin.psi],
            va: e.air.va,
            alpha: e.air.alpha,
            beta: e.air.beta,
            chi: e.kin.chi,
            chi_c: out.chi_c,
            phi_c: out.phi_c,
            psi_c: out.psi_c,
            theta_c: out.theta_c,
            h_c: cmd.h_c,
            va_c: cmd.va_c,
            segment: cmd.index,
            kind: kind_code(cmd.kind),
            lateral_error: e.lateral_error,
            wind_ned: wind,
            est,
        });
    }
}

/// What the end of a step formed for the new state (its rotation is in the step cache).
#[derive(Clone, Copy)]
pub(super) struct Ended {
    kin: Kinematics,
    air: AirData,
    lateral_error: f64,
}

/// A step between [`Simulator::end_step_begin`] and [`Simulator::end_step_finish`].
#[derive(Clone, Copy)]
pub(super) struct PendingEnd {
    ended: Ended,
    /// The sensors' readings of the new state, while the estimator has not run on them.
    pub(super) readings: Option<Readings>,
}
