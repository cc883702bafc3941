//! Depth cueing `I' = s0 I + (1 − s0) I_dc` (docs/model.md §1, Foley & van Dam §16.1.3): the result
//! lies between I and I_dc, and with s_f = 1, s_b = 0 it is exactly OpenGL's linear fog.

use crate::common::vec3_in;
use proptest::prelude::*;
use shadelab_core::DepthCue;

/// f32 blend of values up to 10: a few ULPs of 10 (2^-20 ≈ 1e-6).
const BLEND_TOL: f32 = 4e-6;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// For s_f, s_b ∈ [0, 1] and any depth z0, I' lies componentwise between I and I_dc.
    #[test]
    fn prop_depth_cue_between_i_and_idc(
        z_front in -10.0f32..50.0, span in 0.01f32..50.0, s_front in 0.0f32..=1.0, s_back in 0.0f32..=1.0,
        color in vec3_in(0.0, 10.0), i in vec3_in(0.0, 10.0), z0 in -20.0f32..120.0,
    ) {
        let dc = DepthCue::new(z_front, z_front + span, s_front, s_back, color).expect("valid");
        let s0 = dc.scale(z0);
        prop_assert!((0.0..=1.0).contains(&s0), "s0 = {s0}");
        let out = dc.apply(i, z0);
        let (lo, hi) = (i.min(color), i.max(color));
        prop_assert!(out.cmpge(lo - BLEND_TOL).all() && out.cmple(hi + BLEND_TOL).all(),
            "I' = {out} outside [{lo}, {hi}]");
    }

    /// With s_f = 1, s_b = 0 the scale is OpenGL's linear fog factor
    /// f = clamp((end − z) / (end − start), 0, 1) with start = z_f, end = z_b, and
    /// I' = f I + (1 − f) C_fog.
    #[test]
    fn prop_depth_cue_is_linear_fog(
        start in 0.0f32..50.0, span in 0.01f32..50.0, z0 in -20.0f32..120.0,
        fog in vec3_in(0.0, 1.0), i in vec3_in(0.0, 10.0),
    ) {
        let end = start + span;
        let dc = DepthCue::new(start, end, 1.0, 0.0, fog).expect("valid");
        let f = ((end - z0) / (end - start)).clamp(0.0, 1.0);
        prop_assert!((dc.scale(z0) - f).abs() <= BLEND_TOL, "s0 = {} vs fog f = {}", dc.scale(z0), f);
        let gl = f * i + (1.0 - f) * fog;
        prop_assert!((dc.apply(i, z0) - gl).abs().max_element() <= BLEND_TOL * 4.0);
    }
}

/// Invalid depth cues are rejected: back plane not behind the front one, non-finite values.
#[test]
fn analytic_depth_cue_rejects_bad_planes() {
    use shadelab_core::glam::Vec3;
    assert!(DepthCue::new(5.0, 5.0, 1.0, 0.0, Vec3::ZERO).is_err());
    assert!(DepthCue::new(6.0, 5.0, 1.0, 0.0, Vec3::ZERO).is_err());
    assert!(DepthCue::new(1.0, f32::INFINITY, 1.0, 0.0, Vec3::ZERO).is_err());
    assert!(DepthCue::new(1.0, 5.0, f32::NAN, 0.0, Vec3::ZERO).is_err());
}
