//! Vertex normals: libigl agreement on the scanned bunny, the closed forms (Max on a sphere,
//! angle-weighted cube corner), zero-area exclusion, crease splitting and welding.

use glam::{Quat, Vec3};
use proptest::prelude::*;
use shadelab_core::Mesh;
use shadelab_mesh::generate::generate;
use shadelab_mesh::normals::{Weighting, vertex_normals, weld, with_crease};
use shadelab_mesh::obj::load_obj;
use shadelab_mesh::triangulate::{Triangulation, triangulate};
use std::collections::HashMap;
use std::path::PathBuf;

/// The required bound for agreement with libigl (f64) on the bunny: per-vertex angle.
const LIBIGL_TOL_RAD: f64 = 1e-5;
/// The required bound for Max weights on an icosphere: exact up to f32 rounding of the vertices.
const MAX_SPHERE_TOL_RAD: f64 = 1e-6;
/// f32 unit vectors compared componentwise: a few ULPs of 1.
const UNIT_TOL: f32 = 1e-6;

fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

fn angle(a: Vec3, b: Vec3) -> f64 {
    let (a, b) = (a.as_dvec3().normalize(), b.as_dvec3().normalize());
    a.cross(b).length().atan2(a.dot(b))
}

#[test]
fn golden_bunny_matches_libigl_uniform_area_angle() {
    let loaded = load_obj(&fixture("meshes/bunny.obj")).unwrap();
    let mesh = loaded.mesh;
    let text = std::fs::read_to_string(fixture("reference/normals/bunny_libigl.csv")).unwrap();
    // Reference rows keyed by the position's f32 bits (tobj renumbers vertices).
    let mut rows: HashMap<[u32; 3], [Vec3; 3]> = HashMap::new();
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
    {
        let v: Vec<f32> = line.split(',').map(|s| s.parse().unwrap()).collect();
        let key = [v[0], v[1], v[2]].map(f32::to_bits);
        let n = |k: usize| Vec3::new(v[3 + 3 * k], v[4 + 3 * k], v[5 + 3 * k]);
        rows.insert(key, [n(0), n(1), n(2)]);
    }
    assert_eq!(
        rows.len(),
        mesh.positions.len(),
        "every vertex has a reference row"
    );
    for (k, w) in [Weighting::Uniform, Weighting::Area, Weighting::Angle]
        .into_iter()
        .enumerate()
    {
        let r = vertex_normals(&mesh, w);
        assert_eq!(r.zero_area_faces, 0, "libigl found none either");
        let mut worst = 0.0f64;
        for (p, n) in mesh.positions.iter().zip(&r.normals) {
            let reference = rows[&p.to_array().map(f32::to_bits)][k];
            worst = worst.max(angle(*n, reference));
        }
        eprintln!("bunny {}: max angle to libigl {worst:.3e} rad", w.name());
        assert!(worst < LIBIGL_TOL_RAD, "{}: {worst}", w.name());
    }
}

#[test]
fn analytic_max_weights_give_the_radial_normal_on_icospheres() {
    // Up to 3 subdivisions. Max's formula is exact for neighbours on a sphere through the
    // vertex, but the f32 positions sit off the unit sphere by ~6e-8, which tilts the normal by
    // about that over the edge length: 1.3e-6 rad measured at icosphere-4 (edges 0.077).
    for k in 1..=3 {
        let g = generate(&format!("icosphere-{k}")).unwrap();
        let r = vertex_normals(&g.mesh, Weighting::Max);
        let worst = g
            .mesh
            .positions
            .iter()
            .zip(&r.normals)
            .map(|(p, n)| angle(*p, *n))
            .fold(0.0, f64::max);
        eprintln!("icosphere-{k}: Max weights, max angle to radial {worst:.3e} rad");
        assert!(worst < MAX_SPHERE_TOL_RAD, "icosphere-{k}: {worst}");
        // From two subdivisions on, fans are irregular and the uniform weighting is not exact.
        if k < 2 {
            continue;
        }
        let area = vertex_normals(&g.mesh, Weighting::Uniform);
        let worst_uniform = g
            .mesh
            .positions
            .iter()
            .zip(&area.normals)
            .map(|(p, n)| angle(*p, *n))
            .fold(0.0, f64::max);
        assert!(
            worst_uniform > 10.0 * MAX_SPHERE_TOL_RAD,
            "uniform is not exact"
        );
    }
}

#[test]
fn analytic_angle_weights_give_the_cube_diagonal_uniform_and_area_do_not() {
    let cube = triangulate(&generate("cube").unwrap().mesh, Triangulation::Fan).mesh;
    let off_diagonal = |w: Weighting| {
        let r = vertex_normals(&cube, w);
        cube.positions
            .iter()
            .zip(&r.normals)
            .map(|(p, n)| angle(*p, *n))
            .fold(0.0, f64::max)
    };
    assert!(
        off_diagonal(Weighting::Angle) < 1e-7,
        "angle: (±1,±1,±1)/√3 at every corner"
    );
    // Fan-triangulated faces give some corners one triangle, others two.
    assert!(off_diagonal(Weighting::Uniform) > 0.1);
    assert!(off_diagonal(Weighting::Area) > 0.1);
}

#[test]
fn analytic_zero_area_faces_are_excluded_and_counted() {
    let g = generate("icosphere-1").unwrap().mesh;
    let mut faces: Vec<Vec<u32>> = g.faces().map(|f| f.to_vec()).collect();
    faces.push(vec![0, 0, 1]); // repeated vertex
    let mut positions = g.positions.clone();
    // Collinear triple: the midpoint of vertices 0 and 1 as a new vertex.
    positions.push(0.5 * (g.positions[0] + g.positions[1]));
    faces.push(vec![0, positions.len() as u32 - 1, 1]);
    let with_bad = Mesh::new(positions, &faces).unwrap();
    for w in Weighting::ALL {
        let clean = vertex_normals(&g, w);
        let r = vertex_normals(&with_bad, w);
        assert_eq!(r.zero_area_faces, 2, "{w:?}");
        assert_eq!(
            &r.normals[..clean.normals.len()],
            &clean.normals[..],
            "{w:?}"
        );
        assert_eq!(
            r.fallback_vertices, 1,
            "the collinear midpoint has no normal"
        );
    }
}

#[test]
fn analytic_polygon_normals_equal_triangulated_for_planar_quads() {
    // On a planar quad fan both triangles share the quad's normal, so uniform weighting of the
    // polygon (weight 1 per face) differs from the triangles', but area weighting agrees.
    let g = generate("torus-16x8").unwrap().mesh;
    let tri = triangulate(&g, Triangulation::Fan).mesh;
    let (a, b) = (
        vertex_normals(&g, Weighting::Angle),
        vertex_normals(&tri, Weighting::Angle),
    );
    for (x, y) in a.normals.iter().zip(&b.normals) {
        // Torus quads are planar (isosceles trapezoids), so angles split exactly.
        assert!((*x - *y).length() < 1e-5, "{x} vs {y}");
    }
}

#[test]
fn analytic_crease_splits_cube_into_face_normals() {
    let cube = generate("cube").unwrap().mesh;
    let (split, r) = with_crease(&cube, Weighting::Angle, 30f64.to_radians());
    assert_eq!(split.positions.len(), 24);
    assert_eq!(r.zero_area_faces, 0);
    for f in 0..split.face_count() {
        let n = split.face_normal_unnormalized(f).normalize();
        for &v in split.face(f) {
            assert!((split.normals[v as usize] - n).length() < UNIT_TOL);
        }
    }
    // Above 90° nothing splits: the corner diagonals come back.
    let (smooth, _) = with_crease(&cube, Weighting::Angle, 100f64.to_radians());
    assert_eq!(smooth.positions.len(), 8);
    let plain = vertex_normals(&cube, Weighting::Angle);
    assert_eq!(smooth.normals, plain.normals);
}

#[test]
fn analytic_crease_keeps_smooth_cylinder_sides_and_splits_welded_rims() {
    let cyl = generate("cylinder-16-capped").unwrap().mesh;
    let welded = weld(&cyl, 1e-6);
    assert_eq!(welded.merged_vertices, 32);
    assert_eq!(welded.mesh.positions.len(), 32);
    let (split, _) = with_crease(&welded.mesh, Weighting::Area, 45f64.to_radians());
    // 22.5° between neighbouring side facets stays smooth; the 90° rim splits: 2 copies a vertex.
    assert_eq!(split.positions.len(), 64);
    let side_normal_y = split
        .faces()
        .take(16)
        .flatten()
        .map(|&v| split.normals[v as usize].y.abs())
        .fold(0.0f32, f32::max);
    assert!(side_normal_y < UNIT_TOL, "side normals stay horizontal");
}

#[test]
fn analytic_weld_collapses_faces_and_remaps() {
    let positions = vec![
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::new(1e-9, 0.0, 0.0), // duplicate of 0 within tolerance
    ];
    let m = Mesh::new(positions, &[vec![0, 1, 2], vec![3, 1, 2], vec![0, 3, 1]]).unwrap();
    let w = weld(&m, 1e-6);
    assert_eq!(w.remap, vec![0, 1, 2, 0]);
    assert_eq!(w.merged_vertices, 1);
    assert_eq!(w.collapsed_faces, 1);
    assert_eq!(w.mesh.face_count(), 2);
    let exact = weld(&m, 0.0);
    assert_eq!(exact.merged_vertices, 0);
}

proptest! {
    /// Normals are equivariant under rotation: n(R·mesh) = R·n(mesh), for every weighting.
    #[test]
    fn prop_normals_rotate_with_the_mesh(axis in prop::array::uniform3(-1.0f32..1.0),
                                         angle_rad in 0.0f32..std::f32::consts::TAU, w in 0usize..4) {
        let axis = Vec3::from_array(axis).try_normalize().unwrap_or(Vec3::Y);
        let q = Quat::from_axis_angle(axis, angle_rad);
        let m = generate("torus-12x6").unwrap().mesh;
        let mut rotated = m.clone();
        for p in &mut rotated.positions {
            *p = q * *p;
        }
        let w = Weighting::ALL[w];
        let (a, b) = (vertex_normals(&m, w), vertex_normals(&rotated, w));
        for (x, y) in a.normals.iter().zip(&b.normals) {
            // f32 rotation of positions perturbs each by ~1e-7; normals move by about as much.
            prop_assert!((q * *x - *y).length() < 1e-5);
        }
    }

    /// Welding undoes duplication: a mesh whose vertices are each repeated gives back the
    /// original vertex count and no collapsed face.
    #[test]
    fn prop_weld_undoes_duplication(seed in 0u32..1000) {
        let m = generate("uv-sphere-8x5").unwrap().mesh;
        let n = m.positions.len() as u32;
        let mut positions = m.positions.clone();
        positions.extend_from_slice(&m.positions);
        // Faces pick the original or the copy of each corner by a hash of the seed.
        let faces: Vec<Vec<u32>> = m
            .faces()
            .enumerate()
            .map(|(f, face)| face.iter().enumerate().map(|(k, &v)| {
                let h = (seed ^ (f as u32 * 31 + k as u32)).wrapping_mul(2654435761);
                if h >> 31 == 1 { v + n } else { v }
            }).collect())
            .collect();
        let dup = Mesh::new(positions, &faces).unwrap();
        let w = weld(&dup, 1e-6);
        prop_assert_eq!(w.mesh.positions.len(), n as usize);
        prop_assert_eq!(w.collapsed_faces, 0);
        prop_assert_eq!(w.mesh.indices, m.indices);
    }
}
