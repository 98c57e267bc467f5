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

// --- issue 18, item 17: the budget holds on every input the validator accepts ---------------

/// Slack of the planning-time budget the tests allow: the documented slack is a few tens of
/// milliseconds (`docs/trust.md`, "Every run ends"); this is ten times that and more, for a
/// loaded machine, and far below what these inputs took before (seconds to minutes).
const TEST_SLACK_S: f64 = 0.5;

/// A polygon threat as a TOML table.
fn polygon_toml(vertices: &[[f64; 2]]) -> String {
    let vs: Vec<String> = vertices.iter().map(|p| format!("[{:.6}, {:.6}]", p[0], p[1])).collect();
    format!("[[threats]]\nkind = \"polygon\"\nvertices_km = [{}]\n", vs.join(", "))
}

/// A star of `n` vertices around (50, 0) km, alternately `r_out` and `r_in` km out.
fn star(n: usize, r_out: f64, r_in: f64) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let r = if i % 2 == 0 { r_out } else { r_in };
            [50.0 + r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// Plans `s` with `method` and asserts that it ends within its budget and the slack, with a
/// result that keeps the vehicle limits (arrived or not).
fn assert_within_budget(s: &Scenario, method: Method, what: &str) {
    let budget = s.planner.max_planning_time_s;
    let started = std::time::Instant::now();
    let r = common::plan(s, method);
    let wall = started.elapsed().as_secs_f64();
    assert!(
        r.planning_time_ms / 1000.0 <= budget + TEST_SLACK_S,
        "{what} ({method}): planned for {:.3} s against a budget of {budget} s",
        r.planning_time_ms / 1000.0
    );
    // the result too is built within the slack
    assert!(wall <= budget + 2.0 * TEST_SLACK_S, "{what} ({method}): {wall:.3} s in all");
    let rep = verify(s.file(), &r);
    let broken: Vec<_> = rep
        .violations
        .iter()
        .filter(|v| matches!(v.rule, "speed_max" | "speed_min" | "accel_tangential" | "turn_rate" | "jump" | "c1"))
        .collect();
    assert!(broken.is_empty(), "{what} ({method}): {broken:#?}");
    if !r.reached_goal {
        assert!(r.reason.is_some(), "{what}: no reason");
    }
}

/// Star-shaped polygons of 250 to 5 000 vertices and a convex 2 000-gon with a budget of
/// 0.05 s took 0.36 s, 3 s, 21 s, over 200 s and 4.8 s: every graph edge scanned every vertex,
/// and the deadline was looked at every 256 settled nodes.
#[test]
fn large_polygons_keep_the_budget() {
    let mut polygons: Vec<(String, Vec<[f64; 2]>)> =
        [250, 500, 1_000, 5_000].iter().map(|&n| (format!("star of {n}"), star(n, 20.0, 8.0))).collect();
    let convex: Vec<[f64; 2]> = (0..2_000)
        .map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / 2_000.0;
            [50.0 + 20.0 * a.cos(), 20.0 * a.sin()]
        })
        .collect();
    polygons.push(("convex 2000-gon".into(), convex));
    for (what, vertices) in polygons {
        let extra = format!("max_planning_time_s = 0.05\n{}", polygon_toml(&vertices));
        let s = common::scene(&common::paper_scene_toml([100.0, 0.0], 5.0, 0.0, 10.0, &extra));
        assert_within_budget(&s, Method::ThroughOut, &what);
    }
    // every method, on the largest
    let extra = format!("max_planning_time_s = 0.5\n{}", polygon_toml(&star(5_000, 20.0, 8.0)));
    let s = common::scene(&common::paper_scene_toml([100.0, 0.0], 5.0, 0.0, 10.0, &extra));
    for method in [Method::CrossGaps, Method::Detour, Method::GreedyVo] {
        assert_within_budget(&s, method, "star of 5000");
    }
}

/// A moving circle as a TOML table.
fn mover_toml(center: [f64; 2], radius_km: f64, velocity: [f64; 2]) -> String {
    format!(
        "[[threats]]\nkind = \"moving_circle\"\ncenter_km = [{}, {}]\nradius_km = {radius_km}\nvelocity_mps = [{}, {}]\n",
        center[0], center[1], velocity[0], velocity[1]
    )
}

/// 10 000 moving threats took 118 s with a budget of 1 s, inside one horizon's solve: every
/// threat in reach had its rows, and SQP's subproblem grew with them.
#[test]
fn ten_thousand_moving_threats_keep_the_budget() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut extra = String::from("max_planning_time_s = 1.0\n");
    for _ in 0..10_000 {
        let c = [rng.random_range(0.0..100.0), rng.random_range(-50.0..50.0)];
        let v = [rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0)];
        extra.push_str(&mover_toml(c, 0.3, v));
    }
    let s = common::scene(&common::paper_scene_toml([100.0, 0.0], 5.0, 0.0, 10.0, &extra));
    assert_within_budget(&s, Method::ThroughOut, "10 000 moving threats");
}

/// Eight moving circles stacked on the start, six segments per horizon (found by the
/// fuzzer): no start meets the clearances, so the horizon solved every start and each again,
/// some two dozen solves, and one horizon took 14 s. The deadline is now checked inside the
/// horizon: no solve starts after it and one under way ends soon after it.
#[test]
fn a_horizon_with_no_feasible_start_keeps_the_budget() {
    let mut extra = String::from("max_planning_time_s = 0.01\nhorizon_segments = 6\n");
    for k in 0..8 {
        let a = f64::from(k) * std::f64::consts::FRAC_PI_4;
        extra.push_str(&mover_toml([0.0, 0.0], 5.0, [2.0 * a.cos(), 2.0 * a.sin()]));
    }
    let s = common::scene(&common::paper_scene_toml([100.0, 0.0], 5.0, 0.0, 10.0, &extra));
    assert_within_budget(&s, Method::ThroughOut, "eight movers on the start");
    // and the horizon stops within its budget: it overran a budget of 0.01 s by 0.3–0.45 s
    // on this machine, and overruns it by about 2 ms now; 0.15 s allows a machine far slower
    const HORIZON_SLACK_S: f64 = 0.15;
    let r = common::plan(&s, Method::ThroughOut);
    assert!(
        r.planning_time_ms / 1000.0 <= 0.01 + HORIZON_SLACK_S,
        "{} ms over horizons of {:?} ms",
        r.planning_time_ms,
        r.horizons.iter().map(|h| h.solve_time_ms).collect::<Vec<_>>()
    );
}

/// The whole command, loading, validation and the result's own check included, on the
/// largest star: it took over 200 s.
#[test]
fn cli_plan_of_a_large_polygon_ends_within_its_budget() {
    let dir = tempfile::tempdir().expect("temp dir");
    let extra = polygon_toml(&star(5_000, 20.0, 8.0));
    std::fs::write(dir.path().join("star.toml"), common::paper_scene_toml([100.0, 0.0], 5.0, 0.0, 10.0, &extra))
        .expect("write");
    let started = std::time::Instant::now();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_uavplan"))
        .args(["plan", "star.toml", "--max-planning-time-s", "0.5", "--out", "r.json"])
        .current_dir(dir.path())
        .output()
        .expect("run");
    let wall = started.elapsed().as_secs_f64();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(wall <= 0.5 + 4.0 * TEST_SLACK_S, "{wall:.2} s");
}
