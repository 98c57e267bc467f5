//! Command-line interface: parse, load and validate, call the library, write outputs.
//!
//! Nothing here prints with `print!` or `eprint!`: standard output goes through
//! [`stdout::print`], which turns a failed write into an error (exit status 1) and ignores
//! only a closed pipe; the lints below keep it so.

#![deny(clippy::print_stdout, clippy::print_stderr)]

/// `print!` through [`stdout::print`]: evaluates to a `Result`, an error for any failed write
/// but a broken pipe.
macro_rules! out {
    ($($arg:tt)*) => {
        crate::cli::stdout::print(format_args!($($arg)*))
    };
}

/// `println!` through [`stdout::print`].
macro_rules! outln {
    ($($arg:tt)*) => {
        crate::cli::stdout::print(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that cannot panic ([`stdout::eprint`]).
macro_rules! errln {
    ($($arg:tt)*) => {
        crate::cli::stdout::eprint(format_args!("{}\n", format_args!($($arg)*)))
    };
}

mod args;
mod bench;
mod montecarlo;
mod output;
mod plan;
mod scenarios;
mod stdout;
mod verify;

use anyhow::{Context, Result};
use args::{Cli, Command, CommonArgs};
use clap::Parser;
use output::Inputs;
use std::path::Path;
use std::process::ExitCode;
use uavplan::scenario::{self, Scenario};

/// Exit status of every command, for `--help`.
pub(crate) const EXIT_HELP: &str = "Exit status: 0 on success; 1 on an error (bad input, a file that cannot be read or \
written, standard output that cannot be written; a closed pipe is not an error); 2 on a usage error. \
plan and compare: 3 when a planned result fails the tool's own check (the checks verify runs) or could not be checked. \
verify: 0 when every check holds, 1 when the result violates the scenario, 2 when it could not \
check (the result or scenario unreadable, not in the format, of an unknown format_version). \
merge: 1 when the files are not every shard of one batch, once each.";

/// Exit status of `plan` and `compare`.
pub(crate) const EXIT_HELP_PLAN: &str = "Exit status: 0 when the result passes the tool's own check (arrived, or an honest \
non-arrival with its reason); 1 on an error (bad input or option, an output that cannot be written); \
2 on a usage error; 3 when the planned result fails the check verify runs (the result, plot and view are \
still written, to show what went wrong; exports are not).";

/// Exit status of `verify`.
pub(crate) const EXIT_HELP_VERIFY: &str = "Exit status: 0 when every check holds; 1 when the result violates the scenario; \
2 when it could not check: the result or the scenario cannot be read or is not in its format, the \
result's format_version is unknown, its moving threats' tracks are beyond the checker's work limit, \
the report cannot be written, or the command line is wrong.";

/// Exit status of the other commands.
pub(crate) const EXIT_HELP_OTHER: &str = "Exit status: 0 on success; 1 on an error (bad input or option, a file that cannot \
be read or written, standard output that cannot be written); 2 on a usage error.";

/// Exit status of `merge`.
pub(crate) const EXIT_HELP_MERGE: &str = "Exit status: 0 on success; 1 on an error (a file that cannot be read or \
written or is not a Monte Carlo file, files that are not the shards of one batch: a different scenario, method, \
threat motion, runs or seed, shards of different splits, a shard twice or a shard missing); 2 on a usage error.";

/// Exit status of `verify` when the result violates the scenario.
pub(crate) const EXIT_VIOLATED: u8 = 1;
/// Exit status of `verify` when the result could not be checked (and of a usage error).
pub(crate) const EXIT_UNCHECKED: u8 = 2;
/// Exit status of `plan` and `compare` when a planned result fails the tool's own check.
pub(crate) const EXIT_CHECK_FAILED: u8 = 3;

/// Runs the tool; errors are printed with their causes and give exit code 1.
pub fn main() -> ExitCode {
    // help, version and usage errors: clap's own exit status (0, or 2 for a usage error),
    // but a help text that cannot be written is an error like any other output
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            return match e.print() {
                Err(io) if io.kind() != std::io::ErrorKind::BrokenPipe => {
                    errln!("error: cannot write to standard output: {io}");
                    ExitCode::FAILURE
                }
                _ => ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(1)),
            };
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            errln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// One function per subcommand; each parses nothing, checks its arguments, calls the library
/// and prints.
fn run(cli: Cli) -> Result<ExitCode> {
    let mut inputs = Inputs::default();
    match cli.command {
        Command::Plan(a) => plan::plan(a, &mut inputs),
        Command::Compare(a) => plan::compare(a, &mut inputs),
        Command::Verify(a) => Ok(verify::verify(&a, &mut inputs)),
        Command::Montecarlo(a) => montecarlo::montecarlo(a, &mut inputs),
        Command::Merge(a) => montecarlo::merge(&a, &mut inputs),
        Command::Bench(a) => bench::bench(&a, &inputs),
        Command::Import { command } => scenarios::import(command, &mut inputs),
        Command::Scenarios => scenarios::list(),
        Command::Scenario { command } => scenarios::scenario(command, &mut inputs),
    }
}

/// Loads a scenario by preset name or path, recording file inputs.
pub(crate) fn load(name: &str, inputs: &mut Inputs) -> Result<Scenario> {
    let path = Path::new(name);
    if scenario::preset(name).is_none() && path.exists() {
        inputs.add(path);
    }
    scenario::resolve(name).with_context(|| format!("cannot load scenario `{name}`"))
}

/// The scenario with the run's overrides applied: `--origin` first (a geographic scenario
/// is read anew in the new plane), then the planner settings.
pub(crate) fn apply_overrides(mut s: Scenario, run: &CommonArgs) -> Result<Scenario> {
    if let Some(origin) = run.origin {
        // first: a geographic scenario is read anew in the new plane
        s = s.with_origin(origin).with_context(|| format!("cannot place the scenario at --origin {origin}"))?;
    }
    let mut p = s.planner;
    if let Some(w) = run.exposure_weight {
        anyhow::ensure!(w.is_finite() && w >= 0.0, "--exposure-weight: must be a finite number ≥ 0, got {w}");
        p = p.with_exposure_weight(w);
    }
    if let Some(t) = run.max_planning_time_s {
        // the same range as the file's planner.max_planning_time_s
        anyhow::ensure!(
            t.is_finite() && (0.001..=3600.0).contains(&t),
            "--max-planning-time-s: must be in [0.001, 3600], got {t}"
        );
        p = p.with_max_planning_time_s(t);
    }
    s = s.with_planner(p);
    Ok(s)
}
