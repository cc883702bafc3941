//! Meshes without T-junctions report none: the committed fixtures (the scanned bunny included)
//! and every generator except the T-junction patch; and random quadtree refinements report
//! exactly the T-vertices their construction makes, and repair to none.

use crate::common::quadtree_grid_with;
use analyze_shared_vertices::{Config, Input, analyze};
use glam::Vec3;
use proptest::prelude::*;
use shadelab_core::RenderOptions;
use shadelab_core::{Camera, Light, Lighting, Material, Mesh, Projection, Scene};
use shadelab_mesh::repair::{find_t_vertices, split_t_junctions};
use shadelab_mesh::topology::TopologyOptions;
use std::path::PathBuf;

fn fixtures_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/meshes")
}

/// An orthographic view of the whole mesh with one directional light.
fn framed(mesh: Mesh) -> Scene {
    let (lo, hi) = mesh.bounds().unwrap();
    let c = 0.5 * (lo + hi);
    let r = (0.5 * (hi - lo).length()).max(1e-3);
    let camera = Camera::new(
        c + Vec3::new(0.3, 0.4, 1.0).normalize() * 4.0 * r,
        c,
        Vec3::Y,
        Projection::Orthographic { height: 2.5 * r },
        r,
        8.0 * r,
    )
    .unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(Vec3::new(-0.4, 0.5, 0.8), Vec3::ONE).unwrap()],
        ..Lighting::default()
    };
    Scene::single(mesh, Material::PLASTIC, camera, lighting, 96, 96)
}

fn conforming_meshes() -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(fixtures_dir()).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.extension().is_some_and(|e| e == "obj") && !name.starts_with("t-junction") {
            out.push((name, shadelab_mesh::obj::load_obj(&path).unwrap().mesh));
        }
    }
    assert!(
        out.iter().any(|(n, _)| n.starts_with("bunny")),
        "the bunny fixture is present"
    );
    for &name in shadelab_mesh::generate::EXAMPLE_NAMES {
        if name != "t-junction-patch" {
            out.push((
                name.to_string(),
                shadelab_mesh::generate::generate(name).unwrap().mesh,
            ));
        }
    }
    out
}

#[test]
fn analytic_conforming_fixtures_and_generators_have_no_t_vertex() {
    for (name, mesh) in conforming_meshes() {
        let r = analyze(
            &Input {
                scene: framed(mesh),
                options: RenderOptions::DEFAULT,
            },
            &Config::default(),
        )
        .unwrap();
        assert_eq!(
            (r.t_vertices, r.crack_pixels, r.double_hit_pixels),
            (0, 0, 0),
            "{name}"
        );
    }
}

#[test]
fn analytic_t_junction_patch_fixture_has_its_one_t_vertex() {
    let mesh = shadelab_mesh::obj::load_obj(&fixtures_dir().join("t-junction-patch.obj"))
        .unwrap()
        .mesh;
    let tv = find_t_vertices(&mesh, &TopologyOptions::default());
    assert_eq!(tv.len(), 1);
    assert_eq!(tv[0].position, Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(tv[0].t, 0.5);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Any set of refined cells of a 5×5 grid: the T-vertices found are exactly the midpoints
    /// of the sides between refined and unrefined cells, and after repair none remain while
    /// the vertex arrays and the total area are unchanged.
    #[test]
    fn prop_quadtree_t_vertices_are_found_and_repaired(mask in 0u32..(1 << 25)) {
        let refined: Vec<(i32, i32)> =
            (0..25).filter(|k| mask >> k & 1 == 1).map(|k| (k % 5, k / 5)).collect();
        let (mesh, expected) = quadtree_grid_with(5, &refined);
        let tv = find_t_vertices(&mesh, &TopologyOptions::default());
        let mut found: Vec<(f64, f64)> =
            tv.iter().map(|t| (t.position.x as f64, t.position.y as f64)).collect();
        found.sort_by(|a, b| a.partial_cmp(b).unwrap());
        prop_assert_eq!(&found, &expected);
        let fixed = split_t_junctions(&mesh, &TopologyOptions::default());
        prop_assert_eq!(fixed.remaining, 0);
        prop_assert_eq!(fixed.forced_slivers, 0);
        prop_assert_eq!(fixed.inserted, expected.len());
        prop_assert!(find_t_vertices(&fixed.mesh, &TopologyOptions::default()).is_empty());
        prop_assert_eq!(&fixed.mesh.positions, &mesh.positions);
        prop_assert_eq!(&fixed.mesh.normals, &mesh.normals);
        let area = |m: &Mesh| -> f64 {
            (0..m.face_count()).map(|f| 0.5 * m.face_normal_unnormalized(f).z as f64).sum()
        };
        prop_assert!((area(&fixed.mesh) - 25.0).abs() < 1e-9);
    }
}
