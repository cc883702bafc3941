//! `shadelab analyze mach-bands` end to end: the flat cylinder scene's jumps against the closed
//! form, a bare generator mesh with plots, and refusal of bad input.

#[macro_use]
mod support;

use std::f64::consts::TAU;
use std::path::Path;

/// Float buffers: the required bound on every C0 jump of a flat-shaded facet edge.
const C0_TOL: f64 = 1e-4;

analyze_cli_helpers!("mach-bands", "cli_analyze_mach_bands");

/// fixtures/scenes/flat-cylinder.toml: 320×240, orthographic height 3 (80 px per unit, centre
/// x = 160), light toward (0.5, 0, 1), k_d = 1, no ambient. Facet k of 16 spans longitudes
/// 2πk/16 … 2π(k+1)/16 and has I_k = max(0, cos(φ_k+½ − θ_L)).
#[test]
fn cli_flat_cylinder_scene_jumps_equal_the_closed_form() {
    let j = json_of(&["fixtures/scenes/flat-cylinder.toml"], "flat.json");
    assert_eq!(j["shading"], "flat");
    let theta_l = 1.0f64.atan2(0.5);
    let facet = |k: f64| ((k + 0.5) * TAU / 16.0 - theta_l).cos().max(0.0);
    let edges = j["edges"].as_array().unwrap();
    assert_eq!(edges.len(), 7, "the 7 interior edges facing the viewer");
    let mut worst: f64 = 0.0;
    for e in edges {
        // The OBJ numbers vertices in its own order: find the longitude from the screen x.
        let x = e["screen"][0][0].as_f64().unwrap();
        let phi = ((x - 160.0) / 80.0).clamp(-1.0, 1.0).acos();
        let k = (phi / (TAU / 16.0)).round();
        let expected = (facet(k) - facet(k - 1.0)).abs();
        let (lo, hi) = (e["c0_min"].as_f64().unwrap(), e["c0_max"].as_f64().unwrap());
        assert!(lo * hi > 0.0, "one sign per edge: {e}");
        for v in [lo.abs(), hi.abs()] {
            worst = worst.max((v - expected).abs());
        }
    }
    assert!(worst <= C0_TOL, "worst C0 error {worst:e}");
    for key in [
        "c0_jump_max",
        "c0_jump_mean",
        "c1_jump_max",
        "c1_jump_mean",
        "perceived_band_max",
    ] {
        assert!(j[key].as_f64().is_some(), "{key} missing");
    }
    assert!(
        j["c1_jump_max"].as_f64().unwrap() < 1e-6,
        "flat: no slope jumps"
    );
}

#[test]
fn cli_generator_mesh_writes_json_and_plots() {
    let plots = tmp("plots");
    let j = json_of(
        &[
            "cylinder-12",
            "--width",
            "160",
            "--height",
            "160",
            "--light-from",
            "0.17,0,0.98",
            "--ppd",
            "40",
            "--plots",
            plots.to_str().unwrap(),
        ],
        "gouraud.json",
    );
    assert_eq!(j["shading"], "gouraud");
    assert!(j["edges"].as_array().unwrap().len() >= 4);
    assert!(j["c1_jump_max"].as_f64().unwrap() > 0.0);
    assert!(
        j["c0_jump_max"].as_f64().unwrap() < 1e-3,
        "Gouraud is continuous"
    );
    assert_eq!(j["config"]["ppd"], 40.0);
    for f in [
        "mach_profile.png",
        "mach_profile.svg",
        "mach_c0_map.png",
        "mach_c1_map.png",
        "mach_band_map.png",
    ] {
        assert!(plots.join(f).is_file(), "{f} written");
    }
}

#[test]
fn cli_bad_input_is_refused_with_a_clear_message() {
    refused(&["no-such-mesh"], &["no-such-mesh", "generator"]);
    refused(&["cylinder-2"], &["at least 3"]);
    refused(&["cylinder-8", "--ppd", "nan"], &["--ppd"]);
    refused(&["cylinder-8", "--ppd", "0"], &["--ppd"]);
    refused(&["cylinder-8", "--fit-pixels", "1"], &["--fit-pixels"]);
    refused(&["cylinder-8", "--signal", "hue"], &["--signal"]);
    refused(&["cylinder-8", "--shading", "toon"], &["--shading"]);
    refused(&["cylinder-8", "--light-from", "nan,0,1"], &["finite"]);
    refused(
        &["cylinder-8", "--light-from", "0,0,0"],
        &["--light-from", "zero"],
    );
    refused(
        &[
            "cylinder-8",
            "--center-arcmin",
            "5",
            "--surround-arcmin",
            "2",
        ],
        &["--surround-arcmin"],
    );
    // The scalar signal needs scalars; the plane of the generator has none.
    refused(&["cylinder-8", "--signal", "scalar"], &["scalar"]);
    // A scene without lights.
    let scene = tmp("unlit.toml");
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/meshes/cylinder-16.obj");
    std::fs::write(
        &scene,
        format!(
            "[image]\nwidth = 64\nheight = 64\n[camera]\nprojection = \"orthographic\"\n\
             eye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\northo_height = 3.0\n\
             [materials.m]\nkd = 1.0\n[[nodes]]\nname = \"c\"\nmesh = {:?}\nmaterial = \"m\"\n",
            mesh.to_str().unwrap()
        ),
    )
    .unwrap();
    refused(&[scene.to_str().unwrap()], &["no lights"]);
    // Never overwrite the input.
    let before = std::fs::read(Path::new("fixtures/scenes/flat-cylinder.toml")).unwrap();
    refused(
        &[
            "fixtures/scenes/flat-cylinder.toml",
            "--json",
            "fixtures/scenes/flat-cylinder.toml",
        ],
        &[],
    );
    assert_eq!(
        std::fs::read(Path::new("fixtures/scenes/flat-cylinder.toml")).unwrap(),
        before
    );
}
