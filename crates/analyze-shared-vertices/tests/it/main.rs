//! Integration tests of analyze-shared-vertices: closed forms, cracks and repair, fixtures, lint.

mod analytic;
mod common;
mod cracks;
mod fixtures;
mod lint;
