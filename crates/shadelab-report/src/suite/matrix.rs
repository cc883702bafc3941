//! Every analyzer on one mesh (a fixture or the user's), in its default scene: the headline
//! number of each, for the "every analyzer on every fixture" table and the user-mesh sections.
//! An analyzer that does not apply (no analytic surface for the silhouette, no highlight) gives
//! a note, not a failure. Invariant: writes no files.

use super::common::{MeshSource, options_of, pruned, scene_of};
use super::{Ctx, Job, SectionOut};
use crate::page::{Block, Section, Table, num};
use anyhow::Result;
use serde_json::{Map, Value, json};
use shadelab_core::RenderOptions;
use shadelab_core::Shading;

/// Column headers of [`cells`].
pub const HEADER: [&str; 9] = [
    "mesh",
    "flat max |C0|",
    "Gouraud max |C1| (px⁻¹)",
    "highlight loss (closed form, light at the viewer)",
    "silhouette dev. px (r(1 − cos π/N), UV sphere seen along its axis or square to a meridian)",
    "affine error / range (bound)",
    "rotation range, scanline",
    "T-vertices (max jump)",
    "normals: flagged / error °",
];

/// The headline numbers of every analyzer on `m`, as table cells, JSON, and notes.
pub fn analyze_all(ctx: &Ctx, m: &MeshSource) -> Result<(Vec<String>, Value, Vec<String>)> {
    let size = ctx.settings.size;
    let scene = scene_of(m, size)?;
    let options = options_of(m, size);
    let mut notes = Vec::new();
    let mut json = Map::new();
    let mut cells = vec![m.name.clone()];
    // An analyzer's error may already begin with its name ("highlights: no visible pixel …"):
    // the note names it once.
    let mut note = |what: &str, e: String| {
        let e = e.strip_prefix(&format!("{what}: ")).unwrap_or(&e);
        notes.push(format!("{}: {what}: {e}", m.name))
    };

    // Mach bands on the flat and Gouraud renders.
    let mach = |shading| {
        analyze_mach_bands::analyze(
            &analyze_mach_bands::Input {
                scene: scene.clone(),
                options: RenderOptions {
                    threads: 1,
                    ..options.with_shading(shading)
                },
            },
            &analyze_mach_bands::Config::DEFAULT,
        )
    };
    match (mach(Shading::Flat), mach(Shading::Gouraud)) {
        (Ok(f), Ok(g)) => {
            cells.push(num(f.c0_jump_max));
            cells.push(num(g.c1_jump_max));
            json.insert(
                "mach_bands".into(),
                json!({
                    "flat_c0_jump_max": f.c0_jump_max,
                    "gouraud_c1_jump_max": g.c1_jump_max,
                    "gouraud_perceived_band_max": g.perceived_band_max,
                }),
            );
        }
        (f, g) => {
            for e in [f.err(), g.err()].into_iter().flatten() {
                note("mach bands", e.to_string());
            }
            cells.extend(["–".into(), "–".into()]);
        }
    }
    // Highlights.
    match analyze_highlights::analyze(
        &analyze_highlights::Input {
            scene: scene.clone(),
            options,
        },
        &analyze_highlights::Config::DEFAULT,
    ) {
        Ok(h) => {
            let pred = h.comparison.prediction.as_ref().map(|p| p.predicted_loss);
            // 1 − cos^n(2δ) is exact only with the light at the viewer (R·V = cos 2α) and
            // normals of the analytic surface at the vertices: anywhere else it is not shown.
            let off = light_off_view_deg(&scene);
            let inside = off.is_some_and(|d| d < AT_VIEWER_DEG) && m.input.surface.is_some();
            cells.push(match (inside, pred) {
                (true, Some(p)) => format!("{} ({})", num(h.peak_loss), num(p)),
                _ => num(h.peak_loss),
            });
            if pred.is_some() && !inside {
                note(
                    "highlight closed form not shown",
                    format!(
                        "1 − cos^n(2δ) holds with the light at the viewer and analytic vertex \
                         normals; {}{}",
                        match off {
                            Some(d) =>
                                format!("here the light is {}° from the view direction", num(d)),
                            None => "here the light is not a single directional light".into(),
                        },
                        if m.input.surface.is_none() {
                            " and the normals are not those of an analytic surface"
                        } else {
                            ""
                        }
                    ),
                );
            }
            json.insert(
                "highlights".into(),
                json!({ "peak_loss": h.peak_loss, "predicted_loss": pred }),
            );
        }
        Err(e) => {
            note("highlights", e.to_string());
            cells.push("–".into());
        }
    }
    // Silhouette (needs the analytic surface).
    match analyze_silhouette::analyze(
        &analyze_silhouette::Input {
            name: m.name.clone(),
            scene: scene.clone(),
            options,
            surface: m.input.surface,
            reference: None,
        },
        &analyze_silhouette::Config::single(),
    ) {
        Ok(s) => {
            // r(1 − cos(π/N)) holds where the outline is a regular N-gon inscribed in the
            // circle (`uv_outline_is_regular`). Other surfaces and views are outside it.
            let axis = scene
                .camera
                .to_viewer(glam::Vec3::ZERO)
                .dot(glam::Vec3::Y)
                .abs();
            let inside = scene.camera.is_orthographic()
                && uv_outline_is_regular(&m.name, scene.camera.to_viewer(glam::Vec3::ZERO));
            cells.push(match (inside, s.closed_form_px) {
                (true, Some(c)) => format!("{} ({})", num(s.max_deviation_px), num(c)),
                _ => num(s.max_deviation_px),
            });
            if s.closed_form_px.is_some() && !inside {
                note(
                    "silhouette closed form not shown",
                    format!(
                        "r(1 − cos(π/N)) is the outline of a UV sphere seen along its axis (the \
                         equator's N-gon) or, with R = N/2 rings, from its equatorial plane \
                         square to a meridian of vertices (the meridian's 2R-gon); this is {} \
                         seen {}° from {}",
                        m.name,
                        num(axis.clamp(-1.0, 1.0).acos().to_degrees() as f64),
                        if m.name.starts_with("uv-sphere-") {
                            "its axis"
                        } else {
                            "the Y axis, and not a UV sphere (its outline is no regular N-gon)"
                        }
                    ),
                );
            }
            json.insert(
                "silhouette".into(),
                json!({ "max_deviation_px": s.max_deviation_px, "closed_form_px": s.closed_form_px }),
            );
        }
        Err(e) => {
            note("silhouette", e.to_string());
            cells.push("–".into());
        }
    }
    // Perspective distortion, through a 40° perspective camera.
    let mut v = super::common::view_for(&m.name, size);
    v.fovy_deg = Some(40.0);
    match super::common::scene_with(&m.input.mesh, &v).and_then(|s| {
        analyze_perspective::analyze(
            &analyze_perspective::Input {
                name: m.name.clone(),
                scene: s,
                options: v.render_options(),
            },
            &analyze_perspective::Config::DEFAULT,
        )
        .map_err(anyhow::Error::from)
    }) {
        Ok(p) => {
            cells.push(format!(
                "{} ({})",
                num(p.max_normalized_error),
                num(p.closed_form_at_max_rho)
            ));
            json.insert(
                "perspective".into(),
                json!({
                    "max_normalized_error": p.max_normalized_error,
                    "closed_form_at_max_rho": p.closed_form_at_max_rho,
                    "max_rho": p.max_rho,
                    "bound_violations": p.bound_violations,
                }),
            );
        }
        Err(e) => {
            note("perspective", e.to_string());
            cells.push("–".into());
        }
    }
    // Rotation dependence at the face centroids, 8 frames over a half turn.
    match analyze_rotation::analyze(
        &analyze_rotation::Input {
            name: m.name.clone(),
            scene: scene.clone(),
            options,
            points: None,
        },
        &analyze_rotation::Config {
            angles: 8,
            sweep_deg: 180.0,
            ..analyze_rotation::Config::DEFAULT
        },
    ) {
        Ok(r) => {
            let scan = r.modes.iter().find(|x| x.mode == "scanline");
            cells.push(scan.map_or("–".into(), |s| num(s.max_range)));
            json.insert(
                "rotation".into(),
                json!({
                    "max_range": r.max_range,
                    "split_disagreement": r.split_disagreement,
                    "scanline_max_range": scan.map(|s| s.max_range),
                }),
            );
        }
        Err(e) => {
            note("rotation", e.to_string());
            cells.push("–".into());
        }
    }
    Ok((cells, Value::Object(json), notes))
}

/// A light within this angle of the view direction counts as at the viewer (the highlight
/// closed form's condition; f32 directions are unit to ~1e-7).
const AT_VIEWER_DEG: f64 = 1e-3;

/// Angle (°) between the scene's one directional light and the direction toward an orthographic
/// viewer; `None` for any other lighting.
fn light_off_view_deg(scene: &shadelab_core::Scene) -> Option<f64> {
    let [light] = scene.lighting.lights.as_slice() else {
        return None;
    };
    let shadelab_core::LightKind::Directional { to_light } = light.kind else {
        return None;
    };
    if !scene.camera.is_orthographic() {
        return None;
    }
    let v = scene
        .camera
        .to_viewer(glam::Vec3::ZERO)
        .as_dvec3()
        .normalize();
    let l = to_light.as_dvec3().normalize();
    Some(v.cross(l).length().atan2(v.dot(l)).to_degrees())
}

/// Whether the orthographic outline of the generator `name` seen from `to_eye` is a regular
/// N-gon inscribed in the circle, so that r(1 − cos(π/N)) is its deviation: a UV sphere seen
/// along its axis (the equator), or with R = N/2 rings seen from the equatorial plane at 90° to
/// a meridian of vertices (that meridian's 2R = N edges).
fn uv_outline_is_regular(name: &str, to_eye: glam::Vec3) -> bool {
    const TOL: f64 = 1e-5;
    let Some((n, r)) = name
        .strip_prefix("uv-sphere-")
        .and_then(|s| s.split_once('x'))
        .and_then(|(a, b)| Some((a.parse::<u32>().ok()?, b.parse::<u32>().ok()?)))
    else {
        return false;
    };
    let v = to_eye.as_dvec3().normalize();
    if v.y.abs() > 1.0 - TOL {
        return true;
    }
    if v.y.abs() > TOL || 2 * r != n {
        return false;
    }
    // The meridian square to the view lies at the view's longitude ± 90°.
    let step = std::f64::consts::TAU / n as f64;
    let lon = v.z.atan2(v.x) + std::f64::consts::FRAC_PI_2;
    let k = lon / step;
    (k - k.round()).abs() * step < TOL
}

/// The job of the fixture table.
pub fn job() -> Job {
    Job {
        id: "every-analyzer".into(),
        label: "every analyzer on every fixture".into(),
        run: Box::new(run),
    }
}

fn run(ctx: &Ctx) -> Result<SectionOut> {
    let mut sec = Section::new("every-analyzer", "Every analyzer on every fixture");
    sec.para(
        "Each fixture in its default scene (orthographic, one directional light, white \
         plastic; a 40° perspective camera for the affine check) through every analyzer, \
         with the closed form in brackets only where the scene meets its conditions (named in \
         the column header); where it does not, the number stands alone and the list below \
         says which condition the scene leaves. The sections above use designed scenes where \
         the closed forms are exact; here the numbers show how large each artifact is on \
         ordinary meshes. The affine bound is an upper bound under any perspective camera.",
    );
    let mut table = Table::new(HEADER);
    let mut metrics = Map::new();
    let mut notes = Vec::new();
    for m in &ctx.plan.fixtures {
        let (mut cells, mut j, n) = analyze_all(ctx, m)?;
        let (extra, ej, en) = mesh_level(ctx, m)?;
        cells.extend(extra);
        if let (Value::Object(a), Value::Object(b)) = (&mut j, ej) {
            a.extend(b);
        }
        table.row(cells);
        metrics.insert(m.name.clone(), j);
        notes.extend(n);
        notes.extend(en);
    }
    sec.push(Block::Table(table));
    if !notes.is_empty() {
        sec.push(Block::Heading(
            "Where an analyzer or a closed form does not apply".into(),
        ));
        sec.push(Block::List(notes));
    }
    Ok(SectionOut {
        section: sec,
        metrics: Value::Object(metrics),
    })
}

/// The analyzers of the later crates that look at the mesh (T-junctions, vertex normals): their
/// two cells, JSON and notes.
pub fn mesh_level(ctx: &Ctx, m: &MeshSource) -> Result<(Vec<String>, Value, Vec<String>)> {
    let scene = scene_of(m, ctx.settings.size)?;
    let options = options_of(m, ctx.settings.size);
    let mut cells = Vec::new();
    let mut json = Map::new();
    let mut notes = Vec::new();
    match analyze_shared_vertices::analyze(
        &analyze_shared_vertices::Input { scene, options },
        &analyze_shared_vertices::Config::DEFAULT,
    ) {
        Ok(r) => {
            cells.push(format!("{} ({})", r.t_vertices, num(r.max_abs_jump)));
            json.insert(
                "shared_vertices".into(),
                json!({
                    "t_vertices": r.t_vertices,
                    "max_abs_jump": r.max_abs_jump,
                    "crack_pixels": r.crack_pixels,
                    "double_hit_pixels": r.double_hit_pixels,
                }),
            );
        }
        Err(e) => {
            notes.push(format!("{}: shared vertices: {e}", m.name));
            cells.push("–".into());
        }
    }
    match analyze_normals::analyze(
        &analyze_normals::Input {
            name: m.name.clone(),
            mesh: m.input.mesh.clone(),
            surface: m.input.surface,
        },
        &analyze_normals::Config::DEFAULT,
    ) {
        Ok(r) => {
            let err = r.given_error.map(|s| s.max.to_degrees());
            cells.push(format!(
                "{} / {}",
                r.flagged_vertices,
                err.map_or("–".into(), num)
            ));
            json.insert(
                "normals".into(),
                json!({
                    "flagged_vertices": r.flagged_vertices,
                    "given_error_max_deg": err,
                    "spread_rad": pruned(&r.spread)?,
                }),
            );
        }
        Err(e) => {
            notes.push(format!("{}: normals: {e}", m.name));
            cells.push("–".into());
        }
    }
    Ok((cells, Value::Object(json), notes))
}
