//! Perspective distortion (analyze-perspective): a grid plane seen at a grazing angle through a
//! wide perspective camera, interpolated affinely (screen-linear) against perspective-correct,
//! beside the bound (√ρ − 1)/(√ρ + 1). Invariant: files go under `perspective/` only.

use super::common::{pruned, scene_with, view_for};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use crate::plots::{self, LineChart, Mark, Series};
use analyze_perspective::{Config, Input, analyze};
use anyhow::{Context, Result};
use glam::Vec3;
use serde_json::json;
use shadelab_core::RenderOptions;
use shadelab_core::{Interpolation, Shading};

/// The generator shown.
const MESH: &str = "plane-4x4";

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "perspective".into(),
        label: "perspective distortion".into(),
        run: Box::new(run),
    }
}

/// (√ρ − 1)/(√ρ + 1): the largest error of an attribute going 0 → 1 along an edge whose ends'
/// depths are in ratio ρ (docs/model.md §4).
fn bound(rho: f64) -> f64 {
    let s = rho.sqrt();
    (s - 1.0) / (s + 1.0)
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new("perspective", "Perspective distortion");
    sec.para(
        "The lecture: interpolated shading suffers 'perspective distortion' because the \
         interpolation runs in screen space while the surface recedes in depth. Screen-linear \
         (affine, OpenGL `noperspective`) interpolation of an attribute that goes from 0 to 1 \
         along an edge whose ends' depths are in ratio ρ is wrong by at most \
         (√ρ − 1)/(√ρ + 1) (docs/model.md §4). The plane is seen at a grazing angle through a \
         70° perspective camera and lit by a point light close above its near edge; the analyzer renders it with Gouraud and Phong shading, \
         perspective-correct and affine, and relates each triangle's largest error \
         (normalised by the attribute's range over the triangle) to its depth ratio.",
    );
    let g = shadelab_mesh::generate::generate(MESH)?;
    let mut v = view_for(MESH, size);
    v.fovy_deg = Some(70.0);
    v.to_eye = Vec3::new(0.0, -1.0, 0.55);
    v.up = Vec3::Z;
    v.fill = 1.0;
    v.material = shadelab_core::Material::LAMBERT;
    v.ambient = 0.0;
    let mut scene = scene_with(&g.mesh, &v)?;
    // A point light close above the near edge: the Gouraud intensity then varies across every
    // triangle, so interpolating it affinely shows.
    scene.lighting.lights = vec![shadelab_core::Light::point(
        Vec3::new(0.0, -0.8, 0.5),
        Vec3::ONE,
    )];
    let t = ctx.triplet(
        "perspective/plane",
        &scene,
        &format!("{MESH}, perspective-correct"),
    )?;
    let mut figs = t.figures.clone();
    let affine = RenderOptions {
        interpolation: Interpolation::Affine,
        ..v.render_options().with_shading(Shading::Gouraud)
    };
    let out = ctx.render(&scene, &affine)?;
    figs.push(ctx.write_render(
        "perspective/plane-gouraud-affine.png",
        &out.fb,
        "Gouraud, affine",
    )?);
    sec.push(Block::Figures(figs));
    let r = analyze(
        &Input {
            name: MESH.into(),
            scene,
            options: v.render_options(),
        },
        &Config::DEFAULT,
    )
    .context("perspective analysis")?;
    let mut table = Table::new(["quantity", "value"]);
    table
        .row(["attribute".to_string(), r.attribute.clone()])
        .row(["largest depth ratio ρ".to_string(), num(r.max_rho)])
        .row([
            "(√ρ − 1)/(√ρ + 1) at that ρ".to_string(),
            num(r.closed_form_at_max_rho),
        ])
        .row([
            "largest normalised attribute error, measured".to_string(),
            num(r.max_normalized_error),
        ])
        .row([
            "triangles above the bound".to_string(),
            r.bound_violations.to_string(),
        ])
        .row(["largest attribute error".to_string(), num(r.max_error)])
        .row([
            "Gouraud intensity error, max".to_string(),
            num(r.gouraud_intensity.max),
        ])
        .row([
            "Phong lighting error, max".to_string(),
            num(r.phong_lighting.max),
        ])
        .row([
            "Phong normal error, max (°)".to_string(),
            num(r.phong_normal_deg.max),
        ]);
    sec.push(Block::Table(table));
    let mut bins = Table::new([
        "ρ from",
        "ρ to",
        "triangles",
        "max normalised error",
        "bound at ρ_hi",
    ]);
    for b in r.by_rho.iter().filter(|b| b.triangles > 0) {
        bins.row([
            num(b.rho_lo),
            num(b.rho_hi),
            b.triangles.to_string(),
            num(b.max_normalized_error),
            num(b.closed_form_hi),
        ]);
    }
    sec.push(Block::Heading("Error against depth ratio".into()));
    sec.push(Block::Table(bins));
    let stem = "perspective/plots/error-vs-rho";
    let rho_max = r.max_rho.max(1.01);
    let curve: Vec<(f64, f64)> = (0..=100)
        .map(|i| {
            let rho = 1.0 + (rho_max - 1.0) * i as f64 / 100.0;
            (rho, bound(rho))
        })
        .collect();
    plots::line_chart(
        &ctx.path(stem),
        &LineChart {
            title: "affine interpolation error per triangle".into(),
            x_label: "depth ratio ρ".into(),
            y_label: "error / attribute range".into(),
            series: vec![
                Series::new(
                    "triangles, measured",
                    r.triangles
                        .iter()
                        .map(|t| (t.rho, t.normalized_error))
                        .collect(),
                    Mark::Points,
                ),
                Series::new("(√ρ − 1)/(√ρ + 1)", curve, Mark::Line),
            ],
            ..Default::default()
        },
    )?;
    let heat = "perspective/plots/gouraud-error.png";
    let (lo, hi) = plots::heatmap_png(&ctx.path(heat), r.width, r.height, &r.maps.gouraud, None)?;
    sec.push(Block::Figures(vec![
        Figure::new(format!("{stem}.svg"), "per-triangle error against ρ")
            .with_link("PNG", format!("{stem}.png")),
        Figure::new(
            heat,
            format!(
                "|affine − perspective| Gouraud intensity ({} to {})",
                num(lo as f64),
                num(hi as f64)
            ),
        ),
    ]));
    for w in &r.warnings {
        sec.push(Block::Note(w.clone()));
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({ "mesh": MESH, "report": pruned(&r)? }),
    })
}
