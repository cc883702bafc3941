//! `shadelab advise`: the tessellation a UV sphere (or a cylinder) needs at a projected size,
//! shininess and viewing distance, from four closed forms, each verified by rendering at N/2, N
//! and 2N with the analyzers' own measurements.
//!
//! With r the projected radius in pixels and N the segments around the axis (angular step
//! Δθ = 2π/N):
//! - silhouette deviation r(1 − cos(π/N)) ≤ ε px ⇔ N ≥ π / acos(1 − ε/r) (docs/model.md §4;
//!   measured by analyze-silhouette on the sphere seen along its axis);
//! - Gouraud highlight loss 1 − cos^n(2δ) with δ = π/N (highlight midway between two equator
//!   vertices, light at the viewer) ≤ ε ⇔ N ≥ 2π / acos((1 − ε)^(1/n)) (measured by
//!   analyze-highlights on its designed scene);
//! - Mach band of a Gouraud slope jump: the jump of dI/dx at a vertex is ≈ |I''| Δθ / r per
//!   pixel (docs/model.md §4, I'' per radian; r converts to pixels at the view centre), and the
//!   difference-of-Gaussians model of analyze-mach-bands, `(1 + s) G_c − s G_s`, turns a slope
//!   kink Δs into a band of amplitude Δs |s σ_s − (1 + s) σ_c| / √(2π) (the kernel applied to
//!   a ramp x·H(x) at its kink). For Lambertian shading |I''| = I, so the band relative to the
//!   local intensity is κ Δθ / (r cos³ θ) at angle θ from the view axis, with
//!   κ = |s σ_s − (1 + s) σ_c| / √(2π) px; over the region within r/2 of the view centre
//!   (θ ≤ 30°) it is below the Weber fraction w (1 %: Foley & van Dam §13.1, intensities 1 %
//!   apart are just told apart) when N ≥ 2π κ / (r w cos³ 30°). The model treats each kink
//!   alone (no neighbouring kinks within the surround, no crossing of row and column kinks). Measured as the excess of the Gouraud render's perceived − actual
//!   over the Phong render's (which holds the curvature and silhouette terms) at the pixels of
//!   edge crossings within r/2 of the view centre;
//! - affine interpolation error: an attribute changing by ΔI along an edge whose ends' depths
//!   are in ratio ρ is off by at most ΔI (√ρ − 1)/(√ρ + 1) (docs/model.md §4); the prediction
//!   is the largest of these over the front-facing edges of the mesh under the perspective
//!   camera (Gouraud luminance of the vertex colours), and N is the smallest of a ladder of
//!   tessellations where it is ≤ 1/255; measured as the largest |affine − perspective|
//!   luminance of the Gouraud renders on pixels both draw with the same primitive.
//!
//! Invariant: every render is deterministic and single-threaded per scene; `threads` only runs
//! the checks side by side.

use anyhow::{Context, Result, bail};
use glam::Vec3;
use serde::Serialize;
use shadelab_core::{
    Camera, Interpolation, Light, Lighting, Material, NO_PRIM, Projection, RenderOptions, Scene,
    Shading, Specular, render,
};
use std::f64::consts::PI;

/// One 8-bit step: the affine criterion's threshold.
pub const EIGHT_BIT_STEP: f64 = 1.0 / 255.0;

/// Weber fraction: the relative Mach band the eye just notices (Foley & van Dam §13.1).
pub const WEBER_FRACTION: f64 = 0.01;

/// Tessellations tried for the affine criterion (no closed form for N; evaluated on the mesh).
pub const AFFINE_LADDER: [u32; 16] = [
    4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256, 384, 512, 768,
];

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
    /// The closed form's value at N.
    pub predicted: f64,
    /// The measured value at N.
    pub measured: f64,
    /// Whether the measured value is within the threshold.
    pub within: bool,
}

/// One criterion: its threshold, the N it asks for, and the checks at N/2, N and 2N.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Criterion {
    /// Key (`silhouette`, `highlight`, `mach_band`, `affine`).
    pub name: &'static str,
    /// What the value is.
    pub quantity: &'static str,
    /// The threshold.
    pub threshold: f64,
    /// N the prediction asks for.
    pub n_needed: u32,
    /// The formula used.
    pub formula: &'static str,
    /// Renders at N/2, N, 2N.
    pub checks: Vec<Check>,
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
}

fn rings_for(n: u32) -> u32 {
    analyze_highlights::sweep::rings_for(n)
}

fn sphere(n: u32) -> Result<shadelab_mesh::generate::Generated> {
    shadelab_mesh::generate::uv_sphere(n, rings_for(n)).map_err(anyhow::Error::msg)
}

/// Image side for a sphere of radius `r` px with a margin.
fn side(r: f64) -> u32 {
    ((2.0 * r).ceil() as u32 + 16) | 1
}

/// Orthographic view of the unit sphere from `dir` with radius `r` px.
fn ortho_scene(
    n: u32,
    r: f64,
    dir: Vec3,
    up: Vec3,
    material: Material,
    to_light: Vec3,
) -> Result<Scene> {
    let w = side(r);
    let camera = Camera::new(
        4.0 * dir,
        Vec3::ZERO,
        up,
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
    Ok(Scene::single(
        sphere(n)?.mesh,
        material,
        camera,
        lighting,
        w,
        w,
    ))
}

/// Segments of the checks around `n`: N/2 (if at least 3), N and 2N.
fn around(n: u32) -> Vec<u32> {
    let n = n.max(3);
    let mut v = vec![n / 2, n, 2 * n];
    v.retain(|&k| k >= 3);
    v
}

/// Largest N for which the renders stay affordable.
pub const MAX_N: u32 = 1024;

fn silhouette(req: &Request, r: f64) -> Result<Criterion> {
    let n_needed = analyze_silhouette::n_needed(r, req.eps_silhouette_px).min(MAX_N);
    let mut checks = Vec::new();
    for n in around(n_needed) {
        let scene = ortho_scene(n, r, Vec3::Y, Vec3::Z, Material::LAMBERT, Vec3::Y)?;
        let g = sphere(n)?;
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
        .with_context(|| format!("silhouette of {}", g.name))?;
        checks.push(Check {
            n,
            predicted: analyze_silhouette::closed_form(r, n),
            measured: rep.max_deviation_px,
            within: rep.max_deviation_px <= req.eps_silhouette_px,
        });
    }
    Ok(Criterion {
        name: "silhouette",
        quantity: "largest distance of the outline from the true circle (px)",
        threshold: req.eps_silhouette_px,
        n_needed,
        formula: "N >= pi / acos(1 - eps/r)",
        checks,
    })
}

fn highlight(req: &Request, r: f64) -> Result<Criterion> {
    let c = (1.0 - req.eps_highlight).powf(1.0 / req.shininess).acos();
    let n_needed = ((2.0 * PI / c).ceil() as u32).clamp(3, MAX_N);
    let size = side(r.min(200.0));
    let cfg = analyze_highlights::Config::DEFAULT;
    let mut checks = Vec::new();
    for n in around(n_needed) {
        let s = analyze_highlights::sweep::scene(
            analyze_highlights::sweep::Placement::EdgeMidpoint,
            n,
            req.shininess as f32,
            size,
        )?;
        let m = analyze_highlights::compare_scene(&s, &RenderOptions::DEFAULT, &cfg)?;
        let predicted =
            analyze_highlights::predicted_loss(Specular::Phong, PI / n as f64, req.shininess);
        checks.push(Check {
            n,
            predicted,
            measured: m.peak_loss,
            within: m.peak_loss <= req.eps_highlight,
        });
    }
    Ok(Criterion {
        name: "highlight",
        quantity: "relative loss of the Gouraud specular peak, 1 - G/P",
        threshold: req.eps_highlight,
        n_needed,
        formula: "N >= 2 pi / acos((1 - eps)^(1/n))",
        checks,
    })
}

/// cos θ at the edge of the region the Mach criterion is measured in (within r/2 of the view
/// centre: sin θ = ½). The slope jump relative to I = cos θ grows as Δθ / (r cos³ θ) (x = r sin θ,
/// d²I/dx² = −1/(r² cos³ θ), vertex spacing r cos θ Δθ), so the prediction takes that edge.
pub const MACH_REGION_COS: f64 = 0.866_025_403_784_438_6;

/// κ = |s σ_s − (1 + s) σ_c| / √(2π), pixels, of the default inhibition model at `ppd`.
pub fn mach_kappa_px(ppd: f64) -> f64 {
    let m = analyze_mach_bands::Inhibition::DEFAULT;
    let (sc, ss) = m.sigmas_px(ppd);
    (m.strength * ss - (1.0 + m.strength) * sc).abs() / (2.0 * PI).sqrt()
}

fn mach(req: &Request, r: f64) -> Result<Criterion> {
    let kappa = mach_kappa_px(req.ppd);
    let c3 = MACH_REGION_COS.powi(3);
    let n_needed = ((2.0 * PI * kappa / (r * c3 * WEBER_FRACTION)).ceil() as u32).clamp(3, MAX_N);
    let cfg = analyze_mach_bands::Config {
        ppd: req.ppd,
        ..analyze_mach_bands::Config::DEFAULT
    };
    let mut checks = Vec::new();
    for n in around(n_needed) {
        // Light at the viewer, Lambertian, seen from the equator: I = cos(angle from the view).
        let scene = ortho_scene(n, r, Vec3::Z, Vec3::Y, Material::LAMBERT, Vec3::Z)?;
        let g = analyze_mach_bands::analyze(
            &analyze_mach_bands::Input {
                scene: scene.clone(),
                options: RenderOptions::DEFAULT.with_shading(Shading::Gouraud),
            },
            &cfg,
        )?;
        // The smooth reference: Phong shading of the same mesh. Its perceived − actual holds
        // what the model does to the curvature and the silhouette; the excess of Gouraud's over
        // it is the band the slope jumps add.
        let p = analyze_mach_bands::analyze(
            &analyze_mach_bands::Input {
                scene: scene.clone(),
                options: RenderOptions::DEFAULT.with_shading(Shading::Phong),
            },
            &cfg,
        )?;
        let w = scene.width as usize;
        let c = scene.width as f64 / 2.0;
        let mut worst: f64 = 0.0;
        for x in &g.crossings {
            let (px, py) = match x.axis {
                analyze_mach_bands::Axis::Row => (x.position, x.line as f64 + 0.5),
                analyze_mach_bands::Axis::Column => (x.line as f64 + 0.5, x.position),
            };
            if ((px - c).powi(2) + (py - c).powi(2)).sqrt() > r / 2.0 {
                continue;
            }
            // The two pixels either side of the crossing.
            let (ix, iy) = (px.floor() as usize, py.floor() as usize);
            let around_px = match x.axis {
                analyze_mach_bands::Axis::Row => [iy * w + ix.saturating_sub(1), iy * w + ix],
                analyze_mach_bands::Axis::Column => [iy.saturating_sub(1) * w + ix, iy * w + ix],
            };
            for i in around_px {
                let signal = g.maps.signal.get(i).copied().unwrap_or(0.0) as f64;
                if signal > 0.05 {
                    let excess = (g.maps.band[i] - p.maps.band[i]).abs() as f64;
                    worst = worst.max(excess / signal);
                }
            }
        }
        let predicted = kappa * (2.0 * PI / n as f64) / (r * c3);
        checks.push(Check {
            n,
            predicted,
            measured: worst,
            within: worst <= WEBER_FRACTION,
        });
    }
    Ok(Criterion {
        name: "mach_band",
        quantity: "excess of Gouraud's perceived band over Phong's, relative to the intensity, at edges within r/2 of the centre",
        threshold: WEBER_FRACTION,
        n_needed,
        formula: "N >= 2 pi kappa / (r w cos^3 30deg), kappa = |s sigma_s - (1+s) sigma_c| / sqrt(2 pi)",
        checks,
    })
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

fn affine(req: &Request, r: f64) -> Result<Criterion> {
    let mut n_needed = *AFFINE_LADDER.last().expect("non-empty");
    for n in AFFINE_LADDER {
        if affine_bound(&perspective_scene(n, r, req.fovy_deg)?) <= EIGHT_BIT_STEP {
            n_needed = n;
            break;
        }
    }
    let mut checks = Vec::new();
    for n in around(n_needed) {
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
        checks.push(Check {
            n,
            predicted,
            measured: worst,
            within: worst <= EIGHT_BIT_STEP,
        });
    }
    Ok(Criterion {
        name: "affine",
        quantity: "largest |affine - perspective| Gouraud luminance",
        threshold: EIGHT_BIT_STEP,
        n_needed,
        formula: "max over edges of dI (sqrt(rho) - 1) / (sqrt(rho) + 1) <= 1/255",
        checks,
    })
}

/// Predict and verify every criterion (the four run side by side on `threads` workers).
pub fn advise(req: &Request, threads: usize) -> Result<Advice> {
    req.validate()?;
    let r = req.size_px / 2.0;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .context("starting worker threads")?;
    type Step = fn(&Request, f64) -> Result<Criterion>;
    let steps: [Step; 4] = [silhouette, highlight, mach, affine];
    let results: Vec<Result<Criterion>> = pool.install(|| {
        use rayon::prelude::*;
        steps.par_iter().map(|f| f(req, r)).collect()
    });
    let criteria = results.into_iter().collect::<Result<Vec<_>>>()?;
    let n = criteria.iter().map(|c| c.n_needed).max().unwrap_or(3);
    Ok(Advice {
        request: req.clone(),
        radius_px: r,
        n_recommended: n,
        mesh: format!("uv-sphere-{n}x{}", rings_for(n)),
        criteria,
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
    fn checks_are_at_half_the_n_and_double_it() {
        assert_eq!(around(45), vec![22, 45, 90]);
        assert_eq!(around(3), vec![3, 6]);
    }

    #[test]
    fn affine_bound_falls_as_the_tessellation_refines() {
        let coarse = affine_bound(&perspective_scene(8, 64.0, 40.0).unwrap());
        let fine = affine_bound(&perspective_scene(64, 64.0, 40.0).unwrap());
        assert!(fine < coarse, "{fine} vs {coarse}");
    }
}
