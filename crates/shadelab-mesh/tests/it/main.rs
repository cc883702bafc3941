//! Integration tests of shadelab-mesh, one module per topic.

mod generate;
mod normals;
mod obj;
mod tobj_reference;
mod topology;
