//! `shadelab analyze normals INPUT`: unrepresentative vertex normals. Spread of the vertex
//! normals against their facets, disagreement and analytic error of the four weightings, and the
//! hidden-geometry detector (see the `analyze_normals` crate docs for the definitions). Plots:
//! histograms of spread and disagreement, the per-weighting error table (Markdown) and bar charts,
//! and Gouraud / flat renders with the flagged vertices marked.

use super::parse_vec3;
use crate::cmd::choice::VertexNormalsArg;
use analyze_normals::{
    Config, Error as NormalsError, Input as NormalsInput, Report, VertexNormals,
};
use anyhow::{Context, Result, bail};
use glam::Vec3;
use shadelab_core::{Mesh, RenderOptions, Scene, Shading, render};
use shadelab_mesh::normals::{self, DEFAULT_WELD_REL_TOL, Weighting};
use shadelab_mesh::triangulate::{Triangulation, triangulate};
use shadelab_report::file_ids::{self, At, MeshOrigin, Origins};
use shadelab_report::images::{Encoding8, to_u8, write_png_rgb8};
use shadelab_report::output::{guard_inputs, write_atomic};
use shadelab_report::plots::{Histogram, bar_chart, histogram};
use shadelab_scene::input::{Input, ViewSpec, scene_for_mesh};
use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

/// Direction toward the eye for a bare mesh's renders: above and in front, so that a strip in
/// the xz plane (the corrugated generator) shows its ridges, not their profile.
const RENDER_VIEW_FROM: Vec3 = Vec3::new(0.4, 0.7, 1.0);

/// A marked vertex counts as visible when its window depth is within this of the nearest depth
/// drawn in the 3×3 pixels around it: about a pixel's worth of depth for the default framing
/// (cosmetic only: it decides which marks are drawn).
const MARK_DEPTH_TOL: f32 = 2e-3;

/// Histogram bins.
const BINS: usize = 40;

/// Arguments of `shadelab analyze normals`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// Vertex normals under test (recomputed ones on the welded mesh).
    #[arg(long, value_name = "W", value_enum, default_value_t = VertexNormalsArg::Given)]
    pub vertex_normals: VertexNormalsArg,
    /// Least facet variation (degrees, in (0, 180]) of a vertex flagged as hiding geometry.
    #[arg(long, value_name = "DEG", default_value_t = analyze_normals::HIDDEN_MIN_FACET_VARIATION_RAD.to_degrees())]
    pub facet_threshold_deg: f64,
    /// Largest ratio of normal variation to facet variation (in [0, 1]) of a flagged vertex.
    #[arg(long, value_name = "R", default_value_t = analyze_normals::HIDDEN_MAX_RATIO)]
    pub ratio: f64,
    /// Weld tolerance relative to the bounding-box diagonal (in [0, 1)).
    #[arg(long, value_name = "T", default_value_t = DEFAULT_WELD_REL_TOL)]
    pub weld_rel_tol: f32,
    /// Triangulate polygons (fan from the first vertex) before measuring.
    #[arg(long)]
    pub triangulate: bool,
    /// List every vertex (normals, errors, variations) in the JSON.
    #[arg(long)]
    pub per_vertex: bool,
    /// Which mesh of a scene file to analyse (index into its meshes).
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub mesh_index: usize,
    /// Flagged vertices printed to stdout (the JSON lists all).
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub list: usize,
    /// Direction from a bare mesh toward the eye for the renders (default 0.4,0.7,1).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub view_from: Option<Vec3>,
    /// Up hint for the renders of a bare mesh.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub up: Option<Vec3>,
}

/// The renders' view of a bare mesh: from `--view-from` (default [`RENDER_VIEW_FROM`]) with
/// `--up` (default +y, or ∓z when looking along y).
fn view_of(view_from: Option<Vec3>, up: Option<Vec3>) -> Result<ViewSpec> {
    let mut v = ViewSpec::DEFAULT;
    v.to_eye = view_from
        .unwrap_or(RENDER_VIEW_FROM)
        .try_normalize()
        .context("--view-from must not be the zero vector")?;
    v.up = match up {
        Some(u) => u,
        None if v.to_eye.cross(Vec3::Y).length() < 1e-3 => -Vec3::Z * v.to_eye.y.signum(),
        None => Vec3::Y,
    };
    if v.up.cross(v.to_eye).length() < 1e-6 * v.up.length() {
        bail!(
            "--up {} is zero or parallel to the view direction {}",
            v.up,
            v.to_eye
        );
    }
    Ok(v)
}

/// The flag that sets a [`Config`] field, for error messages.
fn flag_of(field: &str) -> &'static str {
    match field {
        "min_facet_variation_rad" => "--facet-threshold-deg",
        "max_ratio" => "--ratio",
        "weld_rel_tol" => "--weld-rel-tol",
        _ => "a flag",
    }
}

/// Parse and check the flags into a configuration, before any work.
fn config_of(a: &Args) -> Result<Config> {
    let vertex_normals = match a.vertex_normals {
        VertexNormalsArg::Given => VertexNormals::Given,
        VertexNormalsArg::Uniform => VertexNormals::Recomputed(Weighting::Uniform),
        VertexNormalsArg::Area => VertexNormals::Recomputed(Weighting::Area),
        VertexNormalsArg::Angle => VertexNormals::Recomputed(Weighting::Angle),
        VertexNormalsArg::Max => VertexNormals::Recomputed(Weighting::Max),
    };
    let t = a.facet_threshold_deg;
    if !(t.is_finite() && t > 0.0 && t <= 180.0) {
        bail!("--facet-threshold-deg: expected an angle in (0, 180] degrees, got {t}");
    }
    let cfg = Config {
        vertex_normals,
        min_facet_variation_rad: t.to_radians(),
        max_ratio: a.ratio,
        weld_rel_tol: a.weld_rel_tol,
        per_vertex: a.per_vertex,
    };
    match cfg.validate() {
        Err(NormalsError::Config { field, message }) => bail!("{}: {message}", flag_of(field)),
        Err(e) => Err(e.into()),
        Ok(()) => Ok(cfg),
    }
}

/// Run `shadelab analyze normals`.
pub fn run(a: Args) -> Result<ExitCode> {
    let cfg = config_of(&a)?;
    if let Some(j) = &a.common.json {
        guard_inputs(j, &[Path::new(&a.common.input)], false)?;
    }
    let view = view_of(a.view_from, a.up)?;
    let loaded = a.common.load()?;
    // The one mesh measured, numbered as its file (or generator) has it.
    let origins = {
        let (mut meshes, name_mesh) = super::mesh_origins(&loaded);
        let one = if a.mesh_index < meshes.len() {
            meshes.swap_remove(a.mesh_index)
        } else {
            MeshOrigin::Generated
        };
        Origins::single(one, name_mesh)
    };
    let (input, scene, note) = match loaded {
        Input::Mesh(m) => (
            NormalsInput {
                name: m.name,
                mesh: m.mesh,
                surface: m.surface,
            },
            None,
            m.normals_note,
        ),
        Input::Scene(s) => {
            if a.view_from.is_some() || a.up.is_some() {
                bail!("--view-from and --up apply to a bare mesh; a scene file has its own camera");
            }
            let count = s.scene.meshes.len();
            let Some(mesh) = s.scene.meshes.get(a.mesh_index) else {
                bail!(
                    "--mesh-index {}: the scene {} has {count} mesh(es) (indices 0..{count})",
                    a.mesh_index,
                    a.common.input
                );
            };
            let note = s
                .mesh_sources
                .get(a.mesh_index)
                .map(|src| src.normals_note.clone())
                .unwrap_or_default();
            let name = match s.mesh_sources.get(a.mesh_index) {
                Some(src) => format!("{} ({})", a.common.input, src.path.display()),
                None => format!("{} mesh {}", a.common.input, a.mesh_index),
            };
            (
                NormalsInput {
                    name,
                    mesh: mesh.clone(),
                    surface: None,
                },
                Some((s.scene, s.options)),
                note,
            )
        }
    };
    let mut input = input;
    if a.triangulate {
        input.mesh = triangulate(&input.mesh, Triangulation::Fan).mesh;
        input.name = format!("{} (fan-triangulated)", input.name);
    }
    let mut report = analyze_normals::analyze(&input, &cfg)
        .with_context(|| format!("analysing the normals of {}", input.name))?;
    // The mesh's own normals are not the file's when the loader computed them.
    if report.vertex_normals == VertexNormals::Given.name() {
        if note.starts_with("no normals") {
            report.vertex_normals = "computed by the loader (the file has no vn): area-weighted";
        } else if note.contains("except") {
            report.vertex_normals =
                "given where the file has vn, computed (area-weighted) elsewhere";
        }
    }
    // Standard error when the JSON goes to standard output.
    out!("{}", summary(&report, a.list, &origins));
    a.common.write_json(&report, file_ids::NORMALS, &origins)?;
    if let Some(dir) = a.common.plots_dir()? {
        plots(dir, &report)?;
        let (scene, options, mesh_index) = match scene {
            Some((mut s, options)) => {
                s.meshes[a.mesh_index] = render_mesh(&input.mesh, &cfg);
                s.width = a.common.width.unwrap_or(s.width);
                s.height = a.common.height.unwrap_or(s.height);
                (s, options, a.mesh_index)
            }
            None => {
                let view = a.common.view(view);
                let scene = scene_for_mesh(render_mesh(&input.mesh, &cfg), &view)
                    .map_err(anyhow::Error::msg)?;
                (scene, view.render_options(), 0)
            }
        };
        let options = RenderOptions {
            threads: a.common.threads,
            ..options
        };
        renders(dir, scene, &options, mesh_index, &report)?;
        note!("wrote plots to {}", dir.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// The human summary (stdout).
fn summary(r: &Report, list: usize, ids: &Origins) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "normals of {}: {} vertices ({} welded, {} measured), {} faces; vertex normals: {}",
        r.name, r.vertices, r.welded_vertices, r.measured_vertices, r.faces, r.vertex_normals
    );
    let _ = writeln!(
        t,
        "  hidden geometry: {} vertex(es) flagged ({:.1}% of measured; facet variation F ≥ {:.1}° \
         and normal variation G ≤ {} F); max score F − G = {:.2}°",
        r.flagged_vertices,
        100.0 * r.flagged_fraction,
        deg(r.criteria.min_facet_variation_rad),
        r.criteria.max_ratio,
        deg(r.max_score)
    );
    if r.flagged_vertices > 0 && list > 0 {
        let _ = writeln!(
            t,
            "     vertex   position                          F°       G°   score°"
        );
        for f in r.flagged.iter().take(list) {
            let p = f.position;
            let _ = writeln!(
                t,
                "    {:>7}   ({:9.4}, {:9.4}, {:9.4})   {:6.2}   {:6.2}   {:6.2}",
                ids.vertex_name(At::First, f.index),
                p[0],
                p[1],
                p[2],
                deg(f.facet_variation_rad),
                deg(f.normal_variation_rad),
                deg(f.score)
            );
        }
        if r.flagged.len() > list {
            let _ = writeln!(t, "    … {} more in the JSON", r.flagged.len() - list);
        }
    }
    let line = |t: &mut String, what: &str, s: &analyze_normals::Stat| {
        let _ = writeln!(
            t,
            "  {what}: mean {:.3}°, p95 {:.3}°, max {:.3}°",
            deg(s.mean),
            deg(s.p95),
            deg(s.max)
        );
    };
    line(
        &mut t,
        "spread (vertex normal vs incident facets)",
        &r.spread,
    );
    line(&mut t, "facet variation F", &r.facet_variation);
    line(&mut t, "normal variation G", &r.normal_variation);
    line(
        &mut t,
        "disagreement of the four weightings",
        &r.disagreement,
    );
    t.push_str(&error_table(r));
    for w in &r.warnings {
        let _ = writeln!(t, "  warning: {w}");
    }
    t
}

fn fmt_stat(s: Option<analyze_normals::Stat>, f: impl Fn(analyze_normals::Stat) -> f64) -> String {
    match s {
        Some(s) if s.count > 0 => format!("{:.3e}", f(s)),
        _ => "–".into(),
    }
}

/// The per-weighting table (radians), as Markdown.
fn error_table(r: &Report) -> String {
    let mut t = String::new();
    let what = match &r.surface {
        Some(s) => format!("error against the analytic normal ({s})"),
        None => "no analytic surface: deviation from the given normals only".into(),
    };
    let _ = writeln!(t, "\n{what}, radians:\n");
    let _ = writeln!(
        t,
        "| weighting | error max | error mean | error p95 | vs given max | vs given mean |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|");
    for row in &r.schemes {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} |",
            row.weighting,
            fmt_stat(row.error, |s| s.max),
            fmt_stat(row.error, |s| s.mean),
            fmt_stat(row.error, |s| s.p95),
            fmt_stat(row.vs_given, |s| s.max),
            fmt_stat(row.vs_given, |s| s.mean),
        );
    }
    if r.given_error.is_some() {
        let _ = writeln!(
            t,
            "| given | {} | {} | {} | 0 | 0 |",
            fmt_stat(r.given_error, |s| s.max),
            fmt_stat(r.given_error, |s| s.mean),
            fmt_stat(r.given_error, |s| s.p95),
        );
    }
    if r.analytic_undefined_vertices > 0 {
        let _ = writeln!(
            t,
            "\n{} vertex(es) on a rim or apex (no analytic normal) left out of the errors.",
            r.analytic_undefined_vertices
        );
    }
    t
}

fn plots(dir: &Path, r: &Report) -> Result<()> {
    histogram(
        &dir.join("spread"),
        &Histogram {
            title: format!("{}: spread of vertex normals vs incident facets", r.name),
            x_label: "max angle to an incident facet normal (degrees)".into(),
            values: r.spread_samples.iter().map(|&x| deg(x)).collect(),
            bins: BINS,
        },
    )?;
    histogram(
        &dir.join("disagreement"),
        &Histogram {
            title: format!("{}: disagreement of the four weightings", r.name),
            x_label: "max angle between uniform/area/angle/Max normals (degrees)".into(),
            values: r.disagreement_samples.iter().map(|&x| deg(x)).collect(),
            bins: BINS,
        },
    )?;
    write_atomic(&dir.join("errors.md"), error_table(r).as_bytes())?;
    if r.surface.is_some() {
        for (stem, label, pick) in [
            (
                "errors_max",
                "max",
                (|s: analyze_normals::Stat| s.max) as fn(_) -> f64,
            ),
            ("errors_mean", "mean", |s: analyze_normals::Stat| s.mean),
        ] {
            let items: Vec<(String, f64)> = r
                .schemes
                .iter()
                .map(|row| {
                    (
                        row.weighting.to_string(),
                        row.error.map_or(0.0, |s| deg(pick(s))),
                    )
                })
                .collect();
            bar_chart(
                &dir.join(stem),
                &format!("{}: {label} angle to the analytic normal", r.name),
                &format!("{label} error (degrees)"),
                &items,
            )?;
        }
    }
    Ok(())
}

/// The mesh as the detector saw it: the given normals (area-weighted if none), or the welded mesh
/// with recomputed normals.
fn render_mesh(mesh: &Mesh, cfg: &Config) -> Mesh {
    match cfg.vertex_normals {
        VertexNormals::Given if !mesh.normals.is_empty() => mesh.clone(),
        VertexNormals::Given => {
            let mut m = normals::weld(mesh, cfg.weld_rel_tol).mesh;
            m.normals = normals::vertex_normals(&m, Weighting::Area).normals;
            m
        }
        VertexNormals::Recomputed(w) => {
            let mut m = normals::weld(mesh, cfg.weld_rel_tol).mesh;
            m.normals = normals::vertex_normals(&m, w).normals;
            m
        }
    }
}

/// Gouraud and flat renders with the flagged vertices marked (red discs where visible).
fn renders(
    dir: &Path,
    scene: Scene,
    options: &RenderOptions,
    mesh_index: usize,
    r: &Report,
) -> Result<()> {
    let mut visible = 0;
    for (shading, file) in [
        (Shading::Gouraud, "render_gouraud.png"),
        (Shading::Flat, "render_flat.png"),
    ] {
        let out = render(&scene, &options.with_shading(shading)).context("rendering the mesh")?;
        let fb = &out.fb;
        let (w, h) = (fb.width as i64, fb.height as i64);
        let mut rgb: Vec<u8> = fb
            .color
            .iter()
            .flat_map(|c| c.to_array().map(|x| to_u8(x, Encoding8::Linear)))
            .collect();
        let put = |x: i64, y: i64, c: [u8; 3], rgb: &mut Vec<u8>| {
            if (0..w).contains(&x) && (0..h).contains(&y) {
                let i = 3 * (y * w + x) as usize;
                rgb[i..i + 3].copy_from_slice(&c);
            }
        };
        visible = 0;
        for inst in out.instances.iter().filter(|i| i.mesh == mesh_index) {
            for f in &r.flagged {
                let p = inst
                    .world_from_object
                    .transform_point3(Vec3::from_array(f.position));
                let Some(s) = scene.camera.screen_from_world(p, fb.width, fb.height) else {
                    continue;
                };
                let (px, py) = (s.x.floor() as i64, s.y.floor() as i64);
                let mut nearest = f32::INFINITY;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (x, y) = (px + dx, py + dy);
                        if (0..w).contains(&x) && (0..h).contains(&y) {
                            nearest = nearest.min(fb.depth[(y * w + x) as usize]);
                        }
                    }
                }
                if s.z > nearest + MARK_DEPTH_TOL {
                    continue;
                }
                visible += 1;
                for dy in -4i64..=4 {
                    for dx in -4i64..=4 {
                        let d2 = dx * dx + dy * dy;
                        if d2 <= 9 {
                            put(px + dx, py + dy, [230, 20, 20], &mut rgb);
                        } else if d2 <= 16 {
                            put(px + dx, py + dy, [255, 255, 255], &mut rgb);
                        }
                    }
                }
            }
        }
        write_png_rgb8(&dir.join(file), fb.width, fb.height, &rgb)?;
    }
    if r.flagged_vertices > 0 {
        note!(
            "marked {visible} visible flagged vertex(es) in render_gouraud.png and render_flat.png"
        );
    }
    Ok(())
}
