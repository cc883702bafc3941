//! The lecture's cylinder: flat-shaded facets under a directional light in an orthographic view
//! have intensities I_k = k_a I_a + k_d max(0, cos(φ_k − θ_L)), so every edge's C0 jump is known
//! exactly; Gouraud interpolates the vertex intensities linearly in screen x across each facet,
//! so its slope jump at vertex j is the difference of two chord slopes (exact for the rendered
//! geometry, see `gouraud_slope`).

use super::{lighting, ortho_camera, scene};
use analyze_mach_bands::{Axis, COMPARE_MIN_SIDE_PX, Config, Report, analyze, prediction_bound};
use glam::Vec3;
use shadelab_core::{Material, Shading};
use shadelab_mesh::generate::cylinder;
use std::f64::consts::TAU;

/// Facets of the test cylinder.
const N: u32 = 16;
/// Image size: the cylinder's radius is 320 / 2.6 ≈ 123 px, so the narrowest visible facet
/// (next to the silhouette) is 123 (1 − cos 22.5°) ≈ 9 px wide.
const SIZE: u32 = 320;
const ORTHO_HEIGHT: f32 = 2.6;
/// Direction toward the light: θ_L = 80° from +x in the xz plane (toward the viewer at +z), so
/// the facets beyond φ = 170° are in shadow and the max(0, ·) clamp is exercised.
const THETA_L_DEG: f64 = 80.0;
const AMBIENT: f32 = 0.1;
const KD: f32 = 0.8;

/// Float buffers: the flat colour is the model evaluated in f32 with a facet normal from an f32
/// cross product (relative error ~1e-6), and a fit to constant pixels is exact; 1e-4 is the
/// required bound and leaves two orders of margin.
const C0_FLAT_TOL: f64 = 1e-4;
/// Gouraud is continuous across edges: what remains is f32 rounding of the weights times the
/// slope jump (≤ 0.02 / px here) and the 1/512 px between the snapped coverage edge and the
/// exact crossing, ≪ 1e-3 (the required bound).
const C0_GOURAUD_TOL: f64 = 1e-3;
/// The required bound on the Gouraud slope jump, relative to the closed form.
const C1_REL_TOL: f64 = 0.05;
/// Absolute floor for edges whose closed-form slope jump is near zero (both sides in shadow):
/// f32 rounding of colours ~1e-7 over fits spanning a few pixels.
const C1_ABS_FLOOR: f64 = 1e-5;

fn material() -> Material {
    Material {
        ka: Vec3::ONE,
        kd: Vec3::splat(KD),
        ks: Vec3::ZERO,
        od: Vec3::ONE,
        n: 1.0,
    }
}

fn run(shading: Shading) -> (Report, shadelab_core::Scene) {
    let g = cylinder(N, false).expect("cylinder");
    let t = THETA_L_DEG.to_radians() as f32;
    let s = scene(
        g.mesh,
        material(),
        ortho_camera(ORTHO_HEIGHT),
        lighting(Vec3::new(t.cos(), 0.0, t.sin()), AMBIENT),
        SIZE,
        shading,
    );
    let r = analyze(&s, &Config::DEFAULT).expect("analysis runs");
    (r, s.scene)
}

fn phi(j: u32) -> f64 {
    TAU * (j % N) as f64 / N as f64
}

/// Lambert intensity for a normal at longitude `phi` (the model, in f64).
fn intensity(phi: f64) -> f64 {
    AMBIENT as f64 + KD as f64 * (phi - THETA_L_DEG.to_radians()).cos().max(0.0)
}

/// Flat facet k spans vertices k, k + 1; its normal is at the mid-longitude.
fn facet_intensity(k: u32) -> f64 {
    intensity(0.5 * (phi(k) + phi(k + 1)))
}

/// The generator's top vertex of longitude index j is 2j, the bottom one 2j + 1; face j spans
/// longitudes j and j + 1. Returns the longitude index of an edge (both vertices share it).
fn edge_longitude(vertices: [u32; 2]) -> u32 {
    assert_eq!(vertices[0] / 2, vertices[1] / 2, "a vertical edge");
    vertices[0] / 2
}

/// Visible interior edges of the cylinder: vertex j between facets j − 1 and j, both facing the
/// viewer (mid-longitudes in (0, π)): j = 1 .. N/2 − 1.
const VISIBLE_EDGES: usize = (N / 2 - 1) as usize;

#[test]
fn analytic_flat_cylinder_c0_jumps_equal_the_closed_form() {
    let (r, _) = run(Shading::Flat);
    assert_eq!(r.edges.len(), VISIBLE_EDGES, "edges: {:?}", r.edges);
    let mut worst: f64 = 0.0;
    for e in &r.edges {
        let j = edge_longitude(e.vertices);
        // faces[0] < faces[1]: for j ≥ 1 these are facets j − 1 and j.
        assert_eq!(e.faces, [j - 1, j]);
        let expected = facet_intensity(j) - facet_intensity(j - 1);
        for c in r.crossings.iter().filter(|c| r.edges[c.edge] == *e) {
            worst = worst.max((c.c0 - expected).abs());
            assert_eq!(c.axis, Axis::Row, "vertical edges are measured by rows");
            assert!(c.c1.abs() < 1e-6, "flat shading has no slope: {c:?}");
        }
        assert!(e.count > 100, "edge {j} crossed by most rows: {}", e.count);
    }
    assert!(worst <= C0_FLAT_TOL, "worst C0 error {worst:e}");
    println!(
        "flat cylinder: worst C0 error {worst:e} over {} crossings",
        r.crossings.len()
    );
    // Over the edges found (whose count is checked above). Not a fold over the constant range
    // 1..N/2: rustc 1.95 at opt-level 2 drops the last element of that vectorised max reduction.
    let max_expected = r
        .edges
        .iter()
        .map(|e| {
            let j = edge_longitude(e.vertices);
            (facet_intensity(j) - facet_intensity(j - 1)).abs()
        })
        .fold(0.0, f64::max);
    assert!(
        (r.c0_jump_max - max_expected).abs() <= C0_FLAT_TOL,
        "c0_jump_max {} vs {max_expected}",
        r.c0_jump_max
    );
    assert!(r.perceived_band_max > 0.0, "a step makes bands");
}

/// Slope (value per pixel along +x) of the Gouraud interpolant on facet k: the chord between its
/// vertices' clamped intensities at their projected screen x. Exact for the rendered geometry:
/// in an orthographic view the interpolant is affine in screen space, and the vertex values
/// depend on longitude only, so both triangles of a quad carry the same chord. The jump at
/// vertex j is the difference of two chords; where adjacent facets have nearly equal screen
/// widths h it is the second difference (c_j+1 − 2c_j + c_j−1)/h ≈ I″ Δθ · (Δθ/h), docs/model.md's
/// "≈ I″·Δθ" in per-pixel units, but foreshortening makes h differ between facets.
fn gouraud_slope(scene: &shadelab_core::Scene, k: u32) -> f64 {
    let x = |j: u32| {
        let p = Vec3::new(phi(j).cos() as f32, 1.0, phi(j).sin() as f32);
        scene
            .camera
            .screen_from_world(p, SIZE, SIZE)
            .expect("in front")
            .x as f64
    };
    let c = |j: u32| intensity(phi(j)).clamp(0.0, 1.0);
    (c(k + 1) - c(k)) / (x(k + 1) - x(k))
}

#[test]
fn analytic_gouraud_cylinder_slope_jumps_equal_the_closed_form() {
    let (r, s) = run(Shading::Gouraud);
    assert_eq!(r.edges.len(), VISIBLE_EDGES);
    let (mut worst_c0, mut worst_rel): (f64, f64) = (0.0, 0.0);
    for e in &r.edges {
        let j = edge_longitude(e.vertices);
        // Screen x decreases with longitude: before the edge (smaller x) is facet j, after it
        // facet j − 1. C1 = slope after − slope before.
        let expected = gouraud_slope(&s, j - 1) - gouraud_slope(&s, j);
        for c in r.crossings.iter().filter(|c| r.edges[c.edge] == *e) {
            worst_c0 = worst_c0.max(c.c0.abs());
            let err = (c.c1 - expected).abs();
            assert!(
                err <= C1_REL_TOL * expected.abs() + C1_ABS_FLOOR,
                "edge {j}: C1 {} vs closed form {expected} ({c:?})",
                c.c1
            );
            if expected.abs() > C1_ABS_FLOOR {
                worst_rel = worst_rel.max(err / expected.abs());
            }
        }
    }
    assert!(worst_c0 <= C0_GOURAUD_TOL, "worst Gouraud C0 {worst_c0:e}");
    println!(
        "gouraud cylinder: worst |C0| {worst_c0:e}, worst C1 relative error {worst_rel:e}, \
         c1_jump_max {:.5}/px",
        r.c1_jump_max
    );
}

/// Screen x (pixels) of longitude index j.
fn screen_x(scene: &shadelab_core::Scene, j: u32) -> f64 {
    let p = Vec3::new(phi(j).cos() as f32, 1.0, phi(j).sin() as f32);
    scene
        .camera
        .screen_from_world(p, SIZE, SIZE)
        .expect("in front")
        .x as f64
}

/// Phong shading's slope jump at vertex j. Per pixel the normal is the normalised linear
/// interpolation (in screen x, the view being orthographic) of the two vertex normals Δφ apart;
/// its angle ψ moves at dψ/dt = sin Δφ / |n(t)|², which is sin Δφ at either vertex. So the
/// one-sided derivatives at the edge are I'(φ_j) sin Δφ / (x_k+1 − x_k) for the two facets, and
/// the jump is I'(φ_j) sin Δφ [1/(x_j − x_j−1) − 1/(x_j+1 − x_j)], with I'(ψ) = −k_d sin(ψ − θ_L)
/// where lit. It is not zero: screen-linear normal interpolation bends where adjacent facets
/// have different screen widths (foreshortening), most next to the silhouette.
fn phong_slope_jump(scene: &shadelab_core::Scene, j: u32) -> f64 {
    let th = THETA_L_DEG.to_radians();
    let d_i = if (phi(j) - th).cos() > 0.0 {
        -(KD as f64) * (phi(j) - th).sin()
    } else {
        0.0
    };
    let dphi = TAU / N as f64;
    let x = |k: u32| screen_x(scene, k);
    d_i * dphi.sin() * (1.0 / (x(j) - x(j - 1)) - 1.0 / (x(j + 1) - x(j)))
}

/// Phong's measured slope jumps against its closed form, at the accuracy required of the
/// measurement (the cubic fits read the slope at the edge; a line fitted to 4 pixels of this
/// curved profile read it 2 px away, 12 % high at edge 1), over the crossings with at least
/// `COMPARE_MIN_SIDE_PX` pixels on each side.

#[test]
fn analytic_phong_slope_jumps_are_smaller_than_gouraud() {
    let (g, s) = run(Shading::Gouraud);
    let (p, _) = run(Shading::Phong);
    println!(
        "c1_jump_mean gouraud {:.5} phong {:.5}; c1_jump_max gouraud {:.5} phong {:.5}",
        g.c1_jump_mean, p.c1_jump_mean, g.c1_jump_max, p.c1_jump_max
    );
    assert!(p.c1_jump_mean < g.c1_jump_mean);
    assert!(p.c1_jump_max < g.c1_jump_max);
    assert_eq!(g.edges.len(), p.edges.len());
    for (eg, ep) in g.edges.iter().zip(&p.edges) {
        assert_eq!(eg.vertices, ep.vertices);
        let j = edge_longitude(eg.vertices);
        let cg = gouraud_slope(&s, j - 1) - gouraud_slope(&s, j);
        let cp = phong_slope_jump(&s, j);
        println!(
            "edge {j}: gouraud c1 {:.5} (closed {cg:.5}) phong c1 {:.5} [{:.5}, {:.5}] \
             (closed {cp:.5})",
            eg.c1_mean, ep.c1_mean, ep.c1_min, ep.c1_max
        );
        let ei = p.edges.iter().position(|e| e == ep).expect("edge");
        let full = p
            .crossings
            .iter()
            .filter(|c| c.edge == ei && c.fit_used.iter().all(|&n| n >= COMPARE_MIN_SIDE_PX));
        let mut n = 0;
        for c in full {
            n += 1;
            assert!(
                (c.c1 - cp).abs() <= prediction_bound(cp),
                "edge {j}: phong C1 {} vs closed form {cp} ({c:?})",
                c.c1
            );
        }
        // Next to the silhouette facets (edges 1 and 7) the facet is 9 px wide and split by its
        // diagonal: no crossing has two full runs, and none is held to the bound.
        if j != 1 && j != N / 2 - 1 {
            assert!(n >= 50, "edge {j}: {n} crossings with full sides");
        }
        // Per edge, Phong's jump is the smaller wherever its closed form is: everywhere but
        // next to a silhouette facet, where foreshortening makes adjacent facets' screen widths
        // differ most (edge 7 here: Phong −0.0207/px against Gouraud −0.0078/px).
        if cp.abs() < cg.abs() {
            assert!(ep.c1_mean.abs() < eg.c1_mean.abs(), "edge {j}");
        }
    }
}
