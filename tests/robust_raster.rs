//! Robustness properties of the rasterizer under any camera, on small images (32×24)
//! so that each property runs 1 000 cases:
//!
//! - watertight coverage of closed meshes (octahedron, subdivided cube, UV sphere, icosphere,
//!   torus) seen from random eyes outside the mesh, with random targets, perspective (fovy
//!   10°–150°) and orthographic projections, eyes from 0.001 to 5 units off the surface (so
//!   that vertices beside the eye leave the guard band and shared edges are clipped);
//! - no write outside the image: buffers keep their size, pixels outside the projected bounds
//!   stay background, and the result does not depend on the thread count (bands);
//! - depth-test order independence: the same visible faces, colours and depths when the faces
//!   are submitted reversed or shuffled, except at exact depth ties (detected, excluded);
//! - near-plane clipping never produces NaN: triangles crossing the near plane, behind the eye,
//!   through the eye, with huge or tiny coordinates; and arbitrary clip-space input to
//!   `raster::triangle` (w ≤ 0, w = 0, ±∞, NaN).
//!
//! `crates/shadelab-core/tests/it/coverage.rs` already checks coverage 0/2 for an octahedron and
//! subdivided cubes seen by a perspective camera aimed at the origin from 4–8 units, and exact
//! ties on a pixel-aligned bipyramid; this file covers what it does not: orthographic cameras,
//! off-centre targets, eyes close to the surface (guard-band clipping of shared edges), UV
//! spheres and icospheres, a non-convex torus, front faces counted apart from back faces.
//!
//! # Pixel centres exactly on an edge (also on a silhouette)
//! Coverage is decided on exact integer edge functions of the snapped vertices with the top-left
//! tie rule. For an edge with direction (dx, dy) the rule takes a centre on the edge iff
//! `dy < 0 || (dy == 0 && dx > 0)` (edge functions positive inside), which is exactly the sign of
//! the edge function at the perturbed point p + (ε, ε²) for an infinitesimal ε. So the
//! rasterizer point-samples every snapped triangle at p + (ε, ε²), a point that lies on no edge
//! of positive length. It follows, with no exclusion at all, that for a closed mesh (every edge
//! used once in each direction) whose triangles are not clipped on screen, the number of
//! triangles covering any centre is even, and the front-facing count equals the back-facing one
//! (the winding numbers of the triangles' boundaries around p + (ε, ε²) sum to zero). In
//! particular a centre exactly on a silhouette edge is taken by both faces that share the edge or
//! by neither: coverage 0 or 2 there, never 1. These two identities are checked at every pixel.
//! Only the comparison with the exact (unsnapped) silhouette needs a margin: snapping moves a
//! vertex by at most √2/512 px, so centres within [`HULL_MARGIN_PX`] of the exact silhouette are
//! not required to be 0 or 2-inside; and a face nearly edge-on whose snapped orientation differs
//! from its exact one folds the surface locally (coverage 4 or front 2 there is correct
//! behaviour of a conformant rasterizer): pixels covered by such a face, or by a face the guard
//! band clips (whose sub-triangles this test does not rebuild), are left out of the front/back
//! and silhouette checks, but never out of the parity check.

use proptest::prelude::*;
use proptest::test_runner::Config;
use shadelab_core::glam::{Mat4, Vec3, Vec4};
use shadelab_core::illum::unit_normal;
use shadelab_core::raster::{self, GUARD, Interpolation, Rect, Viewport};
use shadelab_core::{
    Camera, Framebuffer, Light, Lighting, Material, Mesh, NO_PRIM, PolygonMode, Projection,
    RenderOptions, Scene, Shading, render,
};

const W: u32 = 32;
const H: u32 = 24;

/// Cases per property (at least 1 000, the acceptance bound); `ROBUST_RASTER_CASES=N` runs more
/// (never fewer) for a longer local search.
const CASES: u32 = 1000;

fn cases() -> u32 {
    std::env::var("ROBUST_RASTER_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES)
        .max(CASES)
}

/// Snapping to 1/256 px moves each vertex by at most 1/512 px per axis (√2/512 ≈ 0.0028 px); a
/// centre farther than this from the exact silhouette is decided inside or outside.
const HULL_MARGIN_PX: f64 = 1.0 / 64.0;

/// Sub-pixel units per pixel (the rasterizer's).
const SUB: f64 = raster::SUBPIXELS_PER_PX;

/// Sum of the weights of a fragment is 1 up to f32 rounding of the perspective division (planes
/// are evaluated in f64, the weights rounded to f32 and divided by an interpolated 1/w).
const WEIGHT_SUM_TOL: f32 = 1e-4;

/// Rounding of the weights themselves, relative to their size: each weight is rounded to f32 once
/// (half an ulp, 2⁻²⁴ of it) and the four are summed in f32 (three more roundings), so the sum of
/// weights w can miss 1 by up to 4 · 2⁻²⁴ · Σ|w| beyond [`WEIGHT_SUM_TOL`]. This matters only for
/// affine (screen-linear) weights of a triangle clipped where its clipped edge is nearly a point
/// on screen: GL's noperspective rule extrapolates them to magnitudes of 10⁵ and more (docs/model.md
/// §2, clipping), exactly in f64 but not in f32.
const WEIGHT_ROUNDING_REL: f32 = 2.0 * f32::EPSILON;

/// Whether a fragment's weights sum to 1 within what f32 can hold of them.
fn weights_sum_to_one(weights: &[f32; 4]) -> bool {
    let sum: f32 = weights.iter().sum();
    let size: f32 = weights.iter().map(|w| w.abs()).sum();
    (sum - 1.0).abs() <= WEIGHT_SUM_TOL + WEIGHT_ROUNDING_REL * size
}

fn config() -> Config {
    Config {
        cases: cases(),
        max_global_rejects: 20 * cases(),
        ..Config::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Meshes.

/// Octahedron with outward counter-clockwise faces.
fn octahedron() -> Mesh {
    let p = vec![Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let t = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    Mesh::from_triangles(p, &t).expect("valid octahedron")
}

/// Cube [−1, 1]³ with each face split into k × k quads (polygon faces, fan-triangulated by the
/// renderer), vertices welded on the integer lattice so that shared edges share vertices.
fn subdivided_cube(k: i32) -> Mesh {
    let mut pos: Vec<Vec3> = Vec::new();
    let mut ids = std::collections::HashMap::new();
    let mut faces = Vec::new();
    for axis in 0..3 {
        for sign in [-1i32, 1] {
            // Lattice coordinates in [−k, k]; (u, v, n) right-handed so that quads face outward.
            let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
            for j in 0..k {
                for i in 0..k {
                    let corner = |i: i32, j: i32| {
                        let mut c = [0i32; 3];
                        c[axis] = sign * k;
                        c[ua] = -k + 2 * i;
                        c[va] = -k + 2 * j;
                        c
                    };
                    let mut q = vec![
                        corner(i, j),
                        corner(i + 1, j),
                        corner(i + 1, j + 1),
                        corner(i, j + 1),
                    ];
                    if sign < 0 {
                        q.reverse();
                    }
                    let face: Vec<u32> = q
                        .into_iter()
                        .map(|c| {
                            *ids.entry(c).or_insert_with(|| {
                                pos.push(
                                    Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) / k as f32,
                                );
                                pos.len() as u32 - 1
                            })
                        })
                        .collect();
                    faces.push(face);
                }
            }
        }
    }
    Mesh::new(pos, &faces).expect("valid cube")
}

#[derive(Clone, Debug)]
enum Solid {
    Octahedron,
    Cube(i32),
    UvSphere(u32, u32),
    Icosphere(u32),
}

impl Solid {
    fn mesh(&self) -> Mesh {
        match *self {
            Solid::Octahedron => octahedron(),
            Solid::Cube(k) => subdivided_cube(k),
            Solid::UvSphere(s, r) => {
                shadelab_mesh::generate::uv_sphere(s, r)
                    .expect("uv sphere")
                    .mesh
            }
            Solid::Icosphere(k) => {
                shadelab_mesh::generate::icosphere(k)
                    .expect("icosphere")
                    .mesh
            }
        }
    }
}

fn solid() -> impl Strategy<Value = Solid> {
    prop_oneof![
        Just(Solid::Octahedron),
        (1i32..4).prop_map(Solid::Cube),
        (3u32..13, 2u32..9).prop_map(|(s, r)| Solid::UvSphere(s, r)),
        (0u32..2).prop_map(Solid::Icosphere),
    ]
}

/// A unit vector, uniform on the sphere.
fn unit_vec3() -> impl Strategy<Value = Vec3> + Clone {
    (-1.0f32..=1.0, 0.0f32..std::f32::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize()
    })
}

fn vec3_in(lo: f32, hi: f32) -> impl Strategy<Value = Vec3> + Clone {
    prop::array::uniform3(lo..hi).prop_map(Vec3::from_array)
}

/// A random rotation and non-uniform scale baked into the positions (keeps a convex mesh convex
/// and the faces' winding, since the scale is positive).
#[derive(Clone, Debug)]
struct Affine {
    axis: Vec3,
    angle: f32,
    scale: Vec3,
}

fn affine() -> impl Strategy<Value = Affine> {
    (unit_vec3(), -3.2f32..3.2, vec3_in(0.4, 1.6)).prop_map(|(axis, angle, scale)| Affine {
        axis,
        angle,
        scale,
    })
}

fn apply(mut mesh: Mesh, a: &Affine) -> Mesh {
    let m = Mat4::from_scale_rotation_translation(
        a.scale,
        shadelab_core::glam::Quat::from_axis_angle(a.axis, a.angle),
        Vec3::ZERO,
    );
    for p in &mut mesh.positions {
        *p = m.transform_point3(*p);
    }
    // Normals are not needed for coverage; drop them rather than transform them.
    mesh.normals.clear();
    mesh
}

// ---------------------------------------------------------------------------------------------
// Cameras that see a whole mesh in front of the near plane.

#[derive(Clone, Debug)]
enum Proj {
    /// Vertical field of view in degrees.
    Perspective(f32),
    /// log10 of the orthographic view height.
    Orthographic(f32),
}

#[derive(Clone, Debug)]
struct CamSpec {
    dir: Vec3,
    target: Vec3,
    up: Vec3,
    /// log10 of the distance from the eye to the nearest vertex, along the view axis.
    gap_log: f32,
    /// Near plane as a fraction of that distance.
    near_frac: f32,
    proj: Proj,
}

fn cam_spec() -> impl Strategy<Value = CamSpec> {
    let proj = prop_oneof![
        (10.0f32..150.0).prop_map(Proj::Perspective),
        (-1.3f32..0.9).prop_map(Proj::Orthographic),
    ];
    (
        unit_vec3(),
        vec3_in(-1.5, 1.5),
        unit_vec3(),
        -3.0f32..0.7,
        0.05f32..0.9,
        proj,
    )
        .prop_map(|(dir, target, up, gap_log, near_frac, proj)| CamSpec {
            dir,
            target,
            up,
            gap_log,
            near_frac,
            proj,
        })
}

/// A camera looking along `spec.dir` at `spec.target`, placed so that every vertex is at least
/// 10^gap_log in front of the eye (outside the mesh's slab, hence outside a closed mesh), with
/// the near plane in front of every vertex and the far plane behind every vertex. `None` if
/// `up` is nearly parallel to the view direction.
fn camera_for(spec: &CamSpec, positions: &[Vec3]) -> Option<Camera> {
    let d = spec.dir;
    if d.cross(spec.up).length() < 0.1 {
        return None;
    }
    let gap = 10f32.powf(spec.gap_log);
    let lo = positions
        .iter()
        .map(|&v| (v - spec.target).dot(d))
        .fold(f32::INFINITY, f32::min);
    let hi = positions
        .iter()
        .map(|&v| (v - spec.target).dot(d))
        .fold(f32::NEG_INFINITY, f32::max);
    // The eye is behind the target (s > 0, so the view direction is d) and at least `gap` in
    // from the plane through the nearest vertex.
    let s = (gap - lo).max(gap);
    let eye = spec.target - d * s;
    let near = (lo + s) * spec.near_frac;
    let far = (hi + s) * 1.25 + 1.0;
    let projection = match spec.proj {
        Proj::Perspective(deg) => Projection::Perspective {
            fovy: deg.to_radians(),
        },
        Proj::Orthographic(h) => Projection::Orthographic {
            height: 10f32.powf(h),
        },
    };
    Camera::new(eye, spec.target, spec.up, projection, near, far).ok()
}

// ---------------------------------------------------------------------------------------------
// A replica of the renderer's primitive stream, rasterized triangle by triangle.

/// Orientation of a triangle on screen as the rasterizer sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Orient {
    Pos,
    Neg,
    /// Clipped by a guard plane, snapped orientation differs from the exact one, or culled.
    Unknown,
}

struct Replica {
    /// Per pixel: (triangle index, window depth) of every fragment, in submission order.
    frags: Vec<Vec<(u32, f32)>>,
    orient: Vec<Orient>,
    /// Face of each triangle.
    face: Vec<u32>,
    /// Exact (unsnapped) screen positions of the vertices, None where w ≤ 0.
    screen: Vec<Option<[f64; 2]>>,
    /// Whether some triangle needed clipping.
    clipped: bool,
}

fn clip_from_world(cam: &Camera, w: u32, h: u32) -> Mat4 {
    // The renderer's expression, operation for operation (render.rs).
    cam.clip_from_view(w as f32 / h as f32) * cam.view_from_world()
}

/// Fan triangles of every face, in the renderer's order, with the renderer's clip coordinates
/// (identity instance transform), rasterized over the whole image.
fn replicate(mesh: &Mesh, cam: &Camera, w: u32, h: u32, interp: Interpolation) -> Replica {
    let m = clip_from_world(cam, w, h);
    let clip: Vec<Vec4> = mesh
        .positions
        .iter()
        .map(|&p| m * Mat4::IDENTITY.transform_point3(p).extend(1.0))
        .collect();
    let vp = Viewport {
        width: w,
        height: h,
    };
    let screen: Vec<Option<[f64; 2]>> = clip
        .iter()
        .map(|&c| {
            (c.w > 0.0)
                .then(|| vp.to_screen(c))
                .map(|s| [s.x as f64, s.y as f64])
        })
        .collect();
    let rect = Rect {
        x0: 0,
        y0: 0,
        x1: w,
        y1: h,
    };
    let mut r = Replica {
        frags: vec![Vec::new(); (w * h) as usize],
        orient: Vec::new(),
        face: Vec::new(),
        screen,
        clipped: false,
    };
    for f in 0..mesh.face_count() {
        let face = mesh.face(f);
        if unit_normal(mesh.face_normal_unnormalized(f)).is_none() {
            continue;
        }
        for k in 1..face.len() - 1 {
            let tri = [face[0], face[k], face[k + 1]];
            let p = tri.map(|c| mesh.positions[c as usize]);
            if unit_normal((p[1] - p[0]).cross(p[2] - p[0])).is_none() {
                continue;
            }
            let c = tri.map(|i| clip[i as usize]);
            let index = r.orient.len() as u32;
            let (o, clipped) = orientation(c, vp);
            r.orient.push(o);
            r.clipped |= clipped;
            r.face.push(f as u32);
            let frags = &mut r.frags;
            raster::triangle(c, vp, rect, interp, |fr| {
                frags[(fr.y * w + fr.x) as usize].push((index, fr.z));
            });
        }
    }
    r
}

/// Orientation as the rasterizer sees it, and whether the triangle needs clipping.
fn orientation(c: [Vec4; 3], vp: Viewport) -> (Orient, bool) {
    let clipped = c.iter().any(|c| {
        c.z + c.w < 0.0
            || c.w - c.z < 0.0
            || GUARD * c.w - c.x < 0.0
            || GUARD * c.w + c.x < 0.0
            || GUARD * c.w - c.y < 0.0
            || GUARD * c.w + c.y < 0.0
    });
    if clipped {
        return (Orient::Unknown, true);
    }
    let s = c.map(|c| vp.to_screen(c));
    let q = s.map(|v| (raster::snap_to_subpixel(v.x), raster::snap_to_subpixel(v.y)));
    let snapped = (q[1].0 - q[0].0) * (q[2].1 - q[0].1) - (q[1].1 - q[0].1) * (q[2].0 - q[0].0);
    let exact = (s[1].x as f64 - s[0].x as f64) * (s[2].y as f64 - s[0].y as f64)
        - (s[1].y as f64 - s[0].y as f64) * (s[2].x as f64 - s[0].x as f64);
    let o = match (snapped.signum(), exact > 0.0, exact < 0.0) {
        (1, true, _) => Orient::Pos,
        (-1, _, true) => Orient::Neg,
        _ => Orient::Unknown,
    };
    (o, false)
}

/// Convex hull (counter-clockwise, y up) by Andrew's monotone chain.
fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let order: Vec<[f64; 2]> = if pass == 0 {
            pts.clone()
        } else {
            pts.iter().rev().copied().collect()
        };
        for p in order {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Signed distance from `c` to the boundary of a convex polygon, positive inside.
fn inside_distance(hull: &[[f64; 2]], c: [f64; 2]) -> f64 {
    if hull.len() < 3 {
        return f64::NEG_INFINITY;
    }
    let mut d = f64::INFINITY;
    for k in 0..hull.len() {
        let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = (ex * ex + ey * ey).sqrt();
        d = d.min((ex * (c[1] - a[1]) - ey * (c[0] - a[0])) / len);
    }
    d
}

fn scene_of(mesh: Mesh, cam: Camera, w: u32, h: u32) -> Scene {
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::ONE)],
        ..Default::default()
    };
    let mut s = Scene::single(mesh, Material::PLASTIC, cam, lighting, w, h);
    s.background = Vec3::new(0.25, 0.5, 0.75);
    s
}

/// What the watertight checks saw, for the summary line.
#[derive(Default, Debug)]
struct Seen {
    cases: usize,
    parity_checked: usize,
    front_back_checked: usize,
    inside_checked: usize,
    triangles: usize,
    unknown_tris: usize,
    guard_cases: usize,
}

/// Coverage of a closed mesh: the renderer's coverage equals the replica's; every centre is
/// covered an even number of times; front = back wherever only triangles of known orientation
/// cover the centre; if `convex`, 2 (one front, one back) inside the exact silhouette by more
/// than the margin and 0 outside it by as much.
fn check_closed(
    mesh: &Mesh,
    cam: Camera,
    interp: Interpolation,
    convex: bool,
) -> Result<Seen, TestCaseError> {
    let options = RenderOptions {
        interpolation: interp,
        ..RenderOptions::DEFAULT.with_shading(Shading::Flat)
    };
    let out = render(&scene_of(mesh.clone(), cam, W, H), &options).expect("renders");
    prop_assert_eq!(out.stats.zero_area_faces, 0);
    let rep = replicate(mesh, &cam, W, H, interp);
    prop_assert_eq!(
        rep.orient.len(),
        out.primitives.len(),
        "replica and renderer disagree on the primitives"
    );
    for (k, p) in out.primitives.iter().enumerate() {
        prop_assert_eq!(p.face, rep.face[k]);
    }
    // The construction keeps every vertex in front of the near plane.
    let screen: Vec<[f64; 2]> = rep
        .screen
        .iter()
        .map(|s| s.expect("every vertex in front of the eye"))
        .collect();
    let hull = convex_hull(screen.iter().map(|p| [p[0], -p[1]]).collect());
    let mut seen = Seen {
        triangles: rep.orient.len(),
        unknown_tris: rep.orient.iter().filter(|&&o| o == Orient::Unknown).count(),
        guard_cases: rep.clipped as usize,
        ..Seen::default()
    };
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            let frags = &rep.frags[i];
            let total = frags.len();
            prop_assert_eq!(
                out.fb.coverage[i] as usize,
                total,
                "renderer vs replica coverage at ({}, {})",
                x,
                y
            );
            prop_assert!(
                total.is_multiple_of(2),
                "odd coverage {} at ({}, {}): a crack or an overlap",
                total,
                x,
                y
            );
            seen.parity_checked += 1;
            let known = frags
                .iter()
                .all(|&(t, _)| rep.orient[t as usize] != Orient::Unknown);
            let pos = frags
                .iter()
                .filter(|&&(t, _)| rep.orient[t as usize] == Orient::Pos)
                .count();
            let neg = frags
                .iter()
                .filter(|&&(t, _)| rep.orient[t as usize] == Orient::Neg)
                .count();
            if known {
                prop_assert_eq!(pos, neg, "front {} ≠ back {} at ({}, {})", pos, neg, x, y);
                seen.front_back_checked += 1;
            }
            if convex {
                let d = inside_distance(&hull, [x as f64 + 0.5, -(y as f64 + 0.5)]);
                if d < -HULL_MARGIN_PX {
                    prop_assert_eq!(
                        total,
                        0,
                        "({}, {}) is {} px outside the silhouette",
                        x,
                        y,
                        -d
                    );
                } else if d > HULL_MARGIN_PX && known {
                    prop_assert_eq!(
                        (pos, neg),
                        (1, 1),
                        "({}, {}) is {} px inside the silhouette",
                        x,
                        y,
                        d
                    );
                    seen.inside_checked += 1;
                }
            }
        }
    }
    Ok(seen)
}

/// Run a watertightness property over `CASES` cases and print what the checks saw.
fn run_closed<S: Strategy>(
    name: &str,
    strategy: S,
    case: impl Fn(S::Value) -> Result<Seen, TestCaseError>,
) {
    let mut runner = proptest::test_runner::TestRunner::new(config());
    let total = std::cell::Cell::new(Seen::default());
    let result = runner.run(&strategy, |v| {
        let seen = case(v)?;
        let mut t = total.take();
        t.cases += 1;
        t.inside_checked += seen.inside_checked;
        t.parity_checked += seen.parity_checked;
        t.front_back_checked += seen.front_back_checked;
        t.triangles += seen.triangles;
        t.unknown_tris += seen.unknown_tris;
        t.guard_cases += seen.guard_cases;
        total.set(t);
        Ok(())
    });
    let t = total.take();
    eprintln!(
        "{name}: {} cases passed (last run, after rejections and shrinking); centres checked: parity {}, \
         front = back {}, one front + one back inside the silhouette {}; triangles {} of which {} of \
         unknown orientation (clipped or flipped by snapping); cases with guard-band clipping {}",
        t.cases,
        t.parity_checked,
        t.front_back_checked,
        t.inside_checked,
        t.triangles,
        t.unknown_tris,
        t.guard_cases
    );
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}

/// A closed convex mesh (octahedron, subdivided cube, UV sphere, icosphere) under a random
/// rotation and non-uniform scale, seen by a random perspective or orthographic camera from
/// anywhere outside it (0.001 to 5 units off its nearest point, random target): every centre is
/// covered an even number of times, as often by front as by back faces; exactly once by each
/// inside the silhouette, never outside it (see the module docs for centres on edges).
#[test]
fn prop_closed_convex_mesh_covers_silhouette_twice() {
    run_closed(
        "prop_closed_convex_mesh_covers_silhouette_twice",
        (solid(), affine(), cam_spec(), any::<bool>()),
        |(s, a, spec, affine_interp)| {
            let mesh = apply(s.mesh(), &a);
            let cam = camera_for(&spec, &mesh.positions);
            prop_assume!(cam.is_some());
            let interp = if affine_interp {
                Interpolation::Affine
            } else {
                Interpolation::Perspective
            };
            check_closed(&mesh, cam.unwrap(), interp, true)
        },
    );
}

/// A torus (closed, not convex: rays cross it 0, 2 or 4 times) under the same cameras: coverage
/// is even everywhere and front = back wherever orientations are known.
#[test]
fn prop_closed_torus_coverage_is_even() {
    run_closed(
        "prop_closed_torus_coverage_is_even",
        (3u32..14, 3u32..9, affine(), cam_spec()),
        |(seg, rings, a, spec)| {
            let mesh = apply(
                shadelab_mesh::generate::torus(seg, rings)
                    .expect("torus")
                    .mesh,
                &a,
            );
            let cam = camera_for(&spec, &mesh.positions);
            prop_assume!(cam.is_some());
            check_closed(&mesh, cam.unwrap(), Interpolation::Perspective, false)
        },
    );
}

// ---------------------------------------------------------------------------------------------
// No write outside the image.

/// A triangle or quad soup placed in camera coordinates: each vertex at a depth in front of the
/// near plane (some beyond the far plane, which clips them), lateral offsets up to 40× the view
/// half-size so that some leave the guard band.
#[derive(Clone, Debug)]
struct Soup {
    /// (depth fraction of far, lateral x, lateral y) per vertex, in units of the view half-size.
    verts: Vec<(f32, f32, f32)>,
    /// Faces: three or four vertex indices (modulo the vertex count).
    faces: Vec<Vec<usize>>,
}

fn lateral() -> impl Strategy<Value = f32> {
    prop_oneof![8 => -1.5f32..1.5, 1 => -40.0f32..40.0]
}

fn soup(max_faces: usize) -> impl Strategy<Value = Soup> {
    (
        prop::collection::vec((0.0f32..1.3, lateral(), lateral()), 3..16),
        prop::collection::vec(prop::collection::vec(0usize..64, 3..5), 1..max_faces),
    )
        .prop_map(|(verts, faces)| Soup { verts, faces })
}

/// World positions of a soup for `cam`: depth in (near, 1.3 far), lateral offsets scaled by the
/// view's half-size at that depth (perspective) or the ortho half-height.
fn soup_positions(s: &Soup, cam: &Camera, aspect: f32) -> Vec<Vec3> {
    let f = cam.forward();
    let side = f.cross(cam.up).normalize();
    let up = side.cross(f);
    s.verts
        .iter()
        .map(|&(t, x, y)| {
            let depth = cam.near + (cam.far - cam.near) * t + 1e-3;
            let half = match cam.projection {
                Projection::Perspective { fovy } => depth * (0.5 * fovy).tan(),
                Projection::Orthographic { height } => 0.5 * height,
            };
            cam.eye + f * depth + side * (x * half * aspect) + up * (y * half)
        })
        .collect()
}

fn soup_mesh(s: &Soup, positions: Vec<Vec3>) -> Option<Mesh> {
    let n = positions.len();
    let faces: Vec<Vec<u32>> = s
        .faces
        .iter()
        .map(|f| f.iter().map(|&i| (i % n) as u32).collect())
        .collect();
    let scalars = (0..n).map(|i| i as f32 / n as f32).collect();
    Mesh::new(positions, &faces)
        .ok()?
        .with_scalars(scalars)
        .ok()
}

fn simple_camera(dir: Vec3, dist: f32, ortho: bool) -> Option<Camera> {
    let up = if dir.cross(Vec3::Y).length() > 0.2 {
        Vec3::Y
    } else {
        Vec3::X
    };
    let projection = if ortho {
        Projection::Orthographic { height: 3.0 }
    } else {
        Projection::Perspective {
            fovy: 50f32.to_radians(),
        }
    };
    Camera::new(dir * dist, Vec3::ZERO, up, projection, 0.5, 2.0 * dist).ok()
}

fn shading_of(k: u8) -> Shading {
    [Shading::Flat, Shading::Gouraud, Shading::Phong][k as usize % 3]
}

/// The bits of every buffer: colour, depth, primitive, coverage, scalar, eye depth.
type FbBits = (
    Vec<[u32; 3]>,
    Vec<u32>,
    Vec<u32>,
    Vec<u8>,
    Vec<u32>,
    Vec<u32>,
);

fn bits(fb: &Framebuffer) -> FbBits {
    (
        fb.color
            .iter()
            .map(|c| c.to_array().map(f32::to_bits))
            .collect(),
        fb.depth.iter().map(|d| d.to_bits()).collect(),
        fb.prim.clone(),
        fb.coverage.clone(),
        fb.scalar.iter().map(|d| d.to_bits()).collect(),
        fb.eye_depth.iter().map(|d| d.to_bits()).collect(),
    )
}

proptest! {
    #![proptest_config(config())]

    /// Triangles and quads anywhere in front of the near plane (some huge on screen, some beyond
    /// the far plane), any image size from 1×1 to 40×30, any shading, interpolation, polygon
    /// mode and 1–4 threads: every buffer keeps width × height entries; every pixel whose centre
    /// is outside the bounding box of the projected vertices (widened by the snapping error) keeps
    /// the background (colour, depth 1, no primitive, coverage 0, eye depth ∞, scalar NaN); and
    /// the buffers are bit-identical to a one-thread render.
    #[test]
    fn prop_no_write_outside_projected_bounds(
        s in soup(12), dir in unit_vec3(), dist in 2.0f32..8.0, ortho in any::<bool>(),
        w in 1u32..=40, h in 1u32..=30, shading in any::<u8>(), affine_interp in any::<bool>(),
        scanline in any::<bool>(), threads in 2usize..=4,
    ) {
        let cam = simple_camera(dir, dist, ortho);
        prop_assume!(cam.is_some());
        let cam = cam.unwrap();
        let positions = soup_positions(&s, &cam, w as f32 / h as f32);
        let mesh = soup_mesh(&s, positions.clone());
        prop_assume!(mesh.is_some());
        let options = RenderOptions {
            interpolation: if affine_interp { Interpolation::Affine } else { Interpolation::Perspective },
            polygon_mode: if scanline { PolygonMode::Scanline } else { PolygonMode::Triangulate },
            threads,
            ..RenderOptions::DEFAULT.with_shading(shading_of(shading))
        };
        let scene = scene_of(mesh.unwrap(), cam, w, h);
        let out = render(&scene, &options).expect("renders");
        let fb = &out.fb;
        let n = (w * h) as usize;
        prop_assert_eq!((fb.width, fb.height), (w, h));
        prop_assert_eq!(
            [
                fb.color.len(), fb.depth.len(), fb.prim.len(),
                fb.coverage.len(), fb.scalar.len(), fb.eye_depth.len(),
            ],
            [n; 6]
        );
        // Bounding box of the projected vertices (all are in front of the eye).
        let m = clip_from_world(&cam, w, h);
        let vp = Viewport { width: w, height: h };
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for &p in &positions {
            let c = m * p.extend(1.0);
            prop_assert!(c.w > 0.0);
            let s = vp.to_screen(c);
            for (k, v) in [s.x as f64, s.y as f64].into_iter().enumerate() {
                lo[k] = lo[k].min(v);
                hi[k] = hi[k].max(v);
            }
        }
        let widen = 1.0 / SUB;
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let outside = cx < lo[0] - widen || cx > hi[0] + widen
                    || cy < lo[1] - widen || cy > hi[1] + widen;
                let i = (y * w + x) as usize;
                if fb.prim[i] != NO_PRIM {
                    prop_assert!((fb.prim[i] as usize) < out.primitives.len());
                }
                if outside {
                    prop_assert_eq!(
                        fb.color[i].to_array().map(f32::to_bits),
                        scene.background.to_array().map(f32::to_bits)
                    );
                    prop_assert_eq!(fb.depth[i], 1.0);
                    prop_assert_eq!(fb.prim[i], NO_PRIM);
                    prop_assert_eq!(fb.coverage[i], 0);
                    prop_assert_eq!(fb.eye_depth[i], f32::INFINITY);
                    prop_assert!(fb.scalar[i].is_nan());
                }
            }
        }
        let one = render(&scene, &RenderOptions { threads: 1, ..options }).expect("renders");
        prop_assert!(bits(&one.fb) == bits(fb), "{} threads differ from one thread", threads);
    }
}

// ---------------------------------------------------------------------------------------------
// Depth-test order independence.

#[derive(Clone, Debug)]
enum Order {
    Reversed,
    /// A permutation (shuffled indices).
    Shuffled(Vec<usize>),
}

/// Opaque geometry: a random triangle soup in [−1, 1]³ (intersecting triangles; some exact
/// duplicates, which tie everywhere they cover), optionally with a closed solid.
#[derive(Clone, Debug)]
struct Opaque {
    tris: Vec<[Vec3; 3]>,
    duplicates: Vec<usize>,
    solid: Option<Solid>,
}

fn opaque() -> impl Strategy<Value = Opaque> {
    (
        prop::collection::vec(prop::array::uniform3(vec3_in(-1.2, 1.2)), 1..16),
        prop::collection::vec(0usize..16, 0..3),
        prop::option::of(solid()),
    )
        .prop_map(|(tris, duplicates, solid)| Opaque {
            tris,
            duplicates,
            solid,
        })
}

fn opaque_faces(o: &Opaque) -> (Vec<Vec3>, Vec<Vec<u32>>) {
    let mut pos = Vec::new();
    let mut faces = Vec::new();
    for t in &o.tris {
        let b = pos.len() as u32;
        pos.extend_from_slice(t);
        faces.push(vec![b, b + 1, b + 2]);
    }
    for &d in &o.duplicates {
        let f = faces[d % o.tris.len()].clone();
        faces.push(f);
    }
    if let Some(s) = &o.solid {
        let m = s.mesh();
        let b = pos.len() as u32;
        pos.extend(m.positions.iter().map(|&p| 0.8 * p));
        faces.extend(
            m.faces()
                .map(|f| f.iter().map(|&i| i + b).collect::<Vec<u32>>()),
        );
    }
    (pos, faces)
}

fn order_strategy(n: usize) -> impl Strategy<Value = Order> {
    prop_oneof![
        Just(Order::Reversed),
        Just((0..n).collect::<Vec<usize>>())
            .prop_shuffle()
            .prop_map(Order::Shuffled),
    ]
}

proptest! {
    #![proptest_config(config())]

    /// Opaque faces (intersecting triangles, duplicates, a closed solid) submitted in reversed or
    /// shuffled order give the same visible face, colour, depth, eye depth and scalar at every
    /// pixel, except where two different triangles reach the minimum depth with equal window
    /// depths (exact ties: then the less-than test keeps the first one submitted). Ties are
    /// found by rasterizing every triangle of the original order on its own.
    #[test]
    fn prop_depth_test_is_order_independent(
        (o, order) in opaque().prop_flat_map(|o| {
            let n = opaque_faces(&o).1.len();
            (Just(o), order_strategy(n))
        }),
        dir in unit_vec3(), dist in 1.5f32..6.0, ortho in any::<bool>(), shading in any::<u8>(),
        affine_interp in any::<bool>(),
    ) {
        let (pos, faces) = opaque_faces(&o);
        let perm: Vec<usize> = match &order {
            Order::Reversed => (0..faces.len()).rev().collect(),
            Order::Shuffled(p) => p.clone(),
        };
        let permuted: Vec<Vec<u32>> = perm.iter().map(|&k| faces[k].clone()).collect();
        let a = Mesh::new(pos.clone(), &faces);
        prop_assume!(a.is_ok());
        let scalars: Vec<f32> = (0..pos.len()).map(|i| (i % 7) as f32 / 7.0).collect();
        // Explicit vertex normals: the renderer's fallback normals sum face normals in face order,
        // so they (and Gouraud/Phong colours) change in the last bit with the face order.
        let a = a.unwrap();
        let normals = shadelab_core::render::fallback_normals(&a);
        let a = a.with_scalars(scalars.clone()).expect("scalars")
            .with_normals(normals.clone()).expect("normals");
        let b = Mesh::new(pos, &permuted).expect("same faces").with_scalars(scalars).expect("scalars")
            .with_normals(normals).expect("normals");
        let cam = simple_camera(dir, dist, ortho);
        prop_assume!(cam.is_some());
        let cam = cam.unwrap();
        let interp = if affine_interp { Interpolation::Affine } else { Interpolation::Perspective };
        let options = RenderOptions {
            interpolation: interp,
            ..RenderOptions::DEFAULT.with_shading(shading_of(shading))
        };
        let ra = render(&scene_of(a.clone(), cam, W, H), &options).expect("renders");
        let rb = render(&scene_of(b, cam, W, H), &options).expect("renders");
        let rep = replicate(&a, &cam, W, H, interp);
        prop_assert_eq!(rep.face.len(), ra.primitives.len());
        let mut ties = 0;
        for i in 0..(W * H) as usize {
            // The renderer accepts fragments with depth in [0, 1) under the less-than test.
            let accepted = rep.frags[i].iter().filter(|&&(_, z)| (0.0..1.0).contains(&z));
            let zmin = accepted.clone().map(|&(_, z)| z).fold(f32::INFINITY, f32::min);
            if accepted.filter(|&&(_, z)| z == zmin).count() > 1 {
                ties += 1;
                continue;
            }
            let face_a = (ra.fb.prim[i] != NO_PRIM)
                .then(|| ra.primitives[ra.fb.prim[i] as usize].face as usize);
            let face_b = (rb.fb.prim[i] != NO_PRIM)
                .then(|| perm[rb.primitives[rb.fb.prim[i] as usize].face as usize]);
            prop_assert_eq!(face_a, face_b, "visible face at pixel {}", i);
            prop_assert_eq!(
                ra.fb.color[i].to_array().map(f32::to_bits),
                rb.fb.color[i].to_array().map(f32::to_bits),
                "colour at pixel {}", i
            );
            prop_assert_eq!(ra.fb.depth[i].to_bits(), rb.fb.depth[i].to_bits());
            prop_assert_eq!(ra.fb.eye_depth[i].to_bits(), rb.fb.eye_depth[i].to_bits());
            prop_assert_eq!(ra.fb.scalar[i].to_bits(), rb.fb.scalar[i].to_bits());
        }
        // Exact duplicates tie wherever they are the nearest surface.
        let _ = ties;
    }
}

// ---------------------------------------------------------------------------------------------
// Near-plane clipping: no NaN.

/// A coordinate offset: mostly moderate, sometimes exactly zero or extreme.
fn offset() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -3.0f32..3.0,
        1 => Just(0.0f32),
        1 => prop::sample::select(vec![1e-30f32, -1e-30, 1e-7, -1e-7, 1e6, -1e6, 1e18, -1e18, 1e30, -1e30]),
    ]
}

/// A vertex relative to the eye, in the camera frame (depth along the view axis, side, up):
/// anywhere around the eye (behind it, on its plane, on the near plane, at the eye itself).
fn eye_relative() -> impl Strategy<Value = (f32, f32, f32)> {
    prop_oneof![
        6 => (offset(), offset(), offset()),
        1 => (Just(0.0f32), offset(), offset()),
        1 => (Just(f32::NAN), offset(), offset()),
        1 => Just((0.0f32, 0.0f32, 0.0f32)),
    ]
}

/// Arbitrary clip-space coordinates, including w ≤ 0, w = ±0, ±∞ and NaN.
fn clip_coord() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -4.0f32..4.0,
        1 => Just(0.0f32),
        1 => Just(-0.0f32),
        1 => prop::sample::select(vec![
            1e-30f32, -1e-30, 1e-7, 1e6, -1e6, 1e30, -1e30, 3e38, -3e38, f32::MAX, f32::MIN,
            f32::INFINITY, f32::NEG_INFINITY, f32::NAN, f32::MIN_POSITIVE,
        ]),
    ]
}

proptest! {
    #![proptest_config(config())]

    /// Triangles and quads with vertices anywhere around the eye (behind it, on its plane, on the
    /// near plane — marked by a NaN depth in the strategy —, at the eye, with huge and tiny
    /// offsets), perspective or orthographic, every shading model, interpolation and polygon
    /// mode: every covered pixel has a finite colour, a depth in [0, 1], a finite eye depth and
    /// a finite interpolated scalar; uncovered pixels keep the background.
    #[test]
    fn prop_near_plane_clipping_gives_finite_pixels(
        verts in prop::collection::vec(eye_relative(), 3..10),
        faces in prop::collection::vec(prop::collection::vec(0usize..32, 3..5), 1..10),
        dir in unit_vec3(), ortho in any::<bool>(), shading in any::<u8>(),
        affine_interp in any::<bool>(), scanline in any::<bool>(),
    ) {
        let cam = simple_camera(dir, 4.0, ortho);
        prop_assume!(cam.is_some());
        let cam = cam.unwrap();
        let f = cam.forward();
        let side = f.cross(cam.up).normalize();
        let up = side.cross(f);
        let positions: Vec<Vec3> = verts
            .iter()
            .map(|&(d, x, y)| {
                let d = if d.is_nan() { cam.near } else { d };
                cam.eye + f * d + side * x + up * y
            })
            .collect();
        let n = positions.len();
        let faces: Vec<Vec<u32>> =
            faces.iter().map(|f| f.iter().map(|&i| (i % n) as u32).collect()).collect();
        let mesh = Mesh::new(positions, &faces);
        prop_assume!(mesh.is_ok());
        let scalars: Vec<f32> = (0..n).map(|i| i as f32 / n as f32).collect();
        let mesh = mesh.unwrap().with_scalars(scalars).expect("scalars");
        let options = RenderOptions {
            interpolation: if affine_interp { Interpolation::Affine } else { Interpolation::Perspective },
            polygon_mode: if scanline { PolygonMode::Scanline } else { PolygonMode::Triangulate },
            ..RenderOptions::DEFAULT.with_shading(shading_of(shading))
        };
        let scene = scene_of(mesh, cam, W, H);
        let out = render(&scene, &options).expect("renders");
        let fb = &out.fb;
        for i in 0..(W * H) as usize {
            if fb.prim[i] == NO_PRIM {
                prop_assert_eq!(fb.color[i], scene.background);
                continue;
            }
            prop_assert!(fb.color[i].is_finite(), "colour {:?} at pixel {}", fb.color[i], i);
            prop_assert!((0.0..=1.0).contains(&fb.depth[i]), "depth {} at pixel {}", fb.depth[i], i);
            prop_assert!(fb.eye_depth[i].is_finite(), "eye depth {} at pixel {}", fb.eye_depth[i], i);
            prop_assert!(fb.scalar[i].is_finite(), "scalar {} at pixel {}", fb.scalar[i], i);
        }
    }

    /// `raster::triangle` on arbitrary clip coordinates (w ≤ 0, w = ±0, huge, ±∞, NaN) inside a
    /// random band of the image: every fragment lies in the band, has a finite depth and finite
    /// weights that sum to 1 within WEIGHT_SUM_TOL and their own f32 rounding.
    #[test]
    fn prop_raster_triangle_fragments_are_finite(
        c in prop::array::uniform3(prop::array::uniform4(clip_coord())),
        y0 in 0u32..H, rows in 1u32..=H, affine_interp in any::<bool>(),
    ) {
        let clip = c.map(Vec4::from_array);
        let vp = Viewport { width: W, height: H };
        let rect = Rect { x0: 0, y0, x1: W, y1: (y0 + rows).min(H) };
        let interp = if affine_interp { Interpolation::Affine } else { Interpolation::Perspective };
        let mut bad = None;
        let stats = raster::triangle(clip, vp, rect, interp, |fr| {
            let inside = fr.x >= rect.x0 && fr.x < rect.x1 && fr.y >= rect.y0 && fr.y < rect.y1;
            let ok = inside
                && fr.z.is_finite()
                && fr.weights.iter().all(|w| w.is_finite())
                && weights_sum_to_one(&fr.weights);
            if !ok && bad.is_none() {
                bad = Some(fr);
            }
        });
        prop_assert!(bad.is_none(), "bad fragment {:?} (stats {:?})", bad, stats);
    }
}

// ---------------------------------------------------------------------------------------------
// Watertight where the near plane and the guard band cut shared edges.

/// Probe offset around a centre: above the snapping error (√2/512 px) of the outline.
const PROBE_PX: f64 = 1.0 / 32.0;

/// Whether the ray through screen point (x, y) (pixels) sees the patch (o + u e1 + v e2,
/// |u|, |v| ≤ 1) between the near and the far plane, computed in f64; None if the ray is
/// parallel to the patch.
fn sees_patch(
    inv: shadelab_core::glam::DMat4,
    plane: (
        shadelab_core::glam::DVec3,
        shadelab_core::glam::DVec3,
        shadelab_core::glam::DVec3,
    ),
    (x, y): (f64, f64),
) -> Option<bool> {
    use shadelab_core::glam::{DVec3, DVec4};
    let ndc = DVec3::new(2.0 * x / W as f64 - 1.0, 1.0 - 2.0 * y / H as f64, -1.0);
    let unproject = |z: f64| {
        let p = inv * DVec4::new(ndc.x, ndc.y, z, 1.0);
        p.truncate() / p.w
    };
    let (a, b) = (unproject(-1.0), unproject(1.0));
    let (o, e1, e2) = plane;
    let n = e1.cross(e2);
    let dir = b - a;
    let den = dir.dot(n);
    if den.abs() < 1e-12 {
        return None;
    }
    let t = (o - a).dot(n) / den;
    // a is on the near plane and b on the far plane: t in [0, 1] is between them.
    if !(0.0..=1.0).contains(&t) {
        return Some(false);
    }
    let p = a + dir * t;
    let (u, v) = (
        (p - o).dot(e1) / e1.length_squared(),
        (p - o).dot(e2) / e2.length_squared(),
    );
    Some((-1.0..=1.0).contains(&u) && (-1.0..=1.0).contains(&v))
}

/// A flat n × n grid (half-size `half`) in the plane with unit normal `normal`, `height` below
/// an eye at the origin that looks along `dir`; None for degenerate choices.
fn grid_case(
    n: usize,
    diagonals: &[bool],
    half: f32,
    normal: Vec3,
    helper: Vec3,
    height: f32,
    dir: Vec3,
    fovy: f32,
    near: f32,
) -> Option<(Mesh, Camera, Vec3, Vec3, Vec3)> {
    let e1 = normal.cross(helper);
    if e1.length() <= 0.1
        || dir.cross(normal).length() <= 0.05
        || dir.cross(Vec3::Y).length() <= 0.1
    {
        return None;
    }
    let e1 = e1.normalize() * half;
    let e2 = normal.cross(e1.normalize()) * half;
    let o = -normal * height;
    let cam = Camera::new(
        Vec3::ZERO,
        dir,
        Vec3::Y,
        Projection::Perspective {
            fovy: fovy.to_radians(),
        },
        near,
        200.0,
    )
    .ok()?;
    let mut pos = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (
                -1.0 + 2.0 * i as f32 / n as f32,
                -1.0 + 2.0 * j as f32 / n as f32,
            );
            pos.push(o + u * e1 + v * e2);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut tris = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if diagonals[j * n + i] {
                tris.extend([[a, b, c], [a, c, d]]);
            } else {
                tris.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    Some((Mesh::from_triangles(pos, &tris).ok()?, cam, o, e1, e2))
}

proptest! {
    #![proptest_config(config())]

    /// A flat grid of n × n quads split along random diagonals, large (half-size 1 to 60) and
    /// crossing the near plane and the guard band, seen by a perspective camera close to its
    /// plane: a centre is covered an odd number of times where it and four points PROBE_PX
    /// around it all see the patch (inside its outline, between near and far), an even number
    /// where none of them does. Shared edges that a clip plane cuts must be cut at the same
    /// point by both triangles, or a centre on the cut goes uncovered or twice covered. Parity,
    /// not "exactly once": a patch seen nearly edge-on has sliver triangles whose snapped
    /// orientation flips, folding the surface (coverage 3, or 2 next to 1), as in any
    /// rasterizer with 8 sub-pixel bits; a fold changes the count by two, a crack by one.
    #[test]
    fn prop_clipped_shared_edges_cover_once(
        n in 1usize..5, diagonals in prop::collection::vec(any::<bool>(), 16),
        half in 1.0f32..60.0, normal in unit_vec3(), helper in unit_vec3(),
        height in -2.0f32..2.0, dir in unit_vec3(), fovy in 30.0f32..120.0, near in 0.01f32..0.5,
    ) {
        let case = grid_case(n, &diagonals, half, normal, helper, height, dir, fovy, near);
        prop_assume!(case.is_some());
        let (mesh, cam, o, e1, e2) = case.unwrap();
        let options = RenderOptions::DEFAULT.with_shading(Shading::Flat);
        let out = render(&scene_of(mesh, cam, W, H), &options).expect("renders");
        let inv = clip_from_world(&cam, W, H).as_dmat4().inverse();
        let plane = (o.as_dvec3(), e1.as_dvec3(), e2.as_dvec3());
        for y in 0..H {
            for x in 0..W {
                let got = out.fb.coverage[(y * W + x) as usize];
                let c = (x as f64 + 0.5, y as f64 + 0.5);
                let probes =
                    [(0.0, 0.0), (PROBE_PX, 0.0), (-PROBE_PX, 0.0), (0.0, PROBE_PX), (0.0, -PROBE_PX)];
                let seen: Option<Vec<bool>> =
                    probes.iter().map(|d| sees_patch(inv, plane, (c.0 + d.0, c.1 + d.1))).collect();
                let Some(seen) = seen else { continue };
                if seen.iter().all(|&s| s) {
                    prop_assert!(
                        !got.is_multiple_of(2),
                        "coverage {} at ({}, {}), which sees the patch", got, x, y
                    );
                } else if seen.iter().all(|&s| !s) {
                    prop_assert!(
                        got.is_multiple_of(2),
                        "coverage {} at ({}, {}), which does not see the patch", got, x, y
                    );
                }
            }
        }
    }
}

/// A case the random search found: an edge from far behind the eye (w = −10⁶) to far in front
/// (w = 10³⁰) projects to nearly one screen point, so GL's noperspective rule gives its clipped
/// vertex a screen parameter far outside [0, 1] and the affine weights of the row reach 2·10⁵.
/// They must stay finite, screen-linear along the row, and sum to 1 within their f32 rounding.
#[test]
fn affine_weights_of_an_edge_seen_end_on_are_finite_and_sum_to_one() {
    let clip = [
        Vec4::new(-2.2665746, 0.0, 0.0, -1e6),
        Vec4::new(0.0, 0.0, 0.0, 1e30),
        Vec4::new(0.0, 3.916055, -0.013275985, -0.023271639),
    ];
    let vp = Viewport {
        width: W,
        height: H,
    };
    let rect = Rect {
        x0: 0,
        y0: 0,
        x1: W,
        y1: 1,
    };
    let mut frags = Vec::new();
    raster::triangle(clip, vp, rect, Interpolation::Affine, |fr| frags.push(fr));
    assert!(
        !frags.is_empty(),
        "the clipped triangle covers part of row 0"
    );
    let largest = frags
        .iter()
        .flat_map(|f| f.weights)
        .map(f32::abs)
        .fold(0.0, f32::max);
    assert!(
        largest > 1e4,
        "the case exercises huge weights (largest {largest})"
    );
    for f in &frags {
        assert!(f.weights.iter().all(|w| w.is_finite()), "{f:?}");
        assert!(weights_sum_to_one(&f.weights), "{f:?}");
    }
    // Screen-linear: equal steps from pixel to pixel along the row, to the weights' rounding.
    for pair in frags.windows(3) {
        let (a, b, c) = (pair[0].weights[0], pair[1].weights[0], pair[2].weights[0]);
        let step_change = ((c - b) - (b - a)).abs();
        assert!(
            step_change <= 4.0 * WEIGHT_ROUNDING_REL * a.abs().max(c.abs()),
            "{pair:?}"
        );
    }
}
