//! The illumination model of the lecture (docs/model.md §1, Foley & van Dam §16.1–16.2):
//!
//! ```text
//! I = I_a k_a O_d + Σ_i f_att,i I_p,i [ k_d O_d max(0, N·L_i) + k_s max(0, R_i·V)^n ]
//! ```
//!
//! followed by atmospheric depth cueing `I' = s0 I + (1 − s0) I_dc`. Every quantity is RGB; the result
//! is HDR (never clamped here). Invariant: every function is total over finite inputs and returns
//! finite values for the validated types built by the constructors in this module.

use glam::Vec3;

/// The specular reflection model (not to be confused with Phong *shading*, [`crate::Shading`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Specular {
    /// Phong 1975: `(R·V)^n` with `R = 2 (N·L) N − L`.
    #[default]
    Phong,
    /// Blinn 1977 / OpenGL fixed function: `(N·H)^n` with `H = normalize(L + V)`.
    BlinnPhong,
}

/// Whether the attenuation factor is clamped to at most 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AttenuationClamp {
    /// OpenGL's form: `1 / (c1 + c2 d + c3 d²)`, unclamped (the default: it matches GL).
    #[default]
    None,
    /// Foley & van Dam eq. 16.8: `min(1, 1 / (c1 + c2 d + c3 d²))`.
    AtMostOne,
}

/// Distance attenuation `f_att = 1 / (c1 + c2 d + c3 d²)` of a point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attenuation {
    /// Constant, linear and quadratic coefficients (c1, c2, c3).
    pub c: [f32; 3],
    /// Clamp policy.
    pub clamp: AttenuationClamp,
}

impl Attenuation {
    /// No attenuation: `f_att = 1` at every distance.
    pub const NONE: Self = Self {
        c: [1.0, 0.0, 0.0],
        clamp: AttenuationClamp::None,
    };

    /// Validated attenuation: the denominator must be finite and positive for every distance d > 0.
    pub fn new(c: [f32; 3], clamp: AttenuationClamp) -> Result<Self, String> {
        if c.iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "attenuation coefficients must be finite, got {c:?}"
            ));
        }
        let [c1, c2, c3] = c;
        let ok = if c3 < 0.0 {
            false
        } else if c3 == 0.0 {
            c1 >= 0.0 && c2 >= 0.0 && (c1 > 0.0 || c2 > 0.0)
        } else if c2 >= 0.0 {
            c1 >= 0.0
        } else {
            // Minimum of the parabola at d* = −c2 / (2 c3) > 0.
            c1 - c2 * c2 / (4.0 * c3) > 0.0
        };
        if ok {
            Ok(Self { c, clamp })
        } else {
            Err(format!(
                "attenuation {c:?} makes c1 + c2 d + c3 d² ≤ 0 at some distance d > 0; \
                 use non-negative coefficients, not all zero (e.g. [1, 0, 0] or [0, 0, 1])"
            ))
        }
    }

    /// The factor at distance `d`.
    #[inline]
    pub fn factor(&self, d: f32) -> f32 {
        let [c1, c2, c3] = self.c;
        let f = 1.0 / (c1 + c2 * d + c3 * d * d);
        match self.clamp {
            AttenuationClamp::None => f,
            AttenuationClamp::AtMostOne => f.min(1.0),
        }
    }
}

impl Default for Attenuation {
    fn default() -> Self {
        Self::NONE
    }
}

/// Where a light is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// A point light at a world position; L and d depend on the shaded point.
    Point {
        /// World-space position.
        position: Vec3,
    },
    /// A light at infinity; `to_light` is the unit vector from any point toward it; f_att = 1.
    Directional {
        /// Unit vector toward the light.
        to_light: Vec3,
    },
}

/// One light source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position or direction.
    pub kind: LightKind,
    /// I_p, RGB, may exceed 1.
    pub intensity: Vec3,
    /// Distance attenuation (ignored for directional lights).
    pub attenuation: Attenuation,
}

impl Light {
    /// A point light with no attenuation.
    pub fn point(position: Vec3, intensity: Vec3) -> Self {
        Self {
            kind: LightKind::Point { position },
            intensity,
            attenuation: Attenuation::NONE,
        }
    }

    /// A directional light; `to_light` is normalised here (a zero vector gives `None`).
    pub fn directional(to_light: Vec3, intensity: Vec3) -> Option<Self> {
        let to_light = to_light.try_normalize()?;
        Some(Self {
            kind: LightKind::Directional { to_light },
            intensity,
            attenuation: Attenuation::NONE,
        })
    }

    /// Unit vector L from `p` toward the light and the attenuation factor there.
    /// A point light located exactly at `p` gives L = 0 (no contribution).
    #[inline]
    pub fn l_and_att(&self, p: Vec3) -> (Vec3, f32) {
        match self.kind {
            LightKind::Directional { to_light } => (to_light, 1.0),
            LightKind::Point { position } => {
                let to = position - p;
                let d = to.length();
                // A distance that overflows f32 (points ~1e19 away) would make f_att NaN via
                // 0 · ∞; such a light contributes nothing, like one at the point itself.
                if d > f32::MIN_POSITIVE * 1e8 && d.is_finite() {
                    (to / d, self.attenuation.factor(d))
                } else {
                    (Vec3::ZERO, 0.0)
                }
            }
        }
    }
}

/// Surface reflectance: `k_a O_d` ambient, `k_d O_d` diffuse, `k_s` specular, exponent n.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient reflection coefficient k_a.
    pub ka: Vec3,
    /// Diffuse reflection coefficient k_d.
    pub kd: Vec3,
    /// Specular reflection coefficient k_s (not multiplied by O_d).
    pub ks: Vec3,
    /// Diffuse colour O_d.
    pub od: Vec3,
    /// Specular exponent n ≥ 0.
    pub n: f32,
}

impl Material {
    /// White plastic: k_a = 1, k_d = 0.8, k_s = 0.5, O_d = white, n = 32.
    pub const PLASTIC: Self = Self {
        ka: Vec3::ONE,
        kd: Vec3::splat(0.8),
        ks: Vec3::splat(0.5),
        od: Vec3::ONE,
        n: 32.0,
    };
    /// Diffuse only: k_a = 0, k_d = 1, k_s = 0, white. Intensity = f_att I_p max(0, N·L).
    pub const LAMBERT: Self = Self {
        ka: Vec3::ZERO,
        kd: Vec3::ONE,
        ks: Vec3::ZERO,
        od: Vec3::ONE,
        n: 1.0,
    };
}

/// Atmospheric depth cueing (Foley & van Dam §16.1.3; OpenGL linear fog for s_f = 1, s_b = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthCue {
    /// Front plane distance z_f (eye-space depth along the view axis).
    pub z_front: f32,
    /// Back plane distance z_b > z_f.
    pub z_back: f32,
    /// Scale factor at and in front of z_f.
    pub s_front: f32,
    /// Scale factor at and behind z_b.
    pub s_back: f32,
    /// Depth-cue colour I_dc.
    pub color: Vec3,
}

impl DepthCue {
    /// Validated depth cue: finite numbers, z_front < z_back.
    pub fn new(
        z_front: f32,
        z_back: f32,
        s_front: f32,
        s_back: f32,
        color: Vec3,
    ) -> Result<Self, String> {
        if ![z_front, z_back, s_front, s_back]
            .iter()
            .all(|x| x.is_finite())
            || !color.is_finite()
        {
            return Err("depth cue values must be finite".into());
        }
        if z_front >= z_back {
            return Err(format!(
                "depth cue needs z_front < z_back, got {z_front} ≥ {z_back}"
            ));
        }
        Ok(Self {
            z_front,
            z_back,
            s_front,
            s_back,
            color,
        })
    }

    /// The scale s0 at eye depth `z0`: s_f in front of z_f, s_b behind z_b, linear between.
    #[inline]
    pub fn scale(&self, z0: f32) -> f32 {
        if z0 <= self.z_front {
            self.s_front
        } else if z0 >= self.z_back {
            self.s_back
        } else {
            let t = (z0 - self.z_front) / (self.z_back - self.z_front);
            self.s_front + t * (self.s_back - self.s_front)
        }
    }

    /// `I' = s0 I + (1 − s0) I_dc`.
    #[inline]
    pub fn apply(&self, i: Vec3, z0: f32) -> Vec3 {
        let s0 = self.scale(z0);
        s0 * i + (1.0 - s0) * self.color
    }
}

/// The lighting environment of a scene: ambient light, lights, reflection model and depth cue.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Lighting {
    /// Ambient intensity I_a.
    pub ambient: Vec3,
    /// Any number of lights.
    pub lights: Vec<Light>,
    /// Specular model.
    pub specular: Specular,
    /// Optional depth cueing.
    pub depth_cue: Option<DepthCue>,
}

/// What the ambient term multiplies (docs/model.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AmbientTerm {
    /// `I_a k_a O_d`: the ambient light reflected in the object's colour. The default.
    #[default]
    WithObjectColor,
    /// `I_a k_a`: the object colour left out (a common slip; shadows come out grey).
    WithoutObjectColor,
}

/// Where the specular term is added (docs/model.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SpecularGate {
    /// Only where N·L > 0: a surface turned away from the light has no highlight. The default.
    #[default]
    LitOnly,
    /// Everywhere, N·L ≤ 0 included (`k_s max(0, R·V)^n` without the N·L test).
    Always,
}

/// What distance the depth cue's scale is a function of (docs/model.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DepthCueDistance {
    /// Eye-space depth along the view axis, `(p − eye)·forward` (OpenGL's fog coordinate). The
    /// default.
    #[default]
    EyeDepth,
    /// The radial distance `|p − eye|` (larger off the view axis).
    Radial,
}

/// The conventions of the model that renderers differ on, beyond the reflection model and the
/// attenuation clamp (which are the scene's: [`Lighting::specular`], [`Attenuation::clamp`]).
/// The default is the lecture's model, docs/model.md §1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct ModelRules {
    /// What the ambient term multiplies.
    pub ambient: AmbientTerm,
    /// Where the specular term is added.
    pub specular_gate: SpecularGate,
    /// The depth cue's distance.
    pub depth_cue_distance: DepthCueDistance,
}

impl ModelRules {
    /// The lecture's model (every field its default).
    pub const DEFAULT: Self = Self {
        ambient: AmbientTerm::WithObjectColor,
        specular_gate: SpecularGate::LitOnly,
        depth_cue_distance: DepthCueDistance::EyeDepth,
    };

    /// The ambient term of ambient light `ia` on `m` under these rules: `I_a k_a O_d` or
    /// `I_a k_a` (multiplied in that order, as every path does).
    #[inline]
    pub fn ambient_term(&self, ia: Vec3, m: &Material) -> Vec3 {
        match self.ambient {
            AmbientTerm::WithObjectColor => ia * m.ka * m.od,
            AmbientTerm::WithoutObjectColor => ia * m.ka,
        }
    }
}

/// Mirror of `l` about `n`: `R = 2 (N·L) N − L` (Foley eq. 16.16).
#[inline]
pub fn reflect(l: Vec3, n: Vec3) -> Vec3 {
    2.0 * n.dot(l) * n - l
}

/// Guarded power: `x^n` for x > 0, and 0 for x ≤ 0 (so `0^0` never lights a surface turned away).
#[inline]
fn spec_pow(x: f32, n: f32) -> f32 {
    // libm's powf, not the C library's (which picks an FMA or a plain variant per CPU at run
    // time): the same bits on every CPU.
    if x > 0.0 { libm::powf(x, n) } else { 0.0 }
}

/// The bracketed per-light term `k_d O_d max(0, N·L) + k_s spec`, without f_att I_p.
/// `n`, `l` and `v` are unit vectors. The specular term is 0 wherever N·L ≤ 0.
#[inline]
pub fn light_term(m: &Material, specular: Specular, n: Vec3, l: Vec3, v: Vec3) -> Vec3 {
    light_term_with(m, specular, SpecularGate::LitOnly, n, l, v)
}

/// [`light_term`] with the specular gate `gate`: under [`SpecularGate::Always`] the specular
/// term is added where N·L ≤ 0 too (the diffuse term stays `max(0, N·L)`).
#[inline]
pub fn light_term_with(
    m: &Material,
    specular: Specular,
    gate: SpecularGate,
    n: Vec3,
    l: Vec3,
    v: Vec3,
) -> Vec3 {
    let n_dot_l = n.dot(l);
    if n_dot_l <= 0.0 && gate == SpecularGate::LitOnly {
        return Vec3::ZERO;
    }
    let spec = match specular {
        Specular::Phong => spec_pow(reflect(l, n).dot(v), m.n),
        Specular::BlinnPhong => match (l + v).try_normalize() {
            Some(h) => spec_pow(n.dot(h), m.n),
            None => 0.0,
        },
    };
    // max(0, N·L), NaN kept (as before the gate existed).
    let diffuse = if n_dot_l <= 0.0 { 0.0 } else { n_dot_l };
    m.kd * m.od * diffuse + m.ks * spec
}

/// Contribution of light `light` at point `p`: `f_att I_p [diffuse + specular]`.
#[inline]
pub fn light_contribution(
    light: &Light,
    m: &Material,
    specular: Specular,
    p: Vec3,
    n: Vec3,
    v: Vec3,
) -> Vec3 {
    light_contribution_with(light, m, specular, SpecularGate::LitOnly, p, n, v)
}

/// [`light_contribution`] with the specular gate `gate` ([`light_term_with`]).
#[inline]
pub fn light_contribution_with(
    light: &Light,
    m: &Material,
    specular: Specular,
    gate: SpecularGate,
    p: Vec3,
    n: Vec3,
    v: Vec3,
) -> Vec3 {
    let (l, att) = light.l_and_att(p);
    if att == 0.0 {
        return Vec3::ZERO;
    }
    att * light.intensity * light_term_with(m, specular, gate, n, l, v)
}

impl Lighting {
    /// The model before depth cueing: ambient plus the sum over lights. HDR, unclamped.
    /// `n` and `v` must be unit vectors.
    pub fn illuminate(&self, m: &Material, p: Vec3, n: Vec3, v: Vec3) -> Vec3 {
        self.illuminate_with(&ModelRules::DEFAULT, m, p, n, v)
    }

    /// [`Lighting::illuminate`] under `rules` (the ambient term and the specular gate; `n` need
    /// not be a unit vector, e.g. for interpolated normals not renormalised).
    pub fn illuminate_with(
        &self,
        rules: &ModelRules,
        m: &Material,
        p: Vec3,
        n: Vec3,
        v: Vec3,
    ) -> Vec3 {
        let mut i = rules.ambient_term(self.ambient, m);
        for light in &self.lights {
            i += light_contribution_with(light, m, self.specular, rules.specular_gate, p, n, v);
        }
        i
    }

    /// The full model at a point with eye-space depth `z0`: illumination, then depth cue.
    pub fn shade(&self, m: &Material, p: Vec3, n: Vec3, v: Vec3, z0: f32) -> Vec3 {
        self.shade_with(&ModelRules::DEFAULT, m, p, n, v, z0)
    }

    /// [`Lighting::shade`] under `rules`; `z0` is the depth cue's distance as
    /// `rules.depth_cue_distance` measures it (the caller's: [`crate::vertex::shade_seen_with`]).
    pub fn shade_with(
        &self,
        rules: &ModelRules,
        m: &Material,
        p: Vec3,
        n: Vec3,
        v: Vec3,
        z0: f32,
    ) -> Vec3 {
        let i = self.illuminate_with(rules, m, p, n, v);
        match &self.depth_cue {
            Some(dc) => dc.apply(i, z0),
            None => i,
        }
    }
}

/// Normalise a normal, guarding vectors too short to normalise reliably (|n|² ≤ 1e-30: near
/// f32's normal range, where glam's `normalize_or_zero` already loses precision at lengths
/// ~1e-22). Returns `None` for such vectors.
#[inline]
pub fn unit_normal(n: Vec3) -> Option<Vec3> {
    let len2 = n.length_squared();
    if len2.is_finite() && len2 > crate::tolerance::MIN_LEN2 {
        Some(n / len2.sqrt())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression (fuzz/raster_triangle crash-55e4a6b9): a point ~1e22 from a light overflowed the
    /// distance to ∞ and made f_att = 1 / (1 + 0·∞) NaN; the light now contributes nothing there.
    #[test]
    fn far_points_get_finite_light() {
        let l = Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::ONE);
        let p = Vec3::new(5.8e22, 0.19, 5.5e-19);
        let (dir, att) = l.l_and_att(p);
        assert!(dir.is_finite() && att.is_finite());
        let lighting = Lighting {
            ambient: Vec3::splat(0.1),
            lights: vec![l],
            ..Default::default()
        };
        let c = lighting.shade(&Material::PLASTIC, p, Vec3::X, Vec3::Z, 0.0);
        assert!(c.is_finite(), "{c}");
    }
}
