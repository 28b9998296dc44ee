//! The benchmark baseline of issue 11: an independent struct-of-arrays f64 kernel of the
//! open-loop model, written plainly over arrays so that the compiler vectorises it, timed
//! in the same process as the library's open-loop batch.
//!
//! The kernel is the model of `Dynamics::step` (aerodynamics with the stall blend,
//! the book's motor/propeller model, gravity, the rigid body with the full inertia
//! tensor, quaternion kinematics, classical RK4, the quaternion renormalised), written
//! again from the equations, not from the library's code paths:
//!
//! - aircraft are stored in blocks of [`BLOCK`] (an array of structs of arrays, one
//!   array per state entry, input and wind component), so rayon can share blocks among
//!   threads;
//! - the loop over the aircraft of a block is branch-free (selects, no libm calls), so
//!   LLVM's loop vectoriser packs four aircraft into each AVX2 register;
//! - exp and atan2 are its own branch-free kernels (Cody-Waite exp with the exponent
//!   written into the bits; atan2 by octant reduction and Cephes' rational
//!   approximation), asin(x) = atan2(x, sqrt((1 - x)(1 + x)));
//! - the block loop is compiled with `#[target_feature(enable = "avx2,fma")]`, chosen at
//!   run time, else SSE2 (the machine's best ISA here; Rust never contracts `a * b + c`,
//!   so no FMA instruction is emitted either way, as in the library);
//! - its domain is the benchmark's (airspeed above 1e-6 m/s, the motor model, the
//!   stall blend's plain form): it is a speed reference, not a second library.
//!
//! The program first checks the kernel against `Dynamics::step` (largest difference
//! relative to the state's scale, after 1 and after 100 steps of a varied fleet), then
//! alternates, 15 times, on 1 and 2 threads and at 4,096 and 65,536 aircraft:
//! `batch::step_many` (the run-time dispatched open-loop batch), `batch::step_many_flat`,
//! and the kernel; and, on one thread, one `Dynamics::step` against the kernel's scalar
//! step (the same code, one aircraft, no vectorisation). It prints medians in ns per
//! aircraft-step, M aircraft-steps/s and the ratios.
//!
//! `cargo run --release -p wingslevel --example soa_kernel [reps]`

mod support;

use nalgebra::Vector3;
use rayon::prelude::*;
use std::hint::black_box;
use support::{count_arg, load_average, median, ns_per_step, pool, trimmed_aerosonde};
use wingslevel::batch::{step_many, step_many_flat};
use wingslevel::params::Propulsion;
use wingslevel::state::{self, State};
use wingslevel::{AircraftParams, Inputs, Trim};

/// Aircraft per block (and per rayon task, as the library's `batch::CHUNK`).
const BLOCK: usize = 256;

/// The model's constants, folded once.
#[derive(Clone, Copy)]
struct Model {
    dt: f64,
    half_rho_s: f64,
    quarter_rho_s: f64,
    b: f64,
    c: f64,
    inv_pi_e_ar: f64,
    m_stall: f64,
    a0: f64,
    k_stall: f64,
    cl0: f64,
    cla: f64,
    clq: f64,
    clde: f64,
    cdp: f64,
    cdq: f64,
    cdde: f64,
    cy: [f64; 6],
    cl: [f64; 6],
    cm: [f64; 4],
    cn: [f64; 6],
    // motor: a W^2 + (b1 Va + b0) W + (c2 Va^2 - cv dt + c0) = 0
    pa: f64,
    pb1: f64,
    pb0: f64,
    pc2: f64,
    pcv: f64,
    pc0: f64,
    pt2: f64,
    pt1: f64,
    pt0: f64,
    pq1: f64,
    pq0: f64,
    weight: f64,
    inv_m: f64,
    j: [[f64; 3]; 3],
    j_inv: [[f64; 3]; 3],
}

impl Model {
    fn new(p: &AircraftParams, dt: f64) -> Model {
        use std::f64::consts::PI;
        let Propulsion::Motor {
            d_prop: d,
            c_t0,
            c_t1,
            c_t2,
            c_q0,
            c_q1,
            c_q2,
            kq,
            r_motor,
            i0,
            v_max,
            ..
        } = p.propulsion
        else {
            panic!("the kernel has the motor model only");
        };
        let rho = p.air.rho;
        let s = p.geometry.s;
        let ar = p.geometry.b * p.geometry.b / s;
        let jm = p.inertia();
        let ji = jm.try_inverse().unwrap();
        let rows = |m: nalgebra::Matrix3<f64>| -> [[f64; 3]; 3] {
            std::array::from_fn(|i| std::array::from_fn(|k| m[(i, k)]))
        };
        let (sf, rl, pm, yw) = (&p.side_force, &p.roll, &p.pitch, &p.yaw);
        Model {
            dt,
            half_rho_s: 0.5 * rho * s,
            quarter_rho_s: 0.25 * rho * s,
            b: p.geometry.b,
            c: p.geometry.c,
            inv_pi_e_ar: 1.0 / (PI * p.air.e * ar),
            m_stall: p.stall.m,
            a0: p.stall.alpha0,
            k_stall: (2.0 * p.stall.m * p.stall.alpha0).exp(),
            cl0: p.lift.c_l_0,
            cla: p.lift.c_l_alpha,
            clq: p.lift.c_l_q,
            clde: p.lift.c_l_delta_e,
            cdp: p.drag.c_d_p,
            cdq: p.drag.c_d_q,
            cdde: p.drag.c_d_delta_e,
            cy: [
                sf.c_y_0,
                sf.c_y_beta,
                sf.c_y_p,
                sf.c_y_r,
                sf.c_y_delta_a,
                sf.c_y_delta_r,
            ],
            cl: [
                rl.c_ell_0,
                rl.c_ell_beta,
                rl.c_ell_p,
                rl.c_ell_r,
                rl.c_ell_delta_a,
                rl.c_ell_delta_r,
            ],
            cm: [pm.c_m_0, pm.c_m_alpha, pm.c_m_q, pm.c_m_delta_e],
            cn: [
                yw.c_n_0,
                yw.c_n_beta,
                yw.c_n_p,
                yw.c_n_r,
                yw.c_n_delta_a,
                yw.c_n_delta_r,
            ],
            pa: rho * d.powi(5) * c_q0 / (4.0 * PI * PI),
            pb1: rho * d.powi(4) * c_q1 / (2.0 * PI),
            pb0: kq * kq / r_motor,
            pc2: rho * d.powi(3) * c_q2,
            pcv: kq * v_max / r_motor,
            pc0: kq * i0,
            pt2: rho * d.powi(4) * c_t0 / (4.0 * PI * PI),
            pt1: rho * d.powi(3) * c_t1 / (2.0 * PI),
            pt0: rho * d * d * c_t2,
            pq1: rho * d.powi(4) * c_q1 / (2.0 * PI),
            pq0: rho * d.powi(3) * c_q2,
            weight: p.mass.m * p.air.g,
            inv_m: 1.0 / p.mass.m,
            j: rows(jm),
            j_inv: rows(ji),
        }
    }
}

/// `e^x` for |x| < 700, branch-free: x = n ln 2 + r, a degree-11 Taylor polynomial in
/// r (|r| <= ln 2 / 2: truncation 3e-17), 2^n written into the exponent bits.
#[inline(always)]
fn exp(x: f64) -> f64 {
    const MAGIC: f64 = 6755399441055744.0; // 1.5 * 2^52: rounds to an integer in the low bits
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    let t = x * std::f64::consts::LOG2_E + MAGIC;
    let n = t - MAGIC;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    // Horner's scheme written out (a loop left in the body would stop the vectoriser).
    let f = &INV_FACT;
    let mut p = f[11];
    p = p * r + f[10];
    p = p * r + f[9];
    p = p * r + f[8];
    p = p * r + f[7];
    p = p * r + f[6];
    p = p * r + f[5];
    p = p * r + f[4];
    p = p * r + f[3];
    p = p * r + f[2];
    p = p * r + f[1];
    let e = p * r + 1.0;
    // bits(t) - bits(MAGIC) = n (two's complement), added to the exponent field.
    let n_bits = t.to_bits().wrapping_sub(MAGIC.to_bits());
    f64::from_bits(e.to_bits().wrapping_add(n_bits << 52))
}

/// 1 / k! for k = 0..=11.
const INV_FACT: [f64; 12] = [
    1.0,
    1.0,
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40320.0,
    1.0 / 362880.0,
    1.0 / 3628800.0,
    1.0 / 39916800.0,
];

/// atan2(y, x), branch-free: t = min/max of |x|, |y| in [0, 1], reduced to
/// |t| <= tan(pi/8) by (t - 1)/(t + 1) + pi/4, then Cephes' atan rational P4/Q5;
/// octant and quadrant restored by selects. x = y = 0 gives 0 (as the model wants).
#[inline(always)]
fn atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    const P: [f64; 5] = [
        -8.750_608_600_031_904e-1,
        -1.615_753_718_733_365e1,
        -7.500_855_792_314_705e1,
        -1.228_866_684_490_136_2e2,
        -6.485_021_904_942_025e1,
    ];
    const Q: [f64; 5] = [
        2.485_846_490_142_306_3e1,
        1.650_270_098_316_988_5e2,
        4.328_810_604_912_903e2,
        4.853_903_996_359_137e2,
        1.945_506_571_482_614e2,
    ];
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (lo, hi) = (if swap { ax } else { ay }, if swap { ay } else { ax });
    let big = lo > 0.414_213_562_373_095_03 * hi;
    let num = if big { lo - hi } else { lo };
    let den = if big { lo + hi } else { hi };
    let den = if den > 0.0 { den } else { 1.0 };
    let t = num / den;
    let z = t * t;
    let pz = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let qz = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    let mut a = t + t * (z * pz / qz);
    a += if big { FRAC_PI_4 } else { 0.0 };
    a = if swap { FRAC_PI_2 - a } else { a };
    a = if x < 0.0 { PI - a } else { a };
    f64::copysign(a, y)
}

/// The derivative of the 13 states under inputs `u` and NED wind `w`.
#[inline(always)]
fn derivative(m: &Model, x: &[f64; 13], u: &[f64; 4], w: &[f64; 3]) -> [f64; 13] {
    let [pn, pe, pd, uu, vv, ww, e0, e1, e2, e3, p, q, r] = *x;
    let _ = (pn, pe, pd);
    // rotation body -> NED
    let r00 = e1 * e1 + e0 * e0 - e2 * e2 - e3 * e3;
    let r01 = (e1 * e2 - e3 * e0) * 2.0;
    let r02 = (e1 * e3 + e2 * e0) * 2.0;
    let r10 = (e1 * e2 + e3 * e0) * 2.0;
    let r11 = e2 * e2 + e0 * e0 - e1 * e1 - e3 * e3;
    let r12 = (e2 * e3 - e1 * e0) * 2.0;
    let r20 = (e1 * e3 - e2 * e0) * 2.0;
    let r21 = (e2 * e3 + e1 * e0) * 2.0;
    let r22 = e3 * e3 + e0 * e0 - e1 * e1 - e2 * e2;
    // air data
    let ur = uu - (r00 * w[0] + r10 * w[1] + r20 * w[2]);
    let vr = vv - (r01 * w[0] + r11 * w[1] + r21 * w[2]);
    let wr = ww - (r02 * w[0] + r12 * w[1] + r22 * w[2]);
    let va = (ur * ur + vr * vr + wr * wr).sqrt();
    let alpha = atan2(wr, ur);
    let sb = (vr / va).clamp(-1.0, 1.0);
    let beta = atan2(sb, ((1.0 - sb) * (1.0 + sb)).sqrt());
    // aerodynamics
    let [de, da, dr, dt] = *u;
    let qs = va * m.half_rho_s * va;
    let rs = va * m.quarter_rho_s;
    let inv_uw = 1.0 / (ur * ur + wr * wr).sqrt();
    let (sa, ca) = (wr * inv_uw, ur * inv_uw);
    let ea = exp((alpha + m.a0) * m.m_stall);
    let sigma = (ea + m.k_stall + ea * ea) / ((ea + m.k_stall) * (ea + 1.0));
    let lin = alpha * m.cla + m.cl0;
    let c_l = (1.0 - sigma) * lin + sigma * 2.0 * f64::copysign(1.0, alpha) * sa * sa * ca;
    let c_d = lin * lin * m.inv_pi_e_ar + m.cdp;
    let lift = qs * (c_l + de * m.clde) + rs * m.c * m.clq * q;
    let drag = qs * (c_d + de * m.cdde) + rs * m.c * m.cdq * q;
    let (b, c) = (m.b, m.c);
    let fax = -ca * drag + sa * lift;
    let faz = -sa * drag - ca * lift;
    let [y0, yb, yp, yr, yda, ydr] = m.cy;
    let fay = qs * (beta * yb + y0 + da * yda + dr * ydr) + rs * b * (p * yp + r * yr);
    let [l0, lb, lp, lr, lda, ldr] = m.cl;
    let la = qs * b * (beta * lb + l0 + da * lda + dr * ldr) + rs * b * b * (p * lp + r * lr);
    let [m0, ma, mq, mde] = m.cm;
    let mom_m = qs * c * (alpha * ma + m0 + de * mde) + rs * c * c * mq * q;
    let [n0, nb, np, nr, nda, ndr] = m.cn;
    let na = qs * b * (beta * nb + n0 + da * nda + dr * ndr) + rs * b * b * (p * np + r * nr);
    // propulsion
    let pb = va * m.pb1 + m.pb0;
    let pc = va * m.pc2 * va - dt * m.pcv + m.pc0;
    let disc = (pb * pb - pc * (4.0 * m.pa)).max(0.0);
    let om = (-pb + disc.sqrt()) * (0.5 / m.pa);
    let thrust = om * m.pt2 * om + va * m.pt1 * om + va * m.pt0 * va;
    let torque = om * m.pa * om + va * m.pq1 * om + va * m.pq0 * va;
    // total force and moment (gravity: R^T (0, 0, m g))
    let fx = fax + r20 * m.weight + thrust;
    let fy = fay + r21 * m.weight;
    let fz = faz + r22 * m.weight;
    let (ml, mm, mn) = (la - torque, mom_m, na);
    // rigid body
    let j = &m.j;
    let jw = [
        p * j[0][0] + q * j[0][1] + r * j[0][2],
        p * j[1][0] + q * j[1][1] + r * j[1][2],
        p * j[2][0] + q * j[2][1] + r * j[2][2],
    ];
    let h = [
        ml - (q * jw[2] - r * jw[1]),
        mm - (r * jw[0] - p * jw[2]),
        mn - (p * jw[1] - q * jw[0]),
    ];
    let ji = &m.j_inv;
    [
        r00 * uu + r01 * vv + r02 * ww,
        r10 * uu + r11 * vv + r12 * ww,
        r20 * uu + r21 * vv + r22 * ww,
        fx * m.inv_m - (q * ww - r * vv),
        fy * m.inv_m - (r * uu - p * ww),
        fz * m.inv_m - (p * vv - q * uu),
        (-p * e1 - q * e2 - r * e3) * 0.5,
        (p * e0 + r * e2 - q * e3) * 0.5,
        (q * e0 - r * e1 + p * e3) * 0.5,
        (r * e0 + q * e1 - p * e2) * 0.5,
        h[0] * ji[0][0] + h[1] * ji[0][1] + h[2] * ji[0][2],
        h[0] * ji[1][0] + h[1] * ji[1][1] + h[2] * ji[1][2],
        h[0] * ji[2][0] + h[1] * ji[2][1] + h[2] * ji[2][2],
    ]
}

/// One RK4 step of one aircraft, quaternion renormalised: the kernel's scalar step.
#[inline(always)]
fn step(m: &Model, x: &[f64; 13], u: &[f64; 4], w: &[f64; 3]) -> [f64; 13] {
    let h = m.dt;
    // Plain loops, not `std::array::from_fn`: its closures are not always inlined into
    // the `target_feature` block loop, and a call stops the vectoriser.
    #[inline(always)]
    fn at(x: &[f64; 13], k: &[f64; 13], s: f64) -> [f64; 13] {
        let mut y = [0.0; 13];
        for i in 0..13 {
            y[i] = x[i] + k[i] * s;
        }
        y
    }
    let k1 = derivative(m, x, u, w);
    let k2 = derivative(m, &at(x, &k1, 0.5 * h), u, w);
    let k3 = derivative(m, &at(x, &k2, 0.5 * h), u, w);
    let k4 = derivative(m, &at(x, &k3, h), u, w);
    let mut n = [0.0; 13];
    for i in 0..13 {
        n[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * (h / 6.0);
    }
    let norm = (n[6] * n[6] + n[7] * n[7] + n[8] * n[8] + n[9] * n[9]).sqrt();
    n[6] /= norm;
    n[7] /= norm;
    n[8] /= norm;
    n[9] /= norm;
    n
}

/// [`BLOCK`] aircraft as arrays: `x[c][i]` is state entry `c` of aircraft `i`.
#[derive(Clone)]
struct Block {
    x: [[f64; BLOCK]; 13],
    u: [[f64; BLOCK]; 4],
    w: [[f64; BLOCK]; 3],
}

/// The block loop, plain: LLVM vectorises it across aircraft.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // `c` indexes the arrays of the block and the row alike
fn step_block_plain(m: &Model, b: &mut Block) {
    for i in 0..BLOCK {
        let (mut x, mut u, mut w) = ([0.0; 13], [0.0; 4], [0.0; 3]);
        for c in 0..13 {
            x[c] = b.x[c][i];
        }
        for c in 0..4 {
            u[c] = b.u[c][i];
        }
        for c in 0..3 {
            w[c] = b.w[c][i];
        }
        let n = step(m, &x, &u, &w);
        for c in 0..13 {
            b.x[c][i] = n[c];
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn step_block_avx2(m: &Model, b: &mut Block) {
    step_block_plain(m, b);
}

/// One step of every block, on the current rayon pool, AVX2 when the processor has it.
fn step_blocks(m: &Model, blocks: &mut [Block]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the processor has AVX2 and FMA (checked just above).
        blocks
            .par_iter_mut()
            .for_each(|b| unsafe { step_block_avx2(m, b) });
        return;
    }
    blocks.par_iter_mut().for_each(|b| step_block_plain(m, b));
}

/// `n` aircraft of the examples' open-loop fleet, further varied (roll rate, aileron,
/// north wind), as library states, inputs and winds.
fn fleet(t: &Trim, n: usize) -> (Vec<State>, Vec<Inputs>, Vec<Vector3<f64>>) {
    let (mut xs, mut us, mut ws) = support::open_loop_fleet(t, n);
    for (i, ((x, u), w)) in xs.iter_mut().zip(&mut us).zip(&mut ws).enumerate() {
        let f = i as f64;
        x[state::P] = 0.05 * (0.11 * f).cos();
        u.delta_a += 0.01 * (0.7 * f).sin();
        *w = Vector3::new((0.3 * f).cos(), 3.0, 0.0);
    }
    (xs, us, ws)
}

fn to_blocks(xs: &[State], us: &[Inputs], ws: &[Vector3<f64>]) -> Vec<Block> {
    assert_eq!(xs.len() % BLOCK, 0);
    xs.chunks(BLOCK)
        .zip(us.chunks(BLOCK))
        .zip(ws.chunks(BLOCK))
        .map(|((xc, uc), wc)| Block {
            x: std::array::from_fn(|c| std::array::from_fn(|i| xc[i][c])),
            u: std::array::from_fn(|c| std::array::from_fn(|i| uc[i].to_array()[c])),
            w: std::array::from_fn(|c| std::array::from_fn(|i| wc[i][c])),
        })
        .collect()
}

/// Largest |kernel - library| over all entries, relative to max(|library|, 1) (positions
/// in m and velocities in m/s are O(1-1000), the quaternion and rates O(1)).
fn worst_difference(blocks: &[Block], xs: &[State]) -> f64 {
    let mut worst = 0.0f64;
    for (k, b) in blocks.iter().enumerate() {
        for i in 0..BLOCK {
            let x = &xs[k * BLOCK + i];
            for c in 0..13 {
                let d = (b.x[c][i] - x[c]).abs() / x[c].abs().max(1.0);
                worst = worst.max(d);
            }
        }
    }
    worst
}

fn main() {
    let runs = count_arg(1, 15);
    let (d, t) = trimmed_aerosonde();
    let model = Model::new(d.params(), d.dt());

    // Agreement with the library.
    {
        let (mut xs, us, ws) = fleet(&t, 4 * BLOCK);
        let mut blocks = to_blocks(&xs, &us, &ws);
        let pool1 = pool(1);
        for k in 1..=100 {
            pool1.install(|| step_blocks(&model, &mut blocks));
            step_many(&d, &mut xs, &us, Some(&ws));
            if k == 1 || k == 100 {
                let worst = worst_difference(&blocks, &xs);
                println!("kernel vs Dynamics::step after {k:3} steps: worst relative {worst:.2e}");
                assert!(worst < 1e-11, "the kernel disagrees with Dynamics::step");
            }
        }
        let mut x1 = t.state;
        let mut k1: [f64; 13] = std::array::from_fn(|c| t.state[c]);
        let (u1, w1) = (t.inputs.to_array(), [0.0, 3.0, 0.0]);
        for _ in 0..100 {
            x1 = d.step(&x1, &t.inputs, &Vector3::from(w1));
            k1 = step(&model, &k1, &u1, &w1);
        }
        let worst = (0..13)
            .map(|c| (k1[c] - x1[c]).abs() / x1[c].abs().max(1.0))
            .fold(0.0, f64::max);
        println!("scalar kernel vs Dynamics::step after 100 steps: worst relative {worst:.2e}");
        assert!(worst < 1e-11);
    }

    println!("load: {}", load_average());
    println!(
        "{:>7} {:>7} | {:>9} {:>9} {:>9} | {:>8} {:>8} {:>8} | {:>6} {:>6}",
        "threads",
        "N",
        "step_many",
        "flat",
        "kernel",
        "M/s many",
        "M/s flat",
        "M/s kern",
        "many/k",
        "flat/k"
    );
    for threads in [1usize, 2] {
        let pool = pool(threads);
        for n in [4096usize, 65536] {
            let (xs, us, ws) = fleet(&t, n);
            let mut lib = xs.clone();
            let flat0: Vec<f64> = xs.iter().flat_map(|x| x.iter().copied()).collect();
            let mut flat = flat0.clone();
            let flat_u: Vec<f64> = us.iter().flat_map(|u| u.to_array()).collect();
            let flat_w: Vec<f64> = ws.iter().flat_map(|w| w.iter().copied()).collect();
            let blocks0 = to_blocks(&xs, &us, &ws);
            let mut blocks = blocks0.clone();
            let reps = (800_000 / n).max(4);
            let (mut a, mut f, mut k) = (Vec::new(), Vec::new(), Vec::new());
            // A fresh copy every run: the fleet stays near trim.
            for _ in 0..runs {
                pool.install(|| {
                    lib.copy_from_slice(&xs);
                    flat.copy_from_slice(&flat0);
                    blocks.clone_from_slice(&blocks0);
                    a.push(ns_per_step(reps * n, || {
                        for _ in 0..reps {
                            step_many(&d, &mut lib, &us, Some(&ws));
                        }
                    }));
                    f.push(ns_per_step(reps * n, || {
                        for _ in 0..reps {
                            step_many_flat(&d, &mut flat, &flat_u, Some(&flat_w));
                        }
                    }));
                    k.push(ns_per_step(reps * n, || {
                        for _ in 0..reps {
                            step_blocks(&model, &mut blocks);
                        }
                    }));
                });
                black_box((&lib, &flat, &blocks));
            }
            let (a, f, k) = (median(a), median(f), median(k));
            println!(
                "{threads:>7} {n:>7} | {a:>9.1} {f:>9.1} {k:>9.1} | {:>8.2} {:>8.2} {:>8.2} | {:>6.2} {:>6.2}",
                1e3 / a,
                1e3 / f,
                1e3 / k,
                k / a,
                k / f
            );
        }
    }

    // One aircraft: latency of one step (dependent chain), library vs the kernel's scalar step.
    let (mut s_lib, mut s_ker) = (Vec::new(), Vec::new());
    let steps = 100_000;
    let w = Vector3::new(0.0, 3.0, 0.0);
    let (u1, w1) = (t.inputs.to_array(), [0.0, 3.0, 0.0]);
    for _ in 0..runs {
        let mut x = t.state;
        s_lib.push(ns_per_step(steps, || {
            for _ in 0..steps {
                x = d.step(black_box(&x), black_box(&t.inputs), black_box(&w));
            }
        }));
        black_box(x);
        let mut x: [f64; 13] = std::array::from_fn(|c| t.state[c]);
        s_ker.push(ns_per_step(steps, || {
            for _ in 0..steps {
                x = step(&model, black_box(&x), black_box(&u1), black_box(&w1));
            }
        }));
        black_box(x);
    }
    let (sl, sk) = (median(s_lib), median(s_ker));
    println!(
        "one step (1 thread, 100,000 chained): Dynamics::step {sl:.1} ns, kernel scalar step {sk:.1} ns, ratio {:.3}",
        sl / sk
    );
    println!("load: {}", load_average());
}
