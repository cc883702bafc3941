//! Which convention a failing image followed instead (docs/model.md §6): render the scene under
//! each named variation, verify the image against it, and count the failing pixels it explains.

use crate::{Error, Image, Precision, Reference, Verdict, excess};
use glam::{Mat3, Vec3};
use serde::Serialize;
use shadelab_core::{
    AmbientTerm, AttenuationClamp, ClampVertexColors, DepthCueDistance, Diagonal, FlatMode,
    Interpolation, LightKind, NormalMatrix, PhongNormals, PixelCentre, PolygonMode, Projection,
    RenderOptions, Scene, Shading, Specular, SpecularGate, TwoSided,
};

/// A named variation of the conventions, each relative to what the scene asks for (a toggle).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variation {
    /// Affine (screen-space) interpolation instead of perspective-correct, or the reverse.
    Interpolation,
    /// Blinn-Phong (N·H) instead of Phong (R·V), or the reverse.
    Specular,
    /// Point-light attenuation clamped to at most 1, or not.
    AttenuationClamp,
    /// Gouraud vertex colours clamped to [0, 1] before interpolation, or not.
    VertexColorClamp,
    /// Flat shading once per triangle instead of once per polygon, or the reverse.
    FlatPerTriangle,
    /// Polygons drawn by the scanline walk instead of as fans, or the reverse.
    ScanlinePolygons,
    /// The 8-bit image encoded with the other transfer function (sRGB instead of linear).
    Encoding,
    /// The image stored bottom row first.
    RowOrder,
    /// The ambient term without the object colour, I_a k_a instead of I_a k_a O_d, or the
    /// reverse ([`AmbientTerm`]).
    AmbientWithoutOd,
    /// Vertex normals transformed by the model matrix M instead of its inverse transpose, or
    /// the reverse ([`NormalMatrix`]).
    ModelMatrixNormals,
    /// Quads split along the other diagonal (v1–v3 instead of v0–v2), or the reverse
    /// ([`Diagonal`]).
    OtherDiagonal,
    /// Pixel (x, y) sampled at (x, y) instead of its centre (x + ½, y + ½), or the reverse
    /// ([`PixelCentre`]).
    PixelCentres,
    /// Flat colour from each triangle's last vertex, a polygon's first (OpenGL's `GL_FLAT`
    /// provoking vertex) instead of the polygon's centroid and facet normal
    /// ([`FlatMode::ProvokingVertex`]), or the reverse (per polygon).
    ProvokingVertex,
    /// Phong shading's interpolated normals used without renormalising, or the reverse
    /// ([`PhongNormals`]).
    UnnormalizedNormals,
    /// The specular term added where N·L ≤ 0 too, or the reverse ([`SpecularGate`]).
    SpecularUnlit,
    /// The depth cue on the radial distance instead of the eye depth, or the reverse
    /// ([`DepthCueDistance`]).
    RadialDepthCue,
    /// Two-sided lighting (back faces lit with the flipped normal), or the reverse
    /// ([`TwoSided`]).
    TwoSidedLighting,
}

impl Variation {
    /// Every variation, in the order they are tried.
    pub const ALL: [Variation; 17] = [
        Variation::Interpolation,
        Variation::Specular,
        Variation::AttenuationClamp,
        Variation::VertexColorClamp,
        Variation::FlatPerTriangle,
        Variation::ScanlinePolygons,
        Variation::Encoding,
        Variation::RowOrder,
        Variation::AmbientWithoutOd,
        Variation::ModelMatrixNormals,
        Variation::OtherDiagonal,
        Variation::PixelCentres,
        Variation::ProvokingVertex,
        Variation::UnnormalizedNormals,
        Variation::SpecularUnlit,
        Variation::RadialDepthCue,
        Variation::TwoSidedLighting,
    ];

    /// Whether the variation can change anything in this scene and image.
    pub fn applies(self, scene: &Scene, o: &RenderOptions, image: &Image) -> bool {
        let quads = scene
            .meshes
            .iter()
            .any(|m| (0..m.face_count()).any(|f| m.face(f).len() > 3));
        match self {
            Variation::Interpolation => {
                matches!(scene.camera.projection, Projection::Perspective { .. })
                    && o.shading != Shading::Flat
            }
            Variation::Specular | Variation::SpecularUnlit => {
                !scene.lighting.lights.is_empty()
                    && scene.materials.iter().any(|m| m.ks.max_element() > 0.0)
            }
            Variation::UnnormalizedNormals => o.shading == Shading::Phong,
            Variation::RadialDepthCue => scene.lighting.depth_cue.is_some(),
            Variation::TwoSidedLighting => !scene.lighting.lights.is_empty(),
            Variation::AttenuationClamp => scene.lighting.lights.iter().any(|l| {
                matches!(l.kind, LightKind::Point { .. }) && l.attenuation.c != [1.0, 0.0, 0.0]
            }),
            Variation::VertexColorClamp => o.shading == Shading::Gouraud,
            Variation::FlatPerTriangle => o.shading == Shading::Flat && quads,
            Variation::ScanlinePolygons => o.shading != Shading::Flat && quads,
            Variation::Encoding => matches!(image.pixels, crate::Pixels::Png8 { .. }),
            Variation::RowOrder => scene.height > 1,
            Variation::AmbientWithoutOd => {
                scene.lighting.ambient.max_element() > 0.0
                    && scene.materials.iter().any(|m| m.od != Vec3::ONE)
            }
            Variation::ModelMatrixNormals => {
                (o.shading != Shading::Flat || o.flat == FlatMode::ProvokingVertex) && skewed(scene)
            }
            Variation::PixelCentres => true,
            Variation::ProvokingVertex => o.shading == Shading::Flat,
            Variation::OtherDiagonal => {
                o.polygon_mode == PolygonMode::Triangulate
                    && (o.shading != Shading::Flat || o.flat != FlatMode::Polygon)
                    && scene
                        .meshes
                        .iter()
                        .any(|m| (0..m.face_count()).any(|f| m.face(f).len() == 4))
            }
        }
    }

    /// The scene, options and image to verify under this variation.
    fn apply(self, scene: &mut Scene, o: &mut RenderOptions, image: &mut Image) {
        match self {
            Variation::Interpolation => {
                o.interpolation = match o.interpolation {
                    Interpolation::Perspective => Interpolation::Affine,
                    Interpolation::Affine => Interpolation::Perspective,
                }
            }
            Variation::Specular => {
                scene.lighting.specular = match scene.lighting.specular {
                    Specular::Phong => Specular::BlinnPhong,
                    Specular::BlinnPhong => Specular::Phong,
                }
            }
            Variation::AttenuationClamp => {
                for l in &mut scene.lighting.lights {
                    l.attenuation.clamp = match l.attenuation.clamp {
                        AttenuationClamp::None => AttenuationClamp::AtMostOne,
                        AttenuationClamp::AtMostOne => AttenuationClamp::None,
                    }
                }
            }
            Variation::VertexColorClamp => {
                o.clamp_vertex_colors = match o.clamp_vertex_colors {
                    ClampVertexColors::Clamp => ClampVertexColors::Unclamped,
                    ClampVertexColors::Unclamped => ClampVertexColors::Clamp,
                }
            }
            Variation::FlatPerTriangle => {
                o.flat = match o.flat {
                    FlatMode::Polygon => FlatMode::Triangle,
                    FlatMode::Triangle | FlatMode::ProvokingVertex => FlatMode::Polygon,
                }
            }
            Variation::ProvokingVertex => {
                o.flat = match o.flat {
                    FlatMode::ProvokingVertex => FlatMode::Polygon,
                    FlatMode::Polygon | FlatMode::Triangle => FlatMode::ProvokingVertex,
                }
            }
            Variation::ScanlinePolygons => {
                o.polygon_mode = match o.polygon_mode {
                    PolygonMode::Triangulate => PolygonMode::Scanline,
                    PolygonMode::Scanline => PolygonMode::Triangulate,
                }
            }
            // Reading the image the other way is the same as predicting it the other way.
            Variation::Encoding => *image = image.other_encoding(),
            Variation::RowOrder => *image = image.flipped(),
            Variation::AmbientWithoutOd => {
                o.rules.ambient = match o.rules.ambient {
                    AmbientTerm::WithObjectColor => AmbientTerm::WithoutObjectColor,
                    AmbientTerm::WithoutObjectColor => AmbientTerm::WithObjectColor,
                }
            }
            Variation::ModelMatrixNormals => {
                o.normal_matrix = match o.normal_matrix {
                    NormalMatrix::InverseTranspose => NormalMatrix::ModelMatrix,
                    NormalMatrix::ModelMatrix => NormalMatrix::InverseTranspose,
                }
            }
            Variation::PixelCentres => {
                o.pixel_centre = match o.pixel_centre {
                    PixelCentre::Half => PixelCentre::Integer,
                    PixelCentre::Integer => PixelCentre::Half,
                }
            }
            Variation::OtherDiagonal => {
                o.diagonal = match o.diagonal {
                    Diagonal::First => Diagonal::Second,
                    Diagonal::Second => Diagonal::First,
                }
            }
            Variation::UnnormalizedNormals => {
                o.phong_normals = match o.phong_normals {
                    PhongNormals::Renormalized => PhongNormals::Unnormalized,
                    PhongNormals::Unnormalized => PhongNormals::Renormalized,
                }
            }
            Variation::SpecularUnlit => {
                o.rules.specular_gate = match o.rules.specular_gate {
                    SpecularGate::LitOnly => SpecularGate::Always,
                    SpecularGate::Always => SpecularGate::LitOnly,
                }
            }
            Variation::RadialDepthCue => {
                o.rules.depth_cue_distance = match o.rules.depth_cue_distance {
                    DepthCueDistance::EyeDepth => DepthCueDistance::Radial,
                    DepthCueDistance::Radial => DepthCueDistance::EyeDepth,
                }
            }
            Variation::TwoSidedLighting => {
                o.two_sided = match o.two_sided {
                    TwoSided::Off => TwoSided::On,
                    TwoSided::On => TwoSided::Off,
                }
            }
        }
    }

    /// A short name of the variation as the image shows it, given what the scene asks for.
    pub fn name(self, scene: &Scene, o: &RenderOptions) -> &'static str {
        match self {
            Variation::Interpolation => match o.interpolation {
                Interpolation::Perspective => "affine interpolation",
                Interpolation::Affine => "perspective-correct interpolation",
            },
            Variation::Specular => match scene.lighting.specular {
                Specular::Phong => "Blinn-Phong specular",
                Specular::BlinnPhong => "Phong specular",
            },
            Variation::AttenuationClamp => {
                if scene
                    .lighting
                    .lights
                    .iter()
                    .any(|l| l.attenuation.clamp == AttenuationClamp::None)
                {
                    "attenuation clamped to 1"
                } else {
                    "attenuation not clamped"
                }
            }
            Variation::VertexColorClamp => match o.clamp_vertex_colors {
                ClampVertexColors::Clamp => "vertex colours not clamped",
                ClampVertexColors::Unclamped => "vertex colours clamped",
            },
            Variation::FlatPerTriangle => match o.flat {
                FlatMode::Polygon => "flat shading per triangle",
                FlatMode::Triangle | FlatMode::ProvokingVertex => "flat shading per polygon",
            },
            Variation::ScanlinePolygons => match o.polygon_mode {
                PolygonMode::Triangulate => "scanline polygons",
                PolygonMode::Scanline => "triangulated polygons",
            },
            Variation::Encoding => "other 8-bit encoding (sRGB vs linear)",
            Variation::RowOrder => "bottom row first",
            Variation::AmbientWithoutOd => match o.rules.ambient {
                AmbientTerm::WithObjectColor => "ambient without the object colour",
                AmbientTerm::WithoutObjectColor => "ambient with the object colour",
            },
            Variation::ModelMatrixNormals => match o.normal_matrix {
                NormalMatrix::InverseTranspose => "normals by the model matrix",
                NormalMatrix::ModelMatrix => "normals by the inverse transpose",
            },
            Variation::OtherDiagonal => match o.diagonal {
                Diagonal::First => "quads split along the other diagonal",
                Diagonal::Second => "quads split along the first diagonal",
            },
            Variation::PixelCentres => match o.pixel_centre {
                PixelCentre::Half => "pixel centres at integer coordinates",
                PixelCentre::Integer => "pixel centres at half-integer coordinates",
            },
            Variation::ProvokingVertex => match o.flat {
                FlatMode::ProvokingVertex => "flat colour from the centroid",
                FlatMode::Polygon | FlatMode::Triangle => {
                    "flat colour from the provoking vertex (GL_FLAT)"
                }
            },
            Variation::UnnormalizedNormals => match o.phong_normals {
                PhongNormals::Renormalized => "interpolated normals not renormalised",
                PhongNormals::Unnormalized => "interpolated normals renormalised",
            },
            Variation::SpecularUnlit => match o.rules.specular_gate {
                SpecularGate::LitOnly => "specular where N·L ≤ 0",
                SpecularGate::Always => "no specular where N·L ≤ 0",
            },
            Variation::RadialDepthCue => match o.rules.depth_cue_distance {
                DepthCueDistance::EyeDepth => "depth cue on the radial distance",
                DepthCueDistance::Radial => "depth cue on the eye depth",
            },
            Variation::TwoSidedLighting => match o.two_sided {
                TwoSided::Off => "two-sided lighting",
                TwoSided::On => "one-sided lighting",
            },
        }
    }

    /// What the variation means, in a sentence for a student.
    pub fn sentence(self, scene: &Scene, o: &RenderOptions) -> &'static str {
        match (self, self.name(scene, o)) {
            (Variation::Interpolation, "affine interpolation") => {
                "Your renderer interpolates in screen space (affine): values slide across a \
                 receding triangle instead of staying fixed to the surface; divide each \
                 attribute by w, interpolate, and divide by the interpolated 1/w."
            }
            (Variation::Interpolation, _) => {
                "Your renderer interpolates perspective-correctly where the scene asks for \
                 screen-space (affine, noperspective) interpolation."
            }
            (Variation::Specular, "Blinn-Phong specular") => {
                "Your highlight uses the half vector (Blinn-Phong, N·H) where the scene asks \
                 for the reflected vector (Phong, R·V): highlights come out larger."
            }
            (Variation::Specular, _) => {
                "Your highlight uses the reflected vector (Phong, R·V) where the scene asks for \
                 the half vector (Blinn-Phong, N·H)."
            }
            (Variation::AttenuationClamp, "attenuation clamped to 1") => {
                "Your renderer clamps the distance attenuation 1/(c1 + c2 d + c3 d²) to at most \
                 1 (Foley's min(1, ·)); the scene asks for OpenGL's unclamped value, so surfaces \
                 near the light are too dark."
            }
            (Variation::AttenuationClamp, _) => {
                "Your renderer does not clamp the distance attenuation to 1, though the scene \
                 asks for min(1, ·): surfaces near the light are too bright."
            }
            (Variation::VertexColorClamp, "vertex colours not clamped") => {
                "Your Gouraud shading interpolates vertex colours above 1 before clamping; the \
                 scene clamps each vertex colour to [0, 1] first, as OpenGL does."
            }
            (Variation::VertexColorClamp, _) => {
                "Your Gouraud shading clamps vertex colours to [0, 1] before interpolating; the \
                 scene interpolates the unclamped colours."
            }
            (Variation::FlatPerTriangle, "flat shading per triangle") => {
                "Your flat shading lights each triangle on its own, so a quad shows its \
                 diagonal; the model gives a polygon one colour, from its centroid and normal."
            }
            (Variation::FlatPerTriangle, _) => {
                "Your flat shading gives a whole polygon one colour; the scene asks for one \
                 colour per triangle."
            }
            (Variation::ScanlinePolygons, "scanline polygons") => {
                "Your renderer fills polygons with the scanline walk (interpolating along edges \
                 and spans) instead of splitting them into triangles."
            }
            (Variation::ScanlinePolygons, _) => {
                "Your renderer splits polygons into triangles where the scene asks for the \
                 scanline walk."
            }
            (Variation::Encoding, _) => {
                "Your image stores its 8-bit values with the other transfer function: sRGB \
                 where linear is expected (or the reverse); check the --encoding flag or your \
                 writer's gamma."
            }
            (Variation::AmbientWithoutOd, "ambient without the object colour") => {
                "Your ambient term is I_a k_a: it leaves out the object colour O_d, so shadows \
                 come out grey instead of a dark shade of the object's colour; use I_a k_a O_d."
            }
            (Variation::AmbientWithoutOd, _) => {
                "Your ambient term multiplies by the object colour O_d where the scene asks for \
                 I_a k_a alone."
            }
            (Variation::ModelMatrixNormals, "normals by the inverse transpose") => {
                "Your renderer transforms normals with the inverse transpose of the model \
                 matrix where the scene asks for the model matrix itself."
            }
            (Variation::UnnormalizedNormals, "interpolated normals not renormalised") => {
                "Your Phong shading uses the interpolated normal as it is: between two vertex \
                 normals it is shorter than 1, so the middle of every triangle comes out too \
                 dark and highlights too dim; normalise it at every pixel."
            }
            (Variation::UnnormalizedNormals, _) => {
                "Your Phong shading renormalises the interpolated normal where the scene asks \
                 for it as interpolated."
            }
            (Variation::SpecularUnlit, "specular where N·L ≤ 0") => {
                "Your renderer adds the specular term on the side turned away from the light \
                 (N·L ≤ 0), where a mirror direction still points at the viewer: highlights \
                 appear on unlit surfaces; add k_s (R·V)^n only where N·L > 0."
            }
            (Variation::SpecularUnlit, _) => {
                "Your renderer drops the specular term where N·L ≤ 0; the scene asks for it \
                 everywhere."
            }
            (Variation::RadialDepthCue, "depth cue on the radial distance") => {
                "Your depth cue is a function of the distance from the eye, |p − eye|; the model \
                 uses the eye-space depth along the view axis, so your image fades too early \
                 towards its edges."
            }
            (Variation::RadialDepthCue, _) => {
                "Your depth cue uses the eye-space depth where the scene asks for the radial \
                 distance from the eye."
            }
            (Variation::TwoSidedLighting, "two-sided lighting") => {
                "Your renderer lights back faces with the flipped normal (two-sided lighting, \
                 GL_LIGHT_MODEL_TWO_SIDE); the scene lights every face with its own normal, so \
                 the inside of an open surface is lit as its outside."
            }
            (Variation::TwoSidedLighting, _) => {
                "Your renderer lights back faces with their own normals where the scene asks \
                 for two-sided lighting (the flipped normal on back faces)."
            }
            (Variation::ModelMatrixNormals, _) => {
                "Your renderer transforms normals with the model matrix; under a non-uniform \
                 scale they are then no longer perpendicular to the surface. Use the inverse \
                 transpose of its upper 3×3 (the normal matrix) and renormalise."
            }
            (Variation::OtherDiagonal, "quads split along the first diagonal") => {
                "Your renderer splits quads along v0–v2 where the scene asks for v1–v3."
            }
            (Variation::OtherDiagonal, _) => {
                "Your renderer splits each quad along its other diagonal (v1–v3 instead of \
                 v0–v2): interpolated values differ inside the quad, the more so the less \
                 planar or the less evenly lit it is; fan polygons from their first vertex."
            }
            (Variation::PixelCentres, "pixel centres at half-integer coordinates") => {
                "Your renderer samples pixel centres at (x + 0.5, y + 0.5) where the scene asks \
                 for (x, y)."
            }
            (Variation::PixelCentres, _) => {
                "Your renderer samples pixel (x, y) at (x, y), its corner, instead of its centre \
                 (x + 0.5, y + 0.5): the whole image is shifted by half a pixel; add 0.5 to \
                 both coordinates before testing coverage and interpolating."
            }
            (Variation::ProvokingVertex, "flat colour from the centroid") => {
                "Your flat shading lights each polygon at its centroid with its facet normal; \
                 the scene asks for GL_FLAT's colour of the provoking vertex (a triangle's \
                 last, a polygon's first)."
            }
            (Variation::ProvokingVertex, _) => {
                "Your flat shading takes each triangle's colour from its last vertex (a \
                 polygon's from its first), as OpenGL's GL_FLAT does; the model lights a polygon \
                 once, at its centroid with its facet normal."
            }
            (Variation::RowOrder, _) => {
                "Your image is upside down: it stores the bottom row first (as glReadPixels \
                 returns it); row 0 is the top row."
            }
        }
    }
}

/// Whether some instance's transform is not a rotation times a uniform scale (where M n and
/// the normal matrix agree after renormalising), so that normals by the model matrix differ.
fn skewed(scene: &Scene) -> bool {
    let Ok(instances) = scene.graph.instances(MAX_INSTANCES_CHECKED) else {
        return true;
    };
    instances.iter().any(|inst| {
        let m = Mat3::from_mat4(inst.world_from_object);
        let mtm = m.transpose() * m;
        let s = mtm.x_axis.x.max(mtm.y_axis.y).max(mtm.z_axis.z);
        let iso = Mat3::from_diagonal(Vec3::splat(s));
        !(mtm - iso).abs_diff_eq(Mat3::ZERO, SCALE_REL_TOL * s)
    })
}

/// Instances looked at by [`skewed`]; a larger graph is assumed to have a skewed one.
const MAX_INSTANCES_CHECKED: usize = 1 << 20;

/// Relative difference of MᵀM from a multiple of the identity below which a transform counts as
/// a uniform scale: f32 products of a rotation are ~1e-7 off.
const SCALE_REL_TOL: f32 = 1e-4;

/// How well one variation (or a pair) explains the failing pixels.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariationScore {
    /// The variations applied together.
    pub variations: Vec<Variation>,
    /// Their names.
    pub name: String,
    /// Failing pixels that pass under the variation.
    pub explained: u64,
    /// `explained` / failing pixels.
    pub share: f64,
    /// Pixels that passed but fail under the variation.
    pub introduced: u64,
    /// Pixels failing under the variation.
    pub failing: u64,
}

/// The diagnosis of a failing image.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Diagnosis {
    /// `"explained"` or `"unexplained"`.
    pub verdict: &'static str,
    /// The best explanation, if it explains at least [`MIN_SHARE`] of the failing pixels.
    pub best: Option<VariationScore>,
    /// One or two sentences for a student.
    pub sentence: String,
    /// Every variation (and pair) tried, best first.
    pub tried: Vec<VariationScore>,
}

/// Share of the failing pixels an explanation must make pass to be named: a variation that the
/// image followed makes nearly all of them pass (the Mesa tests measure 0.95 or more), while
/// unrelated ones explain little beyond pixels near the tolerance.
pub const MIN_SHARE: f64 = 0.6;

/// A pair is preferred over its best single variation only when it explains this much more of
/// the failing pixels: an image with two differences leaves each single one far short.
pub const PAIR_GAIN: f64 = 0.15;

/// Number of best single variations combined into pairs.
pub const PAIR_CANDIDATES: usize = 4;

fn score(
    scene: &Scene,
    options: &RenderOptions,
    image: &Image,
    p: &Precision,
    base: &[f32],
    vars: &[Variation],
) -> Result<VariationScore, Error> {
    let mut vars = vars.to_vec();
    vars.sort_by_key(|v| Variation::ALL.iter().position(|a| a == v));
    let (mut s, mut o, mut img) = (scene.clone(), *options, image.clone());
    for v in &vars {
        v.apply(&mut s, &mut o, &mut img);
    }
    let r = Reference::new(&s, &o)?;
    let mut ex = excess(&r.bounds(p), &img, p);
    if vars.contains(&Variation::RowOrder) {
        // Back to the image's own rows, so pixel i is the same pixel as in `base`.
        let w = image.width as usize;
        ex = ex.chunks(w).rev().flatten().copied().collect();
    }
    let failing0 = base.iter().filter(|&&e| e > 0.0).count() as u64;
    let explained = base
        .iter()
        .zip(&ex)
        .filter(|&(&b, &e)| b > 0.0 && e == 0.0)
        .count() as u64;
    let introduced = base
        .iter()
        .zip(&ex)
        .filter(|&(&b, &e)| b == 0.0 && e > 0.0)
        .count() as u64;
    Ok(VariationScore {
        variations: vars.clone(),
        name: vars
            .iter()
            .map(|v| v.name(scene, options))
            .collect::<Vec<_>>()
            .join(" + "),
        explained,
        share: explained as f64 / failing0.max(1) as f64,
        introduced,
        failing: ex.iter().filter(|&&e| e > 0.0).count() as u64,
    })
}

/// Net merit of an explanation: pixels it makes pass less pixels it makes fail.
fn merit(s: &VariationScore) -> i64 {
    s.explained as i64 - s.introduced as i64
}

/// Diagnose a failing `verdict` of `image` against `scene` with `options`: every variation that
/// applies, then pairs of the [`PAIR_CANDIDATES`] best.
pub fn diagnose(
    scene: &Scene,
    options: &RenderOptions,
    image: &Image,
    p: &Precision,
    verdict: &Verdict,
) -> Result<Diagnosis, Error> {
    let base = &verdict.excess;
    let mut singles = Vec::new();
    for v in Variation::ALL {
        if v.applies(scene, options, image) {
            singles.push(score(scene, options, image, p, base, &[v])?);
        }
    }
    singles.sort_by_key(|s| std::cmp::Reverse(merit(s)));
    let top: Vec<Variation> = singles
        .iter()
        .filter(|s| s.explained > 0)
        .take(PAIR_CANDIDATES)
        .map(|s| s.variations[0])
        .collect();
    let mut tried = singles.clone();
    let best_single = singles.first().map_or(0.0, |s| s.share);
    if best_single < 1.0 - PAIR_GAIN / 2.0 {
        for i in 0..top.len() {
            for j in i + 1..top.len() {
                tried.push(score(scene, options, image, p, base, &[top[i], top[j]])?);
            }
        }
    }
    tried.sort_by(|a, b| {
        merit(b)
            .cmp(&merit(a))
            .then(a.variations.len().cmp(&b.variations.len()))
    });
    // A pair only when it clearly beats every single variation.
    let best_single = tried.iter().find(|s| s.variations.len() == 1).cloned();
    let best_pair = tried.iter().find(|s| s.variations.len() == 2).cloned();
    let best = match (best_single, best_pair) {
        (Some(s), Some(pr)) if pr.share >= s.share + PAIR_GAIN => Some(pr),
        (Some(s), _) => Some(s),
        (None, pr) => pr,
    }
    .filter(|s| s.share >= MIN_SHARE);
    let sentence = match &best {
        Some(b) => {
            let mut text = format!(
                "{:.0} % of the failing pixels are explained by {}. ",
                100.0 * b.share,
                b.name
            );
            for v in &b.variations {
                text.push_str(v.sentence(scene, options));
                text.push(' ');
            }
            text.trim_end().to_string()
        }
        None => format!(
            "No named variation explains the failing pixels (the best, {}, explains {:.0} %): \
             the image differs from the model in some other way.",
            tried.first().map_or("none", |s| s.name.as_str()),
            100.0 * tried.first().map_or(0.0, |s| s.share)
        ),
    };
    Ok(Diagnosis {
        verdict: if best.is_some() {
            "explained"
        } else {
            "unexplained"
        },
        best,
        sentence,
        tried,
    })
}
