//! `shadelab analyze rotation` end to end: the saddle square's scanline centre value (0.5 at 0°,
//! 0 or 1 at 45°), triangulated invariance and the two diagonals' disagreement in the JSON, a
//! followed point given on the command line, plots, and refusal of bad input.

#[macro_use]
mod support;

/// The required accuracy on the scanline centre value.
const CENTRE_TOL: f64 = 0.02;

/// The required bound on the triangulated range over angles.
const TRIANGLE_RANGE_TOL: f64 = 0.01;

analyze_cli_helpers!("rotation", "cli_analyze_rotation");

#[test]
fn cli_saddle_quad_closed_form() {
    let plots = tmp("plots");
    let v = json_of(
        &[
            "saddle-quad",
            "--angles",
            "8",
            "--plots",
            plots.to_str().unwrap(),
        ],
        "saddle.json",
    );
    let angles: Vec<f64> = v["angles_deg"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_f64().unwrap())
        .collect();
    assert_eq!(angles[..2], [0.0, 45.0]);
    let modes = v["modes"].as_array().unwrap();
    let names: Vec<&str> = modes.iter().map(|m| m["mode"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["scanline", "triangulated_v0v2", "triangulated_v1v3"]
    );
    let p = &v["points"][0];
    let scan: Vec<f64> = p["tracks"][0]["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((scan[0] - 0.5).abs() <= CENTRE_TOL, "0°: {}", scan[0]);
    assert!(
        scan[1].abs() <= CENTRE_TOL || (scan[1] - 1.0).abs() <= CENTRE_TOL,
        "45°: {}",
        scan[1]
    );
    for m in &modes[1..] {
        assert!(
            m["max_range"].as_f64().unwrap() <= TRIANGLE_RANGE_TOL,
            "{m}"
        );
        assert!(
            m["max_flicker"].as_f64().unwrap() <= TRIANGLE_RANGE_TOL,
            "{m}"
        );
    }
    assert!((v["split_disagreement"].as_f64().unwrap() - 1.0).abs() < 1e-6);
    assert!((v["max_range"].as_f64().unwrap() - 1.0).abs() <= CENTRE_TOL);
    assert!(v["max_flicker"].as_f64().unwrap() > 0.4);
    assert!(plots.join("rotation_point_0.png").is_file());
    assert!(plots.join("rotation_point_0.svg").is_file());
}

#[test]
fn cli_followed_point_and_quantity() {
    let v = json_of(
        &[
            "plane-2x2",
            "--angles",
            "6",
            "--point",
            "0.25,0.3,0",
            "--quantity",
            "gouraud",
        ],
        "plane.json",
    );
    assert_eq!(v["points"].as_array().unwrap().len(), 1);
    assert!(v["quantity"].as_str().unwrap().contains("Gouraud"));
    // A flat plane under a directional light and an orthographic view: one colour everywhere.
    assert!(v["max_range"].as_f64().unwrap() < 1e-5);
}

#[test]
fn cli_bad_input_is_refused_with_a_message() {
    refused(
        &["saddle-quad", "--angles", "1"],
        &["--angles", "at least 2"],
    );
    refused(&["saddle-quad", "--sweep-deg", "0"], &["--sweep-deg"]);
    refused(&["saddle-quad", "--point", "3,3,3"], &["lies on no face"]);
    refused(&["saddle-quad", "--point", "1,2"], &["--point", "three"]);
    refused(&["saddle-quad", "--quantity", "heat"], &["--quantity"]);
    refused(&["cube", "--quantity", "scalar"], &["no scalars"]);
}
