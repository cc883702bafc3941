//! The input file's ids beside the internal ones in an analyzer's JSON.
//!
//! Analyzers number vertices and faces as the mesh in memory does (0-based mesh vertex and face
//! indices, and instances of the render). A user looks in the file: [`annotate`] walks a report's
//! JSON and, beside every key a table ([`Rule`], one per analyzer: [`ATTRIBUTION`],
//! [`HIGHLIGHTS`], …) names as a vertex or face id, adds `KEY_in_file` with the same shape, each
//! id replaced by where it is in the file:
//! - a vertex: `{"v": N, "line": L}`, the 1-based `v` record number (what the file's `f` records
//!   write) and its line;
//! - a face: `{"face": N, "line": L}`, the 1-based `f` record number and its line (several
//!   triangles of one polygon map to one face);
//! - for a scene file's meshes, also `"mesh"`: the mesh file's path (the scene's `mesh` key
//!   joined to the scene's folder), so that several meshes are told apart;
//! - for a generator's mesh, its own 1-based numbering (`v`, `face`; no line): the records of
//!   the OBJ the generator writes (`shadelab fixtures`).
//!
//! An id with no record (a vertex an analysis added) maps to `null`. The report's key order is
//! kept ([`Json`] is an order-keeping JSON tree), and numbers are copied as parsed.

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};
use shadelab_core::Scene;
use shadelab_mesh::ids::FileIds;

/// A JSON value whose objects keep their keys' order (serde_json's map sorts them unless a
/// crate-wide feature is on, which would reorder every other JSON of the workspace).
#[derive(Clone, Debug, PartialEq)]
pub enum Json {
    /// `null`, a boolean, a number or a string.
    Leaf(serde_json::Value),
    /// An array.
    Array(Vec<Json>),
    /// An object, in key order.
    Object(Vec<(String, Json)>),
}

impl Json {
    /// The value of `key`, if this is an object that has it.
    pub fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Object(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    fn as_u32(&self) -> Option<u32> {
        match self {
            Json::Leaf(v) => v.as_u64().and_then(|n| u32::try_from(n).ok()),
            _ => None,
        }
    }

    /// `value` as an order-keeping tree (through its JSON text, so numbers are what the text
    /// says).
    pub fn of<T: Serialize + ?Sized>(value: &T) -> serde_json::Result<Json> {
        serde_json::from_str(&serde_json::to_string(value)?)
    }
}

impl Serialize for Json {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Json::Leaf(v) => v.serialize(s),
            Json::Array(a) => {
                let mut seq = s.serialize_seq(Some(a.len()))?;
                for x in a {
                    seq.serialize_element(x)?;
                }
                seq.end()
            }
            Json::Object(m) => {
                let mut map = s.serialize_map(Some(m.len()))?;
                for (k, v) in m {
                    map.serialize_entry(k, v)?;
                }
                map.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for Json {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Json, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Json;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON value")
            }
            fn visit_bool<E: de::Error>(self, b: bool) -> Result<Json, E> {
                Ok(Json::Leaf(b.into()))
            }
            fn visit_i64<E: de::Error>(self, n: i64) -> Result<Json, E> {
                Ok(Json::Leaf(n.into()))
            }
            fn visit_u64<E: de::Error>(self, n: u64) -> Result<Json, E> {
                Ok(Json::Leaf(n.into()))
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> Result<Json, E> {
                Ok(Json::Leaf(
                    serde_json::Number::from_f64(x).map_or(serde_json::Value::Null, Into::into),
                ))
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Json, E> {
                Ok(Json::Leaf(s.into()))
            }
            fn visit_string<E: de::Error>(self, s: String) -> Result<Json, E> {
                Ok(Json::Leaf(s.into()))
            }
            fn visit_unit<E: de::Error>(self) -> Result<Json, E> {
                Ok(Json::Leaf(serde_json::Value::Null))
            }
            fn visit_none<E: de::Error>(self) -> Result<Json, E> {
                Ok(Json::Leaf(serde_json::Value::Null))
            }
            fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Json, D::Error> {
                Json::deserialize(d)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Json, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = a.next_element()? {
                    v.push(x);
                }
                Ok(Json::Array(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<Json, A::Error> {
                let mut m = Vec::new();
                while let Some((k, v)) = a.next_entry::<String, Json>()? {
                    m.push((k, v));
                }
                Ok(Json::Object(m))
            }
        }
        d.deserialize_any(V)
    }
}

/// What an id key holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Id {
    /// A mesh vertex index, or an array (of arrays) of them.
    Vertex,
    /// A mesh face index, or an array of them.
    Face,
    /// A pair `[instance, vertex]`.
    InstanceVertex,
}

/// Which mesh a record's ids belong to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshOf {
    /// The mesh of the instance its `instance` key names.
    Instance,
    /// The scene mesh its `mesh` key names.
    Mesh,
    /// The first instance's (an analysis of one mesh).
    First,
}

/// Where a report holds ids: the records at `at` (keys separated by `.`, `[]` for every element
/// of an array: `"shadings[].edges[]"`), their mesh, and their id keys.
#[derive(Clone, Copy, Debug)]
pub struct Rule {
    /// Path to the records.
    pub at: &'static str,
    /// How a record's mesh is found.
    pub mesh: MeshOf,
    /// The id keys of a record and what they hold.
    pub ids: &'static [(&'static str, Id)],
}

/// `analyze attribution`: the two welded vertex ids of each edge and vertex feature.
pub const ATTRIBUTION: &[Rule] = &[
    Rule {
        at: "shadings[].edges[]",
        mesh: MeshOf::Instance,
        ids: &[("vertices", Id::Vertex)],
    },
    Rule {
        at: "shadings[].vertices[]",
        mesh: MeshOf::Instance,
        ids: &[("vertices", Id::Vertex)],
    },
];

/// `analyze highlights`: each triangle's face and corners, and the vertex nearest the mirror
/// normal (`prim` is the render's primitive: its face is the file's id).
pub const HIGHLIGHTS: &[Rule] = &[
    Rule {
        at: "triangles[]",
        mesh: MeshOf::Instance,
        ids: &[("face", Id::Face), ("corners", Id::Vertex)],
    },
    Rule {
        at: "comparison.prediction",
        mesh: MeshOf::First,
        ids: &[("nearest_vertex", Id::InstanceVertex)],
    },
];

/// `analyze mach-bands`: each crossed edge's two vertices and two faces.
pub const MACH_BANDS: &[Rule] = &[Rule {
    at: "edges[]",
    mesh: MeshOf::Instance,
    ids: &[("vertices", Id::Vertex), ("faces", Id::Face)],
}];

/// `analyze normals`: the flagged vertices and the per-vertex list.
pub const NORMALS: &[Rule] = &[
    Rule {
        at: "flagged[]",
        mesh: MeshOf::First,
        ids: &[("index", Id::Vertex)],
    },
    Rule {
        at: "vertices_detail[]",
        mesh: MeshOf::First,
        ids: &[("index", Id::Vertex)],
    },
];

/// `analyze perspective`: each triangle's face (`primitive` is the render's).
pub const PERSPECTIVE: &[Rule] = &[Rule {
    at: "triangles[]",
    mesh: MeshOf::Instance,
    ids: &[("face", Id::Face)],
}];

/// `analyze rotation`: the face each followed point lies on (of the first instance's mesh).
pub const ROTATION: &[Rule] = &[Rule {
    at: "points[]",
    mesh: MeshOf::First,
    ids: &[("face", Id::Face)],
}];

/// `analyze shared-vertices`: each T-vertex, its face and the face edge's ends; each T-edge's
/// face and ends (its `vertices` index the report's own T-vertex list).
pub const SHARED_VERTICES: &[Rule] = &[
    Rule {
        at: "vertices[]",
        mesh: MeshOf::Mesh,
        ids: &[
            ("vertex", Id::Vertex),
            ("face", Id::Face),
            ("edge", Id::Vertex),
        ],
    },
    Rule {
        at: "edges[]",
        mesh: MeshOf::Mesh,
        ids: &[("face", Id::Face), ("edge", Id::Vertex)],
    },
];

/// `analyze silhouette`: each contour edge's two vertices and the faces it borders.
pub const SILHOUETTE: &[Rule] = &[Rule {
    at: "edges[]",
    mesh: MeshOf::Instance,
    ids: &[("vertices", Id::Vertex), ("faces", Id::Face)],
}];

/// Which mesh a text summary's id belongs to (see [`Origins::vertex_name`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// The mesh drawn by this instance of the render.
    Instance(u32),
    /// This scene mesh.
    Mesh(usize),
    /// The first instance's (an analysis of one mesh).
    First,
}

/// Where one mesh of the analysed scene came from.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshOrigin {
    /// Read from an OBJ file.
    File {
        /// The path as the command or scene named it.
        path: String,
        /// Its records.
        ids: FileIds,
    },
    /// Built by a generator (or a fixture): numbered as its OBJ output is.
    Generated,
}

/// Where a scene file's meshes come from: each its file (the scene's `mesh` key joined to the
/// scene's folder) and records.
pub fn scene_mesh_origins(sources: &[shadelab_scene::MeshSource]) -> Vec<MeshOrigin> {
    sources
        .iter()
        .map(|src| MeshOrigin::File {
            path: src.path.display().to_string(),
            ids: src.file_ids.clone(),
        })
        .collect()
}

/// The meshes and instances of an analysed scene, for [`annotate`].
#[derive(Clone, Debug, PartialEq)]
pub struct Origins {
    meshes: Vec<MeshOrigin>,
    instances: Vec<usize>,
    name_meshes: bool,
}

impl Origins {
    /// `meshes` (one per `scene.meshes`) drawn as `scene`'s instances (at most `max_instances`,
    /// as the render expands them); `name_meshes`: add each id's `mesh` (a scene file's meshes).
    pub fn new(
        meshes: Vec<MeshOrigin>,
        scene: &Scene,
        max_instances: usize,
        name_meshes: bool,
    ) -> Self {
        let instances = scene
            .graph
            .instances(max_instances)
            .map(|v| v.iter().map(|i| i.mesh).collect())
            .unwrap_or_default();
        Self {
            meshes,
            instances,
            name_meshes,
        }
    }

    /// One mesh, drawn once (an analysis of a single mesh).
    pub fn single(mesh: MeshOrigin, name_mesh: bool) -> Self {
        Self {
            meshes: vec![mesh],
            instances: vec![0],
            name_meshes: name_mesh,
        }
    }

    /// How a text summary names vertex `v` of the mesh `at` locates: `v26`, the file's 1-based
    /// `v` record (or the generator's own 1-based numbering), what the file's `f` records write;
    /// `PATH:v26` for a scene's mesh file; `#v` (the internal index) for a vertex with no record
    /// (one an analysis added). The JSON has both, as `KEY` and `KEY_in_file`.
    pub fn vertex_name(&self, at: At, v: u32) -> String {
        self.name(at, Id::Vertex, v)
    }

    /// How a text summary names face `f` of the mesh `at` locates: `f12`, the file's 1-based `f`
    /// record (the generator's numbering for its meshes), as [`Origins::vertex_name`] does.
    pub fn face_name(&self, at: At, f: u32) -> String {
        self.name(at, Id::Face, f)
    }

    /// An edge's two vertices named as [`Origins::vertex_name`] does, joined by an en dash.
    pub fn edge_name(&self, at: At, ends: [u32; 2]) -> String {
        format!(
            "{}–{}",
            self.vertex_name(at, ends[0]),
            self.vertex_name(at, ends[1])
        )
    }

    fn name(&self, at: At, id: Id, n: u32) -> String {
        let mesh = match at {
            At::Instance(i) => self.mesh_of_instance(i),
            At::Mesh(m) => Some(m),
            At::First => self.instances.first().copied(),
        };
        let (letter, number) = match (mesh.and_then(|m| self.meshes.get(m)), id) {
            (Some(MeshOrigin::File { ids, .. }), Id::Face) => ("f", ids.face(n).map(|f| f.face)),
            (Some(MeshOrigin::File { ids, .. }), _) => ("v", ids.vertex(n).map(|v| v.v)),
            (Some(MeshOrigin::Generated), Id::Face) => ("f", Some(n + 1)),
            (Some(MeshOrigin::Generated), _) => ("v", Some(n + 1)),
            (None, _) => ("", None),
        };
        let Some(number) = number else {
            return format!("#{n}");
        };
        match (self.name_meshes, mesh.and_then(|m| self.meshes.get(m))) {
            (true, Some(MeshOrigin::File { path, .. })) => format!("{path}:{letter}{number}"),
            _ => format!("{letter}{number}"),
        }
    }

    fn mesh_of_instance(&self, instance: u32) -> Option<usize> {
        self.instances.get(instance as usize).copied()
    }

    fn map(&self, mesh: Option<usize>, id: Id, value: &Json) -> Json {
        match (id, value) {
            (Id::InstanceVertex, Json::Array(pair)) => match pair.as_slice() {
                [i, v] => {
                    let mesh = i.as_u32().and_then(|i| self.mesh_of_instance(i));
                    self.map(mesh, Id::Vertex, v)
                }
                _ => Json::Leaf(serde_json::Value::Null),
            },
            (_, Json::Array(a)) => Json::Array(a.iter().map(|x| self.map(mesh, id, x)).collect()),
            _ => {
                let (Some(m), Some(n)) = (mesh.and_then(|m| self.meshes.get(m)), value.as_u32())
                else {
                    return Json::Leaf(serde_json::Value::Null);
                };
                let num = |k: &str, n: u32| (k.to_string(), Json::Leaf(n.into()));
                let mut out = Vec::new();
                if let (true, MeshOrigin::File { path, .. }) = (self.name_meshes, m) {
                    out.push(("mesh".to_string(), Json::Leaf(path.as_str().into())));
                }
                let found = match (m, id) {
                    (MeshOrigin::File { ids, .. }, Id::Face) => ids
                        .face(n)
                        .map(|f| [num("face", f.face), num("line", f.line)]),
                    (MeshOrigin::File { ids, .. }, _) => {
                        ids.vertex(n).map(|v| [num("v", v.v), num("line", v.line)])
                    }
                    (MeshOrigin::Generated, Id::Face) => {
                        return Json::Object(vec![num("face", n + 1)]);
                    }
                    (MeshOrigin::Generated, _) => return Json::Object(vec![num("v", n + 1)]),
                };
                match found {
                    Some(kv) => {
                        out.extend(kv);
                        Json::Object(out)
                    }
                    None => Json::Leaf(serde_json::Value::Null),
                }
            }
        }
    }

    fn annotate_record(&self, rule: &Rule, record: &mut Json) {
        let Json::Object(fields) = record else {
            return;
        };
        let lookup = |k: &str| fields.iter().find(|(f, _)| f == k).map(|(_, v)| v);
        let mesh = match rule.mesh {
            MeshOf::Instance => lookup("instance")
                .and_then(Json::as_u32)
                .and_then(|i| self.mesh_of_instance(i)),
            MeshOf::Mesh => lookup("mesh").and_then(Json::as_u32).map(|m| m as usize),
            MeshOf::First => self.instances.first().copied(),
        };
        let mut out = Vec::with_capacity(fields.len() + rule.ids.len());
        for (k, v) in std::mem::take(fields) {
            let mapped = rule
                .ids
                .iter()
                .find(|(key, _)| *key == k)
                .map(|&(_, id)| (format!("{k}_in_file"), self.map(mesh, id, &v)));
            out.push((k, v));
            out.extend(mapped);
        }
        *fields = out;
    }
}

fn visit(json: &mut Json, path: &[&str], f: &mut impl FnMut(&mut Json)) {
    let Some((first, rest)) = path.split_first() else {
        f(json);
        return;
    };
    let (key, each) = match first.strip_suffix("[]") {
        Some(k) => (k, true),
        None => (*first, false),
    };
    let Json::Object(fields) = json else {
        return;
    };
    let Some((_, v)) = fields.iter_mut().find(|(k, _)| k == key) else {
        return;
    };
    match (each, v) {
        (true, Json::Array(items)) => {
            for x in items {
                visit(x, rest, f);
            }
        }
        (true, _) => {}
        (false, v) => visit(v, rest, f),
    }
}

/// Add the file's ids beside the internal ones of `report` (see the module docs), as `rules`
/// place them.
pub fn annotate(report: &mut Json, rules: &[Rule], origins: &Origins) {
    for rule in rules {
        let path: Vec<&str> = rule.at.split('.').collect();
        visit(report, &path, &mut |r| origins.annotate_record(rule, r));
    }
}

/// `report` as JSON with the file's ids beside the internal ones.
pub fn with_file_ids<T: Serialize + ?Sized>(
    report: &T,
    rules: &[Rule],
    origins: &Origins,
) -> serde_json::Result<Json> {
    let mut json = Json::of(report)?;
    annotate(&mut json, rules, origins);
    Ok(json)
}

#[cfg(test)]
mod tests {
    use super::*;
    use shadelab_mesh::obj::parse_obj;
    use std::path::Path;

    fn origins(name: bool) -> Origins {
        // Record 1 unused: mesh vertex k is record k + 2.
        let text = "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n# a quad\nf 2 3 5 4\n";
        let loaded = parse_obj(text.as_bytes(), Path::new("q.obj")).unwrap();
        Origins::single(
            MeshOrigin::File {
                path: "q.obj".into(),
                ids: FileIds::of_obj(&loaded),
            },
            name,
        )
    }

    #[test]
    fn ids_are_added_beside_the_internal_ones_in_key_order() {
        let report = serde_json::json!({
            "triangles": [{"instance": 0, "face": 0, "corners": [0, 1, 3], "x": 0.1}],
            "z": 1
        });
        let json = with_file_ids(&report, HIGHLIGHTS, &origins(false)).unwrap();
        let text = serde_json::to_string(&json).unwrap();
        assert_eq!(
            text,
            r#"{"triangles":[{"corners":[0,1,3],"corners_in_file":[{"v":2,"line":2},{"v":3,"line":3},{"v":5,"line":5}],"face":0,"face_in_file":{"face":1,"line":7},"instance":0,"x":0.1}],"z":1}"#
        );
    }

    #[test]
    fn a_scene_names_the_mesh_and_unknown_ids_are_null() {
        let report =
            serde_json::json!({"edges": [{"instance": 0, "vertices": [1, 40], "faces": [0, 3]}]});
        let json = with_file_ids(&report, MACH_BANDS, &origins(true)).unwrap();
        let e = &json.get("edges").unwrap();
        let Json::Array(e) = e else { panic!() };
        let v = serde_json::to_value(e[0].get("vertices_in_file").unwrap()).unwrap();
        assert_eq!(
            v,
            serde_json::json!([{"mesh": "q.obj", "v": 3, "line": 3}, null])
        );
        let f = serde_json::to_value(e[0].get("faces_in_file").unwrap()).unwrap();
        assert_eq!(
            f,
            serde_json::json!([{"mesh": "q.obj", "face": 1, "line": 7}, null])
        );
    }

    #[test]
    fn generated_meshes_number_from_one() {
        let report = serde_json::json!({"points": [{"face": 4}], "comparison": {"prediction": {"nearest_vertex": [0, 6]}}});
        let o = Origins::single(MeshOrigin::Generated, false);
        let mut json = Json::of(&report).unwrap();
        annotate(&mut json, ROTATION, &o);
        annotate(&mut json, HIGHLIGHTS, &o);
        let v = serde_json::to_value(&json).unwrap();
        assert_eq!(
            v["points"][0]["face_in_file"],
            serde_json::json!({"face": 5})
        );
        assert_eq!(
            v["comparison"]["prediction"]["nearest_vertex_in_file"],
            serde_json::json!({"v": 7})
        );
    }

    #[test]
    fn text_names_are_the_records_of_the_file() {
        let o = origins(false);
        assert_eq!(o.vertex_name(At::First, 0), "v2");
        assert_eq!(o.edge_name(At::Instance(0), [1, 3]), "v3–v5");
        assert_eq!(o.face_name(At::Mesh(0), 0), "f1");
        assert_eq!(
            o.vertex_name(At::First, 40),
            "#40",
            "no record: the internal index"
        );
        assert_eq!(o.vertex_name(At::Instance(7), 1), "#1", "no such instance");
        assert_eq!(origins(true).face_name(At::First, 0), "q.obj:f1");
        let g = Origins::single(MeshOrigin::Generated, false);
        assert_eq!(g.vertex_name(At::First, 6), "v7");
        assert_eq!(g.face_name(At::First, 4), "f5");
    }

    #[test]
    fn numbers_and_order_survive_the_round_trip() {
        let text = r#"{"b":0.1,"a":[1e-7,-3,18446744073709551615,null,true,"s"],"c":{"y":0.30000000000000004,"x":2.5}}"#;
        let json: Json = serde_json::from_str(text).unwrap();
        assert_eq!(serde_json::to_string(&json).unwrap(), text);
    }
}
