//! A lateral-inhibition model of perceived brightness: an excitatory centre minus an inhibitory
//! surround, both Gaussian (a difference of Gaussians, the linear steady state of the
//! Hartline–Ratliff network: Ratliff, *Mach Bands*, 1965, ch. 3; Cornsweet, *Visual Perception*,
//! 1970, ch. 11), with sizes in visual angle converted to pixels by the viewing distance in pixels
//! per degree:
//!
//! ```text
//! P = (1 + s) · (G_c ∗ L) − s · (G_s ∗ L)        σ_px = σ_arcmin / 60 · ppd
//! ```
//!
//! Invariant: the kernel has total weight 1 and is symmetric, so P = L exactly on constant and on
//! linear luminance (both Gaussians preserve affine functions): bands appear only where the
//! luminance bends (a Mach band at a knee of a ramp) or steps (Chevreul's staircase), and have the
//! sign of the bend: bright on the high side of a concave knee, dark at a convex one.

use serde::Serialize;

/// Parameters of the difference-of-Gaussians model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Inhibition {
    /// Standard deviation of the excitatory centre, arcminutes.
    pub center_arcmin: f64,
    /// Standard deviation of the inhibitory surround, arcminutes (larger than the centre).
    pub surround_arcmin: f64,
    /// Strength `s` of the inhibition relative to the response (0 = no bands).
    pub strength: f64,
}

impl Inhibition {
    /// Centre σ = 1′ (the eye's optics and foveal receptive-field centres are about 1′), surround
    /// σ = 6′ (Mach bands are a few arcminutes wide: Ratliff 1965), strength 0.5 (a flat step of
    /// contrast 1 then shows bands of about ±0.15, the order of magnitude observers match). A
    /// model with stated parameters, not a calibrated observer.
    pub const DEFAULT: Self = Self {
        center_arcmin: 1.0,
        surround_arcmin: 6.0,
        strength: 0.5,
    };

    /// Centre and surround σ in pixels at `ppd` pixels per degree.
    pub fn sigmas_px(&self, ppd: f64) -> (f64, f64) {
        (
            self.center_arcmin / 60.0 * ppd,
            self.surround_arcmin / 60.0 * ppd,
        )
    }

    /// Check the parameters, naming the bad one.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("center_arcmin", self.center_arcmin),
            ("surround_arcmin", self.surround_arcmin),
            ("strength", self.strength),
        ] {
            if !v.is_finite() {
                return Err(format!("inhibition {name} must be finite, got {v}"));
            }
        }
        if self.center_arcmin <= 0.0 || self.surround_arcmin <= self.center_arcmin {
            return Err(format!(
                "inhibition needs 0 < center_arcmin < surround_arcmin, got {} and {}",
                self.center_arcmin, self.surround_arcmin
            ));
        }
        if self.strength < 0.0 {
            return Err(format!(
                "inhibition strength must be ≥ 0, got {}",
                self.strength
            ));
        }
        Ok(())
    }
}

impl Default for Inhibition {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Kernel radius in standard deviations: the Gaussian's weight beyond 4σ is 6e-5.
const KERNEL_SIGMAS: f64 = 4.0;

/// Sampled, normalised Gaussian of standard deviation `sigma` pixels (radius ⌈4σ⌉, at least 1).
fn gaussian(sigma: f64) -> Vec<f64> {
    let r = (KERNEL_SIGMAS * sigma).ceil().max(1.0) as i64;
    let mut k: Vec<f64> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let sum: f64 = k.iter().sum();
    k.iter_mut().for_each(|x| *x /= sum);
    k
}

/// The combined kernel `(1 + s) G_c − s G_s` (odd length, symmetric, sums to 1).
pub fn kernel(model: &Inhibition, ppd: f64) -> Vec<f64> {
    let (sc, ss) = model.sigmas_px(ppd);
    let gc = gaussian(sc);
    let gs = gaussian(ss);
    let r = gs.len().max(gc.len()) / 2;
    let mut k = vec![0.0; 2 * r + 1];
    for (g, w) in [(&gc, 1.0 + model.strength), (&gs, -model.strength)] {
        let off = r - g.len() / 2;
        for (i, x) in g.iter().enumerate() {
            k[off + i] += w * x;
        }
    }
    k
}

/// Convolve `n` samples read by `get(i)` with a symmetric kernel, clamping at the ends (the
/// border value continues outward, so a plateau touching the border shows no band there).
fn convolve(n: usize, k: &[f64], get: impl Fn(usize) -> f64, mut put: impl FnMut(usize, f64)) {
    let r = (k.len() / 2) as i64;
    for i in 0..n as i64 {
        let mut acc = 0.0;
        for (j, w) in k.iter().enumerate() {
            let s = (i + j as i64 - r).clamp(0, n as i64 - 1);
            acc += w * get(s as usize);
        }
        put(i as usize, acc);
    }
}

/// Perceived brightness of a 1-D luminance profile (one sample per pixel).
pub fn perceive_1d(luminance: &[f64], model: &Inhibition, ppd: f64) -> Vec<f64> {
    let k = kernel(model, ppd);
    let mut out = vec![0.0; luminance.len()];
    convolve(luminance.len(), &k, |i| luminance[i], |i, v| out[i] = v);
    out
}

/// Perceived brightness of a `width × height` luminance image (row 0 first). Separable: the
/// model's kernel is a sum of two separable Gaussians, so each is applied along rows, then
/// columns, and the two results combined.
pub fn perceive_2d(
    luminance: &[f32],
    width: usize,
    height: usize,
    model: &Inhibition,
    ppd: f64,
) -> Vec<f32> {
    let (sc, ss) = model.sigmas_px(ppd);
    let blur = |sigma: f64| -> Vec<f64> {
        let g = gaussian(sigma);
        let mut rows = vec![0.0f64; width * height];
        for y in 0..height {
            let base = y * width;
            convolve(
                width,
                &g,
                |x| luminance[base + x] as f64,
                |x, v| rows[base + x] = v,
            );
        }
        let mut out = vec![0.0f64; width * height];
        for x in 0..width {
            convolve(
                height,
                &g,
                |y| rows[y * width + x],
                |y, v| out[y * width + x] = v,
            );
        }
        out
    };
    let c = blur(sc);
    let s = blur(ss);
    c.iter()
        .zip(&s)
        .map(|(c, s)| ((1.0 + model.strength) * c - model.strength * s) as f32)
        .collect()
}

/// `values` with every pixel where `known` is false replaced by the value of the nearest known
/// pixel (4-connected breadth-first order from all known pixels at once; ties go to the pixel
/// reached first, scanning known pixels in row order). Used so that a silhouette against the
/// background does not add its own (Chevreul) band to the Mach bands measured on the surface.
/// An image with no known pixel is returned unchanged.
pub fn fill_from_nearest(values: &[f32], known: &[bool], width: usize, height: usize) -> Vec<f32> {
    let mut out = values.to_vec();
    let mut done = known.to_vec();
    let mut queue: std::collections::VecDeque<usize> =
        (0..width * height).filter(|&i| known[i]).collect();
    while let Some(i) = queue.pop_front() {
        let (x, y) = (i % width, i / width);
        let mut visit = |j: usize| {
            if !done[j] {
                done[j] = true;
                out[j] = out[i];
                queue.push_back(j);
            }
        };
        if x > 0 {
            visit(i - 1);
        }
        if x + 1 < width {
            visit(i + 1);
        }
        if y > 0 {
            visit(i - width);
        }
        if y + 1 < height {
            visit(i + width);
        }
    }
    out
}
