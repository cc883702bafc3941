//! The `shadelab` command line: parses arguments, validates them into a plan, runs one
//! subcommand. Every user error is printed as a chain naming the file, key or flag, and the
//! process exits non-zero; nothing here panics on bad input.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Render meshes with the classic illumination and shading models and measure what goes wrong
/// when shading is interpolated.
#[derive(Parser, Debug)]
#[command(name = "shadelab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene file to PNG / EXR (and depth / primitive id buffers).
    Render(cmd::render::Args),
    /// Predict the tessellation a surface needs at a given size, and verify it by rendering.
    Advise(cmd::advise::Args),
    /// Compare two PNG/EXR images: coverage, absolute differences, FLIP (LDR and HDR).
    Compare(cmd::compare::Args),
    /// Run every analyzer over the fixtures (and your meshes) and write an HTML/Markdown report.
    Report(cmd::report::Args),
    /// Measure one artifact of interpolated shading (see `shadelab analyze --help`).
    Analyze(cmd::analyze::Args),
    /// Write the fixture set: generator meshes (OBJ) and the scenes that use them.
    Fixtures(cmd::fixtures::Args),
    /// Print a mesh's counts (faces, zero-area faces, boundary/non-manifold edges, T-junctions).
    MeshInfo(cmd::mesh_info::Args),
    /// Recompute a mesh's vertex normals (uniform/area/angle/max weights, optional crease).
    Normals(cmd::normals::Args),
    /// Run every mesh-level check (T-junctions, degenerate faces, topology, normals, faceting) as diagnostics.
    Lint(cmd::lint::Args),
}

/// Exit quietly when stdout is closed early (`shadelab … | head`): `println!` panics on a broken
/// pipe, and a reader that stopped listening is not an error of ours.
fn exit_quietly_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    exit_quietly_on_broken_pipe();
    let cli = Cli::parse();
    let result = cmd::simd_from_env().and_then(|_| match cli.command {
        Command::Render(a) => cmd::render::run(a),
        Command::Advise(a) => cmd::advise::run(a),
        Command::Compare(a) => cmd::compare::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::Analyze(a) => cmd::analyze::run(a),
        Command::Fixtures(a) => cmd::fixtures::run(a),
        Command::MeshInfo(a) => cmd::mesh_info::run(a),
        Command::Normals(a) => cmd::normals::run(a),
        Command::Lint(a) => cmd::lint::run(a),
    });
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(2)
        }
    }
}
