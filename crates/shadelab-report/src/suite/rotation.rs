//! Rotation dependence (analyze-rotation): the saddle square with vertex values (0, 1, 0, 1)
//! turned about the view axis, drawn by the scanline walk and as two triangles (both
//! diagonals). Invariant: files go under `rotation/` only.

use super::common::{pruned, scene_with, view_for};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use crate::plots::{self, LineChart, Mark, Series};
use analyze_rotation::{Config, Input, analyze};
use anyhow::{Context, Result};
use glam::Vec3;
use serde_json::json;
use shadelab_core::PolygonMode;
use shadelab_core::RenderOptions;

/// The generator shown.
const MESH: &str = "saddle-quad";

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "rotation".into(),
        label: "rotation dependence".into(),
        run: Box::new(run),
    }
}

fn value_at(values: &[f64], angles: &[f64], deg: f64) -> f64 {
    angles
        .iter()
        .position(|a| (a - deg).abs() < 1e-9)
        .and_then(|i| values.get(i).copied())
        .unwrap_or(f64::NAN)
}

/// Frames of the fine sampling for the plot (every 2° over the full turn).
const FINE_FRAMES: usize = 180;

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new("rotation", "Orientation dependence (temporal aliasing)");
    sec.para(
        "The lecture: interpolated shading is 'scanline/orientation dependent' and 'creates \
         temporal aliasing when used to render animation frames'. Interpolating along edges \
         and then along scanlines gives a polygon with more than three vertices a value at a \
         fixed point that changes as the polygon turns on screen. For the square with vertex \
         values (0, 1, 0, 1) the scanline value at the centre is 0.5 at 0° and 0 or 1 at 45°; \
         triangles are invariant under rotation, but the two diagonal splits give 0 and 1 \
         (docs/model.md §4). The analyzer turns the camera about its view axis in 15° steps \
         and follows the centre.",
    );
    let g = shadelab_mesh::generate::generate(MESH)?;
    let v = view_for(MESH, size);
    let scene = scene_with(&g.mesh, &v)?;
    let t = ctx.triplet("rotation/square", &scene, &format!("{MESH} (lit)"))?;
    let mut figs = t.figures.clone();
    // The interpolated scalar by the scanline walk at 0° and 45°.
    for deg in [0.0f32, 45.0] {
        let a = deg.to_radians();
        let mut vr = v;
        vr.up = Vec3::new(-a.sin(), a.cos(), 0.0);
        let s = scene_with(&g.mesh, &vr)?;
        let scanline = RenderOptions {
            polygon_mode: PolygonMode::Scanline,
            ..vr.render_options()
        };
        let out = ctx.render(&s, &scanline)?;
        let rel = format!("rotation/scanline-scalar-{deg}deg.png");
        plots::heatmap_png(
            &ctx.path(&rel),
            size,
            size,
            &out.fb.scalar,
            Some((0.0, 1.0)),
        )?;
        figs.push(Figure::new(
            rel,
            format!("scanline-interpolated scalar, turned {deg}° (viridis 0 to 1)"),
        ));
    }
    sec.push(Block::Figures(figs));
    let r = analyze(
        &Input {
            name: MESH.into(),
            scene,
            options: v.render_options(),
            points: None,
        },
        &Config::DEFAULT,
    )
    .context("rotation analysis")?;
    let mut table = Table::new([
        "mode",
        "centre at 0°",
        "closed form",
        "centre at 45°",
        "closed form",
        "range over the turn",
        "largest frame-to-frame change",
    ]);
    let closed = |mode: &str| -> (&'static str, &'static str) {
        match mode {
            "scanline" => ("0.5", "0 or 1"),
            "triangulated_v0v2" => ("0", "0"),
            _ => ("1", "1"),
        }
    };
    let centre = r.points.first();
    for (i, m) in r.modes.iter().enumerate() {
        let (c0, c45) = closed(m.mode);
        let (v0, v45) = centre
            .and_then(|p| p.tracks.get(i))
            .map(|tr| {
                (
                    value_at(&tr.values, &r.angles_deg, 0.0),
                    value_at(&tr.values, &r.angles_deg, 45.0),
                )
            })
            .unwrap_or((f64::NAN, f64::NAN));
        table.row([
            m.mode.to_string(),
            num(v0),
            c0.to_string(),
            num(v45),
            c45.to_string(),
            num(m.max_range),
            num(m.max_flicker),
        ]);
    }
    sec.push(Block::Table(table));
    sec.push(Block::Para(format!(
        "Largest disagreement between the two diagonal splits: {} (closed form 1).",
        num(r.split_disagreement)
    )));
    if let Some(p) = centre {
        let stem = "rotation/plots/centre-value-vs-angle";
        // The same turn sampled every 2° for the curves (the frames above are 15° apart,
        // too coarse to show the shape between them); the frames as dots on them.
        let fine = analyze(
            &Input {
                name: MESH.into(),
                scene: scene_with(&g.mesh, &v)?,
                options: v.render_options(),
                points: None,
            },
            &Config {
                angles: FINE_FRAMES,
                ..Config::DEFAULT
            },
        )
        .context("rotation analysis, fine sampling")?;
        let mut series = Vec::new();
        if let Some(fp) = fine.points.first() {
            for (i, (m, tr)) in fine.modes.iter().zip(&fp.tracks).enumerate() {
                series.push(
                    Series::new(
                        m.mode,
                        fine.angles_deg
                            .iter()
                            .copied()
                            .zip(tr.values.iter().copied())
                            .collect(),
                        Mark::Line,
                    )
                    .with_color(i),
                );
            }
        }
        for (i, tr) in p.tracks.iter().enumerate() {
            series.push(
                Series::new(
                    "",
                    r.angles_deg
                        .iter()
                        .copied()
                        .zip(tr.values.iter().copied())
                        .collect(),
                    Mark::Points,
                )
                .with_color(i),
            );
        }
        plots::line_chart(
            &ctx.path(stem),
            &LineChart {
                title: "value at the square's centre as it turns".into(),
                x_label: "rotation (°)".into(),
                y_label: "interpolated value".into(),
                series,
                // Room above the values (0 to 1) for the legend, so that it covers no curve.
                y_range: Some((-0.08, 1.4)),
                ..Default::default()
            },
        )?;
        sec.push(Block::Figures(vec![
            Figure::new(
                format!("{stem}.svg"),
                "centre value as the square turns: lines every 2°, dots the 15° frames",
            )
            .with_link("PNG", format!("{stem}.png")),
        ]));
    }
    for w in &r.warnings {
        sec.push(Block::Note(w.clone()));
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({ "mesh": MESH, "report": pruned(&r)? }),
    })
}
