//! What avoiding moving threats costs, as the result's `metrics.avoidance` reports it, checked
//! against known answers: nothing without moving threats, and at least the geometric way
//! around a threat that blocks the way.

mod common;

use uavplan::mission::{self, Request};
use uavplan::report::result::MetricsOut;
use uavplan::scenario;

#[test]
fn a_scene_without_moving_threats_costs_nothing_to_avoid() {
    let s = scenario::resolve("static-2").expect("preset");
    let checked = mission::plan_checked(&s, &Request::default()).expect("planned");
    let m = &checked.result.metrics;
    let a = m.avoidance.expect("the avoidance cost is reported");
    assert_eq!(a.extra_length_km, 0.0);
    assert_eq!(a.extra_time_s, 0.0);
    assert_eq!(a.reference_length_km, m.length_km);
    assert_eq!(a.reference_flight_time_s, m.flight_time_s);
    assert_eq!(m.loops, 0);
}

/// Shortest way from the origin to any point of the circle of `goal_r` around `(goal_x, 0)`
/// that keeps outside the disc of `r` around `(c_x, 0)`, m: straight where the chord misses
/// the disc, else along both tangents and the arc between them (every length in metres).
fn way_around_m(c_x: f64, r: f64, goal_x: f64, goal_r: f64) -> f64 {
    let around = |q: (f64, f64)| -> f64 {
        let (qx, qy) = q;
        // does the chord from the origin to q pass within r of (c_x, 0)?
        let len = qx.hypot(qy);
        let u = ((c_x * qx) / (len * len)).clamp(0.0, 1.0);
        let miss = (u * qx - c_x).hypot(u * qy);
        if miss >= r {
            return len;
        }
        // tangents from both ends and the arc between the tangent points: the angle at the
        // centre between the ends, less the angle each tangent point makes with its end
        let (d_a, d_b) = (c_x, (qx - c_x).hypot(qy));
        let (t_a, t_b) = ((d_a * d_a - r * r).sqrt(), (d_b * d_b - r * r).sqrt());
        let a_dir = (-1.0f64, 0.0f64);
        let b_dir = ((qx - c_x) / d_b, qy / d_b);
        let theta = (a_dir.0 * b_dir.0 + a_dir.1 * b_dir.1).clamp(-1.0, 1.0).acos();
        let arc = theta - (r / d_a).acos() - (r / d_b).acos();
        t_a + t_b + r * arc.max(0.0)
    };
    (0..=36_000)
        .map(|k| {
            let a = std::f64::consts::PI * (0.5 + k as f64 / 36_000.0);
            (goal_x + goal_r * a.cos(), goal_r * a.sin())
        })
        .map(around)
        .fold(f64::INFINITY, f64::min)
}

/// Plans the paper's vehicle east from (0, 0) km to a 10 km circle around (100, 0) km past
/// one 5 km moving threat at `center_km` flying at `velocity_mps` (a 0.5 km safety margin),
/// checks that the result holds by the tool's own check and enters no threat, and returns
/// its metrics.
fn past_one_threat(center_km: [f64; 2], velocity_mps: [f64; 2]) -> MetricsOut {
    let threat = format!(
        "safety_margin_km = 0.5\n[[threats]]\nkind = \"moving_circle\"\ncenter_km = [{:?}, {:?}]\nradius_km = 5.0\nvelocity_mps = [{:?}, {:?}]\n",
        center_km[0], center_km[1], velocity_mps[0], velocity_mps[1]
    );
    let s = common::paper_scene([100.0, 0.0], 10.0, 0.0, 10.0, &threat);
    let checked = mission::plan_checked(&s, &Request::default()).expect("planned");
    assert!(checked.passed(), "{:?}", checked.failure());
    assert_eq!(checked.result.metrics.collisions, 0);
    checked.result.metrics
}

#[test]
fn a_threat_at_rest_across_the_way_costs_at_least_the_way_around_it() {
    // the paper's vehicle flies east from (0, 0) to a 10 km circle around (100, 0); a 5 km
    // "moving" threat stands still at (50, 0), across the straight way
    let m = &past_one_threat([50.0, 0.0], [0.0, 0.0]);
    let a = m.avoidance.expect("the avoidance cost is reported");
    // the reference flight, with nothing in the way, flies 90 km into the circle
    assert!((a.reference_length_km - 90.0).abs() < 0.05, "reference {} km", a.reference_length_km);
    assert!((a.extra_length_km - (m.length_km - a.reference_length_km)).abs() < 1e-9);
    assert!((a.extra_time_s - (m.flight_time_s - a.reference_flight_time_s)).abs() < 1e-9);
    // at least the way around the disc itself; at most the way around it with the safety
    // margin and a kilometre to spare
    let least_km = way_around_m(50_000.0, 5_000.0, 100_000.0, 10_000.0) / 1000.0 - 90.0;
    let most_km = way_around_m(50_000.0, 6_500.0, 100_000.0, 10_000.0) / 1000.0 - 90.0;
    assert!(least_km > 0.3, "setup: the threat blocks the way ({least_km} km)");
    assert!(a.extra_length_km >= least_km - 0.02, "extra {} km < {least_km} km", a.extra_length_km);
    assert!(a.extra_length_km <= most_km, "extra {} km > {most_km} km", a.extra_length_km);
}

#[test]
fn a_threat_seen_holding_its_velocity_is_passed_at_the_safety_margin_not_kilometres_off() {
    // a 5 km threat comes head-on at 8 m/s along y = 1 km; it never turns, so once the
    // horizons have seen it hold its velocity its prediction is trusted: no allowance for a
    // manoeuvre it does not make (which had kept the UAV 2 km from its edge)
    let m = &past_one_threat([75.0, 1.0], [-8.0, 0.0]);
    let sep = m.min_separation_km.expect("a moving threat");
    // the margin is kept to a metre (the clearance rows sample the path)...
    assert!(sep >= 0.5 - 1e-3, "least separation {sep} km under the 0.5 km margin");
    // ...and not exceeded by much
    assert!(sep <= 0.8, "least separation {sep} km: the threat was given a wide berth");
    let a = m.avoidance.expect("the avoidance cost is reported");
    assert!(a.extra_length_km < 1.0, "extra {} km", a.extra_length_km);
}

#[test]
fn a_crossing_threat_that_flies_straight_is_let_by_with_speed_alone() {
    // the UAV flies east at 125 km/h to a 10 km circle around (100, 0) km; a 5 km threat
    // crosses x = 50 km northwards at 10 m/s from y = −11 km. At the cruise speed the UAV
    // is there at 1440 s, with the threat's centre at y = 3.4 km (it needs 5.5 km); at the
    // top speed at 1200 s (y = 1 km); at the slowest, 1800 s, the threat is at y = 7 km and
    // clear. A mission pays for distance, so slowing down costs no length: the way is the
    // straight one, a little later
    let m = &past_one_threat([50.0, -11.0], [0.0, 10.0]);
    assert!(m.min_separation_km.expect("a moving threat") >= 0.5 - 1e-3);
    let a = m.avoidance.expect("the avoidance cost is reported");
    assert!(a.extra_length_km < 0.05, "extra {} km: the UAV went round", a.extra_length_km);
    // it waited: the threat needs 2.1 km more of its way (210 s) than at the cruise speed
    assert!(a.extra_time_s > 100.0, "extra {} s", a.extra_time_s);
}

#[test]
fn a_crossing_threat_that_only_an_early_slowdown_lets_by_costs_no_way_round() {
    // a 5 km threat crosses x = 50 km northwards at 15 m/s from y = −20 km. The UAV needs
    // 5.53 km from its centre there: at the top speed it is there at 1200 s (centre at y =
    // −2 km), at the cruise speed at 1440 s (1.6 km), at the slowest at 1800 s (7 km): only
    // slowing down lets it by, and only from early on (half the way at the slowest speed
    // leaves 1620 s, y = 4.3 km). The horizons alone, three segments ahead, turned in front
    // of it (0.68 km extra); the timed route past steady threats (`planner::global::timed`)
    // sees the whole crossing and slows down at once
    let m = &past_one_threat([50.0, -20.0], [0.0, 15.0]);
    assert!(m.min_separation_km.expect("a moving threat") >= 0.5 - 1e-3);
    let a = m.avoidance.expect("the avoidance cost is reported");
    assert!(a.extra_length_km < 0.1, "extra {} km: the UAV went round", a.extra_length_km);
    // it waited: at least the 1754 s of the way to x = 50 km at 5 % above the slowest speed
    // against the 1440 s at the cruise speed, less the reference's own time there
    assert!(a.extra_time_s > 250.0, "extra {} s", a.extra_time_s);
}

/// `mixed-1` among threats on random manoeuvres, at seeds where the build before the
/// side-keeping rule (`objective::side`) flew a loop each: it turned back from one side of a
/// manoeuvring threat to pass it on the other. Kept to one side, none loops.
#[test]
fn a_manoeuvring_threat_is_passed_on_one_side_without_turning_back_to_the_other() {
    use uavplan::threat::MotionKind;
    let s = scenario::resolve("mixed-1").expect("preset");
    for seed in [32, 40, 127, 181] {
        let request = Request { seed, threat_motion: MotionKind::RandomManoeuvre, ..Request::default() };
        let checked = mission::plan_checked(&s, &request).expect("planned");
        let m = &checked.result.metrics;
        assert!(checked.result.reached_goal, "seed {seed}: did not arrive");
        assert_eq!(m.collisions, 0, "seed {seed}");
        assert_eq!(m.loops, 0, "seed {seed}: {:?}", checked.result.explanation);
    }
}

/// Presets among threats on random manoeuvres, at seeds where the build before the loop rule
/// (`objective::turn`) flew a loop each: the UAV turned away from a threat that came at it
/// and, once past, carried on the turn through a full circle back onto its route. Each of
/// these flights has a way that completes no loop and keeps every clearance, and takes it.
#[test]
fn a_turn_away_from_a_manoeuvring_threat_is_not_carried_on_into_a_loop() {
    use uavplan::threat::MotionKind;
    for (preset, seeds) in [("dynamic-1", &[489u64, 976, 5416][..]), ("mixed-1", &[1104, 3025, 3209][..])] {
        let s = scenario::resolve(preset).expect("preset");
        for &seed in seeds {
            let request = Request { seed, threat_motion: MotionKind::RandomManoeuvre, ..Request::default() };
            let checked = mission::plan_checked(&s, &request).expect("planned");
            let m = &checked.result.metrics;
            assert!(checked.passed(), "{preset} seed {seed}: the result fails its check");
            assert!(checked.result.reached_goal, "{preset} seed {seed}: did not arrive");
            assert_eq!(m.collisions, 0, "{preset} seed {seed}");
            assert_eq!(m.loops, 0, "{preset} seed {seed}: {:?}", checked.result.explanation);
        }
    }
}
