//! Unrepresentative vertex normals (docs/model.md §4, the lecture's "missed geometry"): how far the
//! vertex normals sit from the facets around them, how much the four classic weightings
//! (uniform, area, angle, Max; [`shadelab_mesh::normals::Weighting`]) disagree, each weighting's
//! error against the analytic normal where the surface is known, and a detector of *hidden
//! geometry*: stars whose facets vary strongly while the vertex normals that Gouraud shading
//! interpolates over them do not, so Gouraud shades flat where the surface is not.
//!
//! # Definitions
//! The mesh is first welded by position ([`normals::weld`], tolerance [`Config::weld_rel_tol`]):
//! split copies of a vertex (crease splits, per-face vertices of an OBJ export) are one vertex,
//! so they do not hide each other's faces. For a welded vertex `v`:
//! - its *star* `S(v)` is the set of faces incident to `v`, leaving out faces with zero area
//!   ([`normals::is_zero_area`]) or fewer than three distinct welded corners (they have no
//!   direction and cover no pixel);
//! - the *vertex normals* are, by default, the mesh's own (as given or loaded), taken per corner:
//!   a face's corner at `v` carries the normal of the input vertex it uses, so split copies keep
//!   their own normals, as the renderer sees them ([`VertexNormals`] can recompute them instead);
//! - **spread** = max over faces `f ∈ S(v)` of ∠(normal at `v`'s corner of `f`, `n_f`);
//! - **facet variation** `F(v)` = max pairwise ∠ between the unit (Newell) normals of `S(v)`;
//! - **normal variation** `G(v)` = max pairwise ∠ between the vertex normals at all corners of
//!   all faces of `S(v)`: the range of normals Gouraud interpolates over the star;
//! - **disagreement** = max pairwise ∠ between the four weightings' normals at `v` (computed on
//!   the welded mesh);
//! - **error** of a weighting = ∠(its normal at `v`, analytic normal at `v`) where the surface is
//!   known and has a normal at `v` (not on a rim or apex).
//!
//! # Hidden geometry
//! `v` is flagged when `F(v) ≥` [`Config::min_facet_variation_rad`] and
//! `G(v) ≤` [`Config::max_ratio`] `· F(v)`; its **score** is `F(v) − G(v)` (radians of facet
//! variation that the interpolated normals do not show). Both sides are the same measure (widest
//! pair over the star) so their ratio does not depend on the tessellation: on a smooth surface
//! the facets of a star span about one tessellation step and the vertex normals of the star span
//! about two (the neighbours on either side), so `G/F ≈ 2`; on the corrugated strip `G = 0`.
//! The defaults [`HIDDEN_MIN_FACET_VARIATION_RAD`] and [`HIDDEN_MAX_RATIO`] give their reasons.
//!
//! Invariant: every measure is per welded vertex in the mesh's object space, in radians; an
//! index reported is the input index of the welded vertex's first occurrence.

pub mod angles;

use angles::{angle, max_pairwise_angle};
use glam::{DVec3, Vec3};
use serde::Serialize;
use shadelab_core::{Mesh, MeshError, stats};
use shadelab_mesh::generate::AnalyticSurface;
use shadelab_mesh::normals::{self, DEFAULT_WELD_REL_TOL, Weighting};
use thiserror::Error;

/// Default least facet variation (20°) for a star to count as geometry Gouraud could hide. Every
/// smooth generator star that reaches it is still far from flagged (their `G/F` stays above 1, see
/// [`HIDDEN_MAX_RATIO`]); what it excludes are nearly flat stars, where both variations are a few
/// degrees of noise (a scanned mesh's facets) and their ratio says nothing. The corrugated strip's
/// 90° is 4.5 times above it, so a strip down to a 10° zig-zag each way (20° between facets) is
/// still caught.
pub const HIDDEN_MIN_FACET_VARIATION_RAD: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Default largest normal variation, as a fraction of the facet variation, at a flagged vertex.
/// A smooth tessellation's stars have `G/F` near 2 (module docs; the least ratio over the
/// uv-sphere, icosphere and torus generators from 16 to 64 segments is measured in this crate's
/// tests and stays above 1), the corrugated strip's interior has exactly 0: a quarter sits far
/// from both, and flags only stars whose normals show less than a quarter of their geometry.
pub const HIDDEN_MAX_RATIO: f64 = 0.25;

/// Which vertex normals the spread and the hidden-geometry detector look at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexNormals {
    /// The mesh's own normals, per corner (area-weighted averages if the mesh has none).
    Given,
    /// Recomputed on the welded mesh with this weighting (one normal per welded vertex).
    Recomputed(Weighting),
}

impl VertexNormals {
    /// `given` or the weighting's name.
    pub fn name(self) -> &'static str {
        match self {
            VertexNormals::Given => "given",
            VertexNormals::Recomputed(w) => w.name(),
        }
    }
}

/// What is measured: one mesh, and its exact surface where known.
#[derive(Clone, Debug)]
pub struct Input {
    /// Display name (generator or file name).
    pub name: String,
    /// The mesh (object space), with or without normals.
    pub mesh: Mesh,
    /// The exact surface (generators), for the weightings' errors.
    pub surface: Option<AnalyticSurface>,
}

/// How to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The vertex normals under test.
    pub vertex_normals: VertexNormals,
    /// Least facet variation (radians, in (0, π]) of a flagged vertex.
    pub min_facet_variation_rad: f64,
    /// Largest ratio normal variation / facet variation (in [0, 1]) of a flagged vertex.
    pub max_ratio: f64,
    /// Weld tolerance, relative to the bounding-box diagonal (in [0, 1)).
    pub weld_rel_tol: f32,
    /// Whether the report lists every vertex ([`Report::vertices_detail`]).
    pub per_vertex: bool,
}

impl Config {
    /// The given normals, the default thresholds, the mesh crate's weld tolerance, no per-vertex
    /// list.
    pub const DEFAULT: Self = Self {
        vertex_normals: VertexNormals::Given,
        min_facet_variation_rad: HIDDEN_MIN_FACET_VARIATION_RAD,
        max_ratio: HIDDEN_MAX_RATIO,
        weld_rel_tol: DEFAULT_WELD_REL_TOL,
        per_vertex: false,
    };

    /// Check every field's range.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field, message: String| Err(Error::Config { field, message });
        let t = self.min_facet_variation_rad;
        if !(t.is_finite() && t > 0.0 && t <= std::f64::consts::PI) {
            return bad(
                "min_facet_variation_rad",
                format!("expected an angle in (0, π] radians, got {t}"),
            );
        }
        let r = self.max_ratio;
        if !(r.is_finite() && (0.0..=1.0).contains(&r)) {
            return bad("max_ratio", format!("expected a ratio in [0, 1], got {r}"));
        }
        let w = self.weld_rel_tol;
        if !(w.is_finite() && (0.0..1.0).contains(&w)) {
            return bad(
                "weld_rel_tol",
                format!("expected a relative tolerance in [0, 1), got {w}"),
            );
        }
        Ok(())
    }
}

impl Default for Config {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why nothing could be measured.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum Error {
    /// A configuration field is out of range.
    #[error("{field}: {message}")]
    Config {
        /// the [`Config`] field
        field: &'static str,
        /// what was expected and what was given
        message: String,
    },
    /// The mesh breaks an invariant of [`Mesh`].
    #[error("mesh {name}: {source}")]
    Mesh {
        /// the input's name
        name: String,
        /// the broken invariant
        source: MeshError,
    },
}

/// Summary of one measure over vertices (radians).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize)]
pub struct Stat {
    /// Vertices measured.
    pub count: usize,
    /// Mean.
    pub mean: f64,
    /// 95th percentile (linear interpolation between order statistics).
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Stat {
    /// Summary of `xs` (zeros for an empty sample).
    pub fn of(xs: &[f64]) -> Self {
        let s = stats::summarize(xs.iter().copied());
        Self {
            count: s.count,
            mean: s.mean,
            p95: stats::quantile(xs, 0.95).unwrap_or(0.0),
            max: s.max,
        }
    }
}

/// One value per weighting, in the order of [`Weighting::ALL`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PerScheme<T> {
    /// Uniform weights (Gouraud 1971).
    pub uniform: T,
    /// Area weights.
    pub area: T,
    /// Angle weights (Thürmer & Wüthrich 1998).
    pub angle: T,
    /// Max's weights (Max 1999).
    pub max: T,
}

impl<T: Copy> PerScheme<T> {
    /// From an array in the order of [`Weighting::ALL`].
    pub fn from_array(a: [T; 4]) -> Self {
        Self {
            uniform: a[0],
            area: a[1],
            angle: a[2],
            max: a[3],
        }
    }

    /// The value of weighting `w`.
    pub fn get(&self, w: Weighting) -> T {
        match w {
            Weighting::Uniform => self.uniform,
            Weighting::Area => self.area,
            Weighting::Angle => self.angle,
            Weighting::Max => self.max,
        }
    }
}

/// A weighting's row of the error table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SchemeReport {
    /// `uniform`, `area`, `angle` or `max`.
    pub weighting: &'static str,
    /// Angle to the analytic normal, over the vertices where it is defined (`None` without a
    /// known surface).
    pub error: Option<Stat>,
    /// Angle to the mesh's given normals (max over a vertex's copies; `None` if it has none).
    pub vs_given: Option<Stat>,
    /// Vertices that got the mesh crate's fallback normal under this weighting.
    pub fallback_vertices: usize,
}

/// A vertex flagged as hiding geometry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Flagged {
    /// Input index (first occurrence of the welded vertex).
    pub index: u32,
    /// Position.
    pub position: [f32; 3],
    /// `F − G` (radians): facet variation the vertex normals do not show.
    pub score: f64,
    /// Facet variation `F` (radians).
    pub facet_variation_rad: f64,
    /// Normal variation `G` (radians).
    pub normal_variation_rad: f64,
}

/// Everything measured at one welded vertex (see the module docs for the definitions).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VertexRecord {
    /// Input index (first occurrence).
    pub index: u32,
    /// Position.
    pub position: [f32; 3],
    /// Faces in the star.
    pub faces: usize,
    /// Spread (radians).
    pub spread_rad: f64,
    /// Facet variation `F` (radians).
    pub facet_variation_rad: f64,
    /// Normal variation `G` (radians).
    pub normal_variation_rad: f64,
    /// Disagreement of the four weightings (radians).
    pub disagreement_rad: f64,
    /// Whether the vertex is flagged.
    pub flagged: bool,
    /// The vertex normal under test (at the first occurrence's corner).
    pub normal: [f32; 3],
    /// Each weighting's normal.
    pub schemes: PerScheme<[f32; 3]>,
    /// The analytic normal, if known and defined here.
    pub analytic: Option<[f32; 3]>,
    /// Each weighting's error (radians), if the analytic normal is known.
    pub errors_rad: Option<PerScheme<f64>>,
}

/// The thresholds the detector used.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Criteria {
    /// Least facet variation (radians).
    pub min_facet_variation_rad: f64,
    /// Largest normal / facet variation ratio.
    pub max_ratio: f64,
}

/// What [`analyze`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The input's name.
    pub name: String,
    /// Vertices flagged as hiding geometry.
    pub flagged_vertices: usize,
    /// The flagged vertices, by index.
    pub flagged: Vec<Flagged>,
    /// Flagged / measured vertices.
    pub flagged_fraction: f64,
    /// Largest score of a flagged vertex (0 if none).
    pub max_score: f64,
    /// The thresholds.
    pub criteria: Criteria,
    /// `given` or the weighting the vertex normals were recomputed with.
    pub vertex_normals: &'static str,
    /// The analytic surface (`Debug` form), if known.
    pub surface: Option<String>,
    /// Input vertices.
    pub vertices: usize,
    /// Input faces.
    pub faces: usize,
    /// Vertices after welding.
    pub welded_vertices: usize,
    /// Welded vertices with a non-empty star (the ones measured).
    pub measured_vertices: usize,
    /// Faces left out of every star (zero area or collapsed by welding).
    pub degenerate_faces: usize,
    /// Spread over measured vertices.
    pub spread: Stat,
    /// Facet variation `F`.
    pub facet_variation: Stat,
    /// Normal variation `G`.
    pub normal_variation: Stat,
    /// Disagreement of the four weightings.
    pub disagreement: Stat,
    /// One row per weighting, in the order of [`Weighting::ALL`].
    pub schemes: Vec<SchemeReport>,
    /// The given normals' error against the analytic normal (max over a vertex's copies).
    pub given_error: Option<Stat>,
    /// Measured vertices where the analytic normal is undefined (rims, apex), left out of errors.
    pub analytic_undefined_vertices: usize,
    /// Per vertex spread, for histograms (radians; measured vertices in welded order). Not in
    /// the JSON (the per-vertex list has it).
    #[serde(skip)]
    pub spread_samples: Vec<f64>,
    /// Per vertex disagreement, for histograms (radians; same order). Not in the JSON.
    #[serde(skip)]
    pub disagreement_samples: Vec<f64>,
    /// Every measured vertex, if [`Config::per_vertex`].
    pub vertices_detail: Vec<VertexRecord>,
    /// What was approximated or left out.
    pub warnings: Vec<String>,
}

fn to_array(n: DVec3) -> [f32; 3] {
    n.as_vec3().to_array()
}

/// Measure `input` under `cfg` (see the module docs).
pub fn analyze(input: &Input, cfg: &Config) -> Result<Report, Error> {
    cfg.validate()?;
    let mesh = &input.mesh;
    mesh.validate().map_err(|source| Error::Mesh {
        name: input.name.clone(),
        source,
    })?;
    let mut warnings = Vec::new();
    let welded = normals::weld(mesh, cfg.weld_rel_tol);
    let nw = welded.mesh.positions.len();
    let remap = &welded.remap;
    let mut first = vec![u32::MAX; nw];
    for (old, &new) in remap.iter().enumerate().rev() {
        first[new as usize] = old as u32;
    }

    // The four weightings on the welded mesh (one normal per welded vertex).
    let mut fallback = [0usize; 4];
    let schemes: Vec<Vec<DVec3>> = Weighting::ALL
        .iter()
        .enumerate()
        .map(|(s, &w)| {
            let r = normals::vertex_normals(&welded.mesh, w);
            fallback[s] = r.fallback_vertices;
            r.normals.iter().map(|n| n.as_dvec3()).collect()
        })
        .collect();
    let area = &schemes[1];

    // Given normals per input vertex (unit), if the mesh has any.
    let given: Option<Vec<DVec3>> = if mesh.normals.is_empty() {
        None
    } else {
        let mut zero = 0;
        let g = mesh
            .normals
            .iter()
            .enumerate()
            .map(|(v, n)| {
                n.as_dvec3().try_normalize().unwrap_or_else(|| {
                    zero += 1;
                    area[remap[v] as usize]
                })
            })
            .collect();
        if zero > 0 {
            warnings.push(format!(
                "{zero} given normal(s) have zero length: the area-weighted normal stands in for them"
            ));
        }
        Some(g)
    };
    // The normals under test, indexed by `normal_id` of a corner's input vertex.
    let (used, by_input): (Vec<DVec3>, bool) = match (cfg.vertex_normals, &given) {
        (VertexNormals::Given, Some(g)) => (g.clone(), true),
        (VertexNormals::Given, None) => {
            warnings.push(
                "the mesh has no normals: area-weighted averages (welded) stand in for them".into(),
            );
            (area.clone(), false)
        }
        (VertexNormals::Recomputed(w), _) => {
            let s = Weighting::ALL.iter().position(|&x| x == w).unwrap_or(0);
            (schemes[s].clone(), false)
        }
    };
    let normal_id = |v: u32| if by_input { v } else { remap[v as usize] };

    // Faces with a direction: unit Newell normal in f64, and whether welding left three corners.
    let p: Vec<DVec3> = mesh.positions.iter().map(|q| q.as_dvec3()).collect();
    let nf = mesh.face_count();
    let mut face_normal: Vec<Option<DVec3>> = Vec::with_capacity(nf);
    let mut buf: Vec<u32> = Vec::new();
    let mut degenerate_faces = 0;
    for (f, face) in mesh.faces().enumerate() {
        buf.clear();
        buf.extend(face.iter().map(|&i| remap[i as usize]));
        buf.sort_unstable();
        buf.dedup();
        let n = if buf.len() >= 3 && !normals::is_zero_area(mesh, f) {
            let o = p[face[0] as usize];
            let mut n = DVec3::ZERO;
            for k in 1..face.len() - 1 {
                n += (p[face[k] as usize] - o).cross(p[face[k + 1] as usize] - o);
            }
            n.try_normalize()
        } else {
            None
        };
        degenerate_faces += n.is_none() as usize;
        face_normal.push(n);
    }

    // Corners of valid faces grouped by welded vertex (CSR, corners in increasing order).
    let mut face_of_corner = vec![0u32; mesh.indices.len()];
    for f in 0..nf {
        face_of_corner[mesh.offsets[f] as usize..mesh.offsets[f + 1] as usize].fill(f as u32);
    }
    let valid = |c: usize| face_normal[face_of_corner[c] as usize].is_some();
    let mut start = vec![0usize; nw + 1];
    for (c, &i) in mesh.indices.iter().enumerate() {
        if valid(c) {
            start[remap[i as usize] as usize + 1] += 1;
        }
    }
    for w in 0..nw {
        start[w + 1] += start[w];
    }
    let mut fill = start.clone();
    let mut corners = vec![0u32; start[nw]];
    for (c, &i) in mesh.indices.iter().enumerate() {
        if valid(c) {
            let w = remap[i as usize] as usize;
            corners[fill[w]] = c as u32;
            fill[w] += 1;
        }
    }

    let mut spread_samples = Vec::new();
    let mut facet_samples = Vec::new();
    let mut normal_samples = Vec::new();
    let mut disagreement_samples = Vec::new();
    let mut errors: [Vec<f64>; 4] = Default::default();
    let mut vs_given: [Vec<f64>; 4] = Default::default();
    let mut given_errors = Vec::new();
    let mut analytic_undefined = 0;
    let mut flagged = Vec::new();
    let mut detail = Vec::new();
    let mut inexact = 0usize;
    let (mut star, mut facets, mut ids, mut set): (Vec<u32>, Vec<DVec3>, Vec<u32>, Vec<DVec3>) =
        Default::default();
    for w in 0..nw {
        let mine = &corners[start[w]..start[w + 1]];
        if mine.is_empty() {
            continue;
        }
        star.clear();
        star.extend(mine.iter().map(|&c| face_of_corner[c as usize]));
        star.dedup();
        facets.clear();
        facets.extend(star.iter().filter_map(|&f| face_normal[f as usize]));
        ids.clear();
        for &f in &star {
            ids.extend(mesh.face(f as usize).iter().map(|&v| normal_id(v)));
        }
        ids.sort_unstable();
        ids.dedup();
        set.clear();
        set.extend(ids.iter().map(|&i| used[i as usize]));
        let (facet_var, e1) = max_pairwise_angle(&facets);
        let (normal_var, e2) = max_pairwise_angle(&set);
        inexact += (!e1 || !e2) as usize;
        let spread = mine
            .iter()
            .map(|&c| {
                let n = used[normal_id(mesh.indices[c as usize]) as usize];
                angle(
                    n,
                    face_normal[face_of_corner[c as usize] as usize].unwrap_or(n),
                )
            })
            .fold(0.0, f64::max);
        let at = |s: usize| schemes[s][w];
        let mut disagreement = 0.0f64;
        for a in 0..4 {
            for b in a + 1..4 {
                disagreement = disagreement.max(angle(at(a), at(b)));
            }
        }
        let position = welded.mesh.positions[w];
        let analytic = input
            .surface
            .as_ref()
            .and_then(|s| s.normal_at(position))
            .map(Vec3::as_dvec3);
        if input.surface.is_some() && analytic.is_none() {
            analytic_undefined += 1;
        }
        let err = analytic.map(|r| [0, 1, 2, 3].map(|s| angle(at(s), r)));
        if let Some(e) = err {
            for s in 0..4 {
                errors[s].push(e[s]);
            }
        }
        // The given normals of this vertex's copies.
        if let Some(g) = &given {
            let copies = mine.iter().map(|&c| g[mesh.indices[c as usize] as usize]);
            for s in 0..4 {
                vs_given[s].push(copies.clone().map(|n| angle(n, at(s))).fold(0.0, f64::max));
            }
            if let Some(r) = analytic {
                given_errors.push(copies.map(|n| angle(n, r)).fold(0.0, f64::max));
            }
        }
        let is_flagged =
            facet_var >= cfg.min_facet_variation_rad && normal_var <= cfg.max_ratio * facet_var;
        let index = first[w];
        if is_flagged {
            flagged.push(Flagged {
                index,
                position: position.to_array(),
                score: facet_var - normal_var,
                facet_variation_rad: facet_var,
                normal_variation_rad: normal_var,
            });
        }
        if cfg.per_vertex {
            detail.push(VertexRecord {
                index,
                position: position.to_array(),
                faces: star.len(),
                spread_rad: spread,
                facet_variation_rad: facet_var,
                normal_variation_rad: normal_var,
                disagreement_rad: disagreement,
                flagged: is_flagged,
                normal: to_array(used[normal_id(index) as usize]),
                schemes: PerScheme::from_array([0, 1, 2, 3].map(|s| to_array(at(s)))),
                analytic: analytic.map(to_array),
                errors_rad: err.map(PerScheme::from_array),
            });
        }
        spread_samples.push(spread);
        facet_samples.push(facet_var);
        normal_samples.push(normal_var);
        disagreement_samples.push(disagreement);
    }
    flagged.sort_by_key(|f| f.index);
    if inexact > 0 {
        warnings.push(format!(
            "{inexact} vertex star(s) hold more than {} directions: their variations are lower \
             bounds (double sweep), at least half the true value",
            angles::PAIRWISE_EXACT_MAX
        ));
    }
    if degenerate_faces > 0 {
        warnings.push(format!(
            "{degenerate_faces} face(s) have zero area or collapse when welded: left out of every star"
        ));
    }
    let measured = spread_samples.len();
    if measured == 0 {
        warnings.push("no face has a direction: nothing was measured".into());
    }
    let given_stat = |v: &Vec<f64>| given.as_ref().map(|_| Stat::of(v));
    let schemes_report = Weighting::ALL
        .iter()
        .enumerate()
        .map(|(s, w)| SchemeReport {
            weighting: w.name(),
            error: input.surface.as_ref().map(|_| Stat::of(&errors[s])),
            vs_given: given_stat(&vs_given[s]),
            fallback_vertices: fallback[s],
        })
        .collect();
    let max_score = flagged.iter().map(|f| f.score).fold(0.0, f64::max);
    Ok(Report {
        name: input.name.clone(),
        flagged_vertices: flagged.len(),
        flagged_fraction: if measured > 0 {
            flagged.len() as f64 / measured as f64
        } else {
            0.0
        },
        max_score,
        flagged,
        criteria: Criteria {
            min_facet_variation_rad: cfg.min_facet_variation_rad,
            max_ratio: cfg.max_ratio,
        },
        vertex_normals: cfg.vertex_normals.name(),
        surface: input.surface.as_ref().map(|s| format!("{s:?}")),
        vertices: mesh.positions.len(),
        faces: nf,
        welded_vertices: nw,
        measured_vertices: measured,
        degenerate_faces,
        spread: Stat::of(&spread_samples),
        facet_variation: Stat::of(&facet_samples),
        normal_variation: Stat::of(&normal_samples),
        disagreement: Stat::of(&disagreement_samples),
        schemes: schemes_report,
        given_error: input
            .surface
            .as_ref()
            .and_then(|_| given.as_ref().map(|_| Stat::of(&given_errors))),
        analytic_undefined_vertices: analytic_undefined,
        spread_samples,
        disagreement_samples,
        vertices_detail: detail,
        warnings,
    })
}
