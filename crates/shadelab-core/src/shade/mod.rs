//! The per-pixel shading kernel: the illumination model of [`crate::illum`] evaluated over a
//! structure-of-arrays G-buffer (world position and interpolated normal per pixel) in lanes of
//! [`LANES`] floats, branch-free inside the lane loop, with the CPU's widest vector unit chosen at
//! run time (see [`crate::arch`]). Invariants: within [`KERNEL_TOLERANCE`] (max abs) of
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

use crate::PhongNormals;
use crate::arch::{Isa, SimdPath};
use crate::illum::{
    AttenuationClamp, DepthCueDistance, LightKind, Lighting, Material, ModelRules, Specular,
    SpecularGate,
};
use glam::Vec3;

mod lanes;
use lanes::{Surf, dot3, madd, pow_lanes, select, spec_cut, squaring_exponent};

/// Lanes per chunk: 16 f32 = one AVX-512 register, two AVX2 registers.
pub const LANES: usize = 16;

pub use crate::tolerance::KERNEL_TOLERANCE;
use crate::tolerance::MIN_LEN2;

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

/// The model the kernel evaluates: the scene's lighting under the render's conventions.
#[derive(Clone, Copy, Debug)]
pub struct Model<'a> {
    /// Ambient light, lights, specular model and depth cue.
    pub lighting: &'a Lighting,
    /// Ambient term, specular gate and depth-cue distance.
    pub rules: ModelRules,
    /// Whether the interpolated normal is renormalised.
    pub normals: PhongNormals,
}

impl<'a> Model<'a> {
    /// `lighting` under the lecture's conventions ([`ModelRules::DEFAULT`], renormalised normals).
    pub fn of(lighting: &'a Lighting) -> Self {
        Self {
            lighting,
            rules: ModelRules::DEFAULT,
            normals: PhongNormals::Renormalized,
        }
    }
}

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

/// N ← N/|N| where |N|² > [`MIN_LEN2`] (N unchanged when not `RENORM`), else
/// `view.fallback`; V ← `view.v_at_infinity` if given, else (eye − p)/|eye − p| (|eye − p|²
/// clamped to at least [`MIN_LEN2`]). Exact square roots and divisions, as
/// [`crate::illum::unit_normal`] computes them.
#[inline(always)]
fn unit_nv<const RENORM: bool>(ch: &mut Chunk, view: ChunkView) {
    let (eye, fallback) = (view.eye, view.fallback);
    for i in 0..LANES {
        let n = [ch.n[0][i], ch.n[1][i], ch.n[2][i]];
        let l2 = dot3(n, n);
        // A select by mask, not an `if`: in the AVX2 copy of the unrenormalised pass (N kept
        // in place) the `if` compiled to masked stores (`vmaskmovps`) of the fallback in all
        // three channels; with the select the compiler still makes one of x (objdump).
        let ok = ((l2 > MIN_LEN2) as u32).wrapping_neg();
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
            let kept = if RENORM { n[c] * inv } else { n[c] };
            ch.n[c][i] = select(ok, kept, fallback[c]);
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
    shade_on(SimdPath::Widest, lighting, m, viewer, g, fallback, out)
        .unwrap_or_else(|| unreachable!("Widest always resolves"))
}

/// [`shade_on`] for `model` (the lighting under the render's conventions): the same bits as
/// [`shade_on`] for [`Model::of`]`(lighting)`.
pub fn shade_model_on(
    path: SimdPath,
    model: Model<'_>,
    m: &Material,
    viewer: Viewer,
    g: GBuf<'_>,
    fallback: Vec3,
    out: Out<'_>,
) -> Option<()> {
    shade_isa(Isa::new(path)?, model, m, viewer, g, fallback, out);
    Some(())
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
    shade_model_on(path, Model::of(lighting), m, viewer, g, fallback, out)
}

/// [`shade`] on a detected code path.
pub(crate) fn shade_isa(
    isa: Isa,
    model: Model<'_>,
    m: &Material,
    viewer: Viewer,
    g: GBuf<'_>,
    fallback: Vec3,
    out: Out<'_>,
) {
    crate::arch::dispatch(
        isa,
        Job {
            model,
            m,
            viewer,
            g,
            fallback,
            out,
        },
    )
}

impl crate::arch::Multiversioned for Job<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        shade_generic(self)
    }
}

/// The arguments of [`shade`], passed as one value through the per-CPU dispatch.
struct Job<'a> {
    model: Model<'a>,
    m: &'a Material,
    viewer: Viewer,
    g: GBuf<'a>,
    fallback: Vec3,
    out: Out<'a>,
}

/// One chunk of [`LANES`] pixels while it is being shaded: the positions, the unit N and V. The
/// running colour ([`Colour`]) is a separate value, the only one the light passes write; both
/// are filled in place chunk after chunk. With all four in one struct built per chunk and passed
/// `&mut` to every pass, the compiler copied the chunk between stack slots after loading it and
/// before the light loop (callgrind at m = 1: 95 ymm stores per chunk, 54 now).
struct Chunk {
    p: [[f32; LANES]; 3],
    n: [[f32; LANES]; 3],
    v: [[f32; LANES]; 3],
}

/// A chunk's running colour: red, green, blue lanes.
type Colour = [[f32; LANES]; 3];

/// `dst` ← the chunk of `src` at `start` (`len` pixels, at most [`LANES`]), padded with `pad`
/// past the end, written in place. A full chunk is one constant-length copy (vector moves); the
/// tail is copied lane by lane: with `copy_from_slice` in both arms the compiler merged them into
/// a call to memcpy(len), and returning the array by value went through a stack temporary.
#[inline(always)]
fn load_into(dst: &mut [f32; LANES], src: &[f32], start: usize, len: usize, pad: f32) {
    match src[start..].get(..LANES).map(<&[f32; LANES]>::try_from) {
        Some(Ok(full)) => *dst = *full,
        _ => {
            for (i, d) in dst.iter_mut().enumerate() {
                *d = if i < len { src[start + i] } else { pad };
            }
        }
    }
}

/// Adds one light's diffuse and specular terms to every lane of `ch`. First a lane loop for L,
/// the attenuation, N·L and the specular cosine; then, unless no lane is lit, one for the power
/// and the accumulation, skipping the power when no lit lane is above the cut (see
/// [`SPEC_FLOOR_LOG2`]). Both skips give the same bits as not skipping: an unlit lane with finite
/// attenuation adds +0. Chunks are neighbouring pixels in a frame, so most chunks skip the power
/// (highlights are small). `POINT` and `BLINN` pick the light kind and the specular model at
/// compile time, and `ALWAYS` the specular gate ([`SpecularGate::Always`]: the specular term
/// where N·L ≤ 0 too).
#[inline(always)]
fn light_pass<const POINT: bool, const BLINN: bool, const ALWAYS: bool>(
    k: &K,
    s: Surf,
    ch: &Chunk,
    col: &mut Colour,
) {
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
        // (Or, under `SpecularGate::Always`, unlit too.)
        keep[i] = (lit | ALWAYS) & (x >= s.x_cut) & (x > 0.0);
        // A non-finite attenuation must reach the colour (∞·0 = NaN) as in the scalar model.
        any_lit |= lit | !a.is_finite();
        any_spec |= keep[i];
    }
    if !(any_lit || (ALWAYS && any_spec)) {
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
            col[c][i] = madd(ad, k.kd_i[c], madd(as_, k.ks_i[c], col[c][i]));
        }
    }
}

/// [`light_pass`] for light `k`, its kind and the specular model decided once per chunk, not per
/// lane.
#[inline(always)]
fn light(k: &K, surf: Surf, blinn: bool, spec_always: bool, ch: &Chunk, col: &mut Colour) {
    match (k.point, blinn, spec_always) {
        (true, false, false) => light_pass::<true, false, false>(k, surf, ch, col),
        (true, true, false) => light_pass::<true, true, false>(k, surf, ch, col),
        (false, false, false) => light_pass::<false, false, false>(k, surf, ch, col),
        (false, true, false) => light_pass::<false, true, false>(k, surf, ch, col),
        (true, false, true) => light_pass::<true, false, true>(k, surf, ch, col),
        (true, true, true) => light_pass::<true, true, true>(k, surf, ch, col),
        (false, false, true) => light_pass::<false, false, true>(k, surf, ch, col),
        (false, true, true) => light_pass::<false, true, true>(k, surf, ch, col),
    }
}

/// Depth cueing of a chunk: `s0` from the eye depth `(p − eye)·forward`, or from the radial
/// distance `|p − eye|` when `RADIAL`, then `I' = s0 (I − I_dc) + I_dc` per channel.
#[inline(always)]
fn depth_cue_pass<const RADIAL: bool>(
    ch: &Chunk,
    col: &mut Colour,
    dc: crate::illum::DepthCue,
    inv_range: f32,
    color: [f32; 3],
    viewer: Viewer,
) {
    for i in 0..LANES {
        let d = [
            ch.p[0][i] - viewer.eye.x,
            ch.p[1][i] - viewer.eye.y,
            ch.p[2][i] - viewer.eye.z,
        ];
        let z0 = if RADIAL {
            dot3(d, d).sqrt()
        } else {
            dot3(d, viewer.forward.to_array())
        };
        let t = ((z0 - dc.z_front) * inv_range).clamp(0.0, 1.0);
        let s0 = madd(t, dc.s_back - dc.s_front, dc.s_front);
        for c in 0..3 {
            col[c][i] = madd(s0, col[c][i] - color[c], color[c]);
        }
    }
}

/// The kernel body: lane loops over fixed-size chunks that the compiler vectorises for whatever
/// target features the caller was compiled with ([`crate::arch`]); every copy rounds alike.
#[inline(always)]
fn shade_generic(job: Job<'_>) {
    let Job {
        model,
        m,
        viewer,
        g,
        fallback,
        out,
    } = job;
    let lighting = model.lighting;
    let spec_always = model.rules.specular_gate == SpecularGate::Always;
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
    let ambient = model.rules.ambient_term(lighting.ambient, m).to_array();
    let renorm = model.normals == PhongNormals::Renormalized;
    let radial = model.rules.depth_cue_distance == DepthCueDistance::Radial;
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
    // Every slice cut to the first one's length, so that the compiler knows they are all as long
    // and tests a chunk's bounds once, not per slice (a shorter one panics here, as its chunk
    // would below).
    let g = GBuf {
        p: g.p.map(|s| &s[..n_pix]),
        n: g.n.map(|s| &s[..n_pix]),
    };
    let [out_r, out_g, out_b] = out.c.map(|s| &mut s[..n_pix]);
    // One chunk and one colour, filled in place chunk after chunk (see [`Chunk`]).
    let mut ch = Chunk {
        p: [[0.0; LANES]; 3],
        n: [[0.0; LANES]; 3],
        v: [[0.0; LANES]; 3],
    };
    let mut col: Colour;
    let mut start = 0;
    while start < n_pix {
        let len = LANES.min(n_pix - start);
        // Written out, not a loop over c: as a loop the compiler kept it rolled.
        load_into(&mut ch.p[0], g.p[0], start, len, 0.0);
        load_into(&mut ch.p[1], g.p[1], start, len, 0.0);
        load_into(&mut ch.p[2], g.p[2], start, len, 0.0);
        // Padding lanes (never stored) get the unit normal +z.
        load_into(&mut ch.n[0], g.n[0], start, len, 0.0);
        load_into(&mut ch.n[1], g.n[1], start, len, 0.0);
        load_into(&mut ch.n[2], g.n[2], start, len, 1.0);
        col = ambient.map(|a| [a; LANES]);
        // Renormalise N (unless asked not to: decided per chunk); V toward the viewer.
        if renorm {
            unit_nv::<true>(&mut ch, view);
        } else {
            unit_nv::<false>(&mut ch, view);
        }
        // One light (the common case) is shaded outside the light loop: with the loop's back
        // edge the compiler copied the chunk's N, V and positions to other stack slots before
        // it (18 ymm loads and stores per chunk on AVX2).
        match lights.as_slice() {
            [k] => light(k, surf, blinn, spec_always, &ch, &mut col),
            lights => {
                for k in lights {
                    light(k, surf, blinn, spec_always, &ch, &mut col);
                }
            }
        }
        if let Some(dc) = dc {
            let inv_range = 1.0 / (dc.z_back - dc.z_front);
            let color = dc.color.to_array();
            if radial {
                depth_cue_pass::<true>(&ch, &mut col, dc, inv_range, color, viewer);
            } else {
                depth_cue_pass::<false>(&ch, &mut col, dc, inv_range, color, viewer);
            }
        }
        for (dst, src) in [
            (&mut *out_r, &col[0]),
            (&mut *out_g, &col[1]),
            (&mut *out_b, &col[2]),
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
            conventions in (any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>()),
        ) {
            let (unnormalized, always, radial, no_od) = conventions;
            // Interpolated unit normals are at most 1 long: so are the unnormalised ones here.
            let pts: Vec<(Vec3, Vec3)> = pts
                .iter()
                .map(|&(p, n)| (p, if unnormalized { n / n.length().max(1.0) } else { n }))
                .collect();
            let model = Model {
                lighting: &Lighting::default(),
                rules: ModelRules {
                    ambient: if no_od { crate::AmbientTerm::WithoutObjectColor } else { crate::AmbientTerm::WithObjectColor },
                    specular_gate: if always { SpecularGate::Always } else { SpecularGate::LitOnly },
                    depth_cue_distance: if radial { DepthCueDistance::Radial } else { DepthCueDistance::EyeDepth },
                },
                normals: if unnormalized { PhongNormals::Unnormalized } else { PhongNormals::Renormalized },
            };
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
            let model = Model { lighting: &lighting, ..model };
            shade_model_on(SimdPath::Widest, model, &m, Viewer::of(&cam), GBuf { p: [&cols[0], &cols[1], &cols[2]], n: [&cols[3], &cols[4], &cols[5]] }, fallback, Out { c: [&mut r, &mut g, &mut b] }).expect("widest");
            for (i, (p, nn)) in pts.iter().enumerate() {
                let nn = crate::vertex::phong_normal(*nn, fallback, model.normals);
                let want = crate::vertex::shade_seen_with(&lighting, &model.rules, &cam, &m, *p, nn);
                let got = Vec3::new(r[i], g[i], b[i]);
                prop_assert!((got - want).abs().max_element() <= KERNEL_TOLERANCE, "pixel {i}: {got} vs {want}");
            }
        }
    }
}
