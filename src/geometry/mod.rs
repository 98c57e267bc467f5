//! Plane geometry shared by every layer: vectors, headings, boxes and quadratic Bézier curves.
//!
//! # Conventions
//! - The plane is a local east-north frame in metres: `x` points east, `y` north.
//! - Angles and headings are measured from `+x` (east), counter-clockwise positive, in radians
//!   inside the library. This is the paper's heading η (eq. 1): `v = (v·cos η, v·sin η)`.
//!   Files use degrees with the same zero and sense.

mod aabb;
mod bezier;
mod ring;
mod segment;

pub use aabb::Aabb;
pub use bezier::{QuadBezier, TimedBezier, position_on};
pub use ring::{convex_hull, orient, signed_area_m2};
pub use segment::{closest_point_on_segment, point_segment_distance, segment_segment_distance, segments_intersect};

/// A point or vector in the local plane, metres (or m/s, m/s² where the name says so).
pub type Vec2 = glam::DVec2;

/// A point or vector of the plane with altitude: `x` east, `y` north, `z` up (metres above
/// mean sea level for a position).
pub type Vec3 = glam::DVec3;

/// `v as usize` (negative values and NaN give 0) for every `v` below 2⁶³, through `i64`: the
/// baseline x86-64 target has no unsigned conversion, so `as usize` takes several
/// instructions and a branch, and the planner reads grids bilinearly millions of times;
/// through `i64` it is two (beyond 2⁶³, far past any grid, both saturate).
#[must_use]
#[inline]
pub fn grid_index(v: f64) -> usize {
    v.max(0.0) as i64 as usize
}

/// Unit vector pointing along `heading_rad` (0 = east, counter-clockwise).
#[must_use]
pub fn heading_unit(heading_rad: f64) -> Vec2 {
    Vec2::new(heading_rad.cos(), heading_rad.sin())
}

/// Heading of a vector in radians, in `(-π, π]`; zero for the zero vector.
#[must_use]
pub fn heading_of(v: Vec2) -> f64 {
    v.y.atan2(v.x)
}

/// Wraps an angle into `(-π, π]`.
#[must_use]
pub fn wrap_pi(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut a = angle_rad.rem_euclid(TAU);
    if a > PI {
        a -= TAU;
    }
    a
}

/// Rotates `v` counter-clockwise by `angle_rad`.
#[must_use]
pub fn rotate(v: Vec2, angle_rad: f64) -> Vec2 {
    let (s, c) = angle_rad.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Returns `true` when every coordinate is finite.
#[must_use]
pub fn is_finite(v: Vec2) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn a_grid_index_is_the_unsigned_truncation() {
        let big = 2f64.powi(62);
        for v in [0.0, -0.0, 0.3, 0.999_999, 1.0, 7.5, 1e6 + 0.25, -0.4, -3.0, f64::NAN, big, f64::NEG_INFINITY] {
            assert_eq!(grid_index(v), v as usize, "{v}");
        }
        // past 2^63 both saturate far beyond any grid
        assert!(grid_index(f64::INFINITY) >= 1 << 62);
    }

    #[test]
    fn heading_zero_is_east_and_counter_clockwise() {
        let e = heading_unit(0.0);
        let n = heading_unit(FRAC_PI_2);
        assert_relative_eq!(e.x, 1.0);
        assert_relative_eq!(n.y, 1.0, epsilon = 1e-15);
        assert_relative_eq!(heading_of(Vec2::new(-1.0, 0.0)), PI);
        assert_relative_eq!(heading_of(Vec2::new(0.0, -2.0)), -FRAC_PI_2);
    }

    #[test]
    fn wrap_pi_keeps_half_open_interval() {
        assert_relative_eq!(wrap_pi(3.0 * PI), PI);
        assert_relative_eq!(wrap_pi(-PI), PI);
        assert_relative_eq!(wrap_pi(0.5), 0.5);
        assert_relative_eq!(wrap_pi(-0.5 - 2.0 * PI), -0.5, epsilon = 1e-12);
    }

    #[test]
    fn rotate_quarter_turn() {
        let r = rotate(Vec2::new(1.0, 0.0), FRAC_PI_2);
        assert_relative_eq!(r.x, 0.0, epsilon = 1e-15);
        assert_relative_eq!(r.y, 1.0);
    }
}
