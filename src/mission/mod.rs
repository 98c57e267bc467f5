//! A mission from start to finish: plan a scenario with a method and fly it through the
//! closed loop, build the result file and check it, compare the methods, run Monte Carlo
//! campaigns. This is the layer the command-line tool and the Python package call; it sits
//! above the planners (`planner`), the loop (`sim`), the result model (`result`) and the
//! checker (`verify`).
//!
//! ```
//! use uavplan::mission::{self, Request};
//! use uavplan::scenario;
//!
//! let s = scenario::resolve("static-2")?;
//! let checked = mission::plan_checked(&s, &Request::default())?;
//! assert!(checked.result.reached_goal);
//! assert!(checked.passed(), "{:?}", checked.failure());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod montecarlo;

use crate::geo::GeoPoint;
use crate::planner::global::Route;
use crate::planner::{self, Method};
use crate::report::explain;
use crate::report::result::{self, PlanResult, ResultOptions, SampleIntervalError};
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::{self, Plan, PlanOptions, SimConfig, metrics};
use crate::threat::{MotionKind, MotionModel};
use crate::verify::{self, Report, Unchecked, Violation};

/// What a planning run is asked for besides the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Request {
    /// Planning method.
    pub method: Method,
    /// Seed of the random threat manoeuvres.
    pub seed: u64,
    /// How the moving threats move: at constant velocity, or by seeded random manoeuvres
    /// (the scenario's own bounds when it gives random ones, else the paper's).
    pub threat_motion: MotionKind,
    /// Interval of the result's samples, s.
    pub sample_s: f64,
}

impl Default for Request {
    /// Through-out, seed 0, threats at constant velocity, a sample a second: what
    /// `uavplan plan` does without options.
    fn default() -> Self {
        Self { method: Method::ThroughOut, seed: 0, threat_motion: MotionKind::ConstantVelocity, sample_s: 1.0 }
    }
}

/// Why a mission could not be planned or checked (a plan that misses the arrival circle is
/// an outcome, not an error).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MissionError {
    /// The sampling interval does not fit the flight.
    #[error("sample_s {sample_s}: cannot sample `{scenario}` so: {source}")]
    SampleInterval {
        /// The interval asked for, s.
        sample_s: f64,
        /// The scenario's name.
        scenario: String,
        /// What is wrong with it.
        #[source]
        source: SampleIntervalError,
    },
    /// The result names a geographic origin the scenario cannot be placed at.
    #[error("cannot place the scenario at the result's origin: {0}")]
    Origin(#[source] ScenarioError),
    /// The result could not be checked against the scenario.
    #[error(transparent)]
    Unchecked(#[from] Unchecked),
}

/// The motion model a run of `scenario` gives its moving threats for `kind`.
#[must_use]
pub fn motion_model(kind: MotionKind, scenario: &Scenario) -> MotionModel {
    match kind {
        MotionKind::ConstantVelocity => MotionModel::ConstantVelocity,
        MotionKind::RandomManoeuvre => montecarlo::random_motion(scenario),
    }
}

/// Checks, before planning, that samples every `sample_s` fit the longest flight the closed
/// loop allows for `scenario`.
///
/// # Errors
/// [`MissionError::SampleInterval`].
pub fn check_sample_interval(scenario: &Scenario, sample_s: f64) -> Result<(), MissionError> {
    let longest_s = SimConfig::from_scenario(scenario, &PlanOptions::default()).max_mission_s;
    result::check_sample_interval(sample_s, longest_s).map_err(|source| MissionError::SampleInterval {
        sample_s,
        scenario: scenario.name.clone(),
        source,
    })
}

/// A planned result and the tool's own check of it.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The result file, with a note heading its notes when it fails its check.
    pub result: PlanResult,
    /// The violations of the scenario the check finds (none when it passes).
    pub violations: Vec<Violation>,
    /// Why the result could not be checked, when it could not.
    pub unchecked: Option<String>,
}

impl Checked {
    /// Whether the result passes every check `uavplan verify` runs.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.violations.is_empty() && self.unchecked.is_none()
    }

    /// A one-line account of the failure, when the result violates the scenario.
    #[must_use]
    pub fn failure(&self) -> Option<String> {
        let first = self.violations.first()?;
        Some(format!("{} violation(s) of the scenario, the first: {first}", self.violations.len()))
    }
}

/// Plans `scenario` as `request` asks, builds the result file (with the explanation of the
/// threats it enters, whose search for a way around shares the run's budget) and checks it
/// with the library's checker ([`verify::check_plan`]) before anything reports success.
///
/// # Errors
/// [`MissionError::SampleInterval`] when the samples do not fit the flight.
pub fn plan_checked(scenario: &Scenario, request: &Request) -> Result<Checked, MissionError> {
    let motion = motion_model(request.threat_motion, scenario);
    let options = PlanOptions { seed: request.seed, threat_motion: Some(motion) };
    let started = std::time::Instant::now();
    let plan = plan(scenario, request.method, &options);
    // exactly, now that the flight is known (a baseline's path may be longer than the loop's
    // limit a check before planning assumes)
    let flight_s = plan.record.trajectory.end_time_s() - plan.record.trajectory.start_time_s();
    result::check_sample_interval(request.sample_s, flight_s).map_err(|source| MissionError::SampleInterval {
        sample_s: request.sample_s,
        scenario: scenario.name.clone(),
        source,
    })?;
    let mut m = metrics::evaluate(scenario, &plan.record);
    let why = explain::explain_until(scenario, &m, planner::deadline(started, scenario));
    m.avoidance = Some(avoidance_cost(scenario, request.method, &m));
    let why = join_sentences(why, explain::loops(&plan.record, &m.loops));
    let options = ResultOptions { sample_s: request.sample_s, seed: request.seed };
    let mut result = PlanResult::new(scenario, &plan, why, motion.kind(), &options);
    result.metrics.avoidance = m.avoidance.as_ref().map(result::AvoidanceOut::from);
    let (violations, unchecked) = match verify::check_plan(scenario, &result) {
        Ok(rep) => (rep.violations, None),
        Err(e) => (Vec::new(), Some(e.to_string())),
    };
    if let Some(first) = violations.first() {
        let n = violations.len();
        result.notes.push(format!(
            "the tool's own check of this result finds {n} violation(s) of the scenario, the first: {first}"
        ));
    }
    Ok(Checked { result, violations, unchecked })
}

/// Two optional sentences as one text.
fn join_sentences(a: Option<String>, b: Option<String>) -> Option<String> {
    match (a, b) {
        (Some(a), Some(b)) => Some(format!("{a} {b}")),
        (a, b) => a.or(b),
    }
}

/// What avoiding the moving threats cost the flight whose metrics are `flown`: its length
/// and time against `method`'s flight of `scenario` without its moving threats (planned
/// here, with the scenario's own budget). Without moving threats the reference flight is
/// the flight itself and the cost is zero, planned no second time.
#[must_use]
pub fn avoidance_cost(scenario: &Scenario, method: Method, flown: &metrics::Metrics) -> metrics::AvoidanceCost {
    if !scenario.has_moving_threats() {
        return metrics::AvoidanceCost::between(flown, flown);
    }
    let calm = montecarlo::without_moving_threats(scenario);
    let reference = plan(&calm, method, &PlanOptions::default());
    let r = metrics::evaluate(&calm, &reference.record);
    metrics::AvoidanceCost::between(flown, &r)
}

/// Plans `scenario` with every method of [`Method::ALL`], in that order, each checked as
/// [`plan_checked`] checks it (`request.method` is not used).
///
/// # Errors
/// As [`plan_checked`].
pub fn compare(scenario: &Scenario, request: &Request) -> Result<Vec<Checked>, MissionError> {
    Method::ALL.iter().map(|&method| plan_checked(scenario, &Request { method, ..*request })).collect()
}

/// Checks `result` against `scenario`, every rule `uavplan verify` checks: the geometry, the
/// vehicle limits, the threats, the geographic frame and, in three dimensions, the ground,
/// the vertical limits and the radars. A geographic scenario planned at another origin
/// (`--origin`) is checked in the plane the result was planned in.
///
/// # Errors
/// [`MissionError::Origin`] when the scenario cannot be placed at the result's origin,
/// [`MissionError::Unchecked`] when the result cannot be checked.
pub fn verify(scenario: &Scenario, result: &PlanResult) -> Result<Report, MissionError> {
    let placed;
    let scenario = match &result.origin {
        Some(o) if o.source == "option" => {
            placed = scenario.clone().with_origin(GeoPoint::new(o.lat_deg, o.lon_deg)).map_err(MissionError::Origin)?;
            &placed
        }
        _ => scenario,
    };
    Ok(verify::check_plan(scenario, result)?)
}

/// Plans `scenario` with `method`.
#[must_use]
pub fn plan(scenario: &Scenario, method: Method, options: &PlanOptions) -> Plan {
    let config = SimConfig::from_scenario(scenario, options);
    let started = std::time::Instant::now();
    match method {
        Method::ThroughOut => {
            let mut pilot =
                planner::through_out::ThroughOut::with_deadline(scenario, planner::deadline(started, scenario));
            let mut record = sim::run(scenario, &mut pilot, &config, started);
            record.planning_time = started.elapsed();
            Plan { method, record, route: pilot.route().cloned(), notes: pilot.notes() }
        }
        Method::GreedyVo => {
            let mut pilot = planner::greedy::GreedyVo::with_deadline(scenario, planner::deadline(started, scenario));
            // one decision a second: bounded by the mission-time limit, not the horizon count
            let config =
                SimConfig { max_horizons: (config.max_mission_s / planner::greedy::STEP_S) as usize + 1, ..config };
            let mut record = sim::run(scenario, &mut pilot, &config, started);
            record.planning_time = started.elapsed();
            Plan { method, record, route: None, notes: Vec::new() }
        }
        Method::Detour | Method::CrossGaps => {
            let until = planner::deadline(started, scenario);
            let path = if method == Method::Detour {
                planner::baseline::detour::plan_until(scenario, until)
            } else {
                planner::baseline::cross_gaps::plan_until(scenario, until)
            };
            fly_baseline(scenario, method, path, config, started)
        }
    }
}

/// Flies a baseline's precomputed path through the closed loop.
fn fly_baseline(
    scenario: &Scenario,
    method: Method,
    path: planner::baseline::BaselinePath,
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
    let (mut pilot, cut) = planner::baseline::Scripted::over_ground(scenario, path.segments);
    let mut record = sim::run(scenario, &mut pilot, &config, started);
    if !path.reached_goal || cut.is_some() {
        record.reached_goal = false;
        record.reason = cut.or(path.reason).or(record.reason);
    }
    record.planning_time = started.elapsed();
    let length_m = path.polyline_m.windows(2).map(|w| w[0].distance(w[1])).sum();
    let route = Some(Route { points: path.polyline_m, cost_m: length_m, length_m });
    Plan { method, record, route, notes: path.notes }
}
