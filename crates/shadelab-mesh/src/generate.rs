//! Mesh generators whose parameters are in their names ("uv-sphere-32x16", "cylinder-16-capped"),
//! each knowing the analytic surface it approximates where one exists, and the registry
//! [`generate`] that parses such names. Invariant: every generated mesh passes
//! [`Mesh::validate`], winds its faces counter-clockwise seen from outside (Newell normal · true
//! outward normal > 0 on every face), has no zero-area face, and carries one normal per vertex.
//!
//! # Conventions
//! - Right-handed, y up. Longitude φ runs from +x towards +z: a point at φ on the unit circle of the
//!   xz plane is `(cos φ, 0, sin φ)`.
//! - Smooth surfaces (sphere, icosphere, cylinder side, cone side, torus) are centred at the origin
//!   with their axis along y; their vertex normals are the analytic normals at the vertices.
//! - The UV sphere has its poles on ±y and closes each pole with triangles (no zero-area quads).
//! - Where the true normal has a crease (cylinder and cone rims, cone apex) vertices are split:
//!   a cap gets its own ring of vertices with the cap's normal; the cone has one apex vertex per
//!   facet, carrying the analytic normal at the facet's mid-longitude (the true normal is undefined
//!   at the apex, and this is the choice that shades the cone smoothly).
//! - Faceted shapes: `cube` shares its 8 corners (so it is a closed manifold and its vertex normals
//!   can be averaged); its stored normals are the corner diagonals `(±1, ±1, ±1)/√3`, the normal
//!   every symmetric weighting gives there. For hard edges, split it with
//!   [`crate::normals::with_crease`]. `corrugated-N` stores `+y` at every vertex: the averaged
//!   normal of the strip (exact at every interior vertex for any weighting, by symmetry, and set
//!   at the two end columns too), which is the lecture's failure: the strip then shades as a flat
//!   plane. The planar patches store their plane's normal.

use glam::Vec3;
use shadelab_core::Mesh;
use std::collections::HashMap;
use std::f32::consts::{PI, TAU};
use thiserror::Error;

/// Largest face count a generator will build (a guard against names that would exhaust memory).
pub const MAX_FACES: usize = 1 << 24;

/// The name forms [`generate`] accepts, for error messages and `--help` texts.
pub const NAME_FORMS: &str = "uv-sphere-SxR, icosphere-K, cylinder-N, cylinder-N-capped, cone-N, \
     cone-N-capped, torus-SxR, cube, plane-NxM, corrugated-N, t-junction-patch, saddle-quad";

/// One example name of each generator (the fixture set uses these).
pub const EXAMPLE_NAMES: &[&str] = &[
    "uv-sphere-32x16",
    "icosphere-3",
    "cylinder-16",
    "cylinder-16-capped",
    "cone-16",
    "torus-32x16",
    "cube",
    "plane-8x8",
    "corrugated-8",
    "t-junction-patch",
    "saddle-quad",
];

/// Relative distance (to the surface's size) within which a point counts as lying on a crease of
/// an [`AnalyticSurface`] (rim, apex), where the normal is undefined. Generous compared with f32
/// rounding of unit-sized coordinates (~1e-7) so that vertices placed on a rim are recognised.
pub const CREASE_REL_TOL: f32 = 1e-5;

/// Torus tube radius as a fraction of the major radius used by `torus-SxR`.
pub const TORUS_MINOR_RADIUS: f32 = 0.25;

/// A generated mesh, its canonical name and the surface it approximates.
#[derive(Clone, Debug, PartialEq)]
pub struct Generated {
    /// Canonical name with the parameters, e.g. `"uv-sphere-32x16"`; [`generate`] accepts it.
    pub name: String,
    /// The mesh, with one normal per vertex (see the module docs for the choice per shape).
    pub mesh: Mesh,
    /// The exact surface the mesh approximates, if it has one (`None` for the cube, the
    /// corrugated strip).
    pub surface: Option<AnalyticSurface>,
}

/// An exact surface with a normal at (almost) every point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnalyticSurface {
    /// Sphere.
    Sphere {
        /// centre
        center: Vec3,
        /// radius
        radius: f32,
    },
    /// Right circular cylinder centred at the origin, from `-height/2` to `height/2` along `axis`.
    Cylinder {
        /// radius
        radius: f32,
        /// length along the axis
        height: f32,
        /// unit axis direction
        axis: Vec3,
        /// whether the two end disks belong to the surface
        capped: bool,
    },
    /// Right circular cone centred at the origin: base disk of `radius` at `-height/2` along
    /// `axis`, apex at `+height/2`.
    Cone {
        /// base radius
        radius: f32,
        /// base-to-apex distance
        height: f32,
        /// unit axis direction (base to apex)
        axis: Vec3,
        /// whether the base disk belongs to the surface
        capped: bool,
    },
    /// Torus centred at the origin around the y axis.
    Torus {
        /// distance from the axis to the tube's centre line
        major: f32,
        /// tube radius
        minor: f32,
    },
    /// The plane `normal · p = offset`.
    Plane {
        /// unit normal
        normal: Vec3,
        /// signed distance of the plane from the origin along `normal`
        offset: f32,
    },
}

impl AnalyticSurface {
    /// The point of the surface closest to `p`, with the outward unit normal there, or `None` if
    /// that point is not unique or has no normal (sphere centre, points on the axis, a rim or
    /// the apex, where the normal has a crease).
    pub fn closest(&self, p: Vec3) -> Option<(Vec3, Vec3)> {
        match *self {
            AnalyticSurface::Sphere { center, radius } => {
                let n = (p - center).try_normalize()?;
                Some((center + radius * n, n))
            }
            AnalyticSurface::Plane { normal, offset } => {
                Some((p - (normal.dot(p) - offset) * normal, normal))
            }
            AnalyticSurface::Torus { major, minor } => {
                let radial = Vec3::new(p.x, 0.0, p.z).try_normalize()?;
                let c = major * radial;
                let n = (p - c).try_normalize()?;
                Some((c + minor * n, n))
            }
            AnalyticSurface::Cylinder {
                radius,
                height,
                axis,
                capped,
            } => {
                let tol = CREASE_REL_TOL * radius.max(height);
                let y = axis.dot(p);
                let rho_v = p - y * axis;
                let rho = rho_v.length();
                let half = 0.5 * height;
                let side = rho_v
                    .try_normalize()
                    .map(|u| (y.clamp(-half, half) * axis + radius * u, u));
                if !capped {
                    // On the open tube the rim is a boundary, not a crease: the radial normal holds.
                    return side;
                }
                let cap_y = if y >= 0.0 { half } else { -half };
                let cap_n = if y >= 0.0 { axis } else { -axis };
                let cap_p = cap_y * axis + rho_v * (radius / rho.max(radius));
                let d_cap = (p - cap_p).length();
                let d_side = side.map_or(f32::INFINITY, |(q, _)| (p - q).length());
                // On the rim both distances agree: the normal is undefined there.
                if (d_cap - d_side).abs() <= tol
                    || (rho - radius).abs() <= tol && (y.abs() - half).abs() <= tol
                {
                    return None;
                }
                if d_cap < d_side {
                    Some((cap_p, cap_n))
                } else {
                    side
                }
            }
            AnalyticSurface::Cone {
                radius,
                height,
                axis,
                capped,
            } => {
                let tol = CREASE_REL_TOL * radius.max(height);
                let y = axis.dot(p);
                let rho_v = p - y * axis;
                let rho = rho_v.length();
                let u = rho_v.try_normalize();
                let half = 0.5 * height;
                // The generator in the (ρ, y) half-plane: base rim B = (r, -h/2) to apex A = (0, h/2).
                let (bx, by) = (radius, -half);
                let (dx, dy) = (-radius, height);
                let len2 = dx * dx + dy * dy;
                let t = (((rho - bx) * dx + (y - by) * dy) / len2).clamp(0.0, 1.0);
                let (qx, qy) = (bx + t * dx, by + t * dy);
                let d_side = ((rho - qx).powi(2) + (y - qy).powi(2)).sqrt();
                let slant_n = |u: Vec3| (height * u + radius * axis).normalize();
                let apex_dist = ((rho).powi(2) + (y - half).powi(2)).sqrt();
                let side = if apex_dist <= tol || t >= 1.0 {
                    None
                } else {
                    u.map(|u| (qy * axis + qx * u, slant_n(u)))
                };
                if !capped {
                    return side;
                }
                let cap_p = -half * axis + rho_v * (radius / rho.max(radius));
                let d_cap = (p - cap_p).length();
                if (d_cap - d_side).abs() <= tol {
                    return None;
                }
                if d_cap < d_side {
                    Some((cap_p, -axis))
                } else {
                    side
                }
            }
        }
    }

    /// The outward unit normal at the surface point closest to `p` (see [`Self::closest`]).
    pub fn normal_at(&self, p: Vec3) -> Option<Vec3> {
        self.closest(p).map(|(_, n)| n)
    }

    /// The surface point closest to `p` (see [`Self::closest`] for when it is `None`).
    pub fn project(&self, p: Vec3) -> Option<Vec3> {
        self.closest(p).map(|(q, _)| q)
    }
}

/// Why a generator name or parameter was refused.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum GenerateError {
    /// The name matches no generator.
    #[error("unknown mesh generator {name:?}; expected one of: {NAME_FORMS}")]
    UnknownName {
        /// the name given
        name: String,
    },
    /// A parameter is missing, not a number, or out of range.
    #[error("mesh generator {name:?}: {message}")]
    BadParameter {
        /// the name given
        name: String,
        /// what was expected
        message: String,
    },
}

fn bad(name: &str, message: impl Into<String>) -> GenerateError {
    GenerateError::BadParameter {
        name: name.to_owned(),
        message: message.into(),
    }
}

/// Build the mesh a generator name describes (see [`NAME_FORMS`]).
///
/// ```
/// let g = shadelab_mesh::generate::generate("uv-sphere-32x16").unwrap();
/// assert_eq!(g.name, "uv-sphere-32x16");
/// assert_eq!(g.mesh.face_count(), 32 * 16);
/// assert!(shadelab_mesh::generate::generate("cylinder-2").is_err());
/// ```
pub fn generate(name: &str) -> Result<Generated, GenerateError> {
    let unknown = || GenerateError::UnknownName {
        name: name.to_owned(),
    };
    let count = |s: &str, what: &str| -> Result<u32, GenerateError> {
        s.parse::<u32>().map_err(|_| {
            bad(
                name,
                format!("{what} must be a whole number, got {s:?} (form: {NAME_FORMS})"),
            )
        })
    };
    let pair = |s: &str, a: &str, b: &str| -> Result<(u32, u32), GenerateError> {
        let (x, y) = s
            .split_once('x')
            .ok_or_else(|| bad(name, format!("expected {a}x{b}, e.g. 32x16, got {s:?}")))?;
        Ok((count(x, a)?, count(y, b)?))
    };
    match name {
        "cube" => return Ok(cube()),
        "t-junction-patch" => return Ok(t_junction_patch()),
        "saddle-quad" => return Ok(saddle_quad()),
        _ => {}
    }
    if let Some(rest) = name.strip_prefix("uv-sphere-") {
        let (s, r) = pair(rest, "segments", "rings")?;
        return uv_sphere(s, r).map_err(|m| bad(name, m));
    }
    if let Some(rest) = name.strip_prefix("icosphere-") {
        return icosphere(count(rest, "subdivisions")?).map_err(|m| bad(name, m));
    }
    if let Some(rest) = name.strip_prefix("cylinder-") {
        let (n, capped) = match rest.strip_suffix("-capped") {
            Some(n) => (n, true),
            None => (rest, false),
        };
        return cylinder(count(n, "facets")?, capped).map_err(|m| bad(name, m));
    }
    if let Some(rest) = name.strip_prefix("cone-") {
        let (n, capped) = match rest.strip_suffix("-capped") {
            Some(n) => (n, true),
            None => (rest, false),
        };
        return cone(count(n, "facets")?, capped).map_err(|m| bad(name, m));
    }
    if let Some(rest) = name.strip_prefix("torus-") {
        let (s, r) = pair(rest, "major segments", "minor segments")?;
        return torus(s, r).map_err(|m| bad(name, m));
    }
    if let Some(rest) = name.strip_prefix("plane-") {
        let (x, y) = pair(rest, "columns", "rows")?;
        return plane_grid(x, y).map_err(|m| bad(name, m));
    }
    if let Some(rest) = name.strip_prefix("corrugated-") {
        return corrugated(count(rest, "facets")?).map_err(|m| bad(name, m));
    }
    Err(unknown())
}

fn at_least(what: &str, v: u32, min: u32) -> Result<(), String> {
    if v < min {
        Err(format!("{what} must be at least {min}, got {v}"))
    } else {
        Ok(())
    }
}

fn face_limit(faces: u64) -> Result<(), String> {
    if faces > MAX_FACES as u64 {
        Err(format!(
            "would build {faces} faces; the limit is {MAX_FACES}"
        ))
    } else {
        Ok(())
    }
}

fn finish(
    name: String,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    faces: &[Vec<u32>],
    surface: Option<AnalyticSurface>,
) -> Generated {
    let mesh = Mesh::new(positions, faces)
        .and_then(|m| m.with_normals(normals))
        .expect("generators build valid meshes");
    Generated {
        name,
        mesh,
        surface,
    }
}

fn on_circle(phi: f32) -> Vec3 {
    Vec3::new(phi.cos(), 0.0, phi.sin())
}

/// UV sphere of radius 1 at the origin, poles on ±y: `segments` ≥ 3 longitudes, `rings` ≥ 2
/// latitude bands; triangles at the poles, quads elsewhere. Name `uv-sphere-{segments}x{rings}`.
pub fn uv_sphere(segments: u32, rings: u32) -> Result<Generated, String> {
    at_least("segments", segments, 3)?;
    at_least("rings", rings, 2)?;
    face_limit(segments as u64 * rings as u64)?;
    let (s, r) = (segments, rings);
    let mut positions = vec![Vec3::Y];
    for k in 1..r {
        let theta = PI * k as f32 / r as f32;
        for j in 0..s {
            let phi = TAU * j as f32 / s as f32;
            positions.push(theta.sin() * on_circle(phi) + theta.cos() * Vec3::Y);
        }
    }
    let south = positions.len() as u32;
    positions.push(-Vec3::Y);
    let v = |k: u32, j: u32| 1 + (k - 1) * s + j % s;
    let mut faces = Vec::with_capacity((s * r) as usize);
    for j in 0..s {
        faces.push(vec![0, v(1, j + 1), v(1, j)]);
    }
    for k in 1..r - 1 {
        for j in 0..s {
            faces.push(vec![v(k, j), v(k, j + 1), v(k + 1, j + 1), v(k + 1, j)]);
        }
    }
    for j in 0..s {
        faces.push(vec![v(r - 1, j), v(r - 1, j + 1), south]);
    }
    let normals = positions.clone();
    Ok(finish(
        format!("uv-sphere-{s}x{r}"),
        positions,
        normals,
        &faces,
        Some(AnalyticSurface::Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        }),
    ))
}

/// Icosphere of radius 1: a regular icosahedron whose triangles are split in four
/// `subdivisions` times, new vertices pushed onto the sphere. Name `icosphere-{subdivisions}`.
pub fn icosphere(subdivisions: u32) -> Result<Generated, String> {
    face_limit(20u64.saturating_mul(4u64.saturating_pow(subdivisions)))?;
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| Vec3::from_array(p).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(tris.len() * 3 / 2);
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let p = (positions[a as usize] + positions[b as usize]).normalize();
                positions.push(p);
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(tris.len() * 4);
        for &[a, b, c] in &tris {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    let normals = positions.clone();
    let faces: Vec<Vec<u32>> = tris.iter().map(|t| t.to_vec()).collect();
    Ok(finish(
        format!("icosphere-{subdivisions}"),
        positions,
        normals,
        &faces,
        Some(AnalyticSurface::Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        }),
    ))
}

/// Cylinder of radius 1 around the y axis from y = −1 to 1, with `facets` ≥ 3 quads around;
/// `capped` adds two `facets`-gons on their own vertices (normals ±y). Name `cylinder-{facets}`
/// or `cylinder-{facets}-capped`.
pub fn cylinder(facets: u32, capped: bool) -> Result<Generated, String> {
    at_least("facets", facets, 3)?;
    face_limit(facets as u64 + 2)?;
    let n = facets;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..n {
        let u = on_circle(TAU * j as f32 / n as f32);
        positions.extend_from_slice(&[u + Vec3::Y, u - Vec3::Y]);
        normals.extend_from_slice(&[u, u]);
    }
    let top = |j: u32| 2 * (j % n);
    let bottom = |j: u32| 2 * (j % n) + 1;
    let mut faces: Vec<Vec<u32>> = (0..n)
        .map(|j| vec![top(j), top(j + 1), bottom(j + 1), bottom(j)])
        .collect();
    if capped {
        let base = positions.len() as u32;
        for j in 0..n {
            let u = on_circle(TAU * j as f32 / n as f32);
            positions.extend_from_slice(&[u + Vec3::Y, u - Vec3::Y]);
            normals.extend_from_slice(&[Vec3::Y, -Vec3::Y]);
        }
        // Increasing longitude winds clockwise seen from +y.
        faces.push((0..n).rev().map(|j| base + 2 * j).collect());
        faces.push((0..n).map(|j| base + 2 * j + 1).collect());
    }
    let name = format!("cylinder-{n}{}", if capped { "-capped" } else { "" });
    Ok(finish(
        name,
        positions,
        normals,
        &faces,
        Some(AnalyticSurface::Cylinder {
            radius: 1.0,
            height: 2.0,
            axis: Vec3::Y,
            capped,
        }),
    ))
}

/// Cone around the y axis: base circle of radius 1 at y = −1, apex at y = 1, `facets` ≥ 3
/// triangles, each with its own apex vertex (see the module docs); `capped` adds the base
/// `facets`-gon on its own vertices (normal −y). Name `cone-{facets}` or `cone-{facets}-capped`.
pub fn cone(facets: u32, capped: bool) -> Result<Generated, String> {
    at_least("facets", facets, 3)?;
    face_limit(facets as u64 + 1)?;
    let n = facets;
    let (radius, height) = (1.0f32, 2.0f32);
    let slant = |phi: f32| (height * on_circle(phi) + radius * Vec3::Y).normalize();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..n {
        let phi = TAU * j as f32 / n as f32;
        positions.push(radius * on_circle(phi) - Vec3::Y);
        normals.push(slant(phi));
    }
    for j in 0..n {
        positions.push(Vec3::Y);
        normals.push(slant(TAU * (j as f32 + 0.5) / n as f32));
    }
    let mut faces: Vec<Vec<u32>> = (0..n).map(|j| vec![n + j, (j + 1) % n, j]).collect();
    if capped {
        let base = positions.len() as u32;
        for j in 0..n {
            positions.push(radius * on_circle(TAU * j as f32 / n as f32) - Vec3::Y);
            normals.push(-Vec3::Y);
        }
        faces.push((0..n).map(|j| base + j).collect());
    }
    let name = format!("cone-{n}{}", if capped { "-capped" } else { "" });
    Ok(finish(
        name,
        positions,
        normals,
        &faces,
        Some(AnalyticSurface::Cone {
            radius,
            height,
            axis: Vec3::Y,
            capped,
        }),
    ))
}

/// Torus around the y axis, major radius 1, minor radius [`TORUS_MINOR_RADIUS`]; `segments` ≥ 3
/// around the axis × `rings` ≥ 3 around the tube, all quads. Name `torus-{segments}x{rings}`.
pub fn torus(segments: u32, rings: u32) -> Result<Generated, String> {
    at_least("major segments", segments, 3)?;
    at_least("minor segments", rings, 3)?;
    face_limit(segments as u64 * rings as u64)?;
    let (major, minor) = (1.0f32, TORUS_MINOR_RADIUS);
    let mut positions = Vec::with_capacity((segments * rings) as usize);
    let mut normals = Vec::with_capacity(positions.capacity());
    for i in 0..segments {
        let u = on_circle(TAU * i as f32 / segments as f32);
        for j in 0..rings {
            let theta = TAU * j as f32 / rings as f32;
            let n = theta.cos() * u + theta.sin() * Vec3::Y;
            positions.push(major * u + minor * n);
            normals.push(n);
        }
    }
    let v = |i: u32, j: u32| (i % segments) * rings + j % rings;
    let mut faces = Vec::with_capacity((segments * rings) as usize);
    for i in 0..segments {
        for j in 0..rings {
            faces.push(vec![v(i, j), v(i, j + 1), v(i + 1, j + 1), v(i + 1, j)]);
        }
    }
    Ok(finish(
        format!("torus-{segments}x{rings}"),
        positions,
        normals,
        &faces,
        Some(AnalyticSurface::Torus { major, minor }),
    ))
}

/// The cube [−1, 1]³: 8 shared corners, 6 quads; vertex normals are the corner diagonals (see
/// the module docs). Name `cube`.
pub fn cube() -> Generated {
    let positions: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 != 0 { 1.0 } else { -1.0 },
                if i & 2 != 0 { 1.0 } else { -1.0 },
                if i & 4 != 0 { 1.0 } else { -1.0 },
            )
        })
        .collect();
    // Corner index bits: 1 = +x, 2 = +y, 4 = +z. Each quad is CCW seen from outside.
    let faces = vec![
        vec![1, 3, 7, 5], // +x
        vec![0, 4, 6, 2], // −x
        vec![2, 6, 7, 3], // +y
        vec![0, 1, 5, 4], // −y
        vec![4, 5, 7, 6], // +z
        vec![0, 2, 3, 1], // −z
    ];
    let normals = positions.iter().map(|p| p.normalize()).collect();
    finish("cube".into(), positions, normals, &faces, None)
}

/// Grid of `cols` × `rows` quads covering [−1, 1]² in the z = 0 plane, facing +z (towards a
/// camera on the +z axis). Name `plane-{cols}x{rows}`.
pub fn plane_grid(cols: u32, rows: u32) -> Result<Generated, String> {
    at_least("columns", cols, 1)?;
    at_least("rows", rows, 1)?;
    face_limit(cols as u64 * rows as u64)?;
    let mut positions = Vec::with_capacity(((cols + 1) * (rows + 1)) as usize);
    for j in 0..=rows {
        for i in 0..=cols {
            positions.push(Vec3::new(
                -1.0 + 2.0 * i as f32 / cols as f32,
                -1.0 + 2.0 * j as f32 / rows as f32,
                0.0,
            ));
        }
    }
    let v = |i: u32, j: u32| j * (cols + 1) + i;
    let mut faces = Vec::with_capacity((cols * rows) as usize);
    for j in 0..rows {
        for i in 0..cols {
            faces.push(vec![v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    let normals = vec![Vec3::Z; positions.len()];
    Ok(finish(
        format!("plane-{cols}x{rows}"),
        positions,
        normals,
        &faces,
        Some(AnalyticSurface::Plane {
            normal: Vec3::Z,
            offset: 0.0,
        }),
    ))
}

/// Corrugated (zig-zag) strip: `facets` ≥ 2 quads across x ∈ [−1, 1], each spanning z ∈ [−1, 1],
/// alternately rising and falling at 45° (ridge height = facet width 2/`facets`), so facet normals
/// alternate between (−1, 1, 0)/√2 and (1, 1, 0)/√2. Every stored vertex normal is +y (see the
/// module docs): the averaged normals are all parallel. Name `corrugated-{facets}`.
pub fn corrugated(facets: u32) -> Result<Generated, String> {
    at_least("facets", facets, 2)?;
    face_limit(facets as u64)?;
    let n = facets;
    let dx = 2.0 / n as f32;
    let mut positions = Vec::new();
    for k in 0..=n {
        let x = -1.0 + dx * k as f32;
        let y = if k % 2 == 1 { dx } else { 0.0 };
        positions.extend_from_slice(&[Vec3::new(x, y, 1.0), Vec3::new(x, y, -1.0)]);
    }
    let front = |k: u32| 2 * k;
    let back = |k: u32| 2 * k + 1;
    let faces: Vec<Vec<u32>> = (0..n)
        .map(|k| vec![front(k), front(k + 1), back(k + 1), back(k)])
        .collect();
    let normals = vec![Vec3::Y; positions.len()];
    Ok(finish(
        format!("corrugated-{n}"),
        positions,
        normals,
        &faces,
        None,
    ))
}

/// Index of the T-vertex of [`t_junction_patch`] (it lies on the large quad's edge 1–2 at t = ½).
pub const T_JUNCTION_VERTEX: u32 = 6;

/// The lecture's shared-vertex figure in the z = 0 plane, facing +z: one large quad
/// [0, 1] × [0, 2] beside two small ones [1, 2] × [0, 1] and [1, 2] × [1, 2]. The small quads'
/// shared vertex (1, 1, 0) (index [`T_JUNCTION_VERTEX`]) lies on the large quad's edge from
/// vertex 1 (1, 0, 0) to vertex 2 (1, 2, 0) at t = ½ but is not its vertex. Name
/// `t-junction-patch`.
pub fn t_junction_patch() -> Generated {
    let positions: Vec<Vec3> = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 2.0],
        [0.0, 2.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [2.0, 2.0],
    ]
    .iter()
    .map(|&[x, y]| Vec3::new(x, y, 0.0))
    .collect();
    let faces = vec![vec![0, 1, 2, 3], vec![1, 4, 5, 6], vec![6, 5, 7, 2]];
    let normals = vec![Vec3::Z; positions.len()];
    finish(
        "t-junction-patch".into(),
        positions,
        normals,
        &faces,
        Some(AnalyticSurface::Plane {
            normal: Vec3::Z,
            offset: 0.0,
        }),
    )
}

/// The unit square [0, 1]² in the z = 0 plane, facing +z, as one quad with `scalars`
/// (0, 1, 0, 1) at its corners (0,0), (1,0), (1,1), (0,1): the saddle of the rotation-dependence
/// closed form. Name `saddle-quad`.
pub fn saddle_quad() -> Generated {
    let positions = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let mut g = finish(
        "saddle-quad".into(),
        positions,
        vec![Vec3::Z; 4],
        &[vec![0, 1, 2, 3]],
        Some(AnalyticSurface::Plane {
            normal: Vec3::Z,
            offset: 0.0,
        }),
    );
    g.mesh = g
        .mesh
        .with_scalars(vec![0.0, 1.0, 0.0, 1.0])
        .expect("four scalars for four vertices");
    g
}
