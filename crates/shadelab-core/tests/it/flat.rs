//! Flat shading's rule (docs/model.md §2): one evaluation of the model per source polygon, at
//! its area centroid with its Newell normal, whichever way the polygon is drawn; per triangle
//! (each fan triangle at its own centroid) only when asked.

use shadelab_core::glam::{Vec3, vec3};
use shadelab_core::{
    Camera, FlatMode, Light, Lighting, Material, Mesh, NO_PRIM, PolygonMode, Projection,
    RenderOptions, Scene, Shading, render,
};

/// A planar trapezoid in y = 0 (parallel sides 4 and 1, height 2) under a point light close
/// above its wide end, seen from above: its two fan triangles differ a lot in where their
/// centroids are, so per-triangle flat shading shows the diagonal.
fn trapezoid_scene() -> Scene {
    let positions = vec![
        vec3(-2.0, 0.0, 1.0),
        vec3(2.0, 0.0, 1.0),
        vec3(0.5, 0.0, -1.0),
        vec3(-0.5, 0.0, -1.0),
    ];
    let mesh = Mesh::new(positions, &[vec![0, 1, 2, 3]]).expect("valid mesh");
    let cam = Camera::new(
        vec3(0.0, 6.0, 0.5),
        Vec3::ZERO,
        Vec3::NEG_Z,
        Projection::Perspective { fovy: 0.8 },
        0.5,
        20.0,
    )
    .expect("valid camera");
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::point(vec3(0.0, 0.6, 1.0), Vec3::ONE)],
        ..Default::default()
    };
    Scene::single(mesh, Material::PLASTIC, cam, lighting, 96, 96)
}

/// The distinct colours of the covered pixels, in order of first appearance.
fn colours(scene: &Scene, opts: &RenderOptions) -> Vec<Vec3> {
    let out = render(scene, opts).expect("renders");
    let mut seen: Vec<Vec3> = Vec::new();
    for (c, &p) in out.fb.color.iter().zip(&out.fb.prim) {
        if p != NO_PRIM && !seen.contains(c) {
            seen.push(*c);
        }
    }
    seen
}

/// The trapezoid's area centroid, in closed form: on the axis of symmetry, at h (a + 2b) /
/// (3 (a + b)) from the side of length a towards the side of length b.
fn trapezoid_centroid() -> Vec3 {
    let (a, b, h) = (4.0f32, 1.0f32, 2.0f32);
    vec3(0.0, 0.0, 1.0 - h * (a + 2.0 * b) / (3.0 * (a + b)))
}

/// Per polygon, both polygon modes draw one colour, the same bits, and it is the model at the
/// closed-form area centroid with the plane's normal.
#[test]
fn analytic_flat_is_one_colour_per_polygon_at_its_area_centroid() {
    let scene = trapezoid_scene();
    let opts = RenderOptions::DEFAULT.with_shading(Shading::Flat);
    let tri = colours(&scene, &opts);
    let scan = colours(
        &scene,
        &RenderOptions {
            polygon_mode: PolygonMode::Scanline,
            ..opts
        },
    );
    assert_eq!(tri.len(), 1, "triangulated: {tri:?}");
    assert_eq!(tri, scan, "triangulated and scanline differ");
    let at = trapezoid_centroid();
    let cam = &scene.camera;
    let expected = scene.lighting.shade(
        &scene.materials[0],
        at,
        Vec3::Y,
        cam.to_viewer(at),
        cam.eye_depth(at),
    );
    // The core's centroid is a sum of f32 products; its value moves the colour by a few ulps.
    const CENTROID_ROUNDING: f32 = 1e-6;
    assert!(
        (tri[0] - expected).abs().max_element() <= CENTROID_ROUNDING,
        "{:?} vs the closed form {expected:?}",
        tri[0]
    );
}

/// Per triangle, the triangulated trapezoid shows its diagonal: two colours, each the model at
/// its triangle's centroid; the scanline polygon still has one.
#[test]
fn analytic_flat_per_triangle_shows_the_diagonal() {
    let scene = trapezoid_scene();
    let opts = RenderOptions {
        flat: FlatMode::Triangle,
        ..RenderOptions::DEFAULT.with_shading(Shading::Flat)
    };
    let tri = colours(&scene, &opts);
    let p = &scene.meshes[0].positions;
    let cam = &scene.camera;
    let at = |c: [usize; 3]| (p[c[0]] + p[c[1]] + p[c[2]]) / 3.0;
    let expected = [[0, 1, 2], [0, 2, 3]].map(|c| {
        let q = at(c);
        scene.lighting.shade(
            &scene.materials[0],
            q,
            Vec3::Y,
            cam.to_viewer(q),
            cam.eye_depth(q),
        )
    });
    assert_eq!(tri.len(), 2, "{tri:?}");
    for e in expected {
        assert!(tri.contains(&e), "{e:?} not among {tri:?}");
    }
    // The per-polygon colour lies between them; the difference is what the option shows.
    assert!(
        (expected[0] - expected[1]).abs().max_element() > 0.05,
        "{expected:?}"
    );
    let scan = colours(
        &scene,
        &RenderOptions {
            polygon_mode: PolygonMode::Scanline,
            ..opts
        },
    );
    assert_eq!(scan.len(), 1, "scanline per triangle: {scan:?}");
}
