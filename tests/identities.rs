//! Identities of the whole render (scene → framebuffer): perspective-correct interpolation
//! reproduces attributes that are affine in object space; flat, Gouraud and Phong shading agree
//! where the model says they must; the output does not depend on the thread count.

use proptest::prelude::*;
use shadelab_core::glam::{DMat4, DVec3, DVec4, Vec3};
use shadelab_core::{
    Camera, ClampVertexColors, Interpolation, Light, Lighting, Material, Mesh, NO_PRIM,
    PolygonMode, Projection, RenderOptions, Scene, Shading, Specular, Transform, render,
};

const W: u32 = 64;
const H: u32 = 48;

/// Displacement (px) of a snapped vertex from its exact window position: at most 1/512 px per
/// axis. Weights taken from snapped vertices make an affine attribute read the value of a point at
/// most this far away; weights from unsnapped vertices do better. Either way the error is bounded
/// by |∇s| times this.
const SNAP_DISPLACEMENT_PX: f64 = std::f64::consts::SQRT_2 / 512.0;
/// f32 interpolation of attributes of magnitude ≤ ~4: a few ULPs of 4 amplified by the
/// perspective division (1/w ranges over a factor ≤ 3 here).
const ATTR_F32_TOL: f64 = 2e-5;

fn unit_vec3() -> impl Strategy<Value = Vec3> + Clone {
    (-1.0f32..=1.0, 0.0f32..std::f32::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize()
    })
}

fn vec3_in(lo: f32, hi: f32) -> impl Strategy<Value = Vec3> + Clone {
    prop::array::uniform3(lo..hi).prop_map(Vec3::from_array)
}

fn look_at(dir: Vec3, dist: f32, projection: Projection) -> Camera {
    let up = if dir.cross(Vec3::Y).length() > 0.2 {
        Vec3::Y
    } else {
        Vec3::X
    };
    Camera::new(dir * dist, Vec3::ZERO, up, projection, 0.1, 100.0).expect("valid camera")
}

/// Object-space point seen through the centre of pixel (x, y): the ray through the pixel centre
/// (un-projected in f64) intersected with the plane through `o` with normal `n` (object space).
fn unproject_to_plane(
    object_from_clip: DMat4,
    x: f64,
    y: f64,
    o: DVec3,
    n: DVec3,
) -> Option<DVec3> {
    let ndc_x = 2.0 * x / W as f64 - 1.0;
    let ndc_y = 1.0 - 2.0 * y / H as f64;
    let at = |z: f64| {
        let p: DVec4 = object_from_clip * DVec4::new(ndc_x, ndc_y, z, 1.0);
        p.truncate() / p.w
    };
    let (a, b) = (at(-1.0), at(1.0));
    let d = b - a;
    let den = n.dot(d);
    if den.abs() < 1e-12 {
        return None;
    }
    Some(a + d * (n.dot(o - a) / den))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, max_global_rejects: 1 << 16, ..ProptestConfig::default() })]

    /// Perspective-correct interpolation is linear in object space: a mesh `scalars` attribute
    /// s(p) = a·p + b on a planar triangle or quad (random transform with non-uniform scale,
    /// random perspective camera, triangulated or scanline polygons) reads back in `fb.scalar`
    /// as s at the point where the ray through the pixel centre meets the plane, within
    /// |∇s|_px · SNAP_DISPLACEMENT_PX + ATTR_F32_TOL.
    #[test]
    fn prop_perspective_correct_reproduces_affine_attribute(
        n in unit_vec3(), helper in unit_vec3(), o in vec3_in(-0.3, 0.3),
        radii in prop::collection::vec(0.5f32..1.3, 4), gaps in prop::collection::vec(0.4f32..1.0, 4),
        quad in any::<bool>(), scanline in any::<bool>(),
        a in vec3_in(-1.0, 1.0), b in -1.0f32..1.0,
        scale in vec3_in(0.5, 2.0), axis in unit_vec3(), angle in -3.2f32..3.2,
        dir in unit_vec3(), dist in 3.0f32..6.0,
    ) {
        let e1 = n.cross(helper);
        prop_assume!(e1.length() > 0.1);
        let e1 = e1.normalize();
        let e2 = n.cross(e1);
        let k = if quad { 4 } else { 3 };
        let total: f32 = gaps[..k].iter().sum();
        let mut angle_acc = 0.0f32;
        let mut pos = Vec::new();
        for i in 0..k {
            pos.push(o + radii[i] * (angle_acc.cos() * e1 + angle_acc.sin() * e2));
            angle_acc += gaps[i] / total * std::f32::consts::TAU;
        }
        let scalars: Vec<f32> = pos.iter().map(|p| a.dot(*p) + b).collect();
        let face: Vec<u32> = (0..k as u32).collect();
        let mesh = Mesh::new(pos.clone(), &[face]).expect("valid").with_scalars(scalars).expect("valid");
        let transform = Transform::Trs { translate: Vec3::ZERO, axis, angle, scale };
        let cam = look_at(dir, dist, Projection::Perspective { fovy: 50f32.to_radians() });
        // The plane must not be seen edge-on (then there is nothing to interpolate).
        let world_n = (transform.matrix().inverse().transpose()).transform_vector3(n).normalize();
        prop_assume!(world_n.dot(dir).abs() > 0.25);
        let mut scene = Scene::single(mesh, Material::LAMBERT, cam, Lighting::default(), W, H);
        scene.graph.nodes[0].transform = transform;
        let opts = RenderOptions {
            polygon_mode: if scanline { PolygonMode::Scanline } else { PolygonMode::Triangulate },
            ..RenderOptions::DEFAULT.with_shading(Shading::Phong)
        };
        let out = render(&scene, &opts).expect("renders");
        prop_assume!(out.fb.covered_pixels() >= 20);

        let clip_from_object = (cam.clip_from_view(W as f32 / H as f32) * cam.view_from_world()).as_dmat4()
            * transform.matrix().as_dmat4();
        let object_from_clip = clip_from_object.inverse();
        let (o64, n64) = (pos[0].as_dvec3(), n.as_dvec3());
        let s_at = |x: f64, y: f64| {
            unproject_to_plane(object_from_clip, x, y, o64, n64).map(|p| a.as_dvec3().dot(p) + b as f64)
        };
        let mut checked = 0;
        for y in 0..H {
            for x in 0..W {
                let i = (y * W + x) as usize;
                if out.fb.prim[i] == NO_PRIM {
                    continue;
                }
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let want = s_at(cx, cy).expect("the plane is not edge-on");
                // |∇s| in value per pixel, by central differences of the exact function.
                let gx = (s_at(cx + 0.5, cy).unwrap() - s_at(cx - 0.5, cy).unwrap()).abs();
                let gy = (s_at(cx, cy + 0.5).unwrap() - s_at(cx, cy - 0.5).unwrap()).abs();
                let tol = gx.hypot(gy) * SNAP_DISPLACEMENT_PX + ATTR_F32_TOL;
                let got = out.fb.scalar[i] as f64;
                prop_assert!((got - want).abs() <= tol,
                    "pixel ({}, {}): scalar {} vs s(p) = {} (error {:.3e} > {:.3e})", x, y, got, want, (got - want).abs(), tol);
                checked += 1;
            }
        }
        prop_assert!(checked >= 20);
    }
}

/// The negative control of the identity above: affine (screen-linear) interpolation of an
/// attribute that runs 0 → 1 along a ground square receding from depth ≈ 2 to ≈ 8 (ratio ρ ≈ 4)
/// is off by up to (√ρ − 1)/(√ρ + 1) = 1/3 (docs/model.md §4), while perspective-correct
/// interpolation stays within the tolerance.
#[test]
fn analytic_affine_interpolation_distorts_perspective_does_not() {
    // Square in the plane y = −1, z from −2 to −8 in front of an eye at the origin looking down −z.
    let pos = vec![
        Vec3::new(-1.5, -1.0, -2.0),
        Vec3::new(1.5, -1.0, -2.0),
        Vec3::new(1.5, -1.0, -8.0),
        Vec3::new(-1.5, -1.0, -8.0),
    ];
    // s = 0 at the near edge, 1 at the far edge: s = (−z − 2) / 6.
    let scalars = pos.iter().map(|p| (-p.z - 2.0) / 6.0).collect();
    let mesh = Mesh::new(pos, &[vec![0, 1, 2, 3]])
        .unwrap()
        .with_scalars(scalars)
        .unwrap();
    let cam = Camera::new(
        Vec3::ZERO,
        -Vec3::Z,
        Vec3::Y,
        Projection::Perspective {
            fovy: 60f32.to_radians(),
        },
        0.1,
        100.0,
    )
    .unwrap();
    let mut worst = [0.0f64; 2];
    for (k, interp) in [Interpolation::Perspective, Interpolation::Affine]
        .into_iter()
        .enumerate()
    {
        let scene = Scene::single(
            mesh.clone(),
            Material::LAMBERT,
            cam,
            Lighting::default(),
            W,
            H,
        );
        let opts = RenderOptions {
            interpolation: interp,
            polygon_mode: PolygonMode::Scanline,
            ..RenderOptions::DEFAULT
        };
        let out = render(&scene, &opts).unwrap();
        let object_from_clip = (cam.clip_from_view(W as f32 / H as f32) * cam.view_from_world())
            .as_dmat4()
            .inverse();
        for y in 0..H {
            for x in 0..W {
                let i = (y * W + x) as usize;
                if out.fb.prim[i] == NO_PRIM {
                    continue;
                }
                let p = unproject_to_plane(
                    object_from_clip,
                    x as f64 + 0.5,
                    y as f64 + 0.5,
                    DVec3::new(0.0, -1.0, 0.0),
                    DVec3::Y,
                )
                .unwrap();
                let want = (-p.z - 2.0) / 6.0;
                worst[k] = worst[k].max((out.fb.scalar[i] as f64 - want).abs());
            }
        }
    }
    // Gradient here ≤ ~0.1 per pixel: the perspective bound is ≈ 3e-4.
    assert!(worst[0] < 1e-3, "perspective-correct error {}", worst[0]);
    // The closed form bounds the error over the whole edge; pixel centres sample it finely.
    assert!(
        worst[1] > 0.25 && worst[1] < 1.0 / 3.0 + 0.01,
        "affine error {} vs closed form 1/3",
        worst[1]
    );
}

/// Per-face copies of random triangles, every vertex normal set to its face normal.
fn faceted_soup(tris: &[[Vec3; 3]]) -> Option<Mesh> {
    let mut pos = Vec::new();
    let mut normals = Vec::new();
    for t in tris {
        let n = (t[1] - t[0]).cross(t[2] - t[0]).try_normalize()?;
        pos.extend_from_slice(t);
        normals.extend([n; 3]);
    }
    let faces: Vec<[u32; 3]> = (0..tris.len() as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    Mesh::from_triangles(pos, &faces)
        .ok()?
        .with_normals(normals)
        .ok()
}

/// Flat, Gouraud and Phong colours agree within this (HDR values ≤ ~3): the vertex normal and the
/// facet normal are the same direction normalised by different f32 paths (~1e-7), raised to
/// exponents n ≤ 100 in the highlight.
const MODELS_AGREE_TOL: f32 = 5e-5;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Where every vertex normal equals its face normal, lights are directional and the viewer is
    /// at infinity (orthographic camera), the model is constant over each face, so flat = Gouraud
    /// (unclamped vertex colours) = Phong at every pixel, whatever the transform (non-uniform
    /// scale included: normals and facet normals both go through the inverse transpose).
    #[test]
    fn prop_flat_equals_gouraud_equals_phong_on_faceted_mesh(
        tris in prop::collection::vec([vec3_in(-1.0, 1.0), vec3_in(-1.0, 1.0), vec3_in(-1.0, 1.0)], 1..8),
        lights in prop::collection::vec((unit_vec3(), vec3_in(0.0, 1.5)), 1..3),
        ambient in vec3_in(0.0, 0.5),
        kd in vec3_in(0.0, 1.0), ks in vec3_in(0.0, 1.0), od in vec3_in(0.0, 1.0), exponent in 1.0f32..100.0,
        blinn in any::<bool>(),
        scale in vec3_in(0.4, 2.0), axis in unit_vec3(), angle in -3.2f32..3.2,
        dir in unit_vec3(),
    ) {
        let Some(mesh) = faceted_soup(&tris) else { return Ok(()) };
        let lighting = Lighting {
            ambient,
            lights: lights.iter().map(|&(l, i)| Light::directional(l, i).unwrap()).collect(),
            specular: if blinn { Specular::BlinnPhong } else { Specular::Phong },
            depth_cue: None,
        };
        let mat = Material { ka: Vec3::ONE, kd, ks, od, n: exponent };
        let cam = look_at(dir, 6.0, Projection::Orthographic { height: 5.0 });
        let mut renders = Vec::new();
        for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            let mut scene = Scene::single(mesh.clone(), mat, cam, lighting.clone(), W, H);
            scene.graph.nodes[0].transform = Transform::Trs { translate: Vec3::ZERO, axis, angle, scale };
            let opts = RenderOptions {
                clamp_vertex_colors: ClampVertexColors::Unclamped,
                ..RenderOptions::DEFAULT.with_shading(shading)
            };
            renders.push(render(&scene, &opts).expect("renders").fb);
        }
        let [flat, gouraud, phong] = [&renders[0], &renders[1], &renders[2]];
        prop_assert_eq!(&flat.prim, &gouraud.prim);
        prop_assert_eq!(&flat.prim, &phong.prim);
        for i in 0..flat.color.len() {
            if flat.prim[i] == NO_PRIM {
                continue;
            }
            let tol = MODELS_AGREE_TOL * (1.0 + flat.color[i].max_element());
            prop_assert!((flat.color[i] - gouraud.color[i]).abs().max_element() <= tol,
                "pixel {}: flat {} vs Gouraud {}", i, flat.color[i], gouraud.color[i]);
            prop_assert!((flat.color[i] - phong.color[i]).abs().max_element() <= tol,
                "pixel {}: flat {} vs Phong {}", i, flat.color[i], phong.color[i]);
        }
    }
}

fn bits(fb: &shadelab_core::Framebuffer) -> Vec<u32> {
    let mut v: Vec<u32> = fb
        .color
        .iter()
        .flat_map(|c| c.to_array().map(f32::to_bits))
        .collect();
    v.extend(fb.depth.iter().map(|x| x.to_bits()));
    v.extend(fb.scalar.iter().map(|x| x.to_bits()));
    v.extend(fb.eye_depth.iter().map(|x| x.to_bits()));
    v.extend(&fb.prim);
    v.extend(fb.coverage.iter().map(|&c| c as u32));
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The output is bit-identical for any thread count (every pixel belongs to one band and
    /// sees the primitives in the same order).
    #[test]
    fn prop_render_bit_identical_for_any_thread_count(
        tris in prop::collection::vec([vec3_in(-1.0, 1.0), vec3_in(-1.0, 1.0), vec3_in(-1.0, 1.0)], 1..12),
        dir in unit_vec3(), threads in 2usize..9,
        shading in prop_oneof![Just(Shading::Flat), Just(Shading::Gouraud), Just(Shading::Phong)],
    ) {
        let Some(mesh) = faceted_soup(&tris) else { return Ok(()) };
        let n = mesh.positions.len();
        let mesh = mesh.with_scalars((0..n).map(|i| i as f32).collect()).unwrap();
        let cam = look_at(dir, 4.0, Projection::Perspective { fovy: 50f32.to_radians() });
        let lighting = Lighting {
            ambient: Vec3::splat(0.1),
            lights: vec![Light::point(Vec3::new(2.0, 3.0, 1.0), Vec3::ONE)],
            ..Lighting::default()
        };
        let scene = Scene::single(mesh, Material::PLASTIC, cam, lighting, W, H);
        let opts = RenderOptions::DEFAULT.with_shading(shading);
        let one = render(&scene, &opts).unwrap();
        let many = render(&scene, &RenderOptions { threads, ..opts }).unwrap();
        prop_assert!(bits(&one.fb) == bits(&many.fb), "{} threads differ from 1", threads);
        prop_assert_eq!(one.stats, many.stats);
    }
}
