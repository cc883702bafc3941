//! Run-time choice of the CPU's vector unit for the hot loops: the same generic code is compiled
//! three times (AVX-512, AVX2 + FMA, and the baseline) and the widest the CPU supports runs. Users
//! need no `target-cpu=native`. This is the only module with `unsafe` code.
//!
//! Invariant: every path computes the same function to within rounding; only the instruction
//! selection differs. The shading kernel's paths differ in their last bits, well inside
//! [`crate::kernel::KERNEL_TOLERANCE`]: the baseline rounds multiply-adds twice, AVX2 fuses them,
//! and AVX-512 also takes reciprocal square roots and reciprocals from refined estimates
//! (`Avx512Recip`) instead of the divider. On one CPU the path, and so every bit of the
//! output, is the same whatever the thread count.
#![allow(unsafe_code)]

use crate::kernel::{Chunk, ChunkView, Exact, Job, LANES, MIN_LEN2, Recip};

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
        $(#[$m])*
        $vis fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
                unsafe fn avx512($($arg: $ty),*) {
                    $kernel($($arg),*)
                }
                #[target_feature(enable = "avx2,fma")]
                unsafe fn avx2($($arg: $ty),*) {
                    $kernel($($arg),*)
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
            $kernel($($arg),*)
        }
    };
}

/// [`crate::kernel::shade`] compiled for the widest vector unit available. The AVX-512 copy
/// takes N's and V's reciprocal lengths from the 14-bit estimates refined by a Newton step
/// ([`Avx512Recip`]); the AVX2 and baseline copies divide ([`Exact`]).
pub(crate) fn shade_kernel(job: Job<'_>) {
    use crate::kernel::shade_generic;
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
        unsafe fn avx512(job: Job<'_>) {
            // SAFETY: this function is called only after `level()` detected avx512f.
            let r = unsafe { Avx512Recip::new_unchecked() };
            shade_generic::<true, _>(r, job)
        }
        #[target_feature(enable = "avx2,fma")]
        unsafe fn avx2(job: Job<'_>) {
            shade_generic::<true, _>(Exact::<true>, job)
        }
        match level() {
            // SAFETY: `level()` returns Avx512 only after detecting avx512f, avx512vl, avx2 and
            // fma: exactly the features `avx512` enables.
            Level::Avx512 => return unsafe { avx512(job) },
            // SAFETY: `level()` returns Avx2 only after detecting avx2 and fma.
            Level::Avx2 => return unsafe { avx2(job) },
            Level::Baseline => {}
        }
    }
    shade_generic::<false, _>(Exact::<false>, job)
}

/// Reciprocal square roots from AVX-512's `vrsqrt14ps` (relative error < 2^−14) refined by one
/// Newton step (error ~2^−27 before rounding: 1–2 ulp in f32, as accurate as a square root and
/// a division, at a fraction of the divider's throughput). A value of this type exists only
/// where AVX-512F was detected: it is the proof that the intrinsics may run.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx512Recip(());

#[cfg(target_arch = "x86_64")]
impl Avx512Recip {
    /// # Safety
    /// The CPU must support AVX-512F.
    unsafe fn new_unchecked() -> Self {
        Self(())
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    //! Whole-register AVX-512 steps. Written as lane loops, small steps like these were at
    //! times left scalar by the auto-vectoriser (measured: the m = 1 kernel at 40 % speed).
    //! Every function here requires AVX-512F: callers hold an [`super::Avx512Recip`].
    use std::arch::x86_64::*;

    /// `[f32; 16]` ↔ `__m512`: same size, any bits valid in both. By value, not through
    /// pointers: taking an array's address would keep it out of registers.
    #[inline(always)]
    pub(super) fn load(a: [f32; 16]) -> __m512 {
        // SAFETY: see above.
        unsafe { std::mem::transmute(a) }
    }

    #[inline(always)]
    pub(super) fn store(v: __m512) -> [f32; 16] {
        // SAFETY: see `load`.
        unsafe { std::mem::transmute(v) }
    }

    /// x² + y² + z² as [`crate::kernel`]'s `dot3::<true>` rounds it.
    ///
    /// # Safety
    /// AVX-512F.
    #[inline(always)]
    pub(super) unsafe fn len2(v: [__m512; 3]) -> __m512 {
        unsafe {
            _mm512_fmadd_ps(
                v[2],
                v[2],
                _mm512_fmadd_ps(v[1], v[1], _mm512_mul_ps(v[0], v[0])),
            )
        }
    }

    /// 1/√x for x ≥ `MIN_LEN2` (finite or +∞ → 0): the estimate, then
    /// y = r (3 − x r²) / 2 with x·r first, so no intermediate is denormal for x near f32::MAX.
    ///
    /// # Safety
    /// AVX-512F.
    #[inline(always)]
    pub(super) unsafe fn rsqrt(x: __m512) -> __m512 {
        unsafe {
            let r = _mm512_rsqrt14_ps(x);
            let hr = _mm512_mul_ps(_mm512_mul_ps(x, _mm512_set1_ps(0.5)), r);
            let y = _mm512_mul_ps(r, _mm512_fnmadd_ps(hr, r, _mm512_set1_ps(1.5)));
            let inf = _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(x, _mm512_set1_ps(f32::INFINITY));
            _mm512_mask_mov_ps(y, inf, _mm512_setzero_ps())
        }
    }

    /// The vectors d = `point` − p of a chunk's positions `p`, with |d|² and the reciprocal
    /// length 1/√max(|d|², `MIN_LEN2`): V (toward the eye) and L (toward a point light).
    ///
    /// # Safety
    /// AVX-512F.
    #[inline(always)]
    pub(super) unsafe fn toward(
        point: [f32; 3],
        p: &[[f32; 16]; 3],
    ) -> ([__m512; 3], __m512, __m512) {
        unsafe {
            let d: [__m512; 3] =
                std::array::from_fn(|c| _mm512_sub_ps(_mm512_set1_ps(point[c]), load(p[c])));
            let d2 = len2(d);
            let inv = rsqrt(_mm512_max_ps(d2, _mm512_set1_ps(crate::kernel::MIN_LEN2)));
            (d, d2, inv)
        }
    }

    /// Where the refined `vrcp14ps` estimate is accurate: the estimate and its Newton step stay
    /// normal (1/x does not overflow, no product is denormal). Other lanes divide.
    const RCP_SAFE: (f32, f32) = (1.0e-37, 1.0e37);

    /// 1/x: the estimate, then y = r + r (1 − x r); lanes with |x| outside [`RCP_SAFE`]
    /// (zero, infinite, NaN, huge, tiny) are divided, so every lane is 1/x to 1–2 ulp.
    ///
    /// # Safety
    /// AVX-512F.
    #[inline(always)]
    pub(super) unsafe fn rcp(x: __m512) -> __m512 {
        unsafe {
            let r = _mm512_rcp14_ps(x);
            let y = _mm512_fmadd_ps(r, _mm512_fnmadd_ps(x, r, _mm512_set1_ps(1.0)), r);
            let ax = _mm512_abs_ps(x);
            let inside = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(ax, _mm512_set1_ps(RCP_SAFE.0))
                & _mm512_cmp_ps_mask::<_CMP_LE_OQ>(ax, _mm512_set1_ps(RCP_SAFE.1));
            if inside == u16::MAX {
                y
            } else {
                _mm512_mask_div_ps(y, !inside, _mm512_set1_ps(1.0), x)
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl Recip for Avx512Recip {
    #[inline(always)]
    fn unit_nv(self, ch: &mut Chunk, view: ChunkView) {
        use avx512::{len2, load, rsqrt, store, toward};
        use std::arch::x86_64::*;
        // SAFETY: `self` exists only where AVX-512F was detected (see `new_unchecked`).
        unsafe {
            let min = _mm512_set1_ps(MIN_LEN2);
            let n = ch.n.map(load);
            let l2 = len2(n);
            let ok = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(l2, min);
            let inv = rsqrt(_mm512_max_ps(l2, min));
            for c in 0..3 {
                let unit = _mm512_mul_ps(n[c], inv);
                ch.n[c] = store(_mm512_mask_mov_ps(
                    _mm512_set1_ps(view.fallback[c]),
                    ok,
                    unit,
                ));
            }
            match view.v_at_infinity {
                Some(v) => ch.v = v.map(|x| [x; LANES]),
                None => {
                    let (d, _, inv) = toward(view.eye, &ch.p);
                    for c in 0..3 {
                        ch.v[c] = store(_mm512_mul_ps(d[c], inv));
                    }
                }
            }
        }
    }
    #[inline(always)]
    fn to_light(
        self,
        k: &crate::kernel::K,
        p: &[[f32; LANES]; 3],
    ) -> ([[f32; LANES]; 3], [f32; LANES]) {
        use avx512::{rcp, store, toward};
        use std::arch::x86_64::*;
        // SAFETY: `self` exists only where AVX-512F was detected (see `new_unchecked`).
        unsafe {
            let (dv, d2, inv) = toward(k.pos.to_array(), p);
            // d = d2/√d2 (to 1–2 ulp); below MIN_LEN2 it comes out smaller than √d2, which
            // does not matter: a point within 1e−15 of a light is at the light.
            let d = _mm512_mul_ps(d2, inv);
            let [c1, c2, c3] = k.c.map(|c| _mm512_set1_ps(c));
            let att_max = _mm512_set1_ps(if k.clamp { 1.0 } else { f32::INFINITY });
            let a = _mm512_min_ps(
                rcp(_mm512_fmadd_ps(c3, d2, _mm512_fmadd_ps(c2, d, c1))),
                att_max,
            );
            // As in `Light::l_and_att`: an overflowing distance contributes nothing.
            let finite = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(d2, _mm512_set1_ps(f32::INFINITY));
            let att = store(_mm512_maskz_mov_ps(finite, a));
            (dv.map(|v| store(_mm512_mul_ps(v, inv))), att)
        }
    }
}

multiversion! {
    /// [`crate::render`]'s per-tile visibility and shading compiled for the widest vector unit.
    pub(crate) fn draw_tile => crate::render::draw_tile_generic, (
        frame: &crate::render::Frame<'_>,
        tile: &mut crate::render::Tile<'_>,
        scratch: &mut crate::render::Scratch,
    )
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::avx512;

    /// Relative error allowed of the refined estimates: one Newton step from a 2^−14 estimate
    /// leaves ~2^−27 in exact arithmetic, plus the step's three roundings (≤ 1.5 ulp).
    const RECIP_REL_TOL: f64 = 3.0 * f32::EPSILON as f64;

    #[target_feature(enable = "avx512f")]
    fn rsqrt16(x: [f32; 16]) -> [f32; 16] {
        // SAFETY: this function has AVX-512F enabled, and runs only where it was detected.
        unsafe { avx512::store(avx512::rsqrt(avx512::load(x))) }
    }

    #[target_feature(enable = "avx512f")]
    fn rcp16(x: [f32; 16]) -> [f32; 16] {
        // SAFETY: as in `rsqrt16`.
        unsafe { avx512::store(avx512::rcp(avx512::load(x))) }
    }

    /// Every 16 of `xs` (the last chunk padded with 1) through `f`, which needs AVX-512F.
    fn lanes(xs: &[f32], f: unsafe fn([f32; 16]) -> [f32; 16]) -> Vec<f32> {
        xs.chunks(16)
            .flat_map(|c| {
                let mut a = [1.0f32; 16];
                a[..c.len()].copy_from_slice(c);
                // SAFETY: the callers run this only after detecting AVX-512F.
                let y = unsafe { f(a) };
                y[..c.len()].to_vec()
            })
            .collect()
    }

    /// Magnitudes from `lo` (a normal float) to f32::MAX, 64 per octave, with both signs.
    fn sweep(lo: f32) -> Vec<f32> {
        let mut xs = vec![];
        let mut x = lo;
        while x.is_finite() {
            xs.extend([x, -x]);
            x *= 2f32.powf(1.0 / 64.0);
        }
        xs.push(f32::MAX);
        xs
    }

    #[test]
    fn analytic_refined_rsqrt_and_rcp_match_division() {
        if !(std::arch::is_x86_feature_detected!("avx512f")) {
            eprintln!("no AVX-512F on this CPU: the AVX-512 reciprocals are not used here");
            return;
        }
        let rel = |got: f32, want: f64| ((f64::from(got) - want) / want).abs();
        // rsqrt: its callers pass x ≥ MIN_LEN2.
        let xs: Vec<f32> = sweep(crate::kernel::MIN_LEN2)
            .into_iter()
            .filter(|&x| x > 0.0)
            .collect();
        let mut worst = 0.0f64;
        for (&x, y) in xs.iter().zip(lanes(&xs, rsqrt16)) {
            let e = rel(y, 1.0 / f64::from(x).sqrt());
            assert!(e <= RECIP_REL_TOL, "rsqrt({x:e}) = {y:e}, rel. error {e:e}");
            worst = worst.max(e);
        }
        eprintln!(
            "rsqrt: worst relative error {worst:.2e} over {} inputs",
            xs.len()
        );
        assert_eq!(lanes(&[f32::INFINITY], rsqrt16), [0.0]);
        // rcp: any input, including the ones it divides for.
        let mut xs = sweep(f32::MIN_POSITIVE);
        let denormals = [1, 2, 3, 1000, 0x7f_ffff].map(f32::from_bits);
        xs.extend(denormals.iter().flat_map(|&x| [x, -x]));
        xs.extend([0.0, -0.0, f32::INFINITY, f32::NEG_INFINITY]);
        worst = 0.0;
        for (&x, y) in xs.iter().zip(lanes(&xs, rcp16)) {
            let want = 1.0 / f64::from(x);
            if want.abs() > f64::from(f32::MAX) || want == 0.0 {
                assert_eq!(y, 1.0 / x, "rcp({x:e})");
            } else {
                let e = rel(y, want);
                // Results in f32's denormal range carry an absolute, not relative, rounding.
                let tol = RECIP_REL_TOL.max(f64::from(f32::from_bits(1)) / want.abs());
                assert!(e <= tol, "rcp({x:e}) = {y:e}, rel. error {e:e}");
                worst = worst.max(e.min(RECIP_REL_TOL));
            }
        }
        eprintln!(
            "rcp: worst relative error {worst:.2e} over {} inputs",
            xs.len()
        );
        assert!(lanes(&[f32::NAN], rcp16)[0].is_nan());
    }
}
