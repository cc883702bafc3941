//! Closed-form checks of the rotation analyzer (docs/model.md §4): the saddle square with vertex
//! values (0, 1, 0, 1) has a scanline centre value of 0.5 at 0° and 0 or 1 at 45°; triangles are
//! invariant, and the two diagonal splits give 0 and 1.

mod bad_input;
mod oracle;
mod saddle;

use glam::Vec3;
use shadelab_core::{Camera, Light, Lighting, Material, Projection, Scene};
use shadelab_mesh::generate::generate;

/// Image side of the test renders (px): the saddle square spans ~280 px, so the pixel holding
/// a point is within 0.71 px of it, ~0.005 of the value range away on a diagonal.
pub const SIDE: u32 = 512;

/// `name` seen along −z from its bounding-box centre, orthographic or perspective.
pub fn scene(name: &str, perspective: bool) -> Scene {
    let g = generate(name).unwrap();
    let (lo, hi) = g.mesh.bounds().unwrap();
    let c = 0.5 * (lo + hi);
    let size = (hi - lo).length();
    let projection = if perspective {
        Projection::Perspective { fovy: 0.9 }
    } else {
        Projection::Orthographic { height: 1.3 * size }
    };
    let camera = Camera::new(
        c + Vec3::Z * 2.0 * size,
        c,
        Vec3::Y,
        projection,
        0.1 * size,
        10.0 * size,
    )
    .unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(Vec3::new(0.3, 0.4, 1.0), Vec3::ONE).unwrap()],
        ..Default::default()
    };
    Scene::single(g.mesh, Material::PLASTIC, camera, lighting, SIDE, SIDE)
}
