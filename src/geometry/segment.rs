//! Straight segments: closest points and distances.

use super::{Vec2, orient};

/// The point of segment `a`–`b` closest to `p`, with its parameter `t ∈ [0, 1]`.
#[must_use]
pub fn closest_point_on_segment(p: Vec2, a: Vec2, b: Vec2) -> (Vec2, f64) {
    let d = b - a;
    let len2 = d.length_squared();
    if len2 <= f64::MIN_POSITIVE {
        return (a, 0.0);
    }
    let t = ((p - a).dot(d) / len2).clamp(0.0, 1.0);
    (a + t * d, t)
}

/// Euclidean distance from `p` to segment `a`–`b`, m.
#[must_use]
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    p.distance(closest_point_on_segment(p, a, b).0)
}

/// Whether segments `a`–`b` and `c`–`d` share a point (touching counts), decided by exact
/// orientation signs ([`orient`]), so that the answer never depends on rounding.
#[must_use]
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    // collinear or touching cases: an end point exactly on the other segment
    let within = |p: Vec2, q: Vec2, r: Vec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (o1 == 0.0 && within(a, b, c))
        || (o2 == 0.0 && within(a, b, d))
        || (o3 == 0.0 && within(c, d, a))
        || (o4 == 0.0 && within(c, d, b))
}

/// Euclidean distance between segments `a`–`b` and `c`–`d`, m: zero when they meet, else
/// the smallest of the four end-point-to-segment distances (two disjoint segments are
/// nearest at an end point of one of them).
#[must_use]
pub fn segment_segment_distance(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn distance_between_segments() {
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0));
        // crossing
        assert_eq!(segment_segment_distance(a, b, Vec2::new(5.0, -1.0), Vec2::new(5.0, 1.0)), 0.0);
        // parallel, 3 apart, overlapping in x
        assert_relative_eq!(segment_segment_distance(a, b, Vec2::new(2.0, 3.0), Vec2::new(20.0, 3.0)), 3.0);
        // end to end, a 3-4-5 gap
        assert_relative_eq!(segment_segment_distance(a, b, Vec2::new(13.0, 4.0), Vec2::new(20.0, 9.0)), 5.0);
        // a T: the other's end 2 above the middle
        assert_relative_eq!(segment_segment_distance(a, b, Vec2::new(5.0, 2.0), Vec2::new(5.0, 8.0)), 2.0);
        // touching at an end point
        assert_eq!(segment_segment_distance(a, b, b, Vec2::new(12.0, 5.0)), 0.0);
        // collinear, disjoint
        assert_relative_eq!(segment_segment_distance(a, b, Vec2::new(12.0, 0.0), Vec2::new(15.0, 0.0)), 2.0);
    }

    #[test]
    fn distance_to_interior_and_end_points() {
        let a = Vec2::new(0.0, 0.0);
        let b = Vec2::new(10.0, 0.0);
        assert_relative_eq!(point_segment_distance(Vec2::new(5.0, 3.0), a, b), 3.0);
        assert_relative_eq!(point_segment_distance(Vec2::new(13.0, 4.0), a, b), 5.0);
        assert_relative_eq!(point_segment_distance(Vec2::new(-3.0, -4.0), a, b), 5.0);
        assert_relative_eq!(point_segment_distance(Vec2::new(1.0, 1.0), a, a), 2f64.sqrt());
    }
}
