//! Invariants against analytic solutions.

use nalgebra::{Matrix3, SVector, Vector3};
use wingslevel::dynamics::gravity::gravity_body;
use wingslevel::dynamics::rigid_body::{RigidBody, omega_dot_gamma_form};
use wingslevel::integrate::rk4;
use wingslevel::state::{self, State};
use wingslevel::{AircraftParams, Dynamics, trim};

fn tumbling_state() -> State {
    state::state_from_euler(
        Vector3::zeros(),
        Vector3::new(1.0, -2.0, 0.5),
        0.3,
        -0.2,
        1.0,
        Vector3::new(2.0, -1.5, 3.0),
    )
}

fn body() -> RigidBody {
    RigidBody::new(&AircraftParams::aerosonde())
}

fn momentum_energy(b: &RigidBody, x: &State) -> (Vector3<f64>, f64) {
    let w = Vector3::new(x[state::P], x[state::Q], x[state::R]);
    let r = state::rotation_body_to_ned(x);
    let h_inertial = r * (b.j * w);
    (h_inertial, 0.5 * w.dot(&(b.j * w)))
}

fn tumble(dt: f64, t_end: f64) -> State {
    let b = body();
    let n = (t_end / dt).round() as usize;
    let mut x = tumbling_state();
    let zero = Vector3::zeros();
    for _ in 0..n {
        x = rk4(
            |s: &SVector<f64, 13>| b.derivatives(s, &zero, &zero),
            &x,
            dt,
        );
    }
    x
}

#[test]
fn torque_free_tumbling_conserves_momentum_and_energy() {
    let b = body();
    let (h0, e0) = momentum_energy(&b, &tumbling_state());
    let x = tumble(0.001, 10.0);
    let (h1, e1) = momentum_energy(&b, &x);
    assert!((h1 - h0).norm() / h0.norm() < 1e-9, "{h0} -> {h1}");
    assert!(((e1 - e0) / e0).abs() < 1e-9, "{e0} -> {e1}");
}

#[test]
fn rk4_error_shrinks_as_dt_to_the_fourth() {
    let b = body();
    let (h0, e0) = momentum_energy(&b, &tumbling_state());
    let errs: Vec<f64> = [0.02, 0.01]
        .iter()
        .map(|&dt| {
            let x = tumble(dt, 5.0);
            let (h, e) = momentum_energy(&b, &x);
            (h - h0).norm() / h0.norm() + ((e - e0) / e0).abs()
        })
        .collect();
    let ratio = errs[0] / errs[1];
    assert!(
        (10.0..24.0).contains(&ratio),
        "error ratio {ratio} (want ~16): {errs:?}"
    );
}

#[test]
fn no_aerodynamics_gives_free_fall() {
    let p = AircraftParams::aerosonde();
    let b = RigidBody::new(&p);
    let mut x = state::state_from_euler(
        Vector3::new(0.0, 0.0, -1000.0),
        Vector3::new(20.0, 0.0, 0.0),
        0.2,
        0.1,
        0.7,
        Vector3::zeros(),
    );
    let r0 = state::rotation_body_to_ned(&x);
    let v0 = r0 * Vector3::new(20.0, 0.0, 0.0);
    let p0 = Vector3::new(0.0, 0.0, -1000.0);
    let dt = 0.01;
    let t = 5.0;
    for _ in 0..500 {
        x = rk4(
            |s: &SVector<f64, 13>| {
                let r = state::rotation_body_to_ned(s);
                b.derivatives(s, &gravity_body(p.mass.m, p.air.g, &r), &Vector3::zeros())
            },
            &x,
            dt,
        );
    }
    let want = p0 + v0 * t + Vector3::new(0.0, 0.0, 0.5 * p.air.g * t * t);
    let got = Vector3::new(x[0], x[1], x[2]);
    assert!((got - want).norm() < 1e-9, "{got} vs {want}");
}

#[test]
fn quaternion_norm_is_preserved_by_the_kinematics() {
    // d|e|^2/dt = 0 analytically; check the derivative, not just the renormalised result.
    let b = body();
    let x = tumbling_state();
    let d = b.derivatives(&x, &Vector3::zeros(), &Vector3::zeros());
    let dn: f64 = (6..10).map(|i| x[i] * d[i]).sum();
    assert!(dn.abs() < 1e-15);
    let dynm = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let t = trim(&dynm, 25.0, 0.0, 150.0).unwrap();
    let mut x = t.state;
    for _ in 0..6000 {
        x = dynm.step(&x, &t.inputs, &Vector3::zeros());
        let n: f64 = (6..10).map(|i| x[i] * x[i]).sum::<f64>().sqrt();
        assert!((n - 1.0).abs() < 1e-14);
    }
}

#[test]
fn full_inertia_reduces_to_gamma_form() {
    let p = AircraftParams::aerosonde();
    let b = RigidBody::new(&p);
    let x = tumbling_state();
    let m = Vector3::new(3.0, -2.0, 1.5);
    let d = b.derivatives(&x, &Vector3::zeros(), &m);
    let w = Vector3::new(x[state::P], x[state::Q], x[state::R]);
    let g = omega_dot_gamma_form(&p, &w, &m);
    let full = Vector3::new(d[state::P], d[state::Q], d[state::R]);
    assert!((full - g).norm() < 1e-12, "{full} vs {g}");
}

#[test]
fn full_inertia_with_products_matches_euler_equation() {
    // With Ixy, Iyz != 0 the gamma form no longer applies; check J wdot + w x Jw = M.
    let mut p = AircraftParams::aerosonde();
    p.mass.jxy = 0.05;
    p.mass.jyz = -0.03;
    p.validate().unwrap();
    let b = RigidBody::new(&p);
    let x = tumbling_state();
    let m = Vector3::new(3.0, -2.0, 1.5);
    let d = b.derivatives(&x, &Vector3::zeros(), &m);
    let w = Vector3::new(x[state::P], x[state::Q], x[state::R]);
    let wd = Vector3::new(d[state::P], d[state::Q], d[state::R]);
    let j: Matrix3<f64> = p.inertia();
    let lhs = j * wd + w.cross(&(j * w));
    assert!((lhs - m).norm() < 1e-12);
    // and the corrected second row of eq:gen2 (+ Ixy q r, not p r):
    let (pp, q, r) = (w.x, w.y, w.z);
    let (ixx, iyy, izz, ixy, ixz, iyz) = (p.mass.jx, p.mass.jy, p.mass.jz, 0.05, p.mass.jxz, -0.03);
    let row2 = (izz - ixx) * pp * r + ixz * (r * r - pp * pp) + ixy * q * r - iyz * pp * q;
    let lhs2 = -ixy * wd.x + iyy * wd.y - iyz * wd.z;
    assert!((lhs2 - (m.y + row2)).abs() < 1e-12);
}

#[test]
fn straight_trim_held_60s_stays_on_its_line() {
    let dynm = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    let t = trim(&dynm, 25.0, 0.0, f64::INFINITY).unwrap();
    let mut x = t.state;
    for _ in 0..6000 {
        x = dynm.step(&x, &t.inputs, &Vector3::zeros());
    }
    // The trim is an equilibrium of an unstable (spiral) system: 60 s of open-loop flight
    // stays within centimetres of the straight line when started exactly on trim.
    let (phi, _, psi) = state::euler(&x);
    let along = x[0];
    assert!((along - 25.0 * 60.0).abs() < 0.5, "north {along}");
    assert!(
        x[1].abs() < 0.5 && x[2].abs() < 0.5,
        "east {} down {}",
        x[1],
        x[2]
    );
    assert!((phi - t.phi).abs() < 1e-3 && psi.abs() < 1e-3);
}

#[test]
fn turn_trim_held_60s_stays_on_its_circle() {
    let dynm = Dynamics::new(AircraftParams::aerosonde(), 0.01).unwrap();
    for radius in [150.0, -150.0] {
        let t = trim(&dynm, 25.0, 0.0, radius).unwrap();
        let mut x = t.state;
        // The centre lies R to the right of the initial ground velocity (which differs from
        // the heading by the small crab of a banked, pitched body at alpha > 0).
        let v = state::rotation_body_to_ned(&x) * Vector3::new(x[3], x[4], x[5]);
        let vh = Vector3::new(v.x, v.y, 0.0).normalize();
        let right = Vector3::new(-vh.y, vh.x, 0.0);
        let c = right * radius;
        let mut worst: f64 = 0.0;
        for _ in 0..6000 {
            x = dynm.step(&x, &t.inputs, &Vector3::zeros());
            let d = ((x[0] - c.x).powi(2) + (x[1] - c.y).powi(2)).sqrt();
            worst = worst.max((d - radius.abs()).abs());
        }
        assert!(worst < 0.5, "R {radius}: radius error {worst} m");
        assert!(x[2].abs() < 0.5, "altitude drift {}", x[2]);
    }
}
