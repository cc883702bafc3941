//! Many inputs in one command (`lint`, `mesh-info`): files and folders (walked recursively for
//! `*.obj`), sorted, optionally cut to a deterministic `--shard I/N`, processed in parallel with a
//! progress bar on a terminal; results come back in the sorted order whatever the thread count.

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// `--shard I/N`: the `I`-th of `N` shares (1-based) of the sorted file list; file `k` (0-based)
/// belongs to shard `k mod N + 1`, so the shares are disjoint, cover the list, and differ in size
/// by at most one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// Parse `I/N` (1 ≤ I ≤ N) for clap.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let parsed = s
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
    match parsed {
        Some((index, count)) if count >= 1 && (1..=count).contains(&index) => {
            Ok(Shard { index, count })
        }
        _ => Err(format!(
            "expected I/N with 1 <= I <= N (e.g. 2/8: the second of eight shares), got {s:?}"
        )),
    }
}

fn is_obj(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
}

/// Every `*.obj` under `dir` (recursively; symbolic links to folders are not followed, so a link
/// cycle cannot loop).
fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("reading folder {}", dir.display()))?;
    for e in entries {
        let e = e.with_context(|| format!("reading folder {}", dir.display()))?;
        let path = e.path();
        let t = e
            .file_type()
            .with_context(|| format!("inspecting {}", path.display()))?;
        if t.is_dir() {
            walk(&path, out)?;
        } else if is_obj(&path) && (t.is_file() || t.is_symlink() && path.is_file()) {
            out.push(path);
        }
    }
    Ok(())
}

/// The files named by `paths` (a file as given, whatever its extension; a folder's `*.obj`
/// recursively; `-` for standard input), sorted and without repeats, then cut to `shard`.
pub fn collect_files(paths: &[PathBuf], shard: Option<Shard>) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for p in paths {
        if p.as_os_str() != "-" && p.is_dir() {
            let before = files.len();
            walk(p, &mut files)?;
            if files.len() == before {
                crate::cmd::io::note(format_args!(
                    "note: folder {} holds no .obj file",
                    p.display()
                ));
            }
        } else {
            files.push(p.clone());
        }
    }
    if files.iter().filter(|p| p.as_os_str() == "-").count() > 1 {
        bail!("'-' (standard input) given more than once");
    }
    files.sort();
    files.dedup();
    if let Some(s) = shard {
        files = files
            .into_iter()
            .enumerate()
            .filter(|(k, _)| k % s.count + 1 == s.index)
            .map(|(_, p)| p)
            .collect();
    }
    Ok(files)
}

/// How many objects the JSON will be taken to hold: one (pretty) for a single file named on its
/// own, several (JSON lines) for a folder, several paths or a shard, whatever the count they
/// come to, so that a batch's output has one form.
pub fn json_inputs(paths: &[PathBuf], shard: Option<Shard>, files: usize) -> usize {
    let single = paths.len() == 1 && shard.is_none() && !paths[0].is_dir();
    if single { 1 } else { files.max(2) }
}

/// Worker threads for `--threads` (default: every core).
pub fn threads(flag: Option<usize>) -> Result<usize> {
    match flag {
        Some(0) => bail!("--threads must be at least 1"),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// Run `work` over `files` on `threads` threads, in the files' order, with a progress bar on
/// standard error when it is a terminal, there is more than one file, and `-q` was not given.
pub fn run<T: Send>(
    files: &[PathBuf],
    threads: usize,
    label: &str,
    work: impl Fn(&Path) -> T + Sync,
) -> Result<Vec<T>> {
    let show = files.len() > 1 && std::io::stderr().is_terminal() && !crate::cmd::io::quiet();
    let bar = show.then(|| {
        let b =
            ProgressBar::with_draw_target(Some(files.len() as u64), ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len}")
        {
            b.set_style(style);
        }
        b.set_prefix(label.to_string());
        b
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")?;
    let results = pool.install(|| {
        files
            .par_iter()
            .map(|f| {
                let r = work(f);
                if let Some(b) = &bar {
                    b.inc(1);
                }
                r
            })
            .collect()
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_disjoint_and_cover_the_list() {
        let dir = std::env::temp_dir().join(format!("shadelab-batch-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        for n in ["a.obj", "b.OBJ", "sub/c.obj", "sub/d.obj", "e.txt"] {
            std::fs::write(dir.join(n), "").unwrap();
        }
        let all = collect_files(std::slice::from_ref(&dir), None).unwrap();
        assert_eq!(all.len(), 4, "{all:?}");
        let mut union = Vec::new();
        for i in 1..=3 {
            let part = collect_files(
                std::slice::from_ref(&dir),
                Some(Shard { index: i, count: 3 }),
            )
            .unwrap();
            assert!(part.len() <= 2);
            union.extend(part);
        }
        union.sort();
        assert_eq!(union, all);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn shard_syntax() {
        assert_eq!(parse_shard("2/8"), Ok(Shard { index: 2, count: 8 }));
        for bad in ["0/4", "5/4", "1/0", "1", "a/b", "-1/3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}
