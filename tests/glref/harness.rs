//! The bridge to tools/glref: flattens a scene into the harness's draw list (world-space
//! triangles in the core's primitive order, camera matrices as the core computes them, lights and
//! materials), compiles the C harness, runs it and reads its float buffer back with row 0 at the
//! top; in timing mode (`--repeat`, benches/llvmpipe.rs) it reads the frame times the harness
//! measured itself. Invariant: triangle k of the draw list is the core's primitive k, so GL's
//! `gl_PrimitiveID` and the core's primitive ids name the same triangle.

use shadelab_core::glam::{Mat4, Vec3, Vec4};
use shadelab_core::illum::unit_normal;
use shadelab_core::raster::{Viewport, scanline_rows};
use shadelab_core::{
    AmbientTerm, ClampVertexColors, Cull, DepthCueDistance, FlatMode, Instance, Interpolation,
    PhongNormals, PolygonMode, RenderOptions, Shading, SpecularGate, TwoSided,
};
use shadelab_core::{AttenuationClamp, LightKind, Primitive, Projection, Scene, Specular};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One triangle in world space, as both renderers see it.
#[derive(Clone, Copy, Debug)]
pub struct WorldTri {
    /// Material index.
    pub material: usize,
    /// World positions.
    pub p: [Vec3; 3],
    /// Unit world normals (normal matrix, renormalised; +z if degenerate, as the core does).
    pub n: [Vec3; 3],
    /// Unit world facet normal.
    pub facet: Vec3,
    /// Centroid (where flat shading evaluates the model).
    pub centroid: Vec3,
    /// Which instance, face and mesh corners it came from (to check the order against the core).
    pub origin: (u32, u32, [u32; 3]),
    /// The source polygon, where the core fills it by the scanline walk (set by
    /// [`attach_scanline_polygons`]); GL then emulates the walk over it in the fragment shader.
    pub polygon: Option<PolygonCorners>,
}

/// Most corners of a polygon tools/glref's scanline emulation takes (its vertex attributes).
pub const MAX_POLYGON_CORNERS: usize = 4;

/// A source polygon's corners in face order: world positions and unit world normals (as
/// [`WorldTri::p`] and [`WorldTri::n`]).
#[derive(Clone, Copy, Debug)]
pub struct PolygonCorners {
    /// Number of corners (3 to [`MAX_POLYGON_CORNERS`]).
    pub len: usize,
    /// World positions.
    pub p: [Vec3; MAX_POLYGON_CORNERS],
    /// Unit world normals.
    pub n: [Vec3; MAX_POLYGON_CORNERS],
}

/// [`world_triangles_with`] under the default flat rule (once per source polygon).
pub fn world_triangles(scene: &Scene, instances: &[Instance]) -> Vec<WorldTri> {
    world_triangles_with(scene, instances, FlatMode::Polygon)
}

/// Triangulate every face of every instance as the core does, skipping zero-area faces and triangles as
/// docs/model.md §2 and the core do, transforming positions with `world_from_object` and normals
/// with the inverse transpose (`Instance::normal_matrix`), renormalised. Flat shading's point and
/// normal follow `flat`: per polygon, the polygon's area centroid (computed here in f64,
/// independently of the core) and its Newell normal; per triangle, the triangle's own.
pub fn world_triangles_with(
    scene: &Scene,
    instances: &[Instance],
    flat: FlatMode,
) -> Vec<WorldTri> {
    let mut out = Vec::new();
    for (ii, inst) in instances.iter().enumerate() {
        let mesh = &scene.meshes[inst.mesh];
        for f in 0..mesh.face_count() {
            let newell = mesh.face_normal_unnormalized(f);
            if unit_normal(newell).is_none() {
                continue;
            }
            let face = mesh.face(f);
            let polygon_flat = (face.len() > 3 && flat == FlatMode::Polygon).then(|| {
                let facet = unit_normal(inst.normal_matrix * newell);
                let world: Vec<Vec3> = face
                    .iter()
                    .map(|&c| {
                        inst.world_from_object
                            .transform_point3(mesh.positions[c as usize])
                    })
                    .collect();
                facet.map(|n| (n, polygon_area_centroid(&world, n)))
            });
            if polygon_flat == Some(None) {
                continue;
            }
            // The core's triangulation: the fan, or ear clipping for a concave polygon.
            let triangles: Vec<[u32; 3]> = if face.len() > 3 && !mesh.face_is_convex(f) {
                mesh.face_triangles(f)
                    .into_iter()
                    .map(|t| t.map(|k| face[k as usize]))
                    .collect()
            } else {
                (1..face.len() - 1)
                    .map(|k| [face[0], face[k], face[k + 1]])
                    .collect()
            };
            for corners in triangles {
                let po = corners.map(|c| mesh.positions[c as usize]);
                let Some(_) = unit_normal((po[1] - po[0]).cross(po[2] - po[0])) else {
                    continue;
                };
                let Some(facet) =
                    unit_normal(inst.normal_matrix * (po[1] - po[0]).cross(po[2] - po[0]))
                else {
                    continue;
                };
                let p = po.map(|q| inst.world_from_object.transform_point3(q));
                let n = corners.map(|c| {
                    unit_normal(inst.normal_matrix * mesh.normals[c as usize]).unwrap_or(Vec3::Z)
                });
                let (facet, centroid) = polygon_flat
                    .flatten()
                    .unwrap_or((facet, (p[0] + p[1] + p[2]) / 3.0));
                out.push(WorldTri {
                    material: inst.material,
                    p,
                    n,
                    facet,
                    centroid,
                    origin: (ii as u32, f as u32, corners),
                    polygon: None,
                });
            }
        }
    }
    out
}

/// Under `o.polygon_mode == PolygonMode::Scanline`, give every triangle of `tris` (from
/// [`world_triangles_with`]) whose source face the core fills by the scanline walk its polygon:
/// faces with more than three corners that lie wholly inside the near, far and guard-band planes
/// (`raster::scanline_rows`; others the core draws as their fan, and so does GL). Panics on a
/// polygon with more than [`MAX_POLYGON_CORNERS`] corners, which the emulation cannot take.
// Used by tests/verify.rs; tests/glref.rs compares triangulated renders only.
#[allow(dead_code)]
pub fn attach_scanline_polygons(
    scene: &Scene,
    instances: &[Instance],
    o: &RenderOptions,
    tris: &mut [WorldTri],
) {
    if o.polygon_mode != PolygonMode::Scanline {
        return;
    }
    let (w, h) = (scene.width, scene.height);
    let clip_from_world = o.pixel_centre.clip_from_world(&scene.camera, w, h);
    let vp = Viewport {
        width: w,
        height: h,
    };
    for t in tris {
        let (ii, f, _) = t.origin;
        let inst = &instances[ii as usize];
        let mesh = &scene.meshes[inst.mesh];
        let face = mesh.face(f as usize);
        if face.len() <= 3 {
            continue;
        }
        assert!(
            face.len() <= MAX_POLYGON_CORNERS,
            "glref's scanline emulation takes polygons of at most {MAX_POLYGON_CORNERS} corners, \
             face {f} has {}",
            face.len()
        );
        let mut c = PolygonCorners {
            len: face.len(),
            p: [Vec3::ZERO; MAX_POLYGON_CORNERS],
            n: [Vec3::ZERO; MAX_POLYGON_CORNERS],
        };
        for (k, &v) in face.iter().enumerate() {
            c.p[k] = inst
                .world_from_object
                .transform_point3(mesh.positions[v as usize]);
            c.n[k] = unit_normal(inst.normal_matrix * mesh.normals[v as usize]).unwrap_or(Vec3::Z);
        }
        let clip: Vec<Vec4> = c.p[..c.len]
            .iter()
            .map(|&p| clip_from_world * p.extend(1.0))
            .collect();
        if scanline_rows(&clip, vp).is_some() {
            t.polygon = Some(c);
        }
    }
}

/// The area centroid of a planar polygon in f64: the sum of its boundary's contributions
/// (x_k + x_{k+1}) (x_k × x_{k+1})·n / 3, over twice its area, about the first vertex (Green's
/// theorem in the polygon's plane).
fn polygon_area_centroid(p: &[Vec3], n: Vec3) -> Vec3 {
    let o = p[0].as_dvec3();
    let n = n.as_dvec3();
    let (mut sum, mut area2) = (shadelab_core::glam::DVec3::ZERO, 0.0f64);
    for k in 0..p.len() {
        let a = p[k].as_dvec3() - o;
        let b = p[(k + 1) % p.len()].as_dvec3() - o;
        let w = a.cross(b).dot(n);
        sum += (a + b) * w;
        area2 += w;
    }
    (o + sum / (3.0 * area2)).as_vec3()
}

/// Whether our triangle list is the core's primitive table, in order.
pub fn same_order(tris: &[WorldTri], prims: &[Primitive]) -> bool {
    tris.len() == prims.len()
        && tris
            .iter()
            .zip(prims)
            .all(|(t, p)| t.origin == (p.instance, p.face, p.corners) && !p.polygon)
}

/// Renumber the framebuffer's primitive ids of a render with culled faces (`out`, whose table
/// lacks them) as the indices of `tris`, the draw list of every triangle, so that it compares
/// with GL's `gl_PrimitiveID`.
// Not every crate including the harness culls.
#[allow(dead_code)]
pub fn prims_as_draw_list(out: &mut shadelab_core::RenderOutput, tris: &[WorldTri]) {
    let index: std::collections::HashMap<_, u32> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| (t.origin, i as u32))
        .collect();
    let to_tri: Vec<u32> = (out.primitives.iter())
        .map(|p| index[&(p.instance, p.face, p.corners)])
        .collect();
    for p in &mut out.fb.prim {
        if *p != shadelab_core::NO_PRIM {
            *p = to_tri[*p as usize];
        }
    }
}

fn v3(s: &mut String, v: Vec3) {
    // `{:e}` prints the shortest decimal that round-trips to the same f32; strtof reads it back
    // exactly, so both renderers see bit-identical inputs.
    write!(s, " {:e} {:e} {:e}", v.x, v.y, v.z).expect("write to String");
}

fn m4(s: &mut String, m: Mat4) {
    for x in m.to_cols_array() {
        write!(s, " {x:e}").expect("write to String");
    }
}

/// The draw list (format: tools/glref/README.md) of `scene` drawn with `o`.
pub fn draw_list(scene: &Scene, o: &RenderOptions, tris: &[WorldTri]) -> String {
    let cam = &scene.camera;
    let l = &scene.lighting;
    let mut s = String::from("glref 1\n");
    writeln!(s, "size {} {}", scene.width, scene.height).unwrap();
    s.push_str("view");
    m4(&mut s, cam.view_from_world());
    s.push_str("\nproj");
    m4(
        &mut s,
        cam.clip_from_view(scene.width as f32 / scene.height as f32),
    );
    s.push_str("\neye");
    v3(&mut s, cam.eye);
    s.push_str("\nforward");
    v3(&mut s, cam.forward());
    let ortho = matches!(cam.projection, Projection::Orthographic { .. });
    let shading = match o.shading {
        Shading::Flat => 0,
        Shading::Gouraud => 1,
        Shading::Phong => 2,
    };
    writeln!(
        s,
        "\northo {}\nshading {shading}\naffine {}\nclamp {}\nblinn {}",
        ortho as u8,
        (o.interpolation == Interpolation::Affine) as u8,
        (o.clamp_vertex_colors == ClampVertexColors::Clamp) as u8,
        (l.specular == Specular::BlinnPhong) as u8,
    )
    .unwrap();
    let scanline = o.polygon_mode == PolygonMode::Scanline;
    writeln!(
        s,
        "rules {} {} {} {} {}\npolygons {}\ncull {}",
        (o.phong_normals == PhongNormals::Renormalized) as u8,
        (o.rules.specular_gate == SpecularGate::Always) as u8,
        (o.rules.depth_cue_distance == DepthCueDistance::Radial) as u8,
        (o.two_sided == TwoSided::On) as u8,
        (o.rules.ambient == AmbientTerm::WithObjectColor) as u8,
        scanline as u8,
        match o.cull {
            Cull::None => 0,
            Cull::Back => 1,
            Cull::Front => 2,
        },
    )
    .unwrap();
    s.push_str("ambient");
    v3(&mut s, l.ambient);
    match &l.depth_cue {
        None => s.push_str("\ndepthcue 0\n"),
        Some(dc) => {
            write!(
                s,
                "\ndepthcue 1 {:e} {:e} {:e} {:e}",
                dc.z_front, dc.z_back, dc.s_front, dc.s_back
            )
            .unwrap();
            v3(&mut s, dc.color);
            s.push('\n');
        }
    }
    writeln!(s, "lights {}", l.lights.len()).unwrap();
    for light in &l.lights {
        match light.kind {
            LightKind::Point { position } => {
                s.push_str("point");
                v3(&mut s, position);
            }
            LightKind::Directional { to_light } => {
                s.push_str("dir");
                v3(&mut s, to_light);
            }
        }
        v3(&mut s, light.intensity);
        v3(&mut s, Vec3::from_array(light.attenuation.c));
        let clamp = light.attenuation.clamp == AttenuationClamp::AtMostOne;
        writeln!(s, " {}", clamp as u8).unwrap();
    }
    writeln!(s, "materials {}", scene.materials.len()).unwrap();
    for m in &scene.materials {
        for v in [m.ka, m.kd, m.ks, m.od] {
            v3(&mut s, v);
        }
        writeln!(s, " {:e}", m.n).unwrap();
    }
    writeln!(s, "triangles {}", tris.len()).unwrap();
    for t in tris {
        write!(s, "{}", t.material).unwrap();
        for k in 0..3 {
            v3(&mut s, t.p[k]);
            v3(&mut s, t.n[k]);
        }
        v3(&mut s, t.centroid);
        v3(&mut s, t.facet);
        if scanline {
            match &t.polygon {
                None => s.push_str(" 0"),
                Some(c) => {
                    write!(s, " {}", c.len).unwrap();
                    for k in 0..c.len {
                        v3(&mut s, c.p[k]);
                        v3(&mut s, c.n[k]);
                    }
                }
            }
        }
        s.push('\n');
    }
    s
}

/// Why the harness is not available.
#[derive(Debug)]
pub struct Unavailable(pub String);

/// Exit code of the harness when it cannot make an OSMesa context (tools/glref/glref.c).
const EXIT_NO_CONTEXT: i32 = 77;

/// Compile tools/glref/glref.c into the test's scratch directory and return the binary's path.
/// Compiles once per process: tests running in parallel share the binary (two threads each
/// compiling and then running their copy hit "Text file busy" on exec).
pub fn build() -> Result<PathBuf, Unavailable> {
    static BUILT: std::sync::OnceLock<Result<PathBuf, String>> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| compile().map_err(|Unavailable(why)| why))
        .clone()
        .map_err(Unavailable)
}

fn compile() -> Result<PathBuf, Unavailable> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/glref/glref.c");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("glref");
    std::fs::create_dir_all(&dir)
        .map_err(|e| Unavailable(format!("cannot create {}: {e}", dir.display())))?;
    let exe = dir.join("glref");
    // Compile under a private name, then rename: two test processes never see a half-written file.
    let tmp = dir.join(format!("glref.{}.tmp", std::process::id()));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .args(["-O2", "-std=c99", "-o"])
        .arg(&tmp)
        .arg(&src)
        .args(["-lOSMesa", "-lm"])
        .output()
        .map_err(|e| Unavailable(format!("cannot run the C compiler '{cc}': {e}")))?;
    if !out.status.success() {
        return Err(Unavailable(format!(
            "compiling {} with '{cc} ... -lOSMesa' failed (is libosmesa6-dev installed? run \
             tools/glref/install.sh):\n{}",
            src.display(),
            String::from_utf8_lossy(&out.stderr).trim_end()
        )));
    }
    std::fs::rename(&tmp, &exe)
        .map_err(|e| Unavailable(format!("cannot move the harness to {}: {e}", exe.display())))?;
    Ok(exe)
}

/// GL's image: RGB per pixel and GL's primitive id (None where GL covered nothing), row 0 = top.
pub struct GlImage {
    /// Linear colour.
    pub color: Vec<Vec3>,
    /// `gl_PrimitiveID` of the visible triangle.
    pub prim: Vec<Option<u32>>,
}

/// Write `list` to `dir/name.txt`; returns that path and the path of the image the harness
/// writes for it (`dir/name.f32`).
pub fn write_list(dir: &Path, name: &str, list: &str) -> (PathBuf, PathBuf) {
    let list_path = dir.join(format!("{name}.txt"));
    std::fs::write(&list_path, list).expect("writing the draw list into the scratch directory");
    (list_path, dir.join(format!("{name}.f32")))
}

/// Run the harness with `extra` arguments after the two paths and `LP_NUM_THREADS` set to
/// `lp_threads` (inherited when `None`); returns its stdout. Exit code 77 (no OSMesa context) is
/// [`Unavailable`]; any other failure is a bug in the harness or the draw list and panics.
fn invoke(
    exe: &Path,
    list_path: &Path,
    out_path: &Path,
    extra: &[String],
    lp_threads: Option<usize>,
) -> Result<String, Unavailable> {
    let mut cmd = Command::new(exe);
    cmd.arg(list_path)
        .arg(out_path)
        .args(extra)
        .env("LIBGL_ALWAYS_SOFTWARE", "1");
    if let Some(t) = lp_threads {
        cmd.env("LP_NUM_THREADS", t.to_string());
    }
    let out = cmd.output().expect("running the compiled harness");
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => Ok(String::from_utf8_lossy(&out.stdout).into_owned()),
        Some(EXIT_NO_CONTEXT) => Err(Unavailable(stderr.trim_end().to_string())),
        _ => panic!(
            "glref harness failed on {}: {}",
            list_path.display(),
            stderr.trim_end()
        ),
    }
}

/// Run the harness on `list` (written to `dir/name.txt`), returning GL's image.
pub fn run(
    exe: &Path,
    dir: &Path,
    name: &str,
    list: &str,
    w: u32,
    h: u32,
) -> Result<GlImage, Unavailable> {
    let (list_path, out_path) = write_list(dir, name, list);
    invoke(exe, &list_path, &out_path, &[], None)?;
    Ok(read_image(&out_path, w, h))
}

/// What the harness measured itself in `--repeat` mode (tools/glref/README.md): wall time of each
/// timed frame (clear + draw + glFinish), after one untimed warm-up frame.
#[derive(Clone, Debug)]
pub struct FrameTimes {
    /// `GL_RENDERER`, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub renderer: String,
    /// `GL_VERSION`, e.g. `4.5 (Core Profile) Mesa 22.3.6`.
    pub version: String,
    /// Wall time of each timed frame, ns, in order.
    pub frame_ns: Vec<u64>,
    /// Sum of `frame_ns`.
    pub total_ns: u64,
    /// Median of `frame_ns`.
    pub median_ns: u64,
    /// CPU time of the whole process (all threads) over the timed frames, ns.
    pub cpu_ns: u64,
}

/// Run the harness on the draw list at `list_path` in timing mode: `repeat` timed frames with
/// llvmpipe's `LP_NUM_THREADS` = `lp_threads` (its default when `None`). The last frame's image is
/// left at `out_path`.
pub fn time_frames(
    exe: &Path,
    list_path: &Path,
    out_path: &Path,
    repeat: u64,
    lp_threads: Option<usize>,
) -> Result<FrameTimes, Unavailable> {
    let extra = ["--repeat".to_string(), repeat.to_string()];
    let stdout = invoke(exe, list_path, out_path, &extra, lp_threads)?;
    let mut t = FrameTimes {
        renderer: String::new(),
        version: String::new(),
        frame_ns: Vec::new(),
        total_ns: 0,
        median_ns: 0,
        cpu_ns: 0,
    };
    let ns = |v: &str| -> u64 {
        v.parse()
            .unwrap_or_else(|_| panic!("glref timing output: expected ns, found '{v}'"))
    };
    for line in stdout.lines() {
        let Some((key, value)) = line.split_once(": ") else {
            panic!("glref timing output: expected 'key: value', found '{line}'");
        };
        match key {
            "renderer" => t.renderer = value.to_string(),
            "version" => t.version = value.to_string(),
            "frame_ns" => t.frame_ns.push(ns(value)),
            "total_ns" => t.total_ns = ns(value),
            "median_ns" => t.median_ns = ns(value),
            "cpu_ns" => t.cpu_ns = ns(value),
            _ => {}
        }
    }
    assert_eq!(
        t.frame_ns.len() as u64,
        repeat,
        "glref --repeat {repeat} reported {} frame times:\n{stdout}",
        t.frame_ns.len()
    );
    Ok(t)
}

/// Read the harness's `w × h` float image at `path` (rows bottom-up) with row 0 at the top.
pub fn read_image(path: &Path, w: u32, h: u32) -> GlImage {
    let bytes = std::fs::read(path).expect("reading the harness output");
    let (w, h) = (w as usize, h as usize);
    assert_eq!(bytes.len(), 16 * w * h, "harness output size for {w}×{h}");
    let f: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let mut color = vec![Vec3::ZERO; w * h];
    let mut prim = vec![None; w * h];
    for gl_row in 0..h {
        // GL stores rows bottom-up (window y up); our row 0 is the top row.
        let row = h - 1 - gl_row;
        for x in 0..w {
            let px = Vec4::from_slice(&f[4 * (gl_row * w + x)..]);
            color[row * w + x] = px.truncate();
            prim[row * w + x] = (px.w > 0.0).then(|| px.w as u32 - 1);
        }
    }
    GlImage { color, prim }
}
