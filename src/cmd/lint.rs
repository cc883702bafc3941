//! `shadelab lint MESH.obj`: every mesh-level check at once (T-junctions, zero-area and sliver
//! faces, duplicate vertices, non-manifold and boundary edges, unrepresentative normals,
//! faceting at a screen size), printed as compiler-style diagnostics with a summary line.
//! Exit status: 0 when no finding reaches `--deny` (default: error), 1 when one does (a file
//! that cannot be read as a mesh is an error finding), 2 for usage errors and unreadable files.

use super::batch::{self, Shard};
use super::choice::SeverityArg;
use super::io::{ERROR, FINDING, JsonOut, SUCCESS};
use anyhow::{Result, bail};
use shadelab_lint::{Check, Finding, LintConfig, LintReport, Severity, lint, lint_obj};
use shadelab_mesh::obj::{NormalsSource, ObjError, load_obj, obj_to_string};
use shadelab_mesh::repair::split_t_junctions;
use shadelab_report::output::{Deferred, guard_inputs, write_atomic};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `shadelab lint`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Meshes (OBJ) and folders (every `*.obj` below, recursively); `-` reads standard input.
    #[arg(required = true, value_name = "MESH.obj|DIR")]
    pub meshes: Vec<PathBuf>,
    /// Write the findings as JSON to this file (`-`: standard output, and the text diagnostics
    /// are not printed): one object for one mesh, one object per line (JSON lines) for several.
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
    /// Write the mesh with its T-junctions repaired (edges split, faces retriangulated) as OBJ
    /// (`-`: standard output); the exit status then judges the repaired mesh. One mesh only.
    #[arg(long, value_name = "OUT.obj")]
    pub fix: Option<PathBuf>,
    /// Allow --fix to overwrite the input file.
    #[arg(long)]
    pub force: bool,
    /// Take the I-th of N shares (1-based) of the sorted file list (see the README's batch use).
    #[arg(long, value_name = "I/N", value_parser = batch::parse_shard)]
    pub shard: Option<Shard>,
    /// Worker threads over the files (default: every core; the output is the same for any count).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Screen radius (pixels) the mesh is drawn at, for the faceting check.
    #[arg(long, value_name = "R", default_value_t = LintConfig::DEFAULT.screen_radius_px)]
    pub screen_radius_px: f64,
    /// Silhouette deviation (pixels) the faceting check tolerates.
    #[arg(long, value_name = "PX", default_value_t = LintConfig::DEFAULT.faceting_tolerance_px)]
    pub faceting_tol_px: f64,
    /// Exit with status 1 when a finding reaches this level.
    #[arg(long, value_name = "LEVEL", value_enum, default_value_t = SeverityArg::Error)]
    pub deny: SeverityArg,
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
    let deny: Severity = a.deny.into();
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

/// One mesh's outcome: its text diagnostics, its JSON object and its exit status.
struct Linted {
    text: String,
    json: serde_json::Value,
    status: u8,
    report: LintReport,
}

/// Run `shadelab lint`.
pub fn run(a: Args) -> Result<ExitCode> {
    let (cfg, deny) = plan(&a)?;
    let threads = batch::threads(a.threads)?;
    let files = batch::collect_files(&a.meshes, a.shard)?;
    if a.fix.is_some() && (files.len() != 1 || a.meshes.len() != 1) {
        bail!(
            "--fix repairs one mesh; give exactly one mesh file (got {})",
            files.len()
        );
    }
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    if let Some(j) = &a.json {
        outputs.push(("--json", j));
    }
    if let Some(f) = &a.fix {
        outputs.push(("--fix", f));
    }
    super::io::plan_outputs(&outputs)?;
    let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    for (_, out) in &outputs {
        guard_inputs(out, &inputs, a.force && Some(*out) == a.fix.as_deref())?;
    }
    let mut json = JsonOut::new(
        a.json.as_deref(),
        batch::json_inputs(&a.meshes, a.shard, files.len()),
    );
    let color = super::use_color(!json.to_stdout() && std::io::stdout().is_terminal());
    let held = Deferred::begin();
    // --fix writes on this thread (so its rename is held with the JSON's); a batch runs in parallel.
    let results = if a.fix.is_some() {
        vec![lint_file(&a, &cfg, deny, &files[0], color)?]
    } else {
        batch::run(&files, threads, "lint", |f| {
            lint_file(&a, &cfg, deny, f, color)
        })?
        .into_iter()
        .collect::<Result<Vec<_>>>()?
    };
    let mut worst = SUCCESS;
    let (mut errors, mut warnings, mut notes, mut flagged) = (0, 0, 0, 0);
    for r in &results {
        if !json.to_stdout() {
            out!("{}", r.text);
        }
        json.emit(&r.json)?;
        worst = worst.max(r.status);
        errors += r.report.errors;
        warnings += r.report.warnings;
        notes += r.report.notes;
        flagged += usize::from(r.status != SUCCESS);
    }
    let json_to_stdout = json.to_stdout();
    json.finish()?;
    held.commit()?;
    if results.len() > 1 {
        let line = format!(
            "summary: {} meshes: {}, {}, {}; {} at or above --deny {} or unreadable",
            results.len(),
            plural(errors, "error"),
            plural(warnings, "warning"),
            plural(notes, "note"),
            if flagged == 1 {
                "1 mesh".to_string()
            } else {
                format!("{flagged} meshes")
            },
            deny.name()
        );
        if json_to_stdout {
            note!("{line}");
        } else {
            outln!("{line}");
        }
    }
    Ok(ExitCode::from(worst))
}

/// Lint one file into its text, JSON and status (2: unreadable; 1: a finding at or above
/// `deny`, a file that is not a valid mesh included; 0 otherwise).
fn lint_file(
    a: &Args,
    cfg: &LintConfig,
    deny: Severity,
    path: &Path,
    color: bool,
) -> Result<Linted> {
    let file = path.display().to_string();
    let mut text = String::new();
    // An unreadable file is an I/O error (status 2), reported in the same form.
    if path.as_os_str() != "-"
        && let Err(e) = std::fs::metadata(path).and_then(|m| {
            if m.is_dir() {
                Err(std::io::Error::other("it is a folder, not a file"))
            } else {
                Ok(())
            }
        })
    {
        let f = Finding::new(Check::InvalidInput, format!("cannot read {file}: {e}"));
        let report = LintReport::from_findings(vec![f], cfg);
        emit(&mut text, &file, &report, None, None, color);
        return Ok(Linted {
            json: json_of(&file, &report, None),
            text,
            status: ERROR,
            report,
        });
    }
    let loaded = match load_obj(path) {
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
            let report = LintReport::from_findings(vec![f], cfg);
            let lines = line.map(|l| Lines {
                invalid_line: Some(l),
            });
            emit(&mut text, &file, &report, lines.as_ref(), None, color);
            return Ok(Linted {
                json: json_of(&file, &report, None),
                text,
                status: FINDING,
                report,
            });
        }
    };
    let mesh = &loaded.mesh;
    let report = lint_obj(&loaded, cfg);
    for w in &loaded.warnings {
        let _ = writeln!(text, "warning: {file}: {w}");
    }
    let lines: Option<Lines> = None;
    let mut status_report = None;
    let mut fix_line = None;
    if let Some(out) = &a.fix {
        let r = split_t_junctions(mesh, &cfg.topology());
        write_atomic(out, obj_to_string(&r.mesh).as_bytes())?;
        let after = lint(&r.mesh, cfg);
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
    if loaded.normals == NormalsSource::ComputedAreaWeighted {
        let _ = writeln!(
            text,
            "note: {file} has no normals (vn); the normal checks judge area-weighted averages"
        );
    }
    emit(
        &mut text,
        &file,
        &report,
        lines.as_ref(),
        fix_line.as_deref(),
        color,
    );
    let judged = status_report.as_ref().unwrap_or(&report);
    Ok(Linted {
        json: json_of(&file, &report, fix_line.as_deref()),
        text,
        status: if judged.reaches(deny) {
            FINDING
        } else {
            SUCCESS
        },
        report,
    })
}

/// The JSON object of one file: the report's fields, `file`, and `fix` when --fix ran.
fn json_of(file: &str, r: &LintReport, fix: Option<&str>) -> serde_json::Value {
    let mut v = serde_json::to_value(r).unwrap_or_default();
    if let Some(obj) = v.as_object_mut() {
        obj.insert("file".into(), file.into());
        if let Some(f) = fix {
            obj.insert("fix".into(), f.into());
        }
    }
    v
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

/// ANSI SGR codes of a severity's label (bold red, bold yellow, bold cyan).
fn severity_sgr(line: &str) -> Option<&'static str> {
    [("error", "1;31"), ("warning", "1;33"), ("note", "1;36")]
        .into_iter()
        .find(|(name, _)| line.starts_with(name))
        .map(|(_, sgr)| sgr)
}

/// A diagnostic's headline with its `severity[check]` label coloured when `color`.
fn paint(line: &str, color: bool) -> String {
    match (color, severity_sgr(line), line.find(':')) {
        (true, Some(sgr), Some(colon)) => {
            format!("\x1b[{sgr}m{}\x1b[0m{}", &line[..colon], &line[colon..])
        }
        _ => line.to_string(),
    }
}

/// Append one file's diagnostics and summary line to `out`.
fn emit(
    out: &mut String,
    file: &str,
    r: &LintReport,
    lines: Option<&Lines>,
    fix: Option<&str>,
    color: bool,
) {
    macro_rules! w {
        ($($t:tt)*) => {{ let _ = writeln!(out, $($t)*); }};
    }
    let mut shown_per_check: HashMap<Check, usize> = HashMap::new();
    for f in &r.findings {
        *shown_per_check.entry(f.check).or_default() += 1;
        w!("{}", paint(&f.headline(), color));
        w!("  --> {}", location(file, f, lines));
        if let Some(p) = f.position {
            // The vertex the finding is about (the T-vertex, the flagged vertex): its `v`
            // record, with the loaded mesh's internal id beside it.
            match (f.vertex_records.first(), f.vertices.first()) {
                (Some(rec), Some(v)) => w!(
                    "   = at ({}, {}, {}): vertex {rec} (`v` record {rec}; internal id {v})",
                    p[0],
                    p[1],
                    p[2]
                ),
                _ => w!("   = at ({}, {}, {})", p[0], p[1], p[2]),
            }
        }
    }
    for c in &r.counts {
        if c.count > c.listed {
            let more = format!(
                "{}[{}]: … and {} more (listing {}; raise --max-listed)",
                c.severity.name(),
                c.check.code(),
                c.count - c.listed,
                c.listed
            );
            w!("{}", paint(&more, color));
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
        w!(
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
        w!("{f}");
    }
    if r.counts.iter().any(|c| c.check == Check::InvalidInput) {
        w!(
            "summary: {file}: {} ({detail}); the mesh was not checked",
            counts_phrase(r)
        );
    } else {
        w!(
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
