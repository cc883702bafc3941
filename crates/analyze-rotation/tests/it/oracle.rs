//! An independent re-derivation of the renderer's interpolation at an exact screen point, kept as
//! an oracle for [`analyze_rotation::value_at`] (which calls the core's
//! `raster::scanline_polygon_at` and `raster::triangle_at`): the textbook scanline walk (edges,
//! then span) over a polygon and screen barycentrics over a triangle, in f64, written from
//! docs/model.md §2–§3 rather than from raster.rs. Only the snapping rule is the core's
//! (`raster::snapped_px`).
//!
//! The two agree within named tolerances: the walk is the same rule in f64 instead of f32; the
//! triangles differ by design, since the renderer's weights come from the unsnapped window
//! positions and the oracle's from the snapped ones.

use crate::scene;
use analyze_rotation::{Mode, value_at};
use glam::{DVec2, Quat, Vec3, Vec4};
use shadelab_core::raster::{Viewport, snapped_px};
use shadelab_core::{Camera, Interpolation, Projection};
use shadelab_mesh::triangulate::Diagonal;

/// Points within this distance (px) outside a span or triangle still count as inside it.
const INSIDE_TOL_PX: f64 = 1e-6;

/// Scanline walk, f32 (renderer) against f64 (oracle) on values in [0, 1]: a few f32 ulps of
/// the weights, amplified by the perspective division.
const SCANLINE_TOL: f64 = 1e-5;

/// Triangles: the renderer's weights use unsnapped positions, the oracle's snapped ones, which
/// are up to √2/512 px away (docs/model.md §5); on a ~280 px square whose values change by 1
/// across it, that moves a value by ~1.4e-5, plus the f32 rounding of the weights.
const SNAP_TOL: f64 = 1e-4;

/// Points this far (px) inside a face are inside for both evaluations, whatever the rounding.
const CLEAR_PX: f64 = 0.05;

/// A projected polygon: snapped screen positions (px) and 1/w (all 1 for affine).
struct Projected {
    p: Vec<DVec2>,
    inv_w: Vec<f64>,
}

fn project(clip: &[Vec4], vp: Viewport, perspective: bool) -> Option<Projected> {
    if clip.iter().any(|c| c.w <= 0.0 || !c.is_finite()) {
        return None;
    }
    let p = clip
        .iter()
        .map(|&c| {
            let s = vp.to_screen(c);
            DVec2::new(snapped_px(s.x), snapped_px(s.y))
        })
        .collect();
    let inv_w = clip
        .iter()
        .map(|c| if perspective { 1.0 / c.w as f64 } else { 1.0 })
        .collect();
    Some(Projected { p, inv_w })
}

/// The walk at `q`: the row through q crosses the edges (taken top to bottom, half-open in y);
/// the crossings pair up left to right; weights go along each crossed edge, then along the span.
fn scanline_value(poly: &Projected, vals: &[f64], q: DVec2) -> Option<f64> {
    let n = poly.p.len();
    let mut xs: Vec<(f64, usize, usize, f64)> = Vec::new();
    for i in 0..n {
        let (mut a, mut b) = (i, (i + 1) % n);
        let (pa, pb) = (poly.p[a], poly.p[b]);
        if pa.y > pb.y || (pa.y == pb.y && pa.x > pb.x) {
            std::mem::swap(&mut a, &mut b);
        }
        let (pa, pb) = (poly.p[a], poly.p[b]);
        if !(pa.y <= q.y && q.y < pb.y) {
            continue;
        }
        let t = (q.y - pa.y) / (pb.y - pa.y);
        xs.push((pa.x + t * (pb.x - pa.x), a, b, t));
    }
    xs.sort_by(|l, r| l.0.total_cmp(&r.0));
    let pair = xs
        .chunks_exact(2)
        .find(|p| p[0].0 - INSIDE_TOL_PX <= q.x && q.x <= p[1].0 + INSIDE_TOL_PX)?;
    let (l, r) = (pair[0], pair[1]);
    let u = if r.0 > l.0 {
        ((q.x - l.0) / (r.0 - l.0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let iw = &poly.inv_w;
    let w = [
        (l.1, (1.0 - u) * (1.0 - l.3) * iw[l.1]),
        (l.2, (1.0 - u) * l.3 * iw[l.2]),
        (r.1, u * (1.0 - r.3) * iw[r.1]),
        (r.2, u * r.3 * iw[r.2]),
    ];
    let den: f64 = w.iter().map(|x| x.1).sum();
    (den > 0.0).then(|| w.iter().map(|&(v, x)| x / den * vals[v]).sum())
}

/// Perspective-corrected screen barycentrics over the triangle of the split holding `q` most
/// deeply.
fn triangles_value(poly: &Projected, tris: &[[usize; 3]], vals: &[f64], q: DVec2) -> Option<f64> {
    tris.iter()
        .filter_map(|&tri| {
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
            let tol = INSIDE_TOL_PX / area.abs().sqrt();
            let min = bary.iter().copied().fold(f64::INFINITY, f64::min);
            if min < -tol {
                return None;
            }
            let lam = [0, 1, 2].map(|k| bary[k] * poly.inv_w[tri[k]]);
            let den: f64 = lam.iter().sum();
            (den > 0.0).then(|| {
                (
                    min,
                    (0..3).map(|k| lam[k] / den * vals[tri[k]]).sum::<f64>(),
                )
            })
        })
        .max_by(|x, y| x.0.total_cmp(&y.0))
        .map(|(_, v)| v)
}

/// Distance (px) from `q` to the boundary of the convex polygon `p`, positive inside.
fn inside_distance(p: &[DVec2], q: DVec2) -> f64 {
    let n = p.len();
    let orient = (0..n)
        .map(|k| p[k].perp_dot(p[(k + 1) % n]))
        .sum::<f64>()
        .signum();
    (0..n)
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % n]);
            orient * (b - a).perp_dot(q - a) / (b - a).length()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The saddle square under a camera rolled by `deg`, looking from `offset` (relative to the
/// default view) in both projections.
fn cases() -> Vec<(Camera, bool)> {
    let mut out = Vec::new();
    for perspective in [false, true] {
        let base = scene("saddle-quad", perspective).camera;
        for tilt in [Vec3::ZERO, Vec3::new(0.6, -0.4, 0.0)] {
            for deg in [0.0f32, 10.0, 45.0, 71.0, 135.0, 200.0] {
                let mut cam = base;
                cam.eye += tilt * (base.eye - base.target).length();
                cam.up = Quat::from_axis_angle(cam.forward(), deg.to_radians()) * Vec3::Y;
                let cam = Camera::new(
                    cam.eye,
                    cam.target,
                    cam.up,
                    if perspective {
                        Projection::Perspective { fovy: 0.9 }
                    } else {
                        base.projection
                    },
                    base.near,
                    base.far,
                )
                .unwrap();
                out.push((cam, perspective));
            }
        }
    }
    out
}

#[test]
fn value_at_agrees_with_the_independent_walk_and_barycentrics() {
    let s = scene("saddle-quad", false);
    let mesh = &s.meshes[0];
    let face = mesh.face(0);
    let (w, h) = (s.width, s.height);
    let vp = Viewport {
        width: w,
        height: h,
    };
    let value_sets = [[0.0, 1.0, 0.0, 1.0], [0.2, 0.9, 0.4, 0.7]];
    let mut compared = [0usize; 3];
    for (cam, perspective) in cases() {
        let m = cam.clip_from_world(w, h);
        let clip: Vec<Vec4> = face
            .iter()
            .map(|&v| m * mesh.positions[v as usize].extend(1.0))
            .collect();
        let poly = project(&clip, vp, perspective).unwrap();
        let interp = if perspective {
            Interpolation::Perspective
        } else {
            Interpolation::Affine
        };
        // Points spread over the square in object space, and its centre exactly.
        let corners: Vec<Vec3> = face.iter().map(|&v| mesh.positions[v as usize]).collect();
        let mut points = vec![corners.iter().sum::<Vec3>() / 4.0];
        for i in 0..=8 {
            for j in 0..=8 {
                let (u, v) = (i as f32 / 8.0, j as f32 / 8.0);
                let a = corners[0].lerp(corners[1], u);
                let b = corners[3].lerp(corners[2], u);
                points.push(a.lerp(b, v));
            }
        }
        for p in points {
            let c = m * p.extend(1.0);
            let qs = vp.to_screen(c);
            let q = DVec2::new(qs.x as f64, qs.y as f64);
            let clear = inside_distance(&poly.p, q) > CLEAR_PX;
            for vals in &value_sets {
                for (mi, mode) in [
                    Mode::Scanline,
                    Mode::Triangulated(Diagonal::V0V2),
                    Mode::Triangulated(Diagonal::V1V3),
                ]
                .into_iter()
                .enumerate()
                {
                    let got = value_at(&clip, vals, mode, vp, interp, q);
                    let (want, tol) = match mode {
                        Mode::Scanline => (scanline_value(&poly, vals, q), SCANLINE_TOL),
                        Mode::Triangulated(d) => {
                            let tris: &[[usize; 3]] = match d {
                                Diagonal::V0V2 => &[[0, 1, 2], [0, 2, 3]],
                                Diagonal::V1V3 => &[[0, 1, 3], [1, 2, 3]],
                            };
                            (triangles_value(&poly, tris, vals, q), SNAP_TOL)
                        }
                    };
                    if clear {
                        assert!(got.is_some() && want.is_some(), "{mode:?} at {q}");
                    }
                    if let (Some(g), Some(x)) = (got, want) {
                        assert!((g - x).abs() <= tol, "{mode:?} {vals:?} at {q}: {g} vs {x}");
                        compared[mi] += 1;
                    }
                }
            }
        }
    }
    assert!(compared.iter().all(|&n| n > 1000), "{compared:?}");
}

#[test]
fn the_oracle_gives_the_saddle_closed_form() {
    // docs/model.md §4.4: 0.5 at 0°, 0 or 1 at 45° (the row through the centre passes through
    // two opposite vertices); just below the centre so that the half-open rows are unambiguous.
    let square = |angle: f64| {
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
    };
    let vals = [0.0, 1.0, 0.0, 1.0];
    let q = DVec2::new(100.0, 100.0 + 1e-9);
    assert!((scanline_value(&square(0.0), &vals, q).unwrap() - 0.5).abs() < 1e-9);
    let v45 = scanline_value(&square(std::f64::consts::FRAC_PI_4), &vals, q).unwrap();
    assert!(v45.abs() < 1e-6 || (v45 - 1.0).abs() < 1e-6, "{v45}");
}
