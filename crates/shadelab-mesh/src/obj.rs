//! OBJ input and output through tobj, keeping polygons and the file's normals. Invariant: a
//! returned mesh passes [`shadelab_core::Mesh::validate`]; every failure names the file.

use glam::Vec3;
use shadelab_core::Mesh;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Where a loaded mesh's normals came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalsSource {
    /// Given in the file (`vn` records), one per vertex after single-indexing.
    FromFile,
    /// Missing in the file: computed as area-weighted averages of the face normals.
    ComputedAreaWeighted,
}

/// A mesh read from an OBJ file.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedObj {
    /// All objects of the file merged into one single-indexed polygon mesh.
    pub mesh: Mesh,
    /// Where the normals came from.
    pub normals: NormalsSource,
}

/// Why an OBJ file could not be used.
#[derive(Debug, Error)]
pub enum ObjError {
    /// tobj failed to read or parse the file.
    #[error("{path}: {message}")]
    Parse {
        /// the file
        path: PathBuf,
        /// what went wrong
        message: String,
    },
    /// The file parsed but its contents are not a valid mesh.
    #[error("{path}: {source}")]
    Invalid {
        /// the file
        path: PathBuf,
        /// the broken invariant
        source: shadelab_core::MeshError,
    },
}

/// Read an OBJ file as one polygon mesh (faces are not triangulated).
pub fn load_obj(path: &Path) -> Result<LoadedObj, ObjError> {
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ..Default::default()
    };
    let (models, _materials) = tobj::load_obj(path, &opts).map_err(|e| ObjError::Parse {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut faces: Vec<Vec<u32>> = Vec::new();
    let mut all_have_normals = true;
    for m in &models {
        let mesh = &m.mesh;
        let base = positions.len() as u32;
        let nv = mesh.positions.len() / 3;
        positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if mesh.normals.len() == mesh.positions.len() {
            normals.extend(
                mesh.normals
                    .chunks_exact(3)
                    .map(|n| Vec3::new(n[0], n[1], n[2])),
            );
        } else {
            all_have_normals = false;
            normals.extend(std::iter::repeat_n(Vec3::ZERO, nv));
        }
        let mut start = 0usize;
        let arities: Vec<u32> = if mesh.face_arities.is_empty() {
            vec![3; mesh.indices.len() / 3]
        } else {
            mesh.face_arities.clone()
        };
        for a in arities {
            let f = &mesh.indices[start..start + a as usize];
            faces.push(f.iter().map(|&i| i + base).collect());
            start += a as usize;
        }
    }
    let invalid = |source| ObjError::Invalid {
        path: path.to_owned(),
        source,
    };
    let mut mesh = Mesh::new(positions, &faces).map_err(invalid)?;
    let source = if all_have_normals {
        mesh = mesh.with_normals(normals).map_err(invalid)?;
        NormalsSource::FromFile
    } else {
        let n = shadelab_core::render::fallback_normals(&mesh);
        mesh = mesh.with_normals(n).map_err(invalid)?;
        NormalsSource::ComputedAreaWeighted
    };
    Ok(LoadedObj {
        mesh,
        normals: source,
    })
}
