//! `shadelab analyze silhouette` end to end: the pole view of a UV sphere against the closed form
//! r(1 − cos(π/N)), the sweep and the N needed for ε in the JSON, an OBJ against a reference
//! mesh, a perspective view, plots, and refusal of bad input with a message naming the problem.

#[macro_use]
mod support;

use serde_json::Value;
use std::path::PathBuf;

/// Projected radius (px) of the unit sphere in the default view: the bounding sphere's diameter
/// fills 0.8 of the 512 px image height.
const R_PX: f64 = 0.8 * 256.0;

/// The required accuracy on the deviation against the closed form.
const REQUIRED_TOL_PX: f64 = 0.5;

/// What the measurement achieves orthographically (sub-pixel outline points on the unsnapped
/// projected edges, sampled every 0.25 px).
const EXACT_TOL_PX: f64 = 2e-3;

analyze_cli_helpers!("silhouette", "cli_analyze_silhouette");

/// Write a generator's mesh as OBJ, optionally moved along x.
fn obj(name: &str, generator: &str, dx: f32) -> PathBuf {
    let mut m = shadelab_mesh::generate::generate(generator).unwrap().mesh;
    for p in &mut m.positions {
        p.x += dx;
    }
    let path = tmp(name);
    std::fs::write(&path, shadelab_mesh::obj::obj_to_string(&m)).unwrap();
    path
}

fn closed_form(r: f64, n: u64) -> f64 {
    r * (1.0 - (std::f64::consts::PI / n as f64).cos())
}

#[test]
fn cli_pole_view_sweep_and_target_match_the_closed_form() {
    let plots = tmp("plots");
    let v = json_of(
        &[
            "uv-sphere-32x16",
            "--view-from",
            "0,1,0",
            "--plots",
            plots.to_str().unwrap(),
        ],
        "pole.json",
    );
    assert!((v["radius_px"].as_f64().unwrap() - R_PX).abs() < 1e-3);
    let max = v["max_deviation_px"].as_f64().unwrap();
    assert!((max - closed_form(R_PX, 32)).abs() < EXACT_TOL_PX, "{max}");
    assert!(v["mean_deviation_px"].as_f64().unwrap() < max);
    let sweep = v["sweep"].as_array().unwrap();
    let ns: Vec<u64> = sweep.iter().map(|s| s["n"].as_u64().unwrap()).collect();
    assert_eq!(ns, [8, 16, 32, 64, 128]);
    for s in sweep {
        let n = s["n"].as_u64().unwrap();
        let d = (s["max_deviation_px"].as_f64().unwrap() - closed_form(R_PX, n)).abs();
        assert!(
            d <= REQUIRED_TOL_PX,
            "N = {n}: off by {d} (the required bound)"
        );
        assert!(d <= EXACT_TOL_PX, "N = {n}: off by {d}");
    }
    assert_eq!(v["target"]["n_needed"].as_u64(), Some(45));
    assert_eq!(v["target"]["meets_target"], Value::Bool(true));
    assert_eq!(v["turning"]["count"].as_u64(), Some(32));
    for f in [
        "silhouette_sweep.png",
        "silhouette_sweep.svg",
        "silhouette_deviation.png",
        "silhouette_turning.png",
        "silhouette_outline_zoom.png",
    ] {
        assert!(plots.join(f).is_file(), "{f}");
    }
}

#[test]
fn cli_obj_against_a_finer_reference_mesh() {
    let coarse = obj("coarse.obj", "uv-sphere-16x8", 0.0);
    let fine = obj("fine.obj", "uv-sphere-256x128", 0.0);
    let v = json_of(
        &[
            coarse.to_str().unwrap(),
            "--reference",
            fine.to_str().unwrap(),
            "--view-from",
            "0,1,0",
        ],
        "obj.json",
    );
    // The reference 256-gon has a vertex on the circle at the middle of every 16-gon edge (256/16
    // is even), where the deviation peaks: the full sagitta.
    let expected = closed_form(R_PX, 16);
    let max = v["max_deviation_px"].as_f64().unwrap();
    assert!(
        (max - expected).abs() < 2.0 * EXACT_TOL_PX,
        "{max} vs {expected}"
    );
    // A regular 16-gon covers (16/2π)·sin(2π/16) = 0.974 of its circle.
    let iou = v["coverage_iou"].as_f64().unwrap();
    assert!((iou - 0.974).abs() < 0.005, "{iou}");
    let warnings = v["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("no sweep"))
    );
}

#[test]
fn cli_perspective_view_of_a_torus() {
    let v = json_of(
        &[
            "torus-48x24",
            "--fovy-deg",
            "35",
            "--view-from",
            "1,2,3",
            "--no-sweep",
        ],
        "persp.json",
    );
    let max = v["max_deviation_px"].as_f64().unwrap();
    assert!(max > 0.05 && max < 2.0, "{max}");
    assert!(v["projection"].as_str().unwrap().starts_with("perspective"));
    assert!(v["sweep"].as_array().unwrap().is_empty());
}

#[test]
fn cli_bad_input_is_refused_with_a_message() {
    refused(
        &["uv-sphere-16x8", "--reference", "no/such/mesh.obj"],
        &["--reference", "no/such/mesh.obj"],
    );
    // Beside the input, touching the view's edge: no pixel in common.
    let beside = obj("beside.obj", "uv-sphere-32x16", 2.2);
    refused(
        &[
            "uv-sphere-16x8",
            "--reference",
            beside.to_str().unwrap(),
            "--no-sweep",
        ],
        &["does not overlap"],
    );
    let far = obj("far.obj", "uv-sphere-32x16", 5.0);
    refused(
        &[
            "uv-sphere-16x8",
            "--reference",
            far.to_str().unwrap(),
            "--no-sweep",
        ],
        &["no outline inside the image"],
    );
    refused(&["cube"], &["--reference"]);
    refused(
        &["uv-sphere-16x8", "--sweep", "8,2"],
        &["--sweep", "at least 3"],
    );
    refused(&["uv-sphere-16x8", "--target-eps", "0"], &["--target-eps"]);
    refused(
        &["uv-sphere-16x8", "--view-from", "0,0,0"],
        &["--view-from"],
    );
    refused(
        &["uv-sphere-16x8", "--view-from", "1,x,0"],
        &["--view-from"],
    );
}

#[test]
fn cli_camera_inside_the_mesh_is_refused() {
    let mesh = obj("ball.obj", "uv-sphere-32x16", 0.0);
    let scene = tmp("inside.toml");
    std::fs::write(
        &scene,
        format!(
            "[image]\nwidth = 64\nheight = 64\n\n[camera]\neye = [0.1, 0.2, 0.3]\n\
             target = [0.0, 0.0, -1.0]\nfovy_deg = 60.0\nnear = 0.01\nfar = 10.0\n\n\
             [materials.m]\nkd = 0.8\n\n[[nodes]]\nname = \"ball\"\nmesh = {:?}\nmaterial = \"m\"\n",
            mesh.file_name().unwrap().to_str().unwrap()
        ),
    )
    .unwrap();
    refused(
        &[
            scene.to_str().unwrap(),
            "--reference",
            mesh.to_str().unwrap(),
        ],
        &["camera is inside the mesh"],
    );
}

/// The per-edge list names each contour edge as the file does: its two `v` records and the `f`
/// records of its faces, each of which lists both vertices (the OBJ is prefixed with two
/// lines, so a record's line is not its number).
#[test]
fn cli_per_edge_list_names_the_files_records() {
    let m = shadelab_mesh::generate::generate("uv-sphere-16x8")
        .unwrap()
        .mesh;
    let text = format!(
        "# exported\no sphere\n{}",
        shadelab_mesh::obj::obj_to_string(&m)
    );
    let path = tmp("edges-16x8.obj");
    std::fs::write(&path, &text).unwrap();
    let reference = obj("edges-ref-64x32.obj", "uv-sphere-64x32", 0.0);
    let v = json_of(
        &[
            path.to_str().unwrap(),
            "--reference",
            reference.to_str().unwrap(),
            "--view-from",
            "0,1,0",
            "--no-sweep",
        ],
        "edges.json",
    );
    let lines: Vec<&str> = text.lines().collect();
    let edges = v["edges"].as_array().unwrap();
    assert_eq!(edges.len(), 16, "the equator's chords");
    assert_eq!(v["edge_summary"]["compared"], 16);
    for e in edges {
        let verts: Vec<u64> = e["vertices_in_file"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| {
                let line = x["line"].as_u64().unwrap() as usize;
                assert!(lines[line - 1].starts_with("v "), "{x}");
                x["v"].as_u64().unwrap()
            })
            .collect();
        assert_eq!(verts.len(), 2);
        for f in e["faces_in_file"].as_array().unwrap() {
            let line = lines[f["line"].as_u64().unwrap() as usize - 1];
            let refs: Vec<u64> = line
                .split_whitespace()
                .skip(1)
                .map(|t| t.split('/').next().unwrap().parse().unwrap())
                .collect();
            assert!(line.starts_with("f "), "{line}");
            assert!(
                verts.iter().all(|n| refs.contains(n)),
                "{line} vs {verts:?}"
            );
        }
        let (p, m) = (
            e["predicted_px"].as_f64().unwrap(),
            e["measured_px"].as_f64().unwrap(),
        );
        assert!((p - m).abs() <= 1e-3, "{e}");
        // The coverage interval, where given, holds the prediction (against the fine mesh's
        // outline: the coverage fields are there, whether or not an edge closes).
        assert!(e["coverage_cracks"].as_u64().is_some(), "{e}");
        if e["coverage_compared"] == true {
            let (lo, hi) = (
                e["coverage_lo_px"].as_f64().unwrap(),
                e["coverage_hi_px"].as_f64().unwrap(),
            );
            assert!(p >= lo - 1e-3 && p <= hi + 1e-3, "{e}");
        }
    }
    let o = shadelab(&[
        "analyze",
        "silhouette",
        path.to_str().unwrap(),
        "--reference",
        reference.to_str().unwrap(),
        "--view-from",
        "0,1,0",
        "--no-sweep",
    ]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("contour edges on the outline: 16"), "{s}");
}
