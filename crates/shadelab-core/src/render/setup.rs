//! Setup of every primitive once per frame: clipping and the planes of depth and weights
//! ([`raster::setup_triangle`], docs/model.md §3), scanline polygons' row ranges, and binning to
//! tiles of [`TILE_ROWS`] rows in primitive order.

use super::vertex::Pool;
use super::{Interpolation, Primitive, in_parts, join};
use crate::raster::{self, Viewport};
use glam::Vec4;

/// Rows per tile: the unit of binning, of work handed to a thread, and of the visibility and
/// shading passes, which run back to back on a tile while its buffers are in cache (a 1920-wide
/// tile of 16 rows is ~0.9 MB of output). Any value gives the same image; 8, 16 and 32 rows
/// measured alike within noise (Phong m = 1 at 1080p, 1 and 2 threads, `benches/frame.rs`).
pub(super) const TILE_ROWS: u32 = 16;

/// A bin entry naming a scanline polygon (index into `Frame::polys`) rather than a triangle
/// piece (index into `Frame::pieces`).
pub(super) const POLY_BIT: u32 = 1 << 31;

/// A setup part's tables (empty between frames, keeping their capacity).
#[derive(Clone, Debug, Default)]
pub(super) struct SetupTables {
    pub(super) pieces: Vec<Piece>,
    pub(super) items: Vec<(u32, u32, u32)>,
}

/// A [`super::Renderer`]'s reusable setup tables: the last frame's joined tables (room for the whole
/// frame) for its first setup part, the other parts' for the others.
#[derive(Clone, Default)]
pub(super) struct KeptTables {
    pub(super) first: SetupTables,
    pub(super) rest: Vec<SetupTables>,
}

/// One set-up piece of a triangle (the whole triangle, or one of its clipped fan pieces).
#[derive(Clone, Copy, Debug)]
pub(super) struct Piece {
    pub(super) setup: raster::TriSetup,
    /// Primitive index.
    pub(super) prim: u32,
    /// Pool vertices whose weights the setup interpolates.
    pub(super) verts: [u32; 3],
}

/// A polygon drawn by the scanline walk.
#[derive(Clone, Debug)]
pub(super) struct Poly {
    pub(super) prim: u32,
    pub(super) rows: std::ops::Range<u32>,
    /// Pool vertices and clip positions of its corners.
    pub(super) verts: Vec<u32>,
    pub(super) clip: Vec<Vec4>,
}

/// What the setup reads: the primitive table, their vertex lists and the vertex pool.
pub(super) struct Geometry<'a> {
    pub(super) prims: &'a [Primitive],
    pub(super) prim_verts: &'a [u32],
    pub(super) prim_off: &'a [u32],
    pub(super) pool: &'a Pool,
    pub(super) vp: Viewport,
    pub(super) interp: Interpolation,
}

/// The set-up pieces and polygons of a range of primitives, with bin entries whose indices are
/// local to this part (joined in order by the caller).
struct SetupPart {
    pub(super) pieces: Vec<Piece>,
    polys: Vec<Poly>,
    pub(super) items: Vec<(u32, u32, u32)>,
    culled: u64,
}

impl Geometry<'_> {
    /// Set up the primitives of `range`, in order, into new tables.
    fn setup(&self, range: std::ops::Range<usize>) -> SetupPart {
        let tables = SetupTables {
            pieces: Vec::with_capacity(range.len()),
            items: Vec::with_capacity(range.len()),
        };
        self.setup_into(range, tables)
    }

    /// [`Geometry::setup`] into `tables` (emptied first; their memory is reused).
    fn setup_into(&self, range: std::ops::Range<usize>, tables: SetupTables) -> SetupPart {
        let (pool, vp, interp) = (self.pool, self.vp, self.interp);
        let SetupTables {
            mut pieces,
            mut items,
        } = tables;
        pieces.clear();
        items.clear();
        let mut part = SetupPart {
            pieces,
            polys: Vec::new(),
            items,
            culled: 0,
        };
        for pi in range {
            let pr = &self.prims[pi];
            let vl = &self.prim_verts[self.prim_off[pi] as usize..self.prim_off[pi + 1] as usize];
            let (pieces, items) = (&mut part.pieces, &mut part.items);
            // Local indices saturate below POLY_BIT; the caller rejects such totals anyway.
            let mut add = |tri: [u32; 3], s: raster::TriSetup| {
                items.push(((pieces.len() as u32).min(POLY_BIT - 1), s.y0, s.y1));
                pieces.push(Piece {
                    setup: s,
                    prim: pi as u32,
                    verts: tri,
                });
            };
            if pr.polygon {
                let clip: Vec<Vec4> = vl.iter().map(|&k| pool.clip[k as usize]).collect();
                if let Some(rows) = raster::scanline_rows(&clip, vp) {
                    if !rows.is_empty() {
                        let local = (part.polys.len() as u32).min(POLY_BIT - 1);
                        items.push((POLY_BIT | local, rows.start, rows.end - 1));
                        part.polys.push(Poly {
                            prim: pi as u32,
                            rows,
                            verts: vl.to_vec(),
                            clip,
                        });
                    }
                } else {
                    // Not drawable by the scanline walk (crosses a clip plane): its fan. Culled
                    // pieces of this fallback are not counted (the polygon as a whole is drawn).
                    for k in 1..vl.len() - 1 {
                        let tri = [vl[0], vl[k], vl[k + 1]];
                        let clip = tri.map(|q| pool.clip[q as usize]);
                        raster::setup_triangle(clip, vp, interp, |s| add(tri, s));
                    }
                }
            } else {
                let tri = [vl[0], vl[1], vl[2]];
                let clip = tri.map(|q| pool.clip[q as usize]);
                part.culled += raster::setup_triangle(clip, vp, interp, |s| add(tri, s)) as u64;
            }
        }
        part
    }
}

/// Every primitive set up, in primitive order: the parts' pieces (each part's own table, not
/// copied into one: at a million triangles the copy is ~0.1 GB written by one thread), polygons
/// and bin entries (item, first row, last row) with global indices; `spent_items` holds the
/// later parts' emptied entry tables for the next frame.
pub(super) struct SetUp {
    pub(super) pieces: PieceParts,
    pub(super) polys: Vec<Poly>,
    pub(super) items: Vec<(u32, u32, u32)>,
    pub(super) culled: u64,
    pub(super) spent_items: Vec<Vec<(u32, u32, u32)>>,
}

/// The set-up pieces of every part, in order: global piece index `i` is entry
/// `i - base[k]` of part k, the last part with `base[k] <= i`.
#[derive(Debug, Default)]
pub(super) struct PieceParts {
    pub(super) parts: Vec<Vec<Piece>>,
    pub(super) base: Vec<u32>,
}

impl PieceParts {
    /// The piece of global index `i` (which must exist).
    #[inline(always)]
    pub(super) fn get(&self, i: u32) -> &Piece {
        let mut k = self.base.len() - 1;
        while self.base[k] > i {
            k -= 1;
        }
        &self.parts[k][(i - self.base[k]) as usize]
    }
}

/// Set up every primitive of `geometry` (a polygon the scanline walk cannot draw becomes its
/// fan), in primitive order; with several threads, contiguous ranges of primitives in parallel,
/// joined in order. `None` when the pieces or polygons overflow the bin entries' index space.
pub(super) fn setup_all(
    geometry: &Geometry<'_>,
    threads: usize,
    kept: KeptTables,
) -> Option<SetUp> {
    // The parts fill tables the last frame left (emptied first: only their capacity matters):
    // the first part the first part's (whose entry table the others then join within its
    // capacity), the others the others'.
    let KeptTables { first, rest } = kept;
    let spare = std::sync::Mutex::new((Some(first), rest));
    let parts = in_parts(threads, geometry.prims.len(), |r| {
        let tables = {
            let mut spare = spare.lock().unwrap_or_else(|e| e.into_inner());
            if r.start == 0 {
                spare.0.take()
            } else {
                spare.1.pop()
            }
        };
        match tables {
            Some(t) => geometry.setup_into(r, t),
            None => geometry.setup(r),
        }
    });
    let n_pieces: usize = parts.iter().map(|p| p.pieces.len()).sum();
    let n_polys: usize = parts.iter().map(|p| p.polys.len()).sum();
    if n_pieces >= POLY_BIT as usize || n_polys >= POLY_BIT as usize {
        return None;
    }
    let mut culled = 0;
    let mut pieces = PieceParts {
        parts: Vec::with_capacity(parts.len()),
        base: Vec::with_capacity(parts.len()),
    };
    let mut polys: Vec<Poly> = Vec::new();
    // Bin entries in primitive order, with their rows; binned to tiles below.
    let mut items: Vec<(u32, u32, u32)> = Vec::new();
    // The later parts' entry tables, emptied into the first part's and kept for the next frame.
    let mut spent_items = Vec::with_capacity(parts.len());
    let mut piece_base = 0u32;
    for mut part in parts {
        let poly_base = polys.len() as u32;
        if items.is_empty() {
            // No earlier part set anything up (every piece and polygon has one entry): this
            // part's local indices are already global.
            items = part.items;
        } else {
            items.extend(part.items.drain(..).map(|(item, y0, y1)| {
                let item = if item & POLY_BIT != 0 {
                    POLY_BIT | ((item & !POLY_BIT) + poly_base)
                } else {
                    item + piece_base
                };
                (item, y0, y1)
            }));
            spent_items.push(part.items);
        }
        pieces.base.push(piece_base);
        piece_base += part.pieces.len() as u32;
        pieces.parts.push(part.pieces);
        join(&mut polys, part.polys);
        culled += part.culled;
    }
    Some(SetUp {
        pieces,
        polys,
        items,
        culled,
        spent_items,
    })
}

/// Bin to tiles of [`TILE_ROWS`] rows (counting pass, then fill), keeping primitive order within
/// each bin: tile t's entries are `items[start[t]..start[t + 1]]`.
pub(super) struct Bins {
    pub(super) start: Vec<u32>,
    pub(super) items: Vec<u32>,
}

/// [`Bins`] of `items` for an image `height` rows high.
pub(super) fn bin(items: &[(u32, u32, u32)], height: u32) -> Bins {
    let tiles = height.div_ceil(TILE_ROWS) as usize;
    let mut bin_start = vec![0u32; tiles + 1];
    for &(_, y0, y1) in items {
        for t in (y0 / TILE_ROWS)..=(y1 / TILE_ROWS) {
            bin_start[t as usize + 1] += 1;
        }
    }
    for t in 0..tiles {
        bin_start[t + 1] += bin_start[t];
    }
    let mut fill = bin_start.clone();
    let mut bin_items = vec![0u32; bin_start[tiles] as usize];
    for &(item, y0, y1) in items {
        for t in (y0 / TILE_ROWS)..=(y1 / TILE_ROWS) {
            bin_items[fill[t as usize] as usize] = item;
            fill[t as usize] += 1;
        }
    }
    Bins {
        start: bin_start,
        items: bin_items,
    }
}
