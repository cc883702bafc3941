//! Fuzz the renderer with arbitrary triangles (huge, tiny, degenerate, behind the eye, crossing the
//! near plane, non-finite): it must never panic, write outside the image or produce NaN colours.
#![no_main]
use arbitrary::Arbitrary;
use glam::Vec3;
use libfuzzer_sys::fuzz_target;
use shadelab_core::{
    Camera, Interpolation, Light, Lighting, Material, Mesh, PolygonMode, Projection, RenderOptions, Scene,
    Shading,
};

#[derive(Arbitrary, Debug)]
struct Input {
    verts: Vec<[f32; 3]>,
    faces: Vec<(u8, u8, u8, u8, bool)>,
    ortho: bool,
    shading: u8,
    affine: bool,
    scanline: bool,
}

fuzz_target!(|inp: Input| {
    let positions: Vec<Vec3> = inp.verts.iter().take(64).map(|v| Vec3::from_array(*v)).collect();
    if positions.is_empty() {
        return;
    }
    let n = positions.len() as u32;
    let faces: Vec<Vec<u32>> = inp
        .faces
        .iter()
        .take(64)
        .map(|&(a, b, c, d, quad)| {
            let mut f = vec![a as u32 % n, b as u32 % n, c as u32 % n];
            if quad {
                f.push(d as u32 % n);
            }
            f
        })
        .collect();
    let Ok(mesh) = Mesh::new(positions, &faces) else { return };
    let projection = if inp.ortho {
        Projection::Orthographic { height: 4.0 }
    } else {
        Projection::Perspective { fovy: 1.0 }
    };
    let camera = Camera::new(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, Vec3::Y, projection, 0.1, 100.0)
        .expect("valid camera");
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::ONE)],
        ..Default::default()
    };
    let scene = Scene::single(mesh, Material::PLASTIC, camera, lighting, 24, 16);
    let mut opts = RenderOptions::DEFAULT;
    opts.shading = [Shading::Flat, Shading::Gouraud, Shading::Phong][inp.shading as usize % 3];
    opts.interpolation =
        if inp.affine { Interpolation::Affine } else { Interpolation::Perspective };
    opts.polygon_mode =
        if inp.scanline { PolygonMode::Scanline } else { PolygonMode::Triangulate };
    if let Ok(out) = shadelab_core::render(&scene, &opts) {
        assert_eq!(out.fb.color.len(), 24 * 16);
        for (c, &p) in out.fb.color.iter().zip(&out.fb.prim) {
            if p != shadelab_core::NO_PRIM {
                assert!(c.is_finite(), "non-finite colour {c:?}");
            }
        }
    }
});
