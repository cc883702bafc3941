//! Test meshes and scenes: a quadtree-refined grid whose T-vertices are known by construction,
//! and an independent f64 evaluation of the illumination model (docs/model.md §1).

use analyze_shared_vertices::Input;
use glam::{DVec3, Vec3};
use shadelab_core::RenderOptions;
use shadelab_core::{
    Camera, Light, Lighting, Material, Mesh, Projection, Scene, Shading, Specular,
};
use std::collections::HashMap;

/// Cells of the 4×4 grid refined into 2×2 sub-cells.
pub const REFINED: [(i32, i32); 4] = [(1, 1), (2, 1), (1, 2), (3, 3)];
/// Grid size in cells.
pub const CELLS: i32 = 4;

/// The height field whose normals the planar grid carries (a "normal-mapped" plane: the
/// geometry is z = 0 so every T-vertex lies exactly on its edge, the normals vary).
pub fn normal_at(x: f64, y: f64) -> DVec3 {
    // h = 0.4 sin(1.3 x) cos(0.9 y)
    let hx = 0.4 * 1.3 * (1.3 * x).cos() * (0.9 * y).cos();
    let hy = -0.4 * 0.9 * (1.3 * x).sin() * (0.9 * y).sin();
    DVec3::new(-hx, -hy, 1.0).normalize()
}

/// The refined grid in the z = 0 plane, its T-vertex positions (x, y) by construction.
pub fn quadtree_grid() -> (Mesh, Vec<(f64, f64)>) {
    quadtree_grid_with(CELLS, &REFINED)
}

/// A `cells` × `cells` grid of unit quads in the z = 0 plane with the `refined` cells split
/// into 2×2, and its T-vertex positions by construction: the midpoint of every side between a
/// refined cell and an unrefined one.
pub fn quadtree_grid_with(cells: i32, refined: &[(i32, i32)]) -> (Mesh, Vec<(f64, f64)>) {
    let mut index: HashMap<(i32, i32), u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut v = |hx: i32, hy: i32| -> u32 {
        *index.entry((hx, hy)).or_insert_with(|| {
            positions.push(Vec3::new(hx as f32 * 0.5, hy as f32 * 0.5, 0.0));
            positions.len() as u32 - 1
        })
    };
    let mut faces = Vec::new();
    for j in 0..cells {
        for i in 0..cells {
            let (x, y) = (2 * i, 2 * j);
            if refined.contains(&(i, j)) {
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (x, y) = (x + dx, y + dy);
                    faces.push(vec![v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y + 1)]);
                }
            } else {
                faces.push(vec![v(x, y), v(x + 2, y), v(x + 2, y + 2), v(x, y + 2)]);
            }
        }
    }
    let normals = positions
        .iter()
        .map(|p| normal_at(p.x as f64, p.y as f64).as_vec3())
        .collect();
    let mesh = Mesh::new(positions, &faces)
        .unwrap()
        .with_normals(normals)
        .unwrap();
    let mut expected = Vec::new();
    for &(i, j) in refined {
        for (di, dj) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            let (ni, nj) = (i + di, j + dj);
            let inside = (0..cells).contains(&ni) && (0..cells).contains(&nj);
            if inside && !refined.contains(&(ni, nj)) {
                // Midpoint of the shared side.
                let cx = i as f64 + 0.5 + 0.5 * di as f64;
                let cy = j as f64 + 0.5 + 0.5 * dj as f64;
                expected.push((cx, cy));
            }
        }
    }
    expected.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (mesh, expected)
}

/// Grey material kept below the clamp at these lights (so the clamp is not what is tested).
pub const MATERIAL: Material = Material {
    ka: Vec3::splat(1.0),
    kd: Vec3::splat(0.5),
    ks: Vec3::splat(0.3),
    od: Vec3::ONE,
    n: 16.0,
};
/// Ambient intensity.
pub const AMBIENT: f32 = 0.05;
/// Eye of the perspective camera.
pub const EYE: Vec3 = Vec3::new(2.5, 1.0, 6.0);
/// Point light.
pub const POINT_LIGHT: Vec3 = Vec3::new(1.0, 3.0, 3.0);
/// Direction toward the directional light (normalised by the scene).
pub const TO_SUN: Vec3 = Vec3::new(0.3, -0.2, 1.0);
/// Intensity of each light.
pub const LIGHT_I: f32 = 0.6;

/// The analyzer input of the grid under a perspective camera, a point light and a directional
/// light, shaded by `shading`.
pub fn grid_scene(mesh: Mesh, shading: Shading) -> Input {
    let camera = Camera::new(
        EYE,
        Vec3::new(2.0, 2.0, 0.0),
        Vec3::Y,
        Projection::Perspective {
            fovy: 45f32.to_radians(),
        },
        0.5,
        50.0,
    )
    .unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(AMBIENT),
        lights: vec![
            Light::point(POINT_LIGHT, Vec3::splat(LIGHT_I)),
            Light::directional(TO_SUN, Vec3::splat(LIGHT_I)).unwrap(),
        ],
        specular: Specular::Phong,
        depth_cue: None,
    };
    Input {
        scene: Scene::single(mesh, MATERIAL, camera, lighting, 128, 128),
        options: RenderOptions::DEFAULT.with_shading(shading),
    }
}

/// The model in f64 at point `p` with unit normal `n`: ambient, then for both lights
/// `I_p [k_d max(0, N·L) + k_s max(0, R·V)^n]`, R = 2 (N·L) N − L, V toward the eye.
pub fn model(p: DVec3, n: DVec3) -> f64 {
    let v = (EYE.as_dvec3() - p).normalize();
    let lights = [
        (POINT_LIGHT.as_dvec3() - p).normalize(),
        TO_SUN.as_dvec3().normalize(),
    ];
    let m = MATERIAL;
    let mut i = AMBIENT as f64 * m.ka.x as f64;
    for l in lights {
        let nl = n.dot(l);
        if nl <= 0.0 {
            continue;
        }
        let r = 2.0 * nl * n - l;
        let spec = r.dot(v).max(0.0).powf(m.n as f64);
        i += LIGHT_I as f64 * (m.kd.x as f64 * nl + m.ks.x as f64 * spec);
    }
    i
}

/// Gouraud vertex colour in f64 (clamped to [0, 1], the renderer's default).
pub fn gouraud(p: DVec3) -> f64 {
    model(p, normal_at(p.x, p.y)).clamp(0.0, 1.0)
}
