//! Missed specular highlights (analyze-highlights): the designed sphere scenes whose highlight
//! sits midway between two equator vertices, swept over tessellation N and shininess n, beside
//! the closed form 1 − cos^n(2δ), δ = π/N. Invariant: files go under `highlights/` only.

use super::common::{compare_renders, pruned, vs};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use crate::plots::{self, LineChart, Mark, Series};
use analyze_highlights::sweep::{self, Placement, Sweep};
use analyze_highlights::{Config, Input, analyze};
use anyhow::{Context, Result};
use serde_json::json;
use shadelab_core::RenderOptions;

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "highlights".into(),
        label: "missed highlights".into(),
        run: Box::new(run),
    }
}

/// Odd image side for the designed scenes (the highlight centre is then a pixel centre).
fn odd(size: u32) -> u32 {
    size | 1
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = odd(ctx.settings.size);
    let mut sec = Section::new("highlights", "Missed specular highlights");
    sec.para(
        "The lecture: Gouraud shading 'often appears dull, chalky' and 'lacks accurate \
         specular component: if included, will be averaged over entire polygon'. A linear \
         interpolant never exceeds its brightest vertex, so Gouraud's peak is the specular \
         term at the vertex normal nearest the mirror direction; Phong shading reaches k_s. \
         With the nearest vertex normal δ from the mirror normal, the relative loss is \
         1 − cos^n(2δ) for the Phong (R·V)^n model (docs/model.md §4; exact when the light is \
         at the viewer). The scenes put the highlight midway between two equator vertices of a \
         UV sphere (δ = π/N), specular term only, and sweep N and n.",
    );
    let (n_show, shin_show) = (16u32, 50.0f32);
    let s = sweep::scene(Placement::EdgeMidpoint, n_show, shin_show, size)
        .context("building the designed highlight scene")?;
    let t = ctx.triplet(
        "highlights/sphere",
        &s,
        &format!("uv-sphere-{n_show}, n = {shin_show}, highlight between vertices"),
    )?;
    sec.push(Block::Figures(t.figures.clone()));
    let (flip, maps) = compare_renders(&t.outputs[2].fb, &t.outputs[1].fb)?;
    let heat = "highlights/plots/flip-gouraud-vs-phong.png";
    crate::compare::write_flip_png(&ctx.path(heat), size, size, &maps.flip_ldr)?;
    let segments: Vec<u32> = if ctx.plan.quick {
        vec![8, 16, 32, 64]
    } else {
        vec![8, 12, 16, 24, 32, 48, 64, 96, 128]
    };
    let shininess: Vec<f32> = if ctx.plan.quick {
        vec![20.0, 100.0]
    } else {
        vec![10.0, 20.0, 50.0, 100.0, 200.0]
    };
    let cfg = Config {
        sweep: Some(Sweep {
            segments: segments.clone(),
            shininess: shininess.clone(),
            placements: vec![Placement::EdgeMidpoint],
            size: if ctx.plan.quick { 101 } else { 201 },
        }),
        ..Config::DEFAULT
    };
    let input = Input {
        scene: s.clone(),
        options: RenderOptions::DEFAULT,
    };
    let r = analyze(&input, &cfg).context("highlights analysis")?;
    let mut table = Table::new([
        "scene",
        "peak loss, measured",
        "closed form",
        "rel. diff",
        "peak shift (px)",
        "half-peak area lost",
    ]);
    let pred = r
        .comparison
        .prediction
        .as_ref()
        .map_or(f64::NAN, |p| p.predicted_loss);
    let [m, k, d] = vs(r.peak_loss, pred);
    table.row([
        format!("uv-sphere-{n_show}, n = {shin_show}"),
        m,
        k,
        d,
        num(r.peak_shift_px),
        num(r.area_lost_fraction),
    ]);
    sec.push(Block::Table(table));
    sec.push(Block::Para(format!(
        "FLIP of the Gouraud render against the Phong render: mean {}, max {}.",
        num(flip.flip_ldr.mean),
        num(flip.flip_ldr.max)
    )));
    // The sweep, measured beside the closed form.
    let mut sweep_table = Table::new([
        "N",
        "n",
        "δ (°)",
        "loss, measured",
        "1 − cos^n(2δ)",
        "rel. diff",
    ]);
    for p in &r.sweep {
        let [m, k, d] = vs(p.measured_loss, p.predicted_loss);
        sweep_table.row([
            p.segments.to_string(),
            num(p.shininess),
            num(p.delta_deg),
            m,
            k,
            d,
        ]);
    }
    sec.push(Block::Heading(
        "Sweep over tessellation and shininess".into(),
    ));
    sec.push(Block::Table(sweep_table));
    let mut series = Vec::new();
    for (k, &n) in shininess.iter().enumerate() {
        let pts: Vec<&sweep::SweepPoint> =
            r.sweep.iter().filter(|p| p.shininess as f32 == n).collect();
        // One colour per n: the closed form as a line (named in the legend), the
        // measurements as dots on it.
        series.push(
            Series::new(
                format!("n = {n}"),
                pts.iter()
                    .map(|p| (p.segments as f64, p.predicted_loss))
                    .collect(),
                Mark::Line,
            )
            .with_color(k),
        );
        series.push(
            Series::new(
                "",
                pts.iter()
                    .map(|p| (p.segments as f64, p.measured_loss))
                    .collect(),
                Mark::Points,
            )
            .with_color(k),
        );
    }
    let mut ticks: Vec<f64> = r.sweep.iter().map(|p| p.segments as f64).collect();
    ticks.sort_by(f64::total_cmp);
    ticks.dedup();
    let stem = "highlights/plots/loss-vs-n";
    plots::line_chart(
        &ctx.path(stem),
        &LineChart {
            title: "Gouraud peak loss against tessellation".into(),
            x_label: "segments N (δ = π/N)".into(),
            y_label: "relative loss 1 − G/P".into(),
            series,
            log_x: true,
            log_y: true,
            x_ticks: ticks,
            legend: plots::LegendAt::LowerLeft,
            ..Default::default()
        },
    )?;
    sec.push(Block::Figures(vec![
        Figure::new(
            format!("{stem}.svg"),
            "loss against N: lines the closed form 1 − cos^n(2π/N), dots measured, one colour per n",
        )
        .with_link("PNG", format!("{stem}.png")),
        Figure::new(heat, "FLIP error, Gouraud vs Phong (magma)"),
    ]));
    if let Some(w) = r.sweep_worst_relative_error {
        sec.push(Block::Para(format!(
            "Worst relative difference between measured and closed-form loss over the sweep \
             points predicting more than {}: {}.",
            num(sweep::MIN_PREDICTION),
            num(w)
        )));
    }
    for w in &r.warnings {
        sec.push(Block::Note(w.clone()));
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({
            "shown": { "segments": n_show, "shininess": shin_show },
            "flip_gouraud_vs_phong": { "mean": flip.flip_ldr.mean, "max": flip.flip_ldr.max },
            "report": pruned(&r)?,
        }),
    })
}
