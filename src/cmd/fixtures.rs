//! `shadelab fixtures --out DIR`: write the fixture set, one OBJ per generator example
//! (`DIR/meshes/NAME.obj`) and the scenes that use them (`DIR/scenes/*.toml`). The committed
//! `fixtures/` folder holds this command's output (plus the bunny and reference data, which come
//! from outside tools).

use anyhow::{Context, Result};
use shadelab_mesh::generate::{EXAMPLE_NAMES, generate};
use shadelab_mesh::obj::obj_to_string;
use shadelab_report::output::write_atomic;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `shadelab fixtures`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folder (created if missing); existing fixture files in it are replaced.
    #[arg(long)]
    pub out: PathBuf,
}

/// Header shared by the scenes: 320×240, a plastic material.
const PLASTIC: &str = r#"[materials.plastic]
ka = 1.0
kd = 0.8
ks = 0.5
od = [1.0, 0.2, 0.2]
n = 32.0
"#;

/// The scenes: (file name, text). Mesh paths are relative to the scene file.
fn scenes() -> Vec<(&'static str, String)> {
    let mut v = vec![
        (
            "phong-sphere.toml",
            format!(
                r#"# A Phong-shaded UV sphere under one point light.
[image]
width = 320
height = 240
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fovy_deg = 40.0
[shading]
model = "phong"
[ambient]
intensity = 0.1
[[lights]]
type = "point"
position = [3.0, 3.0, 5.0]
intensity = 1.0
{PLASTIC}
[[nodes]]
name = "sphere"
mesh = "../meshes/uv-sphere-32x16.obj"
material = "plastic"
"#
            ),
        ),
        (
            "seed-graph.toml",
            format!(
                r#"# The seed's instanced graph: root draws the ball and a stretched, rotated instance of it
# (non-uniform scale: normals need the inverse transpose).
[image]
width = 320
height = 240
[camera]
eye = [0.0, 0.0, 6.0]
target = [0.0, 0.0, 0.0]
fovy_deg = 40.0
[shading]
model = "phong"
[ambient]
intensity = [0.1, 0.1, 0.1]
[[lights]]
type = "point"
position = [3.0, 3.0, 5.0]
intensity = [1.0, 1.0, 1.0]
{PLASTIC}
[[nodes]]
name = "root"
children = ["ball", "stretched"]
[[nodes]]
name = "ball"
mesh = "../meshes/uv-sphere-32x16.obj"
material = "plastic"
[[nodes]]
name = "stretched"
translate = [2.0, 0.0, 0.0]
rotate = {{ axis = [0.0, 0.0, 1.0], angle_deg = 45.0 }}
scale = [0.5, 0.25, 0.25]
children = ["ball"]
"#
            ),
        ),
        (
            "flat-cylinder.toml",
            r#"# The Mach-band case: a flat-shaded 16-facet cylinder (axis y), a directional light,
# an orthographic view down -z. Facet k has I_k = kd max(0, cos(theta_k - theta_L)).
[image]
width = 320
height = 240
[camera]
projection = "orthographic"
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
ortho_height = 3.0
[shading]
model = "flat"
[[lights]]
type = "directional"
to_light = [0.5, 0.0, 1.0]
intensity = 1.0
[materials.matte]
ka = 0.0
kd = 1.0
ks = 0.0
od = 1.0
[[nodes]]
name = "cylinder"
mesh = "../meshes/cylinder-16.obj"
material = "matte"
"#
            .to_string(),
        ),
        (
            "gouraud-torus.toml",
            format!(
                r#"# A Gouraud-shaded torus seen from above at an angle: highlights are missed between vertices.
[image]
width = 320
height = 240
[camera]
eye = [0.0, 2.5, 2.5]
target = [0.0, 0.0, 0.0]
fovy_deg = 40.0
[shading]
model = "gouraud"
[ambient]
intensity = 0.1
[[lights]]
type = "point"
position = [2.0, 4.0, 3.0]
intensity = 1.0
{PLASTIC}
[[nodes]]
name = "torus"
mesh = "../meshes/torus-32x16.obj"
material = "plastic"
"#
            ),
        ),
        (
            "depth-cue-row.toml",
            format!(
                r#"# A row of spheres receding from the eye, fading into the depth-cue colour
# (s = 1 at the front plane, 0 at the back plane: OpenGL's linear fog).
[image]
width = 320
height = 240
background = [0.2, 0.2, 0.3]
[camera]
eye = [0.0, 0.5, 4.0]
target = [0.0, 0.0, -6.0]
fovy_deg = 45.0
[shading]
model = "phong"
[ambient]
intensity = 0.1
[[lights]]
type = "directional"
to_light = [1.0, 1.0, 1.0]
intensity = 1.0
[depth_cue]
z_front = 3.0
z_back = 16.0
s_front = 1.0
s_back = 0.0
color = [0.2, 0.2, 0.3]
{PLASTIC}
[[nodes]]
name = "row"
children = ["s0", "s1", "s2", "s3", "s4"]
{}"#,
                (0..5)
                    .map(|k| format!(
                        "[[nodes]]\nname = \"s{k}\"\ntranslate = [{:.1}, 0.0, {:.1}]\nmesh = \"../meshes/icosphere-3.obj\"\nmaterial = \"plastic\"\n",
                        1.2 * k as f64 - 2.4,
                        -3.0 * k as f64
                    ))
                    .collect::<String>()
            ),
        ),
    ];
    for m in [1usize, 4, 8] {
        v.push((PERF_SCENES[m / 4], perf_scene(m)));
    }
    v
}

/// The scenes of the performance comparison with llvmpipe, for `shadelab render --repeat K
/// --threads N --stats-json`: the frame of `crates/shadelab-core/benches/frame.rs` and
/// `benches/llvmpipe.rs` with m = 1, 4, 8 lights (indexed by m / 4).
const PERF_SCENES: [&str; 3] = [
    "perf-phong-m1.toml",
    "perf-phong-m4.toml",
    "perf-phong-m8.toml",
];

/// Extra meshes written beside the generator examples: the performance scenes' sphere.
const EXTRA_MESHES: &[&str] = &["uv-sphere-64x32"];

/// The benchmark frame as a scene file: 1920×1080, a 64×32 UV sphere filling ~80 % of it under
/// a 40° camera at z = 2.04, Phong with `m` point lights (attenuation 1, 0.05, 0.01; light i at
/// (3 cos a, 2 + 0.3 a, 3 + sin a), a = 0.9 i, intensity 0.8) and a linear depth cue.
fn perf_scene(m: usize) -> String {
    let lights: String = (0..m)
        .map(|i| {
            let a = i as f32 * 0.9;
            format!(
                "[[lights]]\ntype = \"point\"\nposition = [{:?}, {:?}, {:?}]\nintensity = 0.8\n\
                 attenuation = [1.0, 0.05, 0.01]\n",
                3.0 * a.cos(),
                2.0 + 0.3 * a,
                3.0 + a.sin()
            )
        })
        .collect();
    format!(
        r#"# The benchmark frame (as benches/README.md describes it) with {m} light(s): time it with
# `shadelab render THIS --repeat 20 --threads 1 --stats-json stats.json` (benches/README.md).
[image]
width = 1920
height = 1080
[camera]
eye = [0.0, 0.0, 2.04]
target = [0.0, 0.0, 0.0]
fovy_deg = 40.0
near = 0.5
far = 10.0
[shading]
model = "phong"
[ambient]
intensity = 0.1
{lights}[depth_cue]
z_front = 1.0
z_back = 3.1
s_front = 1.0
s_back = 0.0
color = [0.3, 0.3, 0.3]
[materials.plastic]
ka = 1.0
kd = 0.8
ks = 0.5
od = [1.0, 1.0, 1.0]
n = 32.0
[[nodes]]
name = "sphere"
mesh = "../meshes/uv-sphere-64x32.obj"
material = "plastic"
"#
    )
}

/// Run `shadelab fixtures`.
pub fn run(a: Args) -> Result<ExitCode> {
    let meshes = a.out.join("meshes");
    let scenes_dir = a.out.join("scenes");
    for name in EXAMPLE_NAMES.iter().chain(EXTRA_MESHES) {
        let g = generate(name).with_context(|| format!("generating {name}"))?;
        let path = meshes.join(format!("{name}.obj"));
        let mut text = format!(
            "# shadelab fixture {name}: generated by `shadelab fixtures` (shadelab_mesh::generate)\n"
        );
        text.push_str(&obj_to_string(&g.mesh));
        write_atomic(&path, text.as_bytes())?;
        note!(
            "{}: {} vertices, {} faces",
            path.display(),
            g.mesh.positions.len(),
            g.mesh.face_count()
        );
    }
    for (file, text) in scenes() {
        let path = scenes_dir.join(file);
        write_atomic(&path, text.as_bytes())?;
        note!("{}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
