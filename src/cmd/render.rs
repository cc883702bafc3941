//! `shadelab render SCENE`: render a scene file to images, optionally repeatedly for timing.

use super::choice::{
    AmbientArg, CullArg, DepthCueDistanceArg, DiagonalArg, FlatArg, InterpolationArg,
    NormalMatrixArg, PhongNormalsArg, PixelCentreArg, ShadingArg, SpecularGateArg, TwoSidedArg,
};
use super::io::JsonOut;
use anyhow::{Result, bail};
use shadelab_core::Renderer;
use shadelab_report::images::{self, Encoding8};
use shadelab_report::output::{Deferred, guard_inputs};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `shadelab render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// 8-bit PNG output (clamped; linear values unless --srgb); `-` for standard output.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Encode the PNG with the sRGB transfer function.
    #[arg(long)]
    pub srgb: bool,
    /// Float RGBA scanline EXR output (alpha = coverage); `-` for standard output.
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// Folder for depth and primitive-id buffers.
    #[arg(long)]
    pub aux: Option<PathBuf>,
    /// Override the shading model.
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Override the interpolation.
    #[arg(long, value_enum)]
    pub interpolation: Option<InterpolationArg>,
    /// Override where flat shading evaluates the model (scene key `shading.flat`).
    #[arg(long, value_enum)]
    pub flat: Option<FlatArg>,
    /// Override how vertex normals reach world space (scene key `shading.normal_matrix`).
    #[arg(long, value_enum)]
    pub normal_matrix: Option<NormalMatrixArg>,
    /// Override whether Phong shading renormalises the interpolated normal (scene key
    /// `shading.phong_normals`).
    #[arg(long, value_enum)]
    pub phong_normals: Option<PhongNormalsArg>,
    /// Override two-sided lighting (scene key `shading.two_sided`).
    #[arg(long, value_enum)]
    pub two_sided: Option<TwoSidedArg>,
    /// Override which faces are not drawn (scene key `shading.cull`).
    #[arg(long, value_enum)]
    pub cull: Option<CullArg>,
    /// Override where pixels are sampled (scene key `shading.pixel_centre`).
    #[arg(long, value_enum)]
    pub pixel_centre: Option<PixelCentreArg>,
    /// Override along which diagonal quads are split (scene key `shading.diagonal`).
    #[arg(long, value_enum)]
    pub diagonal: Option<DiagonalArg>,
    /// Override what the ambient term multiplies (scene key `shading.ambient`).
    #[arg(long, value_enum)]
    pub ambient: Option<AmbientArg>,
    /// Override where the specular term is added (scene key `shading.specular_gate`).
    #[arg(long, value_enum)]
    pub specular_gate: Option<SpecularGateArg>,
    /// Override the depth cue's distance (scene key `shading.depth_cue_distance`).
    #[arg(long, value_enum)]
    pub depth_cue_distance: Option<DepthCueDistanceArg>,
    /// Override the image width.
    #[arg(long)]
    pub width: Option<u32>,
    /// Override the image height.
    #[arg(long)]
    pub height: Option<u32>,
    /// Worker threads (output is identical for any count).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Render K times and report the median frame time (frames after the first reuse the buffers).
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// Write timing and counts as JSON to this file (`-` for standard output).
    #[arg(long, alias = "json", value_name = "PATH")]
    pub stats_json: Option<PathBuf>,
    /// Largest image in pixels.
    #[arg(long, default_value_t = shadelab_core::render::DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
    /// Most mesh instances the scene graph may expand to.
    #[arg(long, default_value_t = shadelab_core::render::DEFAULT_MAX_INSTANCES)]
    pub max_instances: usize,
    /// Most transformed vertices (all instances together).
    #[arg(long, default_value_t = shadelab_core::render::DEFAULT_MAX_VERTICES)]
    pub max_vertices: u64,
    /// Most triangles after fan triangulation (all instances together).
    #[arg(long, default_value_t = shadelab_core::render::DEFAULT_MAX_TRIANGLES)]
    pub max_triangles: u64,
    /// Allow an output path to overwrite an input file.
    #[arg(long)]
    pub force: bool,
}

/// Run `shadelab render`.
pub fn run(a: Args) -> Result<ExitCode> {
    if a.threads == 0 {
        bail!("--threads must be at least 1");
    }
    if a.repeat == 0 {
        bail!("--repeat must be at least 1");
    }
    let max_side = shadelab_core::raster::MAX_DIMENSION;
    for (flag, v) in [("--width", a.width), ("--height", a.height)] {
        if let Some(v) = v.filter(|&v| v == 0 || v > max_side) {
            bail!("{flag} {v}: expected 1 to {max_side} pixels");
        }
    }
    if a.output.is_none() && a.exr.is_none() && a.aux.is_none() && a.stats_json.is_none() {
        bail!("nothing to write: give -o OUT.png, --exr OUT.exr, --aux DIR or --stats-json FILE");
    }
    let loaded = shadelab_scene::load_scene(&a.scene)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let mut scene = loaded.scene;
    let mut opts = loaded.options;
    for (src, m) in loaded.mesh_sources.iter().zip(&scene.meshes) {
        note!(
            "mesh {}: {} vertices, {} faces; {}",
            src.path.display(),
            m.positions.len(),
            m.face_count(),
            src.normals_note
        );
    }
    if let Some(s) = a.shading {
        opts.shading = s.into();
    }
    if let Some(i) = a.interpolation {
        opts.interpolation = i.into();
    }
    if let Some(f) = a.flat {
        opts.flat = f.into();
    }
    if let Some(v) = a.normal_matrix {
        opts.normal_matrix = v.into();
    }
    if let Some(v) = a.phong_normals {
        opts.phong_normals = v.into();
    }
    if let Some(v) = a.two_sided {
        opts.two_sided = v.into();
    }
    if let Some(v) = a.cull {
        opts.cull = v.into();
    }
    if let Some(v) = a.pixel_centre {
        opts.pixel_centre = v.into();
    }
    if let Some(v) = a.diagonal {
        opts.diagonal = v.into();
    }
    if let Some(v) = a.ambient {
        opts.rules.ambient = v.into();
    }
    if let Some(v) = a.specular_gate {
        opts.rules.specular_gate = v.into();
    }
    if let Some(v) = a.depth_cue_distance {
        opts.rules.depth_cue_distance = v.into();
    }
    if let Some(w) = a.width {
        scene.width = w;
    }
    if let Some(h) = a.height {
        scene.height = h;
    }
    opts.simd = super::simd_from_env()?;
    opts.threads = a.threads;
    opts.max_pixels = a.max_pixels;
    opts.max_instances = a.max_instances;
    opts.max_vertices = a.max_vertices;
    opts.max_triangles = a.max_triangles;
    let mut inputs = vec![a.scene.as_path()];
    inputs.extend(loaded.mesh_sources.iter().map(|s| s.path.as_path()));
    if let Some(d) = a.aux.as_ref().filter(|d| d.exists() && !d.is_dir()) {
        bail!("--aux {}: exists and is not a folder", d.display());
    }
    // Every output resolved before any work: none over an input, no two on one file (the aux
    // folder's files included), no folder or block device.
    let aux_files: Vec<PathBuf> = a
        .aux
        .iter()
        .flat_map(|d| images::AUX_FILES.map(|f| d.join(f)))
        .collect();
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    for (flag, p) in [
        ("-o", &a.output),
        ("--exr", &a.exr),
        ("--stats-json", &a.stats_json),
    ] {
        if let Some(p) = p {
            outputs.push((flag, p.as_path()));
        }
    }
    outputs.extend(aux_files.iter().map(|p| ("--aux", p.as_path())));
    super::io::plan_outputs(&outputs)?;
    for (_, out) in &outputs {
        guard_inputs(out, &inputs, a.force)?;
    }

    let mut times = Vec::with_capacity(a.repeat);
    // One line that names the scene and the limit or fault (with the flag that raises it).
    let fail = |e: shadelab_core::RenderError| anyhow::anyhow!("{}: {e}", a.scene.display());
    let t = Instant::now();
    // Only the buffers the outputs asked for: a linear PNG takes the renderer's 8-bit image.
    let mut renderer = Renderer::with_outputs(shadelab_core::Outputs {
        color: a.exr.is_some() || (a.output.is_some() && a.srgb),
        rgb8: a.output.is_some() && !a.srgb,
        aux: a.aux.is_some(),
    });
    let mut out = renderer.render(&scene, &opts).map_err(fail)?;
    times.push(t.elapsed().as_secs_f64() * 1e3);
    // Later frames reuse the buffers, as an interactive renderer would.
    for _ in 1..a.repeat {
        let t = Instant::now();
        renderer
            .render_into(&scene, &opts, &mut out)
            .map_err(fail)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let fb = &out.fb;
    // The files are renamed into place only once all of them are written.
    let held = Deferred::begin();
    if out.stats.zero_area_faces > 0 {
        note!("skipped {} zero-area faces", out.stats.zero_area_faces);
    }
    if let Some(p) = &a.output {
        let enc = if a.srgb {
            Encoding8::Srgb
        } else {
            Encoding8::Linear
        };
        if fb.rgb8.is_empty() {
            images::write_color_png(p, fb, enc)?;
        } else {
            images::write_png_rgb8(p, fb.width, fb.height, &fb.rgb8)?;
        }
    }
    if let Some(p) = &a.exr {
        images::write_color_exr(p, fb)?;
    }
    if let Some(d) = &a.aux {
        images::write_aux(d, fb)?;
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let covered = fb.covered_pixels();
    if let Some(p) = &a.stats_json {
        let stats = serde_json::json!({
            "scene": a.scene.display().to_string(),
            "width": fb.width,
            "height": fb.height,
            "threads": a.threads,
            "repeat": a.repeat,
            "covered_pixels": covered,
            "frame_ms_median": median,
            "frame_ms_min": times[0],
            "frame_ms_max": times[times.len() - 1],
            "mpix_per_s": (fb.width as f64 * fb.height as f64) / (median * 1e3),
            "covered_mpix_per_s": covered as f64 / (median * 1e3),
            "triangles": out.stats.triangles,
            "scanline_polygons": out.stats.scanline_polygons,
            "zero_area_faces": out.stats.zero_area_faces,
            "culled": out.stats.culled,
            "facing_culled": out.stats.facing_culled,
            "fragments": out.stats.fragments,
        });
        let mut json = JsonOut::new(Some(p), 1);
        json.emit(&stats)?;
        json.finish()?;
    }
    held.commit()?;
    note!(
        "rendered {}×{} ({} covered pixels, {} triangles) in {:.2} ms (median of {})",
        fb.width,
        fb.height,
        covered,
        out.stats.triangles,
        median,
        a.repeat
    );
    Ok(ExitCode::SUCCESS)
}
