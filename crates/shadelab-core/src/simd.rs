//! Run-time choice of the CPU's vector unit for the hot loops: the same generic code is compiled
//! three times (AVX-512, AVX2 + FMA, and the baseline) and the widest the CPU supports runs. Users
//! need no `target-cpu=native`. This is the only module with `unsafe` code.
//!
//! Invariant: every path computes the same function; only the instruction selection differs. A
//! kernel may take a separate body for the paths with FMA (AVX-512 and AVX2 then agree bit for
//! bit) and for the baseline (which rounds multiply-adds twice: the last bits may differ, well
//! inside [`crate::kernel::KERNEL_TOLERANCE`]).
#![allow(unsafe_code)]

/// Which code path the multiversioned kernels take on this CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// AVX-512F/VL (16 lanes per register).
    Avx512,
    /// AVX2 with FMA (8 lanes).
    Avx2,
    /// The compile-time baseline (SSE2 on x86-64).
    Baseline,
}

/// The widest supported level, honouring `SHADELAB_SIMD=baseline|avx2|avx512` to force a lower one.
pub fn level() -> Level {
    use std::sync::OnceLock;
    static LEVEL: OnceLock<Level> = OnceLock::new();
    *LEVEL.get_or_init(|| {
        let detected = detect();
        match std::env::var("SHADELAB_SIMD").as_deref() {
            Ok("baseline") => Level::Baseline,
            Ok("avx2") if detected != Level::Baseline => Level::Avx2,
            _ => detected,
        }
    })
}

fn detect() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
        {
            return Level::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return Level::Avx2;
        }
    }
    Level::Baseline
}

/// Generates, for a kernel marked `#[inline(always)]`, a dispatcher that calls a copy of it compiled
/// for the widest vector unit available (a closure would not do: it is compiled for the baseline
/// unless the optimiser happens to inline it into the feature-enabled frame).
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident => $kernel:path, ($($arg:ident: $ty:ty),* $(,)?)) => {
        multiversion! {
            $(#[$m])* $vis fn $name => fma: $kernel, plain: $kernel, ($($arg: $ty),*)
        }
    };
    // `fma` runs on the AVX-512 and AVX2 paths (both have FMA), `plain` on the baseline.
    ($(#[$m:meta])* $vis:vis fn $name:ident => fma: $fma:path, plain: $plain:path,
        ($($arg:ident: $ty:ty),* $(,)?)) => {
        $(#[$m])*
        $vis fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
                unsafe fn avx512($($arg: $ty),*) {
                    $fma($($arg),*)
                }
                #[target_feature(enable = "avx2,fma")]
                unsafe fn avx2($($arg: $ty),*) {
                    $fma($($arg),*)
                }
                match level() {
                    // SAFETY: `level()` returns Avx512 only after detecting avx512f, avx512vl,
                    // avx2 and fma: exactly the features `avx512` enables.
                    Level::Avx512 => return unsafe { avx512($($arg),*) },
                    // SAFETY: `level()` returns Avx2 only after detecting avx2 and fma.
                    Level::Avx2 => return unsafe { avx2($($arg),*) },
                    Level::Baseline => {}
                }
            }
            $plain($($arg),*)
        }
    };
}

multiversion! {
    /// [`crate::kernel::shade`] compiled for the widest vector unit available.
    pub(crate) fn shade_kernel =>
        fma: crate::kernel::shade_generic::<true>,
        plain: crate::kernel::shade_generic::<false>,
        (
        lighting: &crate::Lighting,
        m: &crate::Material,
        viewer: crate::kernel::Viewer,
        g: crate::kernel::GBuf<'_>,
        fallback: glam::Vec3,
        out: crate::kernel::Out<'_>,
    )
}

multiversion! {
    /// [`crate::render`]'s per-tile visibility and shading compiled for the widest vector unit.
    pub(crate) fn draw_tile => crate::render::draw_tile_generic, (
        frame: &crate::render::Frame<'_>,
        tile: &mut crate::render::Tile<'_>,
        scratch: &mut crate::render::Scratch,
    )
}
