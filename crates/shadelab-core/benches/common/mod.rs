//! Code shared by the core's benches.

pub mod perf_scene;
