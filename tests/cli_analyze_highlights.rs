//! `shadelab analyze highlights` end to end: a bare sphere, the designed sweep against the
//! closed form, plots, and refusal of bad input.

#[macro_use]
mod support;

use std::path::Path;

/// The required bound on |measured − predicted| / predicted where the prediction exceeds 0.02.
const LOSS_REL_TOL: f64 = 0.10;
/// The required bound on the loss of a highlight centred on a vertex.
const VERTEX_LOSS_MAX: f64 = 0.01;

analyze_cli_helpers!("highlights", "cli_analyze_highlights");

#[test]
fn cli_sphere_with_sweep_writes_json_and_plots() {
    let plots = tmp("plots");
    let j = json_of(
        &[
            "uv-sphere-16x8",
            "--width",
            "129",
            "--height",
            "129",
            "--sweep",
            "--sweep-segments",
            "8,16,32",
            "--sweep-shininess",
            "20,100",
            "--sweep-size",
            "101",
            "--plots",
            plots.to_str().unwrap(),
        ],
        "sphere.json",
    );
    let loss = j["peak_loss"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&loss), "peak_loss {loss}");
    assert!(j["peak_shift_px"].as_f64().unwrap() >= 0.0);
    let area = j["area_lost_fraction"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&area));
    assert!(
        j["comparison"]["prediction"]["delta_deg"]
            .as_f64()
            .is_some()
    );
    let sweep = j["sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 3 * 2 * 2);
    for p in sweep {
        let measured = p["measured_loss"].as_f64().unwrap();
        let predicted = p["predicted_loss"].as_f64().unwrap();
        if p["placement"] == "vertex" {
            assert!(measured.abs() < VERTEX_LOSS_MAX, "{p}");
        } else if predicted > 0.02 {
            assert!(
                (measured - predicted).abs() <= LOSS_REL_TOL * predicted,
                "{p}"
            );
        }
    }
    assert!(j["sweep_worst_relative_error"].as_f64().unwrap() <= LOSS_REL_TOL);
    for f in [
        "highlights_phong.png",
        "highlights_gouraud.png",
        "highlights_missed_map.png",
        "highlights_peak_row.png",
        "highlights_sweep_midpoint.png",
        "highlights_sweep_vertex.svg",
    ] {
        assert!(plots.join(f).is_file(), "{f} written");
    }
}

#[test]
fn cli_bad_input_is_refused_with_a_clear_message() {
    refused(&["no-such-mesh"], &["no-such-mesh", "generator"]);
    refused(&["uv-sphere-2x2"], &["at least 3"]);
    refused(
        &["uv-sphere-8x4", "--sweep", "--sweep-segments", "2,8"],
        &["--sweep-segments", "at least 3"],
    );
    refused(
        &["uv-sphere-8x4", "--sweep", "--sweep-shininess", "nan"],
        &["--sweep-shininess"],
    );
    refused(
        &["uv-sphere-8x4", "--sweep", "--sweep-size", "200"],
        &["--sweep-size", "odd"],
    );
    refused(&["uv-sphere-8x4", "--shininess", "inf"], &["--shininess"]);
    refused(&["uv-sphere-8x4", "--component", "glow"], &["--component"]);
    refused(&["uv-sphere-8x4", "--light-from", "1,nan,0"], &["finite"]);
    refused(
        &["uv-sphere-8x4", "--light-from", "0,0,0"],
        &["zero vector"],
    );
    // Bare-mesh flags on a scene file: the flag and the file are named.
    refused(
        &[
            "fixtures/scenes/phong-sphere.toml",
            "--view-from",
            "0,0,1",
            "--light-from",
            "0,1,1",
        ],
        &[
            "--light-from and --view-from",
            "bare mesh",
            "phong-sphere.toml",
        ],
    );
    // The flat cylinder's material has k_s = 0: no highlight to miss.
    refused(&["fixtures/scenes/flat-cylinder.toml"], &["k_s"]);
    // A scene without lights.
    let scene = tmp("unlit.toml");
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/meshes/uv-sphere-32x16.obj");
    std::fs::write(
        &scene,
        format!(
            "[image]\nwidth = 64\nheight = 64\n[camera]\nprojection = \"orthographic\"\n\
             eye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\northo_height = 3.0\n\
             [materials.m]\nkd = 0.5\nks = 0.5\nn = 20.0\n[[nodes]]\nname = \"s\"\n\
             mesh = {:?}\nmaterial = \"m\"\n",
            mesh.to_str().unwrap()
        ),
    )
    .unwrap();
    refused(&[scene.to_str().unwrap()], &["no lights"]);
}
