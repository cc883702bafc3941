//! Unrepresentative vertex normals (analyze-normals): the corrugated strip whose averaged vertex
//! normals are all parallel (Gouraud and Phong shade it flat), and the four weighting schemes
//! against the analytic normals of a sphere and a torus. Invariant: files go under `normals/`.

use super::common::{pruned, scene_with, view_for};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Section, Table, num};
use analyze_normals::{Config, Input, analyze};
use anyhow::{Context, Result};
use glam::Vec3;
use serde_json::json;
use shadelab_mesh::normals::{Weighting, vertex_normals};

/// The strip shown.
const STRIP: &str = "corrugated-8";

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "normals".into(),
        label: "unrepresentative normals".into(),
        run: Box::new(run),
    }
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new("normals", "Unrepresentative vertex normals");
    sec.para(
        "The lecture: Gouraud shading computes vertex normals by averaging the normals of \
         abutting polygons, and those can be 'unrepresentative': they 'miss geometry'. On a \
         corrugated strip every averaged vertex normal points the same way, so Gouraud and \
         Phong shading draw it flat while flat shading shows the folds. How the average is \
         weighted matters too: uniform (Gouraud 1971), by area, by angle (Thürmer & Wüthrich \
         1998) or by Max's 1999 weights, which are exact for vertices on a sphere \
         (docs/model.md §4).",
    );
    let g = shadelab_mesh::generate::generate(STRIP)?;
    let mut v = view_for(STRIP, size);
    v.to_eye = Vec3::new(0.0, 0.5, 1.0);
    v.to_light = Vec3::new(-0.7, 0.3, 0.6);
    let scene = scene_with(&g.mesh, &v)?;
    let t = ctx.triplet("normals/strip", &scene, STRIP)?;
    sec.push(Block::Figures(t.figures.clone()));
    let strip = analyze(
        &Input {
            name: STRIP.into(),
            mesh: g.mesh.clone(),
            surface: g.surface,
        },
        &Config::DEFAULT,
    )
    .context("normals analysis of the strip")?;
    let flat_fb = &t.outputs[0].fb;
    let gouraud_fb = &t.outputs[1].fb;
    let lum_spread = |fb: &shadelab_core::Framebuffer| {
        let l: Vec<f64> = fb
            .color
            .iter()
            .zip(&fb.prim)
            .filter(|(_, p)| **p != shadelab_core::NO_PRIM)
            .map(|(c, _)| shadelab_core::buffers::luminance(*c) as f64)
            .collect();
        shadelab_core::stats::summarize(l.iter().copied()).std
    };
    let mut table = Table::new(["quantity", STRIP]);
    table
        .row([
            "vertices flagged as hiding geometry".to_string(),
            format!("{} of {}", strip.flagged_vertices, strip.measured_vertices),
        ])
        .row([
            "largest facet variation F (°)".to_string(),
            num(strip.facet_variation.max.to_degrees()),
        ])
        .row([
            "largest vertex-normal variation G (°)".to_string(),
            num(strip.normal_variation.max.to_degrees()),
        ])
        .row([
            "luminance std. dev., flat render".to_string(),
            num(lum_spread(flat_fb)),
        ])
        .row([
            "luminance std. dev., Gouraud render".to_string(),
            num(lum_spread(gouraud_fb)),
        ]);
    sec.push(Block::Table(table));
    // Weightings against the analytic normal.
    let meshes = if ctx.plan.quick {
        vec!["uv-sphere-16x8", "torus-24x12"]
    } else {
        vec![
            "uv-sphere-16x8",
            "uv-sphere-32x16",
            "icosphere-2",
            "torus-32x16",
        ]
    };
    let mut schemes = Table::new([
        "mesh",
        "weighting",
        "mean error vs analytic (°)",
        "95th pct (°)",
        "max (°)",
    ]);
    let mut per_mesh = serde_json::Map::new();
    for name in &meshes {
        let g = shadelab_mesh::generate::generate(name)?;
        let r = analyze(
            &Input {
                name: name.to_string(),
                mesh: g.mesh.clone(),
                surface: g.surface,
            },
            &Config::DEFAULT,
        )
        .with_context(|| format!("normals analysis of {name}"))?;
        for s in &r.schemes {
            if let Some(e) = &s.error {
                schemes.row([
                    name.to_string(),
                    s.weighting.to_string(),
                    num(e.mean.to_degrees()),
                    num(e.p95.to_degrees()),
                    num(e.max.to_degrees()),
                ]);
            }
        }
        per_mesh.insert(name.to_string(), pruned(&r)?);
    }
    sec.push(Block::Heading(
        "Weighting schemes against the analytic normal".into(),
    ));
    sec.push(Block::Table(schemes));
    // Closed form: at a corner of a triangulated cube the angle-weighted normal is (1,1,1)/√3.
    let cube = shadelab_mesh::generate::generate("cube")?;
    let tri = shadelab_mesh::triangulate::triangulate(
        &cube.mesh,
        shadelab_mesh::triangulate::Triangulation::Fan,
    )
    .mesh;
    let mut corner = Table::new([
        "weighting",
        "normal at the corner (1, 1, 1)",
        "angle to (1,1,1)/√3 (°)",
    ]);
    let target = Vec3::ONE.normalize();
    let mut corner_metrics = serde_json::Map::new();
    if let Some(i) = tri
        .positions
        .iter()
        .position(|p| p.distance(Vec3::ONE) < 1e-6)
    {
        for w in Weighting::ALL {
            let n = vertex_normals(&tri, w).normals[i];
            let ang = n.dot(target).clamp(-1.0, 1.0).acos().to_degrees() as f64;
            corner.row([
                w.name().to_string(),
                format!("({:.4}, {:.4}, {:.4})", n.x, n.y, n.z),
                num(ang),
            ]);
            corner_metrics.insert(
                w.name().to_string(),
                json!({ "normal": [n.x, n.y, n.z], "angle_deg": ang }),
            );
        }
        sec.push(Block::Heading(
            "Cube corner, triangulated: the closed form (1, 1, 1)/√3 for angle weights".into(),
        ));
        sec.push(Block::Table(corner));
    }
    for w in &strip.warnings {
        sec.push(Block::Note(w.clone()));
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({
            "strip": pruned(&strip)?,
            "schemes": serde_json::Value::Object(per_mesh),
            "cube_corner": serde_json::Value::Object(corner_metrics),
        }),
    })
}
