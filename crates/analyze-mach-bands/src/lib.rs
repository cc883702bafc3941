//! Mach bands: how much the shading jumps across mesh edges, in value (C0, flat shading) and in
//! slope (C1, Gouraud shading), and the bright and dark bands a viewer's lateral inhibition makes
//! of them (docs/model.md §4).
//!
//! The scene is rendered once with primitive ids. Along every row and every column, each pair of
//! adjacent pixels whose primitives belong to two faces sharing a mesh edge (vertices welded by
//! position) is a *crossing* of that edge. Pixels where the primitive changes to background, or
//! to a face turned away from the viewer, are silhouettes; two faces that share no edge are an
//! occlusion; two triangles of one polygon meet at an internal diagonal: none of these is a Mach
//! edge. At a crossing a polynomial (of degree up to `fit_degree`, 4 by default, in the distance
//! from the crossing; [`fit::Poly`]) is fitted to up to `k` pixels on each side, each within its
//! own primitive, and both are read at the point where the projected edge crosses the scanline,
//! so that a curved profile's slope is taken at the edge rather than at the fit's centre:
//!
//! - C0 = value of the higher-numbered face minus value of the lower-numbered face there;
//! - C1 = slope (first derivative of the fit at the crossing) after the edge minus that before it, along the scan direction, divided by
//!   |n·d| (n the edge's unit normal on screen, d the scan direction). For an interpolant that
//!   is continuous across the edge, the gradient jump is normal to the edge, so this is the jump
//!   of the derivative across the edge, per pixel, whatever the scan direction: positive where
//!   the profile bends upward. It does not depend on the direction of crossing.
//!
//! A crossing is measured only by scanlines that meet the edge at |n·d| ≥ `min_normal_cos` (0.5
//! by default): every edge direction meets rows or columns at |n·d| ≥ 1/√2, so every edge is
//! measured, and nearly parallel scanlines, which see few pixels per side, are not used.
//!
//! The perceived image is the [`perception`] model applied to the same signal; at each crossing
//! the bands are the Mach-signed extremes of `perceived − actual` within `band_window_sigmas`
//! surround σ of the crossing ([`SideBands`]): the overshoot is the largest on the higher face of
//! the edge, the undershoot the largest `actual − perceived` on the lower face (the centre
//! Gaussian's blur of a step, of the opposite signs right at the edge, is not a Mach band).
//! Crossings within the model's reach of the background are flagged and the report's
//! [`Interior`] figures leave them out. For
//! those per-edge bands the model is applied with the background filled from the nearest surface
//! pixel ([`fill_from_nearest`]), so that the step at a silhouette, a band of its own, does not
//! spill onto Mach edges near the outline; the profile and the band map show the image as seen.
//!
//! Beside each measured jump stands the jump predicted without the image ([`predict`]): each
//! side's interpolant evaluated exactly from the mesh, the view and the model, and its
//! derivative at the crossing; the difference of the two is reported per crossing and per edge.
//!
//! Invariant: the report only aggregates crossings; every number in it comes from one render of
//! the input scene as given (its shading model, interpolation and resolution; Phong through the
//! scalar model rather than the lane kernel, whose rounding the slope fits would read).

pub mod fit;
pub mod perception;
pub mod predict;

pub use perception::{Inhibition, SideBands, fill_from_nearest, perceive_1d, perceive_2d};

use fit::Poly;
use glam::{DVec2, Vec3};
use serde::Serialize;
use shadelab_core::raster;
use shadelab_core::stats::summarize;
use shadelab_core::vertex::world_position;
use shadelab_core::{
    Camera, NO_PRIM, PhongKernel, RenderError, RenderOptions, RenderOutput, Scene, Shading, render,
};
use shadelab_mesh::normals::DEFAULT_WELD_REL_TOL;
use shadelab_mesh::topology::{EdgeKey, FaceEdges};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use thiserror::Error;

/// Screen position (pixels, centres at +0.5) of a world point, or `None` if it is behind the eye.
/// Unsnapped: the interpolants of two faces agree on the line through the vertices' window
/// coordinates, which is where the renderer's weights are defined; coverage uses positions
/// snapped to 1/256 px, so the two differ by at most 1/512 px.
fn screen(camera: &Camera, p_world: Vec3, width: u32, height: u32) -> Option<DVec2> {
    let s = camera.screen_from_world(p_world, width, height)?;
    Some(DVec2::new(s.x as f64, s.y as f64))
}

/// The Mach-band figures over the interior crossings: those no pixel of which is within the
/// model's reach of the background (`perception::reach_px`), so that the surround sees only
/// the surface.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Interior {
    /// Interior crossings.
    pub crossings: usize,
    /// Largest |C1| (per px) over them.
    pub c1_jump_max: f64,
    /// Largest band (over- or undershoot) over them.
    pub perceived_band_max: f64,
    /// Largest bright band over them.
    pub perceived_overshoot_max: f64,
    /// Largest dark band over them.
    pub perceived_undershoot_max: f64,
}

/// What is measured: a scene, rendered as its options say.
#[derive(Clone, Debug)]
pub struct Input {
    /// The scene (camera, lights, meshes, shading model).
    pub scene: Scene,
    /// How the scene is rendered (shading, interpolation, threads, limits).
    pub options: RenderOptions,
}

/// Which per-pixel value is analysed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Signal {
    /// Rec. 709 luminance of the HDR colour (what the viewer sees, before any clamp).
    #[default]
    Luminance,
    /// The mesh's scalar attribute as interpolated by the renderer (a ramp is drawn exactly;
    /// uncovered pixels take the nearest covered pixel's value). Needs no light.
    Scalar,
}

/// Analysis parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Config {
    /// The value analysed.
    pub signal: Signal,
    /// Pixels `k` fitted on each side of an edge (at most; fewer when the primitive is narrower).
    pub fit_pixels: usize,
    /// Fewest pixels a side needs for its fit (2 determine a slope).
    pub min_fit_pixels: usize,
    /// Highest degree of the polynomial fitted on each side (1 = a line, up to
    /// [`fit::MAX_DEGREE`]); a side of n pixels gets degree `fit::degree_for(n, fit_degree)`.
    pub fit_degree: usize,
    /// Smallest |n·d| between the edge's screen normal and the scan direction that is measured.
    pub min_normal_cos: f64,
    /// Viewing distance in pixels per degree of visual angle (60 ≈ a 24" 1080p screen at 80 cm).
    pub ppd: f64,
    /// The lateral-inhibition model.
    pub inhibition: Inhibition,
    /// Half-width of the window searched for a band at each crossing, in surround σ.
    pub band_window_sigmas: f64,
}

impl Config {
    /// k = 8 pixels per side (at least 2) fitted by polynomials up to degree 4, |n·d| ≥ 0.5, 60 ppd, the default
    /// inhibition model, bands searched within 3 surround σ.
    pub const DEFAULT: Self = Self {
        signal: Signal::Luminance,
        fit_pixels: 8,
        min_fit_pixels: 2,
        fit_degree: 4,
        min_normal_cos: 0.5,
        ppd: 60.0,
        inhibition: Inhibition::DEFAULT,
        band_window_sigmas: 3.0,
    };

    /// Check every parameter, naming the bad one.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |m: String| Err(Error::Config(m));
        if self.min_fit_pixels < 2 {
            return bad(format!(
                "min_fit_pixels must be at least 2 (a line needs two pixels), got {}",
                self.min_fit_pixels
            ));
        }
        if self.fit_pixels < self.min_fit_pixels {
            return bad(format!(
                "fit_pixels (k) must be at least {} , got {}",
                self.min_fit_pixels, self.fit_pixels
            ));
        }
        if !(1..=fit::MAX_DEGREE).contains(&self.fit_degree) {
            return bad(format!(
                "fit_degree must be in 1..={}, got {}",
                fit::MAX_DEGREE,
                self.fit_degree
            ));
        }
        if !(self.ppd.is_finite() && self.ppd > 0.0) {
            return bad(format!(
                "ppd (pixels per degree) must be a positive finite number, got {}",
                self.ppd
            ));
        }
        if !(self.min_normal_cos.is_finite()
            && self.min_normal_cos > 0.0
            && self.min_normal_cos <= std::f64::consts::FRAC_1_SQRT_2)
        {
            return bad(format!(
                "min_normal_cos must be in (0, 1/√2] so that every edge is measured by rows or \
                 columns, got {}",
                self.min_normal_cos
            ));
        }
        if !(self.band_window_sigmas.is_finite() && self.band_window_sigmas > 0.0) {
            return bad(format!(
                "band_window_sigmas must be positive and finite, got {}",
                self.band_window_sigmas
            ));
        }
        self.inhibition.validate().map_err(Error::Config)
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
    #[error("mach-bands: {0}")]
    Config(String),
    /// Luminance is analysed but nothing lights the scene.
    #[error(
        "mach-bands: the scene has no lights, so every face shows only its ambient term and \
         there is no shading to jump across edges; add a light, or analyse the scalar signal"
    )]
    NoLights,
    /// The scalar signal is analysed but no mesh carries scalars.
    #[error(
        "mach-bands: the scalar signal was asked for, but no visible mesh has a scalar \
         attribute; give the mesh scalars or analyse luminance"
    )]
    NoScalars,
    /// The render failed.
    #[error("mach-bands: rendering the scene: {0}")]
    Render(#[from] RenderError),
    /// A frame given to [`analyze_rendered`] is not a render of the scene with the buffers the
    /// analysis reads.
    #[error("mach-bands: the frame given is {0}")]
    Frame(String),
}

/// The direction of a scanline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Along a row (x increases).
    Row,
    /// Along a column (y increases, downward).
    Column,
}

/// One scanline crossing a mesh edge.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Crossing {
    /// Direction of the scanline.
    pub axis: Axis,
    /// Row (for [`Axis::Row`]) or column index.
    pub line: u32,
    /// Where the projected edge crosses the scanline, in pixels along it (centres at +0.5).
    pub position: f64,
    /// Index into [`Report::edges`].
    pub edge: usize,
    /// Value jump (higher-numbered face minus lower-numbered face) at the crossing.
    pub c0: f64,
    /// Slope jump across the edge, per pixel along the edge normal (positive: bends upward).
    pub c1: f64,
    /// The bright band at the crossing (≥ 0): `bands.high` if positive.
    pub overshoot: f64,
    /// The dark band at the crossing (≥ 0): `−bands.low` if positive.
    pub undershoot: f64,
    /// The signed Mach bands on the higher and the lower side of the edge.
    pub bands: SideBands,
    /// Whether a pixel of the crossing is within the model's reach
    /// (`perception::reach_px`) of the background: its surround then sees the outline.
    pub near_outline: bool,
    /// Pixels of each side's primitive on the scanline before and after the crossing, up to `k`
    /// (the fit may use fewer where a kink cut its run short).
    pub fit_pixels: [usize; 2],
    /// Pixels the two fits used (the runs, cut short before a kink inside the primitive).
    pub fit_used: [usize; 2],
    /// C0 predicted from the mesh, view and model ([`predict`]); `None` where no prediction
    /// exists (a scanline polygon, a corner behind the eye).
    pub predicted_c0: Option<f64>,
    /// C1 predicted likewise.
    pub predicted_c1: Option<f64>,
}

/// Aggregate over the crossings of one mesh edge between two faces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EdgeRecord {
    /// Instance index (into the render's instances).
    pub instance: u32,
    /// The edge's two mesh vertex ids, ascending (welded by position: the first vertex at each).
    pub vertices: [u32; 2],
    /// The two faces, ascending; C0 is the value on `faces[1]` minus the value on `faces[0]`.
    pub faces: [u32; 2],
    /// Screen positions (pixels) of the two vertices.
    pub screen: [[f64; 2]; 2],
    /// Crossings measured.
    pub count: usize,
    /// Mean signed C0.
    pub c0_mean: f64,
    /// Smallest signed C0.
    pub c0_min: f64,
    /// Largest signed C0.
    pub c0_max: f64,
    /// Largest |C0|.
    pub c0_abs_max: f64,
    /// Mean C1 (per pixel).
    pub c1_mean: f64,
    /// Smallest C1.
    pub c1_min: f64,
    /// Largest C1.
    pub c1_max: f64,
    /// Largest |C1|.
    pub c1_abs_max: f64,
    /// Mean perceived overshoot.
    pub overshoot_mean: f64,
    /// Largest perceived overshoot.
    pub overshoot_max: f64,
    /// Mean perceived undershoot.
    pub undershoot_mean: f64,
    /// Largest perceived undershoot.
    pub undershoot_max: f64,
    /// Crossings with a prediction.
    pub predicted_count: usize,
    /// Of those, the crossings whose fits used at least [`COMPARE_MIN_SIDE_PX`] pixels on each
    /// side ([`Crossing::fit_used`]), over which the differences below are taken.
    pub compared_count: usize,
    /// Mean predicted C0 over those crossings (`None` without any).
    pub predicted_c0_mean: Option<f64>,
    /// Mean predicted C1 over those crossings.
    pub predicted_c1_mean: Option<f64>,
    /// Largest |measured − predicted| C0 over the compared crossings.
    pub c0_diff_max: Option<f64>,
    /// Largest |measured − predicted| C1 over the compared crossings.
    pub c1_diff_max: Option<f64>,
    /// Largest |measured − predicted| C1 over the compared crossings divided by the bound the
    /// measurement is held to, max([`PREDICTION_REL_TOL`] |predicted|, [`PREDICTION_ABS_FLOOR`]):
    /// 1 is the bound.
    pub c1_diff_rel_max: Option<f64>,
}

/// The accuracy the measured jumps are held to against exact values: within the larger of
/// `PREDICTION_REL_TOL` of the exact jump and [`PREDICTION_ABS_FLOOR`] (docs/model.md §4.1).
pub const PREDICTION_REL_TOL: f64 = 0.02;
/// The absolute floor of that accuracy: the f32 rounding of the rendered values (~6e-8 of ~1)
/// amplified by a cubic's extrapolated derivative over a few pixels stays near 1e-6, so 1e-5
/// separates measurement error from a real slope jump.
pub const PREDICTION_ABS_FLOOR: f64 = 1e-5;
/// Fewest pixels on each side of a crossing for its measurement to be held to that accuracy:
/// a side cut short by its triangle's other edges (near a vertex, or a sliver) is fitted by a
/// line through 2 or 3 pixels, whose slope is biased by the curvature, as before the cubic fits.
pub const COMPARE_MIN_SIDE_PX: usize = 6;

/// The bound a measured jump is held to against its prediction `predicted`:
/// max([`PREDICTION_REL_TOL`] |predicted|, [`PREDICTION_ABS_FLOOR`]).
pub fn prediction_bound(predicted: f64) -> f64 {
    (PREDICTION_REL_TOL * predicted.abs()).max(PREDICTION_ABS_FLOOR)
}

impl Crossing {
    /// The predicted (C0, C1) of a crossing whose measurement is held to [`prediction_bound`]:
    /// one with a prediction and fits of at least [`COMPARE_MIN_SIDE_PX`] pixels on each side;
    /// `None` otherwise.
    pub fn compared_prediction(&self) -> Option<(f64, f64)> {
        let fitted = self.fit_used.iter().all(|&n| n >= COMPARE_MIN_SIDE_PX);
        self.predicted_c0.zip(self.predicted_c1).filter(|_| fitted)
    }
}

/// How the pixel pairs with a primitive change were classified.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
pub struct Counts {
    /// Pairs of adjacent pixels with different primitives (rows and columns).
    pub prim_changes: usize,
    /// Measured crossings of mesh edges.
    pub crossings: usize,
    /// Changes to or from background, or to a face turned away from the viewer.
    pub silhouette: usize,
    /// Two primitives of one face (an internal diagonal of a triangulated polygon).
    pub same_face: usize,
    /// Faces of different instances, or sharing no edge (occlusion, or only a vertex).
    pub occlusion: usize,
    /// A shared edge met by the scanline at |n·d| below `min_normal_cos` (measured the other way).
    pub grazing: usize,
    /// A side with fewer than `min_fit_pixels` usable pixels in its primitive.
    pub short_fit: usize,
    /// The shared edge's projection does not pass between the two pixels (a coincidence of
    /// occlusion).
    pub off_edge: usize,
}

/// A scanline profile: the signal and its perception along one row or column.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Profile {
    /// Direction.
    pub axis: Axis,
    /// Row or column index.
    pub line: u32,
    /// The signal (what the perception model was given) at each pixel.
    pub actual: Vec<f32>,
    /// The perceived brightness at each pixel.
    pub perceived: Vec<f32>,
    /// Whether each pixel is covered by a primitive.
    pub covered: Vec<bool>,
    /// Mach-edge crossings on this line: (position along it in pixels, C0, C1).
    pub edges: Vec<(f64, f64, f64)>,
}

/// Per-pixel maps for plots (not written to JSON: they are image-sized). NaN means no data.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Maps {
    /// |C0| at the two pixels of each crossing (the largest where several meet).
    pub c0: Vec<f32>,
    /// |C1| likewise.
    pub c1: Vec<f32>,
    /// The analysed signal.
    pub signal: Vec<f32>,
    /// `perceived − actual` at every pixel.
    pub band: Vec<f32>,
}

/// The result of [`analyze`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Largest |C0| over all crossings.
    pub c0_jump_max: f64,
    /// Mean |C0| over all crossings.
    pub c0_jump_mean: f64,
    /// Largest |C1| (per pixel) over all crossings.
    pub c1_jump_max: f64,
    /// Mean |C1| over all crossings.
    pub c1_jump_mean: f64,
    /// Crossings with a predicted jump ([`predict`]).
    pub predicted_crossings: usize,
    /// Of those, the crossings compared ([`EdgeRecord::compared_count`]).
    pub compared_crossings: usize,
    /// Largest |measured − predicted| C0 over the compared crossings.
    pub c0_diff_max: Option<f64>,
    /// Largest |measured − predicted| C1 over them.
    pub c1_diff_max: Option<f64>,
    /// Largest [`EdgeRecord::c1_diff_rel_max`] (1 = the accuracy bound).
    pub c1_diff_rel_max: Option<f64>,
    /// Largest perceived band (over- or undershoot) at any crossing.
    pub perceived_band_max: f64,
    /// Largest overshoot (bright band) at any crossing.
    pub perceived_overshoot_max: f64,
    /// Largest undershoot (dark band) at any crossing.
    pub perceived_undershoot_max: f64,
    /// The same over the crossings beyond the model's reach of the background.
    pub interior: Interior,
    /// Shading model of the render ("flat", "gouraud", "phong").
    pub shading: &'static str,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// The parameters used.
    pub config: Config,
    /// Centre and surround σ in pixels at the configured ppd.
    pub sigmas_px: [f64; 2],
    /// Classification of primitive changes.
    pub counts: Counts,
    /// One record per mesh edge crossed, sorted by instance, then vertices.
    pub edges: Vec<EdgeRecord>,
    /// The row (or column) with the most crossings, nearest the centre among ties.
    pub profile: Profile,
    /// Every crossing (not written to JSON: the per-edge records aggregate them).
    #[serde(skip)]
    pub crossings: Vec<Crossing>,
    /// Image-sized maps for plots (not written to JSON).
    #[serde(skip)]
    pub maps: Maps,
    /// Partial-result notes.
    pub warnings: Vec<String>,
}

/// Name of a shading model as written in reports.
pub fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::Gouraud => "gouraud",
        Shading::Phong => "phong",
    }
}

/// The largest and smallest `perceived − actual` over one side of a crossing, folded sample by
/// sample as [`SideBands::new`] folds them (`f64::max` from −∞, `f64::min` from +∞), so that
/// the bands are those bits without collecting the samples.
#[derive(Clone, Copy)]
struct BandExtremes {
    max: f64,
    min: f64,
    any: bool,
}

impl BandExtremes {
    const EMPTY: Self = Self {
        max: f64::NEG_INFINITY,
        min: f64::INFINITY,
        any: false,
    };

    /// `max.max(v)` and `min.min(v)` by `>` and `<`: the same bits, as `max` and `min` are
    /// never NaN (they start at ∓∞, and `f64::max`/`f64::min` of a NaN and a number is the
    /// number), a NaN `v` leaves both as they are, as `f64::max`/`f64::min` do, and no sample
    /// is −0 (see the test), so no tie of zeros is left to a choice.
    #[inline]
    fn add(&mut self, v: f64) {
        if v > self.max {
            self.max = v;
        }
        if v < self.min {
            self.min = v;
        }
        self.any = true;
    }

    /// [`SideBands::new`] of this side as the higher one and `low` as the lower.
    fn bands_above(&self, low: &Self) -> SideBands {
        SideBands {
            high: if self.any { self.max } else { 0.0 },
            low: if low.any { low.min } else { 0.0 },
        }
    }
}

/// A scanline: pixel `i` along it is `fb` index `base + i * stride`; `n` pixels.
#[derive(Clone, Copy)]
struct Scan {
    axis: Axis,
    line: u32,
    base: usize,
    stride: usize,
    n: usize,
}

impl Scan {
    #[inline]
    fn pix(&self, i: usize) -> usize {
        self.base + i * self.stride
    }
    /// The `fb` indices of up to `max` pixels from pixel `start` (< `n`) stepping by `step`
    /// (−1 or +1) along the scan, stopping at its ends.
    #[inline]
    fn walk(&self, start: usize, step: isize, max: usize) -> impl Iterator<Item = usize> {
        let avail = if step < 0 { start + 1 } else { self.n - start };
        let delta = (self.stride as isize * step) as usize;
        let first = self.pix(start);
        (0..avail.min(max)).map(move |c| first.wrapping_add(c.wrapping_mul(delta)))
    }
    /// (along, across) coordinates of a screen point for this scan direction.
    #[inline]
    fn coords(&self, p: DVec2) -> (f64, f64) {
        match self.axis {
            Axis::Row => (p.x, p.y),
            Axis::Column => (p.y, p.x),
        }
    }
}

/// The options [`analyze`] renders `input.scene` with: `options` with Phong shading through the
/// scalar model, not the lane kernel (the fits read slopes of ~1e-5 per pixel from differences
/// of neighbouring values, and the kernel's whole powers carry up to ~n ulp, 3e-6 at a highlight
/// with n = 32, where the scalar model rounds to 1–2 ulp). Every other option is the scene's.
pub fn render_options(options: &RenderOptions) -> RenderOptions {
    RenderOptions {
        kernel: PhongKernel::Scalar,
        ..*options
    }
}

/// Render `input.scene` and measure every crossing of a mesh edge (see the crate docs).
pub fn analyze(input: &Input, cfg: &Config) -> Result<Report, Error> {
    check_input(input, cfg)?;
    let out = render(&input.scene, &render_options(&input.options))?;
    analyze_rendered(input, cfg, &out)
}

/// [`analyze`] with the band map on `rows` and the profile's line only (see
/// [`analyze_rendered_rows`]).
pub fn analyze_rows(input: &Input, cfg: &Config, rows: &[u32]) -> Result<Report, Error> {
    check_input(input, cfg)?;
    let out = render(&input.scene, &render_options(&input.options))?;
    analyze_rendered_rows(input, cfg, &out, rows)
}

fn check_input(input: &Input, cfg: &Config) -> Result<(), Error> {
    cfg.validate()?;
    if cfg.signal == Signal::Luminance && input.scene.lighting.lights.is_empty() {
        return Err(Error::NoLights);
    }
    Ok(())
}

/// Measure every crossing of a mesh edge in `out`, a render of `input.scene` with
/// [`render_options`]`(&input.options)` that fills the colour and auxiliary buffers (primitive
/// ids, scalars) and the primitive and instance tables: what [`analyze`] does after its render,
/// for a caller that has rendered that frame already (the explorer, which shows it).
pub fn analyze_rendered(input: &Input, cfg: &Config, out: &RenderOutput) -> Result<Report, Error> {
    analyze_frame(input, cfg, out, None)
}

/// [`analyze_rendered`] for a caller that reads the band map ([`Maps::band`]) only along some
/// image rows: the map is computed on `rows` and on the profile's line, and NaN elsewhere;
/// every other field is the same bits as [`analyze_rendered`]'s (the perception is the same sum
/// at every pixel it computes, `perception::perceive_2d_within`). The explorer, which draws the
/// profile of the row the user picks, asks for that row.
pub fn analyze_rendered_rows(
    input: &Input,
    cfg: &Config,
    out: &RenderOutput,
    rows: &[u32],
) -> Result<Report, Error> {
    analyze_frame(input, cfg, out, Some(rows))
}

/// [`analyze_rendered`], with the band map on `band_rows` and the profile's line only when
/// given.
fn analyze_frame(
    input: &Input,
    cfg: &Config,
    out: &RenderOutput,
    band_rows: Option<&[u32]>,
) -> Result<Report, Error> {
    check_input(input, cfg)?;
    let scene = &input.scene;
    let RenderOutput {
        fb,
        primitives,
        instances,
        ..
    } = out;
    let (w, h) = (fb.width as usize, fb.height as usize);
    let read = match cfg.signal {
        Signal::Luminance => ("colour", fb.color.len()),
        Signal::Scalar => ("scalar", fb.scalar.len()),
    };
    if (fb.width, fb.height) != (scene.width, scene.height) {
        return Err(Error::Frame(format!(
            "{}×{}, the scene {}×{}",
            fb.width, fb.height, scene.width, scene.height
        )));
    }
    if fb.prim.len() != w * h || read.1 != w * h {
        return Err(Error::Frame(format!(
            "without its primitive-id or {} buffer (render with the colour and auxiliary \
             outputs)",
            read.0
        )));
    }
    let raw: Vec<f32> = match cfg.signal {
        Signal::Luminance => fb.luminance(),
        Signal::Scalar => fb.scalar.clone(),
    };
    if cfg.signal == Signal::Scalar
        && !raw
            .iter()
            .zip(&fb.prim)
            .any(|(s, &p)| p != NO_PRIM && s.is_finite())
    {
        return Err(Error::NoScalars);
    }
    // What the viewer sees: luminance everywhere, background included. The scalar has no
    // background value, so there uncovered pixels take the nearest covered pixel's value.
    let covered: Vec<bool> = fb
        .prim
        .iter()
        .zip(&raw)
        .map(|(&p, v)| p != NO_PRIM && v.is_finite())
        .collect();
    // The crossings and their bands lie on the surface: within its bounding box.
    let surface = perception::bounding_window(w, h, |i| fb.prim[i] != NO_PRIM)
        .unwrap_or(perception::Window::EMPTY);
    let kernel_reach = perception::reach_px(&cfg.inhibition, cfg.ppd);
    // `filled`: the signal with the background filled from the nearest surface pixel, where
    // the crossings' bands read it (the surface's box and the kernel's reach around it), or
    // everywhere for the scalar signal, which is that image. With every pixel covered it is the
    // signal itself.
    let all_covered = covered.iter().all(|&c| c);
    // The luminance is the signal as rendered (not a copy of it).
    let scalar_filled: Option<Vec<f32>> = match cfg.signal {
        Signal::Luminance => None,
        Signal::Scalar => Some(fill_from_nearest(&raw, &covered, w, h)),
    };
    let signal: &[f32] = scalar_filled.as_deref().unwrap_or(&raw);
    let filled_is_signal = cfg.signal == Signal::Scalar || all_covered;
    // The whole perceived image, unless only some rows of it are asked for and the crossings'
    // bands below do not read it.
    let perceived: Option<Vec<f32>> = (band_rows.is_none() || filled_is_signal)
        .then(|| perceive_2d(signal, w, h, &cfg.inhibition, cfg.ppd));
    // The bands at a Mach edge are measured without the silhouettes: on the surface with the
    // background filled from the nearest surface pixel, so a step to the background does not
    // add its own band to edges near the outline.
    let band_at_edges: Vec<f32> = if let Some(p) = perceived.as_ref().filter(|_| filled_is_signal) {
        p.iter().zip(signal).map(|(p, s)| p - s).collect()
    } else {
        // Read only at the sides of crossings, on the surface (pixels with a primitive), so
        // blurred only within its bounding box and there only between each row's first and
        // last pixel with a primitive (the same values there, NaN beyond), which reads the
        // filled image no farther than the kernel's reach beyond the box.
        let region = surface.grown(kernel_reach, w, h);
        let filled = perception::fill_from_nearest_within(&raw, &covered, w, h, region);
        let on_surface: Vec<(usize, usize)> = (surface.y0..surface.y1)
            .map(|y| {
                let row = &fb.prim[y * w + surface.x0..y * w + surface.x1];
                let first = row.iter().position(|&p| p != NO_PRIM);
                let last = row.iter().rposition(|&p| p != NO_PRIM);
                first.zip(last).map_or((0, 0), |(a, b)| (a, b + 1))
            })
            .collect();
        perception::band_within_rows(
            &filled,
            w,
            h,
            &cfg.inhibition,
            cfg.ppd,
            surface,
            Some(&on_surface),
        )
    };
    let (_, sigma_s) = cfg.inhibition.sigmas_px(cfg.ppd);
    let window = (cfg.band_window_sigmas * sigma_s).ceil().max(1.0) as usize;
    // Crossings whose surround reaches the background are reported apart.
    let reach = kernel_reach;
    let outline = perception::UncoveredNear::new(&covered, w, h, reach);

    let mut topo: Vec<Option<FaceEdges>> = vec![None; scene.meshes.len()];
    for inst in instances.iter() {
        if topo[inst.mesh].is_none() {
            let mesh = &scene.meshes[inst.mesh];
            topo[inst.mesh] = Some(FaceEdges::new(mesh, DEFAULT_WELD_REL_TOL));
        }
    }
    let topo_of = |inst: u32| {
        topo[instances[inst as usize].mesh]
            .as_ref()
            .expect("built for every instance")
    };
    // Screen positions of edge vertices, cached per (instance, vertex).
    let mut screen_cache: FastMap<(u32, u32), Option<DVec2>> = FastMap::default();
    let mut vertex_screen = |inst: u32, v: u32| -> Option<DVec2> {
        *screen_cache.entry((inst, v)).or_insert_with(|| {
            let i = &instances[inst as usize];
            let p = scene.meshes[i.mesh].positions[v as usize];
            screen(&scene.camera, world_position(i, p), fb.width, fb.height)
        })
    };

    // The shared edges of each (instance, face, other face) met, in `shared_edges` order, with
    // their ends on screen: `pair_list[e0..e1]` for the pair's `(e0, e1)`, made at its first
    // meeting (an edge is crossed by many scanlines).
    let mut pair_edges: FastMap<(u32, u32, u32), (usize, usize)> = FastMap::default();
    type SharedEdge = (EdgeKey, Option<DVec2>, Option<DVec2>);
    let mut pair_list: Vec<SharedEdge> = Vec::new();

    let predictor = predict::Predictor::new(scene, &input.options, instances, primitives);
    let mut counts = Counts::default();
    let mut edge_index: FastMap<(u32, u32, u32, EdgeKey), usize> = FastMap::default();
    let mut edge_keys: Vec<(u32, [u32; 2], EdgeKey, [DVec2; 2])> = Vec::new();
    let mut crossings: Vec<Crossing> = Vec::new();
    let mut map_c0 = vec![f32::NAN; w * h];
    let mut map_c1 = vec![f32::NAN; w * h];

    // Every primitive change lies on a row or column of the surface's box, between a pixel in
    // it and one next to it: the scans cover those pairs only (the rest are background pairs).
    let scans = (surface.y0..surface.y1)
        .map(|y| {
            let scan = Scan {
                axis: Axis::Row,
                line: y as u32,
                base: y * w,
                stride: 1,
                n: w,
            };
            (scan, surface.x0, surface.x1)
        })
        .chain((surface.x0..surface.x1).map(|x| {
            let scan = Scan {
                axis: Axis::Column,
                line: x as u32,
                base: x,
                stride: w,
                n: h,
            };
            (scan, surface.y0, surface.y1)
        }));
    // Each side's fit samples, reused from crossing to crossing.
    let (mut sa, mut sb) = (Vec::new(), Vec::new());
    // The steps `i` of a scan whose pixels `i` and `i + 1` differ in primitive.
    let mut changes: Vec<usize> = Vec::new();
    for (scan, first, end) in scans {
        let across = scan.line as f64 + 0.5;
        let (lo, hi) = (first.saturating_sub(1), end.min(scan.n.saturating_sub(1)));
        if lo >= hi {
            continue;
        }
        // Found first in a loop of their own (pixel `i + 1` of one step is pixel `i` of the
        // next: each primitive id read once), then classified in order.
        changes.clear();
        let mut k = scan.pix(lo);
        let mut p = fb.prim[k];
        for i in lo..hi {
            k += scan.stride;
            let q = fb.prim[k];
            if q != p {
                changes.push(i);
            }
            p = q;
        }
        for &i in &changes {
            let ia = scan.pix(i);
            let ib = ia + scan.stride;
            let (pa, pb) = (fb.prim[ia], fb.prim[ib]);
            counts.prim_changes += 1;
            if pa == NO_PRIM || pb == NO_PRIM {
                counts.silhouette += 1;
                continue;
            }
            let (qa, qb) = (&primitives[pa as usize], &primitives[pb as usize]);
            if qa.instance != qb.instance {
                counts.occlusion += 1;
                continue;
            }
            if qa.face == qb.face {
                counts.same_face += 1;
                continue;
            }
            let inst = qa.instance;
            let t = topo_of(inst);
            let (ta, tb) = (i as f64 + 0.5, i as f64 + 1.5);
            // The shared edge whose projection crosses this scanline between the two centres.
            let mut best: Option<(EdgeKey, f64, f64, [DVec2; 2])> = None;
            let mut any_shared = false;
            let mut grazing = false;
            let (e0, e1) = *pair_edges
                .entry((inst, qa.face, qb.face))
                .or_insert_with(|| {
                    let e0 = pair_list.len();
                    for e in t.shared_edges(qa.face as usize, qb.face as usize) {
                        pair_list.push((e, vertex_screen(inst, e.0), vertex_screen(inst, e.1)));
                    }
                    (e0, pair_list.len())
                });
            for &(e, a, b) in &pair_list[e0..e1] {
                any_shared = true;
                let (Some(a), Some(b)) = (a, b) else {
                    continue;
                };
                let (a_al, a_ac) = scan.coords(a);
                let (b_al, b_ac) = scan.coords(b);
                let len = (b - a).length();
                let d_ac = b_ac - a_ac;
                if len <= 0.0 {
                    continue;
                }
                let cos = d_ac.abs() / len;
                if cos < cfg.min_normal_cos {
                    grazing = true;
                    continue;
                }
                let pos = a_al + (across - a_ac) / d_ac * (b_al - a_al);
                // The rasterizer's edge (snapped to 1/256 px) separates the two centres; the
                // unsnapped one may sit up to 1/512 px beyond either.
                const SNAP_SLACK: f64 = 1.0 / raster::SUBPIXELS_PER_PX;
                if pos < ta - SNAP_SLACK || pos > tb + SNAP_SLACK {
                    continue;
                }
                let mid = 0.5 * (ta + tb);
                if best.is_none_or(|(_, p, _, _)| (pos - mid).abs() < (p - mid).abs()) {
                    best = Some((e, pos, cos, [a, b]));
                }
            }
            let Some((edge, pos, cos, ends)) = best else {
                if !any_shared {
                    counts.occlusion += 1;
                } else if grazing {
                    counts.grazing += 1;
                } else {
                    counts.off_edge += 1;
                }
                continue;
            };
            // A face turned away from the viewer is seen edge-on or through a gap: silhouette.
            let i_ref = &instances[inst as usize];
            let mesh = &scene.meshes[i_ref.mesh];
            let at = |v: u32| world_position(i_ref, mesh.positions[v as usize]);
            let mid_world = 0.5 * (at(edge.0) + at(edge.1));
            let to_eye = scene.camera.to_viewer(mid_world);
            if qa.facet_normal.dot(to_eye) <= 0.0 || qb.facet_normal.dot(to_eye) <= 0.0 {
                counts.silhouette += 1;
                continue;
            }
            // Fits: up to k pixels on each side within the same primitive.
            let side = |s: &mut Vec<(f64, f64)>, start: usize, step: isize, prim: u32| {
                s.clear();
                let mut j = start as isize;
                for k in scan.walk(start, step, cfg.fit_pixels) {
                    if fb.prim[k] != prim || !raw[k].is_finite() {
                        break;
                    }
                    s.push((j as f64 + 0.5, raw[k] as f64));
                    j += step;
                }
            };
            side(&mut sa, i, -1, pa);
            side(&mut sb, i + 1, 1, pb);
            // The samples are finite (`side` stops before any other). A crossing without both
            // fits is skipped, so the second is not made when the first is missing.
            let fit = |s: &[(f64, f64)]| {
                (s.len() >= cfg.min_fit_pixels)
                    .then(|| Poly::fit_smooth_finite(s, pos, cfg.fit_degree, cfg.min_fit_pixels))
                    .flatten()
            };
            let both = if sa.len().min(sb.len()) < cfg.min_fit_pixels {
                None
            } else {
                fit(&sa).and_then(|la| fit(&sb).map(|lb| (la, lb)))
            };
            let Some((la, lb)) = both else {
                counts.short_fit += 1;
                continue;
            };
            let (va, vb) = (la.value(), lb.value());
            let c0 = if qa.face < qb.face { vb - va } else { va - vb };
            let c1 = (lb.slope() - la.slope()) / cos;
            // The same jumps from the mesh, the view and the model, without the image.
            let at = match scan.axis {
                Axis::Row => DVec2::new(pos, across),
                Axis::Column => DVec2::new(across, pos),
            };
            let dir = match scan.axis {
                Axis::Row => DVec2::X,
                Axis::Column => DVec2::Y,
            };
            let predicted = predictor
                .value_and_slope(pa, at, dir, cfg.signal)
                .zip(predictor.value_and_slope(pb, at, dir, cfg.signal))
                .map(|((pva, pda), (pvb, pdb))| {
                    let p0 = if qa.face < qb.face {
                        pvb - pva
                    } else {
                        pva - pvb
                    };
                    (p0, (pdb - pda) / cos)
                });
            // Bands: perceived − actual within the window on each of the edge's two faces, the
            // Mach-signed extreme of each side (perception::SideBands).
            // A pixel of the primitive last accepted is on the face without a lookup (the
            // side's own primitive, where it starts, is).
            let side_band = |start: usize, step: isize, prim: u32, face: u32| {
                let mut ext = BandExtremes::EMPTY;
                let mut known = prim;
                for k in scan.walk(start, step, window) {
                    let p = fb.prim[k];
                    if p != known {
                        if p == NO_PRIM
                            || primitives[p as usize].instance != inst
                            || primitives[p as usize].face != face
                        {
                            break;
                        }
                        known = p;
                    }
                    ext.add(band_at_edges[k] as f64);
                }
                ext
            };
            let before = side_band(i, -1, pa, qa.face);
            let after = side_band(i + 1, 1, pb, qb.face);
            let bands = if va >= vb {
                before.bands_above(&after)
            } else {
                after.bands_above(&before)
            };
            let (over, under) = (bands.overshoot(), bands.undershoot());
            let near_outline = outline.near(ia) || outline.near(ib);
            let (f_lo, f_hi) = (qa.face.min(qb.face), qa.face.max(qb.face));
            let next = edge_keys.len();
            let ei = *edge_index.entry((inst, f_lo, f_hi, edge)).or_insert(next);
            if ei == next {
                edge_keys.push((inst, [f_lo, f_hi], edge, ends));
            }
            for k in [ia, ib] {
                map_c0[k] = map_c0[k].max(c0.abs() as f32);
                map_c1[k] = map_c1[k].max(c1.abs() as f32);
            }
            counts.crossings += 1;
            crossings.push(Crossing {
                axis: scan.axis,
                line: scan.line,
                position: pos,
                edge: ei,
                c0,
                c1,
                overshoot: over,
                undershoot: under,
                bands,
                near_outline,
                fit_pixels: [sa.len(), sb.len()],
                fit_used: [la.samples, lb.samples],
                predicted_c0: predicted.map(|p| p.0),
                predicted_c1: predicted.map(|p| p.1),
            });
        }
    }

    // Each edge's crossings, in the order they were measured: `members[start[e]..start[e + 1]]`
    // (a counting sort by edge, stable).
    let mut start = vec![0usize; edge_keys.len() + 1];
    for c in &crossings {
        start[c.edge + 1] += 1;
    }
    for e in 0..edge_keys.len() {
        start[e + 1] += start[e];
    }
    let mut members = vec![0usize; crossings.len()];
    let mut fill = start.clone();
    for (ci, c) in crossings.iter().enumerate() {
        members[fill[c.edge]] = ci;
        fill[c.edge] += 1;
    }
    // Per-edge records, sorted; crossings re-pointed at the sorted order.
    let mut order: Vec<usize> = (0..edge_keys.len()).collect();
    order.sort_by_key(|&i| {
        let (inst, faces, e, _) = edge_keys[i];
        (inst, e, faces)
    });
    let mut new_index = vec![0usize; order.len()];
    let edges: Vec<EdgeRecord> = order
        .iter()
        .enumerate()
        .map(|(new, &old)| {
            new_index[old] = new;
            let (instance, faces, e, ends) = edge_keys[old];
            let of_edge = || {
                members[start[old]..start[old + 1]]
                    .iter()
                    .map(|&i| &crossings[i])
            };
            let s0 = summarize(of_edge().map(|c| c.c0));
            let s1 = summarize(of_edge().map(|c| c.c1));
            let so = summarize(of_edge().map(|c| c.overshoot));
            let su = summarize(of_edge().map(|c| c.undershoot));
            // (predicted C0, predicted C1, measured C0, measured C1, fewest pixels on a side) of
            // the crossings with a prediction.
            let predicted = || {
                of_edge().filter_map(|c| {
                    let (p0, p1) = c.predicted_c0.zip(c.predicted_c1)?;
                    let fewest = c.fit_used[0].min(c.fit_used[1]);
                    Some([p0, p1, c.c0, c.c1, fewest as f64])
                })
            };
            let compared = || predicted().filter(|p| p[4] >= COMPARE_MIN_SIDE_PX as f64);
            EdgeRecord {
                instance,
                vertices: [e.0, e.1],
                faces,
                screen: ends.map(|p| [p.x, p.y]),
                count: s0.count,
                c0_mean: s0.mean,
                c0_min: s0.min,
                c0_max: s0.max,
                c0_abs_max: s0.max.abs().max(s0.min.abs()),
                c1_mean: s1.mean,
                c1_min: s1.min,
                c1_max: s1.max,
                c1_abs_max: s1.max.abs().max(s1.min.abs()),
                overshoot_mean: so.mean,
                overshoot_max: so.max,
                undershoot_mean: su.mean,
                undershoot_max: su.max,
                predicted_count: predicted().count(),
                compared_count: compared().count(),
                predicted_c0_mean: mean(predicted().map(|p| p[0])),
                predicted_c1_mean: mean(predicted().map(|p| p[1])),
                c0_diff_max: max(compared().map(|p| (p[2] - p[0]).abs())),
                c1_diff_max: max(compared().map(|p| (p[3] - p[1]).abs())),
                c1_diff_rel_max: max(
                    compared().map(|p| (p[3] - p[1]).abs() / prediction_bound(p[1]))
                ),
            }
        })
        .collect();
    for c in &mut crossings {
        c.edge = new_index[c.edge];
    }

    let abs0 = summarize(crossings.iter().map(|c| c.c0.abs()));
    let abs1 = summarize(crossings.iter().map(|c| c.c1.abs()));
    let over_max = crossings.iter().map(|c| c.overshoot).fold(0.0, f64::max);
    let under_max = crossings.iter().map(|c| c.undershoot).fold(0.0, f64::max);
    let interior = crossings.iter().filter(|c| !c.near_outline);
    let interior_over = interior.clone().map(|c| c.overshoot).fold(0.0, f64::max);
    let interior_under = interior.clone().map(|c| c.undershoot).fold(0.0, f64::max);
    let interior_c1 = interior.map(|c| c.c1.abs()).fold(0.0, f64::max);

    let line = profile_line(&crossings, fb.width, fb.height);
    // The perceived image: all of it, or (for `band_rows`) the profile's line and those rows.
    let perceived = match perceived {
        Some(p) => p,
        None => {
            let whole = |x0, x1, y0, y1| perception::Window { x0, x1, y0, y1 };
            let mut windows: Vec<perception::Window> = band_rows
                .unwrap_or_default()
                .iter()
                .map(|&y| y as usize)
                .filter(|&y| y < h)
                .map(|y| whole(0, w, y, y + 1))
                .collect();
            windows.push(match line {
                (Axis::Row, y) => whole(0, w, y as usize, y as usize + 1),
                (Axis::Column, x) => whole(x as usize, x as usize + 1, 0, h),
            });
            let mut p = vec![f32::NAN; w * h];
            for win in windows {
                perception::perceive_2d_into(signal, w, h, &cfg.inhibition, cfg.ppd, win, &mut p);
            }
            p
        }
    };
    let band: Vec<f32> = perceived.iter().zip(signal).map(|(p, s)| p - s).collect();
    let profile = pick_profile(&crossings, line, |axis, line| {
        let scan = match axis {
            Axis::Row => Scan {
                axis,
                line,
                base: line as usize * w,
                stride: 1,
                n: w,
            },
            Axis::Column => Scan {
                axis,
                line,
                base: line as usize,
                stride: w,
                n: h,
            },
        };
        let idx: Vec<usize> = (0..scan.n).map(|i| scan.pix(i)).collect();
        (
            idx.iter().map(|&k| signal[k]).collect(),
            idx.iter().map(|&k| perceived[k]).collect(),
            idx.iter().map(|&k| fb.prim[k] != NO_PRIM).collect(),
        )
    });

    let mut warnings = Vec::new();
    if let Some(inside) = scene.camera_inside(input.options.max_instances) {
        warnings.push(inside.warning());
    }
    if crossings.is_empty() {
        warnings.push(
            "no mesh edge was crossed between two visible faces: nothing to measure (is the \
             mesh a single face, or seen edge-on?)"
                .to_string(),
        );
    }
    if counts.short_fit > 0 {
        warnings.push(format!(
            "{} crossings skipped: a side had fewer than {} pixels of its primitive on the \
             scanline (narrow or sliver triangles; raise the resolution to measure them)",
            counts.short_fit, cfg.min_fit_pixels
        ));
    }
    Ok(Report {
        c0_jump_max: abs0.max,
        c0_jump_mean: abs0.mean,
        c1_jump_max: abs1.max,
        c1_jump_mean: abs1.mean,
        predicted_crossings: edges.iter().map(|e| e.predicted_count).sum(),
        compared_crossings: edges.iter().map(|e| e.compared_count).sum(),
        c0_diff_max: max(edges.iter().filter_map(|e| e.c0_diff_max)),
        c1_diff_max: max(edges.iter().filter_map(|e| e.c1_diff_max)),
        c1_diff_rel_max: max(edges.iter().filter_map(|e| e.c1_diff_rel_max)),
        perceived_band_max: over_max.max(under_max),
        perceived_overshoot_max: over_max,
        perceived_undershoot_max: under_max,
        interior: Interior {
            crossings: crossings.iter().filter(|c| !c.near_outline).count(),
            c1_jump_max: interior_c1,
            perceived_band_max: interior_over.max(interior_under),
            perceived_overshoot_max: interior_over,
            perceived_undershoot_max: interior_under,
        },
        shading: shading_name(input.options.shading),
        width: fb.width,
        height: fb.height,
        config: *cfg,
        sigmas_px: {
            let (a, b) = cfg.inhibition.sigmas_px(cfg.ppd);
            [a, b]
        },
        counts,
        edges,
        profile,
        crossings,
        maps: Maps {
            c0: map_c0,
            c1: map_c1,
            signal: scalar_filled.unwrap_or(raw),
            band,
        },
        warnings,
    })
}

/// A hash map keyed by small integer tuples, with a multiplicative hash (the keys come from the
/// render, not from an adversary, and the map's order is never read).
type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<IdHasher>>;

/// Fx-style hashing of integers: each word is mixed into the state by a rotate, an xor and a
/// multiplication by an odd constant.
#[derive(Default)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.write_u64(v as u64);
    }
    fn write_u64(&mut self, v: u64) {
        const K: u64 = 0x517c_c1b7_2722_0a95;
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(K);
    }
    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
}

/// Mean of the values, `None` for none.
fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (n, s) = v.fold((0usize, 0.0), |(n, s), x| (n + 1, s + x));
    (n > 0).then(|| s / n as f64)
}

/// Largest of the values, `None` for none.
fn max(v: impl Iterator<Item = f64>) -> Option<f64> {
    v.fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
}

type ProfileData = (Vec<f32>, Vec<f32>, Vec<bool>);

/// The row with the most crossings (nearest the centre among ties); a column if no row has any
/// and some column does; the centre row if there are none at all.
fn profile_line(crossings: &[Crossing], width: u32, height: u32) -> (Axis, u32) {
    let best = |axis: Axis, n: u32| -> Option<(u32, usize)> {
        let mut count = vec![0usize; n as usize];
        for c in crossings.iter().filter(|c| c.axis == axis) {
            count[c.line as usize] += 1;
        }
        let centre = n as f64 / 2.0;
        (0..n)
            .filter(|&l| count[l as usize] > 0)
            .max_by(|&a, &b| {
                count[a as usize].cmp(&count[b as usize]).then_with(|| {
                    let da = (a as f64 + 0.5 - centre).abs();
                    let db = (b as f64 + 0.5 - centre).abs();
                    db.total_cmp(&da)
                })
            })
            .map(|l| (l, count[l as usize]))
    };
    match (best(Axis::Row, height), best(Axis::Column, width)) {
        (Some((r, _)), _) => (Axis::Row, r),
        (None, Some((c, _))) => (Axis::Column, c),
        (None, None) => (Axis::Row, height / 2),
    }
}

/// The profile along `line` ([`profile_line`]), its data read by `data`.
fn pick_profile(
    crossings: &[Crossing],
    (axis, line): (Axis, u32),
    data: impl Fn(Axis, u32) -> ProfileData,
) -> Profile {
    let (actual, perceived, covered) = data(axis, line);
    let mut edges: Vec<(f64, f64, f64)> = crossings
        .iter()
        .filter(|c| c.axis == axis && c.line == line)
        .map(|c| (c.position, c.c0, c.c1))
        .collect();
    edges.sort_by(|a, b| a.0.total_cmp(&b.0));
    Profile {
        axis,
        line,
        actual,
        perceived,
        covered,
        edges,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bands folded sample by sample ([`BandExtremes`]) are `SideBands::new` of the
    /// collected samples bit for bit, whichever side is the higher, with empty sides, zeros and
    /// NaN samples (sides of NaNs only included).
    /// No sample is −0: `f64::max` leaves the sign of a tie of zeros unspecified, and a band
    /// value (`perceived − actual` in f32) is never −0: a difference is −0 only for −0 minus
    /// +0, and a perceived value `(1 + s)·c − s·c′` is −0 only where `c` is, which a blur, a sum
    /// started at +0 (a sum is −0 only when both terms are), never is.
    #[test]
    fn the_folded_bands_are_those_of_the_collected_samples() {
        let mut state = 42u32;
        let mut next = || {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            ((state >> 8) as f64 / (1u32 << 24) as f64 - 0.5) * 0.02
        };
        for case in 0..500 {
            let sides: [Vec<f64>; 2] = std::array::from_fn(|s| {
                (0..(case * 7 + s * 3) % 20)
                    .map(|i| match (case + i) % 13 {
                        0 => 0.0,
                        5 => f64::NAN,
                        _ => next(),
                    })
                    .collect()
            });
            let ext = sides.clone().map(|v| {
                let mut e = BandExtremes::EMPTY;
                v.iter().for_each(|&x| e.add(x));
                e
            });
            for (hi, lo) in [(0, 1), (1, 0)] {
                let want = SideBands::new(&sides[hi], &sides[lo]);
                let got = ext[hi].bands_above(&ext[lo]);
                assert_eq!(
                    (got.high.to_bits(), got.low.to_bits()),
                    (want.high.to_bits(), want.low.to_bits()),
                    "case {case}"
                );
            }
        }
    }
}
