//! A route past moving threats that hold their velocity: the shortest way to the arrival
//! circle, flown at one speed of the band, that keeps every threat's clearance as predicted.
//!
//! The horizons see three segments ahead. Among threats that converge on the way they dodge
//! one and meet the next, and pass each on whichever side is cheaper at that replan; the
//! cost-to-go's look-ahead prices one chord at a time. A route that sees every known threat
//! through its whole flight chooses the way past the group once. Speed is half of it:
//! letting a threat pass costs no distance.
//!
//! Two searches run at each of nine speeds, and the cheaper way wins:
//! - through at most one turning point, exhaustive over a grid: each leg is checked in
//!   closed form (the closest approach of two points in uniform motion), and the candidates
//!   are tried cheapest first (a candidate's cost does not depend on its speed), so the
//!   first that keeps clear is the best and the rest are never checked;
//! - any polyline on a lattice, by an any-angle A* whose nodes are reached at the time their
//!   path takes (`TimedSearch::lattice_path`): it passes threats met one after another on
//!   different sides, which one turning point cannot.
//!
//! With every threat known from the start, over the 111 encounters among 200 random scenes
//! of `examples/avoidance` (seeds from 1), the best one-turn way has a median extra
//! length of 0.20 km against the straight line (worst 3.07 km), the better of the two 0.17 km
//! (worst 1.61 km).

use super::graph::Entry;
use crate::geometry::{Aabb, Vec2};
use crate::scenario::{ARRIVAL_INSET_M, Fence, Goal};

/// Spacing of the first grid of turning points and of the polyline search's lattice, m, in
/// a search region of up to [`MAX_STEPS_PER_SIDE`] kilometres a side.
const COARSE_STEP_M: f64 = 1_000.0;
/// Most grid steps along a side of the search region: a wider region gets a coarser grid, so
/// that a search over a continent costs what one over 150 km does.
const MAX_STEPS_PER_SIDE: f64 = 150.0;
/// Spacing of the grid around the best coarse point, as a share of the coarse spacing, and
/// its half-width in steps.
const FINE_SHARE: f64 = 0.1;
const FINE_HALF_STEPS: i32 = 10;
/// Speeds tried, as shares of the way from the least to the largest speed of the band.
const SPEED_SHARES: [f64; 9] = [0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0];

/// The speeds tried in the band `(lo, hi)`, m/s, slowest first.
fn band_speeds((lo, hi): (f64, f64)) -> Vec<f64> {
    SPEED_SHARES.iter().map(|s| lo + s * (hi - lo)).collect()
}

/// A moving threat as the route sees it: where it is now, how it moves, how far to keep
/// from its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre now, m.
    pub center_m: Vec2,
    /// Velocity, m/s.
    pub velocity_mps: Vec2,
    /// Least distance of the route from the centre, m.
    pub clearance_m: f64,
}

/// A route flown at one speed from now.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedRoute {
    /// Vertices, m: the start, the turning points, the entry into the arrival circle.
    pub points: Vec<Vec2>,
    /// Ground speed along it, m/s.
    pub speed_mps: f64,
    /// Length, m.
    pub length_m: f64,
}

/// How far inside a fence the route's turning points keep, m: the horizons round a corner
/// on its inside, but a turn onto a leg along an edge can swing past it.
const FENCE_ROOM_M: f64 = 500.0;

/// What the search may choose from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedSearch<'a> {
    /// Where the route starts (now), m.
    pub start_m: Vec2,
    /// The present heading, a unit vector: turning away from it costs the extra length of a
    /// turn at `turn_radius_m`.
    pub heading: Vec2,
    /// Least turn radius at the speeds of the band, m.
    pub turn_radius_m: f64,
    /// Arrival circle.
    pub goal: Goal,
    /// Speed band, m/s.
    pub speed_mps: (f64, f64),
    /// Speed now, m/s.
    pub start_mps: f64,
    /// How long a change of speed takes, s (see [`Pace`]).
    pub ramp_s: f64,
    /// Where turning points may lie. Not only within the sensing range: kept within it, the
    /// turning points of a way round a group sensed one threat at a time led into the pocket
    /// between them (a test scene flew 44 km extra instead of 5.7).
    pub region: Aabb,
    /// The fence the route must keep inside (convex, so a leg between two points inside it
    /// is inside it): turning points keep 500 m from its edges, and the entry into
    /// the arrival circle lies inside it.
    pub fence: Option<&'a Fence>,
}

/// Whether a point leaving `a` at time `t0_s` with velocity `u` keeps `d`'s clearance for
/// `dur_s`.
fn leg_clear(a: Vec2, u: Vec2, t0_s: f64, dur_s: f64, d: &Disc) -> bool {
    // the offset from the threat's centre at time t0 + τ is d0 + τ·dv
    let d0 = a - (d.center_m + t0_s * d.velocity_mps);
    let dv = u - d.velocity_mps;
    let vv = dv.length_squared();
    let tau = if vv > 0.0 { (-d0.dot(dv) / vv).clamp(0.0, dur_s) } else { 0.0 };
    (d0 + tau * dv).length_squared() >= d.clearance_m * d.clearance_m
}

/// How a route is flown from now: at `start_mps` changing evenly to `speed_mps` over
/// `ramp_s` (a horizon's segment changes its speed over its whole duration), then at
/// `speed_mps`. The ramp is taken at its mean speed, which puts the UAV where the even
/// change does at its end and within `|Δv|·ramp/8` of it before.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pace {
    /// Speed now, m/s.
    pub start_mps: f64,
    /// Duration of the change, s.
    pub ramp_s: f64,
    /// Speed after it, m/s.
    pub speed_mps: f64,
}

impl Pace {
    /// A pace at `speed_mps` throughout.
    #[must_use]
    pub fn steady(speed_mps: f64) -> Self {
        Self { start_mps: speed_mps, ramp_s: 0.0, speed_mps }
    }
}

/// Whether the polyline `points`, flown from now at `pace`, keeps every disc's clearance.
#[must_use]
pub fn keeps_clear(points: &[Vec2], pace: Pace, discs: &[Disc]) -> bool {
    flown_clear(points, 0.0, pace, discs).is_some()
}

/// When the polyline `points`, flown from `t0_s` at `pace`, ends, if it keeps every disc's
/// clearance on the way.
fn flown_clear(points: &[Vec2], t0_s: f64, pace: Pace, discs: &[Disc]) -> Option<f64> {
    let ramp_mps = 0.5 * (pace.start_mps + pace.speed_mps);
    if pace.speed_mps <= 0.0 || ramp_mps <= 0.0 {
        return None;
    }
    let mut t_s = 0.0;
    for w in points.windows(2) {
        let len = w[0].distance(w[1]);
        if len <= 0.0 {
            continue;
        }
        let dir = (w[1] - w[0]) / len;
        // the part of the leg within the ramp, then the rest
        let in_ramp_m = ((pace.ramp_s - t0_s - t_s).max(0.0) * ramp_mps).min(len);
        let mut a = w[0];
        for (piece_m, v) in [(in_ramp_m, ramp_mps), (len - in_ramp_m, pace.speed_mps)] {
            if piece_m <= 0.0 {
                continue;
            }
            let dur_s = piece_m / v;
            if !discs.iter().all(|d| leg_clear(a, dir * v, t0_s + t_s, dur_s, d)) {
                return None;
            }
            a += dir * piece_m;
            t_s += dur_s;
        }
    }
    Some(t0_s + t_s)
}

/// The speed nearest to `pace.speed_mps` (the route's speed so far), of nine evenly spaced
/// speeds of the band `speed_mps` and that speed itself, at which `points`, flown from now
/// changing to it from `pace.start_mps` over `pace.ramp_s`, keep every disc's clearance.
#[must_use]
pub fn clear_speed(points: &[Vec2], speed_mps: (f64, f64), pace: Pace, discs: &[Disc]) -> Option<f64> {
    let (lo, hi) = speed_mps;
    let preferred = pace.speed_mps.clamp(lo, hi);
    let mut speeds = band_speeds(speed_mps);
    speeds.push(preferred);
    speeds.sort_by(|a, b| (a - preferred).abs().total_cmp(&(b - preferred).abs()));
    speeds.into_iter().find(|v| keeps_clear(points, Pace { speed_mps: *v, ..pace }, discs))
}

/// Extra length of turning from `heading` onto `dir` (unit vectors) at `radius_m` before
/// flying straight: the arc against the chord it replaces, about `R·(θ − sin θ)`.
fn turn_cost_m(heading: Vec2, dir: Vec2, radius_m: f64) -> f64 {
    let theta = heading.dot(dir).clamp(-1.0, 1.0).acos();
    radius_m * (theta - theta.sin())
}

impl TimedSearch<'_> {
    /// The entry into the arrival circle from `w` (aimed a little inside it), and the way
    /// there; `None` from inside the circle.
    fn entry(&self, w: Vec2) -> Option<(Vec2, f64)> {
        let (c, r) = (self.goal.center_m, self.goal.radius_m - ARRIVAL_INSET_M);
        let d = w.distance(c);
        let entry = c + (w - c) * (r / d);
        (d > r && self.fence.is_none_or(|f| f.contains(entry))).then_some((entry, d - r))
    }

    /// Spacing of the coarse grid and of the lattice, m.
    fn grid_step_m(&self) -> f64 {
        COARSE_STEP_M.max(self.region.size().max_element() / MAX_STEPS_PER_SIDE)
    }

    /// Whether `w` may be a turning point: inside the fence by [`FENCE_ROOM_M`], if any.
    fn may_turn_at(&self, w: Vec2) -> bool {
        self.fence.is_none_or(|f| f.halfplanes().iter().all(|&(n, c)| n.dot(w) <= c - FENCE_ROOM_M))
    }

    /// Cost (length plus the first turn) of the route through `w` (straight to the arrival
    /// circle without one), and its entry into the circle; `None` from inside the circle.
    fn candidate(&self, w: Option<Vec2>) -> Option<Candidate> {
        if w.is_some_and(|w| !self.may_turn_at(w)) {
            return None;
        }
        let p0 = self.start_m;
        let (entry, to_entry_m) = self.entry(w.unwrap_or(p0))?;
        let first = w.unwrap_or(entry);
        let length = w.map_or(0.0, |w| p0.distance(w)) + to_entry_m;
        let turn = turn_cost_m(self.heading, (first - p0).normalize_or_zero(), self.turn_radius_m);
        Some(Candidate { cost_m: length + turn, turn: w, entry })
    }

    /// Of `candidates`, the cheapest that keeps every clearance at one of `speeds` (the first
    /// of them that does) and costs less than `best`, in place of it. A candidate's cost does
    /// not depend on the speed, so they are tried cheapest first and the first clear one ends
    /// the search: the answer of trying every one, ties going to the earlier.
    fn offer_best(&self, mut candidates: Vec<Candidate>, speeds: &[f64], discs: &[Disc], best: &mut Option<Best>) {
        candidates.sort_by(|a, b| a.cost_m.total_cmp(&b.cost_m));
        let bar = best.as_ref().map_or(f64::INFINITY, |b| b.0.cost_m);
        for c in candidates.into_iter().take_while(|c| c.cost_m < bar) {
            let points = c.points(self.start_m);
            let pace = |v: f64| Pace { start_mps: self.start_mps, ramp_s: self.ramp_s, speed_mps: v };
            if let Some(v) = speeds.iter().copied().find(|&v| keeps_clear(&points, pace(v), discs)) {
                *best = Some((c, v));
                return;
            }
        }
    }

    /// The least-cost route that keeps every disc's clearance, if either search finds one (see the
    /// module docs).
    #[must_use]
    pub fn search(&self, discs: &[Disc]) -> Option<TimedRoute> {
        let (lo, hi) = self.speed_mps;
        let speeds = band_speeds(self.speed_mps);
        let mut best: Option<Best> = None;
        self.offer_best(self.candidate(None).into_iter().collect(), &speeds, discs, &mut best);
        let size = self.region.size();
        let grid_m = self.grid_step_m();
        let (nx, ny) = ((size.x / grid_m).ceil() as i32, (size.y / grid_m).ceil() as i32);
        let coarse = (0..=ny)
            .flat_map(|j| (0..=nx).map(move |i| Vec2::new(f64::from(i), f64::from(j))))
            .filter_map(|ij| self.candidate(Some(self.region.min + grid_m * ij)))
            .collect();
        self.offer_best(coarse, &speeds, discs, &mut best);
        // around the best turning point, finer, at its speed and the two beside it
        if let Some((Candidate { turn: Some(w), .. }, v)) = best {
            let step = (hi - lo) / (SPEED_SHARES.len() - 1) as f64;
            let near: Vec<f64> = [-step, 0.0, step].iter().map(|dv| (v + dv).clamp(lo, hi)).collect();
            let fine = (-FINE_HALF_STEPS..=FINE_HALF_STEPS)
                .flat_map(|j| (-FINE_HALF_STEPS..=FINE_HALF_STEPS).map(move |i| Vec2::new(f64::from(i), f64::from(j))))
                .filter_map(|ij| self.candidate(Some(w + FINE_SHARE * grid_m * ij)))
                .collect();
            self.offer_best(fine, &near, discs, &mut best);
        }
        let mut found = best.map(|(c, speed_mps)| {
            let points = c.points(self.start_m);
            let length_m = points.windows(2).map(|s| s[0].distance(s[1])).sum();
            (c.cost_m, TimedRoute { points, speed_mps, length_m })
        });
        // a way past threats one after another, at each speed, where it beats the above
        for &v in &speeds {
            let bound = found.as_ref().map_or(f64::INFINITY, |f| f.0);
            let pace = Pace { start_mps: self.start_mps, ramp_s: self.ramp_s, speed_mps: v };
            if let Some((points, length_m)) = self.lattice_path(pace, discs, bound) {
                let turn = turn_cost_m(self.heading, (points[1] - points[0]).normalize_or_zero(), self.turn_radius_m);
                if length_m + turn < bound {
                    found = Some((length_m + turn, TimedRoute { points, speed_mps: v, length_m }));
                }
            }
        }
        found.map(|f| f.1)
    }
}

/// Most lattice nodes the any-angle search settles at one speed.
const LATTICE_MAX_SETTLED: usize = 20_000;
/// Most lattice nodes settled times threats checked at one speed: each settled node checks
/// up to sixteen legs against every threat, so the search's time is bounded whatever the
/// number of threats in sensing range (20 000 nodes with up to five threats).
const LATTICE_MAX_WORK: usize = 100_000;

impl TimedSearch<'_> {
    /// The shortest polyline to the arrival circle flown at `pace` that keeps every disc's
    /// clearance, shorter than `bound_m`, by an any-angle A* (Theta*) over a lattice of
    /// [`TimedSearch::grid_step_m`]: a node is reached at the time its path so far takes at the pace,
    /// and a leg is checked in closed form from then. Where a route has to pass threats one
    /// after another a single turning point cannot, and the way it finds instead can be
    /// kilometres longer. Returns the vertices (start first, entry last) and the length.
    ///
    /// A node keeps the earliest of its paths that is shortest, not every arrival time,
    /// so a way that only a later arrival keeps clear can be missed: the search is a
    /// heuristic, and its answer is checked like any other candidate.
    fn lattice_path(&self, pace: Pace, discs: &[Disc], bound_m: f64) -> Option<(Vec<Vec2>, f64)> {
        let ramp_mps = 0.5 * (pace.start_mps + pace.speed_mps);
        let ramp_m = pace.ramp_s * ramp_mps;
        let time_at = |g: f64| if g <= ramp_m { g / ramp_mps } else { pace.ramp_s + (g - ramp_m) / pace.speed_mps };
        let clear = |a: Vec2, b: Vec2, g: f64| flown_clear(&[a, b], time_at(g), pace, discs).is_some();
        let (c, r) = (self.goal.center_m, self.goal.radius_m - ARRIVAL_INSET_M);
        let size = self.region.size();
        let step = self.grid_step_m();
        let (nx, ny) = ((size.x / step).ceil() as usize + 1, (size.y / step).ceil() as usize + 1);
        let lattice = nx * ny;
        let (start, goal) = (lattice, lattice + 1);
        let at = |n: usize| {
            if n == start { self.start_m } else { self.region.min + step * Vec2::new((n % nx) as f64, (n / nx) as f64) }
        };
        let to_circle = |p: Vec2| (p.distance(c) - r).max(0.0);
        let mut g = vec![f64::INFINITY; lattice + 2];
        let mut parent = vec![usize::MAX; lattice + 2];
        let mut settled = vec![false; lattice + 2];
        let mut heap = std::collections::BinaryHeap::new();
        g[start] = 0.0;
        heap.push(Entry { cost: to_circle(self.start_m), node: start });
        let mut count = 0;
        let max_settled = LATTICE_MAX_SETTLED.min(LATTICE_MAX_WORK / discs.len().max(1));
        while let Some(Entry { cost: f_m, node }) = heap.pop() {
            if f_m >= bound_m || count >= max_settled {
                return None;
            }
            if settled[node] {
                continue;
            }
            settled[node] = true;
            count += 1;
            if node == goal {
                let mut points = vec![self.entry(at(parent[goal]))?.0];
                let mut n = parent[goal];
                while n != usize::MAX {
                    points.push(at(n));
                    n = parent[n];
                }
                points.reverse();
                return Some((points, g[goal]));
            }
            let p = at(node);
            // straight on to the arrival circle, from here or from the parent (Theta*)
            if let Some((entry, to_entry_m)) = self.entry(p) {
                let cand = g[node] + to_entry_m;
                if cand < g[goal] && clear(p, entry, g[node]) {
                    g[goal] = cand;
                    parent[goal] = node;
                    heap.push(Entry { cost: cand, node: goal });
                }
            }
            let node_at = |i: i64, j: i64| {
                (i >= 0 && j >= 0 && (i as usize) < nx && (j as usize) < ny).then(|| i as usize + j as usize * nx)
            };
            let neighbours: Vec<usize> = if node == start {
                // the 4 × 4 lattice nodes around the start's cell
                let q = (p - self.region.min) / step;
                let (i0, j0) = (q.x.floor() as i64, q.y.floor() as i64);
                (-1..=2)
                    .flat_map(|dj| (-1..=2).map(move |di| (i0 + di, j0 + dj)))
                    .filter_map(|(i, j)| node_at(i, j))
                    .collect()
            } else {
                let (i, j) = ((node % nx) as i64, (node / nx) as i64);
                [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)]
                    .iter()
                    .filter_map(|(di, dj)| node_at(i + di, j + dj))
                    .collect()
            };
            let up = parent[node];
            for m in neighbours {
                if settled[m] {
                    continue;
                }
                let q = at(m);
                if to_circle(q) <= 0.0 || !self.may_turn_at(q) {
                    continue;
                }
                let via_parent = (up != usize::MAX).then(|| (up, g[up] + at(up).distance(q)));
                let (from, cand) = match via_parent {
                    Some((u, cand)) if cand < g[m] && clear(at(u), q, g[u]) => (u, cand),
                    _ => {
                        let cand = g[node] + p.distance(q);
                        if cand >= g[m] || !clear(p, q, g[node]) {
                            continue;
                        }
                        (node, cand)
                    }
                };
                g[m] = cand;
                parent[m] = from;
                heap.push(Entry { cost: cand + to_circle(q), node: m });
            }
        }
        None
    }
}

/// A route the search weighs: through `turn` (if any) to `entry`.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    /// Length plus the first turn's extra, m.
    cost_m: f64,
    turn: Option<Vec2>,
    entry: Vec2,
}

/// The best candidate so far and the speed it keeps clear at.
type Best = (Candidate, f64);

impl Candidate {
    fn points(&self, start_m: Vec2) -> Vec<Vec2> {
        let mut points = vec![start_m];
        points.extend(self.turn);
        points.push(self.entry);
        points
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn search_east() -> TimedSearch<'static> {
        TimedSearch {
            start_m: Vec2::ZERO,
            heading: Vec2::X,
            turn_radius_m: 200.0,
            goal: Goal { center_m: Vec2::new(60_000.0, 0.0), radius_m: 3_000.0 },
            speed_mps: (27.8, 41.7),
            start_mps: 34.7,
            ramp_s: 0.0,
            region: Aabb::from_corners(Vec2::new(-5_000.0, -30_000.0), Vec2::new(65_000.0, 30_000.0)),
            fence: None,
        }
    }

    /// Densely sampled least distance of a route from a disc's centre.
    fn least_distance_m(r: &TimedRoute, d: &Disc) -> f64 {
        let mut t_s = 0.0;
        let mut least = f64::INFINITY;
        for w in r.points.windows(2) {
            let len = w[0].distance(w[1]);
            let steps = (len / 10.0).ceil() as usize;
            for k in 0..=steps {
                let s = len * k as f64 / steps as f64;
                let p = w[0] + (w[1] - w[0]) * (s / len);
                let c = d.center_m + (t_s + s / r.speed_mps) * d.velocity_mps;
                least = least.min(p.distance(c));
            }
            t_s += len / r.speed_mps;
        }
        least
    }

    #[test]
    fn with_nothing_in_the_way_the_route_is_the_straight_line() {
        let r = search_east().search(&[]).expect("a route");
        assert_eq!(r.points.len(), 2);
        assert!((r.length_m - (60_000.0 - 3_000.0 + ARRIVAL_INSET_M)).abs() < 1e-6);
    }

    #[test]
    fn a_threat_crossing_the_line_is_let_past_by_speed_where_that_costs_no_distance() {
        // a threat 28.8 km south of the line at x = 50 km, coming north at 20 m/s: at the
        // cruise speed it meets the UAV at (50, 0) km; at the least speed it has passed
        let d =
            Disc { center_m: Vec2::new(50_000.0, -28_800.0), velocity_mps: Vec2::new(0.0, 20.0), clearance_m: 5_530.0 };
        assert!(
            !keeps_clear(&[Vec2::ZERO, Vec2::new(57_030.0, 0.0)], Pace::steady(34.72), &[d]),
            "setup: cruise collides"
        );
        let r = search_east().search(&[d]).expect("a route");
        assert_eq!(r.points.len(), 2, "straight on: {:?}", r.points);
        assert!(least_distance_m(&r, &d) >= d.clearance_m - 1.0);
    }

    #[test]
    fn a_threat_too_slow_to_wait_for_is_passed_by_the_shorter_side_and_kept_clear() {
        // a still threat 2 km north of the line at x = 30 km: south is the shorter way
        let d = Disc { center_m: Vec2::new(30_000.0, 2_000.0), velocity_mps: Vec2::ZERO, clearance_m: 5_530.0 };
        let r = search_east().search(&[d]).expect("a route");
        assert_eq!(r.points.len(), 3);
        assert!(r.points[1].y < 0.0, "turning point {:?}", r.points[1]);
        assert!(least_distance_m(&r, &d) >= d.clearance_m - 1.0, "{}", least_distance_m(&r, &d));
        // within a little of the best one-point detour: tangent legs past the clearance
        // circle, 3.53 km off the line at its nearest
        let straight = 60_000.0 - 3_000.0 + ARRIVAL_INSET_M;
        assert!(r.length_m - straight < 1_200.0, "extra {:.0} m", r.length_m - straight);
    }

    #[test]
    fn threats_on_either_side_one_after_the_other_are_woven_between() {
        // still threats 3 km north of the line at x = 20 km and 3 km south of it at x = 40 km:
        // one turning point passes both on one side, round the far edge of one of them
        // (some 8.5 km off the line); a way south of the first and north of the second is
        // kilometres shorter
        let discs = [(20_000.0, 3_000.0), (40_000.0, -3_000.0)].map(|(x, y)| Disc {
            center_m: Vec2::new(x, y),
            velocity_mps: Vec2::ZERO,
            clearance_m: 5_530.0,
        });
        let r = search_east().search(&discs).expect("a route");
        for d in &discs {
            assert!(least_distance_m(&r, d) >= d.clearance_m - 1.0, "{:?}", r.points);
        }
        let y_at = |x: f64| {
            let w = r.points.windows(2).find(|w| w[0].x <= x && x <= w[1].x).expect("the route passes x");
            w[0].y + (w[1].y - w[0].y) * (x - w[0].x) / (w[1].x - w[0].x)
        };
        assert!(y_at(20_000.0) < 0.0 && y_at(40_000.0) > 0.0, "not woven: {:?}", r.points);
        // a way past both on one side crosses x = 20 km at least 8.53 km north (or x = 40 km
        // as far south), so it is no shorter than the two straight legs through that point
        let straight = 60_000.0 - 3_000.0 + ARRIVAL_INSET_M;
        let entry = Vec2::new(straight, 0.0);
        let via = |w: Vec2| Vec2::ZERO.distance(w) + w.distance(entry);
        let one_side_m = via(Vec2::new(20_000.0, 8_530.0)).min(via(Vec2::new(40_000.0, -8_530.0)));
        assert!(r.length_m < one_side_m - 1_000.0, "{:.0} m against {one_side_m:.0}", r.length_m);
        assert!(r.length_m - straight < 2_500.0, "extra {:.0} m", r.length_m - straight);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(40))]
        /// Whatever the search returns keeps every clearance when flown at its speed and
        /// sampled every 10 m, starts at the start and ends in the arrival circle.
        #[test]
        fn every_route_found_keeps_every_clearance(
            threats in proptest::collection::vec(
                (8_000.0..55_000.0f64, -25_000.0..25_000.0f64, -12.0..12.0f64, -12.0..12.0f64), 1..7)
        ) {
            let discs: Vec<Disc> = threats
                .iter()
                .map(|&(x, y, vx, vy)| Disc { center_m: Vec2::new(x, y), velocity_mps: Vec2::new(vx, vy), clearance_m: 5_530.0 })
                .collect();
            let search = search_east();
            if let Some(r) = search.search(&discs) {
                for d in &discs {
                    proptest::prop_assert!(least_distance_m(&r, d) >= d.clearance_m - 1.0, "{:?} {:?}", r.points, d);
                }
                proptest::prop_assert_eq!(r.points[0], search.start_m);
                let end = *r.points.last().expect("points");
                proptest::prop_assert!(end.distance(search.goal.center_m) <= search.goal.radius_m);
                proptest::prop_assert!(r.speed_mps >= search.speed_mps.0 && r.speed_mps <= search.speed_mps.1);
            }
        }
    }

    #[test]
    fn a_fence_keeps_the_way_round_inside_it() {
        // the still threat 2 km north of the line, with the fence's south edge 3 km south of
        // it: the shorter side is shut, so the way goes north, every vertex inside the fence
        let d = Disc { center_m: Vec2::new(30_000.0, 2_000.0), velocity_mps: Vec2::ZERO, clearance_m: 5_530.0 };
        let fence = Fence::rectangle(Vec2::new(-5_000.0, -3_000.0), Vec2::new(65_000.0, 30_000.0));
        let search = TimedSearch { fence: Some(&fence), ..search_east() };
        let r = search.search(&[d]).expect("a route");
        assert!(r.points[1..].iter().all(|p| fence.contains(*p)), "{:?}", r.points);
        assert!(r.points.iter().any(|p| p.y > 2_000.0), "not round the north: {:?}", r.points);
        assert!(least_distance_m(&r, &d) >= d.clearance_m - 1.0);
    }

    #[test]
    fn a_group_closing_the_way_is_passed_as_a_group() {
        // three threats abreast across the line, 9 km apart, drifting south slowly: no gap
        // between them is wide enough, so the route goes round the whole group
        let discs: Vec<Disc> = [-9_000.0, 0.0, 9_000.0]
            .iter()
            .map(|y| Disc {
                center_m: Vec2::new(30_000.0, *y),
                velocity_mps: Vec2::new(0.0, -1.0),
                clearance_m: 5_530.0,
            })
            .collect();
        let r = search_east().search(&discs).expect("a route");
        assert_eq!(r.points.len(), 3);
        assert!(r.points[1].y.abs() > 9_000.0, "turning point {:?}", r.points[1]);
        for d in &discs {
            assert!(least_distance_m(&r, d) >= d.clearance_m - 1.0);
        }
        assert!(keeps_clear(&r.points, Pace::steady(r.speed_mps), &discs));
    }
}
