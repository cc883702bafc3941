//! The receding quad of the closed form: a planar quad whose near edge is at eye depth 1 and far
//! edge at eye depth ρ, filling the screen rectangle [−0.8, 0.8]² in NDC under a 60° perspective
//! camera, carrying an attribute (mesh `scalars`) running 0 at the near edge to 1 at the far edge.
//! Invariant: the quad's two triangles both have depth ratio exactly ρ (max w / min w), and the
//! attribute is linear in object space (it is a linear function of depth on the quad's plane).

use glam::Vec3;
use shadelab_core::{Camera, Light, Lighting, Material, Mesh, Projection, Scene};

/// Vertical field of view of the fixture's perspective camera.
pub const FOVY_DEG: f32 = 60.0;

/// Half-extent of the quad on screen, in NDC.
pub const NDC_EXTENT: f32 = 0.8;

/// Largest depth ratio of the fixture: beyond it the far plane's f32 depth loses the quad.
pub const MAX_RHO: f32 = 1e6;

/// How the receding quad is viewed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadView {
    /// From the eye at the origin with a 60° perspective camera: depth ratio ρ.
    Perspective,
    /// The same quad seen orthographically along −z: every w is 1, so affine equals perspective.
    Orthographic,
}

/// The receding quad with depth ratio `rho` ≥ 1 in a `width × height` image.
pub fn receding_quad(rho: f32, view: QuadView, width: u32, height: u32) -> Result<Scene, String> {
    if !(rho.is_finite() && (1.0..=MAX_RHO).contains(&rho)) {
        return Err(format!(
            "the depth ratio ρ must be a number ≥ 1 and at most {MAX_RHO:e} (f32 depth), got {rho}"
        ));
    }
    if width == 0 || height == 0 {
        return Err("the image must be at least 1×1".into());
    }
    let t = (0.5 * FOVY_DEG.to_radians()).tan();
    let aspect = width as f32 / height as f32;
    let e = NDC_EXTENT;
    // A point at NDC (x, y) and eye depth d lies at (x t aspect d, y t d, −d).
    let at = |x: f32, y: f32, d: f32| Vec3::new(x * t * aspect * d, y * t * d, -d);
    let positions = vec![
        at(-e, -e, 1.0),
        at(e, -e, 1.0),
        at(e, e, rho),
        at(-e, e, rho),
    ];
    let n = (positions[1] - positions[0])
        .cross(positions[3] - positions[0])
        .normalize();
    let mesh = Mesh::new(positions.clone(), &[vec![0, 1, 2, 3]])
        .and_then(|m| m.with_normals(vec![n; 4]))
        .and_then(|m| m.with_scalars(vec![0.0, 0.0, 1.0, 1.0]))
        .map_err(|e| e.to_string())?;
    let camera = match view {
        QuadView::Perspective => Camera::new(
            Vec3::ZERO,
            -Vec3::Z,
            Vec3::Y,
            Projection::Perspective {
                fovy: FOVY_DEG.to_radians(),
            },
            0.5,
            2.0 * rho + 1.0,
        ),
        QuadView::Orthographic => {
            let lo = positions.iter().copied().fold(Vec3::INFINITY, Vec3::min);
            let hi = positions
                .iter()
                .copied()
                .fold(Vec3::NEG_INFINITY, Vec3::max);
            let c = 0.5 * (lo + hi);
            let ext = hi - lo;
            let eye = Vec3::new(c.x, c.y, 1.0);
            Camera::new(
                eye,
                eye - Vec3::Z,
                Vec3::Y,
                Projection::Orthographic {
                    height: 1.1 * ext.y.max(ext.x / aspect),
                },
                // The quad spans eye depths 2 to ρ + 1 from this eye.
                0.5,
                rho + 3.0,
            )
        }
    }
    .map_err(|e| e.to_string())?;
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(Vec3::new(0.3, 0.4, 1.0), Vec3::ONE).ok_or("light")?],
        ..Default::default()
    };
    Ok(Scene::single(
        mesh,
        Material::PLASTIC,
        camera,
        lighting,
        width,
        height,
    ))
}

/// (√ρ − 1)/(√ρ + 1): the largest affine-interpolation error of an attribute running 0→1 along an
/// edge whose ends have depth ratio ρ (docs/model.md §4).
pub fn closed_form(rho: f64) -> f64 {
    let s = rho.sqrt();
    (s - 1.0) / (s + 1.0)
}
