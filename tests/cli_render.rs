//! `shadelab render` end to end, through the built binary: a fixture scene renders to PNG, EXR,
//! aux buffers and stats JSON; bad input of every kind gets a clear error naming the file and the
//! key or line, a non-zero exit, no panic, and leaves an existing output file untouched.

#[macro_use]
mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
}

fn scenes() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("scenes")
}

/// A fresh folder for one test under cargo's per-target temporary folder.
fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("cli_render")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp folder");
    d
}

fn run(args: &[&std::ffi::OsStr]) -> Output {
    bin().args(args).output().expect("run shadelab")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn cli_render_fixture_writes_png_exr_aux_and_stats() {
    let dir = tmp("fixture");
    let (png, exr, aux, stats) = (
        dir.join("out.png"),
        dir.join("out.exr"),
        dir.join("aux"),
        dir.join("stats.json"),
    );
    let o = run(&[
        "render".as_ref(),
        scenes().join("sphere.toml").as_os_str(),
        "-o".as_ref(),
        png.as_os_str(),
        "--exr".as_ref(),
        exr.as_os_str(),
        "--aux".as_ref(),
        aux.as_os_str(),
        "--stats-json".as_ref(),
        stats.as_os_str(),
        "--repeat".as_ref(),
        "3".as_ref(),
        "--threads".as_ref(),
        "2".as_ref(),
    ]);
    assert!(o.status.success(), "render failed: {}", stderr(&o));
    let img = shadelab_report::images::read_image(&png).expect("PNG decodes");
    assert_eq!((img.width, img.height), (64, 48));
    let hdr = shadelab_report::images::read_image(&exr).expect("EXR decodes");
    assert_eq!((hdr.width, hdr.height), (64, 48));
    let covered_exr = hdr.alpha.iter().filter(|&&a| a > 0.5).count();
    for f in ["depth_eye_prim.exr", "prim_id.png", "depth.png"] {
        assert!(aux.join(f).is_file(), "aux file {f} missing");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).expect("stats written"))
            .expect("valid JSON");
    let covered = json["covered_pixels"].as_u64().expect("covered_pixels");
    assert!(covered > 500, "covered_pixels = {covered}");
    assert_eq!(
        covered as usize, covered_exr,
        "stats and EXR alpha disagree on coverage"
    );
    let median = json["frame_ms_median"].as_f64().expect("frame_ms_median");
    assert!(median.is_finite() && median >= 0.0);
    let mpix = json["mpix_per_s"].as_f64().expect("mpix_per_s");
    assert!(mpix.is_finite() && mpix > 0.0);
    assert_eq!(json["zero_area_faces"].as_u64(), Some(0));
    assert_eq!(json["triangles"].as_u64(), Some(80));
    // The golden of the same scene and model: the CLI writes the same pixels as the library.
    let golden = shadelab_report::images::read_image(&scenes().join("../golden/sphere_phong.png"))
        .expect("golden");
    assert_eq!(
        img.rgb, golden.rgb,
        "CLI output differs from the golden of the same scene"
    );
}

/// A scene whose mesh has two zero-area triangles: they are skipped and counted.
#[test]
fn cli_zero_area_faces_are_skipped_and_counted() {
    let dir = tmp("zero_area");
    let scene = dir.join("scene.toml");
    let text = base_scene().replace("icosphere1.obj", "degenerate.obj");
    std::fs::write(&scene, text).unwrap();
    let stats = dir.join("stats.json");
    let o = run(&[
        "render".as_ref(),
        scene.as_os_str(),
        "--stats-json".as_ref(),
        stats.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    assert_eq!(json["zero_area_faces"].as_u64(), Some(2), "{json}");
    assert_eq!(json["triangles"].as_u64(), Some(4));
    assert!(stderr(&o).contains("zero-area"), "{}", stderr(&o));
}

/// The fixture scene as text, with its mesh given by absolute path so that a copy anywhere works.
fn base_scene() -> String {
    let mesh = scenes().join("icosphere1.obj");
    format!(
        small_scene!("{}"),
        mesh.display().to_string().replace('\\', "/")
    )
}

const SENTINEL: &[u8] = b"an existing output that a failed run must not touch";

/// Run `shadelab render` on `scene_text` (written to `NAME/scene.toml`) with `extra` flags, expect
/// failure, and check the error: non-zero exit, no panic, every `needles` substring in stderr,
/// and the pre-existing output files unchanged.
fn expect_failure(
    name: &str,
    scene_text: Option<&str>,
    extra: &[&str],
    needles: &[&str],
) -> String {
    let dir = tmp(name);
    let scene = dir.join("scene.toml");
    if let Some(t) = scene_text {
        std::fs::write(&scene, t).unwrap();
    }
    let outs = [
        dir.join("out.png"),
        dir.join("out.exr"),
        dir.join("stats.json"),
    ];
    for o in &outs {
        std::fs::write(o, SENTINEL).unwrap();
    }
    let mut args: Vec<&std::ffi::OsStr> = vec!["render".as_ref(), scene.as_os_str()];
    args.extend([
        "-o".as_ref(),
        outs[0].as_os_str(),
        "--exr".as_ref(),
        outs[1].as_os_str(),
    ]);
    args.extend(["--stats-json".as_ref(), outs[2].as_os_str()]);
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    let o = run(&args);
    let err = stderr(&o);
    assert!(
        !o.status.success(),
        "{name}: expected failure, got success; stderr:\n{err}"
    );
    assert!(
        o.status.code().is_some(),
        "{name}: killed by a signal; stderr:\n{err}"
    );
    assert!(!err.contains("panicked"), "{name}: panicked:\n{err}");
    for n in needles {
        assert!(err.contains(n), "{name}: stderr lacks {n:?}:\n{err}");
    }
    for out in &outs {
        assert_eq!(
            std::fs::read(out).unwrap(),
            SENTINEL,
            "{name}: {} was modified",
            out.display()
        );
    }
    leftovers(&dir, name);
    eprintln!("=== {name}\n{}", err.trim_end());
    err
}

/// No temporary files are left behind next to the outputs.
fn leftovers(dir: &Path, name: &str) {
    for e in std::fs::read_dir(dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains(".tmp"), "{name}: left a temporary file {n}");
    }
}

/// `scene.toml` with one substitution applied (the substituted text must occur).
fn with(from: &str, to: &str) -> String {
    let b = base_scene();
    assert!(b.contains(from), "base scene lacks {from:?}");
    b.replace(from, to)
}

#[test]
fn cli_missing_scene_file() {
    expect_failure("missing_scene", None, &[], &["scene.toml", "cannot read"]);
}

#[test]
fn cli_missing_mesh_file() {
    let t = base_scene().replace("icosphere1.obj", "no_such_mesh.obj");
    expect_failure(
        "missing_mesh",
        Some(&t),
        &[],
        &["scene.toml", "no_such_mesh.obj", "nodes[1]"],
    );
}

#[test]
fn cli_malformed_toml_names_the_line() {
    let t = with("fovy_deg = 40.0", "fovy_deg = = 40.0");
    expect_failure("malformed", Some(&t), &[], &["scene.toml", "line 9"]);
}

#[test]
fn cli_unknown_key() {
    let t = with("fovy_deg = 40.0", "fovy_deg = 40.0\nfov = 3");
    expect_failure(
        "unknown_key",
        Some(&t),
        &[],
        &["scene.toml", "line 10", "fov"],
    );
}

#[test]
fn cli_wrong_type() {
    let t = with("width = 32", "width = \"32\"");
    expect_failure(
        "wrong_type",
        Some(&t),
        &[],
        &["scene.toml", "line 2", "width"],
    );
}

#[test]
fn cli_non_finite_numbers() {
    let t = with("eye = [0.0, 0.0, 4.0]", "eye = [nan, 0.0, 4.0]");
    expect_failure(
        "nan_eye",
        Some(&t),
        &[],
        &["scene.toml", "camera.eye", "finite"],
    );
    let t = with("intensity = 1.0", "intensity = inf");
    expect_failure(
        "inf_intensity",
        Some(&t),
        &[],
        &["scene.toml", "lights[0].intensity", "finite"],
    );
    let t = with("n = 40.0", "n = -inf");
    expect_failure(
        "inf_exponent",
        Some(&t),
        &[],
        &["scene.toml", "materials.plastic.n"],
    );
    let t = with("fovy_deg = 40.0", "fovy_deg = nan");
    expect_failure(
        "nan_fovy",
        Some(&t),
        &[],
        &["scene.toml", "camera.fovy_deg"],
    );
}

#[test]
fn cli_attenuation_nonpositive_at_some_distance() {
    let t = with(
        "attenuation = [1.0, 0.0, 0.0]",
        "attenuation = [1.0, -2.0, 0.5]",
    );
    expect_failure(
        "attenuation",
        Some(&t),
        &[],
        &["scene.toml", "lights[0].attenuation", "≤ 0"],
    );
    let t = with(
        "attenuation = [1.0, 0.0, 0.0]",
        "attenuation = [0.0, 0.0, 0.0]",
    );
    expect_failure(
        "attenuation_zero",
        Some(&t),
        &[],
        &["scene.toml", "lights[0].attenuation"],
    );
}

#[test]
fn cli_negative_shininess() {
    let t = with("n = 40.0", "n = -1.0");
    expect_failure(
        "negative_n",
        Some(&t),
        &[],
        &["scene.toml", "materials.plastic.n", "≥ 0"],
    );
}

#[test]
fn cli_eye_equals_target() {
    let t = with("eye = [0.0, 0.0, 4.0]", "eye = [0.0, 0.0, 0.0]");
    expect_failure(
        "eye_target",
        Some(&t),
        &[],
        &["scene.toml", "[camera]", "eye equals target"],
    );
}

#[test]
fn cli_zero_up_vector() {
    let t = with("up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, 0.0]");
    expect_failure(
        "zero_up",
        Some(&t),
        &[],
        &["scene.toml", "[camera]", "up vector"],
    );
    let t = with("up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, 1.0]");
    expect_failure(
        "parallel_up",
        Some(&t),
        &[],
        &["scene.toml", "[camera]", "up vector"],
    );
}

#[test]
fn cli_cycle_in_scene_graph() {
    let t = with(
        "name = \"ball\"\n",
        "name = \"ball\"\nchildren = [\"root\"]\n",
    );
    expect_failure("cycle", Some(&t), &[], &["scene.toml", "cycle"]);
}

#[test]
fn cli_dangling_names() {
    let t = with("material = \"plastic\"", "material = \"chrome\"");
    expect_failure(
        "dangling_material",
        Some(&t),
        &[],
        &["scene.toml", "chrome", "nodes[1]"],
    );
    let t = with("children = [\"ball\"]", "children = [\"bal\"]");
    expect_failure(
        "dangling_child",
        Some(&t),
        &[],
        &["scene.toml", "bal", "nodes[0]"],
    );
}

/// Writes `obj` next to the scene and points the scene's node at it.
fn scene_with_obj(name: &str, obj: &str) -> (String, PathBuf) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_render_objs");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, obj).unwrap();
    let t = base_scene().replace(
        &scenes()
            .join("icosphere1.obj")
            .display()
            .to_string()
            .replace('\\', "/"),
        &path.display().to_string().replace('\\', "/"),
    );
    (t, path)
}

#[test]
fn cli_obj_index_out_of_range() {
    let (t, _) = scene_with_obj("out_of_range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    expect_failure("obj_index", Some(&t), &[], &["out_of_range.obj", "out of"]);
}

#[test]
fn cli_obj_non_finite_vertex() {
    let (t, _) = scene_with_obj("nan_vertex", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_failure("obj_nan", Some(&t), &[], &["nan_vertex.obj", "finite"]);
    let (t, _) = scene_with_obj("inf_vertex", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
    expect_failure("obj_inf", Some(&t), &[], &["inf_vertex.obj", "finite"]);
}

#[test]
fn cli_image_too_large() {
    let t = base_scene();
    expect_failure(
        "too_wide",
        Some(&t),
        &["--width", "100000"],
        &["--width 100000", "expected 1 to 32768"],
    );
    expect_failure(
        "too_many_pixels",
        Some(&t),
        &["--width", "20000", "--height", "20000"],
        &["20000×20000", "400000000", "--max-pixels"],
    );
    expect_failure("zero_width", Some(&t), &["--width", "0"], &["--width 0"]);
    let t = with("width = 32", "width = 100000");
    expect_failure(
        "too_wide_in_file",
        Some(&t),
        &[],
        &["scene.toml", "image.width", "32768"],
    );
}

#[test]
fn cli_bad_flags() {
    let t = base_scene();
    expect_failure(
        "bad_shading",
        Some(&t),
        &["--shading", "toon"],
        &["--shading", "toon"],
    );
    expect_failure(
        "bad_interp",
        Some(&t),
        &["--interpolation", "cubic"],
        &["--interpolation"],
    );
    expect_failure(
        "zero_threads",
        Some(&t),
        &["--threads", "0"],
        &["--threads"],
    );
}

/// An output that cannot be written (a folder in its place) fails before any output is written:
/// the PNG given first is not replaced by a half-successful run.
#[test]
fn cli_unwritable_output_leaves_other_outputs_alone() {
    let dir = tmp("unwritable");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, base_scene()).unwrap();
    let png = dir.join("out.png");
    std::fs::write(&png, SENTINEL).unwrap();
    let exr_dir = dir.join("exr_is_a_folder.exr");
    std::fs::create_dir_all(&exr_dir).unwrap();
    let o = run(&[
        "render".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        png.as_os_str(),
        "--exr".as_ref(),
        exr_dir.as_os_str(),
    ]);
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("exr_is_a_folder.exr"), "{err}");
    assert_eq!(
        std::fs::read(&png).unwrap(),
        SENTINEL,
        "the PNG was written by a failed run"
    );
    leftovers(&dir, "unwritable");
}

/// An output path equal to an input is refused (unless --force).
#[test]
fn cli_refuses_to_overwrite_an_input() {
    let dir = tmp("overwrite_input");
    let scene = dir.join("scene.toml");
    let text = base_scene();
    std::fs::write(&scene, &text).unwrap();
    let o = run(&[
        "render".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        scene.as_os_str(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("refusing to overwrite"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), text);
}

#[test]
fn cli_flat_rule_bad_value_names_the_key_and_the_choices() {
    let t = with(
        "[camera]",
        "[shading]\nmodel = \"flat\"\nflat = \"quad\"\n\n[camera]",
    );
    expect_failure(
        "flat_bad_value",
        Some(&t),
        &[],
        &[
            "scene.toml",
            "shading.flat",
            "\"polygon\" or \"triangle\"",
            "quad",
        ],
    );
}

/// `--flat triangle` and the scene key `flat = "triangle"` give the same image; both differ
/// from the default (per polygon) on a quad lit by a point light close to it.
#[test]
fn cli_flat_flag_and_scene_key_agree() {
    let dir = tmp("flat_rule");
    std::fs::write(
        dir.join("quad.obj"),
        "v -2 0 1\nv 2 0 1\nv 0.5 0 -1\nv -0.5 0 -1\nf 1 2 3 4\n",
    )
    .unwrap();
    let scene = |flat: &str| {
        format!(
            "[image]\nwidth = 48\nheight = 48\n\n[camera]\neye = [0.0, 6.0, 0.5]\n\
             target = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\nfovy_deg = 45.0\n\n\
             [shading]\nmodel = \"flat\"\n{flat}\n\n[[lights]]\ntype = \"point\"\n\
             position = [0.0, 0.6, 1.0]\nintensity = 1.0\n\n[materials.m]\nkd = 0.8\n\n\
             [[nodes]]\nname = \"quad\"\nmesh = \"quad.obj\"\nmaterial = \"m\"\n"
        )
    };
    let render = |text: &str, flag: Option<&str>, out: &str| -> Vec<u8> {
        let path = dir.join(format!("{out}.toml"));
        std::fs::write(&path, text).unwrap();
        let png = dir.join(format!("{out}.png"));
        let mut args: Vec<&std::ffi::OsStr> = vec![
            "render".as_ref(),
            path.as_os_str(),
            "-o".as_ref(),
            png.as_os_str(),
        ];
        if let Some(f) = flag {
            args.extend([std::ffi::OsStr::new("--flat"), std::ffi::OsStr::new(f)]);
        }
        let o = run(&args);
        assert!(o.status.success(), "{out}: {}", stderr(&o));
        std::fs::read(&png).unwrap()
    };
    let polygon = render(&scene(""), None, "polygon");
    let by_key = render(&scene("flat = \"triangle\""), None, "key");
    let by_flag = render(&scene(""), Some("triangle"), "flag");
    assert_eq!(
        by_key, by_flag,
        "--flat triangle and flat = \"triangle\" differ"
    );
    assert_ne!(
        polygon, by_key,
        "per-triangle flat shading shows no diagonal"
    );
}
