//! The closed-loop fingerprint, asserted: an FNV-1a 64-bit hash of every recorded bit of
//! the histories of a fixed set of flights covering the code paths of `Simulator::step`
//! (AOTC / RATC / blended, sideslip hold, slewing, calm / steady / gusty wind, lines,
//! fillets, orbits), each flown twice (recording every step and every 7th).
//!
//! FNV-1a is written out below (offset basis 0xcbf29ce484222325, prime 0x100000001b3, over
//! little-endian bytes), so the value does not depend on the Rust version,.
//! The flights and the hash are in `support/fingerprint_flights.rs` (the example
//! `closed_loop_fingerprint` flies the same set).
//!
//! WHEN THE PHYSICS CHANGES ON PURPOSE (a model fix, a new kernel that changes bits), update
//! `EXPECTED_TOTAL` in the same commit and give the reason in the commit message. A change
//! that is meant to keep every bit (refactors, optimisations) must leave it as it is.

mod support;

use support::fingerprint_flights::{Fnv1a64, cases, hash_history};

/// The fingerprint of the flights below. History of deliberate changes:
/// - 0xa59f_16ff_4910_1c13: introduced (branch hardpy, on main d1885ae);
/// - 0xf2b2_56bf_23f0_f524: the start state is trimmed for the steady wind (crabbed into
///   it, no initial sideslip; branch hardcore), which changes every flight in steady wind;
/// - 0xeff4_19e0_5a3a_5742: exp, atan2 and asin of the dynamics step computed by the
///   polynomial kernels of `wingslevel::math` (within 1-2 ulp of libm; branch lanes), the
///   same in the scalar and batched paths;
/// - 0xd4a7_cd01_b449_7707: the closed loop's own per-step libm calls replaced by the same
///   kernels (Euler angles and course of the state, the orbit and line followers' arc
///   tangents, the gusts' decay `e^{-h}`; the u-gust noise variance taken from the
///   second-order series when `h_u = h_v`; the orbit distance `sqrt(dn^2 + de^2)` instead of
///   `hypot`): trajectories move by at most 1.5e-12 m over 150 s flights;
/// - 0xae90_c481_b413_e62d: the kernels' polynomials evaluated by Estrin's scheme instead of
///   Horner's (`math::poly`; a shorter dependency chain, the same error bounds):
///   positions move by at most 6.5e-13 m over 150 s flights (calm, steady wind, gusts).
const EXPECTED_TOTAL: u64 = 0xae90_c481_b413_e62d;

#[test]
fn fnv1a_matches_the_published_test_vectors() {
    // from the FNV reference (draft-eastlake-fnv): "" and "a"
    let h = Fnv1a64::new();
    assert_eq!(h.finish(), 0xcbf2_9ce4_8422_2325);
    let mut h = Fnv1a64::new();
    h.write_bytes(b"a");
    assert_eq!(h.finish(), 0xaf63_dc4c_8601_ec8c);
    let mut h = Fnv1a64::new();
    h.write_bytes(b"foobar");
    assert_eq!(h.finish(), 0x8594_4171_f739_67e8);
}

#[test]
fn closed_loop_fingerprint_is_unchanged() {
    let cases = cases();
    let mut total = Fnv1a64::new();
    let mut report = String::new();
    for (name, mut s, dur) in cases {
        let mut hs = Fnv1a64::new();
        for rec in [1usize, 7] {
            s.reset(5, None).unwrap();
            let (h, _) = s.run(dur, true, rec).unwrap();
            hash_history(&h, &mut hs);
            hash_history(&h, &mut total);
        }
        report.push_str(&format!("{name:24} {:016x}\n", hs.finish()));
    }
    assert_eq!(
        total.finish(),
        EXPECTED_TOTAL,
        "closed-loop fingerprint changed (got {:#018x}); per flight:\n{report}\
         if the physics changed on purpose, update EXPECTED_TOTAL in the same commit and say why",
        total.finish()
    );
}

/// The closed loop gives the same bits on every instruction-set level this processor has
/// (forced in turn), flown alone and in lock-step groups: the fingerprint's flights, two
/// of them also on the `vn200` sensors and the estimator, 30 s each, every 7th step
/// recorded. (Its own test binary, as every test of this file: forcing the level is
/// process-wide, and the other test here holds whatever level it finds to the same bits.)
#[test]
fn closed_loop_flights_are_bit_identical_on_every_isa_level() {
    use wingslevel::lane::isa::{self, Isa};
    use wingslevel::sensors::SensorSuite;
    use wingslevel::sim::{Simulator, run_batch};
    let fleet = || {
        let mut sims: Vec<Simulator> = cases().into_iter().map(|(_, s, _)| s).collect();
        let suite = SensorSuite::preset("vn200").unwrap();
        for s in &mut sims[1..3] {
            s.set_sensors(suite).unwrap();
        }
        sims
    };
    let mut reference: Option<(&str, u64)> = None;
    for level in Isa::available() {
        isa::set_isa(Some(level)).unwrap();
        let mut alone = Fnv1a64::new();
        for mut s in fleet() {
            s.reset(5, None).unwrap();
            let (h, _) = s.run(30.0, false, 7).unwrap();
            hash_history(&h, &mut alone);
        }
        let mut sims = fleet();
        for s in &mut sims {
            s.reset(5, None).unwrap();
        }
        let mut grouped = Fnv1a64::new();
        for r in run_batch(&mut sims, 30.0, false, 7) {
            hash_history(&r.unwrap().0, &mut grouped);
        }
        let name = level.name();
        assert_eq!(grouped.finish(), alone.finish(), "{name}: groups vs alone");
        match reference {
            None => reference = Some((name, alone.finish())),
            Some((first, bits)) => assert_eq!(alone.finish(), bits, "{name} vs {first}"),
        }
    }
    isa::set_isa(None).unwrap();
    assert!(reference.is_some());
}
