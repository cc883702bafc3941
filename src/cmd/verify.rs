//! `shadelab verify IMAGE --scene SCENE.toml`: is IMAGE a correct rendering of the scene under
//! the model (docs/model.md §6), and if not, which named variation of the conventions explains
//! it. Exit 0 correct, 1 not correct, 2 could not verify (nothing written).

use super::io::JsonOut;
use anyhow::{Context, Result, bail};
use shadelab_report::output::Deferred;
use shadelab_verify::{Encoding, Image, Pixels, Precision};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `--encoding`: how an 8-bit PNG stores linear values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EncodingArg {
    /// The value itself, `round(255 x)` (shadelab's own PNGs, `render -o`).
    Linear,
    /// The sRGB transfer function first (`render --srgb`, most image viewers' expectation).
    Srgb,
}

impl From<EncodingArg> for Encoding {
    fn from(e: EncodingArg) -> Self {
        match e {
            EncodingArg::Linear => Encoding::Linear,
            EncodingArg::Srgb => Encoding::Srgb,
        }
    }
}

pub const LONG_ABOUT: &str = "\
Check whether IMAGE is a correct rendering of SCENE under shadelab's model, and if it is not, \
say which convention your renderer followed instead.

There is no single correct image of a scene: two correct renderers may disagree slightly where \
a triangle edge passes very close to a pixel centre (either triangle may own that pixel), in \
where exactly they place a vertex (snapping to a sub-pixel grid), and in the rounding of their \
arithmetic. So instead of comparing with one reference image, `verify` works out for every \
pixel the whole range of values a correct renderer may produce there (an interval per colour \
channel, for each triangle or the background that may own the pixel; this is what the Khronos \
conformance tests call interval verification) and checks that IMAGE lies inside it. The \
precision flags below set how much freedom a correct renderer has; the defaults accept Mesa's \
OpenGL software renderer and reject a renderer that is 2 steps of 8 bits off.

If pixels fail, `verify` renders the scene again under each named variation of the conventions \
(affine instead of perspective-correct interpolation, Blinn-Phong instead of Phong, clamped \
attenuation, unclamped Gouraud vertex colours, flat shading per triangle, scanline polygons, \
sRGB instead of linear 8-bit values, the image stored bottom row first, the ambient term without \
the object colour, normals transformed by the model matrix, quads split along the other \
diagonal, pixel centres at integer coordinates, flat colour from the last vertex as GL_FLAT, \
interpolated normals not renormalised, the specular term where N·L ≤ 0, the depth cue on the \
radial distance instead of the eye depth, two-sided lighting) and pairs of them, and \
reports the one that makes the most failing pixels pass, with the share it explains and a \
sentence on what to fix; \"unexplained\" if none explains most of them.

Exit status: 0 the image is correct, 1 it is not (the finding), 2 it could not be verified (an \
unreadable image, a size different from the scene's, a scene the verifier cannot bound; \
nothing is written).";

/// Arguments of `shadelab verify`.
/// (`--help`'s text is [`LONG_ABOUT`], set where the subcommand is registered.)
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The image to verify: an 8-bit PNG (RGB or RGBA; alpha ignored) or an EXR (half or float),
    /// row 0 at the top, the scene's size.
    pub image: PathBuf,
    /// The scene the image claims to show (TOML scene file; its `[shading]` section says which
    /// model and conventions to verify against).
    #[arg(long)]
    pub scene: PathBuf,
    /// How the PNG's 8-bit values encode linear values (EXR values are always linear).
    #[arg(long, value_enum, default_value_t = EncodingArg::Linear)]
    pub encoding: EncodingArg,
    /// Write the full result as JSON (`-` for standard output; the text then goes to standard
    /// error): the verdict, the worst pixels with the primitives that may own them, their
    /// weights and allowed values, and the diagnosis.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a heat map PNG of the failing pixels (`-`: standard output): magma's darkest colour
    /// where the pixel is within its allowed values, magma colours up to yellow at 16 steps beyond.
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// Edge precision (px): a triangle whose edge passes within this distance of a pixel
    /// centre may own that pixel.
    #[arg(long, default_value_t = shadelab_verify::DEFAULT_EDGE_PX)]
    pub edge_px: f64,
    /// Position precision (px): a triangle's value at a pixel may be its value anywhere within
    /// this distance of the centre (bounds the interpolation weights).
    #[arg(long, default_value_t = shadelab_verify::DEFAULT_POSITION_PX)]
    pub position_px: f64,
    /// Allowed error of your renderer's own lighting arithmetic, in 8-bit steps (1/255 of the
    /// linear value), on top of the 8-bit or half-float rounding of the file.
    #[arg(long, default_value_t = shadelab_verify::DEFAULT_LIGHTING_TOL * 255.0)]
    pub lighting_tol: f32,
    /// Only the verdict: do not look for the variation that explains a failing image.
    #[arg(long)]
    pub no_diagnose: bool,
    /// Allow an output path to overwrite an input file.
    #[arg(long)]
    pub force: bool,
}

/// Read an 8-bit PNG or an EXR.
fn read(path: &Path, encoding: Encoding) -> Result<Image> {
    match shadelab_report::images::extension(path).as_str() {
        "png" => {
            let img = shadelab_report::images::decode_png(path)?;
            use image::ColorType as C;
            match img.color() {
                C::Rgb8 | C::Rgba8 | C::L8 | C::La8 => {}
                other => bail!(
                    "{}: a {other:?} PNG; verify reads 8-bit PNGs (RGB, RGBA or grey), whose \
                     rounding it knows; write 16-bit or float images as EXR",
                    path.display()
                ),
            }
            let rgb = img.to_rgb8();
            let (width, height) = rgb.dimensions();
            let codes = rgb.pixels().map(|p| p.0).collect();
            Ok(Image {
                width,
                height,
                pixels: Pixels::Png8 { codes, encoding },
            })
        }
        "exr" => {
            let l = shadelab_report::images::read_image(path)?;
            Ok(Image {
                width: l.width,
                height: l.height,
                pixels: Pixels::Exr(l.rgb),
            })
        }
        _ => bail!(
            "{}: unsupported image type; expected an 8-bit .png or an .exr",
            path.display()
        ),
    }
}

/// Run `shadelab verify`.
pub fn run(a: Args) -> Result<ExitCode> {
    let precision = Precision {
        edge_px: a.edge_px,
        position_px: a.position_px,
        lighting_tol: a.lighting_tol / 255.0,
        ..Precision::default()
    };
    precision.check().context("checking the precision flags")?;
    let loaded = shadelab_scene::load_scene(&a.scene)?;
    let (scene, mut opts) = (loaded.scene, loaded.options);
    opts.simd = super::simd_from_env()?;
    let mut inputs = vec![a.image.as_path(), a.scene.as_path()];
    inputs.extend(loaded.mesh_sources.iter().map(|s| s.path.as_path()));
    super::compare::check_outputs(a.json.as_deref(), a.diff.as_deref(), &inputs, a.force)?;
    let image = read(&a.image, a.encoding.into())
        .with_context(|| format!("reading {}", a.image.display()))?;
    let ctx = || {
        format!(
            "verifying {} against {}",
            a.image.display(),
            a.scene.display()
        )
    };
    let (_, verdict) =
        shadelab_verify::verify(&scene, &opts, &image, &precision).with_context(ctx)?;
    let diagnosis = if verdict.correct() || a.no_diagnose {
        None
    } else {
        Some(
            shadelab_verify::diagnose(&scene, &opts, &image, &precision, &verdict)
                .with_context(ctx)?,
        )
    };
    let held = Deferred::begin();
    if let Some(p) = &a.diff {
        let map = verdict.error_map();
        shadelab_report::compare::write_flip_png(p, verdict.width, verdict.height, &map)?;
        note!("wrote {}", p.display());
    }
    let mut json = JsonOut::new(a.json.as_deref(), 1);
    json.emit(&serde_json::json!({
        "image": a.image.display().to_string(),
        "scene": a.scene.display().to_string(),
        "correct": verdict.correct(),
        "verdict": &verdict,
        "diagnosis": &diagnosis,
    }))?;
    json.finish()?;
    held.commit()?;
    let n = verdict.width as u64 * verdict.height as u64;
    if verdict.correct() {
        outln!(
            "{}: correct: all {} pixels are within the values a conforming renderer may give \
             (edge {} px, position {} px, lighting {} steps)",
            a.image.display(),
            n,
            precision.edge_px,
            precision.position_px,
            a.lighting_tol
        );
    } else {
        outln!(
            "{}: NOT correct: {} of {} pixels ({:.3} %) lie outside every value a conforming \
             renderer may give, by up to {:.2} steps of 8 bits",
            a.image.display(),
            verdict.failing,
            n,
            100.0 * verdict.failing as f64 / n as f64,
            verdict.max_excess_steps
        );
        for w in verdict.worst.iter().take(3) {
            let owners: Vec<String> = w
                .candidates
                .iter()
                .map(|c| match (c.instance, c.face) {
                    (Some(i), Some(f)) => format!("instance {i} face {f}"),
                    _ => "background".into(),
                })
                .collect();
            outln!(
                "  pixel ({}, {}): {:?} is {:.2} steps outside what {} may give",
                w.x,
                w.y,
                w.image,
                w.excess_steps,
                owners.join(" or ")
            );
        }
        if let Some(d) = &diagnosis {
            outln!("diagnosis: {}", d.sentence);
        }
    }
    Ok(super::io::finding_status(!verdict.correct()))
}
