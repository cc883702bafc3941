//! Closed-form checks of the highlight analyzer: the designed sweep over tessellation and
//! shininess (loss 1 − cos^n(2δ) with the light at the viewer), the δ-versus-2δ distinction
//! between Blinn–Phong and Phong, a highlight on a vertex, a default scene, and bad input.

mod errors;
mod rendered;
mod scene;
mod sweep;
