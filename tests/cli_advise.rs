//! `shadelab advise` end to end: the predicted N per criterion equals the closed form, each
//! prediction is verified by rendering at N/2, N and 2N, and bad flags fail with a message.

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
