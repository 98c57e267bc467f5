//! Generic nonlinear programming: the solver knows nothing about UAVs.
//!
//! A problem is a decision vector with box bounds, a smooth objective with its gradient, and
//! inequality constraints `c(x) ≤ 0` with their Jacobian (paper eqs. 10–12; equalities are
//! eliminated by construction upstream). [`solve`] runs SQP (SLSQP, the method behind the
//! paper's fmincon runs) and reports the outcome; running out of iterations is an outcome,
//! not an error.

pub mod slsqp;

pub use self::slsqp::{solve, solve_until};

/// A smooth nonlinear program `min f(x)` s.t. `c(x) ≤ 0`, `lo ≤ x ≤ hi`.
pub trait NlpProblem {
    /// Number of decision variables.
    fn dimension(&self) -> usize;

    /// Number of inequality constraints.
    fn constraint_count(&self) -> usize;

    /// Box bounds `(lo, hi)` of each variable.
    fn bounds(&self) -> Vec<(f64, f64)>;

    /// Objective at `x`; fills `gradient` (length `dimension()`) when given.
    fn objective(&self, x: &[f64], gradient: Option<&mut [f64]>) -> f64;

    /// Constraint values at `x` into `values` (length `constraint_count()`), and when given,
    /// the Jacobian row-major into `jacobian` (`constraint_count() × dimension()`).
    fn constraints(&self, x: &[f64], values: &mut [f64], jacobian: Option<&mut [f64]>);

    /// Value up to which constraint `row` counts as met ([`slsqp::FEASIBILITY_TOL`] unless a
    /// problem says otherwise). A row whose tolerance is looser is also served to the solver
    /// as exactly met within it, so that its stopping tests apply there.
    fn row_tolerance(&self, _row: usize) -> f64 {
        slsqp::FEASIBILITY_TOL
    }
}

/// Stopping rules for one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Most objective evaluations.
    pub max_evaluations: usize,
    /// Relative change of the objective below which the solve stops.
    pub ftol_rel: f64,
    /// Absolute change of every variable below which the solve stops.
    pub xtol_abs: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self { max_evaluations: 200, ftol_rel: 1e-7, xtol_abs: 1e-6 }
    }
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SolveStatus {
    /// A stopping tolerance was met.
    Converged,
    /// The evaluation budget ran out; the last iterate is returned.
    MaxEvaluations,
    /// Rounding limited progress; the last iterate is returned.
    RoundoffLimited,
    /// The solver failed (e.g. singular subproblem); the last iterate is returned.
    Failed,
}

/// Result of one solve.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveOutcome {
    /// Final iterate.
    pub x: Vec<f64>,
    /// Objective at `x`.
    pub objective: f64,
    /// How the solve ended.
    pub status: SolveStatus,
    /// Objective evaluations used.
    pub evaluations: usize,
    /// Largest constraint value at `x`, less the looseness of its row's tolerance over
    /// [`slsqp::FEASIBILITY_TOL`] ([`NlpProblem::row_tolerance`]): at most
    /// [`slsqp::FEASIBILITY_TOL`] when every row is met within its tolerance, and the largest
    /// value itself when every row has the common tolerance.
    pub max_violation: f64,
}

/// `x` clamped into `bounds`, variable by variable: the point a solve from `x` starts at.
#[must_use]
pub fn clamp_into(x: &[f64], bounds: &[(f64, f64)]) -> Vec<f64> {
    x.iter().zip(bounds).map(|(v, (lo, hi))| v.clamp(*lo, *hi)).collect()
}

/// Largest constraint value of `problem` at `x` (`-∞` without constraints).
#[must_use]
pub fn max_violation(problem: &impl NlpProblem, x: &[f64]) -> f64 {
    let m = problem.constraint_count();
    if m == 0 {
        return f64::NEG_INFINITY;
    }
    let mut values = vec![0.0; m];
    problem.constraints(x, &mut values, None);
    values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// min (x−2)² + (y−1)² s.t. x + y ≤ 2, x² ≤ y (feasible optimum (1, 1)).
    struct Toy;
    impl NlpProblem for Toy {
        fn dimension(&self) -> usize {
            2
        }
        fn constraint_count(&self) -> usize {
            2
        }
        fn bounds(&self) -> Vec<(f64, f64)> {
            vec![(-10.0, 10.0); 2]
        }
        fn objective(&self, x: &[f64], g: Option<&mut [f64]>) -> f64 {
            if let Some(g) = g {
                g[0] = 2.0 * (x[0] - 2.0);
                g[1] = 2.0 * (x[1] - 1.0);
            }
            (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)
        }
        fn constraints(&self, x: &[f64], c: &mut [f64], j: Option<&mut [f64]>) {
            c[0] = x[0] + x[1] - 2.0;
            c[1] = x[0] * x[0] - x[1];
            if let Some(j) = j {
                j.copy_from_slice(&[1.0, 1.0, 2.0 * x[0], -1.0]);
            }
        }
    }

    /// [`Toy`] with its first row met within 1e-3.
    struct LooseToy;
    impl NlpProblem for LooseToy {
        fn dimension(&self) -> usize {
            Toy.dimension()
        }
        fn constraint_count(&self) -> usize {
            Toy.constraint_count()
        }
        fn bounds(&self) -> Vec<(f64, f64)> {
            Toy.bounds()
        }
        fn objective(&self, x: &[f64], g: Option<&mut [f64]>) -> f64 {
            Toy.objective(x, g)
        }
        fn constraints(&self, x: &[f64], c: &mut [f64], j: Option<&mut [f64]>) {
            Toy.constraints(x, c, j);
        }
        fn row_tolerance(&self, row: usize) -> f64 {
            if row == 0 { 1e-3 } else { slsqp::FEASIBILITY_TOL }
        }
    }

    #[test]
    fn a_point_within_a_rows_own_tolerance_counts_as_feasible() {
        // (0.9997, 1.0006) breaks x + y ≤ 2 by 3e-4 and meets x² ≤ y; a budget of one
        // evaluation keeps it as the answer
        let settings = SolverSettings { max_evaluations: 1, ..SolverSettings::default() };
        let start = [0.9997, 1.0006];
        let loose = solve(&LooseToy, &start, &settings);
        assert!(loose.max_violation <= slsqp::FEASIBILITY_TOL, "{}", loose.max_violation);
        // at the common tolerance the same point is infeasible by its value
        let strict = solve(&Toy, &start, &settings);
        assert!((strict.max_violation - 3e-4).abs() < 1e-12, "{}", strict.max_violation);
        // and solved in full, the loose problem ends within the row's tolerance of the optimum
        let out = solve(&LooseToy, &[0.0, 0.0], &SolverSettings::default());
        assert!(out.x[0] + out.x[1] - 2.0 <= 1e-3 && out.x[0] * out.x[0] - out.x[1] <= slsqp::FEASIBILITY_TOL);
        assert_relative_eq!(out.x[0], 1.0, epsilon = 1e-3);
    }

    #[test]
    fn solves_a_small_constrained_problem() {
        let out = solve(&Toy, &[0.0, 0.0], &SolverSettings::default());
        // SLSQP often ends a converged run on a failed line search ("roundoff limited").
        assert!(matches!(out.status, SolveStatus::Converged | SolveStatus::RoundoffLimited));
        assert_relative_eq!(out.x[0], 1.0, epsilon = 1e-5);
        assert_relative_eq!(out.x[1], 1.0, epsilon = 1e-5);
        assert!(out.max_violation <= 1e-8);
        assert!(out.evaluations > 0);
    }
}
