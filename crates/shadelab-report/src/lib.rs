//! The edge of shadelab: everything that touches files. Safe output (temporary file, then rename),
//! PNG and EXR images of render buffers, plots, image comparison (FLIP), report pages and the
//! `shadelab report` engine. Invariant: no function here leaves a half-written file at its
//! destination, and a report folder is replaced only by a complete one.

pub mod compare;
pub mod file_ids;
pub mod hash;
pub mod images;
pub mod output;
pub mod page;
pub mod plots;
pub mod progress;
pub mod staging;
pub mod suite;
