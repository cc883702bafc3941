//! The CPU's vector units: detection, and the run-time choice among copies of the hot loops
//! compiled three times (AVX-512, AVX2 and the baseline) by `dispatch`. Users need no
//! `target-cpu=native`. This is the only module with `unsafe` code, and it depends on nothing
//! else in the crate.
//!
//! Invariant: every copy computes the same IEEE operations in the same order, so every path
//! gives the same bits. The copies differ only in register width: no copy fuses multiply-adds
//! (Rust never contracts `a * b + c`, and the kernels call no `mul_add`), square roots and
//! divisions are the exact instructions everywhere (no estimates), `f32::min`/`max` keep their
//! IEEE minNum/maxNum meaning on every target, and the kernels call no libm function. Other
//! architectures compile the same generic code once (the baseline copy).
#![allow(unsafe_code)]

use std::sync::atomic::{AtomicU8, Ordering};

/// Which compiled copy of the hot loops a render asks for (`RenderOptions::simd`).
/// Every path gives the same bits; they differ only in speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SimdPath {
    /// The process default: the widest path this CPU has, unless the program lowered it with
    /// [`set_default_path`]. The default.
    #[default]
    Widest,
    /// AVX-512F/VL (16 lanes per register). An error where the CPU lacks it.
    Avx512,
    /// AVX2 (8 lanes). An error where the CPU lacks it.
    Avx2,
    /// The compile-time baseline (SSE2 on x86-64; the only path elsewhere). Always available.
    Baseline,
}

impl SimdPath {
    /// The concrete paths (not [`SimdPath::Widest`]) this CPU can run, widest first.
    pub fn available() -> Vec<SimdPath> {
        [SimdPath::Avx512, SimdPath::Avx2, SimdPath::Baseline]
            .into_iter()
            .filter(|&p| Isa::new(p).is_some())
            .collect()
    }

    /// The lower-case name used by `SHADELAB_SIMD` and in messages.
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Widest => "widest",
            SimdPath::Avx512 => "avx512",
            SimdPath::Avx2 => "avx2",
            SimdPath::Baseline => "baseline",
        }
    }
}

impl std::fmt::Display for SimdPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What [`SimdPath::Widest`] means in this process: 0 = the widest detected, else the
/// [`Level`] code of a lower cap. Set by the program (the CLI maps `SHADELAB_SIMD` onto it), so
/// renders that start from `RenderOptions::DEFAULT` deep inside a library follow it.
static DEFAULT_CAP: AtomicU8 = AtomicU8::new(0);

/// Make [`SimdPath::Widest`] mean `path` (if this CPU has it) for every later render in this
/// process; `SimdPath::Widest` restores the widest detected. Returns `None` (and changes nothing)
/// when the CPU lacks `path`. Output bits do not depend on the path, only speed does.
pub fn set_default_path(path: SimdPath) -> Option<()> {
    let code = match path {
        SimdPath::Widest => 0,
        p => Isa::new(p)?.0 as u8,
    };
    DEFAULT_CAP.store(code, Ordering::Relaxed);
    Some(())
}

/// A concrete code path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Level {
    Avx512 = 1,
    Avx2 = 2,
    Baseline = 3,
}

/// A code path this CPU supports: a value exists only after its target features were detected,
/// which is what makes calling the feature-enabled copies sound (other crates get one from
/// [`Isa::new`] only, and hand it to [`dispatch`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Isa(Level);

impl Isa {
    /// `path` resolved on this CPU: `None` if it lacks the path's features.
    pub fn new(path: SimdPath) -> Option<Self> {
        match path {
            SimdPath::Widest => Some(match DEFAULT_CAP.load(Ordering::Relaxed) {
                1 => Isa(Level::Avx512),
                2 => Isa(Level::Avx2),
                3 => Isa(Level::Baseline),
                _ => Self::widest(),
            }),
            SimdPath::Avx512 => has_avx512().then_some(Isa(Level::Avx512)),
            SimdPath::Avx2 => has_avx2().then_some(Isa(Level::Avx2)),
            SimdPath::Baseline => Some(Isa(Level::Baseline)),
        }
    }

    /// The widest path detected.
    fn widest() -> Self {
        if has_avx512() {
            Isa(Level::Avx512)
        } else if has_avx2() {
            Isa(Level::Avx2)
        } else {
            Isa(Level::Baseline)
        }
    }
}

fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && has_avx2()
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// A hot loop compiled once per vector unit by [`dispatch`]: `run` must be `#[inline(always)]`
/// so that each feature-enabled copy of the caller inlines it (a closure would not do: it is
/// compiled for the baseline unless the optimiser happens to inline it into the feature-enabled
/// frame). Another crate's loop may implement it too, to be compiled per vector unit by the
/// same rules (the invariant above: the same IEEE operations in the same order on every path).
pub trait Multiversioned {
    /// What the loop returns.
    type Output;
    /// The loop body.
    fn run(self) -> Self::Output;
}

/// `k.run()` compiled for the vector unit `isa`. No copy enables `fma`: the copies must round
/// alike.
#[inline]
pub fn dispatch<K: Multiversioned>(isa: Isa, k: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f,avx512vl,avx2")]
        unsafe fn avx512<K: Multiversioned>(k: K) -> K::Output {
            k.run()
        }
        #[target_feature(enable = "avx2")]
        unsafe fn avx2<K: Multiversioned>(k: K) -> K::Output {
            k.run()
        }
        match isa.0 {
            // SAFETY: an `Isa(Avx512)` exists only after detecting avx512f, avx512vl and avx2:
            // exactly the features `avx512` enables.
            Level::Avx512 => return unsafe { avx512(k) },
            // SAFETY: an `Isa(Avx2)` exists only after detecting avx2.
            Level::Avx2 => return unsafe { avx2(k) },
            Level::Baseline => {}
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = isa;
    k.run()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baseline_is_always_available_and_widest_resolves() {
        assert!(SimdPath::available().contains(&SimdPath::Baseline));
        assert!(Isa::new(SimdPath::Widest).is_some());
        assert_eq!(Isa::new(SimdPath::Baseline), Some(Isa(Level::Baseline)));
    }
}
