//! The measured outline of a render. From the geometry: the contour edges of the drawn meshes
//! (boundary edges, and edges whose two triangles face opposite ways from the viewer). From the
//! coverage: the cracks between a covered and an uncovered pixel centre. Each crack is crossed
//! by the outline; where a contour edge crosses it, that crossing is the outline's sub-pixel
//! position, otherwise the crack's midpoint stands for it (pixel-level, within ½ px).
//!
//! Invariant: every outline point comes from a crack of the coverage, so the outline is exactly
//! what the rasterizer drew, located with the edges it drew it from.

use crate::geom::{Projector, SegmentIndex, point_segment_distance, segment_crossing};
use glam::{DVec2, DVec3};
use shadelab_core::{Camera, NO_PRIM, RenderOutput, Scene};
use std::collections::HashMap;

/// A piece of a contour edge is snapped to the edge's end when its outermost crack crossing is
/// this close (px) to it, so that the pieces of two outline edges meet at their shared vertex
/// (crossings lie at most √2 px apart along the outline). Farther from the end the outline
/// leaves the edge where another contour edge crosses it on screen (an occlusion, or a switch
/// between contour chains); the piece is extended to that crossing if it lies within this
/// distance, and ends at its last crack crossing otherwise.
const SNAP_TO_END_PX: f64 = 2.0;

/// A contour edge counts as crossing a crack if it passes within this distance (px) of the
/// crack's ends: the rasterizer snaps vertices to 1/256 px, so an edge drawn through a pixel
/// centre may lie up to ~0.003 px to either side of the unsnapped edge seen here.
const CROSS_TOL_PX: f64 = 0.01;

/// Two outline pieces that do not meet are joined through the contour edges between them when a
/// chain of at most this many edges, none of them crossed by a crack, connects their edges end
/// to end on screen: contour edges shorter than a pixel (a fine mesh's outline, or a torus tube
/// seen edge-on) often get no crack of their own, and a straight chord in their place would cut
/// the curve they follow by L²/8ρ (0.01–0.02 px for the 1–1.4 px between cracks on a 12.8 px
/// tube), more than the faceting being measured.
const MAX_BRIDGE_EDGES: usize = 8;

/// ... and of at most this total length (px): a bridge spans the gap between two cracks of one
/// 2×2 cell of pixel centres, so a longer chain is not the outline there.
const MAX_BRIDGE_PX: f64 = 3.0;

/// Two pieces closer than this (px) meet: no chord is needed between them. Ends that are one
/// point in exact arithmetic can be two vertices here: a face's edge along the view ray projects
/// to a point and is no contour segment (a cylinder's or cone's facet seen edge-on at the limb,
/// its rim edge at the corner with the edge-on rim), and its two vertices' f32 positions put
/// them up to ~6e-6 px apart at 64 px per unit. A chord in their place cuts the corner by
/// a fraction of a pixel; a gap of 1e-3 px followed instead moves the outline by at most that.
const TOUCH_PX: f64 = 1e-3;

/// Screen positions are keyed at this resolution (1/64 px) to join edge ends that are the same
/// point on screen (split vertices, shared corners).
const KEY_SCALE: f64 = 64.0;

/// No crack on a side of a 2×2 cell of pixel centres (see [`extract`]).
const NO_CRACK: u32 = u32::MAX;

/// A piece of a contour edge that the coverage shows to be on the outline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Start (px).
    pub a: DVec2,
    /// End (px).
    pub b: DVec2,
}

/// Why a mesh edge is a contour edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContourKind {
    /// One face facing the viewer and one facing away (a fold of the surface seen edge-on).
    Fold,
    /// An edge of one face only (an open mesh's border).
    Boundary,
    /// An edge of a face seen exactly edge-on (its plane contains the view ray).
    EdgeOn,
}

/// The mesh edge behind a contour segment on screen.
#[derive(Clone, Debug, PartialEq)]
pub struct ContourEdge {
    /// The instance drawn (index into the scene's instance list).
    pub instance: u32,
    /// Its two mesh vertices (ascending).
    pub vertices: [u32; 2],
    /// The mesh faces it borders (ascending, each once).
    pub faces: Vec<u32>,
    /// Why it is a contour edge.
    pub kind: ContourKind,
}

/// An outline vertex where two outline edges meet, with the turning angle between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// Screen position (px).
    pub at: DVec2,
    /// Exterior angle between the two edges, radians (2π/N at each vertex of a regular N-gon).
    pub turning: f64,
}

/// One crack of the coverage: a covered pixel centre beside an uncovered one (4-neighbours),
/// with what the render says about it and which contour edge the extraction located on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crack {
    /// The covered pixel centre (px).
    pub inside: DVec2,
    /// The uncovered pixel centre (px).
    pub outside: DVec2,
    /// The (instance, face) the covered pixel shows (the render's primitive ids).
    pub shows: Option<(u32, u32)>,
    /// The contour edge the extraction located the crack on (the one crossing it nearest the
    /// uncovered centre), if any: geometry, not coverage.
    pub located: Option<usize>,
    /// The cracks before and after it along the coverage boundary (the marching-squares
    /// pairing of [`extract`]); `None` where the boundary leaves the image.
    pub neighbours: [Option<u32>; 2],
}

/// The outline extracted from one render.
#[derive(Clone, Debug, Default)]
pub struct Outline {
    /// Outline pieces of contour edges (sub-pixel geometry).
    pub pieces: Vec<Piece>,
    /// Per piece, the contour edge it lies on (index into `edges`).
    pub piece_edge: Vec<usize>,
    /// The contour edges on screen.
    pub edges: Vec<ContourEdge>,
    /// Their projected segments (px), in the same order.
    pub segments: Vec<[DVec2; 2]>,
    /// Per contour edge, the cracks located on it.
    pub edge_cracks: Vec<u32>,
    /// The sub-pixel outline points of those cracks, with their contour edge: where the
    /// coverage ends, located on the edge.
    pub crack_points: Vec<(usize, DVec2)>,
    /// Per contour edge, those of its cracks whose covered pixel shows one of the edge's own
    /// faces (the render's primitive ids): the attribution agrees with the raster.
    pub edge_cracks_on_faces: Vec<u32>,
    /// Crack midpoints with no contour edge crossing them (pixel-level geometry).
    pub pixel_points: Vec<DVec2>,
    /// Every crack of the coverage, in scan order, with its neighbours along the boundary.
    pub cracks: Vec<Crack>,
    /// Per (instance, face), the contour edges (indices into `edges`) that border it.
    pub face_edges: HashMap<(u32, u32), Vec<usize>>,
    /// Chords joining consecutive outline points (along the coverage boundary) that lie on
    /// pieces which do not meet and are not bridged: where the outline is the envelope of
    /// contour edges crossing each other within a pixel, or located only to the pixel.
    pub chords: Vec<[DVec2; 2]>,
    /// Contour edges crossed by no crack that join two outline pieces end to end on screen
    /// (whole segments, px): the outline between two cracks on different edges.
    pub bridges: Vec<[DVec2; 2]>,
    /// Cracks located on a contour edge.
    pub subpixel_cracks: usize,
    /// Covered pixels on the image border (the outline leaves the image there).
    pub border_pixels: usize,
    /// Coverage mask, row 0 first.
    pub covered: Vec<bool>,
    /// Number of covered pixels.
    pub covered_count: usize,
    /// Outline vertices joining exactly two outline pieces.
    pub corners: Vec<Corner>,
    /// Contour edges skipped because an end is behind the eye.
    pub edges_behind_eye: usize,
    /// Contour edges found (after merging duplicates on screen).
    pub contour_edges: usize,
}

fn key(p: DVec2) -> (i64, i64) {
    (
        (p.x * KEY_SCALE).round() as i64,
        (p.y * KEY_SCALE).round() as i64,
    )
}

/// Unit vector from the surface toward the viewer at `p` (constant for orthographic cameras).
pub fn to_viewer(camera: &Camera, p: DVec3) -> DVec3 {
    let f = camera.forward().as_dvec3();
    if camera.is_orthographic() {
        -f
    } else {
        camera.eye.as_dvec3() - p
    }
}

/// Screen segments of the contour edges of every drawn instance, merged where two coincide on
/// screen (the first one's mesh edge is kept), the mesh edge of each, and the number of edges
/// skipped for being behind the eye.
pub fn contour_edges(
    scene: &Scene,
    max_instances: usize,
    proj: &Projector,
) -> (Vec<[DVec2; 2]>, Vec<ContourEdge>, usize) {
    let Ok(instances) = scene.graph.instances(max_instances) else {
        return (Vec::new(), Vec::new(), 0);
    };
    let mut segs = Vec::new();
    let mut info = Vec::new();
    let mut seen: HashMap<[(i64, i64); 2], ()> = HashMap::new();
    let mut behind = 0usize;
    for (ii, inst) in instances.iter().enumerate() {
        let mesh = &scene.meshes[inst.mesh];
        // World positions exactly as the renderer computes them (f32), then widened.
        let world: Vec<DVec3> = mesh
            .positions
            .iter()
            .map(|&p| inst.world_from_object.transform_point3(p).as_dvec3())
            .collect();
        // Per triangle side: its undirected edge `(u << 32) | v` (u < v), the face, and whether
        // the triangle faces the viewer (1), away (-1) or neither (0); sorted by edge and face,
        // each edge's sides are a run: (triangles, facing the viewer, facing away, faces).
        let mut sides: Vec<(u64, u32, i8)> = Vec::with_capacity(3 * mesh.face_count());
        for (fi, face) in mesh.faces().enumerate() {
            // The renderer's fan; its interior diagonals are ordinary edges between two
            // triangles of one (planar) face, so they never become contour edges.
            for k in 1..face.len() - 1 {
                let t = [face[0], face[k], face[k + 1]];
                let [a, b, c] = t.map(|v| world[v as usize]);
                let n = (b - a).cross(c - a);
                if n.length_squared() == 0.0 {
                    continue;
                }
                let s = n.dot(to_viewer(&scene.camera, (a + b + c) / 3.0));
                let facing = if s > 0.0 {
                    1
                } else if s < 0.0 {
                    -1
                } else {
                    0
                };
                for (u, v) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    let key = (u64::from(u.min(v)) << 32) | u64::from(u.max(v));
                    sides.push((key, fi as u32, facing));
                }
            }
        }
        sides.sort_unstable_by_key(|&(key, face, _)| (key, face));
        for run in sides.chunk_by(|x, y| x.0 == y.0) {
            let (u, v) = ((run[0].0 >> 32) as u32, run[0].0 as u32);
            let count = |f: i8| run.iter().filter(|x| x.2 == f).count();
            let (n, front, back) = (run.len(), count(1), count(-1));
            let boundary = n == 1;
            let fold = front > 0 && back > 0;
            let edge_on = front + back < n;
            if !(boundary || fold || edge_on) {
                continue;
            }
            let (Some(a), Some(b)) = (
                proj.to_screen(world[u as usize]),
                proj.to_screen(world[v as usize]),
            ) else {
                behind += 1;
                continue;
            };
            let (ka, kb) = (key(a), key(b));
            if ka == kb {
                continue;
            }
            let k = if ka < kb { [ka, kb] } else { [kb, ka] };
            if seen.insert(k, ()).is_none() {
                segs.push([a, b]);
                let mut faces: Vec<u32> = run.iter().map(|x| x.1).collect();
                faces.dedup();
                info.push(ContourEdge {
                    instance: ii as u32,
                    vertices: [u, v],
                    faces,
                    kind: if fold {
                        ContourKind::Fold
                    } else if boundary {
                        ContourKind::Boundary
                    } else {
                        ContourKind::EdgeOn
                    },
                });
            }
        }
    }
    (segs, info, behind)
}

/// The contour edge (of `cand`, indices into `segs`) a crack from the covered centre `c_in` to
/// the uncovered `c_out` is located on, as `(t_crack, edge, t_edge)`: the outline is where
/// coverage ends, so of the edges crossing the crack (within [`CROSS_TOL_PX`]), the one nearest
/// `c_out`. Crossings within [`CROSS_TOL_PX`] of the nearest are one place to the raster's
/// precision, and there an edge that crosses the crack itself comes before one that only comes
/// within the tolerance of it: where the outline turns at a vertex within the tolerance of the
/// crack, the other edge extended to the crack lies outside the edge that crosses it (by ~1e-4
/// px), and would take the crack; the edge that crosses it is then left between two cracks of
/// other edges, unbridged (docs/model.md §4.2). Ties keep the first in `cand`'s order.
fn locate(
    segs: &[[DVec2; 2]],
    cand: &[usize],
    c_in: DVec2,
    c_out: DVec2,
) -> Option<(f64, usize, f64)> {
    // The nearest crossing of all, and the nearest of those without the tolerance: if any of the
    // latter is within the window of the nearest, that one is.
    let mut best: Option<(f64, usize, f64)> = None;
    let mut best_exact = best;
    for &s in cand {
        let [a, b] = segs[s];
        if let Some((t_seg, t_crack)) = segment_crossing(a, b, c_in, c_out, CROSS_TOL_PX) {
            let c = Some((t_crack, s, t_seg));
            if best.is_none_or(|(bt, _, _)| t_crack > bt) {
                best = c;
            }
            if segment_crossing(a, b, c_in, c_out, 0.0).is_some()
                && best_exact.is_none_or(|(bt, _, _)| t_crack > bt)
            {
                best_exact = c;
            }
        }
    }
    let window = CROSS_TOL_PX / c_in.distance(c_out);
    match (best, best_exact) {
        (Some((far, _, _)), Some(e)) if far - e.0 <= window => Some(e),
        _ => best,
    }
}

/// Extract the outline of `out`, rendered from `scene`.
pub fn extract(scene: &Scene, max_instances: usize, out: &RenderOutput) -> Outline {
    let (fb, prims) = (&out.fb, &out.primitives);
    let proj = Projector::new(&scene.camera, fb.width, fb.height);
    let (segs, info, behind) = contour_edges(scene, max_instances, &proj);
    let n_edges = segs.len();
    let (w, h) = (fb.width as usize, fb.height as usize);
    let lo = DVec2::splat(-2.0);
    let hi = DVec2::new(w as f64 + 2.0, h as f64 + 2.0);
    let index = SegmentIndex::new(segs, lo, hi, 2.0);
    let covered: Vec<bool> = fb.prim.iter().map(|&p| p != NO_PRIM).collect();
    let covered_count = covered.iter().filter(|&&c| c).count();
    let centre = |i: usize| DVec2::new((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);

    let mut out = Outline {
        covered_count,
        edges_behind_eye: behind,
        contour_edges: index.segments().len(),
        edge_cracks: vec![0; n_edges],
        edge_cracks_on_faces: vec![0; n_edges],
        ..Default::default()
    };
    // Whether the covered pixel `i` shows a face of contour edge `s`.
    let on_faces = |i: usize, s: usize| {
        prims.get(fb.prim[i] as usize).is_some_and(|p| {
            p.instance == info[s].instance && info[s].faces.binary_search(&p.face).is_ok()
        })
    };
    // Per contour edge: the parameter range of crack crossings on it.
    let mut range: Vec<Option<(f64, f64)>> = vec![None; index.segments().len()];
    let mut cand = Vec::new();
    // Per crack (by its index into `Outline::cracks`), its outline point and the contour edge it
    // lies on (None: pixel-level).
    let mut located: Vec<(DVec2, Option<usize>)> = Vec::new();
    // The 2×2 cells of pixel centres (by their top-left pixel) with a crack on a side: only
    // they pair cracks.
    let mut cells: Vec<usize> = Vec::new();
    // The cracks of horizontal pixel pairs (x, y)–(x + 1, y) and of vertical ones (x, y)–(x, y +
    // 1), as (pixel index of (x, y), crack index), in scan order (ascending pixel index).
    let mut hcrack: Vec<(usize, u32)> = Vec::new();
    let mut vcrack: Vec<(usize, u32)> = Vec::new();
    let shows = |i: usize| prims.get(fb.prim[i] as usize).map(|p| (p.instance, p.face));
    let mut crack = |inside: usize, outside: usize, out: &mut Outline| -> (DVec2, Option<usize>) {
        let (c_in, c_out) = (centre(inside), centre(outside));
        let id = out.cracks.len() as u32;
        out.cracks.push(Crack {
            inside: c_in,
            outside: c_out,
            shows: shows(inside),
            located: None,
            neighbours: [None; 2],
        });
        index.near_segment(c_in, c_out, &mut cand);
        match locate(index.segments(), &cand, c_in, c_out) {
            Some((tc, s, t)) => {
                out.subpixel_cracks += 1;
                out.edge_cracks[s] += 1;
                out.crack_points.push((s, c_in.lerp(c_out, tc)));
                if on_faces(inside, s) {
                    out.edge_cracks_on_faces[s] += 1;
                }
                let r = range[s].get_or_insert((t, t));
                r.0 = r.0.min(t);
                r.1 = r.1.max(t);
                out.cracks[id as usize].located = Some(s);
                (c_in.lerp(c_out, tc), Some(s))
            }
            None => {
                let m = 0.5 * (c_in + c_out);
                out.pixel_points.push(m);
                (m, None)
            }
        }
    };
    // Covered pixels on the image border, each once.
    if w > 0 && h > 0 {
        let c = |i: usize| usize::from(covered[i]);
        for x in 0..w {
            out.border_pixels += c(x) + if h > 1 { c((h - 1) * w + x) } else { 0 };
        }
        for y in 1..h - 1 {
            out.border_pixels += c(y * w) + if w > 1 { c(y * w + w - 1) } else { 0 };
        }
    }
    // Eight pixels as one word of their coverage bytes.
    let word = |i: usize| {
        let b: [bool; 8] = covered[i..i + 8].try_into().expect("eight pixels");
        u64::from_le_bytes(b.map(u8::from))
    };
    for y in 0..h {
        let mut x = 0;
        while x < w {
            let i = y * w + x;
            // Eight pixels with no crack to their right or below are passed over at once.
            if x + 9 <= w && y + 1 < h {
                let c = word(i);
                if (c ^ word(i + 1)) | (c ^ word(i + w)) == 0 {
                    x += 8;
                    continue;
                }
            }
            if x + 1 < w && covered[i] != covered[i + 1] {
                let (a, b) = if covered[i] { (i, i + 1) } else { (i + 1, i) };
                hcrack.push((i, located.len() as u32));
                located.push(crack(a, b, &mut out));
                // The top side of cell i and the bottom side of the cell above.
                if y + 1 < h {
                    cells.push(i);
                }
                if y >= 1 {
                    cells.push(i - w);
                }
            }
            if y + 1 < h && covered[i] != covered[i + w] {
                let (a, b) = if covered[i] { (i, i + w) } else { (i + w, i) };
                vcrack.push((i, located.len() as u32));
                located.push(crack(a, b, &mut out));
                // The left side of cell i and the right side of the cell to its left.
                if x + 1 < w {
                    cells.push(i);
                }
                if x >= 1 {
                    cells.push(i - 1);
                }
            }
            x += 1;
        }
    }

    // Pieces, and the ends at which they reach their edge's end (candidate corners).
    let mut ends: HashMap<(i64, i64), Vec<(DVec2, DVec2)>> = HashMap::new();
    let mut piece_of: Vec<Option<usize>> = vec![None; index.segments().len()];
    for (s, r) in range.iter().enumerate() {
        let Some((t0, t1)) = *r else { continue };
        let [a, b] = index.segments()[s];
        let len = (b - a).length();
        // Extend the end at parameter `t` (moving toward `t_far`) to the nearest crossing with
        // another contour edge within SNAP_TO_END_PX, if any.
        let mut extend = |t: f64, t_far: f64| -> f64 {
            let (from, to) = (a.lerp(b, t), a.lerp(b, t_far));
            index.near_segment(from, to, &mut cand);
            cand.iter()
                .filter(|&&o| o != s)
                .filter_map(|&o| {
                    let [c, d] = index.segments()[o];
                    segment_crossing(from, to, c, d, 0.0).map(|(u, _)| u)
                })
                .filter(|&u| u > 0.0)
                .min_by(f64::total_cmp)
                .map_or(t, |u| t + u * (t_far - t))
        };
        let ext = SNAP_TO_END_PX / len;
        let t0 = if t0 * len <= SNAP_TO_END_PX {
            0.0
        } else {
            extend(t0, t0 - ext)
        };
        let t1 = if (1.0 - t1) * len <= SNAP_TO_END_PX {
            1.0
        } else {
            extend(t1, t1 + ext)
        };
        piece_of[s] = Some(out.pieces.len());
        out.piece_edge.push(s);
        out.pieces.push(Piece {
            a: a.lerp(b, t0),
            b: a.lerp(b, t1),
        });
        if t0 == 0.0 {
            ends.entry(key(a)).or_default().push((a, b));
        }
        if t1 == 1.0 {
            ends.entry(key(b)).or_default().push((b, a));
        }
    }
    let mut corners: Vec<Corner> = ends
        .into_values()
        .filter(|v| v.len() == 2)
        .filter_map(|v| {
            let (d1, d2) = (v[0].1 - v[0].0, v[1].1 - v[1].0);
            let c = d1.dot(d2) / (d1.length() * d2.length());
            c.is_finite().then(|| Corner {
                at: v[0].0,
                turning: std::f64::consts::PI - c.clamp(-1.0, 1.0).acos(),
            })
        })
        .collect();
    corners.sort_by(|p, q| {
        (p.at.y, p.at.x)
            .partial_cmp(&(q.at.y, q.at.x))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out.corners = corners;

    // Consecutive cracks along the coverage boundary share a 2×2 cell of pixel centres (the
    // marching-squares pairing; in a saddle cell, the sides around each covered corner pair up).
    let touch = |p: &Piece, q: &Piece| {
        segment_crossing(p.a, p.b, q.a, q.b, 0.0).is_some()
            || [
                point_segment_distance(p.a, q.a, q.b),
                point_segment_distance(p.b, q.a, q.b),
                point_segment_distance(q.a, p.a, p.b),
                point_segment_distance(q.b, p.a, p.b),
            ]
            .iter()
            .any(|&d| d <= TOUCH_PX)
    };
    // Contour edges by their ends' screen keys, for bridges.
    let segs = index.segments();
    let mut at_end: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (e, [a, b]) in segs.iter().enumerate() {
        at_end.entry(key(*a)).or_default().push(e);
        at_end.entry(key(*b)).or_default().push(e);
    }
    let mut bridged = vec![false; segs.len()];
    // The shortest chain (fewest edges, then first found in a fixed order) of contour edges
    // crossed by no crack from an end of `sa`'s piece to an end of `sb`'s, within the limits;
    // the pieces are whole edges there (snapped to their ends).
    let bridge = |sa: usize, sb: usize| -> Option<Vec<usize>> {
        let ends = |e: usize| [key(segs[e][0]), key(segs[e][1])];
        let (pa, pb) = (&out.pieces[piece_of[sa]?], &out.pieces[piece_of[sb]?]);
        let goal: Vec<(i64, i64)> = ends(sb)
            .into_iter()
            .zip([pb.a, pb.b])
            .filter(|(k, p)| key(*p) == *k)
            .map(|(k, _)| k)
            .collect();
        let mut frontier: Vec<((i64, i64), Vec<usize>, f64)> = ends(sa)
            .into_iter()
            .zip([pa.a, pa.b])
            .filter(|(k, p)| key(*p) == *k)
            .map(|(k, _)| (k, Vec::new(), 0.0))
            .collect();
        for _ in 0..=MAX_BRIDGE_EDGES {
            if let Some((_, chain, _)) = frontier.iter().find(|(k, _, _)| goal.contains(k)) {
                return (!chain.is_empty()).then(|| chain.clone());
            }
            let mut next = Vec::new();
            for (k, chain, len) in &frontier {
                for &e in at_end.get(k).map_or(&[][..], |v| v.as_slice()) {
                    if e == sa || e == sb || piece_of[e].is_some() || chain.contains(&e) {
                        continue;
                    }
                    let l = len + (segs[e][1] - segs[e][0]).length();
                    if l > MAX_BRIDGE_PX {
                        continue;
                    }
                    let [ka, kb] = ends(e);
                    let far = if ka == *k { kb } else { ka };
                    let mut c = chain.clone();
                    c.push(e);
                    next.push((far, c, l));
                }
            }
            if next.is_empty() {
                return None;
            }
            frontier = next;
        }
        None
    };
    cells.sort_unstable();
    cells.dedup();
    let side = |c: u32| (c != NO_CRACK).then(|| (located[c as usize].0, located[c as usize].1, c));
    // The crack of pixel `i` in `list` (or NO_CRACK), for ascending `i` along one cursor.
    let find = |list: &[(usize, u32)], at: &mut usize, i: usize| -> u32 {
        while *at < list.len() && list[*at].0 < i {
            *at += 1;
        }
        match list.get(*at) {
            Some(&(j, c)) if j == i => c,
            _ => NO_CRACK,
        }
    };
    let mut at = [0usize; 4];
    for i in cells {
        // top right bottom left
        let sides = [
            side(find(&hcrack, &mut at[0], i)),
            side(find(&vcrack, &mut at[1], i + 1)),
            side(find(&hcrack, &mut at[2], i + w)),
            side(find(&vcrack, &mut at[3], i)),
        ];
        let pairs: &[(usize, usize)] = match sides.iter().filter(|c| c.is_some()).count() {
            2 => &[(9, 9)],
            4 if covered[i] => &[(0, 3), (1, 2)],
            4 => &[(0, 1), (2, 3)],
            _ => &[],
        };
        let present: Vec<usize> = (0..4).filter(|&k| sides[k].is_some()).collect();
        for &(a, b) in pairs {
            let (a, b) = if a == 9 {
                (present[0], present[1])
            } else {
                (a, b)
            };
            let (Some((pa, sa, ia)), Some((pb, sb, ib))) = (sides[a], sides[b]) else {
                continue;
            };
            for (from, to) in [(ia, ib), (ib, ia)] {
                let n = &mut out.cracks[from as usize].neighbours;
                let slot = usize::from(n[0].is_some());
                n[slot.min(1)] = Some(to);
            }
            let joined = match (sa, sb) {
                (Some(sa), Some(sb)) if sa == sb => true,
                (Some(sa), Some(sb)) => match (piece_of[sa], piece_of[sb]) {
                    (Some(p), Some(q)) => {
                        touch(&out.pieces[p], &out.pieces[q])
                            || bridge(sa, sb).is_some_and(|chain| {
                                for e in chain {
                                    if !bridged[e] {
                                        bridged[e] = true;
                                        out.bridges.push(index.segments()[e]);
                                    }
                                }
                                true
                            })
                    }
                    _ => false,
                },
                _ => false,
            };
            if !joined {
                out.chords.push([pa, pb]);
            }
        }
    }
    for (s, e) in info.iter().enumerate() {
        for &f in &e.faces {
            out.face_edges.entry((e.instance, f)).or_default().push(s);
        }
    }
    out.covered = covered;
    out.edges = info;
    out.segments = index.segments().to_vec();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A convex outline turning at a vertex 0.005 px short of a horizontal crack (the figures of
    /// the torus-158x158 side view at 38.4 px per unit): the edge before the vertex crosses the
    /// crack, the one after it only comes within the tolerance, and lies farther out there (it is
    /// the outer of the two lines beyond their common vertex).
    #[test]
    fn a_crack_goes_to_the_edge_that_crosses_it_not_the_next_one_extended() {
        let v = DVec2::new(103.4955, 61.4948);
        let before = [DVec2::new(103.3002, 61.8228), v];
        let after = [v, DVec2::new(103.6775, 61.1593)];
        let (c_in, c_out) = (DVec2::new(102.5, 61.5), DVec2::new(103.5, 61.5));
        let crosses = |s: [DVec2; 2]| segment_crossing(s[0], s[1], c_in, c_out, 0.0).is_some();
        assert!(crosses(before) && !crosses(after));
        let near = |s: [DVec2; 2]| segment_crossing(s[0], s[1], c_in, c_out, CROSS_TOL_PX);
        // The extended edge's crossing is the nearer to the uncovered centre, by less than the
        // tolerance: the nearest alone would be the edge that does not cross the crack.
        let (t_before, t_after) = (near(before).unwrap().1, near(after).unwrap().1);
        assert!(t_after > t_before && t_after - t_before < CROSS_TOL_PX);
        for segs in [[before, after], [after, before]] {
            let want = usize::from(segs[0] != before);
            let (_, s, _) = locate(&segs, &[0, 1], c_in, c_out).unwrap();
            assert_eq!(s, want);
        }
        // Without an edge that crosses it, the tolerance still places the crack.
        let (_, s, _) = locate(&[after], &[0], c_in, c_out).unwrap();
        assert_eq!(s, 0);
        // A crossing nearer the covered centre by more than the tolerance does not win.
        let inner = [DVec2::new(102.8, 62.0), DVec2::new(103.0, 61.0)];
        let (_, s, _) = locate(&[inner, after], &[0, 1], c_in, c_out).unwrap();
        assert_eq!(s, 1);
    }
}
