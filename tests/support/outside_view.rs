//! The face-culling tests' scene (tests/cull.rs and the OpenGL comparison in tests/glref.rs): a
//! mesh seen in perspective from `eye`, towards the origin, lit by one point light and the
//! ambient term, 96 × 72 pixels.

use shadelab_core::glam::Vec3;
use shadelab_core::{Camera, Light, Lighting, Material, Mesh, Projection, Scene};

/// Width of the view, pixels.
pub const WIDTH: u32 = 96;
/// Height of the view, pixels.
pub const HEIGHT: u32 = 72;

/// `mesh` seen from `eye` (see the module docs).
pub fn outside_view(mesh: Mesh, eye: Vec3) -> Scene {
    let cam = Camera::new(
        eye,
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective { fovy: 0.8 },
        0.1,
        50.0,
    )
    .expect("camera");
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::ONE)],
        ..Default::default()
    };
    Scene::single(mesh, Material::PLASTIC, cam, lighting, WIDTH, HEIGHT)
}
