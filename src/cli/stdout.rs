//! The command line's one way to standard output (and to standard error).
//!
//! Every line the tool prints goes through [`print`]: a closed pipe (`uavplan … | head`) is
//! the reader's choice and not an error, so a broken pipe is ignored (and so is everything
//! printed after it); any other failure to write (a full disk, `> /dev/full`, an I/O error)
//! is an error, so the run exits with status 1 instead of claiming a success whose output
//! was lost. Each write is flushed at once: an error must surface while the run can still
//! report it, not in the flush at exit, where the standard library ignores it.

use anyhow::{Context, Result};
use std::io::{ErrorKind, Write};

/// Writes `args` to standard output and flushes it; a broken pipe is not an error.
///
/// # Errors
/// Any write error but a broken pipe (`EPIPE`).
pub fn print(args: std::fmt::Arguments<'_>) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Err(e) if e.kind() != ErrorKind::BrokenPipe => Err(e).context("cannot write to standard output"),
        _ => Ok(()),
    }
}

/// Writes `args` to standard error, ignoring failures: it is where failures are reported, so
/// there is nowhere left to report its own.
pub fn eprint(args: std::fmt::Arguments<'_>) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_fmt(args).and_then(|()| err.flush());
}
