//! A greedy velocity-obstacle controller, kept as a yardstick for the planner.
//!
//! Every second it picks, among the velocities reachable within one second under the vehicle
//! limits, the one closest to "cruise toward the route ahead" whose relative velocity lies
//! outside every sensed threat's collision cone (inflated by the safety margin) for the next
//! [`HORIZON_S`] seconds; with no safe velocity it takes the one with the largest miss. It
//! reacts only when a cone blocks its way, which makes it safe under the paper's bounds but
//! slow: it turns away late and hard.

use super::global::{Route, RouteProblem};
use crate::geometry::{QuadBezier, TimedBezier, Vec2, rotate};
use crate::planner::{HorizonPlan, Pilot};
use crate::scenario::Scenario;
use crate::threat::MovingState;
use crate::threat::velocity_obstacle::closest_approach;
use crate::vehicle::VehicleState;

/// Decision interval, s.
pub const STEP_S: f64 = 1.0;
/// How far ahead the greedy pilot looks at the ground, s.
const LOOKAHEAD_S: f64 = 120.0;
/// How far ahead collision cones are considered, s.
pub const HORIZON_S: f64 = 600.0;
/// Look-ahead along the route for the desired heading, m.
const LOOKAHEAD_M: f64 = 3_000.0;

/// The greedy controller.
#[derive(Debug)]
pub struct GreedyVo<'a> {
    scenario: &'a Scenario,
    route: Option<Route>,
    progress_s: f64,
}

impl<'a> GreedyVo<'a> {
    /// Controller for `scenario`, following the global route around static threats.
    #[must_use]
    pub fn new(scenario: &'a Scenario) -> Self {
        Self::with_deadline(scenario, None)
    }

    /// As [`GreedyVo::new`], with the route search given half the time to `deadline` (as
    /// Through-out's is): a search that does not finish leaves it steering for the arrival
    /// circle's centre.
    #[must_use]
    pub fn with_deadline(scenario: &'a Scenario, deadline: Option<std::time::Instant>) -> Self {
        let field = scenario.column_field();
        let problem =
            RouteProblem::for_scenario(scenario, &field, scenario.planner.exposure_weight, scenario.start.position_m);
        let now = std::time::Instant::now();
        let half = deadline.map(|d| now + d.saturating_duration_since(now) / 2);
        let route = crate::planner::global::plan_route_until(&problem, half).ok();
        Self { scenario, route, progress_s: 0.0 }
    }

    fn desired(&mut self, p: Vec2) -> Vec2 {
        let target = match &self.route {
            Some(r) => {
                self.progress_s = r.project(p, (self.progress_s - LOOKAHEAD_M).max(0.0));
                r.point_at(self.progress_s + LOOKAHEAD_M)
            }
            None => self.scenario.goal.center_m,
        };
        (target - p).normalize_or(Vec2::X) * self.scenario.planner.cruise_speed_mps
    }
}

impl Pilot for GreedyVo<'_> {
    fn plan(&mut self, state: VehicleState, t_s: f64, known: &[MovingState], _previous: &[TimedBezier]) -> HorizonPlan {
        let l = self.scenario.vehicle;
        let margin = self.scenario.planner.safety_margin_m;
        let want = self.desired(state.position_m);
        let v0 = state.velocity_mps;
        let speed = v0.length();
        let a_max = l.accel_magnitude_max_mps2() * STEP_S;
        let turn_max = l.effective_lateral_accel_max_mps2() / speed.max(1.0) * STEP_S;
        let mut best: Option<(bool, f64, Vec2)> = None;
        for i in -10..=10 {
            let dh = turn_max * f64::from(i) / 10.0;
            for j in -4..=4 {
                let ds = (l.accel_max_mps2.max(-l.accel_min_mps2)) * STEP_S * f64::from(j) / 4.0;
                // 1 % above the slowest speed: a turning segment dips slightly below its end speeds
                let s = (speed + ds).clamp(1.01 * l.speed_min_mps, l.speed_max_mps);
                let v = rotate(v0, dh).normalize_or(Vec2::X) * s;
                if (v - v0).length() > a_max + 1e-9 {
                    continue;
                }
                let mut worst = f64::INFINITY;
                for m in known {
                    let (t, d) = closest_approach(state.position_m, v, m.position_m, m.velocity_mps);
                    if t <= HORIZON_S {
                        worst = worst.min(d - (m.radius_m + margin));
                    }
                }
                let safe = worst >= 0.0;
                let score = if safe { -(v - want).length() } else { worst };
                let better = match best {
                    None => true,
                    Some((bs, bscore, _)) => (safe && !bs) || (safe == bs && score > bscore),
                };
                if better {
                    best = Some((safe, score, v));
                }
            }
        }
        let v1 = best.map_or(v0, |b| b.2);
        let p0 = state.position_m;
        let p1 = p0 + 0.5 * STEP_S * v0;
        let p2 = p1 + 0.5 * STEP_S * v1;
        let step = TimedBezier::new(QuadBezier::new(p0, p1, p2), t_s, STEP_S);
        // its altitude: over the ground of the next minutes straight on, kept for this step
        let ahead = TimedBezier::new(QuadBezier::line(p2, p2 + LOOKAHEAD_S * v1), t_s + STEP_S, LOOKAHEAD_S);
        let (profiled, _) =
            super::vertical::give_altitude(self.scenario, vec![step, ahead], state.altitude_m, state.climb_mps);
        let segment = profiled
            .first()
            .copied()
            .filter(|s| (s.t1_s() - step.t1_s()).abs() < 1e-9)
            .unwrap_or(step.level_at(state.altitude_m));
        HorizonPlan {
            segments: vec![segment],
            evaluations: 0,
            solves_at_budget: 0,
            feasible: best.is_some_and(|b| b.0),
            fallback: false,
            replan_after_s: None,
        }
    }
}
