//! CLI tests of `shadelab analyze shared-vertices`: JSON keys, plots, --fix, cracks of an
//! off-edge T-vertex and their repair, bad flags and broken input.

#[macro_use]
mod support;

use std::path::Path;

cli_basics!("cli_analyze_shared_vertices");

fn analyze(args: &[&str], dir: &Path) -> serde_json::Value {
    let j = dir.join(format!("report-{}.json", args.len()));
    let mut a = vec!["analyze", "shared-vertices"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["--json", s(&j)]);
    let o = shadelab(&a);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&std::fs::read(&j).unwrap()).unwrap()
}

#[test]
fn cli_shared_vertices_reports_the_patch_t_vertex_with_plots() {
    let dir = temp_dir("patch");
    let plots = dir.join("plots");
    let v = analyze(
        &[
            s(&fixture("meshes/t-junction-patch.obj")),
            "--plots",
            s(&plots),
            "--width",
            "128",
            "--height",
            "128",
        ],
        &dir,
    );
    assert_eq!(v["t_vertices"], 1);
    assert_eq!(v["crack_pixels"], 0);
    assert_eq!(v["double_hit_pixels"], 0);
    let t = &v["vertices"][0];
    assert_eq!(t["position"], serde_json::json!([1.0, 1.0, 0.0]));
    assert_eq!(t["t"], 0.5);
    // A flat patch with one directional light and an orthographic view shades uniformly.
    assert!(t["jump"].as_f64().unwrap().abs() < 1e-6);
    assert!(plots.join("jump-edge-000.png").exists());
    assert!(plots.join("jump-edge-000.svg").exists());
    assert!(plots.join("coverage-change.png").exists());
}

#[test]
fn cli_shared_vertices_bunny_and_generators_have_none() {
    let dir = temp_dir("none");
    for input in [
        s(&fixture("meshes/bunny.obj")),
        "uv-sphere-32x16",
        "plane-8x8",
    ] {
        let v = analyze(&[input, "--width", "64", "--height", "64"], &dir);
        assert_eq!(v["t_vertices"], 0, "{input}");
        assert_eq!(v["crack_pixels"], 0, "{input}");
    }
}

/// The patch with its T-vertex 0.02 off the edge (a 1 % gap): cracks until fixed.
const GAPPED: &str = "v 0 0 0\nv 1 0 0\nv 1 2 0\nv 0 2 0\nv 2 0 0\nv 2 1 0\nv 1.02 1 0\nv 2 2 0\n\
f 1 2 3 4\nf 2 5 6 7\nf 7 6 8 3\n";

#[test]
fn cli_shared_vertices_fix_removes_cracks() {
    let dir = temp_dir("fix");
    let p = dir.join("gapped.obj");
    std::fs::write(&p, GAPPED).unwrap();
    let fixed = dir.join("fixed.obj");
    let tol = [
        "--t-junction-tol",
        "0.02",
        "--width",
        "256",
        "--height",
        "256",
    ];
    let mut a = vec![s(&p), "--fix", s(&fixed)];
    a.extend_from_slice(&tol);
    let v = analyze(&a, &dir);
    assert_eq!(v["t_vertices"], 1);
    assert!(
        v["crack_pixels"].as_u64().unwrap() > 50,
        "{}",
        v["crack_pixels"]
    );
    let mut a = vec![s(&fixed)];
    a.extend_from_slice(&tol);
    let w = analyze(&a, &dir);
    assert_eq!(
        (w["t_vertices"].as_u64(), w["crack_pixels"].as_u64()),
        (Some(0), Some(0))
    );
    assert_eq!(w["double_hit_pixels"], 0);
    // --fix never writes over the input without --force.
    let before = std::fs::read(&p).unwrap();
    let o = shadelab(&["analyze", "shared-vertices", s(&p), "--fix", s(&p)]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("refusing to overwrite the input"),
        "{}",
        text(&o)
    );
    assert_eq!(std::fs::read(&p).unwrap(), before);
}

#[test]
fn cli_shared_vertices_bad_flags_and_input() {
    let patch = fixture("meshes/t-junction-patch.obj");
    for (args, what) in [
        (vec!["--shading", "toon"], "--shading"),
        (vec!["--t-junction-tol", "2"], "--t-junction-tol"),
        (vec!["--profile-samples", "0"], "--profile-samples"),
    ] {
        let mut a = vec!["analyze", "shared-vertices", s(&patch)];
        a.extend(args);
        let o = shadelab(&a);
        assert!(!o.status.success());
        assert!(text(&o).contains(what), "{what}: {}", text(&o));
        assert!(!text(&o).contains("panicked"));
    }
    let dir = temp_dir("bad");
    let p = dir.join("bad.obj");
    std::fs::write(&p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    let o = shadelab(&["analyze", "shared-vertices", s(&p)]);
    assert!(!o.status.success());
    assert!(text(&o).contains("bad.obj:4"), "{}", text(&o));
    assert!(!text(&o).contains("panicked"));
    let o = shadelab(&["analyze", "shared-vertices", s(&dir.join("missing.obj"))]);
    assert!(!o.status.success());
    assert!(text(&o).contains("missing.obj"), "{}", text(&o));
}
