//! Which mesh edge two adjacent faces share: vertices welded by position (so a crease with split
//! normals, such as a cylinder's rim, still joins its faces), each face's boundary edges as
//! welded vertex pairs, and the screen projection of a vertex.
//! Invariant: an edge is always the ascending pair of canonical (welded) vertex ids, and a
//! canonical id is the first vertex (in index order) that it was welded into.

use glam::{DVec2, Vec3};
use shadelab_core::{Camera, Instance, Mesh};
use shadelab_mesh::normals::{DEFAULT_WELD_REL_TOL, weld};

/// An undirected mesh edge: ascending canonical vertex ids.
pub type EdgeKey = (u32, u32);

/// Welded topology of one mesh.
#[derive(Clone, Debug)]
pub struct MeshTopology {
    /// Canonical (welded) id of every vertex.
    pub canon: Vec<u32>,
    /// Boundary edges of every face (welded; degenerate edges dropped).
    pub face_edges: Vec<Vec<EdgeKey>>,
}

impl MeshTopology {
    /// Weld `mesh`'s vertices by position ([`shadelab_mesh::normals::weld`] at its default
    /// tolerance, 1e-6 of the bounding-box diagonal) and list each face's edges.
    pub fn build(mesh: &Mesh) -> Self {
        let remap = weld(mesh, DEFAULT_WELD_REL_TOL).remap;
        // Kept vertices are numbered in index order, so the first vertex mapped to a new id is
        // the one the others merged into.
        let mut first = vec![u32::MAX; remap.len()];
        let canon: Vec<u32> = remap
            .iter()
            .enumerate()
            .map(|(i, &r)| {
                let f = &mut first[r as usize];
                if *f == u32::MAX {
                    *f = i as u32;
                }
                *f
            })
            .collect();
        let face_edges = mesh
            .faces()
            .map(|f| {
                let mut e: Vec<EdgeKey> = (0..f.len())
                    .filter_map(|k| {
                        let a = canon[f[k] as usize];
                        let b = canon[f[(k + 1) % f.len()] as usize];
                        (a != b).then_some((a.min(b), a.max(b)))
                    })
                    .collect();
                e.sort_unstable();
                e.dedup();
                e
            })
            .collect();
        Self { canon, face_edges }
    }

    /// Edges that faces `f` and `g` both have.
    pub fn shared_edges(&self, f: usize, g: usize) -> impl Iterator<Item = EdgeKey> + '_ {
        let eg = &self.face_edges[g];
        self.face_edges[f]
            .iter()
            .copied()
            .filter(move |e| eg.binary_search(e).is_ok())
    }
}

/// Screen position (pixels, centres at +0.5) of a world point, or `None` if it is behind the eye.
/// Unsnapped: the interpolants of two faces agree on the line through the vertices' window
/// coordinates, which is where the renderer's weights are defined; coverage uses positions
/// snapped to 1/256 px, so the two differ by at most 1/512 px.
pub fn screen(camera: &Camera, p_world: Vec3, width: u32, height: u32) -> Option<DVec2> {
    let s = camera.screen_from_world(p_world, width, height)?;
    Some(DVec2::new(s.x as f64, s.y as f64))
}

/// World position of vertex `v` of `mesh` drawn as `inst`.
pub fn world_position(mesh: &Mesh, inst: &Instance, v: u32) -> Vec3 {
    inst.world_from_object
        .transform_point3(mesh.positions[v as usize])
}
