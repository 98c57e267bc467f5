//! The published static scenarios, planned end to end and checked independently of the
//! planner's bookkeeping: `uavplan::verify` recomputes arrival, exposure, depth and every
//! vehicle limit from the result's samples with its own geometry.

mod common;

use uavplan::planner::Method;
use uavplan::scenario;
use uavplan::verify::verify;

fn check_preset(name: &str) -> uavplan::report::PlanResult {
    let s = scenario::resolve(name).expect("preset");
    let r = common::plan(&s, Method::ThroughOut);
    assert!(r.reached_goal, "{name}: {:?}", r.reason);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{name}: {:#?}", rep.violations);
    // C1: the result's segments join with continuous velocity
    assert!(r.metrics.join_velocity_error_mps < 1e-6);
    // limits, as recomputed from the samples
    let m = &rep.measured;
    assert!(m.speed_range_kmh.0 >= 100.0 - 0.5 && m.speed_range_kmh.1 <= 150.0 + 0.5, "{m:?}");
    assert!(m.accel_range_mps2.0 >= -5.05 && m.accel_range_mps2.1 <= 5.05, "{m:?}");
    assert!(m.turn_ratio_max <= 1.02, "{m:?}");
    r
}

#[test]
fn static_1_reaches_the_arrival_circle_within_limits() {
    let r = check_preset("static-1");
    // The four circles leave no way in without a crossing: the path crosses exactly one
    // threat, once, near its edge rather than through its centre.
    assert_eq!(r.crossings.len(), 1, "{:?}", r.crossings);
    assert!(r.metrics.exposure_km < 10.0);
    assert!(r.crossings[0].max_depth < 7.5, "a 15 km circle crossed at its centre would be 15 km deep");
}

#[test]
fn static_2_reaches_the_arrival_circle_within_limits() {
    let r = check_preset("static-2");
    assert_eq!(r.crossings.len(), 1, "{:?}", r.crossings);
    assert!(r.metrics.exposure_km < 10.0);
}

#[test]
fn every_preset_round_trips_through_its_file() {
    for p in scenario::PRESETS {
        let s = p.load().expect("preset");
        // a geographic preset is written back as it was written, not as its projection
        let json = match s.source_document() {
            Some(doc) => serde_json::to_string(doc).expect("encode"),
            None => serde_json::to_string(s.file()).expect("encode"),
        };
        // DEMs are named relative to the preset files' directory
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let back = scenario::from_str_in_dir(&json, scenario::Format::Json, &dir).expect("decode");
        assert_eq!(back, s, "{}", p.name);
        let toml = match s.source_document() {
            Some(doc) => toml::to_string(doc).expect("encode"),
            None => toml::to_string(s.file()).expect("encode"),
        };
        let back = scenario::from_str_in_dir(&toml, scenario::Format::Toml, &dir).expect("decode");
        assert_eq!(back, s, "{}", p.name);
    }
}

#[test]
fn result_round_trips_through_json() {
    let s = scenario::resolve("static-2").expect("preset");
    let r = common::plan(&s, Method::ThroughOut);
    let text = serde_json::to_string(&r).expect("encode");
    let back: uavplan::report::PlanResult = serde_json::from_str(&text).expect("decode");
    // compare without printing the whole result on failure
    assert!(back == r, "the result changed through JSON");
    assert_eq!(serde_json::to_string(&back).expect("encode"), text);
}
