//! Refinement of a graph path into a near-optimal polyline under the exact cost.
//!
//! Graph paths zig-zag along the few edge directions a graph offers and bend only at nodes.
//! Three steps remove both errors without leaving the path's corridor:
//!
//! - *shortcut*: drop every vertex whose removal does not raise the exact cost;
//! - *split*: add a vertex at every threat-boundary crossing (where an optimal path may
//!   refract) and in the middle of long edges (where it may need to bend around a boundary);
//! - *relax*: a pattern search moves each vertex along and across the path, and the last one
//!   along the arrival circle, accepting moves that lower the exact cost, with steps halving
//!   from half a grid step down to [`FINEST_STEP_M`].
//!
//! The exact cost is piecewise smooth with kinks where a segment grazes a threat, which is
//! where derivative-free moves are more robust than gradients.

use super::RouteProblem;
use crate::geometry::Vec2;
use crate::threat::Intervals;
use std::time::Instant;

/// Smallest pattern-search step, m.
pub const FINEST_STEP_M: f64 = 2.0;
/// Rounds of split-and-relax.
const ROUNDS: usize = 2;
/// Most sweeps over all vertices at one step size.
const SWEEPS_PER_STEP: usize = 12;

/// Refines `path` (start first, last point on the arrival circle) for `problem`.
#[must_use]
pub fn refine(problem: &RouteProblem<'_>, path: Vec<Vec2>, grid_step_m: f64) -> Vec<Vec2> {
    refine_until(problem, path, grid_step_m, None)
}

/// As [`refine`], but stops improving once `deadline` has passed. Every intermediate path
/// is a valid route (same ends, never costlier than the graph path), so stopping early only
/// gives a less tight route.
#[must_use]
pub fn refine_until(
    problem: &RouteProblem<'_>,
    path: Vec<Vec2>,
    grid_step_m: f64,
    deadline: Option<Instant>,
) -> Vec<Vec2> {
    let mut pts = shortcut(problem, path);
    for _ in 0..ROUNDS {
        if past(deadline) {
            break;
        }
        pts = split(problem, &pts, 2.0 * grid_step_m);
        relax(problem, &mut pts, 0.5 * grid_step_m, deadline);
        pts = shortcut(problem, pts);
    }
    pts
}

fn past(deadline: Option<Instant>) -> bool {
    deadline.is_some_and(|d| Instant::now() >= d)
}

/// Greedy shortcutting: from each kept vertex jump to the farthest one that the direct edge
/// reaches at no higher cost.
fn shortcut(problem: &RouteProblem<'_>, pts: Vec<Vec2>) -> Vec<Vec2> {
    if pts.len() <= 2 {
        return pts;
    }
    let n = pts.len();
    // cumulative cost along the path
    let mut cum = vec![0.0; n];
    for i in 1..n {
        cum[i] = cum[i - 1] + problem.edge_cost(pts[i - 1], pts[i]);
    }
    let mut out = vec![pts[0]];
    let mut i = 0;
    while i < n - 1 {
        let mut best = i + 1;
        for j in (i + 2..n).rev() {
            let direct = problem.edge_cost(pts[i], pts[j]);
            if direct <= cum[j] - cum[i] + 1e-9 {
                best = j;
                break;
            }
        }
        out.push(pts[best]);
        i = best;
    }
    out
}

/// Adds vertices at boundary crossings and splits edges longer than `max_edge_m`.
fn split(problem: &RouteProblem<'_>, pts: &[Vec2], max_edge_m: f64) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(pts.len() * 3);
    let mut cuts: Vec<f64> = Vec::new();
    let mut iv = Intervals::new();
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        out.push(a);
        cuts.clear();
        let region = crate::geometry::Aabb::from_corners(a, b);
        problem.field.for_each_near(&region, |k| {
            iv.clear();
            problem.field.shape(k).inside_intervals(a, b, &mut iv);
            for (t0, t1) in iv.iter() {
                for t in [t0, t1] {
                    if t > 1e-6 && t < 1.0 - 1e-6 {
                        cuts.push(t);
                    }
                }
            }
        });
        let n = (a.distance(b) / max_edge_m).ceil() as usize;
        for k in 1..n {
            cuts.push(k as f64 / n as f64);
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|x, y| (*x - *y).abs() < 1e-6);
        out.extend(cuts.iter().map(|&t| a.lerp(b, t)));
    }
    out.extend(pts.last());
    out
}

/// Pattern search on vertex positions.
///
/// Edge costs are cached, and a vertex is looked at again at the same step only when it or
/// a neighbour moved since it was last found stuck.
fn relax(problem: &RouteProblem<'_>, pts: &mut [Vec2], first_step_m: f64, deadline: Option<Instant>) {
    let n = pts.len();
    if n < 2 {
        return;
    }
    let g = problem.goal;
    let mut edge: Vec<f64> = pts.windows(2).map(|w| problem.edge_cost(w[0], w[1])).collect();
    let mut step = first_step_m.max(FINEST_STEP_M);
    loop {
        let mut dirty = vec![true; n];
        for _ in 0..SWEEPS_PER_STEP {
            if past(deadline) {
                return;
            }
            let mut improved = false;
            for i in 1..n {
                if !dirty[i] {
                    continue;
                }
                dirty[i] = false;
                let p = pts[i];
                let last = i + 1 == n;
                let here = edge[i - 1] + if last { 0.0 } else { edge[i] };
                let candidates: [Vec2; 4] = if !last {
                    let along = (pts[i + 1] - pts[i - 1]).normalize_or_zero();
                    let along = if along == Vec2::ZERO { Vec2::X } else { along };
                    let across = along.perp();
                    [p + step * along, p - step * along, p + step * across, p - step * across]
                } else {
                    // the last vertex slides along the arrival circle
                    let r = g.aim_radius_m();
                    let a = (p - g.center_m).to_angle();
                    let da = step / g.radius_m;
                    let on = |x: f64| g.center_m + r * Vec2::new(x.cos(), x.sin());
                    [on(a + da), on(a - da), on(a + 2.0 * da), on(a - 2.0 * da)]
                };
                let mut best = (here, p, 0.0, 0.0);
                for q in candidates {
                    let before = problem.edge_cost(pts[i - 1], q);
                    if before >= best.0 {
                        continue;
                    }
                    let after = if last { 0.0 } else { problem.edge_cost(q, pts[i + 1]) };
                    let c = before + after;
                    if c < best.0 - 1e-9 {
                        best = (c, q, before, after);
                    }
                }
                if best.1 != p {
                    pts[i] = best.1;
                    edge[i - 1] = best.2;
                    if !last {
                        edge[i] = best.3;
                    }
                    improved = true;
                    dirty[i] = true;
                    dirty[i - 1] = true;
                    if !last {
                        dirty[i + 1] = true;
                    }
                }
            }
            if !improved {
                break;
            }
        }
        if step <= FINEST_STEP_M {
            break;
        }
        step = (0.5 * step).max(FINEST_STEP_M);
    }
}
