// Each test crate that includes this module uses part of it.
#![allow(dead_code)]

//! What the CLI gives for a scene the explorer exported, and the comparison of the page's
//! answer with it (shared by `tests/serve_cli.rs` and `tests/browser_serve.rs`): the image must
//! be the bytes `shadelab render` writes, every number of a measure's summary the value
//! `shadelab analyze … --json` writes (full precision, as JSON numbers), the worst edge the
//! edge of largest |C0| in the CLI's edge list and the profile the CLI's profile.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The CLI's outputs for one exported scene.
pub struct Truth {
    /// `shadelab render view.toml -o view.png`.
    pub png: Vec<u8>,
    /// `shadelab analyze NAME view.toml --json -` for each per-view analyzer, by the page's key
    /// (`Err`: the command's error message).
    pub reports: Vec<(&'static str, Result<Value, String>)>,
}

/// A fresh folder for one case.
pub fn scratch(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("serve-{tag}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(args)
        .output()
        .expect("running shadelab")
}

fn shadelab(args: &[&str]) -> std::process::Output {
    let o = run(args);
    assert!(
        o.status.success(),
        "shadelab {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Write the exported scene (and the generator's OBJ beside it, under the name the scene gives)
/// into `dir` and run the CLI on it.
pub fn cli_truth(dir: &Path, toml: &str, mesh: Option<(&str, &str)>, ppd: f64) -> Truth {
    let scene = dir.join("view.toml");
    std::fs::write(&scene, toml).unwrap();
    if let Some((name, obj)) = mesh {
        assert!(!name.contains('/') && !name.contains(".."), "{name}");
        std::fs::write(dir.join(name), obj).unwrap();
    }
    let s = scene.to_str().unwrap();
    let png = dir.join("view.png");
    shadelab(&["-q", "render", s, "-o", png.to_str().unwrap()]);
    let ppd = ppd.to_string();
    let mut reports = Vec::new();
    for (key, args) in [
        ("mach_bands", vec!["mach-bands", s, "--ppd", &ppd]),
        ("highlights", vec!["highlights", s]),
        ("perspective", vec!["perspective", s]),
        ("shared_vertices", vec!["shared-vertices", s]),
    ] {
        let mut all = vec!["-q", "analyze"];
        all.extend(args);
        all.extend(["--json", "-"]);
        let o = run(&all);
        reports.push((
            key,
            if o.status.success() {
                Ok(serde_json::from_slice(&o.stdout).expect("JSON"))
            } else {
                assert_eq!(o.status.code(), Some(2), "{all:?}");
                Err(String::from_utf8_lossy(&o.stderr).into_owned())
            },
        ));
    }
    Truth {
        png: std::fs::read(&png).unwrap(),
        reports,
    }
}

/// `v` as the page and the CLI can both give it: each input-file id (`KEY_in_file`, at any
/// depth) reduced to its record number (`v`, `face`). The CLI reads the exported scene, so its
/// ids also name where that scene's mesh file was saved and the file's lines, which the page
/// (numbering a generator's mesh as its OBJ does) cannot know.
pub fn own(v: &Value) -> Value {
    fn numbers(v: &Value) -> Value {
        match v {
            Value::Object(m) => Value::Object(
                m.iter()
                    .filter(|(k, _)| *k == "v" || *k == "face")
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect(),
            ),
            Value::Array(a) => Value::Array(a.iter().map(numbers).collect()),
            v => v.clone(),
        }
    }
    match v {
        Value::Object(m) => Value::Object(
            m.iter()
                .map(|(k, v)| {
                    let v = if k.ends_with("_in_file") {
                        numbers(v)
                    } else {
                        own(v)
                    };
                    (k.clone(), v)
                })
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(own).collect()),
        v => v.clone(),
    }
}

/// Every field of the page's summary `page` equals the CLI report's, but `skip` (labels that
/// name the input differently: a path for the CLI, the mesh's name for the page).
pub fn assert_summary(group: &str, page: &Value, cli: &Value, skip: &[&str]) {
    let fields = page
        .as_object()
        .unwrap_or_else(|| panic!("{group}: not an object: {page}"));
    assert!(!fields.contains_key("error"), "{group}: {page}");
    let mut compared = 0;
    for (k, v) in fields {
        if skip.contains(&k.as_str()) || k == "worst_edge" {
            continue;
        }
        assert_eq!(
            Some(own(v)),
            cli.get(k).map(own),
            "{group}.{k}: the page against the CLI"
        );
        compared += 1;
    }
    assert!(compared >= 5, "{group}: only {compared} fields compared");
}

/// The edge of largest |C0| in the CLI's Mach-band report (the last of equal maxima, as
/// `Iterator::max_by` picks): the page's worst edge.
pub fn worst_edge(mb: &Value) -> Option<&Value> {
    mb["edges"]
        .as_array()
        .expect("edges")
        .iter()
        .filter(|e| e["c0_abs_max"].is_number())
        .fold(None::<&Value>, |best, e| match best {
            Some(b) if b["c0_abs_max"].as_f64() > e["c0_abs_max"].as_f64() => Some(b),
            _ => Some(e),
        })
}

/// The page's answer (`measures` of `/api/view`, the PNG's bytes) against the CLI's.
pub fn assert_page_equals_cli(measures: &Value, png: &[u8], truth: &Truth) {
    assert!(
        png == truth.png.as_slice(),
        "the page's image ({} bytes) differs from `shadelab render`'s ({} bytes)",
        png.len(),
        truth.png.len()
    );
    for (key, cli) in &truth.reports {
        match cli {
            Ok(cli) => assert_summary(key, &measures[*key], cli, &["input"]),
            // The same refusal: the page shows the analyzer's error the CLI prints.
            Err(stderr) => {
                let shown = measures[*key]["error"].as_str().unwrap_or_else(|| {
                    panic!(
                        "{key}: the CLI failed ({stderr}) but the page has {}",
                        measures[*key]
                    )
                });
                assert!(
                    stderr.contains(shown),
                    "{key}: page {shown:?}, CLI {stderr:?}"
                );
            }
        }
    }
    let Some((_, Ok(mb))) = truth.reports.iter().find(|r| r.0 == "mach_bands") else {
        return;
    };
    let worst = worst_edge(mb);
    assert_eq!(
        own(&measures["mach_bands"]["worst_edge"]),
        own(worst.unwrap_or(&Value::Null)),
        "the worst edge"
    );
    if worst.is_some() {
        let named = &measures["mach_bands"]["worst_edge"]["vertices_in_file"][0];
        assert!(
            named["v"].is_u64(),
            "the worst edge names the file's records: {named}"
        );
    }
    let profile = &measures["profile"];
    if profile["line"] == mb["profile"]["line"] && profile["axis"] == mb["profile"]["axis"] {
        for k in ["actual", "perceived", "edges"] {
            assert_eq!(profile[k], mb["profile"][k], "profile.{k}");
        }
    }
}

/// Standard base64 decoding (the page's image travels as a data URL).
pub fn unbase64(s: &str) -> Vec<u8> {
    let val = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => (c - b'A') as u32,
            b'a'..=b'z' => (c - b'a' + 26) as u32,
            b'0'..=b'9' => (c - b'0' + 52) as u32,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        }
    };
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    for chunk in s.as_bytes().chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let mut n = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            n |= if c == b'=' { 0 } else { val(c) } << (18 - 6 * i);
        }
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..3 - pad]);
    }
    out
}
