//! The renderer's interpolation evaluated at an exact screen point instead of a pixel centre:
//! the textbook scanline walk (edges, then span) over a polygon, and barycentric weights over a
//! triangle, each perspective-correct or affine like `shadelab_core::raster`.
//!
//! Invariant: at a pixel centre these give the weights the rasterizer gives there (same snapped
//! vertices, same canonical edge direction and half-open rows), so the analytic value is the
//! rendered value wherever the point happens to be a pixel centre.

use glam::{DVec2, Vec4};
use shadelab_core::raster::{SUBPIXEL_BITS, Viewport};

/// A projected polygon: snapped screen positions (px) and the perspective factors 1/w (all 1
/// for affine interpolation).
#[derive(Clone, Debug, PartialEq)]
pub struct Projected {
    /// Snapped screen positions (px), 1/256 px grid.
    pub p: Vec<DVec2>,
    /// 1/w per vertex (perspective) or 1 (affine).
    pub inv_w: Vec<f64>,
}

/// Snap to the rasterizer's sub-pixel grid.
#[inline]
fn snap(v: f32) -> f64 {
    let s = (1u32 << SUBPIXEL_BITS) as f64;
    (v as f64 * s).round() / s
}

/// Project clip-space vertices as the rasterizer does, or `None` if one is at or behind the eye.
pub fn project(clip: &[Vec4], vp: Viewport, perspective: bool) -> Option<Projected> {
    if clip.iter().any(|c| c.w <= 0.0 || !c.is_finite()) {
        return None;
    }
    let p = clip
        .iter()
        .map(|&c| {
            let s = vp.to_screen(c);
            DVec2::new(snap(s.x), snap(s.y))
        })
        .collect();
    let inv_w = clip
        .iter()
        .map(|c| if perspective { 1.0 / c.w as f64 } else { 1.0 })
        .collect();
    Some(Projected { p, inv_w })
}

/// Points within this distance (px) outside a span or triangle still count as inside it: the
/// followed point may lie exactly on an edge (a quad's centre lies on both diagonals).
pub const INSIDE_TOL_PX: f64 = 1e-6;

/// Weights of the polygon's vertices at screen point `q` by the scanline walk, as
/// `(vertex, weight)` pairs, or `None` if `q` is outside the polygon.
pub fn scanline_weights(poly: &Projected, q: DVec2) -> Option<Vec<(usize, f64)>> {
    let n = poly.p.len();
    struct Cross {
        x: f64,
        a: usize,
        b: usize,
        t: f64,
    }
    let mut xs: Vec<Cross> = Vec::with_capacity(n);
    for i in 0..n {
        let (mut a, mut b) = (i, (i + 1) % n);
        let (pa, pb) = (poly.p[a], poly.p[b]);
        // Canonical direction (top to bottom), as in raster::scanline_polygon.
        if pa.y > pb.y || (pa.y == pb.y && pa.x > pb.x) {
            std::mem::swap(&mut a, &mut b);
        }
        let (pa, pb) = (poly.p[a], poly.p[b]);
        // Half-open in y: rows with ya ≤ y < yb.
        if !(pa.y <= q.y && q.y < pb.y) {
            continue;
        }
        let t = (q.y - pa.y) / (pb.y - pa.y);
        xs.push(Cross {
            x: pa.x + t * (pb.x - pa.x),
            a,
            b,
            t,
        });
    }
    xs.sort_by(|l, r| l.x.total_cmp(&r.x));
    let pair = xs
        .chunks_exact(2)
        .find(|p| p[0].x - INSIDE_TOL_PX <= q.x && q.x <= p[1].x + INSIDE_TOL_PX)?;
    let (l, r) = (&pair[0], &pair[1]);
    let u = if r.x > l.x {
        ((q.x - l.x) / (r.x - l.x)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let iw = &poly.inv_w;
    let w = [
        (l.a, (1.0 - u) * (1.0 - l.t) * iw[l.a]),
        (l.b, (1.0 - u) * l.t * iw[l.b]),
        (r.a, u * (1.0 - r.t) * iw[r.a]),
        (r.b, u * r.t * iw[r.b]),
    ];
    let den: f64 = w.iter().map(|x| x.1).sum();
    (den > 0.0).then(|| w.iter().map(|&(v, x)| (v, x / den)).collect())
}

/// Weights of triangle `tri` (indices into `poly`) at `q`, or `None` if `q` is outside it.
/// Returns the smallest screen barycentric too (how far inside `q` is).
pub fn triangle_weights(poly: &Projected, tri: [usize; 3], q: DVec2) -> Option<(f64, [f64; 3])> {
    let [a, b, c] = tri.map(|k| poly.p[k]);
    let area = (b - a).perp_dot(c - a);
    if area == 0.0 {
        return None;
    }
    let bary = [
        (c - b).perp_dot(q - b) / area,
        (a - c).perp_dot(q - c) / area,
        (b - a).perp_dot(q - a) / area,
    ];
    // Barycentrics are distances over heights, heights being of the order of √area.
    let tol = INSIDE_TOL_PX / area.abs().sqrt();
    let min = bary.iter().copied().fold(f64::INFINITY, f64::min);
    if min < -tol {
        return None;
    }
    let lam = [0, 1, 2].map(|k| bary[k] * poly.inv_w[tri[k]]);
    let den: f64 = lam.iter().sum();
    (den > 0.0).then(|| (min, lam.map(|l| l / den)))
}

/// The value at `q` over the first triangle of `tris` containing it most deeply.
pub fn over_triangles(
    poly: &Projected,
    tris: &[[usize; 3]],
    vals: &[f64],
    q: DVec2,
) -> Option<f64> {
    tris.iter()
        .filter_map(|&t| triangle_weights(poly, t, q).map(|(m, w)| (m, t, w)))
        .max_by(|x, y| x.0.total_cmp(&y.0))
        .map(|(_, t, w)| (0..3).map(|k| w[k] * vals[t[k]]).sum())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(angle: f64) -> Projected {
        let c = DVec2::new(100.0, 100.0);
        let p = (0..4)
            .map(|k| {
                let a =
                    angle + std::f64::consts::FRAC_PI_2 * k as f64 + std::f64::consts::FRAC_PI_4;
                c + 50.0 * DVec2::new(a.cos(), -a.sin())
            })
            .collect();
        Projected {
            p,
            inv_w: vec![1.0; 4],
        }
    }

    #[test]
    fn analytic_saddle_centre_by_scanline() {
        let vals = [0.0, 1.0, 0.0, 1.0];
        let value = |angle: f64| {
            let sq = square(angle);
            let w = scanline_weights(&sq, DVec2::new(100.0, 100.0 + 1e-9)).unwrap();
            w.iter().map(|&(v, x)| x * vals[v]).sum::<f64>()
        };
        assert!((value(0.0) - 0.5).abs() < 1e-9);
        let v45 = value(std::f64::consts::FRAC_PI_4);
        assert!(v45.abs() < 1e-6 || (v45 - 1.0).abs() < 1e-6, "{v45}");
    }
}
