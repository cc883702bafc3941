//! OBJ input and output through tobj, keeping polygons and the file's normals. Invariant: a
//! returned mesh passes [`shadelab_core::Mesh::validate`]; every failure names the file, and the
//! line where the fault is on one line.
//!
//! Before tobj sees a file, a byte-level pass checks every face index (non-zero, relative ones
//! resolving in range, positive ones within the file's record counts, at least three corners).
//! That pass is needed for correctness, not only for line numbers: tobj 4.0 multiplies texture
//! and normal indices unchecked, which panics on overflow in debug builds and silently picks a
//! wrong record in release builds. Its cost on a 1M-triangle file is in benches/README.md. When
//! anything fails (this pass, tobj, or the mesh invariants, e.g. a NaN coordinate), a slower
//! scan finds the line to blame.

use crate::normals::{Weighting, vertex_normals};
use glam::Vec3;
use shadelab_core::Mesh;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Where a loaded mesh's normals came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalsSource {
    /// Given in the file (`vn` records), one per vertex after single-indexing.
    FromFile,
    /// Missing in the file: computed as area-weighted averages of the face normals
    /// ([`Weighting::Area`], zero-area faces excluded).
    ComputedAreaWeighted,
}

/// A mesh read from an OBJ file.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedObj {
    /// All objects of the file merged into one single-indexed polygon mesh.
    pub mesh: Mesh,
    /// Where the normals came from.
    pub normals: NormalsSource,
}

/// Why an OBJ file could not be used.
#[derive(Debug, Error)]
pub enum ObjError {
    /// tobj failed to read or parse the file, and no single line could be blamed.
    #[error("{path}: {message}")]
    Parse {
        /// the file
        path: PathBuf,
        /// what went wrong
        message: String,
    },
    /// The file parsed but its contents are not a valid mesh.
    #[error("{path}: {source}")]
    Invalid {
        /// the file
        path: PathBuf,
        /// the broken invariant
        source: shadelab_core::MeshError,
    },
    /// A line of the file is malformed.
    #[error("{path}:{line}: {message}")]
    Line {
        /// the file
        path: PathBuf,
        /// 1-based line number
        line: usize,
        /// what is wrong and what was expected
        message: String,
    },
    /// The file has no faces.
    #[error("{path}: {message}")]
    Empty {
        /// the file
        path: PathBuf,
        /// "the file is empty" or "no faces (f lines)"
        message: String,
    },
}

/// Largest OBJ file [`load_obj`] reads (1 GiB, some 15 M triangles with normals), unless the
/// environment variable [`INPUT_LIMIT_ENV`] sets another number of bytes. Checked before
/// reading: the whole file is held in memory while tobj parses it.
pub const MAX_OBJ_BYTES: u64 = 1 << 30;

/// Environment variable that overrides the input size limits (a number of bytes).
pub const INPUT_LIMIT_ENV: &str = "SHADELAB_MAX_INPUT_BYTES";

/// The input size limit: [`INPUT_LIMIT_ENV`] if set to a number of bytes, else `default`.
pub fn input_limit(default: u64) -> u64 {
    std::env::var(INPUT_LIMIT_ENV)
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(default)
}

/// Read at most `limit` bytes of `path`, naming what `what` is in the errors. `-` (and
/// `/dev/stdin`), FIFOs and regular files are read as streams with the limit enforced while
/// reading; folders, block devices and character devices such as `/dev/zero` are refused before
/// a byte is read; a file over the limit is refused with a message that says how to raise it.
pub fn read_with_limit(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, String> {
    use std::io::{IsTerminal as _, Read as _};
    use std::os::unix::fs::FileTypeExt as _;
    let too_big = |size: Option<u64>| {
        let size = size.map_or("larger than the limit".to_string(), |n| {
            format!("{n} bytes, over the limit")
        });
        format!(
            "the file is {size} of {limit} bytes for {what}; set {INPUT_LIMIT_ENV}=BYTES to \
             raise it"
        )
    };
    let refuse_type = |t: std::fs::FileType| -> Result<(), String> {
        if t.is_dir() {
            Err(format!("is a folder; expected {what}"))
        } else if t.is_char_device() || t.is_block_device() {
            Err(format!(
                "is a device, not a file; expected {what} (a regular file, a pipe or '-' for \
                 standard input)"
            ))
        } else {
            Ok(())
        }
    };
    let read_stream = |r: &mut dyn std::io::Read, hint: u64| -> Result<Vec<u8>, String> {
        let mut bytes = Vec::new();
        bytes
            .try_reserve(hint.min(limit) as usize)
            .map_err(|e| format!("cannot allocate {hint} bytes to read it: {e}"))?;
        r.take(limit.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(|e| format!("cannot read the file: {e}"))?;
        if bytes.len() as u64 > limit {
            return Err(too_big(None));
        }
        Ok(bytes)
    };
    if path.as_os_str() == "-" {
        // Standard input redirected from a device (`< /dev/zero`) is refused like the device;
        // a terminal is read until end of input.
        if !std::io::stdin().is_terminal()
            && let Ok(m) = std::fs::metadata("/dev/stdin")
        {
            refuse_type(m.file_type())?;
        }
        return read_stream(&mut std::io::stdin().lock(), 0);
    }
    // Inspected before opening, so that a device is never opened; checked again on the opened
    // file in case the path changed in between.
    let before = std::fs::metadata(path).map_err(|e| format!("cannot read the file: {e}"))?;
    refuse_type(before.file_type())?;
    let mut f = std::fs::File::open(path).map_err(|e| format!("cannot read the file: {e}"))?;
    let meta = f
        .metadata()
        .map_err(|e| format!("cannot read the file: {e}"))?;
    refuse_type(meta.file_type())?;
    if meta.is_file() && meta.len() > limit {
        return Err(too_big(Some(meta.len())));
    }
    read_stream(&mut f, meta.len())
}

fn read_limited(path: &Path) -> Result<Vec<u8>, String> {
    read_with_limit(path, input_limit(MAX_OBJ_BYTES), "an OBJ file")
}

/// Read an OBJ file as one polygon mesh (faces are not triangulated). Polylines (`l`) are
/// ignored; materials are not read. A `v` record's optional w divides x, y, z (as tobj does).
pub fn load_obj(path: &Path) -> Result<LoadedObj, ObjError> {
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ..Default::default()
    };
    let bytes = read_limited(path).map_err(|message| ObjError::Parse {
        path: path.to_owned(),
        message,
    })?;
    let bytes = match indices_ok(&bytes) {
        None => return Err(locate(path, "malformed face record")),
        // tobj reads an `l` record of three or more points as a polygon: drop polylines.
        Some(true) => without_polylines(&bytes),
        Some(false) => bytes,
    };
    // With indices checked tobj is not known to panic; the guard turns one into an error.
    let loaded = std::panic::catch_unwind(|| {
        tobj::load_obj_buf(&mut std::io::Cursor::new(&bytes), &opts, |_| {
            // Materials are not used: do not open .mtl files.
            Err(tobj::LoadError::OpenFileFailed)
        })
    });
    let models = match loaded {
        Ok(Ok((models, _materials))) => models,
        Ok(Err(e)) => return Err(locate(path, &format!("tobj: {e}"))),
        Err(_) => return Err(locate(path, "tobj panicked while parsing")),
    };
    match assemble(&models) {
        Ok(Some(l)) => Ok(l),
        Ok(None) => Err(locate(path, "no faces")),
        Err(source) => match locate(path, &source.to_string()) {
            ObjError::Parse { .. } => Err(ObjError::Invalid {
                path: path.to_owned(),
                source,
            }),
            e => Err(e),
        },
    }
}

fn assemble(models: &[tobj::Model]) -> Result<Option<LoadedObj>, shadelab_core::MeshError> {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices: Vec<u32> = Vec::new();
    let mut offsets: Vec<u32> = vec![0];
    let mut all_have_normals = true;
    for m in models {
        let mesh = &m.mesh;
        let base = positions.len() as u32;
        let nv = mesh.positions.len() / 3;
        positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if mesh.normals.len() == mesh.positions.len() {
            normals.extend(
                mesh.normals
                    .chunks_exact(3)
                    .map(|n| Vec3::new(n[0], n[1], n[2])),
            );
        } else {
            all_have_normals = false;
            normals.extend(std::iter::repeat_n(Vec3::ZERO, nv));
        }
        indices.extend(mesh.indices.iter().map(|&i| i + base));
        let start = *offsets.last().expect("offsets start with 0");
        if mesh.face_arities.is_empty() {
            // tobj leaves the arities empty when every face is a triangle.
            offsets.extend((1..=mesh.indices.len() as u32 / 3).map(|k| start + 3 * k));
        } else {
            let mut at = start;
            for &a in &mesh.face_arities {
                at += a;
                offsets.push(at);
            }
        }
    }
    if offsets.len() < 2 {
        return Ok(None);
    }
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        scalars: Vec::new(),
        indices,
        offsets,
    };
    mesh.validate()?;
    let source = if all_have_normals {
        mesh = mesh.with_normals(normals)?;
        NormalsSource::FromFile
    } else {
        mesh.normals = vertex_normals(&mesh, Weighting::Area).normals;
        NormalsSource::ComputedAreaWeighted
    };
    Ok(Some(LoadedObj {
        mesh,
        normals: source,
    }))
}

/// Fast check of every `f` record: at least three corners, and each index (vertex, texture,
/// normal) a non-zero integer that resolves in range (negative: relative to the records read so
/// far; positive: at most the file's count), and likewise every `l` record (≥ 2 corners).
/// `None` means "run [`scan`] to say where"; `Some(has_polylines)` otherwise.
fn indices_ok(bytes: &[u8]) -> Option<bool> {
    let mut polylines = false;
    let mut seen = [0i64; 3];
    let mut max_pos = [0i64; 3];
    for line in bytes.split(|&b| b == b'\n') {
        let mut i = 0;
        while i < line.len() && (line[i] == b' ' || line[i] == b'\t') {
            i += 1;
        }
        let rest = &line[i..];
        let ws = |k: usize| rest.len() > k && (rest[k] == b' ' || rest[k] == b'\t');
        if rest.first() == Some(&b'v') {
            if ws(1) {
                seen[0] += 1;
            } else if rest.get(1) == Some(&b't') && ws(2) {
                seen[1] += 1;
            } else if rest.get(1) == Some(&b'n') && ws(2) {
                seen[2] += 1;
            }
            continue;
        }
        // `f` faces and `l` polylines (tobj parses both alike; polylines are dropped later).
        let min_corners = match rest.first() {
            Some(b'f') if ws(1) => 3,
            Some(b'l') if ws(1) => {
                polylines = true;
                2
            }
            _ => continue,
        };
        let mut corners = 0;
        // tobj reads no comment after a record: a `#` here fails the digit check below.
        let body = &rest[1..];
        for tok in body
            .split(|&b| b == b' ' || b == b'\t' || b == b'\r')
            .filter(|t| !t.is_empty())
        {
            corners += 1;
            for (slot, part) in tok.split(|&b| b == b'/').enumerate() {
                if slot > 2 {
                    return None;
                }
                if part.is_empty() {
                    if slot == 0 {
                        return None;
                    }
                    continue;
                }
                let (neg, digits) = match part[0] {
                    b'-' => (true, &part[1..]),
                    b'+' => (false, &part[1..]),
                    _ => (false, part),
                };
                if digits.is_empty() || digits.len() > 18 {
                    return None;
                }
                let mut v = 0i64;
                for &d in digits {
                    if !d.is_ascii_digit() {
                        return None;
                    }
                    v = 10 * v + (d - b'0') as i64;
                }
                if v == 0 || (neg && v > seen[slot]) {
                    return None;
                }
                if !neg {
                    max_pos[slot] = max_pos[slot].max(v);
                }
            }
        }
        if corners < min_corners {
            return None;
        }
    }
    (0..3).all(|k| max_pos[k] <= seen[k]).then_some(polylines)
}

/// The text with its `l` records removed.
fn without_polylines(bytes: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len());
    for line in bytes.split_inclusive(|&b| b == b'\n') {
        let t = line.trim_ascii_start();
        let polyline =
            t.first() == Some(&b'l') && t.get(1).is_some_and(|b| b.is_ascii_whitespace());
        if !polyline {
            out.extend_from_slice(line);
        }
    }
    out
}

/// Find the line that made loading fail; `fallback` is used when no line is to blame.
fn locate(path: &Path, fallback: &str) -> ObjError {
    let bytes = match read_limited(path) {
        Ok(b) => b,
        Err(message) => {
            return ObjError::Parse {
                path: path.to_owned(),
                message,
            };
        }
    };
    let text = String::from_utf8_lossy(&bytes);
    match scan(&text) {
        Scan::Fault { line, message } => ObjError::Line {
            path: path.to_owned(),
            line,
            message,
        },
        Scan::Empty(message) => ObjError::Empty {
            path: path.to_owned(),
            message: message.into(),
        },
        Scan::Clean => ObjError::Parse {
            path: path.to_owned(),
            message: fallback.to_owned(),
        },
    }
}

/// What [`scan`] found.
#[derive(Debug, PartialEq, Eq)]
enum Scan {
    /// The first malformed line.
    Fault { line: usize, message: String },
    /// No faces at all.
    Empty(&'static str),
    /// Nothing this scan checks is wrong.
    Clean,
}

/// Check the records tobj and the mesh invariants need: `v`/`vn` coordinates (three finite
/// numbers), `f` records (at least three corners; every index a non-zero integer that resolves
/// in range, negative ones relative to the records read so far, positive ones against the
/// file's totals, as tobj resolves them).
fn scan(text: &str) -> Scan {
    let records = || {
        text.lines().enumerate().filter_map(|(i, l)| {
            let mut t = l.split_whitespace();
            t.next()
                .filter(|k| !k.starts_with('#'))
                .map(|k| (i + 1, k, t))
        })
    };
    let mut totals = [0i64; 3];
    for (_, k, _) in records() {
        match k {
            "v" => totals[0] += 1,
            "vt" => totals[1] += 1,
            "vn" => totals[2] += 1,
            _ => {}
        }
    }
    let mut seen = [0i64; 3];
    let mut faces = 0usize;
    let fault = |line: usize, message: String| Scan::Fault { line, message };
    for (line, k, mut rest) in records() {
        match k {
            "v" | "vn" => {
                let what = if k == "v" { "vertex" } else { "normal" };
                let toks: Vec<&str> = rest.collect();
                let expected = if k == "v" {
                    "x y z, x y z w or x y z r g b (tobj reads no comment after a record)"
                } else {
                    "x y z"
                };
                let ok_count = if k == "v" {
                    matches!(toks.len(), 3 | 4 | 6)
                } else {
                    toks.len() >= 3
                };
                // tobj reads the first three values of a normal and ignores the rest.
                let toks = if k == "vn" {
                    &toks[..toks.len().min(3)]
                } else {
                    &toks[..]
                };
                if !ok_count {
                    return fault(
                        line,
                        format!(
                            "{what} record `{k}` has {} value(s); expected {expected}",
                            toks.len()
                        ),
                    );
                }
                let names = [
                    "x",
                    "y",
                    "z",
                    if toks.len() == 4 { "w" } else { "r" },
                    "g",
                    "b",
                ];
                for (tok, axis) in toks.iter().zip(names) {
                    match tok.parse::<f32>() {
                        Ok(c) if c.is_finite() && !(axis == "w" && c == 0.0) => {}
                        Ok(_) => {
                            return fault(
                                line,
                                format!(
                                    "{what} coordinate {axis} = {tok:?} is not a finite{} number",
                                    if axis == "w" { ", non-zero" } else { "" }
                                ),
                            );
                        }
                        Err(_) => {
                            return fault(
                                line,
                                format!("{what} coordinate {axis} = {tok:?} is not a number"),
                            );
                        }
                    }
                }
                seen[if k == "v" { 0 } else { 2 }] += 1;
            }
            "vt" => {
                let toks: Vec<&str> = rest.take(2).collect();
                if toks.len() < 2 || toks.iter().any(|t| t.parse::<f32>().is_err()) {
                    return fault(
                        line,
                        format!("texture record `vt` needs 2 numbers (u v), got {toks:?}"),
                    );
                }
                seen[1] += 1;
            }
            "usemtl" if rest.next().is_none() => {
                return fault(line, "`usemtl` needs a material name".into());
            }
            "f" | "l" => {
                let corners: Vec<&str> = rest.collect();
                let (min, what) = if k == "f" {
                    (3, "face")
                } else {
                    (2, "polyline")
                };
                if corners.len() < min {
                    return fault(
                        line,
                        format!(
                            "{what} has {} corner(s); a {what} needs at least {min}",
                            corners.len()
                        ),
                    );
                }
                for c in corners {
                    if c.split('/').count() > 3 {
                        return fault(
                            line,
                            format!("face corner {c:?}: expected v, v/vt, v//vn or v/vt/vn"),
                        );
                    }
                    for (slot, part) in c.split('/').enumerate().take(3) {
                        if part.is_empty() && slot > 0 {
                            continue; // `v//vn` or `v/vt/`
                        }
                        let what = ["vertex", "texture", "normal"][slot];
                        let Ok(i) = part.parse::<i64>() else {
                            return fault(
                                line,
                                format!(
                                    "face corner {c:?}: {what} index {part:?} is not an integer"
                                ),
                            );
                        };
                        if i == 0 {
                            return fault(
                                line,
                                format!(
                                    "face corner {c:?}: {what} index 0 is invalid (OBJ indices start at 1; negative ones count back from the last record)"
                                ),
                            );
                        }
                        if i < 0 && seen[slot] + i < 0 {
                            return fault(
                                line,
                                format!(
                                    "face corner {c:?}: relative {what} index {i} reaches before the first record ({} {what} record(s) read so far)",
                                    seen[slot]
                                ),
                            );
                        }
                        if i > totals[slot] {
                            return fault(
                                line,
                                format!(
                                    "face corner {c:?}: {what} index {i} is out of range (the file has {} {what} record(s))",
                                    totals[slot]
                                ),
                            );
                        }
                    }
                }
                faces += (k == "f") as usize;
            }
            _ => {}
        }
    }
    if text.trim().is_empty() {
        Scan::Empty("the file is empty; expected OBJ records (v, f)")
    } else if faces == 0 {
        Scan::Empty("the file has no faces (f records)")
    } else {
        Scan::Clean
    }
}

/// The mesh as OBJ text: `v` records (shortest round-trip decimals, so reading back gives the
/// same f32 bits), `vn` records if the mesh has normals, and one `f` record per polygon
/// (`v//vn` when normals are present). Scalars are not written (OBJ has no such record).
pub fn obj_to_string(mesh: &Mesh) -> String {
    let mut s = String::with_capacity(40 * mesh.positions.len() + 24 * mesh.indices.len() + 64);
    s.push_str("# written by shadelab\n");
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    let with_normals = !mesh.normals.is_empty();
    for n in &mesh.normals {
        let _ = writeln!(s, "vn {} {} {}", n.x, n.y, n.z);
    }
    for face in mesh.faces() {
        s.push('f');
        for &i in face {
            if with_normals {
                let _ = write!(s, " {}//{}", i + 1, i + 1);
            } else {
                let _ = write!(s, " {}", i + 1);
            }
        }
        s.push('\n');
    }
    s
}
