//! Generators: validity, winding, analytic normals, the name registry and its errors.

use glam::Vec3;
use shadelab_mesh::generate::{self, AnalyticSurface, EXAMPLE_NAMES, generate};
use shadelab_mesh::triangulate::{Diagonal, Triangulation, triangulate};

/// f32 rounding of unit-sized coordinates through sin/cos and normalisation: a few ULPs of 1.
const UNIT_F32_TOL: f32 = 1e-5;

fn all_names() -> Vec<&'static str> {
    let mut v = EXAMPLE_NAMES.to_vec();
    v.extend_from_slice(&[
        "uv-sphere-3x2",
        "icosphere-0",
        "cylinder-3",
        "cone-3-capped",
        "torus-3x3",
        "plane-1x1",
        "corrugated-2",
    ]);
    v
}

#[test]
fn analytic_generated_meshes_are_valid_outward_and_nondegenerate() {
    for name in all_names() {
        let g = generate(name).unwrap();
        assert_eq!(g.name, name, "canonical name round-trips");
        let m = &g.mesh;
        m.validate().unwrap();
        assert_eq!(
            m.normals.len(),
            m.positions.len(),
            "{name}: one normal per vertex"
        );
        let centroid_all = m.positions.iter().copied().sum::<Vec3>() / m.positions.len() as f32;
        for f in 0..m.face_count() {
            let n = m.face_normal_unnormalized(f);
            assert!(n.length() > 1e-6, "{name}: face {f} has zero area");
            let face = m.face(f);
            let c = face.iter().map(|&i| m.positions[i as usize]).sum::<Vec3>() / face.len() as f32;
            // Outward reference: the stored vertex normals (checked against the analytic ones
            // below), or for the cube, whose corners are shared, the direction from its centre.
            let reference: Vec3 = if name == "cube" {
                c - centroid_all
            } else {
                face.iter().map(|&i| m.normals[i as usize]).sum()
            };
            assert!(
                n.dot(reference) > 0.0,
                "{name}: face {f} winds clockwise seen from outside"
            );
        }
    }
}

#[test]
fn analytic_smooth_surfaces_store_their_analytic_normals_at_vertices() {
    for name in [
        "uv-sphere-32x16",
        "icosphere-3",
        "torus-32x16",
        "cylinder-16",
        "cone-16",
    ] {
        let g = generate(name).unwrap();
        let s = g.surface.unwrap();
        for (i, (&p, &n)) in g.mesh.positions.iter().zip(&g.mesh.normals).enumerate() {
            let q = s.project(p);
            if name.starts_with("cone") && p == Vec3::Y {
                assert!(q.is_none(), "{name}: the apex has no normal");
                continue;
            }
            let q = q.unwrap_or_else(|| panic!("{name}: vertex {i} has a projection"));
            assert!(
                (q - p).length() < UNIT_F32_TOL,
                "{name}: vertex {i} lies on the surface"
            );
            let na = s.normal_at(p).unwrap();
            assert!(
                (na - n).length() < UNIT_F32_TOL,
                "{name}: vertex {i} normal {n} vs {na}"
            );
        }
    }
}

#[test]
fn analytic_cylinder_rims_are_creases_only_when_capped() {
    let rim = Vec3::new(1.0, 1.0, 0.0);
    let open = generate("cylinder-8").unwrap().surface.unwrap();
    let closed = generate("cylinder-8-capped").unwrap().surface.unwrap();
    assert_eq!(open.normal_at(rim), Some(Vec3::X));
    assert_eq!(closed.normal_at(rim), None);
    assert_eq!(closed.normal_at(Vec3::new(0.2, 0.99, 0.0)), Some(Vec3::Y));
    assert_eq!(closed.normal_at(Vec3::new(0.9, 0.2, 0.0)), Some(Vec3::X));
}

#[test]
fn analytic_sphere_and_cube_counts() {
    let g = generate("uv-sphere-32x16").unwrap();
    assert_eq!(g.mesh.positions.len(), 2 + 32 * 15);
    assert_eq!(g.mesh.triangle_count(), 2 * 32 * 15);
    let faces_with_3 = g.mesh.faces().filter(|f| f.len() == 3).count();
    assert_eq!(faces_with_3, 64, "triangles exactly at the poles");
    let ico = generate("icosphere-3").unwrap();
    assert_eq!(ico.mesh.face_count(), 20 * 64);
    assert_eq!(ico.mesh.positions.len(), 10 * 64 + 2);
    assert_eq!(generate("cube").unwrap().mesh.positions.len(), 8);
}

#[test]
fn analytic_saddle_quad_and_t_patch() {
    let s = generate("saddle-quad").unwrap();
    assert_eq!(s.mesh.scalars, vec![0.0, 1.0, 0.0, 1.0]);
    assert_eq!(s.mesh.face(0), &[0, 1, 2, 3]);
    let t = generate("t-junction-patch").unwrap();
    let tv = t.mesh.positions[generate::T_JUNCTION_VERTEX as usize];
    assert_eq!(tv, Vec3::new(1.0, 1.0, 0.0));
    assert!(!t.mesh.face(0).contains(&generate::T_JUNCTION_VERTEX));
}

#[test]
fn analytic_triangulation_diagonals() {
    let s = generate("saddle-quad").unwrap().mesh;
    let fan = triangulate(&s, Triangulation::Fan);
    assert_eq!(fan.mesh.indices, vec![0, 1, 2, 0, 2, 3]);
    let d02 = triangulate(&s, Triangulation::QuadDiagonal(Diagonal::V0V2));
    assert_eq!(d02.mesh.indices, fan.mesh.indices);
    let d13 = triangulate(&s, Triangulation::QuadDiagonal(Diagonal::V1V3));
    assert_eq!(d13.mesh.indices, vec![0, 1, 3, 1, 2, 3]);
    assert_eq!(d13.source_face, vec![0, 0]);
    let sphere = generate("uv-sphere-8x4").unwrap().mesh;
    let t = triangulate(&sphere, Triangulation::QuadDiagonal(Diagonal::V1V3));
    t.mesh.validate().unwrap();
    assert_eq!(t.mesh.face_count(), sphere.triangle_count());
    assert_eq!(t.mesh.scalars, sphere.scalars);
}

#[test]
fn analytic_bad_names_are_rejected_with_what_was_expected() {
    for (name, needle) in [
        ("cylinder-2", "at least 3"),
        ("uv-sphere-32", "segmentsxrings"),
        ("uv-sphere-2x8", "segments must be at least 3"),
        ("uv-sphere-8x1", "rings must be at least 2"),
        ("torus-abcx3", "whole number"),
        ("icosphere-20", "limit"),
        ("teapot", "expected one of"),
        ("cone-", "whole number"),
        ("plane-0x3", "columns"),
        ("corrugated-1", "at least 2"),
    ] {
        let e = generate(name).unwrap_err().to_string();
        assert!(e.contains(needle), "{name}: {e}");
        assert!(e.contains(name), "{name}: error names the input: {e}");
    }
}

#[test]
fn analytic_plane_surface_projects() {
    let s = AnalyticSurface::Plane {
        normal: Vec3::Z,
        offset: 0.5,
    };
    assert_eq!(
        s.project(Vec3::new(1.0, 2.0, 3.0)),
        Some(Vec3::new(1.0, 2.0, 0.5))
    );
}
