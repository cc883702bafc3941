//! Screen-space geometry in f64 pixels: projection and unprojection with a camera, and a uniform
//! grid of segments for nearest-distance and crossing queries. Invariant: a query point inside
//! the grid's rectangle gets the exact distance to the nearest indexed segment (the ring search
//! stops only when no unvisited cell can hold a closer one).

use glam::{DMat4, DVec2, DVec3, DVec4};
use shadelab_core::Camera;

/// A camera's projection for an image of `width × height`, in f64.
#[derive(Clone, Copy, Debug)]
pub struct Projector {
    clip_from_world: DMat4,
    world_from_clip: DMat4,
    width: f64,
    height: f64,
}

impl Projector {
    /// The projector of `camera` for a `width × height` image.
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let m = camera.clip_from_world(width, height).as_dmat4();
        Self {
            clip_from_world: m,
            world_from_clip: m.inverse(),
            width: width as f64,
            height: height as f64,
        }
    }

    /// Screen position (pixels, row 0 at the top, centres at +0.5) of world point `p`, or `None`
    /// behind the eye. The same mapping as `raster::Viewport::to_screen`, without snapping.
    pub fn to_screen(&self, p: DVec3) -> Option<DVec2> {
        let c = self.clip_from_world * p.extend(1.0);
        if c.w <= 0.0 || !c.is_finite() {
            return None;
        }
        Some(DVec2::new(
            (c.x / c.w + 1.0) * 0.5 * self.width,
            (1.0 - c.y / c.w) * 0.5 * self.height,
        ))
    }

    /// The world segment from the near plane to the far plane through screen point `q`.
    pub fn ray(&self, q: DVec2) -> (DVec3, DVec3) {
        let ndc_x = 2.0 * q.x / self.width - 1.0;
        let ndc_y = 1.0 - 2.0 * q.y / self.height;
        let un = |z: f64| {
            let h = self.world_from_clip * DVec4::new(ndc_x, ndc_y, z, 1.0);
            h.truncate() / h.w
        };
        (un(-1.0), un(1.0))
    }
}

/// Distance from `p` to the segment `[a, b]`.
#[inline]
pub fn point_segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + t * ab)
}

/// Parameters `(s, t)`, clamped to [0, 1], at which segments `p0→p1` and `q0→q1` cross, if they
/// do or would with each extended by `tol` (px) at both ends.
#[inline]
pub fn segment_crossing(
    p0: DVec2,
    p1: DVec2,
    q0: DVec2,
    q1: DVec2,
    tol: f64,
) -> Option<(f64, f64)> {
    let r = p1 - p0;
    let s = q1 - q0;
    let den = r.perp_dot(s);
    if den == 0.0 {
        return None;
    }
    let d = q0 - p0;
    let t_p = d.perp_dot(s) / den;
    let t_q = d.perp_dot(r) / den;
    let (ep, eq) = (tol / r.length(), tol / s.length());
    let inside = |t: f64, e: f64| (-e..=1.0 + e).contains(&t);
    (inside(t_p, ep) && inside(t_q, eq)).then(|| (t_p.clamp(0.0, 1.0), t_q.clamp(0.0, 1.0)))
}

/// Slack (px) on the reach within which a segment can be nearest to a point near a query point
/// ([`SegmentIndex::segments_near`])
/// (the bound `d + 2e` is exact in real arithmetic, and the rounding of its terms, ~1e-12 px at
/// image coordinates, is far below this); a wider reach only keeps more segments to compare.
pub const NEAR_SLACK_PX: f64 = 1e-6;

/// Most cells a grid may have (bounds memory for huge or scattered inputs).
const MAX_CELLS: usize = 1 << 22;

/// A uniform grid over a rectangle holding segments (a point is a segment of length zero).
pub struct SegmentIndex {
    segs: Vec<[DVec2; 2]>,
    origin: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Cell `c` holds the segments `ids[start[c]..start[c + 1]]`, ascending (a segment is listed
    /// once per cell, or twice in a row where its walk leaves a cell and comes back by rounding:
    /// every use below takes a minimum or sorts and deduplicates).
    start: Vec<u32>,
    ids: Vec<u32>,
    /// The segments of `ids`, in the same order, with their differences ready.
    data: Vec<Seg>,
    /// Every segment is finite and was walked in steps of at most a quarter cell, so every point
    /// of it lies within ⅛ cell (plus rounding) of a point filed in a cell it is listed in: the
    /// bound [`nearest_distance`](Self::nearest_distance) prunes cells by.
    walked: bool,
}

/// A segment as the distance needs it: `a`, `b − a` and its squared length (the values
/// [`point_segment_distance`] computes from `[a, b]`, so distances from it have the same bits).
#[derive(Clone, Copy, Debug)]
struct Seg {
    a: DVec2,
    ab: DVec2,
    len2: f64,
    /// The midpoint, and half the length plus [`NEAR_SLACK_PX`]: no point of the segment lies
    /// farther than `reach` from `mid` (the slack covers the rounding of both).
    mid: DVec2,
    reach: f64,
}

impl Seg {
    fn new([a, b]: [DVec2; 2]) -> Self {
        let ab = b - a;
        let len2 = ab.length_squared();
        Self {
            a,
            ab,
            len2,
            mid: a + 0.5 * ab,
            reach: 0.5 * len2.sqrt() + NEAR_SLACK_PX,
        }
    }

    /// The square of [`point_segment_distance`]`(p, a, b)` before its square root: the least of
    /// these has the square root of the least distance (the root is monotone and correctly
    /// rounded), with the same bits.
    #[inline]
    fn dist2(&self, p: DVec2) -> f64 {
        let t = if self.len2 > 0.0 {
            ((p - self.a).dot(self.ab) / self.len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p - (self.a + t * self.ab)).length_squared()
    }
}

impl SegmentIndex {
    /// Index `segs` over the rectangle `[lo, hi]` (segments outside it are filed in its border
    /// cells, so distances from points inside stay exact) with cells of about `cell` pixels.
    pub fn new(segs: Vec<[DVec2; 2]>, lo: DVec2, hi: DVec2, cell: f64) -> Self {
        let ext = (hi - lo).max(DVec2::splat(1.0));
        let mut cell = cell.max(1e-3);
        while (ext.x / cell).ceil() * (ext.y / cell).ceil() > MAX_CELLS as f64 {
            cell *= 2.0;
        }
        let nx = ((ext.x / cell).ceil() as usize).max(1);
        let ny = ((ext.y / cell).ceil() as usize).max(1);
        let mut idx = Self {
            segs,
            origin: lo,
            cell,
            nx,
            ny,
            start: Vec::new(),
            ids: Vec::new(),
            data: Vec::new(),
            walked: true,
        };
        // (cell, segment) in the order of the segments, each segment's cells in walk order.
        let mut filed: Vec<(u32, u32)> = Vec::with_capacity(idx.segs.len() * 2);
        for i in 0..idx.segs.len() {
            let [a, b] = idx.segs[i];
            // Walk the segment in quarter-cell steps; a cell it only grazes lands in a neighbour,
            // which the queries allow for with one ring of margin.
            let steps = ((b - a).length() / (0.25 * cell)).ceil();
            idx.walked &= a.is_finite() && b.is_finite() && steps <= 1e6;
            let steps = steps.clamp(1.0, 1e6) as usize;
            let mut last = usize::MAX;
            for k in 0..=steps {
                let c = idx.cell_of(a.lerp(b, k as f64 / steps as f64));
                let ci = c.1 * nx + c.0;
                if ci != last {
                    filed.push((ci as u32, i as u32));
                    last = ci;
                }
            }
        }
        // A counting sort by cell, stable: each cell's segments stay ascending. `start[c]` counts
        // cell c's, then ends it, then (filled from the back) starts it.
        let mut start = vec![0u32; nx * ny + 1];
        for &(c, _) in &filed {
            start[c as usize] += 1;
        }
        for c in 1..nx * ny {
            start[c] += start[c - 1];
        }
        start[nx * ny] = filed.len() as u32;
        let mut ids = vec![0u32; filed.len()];
        for &(c, s) in filed.iter().rev() {
            start[c as usize] -= 1;
            ids[start[c as usize] as usize] = s;
        }
        idx.data = ids
            .iter()
            .map(|&s| Seg::new(idx.segs[s as usize]))
            .collect();
        idx.start = start;
        idx.ids = ids;
        idx
    }

    /// The segments filed in cell `(x, y)`.
    #[inline]
    fn cell_ids(&self, x: usize, y: usize) -> &[u32] {
        let c = y * self.nx + x;
        &self.ids[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// The segments.
    pub fn segments(&self) -> &[[DVec2; 2]] {
        &self.segs
    }

    /// The cell of `p`: the floor of its cell coordinates, clamped to the grid (0 where not
    /// finite). Below 0 (or not finite) that is 0, at `n − 1` or beyond `n − 1`, and between
    /// them the truncation, which is the floor there (and needs no call).
    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let c = (p - self.origin) / self.cell;
        let clamp = |v: f64, n: usize| {
            if !(0.0..f64::INFINITY).contains(&v) {
                0
            } else if v >= (n - 1) as f64 {
                n - 1
            } else {
                v as u32 as usize
            }
        };
        (clamp(c.x, self.nx), clamp(c.y, self.ny))
    }

    /// Distance from `p` to the nearest segment and its index, or `None` if the index is empty.
    pub fn nearest(&self, p: DVec2) -> Option<(f64, usize)> {
        if self.segs.is_empty() {
            return None;
        }
        let (cx, cy) = self.cell_of(p);
        let mut best: Option<(f64, usize)> = None;
        let max_r = self.nx.max(self.ny);
        for r in 0..=max_r {
            // Cells beyond ring r are at least (r − 1) cells away once the filing margin is
            // allowed for (see `new`).
            if let Some((d, _)) = best
                && d <= (r as f64 - 1.0) * self.cell
            {
                break;
            }
            let (x0, x1) = (cx as i64 - r as i64, cx as i64 + r as i64);
            let (y0, y1) = (cy as i64 - r as i64, cy as i64 + r as i64);
            for y in y0..=y1 {
                if y < 0 || y >= self.ny as i64 {
                    continue;
                }
                let on_edge_row = y == y0 || y == y1;
                let mut x = x0;
                while x <= x1 {
                    if x >= 0 && x < self.nx as i64 {
                        for &s in self.cell_ids(x as usize, y as usize) {
                            let [a, b] = self.segs[s as usize];
                            let d = point_segment_distance(p, a, b);
                            if best.is_none_or(|(bd, _)| d < bd) {
                                best = Some((d, s as usize));
                            }
                        }
                    }
                    // Interior rows of the ring only visit their two end cells.
                    x += if on_edge_row || x == x1 { 1 } else { x1 - x0 };
                }
            }
        }
        best
    }

    /// The distance [`nearest`](Self::nearest) gives for `p` (infinite for an empty index), with
    /// less work: the cell of `p` first, then only the cells near enough to hold a nearer segment.
    /// `hint` is a segment (index into [`segments`](Self::segments), any value to start) likely
    /// to be near `p`, such as the previous query's along a line of samples; it is set to the
    /// nearest segment found.
    ///
    /// Exact: a segment at distance `δ` from `p` has a point filed within `δ + cell/8` of `p`
    /// (see [`new`](Self::new)), so every cell whose box lies farther than `min(best, ¾ cell) +
    /// cell/8` (plus [`NEAR_SLACK_PX`] for rounding) is skipped only when it cannot hold a
    /// segment nearer than `best` or nearer than ¾ cell. Below ¾ cell the least distance found
    /// is then the least of all, which is what `nearest` gives there (its rings 0 and 1 hold that
    /// segment, and they are always searched); at ¾ cell or beyond, and for a point outside the
    /// grid, `nearest` itself answers.
    pub fn nearest_distance(&self, p: DVec2, hint: &mut usize) -> f64 {
        if self.segs.is_empty() {
            return f64::INFINITY;
        }
        let fallback = || self.nearest(p).map_or(f64::INFINITY, |(d, _)| d);
        let c = (p - self.origin) / self.cell;
        if !(self.walked
            && c.x >= 0.0
            && c.y >= 0.0
            && c.x < self.nx as f64
            && c.y < self.ny as f64)
        {
            return fallback();
        }
        // Non-negative and below 2^22 cells (`MAX_CELLS`): u32 truncation is the floor.
        let (cx, cy) = (c.x as u32 as usize, c.y as u32 as usize);
        // The least squared distance so far, its root, and its segment.
        let mut best = match self.segs.get(*hint) {
            Some(&s) => {
                let d2 = Seg::new(s).dist2(p);
                (d2, d2.sqrt(), *hint)
            }
            None => (f64::INFINITY, f64::INFINITY, usize::MAX),
        };
        // A segment whose midpoint lies farther than the best distance plus its half length is
        // not nearer (its `reach` holds the rounding), and is passed over.
        let scan = |x: usize, y: usize, best: &mut (f64, f64, usize)| {
            let k = y * self.nx + x;
            let (s0, s1) = (self.start[k] as usize, self.start[k + 1] as usize);
            for (d, &id) in self.data[s0..s1].iter().zip(&self.ids[s0..s1]) {
                let far = best.1 + d.reach;
                if (p - d.mid).length_squared() > far * far {
                    continue;
                }
                let d2 = d.dist2(p);
                if d2 < best.0 {
                    *best = (d2, d2.sqrt(), id as usize);
                }
            }
        };
        scan(cx, cy, &mut best);
        let cap = 0.75 * self.cell;
        // How far (in cells) a cell's box may lie from `p` and still hold a segment nearer than
        // the best so far and than the cap.
        let reach = |best: f64| (best.min(cap) + 0.125 * self.cell + NEAR_SLACK_PX) / self.cell;
        let mut r = reach(best.1);
        // Both ends are non-negative here, so truncation is the floor.
        let span = |v: f64, n: usize| {
            (
                if v - r > 0.0 {
                    (v - r) as u32 as usize
                } else {
                    0
                },
                ((v + r) as u32 as usize).min(n - 1),
            )
        };
        let ((x0, x1), (y0, y1)) = (span(c.x, self.nx), span(c.y, self.ny));
        let gap = |v: f64, i: usize, ci: usize| {
            if i < ci {
                v - (i + 1) as f64
            } else if i > ci {
                i as f64 - v
            } else {
                0.0
            }
        };
        for y in y0..=y1 {
            let dy = gap(c.y, y, cy);
            for x in x0..=x1 {
                if x == cx && y == cy {
                    continue;
                }
                let dx = gap(c.x, x, cx);
                if dx * dx + dy * dy > r * r {
                    continue;
                }
                let before = best.0;
                scan(x, y, &mut best);
                if best.0 < before {
                    r = reach(best.1);
                }
            }
        }
        *hint = best.2;
        if best.1 < cap { best.1 } else { fallback() }
    }

    /// Indices of the segments filed in the cells a point within `radius` (px) of `p` can lie
    /// in, with one ring of margin: a superset of the segments within `radius` of `p`. `None`
    /// (and `out` empty) when that disc does not lie inside the grid.
    pub fn within(&self, p: DVec2, radius: f64, out: &mut Vec<usize>) -> Option<()> {
        out.clear();
        let (lo, hi) = (
            (p - radius - self.origin) / self.cell,
            (p + radius - self.origin) / self.cell,
        );
        if !(lo.x >= 0.0 && lo.y >= 0.0 && hi.x < self.nx as f64 && hi.y < self.ny as f64) {
            return None;
        }
        // A segment is filed in every cell it passes through or in a neighbour of it (see
        // `new`): one ring of margin.
        let (ax, ay) = (lo.x.floor() as usize, lo.y.floor() as usize);
        let (bx, by) = (hi.x.floor() as usize, hi.y.floor() as usize);
        for y in ay.saturating_sub(1)..=(by + 1).min(self.ny - 1) {
            for x in ax.saturating_sub(1)..=(bx + 1).min(self.nx - 1) {
                out.extend(self.cell_ids(x, y).iter().map(|&s| s as usize));
            }
        }
        out.sort_unstable();
        out.dedup();
        Some(())
    }

    /// The distance [`nearest`](Self::nearest) gives for `p` (infinite for an empty index),
    /// from `near`, which must hold every segment within that distance (plus rounding) of `p`,
    /// with `p` inside the grid. The least distance to them is that distance where the ring
    /// search is sure to have visited the nearest segment (below ¾ of a cell: its cell is in
    /// ring 1 at most, and rings 0 and 1 are always searched); farther, `nearest` answers.
    pub fn nearest_distance_among(&self, p: DVec2, near: &[[DVec2; 2]]) -> f64 {
        let d = near
            .iter()
            .map(|&[a, b]| point_segment_distance(p, a, b))
            .fold(f64::INFINITY, f64::min);
        if d < 0.75 * self.cell {
            d
        } else {
            self.nearest(p).map_or(f64::INFINITY, |(d, _)| d)
        }
    }

    /// The segments that can be nearest to any point within `e` (px) of `q`, into `out`
    /// (cleared first; `cells` is scratch): a point within `e` of `q` has its nearest segment
    /// within `d + 2e` of `q`, `d` the distance from `q` to its own nearest. Then
    /// [`nearest_distance_among`](Self::nearest_distance_among)`(p, out)` is the distance
    /// [`nearest`](Self::nearest) gives for such a point `p`. `false` (and `out` empty) when `q`
    /// has no nearest segment or that reach leaves the grid: ask `nearest` itself.
    pub fn segments_near(
        &self,
        q: DVec2,
        d: f64,
        e: f64,
        cells: &mut Vec<usize>,
        out: &mut Vec<[DVec2; 2]>,
    ) -> bool {
        out.clear();
        let reach = d + 2.0 * e + NEAR_SLACK_PX;
        if !(d.is_finite() && self.within(q, reach, cells).is_some()) {
            return false;
        }
        out.extend(
            cells
                .iter()
                .map(|&s| self.segs[s])
                .filter(|&[a, b]| point_segment_distance(q, a, b) <= reach),
        );
        true
    }

    /// Indices of segments filed within one cell of the bounding box of `[a, b]`.
    pub fn near_segment(&self, a: DVec2, b: DVec2, out: &mut Vec<usize>) {
        out.clear();
        let (ax, ay) = self.cell_of(a.min(b));
        let (bx, by) = self.cell_of(a.max(b));
        for y in ay.saturating_sub(1)..=(by + 1).min(self.ny - 1) {
            for x in ax.saturating_sub(1)..=(bx + 1).min(self.nx - 1) {
                out.extend(self.cell_ids(x, y).iter().map(|&s| s as usize));
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// Points at most `step` pixels apart along `[a, b]`, evenly spaced, both ends and the midpoint
/// included: the count of steps is rounded up to an even one, because a chord of a convex
/// outline deviates from it most near its middle, and a piece shorter than `step` sampled at its
/// ends alone would show none of that deviation.
pub fn sample_segment(a: DVec2, b: DVec2, step: f64, out: &mut Vec<DVec2>) {
    let n = ((b - a).length() / step).ceil().clamp(1.0, 1e6) as usize;
    let n = n + n % 2;
    for k in 0..=n {
        out.push(a.lerp(b, k as f64 / n as f64));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded uniform generator on [0, 1) (a 64-bit LCG's top 53 bits): the tests' scatters.
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The `n` chords of the ellipse of centre `c` and semi-axes `r` (an analytic outline).
    fn chords(n: usize, c: DVec2, r: DVec2) -> Vec<[DVec2; 2]> {
        let at = |k: usize| {
            let a = k as f64 * std::f64::consts::TAU / n as f64;
            c + r * DVec2::new(a.cos(), a.sin())
        };
        (0..n).map(|k| [at(k), at(k + 1)]).collect()
    }

    /// Every segment is sampled at its ends and its midpoint, at most `step` apart: a piece
    /// shorter than a step gets three points, and an odd count of steps is rounded up.
    #[test]
    fn a_segment_is_sampled_at_its_ends_and_midpoint() {
        let a = DVec2::new(1.0, 2.0);
        for (len, points) in [(0.2, 3), (0.25, 3), (0.6, 5), (1.0, 5), (1.1, 7)] {
            let b = a + DVec2::new(0.6, 0.8) * len;
            let mut out = Vec::new();
            sample_segment(a, b, 0.25, &mut out);
            assert_eq!(out.len(), points, "length {len}");
            assert_eq!((out[0], out[points - 1]), (a, b), "length {len}");
            assert!(
                (out[points / 2] - a.lerp(b, 0.5)).length() < 1e-12,
                "length {len}"
            );
            assert!(
                out.windows(2)
                    .all(|w| (w[1] - w[0]).length() <= 0.25 + 1e-12)
            );
        }
    }

    #[test]
    fn nearest_matches_brute_force() {
        // A deterministic scatter of segments of mixed lengths.
        let mut segs = Vec::new();
        let mut rnd = uniform(12345);
        for _ in 0..200 {
            let a = DVec2::new(rnd() * 100.0, rnd() * 80.0);
            let len = if rnd() < 0.2 { 40.0 } else { 2.0 };
            let b = a + DVec2::new(rnd() - 0.5, rnd() - 0.5) * len;
            segs.push([a, b]);
        }
        let idx = SegmentIndex::new(segs.clone(), DVec2::ZERO, DVec2::new(100.0, 80.0), 2.0);
        for _ in 0..500 {
            let p = DVec2::new(rnd() * 100.0, rnd() * 80.0);
            let brute = segs
                .iter()
                .map(|[a, b]| point_segment_distance(p, *a, *b))
                .fold(f64::INFINITY, f64::min);
            let (d, _) = idx.nearest(p).unwrap();
            assert!((d - brute).abs() < 1e-12, "{d} vs {brute} at {p}");
        }
    }

    #[test]
    fn distances_among_the_segments_near_equal_nearest_bit_for_bit() {
        // Short chords of a circle (an outline) and points along lines near it and far off,
        // each compared through the segments near a query point within `E` of it.
        const E: f64 = 1.0;
        let segs = chords(400, DVec2::new(50.0, 40.0), DVec2::new(30.0, 30.0));
        let idx = SegmentIndex::new(segs, DVec2::ZERO, DVec2::new(100.0, 80.0), 2.0);
        let mut pts = Vec::new();
        for (a, b) in [
            (DVec2::new(20.3, 40.1), DVec2::new(20.1, 70.0)),
            (DVec2::new(50.0, 9.7), DVec2::new(80.0, 12.0)),
            (DVec2::new(48.0, 40.0), DVec2::new(99.0, 79.0)),
            (DVec2::new(-5.0, -5.0), DVec2::new(5.0, 3.0)),
        ] {
            sample_segment(a, b, 0.25, &mut pts);
        }
        let (mut cells, mut near) = (Vec::new(), Vec::new());
        let mut gathered = 0;
        for (k, &q) in pts.iter().enumerate() {
            let d = idx.nearest(q).map_or(f64::INFINITY, |(d, _)| d);
            if !idx.segments_near(q, d, E, &mut cells, &mut near) {
                continue;
            }
            gathered += 1;
            for &p in pts[k..].iter().take_while(|p| p.distance(q) <= E) {
                assert_eq!(
                    idx.nearest_distance_among(p, &near).to_bits(),
                    idx.nearest(p).unwrap().0.to_bits(),
                    "at {p} from {q}"
                );
            }
        }
        assert!(gathered * 2 > pts.len(), "{gathered} of {}", pts.len());
    }

    /// `nearest_distance` gives `nearest`'s distance bit for bit, whatever the hint: along lines
    /// of samples near a polyline of short chords (an analytic outline), across a scatter of
    /// longer segments and points, far from both, and outside the grid.
    #[test]
    fn nearest_distance_equals_nearest_bit_for_bit() {
        let mut rnd = uniform(987654321);
        let mut segs = chords(3000, DVec2::new(60.0, 45.0), DVec2::new(35.0, 30.0));
        for _ in 0..150 {
            let a = DVec2::new(rnd() * 120.0, rnd() * 90.0);
            let len = if rnd() < 0.3 { 0.0 } else { rnd() * 20.0 };
            segs.push([a, a + DVec2::new(rnd() - 0.5, rnd() - 0.5) * len]);
        }
        let idx = SegmentIndex::new(segs, DVec2::ZERO, DVec2::new(120.0, 90.0), 2.0);
        let mut pts = Vec::new();
        for _ in 0..40 {
            let a = DVec2::new(rnd() * 140.0 - 10.0, rnd() * 110.0 - 10.0);
            let b = a + DVec2::new(rnd() - 0.5, rnd() - 0.5) * 60.0;
            sample_segment(a, b, 0.25, &mut pts);
        }
        sample_segment(
            DVec2::new(25.2, 45.0),
            DVec2::new(95.3, 44.0),
            0.25,
            &mut pts,
        );
        // Chords of a nearby ellipse, as a rendered outline's pieces lie beside the reference.
        for [a, b] in chords(64, DVec2::new(60.0, 45.0), DVec2::new(35.3, 29.8)) {
            sample_segment(a, b, 0.25, &mut pts);
        }
        let (mut hint, mut near, mut far) = (0, 0, 0);
        for (k, &p) in pts.iter().enumerate() {
            let want = idx.nearest(p).unwrap().0;
            if k % 7 == 0 {
                hint = k * 31;
            }
            let got = idx.nearest_distance(p, &mut hint);
            assert_eq!(got.to_bits(), want.to_bits(), "at {p}");
            if want < 0.75 * idx.cell {
                near += 1;
            } else {
                far += 1;
            }
        }
        assert!(near > 1000 && far > 100, "{near} near, {far} far");
        let empty = SegmentIndex::new(Vec::new(), DVec2::ZERO, DVec2::ONE, 2.0);
        assert_eq!(empty.nearest_distance(DVec2::ZERO, &mut 0), f64::INFINITY);
    }

    #[test]
    fn crossing_of_perpendicular_segments() {
        let c = segment_crossing(
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(0.5, -1.0),
            DVec2::new(0.5, 1.0),
            0.0,
        );
        assert_eq!(c, Some((0.25, 0.5)));
        assert!(
            segment_crossing(
                DVec2::ZERO,
                DVec2::X,
                DVec2::new(2.0, -1.0),
                DVec2::new(2.0, 1.0),
                0.5,
            )
            .is_none()
        );
    }
}
