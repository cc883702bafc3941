//! The cost of each shading model: how often each evaluates the illumination model per frame on
//! the fixtures, from the renders (counts, so the page stays the same on every machine; wall
//! time is measured only by the criterion benchmarks). Invariant: writes no files.

use super::common::{SHADINGS, scene_of};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Section, Table, num};
use anyhow::Result;
use serde_json::{Map, Value, json};
use shadelab_core::{NO_PRIM, RenderOptions};

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "cost".into(),
        label: "cost of the shading models".into(),
        run: Box::new(run),
    }
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let mut sec = Section::new("cost", "What each shading model costs");
    sec.para(
        "The lecture calls flat shading 'fast and simple' and Phong shading expensive: flat \
         shading evaluates the illumination model once per polygon, Gouraud once per vertex \
         (then interpolates three colour channels per pixel), Phong once per covered pixel \
         (after interpolating a normal and a position and renormalising the normal). The \
         table counts those evaluations in one frame of each fixture at the page's image size; \
         the rasterisation work (fragments before the depth test) is the same for all three. \
         Frame times are measured only by the criterion benchmarks (`cargo bench -p \
         shadelab-core --bench frame`, figures and machine in benches/README.md), because \
         they depend on the machine; on a 1080p sphere Phong with one light takes about twice \
         the time of flat or Gouraud there.",
    );
    let mut t = Table::new([
        "mesh",
        "faces",
        "vertices",
        "covered px",
        "fragments",
        "model evaluations: flat",
        "Gouraud",
        "Phong",
        "Phong / flat",
    ]);
    let mut metrics = Map::new();
    for m in &ctx.plan.fixtures {
        let shown = super::shading::faithful(m);
        let scene = scene_of(&shown, ctx.settings.size)?;
        let (faces, vertices) = (
            shown.input.mesh.face_count() as u64,
            shown.input.mesh.positions.len() as u64,
        );
        let mut covered = 0u64;
        let mut fragments = 0u64;
        for (shading, _) in SHADINGS {
            let out = ctx.render(&scene, &RenderOptions::DEFAULT.with_shading(shading))?;
            covered = out.fb.prim.iter().filter(|&&p| p != NO_PRIM).count() as u64;
            fragments = out.stats.fragments;
        }
        let evals = [faces, vertices, covered];
        t.row([
            shown.name.clone(),
            faces.to_string(),
            vertices.to_string(),
            covered.to_string(),
            fragments.to_string(),
            evals[0].to_string(),
            evals[1].to_string(),
            evals[2].to_string(),
            num(covered as f64 / faces.max(1) as f64),
        ]);
        metrics.insert(
            shown.name.clone(),
            json!({
                "faces": faces,
                "vertices": vertices,
                "covered_pixels": covered,
                "fragments": fragments,
                "model_evaluations": { "flat": evals[0], "gouraud": evals[1], "phong": evals[2] },
            }),
        );
    }
    sec.push(Block::Table(t));
    Ok(SectionOut {
        section: sec,
        metrics: Value::Object(metrics),
    })
}
