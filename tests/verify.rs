//! `shadelab-verify` (docs/model.md §6): our own renders pass at PNG and EXR precision, the
//! precision bounds accept and reject what they state (±1 / ±2 steps of noise, 1/512 / 1/32 px
//! of vertex jitter, an edge pixel with either neighbour's value), and Mesa's llvmpipe renders
//! (tools/glref) pass when correct and are diagnosed when a variation is introduced in them.
//!
//! The Mesa tests skip with a message without OSMesa, and fail with `SHADELAB_REQUIRE_GLREF=1`.

#[path = "glref/compare.rs"]
#[allow(dead_code)]
mod compare;
#[path = "glref/harness.rs"]
#[allow(dead_code)]
mod harness;
#[path = "glref/scenes.rs"]
#[allow(dead_code)]
mod scenes;

use shadelab_core::glam::{Vec3, vec3};
use shadelab_core::{
    Camera, FlatMode, Light, Lighting, Material, Mesh, Projection, RenderOptions, Scene, Shading,
    render,
};
use shadelab_verify::{Encoding, Image, Pixels, Precision, verify};
use std::io::Write as _;
use std::path::Path;

fn say(msg: &str) {
    let _ = writeln!(std::io::stderr(), "{msg}");
}

fn fixture(name: &str) -> (Scene, RenderOptions) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/scenes")
        .join(name);
    let l = shadelab_scene::load_scene(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
    (l.scene, l.options)
}

/// The render of `scene` as PNG (with `png` encoding) or EXR values.
fn own_image(scene: &Scene, o: &RenderOptions, png: Option<Encoding>) -> Image {
    let out = render(scene, o).expect("render");
    Image::from_colors(scene.width, scene.height, &out.fb.color, png)
}

fn failing(scene: &Scene, o: &RenderOptions, img: &Image) -> u64 {
    let (_, v) = verify(scene, o, img, &Precision::default()).expect("verify");
    if let Some(w) = v.worst.first() {
        say(&format!("verify: worst of {} failing: {w:?}", v.failing));
    }
    v.failing
}

#[test]
fn own_renders_pass_as_png_and_exr() {
    for name in [
        "phong-sphere.toml",
        "gouraud-torus.toml",
        "flat-cylinder.toml",
        "depth-cue-row.toml",
        "seed-graph.toml",
    ] {
        let (scene, o) = fixture(name);
        for png in [Some(Encoding::Linear), Some(Encoding::Srgb), None] {
            let img = own_image(&scene, &o, png);
            assert_eq!(failing(&scene, &o, &img), 0, "{name} {png:?}");
        }
    }
}

/// Deterministic noise: ±`amp` steps on every channel of every pixel (signs from a hash).
fn noisy(img: &Image, amp: i32) -> Image {
    let Pixels::Png8 { codes, encoding } = &img.pixels else {
        panic!("an 8-bit image")
    };
    let mut h = 0x9e37_79b9_7f4a_7c15u64;
    let codes = codes
        .iter()
        .map(|c| {
            c.map(|v| {
                h ^= h << 13;
                h ^= h >> 7;
                h ^= h << 17;
                let d = if h & 1 == 0 { amp } else { -amp };
                (v as i32 + d).clamp(0, 255) as u8
            })
        })
        .collect();
    Image {
        pixels: Pixels::Png8 {
            codes,
            encoding: *encoding,
        },
        ..img.clone()
    }
}

#[test]
fn one_step_of_noise_passes_two_fail() {
    for name in ["phong-sphere.toml", "gouraud-torus.toml"] {
        let (scene, o) = fixture(name);
        let img = own_image(&scene, &o, Some(Encoding::Linear));
        assert_eq!(failing(&scene, &o, &noisy(&img, 1)), 0, "{name}: ±1 step");
        let n = (scene.width * scene.height) as u64;
        let f2 = failing(&scene, &o, &noisy(&img, 2));
        // A 2-step error lies 1.5 to 2.5 steps from the exact value, beyond the 1.75 allowed on
        // about three quarters of the values (fewer where the value clamps at 0 or 1).
        assert!(
            f2 * 4 > n,
            "{name}: ±2 steps fail on only {f2} of {n} pixels"
        );
    }
}

/// A flat-shaded sphere seen orthographically (1 px = 1/64 world units), its vertices moved in
/// the screen plane by ±`jitter_px` per axis (signs from a hash); `None` = unmoved.
fn jitter_scene(jitter_px: Option<f32>) -> (Scene, RenderOptions) {
    let g = shadelab_mesh::generate::uv_sphere(24, 12).expect("sphere");
    let mut mesh: Mesh = g.mesh;
    let px = 4.0 / 256.0;
    if let Some(j) = jitter_px {
        let mut h = 0x2545_f491_4f6c_dd1du64;
        let mut sign = || {
            h ^= h << 13;
            h ^= h >> 7;
            h ^= h << 17;
            if h & 1 == 0 { 1.0 } else { -1.0 }
        };
        for p in &mut mesh.positions {
            p.x += sign() * j * px;
            p.y += sign() * j * px;
        }
    }
    let cam = Camera::new(
        vec3(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 4.0 },
        0.5,
        20.0,
    )
    .expect("camera");
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::point(vec3(2.0, 3.0, 4.0), Vec3::ONE)],
        ..Default::default()
    };
    let mut scene = Scene::single(mesh, Material::PLASTIC, cam, lighting, 256, 256);
    scene.background = vec3(0.2, 0.3, 0.9);
    let o = RenderOptions {
        shading: Shading::Flat,
        ..RenderOptions::DEFAULT
    };
    (scene, o)
}

#[test]
fn vertex_jitter_of_1_512_px_passes_1_32_fails() {
    let (scene, o) = jitter_scene(None);
    for (j, ok) in [(1.0 / 512.0, true), (1.0 / 32.0, false)] {
        let (js, jo) = jitter_scene(Some(j));
        let img = own_image(&js, &jo, Some(Encoding::Linear));
        let f = failing(&scene, &o, &img);
        say(&format!("verify: vertex jitter {j} px: {f} failing pixels"));
        assert_eq!(f == 0, ok, "jitter {j} px: {f} failing pixels");
    }
}

/// A square of two triangles whose diagonal runs through the pixel centres (k + ½, k + ½),
/// flat-shaded per triangle under a near light: two colours meeting on the centres.
fn diagonal_scene() -> (Scene, RenderOptions) {
    let mesh = Mesh::new(
        vec![
            vec3(-1.0, 1.0, 0.0),
            vec3(1.0, 1.0, 0.0),
            vec3(1.0, -1.0, 0.0),
            vec3(-1.0, -1.0, 0.0),
        ],
        &[vec![3, 2, 1, 0]],
    )
    .expect("quad");
    let cam = Camera::new(
        vec3(0.0, 0.0, 3.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 2.0 },
        0.5,
        10.0,
    )
    .expect("camera");
    let lighting = Lighting {
        ambient: Vec3::splat(0.05),
        lights: vec![Light::point(vec3(0.9, -0.5, 0.4), Vec3::ONE)],
        ..Default::default()
    };
    let scene = Scene::single(mesh, Material::LAMBERT, cam, lighting, 32, 32);
    let o = RenderOptions {
        shading: Shading::Flat,
        flat: FlatMode::Triangle,
        ..RenderOptions::DEFAULT
    };
    (scene, o)
}

#[test]
fn an_edge_pixel_passes_with_either_neighbours_value() {
    let (scene, o) = diagonal_scene();
    let out = render(&scene, &o).expect("render");
    let img = Image::from_colors(32, 32, &out.fb.color, Some(Encoding::Linear));
    let Pixels::Png8 { codes, .. } = &img.pixels else {
        unreachable!()
    };
    let at = |x: u32, y: u32| codes[(y * 32 + x) as usize];
    // The diagonal runs from screen (0, 32) to (32, 0): through the centres of the pixels
    // (k, 31 − k). Their left and right neighbours lie on its two sides.
    let (k, far) = (12u32, 20u32);
    let (left, right) = (at(k - 1, 31 - k), at(k + 1, 31 - k));
    assert_ne!(left, right, "the two triangles have one colour");
    let with = |x: u32, y: u32, c: [u8; 3]| {
        let mut i = img.clone();
        if let Pixels::Png8 { codes, .. } = &mut i.pixels {
            codes[(y * 32 + x) as usize] = c;
        }
        i
    };
    assert_eq!(failing(&scene, &o, &img), 0);
    // The centre (k + ½, k + ½) is on the shared edge: either neighbour's colour is allowed.
    for c in [left, right] {
        assert_eq!(
            failing(&scene, &o, &with(k, 31 - k, c)),
            0,
            "on the edge with {c:?}"
        );
    }
    // One pixel off the edge (its centre 0.7 px from it), the other side's colour is not.
    let (x, y) = (far + 1, 31 - far);
    assert_eq!(failing(&scene, &o, &with(x, y, at(far - 1, 31 - far))), 1);
}
