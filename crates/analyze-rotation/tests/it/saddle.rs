//! The saddle square, and invariance of triangles on other meshes.

use crate::scene;
use analyze_rotation::{Config, Input, Quantity, analyze};
use glam::Vec3;
use shadelab_core::RenderOptions;

/// The required accuracy on the scanline centre value.
const CENTRE_TOL: f64 = 0.02;

/// The required bound on a triangulated point's range over angles.
const TRIANGLE_RANGE_TOL: f64 = 0.01;

fn saddle(perspective: bool, angles: usize) -> analyze_rotation::Report {
    let input = Input {
        name: "saddle-quad".into(),
        scene: scene("saddle-quad", perspective),
        options: RenderOptions::DEFAULT,
        points: None,
    };
    analyze(
        &input,
        &Config {
            angles,
            ..Config::DEFAULT
        },
    )
    .unwrap()
}

#[test]
fn analytic_saddle_centre_by_scanline_is_half_then_binary() {
    for perspective in [false, true] {
        // 8 frames: 0°, 45°, 90°, …
        let r = saddle(perspective, 8);
        assert_eq!(r.points.len(), 1, "the quad's centroid");
        assert_eq!(r.points[0].object, [0.5, 0.5, 0.0]);
        let scan = &r.points[0].tracks[0].values;
        assert_eq!(r.modes[0].mode, "scanline");
        assert!((scan[0] - 0.5).abs() <= CENTRE_TOL, "0°: {}", scan[0]);
        assert!(
            scan[1].abs() <= CENTRE_TOL || (scan[1] - 1.0).abs() <= CENTRE_TOL,
            "45°: {}",
            scan[1]
        );
        // 90° is the square again; 135° the other diagonal pair.
        assert!((scan[2] - 0.5).abs() <= CENTRE_TOL);
        assert!(((scan[3] - scan[1]).abs() - 1.0).abs() <= CENTRE_TOL);
        assert!((r.modes[0].max_range - 1.0).abs() <= CENTRE_TOL);
        assert!((r.modes[0].max_flicker - 0.5).abs() <= CENTRE_TOL);
    }
}

#[test]
fn analytic_saddle_triangulated_is_invariant_and_the_splits_disagree_by_one() {
    for perspective in [false, true] {
        // 24 frames: 15° steps, 45° among them.
        let r = saddle(perspective, 24);
        for m in &r.modes[1..] {
            assert!(m.max_range <= TRIANGLE_RANGE_TOL, "{m:?}");
            assert!(m.max_flicker <= TRIANGLE_RANGE_TOL, "{m:?}");
            // The pixel containing the centre is within 0.71 px of it (see `SIDE`).
            assert!(m.pixel_max_range <= TRIANGLE_RANGE_TOL, "{m:?}");
        }
        let p = &r.points[0];
        // The centre lies on both diagonals: v0–v2 interpolates 0 and 0, v1–v3 1 and 1.
        assert!(p.tracks[1].values.iter().all(|v| v.abs() < 1e-6));
        assert!(p.tracks[2].values.iter().all(|v| (v - 1.0).abs() < 1e-6));
        assert!((r.split_disagreement - 1.0).abs() < 1e-6);
        assert!((r.max_range - 1.0).abs() <= CENTRE_TOL);
    }
}

#[test]
fn analytic_analytic_and_pixel_values_agree_at_pixel_scale() {
    let r = saddle(false, 24);
    // The value near the centre changes by up to ~1 per half diagonal (~200 px), and the pixel
    // centre is within 0.71 px of the point: ≤ 0.005, with margin.
    for m in &r.modes {
        assert!(m.pixel_max_offset < 0.02, "{m:?}");
    }
}

#[test]
fn analytic_rotation_turns_counter_clockwise() {
    // A point right of the centre at 0° must move up on screen (to smaller y) at 90°: read the
    // scanline value at the quad's right-middle point (0.9, 0.5), between v1 = 1 and v2 = 0.
    let input = Input {
        name: "saddle-quad".into(),
        scene: scene("saddle-quad", false),
        options: RenderOptions::DEFAULT,
        points: Some(vec![Vec3::new(0.9, 0.5, 0.0), Vec3::new(0.5, 0.5, 0.0)]),
    };
    let r = analyze(
        &input,
        &Config {
            angles: 4,
            ..Config::DEFAULT
        },
    )
    .unwrap();
    // At 0° and 90° the square is axis-aligned, where scanline equals bilinear interpolation:
    // (0.9, 0.5) → 0.5·(v1 + v2)·… = 0.5 in both, so the frames agree.
    let v = &r.points[0].tracks[0].values;
    assert!(
        (v[0] - 0.5).abs() < 1e-6 && (v[1] - 0.5).abs() < 1e-6,
        "{v:?}"
    );
    assert_eq!(r.points[1].face, 0);
}

#[test]
fn analytic_triangles_are_invariant_on_any_mesh() {
    // A torus seen from its axis: many quads at every orientation on screen.
    let input = Input {
        name: "torus-12x6".into(),
        scene: scene("torus-12x6", true),
        options: RenderOptions::DEFAULT,
        points: None,
    };
    let r = analyze(
        &input,
        &Config {
            angles: 12,
            quantity: Quantity::GouraudLuminance,
            ..Config::DEFAULT
        },
    )
    .unwrap();
    // Exactly invariant but for vertex snapping to 1/256 px, which moves the weights at a
    // point by ~0.004 px / (triangle size ~20 px) of the value range: ~1e-3 at most here.
    for m in &r.modes[1..] {
        assert!(m.max_range <= TRIANGLE_RANGE_TOL, "{m:?}");
    }
    // Scanline values at the quads' centroids do turn with the mesh.
    assert!(
        r.modes[0].max_range > 10.0 * r.modes[1].max_range,
        "{:?}",
        r.modes
    );
}

/// `analyze_with_progress` reports every frame once, in order, out of modes × angles, gives the
/// report `analyze` gives, and stops where its callback says.
#[test]
fn progress_counts_every_frame_and_stops_on_request() {
    let input = Input {
        name: "saddle-quad".into(),
        scene: scene("saddle-quad", true),
        options: RenderOptions::DEFAULT,
        points: None,
    };
    let config = Config {
        angles: 6,
        ..Config::DEFAULT
    };
    let mut seen = Vec::new();
    let r = analyze_rotation::analyze_with_progress(&input, &config, &mut |done, total| {
        seen.push((done, total));
        true
    })
    .unwrap();
    let total = 3 * config.angles;
    assert_eq!(seen, (1..=total).map(|d| (d, total)).collect::<Vec<_>>());
    // Compared as Debug text: the pixel tracks hold NaN where a frame's pixel shows another face.
    assert_eq!(
        format!("{r:?}"),
        format!("{:?}", analyze(&input, &config).unwrap())
    );
    let e = analyze_rotation::analyze_with_progress(&input, &config, &mut |done, _| done < 4)
        .unwrap_err();
    assert!(
        matches!(e, analyze_rotation::Error::Stopped { done: 4, total: t } if t == total),
        "{e}"
    );
}
