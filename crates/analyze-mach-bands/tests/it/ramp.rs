//! The classic Mach-band stimulus: a linear ramp between two plateaus. The lateral-inhibition
//! model must show a bright band at the upper knee, a dark band at the lower knee, and nothing on
//! the plateaus or in the middle of the ramp (a symmetric kernel of total weight 1 reproduces
//! constant and linear luminance exactly).

use super::{lighting, ortho_camera, scene};
use analyze_mach_bands::{Config, Inhibition, Signal, analyze, perceive_1d};
use glam::Vec3;
use shadelab_core::{Material, Shading};
use shadelab_mesh::generate::plane_grid;

const LOW: f64 = 0.2;
const HIGH: f64 = 0.8;
const PPD: f64 = 60.0;

/// Where the model has no bend to respond to, P − L is zero up to f64 rounding of a ~100-tap
/// convolution (and the 6e-5 of Gaussian weight beyond 4σ, which only matters near a bend).
const FLAT_TOL: f64 = 1e-9;
/// A knee's band must stand out this much above whatever the flat parts show.
const BAND_RATIO: f64 = 100.0;
/// Smallest band accepted at a knee: the default model gives 0.0065 for this ramp (0.6 over
/// 80 px, 60 ppd); 1e-3 only checks that a band is there.
const BAND_MIN: f64 = 1e-3;

#[test]
fn analytic_perceived_ramp_has_bands_at_the_knees_only() {
    // 400 samples: plateau, ramp of 80 px from 160 to 240, plateau.
    let (k0, k1) = (160usize, 240usize);
    let l: Vec<f64> = (0..400)
        .map(|i| {
            let t = ((i as f64 - k0 as f64) / (k1 - k0) as f64).clamp(0.0, 1.0);
            LOW + t * (HIGH - LOW)
        })
        .collect();
    let m = Inhibition::DEFAULT;
    let p = perceive_1d(&l, &m, PPD);
    let d: Vec<f64> = p.iter().zip(&l).map(|(p, l)| p - l).collect();
    let (_, ss) = m.sigmas_px(PPD);
    let reach = (4.0 * ss).ceil() as usize + 1;
    let near = |i: usize, k: usize| i.abs_diff(k) <= reach;
    let flat_max = (0..l.len())
        .filter(|&i| !near(i, k0) && !near(i, k1))
        .map(|i| d[i].abs())
        .fold(0.0, f64::max);
    let bright = d[k1 - reach..=k1 + reach]
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let dark = d[k0 - reach..=k0 + reach]
        .iter()
        .copied()
        .fold(0.0, f64::min);
    println!("1-D ramp: bright band {bright:.5}, dark band {dark:.5}, elsewhere ≤ {flat_max:e}");
    assert!(flat_max <= FLAT_TOL, "plateaus and mid-ramp: {flat_max:e}");
    assert!(
        bright > BAND_MIN && bright > BAND_RATIO * flat_max,
        "bright band {bright}"
    );
    assert!(
        dark < -BAND_MIN && -dark > BAND_RATIO * flat_max,
        "dark band {dark}"
    );
    // The upper knee is only bright and the lower only dark.
    let upper_dark = d[k1 - reach..=k1 + reach]
        .iter()
        .copied()
        .fold(0.0, f64::min);
    let lower_bright = d[k0 - reach..=k0 + reach]
        .iter()
        .copied()
        .fold(0.0, f64::max);
    assert!(
        upper_dark > -bright / BAND_RATIO,
        "upper knee dips {upper_dark}"
    );
    assert!(
        lower_bright < -dark / BAND_RATIO,
        "lower knee rises {lower_bright}"
    );
    // The band is strongest at the knee itself.
    let arg_bright = (0..l.len()).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
    let arg_dark = (0..l.len()).min_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
    assert!(arg_bright.abs_diff(k1) <= 2 && arg_dark.abs_diff(k0) <= 2);
}

/// Grid columns and the vertex column index of each knee.
const COLS: u32 = 16;
const LOWER_KNEE: u32 = 6;
const UPPER_KNEE: u32 = 10;

fn ramp_scalar(i: u32) -> f32 {
    let t = ((i as f64 - LOWER_KNEE as f64) / (UPPER_KNEE - LOWER_KNEE) as f64).clamp(0.0, 1.0);
    (LOW + t * (HIGH - LOW)) as f32
}

#[test]
fn analytic_plane_grid_scalar_ramp_bands_at_the_knee_edges() {
    let g = plane_grid(COLS, 4).expect("grid");
    let scalars = g
        .mesh
        .positions
        .iter()
        .enumerate()
        .map(|(v, _)| ramp_scalar(v as u32 % (COLS + 1)))
        .collect();
    let mesh = g.mesh.with_scalars(scalars).expect("one scalar per vertex");
    // Ortho height 1.6 < 2: the grid fills the whole 256² image (no silhouette); a cell is
    // 2/16 · 256/1.6 = 20 px wide, the ramp 80 px.
    let s = scene(
        mesh,
        Material::LAMBERT,
        ortho_camera(1.6),
        lighting(Vec3::Z, 0.0),
        256,
        Shading::Gouraud,
    );
    let cfg = Config {
        signal: Signal::Scalar,
        ..Config::DEFAULT
    };
    let r = analyze(&s, &cfg).expect("analysis runs");
    assert_eq!(r.counts.silhouette, 0);
    let vertical = |i: u32| {
        r.edges.iter().filter(move |e| {
            e.vertices[1] - e.vertices[0] == COLS + 1 && e.vertices[0] % (COLS + 1) == i
        })
    };
    let band = |i: u32| {
        vertical(i).fold((0.0f64, 0.0f64), |(o, u), e| {
            (o.max(e.overshoot_max), u.max(e.undershoot_max))
        })
    };
    let (upper_over, upper_under) = band(UPPER_KNEE);
    let (lower_over, lower_under) = band(LOWER_KNEE);
    println!(
        "plane ramp: upper knee over {upper_over:.5} under {upper_under:.2e}; \
         lower knee over {lower_over:.2e} under {lower_under:.5}"
    );
    assert!(upper_over > BAND_MIN && upper_under < upper_over / BAND_RATIO);
    assert!(lower_under > BAND_MIN && lower_over < lower_under / BAND_RATIO);
    // Plateau edges three or more cells (≥ 60 px = 10 σ_s) from a knee, and the mid-ramp edge.
    for i in [2, 3, 8, 13, 14] {
        let (o, u) = band(i);
        assert!(vertical(i).count() > 0, "edge column {i} measured");
        assert!(
            o.max(u) < upper_over.min(lower_under) / BAND_RATIO,
            "edge column {i}: over {o:e} under {u:e}"
        );
    }
    // The slope jumps at the knees: the ramp rises 0.6 over 80 px.
    let slope = (HIGH - LOW) / 80.0;
    const SLOPE_TOL: f64 = 1e-3; // relative: f32 scalars and 1/512-px vertex snapping.
    for (i, sign) in [(LOWER_KNEE, 1.0), (UPPER_KNEE, -1.0)] {
        for e in vertical(i) {
            assert!(
                (e.c1_mean - sign * slope).abs() <= SLOPE_TOL * slope,
                "knee {i}: C1 {} expected {}",
                e.c1_mean,
                sign * slope
            );
        }
    }
}
