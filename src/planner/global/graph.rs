//! Graph search for the global route.
//!
//! Nodes: a square grid over the search region; nodes a few metres outside every threat
//! boundary, spaced at half the grid step, plus two at each corner (so that narrow gaps and
//! boundary-hugging routes exist in the graph); nodes on the arrival circle; the start.
//! Edges join every pair of nodes closer than [`NEIGHBOUR_RADIUS_STEPS`] grid steps, with the
//! exact segment cost of [`RouteProblem::edge_cost`]. Dijkstra runs from the start until the
//! first arrival node is settled.

use super::RouteProblem;
use crate::geometry::{Aabb, Vec2, rotate};
use crate::threat::Shape;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::Instant;

/// Grid nodes along the longer side of the region.
pub const GRID_NODES: usize = 48;
/// Edges join nodes closer than this many grid steps.
pub const NEIGHBOUR_RADIUS_STEPS: f64 = 2.5;
/// Distance of boundary nodes outside the boundary, m.
pub const BOUNDARY_OFFSET_M: f64 = 25.0;

/// Grid step for a region, m.
#[must_use]
pub fn grid_spacing_m(region: &Aabb) -> f64 {
    (region.size().max_element() / GRID_NODES as f64).max(1.0)
}

/// A node in a search's queue, least `cost` first (ties to the lower node).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Entry {
    pub(super) cost: f64,
    pub(super) node: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.cost.total_cmp(&self.cost).then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Points just outside the boundary of `shape`, about `spacing_m` apart, with extra points at
/// corners.
#[must_use]
pub fn boundary_nodes(shape: &Shape, spacing_m: f64, offset_m: f64) -> Vec<Vec2> {
    let mut out = Vec::new();
    let arc = |out: &mut Vec<Vec2>, c: Vec2, r: f64, a0: f64, sweep: f64| {
        let n = ((r * sweep.abs() / spacing_m).ceil() as usize).max(1);
        for k in 0..=n {
            let a = a0 + sweep * k as f64 / n as f64;
            out.push(c + r * Vec2::new(a.cos(), a.sin()));
        }
    };
    let edge = |out: &mut Vec<Vec2>, a: Vec2, b: Vec2, normal: Vec2| {
        let n = ((a.distance(b) / spacing_m).ceil() as usize).max(1);
        for k in 1..n {
            out.push(a.lerp(b, k as f64 / n as f64) + offset_m * normal);
        }
    };
    match shape {
        Shape::Circle(c) => arc(&mut out, c.center_m(), c.radius_m() + offset_m, 0.0, std::f64::consts::TAU),
        Shape::Sector(s) => {
            let half = 0.5 * s.span_rad();
            let r = s.radius_m();
            let c = s.center_m();
            if half >= std::f64::consts::PI {
                arc(&mut out, c, r + offset_m, 0.0, std::f64::consts::TAU);
            } else {
                let a0 = s.axis_rad() - half;
                arc(&mut out, c, r + offset_m, a0, 2.0 * half);
                let e_cw = Vec2::new(a0.cos(), a0.sin());
                let e_ccw = rotate(e_cw, 2.0 * half);
                let n_cw = Vec2::new(e_cw.y, -e_cw.x);
                let n_ccw = Vec2::new(-e_ccw.y, e_ccw.x);
                edge(&mut out, c, c + r * e_cw, n_cw);
                edge(&mut out, c, c + r * e_ccw, n_ccw);
                // corners: the apex and both tips, approached from either side
                let back = -Vec2::new(s.axis_rad().cos(), s.axis_rad().sin());
                for p in [c + offset_m * n_cw, c + offset_m * n_ccw, c + offset_m * back] {
                    out.push(p);
                }
                for (e, n) in [(e_cw, n_cw), (e_ccw, n_ccw)] {
                    let tip = c + r * e;
                    out.push(tip + offset_m * n);
                    out.push(tip + offset_m * (n + e).normalize());
                }
            }
        }
        Shape::Polygon(g) if g.vertices_m().len() > crate::threat::INDEXED_VERTICES => {
            polygon_nodes_by_arc(g, spacing_m, offset_m, &mut out);
        }
        Shape::Polygon(g) => {
            let ccw = g.signed_area_m2() >= 0.0;
            let vs = g.vertices_m();
            let k = vs.len();
            let normal = |a: Vec2, b: Vec2| {
                let e = (b - a).normalize_or_zero();
                if ccw { Vec2::new(e.y, -e.x) } else { Vec2::new(-e.y, e.x) }
            };
            for i in 0..k {
                let (a, b) = (vs[i], vs[(i + 1) % k]);
                let n = normal(a, b);
                edge(&mut out, a, b, n);
                let n_prev = normal(vs[(i + k - 1) % k], a);
                out.push(a + offset_m * n);
                out.push(a + offset_m * n_prev);
                let bis = (n + n_prev).normalize_or_zero();
                if bis != Vec2::ZERO {
                    out.push(a + offset_m * bis);
                }
            }
        }
    }
    out
}

/// Turn at a vertex above which a polygon of many vertices gets corner nodes, rad (15°).
const SHARP_TURN_RAD: f64 = 0.26;

/// Boundary nodes of a polygon of many vertices ([`crate::threat::INDEXED_VERTICES`]): one
/// every `spacing_m` of its ring, and corner nodes only at sharp corners, at most one set
/// per quarter spacing. Three nodes at each of the 2 000 vertices of a polygon drawn as a
/// circle crowded thousands of nodes onto its rim, each the neighbour of a thousand others,
/// and its route took longer than any budget; the nodes of a rim drawn with more vertices
/// are the same as with fewer.
fn polygon_nodes_by_arc(g: &crate::threat::Polygon, spacing_m: f64, offset_m: f64, out: &mut Vec<Vec2>) {
    let ccw = g.signed_area_m2() >= 0.0;
    let vs = g.vertices_m();
    let k = vs.len();
    let normal = |a: Vec2, b: Vec2| {
        let e = (b - a).normalize_or_zero();
        if ccw { Vec2::new(e.y, -e.x) } else { Vec2::new(-e.y, e.x) }
    };
    let mut to_next = 0.0;
    let mut last_corner: Option<Vec2> = None;
    for i in 0..k {
        let (prev, a, b) = (vs[(i + k - 1) % k], vs[i], vs[(i + 1) % k]);
        let n = normal(a, b);
        let n_prev = normal(prev, a);
        let turn = n_prev.perp_dot(n).atan2(n_prev.dot(n)).abs();
        if turn > SHARP_TURN_RAD && last_corner.is_none_or(|c| c.distance(a) > 0.25 * spacing_m) {
            out.push(a + offset_m * n);
            out.push(a + offset_m * n_prev);
            let bis = (n + n_prev).normalize_or_zero();
            if bis != Vec2::ZERO {
                out.push(a + offset_m * bis);
            }
            last_corner = Some(a);
        }
        // nodes along the edge, continuing the spacing from the edge before
        let len = a.distance(b);
        let mut at = to_next;
        while at < len {
            out.push(a.lerp(b, at / len) + offset_m * n);
            at += spacing_m;
        }
        to_next = at - len;
    }
}

/// All nodes of the search graph: `(position, is_arrival)`. The start is node 0. `None` when
/// `deadline` passes first.
fn nodes(problem: &RouteProblem<'_>, deadline: Option<Instant>) -> Option<Vec<(Vec2, bool)>> {
    let region = problem.region;
    let h = grid_spacing_m(&region);
    let keep = |p: Vec2| region.contains(p) && !problem.goal.contains(p) && problem.fence.is_none_or(|f| f.contains(p));
    let mut out = vec![(problem.start_m, false)];
    let nx = (region.size().x / h).floor() as usize;
    let ny = (region.size().y / h).floor() as usize;
    for iy in 0..=ny {
        for ix in 0..=nx {
            let p = region.min + Vec2::new(ix as f64 * h, iy as f64 * h);
            if keep(p) {
                out.push((p, false));
            }
        }
    }
    let spacing = 0.5 * h;
    let mut near = Vec::new();
    problem.field.near(&region, &mut near);
    for k in near {
        if deadline.is_some_and(|d| Instant::now() >= d) {
            return None;
        }
        for p in boundary_nodes(problem.field.shape(k), spacing, BOUNDARY_OFFSET_M) {
            if keep(p) {
                out.push((p, false));
            }
        }
    }
    // arrival nodes just inside the arrival circle
    let g = problem.goal;
    let n = ((std::f64::consts::TAU * g.radius_m / spacing).ceil() as usize).max(32);
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let p = g.center_m + g.aim_radius_m() * Vec2::new(a.cos(), a.sin());
        if problem.fence.is_none_or(|f| f.contains(p)) {
            out.push((p, true));
        }
    }
    Some(out)
}

/// Edge costs between two looks at the clock: a clock reading costs about as much as one
/// edge against a few small threats.
const EDGES_PER_CHECK: usize = 64;

/// Why [`search_until`] found no path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchFailure {
    /// No path reaches the arrival circle (only possible with a fence, or with infinite λ).
    Unreachable,
    /// The deadline passed before the search ended.
    OutOfTime,
}

/// Cheapest graph path from the start to the arrival circle, as a polyline.
#[must_use]
pub fn search(problem: &RouteProblem<'_>) -> Option<Vec<Vec2>> {
    search_until(problem, None).ok()
}

/// As [`search`], giving up once `deadline` has passed. It is checked at every settled node
/// and every `EDGES_PER_CHECK` edge costs within one: a node among the thousands a large
/// polygon puts on its boundary has thousands of neighbours, and a check every 256 settled
/// nodes let a star of 5 000 vertices search for minutes past a budget of 0.05 s.
///
/// # Errors
/// [`SearchFailure::Unreachable`] or [`SearchFailure::OutOfTime`].
pub fn search_until(problem: &RouteProblem<'_>, deadline: Option<Instant>) -> Result<Vec<Vec2>, SearchFailure> {
    let nodes = nodes(problem, deadline).ok_or(SearchFailure::OutOfTime)?;
    let region = problem.region;
    let h = grid_spacing_m(&region);
    let radius = NEIGHBOUR_RADIUS_STEPS * h;
    // bucket grid for neighbour queries
    let cell = radius;
    let bmin = region.min - Vec2::splat(radius);
    let cols = ((region.size().x + 2.0 * radius) / cell).ceil() as usize + 1;
    let rows = ((region.size().y + 2.0 * radius) / cell).ceil() as usize + 1;
    let cell_of = |p: Vec2| {
        let c = ((p.x - bmin.x) / cell).floor().clamp(0.0, (cols - 1) as f64) as usize;
        let r = ((p.y - bmin.y) / cell).floor().clamp(0.0, (rows - 1) as f64) as usize;
        (c, r)
    };
    let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); cols * rows];
    for (i, (p, _)) in nodes.iter().enumerate() {
        let (c, r) = cell_of(*p);
        buckets[r * cols + c].push(i);
    }
    let mut dist = vec![f64::INFINITY; nodes.len()];
    let mut parent = vec![usize::MAX; nodes.len()];
    let mut done = vec![false; nodes.len()];
    // A*: every edge costs at least its length, so the straight distance to the arrival
    // nodes' circle is a consistent lower bound of the cost left, and the first arrival node
    // settled is still the cheapest one
    let goal = problem.goal;
    let arrival_r = goal.aim_radius_m();
    let lower_bound = |p: Vec2| (p.distance(goal.center_m) - arrival_r).max(0.0);
    let mut heap = BinaryHeap::new();
    dist[0] = 0.0;
    heap.push(Entry { cost: lower_bound(nodes[0].0), node: 0 });
    let r2 = radius * radius;
    let past = || deadline.is_some_and(|d| Instant::now() >= d);
    let mut edges = 0usize;
    while let Some(Entry { node, .. }) = heap.pop() {
        if done[node] {
            continue;
        }
        let cost = dist[node];
        if past() {
            return Err(SearchFailure::OutOfTime);
        }
        done[node] = true;
        let (p, arrival) = nodes[node];
        if arrival {
            let mut path = vec![p];
            let mut k = node;
            while parent[k] != usize::MAX {
                k = parent[k];
                path.push(nodes[k].0);
            }
            path.reverse();
            return Ok(path);
        }
        let (c, r) = cell_of(p);
        for rr in r.saturating_sub(1)..=(r + 1).min(rows - 1) {
            for cc in c.saturating_sub(1)..=(c + 1).min(cols - 1) {
                for &v in &buckets[rr * cols + cc] {
                    if done[v] {
                        continue;
                    }
                    let q = nodes[v].0;
                    if p.distance_squared(q) > r2 {
                        continue;
                    }
                    edges += 1;
                    if edges % EDGES_PER_CHECK == 0 && past() {
                        return Err(SearchFailure::OutOfTime);
                    }
                    let w = problem.edge_cost(p, q);
                    if !w.is_finite() {
                        continue;
                    }
                    let nd = cost + w;
                    if nd < dist[v] {
                        dist[v] = nd;
                        parent[v] = node;
                        heap.push(Entry { cost: nd + lower_bound(q), node: v });
                    }
                }
            }
        }
    }
    Err(SearchFailure::Unreachable)
}
