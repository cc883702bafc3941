//! Mesh topology: edge adjacency, boundary and non-manifold edges (after welding by position),
//! duplicate vertices and T-junctions. Invariant: every search is near-linear (CSR buckets and a
//! uniform grid, no all-pairs loop), so a 1M-triangle mesh is reported in a fraction of a second.

use crate::normals::{self, DEFAULT_WELD_REL_TOL};
use glam::{DVec3, Vec3};
use shadelab_core::Mesh;

/// Undirected edges of a mesh with the faces around each, as stored (no welding).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EdgeAdjacency {
    /// Unique edges `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// Faces of edge `e` are `faces[face_start[e]..face_start[e + 1]]` (a face appears once per
    /// time it uses the edge).
    pub face_start: Vec<u32>,
    /// Concatenated incident faces.
    pub faces: Vec<u32>,
}

impl EdgeAdjacency {
    /// Build the adjacency of `mesh` in O(corners): corners are bucketed by their smaller vertex,
    /// then each (small) bucket is sorted.
    pub fn new(mesh: &Mesh) -> Self {
        let nv = mesh.positions.len();
        let mut start = vec![0u32; nv + 1];
        for face in mesh.faces() {
            for k in 0..face.len() {
                let (a, b) = (face[k], face[(k + 1) % face.len()]);
                start[a.min(b) as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut entries = vec![(0u32, 0u32); mesh.indices.len()];
        for (f, face) in mesh.faces().enumerate() {
            for k in 0..face.len() {
                let (a, b) = (face[k], face[(k + 1) % face.len()]);
                let lo = a.min(b) as usize;
                entries[fill[lo] as usize] = (a.max(b), f as u32);
                fill[lo] += 1;
            }
        }
        let mut edges = Vec::with_capacity(mesh.indices.len() / 2 + 1);
        let mut face_start = Vec::with_capacity(edges.capacity() + 1);
        let mut faces = Vec::with_capacity(mesh.indices.len());
        for lo in 0..nv {
            let bucket = &mut entries[start[lo] as usize..start[lo + 1] as usize];
            bucket.sort_unstable();
            let mut i = 0;
            while i < bucket.len() {
                let hi = bucket[i].0;
                edges.push([lo as u32, hi]);
                face_start.push(faces.len() as u32);
                while i < bucket.len() && bucket[i].0 == hi {
                    faces.push(bucket[i].1);
                    i += 1;
                }
            }
        }
        face_start.push(faces.len() as u32);
        Self {
            edges,
            face_start,
            faces,
        }
    }

    /// Faces incident to edge `e`.
    #[inline]
    pub fn faces_of(&self, e: usize) -> &[u32] {
        &self.faces[self.face_start[e] as usize..self.face_start[e + 1] as usize]
    }

    /// Edges used by exactly one face.
    pub fn boundary_edges(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.edges.len()).filter(|&e| self.faces_of(e).len() == 1)
    }

    /// Edges used by more than two faces.
    pub fn non_manifold_edges(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.edges.len()).filter(|&e| self.faces_of(e).len() > 2)
    }
}

/// Tolerances of [`topology`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TopologyOptions {
    /// Vertices closer than this × the bounding-box diagonal are one point ([`normals::weld`]).
    pub weld_rel_tol: f32,
    /// A vertex is on an edge when its distance to the edge's line is at most this × the edge's
    /// length, and it is farther than that from both ends.
    pub t_junction_rel_tol: f32,
}

/// Default T-junction tolerance: 1e-4 of the edge length, which absorbs the rounding of OBJ
/// files written with six decimals on meshes a few hundred edge lengths across, while a scanned
/// mesh's vertices stay far (relative to the edge) from the edges of faces they do not touch.
pub const DEFAULT_T_JUNCTION_REL_TOL: f32 = 1e-4;

impl Default for TopologyOptions {
    fn default() -> Self {
        Self {
            weld_rel_tol: DEFAULT_WELD_REL_TOL,
            t_junction_rel_tol: DEFAULT_T_JUNCTION_REL_TOL,
        }
    }
}

/// A vertex lying on the interior of an edge of a face it does not belong to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TJunction {
    /// The vertex (an index of the input mesh: the first of its welded duplicates).
    pub vertex: u32,
    /// The edge's ends (input indices, as for `vertex`), `a < b` in welded order.
    pub edge: (u32, u32),
    /// Parameter of the vertex's projection along the edge: `|AC| / |AB|` in (0, 1).
    pub t: f32,
    /// The vertex's position.
    pub position: Vec3,
}

/// What [`topology`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct TopologyReport {
    /// Vertices of the input.
    pub vertices: usize,
    /// Faces of the input.
    pub faces: usize,
    /// Triangles of a fan triangulation of the input.
    pub triangles: usize,
    /// Faces with zero area ([`normals::is_zero_area`]).
    pub zero_area_faces: usize,
    /// Input vertices that coincide (within the weld tolerance) with an earlier vertex.
    pub duplicate_vertices: usize,
    /// Faces that welding collapsed to fewer than three corners (not in the edge counts).
    pub collapsed_faces: usize,
    /// Unique edges after welding.
    pub edges: usize,
    /// Edges (after welding) with exactly one face.
    pub boundary_edges: usize,
    /// Edges (after welding) with more than two faces.
    pub non_manifold_edges: usize,
    /// Every (vertex, edge) T-junction, sorted by vertex then edge.
    pub t_junctions: Vec<TJunction>,
}

/// Topology of `mesh`: weld by position, build the edge adjacency, search T-junctions.
pub fn topology(mesh: &Mesh, opts: &TopologyOptions) -> TopologyReport {
    let welded = normals::weld(mesh, opts.weld_rel_tol);
    // Input index of each welded vertex (its first occurrence).
    let mut original = vec![u32::MAX; welded.mesh.positions.len()];
    for (old, &new) in welded.remap.iter().enumerate().rev() {
        original[new as usize] = old as u32;
    }
    let adj = EdgeAdjacency::new(&welded.mesh);
    let boundary_edges = adj.boundary_edges().count();
    let non_manifold_edges = adj.non_manifold_edges().count();
    let mut t_junctions = t_junctions(&welded.mesh, &adj, opts.t_junction_rel_tol);
    for t in &mut t_junctions {
        t.vertex = original[t.vertex as usize];
        t.edge = (original[t.edge.0 as usize], original[t.edge.1 as usize]);
    }
    TopologyReport {
        vertices: mesh.positions.len(),
        faces: mesh.face_count(),
        triangles: mesh.triangle_count(),
        zero_area_faces: normals::count_zero_area_faces(mesh),
        duplicate_vertices: welded.merged_vertices,
        collapsed_faces: welded.collapsed_faces,
        edges: adj.edges.len(),
        boundary_edges,
        non_manifold_edges,
        t_junctions,
    }
}

/// Largest number of grid cells per vertex for the T-junction search (memory bound).
const GRID_CELLS_PER_VERTEX: f64 = 2.0;

/// T-junctions of `mesh` (indices as in `mesh`, which should be welded) against the edges of
/// `adj`. Vertices go into a uniform grid with cells about one mean edge long; each edge visits
/// the cells its (tolerance-padded) bounding box covers.
pub fn t_junctions(mesh: &Mesh, adj: &EdgeAdjacency, rel_tol: f32) -> Vec<TJunction> {
    let Some((lo, hi)) = mesh.bounds() else {
        return Vec::new();
    };
    if adj.edges.is_empty() {
        return Vec::new();
    }
    let p: Vec<DVec3> = mesh.positions.iter().map(|q| q.as_dvec3()).collect();
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    let extent = (hi - lo).max(DVec3::splat(1e-30));
    let mean_edge = adj
        .edges
        .iter()
        .map(|&[a, b]| (p[a as usize] - p[b as usize]).length())
        .sum::<f64>()
        / adj.edges.len() as f64;
    let max_cells = (GRID_CELLS_PER_VERTEX * p.len() as f64).max(1.0);
    let mut h = mean_edge.max(extent.max_element() * 1e-9);
    let dims = |h: f64| (extent / h).floor() + DVec3::ONE;
    while dims(h).element_product() > max_cells {
        h *= 1.25;
    }
    let d = dims(h);
    let (nx, ny, nz) = (d.x as usize, d.y as usize, d.z as usize);
    let cell_of = |q: DVec3| -> [usize; 3] {
        let c = ((q - lo) / h).floor();
        [
            (c.x.max(0.0) as usize).min(nx - 1),
            (c.y.max(0.0) as usize).min(ny - 1),
            (c.z.max(0.0) as usize).min(nz - 1),
        ]
    };
    let flat = |c: [usize; 3]| (c[2] * ny + c[1]) * nx + c[0];
    // CSR grid: vertices sorted by cell. Vertices no face uses are not searched.
    let mut used = vec![false; p.len()];
    for &i in &mesh.indices {
        used[i as usize] = true;
    }
    let ncells = nx * ny * nz;
    let mut start = vec![0u32; ncells + 1];
    let cells: Vec<usize> = p.iter().map(|&q| flat(cell_of(q))).collect();
    for (v, &c) in cells.iter().enumerate() {
        if used[v] {
            start[c + 1] += 1;
        }
    }
    for c in 0..ncells {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; start[ncells] as usize];
    for (v, &c) in cells.iter().enumerate() {
        if used[v] {
            sorted[fill[c] as usize] = v as u32;
            fill[c] += 1;
        }
    }
    let tol = rel_tol.max(0.0) as f64;
    let mut out = Vec::new();
    for (e, &[a, b]) in adj.edges.iter().enumerate() {
        let (pa, pb) = (p[a as usize], p[b as usize]);
        let ab = pb - pa;
        let len2 = ab.length_squared();
        if len2 == 0.0 {
            continue;
        }
        let pad = DVec3::splat(tol * len2.sqrt());
        let (c0, c1) = (cell_of(pa.min(pb) - pad), cell_of(pa.max(pb) + pad));
        let tol2 = tol * tol * len2;
        for z in c0[2]..=c1[2] {
            for y in c0[1]..=c1[1] {
                for x in c0[0]..=c1[0] {
                    let c = flat([x, y, z]);
                    for &v in &sorted[start[c] as usize..start[c + 1] as usize] {
                        if v == a || v == b {
                            continue;
                        }
                        let ac = p[v as usize] - pa;
                        let t = ac.dot(ab) / len2;
                        if t <= 0.0 || t >= 1.0 {
                            continue;
                        }
                        let off = ac - t * ab;
                        if off.length_squared() > tol2
                            || ac.length_squared() <= tol2
                            || (p[v as usize] - pb).length_squared() <= tol2
                        {
                            continue;
                        }
                        let in_face = adj
                            .faces_of(e)
                            .iter()
                            .any(|&f| mesh.face(f as usize).contains(&v));
                        if !in_face {
                            out.push(TJunction {
                                vertex: v,
                                edge: (a, b),
                                t: t as f32,
                                position: mesh.positions[v as usize],
                            });
                        }
                    }
                }
            }
        }
    }
    out.sort_by_key(|t| (t.vertex, t.edge));
    out
}
