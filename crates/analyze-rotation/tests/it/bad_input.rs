//! Bad input: errors that name the problem, warnings for doubtful views, never a panic.

use crate::scene;
use analyze_rotation::{Config, Error, Input, Quantity, analyze};
use glam::Vec3;
use shadelab_core::RenderOptions;

fn input(name: &str) -> Input {
    Input {
        name: name.into(),
        scene: scene(name, false),
        options: RenderOptions::DEFAULT,
        points: None,
    }
}

#[test]
fn fewer_than_two_angles_is_refused() {
    for k in [0, 1] {
        let e = analyze(
            &input("saddle-quad"),
            &Config {
                angles: k,
                ..Config::DEFAULT
            },
        )
        .unwrap_err();
        assert!(matches!(e, Error::TooFewAngles(_)), "{e}");
        assert!(e.to_string().contains("at least 2"));
    }
}

#[test]
fn bad_sweep_is_refused() {
    for s in [0.0, -10.0, 400.0, f64::NAN] {
        let e = analyze(
            &input("saddle-quad"),
            &Config {
                sweep_deg: s,
                ..Config::DEFAULT
            },
        )
        .unwrap_err();
        assert!(matches!(e, Error::BadSweep(_)), "{e}");
    }
}

#[test]
fn point_off_the_mesh_is_refused() {
    let mut i = input("saddle-quad");
    i.points = Some(vec![Vec3::new(2.0, 0.5, 0.0)]);
    let e = analyze(&i, &Config::DEFAULT).unwrap_err();
    assert!(e.to_string().contains("lies on no face"), "{e}");
    i.points = Some(vec![Vec3::new(0.5, 0.5, 0.3)]);
    assert!(analyze(&i, &Config::DEFAULT).is_err());
}

#[test]
fn scalars_asked_of_a_mesh_without_them_are_refused() {
    let e = analyze(
        &input("cube"),
        &Config {
            quantity: Quantity::Scalar,
            ..Config::DEFAULT
        },
    )
    .unwrap_err();
    assert!(matches!(e, Error::NoScalars), "{e}");
}

#[test]
fn camera_inside_the_mesh_gets_a_warning() {
    let mut i = input("cube");
    i.scene.camera = shadelab_core::Camera::new(
        Vec3::new(0.1, 0.0, 0.2),
        Vec3::new(0.1, 0.0, -1.0),
        Vec3::Y,
        shadelab_core::Projection::Perspective { fovy: 1.5 },
        0.01,
        10.0,
    )
    .unwrap();
    match analyze(&i, &Config::DEFAULT) {
        Ok(r) => assert!(
            r.warnings.iter().any(|w| w.contains("inside the mesh")),
            "{:?}",
            r.warnings
        ),
        Err(e) => assert!(matches!(e, Error::NothingVisible), "{e}"),
    }
}

#[test]
fn triangle_only_mesh_says_so() {
    let r = analyze(
        &input("icosphere-1"),
        &Config {
            angles: 4,
            ..Config::DEFAULT
        },
    )
    .unwrap();
    assert!(
        r.warnings.iter().any(|w| w.contains("only triangles")),
        "{:?}",
        r.warnings
    );
    assert!(r.split_disagreement < 1e-9);
}

#[test]
fn second_mesh_in_the_scene_does_not_confuse_face_numbers() {
    // The followed saddle quad shares the view with a cube drawn in front of part of it: the
    // cube's faces (numbered in its own mesh) must not be mistaken for the quad's.
    let mut i = input("saddle-quad");
    let cube = shadelab_mesh::generate::generate("cube").unwrap().mesh;
    i.scene.meshes.push(cube);
    i.scene.graph.nodes.push(shadelab_core::Node {
        name: "cube".into(),
        transform: shadelab_core::Transform::Trs {
            translate: Vec3::new(0.5, 0.5, 0.5),
            axis: Vec3::Z,
            angle: 0.3,
            scale: Vec3::splat(0.1),
        },
        children: vec![],
        mesh: Some((1, 0)),
    });
    let r = analyze(
        &i,
        &Config {
            angles: 6,
            ..Config::DEFAULT
        },
    )
    .unwrap();
    assert!(
        r.warnings.iter().any(|w| w.contains("2 instances")),
        "{:?}",
        r.warnings
    );
    // The cube hides the centre: pixel values are missing there, analytic ones are not.
    let t = &r.points[0].tracks[0];
    assert!(t.values.iter().all(|v| v.is_finite()));
    assert!(t.pixel.iter().all(|v| v.is_nan()), "{:?}", t.pixel);
}
