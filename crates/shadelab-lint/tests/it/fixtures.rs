//! Meshes without T-junctions lint without a `t-junction` finding: the committed fixtures (the
//! scanned bunny included) and every generator except the T-junction patch.

use shadelab_core::Mesh;
use shadelab_lint::{Check, LintConfig, lint};
use std::path::PathBuf;

fn fixtures_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/meshes")
}

fn conforming_meshes() -> Vec<(String, Mesh)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(fixtures_dir()).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.extension().is_some_and(|e| e == "obj") && !name.starts_with("t-junction") {
            out.push((name, shadelab_mesh::obj::load_obj(&path).unwrap().mesh));
        }
    }
    assert!(
        out.iter().any(|(n, _)| n.starts_with("bunny")),
        "the bunny fixture is present"
    );
    for &name in shadelab_mesh::generate::EXAMPLE_NAMES {
        if name != "t-junction-patch" {
            out.push((
                name.to_string(),
                shadelab_mesh::generate::generate(name).unwrap().mesh,
            ));
        }
    }
    out
}

#[test]
fn analytic_conforming_fixtures_and_generators_have_no_t_junction() {
    for (name, mesh) in conforming_meshes() {
        let l = lint(&mesh, &LintConfig::default());
        assert!(
            l.counts.iter().all(|c| c.check != Check::TJunction),
            "{name}: {:?}",
            l.counts
        );
    }
}
