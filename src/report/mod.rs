//! Reports of a planning run: the result file, the summary, the explanation, plots, and the
//! comparison of the methods.

pub mod compare;
pub mod explain;
pub mod export;
pub mod html;
pub mod plot;
mod png;
pub mod profile;
pub mod result;
pub mod summary;

pub use compare::{CompareFile, Comparison};
pub use plot::{PlotError, plot, plot_compare};
pub use result::{OriginOut, PlanResult, ResultOptions};
