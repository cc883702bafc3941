//! Unusable input is refused with an error naming the problem.

use analyze_highlights::sweep::Sweep;
use analyze_highlights::{Config, Error, Input, analyze};
use glam::Vec3;
use shadelab_core::RenderOptions;
use shadelab_core::{Camera, Lighting, Material, Projection, Scene};
use shadelab_mesh::generate::uv_sphere;

fn unlit(material: Material) -> Scene {
    let camera = Camera::new(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 2.5 },
        1.0,
        7.0,
    )
    .unwrap();
    Scene::single(
        uv_sphere(8, 4).unwrap().mesh,
        material,
        camera,
        Lighting::default(),
        65,
        65,
    )
}

#[test]
fn analytic_scene_without_lights_is_refused() {
    let e = analyze(
        &Input {
            scene: unlit(Material::PLASTIC),
            options: RenderOptions::DEFAULT,
        },
        &Config::DEFAULT,
    )
    .unwrap_err();
    assert!(matches!(e, Error::NoLights), "{e}");
    assert!(e.to_string().contains("no lights"));
}

#[test]
fn analytic_material_without_specular_is_refused() {
    let mut s = unlit(Material::LAMBERT);
    s.lighting.lights = vec![shadelab_core::Light::directional(Vec3::Z, Vec3::ONE).unwrap()];
    let e = analyze(
        &Input {
            scene: s,
            options: RenderOptions::DEFAULT,
        },
        &Config::DEFAULT,
    )
    .unwrap_err();
    assert!(matches!(e, Error::NoSpecular), "{e}");
}

#[test]
fn analytic_bad_sweeps_are_named() {
    let s = Input {
        scene: unlit(Material::PLASTIC),
        options: RenderOptions::DEFAULT,
    };
    for (sweep, word) in [
        (
            Sweep {
                segments: vec![2],
                ..Sweep::standard()
            },
            "at least 3",
        ),
        (
            Sweep {
                shininess: vec![f32::NAN],
                ..Sweep::standard()
            },
            "shininess",
        ),
        (
            Sweep {
                size: 200,
                ..Sweep::standard()
            },
            "odd",
        ),
    ] {
        let cfg = Config {
            sweep: Some(sweep),
            ..Config::DEFAULT
        };
        let e = analyze(&s, &cfg).unwrap_err();
        assert!(matches!(e, Error::Config(_)), "{e}");
        assert!(e.to_string().contains(word), "{e} should say {word}");
    }
    let cfg = Config {
        tie_rel: f64::INFINITY,
        ..Config::DEFAULT
    };
    assert!(
        analyze(&s, &cfg)
            .unwrap_err()
            .to_string()
            .contains("tie_rel")
    );
}
