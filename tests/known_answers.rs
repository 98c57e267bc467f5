//! Through-out on scenes whose best path is known from geometry.

mod common;

use uavplan::planner::Method;
use uavplan::verify::verify;

/// One circle of radius 15 km centred on the straight line from the start to a goal 100 km
/// east: going around costs two tangents plus an arc; crossing costs 30 km of exposure.
fn one_circle(weight: f64) -> uavplan::scenario::Scenario {
    common::paper_scene(
        [100.0, 0.0],
        5.0,
        0.0,
        weight,
        r#"
[[threats]]
kind = "circle"
center_km = [50.0, 0.0]
radius_km = 15.0
"#,
    )
}

/// Length of the shortest path from (0,0) to the arrival circle (centre (100, 0), radius 5)
/// around a circle of radius `r` at (50, 0): tangent from the start, arc, tangent to the
/// arrival circle's nearest point, computed here from the geometry.
fn around_one_circle_km(r: f64) -> f64 {
    let d = 50.0f64; // start to centre
    let tangent = (d * d - r * r).sqrt();
    let alpha = (r / d).asin(); // half-angle seen from the start
    // by symmetry the path touches the circle at its top; the arc spans 2·(π/2 − α) minus the
    // part after the tangent towards the goal, which (the goal being a circle of radius 5 at
    // distance 50 from the centre) leaves from the point of tangency of a line that ends on
    // the arrival circle along the line of centres.
    let d2 = 50.0f64; // centre to goal centre
    // tangent from the circle to the arrival circle: the line tangent to the obstacle that ends
    // on the arrival circle, shortest when it hits the arrival circle's rim head-on: treat
    // the rim point as the end point q and minimise over it numerically
    let mut best = f64::INFINITY;
    for k in 0..=20_000 {
        let a = std::f64::consts::PI * (0.5 + 0.5 * f64::from(k) / 20_000.0); // rim angle from +x
        let q = (100.0 + 5.0 * a.cos(), 5.0 * a.sin());
        let (qx, qy) = (q.0 - 50.0, q.1);
        let dq = qx.hypot(qy);
        if dq <= r {
            continue;
        }
        let beta = (r / dq).asin();
        let phi_q = qy.atan2(qx);
        // tangent point angles: start side at π/2 + ... use the upper tangent points
        let t_start = std::f64::consts::PI - (std::f64::consts::FRAC_PI_2 - alpha); // angle of tangent point from start
        let t_end = phi_q + (std::f64::consts::FRAC_PI_2 - beta);
        let arc = r * (t_start - t_end).max(0.0);
        let len = tangent + arc + (dq * dq - r * r).sqrt();
        best = best.min(len);
    }
    let _ = d2;
    best
}

#[test]
fn high_exposure_weight_goes_around_one_circle_at_the_tangent_arc_length() {
    let s = one_circle(100.0);
    let r = common::plan(&s, Method::ThroughOut);
    assert!(r.reached_goal);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{:#?}", rep.violations);
    assert!(rep.measured.exposure_km < 1e-6, "goes around, exposure {}", rep.measured.exposure_km);
    let exact = around_one_circle_km(15.0);
    let l = rep.measured.length_km;
    assert!(l >= exact - 1e-3, "cannot beat the geometric optimum: {l} < {exact}");
    assert!(l <= exact * 1.01, "within 1 % of the tangent-arc length: {l} vs {exact}");
}

#[test]
fn zero_exposure_weight_flies_straight_through() {
    let s = one_circle(0.0);
    let r = common::plan(&s, Method::ThroughOut);
    assert!(r.reached_goal);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{:#?}", rep.violations);
    assert!((rep.measured.length_km - 95.0).abs() < 0.2, "{}", rep.measured.length_km);
    assert!((rep.measured.exposure_km - 30.0).abs() < 0.1, "{}", rep.measured.exposure_km);
}

#[test]
fn covered_goal_is_entered_across_the_thinnest_cover() {
    // The arrival circle sits inside a 20 km circle, off-centre: the thinnest cover is on the
    // side towards which the arrival circle is pushed, 20 − (8 + 5) = 7 km thick.
    let s = common::paper_scene(
        [80.0, 8.0],
        5.0,
        0.0,
        10.0,
        r#"
[[threats]]
kind = "circle"
center_km = [80.0, 0.0]
radius_km = 20.0
"#,
    );
    let r = common::plan(&s, Method::ThroughOut);
    assert!(r.reached_goal);
    let rep = verify(s.file(), &r);
    assert!(rep.ok(), "{:#?}", rep.violations);
    assert!(rep.measured.exposure_km >= 7.0 - 0.05, "cannot cross less than 7 km: {}", rep.measured.exposure_km);
    assert!(rep.measured.exposure_km <= 7.0 * 1.03, "crosses near the thinnest point: {}", rep.measured.exposure_km);
}
