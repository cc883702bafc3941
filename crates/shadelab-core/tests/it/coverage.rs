//! Watertight coverage (docs/model.md §3): triangles sharing an edge cover each pixel centre once.
//! Checked on `Framebuffer::coverage` (the count of primitives covering each centre before the
//! depth test): coplanar pieces of a fan, a quad or a grid cover the inside of their union exactly
//! once; a closed convex mesh covers the inside of its silhouette exactly twice (front and back).
//!
//! Centres exactly on a silhouette edge: the silhouette edge is shared by a front and a back face
//! that lie on the same side of it on screen, and the tie rule depends only on the edge's
//! position, not on the winding, so both faces take the centre or both leave it: coverage is 0 or
//! 2 there too, never 1. `prop_bipyramid_silhouette_exact` puts many centres on such edges.

use crate::common::{unit_vec3, vec3_in};
use proptest::prelude::*;
use shadelab_core::glam::Vec3;
use shadelab_core::raster::Viewport;
use shadelab_core::{
    Camera, Lighting, Material, Mesh, Projection, RenderOptions, Scene, Shading, Transform,
};

const W: u32 = 48;
const H: u32 = 36;
const SUB: f64 = 256.0;

/// Distance (px) from a silhouette edge beyond which a centre is decided inside or outside: the
/// snapped vertices are within 1/512 px of the exact ones in each axis (√2/512 ≈ 0.003 px).
const HULL_MARGIN_PX: f64 = 1.0 / 64.0;

/// Faces whose exact screen area (px²) is below this are "nearly edge-on": snapping may flip their
/// orientation and fold the surface, so cases with such faces are set aside.
const MIN_FACE_AREA_PX2: f64 = 0.5;

/// Coverage counts, exact screen positions (px) and snapped ones (1/256 px) of the vertices.
type Rendered = (Vec<u8>, Vec<[f64; 2]>, Vec<(i64, i64)>);

fn render_coverage(mesh: Mesh, cam: Camera, transform: Transform) -> Rendered {
    let mut scene = Scene::single(
        mesh.clone(),
        Material::LAMBERT,
        cam,
        Lighting::default(),
        W,
        H,
    );
    scene.graph.nodes[0].transform = transform;
    let opts = RenderOptions::DEFAULT.with_shading(Shading::Flat);
    let out = shadelab_core::render(&scene, &opts).expect("renders");
    // Screen positions as the renderer computes them (same f32 operations), exact and snapped.
    let m = transform.matrix();
    let clip_from_world = cam.clip_from_view(W as f32 / H as f32) * cam.view_from_world();
    let vp = Viewport {
        width: W,
        height: H,
    };
    let screen: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|&p| vp.to_screen(clip_from_world * m.transform_point3(p).extend(1.0)))
        .collect();
    let exact = screen.iter().map(|s| [s.x as f64, s.y as f64]).collect();
    let snapped = screen
        .iter()
        .map(|s| {
            (
                (s.x as f64 * SUB).round() as i64,
                (s.y as f64 * SUB).round() as i64,
            )
        })
        .collect();
    (out.fb.coverage, exact, snapped)
}

fn centre(x: u32, y: u32) -> (i64, i64) {
    (x as i64 * 256 + 128, y as i64 * 256 + 128)
}

/// Edge function of a→b at c (y down), exact.
fn edge(a: (i64, i64), b: (i64, i64), c: (i64, i64)) -> i64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

fn tri_area_exact(p: &[[f64; 2]], t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| p[i as usize]);
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
}

fn perspective_camera(dir: Vec3, dist: f32) -> Camera {
    let up = if dir.cross(Vec3::Y).length() > 0.2 {
        Vec3::Y
    } else {
        Vec3::X
    };
    Camera::new(
        dir * dist,
        Vec3::ZERO,
        up,
        Projection::Perspective {
            fovy: 50f32.to_radians(),
        },
        0.1,
        100.0,
    )
    .expect("valid camera")
}

/// A planar patch in the plane through `o` spanned by `e1`, `e2`: a star-shaped fan around a centre
/// vertex, or a jittered grid of quads each split along a random diagonal. Returns the mesh
/// positions and triangles.
#[derive(Clone, Debug)]
enum Patch {
    Fan {
        radii: Vec<f32>,
        gaps: Vec<f32>,
    },
    Grid {
        n: usize,
        jitter: Vec<(f32, f32)>,
        diagonals: Vec<bool>,
    },
}

fn patch() -> impl Strategy<Value = Patch> {
    let fan = (3usize..10).prop_flat_map(|k| {
        (
            prop::collection::vec(0.4f32..1.2, k),
            prop::collection::vec(0.3f32..1.0, k),
        )
            .prop_map(|(radii, gaps)| Patch::Fan { radii, gaps })
    });
    let grid = (1usize..5).prop_flat_map(|n| {
        (
            prop::collection::vec((-0.2f32..0.2, -0.2f32..0.2), (n + 1) * (n + 1)),
            prop::collection::vec(any::<bool>(), n * n),
        )
            .prop_map(move |(jitter, diagonals)| Patch::Grid {
                n,
                jitter,
                diagonals,
            })
    });
    prop_oneof![fan, grid]
}

fn build_patch(p: &Patch, o: Vec3, e1: Vec3, e2: Vec3) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    match p {
        Patch::Fan { radii, gaps } => {
            // Angles from normalised gaps: each gap < π keeps the fan star-shaped and its pieces
            // disjoint.
            let total: f32 = gaps.iter().sum();
            let mut pos = vec![o];
            let mut a = 0.0f32;
            for (r, g) in radii.iter().zip(gaps) {
                pos.push(o + r * (a.cos() * e1 + a.sin() * e2));
                a += g / total * std::f32::consts::TAU;
            }
            let k = radii.len() as u32;
            let tris = (0..k).map(|i| [0, 1 + i, 1 + (i + 1) % k]).collect();
            (pos, tris)
        }
        Patch::Grid {
            n,
            jitter,
            diagonals,
        } => {
            let n = *n;
            let cell = 2.0 / n as f32;
            let mut pos = Vec::new();
            for j in 0..=n {
                for i in 0..=n {
                    // Interior vertices are jittered; the outline stays a square.
                    let (dx, dy) = if i > 0 && i < n && j > 0 && j < n {
                        jitter[j * (n + 1) + i]
                    } else {
                        (0.0, 0.0)
                    };
                    let u = -1.0 + (i as f32 + dx) * cell;
                    let v = -1.0 + (j as f32 + dy) * cell;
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
            (pos, tris)
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, max_global_rejects: 1 << 16, ..ProptestConfig::default() })]

    /// Coplanar, non-overlapping triangles (a fan, or a grid of quads split along random
    /// diagonals) under a random perspective camera: coverage is never above 1; it is exactly 1
    /// at every centre inside the union or on an interior shared edge, and 0 outside it. Centres
    /// exactly on the union's outline may go either way.
    #[test]
    fn prop_shared_edges_cover_each_centre_once(
        p in patch(), o in vec3_in(-0.3, 0.3), n in unit_vec3(), helper in unit_vec3(),
        dir in unit_vec3(), dist in 3.5f32..7.0,
    ) {
        let e1 = n.cross(helper);
        prop_assume!(e1.length() > 0.1);
        let e1 = e1.normalize();
        let e2 = n.cross(e1);
        prop_assume!(dir.dot(n).abs() > 0.35);
        let (pos, tris) = build_patch(&p, o, e1, e2);
        let mesh = Mesh::from_triangles(pos, &tris).expect("valid mesh");
        let cam = perspective_camera(dir, dist);
        let (cov, exact, snapped) = render_coverage(mesh, cam, Transform::IDENTITY);
        // Every piece keeps its exact orientation after snapping (no fold) and is not tiny.
        let sign = tri_area_exact(&exact, tris[0]).signum();
        for &t in &tris {
            let a = tri_area_exact(&exact, t);
            let s = edge(snapped[t[0] as usize], snapped[t[1] as usize], snapped[t[2] as usize]);
            prop_assume!(a.signum() == sign && a.abs() > MIN_FACE_AREA_PX2 && (s as f64).signum() == sign);
        }
        check_union_covered_once(&tris, &snapped, &cov)?;
    }

    /// The same on the pixel grid, where ties are the rule: an orthographic camera with one world
    /// unit per pixel, vertices at pixel centres or half-pixel positions, so that many edges
    /// (horizontal, vertical, diagonal) run exactly through pixel centres. Pieces: a fan around a
    /// centre, or an axis-aligned grid of quads of random integer sizes split along random
    /// diagonals.
    #[test]
    fn prop_shared_edges_cover_each_centre_once_on_grid(
        fan in any::<bool>(),
        centre in (8i64..40, 8i64..28),
        points in prop::collection::vec((-16i64..=16, -16i64..=16), 3..9),
        cols in prop::collection::vec(1i64..8, 1..5), rows in prop::collection::vec(1i64..8, 1..4),
        origin in (0i64..6, 0i64..6), diagonals in prop::collection::vec(any::<bool>(), 16),
    ) {
        // Positions in half-pixel units (x right, row down); world y is up.
        let mut pos_h: Vec<(i64, i64)> = Vec::new();
        let mut tris: Vec<[u32; 3]> = Vec::new();
        if fan {
            let c = (2 * centre.0 + 1, 2 * centre.1 + 1);
            let mut pts: Vec<(i64, i64)> = points.iter().map(|&(dx, dy)| (c.0 + dx, c.1 + dy)).filter(|&p| p != c).collect();
            let ang = |p: (i64, i64)| ((p.1 - c.1) as f64).atan2((p.0 - c.0) as f64);
            pts.sort_by(|a, b| ang(*a).total_cmp(&ang(*b)));
            pts.dedup_by(|a, b| ang(*a) == ang(*b));
            prop_assume!(pts.len() >= 3);
            // Gaps below π (star-shaped about the centre) and no zero-area piece.
            for k in 0..pts.len() {
                let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                let cross = (a.0 - c.0) * (b.1 - c.1) - (a.1 - c.1) * (b.0 - c.0);
                prop_assume!(cross > 0);
            }
            pos_h.push(c);
            pos_h.extend(&pts);
            let k = pts.len() as u32;
            tris = (0..k).map(|i| [0, 1 + i, 1 + (i + 1) % k]).collect();
        } else {
            let mut xs = vec![2 * origin.0 + 1];
            for w in &cols { xs.push(xs.last().unwrap() + 2 * w); }
            let mut ys = vec![2 * origin.1 + 1];
            for h in &rows { ys.push(ys.last().unwrap() + 2 * h); }
            for &y in &ys { for &x in &xs { pos_h.push((x, y)); } }
            let nx = xs.len() as u32;
            let id = |i: u32, j: u32| j * nx + i;
            for j in 0..rows.len() as u32 {
                for i in 0..cols.len() as u32 {
                    let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                    if diagonals[(j as usize * cols.len() + i as usize) % diagonals.len()] {
                        tris.extend([[a, b, c], [a, c, d]]);
                    } else {
                        tris.extend([[a, b, d], [b, c, d]]);
                    }
                }
            }
        }
        let pos: Vec<Vec3> = pos_h.iter().map(|&(x, y)| Vec3::new(x as f32 / 2.0, H as f32 - y as f32 / 2.0, 0.0)).collect();
        let mesh = Mesh::from_triangles(pos, &tris).expect("valid mesh");
        let mid = Vec3::new(W as f32 / 2.0, H as f32 / 2.0, 0.0);
        let cam = Camera::new(mid + 10.0 * Vec3::Z, mid, Vec3::Y, Projection::Orthographic { height: H as f32 }, 0.1, 100.0)
            .expect("valid camera");
        let (cov, _, snapped) = render_coverage(mesh, cam, Transform::IDENTITY);
        for (k, p) in pos_h.iter().enumerate() {
            prop_assert_eq!(snapped[k], (p.0 * 128, p.1 * 128), "the projection is exact on the grid");
        }
        check_union_covered_once(&tris, &snapped, &cov)?;
    }
}

/// Coverage ≤ 1 everywhere; exactly 1 at centres inside the union of the (snapped) triangles or
/// on an interior shared edge, 0 outside it; either on the union's outline.
fn check_union_covered_once(
    tris: &[[u32; 3]],
    snapped: &[(i64, i64)],
    cov: &[u8],
) -> Result<(), TestCaseError> {
    // Outline edges: used by exactly one triangle.
    let mut uses = std::collections::HashMap::new();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let outline: Vec<((i64, i64), (i64, i64))> = uses
        .iter()
        .filter(|&(_, &c)| c == 1)
        .map(|(&(a, b), _)| (snapped[a as usize], snapped[b as usize]))
        .collect();
    for y in 0..H {
        for x in 0..W {
            let c = centre(x, y);
            let got = cov[(y * W + x) as usize];
            prop_assert!(got <= 1, "coverage {} at ({}, {})", got, x, y);
            let in_closed = tris.iter().any(|t| {
                let [a, b, cc] = t.map(|i| snapped[i as usize]);
                let e = [edge(a, b, c), edge(b, cc, c), edge(cc, a, c)];
                e.iter().all(|&v| v >= 0) || e.iter().all(|&v| v <= 0)
            });
            let on_outline = outline.iter().any(|&(a, b)| {
                edge(a, b, c) == 0
                    && (a.0.min(b.0)..=a.0.max(b.0)).contains(&c.0)
                    && (a.1.min(b.1)..=a.1.max(b.1)).contains(&c.1)
            });
            if in_closed && !on_outline {
                prop_assert_eq!(got, 1, "centre ({}, {}) inside the union", x, y);
            } else if !in_closed {
                prop_assert_eq!(got, 0, "centre ({}, {}) outside the union", x, y);
            }
        }
    }
    Ok(())
}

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
    Mesh::from_triangles(p, &t).expect("valid")
}

/// Cube [−1, 1]³ with each face subdivided into k × k quads, vertices welded, quads as polygon
/// faces (the renderer fan-triangulates them).
fn subdivided_cube(k: usize) -> Mesh {
    let mut pos: Vec<Vec3> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut id = |p: Vec3, pos: &mut Vec<Vec3>| -> u32 {
        let key = (p * 1000.0).round().as_ivec3().to_array();
        *index.entry(key).or_insert_with(|| {
            pos.push(p);
            pos.len() as u32 - 1
        })
    };
    let mut faces = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::AXES[axis] * sign;
            let u = Vec3::AXES[(axis + 1) % 3];
            let v = n.cross(u);
            for j in 0..k {
                for i in 0..k {
                    let at = |i: usize, j: usize| {
                        n + u * (-1.0 + 2.0 * i as f32 / k as f32)
                            + v * (-1.0 + 2.0 * j as f32 / k as f32)
                    };
                    let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                    faces.push(q.iter().map(|&p| id(p, &mut pos)).collect::<Vec<u32>>());
                }
            }
        }
    }
    Mesh::new(pos, &faces).expect("valid")
}

/// Convex hull (counter-clockwise in a y-up frame) of points, Andrew's monotone chain, f64.
fn convex_hull(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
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

/// Signed distance of c to the convex polygon's boundary: positive inside.
fn inside_distance(hull: &[[f64; 2]], c: [f64; 2]) -> f64 {
    let mut d = f64::INFINITY;
    for k in 0..hull.len() {
        let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = (ex * ex + ey * ey).sqrt();
        d = d.min((ex * (c[1] - a[1]) - ey * (c[0] - a[0])) / len);
    }
    d
}

fn closed_mesh() -> impl Strategy<Value = Mesh> {
    prop_oneof![Just(octahedron()), (1usize..4).prop_map(subdivided_cube)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, max_global_rejects: 1 << 16, ..ProptestConfig::default() })]

    /// A closed convex mesh (octahedron or subdivided cube) under a random affine transform and a
    /// random perspective camera: coverage is 0 or 2 at every centre (front + back, never one of
    /// them alone, also on silhouette edges); 2 at every centre inside the silhouette (the convex
    /// hull of the projected vertices) by more than HULL_MARGIN_PX, 0 outside it by as much.
    #[test]
    fn prop_closed_mesh_covers_silhouette_twice(
        mesh in closed_mesh(), dir in unit_vec3(), dist in 4.0f32..8.0,
        axis in unit_vec3(), angle in -3.2f32..3.2, scale in vec3_in(0.5, 1.5),
    ) {
        let transform = Transform::Trs { translate: Vec3::ZERO, axis, angle, scale };
        let cam = perspective_camera(dir, dist);
        let (cov, exact, _) = render_coverage(mesh.clone(), cam, transform);
        for f in 0..mesh.face_count() {
            let face = mesh.face(f);
            for k in 1..face.len() - 1 {
                let a = tri_area_exact(&exact, [face[0], face[k], face[k + 1]]).abs();
                prop_assume!(a > MIN_FACE_AREA_PX2);
            }
        }
        // Screen is y down; flip y for the counter-clockwise hull.
        let hull = convex_hull(exact.iter().map(|p| [p[0], -p[1]]).collect());
        for y in 0..H {
            for x in 0..W {
                let got = cov[(y * W + x) as usize];
                prop_assert!(got == 0 || got == 2, "coverage {} at ({}, {})", got, x, y);
                let d = inside_distance(&hull, [x as f64 + 0.5, -(y as f64 + 0.5)]);
                if d > HULL_MARGIN_PX {
                    prop_assert_eq!(got, 2, "centre ({}, {}) is {} px inside the silhouette", x, y, d);
                } else if d < -HULL_MARGIN_PX {
                    prop_assert_eq!(got, 0, "centre ({}, {}) is {} px outside the silhouette", x, y, -d);
                }
            }
        }
    }
}

/// Integer points (pixel indices) in convex position, counter-clockwise on the y-down screen
/// reversed... returned in the order of the monotone chain over integer coordinates.
fn int_hull(mut pts: Vec<(i64, i64)>) -> Vec<(i64, i64)> {
    pts.sort();
    pts.dedup();
    let cross = |o: (i64, i64), a: (i64, i64), b: (i64, i64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(i64, i64)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let order: Vec<(i64, i64)> = if pass == 0 {
            pts.clone()
        } else {
            pts.iter().rev().copied().collect()
        };
        for p in order {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, max_global_rejects: 1 << 16, ..ProptestConfig::default() })]

    /// Exact silhouette ties: a bipyramid whose equator vertices and apexes sit exactly on pixel
    /// centres, seen along its axis by an orthographic camera with one world unit per pixel. Its
    /// silhouette edges pass exactly through many pixel centres. Top and bottom faces project onto
    /// the same triangles, so the coverage at a centre p must be exactly 2 if p + (ε, ε²) lies
    /// inside the equator polygon (the tie rule of the reference rasterizer) and 0 otherwise.
    #[test]
    fn prop_bipyramid_silhouette_exact(
        pts in prop::collection::vec((2i64..(W as i64 - 2), 2i64..(H as i64 - 2)), 3..9),
        h in 1.0f32..10.0,
    ) {
        // Work in pixel indices (x right, row down); the world has y up.
        let hull = int_hull(pts);
        prop_assume!(hull.len() >= 3);
        let n = hull.len() as i64;
        let (sx, sy) = hull.iter().fold((0, 0), |acc, p| (acc.0 + p.0, acc.1 + p.1));
        let apex = (sx / n, sy / n);
        // The apex must be strictly inside (hull is counter-clockwise in (x, row) coordinates).
        let strictly_inside = |p: (i64, i64)| (0..hull.len()).all(|k| {
            let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
            (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0) > 0
        });
        prop_assume!(strictly_inside(apex));
        let world = |p: (i64, i64), z: f32| Vec3::new(p.0 as f32 + 0.5, H as f32 - p.1 as f32 - 0.5, z);
        let mut pos: Vec<Vec3> = hull.iter().map(|&p| world(p, 0.0)).collect();
        pos.push(world(apex, h));
        pos.push(world(apex, -h));
        let (top, bottom) = (n as u32, n as u32 + 1);
        let mut tris = Vec::new();
        for k in 0..n as u32 {
            let next = (k + 1) % n as u32;
            tris.push([k, next, top]);
            tris.push([next, k, bottom]);
        }
        let mesh = Mesh::from_triangles(pos, &tris).expect("valid");
        let centre_w = Vec3::new(W as f32 / 2.0, H as f32 / 2.0, 0.0);
        let cam = Camera::new(centre_w + 20.0 * Vec3::Z, centre_w, Vec3::Y,
            Projection::Orthographic { height: H as f32 }, 0.1, 100.0).expect("valid");
        let (cov, _, snapped) = render_coverage(mesh, cam, Transform::IDENTITY);
        // The projection is exact on this grid.
        for (k, p) in hull.iter().enumerate() {
            prop_assert_eq!(snapped[k], (p.0 * 256 + 128, p.1 * 256 + 128));
        }
        for y in 0..H as i64 {
            for x in 0..W as i64 {
                // Perturbed inside test in sub-pixel units; interior on the positive side.
                let c = (x * 256 + 128, y * 256 + 128);
                let inside = (0..hull.len()).all(|k| {
                    let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
                    let (a, b) = ((a.0 * 256 + 128, a.1 * 256 + 128), (b.0 * 256 + 128, b.1 * 256 + 128));
                    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                    let e = dx * (c.1 - a.1) - dy * (c.0 - a.0);
                    e > 0 || (e == 0 && (-dy > 0 || (dy == 0 && dx > 0)))
                });
                let got = cov[(y * W as i64 + x) as usize];
                prop_assert_eq!(got, if inside { 2 } else { 0 }, "centre ({}, {})", x, y);
            }
        }
    }
}
