//! Is someone else's image of a scene a correct rendering of it under shadelab's model, and if
//! not, which convention did their renderer follow instead? (docs/model.md §6.)
//!
//! Interval verification in the manner of the Khronos conformance tests' rasterization
//! verifier: instead of one reference image, each pixel gets the set of values a conforming
//! renderer may produce there ([`bounds`]): every primitive whose edge passes within
//! [`Precision::edge_px`] of the centre (or the background) may own it, each with the interval
//! of its values over the positions within [`Precision::position_px`] of the centre (which
//! bounds the interpolation weights), widened by [`Precision::lighting_tol`] for the other
//! renderer's own arithmetic and by the quantisation of the image's format. A pixel outside
//! every allowed value fails. [`diagnose()`] renders the scene under named variations of the
//! conventions and says which one (or which pair) explains the failing pixels.
//!
//! No file or terminal I/O: the caller decodes the image ([`Image`]).

pub mod bounds;
pub mod diagnose;

pub use bounds::{BACKGROUND, Bounds, Candidate, CandidateDetail, MAX_VERIFY_PIXELS, Reference};
pub use diagnose::{Diagnosis, Variation, VariationScore, diagnose};

use glam::Vec3;
use serde::Serialize;
use shadelab_core::{RenderError, RenderOptions, Scene};
use thiserror::Error;

/// Default [`Precision::edge_px`]: 1/64 px. Two renderers that snap to 1/256 px (8 sub-pixel
/// bits, ours and Mesa's) place an edge within √2/256 ≈ 0.0055 px of each other; 1/64 px leaves
/// room for a renderer with 7 sub-pixel bits and f32 setup, and is half of 1/32 px, so a
/// renderer whose vertices are 1/32 px off is caught where an edge separates different colours.
pub const DEFAULT_EDGE_PX: f64 = 1.0 / 64.0;

/// Default [`Precision::position_px`]: 1/64 px. A conforming renderer computes its weights from
/// vertices it placed within the snapping error (≤ √2/512 px) and in f32; taking the value at
/// any point within 1/64 px of the centre bounds both with margin (the same reason as
/// [`DEFAULT_EDGE_PX`]).
pub const DEFAULT_POSITION_PX: f64 = 1.0 / 64.0;

/// Default [`Precision::lighting_tol`]: 1.25/255 (linear units, per channel). Another renderer
/// of the same equations in f32 differs from ours by ≤ 2e-3 (Mesa's llvmpipe evaluating the
/// model per pixel in GLSL: `MAX_TOL` of tests/glref.rs, usually ~1e-4), and one that rounds a
/// value on the other side of an 8-bit boundary, or truncates, is one step off: 1/255 covers
/// both; the extra quarter step keeps noise of ±1 step inside, and an error of 2 steps (1.5 to
/// 2.5 beyond the rounding) outside on most pixels.
pub const DEFAULT_LIGHTING_TOL: f32 = 1.25 / 255.0;

/// Default [`Precision::depth_tol`]: 1e-5 in window depth. A primitive whose edge passes near
/// the centre may own it only if it is not behind one that surely covers it by more than this:
/// f32 depth interpolation is good to ~1e-7 and a 24-bit depth buffer quantises at 6e-8, so only
/// (nearly) coplanar surfaces are let through.
pub const DEFAULT_DEPTH_TOL: f32 = 1e-5;

/// Relative rounding of an EXR half value: 10 stored mantissa bits, so within 2^−11 of the
/// value (round to nearest). Applied to every EXR input: a float EXR is finer still.
pub const HALF_REL: f32 = 1.0 / 2048.0;

/// How precisely the other renderer is expected to follow the conventions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Precision {
    /// A primitive whose snapped edge passes within this distance (px) of a pixel centre may
    /// own it (and the background, if nothing covers the centre by more).
    pub edge_px: f64,
    /// The value of a primitive at a pixel may be its value anywhere within this distance (px)
    /// of the centre: the bound on the interpolation weights.
    pub position_px: f64,
    /// Allowed error of the other renderer's own lighting arithmetic (linear units, per
    /// channel).
    pub lighting_tol: f32,
    /// Depth slack (window depth) for primitives near their edge behind one that covers.
    pub depth_tol: f32,
}

impl Default for Precision {
    fn default() -> Self {
        Self {
            edge_px: DEFAULT_EDGE_PX,
            position_px: DEFAULT_POSITION_PX,
            lighting_tol: DEFAULT_LIGHTING_TOL,
            depth_tol: DEFAULT_DEPTH_TOL,
        }
    }
}

impl Precision {
    /// Whether every field is finite and not negative (`edge_px`, `position_px` at most 0.5 px).
    pub fn check(&self) -> Result<(), Error> {
        let bad = |name: &str, v: f64, max: f64| {
            (!(v.is_finite() && (0.0..=max).contains(&v))).then(|| Error::Precision {
                name: name.into(),
                value: v,
                max,
            })
        };
        bad("edge_px", self.edge_px, 0.5)
            .or_else(|| bad("position_px", self.position_px, 0.5))
            .or_else(|| bad("lighting_tol", self.lighting_tol as f64, f64::MAX))
            .or_else(|| bad("depth_tol", self.depth_tol as f64, 1.0))
            .map_or(Ok(()), Err)
    }
}

/// How an 8-bit image stores linear values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Encoding {
    /// `round(255 x)` of the clamped linear value (shadelab's own PNGs).
    #[default]
    Linear,
    /// The sRGB transfer function first.
    Srgb,
}

impl Encoding {
    /// The other encoding.
    pub fn other(self) -> Self {
        match self {
            Encoding::Linear => Encoding::Srgb,
            Encoding::Srgb => Encoding::Linear,
        }
    }
}

/// sRGB transfer function (IEC 61966-2-1), the one `shadelab render --srgb` applies.
pub fn srgb_encode(x: f32) -> f32 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

fn encode(x: f32, e: Encoding) -> f32 {
    match e {
        Encoding::Linear => x,
        Encoding::Srgb => srgb_encode(x.max(0.0)),
    }
}

/// The pixels of the image to verify, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub enum Pixels {
    /// An 8-bit image: the stored codes and how they encode linear values.
    Png8 {
        /// RGB codes.
        codes: Vec<[u8; 3]>,
        /// Their encoding.
        encoding: Encoding,
    },
    /// An EXR image (half or float): the stored values (linear).
    Exr(Vec<Vec3>),
}

/// The image to verify.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// The pixels (`width × height`).
    pub pixels: Pixels,
}

impl Image {
    /// The image stored bottom row first (the other row order).
    pub fn flipped(&self) -> Image {
        let w = self.width as usize;
        fn flip<T: Clone>(v: &[T], w: usize) -> Vec<T> {
            v.chunks(w.max(1)).rev().flatten().cloned().collect()
        }
        Image {
            width: self.width,
            height: self.height,
            pixels: match &self.pixels {
                Pixels::Png8 { codes, encoding } => Pixels::Png8 {
                    codes: flip(codes, w),
                    encoding: *encoding,
                },
                Pixels::Exr(v) => Pixels::Exr(flip(v, w)),
            },
        }
    }

    /// The same pixels read with the other 8-bit encoding (EXR: unchanged).
    pub fn other_encoding(&self) -> Image {
        let mut i = self.clone();
        if let Pixels::Png8 { encoding, .. } = &mut i.pixels {
            *encoding = encoding.other();
        }
        i
    }

    /// A render's colour as the image format would store it (8-bit: clamped, rounded as
    /// shadelab's PNG writer does; EXR: the f32 values), for tests and examples.
    pub fn from_colors(width: u32, height: u32, color: &[Vec3], png: Option<Encoding>) -> Image {
        let pixels = match png {
            Some(e) => Pixels::Png8 {
                codes: color
                    .iter()
                    .map(|c| {
                        c.to_array().map(|x| {
                            let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
                            (encode(x, e) * 255.0 + 0.5) as u8
                        })
                    })
                    .collect(),
                encoding: e,
            },
            None => Pixels::Exr(color.to_vec()),
        };
        Image {
            width,
            height,
            pixels,
        }
    }

    /// The value of pixel i in the image's own units (8-bit: the codes; EXR: the values).
    pub fn value(&self, i: usize) -> [f32; 3] {
        match &self.pixels {
            Pixels::Png8 { codes, .. } => codes[i].map(|c| c as f32),
            Pixels::Exr(v) => v[i].to_array(),
        }
    }
}

/// Why an image could not be verified.
#[derive(Debug, Error)]
pub enum Error {
    /// The image and the scene differ in size.
    #[error(
        "the image is {iw}×{ih} pixels but the scene renders {sw}×{sh}: verify an image of the \
         scene's [image] size"
    )]
    SizeMismatch {
        /// image width
        iw: u32,
        /// image height
        ih: u32,
        /// scene width
        sw: u32,
        /// scene height
        sh: u32,
    },
    /// The image's pixel data does not have `width × height` pixels.
    #[error("the image has {got} pixels, expected {width}×{height}")]
    BadImage {
        /// pixels found
        got: usize,
        /// width
        width: u32,
        /// height
        height: u32,
    },
    /// The scene could not be rendered.
    #[error("the scene cannot be rendered: {0}")]
    Render(RenderError),
    /// Part of the scene has no bounded set of values.
    #[error("the verifier cannot bound {part}: {why}")]
    Unbounded {
        /// which part of the scene
        part: String,
        /// why
        why: String,
    },
    /// A precision out of range.
    #[error("precision {name} = {value} is out of range (0 to {max})")]
    Precision {
        /// which field
        name: String,
        /// its value
        value: f64,
        /// its largest allowed value
        max: f64,
    },
}

/// How far (8-bit steps) a value lies outside a candidate's interval, widened by the tolerance
/// and the format's quantisation; 0 inside. Steps of 1/255 for EXR too, so both read alike.
fn candidate_excess(c: &Candidate, image: &Image, i: usize, tol: f32) -> f32 {
    let mut worst = 0.0f32;
    for ch in 0..3 {
        let e = match &image.pixels {
            Pixels::Png8 { codes, encoding } => {
                // Clamped as the 8-bit output clamps, then widened: the other renderer's error
                // is not absorbed by the clamp of a value above 1.
                let (lo, hi) = (
                    c.lo[ch].clamp(0.0, 1.0) - tol,
                    c.hi[ch].clamp(0.0, 1.0) + tol,
                );
                let q = |x: f32| encode(x.clamp(0.0, 1.0), *encoding) * 255.0;
                let v = codes[i][ch] as f32;
                (q(lo) - 0.5 - v).max(v - q(hi) - 0.5)
            }
            Pixels::Exr(v) => {
                let (lo, hi) = (c.lo[ch] - tol, c.hi[ch] + tol);
                let v = v[i][ch];
                if v.is_nan() {
                    f32::INFINITY
                } else {
                    let lo = lo - lo.abs() * HALF_REL;
                    let hi = hi + hi.abs() * HALF_REL;
                    (lo - v).max(v - hi) * 255.0
                }
            }
        };
        worst = worst.max(e);
    }
    worst
}

/// Per pixel, how far the image lies outside every allowed value (8-bit steps; 0 = correct).
pub fn excess(bounds: &Bounds, image: &Image, p: &Precision) -> Vec<f32> {
    let w = bounds.width;
    (0..bounds.width * bounds.height)
        .map(|i| {
            bounds
                .at(i % w, i / w)
                .iter()
                .map(|c| candidate_excess(c, image, i as usize, p.lighting_tol))
                .fold(f32::INFINITY, f32::min)
                .max(0.0)
        })
        .collect()
}

/// A candidate of a reported pixel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CandidateReport {
    /// `"primitive"` or `"background"`.
    pub owner: &'static str,
    /// Index into the render's primitive table.
    pub primitive: Option<u32>,
    /// Instance of the primitive.
    pub instance: Option<u32>,
    /// Face of the primitive in its mesh.
    pub face: Option<u32>,
    /// How far inside the primitive the centre lies (px; negative outside).
    pub inside_px: Option<f64>,
    /// Mesh vertices and their weights at the centre.
    pub weights: Vec<(u32, f32)>,
    /// Smallest allowed linear value per channel (before tolerance and quantisation).
    pub lo: [f32; 3],
    /// Largest allowed linear value per channel.
    pub hi: [f32; 3],
    /// How far the image lies outside this candidate (8-bit steps).
    pub excess_steps: f32,
}

/// A failing pixel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PixelReport {
    /// Column.
    pub x: u32,
    /// Row (0 = top).
    pub y: u32,
    /// The image's value (8-bit codes, or EXR values).
    pub image: [f32; 3],
    /// How far outside the nearest allowed value (8-bit steps).
    pub excess_steps: f32,
    /// The values allowed there.
    pub candidates: Vec<CandidateReport>,
}

/// The verdict on an image.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// `"png8"` or `"exr"`.
    pub format: &'static str,
    /// The encoding of an 8-bit image.
    pub encoding: Option<Encoding>,
    /// The precision verified against.
    pub precision: Precision,
    /// Pixels outside every allowed value.
    pub failing: u64,
    /// Largest excess (8-bit steps).
    pub max_excess_steps: f32,
    /// The worst pixels, worst first.
    pub worst: Vec<PixelReport>,
    /// Per-pixel excess (8-bit steps), row 0 at the top: the error map.
    #[serde(skip)]
    pub excess: Vec<f32>,
}

impl Verdict {
    /// Whether every pixel is within its allowed values.
    pub fn correct(&self) -> bool {
        self.failing == 0
    }
    /// The error map as the `--diff` heat map shows it, one value in `[0, 1]` per pixel: 0 where
    /// the pixel passes; a failing pixel from ¼ (a fraction of a step over) up to 1 at
    /// [`ERROR_MAP_FULL_SCALE_STEPS`] or more.
    pub fn error_map(&self) -> Vec<f32> {
        self.excess
            .iter()
            .map(|&e| {
                if e > 0.0 {
                    0.25 + 0.75 * (e / ERROR_MAP_FULL_SCALE_STEPS).min(1.0)
                } else {
                    0.0
                }
            })
            .collect()
    }
}

/// Full scale of the error map (8-bit steps beyond the allowed values): brighter up to here,
/// the brightest colour beyond. Failing pixels start a quarter of the way up the scale, so that a
/// pixel failing by a fraction of a step stands out from the passing ones.
pub const ERROR_MAP_FULL_SCALE_STEPS: f32 = 16.0;

/// How many failing pixels a verdict describes in detail.
pub const WORST_PIXELS: usize = 10;

/// Check that `image` can be compared with renders of `scene`.
pub fn check_image(scene: &Scene, image: &Image) -> Result<(), Error> {
    if (image.width, image.height) != (scene.width, scene.height) {
        return Err(Error::SizeMismatch {
            iw: image.width,
            ih: image.height,
            sw: scene.width,
            sh: scene.height,
        });
    }
    let got = match &image.pixels {
        Pixels::Png8 { codes, .. } => codes.len(),
        Pixels::Exr(v) => v.len(),
    };
    if got != image.width as usize * image.height as usize {
        return Err(Error::BadImage {
            got,
            width: image.width,
            height: image.height,
        });
    }
    Ok(())
}

/// Verify `image` against `scene` rendered with `options` (docs/model.md §6). Returns the
/// reference (for [`diagnose()`]) and the verdict.
pub fn verify<'a>(
    scene: &'a Scene,
    options: &RenderOptions,
    image: &Image,
    precision: &Precision,
) -> Result<(Reference<'a>, Verdict), Error> {
    precision.check()?;
    check_image(scene, image)?;
    let reference = Reference::new(scene, options)?;
    let bounds = reference.bounds(precision);
    let ex = excess(&bounds, image, precision);
    let verdict = verdict(&reference, image, precision, ex);
    Ok((reference, verdict))
}

fn verdict(r: &Reference<'_>, image: &Image, p: &Precision, ex: Vec<f32>) -> Verdict {
    let w = image.width;
    let mut order: Vec<usize> = (0..ex.len()).filter(|&i| ex[i] > 0.0).collect();
    order.sort_by(|&a, &b| ex[b].total_cmp(&ex[a]).then(a.cmp(&b)));
    let worst = order
        .iter()
        .take(WORST_PIXELS)
        .map(|&i| {
            let (x, y) = (i as u32 % w, i as u32 / w);
            let candidates = r
                .detail(x, y, p)
                .into_iter()
                .map(|d| {
                    let bg = d.candidate.prim == BACKGROUND;
                    CandidateReport {
                        owner: if bg { "background" } else { "primitive" },
                        primitive: (!bg).then_some(d.candidate.prim),
                        instance: d.origin.map(|o| o.0),
                        face: d.origin.map(|o| o.1),
                        inside_px: d.inside_px.is_finite().then_some(d.inside_px),
                        weights: d.vertices,
                        lo: d.candidate.lo.to_array(),
                        hi: d.candidate.hi.to_array(),
                        excess_steps: candidate_excess(&d.candidate, image, i, p.lighting_tol)
                            .max(0.0),
                    }
                })
                .collect();
            PixelReport {
                x,
                y,
                image: image.value(i),
                excess_steps: ex[i],
                candidates,
            }
        })
        .collect();
    let (format, encoding) = match &image.pixels {
        Pixels::Png8 { encoding, .. } => ("png8", Some(*encoding)),
        Pixels::Exr(_) => ("exr", None),
    };
    Verdict {
        width: image.width,
        height: image.height,
        format,
        encoding,
        precision: *p,
        failing: order.len() as u64,
        max_excess_steps: ex.iter().copied().fold(0.0, f32::max),
        worst,
        excess: ex,
    }
}
