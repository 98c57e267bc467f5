//! One error type for the whole crate.
//!
//! Every layer keeps its own typed error ([`ScenarioError`] with its field paths,
//! [`TerrainError`], [`MissionError`], …), which is what a caller matching on causes wants.
//! [`Error`] gathers them, so that code calling several layers can use one `Result` and `?`
//! without boxing; each variant keeps the layer's error as its source.

use crate::mission::MissionError;
use crate::mission::montecarlo::McConfigError;
use crate::report::result::{ResultFileError, SampleIntervalError};
use crate::scenario::{ImportError, ScenarioError};
use crate::terrain::TerrainError;
use crate::verify::Unchecked;

/// Any error the library returns.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scenario that cannot be read or does not validate (every field's problem).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A GeoJSON file that cannot be imported as a scenario.
    #[error(transparent)]
    Import(#[from] ImportError),
    /// Terrain that cannot be read or used.
    #[error(transparent)]
    Terrain(#[from] TerrainError),
    /// A mission that cannot be planned or checked.
    #[error(transparent)]
    Mission(#[from] MissionError),
    /// A sampling interval that does not fit.
    #[error(transparent)]
    SampleInterval(#[from] SampleIntervalError),
    /// A result file that cannot be read.
    #[error(transparent)]
    ResultFile(#[from] ResultFileError),
    /// A result that cannot be checked.
    #[error(transparent)]
    Unchecked(#[from] Unchecked),
    /// A Monte Carlo batch that cannot run.
    #[error(transparent)]
    MonteCarlo(#[from] McConfigError),
    /// An export that cannot be made.
    #[cfg(feature = "exports")]
    #[error(transparent)]
    Export(#[from] crate::report::export::ExportError),
    /// A plot that cannot be drawn.
    #[cfg(feature = "plots")]
    #[error(transparent)]
    Plot(#[from] crate::report::PlotError),
}

/// A `Result` with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_errors_convert_and_keep_their_message() {
        fn read() -> Result<crate::scenario::Scenario> {
            Ok(crate::scenario::from_str("name = 1", crate::scenario::Format::Toml)?)
        }
        let e = read().expect_err("not a scenario");
        assert!(matches!(e, Error::Scenario(_)), "{e:?}");
        assert!(!e.to_string().is_empty());
        let mc: Error = McConfigError::Runs { runs: 0 }.into();
        assert_eq!(mc.to_string(), McConfigError::Runs { runs: 0 }.to_string());
    }
}
