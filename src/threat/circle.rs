//! Circular threat areas.

use super::{Feature, Intervals, ShapeError};
use crate::geometry::{Aabb, Vec2};

/// A disc-shaped threat area. Points on the rim count as inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    center_m: Vec2,
    radius_m: f64,
}

impl Circle {
    /// Disc at `center_m` with `radius_m > 0`, unchecked (scenario validation checks it;
    /// [`Circle::try_new`] checks it in code).
    #[must_use]
    pub fn new(center_m: Vec2, radius_m: f64) -> Self {
        Self { center_m, radius_m }
    }

    /// Disc at `center_m` with `radius_m`, refused unless both are finite and the radius is
    /// positive.
    ///
    /// ```
    /// use uavplan::geometry::Vec2;
    /// use uavplan::threat::Circle;
    /// assert!(Circle::try_new(Vec2::new(40e3, 55e3), 8e3).is_ok());
    /// assert!(Circle::try_new(Vec2::ZERO, 0.0).is_err());
    /// ```
    pub fn try_new(center_m: Vec2, radius_m: f64) -> Result<Self, ShapeError> {
        if !crate::geometry::is_finite(center_m) {
            return Err(ShapeError::NotFinite { what: "centre" });
        }
        if !radius_m.is_finite() || radius_m <= 0.0 {
            return Err(ShapeError::Radius { radius_m });
        }
        Ok(Self::new(center_m, radius_m))
    }

    /// Centre, m.
    #[must_use]
    pub fn center_m(&self) -> Vec2 {
        self.center_m
    }

    /// Radius, m.
    #[must_use]
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// Whether `p` lies in the closed disc.
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        p.distance_squared(self.center_m) <= self.radius_m * self.radius_m
    }

    /// Nearest boundary feature: distance to the rim and outward normal there.
    pub(crate) fn nearest_feature(&self, p: Vec2) -> Feature {
        let d = p - self.center_m;
        let len = d.length();
        let normal = if len > 0.0 { d / len } else { Vec2::X };
        Feature { distance_m: (len - self.radius_m).abs(), normal }
    }

    /// Parameters `t ∈ [0, 1]` where segment `a + t(b−a)` is inside the disc.
    pub(crate) fn inside_intervals(&self, a: Vec2, b: Vec2, out: &mut Intervals) {
        let d = b - a;
        let f = a - self.center_m;
        let qa = d.length_squared();
        let qb = f.dot(d);
        let qc = f.length_squared() - self.radius_m * self.radius_m;
        if qa <= f64::MIN_POSITIVE {
            if qc <= 0.0 {
                out.push(0.0, 1.0);
            }
            return;
        }
        let disc = qb * qb - qa * qc;
        if disc <= 0.0 {
            return;
        }
        let s = disc.sqrt();
        // Numerically stable roots of qa t² + 2 qb t + qc = 0.
        let q = -(qb + qb.signum() * s);
        let (mut t0, mut t1) = if q.abs() > f64::MIN_POSITIVE { (q / qa, qc / q) } else { (-s / qa, s / qa) };
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        let lo = t0.max(0.0);
        let hi = t1.min(1.0);
        if hi > lo {
            out.push(lo, hi);
        }
    }

    /// Bounding box.
    #[must_use]
    pub fn bounding_box(&self) -> Aabb {
        Aabb::around(self.center_m, self.radius_m)
    }

    /// Points of the rim, counter-clockwise, for drawing.
    #[must_use]
    pub fn outline(&self, n: usize) -> Vec<Vec2> {
        let n = n.max(8);
        (0..=n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                self.center_m + self.radius_m * Vec2::new(a.cos(), a.sin())
            })
            .collect()
    }
}
