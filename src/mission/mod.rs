//! A mission from start to finish: plan a scenario with a method and fly it through the
//! closed loop, build the result file and check it, compare the methods, run Monte Carlo
//! campaigns. This is the layer the command-line tool and the Python package call; it sits
//! above the planners (`planner`), the loop (`sim`), the result model (`result`) and the
//! checker (`verify`), and below the reports.

pub mod montecarlo;

use crate::planner::global::Route;
use crate::planner::{self, Method};
use crate::scenario::Scenario;
use crate::sim::{self, Plan, PlanOptions, SimConfig};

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
