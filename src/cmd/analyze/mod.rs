//! `shadelab analyze NAME INPUT`: one analyzer per artifact. Each takes a scene file, an OBJ mesh or
//! a generator name, writes a text summary to stdout, JSON with `--json FILE` and plots with
//! `--plots DIR`. Shared arguments and helpers live here; each analyzer is a submodule.

pub mod attribution;
pub mod highlights;
pub mod mach_bands;
pub mod normals;
pub mod perspective;
pub mod rotation;
pub mod shared_vertices;
pub mod silhouette;

use anyhow::{Context, Result, bail};
use glam::Vec3;
use shadelab_core::{RenderOptions, Scene};
use shadelab_report::file_ids::{self, MeshOrigin, Origins, Rule, with_file_ids};
use shadelab_scene::input::{Input, ViewSpec, scene_for_mesh};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `shadelab analyze` and its analyzers.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub which: Which,
}

/// The analyzers.
#[derive(clap::Subcommand, Debug)]
pub enum Which {
    /// Polygonal silhouettes: the rendered outline against the true one, a sweep over N.
    Silhouette(silhouette::Args),
    /// Rotation dependence: values at fixed points as the mesh turns, scanline against triangles.
    Rotation(rotation::Args),
    /// Perspective distortion: affine against perspective-correct interpolation, error against depth ratio.
    Perspective(perspective::Args),
    /// Unrepresentative vertex normals: spread, weighting errors, hidden geometry (corrugated strip).
    Normals(normals::Args),
    /// Mach bands: C0 and C1 jumps of the shading across mesh edges, and the perceived bands.
    MachBands(mach_bands::Args),
    /// Missed specular highlights: Gouraud against Phong, with the closed form 1 − cos^n(2δ).
    Highlights(highlights::Args),
    /// Shared vertices (T-junctions): the shading jump at each, cracks and double hits, repair.
    SharedVertices(shared_vertices::Args),
    /// Error attributed to edges and vertices: FLIP of flat and Gouraud against Phong, ranked.
    Attribution(attribution::Args),
}

/// Arguments every analyzer takes.
#[derive(clap::Args, Debug, Clone)]
pub struct Common {
    /// A scene file (.toml), a mesh (.obj) or a generator name (e.g. uv-sphere-32x16).
    pub input: String,
    /// Write the report as JSON to this file (`-` for standard output; the text summary then
    /// goes to standard error).
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
    /// Write plots (PNG and SVG) into this folder.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Image width for a bare mesh (scene files keep their own unless given).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height for a bare mesh (scene files keep their own unless given).
    #[arg(long)]
    pub height: Option<u32>,
    /// Perspective camera with this vertical field of view (degrees) for a bare mesh; orthographic otherwise.
    #[arg(long)]
    pub fovy_deg: Option<f32>,
    /// Worker threads (results are identical for any count).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
}

impl Common {
    /// Load the input and check the shared flags.
    pub fn load(&self) -> Result<Input> {
        if let Some(j) = &self.json {
            super::io::plan_outputs(&[("--json", j)])?;
        }
        if self.threads == 0 {
            bail!("--threads must be at least 1");
        }
        for (flag, v) in [("--width", self.width), ("--height", self.height)] {
            if v == Some(0) {
                bail!("{flag} must be at least 1");
            }
        }
        if let Some(f) = self.fovy_deg
            && !(f.is_finite() && f > 0.0 && f < 180.0)
        {
            bail!("--fovy-deg must be in (0, 180), got {f}");
        }
        shadelab_scene::input::load_input(&self.input).map_err(anyhow::Error::msg)
    }

    /// The default view for a bare mesh, with this command's overrides.
    pub fn view(&self, mut v: ViewSpec) -> ViewSpec {
        v.width = self.width.unwrap_or(v.width);
        v.height = self.height.unwrap_or(v.height);
        if self.fovy_deg.is_some() {
            v.fovy_deg = self.fovy_deg;
        }
        v
    }

    /// The scene to analyze, its render options (with `--threads` applied) and its name. A bare mesh is seen with
    /// `bare` (the command's default view, given this command's overrides by [`Common::view`]);
    /// a scene file keeps its camera and lights, takes `--width`/`--height`, and refuses the
    /// bare-mesh-only flags of `mesh_only` (name, given) that were given.
    pub fn scene(
        &self,
        input: Input,
        bare: impl FnOnce() -> Result<ViewSpec>,
        mesh_only: &[(&str, bool)],
    ) -> Result<(String, Scene, RenderOptions, Origins)> {
        let (origin_list, name_meshes) = mesh_origins(&input);
        let (name, scene, mut opts) = match input {
            Input::Mesh(m) => {
                let view = self.view(bare()?);
                let scene = scene_for_mesh(m.mesh, &view).map_err(anyhow::Error::msg)?;
                (m.name, scene, view.render_options())
            }
            Input::Scene(s) => {
                let given: Vec<&str> = mesh_only.iter().filter(|f| f.1).map(|f| f.0).collect();
                if !given.is_empty() {
                    bail!(
                        "{} apply only to a bare mesh; the scene file {} has its own camera and \
                         lights (drop the flag, or edit the scene)",
                        given.join(" and "),
                        self.input
                    );
                }
                let mut scene = s.scene;
                scene.width = self.width.unwrap_or(scene.width);
                scene.height = self.height.unwrap_or(scene.height);
                (self.input.clone(), scene, s.options)
            }
        };
        opts.threads = self.threads;
        let origins = Origins::new(origin_list, &scene, opts.max_instances, name_meshes);
        Ok((name, scene, opts, origins))
    }

    /// Write `report` as pretty JSON to `--json`, if given (`-`: standard output), with the
    /// input file's ids beside the internal ones where `rules` place them
    /// ([`shadelab_report::file_ids`]).
    pub fn write_json<T: serde::Serialize>(
        &self,
        report: &T,
        rules: &[Rule],
        origins: &Origins,
    ) -> Result<()> {
        if self.json.is_none() {
            return Ok(());
        }
        let mapped = with_file_ids(report, rules, origins).context("writing the JSON report")?;
        let mut json = super::io::JsonOut::new(self.json.as_deref(), 1);
        json.emit(&mapped)?;
        json.finish()
    }

    /// The plots folder, if `--plots` was given (created).
    pub fn plots_dir(&self) -> Result<Option<&Path>> {
        match &self.plots {
            Some(d) => {
                std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
                Ok(Some(d.as_path()))
            }
            None => Ok(None),
        }
    }
}

/// Where the meshes of `input` come from (one per mesh of the scene it makes), and whether ids
/// should name their mesh file (a scene file's meshes: the input is not the mesh file).
pub fn mesh_origins(input: &Input) -> (Vec<MeshOrigin>, bool) {
    match input {
        Input::Mesh(m) => (vec![mesh_origin(m)], false),
        Input::Scene(s) => (file_ids::scene_mesh_origins(&s.mesh_sources), true),
    }
}

/// Where a bare mesh comes from: its file, or a generator.
pub fn mesh_origin(m: &shadelab_scene::input::MeshInput) -> MeshOrigin {
    match (&m.path, &m.file_ids) {
        (Some(p), Some(ids)) => MeshOrigin::File {
            path: p.display().to_string(),
            ids: ids.clone(),
        },
        _ => MeshOrigin::Generated,
    }
}

/// Run `shadelab analyze`.
pub fn run(a: Args) -> Result<ExitCode> {
    match a.which {
        Which::Silhouette(a) => silhouette::run(a),
        Which::Rotation(a) => rotation::run(a),
        Which::Perspective(a) => perspective::run(a),
        Which::Normals(a) => normals::run(a),
        Which::MachBands(a) => mach_bands::run(a),
        Which::Highlights(a) => highlights::run(a),
        Which::SharedVertices(a) => shared_vertices::run(a),
        Which::Attribution(a) => attribution::run(a),
    }
}

/// Parse `X,Y,Z` into a finite vector (for the analyzers' point and camera flags).
pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y, z] = parts.as_slice() else {
        return Err(format!(
            "expected three comma-separated numbers X,Y,Z, got {s:?}"
        ));
    };
    let num = |t: &str| {
        t.parse::<f32>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{t:?} is not a finite number (in {s:?})"))
    };
    Ok(Vec3::new(num(x)?, num(y)?, num(z)?))
}

/// Parse `X,Y,Z` into a finite, non-zero direction (for `--light-from` and `--view-from`).
pub fn parse_direction(s: &str) -> Result<Vec3, String> {
    let v = parse_vec3(s)?;
    if v.length_squared() == 0.0 {
        return Err(format!("the direction {s:?} is the zero vector"));
    }
    Ok(v)
}
