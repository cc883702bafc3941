//! The shading core of shadelab: the lecture's illumination model, flat / Gouraud / Phong shading,
//! a look-at camera, a DAG scene graph and a software rasterizer. No file or terminal I/O, no clock.
//!
//! # Conventions (stated once, here)
//! - Right-handed world, y up, column vectors (`p_world = world_from_object * p_object`), radians.
//! - Colours are linear RGB `Vec3`; intensities may exceed 1 (HDR) and are clamped only on 8-bit output.
//! - Pixel (x, y) has its centre at (x + 0.5, y + 0.5); image row 0 is the top row.
//! - OpenGL projections (clip space z in [-w, w]), depth test less-than on window depth in [0, 1].
//! - Screen positions are snapped to 1/256 px (8 sub-pixel bits, as conformant rasterizers do) and
//!   edge functions are exact integers, so the top-left fill rule covers every pixel centre of a
//!   shared edge exactly once.

pub mod arch;
pub mod buffers;
pub mod camera;
pub mod illum;
pub mod mesh;
pub mod raster;
pub mod render;
pub mod scene;
pub mod shade;
pub mod stats;
pub mod tolerance;
pub mod vertex;

pub use arch::SimdPath;
pub use buffers::{Framebuffer, NO_PRIM, Outputs};
pub use camera::{Camera, CameraError, Projection};
pub use illum::{
    AmbientTerm, Attenuation, AttenuationClamp, DepthCue, DepthCueDistance, Light, LightKind,
    Lighting, Material, ModelRules, Specular, SpecularGate,
};
pub use mesh::{Mesh, MeshError};
pub use render::{
    ClampVertexColors, Cull, Diagonal, FlatMode, Interpolation, NormalMatrix, PhongKernel,
    PhongNormals, PixelCentre, PolygonMode, Primitive, RenderError, RenderOptions, RenderOutput,
    Renderer, Shading, TwoSided, render, render_into,
};
pub use scene::{
    CameraInside, INSIDE_WINDING, Instance, Node, NodeId, Scene, SceneError, SceneGraph, Transform,
};

pub use glam;
