//! Coverage: clipping in clip space, the top-left fill rule on exact integer edge functions, and the
//! textbook scanline walk for polygons. Owns which pixel centres a primitive covers and the weights
//! of its vertices there, nothing else: no shading, no depth policy, no allocation per pixel.
//!
//! Invariant: two triangles sharing an edge (the same two snapped screen vertices) cover each pixel
//! centre on that edge exactly once, because edge functions are exact `i64` values (`E_ba = −E_ab`)
//! and the tie rule is antisymmetric in the edge direction.

use glam::{DVec2, Vec3, Vec4};

/// Sub-pixel precision of snapped screen positions (8 bits, like conformant GL rasterizers).
pub const SUBPIXEL_BITS: u32 = 8;
/// Sub-pixel steps per pixel, `2^SUBPIXEL_BITS` (256).
pub const SUBPIXELS_PER_PX: f64 = (1u32 << SUBPIXEL_BITS) as f64;
const SUB: f64 = SUBPIXELS_PER_PX;
const HALF: i64 = 1 << (SUBPIXEL_BITS - 1);

/// Guard band in NDC units: vertices beyond ±GUARD are clipped against the guard planes, which
/// keeps snapped coordinates below 2^26 sub-pixels so that edge-function products fit in i64.
pub const GUARD: f32 = 16.0;

/// Largest width or height the rasterizer accepts (keeps snapped coordinates in range).
pub const MAX_DIMENSION: u32 = 32_768;

/// A rectangle of pixels `[x0, x1) × [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// first column
    pub x0: u32,
    /// first row
    pub y0: u32,
    /// one past the last column
    pub x1: u32,
    /// one past the last row
    pub y1: u32,
}

/// How weights are interpolated across the screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Perspective-correct (GL's default `smooth`): linear in object space.
    #[default]
    Perspective,
    /// Screen-linear (GL's `noperspective`): linear in screen space; exists to measure distortion.
    Affine,
}

/// A fragment: pixel, window depth and the weights of the primitive's vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fragment {
    /// column
    pub x: u32,
    /// row
    pub y: u32,
    /// Window depth in [0, 1] (affine in screen space, as in GL).
    pub z: f32,
    /// Weights of up to four of the primitive's vertices (indices into its vertex list).
    pub corners: [u16; 4],
    /// The weights; they sum to 1.
    pub weights: [f32; 4],
}

/// Screen mapping of a viewport of `width × height` pixels (row 0 at the top).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    /// width in pixels
    pub width: u32,
    /// height in pixels
    pub height: u32,
}

impl Viewport {
    /// Screen position (pixels, y down) and window depth of a clip-space point with w > 0.
    #[inline]
    pub fn to_screen(&self, c: Vec4) -> Vec3 {
        let inv_w = 1.0 / c.w;
        let ndc = c.truncate() * inv_w;
        Vec3::new(
            (ndc.x + 1.0) * 0.5 * self.width as f32,
            (1.0 - ndc.y) * 0.5 * self.height as f32,
            (ndc.z + 1.0) * 0.5,
        )
    }

    /// Whether a screen position (from [`Viewport::to_screen`]) is finite and within the guard
    /// band (|ndc x|, |ndc y| ≤ [`GUARD`], with one NDC unit of slack for rounding), where snapped
    /// coordinates stay below 2^27 sub-pixels and edge functions cannot overflow.
    #[inline]
    pub fn in_guard_band(&self, s: Vec3) -> bool {
        let (hx, hy) = (0.5 * self.width as f32, 0.5 * self.height as f32);
        let lim = GUARD + 1.0;
        (s.x - hx).abs() <= lim * hx && (s.y - hy).abs() <= lim * hy && s.z.is_finite()
    }
}

/// A polygon vertex during clipping: clip position, perspective weights λ over the original
/// triangle's vertices, and the weights μ that affine (`noperspective`) interpolation gives it.
#[derive(Clone, Copy, Debug)]
struct CVert {
    clip: Vec4,
    lambda: Vec3,
    mu: Vec3,
}

impl CVert {
    /// Original vertex `k` of a triangle: weight 1 on itself under either interpolation.
    fn original(clip: Vec4, k: usize) -> Self {
        let e = Vec3::AXES[k];
        CVert {
            clip,
            lambda: e,
            mu: e,
        }
    }
}

/// The parameter along the clipped edge from `out` (the endpoint outside the plane) to `inside`
/// at which the new vertex `dst` lies *on the screen*: GL's rule for `noperspective` attributes
/// (docs/model.md §2), which Mesa computes from the endpoints' window coordinates, dividing by
/// w even where it is negative (a point behind the eye projects through the eye onto the other
/// side of the same screen line). Written without the divisions,
///
///   t = (d_k/d_w − o_k/o_w) / (i_k/i_w − o_k/o_w) = (d_k o_w − o_k d_w) i_w / ((i_k o_w − o_k i_w) d_w),
///
/// it is finite for o_w = 0 too (t = 1, the limit). The value is the same on either screen axis;
/// the one along which the endpoints lie further apart is the better conditioned (Mesa takes x
/// unless the endpoints' x are equal). Endpoints at one screen point fall back to `t3`, the
/// parameter in space: the new vertex then has no screen extent to interpolate over.
fn screen_parameter(out: Vec4, inside: Vec4, dst: Vec4, t3: f32) -> f32 {
    let (o, i, d) = (out.as_dvec4(), inside.as_dvec4(), dst.as_dvec4());
    let sep = |k: usize| i[k] * o.w - o[k] * i.w;
    let k = if sep(0).abs() >= sep(1).abs() { 0 } else { 1 };
    let den = sep(k) * d.w;
    let t = (d[k] * o.w - o[k] * d.w) * i.w / den;
    if den != 0.0 && t.is_finite() {
        t as f32
    } else {
        t3
    }
}

/// Signed distance of `c` to clip plane `k` (≥ 0 inside).
#[inline]
fn plane_dist(c: Vec4, k: usize) -> f32 {
    match k {
        0 => c.z + c.w,         // near: z ≥ −w
        1 => c.w - c.z,         // far: z ≤ w
        2 => GUARD * c.w - c.x, // guard planes
        3 => GUARD * c.w + c.x,
        4 => GUARD * c.w - c.y,
        _ => GUARD * c.w + c.y,
    }
}

/// Sutherland–Hodgman clip of a convex polygon against one plane.
fn clip_plane(input: &[CVert], k: usize, out: &mut Vec<CVert>) {
    out.clear();
    for i in 0..input.len() {
        let a = input[i];
        let b = input[(i + 1) % input.len()];
        let da = plane_dist(a.clip, k);
        let db = plane_dist(b.clip, k);
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            // Interpolate from the endpoint nearer the plane (the inside one on a tie). The
            // parameter is then at most 1/2, so the point stays accurate when the other endpoint
            // is very far: from the far end, t rounds to 1 and the "intersection" is the near
            // endpoint itself, e.g. the eye with w = 0. And the two triangles sharing this edge,
            // which walk it in opposite directions, get bit-identical points (no crack).
            let (p, q, dp, dq) = if da.abs() < db.abs() || (da.abs() == db.abs() && da >= 0.0) {
                (a, b, da, db)
            } else {
                (b, a, db, da)
            };
            let t = dp / (dp - dq);
            let clip = p.clip.lerp(q.clip, t);
            // μ is interpolated from the outside endpoint to the inside one by the screen
            // parameter, as GL clips noperspective attributes.
            let (o, i, t_out) = if dp >= 0.0 {
                (q, p, 1.0 - t)
            } else {
                (p, q, t)
            };
            let t_screen = screen_parameter(o.clip, i.clip, clip, t_out);
            out.push(CVert {
                clip,
                lambda: p.lambda.lerp(q.lambda, t),
                mu: o.mu.lerp(i.mu, t_screen),
            });
        }
    }
}

/// Snapped integer screen point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct IPoint {
    x: i64,
    y: i64,
}

/// The snapping rule (docs/model.md §3): a screen coordinate `v` in pixels goes to the nearest
/// multiple of 1/256 px ([`SUBPIXEL_BITS`]), returned as a whole number of sub-pixels. The
/// product is formed in f64, where it is exact for every f32, so only the rounding (half away
/// from zero) moves the point: by at most 1/512 px per axis. Coverage, edge functions and the
/// scanline walk all use snapped positions; the triangle weights use the unsnapped ones (see
/// [`TriSetup`]).
#[inline]
pub fn snap_to_subpixel(v: f32) -> i64 {
    round_half_away(v as f64 * SUB)
}

/// `x.round() as i64` (half away from zero, saturating, NaN to 0) without the call to the C
/// library's `round` the baseline target makes (six a triangle in the set-up): the truncation
/// `i` is exact, and so is `x − i` (the fraction of a double, or 0 for |x| ≥ 2^52), so testing it
/// against ±0.5 rounds exactly as `round` does; outside the i64 range the truncation saturates and
/// the step saturates with it.
#[inline]
fn round_half_away(x: f64) -> i64 {
    let i = x as i64;
    let f = x - i as f64;
    if f >= 0.5 {
        i.saturating_add(1)
    } else if f <= -0.5 {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// [`snap_to_subpixel`] in pixels (exact: a multiple of 1/256).
#[inline]
pub fn snapped_px(v: f32) -> f64 {
    snap_to_subpixel(v) as f64 / SUB
}

/// Edge function of edge a→b at p, exact in i64 (coordinates below 2^27 in magnitude).
#[inline]
fn edge(a: IPoint, b: IPoint, px: i64, py: i64) -> i64 {
    (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x)
}

/// Whether a centre exactly on edge a→b (of a triangle with positive edge functions inside) is
/// covered. Antisymmetric under reversing the edge, so a shared edge goes to exactly one side.
#[inline]
fn owns_edge(a: IPoint, b: IPoint) -> bool {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    dy < 0 || (dy == 0 && dx > 0)
}

/// Result of rasterizing one primitive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct RasterStats {
    /// Whether the primitive had zero area on screen (after snapping) or was fully clipped.
    pub culled: bool,
    /// Fragments emitted.
    pub fragments: u64,
}

/// A triangle set up for rasterization, once per frame: its pixel box inside the viewport, its
/// exact integer edge functions (with the fill rule's bias) and the planes of window depth, of the
/// vertex weights (pre-divided by w for perspective) and of 1/w. Everything a pixel needs is a
/// pure function of the setup and the pixel, so a band, a tile or the shading pass after the depth
/// test can evaluate any pixel alone and get the same bits ([`TriSetup::span`],
/// [`TriSetup::depth_at`], [`TriSetup::weights_at`]).
///
/// The planes' origin is the first pixel centre of the box clipped to the viewport (never to a
/// band), which keeps the rounding of every evaluation independent of how the image is split.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriSetup {
    /// First column of the box (inclusive).
    pub x0: u32,
    /// Last column of the box (inclusive).
    pub x1: u32,
    /// First row of the box (inclusive).
    pub y0: u32,
    /// Last row of the box (inclusive).
    pub y1: u32,
    /// Edge functions (bias included: covered iff all ≥ 0) at the centre of pixel (x0, y0).
    row0: [i64; 3],
    /// Change of each edge function per column.
    step_x: [i64; 3],
    /// Change of each edge function per row.
    step_y: [i64; 3],
    /// Window depth plane: z = (pz0 + pz1 dx) + pz2 dy, dx and dy from (x0, y0).
    pz: [f64; 3],
    /// Weight planes of the three original vertices (numerators).
    pw: [[f64; 3]; 3],
    /// Denominator plane (1/w for perspective, 1 for affine).
    pd: [f64; 3],
}

/// A triangle's window-depth plane along one row ([`TriSetup::depth_row`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthRow {
    /// The plane's constant term.
    c: f64,
    /// Its change per column.
    a: f64,
    /// Its row term (change per row × rows from the origin).
    b: f64,
    /// Column offset of pixel 0 of the row from the plane's origin.
    t0: i32,
}

impl DepthRow {
    /// Window depth at pixel `t` of the row (`t` from the row's first column): `eval` of the
    /// plane there, `(c + a dx) + b dy`.
    #[inline(always)]
    pub fn at(&self, t: usize) -> f32 {
        let dx = (self.t0 + t as i32) as f64;
        (self.c + self.a * dx + self.b) as f32
    }
}

/// A triangle's weight planes along one row ([`TriSetup::weights_plane_row`]): the denominator
/// plane (index 0) and the three numerators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightsRow {
    /// The planes' constant terms.
    c: [f64; 4],
    /// Their changes per column.
    a: [f64; 4],
    /// Their row terms (change per row × rows from the origin).
    b: [f64; 4],
    /// Column offset of pixel 0 of the row from the planes' origin.
    t0: i32,
}

impl WeightsRow {
    /// Weights of the three vertices at pixel `t` of the row (`t` from the row's first column):
    /// each numerator plane `(c + a dx) + b dy` times the reciprocal of the denominator's.
    #[inline(always)]
    pub fn at(&self, t: usize) -> [f32; 3] {
        let dx = (self.t0 + t as i32) as f64;
        let e = |k: usize| self.c[k] + self.a[k] * dx + self.b[k];
        let inv_den = 1.0 / e(0);
        [
            (e(1) * inv_den) as f32,
            (e(2) * inv_den) as f32,
            (e(3) * inv_den) as f32,
        ]
    }
}

/// Plane evaluation in the order every caller uses: `(c + a dx) + b dy`.
#[inline(always)]
fn eval(pl: &[f64; 3], dx: f64, dy: f64) -> f64 {
    pl[0] + pl[1] * dx + pl[2] * dy
}

impl TriSetup {
    /// The columns `[a, b]` (inclusive) whose centres the triangle covers on row `y`, or `None`.
    /// Solved exactly from the integer edge functions, so it is the set a per-pixel test of every
    /// centre in the box gives. `y` must lie in `[y0, y1]`.
    #[inline]
    pub fn span(&self, y: u32) -> Option<(u32, u32)> {
        debug_assert!(self.y0 <= y && y <= self.y1);
        let dy = (y - self.y0) as i64;
        let (mut lo, mut hi) = (0i64, (self.x1 - self.x0) as i64);
        for k in 0..3 {
            let e = self.row0[k] + dy * self.step_y[k];
            let sx = self.step_x[k];
            // e + t sx ≥ 0 for the offsets t = x − x0 in the span.
            if sx > 0 {
                // t ≥ ⌈−e / sx⌉ = −⌊e / sx⌋.
                lo = lo.max(-e.div_euclid(sx));
            } else if sx < 0 {
                // t ≤ ⌊e / −sx⌋.
                hi = hi.min(e.div_euclid(-sx));
            } else if e < 0 {
                return None;
            }
        }
        (lo <= hi).then(|| (self.x0 + lo as u32, self.x0 + hi as u32))
    }

    /// Window depth at the centre of pixel (x, y) (inside the box).
    #[inline(always)]
    pub fn depth_at(&self, x: u32, y: u32) -> f32 {
        let (dx, dy) = ((x - self.x0) as f64, (y - self.y0) as f64);
        eval(&self.pz, dx, dy) as f32
    }

    /// Weights of the original three vertices at the centre of pixel (x, y) (inside the box).
    #[inline(always)]
    pub fn weights_at(&self, x: u32, y: u32) -> [f32; 3] {
        self.weights_at_offset((x - self.x0) as f64, (y - self.y0) as f64)
    }

    /// The weight planes evaluated at offset (dx, dy) from the planes' origin.
    #[inline(always)]
    fn weights_at_offset(&self, dx: f64, dy: f64) -> [f32; 3] {
        let inv_den = 1.0 / eval(&self.pd, dx, dy);
        [0, 1, 2].map(|c| (eval(&self.pw[c], dx, dy) * inv_den) as f32)
    }

    /// Offsets of screen point (x, y) (pixels, y down) from the planes' origin, the centre of
    /// pixel (x0, y0). Exact at pixel centres, so every `*_at_point` there has the bits of the
    /// per-pixel evaluation.
    #[inline]
    fn offsets(&self, x: f64, y: f64) -> (f64, f64) {
        (x - (self.x0 as f64 + 0.5), y - (self.y0 as f64 + 0.5))
    }

    /// Weights of the original three vertices at screen point (x, y) (pixels, y down; any point,
    /// not only a pixel centre): the planes of [`TriSetup::weights_at`] evaluated there.
    #[inline]
    pub fn weights_at_point(&self, x: f64, y: f64) -> [f32; 3] {
        let (dx, dy) = self.offsets(x, y);
        self.weights_at_offset(dx, dy)
    }

    /// Window depth at screen point (x, y), as [`TriSetup::weights_at_point`].
    #[inline]
    pub fn depth_at_point(&self, x: f64, y: f64) -> f32 {
        let (dx, dy) = self.offsets(x, y);
        eval(&self.pz, dx, dy) as f32
    }

    /// Signed distance (px) from screen point (x, y) to the nearest edge of the snapped triangle:
    /// positive inside, negative outside, 0 on an edge (the fill rule's tie-breaking bias is
    /// taken out: at a point, rather than a pixel centre, which side owns an edge is the
    /// caller's choice).
    pub fn inside_px(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = self.offsets(x, y);
        (0..3)
            .map(|k| {
                let (sx, sy) = (self.step_x[k] as f64, self.step_y[k] as f64);
                // owns_edge in terms of the steps (step_x = −Δy · SUB, step_y = Δx · SUB).
                let owned = self.step_x[k] > 0 || (self.step_x[k] == 0 && self.step_y[k] > 0);
                let bias = if owned { 0.0 } else { -1.0 };
                let e = (self.row0[k] as f64 - bias) + sx * dx + sy * dy;
                // e changes by (sx, sy) per pixel, so e / |(sx, sy)| is a distance in pixels.
                e / sx.hypot(sy)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The window-depth plane along row `y` from column `x`: [`DepthRow::at`]`(t)` is
    /// [`TriSetup::depth_at`]`(x + t, y)`, bit for bit (the same operations in the same order;
    /// the row's term is the same product at every pixel). A caller evaluates it inside its own
    /// per-pixel loop, so no row of depths goes through memory.
    #[inline(always)]
    pub fn depth_row(&self, x: u32, y: u32) -> DepthRow {
        DepthRow {
            c: self.pz[0],
            a: self.pz[1],
            b: self.pz[2] * (y - self.y0) as f64,
            t0: (x - self.x0) as i32,
        }
    }

    /// The weight planes along row `y` from column `x`: [`WeightsRow::at`]`(t)` is
    /// [`TriSetup::weights_at`]`(x + t, y)`, bit for bit (the same operations in the same order;
    /// the row's terms are the same products at every pixel), for a caller's own per-pixel loop.
    #[inline(always)]
    pub fn weights_plane_row(&self, x: u32, y: u32) -> WeightsRow {
        let dy = (y - self.y0) as f64;
        let planes = [self.pd, self.pw[0], self.pw[1], self.pw[2]];
        WeightsRow {
            c: planes.map(|p| p[0]),
            a: planes.map(|p| p[1]),
            b: planes.map(|p| p[2] * dy),
            t0: (x - self.x0) as i32,
        }
    }

    /// [`TriSetup::weights_at`] for the pixels `x, x + 1, …` of row `y`, into `out` (one slice
    /// per vertex, all of the same length).
    #[inline(always)]
    pub fn weights_row(&self, x: u32, y: u32, out: [&mut [f32]; 3]) {
        let dy = (y - self.y0) as f64;
        let t0 = (x - self.x0) as i32;
        let [w0, w1, w2] = out;
        let n = w0.len().min(w1.len()).min(w2.len());
        let (w0, w1, w2) = (&mut w0[..n], &mut w1[..n], &mut w2[..n]);
        for t in 0..n {
            let dx = (t0 + t as i32) as f64;
            let inv_den = 1.0 / eval(&self.pd, dx, dy);
            w0[t] = (eval(&self.pw[0], dx, dy) * inv_den) as f32;
            w1[t] = (eval(&self.pw[1], dx, dy) * inv_den) as f32;
            w2[t] = (eval(&self.pw[2], dx, dy) * inv_den) as f32;
        }
    }
}

/// Set up a triangle given in clip space for rasterization in viewport `vp`: clip it against the
/// near, far and guard planes, snap it, and pass the setup of each piece whose box meets the
/// viewport to `out`, in fan order (pieces share only diagonals, which the fill rule covers once).
/// Returns whether any piece was culled (zero area on screen after snapping, or nothing left
/// after clipping).
pub fn setup_triangle(
    clip: [Vec4; 3],
    vp: Viewport,
    interp: Interpolation,
    mut out: impl FnMut(TriSetup),
) -> bool {
    if clip.iter().any(|c| !c.is_finite()) {
        return true;
    }
    // Which planes does the triangle cross? Near and far always matter; guard only when outside.
    let mut need = [false; 6];
    let mut all_out = false;
    for (k, n) in need.iter_mut().enumerate() {
        let d = clip.map(|c| plane_dist(c, k));
        if d.iter().all(|&x| x < 0.0) {
            all_out = true;
        }
        *n = d.iter().any(|&x| x < 0.0);
    }
    if all_out {
        return true;
    }
    let base = [0, 1, 2].map(|k| CVert::original(clip[k], k));
    if !need.iter().any(|&n| n) {
        return setup_clipped(&base, vp, interp, &mut out);
    }
    let mut poly: Vec<CVert> = base.to_vec();
    let mut tmp = Vec::with_capacity(9);
    for k in 0..6 {
        if need[k] {
            clip_plane(&poly, k, &mut tmp);
            std::mem::swap(&mut poly, &mut tmp);
            if poly.len() < 3 {
                return true;
            }
        }
    }
    // Fan of the clipped convex polygon. Shared interior diagonals are covered once by the fill rule.
    let mut culled = false;
    for i in 1..poly.len() - 1 {
        culled |= setup_clipped(&[poly[0], poly[i], poly[i + 1]], vp, interp, &mut out);
    }
    culled
}

/// Rasterize a triangle given in clip space, emitting fragments inside `rect` with the weights of
/// the three vertices (perspective-correct or affine). Clips against near, far and guard planes.
/// The fragments and their values are those of [`setup_triangle`]'s pieces evaluated pixel by
/// pixel, so they do not depend on `rect` beyond which pixels are emitted.
pub fn triangle(
    clip: [Vec4; 3],
    vp: Viewport,
    rect: Rect,
    interp: Interpolation,
    mut emit: impl FnMut(Fragment),
) -> RasterStats {
    let mut fragments = 0u64;
    let culled = setup_triangle(clip, vp, interp, |s| {
        if rect.x1 == 0 || rect.y1 == 0 {
            return;
        }
        let (ya, yb) = (s.y0.max(rect.y0), s.y1.min(rect.y1 - 1));
        for y in ya..=yb {
            let Some((a, b)) = s.span(y) else { continue };
            for x in a.max(rect.x0)..=b.min(rect.x1 - 1) {
                let w = s.weights_at(x, y);
                emit(Fragment {
                    x,
                    y,
                    z: s.depth_at(x, y),
                    corners: [0, 1, 2, 0],
                    weights: [w[0], w[1], w[2], 0.0],
                });
                fragments += 1;
            }
        }
    });
    RasterStats { culled, fragments }
}

/// The weights of the three vertices that the renderer gives pixel (x, y) for the triangle
/// `clip`, or `None` if the triangle does not cover that pixel's centre: the piece of
/// [`setup_triangle`] whose exact span on row y holds x, evaluated there (the bits of
/// [`triangle`]'s fragment and of the render). For tools and analyzers that need the weights
/// behind a rendered pixel.
pub fn weights_at_pixel(
    clip: [Vec4; 3],
    vp: Viewport,
    interp: Interpolation,
    x: u32,
    y: u32,
) -> Option<[f32; 3]> {
    let mut found = None;
    setup_triangle(clip, vp, interp, |s| {
        if found.is_none()
            && (s.y0..=s.y1).contains(&y)
            && s.span(y).is_some_and(|(a, b)| (a..=b).contains(&x))
        {
            found = Some(s.weights_at(x, y));
        }
    });
    found
}

/// The renderer's interpolation at an exact screen point instead of a pixel centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointSample {
    /// Vertices weighted (indices into the primitive's vertex list; unused slots have weight 0).
    pub corners: [u16; 4],
    /// Their weights (summing to 1).
    pub weights: [f32; 4],
    /// Window depth at the point.
    pub depth: f32,
    /// How far inside the point is, in pixels (negative outside, 0 on the boundary): for a
    /// triangle the distance to the nearest edge of its snapped piece ([`TriSetup::inside_px`]),
    /// for the scanline walk the distance along the row to the nearer end of its span.
    pub inside_px: f64,
}

/// The weights [`triangle`] gives at screen point `q` (pixels, y down) instead of a pixel
/// centre: the planes of the piece of [`setup_triangle`] that contains `q` most deeply (so
/// unsnapped weights, as at pixel centres), with how deep. `None` if no piece is set up (culled,
/// clipped away, or its box misses the viewport); a point outside the triangle gets the nearest
/// piece and a negative `inside_px`, and the caller decides what counts as on it.
pub fn triangle_at(
    clip: [Vec4; 3],
    vp: Viewport,
    interp: Interpolation,
    q: DVec2,
) -> Option<PointSample> {
    let mut best: Option<(f64, TriSetup)> = None;
    setup_triangle(clip, vp, interp, |s| {
        let d = s.inside_px(q.x, q.y);
        if best.is_none_or(|(b, _)| d > b) {
            best = Some((d, s));
        }
    });
    best.map(|(d, s)| {
        let w = s.weights_at_point(q.x, q.y);
        PointSample {
            corners: [0, 1, 2, 0],
            weights: [w[0], w[1], w[2], 0.0],
            depth: s.depth_at_point(q.x, q.y),
            inside_px: d,
        }
    })
}

/// Per-vertex interpolation data of a clipped sub-triangle `t`: its weights over the original
/// triangle's vertices, λ pre-divided by w for perspective-correct interpolation (with 1/w), or
/// the clipper's μ for affine interpolation (with 1/w taken as 1).
fn vertex_weights(t: &[CVert; 3], interp: Interpolation) -> ([Vec3; 3], [f32; 3]) {
    let mut wts = [Vec3::ZERO; 3];
    let mut inv_w = [0.0f32; 3];
    for k in 0..3 {
        let w = t[k].clip.w;
        match interp {
            Interpolation::Perspective => {
                inv_w[k] = 1.0 / w;
                wts[k] = t[k].lambda * inv_w[k];
            }
            Interpolation::Affine => {
                // The weights the clipper carried by GL's screen parameter (`screen_parameter`).
                wts[k] = t[k].mu;
                inv_w[k] = 1.0;
            }
        }
    }
    (wts, inv_w)
}

/// `a.map(f)` for three elements, written out: the set-up's `map`s on arrays compiled to
/// out-of-line `try_map` calls (~150 instructions a triangle with their copies).
#[inline(always)]
fn map3<T, U>(a: [T; 3], f: impl Fn(T) -> U) -> [U; 3] {
    let [x, y, z] = a;
    [f(x), f(y), f(z)]
}

/// The planes of the screen barycentrics b_k = C_k + A_k dx + B_k dy of a set-up triangle, with
/// (dx, dy) the offset from the pixel centre `first` (the box's first pixel): `p` are its snapped
/// vertices (edge functions positive inside, doubled `area` in sub-pixel units), `sf` the same
/// vertices unsnapped.
fn barycentric_planes(
    p: &[IPoint; 3],
    sf: &[(f64, f64); 3],
    area: i64,
    first: (i64, i64),
) -> [[f64; 3]; 3] {
    let (px0, py0) = first;
    let ends = [(p[1], p[2]), (p[2], p[0]), (p[0], p[1])];
    let cx0 = (px0 << SUBPIXEL_BITS) + HALF;
    let cy0 = (py0 << SUBPIXEL_BITS) + HALF;
    // Coverage uses the snapped vertices (exact, watertight); the weights use the unsnapped ones,
    // as GL's barycentrics are defined on the vertices' window coordinates (GL 4.6 §14.6.1) and
    // llvmpipe computes them. Weights of the snapped triangle are off by up to (1/512 px) / size,
    // 7e-4 in Gouraud colour on 5 px triangles against llvmpipe (tests/glref.rs). A triangle that
    // snapping changed by half its area or more (sub-pixel slivers) keeps the snapped weights,
    // which stay in [0, 1] where the unsnapped ones would extrapolate far outside.
    let fedge = |a: (f64, f64), b: (f64, f64), x: f64, y: f64| {
        (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)
    };
    let sub_area = area as f64 / (SUB * SUB);
    let interp_area = fedge(sf[0], sf[1], sf[2].0, sf[2].1);
    let unsnapped = interp_area > 0.5 * sub_area && interp_area < 2.0 * sub_area;
    // Screen barycentrics b_k are affine in the pixel centre: b_k = C_k + A_k dx + B_k dy with
    // (dx, dy) the offset from the first pixel centre of the box. So are everything they weight
    // (z, the weights pre-divided by w, and 1/w): set up each plane once in f64, then evaluate it
    // per pixel with two multiply-adds, without drift (no incremental accumulation).
    let (ox, oy) = (px0 as f64 + 0.5, py0 as f64 + 0.5);
    if unsnapped {
        let fends = [(sf[1], sf[2]), (sf[2], sf[0]), (sf[0], sf[1])];
        map3(fends, |(a, b)| {
            let inv = 1.0 / interp_area;
            [
                fedge(a, b, ox, oy) * inv,
                -(b.1 - a.1) * inv,
                (b.0 - a.0) * inv,
            ]
        })
    } else {
        map3([0, 1, 2], |k| {
            let (a, b) = ends[k];
            let inv = 1.0 / area as f64;
            let c = edge(a, b, cx0, cy0) as f64;
            [
                c * inv,
                -((b.y - a.y) as f64) * SUB * inv,
                (b.x - a.x) as f64 * SUB * inv,
            ]
        })
    }
}

/// Set up one piece of a clipped triangle; returns whether it was culled.
fn setup_clipped(
    t: &[CVert; 3],
    vp: Viewport,
    interp: Interpolation,
    out: &mut impl FnMut(TriSetup),
) -> bool {
    // A vertex at the eye (w = 0) lies on the near plane z = −w when z = 0 too, so clipping keeps
    // it; it has no screen position. Such a triangle touches the eye and covers nothing drawable.
    if t.iter().any(|v| v.clip.w.is_nan() || v.clip.w <= 0.0) {
        return true;
    }
    let s = map3(*t, |v| vp.to_screen(v.clip));
    if s.iter().any(|v| !v.is_finite()) {
        return true;
    }
    if !s.iter().all(|v| vp.in_guard_band(*v)) {
        // Only rounding can leave a clipped vertex at w ≤ 0 or outside the guard band; its
        // snapped position would overflow the integer edge functions. Nothing to draw.
        return true;
    }
    let mut p = map3(s, |v| IPoint {
        x: snap_to_subpixel(v.x),
        y: snap_to_subpixel(v.y),
    });
    let (mut wts, mut inv_w) = vertex_weights(t, interp);
    let mut z = map3(s, |v| v.z);
    // Unsnapped screen positions for the weights (see `interp_area` below).
    let mut sf = map3(s, |v| (v.x as f64, v.y as f64));
    let mut area = edge(p[0], p[1], p[2].x, p[2].y);
    if area == 0 {
        return true;
    }
    if area < 0 {
        // Make edge functions positive inside by swapping two vertices.
        p.swap(1, 2);
        wts.swap(1, 2);
        inv_w.swap(1, 2);
        z.swap(1, 2);
        sf.swap(1, 2);
        area = -area;
    }
    let xmin = p.iter().map(|q| q.x).min().unwrap_or(0);
    let xmax = p.iter().map(|q| q.x).max().unwrap_or(0);
    let ymin = p.iter().map(|q| q.y).min().unwrap_or(0);
    let ymax = p.iter().map(|q| q.y).max().unwrap_or(0);
    // Pixel x covers centre x*SUB + HALF; first centre ≥ xmin.
    let px0 = ((xmin - HALF + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS).max(0);
    let px1 = ((xmax - HALF) >> SUBPIXEL_BITS).min(vp.width as i64 - 1);
    let py0 = ((ymin - HALF + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS).max(0);
    let py1 = ((ymax - HALF) >> SUBPIXEL_BITS).min(vp.height as i64 - 1);
    if px0 > px1 || py0 > py1 {
        return false;
    }
    // Edge k is opposite vertex k: e0 = edge(p1, p2), proportional to λ0.
    let ends = [(p[1], p[2]), (p[2], p[0]), (p[0], p[1])];
    let bias: [i64; 3] = map3(ends, |(a, b)| if owns_edge(a, b) { 0 } else { -1 });
    let step_x: [i64; 3] = map3(ends, |(a, b)| -(b.y - a.y) << SUBPIXEL_BITS);
    let step_y: [i64; 3] = map3(ends, |(a, b)| (b.x - a.x) << SUBPIXEL_BITS);
    let cx0 = (px0 << SUBPIXEL_BITS) + HALF;
    let cy0 = (py0 << SUBPIXEL_BITS) + HALF;
    let row0: [i64; 3] = map3([0, 1, 2], |k| {
        edge(ends[k].0, ends[k].1, cx0, cy0) + bias[k]
    });
    let bary_planes = barycentric_planes(&p, &sf, area, (px0, py0));
    // Planes stay in f64: it keeps the weights within ~1e-7 of exact under strong perspective
    // (1/w varying tenfold).
    let plane = |v: [f32; 3]| -> [f64; 3] {
        let mut out = [0.0f64; 3];
        for k in 0..3 {
            for c in 0..3 {
                out[c] += bary_planes[k][c] * v[k] as f64;
            }
        }
        out
    };
    out(TriSetup {
        x0: px0 as u32,
        x1: px1 as u32,
        y0: py0 as u32,
        y1: py1 as u32,
        row0,
        step_x,
        step_y,
        pz: plane(z),
        pw: [
            plane([wts[0].x, wts[1].x, wts[2].x]),
            plane([wts[0].y, wts[1].y, wts[2].y]),
            plane([wts[0].z, wts[1].z, wts[2].z]),
        ],
        pd: plane(inv_w),
    });
    false
}

/// The rows (inside the viewport, possibly none) that [`scanline_polygon`] can emit fragments on,
/// or `None` if it cannot draw the polygon (the caller then triangulates it).
pub fn scanline_rows(clip: &[Vec4], vp: Viewport) -> Option<std::ops::Range<u32>> {
    if clip.len() < 3 || clip.len() > u16::MAX as usize {
        return None;
    }
    for &c in clip {
        if !c.is_finite() || (0..6).any(|k| plane_dist(c, k) < 0.0) {
            return None;
        }
    }
    let mut ys = (i64::MAX, i64::MIN);
    for &c in clip {
        let v = vp.to_screen(c);
        if !vp.in_guard_band(v) {
            // A vertex at w = 0 (the clip-space origin passes every plane test) or below f32's
            // normal range: the caller's triangle path culls it.
            return None;
        }
        let y = snap_to_subpixel(v.y);
        ys = (ys.0.min(y), ys.1.max(y));
    }
    let py0 = ((ys.0 - HALF + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS).max(0);
    let py1 = ((ys.1 - HALF) >> SUBPIXEL_BITS).min(vp.height as i64 - 1);
    Some(if py0 > py1 {
        0..0
    } else {
        py0 as u32..py1 as u32 + 1
    })
}

/// A polygon projected for the scanline walk: window positions (for depth), snapped positions
/// (for the walk) and the perspective factors 1/w (all 1 for affine interpolation).
struct ScanPoly {
    s: Vec<Vec3>,
    p: Vec<IPoint>,
    inv_w: Vec<f32>,
}

impl ScanPoly {
    /// `clip` must have passed [`scanline_rows`].
    fn new(clip: &[Vec4], vp: Viewport, interp: Interpolation) -> Self {
        let s: Vec<Vec3> = clip.iter().map(|&c| vp.to_screen(c)).collect();
        let p = s
            .iter()
            .map(|v| IPoint {
                x: snap_to_subpixel(v.x),
                y: snap_to_subpixel(v.y),
            })
            .collect();
        let inv_w = match interp {
            Interpolation::Perspective => clip.iter().map(|c| 1.0 / c.w).collect(),
            Interpolation::Affine => vec![1.0; clip.len()],
        };
        Self { s, p, inv_w }
    }

    /// The edges crossing the row at `cy` (sub-pixels, y down), sorted by x, into `xs`. Each edge
    /// is taken in its canonical direction (top to bottom) so that a shared edge gives the same
    /// crossing, and rows are half-open: an edge crosses the rows with y_top ≤ cy < y_bottom
    /// (horizontal edges never). Integer `cy` (a row of pixel centres) is exact in f64.
    fn crossings(&self, cy: f64, xs: &mut Vec<Cross>) {
        let (p, n) = (&self.p, self.p.len());
        xs.clear();
        for i in 0..n {
            let (mut a, mut b) = (i, (i + 1) % n);
            if p[a].y > p[b].y || (p[a].y == p[b].y && p[a].x > p[b].x) {
                std::mem::swap(&mut a, &mut b);
            }
            if !((p[a].y as f64) <= cy && cy < p[b].y as f64) {
                continue;
            }
            let t = (cy - p[a].y as f64) / (p[b].y - p[a].y) as f64;
            let x = p[a].x as f64 + t * (p[b].x - p[a].x) as f64;
            xs.push(Cross {
                x,
                a,
                b,
                t: t as f32,
            });
        }
        xs.sort_by(|l, r| l.x.total_cmp(&r.x));
    }

    /// Parameter along the span from crossing `l` to crossing `r` at `cx` (sub-pixels).
    #[inline]
    fn span_u(l: &Cross, r: &Cross, cx: f64) -> f32 {
        if r.x > l.x {
            ((cx - l.x) / (r.x - l.x)) as f32
        } else {
            0.0
        }
    }

    /// Weights and depth at parameter `u` of the span from `l` to `r`: along the two crossed
    /// edges, then along the span, perspective-corrected by 1/w in perspective mode.
    #[inline]
    fn at(&self, l: &Cross, r: &Cross, u: f32) -> ([u16; 4], [f32; 4], f32) {
        let iw = &self.inv_w;
        let (la, lb, ra, rb) = (iw[l.a], iw[l.b], iw[r.a], iw[r.b]);
        let s = &self.s;
        let zl = s[l.a].z + l.t * (s[l.b].z - s[l.a].z);
        let zr = s[r.a].z + r.t * (s[r.b].z - s[r.a].z);
        let mut w = [
            (1.0 - u) * (1.0 - l.t) * la,
            (1.0 - u) * l.t * lb,
            u * (1.0 - r.t) * ra,
            u * r.t * rb,
        ];
        let den: f32 = w.iter().sum();
        for x in &mut w {
            *x /= den;
        }
        (
            [l.a as u16, l.b as u16, r.a as u16, r.b as u16],
            w,
            zl + u * (zr - zl),
        )
    }
}

/// One crossing of a row with a polygon edge: x on the row (sub-pixels), the edge's endpoints in
/// canonical order, and the parameter along it.
struct Cross {
    x: f64,
    a: usize,
    b: usize,
    t: f32,
}

/// Rasterize a polygon by the textbook scanline method: on each row through pixel centres,
/// interpolate along the two crossing edges, then along the span between them. Returns `None` if
/// the polygon is not wholly in front of the near plane and inside the guard band (the caller then
/// triangulates it). Handles convex and non-convex polygons (even-odd spans).
///
/// The weights at a pixel combine at most four vertices (the two endpoints of each crossing edge),
/// which is why the result depends on the polygon's orientation on screen.
pub fn scanline_polygon(
    clip: &[Vec4],
    vp: Viewport,
    rect: Rect,
    interp: Interpolation,
    mut emit: impl FnMut(Fragment),
) -> Option<RasterStats> {
    let mut stats = RasterStats::default();
    scanline_rows(clip, vp)?;
    let poly = ScanPoly::new(clip, vp, interp);
    let p = &poly.p;
    let ymin = p.iter().map(|q| q.y).min()?;
    let ymax = p.iter().map(|q| q.y).max()?;
    let py0 = ((ymin - HALF + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS).max(rect.y0 as i64);
    let py1 = ((ymax - HALF) >> SUBPIXEL_BITS).min(rect.y1 as i64 - 1);
    let mut xs: Vec<Cross> = Vec::with_capacity(p.len());
    for py in py0..=py1 {
        let cy = (py << SUBPIXEL_BITS) + HALF;
        poly.crossings(cy as f64, &mut xs);
        for pair in xs.chunks_exact(2) {
            let (l, r) = (&pair[0], &pair[1]);
            // Pixel centres with xl ≤ cx < xr.
            let first = ((l.x - HALF as f64) / SUB).ceil() as i64;
            let last = ((r.x - HALF as f64) / SUB).ceil() as i64 - 1;
            let first = first.max(rect.x0 as i64);
            let last = last.min(rect.x1 as i64 - 1);
            if first > last {
                continue;
            }
            for px in first..=last {
                let cx = ((px << SUBPIXEL_BITS) + HALF) as f64;
                let (corners, weights, z) = poly.at(l, r, ScanPoly::span_u(l, r, cx));
                emit(Fragment {
                    x: px as u32,
                    y: py as u32,
                    z,
                    corners,
                    weights,
                });
                stats.fragments += 1;
            }
        }
    }
    Some(stats)
}

/// The scanline walk of [`scanline_polygon`] at screen point `q` (pixels, y down) instead of a
/// pixel centre: the same snapped vertices, canonical edges and half-open rows, on the row
/// through `q`, in the span that holds `q.x` (or the nearest span, with a negative `inside_px`;
/// the span parameter is then clamped to its end). At a pixel centre it gives the fragment's
/// bits. `None` if the walk cannot draw the polygon (see [`scanline_rows`]: the renderer draws
/// its fan instead) or no edge crosses that row.
pub fn scanline_polygon_at(
    clip: &[Vec4],
    vp: Viewport,
    interp: Interpolation,
    q: DVec2,
) -> Option<PointSample> {
    scanline_rows(clip, vp)?;
    let poly = ScanPoly::new(clip, vp, interp);
    let mut xs = Vec::with_capacity(poly.p.len());
    poly.crossings(q.y * SUB, &mut xs);
    let qx = q.x * SUB;
    let (d, pair) = xs
        .chunks_exact(2)
        .map(|pair| ((qx - pair[0].x).min(pair[1].x - qx) / SUB, pair))
        .max_by(|a, b| a.0.total_cmp(&b.0))?;
    let (l, r) = (&pair[0], &pair[1]);
    let (corners, weights, depth) = poly.at(l, r, ScanPoly::span_u(l, r, qx).clamp(0.0, 1.0));
    Some(PointSample {
        corners,
        weights,
        depth,
        inside_px: d,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const VP: Viewport = Viewport {
        width: 64,
        height: 48,
    };
    const ALL: Rect = Rect {
        x0: 0,
        y0: 0,
        x1: 64,
        y1: 48,
    };

    /// A quad under perspective (w from 1 to 3) and a triangle that the near plane cuts.
    fn quad() -> [Vec4; 4] {
        [
            Vec4::new(-0.9, -0.8, 0.1, 1.0),
            Vec4::new(2.1, -1.9, 0.5, 3.0),
            Vec4::new(1.8, 2.4, 0.9, 2.8),
            Vec4::new(-0.7, 0.6, 0.2, 1.1),
        ]
    }

    /// The set-ups of many pseudo-random triangles in `vp` (large, small, thin, with horizontal
    /// and vertical edges, both windings, under perspective).
    fn random_setups(vp: Viewport, count: usize) -> Vec<TriSetup> {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut out = Vec::new();
        for i in 0..count {
            let scale = [1.2, 0.3, 0.05][i % 3];
            let mut v: [Vec4; 3] = std::array::from_fn(|_| {
                let w = 1.0 + 2.0 * next();
                Vec4::new(
                    (scale * (2.0 * next() - 1.0)) as f32 * w as f32,
                    (scale * (2.0 * next() - 1.0)) as f32 * w as f32,
                    0.5 * w as f32,
                    w as f32,
                )
            });
            match i % 5 {
                // A horizontal and a vertical edge (a column step or a row step of zero).
                1 => {
                    v[1].y = v[0].y / v[0].w * v[1].w;
                    v[2].x = v[0].x / v[0].w * v[2].w;
                }
                // A sliver.
                2 => v[2] = v[0].lerp(v[1], 0.37) + Vec4::new(0.003, -0.002, 0.0, 0.0),
                _ => {}
            }
            setup_triangle(v, vp, Interpolation::Perspective, |s| out.push(s));
        }
        out
    }

    #[test]
    fn the_row_planes_are_the_pixel_evaluations() {
        let vp = Viewport {
            width: 301,
            height: 203,
        };
        let mut pixels = 0;
        for s in random_setups(vp, 600) {
            for y in [s.y0, (s.y0 + s.y1) / 2, s.y1] {
                let Some((a, b)) = s.span(y) else { continue };
                let (z, wr) = (s.depth_row(a, y), s.weights_plane_row(a, y));
                let mut w: [Vec<f32>; 3] = std::array::from_fn(|_| vec![0.0; (b - a + 1) as usize]);
                let [w0, w1, w2] = &mut w;
                s.weights_row(a, y, [w0, w1, w2]);
                for x in a..=b {
                    let t = (x - a) as usize;
                    assert_eq!(z.at(t).to_bits(), s.depth_at(x, y).to_bits());
                    let at = s.weights_at(x, y).map(f32::to_bits);
                    assert_eq!(wr.at(t).map(f32::to_bits), at, "{s:?} ({x}, {y})");
                    assert_eq!([w[0][t], w[1][t], w[2][t]].map(f32::to_bits), at);
                    pixels += 1;
                }
            }
        }
        assert!(pixels > 10_000, "{pixels} pixels");
    }

    #[test]
    fn point_evaluation_at_pixel_centres_is_the_fragment() {
        let q = quad();
        let near_cut = [q[0], Vec4::new(0.3, 0.2, -2.0, -0.5), q[2]];
        for interp in [Interpolation::Perspective, Interpolation::Affine] {
            for tri in [[q[0], q[1], q[2]], near_cut] {
                let mut n = 0;
                triangle(tri, VP, ALL, interp, |fr| {
                    let c = DVec2::new(fr.x as f64 + 0.5, fr.y as f64 + 0.5);
                    let s = triangle_at(tri, VP, interp, c).unwrap();
                    assert!(s.inside_px >= 0.0, "{fr:?} {s:?}");
                    assert_eq!(s.weights, fr.weights, "{fr:?}");
                    assert_eq!(s.depth, fr.z);
                    let w = weights_at_pixel(tri, VP, interp, fr.x, fr.y).unwrap();
                    assert_eq!(w, [fr.weights[0], fr.weights[1], fr.weights[2]]);
                    n += 1;
                });
                assert!(n > 20, "{n} fragments");
            }
            let mut n = 0;
            scanline_polygon(&q, VP, ALL, interp, |fr| {
                let c = DVec2::new(fr.x as f64 + 0.5, fr.y as f64 + 0.5);
                let s = scanline_polygon_at(&q, VP, interp, c).unwrap();
                assert!(s.inside_px >= 0.0, "{fr:?} {s:?}");
                assert_eq!(
                    (s.corners, s.weights, s.depth),
                    (fr.corners, fr.weights, fr.z)
                );
                n += 1;
            })
            .unwrap();
            assert!(n > 20, "{n} fragments");
        }
    }

    #[test]
    fn uncovered_centres_have_no_weights_and_points_outside_are_negative() {
        let q = quad();
        let tri = [q[0], q[1], q[2]];
        let mut covered = vec![false; 64 * 48];
        triangle(tri, VP, ALL, Interpolation::Perspective, |fr| {
            covered[(fr.y * 64 + fr.x) as usize] = true;
        });
        for y in 0..48 {
            for x in 0..64 {
                let w = weights_at_pixel(tri, VP, Interpolation::Perspective, x, y);
                assert_eq!(w.is_some(), covered[(y * 64 + x) as usize], "({x}, {y})");
            }
        }
        let far = DVec2::new(1.0, 47.0);
        assert!(
            triangle_at(tri, VP, Interpolation::Perspective, far)
                .unwrap()
                .inside_px
                < -1.0
        );
    }

    /// A clip-space point of eye-space position `e` under a perspective projection with focal
    /// length 1, near 1 and far 10.
    fn clip_of(e: Vec3) -> Vec4 {
        let (n, f) = (1.0f32, 10.0f32);
        Vec4::new(
            e.x,
            e.y,
            -(f + n) / (f - n) * e.z - 2.0 * f * n / (f - n),
            -e.z,
        )
    }

    /// GL's screen parameter of a new vertex on the near plane, for an edge from a point behind
    /// the eye (w < 0) to one in front: the division-free form equals the parameter of the
    /// divided screen coordinates on either axis, lies outside [0, 1] (the screen segment
    /// passes through infinity), and is 1 in the limit of the outside endpoint at the eye plane.
    #[test]
    fn analytic_screen_parameter_is_the_parameter_on_the_screen() {
        let inside = clip_of(Vec3::new(0.3, -0.2, -3.0));
        let d = |c: Vec4| c.z + c.w;
        for (e, tol) in [
            (Vec3::new(-0.8, 0.4, 0.5), 1e-6),
            (Vec3::new(-0.8, 0.4, 0.0), 0.0),
        ] {
            let out = clip_of(e);
            assert!(d(out) < 0.0 && d(inside) > 0.0);
            let t3 = d(out) / (d(out) - d(inside));
            let dst = out.lerp(inside, t3);
            let got = screen_parameter(out, inside, dst, t3) as f64;
            if out.w == 0.0 {
                assert_eq!(got, 1.0);
                continue;
            }
            for k in 0..2 {
                let s = |c: Vec4| c[k] as f64 / c.w as f64;
                let expect = (s(dst) - s(out)) / (s(inside) - s(out));
                assert!(
                    (got - expect).abs() <= tol * expect.abs(),
                    "axis {k}: {got} vs {expect}"
                );
                assert!(!(0.0..=1.0).contains(&expect), "{expect}");
            }
        }
    }

    #[test]
    fn rounding_without_the_libm_call_is_round() {
        let special = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            0.499_999_999_999_999_94,
            -0.499_999_999_999_999_94,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            9_007_199_254_740_993.0,
            // 2^63 (i64::MAX + 1, saturating) and −2^63 (i64::MIN).
            9_223_372_036_854_775_808.0,
            -9_223_372_036_854_775_808.0,
            1.5 * 9_223_372_036_854_775_808.0,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for x in special {
            assert_eq!(round_half_away(x), x.round() as i64, "{x}");
        }
        // Every 65 521st f32 bit pattern (all classes and exponents), scaled as the snap does,
        // and each one's neighbours at ±0.5 from it.
        for bits in (0..=u32::MAX).step_by(65_521) {
            let v = f32::from_bits(bits) as f64 * SUB;
            for x in [v, v + 0.5, v - 0.5] {
                assert_eq!(round_half_away(x), x.round() as i64, "{x}");
            }
            let v = f32::from_bits(bits);
            assert_eq!(snap_to_subpixel(v), (v as f64 * SUB).round() as i64, "{v}");
        }
    }

    #[test]
    fn snapping_rounds_to_the_nearest_subpixel() {
        assert_eq!(snap_to_subpixel(1.0), 256);
        assert_eq!(snap_to_subpixel(0.5 / 256.0), 1);
        assert_eq!(snap_to_subpixel(-0.4 / 256.0), 0);
        assert_eq!(snapped_px(10.3), (10.3f32 as f64 * 256.0).round() / 256.0);
    }
}
