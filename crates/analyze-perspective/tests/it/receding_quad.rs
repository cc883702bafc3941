//! The receding quad: the closed form exactly, and nothing at all orthographically.

use analyze_perspective::{Config, Input, QuadView, analyze, closed_form, receding_quad};
use shadelab_core::RenderOptions;

/// The required accuracy on the maximum error.
const REQUIRED_TOL: f64 = 0.01;

/// What the measurement achieves: the error curve e(s) is smooth with its peak inside the quad,
/// which spans ~205 pixel rows, so sampling at pixel centres misses the peak by < 1e-4; f32
/// interpolation adds ~1e-6.
const SAMPLING_TOL: f64 = 1e-3;

fn run(rho: f32, view: QuadView) -> analyze_perspective::Report {
    let scene = receding_quad(rho, view, 256, 256).unwrap();
    let input = Input {
        name: format!("receding-quad-{rho}"),
        scene,
        options: RenderOptions::DEFAULT,
    };
    analyze(&input, &Config::DEFAULT).unwrap()
}

#[test]
fn analytic_receding_quad_error_is_the_closed_form() {
    for rho in [1.0f32, 2.0, 4.0, 16.0] {
        let r = run(rho, QuadView::Perspective);
        let cf = closed_form(rho as f64);
        assert!(
            (r.max_error - cf).abs() <= REQUIRED_TOL,
            "ρ = {rho}: {} vs {cf}",
            r.max_error
        );
        assert!(
            (r.max_error - cf).abs() <= SAMPLING_TOL,
            "ρ = {rho}: {} vs {cf}",
            r.max_error
        );
        assert!(
            (r.max_rho - rho as f64).abs() < 1e-5 * rho as f64,
            "ρ {}",
            r.max_rho
        );
        assert_eq!(r.triangles_total, 2);
        for t in &r.triangles {
            assert!((t.rho - rho as f64).abs() < 1e-5 * rho as f64);
            assert!((t.attribute_range - 1.0).abs() < 1e-6);
            assert!((t.normalized_error - cf).abs() <= SAMPLING_TOL);
        }
        assert_eq!(r.bound_violations, 0);
        assert_eq!(r.attribute, "mesh scalars");
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    }
}

#[test]
fn analytic_receding_quad_seen_orthographically_has_no_error() {
    for rho in [2.0f32, 16.0] {
        let r = run(rho, QuadView::Orthographic);
        // Every w is exactly 1: both interpolations run the same arithmetic.
        assert_eq!(r.max_error, 0.0, "ρ = {rho}");
        assert_eq!(r.max_rho, 1.0);
        assert_eq!(r.gouraud_intensity.max, 0.0);
        assert!(r.attribute_map.pixels > 10_000);
    }
}

#[test]
fn analytic_flat_normal_has_no_normal_error() {
    // The quad's normal is the same at every vertex: any weights interpolate it exactly.
    let r = run(16.0, QuadView::Perspective);
    assert!(r.phong_normal_deg.max < 1e-3, "{:?}", r.phong_normal_deg);
}

#[test]
fn analytic_fixture_rejects_depth_ratios_below_one() {
    assert!(receding_quad(0.5, QuadView::Perspective, 64, 64).is_err());
    assert!(receding_quad(f32::NAN, QuadView::Perspective, 64, 64).is_err());
}
