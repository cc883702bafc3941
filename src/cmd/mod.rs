//! One module per subcommand: `Args` (clap) and `run(Args) -> anyhow::Result<ExitCode>`.

pub mod advise;
pub mod analyze;
pub mod compare;
pub mod fixtures;
pub mod lint;
pub mod mesh_info;
pub mod normals;
pub mod render;
pub mod report;
