//! The normal matrix: why a non-uniform scale must transform normals by the inverse transpose,
//! shown on the lecture notes' `scale (4,1,1)` example (a UV sphere stretched into an
//! ellipsoid). Invariant: files go under `normal-matrix/` only.

use super::common::{scene_with, view_for};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Section, Table, num};
use anyhow::{Context, Result};
use glam::{DVec3, Vec3};
use serde_json::json;
use shadelab_core::{Mesh, RenderOptions, Shading, Transform};

/// The mesh stretched.
const MESH: &str = "uv-sphere-32x16";

/// The notes' non-uniform scale.
const SCALE: Vec3 = Vec3::new(4.0, 1.0, 1.0);

/// The job of this section.
pub fn job() -> Job {
    Job {
        id: "normal-matrix".into(),
        label: "normal matrix".into(),
        run: Box::new(run),
    }
}

/// Angle (°) between two directions, in f64 (atan2 of the cross and dot products).
fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    let (a, b) = (a.normalize(), b.normalize());
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

/// `mesh` with its positions scaled by `SCALE` and its normals mapped by `f`.
fn stretched(mesh: &Mesh, f: impl Fn(Vec3) -> Vec3) -> Result<Mesh> {
    let positions: Vec<Vec3> = mesh.positions.iter().map(|&p| p * SCALE).collect();
    let faces: Vec<Vec<u32>> = mesh.faces().map(|f| f.to_vec()).collect();
    let normals = mesh.normals.iter().map(|&n| f(n).normalize()).collect();
    Ok(Mesh::new(positions, &faces)?.with_normals(normals)?)
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let size = ctx.settings.size;
    let mut sec = Section::new("normal-matrix", "The normal matrix");
    sec.para(
        "The lecture notes' example: a sphere drawn with `scale (4,1,1)`. Positions map by the \
         model matrix M, and so do tangent vectors t; a normal n must stay perpendicular to \
         them, and (M⁻ᵀ n)·(M t) = n·t = 0, so normals map by the inverse transpose M⁻ᵀ (then \
         renormalised). Mapping them by M itself tilts them toward the stretched axis: on the \
         ellipsoid x²/16 + y² + z² = 1 the true normal at (x, y, z) is ∝ (x/16, y, z), M n gives \
         ∝ (x, y, z) (the sphere's radial direction, stretched), M⁻ᵀ n gives the true one. \
         The table measures both against the ellipsoid's normal at every vertex; the renders \
         show Phong shading of the mesh with each set of normals, and of the unscaled sphere \
         drawn through the scene graph with the scale as its transform (the renderer applies \
         the normal matrix itself).",
    );
    let g = shadelab_mesh::generate::generate(MESH)?;
    let inv = 1.0 / SCALE;
    let wrong = stretched(&g.mesh, |n| n * SCALE)?;
    let right = stretched(&g.mesh, |n| n * inv)?;
    // The analytic normal of the ellipsoid at each stretched vertex.
    let truth: Vec<DVec3> = right
        .positions
        .iter()
        .map(|p| p.as_dvec3() / (SCALE.as_dvec3() * SCALE.as_dvec3()))
        .collect();
    let errors = |m: &Mesh| -> shadelab_core::stats::Summary {
        shadelab_core::stats::summarize(
            m.normals
                .iter()
                .zip(&truth)
                .map(|(n, t)| angle_deg(n.as_dvec3(), *t)),
        )
    };
    let (ew, er) = (errors(&wrong), errors(&right));
    let mut t = Table::new([
        "normals transformed by",
        "mean angle to the ellipsoid's normal (°)",
        "max (°)",
    ]);
    t.row(["M (wrong)".to_string(), num(ew.mean), num(ew.max)]);
    t.row([
        "M⁻ᵀ (the normal matrix)".to_string(),
        num(er.mean),
        num(er.max),
    ]);
    sec.push(Block::Table(t));

    let mut v = view_for(MESH, size);
    v.shading = Shading::Phong;
    v.to_eye = Vec3::new(0.3, 0.4, 1.0);
    let s_wrong = scene_with(&wrong, &v)?;
    let s_right = scene_with(&right, &v)?;
    // The same camera, the unscaled sphere, the scale in the scene graph.
    let mut s_graph = s_right.clone();
    s_graph.meshes[0] = g.mesh.clone();
    s_graph.graph.nodes[0].transform = Transform::Trs {
        translate: Vec3::ZERO,
        axis: Vec3::Z,
        angle: 0.0,
        scale: SCALE,
    };
    let opts = RenderOptions::DEFAULT.with_shading(Shading::Phong);
    let mut figs = Vec::new();
    let mut outs = Vec::new();
    for (scene, stem, what) in [
        (&s_wrong, "wrong", "normals by M (wrong)"),
        (&s_right, "right", "normals by M⁻ᵀ"),
        (&s_graph, "graph", "scale as the node's transform"),
    ] {
        let out = ctx
            .render(scene, &opts)
            .with_context(|| format!("normal matrix: {what}"))?;
        figs.push(ctx.write_render(
            &format!("normal-matrix/ellipsoid-{stem}.png"),
            &out.fb,
            &format!("{MESH} × (4, 1, 1), Phong, {what}"),
        )?);
        outs.push(out);
    }
    sec.push(Block::Figures(figs));
    let diff = |a: &shadelab_core::Framebuffer, b: &shadelab_core::Framebuffer| -> f64 {
        a.color
            .iter()
            .zip(&b.color)
            .map(|(p, q)| {
                (shadelab_core::buffers::luminance(*p) - shadelab_core::buffers::luminance(*q))
                    .abs() as f64
            })
            .fold(0.0, f64::max)
    };
    let (d_wrong, d_graph) = (
        diff(&outs[0].fb, &outs[1].fb),
        diff(&outs[2].fb, &outs[1].fb),
    );
    sec.para(format!(
        "Largest luminance difference from the render with the right normals: {} with the \
         normals mapped by M, {} for the scene-graph render (the renderer's normal matrix), \
         which is {}.",
        num(d_wrong),
        num(d_graph),
        if d_graph <= GRAPH_MATCH {
            "the same shading to float rounding"
        } else {
            "not the same shading"
        }
    ));
    Ok(SectionOut {
        section: sec,
        metrics: json!({
            "mesh": MESH,
            "scale": [SCALE.x, SCALE.y, SCALE.z],
            "wrong_normals_deg": { "mean": ew.mean, "max": ew.max },
            "right_normals_deg": { "mean": er.mean, "max": er.max },
            "max_luminance_diff_wrong": d_wrong,
            "max_luminance_diff_graph": d_graph,
        }),
    })
}

/// The scene-graph render and the pre-transformed mesh differ only by f32 rounding of the
/// transformed positions and normals (a few ulps of a unit value, amplified by a specular
/// exponent); above this they shade differently.
const GRAPH_MATCH: f64 = 1e-3;
