//! From a planned polyline to a flyable C1 chain of timed quadratic Bézier segments.
//!
//! The flight starts with a turn from the start heading onto the first leg (an arc of the
//! turning circle, then the leg as its tangent: a Dubins "CS" connection) and then flies the
//! polyline with every corner rounded by a fillet of radius `R` tangent to both legs. An arc
//! of angle `ψ` is flown as pieces of at most [`MAX_PIECE_RAD`] each, every piece the quadratic
//! Bézier whose control point is the intersection of the arc's end tangents; a small corner is
//! one such piece with the corner vertex itself as its control point.
//!
//! # Why the result is within the vehicle limits
//! A piece of angle `φ` with tangent length `L = R·tan(φ/2)`, flown in `T = 2L/v`, starts and
//! ends at speed `v` along the tangents (so the chain is C1), dips to `v·cos(φ/2)` at its middle
//! and has the constant acceleration `|a| = v²·cos(φ/2)/R`. With `R ≥ v²/a_lat` (`a_lat` the
//! tighter of `g·tan φ_bank` and the acceleration-magnitude bound) the whole acceleration, its
//! lateral part and its tangential part (`|a|·sin(φ/2)`) stay within the limits; the piece
//! angle is kept small enough that the dip stays above the minimum speed. Straight legs are
//! flown at constant speed, except one, long enough, on which the speed ramps from the start
//! speed to the cruise speed at half the allowed acceleration.
//!
//! # Why it keeps clear
//! A fillet lies in the triangle of its two tangent points and the corner, which is within
//! the cut length `R·tan(θ/2)` of the corner; the quadratic pieces lie outside the arc they
//! approximate but inside that triangle. The planner checks every finished chain against the
//! exact threat shapes and the vehicle limits anyway (see `planner::baseline`).

use crate::geometry::{QuadBezier, TimedBezier, Vec2};
use std::f64::consts::PI;

/// Largest angle of one arc piece, rad (6°).
pub(crate) const MAX_PIECE_RAD: f64 = 6.0 * PI / 180.0;

/// Corners turning less than this are dropped (their cut would be a fraction of a millimetre).
const MIN_TURN_RAD: f64 = 1e-5;

/// Shortest straight kept between two fillets, m; shorter ones are merged away.
const MIN_STRAIGHT_M: f64 = 0.5;

/// Largest corner a fillet may round, rad.
const MAX_CORNER_RAD: f64 = 175.0 * PI / 180.0;

/// How the chain is flown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Flight {
    /// Speed at the start, m/s.
    pub start_speed_mps: f64,
    /// Speed after the ramp, m/s.
    pub cruise_speed_mps: f64,
    /// Minimum speed of the vehicle, m/s.
    pub speed_min_mps: f64,
    /// Radius of every arc and fillet, m.
    pub radius_m: f64,
    /// Acceleration of the speed ramp, m/s² (its sign is taken from the speed change).
    pub ramp_accel_mps2: f64,
}

impl Flight {
    /// Largest piece angle at `speed_mps`: at most 6°, and small enough that the speed dip
    /// `v·cos(φ/2)` stays above the minimum speed.
    fn max_piece_rad(&self, speed_mps: f64) -> f64 {
        let ratio = (self.speed_min_mps / speed_mps).min(1.0);
        (2.0 * ratio.acos()).clamp(PI / 180.0, MAX_PIECE_RAD)
    }
}

/// The turn at the start: the circle, the turning sense and the angle swept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StartTurn {
    /// Centre of the turning circle, m.
    pub center: Vec2,
    /// `+1` counter-clockwise (left), `−1` clockwise (right).
    pub side: f64,
    /// Angle swept, rad, in `[0, 2π)`.
    pub swept_rad: f64,
    /// Where the turn ends and the first leg begins, m.
    pub exit: Vec2,
}

impl StartTurn {
    /// Length of the turn, m.
    pub fn length_m(&self, radius_m: f64) -> f64 {
        radius_m * self.swept_rad
    }

    /// Points along the turn, at most 2° apart, both ends included.
    pub fn points(&self, start: Vec2) -> Vec<Vec2> {
        let n = ((self.swept_rad / 2f64.to_radians()).ceil() as usize).max(1);
        let a0 = heading(start - self.center);
        let r = start.distance(self.center);
        (0..=n)
            .map(|k| {
                let a = a0 + self.side * self.swept_rad * k as f64 / n as f64;
                self.center + r * Vec2::new(a.cos(), a.sin())
            })
            .collect()
    }
}

fn heading(v: Vec2) -> f64 {
    v.y.atan2(v.x)
}

/// The turn from `start` heading along the unit `dir` on a circle of `radius_m` to the side
/// `side`, leaving the circle on the tangent through `target`; `None` when `target` lies
/// inside the circle.
pub(crate) fn start_turn(start: Vec2, dir: Vec2, radius_m: f64, side: f64, target: Vec2) -> Option<StartTurn> {
    let center = start + side * radius_m * dir.perp();
    let to = target - center;
    let d = to.length();
    if d <= radius_m * (1.0 + 1e-9) {
        return None;
    }
    let phi = heading(to) - side * (radius_m / d).acos();
    let phi0 = heading(start - center);
    let mut swept = (side * (phi - phi0)).rem_euclid(std::f64::consts::TAU);
    if swept > std::f64::consts::TAU - 1e-9 {
        swept = 0.0;
    }
    let exit = if swept == 0.0 { start } else { center + radius_m * Vec2::new(phi.cos(), phi.sin()) };
    Some(StartTurn { center, side, swept_rad: swept, exit })
}

/// Builds the chain segment by segment.
struct Builder {
    segments: Vec<TimedBezier>,
    at: Vec2,
    t_s: f64,
    speed_mps: f64,
    ramp_pending: bool,
    flight: Flight,
}

impl Builder {
    fn push(&mut self, curve: QuadBezier, duration_s: f64) {
        self.segments.push(TimedBezier::new(curve, self.t_s, duration_s));
        self.t_s += duration_s;
        self.at = curve.p2;
    }

    /// An arc from the present point around `center`, sweeping `swept_rad` (signed).
    fn arc(&mut self, center: Vec2, swept_rad: f64) {
        let r = self.flight.radius_m;
        let m = (swept_rad.abs() / self.flight.max_piece_rad(self.speed_mps)).ceil().max(1.0) as usize;
        let phi = swept_rad / m as f64;
        let a0 = heading(self.at - center);
        let tangent = r * (0.5 * phi.abs()).tan();
        for k in 0..m {
            let (a, b) = (a0 + phi * k as f64, a0 + phi * (k + 1) as f64);
            let mid = 0.5 * (a + b);
            let p1 = center + r / (0.5 * phi).cos() * Vec2::new(mid.cos(), mid.sin());
            let p2 = center + r * Vec2::new(b.cos(), b.sin());
            let p0 = self.at;
            self.push(QuadBezier::new(p0, p1, p2), 2.0 * tangent / self.speed_mps);
        }
    }

    /// A straight leg to `b`, ramping the speed if the ramp is pending and the leg is long
    /// enough.
    fn straight(&mut self, b: Vec2) {
        let a = self.at;
        let len = a.distance(b);
        if len <= 0.0 {
            return;
        }
        let dir = (b - a) / len;
        if self.ramp_pending {
            let (v0, v1) = (self.speed_mps, self.flight.cruise_speed_mps);
            let ramp_m = (v1 * v1 - v0 * v0).abs() / (2.0 * self.flight.ramp_accel_mps2.abs());
            if ramp_m <= len {
                let t = 2.0 * ramp_m / (v0 + v1);
                let p2 = a + dir * ramp_m;
                if ramp_m > 0.0 {
                    self.push(QuadBezier::new(a, a + dir * (0.5 * v0 * t), p2), t);
                }
                self.speed_mps = v1;
                self.ramp_pending = false;
                if len - ramp_m > 1e-9 {
                    self.push(QuadBezier::line(p2, b), (len - ramp_m) / v1);
                }
                return;
            }
        }
        self.push(QuadBezier::line(a, b), len / self.speed_mps);
    }
}

/// Signed turn from direction `a` to direction `b`, rad (positive counter-clockwise).
fn turn(a: Vec2, b: Vec2) -> f64 {
    a.perp_dot(b).atan2(a.dot(b))
}

/// How the end of the polyline may be moved when its last leg is too short for the last
/// fillet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum EndRule {
    /// The end lies on the arrival circle: the last leg may run on into the circle.
    Extend,
    /// The end is a fixed point: drop the last corner instead.
    Fixed,
}

/// The flyable chain from `start` (heading along the unit `dir`) through `turn` and the
/// polyline `legs` (whose first point is `turn.exit`); `None` when a leg next to the start
/// turn is too short for its fillet or a corner is too sharp.
pub(crate) fn build(
    start: Vec2,
    turn_at_start: &StartTurn,
    legs: &[Vec2],
    flight: Flight,
    end: EndRule,
) -> Option<Vec<TimedBezier>> {
    let r = flight.radius_m;
    let mut w: Vec<Vec2> = Vec::with_capacity(legs.len());
    for &p in legs {
        if w.last().is_none_or(|q: &Vec2| q.distance(p) > 1e-6) {
            w.push(p);
        }
    }
    // straighten, merge and extend until every fillet fits
    loop {
        let n = w.len();
        if n < 2 {
            break;
        }
        let dirs: Vec<Vec2> = w.windows(2).map(|s| (s[1] - s[0]).normalize_or_zero()).collect();
        // drop corners that do not turn; not the first, whose leg leaves the start turn on
        // its tangent (a tiny fillet there is flown as one piece)
        if let Some(i) = (2..n - 1).find(|&i| turn(dirs[i - 1], dirs[i]).abs() < MIN_TURN_RAD) {
            w.remove(i);
            continue;
        }
        let cut = |i: usize| -> f64 {
            if i == 0 || i >= n - 1 { 0.0 } else { r * (0.5 * turn(dirs[i - 1], dirs[i]).abs()).tan() }
        };
        if (1..n - 1).any(|i| turn(dirs[i - 1], dirs[i]).abs() > MAX_CORNER_RAD) {
            return None;
        }
        let Some(i) = (0..n - 1).find(|&i| cut(i) + cut(i + 1) + MIN_STRAIGHT_M > w[i].distance(w[i + 1])) else {
            break;
        };
        if i == 0 {
            if n == 2 {
                break;
            }
            return None;
        }
        if i == n - 2 {
            match end {
                EndRule::Extend => {
                    let need = cut(i) + MIN_STRAIGHT_M + 1.0;
                    w[n - 1] = w[n - 2] + dirs[n - 2] * need;
                }
                EndRule::Fixed => {
                    w.remove(n - 2);
                }
            }
            continue;
        }
        if i == 1 {
            // the first leg leaves the start turn on its tangent: keep its direction, and
            // merge both corners where its line meets the leg after next (moving the first
            // corner elsewhere would leave a kink where the turn ends)
            let (d0, d2) = (dirs[0], dirs[2]);
            let denom = d0.perp_dot(d2);
            if denom.abs() < 1e-9 {
                return None;
            }
            let t = (w[2] - w[0]).perp_dot(d2) / denom;
            if t <= 0.0 {
                return None;
            }
            w[1] = w[0] + d0 * t;
            w.remove(2);
            continue;
        }
        // a short leg between two fillets: replace both corners by its midpoint
        let mid = 0.5 * (w[i] + w[i + 1]);
        w[i] = mid;
        w.remove(i + 1);
    }

    let mut b = Builder {
        segments: Vec::new(),
        at: start,
        t_s: 0.0,
        speed_mps: flight.start_speed_mps,
        ramp_pending: (flight.cruise_speed_mps - flight.start_speed_mps).abs() > 1e-9,
        flight,
    };
    if turn_at_start.swept_rad > 0.0 {
        b.arc(turn_at_start.center, turn_at_start.side * turn_at_start.swept_rad);
    }
    let n = w.len();
    for i in 0..n.saturating_sub(1) {
        let d = (w[i + 1] - w[i]).normalize_or_zero();
        if i + 2 < n {
            let d_next = (w[i + 2] - w[i + 1]).normalize_or_zero();
            let theta = turn(d, d_next);
            let c = r * (0.5 * theta.abs()).tan();
            b.straight(w[i + 1] - d * c);
            let pieces = (theta.abs() / flight.max_piece_rad(b.speed_mps)).ceil() as usize;
            if pieces <= 1 {
                let p2 = w[i + 1] + d_next * c;
                let p0 = b.at;
                b.push(QuadBezier::new(p0, w[i + 1], p2), 2.0 * c / b.speed_mps);
            } else {
                let center = b.at + theta.signum() * r * d.perp();
                b.arc(center, theta);
            }
        } else {
            b.straight(w[i + 1]);
        }
    }
    Some(b.segments)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::Trajectory;

    fn flight() -> Flight {
        Flight {
            start_speed_mps: 125.0 / 3.6,
            cruise_speed_mps: 125.0 / 3.6,
            speed_min_mps: 100.0 / 3.6,
            radius_m: 1.05 * (125.0f64 / 3.6).powi(2) / 5.0,
            ramp_accel_mps2: 2.5,
        }
    }

    fn limits_hold(segs: &[TimedBezier], f: &Flight, a_max: f64) {
        let t = Trajectory::from_segments(segs.to_vec());
        let (dv, dp) = t.max_join_error();
        assert!(dv < 1e-9 && dp < 1e-6, "C1: {dv} m/s, {dp} m");
        for s in segs {
            assert!(s.duration_s > 0.0);
            let (m, _) = s.curve.min_deriv_sq();
            assert!(m.sqrt() / s.duration_s >= f.speed_min_mps - 1e-9);
            assert!(s.acceleration().length() <= a_max + 1e-9, "{}", s.acceleration().length());
        }
    }

    #[test]
    fn start_turn_leaves_on_the_tangent_through_the_target() {
        let r = 250.0;
        for side in [1.0, -1.0] {
            let t = start_turn(Vec2::ZERO, Vec2::X, r, side, Vec2::new(-3000.0, 1000.0)).expect("outside");
            let exit_dir = (t.exit - t.center).perp() * side;
            let leg = (Vec2::new(-3000.0, 1000.0) - t.exit).normalize();
            assert!((exit_dir.normalize() - leg).length() < 1e-9);
            assert!((t.exit.distance(t.center) - r).abs() < 1e-9);
        }
        // a target straight ahead needs no turn
        let t = start_turn(Vec2::ZERO, Vec2::X, r, 1.0, Vec2::new(5000.0, 0.0)).expect("outside");
        assert!(t.swept_rad < 1e-9);
        assert!(start_turn(Vec2::ZERO, Vec2::X, r, 1.0, Vec2::new(0.0, 300.0)).is_none());
    }

    #[test]
    fn chain_is_c1_within_limits_and_outside_the_corner_arc() {
        let f = flight();
        let target = Vec2::new(-5000.0, 4000.0);
        let turn = start_turn(Vec2::ZERO, Vec2::X, f.radius_m, 1.0, target).expect("outside");
        let legs = vec![turn.exit, target, Vec2::new(-5000.0, 12_000.0), Vec2::new(-4000.0, 20_000.0)];
        let segs = build(Vec2::ZERO, &turn, &legs, f, EndRule::Fixed).expect("fits");
        limits_hold(&segs, &f, 5.0);
        let end = segs.last().expect("segments").curve.p2;
        assert!(end.distance(Vec2::new(-4000.0, 20_000.0)) < 1e-6);
        // the fillet at the sharp corner (-5000, 4000) keeps outside its arc: every point is
        // at least R from the fillet centre
        let d_in = (target - turn.exit).normalize();
        let d_out = Vec2::Y;
        let theta = d_in.perp_dot(d_out).atan2(d_in.dot(d_out));
        let c = f.radius_m * (0.5 * theta.abs()).tan();
        let a = target - d_in * c;
        let center = a + theta.signum() * f.radius_m * d_in.perp();
        for s in &segs {
            for k in 0..=20 {
                let p = s.curve.point(f64::from(k) / 20.0);
                if p.distance(target) < c {
                    assert!(p.distance(center) >= f.radius_m - 1e-6);
                }
            }
        }
    }

    #[test]
    fn a_short_second_leg_keeps_the_first_leg_on_the_start_turns_tangent() {
        // the leg between the first two corners is too short for both fillets: merging them
        // at its midpoint turned the first leg off the tangent the start turn ends on, a
        // velocity jump where the turn ends (found by the property tests)
        let f = flight();
        let target = Vec2::new(6000.0, 1500.0);
        for (side, short) in [(1.0, 60.0), (-1.0, 60.0), (1.0, 5.0)] {
            let turn =
                start_turn(Vec2::ZERO, Vec2::new(1.0, 0.3).normalize(), f.radius_m, side, target).expect("outside");
            let d1 = (target - turn.exit).normalize();
            let second = target + short * Vec2::new(d1.x - d1.y, d1.y + d1.x).normalize();
            let legs = vec![turn.exit, target, second, Vec2::new(9000.0, 9000.0), Vec2::new(15_000.0, 9000.0)];
            let segs = build(Vec2::ZERO, &turn, &legs, f, EndRule::Fixed).expect("fits");
            limits_hold(&segs, &f, 5.0);
            // the chain starts along the start heading
            let v0 = segs[0].velocity(0.0).normalize();
            assert!((v0 - Vec2::new(1.0, 0.3).normalize()).length() < 1e-9, "{v0:?}");
        }
    }

    #[test]
    fn speed_ramps_to_cruise_on_the_first_long_leg() {
        let mut f = flight();
        f.cruise_speed_mps = 140.0 / 3.6;
        f.radius_m = 1.05 * f.cruise_speed_mps.powi(2) / 5.0;
        let turn = start_turn(Vec2::ZERO, Vec2::X, f.radius_m, 1.0, Vec2::new(10_000.0, 0.0)).expect("outside");
        let segs = build(Vec2::ZERO, &turn, &[Vec2::ZERO, Vec2::new(10_000.0, 0.0)], f, EndRule::Fixed).expect("fits");
        limits_hold(&segs, &f, 5.0);
        let last = segs.last().expect("segments");
        assert!((last.speed(1.0) - f.cruise_speed_mps).abs() < 1e-9);
        assert!(segs.iter().all(|s| s.tangential_accel(0.5).abs() <= 2.5 + 1e-9));
    }
}
