//! T-junction repair: every face edge that has vertices of other faces lying on it (T-vertices)
//! is split at them, and the faces so changed are retriangulated without sliver triangles.
//! Invariant: vertex arrays (positions, normals, scalars) are never changed: an inserted corner
//! is the existing T-vertex, with the attributes the faces along the edge already give it, so
//! the repaired mesh interpolates the same values on both sides of every former T-edge.
//!
//! The search is [`crate::topology::t_junctions_with`] run on the mesh with its vertices welded by
//! position but its faces kept (same face indices as the input), and every finding is mapped
//! back to the corners the input's faces actually use ([`TVertex`]).

use crate::normals::{self, corners_by_vertex, face_of_corner};
use crate::topology::{EdgeAdjacency, TopologyOptions, t_junctions_with};
use glam::{DVec2, DVec3, Vec3};
use shadelab_core::Mesh;

/// A vertex lying on the interior of an edge of a face that does not use it, located by the
/// corners of that face. All indices are the input mesh's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TVertex {
    /// The T-vertex C: the input vertex the faces beside the edge use at that point (the first
    /// such corner; the first vertex of C's welded class when no face beside the edge uses it).
    pub vertex: u32,
    /// The face whose edge C lies on (the "large" face).
    pub face: u32,
    /// Position of the edge in the face: the edge runs from corner `corner` to corner
    /// `corner + 1` (cyclically).
    pub corner: u32,
    /// The edge's ends A → B as the face uses them, in the face's winding order.
    pub edge: (u32, u32),
    /// Parameter of C's projection on the edge: `|AC| / |AB|` in (0, 1), measured from A.
    pub t: f64,
    /// C's position.
    pub position: Vec3,
    /// Distance from C to the line AB (0 for a vertex exactly on the edge).
    pub offset: f64,
}

/// Every (T-vertex, face edge) pair of `mesh`, sorted by face, corner and `t`. Vertices closer
/// than `opts.weld_rel_tol` × the bounding-box diagonal are one point; a vertex is on an edge
/// under `opts.t_junction_rel_tol` (see [`TopologyOptions`]). Near-linear time.
pub fn find_t_vertices(mesh: &Mesh, opts: &TopologyOptions) -> Vec<TVertex> {
    if mesh.positions.is_empty() || mesh.offsets.len() < 2 {
        return Vec::new();
    }
    let welded = normals::weld(mesh, opts.weld_rel_tol);
    let wm = welded.faces_over(mesh);
    let adj = EdgeAdjacency::new(&wm);
    find_t_vertices_welded(mesh, &welded, &wm, &adj, opts)
}

/// [`find_t_vertices`] for a caller that has already welded `mesh` with `opts.weld_rel_tol`
/// (`welded`), built its faces over the welded vertices (`wm = welded.faces_over(mesh)`) and
/// their adjacency (`adj`): the lint, which needs them for its other checks too.
pub fn find_t_vertices_welded(
    mesh: &Mesh,
    welded: &normals::Welded,
    wm: &Mesh,
    adj: &EdgeAdjacency,
    opts: &TopologyOptions,
) -> Vec<TVertex> {
    let found = t_junctions_with(wm, adj, opts.t_junction_rel_tol, opts.t_junction_search);
    if found.is_empty() {
        return Vec::new();
    }
    // First input vertex of every welded class (the fallback choice for C).
    let first = welded.first_inputs();
    let (starts, corners) = corners_by_vertex(wm);
    let face_of = face_of_corner(wm);
    let p = |i: u32| mesh.positions[i as usize].as_dvec3();
    let mut out = Vec::with_capacity(found.len());
    for tj in &found {
        let (a, b) = tj.edge;
        let Ok(e) = adj.edges.binary_search(&[a.min(b), a.max(b)]) else {
            continue;
        };
        // C as used by a face that also uses A or B next to it: the faces beside the edge.
        let cw = tj.vertex;
        let mut c_input = first[cw as usize];
        'search: for &corner in &corners[starts[cw as usize]..starts[cw as usize + 1]] {
            let f = face_of[corner as usize] as usize;
            let (s, end) = (wm.offsets[f] as usize, wm.offsets[f + 1] as usize);
            let k = corner as usize - s;
            let len = end - s;
            for nb in [s + (k + 1) % len, s + (k + len - 1) % len] {
                if wm.indices[nb] == a || wm.indices[nb] == b {
                    c_input = mesh.indices[corner as usize];
                    break 'search;
                }
            }
        }
        for &f in adj.faces_of(e) {
            let wf = wm.face(f as usize);
            let face = mesh.face(f as usize);
            let n = wf.len();
            for k in 0..n {
                let (u, v) = (wf[k], wf[(k + 1) % n]);
                if !((u == a && v == b) || (u == b && v == a)) {
                    continue;
                }
                let (ia, ib) = (face[k], face[(k + 1) % n]);
                let (pa, pb, pc) = (p(ia), p(ib), p(c_input));
                let ab = pb - pa;
                let len2 = ab.length_squared();
                if len2 == 0.0 {
                    continue;
                }
                let t = (pc - pa).dot(ab) / len2;
                out.push(TVertex {
                    vertex: c_input,
                    face: f,
                    corner: k as u32,
                    edge: (ia, ib),
                    t,
                    position: mesh.positions[c_input as usize],
                    offset: (pc - pa - t * ab).length(),
                });
            }
        }
    }
    out.sort_by(|x, y| {
        (x.face, x.corner)
            .cmp(&(y.face, y.corner))
            .then(x.t.total_cmp(&y.t))
            .then(x.vertex.cmp(&y.vertex))
    });
    out.dedup_by(|x, y| x.face == y.face && x.corner == y.corner && x.vertex == y.vertex);
    out
}

/// What [`split_t_junctions`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Repaired {
    /// The repaired mesh: same vertex arrays, changed faces replaced by triangles (in place of
    /// the face, so untouched faces keep their indices relative order).
    pub mesh: Mesh,
    /// T-vertices inserted into face edges (all passes).
    pub inserted: usize,
    /// Face edges split.
    pub split_edges: usize,
    /// Faces replaced by triangles.
    pub retriangulated_faces: usize,
    /// Triangles of a retriangulated face that are still slivers (the polygon left no better
    /// choice; its shape is unusual or self-intersecting).
    pub forced_slivers: usize,
    /// Search-and-split passes run (a second pass finds vertices that lie on a split edge only
    /// within the tolerance of the shorter pieces; normally one pass suffices).
    pub passes: usize,
    /// T-junctions found after the last pass (0 unless the pass limit was reached).
    pub remaining: usize,
}

/// Most search-and-split passes of [`split_t_junctions`].
pub const MAX_REPAIR_PASSES: usize = 4;

/// Split every face edge at its T-vertices (sorted along the edge) and retriangulate the faces
/// that changed ([`triangulate_polygon`]); faces without T-vertices are kept as they are.
pub fn split_t_junctions(mesh: &Mesh, opts: &TopologyOptions) -> Repaired {
    let mut cur = mesh.clone();
    let mut r = Repaired {
        mesh: Mesh::default(),
        inserted: 0,
        split_edges: 0,
        retriangulated_faces: 0,
        forced_slivers: 0,
        passes: 0,
        remaining: 0,
    };
    let mut found = find_t_vertices(&cur, opts);
    while !found.is_empty() && r.passes < MAX_REPAIR_PASSES {
        r.passes += 1;
        let mut indices = Vec::with_capacity(cur.indices.len() + 3 * found.len());
        let mut offsets = Vec::with_capacity(cur.offsets.len() + found.len());
        offsets.push(0u32);
        let mut next = 0usize;
        let mut poly: Vec<u32> = Vec::new();
        let mut tris: Vec<[u32; 3]> = Vec::new();
        for f in 0..cur.face_count() {
            let face = cur.face(f);
            if next >= found.len() || found[next].face as usize != f {
                indices.extend_from_slice(face);
                offsets.push(indices.len() as u32);
                continue;
            }
            poly.clear();
            for (k, &corner) in face.iter().enumerate() {
                poly.push(corner);
                let mut split = false;
                while next < found.len()
                    && found[next].face as usize == f
                    && found[next].corner as usize == k
                {
                    poly.push(found[next].vertex);
                    next += 1;
                    r.inserted += 1;
                    split = true;
                }
                r.split_edges += split as usize;
            }
            r.retriangulated_faces += 1;
            r.forced_slivers += triangulate_polygon(&cur.positions, &poly, &mut tris);
            for t in &tris {
                indices.extend_from_slice(t);
                offsets.push(indices.len() as u32);
            }
        }
        cur = Mesh {
            positions: cur.positions,
            normals: cur.normals,
            scalars: cur.scalars,
            indices,
            offsets,
        };
        found = find_t_vertices(&cur, opts);
    }
    r.remaining = found.len();
    r.mesh = cur;
    r
}

/// A triangle counts as a sliver when its quality `4√3 · area / Σ edge²` (1 for an equilateral
/// triangle, 0 for a degenerate one) is below this: about a 0.06° smallest angle, far below any
/// triangle a sensible polygon forces, far above the ~1e-7 of f32 rounding on a straight angle.
pub const SLIVER_QUALITY: f64 = 1e-3;

/// Polygons up to this many corners are triangulated optimally (O(n³) dynamic programme);
/// larger ones by greedy ear clipping.
pub const OPTIMAL_TRIANGULATION_MAX: usize = 64;

/// Triangulate the simple polygon `poly` (vertex indices into `positions`, possibly with
/// corners on a straight line, as after splitting an edge) into `out` (cleared first), keeping
/// its winding. Up to [`OPTIMAL_TRIANGULATION_MAX`] corners, the triangulation maximises the
/// smallest triangle quality (so straight-angle corners are never the tip of a zero-area
/// triangle when any other choice exists); above, ears are clipped best-first. Returns how many
/// output triangles are still slivers ([`SLIVER_QUALITY`]).
pub fn triangulate_polygon(positions: &[Vec3], poly: &[u32], out: &mut Vec<[u32; 3]>) -> usize {
    out.clear();
    let n = poly.len();
    if n < 3 {
        return 0;
    }
    if n == 3 {
        out.push([poly[0], poly[1], poly[2]]);
        return 0;
    }
    let p3: Vec<DVec3> = poly
        .iter()
        .map(|&i| positions[i as usize].as_dvec3())
        .collect();
    // Project on the plane of the Newell normal, oriented so the polygon winds counter-clockwise.
    let o = p3[0];
    let mut nrm = DVec3::ZERO;
    for k in 0..n {
        nrm += (p3[k] - o).cross(p3[(k + 1) % n] - o);
    }
    let Some(nz) = nrm.try_normalize() else {
        fan(poly, out);
        return out.len();
    };
    // Drop the normal's dominant axis (exact: collinear corners stay exactly collinear), with
    // the two kept axes ordered so that the polygon winds counter-clockwise.
    let axis = if nz.x.abs() >= nz.y.abs() && nz.x.abs() >= nz.z.abs() {
        0
    } else if nz.y.abs() >= nz.z.abs() {
        1
    } else {
        2
    };
    let (i0, i1) = [(1, 2), (2, 0), (0, 1)][axis];
    let (i0, i1) = if nz[axis] >= 0.0 { (i0, i1) } else { (i1, i0) };
    let q: Vec<DVec2> = p3.iter().map(|&x| DVec2::new(x[i0], x[i1])).collect();
    let quality = |a: usize, b: usize, c: usize| -> f64 {
        let (pa, pb, pc) = (q[a], q[b], q[c]);
        let area2 = (pb - pa).perp_dot(pc - pa);
        let s =
            (pb - pa).length_squared() + (pc - pb).length_squared() + (pa - pc).length_squared();
        if s > 0.0 {
            2.0 * 3f64.sqrt() * area2 / s
        } else {
            0.0
        }
    };
    let tris = if n <= OPTIMAL_TRIANGULATION_MAX {
        optimal(&q, &quality)
    } else {
        None
    }
    .or_else(|| ear_clip(&q, &quality));
    let Some(tris) = tris else {
        fan(poly, out);
        return out
            .iter()
            .filter(|t| {
                let ix = t.map(|i| poly.iter().position(|&x| x == i).unwrap_or(0));
                quality(ix[0], ix[1], ix[2]) < SLIVER_QUALITY
            })
            .count();
    };
    let mut slivers = 0;
    for [a, b, c] in tris {
        slivers += (quality(a, b, c) < SLIVER_QUALITY) as usize;
        out.push([poly[a], poly[b], poly[c]]);
    }
    slivers
}

fn fan(poly: &[u32], out: &mut Vec<[u32; 3]>) {
    for k in 1..poly.len() - 1 {
        out.push([poly[0], poly[k], poly[k + 1]]);
    }
}

/// Whether segment (i, j) is a diagonal of the simple polygon `q`: it crosses or touches no
/// edge except at its own ends and runs inside the polygon at `i`.
fn is_diagonal(q: &[DVec2], i: usize, j: usize) -> bool {
    let n = q.len();
    let (a, b) = (q[i], q[j]);
    if a == b {
        return false;
    }
    // Inside the cone at i (counter-clockwise polygon).
    let (prev, next) = (q[(i + n - 1) % n], q[(i + 1) % n]);
    let cross = |o: DVec2, x: DVec2, y: DVec2| (x - o).perp_dot(y - o);
    // O'Rourke, Computational Geometry in C, InCone: convex (or straight) corner at a.
    let in_cone = if cross(a, next, prev) >= 0.0 {
        cross(a, b, prev) > 0.0 && cross(b, a, next) > 0.0
    } else {
        !(cross(a, b, next) >= 0.0 && cross(b, a, prev) >= 0.0)
    };
    if !in_cone {
        return false;
    }
    for k in 0..n {
        let k1 = (k + 1) % n;
        if k == i || k == j || k1 == i || k1 == j {
            // Edges at the ends: the diagonal may not run along them.
            continue;
        }
        if segments_touch(a, b, q[k], q[k1]) {
            return false;
        }
    }
    // A vertex on the open segment (collinear corners) blocks it.
    (0..n).all(|k| k == i || k == j || !on_segment(a, b, q[k]))
}

fn on_segment(a: DVec2, b: DVec2, p: DVec2) -> bool {
    (b - a).perp_dot(p - a) == 0.0 && (p - a).dot(p - b) <= 0.0
}

fn segments_touch(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let o1 = (b - a).perp_dot(c - a);
    let o2 = (b - a).perp_dot(d - a);
    let o3 = (d - c).perp_dot(a - c);
    let o4 = (d - c).perp_dot(b - c);
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    on_segment(a, b, c) || on_segment(a, b, d) || on_segment(c, d, a) || on_segment(c, d, b)
}

/// Max-min-quality triangulation by dynamic programming over sub-polygons (i..=j).
fn optimal(q: &[DVec2], quality: &dyn Fn(usize, usize, usize) -> f64) -> Option<Vec<[usize; 3]>> {
    let n = q.len();
    let mut ok = vec![false; n * n];
    for i in 0..n {
        ok[i * n + (i + 1) % n] = true;
        ok[((i + 1) % n) * n + i] = true;
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let d = is_diagonal(q, i, j) && is_diagonal(q, j, i);
            ok[i * n + j] = d;
            ok[j * n + i] = d;
        }
    }
    ok[(n - 1) * n] = true;
    ok[n - 1] = true;
    // best[i][j]: the best smallest quality of a triangulation of corners i..=j (j > i + 1).
    let mut best = vec![f64::NEG_INFINITY; n * n];
    let mut pick = vec![usize::MAX; n * n];
    for i in 0..n - 1 {
        best[i * n + i + 1] = f64::INFINITY;
    }
    for len in 2..n {
        for i in 0..n - len {
            let j = i + len;
            if !ok[i * n + j] {
                continue;
            }
            for k in i + 1..j {
                if !(ok[i * n + k] && ok[k * n + j]) {
                    continue;
                }
                let qk = quality(i, k, j);
                if qk <= 0.0 {
                    continue;
                }
                let v = qk.min(best[i * n + k]).min(best[k * n + j]);
                if v > best[i * n + j] {
                    best[i * n + j] = v;
                    pick[i * n + j] = k;
                }
            }
        }
    }
    if pick[n - 1] == usize::MAX {
        return None;
    }
    let mut tris = Vec::with_capacity(n - 2);
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let k = pick[i * n + j];
        if k == usize::MAX {
            return None;
        }
        tris.push([i, k, j]);
        stack.push((i, k));
        stack.push((k, j));
    }
    Some(tris)
}

/// Greedy ear clipping, best ear (highest quality) first.
fn ear_clip(q: &[DVec2], quality: &dyn Fn(usize, usize, usize) -> f64) -> Option<Vec<[usize; 3]>> {
    let mut ring: Vec<usize> = (0..q.len()).collect();
    let mut tris = Vec::with_capacity(q.len() - 2);
    while ring.len() > 3 {
        let m = ring.len();
        let mut best: Option<(f64, usize)> = None;
        for k in 0..m {
            let (a, b, c) = (ring[(k + m - 1) % m], ring[k], ring[(k + 1) % m]);
            let qk = quality(a, b, c);
            if qk <= 0.0 || best.is_some_and(|(bq, _)| bq >= qk) {
                continue;
            }
            let inside = ring.iter().any(|&x| {
                x != a && x != b && x != c && {
                    let p = q[x];
                    let e = |u: DVec2, w: DVec2| (w - u).perp_dot(p - u) >= 0.0;
                    e(q[a], q[b]) && e(q[b], q[c]) && e(q[c], q[a])
                }
            });
            if !inside {
                best = Some((qk, k));
            }
        }
        let (_, k) = best?;
        let m = ring.len();
        tris.push([ring[(k + m - 1) % m], ring[k], ring[(k + 1) % m]]);
        ring.remove(k);
    }
    tris.push([ring[0], ring[1], ring[2]]);
    Some(tris)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{T_JUNCTION_VERTEX, t_junction_patch};

    #[test]
    fn patch_has_one_t_vertex_on_the_large_quad() {
        let g = t_junction_patch();
        let tv = find_t_vertices(&g.mesh, &TopologyOptions::default());
        assert_eq!(tv.len(), 1);
        let t = tv[0];
        assert_eq!(
            (t.vertex, t.face, t.corner, t.edge),
            (T_JUNCTION_VERTEX, 0, 1, (1, 2))
        );
        assert_eq!((t.t, t.offset), (0.5, 0.0));
    }

    #[test]
    fn repair_splits_the_edge_and_leaves_no_t_vertex() {
        let g = t_junction_patch();
        let r = split_t_junctions(&g.mesh, &TopologyOptions::default());
        assert_eq!(
            (r.inserted, r.split_edges, r.retriangulated_faces),
            (1, 1, 1)
        );
        assert_eq!((r.remaining, r.forced_slivers, r.passes), (0, 0, 1));
        assert_eq!(r.mesh.positions, g.mesh.positions);
        assert_eq!(r.mesh.normals, g.mesh.normals);
        r.mesh.validate().unwrap();
        // The large quad became triangles that all use the T-vertex or the far side.
        let tris: Vec<&[u32]> = r.mesh.faces().take(3).collect();
        assert!(tris.iter().all(|t| t.len() == 3));
        assert!(
            tris.iter()
                .filter(|t| t.contains(&T_JUNCTION_VERTEX))
                .count()
                >= 2
        );
        assert!(find_t_vertices(&r.mesh, &TopologyOptions::default()).is_empty());
    }

    #[test]
    fn collinear_pentagon_avoids_zero_area_triangles() {
        // Square with a midpoint on its bottom edge: fan from 0 would make (0, 1, 2) degenerate.
        let pos = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
            .map(|[x, y]| Vec3::new(x, y, 0.0));
        let mut out = Vec::new();
        assert_eq!(triangulate_polygon(&pos, &[0, 1, 2, 3, 4], &mut out), 0);
        assert_eq!(out.len(), 3);
        let area: f32 = out
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| pos[i as usize]);
                0.5 * (b - a).cross(c - a).z
            })
            .sum();
        assert!((area - 1.0).abs() < 1e-6, "area {area}");
        assert!(out.iter().all(|t| {
            let [a, b, c] = t.map(|i| pos[i as usize]);
            (b - a).cross(c - a).z > 0.1
        }));
    }
}
