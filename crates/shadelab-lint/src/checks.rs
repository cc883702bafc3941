//! The checks, one function each. Every check reads the [`Context`] (computed once per lint:
//! face normals, used vertices, the welded mesh, its edge adjacency and T-vertices) and adds its
//! findings to the [`Collector`]; findings of one check are made in mesh order, so the listing
//! does not depend on the order the checks run in.

use crate::collect::Collector;
use crate::{Check, FacetingSummary, Finding, LintConfig, faceting_summary};
use glam::{DVec3, Vec3};
use shadelab_core::Mesh;
use shadelab_core::mesh::{is_convex, newell, zero_area};
use shadelab_mesh::normals::{Welded, weld};
use shadelab_mesh::obj::LoadedObj;
use shadelab_mesh::repair::{TVertex, find_t_vertices_welded};
use shadelab_mesh::topology::{EdgeAdjacency, winding_conflicts};

/// What the checks share, computed once.
pub(crate) struct Context<'a> {
    pub(crate) mesh: &'a Mesh,
    /// The file the mesh came from, for its record numbers and lines.
    src: Option<&'a LoadedObj>,
    pub(crate) cfg: &'a LintConfig,
    /// Positions in f64.
    p: Vec<DVec3>,
    /// Unit Newell normal per face; zero for a zero-area face.
    unit: Vec<DVec3>,
    /// Whether some face uses the vertex.
    used: Vec<bool>,
    /// Per vertex, its unit normal (none for a zero-length one); empty without normals.
    normals: Vec<Option<DVec3>>,
    /// The vertices welded by position (`cfg.weld_rel_tol`).
    welded: Welded,
    /// The first input vertex of every welded vertex.
    first: Vec<u32>,
    /// Every input face over the welded vertices (face indices kept).
    wm: Mesh,
    /// Faces that welding leaves with fewer than three distinct corners (`f 2 2 3`).
    collapsed: Vec<bool>,
    /// Edge adjacency of `wm`: edges after welding.
    pub(crate) adj: EdgeAdjacency,
    /// T-vertices, sorted by face, corner and t.
    tv: Vec<TVertex>,
    /// Used vertices whose normal is farther than `cfg.normal_disagreement_deg` from every
    /// incident face: `(v, cos, f)` with the largest cosine and its face.
    far_normals: Vec<(usize, f64, u32)>,
}

impl<'a> Context<'a> {
    pub(crate) fn new(mesh: &'a Mesh, src: Option<&'a LoadedObj>, cfg: &'a LintConfig) -> Self {
        // The per-face and per-vertex tables and the welded mesh's chain are independent.
        let ((p, unit, used, normals), (welded, first, wm, adj, collapsed, tv)) = rayon::join(
            || {
                let nv = mesh.positions.len();
                let p: Vec<DVec3> = mesh.positions.iter().map(|q| q.as_dvec3()).collect();
                let mut used = vec![false; nv];
                let unit: Vec<DVec3> = mesh
                    .faces()
                    .map(|face| {
                        for &v in face {
                            used[v as usize] = true;
                        }
                        let n = newell(&p, face);
                        if zero_area(&p, face, n) {
                            DVec3::ZERO
                        } else {
                            n / n.length()
                        }
                    })
                    .collect();
                let normals: Vec<Option<DVec3>> = mesh
                    .normals
                    .iter()
                    .map(|n| n.as_dvec3().try_normalize().filter(|_| n.length() > 1e-12))
                    .collect();
                (p, unit, used, normals)
            },
            || {
                let welded = weld(mesh, cfg.weld_rel_tol);
                let first = welded.first_inputs();
                let wm = welded.faces_over(mesh);
                let adj = EdgeAdjacency::new(&wm);
                let mut buf = Vec::new();
                let collapsed: Vec<bool> = wm
                    .faces()
                    .map(|f| {
                        buf.clear();
                        buf.extend_from_slice(f);
                        buf.sort_unstable();
                        buf.dedup();
                        buf.len() < 3
                    })
                    .collect();
                let tv = find_t_vertices_welded(mesh, &welded, &wm, &adj, &cfg.topology());
                (welded, first, wm, adj, collapsed, tv)
            },
        );
        let mut x = Self {
            mesh,
            src,
            cfg,
            p,
            unit,
            used,
            normals,
            welded,
            first,
            wm,
            collapsed,
            adj,
            tv,
            far_normals: Vec::new(),
        };
        x.far_normals = far_normals(&x);
        x
    }

    pub(crate) fn has_normals(&self) -> bool {
        !self.mesh.normals.is_empty()
    }

    /// Vertex `v`'s number in messages: its 1-based `v` record, or `v + 1` for a generated mesh.
    pub(crate) fn vnum(&self, v: u32) -> u32 {
        self.src.map_or(v + 1, |s| s.record_number(v))
    }

    /// Face `f`'s number in messages (1-based).
    pub(crate) fn fnum(&self, f: impl Into<u64>) -> u64 {
        f.into() + 1
    }

    /// `12, 13, 14`: vertices by [`Self::vnum`].
    fn vjoin(&self, v: &[u32]) -> String {
        v.iter()
            .map(|&i| self.vnum(i).to_string())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Fill in a finding's file references from its internal ids.
    pub(crate) fn locate(&self, f: &mut Finding) {
        f.vertex_records = f.vertices.iter().map(|&v| self.vnum(v)).collect();
        f.face_numbers = f.faces.iter().map(|&g| g + 1).collect();
        let Some(src) = self.src else { return };
        f.line = match (f.faces.first(), f.vertices.first()) {
            (Some(&g), _) if !f.check.is_about_a_vertex() => {
                src.face_lines.get(g as usize).copied()
            }
            (_, Some(&v)) => Some(src.vertex_line(v)),
            _ => None,
        };
    }

    fn position(&self, v: u32) -> [f32; 3] {
        self.mesh.positions[v as usize].to_array()
    }

    /// Welded edges (indices into `adj`) that are not collapsed to a point.
    fn proper_edge(&self, e: usize) -> bool {
        let [a, b] = self.adj.edges[e];
        a != b
    }

    /// Welded edges with exactly one face, T-edges included.
    pub(crate) fn boundary_edges(&self) -> impl Iterator<Item = usize> + '_ {
        self.adj.boundary_edges().filter(|&e| self.proper_edge(e))
    }
}

/// `zero-area-face`: faces whose Newell normal is below the mesh crate's zero-area test.
pub(crate) fn zero_area_faces(x: &Context, c: &mut Collector) {
    for f in 0..x.unit.len() {
        if x.unit[f] != DVec3::ZERO {
            continue;
        }
        let face = x.mesh.face(f);
        c.add(Check::ZeroAreaFace, || {
            let mut r = Finding::new(
                Check::ZeroAreaFace,
                format!(
                    "face {} has zero area (corners {}); renderers skip it",
                    x.fnum(f as u64),
                    x.vjoin(face)
                ),
            );
            r.faces = vec![f as u32];
            r.vertices = face.to_vec();
            r.position = Some(x.position(face[0]));
            r
        });
    }
}

/// The fan from the first corner of face `f`, as renderers draw it: `(k, [face[0], face[k],
/// face[k + 1]], zero_area)` per triangle. Only for faces with non-zero area.
fn fan<'a>(x: &'a Context, f: usize) -> impl Iterator<Item = (usize, [u32; 3], bool)> + 'a {
    let face = x.mesh.face(f);
    // A zero-area face has no fan to judge (it is a zero-area-face finding).
    let end = if x.unit[f] == DVec3::ZERO {
        1
    } else {
        face.len() - 1
    };
    (1..end).map(move |k| {
        let tri = [face[0], face[k], face[k + 1]];
        (k, tri, zero_area(&x.p, &tri, newell(&x.p, &tri)))
    })
}

/// `degenerate-fan`: a zero-area triangle in the fan of a face that has an area.
pub(crate) fn degenerate_fans(x: &Context, c: &mut Collector) {
    for f in 0..x.unit.len() {
        let face = x.mesh.face(f);
        for (k, tri, zero) in fan(x, f) {
            if !zero {
                continue;
            }
            c.add(Check::DegenerateFan, || {
                let mut r = Finding::new(
                    Check::DegenerateFan,
                    format!(
                        "face {}: its fan triangle ({}) from the first corner has zero \
                         area, so vertex {} drops out of the interpolation when the face is \
                         fan-triangulated; start the face at another corner or split it",
                        x.fnum(f as u64),
                        x.vjoin(&tri),
                        x.vnum(face[k])
                    ),
                );
                r.faces = vec![f as u32];
                r.vertices = vec![face[k], face[0], face[k + 1]];
                r.position = Some(x.position(face[k]));
                r
            });
        }
    }
}

/// `sliver-face`: the face's sharpest non-degenerate fan triangle has an angle below
/// `cfg.sliver_min_angle_deg`.
pub(crate) fn sliver_faces(x: &Context, c: &mut Collector) {
    let sliver_rad = x.cfg.sliver_min_angle_deg.to_radians();
    for f in 0..x.unit.len() {
        let face = x.mesh.face(f);
        let mut worst: Option<(f64, usize)> = None;
        for (k, tri, zero) in fan(x, f) {
            if zero {
                continue;
            }
            let [a, b, d] = tri.map(|i| x.p[i as usize]);
            let ang = smallest_angle(a, b, d);
            if worst.is_none_or(|(w, _)| ang < w) {
                worst = Some((ang, k));
            }
        }
        let Some((ang, k)) = worst.filter(|&(a, _)| a < sliver_rad) else {
            continue;
        };
        c.add(Check::SliverFace, || {
            let tri = [face[0], face[k], face[k + 1]];
            let what = if face.len() == 3 {
                String::new()
            } else {
                format!(" (fan triangle {})", x.vjoin(&tri))
            };
            let mut r = Finding::new(
                Check::SliverFace,
                format!(
                    "face {} is a sliver{what}: smallest angle {:.3}° < {}°",
                    x.fnum(f as u64),
                    ang.to_degrees(),
                    x.cfg.sliver_min_angle_deg
                ),
            );
            r.faces = vec![f as u32];
            r.vertices = tri.to_vec();
            r.position = Some(x.position(face[0]));
            r.value = Some(ang.to_degrees());
            r
        });
    }
}

/// `zero-normal`: a used vertex whose normal has zero length.
pub(crate) fn zero_normals(x: &Context, c: &mut Collector) {
    for (v, n) in x.normals.iter().enumerate() {
        if !x.used[v] || n.is_some() {
            continue;
        }
        c.add(Check::ZeroNormal, || {
            let mut r = Finding::new(
                Check::ZeroNormal,
                format!(
                    "vertex {} at {} has a zero-length normal; shadelab substitutes +z, \
                     other renderers draw black",
                    x.vnum(v as u32),
                    fmt_pos(x.mesh.positions[v])
                ),
            );
            r.vertices = vec![v as u32];
            r.position = Some(x.position(v as u32));
            r
        });
    }
}

/// [`Context::far_normals`].
fn far_normals(x: &Context) -> Vec<(usize, f64, u32)> {
    if !x.has_normals() {
        return Vec::new();
    }
    let mut best = vec![(f64::NEG_INFINITY, u32::MAX); x.normals.len()];
    for (f, &u) in x.unit.iter().enumerate() {
        if u == DVec3::ZERO {
            continue;
        }
        for &v in x.mesh.face(f) {
            if let Some(n) = x.normals[v as usize] {
                let d = n.dot(u);
                if d > best[v as usize].0 {
                    best[v as usize] = (d, f as u32);
                }
            }
        }
    }
    let cos_thr = x.cfg.normal_disagreement_deg.to_radians().cos();
    best.into_iter()
        .enumerate()
        .filter(|&(v, (d, f))| x.used[v] && f != u32::MAX && d < cos_thr)
        .map(|(v, (d, f))| (v, d, f))
        .collect()
}

/// `flipped-normal`: a vertex normal pointing away from every incident face.
pub(crate) fn flipped_normals(x: &Context, c: &mut Collector) {
    for &(v, d, f) in x.far_normals.iter().filter(|&&(_, d, _)| d < 0.0) {
        let deg = d.clamp(-1.0, 1.0).acos().to_degrees();
        c.add(Check::FlippedNormal, || {
            let msg = format!(
                "vertex {}'s normal points away from every incident face ({deg:.1}° \
                 from the nearest, face {}): a reversed normal or faces wound clockwise",
                x.vnum(v as u32),
                x.fnum(f)
            );
            normal_finding(x, Check::FlippedNormal, msg, v, f, deg)
        });
    }
}

/// `unrepresentative-normal`: a vertex normal farther than the threshold from every incident
/// face, yet on their side (docs/model.md §4).
pub(crate) fn unrepresentative_normals(x: &Context, c: &mut Collector) {
    for &(v, d, f) in x.far_normals.iter().filter(|&&(_, d, _)| d >= 0.0) {
        let deg = d.clamp(-1.0, 1.0).acos().to_degrees();
        c.add(Check::UnrepresentativeNormal, || {
            let msg = format!(
                "vertex {}'s normal is {deg:.1}° from every incident face (nearest: \
                 face {}; threshold {}°): the shading hides the geometry",
                x.vnum(v as u32),
                x.fnum(f),
                x.cfg.normal_disagreement_deg
            );
            normal_finding(x, Check::UnrepresentativeNormal, msg, v, f, deg)
        });
    }
}

fn normal_finding(x: &Context, check: Check, msg: String, v: usize, f: u32, deg: f64) -> Finding {
    let mut r = Finding::new(check, msg);
    r.vertices = vec![v as u32];
    r.faces = vec![f];
    r.position = Some(x.position(v as u32));
    r.value = Some(deg);
    r
}

/// Used vertices welded into an earlier one: `(v, r, same_normal, same_scalar)` with `r` the
/// first vertex of the weld.
fn coincident<'a>(x: &'a Context) -> impl Iterator<Item = (usize, usize, bool, bool)> + 'a {
    let m = x.mesh;
    (0..m.positions.len()).filter_map(move |v| {
        let r = x.first[x.welded.remap[v] as usize] as usize;
        if r == v || !x.used[v] {
            return None;
        }
        // Two mesh vertices of one `v` record (split by normal or smoothing group) are the
        // file's one vertex, not a duplicate.
        if x.src
            .is_some_and(|s| s.vertex_records[v] == s.vertex_records[r])
        {
            return None;
        }
        let same_normal = !x.has_normals() || m.normals[v] == m.normals[r];
        let same_scalar = m.scalars.is_empty() || m.scalars[v] == m.scalars[r];
        Some((v, r, same_normal, same_scalar))
    })
}

/// `duplicate-vertex`: a vertex at another's position with the same normal and scalar.
pub(crate) fn duplicate_vertices(x: &Context, c: &mut Collector) {
    for (v, r, same_normal, same_scalar) in coincident(x) {
        if !(same_normal && same_scalar) {
            continue;
        }
        c.add(Check::DuplicateVertex, || {
            let msg = format!(
                "vertex {} duplicates vertex {} at {} with the same attributes; faces \
                 using one or the other do not share their edges (weld them)",
                x.vnum(v as u32),
                x.vnum(r as u32),
                fmt_pos(x.mesh.positions[v])
            );
            let mut f = Finding::new(Check::DuplicateVertex, msg);
            f.vertices = vec![v as u32, r as u32];
            f.position = Some(x.position(v as u32));
            f
        });
    }
}

/// `split-vertex`: a vertex at another's position with a different normal or scalar.
pub(crate) fn split_vertices(x: &Context, c: &mut Collector) {
    for (v, r, same_normal, same_scalar) in coincident(x) {
        if same_normal && same_scalar {
            continue;
        }
        c.add(Check::SplitVertex, || {
            let msg = format!(
                "vertex {} shares its position {} with vertex {} but not its {} (a hard \
                 edge)",
                x.vnum(v as u32),
                fmt_pos(x.mesh.positions[v]),
                x.vnum(r as u32),
                if same_normal { "scalar" } else { "normal" }
            );
            let mut f = Finding::new(Check::SplitVertex, msg);
            f.vertices = vec![v as u32, r as u32];
            f.position = Some(x.position(v as u32));
            f
        });
    }
}

/// `t-junction`: every T-vertex the mesh crate's search finds on the welded mesh.
pub(crate) fn t_junctions(x: &Context, c: &mut Collector) {
    for t in &x.tv {
        c.add(Check::TJunction, || {
            let off = if t.offset > 0.0 {
                format!(", {:.2e} off its line", t.offset)
            } else {
                String::new()
            };
            let mut f = Finding::new(
                Check::TJunction,
                format!(
                    "vertex {} lies on edge {}–{} of face {} (t = {:.3}{off})",
                    x.vnum(t.vertex),
                    x.vnum(t.edge.0),
                    x.vnum(t.edge.1),
                    x.fnum(t.face),
                    t.t
                ),
            );
            f.vertices = vec![t.vertex, t.edge.0, t.edge.1];
            f.faces = vec![t.face];
            f.position = Some(t.position.to_array());
            f.value = Some(t.t);
            f
        });
    }
}

/// `non-manifold-edge`: a welded edge with more than two faces.
pub(crate) fn non_manifold_edges(x: &Context, c: &mut Collector) {
    for e in (0..x.adj.edges.len()).filter(|&e| x.proper_edge(e)) {
        // Distinct faces that keep three corners: a collapsed face (`f 2 2 3`) runs its one
        // remaining edge twice and shares nothing (mesh-info's count drops it too).
        let mut faces: Vec<u32> = x
            .adj
            .faces_of(e)
            .iter()
            .copied()
            .filter(|&f| !x.collapsed[f as usize])
            .collect();
        faces.dedup();
        if faces.len() <= 2 {
            continue;
        }
        let [a, b] = x.adj.edges[e];
        c.add(Check::NonManifoldEdge, || {
            let (ia, ib) = (x.first[a as usize], x.first[b as usize]);
            let listed: Vec<String> = faces
                .iter()
                .take(8)
                .map(|&f| x.fnum(f).to_string())
                .collect();
            let more = if faces.len() > 8 { ", …" } else { "" };
            let mut f = Finding::new(
                Check::NonManifoldEdge,
                format!(
                    "edge {}–{} is shared by {} faces ({}{more}); a manifold edge has at \
                     most two",
                    x.vnum(ia),
                    x.vnum(ib),
                    faces.len(),
                    listed.join(", ")
                ),
            );
            f.vertices = vec![ia, ib];
            f.faces = faces.clone();
            f.position = Some(x.position(ia));
            f
        });
    }
}

/// Welded edges along T-edges (the long edge and its pieces), sorted: open by construction,
/// they belong to the T-junction, not to a boundary.
fn t_edge_pieces(x: &Context) -> Vec<[u32; 2]> {
    let tv = &x.tv;
    let w = |i: u32| x.welded.remap[i as usize];
    let mut pieces: Vec<[u32; 2]> = Vec::new();
    let mut k = 0;
    while k < tv.len() {
        let mut chain = vec![w(tv[k].edge.0)];
        let (face, corner) = (tv[k].face, tv[k].corner);
        let end = w(tv[k].edge.1);
        while k < tv.len() && tv[k].face == face && tv[k].corner == corner {
            chain.push(w(tv[k].vertex));
            k += 1;
        }
        chain.push(end);
        pieces.push([chain[0].min(end), chain[0].max(end)]);
        for pair in chain.windows(2) {
            pieces.push([pair[0].min(pair[1]), pair[0].max(pair[1])]);
        }
    }
    pieces.sort_unstable();
    pieces.dedup();
    pieces
}

/// `boundary-loop`: the open edges (one face, not along a T-edge) grouped into connected
/// chains, one finding per chain.
pub(crate) fn boundary_loops(x: &Context, c: &mut Collector) {
    let t_pieces = t_edge_pieces(x);
    let open: Vec<usize> = x
        .boundary_edges()
        .filter(|&e| t_pieces.binary_search(&x.adj.edges[e]).is_err())
        .collect();
    if open.is_empty() {
        return;
    }
    let mut parent: Vec<u32> = (0..x.wm.positions.len() as u32).collect();
    let find = |parent: &mut Vec<u32>, mut i: u32| {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    };
    for &e in &open {
        let [a, b] = x.adj.edges[e];
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
    // Group the open edges by component (root), in order of first appearance.
    let mut by_root: Vec<(u32, usize)> = open
        .iter()
        .map(|&e| (find(&mut parent, x.adj.edges[e][0]), e))
        .collect();
    by_root.sort_unstable();
    for group in by_root.chunk_by(|p, q| p.0 == q.0) {
        c.add(Check::BoundaryLoop, || {
            let e = group[0].1;
            let [a, b] = x.adj.edges[e];
            let (ia, ib) = (x.first[a as usize], x.first[b as usize]);
            let face = x.adj.faces_of(e)[0];
            let mut f = Finding::new(
                Check::BoundaryLoop,
                format!(
                    "open boundary of {} edge{} through edge {}–{} (face {}); the mesh \
                     is not closed there",
                    group.len(),
                    if group.len() == 1 { "" } else { "s" },
                    x.vnum(ia),
                    x.vnum(ib),
                    x.fnum(face),
                ),
            );
            f.vertices = vec![ia, ib];
            f.faces = vec![face];
            f.position = Some(x.position(ia));
            f.value = Some(group.len() as f64);
            f
        });
    }
}

/// `faceting`: smooth edges (two faces sharing both vertices, so shaded smoothly) that turn by
/// more than the silhouette tolerance allows at the screen radius (docs/model.md §4), listed
/// worst first. Returns the faceting summary of the whole mesh.
pub(crate) fn faceting(x: &Context, c: &mut Collector) -> FacetingSummary {
    let cfg = x.cfg;
    let raw = EdgeAdjacency::new(x.mesh);
    let r = cfg.screen_radius_px;
    let cos_ok = if cfg.faceting_tolerance_px >= r {
        -1.0
    } else {
        // r (1 − cos(θ/2)) ≤ tol ⇔ cos(θ/2) ≥ 1 − tol/r ⇔ cos θ ≥ 2 (1 − tol/r)² − 1.
        let h = 1.0 - cfg.faceting_tolerance_px / r;
        2.0 * h * h - 1.0
    };
    let mut max_turn = 0.0f64;
    let mut max_edge = None;
    let mut smooth_edges = 0;
    let mut over: Vec<(f64, usize)> = Vec::new();
    for (e, &[a, b]) in raw.edges.iter().enumerate() {
        let faces = raw.faces_of(e);
        if faces.len() != 2 || a == b || faces[0] == faces[1] {
            continue;
        }
        let (u1, u2) = (x.unit[faces[0] as usize], x.unit[faces[1] as usize]);
        if u1 == DVec3::ZERO || u2 == DVec3::ZERO {
            continue;
        }
        smooth_edges += 1;
        let cos = u1.dot(u2).clamp(-1.0, 1.0);
        if cos < cos_ok {
            over.push((cos, e));
        }
        let turn = cos.acos();
        if max_edge.is_none() || turn > max_turn {
            max_turn = turn;
            max_edge = Some([a, b]);
        }
    }
    c.count_only(Check::Faceting, over.len());
    list_faceting(x, c, &raw, over);
    faceting_summary(
        cfg,
        max_turn,
        max_edge,
        c.count(Check::Faceting),
        smooth_edges,
    )
}

/// List the `max_listed` sharpest of the smooth edges `over` (cosine of the turn, edge of
/// `raw`), sharpest first (ties by edge).
fn list_faceting(x: &Context, c: &mut Collector, raw: &EdgeAdjacency, mut over: Vec<(f64, usize)>) {
    let cfg = x.cfg;
    let keep = cfg.max_listed.min(over.len());
    let order = |p: &(f64, usize), q: &(f64, usize)| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1));
    if keep > 0 && keep < over.len() {
        over.select_nth_unstable_by(keep - 1, order);
    }
    over.truncate(keep);
    over.sort_by(order);
    let r = cfg.screen_radius_px;
    let ok_deg = faceting_summary(cfg, 0.0, None, 0, 0).max_turn_ok_deg;
    for &(cos, e) in &over {
        let [a, b] = raw.edges[e];
        let faces = raw.faces_of(e);
        let turn = cos.acos();
        let dev = r * (1.0 - (0.5 * turn).cos());
        let mut f = Finding::new(
            Check::Faceting,
            format!(
                "faces {} and {} turn by {:.2}° across smooth edge {}–{}: at a screen \
                 radius of {r} px the silhouette deviates {dev:.2} px from a smooth outline \
                 (> {} px; turns up to {:.2}° keep within it)",
                x.fnum(faces[0]),
                x.fnum(faces[1]),
                turn.to_degrees(),
                x.vnum(a),
                x.vnum(b),
                cfg.faceting_tolerance_px,
                ok_deg
            ),
        );
        f.vertices = vec![a, b];
        f.faces = faces.to_vec();
        f.position = Some(x.position(a));
        f.value = Some(dev);
        c.list(f);
    }
}

/// `unused-vertex`: a vertex no face uses.
pub(crate) fn unused_vertices(x: &Context, c: &mut Collector) {
    for (v, &u) in x.used.iter().enumerate() {
        if u {
            continue;
        }
        c.add(Check::UnusedVertex, || {
            let mut f = Finding::new(
                Check::UnusedVertex,
                format!(
                    "vertex {} at {} is used by no face",
                    x.vnum(v as u32),
                    fmt_pos(x.mesh.positions[v])
                ),
            );
            f.vertices = vec![v as u32];
            f.position = Some(x.position(v as u32));
            f
        });
    }
}

fn fmt_pos(p: Vec3) -> String {
    format!("({}, {}, {})", p.x, p.y, p.z)
}

/// Smallest interior angle (radians) of triangle (a, b, c): the one opposite the shortest edge.
fn smallest_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (ab, bc, ca) = (
        (b - a).length_squared(),
        (c - b).length_squared(),
        (a - c).length_squared(),
    );
    // Corner opposite the shortest edge.
    let (o, x, y) = if bc <= ab && bc <= ca {
        (a, b, c)
    } else if ca <= ab {
        (b, c, a)
    } else {
        (c, a, b)
    };
    let (e1, e2) = (x - o, y - o);
    e1.cross(e2).length().atan2(e1.dot(e2))
}

/// `inconsistent-winding`: two faces sharing an edge (after welding) that run it the same way
/// ([`winding_conflicts`]); collapsed faces are left out.
pub(crate) fn inconsistent_winding(x: &Context, c: &mut Collector) {
    for e in winding_conflicts(&x.wm, &x.adj) {
        let faces = x.adj.faces_of(e);
        if faces.iter().any(|&f| x.collapsed[f as usize]) {
            continue;
        }
        let [a, b] = x.adj.edges[e];
        let (ia, ib) = (x.first[a as usize], x.first[b as usize]);
        c.add(Check::InconsistentWinding, || {
            let mut f = Finding::new(
                Check::InconsistentWinding,
                format!(
                    "faces {} and {} both run edge {}–{} the same way: one of them is wound \
                     backwards, so its facet normal (and computed vertex normals) point the \
                     other way",
                    x.fnum(faces[0]),
                    x.fnum(faces[1]),
                    x.vnum(ia),
                    x.vnum(ib)
                ),
            );
            f.vertices = vec![ia, ib];
            f.faces = faces.to_vec();
            f.position = Some(x.position(ia));
            f
        });
    }
}

/// `non-convex-face`: a polygon (four or more corners, with an area) that is not convex in its
/// Newell plane.
pub(crate) fn non_convex_faces(x: &Context, c: &mut Collector) {
    for f in 0..x.unit.len() {
        let face = x.mesh.face(f);
        if face.len() < 4 || x.unit[f] == DVec3::ZERO || is_convex(&x.p, face) {
            continue;
        }
        c.add(Check::NonConvexFace, || {
            let mut r = Finding::new(
                Check::NonConvexFace,
                format!(
                    "face {} (corners {}) is concave: a fan from its first corner, as most \
                     renderers triangulate, draws outside it; triangulate it in the modeller",
                    x.fnum(f as u64),
                    x.vjoin(face)
                ),
            );
            r.faces = vec![f as u32];
            r.vertices = face.to_vec();
            r.position = Some(x.position(face[0]));
            r
        });
    }
}

/// `non-planar-face`: a polygon whose farthest corner from its Newell plane (through the
/// corners' mean) is more than [`crate::NON_PLANAR_REL`] of its longest edge away.
pub(crate) fn non_planar_faces(x: &Context, c: &mut Collector) {
    for f in 0..x.unit.len() {
        let face = x.mesh.face(f);
        let u = x.unit[f];
        if face.len() < 4 || u == DVec3::ZERO {
            continue;
        }
        let q: Vec<DVec3> = face.iter().map(|&i| x.p[i as usize]).collect();
        let o = q[0];
        let mean = q.iter().map(|&p| p - o).sum::<DVec3>() / q.len() as f64;
        let off = q
            .iter()
            .map(|&p| (p - o - mean).dot(u).abs())
            .fold(0.0, f64::max);
        let longest = (0..q.len())
            .map(|k| (q[(k + 1) % q.len()] - q[k]).length())
            .fold(0.0, f64::max);
        let rel = off / longest;
        if rel <= crate::NON_PLANAR_REL {
            continue;
        }
        c.add(Check::NonPlanarFace, || {
            let mut r = Finding::new(
                Check::NonPlanarFace,
                format!(
                    "face {} (corners {}) is not planar: a corner is {:.3e} of its longest edge \
                     off its plane (> {}); its two triangulations draw different surfaces",
                    x.fnum(f as u64),
                    x.vjoin(face),
                    rel,
                    crate::NON_PLANAR_REL
                ),
            );
            r.faces = vec![f as u32];
            r.vertices = face.to_vec();
            r.position = Some(x.position(face[0]));
            r.value = Some(rel);
            r
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smallest_angle_of_a_right_isoceles_triangle_is_45_degrees() {
        let a = smallest_angle(DVec3::ZERO, DVec3::X, DVec3::Y);
        assert!((a.to_degrees() - 45.0).abs() < 1e-12);
    }
}
