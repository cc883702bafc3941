//! Deep and wide scene graphs, through the library (`shadelab_scene::load_scene` and
//! `shadelab_core::render`) and through `shadelab render` on generated TOML files in a temporary
//! folder: a chain of 10 000 groups, a DAG of 6 levels of 10 children that expands to 1 000 000
//! instances, a mesh-less DAG that expands to 10^12 paths, deep chains above many instances, and
//! a mesh with few vertices but many faces. Each is handled, or rejected before anything large is
//! allocated with a message that names the limit and how to raise it; none overflows the stack
//! (the scene graph is walked iteratively; `[[nodes]]` is a flat TOML list, so toml's parser does
//! not recurse on it).

use shadelab_core::{RenderError, RenderOptions, SceneError, render};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh folder under cargo's per-target temporary folder.
fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("robust_scene")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp folder");
    d
}

fn shadelab(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run shadelab")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A small triangle in the z = 0 plane (one face, so a million instances stay light).
const TRIANGLE_OBJ: &str = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n";

/// The sections before `[[nodes]]`: a 32×24 perspective view of the origin from z = 4.
const HEAD: &str = r#"[image]
width = 32
height = 24

[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fovy_deg = 40.0

[[lights]]
type = "directional"
to_light = [0.0, 0.0, 1.0]
intensity = 1.0

[materials.grey]
kd = 0.8
"#;

fn node(name: &str, children: &[String], extra: &str) -> String {
    let list: Vec<String> = children.iter().map(|c| format!("\"{c}\"")).collect();
    format!(
        "\n[[nodes]]\nname = \"{name}\"\nchildren = [{}]\n{extra}",
        list.join(", ")
    )
}

/// A chain of `depth` groups, each translated by 1e-4 in x, above one triangle.
fn chain_scene(depth: usize) -> String {
    let mut s = HEAD.to_string();
    for i in 0..depth {
        s += &node(
            &format!("g{i}"),
            &[format!("g{}", i + 1)],
            "translate = [0.0001, 0.0, 0.0]\n",
        );
    }
    s += &node(
        &format!("g{depth}"),
        &[],
        "mesh = \"tri.obj\"\nmaterial = \"grey\"\n",
    );
    s
}

/// `levels` levels of 10 groups; every group has the 10 groups of the next level as children,
/// the last level holds the mesh (if `mesh`); a root above the first level. Expands to
/// 10^levels paths.
fn wide_scene(levels: usize, mesh: bool) -> String {
    let mut s = HEAD.to_string();
    let level = |l: usize| -> Vec<String> { (0..10).map(|j| format!("l{l}_{j}")).collect() };
    s += &node("root", &level(1), "");
    for l in 1..levels {
        for (j, name) in level(l).iter().enumerate() {
            let dx = (j as f64 - 4.5) * 0.02;
            s += &node(
                name,
                &level(l + 1),
                &format!("translate = [{dx}, 0.0, 0.0]\n"),
            );
        }
    }
    for (j, name) in level(levels).iter().enumerate() {
        let dy = (j as f64 - 4.5) * 0.05;
        let leaf = if mesh {
            "mesh = \"tri.obj\"\nmaterial = \"grey\"\nscale = 0.02\n"
        } else {
            ""
        };
        s += &node(name, &[], &format!("{leaf}translate = [0.0, {dy}, 0.0]\n"));
    }
    if !mesh {
        // Something to draw besides the mesh-less DAG.
        s += &node("shown", &[], "mesh = \"tri.obj\"\nmaterial = \"grey\"\n");
    }
    s
}

fn write_scene(dir: &Path, text: &str) -> PathBuf {
    std::fs::write(dir.join("tri.obj"), TRIANGLE_OBJ).expect("write mesh");
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).expect("write scene");
    p
}

/// Composing 10 000 translations of 1e-4 in f32: each product rounds at ~6e-8 relative to the
/// running sum (≤ 1), so the sum is within 10 000 × 6e-8 = 6e-4 of 1.
const CHAIN_SUM_TOL: f32 = 1e-3;

#[test]
fn lib_chain_of_10000_groups_loads_and_renders() {
    let dir = tmp("lib_chain");
    let path = write_scene(&dir, &chain_scene(10_000));
    let loaded = shadelab_scene::load_scene(&path).expect("the chain loads");
    assert_eq!(loaded.scene.graph.nodes.len(), 10_001);
    let out = render(&loaded.scene, &loaded.options).expect("the chain renders");
    assert_eq!(out.instances.len(), 1);
    let x = out.instances[0].world_from_object.w_axis.x;
    assert!(
        (x - 1.0).abs() < CHAIN_SUM_TOL,
        "composed translation {x}, expected 1"
    );
    assert!(out.fb.covered_pixels() > 0);
}

#[test]
fn cli_chain_of_10000_groups_renders() {
    let dir = tmp("cli_chain");
    write_scene(&dir, &chain_scene(10_000));
    let o = shadelab(&dir, &["render", "scene.toml", "-o", "out.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = shadelab_report::images::read_image(&dir.join("out.png")).expect("PNG decodes");
    assert_eq!((img.width, img.height), (32, 24));
}

#[test]
fn lib_graph_of_a_million_instances_renders_and_a_lower_limit_rejects_it() {
    let dir = tmp("lib_wide");
    let path = write_scene(&dir, &wide_scene(6, true));
    let loaded = shadelab_scene::load_scene(&path).expect("the DAG loads");
    assert_eq!(loaded.scene.graph.nodes.len(), 61);
    let (paths, _) = loaded.scene.graph.path_counts().expect("no cycle");
    let leaves: u64 = (0..61)
        .filter(|&i| loaded.scene.graph.nodes[i].mesh.is_some())
        .map(|i| paths[i])
        .sum();
    assert_eq!(leaves, 1_000_000);
    let out = render(&loaded.scene, &loaded.options).expect("a million instances render");
    assert_eq!(out.instances.len(), 1_000_000);
    assert_eq!(out.stats.triangles, 1_000_000);

    let opts = RenderOptions {
        max_instances: 999_999,
        ..loaded.options
    };
    let err = render(&loaded.scene, &opts).expect_err("over the limit");
    assert_eq!(
        err,
        RenderError::Scene(SceneError::TooManyInstances {
            count: 1_000_000,
            limit: 999_999
        })
    );
    assert!(err.to_string().contains("--max-instances"), "{err}");
}

#[test]
fn cli_graph_of_a_million_instances_renders() {
    let dir = tmp("cli_wide");
    write_scene(&dir, &wide_scene(6, true));
    let o = shadelab(
        &dir,
        &["render", "scene.toml", "--stats-json", "stats.json"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("stats.json")).unwrap()).unwrap();
    assert_eq!(json["triangles"].as_u64(), Some(1_000_000), "{json}");
}

/// 12 levels of 10 mesh-less groups expand to 10^12 paths. Counting paths per node in
/// topological order finds that no mesh lies below them, so they are not walked: before this
/// was fixed, the walk visited every path (hours).
#[test]
fn lib_and_cli_mesh_less_graph_of_10_to_the_12_paths_is_not_walked() {
    let dir = tmp("mesh_less");
    let path = write_scene(&dir, &wide_scene(12, false));
    let loaded = shadelab_scene::load_scene(&path).expect("loads");
    let out = render(&loaded.scene, &loaded.options).expect("renders the one mesh");
    assert_eq!(out.instances.len(), 1);
    let o = shadelab(&dir, &["render", "scene.toml", "-o", "out.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// 10 groups share one chain of 1 000 groups above a mesh: 10 instances, 10 021 node visits.
/// With a limit of 10 instances (160 visits) the walk is refused before it starts; with the
/// default limit it is done.
#[test]
fn lib_deep_chain_under_shared_groups_is_bounded_by_visits() {
    let dir = tmp("visits");
    let mut s = HEAD.to_string();
    let tops: Vec<String> = (0..10).map(|j| format!("t{j}")).collect();
    s += &node("root", &tops, "");
    for t in &tops {
        s += &node(t, &["c0".to_string()], "");
    }
    for i in 0..1000 {
        s += &node(&format!("c{i}"), &[format!("c{}", i + 1)], "");
    }
    s += &node("c1000", &[], "mesh = \"tri.obj\"\nmaterial = \"grey\"\n");
    let path = write_scene(&dir, &s);
    let loaded = shadelab_scene::load_scene(&path).expect("loads");
    let graph = &loaded.scene.graph;
    match graph.instances(10) {
        Err(SceneError::TooManyVisits {
            visits,
            instances,
            limit,
        }) => {
            // root + 10 tops + 1 001 chain nodes reached by 10 paths each.
            assert_eq!((visits, instances), (1 + 10 + 10 * 1001, 10));
            assert_eq!(
                limit,
                graph.nodes.len() as u64,
                "the node count when above 10 × 16"
            );
        }
        other => panic!("expected TooManyVisits, got {other:?}"),
    }
    assert_eq!(graph.instances(1000).expect("within the limit").len(), 10);
}

/// 3 vertices and 1 000 faces, 1 000 instances: 3 000 vertices but 1 000 000 triangles. The
/// triangle cap, not the vertex cap, bounds the primitive table.
#[test]
fn lib_and_cli_triangle_cap_bounds_meshes_with_many_faces() {
    let dir = tmp("triangles");
    let mut s = HEAD.to_string();
    let level = |l: usize| -> Vec<String> { (0..10).map(|j| format!("l{l}_{j}")).collect() };
    s += &node("root", &level(1), "");
    for l in 1..3 {
        for name in level(l) {
            s += &node(&name, &level(l + 1), "");
        }
    }
    for name in level(3) {
        s += &node(&name, &[], "mesh = \"many.obj\"\nmaterial = \"grey\"\n");
    }
    let path = write_scene(&dir, &s);
    let obj = format!("v -1 -1 0\nv 1 -1 0\nv 0 1 0\n{}", "f 1 2 3\n".repeat(1000));
    std::fs::write(dir.join("many.obj"), obj).unwrap();
    let loaded = shadelab_scene::load_scene(&path).expect("loads");
    let opts = RenderOptions {
        max_triangles: 999_999,
        ..loaded.options
    };
    let err = render(&loaded.scene, &opts).expect_err("over the triangle cap");
    assert_eq!(
        err,
        RenderError::TooManyTriangles {
            triangles: 1_000_000,
            limit: 999_999
        }
    );
    let o = shadelab(
        &dir,
        &[
            "render",
            "scene.toml",
            "-o",
            "out.png",
            "--max-triangles",
            "999999",
        ],
    );
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("1000000 triangles") && e.contains("--max-triangles"),
        "{e}"
    );
    assert!(!dir.join("out.png").exists());
}

fn regressions(kind: &str, ext: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("fuzz_regressions")
        .join(kind);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

/// What each regression input gives: Ok, or an error containing the text.
fn expected_outcome(name: &str) -> Option<&'static str> {
    Some(match name {
        "mesh_less_dag_1e12_paths.toml" | "eye_at_vertex.toml" | "grazing_huge_triangle.toml" => {
            "ok"
        }
        "nested_array_10000.toml" => "recursion",
        "huge_scale.toml" => "non-finite world matrix",
        "crlf_valid.obj" | "face_of_100000_corners.obj" => "ok",
        "normal_index_overflow.obj" => ":5: face corner",
        "texture_index_overflow.obj" => ":5: face corner",
        "relative_index_before_first.obj" => ":4: face corner",
        "w_zero_vertex.obj" => ":1: vertex coordinate w",
        "polylines_only.obj" => "no faces",
        "nul_bytes.obj" => ":1: vertex coordinate z",
        _ => return None,
    })
}

/// Inputs under tests/fuzz_regressions/ (scenes and OBJ files that once hung, overflowed or
/// panicked, see its README) give a result or an error, never a panic: every scene is loaded
/// and, if it loads, rendered; every OBJ is loaded and, if it loads, validated. Each has its
/// expected outcome.
#[test]
fn lib_fuzz_regression_inputs_give_a_result_or_an_error() {
    let scenes = regressions("scene_parse", "toml");
    let objs = regressions("obj_load", "obj");
    assert!(
        scenes.len() >= 5 && objs.len() >= 8,
        "regression inputs missing"
    );
    for p in scenes.iter().chain(&objs) {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let outcome = if name.ends_with(".toml") {
            shadelab_scene::load_scene(p)
                .map_err(|e| e.to_string())
                .and_then(|l| {
                    render(&l.scene, &l.options)
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                })
        } else {
            shadelab_mesh::obj::load_obj(p)
                .map_err(|e| e.to_string())
                .and_then(|l| l.mesh.validate().map_err(|e| e.to_string()))
        };
        let want = expected_outcome(&name)
            .unwrap_or_else(|| panic!("{name}: add its expected outcome to this test"));
        match outcome {
            Ok(()) => assert_eq!(
                want, "ok",
                "{name}: loaded, expected an error with {want:?}"
            ),
            Err(e) => assert!(
                want != "ok" && e.contains(want),
                "{name}: got the error {e:?}, expected {want:?}"
            ),
        }
    }
}
