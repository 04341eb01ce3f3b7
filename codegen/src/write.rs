//! Writing generated files safely.
//!
//! [`write_output`] is the one way codegen writes a file (the CLI's `-o` and [`crate::Builder`]):
//!
//! - the file is replaced atomically: a temporary file in the same folder, then a rename, so an
//!   interrupted run never leaves a half-written file; unchanged contents are not rewritten;
//! - a path that is one of the inputs (the same file by identity: device and inode, so a hard
//!   link, a symlink or `./x/../robot.toml` are caught too) is refused;
//! - anything but a regular file (a device such as `/dev/null`, a FIFO, a socket, a folder) is
//!   refused before it is opened, so nothing blocks on it or replaces it;
//! - a symlink is written through: its target is replaced, the link stays;
//! - a read-only target is refused; a writable one keeps its permissions.

use crate::spec::Error;
use std::path::{Path, PathBuf};

/// What `path` (following symlinks) is, when it exists: refused unless it is a writable regular
/// file; `Ok(None)` when it does not exist.
fn existing_target(path: &Path) -> Result<Option<std::fs::Metadata>, Error> {
    let fail = |what: String| Err(Error::new(format!("{}: {what}", path.display())));
    let meta = match std::fs::metadata(path) {
        Ok(meta) => meta,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if std::fs::symlink_metadata(path).is_ok() {
                return fail("is a symlink to a missing file; refusing to write".to_string());
            }
            return Ok(None);
        }
        Err(e) => return fail(format!("cannot inspect the output file: {e}")),
    };
    if !meta.is_file() {
        return fail(format!(
            "is not a regular file ({}); refusing to write to it (name a regular file, or omit \
             -o to print to standard output)",
            file_kind(&meta)
        ));
    }
    if meta.permissions().readonly() {
        return fail("is read-only; refusing to replace it".to_string());
    }
    Ok(Some(meta))
}

/// A human name for what a non-regular file is.
fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    let kind = meta.file_type();
    if kind.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if kind.is_char_device() || kind.is_block_device() {
            return "a device";
        }
        if kind.is_fifo() {
            return "a FIFO";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Whether `a` and `b` name the same existing file: by device and inode on Unix, so hard links
/// and symlinks are seen through; by canonical path elsewhere.
pub fn is_same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        }
    }
}

/// Refuses `path` when it is one of `inputs` (see the module doc), and when it exists but is not
/// a regular file. Used by `--check` as well, which must not read a FIFO either.
pub fn check_output_path(
    path: &Path,
    inputs: &[&Path],
) -> Result<Option<std::fs::Metadata>, Error> {
    let existing = existing_target(path)?;
    if existing.is_some()
        && let Some(input) = inputs.iter().find(|input| is_same_file(path, input))
    {
        return Err(Error::new(format!(
            "{}: is the input {}; refusing to overwrite it with generated code",
            path.display(),
            input.display()
        )));
    }
    Ok(existing)
}

/// Writes `contents` to `path` (see the module doc), refusing a path that is one of `inputs`.
pub fn write_output(path: &Path, contents: &str, inputs: &[&Path]) -> Result<(), Error> {
    let existing = check_output_path(path, inputs)?;
    // A symlink is written through: the temporary file goes beside its target.
    let target: PathBuf = match &existing {
        Some(_) if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) => {
            path.canonicalize()
                .map_err(|e| Error::new(format!("{}: cannot resolve: {e}", path.display())))?
        }
        _ => path.to_path_buf(),
    };
    if existing.is_some()
        && crate::read::read_prefix(&target, contents.len() as u64 + 1)
            .is_ok_and(|old| old == contents.as_bytes())
    {
        return Ok(());
    }
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    let file_name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    // Unique per process and call, so concurrent writers never share a temporary file.
    static NEXT_TEMP: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let serial = NEXT_TEMP.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let temp = dir.join(format!(".{file_name}.{}.{serial}.tmp", std::process::id()));
    let fail = |e: std::io::Error| {
        let _ = std::fs::remove_file(&temp);
        Error::new(format!("{}: cannot write: {e}", path.display()))
    };
    std::fs::write(&temp, contents).map_err(fail)?;
    if let Some(meta) = &existing {
        std::fs::set_permissions(&temp, meta.permissions()).map_err(fail)?;
    }
    std::fs::rename(&temp, &target).map_err(fail)
}

/// [`write_output`] with no inputs to protect (build scripts writing their own index files).
pub fn write_atomically(path: &Path, contents: &str) -> Result<(), Error> {
    write_output(path, contents, &[])
}
