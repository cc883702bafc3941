//! `shadelab report`'s engine: the fixture set, the sections (one per artifact, plus the
//! shading overview and user meshes), running them in parallel, and writing `index.html`,
//! `report.md` and `metrics.json` into a folder.
//!
//! Invariant: the folder's contents are a pure function of the [`Plan`] except for the thread
//! count, which never changes a byte: sections run in a pool of `threads` workers but each one
//! renders single-threaded (the renderer is thread-count independent anyway), writes only under
//! its own sub-folder, and results are collected in section order. `metrics.json` holds no
//! timestamps, timings or absolute paths.

mod advice;
mod common;
mod cost;
mod edges;
mod highlights;
mod mach;
mod matrix;
mod normal_matrix;
mod normals;
mod perspective;
mod rotation;
mod shading;
mod shared;
mod silhouette;
mod user;
mod verify;

pub use common::{Ctx, MeshSource, Settings, SourceKind};

use crate::output::write_atomic;
use crate::page::{Block, Document, MODEL_FILE, Section};
use crate::progress::Progress;
use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};

/// What a report covers.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Smaller images and sweeps (`--quick`).
    pub quick: bool,
    /// Worker threads for sections (the output does not depend on it).
    pub threads: usize,
    /// Meshes of the fixture set (generators and fixture files).
    pub fixtures: Vec<MeshSource>,
    /// The user's meshes (`--mesh`).
    pub user: Vec<MeshSource>,
    /// Program version written into `metrics.json`.
    pub version: String,
    /// The command that regenerates this report, shown on the page.
    pub command: String,
}

/// One section's page content and numbers.
#[derive(Clone, Debug)]
pub struct SectionOut {
    /// The page section.
    pub section: Section,
    /// Every number it shows (keys are stable; becomes `metrics.json` → sections → id).
    pub metrics: Value,
}

/// The work of a section.
pub type SectionFn = Box<dyn Fn(&Ctx) -> Result<SectionOut> + Send + Sync>;

/// A section to compute.
pub struct Job {
    /// Anchor id and metrics key.
    pub id: String,
    /// What the progress bar says.
    pub label: String,
    /// The work.
    pub run: SectionFn,
}

/// Generator names of the fixture set (the full report; `--quick` takes [`QUICK_GENERATORS`]).
pub const FULL_GENERATORS: &[&str] = &[
    "uv-sphere-16x8",
    "uv-sphere-32x16",
    "icosphere-2",
    "cylinder-12",
    "torus-32x16",
    "cube",
];

/// Generator names of the quick fixture set.
pub const QUICK_GENERATORS: &[&str] = &["uv-sphere-16x8", "cylinder-12", "torus-24x12"];

/// The fixture set: the generators for the mode, then every `*.obj` in `fixture_dir` (sorted)
/// that is not a generator's output saved as OBJ (`cube.obj`: the generator, with its analytic
/// surface, is the better input), named `fixtures/meshes/NAME` whatever the folder's location.
pub fn fixture_set(quick: bool, fixture_dir: Option<&Path>) -> Result<Vec<MeshSource>> {
    let names = if quick {
        QUICK_GENERATORS
    } else {
        FULL_GENERATORS
    };
    let mut out = names
        .iter()
        .map(|n| MeshSource::generator(n))
        .collect::<Result<Vec<_>>>()?;
    if let Some(dir) = fixture_dir.filter(|d| d.is_dir()) {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .with_context(|| format!("reading fixture folder {}", dir.display()))?
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
            })
            .filter(|p| {
                let stem = p.file_stem().unwrap_or_default().to_string_lossy();
                shadelab_mesh::generate::generate(&stem).is_err()
            })
            .collect();
        files.sort();
        for f in files {
            let name = format!(
                "fixtures/meshes/{}",
                f.file_name().unwrap_or_default().to_string_lossy()
            );
            out.push(MeshSource::file(&f, name)?);
        }
    }
    Ok(out)
}

/// Every section of the report, in page order.
pub fn jobs(plan: &Plan) -> Vec<Job> {
    let mut v = vec![
        shading::job(),
        cost::job(),
        mach::job(),
        silhouette::job(),
        perspective::job(),
        rotation::job(),
        shared::job(),
        normals::job(),
        normal_matrix::job(),
        highlights::job(),
        edges::job(),
        advice::job(),
        matrix::job(),
        verify::job(),
    ];
    v.extend(user::jobs(plan));
    v
}

fn intro(plan: &Plan, s: &Settings) -> Vec<Block> {
    vec![
        Block::Para(
            "What goes wrong when shading is interpolated, measured. Each section below takes \
             one artifact of the lecture's list of problems with interpolated shading \
             (polygonal silhouettes, perspective distortion, orientation dependence, shared \
             vertices, unrepresentative vertex normals, missed highlights, and the Mach bands \
             that flat and Gouraud shading show), renders it with flat, Gouraud and Phong \
             shading side by side, and sets the measured numbers beside the closed forms of \
             docs/model.md §4, each inside the conditions it names. Two sections cover what the \
             lecture sets beside the artifacts: what each shading model costs, and the normal \
             matrix a non-uniform scale needs."
                .into(),
        ),
        Block::Para(format!(
            "Conventions: illumination I = I_a k_a O_d + Σ f_att I_p [k_d O_d max(0, N·L) + \
             k_s max(0, R·V)^n] evaluated in world space; images are {size}×{size} unless a \
             section says otherwise, 8-bit PNGs store the clamped linear value (no sRGB \
             curve), and an EXR with the unclamped HDR values is linked wherever a value \
             exceeds 1. Pixel centres are at (x + 0.5, y + 0.5), row 0 at the top. Every \
             number on this page is in `metrics.json`.",
            size = s.size
        )),
        Block::Para(format!(
            "Mode: {}. Regenerate with `{}`.",
            if plan.quick { "quick" } else { "full" },
            plan.command
        )),
    ]
}

/// Compute every section into `dir` (which must exist and be empty) and write the page, the
/// Markdown and `metrics.json`. Returns the number of sections written.
pub fn write_report(plan: &Plan, dir: &Path, progress: &Progress) -> Result<usize> {
    if plan.threads == 0 {
        bail!("--threads must be at least 1");
    }
    let settings = Settings::for_mode(plan.quick);
    let ctx = Ctx {
        dir,
        settings,
        plan,
    };
    let jobs = jobs(plan);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.threads)
        .build()
        .context("starting the worker threads")?;
    let results: Vec<Result<SectionOut>> = pool.install(|| {
        jobs.par_iter()
            .map(|j| {
                let r = (j.run)(&ctx).with_context(|| format!("section '{}'", j.id));
                progress.step(&j.label);
                r
            })
            .collect()
    });
    let mut sections = Vec::with_capacity(results.len());
    let mut metrics = Map::new();
    for (j, r) in jobs.iter().zip(results) {
        let out = r?;
        debug_assert_eq!(out.section.id, j.id);
        metrics.insert(j.id.clone(), out.metrics);
        sections.push(out.section);
    }
    let doc = Document {
        title: "shadelab: the artifacts of interpolated shading".into(),
        intro: intro(plan, &settings),
        sections,
        downloads: vec![
            ("metrics.json (every number)".into(), "metrics.json".into()),
            (
                "report.md (this page in Markdown)".into(),
                "report.md".into(),
            ),
            (
                "model.md (the model, its conventions and closed forms, which the page cites as \
                 docs/model.md)"
                    .into(),
                MODEL_FILE.into(),
            ),
        ],
    };
    let inputs: Vec<Value> = plan
        .fixtures
        .iter()
        .map(|m| m.describe("fixture"))
        .chain(plan.user.iter().map(|m| m.describe("user")))
        .collect();
    let all = json!({
        "program": "shadelab",
        "version": plan.version,
        "mode": if plan.quick { "quick" } else { "full" },
        "settings": settings.describe(),
        "inputs": inputs,
        "sections": Value::Object(metrics),
    });
    let mut text = serde_json::to_string_pretty(&all).context("serialising metrics.json")?;
    text.push('\n');
    pool.install(|| recompress_pngs(dir))?;
    write_atomic(&dir.join("metrics.json"), text.as_bytes())?;
    write_atomic(&dir.join(MODEL_FILE), MODEL_TEXT.as_bytes())?;
    write_atomic(&dir.join("report.md"), doc.to_markdown().as_bytes())?;
    write_atomic(&dir.join("index.html"), doc.to_html().as_bytes())?;
    // Invariant check: the page links only to files that were written.
    for f in doc.files() {
        if !dir.join(&f).is_file() {
            bail!("internal error: the page refers to {f}, which was not written");
        }
    }
    progress.step("page written");
    Ok(doc.sections.len())
}

/// The project's statement of the model, copied into every report (the page cites it).
const MODEL_TEXT: &str = include_str!("../../../../docs/model.md");

/// Every file under `dir` with extension `ext`, sorted.
fn files_with(dir: &Path, ext: &str) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).with_context(|| format!("listing {}", d.display()))? {
            let p = e?.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == ext) {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Re-encode the report's PNGs with the best deflate level and adaptive filters: the plots
/// shrink about 3.5× (145 kB → 40 kB for a line chart), which keeps a committed report small.
/// Lossless and deterministic; runs on the section pool.
fn recompress_pngs(dir: &Path) -> Result<()> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let files = files_with(dir, "png")?;
    files
        .par_iter()
        .map(|p| -> Result<()> {
            let img = image::open(p)
                .with_context(|| format!("re-reading {}", p.display()))?
                .into_rgb8();
            let mut bytes = Vec::new();
            PngEncoder::new_with_quality(&mut bytes, CompressionType::Best, FilterType::Adaptive)
                .write_image(
                    img.as_raw(),
                    img.width(),
                    img.height(),
                    image::ExtendedColorType::Rgb8,
                )
                .with_context(|| format!("encoding {}", p.display()))?;
            write_atomic(p, &bytes)
        })
        .collect::<Result<Vec<()>>>()?;
    Ok(())
}
