//! `shadelab analyze normals` end to end: the hidden-geometry detector on the corrugated strip
//! and smooth generators, the per-weighting figures in the JSON, plots, and refusal of bad input.

#[macro_use]
mod support;

use serde_json::Value;
use std::path::Path;

/// Max's weights at icosphere vertices (f32 positions ~6e-8 off the sphere): the required bound.
const MAX_SPHERE_TOL_RAD: f64 = 1e-6;

/// f32 rounding of a unit normal's components, as stored in the JSON.
const DIAGONAL_TOL: f64 = 1e-6;

analyze_cli_helpers!("normals", "cli_analyze_normals");

#[test]
fn cli_corrugated_strip_flags_every_interior_vertex() {
    // The generator and the committed fixture (normals from the file) agree.
    for input in ["corrugated-8", "fixtures/meshes/corrugated-8.obj"] {
        let j = json_of(&[input], "corrugated.json");
        assert_eq!(j["flagged_vertices"], 14, "{input}");
        let list = j["flagged"].as_array().unwrap();
        assert_eq!(list.len(), 14);
        for f in list {
            let x = f["position"][0].as_f64().unwrap();
            assert!(
                x > -0.9 && x < 0.9,
                "{input}: end column flagged at x = {x}"
            );
            assert!(f["score"].as_f64().unwrap() > 1.5);
            assert!(f["index"].is_u64());
        }
    }
}

#[test]
fn cli_smooth_generators_flag_nothing() {
    for input in [
        "uv-sphere-16x8",
        "uv-sphere-64x32",
        "icosphere-3",
        "torus-16x8",
        "torus-64x32",
        "fixtures/meshes/torus-32x16.obj",
    ] {
        let j = json_of(&[input], "smooth.json");
        assert_eq!(j["flagged_vertices"], 0, "{input}");
    }
}

#[test]
fn cli_reports_the_mesh_crate_figures() {
    // Max's weights exact on sphere vertices.
    let j = json_of(&["icosphere-3"], "ico.json");
    let max = &j["schemes"][3];
    assert_eq!(max["weighting"], "max");
    assert!(max["error"]["max"].as_f64().unwrap() < MAX_SPHERE_TOL_RAD);
    assert!(j["schemes"][0]["error"]["max"].as_f64().unwrap() > 10.0 * MAX_SPHERE_TOL_RAD);
    // Angle weights give (±1, ±1, ±1)/√3 at the corners of the fan-triangulated cube.
    let j = json_of(&["cube", "--triangulate", "--per-vertex"], "cube.json");
    let verts = j["vertices_detail"].as_array().unwrap();
    assert_eq!(verts.len(), 8);
    let s = 1.0 / 3f64.sqrt();
    for v in verts {
        for k in 0..3 {
            let p = v["position"][k].as_f64().unwrap();
            let n = v["schemes"]["angle"][k].as_f64().unwrap();
            assert!((n - p.signum() * s).abs() < DIAGONAL_TOL, "{v}");
        }
    }
}

#[test]
fn cli_bunny_runs_and_writes_plots() {
    let dir = tmp("bunny_plots");
    let json = tmp("bunny.json");
    let o = shadelab(&[
        "analyze",
        "normals",
        "fixtures/meshes/bunny.obj",
        "--json",
        json.to_str().unwrap(),
        "--plots",
        dir.to_str().unwrap(),
        "--width",
        "256",
        "--height",
        "256",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("hidden geometry"), "{stdout}");
    let j: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert!(j["flagged_vertices"].is_u64());
    assert_eq!(j["vertices"], 1839);
    for f in [
        "spread.png",
        "spread.svg",
        "disagreement.png",
        "errors.md",
        "render_gouraud.png",
        "render_flat.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // No analytic surface: no error charts.
    assert!(!dir.join("errors_max.png").exists());
}

#[test]
fn cli_generator_plots_include_error_charts() {
    let dir = tmp("sphere_plots");
    let o = shadelab(&[
        "analyze",
        "normals",
        "uv-sphere-16x8",
        "--plots",
        dir.to_str().unwrap(),
        "--width",
        "128",
        "--height",
        "128",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["errors_max.png", "errors_mean.svg", "errors.md"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn cli_bad_input_is_refused_with_a_clear_error() {
    refused(&["no-such-mesh"], &["no-such-mesh", "generator"]);
    refused(&["uv-sphere-2x1"], &["uv-sphere-2x1", "at least"]);
    refused(&["fixtures/meshes/missing.obj"], &["missing.obj"]);
    refused(&["cube", "--ratio", "nan"], &["--ratio", "NaN"]);
    refused(&["cube", "--ratio", "2"], &["--ratio", "[0, 1]"]);
    refused(&["cube", "--ratio=-0.1"], &["--ratio", "-0.1"]);
    refused(
        &["cube", "--facet-threshold-deg", "inf"],
        &["--facet-threshold-deg"],
    );
    refused(
        &["cube", "--facet-threshold-deg", "0"],
        &["--facet-threshold-deg", "(0, 180]"],
    );
    refused(
        &["cube", "--facet-threshold-deg", "200"],
        &["--facet-threshold-deg"],
    );
    refused(&["cube", "--weld-rel-tol", "NaN"], &["--weld-rel-tol"]);
    refused(
        &["cube", "--vertex-normals", "cotan"],
        &["--vertex-normals", "cotan"],
    );
    refused(&["cube", "--view-from", "0,0,0"], &["--view-from"]);
    refused(&["cube", "--view-from", "1,nan,0"], &["--view-from"]);
    refused(&["cube", "--fovy-deg", "nan"], &["--fovy-deg"]);
    // A broken OBJ names its file and line.
    let bad = tmp("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
    refused(&[bad.to_str().unwrap()], &["bad.obj"]);
    // The JSON must not overwrite the input.
    let input = tmp("input.obj");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/meshes/cube.obj"),
        &input,
    )
    .unwrap();
    refused(
        &[input.to_str().unwrap(), "--json", input.to_str().unwrap()],
        &["input.obj"],
    );
}
