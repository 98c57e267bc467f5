//! Why a path enters the threats it enters.
//!
//! The answer compares the path with the best way around: the global route planned with
//! threats forbidden (infinite exposure weight). Either no such route exists (the arrival
//! circle is covered, or threats wall it off), or it exists and is longer by more than the
//! exposure the crossing costs at this weight.

use crate::planner::global::{RouteProblem, SearchFailure, plan_route_until};
use crate::scenario::Scenario;
use crate::sim::SimRecord;
use crate::sim::metrics::Metrics;
use crate::threat::ThreatField;
use crate::units::m_to_km;
use std::time::Instant;

/// Ids of the threats covering the whole rim of the arrival circle, if it is covered
/// (sampled every half degree); `None` when some point of the rim is free.
#[must_use]
pub fn goal_cover(scenario: &Scenario, field: &ThreatField) -> Option<Vec<usize>> {
    let g = scenario.goal;
    let mut ids = Vec::new();
    for k in 0..720 {
        let a = std::f64::consts::TAU * f64::from(k) / 720.0;
        let p = g.center_m + g.radius_m * crate::geometry::Vec2::new(a.cos(), a.sin());
        let mut covered = false;
        for j in 0..field.len() {
            if field.shape(j).contains(p) {
                covered = true;
                if !ids.contains(&field.id(j)) {
                    ids.push(field.id(j));
                }
            }
        }
        if !covered {
            return None;
        }
    }
    ids.sort_unstable();
    Some(ids)
}

fn id_list(ids: &[usize]) -> String {
    ids.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")
}

/// A sentence naming the loops flown (`loops`, as [`crate::sim::metrics::loop_times`]
/// finds them) and the moving threat nearest the UAV during each; `None` without loops.
///
/// The planner avoids moving threats by the least manoeuvre it can find; a loop is what is
/// left when no way past meets the clearance in time, and the result says so.
#[must_use]
pub fn loops(record: &SimRecord, loops: &[(f64, f64)]) -> Option<String> {
    if loops.is_empty() {
        return None;
    }
    let parts: Vec<String> = loops
        .iter()
        .map(|&(t0, t1)| {
            // the moving threat nearest the UAV during the loop, by the recorded tracks
            let mut nearest: Option<(usize, f64)> = None;
            for tr in &record.tracks {
                for &(t, c) in tr.samples.iter().filter(|(t, _)| *t >= t0 - 1e-9 && *t <= t1 + 1e-9) {
                    if let Some(p) = record.trajectory.at(t) {
                        let d = p.position_m.distance(c) - tr.radius_m;
                        if nearest.is_none_or(|(_, best)| d < best) {
                            nearest = Some((tr.id, d));
                        }
                    }
                }
            }
            match nearest {
                Some((id, d)) => {
                    format!("{t0:.0}–{t1:.0} s, {:.1} km from moving threat {id} at the nearest", m_to_km(d))
                }
                None => format!("{t0:.0}–{t1:.0} s"),
            }
        })
        .collect();
    let n = loops.len();
    Some(format!(
        "The UAV flew {n} loop{} (a full turn within {:.0} minutes) where no way past the moving threats kept the clearance: {}.",
        if n > 1 { "s" } else { "" },
        crate::sim::metrics::LOOP_WINDOW_S / 60.0,
        parts.join("; ")
    ))
}

/// A sentence on why the path enters threats; `None` when it enters none. The search for a
/// way around gets the scenario's planning-time budget from now.
#[must_use]
pub fn explain(scenario: &Scenario, metrics: &Metrics) -> Option<String> {
    explain_until(scenario, metrics, crate::planner::deadline(Instant::now(), scenario))
}

/// As [`explain`], with the search for a way around bounded by `deadline` (`None`: no bound),
/// so that a run's explanation can share the run's budget instead of getting its own.
#[must_use]
pub fn explain_until(scenario: &Scenario, metrics: &Metrics, deadline: Option<Instant>) -> Option<String> {
    if metrics.crossings.is_empty() {
        return None;
    }
    // with altitude planned, the way around is searched with every footprint (radars as
    // their range) and the airspace's best coverage, so over and under count as around
    let field = if scenario.plans_altitude() { scenario.column_field() } else { scenario.static_field() };
    let radars = radar_remarks(metrics);
    let mut entered: Vec<usize> = metrics.crossings.iter().map(|c| c.threat).collect();
    entered.sort_unstable();
    entered.dedup();
    let lead = format!(
        "the path enters threat{} {} for {:.2} km in all",
        if entered.len() > 1 { "s" } else { "" },
        id_list(&entered),
        m_to_km(metrics.exposure_m)
    );
    let start_inside = threats_at_start(scenario, &field);
    if !start_inside.is_empty() {
        return Some(format!("{lead}: it starts inside threat {} and must leave it{radars}", id_list(&start_inside)));
    }
    let problem = RouteProblem::for_scenario(scenario, &field, f64::INFINITY, scenario.start.position_m);
    let around = match plan_route_until(&problem, deadline) {
        Ok(around) => around,
        Err(SearchFailure::Unreachable) => {
            let why = match goal_cover(scenario, &field) {
                Some(ids) => format!("the arrival circle is covered by threats {}", id_list(&ids)),
                None => "threats wall the arrival circle off".to_string(),
            };
            return Some(format!("{lead}: no zero-exposure route to the arrival circle exists ({why}){radars}"));
        }
        Err(SearchFailure::OutOfTime) => {
            return Some(format!(
                "{lead}; whether a way around exists was not found out within the planning-time budget"
            ));
        }
    };
    let l0 = m_to_km(around.length_m);
    let c = m_to_km(metrics.cost_m);
    let l = m_to_km(metrics.length_m);
    let w = scenario.planner.exposure_weight;
    if c < l0 {
        Some(format!(
            "{lead}: the best way around is {l0:.1} km; crossing saves {:.1} km of flight for {:.1} km of exposure cost at exposure weight {w} (cost {c:.1} < {l0:.1}){radars}",
            l0 - l,
            w * m_to_km(metrics.exposure_m)
        ))
    } else {
        Some(format!(
            "{lead}, although a way around of {l0:.1} km costs less than this path's {c:.1} at exposure weight {w}{radars}"
        ))
    }
}

/// Threats the UAV starts in: footprints in the plane; with altitude planned, the volumes
/// holding the start at its altitude (a radar: where its line of sight reaches the start).
fn threats_at_start(scenario: &Scenario, field: &ThreatField) -> Vec<usize> {
    let p = scenario.start.position_m;
    let Some(air) = scenario.airspace() else {
        return (0..field.len()).filter(|&k| field.shape(k).contains(p)).map(|k| field.id(k)).collect();
    };
    let z = scenario.start.altitude_m;
    air.volumes()
        .iter()
        .filter(|(id, v)| match (v, &scenario.threats[*id]) {
            (_, crate::scenario::ThreatSpec::Radar { radar, .. }) => {
                let step = crate::sim::metrics::vertical::sight_step_m(scenario.terrain.as_ref());
                radar.visibility(p, z, scenario.terrain.as_ref(), step) == crate::threat::Visibility::Seen
            }
            (v, _) => v.contains(p, z),
        })
        .map(|(id, _)| *id)
        .collect()
}

/// What each radar saw of the path and why it saw no more: `"; radar 2 sees it for 4.8 km
/// and not for 52.7 km (below its horizon 52.7 km)"`, or nothing without radars.
fn radar_remarks(metrics: &Metrics) -> String {
    let mut out = String::new();
    for r in &metrics.radars {
        let hidden = r.masked_m + r.below_horizon_m + r.outside_m;
        if r.seen_m + hidden <= 0.0 {
            continue;
        }
        let mut why = Vec::new();
        for (len, what) in [
            (r.masked_m, "masked by terrain"),
            (r.below_horizon_m, "below its horizon"),
            (r.outside_m, "below its lowest elevation or outside its altitude band"),
        ] {
            if len > 0.0 {
                why.push(format!("{what} {:.2} km", m_to_km(len)));
            }
        }
        out.push_str(&format!(
            "; radar {} sees it for {:.2} km of its range and not for {:.2} km ({})",
            r.threat,
            m_to_km(r.seen_m),
            m_to_km(hidden),
            if why.is_empty() { "—".to_string() } else { why.join(", ") }
        ));
    }
    out
}
