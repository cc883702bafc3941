//! `shadelab report` end to end: byte-identical output for any thread count, an interrupted run
//! that leaves the previous report intact, and bad inputs that fail with a clear message before
//! any work.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

fn shadelab() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shadelab-cli-report-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn report(out: &Path, extra: &[&str]) -> Output {
    shadelab()
        .arg("report")
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "report failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every file under `dir` (relative path → bytes).
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn err_text(o: &Output) -> String {
    assert!(!o.status.success(), "expected a failure");
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!e.contains("panicked"), "{e}");
    e
}

#[test]
fn cli_report_is_byte_identical_for_one_and_two_threads() {
    let root = scratch("threads");
    let (a, b) = (root.join("t1/report"), root.join("t2/report"));
    ok(&report(&a, &["--quick", "--threads", "1"]));
    ok(&report(&b, &["--quick", "--threads", "2"]));
    let (ta, tb) = (tree(&a), tree(&b));
    assert_eq!(
        ta.keys().collect::<Vec<_>>(),
        tb.keys().collect::<Vec<_>>(),
        "same files"
    );
    assert!(ta.contains_key("metrics.json") && ta.contains_key("index.html"));
    assert!(ta.contains_key("report.md"));
    for (name, bytes) in &ta {
        assert!(
            bytes == &tb[name],
            "{name} differs between --threads 1 and 2"
        );
    }
    let metrics = String::from_utf8(ta["metrics.json"].clone()).unwrap();
    let v: serde_json::Value = serde_json::from_str(&metrics).unwrap();
    assert!(v["version"].is_string() && v["inputs"].as_array().is_some_and(|a| !a.is_empty()));
    for input in v["inputs"].as_array().unwrap() {
        assert_eq!(input["sha256"].as_str().unwrap().len(), 64, "{input}");
    }
    // No absolute path of this machine reaches the report.
    let root_s = root.to_string_lossy().into_owned();
    for (name, bytes) in &ta {
        if name.ends_with(".json") || name.ends_with(".html") || name.ends_with(".md") {
            let text = String::from_utf8_lossy(bytes);
            assert!(
                !text.contains(&root_s),
                "{name} holds the absolute path {root_s}"
            );
        }
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn cli_report_killed_mid_run_leaves_the_previous_report_intact() {
    let root = scratch("kill");
    let out = root.join("latest");
    ok(&report(&out, &["--quick", "--threads", "1"]));
    let before = tree(&out);
    // A full report takes seconds: kill it once it has started writing its temporary folder.
    let mut child = shadelab()
        .args(["report", "--threads", "1", "--out"])
        .arg(&out)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let partial = root.join(format!(".latest.partial-{}", child.id()));
    let mut started = false;
    for _ in 0..6000 {
        if std::fs::read_dir(&partial).is_ok_and(|mut d| d.next().is_some()) {
            started = true;
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        started,
        "the full report never started writing {}",
        partial.display()
    );
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(
        !status.success(),
        "the report was killed before it finished"
    );
    assert_eq!(tree(&out), before, "the previous report changed");
    assert!(
        partial.exists(),
        "the killed run leaves only its temporary folder behind"
    );
    // The next run removes the leftover and replaces the report.
    ok(&report(&out, &["--quick", "--threads", "1"]));
    assert!(
        !partial.exists(),
        "the leftover temporary folder was removed"
    );
    let names: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["latest".to_string()], "only the report remains");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn cli_report_bad_inputs_fail_before_any_work() {
    let root = scratch("bad");
    let out = root.join("r");
    let e = err_text(&report(&out, &["--quick", "--mesh", "no/such/mesh.obj"]));
    assert!(e.contains("no/such/mesh.obj"), "{e}");
    let bad = root.join("broken.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let e = err_text(&report(&out, &["--quick", "--mesh", bad.to_str().unwrap()]));
    assert!(e.contains("broken.obj"), "{e}");
    let e = err_text(&report(&out, &["--quick", "--threads", "0"]));
    assert!(e.contains("--threads"), "{e}");
    assert!(!out.exists(), "nothing was written for bad inputs");
    // A folder of the user's is never replaced.
    let mine = root.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep").unwrap();
    let e = err_text(&report(&mine, &["--quick"]));
    assert!(e.contains("not a shadelab report"), "{e}");
    assert_eq!(
        std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
        "keep"
    );
    std::fs::remove_dir_all(&root).unwrap();
}
