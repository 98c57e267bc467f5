//! Full turns within a few minutes: the loops that an operator trusts least.
//!
//! Among moving threats that manoeuvre, a replan can carry on a turn that the plans before
//! it began: the UAV turns away from a threat that came at it, and once the threat has
//! passed the shortest way back onto the route is to keep turning the same way, through a
//! full circle. Each replan is right by its own objective, and together they fly a loop. A
//! loop is therefore judged over the flight, the stretch flown in the last minutes and the
//! plan after it together, as [`crate::sim::metrics::loop_times`] counts them; the horizon
//! prefers, among plans that meet every constraint, one that completes no loop, so that a
//! loop is flown only where no plan without one keeps the clearances.

use crate::geometry::{TimedBezier, Vec2};

/// Heading change one way that makes a loop, rad: a full turn, within half a degree.
pub const FULL_TURN_RAD: f64 = std::f64::consts::TAU - 0.5 * std::f64::consts::PI / 180.0;
/// Time within which a full turn is a loop, s (a turn round a threat in a wide arc takes
/// longer).
pub const LOOP_WINDOW_S: f64 = 300.0;
/// Time between the tangents a turn is read from, s: a turn at the bank limit turns the
/// heading by a few degrees in that time, so consecutive tangents are never half a turn
/// apart.
pub const TURN_STEP_S: f64 = 2.0;

/// The tangents of `plan` at the times `first_s + k·TURN_STEP_S` in `[first_s, until_s)`
/// that fall on it, as `(time, tangent)`.
#[must_use]
pub fn tangents(plan: &[TimedBezier], first_s: f64, until_s: f64) -> Vec<(f64, Vec2)> {
    let mut out = Vec::new();
    let mut k = 0usize;
    let mut segments = plan.iter().peekable();
    loop {
        let t = first_s + k as f64 * TURN_STEP_S;
        if t >= until_s {
            return out;
        }
        while segments.peek().is_some_and(|sg| t > sg.t1_s()) {
            segments.next();
        }
        let Some(sg) = segments.peek() else { return out };
        if t >= sg.t0_s {
            let u = ((t - sg.t0_s) / sg.duration_s).clamp(0.0, 1.0);
            out.push((t, sg.curve.deriv(u)));
        }
        k += 1;
    }
}

/// The headings along `tangents` (in time order, consecutive ones less than half a turn
/// apart), unwrapped from 0 at the first: `(time, heading)`.
#[must_use]
pub fn heading_track(tangents: &[(f64, Vec2)]) -> Vec<(f64, f64)> {
    let mut h = 0.0;
    let mut prev: Option<Vec2> = None;
    tangents
        .iter()
        .map(|&(t, d)| {
            if let Some(p) = prev {
                h += p.perp_dot(d).atan2(p.dot(d));
            }
            prev = Some(d);
            (t, h)
        })
        .collect()
}

/// The loops along a heading `track` (`(time, unwrapped heading)` in time order) as
/// `(start, end)` indices: each stretch in which the heading turns by [`FULL_TURN_RAD`] one
/// way within [`LOOP_WINDOW_S`], its start the latest sample that still makes the full turn.
/// The loops are found in time order and do not overlap: after one ends, the next is looked
/// for from there on. This is the count `metrics.loops` reports and the rule the horizons
/// keep.
#[must_use]
pub fn full_turns(track: &[(f64, f64)]) -> Vec<(usize, usize)> {
    // the least and the largest heading over the window behind each sample, from the last
    // loop's end on, by monotonic queues of indices: one pass over the samples
    let mut out = Vec::new();
    let mut anchor = 0;
    let (mut low, mut high) = (std::collections::VecDeque::new(), std::collections::VecDeque::new());
    let within = |k: usize, j: usize| track[k].0 - track[j].0 <= LOOP_WINDOW_S + 1e-9;
    let turned = |k: usize, j: usize| (track[k].1 - track[j].1).abs() >= FULL_TURN_RAD;
    for k in 0..track.len() {
        for q in [&mut low, &mut high] {
            while q.front().is_some_and(|&j: &usize| !within(k, j)) {
                q.pop_front();
            }
        }
        let extreme_turned = [&low, &high].iter().any(|q| q.front().is_some_and(|&j| turned(k, j)));
        if extreme_turned {
            // the latest start in the window that makes the full turn
            let start = (anchor..k).rev().take_while(|&j| within(k, j)).find(|&j| turned(k, j)).unwrap_or(anchor);
            out.push((start, k));
            anchor = k;
            low.clear();
            high.clear();
        }
        while low.back().is_some_and(|&j| track[j].1 >= track[k].1) {
            low.pop_back();
        }
        low.push_back(k);
        while high.back().is_some_and(|&j| track[j].1 <= track[k].1) {
            high.pop_back();
        }
        high.push_back(k);
    }
    out
}

/// Whether flying `plan` (from `t0_s`) after the tangents `flown` (the flight's last
/// [`LOOP_WINDOW_S`], sampled by [`tangents`] up to `t0_s`) completes a loop in the plan.
#[must_use]
pub fn completes_loop(flown: &[(f64, Vec2)], plan: &[TimedBezier], t0_s: f64) -> bool {
    let end_s = plan.last().map_or(t0_s, TimedBezier::t1_s);
    let mut all = flown.to_vec();
    all.extend(tangents(plan, t0_s, end_s + 1e-9));
    full_turns(&heading_track(&all)).iter().any(|&(_, end)| end >= flown.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::QuadBezier;

    /// A C1 chain of circular arcs of `radius_m` from the origin heading east, each turning
    /// by one of `turns_rad` (counter-clockwise when positive) in `duration_s`, from `t0_s`.
    fn turning(turns_rad: &[f64], radius_m: f64, t0_s: f64, duration_s: f64) -> Vec<TimedBezier> {
        let (mut p, mut h) = (Vec2::ZERO, 0.0f64);
        let mut out = Vec::new();
        for (k, &turn) in turns_rad.iter().enumerate() {
            // an arc's control point is where its end tangents meet, r·tan(θ/2) from each end
            let leg = radius_m * (0.5 * turn.abs()).tan();
            let p1 = p + leg * Vec2::new(h.cos(), h.sin());
            let p2 = p1 + leg * Vec2::new((h + turn).cos(), (h + turn).sin());
            out.push(TimedBezier::new(QuadBezier::new(p, p1, p2), t0_s + k as f64 * duration_s, duration_s));
            (p, h) = (p2, h + turn);
        }
        out
    }

    fn deg(d: f64) -> f64 {
        d.to_radians()
    }

    #[test]
    fn a_full_turn_within_the_window_is_a_loop_and_a_slower_one_is_not() {
        // eight arcs of 45° in 30 s each: a full turn in 240 s
        let fast = turning(&[deg(45.0); 8], 1_000.0, 0.0, 30.0);
        let ends = loop_ends(&tangents(&fast, 0.0, 240.0 + 1e-9));
        assert_eq!(ends.len(), 1, "{ends:?}");
        // the same turn in 480 s, and 350° in 240 s, are not
        let slow = turning(&[deg(45.0); 8], 1_000.0, 0.0, 60.0);
        assert!(loop_ends(&tangents(&slow, 0.0, 480.0 + 1e-9)).is_empty());
        let short = turning(&[deg(350.0 / 8.0); 8], 1_000.0, 0.0, 30.0);
        assert!(loop_ends(&tangents(&short, 0.0, 240.0 + 1e-9)).is_empty());
        // clockwise counts the same
        let cw = turning(&[deg(-45.0); 8], 1_000.0, 0.0, 30.0);
        assert_eq!(loop_ends(&tangents(&cw, 0.0, 240.0 + 1e-9)).len(), 1);
    }

    /// The loops along the tangents' headings ([`full_turns`]).
    fn loop_ends(tangents: &[(f64, Vec2)]) -> Vec<(usize, usize)> {
        full_turns(&heading_track(tangents))
    }

    /// Loops by trying every start in the window behind each sample, latest first.
    fn loop_ends_by_search(tangents: &[(f64, Vec2)]) -> Vec<(usize, usize)> {
        let mut heading = vec![0.0];
        for w in tangents.windows(2) {
            heading.push(heading[heading.len() - 1] + w[0].1.perp_dot(w[1].1).atan2(w[0].1.dot(w[1].1)));
        }
        let (mut out, mut anchor) = (Vec::new(), 0);
        for k in 0..tangents.len() {
            let hit = (anchor..k)
                .rev()
                .take_while(|&j| tangents[k].0 - tangents[j].0 <= LOOP_WINDOW_S + 1e-9)
                .find(|&j| (heading[k] - heading[j]).abs() >= FULL_TURN_RAD);
            if let Some(j) = hit {
                out.push((j, k));
                anchor = k;
            }
        }
        out
    }

    #[test]
    fn the_loops_found_in_one_pass_are_those_a_search_of_every_window_finds() {
        // weaving chains of random turns, some one way long enough to loop
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut loops = 0;
        for _ in 0..40 {
            let bias = next() - 0.5;
            let turns: Vec<f64> = (0..60).map(|_| deg(80.0 * (next() - 0.5 + bias))).collect();
            let chain = turning(&turns, 800.0, 0.0, 12.0 + 30.0 * next());
            let end = chain.last().map_or(0.0, TimedBezier::t1_s);
            let t = tangents(&chain, 0.0, end + 1e-9);
            let ends = loop_ends(&t);
            assert_eq!(ends, loop_ends_by_search(&t));
            loops += ends.len();
        }
        assert!(loops > 5, "setup: some chains loop ({loops})");
    }

    #[test]
    fn a_turn_back_the_other_way_nets_out() {
        // 270° one way, then 270° back: no loop
        let weave = turning(
            &[
                deg(45.0),
                deg(45.0),
                deg(45.0),
                deg(45.0),
                deg(45.0),
                deg(45.0),
                deg(-45.0),
                deg(-45.0),
                deg(-45.0),
                deg(-45.0),
                deg(-45.0),
                deg(-45.0),
            ],
            1_000.0,
            0.0,
            20.0,
        );
        assert!(loop_ends(&tangents(&weave, 0.0, 240.0 + 1e-9)).is_empty());
    }

    #[test]
    fn a_plan_that_carries_on_the_turn_flown_completes_a_loop_and_one_that_turns_back_does_not() {
        // 240° flown counter-clockwise in 160 s, then a plan of three 40 s segments that turns
        // on by 60° each, or back by 60° each
        let on = turning(&[deg(60.0); 7], 1_000.0, 0.0, 40.0);
        let back = turning(
            &[deg(60.0), deg(60.0), deg(60.0), deg(60.0), deg(-60.0), deg(-60.0), deg(-60.0)],
            1_000.0,
            0.0,
            40.0,
        );
        let flown = tangents(&on[..4], 0.0, 160.0);
        assert_eq!(flown, tangents(&back[..4], 0.0, 160.0), "setup: the same flight so far");
        assert!(completes_loop(&flown, &on[4..], 160.0));
        assert!(!completes_loop(&flown, &back[4..], 160.0));
        // with nothing flown before it, the plan that turns on turns only 180°
        assert!(!completes_loop(&[], &on[4..], 160.0));
    }
}
