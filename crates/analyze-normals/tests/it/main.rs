//! Integration tests of analyze-normals: the hidden-geometry detector on the corrugated strip and
//! on smooth generators, the weightings' errors against closed forms, and invariances.

mod detector;
mod props;
mod schemes;

use analyze_normals::{Config, Input, Report, analyze};
use shadelab_mesh::generate::generate;

/// The report of generator `name` under `cfg`.
pub fn report_of(name: &str, cfg: &Config) -> Report {
    let g = generate(name).unwrap();
    analyze(
        &Input {
            name: g.name,
            mesh: g.mesh,
            surface: g.surface,
        },
        cfg,
    )
    .unwrap()
}
