//! Shortest paths among convex polygonal obstacles: the reduced visibility graph.
//!
//! Among polygonal obstacles, a shortest path is a polyline that bends only at convex
//! obstacle vertices, and every edge of it lies on a line that supports the obstacles at both
//! of its ends (a bitangent). The graph therefore holds
//!
//! - as nodes, every obstacle vertex that lies outside all other obstacles (inside the fence
//!   and outside the arrival circle, where a path never needs to bend);
//! - as edges, every free segment between two nodes that is tangent to its polygon at both
//!   ends (both polygon neighbours of a node on the same side of the line), including the
//!   polygons' own edges.
//!
//! Obstacles may overlap; a segment is free when it enters no obstacle's interior (it may run
//! along a boundary). Costs to a target (the arrival circle, or one point) come from a
//! multi-source Dijkstra run backwards from the target, so that any start connection can be
//! priced as `connection + cost(node)`. The arrival circle is entered either along the
//! radius from the last vertex or at a point where it meets an obstacle boundary: the only
//! places where a shortest path to a disc can end.

use super::obstacle::Obstacle;
use crate::geometry::Vec2;
use crate::scenario::{Fence, Goal};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The run's deadline as the planning sees it: once it has passed, [`Scene::free`] answers
/// "blocked" at once and the graph stops growing, so that every loop of the planning ends in
/// a few cheap steps, and the planning, asked [`Clock::expired`] at the end, reports that it
/// ran out of time instead of what it found.
#[derive(Debug, Clone, Default)]
pub(crate) struct Clock {
    deadline: Option<std::time::Instant>,
    expired: std::cell::Cell<bool>,
}

impl Clock {
    /// A clock that expires at `deadline` (never, for `None`).
    pub fn until(deadline: Option<std::time::Instant>) -> Self {
        Self { deadline, expired: std::cell::Cell::new(false) }
    }

    /// Whether the deadline has passed (it stays passed).
    pub fn expired(&self) -> bool {
        if !self.expired.get() && self.deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            self.expired.set(true);
        }
        self.expired.get()
    }
}

/// The obstacles of one method and the places a path may not go.
#[derive(Debug, Clone)]
pub(crate) struct Scene<'a> {
    /// Convex obstacles (may overlap).
    pub obstacles: Vec<Obstacle>,
    /// Hard boundary.
    pub fence: Option<&'a Fence>,
    /// Arrival circle.
    pub goal: Goal,
    /// The run's deadline.
    pub clock: Clock,
}

impl Scene<'_> {
    /// Whether segment `a`–`b` enters no obstacle other than those in `except`, and stays
    /// inside the fence (which is convex, so its end points decide). Past the deadline:
    /// `false`, at once.
    pub fn free(&self, a: Vec2, b: Vec2, except: &[usize]) -> bool {
        if self.clock.expired() {
            return false;
        }
        if let Some(f) = self.fence {
            if !f.contains(a) || !f.contains(b) {
                return false;
            }
        }
        self.obstacles.iter().enumerate().all(|(k, o)| except.contains(&k) || !o.blocks(a, b))
    }

    /// Whether `p` lies strictly inside an obstacle other than `skip`.
    pub fn inside_other(&self, p: Vec2, skip: Option<usize>) -> bool {
        self.obstacles
            .iter()
            .enumerate()
            .any(|(k, o)| Some(k) != skip && o.contains_strictly(p, super::obstacle::INTERIOR_EPS_M))
    }

    /// Indices of the obstacles holding `p` (closed).
    pub fn holding(&self, p: Vec2) -> Vec<usize> {
        self.obstacles.iter().enumerate().filter(|(_, o)| o.contains(p)).map(|(k, _)| k).collect()
    }

    /// Whether `p` is a point a path may pass: outside every obstacle's interior, inside the
    /// fence.
    pub fn is_free_point(&self, p: Vec2) -> bool {
        self.fence.is_none_or(|f| f.contains(p)) && !self.inside_other(p, None)
    }
}

/// What the path is to reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Target {
    /// The arrival circle.
    Goal,
    /// One point (the closest safe approach).
    Point(Vec2),
}

/// The next step from a node toward the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Step {
    /// Unreachable.
    None,
    /// Go on to another node.
    Node(usize),
    /// Fly straight to this point, which ends the path.
    End(Vec2),
}

/// The reduced visibility graph.
#[derive(Debug, Clone)]
pub(crate) struct Graph {
    /// Node positions, m.
    pub nodes: Vec<Vec2>,
    /// Undirected edges with their lengths.
    adj: Vec<Vec<(usize, f64)>>,
}

/// Whether the line through `u` along `d` supports the polygon with neighbours `prev`, `next`
/// of `u` (both on one side, or on the line).
fn tangent_at(u: Vec2, prev: Vec2, next: Vec2, d: Vec2) -> bool {
    let (s1, s2) = (d.perp_dot(prev - u), d.perp_dot(next - u));
    let tol = 1e-9 * d.length() * (prev - u).length().max((next - u).length());
    !((s1 > tol && s2 < -tol) || (s1 < -tol && s2 > tol))
}

impl Graph {
    /// Builds the graph of `scene`.
    pub fn build(scene: &Scene<'_>) -> Self {
        struct Vertex {
            p: Vec2,
            owner: usize,
            index: usize,
            prev: Vec2,
            next: Vec2,
        }
        let mut verts: Vec<Vertex> = Vec::new();
        for (k, o) in scene.obstacles.iter().enumerate() {
            if scene.clock.expired() {
                break;
            }
            let n = o.vertices.len();
            for i in 0..n {
                let p = o.vertices[i];
                if scene.inside_other(p, Some(k))
                    || scene.fence.is_some_and(|f| !f.contains(p))
                    || scene.goal.contains(p)
                {
                    continue;
                }
                verts.push(Vertex {
                    p,
                    owner: k,
                    index: i,
                    prev: o.vertices[(i + n - 1) % n],
                    next: o.vertices[(i + 1) % n],
                });
            }
        }
        let mut adj = vec![Vec::new(); verts.len()];
        for a in 0..verts.len() {
            if scene.clock.expired() {
                break;
            }
            for b in a + 1..verts.len() {
                let (u, v) = (&verts[a], &verts[b]);
                let d = v.p - u.p;
                if d.length() <= 1e-9 {
                    continue;
                }
                let n = scene.obstacles[u.owner].vertices.len();
                let boundary = u.owner == v.owner && ((u.index + 1) % n == v.index || (v.index + 1) % n == u.index);
                let bitangent = tangent_at(u.p, u.prev, u.next, d) && tangent_at(v.p, v.prev, v.next, d);
                if !(boundary || bitangent) {
                    continue;
                }
                if scene.free(u.p, v.p, &[]) {
                    let len = d.length();
                    adj[a].push((b, len));
                    adj[b].push((a, len));
                }
            }
        }
        Self { nodes: verts.into_iter().map(|v| v.p).collect(), adj }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Points where the arrival circle meets an obstacle boundary and a path may end.
    fn goal_corners(scene: &Scene<'_>) -> Vec<Vec2> {
        let g = scene.goal;
        let mut out = Vec::new();
        for o in &scene.obstacles {
            for (a, b) in o.edges() {
                let d = b - a;
                let f = a - g.center_m;
                let qa = d.length_squared();
                if qa <= f64::MIN_POSITIVE {
                    continue;
                }
                let qb = f.dot(d);
                let qc = f.length_squared() - g.radius_m * g.radius_m;
                let disc = qb * qb - qa * qc;
                if disc < 0.0 {
                    continue;
                }
                for t in [(-qb - disc.sqrt()) / qa, (-qb + disc.sqrt()) / qa] {
                    if (0.0..=1.0).contains(&t) {
                        let p = a + t * d;
                        if scene.is_free_point(p) {
                            out.push(p);
                        }
                    }
                }
            }
        }
        out
    }

    /// The direct end of a path from `u` to `target`: the end point and the length, when the
    /// straight segment is free.
    pub fn direct(
        scene: &Scene<'_>,
        u: Vec2,
        target: Target,
        corners: &[Vec2],
        except: &[usize],
    ) -> Option<(Vec2, f64)> {
        match target {
            Target::Point(p) => scene.free(u, p, except).then(|| (p, u.distance(p))),
            Target::Goal => {
                let g = scene.goal;
                let off = u - g.center_m;
                let dist = off.length();
                let mut best: Option<(Vec2, f64)> = None;
                if dist > g.radius_m {
                    let q = g.center_m + g.radius_m * off / dist;
                    if scene.free(u, q, except) {
                        best = Some((q, dist - g.radius_m));
                    }
                }
                for &q in corners {
                    let l = u.distance(q);
                    if best.is_some_and(|(_, b)| b <= l) {
                        continue;
                    }
                    // a segment that enters the circle before its end is dominated
                    let first_entry = first_circle_entry(u, q, g);
                    if first_entry < 1.0 - 1e-9 {
                        continue;
                    }
                    if scene.free(u, q, except) {
                        best = Some((q, l));
                    }
                }
                best
            }
        }
    }

    /// Costs from every node to `target`, with the next step of a shortest path.
    pub fn costs_to(&self, scene: &Scene<'_>, target: Target) -> Costs {
        let n = self.nodes.len();
        let corners = if target == Target::Goal { Self::goal_corners(scene) } else { Vec::new() };
        let mut dist = vec![f64::INFINITY; n];
        let mut next = vec![Step::None; n];
        let mut heap = BinaryHeap::new();
        for (i, &u) in self.nodes.iter().enumerate() {
            if let Some((q, l)) = Self::direct(scene, u, target, &corners, &[]) {
                dist[i] = l;
                next[i] = Step::End(q);
                heap.push(Queued { cost: l, node: i });
            }
        }
        while let Some(Queued { cost, node }) = heap.pop() {
            if cost > dist[node] {
                continue;
            }
            for &(m, w) in &self.adj[node] {
                let c = cost + w;
                if c < dist[m] {
                    dist[m] = c;
                    next[m] = Step::Node(node);
                    heap.push(Queued { cost: c, node: m });
                }
            }
        }
        Costs { dist, next, corners }
    }

    /// Which nodes can be reached from `from` (whose first leg may cross the obstacles in
    /// `except`, those holding the start).
    pub fn reachable(&self, scene: &Scene<'_>, from: Vec2, except: &[usize]) -> Vec<bool> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<usize> = Vec::new();
        for (i, &u) in self.nodes.iter().enumerate() {
            if scene.free(from, u, except) {
                seen[i] = true;
                stack.push(i);
            }
        }
        while let Some(i) = stack.pop() {
            for &(m, _) in &self.adj[i] {
                if !seen[m] {
                    seen[m] = true;
                    stack.push(m);
                }
            }
        }
        seen
    }
}

/// Parameter of the first point where segment `a`–`b` touches the closed disc `g` (∞ if
/// never).
fn first_circle_entry(a: Vec2, b: Vec2, g: Goal) -> f64 {
    let d = b - a;
    let f = a - g.center_m;
    let qa = d.length_squared();
    let qb = f.dot(d);
    let qc = f.length_squared() - g.radius_m * g.radius_m;
    if qc <= 0.0 {
        return 0.0;
    }
    let disc = qb * qb - qa * qc;
    if qa <= f64::MIN_POSITIVE || disc < 0.0 {
        return f64::INFINITY;
    }
    let t = (-qb - disc.sqrt()) / qa;
    if (0.0..=1.0).contains(&t) { t } else { f64::INFINITY }
}

/// Costs to a target from every node.
#[derive(Debug, Clone)]
pub(crate) struct Costs {
    /// Cost (length) from each node, m; infinite when unreachable.
    pub dist: Vec<f64>,
    /// Next step of a shortest path from each node.
    pub next: Vec<Step>,
    /// Where the arrival circle meets obstacle boundaries (goal target only).
    pub corners: Vec<Vec2>,
}

impl Costs {
    /// The polyline from node `i` to the target, both ends included.
    pub fn path(&self, graph: &Graph, i: usize) -> Vec<Vec2> {
        let mut out = vec![graph.nodes[i]];
        let mut at = i;
        for _ in 0..=graph.len() {
            match self.next[at] {
                Step::None => break,
                Step::End(q) => {
                    out.push(q);
                    break;
                }
                Step::Node(m) => {
                    out.push(graph.nodes[m]);
                    at = m;
                }
            }
        }
        out
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Queued {
    cost: f64,
    node: usize,
}

impl Eq for Queued {}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        // a min-heap on cost
        other.cost.total_cmp(&self.cost).then(other.node.cmp(&self.node))
    }
}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, side: f64, id: usize) -> Obstacle {
        Obstacle::new(
            vec![
                Vec2::new(x0, y0),
                Vec2::new(x0 + side, y0),
                Vec2::new(x0 + side, y0 + side),
                Vec2::new(x0, y0 + side),
            ],
            vec![id],
        )
    }

    #[test]
    fn shortest_path_around_a_square_touches_two_corners() {
        // square [4, 6]² between the start (0, 5) and a goal circle of radius 1 at (10, 5)
        let scene = Scene {
            obstacles: vec![square(4.0, 4.0, 2.0, 0)],
            fence: None,
            goal: Goal { center_m: Vec2::new(10.0, 5.0), radius_m: 1.0 },
            clock: Clock::default(),
        };
        let g = Graph::build(&scene);
        let costs = g.costs_to(&scene, Target::Goal);
        let start = Vec2::new(0.0, 5.0);
        let best = (0..g.len())
            .filter(|&i| scene.free(start, g.nodes[i], &[]))
            .map(|i| start.distance(g.nodes[i]) + costs.dist[i])
            .fold(f64::INFINITY, f64::min);
        // (0,5) → (4,6) → (6,6) → radially into the circle centred (10,5)
        let exact = 17f64.sqrt() + 2.0 + (17f64.sqrt() - 1.0);
        assert!((best - exact).abs() < 1e-9, "{best} vs {exact}");
    }

    #[test]
    fn overlapping_obstacles_close_the_gap_and_touching_ends_are_found() {
        let scene = Scene {
            obstacles: vec![square(4.0, 0.0, 2.0, 0), square(5.0, 1.5, 2.0, 1)],
            fence: None,
            goal: Goal { center_m: Vec2::new(10.0, 2.0), radius_m: 0.5 },
            clock: Clock::default(),
        };
        let g = Graph::build(&scene);
        // the vertex (5, 1.5) lies inside the first square: not a node
        assert!(g.nodes.iter().all(|p| p.distance(Vec2::new(5.0, 1.5)) > 1e-9));
        assert!(g.nodes.iter().all(|p| !scene.inside_other(*p, None)));
        // the segment between the squares' overlap is blocked
        assert!(!scene.free(Vec2::new(5.5, -1.0), Vec2::new(5.5, 4.0), &[]));
        let costs = g.costs_to(&scene, Target::Point(Vec2::new(6.0, 0.0)));
        assert!(costs.dist.contains(&0.0));
    }
}
