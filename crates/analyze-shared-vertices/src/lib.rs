//! Shared vertices (T-junctions): a vertex C of some faces that lies on the edge AB of another
//! face without being its vertex. Interpolation along AB on the large face ignores C, so the
//! shading jumps there (docs/model.md §4):
//!
//! ```text
//! jump(C) = I(C) − [(1 − t) I(A) + t I(B)],   t = |AC| / |AB|
//! ```
//!
//! with `I` the Gouraud vertex colour (the lighting model at the vertex with its normal and the
//! camera's view vector, clamped as the renderer clamps; [`shadelab_core::vertex::gouraud_color`]).
//! Under Phong shading the normals are interpolated instead: the jump is the angle between C's
//! normal and the renormalised interpolated normal, and the difference of the model evaluated
//! with each.
//! The rasterizer also sees C off the line AB once positions are rounded and snapped, which
//! leaves uncovered pixel centres (cracks) or centres drawn twice along the T-edges.
//!
//! [`analyze`] finds every T-vertex ([`shadelab_mesh::repair::find_t_vertices`]), evaluates
//! the jump at it and along its edge for every instance, and counts cracks by rendering the
//! scene twice: as given, and with the T-edges split ([`shadelab_mesh::repair`]). The repaired
//! mesh has the same vertices and silhouette, and two faces that share an edge cover each pixel
//! centre on it exactly once, so wherever its coverage count differs from the original's near a
//! T-edge, the original has a crack (fewer fragments) or a double hit (more).
//!
//! Invariant: every jump is computed from the renderer's own vertex stage
//! ([`shadelab_core::vertex::VertexStage`]: world positions, normals, vertex colours, the model
//! seen by the camera), so a scene the renderer draws is the scene measured.

use glam::{DVec2, Vec3};
use serde::Serialize;
use shadelab_core::buffers::luminance;
use shadelab_core::illum::unit_normal;
use shadelab_core::vertex::{self, VertexStage, vertex_normals};
use shadelab_core::{Instance, RenderError, RenderOptions, RenderOutput, Scene, Shading, render};
use shadelab_mesh::repair::{TVertex, find_t_vertices, split_t_junctions};
use shadelab_mesh::topology::TopologyOptions;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// What is measured: a scene (camera, lights, meshes, shading model), rendered as its options say.
#[derive(Clone, Debug)]
pub struct Input {
    /// The scene.
    pub scene: Scene,
    /// How the scene is rendered (shading, interpolation, threads, limits).
    pub options: RenderOptions,
}

/// Analysis parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Config {
    /// Vertices closer than this × the bounding-box diagonal are one point.
    pub weld_rel_tol: f32,
    /// A vertex is on an edge when within this × the edge's length of its line (and farther
    /// than that from both ends).
    pub t_junction_rel_tol: f32,
    /// Uniform samples along each T-edge for its jump profile (the T-vertices are added).
    pub profile_samples: usize,
    /// T-edges listed with a profile (the first ones, in instance, face, edge order); the
    /// counts and maxima still cover every T-edge.
    pub max_profiles: usize,
    /// T-vertex records listed (the first ones); the counts and maxima cover all.
    pub max_records: usize,
    /// A pixel whose coverage count changes under repair is attributed to the nearest T-vertex
    /// triangle (A, C, B on screen) within this many pixels; farther ones are reported apart.
    pub attribution_radius_px: f64,
    /// Render the scene (and its repair) to count cracks and double hits.
    pub render: bool,
}

impl Config {
    /// Default tolerances ([`TopologyOptions::default`]), 64 profile samples on up to 1000
    /// T-edges, 10,000 T-vertex records, 2 px attribution radius, rendering on.
    pub const DEFAULT: Self = Self {
        weld_rel_tol: shadelab_mesh::normals::DEFAULT_WELD_REL_TOL,
        t_junction_rel_tol: shadelab_mesh::topology::DEFAULT_T_JUNCTION_REL_TOL,
        profile_samples: 64,
        max_profiles: 1000,
        max_records: 10_000,
        attribution_radius_px: 2.0,
        render: true,
    };

    /// The tolerances as the mesh crate takes them.
    pub fn topology(&self) -> TopologyOptions {
        TopologyOptions {
            weld_rel_tol: self.weld_rel_tol,
            t_junction_rel_tol: self.t_junction_rel_tol,
            ..TopologyOptions::default()
        }
    }
}

impl Default for Config {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Which interpolation the reported `jump` describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JumpModel {
    /// Vertex colours interpolated (Gouraud; also reported for flat-shaded scenes).
    Gouraud,
    /// Normals interpolated and the model evaluated per pixel (Phong shading).
    Phong,
}

/// One T-vertex of one drawn instance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TVertexRecord {
    /// Instance index (in the scene graph's drawing order).
    pub instance: usize,
    /// Mesh index in the scene.
    pub mesh: usize,
    /// The T-vertex C (mesh vertex index, as the faces beside the edge use it).
    pub vertex: u32,
    /// The face whose edge C lies on.
    pub face: u32,
    /// The edge's ends A, B (mesh vertex indices as that face uses them, in its winding order).
    pub edge: [u32; 2],
    /// `|AC| / |AB|` along the edge, from A.
    pub t: f64,
    /// C in object space.
    pub position: [f32; 3],
    /// C in world space.
    pub world_position: [f32; 3],
    /// Distance of C from the line AB, object space.
    pub offset: f64,
    /// C on screen in pixels (x right, y down), if in front of the camera.
    pub screen: Option<[f64; 2]>,
    /// The jump under [`Report::jump_model`], as Rec. 709 luminance.
    pub jump: f64,
    /// The same jump per RGB channel.
    pub jump_rgb: [f64; 3],
    /// Gouraud jump `I(C) − [(1 − t) I(A) + t I(B)]` (luminance).
    pub gouraud_jump: f64,
    /// Gouraud jump per channel.
    pub gouraud_jump_rgb: [f64; 3],
    /// Gouraud vertex colours I(A), I(B), I(C) (after the renderer's clamp, if any).
    pub vertex_colors: [[f64; 3]; 3],
    /// Angle (degrees) between C's normal and the renormalised normal interpolated along AB.
    pub normal_jump_deg: f64,
    /// Phong jump: the model with C's normal at C minus the model with the interpolated normal
    /// at the interpolated point (luminance).
    pub phong_jump: f64,
    /// Phong jump per channel.
    pub phong_jump_rgb: [f64; 3],
    /// Crack pixels attributed to this T-vertex.
    pub crack_pixels: usize,
    /// Double-hit pixels attributed to this T-vertex.
    pub double_hit_pixels: usize,
}

/// One T-edge (a face edge with T-vertices) of one instance and its jump profile.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EdgeProfile {
    /// Instance index.
    pub instance: usize,
    /// Mesh index.
    pub mesh: usize,
    /// The face.
    pub face: u32,
    /// The edge's ends A, B.
    pub edge: [u32; 2],
    /// Indices into [`Report::vertices`] of its T-vertices, in order along the edge.
    pub vertices: Vec<usize>,
    /// Length of the edge on screen, pixels (if both ends are in front of the camera).
    pub screen_length_px: Option<f64>,
    /// `(s, jump)` along the edge, s ∈ [0, 1] from A: the side with the T-vertices (piecewise
    /// through them) minus the large face's side, under [`Report::jump_model`] (luminance).
    pub profile: Vec<[f64; 2]>,
    /// Largest |jump| along the profile (over the T-vertices when there is no profile).
    pub max_abs_jump: f64,
    /// `(s, jump)` measured in the render: on each side, a plane fitted to the luminance of the
    /// pixels of that side's faces within [`MEASURE_BAND_PX`] of the edge around the sample,
    /// extrapolated to the edge; T side minus large face. Samples whose sides have too few
    /// pixels are left out (empty when not rendered).
    pub measured: Vec<[f64; 2]>,
}

/// Pixels from 0.5 to this distance (px) from a T-edge, and within this distance along it from
/// a sample, feed the measured profile's plane fit on each side.
pub const MEASURE_BAND_PX: f64 = 3.0;

/// What the repair changed (all meshes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Default)]
pub struct RepairSummary {
    /// T-vertices inserted into face edges.
    pub inserted: usize,
    /// Face edges split.
    pub split_edges: usize,
    /// Faces replaced by triangles.
    pub retriangulated_faces: usize,
    /// Sliver triangles the retriangulation could not avoid.
    pub forced_slivers: usize,
    /// T-junctions left after repair (0 unless the pass limit was reached).
    pub remaining: usize,
}

/// Per-pixel change of the coverage count under repair (kept for plots, not serialised).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct CoverageDiff {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Original minus repaired coverage per pixel (negative: crack; positive: double hit).
    pub diff: Vec<i16>,
    /// Whether the repaired render covers the pixel (the mesh's expected coverage).
    pub covered: Vec<bool>,
}

/// The analysis result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// T-vertices found, counted once per (T-vertex, face edge) pair and mesh (not per instance).
    pub t_vertices: usize,
    /// Face edges with at least one T-vertex (per mesh).
    pub t_edges: usize,
    /// Pixel centres the original render leaves uncovered (fewer fragments than the repaired
    /// render) within the attribution radius of a T-edge.
    pub crack_pixels: usize,
    /// Pixel centres the original render covers more often than the repaired one, near T-edges.
    pub double_hit_pixels: usize,
    /// Pixels whose coverage changed under repair but lie farther than the attribution radius
    /// from every T-edge (expected 0; a retriangulated non-convex face can cause them).
    pub unattributed_pixels: usize,
    /// Largest |jump| over all T-vertices and instances.
    pub max_abs_jump: f64,
    /// Largest normal jump, degrees.
    pub max_normal_jump_deg: f64,
    /// The scene's shading model.
    pub shading: &'static str,
    /// What `jump` means.
    pub jump_model: JumpModel,
    /// The parameters used.
    pub config: Config,
    /// T-vertex records of every instance (the first [`Config::max_records`]).
    pub vertices: Vec<TVertexRecord>,
    /// T-vertex records made (all instances; `vertices` may list fewer).
    pub vertex_records: usize,
    /// T-edges of every instance with their profiles (the first [`Config::max_profiles`]).
    pub edges: Vec<EdgeProfile>,
    /// What the repair changed.
    pub repair: RepairSummary,
    /// The coverage change image (when rendered).
    #[serde(skip)]
    pub coverage_diff: Option<CoverageDiff>,
    /// Partial results and caveats.
    pub warnings: Vec<String>,
}

/// Screen position (pixels, centres at +0.5) of world point `p`, or `None` behind the eye.
fn screen(scene: &Scene, p: Vec3) -> Option<DVec2> {
    let s = scene
        .camera
        .screen_from_world(p, scene.width, scene.height)?;
    Some(DVec2::new(s.x as f64, s.y as f64))
}

fn d3(v: Vec3) -> [f64; 3] {
    v.as_dvec3().to_array()
}

fn lum(v: Vec3) -> f64 {
    luminance(v) as f64
}

/// Name of a shading model as the scene files spell it.
pub fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::Gouraud => "gouraud",
        Shading::Phong => "phong",
    }
}

/// Measure the T-junctions of every mesh instance of `input.scene`.
pub fn analyze(input: &Input, cfg: &Config) -> Result<Report, RenderError> {
    let (scene, opts) = (&input.scene, &input.options);
    let topo = cfg.topology();
    scene
        .graph
        .validate(scene.meshes.len(), scene.materials.len())?;
    let instances = scene.graph.instances(opts.max_instances)?;
    let mut warnings = Vec::new();
    if let Some(inside) = scene.camera_inside(opts.max_instances) {
        warnings.push(inside.warning());
    }
    let jump_model = match opts.shading {
        Shading::Phong => JumpModel::Phong,
        Shading::Gouraud => JumpModel::Gouraud,
        Shading::Flat => {
            warnings.push(
                "flat shading interpolates nothing, so a T-vertex shows only as cracks; the \
                 jumps reported are those Gouraud shading of this scene would show"
                    .into(),
            );
            JumpModel::Gouraud
        }
    };
    let found: Vec<Vec<TVertex>> = scene
        .meshes
        .iter()
        .map(|m| find_t_vertices(m, &topo))
        .collect();
    let t_vertices = found.iter().map(Vec::len).sum();
    let t_edges = found
        .iter()
        .map(|tv| {
            let mut e: Vec<(u32, u32)> = tv.iter().map(|t| (t.face, t.corner)).collect();
            e.dedup();
            e.len()
        })
        .sum();
    // The renderer's vertex normals of each mesh with T-vertices (a fallback is computed once).
    let normals: Vec<Cow<[Vec3]>> = scene
        .meshes
        .iter()
        .zip(&found)
        .map(|(m, tv)| {
            if tv.is_empty() {
                Cow::Borrowed(&[][..])
            } else {
                vertex_normals(m)
            }
        })
        .collect();

    let mut vertices = Vec::new();
    let mut edges = Vec::new();
    for (ii, inst) in instances.iter().enumerate() {
        let tv = &found[inst.mesh];
        if tv.is_empty() {
            continue;
        }
        let normals = Cow::Borrowed(&*normals[inst.mesh]);
        let view = VertexStage::with_normals(scene, inst, opts.clamp_vertex_colors, normals);
        // Group the T-vertices by edge (they are sorted by face, corner, t).
        let mut groups: BTreeMap<(u32, u32), Vec<&TVertex>> = BTreeMap::new();
        for t in tv {
            groups.entry((t.face, t.corner)).or_default().push(t);
        }
        for ((face, _), group) in groups {
            let (a, b) = group[0].edge;
            let first = vertices.len();
            for t in &group {
                vertices.push(record(&view, ii, inst.mesh, t));
            }
            let (pa, pb) = (view.world(a), view.world(b));
            let screen_length_px = match (screen(scene, pa), screen(scene, pb)) {
                (Some(x), Some(y)) => Some(x.distance(y)),
                _ => None,
            };
            let profile = if edges.len() < cfg.max_profiles {
                profile(&view, jump_model, a, b, &group, cfg.profile_samples)
            } else {
                Vec::new()
            };
            let max_abs_jump = profile.iter().map(|p| p[1].abs()).fold(0.0, f64::max);
            edges.push(EdgeProfile {
                instance: ii,
                mesh: inst.mesh,
                face,
                edge: [a, b],
                vertices: (first..vertices.len()).collect(),
                screen_length_px,
                profile,
                max_abs_jump,
                measured: Vec::new(),
            });
        }
    }
    for v in &mut vertices {
        let (j, rgb) = match jump_model {
            JumpModel::Gouraud => (v.gouraud_jump, v.gouraud_jump_rgb),
            JumpModel::Phong => (v.phong_jump, v.phong_jump_rgb),
        };
        v.jump = j;
        v.jump_rgb = rgb;
    }
    for e in edges.iter_mut().filter(|e| e.profile.is_empty()) {
        e.max_abs_jump = e
            .vertices
            .iter()
            .map(|&k| vertices[k].jump.abs())
            .fold(0.0, f64::max);
    }

    // Repair every mesh that needs it, then compare coverage.
    let mut repair = RepairSummary::default();
    let mut repaired_scene = scene.clone();
    for (m, tv) in found.iter().enumerate() {
        if tv.is_empty() {
            continue;
        }
        let r = split_t_junctions(&scene.meshes[m], &topo);
        repair.inserted += r.inserted;
        repair.split_edges += r.split_edges;
        repair.retriangulated_faces += r.retriangulated_faces;
        repair.forced_slivers += r.forced_slivers;
        repair.remaining += r.remaining;
        repaired_scene.meshes[m] = r.mesh;
    }
    if repair.remaining > 0 {
        warnings.push(format!(
            "{} T-junctions remain after {} repair passes; crack counts near them are incomplete",
            repair.remaining,
            shadelab_mesh::repair::MAX_REPAIR_PASSES
        ));
    }
    let (mut crack_pixels, mut double_hit_pixels, mut unattributed_pixels) = (0, 0, 0);
    let mut coverage_diff = None;
    if cfg.render && t_vertices > 0 {
        let orig = render(scene, opts)?;
        measure_profiles(scene, &orig, &instances, &mut edges);
        let rep = render(&repaired_scene, opts)?;
        let diff: Vec<i16> = orig
            .fb
            .coverage
            .iter()
            .zip(&rep.fb.coverage)
            .map(|(&o, &r)| o as i16 - r as i16)
            .collect();
        let tris = screen_triangles(scene, &instances, &vertices);
        let index = TriangleGrid::new(&tris, cfg.attribution_radius_px, scene.width, scene.height);
        let w = scene.width as usize;
        for (i, &d) in diff.iter().enumerate() {
            if d == 0 {
                continue;
            }
            let p = DVec2::new((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
            match index.nearest(&tris, p, cfg.attribution_radius_px) {
                Some(k) if d < 0 => {
                    crack_pixels += 1;
                    vertices[k].crack_pixels += 1;
                }
                Some(k) => {
                    double_hit_pixels += 1;
                    vertices[k].double_hit_pixels += 1;
                }
                None => unattributed_pixels += 1,
            }
        }
        if unattributed_pixels > 0 {
            warnings.push(format!(
                "{unattributed_pixels} pixels change coverage under repair farther than {} px \
                 from every T-edge (a retriangulated face that is not convex?); they are not \
                 counted as cracks or double hits",
                cfg.attribution_radius_px
            ));
        }
        coverage_diff = Some(CoverageDiff {
            width: scene.width,
            height: scene.height,
            diff,
            covered: rep.fb.coverage.iter().map(|&c| c > 0).collect(),
        });
    }
    let max_abs_jump = vertices.iter().map(|v| v.jump.abs()).fold(0.0, f64::max);
    let max_normal_jump_deg = vertices
        .iter()
        .map(|v| v.normal_jump_deg)
        .fold(0.0, f64::max);
    let vertex_records = vertices.len();
    if vertex_records > cfg.max_records || edges.len() > cfg.max_profiles {
        vertices.truncate(cfg.max_records);
        edges.truncate(cfg.max_profiles);
        edges.retain(|e| e.vertices.iter().all(|&k| k < vertices.len()));
        warnings.push(format!(
            "listing {} of {vertex_records} T-vertex records and {} T-edges (max_records = {}, \
             max_profiles = {}); counts and maxima cover all",
            vertices.len(),
            edges.len(),
            cfg.max_records,
            cfg.max_profiles
        ));
    }
    Ok(Report {
        t_vertices,
        t_edges,
        crack_pixels,
        double_hit_pixels,
        unattributed_pixels,
        max_abs_jump,
        max_normal_jump_deg,
        shading: shading_name(opts.shading),
        jump_model,
        config: *cfg,
        vertices,
        vertex_records,
        edges,
        repair,
        coverage_diff,
        warnings,
    })
}

fn record(view: &VertexStage, instance: usize, mesh: usize, t: &TVertex) -> TVertexRecord {
    let (a, b, c) = (t.edge.0, t.edge.1, t.vertex);
    let tf = t.t as f32;
    let (ia, ib, ic) = (view.gouraud(a), view.gouraud(b), view.gouraud(c));
    let g = ic.as_dvec3() - ((1.0 - t.t) * ia.as_dvec3() + t.t * ib.as_dvec3());
    let (pa, pb, pc) = (view.world(a), view.world(b), view.world(c));
    let (na, nb, nc) = (view.normal(a), view.normal(b), view.normal(c));
    // The large face's pixel at C: position and normal interpolated along AB (perspective-correct
    // weights are world-linear), the normal renormalised as the renderer does.
    let p_lerp = pa.lerp(pb, tf);
    let n_lerp = unit_normal(na.lerp(nb, tf));
    let normal_jump_deg = n_lerp
        .map(|n| (nc.dot(n).clamp(-1.0, 1.0) as f64).acos().to_degrees())
        .unwrap_or(f64::NAN);
    let phong = view.shade(pc, nc).as_dvec3()
        - n_lerp
            .map(|n| view.shade(p_lerp, n).as_dvec3())
            .unwrap_or(glam::DVec3::NAN);
    let lum64 = |v: glam::DVec3| 0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z;
    TVertexRecord {
        instance,
        mesh,
        vertex: c,
        face: t.face,
        edge: [a, b],
        t: t.t,
        position: t.position.to_array(),
        world_position: pc.to_array(),
        offset: t.offset,
        screen: screen(view.scene, pc).map(|s| s.to_array()),
        jump: 0.0,
        jump_rgb: [0.0; 3],
        gouraud_jump: lum64(g),
        gouraud_jump_rgb: g.to_array(),
        vertex_colors: [d3(ia), d3(ib), d3(ic)],
        normal_jump_deg,
        phong_jump: lum64(phong),
        phong_jump_rgb: phong.to_array(),
        crack_pixels: 0,
        double_hit_pixels: 0,
    }
}

/// The jump along edge A→B: the side through the T-vertices (piecewise between consecutive
/// points A, C1, …, Ck, B) minus the large face's side (A to B), at `samples` + 1 uniform
/// parameters and at every T-vertex.
fn profile(
    view: &VertexStage,
    model: JumpModel,
    a: u32,
    b: u32,
    group: &[&TVertex],
    samples: usize,
) -> Vec<[f64; 2]> {
    let mut knots: Vec<(f64, u32)> = vec![(0.0, a)];
    knots.extend(group.iter().map(|t| (t.t, t.vertex)));
    knots.push((1.0, b));
    let mut s_all: Vec<f64> = (0..=samples.max(1))
        .map(|k| k as f64 / samples.max(1) as f64)
        .chain(group.iter().map(|t| t.t))
        .collect();
    s_all.sort_by(f64::total_cmp);
    s_all.dedup();
    let (pa, pb) = (view.world(a), view.world(b));
    let (na, nb) = (view.normal(a), view.normal(b));
    let (ia, ib) = (view.gouraud(a), view.gouraud(b));
    let mut out = Vec::with_capacity(s_all.len());
    for s in s_all {
        // Segment of the T side holding s.
        let k = knots
            .windows(2)
            .position(|w| s <= w[1].0)
            .unwrap_or(knots.len() - 2);
        let ((s0, v0), (s1, v1)) = (knots[k], knots[k + 1]);
        let u = if s1 > s0 {
            ((s - s0) / (s1 - s0)) as f32
        } else {
            0.0
        };
        let sf = s as f32;
        let jump = match model {
            JumpModel::Gouraud => {
                let small = view.gouraud(v0).lerp(view.gouraud(v1), u);
                lum(small) - lum(ia.lerp(ib, sf))
            }
            JumpModel::Phong => {
                let small = unit_normal(view.normal(v0).lerp(view.normal(v1), u))
                    .map(|n| view.shade(view.world(v0).lerp(view.world(v1), u), n));
                let large = unit_normal(na.lerp(nb, sf)).map(|n| view.shade(pa.lerp(pb, sf), n));
                match (small, large) {
                    (Some(x), Some(y)) => lum(x) - lum(y),
                    _ => f64::NAN,
                }
            }
        };
        out.push([s, jump]);
    }
    out
}

/// Fill [`EdgeProfile::measured`] from the render `out` of `scene`.
fn measure_profiles(
    scene: &Scene,
    out: &RenderOutput,
    instances: &[Instance],
    edges: &mut [EdgeProfile],
) {
    let fb = &out.fb;
    let (w, h) = (fb.width as i64, fb.height as i64);
    for e in edges.iter_mut() {
        let inst = &instances[e.instance];
        let mesh = &scene.meshes[inst.mesh];
        let scr = |i: u32| {
            let p = vertex::world_position(inst, mesh.positions[i as usize]);
            scene
                .camera
                .screen_from_world(p, scene.width, scene.height)
                .map(|q| DVec2::new(q.x as f64, q.y as f64))
        };
        let face = mesh.face(e.face as usize);
        let (Some(a), Some(b)) = (scr(e.edge[0]), scr(e.edge[1])) else {
            continue;
        };
        let corners: Option<Vec<DVec2>> = face.iter().map(|&i| scr(i)).collect();
        let Some(corners) = corners else { continue };
        let len = a.distance(b);
        if len < 4.0 * MEASURE_BAND_PX {
            continue;
        }
        let u = (b - a) / len;
        let n = u.perp();
        let centroid = corners.iter().copied().sum::<DVec2>() / corners.len() as f64;
        // +1 on the large face's side of the edge, −1 on the T side.
        let big = if n.dot(centroid - a) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        for &[s, _] in &e.profile {
            let q = a + s * len * u;
            if s * len < 2.0 * MEASURE_BAND_PX || (1.0 - s) * len < 2.0 * MEASURE_BAND_PX {
                continue;
            }
            let mut fits = [Fit::default(), Fit::default()];
            let r = MEASURE_BAND_PX.ceil() as i64 + 1;
            let (qx, qy) = (q.x.floor() as i64, q.y.floor() as i64);
            for y in (qy - r).max(0)..(qy + r + 1).min(h) {
                for x in (qx - r).max(0)..(qx + r + 1).min(w) {
                    let i = (y * w + x) as usize;
                    let pid = fb.prim[i];
                    if pid == shadelab_core::NO_PRIM {
                        continue;
                    }
                    let pr = &out.primitives[pid as usize];
                    if pr.instance as usize != e.instance {
                        continue;
                    }
                    let p = DVec2::new(x as f64 + 0.5, y as f64 + 0.5) - q;
                    let (along, across) = (p.dot(u), p.dot(n) * big);
                    if along.abs() > MEASURE_BAND_PX
                        || !(0.5..=MEASURE_BAND_PX).contains(&across.abs())
                    {
                        continue;
                    }
                    let on_big = pr.face == e.face;
                    // Big side pixels of the large face; T side pixels of any other face.
                    let side = match (across > 0.0, on_big) {
                        (true, true) => 0,
                        (false, false) => 1,
                        _ => continue,
                    };
                    fits[side].add(along, across.abs(), lum(fb.color[i]));
                }
            }
            if let (Some(vb), Some(vt)) = (fits[0].at_origin(), fits[1].at_origin()) {
                e.measured.push([s, vt - vb]);
            }
        }
    }
}

/// Least-squares plane `v = c0 + c1 x + c2 y` through samples, evaluated at the origin.
#[derive(Default)]
struct Fit {
    n: usize,
    // Normal equations: Σ [1 x y]ᵀ [1 x y] and Σ [1 x y]ᵀ v.
    m: [[f64; 3]; 3],
    r: [f64; 3],
}

impl Fit {
    fn add(&mut self, x: f64, y: f64, v: f64) {
        let b = [1.0, x, y];
        for i in 0..3 {
            for j in 0..3 {
                self.m[i][j] += b[i] * b[j];
            }
            self.r[i] += b[i] * v;
        }
        self.n += 1;
    }

    fn at_origin(&self) -> Option<f64> {
        if self.n < 4 {
            return None;
        }
        let m = glam::DMat3::from_cols_array_2d(&self.m);
        if m.determinant().abs() < 1e-9 {
            return None;
        }
        Some((m.inverse() * glam::DVec3::from_array(self.r)).x)
    }
}

/// Screen triangle (A, C, B) of every T-vertex record (`None` when a corner is behind the eye).
fn screen_triangles(
    scene: &Scene,
    instances: &[Instance],
    vertices: &[TVertexRecord],
) -> Vec<Option<[DVec2; 3]>> {
    vertices
        .iter()
        .map(|v| {
            let inst = &instances[v.instance];
            let mesh = &scene.meshes[inst.mesh];
            let s = |i: u32| {
                let p = vertex::world_position(inst, mesh.positions[i as usize]);
                scene
                    .camera
                    .screen_from_world(p, scene.width, scene.height)
                    .map(|q| DVec2::new(q.x as f64, q.y as f64))
            };
            Some([s(v.edge[0])?, s(v.vertex)?, s(v.edge[1])?])
        })
        .collect()
}

/// Distance from `p` to the (possibly degenerate) triangle `t`: 0 inside.
fn point_triangle_distance(p: DVec2, t: &[DVec2; 3]) -> f64 {
    let seg = |a: DVec2, b: DVec2| {
        let ab = b - a;
        let l2 = ab.length_squared();
        let u = if l2 > 0.0 {
            ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        p.distance(a + u * ab)
    };
    let d = [
        (t[1] - t[0]).perp_dot(p - t[0]),
        (t[2] - t[1]).perp_dot(p - t[1]),
        (t[0] - t[2]).perp_dot(p - t[2]),
    ];
    let inside = (d.iter().all(|&x| x >= 0.0) || d.iter().all(|&x| x <= 0.0))
        && (t[1] - t[0]).perp_dot(t[2] - t[0]) != 0.0;
    if inside {
        0.0
    } else {
        seg(t[0], t[1]).min(seg(t[1], t[2])).min(seg(t[2], t[0]))
    }
}

/// Screen-space buckets of the T-vertex triangles (padded by the attribution radius).
struct TriangleGrid {
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl TriangleGrid {
    const CELL_PX: f64 = 16.0;

    fn new(tris: &[Option<[DVec2; 3]>], radius: f64, width: u32, height: u32) -> Self {
        let cell = Self::CELL_PX;
        let nx = (width as f64 / cell).ceil().max(1.0) as usize;
        let ny = (height as f64 / cell).ceil().max(1.0) as usize;
        let range = |t: &[DVec2; 3]| {
            let lo = t[0].min(t[1]).min(t[2]) - DVec2::splat(radius);
            let hi = t[0].max(t[1]).max(t[2]) + DVec2::splat(radius);
            let c = |x: f64, n: usize| ((x / cell).floor().max(0.0) as usize).min(n - 1);
            (c(lo.x, nx), c(hi.x, nx), c(lo.y, ny), c(hi.y, ny))
        };
        let on_screen = |t: &[DVec2; 3]| {
            let lo = t[0].min(t[1]).min(t[2]);
            let hi = t[0].max(t[1]).max(t[2]);
            hi.x >= -radius
                && hi.y >= -radius
                && lo.x <= width as f64 + radius
                && lo.y <= height as f64 + radius
                && lo.is_finite()
                && hi.is_finite()
        };
        let mut start = vec![0u32; nx * ny + 1];
        for t in tris.iter().flatten().filter(|t| on_screen(t)) {
            let (x0, x1, y0, y1) = range(t);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    start[y * nx + x + 1] += 1;
                }
            }
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[nx * ny] as usize];
        for (k, t) in tris.iter().enumerate() {
            let Some(t) = t.as_ref().filter(|t| on_screen(t)) else {
                continue;
            };
            let (x0, x1, y0, y1) = range(t);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    items[fill[y * nx + x] as usize] = k as u32;
                    fill[y * nx + x] += 1;
                }
            }
        }
        Self {
            cell,
            nx,
            ny,
            start,
            items,
        }
    }

    /// The triangle nearest to `p` within `radius` (ties: the lowest index).
    fn nearest(&self, tris: &[Option<[DVec2; 3]>], p: DVec2, radius: f64) -> Option<usize> {
        let cx = ((p.x / self.cell) as usize).min(self.nx - 1);
        let cy = ((p.y / self.cell) as usize).min(self.ny - 1);
        let c = cy * self.nx + cx;
        let mut best: Option<(f64, usize)> = None;
        for &k in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
            let Some(t) = &tris[k as usize] else { continue };
            let d = point_triangle_distance(p, t);
            if d <= radius && best.is_none_or(|(bd, bk)| d < bd || (d == bd && (k as usize) < bk)) {
                best = Some((d, k as usize));
            }
        }
        best.map(|(_, k)| k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_to_a_degenerate_triangle_is_to_its_segment() {
        let t = [DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::new(2.0, 0.0)];
        assert_eq!(point_triangle_distance(DVec2::new(1.0, 0.5), &t), 0.5);
        let t = [DVec2::ZERO, DVec2::new(1.0, 1.0), DVec2::new(2.0, 0.0)];
        assert_eq!(point_triangle_distance(DVec2::new(1.0, 0.5), &t), 0.0);
    }
}
