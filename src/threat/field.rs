//! Many static threats at once: union queries behind a spatial index.

use super::{Intervals, Shape};
use crate::geometry::{Aabb, Vec2};
use rstar::{AABB, RTree, primitives::GeomWithData, primitives::Rectangle};

/// Below this many shapes a linear scan over bounding boxes beats the R-tree.
const LINEAR_SCAN_MAX: usize = 32;

type Entry = GeomWithData<Rectangle<[f64; 2]>, usize>;

/// The static threats of a scene with a spatial index over their bounding boxes.
///
/// Queries that concern a region (a segment, a horizon's reach) only look at shapes whose box
/// meets that region, so their cost grows with the threats near the path, not with all threats.
#[derive(Debug, Clone, Default)]
pub struct ThreatField {
    shapes: Vec<Shape>,
    ids: Vec<usize>,
    boxes: Vec<Aabb>,
    index: Option<RTree<Entry>>,
}

impl ThreatField {
    /// Field of `(scenario index, shape)` pairs.
    #[must_use]
    pub fn new(shapes: Vec<(usize, Shape)>) -> Self {
        let ids: Vec<usize> = shapes.iter().map(|(i, _)| *i).collect();
        let shapes: Vec<Shape> = shapes.into_iter().map(|(_, s)| s).collect();
        let boxes: Vec<Aabb> = shapes.iter().map(Shape::bounding_box).collect();
        let index = (shapes.len() > LINEAR_SCAN_MAX).then(|| {
            RTree::bulk_load(
                boxes
                    .iter()
                    .enumerate()
                    .map(|(k, b)| GeomWithData::new(Rectangle::from_corners([b.min.x, b.min.y], [b.max.x, b.max.y]), k))
                    .collect(),
            )
        });
        Self { shapes, ids, boxes, index }
    }

    /// Number of shapes.
    #[must_use]
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there is no static threat.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Shape `k` (local index, `0..len()`).
    #[must_use]
    pub fn shape(&self, k: usize) -> &Shape {
        &self.shapes[k]
    }

    /// All shapes in local order.
    #[must_use]
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// Scenario index (position in the scenario's threat list) of local shape `k`.
    #[must_use]
    pub fn id(&self, k: usize) -> usize {
        self.ids[k]
    }

    /// Bounding box of local shape `k`.
    #[must_use]
    pub fn bounding_box(&self, k: usize) -> Aabb {
        self.boxes[k]
    }

    /// Box around every shape ([`Aabb::EMPTY`] when there is none).
    #[must_use]
    pub fn extent(&self) -> Aabb {
        self.boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(*b))
    }

    /// Calls `f` with the local index of every shape whose box meets `region`.
    pub fn for_each_near(&self, region: &Aabb, mut f: impl FnMut(usize)) {
        match &self.index {
            Some(tree) => {
                let env = AABB::from_corners([region.min.x, region.min.y], [region.max.x, region.max.y]);
                for e in tree.locate_in_envelope_intersecting(&env) {
                    f(e.data);
                }
            }
            None => {
                for (k, b) in self.boxes.iter().enumerate() {
                    if b.intersects(region) {
                        f(k);
                    }
                }
            }
        }
    }

    /// Local indices of the shapes whose box meets `region`, appended to `out`.
    pub fn near(&self, region: &Aabb, out: &mut Vec<usize>) {
        self.for_each_near(region, |k| out.push(k));
    }

    /// Number of shapes containing `p`.
    #[must_use]
    pub fn coverage(&self, p: Vec2) -> usize {
        let mut n = 0;
        self.for_each_near(&Aabb::from_corners(p, p), |k| {
            if self.shapes[k].contains(p) {
                n += 1;
            }
        });
        n
    }

    /// Exact length of segment `a`–`b` inside threats, summed over threats (a stretch inside
    /// two overlapping threats counts twice), m.
    #[must_use]
    pub fn inside_length_m(&self, a: Vec2, b: Vec2) -> f64 {
        let mut total = 0.0;
        let mut iv = Intervals::new();
        let len = a.distance(b);
        self.for_each_near(&Aabb::from_corners(a, b), |k| {
            iv.clear();
            self.shapes[k].inside_intervals(a, b, &mut iv);
            total += iv.total() * len;
        });
        total
    }

    /// Mission cost of a straight segment: `length + weight · inside length`, m.
    #[must_use]
    pub fn segment_cost_m(&self, a: Vec2, b: Vec2, exposure_weight: f64) -> f64 {
        a.distance(b) + exposure_weight * self.inside_length_m(a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::threat::Circle;
    use approx::assert_relative_eq;

    #[test]
    fn indexed_and_linear_queries_agree() {
        let mut shapes = Vec::new();
        for i in 0..100 {
            let c = Vec2::new((i % 10) as f64 * 3000.0, (i / 10) as f64 * 3000.0);
            shapes.push((i, Shape::Circle(Circle::new(c, 1000.0 + (i % 7) as f64 * 100.0))));
        }
        let big = ThreatField::new(shapes.clone());
        assert!(big.index.is_some());
        let a = Vec2::new(-500.0, 200.0);
        let b = Vec2::new(29000.0, 26000.0);
        let brute: f64 = shapes.iter().map(|(_, s)| s.inside_length_m(a, b)).sum();
        assert_relative_eq!(big.inside_length_m(a, b), brute, max_relative = 1e-12);
        let p = Vec2::new(3000.0, 3000.0);
        assert_eq!(big.coverage(p), shapes.iter().filter(|(_, s)| s.contains(p)).count());
    }

    #[test]
    fn overlapping_threats_count_twice() {
        let f = ThreatField::new(vec![
            (0, Shape::Circle(Circle::new(Vec2::ZERO, 1000.0))),
            (1, Shape::Circle(Circle::new(Vec2::ZERO, 500.0))),
        ]);
        let e = f.inside_length_m(Vec2::new(-2000.0, 0.0), Vec2::new(2000.0, 0.0));
        assert_relative_eq!(e, 3000.0, max_relative = 1e-12);
        assert_relative_eq!(
            f.segment_cost_m(Vec2::new(-2000.0, 0.0), Vec2::new(2000.0, 0.0), 10.0),
            4000.0 + 30000.0,
            max_relative = 1e-12
        );
    }
}
