//! Clearance from the threats a route does not cross.
//!
//! The cheapest route around a threat hugs its boundary: graph nodes sit just outside it and
//! the refinement pulls arcs tight. A flown path cannot follow that: each horizon keeps a
//! small clearance from the threats it evades (the keep-out rows), and rounding the route's
//! corners into flyable Bézier curves cuts inside them. A route that grazes a boundary
//! therefore pulls the horizon against its own constraint and gives the route tracker no
//! room. This step moves the route off the boundaries of the threats it does not cross to
//! [`ROUTE_CLEARANCE_M`], which costs a few tens of metres per threat rounded and nothing in
//! exposure. Threats the route crosses (a covered arrival circle, a cheap crossing) are
//! left alone: there the route is where the cost says it should be.
//!
//! Where two threats leave a gap narrower than twice the clearance, points are only moved
//! as far as they can go without entering another threat.

use super::RouteProblem;
use crate::geometry::{Aabb, Vec2};
use crate::threat::Shape;

/// Clearance kept from threats a route does not cross, m. Larger than the horizon's
/// keep-out clearance, so that a horizon following the route is not held by its constraint.
pub const ROUTE_CLEARANCE_M: f64 = 40.0;
/// Spacing of the points put on a route where it runs near a threat, m.
const SPACING_M: f64 = 200.0;
/// Most halvings of an edge between pushed points that cuts a corner.
const BISECTIONS: usize = 5;
/// Spacing of the clearance samples along an edge, m.
const SAMPLE_M: f64 = 25.0;
/// Length inside a threat below which a route only grazes it, m.
pub const GRAZE_M: f64 = 1.0;
/// How far along the arrival circle the route's end may slide to get the clearance, m.
const END_SLIDE_M: f64 = 2_000.0;
/// Step of that slide, m.
const END_SLIDE_STEP_M: f64 = 5.0;
/// How much clearance a merged edge may give up against its vertices, m.
const SLACK_M: f64 = 5.0;

/// The route `pts` (start first, last point on the arrival circle), moved to keep
/// `clearance_m` from every threat it does not cross wherever the gaps allow.
///
/// Never raises the route's exposure: a moved point that would enter a threat is not moved.
#[must_use]
pub fn keep_clear(problem: &RouteProblem<'_>, pts: Vec<Vec2>, clearance_m: f64) -> Vec<Vec2> {
    let field = problem.field;
    if pts.len() < 2 || field.is_empty() || clearance_m <= 0.0 {
        return pts;
    }
    // a threat the route only grazes (the refinement trades a few centimetres of exposure
    // for length at a corner) counts as evaded: the route is moved out of it
    let mut inside_m = vec![0.0; field.len()];
    let mut crossed = vec![false; field.len()];
    field.for_each_near(&Aabb::from_corners(pts[0], pts[0]), |k| {
        crossed[k] |= field.shape(k).contains(pts[0]);
    });
    for w in pts.windows(2) {
        field.for_each_near(&Aabb::from_corners(w[0], w[1]), |k| {
            inside_m[k] += field.shape(k).inside_length_m(w[0], w[1]);
        });
    }
    for (c, inside) in crossed.iter_mut().zip(&inside_m) {
        *c |= *inside > GRAZE_M;
    }
    let guard = Guard { problem, crossed: &crossed, clearance_m };
    let mut pts = pts;
    let last = pts.len() - 1;
    pts[last] = guard.slide_end(pts[last - 1], pts[last]);

    // 1. put points on the stretches that run too close, and push every point out
    let mut moved = vec![pts[0]];
    for (i, w) in pts.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let end_fixed = i + 1 == last;
        if guard.edge_clearance_m(a, b) >= clearance_m {
            moved.push(b);
            continue;
        }
        let n = ((a.distance(b) / SPACING_M).ceil() as usize).max(1);
        for k in 1..=n {
            let q = a.lerp(b, k as f64 / n as f64);
            let q = if k == n && end_fixed { q } else { guard.push_out(q) };
            let from = *moved.last().unwrap_or(&a);
            // two pushed points either side of a convex corner: the edge between them cuts it
            guard.fill(from, q, BISECTIONS, &mut moved);
            moved.push(q);
        }
    }

    // 2. merge the points again wherever a straight edge keeps the clearance and the cost
    let clear: Vec<f64> = moved.iter().map(|&p| guard.point_clearance_m(p)).collect();
    let mut out = vec![moved[0]];
    let mut i = 0;
    while i + 1 < moved.len() {
        let mut j = i + 1;
        let mut along = problem.edge_cost(moved[i], moved[i + 1]);
        let mut worst = clear[i].min(clear[i + 1]);
        while j + 1 < moved.len() {
            let next = j + 1;
            let along_next = along + problem.edge_cost(moved[j], moved[next]);
            let worst_next = worst.min(clear[next]);
            let direct = problem.edge_cost(moved[i], moved[next]);
            let keeps = guard.edge_clearance_m(moved[i], moved[next]) >= worst_next.min(clearance_m) - SLACK_M;
            if direct > along_next + 1e-9 || !keeps {
                break;
            }
            (j, along, worst) = (next, along_next, worst_next);
        }
        out.push(moved[j]);
        i = j;
    }
    out
}

/// Smallest signed distance from segment `a`–`b` to `shape`, capped at `cap_m`: exact for
/// circles and for segments clear of the shape ([`Shape::segment_distance_m`]); the depth
/// of a segment that enters a sector or polygon is sampled every `SAMPLE_M` (so at most
/// a few decimetres off against a boundary of kilometre-scale curvature).
#[must_use]
pub fn segment_clearance_m(shape: &Shape, a: Vec2, b: Vec2, cap_m: f64) -> f64 {
    if let Shape::Circle(c) = shape {
        let (q, _) = crate::geometry::closest_point_on_segment(c.center_m(), a, b);
        return (q.distance(c.center_m()) - c.radius_m()).min(cap_m);
    }
    if let Some(d) = shape.segment_distance_m(a, b) {
        return d.min(cap_m);
    }
    let n = ((a.distance(b) / SAMPLE_M).ceil() as usize).max(1);
    (0..=n).map(|s| shape.signed_distance_m(a.lerp(b, s as f64 / n as f64))).fold(cap_m, f64::min)
}

/// Clearance queries against the threats a route does not cross.
struct Guard<'a> {
    problem: &'a RouteProblem<'a>,
    crossed: &'a [bool],
    clearance_m: f64,
}

impl Guard<'_> {
    /// Smallest signed distance from `p` to an uncrossed threat, capped at the clearance.
    fn point_clearance_m(&self, p: Vec2) -> f64 {
        self.nearest(p).map_or(self.clearance_m, |(sd, _)| sd.min(self.clearance_m))
    }

    /// The uncrossed threat nearest to `p` within the clearance: signed distance and
    /// outward normal.
    fn nearest(&self, p: Vec2) -> Option<(f64, Vec2)> {
        let field = self.problem.field;
        let mut best: Option<(f64, Vec2)> = None;
        field.for_each_near(&Aabb::around(p, self.clearance_m), |k| {
            if self.crossed[k] {
                return;
            }
            let (sd, n) = field.shape(k).signed_distance_with_gradient(p);
            if sd < self.clearance_m && best.is_none_or(|(b, _)| sd < b) {
                best = Some((sd, n));
            }
        });
        best
    }

    /// Smallest clearance along `a`–`b` (sampled), capped at the clearance.
    fn edge_clearance_m(&self, a: Vec2, b: Vec2) -> f64 {
        let field = self.problem.field;
        let mut near = Vec::new();
        field.for_each_near(&Aabb::from_corners(a, b).inflated(self.clearance_m), |k| {
            if !self.crossed[k] {
                near.push(k);
            }
        });
        near.iter()
            .map(|&k| segment_clearance_m(field.shape(k), a, b, self.clearance_m))
            .fold(self.clearance_m, f64::min)
    }

    /// The route's end `end` (on the arrival circle, reached from `prev`) slid along the
    /// arrival circle to the nearest point with the clearance on either side, the cheaper
    /// of the two; `end` itself when it has the clearance or no such point lies within
    /// [`END_SLIDE_M`].
    ///
    /// The cheapest arrival often lies where an evaded threat meets the arrival circle, at
    /// the tip of a wedge a flown path cannot enter without touching that threat.
    fn slide_end(&self, prev: Vec2, end: Vec2) -> Vec2 {
        if self.point_clearance_m(end) >= self.clearance_m {
            return end;
        }
        let field = self.problem.field;
        let goal = self.problem.goal;
        let r = goal.aim_radius_m();
        let a0 = (end - goal.center_m).to_angle();
        let da = END_SLIDE_STEP_M / r;
        let steps = (END_SLIDE_M / END_SLIDE_STEP_M) as usize;
        let coverage = field.coverage(end);
        let mut best: Option<(f64, Vec2)> = None;
        for sign in [1.0, -1.0] {
            for k in 1..=steps {
                let a = a0 + sign * da * k as f64;
                let q = goal.center_m + r * Vec2::new(a.cos(), a.sin());
                if field.coverage(q) > coverage || self.problem.fence.is_some_and(|f| !f.contains(q)) {
                    continue;
                }
                if self.point_clearance_m(q) >= self.clearance_m {
                    let c = self.problem.edge_cost(prev, q);
                    if best.is_none_or(|(b, _)| c < b) {
                        best = Some((c, q));
                    }
                    break;
                }
            }
        }
        best.map_or(end, |(_, q)| q)
    }

    /// Points between `a` and `b`, pushed out, appended to `out` wherever the edge `a`–`b`
    /// comes closer than the clearance allows (less the slack), by bisection `depth` deep.
    fn fill(&self, a: Vec2, b: Vec2, depth: usize, out: &mut Vec<Vec2>) {
        let want = self.point_clearance_m(a).min(self.point_clearance_m(b)) - SLACK_M;
        if depth == 0 || self.edge_clearance_m(a, b) >= want {
            return;
        }
        let m = self.push_out(a.lerp(b, 0.5));
        self.fill(a, m, depth - 1, out);
        out.push(m);
        self.fill(m, b, depth - 1, out);
    }

    /// `p` moved out along the normal of the nearest uncrossed threat until it has the
    /// clearance, as far as that is possible without entering a threat or leaving the fence.
    fn push_out(&self, p: Vec2) -> Vec2 {
        let field = self.problem.field;
        let coverage = field.coverage(p);
        let mut q = p;
        for _ in 0..4 {
            let Some((sd, n)) = self.nearest(q) else {
                break;
            };
            let mut step = self.clearance_m - sd + 1.0;
            let mut accepted = false;
            for _ in 0..4 {
                let c = q + step * n;
                let fenced = self.problem.fence.is_none_or(|f| f.contains(c));
                if fenced && field.coverage(c) <= coverage && self.point_clearance_m(c) > self.point_clearance_m(q) {
                    q = c;
                    accepted = true;
                    break;
                }
                step *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Goal;
    use crate::threat::{Circle, ThreatField};

    fn problem(field: &ThreatField, weight: f64) -> RouteProblem<'_> {
        let goal = Goal { center_m: Vec2::new(20_000.0, 0.0), radius_m: 1_000.0 };
        RouteProblem {
            field,
            exposure_weight: weight,
            goal,
            fence: None,
            start_m: Vec2::ZERO,
            region: Aabb::from_corners(Vec2::new(-5_000.0, -10_000.0), Vec2::new(25_000.0, 10_000.0)),
            airspace: None,
        }
    }

    /// Smallest distance from the polyline to the circle's boundary, by fine sampling.
    fn min_gap_m(pts: &[Vec2], center: Vec2, radius_m: f64) -> f64 {
        let mut worst = f64::INFINITY;
        for w in pts.windows(2) {
            for s in 0..=1000 {
                let p = w[0].lerp(w[1], f64::from(s) / 1000.0);
                worst = worst.min(p.distance(center) - radius_m);
            }
        }
        worst
    }

    #[test]
    fn a_route_hugging_a_circle_is_moved_to_the_clearance() {
        let center = Vec2::new(10_000.0, 0.0);
        let r = 3_000.0;
        let field = ThreatField::new(vec![(0, Shape::Circle(Circle::new(center, r)))]);
        let p = problem(&field, 10.0);
        // the tight route: tangent, arc over the top 2 m off the boundary, tangent
        let end = Vec2::new(20_000.0, 0.0);
        let tangent = (r / 10_000.0).acos();
        let mut pts = vec![Vec2::ZERO];
        for k in 0..=60 {
            let a = std::f64::consts::PI - tangent - (std::f64::consts::PI - 2.0 * tangent) * f64::from(k) / 60.0;
            pts.push(center + (r + 2.0) * Vec2::new(a.cos(), a.sin()));
        }
        pts.push(end);
        let gap = min_gap_m(&pts, center, r);
        assert!(gap > 0.0 && gap < 3.0, "test route gap {gap}");
        let before = p.polyline_cost(&pts);
        let out = keep_clear(&p, pts, ROUTE_CLEARANCE_M);
        let gap = min_gap_m(&out, center, r);
        assert!(gap >= ROUTE_CLEARANCE_M - SLACK_M - 0.5, "gap {gap}");
        let after = p.polyline_cost(&out);
        // going around 40 m further out costs about 40 m × the angle turned (≈ 0.4π)
        assert!(after - before < 40.0 * std::f64::consts::PI * 0.4 + 10.0, "{before} → {after}");
        assert!(after > before - 1.0, "cost should not drop: {before} → {after}");
        assert_eq!(out.first(), Some(&Vec2::ZERO));
        assert_eq!(out.last(), Some(&end));
    }

    #[test]
    fn a_crossed_threat_keeps_its_crossing() {
        let center = Vec2::new(10_000.0, 0.0);
        let field = ThreatField::new(vec![(0, Shape::Circle(Circle::new(center, 3_000.0)))]);
        let p = problem(&field, 0.1);
        let pts = vec![Vec2::ZERO, Vec2::new(19_000.0, 0.0)];
        let out = keep_clear(&p, pts.clone(), ROUTE_CLEARANCE_M);
        assert_eq!(out, pts);
    }

    #[test]
    fn a_narrow_gap_is_threaded_without_entering_either_side() {
        // two circles 30 m apart: the route between them cannot get 40 m from both
        let r = 2_000.0;
        let a = Vec2::new(10_000.0, r + 15.0);
        let b = Vec2::new(10_000.0, -r - 15.0);
        let field =
            ThreatField::new(vec![(0, Shape::Circle(Circle::new(a, r))), (1, Shape::Circle(Circle::new(b, r)))]);
        let p = problem(&field, 10.0);
        let pts = vec![Vec2::ZERO, Vec2::new(10_000.0, 5.0), Vec2::new(19_000.0, 0.0)];
        let before = p.polyline_cost(&pts);
        let out = keep_clear(&p, pts, ROUTE_CLEARANCE_M);
        assert!((p.polyline_cost(&out) - before).abs() < 1.0, "exposure must not rise");
        assert!(min_gap_m(&out, a, r) > 0.0 && min_gap_m(&out, b, r) > 0.0);
    }
}
