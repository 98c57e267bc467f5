//! Mission metrics of a flown trajectory, computed exactly from its segments.
//!
//! Exposure is measured on the trajectory flattened to chords within
//! [`FLATTEN_TOLERANCE_M`] of the curve, each chord clipped exactly against every threat, so
//! the only error is the chord's distance from the curve.

use crate::geometry::Vec2;
use crate::scenario::Scenario;
use crate::sim::SimRecord;
use crate::threat::{Intervals, ThreatField};
use crate::trajectory::Trajectory;

/// Largest distance between the flattened polyline and the curve, m.
pub const FLATTEN_TOLERANCE_M: f64 = 0.25;

/// Largest spacing of the points where the depth of a crossing is measured, m.
pub const DEPTH_SPACING_M: f64 = 5.0;
/// Most depth samples on one chord's piece inside a threat.
const DEPTH_SAMPLES_MAX: usize = 20_000;

/// One stretch of the path inside one static threat.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// Threat id (index in the scenario's threat list).
    pub threat: usize,
    /// Time of entry, s.
    pub enter_t_s: f64,
    /// Time of exit (or of the end of the path), s.
    pub exit_t_s: f64,
    /// Length flown inside, m.
    pub exposure_m: f64,
    /// Deepest penetration, m.
    pub max_depth_m: f64,
}

/// Extremes of the vehicle's kinematics over the path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    /// Slowest speed, m/s.
    pub speed_min_mps: f64,
    /// Fastest speed, m/s.
    pub speed_max_mps: f64,
    /// Strongest deceleration (most negative tangential acceleration), m/s².
    pub accel_tangential_min_mps2: f64,
    /// Strongest tangential acceleration, m/s².
    pub accel_tangential_max_mps2: f64,
    /// Largest acceleration magnitude, m/s².
    pub accel_magnitude_max_mps2: f64,
    /// Largest lateral acceleration, m/s².
    pub accel_lateral_max_mps2: f64,
    /// Largest turn rate relative to the bank limit at the speed flown (≤ 1 is within it).
    pub turn_rate_ratio_max: f64,
    /// Largest velocity jump at a join, m/s (0 for C1).
    pub join_velocity_error_mps: f64,
    /// Largest position gap at a join, m.
    pub join_position_error_m: f64,
}

/// Metrics of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// Flown length, m.
    pub length_m: f64,
    /// Length inside static threats, summed over threats, m.
    pub exposure_m: f64,
    /// Deepest penetration into a static threat, m.
    pub max_depth_m: f64,
    /// Flight time, s.
    pub flight_time_s: f64,
    /// Mission cost `C = L + λ·E`, m.
    pub cost_m: f64,
    /// Stretches inside static threats.
    pub crossings: Vec<Crossing>,
    /// Kinematic extremes.
    pub kinematics: Kinematics,
    /// Moving threats entered.
    pub collisions: usize,
    /// Smallest distance to a moving threat's edge, m (negative inside).
    pub min_separation_m: Option<f64>,
}

/// Flattened trajectory: `(time, position)` vertices.
#[must_use]
pub fn flatten(trajectory: &Trajectory, tolerance_m: f64) -> Vec<(f64, Vec2)> {
    let mut out: Vec<(f64, Vec2)> = Vec::new();
    for seg in trajectory.segments() {
        let pts = seg.curve.flatten(tolerance_m);
        let n = pts.len().saturating_sub(1).max(1);
        for (j, p) in pts.into_iter().enumerate() {
            if j == 0 && !out.is_empty() {
                continue;
            }
            out.push((seg.t0_s + seg.duration_s * j as f64 / n as f64, p));
        }
    }
    out
}

/// Stretches of a polyline inside each static threat.
#[must_use]
pub fn crossings(field: &ThreatField, polyline: &[(f64, Vec2)]) -> Vec<Crossing> {
    let mut out: Vec<Crossing> = Vec::new();
    let mut iv = Intervals::new();
    for k in 0..field.len() {
        let shape = field.shape(k);
        let bbox = field.bounding_box(k);
        let mut open: Option<Crossing> = None;
        for w in polyline.windows(2) {
            let ((ta, a), (tb, b)) = (w[0], w[1]);
            iv.clear();
            if bbox.intersects(&crate::geometry::Aabb::from_corners(a, b)) {
                shape.inside_intervals(a, b, &mut iv);
            }
            let len = a.distance(b);
            for (t0, t1) in iv.iter() {
                let enter = ta + t0 * (tb - ta);
                let exit = ta + t1 * (tb - ta);
                // depth: the deepest point of the piece, sampled every DEPTH_SPACING_M at
                // most. Depth is 1-Lipschitz, so this is within half a spacing of the truth;
                // a fixed handful of points per chord was not, as chords of straight flight
                // are kilometres long and the deepest point of a polygon lies anywhere.
                let piece_m = (t1 - t0) * len;
                let n = ((piece_m / DEPTH_SPACING_M).ceil() as usize).clamp(8, DEPTH_SAMPLES_MAX);
                let mut depth = 0.0f64;
                for q in 0..=n {
                    let u = t0 + (t1 - t0) * q as f64 / n as f64;
                    depth = depth.max(shape.depth_m(a.lerp(b, u)));
                }
                match &mut open {
                    Some(c) if t0 <= 1e-12 && (c.exit_t_s - enter).abs() <= 1e-6 => {
                        c.exit_t_s = exit;
                        c.exposure_m += (t1 - t0) * len;
                        c.max_depth_m = c.max_depth_m.max(depth);
                    }
                    _ => {
                        if let Some(c) = open.take() {
                            out.push(c);
                        }
                        open = Some(Crossing {
                            threat: field.id(k),
                            enter_t_s: enter,
                            exit_t_s: exit,
                            exposure_m: (t1 - t0) * len,
                            max_depth_m: depth,
                        });
                    }
                }
            }
        }
        out.extend(open);
    }
    out.sort_by(|a, b| a.enter_t_s.total_cmp(&b.enter_t_s));
    out
}

/// Kinematic extremes of a trajectory, exact per segment (speed extremes analytically,
/// accelerations at the points where they peak), against `scenario`'s limits.
#[must_use]
pub fn kinematics(scenario: &Scenario, trajectory: &Trajectory) -> Kinematics {
    let l = &scenario.vehicle;
    let mut k = Kinematics {
        speed_min_mps: f64::INFINITY,
        speed_max_mps: 0.0,
        accel_tangential_min_mps2: 0.0,
        accel_tangential_max_mps2: 0.0,
        ..Kinematics::default()
    };
    for seg in trajectory.segments() {
        let (m, u_min) = seg.curve.min_deriv_sq();
        k.speed_min_mps = k.speed_min_mps.min(m.sqrt() / seg.duration_s);
        k.speed_max_mps = k.speed_max_mps.max(seg.speed(0.0)).max(seg.speed(1.0));
        k.accel_tangential_min_mps2 = k.accel_tangential_min_mps2.min(seg.tangential_accel(0.0));
        k.accel_tangential_max_mps2 = k.accel_tangential_max_mps2.max(seg.tangential_accel(1.0));
        k.accel_magnitude_max_mps2 = k.accel_magnitude_max_mps2.max(seg.acceleration().length());
        let lat = seg.lateral_accel(u_min).abs();
        k.accel_lateral_max_mps2 = k.accel_lateral_max_mps2.max(lat);
        // turn rate over its bank limit g·tanφ/v equals lateral accel over g·tanφ
        k.turn_rate_ratio_max = k.turn_rate_ratio_max.max(lat / l.lateral_accel_max_mps2());
    }
    if trajectory.is_empty() {
        // nothing flown: the vehicle is still at its start state
        k.speed_min_mps = scenario.start.speed_mps();
        k.speed_max_mps = scenario.start.speed_mps();
    }
    let (dv, dp) = trajectory.max_join_error();
    k.join_velocity_error_mps = dv;
    k.join_position_error_m = dp;
    k
}

/// All metrics of a run.
#[must_use]
pub fn evaluate(scenario: &Scenario, record: &SimRecord) -> Metrics {
    let field = scenario.static_field();
    let traj = &record.trajectory;
    let poly = flatten(traj, FLATTEN_TOLERANCE_M);
    let crossings = crossings(&field, &poly);
    // folded from +0 (an empty `sum` of floats is −0, which prints as "-0.00")
    let exposure_m = crossings.iter().fold(0.0, |acc, c| acc + c.exposure_m);
    let length_m = traj.length_m();
    Metrics {
        length_m,
        exposure_m,
        max_depth_m: crossings.iter().map(|c| c.max_depth_m).fold(0.0, f64::max),
        flight_time_s: traj.end_time_s() - traj.start_time_s(),
        cost_m: length_m + scenario.planner.exposure_weight * exposure_m,
        crossings,
        kinematics: kinematics(scenario, traj),
        collisions: record.collisions.len(),
        min_separation_m: record.min_separation_m,
    }
}
