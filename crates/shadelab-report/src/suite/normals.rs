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
    // The cube with shared, averaged corner normals: a vertex normal that is no face's.
    let cube_shared = shadelab_mesh::generate::generate("cube")?;
    let cube_scene = super::common::scene_of(&super::common::MeshSource::generator("cube")?, size)?;
    let ct = ctx.triplet(
        "normals/cube-shared",
        &cube_scene,
        "cube, shared corner normals",
    )?;
    let (c_gouraud, _) = super::common::compare_renders(&ct.outputs[0].fb, &ct.outputs[1].fb)?;
    let (c_phong, _) = super::common::compare_renders(&ct.outputs[0].fb, &ct.outputs[2].fb)?;
    sec.push(Block::Heading("The cube with shared corner normals".into()));
    sec.para(format!(
        "The cube generator gives each of its {} corners one normal, the average of its three \
         faces' (the diagonal): a normal no face has. Gouraud and Phong shading then draw a \
         rounded blob, and only flat shading, which uses the facet normals, is faithful; the \
         overview above shows the cube with split normals instead. Against the flat render \
         (the cube's true shading) the blob's FLIP error is {} (mean) for Gouraud and {} for \
         Phong: with unrepresentative normals the per-pixel model does not help.",
        cube_shared.mesh.positions.len(),
        num(c_gouraud.flip_ldr.mean),
        num(c_phong.flip_ldr.mean)
    ));
    sec.push(Block::Figures(ct.figures.clone()));
    sec.push(Block::Heading(
        "Weighting schemes against the analytic normal".into(),
    ));
    sec.push(Block::Table(schemes));
    // Closed form: at a corner of a triangulated cube the angle-weighted normal is the corner's
    // diagonal, whatever the triangulation (each face meets the corner in a right angle); the
    // uniform and area weights count a face once per triangle there, so they lean toward the
    // faces split at that corner. The corner shown is the one the fan splits most unevenly.
    let cube = shadelab_mesh::generate::generate("cube")?;
    let tri = shadelab_mesh::triangulate::triangulate(
        &cube.mesh,
        shadelab_mesh::triangulate::Triangulation::Fan,
    )
    .mesh;
    let uniform = vertex_normals(&tri, Weighting::Uniform).normals;
    let corner_index = (0..tri.positions.len())
        .filter(|&i| tri.positions[i].abs().distance(Vec3::ONE) < 1e-6)
        .max_by(|&a, &b| {
            let err = |i: usize| angle_deg(uniform[i], tri.positions[i]);
            err(a).total_cmp(&err(b))
        });
    let mut corner_metrics = serde_json::Map::new();
    if let Some(i) = corner_index {
        let p = tri.positions[i];
        let triangles = tri.faces().filter(|f| f.contains(&(i as u32))).count();
        let mut corner = Table::new([
            "weighting".to_string(),
            format!("normal at the corner ({}, {}, {})", p.x, p.y, p.z),
            "angle to the diagonal (°)".to_string(),
        ]);
        for w in Weighting::ALL {
            let n = vertex_normals(&tri, w).normals[i];
            let ang = angle_deg(n, p);
            corner.row([
                w.name().to_string(),
                format!("({:.4}, {:.4}, {:.4})", n.x, n.y, n.z),
                if ang < F32_ANGLE_FLOOR_DEG {
                    format!("below f32 resolution (< {})", num(F32_ANGLE_FLOOR_DEG))
                } else {
                    num(ang)
                },
            ]);
            corner_metrics.insert(
                w.name().to_string(),
                json!({ "normal": [n.x, n.y, n.z], "angle_deg": ang, "below_f32_resolution": ang < F32_ANGLE_FLOOR_DEG }),
            );
        }
        sec.push(Block::Heading(
            "Cube corner, triangulated: angle weights give the diagonal".into(),
        ));
        sec.para(format!(
            "The fan triangulation meets the corner ({}, {}, {}) with {triangles} triangles from \
             three faces, so the faces are not counted alike: uniform and area weights lean \
             toward the faces split there, while angle weights (each face contributes its 90° \
             corner, however it is split) give the diagonal exactly. Angles are computed in f64 \
             from the f32 normals; below {}° the normal is the diagonal to f32 resolution.",
            p.x,
            p.y,
            p.z,
            num(F32_ANGLE_FLOOR_DEG)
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

/// Angles below this are the f32 rounding of a unit normal (components rounded to 2⁻²⁴
/// relative turn it by a few 1e-6 °), not an error of the weighting.
const F32_ANGLE_FLOOR_DEG: f64 = 1e-4;

/// Angle between `n` and the direction of `d`, degrees, in f64 (atan2 of the cross and dot
/// products, accurate for small angles where acos of a dot product near 1 is not).
fn angle_deg(n: Vec3, d: Vec3) -> f64 {
    let (a, b) = (n.as_dvec3().normalize(), d.as_dvec3().normalize());
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}
