//! Planners: the paper's Through-out method with its global guidance, its comparison methods
//! Detour and Cross Gaps ([`baseline`]), and the shared types every method returns.
//!
//! Every method plans the same way from the outside: [`plan`] takes a validated scenario and
//! returns a [`Plan`] whose flown [`Trajectory`](crate::trajectory::Trajectory) comes from the
//! closed-loop simulator in [`crate::sim`]. The baselines compute their whole path first and
//! fly it through the same loop with a scripted pilot, so arrival, moving-threat tracks,
//! separation and metrics are measured the same way for every method. A method that cannot
//! reach the arrival circle says so in [`Plan::reached_goal`] and [`Plan::reason`]; that is an
//! outcome, not an error.

pub mod baseline;
pub mod global;
pub mod greedy;
pub mod horizon;
pub mod through_out;
pub mod velocity_obstacle;
mod vertical;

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
    /// The global route the horizons were guided by, if any; for the baselines, their planned
    /// polyline.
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
    let started = std::time::Instant::now();
    match method {
        Method::ThroughOut => {
            let mut pilot = through_out::ThroughOut::with_deadline(scenario, deadline(started, scenario));
            let mut record = sim::run(scenario, &mut pilot, &config, started);
            record.planning_time = started.elapsed();
            Plan { method, record, route: pilot.route().cloned(), notes: pilot.notes() }
        }
        Method::GreedyVo => {
            let mut pilot = greedy::GreedyVo::with_deadline(scenario, deadline(started, scenario));
            // one decision a second: bounded by the mission-time limit, not the horizon count
            let config = SimConfig { max_horizons: (config.max_mission_s / greedy::STEP_S) as usize + 1, ..config };
            let mut record = sim::run(scenario, &mut pilot, &config, started);
            record.planning_time = started.elapsed();
            Plan { method, record, route: None, notes: Vec::new() }
        }
        Method::Detour | Method::CrossGaps => {
            let until = deadline(started, scenario);
            let path = if method == Method::Detour {
                baseline::detour::plan_until(scenario, until)
            } else {
                baseline::cross_gaps::plan_until(scenario, until)
            };
            fly_baseline(scenario, method, path, config, started)
        }
    }
}

/// Flies a baseline's precomputed path through the closed loop.
fn fly_baseline(
    scenario: &Scenario,
    method: Method,
    path: baseline::BaselinePath,
    mut config: SimConfig,
    started: std::time::Instant,
) -> Plan {
    // the path is planned already: the loop's planning budgets do not apply, and the mission
    // lasts as long as the path
    let duration_s = path.segments.last().map_or(0.0, crate::geometry::TimedBezier::t1_s);
    config.max_horizons = usize::MAX;
    config.max_wall_s = f64::INFINITY;
    config.max_mission_s = config.max_mission_s.max(duration_s + 60.0).min(sim::MAX_MISSION_S);
    // the scripted pilot ignores moving threats: replanning on a predicted conflict or a risk
    // would only repeat its plan (tracks, separation and collisions are still recorded)
    config.check_interval_s = f64::INFINITY;
    config.risk_replan_s = f64::INFINITY;
    // planned in the plane: flown level, or over the terrain at the lowest safe profile
    let start = scenario.start;
    let (segments, cut) = vertical::give_altitude(scenario, path.segments, start.altitude_m, start.climb_mps);
    let mut pilot = baseline::Scripted::new(segments);
    let mut record = sim::run(scenario, &mut pilot, &config, started);
    if !path.reached_goal || cut.is_some() {
        record.reached_goal = false;
        record.reason = cut.or(path.reason).or(record.reason);
    }
    record.planning_time = started.elapsed();
    let length_m = path.polyline_m.windows(2).map(|w| w[0].distance(w[1])).sum();
    let route = Some(global::Route { points: path.polyline_m, cost_m: length_m, length_m });
    Plan { method, record, route, notes: path.notes }
}
