//! One module per subcommand: `Args` (clap) and `run(Args) -> anyhow::Result<ExitCode>`.

#[macro_use]
pub mod io;
pub mod advise;
pub mod analyze;
pub mod batch;
pub mod choice;
pub mod compare;
pub mod fixtures;
pub mod lint;
pub mod mesh_info;
pub mod normals;
pub mod render;
pub mod report;
pub mod serve;
pub mod verify;

/// The code path `SHADELAB_SIMD=baseline|avx2|avx512` asks for (the widest the CPU has when
/// unset), made the process default so every render (the analyzers' too) takes it. Every path
/// gives the same bits; the variable exists to check that and to compare speeds.
pub fn simd_from_env() -> anyhow::Result<shadelab_core::SimdPath> {
    use shadelab_core::SimdPath;
    let path = match std::env::var("SHADELAB_SIMD") {
        Err(std::env::VarError::NotPresent) => SimdPath::Widest,
        Ok(v) => match v.as_str() {
            "baseline" => SimdPath::Baseline,
            "avx2" => SimdPath::Avx2,
            "avx512" => SimdPath::Avx512,
            _ => anyhow::bail!(
                "environment variable SHADELAB_SIMD: expected baseline, avx2 or avx512, got '{v}'"
            ),
        },
        Err(std::env::VarError::NotUnicode(v)) => anyhow::bail!(
            "environment variable SHADELAB_SIMD: expected baseline, avx2 or avx512, got {v:?}"
        ),
    };
    if shadelab_core::arch::set_default_path(path).is_none() {
        let available: Vec<&str> = SimdPath::available().iter().map(|p| p.name()).collect();
        anyhow::bail!(
            "environment variable SHADELAB_SIMD={path}: this CPU lacks that path (available: {})",
            available.join(", ")
        );
    }
    Ok(path)
}

static COLOR: std::sync::OnceLock<choice::ColorChoice> = std::sync::OnceLock::new();

/// Record `--color` for the diagnostics.
pub fn set_color(c: choice::ColorChoice) {
    let _ = COLOR.set(c);
}

/// Whether diagnostics written to `stream_is_terminal` are coloured: `--color always|never`, or
/// for `auto` a terminal without a non-empty `NO_COLOR` (no-color.org).
pub fn use_color(stream_is_terminal: bool) -> bool {
    match COLOR.get().copied().unwrap_or_default() {
        choice::ColorChoice::Always => true,
        choice::ColorChoice::Never => false,
        choice::ColorChoice::Auto => {
            stream_is_terminal && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty())
        }
    }
}
