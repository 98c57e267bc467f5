//! Mission metrics of a flown trajectory, computed exactly from its segments.
//!
//! Exposure is measured on the trajectory flattened to chords within
//! [`FLATTEN_TOLERANCE_M`] of the curve, each chord clipped exactly against every threat, so
//! the only error is the chord's distance from the curve.

use crate::scenario::Scenario;
use crate::sim::SimRecord;
pub use crate::threat::{Crossing, DEPTH_SPACING_M, crossings};
use crate::trajectory::Trajectory;

/// Largest distance between the flattened polyline and the curve, m.
pub const FLATTEN_TOLERANCE_M: f64 = 0.25;

/// Heading change that makes a loop, rad: a full turn, less half a degree for rounding (the
/// planner's own rule, [`crate::objective::turn`], keeps loops a last resort by the same).
pub const LOOP_TURN_RAD: f64 = crate::objective::turn::FULL_TURN_RAD;
/// Longest time a loop's full turn may take, s ("a full 360° within a few minutes"). At the
/// paper's vehicle's tightest turn a circle takes under a minute; going round a 5 km threat
/// at a kilometre's distance takes eighteen, and is not a loop.
pub const LOOP_WINDOW_S: f64 = crate::objective::turn::LOOP_WINDOW_S;
/// Spacing of the heading samples the loop count reads, s (a segment's own ends are always
/// sampled).
pub const LOOP_SAMPLE_S: f64 = 1.0;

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
    /// Vertical extremes and clearance, where altitude is planned.
    pub vertical: Option<vertical::VerticalMetrics>,
    /// What each radar saw of the path.
    pub radars: Vec<vertical::RadarSight>,
    /// Loops flown: the `(start, end)` times of each full turn of the heading within
    /// [`LOOP_WINDOW_S`] ([`loop_times`]).
    pub loops: Vec<(f64, f64)>,
    /// What avoiding the moving threats cost, where the scene has some and the reference
    /// flight was planned (`mission::plan_checked` does; [`evaluate`] alone leaves it `None`).
    pub avoidance: Option<AvoidanceCost>,
}

/// What avoiding the moving threats cost a flight: its length and time against the same
/// method's flight of the same scene without its moving threats (the *reference flight*).
///
/// Positive is a cost. The extra time can be negative where the avoidance sped up, and the
/// extra length where the reference flight, a chain of local solves, was itself longer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvoidanceCost {
    /// Flown length less the reference flight's, m.
    pub extra_length_m: f64,
    /// Flight time less the reference flight's, s.
    pub extra_time_s: f64,
    /// Length of the reference flight, m.
    pub reference_length_m: f64,
    /// Flight time of the reference flight, s.
    pub reference_flight_time_s: f64,
}

impl AvoidanceCost {
    /// The cost of `flown` against `reference`, the metrics of the reference flight.
    #[must_use]
    pub fn between(flown: &Metrics, reference: &Metrics) -> Self {
        Self {
            extra_length_m: flown.length_m - reference.length_m,
            extra_time_s: flown.flight_time_s - reference.flight_time_s,
            reference_length_m: reference.length_m,
            reference_flight_time_s: reference.flight_time_s,
        }
    }
}

/// The heading along `trajectory`, unwrapped (continuous, in rad, counter-clockwise
/// positive): `(t_s, heading)` at every segment's ends and at most [`LOOP_SAMPLE_S`] apart
/// within segments.
///
/// The tangent of a quadratic Bézier, `B'(u)`, is linear in `u`, so its direction sweeps
/// less than half a turn over a segment and monotonically: the angle from the segment's
/// first tangent to any later one is the plain signed angle between the two, with no
/// ambiguity of whole turns. Between segments the heading changes by the signed angle
/// between the two tangents (0 for a C1 chain).
#[must_use]
pub fn heading_track(trajectory: &Trajectory) -> Vec<(f64, f64)> {
    let angle = |a: crate::geometry::Vec2, b: crate::geometry::Vec2| a.perp_dot(b).atan2(a.dot(b));
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut last_tangent: Option<crate::geometry::Vec2> = None;
    let mut heading = 0.0;
    for seg in trajectory.segments() {
        let d0 = seg.curve.deriv(0.0);
        heading = match last_tangent {
            Some(prev) => heading + angle(prev, d0),
            None => d0.y.atan2(d0.x),
        };
        let base = heading;
        let n = ((seg.duration_s / LOOP_SAMPLE_S).ceil() as usize).clamp(1, 100_000);
        let first = usize::from(!out.is_empty() && last_tangent.is_some());
        for k in first..=n {
            let u = k as f64 / n as f64;
            let h = base + angle(d0, seg.curve.deriv(u));
            out.push((seg.t0_s + u * seg.duration_s, h));
        }
        heading = base + angle(d0, seg.curve.deriv(1.0));
        last_tangent = Some(seg.curve.deriv(1.0));
    }
    out
}

/// The loops flown along `trajectory`: each stretch in which the heading turns by a full
/// turn ([`LOOP_TURN_RAD`]) one way within [`LOOP_WINDOW_S`], as `(start, end)` times.
///
/// The stretches are found in time order and do not overlap: after a loop ends, the next
/// one is looked for from there on, so two full turns in a row count two. An S-turn, or
/// weaving either way, nets out and counts none; going round a threat in a wide arc takes
/// longer than the window and counts none.
#[must_use]
pub fn loop_times(trajectory: &Trajectory) -> Vec<(f64, f64)> {
    let track = heading_track(trajectory);
    crate::objective::turn::full_turns(&track).into_iter().map(|(j, k)| (track[j].0, track[k].0)).collect()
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
    if scenario.plans_altitude() {
        return vertical::evaluate(scenario, record);
    }
    let field = scenario.static_field();
    let traj = &record.trajectory;
    let poly = traj.flatten(FLATTEN_TOLERANCE_M);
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
        vertical: None,
        radars: Vec::new(),
        loops: loop_times(traj),
        avoidance: None,
    }
}

/// The flown path in three dimensions: metrics where altitude is planned.
pub mod vertical {
    use super::{Crossing, DEPTH_SPACING_M, FLATTEN_TOLERANCE_M, Metrics, kinematics};
    use crate::geometry::Vec3;
    use crate::scenario::{Scenario, ThreatSpec};
    use crate::sim::SimRecord;
    use crate::terrain::Terrain;
    use crate::threat::{Intervals, Radar, RadarMask, Visibility, Volume};
    use crate::trajectory::Trajectory;

    /// Spacing of the checks of the ground under the path, m.
    pub const CLEARANCE_SPACING_M: f64 = 20.0;
    /// Spacing of the line-of-sight tests along the path, m (a change of visibility between
    /// two is found to [`SIGHT_TOLERANCE_M`] by bisection).
    pub const SIGHT_SPACING_M: f64 = 25.0;
    /// How exactly the ends of a radar's exposure are found along the path, m.
    pub const SIGHT_TOLERANCE_M: f64 = 0.5;

    /// Vertical extremes of the path.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct VerticalMetrics {
        /// Least height above the terrain over the path, m (`None` without terrain).
        pub min_clearance_m: Option<f64>,
        /// Fastest climb, m/s.
        pub climb_max_mps: f64,
        /// Fastest descent, m/s (negative down).
        pub descent_max_mps: f64,
        /// Lowest altitude flown, m.
        pub altitude_min_m: f64,
        /// Highest altitude flown, m.
        pub altitude_max_m: f64,
    }

    /// What a radar saw of the path, by 3-D length flown within its range.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct RadarSight {
        /// Threat id.
        pub threat: usize,
        /// Seen, m.
        pub seen_m: f64,
        /// Hidden by the terrain, m.
        pub masked_m: f64,
        /// Below the radar's horizon (the Earth's bulge), m.
        pub below_horizon_m: f64,
        /// Below its lowest elevation or outside its altitude band, m.
        pub outside_m: f64,
    }

    /// Depth of a point inside a prism: the least way out, sideways, down or up.
    fn prism_depth(v: &Volume, p: Vec3) -> f64 {
        match v {
            Volume::Prism { shape, floor_m, ceiling_m } => {
                shape.depth_m(p.truncate()).min(p.z - floor_m).min(ceiling_m - p.z).max(0.0)
            }
            Volume::Radar(_) => 0.0,
        }
    }

    /// Stretches of a 3-D polyline inside each prism.
    fn prism_crossings(volumes: &[(usize, Volume)], poly: &[(f64, Vec3)]) -> Vec<Crossing> {
        let mut out = Vec::new();
        let mut scratch = Intervals::new();
        let mut inside = Vec::new();
        for (id, v) in volumes {
            if !matches!(v, Volume::Prism { .. }) {
                continue;
            }
            let bbox = v.footprint_box();
            let mut open: Option<Crossing> = None;
            for w in poly.windows(2) {
                let ((ta, a), (tb, b)) = (w[0], w[1]);
                inside.clear();
                if bbox.intersects(&crate::geometry::Aabb::from_corners(a.truncate(), b.truncate())) {
                    v.inside(a, b, &mut scratch, &mut inside);
                }
                let len = a.distance(b);
                for iv in &inside {
                    let enter = ta + iv.t0 * (tb - ta);
                    let exit = ta + iv.t1 * (tb - ta);
                    let piece_m = (iv.t1 - iv.t0) * len;
                    let n = ((piece_m / DEPTH_SPACING_M).ceil() as usize).clamp(8, 20_000);
                    let depth = (0..=n)
                        .map(|q| prism_depth(v, a.lerp(b, iv.t0 + (iv.t1 - iv.t0) * q as f64 / n as f64)))
                        .fold(0.0f64, f64::max);
                    match &mut open {
                        Some(c) if iv.t0 <= 1e-12 && (c.exit_t_s - enter).abs() <= 1e-6 => {
                            c.exit_t_s = exit;
                            c.exposure_m += piece_m;
                            c.max_depth_m = c.max_depth_m.max(depth);
                        }
                        _ => {
                            out.extend(open.take());
                            open = Some(Crossing {
                                threat: *id,
                                enter_t_s: enter,
                                exit_t_s: exit,
                                exposure_m: piece_m,
                                max_depth_m: depth,
                            });
                        }
                    }
                }
            }
            out.extend(open);
        }
        out
    }

    /// The line-of-sight march's step for `terrain`, m: half a pixel, at most 30 m.
    #[must_use]
    pub fn sight_step_m(terrain: Option<&Terrain>) -> f64 {
        terrain.map_or(30.0, |t| (0.5 * t.meters_per_pixel()).clamp(2.0, 30.0))
    }

    /// What `radar` sees of the polyline, by its exact line of sight over `terrain`: the
    /// stretches it sees (as crossings) and the lengths by why it does not.
    fn radar_sight(
        id: usize,
        radar: &Radar,
        terrain: Option<&Terrain>,
        mask: Option<&RadarMask>,
        poly: &[(f64, Vec3)],
    ) -> (Vec<Crossing>, RadarSight) {
        let step = sight_step_m(terrain);
        // one plane-to-pixel map for every line of sight: the site and the path within range
        let reach = radar.range_m();
        let region = poly
            .iter()
            .map(|(_, q)| q.truncate())
            .filter(|q| q.distance(radar.center_m()) <= reach + SIGHT_SPACING_M)
            .fold(crate::geometry::Aabb::from_points([radar.center_m()]), crate::geometry::Aabb::including);
        let map = terrain.map(|t| t.plane_map(&region.inflated(SIGHT_SPACING_M)));
        let mut sight = RadarSight { threat: id, seen_m: 0.0, masked_m: 0.0, below_horizon_m: 0.0, outside_m: 0.0 };
        // the planner's surface lies below the exact one: under it, no march is needed
        let vis = |p: Vec3| {
            let hidden_below = mask.map_or(f64::NEG_INFINITY, |m| m.lowest_seen_m(p.truncate()).0);
            radar.visibility_above(p.truncate(), p.z, terrain, map.as_ref(), step, hidden_below)
        };
        let mut out: Vec<Crossing> = Vec::new();
        let mut open: Option<Crossing> = None;
        for w in poly.windows(2) {
            let ((ta, a), (tb, b)) = (w[0], w[1]);
            let len = a.distance(b);
            // a chord wholly beyond the range in the plane is out of range
            let near = crate::geometry::point_segment_distance(radar.center_m(), a.truncate(), b.truncate());
            if near > reach || len <= 0.0 {
                continue;
            }
            let n = ((len / SIGHT_SPACING_M).ceil() as usize).max(1);
            let mut u0 = 0.0;
            let mut v0 = vis(a);
            for k in 1..=n {
                let u1 = k as f64 / n as f64;
                let v1 = vis(a.lerp(b, u1));
                // the change of visibility between two samples, by bisection
                let cut = if v1 == v0 {
                    u1
                } else {
                    let (mut lo, mut hi) = (u0, u1);
                    while (hi - lo) * len > SIGHT_TOLERANCE_M {
                        let mid = 0.5 * (lo + hi);
                        if vis(a.lerp(b, mid)) == v0 {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    0.5 * (lo + hi)
                };
                let piece = (cut - u0) * len;
                match v0 {
                    Visibility::Seen => {
                        let (t0, t1) = (ta + u0 * (tb - ta), ta + cut * (tb - ta));
                        sight.seen_m += piece;
                        match &mut open {
                            Some(c) if (c.exit_t_s - t0).abs() <= 1e-6 => {
                                c.exit_t_s = t1;
                                c.exposure_m += piece;
                            }
                            _ => {
                                out.extend(open.take());
                                open = Some(Crossing {
                                    threat: id,
                                    enter_t_s: t0,
                                    exit_t_s: t1,
                                    exposure_m: piece,
                                    max_depth_m: 0.0,
                                });
                            }
                        }
                    }
                    Visibility::Masked => sight.masked_m += piece,
                    Visibility::BelowHorizon => sight.below_horizon_m += piece,
                    Visibility::BelowElevation | Visibility::OutsideBand => sight.outside_m += piece,
                    Visibility::OutOfRange => {}
                }
                // the rest of the step, after the change
                if cut < u1 {
                    let rest = (u1 - cut) * len;
                    if v1 == Visibility::Seen {
                        let (t0, t1) = (ta + cut * (tb - ta), ta + u1 * (tb - ta));
                        sight.seen_m += rest;
                        out.extend(open.take());
                        open = Some(Crossing {
                            threat: id,
                            enter_t_s: t0,
                            exit_t_s: t1,
                            exposure_m: rest,
                            max_depth_m: 0.0,
                        });
                    } else {
                        match v1 {
                            Visibility::Masked => sight.masked_m += rest,
                            Visibility::BelowHorizon => sight.below_horizon_m += rest,
                            Visibility::BelowElevation | Visibility::OutsideBand => sight.outside_m += rest,
                            _ => {}
                        }
                        out.extend(open.take());
                    }
                }
                u0 = u1;
                v0 = v1;
            }
        }
        out.extend(open);
        (out, sight)
    }

    /// Vertical extremes of the path and its least clearance over `terrain`.
    fn vertical_metrics(scenario: &Scenario, trajectory: &Trajectory, poly: &[(f64, Vec3)]) -> VerticalMetrics {
        let mut m = VerticalMetrics {
            min_clearance_m: None,
            climb_max_mps: 0.0,
            descent_max_mps: 0.0,
            altitude_min_m: scenario.start.altitude_m,
            altitude_max_m: scenario.start.altitude_m,
        };
        for s in trajectory.segments() {
            for u in [0.0, 1.0] {
                let vz = s.climb_rate_mps(u);
                m.climb_max_mps = m.climb_max_mps.max(vz);
                m.descent_max_mps = m.descent_max_mps.min(vz);
            }
            // altitude extremes: the ends, and the vertex of the parabola inside
            let z = s.z_m;
            let (az, cz) = (2.0 * (z[1] - z[0]), 2.0 * (z[2] - 2.0 * z[1] + z[0]));
            let mut us = vec![0.0, 1.0];
            if cz != 0.0 && (-az / cz) > 0.0 && (-az / cz) < 1.0 {
                us.push(-az / cz);
            }
            for u in us {
                m.altitude_min_m = m.altitude_min_m.min(s.altitude_m(u));
                m.altitude_max_m = m.altitude_max_m.max(s.altitude_m(u));
            }
        }
        if let Some(t) = &scenario.terrain {
            let mut least = f64::INFINITY;
            let mut ground = Vec::new();
            for w in poly.windows(2) {
                let (a, b) = (w[0].1, w[1].1);
                let n = ((a.truncate().distance(b.truncate()) / CLEARANCE_SPACING_M).ceil() as usize).max(1);
                t.profile_m(a.truncate(), b.truncate(), n, &mut ground);
                for (k, g) in ground.iter().enumerate() {
                    let z = a.z + (b.z - a.z) * k as f64 / n as f64;
                    if g.is_finite() {
                        least = least.min(z - g);
                    }
                }
            }
            if poly.len() == 1 {
                if let Some(g) = t.height_m(poly[0].1.truncate()) {
                    least = poly[0].1.z - g;
                }
            }
            m.min_clearance_m = least.is_finite().then_some(least);
        }
        m
    }

    /// All metrics of a run where altitude is planned: 3-D length, exposure inside prisms by
    /// 3-D clipping and to radars by their exact line of sight, the vertical extremes and the
    /// clearance over the terrain.
    #[must_use]
    pub fn evaluate(scenario: &Scenario, record: &SimRecord) -> Metrics {
        let traj = &record.trajectory;
        let poly = traj.flatten3(FLATTEN_TOLERANCE_M);
        let volumes: Vec<(usize, Volume)> = scenario.airspace().map(|a| a.volumes().to_vec()).unwrap_or_default();
        let mut crossings = prism_crossings(&volumes, &poly);
        let mut radars = Vec::new();
        for (id, t) in scenario.threats.iter().enumerate() {
            if let ThreatSpec::Radar { radar, .. } = t {
                let mask = volumes.iter().find_map(|(i, v)| match v {
                    Volume::Radar(m) if *i == id => Some(m.as_ref()),
                    _ => None,
                });
                let (c, sight) = radar_sight(id, radar, scenario.terrain.as_ref(), mask, &poly);
                crossings.extend(c);
                radars.push(sight);
            }
        }
        crossings.sort_by(|a, b| a.enter_t_s.total_cmp(&b.enter_t_s));
        let exposure_m = crossings.iter().fold(0.0, |acc, c| acc + c.exposure_m);
        let length_m = traj.length3_m();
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
            vertical: Some(vertical_metrics(scenario, traj, &poly)),
            radars,
            loops: super::loop_times(traj),
            avoidance: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{QuadBezier, TimedBezier, Vec2, rotate};

    /// A C1 chain from the origin heading east at `speed_mps`: each `(turn_rad, length_m)`
    /// is a circular arc of that turn (straight for 0) approximated by quadratic Béziers of
    /// at most 30° each, whose control point lies on both end tangents.
    fn path(speed_mps: f64, pieces: &[(f64, f64)]) -> Trajectory {
        let mut segs = Vec::new();
        let (mut p, mut h, mut t) = (Vec2::ZERO, Vec2::X, 0.0);
        for &(turn, length) in pieces {
            if turn == 0.0 {
                let q = p + length * h;
                segs.push(TimedBezier::new(QuadBezier::line(p, q), t, length / speed_mps));
                (p, t) = (q, t + length / speed_mps);
                continue;
            }
            let n = (turn.abs() / 30f64.to_radians()).ceil() as usize;
            let step = turn / n as f64;
            let radius = length / turn.abs();
            for _ in 0..n {
                let leg = radius * (0.5 * step.abs()).tan();
                let corner = p + leg * h;
                h = rotate(h, step);
                let q = corner + leg * h;
                let d = radius * step.abs() / speed_mps;
                segs.push(TimedBezier::new(QuadBezier::new(p, corner, q), t, d));
                (p, t) = (q, t + d);
            }
        }
        Trajectory::from_segments(segs)
    }

    const TURN: f64 = std::f64::consts::TAU;

    #[test]
    fn one_full_circle_counts_one_loop() {
        // 10 km east, a full circle of 1 km radius to the left (180 s at 35 m/s), 10 km on
        let t = path(35.0, &[(0.0, 10_000.0), (TURN, TURN * 1_000.0), (0.0, 10_000.0)]);
        let loops = loop_times(&t);
        assert_eq!(loops.len(), 1, "{loops:?}");
        // found inside the circle's time span (it starts after 10 km, 286 s in)
        let (a, b) = loops[0];
        let circle = (10_000.0 / 35.0, (10_000.0 + TURN * 1_000.0) / 35.0);
        assert!(a >= circle.0 - 1.0 && b <= circle.1 + 1.0, "{loops:?} vs {circle:?}");
        // to the right as well
        assert_eq!(loop_times(&path(35.0, &[(0.0, 5_000.0), (-TURN, TURN * 800.0)])).len(), 1);
    }

    #[test]
    fn two_circles_in_a_row_count_two() {
        let t = path(35.0, &[(0.0, 5_000.0), (2.0 * TURN, 2.0 * TURN * 600.0), (0.0, 5_000.0)]);
        assert_eq!(loop_times(&t).len(), 2);
    }

    #[test]
    fn s_turns_and_weaving_count_none() {
        // left 90°, right 180°, left 90°: back on the first heading, no loop
        let s = path(35.0, &[(TURN / 4.0, 1_500.0), (-TURN / 2.0, 3_000.0), (TURN / 4.0, 1_500.0), (0.0, 5_000.0)]);
        assert!(loop_times(&s).is_empty());
        // weaving ±120° for half an hour turns 8 full turns' worth of heading, none of it net
        let mut weave = Vec::new();
        for _ in 0..10 {
            weave.extend([(TURN / 3.0, 2_000.0), (-TURN / 3.0, 2_000.0)]);
        }
        assert!(loop_times(&path(35.0, &weave)).is_empty());
        // three quarters of a turn is not a loop either
        assert!(loop_times(&path(35.0, &[(0.75 * TURN, 4_000.0)])).is_empty());
    }

    #[test]
    fn a_full_turn_slower_than_the_window_is_no_loop() {
        // round a 5 km threat at 6 km: 38 km of arc, 18 minutes at 35 m/s
        let wide = path(35.0, &[(TURN, TURN * 6_000.0)]);
        assert!(wide.end_time_s() > 3.0 * LOOP_WINDOW_S);
        assert!(loop_times(&wide).is_empty());
        // the same circle flown fast enough, 1.2 km round in under the window, is one
        let tight = path(35.0, &[(TURN, TURN * 1_200.0)]);
        assert!(tight.end_time_s() < LOOP_WINDOW_S);
        assert_eq!(loop_times(&tight).len(), 1);
    }

    #[test]
    fn the_heading_track_is_continuous_and_exact_at_the_ends() {
        // two and a half turns left: the unwrapped heading ends 5π above where it began
        let t = path(35.0, &[(2.5 * TURN, 2.5 * TURN * 700.0)]);
        let track = heading_track(&t);
        let (first, last) = (track[0].1, track[track.len() - 1].1);
        assert!(first.abs() < 1e-12);
        assert!((last - first - 2.5 * TURN).abs() < 1e-9, "{}", last - first);
        assert!(track.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-12 && w[1].0 > w[0].0));
        assert!(track.windows(2).all(|w| w[1].0 - w[0].0 <= LOOP_SAMPLE_S + 1e-9));
    }
}
