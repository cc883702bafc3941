//! Designed scenes where the closed form is exact, swept over tessellation N and shininess n.
//!
//! Geometry: the UV sphere `uv-sphere-N×R` (N longitudes, R rings, R even so that a ring of
//! vertices lies on the equator; R ≈ N/2), seen by an orthographic camera from the direction V
//! in the equatorial plane, lit by one directional light from the same direction (L = V, so the
//! Phong term is R·V = cos 2α for a normal α from V in any direction: see [`crate::predict`]),
//! Phong reflection, k_s = 1, no diffuse or ambient term. The image is odd-sized so that the
//! sphere's centre, and with it the point whose normal is V, falls on a pixel centre.
//!
//! - [`Placement::EdgeMidpoint`]: V at longitude π/N, halfway between equator vertices 0 and 1.
//!   The interpolated normal at the chord's midpoint is their normalised sum, which is V: the
//!   Phong peak is k_s at the centre pixel. The nearest vertex normals are δ = π/N away (the
//!   next ring is farther), so Gouraud's peak is cos^n(2π/N): predicted loss 1 − cos^n(2π/N).
//! - [`Placement::Vertex`]: V along the normal of equator vertex 0: both peaks are k_s, the
//!   predicted loss is 0.
//!
//! Invariant: every point of a sweep is an independent render pair; the order of points is
//! placements × N × n as given.

use crate::{Comparison, Component, Config, Error, compare_scene, predicted_loss};
use glam::Vec3;
use serde::Serialize;
use shadelab_core::{
    Camera, Light, Lighting, Material, Projection, RenderOptions, Scene, Specular,
};
use shadelab_mesh::generate::uv_sphere;
use std::f64::consts::PI;

/// Predictions below this are too small for a relative comparison (the smallest prediction the sweep's accuracy is stated for).
pub const MIN_PREDICTION: f64 = 0.02;

/// Where the highlight centre is placed relative to the mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// Midway between two adjacent equator vertices.
    EdgeMidpoint,
    /// On an equator vertex.
    Vertex,
}

/// A sweep over tessellation and shininess.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sweep {
    /// Sphere longitudes N (at least 3).
    pub segments: Vec<u32>,
    /// Specular exponents n (positive, finite).
    pub shininess: Vec<f32>,
    /// Highlight placements.
    pub placements: Vec<Placement>,
    /// Image width and height (odd, at least 33).
    pub size: u32,
}

impl Sweep {
    /// N = 8 … 128, n = 10 … 200, both placements, 201² pixels (the sphere's radius is 80 px).
    pub fn standard() -> Self {
        Self {
            segments: vec![8, 12, 16, 24, 32, 48, 64, 96, 128],
            shininess: vec![10.0, 20.0, 50.0, 100.0, 200.0],
            placements: vec![Placement::EdgeMidpoint, Placement::Vertex],
            size: 201,
        }
    }

    /// Check every parameter, naming the bad one.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |m: String| Err(Error::Config(m));
        if self.segments.is_empty() || self.shininess.is_empty() || self.placements.is_empty() {
            return bad("sweep needs at least one N, one shininess and one placement".into());
        }
        if let Some(&n) = self.segments.iter().find(|&&n| n < 3) {
            return bad(format!(
                "sweep tessellation N must be at least 3 (a sphere needs 3 longitudes), got {n}"
            ));
        }
        if let Some(&n) = self.segments.iter().find(|&&n| n > MAX_SEGMENTS) {
            return bad(format!(
                "sweep tessellation N must be at most {MAX_SEGMENTS}, got {n}"
            ));
        }
        if let Some(&n) = self
            .shininess
            .iter()
            .find(|n| !(n.is_finite() && **n > 0.0))
        {
            return bad(format!(
                "sweep shininess must be positive and finite, got {n}"
            ));
        }
        if self.size < 33 || self.size.is_multiple_of(2) || self.size > 4095 {
            return bad(format!(
                "sweep image size must be odd and in [33, 4095] (so the highlight centre is a \
                 pixel centre), got {}",
                self.size
            ));
        }
        Ok(())
    }
}

/// Largest sweep tessellation (N × N/2 faces stay below a million).
pub const MAX_SEGMENTS: u32 = 1024;

/// One measured point of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Where the highlight is.
    pub placement: Placement,
    /// Sphere longitudes N.
    pub segments: u32,
    /// Sphere rings.
    pub rings: u32,
    /// Specular exponent n.
    pub shininess: f64,
    /// δ by design (π/N or 0), degrees.
    pub delta_design_deg: f64,
    /// δ measured on the mesh: nearest vertex normal to the mirror normal, degrees.
    pub delta_deg: f64,
    /// Closed form 1 − cos^n(2δ) at the measured δ.
    pub predicted_loss: f64,
    /// The measured peak loss.
    pub measured_loss: f64,
    /// |measured − predicted| / predicted (`None` if the prediction is 0).
    pub relative_error: Option<f64>,
    /// Peak shift, pixels.
    pub peak_shift_px: f64,
    /// Fraction of the half-peak area lost.
    pub area_lost_fraction: f64,
}

/// Rings of the sweep sphere for N longitudes: even (an equator ring), about N/2, at least 2.
pub fn rings_for(segments: u32) -> u32 {
    (2 * ((segments + 2) / 4)).max(2)
}

/// The designed scene for one point.
pub fn scene(
    placement: Placement,
    segments: u32,
    shininess: f32,
    size: u32,
) -> Result<Scene, Error> {
    let g = uv_sphere(segments, rings_for(segments)).map_err(Error::Config)?;
    let phi = match placement {
        Placement::EdgeMidpoint => PI / segments as f64,
        Placement::Vertex => 0.0,
    };
    // Longitude φ runs from +x toward +z (the generator's convention).
    let to_eye = Vec3::new(phi.cos() as f32, 0.0, phi.sin() as f32);
    let camera = Camera::new(
        4.0 * to_eye,
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 2.5 },
        1.0,
        7.0,
    )
    .map_err(|e| Error::Config(e.to_string()))?;
    let light = Light::directional(to_eye, Vec3::ONE).expect("unit direction");
    let lighting = Lighting {
        ambient: Vec3::ZERO,
        lights: vec![light],
        specular: Specular::Phong,
        depth_cue: None,
    };
    let material = Material {
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::ONE,
        od: Vec3::ONE,
        n: shininess,
    };
    Ok(Scene::single(
        g.mesh, material, camera, lighting, size, size,
    ))
}

/// Run every point of `sweep` (validated first).
pub fn run(sweep: &Sweep, threads: usize) -> Result<Vec<SweepPoint>, Error> {
    sweep.validate()?;
    let cfg = Config {
        component: Component::Specular,
        ..Config::DEFAULT
    };
    let mut out = Vec::new();
    for &placement in &sweep.placements {
        for &segments in &sweep.segments {
            for &n in &sweep.shininess {
                let s = scene(placement, segments, n, sweep.size)?;
                let opts = RenderOptions {
                    threads: threads.max(1),
                    ..RenderOptions::DEFAULT
                };
                let c: Comparison = compare_scene(&s, &opts, &cfg)?;
                let design = match placement {
                    Placement::EdgeMidpoint => PI / segments as f64,
                    Placement::Vertex => 0.0,
                };
                let (delta_deg, predicted) = match &c.prediction {
                    Some(p) => (p.delta_deg, p.predicted_loss),
                    None => (f64::NAN, predicted_loss(Specular::Phong, design, n as f64)),
                };
                out.push(SweepPoint {
                    placement,
                    segments,
                    rings: rings_for(segments),
                    shininess: n as f64,
                    delta_design_deg: design.to_degrees(),
                    delta_deg,
                    predicted_loss: predicted,
                    measured_loss: c.peak_loss,
                    relative_error: (predicted > 0.0)
                        .then(|| (c.peak_loss - predicted).abs() / predicted),
                    peak_shift_px: c.peak_shift_px,
                    area_lost_fraction: c.area_lost_fraction,
                });
            }
        }
    }
    Ok(out)
}

/// Worst relative error over the points whose prediction exceeds [`MIN_PREDICTION`].
pub fn worst_relative_error(points: &[SweepPoint]) -> Option<f64> {
    points
        .iter()
        .filter(|p| p.predicted_loss > MIN_PREDICTION)
        .filter_map(|p| p.relative_error)
        .reduce(f64::max)
}
