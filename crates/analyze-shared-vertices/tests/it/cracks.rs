//! Cracks and double hits along a T-edge whose T-vertex is off the edge's line, counted against
//! the pixel centres inside the sliver between the edge and the T side (computed here from the
//! screen positions), and the repair: no T-junction, no crack, full coverage, jump 0.

use crate::common::{grid_scene, quadtree_grid};
use analyze_shared_vertices::{Config, Input, analyze};
use glam::{DVec2, Vec3};
use shadelab_core::RenderOptions;
use shadelab_core::{
    Camera, Light, Lighting, Material, Mesh, Projection, Scene, Shading, Specular, render,
};
use shadelab_mesh::repair::{find_t_vertices, split_t_junctions};
use shadelab_mesh::topology::TopologyOptions;

const SIZE: u32 = 256;
/// The T-vertex is moved this far off the edge x = 1 (the edge is 2 long: 1 % of its length).
const DELTA: f32 = 0.02;
/// T-junction tolerance that accepts that offset (relative to the edge length).
const REL_TOL: f32 = 0.02;
/// Pixel centres within this distance (px) of the sliver's sides are ambiguous: snapping to
/// 1/256 px and the tie rule decide them, not the geometry.
const BOUNDARY_PX: f64 = 0.01;

/// A large quad [0, 1] × [0, 2] beside two small quads [1, 2] × [0, 1], [1, 2] × [1, 2] whose
/// shared vertex C is at (1 + `dx`, 1): on the right of the large quad's edge for dx > 0 (a gap),
/// inside it for dx < 0 (an overlap).
fn patch(dx: f32) -> Mesh {
    let p = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 2.0],
        [0.0, 2.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0 + dx, 1.0],
        [2.0, 2.0],
    ]
    .map(|[x, y]| Vec3::new(x, y, 0.0));
    Mesh::new(
        p.to_vec(),
        &[vec![0, 1, 2, 3], vec![1, 4, 5, 6], vec![6, 5, 7, 2]],
    )
    .unwrap()
    .with_normals(vec![Vec3::Z; 8])
    .unwrap()
}

fn scene(mesh: Mesh) -> Scene {
    let camera = Camera::new(
        Vec3::new(1.0, 1.0, 5.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::Y,
        Projection::Orthographic { height: 2.2 },
        1.0,
        10.0,
    )
    .unwrap();
    let lighting = Lighting {
        ambient: Vec3::splat(0.1),
        lights: vec![Light::directional(Vec3::new(0.2, 0.3, 1.0), Vec3::ONE).unwrap()],
        specular: Specular::Phong,
        depth_cue: None,
    };
    Scene::single(mesh, Material::PLASTIC, camera, lighting, SIZE, SIZE)
}

/// The analysis of `s` with the default render options and [`config`].
fn analyze_default(s: &Scene) -> analyze_shared_vertices::Report {
    let input = Input {
        scene: s.clone(),
        options: RenderOptions::DEFAULT,
    };
    analyze(&input, &config()).unwrap()
}

fn config() -> Config {
    Config {
        t_junction_rel_tol: REL_TOL,
        ..Config::default()
    }
}

fn topo() -> TopologyOptions {
    config().topology()
}

fn screen(s: &Scene, x: f32, y: f32) -> DVec2 {
    let q = s
        .camera
        .screen_from_world(Vec3::new(x, y, 0.0), s.width, s.height)
        .unwrap();
    DVec2::new(q.x as f64, q.y as f64)
}

/// (centres certainly inside the triangle, centres within [`BOUNDARY_PX`] of its sides).
fn centres_inside(t: [DVec2; 3], w: u32, h: u32) -> (usize, usize) {
    let (mut inside, mut edge) = (0, 0);
    let area = (t[1] - t[0]).perp_dot(t[2] - t[0]);
    for y in 0..h {
        for x in 0..w {
            let p = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let d: Vec<f64> = (0..3)
                .map(|k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    area.signum() * (b - a).perp_dot(p - a) / (b - a).length()
                })
                .collect();
            if d.iter().all(|&v| v > BOUNDARY_PX) {
                inside += 1;
            } else if d.iter().all(|&v| v > -BOUNDARY_PX) {
                edge += 1;
            }
        }
    }
    (inside, edge)
}

#[test]
fn analytic_gap_t_vertex_cracks_exactly_the_sliver_centres() {
    let s = scene(patch(DELTA));
    let r = analyze_default(&s);
    assert_eq!(r.t_vertices, 1);
    let sliver = [
        screen(&s, 1.0, 0.0),
        screen(&s, 1.0 + DELTA, 1.0),
        screen(&s, 1.0, 2.0),
    ];
    let (inside, edge) = centres_inside(sliver, SIZE, SIZE);
    assert!(inside > 100, "the sliver holds {inside} centres");
    assert!(
        (inside..=inside + edge).contains(&r.crack_pixels),
        "cracks {} vs {inside} (+{edge} on the boundary)",
        r.crack_pixels
    );
    assert_eq!(r.double_hit_pixels, 0);
    assert_eq!(r.unattributed_pixels, 0);
    assert_eq!(r.vertices[0].crack_pixels, r.crack_pixels);
}

#[test]
fn analytic_overlapping_t_vertex_double_hits_exactly_the_sliver_centres() {
    let s = scene(patch(-DELTA));
    let r = analyze_default(&s);
    assert_eq!(r.t_vertices, 1);
    let sliver = [
        screen(&s, 1.0, 0.0),
        screen(&s, 1.0 - DELTA, 1.0),
        screen(&s, 1.0, 2.0),
    ];
    let (inside, edge) = centres_inside(sliver, SIZE, SIZE);
    assert!(inside > 100);
    assert!(
        (inside..=inside + edge).contains(&r.double_hit_pixels),
        "double hits {} vs {inside} (+{edge})",
        r.double_hit_pixels
    );
    assert_eq!(r.crack_pixels, 0);
}

#[test]
fn analytic_repaired_patch_has_no_t_junction_no_crack_and_full_coverage() {
    for dx in [DELTA, 0.0, -DELTA] {
        let fixed = split_t_junctions(&patch(dx), &topo());
        assert_eq!((fixed.inserted, fixed.remaining), (1, 0));
        assert!(find_t_vertices(&fixed.mesh, &topo()).is_empty());
        let s = scene(fixed.mesh.clone());
        let r = analyze_default(&s);
        assert_eq!(
            (r.t_vertices, r.crack_pixels, r.double_hit_pixels),
            (0, 0, 0)
        );
        assert_eq!(r.max_abs_jump, 0.0);
        // Independently of the analyzer: every centre inside the square [0, 2]² is covered
        // exactly once.
        let out = render(&s, &RenderOptions::DEFAULT).unwrap();
        let (lo, hi) = (screen(&s, 0.0, 2.0), screen(&s, 2.0, 0.0));
        let mut checked = 0;
        for y in 0..SIZE {
            for x in 0..SIZE {
                let p = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                if p.x > lo.x + BOUNDARY_PX
                    && p.x < hi.x - BOUNDARY_PX
                    && p.y > lo.y + BOUNDARY_PX
                    && p.y < hi.y - BOUNDARY_PX
                {
                    assert_eq!(
                        out.fb.coverage[out.fb.index(x, y)],
                        1,
                        "dx {dx}: ({x}, {y})"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 50_000);
    }
}

#[test]
fn analytic_repaired_grid_interpolates_through_every_former_t_vertex() {
    let (mesh, expected) = quadtree_grid();
    let found = find_t_vertices(&mesh, &TopologyOptions::default());
    assert_eq!(found.len(), expected.len());
    let fixed = split_t_junctions(&mesh, &TopologyOptions::default());
    assert_eq!(
        (fixed.inserted, fixed.remaining, fixed.forced_slivers),
        (expected.len(), 0, 0)
    );
    assert_eq!(fixed.mesh.positions, mesh.positions);
    assert_eq!(fixed.mesh.normals, mesh.normals);
    // No triangle keeps a long edge A–B: the large face now meets C, so Gouraud interpolation
    // along the former T-edge passes through I(C) and the jump is 0 by construction.
    for t in &found {
        let (a, b) = t.edge;
        for face in fixed.mesh.faces() {
            let n = face.len();
            for k in 0..n {
                let (u, v) = (face[k], face[(k + 1) % n]);
                assert!(
                    !((u == a && v == b) || (u == b && v == a)),
                    "edge {a}–{b} survives in {face:?}"
                );
            }
        }
    }
    for shading in [Shading::Gouraud, Shading::Phong] {
        let r = analyze(&grid_scene(fixed.mesh.clone(), shading), &Config::default()).unwrap();
        assert_eq!(
            (r.t_vertices, r.crack_pixels, r.double_hit_pixels),
            (0, 0, 0)
        );
        assert_eq!(r.max_abs_jump, 0.0);
    }
}
