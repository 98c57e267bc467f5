//! Fan-shaped (sector) threat areas.
//!
//! A sector is the part of a disc of radius `r` around its apex whose bearing from the apex is
//! within half the span of its axis. The paper gives radius and coverage angle but no
//! orientation; `axis` is the direction the sector faces, measured like a heading
//! (0 = east, counter-clockwise). Points on the arc and on both straight edges count as
//! inside (closed set), as does the apex.

use super::{Feature, Intervals, ShapeError};
use crate::geometry::{Aabb, Vec2, closest_point_on_segment, rotate};
use std::f64::consts::{FRAC_PI_2, PI};

/// A fan-shaped threat area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sector {
    center_m: Vec2,
    radius_m: f64,
    axis_rad: f64,
    half_span_rad: f64,
    axis: Vec2,
    /// Unit vector of the edge at `axis + half_span` (counter-clockwise side).
    edge_ccw: Vec2,
    /// Unit vector of the edge at `axis − half_span` (clockwise side).
    edge_cw: Vec2,
}

impl Sector {
    /// Sector with apex `center_m`, `radius_m`, facing `axis_rad`, full opening `span_rad`,
    /// refused unless the numbers are finite, the radius positive and the span in `(0, 2π]`.
    ///
    /// ```
    /// use uavplan::geometry::Vec2;
    /// use uavplan::threat::Sector;
    /// assert!(Sector::try_new(Vec2::ZERO, 10e3, 0.0, 1.0).is_ok());
    /// assert!(Sector::try_new(Vec2::ZERO, 10e3, 0.0, 7.0).is_err());
    /// ```
    pub fn try_new(center_m: Vec2, radius_m: f64, axis_rad: f64, span_rad: f64) -> Result<Self, ShapeError> {
        if !crate::geometry::is_finite(center_m) {
            return Err(ShapeError::NotFinite { what: "apex" });
        }
        if !axis_rad.is_finite() {
            return Err(ShapeError::NotFinite { what: "axis" });
        }
        if !radius_m.is_finite() || radius_m <= 0.0 {
            return Err(ShapeError::Radius { radius_m });
        }
        if !(span_rad > 0.0 && span_rad <= std::f64::consts::TAU) {
            return Err(ShapeError::Span { span_rad });
        }
        Ok(Self::new(center_m, radius_m, axis_rad, span_rad))
    }

    /// Sector with apex `center_m`, `radius_m > 0`, facing `axis_rad`, full opening
    /// `span_rad ∈ (0, 2π]`, unchecked (scenario validation checks them; [`Sector::try_new`]
    /// checks them in code).
    #[must_use]
    pub fn new(center_m: Vec2, radius_m: f64, axis_rad: f64, span_rad: f64) -> Self {
        let half = 0.5 * span_rad;
        let axis = Vec2::new(axis_rad.cos(), axis_rad.sin());
        Self {
            center_m,
            radius_m,
            axis_rad,
            half_span_rad: half,
            axis,
            edge_ccw: rotate(axis, half),
            edge_cw: rotate(axis, -half),
        }
    }

    /// Apex (centre of the disc), m.
    #[must_use]
    pub fn center_m(&self) -> Vec2 {
        self.center_m
    }

    /// Radius, m.
    #[must_use]
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// Direction the sector faces, rad.
    #[must_use]
    pub fn axis_rad(&self) -> f64 {
        self.axis_rad
    }

    /// Full opening angle, rad.
    #[must_use]
    pub fn span_rad(&self) -> f64 {
        2.0 * self.half_span_rad
    }

    fn is_full_disc(&self) -> bool {
        self.half_span_rad >= PI
    }

    /// Convex corners of the boundary, m: both ends of the arc (the counter-clockwise end
    /// first), then the apex when the span is less than a half turn (a wider span makes it a
    /// reflex corner). A full disc has none.
    #[must_use]
    pub fn corners_m(&self) -> Vec<Vec2> {
        if self.is_full_disc() {
            return Vec::new();
        }
        let mut out = vec![self.center_m + self.radius_m * self.edge_ccw, self.center_m + self.radius_m * self.edge_cw];
        if self.half_span_rad < 0.5 * PI {
            out.push(self.center_m);
        }
        out
    }

    /// Whether the bearing of `d` (relative to the apex) lies within the span.
    fn in_wedge(&self, d: Vec2) -> bool {
        if self.is_full_disc() {
            return true;
        }
        // Edge points count as inside; the slack absorbs rounding of points put on an edge.
        let slack = -1e-12 * d.length();
        let left_of_cw = self.edge_cw.perp_dot(d) >= slack;
        let right_of_ccw = d.perp_dot(self.edge_ccw) >= slack;
        if self.half_span_rad <= FRAC_PI_2 { left_of_cw && right_of_ccw } else { left_of_cw || right_of_ccw }
    }

    /// Whether segment `a`–`b` certainly misses the wedge (the sector's two edge half-planes),
    /// a quick test that spares the disc and edge intersections of most chords near a
    /// sector. Both ends must be clearly outside: a margin above the slack of
    /// [`Sector::in_wedge`] keeps the answer the same as the full test's.
    pub(super) fn misses_wedge(&self, a: Vec2, b: Vec2) -> bool {
        if self.is_full_disc() {
            return false;
        }
        let (da, db) = (a - self.center_m, b - self.center_m);
        let margin = -1e-9 * da.length().max(db.length());
        let out_cw = |d: Vec2| self.edge_cw.perp_dot(d) < margin;
        let out_ccw = |d: Vec2| d.perp_dot(self.edge_ccw) < margin;
        if self.half_span_rad <= FRAC_PI_2 {
            // a convex wedge: both ends beyond the same edge line
            (out_cw(da) && out_cw(db)) || (out_ccw(da) && out_ccw(db))
        } else {
            // a reflex wedge: its complement is convex, and holds both ends
            out_cw(da) && out_ccw(da) && out_cw(db) && out_ccw(db)
        }
    }

    /// Whether `p` lies in the closed sector.
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        let d = p - self.center_m;
        d.length_squared() <= self.radius_m * self.radius_m && self.in_wedge(d)
    }

    /// Nearest boundary feature (arc, either edge, or a corner) with its outward normal.
    pub(crate) fn nearest_feature(&self, p: Vec2) -> Feature {
        self.nearest_feature_and_inside(p).0
    }

    /// [`Sector::nearest_feature`] and whether `p` is inside, from one pass (the signed
    /// distance needs both, and the keep-out rows ask for it at every sample).
    pub(crate) fn nearest_feature_and_inside(&self, p: Vec2) -> (Feature, bool) {
        let d = p - self.center_m;
        let len = d.length();
        let radial = if len > 0.0 { d / len } else { self.axis };
        let wedge = self.in_wedge(d);
        let inside = d.length_squared() <= self.radius_m * self.radius_m && wedge;
        // Arc: the radial projection if the bearing is inside the span, else the nearer end.
        let mut best = if wedge {
            Feature { distance_m: (len - self.radius_m).abs(), normal: radial }
        } else {
            Feature { distance_m: f64::INFINITY, normal: radial }
        };
        if self.is_full_disc() {
            return (best, inside);
        }
        for (edge, outward) in [
            (self.edge_ccw, Vec2::new(-self.edge_ccw.y, self.edge_ccw.x)),
            (self.edge_cw, Vec2::new(self.edge_cw.y, -self.edge_cw.x)),
        ] {
            let tip = self.center_m + self.radius_m * edge;
            let (q, _) = closest_point_on_segment(p, self.center_m, tip);
            let dist = p.distance(q);
            if dist < best.distance_m {
                let away = p - q;
                let normal = if dist > 1e-9 { if inside { -away / dist } else { away / dist } } else { outward };
                best = Feature { distance_m: dist, normal };
            }
        }
        (best, inside)
    }

    /// Distance from segment `a`–`b` to the sector, m, for a segment disjoint from it.
    ///
    /// Candidates: both edges (segment against segment, which covers the arc's ends), and
    /// the arc against the segment's ends and the foot of the perpendicular from the apex,
    /// where the nearest arc point is the radial one if its bearing is within the span.
    pub(crate) fn segment_distance_m(&self, a: Vec2, b: Vec2) -> f64 {
        let c = self.center_m;
        let to_arc = |p: Vec2| {
            let d = p - c;
            if self.in_wedge(d) { (d.length() - self.radius_m).abs() } else { f64::INFINITY }
        };
        let (foot, _) = closest_point_on_segment(c, a, b);
        let mut best = to_arc(a).min(to_arc(b)).min(to_arc(foot));
        if !self.is_full_disc() {
            for edge in [self.edge_ccw, self.edge_cw] {
                best = best.min(crate::geometry::segment_segment_distance(a, b, c, c + self.radius_m * edge));
            }
        }
        best
    }

    /// Outward normal of the boundary piece (arc or edge) nearest to the boundary point `x`.
    pub(crate) fn boundary_normal(&self, x: Vec2) -> Vec2 {
        let d = x - self.center_m;
        let radial = d.normalize_or(self.axis);
        if self.is_full_disc() {
            return radial;
        }
        let arc_residual = (d.length() - self.radius_m).abs();
        let ccw_residual = d.perp_dot(self.edge_ccw).abs();
        let cw_residual = self.edge_cw.perp_dot(d).abs();
        if arc_residual <= ccw_residual && arc_residual <= cw_residual {
            radial
        } else if ccw_residual <= cw_residual {
            Vec2::new(-self.edge_ccw.y, self.edge_ccw.x)
        } else {
            Vec2::new(self.edge_cw.y, -self.edge_cw.x)
        }
    }

    /// Parameters `t ∈ [0, 1]` where segment `a + t(b−a)` is inside the sector.
    pub(crate) fn inside_intervals(&self, a: Vec2, b: Vec2, out: &mut Intervals) {
        if self.misses_wedge(a, b) {
            return;
        }
        let mut disc = Intervals::new();
        super::Circle::new(self.center_m, self.radius_m).inside_intervals(a, b, &mut disc);
        let Some((lo, hi)) = disc.first() else {
            return;
        };
        if self.is_full_disc() {
            out.push(lo, hi);
            return;
        }
        // Breakpoints: the disc interval ends and the crossings of both edge lines.
        let d = b - a;
        let f = a - self.center_m;
        let mut cuts = [lo, hi, lo, lo];
        let mut n = 2;
        for edge in [self.edge_ccw, self.edge_cw] {
            let den = edge.perp_dot(d);
            if den.abs() > f64::MIN_POSITIVE {
                let t = -edge.perp_dot(f) / den;
                if t > lo && t < hi {
                    cuts[n] = t;
                    n += 1;
                }
            }
        }
        let cuts = &mut cuts[..n];
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            if w[1] - w[0] > 1e-15 && self.in_wedge(a + 0.5 * (w[0] + w[1]) * d - self.center_m) {
                out.push(w[0], w[1]);
            }
        }
    }

    /// Bounding box (of the whole disc; cheap and conservative).
    #[must_use]
    pub fn bounding_box(&self) -> Aabb {
        if self.is_full_disc() {
            return Aabb::around(self.center_m, self.radius_m);
        }
        // Apex, both tips and the arc's axis-aligned extremes that fall inside the span.
        let mut b = Aabb::from_points([
            self.center_m,
            self.center_m + self.radius_m * self.edge_ccw,
            self.center_m + self.radius_m * self.edge_cw,
        ]);
        for dir in [Vec2::X, Vec2::Y, -Vec2::X, -Vec2::Y] {
            if self.in_wedge(dir) {
                b = b.including(self.center_m + self.radius_m * dir);
            }
        }
        b
    }

    /// Boundary polygon (apex, arc, apex), for drawing.
    #[must_use]
    pub fn outline(&self, n: usize) -> Vec<Vec2> {
        let n = n.max(8);
        let mut pts = Vec::with_capacity(n + 3);
        if !self.is_full_disc() {
            pts.push(self.center_m);
        }
        let start = self.axis_rad - self.half_span_rad;
        for k in 0..=n {
            let a = start + 2.0 * self.half_span_rad * k as f64 / n as f64;
            pts.push(self.center_m + self.radius_m * Vec2::new(a.cos(), a.sin()));
        }
        if !self.is_full_disc() {
            pts.push(self.center_m);
        }
        pts
    }
}
