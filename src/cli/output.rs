//! Writing output files safely.
//!
//! Every output is written to a temporary file in the target's directory and renamed into
//! place once complete, so a failed run never leaves a half-written file, and no output may
//! replace one of the run's input files. A run with several outputs first writes all of them
//! to temporary files ([`Staged`]) and renames them only when every one is complete, so a
//! failure in the last output does not leave the first one behind.
//!
//! Outputs go to regular files only. A rename replaces whatever name it lands on, so writing
//! `--out /dev/null` that way would, as root, turn the device into a regular file (and a
//! FIFO or `/dev/stdout` likewise): a target that exists and is a device, FIFO or socket is
//! refused before planning, with the same error whichever output names it. A symbolic link
//! is followed: the file it points to is replaced, the link stays a link.

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Paths the run reads; outputs must not replace them.
#[derive(Debug, Default, Clone)]
pub struct Inputs {
    paths: Vec<PathBuf>,
}

impl Inputs {
    /// Records an input path (presets have none).
    pub fn add(&mut self, path: &Path) {
        if let Ok(p) = path.canonicalize() {
            self.paths.push(p);
        }
    }

    /// Fails when `out` is one of the inputs: the same path after resolving links, or (on
    /// Unix) another name, a hard link, of the same file, or the same path once `.` and `..`
    /// are taken literally. The last matters for a path through a directory that does not
    /// exist yet: `new/../scen.json` cannot be resolved now, but names `scen.json` once the
    /// output's directory `new` has been created. Fails too when `out` cannot be an output at
    /// all ([`target_of`]: a device, FIFO or socket), so that every output is checked before
    /// any planning.
    pub fn check(&self, out: &Path) -> Result<()> {
        let lexical = lexical_absolute(out);
        let resolved = out.canonicalize().ok();
        let hit = self.paths.iter().any(|p| {
            Some(p) == resolved.as_ref()
                || resolved.as_ref().is_some_and(|r| same_file(p, r))
                || Some(p) == lexical.as_ref()
        });
        if hit {
            bail!("refusing to write output over the input file {}", out.display());
        }
        target_of(out).map(|_| ())
    }
}

/// `path` made absolute with `.` and `..` removed without looking at the file system.
fn lexical_absolute(path: &Path) -> Option<PathBuf> {
    use std::path::Component;
    let abs = std::path::absolute(path).ok()?;
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    // the inputs are canonical: resolve what exists of the result too
    Some(out.canonicalize().unwrap_or(out))
}

#[cfg(unix)]
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &Path, _: &Path) -> bool {
    false
}

/// Fails when two outputs of one run name the same file: the second would silently replace
/// the first.
pub fn check_distinct(outputs: &[&Path]) -> Result<()> {
    let key = |p: &Path| {
        let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        abs.canonicalize().unwrap_or(abs)
    };
    for (i, a) in outputs.iter().enumerate() {
        for b in &outputs[i + 1..] {
            if key(a) == key(b) {
                bail!("two outputs name the same file {}", a.display());
            }
        }
    }
    Ok(())
}

/// Where an output for `path` is written: `path` itself, or for a symbolic link the file it
/// resolves to.
///
/// # Errors
/// When `path` (after links) exists and is neither a regular file nor a directory (a device,
/// a FIFO, a socket), or is a link to nothing. (A directory is left to the rename, which
/// fails on it without harm.)
pub fn target_of(path: &Path) -> Result<PathBuf> {
    let Ok(own) = std::fs::symlink_metadata(path) else {
        // nothing there yet (or nothing we may look at: the write will say)
        return Ok(path.to_path_buf());
    };
    let resolved = if own.file_type().is_symlink() {
        path.canonicalize()
            .with_context(|| format!("{} is a symbolic link to nothing; give the file to write", path.display()))?
    } else {
        path.to_path_buf()
    };
    let meta = std::fs::metadata(&resolved).with_context(|| format!("cannot look at {}", path.display()))?;
    if !meta.is_file() && !meta.is_dir() {
        bail!(
            "refusing to write output to {}: it is {}, not a regular file; outputs are written to regular files only",
            path.display(),
            special_kind(&meta)
        );
    }
    Ok(resolved)
}

/// What kind of special file `meta` describes, for a message.
fn special_kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    let _ = meta;
    "a special file"
}

/// The directory of `path`, created when missing.
fn dir_of(path: &Path) -> Result<PathBuf> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create the directory {}", dir.display()))?;
    Ok(dir)
}

/// Gives a finished temporary file the permissions of a normally created file (temporary
/// files are created private).
fn publish_mode(file: &std::fs::File) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = file.set_permissions(std::fs::Permissions::from_mode(0o644));
    }
    #[cfg(not(unix))]
    let _ = file;
}

/// A temporary file beside `path`, with the same extension (plot backends choose their
/// encoding by it); deleted when dropped unless persisted.
fn temp_beside(path: &Path) -> Result<tempfile::NamedTempFile> {
    let dir = dir_of(path)?;
    let suffix = path.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    tempfile::Builder::new()
        .prefix(".uavplan-")
        .suffix(&suffix)
        .tempfile_in(&dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))
}

/// A complete output waiting in a temporary file to be renamed into place.
#[derive(Debug)]
pub struct Staged {
    tmp: tempfile::NamedTempFile,
    target: PathBuf,
}

impl Staged {
    /// Writes `bytes` to a temporary file for `path`.
    pub fn bytes(inputs: &Inputs, path: &Path, bytes: &[u8]) -> Result<Self> {
        inputs.check(path)?;
        let target = target_of(path)?;
        let mut tmp = temp_beside(&target)?;
        // again, now that the output's directory exists and the path resolves
        inputs.check(path)?;
        tmp.write_all(bytes).with_context(|| format!("cannot write {}", path.display()))?;
        tmp.as_file().sync_all().ok();
        Ok(Self { tmp, target })
    }

    /// Lets `draw` write a temporary file for `path` (same extension), by its path.
    pub fn with(inputs: &Inputs, path: &Path, draw: impl FnOnce(&Path) -> Result<()>) -> Result<Self> {
        inputs.check(path)?;
        let target = target_of(path)?;
        let tmp = temp_beside(&target)?;
        inputs.check(path)?;
        draw(tmp.path())?;
        Ok(Self { tmp, target })
    }

    /// Renames the output into place.
    pub fn commit(self) -> Result<()> {
        publish_mode(self.tmp.as_file());
        let target = self.target;
        self.tmp
            .persist(&target)
            .map_err(|e| e.error)
            .with_context(|| format!("cannot move the output into place at {}", target.display()))?;
        Ok(())
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(inputs: &Inputs, path: &Path, bytes: &[u8]) -> Result<()> {
    Staged::bytes(inputs, path, bytes)?.commit()
}

/// Lets `draw` write a file at a temporary path with the same extension as `path`, then
/// renames it into place.
pub fn write_atomic_with(inputs: &Inputs, path: &Path, draw: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    Staged::with(inputs, path, draw)?.commit()
}
