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
            "expected x y z",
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
        // tobj 4.0 multiplies this index unchecked (a debug-build panic found by mutation).
        (
            "vt.obj",
            format!("{TRI}vt 0 0\nvt 1 0\nf 1/1 2/-24 3/1\n"),
            Some(6),
            "texture index -24",
        ),
        (
            "novt.obj",
            format!("{TRI}f 1/1 2/1 3/1\n"),
            Some(4),
            "texture index 1 is out of range",
        ),
        (
            "crlf.obj",
            format!("{TRI}f 1 2 3\r\nf 1 2 9\r\n").replace('\n', "\r\n"),
            Some(5),
            "out of range",
        ),
        (
            "vcomment.obj",
            "v 0 0 0\nv 1 0 # x\nv 0 1 0\nf 1 2 3\n".into(),
            Some(2),
            "expected x y z",
        ),
        (
            "fcomment.obj",
            format!("{TRI}f 1 2 # 3\n"),
            Some(4),
            "at least 3",
        ),
        (
            "scomment.obj",
            format!("{TRI}s smooth\nf 1 2 3\n"),
            Some(4),
            "smoothing group",
        ),
        (
            "continued.obj",
            format!("{TRI}f 1 \\\n 2 \\\n 9\n"),
            Some(4),
            "vertex index 9 is out of range",
        ),
        (
            "w0.obj",
            "v 0 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            Some(1),
            "non-zero",
        ),
        (
            "slots.obj",
            format!("{TRI}f 1 2///1 3\n"),
            Some(4),
            "expected v, v/vt",
        ),
        ("vt1.obj", format!("{TRI}vt 10\nf 1 2 3\n"), Some(4), "u v"),
        (
            "usemtl.obj",
            format!("{TRI}usemtl\nf 1 2 3\n"),
            Some(4),
            "material name",
        ),
        (
            "line.obj",
            format!("{TRI}l 1 -9\nf 1 2 3\n"),
            Some(4),
            "reaches before",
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
fn analytic_tolerated_syntax_loads() {
    // Leading blanks, tabs, CRLF, comment lines, `v//vn` and `v/vt/vn` corners, a w component.
    // Materials are not read, polylines are dropped.
    let text = "mtllib missing.mtl\r\n  v 0 0 0\r\n# c\r\nv\t1 0 0\r\nv 0 2 0 2\r\nvt 0 0\r\n\
                vn 0 0 1\r\nusemtl red\r\nl 1 2 3\r\nf 1/1/1 2//1 +3/1/-1\r\nl 3 1\r\n";
    let l = load_obj(&temp("syntax.obj", text)).unwrap();
    assert_eq!(l.mesh.face_count(), 1);
    assert_eq!(l.mesh.indices.len(), 3);
    assert!(
        l.mesh.positions.contains(&glam::Vec3::Y),
        "w divides: (0, 2, 0) / 2"
    );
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

/// A unit sphere translated far from the origin keeps its faces: the zero-area test is relative
/// to each face's own size about its own corner, so only faces whose f32 corners rounding made
/// exactly collinear (none at 10⁵, a few pole slivers at 10⁶) count, not all of them.
#[test]
fn analytic_translated_sphere_keeps_its_faces() {
    use shadelab_mesh::normals::count_zero_area_faces;
    let g = generate("uv-sphere-32x16").unwrap();
    assert_eq!(count_zero_area_faces(&g.mesh), 0);
    for offset in [1e5f32, 1e6] {
        let mut m = g.mesh.clone();
        for p in &mut m.positions {
            *p += glam::Vec3::splat(offset);
        }
        let collinear = m
            .faces()
            .filter(|f| {
                let q: Vec<glam::DVec3> = f
                    .iter()
                    .map(|&i| m.positions[i as usize].as_dvec3())
                    .collect();
                (1..q.len() - 1).all(|k| (q[k] - q[0]).cross(q[k + 1] - q[0]) == glam::DVec3::ZERO)
            })
            .count();
        let zero = count_zero_area_faces(&m);
        assert!(
            zero <= collinear + m.face_count() / 100,
            "offset {offset}: {zero} zero-area, {collinear} collinear of {}",
            m.face_count()
        );
    }
}
