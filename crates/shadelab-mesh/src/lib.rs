//! The mesh layer of shadelab, built on [`shadelab_core::Mesh`] (the one mesh type: polygons
//! kept, single-indexed):
//! - [`generate`]: generators named with their parameters (`"uv-sphere-32x16"`), each with the
//!   analytic surface it approximates, and the registry [`generate::generate`];
//! - [`triangulate`]: fan or chosen-diagonal triangulation on demand;
//! - [`normals`]: vertex normals (uniform, area, angle, Max weightings), crease splitting, welding;
//! - [`topology`]: edge adjacency, boundary / non-manifold edges, duplicates, T-junctions;
//! - [`obj`]: OBJ input (its own reader of the exporters' dialects) and output, with line-numbered errors;
//! - [`ids`]: where a loaded mesh's vertices and faces are in its file (record numbers, lines).

mod fxhash;
pub mod generate;
pub mod ids;
pub mod normals;
pub mod obj;
pub mod repair;
pub mod topology;
pub mod triangulate;
