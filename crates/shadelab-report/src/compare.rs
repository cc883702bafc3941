//! Comparing two images: coverage (from alpha), absolute differences, and NVIDIA's FLIP
//! perceptual error, LDR and (for HDR inputs) HDR.
//!
//! LDR-FLIP is the reference implementation through the `nv-flip` crate (FLIP's C++ code,
//! built with the system compiler). That crate exposes LDR-FLIP only, on 8-bit sRGB inputs; it
//! has no HDR entry point. HDR-FLIP is therefore built here on top of it exactly as the paper
//! and the reference tool do (Andersson et al., "Visualizing Errors in Rendered High Dynamic
//! Range Images", Eurographics 2021; FLIP's `image.h` `computeExposures`, `expose`, `toneMap`):
//! exposures c_start = log2(x_max / Y_max), c_stop = log2(x_max / Y_median) from the reference's
//! luminance (each floored at f32::EPSILON, as FLIP 1.7 does), where x_max solves ACES(x) = 0.85; N = max(2, ⌈c_stop − c_start⌉) exposures evenly
//! spaced; at each, both images are scaled by 2^c, tone mapped (ACES, FLIP's coefficients),
//! clamped, sRGB encoded and compared with LDR-FLIP; the HDR-FLIP error of a pixel is its
//! largest error over the exposures. The one difference from the reference: `nv-flip` takes
//! 8-bit inputs, so each tone-mapped exposure is quantised to 8 bits (±1/510 in sRGB) before
//! LDR-FLIP. Invariant: every function here is deterministic (single-threaded FLIP, fixed order).

use crate::images::LoadedImage;
use anyhow::{Result, bail};
use glam::Vec3;
use serde::Serialize;

/// FLIP's default viewing condition: 0.7 m from a 0.7 m wide 3840-pixel monitor, 3840 π / 180 =
/// 67.0206 px/° (FLIP's `ppd` default; nv-flip's own constant is the rounded 67.0).
pub const DEFAULT_PPD: f32 = 67.020_645;

/// Number of equal bins over [0, 1] in the FLIP histograms.
pub const FLIP_HISTOGRAM_BINS: usize = 20;

/// Alpha above this counts as covered (alpha is coverage: 0 or 1 in shadelab's EXRs).
pub const COVERAGE_ALPHA: f32 = 0.5;

/// What to compare and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompareConfig {
    /// Pixels per degree of visual angle for FLIP.
    pub ppd: f32,
}

impl Default for CompareConfig {
    fn default() -> Self {
        Self { ppd: DEFAULT_PPD }
    }
}

/// Pixels covered in one image and not the other.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoverageDiff {
    /// Pixels covered in A only.
    pub only_a: u64,
    /// Pixels covered in B only.
    pub only_b: u64,
    /// only_a + only_b.
    pub mismatched: u64,
    /// mismatched / pixel count.
    pub fraction: f64,
}

/// Statistics of the per-pixel absolute difference (largest over R, G, B), over all pixels.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AbsDiff {
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// 99.9th percentile (linear interpolation between order statistics).
    pub p999: f64,
}

/// FLIP error statistics over all pixels.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlipStats {
    /// Mean FLIP error (the number FLIP's tools print).
    pub mean: f64,
    /// Largest per-pixel error.
    pub max: f64,
    /// Median per-pixel error.
    pub median: f64,
    /// Counts in [`FLIP_HISTOGRAM_BINS`] equal bins over [0, 1] (the last bin includes 1).
    pub histogram: Vec<u64>,
}

/// The exposures HDR-FLIP evaluated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Exposures {
    /// c_start.
    pub start: f64,
    /// c_stop.
    pub stop: f64,
    /// Number of exposures.
    pub count: usize,
}

/// HDR-FLIP statistics with the exposures used.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HdrFlip {
    /// Error statistics.
    #[serde(flatten)]
    pub stats: FlipStats,
    /// Exposure range.
    pub exposures: Exposures,
    /// How HDR-FLIP was computed here.
    pub method: &'static str,
}

/// The result of comparing A (reference) with B (test).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Whether either input is HDR (EXR).
    pub hdr: bool,
    /// Pixels per degree used for FLIP.
    pub ppd: f32,
    /// Coverage mismatch.
    pub coverage: CoverageDiff,
    /// Absolute difference of the stored values.
    pub abs_diff: AbsDiff,
    /// LDR-FLIP (of the stored values for PNG; of clamped, sRGB-encoded values for EXR).
    pub flip_ldr: FlipStats,
    /// HDR-FLIP (EXR inputs only).
    pub flip_hdr: Option<HdrFlip>,
}

/// Per-pixel maps behind a [`Comparison`] (row 0 at the top).
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorMaps {
    /// Largest absolute channel difference.
    pub abs_diff: Vec<f32>,
    /// LDR-FLIP error in [0, 1].
    pub flip_ldr: Vec<f32>,
    /// HDR-FLIP error in [0, 1] (EXR inputs only).
    pub flip_hdr: Option<Vec<f32>>,
}

impl ErrorMaps {
    /// The FLIP map a viewer should see: HDR-FLIP where computed, LDR-FLIP otherwise.
    pub fn flip(&self) -> &[f32] {
        self.flip_hdr.as_deref().unwrap_or(&self.flip_ldr)
    }
}

/// sRGB decoding (IEC 61966-2-1), the inverse of [`crate::images::srgb_encode`].
#[inline]
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Quantise [0, 1] values to 8 bits for nv-flip.
fn to_rgb8(rgb: impl Iterator<Item = Vec3>) -> Vec<u8> {
    rgb.flat_map(|c| {
        c.to_array()
            .map(|x| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
    })
    .collect()
}

/// LDR-FLIP error map of two 8-bit sRGB images.
fn ldr_flip(w: u32, h: u32, reference: &[u8], test: &[u8], ppd: f32) -> Vec<f32> {
    let r = nv_flip::FlipImageRgb8::with_data(w, h, reference);
    let t = nv_flip::FlipImageRgb8::with_data(w, h, test);
    nv_flip::flip(r, t, ppd).to_vec()
}

/// Statistics of a FLIP error map.
pub fn flip_stats(map: &[f32]) -> FlipStats {
    let n = map.len().max(1) as f64;
    let mean = map.iter().map(|&v| v as f64).sum::<f64>() / n;
    let max = map.iter().copied().fold(0.0f32, f32::max) as f64;
    let xs: Vec<f64> = map.iter().map(|&v| v as f64).collect();
    let median = shadelab_core::stats::quantile(&xs, 0.5).unwrap_or(0.0);
    let mut histogram = vec![0u64; FLIP_HISTOGRAM_BINS];
    for &v in map {
        let k = ((v.clamp(0.0, 1.0) * FLIP_HISTOGRAM_BINS as f32) as usize)
            .min(FLIP_HISTOGRAM_BINS - 1);
        histogram[k] += 1;
    }
    FlipStats {
        mean,
        max,
        median,
        histogram,
    }
}

/// FLIP's ACES tone-mapping coefficients (`tensor.h`: 0.6 is the pre-exposure cancellation):
/// ACES(x) = (c0 x² + c1 x + c2) / (c3 x² + c4 x + c5).
const ACES: [f32; 6] = [
    0.6 * 0.6 * 2.51,
    0.6 * 0.03,
    0.0,
    0.6 * 0.6 * 2.43,
    0.6 * 0.59,
    0.14,
];

#[inline]
fn aces(x: f32) -> f32 {
    let t = ACES;
    (x * x * t[0] + x * t[1] + t[2]) / (x * x * t[3] + x * t[4] + t[5])
}

#[inline]
fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// HDR-FLIP's automatic exposure range from the reference image (FLIP `computeExposures`).
pub fn exposure_range(reference: &[Vec3]) -> Exposures {
    let t = 0.85f32;
    let a = ACES[0] - t * ACES[3];
    let b = ACES[1] - t * ACES[4];
    let c = ACES[2] - t * ACES[5];
    // The larger root of a x² + b x + c = 0 (FLIP `solveSecondDegree`; c = 0 here).
    let x_max = if a == 0.0 {
        -c / b
    } else {
        let d = (b * b - 4.0 * a * c).max(0.0).sqrt();
        let (r1, r2) = ((-b - d) / (2.0 * a), (-b + d) / (2.0 * a));
        r1.max(r2)
    };
    let mut lum: Vec<f32> = reference.iter().map(|&p| luminance(p)).collect();
    let y_max = lum.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    lum.sort_by(f32::total_cmp);
    // FLIP takes the mean of the two middle values at (n/2 − 1, n/2).
    let m = (lum.len() / 2).saturating_sub(1);
    let y_median = 0.5 * (lum[m] + lum[(m + 1).min(lum.len() - 1)]);
    // FLIP 1.7 (the PyPI build) floors both at f32::EPSILON, so a reference whose median pixel
    // is black (a render on a black background) still gets a finite stop: log2(x_max / ε).
    let start = (x_max / y_max.max(f32::EPSILON)).log2();
    let stop = (x_max / y_median.max(f32::EPSILON)).log2();
    let count = 2usize.max((stop - start).ceil().max(0.0) as usize);
    Exposures {
        start: start as f64,
        stop: stop as f64,
        count,
    }
}

/// HDR-FLIP of linear HDR images by exposure bracketing over LDR-FLIP (module docs).
fn hdr_flip(w: u32, h: u32, reference: &[Vec3], test: &[Vec3], ppd: f32) -> (Vec<f32>, Exposures) {
    let ex = exposure_range(reference);
    let step = if ex.count > 1 {
        (ex.stop - ex.start) / (ex.count - 1) as f64
    } else {
        0.0
    };
    let mut best = vec![0.0f32; reference.len()];
    for i in 0..ex.count {
        let exposure = (ex.start + i as f64 * step) as f32;
        let m = 2.0f32.powf(exposure);
        let tone = |img: &[Vec3]| {
            to_rgb8(img.iter().map(|&c| {
                let c = (c * m)
                    .to_array()
                    .map(|x| crate::images::srgb_encode(aces(x.max(0.0)).clamp(0.0, 1.0)));
                Vec3::from_array(c)
            }))
        };
        let e = ldr_flip(w, h, &tone(reference), &tone(test), ppd);
        for (b, v) in best.iter_mut().zip(e) {
            if v > *b {
                *b = v;
            }
        }
    }
    (best, ex)
}

/// Compare A (the reference) with B (the test). Sizes must match.
pub fn compare(
    a: &LoadedImage,
    b: &LoadedImage,
    cfg: &CompareConfig,
) -> Result<(Comparison, ErrorMaps)> {
    if (a.width, a.height) != (b.width, b.height) {
        bail!(
            "image sizes differ: A is {}×{}, B is {}×{}; compare images of the same size",
            a.width,
            a.height,
            b.width,
            b.height
        );
    }
    if !(cfg.ppd.is_finite() && cfg.ppd > 0.0) {
        bail!("--ppd must be a positive number, got {}", cfg.ppd);
    }
    let n = a.rgb.len();
    let (mut only_a, mut only_b) = (0u64, 0u64);
    for (&x, &y) in a.alpha.iter().zip(&b.alpha) {
        match (x > COVERAGE_ALPHA, y > COVERAGE_ALPHA) {
            (true, false) => only_a += 1,
            (false, true) => only_b += 1,
            _ => {}
        }
    }
    let abs: Vec<f32> = a
        .rgb
        .iter()
        .zip(&b.rgb)
        .map(|(&x, &y)| {
            let d = (x - y).abs().max_element();
            // NaN/∞ in an EXR count as the largest difference, never silently as 0.
            if d.is_finite() { d } else { f32::INFINITY }
        })
        .collect();
    let abs64: Vec<f64> = abs.iter().map(|&v| v as f64).collect();
    let abs_diff = AbsDiff {
        max: abs64.iter().copied().fold(0.0, f64::max),
        mean: abs64.iter().sum::<f64>() / n.max(1) as f64,
        p999: shadelab_core::stats::quantile(&abs64, 0.999).unwrap_or(0.0),
    };
    let hdr = a.hdr || b.hdr;
    // LDR-FLIP inputs: PNG values are already sRGB-encoded bytes (as every viewer reads them);
    // HDR values are clamped and sRGB-encoded first.
    let ldr_input = |img: &LoadedImage| {
        if img.hdr {
            to_rgb8(img.rgb.iter().map(|c| {
                Vec3::from_array(
                    c.to_array()
                        .map(|x| crate::images::srgb_encode(x.clamp(0.0, 1.0))),
                )
            }))
        } else {
            to_rgb8(img.rgb.iter().copied())
        }
    };
    let flip_ldr_map = ldr_flip(a.width, a.height, &ldr_input(a), &ldr_input(b), cfg.ppd);
    let (flip_hdr, flip_hdr_map) = if hdr {
        // A PNG beside an EXR is decoded from sRGB so both are linear.
        let linear = |img: &LoadedImage| -> Vec<Vec3> {
            if img.hdr {
                img.rgb
                    .iter()
                    .map(|c| c.max(Vec3::ZERO).min(Vec3::splat(f32::MAX)))
                    .collect()
            } else {
                img.rgb
                    .iter()
                    .map(|c| Vec3::from_array(c.to_array().map(srgb_to_linear)))
                    .collect()
            }
        };
        let (map, exposures) = hdr_flip(a.width, a.height, &linear(a), &linear(b), cfg.ppd);
        (
            Some(HdrFlip {
                stats: flip_stats(&map),
                exposures,
                method: "exposure bracketing over nv-flip LDR-FLIP, ACES tone mapping, \
                         8-bit sRGB per exposure",
            }),
            Some(map),
        )
    } else {
        (None, None)
    };
    let comparison = Comparison {
        width: a.width,
        height: a.height,
        hdr,
        ppd: cfg.ppd,
        coverage: CoverageDiff {
            only_a,
            only_b,
            mismatched: only_a + only_b,
            fraction: (only_a + only_b) as f64 / n.max(1) as f64,
        },
        abs_diff,
        flip_ldr: flip_stats(&flip_ldr_map),
        flip_hdr,
    };
    Ok((
        comparison,
        ErrorMaps {
            abs_diff: abs,
            flip_ldr: flip_ldr_map,
            flip_hdr: flip_hdr_map,
        },
    ))
}

/// FLIP's magma colour map of an error map in [0, 1], as RGB8 (what FLIP's tools show).
pub fn magma_rgb8(width: u32, height: u32, map: &[f32]) -> Vec<u8> {
    let img = nv_flip::FlipImageFloat::with_data(width, height, map);
    img.apply_color_lut(&nv_flip::magma_lut()).to_vec()
}

/// Write an error map in FLIP's magma colours as a PNG.
pub fn write_flip_png(path: &std::path::Path, width: u32, height: u32, map: &[f32]) -> Result<()> {
    crate::images::write_png_rgb8(path, width, height, &magma_rgb8(width, height, map))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(w: u32, h: u32, f: impl Fn(u32, u32) -> Vec3, hdr: bool) -> LoadedImage {
        let mut rgb = Vec::new();
        for y in 0..h {
            for x in 0..w {
                rgb.push(f(x, y));
            }
        }
        LoadedImage {
            width: w,
            height: h,
            alpha: vec![1.0; rgb.len()],
            rgb,
            hdr,
        }
    }

    #[test]
    fn analytic_identical_images_have_zero_error() {
        let a = img(
            32,
            24,
            |x, y| Vec3::new(x as f32 / 32.0, y as f32 / 24.0, 0.5),
            false,
        );
        let (c, _) = compare(&a, &a, &CompareConfig::default()).unwrap();
        assert_eq!(c.abs_diff.max, 0.0);
        assert_eq!(c.flip_ldr.mean, 0.0);
        assert_eq!(c.coverage.mismatched, 0);
        let h = img(32, 24, |x, _| Vec3::splat(x as f32 / 4.0), true);
        let (c, _) = compare(&h, &h, &CompareConfig::default()).unwrap();
        assert_eq!(c.flip_hdr.unwrap().stats.mean, 0.0);
    }

    #[test]
    fn analytic_exposure_range_of_a_constant_image_is_one_stop_pair() {
        // Constant luminance Y: start = stop = log2(x_max / Y), and FLIP still uses 2 exposures.
        let ex = exposure_range(&[Vec3::splat(0.5); 16]);
        assert!((ex.start - ex.stop).abs() < 1e-6);
        assert_eq!(ex.count, 2);
    }

    #[test]
    fn a_size_mismatch_is_an_error_naming_both_sizes() {
        let a = img(4, 4, |_, _| Vec3::ZERO, false);
        let b = img(4, 5, |_, _| Vec3::ZERO, false);
        let e = compare(&a, &b, &CompareConfig::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("4×4") && e.contains("4×5"), "{e}");
    }
}
