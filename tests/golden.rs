//! Golden images: tiny scenes (64×48, `tests/scenes/`) rendered in each shading model and
//! compared with committed references in `tests/golden/` — an 8-bit PNG (what a person sees) and a
//! float EXR (the HDR values, alpha = coverage). On failure the test writes `NAME.actual.png` and
//! `NAME.diff.png` next to the golden; `UPDATE_GOLDEN=1 cargo test --test golden` rewrites the
//! references (look at them before committing).

use shadelab_core::{Framebuffer, NO_PRIM, Shading, render};
use shadelab_report::images::{self, Encoding8};
use std::path::PathBuf;

/// PNG: one 8-bit step per channel. A float value within rounding noise of a quantisation
/// boundary may land on either side of it.
const PNG_TOL_STEPS: f32 = 1.0;
/// EXR: absolute tolerance on linear HDR values. The render is bit-deterministic on one machine;
/// this leaves room for a different libm (powf, tan) on another, whose results differ by ULPs
/// (values here are ≤ ~2, so a few ULPs are ~1e-6) amplified at most ~n = 60 times by the highlight
/// exponent.
const EXR_TOL: f32 = 1e-4;
/// Pixels whose coverage (EXR alpha) may differ from the golden: none. A change of coverage is a
/// change of the rasterizer's rules, never noise.
const MAX_COVERAGE_MISMATCH: usize = 0;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests")
}

fn render_scene(scene: &str, shading: Shading) -> Framebuffer {
    let path = root().join("scenes").join(scene);
    let loaded = shadelab_scene::load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
    let opts = loaded.options.with_shading(shading);
    render(&loaded.scene, &opts).expect("renders").fb
}

/// Compare `fb` with `tests/golden/NAME.{png,exr}`; rewrite them under `UPDATE_GOLDEN=1`.
fn check_golden(name: &str, fb: &Framebuffer) {
    let dir = root().join("golden");
    let png = dir.join(format!("{name}.png"));
    let exr = dir.join(format!("{name}.exr"));
    if std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        images::write_color_png(&png, fb, Encoding8::Linear).expect("write golden PNG");
        images::write_color_exr(&exr, fb).expect("write golden EXR");
        eprintln!("updated {} and {}", png.display(), exr.display());
        return;
    }
    let mut problems = Vec::new();
    let n = fb.color.len();
    let mut diff = vec![0.0f32; n];

    match images::read_image(&png) {
        Ok(g) if (g.width, g.height) == (fb.width, fb.height) => {
            let mut bad = 0;
            for i in 0..n {
                let ours = fb.color[i]
                    .to_array()
                    .map(|x| images::to_u8(x, Encoding8::Linear) as f32);
                let theirs = g.rgb[i].to_array().map(|x| (x * 255.0).round());
                let d = (0..3)
                    .map(|k| (ours[k] - theirs[k]).abs())
                    .fold(0.0, f32::max);
                diff[i] = diff[i].max(d / 255.0);
                if d > PNG_TOL_STEPS {
                    bad += 1;
                }
            }
            if bad > 0 {
                problems.push(format!(
                    "{bad} pixels differ from {} by more than {PNG_TOL_STEPS} step",
                    png.display()
                ));
            }
        }
        Ok(g) => problems.push(format!(
            "{} is {}×{}, expected {}×{}",
            png.display(),
            g.width,
            g.height,
            fb.width,
            fb.height
        )),
        Err(e) => problems.push(format!("{e:#} (run with UPDATE_GOLDEN=1 to create it)")),
    }
    match images::read_image(&exr) {
        Ok(g) if (g.width, g.height) == (fb.width, fb.height) => {
            let (mut bad, mut coverage, mut worst) = (0, 0, 0.0f32);
            for i in 0..n {
                let covered = fb.prim[i] != NO_PRIM;
                if (g.alpha[i] > 0.5) != covered {
                    coverage += 1;
                    diff[i] = 1.0;
                    continue;
                }
                let d = (fb.color[i] - g.rgb[i]).abs().max_element();
                worst = worst.max(d);
                diff[i] = diff[i].max(d);
                if d > EXR_TOL {
                    bad += 1;
                }
            }
            if bad > 0 {
                problems.push(format!(
                    "{bad} pixels differ from {} by more than {EXR_TOL} (worst {worst})",
                    exr.display()
                ));
            }
            if coverage > MAX_COVERAGE_MISMATCH {
                problems.push(format!(
                    "{coverage} pixels differ in coverage from {}",
                    exr.display()
                ));
            }
        }
        Ok(g) => problems.push(format!(
            "{} is {}×{}, expected {}×{}",
            exr.display(),
            g.width,
            g.height,
            fb.width,
            fb.height
        )),
        Err(e) => problems.push(format!("{e:#} (run with UPDATE_GOLDEN=1 to create it)")),
    }
    if !problems.is_empty() {
        let actual = dir.join(format!("{name}.actual.png"));
        let diff_png = dir.join(format!("{name}.diff.png"));
        images::write_color_png(&actual, fb, Encoding8::Linear).expect("write actual");
        // Differences amplified 16× so that one 8-bit step is visible.
        let rgb: Vec<u8> = diff
            .iter()
            .flat_map(|&d| {
                let v = images::to_u8(d * 16.0, Encoding8::Linear);
                [v, v / 4, v / 4]
            })
            .collect();
        images::write_png_rgb8(&diff_png, fb.width, fb.height, &rgb).expect("write diff");
        panic!(
            "golden {name} failed:\n  {}\nwrote {} and {}",
            problems.join("\n  "),
            actual.display(),
            diff_png.display()
        );
    }
}

fn golden(scene: &str, shading: Shading) {
    let fb = render_scene(&format!("{scene}.toml"), shading);
    assert!(fb.covered_pixels() > 100, "{scene}: almost nothing drawn");
    let model = format!("{shading:?}").to_lowercase();
    check_golden(&format!("{scene}_{model}"), &fb);
}

#[test]
fn golden_sphere_flat() {
    golden("sphere", Shading::Flat);
}

#[test]
fn golden_sphere_gouraud() {
    golden("sphere", Shading::Gouraud);
}

#[test]
fn golden_sphere_phong() {
    golden("sphere", Shading::Phong);
}

#[test]
fn golden_boxes_flat() {
    golden("boxes", Shading::Flat);
}

#[test]
fn golden_boxes_gouraud() {
    golden("boxes", Shading::Gouraud);
}

#[test]
fn golden_boxes_phong() {
    golden("boxes", Shading::Phong);
}

/// The goldens show what they should: under Phong shading the sphere's brightest pixel is a
/// highlight (far above the diffuse maximum), Gouraud misses most of it between vertices, and flat
/// shading has at most one colour per facet (80 faces, so at most 80 distinct colours).
#[test]
fn golden_sphere_models_differ_as_expected() {
    let peak = |fb: &Framebuffer| fb.color.iter().map(|c| c.x).fold(0.0f32, f32::max);
    let flat = render_scene("sphere.toml", Shading::Flat);
    let gouraud = render_scene("sphere.toml", Shading::Gouraud);
    let phong = render_scene("sphere.toml", Shading::Phong);
    // Diffuse maximum: k_a I_a O_d + k_d O_d = 0.15·0.9 + 0.8·0.9 = 0.855 in red; k_s = 0.6 on top.
    assert!(peak(&phong) > 1.2, "Phong peak {}", peak(&phong));
    assert!(
        peak(&gouraud) < peak(&phong) - 0.2,
        "Gouraud {} vs Phong {}",
        peak(&gouraud),
        peak(&phong)
    );
    let mut colours: Vec<[u32; 3]> = flat
        .color
        .iter()
        .zip(&flat.prim)
        .filter(|&(_, &p)| p != NO_PRIM)
        .map(|(c, _)| c.to_array().map(f32::to_bits))
        .collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() <= 80 && colours.len() > 10,
        "{} flat colours",
        colours.len()
    );
}
