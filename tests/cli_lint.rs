//! CLI tests of `shadelab lint`: diagnostics and exit status, --deny, --fix, JSON, and broken
//! input reported as an error finding with file and line (never a panic).

#[macro_use]
mod support;

use std::process::Output;

cli_basics!("cli_lint");

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(o)))
}

#[test]
fn cli_lint_t_junction_patch_prints_a_located_warning_and_passes_deny_error() {
    let p = fixture("meshes/t-junction-patch.obj");
    let o = shadelab(&["lint", s(&p)]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        // The file's own numbering: `v` records 7, 2, 3 and the first `f` record (internal
        // 0-based ids 6, 1, 2 and face 0 stay in the JSON's `vertices` and `faces`).
        out.contains("warning[t-junction]: vertex 7 lies on edge 2–3 of face 1 (t = 0.500)"),
        "{out}"
    );
    // The face's `f` record: the first one in the file.
    let f_line = std::fs::read_to_string(&p)
        .unwrap()
        .lines()
        .position(|l| l.starts_with("f "))
        .unwrap()
        + 1;
    assert!(
        out.contains(&format!("t-junction-patch.obj:{f_line} (face 1)")),
        "{out}"
    );
    assert!(out.contains("summary: "), "{out}");
    assert!(out.contains("0 errors, 1 warning, 1 note"), "{out}");
    let o = shadelab(&["lint", s(&p), "--deny", "warning"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
}

#[test]
fn cli_lint_json_counts_every_finding() {
    let o = shadelab(&[
        "lint",
        s(&fixture("meshes/t-junction-patch.obj")),
        "--json",
        "-",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let v = json(&o);
    assert_eq!(v["warnings"], 1);
    assert_eq!(v["errors"], 0);
    let f = &v["findings"][0];
    assert_eq!(f["check"], "t-junction");
    assert_eq!(f["severity"], "warning");
    assert_eq!(f["vertices"], serde_json::json!([6, 1, 2]));
    assert_eq!(f["position"], serde_json::json!([1.0, 1.0, 0.0]));
}

#[test]
fn cli_lint_bunny_has_no_t_junction_and_no_error() {
    let o = shadelab(&["lint", s(&fixture("meshes/bunny.obj")), "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v = json(&o);
    assert_eq!(v["errors"], 0);
    let counts = v["counts"].as_array().unwrap();
    assert!(
        counts.iter().all(|c| c["check"] != "t-junction"),
        "{counts:?}"
    );
}

#[test]
fn cli_lint_fix_writes_a_mesh_without_t_junctions_and_guards_the_input() {
    let dir = temp_dir("fix");
    let out = dir.join("fixed.obj");
    let p = fixture("meshes/t-junction-patch.obj");
    let o = shadelab(&["lint", s(&p), "--fix", s(&out), "--deny", "warning"]);
    // The exit status judges the repaired mesh: only the boundary note is left.
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        text(&o).contains("fixed: split 1 edges at 1 T-vertices"),
        "{}",
        text(&o)
    );
    let v = json(&shadelab(&["lint", s(&out), "--json", "-"]));
    assert_eq!(v["warnings"], 0, "{v}");
    // Never over the input without --force.
    let copy = dir.join("copy.obj");
    std::fs::copy(&p, &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    let o = shadelab(&["lint", s(&copy), "--fix", s(&copy)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("refusing to overwrite the input"),
        "{}",
        text(&o)
    );
    assert_eq!(std::fs::read(&copy).unwrap(), before);
    let o = shadelab(&["lint", s(&copy), "--fix", s(&copy), "--force"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_ne!(std::fs::read(&copy).unwrap(), before);
}

#[test]
fn cli_lint_broken_input_is_an_error_finding_with_file_and_line() {
    let dir = temp_dir("broken");
    let cases: [(&str, &str, Option<usize>, &str); 5] = [
        (
            "nan.obj",
            "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n",
            Some(3),
            "not a finite number",
        ),
        (
            "index.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
            Some(4),
            "out of range",
        ),
        (
            "short.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
            Some(4),
            "at least 3",
        ),
        ("empty.obj", "", None, "empty"),
        ("nofaces.obj", "v 0 0 0\n", None, "no faces"),
    ];
    for (name, body, line, what) in cases {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        let o = shadelab(&["lint", s(&p)]);
        let out = text(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {out}");
        assert!(out.contains("error[invalid-input]"), "{name}: {out}");
        assert!(out.contains(what), "{name}: {out}");
        assert!(
            out.contains(name),
            "{name}: the message names the file: {out}"
        );
        if let Some(l) = line {
            assert!(
                out.contains(&format!("{name}:{l}")),
                "{name}: line {l}: {out}"
            );
        }
        assert!(!out.contains("panicked"), "{name}: {out}");
        let v = json(&shadelab(&["lint", s(&p), "--json", "-"]));
        assert_eq!(v["errors"], 1);
        assert_eq!(v["findings"][0]["check"], "invalid-input");
    }
    let missing = dir.join("missing.obj");
    let o = shadelab(&["lint", s(&missing)]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(
        out.contains("error[invalid-input]") && out.contains("missing.obj"),
        "{out}"
    );
    assert!(!out.contains("panicked"));
}

#[test]
fn cli_lint_zero_normal_is_an_error() {
    let dir = temp_dir("normal");
    let p = dir.join("zero-normal.obj");
    std::fs::write(
        &p,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 0\nf 1//1 2//2 3//1\n",
    )
    .unwrap();
    let o = shadelab(&["lint", s(&p)]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("error[zero-normal]"), "{out}");
}

#[test]
fn cli_lint_bad_flags_are_usage_errors() {
    let p = fixture("meshes/cube.obj");
    for (args, flag) in [
        (vec!["--deny", "fatal"], "--deny"),
        (vec!["--screen-radius-px=-3"], "--screen-radius-px"),
        (vec!["--t-junction-tol", "2"], "--t-junction-tol"),
        (vec!["--sliver-angle-deg", "90"], "--sliver-angle-deg"),
    ] {
        let mut a = vec!["lint", s(&p)];
        a.extend(args);
        let o = shadelab(&a);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", text(&o));
        assert!(text(&o).contains(flag), "{flag}: {}", text(&o));
        assert!(!text(&o).contains("panicked"));
    }
}
