//! The autopilot's control law, written once over a [`Lane`] type: one aircraft's update
//! ([`Autopilot::update`](super::Autopilot::update), `f64`) and a closed-loop group's
//! ([`crate::sim::group`], [`crate::lane::F4`]) run the same operations, so an aircraft's commands
//! have the same bits alone and in a group.
//!
//! Each aircraft of a group may fly other gains, limits and options: its settings are lanes
//! too ([`LawSettings`]), its switches (slewing on, sideslip hold, compensation ...) lane
//! masks. What one aircraft would compute only in one branch is computed for the group
//! when any lane takes that branch, and each lane then selects its own; the states a
//! branch updates are updated only in its lanes. The update is split where the survey
//! supervisor (per aircraft, rare switching) sets the rudder share: [`head`] (slewing,
//! course and heading errors) before it, [`tail`] (every loop) after.

use super::compensation::MomentCompensation;
use super::gains::Gains;
use super::longitudinal::{LonLimits, LonTrim, Longitudinal};
use super::pid::{Integrator, Washout, sat, sat_sign};
use super::slew::Slew;
use super::{AotcRudder, AutopilotConfig, Measured};
use crate::lane::{Lane, lanes_of};
use crate::state::{Inputs, wrap_pi};

/// What the law of one aircraft (a lane) is set to: gains, limits, trim and switches (1 on,
/// 0 off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LawSettings<L = f64> {
    /// The rudder share `kappa` when no survey supervisor sets it.
    pub kappa: L,
    pub phi_max: L,
    pub delta_a_max: L,
    pub delta_r_max: L,
    pub trim_delta_a: L,
    pub trim_delta_r: L,
    /// The AOTC rudder is the sideslip hold (1) or the yaw damper (0).
    pub sideslip_hold: L,
    /// `psi_c = chi_c - (chi - psi)` (1) or `chi_c` (0).
    pub course_compensation: L,
    /// Course-command slewing on (1), its rate limit and attenuation time constant.
    pub slew: L,
    pub slew_rate_max: L,
    pub slew_tau: L,
    /// Moment compensation on (1) with `compensation`'s ratios.
    pub compensated: L,
    pub gains: Gains<L>,
    pub lon_limits: LonLimits<L>,
    pub lon_trim: LonTrim<L>,
    pub compensation: MomentCompensation<L>,
}
lanes_of!(LawSettings {
    kappa,
    phi_max,
    delta_a_max,
    delta_r_max,
    trim_delta_a,
    trim_delta_r,
    sideslip_hold,
    course_compensation,
    slew,
    slew_rate_max,
    slew_tau,
    compensated,
} nested {
    gains: Gains,
    lon_limits: LonLimits,
    lon_trim: LonTrim,
    compensation: MomentCompensation,
});

impl LawSettings {
    /// The settings of an autopilot flying `gains` and `cfg` about the trim and limits
    /// given (`compensation`: the ratios, when `cfg.moment_compensation`).
    pub(crate) fn new(
        gains: &Gains,
        cfg: &AutopilotConfig,
        lon_limits: LonLimits,
        lon_trim: LonTrim,
        (delta_a_max, delta_r_max): (f64, f64),
        (trim_delta_a, trim_delta_r): (f64, f64),
        compensation: Option<MomentCompensation>,
    ) -> Self {
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        LawSettings {
            kappa: cfg.kappa,
            phi_max: cfg.phi_max,
            delta_a_max,
            delta_r_max,
            trim_delta_a,
            trim_delta_r,
            sideslip_hold: flag(cfg.aotc_rudder == AotcRudder::SideslipHold),
            course_compensation: flag(cfg.course_compensation),
            slew: flag(cfg.slew.is_some()),
            slew_rate_max: cfg.slew.map_or(0.0, |s| s.rate_max),
            slew_tau: cfg.slew.map_or(0.0, |s| s.tau),
            compensated: flag(compensation.is_some()),
            gains: *gains,
            lon_limits,
            lon_trim,
            compensation: compensation.unwrap_or_else(MomentCompensation::none),
        }
    }
}

/// The integrator, filter and slew states of the law, and the last rudder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LawState<L = f64> {
    pub course_int: Integrator<L>,
    pub roll_int: Integrator<L>,
    pub beta_int: Integrator<L>,
    pub washout: Washout<L>,
    pub lon: Longitudinal<L>,
    pub slew: Slew<L>,
    /// Rudder of the previous update, rad.
    pub last_delta_r: L,
}
lanes_of!(LawState { last_delta_r } nested {
    course_int: Integrator,
    roll_int: Integrator,
    beta_int: Integrator,
    washout: Washout,
    lon: Longitudinal,
    slew: Slew,
});

impl LawState {
    /// Every integrator and filter at zero, the last rudder at `trim_delta_r`.
    pub(crate) fn zero(trim_delta_r: f64) -> Self {
        LawState {
            course_int: Integrator::default(),
            roll_int: Integrator::default(),
            beta_int: Integrator::default(),
            washout: Washout::default(),
            lon: Longitudinal::default(),
            slew: Slew::default(),
            last_delta_r: trim_delta_r,
        }
    }
}

/// What [`head`] gives: the course command after slewing, the course error, the heading
/// command of the rudder loop and its error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Heading<L = f64> {
    pub chi_s: L,
    pub e_chi: L,
    pub psi_c: L,
    pub heading_error: L,
}
lanes_of!(Heading {
    chi_s,
    e_chi,
    psi_c,
    heading_error
});

/// What [`tail`] gives: surfaces and throttle, and the loops' commands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LawOutput<L = f64> {
    pub delta_e: L,
    pub delta_a: L,
    pub delta_r: L,
    pub delta_t: L,
    pub chi_c: L,
    pub phi_c: L,
    pub psi_c: L,
    pub theta_c: L,
}
lanes_of!(LawOutput {
    delta_e,
    delta_a,
    delta_r,
    delta_t,
    chi_c,
    phi_c,
    psi_c,
    theta_c
});

impl From<LawOutput> for super::ApOutput {
    #[inline(always)]
    fn from(o: LawOutput) -> Self {
        super::ApOutput {
            inputs: Inputs {
                delta_e: o.delta_e,
                delta_a: o.delta_a,
                delta_r: o.delta_r,
                delta_t: o.delta_t,
            },
            chi_c: o.chi_c,
            phi_c: o.phi_c,
            psi_c: o.psi_c,
            theta_c: o.theta_c,
        }
    }
}

/// Lanes whose switch `flag` is on.
#[inline(always)]
fn on<L: Lane>(flag: L) -> L::Mask {
    flag.gt(L::splat(0.0))
}

/// The first part of an update, for the course command `chi_c`: slewing, the course error,
/// the rudder loop's heading command and error.
#[inline(always)]
pub(crate) fn head<L: Lane>(
    law: &LawSettings<L>,
    st: &mut LawState<L>,
    m: &Measured<L>,
    chi_c: L,
    dt: L,
) -> Heading<L> {
    let slewed = on(law.slew);
    let chi_s = if L::any(slewed) {
        st.slew
            .update_where(slewed, chi_c, law.slew_rate_max, law.slew_tau, dt)
    } else {
        chi_c
    };
    let e_chi = wrap_pi(chi_s - m.chi);
    let compensated = on(law.course_compensation);
    let psi_c = if L::any(compensated) {
        L::select(compensated, wrap_pi(chi_s - wrap_pi(m.chi - m.psi)), chi_s)
    } else {
        chi_s
    };
    Heading {
        chi_s,
        e_chi,
        psi_c,
        heading_error: wrap_pi(psi_c - m.psi),
    }
}

/// The surface deflections about trim for the integral terms `roll_i` and `beta_i`: the
/// blend of the loop outputs, then the moment compensation in its lanes (it couples the two
/// surfaces). Gives the roll-loop output and the aileron and rudder.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn deflect<L: Lane>(
    law: &LawSettings<L>,
    m: &Measured<L>,
    kappa: L,
    (roll_pd, r_ratc, r_aotc): (L, L, L),
    compensated: Option<L::Mask>,
    roll_i: L,
    beta_i: L,
) -> (L, L, L) {
    let u_a = roll_pd + roll_i;
    let u_r = kappa * r_ratc + (L::splat(1.0) - kappa) * (r_aotc + beta_i);
    match compensated {
        Some(c) => {
            let mc = law.compensation.apply(u_a, u_r, kappa, m);
            (
                u_a,
                L::select(c, mc.delta_a, u_a),
                L::select(c, mc.delta_r, u_r),
            )
        }
        None => (u_a, u_a, u_r),
    }
}

/// The rest of an update, with the rudder share `kappa` in force: the AOTC course loop
/// (bank command, scaled by `1 - kappa`), the roll loop, the RATC heading loop and the AOTC
/// rudder blended by `kappa`, the moment compensation, the conditional integrations, and
/// the longitudinal channel toward `h_c` and `va_c`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn tail<L: Lane>(
    law: &LawSettings<L>,
    st: &mut LawState<L>,
    m: &Measured<L>,
    head: &Heading<L>,
    kappa: L,
    h_c: L,
    va_c: L,
    dt: L,
) -> LawOutput<L> {
    let g = &law.gains;
    let (zero, one) = (L::splat(0.0), L::splat(1.0));

    // Bank channel (the AOTC share).
    let bank = kappa.lt(one);
    let phi_c = if L::any(bank) {
        let e_chi = head.e_chi;
        let raw = g.course_kp * e_chi + g.course_ki * st.course_int.value;
        let lim = L::select(
            g.course_ki.abs().gt(zero),
            law.phi_max / g.course_ki.abs(),
            zero,
        );
        let ss = sat_sign(raw, law.phi_max);
        let i = st
            .course_int
            .update_where(bank, e_chi, dt, lim, ss, g.course_ki.signum());
        L::select(
            bank,
            (one - kappa) * sat(g.course_kp * e_chi + g.course_ki * i, law.phi_max),
            zero,
        )
    } else {
        zero
    };

    // Roll loop and rudder: the loop outputs about trim, with the integrators at their
    // previous values first.
    let e_phi = wrap_pi(phi_c - m.phi);
    let roll_pd = g.roll_kp * e_phi - g.roll_kd * m.p;
    let steers = kappa.gt(zero);
    let r_ratc = if L::any(steers) {
        L::select(
            steers,
            g.heading_kp * head.heading_error - g.heading_kd * m.r,
            zero,
        )
    } else {
        zero
    };
    let holds = on(law.sideslip_hold);
    let damps = bank & !holds;
    let r_aotc = if L::any(bank) {
        let damped = if L::any(damps) {
            g.yaw_damper_kr * st.washout.update_where(damps, m.r, g.yaw_damper_pole, dt)
        } else {
            zero
        };
        L::select(
            bank,
            L::select(holds, -g.sideslip_kp * m.beta, damped),
            zero,
        )
    } else {
        zero
    };
    let sideslip_hold = bank & holds;
    let compensated = on(law.compensated);
    let compensated = L::any(compensated).then_some(compensated);
    let loops = (roll_pd, r_ratc, r_aotc);
    // Conditional integration sees the saturation of the surface commands as they will
    // be sent (trim, blend and compensation included).
    let (_, a0, r0) = deflect(
        law,
        m,
        kappa,
        loops,
        compensated,
        g.roll_ki * st.roll_int.value,
        g.sideslip_ki * st.beta_int.value,
    );
    let roll_integrates = !g.roll_ki.eq(zero);
    let roll_i = if L::any(roll_integrates) {
        let ss = sat_sign(law.trim_delta_a + a0, law.delta_a_max);
        let lim = law.delta_a_max / g.roll_ki.abs();
        let i = st
            .roll_int
            .update_where(roll_integrates, e_phi, dt, lim, ss, g.roll_ki.signum());
        L::select(roll_integrates, g.roll_ki * i, zero)
    } else {
        zero
    };
    let beta_integrates = sideslip_hold & !g.sideslip_ki.eq(zero);
    let beta_i = if L::any(beta_integrates) {
        let ss = sat_sign(law.trim_delta_r + r0, law.delta_r_max);
        let lim = law.delta_r_max / g.sideslip_ki.abs();
        let i = st.beta_int.update_where(
            beta_integrates,
            -m.beta,
            dt,
            lim,
            ss,
            g.sideslip_ki.signum(),
        );
        L::select(beta_integrates, g.sideslip_ki * i, zero)
    } else {
        zero
    };
    let (u_a, c_a, c_r) = deflect(law, m, kappa, loops, compensated, roll_i, beta_i);
    let delta_r = sat(law.trim_delta_r + c_r, law.delta_r_max);
    let plain_a = sat(law.trim_delta_a + c_a, law.delta_a_max);
    let delta_a = match compensated {
        // The aileron cancels the cross moment of the rudder actually commanded.
        Some(c) => {
            let rudder = delta_r - law.trim_delta_r;
            let a = law.compensation.aileron_for(u_a, rudder, m);
            L::select(c, sat(law.trim_delta_a + a, law.delta_a_max), plain_a)
        }
        None => plain_a,
    };
    st.last_delta_r = delta_r;

    let lon = st.lon.update(
        g,
        &law.lon_limits,
        &law.lon_trim,
        h_c,
        va_c,
        m.h,
        m.va,
        m.theta,
        m.q,
        dt,
    );
    LawOutput {
        delta_e: lon.delta_e,
        delta_a,
        delta_r,
        delta_t: lon.delta_t,
        chi_c: head.chi_s,
        phi_c,
        psi_c: head.psi_c,
        theta_c: lon.theta_c,
    }
}
