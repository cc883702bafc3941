//! The named conventions of the core (docs/model.md §1–3), each against its closed form on a
//! scene where it is exact: a unit square in z = 0 under a directional light, seen along −z by
//! an orthographic camera (so V = +z and every pixel's model value is known in closed form).

use shadelab_core::glam::{Vec3, vec3};
use shadelab_core::illum::light_term_with;
use shadelab_core::{
    AmbientTerm, Camera, DepthCue, DepthCueDistance, Diagonal, Light, Lighting, Material, Mesh,
    ModelRules, NO_PRIM, PhongNormals, PixelCentre, Projection, RenderOptions, Scene, Shading,
    Specular, SpecularGate, TwoSided, render,
};

/// Slack for a value the renderer computes in f32 through the same operations as the closed
/// form, in another order: a few ulps of values ≤ 2.
const F32_SLACK: f32 = 1e-6;

/// The square (−1, −1)–(1, 1) in z = 0, wound counter-clockwise seen from +z (`ccw`) or
/// clockwise, with normals +z either way.
fn square(ccw: bool) -> Mesh {
    let mut p = vec![
        vec3(-1.0, -1.0, 0.0),
        vec3(1.0, -1.0, 0.0),
        vec3(1.0, 1.0, 0.0),
        vec3(-1.0, 1.0, 0.0),
    ];
    if !ccw {
        p.reverse();
    }
    let mut m = Mesh::new(p, &[vec![0, 1, 2, 3]]).expect("square");
    m.normals = vec![Vec3::Z; 4];
    m
}

fn scene(mesh: Mesh, to_light: Vec3, m: Material) -> Scene {
    let cam = Camera::new(
        vec3(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 4.0 },
        0.5,
        10.0,
    )
    .expect("camera");
    let lighting = Lighting {
        ambient: Vec3::splat(0.25),
        lights: vec![Light::directional(to_light, Vec3::ONE).expect("light")],
        ..Default::default()
    };
    Scene::single(mesh, m, cam, lighting, 32, 32)
}

/// The colour at the image centre.
fn centre(scene: &Scene, o: &RenderOptions) -> Vec3 {
    let out = render(scene, o).expect("render");
    let i = out.fb.index(16, 16);
    assert_ne!(out.fb.prim[i], NO_PRIM, "the square covers the centre");
    out.fb.color[i]
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() <= F32_SLACK
}

/// Specular gate: where N·L < 0 but R·V > 0, the default adds nothing and `Always` adds
/// k_s (R·V)^n (diffuse stays 0).
#[test]
fn specular_gate_always_adds_the_specular_term_where_unlit() {
    let m = Material::PLASTIC;
    let n = Vec3::Z;
    let l = vec3(0.0, 0.6, -0.8);
    let v = vec3(0.0, -0.6, 0.8);
    let r = 2.0 * n.dot(l) * n - l;
    let want = m.ks * r.dot(v).powf(m.n);
    assert_eq!(
        light_term_with(&m, Specular::Phong, SpecularGate::LitOnly, n, l, v),
        Vec3::ZERO
    );
    let got = light_term_with(&m, Specular::Phong, SpecularGate::Always, n, l, v);
    assert!(close(got, want), "{got} vs {want}");
}

/// Ambient term: with the light turned away, the square is I_a k_a O_d by default and I_a k_a
/// without the object colour.
#[test]
fn ambient_without_object_color_is_ia_ka() {
    let m = Material {
        od: vec3(1.0, 0.5, 0.25),
        ..Material::PLASTIC
    };
    let s = scene(square(true), Vec3::NEG_Z, m);
    let o = RenderOptions::DEFAULT.with_shading(Shading::Phong);
    assert!(close(centre(&s, &o), 0.25 * m.ka * m.od));
    let mut without = o;
    without.rules = ModelRules {
        ambient: AmbientTerm::WithoutObjectColor,
        ..ModelRules::DEFAULT
    };
    assert!(close(centre(&s, &without), 0.25 * m.ka));
}

/// Two-sided lighting: the clockwise square shows its back to the eye, with the light behind it.
/// Its vertex normals (+z) face the eye, so Gouraud and Phong leave it unlit one-sided and light
/// it (k_d O_d, N·L = 1) two-sided with the flipped normal; its facet normal (the Newell normal
/// of its winding, −z) faces the light, so flat shading does the reverse.
#[test]
fn two_sided_lights_back_faces_with_the_flipped_normal() {
    let m = Material::LAMBERT;
    let to_light = vec3(0.0, 0.0, -1.0);
    let s = scene(square(false), to_light, m);
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let (unlit, lit) = (Vec3::ZERO, m.kd * m.od);
        let (want_one, want_two) = if shading == Shading::Flat {
            (lit, unlit)
        } else {
            (unlit, lit)
        };
        let one = RenderOptions::DEFAULT.with_shading(shading);
        assert!(close(centre(&s, &one), want_one), "{shading:?} one-sided");
        let two = RenderOptions {
            two_sided: TwoSided::On,
            ..one
        };
        let out = render(&s, &two).expect("render");
        assert!(out.primitives.iter().all(|p| p.back_facing));
        assert!(close(centre(&s, &two), want_two), "{shading:?} two-sided");
        // The counter-clockwise square faces the eye: no primitive is a back face.
        let front = scene(square(true), to_light, m);
        let out = render(&front, &two).expect("render");
        assert!(out.primitives.iter().all(|p| !p.back_facing));
    }
}

/// Unnormalised Phong normals: between the vertex normals +x and +z tilted towards each other,
/// the interpolated normal at the centre of a quad whose left and right edges carry them is
/// their average, of length cos 45°; the diffuse value shrinks by that factor.
#[test]
fn unnormalized_phong_normals_shorten_the_diffuse_term() {
    let mut mesh = square(true);
    let (a, b) = (
        vec3(-1.0, 0.0, 1.0).normalize(),
        vec3(1.0, 0.0, 1.0).normalize(),
    );
    mesh.normals = vec![a, b, b, a];
    let s = scene(mesh, Vec3::Z, Material::LAMBERT);
    let o = RenderOptions::DEFAULT.with_shading(Shading::Phong);
    let renorm = centre(&s, &o);
    let raw = centre(
        &s,
        &RenderOptions {
            phong_normals: PhongNormals::Unnormalized,
            ..o
        },
    );
    // The square spans screen x 8 to 24; the centre pixel's centre is at x = 16.5.
    let t = (16.5 - 8.0) / 16.0;
    let n = (1.0 - t) * a + t * b;
    assert!(close(renorm, Vec3::splat(n.normalize().z)), "{renorm}");
    assert!(close(raw, Vec3::splat(n.z)), "{raw} vs {}", n.z);
}

/// Radial depth cue: off the view axis the radial distance exceeds the eye depth, so the cue
/// fades more; on the model, `z0 = |p − eye|`.
#[test]
fn radial_depth_cue_uses_the_distance_from_the_eye() {
    let mut s = scene(square(true), Vec3::Z, Material::LAMBERT);
    s.lighting.depth_cue = Some(DepthCue::new(3.0, 6.0, 1.0, 0.0, Vec3::ZERO).expect("cue"));
    let o = RenderOptions {
        shading: Shading::Phong,
        rules: ModelRules {
            depth_cue_distance: DepthCueDistance::Radial,
            ..ModelRules::DEFAULT
        },
        ..RenderOptions::DEFAULT
    };
    let out = render(&s, &o).expect("render");
    let eye_depth = render(&s, &RenderOptions::DEFAULT.with_shading(Shading::Phong)).expect("r");
    // Pixel (22, 9), inside the square: screen x = 8 x_world + 16, y = 16 − 8 y_world.
    let x = (22.5f32 - 16.0) / 8.0;
    let y = (16.0 - 9.5f32) / 8.0;
    let d = vec3(x, y, -4.0).length();
    let want = 1.0 - (d - 3.0) / 3.0;
    let i = out.fb.index(22, 9);
    assert!(
        close(out.fb.color[i], Vec3::splat(want)),
        "{} vs {want}",
        out.fb.color[i]
    );
    // Eye depth 4 everywhere on the square: s0 = 2/3.
    assert!(close(eye_depth.fb.color[i], Vec3::splat(2.0 / 3.0)));
}

/// The other diagonal: the quad's fan from its second corner, (v1, v2, v3) and (v1, v3, v0).
#[test]
fn second_diagonal_fans_from_the_second_corner() {
    let s = scene(square(true), Vec3::Z, Material::LAMBERT);
    let o = RenderOptions {
        diagonal: Diagonal::Second,
        ..RenderOptions::DEFAULT
    };
    let out = render(&s, &o).expect("render");
    let corners: Vec<[u32; 3]> = out.primitives.iter().map(|p| p.corners).collect();
    assert_eq!(corners, vec![[1, 2, 3], [1, 3, 0]]);
    let first = render(&s, &RenderOptions::DEFAULT).expect("render");
    let corners: Vec<[u32; 3]> = first.primitives.iter().map(|p| p.corners).collect();
    assert_eq!(corners, vec![[0, 1, 2], [0, 2, 3]]);
}

/// Integer pixel centres: the square scaled by 0.9 spans screen x and y 8.8 to 23.2, so the
/// pixels whose centres (x + ½) lie inside are 9–22 on each axis, and those whose corners (x)
/// lie inside are 9–23: 14 × 14 pixels become 15 × 15.
#[test]
fn integer_pixel_centres_sample_at_the_corners() {
    let mut mesh = square(true);
    mesh.positions.iter_mut().for_each(|p| *p *= 0.9);
    let s = scene(mesh, Vec3::Z, Material::LAMBERT);
    let covered = |o: &RenderOptions| -> Vec<(u32, u32)> {
        let out = render(&s, o).expect("render");
        (0..32u32)
            .flat_map(|y| (0..32u32).map(move |x| (x, y)))
            .filter(|&(x, y)| out.fb.prim[out.fb.index(x, y)] != NO_PRIM)
            .collect()
    };
    let square_of = |lo: u32, hi: u32| -> Vec<(u32, u32)> {
        (lo..=hi)
            .flat_map(|y| (lo..=hi).map(move |x| (x, y)))
            .collect()
    };
    assert_eq!(covered(&RenderOptions::DEFAULT), square_of(9, 22));
    let integer = RenderOptions {
        pixel_centre: PixelCentre::Integer,
        ..RenderOptions::DEFAULT
    };
    assert_eq!(covered(&integer), square_of(9, 23));
}
