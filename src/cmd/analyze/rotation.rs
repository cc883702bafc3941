//! `shadelab analyze rotation INPUT`: values at fixed object points as the mesh turns about the
//! view axis through K angles, drawn by the scanline walk and triangulated along both diagonals.

use super::parse_vec3;
use super::silhouette::view_with;
use crate::cmd::choice::QuantityArg;
use analyze_rotation::{Config, Input as RInput, Quantity, Report};
use anyhow::{Context, Result, bail};
use glam::Vec3;
use shadelab_report::file_ids::{self, At};
use shadelab_report::output::guard_inputs;
use shadelab_report::plots::{LineChart, Mark, Series, line_chart};

use std::path::Path;
use std::process::ExitCode;

/// Plots are drawn for at most this many points.
const MAX_PLOTTED_POINTS: usize = 6;

/// Arguments of `shadelab analyze rotation`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// Number of frames K (angles), at least 2.
    #[arg(long, value_name = "K", default_value_t = 24)]
    pub angles: usize,
    /// Total turn in degrees (frame k at SWEEP·k/K; 360 is a full, cyclic turn).
    #[arg(long, value_name = "DEG", default_value_t = 360.0)]
    pub sweep_deg: f64,
    /// An object-space point to follow (repeatable); default: face centroids.
    #[arg(long = "point", value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub points: Vec<Vec3>,
    /// What to follow.
    #[arg(long, value_enum, default_value_t = QuantityArg::Auto)]
    pub quantity: QuantityArg,
    /// Direction from the mesh toward the eye for a bare mesh (the rotation axis).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub view_from: Option<Vec3>,
    /// Up hint for a bare mesh (the 0° orientation).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub up: Option<Vec3>,
}

/// Run `shadelab analyze rotation`.
pub fn run(a: Args) -> Result<ExitCode> {
    if a.angles < 2 {
        bail!(
            "--angles must be at least 2 (K frames to compare over the turn), got {}",
            a.angles
        );
    }
    if !(a.sweep_deg.is_finite() && a.sweep_deg > 0.0 && a.sweep_deg <= 360.0) {
        bail!("--sweep-deg must be in (0, 360], got {}", a.sweep_deg);
    }
    let quantity = match a.quantity {
        QuantityArg::Auto => Quantity::Auto,
        QuantityArg::Scalar => Quantity::Scalar,
        QuantityArg::Gouraud => Quantity::GouraudLuminance,
    };
    let (name, scene, options, origins) = a.common.scene(
        a.common.load()?,
        || view_with(a.view_from, a.up),
        &[
            ("--view-from", a.view_from.is_some()),
            ("--up", a.up.is_some()),
        ],
    )?;
    if let Some(j) = &a.common.json {
        guard_inputs(j, &[Path::new(&a.common.input)], false)?;
    }
    let input = RInput {
        name,
        scene,
        options,
        points: (!a.points.is_empty()).then(|| a.points.clone()),
    };
    let config = Config {
        angles: a.angles,
        sweep_deg: a.sweep_deg,
        quantity,
    };
    let report = analyze_rotation::analyze(&input, &config).context("rotation analysis")?;
    print_summary(&report, &origins)?;
    a.common.write_json(&report, file_ids::ROTATION, &origins)?;
    if let Some(dir) = a.common.plots_dir()? {
        let n = plots(dir, &report)?;
        note!("wrote {n} plot files to {}", dir.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(r: &Report, ids: &file_ids::Origins) -> Result<()> {
    outln!(
        "rotation dependence of {} ({}×{}, {}), {} frames over {:.0}°",
        r.input,
        r.width,
        r.height,
        r.projection,
        r.angles_deg.len(),
        r.angles_deg.len() as f64 * r.angles_deg.get(1).copied().unwrap_or(0.0)
    );
    outln!(
        "  following {} at {} points; {}",
        r.quantity,
        r.points.len(),
        r.evaluation
    );
    outln!("  mode                 max range   max std   max flicker   (pixel: range, flicker)");
    for m in &r.modes {
        outln!(
            "  {:18}  {:10.5}  {:8.5}  {:12.5}   ({:.5}, {:.5})",
            m.mode,
            m.max_range,
            m.max_std,
            m.max_flicker,
            m.pixel_max_range,
            m.pixel_max_flicker
        );
    }
    outln!(
        "  split disagreement (V0V2 vs V1V3): {:.5}",
        r.split_disagreement
    );
    // Points seen in some frame first: one off its face in every frame tells nothing.
    let seen = |p: &&analyze_rotation::PointReport| p.tracks[0].values.iter().any(|v| !v.is_nan());
    let listed = r
        .points
        .iter()
        .enumerate()
        .filter(|(_, p)| seen(p))
        .chain(r.points.iter().enumerate().filter(|(_, p)| !seen(p)));
    for (i, p) in listed.take(4) {
        let s = &p.tracks[0].values;
        // A frame where the point is off its face on screen (hidden or edge-on) has no value.
        let vals: Vec<String> = s
            .iter()
            .take(8)
            .map(|v| {
                if v.is_nan() {
                    "–".to_string()
                } else {
                    format!("{v:.3}")
                }
            })
            .collect();
        outln!(
            "  point {i} ({:.3}, {:.3}, {:.3}) face {}: scanline values {}{}",
            p.object[0],
            p.object[1],
            p.object[2],
            ids.face_name(At::First, p.face as u32),
            vals.join(" "),
            if s.len() > 8 { " …" } else { "" }
        );
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
    Ok(())
}

fn plots(dir: &Path, r: &Report) -> Result<usize> {
    let mut n = 0;
    for (i, p) in r.points.iter().take(MAX_PLOTTED_POINTS).enumerate() {
        let mut series = Vec::new();
        for (m, t) in r.modes.iter().zip(&p.tracks) {
            let pts = |v: &[f64]| {
                r.angles_deg
                    .iter()
                    .copied()
                    .zip(v.iter().copied())
                    .collect()
            };
            series.push(Series::new(m.mode, pts(&t.values), Mark::LinePoints));
            series.push(Series::new(
                format!("{} (pixel)", m.mode),
                pts(&t.pixel),
                Mark::Points,
            ));
        }
        n += line_chart(
            &dir.join(format!("rotation_point_{i}")),
            &LineChart {
                title: format!(
                    "Value at ({:.2}, {:.2}, {:.2}) against rotation ({})",
                    p.object[0], p.object[1], p.object[2], r.input
                ),
                x_label: "rotation about the view axis (°)".into(),
                y_label: r.quantity.clone(),
                series,
                ..Default::default()
            },
        )?
        .len();
    }
    Ok(n)
}
