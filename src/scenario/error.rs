//! Why a scenario could not be read, with the path of every field at fault, and the
//! collector the validation walks a file with.

use super::limits::{MAX_COORDINATE_KM, MAX_FILE_BYTES, MAX_RADIUS_KM};
use std::fmt;

/// One problem found in a scenario: the field's path and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldProblem {
    /// Path of the field, e.g. `threats[3].radius_km`.
    pub path: String,
    /// What is wrong, e.g. `must be > 0, got -5`.
    pub message: String,
}

impl fmt::Display for FieldProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read. Check the path and permissions.
    #[error("cannot read {path}: {source}")]
    Io {
        /// File that failed.
        path: String,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is larger than [`MAX_FILE_BYTES`]: most likely not a scenario.
    #[error("{path} is {bytes} bytes, more than the limit of {} MiB for an input file", MAX_FILE_BYTES >> 20)]
    TooLarge {
        /// File that was refused.
        path: String,
        /// Its size.
        bytes: u64,
    },
    /// A device, pipe or growing file gave more than [`MAX_FILE_BYTES`] when read (it reported
    /// no size, or a smaller one): most likely not a scenario.
    #[error("{path} holds more than the limit of {} MiB for an input file (reading stopped there)", MAX_FILE_BYTES >> 20)]
    TooLong {
        /// File that was refused.
        path: String,
    },
    /// The file is empty.
    #[error("the file is empty; expected a scenario (see docs/formats.md)")]
    Empty,
    /// The text is not well-formed, or a field has the wrong type, is missing or unknown.
    #[error("{format} error: {path}: {message}{}", location(*.line, *.column))]
    Parse {
        /// `JSON` or `TOML`.
        format: &'static str,
        /// Path of the offending field (`.` for the document itself).
        path: String,
        /// What is wrong.
        message: String,
        /// 1-based line, when known.
        line: Option<usize>,
        /// 1-based column, when known.
        column: Option<usize>,
    },
    /// Fields are well-formed but their values break the rules.
    #[error("invalid scenario:\n{}", list(.0))]
    Invalid(Vec<FieldProblem>),
    /// No built-in scenario has this name and no such file exists.
    #[error("no preset or file named `{name}`; presets: {known}")]
    UnknownScenario {
        /// What was asked for.
        name: String,
        /// Names of the presets.
        known: String,
    },
}

fn location(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(" (line {l}, column {c})"),
        (Some(l), None) => format!(" (line {l})"),
        _ => String::new(),
    }
}

fn list(problems: &[FieldProblem]) -> String {
    problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n")
}

impl ScenarioError {
    /// The problems of an [`ScenarioError::Invalid`] error (empty for other kinds).
    #[must_use]
    pub fn problems(&self) -> &[FieldProblem] {
        match self {
            ScenarioError::Invalid(p) => p,
            _ => &[],
        }
    }
}

/// Collects problems while walking a file.
#[derive(Default)]
pub(super) struct Check {
    pub(super) problems: Vec<FieldProblem>,
}

impl Check {
    pub(super) fn fail(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.problems.push(FieldProblem { path: path.into(), message: message.into() });
    }

    pub(super) fn finite(&mut self, path: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(path, format!("must be a finite number, got {}", num(v)));
            false
        }
    }

    /// A pair of finite numbers (e.g. a velocity).
    pub(super) fn pair(&mut self, path: &str, p: [f64; 2]) -> bool {
        let a = self.finite(&format!("{path}[0]"), p[0]);
        let b = self.finite(&format!("{path}[1]"), p[1]);
        a && b
    }

    /// A position, km: finite and within [`MAX_COORDINATE_KM`] of the origin on each axis.
    pub(super) fn point(&mut self, path: &str, p: [f64; 2]) -> bool {
        let mut ok = true;
        for (k, v) in p.iter().enumerate() {
            ok &= self.within(&format!("{path}[{k}]"), *v, -MAX_COORDINATE_KM, MAX_COORDINATE_KM);
        }
        ok
    }

    /// A radius, km: in `(0, MAX_RADIUS_KM]`.
    pub(super) fn radius(&mut self, path: &str, v: f64) -> bool {
        if !self.positive(path, v) {
            return false;
        }
        if v > MAX_RADIUS_KM {
            self.fail(path, format!("must be ≤ {MAX_RADIUS_KM} km, got {}", num(v)));
            return false;
        }
        true
    }

    pub(super) fn positive(&mut self, path: &str, v: f64) -> bool {
        if !self.finite(path, v) {
            return false;
        }
        if v > 0.0 {
            true
        } else {
            self.fail(path, format!("must be > 0, got {}", num(v)));
            false
        }
    }

    pub(super) fn within(&mut self, path: &str, v: f64, lo: f64, hi: f64) -> bool {
        if !self.finite(path, v) {
            return false;
        }
        if v >= lo && v <= hi {
            true
        } else {
            self.fail(path, format!("must be in [{lo}, {hi}], got {}", num(v)));
            false
        }
    }
}

/// A number as a reader wants to see it in a message: `-5`, `0.25`, `1e300` (not 301 digits).
pub(super) fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e9).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}
