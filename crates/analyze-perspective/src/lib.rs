//! Perspective distortion: what affine (screen-linear, GL `noperspective`) interpolation gets
//! wrong against perspective-correct interpolation, per pixel and per triangle.
//!
//! The scene is rendered four times: {Gouraud, Phong} × {perspective-correct, affine}. Compared
//! per pixel: the Gouraud intensity, the Phong lighting, the Phong interpolated normal (evaluated
//! here with the renderer's weights, since the framebuffer does not store normals), and an
//! attribute linear in object space (the mesh's `scalars`, rendered into `fb.scalar`; a mesh
//! without scalars gets each vertex's eye depth, normalised to [0, 1] over the mesh).
//! Per triangle: its depth ratio ρ = max w / min w over its vertices and its largest attribute
//! error, normalised by the attribute's range over the triangle, beside the closed form
//! (√ρ − 1)/(√ρ + 1) (docs/model.md §4), which bounds it and is reached on an edge running from
//! the nearest to the farthest vertex with the attribute going 0→1 along it.
//!
//! Invariant: the four renders share geometry, so coverage and primitive ids are identical; a pixel
//! is compared only where both interpolations saw the same primitive.

pub mod fixture;

pub use fixture::{QuadView, closed_form, receding_quad};

use glam::{DVec3, Vec4};
use serde::Serialize;
use shadelab_core::buffers::luminance;
use shadelab_core::raster::{self, Viewport};
use shadelab_core::vertex::{self, vertex_normals};
use shadelab_core::{
    Interpolation, NO_PRIM, Outputs, Projection, RenderError, RenderOptions, RenderOutput,
    Renderer, Scene, Shading,
};
use thiserror::Error;

/// A triangle's normalised error may exceed the closed form by this much before it counts as a
/// violation: f32 interpolation in the renderer (~1e-6) and vertex snapping to 1/256 px, which
/// moves the affine weights by up to ~1/256 px over the triangle's extent.
pub const BOUND_TOL: f64 = 2e-3;

/// What is measured.
#[derive(Clone, Debug)]
pub struct Input {
    /// Display name.
    pub name: String,
    /// The scene; its shading and interpolation options are overridden by the four renders.
    pub scene: Scene,
    /// How the scene is rendered (shading, interpolation, threads, limits).
    pub options: RenderOptions,
}

/// How to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Per-triangle records kept in the report (the worst by normalised error first).
    pub max_triangle_records: usize,
    /// Logarithmic ρ bins of the error-against-ρ table.
    pub rho_bins: usize,
}

impl Config {
    /// Up to 10 000 triangle records and 12 ρ bins.
    pub const DEFAULT: Self = Self {
        max_triangle_records: 10_000,
        rho_bins: 12,
    };
}

impl Default for Config {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why the analysis cannot run.
#[derive(Debug, Error)]
pub enum Error {
    /// A render failed.
    #[error("rendering {what}: {source}")]
    Render {
        /// which render
        what: &'static str,
        /// why
        source: RenderError,
    },
    /// A render handed to [`analyze_renders`] is not of the prepared scene's image size or lacks
    /// a buffer the analysis reads.
    #[error(
        "the {what} render handed in is not of the {width}×{height} image or lacks a buffer the \
         analysis reads"
    )]
    NotTheRender {
        /// which render
        what: &'static str,
        /// width
        width: u32,
        /// height
        height: u32,
    },
    /// Nothing covers a pixel.
    #[error("the scene covers no pixel of the {width}×{height} image: nothing to compare")]
    NothingVisible {
        /// width
        width: u32,
        /// height
        height: u32,
    },
}

/// Summary of one difference map.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MapSummary {
    /// Largest absolute difference.
    pub max: f64,
    /// Mean absolute difference over the compared pixels.
    pub mean: f64,
    /// Pixels compared.
    pub pixels: usize,
}

/// One triangle (or scanline polygon) of the render.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TriangleRecord {
    /// Index into the render's primitive table.
    pub primitive: u32,
    /// Instance it belongs to.
    pub instance: u32,
    /// Mesh face it came from.
    pub face: u32,
    /// Depth ratio ρ = max w / min w of its vertices.
    pub rho: f64,
    /// Range (max − min) of the attribute over its vertices.
    pub attribute_range: f64,
    /// Pixels of it compared.
    pub pixels: usize,
    /// Largest |affine − perspective| attribute difference on it.
    pub max_error: f64,
    /// `max_error / attribute_range` (0 when the range is 0).
    pub normalized_error: f64,
    /// (√ρ − 1)/(√ρ + 1).
    pub closed_form: f64,
}

/// Error against ρ over a bin of triangles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RhoBin {
    /// Lower edge of ρ.
    pub rho_lo: f64,
    /// Upper edge of ρ.
    pub rho_hi: f64,
    /// Triangles in the bin.
    pub triangles: usize,
    /// Largest normalised error in the bin.
    pub max_normalized_error: f64,
    /// The closed form at the bin's upper edge (the bound for the bin).
    pub closed_form_hi: f64,
}

/// Per-pixel maps (not serialised: large). NaN where not compared.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Maps {
    /// |affine − perspective| attribute.
    pub attribute: Vec<f32>,
    /// |affine − perspective| Gouraud luminance.
    pub gouraud: Vec<f32>,
    /// |affine − perspective| Phong luminance.
    pub phong: Vec<f32>,
    /// Angle between the affine and the perspective interpolated normal, degrees.
    pub normal_deg: Vec<f32>,
}

/// The perspective-distortion report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The input.
    pub input: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Camera projection.
    pub projection: String,
    /// Where the attribute comes from.
    pub attribute: String,
    /// Largest |affine − perspective| attribute difference over the image.
    pub max_error: f64,
    /// Mean |affine − perspective| attribute difference over the compared pixels.
    pub mean_error: f64,
    /// Largest depth ratio ρ of a drawn triangle.
    pub max_rho: f64,
    /// (√ρ − 1)/(√ρ + 1) at `max_rho`.
    pub closed_form_at_max_rho: f64,
    /// Largest normalised triangle error (error / attribute range over the triangle).
    pub max_normalized_error: f64,
    /// Triangles whose normalised error exceeds the closed form by more than [`BOUND_TOL`].
    pub bound_violations: usize,
    /// The attribute map summary (same figures as `max_error`, `mean_error`).
    pub attribute_map: MapSummary,
    /// Gouraud intensity (luminance) difference.
    pub gouraud_intensity: MapSummary,
    /// Phong lighting (luminance) difference.
    pub phong_lighting: MapSummary,
    /// Phong interpolated-normal angle difference, degrees (triangles only).
    pub phong_normal_deg: MapSummary,
    /// Error against ρ.
    pub by_rho: Vec<RhoBin>,
    /// Triangles drawn (with pixels compared).
    pub triangles_total: usize,
    /// Per-triangle records, worst normalised error first (at most `max_triangle_records`).
    pub triangles: Vec<TriangleRecord>,
    /// Problems that did not stop the analysis.
    pub warnings: Vec<String>,
    /// Per-pixel maps for plots.
    #[serde(skip)]
    pub maps: Maps,
}

/// One of the four renders the analysis compares: {Gouraud, Phong} × {perspective-correct,
/// affine}, each of the prepared scene ([`prepare`]) under the input's options with its shading
/// and interpolation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// Gouraud, perspective-correct: the attribute, the Gouraud colours, the primitive table.
    GouraudPerspective,
    /// Gouraud, affine.
    GouraudAffine,
    /// Phong, perspective-correct: read for its colours and primitive ids only.
    PhongPerspective,
    /// Phong, affine.
    PhongAffine,
}

impl Variant {
    /// The four, in the order [`analyze_renders`] takes them (and [`analyze`] renders them).
    pub const ALL: [Variant; 4] = [
        Variant::GouraudPerspective,
        Variant::GouraudAffine,
        Variant::PhongPerspective,
        Variant::PhongAffine,
    ];

    /// Its shading model.
    pub fn shading(self) -> Shading {
        match self {
            Variant::GouraudPerspective | Variant::GouraudAffine => Shading::Gouraud,
            Variant::PhongPerspective | Variant::PhongAffine => Shading::Phong,
        }
    }

    /// Its interpolation.
    pub fn interpolation(self) -> Interpolation {
        match self {
            Variant::GouraudPerspective | Variant::PhongPerspective => Interpolation::Perspective,
            Variant::GouraudAffine | Variant::PhongAffine => Interpolation::Affine,
        }
    }

    /// The render options of this variant for an input rendered with `options`.
    pub fn options(self, options: &RenderOptions) -> RenderOptions {
        RenderOptions {
            shading: self.shading(),
            interpolation: self.interpolation(),
            ..*options
        }
    }

    /// The buffers the analysis reads from this render: the Gouraud renders give the attribute
    /// (the scalar buffer, an auxiliary one) and the Gouraud colours; the Phong renders are read
    /// for their colours and primitive ids only. Each buffer a render fills has the bits of a
    /// render of every buffer.
    pub fn outputs(self) -> Outputs {
        match self.shading() {
            Shading::Phong => Outputs::EXR,
            _ => Outputs::ALL,
        }
    }

    /// Its name, as [`Error::Render`] gives it.
    pub fn what(self) -> &'static str {
        match self {
            Variant::GouraudPerspective => "Gouraud, perspective-correct",
            Variant::GouraudAffine => "Gouraud, affine",
            Variant::PhongPerspective => "Phong, perspective-correct",
            Variant::PhongAffine => "Phong, affine",
        }
    }

    /// Whether `out` has the size of `scene`'s image and the buffers [`Variant::outputs`] names.
    fn fits(self, out: &RenderOutput, scene: &Scene) -> bool {
        let n = scene.width as usize * scene.height as usize;
        let fb = &out.fb;
        fb.width == scene.width
            && fb.height == scene.height
            && fb.prim.len() == n
            && fb.color.len() == n
            && (!self.outputs().aux || fb.scalar.len() == n)
    }
}

/// The render of `variant` that the analysis of a scene rendered with `opts` makes of its
/// prepared scene `scene` ([`Prepared::scene`]), filling [`Variant::outputs`].
pub fn render_variant(
    scene: &Scene,
    opts: &RenderOptions,
    variant: Variant,
) -> Result<RenderOutput, Error> {
    Renderer::with_outputs(variant.outputs())
        .render(scene, &variant.options(opts))
        .map_err(|source| Error::Render {
            what: variant.what(),
            source,
        })
}

/// Give every mesh without scalars the eye depth of its vertices (under its first instance),
/// normalised to [0, 1]. Returns a description of the attribute.
fn ensure_attribute(scene: &mut Scene, max_instances: usize, warnings: &mut Vec<String>) -> String {
    let instances = scene.graph.instances(max_instances).unwrap_or_default();
    let mut generated = 0;
    for (mi, mesh) in scene.meshes.iter_mut().enumerate() {
        if !mesh.scalars.is_empty() {
            continue;
        }
        let Some(inst) = instances.iter().find(|i| i.mesh == mi) else {
            continue;
        };
        let depth: Vec<f32> = mesh
            .positions
            .iter()
            .map(|&p| scene.camera.eye_depth(vertex::world_position(inst, p)))
            .collect();
        let lo = depth.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = depth.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let span = hi - lo;
        if span <= 0.0 {
            warnings.push(format!(
                "mesh {mi} has no scalars and constant eye depth: its attribute is constant 0"
            ));
        }
        mesh.scalars = depth
            .iter()
            .map(|&d| if span > 0.0 { (d - lo) / span } else { 0.0 })
            .collect();
        generated += 1;
    }
    match (generated, scene.meshes.len()) {
        (0, _) => "mesh scalars".into(),
        (g, n) if g == n => "eye depth of each vertex, normalised to [0, 1] over its mesh (the \
                             mesh has no scalars; linear in object space)"
            .into(),
        (g, n) => format!(
            "mesh scalars; {g} of {n} meshes have none and use their vertices' eye depth, \
             normalised to [0, 1]"
        ),
    }
}

/// The running figures of a [`MapSummary`]: those `shadelab_core::stats::summarize` keeps of
/// the finite values (their count, sum and largest), added in the same order with the same
/// operations (so the same bits; the largest by [`larger`], the maps' values being never −0),
/// without its sum of squares and smallest value, which the summary does not report.
#[derive(Clone, Copy, Debug)]
struct Sums {
    n: usize,
    sum: f64,
    hi: f64,
}

impl Sums {
    const EMPTY: Self = Self {
        n: 0,
        sum: 0.0,
        hi: f64::NEG_INFINITY,
    };

    /// Add `x` if it is finite.
    #[inline(always)]
    fn add(&mut self, x: f32) {
        let x = x as f64;
        debug_assert!(
            x.is_nan() || x.is_sign_positive(),
            "a map value is never negative or −0"
        );
        if x.is_finite() {
            self.n += 1;
            self.sum += x;
            self.hi = larger(self.hi, x);
        }
    }

    /// [`Sums::add`] each of `xs` in order.
    #[inline(always)]
    fn add_all(&mut self, xs: &[f32]) {
        for &x in xs {
            self.add(x);
        }
    }

    /// The summary (zeros for no value, as `summarize` gives).
    fn summary(self) -> MapSummary {
        if self.n == 0 {
            return MapSummary::default();
        }
        MapSummary {
            max: self.hi,
            mean: self.sum / self.n as f64,
            pixels: self.n,
        }
    }
}

/// Relative width allowed, either way, around the series value of [`degrees_of_atan2`] for the
/// degrees the library's `atan2` and `to_degrees` give: 2^-40. The series and its f64 evaluation
/// are within 2^-49 of the true angle (see there); the library's `atan2` is documented within an
/// ulp or two (2^-52 relative), so this allows it hundreds of times that error, and it still
/// leaves a f32 rounding boundary inside the interval (where `atan2` itself is called) at only
/// about one pixel in 30 000.
const ATAN2_MARGIN: f64 = 1.0 / (1u64 << 40) as f64;

/// Largest `y / x` [`degrees_of_atan2`] evaluates by its series: 1/16, where the series' terms
/// up to t¹¹ leave an error below t¹³/13 < 2^-51.7 t.
const ATAN2_SERIES_MAX: f64 = 1.0 / 16.0;

/// `y.atan2(x).to_degrees() as f32`, bit for bit, calling `atan2` only when a cheaper evaluation
/// cannot decide the f32: for `+0 ≤ y ≤ x / 16` the angle is the series
/// t − t³/3 + t⁵/5 − t⁷/7 + t⁹/9 − t¹¹/11 of t = y / x. That value is within 2^-49 of the true
/// angle (t's rounding 2^-53, the series' remainder 2^-51.7, the evaluation a few 2^-53 on a
/// term at most t/768, the degrees' rounding 2^-52), and the library's `atan2` and `to_degrees`
/// give a value within the same of it; so both lie within [`ATAN2_MARGIN`] of the series' degrees
/// d. The f32 rounding is monotone, so when d·(1 − margin) and d·(1 + margin) round to the same
/// f32, every value between them does, and that is the f32 of the library's angle too.
/// (With x = +∞ the series gives +0, atan2's value; y = x = +∞ gives NaN bounds, which differ.)
/// Elsewhere, and when they differ, it is that expression itself.
#[inline]
fn degrees_of_atan2(y: f64, x: f64) -> f32 {
    if x > 0.0 && y.is_sign_positive() && y <= x * ATAN2_SERIES_MAX {
        let t = y / x;
        let t2 = t * t;
        let tail = -1.0 / 3.0
            + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0 + t2 * (-1.0 / 11.0))));
        let d = (t + t * t2 * tail) * (180.0f64 / std::f64::consts::PI);
        let (lo, hi) = (
            (d * (1.0 - ATAN2_MARGIN)) as f32,
            (d * (1.0 + ATAN2_MARGIN)) as f32,
        );
        if lo == hi {
            return lo;
        }
    }
    y.atan2(x).to_degrees() as f32
}

/// The angle (degrees, as the normal map stores it) between the normals the weights `wa`
/// (affine) and `wp` (perspective-correct) interpolate from the triangle's vertex normals, or
/// `None` if either is zero. It is atan2(|a × b|, a · b), not acos: the two normals are nearly
/// parallel, where acos turns f64 rounding of the dot product into ~1e-6°.
#[inline(always)]
fn normal_angle(g: &TriGeom, wa: [f32; 3], wp: [f32; 3]) -> Option<f32> {
    let (mut na, mut np) = (DVec3::ZERO, DVec3::ZERO);
    for k in 0..3 {
        na += wa[k] as f64 * g.n[k];
        np += wp[k] as f64 * g.n[k];
    }
    (na != DVec3::ZERO && np != DVec3::ZERO)
        .then(|| degrees_of_atan2(na.cross(np).length(), na.dot(np)))
}

/// `hi.max(x)` for `hi` not NaN and `x` not −0 nor negative (a map value: an absolute
/// difference or an angle, never −0): the larger by `>`, which is what `f64::max` gives there
/// (NaN `x` leaves `hi`; an equal `x` has `hi`'s bits, zeros being +0), in one comparison.
#[inline(always)]
fn larger(hi: f64, x: f64) -> f64 {
    if x > hi { x } else { hi }
}

/// Per-primitive data for the normal map: clip-space corners and unit world normals, as the
/// renderer's vertex stage gives them.
struct TriGeom {
    clip: [Vec4; 3],
    n: [DVec3; 3],
}

/// The scene the analysis renders: the input's, with the attribute on every mesh that has no
/// scalars (`ensure_attribute`), the attribute's description and the warnings of that step.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The scene of the four renders.
    pub scene: Scene,
    attribute: String,
    warnings: Vec<String>,
}

/// The scene `input`'s analysis renders (see [`Prepared`]). A caller that renders it with
/// `input.options` for its own use can hand that render to [`analyze_prepared`], which then
/// makes one render fewer.
pub fn prepare(input: &Input) -> Prepared {
    let mut warnings = Vec::new();
    let mut scene = input.scene.clone();
    let attribute = ensure_attribute(&mut scene, input.options.max_instances, &mut warnings);
    Prepared {
        scene,
        attribute,
        warnings,
    }
}

/// Measure `input` (see the crate docs).
pub fn analyze(input: &Input, config: &Config) -> Result<Report, Error> {
    analyze_prepared(input, config, &prepare(input), None)
}

/// [`analyze`] with the scene already prepared (`prepared`, from [`prepare`] of this `input`)
/// and, optionally, `given`: a render of `prepared.scene` with `input.options` that fills the
/// colour and auxiliary buffers. When `input.options` are one of the four renders' (Gouraud or
/// Phong shading), `given` stands in for that render; it is the same render, so the report has
/// the bits [`analyze`] gives. A `given` of other options, another size or lacking those buffers
/// is not used.
pub fn analyze_prepared(
    input: &Input,
    config: &Config,
    prepared: &Prepared,
    given: Option<&RenderOutput>,
) -> Result<Report, Error> {
    let opts = &input.options;
    let scene = &prepared.scene;
    // The colour and auxiliary buffers of the image's size (what a Gouraud variant fills).
    let given = given.filter(|g| {
        matches!(opts.shading, Shading::Gouraud | Shading::Phong)
            && Variant::GouraudPerspective.fits(g, scene)
    });
    // A render of each variant: `given` when it is that render, else the analyzer's own, made
    // in the order of `Variant::ALL` (the first that fails is the error).
    let mut own: [Option<RenderOutput>; 4] = Default::default();
    for (k, v) in Variant::ALL.into_iter().enumerate() {
        if given.is_none() || v.options(opts) != *opts {
            own[k] = Some(render_variant(scene, opts, v)?);
        }
    }
    let pick = |k: usize| own[k].as_ref().or(given).expect("rendered or given");
    analyze_renders(
        input,
        config,
        prepared,
        [pick(0), pick(1), pick(2), pick(3)],
    )
}

/// [`analyze`] on renders made by the caller: `renders[k]` is the render of
/// `Variant::ALL[k]` of `prepared.scene` (from [`prepare`] of this `input`) with
/// [`Variant::options`]`(&input.options)`, filling at least [`Variant::outputs`] (what
/// [`render_variant`] makes). Renders of those options have the bits of the analyzer's own
/// (however the caller's renderer kept its buffers), so the report has the bits [`analyze`]
/// gives: a caller that renders the variants into buffers it keeps between analyses (the
/// explorer) saves their allocation, or hands in its own frame for the variant its view is
/// (see [`analyze_prepared`]). A render of another size or without those buffers is
/// [`Error::NotTheRender`].
pub fn analyze_renders(
    input: &Input,
    config: &Config,
    prepared: &Prepared,
    renders: [&RenderOutput; 4],
) -> Result<Report, Error> {
    let opts = &input.options;
    let scene = &prepared.scene;
    let mut warnings = prepared.warnings.clone();
    let attribute = prepared.attribute.clone();
    let (w, h) = (scene.width, scene.height);
    if let Some(inside) = scene.camera_inside(opts.max_instances) {
        warnings.push(inside.warning());
    }
    for (v, r) in Variant::ALL.into_iter().zip(renders) {
        if !v.fits(r, scene) {
            return Err(Error::NotTheRender {
                what: v.what(),
                width: w,
                height: h,
            });
        }
    }
    let [gp, ga, pp, pa] = renders;
    let n_pix = gp.fb.prim.len();
    if !gp.fb.prim.iter().any(|&p| p != NO_PRIM) {
        return Err(Error::NothingVisible {
            width: w,
            height: h,
        });
    }

    // Per primitive: depth ratio, attribute range, and geometry for the normal map.
    let clip_from_world = scene.camera.clip_from_world(w, h);
    let vp = Viewport {
        width: w,
        height: h,
    };
    let normals: Vec<_> = scene.meshes.iter().map(vertex_normals).collect();
    let mut behind_eye = 0usize;
    let mut polygons = 0usize;
    let prim_info: Vec<(f64, f64, Option<TriGeom>)> = gp
        .primitives
        .iter()
        .map(|pr| {
            let inst = &gp.instances[pr.instance as usize];
            let mesh = &scene.meshes[inst.mesh];
            let verts: &[u32] = if pr.polygon {
                mesh.face(pr.face as usize)
            } else {
                &pr.corners
            };
            // Over the vertices in order: the folds of w (the clip-space depth) and of the
            // attribute, and the first three clip-space positions (a triangle's corners).
            let mut clip3 = [Vec4::ZERO; 3];
            let (mut wmin, mut wmax) = (f64::INFINITY, f64::NEG_INFINITY);
            let (mut smax, mut smin) = (f64::NEG_INFINITY, f64::INFINITY);
            for (k, &v) in verts.iter().enumerate() {
                let world = vertex::world_position(inst, mesh.positions[v as usize]);
                let clip = clip_from_world * world.extend(1.0);
                if k < 3 {
                    clip3[k] = clip;
                }
                let cw = clip.w as f64;
                (wmin, wmax) = (wmin.min(cw), wmax.max(cw));
                let sc = mesh.scalars[v as usize] as f64;
                (smax, smin) = (smax.max(sc), smin.min(sc));
            }
            let rho = if wmin > 0.0 {
                wmax / wmin
            } else {
                f64::INFINITY
            };
            let range = smax - smin;
            if wmin <= 0.0 {
                behind_eye += 1;
            }
            let geom = if pr.polygon {
                polygons += 1;
                None
            } else {
                let normals = &normals[inst.mesh];
                Some(TriGeom {
                    clip: clip3,
                    n: [0, 1, 2]
                        .map(|k| vertex::world_normal(inst, normals[verts[k] as usize]).as_dvec3()),
                })
            };
            (rho, range, geom)
        })
        .collect();
    if behind_eye > 0 {
        warnings.push(format!(
            "{behind_eye} primitives have a vertex at or behind the eye plane: their depth ratio \
             is undefined and they are left out of the per-triangle figures"
        ));
    }
    if polygons > 0 {
        warnings.push(format!(
            "{polygons} primitives are scanline polygons: the normal map covers triangles only"
        ));
    }

    // Per pixel, row by row (a pixel's index is `y * w + x`).
    let mut maps = Maps {
        attribute: vec![f32::NAN; n_pix],
        gouraud: vec![f32::NAN; n_pix],
        phong: vec![f32::NAN; n_pix],
        normal_deg: vec![f32::NAN; n_pix],
    };
    // Each map's summary, added up over the pixels compared in index order: every finite value
    // of the maps is at one of them, so it sees the finite values a summary over the whole map
    // sees, in the same order (the same sums, the same bits).
    let [
        mut sum_attribute,
        mut sum_gouraud,
        mut sum_phong,
        mut sum_normal,
    ] = [Sums::EMPTY; 4];
    let mut per_prim: Vec<(usize, f64)> = vec![(0, 0.0); gp.primitives.len()];
    // Each primitive's set-up pieces under affine and perspective interpolation, made at its
    // first pixel: the renderer's weights at a pixel are those of the first piece whose span
    // holds it (`raster::weights_at_pixel`, which sets the triangle up again at every call).
    let mut pieces: Vec<Option<[Vec<raster::TriSetup>; 2]>> = vec![None; gp.primitives.len()];
    // A run's weights under each interpolation (`[interpolation][vertex][pixel of the run]`)
    // and whether a piece holds the pixel (the first `end - x` entries of each are the run's).
    let wu = w as usize;
    let mut run_w = [(); 2].map(|()| [(); 3].map(|()| vec![0f32; wu]));
    let mut run_has = [vec![false; wu], vec![false; wu]];
    let mut spans: [Vec<Option<(u32, u32)>>; 2] = Default::default();
    let mut mismatched = 0usize;
    let Maps {
        attribute: map_attribute,
        gouraud: map_gouraud,
        phong: map_phong,
        normal_deg: map_normal,
    } = &mut maps;
    for y in 0..h {
        let row = y as usize * wu..(y as usize + 1) * wu;
        let prim_gp = &gp.fb.prim[row.clone()];
        let prim_ga = &ga.fb.prim[row.clone()];
        let prim_pp = &pp.fb.prim[row.clone()];
        let prim_pa = &pa.fb.prim[row.clone()];
        let (scalar_gp, scalar_ga) = (&gp.fb.scalar[row.clone()], &ga.fb.scalar[row.clone()]);
        let (color_gp, color_ga) = (&gp.fb.color[row.clone()], &ga.fb.color[row.clone()]);
        let (color_pp, color_pa) = (&pp.fb.color[row.clone()], &pa.fb.color[row.clone()]);
        let row_attribute = &mut map_attribute[row.clone()];
        let row_gouraud = &mut map_gouraud[row.clone()];
        let row_phong = &mut map_phong[row.clone()];
        let row_normal = &mut map_normal[row.clone()];
        let mut x = 0usize;
        while x < wu {
            let pid = prim_gp[x];
            // The run of pixels of `pid` on this row: `x..end`.
            let mut end = x + 1;
            while end < wu && prim_gp[end] == pid {
                end += 1;
            }
            if pid == NO_PRIM {
                x = end;
                continue;
            }
            let (rho, _, geom) = &prim_info[pid as usize];
            let n = end - x;
            let (prim_ga, prim_pp, prim_pa) =
                (&prim_ga[x..end], &prim_pp[x..end], &prim_pa[x..end]);
            // Whether every pixel of the run saw its primitive in the four renders.
            let same = prim_ga
                .iter()
                .chain(prim_pp)
                .chain(prim_pa)
                .all(|&p| p == pid);
            // The weights the renderer gives the run's pixels under each interpolation: those of
            // the first piece whose span holds the pixel, as `TriSetup::weights_row` evaluates
            // them (the renderer's own evaluation, the bits of `weights_at`). When one piece holds
            // the whole run under both and the run is compared, its planes are evaluated pixel by
            // pixel instead (`TriSetup::weights_plane_row`, the same bits).
            let mut planes = None;
            if let Some(g) = geom {
                let sets = pieces[pid as usize].get_or_insert_with(|| {
                    [Interpolation::Affine, Interpolation::Perspective].map(|interp| {
                        let mut v = Vec::new();
                        raster::setup_triangle(g.clip, vp, interp, |s| v.push(s));
                        v
                    })
                });
                let (x0, x1) = (x as u32, end as u32);
                for (set, spans) in sets.iter().zip(&mut spans) {
                    spans.clear();
                    spans.extend(
                        set.iter()
                            .map(|s| (s.y0..=s.y1).contains(&y).then(|| s.span(y)).flatten()),
                    );
                }
                // The run in stretches of one piece (or none): at column `px` the first piece
                // whose span holds it, until its span ends or an earlier piece's begins.
                let stretch = |spans: &[Option<(u32, u32)>], px: u32| {
                    let (mut piece, mut next) = (None, x1);
                    for (k, sp) in spans.iter().enumerate() {
                        let Some((a, b)) = *sp else { continue };
                        if a <= px && px <= b {
                            piece = Some(k);
                            next = next.min(b + 1);
                            break;
                        }
                        if a > px {
                            next = next.min(a);
                        }
                    }
                    (piece, next)
                };
                let whole = |spans: &[Option<(u32, u32)>]| match stretch(spans, x0) {
                    (Some(k), next) if next == x1 => Some(k),
                    _ => None,
                };
                if same && let (Some(ka), Some(kp)) = (whole(&spans[0]), whole(&spans[1])) {
                    planes = Some((
                        g,
                        sets[0][ka].weights_plane_row(x0, y),
                        sets[1][kp].weights_plane_row(x0, y),
                    ));
                } else {
                    for (((set, spans), ws), has) in
                        sets.iter().zip(&spans).zip(&mut run_w).zip(&mut run_has)
                    {
                        let mut px = x0;
                        while px < x1 {
                            let (piece, next) = stretch(spans, px);
                            let (t, e) = ((px - x0) as usize, (next - x0) as usize);
                            if let Some(k) = piece {
                                let [w0, w1, w2] = ws;
                                set[k].weights_row(
                                    px,
                                    y,
                                    [&mut w0[t..e], &mut w1[t..e], &mut w2[t..e]],
                                );
                            }
                            has[t..e].fill(piece.is_some());
                            px = next;
                        }
                    }
                }
            }
            let (scalar_gp, scalar_ga) = (&scalar_gp[x..end], &scalar_ga[x..end]);
            let (color_gp, color_ga) = (&color_gp[x..end], &color_ga[x..end]);
            let (color_pp, color_pa) = (&color_pp[x..end], &color_pa[x..end]);
            let row_attribute = &mut row_attribute[x..end];
            let row_gouraud = &mut row_gouraud[x..end];
            let row_phong = &mut row_phong[x..end];
            let row_normal = &mut row_normal[x..end];
            // The primitive's pixel count and largest attribute error, added up over the run.
            let (mut count, mut max_error) = per_prim[pid as usize];
            let normal_weights = |t: usize| {
                geom.as_ref()
                    .filter(|_| run_has[0][t] && run_has[1][t])
                    .map(|g| {
                        (
                            g,
                            [0, 1, 2].map(|k| run_w[0][k][t]),
                            [0, 1, 2].map(|k| run_w[1][k][t]),
                        )
                    })
            };
            if same {
                // Every pixel of the run is compared: each map's run in its own loop, then its
                // sums in pixel order (the order of the per-pixel loop below).
                for (d, (a, b)) in row_attribute
                    .iter_mut()
                    .zip(scalar_ga.iter().zip(scalar_gp))
                {
                    *d = (a - b).abs();
                }
                for (d, (a, b)) in row_gouraud.iter_mut().zip(color_ga.iter().zip(color_gp)) {
                    *d = (luminance(*a) - luminance(*b)).abs();
                }
                for (d, (a, b)) in row_phong.iter_mut().zip(color_pa.iter().zip(color_pp)) {
                    *d = (luminance(*a) - luminance(*b)).abs();
                }
                sum_attribute.add_all(row_attribute);
                sum_gouraud.add_all(row_gouraud);
                sum_phong.add_all(row_phong);
                count += n;
                for &da in row_attribute.iter() {
                    max_error = larger(max_error, da as f64);
                }
                if let Some((g, ra, rp)) = &planes {
                    for (t, d) in row_normal.iter_mut().enumerate() {
                        if let Some(v) = normal_angle(g, ra.at(t), rp.at(t)) {
                            *d = v;
                        }
                    }
                } else if let Some(g) = geom {
                    let [[a0, a1, a2], [p0, p1, p2]] = &run_w;
                    let (a0, a1, a2) = (&a0[..n], &a1[..n], &a2[..n]);
                    let (p0, p1, p2) = (&p0[..n], &p1[..n], &p2[..n]);
                    let (has_a, has_p) = (&run_has[0][..n], &run_has[1][..n]);
                    let row_normal = &mut row_normal[..n];
                    for t in 0..n {
                        if has_a[t]
                            && has_p[t]
                            && let Some(d) =
                                normal_angle(g, [a0[t], a1[t], a2[t]], [p0[t], p1[t], p2[t]])
                        {
                            row_normal[t] = d;
                        }
                    }
                }
                sum_normal.add_all(row_normal);
            } else {
                for t in 0..n {
                    if prim_ga[t] != pid || prim_pp[t] != pid || prim_pa[t] != pid {
                        mismatched += 1;
                        continue;
                    }
                    let da = (scalar_ga[t] - scalar_gp[t]).abs();
                    row_attribute[t] = da;
                    sum_attribute.add(da);
                    let dg = (luminance(color_ga[t]) - luminance(color_gp[t])).abs();
                    row_gouraud[t] = dg;
                    sum_gouraud.add(dg);
                    let dp = (luminance(color_pa[t]) - luminance(color_pp[t])).abs();
                    row_phong[t] = dp;
                    sum_phong.add(dp);
                    count += 1;
                    max_error = larger(max_error, da as f64);
                    if let Some((g, wa, wp)) = normal_weights(t)
                        && let Some(d) = normal_angle(g, wa, wp)
                    {
                        row_normal[t] = d;
                    }
                    sum_normal.add(row_normal[t]);
                }
            }
            if rho.is_finite() {
                per_prim[pid as usize] = (count, max_error);
            }
            x = end;
        }
    }
    if mismatched > 0 {
        warnings.push(format!(
            "{mismatched} pixels saw different primitives in the four renders and were skipped"
        ));
    }
    let attribute_map = sum_attribute.summary();

    // Per triangle.
    let mut triangles: Vec<TriangleRecord> = gp
        .primitives
        .iter()
        .enumerate()
        .filter(|(pi, _)| per_prim[*pi].0 > 0)
        .map(|(pi, pr)| {
            let (rho, range, _) = prim_info[pi];
            let (pixels, max_error) = per_prim[pi];
            TriangleRecord {
                primitive: pi as u32,
                instance: pr.instance,
                face: pr.face,
                rho,
                attribute_range: range,
                pixels,
                max_error,
                normalized_error: if range > 0.0 { max_error / range } else { 0.0 },
                closed_form: closed_form(rho),
            }
        })
        .collect();
    let triangles_total = triangles.len();
    let max_rho = triangles.iter().map(|t| t.rho).fold(1.0, f64::max);
    let bound_violations = triangles
        .iter()
        .filter(|t| t.normalized_error > t.closed_form + BOUND_TOL)
        .count();
    if bound_violations > 0 {
        warnings.push(format!(
            "{bound_violations} triangles exceed the closed form (√ρ − 1)/(√ρ + 1) by more than \
             {BOUND_TOL}"
        ));
    }
    let max_normalized_error = triangles
        .iter()
        .map(|t| t.normalized_error)
        .fold(0.0, f64::max);

    // Error against ρ in logarithmic bins over [1, max ρ].
    let bins = config.rho_bins.max(1);
    let lr = max_rho.ln().max(1e-12);
    let mut by_rho: Vec<RhoBin> = (0..bins)
        .map(|k| {
            let lo = (lr * k as f64 / bins as f64).exp();
            let hi = (lr * (k + 1) as f64 / bins as f64).exp();
            RhoBin {
                rho_lo: lo,
                rho_hi: hi,
                triangles: 0,
                max_normalized_error: 0.0,
                closed_form_hi: closed_form(hi),
            }
        })
        .collect();
    for t in &triangles {
        let k = ((t.rho.ln() / lr * bins as f64) as usize).min(bins - 1);
        let b = &mut by_rho[k];
        b.triangles += 1;
        b.max_normalized_error = b.max_normalized_error.max(t.normalized_error);
    }
    by_rho.retain(|b| b.triangles > 0);
    triangles.sort_by(|a, b| b.normalized_error.total_cmp(&a.normalized_error));
    if triangles.len() > config.max_triangle_records {
        warnings.push(format!(
            "{} triangle records kept of {} (the worst by normalised error)",
            config.max_triangle_records,
            triangles.len()
        ));
        triangles.truncate(config.max_triangle_records);
    }

    Ok(Report {
        input: input.name.clone(),
        width: w,
        height: h,
        projection: match scene.camera.projection {
            Projection::Orthographic { height } => format!("orthographic (view height {height})"),
            Projection::Perspective { fovy } => {
                format!("perspective (fovy {:.1}°)", fovy.to_degrees())
            }
        },
        attribute,
        max_error: attribute_map.max,
        mean_error: attribute_map.mean,
        max_rho,
        closed_form_at_max_rho: closed_form(max_rho),
        max_normalized_error,
        bound_violations,
        attribute_map,
        gouraud_intensity: sum_gouraud.summary(),
        phong_lighting: sum_phong.summary(),
        phong_normal_deg: sum_normal.summary(),
        by_rho,
        triangles_total,
        triangles,
        warnings,
        maps,
    })
}

#[cfg(test)]
mod tests {
    use super::degrees_of_atan2;

    /// The expression `degrees_of_atan2` stands for.
    fn direct(y: f64, x: f64) -> f32 {
        y.atan2(x).to_degrees() as f32
    }

    /// A small xorshift generator: the same inputs at every run.
    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn degrees_of_atan2_has_the_bits_of_the_library_expression() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut series = 0usize;
        for _ in 0..2_000_000 {
            // x around 1 (unit normals' dot product), y / x log-uniform in [2^-60, 2^-2].
            let x = 0.25 + 2.0 * rng.unit();
            let t = (2.0f64).powf(-60.0 + 58.0 * rng.unit());
            let y = t * x;
            let got = degrees_of_atan2(y, x);
            assert_eq!(got.to_bits(), direct(y, x).to_bits(), "y {y:e}, x {x:e}");
            series += (y <= x / 16.0) as usize;
        }
        assert!(
            series > 1_000_000,
            "the series path was taken {series} times"
        );
        // Near the series' limit, exact zeros, signed zeros, tiny and special values, and
        // angles the series does not cover.
        let specials = [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (1.0 / 16.0, 1.0),
            (1.0 / 16.0 + 1e-17, 1.0),
            (f64::MIN_POSITIVE, 1.0),
            (5e-324, 1.0),
            (5e-324, 1e300),
            (1e-300, 1e-300),
            (1e300, 1e300),
            (1.0, f64::INFINITY),
            (f64::INFINITY, 1.0),
            (f64::NAN, 1.0),
            (1e-3, f64::NAN),
            (1e-3, 0.0),
            (1e-3, -1.0),
            (1.0, 1.0),
            (1e-20, 1e-300),
        ];
        for (y, x) in specials {
            assert_eq!(
                degrees_of_atan2(y, x).to_bits(),
                direct(y, x).to_bits(),
                "y {y:e}, x {x:e}"
            );
        }
    }
}
