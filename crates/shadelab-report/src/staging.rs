//! A report folder written aside and swapped in whole: files go into a temporary sibling of the
//! destination, and only a completed report replaces the old one (one atomic exchange where the
//! OS allows, else rename old away, rename new in; then delete old). Invariant: at every instant the destination holds either the previous complete
//! report or the new complete one; an interrupted run leaves only a `.NAME.partial-PID` sibling,
//! which the next run removes.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

/// The file whose presence marks a folder as a shadelab report (so it may be replaced).
pub const MARKER_FILE: &str = "metrics.json";

/// A report being written into a temporary sibling of its destination.
#[derive(Debug)]
pub struct Staging {
    dest: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

fn name_of(dest: &Path) -> Result<String> {
    dest.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| n != "." && n != "..")
        .with_context(|| {
            format!(
                "--out {}: give a folder name (e.g. reports/latest), not a root or '..'",
                dest.display()
            )
        })
}

fn sibling(dest: &Path, name: &str, kind: &str, pid: u32) -> PathBuf {
    dest.with_file_name(format!(".{name}.{kind}-{pid}"))
}

/// Whether `dest` may be replaced by a report: it does not exist, is an empty folder, or is a
/// previous report (holds [`MARKER_FILE`]). Refuses anything else, so that `--out` pointed at a
/// folder of the user's never deletes it.
pub fn check_replaceable(dest: &Path) -> Result<()> {
    name_of(dest)?;
    let meta = match std::fs::symlink_metadata(dest) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e).with_context(|| format!("inspecting {}", dest.display())),
    };
    if !meta.is_dir() {
        bail!(
            "--out {} exists and is not a folder; give a folder for the report",
            dest.display()
        );
    }
    let mut entries =
        std::fs::read_dir(dest).with_context(|| format!("reading folder {}", dest.display()))?;
    if entries.next().is_none() || dest.join(MARKER_FILE).is_file() {
        return Ok(());
    }
    bail!(
        "--out {} is a folder that is not a shadelab report (no {MARKER_FILE}); \
         refusing to replace it: choose an empty or new folder",
        dest.display()
    )
}

/// Whether a process with this id is alive (Linux: /proc; elsewhere assume alive, so stale
/// folders are only removed where that can be known).
fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        true
    }
}

/// Remove `.NAME.partial-PID` and `.NAME.old-PID` siblings left by runs that were killed.
fn remove_stale(dest: &Path, name: &str) {
    let parent = match dest.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let Ok(entries) = std::fs::read_dir(&parent) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        for kind in ["partial", "old"] {
            let prefix = format!(".{name}.{kind}-");
            let pid = file
                .strip_prefix(&prefix)
                .and_then(|p| p.parse::<u32>().ok());
            if pid.is_some_and(|p| p != std::process::id() && !process_alive(p)) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
}

impl Staging {
    /// Start a report for `dest`: checks it may be replaced, clears stale temporaries of killed
    /// runs and creates an empty temporary sibling folder.
    pub fn begin(dest: &Path) -> Result<Self> {
        check_replaceable(dest)?;
        let name = name_of(dest)?;
        if let Some(parent) = dest.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating folder {}", parent.display()))?;
        }
        remove_stale(dest, &name);
        let tmp = sibling(dest, &name, "partial", std::process::id());
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp)
                .with_context(|| format!("removing leftover {}", tmp.display()))?;
        }
        std::fs::create_dir(&tmp)
            .with_context(|| format!("creating temporary folder {}", tmp.display()))?;
        Ok(Self {
            dest: dest.to_path_buf(),
            tmp,
            committed: false,
        })
    }

    /// The folder to write the report's files into.
    pub fn dir(&self) -> &Path {
        &self.tmp
    }

    /// The final destination.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// Swap the completed report in. Where the OS allows (Linux `renameat2(RENAME_EXCHANGE)`), the
    /// old and the new folder trade places in one atomic step and the old one, now at the
    /// temporary name, is deleted; otherwise the old one is renamed away, the new one renamed in
    /// (the old one put back if that fails) and the old one deleted.
    pub fn commit(mut self) -> Result<()> {
        let name = name_of(&self.dest)?;
        // Re-check: the destination may have changed while the report was being written.
        check_replaceable(&self.dest)?;
        let had_old = self.dest.exists();
        if had_old && exchange(&self.tmp, &self.dest) {
            self.committed = true;
            sync_parent(&self.dest);
            // The old report now sits at the temporary name.
            return std::fs::remove_dir_all(&self.tmp)
                .with_context(|| format!("deleting the old report {}", self.tmp.display()));
        }
        let old = sibling(&self.dest, &name, "old", std::process::id());
        if had_old {
            if old.exists() {
                std::fs::remove_dir_all(&old)
                    .with_context(|| format!("removing leftover {}", old.display()))?;
            }
            std::fs::rename(&self.dest, &old)
                .with_context(|| format!("moving the old report {} aside", self.dest.display()))?;
        }
        if let Err(e) = std::fs::rename(&self.tmp, &self.dest) {
            if had_old {
                let _ = std::fs::rename(&old, &self.dest);
            }
            return Err(e).with_context(|| {
                format!(
                    "moving the new report {} to {}",
                    self.tmp.display(),
                    self.dest.display()
                )
            });
        }
        self.committed = true;
        sync_parent(&self.dest);
        if had_old {
            std::fs::remove_dir_all(&old)
                .with_context(|| format!("deleting the old report {}", old.display()))?;
        }
        Ok(())
    }
}

/// Exchange two existing paths atomically; `false` where the OS or file system cannot (the
/// caller then falls back to two renames).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> bool {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).is_ok()
}

/// Exchange two existing paths atomically; `false` where the OS or file system cannot (the
/// caller then falls back to two renames).
#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> bool {
    false
}

/// Sync the folder holding `path` so a rename in it survives a crash (best effort: not every file
/// system can sync a folder, and the rename has already happened).
fn sync_parent(path: &Path) {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if let Ok(d) = std::fs::File::open(parent) {
        let _ = d.sync_all();
    }
}

impl Drop for Staging {
    /// A report that was not committed (an error) removes its temporary folder. A killed process
    /// runs no destructor; the next run's [`Staging::begin`] removes what it left.
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("shadelab-staging-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn commit_replaces_a_previous_report_and_leaves_no_temporaries() {
        let root = scratch("commit");
        let dest = root.join("latest");
        std::fs::create_dir(&dest).unwrap();
        std::fs::write(dest.join(MARKER_FILE), "old").unwrap();
        let s = Staging::begin(&dest).unwrap();
        std::fs::write(s.dir().join(MARKER_FILE), "new").unwrap();
        assert_eq!(
            std::fs::read_to_string(dest.join(MARKER_FILE)).unwrap(),
            "old"
        );
        s.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(dest.join(MARKER_FILE)).unwrap(),
            "new"
        );
        let names: Vec<_> = std::fs::read_dir(&root).unwrap().flatten().collect();
        assert_eq!(names.len(), 1, "only the report remains");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn two_folders_trade_places_in_one_exchange() {
        let root = scratch("exchange");
        let (a, b) = (root.join("a"), root.join("b"));
        std::fs::create_dir(&a).unwrap();
        std::fs::create_dir(&b).unwrap();
        std::fs::write(a.join("f"), "from a").unwrap();
        assert!(
            exchange(&a, &b),
            "renameat2(RENAME_EXCHANGE) on the temporary folder"
        );
        assert_eq!(std::fs::read_to_string(b.join("f")).unwrap(), "from a");
        assert!(!a.join("f").exists());
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn dropping_an_uncommitted_report_keeps_the_old_one() {
        let root = scratch("drop");
        let dest = root.join("latest");
        std::fs::create_dir(&dest).unwrap();
        std::fs::write(dest.join(MARKER_FILE), "old").unwrap();
        {
            let s = Staging::begin(&dest).unwrap();
            std::fs::write(s.dir().join("index.html"), "partial").unwrap();
        }
        assert_eq!(
            std::fs::read_to_string(dest.join(MARKER_FILE)).unwrap(),
            "old"
        );
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_foreign_folder_is_not_replaced() {
        let root = scratch("foreign");
        std::fs::write(root.join("notes.txt"), "mine").unwrap();
        let err = Staging::begin(&root).unwrap_err().to_string();
        assert!(err.contains("not a shadelab report"), "{err}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
