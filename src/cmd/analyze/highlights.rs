//! `shadelab analyze highlights INPUT`: the same scene shaded by Gouraud and by Phong, compared
//! on the specular highlight (peak loss, peak shift, half-peak area lost, a per-triangle map of
//! missed highlights), with the closed form 1 − cos^n(2δ) beside the measurement; `--sweep` adds
//! designed spheres over tessellation N and shininess n where the closed form is exact.

use super::mach_bands::bare_view;
use super::parse_direction;
use crate::cmd::choice::{ComponentArg, PlacementArg};
use analyze_highlights::{Component, Config, Input as HlInput, Placement, Report, Sweep, analyze};
use anyhow::{Result, bail};
use glam::Vec3;
use shadelab_report::file_ids::{self, At};
use shadelab_report::output::guard_inputs;
use shadelab_report::plots::{LineChart, Mark, Series, heatmap_png, line_chart};

use std::path::Path;
use std::process::ExitCode;

/// Arguments of `shadelab analyze highlights`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// What is compared (the closed form assumes the specular term alone).
    #[arg(long, value_enum, default_value_t = ComponentArg::Specular)]
    pub component: ComponentArg,
    /// Override every material's specular exponent n.
    #[arg(long, value_name = "N")]
    pub shininess: Option<f32>,
    /// Direction toward the (directional) light for a bare mesh.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction)]
    pub light_from: Option<Vec3>,
    /// Direction from the mesh toward the eye for a bare mesh.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction)]
    pub view_from: Option<Vec3>,
    /// Also run the designed sweep over tessellation N and shininess n (UV spheres, light at
    /// the viewer, orthographic view).
    #[arg(long)]
    pub sweep: bool,
    /// Tessellations N (sphere longitudes, at least 3) of the sweep.
    #[arg(long, value_name = "N,N,...", value_delimiter = ',',
          default_values_t = [8u32, 12, 16, 24, 32, 48, 64, 96, 128])]
    pub sweep_segments: Vec<u32>,
    /// Shininess values n of the sweep.
    #[arg(long, value_name = "n,n,...", value_delimiter = ',',
          default_values_t = [10.0f32, 20.0, 50.0, 100.0, 200.0])]
    pub sweep_shininess: Vec<f32>,
    /// Highlight placement of the sweep.
    #[arg(long, value_enum, default_value_t = PlacementArg::Both)]
    pub placement: PlacementArg,
    /// Image size of the sweep renders (odd, so the highlight centre is a pixel centre).
    #[arg(long, value_name = "PX", default_value_t = 201)]
    pub sweep_size: u32,
}

/// Check the flags into a [`Config`] before any work, naming the bad flag.
fn config(a: &Args) -> Result<Config> {
    let component = match a.component {
        ComponentArg::Specular => Component::Specular,
        ComponentArg::Total => Component::Total,
    };
    if let Some(n) = a.shininess
        && !(n.is_finite() && n > 0.0)
    {
        bail!("--shininess must be a positive finite number, got {n}");
    }
    let sweep = if a.sweep {
        if let Some(&n) = a.sweep_segments.iter().find(|&&n| n < 3) {
            bail!("--sweep-segments: every tessellation N must be at least 3, got {n}");
        }
        if let Some(&n) = a
            .sweep_shininess
            .iter()
            .find(|n| !(n.is_finite() && **n > 0.0))
        {
            bail!("--sweep-shininess: every n must be a positive finite number, got {n}");
        }
        if a.sweep_size.is_multiple_of(2) || !(33..=4095).contains(&a.sweep_size) {
            bail!(
                "--sweep-size must be odd and in [33, 4095] (the highlight centre must fall on \
                 a pixel centre), got {}",
                a.sweep_size
            );
        }
        let placements = match a.placement {
            PlacementArg::EdgeMidpoint => vec![Placement::EdgeMidpoint],
            PlacementArg::Vertex => vec![Placement::Vertex],
            PlacementArg::Both => vec![Placement::EdgeMidpoint, Placement::Vertex],
        };
        Some(Sweep {
            segments: a.sweep_segments.clone(),
            shininess: a.sweep_shininess.clone(),
            placements,
            size: a.sweep_size,
        })
    } else {
        None
    };
    Ok(Config {
        component,
        sweep,
        ..Config::DEFAULT
    })
}

/// Run `shadelab analyze highlights`.
pub fn run(a: Args) -> Result<ExitCode> {
    let cfg = config(&a)?;
    let (name, mut scene, options, origins) = a.common.scene(
        a.common.load()?,
        || Ok(bare_view(a.view_from, a.light_from)),
        &[
            ("--light-from", a.light_from.is_some()),
            ("--view-from", a.view_from.is_some()),
        ],
    )?;
    if let Some(n) = a.shininess {
        for m in &mut scene.materials {
            m.n = n;
        }
    }
    if let Some(j) = &a.common.json {
        guard_inputs(j, &[Path::new(&a.common.input)], false)?;
    }
    let report = analyze(&HlInput { scene, options }, &cfg)?;
    print_summary(&name, &report, &origins)?;
    a.common
        .write_json(&report, file_ids::HIGHLIGHTS, &origins)?;
    if let Some(dir) = a.common.plots_dir()? {
        plots(dir, &report)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Triangles listed in the text summary (most missed first; JSON has them all).
const TRIANGLES_LISTED: usize = 3;

fn print_summary(name: &str, r: &Report, ids: &file_ids::Origins) -> Result<()> {
    let c = &r.comparison;
    outln!(
        "highlights {name}: Gouraud against Phong, {:?} component, {}×{} px",
        r.component,
        r.maps.width,
        r.maps.height
    );
    outln!(
        "  peak: Phong {:.6} at ({:.1}, {:.1}), Gouraud {:.6} at ({:.1}, {:.1})",
        c.phong_peak,
        c.phong_peak_px[0],
        c.phong_peak_px[1],
        c.gouraud_peak,
        c.gouraud_peak_px[0],
        c.gouraud_peak_px[1]
    );
    outln!(
        "  peak_loss {:.6}, peak_shift_px {:.3}, area_lost_fraction {:.4} ({} of Phong's {} \
         half-peak px missing under Gouraud, which has {} such px)",
        r.peak_loss,
        r.peak_shift_px,
        r.area_lost_fraction,
        c.area_lost_px,
        c.area_phong_px,
        c.area_gouraud_px
    );
    if let Some(p) = &c.prediction {
        outln!(
            "  closed form {} at δ = {:.4}°, n = {}: {:.6} ({})",
            p.formula,
            p.delta_deg,
            p.shininess,
            p.predicted_loss,
            if p.exact {
                "exact for this geometry"
            } else {
                "a guide only here: exact needs a directional light, an orthographic view and, \
                 for Phong, the light at the viewer"
            }
        );
    }
    let lost = r.triangles.iter().filter(|t| t.highlight_lost).count();
    outln!(
        "  {} triangles reach 10% of the Phong peak; {lost} lose their half-peak highlight",
        r.triangles.len()
    );
    for t in r.triangles.iter().take(TRIANGLES_LISTED) {
        let opt = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.4}"));
        outln!(
            "    triangle {} ({}): missed {:.4}, predicted {} (Phong max {:.4} / {}, \
             Gouraud max {:.4} / {})",
            t.corners
                .map(|c| ids.vertex_name(At::Instance(t.instance), c))
                .join(" "),
            ids.face_name(At::Instance(t.instance), t.face),
            t.missed,
            opt(t.predicted_missed),
            t.phong_max,
            opt(t.predicted_phong_max),
            t.gouraud_max,
            opt(t.predicted_gouraud_max)
        );
    }
    if !r.sweep.is_empty() {
        outln!("  sweep: placement       N     n   δ°       predicted   measured    rel. error");
        for p in &r.sweep {
            outln!(
                "         {:<13} {:4} {:5} {:8.4} {:11.6} {:11.6} {}",
                match p.placement {
                    Placement::EdgeMidpoint => "edge-midpoint",
                    Placement::Vertex => "vertex",
                },
                p.segments,
                p.shininess,
                p.delta_deg,
                p.predicted_loss,
                p.measured_loss,
                p.relative_error
                    .map_or("-".to_string(), |e| format!("{e:.2e}"))
            );
        }
        match r.sweep_worst_relative_error {
            Some(e) => outln!(
                "  worst relative error where the prediction exceeds {}: {e:.3e}",
                analyze_highlights::sweep::MIN_PREDICTION
            ),
            None => outln!("  no sweep point predicts a loss above 0.02"),
        }
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
    Ok(())
}

fn plots(dir: &Path, r: &Report) -> Result<()> {
    let m = &r.maps;
    let (w, h) = (m.width, m.height);
    let mut written = Vec::new();
    let peak = r.comparison.phong_peak as f32;
    for (file, values, range) in [
        ("highlights_phong.png", &m.phong, Some((0.0, peak))),
        ("highlights_gouraud.png", &m.gouraud, Some((0.0, peak))),
        ("highlights_missed_map.png", &m.missed, None),
    ] {
        let path = dir.join(file);
        heatmap_png(&path, w, h, values, range)?;
        written.push(path);
    }
    // The row through the Phong peak, both models.
    let row = (r.comparison.phong_peak_px[1].floor().max(0.0) as u32).min(h - 1);
    let line = |v: &[f32]| -> Vec<(f64, f64)> {
        (0..w)
            .map(|x| (x as f64 + 0.5, v[(row * w + x) as usize] as f64))
            .collect()
    };
    written.extend(line_chart(
        &dir.join("highlights_peak_row"),
        &LineChart {
            title: format!("Row {row} through the Phong peak"),
            x_label: "pixel".into(),
            y_label: "luminance".into(),
            series: vec![
                Series::new("Phong", line(&m.phong), Mark::Line),
                Series::new("Gouraud", line(&m.gouraud), Mark::Line),
            ],
            ..Default::default()
        },
    )?);
    if !r.sweep.is_empty() {
        let mut ns: Vec<f64> = r.sweep.iter().map(|p| p.shininess).collect();
        ns.sort_by(f64::total_cmp);
        ns.dedup();
        for (placement, stem) in [
            (Placement::EdgeMidpoint, "highlights_sweep_midpoint"),
            (Placement::Vertex, "highlights_sweep_vertex"),
        ] {
            let pts: Vec<_> = r
                .sweep
                .iter()
                .filter(|p| p.placement == placement)
                .collect();
            if pts.is_empty() {
                continue;
            }
            // One line per n for the closed form, and every measurement as one set of dots:
            // the dots should sit on the lines.
            let mut series: Vec<Series> = ns
                .iter()
                .map(|&n| {
                    Series::new(
                        format!("n = {n}: 1 − cos^n(2δ)"),
                        pts.iter()
                            .filter(|p| p.shininess == n)
                            .map(|p| (p.segments as f64, p.predicted_loss))
                            .collect(),
                        Mark::Line,
                    )
                })
                .collect();
            series.push(Series::new(
                "measured",
                pts.iter()
                    .map(|p| (p.segments as f64, p.measured_loss))
                    .collect(),
                Mark::Points,
            ));
            written.extend(line_chart(
                &dir.join(stem),
                &LineChart {
                    title: format!(
                        "Gouraud peak loss, highlight {}",
                        match placement {
                            Placement::EdgeMidpoint => "midway between vertices",
                            Placement::Vertex => "on a vertex",
                        }
                    ),
                    x_label: "tessellation N (sphere longitudes)".into(),
                    y_label: "relative peak loss".into(),
                    series,
                    log_x: true,
                    ..Default::default()
                },
            )?);
        }
    }
    for p in written {
        note!("wrote {}", p.display());
    }
    Ok(())
}
