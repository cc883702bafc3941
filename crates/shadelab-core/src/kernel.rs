//! The per-pixel shading kernel: the illumination model of [`crate::illum`] evaluated over a
//! structure-of-arrays G-buffer (world position and interpolated normal per pixel) in lanes of
//! [`LANES`] floats, branch-free inside the lane loop, with the CPU's widest vector unit chosen at
//! run time (see [`crate::simd`]). Invariant: within [`KERNEL_TOLERANCE`] (max abs) of
//! [`crate::Lighting::shade`] on every pixel; the result depends only on the inputs, not on the
//! CPU feature chosen or the chunking (every lane is computed independently).

use crate::illum::{AttenuationClamp, LightKind, Lighting, Material, Specular};
use glam::Vec3;

/// Lanes per chunk: 16 f32 = one AVX-512 register, two AVX2 registers.
pub const LANES: usize = 16;

/// Largest difference (absolute, per channel) allowed between this kernel and the exact scalar
/// model: the polynomial `pow` is accurate to ~1e-6 relative and the rest differs by f32 rounding
/// (FMA contraction, reciprocal square roots), amplified at most by n·x^(n−1) ≤ 200 in the
/// specular term; 1e-4 is the accuracy the analyzers need (1/255 ≈ 3.9e-3 is one 8-bit step).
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
const MIN_LEN2: f32 = 1e-30;

/// 2^x for x ≤ 0, via round-to-nearest and a degree-7 polynomial on [−0.5, 0.5]: truncation
/// error (½ ln 2)^8 / 8! ≈ 5e-9 relative. Results below 2^−125 are flushed to 0: they are far
/// below any tolerance, and denormal results would make every later multiply take a slow
/// microcode path (measured: the m = 1 kernel ran ~5× slower on highlight-free pixels).
#[inline(always)]
fn exp2_neg(x: f32) -> f32 {
    let tiny = x < -125.0;
    let x = x.max(-125.0);
    let i = x.round();
    let f = (x - i) * std::f32::consts::LN_2;
    // e^f, Horner.
    let p = 1.0
        + f * (1.0
            + f * (0.5
                + f * (1.0 / 6.0
                    + f * (1.0 / 24.0
                        + f * (1.0 / 120.0 + f * (1.0 / 720.0 + f * (1.0 / 5040.0)))))));
    let scale = f32::from_bits(((i as i32 + 127) as u32) << 23);
    if tiny { 0.0 } else { p * scale }
}

/// log2(x) for x > 0 (normal floats): exponent from the bits, mantissa mapped into
/// [√½, √2) and log via the atanh series to s^9 (|s| ≤ 0.172: truncation ≈ 3e-9).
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
    let series =
        s * (2.0 + s2 * (2.0 / 3.0 + s2 * (2.0 / 5.0 + s2 * (2.0 / 7.0 + s2 * (2.0 / 9.0)))));
    e as f32 + series * std::f32::consts::LOG2_E
}

/// x^n for x > 0, and 0 for x ≤ 0 (the model's guarded power).
#[inline(always)]
fn pow_guarded(x: f32, n: f32) -> f32 {
    // x > 1 happens only through rounding of unit vectors: the exponent is clamped to ≤ 0 there.
    if x > 0.0 {
        exp2_neg((n * log2_pos(x.max(f32::MIN_POSITIVE))).min(0.0))
    } else {
        0.0
    }
}

/// Per-light constants, hoisted out of the pixel loop.
#[derive(Clone, Copy, Debug)]
struct K {
    point: bool,
    pos: Vec3,
    intensity: Vec3,
    c: [f32; 3],
    clamp: bool,
}

/// Shade `g` into `out` with the model of `lighting` and material `m`.
/// `fallback` gives the normal used where the interpolated one is degenerate.
pub fn shade(
    lighting: &Lighting,
    m: &Material,
    viewer: Viewer,
    g: GBuf<'_>,
    fallback: Vec3,
    out: Out<'_>,
) {
    crate::simd::shade_kernel(lighting, m, viewer, g, fallback, out)
}

/// The kernel body: written as independent lane loops over fixed-size chunks so that the
/// compiler vectorises them for whatever target features the caller was compiled with.
#[inline(always)]
pub(crate) fn shade_generic(
    lighting: &Lighting,
    m: &Material,
    viewer: Viewer,
    g: GBuf<'_>,
    fallback: Vec3,
    out: Out<'_>,
) {
    let n_pix = g.p[0].len();
    let lights: Vec<K> = lighting
        .lights
        .iter()
        .map(|l| match l.kind {
            LightKind::Point { position } => K {
                point: true,
                pos: position,
                intensity: l.intensity,
                c: l.attenuation.c,
                clamp: l.attenuation.clamp == AttenuationClamp::AtMostOne,
            },
            LightKind::Directional { to_light } => K {
                point: false,
                pos: to_light,
                intensity: l.intensity,
                c: [1.0, 0.0, 0.0],
                clamp: false,
            },
        })
        .collect();
    let ambient = lighting.ambient * m.ka * m.od;
    let kd = m.kd * m.od;
    let ks = m.ks;
    let blinn = lighting.specular == Specular::BlinnPhong;
    let dc = lighting.depth_cue;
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
        let px = load(g.p[0], 0.0);
        let py = load(g.p[1], 0.0);
        let pz = load(g.p[2], 0.0);
        let mut nx = load(g.n[0], 0.0);
        let mut ny = load(g.n[1], 0.0);
        let mut nz = load(g.n[2], 1.0);
        // Renormalise N; V toward the viewer.
        let mut vx = [0.0f32; LANES];
        let mut vy = [0.0f32; LANES];
        let mut vz = [0.0f32; LANES];
        for i in 0..LANES {
            let l2 = nx[i] * nx[i] + ny[i] * ny[i] + nz[i] * nz[i];
            let ok = l2 > MIN_LEN2;
            let inv = 1.0 / l2.max(MIN_LEN2).sqrt();
            nx[i] = if ok { nx[i] * inv } else { fallback.x };
            ny[i] = if ok { ny[i] * inv } else { fallback.y };
            nz[i] = if ok { nz[i] * inv } else { fallback.z };
            if viewer.at_infinity {
                vx[i] = -viewer.forward.x;
                vy[i] = -viewer.forward.y;
                vz[i] = -viewer.forward.z;
            } else {
                let (dx, dy, dz) = (
                    viewer.eye.x - px[i],
                    viewer.eye.y - py[i],
                    viewer.eye.z - pz[i],
                );
                let inv = 1.0 / (dx * dx + dy * dy + dz * dz).max(MIN_LEN2).sqrt();
                vx[i] = dx * inv;
                vy[i] = dy * inv;
                vz[i] = dz * inv;
            }
        }
        let mut r = [ambient.x; LANES];
        let mut gg = [ambient.y; LANES];
        let mut b = [ambient.z; LANES];
        for k in &lights {
            // L and f_att per lane; the light's kind is decided once per chunk, not per lane.
            let mut lx = [0.0f32; LANES];
            let mut ly = [0.0f32; LANES];
            let mut lz = [0.0f32; LANES];
            let mut att = [1.0f32; LANES];
            if k.point {
                let att_max = if k.clamp { 1.0 } else { f32::INFINITY };
                for i in 0..LANES {
                    let (dx, dy, dz) = (k.pos.x - px[i], k.pos.y - py[i], k.pos.z - pz[i]);
                    let d2 = dx * dx + dy * dy + dz * dz;
                    let d = d2.sqrt();
                    let inv = 1.0 / d.max(f32::MIN_POSITIVE * 1e8);
                    lx[i] = dx * inv;
                    ly[i] = dy * inv;
                    lz[i] = dz * inv;
                    let a = (1.0 / (k.c[0] + k.c[1] * d + k.c[2] * d2)).min(att_max);
                    // As in `Light::l_and_att`: an overflowing distance contributes nothing.
                    att[i] = if d2.is_finite() { a } else { 0.0 };
                }
            } else {
                lx = [k.pos.x; LANES];
                ly = [k.pos.y; LANES];
                lz = [k.pos.z; LANES];
            }
            let mut ndl = [0.0f32; LANES];
            let mut x = [0.0f32; LANES];
            for i in 0..LANES {
                ndl[i] = nx[i] * lx[i] + ny[i] * ly[i] + nz[i] * lz[i];
            }
            if blinn {
                for i in 0..LANES {
                    let (hx, hy, hz) = (lx[i] + vx[i], ly[i] + vy[i], lz[i] + vz[i]);
                    let h2 = hx * hx + hy * hy + hz * hz;
                    let inv = 1.0 / h2.max(MIN_LEN2).sqrt();
                    let c = (nx[i] * hx + ny[i] * hy + nz[i] * hz) * inv;
                    x[i] = if h2 > MIN_LEN2 { c } else { 0.0 };
                }
            } else {
                for i in 0..LANES {
                    // R·V with R = 2 (N·L) N − L.
                    let two = 2.0 * ndl[i];
                    x[i] = (two * nx[i] - lx[i]) * vx[i]
                        + (two * ny[i] - ly[i]) * vy[i]
                        + (two * nz[i] - lz[i]) * vz[i];
                }
            }
            for i in 0..LANES {
                let spec = pow_guarded(x[i], m.n);
                let lit = ndl[i] > 0.0;
                let d = if lit { ndl[i] } else { 0.0 };
                let spec = if lit { spec } else { 0.0 };
                let a = att[i];
                r[i] += a * k.intensity.x * (kd.x * d + ks.x * spec);
                gg[i] += a * k.intensity.y * (kd.y * d + ks.y * spec);
                b[i] += a * k.intensity.z * (kd.z * d + ks.z * spec);
            }
        }
        if let Some(dc) = dc {
            for i in 0..LANES {
                let z0 = (px[i] - viewer.eye.x) * viewer.forward.x
                    + (py[i] - viewer.eye.y) * viewer.forward.y
                    + (pz[i] - viewer.eye.z) * viewer.forward.z;
                let t = ((z0 - dc.z_front) / (dc.z_back - dc.z_front)).clamp(0.0, 1.0);
                let s0 = dc.s_front + t * (dc.s_back - dc.s_front);
                r[i] = s0 * r[i] + (1.0 - s0) * dc.color.x;
                gg[i] = s0 * gg[i] + (1.0 - s0) * dc.color.y;
                b[i] = s0 * b[i] + (1.0 - s0) * dc.color.z;
            }
        }
        for (dst, src) in [(&mut *out_r, &r), (&mut *out_g, &gg), (&mut *out_b, &b)] {
            match dst[start..].get_mut(..LANES) {
                Some(full) => full.copy_from_slice(src),
                None => dst[start..start + len].copy_from_slice(&src[..len]),
            }
        }
        start += len;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow_matches_powf() {
        let mut worst = 0.0f32;
        for i in 1..=2000 {
            let x = i as f32 / 2000.0;
            for n in [0.5f32, 1.0, 4.0, 10.0, 32.0, 100.0, 200.0] {
                let d = (pow_guarded(x, n) - x.powf(n)).abs();
                worst = worst.max(d);
            }
        }
        assert!(worst < 2e-6, "worst pow error {worst}");
        assert_eq!(pow_guarded(0.0, 3.0), 0.0);
        assert_eq!(pow_guarded(-0.5, 3.0), 0.0);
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
            n in 0.0f32..200.0,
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
