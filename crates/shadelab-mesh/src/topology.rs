//! Mesh topology: edge adjacency, boundary and non-manifold edges (after welding by position),
//! duplicate vertices and T-junctions. Invariant: every search is near-linear (CSR buckets and a
//! sparse grid, no all-pairs loop), so a 1M-triangle mesh is reported in a fraction of a second.

use crate::fxhash::{FxHashMap, FxHasher};
use crate::normals::{self, DEFAULT_WELD_REL_TOL};
use glam::{DVec3, Vec3};
use shadelab_core::Mesh;
use std::hash::Hasher;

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

    /// Edges used by more than two distinct faces (a face that uses an edge twice, such as a
    /// collapsed `f 2 2 3` beside its neighbour, is one face there).
    pub fn non_manifold_edges(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.edges.len()).filter(|&e| self.distinct_faces(e) > 2)
    }

    /// Distinct faces of edge `e` ([`Self::faces_of`] lists them in ascending order).
    pub fn distinct_faces(&self, e: usize) -> usize {
        let f = self.faces_of(e);
        f.len() - f.windows(2).filter(|w| w[0] == w[1]).count()
    }
}

/// How face `face` runs the edge between `a` and `b`: `1` from a to b, `-1` from b to a, `0` if
/// it has no such side.
fn direction(face: &[u32], a: u32, b: u32) -> i32 {
    let k = face.len();
    (0..k)
        .map(|c| (face[c], face[(c + 1) % k]))
        .find_map(|e| {
            if e == (a, b) {
                Some(1)
            } else if e == (b, a) {
                Some(-1)
            } else {
                None
            }
        })
        .unwrap_or(0)
}

/// Edges of `mesh` (indices into `adj`, its adjacency) between exactly two faces that run the
/// edge the same way: consistently wound neighbours run a shared edge in opposite directions, so
/// one of the two is wound backwards (its normal points the other way).
pub fn winding_conflicts(mesh: &Mesh, adj: &EdgeAdjacency) -> Vec<usize> {
    (0..adj.edges.len())
        .filter(|&e| {
            let [a, b] = adj.edges[e];
            let f = adj.faces_of(e);
            if a == b || f.len() != 2 || f[0] == f[1] {
                return false;
            }
            let d = direction(mesh.face(f[0] as usize), a, b);
            d != 0 && d == direction(mesh.face(f[1] as usize), a, b)
        })
        .collect()
}

/// An undirected edge between welded vertices: ascending canonical vertex ids ([`FaceEdges`]).
pub type EdgeKey = (u32, u32);

/// The edges of every face after welding by position, so that a crease with split normals (a
/// cylinder's rim) still joins its faces: which mesh edge two faces share.
///
/// Invariant: an edge is the ascending pair of canonical ids, a vertex's canonical id being the
/// first input vertex (in index order) welded with it; edges whose ends weld together are
/// dropped, and each face's list is sorted without repeats.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FaceEdges {
    /// Canonical (welded) id of every input vertex.
    pub canon: Vec<u32>,
    /// Boundary edges of every face.
    pub face_edges: Vec<Vec<EdgeKey>>,
}

impl FaceEdges {
    /// Weld `mesh`'s vertices by position ([`normals::weld`] at `weld_rel_tol` of the bounding-box
    /// diagonal; [`DEFAULT_WELD_REL_TOL`] is the usual choice) and list each face's edges.
    pub fn new(mesh: &Mesh, weld_rel_tol: f32) -> Self {
        let remap = normals::weld(mesh, weld_rel_tol).remap;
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

/// Tolerances of [`topology`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TopologyOptions {
    /// Vertices closer than this × the bounding-box diagonal are one point ([`normals::weld`]).
    pub weld_rel_tol: f32,
    /// A vertex is on an edge when its distance to the edge's line is at most this × the edge's
    /// length, and it is farther than that from both ends.
    pub t_junction_rel_tol: f32,
    /// Which vertices and edges are compared.
    pub t_junction_search: TJunctionSearch,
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
            t_junction_search: TJunctionSearch::OpenEdges,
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
    /// Edges (after welding) with more than two distinct faces.
    pub non_manifold_edges: usize,
    /// Edges (after welding) between two faces that run it the same way
    /// ([`winding_conflicts`]): neighbours with inconsistent winding.
    pub inconsistent_winding_edges: usize,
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
    let inconsistent_winding_edges = winding_conflicts(&welded.mesh, &adj).len();
    let mut t_junctions = t_junctions_with(
        &welded.mesh,
        &adj,
        opts.t_junction_rel_tol,
        opts.t_junction_search,
    );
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
        inconsistent_winding_edges,
        t_junctions,
    }
}

/// Which vertices and edges the T-junction search compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TJunctionSearch {
    /// Edges with other than two faces (after welding) against the vertices of such edges.
    /// Every T-junction that opens a crack is found: the unsplit side's edge (a, b) has only its
    /// own face (the split side uses (a, c) and (c, b) instead), and the T-vertex c ends those
    /// edges of the split side, which are boundary edges too. The default: near-linear in the
    /// number of open edges, nothing on a closed mesh.
    OpenEdges,
    /// Every vertex against every edge (also finds vertices lying on interior edges of another
    /// sheet of the surface, i.e. intersecting geometry). Near-linear too, but on the whole mesh.
    AllEdges,
}

/// Most cells a tolerance-padded edge box may span before the search walks the edge instead.
const MAX_BOX_CELLS: usize = 64;

/// T-junctions of `mesh` (indices as in `mesh`, which should be welded) against every edge of
/// `adj`: [`t_junctions_with`] and [`TJunctionSearch::AllEdges`].
pub fn t_junctions(mesh: &Mesh, adj: &EdgeAdjacency, rel_tol: f32) -> Vec<TJunction> {
    t_junctions_with(mesh, adj, rel_tol, TJunctionSearch::AllEdges)
}

/// T-junctions of `mesh` (indices as in `mesh`, which should be welded) against the edges of
/// `adj` that `search` selects. Candidate vertices go into a sparse grid (cells about one mean candidate edge long,
/// sorted by cell key); each candidate edge visits the cells its tolerance-padded box covers,
/// or for long edges the cells along it.
pub fn t_junctions_with(
    mesh: &Mesh,
    adj: &EdgeAdjacency,
    rel_tol: f32,
    search: TJunctionSearch,
) -> Vec<TJunction> {
    let edges: Vec<usize> = match search {
        TJunctionSearch::OpenEdges => (0..adj.edges.len())
            .filter(|&e| adj.faces_of(e).len() != 2)
            .collect(),
        TJunctionSearch::AllEdges => (0..adj.edges.len()).collect(),
    };
    if edges.is_empty() {
        return Vec::new();
    }
    let p: Vec<DVec3> = mesh.positions.iter().map(|q| q.as_dvec3()).collect();
    let mut candidate = vec![false; p.len()];
    match search {
        TJunctionSearch::OpenEdges => {
            for &e in &edges {
                let [a, b] = adj.edges[e];
                candidate[a as usize] = true;
                candidate[b as usize] = true;
            }
        }
        TJunctionSearch::AllEdges => {
            for &i in &mesh.indices {
                candidate[i as usize] = true;
            }
        }
    }
    let len = |e: usize| {
        let [a, b] = adj.edges[e];
        (p[a as usize] - p[b as usize]).length()
    };
    let extent = mesh
        .bounds()
        .map_or(1.0, |(lo, hi)| (hi - lo).max_element() as f64)
        .max(1e-30);
    let h = (edges.iter().map(|&e| len(e)).sum::<f64>() / edges.len() as f64).max(extent * 1e-9);
    let inv = 1.0 / h;
    let cell_of = |q: DVec3| (q * inv).floor().as_i64vec3().to_array();
    let key = |c: [i64; 3]| -> u64 {
        let mut hs = FxHasher::default();
        for x in c {
            hs.write_i64(x);
        }
        hs.finish()
    };
    let mut entries: Vec<(u64, u32)> = (0..p.len())
        .filter(|&v| candidate[v])
        .map(|v| (key(cell_of(p[v])), v as u32))
        .collect();
    entries.sort_unstable();
    let mut ranges: FxHashMap<u64, (u32, u32)> = FxHashMap::default();
    let mut i = 0;
    while i < entries.len() {
        let mut j = i + 1;
        while j < entries.len() && entries[j].0 == entries[i].0 {
            j += 1;
        }
        ranges.insert(entries[i].0, (i as u32, j as u32));
        i = j;
    }
    let tol = rel_tol.max(0.0) as f64;
    let mut out = Vec::new();
    let mut keys: Vec<u64> = Vec::new();
    for e in edges {
        let [a, b] = adj.edges[e];
        let (pa, pb) = (p[a as usize], p[b as usize]);
        let ab = pb - pa;
        let len2 = ab.length_squared();
        if len2 == 0.0 {
            continue;
        }
        let pad = tol * len2.sqrt();
        keys.clear();
        let (c0, c1) = (cell_of(pa.min(pb) - pad), cell_of(pa.max(pb) + pad));
        let span = |k: usize| (c1[k] - c0[k] + 1) as usize;
        if span(0) * span(1) * span(2) <= MAX_BOX_CELLS || pad > 0.5 * h {
            for z in c0[2]..=c1[2] {
                for y in c0[1]..=c1[1] {
                    for x in c0[0]..=c1[0] {
                        keys.push(key([x, y, z]));
                    }
                }
            }
        } else {
            // Samples at most h/2 apart: a point within pad (< h/2) of the edge is within h of
            // a sample, so in the 3×3×3 block around the sample's cell.
            let steps = (2.0 * len2.sqrt() * inv).ceil() as usize;
            for s in 0..=steps {
                let c = cell_of(pa + ab * (s as f64 / steps as f64));
                for dz in -1..=1 {
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            keys.push(key([c[0] + dx, c[1] + dy, c[2] + dz]));
                        }
                    }
                }
            }
        }
        keys.sort_unstable();
        keys.dedup();
        let tol2 = tol * tol * len2;
        for k in &keys {
            let Some(&(s0, s1)) = ranges.get(k) else {
                continue;
            };
            for &(_, v) in &entries[s0 as usize..s1 as usize] {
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
    out.sort_by_key(|t| (t.vertex, t.edge));
    out.dedup();
    out
}
