//! Planners: the paper's Through-out method with its global guidance, and the shared types
//! every method returns.
//!
//! Every method plans the same way from the outside: [`plan`] takes a validated scenario and
//! returns a [`Plan`] whose flown [`Trajectory`] comes from the closed-loop simulator in
//! [`crate::sim`]. A method that cannot reach the arrival circle says so in
//! [`Plan::reached_goal`] and [`Plan::reason`]; that is an outcome, not an error.

pub mod global;
pub mod horizon;
pub mod through_out;
pub mod velocity_obstacle;

use crate::scenario::Scenario;
use crate::sim::{self, SimConfig, SimRecord};
use crate::threat::MotionModel;
use std::fmt;
use std::str::FromStr;

/// A planning method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Method {
    /// The paper's method: receding-horizon Bézier SQP that crosses threats at least cost.
    ThroughOut,
}

impl Method {
    /// Name used in files and on the command line.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Method::ThroughOut => "through-out",
        }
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
            other => Err(format!("unknown method `{other}`; expected through-out")),
        }
    }
}

/// Options of one planning run that are not part of the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanOptions {
    /// Seed of the random threat manoeuvres.
    pub seed: u64,
    /// Motion model of moving threats; `None` uses each threat's model and else constant
    /// velocity (the scenario's `threat_motion` applies only when asked for, e.g. by
    /// `montecarlo`).
    pub threat_motion: Option<MotionModel>,
}

/// Result of a planning run.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Method that produced it.
    pub method: Method,
    /// Closed-loop record: flown trajectory, horizons, threat tracks.
    pub record: SimRecord,
    /// The global route the horizons were guided by, if any.
    pub route: Option<global::Route>,
    /// Remarks for the summary (e.g. the start lies inside a threat).
    pub notes: Vec<String>,
}

impl Plan {
    /// Whether the UAV entered the arrival circle.
    #[must_use]
    pub fn reached_goal(&self) -> bool {
        self.record.reached_goal
    }

    /// Why the arrival circle was not reached, when it was not.
    #[must_use]
    pub fn reason(&self) -> Option<&str> {
        self.record.reason.as_deref()
    }
}

/// When the planning-time budget of `scenario` runs out for a run started at `started`
/// (`None` when it is too large to represent, i.e. never).
#[must_use]
pub fn deadline(started: std::time::Instant, scenario: &Scenario) -> Option<std::time::Instant> {
    let budget = std::time::Duration::try_from_secs_f64(scenario.planner.max_planning_time_s).ok()?;
    started.checked_add(budget)
}

/// Plans `scenario` with `method`.
#[must_use]
pub fn plan(scenario: &Scenario, method: Method, options: &PlanOptions) -> Plan {
    let config = SimConfig::from_scenario(scenario, options);
    match method {
        Method::ThroughOut => {
            let started = std::time::Instant::now();
            let mut pilot = through_out::ThroughOut::with_deadline(scenario, deadline(started, scenario));
            let mut record = sim::run(scenario, &mut pilot, &config, started);
            record.planning_time = started.elapsed();
            Plan { method, record, route: pilot.route().cloned(), notes: pilot.notes() }
        }
    }
}
