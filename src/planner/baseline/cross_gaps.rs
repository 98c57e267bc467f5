//! Cross Gaps: the shortest path that never enters a threat, threading the gaps between
//! threats.
//!
//! Every threat is an obstacle on its own (its convex pieces inflated by the clearance), so a
//! gap between two threats is open when it is wider than twice the clearance. When no such
//! way reaches the arrival circle (it is covered, or threats wall it off), the path ends at
//! the closest safe approach and the result says why.

use super::visibility::Scene;
use super::{
    BaselinePath, Setup, clearance_m, id_list, inflated_pieces, obstacles_covering_goal, threats_covering_goal,
};
use crate::scenario::Scenario;
use crate::threat::ThreatField;
use crate::units::m_to_km;

/// Plans `scenario` by Cross Gaps.
#[must_use]
pub fn plan(scenario: &Scenario) -> BaselinePath {
    plan_until(scenario, None)
}

/// As [`plan`], within a wall-time `deadline`: a search that does not finish in time flies
/// nothing, with `reached_goal` false and the reason.
#[must_use]
pub fn plan_until(scenario: &Scenario, deadline: Option<std::time::Instant>) -> BaselinePath {
    let field = scenario.column_field();
    let (clearance, _) = clearance_m(scenario);
    let why = |scene: &Scene<'_>, field: &ThreatField| -> String {
        let lead = "no threat-free way reaches the arrival circle";
        if let Some(ids) = threats_covering_goal(scenario, field) {
            format!("{lead}: it is covered by threats {}", id_list(&ids))
        } else if let Some(ids) = obstacles_covering_goal(scenario, scene) {
            format!(
                "{lead}: every free point of it lies within the clearance of {:.2} km of threats {}",
                m_to_km(clearance),
                id_list(&ids)
            )
        } else {
            format!("{lead}: threats wall it off (no gap at least {:.2} km wide leads to it)", m_to_km(2.0 * clearance))
        }
    };
    let clock = super::visibility::Clock::until(deadline);
    let obstacles = inflated_pieces(&field, clearance, &clock);
    super::plan(scenario, Setup { name: "cross-gaps", obstacles, why_unreachable: &why }, clock)
}
