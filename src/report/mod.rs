//! Reports of a planning run: the result file, the summary, the explanation and plots.

pub mod explain;
pub mod html;
pub mod plot;
pub mod result;
pub mod summary;

pub use plot::{PlotError, plot};
pub use result::{PlanResult, ResultOptions};
