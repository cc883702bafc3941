//! Scene files: TOML in, a validated [`shadelab_core::Scene`] out. Owns the file format (key names,
//! defaults, relative mesh paths) and its error messages; every error names the file and the key
//! or line, and what was expected. Invariant: a scene returned by [`load_scene`] renders without a
//! scene-graph error (names resolved, no cycles, finite numbers).

pub mod input;

use glam::{Mat4, Vec3};
use serde::Deserialize;
use shadelab_core::{
    AmbientTerm, Attenuation, AttenuationClamp, Camera, ClampVertexColors, Cull, DepthCue,
    DepthCueDistance, Diagonal, FlatMode, Interpolation, Light, LightKind, Lighting, Material,
    Mesh, Node, NormalMatrix, PhongNormals, PixelCentre, PolygonMode, Projection, RenderOptions,
    Scene, SceneGraph, Shading, Specular, SpecularGate, Transform, TwoSided,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A scene-file error: which file, which key or line, what was expected.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct SceneFileError {
    /// The scene file.
    pub path: PathBuf,
    /// What was wrong, naming the key or line.
    pub message: String,
}

/// A mesh referenced by a scene, with how its normals were obtained.
#[derive(Clone, Debug)]
pub struct MeshSource {
    /// The path as resolved.
    pub path: PathBuf,
    /// Human-readable note on the normals ("from the file", "computed: …").
    pub normals_note: String,
    /// Where the mesh's vertices and faces are in the file.
    pub file_ids: shadelab_mesh::ids::FileIds,
}

/// A loaded scene and where its meshes came from.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    /// The validated scene.
    pub scene: Scene,
    /// The file's `[shading]` section (shading, interpolation, polygons, clamp) over the
    /// default render options.
    pub options: RenderOptions,
    /// One entry per mesh in `scene.meshes`.
    pub mesh_sources: Vec<MeshSource>,
    /// What loads but will not render as meant (depth precision, nothing in view, meshes read
    /// with partial normals), each naming the file and key.
    pub warnings: Vec<String>,
}

/// Largest `far / near` of a perspective camera before depth precision is exhausted: window
/// depth `≈ 1 − near / z` crowds towards 1, where f32 steps are `f32::EPSILON / 2`, so at the far
/// plane one step spans `z² / near · ε / 2`; past `far / near = 2 / ε` (about 1.7e7) a step is
/// larger than the distance itself and surfaces at the back fight at random.
pub const MAX_FAR_NEAR_RATIO: f64 = 2.0 / f32::EPSILON as f64;

/// Most instances [`scene_warnings`] looks at for the nothing-in-view test (the render's own
/// default limit).
const VIEW_TEST_MAX_INSTANCES: usize = 1_000_000;

/// Warnings for a scene that loads but will not render as meant: a perspective camera whose
/// `far / near` exceeds [`MAX_FAR_NEAR_RATIO`], no node drawing a mesh, or every mesh's bounds
/// outside the view (beside a side of the frustum, before `near` or past `far`).
pub fn scene_warnings(scene: &Scene, path: &Path) -> Vec<String> {
    let mut w = Vec::new();
    let cam = &scene.camera;
    let (near, far) = (cam.near as f64, cam.far as f64);
    if !cam.is_orthographic() && far / near > MAX_FAR_NEAR_RATIO {
        w.push(format!(
            "{}: keys `camera.near` = {near:e} and `camera.far` = {far:e}: far / near = {:.1e} \
             exceeds {MAX_FAR_NEAR_RATIO:.1e}, the f32 depth buffer's precision; distant \
             surfaces will fight (raise near or lower far)",
            path.display(),
            far / near
        ));
    }
    let Ok(instances) = scene.graph.instances(VIEW_TEST_MAX_INSTANCES) else {
        return w;
    };
    if instances.is_empty() {
        w.push(format!(
            "{}: [[nodes]]: no node draws a mesh (none has `mesh`, or none is reachable from a \
             root); the image is the background only",
            path.display()
        ));
        return w;
    }
    let clip = cam.clip_from_world(scene.width.max(1), scene.height.max(1));
    let visible = instances.iter().any(|i| {
        let Some((lo, hi)) = scene.meshes[i.mesh].bounds() else {
            return false;
        };
        let corners: Vec<Vec3> = (0..8)
            .map(|k| {
                let c = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                i.world_from_object.transform_point3(c)
            })
            .collect();
        let all = |f: &dyn Fn(Vec3) -> bool| corners.iter().all(|&c| f(c));
        let cl = |c: Vec3| clip * c.extend(1.0);
        let outside = all(&|c| cam.eye_depth(c) < cam.near)
            || all(&|c| cam.eye_depth(c) > cam.far)
            || all(&|c| cl(c).x > cl(c).w)
            || all(&|c| cl(c).x < -cl(c).w)
            || all(&|c| cl(c).y > cl(c).w)
            || all(&|c| cl(c).y < -cl(c).w);
        !outside
    });
    if !visible {
        w.push(format!(
            "{}: nothing is drawn: every mesh lies outside the camera's view (check \
             `camera.eye`, `camera.target`, `camera.near` / `camera.far` and the nodes' \
             transforms)",
            path.display()
        ));
    }
    w
}

/// RGB value or scalar (a grey triple) in the file.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(untagged)]
enum Rgb {
    Scalar(f64),
    Triple([f64; 3]),
}

impl Rgb {
    fn vec(self) -> Vec3 {
        match self {
            Rgb::Scalar(s) => Vec3::splat(s as f32),
            Rgb::Triple(t) => Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileImage {
    width: u32,
    height: u32,
    #[serde(default)]
    background: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileCamera {
    #[serde(default = "default_projection")]
    projection: String,
    eye: [f64; 3],
    target: [f64; 3],
    #[serde(default = "default_up")]
    up: [f64; 3],
    #[serde(default)]
    fovy_deg: Option<f64>,
    #[serde(default)]
    ortho_height: Option<f64>,
    #[serde(default = "default_near")]
    near: f64,
    #[serde(default = "default_far")]
    far: f64,
}

fn default_projection() -> String {
    "perspective".into()
}
fn default_up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}
fn default_near() -> f64 {
    0.1
}
fn default_far() -> f64 {
    100.0
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileShading {
    #[serde(default)]
    model: Option<String>,
    #[serde(default)]
    interpolation: Option<String>,
    #[serde(default)]
    specular: Option<String>,
    #[serde(default)]
    polygons: Option<String>,
    #[serde(default)]
    flat: Option<String>,
    #[serde(default)]
    clamp_vertex_colors: Option<bool>,
    #[serde(default)]
    normal_matrix: Option<String>,
    #[serde(default)]
    phong_normals: Option<String>,
    #[serde(default)]
    two_sided: Option<bool>,
    #[serde(default)]
    cull: Option<String>,
    #[serde(default)]
    pixel_centre: Option<String>,
    #[serde(default)]
    diagonal: Option<String>,
    #[serde(default)]
    ambient: Option<String>,
    #[serde(default)]
    specular_gate: Option<String>,
    #[serde(default)]
    depth_cue_distance: Option<String>,
}

/// The value of the optional string key `shading.<key>` among `choices` (the first is the
/// default), or an error naming the key and the choices.
fn choice<T: Copy>(
    ctx: &Ctx<'_>,
    key: &str,
    value: Option<&str>,
    choices: &[(&str, T)],
) -> Result<T, SceneFileError> {
    let Some(v) = value else {
        return Ok(choices[0].1);
    };
    choices
        .iter()
        .find(|(name, _)| *name == v)
        .map(|&(_, t)| t)
        .ok_or_else(|| {
            let names: Vec<String> = choices.iter().map(|(n, _)| format!("\"{n}\"")).collect();
            ctx.err(format!(
                "key `shading.{key}`: expected {}, got \"{v}\"",
                names.join(" or ")
            ))
        })
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileAmbient {
    intensity: Rgb,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileLight {
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    position: Option<[f64; 3]>,
    #[serde(default)]
    to_light: Option<[f64; 3]>,
    intensity: Rgb,
    #[serde(default)]
    attenuation: Option<[f64; 3]>,
    #[serde(default)]
    attenuation_clamp: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileDepthCue {
    z_front: f64,
    z_back: f64,
    s_front: f64,
    s_back: f64,
    color: Rgb,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileMaterial {
    #[serde(default)]
    ka: Option<Rgb>,
    #[serde(default)]
    kd: Option<Rgb>,
    #[serde(default)]
    ks: Option<Rgb>,
    #[serde(default)]
    od: Option<Rgb>,
    #[serde(default)]
    n: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRotate {
    axis: [f64; 3],
    angle_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileNode {
    name: String,
    #[serde(default)]
    children: Vec<String>,
    #[serde(default)]
    mesh: Option<String>,
    #[serde(default)]
    material: Option<String>,
    #[serde(default)]
    translate: Option<[f64; 3]>,
    #[serde(default)]
    rotate: Option<FileRotate>,
    #[serde(default)]
    scale: Option<Rgb>,
    /// Row-major 4×4 (as written on paper), converted to column vectors.
    #[serde(default)]
    matrix: Option<[[f64; 4]; 4]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScene {
    image: FileImage,
    camera: FileCamera,
    #[serde(default)]
    shading: FileShading,
    #[serde(default)]
    ambient: Option<FileAmbient>,
    #[serde(default)]
    lights: Vec<FileLight>,
    #[serde(default)]
    depth_cue: Option<FileDepthCue>,
    #[serde(default)]
    materials: std::collections::BTreeMap<String, FileMaterial>,
    nodes: Vec<FileNode>,
}

/// Parse a shading model name.
pub fn parse_shading(s: &str) -> Option<Shading> {
    match s {
        "flat" => Some(Shading::Flat),
        "gouraud" => Some(Shading::Gouraud),
        "phong" => Some(Shading::Phong),
        _ => None,
    }
}

/// Parse an interpolation name.
pub fn parse_interpolation(s: &str) -> Option<Interpolation> {
    match s {
        "perspective" => Some(Interpolation::Perspective),
        "affine" => Some(Interpolation::Affine),
        _ => None,
    }
}

struct Ctx<'a> {
    path: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, message: impl Into<String>) -> SceneFileError {
        SceneFileError {
            path: self.path.to_owned(),
            message: message.into(),
        }
    }

    fn finite(&self, key: &str, v: &[f64]) -> Result<(), SceneFileError> {
        if v.iter().all(|x| x.is_finite() && x.abs() < f32::MAX as f64) {
            Ok(())
        } else {
            Err(self.err(format!("key `{key}`: expected finite numbers, got {v:?}")))
        }
    }

    fn vec3(&self, key: &str, v: [f64; 3]) -> Result<Vec3, SceneFileError> {
        self.finite(key, &v)?;
        Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
    }

    fn rgb(&self, key: &str, v: Rgb) -> Result<Vec3, SceneFileError> {
        match v {
            Rgb::Scalar(s) => self.finite(key, &[s])?,
            Rgb::Triple(t) => self.finite(key, &t)?,
        }
        Ok(v.vec())
    }

    fn num(&self, key: &str, v: f64) -> Result<f32, SceneFileError> {
        self.finite(key, &[v])?;
        Ok(v as f32)
    }
}

/// Largest scene file [`load_scene`] reads (64 MiB), unless the environment variable
/// `SHADELAB_MAX_INPUT_BYTES` ([`shadelab_mesh::obj::INPUT_LIMIT_ENV`]) sets another number of
/// bytes. Checked before reading.
pub const MAX_SCENE_BYTES: u64 = 64 << 20;

/// Load and validate a scene file, loading its meshes relative to the file's folder.
pub fn load_scene(path: &Path) -> Result<LoadedScene, SceneFileError> {
    let ctx = Ctx { path };
    let bytes = shadelab_mesh::obj::read_with_limit(
        path,
        shadelab_mesh::obj::input_limit(MAX_SCENE_BYTES),
        "a scene file",
    )
    .map_err(|e| ctx.err(e))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        ctx.err(format!(
            "line {line}: not UTF-8 text (byte {at}); a scene file is TOML text"
        ))
    })?;
    parse_scene(&text, path)
}

/// Parse scene text as if it were the file at `path` (meshes resolve relative to its folder).
pub fn parse_scene(text: &str, path: &Path) -> Result<LoadedScene, SceneFileError> {
    let ctx = Ctx { path };
    let file: FileScene = toml::from_str(text).map_err(|e| {
        let msg = e.message().to_string();
        match e.span() {
            Some(span) => {
                let start = span.start.min(text.len());
                let line = text[..start].matches('\n').count() + 1;
                // Quote the offending line: toml's message names the expected type but not the
                // key (e.g. `invalid type: string "32", expected u32`).
                let line_text: String = text
                    .lines()
                    .nth(line - 1)
                    .unwrap_or("")
                    .trim()
                    .chars()
                    .take(80)
                    .collect();
                ctx.err(format!("line {line} (`{line_text}`): {msg}"))
            }
            None => ctx.err(msg),
        }
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));

    // Image.
    let max_side = shadelab_core::raster::MAX_DIMENSION;
    for (key, v) in [
        ("image.width", file.image.width),
        ("image.height", file.image.height),
    ] {
        if v == 0 || v > max_side {
            return Err(ctx.err(format!(
                "key `{key}`: expected 1 to {max_side} pixels, got {v}"
            )));
        }
    }
    let background = match file.image.background {
        Some(b) => ctx.vec3("image.background", b)?,
        None => Vec3::ZERO,
    };

    // Camera.
    let c = &file.camera;
    let projection = match c.projection.as_str() {
        "perspective" => {
            let fovy = c.fovy_deg.unwrap_or(40.0);
            Projection::Perspective {
                fovy: ctx.num("camera.fovy_deg", fovy)?.to_radians(),
            }
        }
        "orthographic" => {
            let h = c.ortho_height.ok_or_else(|| {
                ctx.err("key `camera.ortho_height`: required for an orthographic camera (world-space view height)")
            })?;
            Projection::Orthographic {
                height: ctx.num("camera.ortho_height", h)?,
            }
        }
        other => {
            return Err(ctx.err(format!(
                "key `camera.projection`: expected \"perspective\" or \"orthographic\", got \"{other}\""
            )));
        }
    };
    let camera = Camera::new(
        ctx.vec3("camera.eye", c.eye)?,
        ctx.vec3("camera.target", c.target)?,
        ctx.vec3("camera.up", c.up)?,
        projection,
        ctx.num("camera.near", c.near)?,
        ctx.num("camera.far", c.far)?,
    )
    .map_err(|e| ctx.err(format!("section [camera]: {e}")))?;

    // Shading options.
    let mut options = RenderOptions::default();
    let sh = &file.shading;
    if let Some(m) = &sh.model {
        options.shading = parse_shading(m).ok_or_else(|| {
            ctx.err(format!(
                "key `shading.model`: expected \"flat\", \"gouraud\" or \"phong\", got \"{m}\""
            ))
        })?;
    }
    if let Some(i) = &sh.interpolation {
        options.interpolation = parse_interpolation(i).ok_or_else(|| {
            ctx.err(format!(
                "key `shading.interpolation`: expected \"perspective\" or \"affine\", got \"{i}\""
            ))
        })?;
    }
    let specular = match sh.specular.as_deref() {
        None | Some("phong") => Specular::Phong,
        Some("blinn-phong") => Specular::BlinnPhong,
        Some(o) => {
            return Err(ctx.err(format!(
                "key `shading.specular`: expected \"phong\" or \"blinn-phong\", got \"{o}\""
            )));
        }
    };
    options.polygon_mode = match sh.polygons.as_deref() {
        None | Some("triangulate") => PolygonMode::Triangulate,
        Some("scanline") => PolygonMode::Scanline,
        Some(o) => {
            return Err(ctx.err(format!(
                "key `shading.polygons`: expected \"triangulate\" or \"scanline\", got \"{o}\""
            )));
        }
    };
    options.flat = choice(
        &ctx,
        "flat",
        sh.flat.as_deref(),
        &[
            ("polygon", FlatMode::Polygon),
            ("triangle", FlatMode::Triangle),
            ("provoking-vertex", FlatMode::ProvokingVertex),
        ],
    )?;
    if sh.clamp_vertex_colors == Some(false) {
        options.clamp_vertex_colors = ClampVertexColors::Unclamped;
    }
    options.normal_matrix = choice(
        &ctx,
        "normal_matrix",
        sh.normal_matrix.as_deref(),
        &[
            ("inverse-transpose", NormalMatrix::InverseTranspose),
            ("model", NormalMatrix::ModelMatrix),
        ],
    )?;
    options.phong_normals = choice(
        &ctx,
        "phong_normals",
        sh.phong_normals.as_deref(),
        &[
            ("renormalized", PhongNormals::Renormalized),
            ("unnormalized", PhongNormals::Unnormalized),
        ],
    )?;
    if sh.two_sided == Some(true) {
        options.two_sided = TwoSided::On;
    }
    options.cull = choice(
        &ctx,
        "cull",
        sh.cull.as_deref(),
        &[
            ("none", Cull::None),
            ("back", Cull::Back),
            ("front", Cull::Front),
        ],
    )?;
    options.pixel_centre = choice(
        &ctx,
        "pixel_centre",
        sh.pixel_centre.as_deref(),
        &[
            ("half", PixelCentre::Half),
            ("integer", PixelCentre::Integer),
        ],
    )?;
    options.diagonal = choice(
        &ctx,
        "diagonal",
        sh.diagonal.as_deref(),
        &[("first", Diagonal::First), ("second", Diagonal::Second)],
    )?;
    options.rules.ambient = choice(
        &ctx,
        "ambient",
        sh.ambient.as_deref(),
        &[
            ("with-object-color", AmbientTerm::WithObjectColor),
            ("without-object-color", AmbientTerm::WithoutObjectColor),
        ],
    )?;
    options.rules.specular_gate = choice(
        &ctx,
        "specular_gate",
        sh.specular_gate.as_deref(),
        &[
            ("lit-only", SpecularGate::LitOnly),
            ("always", SpecularGate::Always),
        ],
    )?;
    options.rules.depth_cue_distance = choice(
        &ctx,
        "depth_cue_distance",
        sh.depth_cue_distance.as_deref(),
        &[
            ("eye-depth", DepthCueDistance::EyeDepth),
            ("radial", DepthCueDistance::Radial),
        ],
    )?;

    // Lights.
    let ambient = match &file.ambient {
        Some(a) => ctx.rgb("ambient.intensity", a.intensity)?,
        None => Vec3::ZERO,
    };
    let mut lights = Vec::with_capacity(file.lights.len());
    for (i, l) in file.lights.iter().enumerate() {
        let key = |k: &str| format!("lights[{i}].{k}");
        let intensity = ctx.rgb(&key("intensity"), l.intensity)?;
        let kind = match l.kind.as_str() {
            "point" => {
                let p = l.position.ok_or_else(|| {
                    ctx.err(format!(
                        "key `{}`: required for a point light",
                        key("position")
                    ))
                })?;
                if l.to_light.is_some() {
                    return Err(ctx.err(format!(
                        "key `{}`: a point light has a position, not to_light",
                        key("to_light")
                    )));
                }
                LightKind::Point {
                    position: ctx.vec3(&key("position"), p)?,
                }
            }
            "directional" => {
                let d = l.to_light.ok_or_else(|| {
                    ctx.err(format!(
                        "key `{}`: required for a directional light (vector toward the light)",
                        key("to_light")
                    ))
                })?;
                if l.attenuation.is_some() || l.position.is_some() {
                    return Err(ctx.err(format!(
                        "lights[{i}]: a directional light takes to_light only (no position or attenuation)"
                    )));
                }
                let d = ctx.vec3(&key("to_light"), d)?;
                let to_light = d.try_normalize().ok_or_else(|| {
                    ctx.err(format!(
                        "key `{}`: must not be the zero vector",
                        key("to_light")
                    ))
                })?;
                LightKind::Directional { to_light }
            }
            o => {
                return Err(ctx.err(format!(
                    "key `{}`: expected \"point\" or \"directional\", got \"{o}\"",
                    key("type")
                )));
            }
        };
        let clamp = if l.attenuation_clamp == Some(true) {
            AttenuationClamp::AtMostOne
        } else {
            AttenuationClamp::None
        };
        let attenuation = match l.attenuation {
            Some(a) => {
                ctx.finite(&key("attenuation"), &a)?;
                Attenuation::new([a[0] as f32, a[1] as f32, a[2] as f32], clamp)
                    .map_err(|e| ctx.err(format!("key `{}`: {e}", key("attenuation"))))?
            }
            None => Attenuation {
                clamp,
                ..Attenuation::NONE
            },
        };
        lights.push(Light {
            kind,
            intensity,
            attenuation,
        });
    }
    let depth_cue = match &file.depth_cue {
        Some(d) => Some(
            DepthCue::new(
                ctx.num("depth_cue.z_front", d.z_front)?,
                ctx.num("depth_cue.z_back", d.z_back)?,
                ctx.num("depth_cue.s_front", d.s_front)?,
                ctx.num("depth_cue.s_back", d.s_back)?,
                ctx.rgb("depth_cue.color", d.color)?,
            )
            .map_err(|e| ctx.err(format!("section [depth_cue]: {e}")))?,
        ),
        None => None,
    };
    let lighting = Lighting {
        ambient,
        lights,
        specular,
        depth_cue,
    };

    // Materials.
    let mut materials = Vec::new();
    let mut material_ids = HashMap::new();
    for (name, m) in &file.materials {
        let key = |k: &str| format!("materials.{name}.{k}");
        let d = Material::PLASTIC;
        let get = |k: &str, v: Option<Rgb>, dflt: Vec3| match v {
            Some(v) => ctx.rgb(&key(k), v),
            None => Ok(dflt),
        };
        let n = match m.n {
            Some(n) => ctx.num(&key("n"), n)?,
            None => d.n,
        };
        if n < 0.0 {
            return Err(ctx.err(format!(
                "key `{}`: the specular exponent must be ≥ 0, got {n}",
                key("n")
            )));
        }
        let mat = Material {
            ka: get("ka", m.ka, d.ka)?,
            kd: get("kd", m.kd, d.kd)?,
            ks: get("ks", m.ks, d.ks)?,
            od: get("od", m.od, d.od)?,
            n,
        };
        material_ids.insert(name.clone(), materials.len());
        materials.push(mat);
    }

    // Nodes.
    if file.nodes.is_empty() {
        return Err(ctx.err("no [[nodes]]: a scene needs at least one node with a mesh"));
    }
    let mut node_ids = HashMap::new();
    for (i, n) in file.nodes.iter().enumerate() {
        if node_ids.insert(n.name.clone(), i).is_some() {
            return Err(ctx.err(format!("nodes[{i}]: duplicate node name '{}'", n.name)));
        }
    }
    let mut meshes: Vec<Mesh> = Vec::new();
    let mut mesh_sources: Vec<MeshSource> = Vec::new();
    let mut mesh_notes: Vec<Vec<String>> = Vec::new();
    let mut mesh_ids: HashMap<PathBuf, usize> = HashMap::new();
    let mut nodes = Vec::with_capacity(file.nodes.len());
    for (i, n) in file.nodes.iter().enumerate() {
        let key = |k: &str| format!("nodes[{i}] ('{}').{k}", n.name);
        let mut children = Vec::with_capacity(n.children.len());
        for c in &n.children {
            let id = node_ids.get(c).ok_or_else(|| {
                ctx.err(format!("key `{}`: no node named '{c}'", key("children")))
            })?;
            children.push(*id);
        }
        let transform = if let Some(m) = n.matrix {
            if n.translate.is_some() || n.rotate.is_some() || n.scale.is_some() {
                return Err(ctx.err(format!(
                    "key `{}`: give either matrix or translate/rotate/scale, not both",
                    key("matrix")
                )));
            }
            let flat: Vec<f64> = m.iter().flatten().copied().collect();
            ctx.finite(&key("matrix"), &flat)?;
            if m[3] != [0.0, 0.0, 0.0, 1.0] {
                return Err(ctx.err(format!(
                    "key `{}`: the bottom row is {:?}; expected [0, 0, 0, 1] (an affine \
                     transform: projective rows are not supported)",
                    key("matrix"),
                    m[3]
                )));
            }
            let rows: Vec<f32> = flat.iter().map(|&x| x as f32).collect();
            // The file is row-major; glam wants columns.
            Transform::Matrix(Mat4::from_cols_slice(&rows).transpose())
        } else {
            let translate = match n.translate {
                Some(t) => ctx.vec3(&key("translate"), t)?,
                None => Vec3::ZERO,
            };
            let (axis, angle) = match &n.rotate {
                Some(r) => {
                    let a = ctx.vec3(&key("rotate.axis"), r.axis)?;
                    let a = a.try_normalize().ok_or_else(|| {
                        ctx.err(format!(
                            "key `{}`: must not be the zero vector",
                            key("rotate.axis")
                        ))
                    })?;
                    (
                        a,
                        ctx.num(&key("rotate.angle_deg"), r.angle_deg)?.to_radians(),
                    )
                }
                None => (Vec3::Z, 0.0),
            };
            let scale = match n.scale {
                Some(s) => ctx.rgb(&key("scale"), s)?,
                None => Vec3::ONE,
            };
            if scale.x == 0.0 || scale.y == 0.0 || scale.z == 0.0 {
                return Err(ctx.err(format!(
                    "key `{}`: a zero scale flattens the mesh and makes normals undefined",
                    key("scale")
                )));
            }
            Transform::Trs {
                translate,
                axis,
                angle,
                scale,
            }
        };
        let mesh = match (&n.mesh, &n.material) {
            (None, None) => None,
            (Some(_), None) => {
                return Err(ctx.err(format!(
                    "key `{}`: a mesh node needs a material",
                    key("material")
                )));
            }
            (None, Some(_)) => {
                return Err(ctx.err(format!(
                    "key `{}`: a material without a mesh",
                    key("material")
                )));
            }
            (Some(mp), Some(mat)) => {
                let mat_id = *material_ids.get(mat).ok_or_else(|| {
                    let known: Vec<&str> = material_ids.keys().map(String::as_str).collect();
                    ctx.err(format!(
                        "key `{}`: no material named '{mat}' (defined: {known:?})",
                        key("material")
                    ))
                })?;
                let full = dir.join(mp);
                let id = match mesh_ids.get(&full) {
                    Some(&id) => id,
                    None => {
                        let loaded = shadelab_mesh::obj::load_obj(&full).map_err(|e| {
                            ctx.err(format!("key `{}`: cannot load mesh: {e}", key("mesh")))
                        })?;
                        let note = crate::input::normals_note(&loaded);
                        mesh_notes.push(loaded.warnings.clone());
                        let file_ids = shadelab_mesh::ids::FileIds::of_obj(&loaded);
                        meshes.push(loaded.mesh);
                        mesh_sources.push(MeshSource {
                            path: full.clone(),
                            normals_note: note,
                            file_ids,
                        });
                        mesh_ids.insert(full, meshes.len() - 1);
                        meshes.len() - 1
                    }
                };
                Some((id, mat_id))
            }
        };
        nodes.push(Node {
            name: n.name.clone(),
            transform,
            children,
            mesh,
        });
    }
    let graph = SceneGraph { nodes };
    graph
        .validate(meshes.len(), materials.len())
        .map_err(|e| ctx.err(format!("[[nodes]]: {e}")))?;

    let scene = Scene {
        width: file.image.width,
        height: file.image.height,
        background,
        camera,
        lighting,
        materials,
        meshes,
        graph,
    };
    let mut warnings = scene_warnings(&scene, path);
    for (m, note) in mesh_sources.iter().zip(&mesh_notes) {
        for n in note {
            warnings.push(format!("{}: {n}", m.path.display()));
        }
    }
    Ok(LoadedScene {
        scene,
        options,
        mesh_sources,
        warnings,
    })
}

#[cfg(test)]
mod warning_tests {
    use super::*;

    const BASE: &str = "[image]\nwidth = 8\nheight = 8\n[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\nNEARFAR\n[materials.m]\nkd = 0.5\n[[nodes]]\nname = \"n\"\nmesh = \"MESH\"\nmaterial = \"m\"\nTRANSFORM\n";

    fn scene(nearfar: &str, transform: &str) -> Result<LoadedScene, SceneFileError> {
        // A folder per call: the tests run in parallel threads of one process, and a shared
        // tri.obj being rewritten by one test reads as empty in another.
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("shadelab-scene-warn-{}-{call}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("tri.obj"),
            "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n",
        )
        .unwrap();
        let text = BASE
            .replace("NEARFAR", nearfar)
            .replace("MESH", "tri.obj")
            .replace("TRANSFORM", transform);
        parse_scene(&text, &dir.join("scene.toml"))
    }

    #[test]
    fn depth_precision_and_nothing_drawn_warn() {
        let ok = scene("near = 0.1\nfar = 100.0", "").unwrap();
        assert!(ok.warnings.is_empty(), "{:?}", ok.warnings);
        let deep = scene("near = 1e-7\nfar = 1e7", "").unwrap();
        assert_eq!(deep.warnings.len(), 1, "{:?}", deep.warnings);
        assert!(
            deep.warnings[0].contains("camera.near") && deep.warnings[0].contains("scene.toml")
        );
        let away = scene("near = 0.1\nfar = 100.0", "translate = [0.0, 0.0, 50.0]").unwrap();
        assert!(
            away.warnings.iter().any(|w| w.contains("nothing is drawn")),
            "{:?}",
            away.warnings
        );
    }

    #[test]
    fn projective_matrix_is_an_error_naming_file_and_key() {
        let m = "matrix = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.5, 1.0]]";
        let e = scene("near = 0.1\nfar = 100.0", m).unwrap_err().to_string();
        assert!(
            e.contains("scene.toml") && e.contains(".matrix`") && e.contains("bottom row"),
            "{e}"
        );
        let affine = m.replace("0.5, 1.0]]", "0.0, 1.0]]");
        assert!(scene("near = 0.1\nfar = 100.0", &affine).is_ok());
    }
}
