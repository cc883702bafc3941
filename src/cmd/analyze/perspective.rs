//! `shadelab analyze perspective INPUT`: affine against perspective-correct interpolation (Gouraud
//! intensity, Phong normal and lighting, an object-space attribute), per pixel and per triangle
//! depth ratio ρ beside (√ρ − 1)/(√ρ + 1). INPUT may also be `receding-quad-RHO` (or
//! `receding-quad-RHO-ortho`): the closed form's fixture, a quad receding from depth 1 to RHO.

use super::parse_vec3;
use super::silhouette::view_with;
use analyze_perspective::{Config, Input as PInput, QuadView, Report, receding_quad};
use anyhow::{Context, Result, bail};
use glam::Vec3;
use shadelab_core::RenderOptions;
use shadelab_report::file_ids::{self, MeshOrigin, Origins};
use shadelab_report::output::guard_inputs;
use shadelab_report::plots::{LineChart, Mark, Series, heatmap_png, line_chart};

use std::path::Path;
use std::process::ExitCode;

/// Arguments of `shadelab analyze perspective`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// Direction from the mesh toward the eye for a bare mesh, e.g. 0,1,1.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub view_from: Option<Vec3>,
    /// Up hint for a bare mesh.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub up: Option<Vec3>,
}

/// Parse `receding-quad-RHO[-ortho]`.
fn parse_fixture(s: &str) -> Option<Result<(f32, QuadView)>> {
    let rest = s.strip_prefix("receding-quad-")?;
    let (num, view) = match rest.strip_suffix("-ortho") {
        Some(n) => (n, QuadView::Orthographic),
        None => (rest, QuadView::Perspective),
    };
    Some(match num.parse::<f32>() {
        Ok(r) if r.is_finite() && r >= 1.0 => Ok((r, view)),
        _ => Err(anyhow::anyhow!(
            "'{s}': the depth ratio after receding-quad- must be a number ≥ 1 (e.g. \
             receding-quad-4 or receding-quad-4-ortho), got {num:?}"
        )),
    })
}

/// Run `shadelab analyze perspective`.
pub fn run(a: Args) -> Result<ExitCode> {
    let (name, scene, mut options, origins) = match parse_fixture(&a.common.input) {
        Some(fx) => {
            let (rho, view) = fx?;
            if a.view_from.is_some() || a.up.is_some() || a.common.fovy_deg.is_some() {
                bail!(
                    "the receding-quad fixture has its own camera: drop --view-from, --up and --fovy-deg"
                );
            }
            let (w, h) = (
                a.common.width.unwrap_or(512),
                a.common.height.unwrap_or(512),
            );
            if w == 0 || h == 0 {
                bail!("--width and --height must be at least 1");
            }
            let scene = receding_quad(rho, view, w, h).map_err(anyhow::Error::msg)?;
            let origins = Origins::single(MeshOrigin::Generated, false);
            (
                a.common.input.clone(),
                scene,
                RenderOptions::DEFAULT,
                origins,
            )
        }
        None => a.common.scene(
            a.common.load()?,
            || view_with(a.view_from, a.up),
            &[
                ("--view-from", a.view_from.is_some()),
                ("--up", a.up.is_some()),
            ],
        )?,
    };
    if a.common.threads == 0 {
        bail!("--threads must be at least 1");
    }
    options.threads = a.common.threads;
    if let Some(j) = &a.common.json {
        guard_inputs(j, &[Path::new(&a.common.input)], false)?;
    }
    let input = PInput {
        name,
        scene,
        options,
    };
    let report =
        analyze_perspective::analyze(&input, &Config::DEFAULT).context("perspective analysis")?;
    print_summary(&report)?;
    a.common
        .write_json(&report, file_ids::PERSPECTIVE, &origins)?;
    if let Some(dir) = a.common.plots_dir()? {
        let n = plots(dir, &report)?;
        note!("wrote {n} plot files to {}", dir.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(r: &Report) -> Result<()> {
    outln!(
        "perspective distortion of {} ({}×{}, {})",
        r.input,
        r.width,
        r.height,
        r.projection
    );
    outln!("  attribute: {}", r.attribute);
    outln!(
        "  attribute |affine − perspective|: max {:.5}, mean {:.5} over {} pixels",
        r.max_error,
        r.mean_error,
        r.attribute_map.pixels
    );
    outln!(
        "  depth ratio: max ρ = {:.4}, closed form (√ρ − 1)/(√ρ + 1) = {:.5}; worst normalised \
         triangle error {:.5}; {} of {} triangles above the closed form",
        r.max_rho,
        r.closed_form_at_max_rho,
        r.max_normalized_error,
        r.bound_violations,
        r.triangles_total
    );
    outln!(
        "  Gouraud intensity: max {:.5}, mean {:.6}; Phong lighting: max {:.5}, mean {:.6}; Phong \
         normal: max {:.4}°, mean {:.5}°",
        r.gouraud_intensity.max,
        r.gouraud_intensity.mean,
        r.phong_lighting.max,
        r.phong_lighting.mean,
        r.phong_normal_deg.max,
        r.phong_normal_deg.mean
    );
    if !r.by_rho.is_empty() {
        outln!("  ρ bin            triangles   max error/range   closed form at top");
        for b in &r.by_rho {
            outln!(
                "  {:7.3}–{:<7.3}  {:9}   {:15.5}   {:18.5}",
                b.rho_lo,
                b.rho_hi,
                b.triangles,
                b.max_normalized_error,
                b.closed_form_hi
            );
        }
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
    Ok(())
}

fn plots(dir: &Path, r: &Report) -> Result<usize> {
    let mut n = 0;
    for (stem, map) in [
        ("perspective_attribute_error", &r.maps.attribute),
        ("perspective_gouraud_error", &r.maps.gouraud),
        ("perspective_phong_error", &r.maps.phong),
        ("perspective_normal_error_deg", &r.maps.normal_deg),
    ] {
        let (lo, hi) = heatmap_png(
            &dir.join(format!("{stem}.png")),
            r.width,
            r.height,
            map,
            None,
        )?;
        note!("  {stem}.png: colour scale {lo:.3e} (dark) to {hi:.3e} (yellow)");
        n += 1;
    }
    let scatter: Vec<(f64, f64)> = r
        .triangles
        .iter()
        .map(|t| (t.rho, t.normalized_error))
        .collect();
    let top = r.max_rho.max(1.0 + 1e-6);
    let curve: Vec<(f64, f64)> = (0..=100)
        .map(|k| {
            let rho = top.powf(k as f64 / 100.0);
            (rho, analyze_perspective::closed_form(rho))
        })
        .collect();
    n += line_chart(
        &dir.join("perspective_error_vs_rho"),
        &LineChart {
            title: format!(
                "Affine interpolation error against depth ratio ({})",
                r.input
            ),
            x_label: "depth ratio ρ = max w / min w".into(),
            y_label: "max error / attribute range".into(),
            series: vec![
                Series::new("(√ρ − 1)/(√ρ + 1)", curve, Mark::Line),
                Series::new("triangles", scatter, Mark::Points),
            ],
            ..Default::default()
        },
    )?
    .len();
    Ok(n)
}
