//! Safe file output: every file is written to a temporary sibling and renamed into place, so an
//! existing file is never truncated by a failed or interrupted run.

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A temporary sibling path of `dest` unique to this process.
fn temp_sibling(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dest.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Write `bytes` to `dest` atomically (temporary file in the same folder, then rename).
/// Creates missing parent folders.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(dest, |w| w.write_all(bytes).map_err(Into::into))
}

/// Write through `fill` into a temporary sibling of `dest`, then rename it into place.
pub fn write_atomic_with(
    dest: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> Result<()>,
) -> Result<()> {
    if let Some(parent) = dest.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating folder {}", parent.display()))?;
    }
    if dest.is_dir() {
        bail!("{} is a folder; give a file name", dest.display());
    }
    let tmp = temp_sibling(dest);
    let result = (|| -> Result<()> {
        let f = std::fs::File::create(&tmp)
            .with_context(|| format!("creating temporary file {}", tmp.display()))?;
        let mut w = std::io::BufWriter::new(f);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all().ok();
        std::fs::rename(&tmp, dest)
            .with_context(|| format!("renaming {} to {}", tmp.display(), dest.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("writing {}", dest.display()))
}

/// Refuse to write `output` over any of `inputs` unless `force` is set.
pub fn guard_inputs(output: &Path, inputs: &[&Path], force: bool) -> Result<()> {
    if force {
        return Ok(());
    }
    let out = std::fs::canonicalize(output).ok();
    for input in inputs {
        let same = match (&out, std::fs::canonicalize(input).ok()) {
            (Some(a), Some(b)) => *a == b,
            _ => false,
        };
        if same {
            bail!(
                "refusing to overwrite the input {} with an output; choose another output path or pass --force",
                input.display()
            );
        }
    }
    Ok(())
}
