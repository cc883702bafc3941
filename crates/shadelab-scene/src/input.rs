//! What an analyzer command is pointed at: a scene file (`.toml`), a user's mesh (`.obj`), or a
//! built-in generator name (`uv-sphere-32x16`), and the default camera and lights that frame a bare
//! mesh. Invariant: [`scene_for_mesh`] always gives a renderable scene (valid camera, one light).

use crate::{LoadedScene, load_scene};
use glam::Vec3;
use shadelab_core::{
    Camera, Light, Lighting, Material, Mesh, Projection, RenderOptions, Scene, Shading, Specular,
};
use shadelab_mesh::generate::{self, AnalyticSurface};
use std::path::{Path, PathBuf};

/// A mesh to analyse, with its known surface where it has one.
#[derive(Clone, Debug)]
pub struct MeshInput {
    /// Display name: the generator name or the file name.
    pub name: String,
    /// The mesh.
    pub mesh: Mesh,
    /// The exact surface (generators only).
    pub surface: Option<AnalyticSurface>,
    /// The file it came from, if any.
    pub path: Option<PathBuf>,
    /// How its normals were obtained.
    pub normals_note: String,
    /// Where its vertices and faces are in its file (`None` for a generator).
    pub file_ids: Option<shadelab_mesh::ids::FileIds>,
}

/// An analyzer's input argument, classified.
#[derive(Clone, Debug)]
pub enum Input {
    /// A scene file.
    Scene(Box<LoadedScene>),
    /// A mesh (file or generator), to be framed by [`scene_for_mesh`].
    Mesh(Box<MeshInput>),
}

/// Classify and load `arg`: `*.toml` is a scene, `*.obj` a mesh file, anything else a generator
/// name (see [`generate::NAME_FORMS`]).
pub fn load_input(arg: &str) -> Result<Input, String> {
    let p = Path::new(arg);
    match p
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("toml") => load_scene(p)
            .map(|s| Input::Scene(Box::new(s)))
            .map_err(|e| e.to_string()),
        Some("obj") => load_mesh_input(arg).map(|m| Input::Mesh(Box::new(m))),
        _ => load_mesh_input(arg).map(|m| Input::Mesh(Box::new(m))),
    }
}

/// Where a loaded OBJ's normals came from, in words.
pub fn normals_note(loaded: &shadelab_mesh::obj::LoadedObj) -> String {
    use shadelab_mesh::obj::NormalsSource;
    match loaded.normals {
        NormalsSource::FromFile => "normals from the file".into(),
        NormalsSource::Partial { computed_faces } => format!(
            "normals from the file, except at {computed_faces} face(s) without them: computed as \
             area-weighted averages of face normals within their smoothing groups"
        ),
        NormalsSource::ComputedAreaWeighted => "no normals in the file: computed as area-weighted \
             averages of face normals within their smoothing groups"
            .into(),
    }
}

/// Load a mesh from an OBJ path or a generator name.
pub fn load_mesh_input(arg: &str) -> Result<MeshInput, String> {
    let p = Path::new(arg);
    let is_obj = p
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if is_obj || p.exists() {
        let loaded = shadelab_mesh::obj::load_obj(p).map_err(|e| e.to_string())?;
        let note = normals_note(&loaded);
        let file_ids = Some(shadelab_mesh::ids::FileIds::of_obj(&loaded));
        return Ok(MeshInput {
            name: p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            mesh: loaded.mesh,
            surface: None,
            path: Some(p.to_owned()),
            normals_note: note,
            file_ids,
        });
    }
    let g = generate::generate(arg).map_err(|e| {
        format!("'{arg}' is neither a scene file (.toml), a mesh file (.obj), nor a generator: {e}")
    })?;
    Ok(MeshInput {
        name: g.name,
        mesh: g.mesh,
        surface: g.surface,
        path: None,
        normals_note: "analytic normals of the generator".into(),
        file_ids: None,
    })
}

/// How a bare mesh is viewed and lit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewSpec {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// `None` for orthographic, `Some(fovy_deg)` for perspective.
    pub fovy_deg: Option<f32>,
    /// Direction from the mesh centre toward the eye.
    pub to_eye: Vec3,
    /// Up hint.
    pub up: Vec3,
    /// Direction toward the (directional) light.
    pub to_light: Vec3,
    /// Fraction of the image height the bounding sphere's diameter covers.
    pub fill: f32,
    /// Shading model.
    pub shading: Shading,
    /// Material.
    pub material: Material,
    /// Ambient intensity.
    pub ambient: f32,
}

impl ViewSpec {
    /// The render options of this view: its shading model over the defaults.
    pub fn render_options(&self) -> RenderOptions {
        RenderOptions::DEFAULT.with_shading(self.shading)
    }

    /// 512×512, orthographic, looking down −z, light from upper left front, Phong plastic.
    pub const DEFAULT: Self = Self {
        width: 512,
        height: 512,
        fovy_deg: None,
        to_eye: Vec3::Z,
        up: Vec3::Y,
        to_light: Vec3::new(-0.4, 0.5, 0.768),
        fill: 0.8,
        shading: Shading::Phong,
        material: Material::PLASTIC,
        ambient: 0.1,
    };
}

impl Default for ViewSpec {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Centre and radius of a mesh's bounding sphere (box centre, farthest vertex).
pub fn bounding_sphere(mesh: &Mesh) -> (Vec3, f32) {
    let Some((lo, hi)) = mesh.bounds() else {
        return (Vec3::ZERO, 1.0);
    };
    let c = 0.5 * (lo + hi);
    let r = mesh
        .positions
        .iter()
        .map(|p| p.distance(c))
        .fold(0.0f32, f32::max);
    (c, if r > 0.0 { r } else { 1.0 })
}

/// A camera that frames a sphere of radius `r` at `c` as `view` asks.
pub fn frame_camera(c: Vec3, r: f32, view: &ViewSpec) -> Result<Camera, String> {
    let dir = view
        .to_eye
        .try_normalize()
        .ok_or("view direction must not be zero")?;
    let (projection, dist) = match view.fovy_deg {
        None => (
            Projection::Orthographic {
                height: 2.0 * r / view.fill,
            },
            4.0 * r,
        ),
        Some(fovy) => {
            let fovy_rad = fovy.to_radians();
            // Distance at which the sphere's angular diameter is `fill` of the field of view.
            let half = 0.5 * fovy_rad * view.fill;
            (Projection::Perspective { fovy: fovy_rad }, r / half.sin())
        }
    };
    let eye = c + dir * dist;
    Camera::new(
        eye,
        c,
        view.up,
        projection,
        (dist - 2.0 * r).max(dist * 1e-3),
        dist + 2.0 * r,
    )
    .map_err(|e| e.to_string())
}

/// A scene showing `mesh` alone with the default lighting of `view` (render it with
/// [`ViewSpec::render_options`]).
pub fn scene_for_mesh(mesh: Mesh, view: &ViewSpec) -> Result<Scene, String> {
    let (c, r) = bounding_sphere(&mesh);
    let camera = frame_camera(c, r, view)?;
    let light =
        Light::directional(view.to_light, Vec3::ONE).ok_or("light direction must not be zero")?;
    let lighting = Lighting {
        ambient: Vec3::splat(view.ambient),
        lights: vec![light],
        specular: Specular::Phong,
        depth_cue: None,
    };
    Ok(Scene::single(
        mesh,
        view.material,
        camera,
        lighting,
        view.width,
        view.height,
    ))
}
