//! Predicted against measured, edge by edge, on the fixture meshes: the jumps predicted from the
//! mesh, view and model (no image) and those measured in the render agree within the accuracy
//! required of the measurement (the larger of 2 % and 1e-5) on every crossing with at least
//! `COMPARE_MIN_SIDE_PX` pixels on each side (fits used), for Gouraud and flat, orthographic and
//! perspective; for Phong on a share of them (see `PHONG_WITHIN_SHARE`) (docs/model.md §4.1).

use analyze_mach_bands::{COMPARE_MIN_SIDE_PX, Config, Input, analyze, prediction_bound};
use shadelab_core::{Mesh, Shading};
use shadelab_mesh::generate::{cone, icosphere, uv_sphere};
use shadelab_scene::input::{ViewSpec, scene_for_mesh};
use std::path::Path;

/// Share of the compared Phong crossings that must be within the bound. Not all are (measured:
/// 99.1–100 % on these meshes): a shadow terminator within 2 px of an edge is a kink too close
/// for a fit's residual to show, and its crossings are off by up to 1000× the bound. Gouraud
/// and flat profiles are held to the bound everywhere.
const PHONG_WITHIN_SHARE: f64 = 0.99;

fn bunny() -> Mesh {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/meshes/bunny.obj");
    shadelab_mesh::obj::load_obj(&p).expect("bunny").mesh
}

fn meshes() -> Vec<(&'static str, Mesh)> {
    vec![
        ("uv-sphere-32x16", uv_sphere(32, 16).expect("sphere").mesh),
        ("icosphere-2", icosphere(2).expect("icosphere").mesh),
        ("cone-16", cone(16, false).expect("cone").mesh),
        ("bunny", bunny()),
    ]
}

#[test]
fn predicted_jumps_agree_with_measured_on_the_fixture_meshes() {
    for (name, mesh) in meshes() {
        for shading in [Shading::Phong, Shading::Gouraud, Shading::Flat] {
            for fovy_deg in [None, Some(35.0)] {
                let view = ViewSpec {
                    width: 400,
                    height: 400,
                    fovy_deg,
                    shading,
                    ..ViewSpec::DEFAULT
                };
                let scene = scene_for_mesh(mesh.clone(), &view).expect("scene");
                let r = analyze(
                    &Input {
                        scene,
                        options: view.render_options(),
                    },
                    &Config::DEFAULT,
                )
                .expect("analysis");
                let label = format!("{name} {shading:?} fovy {fovy_deg:?}");
                assert!(
                    r.compared_crossings > 100,
                    "{label}: {}",
                    r.compared_crossings
                );
                let mut worst: f64 = 0.0;
                let (mut within, mut compared) = (0usize, 0usize);
                for (i, e) in r.edges.iter().enumerate() {
                    for c in r.crossings.iter().filter(|c| c.edge == i) {
                        if c.fit_used.iter().any(|&n| n < COMPARE_MIN_SIDE_PX) {
                            continue;
                        }
                        let (p0, p1) = (
                            c.predicted_c0.expect("a prediction"),
                            c.predicted_c1.expect("a prediction"),
                        );
                        compared += 1;
                        let ratio = ((c.c0 - p0).abs() / prediction_bound(p0))
                            .max((c.c1 - p1).abs() / prediction_bound(p1));
                        if ratio <= 1.0 {
                            within += 1;
                        }
                        assert!(
                            ratio <= 1.0 || shading == Shading::Phong,
                            "{label}: edge {:?}: measured ({}, {}) predicted ({p0}, {p1}) {c:?}",
                            e.vertices,
                            c.c0,
                            c.c1
                        );
                        worst = worst.max(ratio);
                    }
                }
                let share = within as f64 / compared as f64;
                println!(
                    "{label}: {} edges, {compared} compared crossings, {:.2} % within the \
                     bound, worst difference / bound {worst:.3}",
                    r.edges.len(),
                    100.0 * share
                );
                assert!(share >= PHONG_WITHIN_SHARE, "{label}: {share}");
            }
        }
    }
}
