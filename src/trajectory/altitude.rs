//! Altitude for a path planned in the plane: the lowest climb-limited profile that keeps the
//! clearance over the ground, flown as constant vertical accelerations on short pieces, so
//! the 3-D chain stays C1.
//!
//! The methods that plan in the plane (Cross Gaps, Detour, the greedy velocity-obstacle
//! pilot) fly their path at this profile over terrain: they see threats as whole columns,
//! and altitude only for the ground.
//!
//! 1. The path is cut into pieces of at most [`PIECE_S`]; each piece needs the highest
//!    lowest-safe altitude under it (sampled at most `spacing_m` apart).
//! 2. The lowest profile meeting every need within the climb and descent rates: backwards,
//!    each boundary must be high enough to climb to every later need in time; forwards, from
//!    the start's altitude, it descends no faster than allowed.
//! 3. A vertical acceleration per piece tracks that profile, a buffer above it, within the
//!    vertical acceleration and speed limits; the buffer grows until the flown altitudes
//!    clear every need, checked at the same samples.

use crate::geometry::{TimedBezier, Vec2};

/// Longest piece of constant vertical acceleration, s.
pub const PIECE_S: f64 = 8.0;

/// How far below the ceiling the profile stays, m: the pieces' control altitudes are kept at
/// most this high, so rounding in a checker's sampling never reads the path above it.
pub const CEILING_MARGIN_M: f64 = 5.0;

/// What the profile must respect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileLimits {
    /// Largest climb rate, m/s (> 0).
    pub climb_mps: f64,
    /// Largest descent rate, m/s (≤ 0).
    pub descent_mps: f64,
    /// Largest vertical acceleration, m/s².
    pub vertical_accel_mps2: f64,
    /// Highest altitude, m.
    pub ceiling_m: f64,
    /// Largest distance between checks of the ground, m.
    pub spacing_m: f64,
}

/// Result of [`fly_profile`].
#[derive(Debug, Clone, PartialEq)]
pub struct Profiled {
    /// The chain with altitudes (cut into pieces).
    pub segments: Vec<TimedBezier>,
    /// How far the flown altitudes stay below a need at worst, m (≤ 0 when every need is
    /// met: a start too low to climb over the ground ahead leaves it positive).
    pub shortfall_m: f64,
}

/// Cuts `chain` into pieces of at most `piece_s`.
fn pieces(chain: &[TimedBezier], piece_s: f64) -> Vec<TimedBezier> {
    let mut out = Vec::new();
    for seg in chain {
        let n = ((seg.duration_s / piece_s).ceil() as usize).max(1);
        let mut rest = *seg;
        for k in 1..n {
            let t = seg.t0_s + seg.duration_s * k as f64 / n as f64;
            let (head, tail) = rest.split_at_time(t);
            out.push(head);
            rest = tail;
        }
        out.push(rest);
    }
    out
}

/// Flies the plane chain `chain` from altitude `z0_m` climbing at `vz0_mps`, over
/// `lowest_m` (the lowest safe altitude at a plane point).
#[must_use]
pub fn fly_profile(
    chain: &[TimedBezier],
    z0_m: f64,
    vz0_mps: f64,
    limits: &ProfileLimits,
    lowest_m: impl Fn(Vec2) -> f64,
) -> Profiled {
    profile_with(chain, z0_m, vz0_mps, limits, lowest_m, true)
}

/// [`fly_profile`] tracking the lowest profile itself, with no buffer grown over it: where
/// the start lies under its need (a climb-out), no buffer makes the flown altitudes meet
/// every need, and growing one would only climb higher.
#[must_use]
pub fn fly_profile_unbuffered(
    chain: &[TimedBezier],
    z0_m: f64,
    vz0_mps: f64,
    limits: &ProfileLimits,
    lowest_m: impl Fn(Vec2) -> f64,
) -> Profiled {
    profile_with(chain, z0_m, vz0_mps, limits, lowest_m, false)
}

fn profile_with(
    chain: &[TimedBezier],
    z0_m: f64,
    vz0_mps: f64,
    limits: &ProfileLimits,
    lowest_m: impl Fn(Vec2) -> f64,
    buffered: bool,
) -> Profiled {
    let ps = pieces(chain, PIECE_S);
    if ps.is_empty() {
        return Profiled { segments: Vec::new(), shortfall_m: f64::NEG_INFINITY };
    }
    // each piece's need, from samples at most `spacing_m` apart (ends included)
    let samples: Vec<Vec<(f64, f64)>> = ps
        .iter()
        .map(|p| {
            let len = p.curve.arc_length();
            let n = ((len / limits.spacing_m.max(1.0)).ceil() as usize).max(1);
            (0..=n).map(|k| (k as f64 / n as f64, lowest_m(p.curve.point(k as f64 / n as f64)))).collect()
        })
        .collect();
    // the highest the profile may fly: a need above it cannot be met, and stays a shortfall
    let top_m = limits.ceiling_m - CEILING_MARGIN_M;
    let need: Vec<f64> =
        samples.iter().map(|s| s.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max).min(top_m)).collect();
    let n = ps.len();
    // boundary k is the start of piece k (k = n: the end); a boundary needs what both
    // pieces around it need
    let mut target = vec![0.0; n + 1];
    for k in 0..=n {
        let before = if k > 0 { need[k - 1] } else { f64::NEG_INFINITY };
        let after = if k < n { need[k] } else { f64::NEG_INFINITY };
        target[k] = before.max(after);
    }
    // backwards: high enough to climb to every later need in time
    for k in (0..n).rev() {
        target[k] = target[k].max(target[k + 1] - limits.climb_mps * ps[k].duration_s);
    }
    // forwards from the start: no faster descent than allowed, no faster climb than possible
    target[0] = z0_m;
    for k in 1..=n {
        let dt = ps[k - 1].duration_s;
        let lo = target[k - 1] + limits.descent_mps * dt;
        let hi = target[k - 1] + limits.climb_mps * dt;
        target[k] = target[k].max(lo).min(hi).min(top_m);
    }
    let mut buffer = if buffered { 10.0 } else { 0.0 };
    loop {
        let mut out = Vec::with_capacity(n);
        let (mut z, mut vz) = (z0_m, vz0_mps);
        let mut shortfall = f64::NEG_INFINITY;
        for (k, p) in ps.iter().enumerate() {
            let t = p.duration_s;
            let goal = (target[k + 1] + buffer).min(top_m);
            // reach the goal's altitude with the profile's slope, critically damped
            let v_goal = (target[k + 1] - target[k]) / t;
            let a_wanted = 2.0 * (goal - z - vz * t) / (t * t) * 0.5 + (v_goal - vz) / t * 0.5;
            let a_lo = ((limits.descent_mps - vz) / t).max(-limits.vertical_accel_mps2);
            let a_hi = ((limits.climb_mps - vz) / t).min(limits.vertical_accel_mps2);
            // below the top: this piece's end, and the next piece's middle control altitude
            // (the end plus half the end's climb over a piece as long as this one), so every
            // control altitude, and with them the whole curve, stays under it
            let a_top = (2.0 * (top_m - z - vz * t) / (t * t)).min((top_m - z) / (t * t) - 1.5 * vz / t);
            let a = if a_lo <= a_hi { a_wanted.clamp(a_lo, a_hi) } else { 0.5 * (a_lo + a_hi) };
            let a = a.min(a_top).max(a_lo);
            let z1 = z + 0.5 * vz * t;
            let z2 = z + vz * t + 0.5 * a * t * t;
            let seg = p.with_altitude([z, z1, z2]);
            for &(u, lowest) in &samples[k] {
                // against the true need: ground the ceiling leaves no room over is a shortfall
                shortfall = shortfall.max(lowest - seg.altitude_m(u));
            }
            out.push(seg);
            z = z2;
            vz += a * t;
        }
        if shortfall <= 0.0 || buffer > 400.0 || !buffered {
            return Profiled { segments: out, shortfall_m: shortfall };
        }
        buffer += shortfall.max(10.0) + 10.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::QuadBezier;

    fn straight(len_m: f64, speed: f64) -> Vec<TimedBezier> {
        vec![TimedBezier::new(QuadBezier::line(Vec2::ZERO, Vec2::new(len_m, 0.0)), 0.0, len_m / speed)]
    }

    fn limits() -> ProfileLimits {
        ProfileLimits {
            climb_mps: 5.0,
            descent_mps: -4.0,
            vertical_accel_mps2: 1.0,
            ceiling_m: 4_000.0,
            spacing_m: 100.0,
        }
    }

    #[test]
    fn a_profile_climbs_over_a_hill_in_time_and_stays_within_the_limits() {
        // a 1000 m hill at x = 20 km over 300 m ground, clearance included in the floor
        let floor = |p: Vec2| 400.0 + 1_000.0 * (-((p.x - 20_000.0) / 2_000.0).powi(2)).exp();
        let chain = straight(40_000.0, 35.0);
        let out = fly_profile(&chain, 500.0, 0.0, &limits(), floor);
        assert!(out.shortfall_m <= 0.0, "shortfall {}", out.shortfall_m);
        for w in out.segments.windows(2) {
            assert!((w[0].climb_rate_mps(1.0) - w[1].climb_rate_mps(0.0)).abs() < 1e-9, "C1 in altitude");
            assert!((w[0].altitude_m(1.0) - w[1].altitude_m(0.0)).abs() < 1e-9);
        }
        for s in &out.segments {
            assert!(s.climb_rate_mps(0.0) <= 5.0 + 1e-9 && s.climb_rate_mps(1.0) <= 5.0 + 1e-9);
            assert!(s.climb_rate_mps(1.0) >= -4.0 - 1e-9 && s.vertical_accel_mps2().abs() <= 1.0 + 1e-9);
            for k in 0..=20 {
                let u = f64::from(k) / 20.0;
                assert!(s.altitude_m(u) >= floor(s.curve.point(u)) - 1e-6);
            }
        }
        // and comes back down after it
        assert!(out.segments.last().expect("pieces").altitude_m(1.0) < 700.0);
    }

    #[test]
    fn from_under_its_need_the_unbuffered_profile_climbs_at_the_limits_and_levels_off_at_it() {
        // a start 60 m under a level need: the buffered profile, whose start always falls
        // short, grows its buffer and climbs hundreds of metres over the need; unbuffered, it
        // climbs at the limits and settles on the need
        let floor = |_: Vec2| 560.0;
        let chain = straight(2_100.0, 35.0);
        let buffered = fly_profile(&chain, 500.0, 0.0, &limits(), floor);
        let out = fly_profile_unbuffered(&chain, 500.0, 0.0, &limits(), floor);
        let top = |segs: &[TimedBezier]| segs.iter().map(|s| s.altitude_m(1.0)).fold(f64::NEG_INFINITY, f64::max);
        assert!(top(&buffered.segments) > 700.0, "setup: the buffer grows ({:.0} m)", top(&buffered.segments));
        assert!(top(&out.segments) < 575.0, "overshoot to {:.0} m", top(&out.segments));
        let end = out.segments.last().expect("pieces");
        assert!(
            (end.altitude_m(1.0) - 560.0).abs() < 5.0 && end.climb_rate_mps(1.0).abs() < 0.5,
            "{:.1} m",
            end.altitude_m(1.0)
        );
        // the first 8 s piece climbs as fast as the climb rate allows by its end (5 m/s over 8 s)
        assert!((out.segments[0].climb_rate_mps(1.0) - 5.0).abs() < 1e-9);
        for s in &out.segments {
            assert!(s.climb_rate_mps(1.0) <= 5.0 + 1e-9 && s.vertical_accel_mps2().abs() <= 1.0 + 1e-9);
        }
    }

    #[test]
    fn a_wall_too_close_to_climb_over_is_reported() {
        let floor = |p: Vec2| if p.x > 2_000.0 { 3_000.0 } else { 400.0 };
        let out = fly_profile(&straight(10_000.0, 35.0), 500.0, 0.0, &limits(), floor);
        assert!(out.shortfall_m > 1_000.0, "{}", out.shortfall_m);
    }

    #[test]
    fn ground_higher_than_the_ceiling_is_a_shortfall_and_the_profile_stays_under_the_ceiling() {
        // a ridge whose lowest safe altitude (4200 m) is above the 4000 m ceiling
        let floor = |p: Vec2| if (p.x - 20_000.0).abs() < 1_000.0 { 4_200.0 } else { 400.0 };
        let out = fly_profile(&straight(40_000.0, 35.0), 500.0, 0.0, &limits(), floor);
        assert!(out.shortfall_m >= 200.0 - CEILING_MARGIN_M, "shortfall {}", out.shortfall_m);
        for s in &out.segments {
            for k in 0..=40 {
                let z = s.altitude_m(f64::from(k) / 40.0);
                assert!(z <= 4_000.0, "{z} m above the ceiling");
            }
        }
    }

    #[test]
    fn a_climb_to_just_under_the_ceiling_does_not_overshoot_it() {
        // the need sits 1 m under the ceiling for a long stretch: a fast climb into it
        let floor = |p: Vec2| if p.x > 5_000.0 { 3_999.0 } else { 400.0 };
        let out = fly_profile(&straight(60_000.0, 35.0), 3_000.0, 5.0, &limits(), floor);
        let highest = out
            .segments
            .iter()
            .flat_map(|s| (0..=40).map(move |k| s.altitude_m(f64::from(k) / 40.0)))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(highest <= 4_000.0, "{highest}");
        assert!(highest >= 4_000.0 - CEILING_MARGIN_M - 1.0, "climbs as high as it may: {highest}");
    }
}
