//! The per-pixel shading kernel: the illumination model of [`crate::illum`] evaluated over a
//! structure-of-arrays G-buffer (world position and interpolated normal per pixel) in lanes of
//! [`LANES`] floats, branch-free inside the lane loop, with the CPU's widest vector unit chosen at
//! run time (see [`crate::simd`]). Invariants: within [`KERNEL_TOLERANCE`] (max abs) of
//! [`crate::Lighting::shade`] on every pixel; each lane's result depends only on its own inputs,
//! not on the chunking (per-chunk skips only skip work whose result is known per lane); and
//! every code path gives the same bits: multiply-adds round twice (never fused), square roots
//! and divisions are exact, and the powers use only the kernel's own polynomials.
//!
//! Where the time goes (per 16-pixel chunk and light): L and the attenuation (a square root and
//! two divisions), N·L and R·V, then x^n — by repeated
//! squaring when n is a whole number ≤ 256 (the common case), else 2^(n log2 x) with minimax
//! polynomials — skipped for chunks with no lane lit or above the specular floor (2^−24:
//! `SPEC_FLOOR_LOG2`). See benches/README.md for the measured throughput.

use crate::illum::{AttenuationClamp, LightKind, Lighting, Material, Specular};
use crate::simd::{Isa, SimdPath};
use glam::Vec3;

/// Lanes per chunk: 16 f32 = one AVX-512 register, two AVX2 registers.
pub const LANES: usize = 16;

/// Largest difference (absolute, per channel) allowed between this kernel and the exact scalar
/// model: x^n is accurate to ~n ulp relative (≤ 1.5e-5 at n = 256) by squaring and ~1e-6 through
/// the polynomials, contributions below 2^−24 are dropped, and the rest differs by f32 rounding
/// (the order of operations), amplified at most by n·x^(n−1) ≤ 200 in the specular term; 1e-4 is the
/// accuracy the analyzers need (1/255 ≈ 3.9e-3 is one 8-bit step).
pub const KERNEL_TOLERANCE: f32 = 1e-4;

/// A G-buffer slice in structure-of-arrays form. All slices have the same length.
#[derive(Clone, Copy, Debug)]
pub struct GBuf<'a> {
    /// World position x, y, z.
    pub p: [&'a [f32]; 3],
    /// Interpolated (not necessarily unit) normal x, y, z; renormalised by the kernel.
    pub n: [&'a [f32]; 3],
}

/// Output colour channels.
#[derive(Debug)]
pub struct Out<'a> {
    /// Red, green, blue.
    pub c: [&'a mut [f32]; 3],
}

/// The viewer as the kernel needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewer {
    /// Eye position.
    pub eye: Vec3,
    /// Unit view direction (eye toward target).
    pub forward: Vec3,
    /// Viewer at infinity (orthographic): V = −forward everywhere.
    pub at_infinity: bool,
}

impl Viewer {
    /// The viewer of a camera.
    pub fn of(cam: &crate::Camera) -> Self {
        Self {
            eye: cam.eye,
            forward: cam.forward(),
            at_infinity: cam.is_orthographic(),
        }
    }
}

/// Fallback normal where the interpolated normal is too short to normalise (matches
/// [`crate::illum::unit_normal`]'s guard); the renderer passes the facet normal instead.
pub(crate) const MIN_LEN2: f32 = 1e-30;

/// What [`unit_nv`] needs of the viewer and the renderer.
#[derive(Clone, Copy, Debug)]
struct ChunkView {
    /// Eye position.
    eye: [f32; 3],
    /// V everywhere when the viewer is at infinity.
    v_at_infinity: Option<[f32; 3]>,
    /// The normal where the interpolated one cannot be normalised.
    fallback: [f32; 3],
}

/// N ← N/|N| where |N|² > [`MIN_LEN2`], else `view.fallback`; V ← `view.v_at_infinity` if
/// given, else (eye − p)/|eye − p| (|eye − p|² clamped to at least [`MIN_LEN2`]). Exact square
/// roots and divisions, as [`crate::illum::unit_normal`] computes them.
#[inline(always)]
fn unit_nv(ch: &mut Chunk, view: ChunkView) {
    let (eye, fallback) = (view.eye, view.fallback);
    for i in 0..LANES {
        let n = [ch.n[0][i], ch.n[1][i], ch.n[2][i]];
        let l2 = dot3(n, n);
        let ok = l2 > MIN_LEN2;
        let inv = 1.0 / l2.max(MIN_LEN2).sqrt();
        let v = match view.v_at_infinity {
            Some(v) => v,
            None => {
                let d = [
                    eye[0] - ch.p[0][i],
                    eye[1] - ch.p[1][i],
                    eye[2] - ch.p[2][i],
                ];
                let inv = 1.0 / dot3(d, d).max(MIN_LEN2).sqrt();
                [d[0] * inv, d[1] * inv, d[2] * inv]
            }
        };
        for c in 0..3 {
            ch.n[c][i] = if ok { n[c] * inv } else { fallback[c] };
            ch.v[c][i] = v[c];
        }
    }
}

/// The unit vector L toward the point light `k` and its attenuation factor f_att (at most 1 if
/// `k.clamp`; 0 where the squared distance overflows, as in `Light::l_and_att`).
#[inline(always)]
fn to_light(k: &K, p: &[[f32; LANES]; 3]) -> ([[f32; LANES]; 3], [f32; LANES]) {
    let att_max = if k.clamp { 1.0 } else { f32::INFINITY };
    let mut l = [[0.0f32; LANES]; 3];
    let mut att = [0.0f32; LANES];
    for i in 0..LANES {
        let dv = [k.pos.x - p[0][i], k.pos.y - p[1][i], k.pos.z - p[2][i]];
        let d2 = dot3(dv, dv);
        let d = d2.sqrt();
        let inv = 1.0 / d.max(f32::MIN_POSITIVE * 1e8);
        let a = (1.0 / (k.c[2] * d2 + (k.c[1] * d + k.c[0]))).min(att_max);
        // As in `Light::l_and_att`: an overflowing distance contributes nothing.
        att[i] = if d2.is_finite() { a } else { 0.0 };
        for c in 0..3 {
            l[c][i] = dv[c] * inv;
        }
    }
    (l, att)
}

/// `a·b + c` with two roundings (a multiply, then an add) on every path: no path fuses them
/// (see [`crate::simd`]). Not `f32::mul_add`, which rounds once.
#[inline(always)]
fn madd(a: f32, b: f32, c: f32) -> f32 {
    a * b + c
}

/// `a₀b₀ + a₁b₁ + a₂b₂`, each product rounded, then summed left to right (no fused steps on any
/// path: see [`crate::simd`]).
#[inline(always)]
fn dot3(a: [f32; 3], b: [f32; 3]) -> f32 {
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
fn exp2_neg(x: f32) -> f32 {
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
fn log2_pos(x: f32) -> f32 {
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
fn pow_guarded(x: f32, n: f32) -> f32 {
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
fn squaring_exponent(n: f32) -> Option<u32> {
    ((1.0..=MAX_SQUARING_EXPONENT).contains(&n) && n.fract() == 0.0).then_some(n as u32)
}

/// Specular contributions x^n below this are dropped (set to exactly 0) by the kernel: 2^−24 is
/// under half an ulp of any colour value ≥ 0.5 and 1/65 000 of an 8-bit step, far inside
/// [`KERNEL_TOLERANCE`]. Because the cut is a property of each lane's own x (x < 2^(−24/n), see
/// [`spec_cut`]), whole chunks below it may skip the power without the result depending on how
/// pixels are grouped into chunks (and so on the thread count).
const SPEC_FLOOR_LOG2: f64 = -24.0;

/// The specular cosine below which the kernel's specular power is 0: x^n < 2^−24 means
/// x < 2^(−24/n). For n = 0 (x^0 = 1 for x > 0) nothing is cut.
fn spec_cut(n: f32) -> f32 {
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
fn pow_lanes(x: &[f32; LANES], keep: &[bool; LANES], s: Surf) -> [f32; LANES] {
    let mut out = [0.0f32; LANES];
    match s.n_int {
        Some(n) => {
            let mut b = [1.0f32; LANES];
            for i in 0..LANES {
                b[i] = if keep[i] { x[i].min(1.0) } else { 1.0 };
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
                out[i] = if keep[i] { r[i] } else { 0.0 };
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

/// Per-light constants, hoisted out of the pixel loop.
#[derive(Clone, Copy, Debug)]
struct K {
    point: bool,
    /// Position of a point light, direction toward a directional one.
    pos: Vec3,
    /// Attenuation coefficients c1, c2, c3.
    c: [f32; 3],
    /// Whether f_att is clamped to at most 1.
    clamp: bool,
    /// The light's intensity times the material's diffuse (k_d·O_d) and specular (k_s) colours.
    kd_i: [f32; 3],
    ks_i: [f32; 3],
}

/// Shade `g` into `out` with the model of `lighting` and material `m`.
/// `fallback` gives the normal used where the interpolated one is degenerate.
/// Runs on the process's default code path ([`crate::SimdPath::Widest`]); see [`shade_on`].
pub fn shade(
    lighting: &Lighting,
    m: &Material,
    viewer: Viewer,
    g: GBuf<'_>,
    fallback: Vec3,
    out: Out<'_>,
) {
    let isa = Isa::new(SimdPath::Widest).unwrap_or_else(|| unreachable!("Widest always resolves"));
    shade_isa(isa, lighting, m, viewer, g, fallback, out)
}

/// [`shade`] on the code path `path`; `None` (nothing shaded) where this CPU lacks it. Every
/// path gives the same bits.
pub fn shade_on(
    path: SimdPath,
    lighting: &Lighting,
    m: &Material,
    viewer: Viewer,
    g: GBuf<'_>,
    fallback: Vec3,
    out: Out<'_>,
) -> Option<()> {
    shade_isa(Isa::new(path)?, lighting, m, viewer, g, fallback, out);
    Some(())
}

/// [`shade`] on a detected code path.
pub(crate) fn shade_isa(
    isa: Isa,
    lighting: &Lighting,
    m: &Material,
    viewer: Viewer,
    g: GBuf<'_>,
    fallback: Vec3,
    out: Out<'_>,
) {
    crate::simd::shade_kernel(
        isa,
        Job {
            lighting,
            m,
            viewer,
            g,
            fallback,
            out,
        },
    )
}

/// The arguments of [`shade`], passed as one value through the per-CPU dispatch.
pub(crate) struct Job<'a> {
    lighting: &'a Lighting,
    m: &'a Material,
    viewer: Viewer,
    g: GBuf<'a>,
    fallback: Vec3,
    out: Out<'a>,
}

/// One chunk of [`LANES`] pixels while it is being shaded: inputs, the unit N and V, and the
/// running colour. Kept small enough that the vector paths hold it in registers.
struct Chunk {
    p: [[f32; LANES]; 3],
    n: [[f32; LANES]; 3],
    v: [[f32; LANES]; 3],
    c: [[f32; LANES]; 3],
}

/// The material's constants as the light pass needs them.
#[derive(Clone, Copy)]
struct Surf {
    n: f32,
    /// `n` when it is a whole number in 1..=[`MAX_SQUARING_EXPONENT`].
    n_int: Option<u32>,
    /// Specular cosines below this give 0 (see [`spec_cut`]).
    x_cut: f32,
}

/// Adds one light's diffuse and specular terms to every lane of `ch`. First a lane loop for L,
/// the attenuation, N·L and the specular cosine; then, unless no lane is lit, one for the power
/// and the accumulation, skipping the power when no lit lane is above the cut (see
/// [`SPEC_FLOOR_LOG2`]). Both skips give the same bits as not skipping: an unlit lane with finite
/// attenuation adds +0. Chunks are neighbouring pixels in a frame, so most chunks skip the power
/// (highlights are small). `POINT` and `BLINN` pick the light kind and the specular model at
/// compile time.
#[inline(always)]
fn light_pass<const POINT: bool, const BLINN: bool>(k: &K, s: Surf, ch: &mut Chunk) {
    let mut diffuse = [0.0f32; LANES];
    let mut cosine = [0.0f32; LANES];
    let mut att = [0.0f32; LANES];
    let mut keep = [false; LANES];
    let mut any_lit = false;
    let mut any_spec = false;
    let to_light = POINT.then(|| to_light(k, &ch.p));
    for i in 0..LANES {
        let n = [ch.n[0][i], ch.n[1][i], ch.n[2][i]];
        let v = [ch.v[0][i], ch.v[1][i], ch.v[2][i]];
        let (l, a) = match &to_light {
            Some((l, a)) => ([l[0][i], l[1][i], l[2][i]], a[i]),
            None => (k.pos.to_array(), 1.0),
        };
        let ndl = dot3(n, l);
        let x = if BLINN {
            let h = [l[0] + v[0], l[1] + v[1], l[2] + v[2]];
            let h2 = dot3(h, h);
            let c = dot3(n, h) * (1.0 / h2.max(MIN_LEN2).sqrt());
            if h2 > MIN_LEN2 { c } else { 0.0 }
        } else {
            // R·V with R = 2 (N·L) N − L.
            let two = 2.0 * ndl;
            let rv = [
                madd(two, n[0], -l[0]),
                madd(two, n[1], -l[1]),
                madd(two, n[2], -l[2]),
            ];
            dot3(rv, v)
        };
        let lit = ndl > 0.0;
        diffuse[i] = if lit { ndl } else { 0.0 };
        cosine[i] = x;
        att[i] = a;
        // x > 0 as well: x^n is 0 for x ≤ 0 (this also drops NaN).
        keep[i] = lit & (x >= s.x_cut) & (x > 0.0);
        // A non-finite attenuation must reach the colour (∞·0 = NaN) as in the scalar model.
        any_lit |= lit | !a.is_finite();
        any_spec |= keep[i];
    }
    if !any_lit {
        return;
    }
    let spec = if any_spec {
        pow_lanes(&cosine, &keep, s)
    } else {
        [0.0; LANES]
    };
    // Per channel c: += att·I_c·(kd_c·diffuse + ks_c·spec).
    for i in 0..LANES {
        let (ad, as_) = (att[i] * diffuse[i], att[i] * spec[i]);
        for c in 0..3 {
            ch.c[c][i] = madd(ad, k.kd_i[c], madd(as_, k.ks_i[c], ch.c[c][i]));
        }
    }
}

/// The kernel body: lane loops over fixed-size chunks that the compiler vectorises for whatever
/// target features the caller was compiled with ([`crate::simd`]); every copy rounds alike.
#[inline(always)]
pub(crate) fn shade_generic(job: Job<'_>) {
    let Job {
        lighting,
        m,
        viewer,
        g,
        fallback,
        out,
    } = job;
    let n_pix = g.p[0].len();
    let kd = m.kd * m.od;
    let lights: Vec<K> = lighting
        .lights
        .iter()
        .map(|l| {
            let (point, pos, c, clamp) = match l.kind {
                LightKind::Point { position } => (
                    true,
                    position,
                    l.attenuation.c,
                    l.attenuation.clamp == AttenuationClamp::AtMostOne,
                ),
                LightKind::Directional { to_light } => (false, to_light, [1.0, 0.0, 0.0], false),
            };
            K {
                point,
                pos,
                c,
                clamp,
                kd_i: (l.intensity * kd).to_array(),
                ks_i: (l.intensity * m.ks).to_array(),
            }
        })
        .collect();
    let ambient = (lighting.ambient * m.ka * m.od).to_array();
    let surf = Surf {
        n: m.n,
        n_int: squaring_exponent(m.n),
        x_cut: spec_cut(m.n),
    };
    let blinn = lighting.specular == Specular::BlinnPhong;
    let dc = lighting.depth_cue;
    let view = ChunkView {
        eye: viewer.eye.to_array(),
        v_at_infinity: viewer.at_infinity.then(|| (-viewer.forward).to_array()),
        fallback: fallback.to_array(),
    };
    let [out_r, out_g, out_b] = out.c;
    let mut start = 0;
    while start < n_pix {
        let len = LANES.min(n_pix - start);
        // Full chunks load with constant-length copies (vector moves); only the tail pads.
        let load = |src: &[f32], pad: f32| -> [f32; LANES] {
            match src[start..].get(..LANES) {
                Some(full) => full.try_into().unwrap_or([pad; LANES]),
                None => {
                    let mut a = [pad; LANES];
                    a[..len].copy_from_slice(&src[start..start + len]);
                    a
                }
            }
        };
        let mut ch = Chunk {
            p: [load(g.p[0], 0.0), load(g.p[1], 0.0), load(g.p[2], 0.0)],
            n: [load(g.n[0], 0.0), load(g.n[1], 0.0), load(g.n[2], 1.0)],
            v: [[0.0; LANES]; 3],
            c: ambient.map(|a| [a; LANES]),
        };
        // Renormalise N; V toward the viewer.
        unit_nv(&mut ch, view);
        for k in &lights {
            // The light's kind and the specular model are decided once per chunk, not per lane.
            match (k.point, blinn) {
                (true, false) => light_pass::<true, false>(k, surf, &mut ch),
                (true, true) => light_pass::<true, true>(k, surf, &mut ch),
                (false, false) => light_pass::<false, false>(k, surf, &mut ch),
                (false, true) => light_pass::<false, true>(k, surf, &mut ch),
            }
        }
        if let Some(dc) = dc {
            let inv_range = 1.0 / (dc.z_back - dc.z_front);
            let color = dc.color.to_array();
            for i in 0..LANES {
                let z0 = dot3(
                    [
                        ch.p[0][i] - viewer.eye.x,
                        ch.p[1][i] - viewer.eye.y,
                        ch.p[2][i] - viewer.eye.z,
                    ],
                    viewer.forward.to_array(),
                );
                let t = ((z0 - dc.z_front) * inv_range).clamp(0.0, 1.0);
                let s0 = madd(t, dc.s_back - dc.s_front, dc.s_front);
                for c in 0..3 {
                    ch.c[c][i] = madd(s0, ch.c[c][i] - color[c], color[c]);
                }
            }
        }
        for (dst, src) in [
            (&mut *out_r, &ch.c[0]),
            (&mut *out_g, &ch.c[1]),
            (&mut *out_b, &ch.c[2]),
        ] {
            // A whole chunk is stored as one 16-float value: with `copy_from_slice` in both arms
            // the compiler merged them into a call to memcpy(len) per channel and chunk
            // (measured: 7 % of the m = 1 kernel).
            match dst
                .get_mut(start..start + LANES)
                .map(<&mut [f32; LANES]>::try_from)
            {
                Some(Ok(full)) => *full = *src,
                _ => dst[start..start + len].copy_from_slice(&src[..len]),
            }
        }
        start += len;
    }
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

#[cfg(test)]
mod prop {
    use super::*;
    use crate::{Attenuation, Camera, DepthCue, Light, Projection};
    use proptest::prelude::*;

    fn v3(r: f32) -> impl Strategy<Value = Vec3> {
        (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// The lane kernel equals the scalar model `Lighting::shade` within KERNEL_TOLERANCE for
        /// any lights, material, viewer and normals (including degenerate ones).
        #[test]
        fn prop_kernel_matches_scalar_model(
            pts in proptest::collection::vec((v3(2.0), v3(1.0)), 1..40),
            lights in proptest::collection::vec((v3(6.0), v3(1.5), any::<bool>(), 0.0f32..0.3, 0.0f32..0.1), 1..5),
            n in prop_oneof![0.0f32..200.0, (0u32..=300).prop_map(|k| k as f32)],
            blinn in any::<bool>(),
            ortho in any::<bool>(),
            cue in any::<bool>(),
        ) {
            let lights: Vec<Light> = lights.iter().map(|&(p, i, point, c2, c3)| {
                let i = i.abs();
                if point {
                    Light { attenuation: Attenuation::new([1.0, c2, c3], AttenuationClamp::None).unwrap(), ..Light::point(p, i) }
                } else {
                    Light::directional(p, i).unwrap_or(Light::point(p, i))
                }
            }).collect();
            let lighting = Lighting {
                ambient: Vec3::splat(0.1),
                lights,
                specular: if blinn { Specular::BlinnPhong } else { Specular::Phong },
                depth_cue: cue.then(|| DepthCue::new(3.0, 9.0, 1.0, 0.2, Vec3::new(0.5, 0.6, 0.7)).unwrap()),
            };
            let m = Material { ka: Vec3::ONE, kd: Vec3::new(0.8, 0.5, 0.3), ks: Vec3::splat(0.6), od: Vec3::new(1.0, 0.9, 0.8), n };
            let proj = if ortho { Projection::Orthographic { height: 4.0 } } else { Projection::Perspective { fovy: 0.8 } };
            let cam = Camera::new(Vec3::new(0.5, 1.0, 6.0), Vec3::ZERO, Vec3::Y, proj, 0.1, 50.0).unwrap();
            let fallback = Vec3::Z;
            let cols: [Vec<f32>; 6] = [0, 1, 2, 3, 4, 5].map(|k| pts.iter().map(|(p, nn)| if k < 3 { p[k] } else { nn[k - 3] }).collect());
            let (mut r, mut g, mut b) = (vec![0.0; pts.len()], vec![0.0; pts.len()], vec![0.0; pts.len()]);
            shade(&lighting, &m, Viewer::of(&cam), GBuf { p: [&cols[0], &cols[1], &cols[2]], n: [&cols[3], &cols[4], &cols[5]] }, fallback, Out { c: [&mut r, &mut g, &mut b] });
            for (i, (p, nn)) in pts.iter().enumerate() {
                let nn = crate::illum::unit_normal(*nn).unwrap_or(fallback);
                let want = lighting.shade(&m, *p, nn, cam.to_viewer(*p), cam.eye_depth(*p));
                let got = Vec3::new(r[i], g[i], b[i]);
                prop_assert!((got - want).abs().max_element() <= KERNEL_TOLERANCE, "pixel {i}: {got} vs {want}");
            }
        }
    }
}
