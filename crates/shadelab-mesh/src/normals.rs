//! Vertex normals as weighted averages of face normals (the four classic weightings), crease-angle
//! splitting for hard edges, and welding of duplicate vertices. Invariant: zero-area faces (see
//! [`is_zero_area`]) never contribute to a normal, under any weighting, and are counted; every
//! returned normal is unit length or the documented fallback [`FALLBACK_NORMAL`].
//!
//! Sums are accumulated in f64 (positions are f32): a vertex whose incident normals nearly cancel
//! keeps its direction to ~1e-12 instead of ~1e-6.

use crate::fxhash::{FxHashMap, FxHasher};
use glam::{DVec3, Vec3};
use shadelab_core::Mesh;
use std::hash::Hasher;

/// How the face normals around a vertex are weighted. For a corner with edges `e1`, `e2` leaving
/// the vertex, interior angle `α` and unit face normal `n` (Newell's, so polygons work too):
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Weighting {
    /// Weight 1 per incident face (Gouraud 1971). libigl's `PER_VERTEX_NORMALS_WEIGHTING_TYPE_UNIFORM`.
    Uniform,
    /// Weight = face area (the unnormalised cross product summed). libigl's `_AREA` (its DEFAULT).
    Area,
    /// Weight = `α`, the corner's interior angle (Thürmer & Wüthrich 1998). libigl's `_ANGLE`.
    Angle,
    /// Weight = `sin α / (|e1| |e2|)` (Max 1999): exact for vertices whose neighbours lie on a
    /// sphere through the vertex.
    Max,
}

impl Weighting {
    /// All four, in the order of the docs.
    pub const ALL: [Weighting; 4] = [
        Weighting::Uniform,
        Weighting::Area,
        Weighting::Angle,
        Weighting::Max,
    ];

    /// Parse `uniform | area | angle | max`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "uniform" => Some(Weighting::Uniform),
            "area" => Some(Weighting::Area),
            "angle" => Some(Weighting::Angle),
            "max" => Some(Weighting::Max),
            _ => None,
        }
    }

    /// The name [`Self::parse`] accepts.
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Uniform => "uniform",
            Weighting::Area => "area",
            Weighting::Angle => "angle",
            Weighting::Max => "max",
        }
    }
}

/// Normal given to a vertex that no face with non-zero area touches: the renderer's fallback.
pub use shadelab_core::vertex::FALLBACK_NORMAL;

/// The zero-area rule and the Newell normal are the core's (one definition; docs/model.md §5).
pub use shadelab_core::mesh::{ZERO_AREA_REL, newell, zero_area};

/// Vertex normals and what was left out.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalsResult {
    /// One unit normal per vertex ([`FALLBACK_NORMAL`] where no non-degenerate face contributes).
    pub normals: Vec<Vec3>,
    /// Faces excluded from the weights because their area is zero ([`is_zero_area`]).
    pub zero_area_faces: usize,
    /// Vertices that got [`FALLBACK_NORMAL`] (unused, or touched only by zero-area faces).
    pub fallback_vertices: usize,
}

/// Positions in f64, once per call.
pub(crate) fn positions_f64(mesh: &Mesh) -> Vec<DVec3> {
    mesh.positions.iter().map(|p| p.as_dvec3()).collect()
}

/// Whether face `f` of `mesh` has zero area ([`zero_area`], the core's rule).
pub fn is_zero_area(mesh: &Mesh, f: usize) -> bool {
    mesh.is_zero_area(f)
}

/// Number of zero-area faces of `mesh`.
pub fn count_zero_area_faces(mesh: &Mesh) -> usize {
    let p = positions_f64(mesh);
    mesh.faces()
        .filter(|face| zero_area(&p, face, newell(&p, face)))
        .count()
}

/// Corner weights of one face, times its unit normal, added into `acc` at each corner's vertex.
/// Returns false (and adds nothing) for a zero-area face.
#[inline]
fn scatter_face(p: &[DVec3], face: &[u32], w: Weighting, acc: &mut [DVec3]) -> bool {
    let n = newell(p, face);
    if zero_area(p, face, n) {
        return false;
    }
    let len = n.length();
    let unit = n / len;
    let k = face.len();
    match w {
        Weighting::Uniform => {
            for &v in face {
                acc[v as usize] += unit;
            }
        }
        Weighting::Area => {
            for &v in face {
                acc[v as usize] += n;
            }
        }
        Weighting::Angle | Weighting::Max => {
            for c in 0..k {
                let v = face[c] as usize;
                let e1 = p[face[(c + 1) % k] as usize] - p[v];
                let e2 = p[face[(c + k - 1) % k] as usize] - p[v];
                let s = e1.cross(e2).length();
                let weight = if w == Weighting::Angle {
                    s.atan2(e1.dot(e2))
                } else {
                    let l = e1.length_squared() * e2.length_squared();
                    // sin α / (|e1||e2|) = |e1 × e2| / (|e1|² |e2|²); a corner with a zero edge
                    // (a repeated vertex inside a non-degenerate polygon) adds nothing.
                    if l > 0.0 { s / l } else { 0.0 }
                };
                acc[v] += weight * unit;
            }
        }
    }
    true
}

fn finish(acc: Vec<DVec3>, zero_area_faces: usize) -> NormalsResult {
    let mut fallback_vertices = 0;
    let normals = acc
        .into_iter()
        .map(|s| {
            // A sum below 1e-300 has no reliable direction; such vertices take the fallback.
            let l = s.length();
            if l > 1e-300 && l.is_finite() {
                (s / l).as_vec3()
            } else {
                fallback_vertices += 1;
                FALLBACK_NORMAL
            }
        })
        .collect();
    NormalsResult {
        normals,
        zero_area_faces,
        fallback_vertices,
    }
}

/// Per-vertex normals of `mesh` under weighting `w`.
pub fn vertex_normals(mesh: &Mesh, w: Weighting) -> NormalsResult {
    let p = positions_f64(mesh);
    let mut acc = vec![DVec3::ZERO; p.len()];
    let mut zero = 0;
    for face in mesh.faces() {
        if !scatter_face(&p, face, w, &mut acc) {
            zero += 1;
        }
    }
    finish(acc, zero)
}

/// A mesh whose vertices are split wherever the faces around them meet at a crease: two faces
/// sharing an edge at a vertex stay smooth there when their normals differ by at most
/// `crease_rad`; each smooth fan of faces around a vertex gets its own copy of the vertex (the
/// first fan keeps the original index), with the normal averaged over that fan under `w`.
/// Zero-area faces join the fans of their neighbours (they have no direction to crease).
/// A `crease_rad` of π or more gives [`vertex_normals`]; 0 gives face normals on flat pieces.
pub fn with_crease(mesh: &Mesh, w: Weighting, crease_rad: f64) -> (Mesh, NormalsResult) {
    let p = positions_f64(mesh);
    let nf = mesh.face_count();
    let nv = p.len();
    let mut unit = Vec::with_capacity(nf);
    let mut zero_area_faces = 0;
    for face in mesh.faces() {
        let n = newell(&p, face);
        if zero_area(&p, face, n) {
            zero_area_faces += 1;
            unit.push(None);
        } else {
            unit.push(Some(n / n.length()));
        }
    }
    let cos_crease = crease_rad.min(std::f64::consts::PI).cos();
    // Corners grouped by vertex (CSR): corner = index into mesh.indices.
    let corners_by_vertex = corners_by_vertex(mesh);
    let face_of_corner = face_of_corner(mesh);
    let mut new_index = mesh.indices.clone();
    let mut positions = mesh.positions.clone();
    let mut scalars = mesh.scalars.clone();
    let mut parent: Vec<usize> = Vec::new();
    let mut by_neighbour: Vec<(u32, u32)> = Vec::new();
    for v in 0..nv {
        let corners = &corners_by_vertex.1[corners_by_vertex.0[v]..corners_by_vertex.0[v + 1]];
        if corners.is_empty() {
            continue;
        }
        // Union-find over this vertex's corners: join two corners whose faces share an edge at v
        // (same neighbour on the other end) and meet smoothly.
        parent.clear();
        parent.extend(0..corners.len());
        let neighbours = |c: u32| {
            let f = face_of_corner[c as usize] as usize;
            let (s, e) = (mesh.offsets[f] as usize, mesh.offsets[f + 1] as usize);
            let k = c as usize - s;
            let len = e - s;
            (
                mesh.indices[s + (k + 1) % len],
                mesh.indices[s + (k + len - 1) % len],
            )
        };
        // Pairs (neighbour, corner) sorted: corners whose faces share the edge v–neighbour are
        // adjacent in the order (O(k log k) per vertex, whatever its valence).
        by_neighbour.clear();
        for (i, &c) in corners.iter().enumerate() {
            let (next, prev) = neighbours(c);
            by_neighbour.push((next, i as u32));
            by_neighbour.push((prev, i as u32));
        }
        by_neighbour.sort_unstable();
        let mut run = 0;
        while run < by_neighbour.len() {
            let mut end = run + 1;
            while end < by_neighbour.len() && by_neighbour[end].0 == by_neighbour[run].0 {
                end += 1;
            }
            for x in run..end {
                for y in x + 1..end {
                    let (i, j) = (by_neighbour[x].1 as usize, by_neighbour[y].1 as usize);
                    let fa = face_of_corner[corners[i] as usize] as usize;
                    let fb = face_of_corner[corners[j] as usize] as usize;
                    let smooth = match (unit[fa], unit[fb]) {
                        (Some(na), Some(nb)) => na.dot(nb) >= cos_crease,
                        _ => true,
                    };
                    if smooth {
                        let (ra, rb) = (find(&mut parent, i), find(&mut parent, j));
                        parent[ra.max(rb)] = ra.min(rb);
                    }
                }
            }
            run = end;
        }
        let mut roots: Vec<(usize, u32)> = Vec::new();
        for i in 0..corners.len() {
            let r = find(&mut parent, i);
            let idx = match roots.iter().find(|(root, _)| *root == r) {
                Some(&(_, idx)) => idx,
                None => {
                    let idx = if roots.is_empty() {
                        v as u32
                    } else {
                        positions.push(mesh.positions[v]);
                        if !mesh.scalars.is_empty() {
                            scalars.push(mesh.scalars[v]);
                        }
                        positions.len() as u32 - 1
                    };
                    roots.push((r, idx));
                    idx
                }
            };
            new_index[corners[i] as usize] = idx;
        }
    }
    let mut acc = vec![DVec3::ZERO; positions.len()];
    let pf: Vec<DVec3> = positions.iter().map(|q| q.as_dvec3()).collect();
    for f in 0..nf {
        let face = &new_index[mesh.offsets[f] as usize..mesh.offsets[f + 1] as usize];
        scatter_face(&pf, face, w, &mut acc);
    }
    let result = finish(acc, zero_area_faces);
    let out = Mesh {
        positions,
        normals: result.normals.clone(),
        scalars,
        indices: new_index,
        offsets: mesh.offsets.clone(),
    };
    (out, result)
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Corner indices (into `mesh.indices`) grouped by vertex: `(starts, corners)` with vertex `v`'s
/// corners at `corners[starts[v]..starts[v + 1]]`, in increasing order.
pub(crate) fn corners_by_vertex(mesh: &Mesh) -> (Vec<usize>, Vec<u32>) {
    let nv = mesh.positions.len();
    let mut starts = vec![0usize; nv + 1];
    for &i in &mesh.indices {
        starts[i as usize + 1] += 1;
    }
    for v in 0..nv {
        starts[v + 1] += starts[v];
    }
    let mut fill = starts.clone();
    let mut corners = vec![0u32; mesh.indices.len()];
    for (c, &i) in mesh.indices.iter().enumerate() {
        corners[fill[i as usize]] = c as u32;
        fill[i as usize] += 1;
    }
    (starts, corners)
}

/// Face index of every corner.
pub(crate) fn face_of_corner(mesh: &Mesh) -> Vec<u32> {
    let mut out = vec![0u32; mesh.indices.len()];
    for f in 0..mesh.face_count() {
        out[mesh.offsets[f] as usize..mesh.offsets[f + 1] as usize].fill(f as u32);
    }
    out
}

/// Result of [`weld`].
#[derive(Clone, Debug, PartialEq)]
pub struct Welded {
    /// The mesh with duplicates merged (normals and scalars of the first occurrence kept).
    pub mesh: Mesh,
    /// `remap[old] = new` for every input vertex.
    pub remap: Vec<u32>,
    /// Input vertices merged into an earlier one.
    pub merged_vertices: usize,
    /// Faces dropped because welding left them with fewer than three distinct corners.
    pub collapsed_faces: usize,
}

impl Welded {
    /// Every face of `mesh` (the input of [`weld`]) over the welded vertices, face indices kept:
    /// faces that collapse stay, with repeated corners, and only their degenerate edges vanish
    /// from an adjacency built on it. The welded mesh's own faces drop collapsed ones.
    pub fn faces_over(&self, mesh: &Mesh) -> Mesh {
        Mesh {
            positions: self.mesh.positions.clone(),
            normals: Vec::new(),
            scalars: Vec::new(),
            indices: mesh
                .indices
                .iter()
                .map(|&i| self.remap[i as usize])
                .collect(),
            offsets: mesh.offsets.clone(),
        }
    }

    /// The first input vertex merged into each welded vertex.
    pub fn first_inputs(&self) -> Vec<u32> {
        let mut first = vec![u32::MAX; self.mesh.positions.len()];
        for (old, &new) in self.remap.iter().enumerate().rev() {
            first[new as usize] = old as u32;
        }
        first
    }
}

/// Tolerance of [`weld`] when none is given: positions within 1e-6 of the bounding-box diagonal
/// are the same point (about 8 f32 ULPs at unit scale: rounding noise, not modelling).
pub const DEFAULT_WELD_REL_TOL: f32 = 1e-6;

/// Merge vertices closer than `rel_tol` × the bounding-box diagonal (0: exactly equal positions).
/// Greedy in index order: a vertex joins the first earlier kept vertex within the tolerance, so
/// merging is not transitive. Consecutive repeated corners are removed from faces; faces left
/// with fewer than three corners are dropped and counted. Uses a hash grid: O(n).
pub fn weld(mesh: &Mesh, rel_tol: f32) -> Welded {
    let remap = weld_map(mesh, rel_tol);
    let kept: Vec<u32> = (0..mesh.positions.len() as u32)
        .filter(|&i| remap.0[i as usize] == i)
        .collect();
    let mut new_of_kept = vec![u32::MAX; mesh.positions.len()];
    for (n, &k) in kept.iter().enumerate() {
        new_of_kept[k as usize] = n as u32;
    }
    let remap_new: Vec<u32> = remap.0.iter().map(|&r| new_of_kept[r as usize]).collect();
    let pick = |v: &Vec<Vec3>| -> Vec<Vec3> {
        if v.is_empty() {
            Vec::new()
        } else {
            kept.iter().map(|&k| v[k as usize]).collect()
        }
    };
    let positions = pick(&mesh.positions);
    let normals = pick(&mesh.normals);
    let scalars = if mesh.scalars.is_empty() {
        Vec::new()
    } else {
        kept.iter().map(|&k| mesh.scalars[k as usize]).collect()
    };
    let mut indices = Vec::with_capacity(mesh.indices.len());
    let mut offsets = Vec::with_capacity(mesh.offsets.len());
    offsets.push(0u32);
    let mut collapsed = 0;
    let mut buf: Vec<u32> = Vec::new();
    for face in mesh.faces() {
        buf.clear();
        for &i in face {
            let n = remap_new[i as usize];
            if buf.last() != Some(&n) {
                buf.push(n);
            }
        }
        while buf.len() > 1 && buf.first() == buf.last() {
            buf.pop();
        }
        if buf.len() < 3 {
            collapsed += 1;
            continue;
        }
        indices.extend_from_slice(&buf);
        offsets.push(indices.len() as u32);
    }
    Welded {
        mesh: Mesh {
            positions,
            normals,
            scalars,
            indices,
            offsets,
        },
        merged_vertices: remap.1,
        remap: remap_new,
        collapsed_faces: collapsed,
    }
}

/// For every vertex, the index of the kept vertex it merges into (itself if kept), and the
/// number merged. Shared by [`weld`] and the topology report.
pub(crate) fn weld_map(mesh: &Mesh, rel_tol: f32) -> (Vec<u32>, usize) {
    let n = mesh.positions.len();
    let mut rep = Vec::with_capacity(n);
    let mut merged = 0;
    let tol = match mesh.bounds() {
        Some((lo, hi)) => rel_tol.max(0.0) * (hi - lo).length(),
        None => 0.0,
    };
    if tol <= 0.0 || !tol.is_finite() {
        // Exact: +0.0 and -0.0 are the same point.
        let key = |p: Vec3| (p + Vec3::ZERO).to_array().map(f32::to_bits);
        let mut seen: FxHashMap<[u32; 3], u32> = FxHashMap::default();
        seen.reserve(n);
        for (i, &p) in mesh.positions.iter().enumerate() {
            let r = *seen.entry(key(p)).or_insert(i as u32);
            merged += (r != i as u32) as usize;
            rep.push(r);
        }
        return (rep, merged);
    }
    // Sort-based grid (no hash table of cells): cells of side `c` between 2·tol and 32·tol, as
    // close to the vertex spacing as that allows. Each vertex is filed under its own cell and
    // under every neighbouring cell its tol-ball reaches (rare when c ≫ tol), so two vertices
    // within tol always share a cell key. Entries sorted by key give runs of candidates; the
    // close pairs found there decide the representatives in index order.
    let diag = match mesh.bounds() {
        Some((lo, hi)) => (hi - lo).length() as f64,
        None => 0.0,
    };
    let tol = tol as f64;
    let spacing = diag / (n.max(1) as f64).sqrt();
    let c = spacing.clamp(2.0 * tol, 32.0 * tol);
    let inv = 1.0 / c;
    let key = |cell: [i64; 3]| -> u64 {
        let mut h = FxHasher::default();
        for x in cell {
            h.write_i64(x);
        }
        h.finish()
    };
    let mut entries: Vec<(u64, u32)> = Vec::with_capacity(n + n / 4);
    for (i, &p) in mesh.positions.iter().enumerate() {
        let s = p.as_dvec3() * inv;
        let base = s.floor();
        let cell = base.as_i64vec3().to_array();
        let f = (s - base).to_array();
        // Per axis: 0 (ball inside the cell) or ±1 (ball crosses into that neighbour).
        let reach: [i64; 3] = f.map(|f| {
            if f * c < tol {
                -1
            } else if (1.0 - f) * c <= tol {
                1
            } else {
                0
            }
        });
        let axis = |r: i64| {
            if r == 0 {
                &[0i64][..]
            } else if r < 0 {
                &[0, -1][..]
            } else {
                &[0, 1][..]
            }
        };
        for &dx in axis(reach[0]) {
            for &dy in axis(reach[1]) {
                for &dz in axis(reach[2]) {
                    entries.push((key([cell[0] + dx, cell[1] + dy, cell[2] + dz]), i as u32));
                }
            }
        }
    }
    entries.sort_unstable();
    let tol2 = (tol * tol) as f32;
    let mut pairs: Vec<(u32, u32)> = Vec::new(); // (later, earlier)
    let mut run = 0;
    while run < entries.len() {
        let mut end = run + 1;
        while end < entries.len() && entries[end].0 == entries[run].0 {
            end += 1;
        }
        for x in run..end {
            for y in x + 1..end {
                let (u, v) = (entries[x].1, entries[y].1);
                if (mesh.positions[u as usize] - mesh.positions[v as usize]).length_squared()
                    <= tol2
                {
                    pairs.push((u.max(v), u.min(v)));
                }
            }
        }
        run = end;
    }
    pairs.sort_unstable();
    pairs.dedup();
    rep.extend(0..n as u32);
    let mut k = 0;
    for v in 0..n as u32 {
        let mut best: Option<u32> = None;
        while k < pairs.len() && pairs[k].0 == v {
            let u = pairs[k].1;
            if rep[u as usize] == u && best.is_none_or(|b| u < b) {
                best = Some(u);
            }
            k += 1;
        }
        if let Some(u) = best {
            rep[v as usize] = u;
            merged += 1;
        }
    }
    (rep, merged)
}
