//! The four weightings against closed forms: Max exact on sphere vertices, angle weights give the
//! cube diagonal; the report's numbers are the mesh crate's numbers.

use crate::report_of;
use analyze_normals::{Config, Input, analyze};
use glam::Vec3;
use shadelab_mesh::generate::generate;
use shadelab_mesh::normals::{Weighting, vertex_normals};
use shadelab_mesh::triangulate::{Triangulation, triangulate};

/// Max's weights on an icosphere (f32 positions ~6e-8 off the sphere; the mesh crate's bound,
/// the required "within 1e-6 rad").
const MAX_SPHERE_TOL_RAD: f64 = 1e-6;

/// The report and a direct call into the mesh crate compute the same f32 normals; the angle to
/// the analytic normal then agrees to f64 rounding of one atan2.
const SAME_NUMBER_TOL_RAD: f64 = 1e-12;

/// A unit normal in f32 against the exact diagonal: f32 rounding of the components.
const DIAGONAL_TOL: f32 = 1e-6;

fn angle(a: Vec3, b: Vec3) -> f64 {
    let (a, b) = (a.as_dvec3(), b.as_dvec3());
    a.cross(b).length().atan2(a.dot(b))
}

#[test]
fn analytic_max_weights_exact_on_icospheres_and_report_matches_the_mesh_crate() {
    for k in 1..=3 {
        let name = format!("icosphere-{k}");
        let r = report_of(&name, &Config::DEFAULT);
        let g = generate(&name).unwrap();
        for (row, w) in r.schemes.iter().zip(Weighting::ALL) {
            let n = vertex_normals(&g.mesh, w).normals;
            let direct: Vec<f64> = g
                .mesh
                .positions
                .iter()
                .zip(&n)
                .map(|(p, n)| angle(g.surface.unwrap().normal_at(*p).unwrap(), *n))
                .collect();
            let direct_max = direct.iter().copied().fold(0.0, f64::max);
            let direct_mean = direct.iter().sum::<f64>() / direct.len() as f64;
            let e = row.error.unwrap();
            assert_eq!(e.count, g.mesh.positions.len());
            assert!(
                (e.max - direct_max).abs() < SAME_NUMBER_TOL_RAD,
                "{name} {}",
                row.weighting
            );
            assert!((e.mean - direct_mean).abs() < SAME_NUMBER_TOL_RAD);
            eprintln!(
                "{name} {:>7}: max {:.3e} rad, mean {:.3e} rad",
                row.weighting, e.max, e.mean
            );
        }
        let max = r.schemes[3].error.unwrap();
        assert_eq!(r.schemes[3].weighting, "max");
        assert!(max.max < MAX_SPHERE_TOL_RAD, "{name}: {}", max.max);
        if k >= 2 {
            // Irregular fans: the other weightings are not exact.
            assert!(r.schemes[0].error.unwrap().max > 10.0 * MAX_SPHERE_TOL_RAD);
        }
    }
}

#[test]
fn analytic_uv_sphere_errors_reported() {
    // UV-sphere vertices all lie on the sphere: Max's weights are exact there too (its planar
    // quads weigh each corner like the triangle of its two edges).
    let r = report_of("uv-sphere-32x16", &Config::DEFAULT);
    for row in &r.schemes {
        let e = row.error.unwrap();
        eprintln!(
            "uv-sphere-32x16 {:>7}: max {:.3e} rad, mean {:.3e} rad, p95 {:.3e} rad",
            row.weighting, e.max, e.mean, e.p95
        );
        assert_eq!(e.count, 32 * 15 + 2);
    }
    assert!(r.schemes[3].error.unwrap().max < MAX_SPHERE_TOL_RAD);
    // The generator's own normals are the analytic ones.
    assert!(r.given_error.unwrap().max < MAX_SPHERE_TOL_RAD);
}

#[test]
fn analytic_angle_weights_give_the_cube_diagonal_in_the_report() {
    let cube = generate("cube").unwrap();
    let tri = triangulate(&cube.mesh, Triangulation::Fan).mesh;
    let r = analyze(
        &Input {
            name: "cube (fan)".into(),
            mesh: tri,
            surface: None,
        },
        &Config {
            per_vertex: true,
            ..Config::DEFAULT
        },
    )
    .unwrap();
    assert_eq!(r.vertices_detail.len(), 8);
    for v in &r.vertices_detail {
        let diagonal = Vec3::from_array(v.position).normalize();
        let n = Vec3::from_array(v.schemes.angle);
        assert!(
            (n - diagonal).abs().max_element() < DIAGONAL_TOL,
            "corner {:?}: {n}",
            v.position
        );
    }
    // Against the cube's stored diagonals: angle weights agree, uniform and area do not (fan
    // triangles give some corners one triangle of a face, others two).
    let vs = |i: usize| r.schemes[i].vs_given.unwrap().max;
    assert!(vs(2) < 1e-6, "{}", vs(2));
    assert!(vs(0) > 0.1 && vs(1) > 0.1);
    eprintln!(
        "cube (fan) vs diagonal: uniform {:.4} area {:.4} angle {:.2e} max {:.4} rad",
        vs(0),
        vs(1),
        vs(2),
        vs(3)
    );
}

#[test]
fn analytic_rims_and_apex_are_left_out_of_the_errors() {
    // The capped cylinder's rims: welded, and the analytic normal is undefined there.
    let r = report_of("cylinder-16-capped", &Config::DEFAULT);
    assert_eq!(r.welded_vertices, 32);
    assert_eq!(r.analytic_undefined_vertices, 32);
    assert_eq!(r.schemes[0].error.unwrap().count, 0);
    let cone = report_of("cone-16", &Config::DEFAULT);
    // 16 apex copies weld into one, which has no normal.
    assert_eq!(cone.welded_vertices, 17);
    assert_eq!(cone.analytic_undefined_vertices, 1);
}
