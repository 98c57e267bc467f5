//! Solving one horizon: several starts, the best feasible result, a safe fallback.
//!
//! A horizon runs up to a few dozen solves when no start meets every constraint (a threat
//! on top of the UAV), so the run's deadline is checked inside it: no solve starts after
//! it, and one under way ends soon after it ([`solver::solve_until`]). What the horizon has
//! then is ranked as always, down to the straight fallback, which keeps the vehicle limits.

use crate::geometry::TimedBezier;
use crate::objective::{GROUND_ROW_TOL, HorizonProblem, HorizonSpec, Violations};
use crate::planner::HorizonPlan;
use crate::solver::slsqp::FEASIBILITY_TOL;
use crate::solver::{self, NlpProblem, SolveStatus, SolverSettings};
use std::cell::Cell;

/// Most extra solves from starts that beat the first solution as they are.
const EXTRA_SOLVES: usize = 2;
/// Most extra solves from starts that keep the sides taken past moving threats.
const KEEPING_SOLVES: usize = 2;
/// Most extra solves from starts that complete no loop.
const LOOP_FREE_SOLVES: usize = 2;

/// Violation of the static keep-out rows (in horizon length scales, a few kilometres) up to
/// which a plan counts as clear of them: a few centimetres against their clearance of tens
/// of metres. SQP circling an active keep-out row within rounding seldom gets it below the
/// solver's exact tolerance, and holding it to that only sends the horizon on to further
/// starts, each run to its whole budget, for no gain.
const KEEP_OUT_TOL: f64 = 1e-5;
// the solver serves the volumes' keep-out rows as met within GROUND_ROW_TOL: the horizon
// must accept what it then stops at
const _: () = assert!(GROUND_ROW_TOL <= KEEP_OUT_TOL, "a volume row the solver counts as met is accepted");

/// Result of one candidate start.
#[derive(Debug, Clone)]
struct Candidate {
    x: Vec<f64>,
    objective: f64,
    violations: Violations,
    /// Largest shortfall of the moving threats' clearances without the allowance for their
    /// turns (which grows with the prediction time), in the rows' units: how near the plan
    /// comes to a threat as predicted.
    near: f64,
    /// Whether it passes the moving threats the way the plan being flown does
    /// ([`HorizonProblem::keeps_sides`]).
    sides_kept: bool,
    /// Whether it completes a loop after the flight so far ([`HorizonProblem::completes_loop`]).
    loops: bool,
}

impl Candidate {
    /// Within the vehicle's limits and clear of the ground: what a flown plan must be.
    fn vehicle_ok(&self) -> bool {
        self.violations.vehicle <= FEASIBILITY_TOL && self.violations.terrain <= GROUND_ROW_TOL
    }

    /// Within the vehicle's limits, whatever the ground: what the aircraft can fly at all
    /// (the ground is the flight's own check, which stops it short of the terrain).
    fn within_limits(&self) -> bool {
        self.violations.vehicle <= FEASIBILITY_TOL
    }

    /// How far the plan is from flyable (vehicle limits and ground together).
    fn unflyable(&self) -> f64 {
        self.violations.vehicle.max(self.violations.terrain)
    }

    fn clearance_ok(&self) -> bool {
        self.violations.clearance <= FEASIBILITY_TOL
    }

    fn keep_out_ok(&self) -> bool {
        self.violations.keep_out <= KEEP_OUT_TOL
    }

    fn feasible(&self) -> bool {
        self.vehicle_ok() && self.clearance_ok() && self.keep_out_ok()
    }

    /// Ordering: within the vehicle limits and clear of the ground first (of two plans that are
    /// not, the one within the vehicle limits, then the one nearer both); then clear of moving threats (a collision is
    /// worse than entering a static threat, which only costs exposure); then clear of the
    /// static threats to evade; among plans that miss a clearance, the one that comes less near
    /// a threat as predicted, then the smaller shortfall with the allowance for turns (which
    /// weighs the far end of the horizon most, so a plan flying through a threat now can have
    /// less of it than one turning away); then the lower objective.
    fn better_than(&self, other: &Candidate) -> bool {
        let key = |c: &Candidate| (c.vehicle_ok(), c.clearance_ok(), c.keep_out_ok());
        let (a, b) = (key(self), key(other));
        if a != b {
            return a > b;
        }
        // of two plans that meet every constraint, the one that completes no loop, then the
        // one that keeps to the sides taken
        if a == (true, true, true) && self.loops != other.loops {
            return !self.loops;
        }
        if a == (true, true, true) && self.sides_kept != other.sides_kept {
            return self.sides_kept;
        }
        // neither can be flown: the one within the vehicle's limits (a plan over them is
        // one the aircraft cannot fly, while one short of the ground clearance is flown only
        // until the flight stops before the ground), then the one closer to flyable
        if !a.0 && self.within_limits() != other.within_limits() {
            return self.within_limits();
        }
        if !a.0 && (self.unflyable() - other.unflyable()).abs() > 1e-9 {
            return self.unflyable() < other.unflyable();
        }
        if !a.1 && (self.near.max(0.0) - other.near.max(0.0)).abs() > 1e-6 {
            return self.near < other.near;
        }
        if !a.1 && (self.violations.clearance - other.violations.clearance).abs() > 1e-6 {
            return self.violations.clearance < other.violations.clearance;
        }
        if !a.2 && (self.violations.keep_out - other.violations.keep_out).abs() > 1e-6 {
            return self.violations.keep_out < other.violations.keep_out;
        }
        self.objective < other.objective
    }
}

/// Solves `spec` from the starts in `starts`, in order, until one gives a plan that meets
/// every constraint, and returns the best plan found.
///
/// `fallback` is a start known to meet the vehicle limits (straight flight at the present
/// velocity); it is used as it is when no solve meets them.
#[must_use]
pub fn solve(spec: HorizonSpec, starts: &[Vec<f64>], fallback: Vec<f64>, settings: &SolverSettings) -> HorizonPlan {
    solve_until(spec, starts, fallback, settings, None)
}

/// As [`solve`], within a wall-time `deadline` (see the module documentation).
#[must_use]
pub fn solve_until(
    spec: HorizonSpec,
    starts: &[Vec<f64>],
    fallback: Vec<f64>,
    settings: &SolverSettings,
    deadline: Option<std::time::Instant>,
) -> HorizonPlan {
    let past = || deadline.is_some_and(|d| std::time::Instant::now() >= d);
    // every solve of the horizon, tallied: evaluations, and solves that ran to their budget
    let (evaluations, at_budget) = (Cell::new(0), Cell::new(0));
    let run = |p: &HorizonProblem, x: &[f64]| {
        let out = solver::solve_until(p, x, settings, deadline);
        evaluations.set(evaluations.get() + out.evaluations);
        at_budget.set(at_budget.get() + usize::from(out.status == SolveStatus::MaxEvaluations));
        out
    };
    // the same program without the allowance for turns, to tell how near a plan comes
    let as_predicted = (!spec.movers.is_empty()).then(|| {
        let mut s = spec.clone();
        for mv in &mut s.movers {
            mv.growth_mps = 0.0;
        }
        HorizonProblem::new(s)
    });
    let problem = HorizonProblem::new(spec);
    // the starts as the solver takes them, clamped into the bounds: a start judged as it was
    // given (feasible, and beating the best solution) could be another point once clamped,
    // and its solve a wasted run to the budget
    let bounds = problem.bounds();
    let starts: Vec<Vec<f64>> = starts.iter().map(|x| solver::clamp_into(x, &bounds)).collect();
    let starts = starts.as_slice();
    let mut best: Option<Candidate> = None;
    let candidate = |x: Vec<f64>, objective: f64| Candidate {
        violations: problem.violations(&x),
        near: as_predicted.as_ref().map_or(f64::NEG_INFINITY, |p| p.violations(&x).clearance),
        sides_kept: problem.keeps_sides(&x),
        loops: problem.completes_loop(&x),
        x,
        objective,
    };
    let consider = |best: &mut Option<Candidate>, x: Vec<f64>, objective: f64| -> bool {
        let c = candidate(x, objective);
        let take = best.as_ref().is_none_or(|b| c.better_than(b));
        if take {
            *best = Some(c);
        }
        take
    };
    let feasible = |b: &Option<Candidate>| b.as_ref().is_some_and(Candidate::feasible);
    // Starts are tried in order until one solves to a point meeting every constraint.
    let mut solved = vec![false; starts.len()];
    for (k, start) in starts.iter().enumerate() {
        if past() {
            break;
        }
        let out = run(&problem, start);
        solved[k] = true;
        consider(&mut best, out.x, out.objective);
        if feasible(&best) {
            break;
        }
    }
    // A local optimum is not the optimum: any start not yet solved that meets every
    // constraint as it is and already beats the best solution lies in a better basin; solve
    // from the most promising of those too.
    if let Some(b) = best.as_ref().filter(|b| b.feasible()) {
        let bar = b.objective - 1e-4 * b.objective.abs().max(1.0);
        let mut promising: Vec<(f64, usize)> = starts
            .iter()
            .enumerate()
            .filter(|(k, _)| !solved[*k])
            .filter_map(|(k, x)| {
                // the objective first: most starts do not beat the bar, and their constraints
                // (as dear as a solver evaluation) need not be priced
                let f = Some(problem.objective(x, None)).filter(|f| *f < bar)?;
                let v = problem.violations(x);
                let ok = v.vehicle <= FEASIBILITY_TOL
                    && v.terrain <= GROUND_ROW_TOL
                    && v.clearance <= FEASIBILITY_TOL
                    && v.keep_out <= KEEP_OUT_TOL;
                ok.then_some((f, k))
            })
            .collect();
        promising.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, k) in promising.iter().take(EXTRA_SOLVES) {
            if past() {
                break;
            }
            solved[k] = true;
            let out = run(&problem, &starts[k]);
            consider(&mut best, out.x, out.objective);
        }
    }
    // Solves from up to `limit` of the starts not yet solved that `wanted` holds of as they
    // are, the cheapest first, until the best plan `kept` holds of.
    let solve_wanted = |best: &mut Option<Candidate>,
                        solved: &mut [bool],
                        wanted: &dyn Fn(&[f64]) -> bool,
                        limit: usize,
                        kept: &dyn Fn(&Candidate) -> bool| {
        let mut order: Vec<(f64, usize)> = starts
            .iter()
            .enumerate()
            .filter(|(k, x)| !solved[*k] && wanted(x))
            .map(|(k, x)| (problem.objective(x, None), k))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, k) in order.iter().take(limit) {
            if past() || best.as_ref().is_some_and(kept) {
                break;
            }
            solved[k] = true;
            let out = run(&problem, &starts[k]);
            consider(best, out.x, out.objective);
        }
    };
    // The best plan turns the other way past a moving threat than the plan being flown: a
    // switch of sides that, made at one replan after another, makes the UAV dither and loop.
    // Solve from the starts that keep the sides as they are too, and keep to the sides when
    // one of them meets every constraint.
    if best.as_ref().is_some_and(|b| b.feasible() && !b.sides_kept) {
        solve_wanted(&mut best, &mut solved, &|x| problem.keeps_sides(x), KEEPING_SOLVES, &|b| b.sides_kept);
    }
    // The best plan completes a loop after the flight so far (carrying on a turn the plans
    // before it began): solve from the starts that complete none as they are too, and fly
    // one of those when it meets every constraint (see `objective::turn`).
    if best.as_ref().is_some_and(|b| b.feasible() && b.loops) {
        solve_wanted(&mut best, &mut solved, &|x| !problem.completes_loop(x), LOOP_FREE_SOLVES, &|b| !b.loops);
    }
    // No solve meets the clearances with the allowance for the threats' turns: with that
    // allowance, growing over the horizon, out of reach, the least shortfall can be a plan
    // that runs past a threat rather than away from it. Meet the clearances from the threats
    // as predicted, then, solving from the starts in order until one does.
    let clear_as_predicted =
        |b: &Option<Candidate>| b.as_ref().is_some_and(|c| c.vehicle_ok() && c.near <= FEASIBILITY_TOL);
    if let Some(ap) = as_predicted.as_ref().filter(|_| !best.as_ref().is_some_and(Candidate::clearance_ok)) {
        for start in starts {
            if clear_as_predicted(&best) || past() {
                break;
            }
            let out = run(ap, start);
            consider(&mut best, out.x, out.objective);
        }
    }
    // When no solve meets every constraint (a threat manoeuvred onto the UAV), the starts
    // themselves compete too: SQP from a flyable start can end at a point that breaks the
    // vehicle limits in trading them against clearances that cannot all be met.
    if !feasible(&best) {
        for start in starts {
            let f = problem.objective(start, None);
            consider(&mut best, start.clone(), f);
        }
    }
    let mut used_fallback = false;
    if !feasible(&best) {
        let fb = solver::clamp_into(&fallback, &bounds);
        let f = problem.objective(&fb, None);
        used_fallback = consider(&mut best, fb, f);
    }
    // Clearances that no start can meet (a threat manoeuvred onto the UAV, or into a narrow
    // gap it is flying through): keep at least the clearance the best flyable plan leaves,
    // let static threats cost exposure instead of being evaded, and optimise within that, so
    // the plan is a way out chosen by the objective rather than whatever an infeasible solve
    // stopped at. The allowance for a threat's turns, which grows with the prediction time,
    // goes first: lowering a growing requirement by its worst shortfall would lower its early
    // part too, down to what lets the next seconds' flight close in on the threat, and a
    // replan every second would then close in step by step. What is kept is the best plan's
    // closest approach itself, with no slack below it beyond the rows' own soft minimum, for
    // the same reason.
    if let Some(b) = best.as_ref().filter(|b| b.vehicle_ok() && !b.clearance_ok() && !past()) {
        let mut relaxed = problem.spec().clone();
        relaxed.keep_out.clear();
        let short: Vec<bool> = problem.clearance_left_m(&b.x).iter().map(|l| *l < 0.0).collect();
        for (mv, short) in relaxed.movers.iter_mut().zip(&short) {
            if *short {
                mv.growth_mps = 0.0;
            }
        }
        let left = HorizonProblem::new(relaxed.clone()).clearance_left_m(&b.x);
        for (mv, l) in relaxed.movers.iter_mut().zip(&left) {
            if *l < 0.0 {
                mv.clearance_m = (mv.clearance_m + l).max(0.0);
            }
        }
        // the rows take a soft minimum over the samples, a little below the closest approach:
        // lower the kept clearances by that much, so that the best plan meets them as it is
        let soft_m = HorizonProblem::new(relaxed.clone()).violations(&b.x).clearance * relaxed.frame.length_scale_m;
        if soft_m > 0.0 {
            for (mv, l) in relaxed.movers.iter_mut().zip(&left) {
                if *l < 0.0 {
                    mv.clearance_m = (mv.clearance_m - soft_m).max(0.0);
                }
            }
        }
        let restored = HorizonProblem::new(relaxed);
        let out = run(&restored, &b.x);
        let v = restored.violations(&out.x);
        if v.vehicle <= FEASIBILITY_TOL && v.terrain <= GROUND_ROW_TOL && v.clearance <= FEASIBILITY_TOL {
            best = Some(candidate(out.x, out.objective));
        }
    }
    let Some(best) = best else {
        return HorizonPlan {
            segments: Vec::new(),
            evaluations: evaluations.get(),
            solves_at_budget: at_budget.get(),
            feasible: false,
            fallback: true,
            replan_after_s: None,
        };
    };
    let segments: Vec<TimedBezier> = problem.segments(&best.x).iter().map(|s| s.timed()).collect();
    HorizonPlan {
        segments,
        evaluations: evaluations.get(),
        solves_at_budget: at_budget.get(),
        feasible: best.feasible(),
        fallback: used_fallback,
        replan_after_s: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objective::chain::ChainFrame;
    use crate::objective::side::KeepSide;
    use crate::objective::terms::ChordCost;
    use crate::objective::{HorizonSettings, PredictedMover, Terminal};
    use crate::scenario::Goal;
    use crate::units::kmh_to_mps;
    use crate::vehicle::VehicleLimits;
    use glam::DVec2 as Vec2;

    /// Three segments from the origin, flying east at 125 km/h.
    fn east_at_125_kmh() -> ChainFrame {
        ChainFrame {
            p0_m: Vec2::ZERO,
            v0_mps: Vec2::new(34.7, 0.0),
            t0_s: 0.0,
            segments: 3,
            length_scale_m: 5_200.0,
            time_scale_s: 150.0,
            vertical: None,
        }
    }

    /// The paper's vehicle in the plane, to a goal by its distance, past one moving threat.
    fn one_mover_spec(frame: ChainFrame, goal: Goal, threat: PredictedMover, sides: Vec<KeepSide>) -> HorizonSpec {
        HorizonSpec {
            frame,
            limits: VehicleLimits {
                speed_min_mps: kmh_to_mps(100.0),
                speed_max_mps: kmh_to_mps(150.0),
                accel_min_mps2: -5.0,
                accel_max_mps2: 5.0,
                max_bank_rad: 30f64.to_radians(),
            },
            cost: ChordCost::new(Vec::new(), 10.0, goal),
            terminal: Terminal::GoalDistance { center_m: goal.center_m, radius_m: goal.radius_m },
            movers: vec![threat],
            fence: None,
            keep_out: Vec::new(),
            keep_out_clearance_m: 30.0,
            avoidance: None,
            min_total_s: None,
            settings: HorizonSettings {
                chords: 16,
                keep_out_samples: 16,
                mover_samples: 32,
                cruise_speed_mps: 34.7,
                speed_preference_m: 200.0,
                slowdown_weight: 1.0,
                look_ahead: false,
                duration_preference_m: 50.0,
                duration_bounds_s: (7.5, 300.0),
            },
            vertical: None,
            sides,
            loop_guard: None,
        }
    }

    #[test]
    fn a_threat_out_of_reach_with_its_turn_allowance_is_still_kept_clear_as_predicted() {
        // The UAV flies east at 125 km/h towards a 5 km threat 7 km ahead coming west at
        // 14 m/s; the goal lies beyond it. The allowance for the threat's turns grows at
        // 100 m/s, faster than the UAV can open the gap, so no plan meets the clearances with
        // it. Turning back keeps the clearance from the threat as predicted; running on into
        // it would not.
        let frame = east_at_125_kmh();
        let goal = Goal { center_m: Vec2::new(60_000.0, 0.0), radius_m: 5_000.0 };
        let threat = PredictedMover {
            position_m: Vec2::new(7_000.0, 0.0),
            velocity_mps: Vec2::new(-14.0, 0.0),
            clearance_m: 5_500.0,
            growth_mps: 100.0,
            growth_cap_m: 50_000.0,
            t_ref_s: 0.0,
        };
        let spec = one_mover_spec(frame, goal, threat, Vec::new());
        let straight = frame.encode(
            &[Vec2::new(5_200.0, 0.0), Vec2::new(10_400.0, 0.0), Vec2::new(15_600.0, 0.0)],
            &[150.0, 150.0, 150.0],
        );
        let back = frame.encode(
            &[Vec2::new(0.0, -700.0), Vec2::new(-5_000.0, -700.0), Vec2::new(-10_000.0, -700.0)],
            &[40.0, 150.0, 150.0],
        );
        let plan = solve(spec, &[straight.clone(), back], straight, &SolverSettings::default());
        assert!(!plan.feasible, "setup: the turn allowance is out of reach");
        // independently: the closest approach to the threat's predicted centre, densely
        let end = plan.segments.last().map_or(0.0, |s| s.t1_s());
        let closest = (0..=4_000)
            .map(|k| end * k as f64 / 4_000.0)
            .map(|t| {
                let p = plan.segments.iter().find(|s| t <= s.t1_s() + 1e-9).map(|s| s.position_at(t));
                p.map_or(f64::INFINITY, |p| p.distance(threat.position_m + t * threat.velocity_mps))
            })
            .fold(f64::INFINITY, f64::min);
        assert!(closest >= threat.clearance_m - 50.0, "closest approach {closest:.0} m");
    }

    /// A threat 10 km ahead, 400 m north of the UAV's line: passing south of it is the
    /// shorter way (sense +1, [`crate::objective::side`]). Asked to keep the north side (the
    /// side the plan being flown takes), the horizon keeps it although it costs more; asked
    /// for nothing, it goes south.
    #[test]
    fn a_side_to_keep_past_a_moving_threat_is_kept_where_a_plan_on_it_meets_every_constraint() {
        use crate::objective::side;
        let frame = east_at_125_kmh();
        let goal = Goal { center_m: Vec2::new(60_000.0, 0.0), radius_m: 3_000.0 };
        let threat = PredictedMover {
            position_m: Vec2::new(10_000.0, 400.0),
            velocity_mps: Vec2::new(-1.0, 0.0),
            clearance_m: 2_000.0,
            growth_mps: 0.0,
            growth_cap_m: 0.0,
            t_ref_s: 0.0,
        };
        let spec = |sides: Vec<KeepSide>| one_mover_spec(frame, goal, threat, sides);
        let start = |y_m: f64| {
            frame.encode(
                &[Vec2::new(4_000.0, 0.4 * y_m), Vec2::new(10_000.0, y_m), Vec2::new(16_000.0, y_m)],
                &[120.0, 175.0, 175.0],
            )
        };
        let straight = frame.encode(
            &[Vec2::new(5_200.0, 0.0), Vec2::new(10_400.0, 0.0), Vec2::new(15_600.0, 0.0)],
            &[150.0, 150.0, 150.0],
        );
        // straight on first (into the threat), then the south and north ways as starts
        let starts = [straight.clone(), start(-2_500.0), start(3_300.0)];
        let sense_of = |plan: &HorizonPlan| {
            assert!(plan.feasible);
            side::pass_sense(&threat, 0.0, side::SIDE_STEP_S, &side::flown(&plan.segments, 0.0))
        };
        let free = solve(spec(Vec::new()), &starts, straight.clone(), &SolverSettings::default());
        assert_eq!(sense_of(&free), Some(1.0), "setup: south of the threat is the shorter way");
        let kept = solve(spec(vec![KeepSide { mover: 0, sense: -1.0 }]), &starts, straight, &SolverSettings::default());
        assert_eq!(sense_of(&kept), Some(-1.0));
        // and it is the longer way (length flown plus the distance left to the circle): the
        // rule, not the objective, chose it
        let way = |plan: &HorizonPlan| {
            let flown: f64 = plan.segments.iter().map(|sg| sg.curve.arc_length()).sum();
            flown + plan.segments.last().map_or(0.0, |sg| sg.curve.p2.distance(goal.center_m))
        };
        assert!(way(&kept) > way(&free) + 10.0, "kept {:.0} m, free {:.0} m", way(&kept), way(&free));
    }
}
