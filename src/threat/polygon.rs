//! Polygonal threat areas (no-fly zones drawn on a map).

use super::{Feature, Intervals};
use crate::geometry::{Aabb, Vec2, closest_point_on_segment};

/// A simple polygon (convex or not, either orientation). Its boundary counts as inside.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    vertices_m: Vec<Vec2>,
    bbox: Aabb,
    counter_clockwise: bool,
}

impl Polygon {
    /// Polygon through `vertices_m` (at least three, not repeating the first at the end; checked
    /// by scenario validation together with simplicity).
    #[must_use]
    pub fn new(mut vertices_m: Vec<Vec2>) -> Self {
        if vertices_m.len() > 1 && vertices_m.first() == vertices_m.last() {
            vertices_m.pop();
        }
        let bbox = Aabb::from_points(vertices_m.iter().copied());
        let n = vertices_m.len();
        let twice_area: f64 = (0..n).map(|i| vertices_m[i].perp_dot(vertices_m[(i + 1) % n])).sum();
        Self { vertices_m, bbox, counter_clockwise: twice_area >= 0.0 }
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
        0.5 * self.edges().map(|(a, b)| a.perp_dot(b)).sum::<f64>()
    }

    fn contains_strict(&self, p: Vec2) -> bool {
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
        self.contains_strict(p) || self.nearest_edge(p).0 <= 1e-9
    }

    fn nearest_edge(&self, p: Vec2) -> (f64, Vec2, Vec2, Vec2) {
        let mut best = (f64::INFINITY, Vec2::ZERO, Vec2::ZERO, Vec2::ZERO);
        for (a, b) in self.edges() {
            let (q, _) = closest_point_on_segment(p, a, b);
            let d = p.distance(q);
            if d < best.0 {
                best = (d, q, a, b);
            }
        }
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
        for (p, q) in self.edges() {
            let e = q - p;
            let den = d.perp_dot(e);
            if den.abs() <= f64::MIN_POSITIVE {
                continue;
            }
            let w = p - a;
            let t = w.perp_dot(e) / den;
            let s = w.perp_dot(d) / den;
            if (0.0..=1.0).contains(&s) && t > 0.0 && t < 1.0 {
                cuts.push(t);
            }
        }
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
