//! `shadelab compare` end to end, against NVIDIA's reference FLIP (values committed in
//! tools/flip/flip_reference.json by tools/flip/reference_flip.py, so no Python is needed).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Agreement of our LDR-FLIP mean with the reference (the required bound). Both run NVIDIA's
/// LDR-FLIP on the same 8-bit inputs; measured difference 1.7e-6 (nv-flip's FLIP 1.2 code vs
/// flip-evaluator 1.7, float summation order).
const LDR_FLIP_TOL: f64 = 1e-3;

/// Agreement of our HDR-FLIP mean with the reference: the exposures are computed the same way,
/// but nv-flip takes 8-bit inputs, so each tone-mapped exposure is quantised to 8 bits (±1/510)
/// before LDR-FLIP; measured difference 6.7e-4 on these images.
const HDR_FLIP_TOL: f64 = 2e-3;

fn flip_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/flip")
}

fn compare_json(a: &Path, b: &Path, extra: &[&str]) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("compare")
        .arg(a)
        .arg(b)
        .args(["--json", "-"])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn reference() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(flip_dir().join("flip_reference.json")).unwrap())
        .unwrap()
}

fn fails(args: &[&str]) -> String {
    let o: Output = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("compare")
        .args(args)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!e.contains("panicked"), "{e}");
    e
}

#[test]
fn cli_compare_image_with_itself_is_zero_everywhere() {
    for name in ["phong.png", "phong.exr"] {
        let p = flip_dir().join(name);
        let v = compare_json(&p, &p, &[]);
        assert_eq!(v["coverage"]["mismatched"], 0, "{name}");
        for key in ["max", "mean", "p999"] {
            assert_eq!(
                v["abs_diff"][key].as_f64(),
                Some(0.0),
                "{name} abs_diff.{key}"
            );
        }
        assert_eq!(v["flip_ldr"]["mean"].as_f64(), Some(0.0), "{name}");
        assert_eq!(v["flip_ldr"]["max"].as_f64(), Some(0.0), "{name}");
        if name.ends_with(".exr") {
            assert_eq!(v["flip_hdr"]["mean"].as_f64(), Some(0.0), "{name}");
        } else {
            assert!(v["flip_hdr"].is_null());
        }
    }
}

#[test]
fn cli_compare_ldr_flip_of_gouraud_vs_phong_matches_the_reference() {
    let d = flip_dir();
    let r = reference();
    let v = compare_json(&d.join("phong.png"), &d.join("gouraud.png"), &[]);
    let ours = v["flip_ldr"]["mean"].as_f64().unwrap();
    let theirs = r["ldr_phong_vs_gouraud"]["mean"].as_f64().unwrap();
    assert!(
        (ours - theirs).abs() < LDR_FLIP_TOL,
        "LDR-FLIP mean {ours} vs reference {theirs}"
    );
    let hist: u64 = v["flip_ldr"]["histogram"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .sum();
    assert_eq!(hist, 160 * 160, "the histogram counts every pixel once");
    assert!(v["abs_diff"]["max"].as_f64().unwrap() > 0.0);
}

#[test]
fn cli_compare_hdr_flip_matches_the_reference_exposures_and_mean() {
    let d = flip_dir();
    let r = &reference()["hdr_phong_vs_flat"];
    let v = compare_json(&d.join("phong.exr"), &d.join("flat.exr"), &[]);
    let h = &v["flip_hdr"];
    let p = &r["parameters"];
    // Exposure range: same formula in f32; agreement to f32 rounding of a log2.
    const EXPOSURE_TOL: f64 = 1e-4;
    assert!(
        (h["exposures"]["start"].as_f64().unwrap() - p["startExposure"].as_f64().unwrap()).abs()
            < EXPOSURE_TOL
    );
    assert!(
        (h["exposures"]["stop"].as_f64().unwrap() - p["stopExposure"].as_f64().unwrap()).abs()
            < EXPOSURE_TOL
    );
    assert_eq!(h["exposures"]["count"].as_u64(), p["numExposures"].as_u64());
    let ours = h["mean"].as_f64().unwrap();
    let theirs = r["mean"].as_f64().unwrap();
    assert!(
        (ours - theirs).abs() < HDR_FLIP_TOL,
        "HDR-FLIP mean {ours} vs reference {theirs}"
    );
}

#[test]
fn cli_compare_writes_a_heat_map_and_rejects_bad_inputs() {
    let d = flip_dir();
    let tmp = std::env::temp_dir().join(format!("shadelab-cli-compare-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let heat = tmp.join("diff.png");
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("compare")
        .arg(d.join("phong.png"))
        .arg(d.join("gouraud.png"))
        .arg("--diff")
        .arg(&heat)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("LDR-FLIP mean"));
    let img = image::open(&heat).unwrap();
    assert_eq!((img.width(), img.height()), (160, 160));
    // Size mismatch, a missing file, an unknown type and a bad --ppd are errors naming them.
    let small = tmp.join("small.png");
    image::RgbImage::new(8, 8).save(&small).unwrap();
    let e = fails(&[
        d.join("phong.png").to_str().unwrap(),
        small.to_str().unwrap(),
    ]);
    assert!(e.contains("160×160") && e.contains("8×8"), "{e}");
    let e = fails(&["missing.png", small.to_str().unwrap()]);
    assert!(e.contains("missing.png"), "{e}");
    let txt = tmp.join("a.txt");
    std::fs::write(&txt, "x").unwrap();
    let e = fails(&[txt.to_str().unwrap(), small.to_str().unwrap()]);
    assert!(e.contains(".png or .exr"), "{e}");
    let e = fails(&[small.to_str().unwrap(), small.to_str().unwrap(), "--ppd=-1"]);
    assert!(e.contains("--ppd"), "{e}");
    // --diff over an input is refused.
    let e = fails(&[
        small.to_str().unwrap(),
        small.to_str().unwrap(),
        "--diff",
        small.to_str().unwrap(),
    ]);
    assert!(e.contains("overwrite"), "{e}");
    std::fs::remove_dir_all(&tmp).unwrap();
}
