//! OBJ: malformed files are rejected naming the file and line; legal relative indices load;
//! writing and reading back keeps polygons, positions and normals bit for bit.

use shadelab_mesh::generate::{EXAMPLE_NAMES, generate};
use shadelab_mesh::obj::{NormalsSource, ObjError, load_obj, obj_to_string};
use std::path::PathBuf;

fn temp(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shadelab-mesh-it-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn analytic_malformed_files_name_the_file_and_line() {
    for (name, body, line, needle) in [
        (
            "oor.obj",
            format!("{TRI}f 1 2 4\n"),
            Some(4),
            "out of range",
        ),
        (
            "zero.obj",
            format!("{TRI}f 0 1 2\n"),
            Some(4),
            "index 0 is invalid",
        ),
        (
            "neg.obj",
            format!("{TRI}f -1 -2 -4\n"),
            Some(4),
            "reaches before the first",
        ),
        (
            "nan.obj",
            "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(2),
            "not a finite",
        ),
        (
            "inf.obj",
            "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(2),
            "not a finite",
        ),
        (
            "short.obj",
            format!("{TRI}f 1 2 3\nf 1 2\n"),
            Some(5),
            "at least 3",
        ),
        (
            "tok.obj",
            format!("{TRI}# comment\nf 1 2 x\n"),
            Some(5),
            "not an integer",
        ),
        (
            "v2.obj",
            "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(1),
            "z is missing",
        ),
        (
            "vn.obj",
            format!("{TRI}vn 0 0 1\nf 1//1 2//1 3//2\n"),
            Some(5),
            "normal index 2",
        ),
        (
            "huge.obj",
            format!("{TRI}f 1 2 99999999999999999999\n"),
            Some(4),
            "not an integer",
        ),
        ("empty.obj", String::new(), None, "empty"),
        ("blank.obj", "# nothing\n\n".into(), None, "no faces"),
        ("nofaces.obj", TRI.into(), None, "no faces"),
    ] {
        let p = temp(name, &body);
        let e = load_obj(&p).expect_err(name);
        let msg = e.to_string();
        assert!(
            msg.contains(p.to_str().unwrap()),
            "{name}: names the file: {msg}"
        );
        assert!(msg.contains(needle), "{name}: {msg}");
        match (line, &e) {
            (Some(l), ObjError::Line { line, .. }) => assert_eq!(*line, l, "{name}: {msg}"),
            (None, ObjError::Empty { .. }) => {}
            _ => panic!("{name}: unexpected error kind {e:?}"),
        }
    }
    let missing = load_obj(&PathBuf::from("/nonexistent/shadelab.obj")).unwrap_err();
    assert!(missing.to_string().contains("/nonexistent/shadelab.obj"));
}

#[test]
fn analytic_relative_indices_in_range_are_legal() {
    let p = temp(
        "rel.obj",
        &format!("{TRI}f -3 -2 -1\nv 1 1 0\nf -3 -2 -1\n"),
    );
    let l = load_obj(&p).unwrap();
    assert_eq!(l.mesh.face_count(), 2);
    assert_eq!(l.normals, NormalsSource::ComputedAreaWeighted);
    assert_eq!(l.mesh.positions.len(), 4);
}

#[test]
fn golden_write_then_read_keeps_polygons_positions_and_normals() {
    for name in EXAMPLE_NAMES {
        let g = generate(name).unwrap();
        let p = temp(&format!("{name}.obj"), &obj_to_string(&g.mesh));
        let l = load_obj(&p).unwrap();
        assert_eq!(l.normals, NormalsSource::FromFile, "{name}");
        let m = &l.mesh;
        assert_eq!(m.face_count(), g.mesh.face_count(), "{name}");
        // tobj renumbers vertices by first use: compare each face's corners by value.
        for f in 0..m.face_count() {
            let (a, b) = (m.face(f), g.mesh.face(f));
            assert_eq!(a.len(), b.len(), "{name} face {f}");
            for (&i, &j) in a.iter().zip(b) {
                assert_eq!(
                    m.positions[i as usize], g.mesh.positions[j as usize],
                    "{name}"
                );
                assert_eq!(m.normals[i as usize], g.mesh.normals[j as usize], "{name}");
            }
        }
    }
}
