//! Outputs that never destroy and the shared CLI convention, as a user's commands: symlinks
//! written through, FIFOs streamed, two outputs on one file refused before any work, `-` for
//! standard output, a closed pipe ending quietly, a frame too large for the process's memory
//! limit refused, inputs from standard input and FIFOs, batch lint / mesh-info with shards,
//! JSON lines, exit statuses, `-q` and colour. Every FIFO and link is created by the test in its
//! own temporary folder; no test writes to a real device.

#[macro_use]
mod support;

use std::io::{Read, Write};
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

cli_basics!("cli_outputs");

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";

/// A fresh, empty folder for one test.
fn fresh(name: &str) -> PathBuf {
    let d = temp_dir(name);
    std::fs::remove_dir_all(&d).unwrap();
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scene() -> PathBuf {
    fixture("scenes/phong-sphere.toml")
}

fn mkfifo(p: &Path) {
    let st = Command::new("mkfifo")
        .arg(p)
        .status()
        .expect("running mkfifo");
    assert!(st.success(), "mkfifo {}", p.display());
}

fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn small(extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = ["render", s(&scene()), "--width", "40", "--height", "30"]
        .map(String::from)
        .to_vec();
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn run(args: &[String]) -> std::process::Output {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    shadelab(&a)
}

#[test]
fn cli_outputs_a_symlink_is_written_through_and_stays_a_link() {
    let d = fresh("symlink");
    std::fs::write(d.join("real.png"), "old").unwrap();
    std::fs::set_permissions(d.join("real.png"), std::fs::Permissions::from_mode(0o640)).unwrap();
    std::os::unix::fs::symlink("real.png", d.join("link.png")).unwrap();
    let o = run(&small(&["-o", s(&d.join("link.png"))]));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let meta = std::fs::symlink_metadata(d.join("link.png")).unwrap();
    assert!(
        meta.file_type().is_symlink(),
        "the link was replaced by a file"
    );
    let bytes = std::fs::read(d.join("real.png")).unwrap();
    assert!(bytes.starts_with(PNG_MAGIC), "the target is not the PNG");
    let mode = std::fs::metadata(d.join("real.png"))
        .unwrap()
        .permissions()
        .mode()
        & 0o777;
    assert_eq!(mode, 0o640, "the replaced file keeps its permissions");
    assert_eq!(names(&d), ["link.png", "real.png"], "no temporary left");
}

#[test]
fn cli_outputs_a_replaced_file_keeps_its_owner_group_and_mode() {
    use std::os::unix::fs::MetadataExt;
    let d = fresh("owner");
    let f = d.join("shared.png");
    std::fs::write(&f, "old").unwrap();
    if std::fs::metadata(&f).unwrap().uid() != 0 {
        eprintln!("skipped: only root can give a file another owner to replace");
        return;
    }
    // Another user's file in a folder this user may write (as a shared render folder).
    let (uid, gid) = (4242, 4343);
    std::os::unix::fs::chown(&f, Some(uid), Some(gid)).unwrap();
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o640)).unwrap();
    let o = run(&small(&["-o", s(&f)]));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let meta = std::fs::metadata(&f).unwrap();
    assert_eq!(
        (meta.uid(), meta.gid()),
        (uid, gid),
        "the owner and group stay"
    );
    assert_eq!(meta.permissions().mode() & 0o7777, 0o640, "the mode stays");
    assert!(
        std::fs::read(&f).unwrap().starts_with(PNG_MAGIC),
        "the new image"
    );
    assert_eq!(names(&d), ["shared.png"], "no temporary left");
}

#[test]
fn cli_outputs_a_fifo_is_streamed_and_stays_a_fifo() {
    let d = fresh("fifo");
    let fifo = d.join("out.png");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            std::fs::File::open(&fifo)
                .unwrap()
                .read_to_end(&mut bytes)
                .unwrap();
            bytes
        })
    };
    let o = run(&small(&["-o", s(&fifo)]));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let got = reader.join().unwrap();
    assert!(
        got.starts_with(PNG_MAGIC),
        "the reader got {} bytes",
        got.len()
    );
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(names(&d), ["out.png"]);
}

#[test]
fn cli_outputs_a_fifo_whose_reader_leaves_is_a_reported_error() {
    let d = fresh("fifo-closed");
    let fifo = d.join("out.exr");
    mkfifo(&fifo);
    // The reader opens and leaves at once; the EXR (several MB at this size, far beyond a pipe's
    // 64 KiB buffer) cannot be delivered.
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || drop(std::fs::File::open(&fifo).unwrap()))
    };
    let scene = scene();
    let args = [
        "render",
        s(&scene),
        "--width",
        "1024",
        "--height",
        "1024",
        "--exr",
        s(&fifo),
    ];
    let o = shadelab(&args);
    reader.join().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("out.exr") && err.contains("closed"), "{err}");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn cli_outputs_two_outputs_on_one_file_are_refused_before_any_work() {
    let d = fresh("distinct");
    std::fs::write(d.join("kept.png"), "sentinel").unwrap();
    std::os::unix::fs::symlink("kept.png", d.join("alias.png")).unwrap();
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    for (extra, flags) in [
        (
            vec!["-o", &p("x.png"), "--exr", &p("x.png")],
            ["-o", "--exr"],
        ),
        (
            vec!["-o", &p("kept.png"), "--stats-json", &p("alias.png")],
            ["-o", "--stats-json"],
        ),
        (
            vec!["--aux", &p("aux"), "-o", &p("aux/prim_id.png")],
            ["-o", "--aux"],
        ),
        (vec!["-o", "-", "--stats-json", "-"], ["-o", "--stats-json"]),
    ] {
        let extra: Vec<&str> = extra.iter().map(|s| s.as_ref()).collect();
        let o = run(&small(&extra));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        for f in flags {
            assert!(err.contains(f), "{extra:?}: expected {f} in {err}");
        }
        assert!(
            !err.contains("rendered"),
            "{extra:?}: it rendered first: {err}"
        );
        assert!(o.stdout.is_empty(), "{extra:?}: wrote to stdout");
        assert_eq!(names(&d), ["alias.png", "kept.png"], "{extra:?}");
        assert_eq!(std::fs::read(d.join("kept.png")).unwrap(), b"sentinel");
    }
}

#[test]
fn cli_outputs_dash_is_standard_output() {
    let d = fresh("stdout");
    let stats = d.join("stats.json");
    let o = run(&small(&["-o", "-", "--json", s(&stats)]));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(o.stdout.starts_with(PNG_MAGIC));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    assert_eq!(v["width"], 40);
    // JSON on standard output: one pretty object, and no file named '-'.
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["render", s(&scene()), "--width", "40", "--height", "30"])
        .args(["--stats-json", "-"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["height"], 30);
    assert!(!d.join("-").exists(), "a file named '-' was created");
    // The same for an analyzer, whose text summary then goes to standard error.
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["analyze", "highlights", "uv-sphere-16x8", "--json", "-"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.is_object());
    assert!(!o.stderr.is_empty(), "the text summary went nowhere");
    assert!(!d.join("-").exists());
}

#[test]
fn cli_outputs_a_closed_pipe_ends_quietly_with_status_0() {
    // Thousands of diagnostics (far more than a pipe holds) into a pipe whose reader is closed
    // before the command writes anything.
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args([
            "lint",
            s(&fixture("meshes/bunny.obj")),
            "--max-listed",
            "100000",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked") && !err.contains("error"), "{err}");
}

#[test]
fn cli_outputs_a_frame_too_large_for_the_memory_limit_is_an_error() {
    if !have_prlimit() {
        return;
    }
    let d = fresh("rlimit");
    let out = d.join("big.png");
    // 20000 × 20000 pixels need ~11.6 GB of frame buffers; the address space is capped at 2 GiB.
    let o = Command::new("prlimit")
        .arg(format!("--as={}", 2u64 << 30))
        .arg(env!("CARGO_BIN_EXE_shadelab"))
        .args([
            "render",
            s(&scene()),
            "--width",
            "20000",
            "--height",
            "20000",
        ])
        .args(["--max-pixels", "400000000", "-o", s(&out)])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("cannot be allocated") && err.contains("20000"),
        "{err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("memory allocation of"),
        "{err}"
    );
    assert!(names(&d).is_empty());
}

/// Whether `prlimit` (util-linux) can cap the address space here.
fn have_prlimit() -> bool {
    let ok = Command::new("prlimit").arg("--version").output().is_ok();
    if !ok {
        eprintln!("skipped: prlimit (util-linux) is not installed");
    }
    ok
}

#[test]
fn cli_outputs_a_png_is_encoded_from_the_frame_as_it_goes_under_any_memory_limit() {
    if !have_prlimit() {
        return;
    }
    let d = fresh("rlimit-png");
    // 5000 × 5000 pixels, sRGB-encoded: ~400 MB of frame buffers. The address-space caps step
    // across the size where the frame fits (measured: refused up to 380 MiB, rendered from
    // 420 MiB). Whatever the cap, the command either refuses with a message before writing or
    // writes the whole PNG: the encoder quantises and compresses row by row, so once the frame is
    // rendered nothing the size of the image is allocated (an 8-bit copy of the frame, 75 MB,
    // made the command fail after rendering at 420 and 460 MiB, and the PNG encoder's own
    // buffer of the compressed image could abort the process).
    let (mut refused, mut written) = (0, 0);
    for cap_mib in (300u64..=500).step_by(40) {
        let out = d.join(format!("big-{cap_mib}.png"));
        let o = Command::new("prlimit")
            .arg(format!("--as={}", cap_mib << 20))
            .arg(env!("CARGO_BIN_EXE_shadelab"))
            .args(["render", s(&scene()), "--width", "5000", "--height", "5000"])
            .args(["--max-pixels", "400000000", "--srgb", "-o", s(&out)])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !err.contains("panicked") && !err.contains("memory allocation of"),
            "{cap_mib} MiB: {err}"
        );
        if o.status.success() {
            let png = std::fs::read(&out).unwrap();
            assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "a PNG file");
            assert_eq!(
                &png[16..24],
                &[0, 0, 0x13, 0x88, 0, 0, 0x13, 0x88],
                "5000 × 5000"
            );
            assert!(png.ends_with(b"IEND\xae\x42\x60\x82"), "complete");
            written += 1;
        } else {
            // Refused before rendering: only the frame itself may not fit.
            assert_eq!(o.status.code(), Some(2), "{cap_mib} MiB: {err}");
            assert!(
                err.contains("bytes of frame buffers, which cannot be allocated"),
                "{cap_mib} MiB: {err}"
            );
            assert!(!out.exists(), "nothing written at {cap_mib} MiB");
            refused += 1;
        }
    }
    assert!(refused > 0 && written > 0, "the caps span the frame's size");
}

#[test]
fn cli_outputs_an_exr_is_encoded_from_the_frame_without_a_copy() {
    if !have_prlimit() {
        return;
    }
    let d = fresh("rlimit-exr");
    let out = d.join("big.exr");
    // 3000 × 3000 pixels: 144 MB of frame buffers under a 240 MiB cap. The EXR encoder reads the
    // frame as it goes; the RGBA copy it was given before (another 144 MB) made the process
    // abort under this cap (measured from 200 MiB to 280 MiB).
    let o = Command::new("prlimit")
        .arg(format!("--as={}", 240u64 << 20))
        .arg(env!("CARGO_BIN_EXE_shadelab"))
        .args(["render", s(&scene()), "--width", "3000", "--height", "3000"])
        .args(["--max-pixels", "400000000", "--exr", s(&out)])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]), "an EXR file");
    assert_eq!(names(&d), ["big.exr"]);
}

#[test]
fn cli_outputs_inputs_from_standard_input_and_a_fifo() {
    let cube = std::fs::read(fixture("meshes/cube.obj")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["mesh-info", "-", "--json", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(&cube).unwrap();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["faces"], 6);

    let d = fresh("fifo-in");
    let fifo = d.join("cube.obj");
    mkfifo(&fifo);
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::write(&fifo, cube).unwrap())
    };
    let o = shadelab(&["mesh-info", s(&fifo), "--json", "-"]);
    writer.join().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["vertices"], 8);
}

#[test]
fn cli_outputs_a_character_device_input_is_refused_before_reading() {
    let o = shadelab(&["lint", "/dev/zero"]);
    let out = text(&o);
    let status = o.status.code();
    assert_ne!(status, Some(0), "{out}");
    assert!(out.contains("is a device, not a file"), "{out}");
    // Before reading, not after: with the address space capped far below the 1 GiB input limit,
    // a reader that took the zeros first would run out of memory instead of naming the device.
    if have_prlimit() {
        let o = Command::new("prlimit")
            .arg(format!("--as={}", 256u64 << 20))
            .arg(env!("CARGO_BIN_EXE_shadelab"))
            .args(["lint", "/dev/zero"])
            .output()
            .unwrap();
        let out = text(&o);
        assert_eq!(o.status.code(), status, "{out}");
        assert!(out.contains("is a device, not a file"), "{out}");
        assert!(!out.contains("memory allocation of"), "{out}");
    }
}

/// A folder of meshes: two clean ones in a subfolder, one with a T-junction, one broken.
fn library(name: &str) -> PathBuf {
    let d = fresh(name);
    std::fs::create_dir_all(d.join("props/small")).unwrap();
    std::fs::copy(fixture("meshes/cube.obj"), d.join("props/cube.obj")).unwrap();
    std::fs::copy(
        fixture("meshes/icosphere-3.obj"),
        d.join("props/small/ico.obj"),
    )
    .unwrap();
    std::fs::copy(fixture("meshes/t-junction-patch.obj"), d.join("patch.obj")).unwrap();
    std::fs::write(d.join("notes.txt"), "not a mesh").unwrap();
    d
}

fn json_lines(stdout: &[u8]) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

#[test]
fn cli_outputs_lint_a_library_as_json_lines_in_sorted_order() {
    let d = library("lint-lib");
    let o = shadelab(&["lint", s(&d), "--json", "-", "--threads", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v = json_lines(&o.stdout);
    let files: Vec<&str> = v.iter().map(|x| x["file"].as_str().unwrap()).collect();
    assert_eq!(files.len(), 3, "{files:?}");
    let mut sorted = files.clone();
    sorted.sort();
    assert_eq!(files, sorted);
    assert!(files[0].ends_with("patch.obj"));
    assert_eq!(v[0]["warnings"], 1);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("summary: 3 meshes"), "{err}");
    // -q drops the summary; the JSON is unchanged, whatever the thread count.
    let q = shadelab(&["lint", s(&d), "--json", "-", "-q", "--threads", "1"]);
    assert!(
        q.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&q.stderr)
    );
    assert_eq!(q.stdout, o.stdout);
    // The worst severity decides: --deny warning makes the T-junction a finding (1); an
    // unreadable file is an error (2).
    let o = shadelab(&["lint", s(&d), "--deny", "warning", "-q"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    std::fs::write(d.join("broken.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    let o = shadelab(&["lint", s(&d), "-q"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let o = shadelab(&["lint", s(&d), s(&d.join("missing.obj")), "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("summary: 5 meshes"), "{}", text(&o));
}

#[test]
fn cli_outputs_shards_split_the_library_without_overlap() {
    let d = library("shards");
    let all: Vec<String> = json_lines(&shadelab(&["mesh-info", s(&d), "--json", "-"]).stdout)
        .iter()
        .map(|v| v["file"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(all.len(), 3);
    let mut union = Vec::new();
    for i in 1..=2 {
        let shard = format!("{i}/2");
        let o = shadelab(&["mesh-info", s(&d), "--json", "-", "--shard", &shard]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        let part: Vec<String> = json_lines(&o.stdout)
            .iter()
            .map(|v| v["file"].as_str().unwrap().to_string())
            .collect();
        assert!(!part.is_empty() && part.len() <= 2, "{shard}: {part:?}");
        union.extend(part);
    }
    union.sort();
    assert_eq!(union, all);
    let o = shadelab(&["lint", s(&d), "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("--shard"), "{}", text(&o));
}

#[test]
fn cli_outputs_mesh_info_json_to_a_file_holds_one_line_per_mesh() {
    let d = library("info-file");
    let out = d.join("out/info.jsonl");
    let o = shadelab(&["mesh-info", s(&d), "--json", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v = json_lines(&std::fs::read(&out).unwrap());
    assert_eq!(v.len(), 3);
    // Text still goes to standard output when the JSON goes to a file.
    assert!(String::from_utf8_lossy(&o.stdout).contains("vertices"));
}

#[test]
fn cli_outputs_enumerated_flags_list_their_choices() {
    for (args, choices) in [
        (
            vec!["render", "--help"],
            vec!["flat", "gouraud", "phong", "affine"],
        ),
        (vec!["lint", "--help"], vec!["error", "warning", "note"]),
        (
            vec!["normals", "--help"],
            vec!["uniform", "area", "angle", "max"],
        ),
        (
            vec!["analyze", "highlights", "--help"],
            vec!["specular", "total", "edge-midpoint"],
        ),
    ] {
        let o = shadelab(&args);
        let out = String::from_utf8_lossy(&o.stdout);
        for c in choices {
            assert!(out.contains(c), "{args:?}: {c} not listed in {out}");
        }
    }
    let o = shadelab(&["lint", s(&fixture("meshes/cube.obj")), "--deny", "fatal"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("possible values"), "{}", text(&o));
}

#[test]
fn cli_outputs_lint_colour_follows_the_flag_and_no_color() {
    let p = fixture("meshes/t-junction-patch.obj");
    let coloured = shadelab(&["lint", s(&p), "--color", "always"]);
    assert!(
        String::from_utf8_lossy(&coloured.stdout).contains("\x1b[1;33mwarning"),
        "{}",
        text(&coloured)
    );
    // Not a terminal: auto means none; never means none.
    for args in [vec!["lint", s(&p)], vec!["lint", s(&p), "--color", "never"]] {
        let o = shadelab(&args);
        assert!(!o.stdout.contains(&0x1b), "{args:?}");
    }
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["lint", s(&p)])
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    assert!(!o.stdout.contains(&0x1b));
}
