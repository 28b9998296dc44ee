//! The control part of a closed-loop group's step in lanes: the followers' course commands
//! and the autopilots' law ([`crate::autopilot::law`]) of up to [`LANES`] simulators in
//! the four lanes of [`F4`], compiled for the dispatched instruction set. What stays per
//! simulator: the path manager's switching and the sensing before ([`Simulator::sense`]),
//! the survey supervisor's rudder share in the middle ([`Autopilot::supervise`]), the
//! override and servos after ([`Simulator::finish_start`]).
//!
//! Each lane runs the operations of [`Simulator::begin_step_in`] (one aircraft, `f64`)
//! in the same order, so the commands are bit-identical to that simulator's step alone.

use super::simulator::Simulator;
use super::step::ControlInputs;
#[allow(unused_imports)] // doc links
use crate::autopilot::Autopilot;
use crate::autopilot::law::{self, Heading, LawOutput, LawSettings, LawState};
use crate::autopilot::{ApOutput, Measured};
use crate::guidance::follower_cache::{CourseInputs, course_command};
use crate::lane::isa::{self, Isa, on_level};
use crate::lane::{F4, LANES};

/// The follower's course command and [`law::head`] of four aircraft, compiled for `isa`
/// when the processor has it (AVX2 registers hold the four lanes), else for the SSE2
/// baseline; bit-identical across levels.
fn head_on(
    isa: Isa,
    law: &LawSettings<F4>,
    st: &mut LawState<F4>,
    m: &Measured<F4>,
    course: &CourseInputs<F4>,
    dt: F4,
) -> Heading<F4> {
    on_level!(isa, |law: &LawSettings<F4> = law,
                    st: &mut LawState<F4> = st,
                    m: &Measured<F4> = m,
                    course: &CourseInputs<F4> = course,
                    dt: F4 = dt| -> Heading<F4> {
        law::head(law, st, m, course_command(course, m.chi), dt)
    })
}

/// [`law::tail`] of four aircraft, compiled as [`head_on`].
#[allow(clippy::too_many_arguments)]
fn tail_on(
    isa: Isa,
    law: &LawSettings<F4>,
    st: &mut LawState<F4>,
    m: &Measured<F4>,
    heading: &Heading<F4>,
    kappa: F4,
    h_c: F4,
    va_c: F4,
    dt: F4,
) -> LawOutput<F4> {
    on_level!(isa, |law: &LawSettings<F4> = law,
                    st: &mut LawState<F4> = st,
                    m: &Measured<F4> = m,
                    heading: &Heading<F4> = heading,
                    kappa: F4 = kappa,
                    h_c: F4 = h_c,
                    va_c: F4 = va_c,
                    dt: F4 = dt| -> LawOutput<F4> {
        law::tail(law, st, m, heading, kappa, h_c, va_c, dt)
    })
}

/// The control laws of a group's simulators in lanes, held across the group's steps: the
/// settings and the states of the autopilots of the active simulators (gathering them at
/// every step cost more than the law itself, ~370 instructions per aircraft-step against
/// ~160 for the law). While held, the law states in the simulators' autopilots are stale:
/// [`HeldLanes::release`](super::held::HeldLanes::release) writes them back, and must be
/// called before anything reads or changes those autopilots (the group runs call it when
/// their active set changes and at their end). Holds nothing by default.
#[derive(Debug, Default)]
pub struct LawLanes {
    held: Option<HeldLaws>,
}

/// The settings and states of a group's control laws while they are held in lanes.
#[derive(Debug)]
struct HeldLaws {
    active: [usize; LANES],
    n: usize,
    law: LawSettings<F4>,
    st: LawState<F4>,
    dt: F4,
}

impl LawLanes {
    /// Whether laws are held.
    #[inline]
    pub(super) fn holds(&self) -> bool {
        self.held.is_some()
    }

    /// Write the held law states back into the simulators' autopilots (`sims`: the slice
    /// the group's steps were given) and hold nothing.
    #[cold]
    #[inline(never)]
    pub(super) fn write_back(&mut self, sims: &mut [&mut Simulator]) {
        if let Some(h) = self.held.take() {
            for (j, &i) in h.active[..h.n].iter().enumerate() {
                sims[i].autopilot.set_law_state(h.st.lane(j));
            }
        }
    }

    /// The held laws of `sims[active[j]]`, gathered if another set (or none) is held.
    fn hold(&mut self, sims: &mut [&mut Simulator], active: &[usize]) -> &mut HeldLaws {
        let same = self
            .held
            .as_ref()
            .is_some_and(|h| h.active[..h.n] == *active);
        if !same {
            self.write_back(sims);
            let n = active.len();
            // Lanes beyond the active ones repeat the first (their results are dropped).
            // Gathered from an array of references (indexing `sims` and `active` in
            // every field's gather cost more again).
            let src = |l: usize| if l < n { l } else { 0 };
            let aps: [&Simulator; LANES] = std::array::from_fn(|l| &*sims[active[src(l)]]);
            let mut held_active = [0; LANES];
            held_active[..n].copy_from_slice(active);
            self.held = Some(HeldLaws {
                active: held_active,
                n,
                law: LawSettings::<F4>::gather(|l| aps[l].autopilot.law().0),
                st: LawState::<F4>::gather(|l| aps[l].autopilot.law().1),
                dt: F4(std::array::from_fn(|l| aps[l].dynamics.dt())),
            });
        }
        self.held.as_mut().expect("held")
    }
}

/// The autopilot outputs of the simulators `sims[active[j]]` (at most [`LANES`]) from
/// their law's `inputs` (lane `j`, written by [`Simulator::sense`]; the lanes beyond the
/// active ones repeat the first), their laws held in `laws` and advanced: output `j` is
/// that of `sims[active[j]]`, bit-identical to its own step.
pub(super) fn control_lanes(
    sims: &mut [&mut Simulator],
    active: &[usize],
    inputs: &ControlInputs<F4>,
    laws: &mut LawLanes,
) -> [ApOutput; LANES] {
    let n = active.len();
    assert!((1..=LANES).contains(&n));
    let isa = isa::active();
    let (m, course) = (&inputs.measured, &inputs.course);
    let held = laws.hold(sims, active);
    let (law, st, dt) = (&held.law, &mut held.st, held.dt);
    let heading = head_on(isa, law, st, m, course, dt);
    // The survey supervisors' rudder shares, aircraft by aircraft.
    let mut kappa = law.kappa;
    for (j, &i) in active.iter().enumerate() {
        let ap = &mut sims[i].autopilot;
        if ap.is_supervised() {
            let mut own = st.lane(j);
            kappa.0[j] = ap.supervise(&mut own, &heading.lane(j), m.beta.0[j], dt.0[j]);
            st.set_lane(j, &own);
        }
    }
    let (h_c, va_c) = (inputs.h_c, inputs.va_c);
    let out = tail_on(isa, law, st, m, &heading, kappa, h_c, va_c, dt);
    std::array::from_fn(|j| out.lane(j).into())
}
