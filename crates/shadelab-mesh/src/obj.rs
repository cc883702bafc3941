//! OBJ input and output, keeping polygons, the file's normals and where every record came from.
//! Invariant: a returned mesh passes [`shadelab_core::Mesh::validate`]; every failure names the
//! file, and the line where the fault is on one line.
//!
//! The reader is this crate's own single pass over the bytes (one line at a time, no
//! intermediate strings), so every malformed record is reported at its line as it is met; the
//! only checks left to the end are positive indices that point forward in the file, which OBJ
//! allows. It reads OBJ as exporters write it (Blender, Maya, 3ds Max, ZBrush, scanners):
//! - `#` starts a comment anywhere on a line; a line ending in `\` continues on the next; CRLF;
//! - `o` and `g` name parts of one mesh and do not change its connectivity: vertices are the
//!   file's `v` records wherever they are used (texture coordinates, which shadelab does not
//!   use, do not split vertices either);
//! - `vn` indices are per corner: a corner with one keeps it, a corner without gets a computed
//!   normal, as do whole files without `vn`;
//! - computed normals follow the smoothing groups as Blender and Maya read them: faces in one
//!   group `s N` are smooth across their shared vertices, `s off` / `s 0` faces get their facet
//!   normal, and faces before any `s` record form one smooth group;
//! - `usemtl`, `mtllib`, `vp`, `l` (polylines), `p` and free-form records are checked where
//!   they index records and otherwise ignored (materials are not read).
//!
//! A mesh vertex is one `v` record with one normal (given or per smoothing group), so a `v`
//! record used with two normals is two mesh vertices; [`LoadedObj::vertex_records`] maps every
//! mesh vertex back to its record, and [`LoadedObj::face_lines`] every face to its line.

use crate::fxhash::FxHashMap;
use crate::normals::{Weighting, vertex_normals};
use glam::Vec3;
use shadelab_core::Mesh;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Where a loaded mesh's normals came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalsSource {
    /// Given in the file (`vn` records) at every corner.
    FromFile,
    /// Given at some corners; the others (`computed_faces` faces have at least one) got
    /// computed normals as [`NormalsSource::ComputedAreaWeighted`] describes.
    Partial {
        /// Faces with at least one corner without a `vn` index.
        computed_faces: usize,
    },
    /// Missing in the file: computed as area-weighted averages of the face normals
    /// ([`Weighting::Area`], zero-area faces excluded) within each smoothing group (facet
    /// normals under `s off`).
    ComputedAreaWeighted,
}

/// A mesh read from an OBJ file.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedObj {
    /// All objects and groups of the file merged into one single-indexed polygon mesh. Mesh
    /// vertices come in the order of their `v` records (records no face uses are left out),
    /// followed by the extra copies a record needs for a second normal.
    pub mesh: Mesh,
    /// Where the normals came from.
    pub normals: NormalsSource,
    /// Per mesh vertex, its `v` record (0-based: the file's 1-based record number minus one).
    pub vertex_records: Vec<u32>,
    /// Per `v` record, its line (1-based).
    pub record_lines: Vec<u32>,
    /// Per mesh face (the file's `f` records in order), its line (1-based; the first line of a
    /// continued record).
    pub face_lines: Vec<u32>,
    /// What the reader accepted but a user should know (e.g. faces without normals in a file
    /// that has them).
    pub warnings: Vec<String>,
}

impl LoadedObj {
    /// The 1-based `v` record number of mesh vertex `v`.
    pub fn record_number(&self, v: u32) -> u32 {
        self.vertex_records[v as usize] + 1
    }

    /// The line of mesh vertex `v`'s `v` record.
    pub fn vertex_line(&self, v: u32) -> u32 {
        self.record_lines[self.vertex_records[v as usize] as usize]
    }

    /// The mesh over the file's `v` records: the same faces with every corner naming its
    /// record (so two mesh vertices of one record are one vertex here), positions of every
    /// record (unused ones included) and no normals. Connectivity checks read this one.
    pub fn record_mesh(&self) -> Mesh {
        let mut positions = vec![Vec3::ZERO; self.record_lines.len()];
        for (v, &r) in self.vertex_records.iter().enumerate() {
            positions[r as usize] = self.mesh.positions[v];
        }
        Mesh {
            positions,
            normals: Vec::new(),
            scalars: Vec::new(),
            indices: self
                .mesh
                .indices
                .iter()
                .map(|&i| self.vertex_records[i as usize])
                .collect(),
            offsets: self.mesh.offsets.clone(),
        }
    }
}

/// Why an OBJ file could not be used.
#[derive(Debug, Error)]
pub enum ObjError {
    /// The file could not be read, and no single line could be blamed.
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
/// reading: the whole file is held in memory while it is parsed.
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

/// Read an OBJ file as one polygon mesh (faces are not triangulated), in the dialects the module
/// docs list. A `v` record's optional w divides x, y, z; the colours of `v x y z r g b` are
/// ignored.
pub fn load_obj(path: &Path) -> Result<LoadedObj, ObjError> {
    let bytes = read_limited(path).map_err(|message| ObjError::Parse {
        path: path.to_owned(),
        message,
    })?;
    parse_obj(&bytes, path)
}

/// [`load_obj`] on bytes already read; errors name `path`.
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<LoadedObj, ObjError> {
    let fault = |f: Fault| match f {
        Fault::Line(line, message) => ObjError::Line {
            path: path.to_owned(),
            line: line as usize,
            message,
        },
        Fault::Empty(message) => ObjError::Empty {
            path: path.to_owned(),
            message: message.into(),
        },
        Fault::Invalid(source) => ObjError::Invalid {
            path: path.to_owned(),
            source,
        },
    };
    parse_in_chunks(bytes, CHUNK_BYTES).map_err(fault)
}

/// Bytes per chunk of the parallel reading: large enough that a chunk's own vectors and the join
/// cost little, small enough that two or more cores share a 10 MB file evenly.
const CHUNK_BYTES: usize = 1 << 20;

/// Read the file in line-aligned chunks of about `chunk` bytes, in parallel, joined in file
/// order into what one pass over the whole file collects; any fault (and any check that needs
/// what earlier chunks hold, such as a relative index reaching before the first record) sends
/// the file to the one-pass reader, so errors are exactly the one-pass reader's. The chunks
/// depend on the bytes and `chunk` only, and the join on the chunks only: the result does not
/// depend on the thread count.
fn parse_in_chunks(bytes: &[u8], chunk: usize) -> Result<LoadedObj, Fault> {
    use rayon::prelude::*;
    let bounds = chunk_bounds(bytes, chunk);
    if bounds.len() > 2 {
        let parts: Option<Vec<(Reader, u32)>> = bounds
            .par_windows(2)
            .map(|w| {
                let part = &bytes[w[0]..w[1]];
                let mut r = Reader {
                    chunked: true,
                    offsets: vec![0],
                    ..Reader::default()
                };
                for_each_record(part, |line, rec| r.record(line, rec)).ok()?;
                let lines = memchr::memchr_iter(b'\n', part).count() as u32;
                Some((r, lines))
            })
            .collect();
        if let Some(mut r) = parts.and_then(join_chunks)
            && r.finish(bytes).is_ok()
        {
            return assemble(r);
        }
    }
    let mut r = Reader {
        group: DEFAULT_GROUP,
        offsets: vec![0],
        ..Reader::default()
    };
    for_each_record(bytes, |line, rec| r.record(line, rec))?;
    r.finish(bytes)?;
    assemble(r)
}

/// Chunk boundaries (0, …, `bytes.len()`): each cut just after a line end, about `chunk` bytes
/// apart, never after a line that a `\` continues.
fn chunk_bounds(bytes: &[u8], chunk: usize) -> Vec<usize> {
    let chunk = chunk.max(1);
    let mut bounds = vec![0];
    let mut pos = chunk;
    while pos < bytes.len() {
        let Some(k) = memchr::memchr(b'\n', &bytes[pos..]) else {
            break;
        };
        let mut nl = pos + k;
        loop {
            let start = memchr::memrchr(b'\n', &bytes[..nl]).map_or(0, |s| s + 1);
            if !clean(&bytes[start..nl]).ends_with(b"\\") {
                break;
            }
            match memchr::memchr(b'\n', &bytes[nl + 1..]) {
                Some(k) => nl += 1 + k,
                None => {
                    nl = bytes.len();
                    break;
                }
            }
        }
        let cut = nl + 1;
        if cut >= bytes.len() {
            break;
        }
        bounds.push(cut);
        pos = cut + chunk;
    }
    bounds.push(bytes.len());
    bounds
}

/// Join chunk readers (with their line counts) in file order into the one-pass reader's state:
/// records, corners and lines renumbered past the earlier chunks, relative indices resolved,
/// faces before a chunk's first `s` record given the group in force at the chunk's start.
/// `None` where a relative index reaches before the first record or a positive one past the
/// file's records (the one-pass reader then names the line).
fn join_chunks(parts: Vec<(Reader, u32)>) -> Option<Reader> {
    let mut out = Reader {
        group: DEFAULT_GROUP,
        offsets: vec![0],
        ..Reader::default()
    };
    let mut line_base = 0u32;
    let mut max_index = [0u64; 3];
    for (mut part, lines) in parts {
        let base = [
            out.positions.len() as u64,
            out.textures,
            out.normals.len() as u64,
        ];
        for &(corner, slot, local) in &part.relative {
            let abs = u32::try_from(base[slot] as i64 + local).ok()?;
            match slot {
                0 if corner != usize::MAX => part.corners[corner].0 = abs,
                2 if corner != usize::MAX => part.corners[corner].1 = abs,
                _ => {}
            }
        }
        for s in 0..3 {
            max_index[s] = max_index[s].max(part.max_index[s]);
        }
        out.positions.append(&mut part.positions);
        out.record_lines
            .extend(part.record_lines.iter().map(|l| l + line_base));
        out.textures += part.textures;
        out.normals.append(&mut part.normals);
        let corner_base = out.corners.len() as u32;
        out.corners.append(&mut part.corners);
        out.offsets
            .extend(part.offsets[1..].iter().map(|o| o + corner_base));
        out.face_lines
            .extend(part.face_lines.iter().map(|l| l + line_base));
        let lead = part.leading_faces.unwrap_or(part.face_groups.len());
        out.face_groups.extend(std::iter::repeat_n(out.group, lead));
        out.face_groups.extend_from_slice(&part.face_groups[lead..]);
        if part.leading_faces.is_some() {
            out.group = part.group;
        }
        line_base += lines;
    }
    (0..3).all(|s| max_index[s] <= out.seen(s)).then_some(out)
}

/// Why parsing stopped.
enum Fault {
    Line(u32, String),
    Empty(&'static str),
    Invalid(shadelab_core::MeshError),
}

/// Corner slot without a `vn` index.
const NO_NORMAL: u32 = u32::MAX;
/// Smoothing group of `s off` / `s 0` faces (each face gets its facet normal).
const FACETED: u32 = u32::MAX;
/// Smoothing group of faces before any `s` record: one group, smooth (distinct from `s N`,
/// which is stored as N).
const DEFAULT_GROUP: u32 = 0;

/// What one pass over the records collects.
#[derive(Default)]
struct Reader {
    positions: Vec<Vec3>,
    record_lines: Vec<u32>,
    textures: u64,
    normals: Vec<Vec3>,
    /// `(v record, vn record or NO_NORMAL)` per corner, 0-based.
    corners: Vec<(u32, u32)>,
    offsets: Vec<u32>,
    face_lines: Vec<u32>,
    face_groups: Vec<u32>,
    group: u32,
    /// Positive indices past the records read so far: `(line, slot, index, corner)`, checked
    /// against the file's totals at the end.
    forward: Vec<(u32, usize, u64, String)>,
    /// Reading one chunk of a file ([`parse_in_chunks`]): the records before it are unknown, so
    /// relative indices go to `relative` and positive ones to `max_index`, both checked when the
    /// chunks are joined.
    chunked: bool,
    /// Chunked: `(corner or usize::MAX, slot, index relative to the chunk's first record)` of
    /// every relative index.
    relative: Vec<(usize, usize, i64)>,
    /// Chunked: the largest positive index per slot.
    max_index: [u64; 3],
    /// Chunked: faces before the chunk's first `s` record, if it has one.
    leading_faces: Option<usize>,
}

const SLOT_NAMES: [&str; 3] = ["vertex", "texture", "normal"];

/// Call `each(line, record)` for every logical record of the file: comments (`#` to the end of
/// the line) removed, `\`-continued lines joined, trailing white space and `\r` trimmed, blank
/// records skipped; `line` is the (first) line's 1-based number.
fn for_each_record(
    bytes: &[u8],
    mut each: impl FnMut(u32, &[u8]) -> Result<(), Fault>,
) -> Result<(), Fault> {
    let mut lines = Lines(Some(bytes));
    let mut number = 0u32;
    let mut joined: Vec<u8> = Vec::new();
    while let Some(raw) = lines.next() {
        number += 1;
        let first = number;
        let line = clean(raw);
        if let Some(head) = line.strip_suffix(b"\\") {
            joined.clear();
            joined.extend_from_slice(head);
            for next in lines.by_ref() {
                number += 1;
                joined.push(b' ');
                let next = clean(next);
                match next.strip_suffix(b"\\") {
                    Some(h) => joined.extend_from_slice(h),
                    None => {
                        joined.extend_from_slice(next);
                        break;
                    }
                }
            }
            let rec = joined.trim_ascii();
            if !rec.is_empty() {
                each(first, rec)?;
            }
        } else if !line.is_empty() {
            each(first, line)?;
        }
    }
    Ok(())
}

/// A line without its comment (`#` to the end) and surrounding white space (`\r` included).
fn clean(line: &[u8]) -> &[u8] {
    let line = match memchr::memchr(b'#', line) {
        Some(k) => &line[..k],
        None => line,
    };
    line.trim_ascii()
}

/// The pieces of the bytes between line ends (`split` at `\n`, found with SIMD by `memchr`).
struct Lines<'a>(Option<&'a [u8]>);

impl<'a> Iterator for Lines<'a> {
    type Item = &'a [u8];
    fn next(&mut self) -> Option<&'a [u8]> {
        let rest = self.0.take()?;
        match memchr::memchr(b'\n', rest) {
            Some(k) => {
                self.0 = Some(&rest[k + 1..]);
                Some(&rest[..k])
            }
            None => Some(rest),
        }
    }
}

/// White-space separated tokens of a record.
fn tokens(rec: &[u8]) -> impl Iterator<Item = &[u8]> {
    rec.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

fn show(tok: &[u8]) -> String {
    format!("{:?}", String::from_utf8_lossy(tok))
}

fn number(tok: &[u8]) -> Option<f32> {
    std::str::from_utf8(tok).ok()?.parse().ok()
}

/// An OBJ index: a non-zero integer with an optional sign. `None` if not an integer that fits.
fn index(tok: &[u8]) -> Option<i64> {
    let (neg, digits) = match tok.first()? {
        b'-' => (true, &tok[1..]),
        b'+' => (false, &tok[1..]),
        _ => (false, tok),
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
    Some(if neg { -v } else { v })
}

impl Reader {
    fn seen(&self, slot: usize) -> u64 {
        match slot {
            0 => self.positions.len() as u64,
            1 => self.textures,
            _ => self.normals.len() as u64,
        }
    }

    fn record(&mut self, line: u32, rec: &[u8]) -> Result<(), Fault> {
        let mut t = tokens(rec);
        let key = t.next().unwrap_or_default();
        let err = |m: String| Err(Fault::Line(line, m));
        match key {
            b"v" | b"vn" => {
                let what = if key == b"v" { "vertex" } else { "normal" };
                let mut vals = [0f32; 6];
                let mut n = 0;
                // A record that is UTF-8 (every one exporters write) is checked once, not token
                // by token; the tokens and numbers are the same either way.
                let mut text = std::str::from_utf8(rec)
                    .ok()
                    .map(|s| s.split_ascii_whitespace().skip(1));
                let mut raw = if text.is_none() { Some(t) } else { None };
                let mut next = || match (&mut text, &mut raw) {
                    (Some(it), _) => it.next().map(|s| (s.as_bytes(), s.parse::<f32>().ok())),
                    (None, Some(it)) => it.next().map(|b| (b, number(b))),
                    (None, None) => None,
                };
                while let Some((tok, value)) = next() {
                    if n == 6 {
                        n += 1;
                        break;
                    }
                    let axis = if key == b"vn" && n >= 3 {
                        break; // the values after a normal's third are ignored
                    } else {
                        ["x", "y", "z", "w", "g", "b"][n]
                    };
                    let Some(c) = value else {
                        let axis = if n == 3 { "w or r" } else { axis };
                        return err(format!(
                            "{what} coordinate {axis} = {} is not a number",
                            show(tok)
                        ));
                    };
                    if !c.is_finite() {
                        return err(format!(
                            "{what} coordinate {axis} = {} is not a finite number",
                            show(tok)
                        ));
                    }
                    vals[n] = c;
                    n += 1;
                }
                if key == b"vn" {
                    if n < 3 {
                        return err(format!(
                            "normal record `vn` has {n} value(s); expected x y z"
                        ));
                    }
                    self.normals.push(Vec3::new(vals[0], vals[1], vals[2]));
                    return Ok(());
                }
                let mut p = Vec3::new(vals[0], vals[1], vals[2]);
                match n {
                    3 | 6 => {}
                    4 => {
                        let w = vals[3];
                        if w == 0.0 {
                            return err(
                                "vertex coordinate w = 0 is not a finite, non-zero number".into()
                            );
                        }
                        p /= w;
                        if !p.is_finite() {
                            return err(format!(
                                "vertex ({}, {}, {}) / w = {w} is not a finite position",
                                vals[0], vals[1], vals[2]
                            ));
                        }
                    }
                    _ => {
                        return err(format!(
                            "vertex record `v` has {} value(s); expected x y z, x y z w or \
                             x y z r g b",
                            if n > 6 {
                                "more than 6".to_string()
                            } else {
                                n.to_string()
                            }
                        ));
                    }
                }
                self.positions.push(p);
                self.record_lines.push(line);
            }
            b"vt" => {
                let toks: Vec<&[u8]> = t.take(2).collect();
                if toks.len() < 2 || toks.iter().any(|t| number(t).is_none()) {
                    let shown: Vec<String> = toks.iter().map(|t| show(t)).collect();
                    return err(format!(
                        "texture record `vt` needs 2 numbers (u v), got [{}]",
                        shown.join(", ")
                    ));
                }
                self.textures += 1;
            }
            b"f" | b"l" => {
                let face = key == b"f";
                let (min, what) = if face { (3, "face") } else { (2, "polyline") };
                let mut count = 0;
                for c in t {
                    count += 1;
                    let mut slots = [NO_NORMAL; 3];
                    for (slot, part) in c.split(|&b| b == b'/').enumerate() {
                        if slot > 2 {
                            return err(format!(
                                "{what} corner {}: expected v, v/vt, v//vn or v/vt/vn",
                                show(c)
                            ));
                        }
                        if part.is_empty() && slot > 0 {
                            continue; // `v//vn` or `v/vt/`
                        }
                        let name = SLOT_NAMES[slot];
                        let Some(i) = index(part) else {
                            return err(format!(
                                "{what} corner {}: {name} index {} is not an integer (or has more \
                                 than 18 digits)",
                                show(c),
                                show(part)
                            ));
                        };
                        let seen = self.seen(slot);
                        let abs = if i == 0 {
                            return err(format!(
                                "{what} corner {}: {name} index 0 is invalid (OBJ indices start \
                                 at 1; negative ones count back from the last record)",
                                show(c)
                            ));
                        } else if i < 0 && self.chunked {
                            let corner = if face { self.corners.len() } else { usize::MAX };
                            self.relative.push((corner, slot, seen as i64 + i));
                            0
                        } else if i < 0 {
                            if (-i) as u64 > seen {
                                return err(format!(
                                    "{what} corner {}: relative {name} index {i} reaches before \
                                     the first record ({seen} {name} record(s) read so far)",
                                    show(c)
                                ));
                            }
                            seen - (-i) as u64
                        } else {
                            if i as u64 > seen {
                                if i >= NO_NORMAL as i64 {
                                    return err(format!(
                                        "{what} corner {}: {name} index {i} is out of range (at \
                                         most {} records of a kind are read)",
                                        show(c),
                                        NO_NORMAL - 1
                                    ));
                                }
                                if self.chunked {
                                    self.max_index[slot] = self.max_index[slot].max(i as u64);
                                } else {
                                    self.forward.push((
                                        line,
                                        slot,
                                        i as u64,
                                        String::from_utf8_lossy(c).into_owned(),
                                    ));
                                }
                            }
                            i as u64 - 1
                        };
                        slots[slot] = abs as u32;
                    }
                    if face {
                        self.corners.push((slots[0], slots[2]));
                    }
                }
                if count < min {
                    if face {
                        self.corners
                            .truncate(*self.offsets.last().unwrap_or(&0) as usize);
                    }
                    return err(format!(
                        "{what} has {count} corner(s); a {what} needs at least {min}"
                    ));
                }
                if face {
                    self.offsets.push(self.corners.len() as u32);
                    self.face_lines.push(line);
                    self.face_groups.push(self.group);
                }
            }
            b"s" => {
                if self.leading_faces.is_none() {
                    self.leading_faces = Some(self.face_lines.len());
                }
                let Some(g) = t.next() else {
                    return err("smoothing group `s` needs a group number or `off`".into());
                };
                self.group = if g.eq_ignore_ascii_case(b"off") {
                    FACETED
                } else {
                    match index(g) {
                        Some(0) => FACETED,
                        Some(n) if n > 0 && n < FACETED as i64 => n as u32,
                        _ => {
                            return err(format!(
                                "smoothing group {}: expected a group number (1, 2, …) or `off` \
                                 (or 0)",
                                show(g)
                            ));
                        }
                    }
                };
            }
            b"usemtl" if t.next().is_none() => {
                return err("`usemtl` needs a material name".into());
            }
            _ => {}
        }
        Ok(())
    }

    /// The checks that need the whole file: forward indices within the totals, faces present.
    fn finish(&mut self, bytes: &[u8]) -> Result<(), Fault> {
        for (line, slot, i, c) in &self.forward {
            let total = self.seen(*slot);
            if *i > total {
                let name = SLOT_NAMES[*slot];
                return Err(Fault::Line(
                    *line,
                    format!(
                        "face corner {c:?}: {name} index {i} is out of range (the file has \
                         {total} {name} record(s))"
                    ),
                ));
            }
        }
        if bytes.trim_ascii().is_empty() {
            return Err(Fault::Empty(
                "the file is empty; expected OBJ records (v, f)",
            ));
        }
        if self.face_lines.is_empty() {
            return Err(Fault::Empty("the file has no faces (f records)"));
        }
        Ok(())
    }
}

/// One mesh vertex per `v` record and normal: the normal's record when given, else the face's
/// smoothing group (or the face itself under `s off`).
fn tag(vn: u32, group: u32, face: usize) -> u64 {
    if vn != NO_NORMAL {
        vn as u64
    } else if group == FACETED {
        (2 << 32) + face as u64
    } else {
        (1 << 32) + group as u64
    }
}

fn assemble(r: Reader) -> Result<LoadedObj, Fault> {
    let records = r.positions.len();
    let faces = r.face_lines.len();
    // Single-index: a record's first (normal, group) pair is the record's own vertex, others get
    // extra vertices (rare: hard edges, smoothing-group borders, `s off` faces).
    let mut first = vec![u64::MAX; records];
    let mut extra: FxHashMap<(u32, u64), u32> = FxHashMap::default();
    let mut extra_records: Vec<u32> = Vec::new();
    let mut extra_tags: Vec<u64> = Vec::new();
    let mut indices: Vec<u32> = Vec::with_capacity(r.corners.len());
    let mut computed_faces = 0usize;
    for f in 0..faces {
        let (a, b) = (r.offsets[f] as usize, r.offsets[f + 1] as usize);
        let group = r.face_groups[f];
        let mut computed = false;
        for &(v, vn) in &r.corners[a..b] {
            computed |= vn == NO_NORMAL;
            let t = tag(vn, group, f);
            let slot = &mut first[v as usize];
            let id = if *slot == u64::MAX || *slot == t {
                *slot = t;
                v
            } else {
                *extra.entry((v, t)).or_insert_with(|| {
                    extra_records.push(v);
                    extra_tags.push(t);
                    (records + extra_records.len() - 1) as u32
                })
            };
            indices.push(id);
        }
        computed_faces += computed as usize;
    }
    // Number the used records in file order, then the extra vertices.
    let mut rank = vec![u32::MAX; records];
    let mut vertex_records = Vec::with_capacity(records + extra_records.len());
    for (v, &t) in first.iter().enumerate() {
        if t != u64::MAX {
            rank[v] = vertex_records.len() as u32;
            vertex_records.push(v as u32);
        }
    }
    let used = vertex_records.len() as u32;
    vertex_records.extend_from_slice(&extra_records);
    for i in &mut indices {
        *i = if (*i as usize) < records {
            rank[*i as usize]
        } else {
            used + (*i - records as u32)
        };
    }
    let tags: Vec<u64> = first
        .iter()
        .copied()
        .filter(|&t| t != u64::MAX)
        .chain(extra_tags)
        .collect();
    let positions = vertex_records
        .iter()
        .map(|&v| r.positions[v as usize])
        .collect();
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        scalars: Vec::new(),
        indices,
        offsets: r.offsets,
    };
    mesh.validate().map_err(Fault::Invalid)?;
    let given = |t: u64| (t < NO_NORMAL as u64).then(|| r.normals[t as usize]);
    let mut warnings = Vec::new();
    let normals = if computed_faces == 0 {
        mesh.normals = tags.iter().map(|&t| r.normals[t as usize]).collect();
        NormalsSource::FromFile
    } else {
        let computed = vertex_normals(&mesh, Weighting::Area).normals;
        mesh.normals = computed
            .into_iter()
            .zip(&tags)
            .map(|(c, &t)| given(t).unwrap_or(c))
            .collect();
        if r.normals.is_empty() || computed_faces == faces {
            NormalsSource::ComputedAreaWeighted
        } else {
            warnings.push(format!(
                "{computed_faces} of {faces} faces have corners without a normal (vn); those \
                 corners got normals computed from the faces (area-weighted, by smoothing group)"
            ));
            NormalsSource::Partial { computed_faces }
        }
    };
    mesh.validate().map_err(Fault::Invalid)?;
    Ok(LoadedObj {
        mesh,
        normals,
        vertex_records,
        record_lines: r.record_lines,
        face_lines: r.face_lines,
        warnings,
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    fn read(bytes: &[u8], chunk: usize) -> Result<LoadedObj, String> {
        parse_in_chunks(bytes, chunk).map_err(|f| match f {
            Fault::Line(l, m) => format!("{l}: {m}"),
            Fault::Empty(m) => m.to_string(),
            Fault::Invalid(e) => e.to_string(),
        })
    }

    /// A strip of quads written as 3ds Max and ZBrush write large files: `v` records
    /// interleaved with the faces that use them by relative index, smoothing groups changing,
    /// `vn` on some faces only, end-of-line comments and `\` continuations.
    fn interleaved(n: usize) -> String {
        let mut s = String::from("# interleaved\nv 0 0 0\nv 0 1 0\n");
        for k in 1..=n {
            let x = k as f32 * 0.25;
            let _ = writeln!(s, "v {x} 0 {} # bottom {k}", (k % 7) as f32 * 0.01);
            let _ = writeln!(s, "v {x} \\\n  1 0");
            match k % 5 {
                0 => s.push_str("s off\n"),
                1 => s.push_str("s 1\n"),
                3 => s.push_str("s 2\n"),
                _ => {}
            }
            if k % 3 == 0 {
                let _ = writeln!(s, "vn 0 0 1\nf -4//-1 -2//-1 -1//-1 -3//-1");
            } else {
                s.push_str("f -4 -2 -1 -3 # quad\n");
            }
        }
        s
    }

    fn samples() -> Vec<(String, Vec<u8>)> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
        let mut v = Vec::new();
        for dir in ["obj-dialects", "meshes"] {
            let mut files: Vec<_> = std::fs::read_dir(root.join(dir))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "obj"))
                .collect();
            files.sort();
            for p in files {
                v.push((p.display().to_string(), std::fs::read(&p).unwrap()));
            }
        }
        v.push(("interleaved".into(), interleaved(300).into_bytes()));
        let g = crate::generate::generate("uv-sphere-48x24").unwrap().mesh;
        v.push(("sphere".into(), obj_to_string(&g).into_bytes()));
        v
    }

    #[test]
    fn chunked_reading_equals_one_pass_reading() {
        for (name, bytes) in samples() {
            let one_pass = read(&bytes, usize::MAX);
            assert!(one_pass.is_ok(), "{name}: {one_pass:?}");
            for chunk in [1, 7, 64, 333, 4096] {
                assert!(chunk_bounds(&bytes, chunk).len() > 2 || bytes.len() <= chunk);
                assert_eq!(
                    read(&bytes, chunk),
                    one_pass,
                    "{name}: chunks of {chunk} bytes"
                );
            }
        }
    }

    #[test]
    fn chunked_reading_gives_the_one_pass_errors() {
        let text = interleaved(40);
        let bad = [
            text.replace("f -4 -2 -1 -3 # quad\n", "f -4 -2 -1 -99\n"),
            text.replacen("v 0 1 0\n", "v 0 1 0\nf 1 2 999\n", 1),
            text.replacen("s 2\n", "s two\n", 1),
            format!("{text}v 1 2 x\n"),
            format!("f -1 -2 -3\n{text}"),
        ];
        for b in &bad {
            let one_pass = read(b.as_bytes(), usize::MAX);
            assert!(one_pass.is_err());
            for chunk in [1, 50, 700] {
                assert_eq!(read(b.as_bytes(), chunk), one_pass);
            }
        }
    }

    #[test]
    fn the_loaded_mesh_does_not_depend_on_the_thread_count() {
        let g = crate::generate::generate("uv-sphere-256x128").unwrap().mesh;
        let mut text = obj_to_string(&g);
        text.push_str(&interleaved(2000));
        assert!(text.len() > 3 * CHUNK_BYTES, "several chunks");
        let path = Path::new("threads.obj");
        let on = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| parse_obj(text.as_bytes(), path).unwrap())
        };
        let one = on(1);
        assert_eq!(on(2), one);
        assert_eq!(on(5), one);
        assert_eq!(read(text.as_bytes(), usize::MAX).unwrap(), one);
    }
}
