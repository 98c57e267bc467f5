//! Solving one horizon: several starts, the best feasible result, a safe fallback.

use crate::geometry::TimedBezier;
use crate::objective::{HorizonProblem, HorizonSpec, Violations};
use crate::sim::HorizonPlan;
use crate::solver::slsqp::FEASIBILITY_TOL;
use crate::solver::{self, NlpProblem, SolverSettings};

/// Most extra solves from starts that beat the first solution as they are.
const EXTRA_SOLVES: usize = 2;

/// Violation of the static keep-out rows (in horizon length scales, a few kilometres) up to
/// which a plan counts as clear of them: a few centimetres against their clearance of tens
/// of metres. SQP circling an active keep-out row within rounding seldom gets it below the
/// solver's exact tolerance, and holding it to that only sends the horizon on to further
/// starts, each run to its whole budget, for no gain.
const KEEP_OUT_TOL: f64 = 1e-5;

/// Slack below the clearance the best flyable plan leaves, when no plan meets them all, m.
const RESTORE_SLACK_M: f64 = 20.0;

/// Result of one candidate start.
#[derive(Debug, Clone)]
struct Candidate {
    x: Vec<f64>,
    objective: f64,
    violations: Violations,
}

impl Candidate {
    fn vehicle_ok(&self) -> bool {
        self.violations.vehicle <= FEASIBILITY_TOL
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

    /// Ordering: within the vehicle limits first; then clear of moving threats (a collision is
    /// worse than entering a static threat, which only costs exposure); then clear of the
    /// static threats to evade; among plans that miss a clearance, the smaller shortfall;
    /// then the lower objective.
    fn better_than(&self, other: &Candidate) -> bool {
        let key = |c: &Candidate| (c.vehicle_ok(), c.clearance_ok(), c.keep_out_ok());
        let (a, b) = (key(self), key(other));
        if a != b {
            return a > b;
        }
        // neither can be flown: the one closer to flyable
        if !a.0 && (self.violations.vehicle - other.violations.vehicle).abs() > 1e-9 {
            return self.violations.vehicle < other.violations.vehicle;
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
    let problem = HorizonProblem::new(spec);
    let mut evaluations = 0;
    let mut best: Option<Candidate> = None;
    let consider = |best: &mut Option<Candidate>, x: Vec<f64>, objective: f64| -> bool {
        let c = Candidate { violations: problem.violations(&x), x, objective };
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
        let out = solver::solve(&problem, start, settings);
        evaluations += out.evaluations;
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
                let f = problem.objective(x, None);
                let v = problem.violations(x);
                let ok = v.vehicle <= FEASIBILITY_TOL && v.clearance <= FEASIBILITY_TOL && v.keep_out <= KEEP_OUT_TOL;
                (ok && f < bar).then_some((f, k))
            })
            .collect();
        promising.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, k) in promising.iter().take(EXTRA_SOLVES) {
            let out = solver::solve(&problem, &starts[k], settings);
            evaluations += out.evaluations;
            consider(&mut best, out.x, out.objective);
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
    if !feasible(&best) {
        let fb: Vec<f64> = fallback.iter().zip(&bounds).map(|(v, (lo, hi))| v.clamp(*lo, *hi)).collect();
        let f = problem.objective(&fb, None);
        used_fallback = consider(&mut best, fb, f);
    }
    // Clearances that no start can meet (a threat manoeuvred onto the UAV, or into a narrow
    // gap it is flying through): keep at least the clearance the best flyable plan leaves,
    // less a slack, let static threats cost exposure instead of being evaded, and optimise
    // within that, so the plan is a way out chosen by the objective rather than whatever an
    // infeasible solve stopped at.
    if let Some(b) = best.as_ref().filter(|b| b.vehicle_ok() && !b.clearance_ok()) {
        let left = problem.clearance_left_m(&b.x);
        let mut relaxed = problem.spec().clone();
        relaxed.keep_out.clear();
        for (mv, l) in relaxed.movers.iter_mut().zip(left) {
            if l < 0.0 {
                mv.clearance_m = (mv.clearance_m + l - RESTORE_SLACK_M).max(0.0);
            }
        }
        let restored = HorizonProblem::new(relaxed);
        let out = solver::solve(&restored, &b.x, settings);
        evaluations += out.evaluations;
        let v = restored.violations(&out.x);
        if v.vehicle <= FEASIBILITY_TOL && v.clearance <= FEASIBILITY_TOL {
            best = Some(Candidate { violations: problem.violations(&out.x), x: out.x, objective: out.objective });
        }
    }
    let Some(best) = best else {
        return HorizonPlan {
            segments: Vec::new(),
            evaluations,
            feasible: false,
            fallback: true,
            replan_after_s: None,
        };
    };
    let segments: Vec<TimedBezier> = problem.segments(&best.x).iter().map(|s| s.timed()).collect();
    HorizonPlan { segments, evaluations, feasible: best.feasible(), fallback: used_fallback, replan_after_s: None }
}
