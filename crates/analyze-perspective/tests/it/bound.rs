//! The closed form bounds every triangle's normalised error, on meshes it was not built for, and
//! bad views give warnings or errors rather than panics.

use analyze_perspective::{Config, Error, Input, analyze};
use glam::Vec3;
use shadelab_core::RenderOptions;
use shadelab_core::{Camera, Light, Lighting, Material, Projection, Scene};
use shadelab_mesh::generate::generate;

fn scene(name: &str, eye: Vec3, fovy_deg: f32, near: f32) -> Scene {
    let g = generate(name).unwrap();
    let camera = Camera::new(
        eye,
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective {
            fovy: fovy_deg.to_radians(),
        },
        near,
        20.0,
    )
    .unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(Vec3::new(1.0, 2.0, 3.0), Vec3::ONE).unwrap()],
        ..Default::default()
    };
    Scene::single(g.mesh, Material::PLASTIC, camera, lighting, 192, 192)
}

#[test]
fn analytic_closed_form_bounds_every_triangle() {
    for (name, eye) in [
        ("plane-6x6", Vec3::new(0.0, -1.3, 0.25)),
        ("uv-sphere-16x8", Vec3::new(0.5, 0.8, 1.6)),
        ("torus-16x8", Vec3::new(0.0, 0.6, 1.6)),
    ] {
        let r = analyze(
            &Input {
                name: name.into(),
                scene: scene(name, eye, 90.0, 0.05),
                options: RenderOptions::DEFAULT,
            },
            &Config::DEFAULT,
        )
        .unwrap();
        assert!(r.max_rho > 1.2, "{name}: ρ {}", r.max_rho);
        assert!(r.max_error > 0.0);
        assert_eq!(r.bound_violations, 0, "{name}: {:?}", &r.triangles[..3]);
        assert!(r.attribute.contains("eye depth"), "{}", r.attribute);
        // The interpolated normals of a curved mesh do differ between the two.
        if name != "plane-6x6" {
            assert!(r.phong_normal_deg.max > 0.0);
        }
    }
}

#[test]
fn camera_inside_the_mesh_gets_a_warning_not_a_panic() {
    let mut s = scene("uv-sphere-16x8", Vec3::new(0.1, 0.0, 0.0), 90.0, 0.01);
    s.camera = Camera::new(
        Vec3::new(0.1, 0.0, 0.0),
        Vec3::new(0.1, 0.0, -1.0),
        Vec3::Y,
        Projection::Perspective { fovy: 1.5 },
        0.01,
        20.0,
    )
    .unwrap();
    let r = analyze(
        &Input {
            name: "inside".into(),
            scene: s,
            options: RenderOptions::DEFAULT,
        },
        &Config::DEFAULT,
    )
    .unwrap();
    assert!(
        r.warnings.iter().any(|w| w.contains("inside the mesh")),
        "{:?}",
        r.warnings
    );
    assert!(
        r.warnings.iter().any(|w| w.contains("behind the eye")),
        "{:?}",
        r.warnings
    );
}

#[test]
fn mesh_out_of_view_is_an_error() {
    let mut s = scene("cube", Vec3::new(0.0, 0.0, 5.0), 40.0, 0.1);
    for p in &mut s.meshes[0].positions {
        p.z += 10.0;
    }
    let e = analyze(
        &Input {
            name: "behind".into(),
            scene: s,
            options: RenderOptions::DEFAULT,
        },
        &Config::DEFAULT,
    )
    .unwrap_err();
    assert!(matches!(e, Error::NothingVisible { .. }), "{e}");
}
