//! Straight segments: closest points and distances.

use super::Vec2;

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

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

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
