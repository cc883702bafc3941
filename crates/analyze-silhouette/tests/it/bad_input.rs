//! Unusable input gets a clear error, doubtful input a warning; nothing panics.

use crate::scenes::{input, oblique, pole_view};
use analyze_silhouette::{Config, Error, ReferenceMesh, analyze};
use glam::Vec3;
use shadelab_mesh::generate::generate;

#[test]
fn reference_mesh_that_does_not_overlap_is_refused() {
    let mut inp = input("uv-sphere-16x8", Vec3::Z * 8.0, None, 6.0);
    let mut moved = generate("uv-sphere-64x32").unwrap().mesh;
    for p in &mut moved.positions {
        p.x += 2.5;
    }
    inp.reference = Some(ReferenceMesh {
        name: "moved.obj".into(),
        mesh: moved,
    });
    let e = analyze(&inp, &Config::single()).unwrap_err();
    assert!(matches!(e, Error::NoOverlap(_)), "{e}");
    assert!(e.to_string().contains("does not overlap"));
}

#[test]
fn reference_mesh_that_overlaps_poorly_gets_a_warning() {
    let mut inp = input("uv-sphere-16x8", Vec3::Z * 8.0, None, 6.0);
    let mut moved = generate("uv-sphere-64x32").unwrap().mesh;
    for p in &mut moved.positions {
        p.x += 1.5;
    }
    inp.reference = Some(ReferenceMesh {
        name: "moved.obj".into(),
        mesh: moved,
    });
    let r = analyze(&inp, &Config::single()).unwrap();
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("overlaps the input poorly"))
    );
}

#[test]
fn camera_inside_the_mesh_is_refused() {
    let mut inp = input("uv-sphere-16x8", oblique(), Some(60.0), 0.0);
    inp.scene.camera.eye = Vec3::new(0.1, 0.2, 0.3);
    inp.scene.camera.near = 0.01;
    let e = analyze(&inp, &Config::single()).unwrap_err();
    assert!(matches!(e, Error::CameraInside { .. }), "{e}");
}

#[test]
fn mesh_without_a_surface_needs_a_reference() {
    let e = analyze(&input("cube", oblique(), None, 4.0), &Config::single()).unwrap_err();
    assert!(e.to_string().contains("--reference"), "{e}");
    let e = analyze(&input("plane-2x2", oblique(), None, 4.0), &Config::single()).unwrap_err();
    assert!(matches!(e, Error::NoReference(_)), "{e}");
}

#[test]
fn nothing_in_view_is_an_error() {
    let mut inp = pole_view("uv-sphere-16x8");
    for p in &mut inp.scene.meshes[0].positions {
        p.x += 100.0;
    }
    let e = analyze(&inp, &Config::single()).unwrap_err();
    assert!(matches!(e, Error::NothingVisible { .. }), "{e}");
}

#[test]
fn outline_cut_by_the_image_border_gets_a_warning_and_stays_exact() {
    // The sphere fills the view exactly: the outline touches all four sides.
    let r = analyze(
        &input("uv-sphere-64x32", Vec3::Y * 4.0, None, 2.0),
        &Config::single(),
    )
    .unwrap();
    assert!(r.warnings.iter().any(|w| w.contains("image border")));
    let expected = analyze_silhouette::closed_form(256.0, 64);
    assert!(
        (r.max_deviation_px - expected).abs() < 0.01,
        "{}",
        r.max_deviation_px
    );
}
