//! Solving one horizon: several starts, the best feasible result, a safe fallback.

use crate::geometry::TimedBezier;
use crate::objective::{HorizonProblem, HorizonSpec};
use crate::sim::HorizonPlan;
use crate::solver::slsqp::FEASIBILITY_TOL;
use crate::solver::{self, NlpProblem, SolverSettings};

/// Slack below the clearance the best flyable plan leaves, when no plan meets them all, m.
const RESTORE_SLACK_M: f64 = 20.0;

/// Result of one candidate start.
#[derive(Debug, Clone)]
struct Candidate {
    x: Vec<f64>,
    objective: f64,
    vehicle_violation: f64,
    clearance_violation: f64,
}

impl Candidate {
    fn vehicle_ok(&self) -> bool {
        self.vehicle_violation <= FEASIBILITY_TOL
    }

    /// Ordering: vehicle-feasible first, then clearance-feasible, then lower clearance
    /// violation, then lower objective.
    fn better_than(&self, other: &Candidate) -> bool {
        let key = |c: &Candidate| {
            let clear_ok = c.clearance_violation <= FEASIBILITY_TOL;
            (c.vehicle_ok(), clear_ok)
        };
        let (a, b) = (key(self), key(other));
        if a != b {
            return a > b;
        }
        if !a.1 && (self.clearance_violation - other.clearance_violation).abs() > 1e-6 {
            return self.clearance_violation < other.clearance_violation;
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
    let problem = HorizonProblem::new(spec);
    let mut evaluations = 0;
    let mut best: Option<Candidate> = None;
    let consider = |best: &mut Option<Candidate>, x: Vec<f64>, objective: f64| -> bool {
        let (vehicle_violation, clearance_violation) = problem.violations(&x);
        let c = Candidate { x, objective, vehicle_violation, clearance_violation };
        let take = best.as_ref().is_none_or(|b| c.better_than(b));
        if take {
            *best = Some(c);
        }
        take
    };
    let feasible =
        |b: &Option<Candidate>| b.as_ref().is_some_and(|b| b.vehicle_ok() && b.clearance_violation <= FEASIBILITY_TOL);
    // Starts are tried in order until one solves to a point meeting every constraint.
    for start in starts {
        let out = solver::solve(&problem, start, settings);
        evaluations += out.evaluations;
        consider(&mut best, out.x, out.objective);
        if feasible(&best) {
            break;
        }
    }
    // When no solve meets every constraint (a threat manoeuvred onto the UAV), the starts
    // themselves compete too: SQP from a flyable start can end at a point that breaks the
    // vehicle limits in trading them against clearances that cannot all be met.
    let bounds = problem.bounds();
    if !feasible(&best) {
        for start in starts {
            let x: Vec<f64> = start.iter().zip(&bounds).map(|(v, (lo, hi))| v.clamp(*lo, *hi)).collect();
            let f = problem.objective(&x, None);
            consider(&mut best, x, f);
        }
    }
    let mut used_fallback = false;
    if best.as_ref().is_none_or(|b| !b.vehicle_ok() || b.clearance_violation > FEASIBILITY_TOL) {
        let fb: Vec<f64> = fallback.iter().zip(&bounds).map(|(v, (lo, hi))| v.clamp(*lo, *hi)).collect();
        let f = problem.objective(&fb, None);
        used_fallback = consider(&mut best, fb, f);
    }
    // Clearances that no start can meet (a threat manoeuvred onto the UAV): keep at least the
    // clearance the best flyable plan leaves, less a slack, and optimise within that, so the
    // plan is a way out chosen by the objective rather than whatever an infeasible solve
    // stopped at.
    if let Some(b) = best.as_ref().filter(|b| b.vehicle_ok() && b.clearance_violation > FEASIBILITY_TOL) {
        let left = problem.clearance_left_m(&b.x);
        let mut relaxed = problem.spec().clone();
        for (mv, l) in relaxed.movers.iter_mut().zip(left) {
            if l < 0.0 {
                mv.clearance_m = (mv.clearance_m + l - RESTORE_SLACK_M).max(0.0);
            }
        }
        let restored = HorizonProblem::new(relaxed);
        let out = solver::solve(&restored, &b.x, settings);
        evaluations += out.evaluations;
        let (veh, clr) = restored.violations(&out.x);
        if veh <= FEASIBILITY_TOL && clr <= FEASIBILITY_TOL {
            let (vehicle_violation, clearance_violation) = problem.violations(&out.x);
            best = Some(Candidate { x: out.x, objective: out.objective, vehicle_violation, clearance_violation });
        }
    }
    let Some(best) = best else {
        return HorizonPlan { segments: Vec::new(), evaluations, feasible: false, fallback: true };
    };
    let segments: Vec<TimedBezier> = problem.segments(&best.x).iter().map(|s| s.timed()).collect();
    HorizonPlan {
        segments,
        evaluations,
        feasible: best.vehicle_ok() && best.clearance_violation <= FEASIBILITY_TOL,
        fallback: used_fallback,
    }
}
