//! `shadelab analyze silhouette INPUT`: the rendered outline against the analytic outline of the
//! generator's surface or a finer `--reference` mesh, with a sweep over N and the N needed for a
//! target deviation.

use super::parse_vec3;
use analyze_silhouette::{Config, Input as SilInput, ReferenceMesh, Report};
use anyhow::{Context, Result, bail};
use glam::Vec3;
use shadelab_report::file_ids::{self, At, Origins};
use shadelab_report::output::guard_inputs;
use shadelab_report::plots::{LineChart, Mark, Series, line_chart};
use shadelab_scene::input::{Input, ViewSpec, scene_for_mesh};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `shadelab analyze silhouette`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: super::Common,
    /// A finer tessellation of the same object (OBJ, same object space) to compare with, instead
    /// of the generator's analytic surface.
    #[arg(long, value_name = "MESH.obj")]
    pub reference: Option<PathBuf>,
    /// Direction from the mesh toward the eye for a bare mesh, e.g. 0,1,0 looks down the y axis.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub view_from: Option<Vec3>,
    /// Up hint for a bare mesh (default: +y, or −z when viewing along y).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3)]
    pub up: Option<Vec3>,
    /// Segment counts N of the sweep (generator families only).
    #[arg(long, value_name = "N,N,...", value_delimiter = ',', default_values_t = [8u32, 16, 32, 64, 128])]
    pub sweep: Vec<u32>,
    /// Skip the sweep over N and the target check (only the input itself is measured).
    #[arg(long)]
    pub no_sweep: bool,
    /// Skip each contour edge's deviation interval from the coverage alone (docs/model.md §4.2,
    /// "From the coverage"), most of the analysis's time on a smooth mesh: the edge records'
    /// `coverage_lo_px` / `coverage_hi_px` are then null and the edge summary has no coverage
    /// fields; every other value is the same. The explorer's live view measures this way.
    #[arg(long)]
    pub no_coverage: bool,
    /// Target deviation ε in pixels: N ≥ π / acos(1 − ε/r) is computed and verified by rendering.
    #[arg(long, value_name = "PX", default_value_t = 0.5)]
    pub target_eps: f64,
}

/// The view of a bare mesh with `--view-from` and `--up` applied (the up default avoids being
/// parallel to the view direction).
pub fn view_with(view_from: Option<Vec3>, up: Option<Vec3>) -> Result<ViewSpec> {
    let mut v = ViewSpec::DEFAULT;
    if let Some(d) = view_from {
        v.to_eye = d
            .try_normalize()
            .context("--view-from must not be the zero vector")?;
    }
    v.up = match up {
        Some(u) => u,
        None if v.to_eye.cross(Vec3::Y).length() < 1e-3 => -Vec3::Z * v.to_eye.y.signum(),
        None => Vec3::Y,
    };
    if v.up.cross(v.to_eye).length() < 1e-6 * v.up.length() {
        bail!(
            "--up {} is zero or parallel to the view direction {}; choose another",
            v.up,
            v.to_eye
        );
    }
    Ok(v)
}

/// Run `shadelab analyze silhouette`.
pub fn run(a: Args) -> Result<ExitCode> {
    if !(a.target_eps.is_finite() && a.target_eps > 0.0) {
        bail!(
            "--target-eps must be a positive number of pixels, got {}",
            a.target_eps
        );
    }
    if let Some(&bad) = a.sweep.iter().find(|&&n| n < 3) {
        bail!("--sweep: every N must be at least 3, got {bad}");
    }
    let loaded = a.common.load()?;
    let (origin_list, name_meshes) = super::mesh_origins(&loaded);
    let (name, scene, surface, mut options) = match loaded {
        Input::Mesh(m) => {
            let view = a.common.view(view_with(a.view_from, a.up)?);
            let scene = scene_for_mesh(m.mesh, &view).map_err(anyhow::Error::msg)?;
            (m.name, scene, m.surface, view.render_options())
        }
        Input::Scene(s) => {
            if a.view_from.is_some() || a.up.is_some() {
                bail!("--view-from and --up apply to a bare mesh; a scene file has its own camera");
            }
            let mut scene = s.scene;
            scene.width = a.common.width.unwrap_or(scene.width);
            scene.height = a.common.height.unwrap_or(scene.height);
            (a.common.input.clone(), scene, None, s.options)
        }
    };
    options.threads = a.common.threads;
    let reference = match &a.reference {
        Some(p) => {
            let loaded = shadelab_mesh::obj::load_obj(p)
                .with_context(|| format!("--reference {}", p.display()))?;
            Some(ReferenceMesh {
                name: p.display().to_string(),
                mesh: loaded.mesh,
            })
        }
        None => None,
    };
    if let Some(j) = &a.common.json {
        let mut inputs: Vec<&Path> = vec![Path::new(&a.common.input)];
        if let Some(r) = &a.reference {
            inputs.push(r);
        }
        guard_inputs(j, &inputs, false)?;
    }
    let config = Config {
        sweep_n: if a.no_sweep {
            Vec::new()
        } else {
            a.sweep.clone()
        },
        target_eps_px: (!a.no_sweep).then_some(a.target_eps),
        coverage: !a.no_coverage,
    };
    let input = SilInput {
        name,
        scene,
        options,
        surface,
        reference,
    };
    let report = analyze_silhouette::analyze(&input, &config)?;
    let origins = Origins::new(
        origin_list,
        &input.scene,
        input.options.max_instances,
        name_meshes,
    );
    print_summary(&report, &origins)?;
    a.common
        .write_json(&report, file_ids::SILHOUETTE, &origins)?;
    if let Some(dir) = a.common.plots_dir()? {
        let written = plots(dir, &report)?;
        note!("wrote {} plot files to {}", written, dir.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Contour edges listed in the text summary (the JSON has every one).
const WORST_EDGES_SHOWN: usize = 5;

fn print_summary(r: &Report, origins: &Origins) -> Result<()> {
    outln!(
        "silhouette of {} against {} ({}×{}, {})",
        r.input,
        r.reference,
        r.width,
        r.height,
        r.projection
    );
    outln!(
        "  max deviation {:.4} px, mean {:.4} px (input→reference max {:.4} mean {:.4}; \
         reference→input max {:.4} mean {:.4})",
        r.max_deviation_px,
        r.mean_deviation_px,
        r.input_to_reference.max_px,
        r.input_to_reference.mean_px,
        r.reference_to_input.max_px,
        r.reference_to_input.mean_px
    );
    match (r.n, r.closed_form_px) {
        (Some(n), Some(cf)) => outln!(
            "  outline radius r = {:.2} px; N = {n}: r(1 − cos(π/N)) = {cf:.4} px",
            r.radius_px
        ),
        _ => outln!("  outline radius r = {:.2} px", r.radius_px),
    }
    if let Some(iou) = r.coverage_iou {
        outln!("  coverage overlap with the reference (IoU) {iou:.4}");
    }
    let t = &r.turning;
    if t.count > 0 {
        out!(
            "  turning angles at {} outline vertices: mean {:.3}°, min {:.3}°, max {:.3}°",
            t.count,
            t.mean_deg,
            t.min_deg,
            t.max_deg
        );
        match t.regular_polygon_deg {
            Some(d) => outln!(" (regular N-gon: {d:.3}°)"),
            None => outln!(),
        }
    }
    if !r.sweep.is_empty() {
        outln!("  sweep:     N   max dev px   r(1−cos(π/N))   mean dev px");
        for s in &r.sweep {
            outln!(
                "         {:5}   {:10.4}   {:13.4}   {:11.4}",
                s.n,
                s.max_deviation_px,
                s.closed_form_px,
                s.mean_deviation_px
            );
        }
    }
    if let Some(es) = &r.edge_summary {
        outln!(
            "  contour edges on the outline: {} ({} off it); largest deviation predicted {:.4} px, \
             measured {:.4} px; {} compared (stretch ≥ {} px and ≥ {:.0} % of the edge): \
             max |measured − predicted| {:.2e} px (bound {:.0e})",
            es.on_outline,
            es.off_outline,
            es.max_predicted_px,
            es.max_measured_px,
            es.compared,
            analyze_silhouette::MIN_STRETCH_PX,
            100.0 * analyze_silhouette::MIN_STRETCH_COVER,
            es.max_abs_difference_px,
            es.bound_px
        );
        if let Some(cs) = &es.coverage {
            outln!(
                "  from the coverage alone (docs/model.md §4.2): {} edges compared, {} with the \
                 prediction in their interval (to {:.0e} px); widest interval {:.4} px, largest \
                 distance outside {:.4} px",
                cs.compared,
                cs.within,
                cs.bound_px,
                cs.max_width_px,
                cs.max_outside_px
            );
        }
        let mut worst: Vec<&analyze_silhouette::EdgeRecord> = r.edges.iter().collect();
        worst.sort_by(|a, b| b.measured_px.total_cmp(&a.measured_px));
        if !worst.is_empty() {
            outln!(
                "    worst edges:  vertices        kind      length px  stretch px  predicted px  \
                 measured px  difference px"
            );
        }
        for e in worst.iter().take(WORST_EDGES_SHOWN) {
            outln!(
                "    {:>12}  {:>14}  {:<8}  {:9.2}  {:10.2}  {:12.5}  {:11.5}  {:13.2e}{}",
                format!("instance {}", e.instance),
                origins.edge_name(At::Instance(e.instance), e.vertices),
                format!("{:?}", e.kind).to_lowercase(),
                e.length_px,
                e.stretch_px,
                e.predicted_px,
                e.measured_px,
                e.difference_px,
                if e.compared { "" } else { " (not compared)" }
            );
        }
    }
    if let Some(t) = &r.target {
        out!(
            "  target ε = {} px: closed form N ≥ π/acos(1 − ε/r) = {}; {} N = {}: {} rendered {:.4} px",
            t.eps_px,
            t.closed_form_n,
            if t.meets_target {
                "recommended"
            } else {
                "NOT MET up to"
            },
            t.n_needed,
            t.at_n.mesh,
            t.at_n.max_deviation_px,
        );
        match &t.at_n_minus_1 {
            Some(b) => outln!(" (N − 1: {} px)", format!("{:.4}", b.max_deviation_px)),
            None => outln!(),
        }
    }
    for w in &r.warnings {
        outln!("  warning: {w}");
    }
    Ok(())
}

fn plots(dir: &Path, r: &Report) -> Result<usize> {
    let mut n = 0;
    if !r.sweep.is_empty() {
        let pts = |f: &dyn Fn(&analyze_silhouette::SweepRow) -> f64| {
            r.sweep
                .iter()
                .map(|s| (s.n as f64, f(s)))
                .collect::<Vec<_>>()
        };
        n += line_chart(
            &dir.join("silhouette_sweep"),
            &LineChart {
                title: format!("Silhouette deviation vs N ({})", r.input),
                x_label: "segments N".into(),
                y_label: "deviation (px)".into(),
                series: vec![
                    Series::new("measured max", pts(&|s| s.max_deviation_px), Mark::Points),
                    Series::new("r(1 − cos(π/N))", pts(&|s| s.closed_form_px), Mark::Line),
                    Series::new("measured mean", pts(&|s| s.mean_deviation_px), Mark::Points),
                ],
                log_x: true,
                log_y: true,
                ..Default::default()
            },
        )?
        .len();
    }
    let [cx, cy] = r.detail.centroid;
    let polar = |x: f64, y: f64| (y - cy).atan2(x - cx).to_degrees().rem_euclid(360.0);
    let dev: Vec<(f64, f64)> = r
        .detail
        .measured
        .iter()
        .map(|p| (polar(p[0], p[1]), p[2]))
        .collect();
    let rdev: Vec<(f64, f64)> = r
        .detail
        .reference
        .iter()
        .map(|p| (polar(p[0], p[1]), p[2]))
        .collect();
    n += line_chart(
        &dir.join("silhouette_deviation"),
        &LineChart {
            title: format!("Distance between outlines ({})", r.input),
            x_label: "polar angle about the outline centre (°, y down)".into(),
            y_label: "distance (px)".into(),
            series: vec![
                Series::new("reference → input", rdev, Mark::Points),
                Series::new("input → reference", dev, Mark::Points),
            ],
            ..Default::default()
        },
    )?
    .len();
    if !r.corners.is_empty() {
        let mut series = vec![Series::new(
            "measured",
            r.corners
                .iter()
                .map(|c| (c.polar_deg, c.turning_deg))
                .collect(),
            Mark::Points,
        )];
        if let Some(d) = r.turning.regular_polygon_deg {
            series.push(Series::new(
                "regular N-gon 360°/N",
                vec![(0.0, d), (360.0, d)],
                Mark::Line,
            ));
        }
        n += line_chart(
            &dir.join("silhouette_turning"),
            &LineChart {
                title: format!("Turning angle at outline vertices ({})", r.input),
                x_label: "polar angle (°)".into(),
                y_label: "turning angle (°)".into(),
                series,
                ..Default::default()
            },
        )?
        .len();
    }
    // An 8× zoom of the 64 px window around the worst input sample: covered pixels grey,
    // reference outline red, input outline green, at their sub-pixel positions.
    const WINDOW: f64 = 64.0;
    const ZOOM: f64 = 8.0;
    let worst = r
        .detail
        .measured
        .iter()
        .max_by(|a, b| a[2].total_cmp(&b[2]))
        .map_or([0.0, 0.0], |p| [p[0], p[1]]);
    let (x0, y0) = (worst[0] - 0.5 * WINDOW, worst[1] - 0.5 * WINDOW);
    let side = (WINDOW * ZOOM) as usize;
    let mut rgb = vec![0u8; side * side * 3];
    let (w, h) = (r.width as i64, r.height as i64);
    for py in 0..side {
        for px in 0..side {
            let (x, y) = (x0 + px as f64 / ZOOM, y0 + py as f64 / ZOOM);
            let (ix, iy) = (x.floor() as i64, y.floor() as i64);
            if (0..w).contains(&ix)
                && (0..h).contains(&iy)
                && r.detail.covered[(iy * w + ix) as usize]
            {
                let i = 3 * (py * side + px);
                rgb[i..i + 3].copy_from_slice(&[70, 70, 70]);
            }
        }
    }
    let mut dot = |x: f64, y: f64, col: [u8; 3]| {
        let (zx, zy) = ((x - x0) * ZOOM, (y - y0) * ZOOM);
        for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            let (px, py) = (zx + dx, zy + dy);
            if px >= 0.0 && py >= 0.0 && (px as usize) < side && (py as usize) < side {
                let i = 3 * (py as usize * side + px as usize);
                rgb[i..i + 3].copy_from_slice(&col);
            }
        }
    };
    for p in &r.detail.reference {
        dot(p[0], p[1], [230, 40, 40]);
    }
    for p in &r.detail.measured {
        dot(p[0], p[1], [60, 220, 60]);
    }
    shadelab_report::images::write_png_rgb8(
        &dir.join("silhouette_outline_zoom.png"),
        side as u32,
        side as u32,
        &rgb,
    )?;
    Ok(n + 1)
}
