//! Reports of a planning run: the result file, the summary, the explanation, plots, and the
//! comparison of the methods.

pub mod compare;
pub mod explain;
#[cfg(feature = "exports")]
pub mod export;
pub mod html;
#[cfg(feature = "plots")]
pub mod plot;
#[cfg(feature = "plots")]
mod png;
pub mod profile;
pub mod result;
pub mod summary;

pub use compare::{CompareFile, Comparison};
#[cfg(feature = "plots")]
pub use plot::{PlotError, plot, plot_compare};
pub use result::{OriginOut, PlanResult, ResultOptions};
