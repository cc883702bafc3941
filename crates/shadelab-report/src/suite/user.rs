//! A section per user mesh (`--mesh`): flat / Gouraud / Phong renders with their numbers and
//! FLIP against Phong. Invariant: files go under `user/SLUG/` only.

use super::common::{SHADINGS, compare_renders, render_numbers, scene_of};
use super::{Ctx, Job, Plan, SectionOut};
use crate::page::{Block, Section, Table, num};
use anyhow::Result;
use serde_json::{Map, Value, json};

/// One job per user mesh.
pub fn jobs(plan: &Plan) -> Vec<Job> {
    plan.user
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let id = format!("user-{}-{}", i + 1, m.slug());
            let idc = id.clone();
            Job {
                id: id.clone(),
                label: format!("your mesh {}", m.name),
                run: Box::new(move |ctx: &Ctx| run(ctx, i, &idc)),
            }
        })
        .collect()
}

fn run(ctx: &Ctx, i: usize, id: &str) -> Result<SectionOut> {
    let m = &ctx.plan.user[i];
    let mut sec = Section::new(id, format!("Your mesh: {}", m.name));
    sec.para(format!(
        "{} vertices, {} faces; {}. SHA-256 of the file: `{}`.",
        m.input.mesh.positions.len(),
        m.input.mesh.face_count(),
        m.input.normals_note,
        m.sha256
    ));
    let scene = scene_of(m, ctx.settings.size)?;
    let t = ctx.triplet(&format!("user/{id}/render"), &scene, &m.name)?;
    sec.push(Block::Figures(t.figures.clone()));
    let phong = &t.outputs[2].fb;
    let mut table = Table::new([
        "shading",
        "covered px",
        "mean luminance",
        "FLIP mean vs Phong",
    ]);
    let mut metrics = Map::new();
    for ((_, name), out) in SHADINGS.iter().zip(&t.outputs) {
        let mut nums = render_numbers(out);
        let (c, _) = compare_renders(phong, &out.fb)?;
        nums["flip_mean_vs_phong"] = json!(c.flip_ldr.mean);
        table.row([
            name.to_string(),
            nums["covered_pixels"].to_string(),
            num(nums["mean_luminance"].as_f64().unwrap_or(f64::NAN)),
            num(c.flip_ldr.mean),
        ]);
        metrics.insert(name.to_string(), nums);
    }
    sec.push(Block::Table(table));
    // Every analyzer in the default scene.
    let (mut cells, mut analyses, mut notes) = super::matrix::analyze_all(ctx, m)?;
    let (extra, more, more_notes) = super::matrix::mesh_level(ctx, m)?;
    cells.extend(extra);
    if let (Value::Object(a), Value::Object(b)) = (&mut analyses, more) {
        a.extend(b);
    }
    notes.extend(more_notes);
    let mut all = Table::new(super::matrix::HEADER);
    all.row(cells);
    sec.push(Block::Heading("Every analyzer on this mesh".into()));
    sec.push(Block::Table(all));
    if !notes.is_empty() {
        sec.push(Block::List(notes));
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({
            "name": m.name,
            "sha256": m.sha256,
            "renders": Value::Object(metrics),
            "analyzers": analyses,
        }),
    })
}
