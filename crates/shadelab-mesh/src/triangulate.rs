//! Triangulation on demand of polygon meshes: a fan from each face's first vertex, or, for quads,
//! a chosen diagonal. Invariant: vertices (and their normals and scalars) are shared unchanged;
//! only the face lists change, and every triangle remembers the polygon it came from.

use shadelab_core::Mesh;

/// Which diagonal splits a quad `(v0, v1, v2, v3)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Diagonal {
    /// Split along v0–v2: triangles (v0, v1, v2) and (v0, v2, v3). The same as a fan.
    V0V2,
    /// Split along v1–v3: triangles (v0, v1, v3) and (v1, v2, v3).
    V1V3,
}

/// How polygons become triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Triangulation {
    /// A fan from the first vertex of every face (tobj's and most loaders' choice).
    Fan,
    /// Quads split along the given diagonal; other polygons fan from their first vertex.
    QuadDiagonal(Diagonal),
}

/// A triangle mesh and, per triangle, the index of the polygon it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Triangulated {
    /// The triangles, sharing the source mesh's vertices.
    pub mesh: Mesh,
    /// `source_face[t]` is the face of the source mesh that triangle `t` belongs to.
    pub source_face: Vec<u32>,
}

/// Triangulate every face of `mesh` (triangles are copied as they are).
pub fn triangulate(mesh: &Mesh, mode: Triangulation) -> Triangulated {
    let tri_count = mesh.triangle_count();
    let mut indices = Vec::with_capacity(3 * tri_count);
    let mut source_face = Vec::with_capacity(tri_count);
    for (f, face) in mesh.faces().enumerate() {
        match (mode, face) {
            (Triangulation::QuadDiagonal(Diagonal::V1V3), &[a, b, c, d]) => {
                indices.extend_from_slice(&[a, b, d, b, c, d]);
                source_face.extend_from_slice(&[f as u32; 2]);
            }
            _ => {
                for k in 1..face.len() - 1 {
                    indices.extend_from_slice(&[face[0], face[k], face[k + 1]]);
                    source_face.push(f as u32);
                }
            }
        }
    }
    let offsets = (0..=source_face.len() as u32).map(|i| 3 * i).collect();
    let out = Mesh {
        positions: mesh.positions.clone(),
        normals: mesh.normals.clone(),
        scalars: mesh.scalars.clone(),
        indices,
        offsets,
    };
    debug_assert!(mesh.validate().is_err() || out.validate().is_ok());
    Triangulated {
        mesh: out,
        source_face,
    }
}
