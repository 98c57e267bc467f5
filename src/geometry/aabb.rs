//! Axis-aligned bounding boxes, used to skip threats that cannot matter.

use super::Vec2;

/// An axis-aligned box `[min, max]` in metres. An empty box has `min > max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower-left corner, m.
    pub min: Vec2,
    /// Upper-right corner, m.
    pub max: Vec2,
}

impl Aabb {
    /// The box holding nothing; growing it by a point gives that point.
    pub const EMPTY: Aabb =
        Aabb { min: Vec2::new(f64::INFINITY, f64::INFINITY), max: Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY) };

    /// Box spanned by two corners in any order.
    #[must_use]
    pub fn from_corners(a: Vec2, b: Vec2) -> Self {
        Self { min: a.min(b), max: a.max(b) }
    }

    /// Smallest box holding every point; [`Aabb::EMPTY`] for none.
    #[must_use]
    pub fn from_points(points: impl IntoIterator<Item = Vec2>) -> Self {
        points.into_iter().fold(Self::EMPTY, |b, p| b.including(p))
    }

    /// Box around a disc.
    #[must_use]
    pub fn around(center: Vec2, radius_m: f64) -> Self {
        let r = Vec2::splat(radius_m);
        Self { min: center - r, max: center + r }
    }

    /// This box grown to include `p`.
    #[must_use]
    pub fn including(self, p: Vec2) -> Self {
        Self { min: self.min.min(p), max: self.max.max(p) }
    }

    /// Union of two boxes.
    #[must_use]
    pub fn union(self, other: Aabb) -> Self {
        Self { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    /// This box grown by `margin_m` on every side.
    #[must_use]
    pub fn inflated(self, margin_m: f64) -> Self {
        let m = Vec2::splat(margin_m);
        Self { min: self.min - m, max: self.max + m }
    }

    /// Whether the two boxes share at least one point.
    #[must_use]
    pub fn intersects(&self, other: &Aabb) -> bool {
        self.min.x <= other.max.x && other.min.x <= self.max.x && self.min.y <= other.max.y && other.min.y <= self.max.y
    }

    /// Distance from `p` to the box, m (zero inside).
    #[must_use]
    pub fn distance_m(&self, p: Vec2) -> f64 {
        self.gap_m(&Aabb { min: p, max: p })
    }

    /// Distance between the two boxes, m (zero when they meet).
    #[must_use]
    pub fn gap_m(&self, other: &Aabb) -> f64 {
        let dx = (other.min.x - self.max.x).max(self.min.x - other.max.x).max(0.0);
        let dy = (other.min.y - self.max.y).max(self.min.y - other.max.y).max(0.0);
        // not `hypot`: its guard against overflow costs several times the square root, and
        // the keep-out rows ask for box distances at every sample point
        (dx * dx + dy * dy).sqrt()
    }

    /// Whether `p` lies in the closed box.
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Width and height, m.
    #[must_use]
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }

    /// Centre of the box.
    #[must_use]
    pub fn center(&self) -> Vec2 {
        0.5 * (self.min + self.max)
    }

    /// Whether the box holds no point.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_touching_at_an_edge_intersect() {
        let a = Aabb::from_corners(Vec2::ZERO, Vec2::new(1.0, 1.0));
        let b = Aabb::from_corners(Vec2::new(1.0, 0.5), Vec2::new(2.0, 2.0));
        let c = Aabb::from_corners(Vec2::new(1.1, 0.5), Vec2::new(2.0, 2.0));
        assert!(a.intersects(&b));
        assert!(!a.intersects(&c));
    }

    #[test]
    fn empty_box_grows_to_its_points() {
        assert!(Aabb::EMPTY.is_empty());
        let b = Aabb::from_points([Vec2::new(3.0, -1.0), Vec2::new(-2.0, 4.0)]);
        assert_eq!(b.min, Vec2::new(-2.0, -1.0));
        assert_eq!(b.max, Vec2::new(3.0, 4.0));
        assert!(b.contains(Vec2::new(0.0, 0.0)));
    }
}
