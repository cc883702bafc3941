//! The polygon mesh the renderer draws: single-indexed vertices (position, optional normal, optional
//! scalar attribute) and faces that keep quads and n-gons. Invariant: a mesh built by
//! [`Mesh::new`] has finite positions, in-range indices and faces of at least three vertices.

use glam::{DVec3, Vec3};
use thiserror::Error;

/// Why a mesh is invalid.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MeshError {
    /// A coordinate is NaN or infinite.
    #[error("vertex {index} has a non-finite coordinate {value:?}")]
    NonFiniteVertex {
        /// vertex index
        index: usize,
        /// its position
        value: [f32; 3],
    },
    /// A normal is NaN or infinite.
    #[error("normal {index} is not finite")]
    NonFiniteNormal {
        /// vertex index
        index: usize,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {index}, but the mesh has {count} vertices")]
    IndexOutOfRange {
        /// face index
        face: usize,
        /// offending vertex index
        index: u32,
        /// number of vertices
        count: usize,
    },
    /// A face has fewer than 3 vertices.
    #[error("face {face} has {len} vertices; a face needs at least 3")]
    ShortFace {
        /// face index
        face: usize,
        /// its vertex count
        len: usize,
    },
    /// Per-vertex arrays have the wrong length.
    #[error("{what} has {got} entries, expected one per vertex ({expected})")]
    AttributeLength {
        /// which array
        what: &'static str,
        /// its length
        got: usize,
        /// vertex count
        expected: usize,
    },
    /// The mesh has no faces.
    #[error("the mesh has no faces")]
    Empty,
}

/// A polygon mesh. Faces are stored flat: face `f` is `indices[offsets[f]..offsets[f + 1]]`,
/// counter-clockwise seen from outside.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions (object space).
    pub positions: Vec<Vec3>,
    /// Vertex normals, one per vertex, or empty (then the renderer uses face normals).
    pub normals: Vec<Vec3>,
    /// Optional scalar attribute per vertex, interpolated into [`crate::Framebuffer::scalar`].
    pub scalars: Vec<f32>,
    /// Concatenated face vertex indices.
    pub indices: Vec<u32>,
    /// Face start offsets into `indices`; `offsets.len() == face_count + 1`, `offsets[0] == 0`.
    pub offsets: Vec<u32>,
}

impl Mesh {
    /// A validated mesh from positions and polygon faces.
    pub fn new(positions: Vec<Vec3>, faces: &[Vec<u32>]) -> Result<Self, MeshError> {
        let mut indices = Vec::with_capacity(faces.iter().map(Vec::len).sum());
        let mut offsets = Vec::with_capacity(faces.len() + 1);
        offsets.push(0);
        for f in faces {
            indices.extend_from_slice(f);
            offsets.push(indices.len() as u32);
        }
        let m = Self {
            positions,
            normals: Vec::new(),
            scalars: Vec::new(),
            indices,
            offsets,
        };
        m.validate()?;
        Ok(m)
    }

    /// A validated triangle mesh.
    pub fn from_triangles(positions: Vec<Vec3>, tris: &[[u32; 3]]) -> Result<Self, MeshError> {
        let indices: Vec<u32> = tris.iter().flatten().copied().collect();
        let offsets = (0..=tris.len() as u32).map(|i| 3 * i).collect();
        let m = Self {
            positions,
            normals: Vec::new(),
            scalars: Vec::new(),
            indices,
            offsets,
        };
        m.validate()?;
        Ok(m)
    }

    /// Attach vertex normals (checked for length and finiteness).
    pub fn with_normals(mut self, normals: Vec<Vec3>) -> Result<Self, MeshError> {
        self.normals = normals;
        self.validate()?;
        Ok(self)
    }

    /// Attach a scalar attribute per vertex.
    pub fn with_scalars(mut self, scalars: Vec<f32>) -> Result<Self, MeshError> {
        self.scalars = scalars;
        self.validate()?;
        Ok(self)
    }

    /// Check every invariant stated in the module docs.
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        for (index, p) in self.positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(MeshError::NonFiniteVertex {
                    index,
                    value: p.to_array(),
                });
            }
        }
        if !self.normals.is_empty() && self.normals.len() != n {
            return Err(MeshError::AttributeLength {
                what: "normals",
                got: self.normals.len(),
                expected: n,
            });
        }
        if let Some(index) = self.normals.iter().position(|v| !v.is_finite()) {
            return Err(MeshError::NonFiniteNormal { index });
        }
        if !self.scalars.is_empty() && self.scalars.len() != n {
            return Err(MeshError::AttributeLength {
                what: "scalars",
                got: self.scalars.len(),
                expected: n,
            });
        }
        if self.offsets.len() < 2 {
            return Err(MeshError::Empty);
        }
        for face in 0..self.face_count() {
            let f = self.face(face);
            if f.len() < 3 {
                return Err(MeshError::ShortFace { face, len: f.len() });
            }
            if let Some(&index) = f.iter().find(|&&i| i as usize >= n) {
                return Err(MeshError::IndexOutOfRange {
                    face,
                    index,
                    count: n,
                });
            }
        }
        Ok(())
    }

    /// Number of faces.
    #[inline]
    pub fn face_count(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Vertex indices of face `f`.
    #[inline]
    pub fn face(&self, f: usize) -> &[u32] {
        &self.indices[self.offsets[f] as usize..self.offsets[f + 1] as usize]
    }

    /// Iterator over faces.
    pub fn faces(&self) -> impl Iterator<Item = &[u32]> + '_ {
        (0..self.face_count()).map(move |f| self.face(f))
    }

    /// Number of triangles a fan triangulation gives.
    pub fn triangle_count(&self) -> usize {
        self.faces().map(|f| f.len() - 2).sum()
    }

    /// Newell's normal of face `f` (robust for non-planar polygons), unnormalised: its length is
    /// twice the polygon's area for planar faces.
    pub fn face_normal_unnormalized(&self, f: usize) -> Vec3 {
        let face = self.face(f);
        let mut n = Vec3::ZERO;
        // Newell's method relative to the first vertex, for precision far from the origin.
        let o = self.positions[face[0] as usize];
        for k in 0..face.len() {
            let a = self.positions[face[k] as usize] - o;
            let b = self.positions[face[(k + 1) % face.len()] as usize] - o;
            n += a.cross(b);
        }
        n
    }

    /// Whether face `f` has zero area by [`zero_area`] (positions taken to f64).
    pub fn is_zero_area(&self, f: usize) -> bool {
        let (p, local) = self.face_in_f64(f);
        zero_area(&p, &local, newell(&p, &local))
    }

    /// Face `f` on its own: its corners' positions in f64 and the indices `0..len` into them.
    fn face_in_f64(&self, f: usize) -> (Vec<DVec3>, Vec<u32>) {
        let face = self.face(f);
        let p = face
            .iter()
            .map(|&i| self.positions[i as usize].as_dvec3())
            .collect();
        (p, (0..face.len() as u32).collect())
    }

    /// Axis-aligned bounds (min, max), or `None` for a mesh with no vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }
}

/// A face counts as zero-area when its Newell normal `|n|` (twice its area) is at most this times
/// `L (L + R)`, with `L` its longest edge and `R` the largest distance of a corner from its first
/// corner (the face's local origin): a face whose height is below a few f32 ULPs of its own size
/// gets its direction from rounding as soon as its corners are computed in f32 at that scale (a
/// transform, the camera's view), so it is a sliver with no direction. Both lengths are the face's
/// own, so the test is invariant under translation (a mesh far from the origin keeps its faces)
/// and scale.
pub const ZERO_AREA_REL: f64 = 8.0 * f32::EPSILON as f64;

/// Newell normal in f64 of the face `face` (indices into `p`), relative to its first vertex,
/// unnormalised (twice the area for a planar face).
#[inline]
pub fn newell(p: &[DVec3], face: &[u32]) -> DVec3 {
    newell_by(face.len(), |k| p[face[k] as usize])
}

/// [`newell`] of the polygon whose `k`-th of `len` corners is at `pos(k)`.
fn newell_by(len: usize, pos: impl Fn(usize) -> DVec3) -> DVec3 {
    let o = pos(0);
    let mut n = DVec3::ZERO;
    for k in 1..len - 1 {
        n += (pos(k) - o).cross(pos(k + 1) - o);
    }
    n
}

/// The zero-area rule of the mesh tools (normals, topology, lint): face `face` (indices into `p`)
/// with Newell normal `n` ([`newell`], taken about the first corner) has zero area when
/// `|n| ≤ ZERO_AREA_REL · L (L + R)` ([`ZERO_AREA_REL`]: `L` the longest edge, `R` the largest
/// distance from the first corner). Such a face has no reliable direction and is left out of
/// vertex normals. Only differences of positions enter, so translating the mesh (to 10⁶, say)
/// changes no verdict beyond the rounding of its f32 positions there.
///
/// The renderer's skip is a different test on purpose: it drops a face (counted in
/// `RenderStats::zero_area_faces`), or a fan triangle of it, when its f32 normal
/// ([`Mesh::face_normal_unnormalized`], or the triangle's cross product) cannot be normalised
/// (`illum::unit_normal`: |n|² ≤ 1e-30 or not finite), because it needs a facet normal to shade;
/// it does not judge slivers. A sliver zero-area here but not there is still drawn: it covers at
/// most a few centres along its length, and dropping it could open a crack between its
/// neighbours on screen. Every face the renderer skips on a mesh of ordinary scale (edges ≳ 1e-4)
/// is zero-area here too.
#[inline]
pub fn zero_area(p: &[DVec3], face: &[u32], n: DVec3) -> bool {
    let o = p[face[0] as usize];
    let mut l2 = 0.0f64;
    let mut r2 = 0.0f64;
    let mut prev = p[face[face.len() - 1] as usize];
    for &i in face {
        let q = p[i as usize];
        l2 = l2.max((q - prev).length_squared());
        r2 = r2.max((q - o).length_squared());
        prev = q;
    }
    let l = l2.sqrt();
    n.length() <= ZERO_AREA_REL * l * (l + r2.sqrt())
}

/// A polygon corner whose turn `|a × b| · sign` (edges in, out, against the polygon's Newell
/// normal) is within this fraction of `|a| |b|` of straight counts as straight, not reflex: the
/// collinear corners of a face split at a T-junction, or rounding of f32 positions at the face's
/// own scale (the reason of [`ZERO_AREA_REL`]), do not make a polygon concave.
pub const STRAIGHT_CORNER_REL: f64 = ZERO_AREA_REL;

/// The turn at every corner of the polygon whose `k`-th of `len` corners is at `pos(k)`, against
/// the unit normal `u`: `((p[k] − p[k−1]) × (p[k+1] − p[k])) · u`, with the scale `|a| |b|` it is
/// judged against.
fn corner_turns(
    len: usize,
    pos: impl Fn(usize) -> DVec3,
    u: DVec3,
) -> impl Iterator<Item = (f64, f64)> {
    (0..len).map(move |c| {
        let prev = pos((c + len - 1) % len);
        let here = pos(c);
        let next = pos((c + 1) % len);
        let (a, b) = (here - prev, next - here);
        (a.cross(b).dot(u), a.length() * b.length())
    })
}

/// [`is_convex`] of the polygon whose `k`-th of `len` corners is at `pos(k)`.
fn is_convex_by(len: usize, pos: impl Fn(usize) -> DVec3 + Copy) -> bool {
    if len <= 3 {
        return true;
    }
    let Some(u) = newell_by(len, pos).try_normalize() else {
        return true;
    };
    corner_turns(len, pos, u).all(|(t, s)| t >= -STRAIGHT_CORNER_REL * s)
}

/// Whether face `face` (indices into `p`) is convex in its Newell plane: no corner turns against
/// the Newell normal by more than [`STRAIGHT_CORNER_REL`]. Triangles and faces without a
/// direction (zero Newell normal) count as convex.
pub fn is_convex(p: &[DVec3], face: &[u32]) -> bool {
    is_convex_by(face.len(), |k| p[face[k] as usize])
}

/// The triangles of polygon face `face` (indices into `p`) as corner triples (positions within
/// the face, so `[0, 1, 2]` is its first three corners), each counter-clockwise like the face:
/// the fan `[0, k, k + 1]` when the polygon is convex ([`is_convex`]; so a convex face is drawn
/// as today's fan), else ear clipping in the polygon's Newell plane, which keeps the triangles
/// inside a simple concave polygon (a concave polygon's fan crosses its notch). A polygon where
/// no ear is left (self-intersecting, or collapsed) gets the rest of its corners as a fan.
pub fn triangulate_polygon(p: &[DVec3], face: &[u32]) -> Vec<[u32; 3]> {
    let k = face.len() as u32;
    let fan = |from: &[u32]| -> Vec<[u32; 3]> {
        (1..from.len() - 1)
            .map(|j| [from[0], from[j], from[j + 1]])
            .collect()
    };
    let all: Vec<u32> = (0..k).collect();
    let Some(u) = newell(p, face).try_normalize() else {
        return fan(&all);
    };
    if k <= 3 || is_convex(p, face) {
        return fan(&all);
    }
    // Corners in the plane: an orthonormal basis (e1, e2) with e1 × e2 = u, so the polygon runs
    // counter-clockwise in (x, y) and ears are the corners turning left.
    let e1 = u.any_orthonormal_vector();
    let e2 = u.cross(e1);
    let o = p[face[0] as usize];
    let q: Vec<(f64, f64)> = face
        .iter()
        .map(|&i| {
            let d = p[i as usize] - o;
            (d.dot(e1), d.dot(e2))
        })
        .collect();
    let cross = |a: u32, b: u32, c: u32| {
        let (pa, pb, pc) = (q[a as usize], q[b as usize], q[c as usize]);
        (pb.0 - pa.0) * (pc.1 - pa.1) - (pb.1 - pa.1) * (pc.0 - pa.0)
    };
    let len = |a: u32, b: u32| {
        let (pa, pb) = (q[a as usize], q[b as usize]);
        (pb.0 - pa.0).hypot(pb.1 - pa.1)
    };
    let mut rest = all;
    let mut out = Vec::with_capacity(k as usize - 2);
    while rest.len() > 3 {
        let n = rest.len();
        let ear = (0..n).find(|&j| {
            let (a, b, c) = (rest[(j + n - 1) % n], rest[j], rest[(j + 1) % n]);
            // A strictly left turn (beyond rounding), and no other corner inside or on the
            // triangle (a corner on its edge would be cut off).
            if cross(a, b, c) <= STRAIGHT_CORNER_REL * len(a, b) * len(b, c) {
                return false;
            }
            rest.iter().all(|&d| {
                d == a
                    || d == b
                    || d == c
                    || q[d as usize] == q[a as usize]
                    || q[d as usize] == q[c as usize]
                    || cross(a, b, d) < 0.0
                    || cross(b, c, d) < 0.0
                    || cross(c, a, d) < 0.0
            })
        });
        let Some(j) = ear else {
            out.extend(fan(&rest));
            return out;
        };
        out.push([rest[(j + n - 1) % n], rest[j], rest[(j + 1) % n]]);
        rest.remove(j);
    }
    out.push([rest[0], rest[1], rest[2]]);
    out
}

impl Mesh {
    /// [`is_convex`] of face `f`, without copying its positions (the renderer asks it of every
    /// polygon it triangulates).
    pub fn face_is_convex(&self, f: usize) -> bool {
        let face = self.face(f);
        is_convex_by(face.len(), |k| self.positions[face[k] as usize].as_dvec3())
    }

    /// [`triangulate_polygon`] of face `f`, in corner triples (positions within the face); the
    /// mesh's f32 positions taken to f64.
    pub fn face_triangles(&self, f: usize) -> Vec<[u32; 3]> {
        let (p, local) = self.face_in_f64(f);
        triangulate_polygon(&p, &local)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area2(p: &[DVec3], face: &[u32], tris: &[[u32; 3]]) -> (f64, f64) {
        let poly = newell(p, face).length();
        let sum = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| p[face[k as usize] as usize]);
                (b - a).cross(c - a).length()
            })
            .sum();
        (poly, sum)
    }

    /// A concave pentagon (a square with a notch pushed in at the top), counter-clockwise in the
    /// xy plane, rotated out of it so the Newell plane is not an axis plane.
    fn notched(tilt: f64) -> Vec<DVec3> {
        let r = glam::DQuat::from_rotation_x(tilt);
        [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (1.0, 0.5), (0.0, 2.0)]
            .iter()
            .map(|&(x, y)| r * DVec3::new(x, y, 0.0))
            .collect()
    }

    #[test]
    fn concave_pentagon_is_ear_clipped_over_its_own_area() {
        for tilt in [0.0, 0.7, 2.0] {
            let p = notched(tilt);
            let face = [0, 1, 2, 3, 4];
            assert!(!is_convex(&p, &face));
            let tris = triangulate_polygon(&p, &face);
            assert_eq!(tris.len(), 3);
            let (poly, sum) = area2(&p, &face, &tris);
            // Exactly the polygon's area (2·area = 2·(4 − 1.5)); the fan [0, 1, 2], [0, 2, 3],
            // [0, 3, 4] covers 2·3.5 = 7, its middle triangle turned backwards across the notch.
            assert!((poly - 5.0).abs() < 1e-12, "{poly}");
            assert!((sum - poly).abs() < 1e-12, "tilt {tilt}: {sum} vs {poly}");
            // Every triangle turns the face's way.
            let u = newell(&p, &face);
            for t in &tris {
                let [a, b, c] = t.map(|k| p[k as usize]);
                assert!((b - a).cross(c - a).dot(u) > 0.0, "{t:?}");
            }
            // The fan is wrong here: it covers more than the polygon.
            let fan = [[0, 1, 2], [0, 2, 3], [0, 3, 4]];
            let (_, fan_sum) = area2(&p, &face, &fan);
            assert!(fan_sum > poly + 1.0);
        }
    }

    #[test]
    fn convex_faces_keep_the_fan() {
        // A regular hexagon, and a quad with a straight corner (a T-split edge).
        let hex: Vec<DVec3> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 6.0;
                DVec3::new(a.cos(), a.sin(), 0.3)
            })
            .collect();
        let face = [0, 1, 2, 3, 4, 5];
        assert!(is_convex(&hex, &face));
        assert_eq!(
            triangulate_polygon(&hex, &face),
            vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]
        );
        let split = [
            DVec3::ZERO,
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::X,
            DVec3::ONE.with_z(0.0),
        ];
        assert!(is_convex(&split, &[0, 1, 2, 3]));
        assert_eq!(
            triangulate_polygon(&split, &[0, 1, 2, 3]),
            vec![[0, 1, 2], [0, 2, 3]]
        );
        let m = Mesh::new(
            split.iter().map(|d| d.as_vec3()).collect(),
            &[vec![0, 1, 2, 3]],
        )
        .unwrap();
        assert_eq!(m.face_triangles(0), vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn reflex_first_corner_is_clipped_too() {
        // The notch at corner 0: a fan from corner 0 would still cover the notch region.
        let p = notched(0.3);
        let face = [3, 4, 0, 1, 2];
        let tris = triangulate_polygon(&p, &face);
        let (poly, sum) = area2(&p, &face, &tris);
        assert!((sum - poly).abs() < 1e-12, "{sum} vs {poly}");
    }

    #[test]
    fn zero_area_is_translation_invariant() {
        // A small well-shaped triangle and a sliver, at the origin and far from it.
        let tri = [
            DVec3::ZERO,
            DVec3::new(0.05, 0.0, 0.0),
            DVec3::new(0.0, 0.05, 0.0),
        ];
        let sliver = [
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.5, 1e-9, 0.0),
        ];
        for offset in [0.0, 1e5, 1e6, -3e7] {
            let d = DVec3::splat(offset);
            let t: Vec<DVec3> = tri.iter().map(|&q| q + d).collect();
            let s: Vec<DVec3> = sliver.iter().map(|&q| q + d).collect();
            let f = [0, 1, 2];
            assert!(!zero_area(&t, &f, newell(&t, &f)), "offset {offset}");
            assert!(zero_area(&s, &f, newell(&s, &f)), "offset {offset}");
        }
    }
}
