//! The edges of a ring in an R-tree, for the distance and inside queries the export's checks
//! ask at thousands of points: a threat polygon may have 5 000 vertices, and a scan of every
//! edge per query made a `.plan` export of such a scene take seconds.

use crate::geometry::{Vec2, point_segment_distance, segment_segment_distance, segments_intersect};
use rstar::{AABB, RTree, primitives::GeomWithData, primitives::Rectangle};

type Entry = GeomWithData<Rectangle<[f64; 2]>, usize>;

/// A closed ring's edges behind a spatial index (coordinates in any plane: metres, or
/// longitude and latitude).
#[derive(Debug, Clone)]
pub(crate) struct EdgeIndex {
    ring: Vec<Vec2>,
    tree: RTree<Entry>,
}

impl EdgeIndex {
    /// The index of the ring (not closed).
    pub(crate) fn new(ring: Vec<Vec2>) -> Self {
        let n = ring.len();
        let entries = (0..n)
            .map(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                GeomWithData::new(
                    Rectangle::from_corners([a.x.min(b.x), a.y.min(b.y)], [a.x.max(b.x), a.y.max(b.y)]),
                    i,
                )
            })
            .collect();
        Self { ring, tree: RTree::bulk_load(entries) }
    }

    fn edge(&self, i: usize) -> (Vec2, Vec2) {
        (self.ring[i], self.ring[(i + 1) % self.ring.len()])
    }

    /// Edges whose box meets the box of `a`–`b` grown by `reach`.
    fn near(&self, a: Vec2, b: Vec2, reach: f64) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        let env = AABB::from_corners(
            [a.x.min(b.x) - reach, a.y.min(b.y) - reach],
            [a.x.max(b.x) + reach, a.y.max(b.y) + reach],
        );
        self.tree.locate_in_envelope_intersecting(&env).map(|e| self.edge(e.data)).collect::<Vec<_>>().into_iter()
    }

    /// Whether `p` lies in the closed ring (crossing number over the edges a ray towards +x
    /// meets, and the boundary counts as inside).
    pub(crate) fn contains(&self, p: Vec2) -> bool {
        let env = AABB::from_corners([p.x, p.y], [f64::INFINITY, p.y]);
        let mut inside = false;
        for e in self.tree.locate_in_envelope_intersecting(&env) {
            let (a, b) = self.edge(e.data);
            if point_segment_distance(p, a, b) <= 1e-12 * (1.0 + a.distance(b)) {
                return true;
            }
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Distance of the segment `a`–`b` from the region the ring bounds, when below `cap`:
    /// negative when the segment touches or enters it, `cap` when it is farther.
    pub(crate) fn segment_distance(&self, a: Vec2, b: Vec2, cap: f64) -> f64 {
        let mut best = cap;
        for (p, q) in self.near(a, b, cap) {
            if segments_intersect(a, b, p, q) {
                return -1.0;
            }
            best = best.min(segment_segment_distance(a, b, p, q));
        }
        // no edge crossed: wholly inside or wholly outside
        if self.contains(a) { -1.0 } else { best }
    }

    /// Signed distance of `p` from the ring's boundary when below `cap` in size: negative
    /// inside, and `±cap` when farther.
    pub(crate) fn point_distance(&self, p: Vec2, cap: f64) -> f64 {
        let d = self.near(p, p, cap).map(|(a, b)| point_segment_distance(p, a, b)).fold(cap, f64::min);
        if self.contains(p) { -d } else { d }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indexed_queries_agree_with_a_square() {
        let sq = EdgeIndex::new(vec![Vec2::ZERO, Vec2::new(10.0, 0.0), Vec2::new(10.0, 10.0), Vec2::new(0.0, 10.0)]);
        assert!(
            sq.contains(Vec2::new(5.0, 5.0)) && sq.contains(Vec2::new(10.0, 5.0)) && !sq.contains(Vec2::new(11.0, 5.0))
        );
        assert_eq!(sq.segment_distance(Vec2::new(12.0, 0.0), Vec2::new(12.0, 10.0), 100.0), 2.0);
        assert_eq!(sq.segment_distance(Vec2::new(12.0, 0.0), Vec2::new(12.0, 10.0), 1.0), 1.0);
        assert!(sq.segment_distance(Vec2::new(2.0, 2.0), Vec2::new(3.0, 3.0), 1.0) < 0.0);
        assert!(sq.segment_distance(Vec2::new(-2.0, 5.0), Vec2::new(3.0, 5.0), 1.0) < 0.0);
        assert_eq!(sq.point_distance(Vec2::new(5.0, 4.0), 100.0), -4.0);
        assert_eq!(sq.point_distance(Vec2::new(5.0, -3.0), 100.0), 3.0);
    }
}
