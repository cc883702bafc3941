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
        let face = self.face(f);
        let p: Vec<DVec3> = face
            .iter()
            .map(|&i| self.positions[i as usize].as_dvec3())
            .collect();
        let local: Vec<u32> = (0..face.len() as u32).collect();
        zero_area(&p, &local, newell(&p, &local))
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
/// `L (L + M)`, with `L` its longest edge and `M` the largest coordinate magnitude among its
/// vertices: rounding a collinear triple to f32 leaves a cross product of about
/// `f32::EPSILON · M · L`, so anything below a few ULPs of that is a sliver with no direction.
pub const ZERO_AREA_REL: f64 = 8.0 * f32::EPSILON as f64;

/// Newell normal in f64 of the face `face` (indices into `p`), relative to its first vertex,
/// unnormalised (twice the area for a planar face).
#[inline]
pub fn newell(p: &[DVec3], face: &[u32]) -> DVec3 {
    let o = p[face[0] as usize];
    let mut n = DVec3::ZERO;
    for k in 1..face.len() - 1 {
        n += (p[face[k] as usize] - o).cross(p[face[k + 1] as usize] - o);
    }
    n
}

/// The zero-area rule of the mesh tools (normals, topology, lint): face `face` (indices into `p`)
/// with Newell normal `n` ([`newell`]) has zero area when `|n| ≤ ZERO_AREA_REL · L (L + M)`
/// ([`ZERO_AREA_REL`]). Such a face has no reliable direction and is left out of vertex normals.
///
/// The renderer's skip is a different test on purpose: it drops a face (counted in
/// `RenderStats::zero_area_faces`), or a fan triangle of it, when its f32 normal
/// ([`Mesh::face_normal_unnormalized`], or the triangle's cross product) cannot be normalised
/// (`illum::unit_normal`: |n|² ≤ 1e-30 or not finite), because it needs a facet normal to shade;
/// it does not judge slivers. A sliver zero-area here but not there is still drawn: it covers at
/// most a few centres along its length, and dropping it could open a crack between its
/// neighbours on screen. Every face the renderer skips on a mesh of ordinary scale (edges and
/// coordinates ≳ 1e-4) is zero-area here too.
#[inline]
pub fn zero_area(p: &[DVec3], face: &[u32], n: DVec3) -> bool {
    let mut l2 = 0.0f64;
    let mut m2 = 0.0f64;
    let mut prev = p[face[face.len() - 1] as usize];
    for &i in face {
        let q = p[i as usize];
        l2 = l2.max((q - prev).length_squared());
        m2 = m2.max(q.length_squared());
        prev = q;
    }
    let l = l2.sqrt();
    n.length() <= ZERO_AREA_REL * l * (l + m2.sqrt())
}
