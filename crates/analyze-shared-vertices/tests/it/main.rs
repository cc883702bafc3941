//! Integration tests of analyze-shared-vertices: closed forms, cracks and repair, fixtures.

mod analytic;
mod common;
mod cracks;
mod fixtures;
