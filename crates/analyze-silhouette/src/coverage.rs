//! The per-edge silhouette deviation read from the coverage alone (docs/model.md §4.2, "From the
//! coverage"): which pixel centres are covered, and which face each covered one shows. Where the
//! edge projects is not read.
//!
//! - An edge's cracks ([`edge_cracks`]) are the cracks (covered centre `p_in` beside an uncovered
//!   `p_out`) whose covered pixel shows a face of the edge, and whose [`NEIGHBOUR_DEPTH`]
//!   neighbours each way along the coverage boundary do too. A face bordered by several contour
//!   edges (a cylinder's side facet with its two rims) has its cracks labelled with the only one
//!   of them whose segment crosses the crack: a label, the crossing's position is not used.
//! - Each crack says the edge's line passes between its two centres: `p_in` inside (or on it),
//!   `p_out` outside (or on it), to within [`COVERAGE_TOL_PX`]. In the cracks' own frame (their
//!   midpoints' centre, principal axis `u`, outward normal `n`), a line `s = a + b t` is a point
//!   `(a, b)`, and each crack two half-planes: the lines consistent with all of them are a convex
//!   polygon ([`feasible_lines`]).
//! - The deviation of a line from the reference outline is the largest distance of its points
//!   (every [`SAMPLE_STEP_PX`](crate::SAMPLE_STEP_PX)) to it. Over the polygon it lies in
//!   `[lo, hi]` ([`interval`]): `lo` over the span of the cracks' midpoints along `u` (inside the
//!   edge), `hi` over that span extended to where the neighbouring edges' lines meet this one's
//!   ([`fits_and_neighbours`], [`end_beyond`]). No projected vertex is read.
//!
//! Invariant: an interval is given only for a bounded polygon; the figures are pixels of the
//! input's image.

use crate::extract::Outline;
use crate::geom::{SegmentIndex, segment_crossing};
use glam::DVec2;

/// How far (px) a pixel centre may lie on the wrong side of the unsnapped projected line and
/// still be covered (or uncovered) as it is: the rasterizer snaps vertices to 1/256 px, which
/// moves a point of the edge between them by at most √2/512 ≈ 0.0028 px, and its f32
/// transform adds ~1e-4 px at 512 px; the top-left tie rule only decides centres on the line.
pub const COVERAGE_TOL_PX: f64 = 1.0 / 256.0;

/// How many cracks on each side along the coverage boundary must show the same edge's face for a
/// crack to be the edge's. Within a pixel or two of a corner the uncovered centre of a crack whose
/// covered one shows the edge's face can lie beyond the next edge instead, on the inner side of
/// this one's line (a crack across the shared side of the two faces); three cracks are about
/// 2–3 px of outline. Measured on the sphere seen from (1, 2, 3): with one, an edge's interval
/// misses its prediction by 0.0076 px.
pub const NEIGHBOUR_DEPTH: usize = 3;

/// A face's contour edge labels a crack if its segment passes within this distance (px) of the
/// crack (the extraction's tolerance for the rasterizer's 1/256 px snapping).
const LABEL_TOL_PX: f64 = 0.01;

/// Fewest cracks an edge needs for a line fit (three points bound a line's two parameters only
/// with some to spare).
pub const MIN_FIT_CRACKS: usize = 4;

/// The half-width (in `a`, px, and in `b`, px per px) of the box the feasible polygon is clipped
/// from: a polygon touching it is unbounded by the cracks, and gets no interval.
const BOX: [f64; 2] = [4.0, 1.0];

/// Golden-section steps of the search for `lo` (per level): the bracket shrinks to 0.618^28 ≈
/// 1.4e-6 of the polygon's extent (its offset range is at most a pixel or two, its slope range
/// a few thousandths), so `lo` is within ~1e-5 px of the minimum, far inside
/// [`COVERAGE_AGREEMENT_PX`](crate::COVERAGE_AGREEMENT_PX). Each step costs a nearest-segment
/// query per candidate sample and the search is nested, so more steps cost the report minutes.
const GOLDEN_STEPS: usize = 28;

/// An edge's cracks and the lines consistent with them.
#[derive(Clone, Debug, PartialEq)]
pub struct LineFit {
    /// The cracks used.
    pub cracks: usize,
    /// Centre of the cracks' midpoints (px).
    pub centre: DVec2,
    /// Direction of the cracks' principal axis.
    pub u: DVec2,
    /// Normal toward the uncovered side.
    pub n: DVec2,
    /// Extent `[t0, t1]` (px along `u` from `centre`) of the cracks' midpoints.
    pub span: [f64; 2],
    /// The feasible polygon in `(a, b)`: lines `centre + t u + (a + b t) n`.
    pub polygon: Vec<DVec2>,
}

impl LineFit {
    /// The range of the line's offset `a` at the centre (px) over the polygon.
    pub fn offset_range(&self) -> f64 {
        range(self.polygon.iter().map(|p| p.x))
    }

    /// The range of the line's slope `b` over the polygon (radians, to first order).
    pub fn slope_range(&self) -> f64 {
        range(self.polygon.iter().map(|p| p.y))
    }

    /// The point at `t` on line `(a, b)`.
    pub fn point(&self, ab: DVec2, t: f64) -> DVec2 {
        self.centre + t * self.u + (ab.x + ab.y * t) * self.n
    }

    /// The span's length (px).
    pub fn span_px(&self) -> f64 {
        self.span[1] - self.span[0]
    }
}

fn range(v: impl Iterator<Item = f64>) -> f64 {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
        (l.min(x), h.max(x))
    });
    hi - lo
}

/// Per contour edge of `o`, the indices of its cracks (see the module docs).
pub fn edge_cracks(o: &Outline) -> Vec<Vec<usize>> {
    let owner = owners(o);
    let mut per = vec![Vec::new(); o.edges.len()];
    'crack: for (k, c) in o.cracks.iter().enumerate() {
        let Some(e) = owner[k] else { continue };
        // Walk NEIGHBOUR_DEPTH cracks each way along the boundary.
        for side in 0..2 {
            let (mut prev, mut at) = (k, c.neighbours[side]);
            for _ in 0..NEIGHBOUR_DEPTH {
                let Some(n) = at else { continue 'crack };
                let n = n as usize;
                if owner[n] != Some(e) {
                    continue 'crack;
                }
                let nb = o.cracks[n].neighbours;
                at = if nb[0] == Some(prev as u32) {
                    nb[1]
                } else {
                    nb[0]
                };
                prev = n;
            }
        }
        per[e].push(k);
    }
    per
}

/// Per crack of `o`, the contour edge its covered pixel points at: the only contour edge of the
/// face it shows, or, of several, the only one of them crossing it.
pub fn owners(o: &Outline) -> Vec<Option<usize>> {
    o.cracks
        .iter()
        .map(|c| {
            let es = o.face_edges.get(&c.shows?)?;
            match es.as_slice() {
                [e] => Some(*e),
                // Of several, the only one whose segment crosses the crack (a label: where
                // on it the crossing lies is not used).
                _ => {
                    let mut hit = es.iter().filter(|&&e| {
                        let [a, b] = o.segments[e];
                        segment_crossing(a, b, c.inside, c.outside, LABEL_TOL_PX).is_some()
                    });
                    match (hit.next(), hit.next()) {
                        (Some(&e), None) => Some(e),
                        _ => None,
                    }
                }
            }
        })
        .collect()
}

/// The lines consistent with the cracks `ks` of `o`, or `None` if they are too few, or the
/// polygon is empty (inconsistent cracks) or unbounded.
pub fn feasible_lines(o: &Outline, ks: &[usize]) -> Option<LineFit> {
    if ks.len() < MIN_FIT_CRACKS {
        return None;
    }
    let mids: Vec<DVec2> = ks
        .iter()
        .map(|&k| 0.5 * (o.cracks[k].inside + o.cracks[k].outside))
        .collect();
    let centre = mids.iter().copied().sum::<DVec2>() / mids.len() as f64;
    // Principal axis of the midpoints (the 2×2 covariance's larger eigenvector).
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for m in &mids {
        let d = *m - centre;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let u = DVec2::new(angle.cos(), angle.sin());
    let mut n = u.perp();
    let outward: f64 = ks
        .iter()
        .map(|&k| (o.cracks[k].outside - o.cracks[k].inside).dot(n))
        .sum();
    if outward < 0.0 {
        n = -n;
    }
    let ts = mids.iter().map(|m| (*m - centre).dot(u));
    let span = ts.fold([f64::INFINITY, f64::NEG_INFINITY], |[l, h], t| {
        [l.min(t), h.max(t)]
    });
    let mut poly = vec![
        DVec2::new(-BOX[0], -BOX[1]),
        DVec2::new(BOX[0], -BOX[1]),
        DVec2::new(BOX[0], BOX[1]),
        DVec2::new(-BOX[0], BOX[1]),
    ];
    for &k in ks {
        let c = &o.cracks[k];
        let (pi, po) = (c.inside - centre, c.outside - centre);
        let (ti, si) = (pi.dot(u), pi.dot(n));
        let (to, so) = (po.dot(u), po.dot(n));
        // Inside: s_in ≤ a + b t_in + tol, i.e. −a − t_in b ≤ tol − s_in.
        poly = clip(&poly, DVec2::new(-1.0, -ti), COVERAGE_TOL_PX - si);
        // Outside: s_out ≥ a + b t_out − tol, i.e. a + t_out b ≤ s_out + tol.
        poly = clip(&poly, DVec2::new(1.0, to), so + COVERAGE_TOL_PX);
        if poly.len() < 3 {
            return None;
        }
    }
    let touches = poly
        .iter()
        .any(|p| p.x.abs() >= BOX[0] * (1.0 - 1e-9) || p.y.abs() >= BOX[1] * (1.0 - 1e-9));
    (!touches).then_some(LineFit {
        cracks: ks.len(),
        centre,
        u,
        n,
        span,
        polygon: poly,
    })
}

/// The part of the convex polygon `poly` where `g · p ≤ c` (Sutherland–Hodgman, one plane).
fn clip(poly: &[DVec2], g: DVec2, c: f64) -> Vec<DVec2> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fp, fq) = (g.dot(p) - c, g.dot(q) - c);
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            out.push(p + (q - p) * (fp / (fp - fq)));
        }
    }
    out
}

/// Cracks walked along the coverage boundary from an edge's last crack to find the next edge's
/// first (the depth-[`NEIGHBOUR_DEPTH`] cracks either side of the corner, with some to spare).
pub const MAX_WALK: usize = 16;

/// Per contour edge of `o`, the fit of its cracks `per[e]` and the edges met by walking the
/// boundary from its first and last cracks (see [`feasible_lines`], [`MAX_WALK`]).
pub fn fits_and_neighbours(
    o: &Outline,
    per: &[Vec<usize>],
) -> (Vec<Option<LineFit>>, Vec<[Option<usize>; 2]>) {
    let fits: Vec<Option<LineFit>> = per.iter().map(|ks| feasible_lines(o, ks)).collect();
    let owner = owners(o);
    let mut kept_by = vec![None; o.cracks.len()];
    for (e, ks) in per.iter().enumerate() {
        for &k in ks {
            kept_by[k] = Some(e);
        }
    }
    let mid = |k: usize| 0.5 * (o.cracks[k].inside + o.cracks[k].outside);
    let nbrs = fits
        .iter()
        .enumerate()
        .map(|(e, f)| {
            let Some(f) = f else { return [None; 2] };
            let t = |k: usize| (mid(k) - f.centre).dot(f.u);
            let ks = &per[e];
            let first = *ks.iter().min_by(|&&a, &&b| t(a).total_cmp(&t(b))).unwrap();
            let last = *ks.iter().max_by(|&&a, &&b| t(a).total_cmp(&t(b))).unwrap();
            [(first, -1.0), (last, 1.0)].map(|(k0, dir)| {
                // Step to the neighbour farther out along u, then keep going.
                let nb = o.cracks[k0].neighbours.map(|n| n.map(|n| n as usize));
                let mut at = nb
                    .iter()
                    .flatten()
                    .copied()
                    .max_by(|&a, &b| (dir * t(a)).total_cmp(&(dir * t(b))))?;
                let mut prev = k0;
                // The cracks passed show the faces of `e` or of no contour edge; one of another
                // edge (a short edge between, with too few cracks of its own) ends the walk.
                let mut passed: Option<usize> = None;
                for _ in 0..MAX_WALK {
                    if let Some(e2) = kept_by[at]
                        && e2 != e
                    {
                        return (fits[e2].is_some() && passed.is_none_or(|p| p == e2))
                            .then_some(e2);
                    }
                    match owner[at] {
                        Some(x) if x == e => {}
                        Some(x) if passed.is_some_and(|p| p != x) => return None,
                        Some(x) => passed = Some(x),
                        None => {}
                    }
                    let nb = o.cracks[at].neighbours;
                    let next = if nb[0] == Some(prev as u32) {
                        nb[1]
                    } else {
                        nb[0]
                    };
                    prev = at;
                    at = next? as usize;
                }
                None
            })
        })
        .collect();
    (fits, nbrs)
}

/// The farthest parameter `t` (along `f.u`, toward `dir` = ±1), and at least the span's end, at
/// which a line of `f` meets a line of `g`: the parameter is linear-fractional in each line's
/// `(a, b)`, so where its denominator keeps its sign its extremes over the two polygons are at
/// pairs of vertices. `None` if some pair may be parallel (the end is then unbounded).
pub fn end_beyond(f: &LineFit, g: &LineFit, dir: f64) -> Option<f64> {
    let end = f.span[usize::from(dir > 0.0)];
    let mut best = end;
    let mut sign = 0.0;
    for &v in &f.polygon {
        let (p, d) = (f.point(v, 0.0), f.point(v, 1.0) - f.point(v, 0.0));
        for &w in &g.polygon {
            let (q, e) = (g.point(w, 0.0), g.point(w, 1.0) - g.point(w, 0.0));
            let den = d.perp_dot(e);
            // A sign change (or zero) of the denominator: some pair of lines is parallel.
            if den == 0.0 || den.signum() * sign < 0.0 {
                return None;
            }
            sign = den.signum();
            // `p + t d` has parameter `t` along `f.u` (`d` has u-component 1).
            let t = (q - p).perp_dot(e) / den;
            if dir * t > dir * best {
                best = t;
            }
        }
    }
    Some(best)
}

/// The interval `[lo, hi]` (px) of the deviation from `reference` over the fit's span, for the
/// lines of its polygon; samples for which `keep` is false (the image border) are left out.
/// `None` if no sample is kept.
///
/// The deviation of a line is `max_j dist(p_j(a, b))` over its samples `p_j`, each affine in
/// `(a, b)`; where the nearest piece of the reference stays one segment over the polygon (it is
/// at most a few hundredths of a pixel across) each distance is |affine|, convex, and so is the
/// maximum: `hi` is at a vertex and `lo` is found by golden-section search in `a` of the
/// minimum in `b` (itself convex). A reference made of chords has kinks where the nearest one
/// changes, concave by at most the chords' sagitta (7e-5 px for the analytic outline).
pub fn interval(
    fit: &LineFit,
    outer: [f64; 2],
    reference: &SegmentIndex,
    keep: impl Fn(DVec2) -> bool,
) -> Option<[f64; 2]> {
    let lo = extreme(fit, fit.span, reference, &keep, false)?;
    let hi = extreme(fit, outer, reference, &keep, true)?;
    Some([lo.min(hi), hi])
}

/// The smallest (`max` false) or largest deviation over the lines of `fit`, over `[t0, t1]`.
fn extreme(
    fit: &LineFit,
    [t0, t1]: [f64; 2],
    reference: &SegmentIndex,
    keep: &impl Fn(DVec2) -> bool,
    max: bool,
) -> Option<f64> {
    let step = crate::SAMPLE_STEP_PX;
    let m = (((t1 - t0) / step).ceil() as usize).max(1);
    let ts: Vec<f64> = (0..=m)
        .map(|k| t0 + (t1 - t0) * k as f64 / m as f64)
        .collect();
    // The previous query's nearest segment: the searches move in small steps.
    let hint = std::cell::Cell::new(0);
    let dist = |p: DVec2| {
        let mut h = hint.get();
        let d = reference.nearest_distance(p, &mut h);
        hint.set(h);
        d
    };
    let centroid = fit.polygon.iter().copied().sum::<DVec2>() / fit.polygon.len() as f64;
    // The samples that can hold the maximum somewhere on the polygon: a distance moves by at
    // most the sample's own displacement (1-Lipschitz).
    let moved = |t: f64| {
        fit.polygon
            .iter()
            .map(|v| ((v.x - centroid.x) + (v.y - centroid.y) * t).abs())
            .fold(0.0, f64::max)
    };
    let at: Vec<(f64, f64, f64)> = ts
        .iter()
        .filter(|&&t| keep(fit.point(centroid, t)))
        .map(|&t| (t, dist(fit.point(centroid, t)), moved(t)))
        .collect();
    if at.is_empty() {
        return None;
    }
    let floor = at
        .iter()
        .map(|(_, d, e)| d - e)
        .fold(f64::NEG_INFINITY, f64::max);
    // Per candidate sample, the reference segments that can be nearest to its point on some
    // line of the polygon: that point lies within `e` of the centroid line's point `q`, so its
    // nearest segment lies within `d + 2e` of `q`. The distance is the least over them, the
    // value `nearest` gives (`None`: the disc leaves the index's rectangle; ask `nearest`).
    let mut cells = Vec::new();
    let cand: Vec<(f64, Option<Vec<[DVec2; 2]>>)> = at
        .iter()
        .filter(|(_, d, e)| d + e >= floor)
        .map(|&(t, d, e)| {
            let mut near = Vec::new();
            let gathered =
                reference.segments_near(fit.point(centroid, t), d, e, &mut cells, &mut near);
            (t, gathered.then_some(near))
        })
        .collect();
    let dev = |ab: DVec2| {
        cand.iter()
            .map(|(t, near)| {
                let p = fit.point(ab, *t);
                match near {
                    Some(segs) => reference.nearest_distance_among(p, segs),
                    None => dist(p),
                }
            })
            .fold(0.0, f64::max)
    };
    let hi = fit.polygon.iter().map(|&v| dev(v)).fold(0.0, f64::max);
    if max {
        return Some(hi);
    }
    // The polygon's b-range at offset a.
    let chord = |a: f64| -> Option<(f64, f64)> {
        let mut r: Option<(f64, f64)> = None;
        let p = &fit.polygon;
        for i in 0..p.len() {
            let (x, y) = (p[i], p[(i + 1) % p.len()]);
            if (x.x - a) * (y.x - a) > 0.0 {
                continue;
            }
            let b = if x.x == y.x {
                r = Some(r.map_or((x.y.min(y.y), x.y.max(y.y)), |(l, h)| {
                    (l.min(x.y).min(y.y), h.max(x.y).max(y.y))
                }));
                continue;
            } else {
                x.y + (y.y - x.y) * (a - x.x) / (y.x - x.x)
            };
            r = Some(r.map_or((b, b), |(l, h)| (l.min(b), h.max(b))));
        }
        r
    };
    let golden = |lo: f64, hi: f64, f: &dyn Fn(f64) -> f64| -> f64 {
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut l, mut h) = (lo, hi);
        let mut x1 = h - g * (h - l);
        let mut x2 = l + g * (h - l);
        let (mut f1, mut f2) = (f(x1), f(x2));
        let mut best = f(lo).min(f(hi)).min(f1).min(f2);
        for _ in 0..GOLDEN_STEPS {
            if f1 <= f2 {
                h = x2;
                x2 = x1;
                f2 = f1;
                x1 = h - g * (h - l);
                f1 = f(x1);
                best = best.min(f1);
            } else {
                l = x1;
                x1 = x2;
                f1 = f2;
                x2 = l + g * (h - l);
                f2 = f(x2);
                best = best.min(f2);
            }
        }
        best
    };
    let (amin, amax) = fit
        .polygon
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.x), h.max(p.x))
        });
    let inner = |a: f64| match chord(a) {
        Some((bl, bh)) => golden(bl, bh, &|b| dev(DVec2::new(a, b))),
        None => f64::INFINITY,
    };
    Some(golden(amin, amax, &inner).min(hi))
}
