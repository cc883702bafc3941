//! Mesh lint: every mesh-level check at once, reported like a compiler's diagnostics (a
//! [`Severity`], a [`Check`] code, a message, the vertex and face indices and a position).
//! Invariant: the counts are complete whatever `max_listed` is; only the listing is capped, and
//! every pass over the mesh is linear or near-linear (welding by hash grid, edge adjacency by
//! buckets, the T-junction search by a uniform grid), so a 1M-triangle mesh takes seconds.
//!
//! The checks, with their severity:
//! - `t-junction` (warning): a vertex on the interior of another face's edge
//!   ([`shadelab_mesh::repair::find_t_vertices_welded`]); the shading jumps and the surface may crack.
//! - `zero-area-face` (warning): Newell normal below [`shadelab_mesh::normals::ZERO_AREA_REL`]
//!   relative to the face's size; renderers skip it.
//! - `degenerate-fan` (warning): a non-degenerate polygon whose fan from its first corner (how
//!   shadelab, tobj and most loaders triangulate) has a zero-area triangle, which drops a
//!   corner from the interpolation, as a T-junction does.
//! - `sliver-face` (warning): a fan triangle whose smallest angle is below the threshold.
//! - `duplicate-vertex` (warning): vertices at one position (welding tolerance) with the same
//!   normal and scalar (an unwelded mesh: its faces do not share edges).
//! - `split-vertex` (note): vertices at one position with different normals (a hard edge).
//! - `non-manifold-edge` (warning): an edge (after welding) with more than two faces.
//! - `boundary-loop` (note): a chain of edges with one face each (the mesh is open there);
//!   edges along T-edges are not counted (they are the T-junction's).
//! - `zero-normal` (error): a vertex normal of zero length (renderers substitute one or draw
//!   black).
//! - `flipped-normal` (error): a vertex normal pointing away from every incident face (by the
//!   faces' winding: either the normal or the winding is reversed).
//! - `unrepresentative-normal` (warning): a vertex normal farther than the threshold from every
//!   incident face's normal (docs/model.md §4: averaged normals that hide the geometry, as on
//!   a corrugated strip or a cube with shared corners).
//! - `faceting` (warning): an edge between two faces sharing their vertices (so shaded
//!   smoothly) that turns by θ, whose silhouette would deviate `r (1 − cos(θ/2))` pixels
//!   from the smooth surface at a screen radius of `r` pixels (the regular N-gon's deviation
//!   with θ = 2π/N, docs/model.md §4), above the tolerance (0.5 px by default).
//! - `unused-vertex` (note): a vertex no face uses.
//! - `invalid-input` (error): a file that cannot be read as a mesh (made by the CLI).

use glam::{DVec3, Vec3};
use serde::Serialize;
use shadelab_core::Mesh;
use shadelab_mesh::normals::{ZERO_AREA_REL, weld};
use shadelab_mesh::repair::find_t_vertices_welded;
use shadelab_mesh::topology::{EdgeAdjacency, TopologyOptions};

/// How serious a finding is. Ordered: `Note < Warning < Error`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// Worth knowing; not a defect by itself.
    Note,
    /// Likely to show as an artifact.
    Warning,
    /// The mesh is broken or renders wrongly.
    Error,
}

impl Severity {
    /// `error | warning | note`.
    pub fn name(self) -> &'static str {
        match self {
            Severity::Note => "note",
            Severity::Warning => "warning",
            Severity::Error => "error",
        }
    }

    /// Parse [`Self::name`].
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "note" => Some(Severity::Note),
            "warning" => Some(Severity::Warning),
            "error" => Some(Severity::Error),
            _ => None,
        }
    }
}

/// The checks, in the order they are reported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Check {
    /// The file could not be read as a mesh.
    InvalidInput,
    /// Zero-length vertex normal.
    ZeroNormal,
    /// Vertex normal away from every incident face.
    FlippedNormal,
    /// Vertex on another face's edge.
    TJunction,
    /// Face of zero area.
    ZeroAreaFace,
    /// Zero-area triangle in a polygon's fan.
    DegenerateFan,
    /// Fan triangle with a tiny angle.
    SliverFace,
    /// Edge with more than two faces.
    NonManifoldEdge,
    /// Coincident vertices with equal attributes.
    DuplicateVertex,
    /// Vertex normal far from every incident face.
    UnrepresentativeNormal,
    /// Smooth edge turning too much for the screen size.
    Faceting,
    /// Coincident vertices with different normals.
    SplitVertex,
    /// Open boundary.
    BoundaryLoop,
    /// Vertex used by no face.
    UnusedVertex,
}

impl Check {
    /// Every check, in report order.
    pub const ALL: [Check; 14] = [
        Check::InvalidInput,
        Check::ZeroNormal,
        Check::FlippedNormal,
        Check::TJunction,
        Check::ZeroAreaFace,
        Check::DegenerateFan,
        Check::SliverFace,
        Check::NonManifoldEdge,
        Check::DuplicateVertex,
        Check::UnrepresentativeNormal,
        Check::Faceting,
        Check::SplitVertex,
        Check::BoundaryLoop,
        Check::UnusedVertex,
    ];

    /// The code shown in brackets (`warning[t-junction]`).
    pub fn code(self) -> &'static str {
        match self {
            Check::InvalidInput => "invalid-input",
            Check::ZeroNormal => "zero-normal",
            Check::FlippedNormal => "flipped-normal",
            Check::TJunction => "t-junction",
            Check::ZeroAreaFace => "zero-area-face",
            Check::DegenerateFan => "degenerate-fan",
            Check::SliverFace => "sliver-face",
            Check::NonManifoldEdge => "non-manifold-edge",
            Check::DuplicateVertex => "duplicate-vertex",
            Check::UnrepresentativeNormal => "unrepresentative-normal",
            Check::Faceting => "faceting",
            Check::SplitVertex => "split-vertex",
            Check::BoundaryLoop => "boundary-loop",
            Check::UnusedVertex => "unused-vertex",
        }
    }

    /// The check's severity.
    pub fn severity(self) -> Severity {
        match self {
            Check::InvalidInput | Check::ZeroNormal | Check::FlippedNormal => Severity::Error,
            Check::SplitVertex | Check::BoundaryLoop | Check::UnusedVertex => Severity::Note,
            _ => Severity::Warning,
        }
    }
}

/// One diagnostic.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    /// What was checked.
    pub check: Check,
    /// How serious it is.
    pub severity: Severity,
    /// One sentence naming the location and the measured value.
    pub message: String,
    /// Vertex indices involved (0-based, of the loaded mesh).
    pub vertices: Vec<u32>,
    /// Face indices involved (0-based, in file order).
    pub faces: Vec<u32>,
    /// A position to look at.
    pub position: Option<[f32; 3]>,
    /// The measured value the message names (t, angle in degrees, pixels…), if any.
    pub value: Option<f64>,
}

impl Finding {
    /// A finding of `check` with its severity.
    pub fn new(check: Check, message: String) -> Self {
        Self {
            check,
            severity: check.severity(),
            message,
            vertices: Vec::new(),
            faces: Vec::new(),
            position: None,
            value: None,
        }
    }

    /// `warning[t-junction]: vertex 12 lies on edge 3–7 of face 5 (t = 0.500)`.
    pub fn headline(&self) -> String {
        format!(
            "{}[{}]: {}",
            self.severity.name(),
            self.check.code(),
            self.message
        )
    }
}

/// How many findings a check made (complete) and how many are listed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct CheckCount {
    /// The check.
    pub check: Check,
    /// Its severity.
    pub severity: Severity,
    /// Findings made.
    pub count: usize,
    /// Findings in [`LintReport::findings`].
    pub listed: usize,
}

/// The faceting measure of the whole mesh.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FacetingSummary {
    /// Screen radius the mesh is assumed drawn at, pixels.
    pub screen_radius_px: f64,
    /// Tolerated silhouette deviation, pixels.
    pub tolerance_px: f64,
    /// Largest turning angle between two faces sharing an edge and its vertices, degrees.
    pub max_turn_deg: f64,
    /// Its silhouette deviation `r (1 − cos(θ/2))`, pixels.
    pub max_deviation_px: f64,
    /// The edge where it turns most (vertex indices), if any smooth edge exists.
    pub edge: Option<[u32; 2]>,
    /// Largest turn within the tolerance at this radius: `2 acos(1 − tol / r)`, degrees.
    pub max_turn_ok_deg: f64,
    /// Smooth edges turning more than that.
    pub edges_over: usize,
    /// Smooth edges examined (exactly two faces sharing both vertices).
    pub smooth_edges: usize,
}

/// Lint parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LintConfig {
    /// Vertices closer than this × the bounding-box diagonal are one point.
    pub weld_rel_tol: f32,
    /// T-junction tolerance relative to the edge length.
    pub t_junction_rel_tol: f32,
    /// A fan triangle with a smaller angle (degrees) is a sliver.
    pub sliver_min_angle_deg: f64,
    /// A vertex normal farther (degrees) than this from every incident face is unrepresentative.
    pub normal_disagreement_deg: f64,
    /// Screen radius (pixels) at which faceting is judged.
    pub screen_radius_px: f64,
    /// Tolerated silhouette deviation (pixels).
    pub faceting_tolerance_px: f64,
    /// Findings listed per check (counts stay complete).
    pub max_listed: usize,
}

impl LintConfig {
    /// Default thresholds. Slivers: 1° (a triangle 57× longer than high). Normals: 40°, above
    /// a hexagonal prism's 30° between vertex and face normals (a coarse but honest
    /// tessellation), below a cube corner's 54.7° and a 45° corrugated strip's. Faceting: a
    /// 256 px radius (a mesh filling a 512 px image) and the 0.5 px of the issue. 20 listed.
    pub const DEFAULT: Self = Self {
        weld_rel_tol: shadelab_mesh::normals::DEFAULT_WELD_REL_TOL,
        t_junction_rel_tol: shadelab_mesh::topology::DEFAULT_T_JUNCTION_REL_TOL,
        sliver_min_angle_deg: 1.0,
        normal_disagreement_deg: 40.0,
        screen_radius_px: 256.0,
        faceting_tolerance_px: 0.5,
        max_listed: 20,
    };
}

impl LintConfig {
    /// The tolerances as the mesh crate takes them.
    pub fn topology(&self) -> TopologyOptions {
        TopologyOptions {
            weld_rel_tol: self.weld_rel_tol,
            t_junction_rel_tol: self.t_junction_rel_tol,
            ..TopologyOptions::default()
        }
    }
}

impl Default for LintConfig {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Everything the lint found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LintReport {
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Faces.
    pub faces: usize,
    /// Triangles of a fan triangulation.
    pub triangles: usize,
    /// Whether the mesh carries vertex normals (normal checks are skipped otherwise).
    pub has_normals: bool,
    /// Findings by severity (complete counts).
    pub errors: usize,
    /// Warnings.
    pub warnings: usize,
    /// Notes.
    pub notes: usize,
    /// Per check with at least one finding.
    pub counts: Vec<CheckCount>,
    /// Listed findings, in [`Check::ALL`] order, each check's worst or first ones.
    pub findings: Vec<Finding>,
    /// Edges (after welding).
    pub edges: usize,
    /// Edges with one face (after welding), T-edges included.
    pub boundary_edges: usize,
    /// The faceting measure.
    pub faceting: FacetingSummary,
    /// The parameters used.
    pub config: LintConfig,
}

impl LintReport {
    /// A report holding only `findings` (e.g. an input error), with no mesh statistics.
    pub fn from_findings(findings: Vec<Finding>, cfg: &LintConfig) -> Self {
        let mut r = Self {
            vertices: 0,
            faces: 0,
            triangles: 0,
            has_normals: false,
            errors: 0,
            warnings: 0,
            notes: 0,
            counts: Vec::new(),
            findings: Vec::new(),
            edges: 0,
            boundary_edges: 0,
            faceting: faceting_summary(cfg, 0.0, None, 0, 0),
            config: *cfg,
        };
        let mut c = Collector::new(cfg.max_listed);
        for f in findings {
            c.push(f);
        }
        c.finish(&mut r);
        r
    }

    /// The highest severity found, if any.
    pub fn worst(&self) -> Option<Severity> {
        self.counts.iter().map(|c| c.severity).max()
    }

    /// Whether any finding is at least `level`.
    pub fn reaches(&self, level: Severity) -> bool {
        self.worst().is_some_and(|w| w >= level)
    }
}

fn faceting_summary(
    cfg: &LintConfig,
    max_turn: f64,
    edge: Option<[u32; 2]>,
    edges_over: usize,
    smooth_edges: usize,
) -> FacetingSummary {
    let r = cfg.screen_radius_px;
    let ok = if cfg.faceting_tolerance_px >= r {
        180.0
    } else {
        2.0 * (1.0 - cfg.faceting_tolerance_px / r).acos().to_degrees()
    };
    FacetingSummary {
        screen_radius_px: r,
        tolerance_px: cfg.faceting_tolerance_px,
        max_turn_deg: max_turn.to_degrees(),
        max_deviation_px: r * (1.0 - (0.5 * max_turn).cos()),
        edge,
        max_turn_ok_deg: ok,
        edges_over,
        smooth_edges,
    }
}

/// Findings per check: complete counts, a capped list.
struct Collector {
    max: usize,
    counts: Vec<usize>,
    lists: Vec<Vec<Finding>>,
}

impl Collector {
    fn new(max: usize) -> Self {
        Self {
            max,
            counts: vec![0; Check::ALL.len()],
            lists: vec![Vec::new(); Check::ALL.len()],
        }
    }

    fn slot(check: Check) -> usize {
        Check::ALL
            .iter()
            .position(|&c| c == check)
            .expect("every check is in ALL")
    }

    /// Count one finding; `make` builds it only while the list has room.
    fn add(&mut self, check: Check, make: impl FnOnce() -> Finding) {
        let k = Self::slot(check);
        self.counts[k] += 1;
        if self.lists[k].len() < self.max {
            self.lists[k].push(make());
        }
    }

    fn push(&mut self, f: Finding) {
        let check = f.check;
        self.add(check, || f);
    }

    /// Count `n` findings of `check` without listing them (they were listed by [`Self::list`]).
    fn count_only(&mut self, check: Check, n: usize) {
        self.counts[Self::slot(check)] += n;
    }

    /// List `f` without counting it.
    fn list(&mut self, f: Finding) {
        let k = Self::slot(f.check);
        if self.lists[k].len() < self.max {
            self.lists[k].push(f);
        }
    }

    fn finish(self, r: &mut LintReport) {
        for (k, &check) in Check::ALL.iter().enumerate() {
            let count = self.counts[k];
            if count == 0 {
                continue;
            }
            let severity = check.severity();
            match severity {
                Severity::Error => r.errors += count,
                Severity::Warning => r.warnings += count,
                Severity::Note => r.notes += count,
            }
            r.counts.push(CheckCount {
                check,
                severity,
                count,
                listed: self.lists[k].len(),
            });
        }
        r.findings = self.lists.into_iter().flatten().collect();
    }
}

fn fmt_pos(p: Vec3) -> String {
    format!("({}, {}, {})", p.x, p.y, p.z)
}

/// Zero-area test of the mesh crate ([`ZERO_AREA_REL`]) for a face with Newell normal `n`.
fn zero_area(p: &[DVec3], face: &[u32], n: DVec3) -> bool {
    let mut l2 = 0.0f64;
    let mut m2 = 0.0f64;
    let mut prev = p[face[face.len() - 1] as usize];
    for &i in face {
        let q = p[i as usize];
        l2 = l2.max((q - prev).length_squared());
        m2 = m2.max(q.length_squared());
        prev = q;
    }
    let l = l2.sqrt();
    n.length() <= ZERO_AREA_REL * l * (l + m2.sqrt())
}

/// Run every check on `mesh` (a validated mesh: finite positions, in-range indices, faces of at
/// least three corners; [`shadelab_mesh::obj::load_obj`] guarantees it).
pub fn lint(mesh: &Mesh, cfg: &LintConfig) -> LintReport {
    let mut c = Collector::new(cfg.max_listed);
    let nv = mesh.positions.len();
    let nf = mesh.face_count();
    let p: Vec<DVec3> = mesh.positions.iter().map(|q| q.as_dvec3()).collect();
    let topo = cfg.topology();

    // Faces: unit normals, zero-area faces, degenerate fans, slivers.
    let sliver_rad = cfg.sliver_min_angle_deg.to_radians();
    let mut unit = vec![DVec3::ZERO; nf];
    let mut used = vec![false; nv];
    for f in 0..nf {
        let face = mesh.face(f);
        for &v in face {
            used[v as usize] = true;
        }
        let o = p[face[0] as usize];
        let mut n = DVec3::ZERO;
        for k in 1..face.len() - 1 {
            n += (p[face[k] as usize] - o).cross(p[face[k + 1] as usize] - o);
        }
        if zero_area(&p, face, n) {
            c.add(Check::ZeroAreaFace, || {
                let mut x = Finding::new(
                    Check::ZeroAreaFace,
                    format!(
                        "face {f} has zero area (corners {}); renderers skip it",
                        join(face)
                    ),
                );
                x.faces = vec![f as u32];
                x.vertices = face.to_vec();
                x.position = Some(mesh.positions[face[0] as usize].to_array());
                x
            });
            continue;
        }
        unit[f] = n / n.length();
        // The fan from the first corner, as renderers draw it.
        let mut worst: Option<(f64, usize)> = None;
        for k in 1..face.len() - 1 {
            let tri = [face[0], face[k], face[k + 1]];
            let [a, b, d] = tri.map(|i| p[i as usize]);
            let tn = (b - a).cross(d - a);
            if zero_area(&p, &tri, tn) {
                c.add(Check::DegenerateFan, || {
                    let mut x = Finding::new(
                        Check::DegenerateFan,
                        format!(
                            "face {f}: its fan triangle ({}) from the first corner has zero \
                             area, so vertex {} drops out of the interpolation when the face is \
                             fan-triangulated; start the face at another corner or split it",
                            join(&tri),
                            face[k]
                        ),
                    );
                    x.faces = vec![f as u32];
                    x.vertices = vec![face[k], face[0], face[k + 1]];
                    x.position = Some(mesh.positions[face[k] as usize].to_array());
                    x
                });
                continue;
            }
            let ang = smallest_angle(a, b, d);
            if worst.is_none_or(|(w, _)| ang < w) {
                worst = Some((ang, k));
            }
        }
        if let Some((ang, k)) = worst.filter(|&(a, _)| a < sliver_rad) {
            c.add(Check::SliverFace, || {
                let tri = [face[0], face[k], face[k + 1]];
                let what = if face.len() == 3 {
                    String::new()
                } else {
                    format!(" (fan triangle {})", join(&tri))
                };
                let mut x = Finding::new(
                    Check::SliverFace,
                    format!(
                        "face {f} is a sliver{what}: smallest angle {:.3}° < {}°",
                        ang.to_degrees(),
                        cfg.sliver_min_angle_deg
                    ),
                );
                x.faces = vec![f as u32];
                x.vertices = tri.to_vec();
                x.position = Some(mesh.positions[face[0] as usize].to_array());
                x.value = Some(ang.to_degrees());
                x
            });
        }
    }

    // Vertex normals against their incident faces.
    let has_normals = !mesh.normals.is_empty();
    if has_normals {
        let mut best = vec![(f64::NEG_INFINITY, u32::MAX); nv];
        let nrm: Vec<Option<DVec3>> = mesh
            .normals
            .iter()
            .map(|n| n.as_dvec3().try_normalize().filter(|_| n.length() > 1e-12))
            .collect();
        for f in 0..nf {
            if unit[f] == DVec3::ZERO {
                continue;
            }
            for &v in mesh.face(f) {
                if let Some(n) = nrm[v as usize] {
                    let d = n.dot(unit[f]);
                    if d > best[v as usize].0 {
                        best[v as usize] = (d, f as u32);
                    }
                }
            }
        }
        let cos_thr = cfg.normal_disagreement_deg.to_radians().cos();
        for v in 0..nv {
            if !used[v] {
                continue;
            }
            let Some(_) = nrm[v] else {
                c.add(Check::ZeroNormal, || {
                    let mut x = Finding::new(
                        Check::ZeroNormal,
                        format!(
                            "vertex {v} at {} has a zero-length normal; shadelab substitutes +z, \
                             other renderers draw black",
                            fmt_pos(mesh.positions[v])
                        ),
                    );
                    x.vertices = vec![v as u32];
                    x.position = Some(mesh.positions[v].to_array());
                    x
                });
                continue;
            };
            let (d, f) = best[v];
            if f == u32::MAX || d >= cos_thr {
                continue;
            }
            let deg = d.clamp(-1.0, 1.0).acos().to_degrees();
            let check = if d < 0.0 {
                Check::FlippedNormal
            } else {
                Check::UnrepresentativeNormal
            };
            c.add(check, || {
                let msg = if d < 0.0 {
                    format!(
                        "vertex {v}'s normal points away from every incident face ({deg:.1}° \
                         from the nearest, face {f}): a reversed normal or faces wound clockwise"
                    )
                } else {
                    format!(
                        "vertex {v}'s normal is {deg:.1}° from every incident face (nearest: \
                         face {f}; threshold {}°): the shading hides the geometry",
                        cfg.normal_disagreement_deg
                    )
                };
                let mut x = Finding::new(check, msg);
                x.vertices = vec![v as u32];
                x.faces = vec![f];
                x.position = Some(mesh.positions[v].to_array());
                x.value = Some(deg);
                x
            });
        }
    }

    // Welding: duplicates and split vertices; the face-preserving welded mesh for topology.
    let welded = weld(mesh, cfg.weld_rel_tol);
    let first = welded.first_inputs();
    for v in 0..nv {
        let r = first[welded.remap[v] as usize] as usize;
        if r == v || !used[v] {
            continue;
        }
        let same_normal = !has_normals || mesh.normals[v] == mesh.normals[r];
        let same_scalar = mesh.scalars.is_empty() || mesh.scalars[v] == mesh.scalars[r];
        let check = if same_normal && same_scalar {
            Check::DuplicateVertex
        } else {
            Check::SplitVertex
        };
        c.add(check, || {
            let msg = if check == Check::DuplicateVertex {
                format!(
                    "vertex {v} duplicates vertex {r} at {} with the same attributes; faces \
                     using one or the other do not share their edges (weld them)",
                    fmt_pos(mesh.positions[v])
                )
            } else {
                format!(
                    "vertex {v} shares its position {} with vertex {r} but not its {} (a hard \
                     edge)",
                    fmt_pos(mesh.positions[v]),
                    if same_normal { "scalar" } else { "normal" }
                )
            };
            let mut x = Finding::new(check, msg);
            x.vertices = vec![v as u32, r as u32];
            x.position = Some(mesh.positions[v].to_array());
            x
        });
    }
    let wm = welded.faces_over(mesh);
    let adj = EdgeAdjacency::new(&wm);

    // T-junctions.
    let tv = find_t_vertices_welded(mesh, &welded, &wm, &adj, &topo);
    for t in &tv {
        c.add(Check::TJunction, || {
            let off = if t.offset > 0.0 {
                format!(", {:.2e} off its line", t.offset)
            } else {
                String::new()
            };
            let mut x = Finding::new(
                Check::TJunction,
                format!(
                    "vertex {} lies on edge {}–{} of face {} (t = {:.3}{off})",
                    t.vertex, t.edge.0, t.edge.1, t.face, t.t
                ),
            );
            x.vertices = vec![t.vertex, t.edge.0, t.edge.1];
            x.faces = vec![t.face];
            x.position = Some(t.position.to_array());
            x.value = Some(t.t);
            x
        });
    }
    // Welded edges along T-edges (the long edge and its pieces) are open by construction.
    let mut t_pieces: Vec<[u32; 2]> = Vec::new();
    {
        let w = |i: u32| welded.remap[i as usize];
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
            t_pieces.push([chain[0].min(end), chain[0].max(end)]);
            for pair in chain.windows(2) {
                t_pieces.push([pair[0].min(pair[1]), pair[0].max(pair[1])]);
            }
        }
        t_pieces.sort_unstable();
        t_pieces.dedup();
    }

    // Non-manifold edges and boundary loops.
    let mut boundary_edges = 0;
    let mut parent: Vec<u32> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    for (e, &[a, b]) in adj.edges.iter().enumerate() {
        if a == b {
            continue;
        }
        let faces = adj.faces_of(e);
        if faces.len() > 2 {
            c.add(Check::NonManifoldEdge, || {
                let (ia, ib) = (first[a as usize], first[b as usize]);
                let listed: Vec<String> = faces.iter().take(8).map(|f| f.to_string()).collect();
                let more = if faces.len() > 8 { ", …" } else { "" };
                let mut x = Finding::new(
                    Check::NonManifoldEdge,
                    format!(
                        "edge {ia}–{ib} is shared by {} faces ({}{more}); a manifold edge has at \
                         most two",
                        faces.len(),
                        listed.join(", ")
                    ),
                );
                x.vertices = vec![ia, ib];
                x.faces = faces.to_vec();
                x.position = Some(mesh.positions[ia as usize].to_array());
                x
            });
        } else if faces.len() == 1 {
            boundary_edges += 1;
            if t_pieces.binary_search(&[a, b]).is_err() {
                open.push(e);
            }
        }
    }
    if !open.is_empty() {
        parent.extend(0..wm.positions.len() as u32);
        let find = |parent: &mut Vec<u32>, mut i: u32| {
            while parent[i as usize] != i {
                parent[i as usize] = parent[parent[i as usize] as usize];
                i = parent[i as usize];
            }
            i
        };
        for &e in &open {
            let [a, b] = adj.edges[e];
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            parent[ra.max(rb) as usize] = ra.min(rb);
        }
        // Group the open edges by component (root), in order of first appearance.
        let mut by_root: Vec<(u32, usize)> = open
            .iter()
            .map(|&e| (find(&mut parent, adj.edges[e][0]), e))
            .collect();
        by_root.sort_unstable();
        let mut k = 0;
        while k < by_root.len() {
            let root = by_root[k].0;
            let mut j = k;
            while j < by_root.len() && by_root[j].0 == root {
                j += 1;
            }
            let group = &by_root[k..j];
            c.add(Check::BoundaryLoop, || {
                let [a, b] = adj.edges[group[0].1];
                let (ia, ib) = (first[a as usize], first[b as usize]);
                let mut x = Finding::new(
                    Check::BoundaryLoop,
                    format!(
                        "open boundary of {} edge{} through edge {ia}–{ib} (face {}); the mesh \
                         is not closed there",
                        group.len(),
                        if group.len() == 1 { "" } else { "s" },
                        adj.faces_of(group[0].1)[0]
                    ),
                );
                x.vertices = vec![ia, ib];
                x.faces = vec![adj.faces_of(group[0].1)[0]];
                x.position = Some(mesh.positions[ia as usize].to_array());
                x.value = Some(group.len() as f64);
                x
            });
            k = j;
        }
    }

    // Faceting: edges whose two faces share both vertices (smoothly shaded).
    let raw = EdgeAdjacency::new(mesh);
    let cos_ok = {
        let r = cfg.screen_radius_px;
        if cfg.faceting_tolerance_px >= r {
            -1.0
        } else {
            // r (1 − cos(θ/2)) ≤ tol ⇔ cos(θ/2) ≥ 1 − tol/r ⇔ cos θ ≥ 2 (1 − tol/r)² − 1.
            let h = 1.0 - cfg.faceting_tolerance_px / r;
            2.0 * h * h - 1.0
        }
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
        let (u1, u2) = (unit[faces[0] as usize], unit[faces[1] as usize]);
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
    if !over.is_empty() {
        let n_over = over.len();
        let keep = cfg.max_listed.min(n_over);
        if keep > 0 && keep < n_over {
            over.select_nth_unstable_by(keep - 1, |x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        }
        over.truncate(keep);
        over.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        c.count_only(Check::Faceting, n_over);
        let r = cfg.screen_radius_px;
        let ok_deg = faceting_summary(cfg, 0.0, None, 0, 0).max_turn_ok_deg;
        for &(cos, e) in &over {
            let [a, b] = raw.edges[e];
            let faces = raw.faces_of(e);
            let turn = cos.acos();
            let dev = r * (1.0 - (0.5 * turn).cos());
            let mut x = Finding::new(
                Check::Faceting,
                format!(
                    "faces {} and {} turn by {:.2}° across smooth edge {a}–{b}: at a screen \
                     radius of {r} px the silhouette deviates {dev:.2} px from a smooth outline \
                     (> {} px; turns up to {:.2}° keep within it)",
                    faces[0],
                    faces[1],
                    turn.to_degrees(),
                    cfg.faceting_tolerance_px,
                    ok_deg
                ),
            );
            x.vertices = vec![a, b];
            x.faces = faces.to_vec();
            x.position = Some(mesh.positions[a as usize].to_array());
            x.value = Some(dev);
            c.list(x);
        }
    }

    for (v, &u) in used.iter().enumerate() {
        if !u {
            c.add(Check::UnusedVertex, || {
                let mut x = Finding::new(
                    Check::UnusedVertex,
                    format!(
                        "vertex {v} at {} is used by no face",
                        fmt_pos(mesh.positions[v])
                    ),
                );
                x.vertices = vec![v as u32];
                x.position = Some(mesh.positions[v].to_array());
                x
            });
        }
    }

    let mut r = LintReport {
        vertices: nv,
        faces: nf,
        triangles: mesh.triangle_count(),
        has_normals,
        errors: 0,
        warnings: 0,
        notes: 0,
        counts: Vec::new(),
        findings: Vec::new(),
        edges: adj.edges.iter().filter(|e| e[0] != e[1]).count(),
        boundary_edges,
        faceting: faceting_summary(cfg, max_turn, max_edge, 0, smooth_edges),
        config: *cfg,
    };
    r.faceting.edges_over = c.counts[Collector::slot(Check::Faceting)];
    c.finish(&mut r);
    r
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

fn join(v: &[u32]) -> String {
    v.iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smallest_angle_of_a_right_isoceles_triangle_is_45_degrees() {
        let a = smallest_angle(DVec3::ZERO, DVec3::X, DVec3::Y);
        assert!((a.to_degrees() - 45.0).abs() < 1e-12);
    }

    #[test]
    fn severities_are_ordered() {
        assert!(Severity::Note < Severity::Warning && Severity::Warning < Severity::Error);
        assert_eq!(Severity::parse("warning"), Some(Severity::Warning));
        assert_eq!(Check::TJunction.code(), "t-junction");
    }
}
