//! Face culling (`Cull`, scene key `shading.cull`, `render --cull`; docs/model.md §2): a closed
//! mesh seen from outside gives the same image with back faces culled, bit for bit, while half its
//! primitives are never rasterized; culling front faces shows the inside over the same pixels; an
//! open mesh seen into shows that culling is not a no-op.

use shadelab_core::glam::Vec3;
use shadelab_core::{
    Cull, NO_PRIM, PolygonMode, RenderOptions, RenderOutput, Scene, Shading, render,
};
use shadelab_mesh::generate::generate;

#[path = "support/outside_view.rs"]
mod outside_view;

/// A perspective view of generator `mesh` from outside, lit by a point light and the ambient term.
fn scene(mesh: &str, eye: Vec3) -> Scene {
    outside_view::outside_view(generate(mesh).expect("generator").mesh, eye)
}

fn draw(s: &Scene, shading: Shading, polygons: PolygonMode, cull: Cull) -> RenderOutput {
    let opts = RenderOptions {
        shading,
        polygon_mode: polygons,
        cull,
        ..RenderOptions::DEFAULT
    };
    render(s, &opts).expect("render")
}

/// The face (of the instance) that owns each pixel, or `None` for the background.
fn owners(out: &RenderOutput) -> Vec<Option<(u32, u32)>> {
    out.fb
        .prim
        .iter()
        .map(|&p| {
            (p != NO_PRIM).then(|| {
                let pr = &out.primitives[p as usize];
                (pr.instance, pr.face)
            })
        })
        .collect()
}

fn bits(v: &[Vec3]) -> Vec<[u32; 3]> {
    v.iter().map(|c| c.to_array().map(f32::to_bits)).collect()
}

const CLOSED: [&str; 5] = [
    "uv-sphere-24x12",
    "icosphere-2",
    "torus-24x12",
    "cube",
    "cylinder-12-capped",
];

#[test]
fn back_face_culling_leaves_a_closed_mesh_seen_from_outside_unchanged() {
    for name in CLOSED {
        let s = scene(name, Vec3::new(1.5, 2.0, 4.0));
        for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            for polygons in [PolygonMode::Triangulate, PolygonMode::Scanline] {
                let all = draw(&s, shading, polygons, Cull::None);
                let culled = draw(&s, shading, polygons, Cull::Back);
                let what = format!("{name} {shading:?} {polygons:?}");
                assert_eq!(
                    bits(&all.fb.color),
                    bits(&culled.fb.color),
                    "{what}: colour"
                );
                assert_eq!(
                    all.fb.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
                    culled
                        .fb
                        .depth
                        .iter()
                        .map(|d| d.to_bits())
                        .collect::<Vec<_>>(),
                    "{what}: depth"
                );
                assert_eq!(
                    owners(&all),
                    owners(&culled),
                    "{what}: the face at each pixel"
                );
                assert_eq!(all.stats.facing_culled, 0, "{what}");
                // Seen from outside, roughly half of a closed mesh faces away.
                let submitted = culled.stats.triangles + culled.stats.scanline_polygons;
                let share = culled.stats.facing_culled as f64 / submitted as f64;
                assert!(
                    (0.3..0.7).contains(&share),
                    "{what}: {share} of primitives culled"
                );
                assert!(culled.primitives.len() < all.primitives.len(), "{what}");
            }
        }
    }
}

#[test]
fn front_face_culling_shows_the_inside_over_the_same_pixels() {
    for name in CLOSED {
        let s = scene(name, Vec3::new(1.5, 2.0, 4.0));
        let all = draw(&s, Shading::Gouraud, PolygonMode::Triangulate, Cull::None);
        let inside = draw(&s, Shading::Gouraud, PolygonMode::Triangulate, Cull::Front);
        let covered =
            |o: &RenderOutput| o.fb.prim.iter().map(|&p| p != NO_PRIM).collect::<Vec<_>>();
        // A closed mesh covers its silhouette twice, once by each side (tests/robust_raster.rs).
        assert_eq!(
            covered(&all),
            covered(&inside),
            "{name}: the same pixels covered"
        );
        let mut deeper = 0;
        for i in 0..all.fb.depth.len() {
            if all.fb.prim[i] != NO_PRIM {
                assert!(
                    inside.fb.depth[i] >= all.fb.depth[i],
                    "{name}: pixel {i} nearer"
                );
                deeper += (inside.fb.depth[i] > all.fb.depth[i]) as usize;
            }
        }
        assert!(deeper > 0, "{name}: the far side is seen");
    }
}

#[test]
fn culling_an_open_mesh_seen_into_changes_its_image() {
    // An open cylinder seen from above its rim: part of its inside (back faces) shows.
    let s = scene("cylinder-12", Vec3::new(0.5, 4.0, 2.0));
    let all = draw(&s, Shading::Gouraud, PolygonMode::Triangulate, Cull::None);
    let culled = draw(&s, Shading::Gouraud, PolygonMode::Triangulate, Cull::Back);
    let background = |o: &RenderOutput| o.fb.prim.iter().filter(|&&p| p == NO_PRIM).count();
    assert!(
        background(&culled) > background(&all),
        "culled back faces leave holes where the inside showed: {} vs {}",
        background(&culled),
        background(&all)
    );
}

#[test]
fn the_scene_key_sets_culling_and_a_wrong_value_is_named() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cull");
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string("fixtures/scenes/phong-sphere.toml").unwrap();
    let mesh_dir = std::fs::canonicalize("fixtures/meshes").unwrap();
    let base = base.replace("../meshes", mesh_dir.to_str().unwrap());
    for (value, want) in [
        ("none", Some(Cull::None)),
        ("back", Some(Cull::Back)),
        ("front", Some(Cull::Front)),
        ("sideways", None),
    ] {
        let text = base.replace("[shading]", &format!("[shading]\ncull = \"{value}\""));
        let path = dir.join(format!("{value}.toml"));
        std::fs::write(&path, text).unwrap();
        match (shadelab_scene::load_scene(&path), want) {
            (Ok(loaded), Some(cull)) => assert_eq!(loaded.options.cull, cull),
            (Err(e), None) => {
                let msg = e.to_string();
                assert!(
                    msg.contains("shading.cull") && msg.contains("\"back\""),
                    "{msg}"
                );
            }
            (r, w) => panic!("{value}: {:?} for {w:?}", r.map(|l| l.options.cull)),
        }
    }
}

#[test]
fn render_cull_back_writes_the_same_png_for_a_closed_mesh() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cull-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let run = |extra: &[&str], png: &str, stats: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .args(["render", "fixtures/scenes/gouraud-torus.toml", "-o"])
            .arg(dir.join(png))
            .arg("--stats-json")
            .arg(dir.join(stats))
            .args(extra)
            .output()
            .expect("running shadelab");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stats: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join(stats)).unwrap()).unwrap();
        (
            std::fs::read(dir.join(png)).unwrap(),
            stats["facing_culled"].as_u64().unwrap(),
        )
    };
    let (all, none_culled) = run(&[], "all.png", "all.json");
    let (culled, n) = run(&["--cull", "back"], "culled.png", "culled.json");
    assert_eq!(none_culled, 0);
    assert!(n > 0, "back faces were culled");
    assert!(
        all == culled,
        "the torus seen from outside is the same image culled"
    );
}
