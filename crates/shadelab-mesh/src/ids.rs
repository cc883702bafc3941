//! Where a loaded mesh's vertices and faces are in its file: the map from the internal ids every
//! analysis uses (mesh vertex and face indices, 0-based) to the ids a user finds in the file (the
//! 1-based `v` record and `f` record numbers, and their lines). Internal vertices follow the `v`
//! records in order but leave out records no face uses and add a copy of a record used with a
//! second normal, so the two numberings differ in general; faces are the `f` records in order.

use crate::obj::LoadedObj;

/// The file ids of one mesh read from an OBJ file ([`FileIds::of_obj`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FileIds {
    /// Per mesh vertex, its `v` record (0-based).
    vertex_records: Vec<u32>,
    /// Per `v` record, its line (1-based).
    record_lines: Vec<u32>,
    /// Per mesh face, its line (1-based; the first line of a continued record).
    face_lines: Vec<u32>,
}

/// A mesh vertex as the file has it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VertexInFile {
    /// The 1-based number of its `v` record (what the file's `f` records write).
    pub v: u32,
    /// The line of that record (1-based).
    pub line: u32,
}

/// A mesh face as the file has it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FaceInFile {
    /// The 1-based number of its `f` record.
    pub face: u32,
    /// The line of that record (1-based; the first line of a continued record).
    pub line: u32,
}

impl FileIds {
    /// The ids of `loaded`'s mesh.
    pub fn of_obj(loaded: &LoadedObj) -> Self {
        Self {
            vertex_records: loaded.vertex_records.clone(),
            record_lines: loaded.record_lines.clone(),
            face_lines: loaded.face_lines.clone(),
        }
    }

    /// Mesh vertex `v` in the file (`None` past the mesh's vertices).
    pub fn vertex(&self, v: u32) -> Option<VertexInFile> {
        let r = *self.vertex_records.get(v as usize)?;
        Some(VertexInFile {
            v: r + 1,
            line: *self.record_lines.get(r as usize)?,
        })
    }

    /// Mesh face `f` in the file (`None` past the mesh's faces).
    pub fn face(&self, f: u32) -> Option<FaceInFile> {
        Some(FaceInFile {
            face: f + 1,
            line: *self.face_lines.get(f as usize)?,
        })
    }

    /// Mesh vertices mapped.
    pub fn vertex_count(&self) -> usize {
        self.vertex_records.len()
    }

    /// Mesh faces mapped.
    pub fn face_count(&self) -> usize {
        self.face_lines.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obj::parse_obj;
    use std::path::Path;

    #[test]
    fn ids_follow_the_records_not_the_internal_order() {
        // Record 1 is unused, record 2 is used with two normals (two mesh vertices), and the
        // faces come after a group and a smoothing line.
        let text = "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\ng a\ns 1\n\
                    f 2//1 3//1 4//1\nf 2//2 4//2 3//2\n";
        let loaded = parse_obj(text.as_bytes(), Path::new("t.obj")).unwrap();
        let ids = FileIds::of_obj(&loaded);
        assert_eq!(ids.vertex(0), Some(VertexInFile { v: 2, line: 2 }));
        let copies: Vec<u32> = (0..ids.vertex_count() as u32)
            .filter_map(|v| ids.vertex(v))
            .filter(|x| x.v == 2)
            .map(|x| x.line)
            .collect();
        assert_eq!(copies, vec![2, 2], "record 2 is two mesh vertices");
        assert_eq!(ids.face(1), Some(FaceInFile { face: 2, line: 10 }));
        assert_eq!(ids.face(2), None);
        assert_eq!(ids.vertex(ids.vertex_count() as u32), None);
    }
}
