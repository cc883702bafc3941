//! Strategies and small helpers shared by the test modules.

use proptest::prelude::*;
use shadelab_core::glam::Vec3;

/// A unit vector, uniformly distributed on the sphere (Archimedes: z uniform in [−1, 1] and an
/// azimuth uniform in [0, 2π) give the uniform measure; no rejection, so it shrinks well).
pub fn unit_vec3() -> impl Strategy<Value = Vec3> + Clone {
    (-1.0f32..=1.0, 0.0f32..std::f32::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize()
    })
}

/// A vector with components in `lo..hi`.
pub fn vec3_in(lo: f32, hi: f32) -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(lo..hi).prop_map(Vec3::from_array)
}

/// Componentwise `|a − b| ≤ tol`.
pub fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}
