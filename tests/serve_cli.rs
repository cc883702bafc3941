//! The explorer's answers are the CLI's: for views over generators, shading models,
//! interpolations, rotations, lights and projections, the page's image (from `/api/view`) is the
//! bytes `shadelab render` writes for the exported scene (`/api/scene.toml` with its
//! `/api/mesh.obj`), and every number of its measures is the value `shadelab analyze … --json`
//! gives for that scene. The silhouette, which a scene file cannot carry the exact surface for, is
//! compared with `analyze silhouette GENERATOR` in the view both share.

mod serve_common;

use serde_json::Value;
use serve_common::{assert_page_equals_cli, assert_summary, cli_truth, scratch, unbase64};
use shadelab_serve::view::Catalog;
use shadelab_serve::{App, Request};

const HOST: &str = "127.0.0.1:8017";

fn app() -> App {
    let mut app = App::new(Catalog::default());
    app.allow_address(HOST.parse().unwrap());
    app
}

fn get(app: &App, target: &str) -> (u16, Vec<u8>) {
    let r = app.handle(&Request::get(target, HOST));
    (r.status, r.body)
}

fn view(app: &App, query: &str) -> Value {
    let (status, body) = get(app, &format!("/api/view?{query}"));
    assert_eq!(status, 200, "{query}: {}", String::from_utf8_lossy(&body));
    serde_json::from_slice(&body).expect("JSON")
}

#[test]
fn the_page_shows_what_the_cli_gives_for_the_exported_scene() {
    let app = app();
    for (k, q) in [
        "",
        "mesh=uv-sphere-48x24&shading=phong&rot=20&light=0.3,0.4,0.87",
        "mesh=uv-sphere-24x12&shading=flat&fov=0&row=200&ppd=30",
        "mesh=plane-8x8&interp=affine&fov=70&rot=-35&light=0,1,0.2&w=320&h=240",
        "mesh=t-junction-patch&shading=gouraud&w=300&h=200",
        "mesh=cylinder-16-capped&polygons=scanline&specular=blinn-phong&n=80&rot=45",
    ]
    .iter()
    .enumerate()
    {
        let v = view(&app, q);
        let (status, toml) = get(&app, &format!("/api/scene.toml?{q}"));
        assert_eq!(status, 200);
        let (status, obj) = get(&app, &format!("/api/mesh.obj?{q}"));
        assert_eq!(status, 200);
        let toml = String::from_utf8(toml).unwrap();
        let mesh_file = format!("{}.obj", v["mesh"].as_str().unwrap());
        let ppd = v["query"]
            .as_str()
            .unwrap()
            .split('&')
            .find_map(|p| p.strip_prefix("ppd="))
            .unwrap()
            .parse::<f64>()
            .unwrap();
        let truth = cli_truth(
            &scratch(&format!("cli-{k}")),
            &toml,
            Some((&mesh_file, std::str::from_utf8(&obj).unwrap())),
            ppd,
        );
        let png = unbase64(v["png"].as_str().unwrap());
        assert_page_equals_cli(&v["measures"], &png, &truth);
    }
}

#[test]
fn the_silhouette_is_the_cli_silhouette_in_the_shared_view() {
    let app = app();
    for (q, args) in [
        (
            "mesh=uv-sphere-64x32&fov=40",
            vec!["--width", "640", "--height", "480", "--fovy-deg", "40"],
        ),
        (
            "mesh=uv-sphere-12x6&fov=0&w=400&h=300",
            vec!["--width", "400", "--height", "300"],
        ),
    ] {
        let v = view(&app, q);
        let name = v["mesh"].as_str().unwrap().to_string();
        let mut all = vec![
            "-q",
            "analyze",
            "silhouette",
            &name,
            "--no-sweep",
            "--no-coverage",
            "--json",
            "-",
        ];
        all.extend(args);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(&all)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let cli: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_summary("silhouette", &v["measures"]["silhouette"], &cli, &[]);
        // A sweep point gives the same silhouette without the image.
        let point = view(&app, &format!("{q}&only=silhouette"));
        assert_eq!(point["silhouette"], v["measures"]["silhouette"]);
        assert!(point.get("png").is_none());
    }
}

#[test]
fn measures_change_with_the_controls() {
    let app = app();
    let base = view(&app, "shading=gouraud");
    let phong = view(&app, "shading=phong");
    assert_ne!(base["png"], phong["png"]);
    let fine = view(&app, "mesh=uv-sphere-128x64&only=silhouette");
    let coarse = view(&app, "mesh=uv-sphere-16x8&only=silhouette");
    let dev = |v: &Value| v["silhouette"]["max_deviation_px"].as_f64().unwrap();
    assert!(
        dev(&coarse) > 4.0 * dev(&fine),
        "{} {}",
        dev(&coarse),
        dev(&fine)
    );
    let lit = view(&app, "light=0.6,0.2,0.77");
    assert_ne!(base["png"], lit["png"]);
    let turned = view(&app, "rot=3");
    assert_ne!(base["png"], turned["png"]);
}

/// Files named on the command line: an OBJ is shown with the page's camera and light and its
/// exported scene names the file itself (the CLI reads it there); a scene file is shown with its
/// own camera and lights under the page's shading, and is its own export.
#[test]
fn files_named_on_the_command_line_are_served_and_the_obj_exports() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let catalog = Catalog::load(&[
        root.join("tests/scenes/icosphere1.obj"),
        root.join("tests/scenes/sphere.toml"),
    ])
    .expect("loads");
    let mut app = App::new(catalog);
    app.allow_address(HOST.parse().unwrap());
    let q = "mesh=file0&shading=phong&rot=30&w=320&h=240";
    let v = view(&app, q);
    assert_eq!(v["mesh"], "icosphere1.obj");
    let (status, toml) = get(&app, &format!("/api/scene.toml?{q}"));
    assert_eq!(status, 200);
    let toml = String::from_utf8(toml).unwrap();
    assert!(toml.contains("icosphere1.obj"), "{toml}");
    assert_eq!(get(&app, &format!("/api/mesh.obj?{q}")).0, 404);
    let truth = cli_truth(&scratch("cli-file"), &toml, None, 60.0);
    assert_page_equals_cli(
        &v["measures"],
        &unbase64(v["png"].as_str().unwrap()),
        &truth,
    );
    let scene = view(&app, "mesh=file1&shading=flat&w=200&h=150");
    assert_eq!(scene["mesh"], "sphere.toml");
    assert_eq!(
        (scene["width"].as_u64(), scene["height"].as_u64()),
        (Some(200), Some(150))
    );
    assert_eq!(get(&app, "/api/scene.toml?mesh=file1").0, 404);
    let (status, body) = get(&app, "/api/view?mesh=file2");
    assert_eq!(status, 400, "{}", String::from_utf8_lossy(&body));
    let e = Catalog::load(&[root.join("tests/scenes/missing.obj")]).unwrap_err();
    assert!(format!("{e:#}").contains("missing.obj"), "{e:#}");
}

/// The rotation sweep (`/api/rotation`) is the report `shadelab analyze rotation SCENE --json`
/// gives for the exported scene: every summary field, the per-mode figures and the warnings, at
/// full precision; its progress ends at every frame of the three modes.
#[test]
fn the_rotation_sweep_is_the_cli_rotation_range_of_the_exported_scene() {
    let app = app();
    for (k, q) in [
        "mesh=plane-4x4&w=160&h=120&rot=20&light=0.2,0.3,0.9",
        "mesh=uv-sphere-12x6&w=200&h=150&fov=0&shading=phong",
    ]
    .iter()
    .enumerate()
    {
        let (status, body) = get(&app, &format!("/api/rotation?{q}"));
        assert_eq!(status, 200, "{q}: {}", String::from_utf8_lossy(&body));
        let v: Value = serde_json::from_slice(&body).unwrap();
        let progress = app.rotation_progress();
        assert_eq!(progress["running"], false);
        assert_eq!(progress["done"], progress["total"]);
        assert_eq!(
            progress["total"].as_u64(),
            Some(3 * analyze_rotation::Config::DEFAULT.angles as u64)
        );
        let (_, toml) = get(&app, &format!("/api/scene.toml?{q}"));
        let (_, obj) = get(&app, &format!("/api/mesh.obj?{q}"));
        let dir = scratch(&format!("rotation-{k}"));
        std::fs::write(dir.join("view.toml"), toml).unwrap();
        std::fs::write(
            dir.join(format!("{}.obj", v["mesh"].as_str().unwrap())),
            obj,
        )
        .unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(["-q", "analyze", "rotation"])
            .arg(dir.join("view.toml"))
            .args(["--json", "-"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let cli: Value = serde_json::from_slice(&o.stdout).unwrap();
        let page = &v["rotation"];
        assert!(
            page["modes"].as_array().is_some_and(|m| m.len() == 3),
            "{page}"
        );
        assert_summary("rotation", page, &cli, &["input"]);
    }
}

/// A rotation sweep in progress stops (409) when the page's cancel button asks, and when a newer
/// sweep starts, which then runs to its end.
#[test]
fn a_rotation_sweep_is_stopped_by_cancel_and_by_a_newer_sweep() {
    // Large enough that a sweep takes seconds in a test build: it is still running when stopped.
    const LONG: &str = "/api/rotation?mesh=uv-sphere-64x32&w=960&h=720";
    let app = std::sync::Arc::new(app());
    let started = |app: &std::sync::Arc<App>| {
        let a = app.clone();
        let run = std::thread::spawn(move || get(&a, LONG));
        // Wait until it has rendered its first frame.
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(300);
        loop {
            let p = app.rotation_progress();
            if p["running"] == true && p["done"].as_u64() >= Some(1) {
                break;
            }
            assert!(
                std::time::Instant::now() < deadline,
                "the sweep never started"
            );
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        run
    };
    let first = started(&app);
    let (status, body) = get(&app, "/api/rotation/cancel");
    assert_eq!(status, 200);
    let cancelled: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(cancelled["cancelled"], true);
    let (status, body) = first.join().unwrap();
    assert_eq!(status, 409, "{}", String::from_utf8_lossy(&body));
    let p = app.rotation_progress();
    assert_eq!(p["running"], false);
    assert!(p["done"].as_u64() < p["total"].as_u64(), "{p}");

    let first = started(&app);
    let (status, body) = get(&app, "/api/rotation?mesh=plane-2x2&w=64&h=48");
    assert_eq!(status, 200, "{}", String::from_utf8_lossy(&body));
    assert_eq!(first.join().unwrap().0, 409);
    let p = app.rotation_progress();
    assert_eq!(
        (p["running"].clone(), p["done"].clone()),
        (Value::Bool(false), p["total"].clone())
    );
}
