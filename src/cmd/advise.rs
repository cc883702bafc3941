//! `shadelab advise`: the tessellation a surface needs at a given size (stub, being written).

use anyhow::Result;
use std::process::ExitCode;

/// Arguments of `shadelab advise`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run `shadelab advise`.
pub fn run(_a: Args) -> Result<ExitCode> {
    anyhow::bail!("shadelab advise is not written yet")
}
