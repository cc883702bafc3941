//! The Mach-band criterion along the equator row, predicted from the mesh and measured on the
//! renders.
//!
//! The sphere is seen from a direction in its equatorial plane, orthographic, lit from the
//! viewer (Lambertian, no ambient): the image row through the centre runs along the equator
//! ring, where both interpolations are one-dimensional. Between projected equator vertices k and
//! k + 1 Gouraud shading is the straight line between their intensities max(0, n_k·L)
//! (orthographic: screen-linear is object-linear). The meridian edges cross that row at right angles (the
//! meridians are vertical where they meet the equator), so the lateral-inhibition model acts
//! across them in one dimension: the perceived band of a profile A is `perceive_1d(A) − A`.
//!
//! The criterion is the band the slope jumps of Gouraud shading add to the band of the smooth
//! sphere, relative to the intensity: max |(P(G) − G) − (P(S) − S)| / G over the pixels within
//! r/2 of the centre (G > [`MIN_INTENSITY`]), with G the Gouraud row and S = √(1 − u²) the exact
//! sphere's (u the distance from the centre in radii). The smooth sphere's curvature makes a band
//! of its own (the model's second moment times I''); Gouraud concentrates that curvature at the
//! vertices, and the excess is the Mach band of its slope jumps. [`predict_row`] evaluates G at
//! the pixel centres from the mesh (no image); the verification takes it from the rendered row.
//! The two apply the same model to the same row, so they differ only by the renderer's f32
//! arithmetic: their agreement checks the interpolation, and the worst case over where the
//! vertices fall is taken by turning the view about the axis through a segment ([`TURNS`]).
//! (Phong shading is not the reference: on a coarse mesh its normalised mix of two normals has
//! slope jumps at the vertices too, and Gouraud's excess over it can shrink as N falls.)
//!
//! Conditions: the equator row of the view from the equatorial plane; the 2-D response also sees
//! the equator ring's own slope jump (along the row) and the diagonals of the quads, which this
//! one-dimensional criterion does not include.

use analyze_mach_bands::{Inhibition, perceive_1d};
use glam::Vec3;
use shadelab_core::{Camera, Mesh};

/// Fractions of a segment Δθ by which the view is turned about the axis; the criterion is the
/// worst over them (where the equator vertices fall relative to the view centre).
pub const TURNS: [f64; 4] = [0.0, 0.25, 0.5, 0.75];

/// Rows below this intensity are left out of the relative band (near the terminator the band
/// relative to a vanishing intensity is not a contrast the eye judges by Weber's law).
pub const MIN_INTENSITY: f64 = 0.05;

/// The Gouraud intensities at the pixel centres of the centre row of a `width`-pixel image of
/// `mesh` seen by `camera`, lit from `to_light`, evaluated from the mesh. Pixels off the equator
/// polygon are background (0).
pub fn predict_row(mesh: &Mesh, camera: &Camera, to_light: Vec3, width: u32) -> Vec<f64> {
    let mut ring: Vec<(f64, usize)> = mesh
        .positions
        .iter()
        .enumerate()
        .filter(|(_, p)| p.y.abs() < 1e-6)
        .map(|(i, p)| ((p.z as f64).atan2(p.x as f64), i))
        .collect();
    ring.sort_by(|a, b| a.0.total_cmp(&b.0));
    let l = to_light.normalize().as_dvec3();
    let to_eye = camera.to_viewer(Vec3::ZERO).as_dvec3();
    let mut g = vec![0.0; width as usize];
    let k = ring.len();
    for s in 0..k {
        let (ia, ib) = (ring[s].1, ring[(s + 1) % k].1);
        let (pa, pb) = (mesh.positions[ia], mesh.positions[ib]);
        // Only the front half of the ring is seen.
        if (pa + pb).as_dvec3().dot(to_eye) <= 0.0 {
            continue;
        }
        let (Some(sa), Some(sb)) = (
            camera.screen_from_world(pa, width, width),
            camera.screen_from_world(pb, width, width),
        ) else {
            continue;
        };
        let (xa, xb) = (sa.x as f64, sb.x as f64);
        let (na, nb) = (mesh.normals[ia].as_dvec3(), mesh.normals[ib].as_dvec3());
        let (ga, gb) = (na.dot(l).max(0.0), nb.dot(l).max(0.0));
        let (lo, hi) = (xa.min(xb), xa.max(xb));
        for j in 0..width as usize {
            let x = j as f64 + 0.5;
            if x < lo || x >= hi || hi - lo <= 0.0 {
                continue;
            }
            let t = (x - xa) / (xb - xa);
            g[j] = ga + t * (gb - ga);
        }
    }
    g
}

/// The exact sphere's intensity along the centre row, lit from the viewer: √(1 − u²) at a pixel
/// centre u radii from the image centre, 0 beyond the outline.
pub fn smooth_row(width: u32, radius_px: f64) -> Vec<f64> {
    let c = width as f64 / 2.0;
    (0..width)
        .map(|j| {
            let u = (j as f64 + 0.5 - c) / radius_px;
            (1.0 - u * u).max(0.0).sqrt()
        })
        .collect()
}

/// The criterion on one row: max |(P(G) − G) − (P(S) − S)| / G over the pixels within
/// `radius_px / 2` of the image centre with G > [`MIN_INTENSITY`], S the [`smooth_row`].
pub fn relative_excess(g: &[f64], radius_px: f64, model: &Inhibition, ppd: f64) -> f64 {
    let smooth = smooth_row(g.len() as u32, radius_px);
    let pg = perceive_1d(g, model, ppd);
    let pp = perceive_1d(&smooth, model, ppd);
    let c = g.len() as f64 / 2.0;
    let mut worst: f64 = 0.0;
    for j in 0..g.len() {
        let x = j as f64 + 0.5;
        if (x - c).abs() > radius_px / 2.0 || g[j] <= MIN_INTENSITY {
            continue;
        }
        let excess = (pg[j] - g[j]) - (pp[j] - smooth[j]);
        worst = worst.max(excess.abs() / g[j]);
    }
    worst
}
