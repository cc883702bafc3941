//! Rotation dependence (docs/model.md §4): the value interpolated at a fixed point of an object
//! as the object turns about the view axis, frame by frame (an animation of K angles), drawn as
//! whole polygons by the textbook scanline walk and as triangles (both diagonals of each quad).
//! For the saddle square with vertex values (0, 1, 0, 1) the scanline centre value is 0.5 at 0°
//! and 0 or 1 at 45°; triangles are invariant, but the two diagonal splits give 0 and 1.
//!
//! - The rotation is a roll of the camera about its view axis (eye and target fixed), so that
//!   vertex colours, which depend on the light, normal and eye, stay the same in every frame:
//!   only the orientation on screen changes. Seen by the viewer the object turns
//!   counter-clockwise by the frame's angle.
//! - The value at a point is evaluated at the point's exact screen position with the renderer's
//!   own interpolation, the core's [`raster::scanline_polygon_at`] and [`raster::triangle_at`]
//!   (same snapped vertices, same scanline rule, same weights; [`value_at`]), so it does not
//!   jump with the pixel grid. The pixel containing the point is also read from the render
//!   (`fb.scalar` or the luminance of `fb.color`) as a check; those figures are reported apart.
//!
//! Invariant: a point's value depends only on the mode and the angle; the renders and the
//! analytic evaluation share the camera of each frame.

use glam::{DVec2, Quat, Vec3, Vec4};
use serde::Serialize;
use shadelab_core::buffers::luminance;
use shadelab_core::raster::{self, PointSample, Viewport};
use shadelab_core::vertex::{self, VertexStage};
use shadelab_core::{
    Interpolation, Mesh, NO_PRIM, PolygonMode, Projection, RenderError, RenderOptions, Scene,
    Shading, render,
};
use shadelab_mesh::triangulate::{Diagonal, Triangulation, triangulate};
use thiserror::Error;

/// Default points followed: the centroids of up to this many faces.
pub const MAX_DEFAULT_POINTS: usize = 64;

/// A point given by the user lies on a face if it is this close to its plane, relative to the
/// face's size.
pub const ON_FACE_REL_TOL: f32 = 1e-4;

/// Points within this distance (px) outside a span or triangle still count as inside it: the
/// followed point may lie exactly on an edge (a quad's centre lies on both diagonals), where
/// rounding puts it a hair to either side.
pub const INSIDE_TOL_PX: f64 = 1e-6;

/// The value followed at each point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Quantity {
    /// The mesh's scalars if it has them, else the Gouraud luminance.
    #[default]
    Auto,
    /// The mesh's `scalars` (rendered into `fb.scalar`).
    Scalar,
    /// Luminance of the Gouraud-interpolated vertex colours.
    GouraudLuminance,
}

/// How polygons are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Whole polygons by the scanline walk (`PolygonMode::Scanline`).
    Scanline,
    /// Triangles, quads split along this diagonal (other polygons fan from vertex 0).
    Triangulated(Diagonal),
}

impl Mode {
    /// The three modes compared.
    pub const ALL: [Mode; 3] = [
        Mode::Scanline,
        Mode::Triangulated(Diagonal::V0V2),
        Mode::Triangulated(Diagonal::V1V3),
    ];

    /// Name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Scanline => "scanline",
            Mode::Triangulated(Diagonal::V0V2) => "triangulated_v0v2",
            Mode::Triangulated(Diagonal::V1V3) => "triangulated_v1v3",
        }
    }
}

/// What is measured.
#[derive(Clone, Debug)]
pub struct Input {
    /// Display name.
    pub name: String,
    /// The scene; its first drawn instance carries the followed points.
    pub scene: Scene,
    /// How the scene is rendered (shading, interpolation, threads, limits).
    pub options: RenderOptions,
    /// Object-space points to follow (on faces of that instance's mesh); `None`: face centroids.
    pub points: Option<Vec<Vec3>>,
}

/// How to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Number of frames K (≥ 2).
    pub angles: usize,
    /// Total turn in degrees; frame k is at `sweep_deg · k / K` (360: a full, cyclic turn).
    pub sweep_deg: f64,
    /// What is followed.
    pub quantity: Quantity,
}

impl Config {
    /// 24 frames over a full turn (15° steps, so 0° and 45° are frames).
    pub const DEFAULT: Self = Self {
        angles: 24,
        sweep_deg: 360.0,
        quantity: Quantity::Auto,
    };
}

impl Default for Config {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why the analysis cannot run.
#[derive(Debug, Error)]
pub enum Error {
    /// Too few frames.
    #[error("rotation needs at least 2 angles (frames) to compare, got K = {0}")]
    TooFewAngles(usize),
    /// Bad sweep.
    #[error("the sweep must be a positive number of degrees, at most 360, got {0}")]
    BadSweep(f64),
    /// Nothing drawn.
    #[error("the scene draws no mesh")]
    NoInstance,
    /// Scalars asked for but missing.
    #[error(
        "the mesh has no scalars to follow; use the Gouraud luminance or give a mesh with scalars"
    )]
    NoScalars,
    /// A user point is on no face.
    #[error("point ({x}, {y}, {z}) lies on no face of the mesh (object space)")]
    PointOffMesh {
        /// x
        x: f32,
        /// y
        y: f32,
        /// z
        z: f32,
    },
    /// No point could be followed.
    #[error(
        "no followed point could be evaluated in any frame: each is behind the eye or its face \
         is seen edge-on (zero area on screen); view the mesh from another direction"
    )]
    NothingVisible,
    /// A render failed.
    #[error("rendering frame {frame} ({mode}): {source}")]
    Render {
        /// frame index
        frame: usize,
        /// mode name
        mode: &'static str,
        /// why
        source: RenderError,
    },
    /// The caller's progress callback asked [`analyze_with_progress`] to stop.
    #[error("rotation analysis stopped after {done} of {total} frames")]
    Stopped {
        /// frames rendered and evaluated
        done: usize,
        /// frames in the whole analysis (modes × angles)
        total: usize,
    },
}

/// One mode's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeReport {
    /// Mode name (`scanline`, `triangulated_v0v2`, `triangulated_v1v3`).
    pub mode: &'static str,
    /// Largest range (max − min over angles) of a point's value.
    pub max_range: f64,
    /// Largest standard deviation over angles of a point's value.
    pub max_std: f64,
    /// Largest frame-to-frame change of a point's value.
    pub max_flicker: f64,
    /// `max_range` of the values read from the pixel containing each point.
    pub pixel_max_range: f64,
    /// `max_flicker` of the pixel values.
    pub pixel_max_flicker: f64,
    /// Largest |pixel value − analytic value| (the pixel centre is up to 0.71 px off the point).
    pub pixel_max_offset: f64,
}

/// One point's values in one mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Track {
    /// Analytic value per frame (NaN, as null, where the point is not seen).
    pub values: Vec<f64>,
    /// Pixel value per frame (NaN where the pixel shows another face or nothing).
    pub pixel: Vec<f64>,
    /// max − min of `values`.
    pub range: f64,
    /// Standard deviation of `values`.
    pub std: f64,
    /// Largest frame-to-frame change of `values` (cyclic for a full turn).
    pub flicker: f64,
}

/// A followed point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointReport {
    /// Object-space position.
    pub object: [f32; 3],
    /// Face of the mesh it lies on.
    pub face: usize,
    /// Per mode, in the order of `modes`.
    pub tracks: Vec<Track>,
    /// Largest |V0V2 − V1V3| over the frames.
    pub split_disagreement: f64,
}

/// The rotation-dependence report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The input.
    pub input: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Camera projection.
    pub projection: String,
    /// What is followed.
    pub quantity: String,
    /// How values at the points are obtained.
    pub evaluation: String,
    /// Frame angles, degrees.
    pub angles_deg: Vec<f64>,
    /// Largest `max_range` over the modes.
    pub max_range: f64,
    /// Largest `max_flicker` over the modes.
    pub max_flicker: f64,
    /// Largest disagreement between the two diagonal splits at a point.
    pub split_disagreement: f64,
    /// Per mode.
    pub modes: Vec<ModeReport>,
    /// Per point.
    pub points: Vec<PointReport>,
    /// Problems that did not stop the analysis.
    pub warnings: Vec<String>,
}

/// The face of `mesh` that `p` lies on (in its plane within tolerance, inside its polygon).
fn face_of(mesh: &Mesh, p: Vec3) -> Option<usize> {
    (0..mesh.face_count()).find(|&f| {
        let face = mesh.face(f);
        let Some(n) = mesh.face_normal_unnormalized(f).try_normalize() else {
            return false;
        };
        let o = mesh.positions[face[0] as usize];
        let size = face
            .iter()
            .map(|&v| mesh.positions[v as usize].distance(o))
            .fold(0.0f32, f32::max);
        if (p - o).dot(n).abs() > ON_FACE_REL_TOL * size.max(f32::MIN_POSITIVE) {
            return false;
        }
        // Even-odd test in the face's plane.
        let (u, v) = n.any_orthonormal_pair();
        let q = |x: Vec3| ((x - o).dot(u), (x - o).dot(v));
        let (px, py) = q(p);
        let mut inside = false;
        for k in 0..face.len() {
            let (ax, ay) = q(mesh.positions[face[k] as usize]);
            let (bx, by) = q(mesh.positions[face[(k + 1) % face.len()] as usize]);
            if (ay > py) != (by > py) && px < ax + (py - ay) * (bx - ax) / (by - ay) {
                inside = !inside;
            }
        }
        inside
    })
}

/// Triangles of a face's local vertex list for a mode (the renderer's splits).
fn split(len: usize, mode: Mode) -> Vec<[usize; 3]> {
    match (mode, len) {
        (Mode::Triangulated(Diagonal::V1V3), 4) => vec![[0, 1, 3], [1, 2, 3]],
        _ => (1..len - 1).map(|k| [0, k, k + 1]).collect(),
    }
}

/// The value the renderer's interpolation gives at screen point `q` (pixels) on a face drawn in
/// `mode`: `clip` are its corners in clip space, `vals` their values. A polygon in scanline mode
/// is walked by [`raster::scanline_polygon_at`], unless the walk cannot draw it
/// ([`raster::scanline_rows`]), where the renderer draws its fan and so does this; triangles go
/// through [`raster::triangle_at`], the one of the split holding `q` most deeply. `None` if `q`
/// is farther than [`INSIDE_TOL_PX`] outside the face on screen (or nothing of it is drawn).
pub fn value_at(
    clip: &[Vec4],
    vals: &[f64],
    mode: Mode,
    vp: Viewport,
    interp: Interpolation,
    q: DVec2,
) -> Option<f64> {
    let weighted = |s: &PointSample, corner: &dyn Fn(usize) -> usize| -> f64 {
        (0..4)
            .map(|j| s.weights[j] as f64 * vals[corner(s.corners[j] as usize)])
            .sum()
    };
    if mode == Mode::Scanline && clip.len() > 3 && raster::scanline_rows(clip, vp).is_some() {
        let s = raster::scanline_polygon_at(clip, vp, interp, q)?;
        return (s.inside_px >= -INSIDE_TOL_PX).then(|| weighted(&s, &|c| c));
    }
    let mode = match mode {
        Mode::Scanline => Mode::Triangulated(Diagonal::V0V2),
        m => m,
    };
    split(clip.len(), mode)
        .into_iter()
        .filter_map(|t| raster::triangle_at(t.map(|k| clip[k]), vp, interp, q).map(|s| (s, t)))
        .max_by(|a, b| a.0.inside_px.total_cmp(&b.0.inside_px))
        .filter(|(s, _)| s.inside_px >= -INSIDE_TOL_PX)
        .map(|(s, t)| weighted(&s, &|c| t[c]))
}

fn track(values: Vec<f64>, pixel: Vec<f64>, cyclic: bool) -> Track {
    let s = shadelab_core::stats::summarize(values.iter().copied());
    let n = values.len();
    let pairs = if cyclic { n } else { n.saturating_sub(1) };
    let flicker = (0..pairs)
        .map(|k| (values[(k + 1) % n] - values[k]).abs())
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max);
    Track {
        range: if s.count > 0 { s.max - s.min } else { f64::NAN },
        std: s.std,
        flicker,
        values,
        pixel,
    }
}

/// Measure `input` (see the crate docs).
pub fn analyze(input: &Input, config: &Config) -> Result<Report, Error> {
    analyze_with_progress(input, config, &mut |_, _| true)
}

/// [`analyze`], calling `progress(done, total)` as each of its `total` frames (the three modes
/// × `config.angles`) is rendered: a caller shows how far it is, and stops it ([`Error::Stopped`]) by
/// returning `false`. The report does not depend on the callback.
pub fn analyze_with_progress(
    input: &Input,
    config: &Config,
    progress: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Report, Error> {
    if config.angles < 2 {
        return Err(Error::TooFewAngles(config.angles));
    }
    if !(config.sweep_deg.is_finite() && config.sweep_deg > 0.0 && config.sweep_deg <= 360.0) {
        return Err(Error::BadSweep(config.sweep_deg));
    }
    let (scene, opts) = (&input.scene, &input.options);
    let mut warnings = Vec::new();
    let instances = scene
        .graph
        .instances(opts.max_instances)
        .map_err(|e| Error::Render {
            frame: 0,
            mode: "setup",
            source: e.into(),
        })?;
    let inst = *instances.first().ok_or(Error::NoInstance)?;
    if instances.len() > 1 {
        warnings.push(format!(
            "the scene draws {} instances; points are followed on the first ({})",
            instances.len(),
            scene.graph.nodes[inst.node].name
        ));
    }
    let mesh = &scene.meshes[inst.mesh];
    if let Some(inside) = scene.camera_inside(opts.max_instances) {
        warnings.push(inside.warning());
    }

    // What is followed, per vertex.
    let use_scalar = match config.quantity {
        Quantity::Scalar if mesh.scalars.is_empty() => return Err(Error::NoScalars),
        Quantity::Scalar => true,
        Quantity::GouraudLuminance => false,
        Quantity::Auto => !mesh.scalars.is_empty(),
    };
    // The renderer's Gouraud vertex colours; the camera roll changes neither V nor z0.
    let stage = VertexStage::new(scene, &inst, opts.clamp_vertex_colors);
    let vert_vals: Vec<f64> = (0..mesh.positions.len())
        .map(|v| {
            if use_scalar {
                mesh.scalars[v] as f64
            } else {
                luminance(stage.gouraud(v as u32)) as f64
            }
        })
        .collect();

    // The followed points.
    let points: Vec<(Vec3, usize)> = match &input.points {
        Some(ps) => ps
            .iter()
            .map(|&p| {
                face_of(mesh, p).map(|f| (p, f)).ok_or(Error::PointOffMesh {
                    x: p.x,
                    y: p.y,
                    z: p.z,
                })
            })
            .collect::<Result<_, _>>()?,
        None => {
            let polys: Vec<usize> = (0..mesh.face_count())
                .filter(|&f| mesh.face(f).len() > 3)
                .collect();
            let faces: Vec<usize> = if polys.is_empty() {
                warnings.push(
                    "the mesh has only triangles: scanline and triangulated drawing agree, and \
                     the points are triangle centroids"
                        .into(),
                );
                (0..mesh.face_count()).collect()
            } else {
                polys
            };
            let step = faces.len().div_ceil(MAX_DEFAULT_POINTS).max(1);
            if step > 1 {
                warnings.push(format!(
                    "following the centroids of {} of {} faces",
                    faces.len().div_ceil(step),
                    faces.len()
                ));
            }
            faces
                .iter()
                .step_by(step)
                .map(|&f| {
                    let face = mesh.face(f);
                    let c = face
                        .iter()
                        .map(|&v| mesh.positions[v as usize])
                        .sum::<Vec3>()
                        / face.len() as f32;
                    (c, f)
                })
                .collect()
        }
    };
    if !mesh.faces().any(|f| f.len() == 4) {
        warnings.push(
            "the mesh has no quads: both diagonal splits are the same fan, so they agree".into(),
        );
    }

    let k_frames = config.angles;
    let angles_deg: Vec<f64> = (0..k_frames)
        .map(|k| config.sweep_deg * k as f64 / k_frames as f64)
        .collect();
    let cyclic = config.sweep_deg == 360.0;
    let perspective = opts.interpolation == Interpolation::Perspective;
    let interp = opts.interpolation;
    let (w, h) = (scene.width, scene.height);
    let vp = Viewport {
        width: w,
        height: h,
    };
    let fwd = scene.camera.forward();

    // values[mode][point][frame], pixel likewise.
    let mut values = vec![vec![vec![f64::NAN; k_frames]; points.len()]; Mode::ALL.len()];
    let mut pixel = values.clone();
    let mut outside = 0usize;
    for (mi, &mode) in Mode::ALL.iter().enumerate() {
        // The mesh as drawn in this mode, and the face each drawn face comes from.
        let mut s = scene.clone();
        let mut s_opts = opts.with_shading(Shading::Gouraud);
        let source_face: Option<Vec<u32>> = match mode {
            Mode::Scanline => {
                s_opts.polygon_mode = PolygonMode::Scanline;
                None
            }
            Mode::Triangulated(d) => {
                let t = triangulate(mesh, Triangulation::QuadDiagonal(d));
                s.meshes[inst.mesh] = t.mesh;
                s_opts.polygon_mode = PolygonMode::Triangulate;
                Some(t.source_face)
            }
        };
        for (k, &deg) in angles_deg.iter().enumerate() {
            let mut cam = scene.camera;
            // Rolling the up vector right-handedly about the view direction turns the image
            // content counter-clockwise as the viewer sees it.
            cam.up = Quat::from_axis_angle(fwd, (deg as f32).to_radians()) * scene.camera.up;
            s.camera = cam;
            let out = render(&s, &s_opts).map_err(|source| Error::Render {
                frame: k,
                mode: mode.name(),
                source,
            })?;
            let (done, total) = (mi * k_frames + k + 1, Mode::ALL.len() * k_frames);
            if !progress(done, total) {
                return Err(Error::Stopped { done, total });
            }
            let clip_from_world = cam.clip_from_world(w, h);
            for (pi, &(p, f)) in points.iter().enumerate() {
                let face = mesh.face(f);
                let pw = vertex::world_position(&inst, p);
                let c = clip_from_world * pw.extend(1.0);
                if c.w.is_nan() || c.w <= 0.0 {
                    continue;
                }
                let qs = vp.to_screen(c);
                let q = DVec2::new(qs.x as f64, qs.y as f64);
                let clip: Vec<Vec4> = face
                    .iter()
                    .map(|&v| clip_from_world * stage.world(v).extend(1.0))
                    .collect();
                let local: Vec<f64> = face.iter().map(|&v| vert_vals[v as usize]).collect();
                match value_at(&clip, &local, mode, vp, interp, q) {
                    Some(v) => values[mi][pi][k] = v,
                    None => outside += 1,
                }
                // The pixel containing the point, if it shows the point's face.
                if q.x >= 0.0 && q.y >= 0.0 && q.x < w as f64 && q.y < h as f64 {
                    let i = out.fb.index(q.x as u32, q.y as u32);
                    let pid = out.fb.prim[i];
                    if pid != NO_PRIM {
                        let pr = &out.primitives[pid as usize];
                        // Faces are numbered per mesh: only the followed instance's count.
                        let src = match &source_face {
                            _ if pr.instance != 0 => None,
                            Some(sf) => sf.get(pr.face as usize).map(|&x| x as usize),
                            None => Some(pr.face as usize),
                        };
                        if src == Some(f) {
                            pixel[mi][pi][k] = if use_scalar {
                                out.fb.scalar[i] as f64
                            } else {
                                luminance(out.fb.color[i]) as f64
                            };
                        }
                    }
                }
            }
        }
    }
    if outside > 0 {
        warnings.push(format!(
            "{outside} point evaluations fell outside their face on screen (a non-convex face's \
             centroid, or a face seen edge-on) and were left out"
        ));
    }
    if values.iter().flatten().flatten().all(|v| !v.is_finite()) {
        return Err(Error::NothingVisible);
    }

    let mut point_reports = Vec::with_capacity(points.len());
    for (pi, &(p, f)) in points.iter().enumerate() {
        let tracks: Vec<Track> = (0..Mode::ALL.len())
            .map(|mi| track(values[mi][pi].clone(), pixel[mi][pi].clone(), cyclic))
            .collect();
        let split_disagreement = (0..k_frames)
            .map(|k| (values[1][pi][k] - values[2][pi][k]).abs())
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max);
        point_reports.push(PointReport {
            object: p.to_array(),
            face: f,
            tracks,
            split_disagreement,
        });
    }
    let fmax = |it: &mut dyn Iterator<Item = f64>| it.filter(|x| x.is_finite()).fold(0.0, f64::max);
    let modes: Vec<ModeReport> = Mode::ALL
        .iter()
        .enumerate()
        .map(|(mi, &mode)| {
            let tr = || point_reports.iter().map(move |p| &p.tracks[mi]);
            let pix: Vec<Track> = point_reports
                .iter()
                .map(|p| track(p.tracks[mi].pixel.clone(), Vec::new(), cyclic))
                .collect();
            ModeReport {
                mode: mode.name(),
                max_range: fmax(&mut tr().map(|t| t.range)),
                max_std: fmax(&mut tr().map(|t| t.std)),
                max_flicker: fmax(&mut tr().map(|t| t.flicker)),
                pixel_max_range: fmax(&mut pix.iter().map(|t| t.range)),
                pixel_max_flicker: fmax(&mut pix.iter().map(|t| t.flicker)),
                pixel_max_offset: fmax(
                    &mut tr()
                        .flat_map(|t| t.values.iter().zip(&t.pixel).map(|(a, b)| (a - b).abs())),
                ),
            }
        })
        .collect();
    Ok(Report {
        input: input.name.clone(),
        width: w,
        height: h,
        projection: match scene.camera.projection {
            Projection::Orthographic { height } => format!("orthographic (view height {height})"),
            Projection::Perspective { fovy } => {
                format!("perspective (fovy {:.1}°)", fovy.to_degrees())
            }
        },
        quantity: if use_scalar {
            "mesh scalars".into()
        } else {
            "Gouraud luminance (Rec. 709) of the vertex colours".into()
        },
        evaluation: format!(
            "analytic: the renderer's {} interpolation (scanline walk over the polygon, or \
             its triangles' weights; vertices snapped to 1/256 px) evaluated at the point's exact \
             screen position; `pixel` values are read from the pixel containing it",
            if perspective {
                "perspective-correct"
            } else {
                "affine"
            }
        ),
        angles_deg,
        max_range: fmax(&mut modes.iter().map(|m| m.max_range)),
        max_flicker: fmax(&mut modes.iter().map(|m| m.max_flicker)),
        split_disagreement: fmax(&mut point_reports.iter().map(|p| p.split_disagreement)),
        modes,
        points: point_reports,
        warnings,
    })
}
