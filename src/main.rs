//! The `shadelab` command line: parses arguments, validates them into a plan, runs one
//! subcommand. Every user error is printed as a chain naming the file, key or flag, and the
//! process exits with status 2 (1 is a command's finding, 0 success; see the README's table);
//! nothing here panics on bad input.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Render meshes with the classic illumination and shading models and measure what goes wrong
/// when shading is interpolated.
#[derive(Parser, Debug)]
#[command(name = "shadelab", version, about, long_about = None)]
struct Cli {
    /// No notes and no progress bar on standard error (results and errors still print).
    #[arg(short, long, global = true)]
    quiet: bool,
    /// Colour in diagnostics: auto (on a terminal, unless NO_COLOR is set), always or never.
    #[arg(long, global = true, value_enum, default_value_t = cmd::choice::ColorChoice::Auto)]
    color: cmd::choice::ColorChoice,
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
    /// Is IMAGE a correct rendering of SCENE, and if not, which convention differs? (exit 0/1/2)
    #[command(long_about = cmd::verify::LONG_ABOUT)]
    Verify(cmd::verify::Args),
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
    /// The explorer: a local web page that renders and measures the view as you move its controls.
    Serve(cmd::serve::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    cmd::io::set_quiet(cli.quiet);
    cmd::set_color(cli.color);
    let result = cmd::simd_from_env().and_then(|_| match cli.command {
        Command::Render(a) => cmd::render::run(a),
        Command::Advise(a) => cmd::advise::run(a),
        Command::Compare(a) => cmd::compare::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::Verify(a) => cmd::verify::run(a),
        Command::Analyze(a) => cmd::analyze::run(a),
        Command::Fixtures(a) => cmd::fixtures::run(a),
        Command::MeshInfo(a) => cmd::mesh_info::run(a),
        Command::Normals(a) => cmd::normals::run(a),
        Command::Lint(a) => cmd::lint::run(a),
        Command::Serve(a) => cmd::serve::run(a),
    });
    match result {
        Ok(code) => code,
        // The reader of standard output went away (`shadelab … | head`): not an error of ours.
        Err(e) if cmd::io::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(cmd::io::ERROR)
        }
    }
}
