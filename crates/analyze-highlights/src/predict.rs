//! The closed form of the highlight a Gouraud interpolant misses (docs/model.md §4).
//!
//! Gouraud shading evaluates the model only at vertices, and a linear interpolant never exceeds
//! its largest vertex value, so its peak is the specular term at the vertex normal nearest the
//! mirror normal; per-pixel (Phong) shading reaches the true peak k_s where the interpolated
//! normal equals the mirror normal H = normalize(L + V). With α the angle between a normal N and
//! H, and β the angle between H and L (or V):
//!
//! - Blinn–Phong, (N·H)^n = cos^n α exactly, whatever the direction of the offset: the relative
//!   loss is `1 − cos^n(δ)` with δ the angle from H to the nearest vertex normal.
//! - Phong, (R·V)^n with R = 2(N·L)N − L: if N is tilted from H by α *within* the plane of L and
//!   V, then L, N, R, V sit at angles β, α, 2α − β, −β in that plane and R·V = cos 2α. If N is
//!   tilted perpendicular to that plane, R·V = 2(N·L)(N·V) − L·V = 1 − 2 cos²β sin²α, which is
//!   larger. Both agree, R·V = cos 2α for every direction of tilt, exactly when β = 0: light and
//!   viewer in the same direction. The designed scenes ([`crate::sweep`]) put the light at the
//!   viewer (orthographic view, directional light, L = V), where the loss is exactly
//!   `1 − max(0, cos 2δ)^n`. Elsewhere that expression bounds the deficit *at the vertex* from
//!   above (R·V ≥ cos 2α), but not the measured loss: an image samples the Gouraud interpolant
//!   at pixel centres, which miss the vertex unless the scene is designed so (as the sweeps are),
//!   and lose more.
//!
//! Both forms also assume the Phong-shaded peak reaches k_s (a pixel centre where the
//! interpolated normal equals H) and that the vertex nearest H carries the Gouraud maximum.
//!
//! Invariant: predictions are in [0, 1] and the functions are total over finite inputs.

use serde::Serialize;
use shadelab_core::Specular;

/// Relative loss of the specular peak when the nearest vertex normal is δ (radians) from the
/// mirror normal: `1 − cos^n(δ)` (Blinn–Phong) or `1 − max(0, cos 2δ)^n` (Phong).
pub fn predicted_loss(specular: Specular, delta: f64, n: f64) -> f64 {
    let c = match specular {
        Specular::BlinnPhong => delta.cos(),
        Specular::Phong => (2.0 * delta).cos(),
    };
    if c <= 0.0 {
        1.0
    } else {
        (1.0 - c.powf(n)).clamp(0.0, 1.0)
    }
}

/// The formula [`predicted_loss`] uses for a reflection model, for reports.
pub fn formula(specular: Specular) -> &'static str {
    match specular {
        Specular::BlinnPhong => "1 - cos^n(delta)",
        Specular::Phong => "1 - max(0, cos(2 delta))^n",
    }
}

/// The closed-form prediction for one image.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Prediction {
    /// Angle between the mirror normal H and the nearest vertex normal, degrees.
    pub delta_deg: f64,
    /// Specular exponent n of the material at that vertex.
    pub shininess: f64,
    /// The predicted relative peak loss.
    pub predicted_loss: f64,
    /// The formula used.
    pub formula: &'static str,
    /// Whether the formula is exact for this geometry (Blinn–Phong with a directional light and
    /// an orthographic view; Phong when also L = V), given the pixel-centre conditions of the
    /// module docs. Otherwise it is a guide only.
    pub exact: bool,
    /// Mesh vertex (instance, vertex id) nearest the mirror normal.
    pub nearest_vertex: [u32; 2],
}
