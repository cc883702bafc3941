//! Shared pieces of the report's sections: the inputs with their hashes, the per-mode settings,
//! the section context, and rendering a scene with flat / Gouraud / Phong shading into images
//! and figures. Invariant: every file a helper writes lies under the context's folder, at a
//! relative path the caller chose, and depends only on its arguments.

use super::Plan;
use crate::compare::{self, CompareConfig, Comparison, ErrorMaps};
use crate::hash::sha256_hex;
use crate::images::{self, Encoding8, LoadedImage};
use crate::page::Figure;
use anyhow::{Context, Result};
use glam::Vec3;
use serde_json::{Value, json};
use shadelab_core::RenderOptions;
use shadelab_core::{Framebuffer, RenderOutput, Scene, Shading, render};
use shadelab_scene::input::MeshInput;
use std::path::{Path, PathBuf};

/// Where a mesh came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SourceKind {
    /// A built-in generator (its name holds its parameters).
    Generator,
    /// An OBJ file.
    File,
}

/// A mesh of the report with its provenance and hash.
#[derive(Clone, Debug)]
pub struct MeshSource {
    /// Display name: the generator name, `fixtures/meshes/NAME` or the user's file name.
    pub name: String,
    /// Generator or file.
    pub kind: SourceKind,
    /// SHA-256 of the file's bytes, or of the generator name (which holds its parameters).
    pub sha256: String,
    /// The loaded mesh.
    pub input: MeshInput,
}

impl MeshSource {
    /// A generator by name (e.g. `uv-sphere-32x16`).
    pub fn generator(name: &str) -> Result<Self> {
        let input = shadelab_scene::input::load_mesh_input(name).map_err(anyhow::Error::msg)?;
        Ok(Self {
            name: input.name.clone(),
            kind: SourceKind::Generator,
            sha256: sha256_hex(format!("generator:{}", input.name).as_bytes()),
            input,
        })
    }

    /// An OBJ file shown as `display` (no absolute path reaches the report).
    pub fn file(path: &Path, display: String) -> Result<Self> {
        let bytes =
            std::fs::read(path).with_context(|| format!("--mesh {}: reading", path.display()))?;
        let p = path
            .to_str()
            .with_context(|| format!("--mesh {}: the path is not UTF-8", path.display()))?;
        let mut input = shadelab_scene::input::load_mesh_input(p)
            .map_err(anyhow::Error::msg)
            .with_context(|| format!("--mesh {}", path.display()))?;
        input.path = None;
        input.name = display.clone();
        Ok(Self {
            name: display,
            kind: SourceKind::File,
            sha256: sha256_hex(&bytes),
            input,
        })
    }

    /// A file-name-safe slug of the name.
    pub fn slug(&self) -> String {
        slug(&self.name)
    }

    /// The `metrics.json` record of this input.
    pub fn describe(&self, role: &str) -> Value {
        json!({
            "name": self.name,
            "role": role,
            "kind": match self.kind { SourceKind::Generator => "generator", SourceKind::File => "file" },
            "sha256": self.sha256,
            "vertices": self.input.mesh.positions.len(),
            "faces": self.input.mesh.face_count(),
        })
    }
}

/// Lowercase letters, digits and '-' only.
pub fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    out.trim_matches('-').to_string()
}

/// Sizes and sweep densities for a mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Side of the square renders, pixels.
    pub size: u32,
    /// Points per sweep (tessellation levels etc.).
    pub sweep: usize,
}

impl Settings {
    /// The settings of `--quick` (true) or the full report.
    pub fn for_mode(quick: bool) -> Self {
        if quick {
            Self {
                size: 160,
                sweep: 5,
            }
        } else {
            Self {
                size: 320,
                sweep: 9,
            }
        }
    }

    /// For `metrics.json`.
    pub fn describe(&self) -> Value {
        json!({ "image_size": self.size, "sweep_points": self.sweep })
    }
}

/// What a section sees.
pub struct Ctx<'a> {
    /// The report folder being written (a temporary sibling of --out).
    pub dir: &'a Path,
    /// Mode settings.
    pub settings: Settings,
    /// The plan.
    pub plan: &'a Plan,
}

/// The three shading models in page order.
pub const SHADINGS: [(Shading, &str); 3] = [
    (Shading::Flat, "flat"),
    (Shading::Gouraud, "gouraud"),
    (Shading::Phong, "phong"),
];

/// Renders of one scene with each shading model, and where they were written.
pub struct Triplet {
    /// Flat, Gouraud, Phong.
    pub outputs: Vec<RenderOutput>,
    /// Their figures (PNG, with an EXR link where a value exceeds 1).
    pub figures: Vec<Figure>,
    /// Relative PNG paths.
    pub pngs: Vec<String>,
}

impl Ctx<'_> {
    /// Absolute path of a report-relative file.
    pub fn path(&self, rel: &str) -> PathBuf {
        self.dir.join(rel)
    }

    /// Render `scene` once with `opts` (single-threaded; see the module invariant).
    pub fn render(&self, scene: &Scene, opts: &RenderOptions) -> Result<RenderOutput> {
        let opts = RenderOptions {
            threads: 1,
            ..*opts
        };
        render(scene, &opts).context("rendering")
    }

    /// Write a render as PNG at `rel` (+ an EXR beside it when a value exceeds 1); returns the
    /// figure.
    pub fn write_render(&self, rel: &str, fb: &Framebuffer, caption: &str) -> Result<Figure> {
        images::write_color_png(&self.path(rel), fb, Encoding8::Linear)?;
        let mut fig = Figure::new(rel, caption);
        if max_value(fb) > 1.0 {
            let exr = rel.replace(".png", ".exr");
            images::write_color_exr(&self.path(&exr), fb)?;
            fig = fig.with_link("EXR", exr);
        }
        Ok(fig)
    }

    /// Render `scene` with flat, Gouraud and Phong shading into `{stem}-{flat,gouraud,phong}.png`.
    pub fn triplet(&self, stem: &str, scene: &Scene, what: &str) -> Result<Triplet> {
        let mut outputs = Vec::new();
        let mut figures = Vec::new();
        let mut pngs = Vec::new();
        for (shading, name) in SHADINGS {
            let out = self.render(scene, &RenderOptions::DEFAULT.with_shading(shading))?;
            let rel = format!("{stem}-{name}.png");
            figures.push(self.write_render(&rel, &out.fb, &format!("{what}, {name}"))?);
            pngs.push(rel);
            outputs.push(out);
        }
        Ok(Triplet {
            outputs,
            figures,
            pngs,
        })
    }
}

/// Largest finite channel value of a render.
pub fn max_value(fb: &Framebuffer) -> f32 {
    fb.color
        .iter()
        .map(|c| c.max_element())
        .filter(|v| v.is_finite())
        .fold(0.0, f32::max)
}

/// A render as `compare` would read its 8-bit PNG (same quantisation; coverage in alpha).
pub fn as_png_image(fb: &Framebuffer) -> LoadedImage {
    LoadedImage {
        width: fb.width,
        height: fb.height,
        rgb: fb
            .color
            .iter()
            .map(|c| {
                Vec3::from_array(
                    c.to_array()
                        .map(|x| images::to_u8(x, Encoding8::Linear) as f32 / 255.0),
                )
            })
            .collect(),
        alpha: vec![1.0; fb.color.len()],
        hdr: false,
    }
}

/// FLIP and difference statistics of two renders as 8-bit PNGs (`a` is the reference).
pub fn compare_renders(a: &Framebuffer, b: &Framebuffer) -> Result<(Comparison, ErrorMaps)> {
    compare::compare(
        &as_png_image(a),
        &as_png_image(b),
        &CompareConfig::default(),
    )
}

/// Summary numbers of a render: covered pixels, mean and max luminance over covered pixels.
pub fn render_numbers(out: &RenderOutput) -> Value {
    let fb = &out.fb;
    let lum: Vec<f64> = fb
        .color
        .iter()
        .zip(&fb.prim)
        .filter(|(_, p)| **p != shadelab_core::NO_PRIM)
        .map(|(c, _)| shadelab_core::buffers::luminance(*c) as f64)
        .collect();
    let s = shadelab_core::stats::summarize(lum.iter().copied());
    json!({
        "covered_pixels": fb.covered_pixels(),
        "triangles": out.stats.triangles,
        "mean_luminance": s.mean,
        "max_luminance": s.max,
        "max_channel": max_value(fb) as f64,
    })
}

/// The view of a fixture: the default (orthographic, along −z, light from the upper left front)
/// but from above and to the side for shapes whose side view hides their form.
pub fn view_for(name: &str, size: u32) -> shadelab_scene::input::ViewSpec {
    let mut v = shadelab_scene::input::ViewSpec {
        width: size,
        height: size,
        ..shadelab_scene::input::ViewSpec::DEFAULT
    };
    if ["torus", "cube", "cylinder", "cone"]
        .iter()
        .any(|p| name.starts_with(p))
    {
        v.to_eye = Vec3::new(0.35, 0.6, 0.72);
    }
    v
}

/// The render options of [`scene_of`]'s scene: its view's (Phong shading).
pub fn options_of(m: &MeshSource, size: u32) -> RenderOptions {
    view_for(&m.name, size).render_options()
}

/// The default scene of a mesh source at the report's size.
pub fn scene_of(m: &MeshSource, size: u32) -> Result<Scene> {
    shadelab_scene::input::scene_for_mesh(m.input.mesh.clone(), &view_for(&m.name, size))
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("framing {}", m.name))
}

/// Luminance along row `y` of a render (NaN where uncovered), as (x + 0.5, value) points.
pub fn row_profile(fb: &Framebuffer, y: u32) -> Vec<(f64, f64)> {
    (0..fb.width)
        .map(|x| {
            let v = if fb.covered(x, y) {
                shadelab_core::buffers::luminance(fb.at(x, y)) as f64
            } else {
                f64::NAN
            };
            (x as f64 + 0.5, v)
        })
        .collect()
}

/// Longest array kept whole in `metrics.json`; longer per-record lists (per edge, per vertex)
/// keep their first entries and say how many there were, so the file stays small.
pub const MAX_METRIC_ARRAY: usize = 64;

/// A report as JSON with long arrays cut to [`MAX_METRIC_ARRAY`] entries (plus a
/// `KEY_total` count beside each cut one).
pub fn pruned<T: serde::Serialize>(report: &T) -> Result<Value> {
    fn cut(v: &mut Value) {
        match v {
            Value::Object(map) => {
                let mut totals = Vec::new();
                for (k, x) in map.iter_mut() {
                    if let Value::Array(a) = x
                        && a.len() > MAX_METRIC_ARRAY
                    {
                        totals.push((format!("{k}_total"), a.len()));
                        a.truncate(MAX_METRIC_ARRAY);
                    }
                    cut(x);
                }
                for (k, n) in totals {
                    map.insert(k, json!(n));
                }
            }
            Value::Array(a) => a.iter_mut().for_each(cut),
            _ => {}
        }
    }
    let mut v = serde_json::to_value(report).context("serialising an analyzer report")?;
    cut(&mut v);
    Ok(v)
}

/// A scene for a mesh with a custom view.
pub fn scene_with(
    mesh: &shadelab_core::Mesh,
    view: &shadelab_scene::input::ViewSpec,
) -> Result<Scene> {
    shadelab_scene::input::scene_for_mesh(mesh.clone(), view).map_err(anyhow::Error::msg)
}

/// `(measured, closed form)` numbers as table cells with their relative difference.
pub fn vs(measured: f64, closed: f64) -> [String; 3] {
    let rel = if closed != 0.0 {
        crate::page::num((measured - closed) / closed)
    } else {
        crate::page::num(measured - closed)
    };
    [crate::page::num(measured), crate::page::num(closed), rel]
}
