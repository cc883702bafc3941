//! Polygonal silhouettes (analyze-silhouette): a UV sphere seen along its axis, whose outline
//! is the regular N-gon of the equator, against the true circle; swept over N beside
//! r(1 − cos(π/N)). Invariant: files go under `silhouette/` only.

use super::common::{pruned, scene_with, view_for, vs};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use crate::plots::{self, LineChart, Mark, Series};
use analyze_silhouette::{Config, Input, analyze, closed_form};
use anyhow::{Context, Result};
use glam::Vec3;
use serde_json::json;

/// The generator shown.
const MESH: &str = "uv-sphere-16x8";

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "silhouette".into(),
        label: "polygonal silhouette".into(),
        run: Box::new(run),
    }
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new("silhouette", "Polygonal silhouettes");
    sec.para(
        "The lecture's first problem with interpolated shading: the silhouette stays \
         polygonal whatever the shading, because shading changes colours, not coverage. A \
         regular N-gon inscribed in a circle of projected radius r pixels lies at most \
         r(1 − cos(π/N)) inside it, so ε pixels need N ≥ π / acos(1 − ε/r) (docs/model.md §4). \
         The sphere is seen along its axis, so its outline is the equator's N-gon; the \
         analyzer locates the rendered outline to sub-pixel precision and measures its \
         distance to the true circle both ways.",
    );
    let g = shadelab_mesh::generate::generate(MESH)?;
    let mut v = view_for(MESH, size);
    v.to_eye = Vec3::Y;
    v.up = Vec3::Z;
    v.to_light = Vec3::new(-0.4, 0.768, 0.5);
    let scene = scene_with(&g.mesh, &v)?;
    let t = ctx.triplet(
        "silhouette/sphere",
        &scene,
        &format!("{MESH} from the pole"),
    )?;
    sec.push(Block::Figures(t.figures.clone()));
    let sweep_n = if ctx.plan.quick {
        vec![8, 16, 32, 64]
    } else {
        vec![6, 8, 12, 16, 24, 32, 48, 64, 96, 128]
    };
    let cfg = Config {
        sweep_n,
        target_eps_px: Some(0.5),
        coverage: true,
    };
    let r = analyze(
        &Input {
            name: MESH.into(),
            scene,
            options: v.render_options(),
            surface: g.surface,
            reference: None,
        },
        &cfg,
    )
    .context("silhouette analysis")?;
    let mut table = Table::new([
        "mesh",
        "max deviation (px), measured",
        "r(1 − cos(π/N))",
        "rel. diff",
        "mean deviation (px)",
    ]);
    let cf = r.closed_form_px.unwrap_or(f64::NAN);
    let [m, k, d] = vs(r.max_deviation_px, cf);
    table.row([MESH.to_string(), m, k, d, num(r.mean_deviation_px)]);
    for row in &r.sweep {
        let [m, k, d] = vs(row.max_deviation_px, row.closed_form_px);
        table.row([row.mesh.clone(), m, k, d, num(row.mean_deviation_px)]);
    }
    sec.push(Block::Para(format!(
        "Projected radius r = {} px ({}×{} image).",
        num(r.radius_px),
        r.width,
        r.height
    )));
    sec.push(Block::Table(table));
    if let Some(tc) = &r.target {
        let verdict = if tc.meets_target && tc.n_needed == tc.closed_form_n {
            "which meets it when rendered".to_string()
        } else if tc.meets_target {
            format!(
                "and N = {} is the smallest above it that meets it when rendered",
                tc.n_needed
            )
        } else {
            format!("but no N up to {} met it when rendered", tc.n_needed)
        };
        sec.push(Block::Para(format!(
            "For ε = {} px the closed form asks N ≥ {}, {verdict}: rendered at N = {} the \
             deviation is {} px ({}){}.",
            num(tc.eps_px),
            tc.closed_form_n,
            tc.at_n.n,
            num(tc.at_n.max_deviation_px),
            if tc.meets_target {
                "within ε"
            } else {
                "above ε"
            },
            tc.at_n_minus_1
                .as_ref()
                .map(|m| format!("; at N = {} it is {} px", m.n, num(m.max_deviation_px)))
                .unwrap_or_default()
        )));
    }
    if let Some(es) = &r.edge_summary {
        let cs = coverage_of(es)?;
        sec.push(Block::Para(format!(
            "Per contour edge (docs/model.md §4.2, \"Per edge\"): each edge's deviation is \
             predicted from the projected edge and the analytic outline alone, and measured on \
             the edge's stretch of the rendered outline. From the pole the {} equator chords are \
             the outline; the {} compared (stretch at least {} px and {} % of the edge) agree \
             with their predictions within {} px (largest |difference| {} px), each being the \
             sagitta r(1 − cos(π/N)) = {} px. Read from the coverage alone (\"From the \
             coverage\": the lines consistent with the edge's cracks, closed by its neighbours' \
             lines), the deviation lies in an interval: {} edges are compared that way, {} with \
             the prediction inside (to {} px), widest interval {} px, largest distance outside \
             {} px.",
            es.on_outline,
            es.compared,
            num(analyze_silhouette::MIN_STRETCH_PX),
            (100.0 * analyze_silhouette::MIN_STRETCH_COVER).round(),
            num(es.bound_px),
            num(es.max_abs_difference_px),
            num(cf),
            cs.compared,
            cs.within,
            num(cs.bound_px),
            num(cs.max_width_px),
            num(cs.max_outside_px),
        )));
    }
    edge_table(&mut sec, &g, &v)?;
    let stem = "silhouette/plots/deviation-vs-n";
    let dense: Vec<(f64, f64)> = (3..=r.sweep.iter().map(|s| s.n).max().unwrap_or(64))
        .map(|n| (n as f64, closed_form(r.radius_px, n)))
        .collect();
    plots::line_chart(
        &ctx.path(stem),
        &LineChart {
            title: "silhouette deviation against N".into(),
            x_label: "segments N".into(),
            y_label: "max deviation (px)".into(),
            // The closed form first, so that the measured dots are drawn over its line.
            series: vec![
                Series::new("r(1 − cos(π/N))", dense, Mark::Line).with_color(1),
                Series::new(
                    "measured (dots)",
                    r.sweep
                        .iter()
                        .map(|s| (s.n as f64, s.max_deviation_px))
                        .collect(),
                    Mark::Points,
                )
                .with_color(0),
            ],
            log_x: true,
            log_y: true,
            x_ticks: {
                // The closed-form curve starts at N = 3.
                let mut t: Vec<f64> = std::iter::once(3.0)
                    .chain(r.sweep.iter().map(|s| s.n as f64))
                    .collect();
                t.sort_by(f64::total_cmp);
                t.dedup();
                t
            },
            ..Default::default()
        },
    )?;
    let mut figs = vec![
        Figure::new(
            format!("{stem}.svg"),
            "measured deviation and the closed form",
        )
        .with_link("PNG", format!("{stem}.png")),
    ];
    if !r.detail.measured.is_empty() {
        let stem = "silhouette/plots/deviation-around-outline";
        let c = r.detail.centroid;
        let mut pts: Vec<(f64, f64)> = r
            .detail
            .measured
            .iter()
            .map(|p| {
                let a = (p[1] - c[1]).atan2(p[0] - c[0]).to_degrees();
                (if a < 0.0 { a + 360.0 } else { a }, p[2])
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        plots::line_chart(
            &ctx.path(stem),
            &LineChart {
                title: format!("{MESH}: distance of the rendered outline to the circle"),
                x_label: "polar angle (°)".into(),
                y_label: "distance (px)".into(),
                series: vec![Series::new("rendered outline", pts, Mark::Line)],
                ..Default::default()
            },
        )?;
        figs.push(
            Figure::new(format!("{stem}.svg"), "deviation around the outline")
                .with_link("PNG", format!("{stem}.png")),
        );
    }
    sec.push(Block::Figures(figs));
    for w in &r.warnings {
        sec.push(Block::Note(w.clone()));
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({ "mesh": MESH, "report": pruned(&r)? }),
    })
}

/// Rows of the per-edge table (the worst by measured deviation).
const EDGE_ROWS: usize = 12;

/// The per-edge table for the sphere seen obliquely, where the outline edges differ.
fn edge_table(
    sec: &mut Section,
    g: &shadelab_mesh::generate::Generated,
    pole: &shadelab_scene::input::ViewSpec,
) -> Result<()> {
    let mut v = *pole;
    v.to_eye = Vec3::new(1.0, 2.0, 3.0).normalize();
    v.up = Vec3::Y;
    let r = analyze(
        &Input {
            name: MESH.into(),
            scene: scene_with(&g.mesh, &v)?,
            options: v.render_options(),
            surface: g.surface,
            reference: None,
        },
        &Config::single(),
    )
    .context("silhouette analysis, oblique view")?;
    let Some(es) = &r.edge_summary else {
        return Ok(());
    };
    let cs = coverage_of(es)?;
    sec.push(Block::Para(format!(
        "Seen from (1, 2, 3), the outline runs along {} contour edges ({} other contour edges \
         are hidden or inside the coverage). Where an edge's stretch is its whole length the \
         measured deviation is the predicted one; where the raster shows only part of it (\
         another edge takes over within a pixel) the measured is the part's. {} edges are \
         compared, largest |difference| {} px. \"at cracks\" is the distance at the crack \
         points alone (where the coverage ends, about a pixel apart), and \"cracks (on its \
         faces)\" counts the cracks attributed to the edge and those whose covered pixel shows \
         one of its own faces (primitive ids). \"coverage\" is the interval of the deviation \
         over the lines consistent with the edge's cracks read from the coverage and the \
         primitive ids alone (docs/model.md §4.2, \"From the coverage\"), with its crack count; \
         * marks an interval closed at both ends by the neighbours' lines. Seen this way the \
         outline's short, zig-zagging edges seldom close: {} edges are compared, {} with the \
         prediction inside. The {} largest measured:",
        es.on_outline,
        es.off_outline,
        es.compared,
        num(es.max_abs_difference_px),
        cs.compared,
        cs.within,
        EDGE_ROWS.min(r.edges.len()),
    )));
    let mut et = Table::new([
        "edge (vertices)",
        "length (px)",
        "stretch (px)",
        "cracks (on its faces)",
        "predicted (px)",
        "measured (px)",
        "difference (px)",
        "at cracks (px)",
        "coverage (px)",
    ]);
    let mut rows: Vec<&analyze_silhouette::EdgeRecord> = r.edges.iter().collect();
    rows.sort_by(|a, b| {
        b.measured_px
            .total_cmp(&a.measured_px)
            .then(a.vertices.cmp(&b.vertices))
    });
    for e in rows.into_iter().take(EDGE_ROWS) {
        et.row([
            format!("{}–{}", e.vertices[0], e.vertices[1]),
            num(e.length_px),
            num(e.stretch_px),
            format!("{} ({})", e.cracks, e.cracks_on_faces),
            num(e.predicted_px),
            num(e.measured_px),
            if e.difference_px == 0.0 {
                "0".into()
            } else {
                format!("{:.2e}", e.difference_px)
            },
            num(e.at_cracks_px),
            match (e.coverage_lo_px, e.coverage_hi_px) {
                (Some(lo), Some(hi)) => format!(
                    "[{}, {}]{} ({})",
                    num(lo),
                    num(hi),
                    if e.coverage_closed { "*" } else { "" },
                    e.coverage_cracks
                ),
                _ => format!("— ({})", e.coverage_cracks),
            },
        ]);
    }
    sec.push(Block::Table(et));
    Ok(())
}

/// The coverage part of an edge summary (the section's analyses search the intervals).
fn coverage_of(
    es: &analyze_silhouette::EdgeSummary,
) -> Result<analyze_silhouette::CoverageSummary> {
    es.coverage
        .context("the silhouette analysis ran without its coverage intervals")
}
