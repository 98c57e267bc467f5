//! Flown or planned paths: C1 chains of timed quadratic Bézier segments.

pub mod altitude;
pub(crate) mod smooth;

use crate::geometry::{TimedBezier, Vec2, Vec3};
use crate::vehicle::VehicleState;

/// A chain of [`TimedBezier`] segments, each starting where and when the previous one ends.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    segments: Vec<TimedBezier>,
}

/// Kinematic state of a trajectory at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryPoint {
    /// Time, s.
    pub t_s: f64,
    /// Position, m.
    pub position_m: Vec2,
    /// Velocity in the plane, m/s.
    pub velocity_mps: Vec2,
    /// Altitude, m above mean sea level.
    pub altitude_m: f64,
    /// Vertical speed, m/s (positive up).
    pub climb_mps: f64,
}

impl Trajectory {
    /// Empty trajectory.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Trajectory of the given segments (expected to be a C1 chain in time).
    #[must_use]
    pub fn from_segments(segments: Vec<TimedBezier>) -> Self {
        Self { segments }
    }

    /// The path as chords within `tolerance_m` of the curve: `(time, position)` vertices,
    /// each segment's shared end point once.
    #[must_use]
    pub fn flatten(&self, tolerance_m: f64) -> Vec<(f64, Vec2)> {
        let mut out: Vec<(f64, Vec2)> = Vec::new();
        for seg in &self.segments {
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

    /// The path as 3-D chords within `tolerance_m` of the curve, in the plane and in
    /// altitude: `(time, point)` vertices. The chord count of a segment bounds the larger
    /// of its plane and altitude second derivatives (a chord of a quadratic is within
    /// `|B''|/8 · (1/n)²` of it).
    #[must_use]
    pub fn flatten3(&self, tolerance_m: f64) -> Vec<(f64, Vec3)> {
        let mut out: Vec<(f64, Vec3)> = Vec::new();
        for seg in &self.segments {
            let bend = seg.curve.second_deriv().length();
            let z = seg.z_m;
            let bend_z = (2.0 * (z[2] - 2.0 * z[1] + z[0])).abs();
            let n = ((bend.max(bend_z) / (8.0 * tolerance_m.max(1e-9))).sqrt().ceil() as usize).clamp(1, 4096);
            for j in 0..=n {
                if j == 0 && !out.is_empty() {
                    continue;
                }
                let u = j as f64 / n as f64;
                let p = seg.curve.point(u);
                out.push((seg.t0_s + seg.duration_s * u, Vec3::new(p.x, p.y, seg.altitude_m(u))));
            }
        }
        out
    }

    /// Appends a segment.
    pub fn push(&mut self, seg: TimedBezier) {
        self.segments.push(seg);
    }

    /// The segments in order.
    #[must_use]
    pub fn segments(&self) -> &[TimedBezier] {
        &self.segments
    }

    /// Whether there is no segment.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// Time at the start, s (0 when empty).
    #[must_use]
    pub fn start_time_s(&self) -> f64 {
        self.segments.first().map_or(0.0, |s| s.t0_s)
    }

    /// Time at the end, s (0 when empty).
    #[must_use]
    pub fn end_time_s(&self) -> f64 {
        self.segments.last().map_or(0.0, TimedBezier::t1_s)
    }

    /// Total arc length, m.
    #[must_use]
    pub fn length_m(&self) -> f64 {
        // folded from +0: an empty float sum is −0, which prints as "-0.00"
        self.segments.iter().fold(0.0, |acc, s| acc + s.curve.arc_length())
    }

    /// Total arc length in three dimensions, m (the plane's length for a level path).
    #[must_use]
    pub fn length3_m(&self) -> f64 {
        self.segments.iter().fold(0.0, |acc, s| acc + arc_length3(s))
    }

    /// Index of the segment flown at `t_s` (clamped to the ends).
    fn segment_index(&self, t_s: f64) -> usize {
        match self.segments.binary_search_by(|s| s.t0_s.total_cmp(&t_s)) {
            Ok(i) => i,
            Err(0) => 0,
            Err(i) => i - 1,
        }
        .min(self.segments.len().saturating_sub(1))
    }

    /// State at time `t_s`, clamped to the trajectory's time span; `None` when empty.
    #[must_use]
    pub fn at(&self, t_s: f64) -> Option<TrajectoryPoint> {
        if self.segments.is_empty() {
            return None;
        }
        let seg = &self.segments[self.segment_index(t_s)];
        let u = seg.param_at(t_s);
        Some(TrajectoryPoint {
            t_s: t_s.clamp(self.start_time_s(), self.end_time_s()),
            position_m: seg.curve.point(u),
            velocity_mps: seg.velocity(u),
            altitude_m: seg.altitude_m(u),
            climb_mps: seg.climb_rate_mps(u),
        })
    }

    /// States every `step_s` from start to end, the end always included.
    #[must_use]
    pub fn sample(&self, step_s: f64) -> Vec<TrajectoryPoint> {
        let (t0, t1) = (self.start_time_s(), self.end_time_s());
        if self.segments.is_empty() {
            return Vec::new();
        }
        let n = (((t1 - t0) / step_s).floor() as usize).min(10_000_000);
        let mut out: Vec<TrajectoryPoint> = (0..=n).filter_map(|k| self.at(t0 + k as f64 * step_s)).collect();
        if out.last().is_some_and(|p| t1 - p.t_s > 1e-9) {
            out.extend(self.at(t1));
        }
        out
    }

    /// State at the end, as a vehicle state; `None` when empty.
    #[must_use]
    pub fn end_state(&self) -> Option<VehicleState> {
        self.segments.last().map(|s| VehicleState::at(s.curve.p2, s.velocity(1.0), s.z_m[2], s.climb_rate_mps(1.0)))
    }

    /// Drops everything after `t_s`, splitting the segment flown at `t_s`.
    pub fn truncate_at(&mut self, t_s: f64) {
        if self.segments.is_empty() || t_s >= self.end_time_s() {
            return;
        }
        let i = self.segment_index(t_s);
        self.segments.truncate(i + 1);
        let seg = self.segments[i];
        if t_s - seg.t0_s <= 1e-9 {
            self.segments.pop();
        } else {
            self.segments[i] = seg.split_at_time(t_s).0;
        }
    }

    /// Largest velocity jump (m/s) and position gap (m) over all joins: zero for C1.
    #[must_use]
    pub fn max_join_error(&self) -> (f64, f64) {
        self.segments.windows(2).fold((0.0, 0.0), |(dv, dp), w| {
            let (v, p) = w[0].join_error(&w[1]);
            (dv.max(v), dp.max(p))
        })
    }
}

/// Arc length of a segment in three dimensions, m (composite Gauss–Legendre, as the plane's).
fn arc_length3(s: &TimedBezier) -> f64 {
    if s.is_level() {
        return s.curve.arc_length();
    }
    const PIECES: usize = 64;
    // |B'| in 3-D is the square root of a quadratic in u: Simpson's rule per piece is exact
    // to far below a millimetre at this many pieces
    let speed = |u: f64| s.curve.deriv(u).length().hypot(s.climb_rate_mps(u) * s.duration_s);
    let h = 1.0 / PIECES as f64;
    (0..PIECES)
        .map(|k| {
            let (a, b) = (k as f64 * h, (k + 1) as f64 * h);
            h / 6.0 * (speed(a) + 4.0 * speed(0.5 * (a + b)) + speed(b))
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::QuadBezier;
    use approx::assert_relative_eq;

    fn chain() -> Trajectory {
        let a = TimedBezier::new(QuadBezier::line(Vec2::ZERO, Vec2::new(100.0, 0.0)), 0.0, 10.0);
        let b = TimedBezier::new(
            QuadBezier::new(Vec2::new(100.0, 0.0), Vec2::new(150.0, 0.0), Vec2::new(150.0, 50.0)),
            10.0,
            10.0,
        );
        Trajectory::from_segments(vec![a, b])
    }

    #[test]
    fn sampling_covers_both_ends_and_joins_are_c1() {
        let t = chain();
        let s = t.sample(3.0);
        assert_relative_eq!(s[0].t_s, 0.0);
        assert_relative_eq!(s.last().map(|p| p.t_s).unwrap_or(0.0), 20.0);
        assert_eq!(s.len(), 8);
        let (dv, dp) = t.max_join_error();
        assert!(dv < 1e-12 && dp < 1e-12);
        let mid = t.at(15.0).expect("non-empty");
        assert!(mid.position_m.x > 100.0 && mid.position_m.y > 0.0);
    }

    #[test]
    fn truncation_keeps_the_flown_part() {
        let mut t = chain();
        let before = t.at(12.5).expect("non-empty");
        t.truncate_at(12.5);
        assert_relative_eq!(t.end_time_s(), 12.5);
        let end = t.end_state().expect("non-empty");
        assert!((end.position_m - before.position_m).length() < 1e-9);
        assert!((end.velocity_mps - before.velocity_mps).length() < 1e-9);
    }
}
