//! Rendering a [`Scene`] in stages, each a module that depends only on the ones before it:
//! [`options`] → [`vertex`] → `assemble` → `setup` → `tile`, driven by [`Renderer`].
//!
//! Transform every instance, build primitives, set every triangle up once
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

mod assemble;
pub mod options;
mod setup;
mod tile;
pub mod vertex;

pub use crate::vertex::fallback_normals;
pub use options::*;

use crate::arch::{Isa, SimdPath};
use crate::buffers::{Framebuffer, Outputs};
use crate::raster::{self, Viewport};
use crate::scene::{Instance, Scene};
use glam::Vec3;
use setup::{Geometry, KeptTables, SetUp, SetupTables};
use std::sync::atomic::{AtomicBool, Ordering};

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
    /// Flat colour (the model at the polygon's area centroid with its facet normal, or the
    /// triangle's under [`FlatMode::Triangle`]) under flat shading; zero under the other models,
    /// which do not read it.
    pub flat_color: Vec3,
    /// Unit world-space facet normal.
    pub facet_normal: Vec3,
    /// Whether it is lit as a back face: under [`TwoSided::On`], its winding normal points
    /// away from the eye (clockwise on screen); always `false` under [`TwoSided::Off`].
    pub back_facing: bool,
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
    /// Primitives not drawn because of the side they show the eye ([`Cull`]); counted in
    /// `triangles` or `scanline_polygons` too, as submitted.
    pub facing_culled: u64,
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
}

/// Renders frames, keeping what one frame's setup allocated for the next: the setup tables
/// (emptied, with their capacity). A 0.5M-triangle frame's piece table is ~110 MB, and allocating
/// it anew each frame cost its page faults every frame (~20 % of that frame). Repeated frames
/// (`shadelab render --repeat`, benchmarks, sweeps) should reuse one `Renderer` and one
/// [`RenderOutput`] through [`Renderer::render_into`]. What it keeps never changes an image.
///
/// It also says which buffers its renders fill ([`Outputs`]; every float buffer by default): a
/// PNG needs only the 8-bit image, an EXR the float colour. The buffers it fills have the same
/// bits whatever else is asked for.
#[derive(Default)]
pub struct Renderer {
    kept: KeptTables,
    outputs: Outputs,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer").finish_non_exhaustive()
    }
}

impl Renderer {
    /// A renderer keeping nothing yet, filling every float buffer ([`Outputs::ALL`]).
    pub fn new() -> Self {
        Self::default()
    }

    /// A renderer keeping nothing yet, filling the buffers `outputs` asks for (and the
    /// primitive ids); the others stay empty.
    pub fn with_outputs(outputs: Outputs) -> Self {
        Self {
            outputs,
            ..Self::default()
        }
    }

    /// The buffers this renderer fills.
    pub fn outputs(&self) -> Outputs {
        self.outputs
    }

    /// Render `scene` with `opts` into freshly allocated buffers.
    pub fn render(
        &mut self,
        scene: &Scene,
        opts: &RenderOptions,
    ) -> Result<RenderOutput, RenderError> {
        let (width, height) = check_size(scene, opts)?;
        Framebuffer::check_room(None, width, height, self.outputs).map_err(|bytes| {
            RenderError::OutOfMemory {
                width,
                height,
                bytes,
            }
        })?;
        let mut out = RenderOutput {
            fb: Framebuffer::zeroed(width, height, self.outputs)
                .ok_or(RenderError::EmptyImage { width, height })?,
            primitives: Vec::new(),
            instances: Vec::new(),
            stats: RenderStats::default(),
        };
        self.render_into(scene, opts, &mut out)?;
        Ok(out)
    }

    /// Render `scene` into `out`, reusing its buffers (resized if the image size changed) and
    /// this renderer's setup tables: the result equals [`render`]'s, without allocating and first
    /// touching ~30 bytes a pixel each frame (a fresh 1080p framebuffer is ~60 MB). On error
    /// `out` is left unchanged.
    pub fn render_into(
        &mut self,
        scene: &Scene,
        opts: &RenderOptions,
        out: &mut RenderOutput,
    ) -> Result<(), RenderError> {
        self.render_into_cancellable(scene, opts, out, &AtomicBool::new(false))
    }

    /// [`Renderer::render_into`] that gives up when `cancel` becomes true: it is read before
    /// the setup and between tiles (a tile in progress is finished), and a cancelled frame
    /// returns [`RenderError::Cancelled`] with `out`'s buffers holding a partial image (they are
    /// still the right size for the next frame). A frame that is not cancelled is the same bits
    /// as `render_into`'s.
    pub fn render_into_cancellable(
        &mut self,
        scene: &Scene,
        opts: &RenderOptions,
        out: &mut RenderOutput,
        cancel: &AtomicBool,
    ) -> Result<(), RenderError> {
        let (width, height) = check_size(scene, opts)?;
        let isa = Isa::new(opts.simd).ok_or_else(|| RenderError::SimdUnavailable {
            requested: opts.simd,
            available: SimdPath::available()
                .iter()
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(", "),
        })?;
        let (instances, triangles) = expand(scene, opts)?;
        let cam = &scene.camera;
        let clip_from_world = opts.pixel_centre.clip_from_world(cam, width, height);
        let threads = opts.threads.clamp(1, 64);
        let (pool, base) = vertex::vertex_stage(scene, opts, &instances, clip_from_world, threads);
        // A new table (not `out`'s): on error `out` must stay as it was.
        let mut prims = assemble::assemble(scene, opts, &instances, &pool, &base, threads);
        let vp = Viewport { width, height };
        let geometry = Geometry {
            prims: &prims.prims,
            prim_verts: &prims.verts,
            prim_off: &prims.off,
            pool: &pool,
            vp,
            interp: opts.interpolation,
        };
        let kept = std::mem::take(&mut self.kept);
        let set =
            setup::setup_all(&geometry, threads, kept).ok_or(RenderError::TooManyTriangles {
                triangles,
                limit: opts.max_triangles,
            })?;
        prims.stats.culled += set.culled;
        let bins = setup::bin(&set.items, height);
        if cancel.load(Ordering::Relaxed) {
            self.kept = KeptTables::default();
            return Err(RenderError::Cancelled);
        }
        Framebuffer::check_room(Some(&out.fb), width, height, self.outputs).map_err(|bytes| {
            RenderError::OutOfMemory {
                width,
                height,
                bytes,
            }
        })?;
        out.fb.resize_for_render(width, height, self.outputs);
        let frame = tile::Frame {
            pool: &pool,
            prims: &prims.prims,
            instances: &instances,
            materials: &scene.materials,
            pieces: &set.pieces,
            polys: &set.polys,
            bin_start: &bins.start,
            bin_items: &bins.items,
            cam,
            isa,
            forward: cam.forward(),
            vp,
            interp: opts.interpolation,
            shading: opts.shading,
            kernel: opts.kernel,
            model: crate::shade::Model {
                lighting: &scene.lighting,
                rules: opts.rules,
                normals: opts.phong_normals,
            },
        };
        prims.stats.fragments =
            tile::draw_tiles(&frame, &mut out.fb, threads, scene.background, cancel);
        let cancelled = cancel.load(Ordering::Relaxed);
        out.primitives = prims.prims;
        out.instances = instances;
        out.stats = prims.stats;
        let SetUp {
            pieces,
            mut items,
            spent_items,
            ..
        } = set;
        items.clear();
        // Every part's tables, emptied, for the next frame's parts.
        let mut piece_tables = pieces.parts.into_iter().map(|mut p| {
            p.clear();
            p
        });
        let first = SetupTables {
            pieces: piece_tables.next().unwrap_or_default(),
            items,
        };
        let mut spent_items = spent_items.into_iter();
        let rest = piece_tables
            .map(|pieces| SetupTables {
                pieces,
                items: spent_items.next().unwrap_or_default(),
            })
            .collect();
        self.kept = KeptTables { first, rest };
        if cancelled {
            return Err(RenderError::Cancelled);
        }
        Ok(())
    }
}

/// Render `scene` with `opts` into freshly allocated buffers (keeping nothing for a next frame;
/// see [`Renderer`]).
pub fn render(scene: &Scene, opts: &RenderOptions) -> Result<RenderOutput, RenderError> {
    Renderer::new().render(scene, opts)
}

/// Render `scene` into `out`, reusing its buffers but no setup tables (a [`Renderer`] keeps
/// those too); the result equals [`render`]'s. On error `out` is left unchanged.
pub fn render_into(
    scene: &Scene,
    opts: &RenderOptions,
    out: &mut RenderOutput,
) -> Result<(), RenderError> {
    Renderer::new().render_into(scene, opts, out)
}

/// The scene's instances, checked against the options' caps on instances, vertices and triangles
/// before anything is built; with the triangle count.
fn expand(scene: &Scene, opts: &RenderOptions) -> Result<(Vec<Instance>, u64), RenderError> {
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

    Ok((instances, triangles))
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

/// `f` over `0..n` as contiguous ranges in parallel (one per thread) when `threads > 1` and `n` is
/// at least [`SPLIT`], else as one range; the results in range order.
pub(super) fn in_parts<T: Send>(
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
pub(super) fn join<T>(dst: &mut Vec<T>, part: Vec<T>) {
    if dst.is_empty() {
        *dst = part;
    } else {
        dst.extend(part);
    }
}

/// Room to reserve for a part's table of a stage split by [`in_parts`]: the whole table's
/// (`whole`) for the first part, which [`join`] then extends with the others without regrowing
/// it, and the part's own (`own`) for the others. Regrowing the first part's tables for the
/// second part (a copy of the first part and the new table's page faults, on one thread) was
/// the longest serial step of a two-thread 1M-triangle frame.
pub(super) fn room(range: &std::ops::Range<usize>, whole: usize, own: usize) -> usize {
    if range.start == 0 { whole } else { own }
}

/// Fewest vertices, faces or primitives for which a per-frame stage is split across threads
/// (below, a thread costs more than it saves).
const SPLIT: usize = 8192;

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

    /// One `Renderer`'s `render_into` over the buffers and setup tables of earlier frames of
    /// other sizes and modes gives exactly what a fresh `render` gives.
    #[test]
    fn render_into_reused_buffers_equal_fresh_render() {
        let a = scene(41, 29, Shading::Phong, PolygonMode::Triangulate, 2);
        let b = scene(17, 53, Shading::Gouraud, PolygonMode::Scanline, 1);
        let c = scene(41, 29, Shading::Flat, PolygonMode::Scanline, 3);
        let mut r = Renderer::new();
        let mut out = r.render(&b.0, &b.1).expect("renders");
        for (s, o) in [&a, &b, &c, &a] {
            r.render_into(s, o, &mut out).expect("renders");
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
            r.render_into(s, o, &mut out).expect("renders");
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

    /// A cancelled frame reports `Cancelled`; the same renderer's next, uncancelled frame (into
    /// the partial buffers) is the same bits as a fresh render, and an unset flag changes nothing.
    #[test]
    fn cancelled_render_reports_and_leaves_the_next_frame_exact() {
        let (s, o) = grid_scene(60, 1);
        let fresh = fingerprint(&render(&s, &o).expect("renders"));
        let mut r = Renderer::new();
        let mut out = r.render(&s, &o).expect("renders");
        let set = AtomicBool::new(true);
        assert_eq!(
            r.render_into_cancellable(&s, &o, &mut out, &set),
            Err(RenderError::Cancelled)
        );
        let unset = AtomicBool::new(false);
        r.render_into_cancellable(&s, &o, &mut out, &unset)
            .expect("renders");
        assert_eq!(fingerprint(&out), fresh);
    }
}
