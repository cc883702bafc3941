//! Closed-form checks of the Mach-band analyzer: the flat and Gouraud cylinder (exact jumps of
//! the rendered geometry), the ramp between two plateaus (bands at the knees only), and bad input.

mod curved;
mod cylinder;
mod errors;
mod fixtures;
mod ramp;

use analyze_mach_bands::Input;
use glam::Vec3;
use shadelab_core::{
    Camera, Light, Lighting, Material, Projection, RenderOptions, Scene, Shading, Specular,
};

/// An orthographic camera on the +z axis looking at the origin, `height` world units tall.
pub fn ortho_camera(height: f32) -> Camera {
    Camera::new(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height },
        0.5,
        8.0,
    )
    .expect("valid camera")
}

/// One white directional light toward `to_light`, ambient `ambient`, Phong specular model.
pub fn lighting(to_light: Vec3, ambient: f32) -> Lighting {
    Lighting {
        ambient: Vec3::splat(ambient),
        lights: vec![Light::directional(to_light, Vec3::ONE).expect("non-zero direction")],
        specular: Specular::Phong,
        depth_cue: None,
    }
}

/// The analyzer's input for one mesh with `material`, shaded by `shading`.
pub fn scene(
    mesh: shadelab_core::Mesh,
    material: Material,
    camera: Camera,
    lighting: Lighting,
    size: u32,
    shading: Shading,
) -> Input {
    Input {
        scene: Scene::single(mesh, material, camera, lighting, size, size),
        options: RenderOptions::DEFAULT.with_shading(shading),
    }
}
