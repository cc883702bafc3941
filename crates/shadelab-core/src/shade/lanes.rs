//! Lane maths of the shading kernel: multiply-adds and dot products that round alike on every
//! code path, x^n by repeated squaring, and 2^x / log2 x by minimax polynomials.

use super::LANES;

/// `a·b + c` with two roundings (a multiply, then an add) on every path: no path fuses them
/// (see [`crate::arch`]). Not `f32::mul_add`, which rounds once.
#[inline(always)]
pub(super) fn madd(a: f32, b: f32, c: f32) -> f32 {
    a * b + c
}

/// `a₀b₀ + a₁b₁ + a₂b₂`, each product rounded, then summed left to right (no fused steps on any
/// path: see [`crate::arch`]).
#[inline(always)]
pub(super) fn dot3(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[2] * b[2] + (a[1] * b[1] + a[0] * b[0])
}

/// 1.5·2^23: adding it to |x| < 2^22 leaves x rounded to the nearest integer (ties to even) in
/// the low mantissa bits, so rounding and the float → int step need no conversion instruction
/// (Rust's saturating `as i32` does not vectorise: it compiled to a scalar loop over the lanes).
const ROUND_SHIFT: f32 = 12_582_912.0;

/// 2^x for x ≤ 0, via round-to-nearest and a degree-5 minimax polynomial for 2^f on
/// [−0.5, 0.5] (relative error 7.5e-8 in exact arithmetic, 2.4e-7 evaluated in f32; fitted by
/// iteratively reweighted least squares on 4000 Chebyshev nodes). Results below 2^−125 are
/// flushed to 0: denormal results would make every later multiply take a slow microcode path
/// (measured: the m = 1 kernel ran ~5× slower on highlight-free pixels).
#[inline(always)]
pub(super) fn exp2_neg(x: f32) -> f32 {
    let tiny = x < -125.0;
    let x = x.max(-125.0);
    let t = x + ROUND_SHIFT;
    let i = t - ROUND_SHIFT;
    let f = x - i;
    let mut p = 0.001_327_647_1;
    for c in [
        0.009_675_542,
        0.055_507_13,
        0.240_221_2,
        0.693_146_94,
        1.000_000_1,
    ] {
        p = madd(p, f, c);
    }
    // The integer i ∈ [−125, 0] sits in the low bits of t; 2^i is built from it directly.
    let k = (t.to_bits() as i32).wrapping_sub(ROUND_SHIFT.to_bits() as i32);
    let scale = f32::from_bits(((k + 127) as u32) << 23);
    if tiny { 0.0 } else { p * scale }
}

/// log2(x) for x > 0 (normal floats): exponent from the bits, mantissa m mapped into [√½, √2),
/// s = (m − 1)/(m + 1) and log2 m = s·P(s²) with P a 4-term minimax polynomial (absolute error
/// 3.4e-10 on |s| ≤ 0.172, fitted as for [`exp2_neg`]).
#[inline(always)]
pub(super) fn log2_pos(x: f32) -> f32 {
    let bits = x.to_bits();
    let mut e = ((bits >> 23) & 0xff) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    // Branch-free: if m > √2, halve it and bump the exponent.
    let big = m > std::f32::consts::SQRT_2;
    m = if big { m * 0.5 } else { m };
    e += big as i32;
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let mut series = 0.431_748_3;
    for c in [0.576_713_86, 0.961_798_85, 2.885_39] {
        series = madd(series, s2, c);
    }
    madd(s, series, e as f32)
}

/// x^n for x > 0, and 0 for x ≤ 0 (the model's guarded power), through 2^(n log2 x).
#[inline(always)]
pub(super) fn pow_guarded(x: f32, n: f32) -> f32 {
    // x > 1 happens only through rounding of unit vectors: the exponent is clamped to ≤ 0 there.
    if x > 0.0 {
        exp2_neg((n * log2_pos(x.max(f32::MIN_POSITIVE))).min(0.0))
    } else {
        0.0
    }
}

/// Largest exponent raised by repeated squaring ([`pow_lanes`]); larger or fractional exponents
/// go through [`pow_guarded`]. At 256, squaring costs at most 8 squarings and 8 products per lane
/// against ~12 multiply-adds and a division, and its relative error stays below ~n ulp.
const MAX_SQUARING_EXPONENT: f32 = 256.0;

/// `n` as the exponent of [`pow_lanes`]'s repeated squaring, if it is a whole number in
/// 1..=[`MAX_SQUARING_EXPONENT`].
pub(super) fn squaring_exponent(n: f32) -> Option<u32> {
    ((1.0..=MAX_SQUARING_EXPONENT).contains(&n) && n.fract() == 0.0).then_some(n as u32)
}

/// Specular contributions x^n below this are dropped (set to exactly 0) by the kernel: 2^−24 is
/// under half an ulp of any colour value ≥ 0.5 and 1/65 000 of an 8-bit step, far inside
/// [`crate::tolerance::KERNEL_TOLERANCE`]. Because the cut is a property of each lane's own x (x < 2^(−24/n), see
/// [`spec_cut`]), whole chunks below it may skip the power without the result depending on how
/// pixels are grouped into chunks (and so on the thread count).
const SPEC_FLOOR_LOG2: f64 = -24.0;

/// The specular cosine below which the kernel's specular power is 0: x^n < 2^−24 means
/// x < 2^(−24/n). For n = 0 (x^0 = 1 for x > 0) nothing is cut.
pub(super) fn spec_cut(n: f32) -> f32 {
    if n > 0.0 {
        // libm's pow, not the C library's: the same bits on every CPU (the cut reaches the image).
        libm::pow(2.0, SPEC_FLOOR_LOG2 / f64::from(n)) as f32
    } else {
        0.0
    }
}

/// `min(x, 1)^n` for every lane by repeated squaring (n a positive integer), or through
/// [`pow_guarded`] for other n; lanes whose `keep` is false give 0. Lanes below the cut are
/// replaced by 1 before squaring, so no intermediate is ever denormal (every intermediate is
/// ≥ x^n ≥ 2^−24 for kept lanes).
#[inline(always)]
pub(super) fn pow_lanes(x: &[f32; LANES], keep: &[bool; LANES], s: Surf) -> [f32; LANES] {
    let mut out = [0.0f32; LANES];
    // Lane masks (all ones where kept) and bitwise selects: with `if keep[i]` on the bytes the
    // compiler branched per lane (scalar minss and byte inserts: measured ~3× slower chunks on
    // AVX2). A select by mask gives the bits of the `if`.
    let mask: [u32; LANES] = keep.map(|k| (k as u32).wrapping_neg());
    match s.n_int {
        Some(n) => {
            let mut b = [1.0f32; LANES];
            for i in 0..LANES {
                b[i] = select(mask[i], x[i].min(1.0), 1.0);
            }
            let mut r = [1.0f32; LANES];
            let mut e = n;
            loop {
                if e & 1 == 1 {
                    for i in 0..LANES {
                        r[i] *= b[i];
                    }
                }
                e >>= 1;
                if e == 0 {
                    break;
                }
                for i in 0..LANES {
                    b[i] *= b[i];
                }
            }
            for i in 0..LANES {
                out[i] = select(mask[i], r[i], 0.0);
            }
        }
        None => {
            for i in 0..LANES {
                let p = pow_guarded(x[i], s.n);
                out[i] = if keep[i] { p } else { 0.0 };
            }
        }
    }
    out
}

/// `a` where `mask` is all ones, `b` where it is zero, bit for bit.
#[inline(always)]
pub(super) fn select(mask: u32, a: f32, b: f32) -> f32 {
    f32::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}

/// The material's constants as the light pass needs them.
#[derive(Clone, Copy)]
pub(super) struct Surf {
    pub(super) n: f32,
    /// `n` when it is a whole number in 1..=[`MAX_SQUARING_EXPONENT`].
    pub(super) n_int: Option<u32>,
    /// Specular cosines below this give 0 (see [`spec_cut`]).
    pub(super) x_cut: f32,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative error allowed of x^n by repeated squaring: each squaring doubles the relative
    /// error carried and adds half an ulp, so n = 256 may carry ~256 half-ulps ≈ 1.5e-5.
    const SQUARING_REL_TOL: f32 = 256.0 * f32::EPSILON;

    #[test]
    fn analytic_pow_lanes_matches_powf_above_the_cut() {
        for n in [
            1.0f32, 2.0, 3.0, 10.0, 32.0, 100.0, 255.0, 256.0, 0.5, 20.5, 300.0,
        ] {
            let surf = Surf {
                n,
                n_int: squaring_exponent(n),
                x_cut: spec_cut(n),
            };
            for k in 0..200 {
                let x: [f32; LANES] = std::array::from_fn(|i| (k * LANES + i) as f32 / 3199.0);
                let keep = x.map(|v| v >= surf.x_cut && v > 0.0);
                let got = pow_lanes(&x, &keep, surf);
                for i in 0..LANES {
                    let want = f64::from(x[i]).powf(f64::from(n)).min(1.0);
                    if keep[i] {
                        let rel = ((f64::from(got[i]) - want) / want).abs() as f32;
                        assert!(
                            rel <= SQUARING_REL_TOL,
                            "{}^{n}: {} vs {want}",
                            x[i],
                            got[i]
                        );
                    } else {
                        assert_eq!(got[i], 0.0);
                        assert!(
                            want < 2f64.powf(SPEC_FLOOR_LOG2) * (1.0 + 1e-6),
                            "{}^{n} = {want} cut",
                            x[i]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn pow_matches_powf() {
        let mut worst = 0.0f32;
        for i in 1..=2000 {
            let x = i as f32 / 2000.0;
            for n in [0.5f32, 1.0, 4.0, 10.0, 32.0, 100.0, 200.0] {
                let want = x.powf(n);
                let d = (pow_guarded(x, n) - want).abs();
                worst = worst.max(d);
            }
        }
        assert!(worst < 2e-6, "worst pow error {worst}");
        for (x, n) in [(0.0, 3.0), (-0.5, 3.0)] {
            assert_eq!(pow_guarded(x, n), 0.0);
        }
    }
}
