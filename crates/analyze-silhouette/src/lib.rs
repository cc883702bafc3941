//! Silhouette faceting: how far the rendered outline of a tessellated surface lies from the true
//! outline under the same camera (docs/model.md §4: a regular N-gon of projected radius r px
//! deviates by at most r(1 − cos(π/N)); ε px needs N ≥ π / acos(1 − ε/r)).
//!
//! - The measured outline comes from the render's coverage, located to sub-pixel precision on
//!   the contour edges that produced it ([`extract`]).
//! - The reference is the analytic outline of the generator's surface ([`reference`](mod@reference)), or the
//!   outline of a finer reference mesh extracted the same way as the input's.
//! - Deviation is measured both ways (input → reference and reference → input), Hausdorff-style.
//! - Per contour edge, the deviation predicted from the geometry is set beside the one measured
//!   on the outline, and beside an interval read from the coverage and primitive ids alone
//!   ([`coverage`]), which the prediction must lie in.
//! - A sweep over N rebuilds the generator family ([`family`]) under the same camera, beside the
//!   closed form, and the N needed for a target ε is computed and verified by rendering.
//!
//! Invariant: every figure is in pixels of the input's image; the camera is the input's for every
//! render (sweep members, reference mesh), so only the tessellation changes.

pub mod coverage;
pub mod extract;
pub mod family;
pub mod geom;
pub mod reference;

use extract::Outline;
use family::Family;
use geom::{SegmentIndex, sample_segment};
use glam::DVec2;
use serde::Serialize;
use shadelab_core::{CameraInside, Mesh, Projection, RenderError, RenderOptions, Scene, render};
use shadelab_mesh::generate::AnalyticSurface;
use std::f64::consts::PI;
use thiserror::Error;

/// Spacing (px) of the points at which outlines are sampled for the deviation: small against
/// the deviations measured (the largest error it causes is at a polygon vertex, where the
/// sampled chord cuts the corner by much less than a pixel).
pub const SAMPLE_STEP_PX: f64 = 0.25;

/// A coverage overlap (intersection over union) below this makes a warning: the reference is
/// then probably misplaced and the deviations measure that, not faceting.
pub const POOR_OVERLAP_IOU: f64 = 0.5;

/// Largest N rendered for the sweep or the target check (a uv-sphere-4096x2048 has 8 million
/// faces); larger ones are reported, not rendered.
pub const MAX_RENDERED_N: u32 = 4096;

/// A finer mesh of the same object to compare with.
#[derive(Clone, Debug)]
pub struct ReferenceMesh {
    /// Display name (file name).
    pub name: String,
    /// The mesh, in the same object space as the input's mesh.
    pub mesh: Mesh,
}

/// What is measured.
#[derive(Clone, Debug)]
pub struct Input {
    /// Display name (generator name or file name); a generator name enables the sweep over N.
    pub name: String,
    /// The scene: one mesh (possibly drawn by several nodes), camera, image size.
    pub scene: Scene,
    /// How the scene is rendered (shading, interpolation, threads, limits).
    pub options: RenderOptions,
    /// The exact surface of the mesh (object space), if known.
    pub surface: Option<AnalyticSurface>,
    /// A reference mesh; when given it is the reference, even if `surface` is known.
    pub reference: Option<ReferenceMesh>,
}

/// How to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Segment counts of the sweep (empty: no sweep). Needs a generator family input.
    pub sweep_n: Vec<u32>,
    /// Target deviation ε (px) for which the needed N is computed and verified.
    pub target_eps_px: Option<f64>,
    /// Whether each edge's deviation interval from the coverage alone ([`coverage`]) is
    /// searched: most of the analysis's time on a smooth mesh. Without it the edge records'
    /// `coverage_lo_px` / `coverage_hi_px` are `None` (so no edge is `coverage_compared`) and
    /// the edge summary has no `coverage` part; every other field has the same bits.
    pub coverage: bool,
}

impl Config {
    /// The sweep the closed form is checked on: N = 8, 16, 32, 64, 128, and ε = 0.5 px.
    pub fn standard() -> Self {
        Self {
            sweep_n: vec![8, 16, 32, 64, 128],
            target_eps_px: Some(0.5),
            coverage: true,
        }
    }

    /// Only the input itself: no sweep, no target.
    pub fn single() -> Self {
        Self {
            sweep_n: Vec::new(),
            target_eps_px: None,
            coverage: true,
        }
    }
}

impl Default for Config {
    fn default() -> Self {
        Self::standard()
    }
}

/// The eye inside the analytic surface's solid: that test is exact, so its "winding number" is 1.
const SURFACE_INSIDE: CameraInside = CameraInside { winding: 1.0 };

/// Why the silhouette cannot be measured.
#[derive(Debug, Error)]
pub enum Error {
    /// No reference outline is available.
    #[error(
        "no reference outline for '{0}': it has no analytic surface with an outline (sphere, \
         cylinder, cone, torus generators have one); give a finer mesh with --reference MESH.obj"
    )]
    NoReference(String),
    /// The scene holds several meshes.
    #[error("the scene holds {0} meshes; silhouette analysis compares one mesh with its reference")]
    MultipleMeshes(usize),
    /// The camera is inside the mesh or the surface: there is no outline around it, so this
    /// analyzer refuses where others warn (the policy of [`shadelab_core::CameraInside`]).
    #[error(
        "{}; the silhouette is only defined from outside: move the eye out",
        .inside.condition(.what)
    )]
    CameraInside {
        /// "mesh", "reference mesh" or "analytic surface"
        what: &'static str,
        /// The condition (winding number 1 for the analytic surface's own test).
        inside: CameraInside,
    },
    /// Nothing covers a pixel.
    #[error("the input covers no pixel of the {width}×{height} image: nothing to outline")]
    NothingVisible {
        /// width
        width: u32,
        /// height
        height: u32,
    },
    /// The reference is out of view.
    #[error("the reference {0} has no outline inside the image")]
    ReferenceNotVisible(String),
    /// The reference mesh and the input do not overlap at all.
    #[error(
        "the reference mesh {0} does not overlap the input under this camera (no pixel covered \
         by both); it must be a finer tessellation of the same object, in the same object space"
    )]
    NoOverlap(String),
    /// A render failed.
    #[error("rendering {what}: {source}")]
    Render {
        /// which render
        what: String,
        /// why
        source: RenderError,
    },
}

/// One direction of the comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Direction {
    /// Largest distance (px) from a sample of one outline to the other outline.
    pub max_px: f64,
    /// Mean distance (px) over the samples (uniform in arc length).
    pub mean_px: f64,
    /// Number of samples.
    pub samples: usize,
}

/// Counts describing the measured outline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct OutlineStats {
    /// Covered pixels.
    pub covered_pixels: usize,
    /// Cracks (covered/uncovered neighbour pairs) located on a contour edge.
    pub subpixel_cracks: usize,
    /// Cracks located only to the pixel (no contour edge crosses them).
    pub pixel_level_cracks: usize,
    /// Contour edges of the mesh on screen.
    pub contour_edges: usize,
    /// Covered pixels on the image border.
    pub border_pixels: usize,
}

/// An outline vertex with its turning angle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CornerRecord {
    /// Screen x (px).
    pub x: f64,
    /// Screen y (px).
    pub y: f64,
    /// Polar angle about the reference outline's centre, degrees in [0, 360), y down.
    pub polar_deg: f64,
    /// Exterior (turning) angle, degrees.
    pub turning_deg: f64,
}

/// Summary of the turning angles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TurningSummary {
    /// Vertices where exactly two outline edges meet.
    pub count: usize,
    /// Mean turning angle, degrees.
    pub mean_deg: f64,
    /// Largest turning angle, degrees.
    pub max_deg: f64,
    /// Smallest turning angle, degrees.
    pub min_deg: f64,
    /// 360/N for a family input (the turning angle of a regular N-gon).
    pub regular_polygon_deg: Option<f64>,
}

/// One member of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepRow {
    /// Segments around the axis.
    pub n: u32,
    /// The generator name rendered.
    pub mesh: String,
    /// Measured maximum deviation (px).
    pub max_deviation_px: f64,
    /// Measured mean deviation (px).
    pub mean_deviation_px: f64,
    /// r(1 − cos(π/N)) with r = `radius_px`.
    pub closed_form_px: f64,
}

/// The N needed for a target ε and its verification by rendering.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetCheck {
    /// Target ε (px).
    pub eps_px: f64,
    /// The closed form's N ≥ π / acos(1 − ε/r), rounded up: where the search starts.
    pub closed_form_n: u32,
    /// The N recommended: the closed form's if its render meets ε, else the smallest N above it
    /// that the search ([`MAX_TARGET_RENDERS`] renders at most) found to meet ε by rendering.
    pub n_needed: u32,
    /// The member with `n_needed` segments, rendered.
    pub at_n: SweepRow,
    /// The member with one segment fewer, rendered (should exceed ε).
    pub at_n_minus_1: Option<SweepRow>,
    /// Whether the measured deviation at `n_needed` is within ε (false only when the search
    /// ran out of renders or reached [`MAX_RENDERED_N`]).
    pub meets_target: bool,
    /// ε is at least a triangle's deviation r/2, so that every N meets it in this view: the
    /// measure says nothing about the tessellation here.
    pub trivial: bool,
}

/// Most members rendered by the search for the N that meets a target ε (the closed form's N,
/// then steps of 1, 2, 4, … above it, then bisection).
pub const MAX_TARGET_RENDERS: usize = 16;

/// The smallest N ≥ `start` found to satisfy `meets` (evaluated by `measure`, memoised in the
/// returned list): `start` itself, else steps of 1, 2, 4, … up to the first N that meets, then
/// bisection between it and the last N that did not. The deviation is not exactly monotone in
/// N (pixel sampling), so the N returned is one that was rendered and met ε, and N − 1 was
/// rendered and did not, when the budget allows. `None` if no N within `max_n` and the budget
/// meets ε.
fn search_target<E>(
    start: u32,
    max_n: u32,
    mut measure: impl FnMut(u32) -> Result<SweepRow, E>,
    meets: impl Fn(&SweepRow) -> bool,
) -> Result<(Option<u32>, Vec<SweepRow>), E> {
    let mut rows: Vec<SweepRow> = Vec::new();
    let mut eval = |n: u32, rows: &mut Vec<SweepRow>| -> Result<bool, E> {
        if let Some(r) = rows.iter().find(|r| r.n == n) {
            return Ok(meets(r));
        }
        let r = measure(n)?;
        let ok = meets(&r);
        rows.push(r);
        Ok(ok)
    };
    if eval(start, &mut rows)? {
        return Ok((Some(start), rows));
    }
    let (mut lo, mut step) = (start, 1u32);
    let hi = loop {
        if rows.len() >= MAX_TARGET_RENDERS {
            return Ok((None, rows));
        }
        let n = lo.saturating_add(step).min(max_n);
        if n == lo {
            return Ok((None, rows));
        }
        if eval(n, &mut rows)? {
            break n;
        }
        lo = n;
        step = step.saturating_mul(2);
    };
    let mut hi = hi;
    while hi - lo > 1 && rows.len() < MAX_TARGET_RENDERS {
        let mid = lo + (hi - lo) / 2;
        if eval(mid, &mut rows)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok((Some(hi), rows))
}

/// A contour edge's rendered stretch must be at least this long (px) for its measured deviation
/// to be held to [`EDGE_AGREEMENT_PX`]: a stretch of a few pixels may be an occluded remnant
/// or a corner where the outline switches edges within a pixel.
pub const MIN_STRETCH_PX: f64 = 8.0;

/// ... and cover at least this fraction of the projected edge: the prediction is over the whole
/// edge, the measurement over the part the coverage shows on the outline, so they are compared
/// only where those are the same part (the extraction snaps a stretch to its edge's end within
/// 2 px of it).
pub const MIN_STRETCH_COVER: f64 = 0.9;

/// How close a compared edge's measured deviation must be to its prediction (px). Both take the
/// largest distance to the same analytic outline over points 0.25 px apart (the predicted over
/// the projected edge, the measured over the rendered stretch, with its own start), so they
/// differ by how far the sampled maximum lies from the true one: at most ~4 d δ² / L² for a
/// chord of sagitta d and length L sampled δ = 0.125 px off its peak, far below 1e-3 px; plus
/// the analytic outline's own chords (7e-5 px at a radius of 1000 px).
pub const EDGE_AGREEMENT_PX: f64 = 1e-3;

/// One contour edge of the mesh on the rendered outline: its deviation from the smooth
/// surface's outline predicted from the geometry beside the one measured on its rendered
/// stretch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EdgeRecord {
    /// The instance drawn.
    pub instance: u32,
    /// Its two mesh vertices.
    pub vertices: [u32; 2],
    /// The mesh faces it borders.
    pub faces: Vec<u32>,
    /// Why it is a contour edge.
    pub kind: extract::ContourKind,
    /// Projected ends (px).
    pub from: [f64; 2],
    /// Projected ends (px).
    pub to: [f64; 2],
    /// Projected length (px).
    pub length_px: f64,
    /// Length (px) of the rendered outline's stretch on it.
    pub stretch_px: f64,
    /// Outline cracks (covered/uncovered pixel pairs) located on it.
    pub cracks: u32,
    /// Of those, the ones whose covered pixel shows one of its faces (primitive ids).
    pub cracks_on_faces: u32,
    /// Largest distance (px) from the projected edge to the reference outline: from the mesh,
    /// the camera and the surface only (a reference mesh's outline is extracted from its own
    /// render) (docs/model.md §4.2, "Per edge").
    pub predicted_px: f64,
    /// Largest distance (px) from its stretch of the rendered outline to the reference outline.
    pub measured_px: f64,
    /// `measured_px − predicted_px`.
    pub difference_px: f64,
    /// Largest distance (px) from the outline points of its cracks alone (where the coverage
    /// ends, located on the edge, about a pixel apart) to the reference outline: at most
    /// `measured_px`, below it by how far the nearest crack lies from the peak (docs/model.md
    /// §4.2).
    pub at_cracks_px: f64,
    /// The stretch spans at least [`MIN_STRETCH_PX`] and [`MIN_STRETCH_COVER`] of the edge, so
    /// the two are held to [`EDGE_AGREEMENT_PX`].
    pub compared: bool,
    /// Cracks of the edge read from the coverage alone ([`coverage::edge_cracks`]): their covered
    /// pixel and both neighbours' along the outline show one of its faces.
    pub coverage_cracks: u32,
    /// Length (px) of their span along their principal axis, if they bound a line.
    pub coverage_span_px: Option<f64>,
    /// Length (px) of the outer extent the largest deviation is taken over: to where the
    /// neighbouring edges' fitted lines meet this one's, or the crack span at an end with none.
    pub coverage_extent_px: Option<f64>,
    /// Both ends of the outer extent are closed by a neighbour's fitted line within
    /// [`MAX_END_EXTENSION_PX`] (else `coverage_hi_px` is over the crack span at an open end, and
    /// bounds the deviation only if the peak lies within the span).
    pub coverage_closed: bool,
    /// Range (px) of the offset of the lines consistent with them, at their centre.
    pub coverage_offset_range_px: Option<f64>,
    /// Range of those lines' slopes (radians, to first order).
    pub coverage_slope_range: Option<f64>,
    /// Smallest deviation (px) from the reference outline, over the crack span, of a line
    /// consistent with the cracks (docs/model.md §4.2, "From the coverage").
    pub coverage_lo_px: Option<f64>,
    /// Largest such deviation (px).
    pub coverage_hi_px: Option<f64>,
    /// The edge is `compared`, its crack span is at least [`MIN_STRETCH_PX`], and a neighbouring
    /// edge's fitted line closes it at both ends within [`MAX_END_EXTENSION_PX`], so the
    /// prediction is held to the interval.
    pub coverage_compared: bool,
    /// How far (px) `predicted_px` lies outside `[coverage_lo_px, coverage_hi_px]` (0 inside).
    pub coverage_outside_px: Option<f64>,
}

/// A coverage-compared edge's neighbours' lines must meet its lines within this distance (px)
/// beyond its first and last cracks: the corner is [`coverage::NEIGHBOUR_DEPTH`] cracks (2–3 px)
/// beyond them, and nearly parallel neighbours whose lines may meet much farther make an
/// interval too wide to say anything.
pub const MAX_END_EXTENSION_PX: f64 = 6.0;

/// How far (px) the prediction may lie outside a compared edge's coverage interval and still be
/// within it: both take the largest distance over samples 0.25 px apart (the prediction over
/// the edge, the interval over the crack span, with their own starts), which miss the true
/// maximum by ~4 d δ²/L² (δ = 0.125 px, far below 1e-3 px); the reference's chords add 7e-5 px
/// and the golden-section search 1e-10 of the polygon's extent.
pub const COVERAGE_AGREEMENT_PX: f64 = 1e-3;

/// Summary of the per-edge comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EdgeSummary {
    /// Contour edges with a stretch on the outline (listed in `edges`).
    pub on_outline: usize,
    /// Contour edges on screen with no stretch on the outline (hidden, or inside the coverage).
    pub off_outline: usize,
    /// Listed edges that are compared.
    pub compared: usize,
    /// Largest |difference| over the compared edges (px).
    pub max_abs_difference_px: f64,
    /// [`EDGE_AGREEMENT_PX`].
    pub bound_px: f64,
    /// Largest predicted deviation over the listed edges (px).
    pub max_predicted_px: f64,
    /// Largest measured deviation over the listed edges (px).
    pub max_measured_px: f64,
    /// The comparison with the coverage intervals ([`Config::coverage`]; `None` without it).
    /// Its fields sit beside the others in the JSON.
    #[serde(flatten)]
    pub coverage: Option<CoverageSummary>,
}

/// Summary of the comparison of the predictions with the coverage intervals.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CoverageSummary {
    /// Listed edges whose prediction is held to their coverage interval.
    #[serde(rename = "coverage_compared")]
    pub compared: usize,
    /// Of those, the ones whose prediction lies within it (to [`COVERAGE_AGREEMENT_PX`]).
    #[serde(rename = "coverage_within")]
    pub within: usize,
    /// Largest interval width `hi − lo` over the coverage-compared edges (px).
    #[serde(rename = "max_coverage_width_px")]
    pub max_width_px: f64,
    /// Largest distance of a prediction outside its interval over them (px).
    #[serde(rename = "max_coverage_outside_px")]
    pub max_outside_px: f64,
    /// [`COVERAGE_AGREEMENT_PX`].
    #[serde(rename = "coverage_bound_px")]
    pub bound_px: f64,
}

/// The distances to the reference of the samples of an outline's pieces, from its geometry.
struct Pieces<'a> {
    /// Per piece of the outline, its samples' range in the geometry.
    ranges: &'a [SampleRange],
    /// The distances of the geometry's samples to the reference.
    to_ref: &'a [f64],
}

/// The per-edge records of `o` against the reference outline `reference`.
fn edge_records(
    o: &Outline,
    reference: &Geometry,
    frame: &Frame,
    with_coverage: bool,
    pieces: &Pieces,
) -> (Vec<EdgeRecord>, EdgeSummary) {
    // The nearest segment of the previous query: samples come along lines.
    let mut hint = 0;
    let mut max_dist = |pts: &[DVec2]| {
        pts.iter()
            .map(|&p| reference.index.nearest_distance(p, &mut hint))
            .fold(0.0, f64::max)
    };
    let mut at_cracks = vec![0.0f64; o.edges.len()];
    for &(s, p) in &o.crack_points {
        if frame.keeps(p) {
            at_cracks[s] = at_cracks[s].max(max_dist(&[p]));
        }
    }
    let per_edge = coverage::edge_cracks(o);
    let (fits, nbrs) = coverage::fits_and_neighbours(o, &per_edge);
    let mut recs = Vec::new();
    let mut buf = Vec::new();
    for ((piece, &s), r) in o.pieces.iter().zip(&o.piece_edge).zip(pieces.ranges) {
        let e = &o.edges[s];
        let [a, b] = o.segments[s];
        // The piece's kept samples (see `geometry_with_ranges`), their distances computed.
        if r.first == r.end {
            continue;
        }
        let measured = pieces.to_ref[r.first..r.end]
            .iter()
            .copied()
            .fold(0.0, f64::max);
        // The whole edge, every sample kept: the samples of the prediction are these.
        let whole = [piece.a, piece.b].map(|p| [p.x.to_bits(), p.y.to_bits()])
            == [a, b].map(|p| [p.x.to_bits(), p.y.to_bits()]);
        let predicted = if whole && r.all_kept {
            measured
        } else {
            buf.clear();
            sample_segment(a, b, SAMPLE_STEP_PX, &mut buf);
            max_dist(&buf)
        };
        let (length, stretch) = ((b - a).length(), (piece.b - piece.a).length());
        let fit = fits[s].as_ref();
        // The outer extent: to where the neighbouring edges' lines meet this one's.
        let ends = fit.map(|f| {
            [0, 1].map(|i| {
                let dir = if i == 0 { -1.0 } else { 1.0 };
                nbrs[s][i]
                    .and_then(|g| fits[g].as_ref())
                    .and_then(|g| coverage::end_beyond(f, g, dir))
            })
        });
        let closed = fit.is_some_and(|f| {
            let e = ends.unwrap_or_default();
            matches!(e, [Some(t0), Some(t1)]
                if f.span[0] - t0 <= MAX_END_EXTENSION_PX && t1 - f.span[1] <= MAX_END_EXTENSION_PX)
        });
        let iv = fit.filter(|_| with_coverage).and_then(|f| {
            let e = ends.unwrap_or_default();
            let outer = [e[0].unwrap_or(f.span[0]), e[1].unwrap_or(f.span[1])];
            coverage::interval(f, outer, &reference.index, |p| frame.keeps(p))
        });
        let span = fit.map(|f| f.span_px());
        let compared = stretch >= MIN_STRETCH_PX && stretch >= MIN_STRETCH_COVER * length;
        let coverage_compared =
            compared && closed && iv.is_some() && span.is_some_and(|l| l >= MIN_STRETCH_PX);
        recs.push(EdgeRecord {
            instance: e.instance,
            vertices: e.vertices,
            faces: e.faces.clone(),
            kind: e.kind,
            from: [a.x, a.y],
            to: [b.x, b.y],
            length_px: length,
            stretch_px: stretch,
            cracks: o.edge_cracks[s],
            cracks_on_faces: o.edge_cracks_on_faces[s],
            predicted_px: predicted,
            measured_px: measured,
            difference_px: measured - predicted,
            at_cracks_px: at_cracks[s],
            compared,
            coverage_cracks: per_edge[s].len() as u32,
            coverage_span_px: span,
            coverage_closed: closed,
            coverage_offset_range_px: fit.map(|f| f.offset_range()),
            coverage_slope_range: fit.map(|f| f.slope_range()),
            coverage_extent_px: iv.and(fit).map(|f| {
                let e = ends.unwrap_or_default();
                e[1].unwrap_or(f.span[1]) - e[0].unwrap_or(f.span[0])
            }),
            coverage_lo_px: iv.map(|v| v[0]),
            coverage_hi_px: iv.map(|v| v[1]),
            coverage_compared,
            coverage_outside_px: iv.map(|[lo, hi]| (lo - predicted).max(predicted - hi).max(0.0)),
        });
    }
    let compared: Vec<&EdgeRecord> = recs.iter().filter(|r| r.compared).collect();
    let cov: Vec<&EdgeRecord> = recs.iter().filter(|r| r.coverage_compared).collect();
    let summary = EdgeSummary {
        on_outline: recs.len(),
        off_outline: o.edges.len() - recs.len(),
        compared: compared.len(),
        max_abs_difference_px: compared
            .iter()
            .map(|r| r.difference_px.abs())
            .fold(0.0, f64::max),
        bound_px: EDGE_AGREEMENT_PX,
        max_predicted_px: recs.iter().map(|r| r.predicted_px).fold(0.0, f64::max),
        max_measured_px: recs.iter().map(|r| r.measured_px).fold(0.0, f64::max),
        coverage: with_coverage.then(|| CoverageSummary {
            compared: cov.len(),
            within: cov
                .iter()
                .filter(|r| {
                    r.coverage_outside_px
                        .is_some_and(|d| d <= COVERAGE_AGREEMENT_PX)
                })
                .count(),
            max_width_px: cov
                .iter()
                .filter_map(|r| Some(r.coverage_hi_px? - r.coverage_lo_px?))
                .fold(0.0, f64::max),
            max_outside_px: cov
                .iter()
                .filter_map(|r| r.coverage_outside_px)
                .fold(0.0, f64::max),
            bound_px: COVERAGE_AGREEMENT_PX,
        }),
    };
    (recs, summary)
}

/// Per-sample detail for plots (not serialised: large).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Detail {
    /// Input outline samples: (x, y, distance to the reference) px.
    pub measured: Vec<[f64; 3]>,
    /// Reference outline samples: (x, y, distance to the input outline) px.
    pub reference: Vec<[f64; 3]>,
    /// Coverage mask of the input render, row 0 first.
    pub covered: Vec<bool>,
    /// Centre of the reference outline (px): the middle of its bounding box.
    pub centroid: [f64; 2],
}

/// The silhouette report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The input.
    pub input: String,
    /// What it is compared with.
    pub reference: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Camera projection.
    pub projection: String,
    /// Hausdorff distance between the two outlines (px): the larger of both directions' maxima.
    pub max_deviation_px: f64,
    /// Mean of the two directions' mean distances (px).
    pub mean_deviation_px: f64,
    /// Input outline → reference outline.
    pub input_to_reference: Direction,
    /// Reference outline → input outline.
    pub reference_to_input: Direction,
    /// Circumradius (px) of the reference outline about its centre (the middle of its bounding
    /// box): the r of the closed form.
    pub radius_px: f64,
    /// Segments N of the input, for a generator family.
    pub n: Option<u32>,
    /// r(1 − cos(π/N)) for the input's N.
    pub closed_form_px: Option<f64>,
    /// Intersection over union of input and reference coverage (reference meshes only).
    pub coverage_iou: Option<f64>,
    /// The measured outline.
    pub outline: OutlineStats,
    /// Turning angles summary.
    pub turning: TurningSummary,
    /// Outline vertices, sorted by polar angle.
    pub corners: Vec<CornerRecord>,
    /// The per-edge comparison.
    pub edge_summary: Option<EdgeSummary>,
    /// The contour edges on the outline, predicted beside measured, in the order of their
    /// vertex ids.
    pub edges: Vec<EdgeRecord>,
    /// The sweep over N.
    pub sweep: Vec<SweepRow>,
    /// N for a target ε.
    pub target: Option<TargetCheck>,
    /// Problems that did not stop the analysis.
    pub warnings: Vec<String>,
    /// Samples for plots.
    #[serde(skip)]
    pub detail: Detail,
}

/// r(1 − cos(π/N)): the sagitta of a regular N-gon inscribed in a circle of radius r.
pub fn closed_form(radius_px: f64, n: u32) -> f64 {
    radius_px * (1.0 - (PI / n as f64).cos())
}

/// The smallest N with r(1 − cos(π/N)) ≤ ε: N ≥ π / acos(1 − ε/r), and at least 3.
pub fn n_needed(radius_px: f64, eps_px: f64) -> u32 {
    let c = (1.0 - eps_px / radius_px).clamp(-1.0, 1.0);
    let n = (PI / c.acos()).ceil();
    if n.is_finite() {
        (n as u32).max(3)
    } else {
        u32::MAX
    }
}

/// A set of outline geometry with its samples.
struct Geometry {
    index: SegmentIndex,
    samples: Vec<DVec2>,
}

fn bounds(w: u32, h: u32) -> (DVec2, DVec2) {
    (
        DVec2::splat(-2.0),
        DVec2::new(w as f64 + 2.0, h as f64 + 2.0),
    )
}

/// Samples within this distance (px) of the centre of a covered pixel on the image border are
/// left out of both directions: the image edge cuts the measured outline there, not the mesh.
pub const BORDER_EXCLUSION_PX: f64 = 2.0;

/// The image and which of its border pixels are covered: where samples are comparable.
struct Frame<'a> {
    w: u32,
    h: u32,
    covered: &'a [bool],
}

impl Frame<'_> {
    fn keeps(&self, p: DVec2) -> bool {
        let (wf, hf) = (self.w as f64, self.h as f64);
        if !(p.x >= 0.0 && p.y >= 0.0 && p.x <= wf && p.y <= hf) {
            return false;
        }
        let r = BORDER_EXCLUSION_PX;
        let (top, bottom) = (p.y <= r + 0.5, p.y >= hf - r - 0.5);
        let (left, right) = (p.x <= r + 0.5, p.x >= wf - r - 0.5);
        if !(top || bottom || left || right) {
            return true;
        }
        let (w, h) = (self.w as i64, self.h as i64);
        let near = |x: i64, y: i64| {
            (0..w).contains(&x)
                && (0..h).contains(&y)
                && self.covered[(y * w + x) as usize]
                && p.distance(DVec2::new(x as f64 + 0.5, y as f64 + 0.5)) <= r
        };
        let (x0, x1) = ((p.x - r).floor() as i64, (p.x + r).ceil() as i64);
        let (y0, y1) = ((p.y - r).floor() as i64, (p.y + r).ceil() as i64);
        let near_side = |fixed: i64, lo: i64, hi: i64, vertical: bool| {
            (lo..=hi).any(|t| {
                if vertical {
                    near(fixed, t)
                } else {
                    near(t, fixed)
                }
            })
        };
        !((top && near_side(0, x0, x1, false))
            || (bottom && near_side(h - 1, x0, x1, false))
            || (left && near_side(0, y0, y1, true))
            || (right && near_side(w - 1, y0, y1, true)))
    }
}

/// Geometry of segments and points; samples only where comparable (see [`Frame`]).
fn geometry(segs: Vec<[DVec2; 2]>, frame: &Frame) -> Geometry {
    geometry_with_ranges(segs, frame).0
}

/// Where one segment's samples lie in [`Geometry::samples`].
#[derive(Clone, Copy, Debug)]
struct SampleRange {
    /// Its kept samples are `samples[first..end]` (a repeat of the sample before them dropped:
    /// `first` is then that one's index), none when `first == end`.
    first: usize,
    end: usize,
    /// All its samples were kept.
    all_kept: bool,
}

/// [`geometry`], and per segment the range of its samples: every segment's samples (see
/// [`sample_segment`]) where [`Frame::keeps`] them, without consecutive repeats.
fn geometry_with_ranges(segs: Vec<[DVec2; 2]>, frame: &Frame) -> (Geometry, Vec<SampleRange>) {
    let (w, h) = (frame.w, frame.h);
    let mut samples: Vec<DVec2> = Vec::new();
    let mut ranges = Vec::with_capacity(segs.len());
    let mut buf = Vec::new();
    for &[a, b] in &segs {
        buf.clear();
        sample_segment(a, b, SAMPLE_STEP_PX, &mut buf);
        let mut r = SampleRange {
            first: samples.len(),
            end: samples.len(),
            all_kept: true,
        };
        let mut any = false;
        for &p in &buf {
            if !frame.keeps(p) {
                r.all_kept = false;
                continue;
            }
            if samples.last() != Some(&p) {
                samples.push(p);
            } else if !any {
                r.first -= 1;
            }
            any = true;
        }
        r.end = samples.len();
        ranges.push(r);
    }
    let (lo, hi) = bounds(w, h);
    (
        Geometry {
            index: SegmentIndex::new(segs, lo, hi, 2.0),
            samples,
        },
        ranges,
    )
}

fn outline_geometry(o: &Outline, frame: &Frame) -> Geometry {
    outline_geometry_with_ranges(o, frame).0
}

/// [`outline_geometry`], with the sample ranges of its segments: `o`'s pieces first, in order.
fn outline_geometry_with_ranges(o: &Outline, frame: &Frame) -> (Geometry, Vec<SampleRange>) {
    let mut segs: Vec<[DVec2; 2]> = o.pieces.iter().map(|p| [p.a, p.b]).collect();
    segs.extend(o.pixel_points.iter().map(|&p| [p, p]));
    segs.extend(o.chords.iter().copied());
    segs.extend(o.bridges.iter().copied());
    geometry_with_ranges(segs, frame)
}

/// Distances of `from`'s samples to `to`.
fn distances(from: &Geometry, to: &Geometry) -> Vec<f64> {
    let mut hint = 0;
    from.samples
        .iter()
        .map(|&p| to.index.nearest_distance(p, &mut hint))
        .collect()
}

fn direction(d: &[f64]) -> Direction {
    let s = shadelab_core::stats::summarize(d.iter().copied());
    Direction {
        max_px: s.max,
        mean_px: s.mean,
        samples: s.count,
    }
}

/// The two-way comparison of an input outline with the reference.
struct Comparison {
    to_ref: Vec<f64>,
    from_ref: Vec<f64>,
    max: f64,
    mean: f64,
}

fn compare(input: &Geometry, reference: &Geometry) -> Comparison {
    compare_given(input, reference, distances(input, reference))
}

/// [`compare`] with `to_ref`, the distances of `input`'s samples to `reference`.
fn compare_given(input: &Geometry, reference: &Geometry, to_ref: Vec<f64>) -> Comparison {
    let from_ref = distances(reference, input);
    let (a, b) = (direction(&to_ref), direction(&from_ref));
    Comparison {
        max: a.max_px.max(b.max_px),
        mean: 0.5 * (a.mean_px + b.mean_px),
        to_ref,
        from_ref,
    }
}

fn render_named(
    scene: &Scene,
    opts: &RenderOptions,
    what: &str,
) -> Result<shadelab_core::RenderOutput, Error> {
    render(scene, opts).map_err(|source| Error::Render {
        what: what.to_owned(),
        source,
    })
}

fn projection_name(scene: &Scene) -> String {
    match scene.camera.projection {
        Projection::Orthographic { height } => format!("orthographic (view height {height})"),
        Projection::Perspective { fovy } => format!("perspective (fovy {:.1}°)", fovy.to_degrees()),
    }
}

/// Measure the silhouette of `input` (see the crate docs).
pub fn analyze(input: &Input, config: &Config) -> Result<Report, Error> {
    analyze_frame(input, config, None)
}

/// [`analyze`] with `out`, a render of `input.scene` with `input.options` (its primitive ids are
/// what the outline is extracted from), in place of the render it would make: for a caller that
/// has rendered that frame already (the explorer, which shows it). The reference mesh and the
/// sweep, when asked for, are rendered as in [`analyze`].
pub fn analyze_rendered(
    input: &Input,
    config: &Config,
    out: &shadelab_core::RenderOutput,
) -> Result<Report, Error> {
    analyze_frame(input, config, Some(out))
}

fn analyze_frame(
    input: &Input,
    config: &Config,
    frame: Option<&shadelab_core::RenderOutput>,
) -> Result<Report, Error> {
    let (scene, opts) = (&input.scene, &input.options);
    if scene.meshes.len() != 1 {
        return Err(Error::MultipleMeshes(scene.meshes.len()));
    }
    let (w, h) = (scene.width, scene.height);
    let mut warnings = Vec::new();
    if let Some(inside) = scene.camera_inside(opts.max_instances) {
        return Err(Error::CameraInside {
            what: "mesh",
            inside,
        });
    }
    let instances = scene
        .graph
        .instances(opts.max_instances)
        .map_err(|e| Error::Render {
            what: input.name.clone(),
            source: e.into(),
        })?;
    // Depth range: a near or far plane through the mesh makes part of the outline a clip edge.
    let (near, far) = (scene.camera.near, scene.camera.far);
    let clipped = instances.iter().any(|i| {
        scene.meshes[i.mesh].positions.iter().any(|&p| {
            let z = scene
                .camera
                .eye_depth(i.world_from_object.transform_point3(p));
            !(near..=far).contains(&z)
        })
    });
    if clipped {
        warnings.push(format!(
            "part of the mesh lies outside the depth range [{near}, {far}]: the clip planes cut \
             it, and the outline there is the cut, not the silhouette"
        ));
    }

    let rendered;
    let out = match frame {
        Some(f) => f,
        None => {
            rendered = render_named(scene, opts, &input.name)?;
            &rendered
        }
    };
    let mut measured = extract::extract(scene, opts.max_instances, out);
    if measured.covered_count == 0 {
        return Err(Error::NothingVisible {
            width: w,
            height: h,
        });
    }
    if measured.border_pixels > 0 {
        warnings.push(format!(
            "{} covered pixels touch the image border: the outline leaves the image there; \
             outline samples within {BORDER_EXCLUSION_PX} px of them are left out",
            measured.border_pixels
        ));
    }
    let frame = Frame {
        w,
        h,
        covered: &measured.covered,
    };
    if measured.edges_behind_eye > 0 {
        warnings.push(format!(
            "{} contour edges have an end behind the eye and were skipped",
            measured.edges_behind_eye
        ));
    }
    let pixel_level = measured.pixel_points.len();
    if pixel_level > 0 {
        warnings.push(format!(
            "{pixel_level} outline cracks are crossed by no contour edge and are located only to \
             the pixel (±0.5 px)"
        ));
    }

    // The reference outline.
    let (ref_name, ref_geom, iou) = match (&input.reference, &input.surface) {
        (Some(r), _) => {
            let mut rs = scene.clone();
            rs.meshes[0] = r.mesh.clone();
            if let Some(inside) = rs.camera_inside(opts.max_instances) {
                return Err(Error::CameraInside {
                    what: "reference mesh",
                    inside,
                });
            }
            let ro = render_named(&rs, opts, &r.name)?;
            let ref_outline = extract::extract(&rs, opts.max_instances, &ro);
            if ref_outline.covered_count == 0 {
                return Err(Error::ReferenceNotVisible(format!("mesh {}", r.name)));
            }
            let both = measured
                .covered
                .iter()
                .zip(&ref_outline.covered)
                .filter(|(a, b)| **a && **b)
                .count();
            let either = measured
                .covered
                .iter()
                .zip(&ref_outline.covered)
                .filter(|(a, b)| **a || **b)
                .count();
            if both == 0 {
                return Err(Error::NoOverlap(r.name.clone()));
            }
            let iou = both as f64 / either as f64;
            if iou < POOR_OVERLAP_IOU {
                warnings.push(format!(
                    "the reference mesh overlaps the input poorly (coverage IoU {iou:.3} < \
                     {POOR_OVERLAP_IOU}): the deviations then measure misplacement, not faceting"
                ));
            }
            (
                format!("mesh {} ({} faces)", r.name, r.mesh.face_count()),
                outline_geometry(&ref_outline, &frame),
                Some(iou),
            )
        }
        (None, Some(s)) if reference::supported(s) => {
            if !scene.camera.is_orthographic()
                && reference::inside_surface(s, &instances, scene.camera.eye.as_dvec3())
            {
                return Err(Error::CameraInside {
                    what: "analytic surface",
                    inside: SURFACE_INSIDE,
                });
            }
            let ao = reference::analytic_outline(s, &instances, &scene.camera, w, h).map_err(
                |e| match e {
                    reference::OutlineError::EyeInside => Error::CameraInside {
                        what: "analytic surface",
                        inside: SURFACE_INSIDE,
                    },
                    reference::OutlineError::Unsupported(_) => {
                        Error::NoReference(input.name.clone())
                    }
                },
            )?;
            (
                format!("analytic {}", surface_name(s)),
                geometry(ao.segments, &frame),
                None,
            )
        }
        _ => return Err(Error::NoReference(input.name.clone())),
    };
    if ref_geom.samples.is_empty() {
        return Err(Error::ReferenceNotVisible(ref_name));
    }

    // Circumradius of the reference about its centre (the middle of its bounding box: exact for
    // a circle or an ellipse, and insensitive to uneven sampling).
    let (lo, hi) = ref_geom.samples.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let centroid = 0.5 * (lo + hi);
    let radius_px = ref_geom
        .samples
        .iter()
        .map(|p| p.distance(centroid))
        .fold(0.0, f64::max);

    let (input_geom, ranges) = outline_geometry_with_ranges(&measured, &frame);
    // The distances of the input outline's samples to the reference: the comparison's, and each
    // piece's measured deviation from them.
    let to_ref = distances(&input_geom, &ref_geom);
    let pieces = Pieces {
        ranges: &ranges[..measured.pieces.len()],
        to_ref: &to_ref,
    };
    // Against a reference mesh too: its outline is then a render's (of the finer mesh), but the
    // prediction still reads no render of the input.
    let (edges, edge_summary) =
        edge_records(&measured, &ref_geom, &frame, config.coverage, &pieces);
    let edge_summary = Some(edge_summary);
    let cmp = compare_given(&input_geom, &ref_geom, to_ref);
    let (to_ref, from_ref) = (direction(&cmp.to_ref), direction(&cmp.from_ref));

    let family = Family::parse(&input.name);
    let n = family.map(|(_, n)| n);
    let polar = |p: DVec2| {
        let d = p - centroid;
        d.y.atan2(d.x).to_degrees().rem_euclid(360.0)
    };
    let mut corners: Vec<CornerRecord> = measured
        .corners
        .iter()
        .map(|c| CornerRecord {
            x: c.at.x,
            y: c.at.y,
            polar_deg: polar(c.at),
            turning_deg: c.turning.to_degrees(),
        })
        .collect();
    corners.sort_by(|a, b| a.polar_deg.total_cmp(&b.polar_deg));
    let ts = shadelab_core::stats::summarize(corners.iter().map(|c| c.turning_deg));
    let turning = TurningSummary {
        count: ts.count,
        mean_deg: ts.mean,
        max_deg: ts.max,
        min_deg: ts.min,
        regular_polygon_deg: n.map(|n| 360.0 / n as f64),
    };

    // The sweep and the target.
    let measure_member = |f: &Family, n: u32| -> Result<SweepRow, String> {
        if n > MAX_RENDERED_N {
            return Err(format!(
                "N = {n} is more than {MAX_RENDERED_N}, the largest rendered"
            ));
        }
        let mesh = f.build(n)?;
        let mut s = scene.clone();
        s.meshes[0] = mesh;
        let o = render(&s, opts).map_err(|e| e.to_string())?;
        let m = extract::extract(&s, opts.max_instances, &o);
        // Compared where the input's outline is comparable (the reference's frame).
        let c = compare(&outline_geometry(&m, &frame), &ref_geom);
        Ok(SweepRow {
            n,
            mesh: f.name(n),
            max_deviation_px: c.max,
            mean_deviation_px: c.mean,
            closed_form_px: closed_form(radius_px, n),
        })
    };
    let mut sweep = Vec::new();
    let mut target = None;
    match family {
        Some((f, _)) => {
            for &k in &config.sweep_n {
                match measure_member(&f, k) {
                    Ok(r) => sweep.push(r),
                    Err(e) => warnings.push(format!("sweep member N = {k} skipped: {e}")),
                }
            }
            if let Some(eps) = config.target_eps_px {
                let nn = n_needed(radius_px, eps);
                let meets = |r: &SweepRow| r.max_deviation_px <= eps;
                match search_target(nn, MAX_RENDERED_N, |n| measure_member(&f, n), meets) {
                    Ok((found, rows)) => {
                        let at = |n: u32| rows.iter().find(|r| r.n == n).cloned();
                        // Without a hit, the largest N rendered (it still exceeds ε).
                        let n =
                            found.unwrap_or_else(|| rows.iter().map(|r| r.n).max().unwrap_or(nn));
                        let below = match at(n - 1) {
                            Some(r) => Some(r),
                            None => (n > 3).then(|| measure_member(&f, n - 1).ok()).flatten(),
                        };
                        let trivial = eps >= closed_form(radius_px, 3);
                        if trivial {
                            warnings.push(format!(
                                "target ε = {eps} px is at least a triangle's deviation r/2 = {:.3} \
                                 px in this view: every N meets it, so the target says nothing \
                                 about the tessellation here (zoom in, or ask for a smaller ε)",
                                closed_form(radius_px, 3)
                            ));
                        }
                        if found.is_none() {
                            warnings.push(format!(
                                "target ε = {eps} px: no N from {nn} to {n} met it within \
                                 {MAX_TARGET_RENDERS} renders"
                            ));
                        }
                        target = at(n).map(|at_n| TargetCheck {
                            eps_px: eps,
                            closed_form_n: nn,
                            n_needed: n,
                            meets_target: found.is_some(),
                            at_n,
                            at_n_minus_1: below,
                            trivial,
                        });
                    }
                    Err(e) => warnings.push(format!(
                        "target ε = {eps} px needs N = {nn}, which could not be rendered: {e}"
                    )),
                }
            }
        }
        None if !config.sweep_n.is_empty() || config.target_eps_px.is_some() => {
            warnings.push(format!(
                "no sweep over N: '{}' is not a generator of the uv-sphere, cylinder, cone or \
                 torus families",
                input.name
            ));
        }
        None => {}
    }

    let detail = Detail {
        measured: input_geom
            .samples
            .iter()
            .zip(&cmp.to_ref)
            .map(|(p, d)| [p.x, p.y, *d])
            .collect(),
        reference: ref_geom
            .samples
            .iter()
            .zip(&cmp.from_ref)
            .map(|(p, d)| [p.x, p.y, *d])
            .collect(),
        covered: std::mem::take(&mut measured.covered),
        centroid: [centroid.x, centroid.y],
    };
    Ok(Report {
        input: input.name.clone(),
        reference: ref_name,
        width: w,
        height: h,
        projection: projection_name(scene),
        max_deviation_px: cmp.max,
        mean_deviation_px: cmp.mean,
        input_to_reference: to_ref,
        reference_to_input: from_ref,
        radius_px,
        n,
        closed_form_px: n.map(|n| closed_form(radius_px, n)),
        coverage_iou: iou,
        outline: OutlineStats {
            covered_pixels: measured.covered_count,
            subpixel_cracks: measured.subpixel_cracks,
            pixel_level_cracks: pixel_level,
            contour_edges: measured.contour_edges,
            border_pixels: measured.border_pixels,
        },
        turning,
        corners,
        edge_summary,
        edges,
        sweep,
        target,
        warnings,
        detail,
    })
}

fn surface_name(s: &AnalyticSurface) -> String {
    match *s {
        AnalyticSurface::Sphere { radius, .. } => format!("sphere (radius {radius})"),
        AnalyticSurface::Cylinder {
            radius,
            height,
            capped,
            ..
        } => format!(
            "cylinder (radius {radius}, height {height}{})",
            if capped { ", capped" } else { "" }
        ),
        AnalyticSurface::Cone {
            radius,
            height,
            capped,
            ..
        } => format!(
            "cone (radius {radius}, height {height}{})",
            if capped { ", capped" } else { "" }
        ),
        AnalyticSurface::Torus { major, minor } => format!("torus ({major}, {minor})"),
        AnalyticSurface::Plane { .. } => "plane".into(),
    }
}

#[cfg(test)]
mod search_tests {
    use super::*;

    fn row(n: u32, dev: f64) -> SweepRow {
        SweepRow {
            n,
            mesh: format!("m{n}"),
            max_deviation_px: dev,
            mean_deviation_px: dev,
            closed_form_px: dev,
        }
    }

    /// A deviation that is not monotone in N (odd N worse): the search returns an N that
    /// meets, with N − 1 rendered and failing, and never renders more than its budget.
    #[test]
    fn search_finds_a_meeting_n_above_a_failing_start() {
        let dev = |n: u32| if n % 2 == 1 { 2.0 } else { 60.0 / n as f64 };
        let mut renders = 0;
        let (found, rows) = search_target::<()>(
            45,
            MAX_RENDERED_N,
            |n| {
                renders += 1;
                Ok(row(n, dev(n)))
            },
            |r| r.max_deviation_px <= 1.0,
        )
        .unwrap();
        let n = found.expect("an N meets");
        assert!(dev(n) <= 1.0, "{n}");
        assert!(
            rows.iter()
                .any(|r| r.n == n - 1 && r.max_deviation_px > 1.0)
        );
        assert!(renders <= MAX_TARGET_RENDERS);
        // Nothing meets: the budget or the largest N ends the search.
        let (none, rows) = search_target::<()>(
            10,
            MAX_RENDERED_N,
            |n| Ok(row(n, 5.0)),
            |r| r.max_deviation_px <= 1.0,
        )
        .unwrap();
        assert!(
            none.is_none() && rows.len() <= MAX_TARGET_RENDERS,
            "{}",
            rows.len()
        );
        assert!(rows.len() == MAX_TARGET_RENDERS || rows.iter().any(|r| r.n == MAX_RENDERED_N));
    }
}
