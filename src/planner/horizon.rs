//! Solving one horizon: several starts, the best feasible result, a safe fallback.

use crate::geometry::TimedBezier;
use crate::objective::{HorizonProblem, HorizonSpec, ViolationGroups};
use crate::sim::HorizonPlan;
use crate::solver::slsqp::FEASIBILITY_TOL;
use crate::solver::{self, NlpProblem, SolverSettings};

/// Result of one candidate start.
#[derive(Debug, Clone)]
struct Candidate {
    x: Vec<f64>,
    objective: f64,
    /// Speed, acceleration and bank limits: a plan that breaks them cannot be flown.
    vehicle_violation: f64,
    /// The fence.
    fence_violation: f64,
    /// Static keep-out and moving-threat clearances.
    clearance_violation: f64,
}

impl Candidate {
    fn new(x: Vec<f64>, objective: f64, g: ViolationGroups) -> Self {
        Self {
            x,
            objective,
            vehicle_violation: g.vehicle,
            fence_violation: g.fence,
            clearance_violation: g.keep_out.max(g.movers),
        }
    }

    fn vehicle_ok(&self) -> bool {
        self.vehicle_violation <= FEASIBILITY_TOL
    }

    fn fence_ok(&self) -> bool {
        self.fence_violation <= FEASIBILITY_TOL
    }

    fn clearance_ok(&self) -> bool {
        self.clearance_violation <= FEASIBILITY_TOL
    }

    fn feasible(&self) -> bool {
        self.vehicle_ok() && self.fence_ok() && self.clearance_ok()
    }

    /// Ordering: within the vehicle's limits first (a plan outside them cannot be flown, so
    /// it must never win over one that can, such as straight flight), then inside the
    /// fence, then clear of threats, then lower clearance violation, then lower objective.
    fn better_than(&self, other: &Candidate) -> bool {
        let key = |c: &Candidate| (c.vehicle_ok(), c.fence_ok(), c.clearance_ok());
        let (a, b) = (key(self), key(other));
        if a != b {
            return a > b;
        }
        if !a.0 && (self.vehicle_violation - other.vehicle_violation).abs() > 1e-9 {
            return self.vehicle_violation < other.vehicle_violation;
        }
        if !a.1 && (self.fence_violation - other.fence_violation).abs() > 1e-9 {
            return self.fence_violation < other.fence_violation;
        }
        if !a.2 && (self.clearance_violation - other.clearance_violation).abs() > 1e-6 {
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
        let groups = problem.violation_groups(&x);
        let c = Candidate::new(x, objective, groups);
        let take = best.as_ref().is_none_or(|b| c.better_than(b));
        if take {
            *best = Some(c);
        }
        take
    };
    // Starts are tried in order until one solves to a point meeting every constraint.
    for start in starts {
        let out = solver::solve(&problem, start, settings);
        evaluations += out.evaluations;
        consider(&mut best, out.x, out.objective);
        if best.as_ref().is_some_and(Candidate::feasible) {
            break;
        }
    }
    let mut used_fallback = false;
    if best.as_ref().is_none_or(|b| !b.feasible()) {
        let bounds = problem.bounds();
        let fb: Vec<f64> = fallback.iter().zip(&bounds).map(|(v, (lo, hi))| v.clamp(*lo, *hi)).collect();
        let f = problem.objective(&fb, None);
        used_fallback = consider(&mut best, fb, f);
    }
    let Some(best) = best else {
        return HorizonPlan { segments: Vec::new(), evaluations, feasible: false, fallback: true };
    };
    let segments: Vec<TimedBezier> = problem.segments(&best.x).iter().map(|s| s.timed()).collect();
    HorizonPlan { segments, evaluations, feasible: best.feasible(), fallback: used_fallback }
}
