//! Invariances of the detector.

use analyze_normals::{Config, Input, analyze};
use glam::{Quat, Vec3};
use proptest::prelude::*;
use shadelab_mesh::generate::generate;

fn rotated(name: &str, q: Quat) -> Input {
    let g = generate(name).unwrap();
    let mut mesh = g.mesh;
    for p in &mut mesh.positions {
        *p = q * *p;
    }
    for n in &mut mesh.normals {
        *n = q * *n;
    }
    Input {
        name: g.name,
        mesh,
        surface: None,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// The detector depends on angles only: a rotated strip flags the same vertices, a rotated
    /// sphere none.
    #[test]
    fn prop_detector_is_rotation_invariant(
        axis in prop::array::uniform3(-1.0f32..1.0),
        turn in 0.0f32..std::f32::consts::TAU,
    ) {
        let axis = Vec3::from_array(axis).try_normalize().unwrap_or(Vec3::X);
        let q = Quat::from_axis_angle(axis, turn);
        let strip = analyze(&rotated("corrugated-8", q), &Config::DEFAULT).unwrap();
        let got: Vec<u32> = strip.flagged.iter().map(|f| f.index).collect();
        prop_assert_eq!(got, (2..16).collect::<Vec<u32>>());
        let sphere = analyze(&rotated("uv-sphere-16x8", q), &Config::DEFAULT).unwrap();
        prop_assert_eq!(sphere.flagged_vertices, 0);
    }
}
