//! Per tile, while its buffers are in cache: clear it, depth-test its binned pieces span by
//! span into a visibility buffer (one piece index a pixel), then shade each visible pixel once,
//! run by run along a row (flat / Gouraud colour, or Phong batches for the lane kernel;
//! docs/model.md §2). The loops are compiled per vector unit ([`crate::arch::dispatch`]).

use super::setup::{POLY_BIT, PieceParts, Poly, TILE_ROWS};
use super::vertex::Pool;
use super::{Interpolation, PhongKernel, Primitive, Shading};
use crate::arch::Isa;
use crate::buffers::{Framebuffer, to_u8_linear};
use crate::illum::unit_normal;
use crate::raster::{self, Fragment, Rect, Viewport};
use crate::scene::Instance;
use glam::Vec3;

/// Largest Phong batch shaded at once (pixels): keeps the batch's columns in L1/L2.
const PHONG_BATCH: usize = 1024;

/// A Phong run's weights and batch columns are computed for its length rounded up to a multiple
/// of this (the widest vector of f32 lanes), so the loops end without a scalar remainder; the
/// extra lanes are scratch, never shaded or stored.
const RUN_PAD: usize = 8;

/// Visibility-buffer value of a pixel whose visible fragment comes from a scanline polygon; its
/// record is in the tile's [`Scratch::poly_vis`]. Triangle pieces store their index (< [`POLY_BIT`]).
const POLY_MARK: u32 = u32::MAX - 1;

/// Phong pixels of one material, in structure-of-arrays form, gathered in runs of consecutive
/// pixels and shaded together (lane kernel or scalar model).
struct PhongBatch {
    material: Option<crate::Material>,
    /// The index of [`PhongBatch::material`] in the frame's materials, when known: a run of the
    /// same index is accepted without comparing the material's values.
    material_index: Option<usize>,
    /// Pixels held (a prefix of every column).
    len: usize,
    /// Runs of consecutive tile pixels: (first pixel, length), in batch order.
    runs: Vec<(usize, usize)>,
    /// p x, y, z and n x, y, z, of fixed length (the capacity).
    cols: [Vec<f32>; 6],
    /// r, g, b, of the same length.
    out: [Vec<f32>; 3],
}

impl PhongBatch {
    fn with_capacity(n: usize) -> Self {
        let v = || vec![0.0f32; n];
        Self {
            material: None,
            material_index: None,
            len: 0,
            runs: Vec::new(),
            cols: [v(), v(), v(), v(), v(), v()],
            out: [v(), v(), v()],
        }
    }

    /// Whether pixels of material `m` (index `index` in the frame's materials) join the batch:
    /// the batch's material has the same values (a kept index implies it).
    #[inline(always)]
    fn accepts(&mut self, index: usize, m: &crate::Material) -> bool {
        if self.material_index == Some(index) {
            return true;
        }
        let same = self.material.as_ref() == Some(m);
        if same {
            self.material_index = Some(index);
        }
        same
    }

    /// Start the (empty) batch on material `m`, index `index` in the frame's materials. The
    /// index is kept only for a material equal to itself (no NaN), so that accepting by index
    /// takes the batches the value comparison takes.
    #[inline(always)]
    fn set_material(&mut self, index: usize, m: &crate::Material) {
        self.material = Some(*m);
        self.material_index = PartialEq::eq(m, m).then_some(index);
    }

    /// Append pixels `j..j + n` and return their six columns (p x, y, z, n x, y, z) to fill,
    /// each `n_fill ≥ n` long: entries past the `n` pixels are scratch room (overwritten by the
    /// next append, never shaded), so a caller may fill whole vector widths.
    #[inline(always)]
    fn extend(&mut self, j: usize, n: usize, n_fill: usize) -> [&mut [f32]; 6] {
        debug_assert!(n <= n_fill);
        let start = self.len;
        self.len += n;
        let end = start + n_fill;
        if end > self.cols[0].len() {
            for c in self.cols.iter_mut().chain(&mut self.out) {
                c.resize(end, 0.0);
            }
        }
        match self.runs.last_mut() {
            Some((j0, n0)) if *j0 + *n0 == j => *n0 += n,
            _ => self.runs.push((j, n)),
        }
        let [a, b, c, d, e, f] = &mut self.cols;
        [
            &mut a[start..end],
            &mut b[start..end],
            &mut c[start..end],
            &mut d[start..end],
            &mut e[start..end],
            &mut f[start..end],
        ]
    }

    fn push(&mut self, j: usize, p: Vec3, n: Vec3) {
        let cols = self.extend(j, 1, 1);
        for k in 0..3 {
            cols[k][0] = p[k];
            cols[k + 3][0] = n[k];
        }
    }

    /// Shade the batch into `col` and `rgb8` (those not empty) and empty it. Inlined into the
    /// tile loop, so that the copies out of the batch are compiled for the CPU's vector unit.
    #[inline(always)]
    fn flush(
        &mut self,
        model: crate::shade::Model<'_>,
        cam: &crate::Camera,
        kernel: PhongKernel,
        isa: Isa,
        col: &mut [Vec3],
        rgb8: &mut [u8],
    ) {
        let Some(m) = self.material else { return };
        let n = self.len;
        if n == 0 {
            return;
        }
        let c = &self.cols;
        match kernel {
            PhongKernel::Lanes => {
                let [r, g, b] = &mut self.out;
                crate::shade::shade_isa(
                    isa,
                    model,
                    &m,
                    crate::shade::Viewer::of(cam),
                    crate::shade::GBuf {
                        p: [&c[0][..n], &c[1][..n], &c[2][..n]],
                        n: [&c[3][..n], &c[4][..n], &c[5][..n]],
                    },
                    Vec3::Z,
                    crate::shade::Out {
                        c: [&mut r[..n], &mut g[..n], &mut b[..n]],
                    },
                );
            }
            PhongKernel::Scalar => {
                for k in 0..n {
                    let p = Vec3::new(c[0][k], c[1][k], c[2][k]);
                    let n = Vec3::new(c[3][k], c[4][k], c[5][k]);
                    let nn = crate::vertex::phong_normal(n, Vec3::Z, model.normals);
                    let v = crate::vertex::shade_seen_with(
                        model.lighting,
                        &model.rules,
                        cam,
                        &m,
                        p,
                        nn,
                    );
                    (self.out[0][k], self.out[1][k], self.out[2][k]) = (v.x, v.y, v.z);
                }
            }
        }
        let mut o = 0;
        let [r, g, b] = &self.out;
        for &(j, len) in &self.runs {
            let (r, g, b) = (&r[o..o + len], &g[o..o + len], &b[o..o + len]);
            if !col.is_empty() {
                for (t, px) in col[j..j + len].iter_mut().enumerate() {
                    *px = Vec3::new(r[t], g[t], b[t]);
                }
            }
            if !rgb8.is_empty() {
                // Straight from the kernel's channels: no float colour buffer in between.
                crate::buffers::put_rgb8(&mut rgb8[3 * j..3 * (j + len)], r, g, b);
            }
            o += len;
        }
        self.runs.clear();
        self.len = 0;
    }
}

/// Visibility record of a scanline-polygon pixel: up to four pool vertices and their weights.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PolyVis {
    prim: u32,
    verts: [u32; 4],
    weights: [f32; 4],
}

/// Everything shared, read-only, by the tiles of one frame.
pub(super) struct Frame<'a> {
    pub(super) pool: &'a Pool,
    pub(super) prims: &'a [Primitive],
    pub(super) instances: &'a [Instance],
    pub(super) materials: &'a [crate::Material],
    pub(super) pieces: &'a PieceParts,
    pub(super) polys: &'a [Poly],
    /// Bin of tile t: `bin_items[bin_start[t]..bin_start[t + 1]]`, in primitive order.
    pub(super) bin_start: &'a [u32],
    pub(super) bin_items: &'a [u32],
    pub(super) cam: &'a crate::Camera,
    pub(super) isa: Isa,
    pub(super) forward: Vec3,
    pub(super) vp: Viewport,
    pub(super) interp: Interpolation,
    pub(super) shading: Shading,
    pub(super) kernel: PhongKernel,
    /// The lighting under the render's conventions, as the Phong kernel takes it.
    pub(super) model: crate::shade::Model<'a>,
}

/// The framebuffer rows of one tile, and its fragment count once drawn.
pub(super) struct Tile<'a> {
    pub(super) index: usize,
    pub(super) y0: u32,
    /// Each buffer is empty where the render does not fill it (`crate::Outputs`).
    pub(super) color: &'a mut [Vec3],
    pub(super) rgb8: &'a mut [u8],
    pub(super) depth: &'a mut [f32],
    pub(super) prim: &'a mut [u32],
    pub(super) coverage: &'a mut [u8],
    pub(super) scalar: &'a mut [f32],
    pub(super) eye_depth: &'a mut [f32],
    pub(super) fragments: u64,
}

/// Per-thread working memory, reused from tile to tile.
pub(super) struct Scratch {
    /// One row of the background colour, and of its 8-bit bytes.
    background: Vec<Vec3>,
    background8: Vec<u8>,
    /// The tile's depth buffer when the framebuffer keeps none.
    depth: Vec<f32>,
    /// A row's depths after the depth test.
    new_depth: Vec<f32>,
    w: [Vec<f32>; 3],
    /// One row of Gouraud colours, channel by channel, for the 8-bit stores.
    rgb: [Vec<f32>; 3],
    poly_vis: Vec<PolyVis>,
    batch: PhongBatch,
}

impl Scratch {
    fn new(width: usize, tile_pixels: usize, polys: bool, background: Vec3) -> Self {
        Self {
            background: vec![background; width],
            background8: (0..width)
                .flat_map(|_| background.to_array().map(to_u8_linear))
                .collect(),
            depth: Vec::with_capacity(tile_pixels),
            new_depth: vec![0.0; width + RUN_PAD],
            w: std::array::from_fn(|_| vec![0.0; width + RUN_PAD]),
            rgb: [vec![0.0; width], vec![0.0; width], vec![0.0; width]],
            poly_vis: if polys {
                vec![PolyVis::default(); tile_pixels]
            } else {
                Vec::new()
            },
            batch: PhongBatch::with_capacity(PHONG_BATCH.max(width) + RUN_PAD),
        }
    }
}

/// One tile's drawing, as one value through the per-CPU dispatch.
struct TileJob<'a, 'f, 't> {
    frame: &'a Frame<'f>,
    tile: &'a mut Tile<'t>,
    scratch: &'a mut Scratch,
}

impl crate::arch::Multiversioned for TileJob<'_, '_, '_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        draw_tile_generic(self.frame, self.tile, self.scratch)
    }
}

/// Draw every tile of `fb` (already sized for the frame) with `threads` threads taking the next
/// undrawn tile from a shared queue; returns the fragment count.
pub(super) fn draw_tiles(
    frame: &Frame<'_>,
    fb: &mut Framebuffer,
    threads: usize,
    background: Vec3,
    cancel: &std::sync::atomic::AtomicBool,
) -> u64 {
    let w = frame.vp.width as usize;
    let tiles = frame.bin_start.len() - 1;
    let tile_px = TILE_ROWS as usize * w;
    let mut queue: Vec<Tile<'_>> = Vec::with_capacity(tiles);
    {
        let mut color = per_tile(&mut fb.color, tile_px);
        let mut rgb8 = per_tile(&mut fb.rgb8, 3 * tile_px);
        let mut depth = per_tile(&mut fb.depth, tile_px);
        let mut coverage = per_tile(&mut fb.coverage, tile_px);
        let mut scalar = per_tile(&mut fb.scalar, tile_px);
        let mut eye_depth = per_tile(&mut fb.eye_depth, tile_px);
        for (index, p) in fb.prim.chunks_mut(tile_px).enumerate().take(tiles) {
            queue.push(Tile {
                index,
                y0: index as u32 * TILE_ROWS,
                color: color(),
                rgb8: rgb8(),
                depth: depth(),
                prim: p,
                coverage: coverage(),
                scalar: scalar(),
                eye_depth: eye_depth(),
                fragments: 0,
            });
        }
    }
    let threads = threads.min(tiles);
    let has_polys = !frame.polys.is_empty();
    let work = |queue: &std::sync::Mutex<std::vec::IntoIter<Tile<'_>>>| -> u64 {
        let mut scratch = Scratch::new(w, tile_px, has_polys, background);
        let mut fragments = 0;
        // A cancelled frame stops between tiles (the caller reports it).
        while !cancel.load(std::sync::atomic::Ordering::Relaxed) {
            let next = queue.lock().unwrap_or_else(|e| e.into_inner()).next();
            let Some(mut tile) = next else { break };
            crate::arch::dispatch(
                frame.isa,
                TileJob {
                    frame,
                    tile: &mut tile,
                    scratch: &mut scratch,
                },
            );
            fragments += tile.fragments;
        }
        fragments
    };
    let queue = std::sync::Mutex::new(queue.into_iter());
    if threads == 1 {
        work(&queue)
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads).map(|_| s.spawn(|| work(&queue))).collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("render tile panicked"))
                .sum()
        })
    }
}

/// The next tile's part of `buf` (`per` entries a tile) at each call; always empty if `buf` is.
fn per_tile<'a, T>(buf: &'a mut [T], per: usize) -> impl FnMut() -> &'a mut [T] + 'a {
    let mut chunks = buf.chunks_mut(per);
    move || chunks.next().unwrap_or_default()
}

/// Write colour `c` to pixel `k` of the tile's colour buffers (those it fills).
#[inline(always)]
fn put(color: &mut [Vec3], rgb8: &mut [u8], k: usize, c: Vec3) {
    if !color.is_empty() {
        color[k] = c;
    }
    if !rgb8.is_empty() {
        rgb8[3 * k..3 * k + 3].copy_from_slice(&c.to_array().map(to_u8_linear));
    }
}

/// Write colour `c` to the pixels `j..end` of the tile's colour buffers (those it fills).
#[inline(always)]
fn put_fill(color: &mut [Vec3], rgb8: &mut [u8], j: usize, end: usize, c: Vec3) {
    if !color.is_empty() {
        color[j..end].fill(c);
    }
    if !rgb8.is_empty() {
        let px = c.to_array().map(to_u8_linear);
        for d in rgb8[3 * j..3 * end].chunks_exact_mut(3) {
            d.copy_from_slice(&px);
        }
    }
}

/// Weighted sum of a triangle piece's three vertex attributes, as the four-weight records of
/// scanline polygons are summed (the fourth weight is +0 on the first vertex): the same
/// operations in the same order, so both paths give the same bits.
#[inline(always)]
fn lerp3(w: [f32; 3], a: [Vec3; 3]) -> Vec3 {
    let mut v = Vec3::ZERO;
    v += w[0] * a[0];
    v += w[1] * a[1];
    v += w[2] * a[2];
    v += 0.0 * a[0];
    v
}

/// Weighted sum of four vertex attributes, in order.
#[inline(always)]
fn lerp4(w: [f32; 4], a: [Vec3; 4]) -> Vec3 {
    let mut v = Vec3::ZERO;
    for k in 0..4 {
        v += w[k] * a[k];
    }
    v
}

/// Weighted scalar attribute: zero weights are skipped (a NaN scalar on an unweighted corner
/// must not leak in).
#[inline(always)]
fn scalar_of(w: &[f32], s: &[f32]) -> f32 {
    let mut acc = 0.0;
    for k in 0..w.len() {
        if w[k] != 0.0 {
            acc += w[k] * s[k];
        }
    }
    acc
}

/// Draw one tile: clear it, depth-test every binned primitive into it (storing the visible piece
/// per pixel), then shade its visible pixels. Called through [`crate::arch::dispatch`] so the
/// loops are compiled for the CPU's vector unit. Without a framebuffer depth buffer the test runs
/// on the thread's own tile buffer; without a coverage buffer nothing is counted per pixel.
#[inline(always)]
fn draw_tile_generic(f: &Frame<'_>, tile: &mut Tile<'_>, scratch: &mut Scratch) {
    let w = f.vp.width as usize;
    let rows = (tile.prim.len() / w) as u32;
    let (ty0, ty1) = (tile.y0, tile.y0 + rows);
    let mut own_depth = std::mem::take(&mut scratch.depth);
    let depth: &mut [f32] = if tile.depth.is_empty() {
        own_depth.resize(tile.prim.len(), 1.0);
        &mut own_depth
    } else {
        &mut *tile.depth
    };
    depth.fill(1.0);
    tile.prim.fill(crate::NO_PRIM);
    tile.coverage.fill(0);
    let counting = !tile.coverage.is_empty();
    let bin = &f.bin_items[f.bin_start[tile.index] as usize..f.bin_start[tile.index + 1] as usize];
    let mut fragments = 0u64;
    for &item in bin {
        if item & POLY_BIT != 0 {
            let poly = &f.polys[(item & !POLY_BIT) as usize];
            let vis = (&mut *tile.prim, &mut *tile.coverage, &mut *depth);
            fragments += poly_visibility(f, poly, tile.y0, vis, &mut scratch.poly_vis);
            continue;
        }
        let s = &f.pieces.get(item).setup;
        for y in s.y0.max(ty0)..=s.y1.min(ty1 - 1) {
            let Some((a, b)) = s.span(y) else { continue };
            let n = (b - a + 1) as usize;
            let i0 = (y - ty0) as usize * w + a as usize;
            fragments += n as u64;
            if counting {
                for c in &mut tile.coverage[i0..i0 + n] {
                    *c = c.saturating_add(1);
                }
            }
            // Whole vector widths where the tile's rows have room: the lanes past the span keep
            // their pixels' depth and piece (rewritten unchanged), so no loop has a remainder.
            let padded = n.next_multiple_of(RUN_PAD);
            let n_fill = if i0 + padded <= depth.len() {
                padded
            } else {
                n
            };
            let nd = &mut scratch.new_depth[..n_fill];
            let d = &mut depth[i0..i0 + n_fill];
            depth_test(
                s.depth_row(a, y),
                d,
                nd,
                &mut tile.prim[i0..i0 + n_fill],
                n,
                item,
            );
            d.copy_from_slice(nd);
        }
    }
    scratch.depth = own_depth;
    tile.fragments = fragments;
    shade_tile(f, tile, scratch);
}

/// Less-than depth test of a span's first `n` pixels (window depths from the plane `z`, evaluated
/// in the loop, stored depths `d`, pieces `p`, all of one length ≥ n): the new depths go to `nd`
/// (the caller copies them to `d`) and `item` to `p` where the test passes; lanes from `n` on
/// never pass. Its own function so that the slices are known not to overlap (no run-time overlap
/// checks per span).
#[inline(always)]
fn depth_test(z: raster::DepthRow, d: &[f32], nd: &mut [f32], p: &mut [u32], n: usize, item: u32) {
    let len = d.len();
    let (nd, p) = (&mut nd[..len], &mut p[..len]);
    for t in 0..len {
        // GL clips outside [0, 1]. Every stored operand is loaded, the tests are combined without
        // short-circuiting and the new depth goes to another buffer (copied to `d` after), so
        // the loop compiles to plain vector loads, blends and stores: storing a location's own
        // value where a test fails (`d` or `z`), or loading `p` only there, compiles to masked
        // stores and loads, which are slow on some CPUs (AMD Zen).
        let (zt, dt, pt) = (z.at(t), d[t], p[t]);
        let pass = ((t as i32) < (n as i32)) & (zt < dt) & in_unit(zt);
        nd[t] = if pass { zt } else { dt };
        p[t] = if pass { item } else { pt };
    }
}

/// `0.0 <= z && z <= 1.0`, on the bits: the f32s in [+0, 1] are the bit patterns up to 1.0's,
/// and −0 (which compares equal to 0) is the one other. Tested on the bits because LLVM moves a
/// float comparison with a constant before the `f64 → f32` rounding of the depth plane (exact
/// for constants), onto the plane's 4-lane f64 halves, and then packs the masks to 8 lanes.
#[inline(always)]
fn in_unit(z: f32) -> bool {
    let u = z.to_bits();
    (u <= 1.0f32.to_bits()) | (u == (-0.0f32).to_bits())
}

/// Depth-test a scanline polygon's fragments on the tile's rows into `depth`; returns the
/// fragment count.
fn poly_visibility(
    f: &Frame<'_>,
    poly: &Poly,
    y0: u32,
    (p, c, d): (&mut [u32], &mut [u8], &mut [f32]),
    pv: &mut [PolyVis],
) -> u64 {
    let w = f.vp.width as usize;
    let rows = (p.len() / w) as u32;
    let rect = Rect {
        x0: 0,
        y0: y0.max(poly.rows.start),
        x1: f.vp.width,
        y1: (y0 + rows).min(poly.rows.end),
    };
    let ty0 = y0 as usize;
    let counting = !c.is_empty();
    let r = raster::scanline_polygon(&poly.clip, f.vp, rect, f.interp, |fr: Fragment| {
        let i = (fr.y as usize - ty0) * w + fr.x as usize;
        if counting {
            c[i] = c[i].saturating_add(1);
        }
        // Less-than depth test on window depth; GL clips outside [0, 1].
        if fr.z < d[i] && (0.0..=1.0).contains(&fr.z) {
            d[i] = fr.z;
            p[i] = POLY_MARK;
            pv[i] = PolyVis {
                prim: poly.prim,
                verts: fr.corners.map(|k| poly.verts[k as usize]),
                weights: fr.weights,
            };
        }
    });
    r.map_or(0, |r| r.fragments)
}

/// Shade the tile's pixels from its visibility buffer: runs of one piece along a row share the
/// piece's vertex data; the weights are recomputed from its planes (the same function of the
/// pixel the rasterizer evaluates), so only the piece index was stored per pixel. Only the
/// buffers the render fills are written.
#[inline(always)]
fn shade_tile(f: &Frame<'_>, tile: &mut Tile<'_>, scratch: &mut Scratch) {
    let w = f.vp.width as usize;
    let pool = f.pool;
    let n_pix = tile.prim.len();
    let aux = !tile.eye_depth.is_empty();
    // Uncovered values everywhere first (long vector stores and copies); covered runs then
    // overwrite them in the cache.
    for row in tile.color.chunks_mut(w) {
        row.copy_from_slice(&scratch.background[..row.len()]);
    }
    for row in tile.rgb8.chunks_mut(3 * w) {
        row.copy_from_slice(&scratch.background8[..row.len()]);
    }
    tile.scalar.fill(f32::NAN);
    tile.eye_depth.fill(f32::INFINITY);
    let mut j = 0;
    while j < n_pix {
        let id = tile.prim[j];
        let row_end = (j / w + 1) * w;
        let end = j + run_len(&tile.prim[j..row_end], id);
        if id == POLY_MARK {
            for k in j..end {
                let v = scratch.poly_vis[k];
                tile.prim[k] = v.prim;
                let pr = &f.prims[v.prim as usize];
                let pw = lerp4(v.weights, v.verts.map(|q| pool.world[q as usize]));
                if aux {
                    tile.eye_depth[k] = (pw - f.cam.eye).dot(f.forward);
                    if pool.has_scalar[pr.instance as usize] {
                        tile.scalar[k] =
                            scalar_of(&v.weights, &v.verts.map(|q| pool.scalar[q as usize]));
                    }
                }
                match f.shading {
                    Shading::Flat => put(tile.color, tile.rgb8, k, pr.flat_color),
                    Shading::Gouraud => {
                        let colors = vertex_colors(pool, pr);
                        let c = lerp4(v.weights, v.verts.map(|q| colors[q as usize]));
                        put(tile.color, tile.rgb8, k, c)
                    }
                    Shading::Phong => {
                        let n = lerp4(v.weights, v.verts.map(|q| pool.normal[q as usize]));
                        // A back face under two-sided lighting: every normal negated (exact, so
                        // the same as interpolating the negated normals).
                        let n = if pr.back_facing { -n } else { n };
                        phong_push(f, &mut scratch.batch, tile, pr, k, pw, n);
                    }
                }
            }
        } else if id != crate::NO_PRIM {
            shade_run(f, tile, scratch, id, j, end);
        }
        j = end;
    }
    scratch.batch.flush(
        f.model,
        f.cam,
        f.kernel,
        f.isa,
        &mut *tile.color,
        &mut *tile.rgb8,
    );
}

/// Length of the run of `id` that starts `p` (`p[0] == id`), scanning 16 entries at a time.
#[inline(always)]
fn run_len(p: &[u32], id: u32) -> usize {
    let mut k = 1;
    while k + 16 <= p.len() {
        if p[k..k + 16].iter().fold(0, |acc, &q| acc | (q ^ id)) != 0 {
            break;
        }
        k += 16;
    }
    while k < p.len() && p[k] == id {
        k += 1;
    }
    k
}

/// Queue a Phong pixel (degenerate interpolated normals fall back to the facet normal here, so
/// the batch holds only normalisable ones).
#[inline(always)]
fn phong_push(
    f: &Frame<'_>,
    batch: &mut PhongBatch,
    tile: &mut Tile<'_>,
    pr: &Primitive,
    k: usize,
    pw: Vec3,
    mut n: Vec3,
) {
    if unit_normal(n).is_none() {
        n = facet_of(pr);
    }
    let mi = f.instances[pr.instance as usize].material;
    if !batch.accepts(mi, &f.materials[mi]) || batch.len >= PHONG_BATCH {
        batch.flush(f.model, f.cam, f.kernel, f.isa, tile.color, tile.rgb8);
        batch.set_material(mi, &f.materials[mi]);
    }
    batch.push(k, pw, n);
}

/// Shade the pixels `j..end` of the tile, all covered by piece `id` on one row.
#[inline(always)]
fn shade_run(
    f: &Frame<'_>,
    tile: &mut Tile<'_>,
    scratch: &mut Scratch,
    id: u32,
    j: usize,
    end: usize,
) {
    let w = f.vp.width as usize;
    let pool = f.pool;
    let piece = f.pieces.get(id);
    let pr = &f.prims[piece.prim as usize];
    let n = end - j;
    let x = (j % w) as u32;
    let y = tile.y0 + (j / w) as u32;
    let aux = !tile.eye_depth.is_empty();
    tile.prim[j..end].fill(piece.prim);
    let Scratch {
        w: [w0, w1, w2],
        rgb,
        batch,
        ..
    } = scratch;
    // Phong weights for whole vector widths (the lanes past `n` are scratch).
    let n_fill = if f.shading == Shading::Phong {
        n.next_multiple_of(RUN_PAD)
    } else {
        n
    };
    let (w0, w1, w2) = (&mut w0[..n_fill], &mut w1[..n_fill], &mut w2[..n_fill]);
    let vv = piece.verts.map(|q| q as usize);
    if f.shading == Shading::Flat && !aux {
        // Nothing per pixel but the colour: no weights needed.
        put_fill(tile.color, tile.rgb8, j, end, pr.flat_color);
        return;
    }
    let has_scalar = aux && pool.has_scalar[pr.instance as usize];
    // Phong evaluates its weights inside its own lane loop (`phong_columns`): the row of
    // weights is needed only for the scalar attribute.
    if f.shading != Shading::Phong || has_scalar {
        piece
            .setup
            .weights_row(x, y, [&mut *w0, &mut *w1, &mut *w2]);
    }
    let world = vv.map(|q| pool.world[q]);
    if aux && f.shading != Shading::Phong {
        let eye = &mut tile.eye_depth[j..end];
        for t in 0..n {
            let pw = lerp3([w0[t], w1[t], w2[t]], world);
            eye[t] = (pw - f.cam.eye).dot(f.forward);
        }
    }
    if has_scalar {
        let sca = &mut tile.scalar[j..end];
        let s = vv.map(|q| pool.scalar[q]);
        for t in 0..n {
            sca[t] = scalar_of(&[w0[t], w1[t], w2[t], 0.0], &[s[0], s[1], s[2], s[0]]);
        }
    }
    match f.shading {
        Shading::Flat => put_fill(tile.color, tile.rgb8, j, end, pr.flat_color),
        Shading::Gouraud => {
            let colors = vertex_colors(pool, pr);
            let c = vv.map(|q| colors[q]);
            if !tile.color.is_empty() {
                for (t, col) in tile.color[j..end].iter_mut().enumerate() {
                    *col = lerp3([w0[t], w1[t], w2[t]], c);
                }
            }
            if !tile.rgb8.is_empty() {
                // Channel by channel, then the vectorised 8-bit stores.
                let [r, g, b] = rgb;
                let (r, g, b) = (&mut r[..n], &mut g[..n], &mut b[..n]);
                for t in 0..n {
                    let v = lerp3([w0[t], w1[t], w2[t]], c);
                    (r[t], g[t], b[t]) = (v.x, v.y, v.z);
                }
                crate::buffers::put_rgb8(&mut tile.rgb8[3 * j..3 * end], r, g, b);
            }
        }
        Shading::Phong => {
            let nn = vv.map(|q| pool.normal[q]);
            // A back face under two-sided lighting: the vertex normals negated once per run
            // (exact), nothing per pixel.
            let nn = if pr.back_facing { nn.map(|n| -n) } else { nn };
            let mi = f.instances[pr.instance as usize].material;
            if !batch.accepts(mi, &f.materials[mi]) || batch.len + n > PHONG_BATCH {
                batch.flush(f.model, f.cam, f.kernel, f.isa, tile.color, tile.rgb8);
                batch.set_material(mi, &f.materials[mi]);
            }
            let facet = facet_of(pr);
            let [px, py, pz, nx, ny, nz] = batch.extend(j, n, n_fill);
            phong_columns(
                piece.setup.weights_plane_row(x, y),
                (world, nn, facet),
                [px, py, pz, nx, ny, nz],
            );
            if aux {
                let eye = &mut tile.eye_depth[j..end];
                for t in 0..n {
                    eye[t] = (Vec3::new(px[t], py[t], pz[t]) - f.cam.eye).dot(f.forward);
                }
            }
        }
    }
}

/// A Phong run's weights (from the row of weight planes `wr`), interpolated positions and
/// normals into the batch's six columns (p x, y, z, n x, y, z; each the same multiple of
/// [`RUN_PAD`] long), one [`RUN_PAD`]-lane chunk at a time. The weights never go through memory,
/// and each chunk's lanes are computed into local arrays and then stored whole, so the compiler
/// needs no run-time check that the columns do not overlap (a lane loop over six output slices
/// checked that per run, ~150 instructions).
#[inline(always)]
fn phong_columns(
    wr: raster::WeightsRow,
    (world, nn, facet): ([Vec3; 3], [Vec3; 3], Vec3),
    cols: [&mut [f32]; 6],
) {
    let [px, py, pz, nx, ny, nz] = cols.map(|c| c.as_chunks_mut::<RUN_PAD>().0);
    let chunks = px.len();
    let (py, pz) = (&mut py[..chunks], &mut pz[..chunks]);
    let (nx, ny, nz) = (&mut nx[..chunks], &mut ny[..chunks], &mut nz[..chunks]);
    for c in 0..chunks {
        let mut o = [[0.0f32; RUN_PAD]; 6];
        for l in 0..RUN_PAD {
            let wt = wr.at(c * RUN_PAD + l);
            let p = lerp3(wt, world);
            let normal = lerp3(wt, nn);
            // Degenerate interpolated normals fall back to the facet normal here, so the batch
            // holds only normalisable ones.
            let normal = if unit_normal(normal).is_some() {
                normal
            } else {
                facet
            };
            (o[0][l], o[1][l], o[2][l]) = (p.x, p.y, p.z);
            (o[3][l], o[4][l], o[5][l]) = (normal.x, normal.y, normal.z);
        }
        (px[c], py[c], pz[c]) = (o[0], o[1], o[2]);
        (nx[c], ny[c], nz[c]) = (o[3], o[4], o[5]);
    }
}

/// The Gouraud vertex colours primitive `pr` interpolates: the back colours for a back face
/// under two-sided lighting ([`Primitive::back_facing`]), else the front ones.
#[inline(always)]
fn vertex_colors<'p>(pool: &'p Pool, pr: &Primitive) -> &'p [Vec3] {
    if pr.back_facing {
        &pool.back_color
    } else {
        &pool.color
    }
}

/// The normal a Phong pixel of `pr` falls back to: its facet normal, negated for a back face
/// under two-sided lighting.
#[inline(always)]
fn facet_of(pr: &Primitive) -> Vec3 {
    if pr.back_facing {
        -pr.facet_normal
    } else {
        pr.facet_normal
    }
}

#[cfg(test)]
mod tests {
    /// [`super::in_unit`] is `0 <= z <= 1` for every class of f32 around the interval.
    #[test]
    fn in_unit_is_the_float_range_test() {
        let mut zs = vec![
            0.0f32,
            -0.0,
            1.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::from_bits(1),
            f32::from_bits(0x8000_0001),
            1.0 + f32::EPSILON,
            1.0 - f32::EPSILON / 2.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7fc0_0001),
            f32::from_bits(0xffc0_0001),
            f32::MAX,
            f32::MIN,
        ];
        zs.extend((0..=4096).map(|i| i as f32 / 2048.0 - 0.5));
        zs.extend((0u32..=u32::MAX).step_by(65_521).map(f32::from_bits));
        for z in zs {
            assert_eq!(
                super::in_unit(z),
                (0.0..=1.0).contains(&z),
                "{z:e} ({:#x})",
                z.to_bits()
            );
        }
    }
}
