//! The Mach-band criterion on one image row for any mesh: Gouraud evaluated along the row from the
//! mesh (no image), and the smooth surface's row as a sum of bumps `peak √(1 − u²)`.
//!
//! [`predict_row`] intersects the centre row of an orthographic view with every front-facing fan
//! triangle of the mesh on screen and interpolates the Lambertian vertex intensities
//! max(0, n·L) along each intersection (orthographic: screen-linear is object-linear), keeping the
//! nearest intersection at each pixel centre (eye depth interpolated the same way). It is the
//! 1-D version of the sphere's equator row (`equator`) for meshes whose row is not one vertex
//! ring: a cone's row crosses its slanted edges, and a torus seen from the side has its far tube
//! behind the near one.

use analyze_mach_bands::{Inhibition, perceive_1d};
use glam::{DVec2, Vec3};
use shadelab_core::{Camera, Mesh};

/// One smooth bump of the exact surface's row: `peak √(1 − ((x − centre)/radius)²)` for
/// |x − centre| < radius (pixels from the image centre).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    /// Centre, pixels from the image centre along the row (signed).
    pub centre_px: f64,
    /// Half-width, pixels.
    pub radius_px: f64,
    /// Intensity at the centre.
    pub peak: f64,
}

/// The Gouraud intensities (Lambertian, light along `to_light`, no ambient, clamped to [0, 1] as
/// the renderer clamps) at the pixel centres of the centre row of a `width`×`height` image of
/// `mesh` seen orthographically by `camera`, evaluated from the mesh. Uncovered pixels are 0.
pub fn predict_row(
    mesh: &Mesh,
    camera: &Camera,
    to_light: Vec3,
    width: u32,
    height: u32,
) -> Vec<f64> {
    let l = to_light.normalize().as_dvec3();
    let to_eye = camera.to_viewer(Vec3::ZERO);
    let yc = height as f64 / 2.0;
    let mut g = vec![0.0; width as usize];
    let mut depth = vec![f64::INFINITY; width as usize];
    for (f, face) in mesh.faces().enumerate() {
        if mesh.face_normal_unnormalized(f).dot(to_eye) <= 0.0 {
            continue;
        }
        for k in 1..face.len() - 1 {
            let tri = [face[0], face[k], face[k + 1]];
            let mut v = [(DVec2::ZERO, 0.0f64, 0.0f64); 3];
            let mut ok = true;
            for (slot, &i) in v.iter_mut().zip(&tri) {
                let p = mesh.positions[i as usize];
                let Some(s) = camera.screen_from_world(p, width, height) else {
                    ok = false;
                    break;
                };
                let n = mesh.normals[i as usize].as_dvec3();
                *slot = (
                    DVec2::new(s.x as f64, s.y as f64),
                    n.dot(l).clamp(0.0, 1.0),
                    camera.eye_depth(p) as f64,
                );
            }
            if !ok {
                continue;
            }
            // Where the row meets the triangle's sides: (x, value, depth).
            let mut hits: Vec<(f64, f64, f64)> = Vec::with_capacity(4);
            for e in 0..3 {
                let (a, b) = (v[e], v[(e + 1) % 3]);
                let (ya, yb) = (a.0.y - yc, b.0.y - yc);
                if ya == 0.0 && yb == 0.0 {
                    hits.push((a.0.x, a.1, a.2));
                    hits.push((b.0.x, b.1, b.2));
                } else if ya * yb <= 0.0 && ya != yb {
                    let t = ya / (ya - yb);
                    hits.push((
                        a.0.x + t * (b.0.x - a.0.x),
                        a.1 + t * (b.1 - a.1),
                        a.2 + t * (b.2 - a.2),
                    ));
                }
            }
            if hits.len() < 2 {
                continue;
            }
            let lo = hits.iter().copied().min_by(|p, q| p.0.total_cmp(&q.0));
            let hi = hits.iter().copied().max_by(|p, q| p.0.total_cmp(&q.0));
            let (Some(lo), Some(hi)) = (lo, hi) else {
                continue;
            };
            if hi.0 - lo.0 <= 0.0 {
                continue;
            }
            let first = (lo.0 - 0.5).ceil().max(0.0) as usize;
            for j in first..width as usize {
                let x = j as f64 + 0.5;
                if x > hi.0 {
                    break;
                }
                let t = (x - lo.0) / (hi.0 - lo.0);
                let z = lo.2 + t * (hi.2 - lo.2);
                if z < depth[j] {
                    depth[j] = z;
                    g[j] = lo.1 + t * (hi.1 - lo.1);
                }
            }
        }
    }
    g
}

/// The smooth surface's row: the sum of `bumps` at the pixel centres of a `width`-pixel row.
pub fn smooth_row(width: usize, bumps: &[Bump]) -> Vec<f64> {
    let c = width as f64 / 2.0;
    (0..width)
        .map(|j| {
            let x = j as f64 + 0.5 - c;
            bumps
                .iter()
                .map(|b| {
                    let u = (x - b.centre_px) / b.radius_px;
                    b.peak * (1.0 - u * u).max(0.0).sqrt()
                })
                .sum()
        })
        .collect()
}

/// The criterion on one row: max |(P(G) − G) − (P(S) − S)| / G over the pixels within half a
/// bump's radius of its centre with G > [`crate::equator::MIN_INTENSITY`], S the [`smooth_row`]
/// of `bumps` and P the 1-D lateral-inhibition model.
pub fn relative_excess(g: &[f64], bumps: &[Bump], model: &Inhibition, ppd: f64) -> f64 {
    let smooth = smooth_row(g.len(), bumps);
    let pg = perceive_1d(g, model, ppd);
    let ps = perceive_1d(&smooth, model, ppd);
    let c = g.len() as f64 / 2.0;
    let mut worst: f64 = 0.0;
    for j in 0..g.len() {
        let x = j as f64 + 0.5 - c;
        let inside = bumps
            .iter()
            .any(|b| (x - b.centre_px).abs() <= b.radius_px / 2.0);
        if !inside || g[j] <= crate::equator::MIN_INTENSITY {
            continue;
        }
        let excess = (pg[j] - g[j]) - (ps[j] - smooth[j]);
        worst = worst.max(excess.abs() / g[j]);
    }
    worst
}
