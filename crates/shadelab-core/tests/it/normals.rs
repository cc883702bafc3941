//! Normals go to world space with the inverse transpose of the model matrix (docs/model.md §2): it
//! keeps them perpendicular to transformed tangents under non-uniform scale, where `M n` does not
//! (the seed's `scale (4, 1, 1)`). Exercised through the scene graph, which computes the matrix.

use crate::common::{unit_vec3, vec3_in};
use proptest::prelude::*;
use shadelab_core::glam::{Mat3, Vec3};
use shadelab_core::{Node, SceneGraph, Transform};

/// Cosine between a transformed normal and tangent that counts as perpendicular: f32 inverse of a
/// matrix with condition number ≤ 10⁴ (scales in [0.1, 10], two levels) loses ~4 digits of 7.
const PERP_COS_TOL: f32 = 2e-3;

/// The normal matrix the scene graph computes for a two-level chain parent → child.
fn normal_matrix_of(parent: Transform, child: Transform) -> (Mat3, Mat3) {
    let graph = SceneGraph {
        nodes: vec![
            Node {
                name: "parent".into(),
                transform: parent,
                children: vec![1],
                mesh: None,
            },
            Node {
                name: "child".into(),
                transform: child,
                children: vec![],
                mesh: Some((0, 0)),
            },
        ],
    };
    graph.validate(1, 1).expect("valid graph");
    let inst = graph.instances(10).expect("one instance");
    assert_eq!(inst.len(), 1);
    (
        Mat3::from_mat4(inst[0].world_from_object),
        inst[0].normal_matrix,
    )
}

fn scale_component() -> impl Strategy<Value = f32> {
    prop_oneof![0.1f32..10.0, -10.0f32..-0.1]
}

fn trs() -> impl Strategy<Value = Transform> {
    (
        vec3_in(-5.0, 5.0),
        unit_vec3(),
        -3.2f32..3.2,
        [scale_component(), scale_component(), scale_component()],
    )
        .prop_map(|(translate, axis, angle, s)| Transform::Trs {
            translate,
            axis,
            angle,
            scale: Vec3::from_array(s),
        })
}

/// Cosine of the angle between a and b.
fn cos_between(a: Vec3, b: Vec3) -> f32 {
    a.dot(b) / (a.length() * b.length())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// For any tangent t ⟂ n, the world normal (M⁻¹)ᵀ n is perpendicular to the world tangent M t,
    /// under any composition of rotations, translations and non-uniform (even mirroring) scales.
    #[test]
    fn prop_inverse_transpose_keeps_normals_perpendicular(parent in trs(), child in trs(),
                                                          n in unit_vec3(), helper in unit_vec3()) {
        let t = n.cross(helper);
        prop_assume!(t.length() > 0.1);
        let (m, nm) = normal_matrix_of(parent, child);
        let c = cos_between(nm * n, m * t);
        prop_assert!(c.abs() < PERP_COS_TOL, "cos(N', T') = {c}");
    }
}

/// The seed's counterexample: under scale (4, 1, 1) the 45° normal n = (1, 1, 0)/√2 of the
/// tangent t = (1, −1, 0) maps by `M n` to (4, 1, 0), which is not perpendicular to
/// M t = (4, −1, 0) (dot 15), while (M⁻¹)ᵀ n ∝ (1/4, 1, 0) is.
#[test]
fn analytic_m_n_breaks_under_scale_4_1_1() {
    let scale = Transform::Trs {
        translate: Vec3::ZERO,
        axis: Vec3::Z,
        angle: 0.0,
        scale: Vec3::new(4.0, 1.0, 1.0),
    };
    let (m, nm) = normal_matrix_of(Transform::IDENTITY, scale);
    let n = Vec3::new(1.0, 1.0, 0.0).normalize();
    let t = Vec3::new(1.0, -1.0, 0.0);
    let wrong = cos_between(m * n, m * t);
    let right = cos_between(nm * n, m * t);
    assert!(
        (wrong - 15.0 / 17.0).abs() < 1e-6,
        "M n is off by acos({wrong}); the closed form is 15/17"
    );
    assert!(right.abs() < 1e-6, "(M⁻¹)ᵀ n: cos = {right}");
    // And the counterexample is not special: most tangent planes of a random normal fail with M n.
    let mut failures = 0;
    for k in 0..100 {
        let a = k as f32 * 0.7;
        let n = Vec3::new(a.cos(), a.sin() * 0.6, a.sin() * 0.8);
        let t = n.cross(Vec3::new(0.3, -0.2, 0.9)).normalize();
        if cos_between(m * n, m * t).abs() > PERP_COS_TOL {
            failures += 1;
        }
    }
    assert!(failures > 50, "M n failed only {failures} of 100 times");
}
