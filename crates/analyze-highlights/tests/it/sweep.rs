//! The sweep the closed form is checked on: N from 8 to 128, n from 10 to 200, highlight midway between two
//! vertices (δ = π/N) and on a vertex (δ = 0).

use analyze_highlights::sweep::{MIN_PREDICTION, Placement, Sweep, run, scene};
use analyze_highlights::{Config, compare_scene, predicted_loss};
use shadelab_core::RenderOptions;
use shadelab_core::Specular;
use std::f64::consts::PI;

/// The required bound on |measured − predicted| / predicted where the prediction exceeds 0.02.
const LOSS_REL_TOL: f64 = 0.10;
/// The required bound on the loss of a highlight centred on a vertex.
const VERTEX_LOSS_MAX: f64 = 0.01;
/// δ is measured from f32 vertex normals: agreement with π/N to 1e-3° (2e-5 rad, ~100 f32 ULPs
/// of an angle near zero through acos) is rounding, not geometry.
const DELTA_TOL_DEG: f64 = 1e-3;

#[test]
fn analytic_sweep_loss_matches_the_closed_form() {
    let sweep = Sweep::standard();
    assert_eq!(sweep.segments.first(), Some(&8));
    assert_eq!(sweep.segments.last(), Some(&128));
    let points = run(&sweep, 2).expect("sweep runs");
    assert_eq!(
        points.len(),
        sweep.segments.len() * sweep.shininess.len() * sweep.placements.len()
    );
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    let mut worst_vertex: f64 = 0.0;
    for p in &points {
        match p.placement {
            Placement::EdgeMidpoint => {
                let design = 180.0 / p.segments as f64;
                assert!(
                    (p.delta_deg - design).abs() <= DELTA_TOL_DEG,
                    "N = {}: δ = {}° against π/N = {design}°",
                    p.segments,
                    p.delta_deg
                );
                if p.predicted_loss > MIN_PREDICTION {
                    let e = p.relative_error.expect("prediction > 0");
                    assert!(e <= LOSS_REL_TOL, "{p:?}");
                    worst = worst.max(e);
                    checked += 1;
                }
            }
            Placement::Vertex => {
                assert!(p.delta_deg <= DELTA_TOL_DEG, "{p:?}");
                assert!(p.measured_loss.abs() < VERTEX_LOSS_MAX, "{p:?}");
                worst_vertex = worst_vertex.max(p.measured_loss.abs());
            }
        }
    }
    println!(
        "sweep: {checked} midpoint points above {MIN_PREDICTION}: worst relative error \
         {worst:.3e}; worst vertex-centred loss {worst_vertex:.3e}"
    );
    assert!(
        checked >= 30,
        "most of the grid predicts a visible loss: {checked}"
    );
    assert_eq!(
        analyze_highlights::sweep::worst_relative_error(&points),
        Some(worst)
    );
}

/// With the light at the viewer, Blinn–Phong's (N·H)^n loses 1 − cos^n(δ) and Phong's (R·V)^n
/// loses 1 − cos^n(2δ): the same mesh and highlight, two different closed forms.
#[test]
fn analytic_blinn_phong_uses_delta_and_phong_two_delta() {
    let (segments, n) = (16u32, 50.0f32);
    let delta = PI / segments as f64;
    let cfg = Config::DEFAULT;
    for (specular, expected) in [
        (Specular::Phong, 1.0 - (2.0 * delta).cos().powf(n as f64)),
        (Specular::BlinnPhong, 1.0 - delta.cos().powf(n as f64)),
    ] {
        let mut s = scene(Placement::EdgeMidpoint, segments, n, 201).expect("scene");
        s.lighting.specular = specular;
        let c = compare_scene(&s, &RenderOptions::DEFAULT, &cfg).expect("compared");
        let p = c.prediction.expect("a prediction");
        assert!(
            p.exact,
            "{specular:?}: the designed geometry makes the closed form exact"
        );
        assert!((p.predicted_loss - predicted_loss(specular, delta, n as f64)).abs() < 1e-4);
        let rel = (c.peak_loss - expected).abs() / expected;
        println!(
            "{specular:?}: measured {:.6}, closed form {expected:.6}",
            c.peak_loss
        );
        assert!(
            rel <= LOSS_REL_TOL,
            "{specular:?}: {} vs {expected}",
            c.peak_loss
        );
    }
}
