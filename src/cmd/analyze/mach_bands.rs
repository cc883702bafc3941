//! `shadelab analyze mach-bands INPUT`: value (C0) and slope (C1) jumps of the shading across
//! every mesh edge, and the bright and dark bands a lateral-inhibition model predicts a viewer
//! sees there at `--ppd` pixels per degree. Plots: a scanline profile (actual against perceived,
//! edges marked) and maps of the jumps and of the bands.

use super::parse_direction;
use crate::cmd::choice::{ShadingArg, SignalArg};
use analyze_mach_bands::{Axis, Config, Inhibition, Input as MbInput, Report, Signal, analyze};
use anyhow::{Result, bail};
use glam::Vec3;
use shadelab_core::Shading;
use shadelab_report::file_ids::{self, At};
use shadelab_report::output::guard_inputs;
use shadelab_report::plots::{LineChart, Mark, Series, heatmap_png, line_chart};
use shadelab_scene::input::ViewSpec;
use std::path::Path;
use std::process::ExitCode;

/// Arguments of `shadelab analyze mach-bands`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// Shading model (default: the scene file's; gouraud for a bare mesh).
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// The value analysed.
    #[arg(long, value_enum, default_value_t = SignalArg::Luminance)]
    pub signal: SignalArg,
    /// Pixels k fitted on each side of an edge (at least 2).
    #[arg(long, value_name = "K", default_value_t = Config::DEFAULT.fit_pixels)]
    pub fit_pixels: usize,
    /// Highest degree of the polynomial fitted on each side (1 = a line, up to 4).
    #[arg(long, value_name = "D", default_value_t = Config::DEFAULT.fit_degree)]
    pub fit_degree: usize,
    /// Viewing distance in pixels per degree of visual angle.
    #[arg(long, value_name = "PPD", default_value_t = Config::DEFAULT.ppd)]
    pub ppd: f64,
    /// Lateral inhibition: standard deviation of the excitatory centre, arcminutes.
    #[arg(long, value_name = "ARCMIN", default_value_t = Inhibition::DEFAULT.center_arcmin)]
    pub center_arcmin: f64,
    /// Lateral inhibition: standard deviation of the inhibitory surround, arcminutes.
    #[arg(long, value_name = "ARCMIN", default_value_t = Inhibition::DEFAULT.surround_arcmin)]
    pub surround_arcmin: f64,
    /// Lateral inhibition: strength of the surround (0 = no bands).
    #[arg(long, value_name = "S", default_value_t = Inhibition::DEFAULT.strength)]
    pub inhibition: f64,
    /// Direction toward the (directional) light for a bare mesh, e.g. 0.17,0,0.98.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction)]
    pub light_from: Option<Vec3>,
    /// Direction from the mesh toward the eye for a bare mesh.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction)]
    pub view_from: Option<Vec3>,
}

/// The default view of a bare mesh, seen from `view_from` (up +y, or ∓z when looking along y)
/// and lit from `light_from`.
pub fn bare_view(view_from: Option<Vec3>, light_from: Option<Vec3>) -> ViewSpec {
    let mut v = ViewSpec::DEFAULT;
    if let Some(d) = view_from {
        v.to_eye = d.normalize();
        if v.to_eye.cross(Vec3::Y).length() < 1e-3 {
            v.up = -Vec3::Z * v.to_eye.y.signum();
        }
    }
    if let Some(l) = light_from {
        v.to_light = l;
    }
    v
}

/// Check the flags into a [`Config`] before any work, naming the bad flag.
fn config(a: &Args) -> Result<Config> {
    let signal = match a.signal {
        SignalArg::Luminance => Signal::Luminance,
        SignalArg::Scalar => Signal::Scalar,
    };
    if a.fit_pixels < 2 {
        bail!(
            "--fit-pixels must be at least 2 (a line needs two pixels), got {}",
            a.fit_pixels
        );
    }
    if !(1..=analyze_mach_bands::fit::MAX_DEGREE).contains(&a.fit_degree) {
        bail!(
            "--fit-degree must be between 1 and {}, got {}",
            analyze_mach_bands::fit::MAX_DEGREE,
            a.fit_degree
        );
    }
    for (flag, v) in [
        ("--ppd", a.ppd),
        ("--center-arcmin", a.center_arcmin),
        ("--surround-arcmin", a.surround_arcmin),
    ] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{flag} must be a positive finite number, got {v}");
        }
    }
    if a.surround_arcmin <= a.center_arcmin {
        bail!(
            "--surround-arcmin ({}) must be larger than --center-arcmin ({})",
            a.surround_arcmin,
            a.center_arcmin
        );
    }
    if !(a.inhibition.is_finite() && a.inhibition >= 0.0) {
        bail!(
            "--inhibition must be a finite number ≥ 0, got {}",
            a.inhibition
        );
    }
    Ok(Config {
        signal,
        fit_pixels: a.fit_pixels,
        fit_degree: a.fit_degree,
        ppd: a.ppd,
        inhibition: Inhibition {
            center_arcmin: a.center_arcmin,
            surround_arcmin: a.surround_arcmin,
            strength: a.inhibition,
        },
        ..Config::DEFAULT
    })
}

/// Run `shadelab analyze mach-bands`.
pub fn run(a: Args) -> Result<ExitCode> {
    let cfg = config(&a)?;
    let shading: Option<Shading> = a.shading.map(Into::into);
    let (name, scene, mut options, origins) = a.common.scene(
        a.common.load()?,
        || {
            Ok(ViewSpec {
                shading: Shading::Gouraud,
                ..bare_view(a.view_from, a.light_from)
            })
        },
        &[
            ("--light-from", a.light_from.is_some()),
            ("--view-from", a.view_from.is_some()),
        ],
    )?;
    if let Some(s) = shading {
        options.shading = s;
    }
    let input_path = Path::new(&a.common.input);
    if let Some(j) = &a.common.json {
        guard_inputs(j, &[input_path], false)?;
    }
    let report = analyze(&MbInput { scene, options }, &cfg)?;
    print_summary(&name, &report, &origins)?;
    a.common
        .write_json(&report, file_ids::MACH_BANDS, &origins)?;
    if let Some(dir) = a.common.plots_dir()? {
        plots(dir, &report)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Edges listed in the text summary (largest |C1| first); JSON has them all.
const EDGES_LISTED: usize = 5;

fn print_summary(name: &str, r: &Report, ids: &file_ids::Origins) -> Result<()> {
    outln!(
        "mach-bands {name}: {} shading, {}×{} px, {:?} signal",
        r.shading,
        r.width,
        r.height,
        r.config.signal
    );
    outln!(
        "  {} mesh edges, {} crossings (k = {} px per side)",
        r.edges.len(),
        r.counts.crossings,
        r.config.fit_pixels
    );
    outln!(
        "  C0 jump: max {:.6}, mean {:.6}; C1 jump: max {:.6}/px, mean {:.6}/px",
        r.c0_jump_max,
        r.c0_jump_mean,
        r.c1_jump_max,
        r.c1_jump_mean
    );
    outln!(
        "  perceived bands at {} ppd (σ {:.2} / {:.2} px): max {:.6} (bright {:.6}, dark {:.6})",
        r.config.ppd,
        r.sigmas_px[0],
        r.sigmas_px[1],
        r.perceived_band_max,
        r.perceived_overshoot_max,
        r.perceived_undershoot_max
    );
    let opt = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.3e}"));
    outln!(
        "  predicted from the mesh, view and model: {} crossings, {} compared (≥ {} px fitted \
         per side): |measured − predicted| C0 max {}, C1 max {}/px, C1 / bound max {}",
        r.predicted_crossings,
        r.compared_crossings,
        analyze_mach_bands::COMPARE_MIN_SIDE_PX,
        opt(r.c0_diff_max),
        opt(r.c1_diff_max),
        opt(r.c1_diff_rel_max)
    );
    let mut worst: Vec<&analyze_mach_bands::EdgeRecord> = r
        .edges
        .iter()
        .filter(|e| e.c1_diff_rel_max.is_some())
        .collect();
    worst.sort_by(|a, b| b.c1_abs_max.total_cmp(&a.c1_abs_max));
    for e in worst.iter().take(EDGES_LISTED) {
        outln!(
            "    edge {}: C1 measured {:.6}/px predicted {}/px (worst difference {}), C0 \
             measured {:.6} predicted {}",
            ids.edge_name(At::Instance(e.instance), e.vertices),
            e.c1_mean,
            opt(e.predicted_c1_mean),
            opt(e.c1_diff_max),
            e.c0_mean,
            opt(e.predicted_c0_mean)
        );
    }
    let c = &r.counts;
    outln!(
        "  primitive changes {}: silhouette {}, internal diagonals {}, occlusion {}, \
         grazing {}, too few pixels {}, off edge {}",
        c.prim_changes,
        c.silhouette,
        c.same_face,
        c.occlusion,
        c.grazing,
        c.short_fit,
        c.off_edge
    );
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
    Ok(())
}

fn plots(dir: &Path, r: &Report) -> Result<()> {
    let p = &r.profile;
    let along = |v: &[f32]| -> Vec<(f64, f64)> {
        v.iter()
            .enumerate()
            .map(|(i, &y)| (i as f64 + 0.5, y as f64))
            .collect()
    };
    let what = match p.axis {
        Axis::Row => "row",
        Axis::Column => "column",
    };
    let mut written = line_chart(
        &dir.join("mach_profile"),
        &LineChart {
            title: format!(
                "Scanline profile, {what} {} ({} shading; grey lines: mesh edges)",
                p.line, r.shading
            ),
            x_label: format!("pixel along the {what}"),
            y_label: "value".into(),
            series: vec![
                Series::new("actual", along(&p.actual), Mark::Line),
                Series::new(
                    format!("perceived ({} ppd)", r.config.ppd),
                    along(&p.perceived),
                    Mark::Line,
                ),
            ],
            vlines: p.edges.iter().map(|e| e.0).collect(),
            ..Default::default()
        },
    )?;
    let (w, h) = (r.width, r.height);
    for (file, values) in [
        ("mach_c0_map.png", &r.maps.c0),
        ("mach_c1_map.png", &r.maps.c1),
    ] {
        let path = dir.join(file);
        heatmap_png(&path, w, h, values, None)?;
        written.push(path);
    }
    let m = r
        .maps
        .band
        .iter()
        .map(|v| v.abs())
        .filter(|v| v.is_finite())
        .fold(0.0f32, f32::max)
        .max(1e-9);
    let path = dir.join("mach_band_map.png");
    heatmap_png(&path, w, h, &r.maps.band, Some((-m, m)))?;
    written.push(path);
    for p in written {
        note!("wrote {}", p.display());
    }
    Ok(())
}
