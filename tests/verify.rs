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
    Camera, FlatMode, Light, Lighting, Material, Mesh, PolygonMode, Projection, RenderOptions,
    Scene, Shading, render,
};
use shadelab_verify::{Encoding, Image, Pixels, Precision, diagnose, verify};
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

// ---- Against Mesa's llvmpipe (tools/glref) ----

fn skip_or_fail(why: &str) {
    let required = std::env::var("SHADELAB_REQUIRE_GLREF").is_ok_and(|v| !v.is_empty() && v != "0");
    if required {
        panic!("glref: OpenGL reference unavailable but SHADELAB_REQUIRE_GLREF is set: {why}");
    }
    say(&format!(
        "verify: SKIPPED the Mesa tests (run tools/glref/install.sh to enable them): {why}"
    ));
}

/// A floor of quads receding from a perspective camera (wholly in view: Mesa's clipper gives NaN
/// on some clipped noperspective edges, tests/glref/compare.rs) and a sphere on it, under a near point
/// light whose attenuation exceeds 1 (so the clamp shows) and that lights some Gouraud vertices
/// above 1 (so the vertex-colour clamp shows), with highlights on both (Phong vs Blinn-Phong).
fn mesa_scene() -> Scene {
    use shadelab_core::{Attenuation, AttenuationClamp, Node, SceneGraph, Transform};
    let floor = shadelab_mesh::generate::plane_grid(6, 6)
        .expect("grid")
        .mesh;
    let sphere = shadelab_mesh::generate::uv_sphere(24, 12)
        .expect("sphere")
        .mesh;
    let cam = Camera::new(
        vec3(0.0, 0.5, 3.5),
        vec3(0.0, -0.5, -1.0),
        Vec3::Y,
        Projection::Perspective {
            fovy: 50f32.to_radians(),
        },
        0.5,
        20.0,
    )
    .expect("camera");
    let mut light = Light::point(vec3(0.8, 0.1, 0.6), vec3(1.3, 1.2, 1.1));
    light.attenuation =
        Attenuation::new([0.3, 0.1, 0.05], AttenuationClamp::None).expect("attenuation");
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![light],
        ..Default::default()
    };
    let floor_mat = Material {
        ka: Vec3::ONE,
        kd: Vec3::splat(0.7),
        ks: Vec3::splat(0.4),
        od: vec3(0.8, 0.8, 0.6),
        n: 16.0,
    };
    let ball_mat = Material {
        od: vec3(1.0, 0.35, 0.2),
        ks: Vec3::splat(0.6),
        ..Material::PLASTIC
    };
    let node = |name: &str, t: Transform, mesh| Node {
        name: name.into(),
        transform: t,
        children: vec![],
        mesh: Some(mesh),
    };
    Scene {
        width: 160,
        height: 120,
        background: Vec3::ZERO,
        camera: cam,
        lighting,
        materials: vec![floor_mat, ball_mat],
        meshes: vec![floor, sphere],
        graph: SceneGraph {
            nodes: vec![
                node(
                    "floor",
                    Transform::Trs {
                        translate: vec3(0.0, -1.0, -0.9),
                        axis: Vec3::X,
                        angle: -std::f32::consts::FRAC_PI_2,
                        scale: vec3(1.0, 2.1, 1.0),
                    },
                    (0, 0),
                ),
                node(
                    "ball",
                    Transform::Trs {
                        translate: vec3(0.3, -0.4, -0.3),
                        axis: Vec3::Y,
                        angle: 0.0,
                        scale: Vec3::splat(0.6),
                    },
                    (1, 1),
                ),
            ],
        },
    }
}

/// What is changed in Mesa's draw list.
#[derive(Clone, Copy, Debug, PartialEq)]
enum MesaChange {
    None,
    Affine,
    Blinn,
    VertexColorsUnclamped,
    AttenuationClamped,
    FlatPerTriangle,
    AffineAndBlinn,
    /// The draw list's world normals M n (normalised) instead of the normal matrix's.
    ModelMatrixNormals,
    /// The shader's ambient term I_a k_a (switch `rules … A = 0`).
    AmbientWithoutOd,
    /// The fragment shader's normal used as interpolated (switch `rules R = 0`).
    UnnormalizedNormals,
    /// The shader's specular term added where N·L ≤ 0 (switch `rules … S = 1`), on a scene lit
    /// from behind the ball.
    SpecularUnlit,
    /// The shader's depth cue on |p − eye| (switch `rules … D = 1`), on the scene with a depth cue.
    RadialDepthCue,
    /// Two-sided lighting by `gl_FrontFacing` (switch `rules … T = 1`), on the scene with its
    /// floor turned over (its back to the camera).
    TwoSided,
    /// Quads fanned from their second corner: split along the other diagonal.
    OtherDiagonal,
    /// The projection followed by a shift of +½ px right and down: Mesa's centre sample then
    /// sees what a renderer sampling at integer coordinates sees.
    IntegerPixelCentres,
    /// Each triangle's flat point and normal its last vertex's (GL_FLAT's provoking vertex); a
    /// scanline polygon's its first vertex's (GL_POLYGON's).
    ProvokingVertex,
    /// Quads filled by the scanline walk, emulated in tools/glref's fragment shader (draw list
    /// `polygons 1`), where the scene asks for them triangulated.
    ScanlinePolygons,
    /// Quads drawn as their two triangles where the scene asks for the scanline walk.
    Triangulated,
    /// Phong (R·V) specular where the scene asks for Blinn-Phong (`blinn 0`).
    PhongSpecular,
    /// Attenuation not clamped where the scene clamps it to 1.
    AttenuationUnclamped,
    /// Gouraud vertex colours clamped (`clamp 1`) where the scene asks for them unclamped.
    VertexColorsClamped,
    /// Mesa's correct image stored bottom row first (as `glReadPixels` returns it).
    BottomRowFirst,
    /// Mesa's correct image as an sRGB-encoded 8-bit PNG, verified as linear (the default).
    SrgbPng,
}

/// Mesa's render of `scene` drawn with `o`, with `change` introduced through the draw list's
/// switches, as an EXR-precision image (its f32 values).
fn mesa(
    exe: &Path,
    tag: &str,
    scene: &Scene,
    o: &RenderOptions,
    change: MesaChange,
) -> Result<Image, harness::Unavailable> {
    use shadelab_core::{AttenuationClamp, ClampVertexColors, Interpolation, Specular};
    let (mut s, mut go) = (scene.clone(), *o);
    match change {
        MesaChange::None | MesaChange::BottomRowFirst | MesaChange::SrgbPng => {}
        MesaChange::ScanlinePolygons => go.polygon_mode = PolygonMode::Scanline,
        MesaChange::Triangulated => go.polygon_mode = PolygonMode::Triangulate,
        MesaChange::PhongSpecular => s.lighting.specular = Specular::Phong,
        MesaChange::AttenuationUnclamped => {
            for l in &mut s.lighting.lights {
                l.attenuation.clamp = AttenuationClamp::None;
            }
        }
        MesaChange::VertexColorsClamped => go.clamp_vertex_colors = ClampVertexColors::Clamp,
        MesaChange::Affine => go.interpolation = Interpolation::Affine,
        MesaChange::Blinn => s.lighting.specular = Specular::BlinnPhong,
        MesaChange::VertexColorsUnclamped => go.clamp_vertex_colors = ClampVertexColors::Unclamped,
        MesaChange::AttenuationClamped => {
            for l in &mut s.lighting.lights {
                l.attenuation.clamp = AttenuationClamp::AtMostOne;
            }
        }
        MesaChange::FlatPerTriangle => go.flat = FlatMode::Triangle,
        MesaChange::AffineAndBlinn => {
            go.interpolation = Interpolation::Affine;
            s.lighting.specular = Specular::BlinnPhong;
        }
        MesaChange::AmbientWithoutOd => {
            go.rules.ambient = shadelab_core::AmbientTerm::WithoutObjectColor
        }
        MesaChange::UnnormalizedNormals => {
            go.phong_normals = shadelab_core::PhongNormals::Unnormalized
        }
        MesaChange::SpecularUnlit => go.rules.specular_gate = shadelab_core::SpecularGate::Always,
        MesaChange::RadialDepthCue => {
            go.rules.depth_cue_distance = shadelab_core::DepthCueDistance::Radial
        }
        MesaChange::TwoSided => go.two_sided = shadelab_core::TwoSided::On,
        MesaChange::ModelMatrixNormals
        | MesaChange::IntegerPixelCentres
        | MesaChange::ProvokingVertex => {}
        MesaChange::OtherDiagonal => {
            for m in &mut s.meshes {
                let faces: Vec<Vec<u32>> = (0..m.face_count())
                    .map(|f| {
                        let mut v = m.face(f).to_vec();
                        if v.len() == 4 {
                            v.rotate_left(1);
                        }
                        v
                    })
                    .collect();
                let mut q = Mesh::new(m.positions.clone(), &faces).expect("same mesh");
                q.normals = m.normals.clone();
                *m = q;
            }
        }
    }
    // The triangles of the scene drawn (the other diagonal's: of the changed meshes).
    let drawn = if change == MesaChange::OtherDiagonal {
        &s
    } else {
        scene
    };
    // The core's triangles (of every polygon, also where it fills the polygon by the scanline
    // walk: GL draws those triangles and emulates the walk over them in the fragment shader).
    let triangulated = RenderOptions {
        polygon_mode: PolygonMode::Triangulate,
        ..*o
    };
    let out = render(drawn, &triangulated).expect("render");
    let mut tris = harness::world_triangles_with(drawn, &out.instances, go.flat);
    assert!(
        harness::same_order(&tris, &out.primitives),
        "draw list order"
    );
    harness::attach_scanline_polygons(drawn, &out.instances, &go, &mut tris);
    if change == MesaChange::ProvokingVertex {
        for t in &mut tris {
            (t.centroid, t.facet) = match &t.polygon {
                Some(c) => (c.p[0], c.n[0]),
                None => (t.p[2], t.n[2]),
            };
        }
    }
    if change == MesaChange::ModelMatrixNormals {
        for t in &mut tris {
            let inst = &out.instances[t.origin.0 as usize];
            let normals = shadelab_core::vertex::vertex_normals(&scene.meshes[inst.mesh]);
            let m = shadelab_core::glam::Mat3::from_mat4(inst.world_from_object);
            for k in 0..3 {
                t.n[k] = (m * normals[t.origin.2[k] as usize]).normalize();
            }
        }
    }
    let mut list = harness::draw_list(&s, &go, &tris);
    if change == MesaChange::IntegerPixelCentres {
        use shadelab_core::glam::{Mat4, Vec4};
        let (w, h) = (scene.width as f32, scene.height as f32);
        // x_ndc += 1/W is +½ px right; y_ndc −= 1/H is +½ px down (screen y grows downward).
        let shift = Mat4::from_cols(
            Vec4::X,
            Vec4::Y,
            Vec4::Z,
            Vec4::new(1.0 / w, -1.0 / h, 0.0, 1.0),
        );
        let cam = &scene.camera;
        let proj = shift * cam.clip_from_view(w / h);
        let line: String = std::iter::once("proj".to_string())
            .chain(proj.to_cols_array().iter().map(|x| format!(" {x:e}")))
            .collect();
        list = list
            .lines()
            .map(|l| {
                if l.starts_with("proj") {
                    line.as_str()
                } else {
                    l
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
            + "\n";
    }
    let dir = exe.parent().expect("harness in a directory");
    // One file per test and case: tests run in parallel in one scratch directory.
    let name = format!("verify_{tag}_{:?}_{change:?}", o.shading);
    let gl = harness::run(exe, dir, &name, &list, scene.width, scene.height)?;
    Ok(Image {
        width: scene.width,
        height: scene.height,
        pixels: Pixels::Exr(gl.color),
    })
}

/// The scene a case is drawn on: [`mesa_scene`] with the ball scaled non-uniformly, changed
/// where the variation needs it to be visible.
fn case_scene(base: &Scene, change: MesaChange) -> Scene {
    let mut s = base.clone();
    match change {
        MesaChange::SpecularUnlit => {
            // The light behind the ball as the camera sees it: its lit side faces away, and its
            // unlit rim mirrors the light toward the eye (R·V > 0 where N·L < 0).
            let mut light = s.lighting.lights[0];
            light.kind = shadelab_core::LightKind::Point {
                position: vec3(0.39, -0.68, -1.46),
            };
            s.lighting.lights[0] = light;
            // A broad highlight (n = 4), so that the rim's spurious one covers many pixels.
            s.materials[1].n = 4.0;
        }
        MesaChange::RadialDepthCue => {
            s.lighting.depth_cue = Some(
                shadelab_core::DepthCue::new(2.0, 7.0, 1.0, 0.1, vec3(0.2, 0.3, 0.5))
                    .expect("depth cue"),
            );
        }
        MesaChange::TwoSided => {
            // The floor turned over: the camera sees its back, which one-sided lighting leaves
            // unlit (its normals point down, away from the light).
            if let shadelab_core::Transform::Trs { angle, .. } = &mut s.graph.nodes[0].transform {
                *angle = std::f32::consts::FRAC_PI_2;
            }
        }
        MesaChange::ScanlinePolygons | MesaChange::Triangulated => {
            // A coarse ball (8 × 6): quads of 45° × 30° whose corners' normals differ widely, so
            // the walk's mix of four corners and the two triangles' mixes of three differ in
            // colour (Gouraud) and in normal (Phong) over many pixels.
            s.meshes[1] = shadelab_mesh::generate::uv_sphere(8, 6)
                .expect("sphere")
                .mesh;
        }
        MesaChange::PhongSpecular => s.lighting.specular = shadelab_core::Specular::BlinnPhong,
        MesaChange::AttenuationUnclamped => {
            for l in &mut s.lighting.lights {
                l.attenuation.clamp = shadelab_core::AttenuationClamp::AtMostOne;
            }
        }
        _ => {}
    }
    s
}

/// Failing pixels of `img`, without the worst pixel's report.
fn failing_quiet(scene: &Scene, o: &RenderOptions, img: &Image) -> u64 {
    verify(scene, o, img, &Precision::default())
        .expect("verify")
        .1
        .failing
}

/// Least share of the failing pixels the introduced variation must explain.
const MIN_EXPLAINED: f64 = 0.9;
/// Least lead of its share over the runner-up's.
const MIN_MARGIN: f64 = 0.3;

/// Verify and diagnose `img`; returns (failing, best's name and share, runner-up's share).
fn judge(
    scene: &Scene,
    o: &RenderOptions,
    img: &Image,
) -> (u64, Option<(String, f64)>, f64, String) {
    let p = Precision::default();
    let (_, v) = verify(scene, o, img, &p).expect("verify");
    if v.correct() {
        return (0, None, 0.0, String::new());
    }
    let d = diagnose(scene, o, img, &p, &v).expect("diagnose");
    let best = d.best.as_ref().map(|b| (b.name.clone(), b.share));
    let runner = d
        .tried
        .iter()
        .filter(|t| Some(&t.name) != best.as_ref().map(|b| &b.0))
        .map(|t| t.share)
        .fold(0.0, f64::max);
    (v.failing, best, runner, d.sentence)
}

/// The options a case's scene asks for: `shading`, polygons triangulated or filled by the
/// scanline walk, and unclamped vertex colours where Mesa's change is to clamp them.
fn case_options(shading: Shading, polygons: PolygonMode, change: MesaChange) -> RenderOptions {
    let mut o = RenderOptions {
        shading,
        polygon_mode: polygons,
        ..RenderOptions::DEFAULT
    };
    if change == MesaChange::VertexColorsClamped {
        o.clamp_vertex_colors = shadelab_core::ClampVertexColors::Unclamped;
    }
    o
}

#[test]
fn mesa_renders_pass_and_their_variations_are_diagnosed() {
    let exe = match harness::build() {
        Ok(e) => e,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let mut scene = mesa_scene();
    // A ball scaled non-uniformly, so that normals by the model matrix differ.
    if let shadelab_core::Transform::Trs { scale, .. } = &mut scene.graph.nodes[1].transform {
        *scale = vec3(0.7, 0.45, 0.6);
    }
    use MesaChange as C;
    use PolygonMode::{Scanline as SCAN, Triangulate as TRI};
    use Shading::{Flat, Gouraud, Phong};
    let cases: &[(Shading, PolygonMode, MesaChange, &str)] = &[
        (Flat, TRI, C::None, ""),
        (Gouraud, TRI, C::None, ""),
        (Phong, TRI, C::None, ""),
        (Flat, SCAN, C::None, ""),
        (Gouraud, SCAN, C::None, ""),
        (Phong, SCAN, C::None, ""),
        (Gouraud, TRI, C::Affine, "affine interpolation"),
        (Phong, TRI, C::Affine, "affine interpolation"),
        (Gouraud, SCAN, C::Affine, "affine interpolation"),
        (Phong, SCAN, C::Affine, "affine interpolation"),
        (Phong, TRI, C::Blinn, "Blinn-Phong specular"),
        (Phong, TRI, C::PhongSpecular, "Phong specular"),
        (
            Gouraud,
            TRI,
            C::VertexColorsUnclamped,
            "vertex colours not clamped",
        ),
        (
            Gouraud,
            TRI,
            C::VertexColorsClamped,
            "vertex colours clamped",
        ),
        (
            Phong,
            TRI,
            C::AttenuationClamped,
            "attenuation clamped to 1",
        ),
        (
            Phong,
            TRI,
            C::AttenuationUnclamped,
            "attenuation not clamped",
        ),
        (Flat, TRI, C::FlatPerTriangle, "flat shading per triangle"),
        (
            Phong,
            TRI,
            C::ModelMatrixNormals,
            "normals by the model matrix",
        ),
        (
            Gouraud,
            TRI,
            C::ModelMatrixNormals,
            "normals by the model matrix",
        ),
        (
            Phong,
            TRI,
            C::AmbientWithoutOd,
            "ambient without the object colour",
        ),
        (
            Gouraud,
            TRI,
            C::OtherDiagonal,
            "quads split along the other diagonal",
        ),
        (Gouraud, TRI, C::ScanlinePolygons, "scanline polygons"),
        (Phong, TRI, C::ScanlinePolygons, "scanline polygons"),
        (Gouraud, SCAN, C::Triangulated, "triangulated polygons"),
        (Phong, SCAN, C::Triangulated, "triangulated polygons"),
        (
            Flat,
            TRI,
            C::ProvokingVertex,
            "flat colour from the provoking vertex (GL_FLAT)",
        ),
        (
            Flat,
            SCAN,
            C::ProvokingVertex,
            "flat colour from the provoking vertex (GL_FLAT)",
        ),
        (
            Phong,
            TRI,
            C::IntegerPixelCentres,
            "pixel centres at integer coordinates",
        ),
        (
            Phong,
            TRI,
            C::UnnormalizedNormals,
            "interpolated normals not renormalised",
        ),
        (Phong, TRI, C::SpecularUnlit, "specular where N·L ≤ 0"),
        (Gouraud, TRI, C::SpecularUnlit, "specular where N·L ≤ 0"),
        (
            Phong,
            TRI,
            C::RadialDepthCue,
            "depth cue on the radial distance",
        ),
        (
            Gouraud,
            TRI,
            C::RadialDepthCue,
            "depth cue on the radial distance",
        ),
        (Phong, TRI, C::TwoSided, "two-sided lighting"),
        (Gouraud, TRI, C::TwoSided, "two-sided lighting"),
        (Flat, TRI, C::TwoSided, "two-sided lighting"),
        (Phong, SCAN, C::TwoSided, "two-sided lighting"),
        (Gouraud, SCAN, C::TwoSided, "two-sided lighting"),
        (Phong, TRI, C::BottomRowFirst, "bottom row first"),
        (
            Phong,
            TRI,
            C::SrgbPng,
            "other 8-bit encoding (sRGB vs linear)",
        ),
        (
            Phong,
            TRI,
            C::AffineAndBlinn,
            "affine interpolation + Blinn-Phong specular",
        ),
    ];
    let mut table = vec![format!(
        "{:<18} {:<28} {:>8} {:<46} {:>7} {:>9}",
        "shading/polygons", "introduced in Mesa", "failing", "diagnosis", "share", "runner-up"
    )];
    let mut failures = Vec::new();
    for &(shading, polygons, change, want) in cases {
        let o = case_options(shading, polygons, change);
        let scene = case_scene(&scene, change);
        let what = format!(
            "{shading:?}/{}",
            match polygons {
                TRI => "triangles",
                SCAN => "scanline",
            }
        );
        // The scenes (and options) changed for a case also render correctly in Mesa.
        if matches!(
            change,
            C::SpecularUnlit
                | C::ScanlinePolygons
                | C::Triangulated
                | C::RadialDepthCue
                | C::TwoSided
                | C::PhongSpecular
                | C::AttenuationUnclamped
                | C::VertexColorsClamped
        ) {
            let tag = format!("base-{polygons:?}-{change:?}");
            let img = match mesa(&exe, &tag, &scene, &o, C::None) {
                Ok(i) => i,
                Err(harness::Unavailable(why)) => return skip_or_fail(&why),
            };
            let (failing, ..) = judge(&scene, &o, &img);
            table.push(format!(
                "{what:<18} {:<28} {:>8} {:<46}",
                format!("None ({change:?} scene)"),
                failing,
                if failing == 0 { "correct" } else { "-" }
            ));
            if failing != 0 {
                failures.push(format!(
                    "{what}: correct Mesa render of the {change:?} scene has {failing} failing pixels"
                ));
            }
        }
        let tag = format!("cases-{polygons:?}");
        let mut img = match mesa(&exe, &tag, &scene, &o, change) {
            Ok(i) => i,
            Err(harness::Unavailable(why)) => return skip_or_fail(&why),
        };
        match change {
            C::BottomRowFirst => img = img.flipped(),
            C::SrgbPng => {
                let Pixels::Exr(values) = &img.pixels else {
                    unreachable!("mesa() reads floats")
                };
                let srgb =
                    Image::from_colors(scene.width, scene.height, values, Some(Encoding::Srgb));
                img = srgb.other_encoding();
            }
            _ => {}
        }
        let (failing, best, runner, sentence) = judge(&scene, &o, &img);
        let (name, share) = best.clone().unwrap_or(("-".into(), 0.0));
        table.push(format!(
            "{what:<18} {:<28} {:>8} {:<46} {:>7.3} {:>9.3}",
            format!("{change:?}"),
            failing,
            if failing == 0 {
                "correct"
            } else {
                name.as_str()
            },
            share,
            runner
        ));
        if change == C::None {
            if failing != 0 {
                failures.push(format!(
                    "{what}: correct Mesa render has {failing} failing pixels"
                ));
            }
            // At PNG precision too: Mesa's values quantised to 8 bits (linear and sRGB).
            let Pixels::Exr(values) = &img.pixels else {
                unreachable!("mesa() reads floats")
            };
            for enc in [Encoding::Linear, Encoding::Srgb] {
                let png = Image::from_colors(scene.width, scene.height, values, Some(enc));
                let f = failing_quiet(&scene, &o, &png);
                table.push(format!(
                    "{what:<18} {:<28} {:>8} {:<46}",
                    format!("None, as {enc:?} PNG"),
                    f,
                    if f == 0 { "correct" } else { "-" }
                ));
                if f != 0 {
                    failures.push(format!(
                        "{what}: correct Mesa render as a {enc:?} PNG has {f} failing pixels"
                    ));
                }
            }
            continue;
        }
        if failing == 0 {
            failures.push(format!("{what} {change:?}: passed, should fail"));
        } else if name != want || share < MIN_EXPLAINED || share - runner < MIN_MARGIN {
            failures.push(format!(
                "{what} {change:?}: diagnosed '{name}' share {share:.3} (runner-up \
                 {runner:.3}), want '{want}' ≥ {MIN_EXPLAINED} with margin {MIN_MARGIN}: {sentence}"
            ));
        }
    }
    say(&format!("verify: Mesa renders\n{}", table.join("\n")));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Mesa's correct Phong render of [`mesa_scene`] (tagged `tag` in its file names), with the
/// reference executable for further renders; `None` after `skip_or_fail` when Mesa is missing.
fn mesa_phong_ball(tag: &str) -> Option<(std::path::PathBuf, Scene, RenderOptions, Image)> {
    let unavailable = |harness::Unavailable(why)| skip_or_fail(&why);
    let exe = harness::build().map_err(unavailable).ok()?;
    let scene = mesa_scene();
    let o = RenderOptions {
        shading: Shading::Phong,
        ..RenderOptions::DEFAULT
    };
    let img = mesa(&exe, tag, &scene, &o, MesaChange::None)
        .map_err(unavailable)
        .ok()?;
    Some((exe, scene, o, img))
}

#[test]
fn mesa_upside_down_and_unrelated_images() {
    let Some((exe, scene, o, img)) = mesa_phong_ball("flipped") else {
        return;
    };
    // Stored bottom row first, as glReadPixels returns it.
    let (failing, best, runner, _) = judge(&scene, &o, &img.flipped());
    let (name, share) = best.expect("diagnosed");
    say(&format!(
        "verify: Mesa Phong stored bottom row first: {failing} failing, '{name}' {share:.3}, runner-up {runner:.3}"
    ));
    assert_eq!(name, "bottom row first");
    assert!(share >= MIN_EXPLAINED && share - runner >= MIN_MARGIN);
    // Mesa's image of another scene (the ball moved and the light elsewhere): unexplained.
    let mut other = scene.clone();
    other.graph.nodes[1].transform = shadelab_core::Transform::Trs {
        translate: vec3(-0.4, -0.3, -1.2),
        axis: Vec3::Y,
        angle: 0.0,
        scale: Vec3::splat(0.5),
    };
    other.lighting.lights[0] = Light::point(vec3(-1.0, 1.0, 1.0), Vec3::ONE);
    let img = match mesa(&exe, "other", &other, &o, MesaChange::None) {
        Ok(i) => i,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let p = Precision::default();
    let (_, v) = verify(&scene, &o, &img, &p).expect("verify");
    assert!(v.failing > 1000, "an unrelated image fails: {}", v.failing);
    let d = diagnose(&scene, &o, &img, &p, &v).expect("diagnose");
    say(&format!(
        "verify: unrelated image: {} failing; {}",
        v.failing, d.sentence
    ));
    assert_eq!(d.verdict, "unexplained", "{}", d.sentence);
}

#[test]
fn srgb_png_read_as_linear_is_diagnosed() {
    let (scene, o) = fixture("gouraud-torus.toml");
    let mut img = own_image(&scene, &o, Some(Encoding::Srgb));
    img = img.other_encoding();
    let p = Precision::default();
    let (_, v) = verify(&scene, &o, &img, &p).expect("verify");
    assert!(v.failing > 0);
    let d = diagnose(&scene, &o, &img, &p, &v).expect("diagnose");
    let best = d.best.expect("diagnosed");
    assert_eq!(best.variations, vec![shadelab_verify::Variation::Encoding]);
    assert!(best.share >= MIN_EXPLAINED, "{}", d.sentence);
}

/// Mesa's correct render stored as an sRGB-encoded PNG but verified as linear (the default):
/// diagnosed as the encoding, from a renderer nobody here wrote.
#[test]
fn mesa_srgb_png_read_as_linear_is_diagnosed() {
    let Some((_, scene, o, img)) = mesa_phong_ball("srgb") else {
        return;
    };
    let Pixels::Exr(values) = &img.pixels else {
        unreachable!("mesa() reads floats")
    };
    let srgb = Image::from_colors(scene.width, scene.height, values, Some(Encoding::Srgb));
    assert_eq!(failing_quiet(&scene, &o, &srgb), 0, "as sRGB it passes");
    let (failing, best, runner, _) = judge(&scene, &o, &srgb.other_encoding());
    let (name, share) = best.expect("diagnosed");
    say(&format!(
        "verify: Mesa Phong as an sRGB PNG read as linear: {failing} failing, '{name}' \
         {share:.3}, runner-up {runner:.3}"
    ));
    assert!(failing > 0);
    assert_eq!(name, "other 8-bit encoding (sRGB vs linear)");
    assert!(share >= MIN_EXPLAINED && share - runner >= MIN_MARGIN);
}

/// The README's worked example: Mesa's llvmpipe renders fixtures/scenes/phong-sphere.toml with
/// `noperspective` (affine) interpolation; the 8-bit linear PNG of it is written to
/// `target/tmp/mesa-affine-phong-sphere.png` (for `shadelab verify` to read) and is diagnosed as
/// affine interpolation.
#[test]
fn mesa_affine_render_for_the_readme() {
    let exe = match harness::build() {
        Ok(e) => e,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let (scene, o) = fixture("phong-sphere.toml");
    let img = match mesa(&exe, "readme", &scene, &o, MesaChange::Affine) {
        Ok(i) => i,
        Err(harness::Unavailable(why)) => return skip_or_fail(&why),
    };
    let Pixels::Exr(values) = &img.pixels else {
        unreachable!("mesa() reads floats")
    };
    let png = Image::from_colors(scene.width, scene.height, values, Some(Encoding::Linear));
    let Pixels::Png8 { codes, .. } = &png.pixels else {
        unreachable!()
    };
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mesa-affine-phong-sphere.png");
    let rgb: Vec<u8> = codes.iter().flatten().copied().collect();
    shadelab_report::images::write_png_rgb8(&path, scene.width, scene.height, &rgb)
        .expect("write the PNG");
    say(&format!(
        "verify: wrote Mesa's affine render to {}",
        path.display()
    ));
    let (failing, best, runner, sentence) = judge(&scene, &o, &png);
    let (name, share) = best.expect("diagnosed");
    say(&format!(
        "verify: Mesa affine phong-sphere PNG: {failing} failing, '{name}' {share:.3}, runner-up {runner:.3}: {sentence}"
    ));
    assert_eq!(name, "affine interpolation");
    assert!(share >= MIN_EXPLAINED && share - runner >= MIN_MARGIN);
}
