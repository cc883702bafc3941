//! The verifier's own rules: quantisation bounds of each format, the precision checks, the image
//! transforms of the diagnosis, and scanline polygons and flat per triangle on quads diagnosed
//! from the core's own renders (tests/verify.rs diagnoses them from Mesa's too).

use shadelab_core::glam::{Vec3, vec3};
use shadelab_core::{
    Camera, FlatMode, Light, Lighting, Material, Mesh, PolygonMode, Projection, RenderOptions,
    Scene, Shading, render,
};
use shadelab_verify::{
    DEFAULT_LIGHTING_TOL, Encoding, Error, HALF_REL, Image, Pixels, Precision, Variation, diagnose,
    verify,
};

/// One big quad, seen at an angle under a near light: Gouraud across it shows how it is split.
fn quad_scene() -> Scene {
    let mesh = Mesh::new(
        vec![
            vec3(-1.0, -1.0, 0.0),
            vec3(1.0, -1.0, 0.0),
            vec3(1.2, 1.1, 0.3),
            vec3(-0.9, 1.0, -0.2),
        ],
        &[vec![0, 1, 2, 3]],
    )
    .expect("quad");
    let cam = Camera::new(
        vec3(0.3, -0.8, 3.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective {
            fovy: 50f32.to_radians(),
        },
        0.5,
        10.0,
    )
    .expect("camera");
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::point(vec3(0.9, 0.8, 0.7), Vec3::ONE)],
        ..Default::default()
    };
    Scene::single(mesh, Material::PLASTIC, cam, lighting, 96, 80)
}

fn image_of(scene: &Scene, o: &RenderOptions, png: Option<Encoding>) -> Image {
    let out = render(scene, o).expect("render");
    Image::from_colors(scene.width, scene.height, &out.fb.color, png)
}

fn constant(scene: &Scene, pixels: Pixels) -> (Scene, Image) {
    (
        scene.clone(),
        Image {
            width: scene.width,
            height: scene.height,
            pixels,
        },
    )
}

#[test]
fn png_and_exr_bounds_at_the_background() {
    // An empty scene: every pixel is the background (0.5, 0.5, 0.5).
    let mut scene = quad_scene();
    scene.graph.nodes.clear();
    scene.background = Vec3::splat(0.5);
    let n = (scene.width * scene.height) as usize;
    let o = RenderOptions::DEFAULT;
    let p = Precision::default();
    let fails = |img: &Image| verify(&scene, &o, img, &p).expect("verify").1.failing;
    // 8 bits: 127.5 ± (0.5 + 1.25) steps, so 126 to 129 pass and 125, 130 fail.
    for (code, ok) in [(125u8, false), (126, true), (129, true), (130, false)] {
        let (_, img) = constant(
            &scene,
            Pixels::Png8 {
                codes: vec![[code; 3]; n],
                encoding: Encoding::Linear,
            },
        );
        assert_eq!(fails(&img) == 0, ok, "code {code}");
    }
    // EXR: up to (0.5 + tol), widened by half-float rounding of that bound.
    let edge = (0.5 + DEFAULT_LIGHTING_TOL) * (1.0 + HALF_REL);
    for (v, ok) in [(edge - 1e-5, true), (edge + 1e-5, false)] {
        let (_, img) = constant(&scene, Pixels::Exr(vec![Vec3::splat(v); n]));
        assert_eq!(fails(&img) == 0, ok, "value {v}");
    }
    let (_, img) = constant(&scene, Pixels::Exr(vec![Vec3::NAN; n]));
    assert_eq!(fails(&img), n as u64, "NaN never passes");
}

#[test]
fn values_above_one_do_not_absorb_the_tolerance() {
    // Background 3.0 stores as 255; 253 is 2 steps below the clamp and fails.
    let mut scene = quad_scene();
    scene.graph.nodes.clear();
    scene.background = Vec3::splat(3.0);
    let n = (scene.width * scene.height) as usize;
    let o = RenderOptions::DEFAULT;
    let p = Precision::default();
    for (code, ok) in [(255u8, true), (254, true), (253, false)] {
        let (_, img) = constant(
            &scene,
            Pixels::Png8 {
                codes: vec![[code; 3]; n],
                encoding: Encoding::Linear,
            },
        );
        let failing = verify(&scene, &o, &img, &p).expect("verify").1.failing;
        assert_eq!(failing == 0, ok, "code {code}");
    }
}

#[test]
fn bad_precision_and_sizes_are_errors() {
    let scene = quad_scene();
    let o = RenderOptions::DEFAULT;
    let img = image_of(&scene, &o, None);
    for p in [
        Precision {
            edge_px: -1.0,
            ..Precision::default()
        },
        Precision {
            position_px: f64::NAN,
            ..Precision::default()
        },
        Precision {
            edge_px: 0.75,
            ..Precision::default()
        },
    ] {
        assert!(matches!(
            verify(&scene, &o, &img, &p),
            Err(Error::Precision { .. })
        ));
    }
    let small = Image {
        width: 10,
        ..img.clone()
    };
    let e = verify(&scene, &o, &small, &Precision::default())
        .err()
        .expect("size");
    assert!(e.to_string().contains("10×80"), "{e}");
    let short = Image {
        pixels: Pixels::Exr(vec![Vec3::ZERO; 5]),
        ..img
    };
    assert!(matches!(
        verify(&scene, &o, &short, &Precision::default()),
        Err(Error::BadImage { got: 5, .. })
    ));
}

#[test]
fn flipped_twice_is_the_image() {
    let scene = quad_scene();
    let img = image_of(&scene, &RenderOptions::DEFAULT, Some(Encoding::Linear));
    assert_ne!(img.flipped(), img);
    assert_eq!(img.flipped().flipped(), img);
    assert_eq!(img.other_encoding().other_encoding(), img);
}

/// The core's own render under `wrong` verified against `right`: diagnosed as `want`.
fn diagnosed(scene: &Scene, right: &RenderOptions, wrong: &RenderOptions, want: Variation) {
    let img = image_of(scene, wrong, None);
    let p = Precision::default();
    let (_, v) = verify(scene, right, &img, &p).expect("verify");
    assert!(v.failing > 0, "{want:?}: the image passes");
    let d = diagnose(scene, right, &img, &p, &v).expect("diagnose");
    let best = d.best.as_ref().expect(&d.sentence);
    assert_eq!(best.variations, vec![want], "{}", d.sentence);
    assert!(best.share > 0.9, "{}", d.sentence);
}

#[test]
fn scanline_polygons_and_flat_per_triangle_are_diagnosed() {
    let scene = quad_scene();
    let gouraud = RenderOptions {
        shading: Shading::Gouraud,
        ..RenderOptions::DEFAULT
    };
    diagnosed(
        &scene,
        &gouraud,
        &RenderOptions {
            polygon_mode: PolygonMode::Scanline,
            ..gouraud
        },
        Variation::ScanlinePolygons,
    );
    let flat = RenderOptions {
        shading: Shading::Flat,
        ..RenderOptions::DEFAULT
    };
    diagnosed(
        &scene,
        &flat,
        &RenderOptions {
            flat: FlatMode::Triangle,
            ..flat
        },
        Variation::FlatPerTriangle,
    );
}
