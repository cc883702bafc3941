//! Error attributed to edges and vertices (docs/model.md §4.10): which features of a mesh carry
//! the visible error of interpolated shading.
//!
//! The scene is rendered with flat and with Gouraud shading and compared, by FLIP at the
//! configured pixels per degree, against per-pixel Phong shading of a reference: the same mesh,
//! or (for a generator family) a finer tessellation of the same surface under the same camera and
//! lights. Each pixel's error goes to one feature of the triangle the test render shows there:
//! to the corner vertex when the pixel lies in that corner's region (screen barycentric weight of
//! the corner at least `1 − vertex_region`), otherwise to the nearest, on screen, of the
//! triangle's sides that are mesh edges (an internal diagonal of a triangulated polygon is not a
//! feature). Edges and vertices are welded by position, so a crease with split normals is one
//! edge. The features are ranked by the error they carry; the report says how few edges carry a
//! given share of it.
//!
//! Invariant: the attribution only redistributes the FLIP map: for each shading, the errors of
//! the features and of the pixels no primitive covers sum to the map's total.

use glam::{DVec2, Vec3};
use serde::Serialize;
use shadelab_core::buffers::to_u8_linear;
use shadelab_core::vertex::world_position;
use shadelab_core::{NO_PRIM, RenderError, RenderOptions, RenderOutput, Scene, Shading, render};
use shadelab_mesh::normals::DEFAULT_WELD_REL_TOL;
use shadelab_mesh::topology::{EdgeKey, FaceEdges};
use std::collections::HashMap;
use thiserror::Error;

/// What is analysed.
#[derive(Clone, Debug)]
pub struct Input {
    /// The scene (camera, lights, meshes).
    pub scene: Scene,
    /// Render options; the shading model is set per render.
    pub options: RenderOptions,
    /// The reference for Phong shading when it is not the scene itself: the same camera, lights
    /// and framing with a finer tessellation of the same surface. `None`: the scene's own mesh.
    pub reference: Option<Scene>,
}

/// Analysis parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Config {
    /// Viewing distance in pixels per degree for FLIP.
    pub ppd: f64,
    /// A pixel whose screen barycentric weight of a corner is at least `1 − vertex_region` goes
    /// to that vertex (the corner's region is the corner's triangle scaled by `vertex_region`).
    pub vertex_region: f64,
    /// The share of the attributed error the summary counts edges for.
    pub share: f64,
    /// The number of top edges whose share the summary states.
    pub top: usize,
}

impl Config {
    /// 60 ppd, corner regions of a third, 80 % of the error, the top 20 edges.
    pub const DEFAULT: Self = Self {
        ppd: 60.0,
        vertex_region: 1.0 / 3.0,
        share: 0.8,
        top: 20,
    };

    fn validate(&self) -> Result<(), Error> {
        let bad = |m: String| Err(Error::Config(m));
        if !(self.ppd.is_finite() && self.ppd > 0.0) {
            return bad(format!("ppd must be positive and finite, got {}", self.ppd));
        }
        if !(self.vertex_region >= 0.0 && self.vertex_region < 1.0) {
            return bad(format!(
                "vertex_region must be in [0, 1), got {}",
                self.vertex_region
            ));
        }
        if !(self.share > 0.0 && self.share <= 1.0) {
            return bad(format!("share must be in (0, 1], got {}", self.share));
        }
        if self.top == 0 {
            return bad("top must be at least 1".into());
        }
        Ok(())
    }
}

impl Default for Config {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why the analysis could not run.
#[derive(Debug, Error)]
pub enum Error {
    /// A parameter is out of range.
    #[error("attribution: {0}")]
    Config(String),
    /// The reference does not match the scene.
    #[error("attribution: the reference {0}")]
    Reference(String),
    /// Nothing lights the scene.
    #[error(
        "attribution: the scene has no lights, so flat, Gouraud and Phong all show the ambient \
         term and there is no error to attribute; add a light"
    )]
    NoLights,
    /// A render failed.
    #[error("attribution: rendering the scene: {0}")]
    Render(#[from] RenderError),
}

/// An edge or a vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureKind {
    /// A mesh edge (welded by position).
    Edge,
    /// A mesh vertex (welded by position).
    Vertex,
}

/// The error one feature carries.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FeatureError {
    /// Edge or vertex.
    pub kind: FeatureKind,
    /// Instance index (into the render's instances).
    pub instance: u32,
    /// The edge's two welded vertex ids, ascending; a vertex's id twice.
    pub vertices: [u32; 2],
    /// Sum of the FLIP error of its pixels.
    pub error: f64,
    /// Its pixels.
    pub pixels: usize,
    /// Its share of the error attributed to features.
    pub share: f64,
}

/// The attribution for one shading model against the reference.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShadingAttribution {
    /// "flat" or "gouraud".
    pub shading: &'static str,
    /// Mean FLIP over the image.
    pub flip_mean: f64,
    /// Sum of FLIP over the image.
    pub error_total: f64,
    /// Of it, the error on pixels no primitive covers (outline of a finer reference).
    pub error_background: f64,
    /// Error attributed to edges.
    pub error_edges: f64,
    /// Error attributed to vertices.
    pub error_vertices: f64,
    /// Edges (of those carrying error) in the render.
    pub edge_count: usize,
    /// The fewest edges whose errors add up to `Config::share` of the edges' error.
    pub edges_for_share: usize,
    /// The share of the edges' error the top `Config::top` edges carry.
    pub top_edges_share: f64,
    /// Edges, largest error first (ties: instance, vertices).
    pub edges: Vec<FeatureError>,
    /// Vertices, largest error first.
    pub vertices: Vec<FeatureError>,
    /// The FLIP map (row 0 at the top; not written to JSON).
    #[serde(skip)]
    pub flip: Vec<f32>,
    /// Per pixel the error of the feature it is attributed to (NaN on background; not written
    /// to JSON): the heat map of the mesh coloured by attributed error.
    #[serde(skip)]
    pub heat: Vec<f32>,
}

/// The result of [`analyze`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// The parameters used.
    pub config: Config,
    /// "same mesh" or "finer tessellation".
    pub reference: &'static str,
    /// Flat, then Gouraud.
    pub shadings: Vec<ShadingAttribution>,
    /// Partial-result notes.
    pub warnings: Vec<String>,
}

/// Where each pixel's error goes: a feature index per covered pixel.
struct Assignment {
    features: Vec<(FeatureKind, u32, [u32; 2])>,
    of_pixel: Vec<Option<usize>>,
}

/// Distance from `p` to the segment `a b`.
fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let l2 = d.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * t)).length()
}

/// Assign every covered pixel of `out` to a feature (module docs).
fn assign(scene: &Scene, out: &RenderOutput, cfg: &Config) -> Assignment {
    let fb = &out.fb;
    let (w, h) = (fb.width as usize, fb.height as usize);
    let mut topo: HashMap<usize, FaceEdges> = HashMap::new();
    for inst in &out.instances {
        topo.entry(inst.mesh)
            .or_insert_with(|| FaceEdges::new(&scene.meshes[inst.mesh], DEFAULT_WELD_REL_TOL));
    }
    let mut screen_cache: HashMap<(u32, u32), Option<DVec2>> = HashMap::new();
    let mut index: HashMap<(FeatureKind, u32, [u32; 2]), usize> = HashMap::new();
    let mut features = Vec::new();
    let mut of_pixel = vec![None; w * h];
    for y in 0..h {
        for x in 0..w {
            let k = y * w + x;
            let pid = fb.prim[k];
            if pid == NO_PRIM {
                continue;
            }
            let q = &out.primitives[pid as usize];
            let inst = &out.instances[q.instance as usize];
            let mesh = &scene.meshes[inst.mesh];
            let t = &topo[&inst.mesh];
            let mut s = [DVec2::ZERO; 3];
            let mut ok = true;
            for (sk, &v) in s.iter_mut().zip(&q.corners) {
                let p = *screen_cache.entry((q.instance, v)).or_insert_with(|| {
                    let pw: Vec3 = world_position(inst, mesh.positions[v as usize]);
                    scene
                        .camera
                        .screen_from_world(pw, fb.width, fb.height)
                        .map(|s| DVec2::new(s.x as f64, s.y as f64))
                });
                match p {
                    Some(p) => *sk = p,
                    None => ok = false,
                }
            }
            let canon = q.corners.map(|v| t.canon[v as usize]);
            let centre = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let edges = &t.face_edges[q.face as usize];
            let is_edge = |a: u32, b: u32| edges.binary_search(&(a.min(b), a.max(b))).is_ok();
            let mut feature = None;
            if ok {
                let cross = |a: DVec2, b: DVec2, p: DVec2| (b - a).perp_dot(p - a);
                let area = cross(s[0], s[1], s[2]);
                if area != 0.0 && area.is_finite() {
                    let b = [
                        cross(s[1], s[2], centre) / area,
                        cross(s[2], s[0], centre) / area,
                        cross(s[0], s[1], centre) / area,
                    ];
                    if let Some(c) = (0..3).find(|&c| b[c] >= 1.0 - cfg.vertex_region) {
                        feature = Some((FeatureKind::Vertex, [canon[c], canon[c]]));
                    }
                }
                if feature.is_none() {
                    let mut best: Option<(f64, EdgeKey)> = None;
                    for i in 0..3 {
                        let (a, b) = (canon[i], canon[(i + 1) % 3]);
                        if a == b || !is_edge(a, b) {
                            continue;
                        }
                        let d = segment_distance(centre, s[i], s[(i + 1) % 3]);
                        if best.is_none_or(|(bd, _)| d < bd) {
                            best = Some((d, (a.min(b), a.max(b))));
                        }
                    }
                    feature = best.map(|(_, e)| (FeatureKind::Edge, [e.0, e.1]));
                }
            }
            // A triangle with no mesh edge among its sides (inside a polygon fan of four or
            // more diagonals) or a corner behind the eye: its nearest corner.
            let (kind, verts) = feature.unwrap_or_else(|| {
                let c = (0..3)
                    .min_by(|&i, &j| {
                        (s[i] - centre)
                            .length_squared()
                            .total_cmp(&(s[j] - centre).length_squared())
                    })
                    .expect("three corners");
                (FeatureKind::Vertex, [canon[c], canon[c]])
            });
            let key = (kind, q.instance, verts);
            let next = features.len();
            let i = *index.entry(key).or_insert(next);
            if i == next {
                features.push(key);
            }
            of_pixel[k] = Some(i);
        }
    }
    Assignment { features, of_pixel }
}

/// The 8-bit image a PNG of the render stores (the core's linear quantisation).
fn rgb8(out: &RenderOutput) -> Vec<u8> {
    out.fb
        .color
        .iter()
        .flat_map(|c| c.to_array().map(to_u8_linear))
        .collect()
}

/// LDR-FLIP map of two renders' 8-bit images.
fn flip(reference: &RenderOutput, test: &RenderOutput, ppd: f64) -> Vec<f32> {
    let (w, h) = (reference.fb.width, reference.fb.height);
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb8(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb8(test));
    nv_flip::flip(r, t, ppd as f32).to_vec()
}

fn ranked(mut v: Vec<FeatureError>) -> Vec<FeatureError> {
    v.sort_by(|a, b| {
        b.error
            .total_cmp(&a.error)
            .then(a.instance.cmp(&b.instance))
            .then(a.vertices.cmp(&b.vertices))
    });
    v
}

/// Render the scene flat and Gouraud, the reference Phong, and attribute the FLIP error of each
/// to the mesh's features (see the crate docs).
pub fn analyze(input: &Input, cfg: &Config) -> Result<Report, Error> {
    cfg.validate()?;
    let scene = &input.scene;
    if scene.lighting.lights.is_empty() {
        return Err(Error::NoLights);
    }
    let reference_scene = match &input.reference {
        Some(r) => {
            if (r.width, r.height) != (scene.width, scene.height) {
                return Err(Error::Reference(format!(
                    "is {}×{} px, the scene {}×{}",
                    r.width, r.height, scene.width, scene.height
                )));
            }
            if r.camera != scene.camera {
                return Err(Error::Reference(
                    "has another camera than the scene (it must be seen from the same view)".into(),
                ));
            }
            r
        }
        None => scene,
    };
    let reference = render(reference_scene, &input.options.with_shading(Shading::Phong))?;
    let mut warnings = Vec::new();
    if let Some(inside) = scene.camera_inside(input.options.max_instances) {
        warnings.push(inside.warning());
    }
    let mut shadings = Vec::new();
    let mut assignment: Option<Assignment> = None;
    for shading in [Shading::Flat, Shading::Gouraud] {
        let out = render(scene, &input.options.with_shading(shading))?;
        // Coverage does not depend on the shading model: one assignment serves both.
        let a = assignment.get_or_insert_with(|| assign(scene, &out, cfg));
        let map = flip(&reference, &out, cfg.ppd);
        let mut err = vec![0.0f64; a.features.len()];
        let mut pixels = vec![0usize; a.features.len()];
        let mut background = 0.0;
        for (k, &e) in map.iter().enumerate() {
            match a.of_pixel[k] {
                Some(i) => {
                    err[i] += e as f64;
                    pixels[i] += 1;
                }
                None => background += e as f64,
            }
        }
        let total: f64 = map.iter().map(|&e| e as f64).sum();
        let attributed: f64 = err.iter().sum();
        let share = |e: f64| {
            if attributed > 0.0 {
                e / attributed
            } else {
                0.0
            }
        };
        let (mut edges, mut vertices) = (Vec::new(), Vec::new());
        for (i, &(kind, instance, verts)) in a.features.iter().enumerate() {
            let f = FeatureError {
                kind,
                instance,
                vertices: verts,
                error: err[i],
                pixels: pixels[i],
                share: share(err[i]),
            };
            match kind {
                FeatureKind::Edge => edges.push(f),
                FeatureKind::Vertex => vertices.push(f),
            }
        }
        let (edges, vertices) = (ranked(edges), ranked(vertices));
        let error_edges: f64 = edges.iter().map(|e| e.error).sum();
        let error_vertices: f64 = vertices.iter().map(|e| e.error).sum();
        let mut acc = 0.0;
        let mut edges_for_share = 0;
        for e in &edges {
            if error_edges <= 0.0 || acc >= cfg.share * error_edges {
                break;
            }
            acc += e.error;
            edges_for_share += 1;
        }
        let top_edges_share = if error_edges > 0.0 {
            edges.iter().take(cfg.top).map(|e| e.error).sum::<f64>() / error_edges
        } else {
            0.0
        };
        let heat = a
            .of_pixel
            .iter()
            .map(|f| f.map_or(f32::NAN, |i| err[i] as f32))
            .collect();
        shadings.push(ShadingAttribution {
            shading: match shading {
                Shading::Flat => "flat",
                Shading::Gouraud => "gouraud",
                Shading::Phong => "phong",
            },
            flip_mean: total / map.len().max(1) as f64,
            error_total: total,
            error_background: background,
            error_edges,
            error_vertices,
            edge_count: edges.len(),
            edges_for_share,
            top_edges_share,
            edges,
            vertices,
            flip: map,
            heat,
        });
    }
    Ok(Report {
        width: scene.width,
        height: scene.height,
        config: *cfg,
        reference: if input.reference.is_some() {
            "finer tessellation"
        } else {
            "same mesh"
        },
        shadings,
        warnings,
    })
}

impl ShadingAttribution {
    /// "these N edges carry P % of the visible error" for the report and the CLI.
    pub fn sentence(&self, cfg: &Config) -> String {
        format!(
            "{}: {} of {} edges carry {:.0} % of the error attributed to edges; the top {} carry \
             {:.1} % (FLIP mean {:.5}; edges {:.1}, vertices {:.1}, background {:.1} of {:.1})",
            self.shading,
            self.edges_for_share,
            self.edge_count,
            100.0 * cfg.share,
            cfg.top.min(self.edge_count),
            100.0 * self.top_edges_share,
            self.flip_mean,
            self.error_edges,
            self.error_vertices,
            self.error_background,
            self.error_total
        )
    }
}
