//! The overview section: every fixture rendered with flat, Gouraud and Phong shading side by
//! side, with per-render numbers, FLIP of each against Phong, a scanline profile and a FLIP heat
//! map. Invariant: files go under `shading/` only.

use super::common::{SHADINGS, compare_renders, render_numbers, row_profile, scene_of};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use crate::plots::{self, LineChart, Mark, Series};
use anyhow::Result;
use serde_json::{Map, Value, json};

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "shading".into(),
        label: "shading overview".into(),
        run: Box::new(run),
    }
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let mut sec = Section::new("shading", "Flat, Gouraud and Phong shading of the fixtures");
    sec.para(
        "The lecture's three ways to shade a polygon: per polygon (flat: one colour, the model \
         at the polygon's area centroid with its facet normal), per vertex (Gouraud: the model at each vertex with averaged vertex \
         normals, colours interpolated along edges and scanlines) and per pixel (Phong: \
         normals interpolated and renormalised, the model evaluated at every pixel). Flat \
         shading shows every facet and Mach bands at each edge; Gouraud is smooth but \
         'often appears dull, chalky' because a highlight can only be as bright as its \
         brightest vertex; Phong keeps the highlight. The table gives each render's numbers \
         and its FLIP error (NVIDIA's perceptual difference, 0 = identical) against the Phong \
         render of the same mesh. Phong is a faithful reference only where the vertex normals \
         are those of the surface: the cube is therefore shown with its normals split at the \
         90° edges (each face its own normal), and the cube with shared, averaged corner \
         normals appears under unrepresentative vertex normals, where it belongs.",
    );
    let mut metrics = Map::new();
    let mut first_profile = None;
    for m in &ctx.plan.fixtures {
        let shown = faithful(m);
        let m = &shown;
        let slug = m.slug();
        let scene = scene_of(m, ctx.settings.size)?;
        let t = ctx.triplet(&format!("shading/{slug}"), &scene, &m.name)?;
        sec.push(Block::Heading(format!(
            "{} ({} vertices, {} faces; {})",
            m.name,
            m.input.mesh.positions.len(),
            m.input.mesh.face_count(),
            m.input.normals_note
        )));
        sec.push(Block::Figures(t.figures.clone()));
        let phong = &t.outputs[2].fb;
        let mut table = Table::new([
            "shading",
            "covered px",
            "mean luminance",
            "max luminance",
            "FLIP mean vs Phong",
            "FLIP max vs Phong",
        ]);
        let mut per = Map::new();
        for ((_, name), out) in SHADINGS.iter().zip(&t.outputs) {
            let mut nums = render_numbers(out);
            let (c, maps) = compare_renders(phong, &out.fb)?;
            nums["flip_mean_vs_phong"] = json!(c.flip_ldr.mean);
            nums["flip_max_vs_phong"] = json!(c.flip_ldr.max);
            table.row([
                name.to_string(),
                nums["covered_pixels"].to_string(),
                num(nums["mean_luminance"].as_f64().unwrap_or(f64::NAN)),
                num(nums["max_luminance"].as_f64().unwrap_or(f64::NAN)),
                num(c.flip_ldr.mean),
                num(c.flip_ldr.max),
            ]);
            if *name == "gouraud" && first_profile.is_none() {
                first_profile = Some((slug.clone(), m.name.clone(), maps.flip_ldr.clone()));
            }
            per.insert(name.to_string(), nums);
        }
        sec.push(Block::Table(table));
        if first_profile.as_ref().is_some_and(|f| f.0 == slug) {
            // Scanline profile through the middle row, and where Gouraud differs from Phong.
            let y = phong.height / 2;
            let series = SHADINGS
                .iter()
                .zip(&t.outputs)
                .map(|((_, n), o)| Series::new(*n, row_profile(&o.fb, y), Mark::Line))
                .collect();
            let stem = format!("shading/plots/{slug}-profile");
            plots::line_chart(
                &ctx.path(&stem),
                &LineChart {
                    title: format!("{}: luminance along row {y}", m.name),
                    x_label: "x (pixels)".into(),
                    y_label: "luminance (linear)".into(),
                    series,
                    ..Default::default()
                },
            )?;
            let (_, _, flip_map) = first_profile.as_ref().expect("set above");
            let heat = format!("shading/plots/{slug}-flip-gouraud-vs-phong.png");
            crate::compare::write_flip_png(&ctx.path(&heat), phong.width, phong.height, flip_map)?;
            let hist = format!("shading/plots/{slug}-flip-histogram");
            plots::histogram(
                &ctx.path(&hist),
                &plots::Histogram {
                    title: format!("{}: FLIP error, Gouraud vs Phong", m.name),
                    x_label: "FLIP error".into(),
                    values: flip_map.iter().map(|&v| v as f64).collect(),
                    bins: crate::compare::FLIP_HISTOGRAM_BINS,
                },
            )?;
            sec.push(Block::Figures(vec![
                Figure::new(format!("{stem}.svg"), format!("luminance along row {y}"))
                    .with_link("PNG", format!("{stem}.png")),
                Figure::new(
                    heat,
                    "FLIP error map, Gouraud vs Phong (magma: black = 0, yellow = 1)",
                ),
                Figure::new(format!("{hist}.svg"), "histogram of the FLIP error")
                    .with_link("PNG", format!("{hist}.png")),
            ]));
        }
        metrics.insert(m.name.clone(), Value::Object(per));
    }
    Ok(SectionOut {
        section: sec,
        metrics: Value::Object(metrics),
    })
}

/// Crease angle at which the cube's normals are split: its edges are 90°, every other fixture
/// keeps its generator's normals.
const CUBE_CREASE_DEG: f64 = 30.0;

/// The fixture as the overview shows it: the cube with its normals split at its edges (its true
/// normals, so that Phong shading is a faithful reference), every other fixture as loaded.
pub fn faithful(m: &super::common::MeshSource) -> super::common::MeshSource {
    if m.name != "cube" {
        return m.clone();
    }
    let (mesh, _) = shadelab_mesh::normals::with_crease(
        &m.input.mesh,
        shadelab_mesh::normals::Weighting::Angle,
        CUBE_CREASE_DEG.to_radians(),
    );
    let mut out = m.clone();
    out.input.mesh = mesh;
    out.input.normals_note = format!(
        "normals split at edges sharper than {CUBE_CREASE_DEG}°: each face has its own normal, \
         the cube's true one"
    );
    out
}
