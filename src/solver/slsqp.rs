//! The only file that names the `slsqp` crate.
//!
//! Two properties of `slsqp` 1.0 shape this adapter:
//!
//! - It hands each constraint's callback data to a trampoline instantiated with the
//!   *objective's* closure type, while it stores the constraint as `&dyn Func`. The two agree
//!   only when the objective is passed as `&dyn Func` too, so every function, objective
//!   included, goes in as `&dyn Func<()>`.
//! - It returns the best point that satisfies the constraints with zero tolerance, which after
//!   convergence onto an active constraint is often the start point. The adapter therefore
//!   watches every evaluated point itself and returns the best one within
//!   [`FEASIBILITY_TOL`] (or a row's own tolerance, [`super::NlpProblem::row_tolerance`]).
//!
//! `slsqp::minimize` also asks for each constraint through its own callback; planner problems
//! compute all constraints and their Jacobian in one pass, so the adapter evaluates them once
//! per point and serves every callback from that cache.
//!
//! At line-search points SLSQP asks for values alone, and when it accepts one it asks again,
//! at the same point, for the gradients. The adapter therefore computes the gradients with
//! every value and keeps them: the second request costs nothing. On the planner's problems a
//! gradient costs a fraction of a value, about a fifth of all requests are such repeats, and
//! a whole plan takes about 5 % less time, with the same iterates.
//!
//! `slsqp` 1.0 has no way to stop a solve from outside (its time limit and forced stop are
//! not wired). [`solve_until`] therefore makes a solve past its deadline end by itself:
//! from then on every value served is the largest finite objective with the last real
//! derivatives, at no cost, so that every line search fails and the solve returns within a
//! few of its evaluations; the points served so are never taken as the result.

use super::{NlpProblem, SolveOutcome, SolveStatus, SolverSettings};
use std::cell::{Cell, RefCell};

/// Constraint value (constraints are scaled to order one) up to which a point counts as
/// feasible.
pub const FEASIBILITY_TOL: f64 = 1e-7;
/// Constraint value up to which a row is served to `slsqp` as exactly met (0), a hundredth
/// of [`FEASIBILITY_TOL`]: micrometres in the planner's keep-out rows. `slsqp` applies its
/// stopping tolerances only at a point that meets every constraint with zero tolerance, so a
/// solve that has converged onto an active row, its iterates a rounding error either side of
/// it, never stops there and runs to its budget with the same objective to eight digits
/// (three of the seven `static-1` horizons that ran to their budget did). The subproblem
/// sees the row active at 0 instead of within 1e-9 of it: the same step but for rounding.
const MET_WITHIN: f64 = 1e-9;
const _: () = assert!(MET_WITHIN < FEASIBILITY_TOL, "a row served as met is feasible");
/// A constraint value as `slsqp` is given it: met within rounding reads as met
/// ([`MET_WITHIN`]), and so does a value within a row's own tolerance where that is looser
/// than [`FEASIBILITY_TOL`].
fn served(value: f64, tolerance: f64) -> f64 {
    let met = if tolerance > FEASIBILITY_TOL { tolerance } else { MET_WITHIN };
    if value > 0.0 && value <= met { 0.0 } else { value }
}
/// Evaluations between two reads of the clock against a solve's deadline.
const CLOCK_EVERY: usize = 8;

/// A constraint callback as `slsqp` takes it.
type ConstraintFn<'a> = Box<dyn Fn(&[f64], Option<&mut [f64]>, &mut ()) -> f64 + 'a>;

/// Values and derivatives (row-major, one row per value) last computed, at `x`.
struct Cache {
    x: Vec<f64>,
    values: Vec<f64>,
    derivatives: Vec<f64>,
}

impl Cache {
    /// Cache of `m` values of `n` variables; it holds no point yet (`x` is NaN, which
    /// equals no point).
    fn new(n: usize, m: usize) -> Self {
        Self { x: vec![f64::NAN; n], values: vec![0.0; m], derivatives: vec![0.0; m * n] }
    }

    /// Computes values and derivatives at `x` with `eval` unless they are held already;
    /// whether they were computed now.
    fn refresh(&mut self, x: &[f64], eval: impl FnOnce(&mut [f64], &mut [f64])) -> bool {
        if self.x == x {
            return false;
        }
        eval(&mut self.values, &mut self.derivatives);
        self.x.copy_from_slice(x);
        true
    }
}

/// Best point seen so far: feasible points beat infeasible ones, then lower objective (or
/// lower violation among infeasible points) wins.
struct Tracker {
    last_x: Vec<f64>,
    last_f: f64,
    best_x: Vec<f64>,
    best_f: f64,
    best_violation: f64,
}

impl Tracker {
    fn offer(&mut self, x: &[f64], f: f64, violation: f64) {
        let feasible = violation <= FEASIBILITY_TOL;
        let best_feasible = self.best_violation <= FEASIBILITY_TOL;
        let better = match (feasible, best_feasible) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => f < self.best_f,
            (false, false) => violation < self.best_violation,
        };
        if better && f.is_finite() {
            self.best_x.copy_from_slice(x);
            self.best_f = f;
            self.best_violation = violation;
        }
    }
}

/// Minimises `problem` from `x0` with SLSQP.
///
/// `x0` is clamped into the bounds first. The result is the best point evaluated: feasible
/// (every constraint within its row's tolerance, [`FEASIBILITY_TOL`] unless the problem
/// gives another, [`NlpProblem::row_tolerance`]) with the lowest objective if any was, else
/// the least infeasible one.
///
/// # Panics
/// If `x0.len() != problem.dimension()` (a programming error).
#[must_use]
pub fn solve(problem: &impl NlpProblem, x0: &[f64], settings: &SolverSettings) -> SolveOutcome {
    solve_until(problem, x0, settings, None)
}

/// As [`solve`], ending soon after `deadline` passes (see the module documentation): the
/// result is then the best point evaluated before it.
///
/// # Panics
/// As [`solve`].
#[must_use]
pub fn solve_until(
    problem: &impl NlpProblem,
    x0: &[f64],
    settings: &SolverSettings,
    deadline: Option<std::time::Instant>,
) -> SolveOutcome {
    let n = problem.dimension();
    let m = problem.constraint_count();
    assert_eq!(x0.len(), n, "initial point has the wrong dimension");
    let bounds = problem.bounds();
    assert_eq!(bounds.len(), n, "bounds have the wrong dimension");
    let x_start = super::clamp_into(x0, &bounds);

    let f_start = problem.objective(&x_start, None);
    let tolerances: Vec<f64> = (0..m).map(|k| problem.row_tolerance(k)).collect();
    // how far a point is from meeting every row within its tolerance, as a value comparable
    // with FEASIBILITY_TOL (a row at the common tolerance counts as it is)
    let excess = |values: &[f64]| -> f64 {
        let over = |(v, t): (&f64, &f64)| if *t == FEASIBILITY_TOL { *v } else { v - t + FEASIBILITY_TOL };
        values.iter().zip(&tolerances).map(over).fold(f64::NEG_INFINITY, f64::max)
    };
    let start_values = {
        let mut v = vec![0.0; m];
        problem.constraints(&x_start, &mut v, None);
        v
    };
    let tracker = RefCell::new(Tracker {
        last_x: vec![f64::NAN; n],
        last_f: f64::NAN,
        best_x: x_start.clone(),
        best_f: f_start,
        best_violation: excess(&start_values).max(0.0),
    });
    if m == 0 {
        tracker.borrow_mut().best_violation = 0.0;
    }

    let evaluations = Cell::new(0usize);
    // past the deadline: every value served is the largest finite objective, at no cost
    let expired = Cell::new(false);
    // the clock is read every few evaluations: a deadline is a share of a planning budget of
    // seconds, an evaluation some tens of microseconds, and each read took 1.5 % of a 3-D plan
    let past = || {
        expired.get() || {
            let now_past =
                evaluations.get() % CLOCK_EVERY == 1 && deadline.is_some_and(|d| std::time::Instant::now() >= d);
            expired.set(now_past);
            now_past
        }
    };
    let objective_cache = RefCell::new(Cache::new(n, 1));
    let objective = |x: &[f64], g: Option<&mut [f64]>, _: &mut ()| {
        evaluations.set(evaluations.get() + 1);
        if past() {
            if let Some(g) = g {
                g.copy_from_slice(&objective_cache.borrow().derivatives);
            }
            return f64::MAX.sqrt();
        }
        let mut c = objective_cache.borrow_mut();
        c.refresh(x, |value, gradient| value[0] = problem.objective(x, Some(gradient)));
        if let Some(g) = g {
            g.copy_from_slice(&c.derivatives);
        }
        let f = c.values[0];
        drop(c);
        let mut t = tracker.borrow_mut();
        if m == 0 {
            t.offer(x, f, 0.0);
        } else {
            t.last_x.copy_from_slice(x);
            t.last_f = f;
        }
        if f.is_finite() { f } else { f64::MAX.sqrt() }
    };

    let cache = RefCell::new(Cache::new(n, m));
    let serve = |k: usize, x: &[f64], g: Option<&mut [f64]>| -> f64 {
        let mut c = cache.borrow_mut();
        if expired.get() {
            // the last real values: the point is not one to keep
            if let Some(g) = g {
                g.copy_from_slice(&c.derivatives[k * n..(k + 1) * n]);
            }
            return c.values[k];
        }
        if c.refresh(x, |values, jacobian| problem.constraints(x, values, Some(jacobian))) {
            let mut t = tracker.borrow_mut();
            if t.last_x == x {
                let violation = excess(&c.values).max(0.0);
                let f = t.last_f;
                t.offer(x, f, violation);
            }
        }
        if let Some(g) = g {
            g.copy_from_slice(&c.derivatives[k * n..(k + 1) * n]);
        }
        served(c.values[k], tolerances[k])
    };
    let closures: Vec<ConstraintFn<'_>> = (0..m)
        .map(|k| Box::new(move |x: &[f64], g: Option<&mut [f64]>, _: &mut ()| serve(k, x, g)) as Box<_>)
        .collect();
    let cons: Vec<&dyn slsqp::Func<()>> = closures.iter().map(|c| c as &dyn slsqp::Func<()>).collect();
    let objective: &dyn slsqp::Func<()> = &objective;

    let tols = slsqp::StopTols {
        ftol_rel: settings.ftol_rel,
        xtol_abs: vec![settings.xtol_abs; n],
        ..slsqp::StopTols::default()
    };
    let result = slsqp::minimize(objective, &x_start, &bounds, &cons, (), settings.max_evaluations, Some(tols));
    let status = match result {
        Ok((slsqp::SuccessStatus::MaxEvalReached | slsqp::SuccessStatus::MaxTimeReached, _, _)) => {
            SolveStatus::MaxEvaluations
        }
        Ok(_) => SolveStatus::Converged,
        Err((slsqp::FailStatus::RoundoffLimited, _, _)) => SolveStatus::RoundoffLimited,
        Err(_) => SolveStatus::Failed,
    };
    drop(closures);
    let t = tracker.into_inner();
    SolveOutcome {
        max_violation: if m == 0 { f64::NEG_INFINITY } else { t.best_violation },
        x: t.best_x,
        objective: t.best_f,
        status,
        evaluations: evaluations.get(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_is_served_as_met_only_within_rounding_of_zero() {
        assert_eq!(served(5e-13, FEASIBILITY_TOL), 0.0);
        assert_eq!(served(MET_WITHIN, FEASIBILITY_TOL), 0.0);
        // a row with a looser tolerance of its own is met within it
        assert_eq!(served(5e-6, 1e-5), 0.0);
        assert_eq!(served(2e-5, 1e-5), 2e-5);
        // met rows, and rows violated by more than rounding, go to the solver as they are
        for v in [-1.0, -1e-12, 0.0, 2.0 * MET_WITHIN, FEASIBILITY_TOL, 1e-3] {
            assert_eq!(served(v, FEASIBILITY_TOL), v);
        }
    }
}
