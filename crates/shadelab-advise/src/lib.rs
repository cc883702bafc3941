//! `shadelab advise`: the tessellation a UV sphere needs at a projected size, shininess and
//! viewing distance, one criterion per artifact, each predicted from the mesh and verified by
//! rendering at N/2, N, 2N and the recommended N, in the worst case the criterion names
//! (docs/model.md §4.8).
//!
//! With r the projected radius in pixels, N the segments around the axis and R = 2⌊(N + 2)/4⌋
//! the rings (an even count: a ring of vertices on the equator):
//! - **silhouette**: the worst outline deviation over every view, r(1 − d_min) px, with d_min the
//!   distance of the nearest face plane from the centre ([`worst`]: for N ≥ 8
//!   d_min = cos(Δθ/2)/√(1 + cos²(Δθ/2) tan²(Δφ/2)), ≈ cos²(π/N), about twice the
//!   r(1 − cos(π/N)) seen along the axis). Verified by analyze-silhouette from the view that lies
//!   in that face's plane, from the view along the axis and from [`SPREAD_VIEWS`] views spread
//!   over the sphere; the measured value is the largest over them.
//! - **highlight**: the worst Gouraud loss over where the highlight falls, 1 − cos^n(2δ) with
//!   cos δ = d_min (the highlight at the circumcentre of the nearest face, δ from its four
//!   corners; light at the viewer, specular term only, orthographic). Verified by
//!   analyze-highlights with the highlight there (the camera aimed so that the Phong peak is a
//!   pixel centre) and midway between two equator vertices (the old δ = π/N placement); the
//!   measured value is the larger.
//! - **mach_band**: the band Gouraud's slope jumps add to the smooth sphere's along the equator
//!   row, relative to the intensity, below the Weber fraction ([`equator`]: predicted by evaluating
//!   both interpolations from the mesh, measured on the rendered rows, worst over four turns of
//!   the view through a segment).
//! - **affine**: an attribute changing by ΔI along an edge whose ends' depths are in ratio ρ is
//!   off by at most ΔI (√ρ − 1)/(√ρ + 1) (docs/model.md §4); the prediction is the largest of
//!   these over the front-facing edges of the mesh under the perspective camera (Gouraud
//!   luminance of the vertex colours), and N is the smallest of a ladder of tessellations where
//!   it is ≤ 1/255; measured as the largest |affine − perspective| luminance of the Gouraud
//!   renders on pixels both draw with the same primitive.
//!
//! Every check records whether the measurement agrees with the prediction (within
//! [`AGREE_REL`] of it plus [`AGREE_ABS`]); a criterion whose prediction is not its worst case
//! shows as a disagreement, which the advice lists.
//!
//! The other generator families (icosphere, cylinder, cone, torus) are advised by
//! [`family::advise_family`], a mesh file's edges and regions to refine by
//! [`mesh::advise_mesh`].
//!
//! Invariant: every render is deterministic and single-threaded per scene; `threads` only runs
//! the checks side by side.

pub mod equator;
pub mod family;
pub mod mesh;
pub mod row;
pub mod worst;

use anyhow::{Context, Result, bail};
use glam::{DVec3, Vec3};
use serde::Serialize;
use shadelab_core::{
    Camera, Interpolation, Light, Lighting, Material, NO_PRIM, Projection, RenderOptions, Scene,
    Shading, Specular, render,
};

/// One 8-bit step: the affine criterion's threshold.
pub const EIGHT_BIT_STEP: f64 = 1.0 / 255.0;

/// Weber fraction: the relative Mach band the eye just notices (Foley & van Dam §13.1).
pub const WEBER_FRACTION: f64 = 0.01;

/// Tessellations tried for the affine criterion (no closed form for N; evaluated on the mesh).
pub const AFFINE_LADDER: [u32; 16] = [
    4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256, 384, 512, 768,
];

/// A prediction agrees with its measurement when they differ by at most this fraction of the
/// prediction plus [`AGREE_ABS`] (the bound every criterion is held to).
pub const AGREE_REL: f64 = 0.1;

/// The absolute part of the agreement bound (a quarter of an 8-bit step: measurements of a few
/// 1e-4 are at the resolution of the renders).
pub const AGREE_ABS: f64 = 1e-4;

/// Views spread over the sphere (golden-angle spiral) from which the silhouette is also
/// measured, besides the worst view and the view along the axis.
pub const SPREAD_VIEWS: usize = 12;

/// What to advise on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Request {
    /// Projected diameter of the sphere, pixels.
    pub size_px: f64,
    /// Specular exponent n.
    pub shininess: f64,
    /// Viewing distance in pixels per degree of visual angle.
    pub ppd: f64,
    /// Silhouette tolerance ε, pixels.
    pub eps_silhouette_px: f64,
    /// Highlight loss tolerance ε (relative).
    pub eps_highlight: f64,
    /// Vertical field of view of the perspective camera for the affine check, degrees.
    pub fovy_deg: f64,
}

impl Request {
    /// Check every number, naming the flag.
    pub fn validate(&self) -> Result<()> {
        let pos = |flag: &str, v: f64| -> Result<()> {
            if !(v.is_finite() && v > 0.0) {
                bail!("{flag} must be a positive number, got {v}");
            }
            Ok(())
        };
        pos("--size", self.size_px)?;
        pos("--shininess", self.shininess)?;
        pos("--ppd", self.ppd)?;
        pos("--eps-px", self.eps_silhouette_px)?;
        if !(self.size_px >= 16.0 && self.size_px <= 2048.0) {
            bail!(
                "--size must be between 16 and 2048 pixels, got {}",
                self.size_px
            );
        }
        if !(self.eps_highlight > 0.0 && self.eps_highlight < 1.0) {
            bail!(
                "--eps-highlight must be in (0, 1), got {}",
                self.eps_highlight
            );
        }
        if self.eps_silhouette_px >= self.size_px / 2.0 {
            bail!(
                "--eps-px {} must be smaller than the projected radius {}",
                self.eps_silhouette_px,
                self.size_px / 2.0
            );
        }
        if !(self.fovy_deg > 1.0 && self.fovy_deg < 150.0) {
            bail!("--fovy-deg must be in (1, 150), got {}", self.fovy_deg);
        }
        Ok(())
    }
}

/// A criterion checked at one tessellation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Check {
    /// Segments N.
    pub n: u32,
    /// The prediction's value at N (its worst case).
    pub predicted: f64,
    /// The measured value at N: the largest over the views or placements rendered.
    pub measured: f64,
    /// Whether the measured value is within the threshold.
    pub within: bool,
    /// Whether the measurement agrees with the prediction (within [`AGREE_REL`] of it plus
    /// [`AGREE_ABS`]).
    pub agrees: bool,
    /// How many views or placements were rendered for the measurement.
    pub renders: usize,
}

impl Check {
    pub(crate) fn new(
        n: u32,
        predicted: f64,
        measured: f64,
        threshold: f64,
        renders: usize,
    ) -> Self {
        Self {
            n,
            predicted,
            measured,
            within: measured <= threshold,
            agrees: agrees(predicted, measured),
            renders,
        }
    }
}

/// Whether `measured` agrees with `predicted`: within [`AGREE_REL`] of it plus [`AGREE_ABS`].
pub(crate) fn agrees(predicted: f64, measured: f64) -> bool {
    (measured - predicted).abs() <= AGREE_REL * predicted.abs() + AGREE_ABS
}

impl AsRef<Check> for Check {
    fn as_ref(&self) -> &Check {
        self
    }
}

/// One criterion: its threshold, the count it asks for, and its checks: [`Check`]s in the
/// sphere's advice, [`family::FamilyCheck`]s (a check with the mesh rendered and each view's
/// value) in a family's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Criterion<C = Check> {
    /// Key (`silhouette`, `highlight`, `mach_band`, `affine`; a family's also
    /// `silhouette_tube`, `silhouette_side`, `mach_band_tube`).
    pub name: &'static str,
    /// Which count a family's criterion sets (`K`, `N`, `S`, `R`, or `S=R`); `None` (and absent
    /// from the JSON) in the sphere's advice, whose criteria all set N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub count: Option<&'static str>,
    /// What the value is.
    pub quantity: &'static str,
    /// The threshold.
    pub threshold: f64,
    /// The count the prediction asks for.
    pub n_needed: u32,
    /// The formula used.
    pub formula: &'static str,
    /// Where the formula holds and where the verification puts the worst case.
    pub conditions: &'static str,
    /// The sphere's: renders at N/2 (if at least 3), N, 2N and the recommended N, in increasing
    /// N; a family's: renders around the needed count and at the recommended tessellation.
    pub checks: Vec<C>,
}

/// Whether every criterion's check at the recommended tessellation (the one `recommended`
/// picks) is within its threshold, and every check whose measurement disagrees with its
/// prediction, as `criterion at LABEL` with `label` naming the check's tessellation.
pub(crate) fn verdict<C: AsRef<Check>>(
    criteria: &[Criterion<C>],
    recommended: impl Fn(&C) -> bool,
    label: impl Fn(&C) -> String,
) -> (bool, Vec<String>) {
    let verified = criteria.iter().all(|c| {
        c.checks
            .iter()
            .find(|k| recommended(k))
            .is_some_and(|k| k.as_ref().within)
    });
    let disagreements = criteria
        .iter()
        .flat_map(|c| {
            c.checks
                .iter()
                .filter(|k| !k.as_ref().agrees)
                .map(|k| format!("{} at {}", c.name, label(k)))
        })
        .collect();
    (verified, disagreements)
}

/// The advice.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Advice {
    /// The request.
    pub request: Request,
    /// Projected radius r, pixels.
    pub radius_px: f64,
    /// Largest N over the criteria: the tessellation to use.
    pub n_recommended: u32,
    /// Name of the mesh to use (`uv-sphere-NxR`).
    pub mesh: String,
    /// Per criterion.
    pub criteria: Vec<Criterion>,
    /// Whether every criterion's measurement at the recommended N is within its threshold.
    pub verified: bool,
    /// Every check whose measurement disagrees with its prediction, as `criterion at N`.
    pub disagreements: Vec<String>,
}

fn rings_for(n: u32) -> u32 {
    worst::rings_for(n)
}

fn sphere(n: u32) -> Result<shadelab_mesh::generate::Generated> {
    shadelab_mesh::generate::uv_sphere(n, rings_for(n)).map_err(anyhow::Error::msg)
}

/// Image side for a sphere of radius `r` px with a margin (odd: the centre is a pixel centre).
fn side(r: f64) -> u32 {
    ((2.0 * r).ceil() as u32 + 16) | 1
}

/// An up vector not parallel to `dir`.
fn up_for(dir: Vec3) -> Vec3 {
    if dir.y.abs() > 0.9 { Vec3::Z } else { Vec3::Y }
}

/// Orthographic view of the unit sphere `mesh` from `dir`, aimed at `target`, with radius `r` px.
fn ortho_scene(
    mesh: shadelab_core::Mesh,
    r: f64,
    dir: Vec3,
    target: Vec3,
    material: Material,
    to_light: Vec3,
) -> Result<Scene> {
    let w = side(r);
    let camera = Camera::new(
        target + 4.0 * dir,
        target,
        up_for(dir),
        Projection::Orthographic {
            height: (w as f64 / r) as f32,
        },
        1.0,
        7.0,
    )?;
    let lighting = Lighting {
        ambient: Vec3::ZERO,
        lights: vec![Light::directional(to_light, Vec3::ONE).context("light direction")?],
        specular: Specular::Phong,
        depth_cue: None,
    };
    Ok(Scene::single(mesh, material, camera, lighting, w, w))
}

/// Segments of the checks: N/2 (if at least 3), N, 2N and `also`, sorted, without repeats.
fn around(n: u32, also: u32) -> Vec<u32> {
    let n = n.max(3);
    let mut v = vec![n / 2, n, 2 * n, also];
    v.retain(|&k| k >= 3);
    v.sort_unstable();
    v.dedup();
    v
}

/// Largest N for which the renders stay affordable.
pub const MAX_N: u32 = 1024;

/// The smallest N in [3, [`MAX_N`]] with `value(N) ≤ eps` for every N' from N to 2N (so that
/// a tessellation a little finer than the advice is not worse), or [`MAX_N`].
fn smallest_n(eps: f64, value: impl Fn(u32) -> f64) -> u32 {
    let mut cache = std::collections::HashMap::new();
    let mut v = |n: u32| *cache.entry(n).or_insert_with(|| value(n));
    'n: for n in 3..=MAX_N {
        for k in n..=(2 * n).min(MAX_N) {
            if v(k) > eps {
                continue 'n;
            }
        }
        return n;
    }
    MAX_N
}

/// d_min of `uv-sphere-N×R`: the closed form for N ≥ [`worst::CLOSED_FORM_MIN_N`], the mesh's own
/// nearest face plane below.
pub fn nearest_plane_cos(n: u32) -> Result<f64> {
    if n >= worst::CLOSED_FORM_MIN_N {
        Ok(worst::closed_form_cos(n))
    } else {
        Ok(worst::nearest_face(&sphere(n)?.mesh).2)
    }
}

/// Worst silhouette deviation over every view, r(1 − d_min) px.
pub fn silhouette_prediction(r: f64, n: u32) -> Result<f64> {
    Ok(r * (1.0 - nearest_plane_cos(n)?))
}

/// Worst Gouraud highlight loss over every placement, 1 − cos^n(2 acos d_min).
pub fn highlight_prediction(shininess: f64, n: u32) -> Result<f64> {
    let delta = nearest_plane_cos(n)?.clamp(-1.0, 1.0).acos();
    Ok(analyze_highlights::predicted_loss(
        Specular::Phong,
        delta,
        shininess,
    ))
}

fn silhouette_needed(req: &Request, r: f64) -> u32 {
    smallest_n(req.eps_silhouette_px, |n| {
        silhouette_prediction(r, n).unwrap_or(f64::INFINITY)
    })
}

/// The silhouette of `uv-sphere-N` from the worst view, the view along the axis and the views
/// spread over the sphere; the largest deviation measured.
fn silhouette_check(req: &Request, r: f64, n: u32) -> Result<Check> {
    let g = sphere(n)?;
    let (_, normal, _) = worst::nearest_face(&g.mesh);
    // A view in the nearest face's plane: the outline then runs along that plane.
    let in_plane = normal.cross(DVec3::Y).normalize_or(DVec3::X);
    let mut views = vec![in_plane, DVec3::Y];
    views.extend(worst::spread_directions(SPREAD_VIEWS));
    let mut worst_px: f64 = 0.0;
    for v in &views {
        let dir = v.as_vec3();
        let scene = ortho_scene(g.mesh.clone(), r, dir, Vec3::ZERO, Material::LAMBERT, dir)?;
        let rep = analyze_silhouette::analyze(
            &analyze_silhouette::Input {
                name: g.name.clone(),
                scene,
                options: RenderOptions::DEFAULT,
                surface: g.surface,
                reference: None,
            },
            &analyze_silhouette::Config::single(),
        )
        .with_context(|| format!("silhouette of {} from {v}", g.name))?;
        worst_px = worst_px.max(rep.max_deviation_px);
    }
    Ok(Check::new(
        n,
        silhouette_prediction(r, n)?,
        worst_px,
        req.eps_silhouette_px,
        views.len(),
    ))
}

fn highlight_needed(req: &Request, _r: f64) -> u32 {
    smallest_n(req.eps_highlight, |n| {
        highlight_prediction(req.shininess, n).unwrap_or(f64::INFINITY)
    })
}

/// Where on `face` the screen-linear mix of its vertex normals points along `v` (the Phong
/// peak when the light is at the viewer), searched over the face's fan triangles; the centroid if
/// none holds it.
fn phong_peak_point(mesh: &shadelab_core::Mesh, face: &[u32], v: DVec3) -> Vec3 {
    let p = |i: u32| mesh.positions[i as usize].as_dvec3();
    let nn = |i: u32| mesh.normals[i as usize].as_dvec3();
    let e1 = v.any_orthonormal_vector();
    let e2 = v.cross(e1);
    for k in 1..face.len() - 1 {
        let (a, b, c) = (face[0], face[k], face[k + 1]);
        let (n0, d1, d2) = (nn(a), nn(b) - nn(a), nn(c) - nn(a));
        // (n0 + w1 d1 + w2 d2) · e = 0 for e = e1, e2.
        let (m11, m12, m21, m22) = (d1.dot(e1), d2.dot(e1), d1.dot(e2), d2.dot(e2));
        let det = m11 * m22 - m12 * m21;
        if det.abs() < 1e-18 {
            continue;
        }
        let (r1, r2) = (-n0.dot(e1), -n0.dot(e2));
        let w1 = (r1 * m22 - m12 * r2) / det;
        let w2 = (m11 * r2 - m21 * r1) / det;
        const SLACK: f64 = 1e-9;
        if w1 >= -SLACK && w2 >= -SLACK && w1 + w2 <= 1.0 + SLACK {
            return (p(a) + w1 * (p(b) - p(a)) + w2 * (p(c) - p(a))).as_vec3();
        }
    }
    (face.iter().map(|&i| p(i)).sum::<DVec3>() / face.len() as f64).as_vec3()
}

/// The Gouraud highlight loss of `uv-sphere-N` with the highlight at the circumcentre of the
/// nearest face and midway between two equator vertices; the larger.
fn highlight_check(req: &Request, r: f64, n: u32) -> Result<Check> {
    let g = sphere(n)?;
    let (f, normal, _) = worst::nearest_face(&g.mesh);
    let face: Vec<u32> = g.mesh.faces().nth(f).expect("face index").to_vec();
    let centre = phong_peak_point(&g.mesh, &face, normal);
    let material = Material {
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::ONE,
        od: Vec3::ONE,
        n: req.shininess as f32,
    };
    let cfg = analyze_highlights::Config {
        component: analyze_highlights::Component::Specular,
        ..analyze_highlights::Config::DEFAULT
    };
    let r_img = r.min(200.0);
    let dir = normal.as_vec3();
    let at_centre = ortho_scene(g.mesh.clone(), r_img, dir, centre, material, dir)?;
    let m1 = analyze_highlights::compare_scene(&at_centre, &RenderOptions::DEFAULT, &cfg)?;
    let midpoint = analyze_highlights::sweep::scene(
        analyze_highlights::sweep::Placement::EdgeMidpoint,
        n,
        req.shininess as f32,
        side(r_img),
    )?;
    let m2 = analyze_highlights::compare_scene(&midpoint, &RenderOptions::DEFAULT, &cfg)?;
    Ok(Check::new(
        n,
        highlight_prediction(req.shininess, n)?,
        m1.peak_loss.max(m2.peak_loss),
        req.eps_highlight,
        2,
    ))
}

/// The view directions of the Mach-band criterion: in the equatorial plane, at longitude 90°
/// turned by each of [`equator::TURNS`] of a segment.
fn mach_views(n: u32) -> Vec<Vec3> {
    equator::TURNS
        .iter()
        .map(|t| {
            let a = std::f64::consts::FRAC_PI_2 + t * std::f64::consts::TAU / n as f64;
            Vec3::new(a.cos() as f32, 0.0, a.sin() as f32)
        })
        .collect()
}

fn mach_scene(mesh: shadelab_core::Mesh, r: f64, dir: Vec3) -> Result<Scene> {
    ortho_scene(mesh, r, dir, Vec3::ZERO, Material::LAMBERT, dir)
}

/// The Mach-band criterion predicted from the mesh: the worst over the turns of the view.
pub fn mach_prediction(req: &Request, r: f64, n: u32) -> Result<f64> {
    let g = sphere(n)?;
    let model = analyze_mach_bands::Inhibition::DEFAULT;
    let mut worst: f64 = 0.0;
    for dir in mach_views(n) {
        let s = mach_scene(g.mesh.clone(), r, dir)?;
        let gr = equator::predict_row(&s.meshes[0], &s.camera, dir, s.width);
        worst = worst.max(equator::relative_excess(&gr, r, &model, req.ppd));
    }
    Ok(worst)
}

fn mach_needed(req: &Request, r: f64) -> u32 {
    smallest_n(WEBER_FRACTION, |n| {
        mach_prediction(req, r, n).unwrap_or(f64::INFINITY)
    })
}

fn mach_check(req: &Request, r: f64, n: u32) -> Result<Check> {
    let g = sphere(n)?;
    let model = analyze_mach_bands::Inhibition::DEFAULT;
    let mut worst: f64 = 0.0;
    let views = mach_views(n);
    for &dir in &views {
        let s = mach_scene(g.mesh.clone(), r, dir)?;
        let w = s.width as usize;
        let out = render(&s, &RenderOptions::DEFAULT.with_shading(Shading::Gouraud))?;
        let y = (s.height as usize - 1) / 2;
        let gr: Vec<f64> = (0..w)
            .map(|x| shadelab_core::buffers::luminance(out.fb.color[y * w + x]) as f64)
            .collect();
        worst = worst.max(equator::relative_excess(&gr, r, &model, req.ppd));
    }
    Ok(Check::new(
        n,
        mach_prediction(req, r, n)?,
        worst,
        WEBER_FRACTION,
        views.len(),
    ))
}

/// The perspective scene of the affine check: the sphere with a projected diameter of about
/// `2r` px through a camera of `fovy_deg`, plastic, light from the upper left.
fn perspective_scene(n: u32, r: f64, fovy_deg: f64) -> Result<Scene> {
    let view = shadelab_scene::input::ViewSpec {
        width: side(r),
        height: side(r),
        fovy_deg: Some(fovy_deg as f32),
        fill: (2.0 * r / side(r) as f64) as f32,
        shading: Shading::Gouraud,
        ..shadelab_scene::input::ViewSpec::DEFAULT
    };
    shadelab_scene::input::scene_for_mesh(sphere(n)?.mesh, &view).map_err(anyhow::Error::msg)
}

/// Largest ΔI (√ρ − 1)/(√ρ + 1) over every pair of vertices of every face turned toward the
/// camera (edges and the diagonals a triangulation may draw; docs/model.md §4), with ΔI the
/// difference of the Gouraud vertex luminances (clamped as the renderer clamps).
pub fn affine_bound(scene: &Scene) -> f64 {
    let mesh = &scene.meshes[0];
    let m = &scene.materials[0];
    let cam = &scene.camera;
    let vertex = |i: usize| -> (f64, f64) {
        let p = mesh.positions[i];
        let n = mesh
            .normals
            .get(i)
            .copied()
            .unwrap_or(p)
            .normalize_or_zero();
        let c = scene
            .lighting
            .shade(m, p, n, cam.to_viewer(p), cam.eye_depth(p))
            .clamp(Vec3::ZERO, Vec3::ONE);
        (
            shadelab_core::buffers::luminance(c) as f64,
            cam.eye_depth(p) as f64,
        )
    };
    let mut worst: f64 = 0.0;
    for (f, face) in mesh.faces().enumerate() {
        let centroid = face
            .iter()
            .map(|&i| mesh.positions[i as usize])
            .sum::<Vec3>()
            / face.len() as f32;
        if mesh
            .face_normal_unnormalized(f)
            .dot(cam.to_viewer(centroid))
            <= 0.0
        {
            continue;
        }
        for a in 0..face.len() {
            for b in a + 1..face.len() {
                let ((ia, za), (ib, zb)) = (vertex(face[a] as usize), vertex(face[b] as usize));
                if za > 0.0 && zb > 0.0 {
                    let rho = za.max(zb) / za.min(zb);
                    let s = rho.sqrt();
                    worst = worst.max((ib - ia).abs() * (s - 1.0) / (s + 1.0));
                }
            }
        }
    }
    worst
}

fn affine_needed(req: &Request, r: f64) -> Result<u32> {
    for n in AFFINE_LADDER {
        if affine_bound(&perspective_scene(n, r, req.fovy_deg)?) <= EIGHT_BIT_STEP {
            return Ok(n);
        }
    }
    Ok(*AFFINE_LADDER.last().expect("non-empty"))
}

fn affine_check(req: &Request, r: f64, n: u32) -> Result<Check> {
    let s = perspective_scene(n, r, req.fovy_deg)?;
    let predicted = affine_bound(&s);
    let perspective = RenderOptions::DEFAULT.with_shading(Shading::Gouraud);
    let affine = RenderOptions {
        interpolation: Interpolation::Affine,
        ..perspective
    };
    let (p, q) = (render(&s, &perspective)?, render(&s, &affine)?);
    let mut worst: f64 = 0.0;
    for i in 0..p.fb.prim.len() {
        if p.fb.prim[i] != NO_PRIM && p.fb.prim[i] == q.fb.prim[i] {
            let d = shadelab_core::buffers::luminance(p.fb.color[i])
                - shadelab_core::buffers::luminance(q.fb.color[i]);
            worst = worst.max(d.abs() as f64);
        }
    }
    Ok(Check::new(n, predicted, worst, EIGHT_BIT_STEP, 2))
}

/// The fixed description of each criterion.
struct Spec {
    name: &'static str,
    quantity: &'static str,
    formula: &'static str,
    conditions: &'static str,
}

const SPECS: [Spec; 4] = [
    Spec {
        name: "silhouette",
        quantity: "largest distance of the outline from the true circle over the views (px)",
        formula: "r (1 - d_min), d_min = cos(dth/2) / sqrt(1 + cos^2(dth/2) tan^2(dph/2)) ~ cos^2(pi/N)",
        conditions: "orthographic; worst over every view (the view in the plane of an equator quad); measured from that view, along the axis and from 12 views spread over the sphere",
    },
    Spec {
        name: "highlight",
        quantity: "relative loss of the Gouraud specular peak, 1 - G/P, worst placement",
        formula: "1 - cos^n(2 delta), cos delta = d_min (highlight at an equator quad's circumcentre)",
        conditions: "light at the viewer, specular term only, orthographic; measured with the highlight at the quad's circumcentre and midway between two equator vertices",
    },
    Spec {
        name: "mach_band",
        quantity: "band Gouraud's slope jumps add to the smooth sphere's along the equator row, relative to the intensity, within r/2 of the centre",
        formula: "max |(P(G) - G) - (P(S) - S)| / G, G Gouraud evaluated from the mesh, S = sqrt(1 - u^2) the exact sphere, P the 1-D difference of Gaussians",
        conditions: "Lambertian, light at the viewer, orthographic view from the equatorial plane, 1-D across the meridian edges; worst over 4 turns of the view through a segment",
    },
    Spec {
        name: "affine",
        quantity: "largest |affine - perspective| Gouraud luminance",
        formula: "max over edges of dI (sqrt(rho) - 1) / (sqrt(rho) + 1) <= 1/255",
        conditions: "perspective camera of --fovy-deg, plastic lit from the upper left; an upper bound (the measurement may fall below it)",
    },
];

/// Predict every criterion, then verify each at N/2, N, 2N and the recommended N (the checks
/// run side by side on `threads` workers).
pub fn advise(req: &Request, threads: usize) -> Result<Advice> {
    req.validate()?;
    let r = req.size_px / 2.0;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .context("starting worker threads")?;
    use rayon::prelude::*;
    let needed: Vec<u32> = pool.install(|| {
        (0..4usize)
            .into_par_iter()
            .map(|i| match i {
                0 => Ok(silhouette_needed(req, r)),
                1 => Ok(highlight_needed(req, r)),
                2 => Ok(mach_needed(req, r)),
                _ => affine_needed(req, r),
            })
            .collect::<Result<Vec<u32>>>()
    })?;
    let n_rec = needed.iter().copied().max().unwrap_or(3);
    let jobs: Vec<(usize, u32)> = needed
        .iter()
        .enumerate()
        .flat_map(|(i, &n)| around(n, n_rec).into_iter().map(move |k| (i, k)))
        .collect();
    let checks: Vec<Check> = pool.install(|| {
        jobs.par_iter()
            .map(|&(i, n)| match i {
                0 => silhouette_check(req, r, n),
                1 => highlight_check(req, r, n),
                2 => mach_check(req, r, n),
                _ => affine_check(req, r, n),
            })
            .collect::<Result<Vec<Check>>>()
    })?;
    let mut criteria: Vec<Criterion> = SPECS
        .iter()
        .zip(&needed)
        .map(|(s, &n)| Criterion {
            name: s.name,
            count: None,
            quantity: s.quantity,
            threshold: match s.name {
                "silhouette" => req.eps_silhouette_px,
                "highlight" => req.eps_highlight,
                "mach_band" => WEBER_FRACTION,
                _ => EIGHT_BIT_STEP,
            },
            n_needed: n,
            formula: s.formula,
            conditions: s.conditions,
            checks: Vec::new(),
        })
        .collect();
    for (&(i, _), c) in jobs.iter().zip(checks) {
        criteria[i].checks.push(c);
    }
    let (verified, disagreements) =
        verdict(&criteria, |k| k.n == n_rec, |k| format!("N = {}", k.n));
    Ok(Advice {
        request: req.clone(),
        radius_px: r,
        n_recommended: n_rec,
        mesh: format!("uv-sphere-{n_rec}x{}", rings_for(n_rec)),
        criteria,
        verified,
        disagreements,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request() -> Request {
        Request {
            size_px: 256.0,
            shininess: 32.0,
            ppd: 60.0,
            eps_silhouette_px: 0.5,
            eps_highlight: 0.05,
            fovy_deg: 40.0,
        }
    }

    #[test]
    fn validate_names_the_bad_flag() {
        assert!(request().validate().is_ok());
        let bad = Request {
            size_px: 8.0,
            ..request()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("--size"));
        let bad = Request {
            eps_silhouette_px: 200.0,
            ..request()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("--eps-px"));
    }

    #[test]
    fn checks_are_at_half_the_n_double_it_and_the_recommended_n() {
        assert_eq!(around(45, 45), vec![22, 45, 90]);
        assert_eq!(around(3, 10), vec![3, 6, 10]);
        assert_eq!(around(36, 139), vec![18, 36, 72, 139]);
    }

    #[test]
    fn silhouette_worst_view_deviates_twice_the_axial_sagitta() {
        // N = 36 at r = 128 px: the view along the axis shows r(1 − cos(π/N)) = 0.487 px, the
        // worst view about twice that; the verification must find the worst one.
        let req = request();
        let k = silhouette_check(&req, 128.0, 36).unwrap();
        let axial = analyze_silhouette::closed_form(128.0, 36);
        assert!(k.measured > 1.9 * axial, "{k:?} vs axial {axial}");
        assert!(k.agrees && !k.within, "{k:?}");
    }

    #[test]
    fn highlight_worst_placement_loses_more_than_the_edge_midpoint() {
        let req = Request {
            shininess: 50.0,
            ..request()
        };
        let k = highlight_check(&req, 128.0, 139).unwrap();
        let midpoint =
            analyze_highlights::predicted_loss(Specular::Phong, std::f64::consts::PI / 139.0, 50.0);
        assert!(k.measured > 1.8 * midpoint, "{k:?} vs midpoint {midpoint}");
        assert!(k.agrees, "{k:?}");
    }

    #[test]
    fn mach_prediction_agrees_with_its_renders() {
        let req = request();
        for n in [4u32, 6, 12] {
            let k = mach_check(&req, 64.0, n).unwrap();
            assert!(k.agrees, "{k:?}");
            assert!(k.predicted > 0.0);
        }
    }

    #[test]
    fn smallest_n_needs_the_whole_octave_below_the_threshold() {
        // Values dip below the threshold at N = 5 and rise above it at N = 7: 5 is not taken.
        let v = |n: u32| if n == 5 || n >= 8 { 0.0 } else { 1.0 };
        assert_eq!(smallest_n(0.5, v), 8);
    }

    #[test]
    fn affine_bound_falls_as_the_tessellation_refines() {
        let coarse = affine_bound(&perspective_scene(8, 64.0, 40.0).unwrap());
        let fine = affine_bound(&perspective_scene(64, 64.0, 40.0).unwrap());
        assert!(fine < coarse, "{fine} vs {coarse}");
    }
}
