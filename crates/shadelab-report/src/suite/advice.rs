//! The tessellation advice (`shadelab advise`) for one sphere size, with its verification by
//! rendering at N/2, N, 2N and the recommended N, each in its worst case, and the other families'
//! advice (icosphere, cylinder, cone, torus) beside it. Invariant: writes no files (tables only).

use super::common::pruned;
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Section, Table, num};
use anyhow::Result;
use serde_json::json;
use shadelab_advise::{Request, advise};

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "advice".into(),
        label: "tessellation advice".into(),
        run: Box::new(run),
    }
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let req = Request {
        size_px: if ctx.plan.quick { 96.0 } else { 256.0 },
        shininess: 32.0,
        ppd: 60.0,
        eps_silhouette_px: 0.5,
        eps_highlight: 0.05,
        fovy_deg: 40.0,
    };
    let a = advise(&req, 1)?;
    let mut sec = Section::new("advice", "How finely to tessellate: predicted and verified");
    let rendered: Vec<String> = {
        let mut ns: Vec<u32> = a
            .criteria
            .iter()
            .flat_map(|c| c.checks.iter().map(|k| k.n))
            .collect();
        ns.sort_unstable();
        ns.dedup();
        ns.iter().map(|n| n.to_string()).collect()
    };
    sec.para(format!(
        "`shadelab advise` turns the artifacts above into a tessellation: for a UV sphere of {} \
         px projected diameter, shininess n = {}, seen at {} px/°, the segments N needed so \
         that, in the worst case each criterion names, the silhouette deviates by at most {} px, \
         the Gouraud highlight loses at most {} of its peak, the Mach band of Gouraud's slope \
         jumps stays below the 1 % Weber fraction, and affine interpolation stays within one \
         8-bit step. The worst cases are not those of the sections above: from a general view \
         the outline runs along the plane of an equator quad, r(1 − d_min) with \
         d_min ≈ cos²(π/N), about twice the r(1 − cos(π/N)) seen along the axis; and the \
         highlight is worst at a quad's circumcentre, δ ≈ √2·π/N from its corners, not at an \
         edge midpoint (δ = π/N). Each criterion is then rendered at N/2 (where that is at \
         least 3), N, 2N and the recommended N, in its worst case (the silhouette from the \
         view in the quad's plane, along the axis and from {} views spread over the sphere; the \
         highlight at the quad's circumcentre and at an edge midpoint; the Mach band from four \
         turns of the view through a segment), here at N = {}. A row agrees when the measurement \
         is within {} % of the prediction plus {}. Recommended: N = {} (`{}`).",
        num(req.size_px),
        num(req.shininess),
        num(req.ppd),
        num(req.eps_silhouette_px),
        num(req.eps_highlight),
        shadelab_advise::SPREAD_VIEWS,
        rendered.join(", "),
        num(shadelab_advise::AGREE_REL * 100.0),
        num(shadelab_advise::AGREE_ABS),
        a.n_recommended,
        a.mesh
    ));
    let mut t = Table::new([
        "criterion",
        "threshold",
        "N needed",
        "N rendered",
        "renders",
        "predicted (worst case)",
        "measured (worst render)",
        "agrees",
        "within threshold",
    ]);
    for c in &a.criteria {
        for k in &c.checks {
            t.row(
                [
                    c.name.to_string(),
                    num(c.threshold),
                    c.n_needed.to_string(),
                    k.n.to_string(),
                ]
                .into_iter()
                .chain(check_cells(k)),
            );
        }
    }
    sec.push(Block::Table(t));
    let above: Vec<String> = a
        .criteria
        .iter()
        .flat_map(|c| {
            c.checks
                .iter()
                .filter(|k| !k.within)
                .map(move |k| format!("{} at N = {}", c.name, k.n))
        })
        .collect();
    sec.para(format!(
        "{} {} {}",
        if a.disagreements.is_empty() {
            "Every measurement agrees with its prediction.".to_string()
        } else {
            format!(
                "These rows fail their check (the measurement disagrees with the prediction): {}.",
                a.disagreements.join(", ")
            )
        },
        if above.is_empty() {
            "No render is above its threshold.".to_string()
        } else {
            format!(
                "Above the threshold (coarser tessellations the prediction rules out): {}.",
                above.join(", ")
            )
        },
        if a.verified {
            format!(
                "At the recommended N = {} every criterion is within its threshold.",
                a.n_recommended
            )
        } else {
            format!(
                "At the recommended N = {} some criterion is above its threshold: the advice \
                 is not verified.",
                a.n_recommended
            )
        }
    ));
    sec.push(Block::List(
        a.criteria
            .iter()
            .map(|c| {
                format!(
                    "{}: {} (`{}`). Conditions: {}.",
                    c.name, c.quantity, c.formula, c.conditions
                )
            })
            .collect(),
    ));
    let families = families(ctx, &req, &mut sec)?;
    let mut fam_metrics = Vec::new();
    for f in &families {
        fam_metrics.push(pruned(f)?);
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({ "advice": pruned(&a)?, "families": fam_metrics }),
    })
}

/// The other families' advice (`shadelab advise icosphere|cylinder|cone|torus`) at the same
/// request, one table, with the disagreements named.
fn families(
    ctx: &Ctx,
    req: &Request,
    sec: &mut Section,
) -> Result<Vec<shadelab_advise::family::FamilyAdvice>> {
    use shadelab_advise::family::{Family, advise_family};
    let req = Request {
        size_px: if ctx.plan.quick { 96.0 } else { 128.0 },
        ..req.clone()
    };
    let mut out = Vec::new();
    for f in [
        Family::Icosphere,
        Family::Cylinder,
        Family::Cone,
        Family::Torus,
    ] {
        out.push(advise_family(f, &req, 1)?);
    }
    sec.para(format!(
        "The other families at {} px diameter, the same shininess, viewing distance and \
         thresholds (docs/model.md §4.8): `icosphere-K` (silhouette s(1 − d_K), \
         d_K = 1/√(1 + (3 − √5)²/4^K)), `cylinder-N` and `cone-N` seen from the side \
         (s(1 − cos(π/N)), measured from the side in the plane of a facet and along the axis; \
         the cone's `silhouette_side` row is the mesh's outline → true outline distance in that \
         side view alone, kH/(H + k)), `torus-SxR` with both counts (from above \
         on S, from the side on R; the highlight on S = R), each checked at the count before, at \
         and after the one it needs and at the recommended mesh. Recommended: {}.",
        num(req.size_px),
        out.iter()
            .map(|a| format!("`{}`", a.mesh))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let mut t = Table::new([
        "family",
        "criterion",
        "count needed",
        "mesh rendered",
        "renders",
        "predicted (worst case)",
        "measured (worst render)",
        "agrees",
        "within threshold",
    ]);
    for a in &out {
        for c in &a.criteria {
            for k in &c.checks {
                t.row(
                    [
                        a.family.name().to_string(),
                        c.name.to_string(),
                        format!("{} = {}", c.count.unwrap_or("N"), c.n_needed),
                        k.mesh.clone(),
                    ]
                    .into_iter()
                    .chain(check_cells(&k.check)),
                );
            }
        }
    }
    sec.push(Block::Table(t));
    let dis: Vec<String> = out
        .iter()
        .flat_map(|a| {
            a.disagreements
                .iter()
                .map(move |d| format!("{} {d}", a.family.name()))
        })
        .collect();
    let unverified: Vec<&str> = out
        .iter()
        .filter(|a| !a.verified)
        .map(|a| a.family.name())
        .collect();
    sec.para(format!(
        "{} {}",
        if dis.is_empty() {
            "Every family's measurement agrees with its prediction.".to_string()
        } else {
            format!("These rows disagree: {}.", dis.join(", "))
        },
        if unverified.is_empty() {
            "At every recommended mesh every criterion is within its threshold.".to_string()
        } else {
            format!(
                "Not within every threshold at the recommended mesh: {}.",
                unverified.join(", ")
            )
        }
    ));
    Ok(out)
}

/// A check's cells after the tessellation rendered: renders, predicted, measured, agrees,
/// within threshold.
fn check_cells(k: &shadelab_advise::Check) -> [String; 5] {
    [
        k.renders.to_string(),
        num(k.predicted),
        num(k.measured),
        if k.agrees { "yes" } else { "no" }.to_string(),
        if k.within { "yes" } else { "no" }.to_string(),
    ]
}
