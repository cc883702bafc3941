//! Our OBJ reader against tobj, an independent reader, on every OBJ under `fixtures/` and on
//! generated meshes written with `obj_to_string`: both must agree on what both define the same
//! way: the position of every face corner (by its `v` record), the faces' corner counts, and the
//! normal of every corner where the file gives one at every corner.
//!
//! tobj is read with `single_index: true, triangulate: false`. Where tobj reads a dialect
//! differently from the exporters (and so from us), the file handed to tobj is adapted or the
//! one comparison skipped, each with its reason below.

use shadelab_mesh::generate::generate;
use shadelab_mesh::obj::{LoadedObj, NormalsSource, load_obj, obj_to_string};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn obj_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            obj_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "obj") {
            out.push(p);
        }
    }
}

/// The text tobj is given: the file with its end-of-line comments removed and its `\`
/// continuations joined. tobj 4 splits a line on white space and takes every token after the
/// key as data, so `f 1 2 3 # note` fails ("#" is not an index) and `v 1 0 # note` would read
/// the comment's words as values; it also reads a `\`-continued record as two records (the first
/// cut short, the second keyed by its first number). Exporters (3ds Max, ZBrush) write both, and
/// the OBJ specification defines both, so tobj reads the same records as they mean them.
fn for_tobj(text: &str) -> (String, bool) {
    let mut out = String::with_capacity(text.len());
    let mut adapted = false;
    let mut pending = String::new();
    for line in text.split('\n') {
        let line = line.strip_suffix('\r').unwrap_or(line);
        let body = match line.find('#') {
            Some(k) if !line.trim_start().starts_with('#') => {
                adapted = true;
                &line[..k]
            }
            _ => line,
        };
        if let Some(head) = body.trim_end().strip_suffix('\\') {
            adapted = true;
            pending.push_str(head);
            pending.push(' ');
            continue;
        }
        pending.push_str(body);
        out.push_str(&pending);
        out.push('\n');
        pending.clear();
    }
    (out, adapted)
}

/// What tobj reads: per face its corners' positions and normals (if tobj has normals).
struct TobjFaces {
    arities: Vec<usize>,
    positions: Vec<[f32; 3]>,
    normals: Option<Vec<[f32; 3]>>,
}

fn read_with_tobj(text: &str) -> TobjFaces {
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ..Default::default()
    };
    let (models, _materials) = tobj::load_obj_buf(&mut text.as_bytes(), &opts, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .expect("tobj reads the file");
    let mut t = TobjFaces {
        arities: Vec::new(),
        positions: Vec::new(),
        normals: Some(Vec::new()),
    };
    // tobj splits the file into one model per `o` / `g` (in file order); faces stay in order.
    for m in &models {
        let mesh = &m.mesh;
        if mesh.face_arities.is_empty() {
            // tobj leaves `face_arities` empty when every face is a triangle.
            t.arities
                .extend(std::iter::repeat_n(3, mesh.indices.len() / 3));
        } else {
            t.arities
                .extend(mesh.face_arities.iter().map(|&a| a as usize));
        }
        let at = |v: &[f32], i: u32| {
            let i = 3 * i as usize;
            [v[i], v[i + 1], v[i + 2]]
        };
        for &i in &mesh.indices {
            t.positions.push(at(&mesh.positions, i));
        }
        // A corner without `vn` adds a vertex with no normal in tobj 4 (single_index), so its
        // normal array is shorter than its positions and every later vertex's normal is
        // shifted: not one normal per vertex, so not compared.
        match (&mut t.normals, mesh.normals.len() == mesh.positions.len()) {
            (Some(n), true) => n.extend(mesh.indices.iter().map(|&i| at(&mesh.normals, i))),
            (n, _) => *n = None,
        }
    }
    t
}

/// Compare our reading of `path` (whose text is `text`) with tobj's; `what` names it.
fn compare(path: &Path, text: &str) {
    let what = path.display();
    let ours: LoadedObj = load_obj(path).unwrap_or_else(|e| panic!("{e}"));
    let (tobj_text, _) = for_tobj(text);
    let theirs = read_with_tobj(&tobj_text);
    let m = &ours.mesh;

    let arities: Vec<usize> = m.faces().map(|f| f.len()).collect();
    assert_eq!(arities, theirs.arities, "{what}: face corner counts");
    assert_eq!(m.indices.len(), theirs.positions.len(), "{what}: corners");

    // Positions by v record: every corner's record holds the position tobj gives that corner.
    let records = ours.record_mesh();
    for (k, (&r, t)) in records.indices.iter().zip(&theirs.positions).enumerate() {
        assert_eq!(
            records.positions[r as usize].to_array(),
            *t,
            "{what}: corner {k} (v record {})",
            r + 1
        );
        assert_eq!(
            m.positions[m.indices[k] as usize].to_array(),
            *t,
            "{what}: corner {k}: mesh vertex position"
        );
    }

    match ours.normals {
        NormalsSource::FromFile => {
            let tn = theirs.normals.as_ref().unwrap_or_else(|| {
                panic!("{what}: the file has a normal at every corner, tobj read none")
            });
            for (k, (&v, t)) in m.indices.iter().zip(tn).enumerate() {
                assert_eq!(
                    m.normals[v as usize].to_array(),
                    *t,
                    "{what}: corner {k}: normal"
                );
            }
        }
        // Some corners without `vn`: tobj's normals are misaligned (see `read_with_tobj`);
        // ours keeps the file's normals and computes the others, so there is no shared
        // definition to compare beyond the positions above.
        NormalsSource::Partial { .. } => {
            assert!(
                theirs.normals.is_none(),
                "{what}: tobj kept aligned normals"
            );
        }
        // No `vn` at all: tobj has no normals, ours are computed; nothing to compare.
        NormalsSource::ComputedAreaWeighted => {
            assert!(theirs.normals.is_none(), "{what}: tobj found normals");
        }
    }
}

#[test]
fn every_fixture_reads_as_tobj_reads_it() {
    let mut files = Vec::new();
    obj_files(&fixtures(), &mut files);
    assert!(
        files
            .iter()
            .any(|p| p.to_string_lossy().contains("obj-dialects")),
        "the dialect corpus is among the files"
    );
    assert!(files.len() >= 20, "found only {} OBJ files", files.len());
    let mut adapted = 0;
    for p in &files {
        let text = std::fs::read_to_string(p).unwrap();
        adapted += for_tobj(&text).1 as usize;
        compare(p, &text);
    }
    // The 3ds Max file has end-of-line comments and a continuation; the others need nothing.
    assert!(
        adapted >= 1,
        "some file needed the comment/continuation adaptation"
    );
}

#[test]
fn generated_meshes_read_as_tobj_reads_them() {
    let dir = std::env::temp_dir().join(format!("shadelab-tobj-ref-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for name in [
        "uv-sphere-24x12",
        "torus-16x8",
        "cube",
        "icosphere-2",
        "plane-4x3",
    ] {
        let mut mesh = generate(name).unwrap().mesh;
        for with_normals in [true, false] {
            if !with_normals {
                mesh.normals.clear();
            }
            let text = obj_to_string(&mesh);
            let path = dir.join(format!("{name}-{with_normals}.obj"));
            std::fs::write(&path, &text).unwrap();
            compare(&path, &text);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
