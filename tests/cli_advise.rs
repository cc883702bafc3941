//! `shadelab advise` end to end: the predicted N per criterion equals the closed form, each
//! prediction is verified by rendering at N/2, N and 2N, every other family returns a verified
//! answer with every criterion within 10 % (+1e-4) of its renders, a mesh file gets its ranked
//! edges and regions, and bad flags fail with a message.

use std::process::Command;

fn advise(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("advise")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn cli_advise_predictions_match_the_closed_forms_and_are_verified() {
    let o = advise(&[
        "--size",
        "96",
        "--shininess",
        "20",
        "--json",
        "-",
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = v["radius_px"].as_f64().unwrap();
    assert_eq!(r, 48.0);
    let crit = v["criteria"].as_array().unwrap();
    let names: Vec<&str> = crit.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["silhouette", "highlight", "mach_band", "affine"]);
    let by = |name: &str| crit.iter().find(|c| c["name"] == name).unwrap();
    // Silhouette: the worst view sees the nearest face plane, r(1 − d(N)) ≤ ε with
    // d(N) = cos(Δθ/2)/√(1 + cos²(Δθ/2) tan²(Δφ/2)), Δθ = 2π/N, Δφ = π/R, R = 2⌊(N + 2)/4⌋.
    let d = |n: u64| {
        let rings = (2 * ((n + 2) / 4)).max(2) as f64;
        let c = (std::f64::consts::PI / n as f64).cos();
        c / (1.0 + (c * (std::f64::consts::PI / (2.0 * rings)).tan()).powi(2)).sqrt()
    };
    let first = |ok: &dyn Fn(u64) -> bool| (8u64..).find(|&n| (n..=2 * n).all(ok)).unwrap();
    let n_sil = first(&|n| r * (1.0 - d(n)) <= 0.5);
    assert_eq!(by("silhouette")["n_needed"].as_u64(), Some(n_sil));
    // Highlight at the quad's circumcentre: 1 − cos^n(2 acos d(N)) ≤ 0.05 with n = 20.
    let n_hi = first(&|n| 1.0 - (2.0 * d(n).acos()).cos().powi(20) <= 0.05);
    assert_eq!(by("highlight")["n_needed"].as_u64(), Some(n_hi));
    let mut max_n = 0;
    for c in crit {
        max_n = max_n.max(c["n_needed"].as_u64().unwrap());
    }
    for c in crit {
        let checks = c["checks"].as_array().unwrap();
        let n = c["n_needed"].as_u64().unwrap();
        let ns: Vec<u64> = checks.iter().map(|k| k["n"].as_u64().unwrap()).collect();
        let mut expected = vec![n / 2, n, 2 * n, max_n];
        expected.retain(|&k| k >= 3);
        expected.sort_unstable();
        expected.dedup();
        assert_eq!(ns, expected, "{}", c["name"]);
        for k in checks {
            let m = k["measured"].as_f64().unwrap();
            let p = k["predicted"].as_f64().unwrap();
            assert!(m.is_finite() && m >= -1e-3, "{}: {k}", c["name"]);
            // Every prediction is its own verification's worst case, within 10 % + 1e-4.
            assert!((m - p).abs() <= 0.1 * p.abs() + 1e-4, "{}: {k}", c["name"]);
            assert_eq!(k["agrees"], true, "{}: {k}", c["name"]);
        }
        // At the recommended N every criterion is within its threshold.
        let at = checks
            .iter()
            .find(|k| k["n"].as_u64() == Some(max_n))
            .unwrap();
        assert_eq!(at["within"], true, "{} at the advised N: {at}", c["name"]);
    }
    assert_eq!(v["verified"], true);
    assert!(v["disagreements"].as_array().unwrap().is_empty());
    assert_eq!(v["n_recommended"].as_u64(), Some(max_n));
    // The closed-form criteria are met by rendering at 2N (the measured value is within the
    // threshold there) and missed at N/2.
    for name in ["silhouette", "highlight"] {
        let n = by(name)["n_needed"].as_u64().unwrap();
        let checks = by(name)["checks"].as_array().unwrap();
        let at = |k: u64| checks.iter().find(|c| c["n"].as_u64() == Some(k)).unwrap();
        assert_eq!(at(2 * n)["within"], true, "{name} at 2N: {}", at(2 * n));
        assert_eq!(at(n / 2)["within"], false, "{name} at N/2: {}", at(n / 2));
    }
}

#[test]
fn cli_advise_bad_flags_name_the_problem() {
    for (args, needle) in [
        (vec!["--size", "0"], "--size"),
        (vec!["--shininess=-3"], "--shininess"),
        (vec!["--eps-highlight", "1.5"], "--eps-highlight"),
        (vec!["cube"], "UV sphere"),
        (vec!["torus-32"], "torus-SxR"),
        (vec!["cylinder-x"], "cylinder-N"),
        (vec!["uv-sphere-banana"], "uv-sphere-SxR"),
        (vec!["--threads", "0"], "--threads"),
    ] {
        let o = advise(&args);
        assert!(!o.status.success(), "{args:?} should fail");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains(needle) && !e.contains("panicked"),
            "{args:?}: {e}"
        );
    }
}

/// The family's advice as JSON; the run must succeed (status 0: verified, no disagreement).
fn family(args: &[&str]) -> serde_json::Value {
    let mut all = args.to_vec();
    all.extend(["--json", "-", "--threads", "2"]);
    let o = advise(&all);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Every check agrees with its prediction within 10 % + 1e-4, the advised mesh is within every
/// threshold, and each criterion is missed below the count it needs (where that was rendered).
fn assert_verified(v: &serde_json::Value, names: &[&str]) {
    let crit = v["criteria"].as_array().unwrap();
    let got: Vec<&str> = crit.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(got, names);
    let rec = v["mesh"].as_str().unwrap();
    for c in crit {
        let checks = c["checks"].as_array().unwrap();
        assert!(checks.len() >= 2, "{}: {checks:?}", c["name"]);
        for k in checks {
            let (m, p) = (
                k["measured"].as_f64().unwrap(),
                k["predicted"].as_f64().unwrap(),
            );
            assert!((m - p).abs() <= 0.1 * p.abs() + 1e-4, "{}: {k}", c["name"]);
            assert_eq!(k["agrees"], true, "{}: {k}", c["name"]);
        }
        let at = checks.iter().find(|k| k["mesh"] == rec).unwrap();
        assert_eq!(at["within"], true, "{} at {rec}: {at}", c["name"]);
        let n = c["n_needed"].as_u64().unwrap();
        if let Some(below) = checks.iter().find(|k| k["n"].as_u64().unwrap() < n) {
            assert_eq!(below["within"], false, "{} below N: {below}", c["name"]);
        }
    }
    assert_eq!(v["verified"], true);
    assert!(v["disagreements"].as_array().unwrap().is_empty());
}

#[test]
fn cli_advise_icosphere_is_verified_and_k_follows_the_nearest_face_form() {
    let v = family(&["icosphere", "--size", "128"]);
    assert_verified(&v, &["silhouette", "highlight", "mach_band"]);
    // d_K = 1/√(1 + (3 − √5)²/4^K); s = 64 px per unit; ε = 0.5 px.
    let d = |k: i32| 1.0 / (1.0 + ((3.0 - 5f64.sqrt()) / 2f64.powi(k)).powi(2)).sqrt();
    let k_sil = (0..).find(|&k| 64.0 * (1.0 - d(k)) <= 0.5).unwrap() as u64;
    let sil = &v["criteria"][0];
    assert_eq!(sil["n_needed"].as_u64(), Some(k_sil));
    let hi = (0..)
        .find(|&k| 1.0 - (2.0 * d(k).acos()).cos().powi(32) <= 0.05)
        .unwrap() as u64;
    assert_eq!(v["criteria"][1]["n_needed"].as_u64(), Some(hi));
    assert_eq!(
        v["mesh"],
        format!(
            "icosphere-{}",
            k_sil
                .max(hi)
                .max(v["criteria"][2]["n_needed"].as_u64().unwrap())
        )
    );
}

/// The check's renders as (direction toward the eye, measured value).
fn views(check: &serde_json::Value) -> Vec<([f64; 3], f64)> {
    check["views"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            let d = v["from"].as_array().unwrap();
            let d = [0, 1, 2].map(|i| d[i].as_f64().unwrap());
            (d, v["measured"].as_f64().unwrap())
        })
        .collect()
}

/// Whether a view direction is horizontal (a side view of a y-axis surface) or the axis.
fn is_side(d: [f64; 3]) -> bool {
    d[1].abs() < 1e-6
}

#[test]
fn cli_advise_cylinder_and_cone_are_verified_from_the_side() {
    use std::f64::consts::PI;
    let s = 64.0; // px per unit: 128 px over the diameter 2.
    for f in ["cylinder", "cone"] {
        let v = family(&[f, "--size", "128"]);
        let names: &[&str] = if f == "cone" {
            &["silhouette", "silhouette_side", "highlight", "mach_band"]
        } else {
            &["silhouette", "highlight", "mach_band"]
        };
        assert_verified(&v, names);
        // s (1 − cos(π/N)) ≤ 0.5.
        let first = |ok: &dyn Fn(u64) -> bool| (3u64..).find(|&n| (n..=2 * n).all(ok)).unwrap();
        let sagitta = |n: u64| s * (1.0 - (PI / n as f64).cos());
        let n_sil = first(&|n| sagitta(n) <= 0.5);
        let sil = &v["criteria"][0];
        assert_eq!(sil["n_needed"].as_u64(), Some(n_sil), "{f}");
        // Every silhouette check is measured from the side in the plane of facet 0 (a quarter
        // turn from longitude π/N) and along the axis, each render within 10 % + 1e-4 of the
        // form on its own (not only their largest).
        for k in sil["checks"].as_array().unwrap() {
            let n = k["n"].as_u64().unwrap();
            let p = k["predicted"].as_f64().unwrap();
            assert!((p - sagitta(n)).abs() < 1e-9, "{f}: {k}");
            let vs = views(k);
            assert_eq!(vs.len(), 2, "{f}: {k}");
            let (side, m) = vs[0];
            assert!(is_side(side), "{f}: {k}");
            let phi = PI / n as f64 + PI / 2.0;
            assert!(
                (side[0] - phi.cos()).abs() < 1e-6 && (side[2] - phi.sin()).abs() < 1e-6,
                "{f}: {k}"
            );
            assert!((m - p).abs() <= 0.1 * p + 1e-4, "{f} side view: {k}");
            assert!(vs[1].0 == [0.0, 1.0, 0.0], "{f}: {k}");
            assert!((vs[1].1 - p).abs() <= 0.1 * p + 1e-4, "{f} axis view: {k}");
        }
        if f == "cone" {
            // The mesh's outline → true outline alone, from the side: k H/(H + k) with
            // k = s (1 − cos(π/N)) 2/√5 and H = 2 s, about 10.6 % below the sagitta.
            let side = &v["criteria"][1];
            for k in side["checks"].as_array().unwrap() {
                let n = k["n"].as_u64().unwrap();
                let kk = sagitta(n) * 2.0 / 5f64.sqrt();
                let form = kk * 2.0 * s / (2.0 * s + kk);
                let p = k["predicted"].as_f64().unwrap();
                assert!((p - form).abs() < 1e-9, "{k}");
                assert!(p < 0.9 * sagitta(n), "{k}");
                let vs = views(k);
                assert!(vs.len() == 1 && is_side(vs[0].0), "{k}");
            }
        }
    }
}

#[test]
fn cli_advise_torus_is_verified_with_both_counts() {
    // The default request: the highlight asks for torus-158x158, where the tube's silhouette
    // from the side is 0.0025 px, which the analyzer measures (its outline bridges the tube's
    // sub-pixel contour edges, and its reference keeps no hidden stretch within 0.01 px).
    let v = family(&["torus", "--size", "128"]);
    assert_verified(
        &v,
        &[
            "silhouette",
            "silhouette_tube",
            "highlight",
            "mach_band",
            "mach_band_tube",
        ],
    );
    let counts = v["counts"].as_array().unwrap();
    assert_eq!(counts.len(), 2);
    let (s, r) = (counts[0].as_u64().unwrap(), counts[1].as_u64().unwrap());
    assert_eq!(v["mesh"], format!("torus-{s}x{r}"));
    assert!(s % 2 == 0 && r % 2 == 0, "{s}x{r}");
    // The counts are the largest each criterion on S (or R) asks for.
    let need = |name: &str| {
        v["criteria"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap()["n_needed"]
            .as_u64()
            .unwrap()
    };
    assert_eq!(
        s,
        need("silhouette")
            .max(need("mach_band"))
            .max(need("highlight"))
    );
    assert_eq!(
        r,
        need("silhouette_tube")
            .max(need("mach_band_tube"))
            .max(need("highlight"))
    );
}

#[test]
fn cli_advise_mesh_file_ranks_edges_and_regions() {
    let obj = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/meshes/bunny.obj");
    let o = advise(&[obj, "--size", "160", "--json", "-"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let shadings = v["shadings"].as_array().unwrap();
    assert_eq!(shadings.len(), 2);
    for s in shadings {
        let edges = s["edges"].as_array().unwrap();
        assert!(!edges.is_empty(), "{s}");
        let err: Vec<f64> = edges.iter().map(|e| e["error"].as_f64().unwrap()).collect();
        assert!(err.windows(2).all(|w| w[0] >= w[1]), "ranked: {err:?}");
        // The listed edges carry the attribution's share (80 %) of the edges' error.
        let regions = s["regions"].as_array().unwrap();
        let in_regions: usize = regions
            .iter()
            .map(|r| r["edges"].as_array().unwrap().len())
            .sum();
        assert_eq!(in_regions, edges.len());
        let rerr: Vec<f64> = regions
            .iter()
            .map(|r| r["error"].as_f64().unwrap())
            .collect();
        assert!(
            rerr.windows(2).all(|w| w[0] >= w[1]),
            "regions ranked: {rerr:?}"
        );
        let total: f64 = rerr.iter().sum();
        assert!((total - err.iter().sum::<f64>()).abs() <= 1e-9 * total.max(1.0));
    }
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(
        text.contains("cannot be re-tessellated") && text.contains("region"),
        "{text}"
    );
}
