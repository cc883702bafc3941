//! `shadelab advise`: the tessellation a generator family needs at a projected size, shininess
//! and viewing distance, each criterion predicted in its worst case and verified by rendering
//! around the needed count and at the recommended one (see `shadelab_advise` and
//! `shadelab_advise::family` for the formulas and conditions); for a mesh file, which cannot be
//! re-tessellated, the edges and regions to refine from the attribution of the visible error
//! (`shadelab_advise::mesh`).

use super::io::{JsonOut, finding_status};
use anyhow::{Context, Result, bail};
use shadelab_advise::family::{Family, FamilyAdvice, advise_family};
use shadelab_advise::{Request, advise};
use shadelab_core::RenderOptions;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `shadelab advise`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The surface: `sphere`, `icosphere`, `cylinder`, `cone` or `torus`; a generator name of
    /// one of them (uv-sphere-SxR, icosphere-K, cylinder-N, cone-N, torus-SxR: its counts are
    /// shown against the advice); or a mesh file (`.obj`): the edges and regions to refine.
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
    let yours = match surface(&a.surface)? {
        Surface::Sphere(yours) => yours,
        Surface::Family(f, yours) => return run_family(&a, &req, f, yours),
        Surface::Mesh => return run_mesh(&a, &req),
    };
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
                outln!("{}", check_line(&format!("N = {:<4}", k.n), k, ""));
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

/// What `advise` was given.
enum Surface {
    /// The UV sphere, with the N of a named one.
    Sphere(Option<u32>),
    /// Another family, with the counts of a named member.
    Family(Family, Option<Vec<u32>>),
    /// A mesh file.
    Mesh,
}

fn surface(arg: &str) -> Result<Surface> {
    if arg == "sphere" {
        return Ok(Surface::Sphere(None));
    }
    if let Some(f) = Family::parse(arg) {
        return Ok(Surface::Family(f, None));
    }
    let lower = arg.to_ascii_lowercase();
    if lower.ends_with(".obj") {
        return Ok(Surface::Mesh);
    }
    let expect = |form: &str| {
        format!(
            "surface '{arg}': expected {form} (advise covers sphere, icosphere, cylinder, cone \
             and torus, their generator names, and mesh files .obj)"
        )
    };
    let counts = |rest: &str, form: &str| -> Result<Vec<u32>> {
        rest.split('x')
            .map(|c| c.parse::<u32>().ok())
            .collect::<Option<Vec<u32>>>()
            .with_context(|| expect(form))
    };
    let named = || -> Result<()> {
        shadelab_mesh::generate::generate(arg).map_err(anyhow::Error::msg)?;
        Ok(())
    };
    if let Some(rest) = arg.strip_prefix("uv-sphere-") {
        let c = counts(rest, "uv-sphere-SxR, e.g. uv-sphere-32x16")?;
        if c.len() != 2 {
            bail!("{}", expect("uv-sphere-SxR, e.g. uv-sphere-32x16"));
        }
        named()?;
        return Ok(Surface::Sphere(Some(c[0])));
    }
    for (prefix, f, form, len) in [
        (
            "icosphere-",
            Family::Icosphere,
            "icosphere-K, e.g. icosphere-3",
            1,
        ),
        (
            "cylinder-",
            Family::Cylinder,
            "cylinder-N, e.g. cylinder-16",
            1,
        ),
        ("cone-", Family::Cone, "cone-N, e.g. cone-16", 1),
        ("torus-", Family::Torus, "torus-SxR, e.g. torus-32x16", 2),
    ] {
        if let Some(rest) = arg.strip_prefix(prefix) {
            let c = counts(rest, form)?;
            if c.len() != len {
                bail!("{}", expect(form));
            }
            named()?;
            return Ok(Surface::Family(f, Some(c)));
        }
    }
    bail!(
        "surface '{arg}': advise covers the UV sphere, icosphere, cylinder, cone and torus \
         families (give a family or a generator name of one) and mesh files (.obj); other \
         generators have no tessellation count to advise"
    )
}

/// The family advice: print, write the JSON, and the status of its verification.
fn run_family(a: &Args, req: &Request, f: Family, yours: Option<Vec<u32>>) -> Result<ExitCode> {
    let adv = advise_family(f, req, a.threads)?;
    let mut json = JsonOut::new(a.json.as_deref(), 1);
    json.emit(&adv)?;
    json.finish()?;
    print_family(&a.surface, &adv, yours.as_deref())?;
    let rec = &adv.mesh;
    let mut failed: Vec<String> = adv
        .criteria
        .iter()
        .filter_map(|c| {
            let k = c.checks.iter().find(|k| &k.mesh == rec)?;
            (!k.check.within)
                .then(|| format!("{} (measured {} at {})", c.name, k.check.measured, k.mesh))
        })
        .collect();
    if !failed.is_empty() {
        eprintln!(
            "verification failed: above the threshold at the advised {rec} for {}",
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

/// One check's line under its criterion: `label` names the tessellation rendered, `extra`
/// follows the render count inside the parentheses.
fn check_line(label: &str, k: &shadelab_advise::Check, extra: &str) -> String {
    format!(
        "      {label} predicted {:<10.5} measured {:<10.5} {:<6} {} ({} renders{extra})",
        k.predicted,
        k.measured,
        if k.within { "within" } else { "above" },
        if k.agrees {
            "agrees"
        } else {
            "DISAGREES with the prediction"
        },
        k.renders,
    )
}

fn print_family(arg: &str, adv: &FamilyAdvice, yours: Option<&[u32]>) -> Result<()> {
    let r = &adv.request;
    outln!(
        "{} of {} px diameter ({:.3} px per unit), n = {}, {} px/deg: use {}",
        adv.family.name(),
        r.size_px,
        adv.scale_px,
        r.shininess,
        r.ppd,
        adv.mesh
    );
    for c in &adv.criteria {
        outln!(
            "  {:<15} needs {} >= {:<4} ({}; threshold {:.4})",
            c.name,
            c.count.unwrap_or("N"),
            c.n_needed,
            c.formula,
            c.threshold
        );
        outln!("      conditions: {}", c.conditions);
        for k in &c.checks {
            // Each render's value where there are several (the largest is `measured`).
            let per_view = if k.views.len() > 1 {
                let v: Vec<String> = k
                    .views
                    .iter()
                    .map(|v| format!("{:.5}", v.measured))
                    .collect();
                format!(": {}", v.join(", "))
            } else {
                String::new()
            };
            outln!(
                "{}",
                check_line(&format!("{:<16}", k.mesh), &k.check, &per_view)
            );
        }
    }
    if let Some(c) = yours {
        let ok = c.iter().zip(&adv.counts).all(|(y, n)| y >= n);
        outln!(
            "{arg}: {} the advised {}",
            if ok { "at least" } else { "below" },
            adv.mesh
        );
    }
    Ok(())
}

/// Edges listed per shading in the text (the JSON has every edge of the share).
const LISTED_EDGES: usize = 10;

/// The mesh advice: the attribution's ranked edges and regions (status 0: a ranking, not a
/// verification).
fn run_mesh(a: &Args, req: &Request) -> Result<ExitCode> {
    let m = match shadelab_scene::input::load_input(&a.surface).map_err(anyhow::Error::msg)? {
        shadelab_scene::input::Input::Mesh(m) => m,
        shadelab_scene::input::Input::Scene(_) => bail!("{}: expected a mesh file", a.surface),
    };
    if !(req.size_px.is_finite() && (16.0..=2048.0).contains(&req.size_px)) {
        bail!(
            "--size must be between 16 and 2048 pixels, got {}",
            req.size_px
        );
    }
    if !(req.ppd.is_finite() && req.ppd > 0.0) {
        bail!("--ppd must be a positive number, got {}", req.ppd);
    }
    let side = req.size_px.round() as u32;
    let view = shadelab_scene::input::ViewSpec {
        width: side,
        height: side,
        ..shadelab_scene::input::ViewSpec::DEFAULT
    };
    let scene = shadelab_scene::input::scene_for_mesh(m.mesh, &view)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.surface))?;
    let cfg = shadelab_advise::mesh::Config {
        ppd: req.ppd,
        ..shadelab_advise::mesh::Config::DEFAULT
    };
    let adv = shadelab_advise::mesh::advise_mesh(&m.name, scene, RenderOptions::DEFAULT, &cfg)?;
    let mut json = JsonOut::new(a.json.as_deref(), 1);
    json.emit(&adv)?;
    json.finish()?;
    outln!(
        "{}: cannot be re-tessellated; refine where flat and Gouraud lose most against Phong \
         ({}×{} px, FLIP at {} ppd)",
        adv.input,
        adv.width,
        adv.height,
        adv.config.ppd
    );
    for s in &adv.shadings {
        outln!("  {}", s.summary);
        for e in s.edges.iter().take(LISTED_EDGES) {
            outln!(
                "    edge {:>3}: vertices {:?} at ({:.4}, {:.4}, {:.4}): {:.1} ({:.1} %, {} px)",
                e.rank,
                e.vertices,
                e.midpoint[0],
                e.midpoint[1],
                e.midpoint[2],
                e.error,
                100.0 * e.share,
                e.pixels
            );
        }
        for r in s.regions.iter().take(LISTED_EDGES) {
            outln!(
                "    region {:>3}: {} edges, {} vertices around ({:.4}, {:.4}, {:.4}) within {:.4}: \
                 {:.1} ({:.1} %)",
                r.rank,
                r.edges.len(),
                r.vertices.len(),
                r.centre[0],
                r.centre[1],
                r.centre[2],
                r.radius,
                r.error,
                100.0 * r.share
            );
        }
    }
    for w in &adv.warnings {
        outln!("  warning: {w}");
    }
    Ok(ExitCode::SUCCESS)
}
