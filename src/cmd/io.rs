//! The command-line conventions every subcommand shares: where text and notes go (`-q`), JSON
//! output (`--json PATH`, `-` = standard output; pretty for one input, one object per line for
//! several), and the exit statuses.

use anyhow::{Context, Result};
use shadelab_report::output::{self, Target};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Exit status 0: the command did its work and has no finding.
pub const SUCCESS: u8 = 0;
/// Exit status 1: the command's own finding (lint at or above `--deny`, a failed verification).
pub const FINDING: u8 = 1;
/// Exit status 2: an error (bad flag, unreadable input, failed write); no output was replaced.
pub const ERROR: u8 = 2;

/// The exit code of a finding (1) or of none (0).
pub fn finding_status(found: bool) -> ExitCode {
    ExitCode::from(if found { FINDING } else { SUCCESS })
}

static QUIET: AtomicBool = AtomicBool::new(false);
static TEXT_TO_STDERR: AtomicBool = AtomicBool::new(false);

/// Set by `-q/--quiet`: no notes and no progress on standard error.
pub fn set_quiet(q: bool) {
    QUIET.store(q, Ordering::Relaxed);
}

/// Whether `-q/--quiet` was given.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// Send the text summary to standard error, because an output (JSON, an image, a mesh) occupies
/// standard output.
pub fn text_to_stderr() {
    TEXT_TO_STDERR.store(true, Ordering::Relaxed);
}

/// Write the text summary (standard output, or standard error when an output occupies standard
/// output). A closed standard output is an error of kind `BrokenPipe`, which `main` ends quietly.
pub fn write_text(args: std::fmt::Arguments) -> std::io::Result<()> {
    if TEXT_TO_STDERR.load(Ordering::Relaxed) {
        std::io::stderr().lock().write_fmt(args)
    } else {
        std::io::stdout().lock().write_fmt(args)
    }
}

/// Whether the error chain holds an I/O error of kind `BrokenPipe` (the reader of standard output
/// went away, as with `shadelab … | head`).
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Whether `path` is `-` (standard output / input).
pub fn is_stdout(path: &Path) -> bool {
    output::is_dash(path)
}

/// Where `--json` goes, and how many objects it will hold.
#[derive(Debug)]
pub struct JsonOut {
    dest: Option<PathBuf>,
    lines: bool,
    held: Vec<String>,
}

impl JsonOut {
    /// `--json dest` for a command over `inputs` inputs: one pretty object for one input, JSON
    /// lines for several. With `-`, the text summary moves to standard error.
    pub fn new(dest: Option<&Path>, inputs: usize) -> Self {
        if dest.is_some_and(is_stdout) {
            text_to_stderr();
        }
        Self {
            dest: dest.map(Path::to_path_buf),
            lines: inputs != 1,
            held: Vec::new(),
        }
    }

    /// Whether the JSON goes to standard output.
    pub fn to_stdout(&self) -> bool {
        self.dest.as_deref().is_some_and(is_stdout)
    }

    /// Add one object: printed at once on standard output, held for a file until
    /// [`JsonOut::finish`].
    pub fn emit<T: serde::Serialize + ?Sized>(&mut self, v: &T) -> Result<()> {
        if self.dest.is_none() {
            return Ok(());
        }
        let text = if self.lines {
            serde_json::to_string(v)
        } else {
            serde_json::to_string_pretty(v)
        }
        .context("serialising the JSON")?;
        if self.to_stdout() {
            let mut out = std::io::stdout().lock();
            writeln!(out, "{text}")?;
            out.flush()?;
        } else {
            self.held.push(text);
        }
        Ok(())
    }

    /// Write the held objects to the `--json` file (atomically), naming it on standard error.
    pub fn finish(self) -> Result<()> {
        let Some(p) = self.dest.filter(|p| !is_stdout(p)) else {
            return Ok(());
        };
        let mut text = self.held.join("\n");
        text.push('\n');
        output::write_atomic(&p, text.as_bytes())?;
        note(format_args!("wrote {}", p.display()));
        Ok(())
    }
}

/// A note on standard error (suppressed by `-q`).
pub fn note(args: std::fmt::Arguments) {
    if !quiet() {
        eprintln!("{args}");
    }
}

/// Resolve every output of a command before it runs: each is a writable target (not a folder or
/// block device) and no two lead to the same file. `outputs` pairs flags with paths; an output
/// on standard output moves the text summary to standard error.
pub fn plan_outputs(outputs: &[(&str, &Path)]) -> Result<()> {
    output::check_distinct(outputs)?;
    for (flag, p) in outputs {
        if output::resolve(p).with_context(|| flag.to_string())? == Target::Stdout {
            text_to_stderr();
        }
    }
    Ok(())
}

/// `println!` for the text summary that returns the write error instead of panicking.
macro_rules! outln {
    () => { $crate::cmd::io::write_text(format_args!("\n"))? };
    ($($t:tt)*) => { $crate::cmd::io::write_text(format_args!("{}\n", format_args!($($t)*)))? };
}

/// `print!` for the text summary that returns the write error instead of panicking.
macro_rules! out {
    ($($t:tt)*) => { $crate::cmd::io::write_text(format_args!($($t)*))? };
}

/// `eprintln!` for notes, silenced by `-q`.
macro_rules! note {
    ($($t:tt)*) => { $crate::cmd::io::note(format_args!($($t)*)) };
}
