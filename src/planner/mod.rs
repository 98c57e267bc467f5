//! Planners: the paper's Through-out method with its global guidance, its comparison methods
//! Detour and Cross Gaps ([`baseline`]), and the shared types every method returns.
//!
//! Every method is a [`Pilot`]: the closed loop (`sim`) hands it the present state and the
//! threats in sensing range and flies the [`HorizonPlan`] it returns. The baselines compute
//! their whole path first and fly it through the same loop with a scripted pilot, so
//! arrival, moving-threat tracks, separation and metrics are measured the same way for every
//! method; `mission::plan` puts a method and the loop together.

pub mod baseline;
pub mod global;
pub mod greedy;
pub mod horizon;
mod pilot;
pub mod through_out;
pub(crate) mod vertical;

pub use pilot::{HorizonPlan, Pilot};

use crate::scenario::Scenario;
use std::fmt;
use std::str::FromStr;

/// A planning method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Method {
    /// The paper's method: receding-horizon Bézier SQP that crosses threats at least cost.
    ThroughOut,
    /// Go around whole clusters of threats ([`baseline::detour`]).
    Detour,
    /// Thread the gaps between threats, never entering one ([`baseline::cross_gaps`]).
    CrossGaps,
    /// A greedy velocity-obstacle controller following the global route (a yardstick for
    /// moving threats).
    GreedyVo,
}

impl Method {
    /// Every method, in the order `compare` reports them.
    pub const ALL: [Method; 3] = [Method::ThroughOut, Method::CrossGaps, Method::Detour];

    /// Name used in files and on the command line.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Method::ThroughOut => "through-out",
            Method::Detour => "detour",
            Method::CrossGaps => "cross-gaps",
            Method::GreedyVo => "greedy-vo",
        }
    }
}

impl Method {
    /// The same as [`Method::name`], for code that reads a method like a string.
    #[must_use]
    pub fn as_str(&self) -> &'static str {
        self.name()
    }
}

/// A method equals its name (`Method::Detour == "detour"`).
impl PartialEq<&str> for Method {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

/// Written in files as its [`Method::name`].
impl serde::Serialize for Method {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// Read from its name or one of the spellings [`Method::from_str`] accepts.
impl<'de> serde::Deserialize<'de> for Method {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "through-out" | "throughout" | "through_out" => Ok(Method::ThroughOut),
            "detour" => Ok(Method::Detour),
            "cross-gaps" | "crossgaps" | "cross_gaps" => Ok(Method::CrossGaps),
            "greedy-vo" => Ok(Method::GreedyVo),
            other => Err(format!("unknown method `{other}`; expected through-out, cross-gaps, detour or greedy-vo")),
        }
    }
}

/// When the planning-time budget of `scenario` runs out for a run started at `started`
/// (`None` when it is too large to represent, i.e. never).
#[must_use]
pub fn deadline(started: std::time::Instant, scenario: &Scenario) -> Option<std::time::Instant> {
    let budget = std::time::Duration::try_from_secs_f64(scenario.planner.max_planning_time_s).ok()?;
    started.checked_add(budget)
}
