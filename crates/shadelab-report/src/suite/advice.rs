//! The tessellation advice (`shadelab advise`) for one sphere size, with its verification by
//! rendering at N/2, N and 2N. Invariant: writes no files (a table only).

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
    sec.para(format!(
        "`shadelab advise` turns the closed forms above into a tessellation: for a UV sphere \
         of {} px projected diameter, shininess n = {}, seen at {} px/°, the segments N needed \
         so that the silhouette deviates by at most {} px, the Gouraud highlight loses at most \
         {} of its peak, the perceived Mach band of Gouraud's slope jumps stays below the 1 % \
         Weber fraction, and affine interpolation stays within one 8-bit step. Each prediction \
         is then checked by rendering at N/2, N and 2N and measuring with the analyzers. \
         Recommended: N = {} (`{}`).",
        num(req.size_px),
        num(req.shininess),
        num(req.ppd),
        num(req.eps_silhouette_px),
        num(req.eps_highlight),
        a.n_recommended,
        a.mesh
    ));
    let mut t = Table::new([
        "criterion",
        "threshold",
        "N needed",
        "N rendered",
        "predicted",
        "measured",
        "within threshold",
    ]);
    for c in &a.criteria {
        for k in &c.checks {
            t.row([
                c.name.to_string(),
                num(c.threshold),
                c.n_needed.to_string(),
                k.n.to_string(),
                num(k.predicted),
                num(k.measured),
                if k.within { "yes" } else { "no" }.to_string(),
            ]);
        }
    }
    sec.push(Block::Table(t));
    sec.push(Block::List(
        a.criteria
            .iter()
            .map(|c| format!("{}: {} (`{}`)", c.name, c.quantity, c.formula))
            .collect(),
    ));
    Ok(SectionOut {
        section: sec,
        metrics: json!({ "advice": pruned(&a)? }),
    })
}
