//! CLI tests of OBJ files as exporters write them (fixtures/obj-dialects), run as a user would:
//! `shadelab lint`, `mesh-info` and `analyze normals` on each dialect.

#[macro_use]
mod support;

cli_basics!("cli_obj_dialects");

fn dialect(name: &str) -> std::path::PathBuf {
    fixture(&format!("obj-dialects/{name}"))
}

fn lint_json(name: &str) -> serde_json::Value {
    let p = dialect(name);
    let o = shadelab(&["lint", s(&p), "--json", "-"]);
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{name}: {e}: {}", text(&o)))
}

fn count(v: &serde_json::Value, check: &str) -> u64 {
    v["counts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["check"] == check)
        .map_or(0, |c| c["count"].as_u64().unwrap())
}

#[test]
fn cli_every_dialect_loads_and_lints_without_false_welds() {
    for name in [
        "blender-cube-flat.obj",
        "maya-groups.obj",
        "max-smoothing.obj",
        "scanner-crlf.obj",
        "partial-vn.obj",
        "s-off-cube.obj",
    ] {
        let v = lint_json(name);
        assert_eq!(count(&v, "invalid-input"), 0, "{name}: {v}");
        assert_eq!(count(&v, "duplicate-vertex"), 0, "{name}: {v}");
        assert_eq!(count(&v, "inconsistent-winding"), 0, "{name}: {v}");
    }
}

#[test]
fn cli_lint_names_the_files_records_and_lines() {
    let p = dialect("flipped-face.obj");
    let o = shadelab(&["lint", s(&p)]);
    let out = text(&o);
    assert!(
        out.contains("warning[inconsistent-winding]: faces 1 and 2 both run edge 1–3"),
        "{out}"
    );
    assert!(out.contains("flipped-face.obj:5 (face 1)"), "{out}");
    let v = lint_json("flipped-face.obj");
    let f = &v["findings"].as_array().unwrap()[0];
    assert_eq!(f["line"], 5, "{v}");
    assert_eq!(f["face_numbers"], serde_json::json!([1, 2]));
}

#[test]
fn cli_polygon_and_collapsed_face_checks() {
    assert_eq!(
        count(&lint_json("concave-pentagon.obj"), "non-convex-face"),
        1
    );
    assert_eq!(count(&lint_json("warped-quad.obj"), "non-planar-face"), 1);
    let v = lint_json("collapsed-face.obj");
    assert_eq!(count(&v, "non-manifold-edge"), 0, "{v}");
    let p = dialect("collapsed-face.obj");
    let o = shadelab(&["mesh-info", s(&p), "--json", "-"]);
    let m: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(m["non_manifold_edges"], 0);
}

#[test]
fn cli_mesh_info_counts_winding_conflicts() {
    let p = dialect("flipped-face.obj");
    let o = shadelab(&["mesh-info", s(&p), "--json", "-"]);
    let m: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(m["inconsistent_winding_edges"], 1, "{m}");
    let o = shadelab(&["mesh-info", s(&dialect("maya-groups.obj")), "--json", "-"]);
    let m: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(m["inconsistent_winding_edges"], 0, "{m}");
    assert_eq!(m["duplicate_vertices"], 0, "{m}");
}

#[test]
fn cli_partial_normals_warn_and_computed_ones_are_not_given() {
    let o = shadelab(&["lint", s(&dialect("partial-vn.obj"))]);
    let out = text(&o);
    assert!(
        out.contains("1 of 3 faces have corners without a normal"),
        "{out}"
    );
    let o = shadelab(&["analyze", "normals", s(&dialect("s-off-cube.obj"))]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(!out.contains("vertex normals: given"), "{out}");
    assert!(out.contains("computed by the loader"), "{out}");
    let o = shadelab(&["analyze", "normals", s(&dialect("blender-cube-flat.obj"))]);
    assert!(text(&o).contains("vertex normals: given"), "{}", text(&o));
}

/// A concave pentagon (a square with a notch) renders with the same covered pixels triangulated
/// (ear clipping) as by the scanline walk; its fan would also cover the notch.
#[test]
fn cli_concave_polygon_is_triangulated_inside_its_outline() {
    let dir = temp_dir("concave");
    std::fs::copy(
        dialect("concave-pentagon.obj"),
        dir.join("concave-pentagon.obj"),
    )
    .unwrap();
    let covered = |polygons: &str| -> u64 {
        let scene = dir.join(format!("{polygons}.toml"));
        std::fs::write(
            &scene,
            format!(
                "[image]\nwidth = 64\nheight = 64\n\n[camera]\neye = [0.0, 0.0, 5.0]\n\
                 target = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfovy_deg = 40.0\n\n\
                 [shading]\npolygons = \"{polygons}\"\n\n[[lights]]\ntype = \"directional\"\n\
                 to_light = [0.0, 0.0, 1.0]\nintensity = 1.0\n\n[materials.m]\nkd = 0.8\n\n\
                 [[nodes]]\nname = \"p\"\nmesh = \"concave-pentagon.obj\"\nmaterial = \"m\"\n"
            ),
        )
        .unwrap();
        let png = dir.join(format!("{polygons}.png"));
        let o = shadelab(&["render", s(&scene), "-o", s(&png), "--stats-json", "-"]);
        assert!(o.status.success(), "{polygons}: {}", text(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["covered_pixels"].as_u64().expect("covered_pixels")
    };
    let (tri, scan) = (covered("triangulate"), covered("scanline"));
    assert_eq!(tri, scan, "triangulated {tri} px, scanline {scan} px");
    assert!(tri > 0);
}
