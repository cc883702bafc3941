//! `shadelab analyze perspective` end to end: the receding quad against (√ρ − 1)/(√ρ + 1), zero
//! error orthographically, a bare mesh with plots, and bad input refused or warned about.

#[macro_use]
mod support;

/// The required accuracy on the maximum error.
const REQUIRED_TOL: f64 = 0.01;

analyze_cli_helpers!("perspective", "cli_analyze_perspective");

#[test]
fn cli_receding_quad_matches_the_closed_form() {
    for rho in [1.0f64, 2.0, 4.0, 16.0] {
        let v = json_of(
            &[
                &format!("receding-quad-{rho}"),
                "--width",
                "256",
                "--height",
                "256",
            ],
            &format!("q{rho}.json"),
        );
        let cf = (rho.sqrt() - 1.0) / (rho.sqrt() + 1.0);
        let max = v["max_error"].as_f64().unwrap();
        assert!((max - cf).abs() <= REQUIRED_TOL, "ρ = {rho}: {max} vs {cf}");
        assert!((v["max_rho"].as_f64().unwrap() - rho).abs() < 1e-4 * rho);
        assert!(v["mean_error"].as_f64().unwrap() <= max);
        let ortho = json_of(
            &[
                &format!("receding-quad-{rho}-ortho"),
                "--width",
                "128",
                "--height",
                "128",
            ],
            &format!("q{rho}o.json"),
        );
        assert_eq!(ortho["max_error"].as_f64(), Some(0.0), "ρ = {rho}");
    }
}

#[test]
fn cli_bare_mesh_with_plots() {
    let plots = tmp("plots");
    let v = json_of(
        &[
            "uv-sphere-16x8",
            "--fovy-deg",
            "90",
            "--view-from",
            "0.3,0.5,1",
            "--width",
            "160",
            "--height",
            "160",
            "--plots",
            plots.to_str().unwrap(),
        ],
        "sphere.json",
    );
    assert_eq!(v["bound_violations"].as_u64(), Some(0));
    assert!(v["max_error"].as_f64().unwrap() > 0.0);
    assert!(v["phong_normal_deg"]["max"].as_f64().unwrap() > 0.0);
    assert!(v["attribute"].as_str().unwrap().contains("eye depth"));
    assert!(!v["triangles"].as_array().unwrap().is_empty());
    for f in [
        "perspective_attribute_error.png",
        "perspective_gouraud_error.png",
        "perspective_phong_error.png",
        "perspective_normal_error_deg.png",
        "perspective_error_vs_rho.png",
        "perspective_error_vs_rho.svg",
    ] {
        assert!(plots.join(f).is_file(), "{f}");
    }
}

#[test]
fn cli_bad_input_is_refused_or_warned_about() {
    refused(&["receding-quad-0.5"], &["receding-quad-0.5", "≥ 1"]);
    refused(&["receding-quad-abc"], &["≥ 1"]);
    refused(&["receding-quad-4", "--fovy-deg", "30"], &["own camera"]);
    refused(&["no-such-generator"], &["no-such-generator"]);
    // A camera inside the mesh: a warning in the report, not a failure.
    let mesh = tmp("ball.obj");
    let m = shadelab_mesh::generate::generate("uv-sphere-16x8")
        .unwrap()
        .mesh;
    std::fs::write(&mesh, shadelab_mesh::obj::obj_to_string(&m)).unwrap();
    let scene = tmp("inside.toml");
    std::fs::write(
        &scene,
        "[image]\nwidth = 64\nheight = 64\n\n[camera]\neye = [0.1, 0.0, 0.0]\n\
         target = [0.1, 0.0, -1.0]\nfovy_deg = 80.0\nnear = 0.01\nfar = 10.0\n\n\
         [materials.m]\nkd = 0.8\n\n[[nodes]]\nname = \"ball\"\nmesh = \"ball.obj\"\n\
         material = \"m\"\n",
    )
    .unwrap();
    let v = json_of(&[scene.to_str().unwrap()], "inside.json");
    let w = v["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|w| w.as_str().unwrap().contains("inside the mesh")),
        "{w:?}"
    );
}
