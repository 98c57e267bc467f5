//! Which way a plan passes a moving threat, so that successive replans keep to one side.
//!
//! A receding horizon re-solves its program every segment from several starts, and two
//! ways past a threat (ahead of it or behind it, left or right of it) can cost nearly the
//! same: a replan that takes the other way turns the UAV back on itself, and a few such
//! switches make the loops an operator trusts least. The side is read in the threat's own
//! frame, where a pass on either side is a turn of the relative position one way or the
//! other about the threat, whatever the threat's speed.

use super::PredictedMover;
use crate::geometry::{TimedBezier, Vec2, position_on};

/// Time between the samples that a side is read from, s.
pub const SIDE_STEP_S: f64 = 10.0;
/// How far past a plan's end it is flown on straight at its final velocity to read the side
/// of a pass it is still heading for, s.
pub const SIDE_EXTENSION_S: f64 = 600.0;
/// A pass counts only where it comes this near the required clearance, m.
pub const SIDE_BAND_M: f64 = 2000.0;

/// A side to keep past one moving threat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeepSide {
    /// Index of the threat in [`super::HorizonSpec::movers`].
    pub mover: usize,
    /// The sense of the pass ([`pass_sense`]).
    pub sense: f64,
}

/// The sense in which a flight passes `mover` as predicted: `+1.0` where the position
/// relative to the threat turns counter-clockwise about it at the closest approach, `-1.0`
/// clockwise; `None` where the closest approach is not a pass (it lies at the first
/// sample, the threat already behind, or at the last, still ahead), comes no nearer than
/// [`SIDE_BAND_M`] past the required clearance, or is head-on.
///
/// `positions[k]` is the UAV at `t0_s + k·step_s`.
#[must_use]
pub fn pass_sense(mover: &PredictedMover, t0_s: f64, step_s: f64, positions: &[Vec2]) -> Option<f64> {
    let rel = |k: usize| {
        let t = t0_s + k as f64 * step_s;
        positions[k] - (mover.position_m + (t - mover.t_ref_s) * mover.velocity_mps)
    };
    let (k, d) = (0..positions.len()).map(|k| (k, rel(k).length())).min_by(|a, b| a.1.total_cmp(&b.1))?;
    if k == 0 || k + 1 >= positions.len() || d > mover.clearance_m + SIDE_BAND_M {
        return None;
    }
    let (before, after) = (rel(k - 1), rel(k + 1));
    let turn = before.perp_dot(after);
    // head-on within a hair: no side yet
    (turn.abs() > 1e-3 * before.length() * after.length()).then_some(turn.signum())
}

/// The chain `plan` (non-empty) sampled from `t0_s` every [`SIDE_STEP_S`] to its end and on
/// straight for [`SIDE_EXTENSION_S`]: the positions [`pass_sense`] reads.
#[must_use]
pub fn flown(plan: &[TimedBezier], t0_s: f64) -> Vec<Vec2> {
    let end_s = plan.last().map_or(t0_s, TimedBezier::t1_s);
    let count = ((end_s - t0_s + SIDE_EXTENSION_S) / SIDE_STEP_S).ceil() as usize + 1;
    sample(t0_s, SIDE_STEP_S, count, |t| position_on(plan, t))
}

/// Samples of a flight from `t0_s` every `step_s`, `count` of them: `at(t)` is the position.
pub fn sample(t0_s: f64, step_s: f64, count: usize, at: impl Fn(f64) -> Vec2) -> Vec<Vec2> {
    (0..count).map(|k| at(t0_s + k as f64 * step_s)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mover_at(x: f64, y: f64, v: Vec2) -> PredictedMover {
        PredictedMover {
            position_m: Vec2::new(x, y),
            velocity_mps: v,
            clearance_m: 1_000.0,
            growth_mps: 0.0,
            growth_cap_m: 0.0,
            t_ref_s: 0.0,
        }
    }

    fn straight(from: Vec2, v: Vec2, count: usize) -> Vec<Vec2> {
        sample(0.0, SIDE_STEP_S, count, |t| from + t * v)
    }

    #[test]
    fn a_pass_with_the_threat_on_the_left_is_counter_clockwise_about_it_and_on_the_right_clockwise() {
        let east = Vec2::new(40.0, 0.0);
        // flying east, a threat 1.5 km north: on the left; the relative position (south of
        // the threat, moving east) turns counter-clockwise
        let left = mover_at(20_000.0, 1_500.0, Vec2::ZERO);
        let path = straight(Vec2::ZERO, east, 100);
        assert_eq!(pass_sense(&left, 0.0, SIDE_STEP_S, &path), Some(1.0));
        let right = mover_at(20_000.0, -1_500.0, Vec2::ZERO);
        assert_eq!(pass_sense(&right, 0.0, SIDE_STEP_S, &path), Some(-1.0));
    }

    #[test]
    fn passing_behind_a_crossing_threat_and_ahead_of_it_are_opposite_senses() {
        // the threat crosses northward through (20 km, 0) at t = 500 s; the UAV at 40 m/s
        // reaches x = 20 km at 500 s: slower, it passes behind; faster, ahead
        let threat = mover_at(20_000.0, -5_000.0, Vec2::new(0.0, 10.0));
        let slow = straight(Vec2::ZERO, Vec2::new(30.0, 0.0), 120);
        let fast = straight(Vec2::ZERO, Vec2::new(60.0, 0.0), 120);
        let (a, b) = (pass_sense(&threat, 0.0, SIDE_STEP_S, &slow), pass_sense(&threat, 0.0, SIDE_STEP_S, &fast));
        assert!(a.is_some() && b.is_some());
        assert_eq!(a, b.map(|s| -s));
    }

    #[test]
    fn a_threat_behind_far_off_or_not_yet_reached_has_no_side() {
        let east = Vec2::new(40.0, 0.0);
        let path = straight(Vec2::ZERO, east, 50);
        // behind the start: the closest approach is the first sample
        assert_eq!(pass_sense(&mover_at(-5_000.0, 1_000.0, Vec2::ZERO), 0.0, SIDE_STEP_S, &path), None);
        // 10 km abeam: no pass to keep
        assert_eq!(pass_sense(&mover_at(10_000.0, 10_000.0, Vec2::ZERO), 0.0, SIDE_STEP_S, &path), None);
        // beyond the samples' reach (50 samples, 20 km): still ahead
        assert_eq!(pass_sense(&mover_at(40_000.0, 1_000.0, Vec2::ZERO), 0.0, SIDE_STEP_S, &path), None);
        // dead ahead, straight through its centre
        assert_eq!(pass_sense(&mover_at(10_000.0, 0.0, Vec2::ZERO), 0.0, SIDE_STEP_S, &path), None);
    }
}
