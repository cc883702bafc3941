//! `shadelab analyze attribution` end to end: a generator mesh against its finer tessellation
//! with JSON, the ranked list and plots; the same-mesh reference; refusal of bad input.

#[macro_use]
mod support;

analyze_cli_helpers!("attribution", "cli_analyze_attribution");

#[test]
fn cli_generator_mesh_ranks_edges_against_its_finer_tessellation() {
    let plots = tmp("plots");
    let j = json_of(
        &[
            "uv-sphere-16x8",
            "--width",
            "160",
            "--height",
            "160",
            "--plots",
            plots.to_str().unwrap(),
        ],
        "sphere.json",
    );
    assert_eq!(j["reference"], "finer tessellation");
    let shadings = j["shadings"].as_array().unwrap();
    assert_eq!(shadings.len(), 2);
    for s in shadings {
        let edges = s["edges"].as_array().unwrap();
        assert!(!edges.is_empty());
        // Ranked: errors never increase down the list, and shares add up with the vertices'.
        let errs: Vec<f64> = edges.iter().map(|e| e["error"].as_f64().unwrap()).collect();
        assert!(errs.windows(2).all(|w| w[0] >= w[1]), "{errs:?}");
        let total = s["error_total"].as_f64().unwrap();
        let parts = ["error_edges", "error_vertices", "error_background"]
            .iter()
            .map(|k| s[k].as_f64().unwrap())
            .sum::<f64>();
        assert!(
            (total - parts).abs() <= 1e-9 * total.max(1.0),
            "{total} vs {parts}"
        );
        let n = s["edges_for_share"].as_u64().unwrap() as usize;
        assert!(n >= 1 && n <= edges.len());
        let name = s["shading"].as_str().unwrap();
        for f in ["heat", "flip"] {
            let p = plots.join(format!("attribution_{name}_{f}.png"));
            assert!(p.is_file(), "{} missing", p.display());
        }
    }
}

#[test]
fn cli_same_mesh_reference_and_json_to_stdout() {
    let o = shadelab(&[
        "analyze",
        "attribution",
        "cube",
        "--reference",
        "same",
        "--width",
        "96",
        "--height",
        "96",
        "--json",
        "-",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(j["reference"], "same mesh");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("edges carry"),
        "the summary goes to stderr when stdout carries the JSON"
    );
}

#[test]
fn cli_bad_input_is_refused_with_the_flag_named() {
    refused(&["cube", "--reference", "nope"], &["--reference"]);
    refused(&["cube", "--ppd=-1"], &["--ppd"]);
    refused(&["cube", "--vertex-region", "1"], &["--vertex-region"]);
    refused(&["cube", "--share", "0"], &["--share"]);
    refused(&["cube", "--top", "0"], &["--top"]);
    refused(
        &["fixtures/scenes/phong-sphere.toml", "--light-from", "0,0,1"],
        &["--light-from"],
    );
}
