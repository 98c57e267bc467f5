//! The short text summary printed after a run.

use crate::report::result::PlanResult;
use std::fmt::Write;

/// A few lines for a human: arrival, length, exposure, depth, times, crossings and why.
#[must_use]
pub fn summary(r: &PlanResult) -> String {
    let m = &r.metrics;
    let mut s = String::new();
    let status = if r.reached_goal { "reached the arrival circle" } else { "did NOT reach the arrival circle" };
    let _ = writeln!(s, "{} ({}): {status}", r.scenario, r.method);
    if let Some(why) = &r.reason {
        let _ = writeln!(s, "  reason:        {why}");
    }
    let _ = writeln!(s, "  length L:      {:.2} km", m.length_km);
    let _ = writeln!(s, "  exposure E:    {:.2} km inside threats", m.exposure_km);
    let _ = writeln!(s, "  max depth:     {:.2} km", m.max_depth);
    let _ = writeln!(s, "  cost C:        {:.2} (L + {} E)", m.cost, m.exposure_weight);
    if let Some(f) = &r.full_column {
        let line = match (f.cost_km, f.column_cost_km) {
            (Some(here), Some(column)) => {
                let arrives = if f.reached_goal == Some(false) { ", does not arrive" } else { "" };
                let which = if f.flown { "cheaper, so flown instead" } else { "the 3-D plan is no costlier" };
                format!("C = {here:.2} here ({column:.2} with every threat a whole column{arrives}): {which}")
            }
            _ => format!(
                "its route costs {:.2}: the 3-D plan is cheaper than any plan that takes every threat for a whole column",
                f.route_cost_km.unwrap_or(f64::NAN)
            ),
        };
        let _ = writeln!(s, "  full column:   {line}");
    }
    let _ = writeln!(s, "  flight time:   {:.0} s ({:.1} min)", m.flight_time_s, m.flight_time_s / 60.0);
    let _ = writeln!(s, "  planning time: {:.1} ms over {} horizons", r.planning_time_ms, r.horizons.len());
    let _ = writeln!(
        s,
        "  limits:        speed {:.1}–{:.1} km/h, |a| ≤ {:.2} m/s², turn ≤ {:.0}% of the bank limit",
        m.speed_min_kmh,
        m.speed_max_kmh,
        m.accel_magnitude_max_mps2,
        100.0 * m.turn_rate_ratio_max
    );
    if let Some(sep) = m.min_separation_km {
        let _ = writeln!(s, "  moving threats: {} entered, closest edge {:.2} km", m.collisions, sep);
    }
    for c in &r.crossings {
        let _ = writeln!(
            s,
            "  crosses threat {} from {:.0} s to {:.0} s: {:.2} km inside, {:.2} km deep",
            c.threat, c.enter_t_s, c.exit_t_s, c.exposure_km, c.max_depth
        );
    }
    if let Some(e) = &r.explanation {
        let _ = writeln!(s, "  why:           {e}");
    }
    if let Some(o) = r.origin.as_ref().filter(|o| o.source != "default") {
        let origin = crate::geo::GeoPoint::new(o.lat_deg, o.lon_deg);
        let from = match o.source.as_str() {
            "option" => "given with --origin",
            "start" => "the scenario's start",
            _ => "the scenario's origin",
        };
        let _ = writeln!(s, "  origin:        (0, 0) km at {origin} ({from})");
    }
    for n in &r.notes {
        let _ = writeln!(s, "  note:          {n}");
    }
    s
}
