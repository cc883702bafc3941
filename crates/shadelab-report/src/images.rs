//! Images of render buffers: 8-bit PNG (clamped; linear or sRGB-encoded), float RGBA scanline EXR
//! (alpha = coverage), and aux images of depth and primitive id. Readers for `compare`.

use crate::output::write_atomic_with;
use anyhow::{Context, Result, bail};
use glam::Vec3;
use shadelab_core::{Framebuffer, NO_PRIM};
use std::path::Path;

/// How 8-bit output encodes linear values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Encoding8 {
    /// Store the clamped linear value (value × 255, rounded). The default: our numbers are linear.
    #[default]
    Linear,
    /// Apply the sRGB transfer function before quantising.
    Srgb,
}

/// sRGB transfer function (IEC 61966-2-1).
#[inline]
pub fn srgb_encode(x: f32) -> f32 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Quantise a linear value to 8 bits after clamping to [0, 1].
#[inline]
pub fn to_u8(x: f32, enc: Encoding8) -> u8 {
    let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    let x = match enc {
        Encoding8::Linear => x,
        Encoding8::Srgb => srgb_encode(x),
    };
    (x * 255.0 + 0.5) as u8
}

/// Rows of the chunk the PNG stream writer fills before it writes an `IDAT` chunk: large enough
/// that a report's image is one or a few chunks, small enough to cost nothing beside a frame.
const PNG_IDAT_BYTES: usize = 1 << 20;

/// Encode an RGB8 PNG of `width` × `height` into `out`, asking `row(y, buf)` for each row's
/// `3 · width` bytes in turn (row 0 at the top). Streamed: the encoder holds a row, its filtered
/// copy, the deflate state and one `IDAT` chunk, never the whole image or its compressed form,
/// so a frame that fits in memory is written whatever its size. Fast deflate (fdeflate) and
/// adaptive row filters: the `image` crate's defaults, which the PNGs were written with before
/// (balanced zlib halves a 640 × 480 render's file, 57 kB → 30 kB, but takes ~11 ms against the
/// render's ~6 ms).
fn encode_png_rows<W: std::io::Write>(
    out: W,
    width: u32,
    height: u32,
    mut row: impl FnMut(usize, &mut [u8]),
) -> Result<()> {
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Adaptive);
    let mut writer = encoder.write_header()?;
    {
        let mut stream = writer.stream_writer_with_size(PNG_IDAT_BYTES)?;
        let mut buf = vec![0u8; width as usize * 3];
        for y in 0..height as usize {
            row(y, &mut buf);
            std::io::Write::write_all(&mut stream, &buf)?;
        }
        stream.finish()?;
    }
    writer.finish()?;
    Ok(())
}

/// The rows of RGB8 pixels `rgb`, as [`encode_png_rows`] asks for them.
fn rows_of(rgb: &[u8]) -> impl FnMut(usize, &mut [u8]) + '_ {
    move |y, buf| {
        let n = buf.len();
        buf.copy_from_slice(&rgb[y * n..][..n]);
    }
}

/// Encode RGB8 pixels as PNG and write them atomically.
pub fn write_png_rgb8(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    write_png_rows(path, width, height, rows_of(rgb))
}

/// Write the PNG whose rows `row(y, buf)` fills (see [`encode_png_rows`]) atomically to `path`.
fn write_png_rows(
    path: &Path,
    width: u32,
    height: u32,
    row: impl FnMut(usize, &mut [u8]),
) -> Result<()> {
    write_atomic_with(path, |w| {
        encode_png_rows(w, width, height, row)
            .with_context(|| format!("encoding PNG {}", path.display()))
    })
}

/// The bytes [`write_png_rgb8`] writes for these pixels, in memory (the same encoder and
/// settings; for `shadelab serve`). The buffer grows fallibly: an image too large for memory is
/// an error.
pub fn encode_png_rgb8(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>> {
    let mut bytes = crate::output::FallibleBuffer::default();
    encode_png_rows(&mut bytes, width, height, rows_of(rgb)).context("encoding PNG")?;
    Ok(bytes.into_inner())
}

/// `buf` (one row of RGB8) filled from `row.len()` pixels by `px`.
fn fill_rgb8_row<T: Copy>(buf: &mut [u8], row: &[T], px: impl Fn(T) -> [u8; 3]) {
    for (out, &p) in buf.chunks_exact_mut(3).zip(row) {
        out.copy_from_slice(&px(p));
    }
}

/// Colour buffer as clamped 8-bit PNG, quantised row by row as the encoder asks (no 8-bit copy
/// of the frame is made).
pub fn write_color_png(path: &Path, fb: &Framebuffer, enc: Encoding8) -> Result<()> {
    let w = fb.width as usize;
    write_png_rows(path, fb.width, fb.height, |y, buf| {
        fill_rgb8_row(buf, &fb.color[y * w..][..w], |c| {
            c.to_array().map(|x| to_u8(x, enc))
        })
    })
}

/// Float RGBA scanline EXR of linear HDR values (alpha = coverage). Scanline, not tiled: common
/// readers (tinyexr) crash on tiled files.
pub fn write_rgba_exr(path: &Path, width: u32, height: u32, rgba: &[[f32; 4]]) -> Result<()> {
    let w = width as usize;
    write_exr_of(path, width, height, |x, y| rgba[y * w + x])
}

/// Float RGBA scanline EXR of `px(x, y)` (row 0 at the top), read as the encoder goes: no copy
/// of the image is made.
fn write_exr_of(
    path: &Path,
    width: u32,
    height: u32,
    px: impl Fn(usize, usize) -> [f32; 4] + Sync,
) -> Result<()> {
    use exr::prelude::*;
    let (w, h) = (width as usize, height as usize);
    let channels = SpecificChannels::rgba(|Vec2(x, y)| {
        let p = px(x, y);
        (p[0], p[1], p[2], p[3])
    });
    let image = Image::from_encoded_channels((w, h), Encoding::SMALL_LOSSLESS, channels);
    write_atomic_with(path, |wr| {
        image
            .write()
            .to_buffered(wr)
            .map_err(|e| anyhow::anyhow!("encoding EXR: {e}"))
    })
}

/// The colour buffer as an EXR with coverage in alpha.
pub fn write_color_exr(path: &Path, fb: &Framebuffer) -> Result<()> {
    let w = fb.width as usize;
    write_exr_of(path, fb.width, fb.height, |x, y| {
        let k = y * w + x;
        let c = fb.color[k];
        [c.x, c.y, c.z, if fb.prim[k] == NO_PRIM { 0.0 } else { 1.0 }]
    })
}

/// The files [`write_aux`] writes into its folder.
pub const AUX_FILES: [&str; 3] = ["depth_eye_prim.exr", "prim_id.png", "depth.png"];

/// Depth (EXR, window depth in R, eye depth in G) and primitive id (PNG, a colour per id, and
/// EXR with the id as a float) into `dir`.
pub fn write_aux(dir: &Path, fb: &Framebuffer) -> Result<()> {
    let w = fb.width as usize;
    write_exr_of(&dir.join(AUX_FILES[0]), fb.width, fb.height, |x, y| {
        let k = y * w + x;
        let (d, e, p) = (fb.depth[k], fb.eye_depth[k], fb.prim[k]);
        let id = if p == NO_PRIM { -1.0 } else { p as f32 };
        [
            d,
            if e.is_finite() { e } else { -1.0 },
            id,
            if p == NO_PRIM { 0.0 } else { 1.0 },
        ]
    })?;
    write_png_rows(&dir.join(AUX_FILES[1]), fb.width, fb.height, |y, buf| {
        fill_rgb8_row(buf, &fb.prim[y * w..][..w], id_color)
    })?;
    let dmax = fb
        .depth
        .iter()
        .copied()
        .filter(|&d| d < 1.0)
        .fold(0.0f32, f32::max);
    let dmin = fb.depth.iter().copied().fold(1.0f32, f32::min);
    let span = (dmax - dmin).max(1e-12);
    write_png_rows(&dir.join(AUX_FILES[2]), fb.width, fb.height, |y, buf| {
        fill_rgb8_row(buf, &fb.depth[y * w..][..w], |d| {
            let v = if d >= 1.0 {
                0
            } else {
                to_u8(1.0 - (d - dmin) / span * 0.9, Encoding8::Linear)
            };
            [v, v, v]
        })
    })
}

/// A stable pseudo-random colour for a primitive id (black for none).
pub fn id_color(p: u32) -> [u8; 3] {
    if p == NO_PRIM {
        return [0, 0, 0];
    }
    let h = (p as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    [
        (h >> 40) as u8 | 0x30,
        (h >> 48) as u8 | 0x30,
        (h >> 56) as u8 | 0x30,
    ]
}

/// An image read for comparison: linear float RGB and coverage (from alpha; 1 where absent).
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedImage {
    /// width
    pub width: u32,
    /// height
    pub height: u32,
    /// RGB values (PNG: byte / 255; EXR: as stored)
    pub rgb: Vec<Vec3>,
    /// coverage in [0, 1]
    pub alpha: Vec<f32>,
    /// whether the file is HDR (EXR)
    pub hdr: bool,
}

/// The lowercased extension of `path` ("" without one): which reader an image goes to.
pub fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Open and decode a PNG (or any format the `image` crate recognises in the file), each step's
/// error naming the file.
pub fn decode_png(path: &Path) -> Result<image::DynamicImage> {
    image::ImageReader::open(path)
        .with_context(|| format!("opening {}", path.display()))?
        .with_guessed_format()
        .with_context(|| format!("reading {}", path.display()))?
        .decode()
        .with_context(|| format!("decoding PNG {}", path.display()))
}

/// Read a PNG or EXR file.
pub fn read_image(path: &Path) -> Result<LoadedImage> {
    match extension(path).as_str() {
        "png" => {
            let img = decode_png(path)?.to_rgba32f();
            let (width, height) = img.dimensions();
            let mut rgb = Vec::with_capacity((width * height) as usize);
            let mut alpha = Vec::with_capacity((width * height) as usize);
            for p in img.pixels() {
                rgb.push(Vec3::new(p[0], p[1], p[2]));
                alpha.push(p[3]);
            }
            Ok(LoadedImage {
                width,
                height,
                rgb,
                alpha,
                hdr: false,
            })
        }
        "exr" => {
            use exr::prelude::*;
            let img = read_first_rgba_layer_from_file(
                path,
                |res, _| {
                    let (w, h) = (res.width(), res.height());
                    (w, h, vec![[0.0f32; 4]; w * h])
                },
                |(w, _, px), Vec2(x, y), (r, g, b, a): (f32, f32, f32, f32)| {
                    px[y * *w + x] = [r, g, b, a];
                },
            )
            .with_context(|| format!("decoding EXR {}", path.display()))?;
            let (w, h, px) = img.layer_data.channel_data.pixels;
            Ok(LoadedImage {
                width: w as u32,
                height: h as u32,
                rgb: px.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect(),
                alpha: px.iter().map(|p| p[3]).collect(),
                hdr: true,
            })
        }
        _ => bail!(
            "{}: unsupported image type; expected .png or .exr",
            path.display()
        ),
    }
}
