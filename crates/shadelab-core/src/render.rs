//! Rendering a [`Scene`]: transform every instance, build primitives, set every triangle up once
//! per frame (clipping, snapping, the planes of depth and weights: [`raster::TriSetup`]) and bin
//! it to tiles of 16 rows (with several threads, large meshes are split into contiguous ranges for
//! these stages and the parts joined in order); then, tile by tile (threads take the next undrawn tile),
//! depth-test the tile's primitives (less-than) into a visibility buffer that holds one piece
//! index per pixel, and shade each visible pixel once (flat, Gouraud or Phong; docs/model.md §2),
//! recomputing its weights from the piece's planes.
//!
//! Invariant: the output is bit-identical for any thread count and tile size: every pixel sees
//! the primitives in primitive order, a piece's planes do not depend on the tile, and shading is
//! a pure function of the pixel's visibility record.

use crate::buffers::Framebuffer;
use crate::illum::unit_normal;
use crate::raster::{self, Fragment, Rect, Viewport};
use crate::scene::{Instance, Scene, SceneError};
use crate::vertex;
use glam::{Vec3, Vec4};
use thiserror::Error;

pub use crate::raster::Interpolation;

/// What is interpolated across a primitive (the *shading* model; see [`crate::Specular`] for
/// the reflection model).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shading {
    /// One evaluation per primitive at its centroid with its facet normal.
    Flat,
    /// Evaluation per vertex with the vertex normal; colours interpolated.
    #[default]
    Gouraud,
    /// Position and normal interpolated, normal renormalised, evaluation per pixel.
    Phong,
}

/// How faces with more than three vertices are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PolygonMode {
    /// Fan triangulation from the face's first vertex.
    #[default]
    Triangulate,
    /// The textbook scanline walk over the whole polygon (orientation dependent).
    Scanline,
}

/// Whether Gouraud vertex colours are clamped to [0, 1] before interpolation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ClampVertexColors {
    /// Clamp each vertex colour to [0, 1] first (as OpenGL's fixed function does). The default.
    #[default]
    Clamp,
    /// Interpolate HDR vertex colours.
    Unclamped,
}

/// Which evaluation of the model Phong shading uses per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PhongKernel {
    /// The lane kernel ([`crate::kernel`]), within [`crate::kernel::KERNEL_TOLERANCE`] of the
    /// scalar model. The default.
    #[default]
    Lanes,
    /// The scalar model ([`crate::Lighting::shade`]) pixel by pixel: the exact reference.
    Scalar,
}

/// Phong pixels of one material, in structure-of-arrays form, gathered in runs of consecutive
/// pixels and shaded together (lane kernel or scalar model).
struct PhongBatch {
    material: Option<crate::Material>,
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
            len: 0,
            runs: Vec::new(),
            cols: [v(), v(), v(), v(), v(), v()],
            out: [v(), v(), v()],
        }
    }

    fn accepts(&self, m: &crate::Material) -> bool {
        self.material.as_ref() == Some(m)
    }

    /// Append pixels `j..j + n` and return their six columns (p x, y, z, n x, y, z) to fill.
    fn extend(&mut self, j: usize, n: usize) -> [&mut [f32]; 6] {
        let start = self.len;
        self.len += n;
        if self.len > self.cols[0].len() {
            for c in self.cols.iter_mut().chain(&mut self.out) {
                c.resize(self.len, 0.0);
            }
        }
        match self.runs.last_mut() {
            Some((j0, n0)) if *j0 + *n0 == j => *n0 += n,
            _ => self.runs.push((j, n)),
        }
        let end = self.len;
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
        let cols = self.extend(j, 1);
        for k in 0..3 {
            cols[k][0] = p[k];
            cols[k + 3][0] = n[k];
        }
    }

    /// Shade the batch into `col` and empty it.
    fn flush(
        &mut self,
        light: &crate::Lighting,
        cam: &crate::Camera,
        kernel: PhongKernel,
        col: &mut [Vec3],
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
                crate::kernel::shade(
                    light,
                    &m,
                    crate::kernel::Viewer::of(cam),
                    crate::kernel::GBuf {
                        p: [&c[0][..n], &c[1][..n], &c[2][..n]],
                        n: [&c[3][..n], &c[4][..n], &c[5][..n]],
                    },
                    Vec3::Z,
                    crate::kernel::Out {
                        c: [&mut r[..n], &mut g[..n], &mut b[..n]],
                    },
                );
            }
            PhongKernel::Scalar => {
                for k in 0..n {
                    let p = Vec3::new(c[0][k], c[1][k], c[2][k]);
                    let nn = unit_normal(Vec3::new(c[3][k], c[4][k], c[5][k])).unwrap_or(Vec3::Z);
                    let v = light.shade(&m, p, nn, cam.to_viewer(p), cam.eye_depth(p));
                    (self.out[0][k], self.out[1][k], self.out[2][k]) = (v.x, v.y, v.z);
                }
            }
        }
        let mut o = 0;
        let [r, g, b] = &self.out;
        for &(j, len) in &self.runs {
            let (r, g, b) = (&r[o..o + len], &g[o..o + len], &b[o..o + len]);
            for (t, px) in col[j..j + len].iter_mut().enumerate() {
                *px = Vec3::new(r[t], g[t], b[t]);
            }
            o += len;
        }
        self.runs.clear();
        self.len = 0;
    }
}

/// Largest image (in pixels) rendered unless the options raise it: 2^25 pixels (8K UHD fits),
/// about 1 GB of buffers at ~29 bytes per pixel (plus a few tiles of scratch per thread).
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 25;

/// Largest number of mesh instances a scene graph may expand to unless raised.
pub const DEFAULT_MAX_INSTANCES: usize = 1_000_000;

/// Largest number of transformed vertices (all instances together) unless raised.
pub const DEFAULT_MAX_VERTICES: u64 = 50_000_000;

/// Largest number of triangles (fan triangulation, all instances together) unless raised: the
/// primitive table costs about 64 bytes per triangle and the frame's triangle setup about 240
/// more per triangle that reaches the viewport, so 20 M triangles take up to about 6 GB (a
/// laptop's memory, not a workstation's; raise it where there is more). A mesh with few vertices
/// and many faces is not bounded by [`DEFAULT_MAX_VERTICES`].
pub const DEFAULT_MAX_TRIANGLES: u64 = 20_000_000;

/// Render options (named presets instead of rows of bools).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Shading model.
    pub shading: Shading,
    /// Interpolation across the screen.
    pub interpolation: Interpolation,
    /// How polygons are drawn.
    pub polygon_mode: PolygonMode,
    /// Gouraud vertex colour clamping.
    pub clamp_vertex_colors: ClampVertexColors,
    /// Worker threads (1 or more); the output does not depend on it.
    pub threads: usize,
    /// Cap on width × height.
    pub max_pixels: u64,
    /// Cap on instances.
    pub max_instances: usize,
    /// Cap on transformed vertices.
    pub max_vertices: u64,
    /// Cap on triangles after fan triangulation, all instances together.
    pub max_triangles: u64,
    /// Per-pixel evaluation for Phong shading.
    pub kernel: PhongKernel,
}

impl RenderOptions {
    /// Gouraud, perspective-correct, triangulated, clamped vertex colours, one thread.
    pub const DEFAULT: Self = Self {
        shading: Shading::Gouraud,
        interpolation: Interpolation::Perspective,
        polygon_mode: PolygonMode::Triangulate,
        clamp_vertex_colors: ClampVertexColors::Clamp,
        threads: 1,
        max_pixels: DEFAULT_MAX_PIXELS,
        max_instances: DEFAULT_MAX_INSTANCES,
        max_vertices: DEFAULT_MAX_VERTICES,
        max_triangles: DEFAULT_MAX_TRIANGLES,
        kernel: PhongKernel::Lanes,
    };

    /// The same options with another shading model.
    pub fn with_shading(self, shading: Shading) -> Self {
        Self { shading, ..self }
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why a render could not be made.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum RenderError {
    /// The scene graph is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The image is empty.
    #[error("image size {width}×{height} is empty; width and height must be at least 1")]
    EmptyImage {
        /// width
        width: u32,
        /// height
        height: u32,
    },
    /// The image is larger than allowed.
    #[error(
        "image {width}×{height} = {pixels} pixels exceeds the limit of {limit} pixels \
         (and at most {max_dim} per side); lower --width/--height or raise the limit with --max-pixels"
    )]
    TooLarge {
        /// width
        width: u32,
        /// height
        height: u32,
        /// width × height
        pixels: u64,
        /// the cap
        limit: u64,
        /// per-side cap
        max_dim: u32,
    },
    /// Too many vertices after instancing.
    #[error(
        "scene expands to {vertices} transformed vertices, over the limit of {limit}; reduce \
         instancing, or raise the limit (RenderOptions::max_vertices, `shadelab render --max-vertices`)"
    )]
    TooManyVertices {
        /// how many
        vertices: u64,
        /// the cap
        limit: u64,
    },
    /// Too many triangles after instancing.
    #[error(
        "scene expands to {triangles} triangles, over the limit of {limit}; reduce instancing or \
         the meshes, or raise the limit (RenderOptions::max_triangles, `shadelab render --max-triangles`)"
    )]
    TooManyTriangles {
        /// how many (saturating)
        triangles: u64,
        /// the cap
        limit: u64,
    },
}

/// One rasterized primitive: a triangle of a fan, or a whole polygon in scanline mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    /// Index into [`RenderOutput::instances`].
    pub instance: u32,
    /// Face index in the instance's mesh.
    pub face: u32,
    /// Mesh vertex indices of the triangle (for a scanline polygon: its first three vertices).
    pub corners: [u32; 3],
    /// Whether this is a whole polygon drawn in scanline mode.
    pub polygon: bool,
    /// Flat colour (the model at the centroid with the facet normal), computed for every mode.
    pub flat_color: Vec3,
    /// Unit world-space facet normal.
    pub facet_normal: Vec3,
}

/// Counters of a render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct RenderStats {
    /// Triangles submitted (after fan triangulation).
    pub triangles: u64,
    /// Polygons drawn by the scanline walk.
    pub scanline_polygons: u64,
    /// Faces of zero area in object space, skipped.
    pub zero_area_faces: u64,
    /// Primitives culled: zero area on screen after snapping, or wholly clipped.
    pub culled: u64,
    /// Fragments generated before the depth test.
    pub fragments: u64,
}

/// Everything a render produces.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOutput {
    /// The image buffers.
    pub fb: Framebuffer,
    /// The primitive table that [`Framebuffer::prim`] indexes.
    pub primitives: Vec<Primitive>,
    /// The instances drawn.
    pub instances: Vec<Instance>,
    /// Counters.
    pub stats: RenderStats,
    /// The per-frame setup tables, kept (empty, with their capacity) by [`render_into`] for its
    /// next call: a 0.5M-triangle frame's piece table is ~110 MB, and allocating it anew each
    /// frame cost its page faults every frame (~20 % of that frame). [`render`] keeps none.
    scratch: SetupScratch,
}

/// A setup part's tables (empty between frames, keeping their capacity).
#[derive(Clone, Debug, Default)]
struct SetupTables {
    pieces: Vec<Piece>,
    items: Vec<(u32, u32, u32)>,
}

/// [`RenderOutput`]'s reusable setup tables: the last frame's joined tables (room for the whole
/// frame) for its first setup part, the other parts' for the others.
#[derive(Clone, Default)]
struct SetupScratch {
    first: SetupTables,
    rest: Vec<SetupTables>,
}

impl std::fmt::Debug for SetupScratch {
    /// Scratch space: its tables are empty, only their count and capacity vary.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SetupScratch")
    }
}

impl PartialEq for SetupScratch {
    /// Scratch space: never part of what a render produced.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Transformed vertex data of all instances, indexed by pool vertex.
pub(crate) struct Pool {
    world: Vec<Vec3>,
    normal: Vec<Vec3>,
    clip: Vec<Vec4>,
    color: Vec<Vec3>,
    scalar: Vec<f32>,
    has_scalar: Vec<bool>,
}

/// Rows per tile: the unit of binning, of work handed to a thread, and of the visibility and
/// shading passes, which run back to back on a tile while its buffers are in cache (a 1920-wide
/// tile of 16 rows is ~0.9 MB of output). Any value gives the same image; 8, 16 and 32 rows
/// measured alike within noise (Phong m = 1 at 1080p, 1 and 2 threads, `benches/frame.rs`).
const TILE_ROWS: u32 = 16;

/// Largest Phong batch shaded at once (pixels): keeps the batch's columns in L1/L2.
const PHONG_BATCH: usize = 1024;

/// A bin entry naming a scanline polygon (index into [`Frame::polys`]) rather than a triangle
/// piece (index into [`Frame::pieces`]).
const POLY_BIT: u32 = 1 << 31;

/// Visibility-buffer value of a pixel whose visible fragment comes from a scanline polygon; its
/// record is in the tile's [`Scratch::poly_vis`]. Triangle pieces store their index (< [`POLY_BIT`]).
const POLY_MARK: u32 = u32::MAX - 1;

/// One set-up piece of a triangle (the whole triangle, or one of its clipped fan pieces).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Piece {
    setup: raster::TriSetup,
    /// Primitive index.
    prim: u32,
    /// Pool vertices whose weights the setup interpolates.
    verts: [u32; 3],
}

/// A polygon drawn by the scanline walk.
#[derive(Clone, Debug)]
pub(crate) struct Poly {
    prim: u32,
    rows: std::ops::Range<u32>,
    /// Pool vertices and clip positions of its corners.
    verts: Vec<u32>,
    clip: Vec<Vec4>,
}

/// The primitives of a range of faces, with the end of each one's vertex list in `verts`.
struct Assembled {
    prims: Vec<Primitive>,
    verts: Vec<u32>,
    ends: Vec<usize>,
    stats: RenderStats,
}

/// `f` over `0..n` as contiguous ranges in parallel (one per thread) when `threads > 1` and `n` is
/// at least [`SPLIT`], else as one range; the results in range order.
fn in_parts<T: Send>(
    threads: usize,
    n: usize,
    f: impl Fn(std::ops::Range<usize>) -> T + Sync,
) -> Vec<T> {
    if threads <= 1 || n < SPLIT {
        return vec![f(0..n)];
    }
    let per = n.div_ceil(threads);
    let f = &f;
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| s.spawn(move || f((t * per).min(n)..((t + 1) * per).min(n))))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("render worker panicked"))
            .collect()
    })
}

/// Appends a stage's `part` to `dst`, moving it when `dst` is empty (one thread, or the first
/// part): copying the one part of a large mesh into a new table cost a copy and the new table's
/// page faults each frame (~15 % of a 0.5M-triangle frame).
fn join<T>(dst: &mut Vec<T>, part: Vec<T>) {
    if dst.is_empty() {
        *dst = part;
    } else {
        dst.extend(part);
    }
}

/// Fewest vertices, faces or primitives for which a per-frame stage is split across threads
/// (below, a thread costs more than it saves).
const SPLIT: usize = 8192;

/// What the setup reads: the primitive table, their vertex lists and the vertex pool.
struct Geometry<'a> {
    prims: &'a [Primitive],
    prim_verts: &'a [u32],
    prim_off: &'a [u32],
    pool: &'a Pool,
    vp: Viewport,
    interp: Interpolation,
}

/// The set-up pieces and polygons of a range of primitives, with bin entries whose indices are
/// local to this part (joined in order by the caller).
struct SetupPart {
    pieces: Vec<Piece>,
    polys: Vec<Poly>,
    items: Vec<(u32, u32, u32)>,
    culled: u64,
}

impl Geometry<'_> {
    /// Set up the primitives of `range`, in order, into new tables.
    fn setup(&self, range: std::ops::Range<usize>) -> SetupPart {
        let tables = SetupTables {
            pieces: Vec::with_capacity(range.len()),
            items: Vec::with_capacity(range.len()),
        };
        self.setup_into(range, tables)
    }

    /// [`Geometry::setup`] into `tables` (emptied first; their memory is reused).
    fn setup_into(&self, range: std::ops::Range<usize>, tables: SetupTables) -> SetupPart {
        let (pool, vp, interp) = (self.pool, self.vp, self.interp);
        let SetupTables {
            mut pieces,
            mut items,
        } = tables;
        pieces.clear();
        items.clear();
        let mut part = SetupPart {
            pieces,
            polys: Vec::new(),
            items,
            culled: 0,
        };
        for pi in range {
            let pr = &self.prims[pi];
            let vl = &self.prim_verts[self.prim_off[pi] as usize..self.prim_off[pi + 1] as usize];
            let (pieces, items) = (&mut part.pieces, &mut part.items);
            // Local indices saturate below POLY_BIT; the caller rejects such totals anyway.
            let mut add = |tri: [u32; 3], s: raster::TriSetup| {
                items.push(((pieces.len() as u32).min(POLY_BIT - 1), s.y0, s.y1));
                pieces.push(Piece {
                    setup: s,
                    prim: pi as u32,
                    verts: tri,
                });
            };
            if pr.polygon {
                let clip: Vec<Vec4> = vl.iter().map(|&k| pool.clip[k as usize]).collect();
                if let Some(rows) = raster::scanline_rows(&clip, vp) {
                    if !rows.is_empty() {
                        let local = (part.polys.len() as u32).min(POLY_BIT - 1);
                        items.push((POLY_BIT | local, rows.start, rows.end - 1));
                        part.polys.push(Poly {
                            prim: pi as u32,
                            rows,
                            verts: vl.to_vec(),
                            clip,
                        });
                    }
                } else {
                    // Not drawable by the scanline walk (crosses a clip plane): its fan. Culled
                    // pieces of this fallback are not counted (the polygon as a whole is drawn).
                    for k in 1..vl.len() - 1 {
                        let tri = [vl[0], vl[k], vl[k + 1]];
                        let clip = tri.map(|q| pool.clip[q as usize]);
                        raster::setup_triangle(clip, vp, interp, |s| add(tri, s));
                    }
                }
            } else {
                let tri = [vl[0], vl[1], vl[2]];
                let clip = tri.map(|q| pool.clip[q as usize]);
                part.culled += raster::setup_triangle(clip, vp, interp, |s| add(tri, s)) as u64;
            }
        }
        part
    }
}

/// Visibility record of a scanline-polygon pixel: up to four pool vertices and their weights.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PolyVis {
    prim: u32,
    verts: [u32; 4],
    weights: [f32; 4],
}

/// Everything shared, read-only, by the tiles of one frame.
pub(crate) struct Frame<'a> {
    pool: &'a Pool,
    prims: &'a [Primitive],
    instances: &'a [Instance],
    materials: &'a [crate::Material],
    pieces: &'a [Piece],
    polys: &'a [Poly],
    /// Bin of tile t: `bin_items[bin_start[t]..bin_start[t + 1]]`, in primitive order.
    bin_start: &'a [u32],
    bin_items: &'a [u32],
    light: &'a crate::Lighting,
    cam: &'a crate::Camera,
    forward: Vec3,
    vp: Viewport,
    interp: Interpolation,
    shading: Shading,
    kernel: PhongKernel,
}

/// The framebuffer rows of one tile, and its fragment count once drawn.
pub(crate) struct Tile<'a> {
    index: usize,
    y0: u32,
    color: &'a mut [Vec3],
    depth: &'a mut [f32],
    prim: &'a mut [u32],
    coverage: &'a mut [u8],
    scalar: &'a mut [f32],
    eye_depth: &'a mut [f32],
    fragments: u64,
}

/// Per-thread working memory, reused from tile to tile.
pub(crate) struct Scratch {
    /// One row of the background colour.
    background: Vec<Vec3>,
    z: Vec<f32>,
    w: [Vec<f32>; 3],
    poly_vis: Vec<PolyVis>,
    batch: PhongBatch,
}

impl Scratch {
    fn new(width: usize, tile_pixels: usize, polys: bool, background: Vec3) -> Self {
        Self {
            background: vec![background; width],
            z: vec![0.0; width],
            w: [vec![0.0; width], vec![0.0; width], vec![0.0; width]],
            poly_vis: if polys {
                vec![PolyVis::default(); tile_pixels]
            } else {
                Vec::new()
            },
            batch: PhongBatch::with_capacity(PHONG_BATCH.max(width)),
        }
    }
}

/// Area-weighted vertex normals (sum of Newell face normals), the fallback when a mesh has none.
pub fn fallback_normals(mesh: &crate::Mesh) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; mesh.positions.len()];
    for f in 0..mesh.face_count() {
        let n = mesh.face_normal_unnormalized(f);
        for &v in mesh.face(f) {
            acc[v as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| unit_normal(n).unwrap_or(Vec3::Z))
        .collect()
}

/// Render `scene` with `opts` into freshly allocated buffers.
pub fn render(scene: &Scene, opts: &RenderOptions) -> Result<RenderOutput, RenderError> {
    let (width, height) = check_size(scene, opts)?;
    let mut out = RenderOutput {
        fb: Framebuffer::zeroed(width, height).ok_or(RenderError::EmptyImage { width, height })?,
        primitives: Vec::new(),
        instances: Vec::new(),
        stats: RenderStats::default(),
        scratch: SetupScratch::default(),
    };
    render_into(scene, opts, &mut out)?;
    // A one-off render keeps no setup tables (they help only the next `render_into`).
    out.scratch = SetupScratch::default();
    Ok(out)
}

/// Render `scene` into `out`, reusing its buffers (resized if the image size changed): the result
/// equals [`render`]'s, without allocating and first touching ~30 bytes a pixel each frame (a
/// fresh 1080p framebuffer is ~60 MB). Repeated frames (`shadelab render --repeat`, benchmarks,
/// sweeps) should use this. On error `out` is left unchanged.
pub fn render_into(
    scene: &Scene,
    opts: &RenderOptions,
    out: &mut RenderOutput,
) -> Result<(), RenderError> {
    let (width, height) = check_size(scene, opts)?;
    scene
        .graph
        .validate(scene.meshes.len(), scene.materials.len())?;
    let instances = scene.graph.instances(opts.max_instances)?;
    let vertices: u64 = instances
        .iter()
        .map(|i| scene.meshes[i.mesh].positions.len() as u64)
        .sum();
    if vertices > opts.max_vertices {
        return Err(RenderError::TooManyVertices {
            vertices,
            limit: opts.max_vertices,
        });
    }
    // Checked before the primitive table is built: its size follows the faces, not the vertices.
    let mesh_triangles: Vec<u64> = scene
        .meshes
        .iter()
        .map(|m| m.triangle_count() as u64)
        .collect();
    let triangles = instances
        .iter()
        .fold(0u64, |acc, i| acc.saturating_add(mesh_triangles[i.mesh]));
    if triangles > opts.max_triangles {
        return Err(RenderError::TooManyTriangles {
            triangles,
            limit: opts.max_triangles,
        });
    }

    let cam = &scene.camera;
    let light = &scene.lighting;
    let clip_from_world = cam.clip_from_view(width as f32 / height as f32) * cam.view_from_world();

    // 1. Vertex stage (a large mesh's vertices in parallel ranges, joined in order).
    let threads = opts.threads.clamp(1, 64);
    let mut pool = Pool {
        world: Vec::new(),
        normal: Vec::new(),
        clip: Vec::new(),
        color: Vec::new(),
        scalar: Vec::new(),
        has_scalar: Vec::with_capacity(instances.len()),
    };
    let mut base = Vec::with_capacity(instances.len());
    let mut fallback_cache: Vec<Option<Vec<Vec3>>> = vec![None; scene.meshes.len()];
    for inst in &instances {
        base.push(pool.world.len() as u32);
        let mesh = &scene.meshes[inst.mesh];
        let mat = &scene.materials[inst.material];
        let normals: &[Vec3] = if mesh.normals.is_empty() {
            fallback_cache[inst.mesh].get_or_insert_with(|| fallback_normals(mesh))
        } else {
            &mesh.normals
        };
        pool.has_scalar.push(!mesh.scalars.is_empty());
        let gouraud = opts.shading == Shading::Gouraud;
        let vertex_range = |range: std::ops::Range<usize>| {
            let mut part = Pool {
                world: Vec::with_capacity(range.len()),
                normal: Vec::with_capacity(range.len()),
                clip: Vec::with_capacity(range.len()),
                color: Vec::with_capacity(if gouraud { range.len() } else { 0 }),
                scalar: Vec::with_capacity(range.len()),
                has_scalar: Vec::new(),
            };
            for v in range {
                let pw = vertex::world_position(inst, mesh.positions[v]);
                let nw = vertex::world_normal(inst, normals[v]);
                part.world.push(pw);
                part.normal.push(nw);
                part.clip.push(clip_from_world * pw.extend(1.0));
                part.scalar
                    .push(mesh.scalars.get(v).copied().unwrap_or(f32::NAN));
                if gouraud {
                    let clamp = opts.clamp_vertex_colors;
                    part.color
                        .push(vertex::gouraud_color(light, cam, mat, clamp, pw, nw));
                }
            }
            part
        };
        for part in in_parts(threads, mesh.positions.len(), vertex_range) {
            join(&mut pool.world, part.world);
            join(&mut pool.normal, part.normal);
            join(&mut pool.clip, part.clip);
            join(&mut pool.color, part.color);
            join(&mut pool.scalar, part.scalar);
        }
    }

    // 2. Primitive assembly (a large mesh's faces in parallel ranges, joined in order). Vertex
    // lists are pool indices, stored flat.
    let mut stats = RenderStats::default();
    // A new table (not `out`'s): on error `out` must stay as it was.
    let mut prims: Vec<Primitive> = Vec::new();
    let mut prim_verts: Vec<u32> = Vec::new();
    let mut prim_off: Vec<u32> = vec![0];
    for (ii, inst) in instances.iter().enumerate() {
        let mesh = &scene.meshes[inst.mesh];
        let mat = &scene.materials[inst.material];
        let b = base[ii];
        let pool = &pool;
        let face_range = |range: std::ops::Range<usize>| {
            let mut part = Assembled {
                prims: Vec::with_capacity(range.len()),
                verts: Vec::with_capacity(3 * range.len()),
                ends: Vec::with_capacity(range.len()),
                stats: RenderStats::default(),
            };
            for f in range {
                let face = mesh.face(f);
                let obj_n = mesh.face_normal_unnormalized(f);
                if unit_normal(obj_n).is_none() {
                    part.stats.zero_area_faces += 1;
                    continue;
                }
                let mut push = |corners: &[u32], polygon: bool| -> bool {
                    let n_obj = if polygon {
                        obj_n
                    } else {
                        let p = [0, 1, 2].map(|k| mesh.positions[corners[k] as usize]);
                        (p[1] - p[0]).cross(p[2] - p[0])
                    };
                    let Some(facet) = unit_normal(inst.normal_matrix * n_obj) else {
                        return false;
                    };
                    let centroid = corners
                        .iter()
                        .map(|&c| pool.world[(b + c) as usize])
                        .sum::<Vec3>()
                        / corners.len() as f32;
                    let flat = light.shade(
                        mat,
                        centroid,
                        facet,
                        cam.to_viewer(centroid),
                        cam.eye_depth(centroid),
                    );
                    part.prims.push(Primitive {
                        instance: ii as u32,
                        face: f as u32,
                        corners: [corners[0], corners[1], corners[2]],
                        polygon,
                        flat_color: flat,
                        facet_normal: facet,
                    });
                    part.verts.extend(corners.iter().map(|&c| b + c));
                    part.ends.push(part.verts.len());
                    true
                };
                if face.len() > 3 && opts.polygon_mode == PolygonMode::Scanline {
                    push(face, true);
                    part.stats.scanline_polygons += 1;
                } else {
                    for k in 1..face.len() - 1 {
                        let tri = [face[0], face[k], face[k + 1]];
                        let p = tri.map(|c| mesh.positions[c as usize]);
                        if unit_normal((p[1] - p[0]).cross(p[2] - p[0])).is_none() {
                            part.stats.zero_area_faces += 1;
                            continue;
                        }
                        if push(&tri, false) {
                            part.stats.triangles += 1;
                        }
                    }
                }
            }
            part
        };
        for part in in_parts(threads, mesh.face_count(), face_range) {
            let at = prim_verts.len();
            prim_off.extend(part.ends.iter().map(|&e| (at + e) as u32));
            join(&mut prim_verts, part.verts);
            join(&mut prims, part.prims);
            stats.zero_area_faces += part.stats.zero_area_faces;
            stats.scanline_polygons += part.stats.scanline_polygons;
            stats.triangles += part.stats.triangles;
        }
    }

    // 3. Setup, once per frame: clip and set up every triangle (a polygon the scanline walk
    // cannot draw becomes its fan), in primitive order; with several threads, contiguous ranges
    // of primitives in parallel, joined in order.
    let vp = Viewport { width, height };
    let interp = opts.interpolation;
    let geometry = Geometry {
        prims: &prims,
        prim_verts: &prim_verts,
        prim_off: &prim_off,
        pool: &pool,
        vp,
        interp,
    };
    // The parts fill tables the last frame left (emptied first: only their capacity matters):
    // the first part the joined ones, which the others then join within their capacity.
    let SetupScratch { first, rest } = std::mem::take(&mut out.scratch);
    let spare = std::sync::Mutex::new((Some(first), rest));
    let parts = in_parts(threads, prims.len(), |r| {
        let tables = {
            let mut spare = spare.lock().unwrap_or_else(|e| e.into_inner());
            if r.start == 0 {
                spare.0.take()
            } else {
                spare.1.pop()
            }
        };
        match tables {
            Some(t) => geometry.setup_into(r, t),
            None => geometry.setup(r),
        }
    });
    let n_pieces: usize = parts.iter().map(|p| p.pieces.len()).sum();
    let n_polys: usize = parts.iter().map(|p| p.polys.len()).sum();
    if n_pieces >= POLY_BIT as usize || n_polys >= POLY_BIT as usize {
        return Err(RenderError::TooManyTriangles {
            triangles,
            limit: opts.max_triangles,
        });
    }
    let mut pieces: Vec<Piece> = Vec::new();
    let mut polys: Vec<Poly> = Vec::new();
    // Bin entries in primitive order, with their rows; binned to tiles below.
    let mut items: Vec<(u32, u32, u32)> = Vec::new();
    // The later parts' tables, emptied into the first part's and kept for the next frame.
    let mut spent: Vec<SetupTables> = Vec::with_capacity(parts.len());
    for mut part in parts {
        let (piece_base, poly_base) = (pieces.len() as u32, polys.len() as u32);
        if items.is_empty() {
            // No earlier part set anything up (every piece and polygon has one entry): this
            // part's local indices are already global.
            items = part.items;
            pieces = part.pieces;
        } else {
            items.extend(part.items.drain(..).map(|(item, y0, y1)| {
                let item = if item & POLY_BIT != 0 {
                    POLY_BIT | ((item & !POLY_BIT) + poly_base)
                } else {
                    item + piece_base
                };
                (item, y0, y1)
            }));
            pieces.append(&mut part.pieces);
            spent.push(SetupTables {
                pieces: part.pieces,
                items: part.items,
            });
        }
        join(&mut polys, part.polys);
        stats.culled += part.culled;
    }
    // Bin to tiles (counting pass, then fill), keeping primitive order within each bin.
    let tiles = height.div_ceil(TILE_ROWS) as usize;
    let mut bin_start = vec![0u32; tiles + 1];
    for &(_, y0, y1) in &items {
        for t in (y0 / TILE_ROWS)..=(y1 / TILE_ROWS) {
            bin_start[t as usize + 1] += 1;
        }
    }
    for t in 0..tiles {
        bin_start[t + 1] += bin_start[t];
    }
    let mut fill = bin_start.clone();
    let mut bin_items = vec![0u32; bin_start[tiles] as usize];
    for &(item, y0, y1) in &items {
        for t in (y0 / TILE_ROWS)..=(y1 / TILE_ROWS) {
            bin_items[fill[t as usize] as usize] = item;
            fill[t as usize] += 1;
        }
    }

    // 4. Tiles: visibility (depth test into a visibility buffer), then shading of each visible
    // pixel once, tile by tile; threads take the next undrawn tile.
    let fb = &mut out.fb;
    fb.resize_for_render(width, height);
    let w = width as usize;
    let frame = Frame {
        pool: &pool,
        prims: &prims,
        instances: &instances,
        materials: &scene.materials,
        pieces: &pieces,
        polys: &polys,
        bin_start: &bin_start,
        bin_items: &bin_items,
        light,
        cam,
        forward: cam.forward(),
        vp,
        interp,
        shading: opts.shading,
        kernel: opts.kernel,
    };
    let tile_px = TILE_ROWS as usize * w;
    let mut queue: Vec<Tile<'_>> = Vec::with_capacity(tiles);
    {
        let mut color = fb.color.chunks_mut(tile_px);
        let mut depth = fb.depth.chunks_mut(tile_px);
        let mut prim = fb.prim.chunks_mut(tile_px);
        let mut coverage = fb.coverage.chunks_mut(tile_px);
        let mut scalar = fb.scalar.chunks_mut(tile_px);
        let mut eye_depth = fb.eye_depth.chunks_mut(tile_px);
        for index in 0..tiles {
            let (Some(c), Some(d), Some(p), Some(v), Some(s), Some(e)) = (
                color.next(),
                depth.next(),
                prim.next(),
                coverage.next(),
                scalar.next(),
                eye_depth.next(),
            ) else {
                break;
            };
            queue.push(Tile {
                index,
                y0: index as u32 * TILE_ROWS,
                color: c,
                depth: d,
                prim: p,
                coverage: v,
                scalar: s,
                eye_depth: e,
                fragments: 0,
            });
        }
    }
    let threads = threads.min(tiles);
    let has_polys = !polys.is_empty();
    let work = |queue: &std::sync::Mutex<std::vec::IntoIter<Tile<'_>>>| -> u64 {
        let mut scratch = Scratch::new(w, tile_px, has_polys, scene.background);
        let mut fragments = 0;
        loop {
            let next = queue.lock().unwrap_or_else(|e| e.into_inner()).next();
            let Some(mut tile) = next else { break };
            crate::simd::draw_tile(&frame, &mut tile, &mut scratch);
            fragments += tile.fragments;
        }
        fragments
    };
    let queue = std::sync::Mutex::new(queue.into_iter());
    stats.fragments = if threads == 1 {
        work(&queue)
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads).map(|_| s.spawn(|| work(&queue))).collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("render tile panicked"))
                .sum()
        })
    };

    out.primitives = prims;
    out.instances = instances;
    out.stats = stats;
    pieces.clear();
    items.clear();
    out.scratch = SetupScratch {
        first: SetupTables { pieces, items },
        rest: spent,
    };
    Ok(())
}

/// The image size, checked against the options' caps before anything is allocated.
fn check_size(scene: &Scene, opts: &RenderOptions) -> Result<(u32, u32), RenderError> {
    let (width, height) = (scene.width, scene.height);
    if width == 0 || height == 0 {
        return Err(RenderError::EmptyImage { width, height });
    }
    let pixels = width as u64 * height as u64;
    if pixels > opts.max_pixels || width > raster::MAX_DIMENSION || height > raster::MAX_DIMENSION {
        return Err(RenderError::TooLarge {
            width,
            height,
            pixels,
            limit: opts.max_pixels,
            max_dim: raster::MAX_DIMENSION,
        });
    }
    Ok((width, height))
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
/// per pixel), then shade its visible pixels. Called through [`crate::simd::draw_tile`] so the
/// loops are compiled for the CPU's vector unit.
#[inline(always)]
pub(crate) fn draw_tile_generic(f: &Frame<'_>, tile: &mut Tile<'_>, scratch: &mut Scratch) {
    let w = f.vp.width as usize;
    let rows = (tile.prim.len() / w) as u32;
    let (ty0, ty1) = (tile.y0, tile.y0 + rows);
    tile.depth.fill(1.0);
    tile.prim.fill(crate::NO_PRIM);
    tile.coverage.fill(0);
    let bin = &f.bin_items[f.bin_start[tile.index] as usize..f.bin_start[tile.index + 1] as usize];
    let mut fragments = 0u64;
    for &item in bin {
        if item & POLY_BIT != 0 {
            fragments += poly_visibility(f, &f.polys[(item & !POLY_BIT) as usize], tile, scratch);
            continue;
        }
        let s = &f.pieces[item as usize].setup;
        for y in s.y0.max(ty0)..=s.y1.min(ty1 - 1) {
            let Some((a, b)) = s.span(y) else { continue };
            let n = (b - a + 1) as usize;
            let z = &mut scratch.z[..n];
            s.depth_row(a, y, z);
            let i0 = (y - ty0) as usize * w + a as usize;
            let d = &mut tile.depth[i0..i0 + n];
            let p = &mut tile.prim[i0..i0 + n];
            let c = &mut tile.coverage[i0..i0 + n];
            for t in 0..n {
                c[t] = c[t].saturating_add(1);
                // Less-than depth test on window depth; GL clips outside [0, 1].
                let pass = z[t] < d[t] && (0.0..=1.0).contains(&z[t]);
                d[t] = if pass { z[t] } else { d[t] };
                p[t] = if pass { item } else { p[t] };
            }
            fragments += n as u64;
        }
    }
    tile.fragments = fragments;
    shade_tile(f, tile, scratch);
}

/// Depth-test a scanline polygon's fragments on the tile's rows; returns the fragment count.
fn poly_visibility(f: &Frame<'_>, poly: &Poly, tile: &mut Tile<'_>, scratch: &mut Scratch) -> u64 {
    let w = f.vp.width as usize;
    let rows = (tile.prim.len() / w) as u32;
    let rect = Rect {
        x0: 0,
        y0: tile.y0.max(poly.rows.start),
        x1: f.vp.width,
        y1: (tile.y0 + rows).min(poly.rows.end),
    };
    let ty0 = tile.y0 as usize;
    let (d, p, c, pv) = (
        &mut *tile.depth,
        &mut *tile.prim,
        &mut *tile.coverage,
        &mut scratch.poly_vis,
    );
    let r = raster::scanline_polygon(&poly.clip, f.vp, rect, f.interp, |fr: Fragment| {
        let i = (fr.y as usize - ty0) * w + fr.x as usize;
        c[i] = c[i].saturating_add(1);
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
/// pixel the rasterizer evaluates), so only the piece index was stored per pixel.
#[inline(always)]
fn shade_tile(f: &Frame<'_>, tile: &mut Tile<'_>, scratch: &mut Scratch) {
    let w = f.vp.width as usize;
    let pool = f.pool;
    let n_pix = tile.prim.len();
    // Uncovered values everywhere first (long vector stores and copies); covered runs then
    // overwrite them in the cache.
    for row in tile.color.chunks_mut(w) {
        row.copy_from_slice(&scratch.background[..row.len()]);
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
                tile.eye_depth[k] = (pw - f.cam.eye).dot(f.forward);
                if pool.has_scalar[pr.instance as usize] {
                    tile.scalar[k] =
                        scalar_of(&v.weights, &v.verts.map(|q| pool.scalar[q as usize]));
                }
                match f.shading {
                    Shading::Flat => tile.color[k] = pr.flat_color,
                    Shading::Gouraud => {
                        tile.color[k] = lerp4(v.weights, v.verts.map(|q| pool.color[q as usize]))
                    }
                    Shading::Phong => {
                        let n = lerp4(v.weights, v.verts.map(|q| pool.normal[q as usize]));
                        phong_push(f, &mut scratch.batch, tile.color, pr, k, pw, n);
                    }
                }
            }
        } else if id != crate::NO_PRIM {
            shade_run(f, tile, scratch, id, j, end);
        }
        j = end;
    }
    scratch
        .batch
        .flush(f.light, f.cam, f.kernel, &mut *tile.color);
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
    color: &mut [Vec3],
    pr: &Primitive,
    k: usize,
    pw: Vec3,
    mut n: Vec3,
) {
    if unit_normal(n).is_none() {
        n = pr.facet_normal;
    }
    let material = &f.materials[f.instances[pr.instance as usize].material];
    if !batch.accepts(material) || batch.len >= PHONG_BATCH {
        batch.flush(f.light, f.cam, f.kernel, color);
        batch.material = Some(*material);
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
    let piece = &f.pieces[id as usize];
    let pr = &f.prims[piece.prim as usize];
    let n = end - j;
    let x = (j % w) as u32;
    let y = tile.y0 + (j / w) as u32;
    tile.prim[j..end].fill(piece.prim);
    let Scratch {
        w: [w0, w1, w2],
        batch,
        ..
    } = scratch;
    let (w0, w1, w2) = (&mut w0[..n], &mut w1[..n], &mut w2[..n]);
    piece
        .setup
        .weights_row(x, y, [&mut *w0, &mut *w1, &mut *w2]);
    let vv = piece.verts.map(|q| q as usize);
    let world = vv.map(|q| pool.world[q]);
    let eye = &mut tile.eye_depth[j..end];
    if f.shading != Shading::Phong {
        for t in 0..n {
            let pw = lerp3([w0[t], w1[t], w2[t]], world);
            eye[t] = (pw - f.cam.eye).dot(f.forward);
        }
    }
    if pool.has_scalar[pr.instance as usize] {
        let sca = &mut tile.scalar[j..end];
        let s = vv.map(|q| pool.scalar[q]);
        for t in 0..n {
            sca[t] = scalar_of(&[w0[t], w1[t], w2[t], 0.0], &[s[0], s[1], s[2], s[0]]);
        }
    }
    match f.shading {
        Shading::Flat => tile.color[j..end].fill(pr.flat_color),
        Shading::Gouraud => {
            let c = vv.map(|q| pool.color[q]);
            for (t, col) in tile.color[j..end].iter_mut().enumerate() {
                *col = lerp3([w0[t], w1[t], w2[t]], c);
            }
        }
        Shading::Phong => {
            let nn = vv.map(|q| pool.normal[q]);
            let material = &f.materials[f.instances[pr.instance as usize].material];
            if !batch.accepts(material) || batch.len + n > PHONG_BATCH {
                batch.flush(f.light, f.cam, f.kernel, tile.color);
                batch.material = Some(*material);
            }
            let facet = pr.facet_normal;
            let [px, py, pz, nx, ny, nz] = batch.extend(j, n);
            for t in 0..n {
                let wt = [w0[t], w1[t], w2[t]];
                let p = lerp3(wt, world);
                eye[t] = (p - f.cam.eye).dot(f.forward);
                let normal = lerp3(wt, nn);
                // Degenerate interpolated normals fall back to the facet normal here, so the
                // batch holds only normalisable ones.
                let normal = if unit_normal(normal).is_some() {
                    normal
                } else {
                    facet
                };
                (px[t], py[t], pz[t]) = (p.x, p.y, p.z);
                (nx[t], ny[t], nz[t]) = (normal.x, normal.y, normal.z);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Light, Lighting, Material, Mesh, Projection};

    /// A pyramid on a square base (a quad: drawn whole in scanline mode), seen from above.
    fn scene(
        width: u32,
        height: u32,
        shading: Shading,
        mode: PolygonMode,
        threads: usize,
    ) -> (Scene, RenderOptions) {
        let positions = vec![
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(-1.0, 0.0, 1.0),
            Vec3::new(0.0, 1.2, 0.0),
        ];
        let faces = vec![
            vec![3, 2, 1, 0],
            vec![0, 1, 4],
            vec![1, 2, 4],
            vec![2, 3, 4],
            vec![3, 0, 4],
        ];
        let mesh = Mesh::new(positions, &faces).expect("valid mesh");
        let cam = Camera::new(
            Vec3::new(1.5, 2.5, 3.0),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Perspective { fovy: 0.9 },
            0.1,
            20.0,
        )
        .expect("valid camera");
        let lighting = Lighting {
            ambient: Vec3::splat(0.1),
            lights: vec![Light::point(Vec3::new(2.0, 3.0, 2.0), Vec3::ONE)],
            ..Default::default()
        };
        let mut s = Scene::single(mesh, Material::PLASTIC, cam, lighting, width, height);
        s.background = Vec3::new(0.2, 0.3, 0.4);
        let opts = RenderOptions {
            shading,
            polygon_mode: mode,
            threads,
            ..RenderOptions::DEFAULT
        };
        (s, opts)
    }

    /// Every buffer and counter, NaN-safe (Debug prints NaN as NaN).
    fn fingerprint(o: &RenderOutput) -> String {
        format!("{o:?}")
    }

    /// `render_into` over the buffers of earlier frames of other sizes and modes gives exactly
    /// what a fresh `render` gives.
    #[test]
    fn render_into_reused_buffers_equal_fresh_render() {
        let a = scene(41, 29, Shading::Phong, PolygonMode::Triangulate, 2);
        let b = scene(17, 53, Shading::Gouraud, PolygonMode::Scanline, 1);
        let c = scene(41, 29, Shading::Flat, PolygonMode::Scanline, 3);
        let mut out = render(&b.0, &b.1).expect("renders");
        for (s, o) in [&a, &b, &c, &a] {
            render_into(s, o, &mut out).expect("renders");
            assert_eq!(
                fingerprint(&out),
                fingerprint(&render(s, o).expect("renders"))
            );
        }
        assert!(out.fb.covered_pixels() > 100);
        // Meshes large enough for the per-frame stages to split across threads, with the
        // thread count changing between frames (the kept setup tables are per part).
        let grids = [2, 1, 3, 2].map(|t| grid_scene(80, t));
        for (s, o) in &grids {
            render_into(s, o, &mut out).expect("renders");
            assert_eq!(
                fingerprint(&out),
                fingerprint(&render(s, o).expect("renders"))
            );
        }
    }

    /// A wavy grid of `n × n` quads (2 n² triangles) filling the view.
    fn grid_scene(n: u32, threads: usize) -> (Scene, RenderOptions) {
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (u, v) = (
                    i as f32 / n as f32 * 2.0 - 1.0,
                    j as f32 / n as f32 * 2.0 - 1.0,
                );
                positions.push(Vec3::new(u, 0.1 * (7.0 * u).sin() * (5.0 * v).cos(), v));
            }
        }
        let faces: Vec<Vec<u32>> = (0..n * n)
            .map(|q| {
                let a = q / n * (n + 1) + q % n;
                vec![a, a + n + 1, a + n + 2, a + 1]
            })
            .collect();
        let mut s = scene(48, 32, Shading::Phong, PolygonMode::Triangulate, threads);
        s.0.meshes[0] = Mesh::new(positions, &faces).expect("valid mesh");
        s
    }

    /// The thread count does not change a bit of the output, also where the vertex stage, the
    /// assembly and the setup are split across threads (more than `SPLIT` vertices and faces).
    #[test]
    fn render_is_the_same_for_any_thread_count() {
        let (s, o) = grid_scene(100, 1);
        let one = render(&s, &o).expect("renders");
        assert!(
            one.primitives.len() > SPLIT,
            "{} primitives",
            one.primitives.len()
        );
        assert!(
            one.fb.covered_pixels() > 100,
            "{} covered",
            one.fb.covered_pixels()
        );
        for threads in [2, 3] {
            let (s, o) = grid_scene(100, threads);
            let many = render(&s, &o).expect("renders");
            assert_eq!(fingerprint(&one), fingerprint(&many));
        }
        for mode in [PolygonMode::Triangulate, PolygonMode::Scanline] {
            let (s, o) = scene(64, 40, Shading::Phong, mode, 1);
            let one = render(&s, &o).expect("renders");
            for threads in [2, 3, 5] {
                let (s, o) = scene(64, 40, Shading::Phong, mode, threads);
                let many = render(&s, &o).expect("renders");
                assert_eq!(fingerprint(&one), fingerprint(&many));
            }
        }
    }
}
