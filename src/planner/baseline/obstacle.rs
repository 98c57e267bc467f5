//! Threats as convex polygonal obstacles, inflated by a clearance.
//!
//! Every static shape is split into convex pieces (a disc; a sector of at most 180°, larger
//! sectors in two halves; a convex polygon as it is, a non-convex one by ear clipping). The
//! `ρ`-offset `K ⊕ ρ` of a convex piece `K` is convex with support function `h_K(n) + ρ`, so
//! the polygon
//!
//! ```text
//! Q = ⋂_i { x : n_i·x ≤ h_K(n_i) + ρ }
//! ```
//!
//! over a set of outward normals `n_i` *circumscribes* the offset: every half-plane holds all
//! of `K ⊕ ρ`, so `Q` never cuts into it, and every point outside `Q` is farther than `ρ` from
//! the threat. The normals are 64 evenly spaced directions plus the normals of the piece's
//! straight faces (so straight offset edges are reproduced exactly); consecutive normals differ
//! by at most [`MAX_TURN_RAD`], which is therefore the largest exterior angle of `Q`. A path
//! that wraps `Q` turns by at most that angle at each vertex.

use crate::geometry::{Aabb, Vec2, convex_hull, orient, rotate};
use crate::threat::Shape;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Evenly spaced normal directions of a circumscribed polygon.
const DIRECTIONS: usize = 64;

/// Largest exterior angle of a circumscribed polygon, rad (`360°/64` plus the slack left by
/// merging near-equal normals).
#[cfg(test)]
pub(crate) const MAX_TURN_RAD: f64 = TAU / DIRECTIONS as f64 + 2.0 * MIN_NORMAL_GAP_RAD;

/// Normals closer than this are merged: their intersection would be ill-conditioned.
const MIN_NORMAL_GAP_RAD: f64 = 1e-3;

/// Slack of the strict-interior tests, m: a segment may run along a boundary or touch a
/// vertex without counting as entering.
pub(crate) const INTERIOR_EPS_M: f64 = 1e-3;

/// A convex piece of a threat, in metres.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Piece {
    /// Disc.
    Disc { center: Vec2, radius: f64 },
    /// Sector of at most 180°: apex, radius, axis (unit) and half-opening (≤ π/2).
    Sector { apex: Vec2, radius: f64, axis: Vec2, half: f64 },
    /// Convex polygon, counter-clockwise.
    Convex(Vec<Vec2>),
}

impl Piece {
    /// Support function `h(n) = max_{x ∈ K} n·x` for a unit `n`.
    fn support(&self, n: Vec2) -> f64 {
        match self {
            Piece::Disc { center, radius } => n.dot(*center) + radius,
            Piece::Sector { apex, radius, axis, half } => {
                let tip_ccw = *apex + *radius * rotate(*axis, *half);
                let tip_cw = *apex + *radius * rotate(*axis, -*half);
                let mut h = n.dot(*apex).max(n.dot(tip_ccw)).max(n.dot(tip_cw));
                // the arc's farthest point in direction n is on the arc when n lies in the span
                if n.dot(*axis) >= half.cos() {
                    h = h.max(n.dot(*apex) + radius);
                }
                h
            }
            Piece::Convex(pts) => pts.iter().map(|p| n.dot(*p)).fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// Angles of the outward normals of the piece's straight faces.
    fn face_normal_angles(&self) -> Vec<f64> {
        let angle = |v: Vec2| v.y.atan2(v.x);
        match self {
            Piece::Disc { .. } => Vec::new(),
            Piece::Sector { axis, half, .. } => {
                vec![angle(rotate(*axis, *half + FRAC_PI_2)), angle(rotate(*axis, -*half - FRAC_PI_2))]
            }
            Piece::Convex(pts) => {
                let n = pts.len();
                (0..n)
                    .filter_map(|i| {
                        let e = pts[(i + 1) % n] - pts[i];
                        (e.length() > 1e-9).then(|| angle(Vec2::new(e.y, -e.x)))
                    })
                    .collect()
            }
        }
    }
}

/// The convex pieces of a static threat; their union is the shape.
#[cfg(test)]
pub(crate) fn pieces(shape: &Shape) -> Vec<Piece> {
    pieces_within(shape, &super::visibility::Clock::default())
}

/// As [`pieces`]; past the `clock`'s deadline a polygon's triangulation stops and its hull
/// stands for it (the planning then reports that it ran out of time).
pub(crate) fn pieces_within(shape: &Shape, clock: &super::visibility::Clock) -> Vec<Piece> {
    match shape {
        Shape::Circle(c) => vec![Piece::Disc { center: c.center_m(), radius: c.radius_m() }],
        Shape::Sector(s) => {
            let half = 0.5 * s.span_rad();
            if half >= PI - 1e-12 {
                return vec![Piece::Disc { center: s.center_m(), radius: s.radius_m() }];
            }
            // a sector wider than 180° is not convex: split it into halves of at most 180°
            let parts = if half <= FRAC_PI_2 { 1 } else { 2 };
            let sub = half / parts as f64;
            (0..parts)
                .map(|k| {
                    let axis_rad = s.axis_rad() - half + sub * (2 * k + 1) as f64;
                    Piece::Sector {
                        apex: s.center_m(),
                        radius: s.radius_m(),
                        axis: Vec2::new(axis_rad.cos(), axis_rad.sin()),
                        half: sub,
                    }
                })
                .collect()
        }
        Shape::Polygon(g) => {
            let mut ring = g.vertices_m().to_vec();
            if g.signed_area_m2() < 0.0 {
                ring.reverse();
            }
            if is_convex(&ring) {
                vec![Piece::Convex(ring)]
            } else {
                match triangulate(&ring, clock) {
                    Some(tris) => tris.into_iter().map(|t| Piece::Convex(t.to_vec())).collect(),
                    // a ring that rounding keeps from clipping: its hull holds it, so the
                    // obstacle is larger than the threat but never smaller
                    None => vec![Piece::Convex(convex_hull(&ring))],
                }
            }
        }
    }
}

/// Whether a counter-clockwise ring turns left (or goes straight) at every vertex.
fn is_convex(ccw: &[Vec2]) -> bool {
    let n = ccw.len();
    (0..n).all(|i| {
        let (a, b, c) = (ccw[(i + n - 1) % n], ccw[i], ccw[(i + 1) % n]);
        (b - a).perp_dot(c - b) >= -1e-9 * (b - a).length() * (c - b).length()
    })
}

/// Ear-clipping triangulation of a simple counter-clockwise ring; `None` when rounding
/// leaves no ear. Kept by hand rather than `earcutr`: the crate triangulates differently,
/// which would change the Detour baseline's published results, and it has no deadline.
fn triangulate(ccw: &[Vec2], clock: &super::visibility::Clock) -> Option<Vec<[Vec2; 3]>> {
    let mut idx: Vec<usize> = (0..ccw.len()).collect();
    let mut out = Vec::with_capacity(ccw.len());
    while idx.len() > 3 {
        if clock.expired() {
            return None;
        }
        let m = idx.len();
        let mut clipped = false;
        for i in 0..m {
            let (ia, ib, ic) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            let (a, b, c) = (ccw[ia], ccw[ib], ccw[ic]);
            let turn = (b - a).perp_dot(c - b);
            let scale = (b - a).length() * (c - b).length();
            if turn.abs() <= 1e-12 * scale {
                // a vertex on the line through its neighbours adds nothing
                idx.remove(i);
                clipped = true;
                break;
            }
            if turn < 0.0 {
                continue;
            }
            let blocked = idx.iter().any(|&j| {
                j != ia && j != ib && j != ic && {
                    let p = ccw[j];
                    p != a && p != b && p != c && in_triangle(p, a, b, c)
                }
            });
            if !blocked {
                out.push([a, b, c]);
                idx.remove(i);
                clipped = true;
                break;
            }
        }
        if !clipped {
            return None;
        }
    }
    if idx.len() == 3 {
        let (a, b, c) = (ccw[idx[0]], ccw[idx[1]], ccw[idx[2]]);
        if (b - a).perp_dot(c - b).abs() > 0.0 {
            out.push([a, b, c]);
        }
    }
    Some(out)
}

/// Whether `p` lies in the closed counter-clockwise triangle `abc`.
fn in_triangle(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> bool {
    orient(a, b, p) >= 0.0 && orient(b, c, p) >= 0.0 && orient(c, a, p) >= 0.0
}

/// Vertices (counter-clockwise) of the polygon circumscribing `piece ⊕ clearance_m`.
pub(crate) fn inflate(piece: &Piece, clearance_m: f64) -> Vec<Vec2> {
    // (angle, is a face normal)
    let mut normals: Vec<(f64, bool)> = (0..DIRECTIONS).map(|k| (TAU * k as f64 / DIRECTIONS as f64, false)).collect();
    normals.extend(piece.face_normal_angles().into_iter().map(|a| (a.rem_euclid(TAU), true)));
    normals.sort_by(|a, b| a.0.total_cmp(&b.0));
    // merge near-equal normals, keeping face normals (they make straight edges exact)
    let mut kept: Vec<(f64, bool)> = Vec::with_capacity(normals.len());
    for (a, face) in normals {
        match kept.last_mut() {
            Some(last) if a - last.0 < MIN_NORMAL_GAP_RAD => {
                if face && !last.1 {
                    *last = (a, face);
                }
            }
            _ => kept.push((a, face)),
        }
    }
    if kept.len() > 1 {
        let (first, last) = (kept[0], kept[kept.len() - 1]);
        if first.0 + TAU - last.0 < MIN_NORMAL_GAP_RAD {
            if last.1 && !first.1 {
                kept[0] = (last.0 - TAU, true);
            }
            kept.pop();
        }
    }
    let lines: Vec<(Vec2, f64)> = kept
        .iter()
        .map(|(a, _)| {
            let n = Vec2::new(a.cos(), a.sin());
            (n, piece.support(n) + clearance_m)
        })
        .collect();
    let m = lines.len();
    let mut out: Vec<Vec2> = Vec::with_capacity(m);
    for i in 0..m {
        let ((n1, h1), (n2, h2)) = (lines[i], lines[(i + 1) % m]);
        let det = n1.perp_dot(n2);
        let x = Vec2::new((h1 * n2.y - h2 * n1.y) / det, (n1.x * h2 - n2.x * h1) / det);
        if out.last().is_none_or(|p: &Vec2| p.distance(x) > 1e-6) {
            out.push(x);
        }
    }
    if out.len() > 1 && out[0].distance(out[out.len() - 1]) <= 1e-6 {
        out.pop();
    }
    out
}

/// A convex polygonal obstacle: the region the planned polyline must stay out of.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Obstacle {
    /// Vertices, counter-clockwise, m.
    pub vertices: Vec<Vec2>,
    /// Edge half-planes `(n, c)`, inside is `n·x ≤ c` for every edge.
    halfplanes: Vec<(Vec2, f64)>,
    /// Bounding box.
    pub bbox: Aabb,
    /// Ids (scenario indices) of the threats it stands for.
    pub threats: Vec<usize>,
}

impl Obstacle {
    /// Obstacle from a convex counter-clockwise ring.
    pub fn new(vertices: Vec<Vec2>, threats: Vec<usize>) -> Self {
        let n = vertices.len();
        let halfplanes = (0..n)
            .filter_map(|i| {
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                let e = b - a;
                let len = e.length();
                (len > 0.0).then(|| {
                    let normal = Vec2::new(e.y, -e.x) / len;
                    (normal, normal.dot(a))
                })
            })
            .collect();
        let bbox = Aabb::from_points(vertices.iter().copied());
        Self { vertices, halfplanes, bbox, threats }
    }

    /// Whether `p` lies inside by more than `eps_m`.
    pub fn contains_strictly(&self, p: Vec2, eps_m: f64) -> bool {
        self.bbox.contains(p) && self.halfplanes.iter().all(|(n, c)| n.dot(p) < c - eps_m)
    }

    /// Whether `p` lies in the closed polygon (with [`INTERIOR_EPS_M`] of slack).
    pub fn contains(&self, p: Vec2) -> bool {
        self.bbox.inflated(INTERIOR_EPS_M).contains(p)
            && self.halfplanes.iter().all(|(n, c)| n.dot(p) <= c + INTERIOR_EPS_M)
    }

    /// Whether segment `a`–`b` passes through the interior (deeper than [`INTERIOR_EPS_M`]):
    /// Cyrus–Beck clipping against the shrunk half-planes.
    pub fn blocks(&self, a: Vec2, b: Vec2) -> bool {
        if !self.bbox.intersects(&Aabb::from_corners(a, b)) {
            return false;
        }
        let d = b - a;
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for (n, c) in &self.halfplanes {
            let num = c - INTERIOR_EPS_M - n.dot(a);
            let den = n.dot(d);
            if den.abs() <= f64::MIN_POSITIVE {
                if num <= 0.0 {
                    return false;
                }
            } else if den > 0.0 {
                hi = hi.min(num / den);
            } else {
                lo = lo.max(num / den);
            }
            if lo >= hi {
                return false;
            }
        }
        hi - lo > 1e-12
    }

    /// Whether the two polygons overlap or touch (no separating axis with a gap above
    /// `gap_m`).
    pub fn touches(&self, other: &Obstacle, gap_m: f64) -> bool {
        if !self.bbox.inflated(gap_m).intersects(&other.bbox) {
            return false;
        }
        let separated = |p: &Obstacle, q: &Obstacle| {
            p.halfplanes.iter().any(|(n, c)| q.vertices.iter().all(|v| n.dot(*v) > c + gap_m))
        };
        !(separated(self, other) || separated(other, self))
    }

    /// Edges as `(start, end)` pairs.
    pub fn edges(&self) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| (self.vertices[i], self.vertices[(i + 1) % n]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::threat::{Circle, Polygon, Sector};

    /// Largest exterior angle of a counter-clockwise ring, rad.
    fn max_exterior(ring: &[Vec2]) -> f64 {
        let n = ring.len();
        (0..n)
            .map(|i| {
                let (a, b, c) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
                let (u, v) = (b - a, c - b);
                u.perp_dot(v).atan2(u.dot(v))
            })
            .fold(0.0, f64::max)
    }

    fn shapes() -> Vec<Shape> {
        vec![
            Shape::Circle(Circle::new(Vec2::new(1000.0, -500.0), 15_000.0)),
            Shape::Sector(Sector::new(Vec2::new(0.0, 0.0), 30_000.0, 1.0, 120f64.to_radians())),
            Shape::Sector(Sector::new(Vec2::new(0.0, 0.0), 10_000.0, -2.0, 250f64.to_radians())),
            Shape::Polygon(Polygon::new(vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(8000.0, 0.0),
                Vec2::new(8000.0, 8000.0),
                Vec2::new(4000.0, 3000.0),
                Vec2::new(0.0, 8000.0),
            ])),
        ]
    }

    #[test]
    fn inflated_pieces_circumscribe_the_offset_and_turn_at_most_six_degrees() {
        let rho = 300.0;
        for shape in shapes() {
            let obstacles: Vec<Obstacle> =
                pieces(&shape).iter().map(|p| Obstacle::new(inflate(p, rho), vec![0])).collect();
            for (k, o) in obstacles.iter().enumerate() {
                assert!(max_exterior(&o.vertices) <= MAX_TURN_RAD + 1e-12);
                assert!(MAX_TURN_RAD < 6f64.to_radians());
                // every vertex outside the other pieces (a graph node) is at least ρ from the
                // threat
                for v in &o.vertices {
                    let other = obstacles.iter().enumerate().any(|(j, q)| j != k && q.contains_strictly(*v, 1e-3));
                    if !other {
                        let d = shape.signed_distance_m(*v);
                        assert!(d >= rho - 1e-6, "{v} at {d}");
                    }
                }
            }
            // every point at distance exactly ρ outside the shape lies in some piece's polygon
            // (the union of the offsets of the pieces is the offset of the shape)
            let bb = shape.bounding_box().inflated(2.0 * rho);
            for i in 0..=80 {
                for j in 0..=80 {
                    let p = Vec2::new(
                        bb.min.x + bb.size().x * f64::from(i) / 80.0,
                        bb.min.y + bb.size().y * f64::from(j) / 80.0,
                    );
                    if shape.signed_distance_m(p) <= rho - 1e-6 {
                        assert!(obstacles.iter().any(|o| o.contains(p)), "{p} within ρ of {shape:?} is uncovered");
                    }
                }
            }
        }
    }

    #[test]
    fn circle_polygon_overshoots_by_the_secant_of_half_a_step() {
        let r = 15_000.0 + 300.0;
        let ring = inflate(&Piece::Disc { center: Vec2::ZERO, radius: 15_000.0 }, 300.0);
        assert_eq!(ring.len(), DIRECTIONS);
        let far = ring.iter().map(|v| v.length()).fold(0.0, f64::max);
        assert!((far - r / (PI / DIRECTIONS as f64).cos()).abs() < 1e-6);
    }

    #[test]
    fn wide_sector_splits_into_convex_halves_and_l_shape_into_triangles() {
        let wide = Shape::Sector(Sector::new(Vec2::ZERO, 1000.0, 0.0, 270f64.to_radians()));
        assert_eq!(pieces(&wide).len(), 2);
        let l = Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(0.0, 2.0),
        ]);
        let area = l.signed_area_m2();
        let tris = pieces(&Shape::Polygon(l));
        assert_eq!(tris.len(), 4);
        let sum: f64 = tris
            .iter()
            .map(|p| match p {
                Piece::Convex(t) => 0.5 * (t[1] - t[0]).perp_dot(t[2] - t[0]),
                _ => 0.0,
            })
            .sum();
        assert!((sum - area).abs() < 1e-12, "{sum} vs {area}");
    }

    #[test]
    fn segments_along_an_edge_do_not_count_as_entering() {
        let sq = Obstacle::new(
            vec![Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0), Vec2::new(10.0, 10.0), Vec2::new(0.0, 10.0)],
            vec![0],
        );
        assert!(!sq.blocks(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)));
        assert!(!sq.blocks(Vec2::new(-5.0, 0.0), Vec2::new(0.0, 0.0)));
        assert!(sq.blocks(Vec2::new(0.0, 0.0), Vec2::new(10.0, 10.0)));
        assert!(sq.blocks(Vec2::new(-1.0, 5.0), Vec2::new(11.0, 5.0)));
        assert!(!sq.blocks(Vec2::new(-1.0, 11.0), Vec2::new(11.0, 11.0)));
        let other = Obstacle::new(
            vec![Vec2::new(10.0, 0.0), Vec2::new(20.0, 0.0), Vec2::new(20.0, 10.0), Vec2::new(10.0, 10.0)],
            vec![1],
        );
        assert!(sq.touches(&other, 1e-6));
        let far = Obstacle::new(
            vec![Vec2::new(11.0, 0.0), Vec2::new(20.0, 0.0), Vec2::new(20.0, 10.0), Vec2::new(11.0, 10.0)],
            vec![1],
        );
        assert!(!sq.touches(&far, 1e-6));
        assert_eq!(convex_hull(&[sq.vertices.clone(), far.vertices.clone()].concat()).len(), 4);
    }
}
