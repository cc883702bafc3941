//! Integration tests of the shading core: identities of the illumination model (`illum`,
//! `attenuation`, `depth_cue`), normal transformation (`normals`), and the rasterizer checked
//! against a naive per-pixel reference (`reference`) and for watertight coverage (`coverage`).
//!
//! Every property test states its identity in its doc comment; every tolerance is a named constant
//! with its reason.

mod attenuation;
mod common;
mod conventions;
mod coverage;
mod depth_cue;
mod flat;
mod illum;
mod normals;
mod reference;
mod winding;
