//! Identities of the illumination model (docs/model.md §1): Lambert's cosine, the mirror vector,
//! linearity in each light, superposition of lights, and the back-facing zero.

use crate::common::{close, unit_vec3, vec3_in};
use proptest::prelude::*;
use shadelab_core::glam::{Quat, Vec3};
use shadelab_core::illum::{light_contribution, light_term, reflect};
use shadelab_core::{
    Attenuation, AttenuationClamp, Light, LightKind, Lighting, Material, Specular,
};

/// f32 products and sums of unit-scale values: a few ULPs of 1 (2^-23 ≈ 1.2e-7) each.
const UNIT_TOL: f32 = 1e-5;

/// Relative tolerance for sums of a handful of HDR terms (each correct to a few ULPs).
const SUM_REL_TOL: f32 = 1e-5;

fn specular() -> impl Strategy<Value = Specular> {
    prop_oneof![Just(Specular::Phong), Just(Specular::BlinnPhong)]
}

fn material() -> impl Strategy<Value = Material> {
    (
        vec3_in(0.0, 1.0),
        vec3_in(0.0, 1.0),
        vec3_in(0.0, 1.0),
        vec3_in(0.0, 1.0),
        0.0f32..200.0,
    )
        .prop_map(|(ka, kd, ks, od, n)| Material { ka, kd, ks, od, n })
}

/// A point light (with a valid, possibly clamped, attenuation) or a directional light.
fn light() -> impl Strategy<Value = Light> {
    let point = (
        vec3_in(-10.0, 10.0),
        vec3_in(0.0, 5.0),
        prop::array::uniform3(0.0f32..2.0),
        any::<bool>(),
    )
        .prop_filter_map("attenuation must be valid", |(p, i, c, clamp)| {
            let clamp = if clamp {
                AttenuationClamp::AtMostOne
            } else {
                AttenuationClamp::None
            };
            let attenuation = Attenuation::new(c, clamp).ok()?;
            Some(Light {
                kind: LightKind::Point { position: p },
                intensity: i,
                attenuation,
            })
        });
    let directional = (unit_vec3(), vec3_in(0.0, 5.0))
        .prop_map(|(l, i)| Light::directional(l, i).expect("unit vector"));
    prop_oneof![point, directional]
}

fn rel_close(a: Vec3, b: Vec3, scale: f32) -> bool {
    close(a, b, SUM_REL_TOL * (1.0 + scale))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Lambert's law: for unit N and L at angle θ, N·L = cos θ, and the diffuse term of a
    /// white k_d = 1 material is max(0, cos θ). L is built by rotating N by θ about an axis
    /// perpendicular to it, so θ is known independently of the dot product.
    #[test]
    fn prop_n_dot_l_is_cos_theta(n in unit_vec3(), helper in unit_vec3(), theta in 0.0f32..std::f32::consts::PI) {
        let axis = n.cross(helper);
        prop_assume!(axis.length() > 0.1);
        let l = Quat::from_axis_angle(axis.normalize(), theta) * n;
        prop_assert!((n.dot(l) - theta.cos()).abs() < UNIT_TOL, "N·L = {} vs cos θ = {}", n.dot(l), theta.cos());
        let d = light_term(&Material::LAMBERT, Specular::Phong, n, l, n);
        let want = theta.cos().max(0.0);
        // light_term returns exactly 0 for N·L ≤ 0, and N·L otherwise.
        prop_assert!(close(d, Vec3::splat(want), UNIT_TOL), "diffuse {d} vs max(0, cos θ) = {want}");
    }

    /// Reflection preserves the angle to the normal: R·N = L·N and |R| = 1, and R lies in the
    /// plane of N and L (R·(N×L) = 0).
    #[test]
    fn prop_reflect_preserves_angle(n in unit_vec3(), l in unit_vec3()) {
        let r = reflect(l, n);
        prop_assert!((r.length() - 1.0).abs() < UNIT_TOL, "|R| = {}", r.length());
        prop_assert!((r.dot(n) - l.dot(n)).abs() < UNIT_TOL, "R·N = {} vs L·N = {}", r.dot(n), l.dot(n));
        prop_assert!(r.dot(n.cross(l)).abs() < UNIT_TOL);
    }

    /// Linearity in each light: scaling light k's intensity I_p by s scales its contribution
    /// by s and changes the total by (s − 1) × that contribution, whatever the other lights do.
    #[test]
    fn prop_linear_in_each_light(
        lights in prop::collection::vec(light(), 1..5),
        k in any::<prop::sample::Index>(),
        s in 0.0f32..8.0,
        m in material(),
        spec in specular(),
        ambient in vec3_in(0.0, 1.0),
        p in vec3_in(-2.0, 2.0),
        n in unit_vec3(),
        v in unit_vec3(),
    ) {
        let k = k.index(lights.len());
        let base = Lighting { ambient, lights: lights.clone(), specular: spec, depth_cue: None };
        let mut scaled = base.clone();
        scaled.lights[k].intensity *= s;
        let c = light_contribution(&base.lights[k], &m, spec, p, n, v);
        let cs = light_contribution(&scaled.lights[k], &m, spec, p, n, v);
        prop_assert!(rel_close(cs, s * c, cs.max_element()), "contribution {cs} vs s·{c}");
        let i0 = base.illuminate(&m, p, n, v);
        let i1 = scaled.illuminate(&m, p, n, v);
        prop_assert!(rel_close(i1 - i0, (s - 1.0) * c, i0.max_element() + i1.max_element()),
            "Δ total {} vs (s − 1) c = {}", i1 - i0, (s - 1.0) * c);
    }

    /// Superposition before the clamp: illuminate(A ∪ B) = I_a k_a O_d + Σ_{i ∈ A ∪ B} contribution_i,
    /// hence illuminate(A ∪ B) = illuminate(A) + illuminate(B) − ambient term.
    #[test]
    fn prop_superposition_of_lights(
        a in prop::collection::vec(light(), 0..4),
        b in prop::collection::vec(light(), 0..4),
        m in material(),
        spec in specular(),
        ambient in vec3_in(0.0, 1.0),
        p in vec3_in(-2.0, 2.0),
        n in unit_vec3(),
        v in unit_vec3(),
    ) {
        let env = |lights: Vec<Light>| Lighting { ambient, lights, specular: spec, depth_cue: None };
        let union: Vec<Light> = a.iter().chain(&b).copied().collect();
        let amb = ambient * m.ka * m.od;
        let sum: Vec3 = union.iter().map(|l| light_contribution(l, &m, spec, p, n, v)).sum::<Vec3>() + amb;
        let iu = env(union.clone()).illuminate(&m, p, n, v);
        prop_assert!(rel_close(iu, sum, sum.max_element()), "illuminate(A∪B) = {iu} vs ambient + Σ = {sum}");
        let ia = env(a.clone()).illuminate(&m, p, n, v);
        let ib = env(b.clone()).illuminate(&m, p, n, v);
        prop_assert!(rel_close(iu, ia + ib - amb, iu.max_element()), "{iu} vs {} ", ia + ib - amb);
    }

    /// The diffuse term is 0 iff N·L ≤ 0 (for k_d O_d > 0), and the specular term is 0 there too
    /// (the model's `specular is 0 wherever N·L ≤ 0`), for both reflection models.
    #[test]
    fn prop_diffuse_zero_iff_back_facing(
        n in unit_vec3(),
        l in unit_vec3(),
        v in unit_vec3(),
        kd in vec3_in(0.05, 1.0),
        ks in vec3_in(0.05, 1.0),
        exponent in 0.0f32..100.0,
        spec in specular(),
    ) {
        let diffuse_only = Material { ka: Vec3::ZERO, kd, ks: Vec3::ZERO, od: Vec3::ONE, n: exponent };
        let specular_only = Material { ka: Vec3::ZERO, kd: Vec3::ZERO, ks, od: Vec3::ONE, n: exponent };
        let d = light_term(&diffuse_only, spec, n, l, v);
        let back = n.dot(l) <= 0.0;
        prop_assert_eq!(d == Vec3::ZERO, back, "diffuse {} with N·L = {}", d, n.dot(l));
        prop_assert!(d.min_element() >= 0.0);
        let s = light_term(&specular_only, spec, n, l, v);
        if back {
            prop_assert_eq!(s, Vec3::ZERO, "specular {} with N·L = {}", s, n.dot(l));
        }
        prop_assert!(s.min_element() >= 0.0);
    }
}

/// The same zero through a point light and `Lighting::illuminate`: a surface facing away from a
/// point light receives only ambient light.
#[test]
fn analytic_point_light_behind_surface_gives_ambient_only() {
    let m = Material::PLASTIC;
    let env = Lighting {
        ambient: Vec3::splat(0.2),
        lights: vec![Light::point(Vec3::new(0.0, 0.0, -3.0), Vec3::ONE)],
        specular: Specular::Phong,
        depth_cue: None,
    };
    let i = env.illuminate(&m, Vec3::ZERO, Vec3::Z, Vec3::Z);
    assert_eq!(i, Vec3::splat(0.2) * m.ka * m.od);
    // Facing it: diffuse 0.8 plus the mirror highlight k_s = 0.5 (R = V = N).
    let env = Lighting {
        lights: vec![Light::point(Vec3::new(0.0, 0.0, 3.0), Vec3::ONE)],
        ..env
    };
    let i = env.illuminate(&m, Vec3::ZERO, Vec3::Z, Vec3::Z);
    assert!(close(i, Vec3::splat(0.2 + 0.8 + 0.5), UNIT_TOL), "{i}");
}
