//! Output buffers of a render: HDR colour, an 8-bit image, window depth, primitive id, coverage
//! count and an optional interpolated scalar, each filled only when [`Outputs`] asks for it.
//! Invariant: the primitive id and every buffer asked for have `width * height` entries (the
//! 8-bit image three bytes each), row 0 first (the top row), the others none; a pixel is covered
//! iff its primitive id is not [`NO_PRIM`]. Which buffers are filled never changes a value of
//! another.

use glam::Vec3;

/// Primitive id of an uncovered pixel.
pub const NO_PRIM: u32 = u32::MAX;

/// Which buffers of a [`Framebuffer`] a render fills (the primitive id always). Asking for less
/// writes less per pixel; every buffer it fills has the bits it has under [`Outputs::ALL`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// Linear HDR colour ([`Framebuffer::color`]): for EXR images and the analyzers.
    pub color: bool,
    /// The 8-bit linear image ([`Framebuffer::rgb8`], [`to_u8_linear`] per channel), written
    /// straight from the shading: for a PNG.
    pub rgb8: bool,
    /// Window depth, eye depth, coverage count and scalar ([`Framebuffer::depth`],
    /// [`Framebuffer::eye_depth`], [`Framebuffer::coverage`], [`Framebuffer::scalar`]).
    pub aux: bool,
}

impl Outputs {
    /// Bytes per pixel of the buffers these outputs fill (the primitive id always).
    pub const fn bytes_per_pixel(self) -> usize {
        let mut b = std::mem::size_of::<u32>();
        if self.color {
            b += std::mem::size_of::<Vec3>();
        }
        if self.rgb8 {
            b += 3;
        }
        if self.aux {
            b += 3 * std::mem::size_of::<f32>() + std::mem::size_of::<u8>();
        }
        b
    }

    /// Every float buffer (what [`crate::render()`] fills, and the analyzers read); no 8-bit image.
    pub const ALL: Outputs = Outputs {
        color: true,
        rgb8: false,
        aux: true,
    };
    /// The 8-bit image only (and the primitive id): what a PNG needs.
    pub const PNG: Outputs = Outputs {
        color: false,
        rgb8: true,
        aux: false,
    };
    /// The float colour only (and the primitive id, the EXR's alpha): what an EXR needs.
    pub const EXR: Outputs = Outputs {
        color: true,
        rgb8: false,
        aux: false,
    };
}

impl Default for Outputs {
    fn default() -> Self {
        Self::ALL
    }
}

/// A linear value as an 8-bit channel: NaN → 0, clamped to [0, 1], then `⌊255 x + 0.5⌋` (the
/// quantisation of `shadelab_report::images::to_u8` with linear encoding).
///
/// Computed without a float → integer conversion, so that loops over it vectorise (Rust's
/// saturating `as` does not): y = 255 x + 0.5 lies in [0.5, 255.5]; adding 2^23 leaves r, y
/// rounded to the nearest integer, in the low mantissa bits; ⌊y⌋ is r, or r − 1 where r > y.
/// The same bits as `(255 x + 0.5) as u8` for every input (tested over every f32 in [0, 1]).
#[inline(always)]
pub fn to_u8_linear(x: f32) -> u8 {
    const SHIFT: f32 = 8_388_608.0; // 2^23: one unit in the last place is 1.
    let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    let y = x * 255.0 + 0.5;
    let r = (y + SHIFT) - SHIFT;
    let floor = if r > y { r - 1.0 } else { r };
    (floor + SHIFT).to_bits() as u8
}

/// Pixels `r, g, b` as 8-bit RGB into `dst` (three bytes each, `dst.len() == 3 * r.len()`),
/// 16 pixels at a time: the conversion over fixed-size lanes (vectorised), then each pixel as one
/// 4-byte store whose fourth byte the next pixel overwrites (the last pixel of `dst` stores
/// three), so no byte outside `dst` is touched.
#[inline(always)]
pub(crate) fn put_rgb8(dst: &mut [u8], r: &[f32], g: &[f32], b: &[f32]) {
    const L: usize = 16;
    let n = r.len().min(g.len()).min(b.len()).min(dst.len() / 3);
    let mut t = 0;
    while t < n {
        let len = L.min(n - t);
        let lanes = |src: &[f32]| -> [f32; L] {
            match src[t..n].get(..L) {
                Some(full) => full.try_into().unwrap_or([0.0; L]),
                None => {
                    let mut a = [0.0; L];
                    a[..len].copy_from_slice(&src[t..t + len]);
                    a
                }
            }
        };
        let (rr, gg, bb) = (lanes(r), lanes(g), lanes(b));
        let mut px = [0u32; L];
        for i in 0..L {
            px[i] = to_u8_linear(rr[i]) as u32
                | (to_u8_linear(gg[i]) as u32) << 8
                | (to_u8_linear(bb[i]) as u32) << 16;
        }
        match dst.get_mut(3 * t..3 * t + 3 * L + 1) {
            // A whole chunk with a pixel after it: sixteen 4-byte stores.
            Some(d) if t + L < n => {
                for (i, p) in px.iter().enumerate() {
                    d[3 * i..3 * i + 4].copy_from_slice(&p.to_le_bytes());
                }
            }
            _ => {
                for (i, p) in px[..len].iter().enumerate() {
                    dst[3 * (t + i)..3 * (t + i) + 3].copy_from_slice(&p.to_le_bytes()[..3]);
                }
            }
        }
        t += len;
    }
}

#[cfg(test)]
mod tests {
    fn plain(x: f32) -> u8 {
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        (x * 255.0 + 0.5) as u8
    }

    /// Every f32 from 0 to 1 (about 10⁹ values: `cargo test --release -- --ignored`).
    #[test]
    #[ignore]
    fn to_u8_linear_is_the_plain_quantisation_everywhere() {
        for bits in 0..=1.0f32.to_bits() {
            let x = f32::from_bits(bits);
            assert_eq!(super::to_u8_linear(x), plain(x), "{x:e}");
        }
    }

    /// The conversion without `as` equals `(255 x + 0.5) as u8` after the clamp: on every
    /// 251st f32 from 0 to 1, on the 2000 floats around each rounding boundary (k + ½) / 255,
    /// and on values outside (negative, above 1, infinite, NaN).
    #[test]
    fn to_u8_linear_is_the_plain_quantisation() {
        for bits in (0..=1.0f32.to_bits()).step_by(251) {
            let x = f32::from_bits(bits);
            assert_eq!(super::to_u8_linear(x), plain(x), "{x:e}");
        }
        for k in 0..255 {
            let mid = ((k as f32 + 0.5) / 255.0).to_bits();
            for bits in mid - 1000..mid + 1000 {
                let x = f32::from_bits(bits);
                assert_eq!(super::to_u8_linear(x), plain(x), "{x:e}");
            }
        }
        for x in [
            -0.0,
            -1.0,
            1.5,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            255.0,
        ] {
            assert_eq!(super::to_u8_linear(x), plain(x), "{x:e}");
        }
    }

    #[test]
    fn put_rgb8_writes_only_its_pixels() {
        let r: Vec<f32> = (0..37).map(|i| i as f32 / 40.0).collect();
        let g: Vec<f32> = r.iter().map(|x| 1.0 - x).collect();
        let b = vec![0.5f32; 37];
        let mut dst = [7u8; 3 * 37 + 5];
        super::put_rgb8(&mut dst[2..2 + 3 * 37], &r, &g, &b);
        assert_eq!(&dst[..2], &[7, 7]);
        assert_eq!(&dst[2 + 3 * 37..], &[7, 7, 7]);
        for i in 0..37 {
            let px = &dst[2 + 3 * i..5 + 3 * i];
            let want = [r[i], g[i], b[i]].map(super::to_u8_linear);
            assert_eq!(px, &want);
        }
    }
}

/// The buffers of one rendered image.
#[derive(Clone, Debug, PartialEq)]
pub struct Framebuffer {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear HDR colour (unclamped).
    pub color: Vec<Vec3>,
    /// 8-bit linear RGB, three bytes a pixel ([`to_u8_linear`] of [`Framebuffer::color`]); empty
    /// unless [`Outputs::rgb8`] was asked for.
    pub rgb8: Vec<u8>,
    /// Window depth in [0, 1] of the visible fragment (1 where uncovered).
    pub depth: Vec<f32>,
    /// Visible primitive (index into the render's primitive table) or [`NO_PRIM`].
    pub prim: Vec<u32>,
    /// How many primitives covered the pixel centre (saturating; before the depth test).
    pub coverage: Vec<u8>,
    /// The mesh's scalar attribute interpolated like the shading (NaN where not available).
    pub scalar: Vec<f32>,
    /// Eye-space depth z0 of the visible point (∞ where uncovered).
    pub eye_depth: Vec<f32>,
}

/// `width × height`, or `None` if it is zero or overflows.
fn pixel_count(width: u32, height: u32) -> Option<usize> {
    (width as usize)
        .checked_mul(height as usize)
        .filter(|&n| n > 0)
}

/// Bytes the buffers take per pixel when all float buffers are filled (colour, depth, primitive
/// id, coverage, scalar, eye depth).
pub const BYTES_PER_PIXEL: usize = Outputs::ALL.bytes_per_pixel();

impl Framebuffer {
    /// Check that buffers of `width × height` pixels can be had, beyond what `self` (if any)
    /// already holds: the address space is reserved and released at once, untouched, so it costs
    /// no memory, and a frame too large for the process (`RLIMIT_AS`, `ulimit -v`, the allocator's
    /// own limits) is an error — `Err(bytes)` with the bytes asked for — instead of an abort in
    /// the allocator. The buffers are then allocated as before (zeroed pages first touched by the
    /// renderer).
    pub(crate) fn check_room(
        current: Option<&Self>,
        width: u32,
        height: u32,
        outputs: Outputs,
    ) -> Result<(), u64> {
        let n = width as usize * height as usize;
        // Pixels the buffers already hold room for (the primitive id is always filled).
        let have = current.map_or(0, |f| f.prim.capacity());
        let bytes = n
            .saturating_sub(have)
            .saturating_mul(outputs.bytes_per_pixel());
        if bytes == 0 {
            return Ok(());
        }
        let mut probe: Vec<u8> = Vec::new();
        probe.try_reserve_exact(bytes).map_err(|_| bytes as u64)
    }

    /// Buffers cleared to `background`, or `None` if `width * height` is zero or overflows.
    pub fn new(width: u32, height: u32, background: Vec3) -> Option<Self> {
        let n = pixel_count(width, height)?;
        Some(Self {
            width,
            height,
            color: vec![background; n],
            rgb8: Vec::new(),
            depth: vec![1.0; n],
            prim: vec![NO_PRIM; n],
            coverage: vec![0; n],
            scalar: vec![f32::NAN; n],
            eye_depth: vec![f32::INFINITY; n],
        })
    }

    /// The buffers `outputs` asks for, of the right size for the renderer to overwrite entirely,
    /// allocated zeroed (so the pages are first touched when the renderer writes them, once), or
    /// `None` as for [`Framebuffer::new`].
    pub(crate) fn zeroed(width: u32, height: u32, outputs: Outputs) -> Option<Self> {
        pixel_count(width, height)?;
        let mut fb = Self {
            width,
            height,
            color: Vec::new(),
            rgb8: Vec::new(),
            depth: Vec::new(),
            prim: Vec::new(),
            coverage: Vec::new(),
            scalar: Vec::new(),
            eye_depth: Vec::new(),
        };
        fb.resize_for_render(width, height, outputs);
        Some(fb)
    }

    /// Resize the buffers `outputs` asks for to `width × height` pixels for the renderer to
    /// overwrite entirely, keeping the allocations (and their touched pages) of earlier frames;
    /// the others are emptied.
    pub(crate) fn resize_for_render(&mut self, width: u32, height: u32, outputs: Outputs) {
        let n = width as usize * height as usize;
        let size = |want: bool| if want { n } else { 0 };
        self.width = width;
        self.height = height;
        self.color.resize(size(outputs.color), Vec3::ZERO);
        self.rgb8.resize(3 * size(outputs.rgb8), 0);
        self.depth.resize(size(outputs.aux), 0.0);
        self.prim.resize(n, 0);
        self.coverage.resize(size(outputs.aux), 0);
        self.scalar.resize(size(outputs.aux), 0.0);
        self.eye_depth.resize(size(outputs.aux), 0.0);
    }

    /// Linear index of pixel (x, y).
    #[inline]
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// Colour at (x, y).
    #[inline]
    pub fn at(&self, x: u32, y: u32) -> Vec3 {
        self.color[self.index(x, y)]
    }

    /// Whether (x, y) is covered by a visible primitive.
    #[inline]
    pub fn covered(&self, x: u32, y: u32) -> bool {
        self.prim[self.index(x, y)] != NO_PRIM
    }

    /// Number of covered pixels.
    pub fn covered_pixels(&self) -> usize {
        self.prim.iter().filter(|&&p| p != NO_PRIM).count()
    }

    /// Luminance (Rec. 709 weights) of every pixel, unclamped.
    pub fn luminance(&self) -> Vec<f32> {
        self.color.iter().map(|c| luminance(*c)).collect()
    }
}

/// Rec. 709 relative luminance of a linear RGB colour.
#[inline]
pub fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}
