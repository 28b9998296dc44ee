//! Run-time choice of the instruction set for the batched steppers, in the portable build.
//!
//! The batched entry points ([`crate::batch`]), the four-lane RK4 of every
//! closed-loop group (`Dynamics::step4_from`, used by [`crate::sim::group`]) and the RK4
//! of one aircraft ([`crate::Dynamics::step`], [`crate::Dynamics::step_from`]: single
//! flights and open-loop steps) are compiled once per [`Isa`] with `#[target_feature]`
//! over the same generic code ([`crate::lane`]); [`Isa::preferred`] is used unless another
//! level is forced:
//!
//! - [`Isa::Sse2`]: the x86-64 baseline (and the only level elsewhere), [`F4`] lanes in two
//!   128-bit registers;
//! - [`Isa::Avx2`]: [`F4`] lanes in one 256-bit register;
//! - [`Isa::Avx512`]: [`F8`](super::F8) lanes in one 512-bit register (`avx512f`; compiled on stable
//!   Rust; only when forced, as it was measured slower than AVX2: see [`Isa::preferred`]).
//!
//! **Results are bit-identical across levels**: every level performs the same IEEE
//! operations in the same order, and fused multiply-add is never enabled (Rust does not
//! contract `a * b + c` by itself, and no level enables the `fma` feature). Sweeps spread
//! over machines with different processors therefore agree bit for bit. There is no
//! opt-in FMA mode.
//!
//! The level can be forced (for tests, or to compare): by the environment variable
//! `WINGSLEVEL_ISA` = `sse2` | `avx2` | `avx512` | `auto`, read once at the first batched
//! call (an unknown value, or a level the processor lacks, means `auto`, i.e.
//! [`Isa::preferred`]), or by
//! [`set_isa`], which refuses a level the processor lacks (from Python:
//! `wingslevel.set_isa`, with `wingslevel.isa()` and `wingslevel.isa_levels()`).

use crate::error::{Error, Result};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU8, Ordering};

#[allow(unused_imports)] // doc links
use super::F4;

/// An instruction-set level of the batched steppers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Isa {
    /// SSE2, the x86-64 baseline (on other architectures: the portable code).
    Sse2,
    /// AVX2 (256-bit registers).
    Avx2,
    /// AVX-512F (512-bit registers, eight lanes).
    Avx512,
}

impl Isa {
    /// Every level, lowest first.
    pub const ALL: [Isa; 3] = [Isa::Sse2, Isa::Avx2, Isa::Avx512];

    /// The name used by `WINGSLEVEL_ISA`.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Sse2 => "sse2",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    /// Whether this processor can run the level.
    pub fn is_available(self) -> bool {
        match self {
            Isa::Sse2 => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The levels this processor can run, lowest first.
    pub fn available() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.is_available()).collect()
    }

    /// The highest level this processor can run (not always the fastest: see
    /// [`Isa::preferred`]).
    pub fn best() -> Isa {
        *Isa::available().last().unwrap_or(&Isa::Sse2)
    }

    /// The level used when none is forced: AVX2 where the processor has it, else SSE2.
    ///
    /// AVX-512 is never chosen by itself, because it is not faster than AVX2 where it was
    /// measured: an Intel Xeon (family 6, model 85, Skylake-SP) at 2.0 GHz, AVX-512
    /// F/DQ/CD/BW/VL, one thread, `examples/open_loop_isa`, fat-LTO build, 4,096 aircraft,
    /// two alternated runs: SSE2 824-902 ns, AVX2 462-470 ns, AVX-512 547-554 ns per
    /// aircraft-step. (Before [`crate::lane::component_loop_fence`] the compiler moved the
    /// lanes of RK4's component loops with gathers and scatters and AVX-512 took
    /// 1,044-1,115 ns in the same runs; two later runs: AVX2 433-439, AVX-512 434-534
    /// ns.) The level stays selectable
    /// (`WINGSLEVEL_ISA=avx512`, [`set_isa`]) and bit-identical to the others.
    pub fn preferred() -> Isa {
        if Isa::Avx2.is_available() {
            Isa::Avx2
        } else {
            Isa::Sse2
        }
    }

    fn from_name(s: &str) -> Option<Isa> {
        Isa::ALL
            .into_iter()
            .find(|i| i.name() == s.trim().to_ascii_lowercase())
    }

    /// The level named `name` (as [`Isa::name`], any case; `argument` names it in the
    /// error), whether or not this processor has it; an error listing the names otherwise.
    pub fn parse(argument: &str, name: &str) -> Result<Isa> {
        Isa::from_name(name).ok_or_else(|| {
            Error::argument(
                argument,
                format!("{name:?}"),
                &format!(
                    "one of {}",
                    Isa::ALL
                        .iter()
                        .map(|i| format!("{:?}", i.name()))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })
    }
}

/// 0: not chosen by [`set_isa`]; else 1 + the index in [`Isa::ALL`].
static FORCED: AtomicU8 = AtomicU8::new(0);

/// The level from `WINGSLEVEL_ISA` (or [`Isa::preferred`]), decided once.
fn from_env() -> Isa {
    static ENV: OnceLock<Isa> = OnceLock::new();
    *ENV.get_or_init(|| {
        std::env::var("WINGSLEVEL_ISA")
            .ok()
            .and_then(|s| Isa::from_name(&s))
            .filter(|i| i.is_available())
            .unwrap_or_else(Isa::preferred)
    })
}

/// Why `WINGSLEVEL_ISA` is not honoured, if it is set to something other than `auto` that
/// names no level, or a level this processor lacks (the preferred level is then used, as
/// [`active`] does); `None` when it is unset, `auto` or honoured.
pub fn env_problem() -> Option<String> {
    let raw = std::env::var("WINGSLEVEL_ISA").ok()?;
    if raw.trim().eq_ignore_ascii_case("auto") {
        return None;
    }
    let names = |levels: &[Isa]| {
        levels
            .iter()
            .map(|i| i.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let why = match Isa::from_name(&raw) {
        None => format!("is not one of {} or auto", names(&Isa::ALL)),
        Some(i) if !i.is_available() => {
            format!(
                "is a level this processor lacks (it has {})",
                names(&Isa::available())
            )
        }
        Some(_) => return None,
    };
    Some(format!(
        "WINGSLEVEL_ISA='{raw}' {why}; the preferred level ({}) is used",
        Isa::preferred().name()
    ))
}

/// The level the batched steppers use now: the one given to [`set_isa`], else the one of
/// `WINGSLEVEL_ISA`, else [`Isa::preferred`].
pub fn active() -> Isa {
    match FORCED.load(Ordering::Relaxed) {
        0 => from_env(),
        k => Isa::ALL[usize::from(k - 1)],
    }
}

/// Force the level of the batched steppers for the whole process (`None`: back to
/// `WINGSLEVEL_ISA` or [`Isa::preferred`]). A level the processor lacks is refused. Results do not
/// depend on it (see the module docs), only the speed does.
pub fn set_isa(isa: Option<Isa>) -> Result<()> {
    let k = match isa {
        None => 0,
        Some(i) if i.is_available() => 1 + Isa::ALL.iter().position(|&a| a == i).unwrap_or(0) as u8,
        Some(i) => {
            return Err(Error::argument(
                "isa",
                i.name(),
                &format!(
                    "a level this processor has ({})",
                    Isa::available()
                        .iter()
                        .map(|i| i.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    };
    FORCED.store(k, Ordering::Relaxed);
    Ok(())
}

/// `$body` (over the named arguments, each given its type and the variable it takes) compiled for AVX2
/// when `$isa` asks for it and the processor has it (four [`F4`] lanes in one register),
/// else for the SSE2 baseline: the run-time dispatch of the closed loop's lane code (the
/// group's RK4, gusts, air data and step end). Both copies make the same IEEE operations
/// in the same order, so the result does not depend on the level. The body should call
/// `#[inline(always)]` functions, so that they are compiled into each copy.
///
/// ```ignore
/// on_level!(isa, |x: &[F4; 13] = x, w: &V3 = wind| -> Air4 { air_lanes(x, w) })
/// ```
macro_rules! on_level {
    ($isa:expr, |$($arg:ident: $ty:ty = $val:ident),+ $(,)?| -> $ret:ty $body:block) => {{
        #[inline(always)]
        fn here($($arg: $ty),+) -> $ret $body
        // The body written into each copy (a call of `here` cost an extra copy of the
        // result, 19 instructions per step end of one aircraft).
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn avx2($($arg: $ty),+) -> $ret $body
        /// Never called: no processor of this architecture has the AVX2 level.
        #[cfg(not(target_arch = "x86_64"))]
        unsafe fn avx2($($arg: $ty),+) -> $ret {
            here($($arg),+)
        }
        let isa: $crate::lane::isa::Isa = $isa;
        if isa >= $crate::lane::isa::Isa::Avx2 && $crate::lane::isa::Isa::Avx2.is_available() {
            // SAFETY: the processor has AVX2 (checked just above).
            unsafe { avx2($($val),+) }
        } else {
            here($($val),+)
        }
    }};
}
pub(crate) use on_level;

#[cfg(test)]
mod tests {
    use super::Isa;

    #[test]
    fn levels_are_parsed_by_name_in_any_case_and_unknown_names_are_refused() {
        for i in Isa::ALL {
            assert_eq!(Isa::parse("isa", i.name()).unwrap(), i);
            assert_eq!(Isa::parse("isa", &i.name().to_uppercase()).unwrap(), i);
        }
        let e = Isa::parse("level", "neon").unwrap_err().to_string();
        assert!(
            e.contains("level") && e.contains("neon") && e.contains("\"avx2\""),
            "{e}"
        );
    }

    #[test]
    fn the_preferred_level_is_avx2_where_available_and_never_avx512() {
        let p = Isa::preferred();
        assert!(p.is_available());
        assert_ne!(p, Isa::Avx512);
        assert_eq!(Isa::Avx2.is_available(), p == Isa::Avx2);
        assert!(Isa::best() >= p);
    }
}
