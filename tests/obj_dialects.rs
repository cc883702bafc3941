//! OBJ files as exporters write them (fixtures/obj-dialects), read by the library: what each
//! dialect's records mean for the mesh, its normals and the lint.

use glam::Vec3;
use shadelab_lint::{Check, LintConfig, lint_obj};
use shadelab_mesh::obj::{LoadedObj, NormalsSource, load_obj, obj_to_string, parse_obj};
use shadelab_mesh::topology::{TopologyOptions, topology};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/obj-dialects")
        .join(name)
}

fn load(name: &str) -> LoadedObj {
    load_obj(&fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn count(l: &LoadedObj, check: Check) -> usize {
    let r = lint_obj(l, &LintConfig::default());
    r.counts
        .iter()
        .find(|c| c.check == check)
        .map_or(0, |c| c.count)
}

#[test]
fn blender_flat_cube_keeps_one_normal_per_face() {
    let l = load("blender-cube-flat.obj");
    assert_eq!(l.normals, NormalsSource::FromFile);
    assert_eq!(l.mesh.face_count(), 6);
    // Each corner has its face's normal: 8 records, 3 normals each.
    assert_eq!(l.mesh.positions.len(), 24);
    for f in 0..6 {
        let u = l.mesh.face_normal_unnormalized(f).normalize();
        for &v in l.mesh.face(f) {
            assert!((l.mesh.normals[v as usize] - u).length() < 1e-6, "face {f}");
        }
    }
    // The record map points every copy at its `v` record and line (records start on line 5).
    for (v, &r) in l.vertex_records.iter().enumerate() {
        assert_eq!(l.mesh.positions[v], {
            let m = l.record_mesh();
            m.positions[r as usize]
        });
        assert_eq!(l.vertex_line(v as u32), r + 5);
    }
    assert_eq!(l.face_lines, vec![25, 26, 27, 28, 29, 30]);
    assert_eq!(count(&l, Check::DuplicateVertex), 0);
    assert_eq!(count(&l, Check::InconsistentWinding), 0);
    assert_eq!(count(&l, Check::BoundaryLoop), 0);
}

#[test]
fn maya_groups_do_not_split_the_surface() {
    let l = load("maya-groups.obj");
    assert_eq!(l.normals, NormalsSource::ComputedAreaWeighted);
    // One vertex per `v` record: neither `g` nor `vt` splits one.
    assert_eq!(l.mesh.positions.len(), 8);
    assert_eq!(l.vertex_records, (0..8).collect::<Vec<u32>>());
    let t = topology(&l.mesh, &TopologyOptions::default());
    assert_eq!((t.boundary_edges, t.duplicate_vertices), (0, 0));
    assert_eq!(t.inconsistent_winding_edges, 0);
    // Smooth over the whole cube (one group): each corner normal is the diagonal.
    for (v, n) in l.mesh.normals.iter().enumerate() {
        let p = l.mesh.positions[v];
        assert!((n.dot(p.normalize()) - 1.0).abs() < 1e-6, "vertex {v}: {n}");
    }
    assert_eq!(count(&l, Check::DuplicateVertex), 0);
    assert_eq!(count(&l, Check::SplitVertex), 0);
}

#[test]
fn max_smoothing_groups_comments_continuations_and_relative_indices() {
    let l = load("max-smoothing.obj");
    assert_eq!(l.mesh.face_count(), 2);
    // `v 1.0 0.0 \` continued onto the next line.
    assert_eq!(l.record_mesh().positions[5], Vec3::new(1.0, 0.0, -1.0));
    // Records 1 and 2 are in both groups: two copies each, one normal per group.
    assert_eq!(l.mesh.positions.len(), 8);
    let top = l.mesh.face(0);
    let side = l.mesh.face(1);
    for &v in top {
        assert_eq!(l.mesh.normals[v as usize], Vec3::Z);
    }
    for &v in side {
        assert_eq!(l.mesh.normals[v as usize], Vec3::NEG_Y);
    }
    // The copies are one record each: a split, not a duplicate, and the edge is shared.
    assert_eq!(count(&l, Check::DuplicateVertex), 0);
    assert_eq!(count(&l, Check::InconsistentWinding), 0);
    assert_eq!(l.face_lines, vec![20, 22]);
    assert_eq!(l.record_lines[5], 14);
}

#[test]
fn scanner_crlf_with_colours() {
    let l = load("scanner-crlf.obj");
    assert_eq!(l.mesh.positions.len(), 4);
    assert_eq!(l.mesh.positions[2], Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(l.face_lines, vec![6, 7]);
    assert!(l.mesh.normals.iter().all(|&n| n == Vec3::Z));
}

#[test]
fn partial_normals_are_kept_and_the_rest_computed() {
    let l = load("partial-vn.obj");
    assert_eq!(l.normals, NormalsSource::Partial { computed_faces: 1 });
    assert_eq!(l.warnings.len(), 1);
    assert!(l.warnings[0].contains("1 of 3 faces"), "{:?}", l.warnings);
    // The third face is in the xy plane too: its computed normals are +z.
    assert!(
        l.mesh
            .normals
            .iter()
            .all(|&n| (n - Vec3::Z).length() < 1e-6)
    );
    // Records 2 and 3 carry the file's normal in faces 1–2 and a computed one in face 3.
    assert_eq!(l.mesh.positions.len(), 7);
}

#[test]
fn s_off_gives_facet_normals() {
    let l = load("s-off-cube.obj");
    assert_eq!(l.normals, NormalsSource::ComputedAreaWeighted);
    assert_eq!(l.mesh.positions.len(), 24);
    for f in 0..6 {
        let u = l.mesh.face_normal_unnormalized(f).normalize();
        for &v in l.mesh.face(f) {
            assert!((l.mesh.normals[v as usize] - u).length() < 1e-6, "face {f}");
        }
    }
    // The same text without `s off` is smooth: 8 vertices, diagonal normals.
    let text = std::fs::read_to_string(fixture("s-off-cube.obj")).unwrap();
    let smooth = parse_obj(
        text.replace("s off\n", "").as_bytes(),
        Path::new("smooth.obj"),
    )
    .unwrap();
    assert_eq!(smooth.mesh.positions.len(), 8);
    assert_eq!(count(&l, Check::DuplicateVertex), 0);
    assert_eq!(count(&l, Check::InconsistentWinding), 0);
}

#[test]
fn polygon_checks() {
    let l = load("concave-pentagon.obj");
    assert_eq!(count(&l, Check::NonConvexFace), 1);
    assert_eq!(count(&l, Check::NonPlanarFace), 0);
    assert_eq!(l.mesh.face_triangles(0).len(), 3);
    let w = load("warped-quad.obj");
    assert_eq!(count(&w, Check::NonPlanarFace), 1);
    assert_eq!(count(&w, Check::NonConvexFace), 0);
    let b = load("blender-cube-flat.obj");
    assert_eq!(
        count(&b, Check::NonConvexFace) + count(&b, Check::NonPlanarFace),
        0
    );
}

#[test]
fn flipped_face_is_reported_and_counted() {
    let l = load("flipped-face.obj");
    let r = lint_obj(&l, &LintConfig::default());
    let f = r
        .findings
        .iter()
        .find(|f| f.check == Check::InconsistentWinding)
        .unwrap();
    assert_eq!(f.face_numbers, vec![1, 2]);
    assert_eq!(f.vertex_records, vec![1, 3]);
    assert_eq!(f.line, Some(5));
    let t = topology(&l.mesh, &TopologyOptions::default());
    assert_eq!(t.inconsistent_winding_edges, 1);
}

#[test]
fn collapsed_face_is_not_a_third_face_and_counts_agree() {
    let l = load("collapsed-face.obj");
    let t = topology(&l.mesh, &TopologyOptions::default());
    assert_eq!(t.non_manifold_edges, 0);
    assert_eq!(t.collapsed_faces, 1);
    assert_eq!(count(&l, Check::NonManifoldEdge), t.non_manifold_edges);
}

#[test]
fn vertex_references_are_the_files_records() {
    // Record 2 is used first by no face; records are numbered as in the file all the same.
    let text = "v 9 9 9\nv 0 0 0\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 3 4 5\nf 2 4 5\n";
    let l = parse_obj(text.as_bytes(), Path::new("dup.obj")).unwrap();
    let r = lint_obj(&l, &LintConfig::default());
    let d = r
        .findings
        .iter()
        .find(|f| f.check == Check::DuplicateVertex)
        .unwrap();
    // The later record (3, line 3) duplicates the earlier one (2), by the file's numbers.
    assert_eq!(d.vertex_records, vec![3, 2]);
    assert_eq!(d.line, Some(3));
    assert!(
        d.message.starts_with("vertex 3 duplicates vertex 2"),
        "{}",
        d.message
    );
    let json = serde_json::to_value(d).unwrap();
    assert_eq!(json["line"], 3);
    assert_eq!(json["vertex_records"], serde_json::json!([3, 2]));
}

#[test]
fn written_meshes_read_back_in_record_order() {
    let g = shadelab_mesh::generate::generate("uv-sphere-8x4").unwrap();
    let text = obj_to_string(&g.mesh);
    let l = parse_obj(text.as_bytes(), Path::new("s.obj")).unwrap();
    assert_eq!(l.mesh, g.mesh);
}
