//! Closed-loop tests of issue 3 ("Tests that must pass"): loop step responses against the
//! designed second-order systems, the three plans flown by AOTC and RATC inside stated
//! tubes, the paper's qualitative AOTC/RATC findings, roll spikes at path switches and
//! slewing, the image footprint, determinism of single and batched runs, and the blend.
//!
//! Aerosonde, dt = 0.01 s, 25 m/s, 150 m AGL. "Windy" is 3 m/s from the west
//! (`(0, 3, 0)` NED) plus light Dryden gusts (seed [`SEED`]). Every assertion message
//! carries the measured figures; run with `--nocapture` to see them all printed.

mod support;

use nalgebra::{Vector2, Vector3};
use std::f64::consts::PI;
use std::sync::OnceLock;
use support::simulators::{DT, VA, designed_sim, light_gusts};
use wingslevel::autopilot::{Autopilot, AutopilotConfig, Gains, Measured, SlewConfig};
use wingslevel::design::DesignSpec;
use wingslevel::guidance::plans::{self, Circle, FigureEight, Rectangle};
use wingslevel::guidance::{Plan, WaypointMode};
use wingslevel::image::{self, Camera, Convention};
use wingslevel::sim::{History, RunEnd, Simulator, run_batch};
use wingslevel::state::{self, State};
use wingslevel::wind::WindModel;
use wingslevel::{AircraftParams, Dynamics, trim};

const SEED: u64 = 7;
/// Longest plan flight allowed (s); the plans take 75-160 s.
const MAX_FLIGHT_S: f64 = 400.0;
/// Lateral-error tubes (m), checked after the first [`TUBE_AFTER_S`] s.
const TUBE_AOTC_M: f64 = 15.0;
const TUBE_RATC_M: f64 = 80.0;
const TUBE_AFTER_S: f64 = 5.0;
/// Image-error AGL of the comparisons (m).
const AGL_IMG: f64 = 450.0;

/// Population mean, std, RMS.
fn stats(v: &[f64]) -> (f64, f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt();
    (m, s, (m * m + s * s).sqrt())
}

fn phi_of(h: &History) -> Vec<f64> {
    h.euler.chunks(3).map(|e| e[0]).collect()
}

/// Summary of one plan flight.
#[derive(Debug, Clone, Copy)]
struct Summary {
    end: RunEnd,
    t_end: f64,
    roll_rms_deg: f64,
    img_rms_m: f64,
    /// Image-error std at 150 m and at [`AGL_IMG`] (the paper's two heights).
    img150_std_m: f64,
    img450_std_m: f64,
    lat_std_m: f64,
    /// Largest |lateral error| after [`TUBE_AFTER_S`].
    lat_max_m: f64,
}

fn summarize(h: &History, end: RunEnd) -> Summary {
    let phi = phi_of(h);
    let phi_deg: Vec<f64> = phi.iter().map(|p| p.to_degrees()).collect();
    let img: Vec<f64> = h
        .lateral_error
        .iter()
        .zip(&phi)
        .map(|(&e, &p)| image::image_error(e, p, AGL_IMG, Convention::RightPositive))
        .collect();
    let img150: Vec<f64> = h
        .lateral_error
        .iter()
        .zip(&phi)
        .map(|(&e, &p)| image::image_error(e, p, 150.0, Convention::RightPositive))
        .collect();
    let lat_max_m =
        h.t.iter()
            .zip(&h.lateral_error)
            .filter(|(t, _)| **t > TUBE_AFTER_S)
            .fold(0.0f64, |a, (_, e)| a.max(e.abs()));
    Summary {
        end,
        t_end: *h.t.last().unwrap(),
        roll_rms_deg: stats(&phi_deg).2,
        img_rms_m: stats(&img).2,
        img150_std_m: stats(&img150).1,
        img450_std_m: stats(&img).1,
        lat_std_m: stats(&h.lateral_error).1,
        lat_max_m,
    }
}

const PLAN_NAMES: [&str; 3] = ["figure-eight", "circle", "rectangle"];

fn plan_by_name(name: &str) -> Plan {
    match name {
        "figure-eight" => FigureEight::default().plan().unwrap(),
        "circle" => Circle::default().plan().unwrap(),
        "rectangle" => Rectangle::default().plan().unwrap(),
        _ => unreachable!(),
    }
}

/// One entry of the flight matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key {
    plan: &'static str,
    scheme: &'static str,
    windy: bool,
}

fn config_of(scheme: &str) -> AutopilotConfig {
    match scheme {
        "AOTC" => AutopilotConfig::aotc(),
        "RATC" => AutopilotConfig::ratc(),
        "blend0.5" => AutopilotConfig::blended(0.5).unwrap(),
        _ => unreachable!(),
    }
}

/// Every plan x {AOTC, RATC} x {calm, windy}, plus the blended kappa = 0.5 rectangle in
/// wind, flown once (in parallel with [`run_batch`]) and shared by the tests below.
fn flights() -> &'static Vec<(Key, Summary)> {
    static F: OnceLock<Vec<(Key, Summary)>> = OnceLock::new();
    F.get_or_init(|| {
        let spec = DesignSpec::default();
        let mut keys = Vec::new();
        for plan in PLAN_NAMES {
            for scheme in ["AOTC", "RATC"] {
                for windy in [false, true] {
                    keys.push(Key {
                        plan,
                        scheme,
                        windy,
                    });
                }
            }
        }
        keys.push(Key {
            plan: "rectangle",
            scheme: "blend0.5",
            windy: true,
        });
        let mut sims: Vec<Simulator> = keys
            .iter()
            .map(|k| {
                let wind = if k.windy {
                    light_gusts(SEED)
                } else {
                    WindModel::calm()
                };
                designed_sim(
                    &spec,
                    config_of(k.scheme),
                    &plan_by_name(k.plan),
                    wind,
                    SEED,
                )
            })
            .collect();
        let res = run_batch(&mut sims, MAX_FLIGHT_S, true, 1);
        keys.into_iter()
            .zip(res)
            .map(|(k, r)| {
                let (h, end) = r.unwrap_or_else(|e| panic!("{k:?} failed: {e}"));
                let s = summarize(&h, end);
                println!("{k:?}: {s:?}");
                (k, s)
            })
            .collect()
    })
}

fn flight(plan: &str, scheme: &str, windy: bool) -> Summary {
    flights()
        .iter()
        .find(|(k, _)| k.plan == plan && k.scheme == scheme && k.windy == windy)
        .unwrap()
        .1
}

// ---------------------------------------------------------------------------------------
// 1. Step responses against eq:gen81
// ---------------------------------------------------------------------------------------

/// Overshoot (fraction) and 10-90 % rise time (s) of a step response `y(t)` to `step`.
fn step_metrics(t: &[f64], y: &[f64], step: f64) -> (f64, f64) {
    let peak = y.iter().fold(f64::NEG_INFINITY, |a, &v| a.max(v / step));
    let cross = |level: f64| -> f64 {
        for k in 1..y.len() {
            let (a, b) = (y[k - 1] / step, y[k] / step);
            if a < level && b >= level {
                return t[k - 1] + (level - a) / (b - a) * (t[k] - t[k - 1]);
            }
        }
        panic!("response never reached {level} of the step");
    };
    ((peak - 1.0).max(0.0), cross(0.9) - cross(0.1))
}

/// Overshoot and 10-90 % rise time of `wn^2 / (s^2 + 2 zeta wn s + wn^2)`, the rise time
/// from the analytic step response sampled every 1e-5 s.
fn second_order_metrics(wn: f64, zeta: f64) -> (f64, f64) {
    assert!(zeta < 1.0);
    let os = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let y = |t: f64| {
        1.0 - (-zeta * wn * t).exp() / (1.0 - zeta * zeta).sqrt() * (wd * t + zeta.acos()).sin()
    };
    let h = 1e-5;
    let n = (10.0 / (zeta * wn) / h) as usize;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
    let v: Vec<f64> = t.iter().map(|&t| y(t)).collect();
    let (_, rise) = step_metrics(&t, &v, 1.0);
    (os, rise)
}

/// Fly the bare autopilot (no path follower) from straight-and-level trim at heading 0,
/// no wind, for `duration` s; `chi_c(m)` is the course command given the measurements.
/// Returns time and the measured (phi, psi) histories.
fn drive(
    dynm: &Dynamics,
    ap: &mut Autopilot,
    duration: f64,
    chi_c: impl Fn(&Measured) -> f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let tr = trim(dynm, VA, 0.0, f64::INFINITY).unwrap();
    let (p0, th0, _) = state::euler(&tr.state);
    let v0 = Vector3::new(tr.state[state::U], tr.state[state::V], tr.state[state::W]);
    let mut x: State = state::state_from_euler(
        Vector3::new(0.0, 0.0, -150.0),
        v0,
        p0,
        th0,
        0.0,
        Vector3::zeros(),
    );
    let wind = Vector3::zeros();
    let h_c = -x[state::PD];
    let dt = dynm.dt();
    let n = (duration / dt).round() as usize;
    let (mut t, mut phi, mut psi) = (vec![0.0], vec![p0], vec![0.0]);
    for k in 0..n {
        let m = Measured::from_state(&x, &dynm.air_data(&x, &wind));
        let out = ap.update(chi_c(&m), h_c, VA, &m, dt);
        x = dynm.step(&x, &out.inputs, &wind);
        let (p, _, s) = state::euler(&x);
        t.push((k + 1) as f64 * dt);
        phi.push(p);
        psi.push(s);
    }
    (t, phi, psi)
}

fn check_step(name: &str, wn: f64, zeta: f64, t: &[f64], y: &[f64], step: f64, tol: f64) {
    let (os_d, rise_d) = second_order_metrics(wn, zeta);
    let (os_m, rise_m) = step_metrics(t, y, step);
    let e_os = (os_m - os_d) / os_d;
    let e_rise = (rise_m - rise_d) / rise_d;
    let msg = format!(
        "{name} (wn {wn}, zeta {zeta}, step {:.1} deg): overshoot {:.2} % vs designed {:.2} % \
         (rel. error {:+.1} %), rise 10-90 % {:.4} s vs {:.4} s (rel. error {:+.1} %), \
         tolerance {:.0} %",
        step.to_degrees(),
        100.0 * os_m,
        100.0 * os_d,
        100.0 * e_os,
        rise_m,
        rise_d,
        100.0 * e_rise,
        100.0 * tol
    );
    println!("{msg}");
    assert!(e_os.abs() <= tol && e_rise.abs() <= tol, "{msg}");
}

/// Control rate of the step tests (s): at dt = 0.01 the zero-order hold adds half a
/// sample of delay, which alone raises the roll overshoot of the wn 15 loop from 4.3 % to
/// about 5.8 % (0.002 s: the hold's effect is below 1 % of the figures).
const DT_STEP: f64 = 0.002;

/// Control rate of the compensated roll-step check (s): see
/// [`roll_step_matches_designed_second_order`].
const DT_ROLL: f64 = 0.0005;

/// The Aerosonde with the lateral cross-coupling derivatives that eq:gen51 (yaw) and the
/// roll model `a_phi2 / (s (s + a_phi1))` treat as disturbances set to zero: the
/// weathercock `C_n_beta`, the dihedral `C_ell_beta`, `C_ell_r` and `C_n_p`. Every other
/// coefficient (damping, control power, inertia, propulsion) is the Aerosonde's, and the
/// gains are synthesised from this airframe's own linear model.
fn aerosonde_decoupled() -> AircraftParams {
    let mut p = AircraftParams::aerosonde();
    p.yaw.c_n_beta = 0.0;
    p.roll.c_ell_beta = 0.0;
    p.roll.c_ell_r = 0.0;
    p.yaw.c_n_p = 0.0;
    p
}

/// RATC heading step through `Autopilot::update` (no path follower, `psi_c = chi_c`).
fn heading_step(
    params: AircraftParams,
    dt: f64,
    wn: f64,
    zeta: f64,
    cfg: AutopilotConfig,
) -> (Vec<f64>, Vec<f64>, Autopilot) {
    let dynm = Dynamics::new(params, dt).unwrap();
    let mut spec = DesignSpec::default();
    spec.heading.omega_n = wn;
    spec.heading.zeta = zeta;
    let mut ap = Autopilot::design(&dynm, VA, &spec, cfg).unwrap();
    let (t, _, psi) = drive(&dynm, &mut ap, 3.0, |_| HEADING_STEP);
    (t, psi, ap)
}

/// The RATC heading step predicted by the linearised full lateral model (`LinearModel`'s
/// numerical Jacobians: states v, p, r, phi, psi), with the wings-level roll PD and the
/// heading PD closed around it (plain RATC, no compensation), integrated with RK4 at `dt`.
/// An anchor independent of the closed-loop code: it shares only the force model.
fn linear_ratc_heading_step(params: AircraftParams, gains: &Gains, dt: f64, n: usize) -> Vec<f64> {
    use nalgebra::{SMatrix, SVector};
    let dynm = Dynamics::new(params, dt).unwrap();
    let tr = trim(&dynm, VA, 0.0, f64::INFINITY).unwrap();
    let lin = wingslevel::linear::LinearModel::new(&dynm, &tr);
    // u = K x + k_ref psi_c: delta_a = -kp_phi phi - kd_phi p, delta_r = kp_psi (psi_c - psi) - kd_psi r
    let mut k = SMatrix::<f64, 2, 5>::zeros();
    k[(0, 1)] = -gains.roll_kd;
    k[(0, 3)] = -gains.roll_kp;
    k[(1, 2)] = -gains.heading_kd;
    k[(1, 4)] = -gains.heading_kp;
    let a = lin.a_lat + lin.b_lat * k;
    let bref: SVector<f64, 5> = lin.b_lat.column(1) * gains.heading_kp * HEADING_STEP;
    let f = |x: &SVector<f64, 5>| a * x + bref;
    let mut x = SVector::<f64, 5>::zeros();
    let mut psi = vec![0.0];
    for _ in 0..n {
        let k1 = f(&x);
        let k2 = f(&(x + 0.5 * dt * k1));
        let k3 = f(&(x + 0.5 * dt * k2));
        let k4 = f(&(x + dt * k3));
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        psi.push(x[4]);
    }
    psi
}

const HEADING_STEP: f64 = 10.0 * PI / 180.0;
const BANK_STEP: f64 = 10.0 * PI / 180.0;

/// RATC heading loop, a 10 deg heading step from straight-and-level trim, no wind, no path
/// follower: the rudder PD of eq:gen61c must give the second-order response of eq:gen81
/// (designed wn, zeta), overshoot and 10-90 % rise time within 10 % (relative).
///
/// Findings that set the test conditions:
/// - The default heading damping (zeta 0.9) designs an overshoot of 0.15 %, too small to
///   compare; the test uses zeta 0.6 (designed overshoot 9.48 %) at the default wn 6.
/// - The plain PD on the full Aerosonde cannot meet eq:gen81, and the linearised full
///   lateral model says why: the weathercock moment `C_n_beta beta` (beta = -(psi - chi)
///   while the course lags), which eq:gen51 lumps into `d_psi`, adds about 20 s^-2 of
///   stiffness towards the *course* to the designed 36 s^-2 towards the command, and leaves a
///   slow closed-loop pole next to the zero at the side-force pole `-a_beta1`: the heading
///   stalls near 0.7-0.9 of the step and creeps on as the course follows. The nonlinear
///   response is checked against that linear prediction (within 1.5 % of the step).
/// - With `moment_compensation` (the rudder and aileron cancel the modelled `d_psi` and
///   `d_phi`), the full Aerosonde flies eq:gen81 with the same eq:gen61c gains: asserted
///   within 10 % at dt 2 ms and 10 ms. The decoupled airframe with the plain PD is kept
///   as a second check that the gains themselves give eq:gen81.
#[test]
fn ratc_heading_step_matches_designed_second_order() {
    let (wn, zeta) = (DesignSpec::default().heading.omega_n, 0.6);
    let compensated = AutopilotConfig {
        moment_compensation: true,
        ..AutopilotConfig::ratc()
    };
    for dt in [DT_STEP, DT] {
        let (t, psi, _) = heading_step(AircraftParams::aerosonde(), dt, wn, zeta, compensated);
        let name = format!("RATC heading, full Aerosonde, moment compensation, dt {dt}");
        check_step(&name, wn, zeta, &t, &psi, HEADING_STEP, 0.10);
    }
    // The default design (zeta 0.9, overshoot 0.15 %): the rise time, and no real overshoot.
    let spec = DesignSpec::default().heading;
    let (t, psi, _) = heading_step(
        AircraftParams::aerosonde(),
        DT,
        spec.omega_n,
        spec.zeta,
        compensated,
    );
    let (os_d, rise_d) = second_order_metrics(spec.omega_n, spec.zeta);
    let (os_m, rise_m) = step_metrics(&t, &psi, HEADING_STEP);
    let msg = format!(
        "RATC heading, default design (wn {}, zeta {}), moment compensation, dt {DT}: overshoot {:.2} % vs {:.2} %, rise {rise_m:.4} s vs {rise_d:.4} s ({:+.1} %)",
        spec.omega_n,
        spec.zeta,
        100.0 * os_m,
        100.0 * os_d,
        100.0 * (rise_m / rise_d - 1.0)
    );
    println!("{msg}");
    assert!(
        (rise_m / rise_d - 1.0).abs() <= 0.10 && os_m < 0.01,
        "{msg}"
    );

    let (t, psi, _) = heading_step(
        aerosonde_decoupled(),
        DT_STEP,
        wn,
        zeta,
        AutopilotConfig::ratc(),
    );
    check_step(
        "RATC heading (decoupled, plain PD)",
        wn,
        zeta,
        &t,
        &psi,
        HEADING_STEP,
        0.10,
    );

    // The plain PD on the full Aerosonde: the weathercock shortfall, against the linearised
    // full lateral closed loop.
    let (t, psi, ap) = heading_step(
        AircraftParams::aerosonde(),
        DT_STEP,
        wn,
        zeta,
        AutopilotConfig::ratc(),
    );
    let lin = linear_ratc_heading_step(
        AircraftParams::aerosonde(),
        ap.gains(),
        DT_STEP,
        psi.len() - 1,
    );
    let worst = psi
        .iter()
        .zip(&lin)
        .map(|(a, b)| (a - b).abs() / HEADING_STEP)
        .fold(0.0, f64::max);
    let at = |v: &[f64], tt: f64| v[(tt / DT_STEP).round() as usize] / HEADING_STEP;
    let peak = psi.iter().fold(0.0f64, |a, &v| a.max(v / HEADING_STEP));
    let msg = format!(
        "plain PD, full Aerosonde (wn {wn}, zeta {zeta}): peak {peak:.3}, y(0.5 s) {:.3} (linear {:.3}), y(1 s) {:.3} (linear {:.3}), y(3 s) {:.3} (linear {:.3}); worst gap to the linear model {:.2} % of the step",
        at(&psi, 0.5),
        at(&lin, 0.5),
        at(&psi, 1.0),
        at(&lin, 1.0),
        at(&psi, t[t.len() - 1]),
        at(&lin, t[t.len() - 1]),
        100.0 * worst
    );
    println!("{msg}");
    assert!(worst < 0.015, "{msg}");
    assert!(peak < 0.95 && at(&psi, 1.0) < 0.9, "{msg}");
}

/// Roll loop, a 10 deg bank step. The bank command is imposed cleanly through the AOTC
/// course loop without any API change: course gains kp = 1, ki = 0 (a user-supplied gain
/// set) and a course command `chi_c = chi + phi_step`, so `phi_c = kp e_chi = phi_step`
/// exactly at every step. The roll PD is synthesised for wn 15 (the default) and zeta 0.6
/// (designed overshoot 9.48 %, measurable) and for the default zeta 0.707 (4.33 %); the
/// AOTC yaw damper stays on.
///
/// The sample-and-hold of the digital loop matters at wn 15: at zeta 0.707 (designed
/// overshoot 4.33 %) the decoupled airframe with the plain PD overshoots 4.32 % at
/// dt 0.5 ms, 4.56 % at 2 ms and about 5.8 % at 10 ms. The compensated full-airframe check
/// therefore runs at [`DT_ROLL`] (measured: 4.56 % at zeta 0.707, 9.78 % vs 9.48 % at
/// zeta 0.6; rise times within 2 %).
///
/// On the full Aerosonde with the plain PD the overshoot is too large (5.75 % against
/// 4.33 % at zeta 0.707, dt 2 ms): the dihedral moment `C_ell_beta beta` of the sideslip that
/// builds as the bank starts a turn is not in the roll model. With `moment_compensation`
/// the full Aerosonde meets the design within 10 %; the decoupled airframe with the plain
/// PD is checked as well, and the plain PD's excess overshoot and rise time (within 10 %)
/// on the full airframe.
#[test]
fn roll_step_matches_designed_second_order() {
    let run = |params: AircraftParams, dt: f64, wn: f64, zeta: f64, comp: bool| {
        let dynm = Dynamics::new(params, dt).unwrap();
        let mut spec = DesignSpec::default();
        spec.roll.omega_n = wn;
        spec.roll.zeta = zeta;
        let designed = Autopilot::design(&dynm, VA, &spec, AutopilotConfig::aotc()).unwrap();
        let gains = Gains {
            course_kp: 1.0,
            course_ki: 0.0,
            ..*designed.gains()
        };
        let tr = trim(&dynm, VA, 0.0, f64::INFINITY).unwrap();
        let cfg = AutopilotConfig {
            moment_compensation: comp,
            ..AutopilotConfig::aotc()
        };
        let mut ap = Autopilot::new(gains, cfg, dynm.params(), &tr).unwrap();
        let (t, phi, _) = drive(&dynm, &mut ap, 1.5, |m| m.chi + BANK_STEP);
        // the trim bank (propeller torque, ~0.01 deg) is the response's starting point
        let y: Vec<f64> = phi.iter().map(|p| p - phi[0]).collect();
        (t, y, BANK_STEP - phi[0])
    };
    let wn = DesignSpec::default().roll.omega_n;
    let zeta_default = DesignSpec::default().roll.zeta;
    for zeta in [0.6, zeta_default] {
        let (t, y, step) = run(AircraftParams::aerosonde(), DT_ROLL, wn, zeta, true);
        let name = format!("roll, full Aerosonde, moment compensation, dt {DT_ROLL}");
        let name = name.as_str();
        check_step(name, wn, zeta, &t, &y, step, 0.10);
    }
    let (t, y, step) = run(aerosonde_decoupled(), DT_STEP, wn, 0.6, false);
    check_step("roll (decoupled, plain PD)", wn, 0.6, &t, &y, step, 0.10);

    let (t, y, step) = run(
        AircraftParams::aerosonde(),
        DT_STEP,
        wn,
        zeta_default,
        false,
    );
    let (os_d, rise_d) = second_order_metrics(wn, zeta_default);
    let (os_m, rise_m) = step_metrics(&t, &y, step);
    let msg = format!(
        "plain PD, full Aerosonde roll step (wn {wn}, zeta {zeta_default}, dt {DT_STEP}): overshoot {:.2} % vs {:.2} %, rise {rise_m:.4} s vs {rise_d:.4} s ({:+.1} %)",
        100.0 * os_m,
        100.0 * os_d,
        100.0 * (rise_m / rise_d - 1.0)
    );
    println!("{msg}");
    assert!(
        (rise_m / rise_d - 1.0).abs() <= 0.10 && os_m > 1.15 * os_d,
        "{msg}"
    );
}

// ---------------------------------------------------------------------------------------
// 2. Plans flown to the end inside the tubes
// ---------------------------------------------------------------------------------------

/// AOTC and RATC each fly the figure-eight, the circle and the rectangle to the end, calm
/// and in 3 m/s wind from the west with light gusts, with |lateral error| below 15 m
/// (AOTC) and 80 m (RATC) after the first 5 s.
#[test]
fn both_schemes_fly_every_plan_inside_the_tube() {
    let mut fails = Vec::new();
    for (k, s) in flights() {
        let tube = match k.scheme {
            "AOTC" => TUBE_AOTC_M,
            "RATC" => TUBE_RATC_M,
            _ => continue,
        };
        let line = format!(
            "{} {} wind={}: {:?} at {:.1} s, max |e_lat| {:.1} m (tube {tube} m)",
            k.scheme, k.plan, k.windy, s.end, s.t_end, s.lat_max_m
        );
        println!("{line}");
        if s.end != RunEnd::PlanFinished || s.lat_max_m >= tube {
            fails.push(line);
        }
    }
    assert!(
        fails.is_empty(),
        "outside the tube or unfinished:\n{fails:#?}"
    );
}

// ---------------------------------------------------------------------------------------
// 3. The paper's qualitative findings
// ---------------------------------------------------------------------------------------

/// Ratios of the paper's flight tables (data/paper_flight_tables.csv, rows flight 1
/// halves, 2 and 3 whole, gopro): the range over those rows, AOTC over RATC.
/// img450 RMS: 84.2/39.2 = 2.15, 84.1/47.6 = 1.77, 96.2/26.3 = 3.66, 95.7/43.6 = 2.19,
/// 84.3/39.7 = 2.12.
const PAPER_IMG450_RMS_RATIO: (f64, f64) = (1.77, 3.66);
/// Roll RMS = sqrt(mean^2 + std^2): AOTC 10.5 / 10.6 / 11.7 / 11.9 deg against RATC 4.7 /
/// 5.8 / 3.1 / 5.7 deg: ratios 2.26, 1.82, 3.77, 2.09.
const PAPER_ROLL_RMS_RATIO_MIN: f64 = 1.82;
/// RATC roll RMS of the same rows (wings held level, the "roll ~ 0" of the paper's RATC;
/// what is left is gusts and the turns), deg.
const PAPER_RATC_ROLL_RMS_DEG: (f64, f64) = (3.1, 5.8);
/// img450 std / img150 std of the AOTC rows: 60.6/19.5 = 3.11, 62.6/20.7 = 3.02,
/// 17.1/5.5 = 3.11, 68.3/23.1 = 2.96. Stated physics: the image error is
/// e_lat + h tan(phi); with the roll term dominant it scales with h, 450/150 = 3.
const HEIGHT_SCALING: f64 = 450.0 / 150.0;
/// Relative tolerance on the paper's ratios: the simulation flies the Aerosonde on the
/// simulated plans, not the Minion on the flight-test lines.
const PAPER_RATIO_TOL: f64 = 0.20;

/// The paper's findings as ratios, in wind, on the rectangle and the figure-eight:
/// - img450 RMS, AOTC / RATC, inside the range of the paper's table ratios (1.77-3.66)
///   widened by [`PAPER_RATIO_TOL`];
/// - roll: RATC's roll RMS inside the paper's RATC range (3.1-5.8 deg, same tolerance),
///   and AOTC / RATC at least the paper's smallest ratio (1.82, less the tolerance);
/// - the h tan(phi) physics: AOTC's image-error std scales with height, img450 / img150
///   std = 450 / 150 = 3 within 5 % (the paper's AOTC rows: 2.96-3.11; flown 2.97).
///   RATC's ratio is below it, its lateral part not scaling with height (the paper's RATC
///   rows 2.6-2.8; flown 1.7-1.8, its lateral spread being larger, below);
/// - lateral spread, RATC / AOTC std: at least 2 (the paper: "the lateral error was
///   200 % higher in the RATC case"; its flight-1 rows 2.14 and 2.86). The simulated ratio
///   (13-17) is far above the paper's largest (5.8, flight 2): AOTC's simulated track has
///   no GPS or estimator noise (about 1 m std against the paper's 0.9-3.9 m) and RATC's
///   spread is 2-3x the paper's 5-8 m; the upper bound 20 only catches a broken tracker.
#[test]
fn ratc_trades_tracking_for_roll_and_image_error() {
    let mut fails = Vec::new();
    let tol = PAPER_RATIO_TOL;
    for plan in ["rectangle", "figure-eight"] {
        let a = flight(plan, "AOTC", true);
        let r = flight(plan, "RATC", true);
        let img = a.img_rms_m / r.img_rms_m;
        let roll = a.roll_rms_deg / r.roll_rms_deg;
        let lat = r.lat_std_m / a.lat_std_m;
        let h_aotc = a.img450_std_m / a.img150_std_m;
        let h_ratc = r.img450_std_m / r.img150_std_m;
        let msg = format!(
            "{plan} (wind): img450 RMS AOTC {:.1} / RATC {:.1} m = {img:.2} (paper {:?}); \
             roll RMS AOTC {:.2} / RATC {:.2} deg = {roll:.2} (paper >= \
             {PAPER_ROLL_RMS_RATIO_MIN}); img450/img150 std AOTC {h_aotc:.3}, RATC \
             {h_ratc:.3}; lateral std RATC {:.2} / AOTC {:.2} m = {lat:.2}",
            a.img_rms_m,
            r.img_rms_m,
            PAPER_IMG450_RMS_RATIO,
            a.roll_rms_deg,
            r.roll_rms_deg,
            r.lat_std_m,
            a.lat_std_m,
        );
        println!("{msg}");
        let (lo, hi) = PAPER_IMG450_RMS_RATIO;
        let (rlo, rhi) = PAPER_RATC_ROLL_RMS_DEG;
        let checks = [
            (
                "img ratio",
                img >= lo * (1.0 - tol) && img <= hi * (1.0 + tol),
            ),
            ("roll ratio", roll >= PAPER_ROLL_RMS_RATIO_MIN * (1.0 - tol)),
            (
                "RATC roll RMS",
                r.roll_rms_deg >= rlo * (1.0 - tol) && r.roll_rms_deg <= rhi * (1.0 + tol),
            ),
            (
                "AOTC height scaling",
                (h_aotc / HEIGHT_SCALING - 1.0).abs() <= 0.05,
            ),
            ("RATC height scaling", h_ratc < h_aotc),
            ("lateral spread", (2.0..=20.0).contains(&lat)),
        ];
        for (what, ok) in checks {
            if !ok {
                fails.push(format!("{what}: {msg}"));
            }
        }
    }
    assert!(fails.is_empty(), "{fails:#?}");
}

// ---------------------------------------------------------------------------------------
// 7. Blend
// ---------------------------------------------------------------------------------------

/// kappa = 0.5 flies the rectangle (wind) to the end and its roll RMS lies between AOTC's
/// and RATC's.
#[test]
fn blended_half_lies_between_aotc_and_ratc() {
    let a = flight("rectangle", "AOTC", true);
    let r = flight("rectangle", "RATC", true);
    let b = flight("rectangle", "blend0.5", true);
    let msg = format!(
        "rectangle (wind) roll RMS: AOTC {:.2}, blend 0.5 {:.2}, RATC {:.2} deg; blend {:?} at \
         {:.1} s, max |e_lat| {:.1} m",
        a.roll_rms_deg, b.roll_rms_deg, r.roll_rms_deg, b.end, b.t_end, b.lat_max_m
    );
    println!("{msg}");
    assert_eq!(b.end, RunEnd::PlanFinished, "{msg}");
    assert!(b.lat_max_m < TUBE_RATC_M, "{msg}");
    assert!(
        r.roll_rms_deg < b.roll_rms_deg && b.roll_rms_deg < a.roll_rms_deg,
        "{msg}"
    );
}

// ---------------------------------------------------------------------------------------
// 4. Roll spikes at path switches, and slewing
// ---------------------------------------------------------------------------------------

/// Peak |phi| (deg) in the [`SPIKE_WINDOW_S`] after each segment switch, and before the
/// first switch (after 1 s).
fn switch_peaks(h: &History) -> (Vec<(f64, f64)>, f64) {
    let phi = phi_of(h);
    let n = (SPIKE_WINDOW_S / DT).round() as usize;
    let mut peaks = Vec::new();
    let mut first = h.len();
    for k in 1..h.len() {
        if h.segment[k] != h.segment[k - 1] {
            first = first.min(k);
            let p = phi[k..(k + n).min(h.len())]
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()));
            peaks.push((h.t[k], p.to_degrees()));
        }
    }
    let before = phi[(1.0 / DT) as usize..first]
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .to_degrees();
    (peaks, before)
}

const SPIKE_WINDOW_S: f64 = 10.0;

/// A yaw loop about twice as fast as the roll loop (roll wn 5, heading wn 10; the paper's
/// flight-3 situation): RATC on a zig-zag of straight lines with 30 deg turns
/// (`WaypointMode::Lines`, bisector switching, so the course command steps by 30 deg at
/// each switch; fillets would give nearly continuous commands, see docs/physics.md) rolls hard
/// after each switch: the rudder step skids the aircraft and the soft roll loop cannot hold
/// the wings against `C_ell_beta beta` (measured peaks about 77-79 deg, against 0.01 deg
/// before the first switch). With course-command slewing at 10 deg/s (no attenuation) the
/// peak in the 10 s after each switch must be at most half of that without slewing
/// (measured about 19.5 deg, a factor of about 4). Both runs must finish the plan inside
/// 60 m of the lines.
#[test]
fn slewing_at_least_halves_ratc_roll_spikes_at_switches() {
    let a = 30f64.to_radians();
    let pts = [
        Vector2::new(0.0, 0.0),
        Vector2::new(600.0, 0.0),
        Vector2::new(600.0 + 600.0 * a.cos(), 600.0 * a.sin()),
        Vector2::new(1200.0 + 600.0 * a.cos(), 600.0 * a.sin()),
    ];
    let plan = plans::waypoints(&pts, WaypointMode::Lines, 150.0, VA).unwrap();
    let mut spec = DesignSpec::default();
    spec.roll.omega_n = 5.0;
    spec.heading.omega_n = 10.0;
    let slewed = AutopilotConfig {
        slew: Some(SlewConfig::new(10f64.to_radians(), 0.0).unwrap()),
        ..AutopilotConfig::ratc()
    };
    let mut sims = vec![
        designed_sim(
            &spec,
            AutopilotConfig::ratc(),
            &plan,
            WindModel::calm(),
            SEED,
        ),
        designed_sim(&spec, slewed, &plan, WindModel::calm(), SEED),
    ];
    let res: Vec<_> = run_batch(&mut sims, 200.0, true, 1)
        .into_iter()
        .map(|r| r.unwrap())
        .collect();
    let (raw, before) = switch_peaks(&res[0].0);
    let (slew, _) = switch_peaks(&res[1].0);
    let (s0, s1) = (
        summarize(&res[0].0, res[0].1),
        summarize(&res[1].0, res[1].1),
    );
    let msg = format!(
        "RATC roll wn 5 / heading wn 10, 30 deg line switches: peak |phi| (t, deg) after \
         switches without slewing {raw:.2?} (before the first switch {before:.2} deg), with \
         10 deg/s slewing {slew:.2?}; runs {:?} / {:?}, max |e_lat| {:.1} / {:.1} m",
        s0.end, s1.end, s0.lat_max_m, s1.lat_max_m
    );
    println!("{msg}");
    assert_eq!(raw.len(), 2, "{msg}");
    assert_eq!(slew.len(), 2, "{msg}");
    for ((_, r), (_, s)) in raw.iter().zip(&slew) {
        assert!(
            *r > 20.0 && *r > 10.0 * before,
            "no spike without slewing: {msg}"
        );
        assert!(*s <= 0.5 * r, "slewing did not halve the spike: {msg}");
    }
    for s in [s0, s1] {
        assert!(s.end == RunEnd::PlanFinished && s.lat_max_m < 60.0, "{msg}");
    }
}

// ---------------------------------------------------------------------------------------
// 5. Image footprint
// ---------------------------------------------------------------------------------------

/// On attitudes from an AOTC figure-eight flight (left and right turns, straight legs),
/// a nadir camera's footprint with pitch and heading error set to zero (theta = 0, track
/// along the heading) has cross-track part `-h tan(phi)`: magnitude `h tan|phi|`, to the
/// left when banking right (right-positive convention), along-track part zero; adding the
/// lateral error gives exactly `image::image_error`. With the flown pitch the cross-track
/// part is `-h tan(phi) / cos(theta)` (heading along the track). 150 m AGL, tolerance
/// 1e-9 relative.
#[test]
fn footprint_cross_track_is_h_tan_phi() {
    let plan = FigureEight::default().plan().unwrap();
    let mut sim = designed_sim(
        &DesignSpec::default(),
        AutopilotConfig::aotc(),
        &plan,
        WindModel::calm(),
        SEED,
    );
    let (h, _) = sim.run(110.0, true, 10).unwrap();
    let cam = Camera::nadir();
    let agl = 150.0;
    let (mut n_right, mut n_left, mut phi_max) = (0, 0, 0.0f64);
    for k in 0..h.len() {
        let e = &h.euler[3 * k..3 * k + 3];
        let (phi, theta, psi) = (e[0], e[1], e[2]);
        let e_right = h.lateral_error[k];
        let want = -agl * phi.tan();
        let tol = 1e-9 * agl;
        let off = cam
            .ground_offset_euler(phi, 0.0, psi, agl)
            .unwrap()
            .to_track(psi);
        let msg = format!(
            "t {:.2} s, phi {:.3} deg: cross {:.6} m vs -h tan(phi) {want:.6} m, along {:.3e} m",
            h.t[k],
            phi.to_degrees(),
            off.cross,
            off.along
        );
        assert!(
            (off.cross - want).abs() < tol && off.along.abs() < tol,
            "{msg}"
        );
        assert!(
            (off.cross.abs() - agl * phi.abs().tan()).abs() < tol,
            "magnitude: {msg}"
        );
        if phi > 0.01 {
            assert!(off.cross < 0.0, "banking right must look left: {msg}");
            n_right += 1;
        } else if phi < -0.01 {
            assert!(off.cross > 0.0, "banking left must look right: {msg}");
            n_left += 1;
        }
        phi_max = phi_max.max(phi.abs());
        let r0 = nalgebra::Rotation3::from_euler_angles(phi, 0.0, psi);
        let img = cam
            .image_offset(r0.matrix(), agl, psi, e_right)
            .unwrap()
            .cross;
        let scalar = image::image_error(e_right, phi, agl, Convention::RightPositive);
        assert!(
            (img - scalar).abs() < tol,
            "image offset {img} vs eq:FOVerror1 {scalar}: {msg}"
        );
        // the flown attitude (pitch included), resolved along the heading
        let x = State::from_column_slice(&h.state[13 * k..13 * k + 13]);
        let full = cam.ground_offset_state(&x, agl).unwrap().to_track(psi);
        let want_full = -agl * phi.tan() / theta.cos();
        assert!(
            (full.cross - want_full).abs() < 1e-7 * agl,
            "full attitude cross {} vs {want_full}: {msg}",
            full.cross
        );
    }
    println!(
        "footprint: {} samples, {n_right} banked right, {n_left} banked left, max |phi| {:.1} deg",
        h.len(),
        phi_max.to_degrees()
    );
    assert!(
        n_right > 20 && n_left > 20 && phi_max > 0.3,
        "both bank signs flown"
    );
}

// ---------------------------------------------------------------------------------------
// 6. Determinism
// ---------------------------------------------------------------------------------------

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Bitwise equality of two histories (every float column compared by its bits).
fn identical(a: &History, b: &History) -> bool {
    let cols = |h: &History| {
        [
            bits(&h.t),
            bits(&h.state),
            bits(&h.inputs),
            bits(&h.euler),
            bits(&h.va),
            bits(&h.alpha),
            bits(&h.beta),
            bits(&h.chi),
            bits(&h.commands),
            bits(&h.lateral_error),
            bits(&h.wind_ned),
        ]
    };
    cols(a) == cols(b) && a.segment == b.segment && a.kind == b.kind
}

/// Same seed, same result, bit for bit: a simulator re-run after `reset` with its seed,
/// a second simulator built alike, and `run_batch` on pools of 1 and 2 threads all give
/// the histories of single runs; a different gust seed gives a different history (so the
/// comparison can fail). Windy rectangle with gusts, AOTC, RATC and the blend, 20 s.
#[test]
fn single_and_batched_runs_are_bit_identical() {
    let plan = Rectangle::default().plan().unwrap();
    let spec = DesignSpec::default();
    let dur = 20.0;
    let make = || -> Vec<Simulator> {
        [(AutopilotConfig::aotc(), 1), (AutopilotConfig::ratc(), 2)]
            .into_iter()
            .chain([
                (AutopilotConfig::blended(0.5).unwrap(), 3),
                (AutopilotConfig::ratc(), 4),
            ])
            .map(|(cfg, seed)| designed_sim(&spec, cfg, &plan, light_gusts(seed), seed))
            .collect()
    };
    let single: Vec<History> = make()
        .into_iter()
        .map(|mut s| s.run(dur, true, 1).unwrap().0)
        .collect();

    // re-run after reset, and a second identical simulator
    let mut s = make().remove(1);
    let first = s.run(dur, true, 1).unwrap().0;
    s.reset(2, None).unwrap();
    let again = s.run(dur, true, 1).unwrap().0;
    assert!(identical(&first, &again), "re-run after reset differs");
    assert!(identical(&first, &single[1]), "second simulator differs");
    s.reset(99, None).unwrap();
    let other = s.run(dur, true, 1).unwrap().0;
    assert!(
        !identical(&first, &other),
        "a different gust seed gave the same flight"
    );

    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut sims = make();
        let batch = pool.install(|| run_batch(&mut sims, dur, true, 1));
        assert_eq!(batch.len(), single.len());
        for (i, (b, s)) in batch.into_iter().zip(&single).enumerate() {
            let (b, end) = b.unwrap();
            assert_eq!(end, RunEnd::Duration);
            assert!(
                identical(&b, s),
                "batch run {i} on {threads} thread(s) differs from its single run"
            );
        }
    }
}
