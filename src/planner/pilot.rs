//! The contract between a planner and the closed loop that flies it: the loop hands a
//! [`Pilot`] the present state and the threats in sensing range, and flies the
//! [`HorizonPlan`] it returns until the next replanning.

use crate::geometry::TimedBezier;
use crate::threat::MovingState;
use crate::vehicle::VehicleState;

/// A planner as the closed loop drives it.
pub trait Pilot {
    /// Plans a horizon from `state` at `t_s`. `known` are the moving threats in sensing range;
    /// `previous` is the rest of the last plan from `t_s` on (empty at the start).
    fn plan(&mut self, state: VehicleState, t_s: f64, known: &[MovingState], previous: &[TimedBezier]) -> HorizonPlan;
}

/// One planned horizon.
#[derive(Debug, Clone, PartialEq)]
pub struct HorizonPlan {
    /// The planned C1 chain, starting at the state it was planned from.
    pub segments: Vec<TimedBezier>,
    /// Objective evaluations spent.
    pub evaluations: usize,
    /// Solves that ran to their evaluation budget without converging (a horizon solved from
    /// several starts may have more than one).
    pub solves_at_budget: usize,
    /// Whether the plan meets every constraint of its program.
    pub feasible: bool,
    /// Whether it is a fallback (no solve succeeded).
    pub fallback: bool,
    /// Replan when this time is reached, s; `None`: at the end of the first segment (the
    /// paper's receding horizon).
    pub replan_after_s: Option<f64>,
}

impl HorizonPlan {
    /// When the loop replans if nothing else triggers it, s.
    #[must_use]
    pub fn replan_time_s(&self) -> Option<f64> {
        self.replan_after_s.or_else(|| self.segments.first().map(TimedBezier::t1_s))
    }
}
