//! Primitive assembly: each face of each instance becomes triangles of its fan, or one polygon
//! for the scanline walk, with its flat colour (the model evaluated once per source polygon at
//! its area centroid with its Newell normal, or per triangle when asked; docs/model.md §2) and
//! its vertex list in the pool.

use super::vertex::Pool;
use super::{
    Cull, Diagonal, FlatMode, PolygonMode, Primitive, RenderOptions, RenderStats, Shading,
    TwoSided, in_parts, join, room,
};
use crate::illum::unit_normal;
use crate::scene::{Instance, Scene};
use crate::vertex::shade_seen_with;
use glam::Vec3;

/// The primitives of a range of faces, with the end of each one's vertex list in `verts`.
struct Assembled {
    prims: Vec<Primitive>,
    verts: Vec<u32>,
    ends: Vec<usize>,
    stats: RenderStats,
}

/// The primitive table of a frame: primitive `i`'s pool vertices are
/// `verts[off[i] as usize..off[i + 1] as usize]`.
pub(super) struct Primitives {
    pub(super) prims: Vec<Primitive>,
    pub(super) verts: Vec<u32>,
    pub(super) off: Vec<u32>,
    pub(super) stats: RenderStats,
}

/// Assemble the primitives of `instances` (a large mesh's faces in parallel ranges, joined in
/// order); `base[i]` is instance i's first pool vertex.
pub(super) fn assemble(
    scene: &Scene,
    opts: &RenderOptions,
    instances: &[Instance],
    pool: &Pool,
    base: &[u32],
    threads: usize,
) -> Primitives {
    let cam = &scene.camera;
    let light = &scene.lighting;
    // 2. Primitive assembly (a large mesh's faces in parallel ranges, joined in order). Vertex
    // lists are pool indices, stored flat.
    let mut stats = RenderStats::default();
    // A new table (not `out`'s): on error `out` must stay as it was.
    let mut prims: Vec<Primitive> = Vec::new();
    let mut prim_verts: Vec<u32> = Vec::new();
    let mut prim_off: Vec<u32> = vec![0];
    for (ii, inst) in instances.iter().enumerate() {
        let mesh = &scene.meshes[inst.mesh];
        let mat = &scene.materials[inst.material];
        let b = base[ii];
        let face_range = |range: std::ops::Range<usize>| {
            // At most one primitive per fan triangle, of at most 3 vertices (a scanline
            // polygon's corners are no more than 3 per fan triangle); the first part holds room
            // for the whole mesh (joined into it without regrowing).
            let tris = |r: std::ops::Range<usize>| r.map(|f| mesh.face(f).len() - 2).sum();
            let n = room(&range, mesh.triangle_count(), tris(range.clone()));
            let mut part = Assembled {
                prims: Vec::with_capacity(n),
                verts: Vec::with_capacity(3 * n),
                ends: Vec::with_capacity(n),
                stats: RenderStats::default(),
            };
            for f in range {
                let face = mesh.face(f);
                let obj_n = mesh.face_normal_unnormalized(f);
                if unit_normal(obj_n).is_none() {
                    part.stats.zero_area_faces += 1;
                    continue;
                }
                let world = |c: u32| pool.world[(b + c) as usize];
                // Only flat shading reads the flat colour: other models skip the evaluation (a
                // model evaluation per primitive is a large share of a million-triangle frame).
                let flat_shading = opts.shading == Shading::Flat;
                let evaluate = |facet: Vec3, at: Vec3| {
                    if flat_shading {
                        shade_seen_with(light, &opts.rules, cam, mat, at, facet)
                    } else {
                        Vec3::ZERO
                    }
                };
                // Which side the eye sees (docs/model.md §2), only under two-sided lighting.
                let two_sided = opts.two_sided == TwoSided::On;
                let back = |corners: &[u32]| two_sided && is_back_facing(cam, corners, world);
                // Whether a primitive is culled for the side it shows (GL culls each triangle
                // by its own winding, a polygon by its whole).
                let culled = |corners: &[u32]| match opts.cull {
                    Cull::None => false,
                    Cull::Back => is_back_facing(cam, corners, world),
                    Cull::Front => !is_back_facing(cam, corners, world),
                };
                let provoking = opts.flat == FlatMode::ProvokingVertex;
                let scanline = face.len() > 3 && opts.polygon_mode == PolygonMode::Scanline;
                if scanline && culled(face) {
                    part.stats.scanline_polygons += 1;
                    part.stats.facing_culled += 1;
                    continue;
                }
                // One evaluation for the whole source polygon (docs/model.md §2): a scanline
                // polygon always, a triangulated one unless per-triangle flat shading is asked.
                // A triangle's own evaluation is the same thing, so it takes the per-triangle
                // path.
                // Under two-sided lighting a back face is evaluated with its normals negated;
                // the polygon's side is its first fan triangle's (planar convex polygons have
                // one), each triangle's own otherwise.
                let polygon_back = back(face);
                let polygon_flat =
                    if face.len() > 3 && !provoking && (scanline || opts.flat == FlatMode::Polygon)
                    {
                        let Some(facet) = unit_normal(inst.normal_matrix * obj_n) else {
                            continue;
                        };
                        let lit = if polygon_back { -facet } else { facet };
                        Some((facet, evaluate(lit, area_centroid(face, facet, world))))
                    } else {
                        None
                    };
                let mut push = |corners: &[u32], polygon: bool| -> bool {
                    let back_facing = if polygon { polygon_back } else { back(corners) };
                    let sign = if back_facing { -1.0 } else { 1.0 };
                    let (facet, flat) = match polygon_flat {
                        Some(pf) => pf,
                        None => {
                            let p = [0, 1, 2].map(|k| mesh.positions[corners[k] as usize]);
                            let n_obj = (p[1] - p[0]).cross(p[2] - p[0]);
                            let Some(facet) = unit_normal(inst.normal_matrix * n_obj) else {
                                return false;
                            };
                            let flat = if provoking {
                                // GL_FLAT: the provoking vertex's colour, with its own normal
                                // (the last vertex of a triangle, the first of a polygon).
                                let c = if polygon { corners[0] } else { corners[2] };
                                let n = pool.normal[(b + c) as usize];
                                evaluate(sign * n, world(c))
                            } else {
                                let centroid = corners.iter().map(|&c| world(c)).sum::<Vec3>()
                                    / corners.len() as f32;
                                evaluate(sign * facet, centroid)
                            };
                            (facet, flat)
                        }
                    };
                    part.prims.push(Primitive {
                        instance: ii as u32,
                        face: f as u32,
                        corners: [corners[0], corners[1], corners[2]],
                        polygon,
                        flat_color: flat,
                        facet_normal: facet,
                        back_facing,
                    });
                    part.verts.extend(corners.iter().map(|&c| b + c));
                    part.ends.push(part.verts.len());
                    true
                };
                if scanline {
                    push(face, true);
                    part.stats.scanline_polygons += 1;
                } else {
                    let mut triangle = |tri: [u32; 3]| {
                        let p = tri.map(|c| mesh.positions[c as usize]);
                        if unit_normal((p[1] - p[0]).cross(p[2] - p[0])).is_none() {
                            part.stats.zero_area_faces += 1;
                        } else if culled(&tri) {
                            part.stats.triangles += 1;
                            part.stats.facing_culled += 1;
                        } else if push(&tri, false) {
                            part.stats.triangles += 1;
                        }
                    };
                    // A convex polygon is its fan from the first corner; a concave one is
                    // ear-clipped, so that no triangle crosses its notch (docs/model.md §2).
                    if face.len() > 3 && !mesh.face_is_convex(f) {
                        for t in mesh.face_triangles(f) {
                            triangle(t.map(|k| face[k as usize]));
                        }
                    } else {
                        // The fan from the first corner, or from the second (the other
                        // diagonal of a quad).
                        let s = match opts.diagonal {
                            Diagonal::First => 0,
                            Diagonal::Second => 1 % face.len(),
                        };
                        let at = |k: usize| face[(s + k) % face.len()];
                        for k in 1..face.len() - 1 {
                            triangle([at(0), at(k), at(k + 1)]);
                        }
                    }
                }
            }
            part
        };
        let parts = in_parts(threads, mesh.face_count(), face_range);
        prim_off.reserve(parts.iter().map(|p| p.ends.len()).sum());
        for part in parts {
            let at = prim_verts.len();
            prim_off.extend(part.ends.iter().map(|&e| (at + e) as u32));
            join(&mut prim_verts, part.verts);
            join(&mut prims, part.prims);
            stats.zero_area_faces += part.stats.zero_area_faces;
            stats.scanline_polygons += part.stats.scanline_polygons;
            stats.triangles += part.stats.triangles;
            stats.facing_culled += part.stats.facing_culled;
        }
    }
    Primitives {
        prims,
        verts: prim_verts,
        off: prim_off,
        stats,
    }
}

/// The area centroid of polygon `face` (world positions by `world`): the centroids of its fan's
/// triangles weighted by their signed areas along the polygon's unit normal `n`, taken about the
/// first vertex for precision far from the origin. Signed areas make it right for concave
/// polygons, whose fan has triangles of both orientations. For a degenerate fan (total area not
/// positive) the average of the vertices.
fn area_centroid(face: &[u32], n: Vec3, world: impl Fn(u32) -> Vec3) -> Vec3 {
    let o = world(face[0]);
    let mut sum = Vec3::ZERO;
    let mut area = 0.0f32;
    for k in 1..face.len() - 1 {
        let (a, b) = (world(face[k]) - o, world(face[k + 1]) - o);
        let w = a.cross(b).dot(n);
        sum += w * (a + b);
        area += w;
    }
    if area > 0.0 && (sum / (3.0 * area)).is_finite() {
        o + sum / (3.0 * area)
    } else {
        face.iter().map(|&c| world(c)).sum::<Vec3>() / face.len() as f32
    }
}

/// Whether the polygon (or triangle) with world corners `corners` (by `world`) shows its back to
/// `cam`: its winding normal (the fan's summed cross products) points away from the eye, i.e. it
/// is clockwise on screen, as GL decides facing with its default `glFrontFace(GL_CCW)`. The eye
/// lies on one side of the polygon's plane, so one test holds for all of it, parts behind the
/// eye included.
pub(crate) fn is_back_facing(
    cam: &crate::Camera,
    corners: &[u32],
    world: impl Fn(u32) -> Vec3,
) -> bool {
    let o = world(corners[0]);
    let mut n = Vec3::ZERO;
    for k in 1..corners.len() - 1 {
        n += (world(corners[k]) - o).cross(world(corners[k + 1]) - o);
    }
    if cam.is_orthographic() {
        n.dot(cam.forward()) > 0.0
    } else {
        n.dot(o - cam.eye) > 0.0
    }
}
