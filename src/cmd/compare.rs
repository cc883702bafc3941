//! `shadelab compare A B`: coverage mismatch, absolute differences and FLIP (LDR, and HDR for
//! EXR inputs) between two PNG or EXR images, with an optional FLIP heat map.

use super::io::JsonOut;
use anyhow::{Context, Result};
use shadelab_report::compare::{self, CompareConfig};
use shadelab_report::images::read_image;
use shadelab_report::output::{Deferred, guard_inputs};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `shadelab compare`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The reference image (PNG or EXR; alpha is coverage).
    pub a: PathBuf,
    /// The test image (PNG or EXR), the same size as A.
    pub b: PathBuf,
    /// Write the comparison as JSON to this file (`-` for standard output; the text then goes to
    /// standard error).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the FLIP error map (`-`: standard output) (HDR-FLIP for EXR inputs) as a heat map PNG in FLIP's magma
    /// colours (black = 0, yellow = 1).
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// Pixels per degree of visual angle for FLIP (default: FLIP's 67.02, a 0.7 m wide 4K
    /// monitor seen from 0.7 m).
    #[arg(long, default_value_t = compare::DEFAULT_PPD)]
    pub ppd: f32,
    /// Allow an output path to overwrite an input file.
    #[arg(long)]
    pub force: bool,
}

/// The output checks of the image commands (`compare`, `verify`), made before anything is read:
/// `--json` and `--diff` name different files and standard output at most once (the text summary
/// then goes to standard error), and neither overwrites one of `inputs` unless `force`.
pub(super) fn check_outputs(
    json: Option<&Path>,
    diff: Option<&Path>,
    inputs: &[&Path],
    force: bool,
) -> Result<()> {
    let outputs: Vec<(&str, &Path)> = [("--json", json), ("--diff", diff)]
        .into_iter()
        .filter_map(|(flag, p)| p.map(|p| (flag, p)))
        .collect();
    super::io::plan_outputs(&outputs)?;
    for (_, out) in &outputs {
        guard_inputs(out, inputs, force)?;
    }
    Ok(())
}

/// Run `shadelab compare`.
pub fn run(a: Args) -> Result<ExitCode> {
    if !(a.ppd.is_finite() && a.ppd > 0.0) {
        anyhow::bail!(
            "--ppd must be a positive number of pixels per degree, got {}",
            a.ppd
        );
    }
    check_outputs(
        a.json.as_deref(),
        a.diff.as_deref(),
        &[a.a.as_path(), a.b.as_path()],
        a.force,
    )?;
    let img_a = read_image(&a.a).with_context(|| format!("reading A: {}", a.a.display()))?;
    let img_b = read_image(&a.b).with_context(|| format!("reading B: {}", a.b.display()))?;
    let (c, maps) = compare::compare(&img_a, &img_b, &CompareConfig { ppd: a.ppd })
        .with_context(|| format!("comparing {} with {}", a.a.display(), a.b.display()))?;
    let held = Deferred::begin();
    if let Some(p) = &a.diff {
        compare::write_flip_png(p, c.width, c.height, maps.flip())?;
        note!("wrote {}", p.display());
    }
    let mut json = JsonOut::new(a.json.as_deref(), 1);
    json.emit(&c)?;
    json.finish()?;
    held.commit()?;
    {
        outln!(
            "{}×{}{}: coverage mismatch {} px ({:.4}%), |A−B| max {:.6} mean {:.6} p99.9 {:.6}",
            c.width,
            c.height,
            if c.hdr { " (HDR)" } else { "" },
            c.coverage.mismatched,
            100.0 * c.coverage.fraction,
            c.abs_diff.max,
            c.abs_diff.mean,
            c.abs_diff.p999
        );
        outln!(
            "LDR-FLIP mean {:.6} median {:.6} max {:.6} (ppd {:.2})",
            c.flip_ldr.mean,
            c.flip_ldr.median,
            c.flip_ldr.max,
            c.ppd
        );
        if let Some(h) = &c.flip_hdr {
            outln!(
                "HDR-FLIP mean {:.6} median {:.6} max {:.6} ({} exposures from {:.3} to {:.3} stops)",
                h.stats.mean,
                h.stats.median,
                h.stats.max,
                h.exposures.count,
                h.exposures.start,
                h.exposures.stop
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
