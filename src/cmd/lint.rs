//! `shadelab lint MESH.obj`: every mesh-level check at once (T-junctions, zero-area and sliver
//! faces, duplicate vertices, non-manifold and boundary edges, unrepresentative normals,
//! faceting at a screen size), printed as compiler-style diagnostics with a summary line.
//! Exit status: 0 when no finding reaches `--deny` (default: error), 1 when one does (a file
//! that cannot be read as a mesh is an error finding), 2 for usage errors and unreadable files.

use anyhow::{Result, bail};
use shadelab_lint::{Check, Finding, LintConfig, LintReport, Severity, lint, lint_obj};
use shadelab_mesh::obj::{NormalsSource, ObjError, load_obj, obj_to_string};
use shadelab_mesh::repair::split_t_junctions;
use shadelab_report::output::{guard_inputs, write_atomic};
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `shadelab lint`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The mesh (OBJ).
    pub mesh: PathBuf,
    /// Print the findings as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the mesh with its T-junctions repaired (edges split, faces retriangulated) as OBJ;
    /// the exit status then judges the repaired mesh.
    #[arg(long, value_name = "OUT.obj")]
    pub fix: Option<PathBuf>,
    /// Allow --fix to overwrite the input file.
    #[arg(long)]
    pub force: bool,
    /// Screen radius (pixels) the mesh is drawn at, for the faceting check.
    #[arg(long, value_name = "R", default_value_t = LintConfig::DEFAULT.screen_radius_px)]
    pub screen_radius_px: f64,
    /// Silhouette deviation (pixels) the faceting check tolerates.
    #[arg(long, value_name = "PX", default_value_t = LintConfig::DEFAULT.faceting_tolerance_px)]
    pub faceting_tol_px: f64,
    /// Exit with status 1 when a finding reaches this level: error, warning or note.
    #[arg(long, value_name = "LEVEL", default_value = "error")]
    pub deny: String,
    /// Findings listed per check (the counts are always complete).
    #[arg(long, value_name = "N", default_value_t = LintConfig::DEFAULT.max_listed)]
    pub max_listed: usize,
    /// Weld tolerance relative to the bounding-box diagonal.
    #[arg(long, default_value_t = LintConfig::DEFAULT.weld_rel_tol)]
    pub weld_tol: f32,
    /// T-junction tolerance relative to the edge length.
    #[arg(long, default_value_t = LintConfig::DEFAULT.t_junction_rel_tol)]
    pub t_junction_tol: f32,
    /// Smallest angle (degrees) below which a triangle is a sliver.
    #[arg(long, value_name = "DEG", default_value_t = LintConfig::DEFAULT.sliver_min_angle_deg)]
    pub sliver_angle_deg: f64,
    /// Angle (degrees) from every incident face beyond which a vertex normal is unrepresentative.
    #[arg(long, value_name = "DEG", default_value_t = LintConfig::DEFAULT.normal_disagreement_deg)]
    pub normal_angle_deg: f64,
}

/// Check the flags into a plan before any work, naming the bad flag.
fn plan(a: &Args) -> Result<(LintConfig, Severity)> {
    let Some(deny) = Severity::parse(&a.deny) else {
        bail!("--deny must be error, warning or note, got {:?}", a.deny);
    };
    for (flag, v) in [
        ("--weld-tol", a.weld_tol),
        ("--t-junction-tol", a.t_junction_tol),
    ] {
        if !(v.is_finite() && (0.0..1.0).contains(&v)) {
            bail!("{flag}: expected a relative tolerance in [0, 1), got {v}");
        }
    }
    if !(a.screen_radius_px.is_finite() && a.screen_radius_px > 0.0) {
        bail!(
            "--screen-radius-px must be a positive number of pixels, got {}",
            a.screen_radius_px
        );
    }
    if !(a.faceting_tol_px.is_finite() && a.faceting_tol_px > 0.0) {
        bail!(
            "--faceting-tol-px must be a positive number of pixels, got {}",
            a.faceting_tol_px
        );
    }
    for (flag, v, hi) in [
        ("--sliver-angle-deg", a.sliver_angle_deg, 60.0),
        ("--normal-angle-deg", a.normal_angle_deg, 180.0),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= hi) {
            bail!("{flag} must be in (0, {hi}] degrees, got {v}");
        }
    }
    Ok((
        LintConfig {
            weld_rel_tol: a.weld_tol,
            t_junction_rel_tol: a.t_junction_tol,
            sliver_min_angle_deg: a.sliver_angle_deg,
            normal_disagreement_deg: a.normal_angle_deg,
            screen_radius_px: a.screen_radius_px,
            faceting_tolerance_px: a.faceting_tol_px,
            max_listed: a.max_listed,
        },
        deny,
    ))
}

/// Run `shadelab lint`.
pub fn run(a: Args) -> Result<ExitCode> {
    let (cfg, deny) = plan(&a)?;
    let file = a.mesh.display().to_string();
    if let Some(out) = &a.fix {
        guard_inputs(out, &[&a.mesh], a.force)?;
    }
    // An unreadable file is an I/O error (status 2), reported in the same form.
    if let Err(e) = std::fs::metadata(&a.mesh).and_then(|m| {
        if m.is_dir() {
            Err(std::io::Error::other("it is a folder, not a file"))
        } else {
            Ok(())
        }
    }) {
        let f = Finding::new(Check::InvalidInput, format!("cannot read {file}: {e}"));
        emit(
            &a,
            &file,
            &LintReport::from_findings(vec![f], &cfg),
            None,
            None,
        );
        return Ok(ExitCode::from(2));
    }
    let loaded = match load_obj(&a.mesh) {
        Ok(l) => l,
        Err(e) => {
            // The location line names the file; the message says what is wrong.
            let (line, message) = match &e {
                ObjError::Line { line, message, .. } => (Some(*line), message.clone()),
                ObjError::Parse { message, .. } | ObjError::Empty { message, .. } => {
                    (None, message.clone())
                }
                ObjError::Invalid { source, .. } => (None, source.to_string()),
            };
            let mut f = Finding::new(Check::InvalidInput, message);
            f.value = line.map(|l| l as f64);
            let report = LintReport::from_findings(vec![f], &cfg);
            let lines = line.map(|l| Lines {
                invalid_line: Some(l),
            });
            emit(&a, &file, &report, lines.as_ref(), None);
            return Ok(ExitCode::from(1));
        }
    };
    let mesh = &loaded.mesh;
    let report = lint_obj(&loaded, &cfg);
    if !a.json {
        for w in &loaded.warnings {
            println!("warning: {file}: {w}");
        }
    }
    let mut status_report = None;
    let mut fix_line = None;
    if let Some(out) = &a.fix {
        let r = split_t_junctions(mesh, &cfg.topology());
        write_atomic(out, obj_to_string(&r.mesh).as_bytes())?;
        let after = lint(&r.mesh, &cfg);
        fix_line = Some(format!(
            "fixed: split {} edges at {} T-vertices, retriangulated {} faces -> {}; after the \
             fix: {}",
            r.split_edges,
            r.inserted,
            r.retriangulated_faces,
            out.display(),
            counts_phrase(&after)
        ));
        status_report = Some(after);
    }
    if loaded.normals == NormalsSource::ComputedAreaWeighted && !a.json {
        println!(
            "note: {file} has no normals (vn); the normal checks judge area-weighted averages"
        );
    }
    emit(&a, &file, &report, None, fix_line.as_deref());
    let judged = status_report.as_ref().unwrap_or(&report);
    Ok(if judged.reaches(deny) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// Where a load error is in the file.
#[derive(Default)]
struct Lines {
    /// The line a load error names.
    invalid_line: Option<usize>,
}

fn plural(n: usize, word: &str) -> String {
    format!("{n} {word}{}", if n == 1 { "" } else { "s" })
}

fn counts_phrase(r: &LintReport) -> String {
    format!(
        "{}, {}, {}",
        plural(r.errors, "error"),
        plural(r.warnings, "warning"),
        plural(r.notes, "note")
    )
}

fn emit(a: &Args, file: &str, r: &LintReport, lines: Option<&Lines>, fix: Option<&str>) {
    if a.json {
        let mut v = serde_json::to_value(r).unwrap_or_default();
        if let Some(obj) = v.as_object_mut() {
            obj.insert("file".into(), file.into());
            if let Some(f) = fix {
                obj.insert("fix".into(), f.into());
            }
        }
        println!(
            "{}",
            serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into())
        );
        return;
    }
    let mut shown_per_check: HashMap<Check, usize> = HashMap::new();
    for f in &r.findings {
        *shown_per_check.entry(f.check).or_default() += 1;
        println!("{}", f.headline());
        println!("  --> {}", location(file, f, lines));
        if let Some(p) = f.position {
            // The vertex the finding is about (the T-vertex, the flagged vertex): its `v`
            // record, with the loaded mesh's internal id beside it.
            match (f.vertex_records.first(), f.vertices.first()) {
                (Some(rec), Some(v)) => println!(
                    "   = at ({}, {}, {}): vertex {rec} (`v` record {rec}; internal id {v})",
                    p[0], p[1], p[2]
                ),
                _ => println!("   = at ({}, {}, {})", p[0], p[1], p[2]),
            }
        }
    }
    for c in &r.counts {
        if c.count > c.listed {
            println!(
                "{}[{}]: … and {} more (listing {}; raise --max-listed)",
                c.severity.name(),
                c.check.code(),
                c.count - c.listed,
                c.listed
            );
        }
    }
    let by_check: Vec<String> = r
        .counts
        .iter()
        .map(|c| format!("{} {}", c.check.code(), c.count))
        .collect();
    let detail = if by_check.is_empty() {
        "clean".to_string()
    } else {
        by_check.join(", ")
    };
    if r.faces > 0 {
        let fc = &r.faceting;
        println!(
            "faceting: largest smooth turn {:.2}° -> {:.3} px at a {} px radius (tolerance {} px: \
             turns up to {:.2}°)",
            fc.max_turn_deg,
            fc.max_deviation_px,
            fc.screen_radius_px,
            fc.tolerance_px,
            fc.max_turn_ok_deg
        );
    }
    if let Some(f) = fix {
        println!("{f}");
    }
    if r.counts.iter().any(|c| c.check == Check::InvalidInput) {
        println!(
            "summary: {file}: {} ({detail}); the mesh was not checked",
            counts_phrase(r)
        );
    } else {
        println!(
            "summary: {file}: {} ({detail}); {} vertices, {} faces, {} triangles",
            counts_phrase(r),
            r.vertices,
            r.faces,
            r.triangles
        );
    }
}

/// `file:LINE (face k)` for a face finding, `file:LINE (vertex k)` for a vertex one.
fn location(file: &str, f: &Finding, lines: Option<&Lines>) -> String {
    if f.check == Check::InvalidInput {
        return match lines.and_then(|l| l.invalid_line) {
            Some(line) => format!("{file}:{line}"),
            None => file.to_string(),
        };
    }
    let at = |l: Option<u32>| l.map_or(file.to_string(), |l| format!("{file}:{l}"));
    if let (Some(&face), false) = (f.face_numbers.first(), f.check.is_about_a_vertex()) {
        return format!("{} (face {face})", at(f.line));
    }
    if let Some(&v) = f.vertex_records.first() {
        return format!("{} (vertex {v})", at(f.line));
    }
    file.to_string()
}
