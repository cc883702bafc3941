//! Closed-form checks: the T-vertices of a mesh built to contain them are exactly those found,
//! and each jump equals I(C) − [(1 − t) I(A) + t I(B)] (docs/model.md §4).

use crate::common::{gouraud, grid_scene, model, normal_at, quadtree_grid};
use analyze_shared_vertices::{Config, JumpModel, MEASURE_BAND_PX, analyze};
use glam::DVec3;
use shadelab_core::Shading;

/// Jumps are evaluated by the renderer's f32 model; the reference is f64. Intensities are below
/// 1 and the specular power is 16, so f32 rounding (~1e-7 relative) amplified 16× stays near
/// 2e-6: 1e-4 is the required bound with a wide margin.
const JUMP_TOL: f64 = 1e-4;
/// Normal-jump angles from f32 normals: acos near 1 loses precision (√(2 · 6e-8) ≈ 3.5e-4 rad
/// ≈ 0.02°) for near-parallel normals.
const ANGLE_TOL_DEG: f64 = 0.05;

fn run(shading: Shading) -> (analyze_shared_vertices::Report, Vec<(f64, f64)>) {
    let (mesh, expected) = quadtree_grid();
    let input = grid_scene(mesh, shading);
    (analyze(&input, &Config::default()).unwrap(), expected)
}

#[test]
fn analytic_quadtree_grid_t_vertices_are_exactly_the_constructed_ones() {
    let (r, expected) = run(Shading::Gouraud);
    assert_eq!(r.t_vertices, expected.len(), "{:#?}", r.vertices);
    let mut found: Vec<(f64, f64)> = r
        .vertices
        .iter()
        .map(|v| (v.position[0] as f64, v.position[1] as f64))
        .collect();
    found.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(found, expected);
    for v in &r.vertices {
        assert_eq!(v.t, 0.5, "midpoint T-vertex {v:?}");
        assert_eq!(v.offset, 0.0);
    }
    // Cell (2, 2) has T-vertices on two of its edges; every other T-edge has one.
    assert_eq!(r.t_edges, expected.len());
    assert_eq!(r.edges.len(), expected.len());
}

#[test]
fn analytic_gouraud_jump_matches_the_closed_form() {
    let (r, _) = run(Shading::Gouraud);
    assert_eq!(r.jump_model, JumpModel::Gouraud);
    let mut largest: f64 = 0.0;
    for v in &r.vertices {
        let c = DVec3::from_array(v.position.map(f64::from));
        let (a, b) = ends(v);
        let closed = gouraud(c) - ((1.0 - v.t) * gouraud(a) + v.t * gouraud(b));
        assert!(
            (v.jump - closed).abs() < JUMP_TOL && (v.gouraud_jump - closed).abs() < JUMP_TOL,
            "T-vertex {} at {c}: jump {} vs closed form {closed}",
            v.vertex,
            v.jump
        );
        largest = largest.max(closed.abs());
    }
    // The scene was built so that the jumps are far from zero (the test would be vacuous).
    assert!(largest > 0.02, "largest closed-form jump {largest}");
    assert!((r.max_abs_jump - largest).abs() < JUMP_TOL);
}

#[test]
fn analytic_phong_normal_jump_and_its_lighting_match_the_closed_form() {
    let (r, _) = run(Shading::Phong);
    assert_eq!(r.jump_model, JumpModel::Phong);
    for v in &r.vertices {
        let c = DVec3::from_array(v.position.map(f64::from));
        let (a, b) = ends(v);
        let n_lerp = ((1.0 - v.t) * normal_at(a.x, a.y) + v.t * normal_at(b.x, b.y)).normalize();
        let n_c = normal_at(c.x, c.y);
        let angle = n_c.dot(n_lerp).clamp(-1.0, 1.0).acos().to_degrees();
        assert!(
            (v.normal_jump_deg - angle).abs() < ANGLE_TOL_DEG,
            "normal jump {} vs {angle}",
            v.normal_jump_deg
        );
        let p_lerp = (1.0 - v.t) * a + v.t * b;
        let closed = model(c, n_c) - model(p_lerp, n_lerp);
        assert!(
            (v.jump - closed).abs() < JUMP_TOL,
            "Phong jump {} vs {closed}",
            v.jump
        );
    }
    assert!(r.max_normal_jump_deg > 1.0);
}

#[test]
fn analytic_profile_is_zero_at_the_ends_and_the_jump_at_the_t_vertex() {
    let (r, _) = run(Shading::Gouraud);
    for e in &r.edges {
        let first = e.profile.first().unwrap();
        let last = e.profile.last().unwrap();
        assert_eq!((first[0], last[0]), (0.0, 1.0));
        assert!(first[1].abs() < JUMP_TOL && last[1].abs() < JUMP_TOL);
        for &k in &e.vertices {
            let v = &r.vertices[k];
            let at = e.profile.iter().find(|p| p[0] == v.t).unwrap();
            assert!((at[1] - v.jump).abs() < JUMP_TOL);
        }
        // Gouraud on both sides is piecewise linear: the profile is a tent, so no sample
        // exceeds the jump at the T-vertex.
        assert!(e.max_abs_jump <= r.vertices[e.vertices[0]].jump.abs() + JUMP_TOL);
    }
}

/// A and B of a T-vertex, from the mesh, checked to be the ends of the grid cell side that C
/// halves (so the indices the analyzer reports are the right ones).
fn ends(v: &analyze_shared_vertices::TVertexRecord) -> (DVec3, DVec3) {
    let (mesh, _) = quadtree_grid();
    let p = |i: u32| mesh.positions[i as usize].as_dvec3();
    let (a, b) = (p(v.edge[0]), p(v.edge[1]));
    let c = DVec3::from_array(v.position.map(f64::from));
    assert_eq!(0.5 * (a + b), c, "C halves edge {a}–{b}");
    assert_eq!(a.distance(b), 1.0, "the edge is a unit cell's side");
    (a, b)
}

#[test]
fn analytic_off_midpoint_t_vertex_jump_matches_the_closed_form() {
    // A large quad [0, 1] × [0, 2] and two small quads whose shared vertex C = (1, 2t) splits
    // the large quad's edge (1, 0)–(1, 2) at t = 0.3, under the grid's lights and normal field.
    const T: f32 = 0.3;
    let p: Vec<glam::Vec3> = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 2.0],
        [0.0, 2.0],
        [2.0, 0.0],
        [2.0, 2.0 * T],
        [1.0, 2.0 * T],
        [2.0, 2.0],
    ]
    .iter()
    .map(|&[x, y]| glam::Vec3::new(x, y, 0.0))
    .collect();
    let n = p
        .iter()
        .map(|q| normal_at(q.x as f64, q.y as f64).as_vec3())
        .collect();
    let mesh = shadelab_core::Mesh::new(p, &[vec![0, 1, 2, 3], vec![1, 4, 5, 6], vec![6, 5, 7, 2]])
        .unwrap()
        .with_normals(n)
        .unwrap();
    for shading in [Shading::Gouraud, Shading::Phong] {
        let r = analyze(&grid_scene(mesh.clone(), shading), &Config::default()).unwrap();
        assert_eq!(r.t_vertices, 1);
        let v = &r.vertices[0];
        assert_eq!((v.vertex, v.face, v.edge), (6, 0, [1, 2]));
        assert!((v.t - T as f64).abs() < 1e-7, "t = {}", v.t);
        let (a, b, c) = (
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::from_array(v.position.map(f64::from)),
        );
        let t = v.t;
        let closed = match shading {
            Shading::Gouraud => gouraud(c) - ((1.0 - t) * gouraud(a) + t * gouraud(b)),
            _ => {
                let nl = ((1.0 - t) * normal_at(a.x, a.y) + t * normal_at(b.x, b.y)).normalize();
                model(c, normal_at(c.x, c.y)) - model((1.0 - t) * a + t * b, nl)
            }
        };
        assert!(
            closed.abs() > 1e-3,
            "{shading:?}: the jump {closed} is not trivially 0"
        );
        assert!(
            (v.jump - closed).abs() < JUMP_TOL,
            "{shading:?}: {} vs {closed}",
            v.jump
        );
    }
}

#[test]
fn analytic_render_shows_the_closed_form_jump_along_every_t_edge() {
    for shading in [Shading::Gouraud, Shading::Phong] {
        let (mesh, _) = quadtree_grid();
        let mut input = grid_scene(mesh, shading);
        (input.scene.width, input.scene.height) = (384, 384);
        let r = analyze(&input, &Config::default()).unwrap();
        for e in &r.edges {
            let len = e.screen_length_px.unwrap();
            // The plane fitted on the T side spans ±MEASURE_BAND_PX around the kink at C,
            // where the profile's slope changes by up to 2 · 2|jump| / len per pixel: the fit
            // is off by at most about that × the band; 1e-3 covers perspective curvature.
            let tol = 1e-3 + 2.0 * e.max_abs_jump * 2.0 * MEASURE_BAND_PX / len;
            assert!(e.measured.len() > e.profile.len() / 2, "{:?}", e.edge);
            for m in &e.measured {
                let c = e.profile.iter().find(|p| p[0] == m[0]).unwrap();
                assert!(
                    (m[1] - c[1]).abs() < tol,
                    "{shading:?} edge {:?} at s = {}: measured {} vs closed form {}",
                    e.edge,
                    m[0],
                    m[1],
                    c[1]
                );
            }
        }
    }
}
