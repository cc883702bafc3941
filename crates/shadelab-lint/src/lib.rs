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
//! - `inconsistent-winding` (warning): two faces sharing an edge (after welding) run it the
//!   same way, so one is wound backwards: its facet normal, and a computed vertex normal, flip.
//! - `non-convex-face` (warning): a polygon with a reflex corner in its Newell plane
//!   ([`shadelab_core::mesh::is_convex`]); a fan from its first corner draws outside it.
//! - `non-planar-face` (warning): a polygon whose corners leave its Newell plane by more than
//!   [`NON_PLANAR_REL`] of its size; its triangulations disagree about the surface.
//!
//! References: in messages, vertices are the file's 1-based `v` record numbers and faces its
//! 1-based face numbers (for a generated mesh, its own 1-based numbering); every [`Finding`]
//! carries them (`vertex_records`, `face_numbers`, `line`) beside the loaded mesh's 0-based
//! internal ids (`vertices`, `faces`).
//! - `invalid-input` (error): a file that cannot be read as a mesh (made by the CLI).

mod checks;
mod collect;

use checks::Context;
use collect::Collector;
use serde::Serialize;
use shadelab_core::Mesh;
use shadelab_mesh::obj::LoadedObj;
use shadelab_mesh::topology::TopologyOptions;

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
    /// Neighbours wound against each other.
    InconsistentWinding,
    /// Polygon with a reflex corner.
    NonConvexFace,
    /// Polygon out of its plane.
    NonPlanarFace,
}

impl Check {
    /// Every check, in report order.
    pub const ALL: [Check; 17] = [
        Check::InvalidInput,
        Check::ZeroNormal,
        Check::FlippedNormal,
        Check::TJunction,
        Check::ZeroAreaFace,
        Check::DegenerateFan,
        Check::SliverFace,
        Check::NonManifoldEdge,
        Check::InconsistentWinding,
        Check::NonConvexFace,
        Check::NonPlanarFace,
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
            Check::InconsistentWinding => "inconsistent-winding",
            Check::NonConvexFace => "non-convex-face",
            Check::NonPlanarFace => "non-planar-face",
        }
    }

    /// Whether the finding is about a vertex (its location is the vertex's `v` record) rather
    /// than a face (the face's `f` record).
    pub fn is_about_a_vertex(self) -> bool {
        matches!(
            self,
            Check::ZeroNormal
                | Check::FlippedNormal
                | Check::UnrepresentativeNormal
                | Check::DuplicateVertex
                | Check::SplitVertex
                | Check::UnusedVertex
        )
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
    /// Vertex indices involved (0-based, internal ids of the loaded mesh).
    pub vertices: Vec<u32>,
    /// Face indices involved (0-based internal ids, in file order).
    pub faces: Vec<u32>,
    /// The same vertices as the file's 1-based `v` record numbers (a generated mesh: its own
    /// 1-based numbering).
    pub vertex_records: Vec<u32>,
    /// The same faces as 1-based face numbers (the n-th `f` record of the file).
    pub face_numbers: Vec<u32>,
    /// The file's line the finding is located at (the face's `f` record, or for a vertex
    /// finding its `v` record), when the mesh came from a file.
    pub line: Option<u32>,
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
            vertex_records: Vec::new(),
            face_numbers: Vec::new(),
            line: None,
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
    /// 256 px radius (a mesh filling a 512 px image) and half a pixel. 20 listed.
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

/// The checks that only add findings, each over the shared [`Context`]; the faceting check,
/// which also measures the whole mesh, runs after them.
const CHECKS: [fn(&Context, &mut Collector); 15] = [
    checks::zero_area_faces,
    checks::degenerate_fans,
    checks::sliver_faces,
    checks::zero_normals,
    checks::flipped_normals,
    checks::unrepresentative_normals,
    checks::duplicate_vertices,
    checks::split_vertices,
    checks::t_junctions,
    checks::non_manifold_edges,
    checks::boundary_loops,
    checks::unused_vertices,
    checks::inconsistent_winding,
    checks::non_convex_faces,
    checks::non_planar_faces,
];

/// A polygon is non-planar when a corner is farther than this fraction of its longest edge from
/// its Newell plane (through the corners' mean): beyond it the two triangulations of a warped quad
/// differ by more than a thousandth of its size (a pixel on a face 1000 px across), so renderers
/// that split it differently draw visibly different surfaces and shading.
pub const NON_PLANAR_REL: f64 = 1e-3;

/// Run every check on `mesh` (a validated mesh: finite positions, in-range indices, faces of at
/// least three corners), numbering its vertices and faces from 1 in the messages.
pub fn lint(mesh: &Mesh, cfg: &LintConfig) -> LintReport {
    run(mesh, None, cfg)
}

/// Run every check on a mesh read from a file: messages and [`Finding`]s refer to the file's
/// own `v` records, face numbers and lines, and vertices that are one `v` record (split by
/// normals or smoothing groups) are never reported as duplicates of each other.
pub fn lint_obj(loaded: &LoadedObj, cfg: &LintConfig) -> LintReport {
    run(&loaded.mesh, Some(loaded), cfg)
}

fn run(mesh: &Mesh, src: Option<&LoadedObj>, cfg: &LintConfig) -> LintReport {
    let x = Context::new(mesh, src, cfg);
    // The checks run in parallel, each into its own collector, joined in `CHECKS` order: the
    // same counts and listing as running them one after the other.
    use rayon::prelude::*;
    let parts: Vec<Collector> = CHECKS
        .par_iter()
        .map(|check| {
            let mut c = Collector::new(cfg.max_listed);
            check(&x, &mut c);
            c
        })
        .collect();
    let mut c = Collector::new(cfg.max_listed);
    for part in parts {
        c.absorb(part);
    }
    let faceting = checks::faceting(&x, &mut c);
    let mut r = LintReport {
        vertices: mesh.positions.len(),
        faces: mesh.face_count(),
        triangles: mesh.triangle_count(),
        has_normals: x.has_normals(),
        errors: 0,
        warnings: 0,
        notes: 0,
        counts: Vec::new(),
        findings: Vec::new(),
        edges: x.adj.edges.iter().filter(|e| e[0] != e[1]).count(),
        boundary_edges: x.boundary_edges().count(),
        faceting,
        config: *cfg,
    };
    c.finish(&mut r);
    for f in &mut r.findings {
        x.locate(f);
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn severities_are_ordered() {
        assert!(Severity::Note < Severity::Warning && Severity::Warning < Severity::Error);
        assert_eq!(Severity::parse("warning"), Some(Severity::Warning));
        assert_eq!(Check::TJunction.code(), "t-junction");
    }
}
