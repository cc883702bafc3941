//! `shadelab analyze shared-vertices INPUT`: T-junctions (vertices on another face's edge), the
//! shading jump at each under the scene's lighting, the cracks and double hits they leave in the
//! render, jump profiles along every T-edge (`--plots`), and the repaired mesh (`--fix OUT.obj`).

use crate::cmd::choice::ShadingArg;
use analyze_shared_vertices::{Config, Input as SvInput, JumpModel, Report, analyze};
use anyhow::{Result, bail};
use shadelab_core::Shading;
use shadelab_mesh::obj::obj_to_string;
use shadelab_mesh::repair::split_t_junctions;
use shadelab_report::file_ids::{self, At};
use shadelab_report::output::{guard_inputs, write_atomic};
use shadelab_report::plots::{LineChart, Mark, Series, heatmap_png, line_chart};
use shadelab_scene::input::ViewSpec;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// T-vertices listed in the text summary (the JSON has all).
const MAX_PRINTED: usize = 20;
/// T-edges plotted (one chart each).
const MAX_PLOTTED_EDGES: usize = 24;

/// Arguments of `shadelab analyze shared-vertices`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// Shading model (default: gouraud for a bare mesh, the scene's own
    /// for a scene file).
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Weld tolerance relative to the bounding-box diagonal.
    #[arg(long, default_value_t = Config::DEFAULT.weld_rel_tol)]
    pub weld_tol: f32,
    /// T-junction tolerance relative to the edge length (distance from the edge's line).
    #[arg(long, default_value_t = Config::DEFAULT.t_junction_rel_tol)]
    pub t_junction_tol: f32,
    /// Samples along each T-edge for its jump profile.
    #[arg(long, default_value_t = Config::DEFAULT.profile_samples)]
    pub profile_samples: usize,
    /// T-vertex records listed in the JSON (counts and maxima cover all).
    #[arg(long, value_name = "N", default_value_t = Config::DEFAULT.max_records)]
    pub max_records: usize,
    /// T-edges listed with their jump profile in the JSON.
    #[arg(long, value_name = "N", default_value_t = Config::DEFAULT.max_profiles)]
    pub max_profiles: usize,
    /// Write the repaired mesh (T-edges split, changed faces retriangulated) as OBJ.
    #[arg(long, value_name = "OUT.obj")]
    pub fix: Option<PathBuf>,
    /// Allow --fix to overwrite the input file.
    #[arg(long)]
    pub force: bool,
}

/// Check the flags into a [`Config`] before any work, naming the bad flag.
fn config(a: &Args) -> Result<(Config, Option<Shading>)> {
    for (flag, v) in [
        ("--weld-tol", a.weld_tol),
        ("--t-junction-tol", a.t_junction_tol),
    ] {
        if !(v.is_finite() && (0.0..1.0).contains(&v)) {
            bail!("{flag}: expected a relative tolerance in [0, 1), got {v}");
        }
    }
    if !(1..=100_000).contains(&a.profile_samples) {
        bail!(
            "--profile-samples must be in [1, 100000], got {}",
            a.profile_samples
        );
    }
    let shading: Option<Shading> = a.shading.map(Into::into);
    Ok((
        Config {
            weld_rel_tol: a.weld_tol,
            t_junction_rel_tol: a.t_junction_tol,
            profile_samples: a.profile_samples,
            max_records: a.max_records,
            max_profiles: a.max_profiles,
            ..Config::DEFAULT
        },
        shading,
    ))
}

/// Run `shadelab analyze shared-vertices`.
pub fn run(a: Args) -> Result<ExitCode> {
    let (cfg, shading) = config(&a)?;
    let input_path = Path::new(&a.common.input);
    for out in a.common.json.iter().chain(&a.fix) {
        guard_inputs(out, &[input_path], a.force && Some(out) == a.fix.as_ref())?;
    }
    let (name, scene, mut options, origins) = a.common.scene(
        a.common.load()?,
        || {
            Ok(ViewSpec {
                shading: Shading::Gouraud,
                ..ViewSpec::DEFAULT
            })
        },
        &[],
    )?;
    if let Some(s) = shading {
        options.shading = s;
    }
    if a.fix.is_some() && scene.meshes.len() != 1 {
        bail!(
            "--fix writes one mesh, but {name} has {} meshes; run it on a mesh file",
            scene.meshes.len()
        );
    }
    let fix_mesh = a.fix.as_ref().map(|_| scene.meshes[0].clone());
    let report = analyze(&SvInput { scene, options }, &cfg)?;
    print_summary(&name, &report, &origins)?;
    a.common
        .write_json(&report, file_ids::SHARED_VERTICES, &origins)?;
    if let Some(dir) = a.common.plots_dir()? {
        plots(dir, &report, &origins)?;
    }
    if let (Some(out), Some(mesh)) = (&a.fix, fix_mesh) {
        let r = split_t_junctions(&mesh, &cfg.topology());
        write_atomic(out, obj_to_string(&r.mesh).as_bytes())?;
        outln!(
            "fixed: split {} edges at {} T-vertices, retriangulated {} faces ({} forced slivers, \
             {} T-junctions left) -> {}",
            r.split_edges,
            r.inserted,
            r.retriangulated_faces,
            r.forced_slivers,
            r.remaining,
            out.display()
        );
        if !r.mesh.scalars.is_empty() {
            outln!("  note: OBJ has no scalar records; the mesh's scalars are not written");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(name: &str, r: &Report, ids: &file_ids::Origins) -> Result<()> {
    let model = match r.jump_model {
        JumpModel::Gouraud => "Gouraud colour",
        JumpModel::Phong => "Phong (normal interpolation)",
    };
    outln!(
        "shared-vertices {name}: {} shading, jump = {model} I(C) − [(1 − t) I(A) + t I(B)]",
        r.shading
    );
    outln!("  t_vertices         {}", r.t_vertices);
    outln!("  t_edges            {}", r.t_edges);
    outln!("  max |jump|         {:.6}", r.max_abs_jump);
    outln!("  max normal jump    {:.4}°", r.max_normal_jump_deg);
    outln!("  crack_pixels       {}", r.crack_pixels);
    outln!("  double_hit_pixels  {}", r.double_hit_pixels);
    if r.unattributed_pixels > 0 {
        outln!("  unattributed px    {}", r.unattributed_pixels);
    }
    if !r.vertices.is_empty() {
        outln!("  vertex  face    edge           t        jump        normal°   cracks  doubles");
        for v in r.vertices.iter().take(MAX_PRINTED) {
            outln!(
                "  {:<6}  {:<6}  {:<13}  {:<7.4}  {:>+10.6}  {:>8.4}  {:>6}  {:>7}",
                ids.vertex_name(At::Mesh(v.mesh), v.vertex),
                ids.face_name(At::Mesh(v.mesh), v.face),
                ids.edge_name(At::Mesh(v.mesh), v.edge),
                v.t,
                v.jump,
                v.normal_jump_deg,
                v.crack_pixels,
                v.double_hit_pixels
            );
        }
        if r.vertex_records > MAX_PRINTED {
            outln!(
                "  … {} more ({} in the JSON)",
                r.vertex_records - MAX_PRINTED,
                r.vertices.len()
            );
        }
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
    Ok(())
}

fn plots(dir: &Path, r: &Report, ids: &file_ids::Origins) -> Result<()> {
    let mut written = Vec::new();
    for (k, e) in r.edges.iter().take(MAX_PLOTTED_EDGES).enumerate() {
        let px = e.screen_length_px.unwrap_or(1.0);
        let unit = if e.screen_length_px.is_some() {
            "px"
        } else {
            "edge fraction"
        };
        let profile: Vec<(f64, f64)> = e.profile.iter().map(|p| (p[0] * px, p[1])).collect();
        let at_t: Vec<(f64, f64)> = e
            .vertices
            .iter()
            .map(|&i| (r.vertices[i].t * px, r.vertices[i].jump))
            .collect();
        let chart = LineChart {
            title: format!(
                "T-edge {} of face {} (instance {})",
                ids.edge_name(At::Mesh(e.mesh), e.edge),
                ids.face_name(At::Mesh(e.mesh), e.face),
                e.instance
            ),
            x_label: format!(
                "distance from vertex {} ({unit})",
                ids.vertex_name(At::Mesh(e.mesh), e.edge[0])
            ),
            y_label: "jump (luminance)".into(),
            series: vec![
                Series::new("closed form: T side − large face", profile, Mark::Line),
                Series::new("closed form at the T-vertices", at_t, Mark::Points),
                Series::new(
                    "measured in the render",
                    e.measured.iter().map(|p| (p[0] * px, p[1])).collect(),
                    Mark::Points,
                ),
            ],
            vlines: e.vertices.iter().map(|&i| r.vertices[i].t * px).collect(),
            ..LineChart::default()
        };
        written.extend(line_chart(&dir.join(format!("jump-edge-{k:03}")), &chart)?);
    }
    if let Some(d) = &r.coverage_diff {
        // −1 crack, +1 double hit, 0 covered as expected, no data (grey) outside the mesh.
        let values: Vec<f32> = d
            .diff
            .iter()
            .zip(&d.covered)
            .map(|(&v, &c)| if c || v != 0 { v as f32 } else { f32::NAN })
            .collect();
        let path = dir.join("coverage-change.png");
        heatmap_png(&path, d.width, d.height, &values, Some((-1.0, 1.0)))?;
        written.push(path);
    }
    for p in &written {
        note!("wrote {}", p.display());
    }
    Ok(())
}
