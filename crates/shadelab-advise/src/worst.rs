//! Where a UV sphere is worst: the face whose plane lies nearest the centre.
//!
//! Every vertex of `uv-sphere-N×R` lies on the unit sphere, so each face is inscribed in a small
//! circle of the sphere, and the plane of that circle is at distance d = cos δ from the centre,
//! δ the angular circumradius of the face. Two artifacts are worst at the face with the smallest
//! d:
//!
//! - **Silhouette.** Seen orthographically from a direction v, the outline of the convex mesh is
//!   the projection of the polytope; in the image direction u (u ⊥ v) it reaches its support
//!   h(u) = max over vertices of p·u, and the true outline is the circle of radius 1. Over every
//!   view and every u the smallest support is the distance of the nearest face plane, d_min,
//!   reached when the view lies in that face's plane (u its normal). The worst deviation over all
//!   views is therefore r(1 − d_min) px, not the r(1 − cos(π/N)) of the view along the axis.
//! - **Highlight.** With the light at the viewer, the Phong term at a normal α from the mirror
//!   normal is cos^n(2α); Gouraud's peak is the term at the nearest vertex normal. The direction
//!   farthest from every vertex normal is the circumcentre of a face, the face's plane normal,
//!   at δ = acos(d) from its corners, so the worst loss is 1 − cos^n(2 acos d_min).
//!
//! For N ≥ [`CLOSED_FORM_MIN_N`] the nearest face plane is that of a quad touching the equator
//! ring (latitudes 0 and Δφ = π/R, longitudes ±Δθ/2 with Δθ = 2π/N): by symmetry its normal is
//! (a, b) in the meridian plane through its centre, and the plane through its four corners gives
//! b/a = cos(Δθ/2) tan(Δφ/2), so
//!
//! ```text
//! d_min = cos(Δθ/2) / √(1 + cos²(Δθ/2) tan²(Δφ/2))
//! ```
//!
//! which for Δφ = Δθ = 2π/N is cos(π/N)/√(1 + sin²(π/N)) = 1 − (π/N)² + O(N⁻⁴), the same to
//! second order as cos²(π/N): twice the sagitta of the view along the axis. Quads at latitude φ
//! are narrower (their longitude chord shrinks as cos φ) and the pole triangles are thinner, so
//! they lie farther from the centre. [`nearest_face`] finds the face on the mesh itself, and the
//! tests check the closed form against it.

use glam::DVec3;
use std::f64::consts::PI;

/// Smallest N for which the closed form [`closed_form_cos`] is the mesh's nearest face plane (it
/// is checked against [`nearest_face`] from here to the largest N advised).
pub const CLOSED_FORM_MIN_N: u32 = 8;

/// Rings of the advised sphere for N segments (even: a ring of vertices on the equator).
pub fn rings_for(n: u32) -> u32 {
    analyze_highlights::sweep::rings_for(n)
}

/// d_min of `uv-sphere-N×R` with R = [`rings_for`]`(N)`, from the closed form above.
pub fn closed_form_cos(n: u32) -> f64 {
    let dtheta = 2.0 * PI / n as f64;
    let dphi = PI / rings_for(n) as f64;
    let c = (dtheta / 2.0).cos();
    c / (1.0 + (c * (dphi / 2.0).tan()).powi(2)).sqrt()
}

/// The face of `mesh` (vertices on the unit sphere) whose plane lies nearest the centre: its
/// index, the plane's unit normal (Newell's, pointing outward) and its distance d.
pub fn nearest_face(mesh: &shadelab_core::Mesh) -> (usize, DVec3, f64) {
    let mut best = (0usize, DVec3::Z, f64::INFINITY);
    for (f, face) in mesh.faces().enumerate() {
        let p: Vec<DVec3> = face
            .iter()
            .map(|&i| mesh.positions[i as usize].as_dvec3())
            .collect();
        let Some((n, d)) = outward_plane(&p) else {
            continue;
        };
        if d < best.2 {
            best = (f, n, d);
        }
    }
    best
}

/// The plane through the points `p` (Newell's normal), turned to face away from the origin: its
/// unit normal and the points' mean distance along it; `None` when the points span no area.
pub fn outward_plane(p: &[DVec3]) -> Option<(DVec3, f64)> {
    let mut n = DVec3::ZERO;
    for k in 0..p.len() {
        let (a, b) = (p[k], p[(k + 1) % p.len()]);
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    let n = n.normalize_or_zero();
    if n == DVec3::ZERO {
        return None;
    }
    let d = p.iter().map(|q| q.dot(n)).sum::<f64>() / p.len() as f64;
    Some(if d < 0.0 { (-n, -d) } else { (n, d) })
}

/// `k` view directions spread evenly over the sphere (the golden-angle spiral).
pub fn spread_directions(k: usize) -> Vec<DVec3> {
    let golden = PI * (3.0 - 5f64.sqrt());
    (0..k)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f64 + 0.5) / k as f64;
            let s = (1.0 - y * y).sqrt();
            let a = golden * i as f64;
            DVec3::new(s * a.cos(), y, s * a.sin())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_is_the_nearest_face_plane_of_the_mesh() {
        for n in (CLOSED_FORM_MIN_N..=256).chain([300, 512, 777, 1024]) {
            let g = shadelab_mesh::generate::uv_sphere(n, rings_for(n)).unwrap();
            let (_, _, d) = nearest_face(&g.mesh);
            let c = closed_form_cos(n);
            // The mesh is stored in f32: its vertices are off the unit sphere by ~6e-8.
            assert!((d - c).abs() < 3e-7, "N = {n}: mesh {d}, closed form {c}");
        }
    }

    #[test]
    fn worst_sagitta_is_about_twice_the_axial_one() {
        for n in [16u32, 36, 64, 256] {
            let a = PI / n as f64;
            let worst = 1.0 - closed_form_cos(n);
            let axial = 1.0 - a.cos();
            let ratio = worst / axial;
            assert!((ratio - 2.0).abs() < 0.1, "N = {n}: ratio {ratio}");
            // Same to second order as 1 − cos²(π/N).
            let sq = 1.0 - a.cos().powi(2);
            assert!(
                (worst - sq).abs() < 2.0 * a.powi(4),
                "N = {n}: {worst} vs {sq}"
            );
        }
    }

    #[test]
    fn spread_directions_are_unit_and_cover_both_hemispheres() {
        let d = spread_directions(12);
        assert_eq!(d.len(), 12);
        assert!(d.iter().all(|v| (v.length() - 1.0).abs() < 1e-12));
        assert!(d.iter().any(|v| v.y > 0.5) && d.iter().any(|v| v.y < -0.5));
    }
}
