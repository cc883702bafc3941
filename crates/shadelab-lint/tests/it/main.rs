//! Integration tests of shadelab-lint: each check on meshes built with known defects, and the
//! committed fixtures and generators.

mod checks;
mod fixtures;
