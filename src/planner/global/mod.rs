//! The global view: a near-optimal route for the whole mission under the same cost.
//!
//! A receding horizon that only sees three segments goes left or right around a cluster by
//! accident. Before the first horizon, the planner therefore solves the whole mission as a
//! weighted-region shortest path, `min ∫ (1 + λ·n(x)) ds` with `n(x)` the number of static
//! threats covering `x`, ending on the arrival circle:
//!
//! 1. [`graph`]: Dijkstra over a graph of grid nodes, nodes just outside every threat
//!    boundary (so gaps narrower than the grid are still seen and routes can hug a boundary)
//!    and nodes on the arrival circle, with edges whose cost is exact (every segment is clipped
//!    against the true shapes);
//! 2. [`refine`]: the graph path is shortcut, given a vertex at every boundary crossing, and
//!    relaxed by a pattern search on the exact cost, so crossing points slide to where the
//!    weighted length is least (Snell's law at threat boundaries) and arcs around threats
//!    tighten;
//! 3. [`clearance`]: the route is moved off the boundaries of the threats it does not cross,
//!    so that a flyable path following it has room.
//!
//! The result, a [`Route`], seeds every horizon and supplies its cost-to-go.

pub mod clearance;
pub mod graph;
pub mod profile;
pub mod refine;
pub mod timed;

use crate::airspace::Airspace;
use crate::geometry::{Aabb, Vec2};
use crate::scenario::{Fence, Goal, Scenario};
use crate::threat::ThreatField;
pub use graph::SearchFailure;
use std::time::Instant;

/// The cost model shared by the graph search and the refinement.
#[derive(Debug, Clone, Copy)]
pub struct RouteProblem<'a> {
    /// Static threats.
    pub field: &'a ThreatField,
    /// λ; `f64::INFINITY` forbids entering any threat.
    pub exposure_weight: f64,
    /// Arrival circle.
    pub goal: Goal,
    /// Hard boundary.
    pub fence: Option<&'a Fence>,
    /// Where the route starts, m.
    pub start_m: Vec2,
    /// Region searched, m.
    pub region: Aabb,
    /// Where altitude is planned: exposure is then weighed by the airspace's best coverage
    /// (the fewest volumes over any flyable altitude), sampled along each edge, and ground
    /// that no altitude clears is impassable. `field` then holds every threat's footprint,
    /// for the graph's boundary nodes.
    pub airspace: Option<&'a Airspace>,
}

impl<'a> RouteProblem<'a> {
    /// The problem of `scenario` from `start_m` over `field` (its static threats) with
    /// exposure weight λ, searched over the default region.
    #[must_use]
    pub fn for_scenario(scenario: &'a Scenario, field: &'a ThreatField, exposure_weight: f64, start_m: Vec2) -> Self {
        let fence = scenario.fence.as_ref();
        RouteProblem {
            field,
            exposure_weight,
            goal: scenario.goal,
            fence,
            start_m,
            region: scenario.search_region(start_m),
            airspace: scenario.airspace().map(AsRef::as_ref),
        }
    }

    /// Exact cost of the straight segment `a`–`b`, m: length plus λ times the length inside
    /// threats; infinite when it leaves the fence or, with infinite λ, enters a threat.
    #[must_use]
    pub fn edge_cost(&self, a: Vec2, b: Vec2) -> f64 {
        if let Some(f) = self.fence {
            if !f.contains(a) || !f.contains(b) {
                return f64::INFINITY;
            }
        }
        if let Some(air) = self.airspace {
            return self.coverage_cost(air, a, b);
        }
        let inside = self.field.inside_length_m(a, b);
        if self.exposure_weight.is_infinite() {
            return if inside > 0.0 { f64::INFINITY } else { a.distance(b) };
        }
        a.distance(b) + self.exposure_weight * inside
    }

    /// Cost of `a`–`b` where altitude is planned: its length plus λ times the best
    /// coverage averaged over samples at most half a coverage cell apart (each at the middle
    /// of its stretch); infinite over ground no altitude clears.
    fn coverage_cost(&self, air: &Airspace, a: Vec2, b: Vec2) -> f64 {
        let len = a.distance(b);
        let n = ((len / (0.5 * air.coverage_step_m())).ceil() as usize).max(1);
        let mut mean = air.mean_best_coverage(a, b, n);
        if !mean.is_finite() && self.near_the_ends(a, b) {
            mean = self.mean_coverage_near_the_ends(air, a, b, n);
        }
        if !mean.is_finite() {
            return f64::INFINITY;
        }
        let exposure = len * mean;
        if self.exposure_weight.is_infinite() {
            return if exposure > 0.0 { f64::INFINITY } else { len };
        }
        len + self.exposure_weight * exposure
    }

    /// Whether `a`–`b` comes within [`END_ESCAPE_M`] of the start or the arrival circle.
    fn near_the_ends(&self, a: Vec2, b: Vec2) -> bool {
        let reach = |c: Vec2, r: f64| crate::geometry::point_segment_distance(c, a, b) <= r + END_ESCAPE_M;
        reach(self.start_m, 0.0) || reach(self.goal.center_m, self.goal.radius_m)
    }

    /// [`Airspace::mean_best_coverage`], but counting as uncovered the points near the start
    /// or the arrival circle whose own ground the DEM knows and whose envelope (the highest
    /// ground within its radius) reaches past the DEM's edge: a mission may start or end at
    /// the edge of its DEM (the loader asks only that the DEM cover them), and there the
    /// envelope alone would wall the route in. Ground above the ceiling stays unflyable.
    fn mean_coverage_near_the_ends(&self, air: &Airspace, a: Vec2, b: Vec2, n: usize) -> f64 {
        let terrain = air.terrain();
        air.mean_best_coverage_or(a, b, n, |x| {
            let near = x.distance(self.start_m) <= END_ESCAPE_M
                || x.distance(self.goal.center_m) <= self.goal.radius_m + END_ESCAPE_M;
            let known = terrain.and_then(|t| t.height_m(x)).is_some_and(|g| g + air.clearance_m() <= air.ceiling_m());
            if near && known && !air.lowest_safe_m(x).0.is_finite() { 0.0 } else { f64::INFINITY }
        })
    }

    /// Exact cost of a polyline, m.
    #[must_use]
    pub fn polyline_cost(&self, points: &[Vec2]) -> f64 {
        points.windows(2).map(|w| self.edge_cost(w[0], w[1])).sum()
    }
}

/// How far from the start and the arrival circle the route may cross ground the DEM knows
/// but whose envelope reaches past its edge, m (see
/// [`RouteProblem::mean_coverage_near_the_ends`]).
const END_ESCAPE_M: f64 = 1_500.0;

/// A polyline route from the start to the arrival circle.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Vertices, m; the first is the start, the last lies on the arrival circle.
    pub points: Vec<Vec2>,
    /// Exact mission cost of the route, m.
    pub cost_m: f64,
    /// Length, m.
    pub length_m: f64,
}

impl Route {
    /// Builds a route from its vertices.
    #[must_use]
    pub fn new(problem: &RouteProblem<'_>, points: Vec<Vec2>) -> Self {
        let cost_m = problem.polyline_cost(&points);
        let length_m = points.windows(2).map(|w| w[0].distance(w[1])).fold(0.0, |a, b| a + b);
        Self { points, cost_m, length_m }
    }

    /// The route with extra vertices so that no edge is longer than `spacing_m`.
    #[must_use]
    pub fn densified(&self, spacing_m: f64) -> Vec<Vec2> {
        let mut out = Vec::with_capacity(self.points.len() * 2);
        for w in self.points.windows(2) {
            let n = ((w[0].distance(w[1]) / spacing_m).ceil() as usize).max(1);
            for k in 0..n {
                out.push(w[0].lerp(w[1], k as f64 / n as f64));
            }
        }
        out.extend(self.points.last());
        out
    }

    /// Point at arc length `s_m` from the start (clamped to the ends).
    #[must_use]
    pub fn point_at(&self, s_m: f64) -> Vec2 {
        let mut left = s_m.max(0.0);
        for w in self.points.windows(2) {
            let l = w[0].distance(w[1]);
            if left <= l && l > 0.0 {
                return w[0].lerp(w[1], left / l);
            }
            left -= l;
        }
        self.points.last().copied().unwrap_or(Vec2::ZERO)
    }

    /// Arc length of the point of the route closest to `p`, searching from `from_s_m` on.
    #[must_use]
    pub fn project(&self, p: Vec2, from_s_m: f64) -> f64 {
        let mut s0 = 0.0;
        let mut best = (f64::INFINITY, from_s_m);
        for w in self.points.windows(2) {
            let l = w[0].distance(w[1]);
            if s0 + l >= from_s_m {
                let (q, t) = crate::geometry::closest_point_on_segment(p, w[0], w[1]);
                let s = (s0 + t * l).max(from_s_m);
                let d = p.distance(q);
                if d < best.0 {
                    best = (d, s);
                }
            }
            s0 += l;
        }
        best.1
    }
}

/// Plans the route for `problem`: graph search, then refinement.
///
/// `None` when no route reaches the arrival circle (only possible with a fence, or with
/// infinite λ when the arrival circle is covered or walled off).
#[must_use]
pub fn plan_route(problem: &RouteProblem<'_>) -> Option<Route> {
    plan_route_until(problem, None).ok()
}

/// As [`plan_route`], within a wall-time `deadline`: the graph search gives up when it
/// passes, the refinement stops improving (its route so far is still valid).
///
/// # Errors
/// [`SearchFailure::Unreachable`] when no route reaches the arrival circle,
/// [`SearchFailure::OutOfTime`] when the graph search did not finish in time.
pub fn plan_route_until(problem: &RouteProblem<'_>, deadline: Option<Instant>) -> Result<Route, SearchFailure> {
    let path = graph::search_until(problem, deadline)?;
    let refined = refine::refine_until(problem, path, graph::grid_spacing_m(&problem.region), deadline);
    // in the plane, off the boundaries of the threats the route does not cross; with
    // altitude the route may pass over or under them, and its profile keeps the margins
    let cleared = if problem.airspace.is_some() {
        refined
    } else {
        clearance::keep_clear(problem, refined, clearance::ROUTE_CLEARANCE_M)
    };
    Ok(Route::new(problem, cleared))
}
