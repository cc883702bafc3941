//! `shadelab report`: every analyzer over the fixture set and the user's meshes, written as a
//! self-contained HTML page, the same content in Markdown, images, plots and `metrics.json`.
//! The report is built in a temporary sibling of `--out` and replaces the old one only when
//! complete.

use anyhow::{Result, bail};
use shadelab_report::progress::Progress;
use shadelab_report::staging::{self, Staging};
use shadelab_report::suite::{self, MeshSource, Plan};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `shadelab report`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder of the report (replaced as a whole when the new report is complete).
    #[arg(long, default_value = "reports/latest")]
    pub out: PathBuf,
    /// A mesh of yours to include (OBJ); may be repeated.
    #[arg(long = "mesh", value_name = "MESH.obj")]
    pub meshes: Vec<PathBuf>,
    /// Smaller images, fewer fixtures and shorter sweeps (well under a minute).
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (the report is byte-identical for any count; default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Folder of fixture meshes (*.obj) to include besides the generators (default: the
    /// repository's fixtures/meshes).
    #[arg(long, value_name = "DIR")]
    pub fixtures: Option<PathBuf>,
}

/// The repository's fixture meshes, if this binary was built from a checkout that has them.
fn default_fixtures() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/meshes");
    p.is_dir().then_some(p)
}

/// The command line that regenerates the report, with no absolute path in it.
fn command_line(a: &Args) -> String {
    let shown = |p: &Path| -> String {
        if p.is_absolute() {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        } else {
            p.display().to_string()
        }
    };
    let mut s = String::from("shadelab report");
    if a.quick {
        s.push_str(" --quick");
    }
    s.push_str(&format!(" --out {}", shown(&a.out)));
    for m in &a.meshes {
        s.push_str(&format!(" --mesh {}", shown(m)));
    }
    s
}

/// Run `shadelab report`.
pub fn run(a: Args) -> Result<ExitCode> {
    let threads = match a.threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    // Validate everything before any work: the destination, then every input.
    staging::check_replaceable(&a.out)?;
    let fixture_dir = match &a.fixtures {
        Some(d) if !d.is_dir() => bail!("--fixtures {}: not a folder", d.display()),
        Some(d) => Some(d.clone()),
        None => default_fixtures(),
    };
    let fixtures = suite::fixture_set(a.quick, fixture_dir.as_deref())?;
    let mut user = Vec::new();
    for m in &a.meshes {
        if !m.is_file() {
            bail!("--mesh {}: no such file", m.display());
        }
        let name = m
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| m.display().to_string());
        user.push(MeshSource::file(m, name)?);
    }
    let plan = Plan {
        quick: a.quick,
        threads,
        fixtures,
        user,
        version: env!("CARGO_PKG_VERSION").to_string(),
        command: command_line(&a),
    };
    let jobs = suite::jobs(&plan).len() as u64;
    let staged = Staging::begin(&a.out)?;
    let progress = Progress::new(jobs + 1, "report");
    let sections = suite::write_report(&plan, staged.dir(), &progress);
    progress.finish();
    let sections = sections?;
    staged.commit()?;
    note!(
        "wrote {} ({} sections): open {}",
        a.out.display(),
        sections,
        a.out.join("index.html").display()
    );
    Ok(ExitCode::SUCCESS)
}
