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
use shadelab_core::SimdPath;
use shadelab_core::arch::{Isa, Multiversioned, dispatch};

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
    let Some(&first) = luminance.first() else {
        return Vec::new();
    };
    let kernels = Kernels::new(model, ppd);
    let v = first as f64;
    let outside = kernels.combine(
        constant_blur(v, &kernels.centre),
        constant_blur(v, &kernels.surround),
    );
    let mut out = vec![outside; width * height];
    let varying = bounding_window(width, height, |i| luminance[i].to_bits() != first.to_bits());
    if let Some(b) = varying {
        let win = b.grown(kernels.radius(), width, height);
        kernels.perceive_into(luminance, width, height, win, None, &mut out, |p, _| p);
    }
    out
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
    let mut out = vec![f32::NAN; width * height];
    perceive_2d_into(luminance, width, height, model, ppd, win, &mut out);
    out
}

/// [`perceive_2d_within`] written into `out` (`width × height`) at the pixels of `win`; the
/// rest of `out` is left as it is. For a caller that gathers several windows into one image.
pub fn perceive_2d_into(
    luminance: &[f32],
    width: usize,
    height: usize,
    model: &Inhibition,
    ppd: f64,
    win: Window,
    out: &mut [f32],
) {
    Kernels::new(model, ppd).perceive_into(luminance, width, height, win, None, out, |p, _| p);
}

/// `perceived − actual` ([`perceive_2d_within`] minus `luminance`, each rounded to `f32` as
/// there) at the pixels of `win`; NaN elsewhere.
pub fn band_within(
    luminance: &[f32],
    width: usize,
    height: usize,
    model: &Inhibition,
    ppd: f64,
    win: Window,
) -> Vec<f32> {
    band_within_rows(luminance, width, height, model, ppd, win, None)
}

/// [`band_within`] at the pixels of `win` that `need` names (when given): `need[y − win.y0]`
/// is the range of columns, in window coordinates, wanted on image row `y` (within the image).
/// The same bits there; NaN elsewhere. For a caller that reads the band only on the surface
/// (the covered pixels of each row), so the blurs skip the box's corners.
pub fn band_within_rows(
    luminance: &[f32],
    width: usize,
    height: usize,
    model: &Inhibition,
    ppd: f64,
    win: Window,
    need: Option<&[(usize, usize)]>,
) -> Vec<f32> {
    let mut out = vec![f32::NAN; width * height];
    Kernels::new(model, ppd).perceive_into(
        luminance,
        width,
        height,
        win,
        need,
        &mut out,
        |p, l| p - l,
    );
    out
}

/// The model's two Gaussians at a viewing distance.
struct Kernels {
    centre: Vec<f64>,
    surround: Vec<f64>,
    strength: f64,
}

impl Kernels {
    fn new(model: &Inhibition, ppd: f64) -> Self {
        let (sc, ss) = model.sigmas_px(ppd);
        Self {
            centre: gaussian(sc),
            surround: gaussian(ss),
            strength: model.strength,
        }
    }

    /// The larger kernel radius.
    fn radius(&self) -> usize {
        self.centre.len().max(self.surround.len()) / 2
    }

    /// `(1 + s) · centre − s · surround`.
    #[inline]
    fn combine(&self, c: f64, s: f64) -> f32 {
        ((1.0 + self.strength) * c - self.strength * s) as f32
    }

    /// `out[i] = then(perceived, luminance[i])` at every pixel `i` of `win` (clamped to the
    /// image), or only at those `need` names (per window row, a range of the window's
    /// columns; see [`blur_window`]); the rest of `out` is left as it is.
    fn perceive_into(
        &self,
        luminance: &[f32],
        width: usize,
        height: usize,
        win: Window,
        need: Option<&[(usize, usize)]>,
        out: &mut [f32],
        then: impl Fn(f32, f32) -> f32,
    ) {
        let win = Window {
            x1: win.x1.min(width),
            y1: win.y1.min(height),
            ..win
        };
        if win.is_empty() {
            return;
        }
        let ww = win.x1 - win.x0;
        let all: Vec<(usize, usize)>;
        let need = match need {
            Some(n) => n,
            None => {
                all = vec![(0, ww); win.y1 - win.y0];
                &all
            }
        };
        blur_window(
            luminance,
            width,
            height,
            [&self.centre, &self.surround],
            win,
            need,
            |y, (a, b), [c, s]| {
                let at = y * width + win.x0;
                for (((o, &l), &c), &s) in out[at + a..at + b]
                    .iter_mut()
                    .zip(&luminance[at + a..at + b])
                    .zip(&c[a..b])
                    .zip(&s[a..b])
                {
                    *o = then(self.combine(c, s), l);
                }
            },
        );
    }
}

/// `(1 + s) · centre − s · surround`, per pixel.
#[cfg(test)]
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

    /// Whether pixel (`x`, `y`) lies inside.
    #[inline]
    pub fn contains(&self, x: usize, y: usize) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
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

/// `out[i] = Σ_j g[j] · line[i + j]` (j ascending, from 0.0) for every `i` of `out`: a
/// block of 4 × [`BLOCK`] outputs at a time, then of [`BLOCK`], then one by one. `line` holds
/// at least `out.len() + g.len() − 1` samples.
#[inline(always)]
fn taps_along(line: &[f64], g: &[f64], out: &mut [f64]) {
    let mut i = 0;
    let mut wide = out.chunks_exact_mut(4 * BLOCK);
    for chunk in &mut wide {
        taps_along_block::<{ 4 * BLOCK }>(&line[i..], g, chunk);
        i += 4 * BLOCK;
    }
    let rest = wide.into_remainder();
    let mut blocks = rest.chunks_exact_mut(BLOCK);
    for chunk in &mut blocks {
        taps_along_block::<BLOCK>(&line[i..], g, chunk);
        i += BLOCK;
    }
    let n = g.len();
    for (k, o) in blocks.into_remainder().iter_mut().enumerate() {
        let mut a = 0.0f64;
        for (&w, &x) in g.iter().zip(&line[i + k..i + k + n]) {
            a += w * x;
        }
        *o = a;
    }
}

/// [`taps_along`] of `C` outputs (`out.len()`), their sums kept in registers across the taps.
#[inline(always)]
fn taps_along_block<const C: usize>(line: &[f64], g: &[f64], out: &mut [f64]) {
    let mut a = [0.0f64; C];
    for (&w, src) in g.iter().zip(line[..C + g.len() - 1].windows(C)) {
        for k in 0..C {
            a[k] += w * src[k];
        }
    }
    out.copy_from_slice(&a);
}

/// The column pass of one kernel `g` for output rows `y` and `y + 1` (`two`) at once, columns
/// `x..x + out0.len()` of the row-pass buffer `rows` (`ww` wide): output row `y` sums tap `t`
/// (weight `g[t]`) from the row at offset `offs[t]`, output row `y + 1` tap `t` from
/// `offs[t + 1]`, so the two share every row they read. Each sum is the column pass of one
/// pixel: its taps in ascending order, from 0.0. `C` columns (a block kept in registers across
/// the taps) when `out0` has `C`, fewer one by one.
#[inline(always)]
fn taps_across<const C: usize>(
    rows: &[f64],
    offs: &[usize],
    g: &[f64],
    x: usize,
    out0: &mut [f64],
    out1: Option<&mut [f64]>,
) {
    let n = g.len();
    let m = out0.len();
    match out1 {
        Some(out1) if m == C => {
            let (mut a0, mut a1) = ([0.0f64; C], [0.0f64; C]);
            let s = &rows[offs[0] + x..][..C];
            for k in 0..C {
                a0[k] += g[0] * s[k];
            }
            for ((&off, &w0), &w1) in offs[1..n].iter().zip(&g[1..]).zip(&g[..n - 1]) {
                let s = &rows[off + x..][..C];
                for k in 0..C {
                    a0[k] += w0 * s[k];
                    a1[k] += w1 * s[k];
                }
            }
            let s = &rows[offs[n] + x..][..C];
            for k in 0..C {
                a1[k] += g[n - 1] * s[k];
            }
            out0.copy_from_slice(&a0);
            out1.copy_from_slice(&a1);
        }
        Some(out1) => {
            for k in 0..m {
                let mut a = 0.0f64;
                for (&off, &w) in offs[..n].iter().zip(g) {
                    a += w * rows[off + x + k];
                }
                out0[k] = a;
                let mut a = 0.0f64;
                for (&off, &w) in offs[1..=n].iter().zip(g) {
                    a += w * rows[off + x + k];
                }
                out1[k] = a;
            }
        }
        None if m == C => {
            let mut a = [0.0f64; C];
            for (&off, &w) in offs[..n].iter().zip(g) {
                let s = &rows[off + x..][..C];
                for k in 0..C {
                    a[k] += w * s[k];
                }
            }
            out0.copy_from_slice(&a);
        }
        None => {
            for k in 0..m {
                let mut a = 0.0f64;
                for (&off, &w) in offs[..n].iter().zip(g) {
                    a += w * rows[off + x + k];
                }
                out0[k] = a;
            }
        }
    }
}

/// `luminance` blurred by each separable kernel of `gs` along rows, then along columns (ends
/// clamped as in `convolve`), at the pixels of `win` (within the image, not empty) that `need`
/// names: `need[y − win.y0]` is the range of columns (window coordinates, `..ww`) wanted on
/// window row `y`. Each image row `y` of the window with a want is given to `sink` with its
/// want and, per kernel, the blurred row (`ww` values, window columns; its values beyond the
/// want mean nothing), in row order.
///
/// Every output is the sum `convolve` forms, tap by tap in the same order (j ascending, from
/// 0.0), so the values are bit for bit those of a pixel-by-pixel pass; only the order in which
/// independent sums advance differs. The row pass copies the part of each row the window's
/// taps read into a line padded with the row's end values (the clamped reads of `convolve`),
/// for the rows the window's column sums read (`win` grown by the radius, clamped), and sums
/// on each such row only the columns that a wanted pixel within the kernel's radius of it
/// reads (a column sum at row `y` reads rows `y − r ..= y + r`, clamped: within `r` of `y`);
/// the column pass sums those rows for two output rows at a time, over the columns either of
/// the two wants. Both keep [`BLOCK`] neighbouring sums in registers across the taps instead of
/// reading and writing them at every tap.
///
/// The passes are compiled once per vector unit (`shadelab_core::arch::dispatch`) and run on
/// the process's widest path: every path sums the same products in the same order (f64
/// multiplies and adds, never fused), so the values do not depend on the path.
fn blur_window<const K: usize, S: FnMut(usize, (usize, usize), [&[f64]; K])>(
    luminance: &[f32],
    width: usize,
    height: usize,
    gs: [&[f64]; K],
    win: Window,
    need: &[(usize, usize)],
    sink: S,
) {
    blur_window_on(
        Isa::new(SimdPath::Widest),
        Blur {
            luminance,
            width,
            height,
            gs,
            win,
            need,
            sink,
        },
    )
}

/// [`blur_window`]'s arguments, as the loop compiled per vector unit takes them.
struct Blur<'a, const K: usize, S> {
    luminance: &'a [f32],
    width: usize,
    height: usize,
    gs: [&'a [f64]; K],
    win: Window,
    need: &'a [(usize, usize)],
    sink: S,
}

/// [`blur_window`] on the vector unit `isa` (the baseline copy when `None`).
fn blur_window_on<const K: usize, S: FnMut(usize, (usize, usize), [&[f64]; K])>(
    isa: Option<Isa>,
    job: Blur<'_, K, S>,
) {
    match isa {
        Some(isa) => dispatch(isa, job),
        None => job.run(),
    }
}

/// The body of [`blur_window`], inlined into each vector unit's copy.
impl<const K: usize, S: FnMut(usize, (usize, usize), [&[f64]; K])> Multiversioned
    for Blur<'_, K, S>
{
    type Output = ();

    #[inline(always)]
    fn run(self) -> Self::Output {
        let Blur {
            luminance,
            width,
            height,
            gs,
            win,
            need,
            mut sink,
        } = self;
        let ww = win.x1 - win.x0;
        let wh = win.y1 - win.y0;
        debug_assert_eq!(need.len(), wh);
        let rmax = gs.iter().map(|g| g.len() / 2).max().unwrap_or(0);
        // The padded line: row samples x0 − rmax .. x1 + rmax, clamped to the row.
        let lo = win.x0 as isize - rmax as isize;
        let mut line = vec![0.0f64; ww + 2 * rmax];
        let spans = gs.map(|g| {
            let r = g.len() / 2;
            (win.y0.saturating_sub(r), (win.y1 + r).min(height))
        });
        // The union of two column ranges (an empty one adds nothing).
        let union = |a: (usize, usize), b: (usize, usize)| {
            if a.0 >= a.1 {
                b
            } else if b.0 >= b.1 {
                a
            } else {
                (a.0.min(b.0), a.1.max(b.1))
            }
        };
        // Per kernel, the columns each row-pass row must hold: the union of the wants of the
        // output rows within the kernel's radius (`union`'s, with an empty want as
        // (usize::MAX, 0), which `min`/`max` leave out, and an empty union as (0, 0)).
        let wants: Vec<(usize, usize)> = need
            .iter()
            .map(|&(a, b)| if a < b { (a, b) } else { (usize::MAX, 0) })
            .collect();
        let reads: [Vec<(usize, usize)>; K] = std::array::from_fn(|k| {
            let r = gs[k].len() / 2;
            let (s0, s1) = spans[k];
            (s0..s1)
                .map(|s| {
                    let (a, b) = (s.saturating_sub(r).max(win.y0), (s + r + 1).min(win.y1));
                    let (lo, hi) = wants[a - win.y0..b - win.y0]
                        .iter()
                        .fold((usize::MAX, 0), |(lo, hi), &(x0, x1)| {
                            (lo.min(x0), hi.max(x1))
                        });
                    if lo < hi { (lo, hi) } else { (0, 0) }
                })
                .collect()
        });
        let mut rows: [Vec<f64>; K] =
            std::array::from_fn(|k| vec![0.0f64; ww * (spans[k].1 - spans[k].0)]);
        let (ry0, ry1) = spans
            .iter()
            .fold((height, 0), |(a, b), &(s0, s1)| (a.min(s0), b.max(s1)));
        for y in ry0..ry1 {
            let cols = (0..K)
                .filter(|&k| (spans[k].0..spans[k].1).contains(&y))
                .fold((0, 0), |u, k| union(u, reads[k][y - spans[k].0]));
            if cols.0 >= cols.1 {
                continue;
            }
            // line[t] = src[clamp(lo + t)] for t in cols.0 .. cols.1 + 2 rmax: the row's
            // first value before it, its last after it, the row between.
            let src = &luminance[y * width..(y + 1) * width];
            let (t0, t1) = (cols.0, cols.1 + 2 * rmax);
            let ta = ((-lo).max(0) as usize).clamp(t0, t1);
            let tb = ((width as isize - lo).max(0) as usize).clamp(ta, t1);
            line[t0..ta].fill(src[0] as f64);
            if ta < tb {
                let from = (lo + ta as isize) as usize;
                for (d, &v) in line[ta..tb].iter_mut().zip(&src[from..from + (tb - ta)]) {
                    *d = v as f64;
                }
            }
            line[tb..t1].fill(src[width - 1] as f64);
            for k in 0..K {
                let (s0, s1) = spans[k];
                if !(s0..s1).contains(&y) {
                    continue;
                }
                let (a, b) = reads[k][y - s0];
                if a >= b {
                    continue;
                }
                let r = gs[k].len() / 2;
                let acc = &mut rows[k][(y - s0) * ww + a..(y - s0) * ww + b];
                taps_along(&line[rmax - r + a..], gs[k], acc);
            }
        }
        // The column pass, two output rows at a time, every kernel for them, then the two rows
        // to the sink: per kernel one buffer of the two rows (`pair`) and the rows each tap
        // reads (`offs`). Loops, not `array::from_fn`'s closures, so that the column pass is
        // inlined into the vector unit's copy.
        let mut pair: [Vec<f64>; K] = std::array::from_fn(|_| vec![0.0f64; 2 * ww]);
        let mut offs: [Vec<usize>; K] = std::array::from_fn(|k| vec![0usize; gs[k].len() + 1]);
        for p in 0..wh.div_ceil(2) {
            let y = win.y0 + 2 * p;
            let two = y + 1 < win.y1;
            let (w0, w1) = (need[2 * p], if two { need[2 * p + 1] } else { (0, 0) });
            let cols = union(w0, w1);
            if cols.0 >= cols.1 {
                continue;
            }
            for k in 0..K {
                column_pair(
                    &rows[k],
                    gs[k],
                    spans[k].0,
                    (y, two, cols),
                    height,
                    &mut offs[k],
                    &mut pair[k],
                );
            }
            let mut at: [&[f64]; K] = [&[]; K];
            for k in 0..K {
                at[k] = &pair[k][..ww];
            }
            if w0.0 < w0.1 {
                sink(y, w0, at);
            }
            if w1.0 < w1.1 {
                for k in 0..K {
                    at[k] = &pair[k][ww..];
                }
                sink(y + 1, w1, at);
            }
        }
    }
}

/// The column pass of [`blur_window`] for one kernel `g` at output rows `y` and, when `two`,
/// `y + 1`, columns `cols` of the window: `rows` is its row pass, rows `s0..` of the image,
/// the window's width `ww` wide; the two output rows are written to `out` (`2 ww`: row `y`,
/// then row `y + 1`), `offs` (`g.len() + 1`) holds the rows the taps read.
#[inline(always)]
fn column_pair(
    rows: &[f64],
    g: &[f64],
    s0: usize,
    (y, two, cols): (usize, bool, (usize, usize)),
    height: usize,
    offs: &mut [usize],
    out: &mut [f64],
) {
    let ww = out.len() / 2;
    let (n, r) = (g.len(), (g.len() / 2) as i64);
    // Tap t of output row y reads row-pass row y + t − r, clamped; t = n only for y + 1.
    for (t, o) in offs
        .iter_mut()
        .enumerate()
        .take(if two { n + 1 } else { n })
    {
        let s = (y as i64 + t as i64 - r).clamp(0, height as i64 - 1) as usize;
        *o = (s - s0) * ww;
    }
    // Blocks of 2 × BLOCK columns, then of BLOCK, then the rest one by one.
    let (o0, o1) = out.split_at_mut(ww);
    let mut x = cols.0;
    while x < cols.1 {
        let len = if cols.1 - x >= 2 * BLOCK {
            2 * BLOCK
        } else {
            (cols.1 - x).min(BLOCK)
        };
        let c0 = &mut o0[x..x + len];
        let c1 = two.then(|| &mut o1[x..x + len]);
        if len == 2 * BLOCK {
            taps_across::<{ 2 * BLOCK }>(rows, offs, g, x, c0, c1);
        } else {
            taps_across::<BLOCK>(rows, offs, g, x, c0, c1);
        }
        x += len;
    }
}

/// `luminance` blurred by `g` at every pixel (see [`blur_window`]).
#[cfg(test)]
fn separable_blur(luminance: &[f32], width: usize, height: usize, g: &[f64]) -> Vec<f64> {
    separable_blur_on(Isa::new(SimdPath::Widest), luminance, width, height, g)
}

/// [`separable_blur`] on the vector unit `isa` (the baseline copy when `None`).
#[cfg(test)]
fn separable_blur_on(
    isa: Option<Isa>,
    luminance: &[f32],
    width: usize,
    height: usize,
    g: &[f64],
) -> Vec<f64> {
    let all = Window {
        x0: 0,
        x1: width,
        y0: 0,
        y1: height,
    };
    let need = vec![(0, width); height];
    let mut b = vec![f64::NAN; width * height];
    blur_window_on(
        isa,
        Blur {
            luminance,
            width,
            height,
            gs: [g],
            win: all,
            need: &need,
            sink: |y: usize, (x0, x1): (usize, usize), [row]: [&[f64]; 1]| {
                b[y * width + x0..y * width + x1].copy_from_slice(&row[x0..x1]);
            },
        },
    );
    b
}

/// `values` with every pixel where `known` is false replaced by the value of the nearest known
/// pixel (4-connected breadth-first order from all known pixels at once; ties go to the pixel
/// reached first, scanning known pixels in row order). Used so that a silhouette against the
/// background does not add its own (Chevreul) band to the Mach bands measured on the surface.
/// An image with no known pixel is returned unchanged.
pub fn fill_from_nearest(values: &[f32], known: &[bool], width: usize, height: usize) -> Vec<f32> {
    let all = Window {
        x0: 0,
        x1: width,
        y0: 0,
        y1: height,
    };
    fill_from_nearest_within(values, known, width, height, all)
}

/// [`fill_from_nearest`] at the pixels of `region`, a window holding every known pixel: the
/// same values there (the rest of the image is `values` as given).
///
/// Why the values are the same: every known pixel lies in the rectangle, so a pixel just outside
/// it is one step farther from each of them than its neighbour inside; the search reaches it
/// only after that neighbour, and nothing inside is ever reached from outside. Within the
/// rectangle the search meets the pixels in the same order as over the whole image. A known
/// pixel whose four neighbours are all known reaches nothing, so the search starts from the
/// known pixels next to an unknown one only, in the same row order.
pub fn fill_from_nearest_within(
    values: &[f32],
    known: &[bool],
    width: usize,
    height: usize,
    region: Window,
) -> Vec<f32> {
    let mut out = values.to_vec();
    let region = Window {
        x1: region.x1.min(width),
        y1: region.y1.min(height),
        ..region
    };
    if region.is_empty() {
        return out;
    }
    let (rw, rh) = (region.x1 - region.x0, region.y1 - region.y0);
    // The region with a border of one pixel marked done all round, so that a neighbour across
    // the region's edge is never open (as the bounds tests of the search over the region have
    // it) and a pixel's neighbours are ±1 and ±`pw` away: `done` and the values `val` there.
    let pw = rw + 2;
    let mut done = vec![true; pw * (rh + 2)];
    let mut val = vec![0.0f32; pw * (rh + 2)];
    for y in 0..rh {
        let src = (region.y0 + y) * width + region.x0;
        let at = (y + 1) * pw + 1;
        done[at..at + rw].copy_from_slice(&known[src..src + rw]);
        val[at..at + rw].copy_from_slice(&values[src..src + rw]);
    }
    let open = |d: &[bool], j: usize| !d[j];
    // First in, first out: every pixel enters once, so a vector read from the front serves.
    let mut queue: Vec<u32> = Vec::new();
    // Eight pixels at a time are passed over where none can start the search: none done, or
    // they, their row neighbours and the pixels above and below all done.
    const RUN: usize = 8;
    for y in 0..rh {
        let row = (y + 1) * pw + 1;
        let mut x = 0;
        while x < rw {
            let (i0, n) = (row + x, RUN.min(rw - x));
            x += n;
            if n == RUN
                && (done[i0..i0 + RUN] == [false; RUN]
                    || (done[i0 - 1..i0 + RUN + 1] == [true; RUN + 2]
                        && done[i0 - pw..i0 - pw + RUN] == [true; RUN]
                        && done[i0 + pw..i0 + pw + RUN] == [true; RUN]))
            {
                continue;
            }
            for i in i0..i0 + n {
                if done[i]
                    && (open(&done, i - 1)
                        || open(&done, i + 1)
                        || open(&done, i - pw)
                        || open(&done, i + pw))
                {
                    queue.push(i as u32);
                }
            }
        }
    }
    let mut head = 0;
    while let Some(&i) = queue.get(head) {
        head += 1;
        let i = i as usize;
        let v = val[i];
        for j in [i - 1, i + 1, i - pw, i + pw] {
            if !done[j] {
                done[j] = true;
                val[j] = v;
                queue.push(j as u32);
            }
        }
    }
    for y in 0..rh {
        let dst = (region.y0 + y) * width + region.x0;
        let at = (y + 1) * pw + 1;
        out[dst..dst + rw].copy_from_slice(&val[at..at + rw]);
    }
    out
}

/// Whether a pixel lies within a chessboard distance `reach` of a pixel where `covered` is
/// false: [`distance_to_uncovered`]` ≤ reach`, read from counts of the uncovered pixels in
/// every rectangle of the covered pixels' bounding box (a summed-area table), since every
/// pixel outside that box is uncovered.
pub struct UncoveredNear {
    width: usize,
    height: usize,
    reach: usize,
    /// The bounding box of the covered pixels (`None`: none is covered).
    bbox: Option<Window>,
    /// `sat[(y + 1) · (bw + 1) + x + 1]`: uncovered pixels in the box's rows `..=y`, columns
    /// `..=x` (box coordinates).
    sat: Vec<u32>,
}

impl UncoveredNear {
    /// The table for `covered` (`width × height`, row-major) and `reach`.
    pub fn new(covered: &[bool], width: usize, height: usize, reach: usize) -> Self {
        let bbox = bounding_window(width, height, |i| covered[i]);
        let mut sat = Vec::new();
        if let Some(b) = bbox {
            let bw = b.x1 - b.x0;
            sat = vec![0u32; (bw + 1) * (b.y1 - b.y0 + 1)];
            for y in b.y0..b.y1 {
                let row = &covered[y * width + b.x0..y * width + b.x1];
                let at = (y - b.y0 + 1) * (bw + 1);
                let mut run = 0u32;
                for (x, &c) in row.iter().enumerate() {
                    run += u32::from(!c);
                    sat[at + x + 1] = sat[at - (bw + 1) + x + 1] + run;
                }
            }
        }
        Self {
            width,
            height,
            reach,
            bbox,
            sat,
        }
    }

    /// Whether pixel `i` is within the reach of an uncovered pixel.
    pub fn near(&self, i: usize) -> bool {
        let Some(b) = self.bbox else {
            return true;
        };
        let (x, y) = (i % self.width, i / self.width);
        let r = self.reach;
        let (x0, x1) = (x.saturating_sub(r), (x + r + 1).min(self.width));
        let (y0, y1) = (y.saturating_sub(r), (y + r + 1).min(self.height));
        if x0 < b.x0 || x1 > b.x1 || y0 < b.y0 || y1 > b.y1 {
            return true;
        }
        let bw1 = b.x1 - b.x0 + 1;
        let at = |x: usize, y: usize| self.sat[(y - b.y0) * bw1 + x - b.x0];
        at(x1, y1) + at(x0, y0) - at(x0, y1) - at(x1, y0) > 0
    }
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
                // Every vector unit this CPU has, and the baseline copy, give the same bits.
                let paths = SimdPath::available().into_iter().map(Isa::new);
                for isa in paths.chain([None]) {
                    let got: Vec<u64> = separable_blur_on(isa, &lum, w, h, &g)
                        .iter()
                        .map(|v| v.to_bits())
                        .collect();
                    assert_eq!(got, want, "{w}×{h}, sigma {sigma}, {isa:?}");
                }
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

    /// A covered blob (a disc, clipped by the image where it reaches the border) with scattered
    /// holes, `w × h`.
    fn blob_mask(w: usize, h: usize, cx: f64, cy: f64, rad: f64, seed: u32) -> Vec<bool> {
        let mut state = seed;
        (0..w * h)
            .map(|i| {
                state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                let (x, y) = ((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
                let d = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt();
                d < rad && !(state >> 16).is_multiple_of(23)
            })
            .collect()
    }

    /// The masks the tests below run on: blobs inside the image, against its border, covering
    /// all of it with holes, no pixel covered and every pixel covered.
    fn masks() -> Vec<(usize, usize, Vec<bool>)> {
        vec![
            (41, 29, blob_mask(41, 29, 20.0, 14.0, 9.0, 7)),
            (41, 29, blob_mask(41, 29, 3.0, 26.0, 12.0, 11)),
            (23, 17, blob_mask(23, 17, 11.0, 8.0, 40.0, 13)),
            (12, 9, vec![false; 12 * 9]),
            (12, 9, vec![true; 12 * 9]),
        ]
    }

    /// The nearest fill as a breadth-first search from every known pixel of the whole image, in
    /// row order: the form [`fill_from_nearest_within`] must match.
    fn fill_by_search(values: &[f32], known: &[bool], width: usize, height: usize) -> Vec<f32> {
        let mut out = values.to_vec();
        let mut done = known.to_vec();
        let mut queue: Vec<usize> = (0..width * height).filter(|&i| known[i]).collect();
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

    /// The fill over the whole image, and within a window holding every known pixel (the known
    /// pixels' box, grown by 0, 2 and past the border), gives the whole-image search's bits
    /// there.
    #[test]
    fn the_nearest_fill_within_a_window_has_the_bits_of_the_whole_search() {
        for (w, h, known) in masks() {
            let values: Vec<f32> = (0..w * h)
                .map(|i| {
                    if known[i] {
                        0.1 + 0.01 * (i % 37) as f32
                    } else {
                        f32::NAN
                    }
                })
                .collect();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
            let want = fill_by_search(&values, &known, w, h);
            assert_eq!(bits(&fill_from_nearest(&values, &known, w, h)), bits(&want));
            let Some(b) = bounding_window(w, h, |i| known[i]) else {
                continue;
            };
            for grow in [0, 2, 100] {
                let region = b.grown(grow, w, h);
                let got = fill_from_nearest_within(&values, &known, w, h, region);
                for y in 0..h {
                    for x in 0..w {
                        let i = y * w + x;
                        let want = if region.contains(x, y) {
                            want[i]
                        } else {
                            values[i]
                        };
                        assert_eq!(
                            got[i].to_bits(),
                            want.to_bits(),
                            "{w}×{h} +{grow} ({x}, {y})"
                        );
                    }
                }
            }
        }
    }

    /// [`UncoveredNear`] answers `distance_to_uncovered ≤ reach` at every pixel.
    #[test]
    fn uncovered_near_is_the_distance_within_the_reach() {
        for (w, h, covered) in masks() {
            let d = distance_to_uncovered(&covered, w, h);
            for reach in [0, 1, 3, 8, 50] {
                let near = UncoveredNear::new(&covered, w, h, reach);
                for i in 0..w * h {
                    assert_eq!(
                        near.near(i),
                        d[i] as usize <= reach,
                        "{w}×{h} r {reach} at {i}"
                    );
                }
            }
        }
    }

    /// `band_within_rows` has the bits of `band_within` at the pixels its ranges name (each
    /// row's covered span, and irregular ranges, some empty), NaN elsewhere.
    #[test]
    fn the_band_on_some_columns_of_each_row_has_the_bits_of_the_whole_window() {
        let model = Inhibition::DEFAULT;
        let ppd = 60.0;
        for (case, (w, h, covered)) in masks().into_iter().enumerate() {
            let lum: Vec<f32> = (0..w * h)
                .map(|i| {
                    let (x, y) = ((i % w) as f32, (i / w) as f32);
                    if covered[i] {
                        0.3 + 0.004 * x - 0.002 * y + 1e-4 * x * y
                    } else {
                        0.05 + 1e-3 * y
                    }
                })
                .collect();
            let Some(win) = bounding_window(w, h, |i| covered[i]) else {
                continue;
            };
            let whole = band_within(&lum, w, h, &model, ppd, win);
            let ww = win.x1 - win.x0;
            let spans: Vec<(usize, usize)> = (win.y0..win.y1)
                .map(|y| {
                    let row = &covered[y * w + win.x0..y * w + win.x1];
                    match row.iter().position(|&c| c) {
                        Some(a) => (a, row.iter().rposition(|&c| c).map_or(a, |b| b) + 1),
                        None => (0, 0),
                    }
                })
                .collect();
            let irregular: Vec<(usize, usize)> = (0..win.y1 - win.y0)
                .map(|r| {
                    let k = r * 7 + case * 3;
                    match k % 5 {
                        0 => (0, 0),
                        1 => (0, ww),
                        _ => ((k * 13) % ww, ((k * 13) % ww + 1 + k % 11).min(ww)),
                    }
                })
                .collect();
            for need in [spans, irregular] {
                let got = band_within_rows(&lum, w, h, &model, ppd, win, Some(&need));
                for i in 0..w * h {
                    let (x, y) = (i % w, i / w);
                    let wanted = win.contains(x, y) && {
                        let (a, b) = need[y - win.y0];
                        (win.x0 + a..win.x0 + b).contains(&x)
                    };
                    if wanted {
                        assert_eq!(got[i].to_bits(), whole[i].to_bits(), "{w}×{h} at {i}");
                    } else {
                        assert!(got[i].is_nan(), "{w}×{h} at {i}");
                    }
                }
            }
        }
    }

    /// `band_within` is `perceive_2d_within − luminance` bit for bit in its window, NaN beyond.
    #[test]
    fn the_band_within_a_window_is_the_perceived_minus_the_actual() {
        let model = Inhibition::DEFAULT;
        let ppd = 60.0;
        for (w, h, covered) in masks() {
            let lum: Vec<f32> = (0..w * h)
                .map(|i| {
                    if covered[i] {
                        0.3 + 0.004 * (i % w) as f32
                    } else {
                        0.05
                    }
                })
                .collect();
            let win = bounding_window(w, h, |i| covered[i]).unwrap_or(Window {
                x0: 1,
                x1: 5,
                y0: 2,
                y1: 3,
            });
            let p = perceive_2d_within(&lum, w, h, &model, ppd, win);
            let got = band_within(&lum, w, h, &model, ppd, win);
            for i in 0..w * h {
                if win.contains(i % w, i / w) {
                    assert_eq!(
                        got[i].to_bits(),
                        (p[i] - lum[i]).to_bits(),
                        "{w}×{h} at {i}"
                    );
                } else {
                    assert!(got[i].is_nan(), "{w}×{h} at {i}");
                }
            }
        }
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
