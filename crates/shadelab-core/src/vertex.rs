//! The vertex stage (docs/model.md §2): what the renderer computes at every mesh vertex of an
//! instance before assembling primitives — world position, unit world normal and, under Gouraud
//! shading, the vertex colour — and the lighting model as the scene's camera sees a point. The
//! renderer and every analyzer that predicts a rendered value call these, so there is one
//! definition of each rule.
//!
//! Invariant: [`VertexStage`] gives, vertex for vertex, the bits the renderer's vertex stage gives
//! (the same operations in the same order).

use crate::illum::{DepthCueDistance, ModelRules, unit_normal};
use crate::{
    Camera, ClampVertexColors, Instance, Lighting, Material, Mesh, NormalMatrix, PhongNormals,
    Scene,
};
use glam::Vec3;
use std::borrow::Cow;

/// The normal a vertex gets when its transformed normal is too short to normalise (|n|² ≤ 1e-30,
/// [`unit_normal`]), and the fallback of [`fallback_normals`].
pub const FALLBACK_NORMAL: Vec3 = Vec3::Z;

/// The vertex normals the renderer uses for `mesh`: its own, or, when it has none, the
/// area-weighted averages of its faces' normals ([`fallback_normals`]).
pub fn vertex_normals(mesh: &Mesh) -> Cow<'_, [Vec3]> {
    if mesh.normals.is_empty() {
        Cow::Owned(fallback_normals(mesh))
    } else {
        Cow::Borrowed(&mesh.normals)
    }
}

/// Area-weighted vertex normals (the sum of the Newell normals of the faces around each vertex,
/// normalised), the normals of a mesh that has none.
pub fn fallback_normals(mesh: &Mesh) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; mesh.positions.len()];
    for f in 0..mesh.face_count() {
        let n = mesh.face_normal_unnormalized(f);
        for &v in mesh.face(f) {
            acc[v as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| unit_normal(n).unwrap_or(FALLBACK_NORMAL))
        .collect()
}

/// World position of object-space point `p` drawn as `inst`.
#[inline]
pub fn world_position(inst: &Instance, p: Vec3) -> Vec3 {
    inst.world_from_object.transform_point3(p)
}

/// Unit world normal of object-space normal `n` drawn as `inst`: the normal matrix (the inverse
/// transpose of the upper 3×3 of `world_from_object`), renormalised, [`FALLBACK_NORMAL`] when
/// the result is too short to normalise.
#[inline]
pub fn world_normal(inst: &Instance, n: Vec3) -> Vec3 {
    unit_normal(inst.normal_matrix * n).unwrap_or(FALLBACK_NORMAL)
}

/// [`world_normal`] by the matrix `how` names: the normal matrix, or the upper 3×3 of
/// `world_from_object` itself ([`NormalMatrix::ModelMatrix`]), renormalised either way.
#[inline]
pub fn world_normal_by(inst: &Instance, how: NormalMatrix, n: Vec3) -> Vec3 {
    match how {
        NormalMatrix::InverseTranspose => world_normal(inst, n),
        NormalMatrix::ModelMatrix => {
            unit_normal(inst.world_from_object.transform_vector3(n)).unwrap_or(FALLBACK_NORMAL)
        }
    }
}

/// The normal Phong shading lights a pixel with (docs/model.md §2), from the interpolated
/// vertex normals `n`: renormalised (or, under [`PhongNormals::Unnormalized`], as it is), and
/// `fallback` (the facet normal) where `n` is too short to normalise.
#[inline]
pub fn phong_normal(n: Vec3, fallback: Vec3, how: PhongNormals) -> Vec3 {
    match (unit_normal(n), how) {
        (Some(u), PhongNormals::Renormalized) => u,
        (Some(_), PhongNormals::Unnormalized) => n,
        (None, _) => fallback,
    }
}

/// The distance the depth cue is a function of at world point `p`, as `rules` measure it:
/// eye depth (`Camera::eye_depth`) or radial distance `|p − eye|`.
#[inline]
pub fn depth_cue_distance(rules: &ModelRules, camera: &Camera, p: Vec3) -> f32 {
    match rules.depth_cue_distance {
        DepthCueDistance::EyeDepth => camera.eye_depth(p),
        DepthCueDistance::Radial => (p - camera.eye).length(),
    }
}

/// The lighting model (docs/model.md §1) at world point `p` with unit normal `n`, seen by
/// `camera`: its V (`Camera::to_viewer`) and eye depth for the depth cue. Flat, Gouraud and the
/// scalar Phong path all evaluate the model this way.
#[inline]
pub fn shade_seen(
    lighting: &Lighting,
    camera: &Camera,
    material: &Material,
    p: Vec3,
    n: Vec3,
) -> Vec3 {
    lighting.shade(material, p, n, camera.to_viewer(p), camera.eye_depth(p))
}

/// [`shade_seen`] under the model's conventions `rules` (ambient term, specular gate, depth-cue
/// distance); the same bits as [`shade_seen`] under [`ModelRules::DEFAULT`].
#[inline]
pub fn shade_seen_with(
    lighting: &Lighting,
    rules: &ModelRules,
    camera: &Camera,
    material: &Material,
    p: Vec3,
    n: Vec3,
) -> Vec3 {
    let z0 = depth_cue_distance(rules, camera, p);
    lighting.shade_with(rules, material, p, n, camera.to_viewer(p), z0)
}

/// Gouraud's vertex colour (docs/model.md §2): [`shade_seen`] at the vertex's world position and
/// unit world normal, clamped to [0, 1] per channel unless `clamp` is
/// [`ClampVertexColors::Unclamped`].
#[inline]
pub fn gouraud_color(
    lighting: &Lighting,
    camera: &Camera,
    material: &Material,
    clamp: ClampVertexColors,
    p: Vec3,
    n: Vec3,
) -> Vec3 {
    gouraud_color_with(
        lighting,
        &ModelRules::DEFAULT,
        camera,
        material,
        clamp,
        p,
        n,
    )
}

/// [`gouraud_color`] under the model's conventions `rules` ([`shade_seen_with`]).
#[inline]
pub fn gouraud_color_with(
    lighting: &Lighting,
    rules: &ModelRules,
    camera: &Camera,
    material: &Material,
    clamp: ClampVertexColors,
    p: Vec3,
    n: Vec3,
) -> Vec3 {
    let c = shade_seen_with(lighting, rules, camera, material, p, n);
    match clamp {
        ClampVertexColors::Clamp => c.clamp(Vec3::ZERO, Vec3::ONE),
        ClampVertexColors::Unclamped => c,
    }
}

/// The vertex stage of one instance of a scene, vertex by vertex.
#[derive(Clone, Debug)]
pub struct VertexStage<'a> {
    /// The scene (camera and lighting).
    pub scene: &'a Scene,
    /// The instance drawn.
    pub inst: &'a Instance,
    /// Its mesh.
    pub mesh: &'a Mesh,
    /// Its material.
    pub material: &'a Material,
    /// The vertex normals used ([`vertex_normals`]).
    pub normals: Cow<'a, [Vec3]>,
    /// Gouraud's vertex-colour clamp.
    pub clamp: ClampVertexColors,
}

impl<'a> VertexStage<'a> {
    /// The vertex stage of `inst` in `scene`, with the mesh's normals or their fallback.
    pub fn new(scene: &'a Scene, inst: &'a Instance, clamp: ClampVertexColors) -> Self {
        let mesh = &scene.meshes[inst.mesh];
        Self::with_normals(scene, inst, clamp, vertex_normals(mesh))
    }

    /// As [`VertexStage::new`] with the vertex normals given (computed once per mesh by the
    /// caller with [`vertex_normals`] when several instances share a mesh).
    pub fn with_normals(
        scene: &'a Scene,
        inst: &'a Instance,
        clamp: ClampVertexColors,
        normals: Cow<'a, [Vec3]>,
    ) -> Self {
        Self {
            scene,
            inst,
            mesh: &scene.meshes[inst.mesh],
            material: &scene.materials[inst.material],
            normals,
            clamp,
        }
    }

    /// World position of vertex `v`.
    #[inline]
    pub fn world(&self, v: u32) -> Vec3 {
        world_position(self.inst, self.mesh.positions[v as usize])
    }

    /// Unit world normal of vertex `v`.
    #[inline]
    pub fn normal(&self, v: u32) -> Vec3 {
        world_normal(self.inst, self.normals[v as usize])
    }

    /// Gouraud colour of vertex `v`.
    #[inline]
    pub fn gouraud(&self, v: u32) -> Vec3 {
        let s = self.scene;
        gouraud_color(
            &s.lighting,
            &s.camera,
            self.material,
            self.clamp,
            self.world(v),
            self.normal(v),
        )
    }

    /// The model at world point `p` with unit normal `n` in this instance's material, seen by the
    /// scene's camera ([`shade_seen`]).
    #[inline]
    pub fn shade(&self, p: Vec3, n: Vec3) -> Vec3 {
        shade_seen(
            &self.scene.lighting,
            &self.scene.camera,
            self.material,
            p,
            n,
        )
    }
}
