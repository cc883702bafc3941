//! Scenes for the tests: a generator's mesh seen from a chosen direction.

use analyze_silhouette::Input;
use glam::Vec3;
use shadelab_core::RenderOptions;
use shadelab_core::{Camera, Light, Lighting, Material, Projection, Scene};
use shadelab_mesh::generate::generate;

/// Image side of every test render (pixels).
pub const SIDE: u32 = 512;

/// World height of the orthographic view: the unit sphere's radius projects to
/// SIDE / ORTHO_HEIGHT = 204.8 px.
pub const ORTHO_HEIGHT: f32 = 2.5;

/// Projected radius (px) of a unit radius in the orthographic views.
pub const R_PX: f64 = SIDE as f64 / ORTHO_HEIGHT as f64;

/// `name` seen from `eye` (looking at the origin) with an orthographic (`fovy_deg = None`) or
/// perspective camera.
pub fn input(name: &str, eye: Vec3, fovy_deg: Option<f32>, ortho_height: f32) -> Input {
    let g = generate(name).expect("a generator name");
    let up = if eye.cross(Vec3::Y).length() < 1e-3 * eye.length() {
        -Vec3::Z
    } else {
        Vec3::Y
    };
    let projection = match fovy_deg {
        None => Projection::Orthographic {
            height: ortho_height,
        },
        Some(f) => Projection::Perspective {
            fovy: f.to_radians(),
        },
    };
    let d = eye.length();
    let camera = Camera::new(eye, Vec3::ZERO, up, projection, 0.1 * d, 3.0 * d).unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(Vec3::new(1.0, 2.0, 3.0), Vec3::ONE).unwrap()],
        ..Default::default()
    };
    Input {
        name: g.name.clone(),
        scene: Scene::single(g.mesh, Material::PLASTIC, camera, lighting, SIDE, SIDE),
        options: RenderOptions::DEFAULT,
        surface: g.surface,
        reference: None,
    }
}

/// The UV sphere seen along its axis (pole toward the viewer) orthographically: its outline is
/// the equator, a regular N-gon of radius [`R_PX`].
pub fn pole_view(name: &str) -> Input {
    input(name, Vec3::Y * 4.0, None, ORTHO_HEIGHT)
}

/// A direction that is not special for any generator.
pub fn oblique() -> Vec3 {
    Vec3::new(1.0, 2.0, 3.0).normalize() * 4.0
}
