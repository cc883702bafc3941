//! Output buffers of a render: HDR colour, window depth, primitive id, coverage count and an
//! optional interpolated scalar. Invariant: every buffer has `width * height` entries, row 0 first
//! (the top row), and a pixel is covered iff its primitive id is not [`NO_PRIM`].

use glam::Vec3;

/// Primitive id of an uncovered pixel.
pub const NO_PRIM: u32 = u32::MAX;

/// The buffers of one rendered image.
#[derive(Clone, Debug, PartialEq)]
pub struct Framebuffer {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear HDR colour (unclamped).
    pub color: Vec<Vec3>,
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

/// Bytes the buffers take per pixel (colour, depth, primitive id, coverage, scalar, eye depth).
pub const BYTES_PER_PIXEL: usize = std::mem::size_of::<Vec3>()
    + std::mem::size_of::<f32>()
    + std::mem::size_of::<u32>()
    + std::mem::size_of::<u8>()
    + std::mem::size_of::<f32>()
    + std::mem::size_of::<f32>();

impl Framebuffer {
    /// Check that buffers of `width × height` pixels can be had, beyond what `self` (if any)
    /// already holds: the address space is reserved and released at once, untouched, so it costs
    /// no memory, and a frame too large for the process (`RLIMIT_AS`, `ulimit -v`, the allocator's
    /// own limits) is an error — `Err(bytes)` with the bytes asked for — instead of an abort in
    /// the allocator. The buffers are then allocated as before (zeroed pages first touched by the
    /// renderer).
    pub(crate) fn check_room(current: Option<&Self>, width: u32, height: u32) -> Result<(), u64> {
        let n = width as usize * height as usize;
        let have = current.map_or(0, |f| f.color.capacity().min(f.coverage.capacity()));
        let bytes = n.saturating_sub(have).saturating_mul(BYTES_PER_PIXEL);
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
            depth: vec![1.0; n],
            prim: vec![NO_PRIM; n],
            coverage: vec![0; n],
            scalar: vec![f32::NAN; n],
            eye_depth: vec![f32::INFINITY; n],
        })
    }

    /// Buffers of the right size for the renderer to overwrite entirely, allocated zeroed (so the
    /// pages are first touched when the renderer writes them, once), or `None` as for
    /// [`Framebuffer::new`].
    pub(crate) fn zeroed(width: u32, height: u32) -> Option<Self> {
        let n = pixel_count(width, height)?;
        Some(Self {
            width,
            height,
            color: vec![Vec3::ZERO; n],
            depth: vec![0.0; n],
            prim: vec![0; n],
            coverage: vec![0; n],
            scalar: vec![0.0; n],
            eye_depth: vec![0.0; n],
        })
    }

    /// Resize every buffer to `width × height` pixels for the renderer to overwrite entirely,
    /// keeping the allocations (and their touched pages) of earlier frames.
    pub(crate) fn resize_for_render(&mut self, width: u32, height: u32) {
        let n = width as usize * height as usize;
        self.width = width;
        self.height = height;
        self.color.resize(n, Vec3::ZERO);
        self.depth.resize(n, 0.0);
        self.prim.resize(n, 0);
        self.coverage.resize(n, 0);
        self.scalar.resize(n, 0.0);
        self.eye_depth.resize(n, 0.0);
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
