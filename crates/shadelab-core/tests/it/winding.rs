//! `Scene::winding_number` against its closed form: an integer count of how many closed,
//! outward-wound surfaces enclose the point (1 inside a cube, 0 outside, 2 inside two overlapping
//! instances), unchanged by a mirroring instance transform (the determinant's sign restores the
//! orientation).

use glam::{DVec3, Mat4, Vec3};
use shadelab_core::{Camera, Lighting, Material, Mesh, Node, Projection, Scene, Transform};

/// The solid angles of the triangles sum to a multiple of 4π up to f64 rounding of a few dozen
/// atan2 terms (~1e-15 each); 1e-9 is far above that and far below any fractional answer.
const WINDING_TOL: f64 = 1e-9;

/// The cube [−1, 1]³ with outward (counter-clockwise seen from outside) quads.
fn cube() -> Mesh {
    let p = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
        )
    };
    let faces = [
        vec![0, 2, 3, 1], // z = −1
        vec![4, 5, 7, 6], // z = +1
        vec![0, 1, 5, 4], // y = −1
        vec![2, 6, 7, 3], // y = +1
        vec![0, 4, 6, 2], // x = −1
        vec![1, 3, 7, 5], // x = +1
    ];
    Mesh::new((0..8).map(p).collect(), &faces).expect("valid cube")
}

fn scene() -> Scene {
    let cam = Camera::new(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective { fovy: 1.0 },
        0.1,
        100.0,
    )
    .expect("camera");
    Scene::single(cube(), Material::PLASTIC, cam, Lighting::default(), 8, 8)
}

#[test]
fn analytic_winding_number_counts_enclosing_surfaces() {
    let s = scene();
    // The cube's faces are outward: a face normal points away from the centre.
    let n0 = s.meshes[0].face_normal_unnormalized(0);
    assert!(n0.z < 0.0, "face z = −1 winds outward");
    for (p, want) in [
        (DVec3::ZERO, 1.0),
        (DVec3::new(0.9, -0.5, 0.3), 1.0),
        (DVec3::new(3.0, 0.0, 0.0), 0.0),
        (DVec3::new(0.0, 0.0, 5.0), 0.0),
    ] {
        let w = s.winding_number(p, shadelab_core::render::DEFAULT_MAX_INSTANCES);
        assert!((w - want).abs() < WINDING_TOL, "{p}: {w}, expected {want}");
    }

    // Two instances: the cube and a copy mirrored in x and shifted by 0.5 (negative determinant).
    let mut two = scene();
    two.graph.nodes = vec![
        Node {
            name: "root".into(),
            transform: Transform::IDENTITY,
            children: vec![1, 2],
            mesh: None,
        },
        Node {
            name: "a".into(),
            transform: Transform::IDENTITY,
            children: vec![],
            mesh: Some((0, 0)),
        },
        Node {
            name: "mirrored".into(),
            transform: Transform::Matrix(
                Mat4::from_translation(Vec3::new(0.5, 0.0, 0.0))
                    * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
            ),
            children: vec![],
            mesh: Some((0, 0)),
        },
    ];
    for (p, want) in [
        (DVec3::new(0.0, 0.0, 0.0), 2.0),
        (DVec3::new(-0.8, 0.0, 0.0), 1.0),
        (DVec3::new(1.3, 0.0, 0.0), 1.0),
        (DVec3::new(2.0, 0.0, 0.0), 0.0),
    ] {
        let w = two.winding_number(p, shadelab_core::render::DEFAULT_MAX_INSTANCES);
        assert!(
            (w - want).abs() < WINDING_TOL,
            "two instances at {p}: {w}, expected {want}"
        );
    }
}
