//! CLI tests of the mesh subcommands: `fixtures`, `mesh-info`, `normals`.

#[macro_use]
mod support;

use std::path::Path;

cli_basics!("cli_mesh");

fn info(path: &Path) -> serde_json::Value {
    let o = shadelab(&["mesh-info", s(path), "--json", "-"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn cli_fixtures_match_the_committed_folder_and_their_scenes_load() {
    let out = temp_dir("fixtures");
    let o = shadelab(&["fixtures", "--out", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for sub in ["meshes", "scenes"] {
        for e in std::fs::read_dir(out.join(sub)).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_str().unwrap();
            let committed = std::fs::read(fixture(&format!("{sub}/{name}")))
                .unwrap_or_else(|_| panic!("fixtures/{sub}/{name} is committed"));
            assert_eq!(
                std::fs::read(&p).unwrap(),
                committed,
                "fixtures/{sub}/{name} is up to date"
            );
            if sub == "scenes" {
                shadelab_scene::load_scene(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
        }
    }
}

#[test]
fn cli_mesh_info_counts_the_t_junction_patch_and_the_bunny() {
    let t = info(&fixture("meshes/t-junction-patch.obj"));
    for (k, v) in [
        ("vertices", 8),
        ("faces", 3),
        ("triangles", 6),
        ("zero_area_faces", 0),
        ("boundary_edges", 10),
        ("non_manifold_edges", 0),
        ("duplicate_vertices", 0),
        ("t_junctions", 1),
    ] {
        assert_eq!(t[k], v, "{k}");
    }
    assert_eq!(t["t_junction_list"][0]["t"], 0.5);
    let b = info(&fixture("meshes/bunny.obj"));
    assert_eq!(b["vertices"], 1839);
    assert_eq!(b["triangles"], 3674);
    assert_eq!(b["t_junctions"], 0);
    let text = shadelab(&["mesh-info", s(&fixture("meshes/cube.obj"))]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("T-junctions         0"));
}

#[test]
fn cli_mesh_info_rejects_a_bad_file_naming_the_line() {
    let d = temp_dir("bad");
    let p = d.join("bad.obj");
    std::fs::write(&p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    let o = shadelab(&["mesh-info", s(&p)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("{}:4:", p.display())), "{err}");
    assert!(err.contains("out of range"), "{err}");
}

#[test]
fn cli_normals_rewrites_and_refuses_to_overwrite_its_input() {
    let d = temp_dir("normals");
    let input = d.join("cube.obj");
    std::fs::copy(fixture("meshes/cube.obj"), &input).unwrap();
    let before = std::fs::read(&input).unwrap();
    let o = shadelab(&[
        "normals",
        s(&input),
        "--weighting",
        "angle",
        "-o",
        s(&input),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(std::fs::read(&input).unwrap(), before, "input untouched");

    let out = d.join("cube-creased.obj");
    let o = shadelab(&[
        "normals",
        s(&input),
        "--weighting",
        "area",
        "--crease-deg",
        "30",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m = shadelab_mesh::obj::load_obj(&out).unwrap().mesh;
    assert_eq!(m.positions.len(), 24, "crease splits every corner in three");

    for (flags, needle) in [
        (vec!["--weighting", "cosine"], "--weighting"),
        (
            vec!["--weighting", "angle", "--crease-deg", "200"],
            "--crease-deg",
        ),
    ] {
        let mut args = vec!["normals", s(&input)];
        args.extend(flags);
        args.extend(["-o", s(&out)]);
        let o = shadelab(&args);
        assert!(!o.status.success());
        assert!(String::from_utf8_lossy(&o.stderr).contains(needle));
    }
}
