//! Threat areas and the queries every shape answers.
//!
//! Static threats ([`Shape`]: circles, fan-shaped sectors, polygons) cost exposure when the UAV
//! flies inside them; moving threats ([`MovingCircle`]) must be avoided. Every static shape
//! answers the same exact queries:
//!
//! - `contains(p)`: closed-set membership (the boundary is inside);
//! - `signed_distance_m(p)`: distance to the boundary, negative inside, positive outside;
//! - `depth_m(p)`: penetration depth, `max(0, −signed distance)`;
//! - `inside_length_m(a, b)`: exact length of a straight segment inside the shape, from the
//!   segment's crossings with every boundary piece.

mod circle;
mod crossing;
mod field;
mod moving;
mod polygon;
mod radar;
mod sector;
mod shape_error;
pub mod velocity_obstacle;
mod volume;

pub use circle::Circle;
pub use crossing::{Crossing, DEPTH_SPACING_M, crossings};
pub use field::ThreatField;
pub use moving::{MotionKind, MotionModel, MovingCircle, MovingState, ThreatTracks};
pub use polygon::{INDEXED_VERTICES, Polygon, simple_polygon_problem};
pub use radar::{
    EARTH_RADIUS_M, EFFECTIVE_EARTH_RADIUS_M, REFRACTION_FACTOR, Radar, RadarMask, Visibility, bulge_m, horizon_range_m,
};
pub use sector::Sector;
pub use shape_error::ShapeError;
pub use volume::{Inside, Volume};

use crate::geometry::{Aabb, QuadBezier, Vec2};

/// The boundary piece nearest to a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Feature {
    /// Unsigned distance to the boundary, m.
    pub distance_m: f64,
    /// Outward unit normal of the boundary at the nearest point.
    pub normal: Vec2,
}

/// Parameter intervals `[t0, t1] ⊂ [0, 1]` of a segment, sorted and disjoint.
///
/// Kept on the stack for the common case: a circle gives one interval, a sector at most two.
#[derive(Debug, Clone, Default)]
pub struct Intervals {
    inline: [(f64, f64); 4],
    len: usize,
    spill: Vec<(f64, f64)>,
}

impl Intervals {
    /// No intervals.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends `[lo, hi]`, merging it with the previous interval when they touch.
    pub fn push(&mut self, lo: f64, hi: f64) {
        if let Some(last) = self.last_mut() {
            if lo <= last.1 + 1e-12 {
                last.1 = last.1.max(hi);
                return;
            }
        }
        if self.len < self.inline.len() {
            self.inline[self.len] = (lo, hi);
            self.len += 1;
        } else {
            self.spill.push((lo, hi));
        }
    }

    fn last_mut(&mut self) -> Option<&mut (f64, f64)> {
        if let Some(l) = self.spill.last_mut() {
            return Some(l);
        }
        if self.len > 0 { Some(&mut self.inline[self.len - 1]) } else { None }
    }

    /// The first interval, if any.
    #[must_use]
    pub fn first(&self) -> Option<(f64, f64)> {
        (self.len > 0).then(|| self.inline[0])
    }

    /// All intervals in order.
    pub fn iter(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.inline[..self.len].iter().copied().chain(self.spill.iter().copied())
    }

    /// Sum of the interval lengths (a fraction of the segment).
    #[must_use]
    pub fn total(&self) -> f64 {
        self.iter().map(|(a, b)| b - a).sum()
    }

    /// Whether there is no interval.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Removes every interval.
    pub fn clear(&mut self) {
        self.len = 0;
        self.spill.clear();
    }
}

/// A piece of a threat's boundary, for closest approaches (see [`Shape::boundary_pieces`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoundaryPiece {
    /// A convex corner.
    Corner(Vec2),
    /// A circle, or the arc of a sector on it.
    Arc {
        /// Centre, m.
        center_m: Vec2,
        /// Radius, m.
        radius_m: f64,
    },
    /// A straight edge.
    Edge {
        /// One end, m.
        from_m: Vec2,
        /// The other end, m.
        to_m: Vec2,
    },
}

impl BoundaryPiece {
    /// How much nearer to the piece than the nearer of two samples `du` apart the curve can
    /// come between them, m, outside the piece: the second derivative of the distance along
    /// the curve bounds it, `(|B'|²/r + |B''|)·du²/8` to an arc of radius `r` and
    /// `|B''|·du²/8` to a line. A corner can be passed at any distance between two samples.
    #[must_use]
    pub fn sampling_error_m(&self, curve: &QuadBezier, du: f64) -> f64 {
        let bend = curve.second_deriv().length();
        match *self {
            BoundaryPiece::Corner(_) => f64::INFINITY,
            BoundaryPiece::Arc { radius_m, .. } => {
                let speed2 = curve.deriv(0.0).length_squared().max(curve.deriv(1.0).length_squared());
                (speed2 / radius_m.max(f64::MIN_POSITIVE) + bend) * du * du / 8.0
            }
            BoundaryPiece::Edge { .. } => bend * du * du / 8.0,
        }
    }

    /// Parameter in `[u_lo, u_hi]` of `curve`'s closest approach to the piece, when the
    /// piece may lie within `reach_m` of the curve's box: to a corner, or to an arc's centre
    /// (which is the closest approach to the arc); for an edge, where the curve runs parallel
    /// to it (`B'(u)` is linear in `u`, so that is one parameter at most): the extreme of its
    /// distance to the edge's line, the least where the curve bends away from the edge, as
    /// it does past a threat it keeps clear of. The curve's ends are sampled anyway.
    #[must_use]
    pub fn closest_param(&self, curve: &QuadBezier, u_lo: f64, u_hi: f64, reach_m: f64) -> Option<f64> {
        let bx = curve.bounding_box();
        match *self {
            BoundaryPiece::Corner(c) => (bx.distance_m(c) <= reach_m).then(|| curve.closest_param(c, u_lo, u_hi)),
            BoundaryPiece::Arc { center_m, radius_m } => {
                (bx.distance_m(center_m) - radius_m <= reach_m).then(|| curve.closest_param(center_m, u_lo, u_hi))
            }
            BoundaryPiece::Edge { from_m, to_m } => {
                if bx.gap_m(&Aabb::from_points([from_m, to_m])) > reach_m {
                    return None;
                }
                let normal = (to_m - from_m).perp();
                let (a, b) = (curve.deriv(0.0).dot(normal), curve.deriv(1.0).dot(normal));
                // B'(u)·n = a + u(b − a) = 0
                let den = a - b;
                if den.abs() <= f64::MIN_POSITIVE {
                    return None;
                }
                let u = a / den;
                (u > u_lo && u < u_hi).then_some(u)
            }
        }
    }
}

/// A static threat area.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Disc.
    Circle(Circle),
    /// Fan-shaped sector.
    Sector(Sector),
    /// Simple polygon.
    Polygon(Polygon),
}

impl Shape {
    /// Whether `p` lies in the closed shape.
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        match self {
            Shape::Circle(c) => c.contains(p),
            Shape::Sector(s) => s.contains(p),
            Shape::Polygon(g) => g.contains(p),
        }
    }

    pub(crate) fn nearest_feature(&self, p: Vec2) -> Feature {
        match self {
            Shape::Circle(c) => c.nearest_feature(p),
            Shape::Sector(s) => s.nearest_feature(p),
            Shape::Polygon(g) => g.nearest_feature(p),
        }
    }

    /// A cheap lower bound of the signed distance from `p`, m: exact for circles, the
    /// distance to the sector's disc or to the polygon's box otherwise (each contains the
    /// shape, so the shape is no nearer).
    #[must_use]
    pub fn signed_distance_lower_bound_m(&self, p: Vec2) -> f64 {
        match self {
            Shape::Circle(c) => p.distance(c.center_m()) - c.radius_m(),
            Shape::Sector(s) => p.distance(s.center_m()) - s.radius_m(),
            Shape::Polygon(g) => {
                let b = g.bounding_box();
                if b.contains(p) { f64::NEG_INFINITY } else { b.distance_m(p) }
            }
        }
    }

    /// Distance from segment `a`–`b` to the shape, m, when the two are disjoint; `None`
    /// when the segment touches or enters the shape.
    ///
    /// Exact: disjoint closed sets are nearest between boundary pieces, and each pair of
    /// pieces (the segment against an edge, or against an arc) has finitely many candidate
    /// nearest points.
    #[must_use]
    pub fn segment_distance_m(&self, a: Vec2, b: Vec2) -> Option<f64> {
        if self.contains(a) || self.contains(b) {
            return None;
        }
        let mut iv = Intervals::new();
        self.inside_intervals(a, b, &mut iv);
        if !iv.is_empty() {
            return None;
        }
        let d = match self {
            Shape::Circle(c) => crate::geometry::point_segment_distance(c.center_m(), a, b) - c.radius_m(),
            Shape::Sector(s) => s.segment_distance_m(a, b),
            Shape::Polygon(g) => g.segment_edge_distance_m(a, b),
        };
        Some(d.max(0.0))
    }

    /// Signed distance to the boundary, m: negative inside, positive outside.
    #[must_use]
    pub fn signed_distance_m(&self, p: Vec2) -> f64 {
        self.signed_distance_with_gradient(p).0
    }

    /// Signed distance and its gradient (the outward normal at the nearest boundary point).
    ///
    /// The gradient is exact wherever the nearest boundary point is unique.
    #[must_use]
    pub fn signed_distance_with_gradient(&self, p: Vec2) -> (f64, Vec2) {
        if let Shape::Circle(c) = self {
            let d = p - c.center_m();
            let len = d.length();
            let n = if len > 0.0 { d / len } else { Vec2::X };
            return (len - c.radius_m(), n);
        }
        let (f, inside) = match self {
            Shape::Sector(s) => s.nearest_feature_and_inside(p),
            _ => (self.nearest_feature(p), self.contains(p)),
        };
        let sd = if inside { -f.distance_m } else { f.distance_m };
        (sd, f.normal)
    }

    /// Outward unit normal of the boundary piece through `x`, a point on (or very near) the
    /// boundary, such as where a segment crosses it.
    ///
    /// The piece is chosen by the smallest residual of its own equation, which stays robust
    /// for points that rounding has put a hair off the boundary.
    #[must_use]
    pub fn boundary_normal(&self, x: Vec2) -> Vec2 {
        match self {
            Shape::Circle(c) => (x - c.center_m()).normalize_or(Vec2::X),
            Shape::Sector(s) => s.boundary_normal(x),
            Shape::Polygon(g) => g.boundary_normal(x),
        }
    }

    /// Penetration depth, m: how far inside the boundary `p` is (zero outside).
    #[must_use]
    pub fn depth_m(&self, p: Vec2) -> f64 {
        (-self.signed_distance_m(p)).max(0.0)
    }

    /// Parameter intervals of segment `a`–`b` that lie inside the shape.
    pub fn inside_intervals(&self, a: Vec2, b: Vec2, out: &mut Intervals) {
        match self {
            Shape::Circle(c) => c.inside_intervals(a, b, out),
            Shape::Sector(s) => s.inside_intervals(a, b, out),
            Shape::Polygon(g) => g.inside_intervals(a, b, out),
        }
    }

    /// Exact length of segment `a`–`b` inside the shape, m.
    #[must_use]
    pub fn inside_length_m(&self, a: Vec2, b: Vec2) -> f64 {
        let mut iv = Intervals::new();
        self.inside_intervals(a, b, &mut iv);
        iv.total() * a.distance(b)
    }

    /// Bounding box.
    #[must_use]
    pub fn bounding_box(&self) -> Aabb {
        match self {
            Shape::Circle(c) => c.bounding_box(),
            Shape::Sector(s) => s.bounding_box(),
            Shape::Polygon(g) => g.bounding_box(),
        }
    }

    /// The pieces of the boundary a curve passing outside can come nearest to: its convex
    /// corners, its arcs (by their circles) and its straight edges. The nearest point of a
    /// curve to the shape is a closest approach to one of them; the keep-out rows sample each
    /// segment there too, since between two regular samples a curve can pass a corner or a
    /// small circle far nearer than at either.
    #[must_use]
    pub fn boundary_pieces(&self) -> Vec<BoundaryPiece> {
        match self {
            Shape::Circle(c) => vec![BoundaryPiece::Arc { center_m: c.center_m(), radius_m: c.radius_m() }],
            Shape::Sector(s) => {
                let mut out = vec![BoundaryPiece::Arc { center_m: s.center_m(), radius_m: s.radius_m() }];
                // the arc's ends come first (see `Sector::corners_m`): the edges run to them
                let corners = s.corners_m();
                if let [tip_ccw, tip_cw, ..] = corners[..] {
                    out.push(BoundaryPiece::Edge { from_m: s.center_m(), to_m: tip_ccw });
                    out.push(BoundaryPiece::Edge { from_m: s.center_m(), to_m: tip_cw });
                }
                out.extend(corners.into_iter().map(BoundaryPiece::Corner));
                out
            }
            Shape::Polygon(g) => {
                let mut out: Vec<BoundaryPiece> =
                    g.edges().map(|(a, b)| BoundaryPiece::Edge { from_m: a, to_m: b }).collect();
                out.extend(g.convex_vertices_m().into_iter().map(BoundaryPiece::Corner));
                out
            }
        }
    }

    /// Closed boundary ring for drawing, true to shape.
    #[must_use]
    pub fn outline(&self) -> Vec<Vec2> {
        match self {
            Shape::Circle(c) => c.outline(180),
            Shape::Sector(s) => s.outline(120),
            Shape::Polygon(g) => g.outline(),
        }
    }

    /// A length that sets the shape's scale (radius, or the radius of a disc of equal area).
    #[must_use]
    pub fn scale_m(&self) -> f64 {
        match self {
            Shape::Circle(c) => c.radius_m(),
            Shape::Sector(s) => s.radius_m(),
            Shape::Polygon(g) => (g.signed_area_m2().abs() / std::f64::consts::PI).sqrt(),
        }
    }

    /// Short name of the kind, as in scenario files.
    #[must_use]
    pub fn kind_name(&self) -> &'static str {
        match self {
            Shape::Circle(_) => "circle",
            Shape::Sector(_) => "sector",
            Shape::Polygon(_) => "polygon",
        }
    }
}

#[cfg(test)]
mod tests;
