//! A naive reference rasterizer: for every pixel and every triangle, f64 barycentrics from the
//! same vertex snapping (1/256 px) and the same tie rule, stated independently below. The real
//! rasterizer (`raster::triangle`, and `render` end to end) must match it exactly on coverage and
//! primitive id, and on weights, depth and colour within named tolerances.
//!
//! Tie rule of the reference (the top-left rule on a y-down screen, as a perturbation): a pixel
//! centre p is inside a triangle iff the point p + (ε, ε²), for an infinitesimal ε > 0 (nudged
//! right, then a little down), is strictly inside. A centre on an edge thus belongs to the triangle
//! on the right of the edge, or below it if the edge is horizontal: exactly one of two triangles
//! sharing the edge.
//!
//! Weights (as GL 4.6 §14.6.1 defines them, and as raster.rs does): coverage is decided on the
//! snapped vertices, but the barycentrics are those of the unsnapped window coordinates, unless
//! snapping changed the triangle's area by a factor of 2 or more (a sub-pixel sliver), where the
//! snapped barycentrics are used (they stay in [0, 1] where the unsnapped ones would extrapolate).

use crate::common::{unit_vec3, vec3_in};
use proptest::prelude::*;
use shadelab_core::glam::{Vec3, Vec4};
use shadelab_core::raster::{self, Fragment, Interpolation, Rect, Viewport};
use shadelab_core::{
    Camera, Light, Lighting, Material, Mesh, NO_PRIM, Projection, RenderOptions, Scene, Shading,
    Specular,
};

/// Sub-pixel steps per pixel (the 8 bits of conformant GL rasterizers).
const SUB: f64 = 256.0;

/// Weights: the real rasterizer forms them in f32 from exact edge values (a few ULPs of 1).
const WEIGHT_TOL: f32 = 2e-6;
/// Window depth: f32 interpolation of values in [0, 1].
const DEPTH_TOL: f32 = 1e-6;
/// Colour (HDR, values up to ~3): docs/model.md §5 says an independent renderer of the same
/// equations agrees to ~1e-4 on pixels both cover; the Phong highlight (n = 32) amplifies f32
/// weight errors of ~1e-7 about 100-fold.
const COLOR_TOL: f32 = 1e-4;

/// Snap a screen coordinate to the sub-pixel grid (round to nearest, as the rasterizer does).
fn snap(v: f32) -> i64 {
    (v as f64 * SUB).round() as i64
}

/// A triangle snapped to the sub-pixel grid, with its unsnapped window positions, window depths
/// and 1/w.
#[derive(Clone, Copy, Debug)]
struct RefTri {
    p: [(i64, i64); 3],
    s: [(f64, f64); 3],
    z: [f64; 3],
    inv_w: [f64; 3],
}

/// Edge function of a→b at c (y down), in whatever units the points are given.
fn edge_f(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

impl RefTri {
    fn new(clip: [Vec4; 3], vp: Viewport) -> Self {
        let s = clip.map(|c| vp.to_screen(c));
        Self {
            p: s.map(|v| (snap(v.x), snap(v.y))),
            s: s.map(|v| (v.x as f64, v.y as f64)),
            z: s.map(|v| v.z as f64),
            inv_w: clip.map(|c| 1.0 / c.w as f64),
        }
    }

    /// Twice the signed area (y down) of the snapped triangle, in sub-pixel² units.
    fn area(&self) -> i64 {
        let [a, b, c] = self.p;
        (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
    }

    /// Screen barycentrics at the centre of pixel (x, y) if the tie rule puts it inside.
    fn covers(&self, x: i64, y: i64) -> Option<[f64; 3]> {
        let area = self.area();
        if area == 0 {
            return None;
        }
        let (cx, cy) = (
            x * SUB as i64 + SUB as i64 / 2,
            y * SUB as i64 + SUB as i64 / 2,
        );
        let mut lambda_snapped = [0.0; 3];
        for k in 0..3 {
            // Edge opposite vertex k, directed so that the interior is on its positive side.
            let (mut a, mut b) = (self.p[(k + 1) % 3], self.p[(k + 2) % 3]);
            if area < 0 {
                std::mem::swap(&mut a, &mut b);
            }
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let e = dx * (cy - a.1) - dy * (cx - a.0);
            // Sign of the edge function at (cx + ε, cy + ε²): e, then −dy ε, then dx ε².
            let inside = match e.signum() {
                1 => true,
                -1 => false,
                _ => match (-dy).signum() {
                    1 => true,
                    -1 => false,
                    _ => dx > 0,
                },
            };
            if !inside {
                return None;
            }
            lambda_snapped[k] = e as f64 / area.abs() as f64;
        }
        let area_snapped = area as f64 / (SUB * SUB);
        let area_exact = edge_f(self.s[0], self.s[1], self.s[2]);
        let ratio = area_exact / area_snapped;
        if ratio > 0.5 && ratio < 2.0 {
            let c = (x as f64 + 0.5, y as f64 + 0.5);
            Some(
                [0, 1, 2].map(|k| edge_f(self.s[(k + 1) % 3], self.s[(k + 2) % 3], c) / area_exact),
            )
        } else {
            Some(lambda_snapped)
        }
    }

    /// Perspective-correct weights from screen barycentrics.
    fn perspective(&self, lambda: [f64; 3]) -> [f64; 3] {
        let q = [0, 1, 2].map(|k| lambda[k] * self.inv_w[k]);
        let s: f64 = q.iter().sum();
        q.map(|x| x / s)
    }

    fn depth(&self, lambda: [f64; 3]) -> f64 {
        (0..3).map(|k| lambda[k] * self.z[k]).sum()
    }
}

/// A screen coordinate: anywhere, or on the half-pixel grid (so that edges pass exactly through
/// pixel centres and the tie rule is exercised).
fn screen_coord(max: f32) -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        -3.0f32..max + 3.0,
        (-6i32..(2.0 * max) as i32 + 6).prop_map(|k| k as f32 * 0.5),
    ]
}

const W: u32 = 40;
const H: u32 = 30;

/// A clip-space vertex whose screen position is (sx, sy), at window depth from ndc z and with w.
fn clip_vertex(sx: f32, sy: f32, ndc_z: f32, w: f32) -> Vec4 {
    let ndc_x = 2.0 * sx / W as f32 - 1.0;
    let ndc_y = 1.0 - 2.0 * sy / H as f32;
    Vec4::new(ndc_x * w, ndc_y * w, ndc_z * w, w)
}

fn clip_triangle() -> impl Strategy<Value = [Vec4; 3]> {
    let v = || {
        (
            screen_coord(W as f32),
            screen_coord(H as f32),
            -0.9f32..0.9,
            0.3f32..4.0,
        )
            .prop_map(|(x, y, z, w)| clip_vertex(x, y, z, w))
    };
    [v(), v(), v()]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// `raster::triangle` emits exactly the pixels the reference covers, each once, with weights
    /// and window depth equal to the reference's f64 values within WEIGHT_TOL and DEPTH_TOL, for
    /// perspective-correct and affine interpolation.
    #[test]
    fn prop_raster_triangle_matches_reference(clip in clip_triangle(), affine in any::<bool>()) {
        let vp = Viewport { width: W, height: H };
        let rect = Rect { x0: 0, y0: 0, x1: W, y1: H };
        let interp = if affine { Interpolation::Affine } else { Interpolation::Perspective };
        let mut frags: Vec<Fragment> = Vec::new();
        let stats = raster::triangle(clip, vp, rect, interp, |f| frags.push(f));
        let r = RefTri::new(clip, vp);
        prop_assert_eq!(stats.culled, r.area() == 0);
        let mut got = vec![None; (W * H) as usize];
        for f in &frags {
            let i = (f.y * W + f.x) as usize;
            prop_assert!(got[i].is_none(), "pixel ({}, {}) emitted twice", f.x, f.y);
            got[i] = Some(*f);
        }
        for y in 0..H {
            for x in 0..W {
                let want = r.covers(x as i64, y as i64);
                let have = got[(y * W + x) as usize];
                prop_assert_eq!(want.is_some(), have.is_some(), "coverage differs at ({}, {}): reference {:?}", x, y, want);
                if let (Some(lambda), Some(f)) = (want, have) {
                    let w = if affine { lambda } else { r.perspective(lambda) };
                    for k in 0..3 {
                        prop_assert!((f.weights[k] - w[k] as f32).abs() <= WEIGHT_TOL,
                            "weight {} at ({}, {}): {} vs reference {}", k, x, y, f.weights[k], w[k]);
                    }
                    prop_assert!((f.z - r.depth(lambda) as f32).abs() <= DEPTH_TOL);
                }
            }
        }
    }
}

/// A perspective camera at distance `dist` from the origin looking at it, and its basis
/// (right, up, forward) as `view_from_world` builds it.
fn camera(dir: Vec3, dist: f32, fovy_deg: f32) -> (Camera, [Vec3; 3]) {
    let up = if dir.cross(Vec3::Y).length() > 0.2 {
        Vec3::Y
    } else {
        Vec3::X
    };
    let cam = Camera::new(
        dir * dist,
        Vec3::ZERO,
        up,
        Projection::Perspective {
            fovy: fovy_deg.to_radians(),
        },
        0.1,
        100.0,
    )
    .expect("valid camera");
    let f = cam.forward();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    (cam, [s, u, f])
}

/// Triangles given in view coordinates (x right, y up, positive depth ahead), triangle i in its
/// own depth slab [4 + i, 4.6 + i] so that no two intersect and the depth order at every pixel is
/// decided far above f32 precision.
fn view_triangles() -> impl Strategy<Value = Vec<[Vec3; 3]>> {
    let v = (-2.5f32..2.5, -2.0f32..2.0, 0.0f32..0.6);
    prop::collection::vec([v.clone(), v.clone(), v], 1..7).prop_map(|ts| {
        ts.into_iter()
            .enumerate()
            .map(|(i, t)| t.map(|(x, y, d)| Vec3::new(x, y, 4.0 + i as f32 + d)))
            .collect()
    })
}

fn shading() -> impl Strategy<Value = Shading> {
    prop_oneof![
        Just(Shading::Flat),
        Just(Shading::Gouraud),
        Just(Shading::Phong)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// `render` end to end against the reference: coverage counts (before the depth test) and the
    /// visible primitive id match exactly at every pixel; colour matches within COLOR_TOL, for
    /// each shading model, any thread count, a point and a directional light and Phong or
    /// Blinn-Phong highlights.
    #[test]
    fn prop_render_matches_reference(
        tris in view_triangles(),
        dir in unit_vec3(),
        fovy in 30.0f32..70.0,
        shading in shading(),
        blinn in any::<bool>(),
        threads in 1usize..4,
        normals_seed in prop::collection::vec(unit_vec3(), 21),
        light_pos in vec3_in(-8.0, 8.0),
    ) {
        let (cam, [s, u, f]) = camera(dir, 9.0, fovy);
        // View coordinates → world: eye + x s + y u + depth f.
        let positions: Vec<Vec3> = tris.iter().flatten().map(|v| cam.eye + v.x * s + v.y * u + v.z * f).collect();
        let faces: Vec<[u32; 3]> = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        // Vertex normals near the facet normal (a varied field whose interpolation never comes
        // close to zero length, where renormalisation would amplify any rounding).
        let normals: Vec<Vec3> = (0..positions.len())
            .map(|i| {
                let t = 3 * (i / 3);
                let facet = (positions[t + 1] - positions[t]).cross(positions[t + 2] - positions[t]).normalize_or_zero();
                (facet + 0.6 * normals_seed[i % normals_seed.len()]).normalize_or(facet)
            })
            .collect();
        let mesh = Mesh::from_triangles(positions.clone(), &faces).expect("valid mesh")
            .with_normals(normals.clone()).expect("valid normals");
        let lighting = Lighting {
            ambient: Vec3::splat(0.1),
            lights: vec![
                Light::point(light_pos, Vec3::new(1.0, 0.9, 0.8)),
                Light::directional(Vec3::new(0.3, 1.0, 0.5), Vec3::splat(0.6)).expect("non-zero"),
            ],
            specular: if blinn { Specular::BlinnPhong } else { Specular::Phong },
            depth_cue: None,
        };
        let mat = Material::PLASTIC;
        let scene = Scene::single(mesh, mat, cam, lighting.clone(), W, H);
        let opts = RenderOptions { threads, ..RenderOptions::DEFAULT.with_shading(shading) };
        let out = shadelab_core::render(&scene, &opts).expect("renders");
        prop_assume!(out.stats.zero_area_faces == 0);
        prop_assert_eq!(out.primitives.len(), tris.len());

        let vp = Viewport { width: W, height: H };
        let clip_from_world = cam.clip_from_view(W as f32 / H as f32) * cam.view_from_world();
        let clip: Vec<Vec4> = positions.iter().map(|p| clip_from_world * p.extend(1.0)).collect();
        let refs: Vec<RefTri> = (0..tris.len()).map(|i| RefTri::new([clip[3 * i], clip[3 * i + 1], clip[3 * i + 2]], vp)).collect();
        let shade = |p: Vec3, n: Vec3| lighting.shade(&mat, p, n, cam.to_viewer(p), cam.eye_depth(p));
        for y in 0..H {
            for x in 0..W {
                let i = (y * W + x) as usize;
                let mut count = 0u8;
                let mut best: Option<(f64, usize, [f64; 3])> = None;
                for (t, r) in refs.iter().enumerate() {
                    if let Some(lambda) = r.covers(x as i64, y as i64) {
                        count += 1;
                        let z = r.depth(lambda);
                        if best.is_none_or(|b| z < b.0) {
                            best = Some((z, t, lambda));
                        }
                    }
                }
                prop_assert_eq!(out.fb.coverage[i], count, "coverage at ({}, {})", x, y);
                let want_prim = best.map_or(NO_PRIM, |b| b.1 as u32);
                prop_assert_eq!(out.fb.prim[i], want_prim, "primitive at ({}, {})", x, y);
                let Some((_, t, lambda)) = best else { continue };
                let w = refs[t].perspective(lambda);
                let vid = [3 * t, 3 * t + 1, 3 * t + 2];
                let lerp = |a: &dyn Fn(usize) -> Vec3| -> Vec3 {
                    let v: [f64; 3] = (0..3).fold([0.0; 3], |acc, k| {
                        let q = a(vid[k]);
                        [acc[0] + w[k] * q.x as f64, acc[1] + w[k] * q.y as f64, acc[2] + w[k] * q.z as f64]
                    });
                    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
                };
                let want = match shading {
                    Shading::Flat => {
                        let p = vid.map(|v| positions[v]);
                        let facet = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                        shade((p[0] + p[1] + p[2]) / 3.0, facet)
                    }
                    Shading::Gouraud => lerp(&|v| shade(positions[v], normals[v].normalize()).clamp(Vec3::ZERO, Vec3::ONE)),
                    Shading::Phong => {
                        let p = lerp(&|v| positions[v]);
                        let n = lerp(&|v| normals[v].normalize());
                        let n = n.try_normalize().unwrap_or(out.primitives[t].facet_normal);
                        shade(p, n)
                    }
                };
                let err = (out.fb.color[i] - want).abs().max_element();
                prop_assert!(err <= COLOR_TOL, "{:?} colour at ({}, {}): {} vs reference {} (error {})",
                    shading, x, y, out.fb.color[i], want, err);
            }
        }
    }
}
