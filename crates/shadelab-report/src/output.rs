//! Safe file output. Every output path is resolved before anything is written ([`resolve`]):
//!
//! - `-` is standard output;
//! - a FIFO, character device or socket is written directly as a stream (so `-o /dev/stdout`, a
//!   pipe or a named pipe work, and a device's write error such as `/dev/full`'s is reported);
//!   the device node is never replaced;
//! - a block device or a folder is refused;
//! - a symlink is written through: its final target is replaced, the link stays;
//! - a regular file (or a new one) is written to an exclusively created temporary sibling with an
//!   unpredictable name (`tempfile`), given the replaced file's owner and group (as far as the
//!   process may set them: root, or the owner for a group of its own) and permissions (a new file
//!   gets `0666` less the umask, as `File::create` would), synced, renamed over the target, and the
//!   folder is synced. A failed or interrupted run never truncates an existing file.
//!
//! [`check_distinct`] refuses two outputs of one command that lead to the same file, and
//! [`guard_inputs`] an output over an input, both after resolving links. [`Deferred`] holds the
//! renames of a command's files until all of them are written, so a command that fails part-way
//! replaces none of its files.

use anyhow::{Context, Result, bail};
use std::cell::RefCell;
use std::io::{Cursor, Seek, SeekFrom, Write};
use std::path::{Component, Path, PathBuf};

/// Symbolic links followed when resolving a dangling link, before giving up (Linux's own limit).
const MAX_LINK_HOPS: usize = 40;

/// Where an output path leads.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// `-`: standard output.
    Stdout,
    /// A FIFO, character device or socket: opened for writing and written in place.
    Stream(PathBuf),
    /// A regular file (existing or new), after following every symbolic link.
    File(PathBuf),
}

/// Whether `path` is the conventional `-` (standard input or output).
pub fn is_dash(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// `path` made absolute and lexically normalised (`.` dropped, `..` applied), without touching
/// the file system.
fn absolute(path: &Path) -> PathBuf {
    let joined = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut out = PathBuf::new();
    for c in joined.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The path a new file at `path` would have once its existing ancestors' links are resolved.
fn resolve_new(path: &Path) -> PathBuf {
    let abs = absolute(path);
    let mut existing = abs.as_path();
    let mut rest = Vec::new();
    while let Some(parent) = existing.parent() {
        rest.push(existing.file_name().unwrap_or_default().to_os_string());
        existing = parent;
        if let Ok(c) = std::fs::canonicalize(existing) {
            let mut p = c;
            for r in rest.iter().rev() {
                p.push(r);
            }
            return p;
        }
    }
    abs
}

/// Resolve an output path (see the module documentation), naming `path` in every error.
pub fn resolve(path: &Path) -> Result<Target> {
    if is_dash(path) {
        return Ok(Target::Stdout);
    }
    if path.as_os_str().is_empty() {
        bail!("an empty output path; give a file name or '-' for standard output");
    }
    // The process's own descriptors (`/dev/stdout`, `/dev/fd/1`, `/proc/self/fd/1`) are streams
    // whatever they are open on: replacing the file behind one would bypass the descriptor.
    if ["/dev/stdout", "/dev/stderr", "/dev/fd/", "/proc/self/fd/"]
        .iter()
        .any(|d| path.starts_with(d))
    {
        return Ok(Target::Stream(path.to_path_buf()));
    }
    // An existing path, through every link (the kernel's resolution, which also knows the magic
    // links of /proc).
    match std::fs::metadata(path) {
        Ok(meta) => return existing_target(path, path, meta.file_type()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e).with_context(|| format!("inspecting {}", path.display())),
    }
    // Not there: follow a chain of dangling links by hand to name the file it will create.
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINK_HOPS {
        let meta = match std::fs::symlink_metadata(&p) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Ok(Target::File(resolve_new(&p)));
            }
            Err(e) => return Err(e).with_context(|| format!("inspecting {}", path.display())),
        };
        let t = meta.file_type();
        if t.is_symlink() {
            let to = std::fs::read_link(&p)
                .with_context(|| format!("reading the link {}", p.display()))?;
            p = match p.parent() {
                Some(parent) if to.is_relative() => parent.join(to),
                _ => to,
            };
            continue;
        }
        return existing_target(path, &p, t);
    }
    bail!(
        "{}: more than {MAX_LINK_HOPS} symbolic links in a row",
        path.display()
    )
}

/// The target an existing, non-link `at` (of type `t`) makes, errors naming `shown` (the path
/// the user gave): a folder or a block device is refused, a FIFO, character device or socket is
/// streamed to, anything else is the regular file it canonicalises to.
fn existing_target(shown: &Path, at: &Path, t: std::fs::FileType) -> Result<Target> {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        bail!("{} is a folder; give a file name", shown.display());
    }
    if t.is_block_device() {
        bail!(
            "{} is a block device; refusing to write an output onto it",
            shown.display()
        );
    }
    if t.is_fifo() || t.is_char_device() || t.is_socket() {
        return Ok(Target::Stream(at.to_path_buf()));
    }
    let c = std::fs::canonicalize(at).with_context(|| format!("resolving {}", shown.display()))?;
    Ok(Target::File(c))
}

/// What identifies an output or input: device and inode when it exists (hard links and every
/// spelling of a path agree), the resolved path otherwise.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Identity {
    Stdout,
    Inode(u64, u64),
    Path(PathBuf),
}

fn identity_of_target(t: &Target) -> Identity {
    use std::os::unix::fs::MetadataExt;
    match t {
        Target::Stdout => Identity::Stdout,
        Target::Stream(p) | Target::File(p) => match std::fs::metadata(p) {
            Ok(m) => Identity::Inode(m.dev(), m.ino()),
            Err(_) => Identity::Path(p.clone()),
        },
    }
}

/// Refuse two outputs that lead to the same file after resolving links (`-o x.png --exr x.png`,
/// a link and its target, `--json -` with `-o -`). `outputs` pairs each path with the flag that
/// named it, for the message. Call before any work is done.
pub fn check_distinct(outputs: &[(&str, &Path)]) -> Result<()> {
    let mut seen: Vec<(&str, &Path, Identity)> = Vec::new();
    for &(flag, path) in outputs {
        let id = identity_of_target(&resolve(path).with_context(|| flag.to_string())?);
        if let Some((f0, p0, _)) = seen.iter().find(|s| s.2 == id) {
            let what = if id == Identity::Stdout {
                "both go to standard output".to_string()
            } else {
                "lead to the same file".to_string()
            };
            bail!(
                "{f0} {} and {flag} {} {what}; give each output its own path",
                p0.display(),
                path.display()
            );
        }
        seen.push((flag, path, id));
    }
    Ok(())
}

/// Bytes in memory whose growth is fallible: a write that cannot get the memory fails with
/// [`std::io::ErrorKind::OutOfMemory`] (naming the size) instead of aborting the process.
#[derive(Debug, Default)]
pub struct FallibleBuffer(Cursor<Vec<u8>>);

impl FallibleBuffer {
    /// The bytes written.
    pub fn into_inner(self) -> Vec<u8> {
        self.0.into_inner()
    }

    /// The bytes written, borrowed.
    pub fn get_ref(&self) -> &[u8] {
        self.0.get_ref()
    }

    fn make_room(&mut self, more: usize) -> std::io::Result<()> {
        let end = (self.0.position() as usize).saturating_add(more);
        let v = self.0.get_mut();
        if end > v.len() {
            v.try_reserve(end - v.len()).map_err(|_| {
                std::io::Error::new(
                    std::io::ErrorKind::OutOfMemory,
                    format!(
                        "the encoded output ({end} bytes so far) cannot be held in memory for \
                         the stream (the process's memory limit, or the machine's); write it to \
                         a regular file, or render a smaller image"
                    ),
                )
            })?;
        }
        Ok(())
    }
}

impl Write for FallibleBuffer {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.make_room(buf.len())?;
        self.0.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.make_room(buf.len())?;
        self.0.write_all(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for FallibleBuffer {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.0.seek(pos)
    }
}

/// Where [`write_atomic_with`]'s `fill` writes: the temporary file of a regular output, or a
/// memory buffer for a stream or standard output (copied out when complete, since encoders such
/// as EXR's seek back over what they wrote; its growth is fallible, so an output too large for
/// memory is an error).
#[derive(Debug)]
pub enum Sink {
    /// A temporary sibling of the destination file.
    File(std::io::BufWriter<tempfile::NamedTempFile>),
    /// Bytes for a stream, written to it when complete.
    Memory(FallibleBuffer),
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Sink::File(w) => w.write(buf),
            Sink::Memory(c) => c.write(buf),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        match self {
            Sink::File(w) => w.write_all(buf),
            Sink::Memory(c) => c.write_all(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Sink::File(w) => w.flush(),
            Sink::Memory(c) => c.flush(),
        }
    }
}

impl Seek for Sink {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        match self {
            Sink::File(w) => w.seek(pos),
            Sink::Memory(c) => c.seek(pos),
        }
    }
}

/// A written temporary file waiting to be renamed over its destination.
#[derive(Debug)]
struct Pending {
    tmp: tempfile::NamedTempFile,
    dest: PathBuf,
}

thread_local! {
    /// The renames held by the current thread's [`Deferred`], if one is active.
    static DEFERRED: RefCell<Option<Vec<Pending>>> = const { RefCell::new(None) };
}

/// While alive, [`write_atomic_with`] on this thread writes and syncs each file's temporary copy
/// but holds its rename; [`Deferred::commit`] renames them all, and dropping it without a commit
/// deletes them, so a command that fails part-way replaces none of its files. Streams and
/// standard output cannot be held back and are written at once.
#[derive(Debug)]
pub struct Deferred {
    _not_send: std::marker::PhantomData<*const ()>,
}

impl Deferred {
    /// Start holding renames on this thread (replacing any earlier, uncommitted set).
    pub fn begin() -> Self {
        DEFERRED.with(|d| *d.borrow_mut() = Some(Vec::new()));
        Self {
            _not_send: std::marker::PhantomData,
        }
    }

    /// Rename every held file into place, in the order written.
    pub fn commit(self) -> Result<()> {
        let pending = DEFERRED.with(|d| d.borrow_mut().take()).unwrap_or_default();
        for p in pending {
            persist(p.tmp, &p.dest)?;
        }
        Ok(())
    }
}

impl Drop for Deferred {
    fn drop(&mut self) {
        // Dropping the held temporary files deletes them.
        DEFERRED.with(|d| d.borrow_mut().take());
    }
}

/// Rename `tmp` over `dest` and sync the folder so the rename survives a crash.
fn persist(tmp: tempfile::NamedTempFile, dest: &Path) -> Result<()> {
    tmp.persist(dest)
        .map_err(|e| e.error)
        .with_context(|| format!("renaming the temporary file over {}", dest.display()))?;
    if let Some(parent) = dest.parent() {
        // Syncing a folder is not supported everywhere (some network file systems); the rename
        // itself has happened, so a refusal here is not an error.
        if let Ok(d) = std::fs::File::open(parent) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Write `bytes` to `dest` (see the module documentation). Creates missing parent folders.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(dest, |w| w.write_all(bytes).map_err(Into::into))
}

/// Write through `fill` to `dest`: a regular file via a temporary sibling renamed into place, a
/// stream or `-` directly once `fill` has finished.
pub fn write_atomic_with(dest: &Path, fill: impl FnOnce(&mut Sink) -> Result<()>) -> Result<()> {
    write_target(dest, fill).with_context(|| format!("writing {}", dest.display()))
}

fn write_stream(mut w: impl Write, bytes: &[u8]) -> std::io::Result<()> {
    w.write_all(bytes)?;
    w.flush()
}

fn write_target(dest: &Path, fill: impl FnOnce(&mut Sink) -> Result<()>) -> Result<()> {
    match resolve(dest)? {
        Target::Stdout => {
            let mut sink = Sink::Memory(FallibleBuffer::default());
            fill(&mut sink)?;
            let Sink::Memory(c) = sink else {
                unreachable!("a memory sink stays one")
            };
            write_stream(std::io::stdout().lock(), c.get_ref())?;
            Ok(())
        }
        Target::Stream(p) => {
            let mut sink = Sink::Memory(FallibleBuffer::default());
            fill(&mut sink)?;
            let Sink::Memory(c) = sink else {
                unreachable!("a memory sink stays one")
            };
            // Opened without create or truncate: the node must exist and stays what it is.
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(&p)
                .with_context(|| format!("opening {} for writing", p.display()))?;
            write_stream(f, c.get_ref()).map_err(|e| {
                // A named pipe whose reader left is a failed output, not a quiet end of ours
                // (that is standard output's case only).
                if e.kind() == std::io::ErrorKind::BrokenPipe {
                    anyhow::anyhow!(
                        "the reader of {} closed it before the output was complete",
                        p.display()
                    )
                } else {
                    anyhow::Error::from(e)
                }
            })?;
            Ok(())
        }
        Target::File(p) => {
            let parent = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            std::fs::create_dir_all(&parent)
                .with_context(|| format!("creating folder {}", parent.display()))?;
            let existing = std::fs::metadata(&p).ok();
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let prefix = format!(".{name}.");
            let tmp = {
                use std::os::unix::fs::PermissionsExt;
                tempfile::Builder::new()
                    .prefix(&prefix)
                    .suffix(".tmp")
                    .permissions(std::fs::Permissions::from_mode(0o666))
                    .tempfile_in(&parent)
                    .with_context(|| format!("creating a temporary file in {}", parent.display()))?
            };
            if let Some(old) = existing {
                keep_owner(tmp.as_file(), &old);
                // After the owner: changing it clears set-user-id and set-group-id bits.
                tmp.as_file()
                    .set_permissions(old.permissions())
                    .context("giving the temporary file the replaced file's permissions")?;
            }
            let mut sink = Sink::File(std::io::BufWriter::new(tmp));
            fill(&mut sink)?;
            let Sink::File(w) = sink else {
                unreachable!("a file sink stays one")
            };
            let tmp = w.into_inner().map_err(|e| e.into_error())?;
            tmp.as_file()
                .sync_all()
                .context("syncing the temporary file")?;
            let held = DEFERRED.with(|d| match d.borrow_mut().as_mut() {
                Some(list) => {
                    list.push(Pending {
                        tmp,
                        dest: p.clone(),
                    });
                    None
                }
                None => Some(tmp),
            });
            match held {
                Some(tmp) => persist(tmp, &p),
                None => Ok(()),
            }
        }
    }
}

/// Give `file` (the replacement) the owner and group of the replaced file `old`, as far as this
/// process may: root sets both; an owner may set a group it belongs to; otherwise the
/// replacement stays this process's, as any new file is.
fn keep_owner(file: &std::fs::File, old: &std::fs::Metadata) {
    use std::os::unix::fs::MetadataExt;
    let Ok(new) = file.metadata() else {
        return;
    };
    if (new.uid(), new.gid()) == (old.uid(), old.gid()) {
        return;
    }
    if std::os::unix::fs::fchown(file, Some(old.uid()), Some(old.gid())).is_err() {
        let _ = std::os::unix::fs::fchown(file, None, Some(old.gid()));
    }
}

/// The identity of an input path, or `None` for `-` (standard input) and paths that do not
/// exist.
fn identity_of_input(input: &Path) -> Option<Identity> {
    use std::os::unix::fs::MetadataExt;
    if is_dash(input) {
        return None;
    }
    std::fs::metadata(input)
        .ok()
        .map(|m| Identity::Inode(m.dev(), m.ino()))
}

/// Refuse to write `output` over any of `inputs` (after resolving links; hard links count) unless
/// `force` is set. Standard output and streams never clash with an input.
pub fn guard_inputs(output: &Path, inputs: &[&Path], force: bool) -> Result<()> {
    if force {
        return Ok(());
    }
    let out = match resolve(output)? {
        Target::File(p) => identity_of_target(&Target::File(p)),
        Target::Stdout | Target::Stream(_) => return Ok(()),
    };
    for input in inputs {
        if identity_of_input(input).is_some_and(|i| i == out) {
            bail!(
                "refusing to overwrite the input {} with an output; choose another output path or pass --force",
                input.display()
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("shadelab-output-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_symlink_is_written_through_and_stays_a_link() {
        let d = scratch("link");
        std::fs::write(d.join("target.txt"), "old").unwrap();
        std::os::unix::fs::symlink("target.txt", d.join("link.txt")).unwrap();
        write_atomic(&d.join("link.txt"), b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(d.join("link.txt"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(
            std::fs::read_to_string(d.join("target.txt")).unwrap(),
            "new"
        );
        // A dangling link creates its target.
        std::os::unix::fs::symlink("made.txt", d.join("dangling.txt")).unwrap();
        write_atomic(&d.join("dangling.txt"), b"made").unwrap();
        assert_eq!(std::fs::read_to_string(d.join("made.txt")).unwrap(), "made");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn the_replaced_file_keeps_its_permissions_and_no_temporary_is_left() {
        let d = scratch("perm");
        let f = d.join("x.json");
        std::fs::write(&f, "old").unwrap();
        std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_atomic(&f, b"new").unwrap();
        let mode = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn outputs_through_a_link_to_one_file_are_refused() {
        let d = scratch("distinct");
        std::fs::write(d.join("a.png"), "").unwrap();
        std::os::unix::fs::symlink("a.png", d.join("b.png")).unwrap();
        let (a, b, c) = (d.join("a.png"), d.join("b.png"), d.join("sub/../c.png"));
        let err = check_distinct(&[("-o", &a), ("--exr", &b)])
            .unwrap_err()
            .to_string();
        assert!(err.contains("-o") && err.contains("--exr"), "{err}");
        // New files are compared by their resolved paths.
        let c2 = d.join("c.png");
        assert!(check_distinct(&[("-o", &c2), ("--exr", &c)]).is_err());
        assert!(check_distinct(&[("-o", &a), ("--exr", &c2)]).is_ok());
        let dash = Path::new("-");
        assert!(check_distinct(&[("-o", dash), ("--json", dash)]).is_err());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn deferred_renames_happen_only_on_commit() {
        let d = scratch("deferred");
        let f = d.join("a.txt");
        std::fs::write(&f, "old").unwrap();
        {
            let _held = Deferred::begin();
            write_atomic(&f, b"new").unwrap();
            assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
        }
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            1,
            "temporary removed"
        );
        let held = Deferred::begin();
        write_atomic(&f, b"new").unwrap();
        held.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn folders_are_refused() {
        let d = scratch("folder");
        let err = write_atomic(&d, b"x").unwrap_err();
        assert!(format!("{err:#}").contains("is a folder"), "{err:#}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
