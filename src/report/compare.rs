//! Comparing the methods on a scenario: the table `uavplan compare` prints and the file its
//! `--json` writes.
//!
//! Every method's result is a full [`PlanResult`] with the same fields, so the table reads the
//! same metrics for each: whether it reached the arrival circle, length `L`, exposure `E`,
//! deepest penetration, `C = L + λ·E`, flight time and planning (wall) time, and in scenes
//! with moving threats the number each method ran into. A method that
//! does not reach the arrival circle reports the path to where it stopped; its `L` and `C`
//! are those of that path, and the table prints its reason under the rows.

use crate::report::result::PlanResult;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Version of the comparison file format.
pub const COMPARE_FORMAT_VERSION: u32 = 1;

/// The results of every method on one scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    /// Scenario name.
    pub scenario: String,
    /// One result per method, in the order run.
    pub results: Vec<PlanResult>,
}

/// The file written by `uavplan compare --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareFile {
    /// Format version.
    pub format_version: u32,
    /// One comparison per scenario, in the order given.
    pub comparisons: Vec<Comparison>,
}

/// The comparison table of one scenario, with the reasons of the methods that did not reach
/// the arrival circle.
#[must_use]
pub fn table(c: &Comparison) -> String {
    table_checked(c, &[])
}

/// As [`table`], where `failed[k]` says why result `k` fails the tool's own check of it
/// (`None`: it passes; missing: not checked): such a row reads `FAILED` rather than whether
/// it reached the arrival circle, and the reason follows the rows.
#[must_use]
pub fn table_checked(c: &Comparison, failed: &[Option<String>]) -> String {
    let failure = |k: usize| failed.get(k).and_then(Option::as_deref);
    let mut s = String::new();
    let weight = c.results.first().map_or(10.0, |r| r.metrics.exposure_weight);
    let _ = writeln!(s, "{}", c.scenario);
    let cost_head = format!("C = L+{weight}E");
    // scenes with moving threats also show how many each method ran into
    let movers = c.results.iter().any(|r| r.metrics.min_separation_km.is_some());
    let _ = write!(
        s,
        "  {:<12} {:>7} {:>9} {:>9} {:>11} {:>12} {:>11} {:>14}",
        "method", "reached", "L (km)", "E (km)", "depth (km)", cost_head, "flight (s)", "planning (ms)"
    );
    let _ = writeln!(s, "{}", if movers { format!(" {:>10}", "collisions") } else { String::new() });
    for (k, r) in c.results.iter().enumerate() {
        let m = &r.metrics;
        let _ = write!(
            s,
            "  {:<12} {:>7} {:>9.2} {:>9.2} {:>11.2} {:>12.2} {:>11.0} {:>14.1}",
            r.method,
            match (failure(k), r.reached_goal) {
                (Some(_), _) => "FAILED",
                (None, true) => "yes",
                (None, false) => "NO",
            },
            m.length_km,
            m.exposure_km,
            m.max_depth,
            m.cost,
            m.flight_time_s,
            r.planning_time_ms
        );
        let _ = writeln!(s, "{}", if movers { format!(" {:>10}", m.collisions) } else { String::new() });
    }
    for r in c.results.iter().filter(|r| !r.reached_goal) {
        let _ = writeln!(s, "  {}: {}", r.method, r.reason.as_deref().unwrap_or("did not reach the arrival circle"));
    }
    for (k, r) in c.results.iter().enumerate() {
        if let Some(why) = failure(k) {
            let _ = writeln!(s, "  {}: FAILED the tool's own check of its result: {why}", r.method);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission;
    use crate::planner::Method;
    use crate::report::result::ResultOptions;
    use crate::scenario;
    use crate::sim::PlanOptions;

    #[test]
    fn table_has_a_row_per_method_and_the_reasons_of_those_that_stop() {
        let s = scenario::resolve("static-2").expect("preset");
        let results = [Method::CrossGaps, Method::Detour]
            .iter()
            .map(|m| {
                let plan = mission::plan(&s, *m, &PlanOptions::default());
                PlanResult::new(&s, &plan, None, crate::threat::MotionKind::ConstantVelocity, &ResultOptions::default())
            })
            .collect();
        let t = table(&Comparison { scenario: s.name.clone(), results });
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines[0], "static-2");
        assert!(lines[1].contains("reached") && lines[1].contains("C = L+10E") && !lines[1].contains("collisions"));
        assert!(lines[2].trim_start().starts_with("cross-gaps") && lines[2].contains(" NO "));
        assert!(lines[3].trim_start().starts_with("detour"));
        assert!(lines[4].starts_with("  cross-gaps: no threat-free way"), "{}", lines[4]);
        assert!(lines[5].starts_with("  detour: no way around"), "{}", lines[5]);
    }
}
