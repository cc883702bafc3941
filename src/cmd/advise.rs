//! `shadelab advise`: the tessellation a sphere needs at a projected size, shininess and
//! viewing distance, each criterion predicted in its worst case and verified by rendering at
//! N/2, N, 2N and the recommended N (see `shadelab_advise` for the formulas and conditions).

use super::io::{JsonOut, finding_status};
use anyhow::{Context, Result, bail};
use shadelab_advise::{Request, advise};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `shadelab advise`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The surface: `sphere` or a UV-sphere generator name (uv-sphere-SxR: its N is shown
    /// against the advice).
    #[arg(default_value = "sphere")]
    pub surface: String,
    /// Projected diameter of the surface, pixels.
    #[arg(long, default_value_t = 256.0)]
    pub size: f64,
    /// Specular exponent n of the material.
    #[arg(long, default_value_t = 32.0)]
    pub shininess: f64,
    /// Viewing distance, pixels per degree of visual angle (60 ≈ a 24" 1080p screen at 80 cm).
    #[arg(long, default_value_t = 60.0)]
    pub ppd: f64,
    /// Largest silhouette deviation, pixels.
    #[arg(long, default_value_t = 0.5)]
    pub eps_px: f64,
    /// Largest relative loss of the Gouraud highlight peak.
    #[arg(long, default_value_t = 0.05)]
    pub eps_highlight: f64,
    /// Vertical field of view of the perspective camera of the affine check, degrees.
    #[arg(long, default_value_t = 40.0)]
    pub fovy_deg: f64,
    /// Write the advice as JSON to this file (`-` for standard output; the text then goes to
    /// standard error).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Worker threads (results are identical for any count).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
}

/// Run `shadelab advise`.
pub fn run(a: Args) -> Result<ExitCode> {
    if a.threads == 0 {
        bail!("--threads must be at least 1");
    }
    let yours = if a.surface == "sphere" {
        None
    } else if let Some(rest) = a.surface.strip_prefix("uv-sphere-") {
        let n = rest
            .split_once('x')
            .and_then(|(s, _)| s.parse::<u32>().ok())
            .with_context(|| {
                format!(
                    "surface '{}': expected uv-sphere-SxR, e.g. uv-sphere-32x16",
                    a.surface
                )
            })?;
        shadelab_mesh::generate::generate(&a.surface).map_err(anyhow::Error::msg)?;
        Some(n)
    } else {
        bail!(
            "surface '{}': advise covers the UV sphere family; give `sphere` or a generator \
             name uv-sphere-SxR (mesh files cannot be re-tessellated)",
            a.surface
        );
    };
    let req = Request {
        size_px: a.size,
        shininess: a.shininess,
        ppd: a.ppd,
        eps_silhouette_px: a.eps_px,
        eps_highlight: a.eps_highlight,
        fovy_deg: a.fovy_deg,
    };
    if let Some(j) = &a.json {
        super::io::plan_outputs(&[("--json", j)])?;
    }
    let adv = advise(&req, a.threads)?;
    let mut json = JsonOut::new(a.json.as_deref(), 1);
    json.emit(&adv)?;
    json.finish()?;
    {
        outln!(
            "sphere of {} px diameter (r = {} px), n = {}, {} px/deg: use N = {} ({})",
            a.size,
            adv.radius_px,
            a.shininess,
            a.ppd,
            adv.n_recommended,
            adv.mesh
        );
        for c in &adv.criteria {
            outln!(
                "  {:<10} needs N >= {:<4} ({}; threshold {:.4})",
                c.name,
                c.n_needed,
                c.formula,
                c.threshold
            );
            outln!("      conditions: {}", c.conditions);
            for k in &c.checks {
                outln!(
                    "      N = {:<4} predicted {:<10.5} measured {:<10.5} {:<6} {} ({} renders)",
                    k.n,
                    k.predicted,
                    k.measured,
                    if k.within { "within" } else { "above" },
                    if k.agrees {
                        "agrees"
                    } else {
                        "DISAGREES with the prediction"
                    },
                    k.renders
                );
            }
        }
        if let Some(n) = yours {
            outln!(
                "{}: N = {n} is {} the advised N = {}",
                a.surface,
                if n >= adv.n_recommended {
                    "at least"
                } else {
                    "below"
                },
                adv.n_recommended
            );
        }
    }
    // The advice is verified when every criterion is within its threshold at the advised N
    // (every criterion is rendered there) and every prediction agrees with its measurement;
    // anything else is a failed verification, the command's finding (status 1).
    let mut failed: Vec<String> = adv
        .criteria
        .iter()
        .filter_map(|c| {
            let k = c.checks.iter().find(|k| k.n == adv.n_recommended)?;
            (!k.within).then(|| format!("{} (measured {} at N = {})", c.name, k.measured, k.n))
        })
        .collect();
    if !failed.is_empty() {
        eprintln!(
            "verification failed: above the threshold at the advised N for {}",
            failed.join(", ")
        );
    }
    if !adv.disagreements.is_empty() {
        eprintln!(
            "verification failed: the measurement disagrees with the prediction (beyond 10 % + \
             1e-4) for {}",
            adv.disagreements.join(", ")
        );
        failed.extend(adv.disagreements.iter().cloned());
    }
    Ok(finding_status(!failed.is_empty()))
}
