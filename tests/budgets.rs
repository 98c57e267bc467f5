//! Never stuck: every run ends within its horizon and wall-time budgets, and a run that
//! cannot arrive returns its path so far, within the vehicle limits, with `reached_goal:
//! false` and a reason.

mod common;

use uavplan::planner::Method;
use uavplan::report::PlanResult;
use uavplan::scenario::{self, Scenario};
use uavplan::verify::verify;

/// Asserts an honest non-arrival: a reason naming `why`, and a path that `verify` accepts
/// (start state, vehicle limits, exposure claims, no false arrival).
fn assert_stopped(s: &Scenario, r: &PlanResult, why: &str) {
    assert!(!r.reached_goal, "{:?}", r.reason);
    let reason = r.reason.as_deref().unwrap_or_default();
    assert!(reason.contains(why), "reason `{reason}` should say `{why}`");
    assert!(!r.samples.is_empty(), "even a run that flew nothing has its start sample");
    let rep = verify(s.file(), r);
    assert!(rep.ok(), "{:#?}", rep.violations);
}

fn with_budget(name: &str, max_horizons: Option<usize>, max_planning_time_s: Option<f64>) -> Scenario {
    let s = scenario::resolve(name).expect("preset");
    let mut p = s.planner;
    if let Some(n) = max_horizons {
        p.max_horizons = n;
    }
    if let Some(t) = max_planning_time_s {
        p = p.with_max_planning_time_s(t);
    }
    s.with_planner(p)
}

#[test]
fn horizon_budget_stops_the_run_with_its_path_so_far() {
    for n in [1, 2, 5] {
        let s = with_budget("static-1", Some(n), None);
        let r = common::plan(&s, Method::ThroughOut);
        assert_stopped(&s, &r, &format!("limit of {n} horizons"));
        assert_eq!(r.horizons.len(), n);
        // the path so far covers the first segment of every horizon planned: it reaches the
        // time of the last horizon, which is when the next one would have been planned
        let last_t = r.samples.last().map_or(0.0, |p| p.t_s);
        assert!(last_t >= r.horizons[n - 1].t_s, "{last_t} < {}", r.horizons[n - 1].t_s);
        assert!(r.metrics.length_km > 0.0);
    }
}

#[test]
fn tiny_time_budget_stops_the_run_within_the_vehicle_limits() {
    for name in ["static-1", "static-2", "dynamic-1"] {
        let s = with_budget(name, None, Some(0.001));
        let r = common::plan(&s, Method::ThroughOut);
        assert_stopped(&s, &r, "planning-time limit of 0.001 s");
    }
}

#[test]
fn time_budget_of_the_file_is_honoured() {
    // threats along the way, so that planning surely takes longer than the millisecond
    let mut extra = String::from("max_planning_time_s = 0.001\n");
    for i in 0..8 {
        let (x, y) = (10.0 + 10.0 * f64::from(i), if i % 2 == 0 { 3.0 } else { -3.0 });
        extra.push_str(&format!("[[threats]]\nkind = \"circle\"\ncenter_km = [{x}, {y}]\nradius_km = 4.0\n"));
    }
    let s = common::scene(&common::paper_scene_toml([100.0, 0.0], 5.0, 0.0, 10.0, &extra));
    assert_eq!(s.planner.max_planning_time_s, 0.001);
    let r = common::plan(&s, Method::ThroughOut);
    assert_stopped(&s, &r, "planning-time limit");
}

#[test]
fn many_threats_and_a_small_budget_still_end() {
    // 3000 small circles: the global route search alone takes longer than the budget, so it
    // must give up on time instead of running to the end
    let mut threats = String::new();
    for i in 0..60 {
        for j in 0..50 {
            let (x, y) = (5.0 + 1.6 * f64::from(i), -40.0 + 1.6 * f64::from(j));
            threats.push_str(&format!("[[threats]]\nkind = \"circle\"\ncenter_km = [{x}, {y}]\nradius_km = 0.5\n"));
        }
    }
    let mut s = common::scene(&common::paper_scene_toml([100.0, 0.0], 5.0, 0.0, 10.0, &threats));
    s = s.clone().with_planner(s.planner.with_max_planning_time_s(0.05));
    let r = common::plan(&s, Method::ThroughOut);
    assert_stopped(&s, &r, "planning-time limit of 0.05 s");
    // a loose bound, only to catch a run that ignores its budget altogether
    assert!(r.planning_time_ms < 20_000.0, "{} ms", r.planning_time_ms);
}

#[test]
fn start_inside_the_arrival_circle_arrives_at_once() {
    let s = common::paper_scene([1.0, 0.0], 5.0, 0.0, 10.0, "");
    let r = common::plan(&s, Method::ThroughOut);
    assert!(r.reached_goal);
    assert_eq!(r.samples.len(), 1);
    assert_eq!(r.metrics.length_km.to_bits(), 0.0f64.to_bits(), "length is +0, not -0");
    assert!(r.notes.iter().any(|n| n.contains("inside the arrival circle")), "{:?}", r.notes);
    assert!(!r.notes.iter().any(|n| n.contains("fence")), "no fence, so no note about one: {:?}", r.notes);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{:#?}", rep.violations);
}

#[test]
fn cli_time_budget_gives_an_honest_result() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_uavplan"))
        .args(["plan", "static-1", "--max-planning-time-s", "0.001", "--out", "r.json"])
        .current_dir(dir.path())
        .output()
        .expect("run");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("did NOT reach the arrival circle"), "{stdout}");
    assert!(stdout.contains("reason:        stopped after the planning-time limit of 0.001 s"), "{stdout}");
    let r: PlanResult =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("r.json")).expect("read")).expect("result");
    let s = scenario::resolve("static-1").expect("preset");
    assert_stopped(&s, &r, "planning-time limit");
    let verify = std::process::Command::new(env!("CARGO_BIN_EXE_uavplan"))
        .args(["verify", "static-1", "r.json"])
        .current_dir(dir.path())
        .output()
        .expect("run");
    assert!(verify.status.success(), "{}", String::from_utf8_lossy(&verify.stdout));
}
