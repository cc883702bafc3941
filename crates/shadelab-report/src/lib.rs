//! The edge of shadelab: everything that touches files. Safe output (temporary file, then rename),
//! PNG and EXR images of render buffers, and (to come) plots and report pages. Invariant: no
//! function here leaves a half-written file at its destination.

pub mod images;
pub mod output;
pub mod plots;
