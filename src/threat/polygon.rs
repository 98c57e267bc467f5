//! Polygonal threat areas (no-fly zones drawn on a map).
//!
//! Every query (containment, the nearest edge, a segment's crossings) is a scan of the
//! edges for a small polygon, and a look-up in an R-tree of its edges for one of more than
//! [`INDEXED_VERTICES`]: the global route's graph tests each of its thousands of edges
//! against the polygons, and a scan per test made a star of 5 000 vertices take minutes.
//! The tree only leaves out edges that cannot take part, with one change of method:
//! containment is not a crossing count along a ray (which, through a star's long radial
//! edges, meets a third of their boxes) but the side of the nearest edge. The nearest
//! boundary point of an inside point is on an edge's interior with the point on its inner
//! side, or a reflex vertex; of an outside point, on an edge's outer side or a convex
//! vertex: a disc free of the boundary cannot touch a wedge's apex from within a wedge of
//! less than half a turn.

use super::{Feature, Intervals, ShapeError};
use crate::geometry::{Aabb, Vec2, closest_point_on_segment, segments_intersect, signed_area_m2};
use rstar::{AABB, RTree, primitives::GeomWithData, primitives::Line};
use std::sync::Arc;

/// Above this many vertices a polygon's edges are indexed; below, a scan is as fast.
pub const INDEXED_VERTICES: usize = 64;

/// An edge in the index: the segment and its number (edge `i` runs from vertex `i` to `i + 1`).
type Edge = GeomWithData<Line<[f64; 2]>, usize>;

/// A simple polygon (convex or not, either orientation). Its boundary counts as inside.
#[derive(Debug, Clone)]
pub struct Polygon {
    vertices_m: Vec<Vec2>,
    bbox: Aabb,
    counter_clockwise: bool,
    /// The edges' R-tree, shared by clones (threat fields are cloned per horizon), with
    /// the sign of each vertex's turn (`(v − prev) × (next − v)`), for containment.
    index: Option<Arc<(RTree<Edge>, Vec<f64>)>>,
}

impl PartialEq for Polygon {
    fn eq(&self, other: &Self) -> bool {
        // the rest follows from the vertices
        self.vertices_m == other.vertices_m
    }
}

impl Polygon {
    /// Polygon through `vertices_m` (at least three, not repeating the first at the end),
    /// unchecked: scenario validation checks the ring and its simplicity, and
    /// [`Polygon::try_new`] checks them in code.
    #[must_use]
    pub fn new(mut vertices_m: Vec<Vec2>) -> Self {
        if vertices_m.len() > 1 && vertices_m.first() == vertices_m.last() {
            vertices_m.pop();
        }
        let bbox = Aabb::from_points(vertices_m.iter().copied());
        let n = vertices_m.len();
        let twice_area = 2.0 * signed_area_m2(&vertices_m);
        let index = (n > INDEXED_VERTICES).then(|| {
            let p = |v: Vec2| [v.x, v.y];
            let tree = RTree::bulk_load(
                (0..n).map(|i| GeomWithData::new(Line::new(p(vertices_m[i]), p(vertices_m[(i + 1) % n])), i)).collect(),
            );
            let turns = (0..n)
                .map(|i| {
                    let (prev, here, next) = (vertices_m[(i + n - 1) % n], vertices_m[i], vertices_m[(i + 1) % n]);
                    (here - prev).perp_dot(next - here)
                })
                .collect();
            Arc::new((tree, turns))
        });
        Self { vertices_m, bbox, counter_clockwise: twice_area >= 0.0, index }
    }

    /// Polygon through `vertices_m`, refused unless it has at least three finite vertices
    /// (a last one repeating the first is dropped) and is simple with an area.
    ///
    /// ```
    /// use uavplan::geometry::Vec2;
    /// use uavplan::threat::Polygon;
    /// let square = vec![Vec2::new(0.0, 0.0), Vec2::new(1e3, 0.0), Vec2::new(1e3, 1e3), Vec2::new(0.0, 1e3)];
    /// assert!(Polygon::try_new(square).is_ok());
    /// let bow_tie = vec![Vec2::new(0.0, 0.0), Vec2::new(1e3, 1e3), Vec2::new(1e3, 0.0), Vec2::new(0.0, 1e3)];
    /// assert!(Polygon::try_new(bow_tie).is_err());
    /// ```
    pub fn try_new(mut vertices_m: Vec<Vec2>) -> Result<Self, ShapeError> {
        if vertices_m.len() > 1 && vertices_m.first() == vertices_m.last() {
            vertices_m.pop();
        }
        if vertices_m.len() < 3 {
            return Err(ShapeError::TooFewVertices { count: vertices_m.len() });
        }
        if !vertices_m.iter().all(|v| crate::geometry::is_finite(*v)) {
            return Err(ShapeError::NotFinite { what: "vertex" });
        }
        if let Some(why) = simple_polygon_problem(&vertices_m) {
            return Err(ShapeError::NotSimple(why));
        }
        Ok(Self::new(vertices_m))
    }

    /// Edge `i` as `(start, end)`.
    fn edge(&self, i: usize) -> (Vec2, Vec2) {
        (self.vertices_m[i], self.vertices_m[(i + 1) % self.vertices_m.len()])
    }

    /// Calls `f` with every edge whose box meets the box `lo`–`hi` (every edge, without an
    /// index).
    fn for_edges_near(&self, lo: Vec2, hi: Vec2, mut f: impl FnMut(Vec2, Vec2)) {
        match self.index.as_deref() {
            Some((tree, _)) => {
                for e in tree.locate_in_envelope_intersecting(&AABB::from_corners([lo.x, lo.y], [hi.x, hi.y])) {
                    let (a, b) = self.edge(e.data);
                    f(a, b);
                }
            }
            None => self.edges().for_each(|(a, b)| f(a, b)),
        }
    }

    /// Vertices, m, in the order given.
    #[must_use]
    pub fn vertices_m(&self) -> &[Vec2] {
        &self.vertices_m
    }

    /// Edges as `(start, end)` pairs, closing the ring.
    pub fn edges(&self) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        let n = self.vertices_m.len();
        (0..n).map(move |i| (self.vertices_m[i], self.vertices_m[(i + 1) % n]))
    }

    /// Signed area, m² (positive when counter-clockwise).
    #[must_use]
    pub fn signed_area_m2(&self) -> f64 {
        signed_area_m2(&self.vertices_m)
    }

    fn contains_strict(&self, p: Vec2) -> bool {
        if let Some((tree, turns)) = self.index.as_deref() {
            // the side of the nearest edge, or the kind of the nearest vertex (module docs)
            let Some(e) = tree.nearest_neighbor(&[p.x, p.y]) else { return false };
            let n = self.vertices_m.len();
            let (a, b) = self.edge(e.data);
            let (_, t) = closest_point_on_segment(p, a, b);
            let vertex = if t <= 0.0 {
                Some(e.data)
            } else if t >= 1.0 {
                Some((e.data + 1) % n)
            } else {
                None
            };
            return match vertex.map(|v| turns[v]).filter(|turn| *turn != 0.0) {
                // a reflex vertex is the nearest point of inside points only
                Some(turn) => (turn > 0.0) != self.counter_clockwise,
                None => ((b - a).perp_dot(p - a) > 0.0) == self.counter_clockwise,
            };
        }
        // Crossing-number test.
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Whether `p` lies in the closed polygon.
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        if !self.bbox.contains(p) {
            return false;
        }
        self.contains_strict(p) || self.on_boundary(p)
    }

    /// Whether `p` lies within 1e-9 m of an edge.
    fn on_boundary(&self, p: Vec2) -> bool {
        const TOL_M: f64 = 1e-9;
        if self.index.is_none() {
            return self.nearest_edge(p).0 <= TOL_M;
        }
        let mut hit = false;
        self.for_edges_near(p - Vec2::splat(TOL_M), p + Vec2::splat(TOL_M), |a, b| {
            hit |= p.distance(closest_point_on_segment(p, a, b).0) <= TOL_M;
        });
        hit
    }

    /// The edge nearest to `p`: distance, nearest point and the edge's ends.
    fn nearest_edge(&self, p: Vec2) -> (f64, Vec2, Vec2, Vec2) {
        let at = |(a, b): (Vec2, Vec2)| {
            let (q, _) = closest_point_on_segment(p, a, b);
            (p.distance(q), q, a, b)
        };
        if let Some(e) = self.index.as_deref().and_then(|(tree, _)| tree.nearest_neighbor(&[p.x, p.y])) {
            return at(self.edge(e.data));
        }
        let mut best = (f64::INFINITY, Vec2::ZERO, Vec2::ZERO, Vec2::ZERO);
        for edge in self.edges() {
            let here = at(edge);
            if here.0 < best.0 {
                best = here;
            }
        }
        best
    }

    /// Distance from segment `a`–`b` to the nearest edge, m (0 where they meet).
    pub(crate) fn segment_edge_distance_m(&self, a: Vec2, b: Vec2) -> f64 {
        let dist = |(p, q): (Vec2, Vec2)| crate::geometry::segment_segment_distance(a, b, p, q);
        if self.index.is_none() {
            return self.edges().map(dist).fold(f64::INFINITY, f64::min);
        }
        // every edge nearer than the one nearest to `a` meets the segment's box grown by
        // that distance
        let bound = self.nearest_edge(a).0;
        let (lo, hi) = (a.min(b) - Vec2::splat(bound), a.max(b) + Vec2::splat(bound));
        let mut best = bound;
        self.for_edges_near(lo, hi, |p, q| best = best.min(dist((p, q))));
        best
    }

    /// Nearest boundary feature with its outward normal.
    pub(crate) fn nearest_feature(&self, p: Vec2) -> Feature {
        let (dist, q, a, b) = self.nearest_edge(p);
        let inside = self.contains_strict(p);
        let normal = if dist > 1e-9 {
            let away = (p - q) / dist;
            if inside { -away } else { away }
        } else {
            // On the edge: outward is to the right of a counter-clockwise ring.
            let e = (b - a).normalize_or_zero();
            let right = Vec2::new(e.y, -e.x);
            if self.counter_clockwise { right } else { -right }
        };
        Feature { distance_m: dist, normal }
    }

    /// Outward normal of the edge nearest to the boundary point `x`.
    pub(crate) fn boundary_normal(&self, x: Vec2) -> Vec2 {
        let (_, _, a, b) = self.nearest_edge(x);
        let e = (b - a).normalize_or_zero();
        let right = Vec2::new(e.y, -e.x);
        if self.counter_clockwise { right } else { -right }
    }

    /// Parameters `t ∈ [0, 1]` where segment `a + t(b−a)` is inside the polygon.
    pub(crate) fn inside_intervals(&self, a: Vec2, b: Vec2, out: &mut Intervals) {
        if !self.bbox.intersects(&Aabb::from_corners(a, b)) {
            return;
        }
        let d = b - a;
        let mut cuts: Vec<f64> = vec![0.0, 1.0];
        // an edge the segment crosses meets its box
        self.for_edges_near(a.min(b), a.max(b), |p, q| {
            let e = q - p;
            let den = d.perp_dot(e);
            if den.abs() <= f64::MIN_POSITIVE {
                return;
            }
            let w = p - a;
            let t = w.perp_dot(e) / den;
            let s = w.perp_dot(d) / den;
            if (0.0..=1.0).contains(&s) && t > 0.0 && t < 1.0 {
                cuts.push(t);
            }
        });
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            if w[1] - w[0] > 1e-15 && self.contains(a + 0.5 * (w[0] + w[1]) * d) {
                out.push(w[0], w[1]);
            }
        }
    }

    /// Convex vertices, m: those where the boundary turns the way the ring runs.
    #[must_use]
    pub fn convex_vertices_m(&self) -> Vec<Vec2> {
        let n = self.vertices_m.len();
        let sign = if self.counter_clockwise { 1.0 } else { -1.0 };
        (0..n)
            .filter(|&i| {
                let (prev, here, next) =
                    (self.vertices_m[(i + n - 1) % n], self.vertices_m[i], self.vertices_m[(i + 1) % n]);
                sign * (here - prev).perp_dot(next - here) > 0.0
            })
            .map(|i| self.vertices_m[i])
            .collect()
    }

    /// Bounding box.
    #[must_use]
    pub fn bounding_box(&self) -> Aabb {
        self.bbox
    }

    /// Closed ring for drawing.
    #[must_use]
    pub fn outline(&self) -> Vec<Vec2> {
        let mut pts = self.vertices_m.clone();
        if let Some(&first) = pts.first() {
            pts.push(first);
        }
        pts
    }
}

/// Why a ring (at least three vertices, the last joining the first) is not a simple polygon
/// with an area, if it is not: coinciding vertices, crossing edges, no area.
#[must_use]
pub fn simple_polygon_problem(ring: &[Vec2]) -> Option<String> {
    let n = ring.len();
    for i in 0..n {
        if ring[i].distance(ring[(i + 1) % n]) < 1e-6 {
            return Some(format!("vertices {i} and {} coincide", (i + 1) % n));
        }
    }
    let seg = |i: usize| (ring[i], ring[(i + 1) % n]);
    // Each edge is tested against the edges whose boxes meet its own, found in an R-tree:
    // the same first pair (i, j) as testing every pair, in O(n log n) for the usual ring
    // instead of n², which took seconds on a scenario of 20 polygons of 5 000 vertices.
    let tree: rstar::RTree<rstar::primitives::GeomWithData<rstar::primitives::Rectangle<[f64; 2]>, usize>> =
        rstar::RTree::bulk_load(
            (0..n)
                .map(|i| {
                    let (a, b) = seg(i);
                    let r = rstar::primitives::Rectangle::from_corners(
                        [a.x.min(b.x), a.y.min(b.y)],
                        [a.x.max(b.x), a.y.max(b.y)],
                    );
                    rstar::primitives::GeomWithData::new(r, i)
                })
                .collect(),
        );
    for i in 0..n {
        let (a, b) = seg(i);
        let env = rstar::AABB::from_corners([a.x.min(b.x), a.y.min(b.y)], [a.x.max(b.x), a.y.max(b.y)]);
        let first = tree
            .locate_in_envelope_intersecting(&env)
            .map(|e| e.data)
            // adjacent edges share a vertex and are allowed to touch there
            .filter(|&j| j > i && !(j == i + 1 || (i == 0 && j == n - 1)))
            .filter(|&j| {
                let (c, d) = seg(j);
                segments_intersect(a, b, c, d)
            })
            .min();
        if let Some(j) = first {
            return Some(format!("polygon is not simple: edges {i} and {j} cross"));
        }
    }
    // after the crossing test, so that a figure-eight, whose two halves cancel, is called
    // what it is rather than "no area"
    let area = signed_area_m2(ring);
    if area.abs() < 1.0 {
        return Some("polygon has no area (all vertices on a line?)".into());
    }
    None
}
