//! The checker on planned presets, and on results broken on purpose.

use super::*;
use crate::planner::{self, Method, PlanOptions};
use crate::report::result::{PlanResult, ResultOptions};
use crate::scenario;

fn planned(name: &str) -> (ScenarioFile, PlanResult) {
    let s = scenario::resolve(name).expect("preset");
    let plan = planner::plan(&s, Method::ThroughOut, &PlanOptions::default());
    let r = PlanResult::new(&s, &plan, None, "constant_velocity", &ResultOptions::default());
    (s.file().clone(), r)
}

#[test]
fn planned_static_preset_passes() {
    let (f, r) = planned("static-2");
    let rep = verify(&f, &r);
    assert!(rep.ok(), "{:?}", rep.violations);
    assert!(rep.measured.arrived);
    assert!((rep.measured.exposure_km - r.metrics.exposure_km).abs() < 0.1);
}

#[test]
fn sample_moved_into_a_threat_is_caught() {
    let (f, mut r) = planned("static-2");
    // move a mid-flight sample into the centre of sector 0 (at 60, 80)
    let k = r.samples.len() / 3;
    r.samples[k].x_km = 50.0;
    r.samples[k].y_km = 70.0;
    let rep = verify(&f, &r);
    let rules: Vec<&str> = rep.violations.iter().map(|v| v.rule).collect();
    assert!(rules.contains(&"jump"), "{rules:?}");
    assert!(rules.contains(&"exposure"), "{rules:?}");
}

#[test]
fn speed_over_the_limit_is_caught() {
    let (f, mut r) = planned("static-1");
    let k = r.samples.len() / 2;
    r.samples[k].speed_kmh = 160.0;
    let rep = verify(&f, &r);
    assert!(
        rep.violations.iter().any(|v| v.rule == "speed_max" && v.t_s == Some(r.samples[k].t_s)),
        "{:?}",
        rep.violations
    );
}

#[test]
fn false_arrival_claim_is_caught() {
    let (f, mut r) = planned("static-1");
    r.samples.truncate(r.samples.len() / 2);
    let rep = verify(&f, &r);
    assert!(rep.violations.iter().any(|v| v.rule == "arrival"));
}

#[test]
fn independent_shapes_agree_with_known_answers() {
    let sector = Area::Sector { cx: 0.0, cy: 0.0, r: 10.0, axis: std::f64::consts::PI, half: 60f64.to_radians() };
    assert!(sector.contains(-5.0, 0.0));
    assert!(!sector.contains(5.0, 0.0));
    assert!(!sector.contains(-1.0, 5.0));
    assert!((sector.depth(-9.0, 0.0) - 1.0).abs() < 1e-12);
    let square = Area::Polygon(vec![(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]);
    assert!(square.contains(1.0, 1.0) && square.contains(2.0, 1.0) && !square.contains(2.1, 1.0));
    assert!((square.depth(1.0, 0.5) - 0.5).abs() < 1e-12);
}
