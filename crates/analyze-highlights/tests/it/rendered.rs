//! Renders made by the caller into buffers it keeps (`Renderer::render_into`, over frames of
//! other sizes and scenes) give, through `analyze_rendered`, the report `analyze` makes with its
//! own renders, bit for bit; renders that are not of the scene's size are refused.

use analyze_highlights::{
    Component, Config, Error, Input, Maps, Parts, RENDER_OUTPUTS, analyze, analyze_rendered,
    analyze_rendered_parts, check, render_options, render_scene,
};
use glam::Vec3;
use shadelab_core::{
    Camera, DepthCue, Light, Lighting, Material, PolygonMode, Projection, RenderOptions,
    RenderOutput, Renderer, Scene, Shading, Specular,
};
use shadelab_mesh::generate::generate;

fn scene(name: &str, eye: Vec3, projection: Projection, size: (u32, u32)) -> Scene {
    let camera = Camera::new(eye, Vec3::ZERO, Vec3::Y, projection, 0.1, 20.0).unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(Vec3::new(-0.4, 0.5, 0.768), Vec3::ONE).unwrap()],
        specular: Specular::Phong,
        depth_cue: None,
    };
    let material = Material {
        n: 40.0,
        ..Material::PLASTIC
    };
    Scene::single(
        generate(name).unwrap().mesh,
        material,
        camera,
        lighting,
        size.0,
        size.1,
    )
}

/// The report with every float's bits (`{:?}` of an `f64`/`f32` reads back as the same value,
/// and tells −0 from +0), the per-pixel maps included.
fn bits(r: &analyze_highlights::Report) -> String {
    format!("{r:?}")
}

#[test]
fn renders_into_kept_buffers_give_the_bits_of_the_analyzers_own() {
    let fov = Projection::Perspective {
        fovy: 40f32.to_radians(),
    };
    let mut cued = scene("torus-16x8", Vec3::new(0.3, 1.2, 2.6), fov, (90, 70));
    cued.lighting.depth_cue = Some(DepthCue {
        z_front: 1.5,
        z_back: 4.0,
        s_front: 1.0,
        s_back: 0.3,
        color: Vec3::splat(0.05),
    });
    cued.materials[0].ks = Vec3::splat(1.6);
    let scenes = [
        scene("uv-sphere-16x8", Vec3::new(0.2, 0.3, 3.0), fov, (96, 80)),
        scene(
            "uv-sphere-12x6",
            Vec3::new(0.0, 0.0, 4.0),
            Projection::Orthographic { height: 2.5 },
            (61, 61),
        ),
        cued,
        scene("cube", Vec3::new(1.4, 1.1, 2.0), fov, (96, 80)),
    ];
    let mut renderers = [(); 2].map(|()| Renderer::with_outputs(RENDER_OUTPUTS));
    let mut kept: [Option<RenderOutput>; 2] = [None, None];
    let mut compared = 0;
    for sc in &scenes {
        for polygon_mode in [PolygonMode::Triangulate, PolygonMode::Scanline] {
            for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
                for component in [Component::Specular, Component::Total] {
                    let input = Input {
                        scene: sc.clone(),
                        options: RenderOptions {
                            shading,
                            polygon_mode,
                            ..RenderOptions::DEFAULT
                        },
                    };
                    let cfg = Config {
                        component,
                        ..Config::DEFAULT
                    };
                    let own = analyze(&input, &cfg);
                    check(&input, &cfg).unwrap();
                    let s = render_scene(&input.scene, &cfg);
                    for ((r, out), m) in renderers
                        .iter_mut()
                        .zip(&mut kept)
                        .zip([Shading::Phong, Shading::Gouraud])
                    {
                        let o = render_options(&input.options, m);
                        match out {
                            Some(out) => r.render_into(&s, &o, out).unwrap(),
                            None => *out = Some(r.render(&s, &o).unwrap()),
                        }
                    }
                    let [Some(p), Some(g)] = &kept else {
                        unreachable!()
                    };
                    let given = analyze_rendered(&input, &cfg, p, g);
                    // The figures alone: the report without its records and maps.
                    let figures = analyze_rendered_parts(&input, &cfg, p, g, Parts::FIGURES);
                    let without_parts = |r: &analyze_highlights::Report| {
                        let mut r = r.clone();
                        r.triangles.clear();
                        r.maps = Maps::default();
                        bits(&r)
                    };
                    match (own, given, figures) {
                        (Ok(own), Ok(given), Ok(figures)) => {
                            assert_eq!(bits(&given), bits(&own), "{polygon_mode:?} {shading:?}");
                            assert!(figures.triangles.is_empty());
                            assert_eq!(figures.maps, Maps::default());
                            assert_eq!(
                                bits(&figures),
                                without_parts(&own),
                                "{polygon_mode:?} {shading:?}"
                            );
                            compared += 1;
                        }
                        (own, given, figures) => {
                            let own = own.map(|r| bits(&r)).map_err(|e| e.to_string());
                            assert_eq!(own, given.map(|r| bits(&r)).map_err(|e| e.to_string()));
                            assert_eq!(
                                own.map(|_| ()),
                                figures.map(|_| ()).map_err(|e| e.to_string())
                            );
                        }
                    }
                }
            }
        }
    }
    assert!(compared >= 40, "{compared} reports compared");
}

#[test]
fn renders_of_another_size_are_refused_and_checks_come_first() {
    let fov = Projection::Perspective {
        fovy: 40f32.to_radians(),
    };
    let sc = scene("uv-sphere-16x8", Vec3::new(0.2, 0.3, 3.0), fov, (64, 48));
    let input = Input {
        scene: sc.clone(),
        options: RenderOptions::DEFAULT,
    };
    let cfg = Config::DEFAULT;
    let s = render_scene(&sc, &cfg);
    let mut small = s.clone();
    small.width = 32;
    let render = |s: &Scene, m| {
        Renderer::with_outputs(RENDER_OUTPUTS)
            .render(s, &render_options(&input.options, m))
            .unwrap()
    };
    let (p, g) = (render(&s, Shading::Phong), render(&s, Shading::Gouraud));
    let p_small = render(&small, Shading::Phong);
    let png_only = Renderer::with_outputs(shadelab_core::Outputs::PNG)
        .render(&s, &render_options(&input.options, Shading::Gouraud))
        .unwrap();
    for (p, g) in [(&p_small, &g), (&p, &png_only)] {
        let e = analyze_rendered(&input, &cfg, p, g).unwrap_err();
        assert!(matches!(e, Error::NotTheRender { .. }), "{e}");
    }
    // Without a light: the error `analyze` gives, before any render is read.
    let mut unlit = input.clone();
    unlit.scene.lighting.lights.clear();
    let own = analyze(&unlit, &cfg).unwrap_err().to_string();
    assert_eq!(check(&unlit, &cfg).unwrap_err().to_string(), own);
    assert_eq!(
        analyze_rendered(&unlit, &cfg, &p_small, &g)
            .unwrap_err()
            .to_string(),
        own
    );
}

/// The maps are those of a plain pass over every pixel of the two renders: luminance where the
/// render covers the pixel (NaN elsewhere), and each Phong-covered pixel's primitive's `missed`.
#[test]
fn the_maps_are_those_of_a_pass_over_every_pixel() {
    let fov = Projection::Perspective {
        fovy: 40f32.to_radians(),
    };
    for sc in [
        scene("uv-sphere-16x8", Vec3::new(0.2, 0.3, 3.0), fov, (96, 80)),
        scene("torus-16x8", Vec3::new(0.3, 1.2, 2.6), fov, (90, 70)),
    ] {
        let input = Input {
            scene: sc,
            options: RenderOptions::DEFAULT,
        };
        let cfg = Config::DEFAULT;
        let r = analyze(&input, &cfg).unwrap();
        let s = render_scene(&input.scene, &cfg);
        let render = |m| {
            Renderer::with_outputs(RENDER_OUTPUTS)
                .render(&s, &render_options(&input.options, m))
                .unwrap()
        };
        let (p, g) = (render(Shading::Phong), render(Shading::Gouraud));
        let lum = |o: &RenderOutput| -> Vec<u32> {
            o.fb.color
                .iter()
                .zip(&o.fb.prim)
                .map(|(&c, &q)| {
                    if q == shadelab_core::NO_PRIM {
                        f32::NAN
                    } else {
                        shadelab_core::buffers::luminance(c)
                    }
                })
                .map(f32::to_bits)
                .collect()
        };
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&r.maps.phong), lum(&p));
        assert_eq!(bits(&r.maps.gouraud), lum(&g));
        let covered = p.fb.covered_pixels();
        assert!(covered > 1000, "{covered}");
        for (i, &q) in p.fb.prim.iter().enumerate() {
            let m = r.maps.missed[i];
            if q == shadelab_core::NO_PRIM {
                assert!(m.is_nan());
            } else if let Some(t) = r.triangles.iter().find(|t| t.prim == q) {
                assert_eq!(m.to_bits(), (t.missed as f32).to_bits());
            }
        }
    }
}
