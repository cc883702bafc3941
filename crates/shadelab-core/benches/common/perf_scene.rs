//! The scene of the performance comparison with llvmpipe, shared by the benches (`frame.rs`,
//! `kernel.rs` and the root package's `benches/llvmpipe.rs`, which includes this file by path)
//! and written out, with the mesh generator's `uv-sphere-64x32` (the same 3968 triangles and
//! 1,664,064 covered pixels at 1080p; the generator shares its pole and seam vertices), as
//! `fixtures/scenes/perf-phong-m{1,4,8}.toml` by `shadelab fixtures`.
// Each bench uses part of it.
#![allow(dead_code)]

use shadelab_core::glam::Vec3;
use shadelab_core::{
    Attenuation, AttenuationClamp, Camera, DepthCue, Light, Lighting, Material, Mesh, Projection,
    RenderOptions, Scene, Shading, Specular,
};

/// The camera: eye at z = 2.04 looking at the origin, 40° vertical field of view.
pub fn camera() -> Camera {
    Camera::new(
        Vec3::new(0.0, 0.0, 2.04),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective {
            fovy: 40f32.to_radians(),
        },
        0.5,
        10.0,
    )
    .unwrap()
}

/// A UV sphere of radius 1 with `seg × rings` quads (triangles at the poles) and radial normals.
pub fn uv_sphere(seg: u32, rings: u32) -> Mesh {
    let mut pos = Vec::new();
    for j in 0..=rings {
        let th = std::f32::consts::PI * j as f32 / rings as f32;
        for i in 0..=seg {
            let ph = std::f32::consts::TAU * i as f32 / seg as f32;
            pos.push(Vec3::new(
                th.sin() * ph.cos(),
                th.cos(),
                -th.sin() * ph.sin(),
            ));
        }
    }
    let mut faces = Vec::new();
    for j in 0..rings {
        for i in 0..seg {
            let a = j * (seg + 1) + i;
            let (b, c, d) = (a + 1, a + seg + 2, a + seg + 1);
            if j == 0 {
                faces.push(vec![a, d, c]);
            } else if j == rings - 1 {
                faces.push(vec![a, d, b]);
            } else {
                faces.push(vec![a, d, c, b]);
            }
        }
    }
    let normals = pos.clone();
    Mesh::new(pos, &faces)
        .unwrap()
        .with_normals(normals)
        .unwrap()
}

/// The benchmark scene and its render options: the sphere fills ~80 % of a 16:9 frame under a 40° perspective camera.
pub fn scene(
    width: u32,
    height: u32,
    seg: u32,
    rings: u32,
    lights: usize,
    shading: Shading,
) -> (Scene, RenderOptions) {
    let cam = camera();
    let lights = (0..lights)
        .map(|i| {
            let a = i as f32 * 0.9;
            Light {
                attenuation: Attenuation::new([1.0, 0.05, 0.01], AttenuationClamp::None).unwrap(),
                ..Light::point(
                    Vec3::new(3.0 * a.cos(), 2.0 + 0.3 * a, 3.0 + a.sin()),
                    Vec3::splat(0.8),
                )
            }
        })
        .collect();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights,
        specular: Specular::Phong,
        depth_cue: Some(DepthCue::new(1.0, 3.1, 1.0, 0.0, Vec3::splat(0.3)).unwrap()),
    };
    let s = Scene::single(
        uv_sphere(seg, rings),
        Material::PLASTIC,
        cam,
        lighting,
        width,
        height,
    );
    (s, RenderOptions::DEFAULT.with_shading(shading))
}
