//! Distance attenuation `f_att = 1 / (c1 + c2 d + c3 d²)` (docs/model.md §1): monotone in d, 1 for
//! (1, 0, 0), Foley's clamp never above 1, and `Attenuation::new` accepting exactly the
//! coefficient sets whose denominator stays positive for every d > 0.

use proptest::prelude::*;
use shadelab_core::{Attenuation, AttenuationClamp};

fn clamp_policy() -> impl Strategy<Value = AttenuationClamp> {
    prop_oneof![
        Just(AttenuationClamp::None),
        Just(AttenuationClamp::AtMostOne)
    ]
}

/// Valid non-negative coefficient sets (not all zero).
fn non_negative() -> impl Strategy<Value = [f32; 3]> {
    prop::array::uniform3(prop_oneof![Just(0.0f32), 0.0f32..10.0])
        .prop_filter("not all zero", |c| c.iter().any(|&x| x > 0.0))
}

/// Largest numerator `p` per denominator `q` in the brute-force sample: d = p/q ∈ (0, D_MAX].
const D_MAX: i64 = 50;
/// Denominators of the sampled distances: every d = p/q with q ≤ Q_MAX is sampled.
const Q_MAX: i64 = 48;

/// Brute force over d: with coefficients c_k = a_k / 4 (integers a_k), is
/// c1 + c2 d + c3 d² ≤ 0 at some sampled d = p/q? Evaluated exactly as the integer
/// a1 q² + a2 p q + a3 p² (the denominator times 4 q² > 0), so ties at 0 are exact.
///
/// Why the sample is enough for |a_k| ≤ 12: the parabola's vertex d* = −a2 / (2 a3) has a
/// denominator ≤ 24 ≤ Q_MAX and lies in (0, 6]; every root is below 13 < D_MAX; and where the
/// denominator is negative near d = 0⁺ it is already negative at d = 1/Q_MAX (checked by hand for
/// the extreme a1 = 0, a2 = −1, a3 = 12: root at 1/12 > 1/48).
fn brute_force_nonpositive(a: [i64; 3]) -> bool {
    for q in 1..=Q_MAX {
        for p in 1..=D_MAX * q {
            if a[0] * q * q + a[1] * p * q + a[2] * p * p <= 0 {
                return true;
            }
        }
    }
    false
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// f_att is non-increasing in d for valid non-negative coefficients (exactly, in f32: every
    /// rounding step is monotone), for both clamp policies.
    #[test]
    fn prop_attenuation_monotone_in_distance(c in non_negative(), clamp in clamp_policy(),
                                              d1 in 0.0f32..1e3, dd in 0.0f32..1e3) {
        let att = Attenuation::new(c, clamp).expect("non-negative, not all zero, is valid");
        let (near, far) = (d1, d1 + dd);
        prop_assert!(att.factor(near) >= att.factor(far),
            "f_att({near}) = {} < f_att({far}) = {}", att.factor(near), att.factor(far));
    }

    /// f_att = 1 at every distance for c = (1, 0, 0), the `NONE` attenuation.
    #[test]
    fn prop_attenuation_one_for_unit_constant(d in 0.0f32..1e6, clamp in clamp_policy()) {
        let att = Attenuation::new([1.0, 0.0, 0.0], clamp).expect("valid");
        prop_assert_eq!(att.factor(d), 1.0);
        prop_assert_eq!(Attenuation::NONE.factor(d), 1.0);
    }

    /// Foley & van Dam's clamp: min(1, f_att) ≤ 1, and it equals the unclamped factor wherever
    /// that is ≤ 1.
    #[test]
    fn prop_foley_clamp_at_most_one(c in non_negative(), d in 0.0f32..1e3) {
        let clamped = Attenuation::new(c, AttenuationClamp::AtMostOne).expect("valid");
        let gl = Attenuation::new(c, AttenuationClamp::None).expect("valid");
        prop_assert!(clamped.factor(d) <= 1.0);
        prop_assert_eq!(clamped.factor(d), gl.factor(d).min(1.0));
    }

    /// `Attenuation::new` rejects a coefficient set iff c1 + c2 d + c3 d² ≤ 0 at some d > 0,
    /// judged by an exact brute-force sample over d (coefficients on a grid of quarters so that
    /// boundary cases such as (1, −2, 1), zero at d = 1, occur and are decided exactly).
    #[test]
    fn prop_attenuation_new_rejects_exactly_nonpositive(a in prop::array::uniform3(-12i64..=12),
                                                        clamp in clamp_policy()) {
        let c = a.map(|x| x as f32 / 4.0);
        let bad = brute_force_nonpositive(a);
        let got = Attenuation::new(c, clamp);
        prop_assert_eq!(got.is_err(), bad, "c = {:?}: new() = {:?}, brute force nonpositive = {}", c, got, bad);
        if let Ok(att) = got {
            for d in [1e-3f32, 0.5, 1.0, 7.0, 1e3] {
                let f = att.factor(d);
                prop_assert!(f.is_finite() && f > 0.0, "f_att({}) = {} for {:?}", d, f, c);
            }
        }
    }

    /// The same on arbitrary real coefficients, where the brute force (f64, 4000 log-spaced
    /// distances in [1e-4, 1e4]) decides only clear cases: a sampled denominator below −MARGIN
    /// must be rejected; one above +MARGIN at every sample, with c1 > MARGIN, positive as d → ∞ and
    /// its minimum inside the sampled range, must be accepted.
    #[test]
    fn prop_attenuation_new_matches_brute_force_on_reals(c in prop::array::uniform3(-3.0f32..3.0)) {
        const MARGIN: f64 = 1e-3;
        let q = |d: f64| c[0] as f64 + c[1] as f64 * d + c[2] as f64 * d * d;
        let min_q = (0..4000)
            .map(|k| 10f64.powf(-4.0 + 8.0 * k as f64 / 3999.0))
            .map(q)
            .fold(f64::INFINITY, f64::min);
        // Positive as d → ∞, and a parabola's minimum (if any) inside the sampled range; below
        // 1e-4 the minimum is at least c1 − 3·1e-4 > 0 when c1 > MARGIN.
        let positive_at_infinity = c[2] > 0.0 || (c[2] == 0.0 && c[1] >= 0.0);
        let vertex_sampled = c[2] <= 0.0 || -(c[1] as f64) / (2.0 * c[2] as f64) <= 1e4;
        let got = Attenuation::new(c, AttenuationClamp::None);
        if min_q < -MARGIN {
            prop_assert!(got.is_err(), "{:?} is negative at some d but was accepted", c);
        } else if min_q > MARGIN && positive_at_infinity && vertex_sampled && c[0] as f64 > MARGIN {
            prop_assert!(got.is_ok(), "{:?} stays above {} but was rejected: {:?}", c, MARGIN, got);
        }
    }
}

/// The boundary cases by name: a double root (zero at one distance) and an all-zero set are
/// rejected; the realistic inverse square (0, 0, 1) is accepted.
#[test]
fn analytic_attenuation_boundary_cases() {
    let none = AttenuationClamp::None;
    assert!(
        Attenuation::new([1.0, -2.0, 1.0], none).is_err(),
        "(d − 1)² = 0 at d = 1"
    );
    assert!(Attenuation::new([0.0, 0.0, 0.0], none).is_err());
    assert!(Attenuation::new([1.0, -2.0, 0.5], none).is_err());
    assert!(Attenuation::new([f32::NAN, 0.0, 1.0], none).is_err());
    assert!(Attenuation::new([f32::INFINITY, 0.0, 1.0], none).is_err());
    let inv_sq = Attenuation::new([0.0, 0.0, 1.0], none).expect("inverse square is valid");
    assert_eq!(inv_sq.factor(2.0), 0.25);
    assert!(
        Attenuation::new([1.0, -2.0, 1.01], none).is_ok(),
        "minimum 1 − 1/1.01 > 0"
    );
}
