//! Writing output files safely.
//!
//! Every output is written to a temporary file in the target's directory and renamed into
//! place once complete, so a failed run never leaves a half-written file, and no output may
//! replace one of the run's input files.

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

    /// Fails when `out` is one of the inputs.
    pub fn check(&self, out: &Path) -> Result<()> {
        let target = match out.canonicalize() {
            Ok(p) => p,
            Err(_) => return Ok(()),
        };
        if self.paths.contains(&target) {
            bail!("refusing to write output over the input file {}", out.display());
        }
        Ok(())
    }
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

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(inputs: &Inputs, path: &Path, bytes: &[u8]) -> Result<()> {
    inputs.check(path)?;
    let dir = dir_of(path)?;
    let mut tmp = tempfile::NamedTempFile::new_in(&dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    tmp.write_all(bytes).with_context(|| format!("cannot write {}", path.display()))?;
    tmp.as_file().sync_all().ok();
    publish_mode(tmp.as_file());
    tmp.persist(path).with_context(|| format!("cannot move the output into place at {}", path.display()))?;
    Ok(())
}

/// Lets `draw` write a file at a temporary path with the same extension as `path`, then
/// renames it into place.
pub fn write_atomic_with(inputs: &Inputs, path: &Path, draw: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    inputs.check(path)?;
    let dir = dir_of(path)?;
    let suffix = path.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    let tmp = tempfile::Builder::new()
        .prefix(".uavplan-")
        .suffix(&suffix)
        .tempfile_in(&dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    draw(tmp.path())?;
    publish_mode(tmp.as_file());
    tmp.persist(path).with_context(|| format!("cannot move the output into place at {}", path.display()))?;
    Ok(())
}
