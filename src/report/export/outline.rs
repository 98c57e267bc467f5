//! Exported outlines: the threats and the fence as the receiving tool draws them.
//!
//! A receiving tool draws a polygon's edges straight in latitude and longitude (GeoJSON,
//! RFC 7946 §3.1.1; QGroundControl, PX4 and ArduPilot geofences) or along geodesics (Google
//! Earth's tessellated KML), while the planner's edges are straight in its plane. Over a
//! long edge the two part by hundreds of metres (a 140 km fence edge at 57° N: 612 m), and
//! even an arc's short chords can let the true circle poke out by a fraction of a metre.
//! Every outline is therefore built in three steps:
//!
//! 1. **Circumscribe** the arcs of circles and sectors: a vertex every [`ARC_STEP_DEG`] at
//!    most, and closer on large radii, so that the chords touch the arc from outside and
//!    overshoot it by at most [`ARC_OVERSHOOT_MAX_M`].
//! 2. **Offset** the ring by [`OUTLINE_OFFSET_M`] in the plane: outward for threats (rounded
//!    at convex corners, mitred at reflex ones), inward for the fence, so that the exported
//!    shape contains the threat (lies inside the fence) with room to spare.
//! 3. **Densify** each edge at its midpoint in the plane until both of its drawings (straight
//!    in latitude and longitude, and the geodesic) stay within [`EDGE_RENDER_TOLERANCE_M`] of
//!    the plane's chord. The new vertices lie on the offset ring, so its shape is unchanged.
//!
//! As drawn by any of those tools, an exported threat then contains the planner's threat
//! with at least `OUTLINE_OFFSET_M − EDGE_RENDER_TOLERANCE_M` = 0.5 m to spare, and every
//! point of its boundary lies within [`EXPORT_TOLERANCE_M`] of the planner's boundary
//! (`ARC_OVERSHOOT_MAX_M + 1.04·OUTLINE_OFFSET_M + EDGE_RENDER_TOLERANCE_M` ≈ 7.6 m). The
//! tests in `tests/geo.rs` sample the true boundaries and the exported edges densely and
//! check both in latitude and longitude.

use crate::geo::{GeoPoint, LocalFrame};
use crate::geometry::{Vec2, point_segment_distance, segments_intersect, signed_area_m2};
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};

/// Largest angle between two vertices of an exported arc, degrees.
pub const ARC_STEP_DEG: f64 = 5.0;

/// Largest distance by which an exported arc's chords may pass outside the arc, m (large
/// radii get a vertex more often than every [`ARC_STEP_DEG`]).
pub const ARC_OVERSHOOT_MAX_M: f64 = 4.0;

/// Distance by which every exported outline is moved off the planner's shape in the plane,
/// m: outward for threats, inward for the fence.
pub const OUTLINE_OFFSET_M: f64 = 2.0;

/// Largest distance between an exported edge as a tool draws it (straight in latitude and
/// longitude, or a geodesic) and the straight edge in the planner's plane, m.
pub const EDGE_RENDER_TOLERANCE_M: f64 = 1.5;

/// Stated bound: every point of an exported outline, as drawn, lies within this distance of
/// the planner's boundary of the same threat or fence, m.
pub const EXPORT_TOLERANCE_M: f64 = 10.0;

/// Largest angle of a rounded corner's piece in the outward offset, degrees.
const CORNER_STEP_DEG: f64 = 30.0;

/// Samples per edge at which the drawn edge is compared with the chord (interior points).
const RENDER_SAMPLES: usize = 7;

/// Edges shorter than this are compared with their chord at the middle only, m.
const RENDER_SHORT_M: f64 = 20_000.0;

/// Directions at which a circle's scale in the plane is compared with the geodesic's: the
/// scale varies with direction as `cos 2θ` does, so 72 samples miss its extreme by a
/// hundred-thousandth of the radius, well inside the offset.
const CIRCLE_SAMPLES: u32 = 72;

/// Deepest halving of one edge (2^24 pieces: far beyond any edge the scenario limits allow).
const MAX_SPLIT_DEPTH: u32 = 24;

/// An outline ready to write.
#[derive(Debug, Clone)]
pub(crate) struct Outline {
    /// Vertices in the plane, m, counter-clockwise, not closed.
    pub plane: Vec<Vec2>,
    /// The same vertices in WGS84.
    pub geo: Vec<GeoPoint>,
    /// Largest distance between a drawn edge and its plane chord, m (at most
    /// [`EDGE_RENDER_TOLERANCE_M`]).
    pub render_m: f64,
    /// Whether the offset could be applied (a ring whose offset would cross itself, at a
    /// feature narrower than twice the offset, is exported unoffset).
    pub offset: bool,
}

/// Which side of the planner's shape the outline must lie on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// A threat: the outline contains it.
    Outside,
    /// The fence: the outline lies inside it.
    Inside,
}

/// Vertex step of an arc of radius `radius_m`, rad: at most [`ARC_STEP_DEG`], and small
/// enough that the circumscribing chords overshoot by at most [`ARC_OVERSHOOT_MAX_M`]
/// (a chord over a step `h` on radius `r/cos(h/2)` lies `r(1/cos(h/2) − 1)` off the arc).
fn arc_step_rad(radius_m: f64) -> f64 {
    let by_overshoot = 2.0 * (1.0 / (1.0 + ARC_OVERSHOOT_MAX_M / radius_m.max(1e-9))).acos();
    ARC_STEP_DEG.to_radians().min(by_overshoot)
}

/// Points of an arc from `from_rad` over `span_rad` (counter-clockwise), on a radius that
/// makes the chords tangent to the arc of radius `radius_m`.
fn arc(center: Vec2, radius_m: f64, from_rad: f64, span_rad: f64) -> Vec<Vec2> {
    let n = (span_rad / arc_step_rad(radius_m)).ceil().max(1.0) as usize;
    let step = span_rad / n as f64;
    let r = radius_m / (0.5 * step).cos();
    (0..=n).map(|k| from_rad + step * k as f64).map(|a| center + Vec2::new(a.cos(), a.sin()) * r).collect()
}

/// A circumscribing polygon of a circle, counter-clockwise, not closed.
pub(crate) fn circle_ring(center: Vec2, radius_m: f64) -> Vec<Vec2> {
    let mut ring = arc(center, radius_m, 0.0, std::f64::consts::TAU);
    ring.pop();
    ring
}

/// A circumscribing polygon of a sector (apex and arc), counter-clockwise, not closed.
pub(crate) fn sector_ring(apex: Vec2, radius_m: f64, axis_rad: f64, span_rad: f64) -> Vec<Vec2> {
    if span_rad >= std::f64::consts::TAU - 1e-9 {
        return circle_ring(apex, radius_m);
    }
    let mut ring = vec![apex];
    ring.extend(arc(apex, radius_m, axis_rad - 0.5 * span_rad, span_rad));
    ring
}

/// The ring in counter-clockwise order.
pub(crate) fn ccw(mut ring: Vec<Vec2>) -> Vec<Vec2> {
    if signed_area_m2(&ring) < 0.0 {
        ring.reverse();
    }
    ring
}

/// The ring moved `d_m` to the right of its direction of travel (outward for a
/// counter-clockwise ring): every edge moves parallel to itself; a corner turning left
/// (convex for a counter-clockwise ring) is rounded by chords circumscribing the circle of
/// radius `d_m` around it, a corner turning right is mitred. Every point of the result lies
/// at least `d_m` from the ring (and at most `1.04·d_m` at a rounded corner), as long as the
/// result does not cross itself, which the caller checks.
fn offset_right(ring: &[Vec2], d_m: f64) -> Vec<Vec2> {
    let n = ring.len();
    let normal = |a: Vec2, b: Vec2| {
        let t = (b - a).normalize_or_zero();
        Vec2::new(t.y, -t.x)
    };
    let mut out = Vec::with_capacity(n * 2);
    for i in 0..n {
        let (u, v, w) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
        let (n1, n2) = (normal(u, v), normal(v, w));
        let turn = (v - u).perp_dot(w - v);
        let cos = n1.dot(n2).clamp(-1.0, 1.0);
        let angle = cos.acos();
        if turn > 0.0 && angle > CORNER_STEP_DEG.to_radians() {
            // rounded: k chords tangent to the circle of radius d around v, from n1 to n2
            let k = (angle / CORNER_STEP_DEG.to_radians()).ceil() as usize;
            let step = angle / k as f64;
            let r = d_m / (0.5 * step).cos();
            // n2 is n1 turned clockwise by `angle` (a left turn turns the right normal left)
            let a1 = n1.y.atan2(n1.x);
            let sense = if n1.perp_dot(n2) >= 0.0 { 1.0 } else { -1.0 };
            for j in 0..k {
                let a = a1 + sense * step * (j as f64 + 0.5);
                out.push(v + Vec2::new(a.cos(), a.sin()) * r);
            }
        } else {
            // the two offset lines meet at v + d (n1 + n2)/(1 + n1·n2)
            out.push(v + (n1 + n2) * (d_m / (1.0 + cos).max(1e-3)));
        }
    }
    out
}

/// Whether the ring is simple: no two non-adjacent edges meet (a sweep over the edges'
/// boxes, so that thousands of vertices stay cheap).
pub(crate) fn is_simple(ring: &[Vec2]) -> bool {
    let n = ring.len();
    if n < 3 {
        return false;
    }
    let mut edges: Vec<(f64, f64, usize)> = (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            (a.x.min(b.x), a.x.max(b.x), i)
        })
        .collect();
    edges.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (k, &(_, hi, i)) in edges.iter().enumerate() {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        for &(lo2, _, j) in &edges[k + 1..] {
            if lo2 > hi {
                break;
            }
            let adjacent = (i + 1) % n == j || (j + 1) % n == i;
            if adjacent {
                continue;
            }
            if segments_intersect(a, b, ring[j], ring[(j + 1) % n]) {
                return false;
            }
        }
    }
    true
}

/// How far the two drawings of the edge `a`–`b` (straight in latitude and longitude, and
/// the geodesic between its ends) stray from the plane's straight edge, m, at
/// [`RENDER_SAMPLES`] interior points; on an edge shorter than [`RENDER_SHORT_M`], at its
/// middle only: the projection's distortion changes over hundreds of kilometres, so along a
/// short edge the drawing bends evenly and strays most at the middle.
pub(crate) fn render_deviation_m(frame: &LocalFrame, geodesic: &Geodesic, a: Vec2, b: Vec2) -> f64 {
    let (ga, gb) = (frame.to_geo(a), frame.to_geo(b));
    let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) =
        geodesic.inverse(ga.lat_deg, ga.lon_deg, gb.lat_deg, gb.lon_deg);
    let mut worst: f64 = 0.0;
    let samples = if a.distance(b) < RENDER_SHORT_M { 1 } else { RENDER_SAMPLES };
    for k in 1..=samples {
        let f = k as f64 / (samples + 1) as f64;
        let straight =
            GeoPoint::new(ga.lat_deg + f * (gb.lat_deg - ga.lat_deg), ga.lon_deg + f * (gb.lon_deg - ga.lon_deg));
        let (lat, lon): (f64, f64) = geodesic.direct(ga.lat_deg, ga.lon_deg, azi1, f * s12);
        for p in [straight, GeoPoint::new(lat, lon)] {
            worst = worst.max(point_segment_distance(frame.to_local_m(p), a, b));
        }
    }
    worst
}

/// The ring with every edge halved (in the plane) until it is drawn within
/// [`EDGE_RENDER_TOLERANCE_M`] of its chord; returns the ring and the largest deviation left.
fn densify(frame: &LocalFrame, ring: &[Vec2]) -> (Vec<Vec2>, f64) {
    let geodesic = Geodesic::wgs84();
    let mut out = Vec::with_capacity(ring.len());
    let mut worst: f64 = 0.0;
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        // depth-first halving, left half first, so that the vertices come out in order
        let mut stack = vec![(a, b, 0u32)];
        while let Some((p, q, depth)) = stack.pop() {
            let dev = render_deviation_m(frame, &geodesic, p, q);
            if dev > EDGE_RENDER_TOLERANCE_M && depth < MAX_SPLIT_DEPTH {
                let m = 0.5 * (p + q);
                stack.push((m, q, depth + 1));
                stack.push((p, m, depth + 1));
            } else {
                worst = worst.max(dev);
                out.push(p);
            }
        }
    }
    (out, worst)
}

/// The exported outline of the planner's ring `ring` (any orientation, not closed).
pub(crate) fn outline(frame: &LocalFrame, ring: Vec<Vec2>, side: Side) -> Outline {
    let ring = ccw(ring);
    let offset_ring = match side {
        Side::Outside => offset_right(&ring, OUTLINE_OFFSET_M),
        Side::Inside => {
            // the right of a clockwise ring is its inside
            let mut cw = ring.clone();
            cw.reverse();
            let mut r = offset_right(&cw, OUTLINE_OFFSET_M);
            r.reverse();
            r
        }
    };
    let offset = is_simple(&offset_ring) && signed_area_m2(&offset_ring) > 0.0;
    let base = if offset { offset_ring } else { ring };
    let (plane, render_m) = densify(frame, &base);
    let geo = plane.iter().map(|p| frame.to_geo(*p)).collect();
    Outline { plane, geo, render_m, offset }
}

/// Radius of a QGroundControl fence circle (a geodesic circle round the centre as written)
/// that contains the planner's circle with [`OUTLINE_OFFSET_M`] to spare, m: the planner's
/// circle is round in the plane, whose scale away from the origin differs from the
/// geodesic's by up to 0.4 %.
pub(crate) fn fence_circle_radius_m(frame: &LocalFrame, center: Vec2, radius_m: f64) -> f64 {
    let g = Geodesic::wgs84();
    let c = frame.to_geo(center);
    (0..CIRCLE_SAMPLES)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / f64::from(CIRCLE_SAMPLES);
            let p = frame.to_geo(center + Vec2::new(a.cos(), a.sin()) * (radius_m + OUTLINE_OFFSET_M));
            let s: f64 = g.inverse(c.lat_deg, c.lon_deg, p.lat_deg, p.lon_deg);
            s
        })
        .fold(0.0, f64::max)
}

/// The plane radius (largest and smallest) of the geodesic circle of `radius_m` round the
/// plane point `center`, m: the fence circle as an autopilot measures it, in the plane.
pub(crate) fn geodesic_circle_in_plane_m(frame: &LocalFrame, center: Vec2, radius_m: f64) -> (f64, f64) {
    let g = Geodesic::wgs84();
    let c = frame.to_geo(center);
    let mut lo = f64::INFINITY;
    let mut hi: f64 = 0.0;
    for k in 0..CIRCLE_SAMPLES {
        let azi = f64::from(k) * 360.0 / f64::from(CIRCLE_SAMPLES);
        let (lat, lon): (f64, f64) = g.direct(c.lat_deg, c.lon_deg, azi, radius_m);
        let d = frame.to_local_m(GeoPoint::new(lat, lon)).distance(center);
        lo = lo.min(d);
        hi = hi.max(d);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::OriginSource;

    fn frame() -> LocalFrame {
        LocalFrame::new(GeoPoint::new(57.0, -4.0), OriginSource::Scenario)
    }

    #[test]
    fn circumscribed_circle_contains_the_circle_and_overshoots_little() {
        for radius in [300.0, 1000.0, 15_000.0, 200_000.0] {
            let ring = circle_ring(Vec2::ZERO, radius);
            for i in 0..ring.len() {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                // every edge touches the circle from outside; vertices overshoot by the bound
                let d = point_segment_distance(Vec2::ZERO, a, b);
                assert!(d >= radius - 1e-6, "r {radius}: edge {i} at {d}");
                assert!(a.length() - radius <= ARC_OVERSHOOT_MAX_M + 1e-9, "r {radius}: vertex {i}");
            }
        }
    }

    #[test]
    fn outward_offset_keeps_its_distance_from_a_non_convex_ring() {
        // a U opening west: convex and reflex corners
        let ring: Vec<Vec2> = [
            [0.0, 0.0],
            [300.0, 0.0],
            [300.0, 300.0],
            [0.0, 300.0],
            [0.0, 200.0],
            [200.0, 200.0],
            [200.0, 100.0],
            [0.0, 100.0],
        ]
        .iter()
        .map(|p| Vec2::from(*p))
        .collect();
        let out = offset_right(&ccw(ring.clone()), 2.0);
        assert!(is_simple(&out));
        let dist = |p: Vec2| {
            (0..ring.len())
                .map(|i| point_segment_distance(p, ring[i], ring[(i + 1) % ring.len()]))
                .fold(f64::MAX, f64::min)
        };
        for i in 0..out.len() {
            let (a, b) = (out[i], out[(i + 1) % out.len()]);
            for k in 0..=20 {
                let p = a.lerp(b, f64::from(k) / 20.0);
                let d = dist(p);
                assert!((2.0 - 1e-9..=2.0 * 1.04).contains(&d), "point {p:?} at {d} m");
            }
        }
    }

    #[test]
    fn a_long_edge_is_densified_until_drawn_within_the_tolerance() {
        let f = frame();
        let g = Geodesic::wgs84();
        let ring = vec![Vec2::new(-70e3, -70e3), Vec2::new(70e3, -70e3), Vec2::new(70e3, 70e3), Vec2::new(-70e3, 70e3)];
        // undensified, a 140 km edge is drawn hundreds of metres off
        assert!(render_deviation_m(&f, &g, ring[2], ring[3]) > 100.0);
        let o = outline(&f, ring, Side::Inside);
        assert!(o.offset && o.render_m <= EDGE_RENDER_TOLERANCE_M);
        for i in 0..o.plane.len() {
            let (a, b) = (o.plane[i], o.plane[(i + 1) % o.plane.len()]);
            assert!(render_deviation_m(&f, &g, a, b) <= EDGE_RENDER_TOLERANCE_M);
        }
    }

    #[test]
    fn a_ring_too_narrow_to_offset_is_exported_as_it_is() {
        // a slit 1 m wide: offsetting outward by 2 m crosses itself
        let ring: Vec<Vec2> =
            [[0.0, 0.0], [100.0, 0.0], [100.0, 1.0], [10.0, 1.0], [10.0, 2.0], [100.0, 2.0], [100.0, 3.0], [0.0, 3.0]]
                .iter()
                .map(|p| Vec2::from(*p))
                .collect();
        let o = outline(&frame(), ring, Side::Outside);
        assert!(!o.offset);
        assert!(is_simple(&o.plane));
    }
}
