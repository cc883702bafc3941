//! Vertex stage: every instance's vertices to world space (positions, unit normals), to clip
//! space, and, for Gouraud shading, the model evaluated per vertex (docs/model.md §2), into one
//! pool for the frame. The per-vertex rules themselves are [`crate::vertex`]'s, which the
//! analyzers call too.

use super::{RenderOptions, Shading, TwoSided, in_parts, join, room};
use crate::scene::{Instance, Scene};
use crate::vertex::{fallback_normals, gouraud_color_with, world_normal_by, world_position};
use glam::{Mat4, Vec3, Vec4};

/// Transformed vertex data of all instances, indexed by pool vertex.
pub(super) struct Pool {
    pub(super) world: Vec<Vec3>,
    pub(super) normal: Vec<Vec3>,
    pub(super) clip: Vec<Vec4>,
    pub(super) color: Vec<Vec3>,
    /// Gouraud colours with the normal negated, for back faces under [`TwoSided::On`] (empty
    /// otherwise).
    pub(super) back_color: Vec<Vec3>,
    pub(super) scalar: Vec<f32>,
    pub(super) has_scalar: Vec<bool>,
}

/// The vertex stage over `instances` (a large mesh's vertices in parallel ranges, joined in
/// order): the pool and each instance's first pool vertex.
pub(super) fn vertex_stage(
    scene: &Scene,
    opts: &RenderOptions,
    instances: &[Instance],
    clip_from_world: Mat4,
    threads: usize,
) -> (Pool, Vec<u32>) {
    let cam = &scene.camera;
    let light = &scene.lighting;
    let mut pool = Pool {
        world: Vec::new(),
        normal: Vec::new(),
        clip: Vec::new(),
        color: Vec::new(),
        back_color: Vec::new(),
        scalar: Vec::new(),
        has_scalar: Vec::with_capacity(instances.len()),
    };
    let mut base = Vec::with_capacity(instances.len());
    let mut fallback_cache: Vec<Option<Vec<Vec3>>> = vec![None; scene.meshes.len()];
    for inst in instances {
        base.push(pool.world.len() as u32);
        let mesh = &scene.meshes[inst.mesh];
        let mat = &scene.materials[inst.material];
        let normals: &[Vec3] = if mesh.normals.is_empty() {
            fallback_cache[inst.mesh].get_or_insert_with(|| fallback_normals(mesh))
        } else {
            &mesh.normals
        };
        pool.has_scalar.push(!mesh.scalars.is_empty());
        let gouraud = opts.shading == Shading::Gouraud;
        let back = gouraud && opts.two_sided == TwoSided::On;
        let vertex_range = |range: std::ops::Range<usize>| {
            // The first part holds room for the whole mesh (joined into it without regrowing).
            let n = room(&range, mesh.positions.len(), range.len());
            let mut part = Pool {
                world: Vec::with_capacity(n),
                normal: Vec::with_capacity(n),
                clip: Vec::with_capacity(n),
                color: Vec::with_capacity(if gouraud { n } else { 0 }),
                back_color: Vec::with_capacity(if back { n } else { 0 }),
                scalar: Vec::with_capacity(n),
                has_scalar: Vec::new(),
            };
            for v in range {
                let pw = world_position(inst, mesh.positions[v]);
                let nw = world_normal_by(inst, opts.normal_matrix, normals[v]);
                part.world.push(pw);
                part.normal.push(nw);
                part.clip.push(clip_from_world * pw.extend(1.0));
                part.scalar
                    .push(mesh.scalars.get(v).copied().unwrap_or(f32::NAN));
                if gouraud {
                    let clamp = opts.clamp_vertex_colors;
                    let rules = &opts.rules;
                    part.color
                        .push(gouraud_color_with(light, rules, cam, mat, clamp, pw, nw));
                    if back {
                        part.back_color
                            .push(gouraud_color_with(light, rules, cam, mat, clamp, pw, -nw));
                    }
                }
            }
            part
        };
        for part in in_parts(threads, mesh.positions.len(), vertex_range) {
            join(&mut pool.world, part.world);
            join(&mut pool.normal, part.normal);
            join(&mut pool.clip, part.clip);
            join(&mut pool.color, part.color);
            join(&mut pool.back_color, part.back_color);
            join(&mut pool.scalar, part.scalar);
        }
    }
    (pool, base)
}
