//! `shadelab analyze attribution INPUT`: the visible error of flat and Gouraud shading (FLIP
//! against per-pixel Phong) attributed to the mesh's edges and vertices and ranked: which edges
//! carry most of it. For a generator family the Phong reference is, by default, a four times
//! finer tessellation of the same surface under the same camera and lights (docs/model.md §4.10).
//! Plots: a heat map of the mesh coloured by attributed error, and the FLIP map, per shading.

use super::mach_bands::bare_view;
use super::parse_direction;
use analyze_attribution::{Config, Input as AtInput, Report, analyze};
use anyhow::{Result, bail};
use glam::Vec3;
use shadelab_core::Scene;
use shadelab_report::file_ids::{self, At};
use shadelab_report::output::guard_inputs;
use shadelab_report::plots::heatmap_png;
use shadelab_scene::input::{Input, load_input};
use std::path::Path;
use std::process::ExitCode;

/// Arguments of `shadelab analyze attribution`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// The Phong reference: `auto` (a four times finer tessellation for a generator name, the
    /// same mesh otherwise), `same`, or a generator name or OBJ file of the same surface, framed
    /// by the input's camera.
    #[arg(long, value_name = "auto|same|MESH", default_value = "auto")]
    pub reference: String,
    /// Viewing distance for FLIP, pixels per degree.
    #[arg(long, value_name = "PPD", default_value_t = Config::DEFAULT.ppd)]
    pub ppd: f64,
    /// Corner region of a triangle whose pixels go to the vertex (0 = none, below 1).
    #[arg(long, value_name = "F", default_value_t = Config::DEFAULT.vertex_region)]
    pub vertex_region: f64,
    /// The share of the error the summary counts edges for (0 < S ≤ 1).
    #[arg(long, value_name = "S", default_value_t = Config::DEFAULT.share)]
    pub share: f64,
    /// How many top edges the summary lists and states the share of.
    #[arg(long, value_name = "N", default_value_t = Config::DEFAULT.top)]
    pub top: usize,
    /// Direction toward the (directional) light for a bare mesh.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction)]
    pub light_from: Option<Vec3>,
    /// Direction from the mesh toward the eye for a bare mesh.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction)]
    pub view_from: Option<Vec3>,
}

/// How much finer the automatic reference of a generator family is.
const REFINE: u32 = 4;

/// The name of the same generator family `REFINE` times finer (icosphere: two more
/// subdivisions), or `None` for a name that is not a refinable family.
pub fn finer_generator(name: &str) -> Option<String> {
    let num = |s: &str| s.parse::<u32>().ok();
    if let Some(rest) = name.strip_prefix("uv-sphere-") {
        let (s, r) = rest.split_once('x')?;
        return Some(format!(
            "uv-sphere-{}x{}",
            num(s)? * REFINE,
            num(r)? * REFINE
        ));
    }
    if let Some(rest) = name.strip_prefix("torus-") {
        let (s, r) = rest.split_once('x')?;
        return Some(format!("torus-{}x{}", num(s)? * REFINE, num(r)? * REFINE));
    }
    if let Some(rest) = name.strip_prefix("icosphere-") {
        return Some(format!("icosphere-{}", num(rest)? + 2));
    }
    for family in ["cylinder-", "cone-"] {
        if let Some(rest) = name.strip_prefix(family) {
            let (n, suffix) = match rest.strip_suffix("-capped") {
                Some(n) => (n, "-capped"),
                None => (rest, ""),
            };
            return Some(format!("{family}{}{suffix}", num(n)? * REFINE));
        }
    }
    None
}

/// Check the flags into a [`Config`] before any work, naming the bad flag.
fn config(a: &Args) -> Result<Config> {
    if !(a.ppd.is_finite() && a.ppd > 0.0) {
        bail!("--ppd must be a positive finite number, got {}", a.ppd);
    }
    if !(a.vertex_region >= 0.0 && a.vertex_region < 1.0) {
        bail!("--vertex-region must be in [0, 1), got {}", a.vertex_region);
    }
    if !(a.share > 0.0 && a.share <= 1.0) {
        bail!("--share must be in (0, 1], got {}", a.share);
    }
    if a.top == 0 {
        bail!("--top must be at least 1");
    }
    Ok(Config {
        ppd: a.ppd,
        vertex_region: a.vertex_region,
        share: a.share,
        top: a.top,
    })
}

/// The scene with its one mesh replaced by `reference`'s.
fn with_mesh(scene: &Scene, what: &str, reference: Input) -> Result<Scene> {
    let Input::Mesh(m) = reference else {
        bail!("--reference {what} is a scene file; give a mesh (OBJ or generator name)");
    };
    if scene.meshes.len() != 1 {
        bail!(
            "--reference {what}: the input has {} meshes; a reference mesh replaces a single one",
            scene.meshes.len()
        );
    }
    let mut r = scene.clone();
    r.meshes[0] = m.mesh;
    Ok(r)
}

/// Run `shadelab analyze attribution`.
pub fn run(a: Args) -> Result<ExitCode> {
    let cfg = config(&a)?;
    let input = a.common.load()?;
    let generator = match &input {
        Input::Mesh(m) if m.path.is_none() => Some(m.name.clone()),
        _ => None,
    };
    let reference_arg = a.reference.clone();
    let (name, scene, options, origins) = a.common.scene(
        input,
        || Ok(bare_view(a.view_from, a.light_from)),
        &[
            ("--light-from", a.light_from.is_some()),
            ("--view-from", a.view_from.is_some()),
        ],
    )?;
    let input_path = Path::new(&a.common.input);
    let mut guarded = vec![input_path];
    let reference = match reference_arg.as_str() {
        "same" => None,
        "auto" => match generator.as_deref().and_then(finer_generator) {
            Some(finer) => {
                let r = load_input(&finer)
                    .map_err(|e| anyhow::anyhow!("the finer reference {finer}: {e}"))?;
                Some(with_mesh(&scene, &finer, r)?)
            }
            None => None,
        },
        other => {
            let r = load_input(other).map_err(|e| anyhow::anyhow!("--reference: {e}"))?;
            guarded.push(Path::new(other));
            Some(with_mesh(&scene, other, r)?)
        }
    };
    if let Some(j) = &a.common.json {
        guard_inputs(j, &guarded, false)?;
    }
    let report = analyze(
        &AtInput {
            scene,
            options,
            reference,
        },
        &cfg,
    )?;
    print_summary(&name, &report, &origins)?;
    a.common
        .write_json(&report, file_ids::ATTRIBUTION, &origins)?;
    if let Some(dir) = a.common.plots_dir()? {
        plots(dir, &report)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(name: &str, r: &Report, ids: &file_ids::Origins) -> Result<()> {
    outln!(
        "attribution {name}: {}×{} px, FLIP at {} ppd against Phong of the {}",
        r.width,
        r.height,
        r.config.ppd,
        r.reference
    );
    for s in &r.shadings {
        outln!("  {}", s.sentence(&r.config));
        for e in s.edges.iter().take(r.config.top.min(LISTED)) {
            outln!(
                "    edge {}: {:.1} ({:.1} %, {} px)",
                ids.edge_name(At::Instance(e.instance), e.vertices),
                e.error,
                100.0 * e.share,
                e.pixels
            );
        }
        if let Some(v) = s.vertices.first() {
            outln!(
                "    top vertex {}: {:.1} ({:.1} %, {} px)",
                ids.vertex_name(At::Instance(v.instance), v.vertices[0]),
                v.error,
                100.0 * v.share,
                v.pixels
            );
        }
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
    Ok(())
}

/// Edges listed per shading in the text summary (JSON has them all).
const LISTED: usize = 5;

fn plots(dir: &Path, r: &Report) -> Result<()> {
    for s in &r.shadings {
        let heat = dir.join(format!("attribution_{}_heat.png", s.shading));
        heatmap_png(&heat, r.width, r.height, &s.heat, None)?;
        note!("wrote {}", heat.display());
        let flip = dir.join(format!("attribution_{}_flip.png", s.shading));
        shadelab_report::compare::write_flip_png(&flip, r.width, r.height, &s.flip)?;
        note!("wrote {}", flip.display());
    }
    Ok(())
}
