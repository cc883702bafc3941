//! A render handed to `analyze_prepared` (the explorer's own frame) gives the report `analyze`
//! makes with its own four renders, bit for bit, over meshes, cameras, shading models,
//! interpolations and polygon modes; a render that is not one of the four is not used.

use analyze_perspective::{Config, Input, analyze, analyze_prepared, prepare};
use glam::Vec3;
use shadelab_core::{
    Camera, Interpolation, Light, Lighting, Material, Outputs, PolygonMode, Projection,
    RenderOptions, Renderer, Scene, Shading,
};
use shadelab_mesh::generate::generate;

/// A generator mesh seen from `eye` toward the origin, lit by one directional light.
pub(crate) fn scene(name: &str, eye: Vec3, projection: Projection, near: f32) -> Scene {
    let g = generate(name).unwrap();
    let camera = Camera::new(eye, Vec3::ZERO, Vec3::Y, projection, near, 20.0).unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(Vec3::new(1.0, 2.0, 3.0), Vec3::ONE).unwrap()],
        ..Default::default()
    };
    Scene::single(g.mesh, Material::PLASTIC, camera, lighting, 96, 80)
}

/// The report with every float's bits (`{:?}` of an `f64`/`f32` reads back as the same value,
/// and tells −0 from +0), the per-pixel maps included.
fn bits(r: &analyze_perspective::Report) -> String {
    format!("{r:?}")
}

#[test]
fn a_given_frame_gives_the_bits_of_the_analyzers_own_renders() {
    let fov = |d: f32| Projection::Perspective {
        fovy: d.to_radians(),
    };
    let scenes = [
        // A floor running from the near plane away (pieces clipped at the near plane).
        (
            "plane-6x6",
            scene("plane-6x6", Vec3::new(0.0, -1.3, 0.25), fov(90.0), 0.05),
        ),
        (
            "uv-sphere-16x8",
            scene("uv-sphere-16x8", Vec3::new(0.5, 0.8, 1.6), fov(60.0), 0.05),
        ),
        (
            "torus-16x8",
            scene("torus-16x8", Vec3::new(0.0, 0.6, 1.6), fov(70.0), 0.05),
        ),
        // Quads, for the scanline polygon mode.
        (
            "cube",
            scene("cube", Vec3::new(1.4, 1.1, 2.0), fov(50.0), 0.05),
        ),
        (
            "uv-sphere-16x8 orthographic",
            scene(
                "uv-sphere-16x8",
                Vec3::new(0.3, 0.4, 3.0),
                Projection::Orthographic { height: 2.5 },
                0.05,
            ),
        ),
    ];
    let mut used = 0;
    for (name, sc) in &scenes {
        for polygon_mode in [PolygonMode::Triangulate, PolygonMode::Scanline] {
            for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
                for interpolation in [Interpolation::Perspective, Interpolation::Affine] {
                    let options = RenderOptions {
                        shading,
                        interpolation,
                        polygon_mode,
                        ..RenderOptions::DEFAULT
                    };
                    let input = Input {
                        name: name.to_string(),
                        scene: sc.clone(),
                        options,
                    };
                    let own = analyze(&input, &Config::DEFAULT).unwrap();
                    let prepared = prepare(&input);
                    for outputs in [
                        Outputs::ALL,
                        Outputs {
                            rgb8: true,
                            ..Outputs::ALL
                        },
                    ] {
                        let frame = Renderer::with_outputs(outputs)
                            .render(&prepared.scene, &options)
                            .unwrap();
                        let given =
                            analyze_prepared(&input, &Config::DEFAULT, &prepared, Some(&frame))
                                .unwrap();
                        assert_eq!(
                            bits(&given),
                            bits(&own),
                            "{name}, {shading:?}, {interpolation:?}, {polygon_mode:?}"
                        );
                    }
                    used += usize::from(shading != Shading::Flat);
                }
            }
        }
    }
    assert!(used > 0);
}

#[test]
fn a_frame_that_is_not_one_of_the_four_renders_is_not_used() {
    let sc = scene(
        "uv-sphere-16x8",
        Vec3::new(0.5, 0.8, 1.6),
        Projection::Perspective {
            fovy: 60f32.to_radians(),
        },
        0.05,
    );
    let options = RenderOptions {
        shading: Shading::Gouraud,
        ..RenderOptions::DEFAULT
    };
    let input = Input {
        name: "sphere".into(),
        scene: sc.clone(),
        options,
    };
    let own = analyze(&input, &Config::DEFAULT).unwrap();
    let prepared = prepare(&input);
    // A render without the colour buffer, one of another size, and one of another scene (the
    // attribute missing) under options the analyzer does not render (flat shading).
    let no_colour = Renderer::with_outputs(Outputs::PNG)
        .render(&prepared.scene, &options)
        .unwrap();
    let mut small = prepared.scene.clone();
    small.width = 48;
    let other_size = Renderer::new().render(&small, &options).unwrap();
    let flat_options = RenderOptions {
        shading: Shading::Flat,
        ..options
    };
    let flat_input = Input {
        options: flat_options,
        ..input.clone()
    };
    let flat_own = analyze(&flat_input, &Config::DEFAULT).unwrap();
    let flat = Renderer::new().render(&sc, &flat_options).unwrap();
    for (what, frame) in [("no colour", &no_colour), ("another size", &other_size)] {
        let r = analyze_prepared(&input, &Config::DEFAULT, &prepared, Some(frame)).unwrap();
        assert_eq!(bits(&r), bits(&own), "{what}");
    }
    let r = analyze_prepared(
        &flat_input,
        &Config::DEFAULT,
        &prepare(&flat_input),
        Some(&flat),
    )
    .unwrap();
    assert_eq!(bits(&r), bits(&flat_own), "flat");
    // The flat report is the Gouraud view's: the analyzer's renders do not depend on the view's
    // shading.
    assert_eq!(bits(&flat_own), bits(&own));
}

/// The four variants rendered by the caller into buffers it keeps (`Renderer::render_into`,
/// over frames of other sizes and scenes) give, through `analyze_renders`, the bits of
/// `analyze`'s own renders; a render of another size or without a buffer read is refused.
#[test]
fn renders_into_kept_buffers_give_the_bits_of_the_analyzers_own() {
    use analyze_perspective::{Error, Variant, analyze_renders, render_variant};
    use shadelab_core::RenderOutput;
    let fov = |d: f32| Projection::Perspective {
        fovy: d.to_radians(),
    };
    let mut wide = scene("torus-16x8", Vec3::new(0.0, 0.6, 1.6), fov(70.0), 0.05);
    (wide.width, wide.height) = (120, 64);
    let scenes = [
        scene("plane-6x6", Vec3::new(0.0, -1.3, 0.25), fov(90.0), 0.05),
        wide,
        scene("cube", Vec3::new(1.4, 1.1, 2.0), fov(50.0), 0.05),
        scene("uv-sphere-16x8", Vec3::new(0.5, 0.8, 1.6), fov(60.0), 0.05),
    ];
    let mut renderers = Variant::ALL.map(|v| Renderer::with_outputs(v.outputs()));
    let mut kept: [Option<RenderOutput>; 4] = Default::default();
    for sc in &scenes {
        for polygon_mode in [PolygonMode::Triangulate, PolygonMode::Scanline] {
            for interpolation in [Interpolation::Perspective, Interpolation::Affine] {
                let options = RenderOptions {
                    interpolation,
                    polygon_mode,
                    ..RenderOptions::DEFAULT
                };
                let input = Input {
                    name: "kept".into(),
                    scene: sc.clone(),
                    options,
                };
                let own = analyze(&input, &Config::DEFAULT).unwrap();
                let prepared = prepare(&input);
                for ((r, out), v) in renderers.iter_mut().zip(&mut kept).zip(Variant::ALL) {
                    let o = v.options(&options);
                    match out {
                        Some(out) => r.render_into(&prepared.scene, &o, out).unwrap(),
                        None => *out = Some(r.render(&prepared.scene, &o).unwrap()),
                    }
                }
                let [Some(gp), Some(ga), Some(pp), Some(pa)] = &kept else {
                    unreachable!()
                };
                let given =
                    analyze_renders(&input, &Config::DEFAULT, &prepared, [gp, ga, pp, pa]).unwrap();
                assert_eq!(
                    bits(&given),
                    bits(&own),
                    "{polygon_mode:?} {interpolation:?}"
                );
                // `render_variant` is the analyzer's own render.
                let fresh =
                    Variant::ALL.map(|v| render_variant(&prepared.scene, &options, v).unwrap());
                let [a, b, c, d] = &fresh;
                let again =
                    analyze_renders(&input, &Config::DEFAULT, &prepared, [a, b, c, d]).unwrap();
                assert_eq!(bits(&again), bits(&own));
            }
        }
    }
    // Refused: a Gouraud render without the scalar buffer, a Phong one of another size.
    let input = Input {
        name: "refused".into(),
        scene: scenes[3].clone(),
        options: RenderOptions::DEFAULT,
    };
    let prepared = prepare(&input);
    let fresh = Variant::ALL.map(|v| render_variant(&prepared.scene, &input.options, v).unwrap());
    let exr = Renderer::with_outputs(Outputs::EXR)
        .render(
            &prepared.scene,
            &Variant::GouraudAffine.options(&input.options),
        )
        .unwrap();
    let mut small = prepared.scene.clone();
    small.width = 40;
    let small = render_variant(&small, &input.options, Variant::PhongAffine).unwrap();
    let [a, b, c, d] = &fresh;
    for renders in [[a, &exr, c, d], [a, b, c, &small]] {
        let e = analyze_renders(&input, &Config::DEFAULT, &prepared, renders).unwrap_err();
        assert!(matches!(e, Error::NotTheRender { .. }), "{e}");
    }
}
