//! Missed specular highlights: the same scene shaded by Gouraud (model at the vertices, colours
//! interpolated) and by Phong (normals interpolated, model per pixel), compared on the specular
//! peak (docs/model.md §4), with the closed-form loss of [`predict`] beside the measurement and
//! designed sweeps over tessellation and shininess ([`sweep`]).
//!
//! Measures (on luminance of the HDR image):
//! - `peak_loss = 1 − G/P`, G and P the brightest covered pixel of the Gouraud and Phong images
//!   (0 when Gouraud keeps the whole peak; it can dip just below 0 when a pixel centre misses the
//!   Phong peak that a vertex hits);
//! - `peak_shift_px`: distance between the two peaks, each the centroid of the pixels within
//!   [`Config::tie_rel`] of its maximum (a Gouraud maximum spread along an edge between two
//!   equally lit vertices has its centroid mid-edge);
//! - `area_lost_fraction`: of the pixels where Phong is at least half its peak, the fraction
//!   where Gouraud is not;
//! - per primitive, the drop of its brightest pixel from Phong to Gouraud relative to the Phong
//!   peak (a map of where highlights are missed).
//!
//! By default only the specular term is compared (materials' k_a and k_d set to 0, depth cue
//! off), so that the closed form applies and diffuse light does not dilute the loss; Gouraud
//! vertex colours are left unclamped so that only interpolation, not the [0, 1] clamp, is
//! measured. Invariant: both renders share the scene's geometry, camera and resolution, so their
//! primitive ids agree pixel for pixel.

pub mod predict;
pub mod sweep;

pub use predict::{Prediction, predicted_loss};
pub use sweep::{Placement, Sweep, SweepPoint};

use glam::Vec3;
use serde::Serialize;
use shadelab_core::buffers::luminance;
use shadelab_core::vertex::{self, vertex_normals};
use shadelab_core::{
    ClampVertexColors, LightKind, NO_PRIM, Outputs, RenderError, RenderOptions, RenderOutput,
    Renderer, Scene, Shading,
};
use std::borrow::Cow;
use std::collections::HashSet;
use thiserror::Error;

/// What is measured: a scene (its shading option is ignored: both models are rendered).
#[derive(Clone, Debug)]
pub struct Input {
    /// The scene.
    pub scene: Scene,
    /// How the scene is rendered (shading, interpolation, threads, limits).
    pub options: RenderOptions,
}

/// Which part of the model is compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Component {
    /// The specular term alone (k_a = k_d = 0, no depth cue): what the closed form predicts.
    #[default]
    Specular,
    /// The whole model as the scene defines it.
    Total,
}

/// Analysis parameters.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Config {
    /// The compared component.
    pub component: Component,
    /// Pixels within this fraction of a maximum count as that maximum (for the peak position).
    pub tie_rel: f64,
    /// Primitives whose brightest Phong pixel is at least this fraction of the Phong peak get a
    /// record in [`Report::triangles`].
    pub record_min_rel: f64,
    /// Designed sweeps to run besides the scene (none by default).
    pub sweep: Option<Sweep>,
}

impl Config {
    /// Specular component, ties within 1e-4, records for primitives reaching 10 % of the peak,
    /// no sweep.
    pub const DEFAULT: Self = Self {
        component: Component::Specular,
        tie_rel: 1e-4,
        record_min_rel: 0.1,
        sweep: None,
    };

    /// Check every parameter, naming the bad one.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.tie_rel.is_finite() && (0.0..1.0).contains(&self.tie_rel)) {
            return Err(Error::Config(format!(
                "tie_rel must be in [0, 1), got {}",
                self.tie_rel
            )));
        }
        if !(self.record_min_rel.is_finite() && (0.0..=1.0).contains(&self.record_min_rel)) {
            return Err(Error::Config(format!(
                "record_min_rel must be in [0, 1], got {}",
                self.record_min_rel
            )));
        }
        if let Some(s) = &self.sweep {
            s.validate()?;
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
    #[error("highlights: {0}")]
    Config(String),
    /// No light: there is no highlight to miss.
    #[error(
        "highlights: the scene has no lights, so there is no specular highlight to compare; \
         add a light"
    )]
    NoLights,
    /// No material has a specular term.
    #[error(
        "highlights: no material has a specular coefficient k_s > 0 (or its exponent n is not \
         positive), so there is no highlight; give a material k_s > 0 and n > 0"
    )]
    NoSpecular,
    /// Nothing visible is lit specularly.
    #[error(
        "highlights: no visible pixel shows a highlight under Phong shading (the lights are \
         behind the surfaces, or the mesh is out of view)"
    )]
    NoHighlight,
    /// A render handed to [`analyze_rendered`] is not of the scene's image size or lacks a
    /// buffer the comparison reads.
    #[error(
        "highlights: the {what} render handed in is not of the {width}×{height} image or lacks \
         its colour buffer"
    )]
    NotTheRender {
        /// which render
        what: &'static str,
        /// width
        width: u32,
        /// height
        height: u32,
    },
    /// A render failed.
    #[error("highlights: rendering the scene: {0}")]
    Render(#[from] RenderError),
}

/// One primitive near the highlight.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TriangleRecord {
    /// Index into the render's primitives.
    pub prim: u32,
    /// Instance index.
    pub instance: u32,
    /// Face of the instance's mesh.
    pub face: u32,
    /// Mesh vertex ids of the triangle.
    pub corners: [u32; 3],
    /// Brightest pixel of this primitive under Phong shading.
    pub phong_max: f64,
    /// Brightest pixel of this primitive under Gouraud shading.
    pub gouraud_max: f64,
    /// `(phong_max − gouraud_max) / Phong peak`.
    pub missed: f64,
    /// Phong reaches half the peak here and Gouraud does not: a highlight missed outright.
    pub highlight_lost: bool,
    /// The brightest value of the triangle's Gouraud interpolant predicted without the image:
    /// the brightest of its three vertex colours (a linear interpolant peaks at a vertex).
    /// `None` for a scanline polygon.
    pub predicted_gouraud_max: Option<f64>,
    /// The brightest value of its Phong interpolant predicted without the image: the model at
    /// the interpolated position and renormalised normal, maximised over the triangle (a grid
    /// of [`PREDICT_GRID`] steps per side, refined around its best point).
    pub predicted_phong_max: Option<f64>,
    /// `(predicted_phong_max − predicted_gouraud_max) / Phong peak`, beside [`Self::missed`]:
    /// the image samples pixel centres only, so the measured maxima are at most the predicted
    /// ones, and close to them where the triangle spans many pixels.
    pub predicted_missed: Option<f64>,
}

/// Steps per side of the barycentric grid [`TriangleRecord::predicted_phong_max`] searches
/// before refining: 32 puts a grid point within 1/64 of the triangle's size of any point.
pub const PREDICT_GRID: usize = 32;

/// The predicted brightest Gouraud and Phong values of primitive `q` of `out` (see
/// [`TriangleRecord`]).
fn predict_triangle(
    scene: &Scene,
    opts: &RenderOptions,
    out: &RenderOutput,
    q: &shadelab_core::Primitive,
) -> Option<(f64, f64)> {
    if q.polygon {
        return None;
    }
    let inst = &out.instances[q.instance as usize];
    let st = vertex::VertexStage::new(scene, inst, opts.clamp_vertex_colors);
    let g = q
        .corners
        .iter()
        .map(|&v| luminance(st.gouraud(v)) as f64)
        .fold(f64::NEG_INFINITY, f64::max);
    let p = q.corners.map(|v| st.world(v).as_dvec3());
    let n = q.corners.map(|v| st.normal(v).as_dvec3());
    let phong = |l: [f64; 3]| -> f64 {
        let pos = p[0] * l[0] + p[1] * l[1] + p[2] * l[2];
        let nn = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
        let nn = if nn.length_squared() > 1e-30 {
            nn.normalize().as_vec3()
        } else {
            q.facet_normal
        };
        luminance(st.shade(pos.as_vec3(), nn)) as f64
    };
    let grid = PREDICT_GRID as f64;
    let mut best = (f64::NEG_INFINITY, [1.0, 0.0, 0.0]);
    for i in 0..=PREDICT_GRID {
        for j in 0..=PREDICT_GRID - i {
            let l = [
                i as f64 / grid,
                j as f64 / grid,
                1.0 - (i + j) as f64 / grid,
            ];
            let v = phong(l);
            if v > best.0 {
                best = (v, l);
            }
        }
    }
    // Refine around the best grid point: a finer grid over the cell around it, clamped to the
    // triangle, three times.
    let mut step = 1.0 / grid;
    for _ in 0..3 {
        let c = best.1;
        for di in -4i32..=4 {
            for dj in -4i32..=4 {
                let a = c[0] + di as f64 * step / 4.0;
                let b = c[1] + dj as f64 * step / 4.0;
                let l = [a, b, 1.0 - a - b];
                if l.iter().any(|&x| x < 0.0) {
                    continue;
                }
                let v = phong(l);
                if v > best.0 {
                    best = (v, l);
                }
            }
        }
        step /= 4.0;
    }
    Some((g, best.0))
}

/// Image-sized data for plots (not written to JSON). NaN means uncovered.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Maps {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Luminance under Phong shading.
    pub phong: Vec<f32>,
    /// Luminance under Gouraud shading.
    pub gouraud: Vec<f32>,
    /// Per-pixel value of its primitive's `missed`.
    pub missed: Vec<f32>,
}

/// Gouraud against Phong on one scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// `1 − G/P` (relative, normally in [0, 1]).
    pub peak_loss: f64,
    /// Distance between the Phong and Gouraud peaks, pixels.
    pub peak_shift_px: f64,
    /// Fraction of Phong's half-peak area that Gouraud does not reach.
    pub area_lost_fraction: f64,
    /// Phong peak luminance P.
    pub phong_peak: f64,
    /// Gouraud peak luminance G.
    pub gouraud_peak: f64,
    /// Where the Phong peak is (pixels, centres at +0.5).
    pub phong_peak_px: [f64; 2],
    /// Where the Gouraud peak is.
    pub gouraud_peak_px: [f64; 2],
    /// Pixels at or above half the Phong peak under Phong shading.
    pub area_phong_px: usize,
    /// Pixels at or above half the Phong peak under Gouraud shading.
    pub area_gouraud_px: usize,
    /// Pixels at or above half the Phong peak under Phong shading but not under Gouraud.
    pub area_lost_px: usize,
    /// The closed form for this scene (`None` without a usable light and material).
    pub prediction: Option<Prediction>,
}

/// The result of [`analyze`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// `1 − G/P`, relative peak loss.
    pub peak_loss: f64,
    /// Shift of the peak, pixels.
    pub peak_shift_px: f64,
    /// Fraction of the half-peak highlight area lost.
    pub area_lost_fraction: f64,
    /// The compared component.
    pub component: Component,
    /// Everything measured on the scene.
    pub comparison: Comparison,
    /// Primitives reaching [`Config::record_min_rel`] of the Phong peak, most missed first.
    pub triangles: Vec<TriangleRecord>,
    /// The designed sweep, if asked for.
    pub sweep: Vec<SweepPoint>,
    /// Worst |measured − predicted| / predicted over sweep points with a prediction above
    /// [`sweep::MIN_PREDICTION`] (`None` without such points).
    pub sweep_worst_relative_error: Option<f64>,
    /// Image-sized maps (not written to JSON).
    #[serde(skip)]
    pub maps: Maps,
    /// Partial-result notes.
    pub warnings: Vec<String>,
}

/// The scene as compared: specular only if asked (Gouraud colours are compared unclamped).
fn prepared(scene: &Scene, component: Component) -> Scene {
    let mut s = scene.clone();
    if component == Component::Specular {
        for m in &mut s.materials {
            m.ka = Vec3::ZERO;
            m.kd = Vec3::ZERO;
        }
        s.lighting.depth_cue = None;
    }
    s
}

/// The scene the comparison of `scene` renders under `cfg` (specular only under
/// [`Component::Specular`]: every material's k_a and k_d 0, no depth cue).
pub fn render_scene(scene: &Scene, cfg: &Config) -> Scene {
    prepared(scene, cfg.component)
}

/// The options of the comparison's render under `shading` of a scene rendered with `opts`:
/// `opts` with that shading and Gouraud's vertex colours unclamped.
pub fn render_options(opts: &RenderOptions, shading: Shading) -> RenderOptions {
    RenderOptions {
        clamp_vertex_colors: ClampVertexColors::Unclamped,
        ..opts.with_shading(shading)
    }
}

/// The buffers the comparison reads from its renders: the colours and primitive ids (each
/// buffer a render fills has the bits of a render of every buffer).
pub const RENDER_OUTPUTS: Outputs = Outputs::EXR;

/// The checks [`analyze`] makes before it renders (the configuration, a light, a specular
/// material), with the same errors: a caller that renders for [`analyze_rendered`] makes them
/// first, so that it reports what [`analyze`] would.
pub fn check(input: &Input, cfg: &Config) -> Result<(), Error> {
    cfg.validate()?;
    check_scene(&input.scene)
}

fn check_scene(scene: &Scene) -> Result<(), Error> {
    if scene.lighting.lights.is_empty() {
        return Err(Error::NoLights);
    }
    if !scene
        .materials
        .iter()
        .any(|m| m.ks.max_element() > 0.0 && m.n > 0.0)
    {
        return Err(Error::NoSpecular);
    }
    Ok(())
}

/// Centroid (pixels) of the covered pixels (`covered`, in index order) within `tie_rel` of
/// `peak`.
fn peak_centroid(lum: &[f32], covered: &[u32], width: usize, peak: f64, tie_rel: f64) -> [f64; 2] {
    let floor = peak - tie_rel * peak.abs();
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for &i in covered {
        let i = i as usize;
        if lum[i] as f64 >= floor {
            sx += (i % width) as f64 + 0.5;
            sy += (i / width) as f64 + 0.5;
            n += 1;
        }
    }
    if n == 0 {
        [f64::NAN, f64::NAN]
    } else {
        [sx / n as f64, sy / n as f64]
    }
}

/// Everything [`compare`] computes, with the per-primitive records and maps.
struct Measured {
    comparison: Comparison,
    triangles: Vec<TriangleRecord>,
    maps: Maps,
    warnings: Vec<String>,
}

/// Render `scene` with Gouraud and with Phong shading and compare the highlights.
fn compare(scene: &Scene, opts: &RenderOptions, cfg: &Config) -> Result<Measured, Error> {
    check_scene(scene)?;
    let s = prepared(scene, cfg.component);
    let render =
        |shading| Renderer::with_outputs(RENDER_OUTPUTS).render(&s, &render_options(opts, shading));
    let phong = render(Shading::Phong)?;
    let gouraud = render(Shading::Gouraud)?;
    compare_rendered(&s, opts, cfg, &phong, &gouraud, Parts::ALL)
}

/// The comparison of `phong` and `gouraud`, the renders of `s` (the prepared scene) with
/// [`render_options`]`(opts, …)` of each shading, filling at least [`RENDER_OUTPUTS`].
fn compare_rendered(
    s: &Scene,
    opts: &RenderOptions,
    cfg: &Config,
    phong: &RenderOutput,
    gouraud: &RenderOutput,
    parts: Parts,
) -> Result<Measured, Error> {
    let n = s.width as usize * s.height as usize;
    for (what, r) in [("Phong", phong), ("Gouraud", gouraud)] {
        let fb = &r.fb;
        if fb.width != s.width || fb.height != s.height || fb.prim.len() != n || fb.color.len() != n
        {
            return Err(Error::NotTheRender {
                what,
                width: s.width,
                height: s.height,
            });
        }
    }
    // Gouraud's vertex colours as rendered, for the predicted maxima.
    let opts = RenderOptions {
        clamp_vertex_colors: ClampVertexColors::Unclamped,
        ..*opts
    };
    let mut warnings = Vec::new();
    let fb = &phong.fb;
    let w = fb.width as usize;
    if gouraud.fb.prim != fb.prim {
        warnings.push(
            "the Gouraud and Phong renders cover different pixels (they should not): \
             per-primitive figures use the Phong render's primitives"
                .into(),
        );
    }
    // One pass over the pixels: each render's luminance at its covered pixels (NaN elsewhere),
    // its covered pixels in index order, its peak (the largest finite luminance) and, over the
    // Phong render's covered pixels, each primitive's brightest pixel under each model. Every
    // finite luminance is at a covered pixel, so each fold sees the values a pass over the whole
    // image sees, in the same order (the same folds and sums, the same bits).
    let np = phong.primitives.len();
    let (prim_p, prim_g) = (&fb.prim[..n], &gouraud.fb.prim[..n]);
    let (color_p, color_g) = (&fb.color[..n], &gouraud.fb.color[..n]);
    let covered_count = |prim: &[u32]| prim.iter().filter(|&&p| p != NO_PRIM).count();
    let mut cov_p: Vec<u32> = Vec::with_capacity(covered_count(prim_p));
    let mut cov_g: Vec<u32> = Vec::with_capacity(covered_count(prim_g));
    let mut lp = vec![f32::NAN; n];
    let mut lg = vec![f32::NAN; n];
    let (mut p_peak, mut g_peak) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut pmax = vec![f64::NEG_INFINITY; np];
    let mut gmax = vec![f64::NEG_INFINITY; np];
    for i in 0..n {
        if prim_g[i] != NO_PRIM {
            let l = luminance(color_g[i]);
            lg[i] = l;
            cov_g.push(i as u32);
            if l.is_finite() {
                g_peak = g_peak.max(l as f64);
            }
        }
        let p = prim_p[i];
        if p != NO_PRIM {
            let l = luminance(color_p[i]);
            lp[i] = l;
            cov_p.push(i as u32);
            if l.is_finite() {
                p_peak = p_peak.max(l as f64);
            }
            let k = p as usize;
            pmax[k] = pmax[k].max(l as f64);
            if lg[i].is_finite() {
                gmax[k] = gmax[k].max(lg[i] as f64);
            }
        }
    }
    if !(p_peak.is_finite() && p_peak > 0.0) {
        return Err(Error::NoHighlight);
    }
    let p_at = peak_centroid(&lp, &cov_p, w, p_peak, cfg.tie_rel);
    let g_at = peak_centroid(&lg, &cov_g, w, g_peak, cfg.tie_rel);
    let half = 0.5 * p_peak;
    // The pixels at or above half the Phong peak under Phong shading, in index order, and those
    // of them where Gouraud is not.
    let in_g = |i: u32| lg[i as usize] as f64 >= half;
    let mut in_p: Vec<u32> = Vec::new();
    let mut lost = 0usize;
    for &i in &cov_p {
        if lp[i as usize] as f64 >= half {
            in_p.push(i);
            lost += !in_g(i) as usize;
        }
    }
    let area_p = in_p.len();
    let area_g = cov_g.iter().filter(|&&i| in_g(i)).count();

    let missed: Vec<f64> = (0..np)
        .map(|k| {
            if pmax[k].is_finite() && gmax[k].is_finite() {
                (pmax[k] - gmax[k]) / p_peak
            } else {
                f64::NAN
            }
        })
        .collect();
    let mut map_missed = Vec::new();
    if parts.maps {
        map_missed = vec![f32::NAN; n];
        for &i in &cov_p {
            map_missed[i as usize] = missed[prim_p[i as usize] as usize] as f32;
        }
    }
    let mut triangles: Vec<TriangleRecord> = (0..np)
        .filter(|_| parts.records)
        .filter(|&k| pmax[k].is_finite() && pmax[k] >= cfg.record_min_rel * p_peak)
        .map(|k| {
            let q = &phong.primitives[k];
            let pred = predict_triangle(s, &opts, phong, q);
            TriangleRecord {
                prim: k as u32,
                instance: q.instance,
                face: q.face,
                corners: q.corners,
                phong_max: pmax[k],
                gouraud_max: gmax[k],
                missed: missed[k],
                highlight_lost: pmax[k] >= half && gmax[k] < half,
                predicted_gouraud_max: pred.map(|p| p.0),
                predicted_phong_max: pred.map(|p| p.1),
                predicted_missed: pred.map(|p| (p.1 - p.0) / p_peak),
            }
        })
        .collect();
    triangles.sort_by(|a, b| b.missed.total_cmp(&a.missed).then(a.prim.cmp(&b.prim)));

    let prediction = predict_for(s, &opts, phong, &in_p, &mut warnings);
    let comparison = Comparison {
        peak_loss: 1.0 - g_peak / p_peak,
        peak_shift_px: ((p_at[0] - g_at[0]).powi(2) + (p_at[1] - g_at[1]).powi(2)).sqrt(),
        area_lost_fraction: if area_p > 0 {
            lost as f64 / area_p as f64
        } else {
            0.0
        },
        phong_peak: p_peak,
        gouraud_peak: g_peak,
        phong_peak_px: p_at,
        gouraud_peak_px: g_at,
        area_phong_px: area_p,
        area_gouraud_px: area_g,
        area_lost_px: lost,
        prediction,
    };
    Ok(Measured {
        comparison,
        triangles,
        maps: if parts.maps {
            Maps {
                width: fb.width,
                height: fb.height,
                phong: lp,
                gouraud: lg,
                missed: map_missed,
            }
        } else {
            Maps::default()
        },
        warnings,
    })
}

/// The closed form for the rendered scene: the vertex normal nearest the mirror normal among
/// the vertices of the primitives that show the Phong highlight (≥ half its peak: the pixels
/// `in_highlight`, in index order), with the first light (warning if there are more: the closed
/// form is for one highlight).
fn predict_for(
    scene: &Scene,
    opts: &RenderOptions,
    out: &RenderOutput,
    in_highlight: &[u32],
    warnings: &mut Vec<String>,
) -> Option<Prediction> {
    let light = scene.lighting.lights.first()?;
    if scene.lighting.lights.len() > 1 {
        warnings.push(format!(
            "{} lights: the prediction uses the first one only",
            scene.lighting.lights.len()
        ));
    }
    if opts.polygon_mode == shadelab_core::PolygonMode::Scanline {
        warnings.push(
            "scanline polygons: the candidate vertices are each polygon's first three".into(),
        );
    }
    let cam = &scene.camera;
    let mut seen: HashSet<(u32, u32)> = HashSet::new();
    let mut normals_cache: Vec<Option<Cow<[Vec3]>>> = vec![None; scene.meshes.len()];
    let mut best: Option<(f64, u32, u32)> = None;
    // A primitive's corners are all in `seen` after its first pixel: its later pixels add none.
    let mut done = vec![false; out.primitives.len()];
    for &i in in_highlight {
        let p = out.fb.prim[i as usize];
        if p == NO_PRIM || std::mem::replace(&mut done[p as usize], true) {
            continue;
        }
        let q = &out.primitives[p as usize];
        for &v in &q.corners {
            if !seen.insert((q.instance, v)) {
                continue;
            }
            let inst = &out.instances[q.instance as usize];
            let mesh = &scene.meshes[inst.mesh];
            let normals = normals_cache[inst.mesh].get_or_insert_with(|| vertex_normals(mesh));
            // The renderer's vertex stage: world position and unit world normal.
            let pw = vertex::world_position(inst, mesh.positions[v as usize]);
            let n = vertex::world_normal(inst, normals[v as usize]);
            let (l, _) = light.l_and_att(pw);
            let Some(hv) = (l + cam.to_viewer(pw)).try_normalize() else {
                continue;
            };
            let delta = (n.dot(hv) as f64).clamp(-1.0, 1.0).acos();
            if best.is_none_or(|(d, _, _)| delta < d) {
                best = Some((delta, q.instance, v));
            }
        }
    }
    let (delta, instance, vertex) = best?;
    let inst = &out.instances[instance as usize];
    let shininess = scene.materials[inst.material].n as f64;
    let directional = matches!(light.kind, LightKind::Directional { .. });
    let exact = directional
        && cam.is_orthographic()
        && match scene.lighting.specular {
            shadelab_core::Specular::BlinnPhong => true,
            shadelab_core::Specular::Phong => match light.kind {
                LightKind::Directional { to_light } => {
                    to_light.distance(-cam.forward()) <= L_EQUALS_V_TOL
                }
                LightKind::Point { .. } => false,
            },
        };
    Some(Prediction {
        delta_deg: delta.to_degrees(),
        shininess,
        predicted_loss: predicted_loss(scene.lighting.specular, delta, shininess),
        formula: predict::formula(scene.lighting.specular),
        exact,
        nearest_vertex: [instance, vertex],
    })
}

/// Light and view directions this close (as unit vectors) count as equal for the exactness of
/// the Phong closed form: f32 rounding of a normalised direction.
const L_EQUALS_V_TOL: f32 = 1e-5;

/// Compare Gouraud and Phong highlights on `input.scene` (and run the sweep if configured).
pub fn analyze(input: &Input, cfg: &Config) -> Result<Report, Error> {
    cfg.validate()?;
    let m = compare(&input.scene, &input.options, cfg)?;
    finish(input, cfg, m)
}

/// [`analyze`] on renders made by the caller: `phong` and `gouraud` are the renders of
/// [`render_scene`]`(&input.scene, cfg)` with [`render_options`]`(&input.options, …)` under
/// Phong and Gouraud shading, filling at least [`RENDER_OUTPUTS`]. Renders of that scene and
/// those options have the bits of the analyzer's own (however the caller's renderer kept its
/// buffers), so the report has the bits [`analyze`] gives; the caller makes [`check`] first
/// (as [`analyze`] does before it renders) to report the same errors. A render of another size
/// or without the colour buffer is [`Error::NotTheRender`].
pub fn analyze_rendered(
    input: &Input,
    cfg: &Config,
    phong: &RenderOutput,
    gouraud: &RenderOutput,
) -> Result<Report, Error> {
    analyze_rendered_parts(input, cfg, phong, gouraud, Parts::ALL)
}

/// The parts of a [`Report`] [`analyze_rendered_parts`] makes besides its figures (every scalar
/// field, the comparison and the warnings, which it always makes, with the bits [`analyze`]
/// gives).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parts {
    /// The per-primitive records ([`Report::triangles`], with their predicted maxima, which
    /// search each record's triangle); without them the list is empty.
    pub records: bool,
    /// The image-sized maps ([`Report::maps`]); without them [`Maps::default`].
    pub maps: bool,
}

impl Parts {
    /// Everything: the report [`analyze`] gives.
    pub const ALL: Self = Self {
        records: true,
        maps: true,
    };
    /// The figures only: for a caller that reads the report's scalar fields and its comparison
    /// (the explorer's summary, which leaves out every list and the maps).
    pub const FIGURES: Self = Self {
        records: false,
        maps: false,
    };
}

/// [`analyze_rendered`] making only `parts` of the report besides its figures, which have the
/// bits [`analyze`] gives whatever `parts` are.
pub fn analyze_rendered_parts(
    input: &Input,
    cfg: &Config,
    phong: &RenderOutput,
    gouraud: &RenderOutput,
    parts: Parts,
) -> Result<Report, Error> {
    check(input, cfg)?;
    let s = prepared(&input.scene, cfg.component);
    let m = compare_rendered(&s, &input.options, cfg, phong, gouraud, parts)?;
    finish(input, cfg, m)
}

/// The report of the comparison `m` of `input` (the sweep run if configured).
fn finish(input: &Input, cfg: &Config, m: Measured) -> Result<Report, Error> {
    let mut warnings = m.warnings;
    if let Some(inside) = input.scene.camera_inside(input.options.max_instances) {
        warnings.push(inside.warning());
    }
    let sweep = match &cfg.sweep {
        Some(s) => sweep::run(s, input.options.threads)?,
        None => Vec::new(),
    };
    let sweep_worst_relative_error = sweep::worst_relative_error(&sweep);
    if m.comparison.phong_peak > 1.0 {
        warnings.push(format!(
            "the Phong peak {:.3} exceeds 1: an 8-bit display clamps both images, which hides \
             part of the loss measured here on HDR values",
            m.comparison.phong_peak
        ));
    }
    Ok(Report {
        peak_loss: m.comparison.peak_loss,
        peak_shift_px: m.comparison.peak_shift_px,
        area_lost_fraction: m.comparison.area_lost_fraction,
        component: cfg.component,
        comparison: m.comparison,
        triangles: m.triangles,
        sweep,
        sweep_worst_relative_error,
        maps: m.maps,
        warnings,
    })
}

/// Compare one scene without the sweep or records (used by the sweep).
pub fn compare_scene(
    scene: &Scene,
    opts: &RenderOptions,
    cfg: &Config,
) -> Result<Comparison, Error> {
    compare(scene, opts, cfg).map(|m| m.comparison)
}
