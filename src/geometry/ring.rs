//! Orientation, rings and hulls: the plane's predicates, exact where a sign decides.
//!
//! Orientation signs come from `robust` (Shewchuk's adaptive exact predicates): a float
//! cross product near zero can take either sign, and a hull or a crossing test built on it
//! then disagrees with itself. The convex hull is Andrew's monotone chain over that predicate,
//! written here because the only crate offering one (`geo`) would bring its whole geometry
//! type hierarchy for this one call.

use super::Vec2;

/// Twice the signed area of triangle `a b c`, with an exact sign: positive when `c` lies to
/// the left of the directed line `a → b` (counter-clockwise), negative to the right, zero
/// only when the three are exactly collinear.
#[must_use]
pub fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    let p = |v: Vec2| robust::Coord { x: v.x, y: v.y };
    robust::orient2d(p(a), p(b), p(c))
}

/// Signed area of a closed ring (the last vertex joins the first), m²: positive when the
/// ring runs counter-clockwise.
#[must_use]
pub fn signed_area_m2(ring: &[Vec2]) -> f64 {
    let n = ring.len();
    0.5 * (0..n).map(|i| ring[i].perp_dot(ring[(i + 1) % n])).sum::<f64>()
}

/// Convex hull of `points`, counter-clockwise, without collinear points (Andrew's monotone
/// chain); fewer than three distinct points come back as they are.
#[must_use]
pub fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| a.distance(*b) <= 1e-9);
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && orient(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_is_exact_where_floats_round() {
        // three points on the line y = x, far from the origin: the float cross product of
        // their differences is not zero, the exact predicate is
        let a = Vec2::new(1e15, 1e15);
        let b = Vec2::new(1e15 + 3.0, 1e15 + 3.0);
        let c = Vec2::new(1e15 + 7.0, 1e15 + 7.0);
        assert_eq!(orient(a, b, c), 0.0);
        assert!(orient(Vec2::ZERO, Vec2::X, Vec2::Y) > 0.0);
        assert!(orient(Vec2::ZERO, Vec2::X, -Vec2::Y) < 0.0);
    }

    #[test]
    fn ring_area_and_hull_known_answers() {
        let square = [Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0), Vec2::new(2.0, 3.0), Vec2::new(0.0, 3.0)];
        assert_eq!(signed_area_m2(&square), 6.0);
        let mut cw = square.to_vec();
        cw.reverse();
        assert_eq!(signed_area_m2(&cw), -6.0);
        // interior and edge-midpoint points are dropped; the corners come back counter-clockwise
        let mut pts = square.to_vec();
        pts.extend([Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(2.0, 1.5)]);
        let hull = convex_hull(&pts);
        assert_eq!(hull.len(), 4);
        assert!(signed_area_m2(&hull) > 0.0);
        for c in square {
            assert!(hull.contains(&c), "{c:?} missing from {hull:?}");
        }
    }
}
