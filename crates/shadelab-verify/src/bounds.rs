//! The values a conforming renderer may give each pixel (docs/model.md §6): per pixel, the
//! primitives (or the background) that may own its centre, each with the interval of its
//! values over the positions the precision allows.

use crate::{Error, Precision};
use glam::{DVec2, Vec3, Vec4};
use shadelab_core::raster::{self, PointSample, Viewport};
use shadelab_core::vertex::{
    gouraud_color_with, phong_normal, shade_seen_with, vertex_normals, world_normal_by,
    world_position,
};
use shadelab_core::{NO_PRIM, PhongKernel, RenderOptions, RenderOutput, Scene, Shading, render};

/// Largest image the verifier bounds (pixels): the bounds hold about 40 bytes per candidate
/// and a pixel has one to a few, so 2^24 pixels (4K UHD is 2^23) stay under about 2 GB.
pub const MAX_VERIFY_PIXELS: u64 = 1 << 24;

/// Marker of the background among a pixel's candidates.
pub const BACKGROUND: u32 = NO_PRIM;

/// One value a pixel may take: who owns the centre, and the interval of its values (linear,
/// per channel) over the positions within [`Precision::position_px`] of the centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// Index into the render's primitive table, or [`BACKGROUND`].
    pub prim: u32,
    /// Smallest value per channel.
    pub lo: Vec3,
    /// Largest value per channel.
    pub hi: Vec3,
}

/// A candidate in detail, for the pixels a report shows.
#[derive(Clone, Debug, PartialEq)]
pub struct CandidateDetail {
    /// The candidate.
    pub candidate: Candidate,
    /// Instance and face of the primitive (`None` for the background).
    pub origin: Option<(u32, u32)>,
    /// Mesh vertices weighted at the pixel centre and their weights (empty for the background).
    pub vertices: Vec<(u32, f32)>,
    /// How far inside the primitive the centre lies (px; negative outside).
    pub inside_px: f64,
}

/// The per-pixel candidates of one render.
#[derive(Clone, Debug)]
pub struct Bounds {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Candidates of pixel i: `cands[start[i]..start[i + 1]]`, row 0 at the top.
    start: Vec<u32>,
    cands: Vec<Candidate>,
}

impl Bounds {
    /// The candidates of pixel (x, y).
    pub fn at(&self, x: u32, y: u32) -> &[Candidate] {
        let i = (y * self.width + x) as usize;
        &self.cands[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// A scene rendered as the reference, with what is needed to evaluate any primitive at any point.
pub struct Reference<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The options rendered with (the Phong kernel forced to the scalar model).
    pub options: RenderOptions,
    /// The render.
    pub out: RenderOutput,
    vp: Viewport,
    /// First pool vertex of each instance.
    base: Vec<usize>,
    world: Vec<Vec3>,
    normal: Vec<Vec3>,
    clip: Vec<Vec4>,
    color: Vec<Vec3>,
    /// Gouraud colours with the normal negated (back faces under two-sided lighting).
    back_color: Vec<Vec3>,
    /// Primitives whose screen box (widened by [`BIN_MARGIN_PX`]) meets each tile of
    /// [`BIN_PX`]² pixels, row-major, with the boxes.
    bins: Vec<Vec<u32>>,
    boxes: Vec<[f64; 4]>,
    tiles_x: u32,
}

/// Where the reference samples pixel (x, y): its centre (x + ½, y + ½) in the screen of the
/// options' clip matrix ([`shadelab_core::PixelCentre::clip_from_world`] shifts the scene for
/// integer pixel centres instead).
const CENTRE: f64 = 0.5;

/// Side of the square tiles primitives are binned to (px).
const BIN_PX: u32 = 8;

/// Margin around a primitive's screen box when binning (px): more than any edge precision
/// allowed ([`Precision::check`]: at most 0.5 px).
const BIN_MARGIN_PX: f64 = 1.0;

impl<'a> Reference<'a> {
    /// Render `scene` with `options` (Phong per pixel by the exact scalar model) and prepare
    /// the vertex data of every instance. Fails when the scene cannot be rendered or bounded.
    pub fn new(scene: &'a Scene, options: &RenderOptions) -> Result<Self, Error> {
        let pixels = scene.width as u64 * scene.height as u64;
        if pixels > MAX_VERIFY_PIXELS {
            return Err(Error::Unbounded {
                part: format!("image {}×{}", scene.width, scene.height),
                why: format!(
                    "{pixels} pixels is more than the verifier bounds ({MAX_VERIFY_PIXELS}); \
                     verify a smaller image of the scene"
                ),
            });
        }
        let options = RenderOptions {
            kernel: PhongKernel::Scalar,
            ..*options
        };
        let out = render(scene, &options).map_err(Error::Render)?;
        let cam = &scene.camera;
        let clip_from_world = options
            .pixel_centre
            .clip_from_world(cam, scene.width, scene.height);
        let mut r = Reference {
            scene,
            options,
            vp: Viewport {
                width: scene.width,
                height: scene.height,
            },
            base: Vec::with_capacity(out.instances.len()),
            world: Vec::new(),
            normal: Vec::new(),
            clip: Vec::new(),
            color: Vec::new(),
            back_color: Vec::new(),
            bins: Vec::new(),
            boxes: Vec::new(),
            tiles_x: scene.width.div_ceil(BIN_PX),
            out,
        };
        for (ii, inst) in r.out.instances.iter().enumerate() {
            r.base.push(r.world.len());
            let mesh = &scene.meshes[inst.mesh];
            let mat = &scene.materials[inst.material];
            let normals = vertex_normals(mesh);
            for (v, &p) in mesh.positions.iter().enumerate() {
                let pw = world_position(inst, p);
                let nw = world_normal_by(inst, options.normal_matrix, normals[v]);
                let gouraud = |n| {
                    gouraud_color_with(
                        &scene.lighting,
                        &options.rules,
                        cam,
                        mat,
                        options.clamp_vertex_colors,
                        pw,
                        n,
                    )
                };
                let c = gouraud(nw);
                let two_sided = options.two_sided == shadelab_core::TwoSided::On;
                let back = if two_sided { gouraud(-nw) } else { c };
                if options.shading == Shading::Gouraud && !(c.is_finite() && back.is_finite()) {
                    return Err(Error::Unbounded {
                        part: format!("instance {ii} (mesh {}), vertex {v}", inst.mesh),
                        why: format!(
                            "its Gouraud colour is not finite ({c}), so no interval holds the \
                             values interpolated from it"
                        ),
                    });
                }
                r.world.push(pw);
                r.normal.push(nw);
                r.clip.push(clip_from_world * pw.extend(1.0));
                r.color.push(c);
                r.back_color.push(back);
            }
        }
        r.bin();
        if let Some(i) = r.out.fb.color.iter().position(|c| !c.is_finite()) {
            let (x, y) = (i as u32 % scene.width, i as u32 / scene.width);
            return Err(Error::Unbounded {
                part: format!("pixel ({x}, {y})"),
                why: format!(
                    "the model's value there is not finite ({}): check the lights' attenuation \
                     and intensities",
                    r.out.fb.color[i]
                ),
            });
        }
        Ok(r)
    }

    /// The pool vertices of primitive `id` (a scanline polygon's whole face).
    fn prim_vertices(&self, id: u32) -> Vec<usize> {
        let pr = &self.out.primitives[id as usize];
        let b = self.base[pr.instance as usize];
        if pr.polygon {
            let inst = &self.out.instances[pr.instance as usize];
            let face = self.scene.meshes[inst.mesh].face(pr.face as usize);
            face.iter().map(|&v| b + v as usize).collect()
        } else {
            pr.corners.iter().map(|&v| b + v as usize).collect()
        }
    }

    /// Bin every primitive to the tiles its screen box meets (the whole image when a vertex is
    /// not in front of the eye: its projection is unbounded).
    fn bin(&mut self) {
        let (w, h) = (self.scene.width, self.scene.height);
        let tiles_y = h.div_ceil(BIN_PX);
        self.bins = vec![Vec::new(); (self.tiles_x * tiles_y) as usize];
        self.boxes = Vec::with_capacity(self.out.primitives.len());
        for id in 0..self.out.primitives.len() as u32 {
            let mut bx = [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            for v in self.prim_vertices(id) {
                let c = self.clip[v];
                if !c.is_finite() || c.w <= 0.0 {
                    bx = [0.0, 0.0, w as f64, h as f64];
                    break;
                }
                let s = self.vp.to_screen(c);
                bx = [
                    bx[0].min(s.x as f64),
                    bx[1].min(s.y as f64),
                    bx[2].max(s.x as f64),
                    bx[3].max(s.y as f64),
                ];
            }
            let m = BIN_MARGIN_PX;
            let bx = [bx[0] - m, bx[1] - m, bx[2] + m, bx[3] + m];
            self.boxes.push(bx);
            if !(bx[2] >= 0.0 && bx[3] >= 0.0 && bx[0] <= w as f64 && bx[1] <= h as f64) {
                continue;
            }
            let t = |v: f64, n: u32| ((v.max(0.0) as u32) / BIN_PX).min(n.div_ceil(BIN_PX) - 1);
            for ty in t(bx[1], h)..=t(bx[3], h) {
                for tx in t(bx[0], w)..=t(bx[2], w) {
                    self.bins[(ty * self.tiles_x + tx) as usize].push(id);
                }
            }
        }
    }

    /// The interpolation of primitive `id` at screen point `q` (px, y down): the sample and the
    /// pool vertices its weights refer to.
    fn sample(&self, id: u32, q: DVec2) -> Option<(PointSample, [usize; 4])> {
        let pr = &self.out.primitives[id as usize];
        let b = self.base[pr.instance as usize];
        let interp = self.options.interpolation;
        if pr.polygon {
            let inst = &self.out.instances[pr.instance as usize];
            let face = self.scene.meshes[inst.mesh].face(pr.face as usize);
            let clip: Vec<Vec4> = face.iter().map(|&v| self.clip[b + v as usize]).collect();
            let s = raster::scanline_polygon_at(&clip, self.vp, interp, q)?;
            let ids = s.corners.map(|k| b + face[k as usize] as usize);
            Some((s, ids))
        } else {
            let c = pr.corners.map(|v| b + v as usize);
            let s = raster::triangle_at(c.map(|k| self.clip[k]), self.vp, interp, q)?;
            Some((s, [c[0], c[1], c[2], c[0]]))
        }
    }

    /// The value primitive `id` gives at a sample: its flat colour, the interpolated vertex
    /// colours (the back ones for a back face under two-sided lighting), or the model at the
    /// interpolated position and normal (negated for such a back face; renormalised unless the
    /// options say not; docs/model.md §2), under the options' model rules.
    fn value(&self, id: u32, s: &PointSample, ids: &[usize; 4]) -> Vec3 {
        let pr = &self.out.primitives[id as usize];
        let lerp = |a: &[Vec3]| -> Vec3 {
            (0..4).fold(Vec3::ZERO, |acc, k| acc + s.weights[k] * a[ids[k]])
        };
        let o = &self.options;
        let side = if pr.back_facing { -1.0 } else { 1.0 };
        match o.shading {
            Shading::Flat => pr.flat_color,
            Shading::Gouraud if pr.back_facing => lerp(&self.back_color),
            Shading::Gouraud => lerp(&self.color),
            Shading::Phong => {
                let inst = &self.out.instances[pr.instance as usize];
                let mat = &self.scene.materials[inst.material];
                let p = lerp(&self.world);
                let n = phong_normal(
                    side * lerp(&self.normal),
                    side * pr.facet_normal,
                    o.phong_normals,
                );
                shade_seen_with(
                    &self.scene.lighting,
                    &o.rules,
                    &self.scene.camera,
                    mat,
                    p,
                    n,
                )
            }
        }
    }

    /// The interval of primitive `id`'s values over the centre and the four points
    /// `position_px` from it along the axes.
    fn interval(&self, id: u32, c: DVec2, r: f64) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::INFINITY;
        let mut hi = Vec3::NEG_INFINITY;
        for d in [
            DVec2::ZERO,
            DVec2::new(r, 0.0),
            DVec2::new(-r, 0.0),
            DVec2::new(0.0, r),
            DVec2::new(0.0, -r),
        ] {
            if let Some((s, ids)) = self.sample(id, c + d) {
                let v = self.value(id, &s, &ids);
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        lo.cmple(hi).all().then_some((lo, hi))
    }

    /// The candidates of pixel (x, y) with their samples at the centre.
    fn pixel(&self, x: u32, y: u32, p: &Precision) -> Vec<(Candidate, Option<PointSample>)> {
        let fb = &self.out.fb;
        let c = DVec2::new(x as f64 + CENTRE, y as f64 + CENTRE);
        let tile = &self.bins[((y / BIN_PX) * self.tiles_x + x / BIN_PX) as usize];
        let ids = tile.iter().copied().filter(|&id| {
            let b = &self.boxes[id as usize];
            b[0] <= c.x && c.x <= b[2] && b[1] <= c.y && c.y <= b[3]
        });
        // The render's owner and value (sampled at the same point).
        let owner = Some(fb.prim[fb.index(x, y)]);
        // Which primitives pass within edge_px of the centre, and which surely cover it.
        let near: Vec<(u32, PointSample)> = ids
            .filter_map(|id| self.sample(id, c).map(|(s, _)| (id, s)))
            .filter(|(id, s)| s.inside_px >= -p.edge_px || Some(*id) == owner)
            .collect();
        let robust_depth = near
            .iter()
            .filter(|(_, s)| s.inside_px > p.edge_px && (0.0..=1.0).contains(&s.depth))
            .map(|(_, s)| s.depth)
            .fold(f32::INFINITY, f32::min);
        let mut out = Vec::with_capacity(near.len() + 1);
        for (id, s) in near {
            if Some(id) != owner && s.depth > robust_depth + p.depth_tol {
                continue;
            }
            let Some((mut lo, mut hi)) = self.interval(id, c, p.position_px) else {
                continue;
            };
            if Some(id) == owner {
                let v = fb.color[fb.index(x, y)];
                lo = lo.min(v);
                hi = hi.max(v);
            }
            out.push((Candidate { prim: id, lo, hi }, Some(s)));
        }
        if owner == Some(NO_PRIM) || robust_depth == f32::INFINITY {
            let bg = self.scene.background;
            out.push((
                Candidate {
                    prim: BACKGROUND,
                    lo: bg,
                    hi: bg,
                },
                None,
            ));
        }
        if let (true, Some(owner)) = (out.is_empty(), owner) {
            // The owner could not be sampled again (it always can: this keeps the render's value).
            let v = fb.color[fb.index(x, y)];
            out.push((
                Candidate {
                    prim: owner,
                    lo: v,
                    hi: v,
                },
                None,
            ));
        }
        out
    }

    /// The candidates of every pixel.
    pub fn bounds(&self, p: &Precision) -> Bounds {
        let (w, h) = (self.out.fb.width, self.out.fb.height);
        let mut start = Vec::with_capacity((w * h) as usize + 1);
        let mut cands = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                start.push(cands.len() as u32);
                cands.extend(self.pixel(x, y, p).into_iter().map(|(c, _)| c));
            }
        }
        start.push(cands.len() as u32);
        Bounds {
            width: w,
            height: h,
            start,
            cands,
        }
    }

    /// The candidates of pixel (x, y) in detail.
    pub fn detail(&self, x: u32, y: u32, p: &Precision) -> Vec<CandidateDetail> {
        self.pixel(x, y, p)
            .into_iter()
            .map(|(cand, s)| {
                if cand.prim == BACKGROUND {
                    return CandidateDetail {
                        candidate: cand,
                        origin: None,
                        vertices: Vec::new(),
                        inside_px: f64::NAN,
                    };
                }
                let pr = &self.out.primitives[cand.prim as usize];
                let c = DVec2::new(x as f64 + CENTRE, y as f64 + CENTRE);
                let base = self.base[pr.instance as usize];
                let mut vertices = Vec::new();
                if let Some((s, ids)) = self.sample(cand.prim, c) {
                    for k in 0..4 {
                        let v = (ids[k] - base) as u32;
                        if s.weights[k] != 0.0 && !vertices.iter().any(|&(u, _)| u == v) {
                            vertices.push((v, s.weights[k]));
                        }
                    }
                }
                CandidateDetail {
                    candidate: cand,
                    origin: Some((pr.instance, pr.face)),
                    vertices,
                    inside_px: s.map_or(f64::NAN, |s| s.inside_px),
                }
            })
            .collect()
    }
}
