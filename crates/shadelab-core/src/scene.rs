//! The scene graph (a DAG of groups with local transforms and mesh leaves) and the scene that holds
//! it with its camera, lights and materials. Invariant: [`SceneGraph::instances`] visits every path
//! from a root to a mesh leaf exactly once, without recursion, and rejects cycles.

use crate::{Camera, Lighting, Material, Mesh};
use glam::{Mat3, Mat4, Quat, Vec3};
use thiserror::Error;

/// Index of a node in [`SceneGraph::nodes`].
pub type NodeId = usize;

/// Node visits [`SceneGraph::instances`] allows per allowed instance (group nodes above the mesh
/// nodes, e.g. a chain of 16 groups above each of `max_instances` instances).
pub const VISITS_PER_INSTANCE: u64 = 16;

/// A node's local transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transform {
    /// Scale, then rotate (axis, angle in radians, right-handed), then translate: `T · R · S`.
    Trs {
        /// translation
        translate: Vec3,
        /// unit rotation axis
        axis: Vec3,
        /// rotation angle, radians
        angle: f32,
        /// per-axis scale
        scale: Vec3,
    },
    /// An explicit 4×4 matrix (column vectors).
    Matrix(Mat4),
}

impl Transform {
    /// The identity transform.
    pub const IDENTITY: Self = Self::Matrix(Mat4::IDENTITY);

    /// The matrix `parent_from_local`.
    pub fn matrix(&self) -> Mat4 {
        match *self {
            Self::Trs {
                translate,
                axis,
                angle,
                scale,
            } => {
                let r = match axis.try_normalize() {
                    // Quat::from_axis_angle, with libm's sine and cosine instead of the C
                    // library's (which differ between CPUs in the last bit).
                    Some(a) => {
                        let (s, c) = libm::sincosf(0.5 * angle);
                        let v = a * s;
                        Quat::from_xyzw(v.x, v.y, v.z, c)
                    }
                    None => Quat::IDENTITY,
                };
                Mat4::from_scale_rotation_translation(scale, r, translate)
            }
            Self::Matrix(m) => m,
        }
    }
}

/// A group node: a local transform, children, and optionally a mesh leaf with its material.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// Name (used in error messages).
    pub name: String,
    /// Local transform relative to the parent.
    pub transform: Transform,
    /// Child nodes (shared children are drawn once per path: instancing).
    pub children: Vec<NodeId>,
    /// Mesh index and material index drawn at this node, if any.
    pub mesh: Option<(usize, usize)>,
}

/// Errors in a scene graph.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SceneError {
    /// The graph has a cycle through the named node.
    #[error("scene graph has a cycle through node '{0}'; a node may not be its own ancestor")]
    Cycle(String),
    /// A child index is out of range.
    #[error("node '{node}' has a child index {child} that does not exist")]
    DanglingChild {
        /// parent name
        node: String,
        /// child index
        child: usize,
    },
    /// A mesh or material index is out of range.
    #[error("node '{node}' refers to {what} {index}, which does not exist")]
    DanglingLeaf {
        /// node name
        node: String,
        /// "mesh" or "material"
        what: &'static str,
        /// the index
        index: usize,
    },
    /// A world matrix is singular or non-finite, so normals cannot be transformed.
    #[error("node path ending at '{0}' has a singular or non-finite world matrix (zero scale?)")]
    SingularTransform(String),
    /// Too many instances.
    #[error(
        "scene graph expands to {count} mesh instances (paths from a root to a mesh node), over \
         the limit of {limit}; share less, or raise the limit (RenderOptions::max_instances, \
         `shadelab render --max-instances`)"
    )]
    TooManyInstances {
        /// How many instances the graph expands to (saturating).
        count: u64,
        /// the cap
        limit: usize,
    },
    /// Walking the graph would take too many node visits (deep chains above many instances).
    #[error(
        "scene graph traversal would visit {visits} nodes for {instances} mesh instances, over \
         the limit of {limit} visits ({VISITS_PER_INSTANCE} per allowed instance); flatten deep \
         chains of groups, or raise the instance limit (`shadelab render --max-instances`)"
    )]
    TooManyVisits {
        /// Node visits of the traversal (saturating).
        visits: u64,
        /// Mesh instances.
        instances: u64,
        /// the cap
        limit: u64,
    },
    /// Nothing to draw.
    #[error("scene graph has no root node (every node is somebody's child)")]
    NoRoot,
}

/// One drawn instance: a path from a root to a mesh leaf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// Index into [`Scene::meshes`].
    pub mesh: usize,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// The leaf node.
    pub node: NodeId,
    /// Composed `world_from_object = parent × … × local`.
    pub world_from_object: Mat4,
    /// Inverse transpose of the upper 3×3, for normals.
    pub normal_matrix: Mat3,
}

/// The DAG of nodes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SceneGraph {
    /// All nodes.
    pub nodes: Vec<Node>,
}

impl SceneGraph {
    /// Nodes no other node references: the roots that are drawn.
    pub fn roots(&self) -> Vec<NodeId> {
        let mut referenced = vec![false; self.nodes.len()];
        for n in &self.nodes {
            for &c in &n.children {
                if let Some(r) = referenced.get_mut(c) {
                    *r = true;
                }
            }
        }
        (0..self.nodes.len()).filter(|&i| !referenced[i]).collect()
    }

    /// Check children indices and find cycles (iterative three-colour DFS).
    pub fn validate(&self, meshes: usize, materials: usize) -> Result<(), SceneError> {
        for n in &self.nodes {
            if let Some(&child) = n.children.iter().find(|&&c| c >= self.nodes.len()) {
                return Err(SceneError::DanglingChild {
                    node: n.name.clone(),
                    child,
                });
            }
            if let Some((mesh, mat)) = n.mesh {
                if mesh >= meshes {
                    return Err(SceneError::DanglingLeaf {
                        node: n.name.clone(),
                        what: "mesh",
                        index: mesh,
                    });
                }
                if mat >= materials {
                    return Err(SceneError::DanglingLeaf {
                        node: n.name.clone(),
                        what: "material",
                        index: mat,
                    });
                }
            }
        }
        // 0 = unvisited, 1 = on the stack, 2 = done.
        let mut state = vec![0u8; self.nodes.len()];
        for start in 0..self.nodes.len() {
            if state[start] != 0 {
                continue;
            }
            let mut stack: Vec<(NodeId, usize)> = vec![(start, 0)];
            state[start] = 1;
            while let Some(&mut (node, ref mut next)) = stack.last_mut() {
                if let Some(&child) = self.nodes[node].children.get(*next) {
                    *next += 1;
                    match state[child] {
                        0 => {
                            state[child] = 1;
                            stack.push((child, 0));
                        }
                        1 => return Err(SceneError::Cycle(self.nodes[child].name.clone())),
                        _ => {}
                    }
                } else {
                    state[node] = 2;
                    stack.pop();
                }
            }
        }
        if !self.nodes.is_empty() && self.roots().is_empty() {
            return Err(SceneError::NoRoot);
        }
        Ok(())
    }

    /// How many paths lead from a root to each node (saturating), and whether each node has a
    /// mesh at or below it. Counted over a topological order (Kahn), without recursion, in
    /// O(nodes + edges) whatever the number of paths; a shared child is counted once per path.
    pub fn path_counts(&self) -> Result<(Vec<u64>, Vec<bool>), SceneError> {
        let n = self.nodes.len();
        let mut indegree = vec![0usize; n];
        for node in &self.nodes {
            for &c in &node.children {
                let Some(d) = indegree.get_mut(c) else {
                    return Err(SceneError::DanglingChild {
                        node: node.name.clone(),
                        child: c,
                    });
                };
                *d += 1;
            }
        }
        let mut order: Vec<NodeId> = (0..n).filter(|&i| indegree[i] == 0).collect();
        let mut paths = vec![0u64; n];
        for &r in &order {
            paths[r] = 1;
        }
        let mut k = 0;
        while k < order.len() {
            let id = order[k];
            k += 1;
            for &c in &self.nodes[id].children {
                paths[c] = paths[c].saturating_add(paths[id]);
                indegree[c] -= 1;
                if indegree[c] == 0 {
                    order.push(c);
                }
            }
        }
        if order.len() < n {
            let on_cycle = (0..n).find(|&i| indegree[i] > 0).unwrap_or(0);
            return Err(SceneError::Cycle(self.nodes[on_cycle].name.clone()));
        }
        let mut below = vec![false; n];
        for &id in order.iter().rev() {
            let node = &self.nodes[id];
            below[id] = node.mesh.is_some() || node.children.iter().any(|&c| below[c]);
        }
        Ok((paths, below))
    }

    /// Every drawn instance, in depth-first order of the node list (deterministic), at most `limit`.
    ///
    /// The number of instances and of node visits is counted first ([`Self::path_counts`]), so a
    /// graph that expands to too many is rejected before anything is allocated or walked; groups
    /// with no mesh below them are not walked at all. The walk is iterative (no recursion,
    /// whatever the depth); at most `limit × VISITS_PER_INSTANCE` node visits are allowed.
    pub fn instances(&self, limit: usize) -> Result<Vec<Instance>, SceneError> {
        let (paths, below) = self.path_counts()?;
        let count = (0..self.nodes.len())
            .filter(|&i| self.nodes[i].mesh.is_some())
            .fold(0u64, |acc, i| acc.saturating_add(paths[i]));
        if count > limit as u64 {
            return Err(SceneError::TooManyInstances { count, limit });
        }
        let visits = (0..self.nodes.len())
            .filter(|&i| below[i])
            .fold(0u64, |acc, i| acc.saturating_add(paths[i]));
        let visit_limit = (limit as u64)
            .saturating_mul(VISITS_PER_INSTANCE)
            .max(self.nodes.len() as u64);
        if visits > visit_limit {
            return Err(SceneError::TooManyVisits {
                visits,
                instances: count,
                limit: visit_limit,
            });
        }
        let mut out = Vec::with_capacity(count as usize);
        let mut stack: Vec<(NodeId, Mat4)> = Vec::new();
        for root in self.roots().into_iter().rev().filter(|&r| below[r]) {
            stack.push((root, Mat4::IDENTITY));
        }
        while let Some((id, parent)) = stack.pop() {
            let node = &self.nodes[id];
            let world = parent * node.transform.matrix();
            if let Some((mesh, material)) = node.mesh {
                debug_assert!(out.len() < limit, "counted beforehand");
                let m3 = Mat3::from_mat4(world);
                let det = m3.determinant();
                if !det.is_finite() || det.abs() < 1e-30 || !world.is_finite() {
                    return Err(SceneError::SingularTransform(node.name.clone()));
                }
                out.push(Instance {
                    mesh,
                    material,
                    node: id,
                    world_from_object: world,
                    normal_matrix: m3.inverse().transpose(),
                });
            }
            for &c in node.children.iter().rev().filter(|&&c| below[c]) {
                stack.push((c, world));
            }
        }
        Ok(out)
    }
}

/// Everything needed to render one image.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Background colour (where nothing is covered).
    pub background: Vec3,
    /// The camera.
    pub camera: Camera,
    /// Ambient light, lights, specular model, depth cue.
    pub lighting: Lighting,
    /// Materials, referenced by index from nodes.
    pub materials: Vec<Material>,
    /// Meshes, referenced by index from nodes.
    pub meshes: Vec<Mesh>,
    /// The scene graph.
    pub graph: SceneGraph,
}

impl Scene {
    /// A scene holding one mesh at the origin with one material.
    pub fn single(
        mesh: Mesh,
        material: Material,
        camera: Camera,
        lighting: Lighting,
        width: u32,
        height: u32,
    ) -> Self {
        Self {
            width,
            height,
            background: Vec3::ZERO,
            camera,
            lighting,
            materials: vec![material],
            meshes: vec![mesh],
            graph: SceneGraph {
                nodes: vec![Node {
                    name: "mesh".into(),
                    transform: Transform::IDENTITY,
                    children: vec![],
                    mesh: Some((0, 0)),
                }],
            },
        }
    }

    /// The camera's point for "inside the geometry" ([`Camera::inside_test_point`]) when the
    /// winding number of the drawn meshes around it exceeds [`INSIDE_WINDING`]; `None` outside
    /// (or when the graph cannot be expanded within `max_instances` instances). See
    /// [`CameraInside`] for what an analyzer does then.
    pub fn camera_inside(&self, max_instances: usize) -> Option<CameraInside> {
        let winding =
            self.winding_number(self.camera.inside_test_point().as_dvec3(), max_instances);
        (winding > INSIDE_WINDING).then_some(CameraInside { winding })
    }

    /// Generalised winding number of the triangles (fan triangulation) of every drawn instance
    /// around `p`, from van Oosterom & Strackee's solid angle of each triangle, in f64: 1 inside
    /// a closed outward-wound mesh, 0 outside, fractional near open boundaries. The analyzers use
    /// it to tell whether the eye is inside the geometry. 0 when the graph cannot be expanded
    /// within `max_instances` instances.
    pub fn winding_number(&self, p: glam::DVec3, max_instances: usize) -> f64 {
        let Ok(instances) = self.graph.instances(max_instances) else {
            return 0.0;
        };
        let mut omega = 0.0;
        for inst in &instances {
            let mesh = &self.meshes[inst.mesh];
            let m = inst.world_from_object.as_dmat4();
            let sign = m.determinant().signum();
            let world: Vec<glam::DVec3> = mesh
                .positions
                .iter()
                .map(|&q| m.transform_point3(q.as_dvec3()) - p)
                .collect();
            for face in mesh.faces() {
                for k in 1..face.len() - 1 {
                    let [a, b, c] = [face[0], face[k], face[k + 1]].map(|v| world[v as usize]);
                    let (la, lb, lc) = (a.length(), b.length(), c.length());
                    let num = a.dot(b.cross(c));
                    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
                    omega += sign * 2.0 * libm::atan2(num, den);
                }
            }
        }
        omega / (4.0 * std::f64::consts::PI)
    }
}

/// A generalised winding number above this around a point means the point is inside the
/// geometry: 1 inside a closed outward-wound mesh, 0 outside, and 0.5 halfway for an open one.
pub const INSIDE_WINDING: f64 = 0.5;

/// The camera is inside the drawn geometry ([`Scene::camera_inside`]).
///
/// Policy, the same in every analyzer: from inside, the renderer still draws what the camera
/// sees (the inside faces; triangles crossing the eye plane are clipped), so an analyzer whose
/// measure is defined on whatever is rendered warns with [`CameraInside::warning`] and goes on
/// with partial results. An analyzer whose measure is undefined from inside (the silhouette:
/// there is no outline around the camera) refuses with an error naming this same condition
/// ([`CameraInside`]'s `Display`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraInside {
    /// The generalised winding number around the camera's point (> [`INSIDE_WINDING`]).
    pub winding: f64,
}

impl std::fmt::Display for CameraInside {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.condition("mesh"))
    }
}

impl CameraInside {
    /// The condition, naming what the camera is inside ("mesh", "reference mesh", …).
    pub fn condition(&self, what: &str) -> String {
        format!(
            "the camera is inside the {what} (winding number {:.2})",
            self.winding
        )
    }

    /// The warning of an analyzer that goes on from inside.
    pub fn warning(&self) -> String {
        format!(
            "{self}: only the inside faces are seen and triangles crossing the eye plane are              clipped, so the results cover what is visible from there"
        )
    }
}
