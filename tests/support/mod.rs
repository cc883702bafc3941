//! Helpers shared by the end-to-end tests of the CLI (`analyze_cli_helpers!` for `shadelab
//! analyze NAME`, `cli_basics!` for the other subcommands).

/// Defines, in the calling test file, `shadelab(args)` (run the binary from the package root),
/// `tmp(name)` (a path in this test's own temporary folder), `json_of(args, name)` (run
/// `shadelab analyze NAME ARGS --json FILE`, assert success, parse the JSON) and
/// `refused(args, expect)` (the command fails without panicking and stderr names every `expect`).
// Each test crate uses one of the two macros.
#[allow(unused_macros)]
macro_rules! analyze_cli_helpers {
    ($name:literal, $dir:literal) => {
        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn shadelab(args: &[&str]) -> std::process::Output {
            std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
                .args(args)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .output()
                .expect("running shadelab")
        }

        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn tmp(name: &str) -> std::path::PathBuf {
            let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join($dir);
            std::fs::create_dir_all(&d).unwrap();
            d.join(name)
        }

        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn json_of(args: &[&str], name: &str) -> serde_json::Value {
            let out = tmp(name);
            let mut all = vec!["analyze", $name];
            all.extend_from_slice(args);
            all.extend_from_slice(&["--json", out.to_str().unwrap()]);
            let o = shadelab(&all);
            assert!(
                o.status.success(),
                "{all:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap()
        }

        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn refused(args: &[&str], expect: &[&str]) {
            let mut all = vec!["analyze", $name];
            all.extend_from_slice(args);
            let o = shadelab(&all);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{all:?} succeeded");
            assert!(!err.contains("panicked"), "{all:?} panicked: {err}");
            for e in expect {
                assert!(err.contains(e), "{all:?}: expected {e:?} in: {err}");
            }
        }
    };
}

/// Defines, in the calling test file, `shadelab(args)` (run the binary), `temp_dir(name)` (a
/// fresh-or-existing folder under this test's own temporary folder `$dir`), `fixture(rel)` (a
/// path under `fixtures/`), `s(path)` (as `&str`) and `text(output)` (stdout then stderr).
// Each test crate uses one of the two macros.
#[allow(unused_macros)]
macro_rules! cli_basics {
    ($dir:literal) => {
        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn shadelab(args: &[&str]) -> std::process::Output {
            std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
                .args(args)
                .output()
                .expect("running shadelab")
        }

        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn temp_dir(name: &str) -> std::path::PathBuf {
            let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
                .join($dir)
                .join(name);
            std::fs::create_dir_all(&d).unwrap();
            d
        }

        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn fixture(rel: &str) -> std::path::PathBuf {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("fixtures")
                .join(rel)
        }

        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn s(p: &std::path::Path) -> &str {
            p.to_str().unwrap()
        }

        // Not every test file uses every helper.
        #[allow(dead_code)]
        fn text(o: &std::process::Output) -> String {
            format!(
                "{}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            )
        }
    };
}

/// The small scene of the render and bad-input tests (32×24, one point light, one plastic
/// material, a root node drawing `ball`) as a string literal, with `$mesh` spliced in as the
/// ball's mesh path; `"{}"` gives a format string for a path known only at run time.
// Not every test crate uses it.
#[allow(unused_macros)]
macro_rules! small_scene {
    ($mesh:literal) => {
        concat!(
            r#"[image]
width = 32
height = 24

[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy_deg = 40.0

[[lights]]
type = "point"
position = [3.0, 4.0, 5.0]
intensity = 1.0
attenuation = [1.0, 0.0, 0.0]

[materials.plastic]
kd = 0.8
n = 40.0

[[nodes]]
name = "root"
children = ["ball"]

[[nodes]]
name = "ball"
mesh = ""#,
            $mesh,
            r#""
material = "plastic"
"#
        )
    };
}
