//! Every analyzer's JSON names vertices and faces as the user's file does: beside each internal
//! id, `KEY_in_file` gives the 1-based `v` or `f` record number and its line (and, for a scene,
//! the mesh file). The files here are written as exporters write them, so that the internal
//! order differs from the file's: unused `v` records, records in a shuffled order, positions
//! written twice (a seam), `o` / `g` / `s` lines and comments between the faces, a continued
//! face record, quads split into triangles. Each mapped id is checked against the file's text.

use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn fresh(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("shadelab-cli-ids-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `fixture` (a `v`/`vn`/`f` OBJ) rewritten as an exporter might write the same mesh: the `v`
/// records in another order with an unused record before every tenth, every fifth position
/// written again (used by every other face that uses it), faces under `o`, `g` and `s` lines, end
/// of line comments, one face continued over two lines.
fn scrambled(fixture: &str) -> String {
    let text = std::fs::read_to_string(root().join("fixtures/meshes").join(fixture)).unwrap();
    let (mut v, mut vn, mut f) = (Vec::new(), Vec::new(), Vec::new());
    for l in text.lines() {
        match l.split_whitespace().next() {
            Some("v") => v.push(l.to_string()),
            Some("vn") => vn.push(l.to_string()),
            Some("f") => f.push(
                l[2..]
                    .split_whitespace()
                    .map(String::from)
                    .collect::<Vec<_>>(),
            ),
            _ => {}
        }
    }
    let n = v.len();
    // Odd records first, then the even ones backwards.
    let mut order: Vec<usize> = (1..n).step_by(2).collect();
    order.extend((0..n).step_by(2).rev());
    let mut out = String::from("# exported by a test\nmtllib none.mtl\n");
    let mut number = vec![0usize; n];
    let mut written = 0;
    for (k, &old) in order.iter().enumerate() {
        if k % 10 == 0 {
            out.push_str("v 50 50 50\n");
            written += 1;
        }
        out.push_str(&v[old]);
        out.push_str("  # a vertex\n");
        written += 1;
        number[old] = written;
    }
    let mut twin = HashMap::new();
    for old in (0..n).step_by(5) {
        out.push_str(&v[old]);
        out.push('\n');
        written += 1;
        twin.insert(old, written);
    }
    for l in &vn {
        out.push_str(l);
        out.push('\n');
    }
    out.push_str("o part\ng first\ns 1\n");
    for (k, face) in f.iter().enumerate() {
        if k == f.len() / 2 {
            out.push_str("g second\n# the other half\ns 2\n");
        }
        let corners: Vec<String> = face
            .iter()
            .map(|c| {
                let (i, rest) = c.split_once('/').map_or((c.as_str(), ""), |(i, r)| (i, r));
                let old: usize = i.parse::<usize>().unwrap() - 1;
                let num = match twin.get(&old) {
                    Some(&t) if k % 2 == 0 => t,
                    _ => number[old],
                };
                if rest.is_empty() {
                    num.to_string()
                } else {
                    format!("{num}/{rest}")
                }
            })
            .collect();
        if k == 1 {
            out.push_str(&format!(
                "f {} \\\n  {}\n",
                corners[0],
                corners[1..].join(" ")
            ));
        } else {
            out.push_str(&format!("f {} # face {}\n", corners.join(" "), k + 1));
        }
    }
    out
}

/// The records of an OBJ file as a reader of its text sees them.
struct Records {
    /// Per `v` record: its line and position.
    v: Vec<(u32, [f32; 3])>,
    /// Per `f` record: its (first) line and its `v` numbers.
    f: Vec<(u32, Vec<u32>)>,
}

fn records(path: &Path) -> Records {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let (mut v, mut f) = (Vec::new(), Vec::new());
    let mut k = 0;
    while k < lines.len() {
        let first = k;
        let mut joined = String::new();
        loop {
            let body = lines[k].split('#').next().unwrap();
            match body.trim_end().strip_suffix('\\') {
                Some(b) => {
                    joined.push_str(b);
                    joined.push(' ');
                    k += 1;
                }
                None => {
                    joined.push_str(body);
                    break;
                }
            }
        }
        k += 1;
        let mut t = joined.split_whitespace();
        let line = first as u32 + 1;
        match t.next() {
            Some("v") => {
                let p: Vec<f32> = t.take(3).map(|x| x.parse().unwrap()).collect();
                v.push((line, [p[0], p[1], p[2]]));
            }
            Some("f") => f.push((
                line,
                t.map(|c| c.split('/').next().unwrap().parse().unwrap())
                    .collect(),
            )),
            _ => {}
        }
    }
    Records { v, f }
}

/// The standard output of `shadelab ARGS`, which must succeed.
fn stdout_of(args: &[&str]) -> Vec<u8> {
    let o = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o.stdout
}

/// The JSON of `shadelab -q ARGS --json -`.
fn shadelab(args: &[&str]) -> Value {
    let all = [&["-q"][..], args, &["--json", "-"]].concat();
    serde_json::from_slice(&stdout_of(&all)).unwrap()
}

/// A mapped vertex: its record, after checking that `line` is that record's line.
fn vertex<'a>(
    files: &'a HashMap<String, Records>,
    only: Option<&str>,
    m: &Value,
) -> (&'a Records, u32) {
    let r = &files[m["mesh"].as_str().or(only).expect("a mesh")];
    let v = m["v"]
        .as_u64()
        .unwrap_or_else(|| panic!("not a vertex: {m}")) as u32;
    assert_eq!(
        m["line"].as_u64(),
        Some(r.v[v as usize - 1].0 as u64),
        "{m}: v record {v} is on another line"
    );
    (r, v)
}

/// A mapped face: its vertex numbers, after checking `line`.
fn face<'a>(files: &'a HashMap<String, Records>, only: Option<&str>, m: &Value) -> &'a [u32] {
    let r = &files[m["mesh"].as_str().or(only).expect("a mesh")];
    let n = m["face"]
        .as_u64()
        .unwrap_or_else(|| panic!("not a face: {m}")) as usize;
    assert_eq!(
        m["line"].as_u64(),
        Some(r.f[n - 1].0 as u64),
        "{m}: f record {n} is on another line"
    );
    &r.f[n - 1].1
}

/// Every `KEY_in_file` of `json`, with the record holding it.
fn mapped<'a>(json: &'a Value, out: &mut Vec<(&'a str, &'a Value, &'a Value)>) {
    match json {
        Value::Object(m) => {
            for (k, v) in m {
                if let Some(key) = k.strip_suffix("_in_file") {
                    out.push((key, &m[key], v));
                }
                mapped(v, out);
            }
        }
        Value::Array(a) => a.iter().for_each(|x| mapped(x, out)),
        _ => {}
    }
}

/// Every mapped id of `json` is the record its line says, and no id was left unmapped; returns
/// how many mapped vertex ids differ from the internal id + 1 (the numberings do differ).
fn check_all(json: &Value, files: &HashMap<String, Records>, only: Option<&str>) -> usize {
    let mut all = Vec::new();
    mapped(json, &mut all);
    assert!(!all.is_empty(), "no ids mapped in {json}");
    let mut differ = 0;
    for (key, internal, m) in all {
        let pairs: Vec<(&Value, &Value)> = match (internal, m) {
            (Value::Array(i), Value::Array(m)) => i.iter().zip(m).collect(),
            // [instance, vertex] maps to one vertex.
            (Value::Array(i), m) => vec![(&i[1], m)],
            (i, m) => vec![(i, m)],
        };
        for (i, m) in pairs {
            assert!(m.is_object(), "{key}: {i} has no record: {m}");
            if m.get("v").is_some() {
                let (_, v) = vertex(files, only, m);
                differ += usize::from(i.as_u64() != Some(v as u64 - 1));
            } else {
                face(files, only, m);
            }
        }
    }
    differ
}

fn position(r: &Records, v: u32) -> [f32; 3] {
    r.v[v as usize - 1].1
}

fn as_f32s(v: &Value) -> [f32; 3] {
    [0, 1, 2].map(|k| v[k].as_f64().unwrap() as f32)
}

fn write_scrambled(dir: &Path, fixture: &str) -> (String, HashMap<String, Records>) {
    let p = dir.join(fixture);
    std::fs::write(&p, scrambled(fixture)).unwrap();
    let s = p.to_str().unwrap().to_string();
    let files = HashMap::from([(s.clone(), records(&p))]);
    (s, files)
}

const SMALL: [&str; 4] = ["--width", "160", "--height", "120"];

#[test]
fn cli_ids_every_analyzer_of_a_reordered_sphere_points_at_its_records() {
    let d = fresh("sphere");
    let (sphere, files) = write_scrambled(&d, "uv-sphere-32x16.obj");
    let only = Some(sphere.as_str());
    let r = &files[&sphere];
    let run = |a: &[&str]| {
        let mut all = vec!["analyze"];
        all.extend(a);
        all.push(&sphere);
        all.extend(SMALL);
        shadelab(&all)
    };

    // Highlights: a triangle's corners are among its face record's vertices, and a quad's two
    // triangles name one face.
    let j = run(&["highlights"]);
    let mut differ = check_all(&j, &files, only);
    let tris = j["triangles"].as_array().unwrap();
    assert!(!tris.is_empty());
    for t in tris {
        let fv = face(&files, only, &t["face_in_file"]);
        for c in t["corners_in_file"].as_array().unwrap() {
            let (_, v) = vertex(&files, only, c);
            assert!(fv.contains(&v), "corner v {v} is not on face {fv:?}: {t}");
        }
    }

    // Perspective: several triangles of one quad map to one face record.
    let j = run(&["perspective", "--fovy-deg", "40"]);
    differ += check_all(&j, &files, only);
    let faces: Vec<&Value> = j["triangles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| &t["face_in_file"]["face"])
        .collect();
    assert!(
        faces
            .iter()
            .enumerate()
            .any(|(k, f)| faces[..k].contains(f)),
        "two triangles of one polygon"
    );

    // Mach bands: an edge's vertices are at a corner of each of its two faces (welded by
    // position, so the corner may be the other record at that position).
    let j = run(&["mach-bands"]);
    differ += check_all(&j, &files, only);
    let edges = j["edges"].as_array().unwrap();
    assert!(!edges.is_empty());
    for e in edges {
        for fm in e["faces_in_file"].as_array().unwrap() {
            let at: Vec<[f32; 3]> = face(&files, only, fm)
                .iter()
                .map(|&v| position(r, v))
                .collect();
            for vm in e["vertices_in_file"].as_array().unwrap() {
                let (_, v) = vertex(&files, only, vm);
                assert!(at.contains(&position(r, v)), "{e}");
            }
        }
    }

    // Normals: each listed vertex's position is its record's.
    let j = run(&["normals", "--per-vertex"]);
    differ += check_all(&j, &files, only);
    let detail = j["vertices_detail"].as_array().unwrap();
    assert!(detail.len() > 400);
    for x in detail {
        let (_, v) = vertex(&files, only, &x["index_in_file"]);
        assert_eq!(as_f32s(&x["position"]), position(r, v), "{x}");
    }

    // Rotation: a followed point (a face centroid) lies within its face record's bounds.
    let j = run(&["rotation", "--angles", "3"]);
    differ += check_all(&j, &files, only);
    for p in j["points"].as_array().unwrap() {
        let at: Vec<[f32; 3]> = face(&files, only, &p["face_in_file"])
            .iter()
            .map(|&v| position(r, v))
            .collect();
        let o = as_f32s(&p["object"]);
        for k in 0..3 {
            let lo = at.iter().map(|q| q[k]).fold(f32::INFINITY, f32::min);
            let hi = at.iter().map(|q| q[k]).fold(f32::NEG_INFINITY, f32::max);
            // f32 rounding of the centroid's coordinates.
            let tol = 1e-6;
            assert!(o[k] >= lo - tol && o[k] <= hi + tol, "{p}: outside {at:?}");
        }
    }

    // Attribution: every edge and vertex feature names records.
    let j = run(&["attribution", "--reference", "same"]);
    differ += check_all(&j, &files, only);
    assert!(
        differ > 100,
        "the file's numbering differs from the internal one ({differ} ids)"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn cli_ids_shared_vertices_of_a_reordered_patch_point_at_its_records() {
    let d = fresh("patch");
    let (patch, files) = write_scrambled(&d, "t-junction-patch.obj");
    let only = Some(patch.as_str());
    let r = &files[&patch];
    let j = shadelab(&["analyze", "shared-vertices", &patch]);
    check_all(&j, &files, only);
    let tv = j["vertices"].as_array().unwrap();
    assert!(!tv.is_empty(), "{j}");
    for t in tv {
        let (_, c) = vertex(&files, only, &t["vertex_in_file"]);
        assert_eq!(as_f32s(&t["position"]), position(r, c), "{t}");
        let fv = face(&files, only, &t["face_in_file"]);
        for e in t["edge_in_file"].as_array().unwrap() {
            let (_, v) = vertex(&files, only, e);
            assert!(fv.contains(&v), "{t}");
        }
        assert!(
            !fv.contains(&c),
            "the T-vertex is not a corner of the face it splits"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// A scene with two meshes: every id names its mesh file, and the records are that file's.
#[test]
fn cli_ids_a_scene_names_the_mesh_file_of_each_id() {
    let d = fresh("scene");
    let (sphere, mut files) = write_scrambled(&d, "uv-sphere-32x16.obj");
    let (cube, cube_files) = write_scrambled(&d, "cube.obj");
    files.extend(cube_files);
    let scene = d.join("two.toml");
    std::fs::write(
        &scene,
        "[image]\nwidth = 160\nheight = 120\n[camera]\neye = [0.0, 1.0, 6.0]\n\
         target = [0.0, 0.0, 0.0]\nfovy_deg = 40.0\n[shading]\nmodel = \"gouraud\"\n\
         specular = \"blinn-phong\"\n[[lights]]\ntype = \"directional\"\n\
         to_light = [0.3, 0.5, 1.0]\nintensity = 1.0\n[materials.m]\nkd = 0.7\nks = 0.5\n\
         n = 30.0\n[[nodes]]\nname = \"root\"\nchildren = [\"ball\", \"box\"]\n\
         [[nodes]]\nname = \"ball\"\nmesh = \"uv-sphere-32x16.obj\"\nmaterial = \"m\"\n\
         translate = [-1.2, 0.0, 0.0]\n[[nodes]]\nname = \"box\"\nmesh = \"cube.obj\"\n\
         material = \"m\"\ntranslate = [1.2, 0.0, 0.0]\nscale = 0.7\n\
         rotate = { axis = [1.0, 1.0, 0.0], angle_deg = 30.0 }\n",
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    for analyzer in ["mach-bands", "highlights", "perspective"] {
        let j = shadelab(&["analyze", analyzer, s]);
        check_all(&j, &files, None);
        let mut all = Vec::new();
        mapped(&j, &mut all);
        let mut named: Vec<&str> = Vec::new();
        for (_, _, m) in all {
            let ms: Vec<&Value> = match m {
                Value::Array(a) => a.iter().collect(),
                m => vec![m],
            };
            for m in ms {
                named.push(m["mesh"].as_str().expect("a scene's ids name their mesh"));
            }
        }
        assert!(named.contains(&sphere.as_str()), "{analyzer}");
        // A triangle's corners are on its face, in the file its ids name.
        for t in j["triangles"].as_array().into_iter().flatten() {
            let Some(corners) = t.get("corners_in_file") else {
                continue;
            };
            let fv = face(&files, None, &t["face_in_file"]);
            for c in corners.as_array().unwrap() {
                assert_eq!(c["mesh"], t["face_in_file"]["mesh"]);
                let (_, v) = vertex(&files, None, c);
                assert!(fv.contains(&v), "{t}");
            }
        }
        if analyzer != "highlights" {
            assert!(named.contains(&cube.as_str()), "{analyzer}: both meshes");
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn cli_ids_a_generator_numbers_its_own_records_from_one() {
    let j = shadelab(&[
        "analyze",
        "perspective",
        "uv-sphere-8x4",
        "--fovy-deg",
        "40",
    ]);
    let t = &j["triangles"].as_array().unwrap()[0];
    assert_eq!(
        t["face_in_file"],
        serde_json::json!({"face": t["face"].as_u64().unwrap() + 1})
    );
}

/// The text summary of `args` (no JSON).
fn summary(args: &[&str]) -> String {
    String::from_utf8(stdout_of(args)).unwrap()
}

/// Every `vN` and `fN` the JSON's `_in_file` ids name.
fn json_names(json: &Value) -> std::collections::HashSet<String> {
    let mut out = Vec::new();
    mapped(json, &mut out);
    let mut names = std::collections::HashSet::new();
    fn walk(v: &Value, names: &mut std::collections::HashSet<String>) {
        match v {
            Value::Array(a) => a.iter().for_each(|x| walk(x, names)),
            Value::Object(o) => {
                for (k, n) in [("v", "v"), ("face", "f")] {
                    if let Some(n2) = o.get(k).and_then(Value::as_u64) {
                        names.insert(format!("{n}{n2}"));
                    }
                }
            }
            _ => {}
        }
    }
    for (_, _, m) in out {
        walk(m, &mut names);
    }
    names
}

/// The `vN` / `fN` words of a text (record names as the summaries print them).
fn text_names(text: &str) -> Vec<String> {
    text.split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| {
            w.len() > 1
                && (w.starts_with('v') || w.starts_with('f'))
                && w[1..].bytes().all(|b| b.is_ascii_digit())
        })
        .map(String::from)
        .collect()
}

#[test]
fn cli_ids_text_summaries_name_the_records_the_json_names() {
    let d = fresh("text");
    let (sphere, _) = write_scrambled(&d, "uv-sphere-32x16.obj");
    let (patch, _) = write_scrambled(&d, "t-junction-patch.obj");
    let cases: Vec<Vec<&str>> = vec![
        [&["analyze", "highlights", &sphere][..], &SMALL].concat(),
        [&["analyze", "mach-bands", &sphere][..], &SMALL].concat(),
        [
            &["analyze", "attribution", &sphere, "--reference", "same"][..],
            &SMALL,
        ]
        .concat(),
        [
            &["analyze", "rotation", &sphere, "--angles", "3"][..],
            &SMALL,
        ]
        .concat(),
        vec!["analyze", "shared-vertices", &patch],
    ];
    for args in &cases {
        let text = summary(args);
        let json = shadelab(args);
        let (said, named) = (text_names(&text), json_names(&json));
        assert!(!said.is_empty(), "{args:?} names no record:\n{text}");
        for n in &said {
            assert!(
                named.contains(n),
                "{args:?}: the text's {n} is not in the JSON:\n{text}"
            );
        }
    }
    // The first highlight triangle is the JSON's first, corner by corner.
    let args = [&["analyze", "highlights", &sphere][..], &SMALL].concat();
    let t = &shadelab(&args)["triangles"][0];
    let names: Vec<String> = t["corners_in_file"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| format!("v{}", c["v"]))
        .collect();
    let want = format!(
        "triangle {} (f{})",
        names.join(" "),
        t["face_in_file"]["face"]
    );
    assert!(summary(&args).contains(&want), "{want}");
    // mesh-info's T-junction list names the patch's records, in text and JSON.
    let j: Value =
        serde_json::from_slice(&stdout_of(&["mesh-info", &patch, "--json", "-"])).unwrap();
    let t = &j["t_junction_list"][0];
    let name = |v: &Value| format!("v{}", v["v"]);
    let want = format!(
        "T-vertex {} on edge {}–{}",
        name(&t["vertex_in_file"]),
        name(&t["edge_in_file"][0]),
        name(&t["edge_in_file"][1])
    );
    assert!(summary(&["mesh-info", &patch]).contains(&want), "{want}");
    let _ = std::fs::remove_dir_all(&d);
}
