//! What a render is asked to do: shading, interpolation, polygon mode, clamping, threads,
//! limits, the Phong evaluation and the code path; and why a render could not be made.

use crate::arch::SimdPath;
use crate::scene::SceneError;
use thiserror::Error;

pub use crate::raster::Interpolation;

/// What is interpolated across a primitive (the *shading* model; see [`crate::Specular`] for
/// the reflection model).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shading {
    /// One evaluation per primitive at its centroid with its facet normal.
    Flat,
    /// Evaluation per vertex with the vertex normal; colours interpolated.
    #[default]
    Gouraud,
    /// Position and normal interpolated, normal renormalised, evaluation per pixel.
    Phong,
}

/// How faces with more than three vertices are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PolygonMode {
    /// Fan triangulation from the face's first vertex.
    #[default]
    Triangulate,
    /// The textbook scanline walk over the whole polygon (orientation dependent).
    Scanline,
}

/// Where flat shading evaluates the model (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FlatMode {
    /// Once per source polygon, at its area centroid with its Newell normal: one colour for the
    /// polygon, as the lecture and modelling tools define it. The default.
    #[default]
    Polygon,
    /// Once per triangle of the fan, at the triangle's centroid with its own normal: a planar
    /// quad lit by a near light shows its diagonal. Scanline polygons have no triangles and
    /// keep one colour.
    Triangle,
    /// OpenGL's `GL_FLAT`: each triangle takes the colour of its provoking (last) vertex, the
    /// model there with that vertex's own normal, unclamped. A scanline polygon (GL's
    /// `GL_POLYGON`) takes its first vertex's.
    ProvokingVertex,
}

/// How vertex normals are taken to world space (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NormalMatrix {
    /// The inverse transpose of the model matrix's upper 3×3, so normals stay perpendicular to
    /// the surface under any linear map. The default.
    #[default]
    InverseTranspose,
    /// The model matrix itself (right only for rotations and uniform scales).
    ModelMatrix,
}

/// What Phong shading does with the interpolated normal (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PhongNormals {
    /// Renormalised at every pixel. The default.
    #[default]
    Renormalized,
    /// Used as interpolated, shorter than 1 inside a primitive (a shader without `normalize`).
    Unnormalized,
}

/// Whether back faces are lit with the flipped normal (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TwoSided {
    /// One-sided: every primitive is lit with its own normals, so a back face seen from the
    /// viewer's side is lit as the other side would be. The default.
    #[default]
    Off,
    /// Two-sided (GL's `GL_LIGHT_MODEL_TWO_SIDE`): a primitive whose screen winding is
    /// clockwise (its winding normal pointing away from the eye) is lit with every normal
    /// negated.
    On,
}

/// Which primitives are discarded by the side they show the eye (docs/model.md §2), as GL's
/// `glCullFace` does when `GL_CULL_FACE` is enabled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Cull {
    /// Every primitive is drawn. The default.
    #[default]
    None,
    /// Back faces (clockwise on screen: the winding normal points away from the eye) are not
    /// drawn. On a closed mesh seen from outside they are all hidden anyway, so the image is the
    /// same and the rasterizer does about half the work.
    Back,
    /// Front faces (counter-clockwise on screen) are not drawn.
    Front,
}

/// Where pixel (x, y) is sampled (docs/model.md §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PixelCentre {
    /// At its centre (x + ½, y + ½), as GL does. The default.
    #[default]
    Half,
    /// At its corner (x, y): the image of the scene shifted by half a pixel right and down.
    Integer,
}

impl PixelCentre {
    /// The clip-from-world matrix of `cam` for a `width × height` image sampled so: the camera's
    /// own for [`PixelCentre::Half`]; for [`PixelCentre::Integer`] followed by a shift of +½ px
    /// in x and y (x_ndc + 1/W, y_ndc − 1/H, times w), which makes the centre sample see what a
    /// corner sample sees.
    pub fn clip_from_world(self, cam: &crate::Camera, width: u32, height: u32) -> glam::Mat4 {
        let m = cam.clip_from_view(width as f32 / height as f32) * cam.view_from_world();
        match self {
            PixelCentre::Half => m,
            PixelCentre::Integer => {
                let shift = glam::Mat4::from_cols(
                    glam::Vec4::X,
                    glam::Vec4::Y,
                    glam::Vec4::Z,
                    glam::Vec4::new(1.0 / width as f32, -1.0 / height as f32, 0.0, 1.0),
                );
                shift * m
            }
        }
    }
}

/// Along which diagonal a convex quad is split (docs/model.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Diagonal {
    /// The fan from the first vertex: v0–v2 for a quad. The default.
    #[default]
    First,
    /// The fan from the second vertex: v1–v3 for a quad (every convex polygon fanned from v1).
    Second,
}

/// Whether Gouraud vertex colours are clamped to [0, 1] before interpolation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ClampVertexColors {
    /// Clamp each vertex colour to [0, 1] first (as OpenGL's fixed function does). The default.
    #[default]
    Clamp,
    /// Interpolate HDR vertex colours.
    Unclamped,
}

/// Which evaluation of the model Phong shading uses per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PhongKernel {
    /// The lane kernel ([`crate::shade`]), within [`crate::tolerance::KERNEL_TOLERANCE`] of the
    /// scalar model. The default.
    #[default]
    Lanes,
    /// The scalar model ([`crate::Lighting::shade`]) pixel by pixel: the exact reference.
    Scalar,
}

/// Largest image (in pixels) rendered unless the options raise it: 2^25 pixels (8K UHD fits),
/// about 1 GB of buffers at ~29 bytes per pixel (plus a few tiles of scratch per thread).
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 25;

/// Largest number of mesh instances a scene graph may expand to unless raised.
pub const DEFAULT_MAX_INSTANCES: usize = 1_000_000;

/// Largest number of transformed vertices (all instances together) unless raised.
pub const DEFAULT_MAX_VERTICES: u64 = 50_000_000;

/// Largest number of triangles (fan triangulation, all instances together) unless raised: the
/// primitive table costs about 64 bytes per triangle and the frame's triangle setup about 240
/// more per triangle that reaches the viewport, so 20 M triangles take up to about 6 GB (a
/// laptop's memory, not a workstation's; raise it where there is more). A mesh with few vertices
/// and many faces is not bounded by [`DEFAULT_MAX_VERTICES`].
pub const DEFAULT_MAX_TRIANGLES: u64 = 20_000_000;

/// Render options (named presets instead of rows of bools).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Shading model.
    pub shading: Shading,
    /// Interpolation across the screen.
    pub interpolation: Interpolation,
    /// How polygons are drawn.
    pub polygon_mode: PolygonMode,
    /// Where flat shading evaluates the model.
    pub flat: FlatMode,
    /// Gouraud vertex colour clamping.
    pub clamp_vertex_colors: ClampVertexColors,
    /// How normals reach world space.
    pub normal_matrix: NormalMatrix,
    /// Whether Phong shading renormalises the interpolated normal.
    pub phong_normals: PhongNormals,
    /// Whether back faces are lit with the flipped normal.
    pub two_sided: TwoSided,
    /// Which faces are not drawn.
    pub cull: Cull,
    /// Where pixels are sampled.
    pub pixel_centre: PixelCentre,
    /// Which diagonal convex polygons are fanned along.
    pub diagonal: Diagonal,
    /// The model's conventions (ambient term, specular gate, depth-cue distance).
    pub rules: crate::illum::ModelRules,
    /// Worker threads (1 or more); the output does not depend on it.
    pub threads: usize,
    /// Cap on width × height.
    pub max_pixels: u64,
    /// Cap on instances.
    pub max_instances: usize,
    /// Cap on transformed vertices.
    pub max_vertices: u64,
    /// Cap on triangles after fan triangulation, all instances together.
    pub max_triangles: u64,
    /// Per-pixel evaluation for Phong shading.
    pub kernel: PhongKernel,
    /// Which compiled copy of the tile loops and the kernel runs; every path gives the same
    /// bits. Asking for one this CPU lacks is [`RenderError::SimdUnavailable`].
    pub simd: SimdPath,
}

impl RenderOptions {
    /// Gouraud, perspective-correct, triangulated, clamped vertex colours, one thread.
    pub const DEFAULT: Self = Self {
        shading: Shading::Gouraud,
        interpolation: Interpolation::Perspective,
        polygon_mode: PolygonMode::Triangulate,
        flat: FlatMode::Polygon,
        clamp_vertex_colors: ClampVertexColors::Clamp,
        normal_matrix: NormalMatrix::InverseTranspose,
        phong_normals: PhongNormals::Renormalized,
        two_sided: TwoSided::Off,
        cull: Cull::None,
        pixel_centre: PixelCentre::Half,
        diagonal: Diagonal::First,
        rules: crate::illum::ModelRules::DEFAULT,
        threads: 1,
        max_pixels: DEFAULT_MAX_PIXELS,
        max_instances: DEFAULT_MAX_INSTANCES,
        max_vertices: DEFAULT_MAX_VERTICES,
        max_triangles: DEFAULT_MAX_TRIANGLES,
        kernel: PhongKernel::Lanes,
        simd: SimdPath::Widest,
    };

    /// The same options with another shading model.
    pub fn with_shading(self, shading: Shading) -> Self {
        Self { shading, ..self }
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why a render could not be made.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum RenderError {
    /// The scene graph is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The image is empty.
    #[error("image size {width}×{height} is empty; width and height must be at least 1")]
    EmptyImage {
        /// width
        width: u32,
        /// height
        height: u32,
    },
    /// The image is larger than allowed.
    #[error(
        "image {width}×{height} = {pixels} pixels exceeds the limit of {limit} pixels \
         (and at most {max_dim} per side); lower --width/--height or raise the limit with --max-pixels"
    )]
    TooLarge {
        /// width
        width: u32,
        /// height
        height: u32,
        /// width × height
        pixels: u64,
        /// the cap
        limit: u64,
        /// per-side cap
        max_dim: u32,
    },
    /// The frame's buffers cannot be allocated (the process's memory limit, or the machine's).
    #[error(
        "image {width}×{height} needs {bytes} bytes of frame buffers, which cannot be allocated; \
         lower --width/--height (or the process's memory limit is too low)"
    )]
    OutOfMemory {
        /// width
        width: u32,
        /// height
        height: u32,
        /// bytes asked for
        bytes: u64,
    },
    /// The options ask for a code path this CPU lacks.
    #[error("SIMD path `{requested}` is not available on this CPU (available: {available})")]
    SimdUnavailable {
        /// the path asked for
        requested: SimdPath,
        /// the paths this CPU has, comma-separated
        available: String,
    },
    /// Too many vertices after instancing.
    #[error(
        "scene expands to {vertices} transformed vertices, over the limit of {limit}; reduce \
         instancing, or raise the limit (RenderOptions::max_vertices, `shadelab render --max-vertices`)"
    )]
    TooManyVertices {
        /// how many
        vertices: u64,
        /// the cap
        limit: u64,
    },
    /// The caller cancelled the frame ([`super::Renderer::render_into_cancellable`]).
    #[error("the render was cancelled")]
    Cancelled,
    /// Too many triangles after instancing.
    #[error(
        "scene expands to {triangles} triangles, over the limit of {limit}; reduce instancing or \
         the meshes, or raise the limit (RenderOptions::max_triangles, `shadelab render --max-triangles`)"
    )]
    TooManyTriangles {
        /// how many (saturating)
        triangles: u64,
        /// the cap
        limit: u64,
    },
}
