//! One view of the explorer: the meshes it may show ([`Catalog`]), the scene and render options
//! for a request's [`Settings`], the scene file that reproduces them ([`View::export`]), the
//! image (the bytes `shadelab render -o` writes) and the measures (the values
//! `shadelab analyze … --json` gives for the exported scene). Every number comes from the same
//! library call the CLI makes; nothing here re-derives a rule of the renderer or an analyzer.

use crate::params::{
    BadRequest, MeshChoice, Settings, interpolation_name, polygons_name, specular_name,
};
use crate::summary::summary;
use glam::{Quat, Vec3};
use serde_json::{Map, Value, json};
use shadelab_core::{
    Camera, Light, Lighting, Material, Mesh, Outputs, Projection, RenderError, RenderOptions,
    RenderOutput, Renderer, Scene, Shading, Transform,
};
use shadelab_mesh::generate::{self, AnalyticSurface};
use shadelab_mesh::ids::FileIds;
use shadelab_report::file_ids::{self, MeshOrigin, Origins, Rule};
use shadelab_scene::input::{ViewSpec, bounding_sphere, frame_camera};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Ambient intensity of a mesh view (the CLI's bare-mesh default).
const AMBIENT: f32 = ViewSpec::DEFAULT.ambient;

/// A file named on the command line, loaded at start-up.
#[derive(Clone, Debug)]
pub enum Entry {
    /// An OBJ mesh, shown with the page's camera and light.
    Mesh {
        /// The file's name, for the page.
        name: String,
        /// The file, absolute (the exported scene names it).
        path: PathBuf,
        /// The mesh as read.
        mesh: Mesh,
        /// Where its vertices and faces are in the file.
        ids: Box<FileIds>,
    },
    /// A scene file, shown with its own camera, lights and materials; the page's shading,
    /// interpolation, polygon mode and size apply.
    Scene {
        /// The file's name, for the page.
        name: String,
        /// The loaded scene.
        loaded: Box<shadelab_scene::LoadedScene>,
    },
}

impl Entry {
    /// The file's name.
    pub fn name(&self) -> &str {
        match self {
            Entry::Mesh { name, .. } | Entry::Scene { name, .. } => name,
        }
    }
}

/// The meshes a server may show: the generators and the files named on its command line. No
/// other file is ever read.
#[derive(Debug, Default)]
pub struct Catalog {
    /// The files named on the command line, in order (`mesh=fileK` picks the k-th).
    pub entries: Vec<Entry>,
    /// The last generator mesh built (name, mesh as read back from its OBJ, surface).
    last: Mutex<Option<Arc<Built>>>,
}

/// A generator mesh as served: canonical name, the mesh as read back from its OBJ, its exact
/// surface, the OBJ text.
type Built = (String, Mesh, Option<AnalyticSurface>, String);

impl Catalog {
    /// Load every file now (OBJ meshes and scene files, with the meshes those scenes name); an
    /// error names the file.
    pub fn load(paths: &[PathBuf]) -> anyhow::Result<Self> {
        use anyhow::Context;
        let mut entries = Vec::new();
        for p in paths {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| p.display().to_string());
            let ext = p
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            let entry = match ext.as_deref() {
                Some("toml") => Entry::Scene {
                    name,
                    loaded: Box::new(shadelab_scene::load_scene(p)?),
                },
                Some("obj") => {
                    let path = std::fs::canonicalize(p)
                        .with_context(|| format!("{}: cannot resolve the path", p.display()))?;
                    let loaded = shadelab_mesh::obj::load_obj(&path)
                        .with_context(|| format!("{}: cannot load the mesh", p.display()))?;
                    Entry::Mesh {
                        name,
                        path,
                        ids: Box::new(FileIds::of_obj(&loaded)),
                        mesh: loaded.mesh,
                    }
                }
                _ => anyhow::bail!(
                    "{}: expected a mesh (.obj) or a scene file (.toml)",
                    p.display()
                ),
            };
            entries.push(entry);
        }
        Ok(Self {
            entries,
            last: Mutex::new(None),
        })
    }

    /// The generator `name`'s mesh as the CLI reads it back from the exported OBJ (the same
    /// writer and reader), its analytic surface and that OBJ text.
    fn generator(&self, name: &str) -> Result<Arc<Built>, BadRequest> {
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(g) = last.as_ref().filter(|g| g.0 == name) {
            return Ok(g.clone());
        }
        let g = generate::generate(name).map_err(|e| {
            BadRequest(format!(
                "parameter `mesh`: '{name}' is neither a generator ({}) nor fileK: {e}",
                generate::NAME_FORMS
            ))
        })?;
        let obj = shadelab_mesh::obj::obj_to_string(&g.mesh);
        let file = format!("{}.obj", g.name);
        let read = shadelab_mesh::obj::parse_obj(obj.as_bytes(), Path::new(&file))
            .map_err(|e| BadRequest(format!("generator '{name}': {e}")))?;
        let built = Arc::new((g.name.clone(), read.mesh, g.surface, obj));
        *last = Some(built.clone());
        Ok(built)
    }
}

/// A request's view: the scene, its options, and what the measures and the export need.
#[derive(Clone, Debug)]
pub struct View {
    /// The mesh's name (a generator's canonical name, or the file's).
    pub name: String,
    /// The scene, as [`View::export`]'s file loads.
    pub scene: Scene,
    /// The render options, as that file gives them.
    pub options: RenderOptions,
    /// The generator's exact surface, for the silhouette.
    pub surface: Option<AnalyticSurface>,
    /// The exported scene file and the mesh it names, when the view is of a mesh.
    pub export: Option<Export>,
    /// Where the scene's meshes come from: the measures name vertices and faces as those files
    /// (or the generator's OBJ) number them, beside the internal ids, as the CLI's JSON does.
    pub origins: Origins,
}

/// A scene file reproducing a view, with the mesh it names.
#[derive(Clone, Debug)]
pub struct Export {
    /// The scene file's text.
    pub toml: String,
    /// The file name the scene gives for its mesh (relative: a generator's OBJ, to be written
    /// beside the scene), or the absolute path of a file named on the command line.
    pub mesh_file: String,
    /// The generator's OBJ text (`None` for a file named on the command line).
    pub obj: Option<String>,
}

/// Shortest decimal that reads back as the same `f32` (through TOML's f64).
fn num(x: f32) -> String {
    format!("{:?}", x as f64)
}

fn vec3(v: Vec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

/// A TOML basic string.
fn toml_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The scene-file word for a shading model.
pub fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::Gouraud => "gouraud",
        Shading::Phong => "phong",
    }
}

impl View {
    /// The view `s` asks for; a mesh that cannot be built or framed is a [`BadRequest`].
    pub fn build(catalog: &Catalog, s: &Settings) -> Result<Self, BadRequest> {
        let (name, mesh, surface, mesh_file, obj, origin) = match &s.mesh {
            MeshChoice::Generator(g) => {
                let g = catalog.generator(g)?;
                (
                    g.0.clone(),
                    g.1.clone(),
                    g.2,
                    format!("{}.obj", g.0),
                    Some(g.3.clone()),
                    MeshOrigin::Generated,
                )
            }
            MeshChoice::File(k) => match catalog.entries.get(*k) {
                None => {
                    return Err(BadRequest(format!(
                        "parameter `mesh`: file{k}, but {} file(s) were named on the command line",
                        catalog.entries.len()
                    )));
                }
                Some(Entry::Scene { name, loaded }) => {
                    let mut scene = loaded.scene.clone();
                    scene.width = s.width;
                    scene.height = s.height;
                    let mut options = loaded.options;
                    options.shading = s.shading;
                    options.interpolation = s.interpolation;
                    options.polygon_mode = s.polygons;
                    let origins = Origins::new(
                        file_ids::scene_mesh_origins(&loaded.mesh_sources),
                        &scene,
                        options.max_instances,
                        true,
                    );
                    return Ok(Self {
                        name: name.clone(),
                        scene,
                        options,
                        surface: None,
                        export: None,
                        origins,
                    });
                }
                Some(Entry::Mesh {
                    name,
                    path,
                    mesh,
                    ids,
                }) => (
                    name.clone(),
                    mesh.clone(),
                    None,
                    path.display().to_string(),
                    None,
                    MeshOrigin::File {
                        path: path.display().to_string(),
                        ids: FileIds::clone(ids),
                    },
                ),
            },
        };
        let view = ViewSpec {
            width: s.width,
            height: s.height,
            fovy_deg: s.fovy_deg,
            ..ViewSpec::DEFAULT
        };
        let (centre, radius) = bounding_sphere(&mesh);
        let camera = frame_camera(centre, radius, &view)
            .map_err(|e| BadRequest(format!("cannot frame {name}: {e}")))?;
        let to_light = Vec3::from(s.light);
        let light = Light::directional(to_light, Vec3::ONE)
            .ok_or_else(|| BadRequest("parameter `light`: the zero vector".into()))?;
        let lighting = Lighting {
            ambient: Vec3::splat(AMBIENT),
            lights: vec![light],
            specular: s.specular,
            ..Lighting::default()
        };
        let material = Material {
            n: s.shininess,
            ..Material::PLASTIC
        };
        // A turn about the vertical axis through the bounding sphere's centre: T · R with
        // T = c − R c.
        let angle = s.rotation_deg.to_radians();
        let translate = centre - Quat::from_axis_angle(Vec3::Y, angle) * centre;
        let transform = Transform::Trs {
            translate,
            axis: Vec3::Y,
            angle,
            scale: Vec3::ONE,
        };
        let mut scene = Scene::single(mesh, material, camera, lighting, s.width, s.height);
        scene.graph.nodes[0].transform = transform;
        let options = RenderOptions {
            shading: s.shading,
            interpolation: s.interpolation,
            polygon_mode: s.polygons,
            ..RenderOptions::default()
        };
        let toml = scene_file(&name, &scene, &options, s, &camera, translate, &mesh_file);
        Ok(Self {
            name,
            scene,
            options,
            surface,
            export: Some(Export {
                toml,
                mesh_file,
                obj,
            }),
            origins: Origins::single(origin, false),
        })
    }
}

/// The scene file of a mesh view: every number written so that the scene reader gives back the
/// same `f32` (checked by this crate's tests against `shadelab_scene::parse_scene`).
fn scene_file(
    name: &str,
    scene: &Scene,
    options: &RenderOptions,
    s: &Settings,
    camera: &Camera,
    translate: Vec3,
    mesh_file: &str,
) -> String {
    let m = &scene.materials[0];
    let projection = match camera.projection {
        Projection::Perspective { .. } => format!(
            "projection = \"perspective\"\nfovy_deg = {}",
            num(s.fovy_deg.unwrap_or(0.0))
        ),
        Projection::Orthographic { height } => {
            format!(
                "projection = \"orthographic\"\northo_height = {}",
                num(height)
            )
        }
    };
    let [lx, ly, lz] = s.light;
    format!(
        "# {name} as `shadelab serve` showed it (query: {query}).\n\
         # shadelab render THIS.toml -o view.png gives the page's image; shadelab analyze \
         mach-bands THIS.toml --ppd {ppd} --json - its Mach-band numbers.\n\
         [image]\nwidth = {w}\nheight = {h}\nbackground = [0.0, 0.0, 0.0]\n\n\
         [camera]\n{projection}\neye = {eye}\ntarget = {target}\nup = {up}\nnear = {near}\nfar = {far}\n\n\
         [shading]\nmodel = \"{model}\"\ninterpolation = \"{interp}\"\npolygons = \"{polys}\"\nspecular = \"{spec}\"\n\n\
         [ambient]\nintensity = {ambient}\n\n\
         [[lights]]\ntype = \"directional\"\nto_light = [{lx}, {ly}, {lz}]\nintensity = 1.0\n\n\
         [materials.plastic]\nka = {ka}\nkd = {kd}\nks = {ks}\nod = {od}\nn = {n}\n\n\
         [[nodes]]\nname = \"mesh\"\nmesh = {mesh}\nmaterial = \"plastic\"\ntranslate = {translate}\n\
         rotate = {{ axis = [0.0, 1.0, 0.0], angle_deg = {angle} }}\n",
        query = s.to_query(),
        ppd = s.ppd,
        w = scene.width,
        h = scene.height,
        eye = vec3(camera.eye),
        target = vec3(camera.target),
        up = vec3(camera.up),
        near = num(camera.near),
        far = num(camera.far),
        model = shading_name(options.shading),
        interp = interpolation_name(options.interpolation),
        polys = polygons_name(options.polygon_mode),
        spec = specular_name(scene.lighting.specular),
        ambient = num(AMBIENT),
        lx = num(lx),
        ly = num(ly),
        lz = num(lz),
        ka = vec3(m.ka),
        kd = vec3(m.kd),
        ks = vec3(m.ks),
        od = vec3(m.od),
        n = num(m.n),
        mesh = toml_str(mesh_file),
        translate = vec3(translate),
        angle = num(s.rotation_deg),
    )
}

/// The frame was superseded by a newer request.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Superseded;

/// Why a view could not be answered.
#[derive(Debug)]
pub enum ViewError {
    /// A bad parameter (status 400).
    Bad(BadRequest),
    /// A newer request took over (status 409).
    Superseded,
    /// The render refused the scene (status 400: a limit, an empty view).
    Render(RenderError),
    /// Encoding failed (status 500).
    Internal(String),
}

impl From<BadRequest> for ViewError {
    fn from(e: BadRequest) -> Self {
        ViewError::Bad(e)
    }
}

/// Renders views, keeping the renderer's tables and buffers between frames.
pub struct Frames {
    renderer: Renderer,
    out: Option<RenderOutput>,
}

impl Default for Frames {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for Frames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Frames").finish_non_exhaustive()
    }
}

impl Frames {
    /// A renderer of the 8-bit image only (what `shadelab render -o OUT.png` asks for).
    pub fn new() -> Self {
        Self {
            renderer: Renderer::with_outputs(Outputs {
                color: false,
                rgb8: true,
                aux: false,
            }),
            out: None,
        }
    }

    /// A renderer of the buffers `outputs` asks for.
    pub fn with_outputs(outputs: Outputs) -> Self {
        Self {
            renderer: Renderer::with_outputs(outputs),
            out: None,
        }
    }

    /// Render `scene` into the kept buffers (cancelled between tiles when `cancel` is set).
    pub fn frame(
        &mut self,
        scene: &Scene,
        options: &RenderOptions,
        cancel: &AtomicBool,
    ) -> Result<&RenderOutput, ViewError> {
        let result = match self.out.as_mut() {
            Some(out) => self
                .renderer
                .render_into_cancellable(scene, options, out, cancel),
            None => {
                check(cancel)?;
                self.renderer
                    .render(scene, options)
                    .map(|o| self.out = Some(o))
            }
        };
        match result {
            Ok(()) => Ok(self.out.as_ref().expect("rendered")),
            Err(RenderError::Cancelled) => Err(ViewError::Superseded),
            Err(e) => Err(ViewError::Render(e)),
        }
    }

    /// The last frame rendered, if any.
    fn last(&self) -> Option<&RenderOutput> {
        self.out.as_ref()
    }

    /// The PNG `shadelab render SCENE -o OUT.png` writes for `view`'s scene (cancelled between
    /// tiles when `cancel` is set).
    pub fn png(&mut self, view: &View, cancel: &AtomicBool) -> Result<Vec<u8>, ViewError> {
        let out = self.frame(&view.scene, &view.options, cancel)?;
        png_of(out)
    }
}

/// The PNG of a frame's 8-bit image (what `shadelab render -o OUT.png` writes for it).
pub fn png_of(out: &RenderOutput) -> Result<Vec<u8>, ViewError> {
    let fb = &out.fb;
    shadelab_report::images::encode_png_rgb8(fb.width, fb.height, &fb.rgb8)
        .map_err(|e| ViewError::Internal(format!("{e:#}")))
}

/// The buffers of the frame a view is shown and measured from: the 8-bit image for the page, the
/// colour and auxiliary buffers for the analyzers that measure that same render.
pub const VIEW_OUTPUTS: Outputs = Outputs {
    color: true,
    rgb8: true,
    aux: true,
};

impl Frames {
    /// A renderer of [`VIEW_OUTPUTS`].
    pub fn for_views() -> Self {
        Self::with_outputs(VIEW_OUTPUTS)
    }
}

/// The renders the highlights and perspective analyses compare, made by the explorer into
/// buffers (and renderer tables) it keeps from view to view, each filling the buffers its
/// analyzer reads: the analyzers would allocate and first touch every buffer of every render at
/// each view. A render into kept buffers has the bits of a fresh one (the core's
/// `Renderer::render_into`), so the measures are the analyzers' own (`analyze_rendered`,
/// `analyze_renders`; this crate's tests compare them).
#[derive(Debug)]
pub struct AnalyzerFrames {
    /// Perspective's renders, in the order of `analyze_perspective::Variant::ALL` (the one the
    /// view's frame is, when it is one, left unused).
    perspective: [Frames; 4],
    /// Highlights' Phong and Gouraud renders.
    highlights: [Frames; 2],
}

impl Default for AnalyzerFrames {
    fn default() -> Self {
        Self::new()
    }
}

impl AnalyzerFrames {
    /// Renderers of the buffers each analyzer reads, nothing allocated yet.
    pub fn new() -> Self {
        Self {
            perspective: analyze_perspective::Variant::ALL
                .map(|v| Frames::with_outputs(v.outputs())),
            highlights: [(); 2].map(|()| Frames::with_outputs(analyze_highlights::RENDER_OUTPUTS)),
        }
    }
}

/// Stripes across an attribute's range [0, 1] in the overlay.
const STRIPES: f32 = 12.0;

/// The stripes overlay of `view`: every mesh's vertices given a scalar attribute linear in
/// object space (the coordinate along the axis of the mesh's largest extent, 0 to 1 over its
/// bounds), rendered with the view's options, so the attribute is interpolated as the shading
/// is (perspective-correct or affine); the pixels in its even bands are yellow, the others
/// black, as an RGB PNG to lay over the image. The view's own scene and measures are untouched.
/// `frames` must fill the scalar buffer (`Outputs::aux`).
pub fn stripes_png(
    frames: &mut Frames,
    view: &View,
    cancel: &AtomicBool,
) -> Result<Vec<u8>, ViewError> {
    let mut scene = view.scene.clone();
    for m in &mut scene.meshes {
        let Some((lo, hi)) = m.bounds() else { continue };
        let ext = hi - lo;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let span = ext[axis].max(f32::MIN_POSITIVE);
        let scalars = m
            .positions
            .iter()
            .map(|p| (p[axis] - lo[axis]) / span)
            .collect();
        *m = std::mem::take(m)
            .with_scalars(scalars)
            .map_err(|e| ViewError::Internal(e.to_string()))?;
    }
    let fb = &frames.frame(&scene, &view.options, cancel)?.fb;
    let rgb: Vec<u8> = fb
        .scalar
        .iter()
        .flat_map(|&a| {
            if a.is_finite() && (a * STRIPES).floor() as i64 % 2 == 0 {
                [255, 210, 0]
            } else {
                [0, 0, 0]
            }
        })
        .collect();
    shadelab_report::images::encode_png_rgb8(fb.width, fb.height, &rgb)
        .map_err(|e| ViewError::Internal(format!("{e:#}")))
}

/// [`summary`] of an analyzer's report, or `{"error": …}` with its message.
fn summary_of<T: serde::Serialize, E: std::fmt::Display>(report: Result<T, E>) -> Value {
    match report {
        Ok(r) => summary(&r),
        Err(e) => json!({ "error": e.to_string() }),
    }
}

/// The highlights summary of `view` (`shadelab analyze highlights SCENE --json`'s values), from
/// the analyzer's own renders: what [`highlights_rendered`] is tested against.
#[cfg(test)]
fn highlights_of(view: &View) -> Value {
    summary_of(analyze_highlights::analyze(
        &analyze_highlights::Input {
            scene: view.scene.clone(),
            options: view.options,
        },
        &analyze_highlights::Config::DEFAULT,
    ))
}

/// [`highlights_of`] from the analyzer's two renders made into `frames` (kept buffers), with the
/// errors `analyze` gives, in its order: its checks, then a render that fails. The report is made
/// without its per-triangle records and maps (`Parts::FIGURES`): the summary holds no list and no
/// map, so it is the same, and the records' search of each triangle's predicted maximum is
/// skipped.
fn highlights_rendered(
    view: &View,
    frames: &mut [Frames; 2],
    cancel: &AtomicBool,
) -> Result<Value, ViewError> {
    use analyze_highlights::{Error, Report, render_options};
    let input = analyze_highlights::Input {
        scene: view.scene.clone(),
        options: view.options,
    };
    let cfg = analyze_highlights::Config::DEFAULT;
    if let Err(e) = analyze_highlights::check(&input, &cfg) {
        return Ok(summary_of::<Report, _>(Err(e)));
    }
    let scene = analyze_highlights::render_scene(&input.scene, &cfg);
    let [phong, gouraud] = frames;
    let render = |f: &mut Frames, shading| match f.frame(
        &scene,
        &render_options(&view.options, shading),
        cancel,
    ) {
        Ok(_) => Ok(None),
        Err(ViewError::Render(e)) => Ok(Some(summary_of::<Report, _>(Err(Error::Render(e))))),
        Err(e) => Err(e),
    };
    for (f, shading) in [
        (&mut *phong, Shading::Phong),
        (&mut *gouraud, Shading::Gouraud),
    ] {
        if let Some(error) = render(f, shading)? {
            return Ok(error);
        }
    }
    let (Some(p), Some(g)) = (phong.last(), gouraud.last()) else {
        return Err(ViewError::Internal(
            "highlights: a render is missing".into(),
        ));
    };
    Ok(summary_of(analyze_highlights::analyze_rendered_parts(
        &input,
        &cfg,
        p,
        g,
        analyze_highlights::Parts::FIGURES,
    )))
}

/// The perspective summary of `view` (`shadelab analyze perspective SCENE --json`'s values) from
/// `frame`, the view's render of `prepared.scene` ([`frame_scene`]) with `view.options` filling
/// [`VIEW_OUTPUTS`], for the variant the view's options are, and the other variants rendered
/// into `frames` (kept buffers), in the analyzer's order, with its error for one that fails.
fn perspective_rendered(
    view: &View,
    frame: &RenderOutput,
    prepared: &analyze_perspective::Prepared,
    frames: &mut [Frames; 4],
    cancel: &AtomicBool,
) -> Result<Value, ViewError> {
    use analyze_perspective::{Error, Report, Variant};
    let input = perspective_input(view);
    let opts = &view.options;
    // The frame is the variant the view's options are (flat shading is none of them).
    let is_frame = |v: Variant| {
        matches!(opts.shading, Shading::Gouraud | Shading::Phong) && v.options(opts) == *opts
    };
    for (f, v) in frames.iter_mut().zip(Variant::ALL) {
        if is_frame(v) {
            continue;
        }
        match f.frame(&prepared.scene, &v.options(opts), cancel) {
            Ok(_) => {}
            Err(ViewError::Render(source)) => {
                return Ok(summary_of::<Report, _>(Err(Error::Render {
                    what: v.what(),
                    source,
                })));
            }
            Err(e) => return Err(e),
        }
    }
    let mut renders = Vec::with_capacity(4);
    for (f, v) in frames.iter().zip(Variant::ALL) {
        let r = if is_frame(v) { Some(frame) } else { f.last() };
        renders
            .push(r.ok_or_else(|| ViewError::Internal("perspective: a render is missing".into()))?);
    }
    let [gp, ga, pp, pa] = renders[..] else {
        return Err(ViewError::Internal("perspective: four renders".into()));
    };
    Ok(summary_of(analyze_perspective::analyze_renders(
        &input,
        &analyze_perspective::Config::DEFAULT,
        prepared,
        [gp, ga, pp, pa],
    )))
}

/// `v` as the CLI's JSON has it: through JSON text, so that an `f32` is the decimal `serde_json`
/// writes for it (its shortest `f32` form) read back, as a reader of the CLI's file gets it, not
/// the `f64` widening `serde_json::to_value` would keep. The crate turns on `serde_json`'s
/// `float_roundtrip`, so reading a number back is exact (the default reader may miss by an ulp,
/// and the page's JSON would then differ from the CLI's file as a browser reads them).
fn as_json<T: serde::Serialize + ?Sized>(v: &T) -> Value {
    serde_json::to_string(v)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null)
}

fn check(cancel: &AtomicBool) -> Result<(), ViewError> {
    if cancel.load(Ordering::Relaxed) {
        Err(ViewError::Superseded)
    } else {
        Ok(())
    }
}

/// The silhouette of `view` against the generator's exact outline, without the sweep and the
/// per-edge coverage intervals (the values `shadelab analyze silhouette GENERATOR --no-sweep
/// --no-coverage --json` gives in the same view): the intervals' search is most of the
/// analysis's time and the page shows none of them.
pub fn silhouette(view: &View) -> Value {
    silhouette_of(view, None)
}

/// [`silhouette`] from `frame`, the view's render (with `view.options`), when given.
fn silhouette_of(view: &View, frame: Option<&RenderOutput>) -> Value {
    let input = analyze_silhouette::Input {
        name: view.name.clone(),
        scene: view.scene.clone(),
        options: view.options,
        surface: view.surface,
        reference: None,
    };
    let config = analyze_silhouette::Config {
        sweep_n: Vec::new(),
        target_eps_px: None,
        coverage: false,
    };
    let report = match frame {
        Some(out) => analyze_silhouette::analyze_rendered(&input, &config, out),
        None => analyze_silhouette::analyze(&input, &config),
    };
    summary_of(report)
}

/// Whether a render with options `a` has the bits of one with `b`: equal options, or options
/// that differ only in the Phong kernel of a view that is not Phong-shaded (the kernel is how
/// Phong shading evaluates the model per pixel, and nothing else).
fn same_render(a: &RenderOptions, b: &RenderOptions) -> bool {
    a == b
        || (a.shading != Shading::Phong
            && a.shading == b.shading
            && RenderOptions {
                kernel: b.kernel,
                ..*a
            } == *b)
}

// The renders a view's measures share, and why each is the render its analyzer would make:
// - the Mach bands measure the frame when `same_render(render_options(view), view)`;
// - the silhouette reads the frame's primitive ids (the analyzer renders `view.options`);
// - perspective takes the frame as its variant `v` when `v.options(view) == view.options`
//   (a Gouraud or Phong view): the frame's scene is the analyzer's prepared scene;
// - highlights shares none: its scene is the view's with every k_a and k_d 0 and no depth cue
//   (`Component::Specular`, what the explorer measures), so no other render has its colours.
// The other renders are made into kept buffers (`AnalyzerFrames`), never shared between views.

/// Summaries kept per measure: the last few views' (a drag moves back and forth over a few).
const MEMO_ENTRIES: usize = 4;

/// What a kept measure was computed from: the inputs its analyzer reads, with those it does not
/// read set to one fixed value (so that views differing only there share the entry).
#[derive(Clone, Debug, PartialEq)]
struct MemoKey {
    name: String,
    scene: Scene,
    options: RenderOptions,
    surface: Option<AnalyticSurface>,
}

impl MemoKey {
    /// The silhouette reads the geometry, the camera, the image size and the render's primitive
    /// ids; not the lights, the materials, the shading model or its Phong kernel (coverage is
    /// the same under every shading model).
    fn silhouette(view: &View) -> Self {
        let mut scene = view.scene.clone();
        scene.lighting = shadelab_core::Lighting::default();
        for m in &mut scene.materials {
            *m = Material::PLASTIC;
        }
        Self {
            name: view.name.clone(),
            scene,
            options: RenderOptions {
                shading: Shading::Flat,
                kernel: RenderOptions::DEFAULT.kernel,
                ..view.options
            },
            surface: view.surface,
        }
    }

    /// The highlights analyzer renders both shading models whatever the view's is.
    fn highlights(view: &View) -> Self {
        Self {
            name: String::new(),
            scene: view.scene.clone(),
            options: view.options.with_shading(Shading::Phong),
            surface: None,
        }
    }

    /// The perspective analyzer renders {Gouraud, Phong} × {perspective, affine} whatever the
    /// view's shading and interpolation are.
    fn perspective(view: &View) -> Self {
        Self {
            name: view.name.clone(),
            scene: view.scene.clone(),
            options: RenderOptions {
                shading: Shading::Gouraud,
                interpolation: shadelab_core::Interpolation::Perspective,
                ..view.options
            },
            surface: None,
        }
    }
}

/// The last [`MEMO_ENTRIES`] summaries of one measure, most recently used first.
#[derive(Debug, Default)]
struct Kept(std::collections::VecDeque<(MemoKey, Value)>);

impl Kept {
    /// The summary kept for `key`, or `make()`'s (then kept).
    fn get_or(&mut self, key: MemoKey, make: impl FnOnce() -> Value) -> Value {
        if let Some(hit) = self
            .0
            .iter()
            .position(|(k, _)| *k == key)
            .and_then(|k| self.0.remove(k))
        {
            let v = hit.1.clone();
            self.0.push_front(hit);
            return v;
        }
        let v = make();
        self.0.push_front((key, v.clone()));
        self.0.truncate(MEMO_ENTRIES);
        v
    }
}

impl Kept {
    /// [`Kept::get_or`] with a `make` that may fail (then nothing is kept).
    fn try_get_or(
        &mut self,
        key: MemoKey,
        make: impl FnOnce() -> Result<Value, ViewError>,
    ) -> Result<Value, ViewError> {
        if let Some(hit) = self
            .0
            .iter()
            .position(|(k, _)| *k == key)
            .and_then(|k| self.0.remove(k))
        {
            let v = hit.1.clone();
            self.0.push_front(hit);
            return Ok(v);
        }
        let v = make()?;
        self.0.push_front((key, v.clone()));
        self.0.truncate(MEMO_ENTRIES);
        Ok(v)
    }
}

/// The explorer's kept measures: those that cannot change with the control being dragged are
/// not measured again. Each is keyed by exactly the inputs its analyzer reads (`MemoKey`), so
/// a kept summary is the one the analyzer gives for the view (this crate's tests compare them).
/// The Mach bands and shared vertices read every input the page changes and are not kept.
#[derive(Debug, Default)]
pub struct Memo {
    silhouette: Kept,
    highlights: Kept,
    perspective: Kept,
}

impl Memo {
    /// An empty memo.
    pub fn new() -> Self {
        Self::default()
    }
}

/// The perspective analyzer's input for `view` (what `shadelab analyze perspective` reads from
/// the exported scene).
pub fn perspective_input(view: &View) -> analyze_perspective::Input {
    analyze_perspective::Input {
        name: view.name.clone(),
        scene: view.scene.clone(),
        options: view.options,
    }
}

/// The scene the view's frame is rendered from: `view`'s, with the perspective analyzer's
/// attribute on every mesh without scalars ([`analyze_perspective::prepare`]). The attribute
/// fills only the scalar buffer, so the image and every buffer the other measures read have the
/// bits of a render of `view.scene`; the perspective analysis then takes the frame as the one of
/// its four renders that the view's options make.
pub fn frame_scene(view: &View) -> analyze_perspective::Prepared {
    analyze_perspective::prepare(&perspective_input(view))
}

/// The per-view measures: Mach bands (with the worst edge and the profile along `s.row`),
/// highlight loss, perspective error, shared vertices and the silhouette, each the summary of
/// the analyzer's report for `view`'s scene (or `{"error": …}`). `frame` is the view's render:
/// of `prepared.scene` ([`frame_scene`]) with `view.options`, filling [`VIEW_OUTPUTS`]. The
/// silhouette is extracted from it, the Mach bands and the perspective error are measured on it
/// when their render would have the same bits; the other analyzers render the variants they
/// compare (other shading models, interpolations, a repaired mesh): highlights and perspective
/// into the kept buffers of `renders`.
pub fn measures(
    view: &View,
    s: &Settings,
    frame: &RenderOutput,
    prepared: &analyze_perspective::Prepared,
    memo: &mut Memo,
    renders: &mut AnalyzerFrames,
    cancel: &AtomicBool,
) -> Result<Value, ViewError> {
    let mut m = Map::new();
    let cfg = analyze_mach_bands::Config {
        ppd: s.ppd,
        ..analyze_mach_bands::Config::DEFAULT
    };
    let mb_input = analyze_mach_bands::Input {
        scene: view.scene.clone(),
        options: view.options,
    };
    // The page reads the band map along the row the user picked only (`profile`).
    let rows: Vec<u32> = s.row.into_iter().collect();
    let mb = if same_render(
        &analyze_mach_bands::render_options(&view.options),
        &view.options,
    ) {
        analyze_mach_bands::analyze_rendered_rows(&mb_input, &cfg, frame, &rows)
    } else {
        analyze_mach_bands::analyze_rows(&mb_input, &cfg, &rows)
    };
    m.insert(
        "mach_bands".into(),
        match &mb {
            Ok(r) => {
                let mut v = summary(r);
                let worst = r
                    .edges
                    .iter()
                    .filter(|e| e.c0_abs_max.is_finite())
                    .max_by(|a, b| a.c0_abs_max.total_cmp(&b.c0_abs_max));
                v["worst_edge"] = as_json(&worst);
                v
            }
            Err(e) => json!({ "error": e.to_string() }),
        },
    );
    m.insert(
        "profile".into(),
        match &mb {
            Ok(r) => profile(r, s.row),
            Err(_) => Value::Null,
        },
    );
    check(cancel)?;
    let hl = memo.highlights.try_get_or(MemoKey::highlights(view), || {
        highlights_rendered(view, &mut renders.highlights, cancel)
    })?;
    m.insert("highlights".into(), hl);
    check(cancel)?;
    let pe = memo
        .perspective
        .try_get_or(MemoKey::perspective(view), || {
            perspective_rendered(view, frame, prepared, &mut renders.perspective, cancel)
        })?;
    m.insert("perspective".into(), pe);
    check(cancel)?;
    let sv = analyze_shared_vertices::analyze(
        &analyze_shared_vertices::Input {
            scene: view.scene.clone(),
            options: view.options,
        },
        &analyze_shared_vertices::Config::DEFAULT,
    );
    m.insert("shared_vertices".into(), summary_of(sv));
    check(cancel)?;
    let sil = memo.silhouette.get_or(MemoKey::silhouette(view), || {
        silhouette_of(view, Some(frame))
    });
    m.insert("silhouette".into(), sil);
    add_file_ids(&mut m, &view.origins);
    Ok(Value::Object(m))
}

/// The Mach-band summary's id keys: its worst edge's, as the report's edges have them.
const MACH_BANDS_SUMMARY: &[Rule] = &[Rule {
    at: "worst_edge",
    ..file_ids::MACH_BANDS[0]
}];

/// Beside every internal vertex and face id the measures keep, the input file's
/// (`KEY_in_file`), by the rules the CLI's `--json` follows for the same reports.
fn add_file_ids(m: &mut Map<String, Value>, origins: &Origins) {
    for (key, rules) in [
        ("mach_bands", MACH_BANDS_SUMMARY),
        ("highlights", file_ids::HIGHLIGHTS),
        ("perspective", file_ids::PERSPECTIVE),
        ("shared_vertices", file_ids::SHARED_VERTICES),
    ] {
        let Some(v) = m.get_mut(key) else { continue };
        if let Ok(mapped) = file_ids::with_file_ids(&*v, rules, origins)
            && let Ok(back) = serde_json::to_value(&mapped)
        {
            *v = back;
        }
    }
}

/// A rotation sweep as it runs: frames done out of the total, whether it has ended, and the flag
/// that stops it (set by a newer sweep or the page's cancel button).
#[derive(Debug, Default)]
pub struct SweepProgress {
    /// Frames rendered so far.
    pub done: AtomicUsize,
    /// Frames in the sweep (0 until the first is rendered).
    pub total: AtomicUsize,
    /// The sweep has ended (answered, stopped or failed).
    pub ended: AtomicBool,
    /// Stop at the next frame.
    pub stop: AtomicBool,
}

/// The rotation range of `view`: the summary of the report `shadelab analyze rotation SCENE
/// --json` gives for the exported scene (default frames and points, as the CLI's defaults), with
/// the per-mode figures (`modes`) and the warnings; progress is reported into `progress`, and the
/// sweep stops (`Superseded`) when its `stop` is set.
pub fn rotation(view: &View, progress: &SweepProgress) -> Result<Value, ViewError> {
    let input = analyze_rotation::Input {
        name: view.name.clone(),
        scene: view.scene.clone(),
        options: view.options,
        points: None,
    };
    let report = analyze_rotation::analyze_with_progress(
        &input,
        &analyze_rotation::Config::DEFAULT,
        &mut |done, total| {
            progress.total.store(total, Ordering::Relaxed);
            progress.done.store(done, Ordering::Relaxed);
            !progress.stop.load(Ordering::Relaxed)
        },
    );
    match report {
        Ok(r) => {
            let mut v = summary(&r);
            v["modes"] = as_json(&r.modes);
            v["warnings"] = as_json(&r.warnings);
            Ok(v)
        }
        Err(analyze_rotation::Error::Stopped { .. }) => Err(ViewError::Superseded),
        Err(e) => Ok(json!({ "error": e.to_string() })),
    }
}

/// The luminance profile along image row `row` (the analysed signal and the perceived one,
/// signal + band of the analyzer's maps), or the analyzer's own profile when `row` is `None`.
fn profile(r: &analyze_mach_bands::Report, row: Option<u32>) -> Value {
    match row {
        None => json!({
            "axis": r.profile.axis,
            "line": r.profile.line,
            "actual": as_json(&r.profile.actual),
            "perceived": as_json(&r.profile.perceived),
            "edges": r.profile.edges,
        }),
        Some(y) => {
            let w = r.width as usize;
            let at = |v: &[f32]| -> Vec<f32> {
                v.get(y as usize * w..(y as usize + 1) * w)
                    .map(<[f32]>::to_vec)
                    .unwrap_or_default()
            };
            let actual = at(&r.maps.signal);
            let band = at(&r.maps.band);
            let perceived: Vec<f32> = actual.iter().zip(&band).map(|(a, b)| a + b).collect();
            let edges: Vec<(f64, f64, f64)> = r
                .crossings
                .iter()
                .filter(|c| c.axis == analyze_mach_bands::Axis::Row && c.line == y)
                .map(|c| (c.position, c.c0, c.c1))
                .collect();
            json!({
                "axis": analyze_mach_bands::Axis::Row,
                "line": y,
                "actual": as_json(&actual),
                "perceived": as_json(&perceived),
                "edges": edges,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shadelab_core::{Interpolation, PolygonMode};

    /// The exported scene file, read by the CLI's scene reader with its mesh beside it, is the
    /// very scene and options the server renders and measures (every `f32` equal), over
    /// projections, rotations, lights, models and generators.
    #[test]
    fn the_exported_scene_reads_back_as_the_served_scene() {
        let dir =
            std::env::temp_dir().join(format!("shadelab-serve-export-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let catalog = Catalog::default();
        let mut cases = Vec::new();
        for (mesh, rot, fov, light) in [
            ("uv-sphere-64x32", 0.0, Some(40.0), [-0.4, 0.5, 0.768]),
            ("uv-sphere-17x9", 33.3, None, [0.1, -0.7, 0.3]),
            ("torus-24x12", -170.0, Some(25.5), [1.0, 1.0, 1.0]),
            ("plane-8x8", 12.0, Some(60.0), [0.0, 0.0, 1.0]),
            ("t-junction-patch", 1e-3, Some(40.0), [0.3, 0.2, 0.9]),
            ("cone-16-capped", 90.0, None, [-1.0, 0.0, 0.2]),
        ] {
            let mut s = Settings::initial();
            s.mesh = MeshChoice::Generator(mesh.into());
            s.rotation_deg = rot;
            s.fovy_deg = fov;
            s.light = light;
            s.shading = Shading::Phong;
            s.interpolation = Interpolation::Affine;
            s.shininess = 7.25;
            s.specular = shadelab_core::Specular::BlinnPhong;
            cases.push(s);
        }
        cases.push(Settings::initial());
        for s in cases {
            let view = View::build(&catalog, &s).expect("builds");
            let export = view.export.as_ref().expect("a mesh view exports");
            std::fs::write(dir.join(&export.mesh_file), export.obj.as_ref().unwrap()).unwrap();
            let loaded = shadelab_scene::parse_scene(&export.toml, &dir.join("view.toml"))
                .unwrap_or_else(|e| panic!("{e}\n{}", export.toml));
            assert_eq!(loaded.scene, view.scene, "{}", export.toml);
            assert_eq!(loaded.options, view.options, "{}", export.toml);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The highlights and perspective summaries of `view`, fresh (no memo).
    fn fresh(view: &View) -> (Value, Value) {
        let pe = summary_of(analyze_perspective::analyze(
            &perspective_input(view),
            &analyze_perspective::Config::DEFAULT,
        ));
        (highlights_of(view), pe)
    }

    /// The view of `s`, its frame scene and its frame rendered into `frames`, as the server
    /// makes them before it measures.
    fn framed(
        catalog: &Catalog,
        s: &Settings,
        frames: &mut Frames,
        cancel: &AtomicBool,
    ) -> (View, analyze_perspective::Prepared, RenderOutput) {
        let view = View::build(catalog, s).expect("builds");
        let prepared = frame_scene(&view);
        let frame = frames
            .frame(&prepared.scene, &view.options, cancel)
            .expect("renders")
            .clone();
        (view, prepared, frame)
    }

    /// A view that differs from `base` only where `change` says.
    fn varied(base: &Settings, change: impl FnOnce(&mut Settings)) -> Settings {
        let mut s = base.clone();
        change(&mut s);
        s
    }

    /// Views that share a memo key get the same fresh summaries (so a kept one is the one the
    /// analyzer gives), and changing any input the analyzer reads changes the key (a miss).
    #[test]
    fn views_sharing_a_kept_measure_have_the_same_fresh_measure() {
        let catalog = Catalog::default();
        let mut base = Settings::initial();
        base.mesh = MeshChoice::Generator("uv-sphere-17x9".into());
        (base.width, base.height) = (96, 72);
        base.rotation_deg = 10.0;
        let build = |s: &Settings| View::build(&catalog, s).expect("builds");
        let b = build(&base);
        let (b_hl, b_pe) = fresh(&b);
        let b_sil = silhouette(&b);
        let light = varied(&base, |s| s.light = [0.3, -0.2, 0.9]);
        let phong = varied(&base, |s| s.shading = Shading::Phong);
        let flat = varied(&base, |s| s.shading = Shading::Flat);
        let affine = varied(&base, |s| s.interpolation = Interpolation::Affine);
        let blinn = varied(&base, |s| s.specular = shadelab_core::Specular::BlinnPhong);
        let shiny = varied(&base, |s| s.shininess = 7.5);
        // The silhouette does not read the light, the model or the shading.
        for s in [&light, &phong, &flat, &blinn, &shiny] {
            let v = build(s);
            assert_eq!(MemoKey::silhouette(&v), MemoKey::silhouette(&b), "{s:?}");
            assert_eq!(silhouette(&v), b_sil, "{s:?}");
        }
        // Highlights and perspective do not read the view's shading; perspective not its
        // interpolation either.
        for s in [&phong, &flat] {
            let v = build(s);
            assert_eq!(MemoKey::highlights(&v), MemoKey::highlights(&b), "{s:?}");
            assert_eq!(MemoKey::perspective(&v), MemoKey::perspective(&b), "{s:?}");
            assert_eq!(fresh(&v), (b_hl.clone(), b_pe.clone()), "{s:?}");
        }
        let v = build(&affine);
        assert_eq!(MemoKey::perspective(&v), MemoKey::perspective(&b));
        assert_eq!(fresh(&v).1, b_pe);
        // Inputs they read: every one changes the key.
        let rotated = varied(&base, |s| s.rotation_deg = 11.0);
        let other_mesh = varied(&base, |s| {
            s.mesh = MeshChoice::Generator("uv-sphere-18x9".into())
        });
        let wider = varied(&base, |s| s.width = 97);
        let fov = varied(&base, |s| s.fovy_deg = Some(41.0));
        let scanline = varied(&base, |s| s.polygons = PolygonMode::Scanline);
        for s in [&rotated, &other_mesh, &wider, &fov, &scanline] {
            let v = build(s);
            assert_ne!(MemoKey::silhouette(&v), MemoKey::silhouette(&b), "{s:?}");
            assert_ne!(MemoKey::highlights(&v), MemoKey::highlights(&b), "{s:?}");
            assert_ne!(MemoKey::perspective(&v), MemoKey::perspective(&b), "{s:?}");
        }
        assert_ne!(
            MemoKey::silhouette(&build(&affine)),
            MemoKey::silhouette(&b)
        );
        assert_ne!(
            MemoKey::highlights(&build(&affine)),
            MemoKey::highlights(&b)
        );
        for s in [&light, &blinn, &shiny] {
            let v = build(s);
            assert_ne!(MemoKey::highlights(&v), MemoKey::highlights(&b), "{s:?}");
            assert_ne!(MemoKey::perspective(&v), MemoKey::perspective(&b), "{s:?}");
        }
    }

    /// The view's frame, rendered from [`frame_scene`] (the perspective attribute added), has the
    /// bits of a render of the view's own scene in every buffer but the scalar one and in its
    /// primitive and instance tables: the image and the measures read from it are unchanged.
    #[test]
    fn the_frame_scene_renders_the_bits_of_the_views_scene() {
        let catalog = Catalog::default();
        let mut cases = Vec::new();
        for (mesh, shading, interpolation, polygons) in [
            (
                "uv-sphere-17x9",
                Shading::Gouraud,
                Interpolation::Perspective,
                PolygonMode::Triangulate,
            ),
            (
                "uv-sphere-17x9",
                Shading::Phong,
                Interpolation::Affine,
                PolygonMode::Triangulate,
            ),
            (
                "torus-24x12",
                Shading::Flat,
                Interpolation::Perspective,
                PolygonMode::Scanline,
            ),
            (
                "plane-8x8",
                Shading::Phong,
                Interpolation::Perspective,
                PolygonMode::Scanline,
            ),
            (
                "cone-16-capped",
                Shading::Gouraud,
                Interpolation::Affine,
                PolygonMode::Triangulate,
            ),
        ] {
            let mut s = Settings::initial();
            s.mesh = MeshChoice::Generator(mesh.into());
            (s.width, s.height) = (96, 72);
            (s.shading, s.interpolation, s.polygons) = (shading, interpolation, polygons);
            s.rotation_deg = 20.0;
            cases.push(s);
        }
        let cancel = AtomicBool::new(false);
        let (mut own, mut prepared) = (Frames::for_views(), Frames::for_views());
        for s in &cases {
            let view = View::build(&catalog, s).expect("builds");
            let a = own.frame(&view.scene, &view.options, &cancel).unwrap();
            let b = prepared
                .frame(&frame_scene(&view).scene, &view.options, &cancel)
                .unwrap();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let colour = |v: &[glam::Vec3]| {
                v.iter()
                    .flat_map(|c| c.to_array().map(f32::to_bits))
                    .collect::<Vec<_>>()
            };
            assert_eq!(colour(&a.fb.color), colour(&b.fb.color), "{s:?}");
            assert_eq!(a.fb.rgb8, b.fb.rgb8, "{s:?}");
            assert_eq!(bits(&a.fb.depth), bits(&b.fb.depth), "{s:?}");
            assert_eq!(bits(&a.fb.eye_depth), bits(&b.fb.eye_depth), "{s:?}");
            assert_eq!(a.fb.prim, b.fb.prim, "{s:?}");
            assert_eq!(a.fb.coverage, b.fb.coverage, "{s:?}");
            assert_eq!(format!("{:?}", a.primitives), format!("{:?}", b.primitives));
            assert_eq!(format!("{:?}", a.instances), format!("{:?}", b.instances));
        }
    }

    /// A drag through `measures` with one memo answers what fresh memos answer, request by
    /// request (kept entries reused, evicted ones measured again).
    #[test]
    fn measures_with_kept_entries_are_the_fresh_measures() {
        let catalog = Catalog::default();
        let mut base = Settings::initial();
        base.mesh = MeshChoice::Generator("uv-sphere-17x9".into());
        (base.width, base.height) = (96, 72);
        let mut steps = Vec::new();
        for k in 0..MEMO_ENTRIES + 2 {
            steps.push(varied(&base, |s| {
                s.light = [-0.4 + 0.1 * k as f32, 0.5, 0.768]
            }));
        }
        steps.push(varied(&base, |s| s.shading = Shading::Phong));
        steps.push(varied(&base, |s| s.interpolation = Interpolation::Affine));
        steps.push(varied(&base, |s| s.rotation_deg = 5.0));
        steps.push(base.clone());
        let cancel = AtomicBool::new(false);
        let mut frames = Frames::for_views();
        let mut memo = Memo::new();
        let mut renders = AnalyzerFrames::new();
        for s in &steps {
            let (view, prepared, frame) = framed(&catalog, s, &mut frames, &cancel);
            let kept = measures(
                &view,
                s,
                &frame,
                &prepared,
                &mut memo,
                &mut renders,
                &cancel,
            )
            .unwrap();
            let new = measures(
                &view,
                s,
                &frame,
                &prepared,
                &mut Memo::new(),
                &mut AnalyzerFrames::new(),
                &cancel,
            )
            .unwrap();
            assert_eq!(kept, new, "{s:?}");
        }
        assert!(memo.silhouette.0.len() <= MEMO_ENTRIES);
    }

    /// The highlights and perspective measures, rendered into one kept [`AnalyzerFrames`] (and
    /// the view's frame where it is one of perspective's variants) over views of other sizes,
    /// meshes, shading models, interpolations and polygon modes, are the summaries of the
    /// analyzers' own `analyze` (fresh renders), with the file ids `measures` adds; an analyzer's
    /// error too (a patch and a plane without a highlight).
    #[test]
    fn measures_from_kept_renders_are_the_analyzers_own() {
        let catalog = Catalog::default();
        let mut cases = Vec::new();
        for (mesh, (w, h), shading, interpolation, polygons) in [
            (
                "uv-sphere-17x9",
                (96, 72),
                Shading::Gouraud,
                Interpolation::Perspective,
                PolygonMode::Triangulate,
            ),
            (
                "uv-sphere-17x9",
                (96, 72),
                Shading::Phong,
                Interpolation::Affine,
                PolygonMode::Triangulate,
            ),
            (
                "torus-24x12",
                (120, 64),
                Shading::Flat,
                Interpolation::Perspective,
                PolygonMode::Scanline,
            ),
            (
                "cone-16-capped",
                (64, 48),
                Shading::Phong,
                Interpolation::Perspective,
                PolygonMode::Scanline,
            ),
            (
                "plane-8x8",
                (80, 60),
                Shading::Gouraud,
                Interpolation::Affine,
                PolygonMode::Triangulate,
            ),
            (
                "t-junction-patch",
                (120, 90),
                Shading::Phong,
                Interpolation::Perspective,
                PolygonMode::Triangulate,
            ),
            (
                "uv-sphere-17x9",
                (96, 72),
                Shading::Gouraud,
                Interpolation::Affine,
                PolygonMode::Triangulate,
            ),
        ] {
            let mut s = Settings::initial();
            s.mesh = MeshChoice::Generator(mesh.into());
            (s.width, s.height) = (w, h);
            (s.shading, s.interpolation, s.polygons) = (shading, interpolation, polygons);
            s.rotation_deg = 20.0;
            cases.push(s);
        }
        let cancel = AtomicBool::new(false);
        let mut frames = Frames::for_views();
        let mut renders = AnalyzerFrames::new();
        let mut errors = 0;
        for s in &cases {
            let (view, prepared, frame) = framed(&catalog, s, &mut frames, &cancel);
            let got = measures(
                &view,
                s,
                &frame,
                &prepared,
                &mut Memo::new(),
                &mut renders,
                &cancel,
            )
            .unwrap();
            let (hl, pe) = fresh(&view);
            errors += usize::from(hl.get("error").is_some());
            let mut want = Map::new();
            want.insert("highlights".into(), hl);
            want.insert("perspective".into(), pe);
            add_file_ids(&mut want, &view.origins);
            for key in ["highlights", "perspective"] {
                assert_eq!(
                    serde_json::to_string(&got[key]).unwrap(),
                    serde_json::to_string(&want[key]).unwrap(),
                    "{key} {s:?}"
                );
            }
        }
        assert!(errors >= 1, "no view without a highlight");
    }

    /// Every analyzer's summary, collected field by field, is the one read back from the
    /// report's whole JSON text (the text of `shadelab analyze … --json`), to the last digit.
    #[test]
    fn the_summaries_are_those_of_the_reports_whole_text() {
        use crate::summary::summary_through_text;
        let catalog = Catalog::default();
        let mut base = Settings::initial();
        base.mesh = MeshChoice::Generator("uv-sphere-17x9".into());
        (base.width, base.height) = (96, 72);
        let same = |a: Value, b: Value, what: &str| {
            assert_eq!(
                serde_json::to_string(&a).unwrap(),
                serde_json::to_string(&b).unwrap(),
                "{what}"
            );
            assert!(a.as_object().is_some_and(|m| !m.is_empty()), "{what}: {a}");
        };
        for s in [
            base.clone(),
            varied(&base, |s| s.shading = Shading::Phong),
            varied(&base, |s| s.interpolation = Interpolation::Affine),
        ] {
            let view = View::build(&catalog, &s).expect("builds");
            let mb = analyze_mach_bands::analyze(
                &analyze_mach_bands::Input {
                    scene: view.scene.clone(),
                    options: view.options,
                },
                &analyze_mach_bands::Config::DEFAULT,
            )
            .expect("Mach bands");
            same(summary(&mb), summary_through_text(&mb), "Mach bands");
            let hl = analyze_highlights::analyze(
                &analyze_highlights::Input {
                    scene: view.scene.clone(),
                    options: view.options,
                },
                &analyze_highlights::Config::DEFAULT,
            )
            .expect("highlights");
            same(summary(&hl), summary_through_text(&hl), "highlights");
            let pe = analyze_perspective::analyze(
                &perspective_input(&view),
                &analyze_perspective::Config::DEFAULT,
            )
            .expect("perspective");
            same(summary(&pe), summary_through_text(&pe), "perspective");
            let sv = analyze_shared_vertices::analyze(
                &analyze_shared_vertices::Input {
                    scene: view.scene.clone(),
                    options: view.options,
                },
                &analyze_shared_vertices::Config::DEFAULT,
            )
            .expect("shared vertices");
            same(summary(&sv), summary_through_text(&sv), "shared vertices");
            let input = analyze_silhouette::Input {
                name: view.name.clone(),
                scene: view.scene.clone(),
                options: view.options,
                surface: view.surface,
                reference: None,
            };
            let config = analyze_silhouette::Config {
                sweep_n: Vec::new(),
                target_eps_px: None,
                coverage: false,
            };
            let si = analyze_silhouette::analyze(&input, &config).expect("silhouette");
            same(summary(&si), summary_through_text(&si), "silhouette");
        }
    }
}
