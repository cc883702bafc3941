//! `shadelab verify` end to end: exit 0 for our own render (PNG, sRGB PNG, EXR), 1 with a
//! diagnosis for a render under another convention, 2 with nothing written for an image of the
//! wrong size, an unreadable image, a 16-bit PNG and bad precision flags.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
}

fn scene() -> PathBuf {
    fixture("gouraud-torus.toml")
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/scenes")
        .join(name)
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("cli_verify")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&std::ffi::OsStr]) -> Output {
    bin().args(args).output().unwrap()
}

fn render(out: &Path, extra: &[&str]) {
    let o = bin()
        .arg("render")
        .arg(scene())
        .args(extra)
        .arg("-q")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());
}

fn verify(img: &Path, extra: &[&str]) -> Output {
    bin()
        .arg("verify")
        .arg(img)
        .arg("--scene")
        .arg(scene())
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn own_render_is_correct_as_png_srgb_png_and_exr() {
    let d = scratch("own");
    let (png, srgb, exr) = (d.join("a.png"), d.join("s.png"), d.join("a.exr"));
    render(
        &png,
        &["-o", png.to_str().unwrap(), "--exr", exr.to_str().unwrap()],
    );
    render(&srgb, &["-o", srgb.to_str().unwrap(), "--srgb"]);
    for (img, extra) in [
        (&png, vec![]),
        (&exr, vec![]),
        (&srgb, vec!["--encoding", "srgb"]),
    ] {
        let o = verify(img, &extra);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(String::from_utf8_lossy(&o.stdout).contains("correct"));
    }
    // The sRGB file read as linear is not correct, and the diagnosis says why.
    let o = verify(&srgb, &["--json", "-"]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["correct"], false);
    assert_eq!(v["diagnosis"]["best"]["variations"][0], "encoding");
}

#[test]
fn affine_render_fails_with_diagnosis_json_and_heat_map() {
    let d = scratch("affine");
    let (img, json, diff) = (d.join("aff.png"), d.join("v.json"), d.join("diff.png"));
    // The Phong sphere: its highlight moves under affine interpolation.
    let sphere = fixture("phong-sphere.toml");
    let o = bin()
        .arg("render")
        .arg(&sphere)
        .args(["-q", "--interpolation", "affine", "-o"])
        .arg(&img)
        .output()
        .unwrap();
    assert!(o.status.success());
    let o = bin()
        .arg("verify")
        .arg(&img)
        .arg("--scene")
        .arg(&sphere)
        .arg("--json")
        .arg(&json)
        .arg("--diff")
        .arg(&diff)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(
        text.contains("NOT correct") && text.contains("affine"),
        "{text}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["diagnosis"]["verdict"], "explained");
    assert_eq!(v["diagnosis"]["best"]["variations"][0], "interpolation");
    assert!(v["verdict"]["failing"].as_u64().unwrap() > 0);
    let worst = &v["verdict"]["worst"][0];
    assert!(
        worst["candidates"][0]["weights"]
            .as_array()
            .is_some_and(|w| !w.is_empty())
    );
    let heat = image::open(&diff).unwrap().to_rgb8();
    assert_eq!(heat.dimensions(), (320, 240));
    // Pixel (0, 0) is background, within its values: magma's darkest colour.
    let zero = heat.get_pixel(0, 0).0;
    let lit = heat.pixels().filter(|p| p.0 != zero).count() as u64;
    assert_eq!(
        lit,
        v["verdict"]["failing"].as_u64().unwrap(),
        "heat map marks the failing pixels"
    );
}

/// Exit 2 with a message containing `want`, and no output written.
fn refused(args: &[&std::ffi::OsStr], out: &Path, want: &str) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(want), "expected '{want}' in: {err}");
    assert!(!out.exists(), "{} written on error", out.display());
}

#[test]
fn bad_inputs_exit_2_and_write_nothing() {
    let d = scratch("bad");
    let json = d.join("v.json");
    let small = d.join("small.png");
    render(&small, &["-o", small.to_str().unwrap(), "--width", "100"]);
    let junk = d.join("junk.png");
    std::fs::write(&junk, b"not a png").unwrap();
    let deep = d.join("deep.png");
    image::ImageBuffer::<image::Rgb<u16>, _>::new(320, 240)
        .save(&deep)
        .unwrap();
    let sc = scene();
    let base = |img: &Path| -> Vec<std::ffi::OsString> {
        vec![
            "verify".into(),
            img.into(),
            "--scene".into(),
            sc.clone().into(),
            "--json".into(),
            json.clone().into(),
        ]
    };
    let os = |v: &[std::ffi::OsString]| v.iter().map(|s| s.to_os_string()).collect::<Vec<_>>();
    let call = |v: Vec<std::ffi::OsString>, want: &str| {
        let v = os(&v);
        let r: Vec<&std::ffi::OsStr> = v.iter().map(|s| s.as_os_str()).collect();
        refused(&r, &json, want);
    };
    call(base(&small), "100×240 pixels but the scene renders 320×240");
    call(base(&junk), "decoding PNG");
    call(base(&deep), "8-bit PNGs");
    call(base(&d.join("missing.png")), "missing.png");
    let mut b = base(&small);
    b.extend(["--edge-px".into(), "2".into()]);
    call(b, "edge_px");
    let mut b = base(&small);
    b.extend(["--encoding".into(), "gamma".into()]);
    call(b, "linear");
    // The outputs' checks (shared with `compare`): --diff over an input, or on --json's file.
    let before = std::fs::read(&small).unwrap();
    let mut b = base(&small);
    b.extend(["--diff".into(), small.clone().into()]);
    call(b, "refusing to overwrite the input");
    assert_eq!(
        std::fs::read(&small).unwrap(),
        before,
        "the input is untouched"
    );
    let mut b = base(&small);
    b.extend(["--diff".into(), json.clone().into()]);
    call(b, "give each output its own path");
}

#[test]
fn help_explains_interval_verification() {
    let o = bin().args(["verify", "--help"]).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(o.status.success());
    for want in [
        "There is no single correct image",
        "interval verification",
        "Exit status",
        "--encoding",
    ] {
        assert!(text.contains(want), "--help lacks '{want}'");
    }
}

/// Every named convention of `render` (docs/model.md §1–3): its flag and its scene key give the
/// same PNG, and where the phong-sphere fixture shows it, `verify` against the unchanged scene
/// fails (exit 1) and names it.
#[test]
fn convention_flags_match_their_scene_keys_and_are_diagnosed() {
    let dir = scratch("conventions");
    let fixture_text = std::fs::read_to_string(fixture("phong-sphere.toml")).unwrap();
    let meshes = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/meshes/");
    let fixture_text = fixture_text.replace("\"../meshes/", &format!("\"{}", meshes.display()));
    // (flag, value, scene key line, diagnosis expected on this scene)
    let cases: &[(&str, &str, &str, Option<&str>)] = &[
        (
            "--phong-normals",
            "unnormalized",
            "phong_normals = \"unnormalized\"",
            Some("interpolated normals not renormalised"),
        ),
        (
            "--pixel-centre",
            "integer",
            "pixel_centre = \"integer\"",
            Some("pixel centres at integer coordinates"),
        ),
        (
            "--ambient",
            "without-object-color",
            "ambient = \"without-object-color\"",
            Some("ambient without the object colour"),
        ),
        (
            "--specular-gate",
            "always",
            "specular_gate = \"always\"",
            None,
        ),
        (
            "--depth-cue-distance",
            "radial",
            "depth_cue_distance = \"radial\"",
            None,
        ),
        ("--two-sided", "on", "two_sided = true", None),
        (
            "--normal-matrix",
            "model",
            "normal_matrix = \"model\"",
            None,
        ),
        ("--diagonal", "second", "diagonal = \"second\"", None),
        (
            "--flat",
            "provoking-vertex",
            "flat = \"provoking-vertex\"",
            None,
        ),
    ];
    let base = dir.join("base.toml");
    std::fs::write(&base, &fixture_text).unwrap();
    for &(flag, value, key, diagnosis) in cases {
        let name = flag.trim_start_matches("--");
        let keyed = dir.join(format!("{name}.toml"));
        std::fs::write(
            &keyed,
            fixture_text.replace("model = \"phong\"", &format!("model = \"phong\"\n{key}")),
        )
        .unwrap();
        let (by_flag, by_key) = (
            dir.join(format!("{name}-flag.png")),
            dir.join(format!("{name}-key.png")),
        );
        for (scene, out, extra) in [
            (&base, &by_flag, vec![flag, value]),
            (&keyed, &by_key, vec![]),
        ] {
            let o = bin()
                .arg("render")
                .arg(scene)
                .arg("-o")
                .arg(out)
                .args(&extra)
                .arg("-q")
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{flag}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        assert_eq!(
            std::fs::read(&by_flag).unwrap(),
            std::fs::read(&by_key).unwrap(),
            "{flag} {value} and `{key}` give different images"
        );
        let Some(want) = diagnosis else { continue };
        let o = bin()
            .arg("verify")
            .arg(&by_flag)
            .arg("--scene")
            .arg(&base)
            .args(["--json", "-", "-q"])
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(1),
            "{flag}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
        assert_eq!(
            v["diagnosis"]["best"]["name"], want,
            "{flag}: {}",
            v["diagnosis"]["sentence"]
        );
    }
}
