//! The comparison methods, Cross Gaps and Detour, on scenes with known answers, on the
//! published presets, and on random scenes; every result checked independently of the
//! planner by `uavplan::verify` and by dense resampling of the flown segments against the
//! exact threat shapes.

mod common;

use uavplan::planner::Method;
use uavplan::report::PlanResult;
use uavplan::scenario::{Scenario, ThreatSpec};
use uavplan::verify::verify;

/// How much Through-out's cost may exceed Cross Gaps' where a threat-free path exists.
///
/// Cross Gaps is the exact shortest path around the threats inflated by its clearance; the
/// clearance costs it `ρ·Θ` (Θ the total turn around the obstacles, 0.15 km around the
/// square). Through-out keeps only 30 m but its receding horizons are near-optimal, not
/// exact: measured, its C is 0.12 % below Cross Gaps' around the circle, equal in the gap,
/// and 0.012 % (11 m) above it around the square.
const THROUGH_OUT_SLACK_RATIO: f64 = 1e-3;

/// Asserts that Through-out's mission cost is no worse than Cross Gaps', up to
/// [`THROUGH_OUT_SLACK_RATIO`].
fn through_out_no_worse(s: &Scenario, cg: &PlanResult) {
    let to = common::plan(s, Method::ThroughOut);
    assert!(to.reached_goal, "{:?}", to.reason);
    assert!(
        to.metrics.cost <= cg.metrics.cost * (1.0 + THROUGH_OUT_SLACK_RATIO),
        "Through-out {} vs Cross Gaps {}",
        to.metrics.cost,
        cg.metrics.cost
    );
}

/// Samples every flown segment every 5 m (at least) and returns the deepest point inside a
/// static threat, m (0 when none is entered).
fn deepest_inside_m(s: &Scenario, r: &PlanResult) -> f64 {
    let mut worst = 0.0f64;
    for seg in r.timed_segments() {
        let n = ((seg.curve.arc_length() / 5.0).ceil() as usize).max(2);
        for k in 0..=n {
            let p = seg.curve.point(k as f64 / n as f64);
            for t in &s.threats {
                if let ThreatSpec::Static { shape, .. } = t {
                    if shape.contains(p) {
                        worst = worst.max(shape.depth_m(p)).max(1e-9);
                    }
                }
            }
        }
    }
    worst
}

/// Plans with `method`, checks the result with the independent verifier and the dense
/// resampling, and returns it.
fn checked(s: &Scenario, method: Method) -> PlanResult {
    let r = common::plan(s, method);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{} on {}: {:#?}", method, s.name, rep.violations);
    assert!(rep.measured.exposure_km == 0.0, "{method} enters a threat: {} km", rep.measured.exposure_km);
    assert!(r.crossings.is_empty(), "{method}: {:?}", r.crossings);
    let depth = deepest_inside_m(s, &r);
    assert!(depth == 0.0, "{method} on {}: a resampled point lies {depth} m inside a threat", s.name);
    assert!(r.metrics.join_velocity_error_mps < 1e-6, "{method}: not C1");
    assert!(r.reached_goal || r.reason.is_some(), "{method}: no arrival and no reason");
    r
}

/// Length of the shortest path from (0, 0) around a circle of radius `r` at (`d`, 0) into an
/// arrival circle of radius `goal_r` at (`2d`, 0): a tangent from the start, an arc, and a
/// tangent that runs radially into the arrival circle.
fn around_circle_km(d: f64, r: f64, goal_r: f64) -> f64 {
    let tangent = (d * d - r * r).sqrt();
    let arc = r * (std::f64::consts::PI - 2.0 * (r / d).acos());
    2.0 * tangent + arc - goal_r
}

fn one_circle() -> Scenario {
    common::paper_scene(
        [100.0, 0.0],
        5.0,
        0.0,
        10.0,
        r#"
[[threats]]
kind = "circle"
center_km = [50.0, 0.0]
radius_km = 15.0
"#,
    )
}

#[test]
fn cross_gaps_goes_around_one_circle_within_one_percent_of_the_tangent_arc_length() {
    let s = one_circle();
    let exact = around_circle_km(50.0, 15.0, 5.0);
    let cg = checked(&s, Method::CrossGaps);
    assert!(cg.reached_goal, "{:?}", cg.reason);
    let l = cg.metrics.length_km;
    assert!(l >= exact - 1e-3, "cannot beat the geometric optimum: {l} < {exact}");
    assert!(l <= exact * 1.01, "within 1 % of {exact:.3} km: {l:.3}");
    // with a single threat there is no cluster to go around: Detour is the same path
    let dt = checked(&s, Method::Detour);
    assert!((dt.metrics.length_km - l).abs() < 1e-6);
    through_out_no_worse(&s, &cg);
}

#[test]
fn cross_gaps_flies_straight_through_a_wide_gap() {
    // two circles leave a 6 km gap on the straight line: the shortest path is the line
    let s = common::paper_scene(
        [100.0, 0.0],
        5.0,
        0.0,
        10.0,
        r#"
[[threats]]
kind = "circle"
center_km = [50.0, 10.0]
radius_km = 7.0
[[threats]]
kind = "circle"
center_km = [50.0, -10.0]
radius_km = 7.0
"#,
    );
    let cg = checked(&s, Method::CrossGaps);
    assert!(cg.reached_goal);
    assert!((cg.metrics.length_km - 95.0).abs() < 1e-3, "{}", cg.metrics.length_km);
    through_out_no_worse(&s, &cg);
}

#[test]
fn cross_gaps_rounds_the_corners_of_a_square_within_one_percent() {
    let s = common::paper_scene(
        [100.0, 0.0],
        5.0,
        0.0,
        10.0,
        r#"
[[threats]]
kind = "polygon"
vertices_km = [[40.0, -10.0], [60.0, -10.0], [60.0, 10.0], [40.0, 10.0]]
"#,
    );
    // (0,0) → (40,10) → (60,10) → radially into the circle at (100,0)
    let exact = 2.0 * 1700f64.sqrt() + 20.0 - 5.0;
    let cg = checked(&s, Method::CrossGaps);
    assert!(cg.reached_goal);
    let l = cg.metrics.length_km;
    assert!(l >= exact - 1e-3 && l <= exact * 1.01, "{l} vs {exact}");
    through_out_no_worse(&s, &cg);
}

#[test]
fn a_start_inside_a_threat_leaves_it_first_and_only_then() {
    // the start lies 2 km inside a 10 km circle whose centre is behind it
    let s = common::paper_scene(
        [100.0, 0.0],
        5.0,
        0.0,
        10.0,
        r#"
[[threats]]
kind = "circle"
center_km = [-8.0, 0.0]
radius_km = 10.0
"#,
    );
    for method in [Method::CrossGaps, Method::Detour] {
        let r = common::plan(&s, method);
        assert!(r.reached_goal, "{method}: {:?}", r.reason);
        let rep = verify(s.file(), &r);
        assert!(rep.ok(), "{:#?}", rep.violations);
        assert_eq!(r.crossings.len(), 1, "{:?}", r.crossings);
        assert_eq!(r.crossings[0].enter_t_s, 0.0);
        assert!((r.metrics.exposure_km - 2.0).abs() < 0.01, "straight out ahead: {}", r.metrics.exposure_km);
        assert!(r.notes.iter().any(|n| n.contains("start lies inside threat 0")), "{:?}", r.notes);
    }
}

#[test]
fn crescent_gap_all_reach_and_detour_goes_around_the_merged_hulls() {
    let s = uavplan::scenario::resolve("crescent-gap").expect("preset");
    let cg = checked(&s, Method::CrossGaps);
    let dt = checked(&s, Method::Detour);
    assert!(cg.reached_goal && dt.reached_goal, "{:?} {:?}", cg.reason, dt.reason);
    // under the crescent, over the lone threat: close to the straight 95 km; around both:
    // under the lone threat's bottom at y = -20 km
    assert!(cg.metrics.length_km < 97.0, "{}", cg.metrics.length_km);
    assert!(dt.metrics.length_km > cg.metrics.length_km + 5.0, "{} vs {}", dt.metrics.length_km, cg.metrics.length_km);
    let lowest = dt.samples.iter().map(|p| p.y_km).fold(f64::INFINITY, f64::min);
    assert!(lowest < -20.0, "Detour passes under the lone threat: {lowest}");
    // Through-out takes the same gap
    let to = common::plan(&s, Method::ThroughOut);
    assert!(to.reached_goal && to.metrics.exposure_km == 0.0);
    assert!((to.metrics.length_km - cg.metrics.length_km).abs() < 0.01 * cg.metrics.length_km);
    through_out_no_worse(&s, &cg);
}

#[test]
fn ring_gap_is_entered_through_its_gap_but_not_by_detour() {
    let s = uavplan::scenario::resolve("ring-gap").expect("preset");
    let cg = checked(&s, Method::CrossGaps);
    assert!(cg.reached_goal, "{:?}", cg.reason);
    // it comes in through the gap, from the north
    let last = cg.samples.last().expect("samples");
    assert!(last.y_km > 60.0, "{last:?}");
    let dt = checked(&s, Method::Detour);
    assert!(!dt.reached_goal);
    let why = dt.reason.as_deref().unwrap_or_default();
    assert!(why.contains("inside the hull of the cluster of threats 0, 1, 2, 3, 4, 5, 6"), "{why}");
    // it stops at the closest safe approach: the top of the ring's hull
    let end = dt.samples.last().expect("samples");
    let gap = (end.x_km - 70.0).hypot(end.y_km - 60.0) - 5.0;
    let hull_top = 15.0 * std::f64::consts::FRAC_PI_4.sin() + 6.5 - 5.0;
    assert!(gap >= hull_top && gap < hull_top + 0.5, "{gap} vs {hull_top}");
    through_out_no_worse(&s, &cg);
}

fn check_preset_baselines(name: &str) {
    let s = uavplan::scenario::resolve(name).expect("preset");
    for method in [Method::CrossGaps, Method::Detour] {
        let r = checked(&s, method);
        assert!(!r.reached_goal, "{method} on {name} cannot reach the covered goal");
        let why = r.reason.as_deref().unwrap_or_default();
        assert!(why.contains("closest safe approach"), "{method}: {why}");
        // it stops outside the arrival circle, at a point no farther than the ring of threats
        let end = r.samples.last().expect("samples");
        let gap = (end.x_km - 100.0).hypot(end.y_km - 100.0) - 10.0;
        assert!(gap > 0.0 && gap < 20.0, "{method}: stops {gap} km away");
    }
    let to = common::plan(&s, Method::ThroughOut);
    assert!(to.reached_goal, "{:?}", to.reason);
}

#[test]
fn static_1_baselines_stop_short_of_the_covered_goal() {
    check_preset_baselines("static-1");
}

#[test]
fn static_2_baselines_stop_short_of_the_covered_goal() {
    check_preset_baselines("static-2");
}

/// A random scene: 6 to 10 circles, sectors (some wider than 180°) and polygons (some
/// star-shaped, so not convex) between the start at (0, 0) and an arrival circle, none
/// holding the start.
fn random_scene(seed: u64) -> Scenario {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let goal = [rng.random_range(60.0..100.0), rng.random_range(20.0..100.0)];
    let mut threats = String::new();
    let count = rng.random_range(6..=10);
    let mut placed = 0;
    while placed < count {
        let c: [f64; 2] = [rng.random_range(15.0..100.0), rng.random_range(0.0..100.0)];
        let size: f64 = rng.random_range(4.0..14.0);
        if c[0].hypot(c[1]) < size * 1.2 + 2.0 {
            continue;
        }
        threats += &match rng.random_range(0..4) {
            0 => format!("[[threats]]\nkind = \"circle\"\ncenter_km = [{}, {}]\nradius_km = {size}\n", c[0], c[1]),
            1 => format!(
                "[[threats]]\nkind = \"sector\"\ncenter_km = [{}, {}]\nradius_km = {}\naxis_deg = {}\nspan_deg = {}\n",
                c[0],
                c[1],
                1.6 * size,
                rng.random_range(0.0..360.0),
                rng.random_range(40.0..300.0)
            ),
            2 => {
                let n = rng.random_range(3..7);
                let turn: f64 = rng.random_range(0.0..1.0);
                let pts: Vec<String> = (0..n)
                    .map(|k| {
                        let a = std::f64::consts::TAU * (k as f64 + turn) / n as f64;
                        format!("[{}, {}]", c[0] + size * a.cos(), c[1] + size * a.sin())
                    })
                    .collect();
                format!("[[threats]]\nkind = \"polygon\"\nvertices_km = [{}]\n", pts.join(", "))
            }
            _ => {
                let n = 2 * rng.random_range(3..6);
                let pts: Vec<String> = (0..n)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / n as f64;
                        let r = if k % 2 == 0 { size } else { 0.45 * size };
                        format!("[{}, {}]", c[0] + r * a.cos(), c[1] + r * a.sin())
                    })
                    .collect();
                format!("[[threats]]\nkind = \"polygon\"\nvertices_km = [{}]\n", pts.join(", "))
            }
        };
        placed += 1;
    }
    common::scene(&format!(
        r#"
name = "random-{seed}"
[area]
min_km = [0.0, 0.0]
max_km = [110.0, 110.0]
[start]
position_km = [0.0, 0.0]
heading_deg = {}
speed_kmh = 125.0
[goal]
center_km = [{}, {}]
radius_km = {}
[vehicle]
speed_kmh = [100.0, 150.0]
accel_mps2 = [-5.0, 5.0]
max_bank_deg = 30.0
{threats}
"#,
        rng.random_range(-180.0..180.0),
        goal[0],
        goal[1],
        rng.random_range(3.0..8.0)
    ))
}

#[test]
fn neither_baseline_enters_a_threat_on_random_scenes() {
    let mut reached = [0, 0];
    for seed in 0..16 {
        let s = random_scene(seed);
        let cg = checked(&s, Method::CrossGaps);
        let dt = checked(&s, Method::Detour);
        // Detour's obstacles hold Cross Gaps': it can neither be shorter nor reach more
        if dt.reached_goal {
            assert!(cg.reached_goal, "seed {seed}: Detour reaches, Cross Gaps does not: {:?}", cg.reason);
            assert!(dt.metrics.length_km >= cg.metrics.length_km * (1.0 - 1e-3), "seed {seed}");
        }
        reached[0] += usize::from(cg.reached_goal);
        reached[1] += usize::from(dt.reached_goal);
    }
    // the scenes are not all trivially blocked or trivially open
    assert!(reached[0] >= 4 && reached[1] < 16, "{reached:?}");
}

#[test]
fn a_start_enclosed_by_a_ring_stops_at_the_closest_safe_approach_inside_it() {
    // ten overlapping 8 km circles on a 20 km ring around the start; the goal far outside
    let mut threats = String::new();
    for k in 0..10 {
        let a = std::f64::consts::TAU * f64::from(k) / 10.0;
        threats += &format!(
            "[[threats]]\nkind = \"circle\"\ncenter_km = [{}, {}]\nradius_km = 8.0\n",
            20.0 * a.cos(),
            20.0 * a.sin()
        );
    }
    let s = common::paper_scene([100.0, 0.0], 5.0, 90.0, 10.0, &threats);
    for method in [Method::CrossGaps, Method::Detour] {
        let r = checked(&s, method);
        assert!(!r.reached_goal);
        assert!(r.reason.as_deref().is_some_and(|w| w.contains("closest safe approach")), "{:?}", r.reason);
        // it never leaves the ring: every sample within the inner boundary, which reaches
        // 20·cos 18° − √(8² − (20·sin 18°)²) = 13.94 km from the centre in the notches
        let a = 18f64.to_radians();
        let notch = 20.0 * a.cos() - (64.0 - (20.0 * a.sin()).powi(2)).sqrt();
        let farthest = r.samples.iter().map(|p| p.x_km.hypot(p.y_km)).fold(0.0, f64::max);
        assert!(farthest < notch, "{method}: {farthest} km from the centre");
        assert!(farthest > notch - 0.5, "{method} gets near the notch facing the goal: {farthest}");
    }
}

#[test]
fn the_fence_is_respected() {
    // the way below the circle would leave the fence: the path goes over the top
    let mut s = one_circle();
    let mut file = s.file().clone();
    file.fence = Some(uavplan::scenario::FenceFile {
        min_km: Some([-10.0, -12.0]),
        max_km: Some([110.0, 50.0]),
        vertices_km: None,
    });
    s = uavplan::scenario::from_file(file).expect("valid");
    for method in [Method::CrossGaps, Method::Detour] {
        let r = checked(&s, method);
        assert!(r.reached_goal);
        assert!(r.samples.iter().all(|p| p.y_km >= -12.0));
        assert!(r.samples.iter().any(|p| p.y_km > 15.0), "{method} goes over the circle");
    }
}

#[test]
fn a_vehicle_that_cannot_slow_down_is_refused_plainly() {
    let mut file = one_circle().file().clone();
    file.vehicle.accel_mps2 = [0.0, 5.0];
    let s = uavplan::scenario::from_file(file).expect("valid");
    for method in [Method::CrossGaps, Method::Detour] {
        let r = common::plan(&s, method);
        assert!(!r.reached_goal);
        assert!(r.reason.as_deref().is_some_and(|w| w.contains("both slow down and speed up")), "{:?}", r.reason);
    }
}
