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
///
/// Where the image is one value `v` (the value of its first pixel) beyond the kernel's reach of
/// every other value, each blur is the same sum of `v`s at every pixel, so it is computed once
/// and copied: the result is bit for bit the blur of every pixel (the background around a mesh
/// costs nothing).
pub fn perceive_2d(
    luminance: &[f32],
    width: usize,
    height: usize,
    model: &Inhibition,
    ppd: f64,
) -> Vec<f32> {
    let varying = luminance
        .first()
        .and_then(|v| bounding_window(width, height, |i| luminance[i].to_bits() != v.to_bits()));
    let (sc, ss) = model.sigmas_px(ppd);
    let blur = |sigma: f64| {
        let g = gaussian(sigma);
        let r = g.len() / 2;
        let v = luminance.first().map_or(0.0, |&v| v as f64);
        let outside = constant_blur(v, &g);
        let win = varying.map_or(Window::EMPTY, |b| b.grown(r, width, height));
        blur_window(luminance, width, height, &g, win, outside)
    };
    combine(&blur(sc), &blur(ss), model)
}

/// [`perceive_2d`] at the pixels of `win` only (bit for bit the same values there); NaN
/// elsewhere. For a caller that reads the perceived image only inside a window (the surface's
/// bounding box), so the blurs skip what lies beyond it.
pub fn perceive_2d_within(
    luminance: &[f32],
    width: usize,
    height: usize,
    model: &Inhibition,
    ppd: f64,
    win: Window,
) -> Vec<f32> {
    let (sc, ss) = model.sigmas_px(ppd);
    let blur = |sigma: f64| blur_window(luminance, width, height, &gaussian(sigma), win, f64::NAN);
    combine(&blur(sc), &blur(ss), model)
}

/// `(1 + s) · centre − s · surround`, per pixel.
fn combine(c: &[f64], s: &[f64], model: &Inhibition) -> Vec<f32> {
    c.iter()
        .zip(s)
        .map(|(c, s)| ((1.0 + model.strength) * c - model.strength * s) as f32)
        .collect()
}

/// A rectangle of pixels, columns `x0..x1` of rows `y0..y1` (ends exclusive).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// First column.
    pub x0: usize,
    /// One past the last column.
    pub x1: usize,
    /// First row.
    pub y0: usize,
    /// One past the last row.
    pub y1: usize,
}

impl Window {
    /// No pixel.
    pub const EMPTY: Self = Self {
        x0: 0,
        x1: 0,
        y0: 0,
        y1: 0,
    };

    /// Whether the window holds no pixel.
    pub fn is_empty(&self) -> bool {
        self.x0 >= self.x1 || self.y0 >= self.y1
    }

    /// The window grown by `r` pixels on every side, within a `width × height` image.
    pub fn grown(&self, r: usize, width: usize, height: usize) -> Self {
        Self {
            x0: self.x0.saturating_sub(r),
            x1: (self.x1 + r).min(width),
            y0: self.y0.saturating_sub(r),
            y1: (self.y1 + r).min(height),
        }
    }
}

/// The smallest window holding every pixel `i` (row-major in a `width × height` image) for
/// which `pick(i)` holds; `None` when there is none.
pub fn bounding_window(
    width: usize,
    height: usize,
    pick: impl Fn(usize) -> bool,
) -> Option<Window> {
    let mut win: Option<Window> = None;
    for y in 0..height {
        let row = y * width;
        let Some(first) = (0..width).find(|&x| pick(row + x)) else {
            continue;
        };
        let last = (first..width)
            .rev()
            .find(|&x| pick(row + x))
            .unwrap_or(first);
        let w = win.get_or_insert(Window {
            x0: first,
            x1: last + 1,
            y0: y,
            y1: y + 1,
        });
        w.x0 = w.x0.min(first);
        w.x1 = w.x1.max(last + 1);
        w.y1 = y + 1;
    }
    win
}

/// The separable blur by `g` of an image that is `v` everywhere: the row pass's sum of the taps
/// times `v` (j ascending, from 0), then the column pass's sum of the taps times that.
fn constant_blur(v: f64, g: &[f64]) -> f64 {
    let row = g.iter().fold(0.0, |acc, w| acc + w * v);
    g.iter().fold(0.0, |acc, w| acc + w * row)
}

/// Outputs computed together by the blur passes, each sum kept in a register across the taps.
const BLOCK: usize = 8;

/// `out[i] = Σ_j g[j] · line[at + i + j]` (j ascending, from 0.0) for every `i` of `out`: a
/// block of [`BLOCK`] outputs at a time.
#[inline]
fn taps_along(line: &[f64], at: usize, g: &[f64], out: &mut [f64]) {
    let mut chunks = out.chunks_exact_mut(BLOCK);
    let mut i = at;
    for chunk in &mut chunks {
        let mut a = [0.0f64; BLOCK];
        for (j, &w) in g.iter().enumerate() {
            let src: &[f64; BLOCK] = line[i + j..i + j + BLOCK].try_into().expect("a block");
            for k in 0..BLOCK {
                a[k] += w * src[k];
            }
        }
        chunk.copy_from_slice(&a);
        i += BLOCK;
    }
    for (k, o) in chunks.into_remainder().iter_mut().enumerate() {
        let mut a = 0.0f64;
        for (j, &w) in g.iter().enumerate() {
            a += w * line[i + k + j];
        }
        *o = a;
    }
}

/// `luminance` blurred by the separable kernel `g` along rows, then along columns (ends
/// clamped as in `convolve`), at the pixels of `win`; `outside` everywhere else.
///
/// Every output is the sum `convolve` forms, tap by tap in the same order (j ascending, from
/// 0.0), so the values are bit for bit those of a pixel-by-pixel pass; only the order in which
/// independent sums advance differs. The row pass copies each row into a line padded by the
/// kernel's radius with its end values (the clamped reads of `convolve`), for the rows the
/// window's column sums read (`win` grown by the radius, clamped) and its columns only; the
/// column pass sums those rows for each output row. Both keep [`BLOCK`] neighbouring sums in
/// registers across the taps instead of reading and writing them at every tap.
fn blur_window(
    luminance: &[f32],
    width: usize,
    height: usize,
    g: &[f64],
    win: Window,
    outside: f64,
) -> Vec<f64> {
    let mut out = vec![outside; width * height];
    let win = Window {
        x1: win.x1.min(width),
        y1: win.y1.min(height),
        ..win
    };
    if win.is_empty() {
        return out;
    }
    let r = g.len() / 2;
    let ww = win.x1 - win.x0;
    let (ry0, ry1) = (win.y0.saturating_sub(r), (win.y1 + r).min(height));
    let mut rows = vec![0.0f64; ww * (ry1 - ry0)];
    let mut line = vec![0.0f64; width + 2 * r];
    for y in ry0..ry1 {
        let src = &luminance[y * width..(y + 1) * width];
        for (i, d) in line.iter_mut().enumerate() {
            *d = src[i.saturating_sub(r).min(width - 1)] as f64;
        }
        let acc = &mut rows[(y - ry0) * ww..(y - ry0 + 1) * ww];
        taps_along(&line, win.x0, g, acc);
    }
    let r = r as i64;
    let mut col = vec![0.0f64; ww];
    // Tap j of output row y reads the row-pass row `at[j]` (clamped), as (weight, offset).
    let mut taps: Vec<(f64, usize)> = vec![(0.0, 0); g.len()];
    for y in win.y0..win.y1 {
        for (j, (t, &w)) in taps.iter_mut().zip(g).enumerate() {
            let s = (y as i64 + j as i64 - r).clamp(0, height as i64 - 1) as usize - ry0;
            *t = (w, s * ww);
        }
        let mut chunks = col.chunks_exact_mut(BLOCK);
        let mut x = 0;
        for chunk in &mut chunks {
            let mut a = [0.0f64; BLOCK];
            for &(w, at) in &taps {
                let src: &[f64; BLOCK] = rows[at + x..at + x + BLOCK].try_into().expect("a block");
                for k in 0..BLOCK {
                    a[k] += w * src[k];
                }
            }
            chunk.copy_from_slice(&a);
            x += BLOCK;
        }
        for (k, o) in chunks.into_remainder().iter_mut().enumerate() {
            let mut a = 0.0f64;
            for &(w, at) in &taps {
                a += w * rows[at + x + k];
            }
            *o = a;
        }
        out[y * width + win.x0..y * width + win.x1].copy_from_slice(&col);
    }
    out
}

/// `luminance` blurred by `g` at every pixel (see [`blur_window`]).
#[cfg(test)]
fn separable_blur(luminance: &[f32], width: usize, height: usize, g: &[f64]) -> Vec<f64> {
    let all = Window {
        x0: 0,
        x1: width,
        y0: 0,
        y1: height,
    };
    blur_window(luminance, width, height, g, all, f64::NAN)
}

/// `values` with every pixel where `known` is false replaced by the value of the nearest known
/// pixel (4-connected breadth-first order from all known pixels at once; ties go to the pixel
/// reached first, scanning known pixels in row order). Used so that a silhouette against the
/// background does not add its own (Chevreul) band to the Mach bands measured on the surface.
/// An image with no known pixel is returned unchanged.
pub fn fill_from_nearest(values: &[f32], known: &[bool], width: usize, height: usize) -> Vec<f32> {
    let mut out = values.to_vec();
    let mut done = known.to_vec();
    // First in, first out: every pixel enters once, so a vector read from the front serves.
    let mut queue: Vec<usize> = Vec::with_capacity(width * height);
    queue.extend((0..width * height).filter(|&i| known[i]));
    let mut head = 0;
    while let Some(&i) = queue.get(head) {
        head += 1;
        let (x, y) = (i % width, i / width);
        let mut visit = |j: usize| {
            if !done[j] {
                done[j] = true;
                out[j] = out[i];
                queue.push(j);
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

/// How far the model's kernel reaches, pixels: a pixel this close to another feels it (the
/// kernel's half-width, ⌈4σ_s⌉).
pub fn reach_px(model: &Inhibition, ppd: f64) -> usize {
    kernel(model, ppd).len() / 2
}

/// The Mach bands at an edge, signed, one per side: on the side whose value at the edge is higher
/// the band is the largest `perceived − actual` there (positive: a bright band beyond the actual
/// profile), on the lower side the smallest (negative: a dark band). A step blurred by the centre
/// Gaussian gives the opposite signs right next to the edge (the high side looks darker than it
/// is, the low side brighter); those are not Mach bands, and taking the extreme of the Mach sign
/// on each side leaves them out. At a pure slope jump (no step) the band has the same sign on
/// both sides, and whichever side is called higher finds it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SideBands {
    /// Largest `perceived − actual` on the higher side (> 0: a bright band).
    pub high: f64,
    /// Smallest `perceived − actual` on the lower side (< 0: a dark band).
    pub low: f64,
}

impl SideBands {
    /// From the `perceived − actual` samples of the higher and of the lower side (empty sides
    /// give 0).
    pub fn new(high_side: &[f64], low_side: &[f64]) -> Self {
        Self {
            high: if high_side.is_empty() {
                0.0
            } else {
                high_side.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            },
            low: if low_side.is_empty() {
                0.0
            } else {
                low_side.iter().copied().fold(f64::INFINITY, f64::min)
            },
        }
    }

    /// The bright band, ≥ 0.
    pub fn overshoot(&self) -> f64 {
        self.high.max(0.0)
    }

    /// The dark band, ≥ 0.
    pub fn undershoot(&self) -> f64 {
        (-self.low).max(0.0)
    }
}

/// Chessboard distance (pixels) from every pixel to the nearest pixel where `covered` is false
/// (`u32::MAX` when every pixel is covered), by the two raster passes of the 3×3 unit mask (the
/// four neighbours before a pixel forward, the four after it backward): the sequential distance
/// transform of Rosenfeld and Pfaltz (1966), exact for the chessboard distance, and the same
/// values as a breadth-first search over the eight neighbours from every uncovered pixel.
pub fn distance_to_uncovered(covered: &[bool], width: usize, height: usize) -> Vec<u32> {
    let mut dist: Vec<u32> = covered
        .iter()
        .map(|&c| if c { u32::MAX } else { 0 })
        .collect();
    let at = |d: &[u32], x: usize, y: usize| d[y * width + x].saturating_add(1);
    for y in 0..height {
        for x in 0..width {
            let mut m = dist[y * width + x];
            if x > 0 {
                m = m.min(at(&dist, x - 1, y));
            }
            if y > 0 {
                m = m.min(at(&dist, x, y - 1));
                if x > 0 {
                    m = m.min(at(&dist, x - 1, y - 1));
                }
                if x + 1 < width {
                    m = m.min(at(&dist, x + 1, y - 1));
                }
            }
            dist[y * width + x] = m;
        }
    }
    for y in (0..height).rev() {
        for x in (0..width).rev() {
            let mut m = dist[y * width + x];
            if x + 1 < width {
                m = m.min(at(&dist, x + 1, y));
            }
            if y + 1 < height {
                m = m.min(at(&dist, x, y + 1));
                if x + 1 < width {
                    m = m.min(at(&dist, x + 1, y + 1));
                }
                if x > 0 {
                    m = m.min(at(&dist, x - 1, y + 1));
                }
            }
            dist[y * width + x] = m;
        }
    }
    dist
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tap-by-tap row pass and the row-wise column pass of `separable_blur` give the same
    /// bits as blurring each row and then each column on its own with `convolve` (the same taps
    /// summed in the same order), on an image with edges, a gradient and borders the kernels
    /// reach past (on both sides at once in the small image).
    #[test]
    fn the_blur_equals_the_column_by_column_blur_bit_for_bit() {
        // The second image is narrower and shorter than the surround kernel's radius.
        for (w, h) in [(97, 29), (7, 5)] {
            let lum: Vec<f32> = (0..w * h)
                .map(|i| {
                    let (x, y) = ((i % w) as f32, (i / w) as f32);
                    if x < 11.0 {
                        0.2
                    } else {
                        0.7 - 0.013 * y + 0.004 * x * (y % 3.0)
                    }
                })
                .collect();
            let model = Inhibition::DEFAULT;
            let ppd = 30.0;
            let (sc, ss) = model.sigmas_px(ppd);
            for sigma in [sc, ss] {
                let g = gaussian(sigma);
                let want: Vec<u64> = blur_by_pixels(&lum, w, h, sigma)
                    .iter()
                    .map(|v| v.to_bits())
                    .collect();
                let got: Vec<u64> = separable_blur(&lum, w, h, &g)
                    .iter()
                    .map(|v| v.to_bits())
                    .collect();
                assert_eq!(got, want, "{w}×{h}, sigma {sigma}");
            }
        }
    }

    /// The Gaussian of `sigma` as the model defines it, pixel by pixel: along every row, then
    /// every column, with `convolve`.
    fn blur_by_pixels(lum: &[f32], w: usize, h: usize, sigma: f64) -> Vec<f64> {
        let g = gaussian(sigma);
        let mut rows = vec![0.0f64; w * h];
        for y in 0..h {
            convolve(w, &g, |x| lum[y * w + x] as f64, |x, v| rows[y * w + x] = v);
        }
        let mut out = vec![0.0f64; w * h];
        for x in 0..w {
            convolve(h, &g, |y| rows[y * w + x], |y, v| out[y * w + x] = v);
        }
        out
    }

    /// The perceived image as the model defines it, pixel by pixel ([`blur_by_pixels`]).
    fn perceive_by_pixels(
        lum: &[f32],
        w: usize,
        h: usize,
        model: &Inhibition,
        ppd: f64,
    ) -> Vec<f32> {
        let (sc, ss) = model.sigmas_px(ppd);
        combine(
            &blur_by_pixels(lum, w, h, sc),
            &blur_by_pixels(lum, w, h, ss),
            model,
        )
    }

    /// `perceive_2d` (which computes the blurs only near the pixels that differ from the
    /// first, and copies one sum elsewhere) and `perceive_2d_within` (inside its window) give
    /// the bits of the pixel-by-pixel perception: on a disc on a uniform background far from
    /// the border, one touching the border, one filling the image, a uniform image, and an
    /// image smaller than the surround's reach.
    #[test]
    fn the_perception_skips_the_uniform_background_with_the_same_bits() {
        let model = Inhibition::DEFAULT;
        let ppd = 60.0;
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
        for (w, h, cx, cy, rad, bg) in [
            (160, 120, 80.0, 60.0, 20.0, 0.0f32),
            (160, 120, 150.0, 10.0, 30.0, 0.25),
            (60, 50, 30.0, 25.0, 100.0, 0.1),
            (40, 30, 0.0, 0.0, -1.0, 0.6),
            (9, 7, 4.0, 3.0, 2.0, 0.0),
        ] {
            let lum: Vec<f32> = (0..w * h)
                .map(|i| {
                    let (x, y) = ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
                    let d = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt();
                    if d < rad {
                        0.3 + 0.004 * x - 0.002 * y
                    } else {
                        bg
                    }
                })
                .collect();
            let want = perceive_by_pixels(&lum, w, h, &model, ppd);
            assert_eq!(
                bits(&perceive_2d(&lum, w, h, &model, ppd)),
                bits(&want),
                "{w}×{h}"
            );
            let win = Window {
                x0: w / 4,
                x1: w - w / 5,
                y0: h / 3,
                y1: h - 1,
            };
            let within = perceive_2d_within(&lum, w, h, &model, ppd, win);
            for y in 0..h {
                for x in 0..w {
                    let i = y * w + x;
                    if (win.x0..win.x1).contains(&x) && (win.y0..win.y1).contains(&y) {
                        assert_eq!(within[i].to_bits(), want[i].to_bits(), "({x}, {y})");
                    } else {
                        assert!(within[i].is_nan(), "({x}, {y})");
                    }
                }
            }
        }
    }

    /// A step from `lo` to `hi` at pixel `at` of `n`, perceived, as (perceived − actual) on the
    /// low side (pixels before `at`, nearest first) and on the high side (from `at` on).
    fn step_sides(lo: f64, hi: f64, at: usize, n: usize, ppd: f64) -> (Vec<f64>, Vec<f64>) {
        let a: Vec<f64> = (0..n).map(|i| if i < at { lo } else { hi }).collect();
        let p = perceive_1d(&a, &Inhibition::DEFAULT, ppd);
        let d: Vec<f64> = p.iter().zip(&a).map(|(p, a)| p - a).collect();
        let low: Vec<f64> = (0..at).rev().map(|i| d[i]).collect();
        let high: Vec<f64> = (at..n).map(|i| d[i]).collect();
        (low, high)
    }

    #[test]
    fn step_bands_have_the_mach_sign_and_leave_the_blur_out() {
        let (low, high) = step_sides(0.2, 0.8, 100, 200, 60.0);
        let b = SideBands::new(&high, &low);
        // Bright band on the high side, dark on the low, equal by the kernel's symmetry.
        assert!(b.high > 0.0 && b.low < 0.0, "{b:?}");
        assert!((b.high + b.low).abs() < 1e-12, "{b:?}");
        // Right at the edge the blur has the opposite signs, and is larger than the band: the
        // old measure (largest |perceived − actual| on either side) took it.
        assert!(high[0] < 0.0 && low[0] > 0.0);
        let either = high.iter().chain(&low).fold(0.0f64, |m, d| m.max(d.abs()));
        assert!(either > b.overshoot(), "{either} vs {}", b.overshoot());
        // The band peaks beyond the first pixel.
        let at = high
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap()
            .0;
        assert!(at >= 1, "peak at {at}");
        assert!(b.overshoot() > 0.0 && b.undershoot() > 0.0);
    }

    #[test]
    fn a_convex_knee_makes_a_bright_band_on_both_sides() {
        // Ramp up to pixel 100, flat after: a concave-down knee, one bright band. The sides are
        // the analyzer's window, 3 surround σ (18 px at 60 px/°), away from the array's ends.
        let a: Vec<f64> = (0..200).map(|i| (i.min(100) as f64) * 0.004).collect();
        let p = perceive_1d(&a, &Inhibition::DEFAULT, 60.0);
        let d: Vec<f64> = p.iter().zip(&a).map(|(p, a)| p - a).collect();
        let before: Vec<f64> = (82..100).rev().map(|i| d[i]).collect();
        let after: Vec<f64> = (100..118).map(|i| d[i]).collect();
        let b = SideBands::new(&after, &before);
        assert!(b.overshoot() > 0.0);
        assert!(b.overshoot() > 5.0 * b.undershoot(), "{b:?}");
    }

    #[test]
    fn distance_to_uncovered_is_the_chessboard_distance() {
        let (w, h) = (7usize, 5usize);
        let covered: Vec<bool> = (0..w * h).map(|i| i != 2 * w + 3).collect();
        let d = distance_to_uncovered(&covered, w, h);
        for y in 0..h {
            for x in 0..w {
                let e = (x as i64 - 3).abs().max((y as i64 - 2).abs()) as u32;
                assert_eq!(d[y * w + x], e, "({x}, {y})");
            }
        }
        assert!(
            distance_to_uncovered(&[true; 4], 2, 2)
                .iter()
                .all(|&v| v == u32::MAX)
        );
        // Scattered holes and a blob, against the minimum over every uncovered pixel.
        let (w, h) = (23usize, 17usize);
        let mut state = 12345u32;
        let covered: Vec<bool> = (0..w * h)
            .map(|i| {
                state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                let (x, y) = (i % w, i / w);
                !((state >> 16).is_multiple_of(29) || (x > 14 && y > 10 && x + y < 30))
            })
            .collect();
        let d = distance_to_uncovered(&covered, w, h);
        for i in 0..w * h {
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            let e = (0..w * h)
                .filter(|&j| !covered[j])
                .map(|j| ((j % w) as i64 - x).abs().max(((j / w) as i64 - y).abs()))
                .min()
                .unwrap() as u32;
            assert_eq!(d[i], e, "({x}, {y})");
        }
    }

    #[test]
    fn reach_is_four_surround_sigmas() {
        assert_eq!(reach_px(&Inhibition::DEFAULT, 60.0), 24);
    }
}
