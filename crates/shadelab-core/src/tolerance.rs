//! The core's named tolerances, each with its reason (docs/model.md §5).

/// Smallest squared length a vector may have to be normalised (normals, V, L, Blinn's H).
/// Below it the square root is near f32's smallest normal numbers (√1e-30 = 1e-15; f32's normal
/// range starts at 1.2e-38) and the division loses bits; such vectors count as degenerate (a
/// normal falls back to the facet normal, a direction to "at the light" or "no highlight").
pub const MIN_LEN2: f32 = 1e-30;

/// Largest difference (absolute, per channel) allowed between the lane kernel
/// ([`crate::shade`]) and the exact scalar model ([`crate::Lighting::shade`]): x^n is accurate to
/// ~n ulp relative (≤ 1.5e-5 at n = 256) by squaring and ~1e-6 through the polynomials,
/// contributions below 2^−24 are dropped, and the rest differs by f32 rounding (the order of
/// operations), amplified at most by n·x^(n−1) ≤ 200 in the specular term; 1e-4 is the accuracy
/// the analyzers need (1/255 ≈ 3.9e-3 is one 8-bit step).
pub const KERNEL_TOLERANCE: f32 = 1e-4;
