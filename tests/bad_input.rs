//! Every class of bad input through the built binary, as a table: what was tried, and
//! the first line of the error the user sees. Each rejected case must exit non-zero (not by a
//! signal), print no "panicked", name the file and the key, line or flag in its first error line,
//! and leave every file in its folder as it was (inputs and the pre-existing outputs, which hold a
//! sentinel) with no new or temporary file. Cases the program handles (a 10 000-deep chain, a
//! million instances, `--force`) must succeed and write their output.
//!
//! Run with `--nocapture` to print the table (`cargo test --test bad_input -- --nocapture`).

#[macro_use]
mod support;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const SENTINEL: &[u8] = b"an existing output that a failed run must not touch";

/// An octahedron, the scenes' mesh.
const MESH_OBJ: &str = "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n\
f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";

const SCENE: &str = small_scene!("mesh.obj");

/// The scene with one substitution (which must apply).
fn scene_with(from: &str, to: &str) -> String {
    assert!(SCENE.contains(from), "the scene lacks {from:?}");
    SCENE.replacen(from, to, 1)
}

#[derive(Clone)]
enum Content {
    Text(String),
    Bytes(Vec<u8>),
    Folder,
    /// A sparse file of this many bytes (no disk space used).
    Sparse(u64),
}

#[derive(Clone, Copy, PartialEq)]
enum Expect {
    /// Non-zero exit; the first error line contains every needle.
    Reject(&'static [&'static str]),
    /// Success; the file named is written (and not the sentinel).
    Handled(&'static str),
}

struct Case {
    class: &'static str,
    tried: String,
    files: Vec<(&'static str, Content)>,
    args: Vec<String>,
    env: Vec<(&'static str, String)>,
    expect: Expect,
}

/// `shadelab render scene.toml -o out.png --exr out.exr --stats-json stats.json EXTRA…`, with
/// the three outputs pre-existing (sentinel).
fn render_args(extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "render",
        "scene.toml",
        "-o",
        "out.png",
        "--exr",
        "out.exr",
        "--stats-json",
        "stats.json",
    ]
    .map(String::from)
    .to_vec();
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// `shadelab render scene.toml EXTRA…` (the sentinel outputs exist but are not named).
fn render_only(extra: &[&str]) -> Vec<String> {
    let mut a = vec!["render".to_string(), "scene.toml".to_string()];
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn text(s: &str) -> Content {
    Content::Text(s.to_string())
}

/// A render case: `scene` as scene.toml, `mesh` as mesh.obj.
fn render_case(
    class: &'static str,
    tried: &str,
    scene: Content,
    mesh: Content,
    extra: &[&str],
    expect: Expect,
) -> Case {
    Case {
        class,
        tried: tried.to_string(),
        files: vec![("scene.toml", scene), ("mesh.obj", mesh)],
        args: render_args(extra),
        env: vec![],
        expect,
    }
}

/// A render case that names its own outputs.
fn output_case(class: &'static str, tried: &str, args: &[&str], expect: Expect) -> Case {
    Case {
        args: render_only(args),
        ..render_case(class, tried, text(SCENE), text(MESH_OBJ), &[], expect)
    }
}

/// A case whose only change is to the scene text.
fn scene_case(
    class: &'static str,
    tried: &str,
    scene: String,
    needles: &'static [&'static str],
) -> Case {
    render_case(
        class,
        tried,
        Content::Text(scene),
        text(MESH_OBJ),
        &[],
        Expect::Reject(needles),
    )
}

/// A case whose only change is to the mesh, tried through `render` and through `normals`.
fn obj_cases(
    class: &'static str,
    tried: &str,
    obj: &str,
    needles: &'static [&'static str],
) -> Vec<Case> {
    let mut render_needles = vec!["scene.toml", "nodes[1]"];
    render_needles.extend_from_slice(needles);
    vec![
        render_case(
            class,
            &format!("{tried} (render)"),
            text(SCENE),
            text(obj),
            &[],
            Expect::Reject(Box::leak(render_needles.into_boxed_slice())),
        ),
        Case {
            class,
            tried: format!("{tried} (normals)"),
            files: vec![
                ("mesh.obj", text(obj)),
                ("out.obj", Content::Bytes(SENTINEL.to_vec())),
            ],
            args: [
                "normals",
                "mesh.obj",
                "--weighting",
                "area",
                "-o",
                "out.obj",
            ]
            .map(String::from)
            .to_vec(),
            env: vec![],
            expect: Expect::Reject(needles),
        },
    ]
}

/// A chain of `depth` groups above the mesh.
fn chain(depth: usize) -> String {
    let mut s = SCENE.split("[[nodes]]").next().unwrap().to_string();
    for i in 0..depth {
        s += &format!(
            "[[nodes]]\nname = \"g{i}\"\nchildren = [\"g{}\"]\n\n",
            i + 1
        );
    }
    s += &format!(
        "[[nodes]]\nname = \"g{depth}\"\nmesh = \"mesh.obj\"\nmaterial = \"plastic\"\nscale = 0.3\n"
    );
    s
}

/// 6 levels of 10 groups, each with the next level's 10 as children: 10^6 instances.
fn million() -> String {
    let mut s = SCENE.split("[[nodes]]").next().unwrap().to_string();
    let level = |l: usize| {
        (0..10)
            .map(|j| format!("\"l{l}_{j}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    s += &format!("[[nodes]]\nname = \"root\"\nchildren = [{}]\n\n", level(1));
    for l in 1..6 {
        for j in 0..10 {
            s += &format!(
                "[[nodes]]\nname = \"l{l}_{j}\"\nchildren = [{}]\ntranslate = [{}, 0.0, 0.0]\n\n",
                level(l + 1),
                (j as f64 - 4.5) * 0.02
            );
        }
    }
    for j in 0..10 {
        s += &format!(
            "[[nodes]]\nname = \"l6_{j}\"\nmesh = \"tri.obj\"\nmaterial = \"plastic\"\nscale = 0.01\ntranslate = [0.0, {}, 0.0]\n\n",
            (j as f64 - 4.5) * 0.05
        );
    }
    s
}

fn cases() -> Vec<Case> {
    use Expect::{Handled, Reject};
    let mut c = vec![
        // Missing and unreadable files.
        Case {
            class: "missing file",
            tried: "scene file does not exist".into(),
            files: vec![],
            args: render_args(&[]),
            env: vec![],
            expect: Reject(&["scene.toml", "cannot read the file", "No such file"]),
        },
        render_case(
            "missing file",
            "mesh file does not exist",
            text(&scene_with("mesh.obj", "nothing.obj")),
            text(MESH_OBJ),
            &[],
            Reject(&["scene.toml", "nodes[1]", "nothing.obj", "No such file"]),
        ),
        render_case(
            "unreadable / dir-as-file",
            "scene path is a folder",
            Content::Folder,
            text(MESH_OBJ),
            &[],
            Reject(&["scene.toml", "is a folder"]),
        ),
        render_case(
            "unreadable / dir-as-file",
            "mesh path is a folder",
            text(SCENE),
            Content::Folder,
            &[],
            Reject(&["scene.toml", "nodes[1]", "mesh.obj", "is a folder"]),
        ),
        render_case(
            "unreadable / dir-as-file",
            "scene is not UTF-8",
            Content::Bytes(b"[image]\nwidth = 32\n\xff\xfe\n".to_vec()),
            text(MESH_OBJ),
            &[],
            Reject(&["scene.toml", "line 3", "UTF-8"]),
        ),
        render_case(
            "unreadable / dir-as-file",
            "scene is a 10 GB (sparse) file",
            Content::Sparse(10 << 30),
            text(MESH_OBJ),
            &[],
            Reject(&[
                "scene.toml",
                "10737418240 bytes",
                "SHADELAB_MAX_INPUT_BYTES",
            ]),
        ),
        render_case(
            "unreadable / dir-as-file",
            "mesh is a 10 GB (sparse) file",
            text(SCENE),
            Content::Sparse(10 << 30),
            &[],
            Reject(&[
                "scene.toml",
                "mesh.obj",
                "10737418240 bytes",
                "SHADELAB_MAX_INPUT_BYTES",
            ]),
        ),
        Case {
            class: "unreadable / dir-as-file",
            tried: "scene is /dev/zero (endless, size unknown)".into(),
            files: vec![],
            args: ["render", "/dev/zero", "-o", "out.png"]
                .map(String::from)
                .to_vec(),
            env: vec![],
            expect: Reject(&["/dev/zero", "is a device, not a file"]),
        },
        Case {
            class: "unreadable / dir-as-file",
            tried: "mesh is /dev/urandom (refused before reading)".into(),
            files: vec![("scene.toml", text(&scene_with("mesh.obj", "/dev/urandom")))],
            args: render_args(&[]),
            env: vec![],
            expect: Reject(&["/dev/urandom", "is a device, not a file"]),
        },
        Case {
            class: "unreadable / dir-as-file",
            tried: "scene over a lowered input limit (SHADELAB_MAX_INPUT_BYTES=100)".into(),
            files: vec![("scene.toml", text(SCENE)), ("mesh.obj", text(MESH_OBJ))],
            args: render_args(&[]),
            env: vec![("SHADELAB_MAX_INPUT_BYTES", "100".into())],
            expect: Reject(&["scene.toml", "over the limit of 100 bytes"]),
        },
        // A projective transform is not silently taken as affine.
        scene_case(
            "scene value",
            "a `matrix` whose bottom row is not 0 0 0 1",
            scene_with(
                "material = \"plastic\"\n",
                "material = \"plastic\"\nmatrix = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], \
                 [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.5, 1.0]]\n",
            ),
            &["scene.toml", "matrix", "bottom row"],
        ),
        // TOML.
        scene_case(
            "malformed TOML",
            "`fovy_deg = = 40.0`",
            scene_with("fovy_deg = 40.0", "fovy_deg = = 40.0"),
            &["scene.toml", "line 9"],
        ),
        scene_case(
            "malformed TOML",
            "unterminated string",
            scene_with("name = \"ball\"", "name = \"ball"),
            &["scene.toml", "line 26"],
        ),
        scene_case(
            "malformed TOML",
            "array nested 100 000 deep",
            format!(
                "{SCENE}\nx = {}{}\n",
                "[".repeat(100_000),
                "]".repeat(100_000)
            ),
            &["scene.toml", "line 30", "recursion"],
        ),
        scene_case(
            "unknown key",
            "`fov = 3` in [camera]",
            scene_with("fovy_deg = 40.0", "fovy_deg = 40.0\nfov = 3"),
            &["scene.toml", "line 10", "fov"],
        ),
        scene_case(
            "unknown key",
            "`[extra]` section",
            format!("{SCENE}\n[extra]\na = 1\n"),
            &["scene.toml", "line 30", "extra"],
        ),
        scene_case(
            "wrong type",
            "`width = \"32\"`",
            scene_with("width = 32", "width = \"32\""),
            &["scene.toml", "line 2", "width"],
        ),
        scene_case(
            "wrong type",
            "`eye = 4.0` (scalar for a vector)",
            scene_with("eye = [0.0, 0.0, 4.0]", "eye = 4.0"),
            &["scene.toml", "line 6", "eye"],
        ),
        scene_case(
            "wrong type",
            "`children = \"ball\"`",
            scene_with("children = [\"ball\"]", "children = \"ball\""),
            &["scene.toml", "line 23", "children"],
        ),
        scene_case(
            "nan/inf numbers",
            "`eye = [nan, 0, 4]`",
            scene_with("eye = [0.0, 0.0, 4.0]", "eye = [nan, 0.0, 4.0]"),
            &["scene.toml", "camera.eye", "finite"],
        ),
        scene_case(
            "nan/inf numbers",
            "light `intensity = inf`",
            scene_with("intensity = 1.0", "intensity = inf"),
            &["scene.toml", "lights[0].intensity", "finite"],
        ),
        scene_case(
            "nan/inf numbers",
            "`kd = 1e39` (overflows f32)",
            scene_with("kd = 0.8", "kd = 1e39"),
            &["scene.toml", "materials.plastic.kd", "finite"],
        ),
        scene_case(
            "negative shininess",
            "`n = -1.0`",
            scene_with("n = 40.0", "n = -1.0"),
            &["scene.toml", "materials.plastic.n", "≥ 0"],
        ),
        scene_case(
            "attenuation ≤ 0 at some distance",
            "`attenuation = [1, -2, 0.5]` (zero at d = 1)",
            scene_with(
                "attenuation = [1.0, 0.0, 0.0]",
                "attenuation = [1.0, -2.0, 0.5]",
            ),
            &["scene.toml", "lights[0].attenuation"],
        ),
        scene_case(
            "attenuation ≤ 0 at some distance",
            "`attenuation = [0, 0, 0]`",
            scene_with(
                "attenuation = [1.0, 0.0, 0.0]",
                "attenuation = [0.0, 0.0, 0.0]",
            ),
            &["scene.toml", "lights[0].attenuation"],
        ),
        scene_case(
            "eye = target",
            "`eye = target`",
            scene_with("eye = [0.0, 0.0, 4.0]", "eye = [0.0, 0.0, 0.0]"),
            &["scene.toml", "[camera]", "eye equals target"],
        ),
        scene_case(
            "zero up",
            "`up = [0, 0, 0]`",
            scene_with("up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, 0.0]"),
            &["scene.toml", "[camera]", "up"],
        ),
        scene_case(
            "zero up",
            "`up` parallel to the view direction",
            scene_with("up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, 1.0]"),
            &["scene.toml", "[camera]", "up"],
        ),
        scene_case(
            "cycles",
            "ball → root → ball",
            scene_with(
                "material = \"plastic\"\n",
                "material = \"plastic\"\nchildren = [\"root\"]\n",
            ),
            &["scene.toml", "cycle"],
        ),
        scene_case(
            "cycles",
            "a node that is its own child",
            scene_with("children = [\"ball\"]", "children = [\"ball\", \"root\"]"),
            &["scene.toml", "cycle", "root"],
        ),
        scene_case(
            "dangling mesh/material/child",
            "material `chrome` not defined",
            scene_with("material = \"plastic\"", "material = \"chrome\""),
            &["scene.toml", "nodes[1]", "chrome"],
        ),
        scene_case(
            "dangling mesh/material/child",
            "child `bal` not defined",
            scene_with("children = [\"ball\"]", "children = [\"bal\"]"),
            &["scene.toml", "nodes[0]", "bal"],
        ),
        scene_case(
            "dangling mesh/material/child",
            "mesh without a material",
            scene_with("material = \"plastic\"\n", ""),
            &["scene.toml", "nodes[1]", "material"],
        ),
    ];
    c.extend(obj_cases(
        "OBJ: bad indices",
        "face index 9 of 6 vertices",
        &format!("{MESH_OBJ}f 1 2 9\n"),
        &["mesh.obj:15", "out of range"],
    ));
    c.extend(obj_cases(
        "OBJ: bad indices",
        "face index 0",
        &format!("{MESH_OBJ}f 0 1 2\n"),
        &["mesh.obj:15", "index 0"],
    ));
    c.extend(obj_cases(
        "OBJ: bad indices",
        "relative index -9",
        &format!("{MESH_OBJ}f -1 -2 -9\n"),
        &["mesh.obj:15", "-9"],
    ));
    c.extend(obj_cases(
        "OBJ: bad indices",
        "normal index 99 (tobj would overflow)",
        &format!("{MESH_OBJ}vn 0 0 1\nf 1//99 2//1 3//1\n"),
        &["mesh.obj:16", "normal index 99"],
    ));
    c.extend(obj_cases(
        "OBJ: NaN",
        "`v nan 0 0`",
        &MESH_OBJ.replacen("v 1 0 0", "v nan 0 0", 1),
        &["mesh.obj:1", "finite"],
    ));
    c.extend(obj_cases(
        "OBJ: NaN",
        "`v 0 inf 0`",
        &MESH_OBJ.replacen("v -1 0 0", "v 0 inf 0", 1),
        &["mesh.obj:2", "finite"],
    ));
    c.extend(obj_cases(
        "OBJ: short faces",
        "`f 1 2`",
        &format!("{MESH_OBJ}f 1 2\n"),
        &["mesh.obj:15", "at least 3"],
    ));
    c.extend(obj_cases(
        "OBJ: empty",
        "empty file",
        "",
        &["mesh.obj", "empty"],
    ));
    c.extend(obj_cases(
        "OBJ: empty",
        "vertices but no faces",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\n",
        &["mesh.obj", "no faces"],
    ));
    c.extend(obj_cases(
        "OBJ: empty",
        "binary garbage",
        "\u{1}\u{2}garbage\u{0}\u{7f}",
        &["mesh.obj"],
    ));
    c.extend([
        render_case(
            "image too large",
            "`width = 100000` in the file",
            text(&scene_with("width = 32", "width = 100000")),
            text(MESH_OBJ),
            &[],
            Reject(&["scene.toml", "image.width", "32768"]),
        ),
        render_case(
            "image too large",
            "`--width 100000`",
            text(SCENE),
            text(MESH_OBJ),
            &["--width", "100000"],
            Reject(&["--width 100000", "32768"]),
        ),
        render_case(
            "image too large",
            "`--width 20000 --height 20000` (4·10^8 pixels)",
            text(SCENE),
            text(MESH_OBJ),
            &["--width", "20000", "--height", "20000"],
            Reject(&["scene.toml", "20000×20000", "--max-pixels"]),
        ),
        render_case(
            "image too large",
            "`--width 0`",
            text(SCENE),
            text(MESH_OBJ),
            &["--width", "0"],
            Reject(&["--width 0"]),
        ),
        render_case(
            "10 000-deep chain",
            "chain of 10 000 groups (default limits)",
            text(&chain(10_000)),
            text(MESH_OBJ),
            &[],
            Handled("out.png"),
        ),
        render_case(
            "10 000-deep chain",
            "the chain with `--max-instances 0`",
            text(&chain(10_000)),
            text(MESH_OBJ),
            &["--max-instances", "0"],
            Reject(&["scene.toml", "1 mesh instances", "--max-instances"]),
        ),
        Case {
            class: "1 000 000 instances",
            tried: "6 levels of 10 children (default limits)".into(),
            files: vec![
                ("scene.toml", text(&million())),
                ("tri.obj", text("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")),
            ],
            args: render_args(&[]),
            env: vec![],
            expect: Handled("stats.json"),
        },
        Case {
            class: "1 000 000 instances",
            tried: "the same with `--max-instances 999999`".into(),
            files: vec![
                ("scene.toml", text(&million())),
                ("tri.obj", text("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")),
            ],
            args: render_args(&["--max-instances", "999999"]),
            env: vec![],
            expect: Reject(&["scene.toml", "1000000 mesh instances", "--max-instances"]),
        },
        Case {
            class: "1 000 000 instances",
            tried: "the same with `--max-triangles 999999`".into(),
            files: vec![
                ("scene.toml", text(&million())),
                ("tri.obj", text("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")),
            ],
            args: render_args(&["--max-triangles", "999999"]),
            env: vec![],
            expect: Reject(&["scene.toml", "1000000 triangles", "--max-triangles"]),
        },
        // Outputs over inputs.
        output_case(
            "output over input",
            "`render scene.toml -o scene.toml`",
            &["-o", "scene.toml"],
            Reject(&["refusing to overwrite", "scene.toml", "--force"]),
        ),
        output_case(
            "output over input",
            "`render scene.toml -o mesh.obj`",
            &["-o", "mesh.obj"],
            Reject(&["refusing to overwrite", "mesh.obj", "--force"]),
        ),
        output_case(
            "output over input",
            "`render scene.toml -o out.png --exr ./mesh.obj`",
            &["-o", "out.png", "--exr", "./mesh.obj"],
            Reject(&["refusing to overwrite", "mesh.obj"]),
        ),
        output_case(
            "output over input",
            "`render scene.toml -o out.png --stats-json ../<dir>/scene.toml`",
            &["-o", "out.png", "--stats-json", "SELF/scene.toml"],
            Reject(&["refusing to overwrite", "scene.toml"]),
        ),
        Case {
            class: "output over input",
            tried: "`normals mesh.obj -o mesh.obj`".into(),
            files: vec![("mesh.obj", text(MESH_OBJ))],
            args: [
                "normals",
                "mesh.obj",
                "--weighting",
                "angle",
                "-o",
                "mesh.obj",
            ]
            .map(String::from)
            .to_vec(),
            env: vec![],
            expect: Reject(&["refusing to overwrite", "mesh.obj", "--force"]),
        },
        Case {
            class: "output over input",
            tried: "`normals mesh.obj -o mesh.obj --force`".into(),
            files: vec![("mesh.obj", text(MESH_OBJ))],
            args: [
                "normals",
                "mesh.obj",
                "--weighting",
                "angle",
                "-o",
                "mesh.obj",
                "--force",
            ]
            .map(String::from)
            .to_vec(),
            env: vec![],
            expect: Handled("mesh.obj"),
        },
        output_case(
            "output over input",
            "`-o out.png --exr outdir` where outdir is a folder",
            &["-o", "out.png", "--exr", "outdir"],
            Reject(&["outdir", "folder"]),
        ),
        render_case(
            "bad flags",
            "`--threads 0`",
            text(SCENE),
            text(MESH_OBJ),
            &["--threads", "0"],
            Reject(&["--threads"]),
        ),
        render_case(
            "bad flags",
            "`--shading toon`",
            text(SCENE),
            text(MESH_OBJ),
            &["--shading", "toon"],
            Reject(&["--shading", "toon"]),
        ),
    ]);
    c
}

/// Files of a folder and their contents (None for folders).
fn snapshot(dir: &Path) -> BTreeMap<String, Option<Vec<u8>>> {
    let mut m = BTreeMap::new();
    for e in std::fs::read_dir(dir).expect("read folder") {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        let meta = e.metadata().unwrap();
        let content = if meta.is_dir() {
            None
        } else if meta.len() > 1 << 20 {
            // Sparse stand-ins for huge files: compare their size only.
            Some(meta.len().to_le_bytes().to_vec())
        } else {
            Some(std::fs::read(e.path()).unwrap())
        };
        m.insert(name, content);
    }
    m
}

fn setup(dir: &Path, case: &Case) {
    for (name, content) in &case.files {
        let p = dir.join(name);
        match content {
            Content::Text(t) => std::fs::write(&p, t).unwrap(),
            Content::Bytes(b) => std::fs::write(&p, b).unwrap(),
            Content::Folder => std::fs::create_dir_all(&p).unwrap(),
            Content::Sparse(n) => std::fs::File::create(&p).unwrap().set_len(*n).unwrap(),
        }
    }
    if case.args.first().map(String::as_str) == Some("render") {
        for out in ["out.png", "out.exr", "stats.json"] {
            std::fs::write(dir.join(out), SENTINEL).unwrap();
        }
    }
    if case.args.iter().any(|a| a == "outdir") {
        std::fs::create_dir_all(dir.join("outdir")).unwrap();
    }
}

/// Run one case; Ok(first line of the error, or the last line of a success), Err(why it failed).
fn run(index: usize, case: &Case) -> Result<String, String> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("bad_input")
        .join(format!("{index:02}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    setup(&dir, case);
    let before = snapshot(&dir);
    let self_path = format!("../{index:02}");
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| a.replace("SELF", &self_path))
        .collect();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    cmd.current_dir(&dir).args(&args);
    for (k, v) in &case.env {
        cmd.env(k, v);
    }
    let o = cmd.output().expect("run shadelab");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let after = snapshot(&dir);
    let why = |msg: String| {
        Err(format!(
            "{} / {}: {msg}\nstderr:\n{err}",
            case.class, case.tried
        ))
    };
    if err.contains("panicked") {
        return why("panicked".into());
    }
    let Some(code) = o.status.code() else {
        return why("killed by a signal".into());
    };
    match case.expect {
        Expect::Reject(needles) => {
            if code == 0 {
                return why("expected a failure, got success".into());
            }
            let Some(first) = err.lines().find(|l| l.starts_with("error:")) else {
                return why("no `error:` line".into());
            };
            // Every needle somewhere in stderr; the first needle, when it is a file or a flag,
            // in the first error line.
            for n in needles {
                if !err.contains(n) {
                    return why(format!("stderr lacks {n:?}"));
                }
            }
            if let Some(file) = needles
                .first()
                .filter(|n| n.contains('.') || n.starts_with('-'))
                && !first.contains(file)
            {
                return why(format!("the first error line does not name {file:?}"));
            }
            if before != after {
                let changed: Vec<&String> = after
                    .keys()
                    .chain(before.keys())
                    .filter(|k| before.get(*k) != after.get(*k))
                    .collect();
                return why(format!("files changed or appeared: {changed:?}"));
            }
            Ok(first.to_string())
        }
        Expect::Handled(out) => {
            if code != 0 {
                return why(format!("expected success, got exit code {code}"));
            }
            match after.get(out) {
                Some(Some(bytes)) if bytes.as_slice() != SENTINEL && !bytes.is_empty() => {}
                _ => return why(format!("{out} was not written")),
            }
            if after.keys().any(|k| k.contains(".tmp")) {
                return why("a temporary file was left".into());
            }
            Ok(format!("(exit 0) {}", err.lines().last().unwrap_or("")))
        }
    }
}

#[test]
fn cli_bad_inputs_table() {
    let cases = cases();
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        match run(i, case) {
            Ok(line) => rows.push((case.class, case.tried.clone(), line)),
            Err(e) => failures.push(e),
        }
    }
    println!("| class | tried | what the user sees (first error line) |\n|---|---|---|");
    for (class, tried, line) in &rows {
        println!("| {class} | {tried} | `{}` |", line.replace('|', "\\|"));
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n\n")
    );
}

/// A file the user cannot read (permissions). Skipped when the tests run as root, who reads
/// anything (then `chmod 000` does not make a file unreadable).
#[test]
fn cli_unreadable_scene_file() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("bad_input")
        .join("unreadable");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    std::fs::write(dir.join("mesh.obj"), MESH_OBJ).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&scene, std::fs::Permissions::from_mode(0o000)).unwrap();
    }
    if std::fs::read(&scene).is_ok() {
        eprintln!("skipped: this user can read a file with no read permission (root)");
        return;
    }
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(&dir)
        .args(["render", "scene.toml", "-o", "out.png"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && o.status.code().is_some(), "{err}");
    assert!(
        err.contains("scene.toml") && err.contains("Permission denied"),
        "{err}"
    );
    assert!(!dir.join("out.png").exists());
}

/// A scene that renders but not as meant warns on standard error, naming the file and key, and
/// still writes its image (status 0): depth precision exhausted by near/far, nothing in view.
#[test]
fn cli_scene_warnings_for_depth_precision_and_nothing_drawn() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("bad_input")
        .join("warnings");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("mesh.obj"), MESH_OBJ).unwrap();
    for (name, scene, needles) in [
        (
            "deep.toml",
            scene_with("fovy_deg = 40.0", "fovy_deg = 40.0\nnear = 1e-7\nfar = 1e7"),
            &["deep.toml", "camera.near", "warning"][..],
        ),
        (
            "away.toml",
            scene_with(
                "material = \"plastic\"\n",
                "material = \"plastic\"\ntranslate = [0.0, 0.0, 50.0]\n",
            ),
            &["away.toml", "nothing is drawn", "warning"][..],
        ),
    ] {
        std::fs::write(dir.join(name), scene).unwrap();
        let png = format!("{name}.png");
        let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .current_dir(&dir)
            .args(["render", name, "-o", &png])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{name}: {err}");
        for n in needles {
            assert!(err.contains(n), "{name}: no {n:?} in {err}");
        }
        assert!(
            dir.join(&png).exists(),
            "{name}: the image is still written"
        );
    }
}
