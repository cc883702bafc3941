//! The scene graph (a DAG of groups with local transforms and mesh leaves) and the scene that holds
//! it with its camera, lights and materials. Invariant: [`SceneGraph::instances`] visits every path
//! from a root to a mesh leaf exactly once, without recursion, and rejects cycles.

use crate::{Camera, Lighting, Material, Mesh, RenderOptions};
use glam::{Mat3, Mat4, Quat, Vec3};
use thiserror::Error;

/// Index of a node in [`SceneGraph::nodes`].
pub type NodeId = usize;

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
                    Some(a) => Quat::from_axis_angle(a, angle),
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
        "scene graph expands to more than {limit} mesh instances; raise the limit or share less"
    )]
    TooManyInstances {
        /// the cap
        limit: usize,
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

    /// Every drawn instance, in depth-first order of the node list (deterministic), at most `limit`.
    pub fn instances(&self, limit: usize) -> Result<Vec<Instance>, SceneError> {
        let mut out = Vec::new();
        let mut stack: Vec<(NodeId, Mat4)> = Vec::new();
        for root in self.roots().into_iter().rev() {
            stack.push((root, Mat4::IDENTITY));
        }
        while let Some((id, parent)) = stack.pop() {
            let node = &self.nodes[id];
            let world = parent * node.transform.matrix();
            if let Some((mesh, material)) = node.mesh {
                if out.len() >= limit {
                    return Err(SceneError::TooManyInstances { limit });
                }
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
            for &c in node.children.iter().rev() {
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
    /// Shading model, interpolation and other render options.
    pub options: RenderOptions,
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
            options: RenderOptions::default(),
        }
    }
}
