//! Shared vertices / T-junctions (analyze-shared-vertices): the lecture's figure, a large quad
//! beside two small ones whose shared vertex lies on the large quad's edge, lit by a point light
//! above that vertex. Invariant: files go under `shared-vertices/` only.

use super::common::{pruned, scene_with, view_for, vs};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Figure, Section, Table, num};
use crate::plots::{self, LineChart, Mark, Series};
use analyze_shared_vertices::{Config, Input, analyze};
use anyhow::{Context, Result};
use glam::Vec3;
use serde_json::json;
use shadelab_core::{Light, Material, Shading};

/// The generator shown.
const MESH: &str = "t-junction-patch";

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "shared-vertices".into(),
        label: "shared vertices (T-junctions)".into(),
        run: Box::new(run),
    }
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new("shared-vertices", "Shared vertices (T-junctions)");
    sec.para(
        "The lecture's 'shared vertices' problem: a vertex C of the small faces lies on the \
         edge AB of the large face without being its vertex. The large face interpolates \
         along AB from A and B only, the small faces use C's own value, so Gouraud shading \
         jumps there by I(C) − [(1 − t) I(A) + t I(B)], t = |AC|/|AB| (docs/model.md §4); once \
         positions are snapped, C also falls off the line AB and the rasterizer can leave \
         cracks. A point light just above C makes I(C) differ from its neighbours. Phong \
         shading shows no jump here only because the patch is flat: every vertex normal is the \
         same, so the interpolated normals agree on both sides of C whatever the weights, and \
         positions interpolate exactly on a plane. On a curved patch C's normal differs from \
         the mix of A's and B's, and Phong shading jumps at the T-vertex too (by the lighting \
         of that normal difference), as positions off the plane would make it jump under a \
         point light.",
    );
    let g = shadelab_mesh::generate::generate(MESH)?;
    let mut v = view_for(MESH, size);
    v.material = Material::LAMBERT;
    v.ambient = 0.0;
    let mut scene = scene_with(&g.mesh, &v)?;
    // Light above the T-vertex (1, 1, 0).
    scene.lighting.lights = vec![Light::point(Vec3::new(1.0, 1.0, 0.6), Vec3::ONE)];
    let t = ctx.triplet("shared-vertices/patch", &scene, MESH)?;
    sec.push(Block::Figures(t.figures.clone()));
    let gouraud_options = v.render_options().with_shading(Shading::Gouraud);
    let input = Input {
        scene: scene.clone(),
        options: gouraud_options,
    };
    let r = analyze(&input, &Config::DEFAULT).context("shared-vertices analysis")?;
    // The jump as the image shows it: the two pixels either side of the T-edge on C's row.
    let gouraud = &t.outputs[1].fb;
    let mut table = Table::new([
        "T-vertex",
        "t",
        "jump, closed form",
        "jump in the image (adjacent pixels)",
        "rel. diff",
        "crack px",
        "double-hit px",
    ]);
    let mut measured = Vec::new();
    for rec in &r.vertices {
        let image_jump = rec.screen.and_then(|[x, y]| {
            let (xi, yi) = (x.floor() as i64, y.floor() as i64);
            if xi < 1 || yi < 0 || xi as u32 >= gouraud.width || yi as u32 >= gouraud.height {
                return None;
            }
            let lum =
                |x: i64| shadelab_core::buffers::luminance(gouraud.at(x as u32, yi as u32)) as f64;
            // The large face is on the left of the edge x = 1 (it spans [0, 1] × [0, 2]).
            Some(lum(xi) - lum(xi - 1))
        });
        measured.push(image_jump);
        let (m, k, d) = match image_jump {
            Some(m) => {
                let [m, k, d] = vs(m, rec.jump);
                (m, k, d)
            }
            None => ("–".into(), num(rec.jump), "–".into()),
        };
        table.row([
            rec.vertex.to_string(),
            num(rec.t),
            k,
            m,
            d,
            rec.crack_pixels.to_string(),
            rec.double_hit_pixels.to_string(),
        ]);
    }
    sec.push(Block::Table(table));
    sec.push(Block::Para(format!(
        "{} T-vertices on {} edges; largest |jump| {} (luminance), largest normal jump {}°; \
         {} crack and {} double-hit pixels against the repaired mesh ({} vertices inserted by \
         the repair).",
        r.t_vertices,
        r.t_edges,
        num(r.max_abs_jump),
        num(r.max_normal_jump_deg),
        r.crack_pixels,
        r.double_hit_pixels,
        r.repair.inserted
    )));
    if let Some(e) = r.edges.first() {
        let stem = "shared-vertices/plots/jump-along-edge";
        plots::line_chart(
            &ctx.path(stem),
            &LineChart {
                title: format!("jump along the T-edge {}–{}", e.edge[0], e.edge[1]),
                x_label: "s along AB (0 at A)".into(),
                y_label: "small faces − large face (luminance)".into(),
                series: vec![Series::new(
                    "Gouraud jump",
                    e.profile.iter().map(|p| (p[0], p[1])).collect(),
                    Mark::Line,
                )],
                ..Default::default()
            },
        )?;
        sec.push(Block::Figures(vec![
            Figure::new(
                format!("{stem}.svg"),
                "the jump along the edge, zero at A and B",
            )
            .with_link("PNG", format!("{stem}.png")),
        ]));
    }
    for w in &r.warnings {
        sec.push(Block::Note(w.clone()));
    }
    Ok(SectionOut {
        section: sec,
        metrics: json!({ "mesh": MESH, "image_jumps": measured, "report": pruned(&r)? }),
    })
}
