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
    // Silhouette: N ≥ π / acos(1 − ε/r) with ε = 0.5 px.
    let n_sil = (std::f64::consts::PI / (1.0 - 0.5 / r).acos()).ceil() as u64;
    assert_eq!(by("silhouette")["n_needed"].as_u64(), Some(n_sil));
    // Highlight: N ≥ 2π / acos((1 − ε)^(1/n)) with ε = 0.05, n = 20.
    let n_hi = (2.0 * std::f64::consts::PI / 0.95f64.powf(1.0 / 20.0).acos()).ceil() as u64;
    assert_eq!(by("highlight")["n_needed"].as_u64(), Some(n_hi));
    let mut max_n = 0;
    for c in crit {
        let checks = c["checks"].as_array().unwrap();
        let n = c["n_needed"].as_u64().unwrap();
        max_n = max_n.max(n);
        let ns: Vec<u64> = checks.iter().map(|k| k["n"].as_u64().unwrap()).collect();
        let mut expected = vec![n / 2, n, 2 * n];
        expected.retain(|&k| k >= 3);
        assert_eq!(ns, expected, "{}", c["name"]);
        for k in checks {
            let m = k["measured"].as_f64().unwrap();
            assert!(m.is_finite() && m >= -1e-3, "{}: {k}", c["name"]);
        }
    }
    assert_eq!(v["n_recommended"].as_u64(), Some(max_n));
    // The closed-form criteria are met by rendering at 2N (the measured value is within the
    // threshold there) and missed at N/2.
    for name in ["silhouette", "highlight"] {
        let checks = by(name)["checks"].as_array().unwrap();
        assert_eq!(checks[2]["within"], true, "{name} at 2N: {}", checks[2]);
        assert_eq!(checks[0]["within"], false, "{name} at N/2: {}", checks[0]);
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
