//! The enumerated flags as clap `ValueEnum`s, so that `--help` lists every choice and a wrong
//! value is refused by clap with the list; each maps onto the library's own type.

use clap::ValueEnum;

/// `--shading`: the shading model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShadingArg {
    /// One colour per polygon (the model at its area centroid with its facet normal).
    Flat,
    /// Colours at the vertices, interpolated.
    Gouraud,
    /// Normals interpolated, the model evaluated per pixel.
    Phong,
}

impl From<ShadingArg> for shadelab_core::Shading {
    fn from(s: ShadingArg) -> Self {
        match s {
            ShadingArg::Flat => Self::Flat,
            ShadingArg::Gouraud => Self::Gouraud,
            ShadingArg::Phong => Self::Phong,
        }
    }
}

/// `--interpolation`: how attributes are interpolated across a triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum InterpolationArg {
    /// Perspective-correct (divided by w).
    Perspective,
    /// Affine in screen space (the classic Gouraud/Phong hardware).
    Affine,
}

impl From<InterpolationArg> for shadelab_core::Interpolation {
    fn from(s: InterpolationArg) -> Self {
        match s {
            InterpolationArg::Perspective => Self::Perspective,
            InterpolationArg::Affine => Self::Affine,
        }
    }
}

/// `--flat`: where flat shading evaluates the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FlatArg {
    /// Once per polygon, at its area centroid with its Newell normal (the default).
    Polygon,
    /// Once per fan triangle, at its centroid with its own normal (a quad shows its diagonal).
    Triangle,
    /// OpenGL's GL_FLAT: each triangle's last vertex's colour (a polygon's first vertex's).
    ProvokingVertex,
}

impl From<FlatArg> for shadelab_core::FlatMode {
    fn from(f: FlatArg) -> Self {
        match f {
            FlatArg::Polygon => Self::Polygon,
            FlatArg::Triangle => Self::Triangle,
            FlatArg::ProvokingVertex => Self::ProvokingVertex,
        }
    }
}

/// Defines a `ValueEnum` whose variants map one to one onto a core enum's.
macro_rules! value_enum {
    ($(#[$doc:meta])* $name:ident => $core:path { $($(#[$vdoc:meta])* $v:ident => $cv:ident),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
        pub enum $name {
            $($(#[$vdoc])* $v),+
        }

        impl From<$name> for $core {
            fn from(a: $name) -> Self {
                match a {
                    $($name::$v => <$core>::$cv),+
                }
            }
        }
    };
}

value_enum! {
    /// `--normal-matrix`: how vertex normals reach world space.
    NormalMatrixArg => shadelab_core::NormalMatrix {
        /// The inverse transpose of the model matrix (the default).
        InverseTranspose => InverseTranspose,
        /// The model matrix itself (wrong under a non-uniform scale).
        Model => ModelMatrix,
    }
}

value_enum! {
    /// `--phong-normals`: what Phong shading does with the interpolated normal.
    PhongNormalsArg => shadelab_core::PhongNormals {
        /// Renormalised at every pixel (the default).
        Renormalized => Renormalized,
        /// Used as interpolated (shorter than 1 inside a triangle).
        Unnormalized => Unnormalized,
    }
}

value_enum! {
    /// `--cull`: which faces are not drawn.
    CullArg => shadelab_core::Cull {
        /// Every face is drawn (the default).
        None => None,
        /// Back faces (clockwise on screen) are not drawn: the same image of a closed mesh seen
        /// from outside, about half the rasterizer's work.
        Back => Back,
        /// Front faces (counter-clockwise on screen) are not drawn.
        Front => Front,
    }
}

value_enum! {
    /// `--two-sided`: whether back faces are lit with the flipped normal.
    TwoSidedArg => shadelab_core::TwoSided {
        /// One-sided lighting (the default).
        Off => Off,
        /// Back faces (clockwise on screen) lit with their normals negated.
        On => On,
    }
}

value_enum! {
    /// `--pixel-centre`: where pixel (x, y) is sampled.
    PixelCentreArg => shadelab_core::PixelCentre {
        /// At (x + ½, y + ½) (the default).
        Half => Half,
        /// At (x, y).
        Integer => Integer,
    }
}

value_enum! {
    /// `--diagonal`: along which diagonal convex quads are split.
    DiagonalArg => shadelab_core::Diagonal {
        /// Fan from the first vertex, v0–v2 (the default).
        First => First,
        /// Fan from the second vertex, v1–v3.
        Second => Second,
    }
}

value_enum! {
    /// `--ambient`: what the ambient term multiplies.
    AmbientArg => shadelab_core::AmbientTerm {
        /// I_a k_a O_d (the default).
        WithObjectColor => WithObjectColor,
        /// I_a k_a, without the object colour.
        WithoutObjectColor => WithoutObjectColor,
    }
}

value_enum! {
    /// `--specular-gate`: where the specular term is added.
    SpecularGateArg => shadelab_core::SpecularGate {
        /// Only where N·L > 0 (the default).
        LitOnly => LitOnly,
        /// Everywhere, N·L ≤ 0 included.
        Always => Always,
    }
}

value_enum! {
    /// `--depth-cue-distance`: what distance the depth cue is a function of.
    DepthCueDistanceArg => shadelab_core::DepthCueDistance {
        /// Eye-space depth along the view axis (the default).
        EyeDepth => EyeDepth,
        /// Radial distance from the eye.
        Radial => Radial,
    }
}

/// `--weighting`: how face normals are weighted into a vertex normal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WeightingArg {
    /// Weight 1 per incident face.
    Uniform,
    /// Weight = face area.
    Area,
    /// Weight = the corner's interior angle.
    Angle,
    /// Max's weights, exact for vertices on a sphere.
    Max,
}

impl From<WeightingArg> for shadelab_mesh::normals::Weighting {
    fn from(w: WeightingArg) -> Self {
        match w {
            WeightingArg::Uniform => Self::Uniform,
            WeightingArg::Area => Self::Area,
            WeightingArg::Angle => Self::Angle,
            WeightingArg::Max => Self::Max,
        }
    }
}

/// `--deny`: the lowest severity that makes the exit status 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SeverityArg {
    /// Errors only.
    Error,
    /// Warnings and errors.
    Warning,
    /// Every finding.
    Note,
}

impl From<SeverityArg> for shadelab_lint::Severity {
    fn from(s: SeverityArg) -> Self {
        match s {
            SeverityArg::Error => Self::Error,
            SeverityArg::Warning => Self::Warning,
            SeverityArg::Note => Self::Note,
        }
    }
}

/// `--color`: colour in diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, ValueEnum)]
pub enum ColorChoice {
    /// On a terminal, unless `NO_COLOR` is set to a non-empty value.
    #[default]
    Auto,
    /// Always (also into pipes and files).
    Always,
    /// Never.
    Never,
}

/// `analyze highlights --component`: what is compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ComponentArg {
    /// The specular term alone, as the closed form assumes.
    Specular,
    /// The total colour.
    Total,
}

/// `analyze highlights --placement`: where the sweep puts the highlight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlacementArg {
    /// At an edge midpoint (the worst case for Gouraud).
    EdgeMidpoint,
    /// At a vertex (the best case).
    Vertex,
    /// Both.
    Both,
}

/// `analyze mach-bands --signal`: the value analysed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SignalArg {
    /// Luminance of the HDR colour.
    Luminance,
    /// The mesh's scalar attribute.
    Scalar,
}

/// `analyze normals --vertex-normals`: the vertex normals under test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum VertexNormalsArg {
    /// The mesh's own.
    Given,
    /// Recomputed on the welded mesh, weight 1 per face.
    Uniform,
    /// Recomputed, area-weighted.
    Area,
    /// Recomputed, angle-weighted.
    Angle,
    /// Recomputed with Max's weights.
    Max,
}

/// `analyze rotation --quantity`: what is followed as the mesh turns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum QuantityArg {
    /// The scalars if the mesh has them, else Gouraud luminance.
    Auto,
    /// The mesh's scalar attribute.
    Scalar,
    /// Gouraud luminance.
    Gouraud,
}
