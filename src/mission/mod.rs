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
use std::sync::OnceLock;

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

    /// A one-line account of the failure, when the result violates the scenario or could not
    /// be checked at all (a result the tool cannot vouch for is not a success either).
    #[must_use]
    pub fn failure(&self) -> Option<String> {
        if let Some(first) = self.violations.first() {
            return Some(format!("{} violation(s) of the scenario, the first: {first}", self.violations.len()));
        }
        self.unchecked.as_ref().map(|why| format!("the result could not be checked: {why}"))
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
    if let Some(why) = &unchecked {
        result.notes.push(format!("the tool's own check could not check this result: {why}"));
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
            let fly = || {
                let mut pilot =
                    planner::through_out::ThroughOut::with_deadline(scenario, planner::deadline(started, scenario));
                let mut record = sim::run(scenario, &mut pilot, &config, started);
                stop_before_ground(scenario, &mut record);
                record.planning_time = started.elapsed();
                Plan { method, record, route: pilot.route().cloned(), notes: pilot.notes(), full_column: None }
            };
            if !needs_full_column(scenario) {
                return fly();
            }
            // The full-column plan is built and flown beside the 3-D one, on another core
            // when one is free (building its scenario, airspace and coverage grid took 5 to
            // 14 ms of 3-D plans of 20 to 60 ms when it came first), and given up at its next
            // horizon once the 3-D plan turns out to need no comparison; on a busy pool it
            // runs after the 3-D plan, as it would in turn.
            let verdict = OnceLock::new();
            let (plan, column) = rayon::join(
                || {
                    let plan = fly();
                    let own = metrics::evaluate(scenario, &plan.record);
                    let _ = verdict.set(Verdict { reached_goal: plan.record.reached_goal, cost_m: own.cost_m });
                    (plan, own)
                },
                || {
                    let column = scenario.as_full_column().ok()?;
                    let run = fly_full_column(scenario, &column, options, &verdict);
                    Some((column, run))
                },
            );
            let Some((column, run)) = column else { return plan.0 };
            let mut plan = no_worse_than_full_column(scenario, &column, plan, run);
            plan.record.planning_time = started.elapsed();
            plan
        }
        Method::GreedyVo => {
            let mut pilot = planner::greedy::GreedyVo::with_deadline(scenario, planner::deadline(started, scenario));
            // one decision a second: bounded by the mission-time limit, not the horizon count
            let config =
                SimConfig { max_horizons: (config.max_mission_s / planner::greedy::STEP_S) as usize + 1, ..config };
            let mut record = sim::run(scenario, &mut pilot, &config, started);
            record.planning_time = started.elapsed();
            Plan { method, record, route: None, notes: Vec::new(), full_column: None }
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

/// Ends a flight before it runs under the vehicle's clearance over the ground: a horizon that
/// finds no plan over the ground ahead (none of its solves meets the terrain rows) leaves the
/// least short one, which the loop would fly into the hill. The flight stops a second before
/// the first point more than the planner's slack under the clearance, and says where.
/// (Baselines planned in the plane are cut the same way when given their altitude.)
fn stop_before_ground(scenario: &Scenario, record: &mut sim::SimRecord) {
    let Some((_, p, t_s)) = planner::vertical::first_below_ground(scenario, record.trajectory.segments()) else {
        return;
    };
    let cut = (t_s - 1.0).max(record.trajectory.start_time_s());
    record.trajectory.truncate_at(cut);
    record.reached_goal = false;
    record.reason = Some(format!(
        "no plan found over the ground ahead at ({:.1}, {:.1}) km that keeps the clearance within the climb limits and the ceiling; the flight stops before it, at t = {cut:.0} s",
        p.x / 1e3,
        p.y / 1e3
    ));
}

/// How much cheaper than the full-column scenario's global route a 3-D plan must be for the
/// full-column plan not to be flown at all: the route is within a fraction of a per cent of
/// the least a full-column plan can cost (it ignores the turn radius), so a 3-D plan 2 % under
/// it cannot be beaten by one.
const COLUMN_ROUTE_SHARE: f64 = 0.98;

/// Whether `scenario` plans altitude and some threat does not fill its whole column: the
/// plans that are set against their full-column plan.
fn needs_full_column(scenario: &Scenario) -> bool {
    let limited = scenario.threats.iter().any(|t| match t {
        crate::scenario::ThreatSpec::Static { floor_m, ceiling_m, .. } => floor_m.is_finite() || ceiling_m.is_finite(),
        crate::scenario::ThreatSpec::Radar { .. } => true,
        _ => false,
    });
    scenario.plans_altitude() && limited
}

/// What the 3-D plan came to, for the full-column flight to tell whether it is needed.
#[derive(Debug, Clone, Copy)]
struct Verdict {
    reached_goal: bool,
    /// Its cost `L + λE` in the scenario, m.
    cost_m: f64,
}

impl Verdict {
    /// Whether the full-column plan need not be flown: the 3-D plan arrived and costs
    /// clearly less than the full-column route, the least a full-column plan can cost.
    fn settles(&self, route_cost_km: Option<f64>) -> bool {
        self.reached_goal && route_cost_km.is_some_and(|c| self.cost_m / 1000.0 <= COLUMN_ROUTE_SHARE * c)
    }
}

/// The full-column scenario's route and, unless the 3-D plan's verdict settles the
/// comparison first, its flight.
struct ColumnRun {
    route_cost_km: Option<f64>,
    flown: Option<(sim::SimRecord, Option<Route>, Vec<String>)>,
}

/// Plans `column`, the full column of `scenario`, and flies it until `verdict` (set when the
/// 3-D plan is done) says it is not needed; a flight not needed is given up at its next
/// horizon.
fn fly_full_column(
    scenario: &Scenario,
    column: &Scenario,
    options: &PlanOptions,
    verdict: &OnceLock<Verdict>,
) -> ColumnRun {
    let started = std::time::Instant::now();
    let mut pilot = planner::through_out::ThroughOut::with_deadline(column, planner::deadline(started, column));
    let route_cost_km = pilot.route().map(|r| r.cost_m / 1000.0);
    let settled = || verdict.get().is_some_and(|v| v.settles(route_cost_km));
    if settled() {
        return ColumnRun { route_cost_km, flown: None };
    }
    let config = SimConfig::from_scenario(column, options);
    let mut until = UntilSettled { pilot: &mut pilot, settled, given_up: false };
    let mut record = sim::run(column, &mut until, &config, started);
    if until.given_up {
        return ColumnRun { route_cost_km, flown: None };
    }
    // the full-column flight is cut before the ground as the 3-D one is: a flight into the
    // hill that arrives must not beat one that stops before it
    stop_before_ground(scenario, &mut record);
    ColumnRun { route_cost_km, flown: Some((record, pilot.route().cloned(), pilot.notes())) }
}

/// A pilot that plans no more once `settled` holds: its empty horizon ends the flight.
struct UntilSettled<'p, 'a, F: Fn() -> bool> {
    pilot: &'p mut planner::through_out::ThroughOut<'a>,
    settled: F,
    given_up: bool,
}

impl<F: Fn() -> bool> planner::Pilot for UntilSettled<'_, '_, F> {
    fn plan(
        &mut self,
        state: crate::vehicle::VehicleState,
        t_s: f64,
        known: &[crate::threat::MovingState],
        previous: &[crate::geometry::TimedBezier],
    ) -> planner::HorizonPlan {
        if (self.settled)() {
            self.given_up = true;
            return planner::HorizonPlan {
                segments: Vec::new(),
                evaluations: 0,
                solves_at_budget: 0,
                feasible: false,
                fallback: true,
                replan_after_s: None,
            };
        }
        self.pilot.plan(state, t_s, known, previous)
    }
}

/// A Through-out plan of a scenario with altitude planned, set against the plan of the same
/// scenario with every threat a whole column (floors and ceilings dropped, radars as the
/// disc of their range): whichever costs less in the true scenario is flown, and both are
/// reported. The layered route and the 3-D horizons are local searches; this makes "never
/// worse than ignoring the third dimension" a guarantee rather than a hope. Only where a
/// threat has a vertical extent at all ([`needs_full_column`]), and the full-column plan counts
/// only when its global route leaves it a chance ([`Verdict::settles`]).
fn no_worse_than_full_column(
    scenario: &Scenario,
    column: &Scenario,
    (plan, own): (Plan, metrics::Metrics),
    run: ColumnRun,
) -> Plan {
    let ColumnRun { route_cost_km, flown } = run;
    let mut full = sim::FullColumn {
        route_cost_km,
        cost_km: None,
        column_cost_km: None,
        length_km: None,
        reached_goal: None,
        flown: false,
    };
    let verdict = Verdict { reached_goal: plan.record.reached_goal, cost_m: own.cost_m };
    let flown = flown.filter(|_| !verdict.settles(route_cost_km));
    let Some((record, route, mut notes)) = flown else {
        return Plan { full_column: Some(full), ..plan };
    };
    let theirs = sim::metrics::evaluate(scenario, &record);
    let in_column = sim::metrics::evaluate(column, &record);
    // a plan that arrives beats one that does not; then the cost decides
    let better = (record.reached_goal && !plan.record.reached_goal)
        || (record.reached_goal == plan.record.reached_goal && theirs.cost_m < own.cost_m - 1e-6);
    full.cost_km = Some(theirs.cost_m / 1000.0);
    full.column_cost_km = Some(in_column.cost_m / 1000.0);
    full.length_km = Some(theirs.length_m / 1000.0);
    full.reached_goal = Some(record.reached_goal);
    full.flown = better;
    if better {
        notes.push(format!(
            "the plan with every threat as a whole column costs less here (C = {:.2} against {:.2} for the 3-D plan) and is flown",
            theirs.cost_m / 1000.0,
            own.cost_m / 1000.0
        ));
        Plan { method: plan.method, record, route, notes, full_column: Some(full) }
    } else {
        Plan { full_column: Some(full), ..plan }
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
    Plan { method, record, route, notes: path.notes, full_column: None }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_full_column_flight_is_given_up_once_the_3d_plan_settles_the_comparison() {
        let s = crate::scenario::resolve("low-ceiling").expect("preset");
        assert!(needs_full_column(&s));
        let column = s.as_full_column().expect("a threat with a ceiling");
        let options = PlanOptions::default();
        // a 3-D plan that arrived at no cost settles it before the flight begins
        let settled = OnceLock::from(Verdict { reached_goal: true, cost_m: 0.0 });
        let run = fly_full_column(&s, &column, &options, &settled);
        assert!(run.route_cost_km.is_some_and(|c| c > 0.0) && run.flown.is_none());
        // one that did not arrive does not, nor does one still flying: the column is flown
        let short = OnceLock::from(Verdict { reached_goal: false, cost_m: 0.0 });
        let flying = OnceLock::new();
        for verdict in [&short, &flying] {
            let run = fly_full_column(&s, &column, &options, verdict);
            let (record, _, _) = run.flown.expect("flown");
            assert!(record.reached_goal && record.horizons.len() > 3);
        }
        // settled after a few horizons: given up at the next
        let late = OnceLock::new();
        let mut pilot = planner::through_out::ThroughOut::with_deadline(&column, None);
        let horizons = std::cell::Cell::new(0);
        let mut until = UntilSettled {
            pilot: &mut pilot,
            settled: || {
                horizons.set(horizons.get() + 1);
                if horizons.get() > 4 {
                    let _ = late.set(Verdict { reached_goal: true, cost_m: 0.0 });
                }
                late.get().is_some()
            },
            given_up: false,
        };
        let record =
            sim::run(&column, &mut until, &SimConfig::from_scenario(&column, &options), std::time::Instant::now());
        let planned = record.horizons.iter().filter(|h| !h.plan.segments.is_empty()).count();
        assert!(until.given_up && !record.reached_goal && planned == 4, "{planned} horizons planned");
    }
}
