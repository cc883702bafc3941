//! Unusable input is refused with an error naming the problem.

use super::{ortho_camera, scene};
use analyze_mach_bands::{Config, Error, Input, Signal, analyze};
use shadelab_core::{Lighting, Material, Shading};
use shadelab_mesh::generate::cylinder;

fn unlit() -> Input {
    scene(
        cylinder(8, false).unwrap().mesh,
        Material::PLASTIC,
        ortho_camera(3.0),
        Lighting::default(),
        64,
        Shading::Flat,
    )
}

#[test]
fn analytic_scene_without_lights_is_refused_for_luminance() {
    let e = analyze(&unlit(), &Config::DEFAULT).unwrap_err();
    assert!(matches!(e, Error::NoLights), "{e}");
    assert!(e.to_string().contains("no lights"));
}

#[test]
fn analytic_scalar_signal_needs_scalars() {
    let cfg = Config {
        signal: Signal::Scalar,
        ..Config::DEFAULT
    };
    let e = analyze(&unlit(), &cfg).unwrap_err();
    assert!(matches!(e, Error::NoScalars), "{e}");
}

#[test]
fn analytic_bad_parameters_are_named() {
    let s = unlit();
    for (cfg, word) in [
        (
            Config {
                ppd: f64::NAN,
                ..Config::DEFAULT
            },
            "ppd",
        ),
        (
            Config {
                ppd: -1.0,
                ..Config::DEFAULT
            },
            "ppd",
        ),
        (
            Config {
                fit_pixels: 1,
                ..Config::DEFAULT
            },
            "fit_pixels",
        ),
        (
            Config {
                min_normal_cos: 0.9,
                ..Config::DEFAULT
            },
            "min_normal_cos",
        ),
        (
            Config {
                inhibition: analyze_mach_bands::Inhibition {
                    surround_arcmin: f64::INFINITY,
                    ..Default::default()
                },
                ..Config::DEFAULT
            },
            "surround_arcmin",
        ),
    ] {
        let e = analyze(&s, &cfg).unwrap_err();
        assert!(matches!(e, Error::Config(_)), "{e}");
        assert!(e.to_string().contains(word), "{e} should name {word}");
    }
}
