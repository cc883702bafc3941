//! Rendering a [`Scene`]: transform every instance, build primitives, rasterize them in horizontal
//! bands (one per thread) with a less-than depth test into a visibility buffer, then shade each
//! visible pixel once (flat, Gouraud or Phong; REFERENCE.md §2).
//!
//! Invariant: the output is bit-identical for any thread count: every pixel belongs to exactly
//! one band and sees the primitives in the same order, and shading is a pure function of the
//! pixel's visibility record.

use crate::buffers::Framebuffer;
use crate::illum::unit_normal;
use crate::raster::{self, Fragment, Rect, Viewport};
use crate::scene::{Instance, Scene, SceneError};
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

/// A run of Phong pixels of one material, in structure-of-arrays form.
struct PhongBatch {
    material: Option<crate::Material>,
    index: Vec<usize>,
    cols: [Vec<f32>; 6],
    out: [Vec<f32>; 3],
}

impl PhongBatch {
    fn with_capacity(n: usize) -> Self {
        let v = || Vec::<f32>::with_capacity(n);
        Self {
            material: None,
            index: Vec::with_capacity(n),
            cols: [v(), v(), v(), v(), v(), v()],
            out: [v(), v(), v()],
        }
    }

    fn accepts(&self, m: &crate::Material) -> bool {
        self.material.as_ref() == Some(m)
    }

    fn push(&mut self, j: usize, p: Vec3, n: Vec3) {
        self.index.push(j);
        for k in 0..3 {
            self.cols[k].push(p[k]);
            self.cols[k + 3].push(n[k]);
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
        if self.index.is_empty() {
            return;
        }
        match kernel {
            PhongKernel::Lanes => {
                let n = self.index.len();
                for o in &mut self.out {
                    o.clear();
                    o.resize(n, 0.0);
                }
                let [r, g, b] = &mut self.out;
                let c = &self.cols;
                crate::kernel::shade(
                    light,
                    &m,
                    crate::kernel::Viewer::of(cam),
                    crate::kernel::GBuf {
                        p: [&c[0], &c[1], &c[2]],
                        n: [&c[3], &c[4], &c[5]],
                    },
                    Vec3::Z,
                    crate::kernel::Out { c: [r, g, b] },
                );
                for (k, &j) in self.index.iter().enumerate() {
                    col[j] = Vec3::new(self.out[0][k], self.out[1][k], self.out[2][k]);
                }
            }
            PhongKernel::Scalar => {
                for (k, &j) in self.index.iter().enumerate() {
                    let c = &self.cols;
                    let p = Vec3::new(c[0][k], c[1][k], c[2][k]);
                    let n = unit_normal(Vec3::new(c[3][k], c[4][k], c[5][k])).unwrap_or(Vec3::Z);
                    col[j] = light.shade(&m, p, n, cam.to_viewer(p), cam.eye_depth(p));
                }
            }
        }
        self.index.clear();
        for c in &mut self.cols {
            c.clear();
        }
    }
}

/// Largest image (in pixels) rendered unless the options raise it: 2^25 pixels (8K UHD fits),
/// about 2.2 GB of buffers at ~65 bytes per pixel.
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 25;

/// Largest number of mesh instances a scene graph may expand to unless raised.
pub const DEFAULT_MAX_INSTANCES: usize = 1_000_000;

/// Largest number of transformed vertices (all instances together) unless raised.
pub const DEFAULT_MAX_VERTICES: u64 = 50_000_000;

/// Largest number of triangles (fan triangulation, all instances together) unless raised: the
/// primitive table costs about 64 bytes per triangle, so 50 M triangles take about 3.2 GB. A
/// mesh with few vertices and many faces is not bounded by [`DEFAULT_MAX_VERTICES`].
pub const DEFAULT_MAX_TRIANGLES: u64 = 50_000_000;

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
}

/// Transformed vertex data of all instances, indexed by pool vertex.
struct Pool {
    world: Vec<Vec3>,
    normal: Vec<Vec3>,
    clip: Vec<Vec4>,
    color: Vec<Vec3>,
    scalar: Vec<f32>,
    has_scalar: Vec<bool>,
}

thread_local! {
    /// The visibility buffer of the last render on this thread, kept for the next one.
    static VIS_POOL: std::cell::RefCell<Vec<Vis>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Per-pixel visibility record (the deferred G-buffer).
#[derive(Clone, Copy)]
struct Vis {
    verts: [u32; 4],
    weights: [f32; 4],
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

/// Render `scene` with its options.
pub fn render(scene: &Scene) -> Result<RenderOutput, RenderError> {
    let opts = &scene.options;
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

    // 1. Vertex stage.
    let mut pool = Pool {
        world: Vec::with_capacity(vertices as usize),
        normal: Vec::with_capacity(vertices as usize),
        clip: Vec::with_capacity(vertices as usize),
        color: Vec::with_capacity(vertices as usize),
        scalar: Vec::with_capacity(vertices as usize),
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
        for (v, &p) in mesh.positions.iter().enumerate() {
            let pw = inst.world_from_object.transform_point3(p);
            let nw = unit_normal(inst.normal_matrix * normals[v]).unwrap_or(Vec3::Z);
            pool.world.push(pw);
            pool.normal.push(nw);
            pool.clip.push(clip_from_world * pw.extend(1.0));
            pool.scalar
                .push(mesh.scalars.get(v).copied().unwrap_or(f32::NAN));
            if opts.shading == Shading::Gouraud {
                let c = light.shade(mat, pw, nw, cam.to_viewer(pw), cam.eye_depth(pw));
                pool.color.push(match opts.clamp_vertex_colors {
                    ClampVertexColors::Clamp => c.clamp(Vec3::ZERO, Vec3::ONE),
                    ClampVertexColors::Unclamped => c,
                });
            }
        }
    }

    // 2. Primitive assembly. Vertex lists are pool indices, stored flat.
    let mut stats = RenderStats::default();
    let mut prims: Vec<Primitive> = Vec::new();
    let mut prim_verts: Vec<u32> = Vec::new();
    let mut prim_off: Vec<u32> = vec![0];
    for (ii, inst) in instances.iter().enumerate() {
        let mesh = &scene.meshes[inst.mesh];
        let mat = &scene.materials[inst.material];
        let b = base[ii];
        for f in 0..mesh.face_count() {
            let face = mesh.face(f);
            let obj_n = mesh.face_normal_unnormalized(f);
            if unit_normal(obj_n).is_none() {
                stats.zero_area_faces += 1;
                continue;
            }
            let mut push = |corners: &[u32], polygon: bool| -> bool {
                let pw: Vec<Vec3> = corners
                    .iter()
                    .map(|&c| pool.world[(b + c) as usize])
                    .collect();
                let n_obj = if polygon {
                    obj_n
                } else {
                    let p: Vec<Vec3> = corners
                        .iter()
                        .map(|&c| mesh.positions[c as usize])
                        .collect();
                    (p[1] - p[0]).cross(p[2] - p[0])
                };
                let Some(facet) = unit_normal(inst.normal_matrix * n_obj) else {
                    return false;
                };
                let centroid = pw.iter().copied().sum::<Vec3>() / pw.len() as f32;
                let flat = light.shade(
                    mat,
                    centroid,
                    facet,
                    cam.to_viewer(centroid),
                    cam.eye_depth(centroid),
                );
                prims.push(Primitive {
                    instance: ii as u32,
                    face: f as u32,
                    corners: [corners[0], corners[1], corners[2]],
                    polygon,
                    flat_color: flat,
                    facet_normal: facet,
                });
                prim_verts.extend(corners.iter().map(|&c| b + c));
                prim_off.push(prim_verts.len() as u32);
                true
            };
            if face.len() > 3 && opts.polygon_mode == PolygonMode::Scanline {
                push(face, true);
                stats.scanline_polygons += 1;
            } else {
                for k in 1..face.len() - 1 {
                    let tri = [face[0], face[k], face[k + 1]];
                    let p = tri.map(|c| mesh.positions[c as usize]);
                    if unit_normal((p[1] - p[0]).cross(p[2] - p[0])).is_none() {
                        stats.zero_area_faces += 1;
                        continue;
                    }
                    if push(&tri, false) {
                        stats.triangles += 1;
                    }
                }
            }
        }
    }

    // 3. Visibility: rasterize in bands with the depth test.
    let mut fb = Framebuffer::new(width, height, scene.background)
        .ok_or(RenderError::EmptyImage { width, height })?;
    let n_pix = fb.color.len();
    // The visibility buffer (36 bytes a pixel) is reused across renders on this thread: a fresh
    // one costs a page fault per 4 KiB on first touch, which was ~70 % of a 1080p flat frame
    // (benches/frame.rs, perf). Stale entries are never read: shading reads a pixel's record only
    // where this render wrote its primitive id.
    let mut vis = VIS_POOL.with(|p| std::mem::take(&mut *p.borrow_mut()));
    vis.resize(
        n_pix,
        Vis {
            verts: [0; 4],
            weights: [0.0; 4],
        },
    );
    vis.truncate(n_pix);
    let threads = opts.threads.clamp(1, 64).min(height as usize);
    let rows_per_band = (height as usize).div_ceil(threads);
    let vp = Viewport { width, height };
    let w = width as usize;
    let band_stats: Vec<RenderStats> = std::thread::scope(|s| {
        let mut handles = Vec::new();
        let mut depth = fb.depth.as_mut_slice();
        let mut prim = fb.prim.as_mut_slice();
        let mut cov = fb.coverage.as_mut_slice();
        let mut vis_s = vis.as_mut_slice();
        let mut y0 = 0usize;
        while y0 < height as usize {
            let rows = rows_per_band.min(height as usize - y0);
            let (d, dr) = depth.split_at_mut(rows * w);
            let (p, pr) = prim.split_at_mut(rows * w);
            let (c, cr) = cov.split_at_mut(rows * w);
            let (v, vr) = vis_s.split_at_mut(rows * w);
            (depth, prim, cov, vis_s) = (dr, pr, cr, vr);
            let rect = Rect {
                x0: 0,
                y0: y0 as u32,
                x1: width,
                y1: (y0 + rows) as u32,
            };
            let (prims, prim_verts, prim_off, pool) = (&prims, &prim_verts, &prim_off, &pool);
            let interp = opts.interpolation;
            handles.push(s.spawn(move || {
                let mut st = RenderStats::default();
                for (pi, pr) in prims.iter().enumerate() {
                    let vl = &prim_verts[prim_off[pi] as usize..prim_off[pi + 1] as usize];
                    let mut write = |fr: Fragment| {
                        let i = (fr.y as usize - y0) * w + fr.x as usize;
                        c[i] = c[i].saturating_add(1);
                        // Less-than depth test on window depth; GL clips outside [0, 1].
                        if fr.z < d[i] && (0.0..=1.0).contains(&fr.z) {
                            d[i] = fr.z;
                            p[i] = pi as u32;
                            v[i] = Vis {
                                verts: fr.corners.map(|k| vl[k as usize]),
                                weights: fr.weights,
                            };
                        }
                    };
                    let r = if pr.polygon {
                        let clip: Vec<Vec4> = vl.iter().map(|&k| pool.clip[k as usize]).collect();
                        match raster::scanline_polygon(&clip, vp, rect, interp, &mut write) {
                            Some(r) => r,
                            None => {
                                // Not drawable by the scanline walk (crosses a clip plane): fan.
                                let mut acc = raster::RasterStats::default();
                                for k in 1..vl.len() - 1 {
                                    let tri = [vl[0], vl[k], vl[k + 1]];
                                    let map = [0u16, k as u16, k as u16 + 1];
                                    let r = raster::triangle(
                                        tri.map(|q| pool.clip[q as usize]),
                                        vp,
                                        rect,
                                        interp,
                                        |mut fr| {
                                            fr.corners = fr.corners.map(|q| map[q as usize]);
                                            write(fr)
                                        },
                                    );
                                    acc.fragments += r.fragments;
                                }
                                acc
                            }
                        }
                    } else {
                        let tri = [vl[0], vl[1], vl[2]].map(|q| pool.clip[q as usize]);
                        raster::triangle(tri, vp, rect, interp, &mut write)
                    };
                    if y0 == 0 {
                        st.culled += r.culled as u64;
                    }
                    st.fragments += r.fragments;
                }
                st
            }));
            y0 += rows;
        }
        handles
            .into_iter()
            .map(|h| h.join().expect("render band panicked"))
            .collect()
    });
    for b in band_stats {
        stats.culled += b.culled;
        stats.fragments += b.fragments;
    }

    // 4. Shading of visible pixels.
    let shading = opts.shading;
    let rows_per_band = (height as usize).div_ceil(threads);
    std::thread::scope(|s| {
        let chunks = fb.color.chunks_mut(rows_per_band * w);
        let sc = fb.scalar.chunks_mut(rows_per_band * w);
        let ed = fb.eye_depth.chunks_mut(rows_per_band * w);
        for (bi, ((col, sca), eye)) in chunks.zip(sc).zip(ed).enumerate() {
            let start = bi * rows_per_band * w;
            let (prims, pool, vis, prim_ids, instances) =
                (&prims, &pool, &vis, &fb.prim, &instances);
            let kernel = opts.kernel;
            s.spawn(move || {
                // Phong pixels are gathered into a structure-of-arrays batch per run of one
                // material within a row, then shaded together (lane kernel or scalar model).
                let mut batch = PhongBatch::with_capacity(w);
                for j in 0..col.len() {
                    if j % w == 0 {
                        batch.flush(light, cam, kernel, col);
                    }
                    let i = start + j;
                    let pid = prim_ids[i];
                    if pid == crate::NO_PRIM {
                        continue;
                    }
                    let pr = &prims[pid as usize];
                    let inst = &instances[pr.instance as usize];
                    let v = &vis[i];
                    let mut pw = Vec3::ZERO;
                    for k in 0..4 {
                        pw += v.weights[k] * pool.world[v.verts[k] as usize];
                    }
                    eye[j] = cam.eye_depth(pw);
                    if pool.has_scalar[pr.instance as usize] {
                        let mut s = 0.0;
                        for k in 0..4 {
                            if v.weights[k] != 0.0 {
                                s += v.weights[k] * pool.scalar[v.verts[k] as usize];
                            }
                        }
                        sca[j] = s;
                    }
                    col[j] = match shading {
                        Shading::Flat => pr.flat_color,
                        Shading::Gouraud => {
                            let mut c = Vec3::ZERO;
                            for k in 0..4 {
                                c += v.weights[k] * pool.color[v.verts[k] as usize];
                            }
                            c
                        }
                        Shading::Phong => {
                            let mut n = Vec3::ZERO;
                            for k in 0..4 {
                                n += v.weights[k] * pool.normal[v.verts[k] as usize];
                            }
                            // Degenerate interpolated normals fall back to the facet normal here,
                            // so the batch holds only normalisable ones.
                            if unit_normal(n).is_none() {
                                n = pr.facet_normal;
                            }
                            let material = &scene.materials[inst.material];
                            if !batch.accepts(material) {
                                batch.flush(light, cam, kernel, col);
                                batch.material = Some(*material);
                            }
                            batch.push(j, pw, n);
                            continue;
                        }
                    };
                }
                batch.flush(light, cam, kernel, col);
            });
        }
    });

    VIS_POOL.with(|p| *p.borrow_mut() = vis);
    Ok(RenderOutput {
        fb,
        primitives: prims,
        instances,
        stats,
    })
}
