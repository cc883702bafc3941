//! Mach bands (analyze-mach-bands): a Lambertian cylinder under a directional light, seen side
//! on with an orthographic camera, where every flat-shading jump and every Gouraud slope jump
//! has a closed form. Invariant: files go under `mach-bands/` only.

use super::common::{pruned, scene_with, view_for, vs};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use crate::plots::{self, LineChart, Mark, Series};
use analyze_mach_bands::{Config, Input, Report, analyze};
use anyhow::{Context, Result};
use glam::Vec3;
use serde_json::json;
use shadelab_core::RenderOptions;
use shadelab_core::{Material, Scene, Shading};
use std::f32::consts::TAU;

/// Facets of the cylinder.
const FACETS: u32 = 12;

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "mach-bands".into(),
        label: "Mach bands".into(),
        run: Box::new(run),
    }
}

fn to_light() -> Vec3 {
    Vec3::new(-0.5, 0.0, 0.866_025_4)
}

fn scene(size: u32, shading: Shading) -> Result<(Scene, RenderOptions)> {
    let g = shadelab_mesh::generate::generate(&format!("cylinder-{FACETS}"))?;
    let mut v = view_for("plane", size);
    v.to_eye = Vec3::Z;
    v.to_light = to_light();
    v.material = Material::LAMBERT;
    v.ambient = 0.0;
    v.shading = shading;
    Ok((scene_with(&g.mesh, &v)?, v.render_options()))
}

/// Unit direction of longitude φ (the generator's convention: from +x toward +z).
fn on_circle(phi: f32) -> Vec3 {
    Vec3::new(phi.cos(), 0.0, phi.sin())
}

/// Flat value of face j (facet normal at φ = 2π(j + ½)/N): k_d max(0, n·L).
fn flat_value(j: u32) -> f64 {
    on_circle(TAU * (j as f32 + 0.5) / FACETS as f32)
        .dot(to_light().normalize())
        .max(0.0) as f64
}

/// cos of the angle between the vertex normal at longitude j and the light (negative behind the
/// terminator).
fn vertex_value_signed(j: u32) -> f64 {
    on_circle(TAU * (j % FACETS) as f32 / FACETS as f32).dot(to_light().normalize()) as f64
}

/// |cos| below this: the vertex normal is perpendicular to the light (f32 directions).
const TERMINATOR_COS: f64 = 1e-6;

/// Whether column j faces the viewer (+z) in the section's view.
fn visible(j: u32) -> bool {
    on_circle(TAU * (j % FACETS) as f32 / FACETS as f32).z > 0.0
}

/// Whether every crossing of the side edge at column j in `r` is within the model's reach of
/// the outline (`None` if the edge was not crossed).
fn near_outline(r: &Report, j: u32) -> Option<bool> {
    let mut it = r
        .crossings
        .iter()
        .filter(|c| r.edges[c.edge].vertices == [2 * j, 2 * j + 1])
        .peekable();
    it.peek()?;
    Some(it.all(|c| c.near_outline))
}

fn reported_apart(r: &Report, j: u32) -> &'static str {
    match near_outline(r, j) {
        Some(true) => "within the model's reach of the outline, so it is reported apart",
        Some(false) => "not near the outline, so it counts among the interior edges",
        None => "not crossed by the analyzer",
    }
}

/// Gouraud vertex value at longitude j (vertex normal = the analytic normal): max(0, n·L).
fn vertex_value(j: u32) -> f64 {
    on_circle(TAU * (j % FACETS) as f32 / FACETS as f32)
        .dot(to_light().normalize())
        .max(0.0) as f64
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new(
        "mach-bands",
        "Mach bands: jumps of intensity and of its slope",
    );
    sec.para(format!(
        "The lecture: flat shading shows Mach banding, an 'artifact at discontinuities in \
         intensity or intensity slope'. Flat shading jumps in value (C0) at every edge; Gouraud \
         shading is continuous but its slope jumps (C1); lateral inhibition in the eye \
         exaggerates both into bright and dark bands. The scene is the closed form of \
         docs/model.md §4: cylinder-{FACETS}, Lambertian (k_d = 1, no ambient), a directional \
         light at 30° from the view, orthographic view from the side. Facet k has \
         I_k = max(0, cos(θ_k − θ_L)), so each C0 jump is I_(k+1) − I_k; the Gouraud slope jump \
         at a vertex is the change of slope of the piecewise-linear interpolant between the \
         projected vertices (≈ I''·Δθ per radian). The perceived bands come from the \
         analyzer's difference-of-Gaussians model (centre 1′, surround 6′, at 60 px/°)."
    ));
    let mut figs = Vec::new();
    let mut reports: Vec<Report> = Vec::new();
    for (shading, name) in super::common::SHADINGS {
        let (s, options) = scene(size, shading)?;
        let out = ctx.render(&s, &options)?;
        figs.push(ctx.write_render(
            &format!("mach-bands/cylinder-{name}.png"),
            &out.fb,
            &format!("cylinder-{FACETS}, {name}"),
        )?);
        let r = analyze(&Input { scene: s, options }, &Config::DEFAULT)
            .with_context(|| format!("mach-bands on the {name} render"))?;
        reports.push(r);
    }
    sec.push(Block::Figures(figs));
    let (flat, gouraud, phong) = (&reports[0], &reports[1], &reports[2]);
    let reach =
        analyze_mach_bands::perception::reach_px(&Config::DEFAULT.inhibition, Config::DEFAULT.ppd);
    sec.para(format!(
        "The band at an edge is measured the way the eye reports it: on the brighter side of \
         the edge the largest amount by which the perceived profile rises above the rendered \
         one (a bright band), on the darker side the largest amount by which it falls below (a \
         dark band). Right at a step the model's centre Gaussian blurs it, so the pixel next to \
         the edge looks darker on the bright side and brighter on the dark side; that is not a \
         Mach band and is left out. Edges within the model's reach ({reach} px, 4 surround σ) \
         of the outline are reported apart: there the surround sees the background."
    ));
    let mut summary = Table::new([
        "shading",
        "max |C0|",
        "mean |C0|",
        "max |C1| (px⁻¹), all edges",
        "max |C1| (px⁻¹), interior",
        "bright band, interior",
        "dark band, interior",
        "interior / all crossings",
    ]);
    for r in &reports {
        summary.row([
            r.shading.to_string(),
            num(r.c0_jump_max),
            num(r.c0_jump_mean),
            num(r.c1_jump_max),
            num(r.interior.c1_jump_max),
            num(r.interior.perceived_overshoot_max),
            num(r.interior.perceived_undershoot_max),
            format!("{} / {}", r.interior.crossings, r.counts.crossings),
        ]);
    }
    sec.push(Block::Table(summary));
    // The terminator (N·L = 0) and where Phong's largest slope jump is.
    let phong_worst = phong
        .edges
        .iter()
        .filter(|e| e.vertices[0] % 2 == 0 && e.vertices[1] == e.vertices[0] + 1)
        .max_by(|a, b| a.c1_abs_max.total_cmp(&b.c1_abs_max))
        .map(|e| (e.vertices[0] / 2, e.c1_abs_max));
    let terminator: Vec<u32> = (0..FACETS)
        .filter(|&j| vertex_value_signed(j).abs() < TERMINATOR_COS && visible(j))
        .collect();
    let (g_band, p_band) = (
        gouraud.interior.perceived_band_max,
        phong.interior.perceived_band_max,
    );
    sec.para(format!(
        "On the interior edges Gouraud's slope jumps (largest |C1| {}) make a band of {} where \
         Phong's ({}) make {}{}. The light is 30° from the view, so the terminator, where N·L \
         reaches 0, falls on the vertex column{} {} (longitude 30°): there every model bends \
         from the lit cosine to the unlit 0 (the clamp max(0, N·L)), a slope jump of the \
         lighting, not of interpolation, which a finer tessellation would not remove; it is \
         {}. Phong's largest |C1| over all edges, {} at column {}, is {}.",
        num(gouraud.interior.c1_jump_max),
        num(g_band),
        num(phong.interior.c1_jump_max),
        num(p_band),
        if g_band > p_band {
            format!(
                ": Gouraud's band is {}× Phong's",
                num(g_band / p_band.max(1e-12))
            )
        } else {
            ": Phong's band is not smaller here".to_string()
        },
        if terminator.len() == 1 { "" } else { "s" },
        terminator
            .iter()
            .map(|j| j.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        terminator
            .first()
            .map_or("not on an edge", |&j| reported_apart(phong, j)),
        phong_worst.map_or("–".into(), |w| num(w.1)),
        phong_worst.map_or("–".into(), |w| w.0.to_string()),
        phong_worst.map_or("–", |w| reported_apart(phong, w.0)),
    ));

    // Per edge: measured against the closed forms.
    let (s, _) = scene(size, Shading::Gouraud)?;
    let screen_x = |j: u32| -> Option<f64> {
        let p = on_circle(TAU * (j % FACETS) as f32 / FACETS as f32);
        s.camera
            .screen_from_world(p, s.width, s.height)
            .map(|q| q.x as f64)
    };
    let mut per_edge = Table::new([
        "edge (vertex column)",
        "C0 flat, measured",
        "C0 closed form",
        "rel. diff",
        "C1 Gouraud, measured",
        "C1 closed form",
        "rel. diff",
    ]);
    let mut edge_metrics = Vec::new();
    let mut c0_points = Vec::new();
    for e in &flat.edges {
        // Cylinder vertices are (top, bottom) pairs 2j, 2j + 1: the side edge at column j.
        if e.vertices[0] % 2 != 0 || e.vertices[1] != e.vertices[0] + 1 {
            continue;
        }
        let j = e.vertices[0] / 2;
        let c0_closed = flat_value(e.faces[1]) - flat_value(e.faces[0]);
        // Gouraud: slopes of the interpolant between the projected columns j−1, j, j+1.
        let prev = (j + FACETS - 1) % FACETS;
        let next = (j + 1) % FACETS;
        let c1_closed = match (screen_x(prev), screen_x(j), screen_x(next)) {
            (Some(a), Some(b), Some(c)) => {
                let (mut l, mut r) = ((a, vertex_value(prev)), (c, vertex_value(next)));
                if l.0 > r.0 {
                    std::mem::swap(&mut l, &mut r);
                }
                let m = vertex_value(j);
                Some((r.1 - m) / (r.0 - b) - (m - l.1) / (b - l.0))
            }
            _ => None,
        };
        let c1_measured = gouraud
            .edges
            .iter()
            .find(|g| g.vertices == e.vertices)
            .map(|g| g.c1_mean);
        let [m0, k0, d0] = vs(e.c0_mean, c0_closed);
        let (m1, k1, d1) = match (c1_measured, c1_closed) {
            (Some(m), Some(k)) => {
                let [a, b, c] = vs(m, k);
                (a, b, c)
            }
            _ => ("–".into(), "–".into(), "–".into()),
        };
        per_edge.row([j.to_string(), m0, k0, d0, m1, k1, d1]);
        c0_points.push((j as f64, e.c0_mean, c0_closed));
        edge_metrics.push(json!({
            "column": j,
            "c0_measured": e.c0_mean,
            "c0_closed_form": c0_closed,
            "c1_measured": c1_measured,
            "c1_closed_form": c1_closed,
        }));
    }
    sec.push(Block::Heading(
        "Per edge: measured beside the closed forms".into(),
    ));
    sec.push(Block::Table(per_edge));

    // Plots: profiles with perception, and C0 against the closed form.
    let mut plot_figs = Vec::new();
    for r in [flat, gouraud] {
        let stem = format!("mach-bands/plots/profile-{}", r.shading);
        let p = &r.profile;
        let pts = |v: &[f32]| -> Vec<(f64, f64)> {
            v.iter()
                .enumerate()
                .map(|(i, &y)| {
                    let y = if p.covered[i] { y as f64 } else { f64::NAN };
                    (i as f64 + 0.5, y)
                })
                .collect()
        };
        plots::line_chart(
            &ctx.path(&stem),
            &LineChart {
                title: format!("{}: {} {} and its perception", r.shading, axis(p), p.line),
                x_label: "pixel along the scanline".into(),
                y_label: "luminance".into(),
                series: vec![
                    Series::new("rendered", pts(&p.actual), Mark::Line),
                    Series::new("perceived (DoG model)", pts(&p.perceived), Mark::Line),
                ],
                vlines: p.edges.iter().map(|e| e.0).collect(),
                ..Default::default()
            },
        )?;
        plot_figs.push(
            Figure::new(
                format!("{stem}.svg"),
                format!("{} profile (grey lines: mesh edges)", r.shading),
            )
            .with_link("PNG", format!("{stem}.png")),
        );
    }
    let stem = "mach-bands/plots/c0-vs-closed-form";
    plots::line_chart(
        &ctx.path(stem),
        &LineChart {
            title: "flat shading: jump at each edge".into(),
            x_label: "vertex column j".into(),
            y_label: "C0 = I(right face) − I(left face)".into(),
            // The closed form first, so that the measured dots are drawn over its line.
            series: vec![
                Series::new(
                    "closed form",
                    c0_points.iter().map(|p| (p.0, p.2)).collect(),
                    Mark::Line,
                )
                .with_color(1),
                Series::new(
                    "measured (dots)",
                    c0_points.iter().map(|p| (p.0, p.1)).collect(),
                    Mark::Points,
                )
                .with_color(0),
            ],
            ..Default::default()
        },
    )?;
    plot_figs.push(
        Figure::new(format!("{stem}.svg"), "C0 per edge against the closed form")
            .with_link("PNG", format!("{stem}.png")),
    );
    sec.push(Block::Figures(plot_figs));
    let band = "mach-bands/plots/perceived-band-flat.png";
    let span = plots::signed_map_png(
        &ctx.path(band),
        &plots::SignedMap {
            title: "flat shading: perceived − rendered luminance".into(),
            quantity: "perceived − rendered (linear luminance)".into(),
            width: size,
            height: size,
            values: &flat.maps.band,
        },
    )?;
    sec.push(Block::Figures(vec![Figure::new(
        band,
        format!(
            "perceived − rendered, flat shading: red where the eye sees it brighter, blue darker, \
             white unchanged (±{}); the thin band of the opposite colour right at each edge is \
             the centre's blur of the step, the wider one beyond it the Mach band",
            num(span as f64)
        ),
    )]));
    for r in &reports {
        for w in &r.warnings {
            sec.push(Block::Note(format!("{}: {w}", r.shading)));
        }
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({
            "mesh": format!("cylinder-{FACETS}"),
            "edges": edge_metrics,
            "flat": pruned(flat)?,
            "gouraud": pruned(gouraud)?,
            "phong": pruned(phong)?,
        }),
    })
}

fn axis(p: &analyze_mach_bands::Profile) -> &'static str {
    match p.axis {
        analyze_mach_bands::Axis::Row => "row",
        analyze_mach_bands::Axis::Column => "column",
    }
}
