//! Closed-form checks of the perspective analyzer (docs/model.md §4): an attribute running 0→1
//! along an edge with depth ratio ρ has a largest affine error of (√ρ − 1)/(√ρ + 1).

mod bound;
mod given;
mod per_pixel;
mod receding_quad;
