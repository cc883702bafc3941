//! What each edge costs, on the bunny fixture: the Mach-band jumps predicted from the mesh, view
//! and model beside those measured in the render, edge by edge (analyze-mach-bands), and the
//! visible error of flat and Gouraud shading attributed to edges and vertices
//! (analyze-attribution), with its heat map. Invariant: files go under `edges/` only, and every
//! number a sentence states is in the section's metrics (the test below holds them together).

use super::common::{options_of, scene_of};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use crate::plots::heatmap_png;
use analyze_attribution::ShadingAttribution;
use analyze_mach_bands::{
    COMPARE_MIN_SIDE_PX, PREDICTION_ABS_FLOOR, PREDICTION_REL_TOL, Report, prediction_bound,
};
use anyhow::{Context, Result};
use serde_json::{Value, json};
use shadelab_core::Shading;

/// The fixture shown.
const MESH: &str = "bunny.obj";
/// The per-edge comparison's image size, in multiples of the page's.
const MACH_SCALE: u32 = 2;
/// Edges listed in the tables.
const LISTED: usize = 10;

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "edges".into(),
        label: "what each edge costs".into(),
        run: Box::new(run),
    }
}

/// How the measured jumps of one shading model compare with the predicted ones.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Agreement {
    compared: usize,
    within: usize,
    worst_ratio: f64,
}

fn agreement(r: &Report) -> Agreement {
    let mut a = Agreement {
        compared: 0,
        within: 0,
        worst_ratio: 0.0,
    };
    for c in &r.crossings {
        let Some((p0, p1)) = c.compared_prediction() else {
            continue;
        };
        let ratio = ((c.c0 - p0).abs() / prediction_bound(p0))
            .max((c.c1 - p1).abs() / prediction_bound(p1));
        a.compared += 1;
        if ratio <= 1.0 {
            a.within += 1;
        }
        a.worst_ratio = a.worst_ratio.max(ratio);
    }
    a
}

/// One edge's compared crossings (those with a prediction and at least
/// [`COMPARE_MIN_SIDE_PX`] fitted pixels per side): every column of the per-edge table is taken
/// over the same crossings, so a mean measured slope never sits beside a difference taken over
/// other crossings.
struct EdgeRow {
    edge: usize,
    count: usize,
    measured_mean: f64,
    predicted_mean: f64,
    diff_max: f64,
    ratio_max: f64,
}

/// The edges with compared crossings, largest |mean measured C1| first (ties by vertex ids).
fn compared_per_edge(r: &Report) -> Vec<EdgeRow> {
    let mut sums: Vec<Option<EdgeRow>> = (0..r.edges.len()).map(|_| None).collect();
    for c in &r.crossings {
        let Some((_, p1)) = c.compared_prediction() else {
            continue;
        };
        let row = sums[c.edge].get_or_insert(EdgeRow {
            edge: c.edge,
            count: 0,
            measured_mean: 0.0,
            predicted_mean: 0.0,
            diff_max: 0.0,
            ratio_max: 0.0,
        });
        row.count += 1;
        row.measured_mean += c.c1;
        row.predicted_mean += p1;
        row.diff_max = row.diff_max.max((c.c1 - p1).abs());
        row.ratio_max = row.ratio_max.max((c.c1 - p1).abs() / prediction_bound(p1));
    }
    let mut rows: Vec<EdgeRow> = sums
        .into_iter()
        .flatten()
        .map(|mut e| {
            e.measured_mean /= e.count as f64;
            e.predicted_mean /= e.count as f64;
            e
        })
        .collect();
    rows.sort_by(|x, y| {
        y.measured_mean
            .abs()
            .total_cmp(&x.measured_mean.abs())
            .then(r.edges[x.edge].vertices.cmp(&r.edges[y.edge].vertices))
    });
    rows
}

fn agreement_sentence(name: &str, a: &Agreement) -> String {
    format!(
        "{name}: {} of {} compared crossings within the bound; worst difference {} × the bound.",
        a.within,
        a.compared,
        num(a.worst_ratio)
    )
}

/// Cumulative shares of the edges' error down the ranking, for the first `n` edges.
fn cumulative(s: &ShadingAttribution, n: usize) -> Vec<f64> {
    let mut acc = 0.0;
    s.edges
        .iter()
        .take(n)
        .map(|e| {
            acc += e.error;
            if s.error_edges > 0.0 {
                acc / s.error_edges
            } else {
                0.0
            }
        })
        .collect()
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new("edges", "What each edge costs");
    sec.para(
        "Which edges of a mesh make the artifacts the other sections measure. First the \
         Mach-band jumps of docs/model.md §4.1 edge by edge: the value (C0) and slope (C1) \
         jumps measured in the render by polynomial fits on each side of every crossing, \
         beside the jumps predicted from the mesh, the view and the model alone (each side's \
         interpolant evaluated exactly at the crossing). Then the visible error of flat and \
         Gouraud shading against per-pixel Phong, by FLIP, given to the edge or corner vertex \
         each pixel lies nearest (docs/model.md §4.10), and ranked.",
    );
    let Some(m) = ctx.plan.fixtures.iter().find(|m| m.name.ends_with(MESH)) else {
        sec.push(Block::Note(format!(
            "The fixture {MESH} is not in this report's fixture set, so this section is empty."
        )));
        return Ok(SectionOut {
            section: sec,
            metrics: json!({ "mesh": Value::Null }),
        });
    };
    let scene = scene_of(m, size)?;
    let base = options_of(m, size);
    // The bunny's triangles are a few pixels wide at the page's size; the per-edge comparison
    // needs crossings with 6 fitted pixels per side, so it renders at twice the size.
    let mach_scene = scene_of(m, MACH_SCALE * size)?;

    // Predicted against measured.
    sec.push(Block::Heading("Predicted beside measured, per edge".into()));
    let mut mach_metrics = serde_json::Map::new();
    let mut sentences = Vec::new();
    for (shading, name) in [(Shading::Gouraud, "gouraud"), (Shading::Phong, "phong")] {
        let r = analyze_mach_bands::analyze(
            &analyze_mach_bands::Input {
                scene: mach_scene.clone(),
                options: base.with_shading(shading),
            },
            &analyze_mach_bands::Config::DEFAULT,
        )
        .with_context(|| format!("mach-bands on {}, {name}", m.name))?;
        let a = agreement(&r);
        let sentence = agreement_sentence(name, &a);
        sentences.push(sentence.clone());
        let rows = compared_per_edge(&r);
        let mut table = Table::new([
            "edge (vertices)",
            "crossings compared",
            "C1 measured (mean, /px)",
            "C1 predicted (mean, /px)",
            "largest |difference| C1",
            "largest difference / bound",
        ]);
        let mut listed = Vec::new();
        for e in rows.iter().take(LISTED) {
            let v = r.edges[e.edge].vertices;
            table.row([
                format!("{}–{}", v[0], v[1]),
                e.count.to_string(),
                num(e.measured_mean),
                num(e.predicted_mean),
                num(e.diff_max),
                num(e.ratio_max),
            ]);
            listed.push(json!({
                "vertices": v,
                "compared": e.count,
                "c1_mean": e.measured_mean,
                "predicted_c1_mean": e.predicted_mean,
                "c1_diff_max": e.diff_max,
                "c1_diff_rel_max": e.ratio_max,
            }));
        }
        sec.push(Block::Para(format!(
            "{} shading at {} px, the {} edges with the largest mean slope jumps over their \
             compared crossings (those fitted over at least {COMPARE_MIN_SIDE_PX} pixels on each \
             side); every column is taken over those crossings, and the bound is the larger of \
             {} % and {} of the predicted jump.",
            if shading == Shading::Gouraud {
                "Gouraud"
            } else {
                "Phong"
            },
            MACH_SCALE * size,
            listed.len(),
            PREDICTION_REL_TOL * 100.0,
            num(PREDICTION_ABS_FLOOR)
        )));
        sec.push(Block::Table(table));
        sec.push(Block::Para(sentence));
        mach_metrics.insert(
            name.into(),
            json!({
                "image_size": MACH_SCALE * size,
                "edges": r.edges.len(),
                "crossings": r.counts.crossings,
                "compared": a.compared,
                "within": a.within,
                "worst_ratio": a.worst_ratio,
                "listed": listed,
            }),
        );
    }
    sec.push(Block::Note(
        "Phong's profile bends fastest next to the highlight and at the shadow terminator: \
         near the highlight the fits are cut short to the pixels a quartic follows, and a \
         terminator within about 2 px of an edge is a kink no fit can see, so not every Phong \
         crossing is within the bound (docs/model.md §4.1)."
            .into(),
    ));

    // Attribution.
    sec.push(Block::Heading(
        "Error attributed to edges and vertices".into(),
    ));
    let at = analyze_attribution::analyze(
        &analyze_attribution::Input {
            scene: scene.clone(),
            options: base,
            reference: None,
        },
        &analyze_attribution::Config::DEFAULT,
    )
    .with_context(|| format!("attribution on {}", m.name))?;
    let cfg = at.config;
    let mut figures = Vec::new();
    let mut at_metrics = serde_json::Map::new();
    for s in &at.shadings {
        let rel = format!("edges/{}-attribution-{}.png", m.slug(), s.shading);
        heatmap_png(&ctx.path(&rel), at.width, at.height, &s.heat, None)?;
        figures.push(Figure::new(
            rel,
            format!(
                "{}: each pixel coloured by the FLIP error of the edge or vertex it is given to",
                s.shading
            ),
        ));
        sec.push(Block::Para(s.sentence(&cfg)));
        let mut table = Table::new(["edge (vertices)", "error (FLIP sum)", "share", "pixels"]);
        for e in s.edges.iter().take(LISTED) {
            table.row([
                format!("{}–{}", e.vertices[0], e.vertices[1]),
                num(e.error),
                format!("{:.2} %", 100.0 * e.share),
                e.pixels.to_string(),
            ]);
        }
        sec.push(Block::Table(table));
        at_metrics.insert(
            s.shading.into(),
            json!({
                "flip_mean": s.flip_mean,
                "error_total": s.error_total,
                "error_edges": s.error_edges,
                "error_vertices": s.error_vertices,
                "error_background": s.error_background,
                "edge_count": s.edge_count,
                "edges_for_share": s.edges_for_share,
                "top_edges_share": s.top_edges_share,
                "cumulative_share": cumulative(s, s.edges_for_share.max(cfg.top) + 1),
                "sentence": s.sentence(&cfg),
                "top_edges": s.edges.iter().take(LISTED).map(|e| json!({
                    "vertices": e.vertices, "error": e.error, "share": e.share, "pixels": e.pixels,
                })).collect::<Vec<_>>(),
            }),
        );
    }
    sec.push(Block::Figures(figures));
    Ok(SectionOut {
        section: sec,
        metrics: json!({
            "mesh": m.name,
            "mach_bands": Value::Object(mach_metrics),
            "mach_sentences": sentences,
            "attribution": {
                "share": cfg.share,
                "top": cfg.top,
                "reference": at.reference,
                "shadings": Value::Object(at_metrics),
            },
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::super::{MeshSource, Plan, Settings};
    use super::*;
    use std::path::Path;

    /// Numbers in a sentence, in order (a leading "−" or "-" kept).
    fn numbers(s: &str) -> Vec<f64> {
        let mut out = Vec::new();
        let mut cur = String::new();
        for ch in s.chars().chain(std::iter::once(' ')) {
            if ch.is_ascii_digit() || (ch == '.' && !cur.is_empty()) {
                cur.push(ch);
            } else {
                if let Ok(v) = cur.trim_end_matches('.').parse::<f64>() {
                    out.push(v);
                }
                cur.clear();
            }
        }
        out
    }

    #[test]
    fn the_sections_claims_match_its_numbers() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let bunny = MeshSource::file(
            &root.join("fixtures/meshes/bunny.obj"),
            "fixtures/meshes/bunny.obj".into(),
        )
        .expect("bunny");
        let plan = Plan {
            quick: true,
            threads: 1,
            fixtures: vec![bunny],
            user: vec![],
            version: "test".into(),
            command: "test".into(),
        };
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::create_dir_all(dir.path().join("edges")).expect("folder");
        let ctx = Ctx {
            dir: dir.path(),
            settings: Settings::for_mode(true),
            plan: &plan,
        };
        let out = run(&ctx).expect("section");
        let m = &out.metrics;
        // Attribution: "N of M edges carry S % ...; the top T carry P %".
        let share = m["attribution"]["share"].as_f64().unwrap();
        for (name, s) in m["attribution"]["shadings"].as_object().unwrap() {
            let n = s["edges_for_share"].as_u64().unwrap() as usize;
            let count = s["edge_count"].as_u64().unwrap() as usize;
            let cum: Vec<f64> = s["cumulative_share"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            // N is the fewest edges reaching the share.
            assert!(cum[n - 1] >= share, "{name}: {cum:?}");
            if n >= 2 {
                assert!(cum[n - 2] < share, "{name}: {cum:?}");
            }
            let top = m["attribution"]["top"].as_u64().unwrap() as usize;
            let top_share = s["top_edges_share"].as_f64().unwrap();
            assert!((cum[top.min(count) - 1] - top_share).abs() < 1e-12);
            let sentence = s["sentence"].as_str().unwrap();
            let got = numbers(sentence);
            assert_eq!(got[0] as usize, n, "{sentence}");
            assert_eq!(got[1] as usize, count, "{sentence}");
            assert_eq!(got[2], (100.0 * share).round(), "{sentence}");
            assert_eq!(got[3] as usize, top.min(count), "{sentence}");
            assert!(
                (got[4] - 100.0 * top_share).abs() <= 0.05 + 1e-9,
                "{sentence}"
            );
            let parts = ["error_edges", "error_vertices", "error_background"]
                .iter()
                .map(|k| s[k].as_f64().unwrap())
                .sum::<f64>();
            let total = s["error_total"].as_f64().unwrap();
            assert!((parts - total).abs() <= 1e-9 * total.max(1.0));
            // The page shows the sentence.
            let shown = out
                .section
                .blocks
                .iter()
                .any(|b| matches!(b, Block::Para(p) if p == sentence));
            assert!(shown, "{name}: the sentence is on the page");
        }
        // Predicted against measured: "W of C compared crossings within the bound".
        for (i, name) in ["gouraud", "phong"].iter().enumerate() {
            let s = &m["mach_bands"][name];
            let sentence = m["mach_sentences"][i].as_str().unwrap();
            let got = numbers(sentence);
            assert_eq!(got[0] as u64, s["within"].as_u64().unwrap(), "{sentence}");
            assert_eq!(got[1] as u64, s["compared"].as_u64().unwrap(), "{sentence}");
            assert!(
                s["compared"].as_u64().unwrap() > 0,
                "{name}: nothing compared"
            );
            // Every listed edge's worst ratio is at most the section's worst.
            let worst = s["worst_ratio"].as_f64().unwrap();
            for e in s["listed"].as_array().unwrap() {
                assert!(e["c1_diff_rel_max"].as_f64().unwrap() <= worst * (1.0 + 1e-12));
                // The means and the difference are over the same crossings, so the means can
                // differ by no more than the largest difference.
                let gap = (e["c1_mean"].as_f64().unwrap()
                    - e["predicted_c1_mean"].as_f64().unwrap())
                .abs();
                assert!(
                    gap <= e["c1_diff_max"].as_f64().unwrap() * (1.0 + 1e-9) + 1e-15,
                    "{name}: {e}"
                );
            }
        }
        // Gouraud's profile is piecewise rational: every compared crossing is within the bound.
        let g = &m["mach_bands"]["gouraud"];
        assert_eq!(g["within"], g["compared"]);
    }
}
