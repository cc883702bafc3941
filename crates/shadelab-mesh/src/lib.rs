//! The mesh layer of shadelab: OBJ input and output (through tobj), and (to come) generators with
//! analytic normals, vertex-normal weightings and topology. Builds on [`shadelab_core::Mesh`].

pub mod obj;
