//! Primitive assembly: each face of each instance becomes triangles of its fan, or one polygon
//! for the scanline walk, with its flat colour (the model at the centroid with the facet
//! normal, docs/model.md §2) and its vertex list in the pool.

use super::vertex::Pool;
use super::{PolygonMode, Primitive, RenderOptions, RenderStats, in_parts, join};
use crate::illum::unit_normal;
use crate::scene::{Instance, Scene};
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
            let mut part = Assembled {
                prims: Vec::with_capacity(range.len()),
                verts: Vec::with_capacity(3 * range.len()),
                ends: Vec::with_capacity(range.len()),
                stats: RenderStats::default(),
            };
            for f in range {
                let face = mesh.face(f);
                let obj_n = mesh.face_normal_unnormalized(f);
                if unit_normal(obj_n).is_none() {
                    part.stats.zero_area_faces += 1;
                    continue;
                }
                let mut push = |corners: &[u32], polygon: bool| -> bool {
                    let n_obj = if polygon {
                        obj_n
                    } else {
                        let p = [0, 1, 2].map(|k| mesh.positions[corners[k] as usize]);
                        (p[1] - p[0]).cross(p[2] - p[0])
                    };
                    let Some(facet) = unit_normal(inst.normal_matrix * n_obj) else {
                        return false;
                    };
                    let centroid = corners
                        .iter()
                        .map(|&c| pool.world[(b + c) as usize])
                        .sum::<Vec3>()
                        / corners.len() as f32;
                    let flat = light.shade(
                        mat,
                        centroid,
                        facet,
                        cam.to_viewer(centroid),
                        cam.eye_depth(centroid),
                    );
                    part.prims.push(Primitive {
                        instance: ii as u32,
                        face: f as u32,
                        corners: [corners[0], corners[1], corners[2]],
                        polygon,
                        flat_color: flat,
                        facet_normal: facet,
                    });
                    part.verts.extend(corners.iter().map(|&c| b + c));
                    part.ends.push(part.verts.len());
                    true
                };
                if face.len() > 3 && opts.polygon_mode == PolygonMode::Scanline {
                    push(face, true);
                    part.stats.scanline_polygons += 1;
                } else {
                    for k in 1..face.len() - 1 {
                        let tri = [face[0], face[k], face[k + 1]];
                        let p = tri.map(|c| mesh.positions[c as usize]);
                        if unit_normal((p[1] - p[0]).cross(p[2] - p[0])).is_none() {
                            part.stats.zero_area_faces += 1;
                            continue;
                        }
                        if push(&tri, false) {
                            part.stats.triangles += 1;
                        }
                    }
                }
            }
            part
        };
        for part in in_parts(threads, mesh.face_count(), face_range) {
            let at = prim_verts.len();
            prim_off.extend(part.ends.iter().map(|&e| (at + e) as u32));
            join(&mut prim_verts, part.verts);
            join(&mut prims, part.prims);
            stats.zero_area_faces += part.stats.zero_area_faces;
            stats.scanline_polygons += part.stats.scanline_polygons;
            stats.triangles += part.stats.triangles;
        }
    }
    Primitives {
        prims,
        verts: prim_verts,
        off: prim_off,
        stats,
    }
}
