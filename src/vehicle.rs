//! The fixed-wing UAV: performance limits and kinematic state (paper eqs. 1–2, 7–8).
//!
//! # Which acceleration is limited
//! The paper bounds "the acceleration" to `[a_min, a_max]` without saying whether it means the
//! change of speed or the whole acceleration vector. The planner enforces both readings:
//! the tangential acceleration stays in `[a_min, a_max]`, and the magnitude of the whole
//! acceleration vector (speed change and turning together) stays within
//! `max(|a_min|, a_max)`. A coordinated turn is further limited by the bank angle φ:
//! lateral acceleration `≤ g·tan φ`, i.e. turn rate `ω ≤ g·tan φ / v`.

use crate::geometry::{Vec2, heading_of, heading_unit};
use crate::units::G_MPS2;

/// Performance limits of the vehicle, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleLimits {
    /// Slowest airspeed, m/s (> 0: a fixed-wing UAV cannot hover).
    pub speed_min_mps: f64,
    /// Fastest airspeed, m/s.
    pub speed_max_mps: f64,
    /// Strongest deceleration, m/s² (≤ 0).
    pub accel_min_mps2: f64,
    /// Strongest acceleration, m/s² (≥ 0).
    pub accel_max_mps2: f64,
    /// Largest bank angle in a coordinated turn, rad.
    pub max_bank_rad: f64,
}

impl VehicleLimits {
    /// Lateral acceleration of a coordinated turn at full bank, `g·tan φ`, m/s².
    #[must_use]
    pub fn lateral_accel_max_mps2(&self) -> f64 {
        G_MPS2 * self.max_bank_rad.tan()
    }

    /// Bound on the magnitude of the whole acceleration vector, m/s².
    #[must_use]
    pub fn accel_magnitude_max_mps2(&self) -> f64 {
        self.accel_max_mps2.max(-self.accel_min_mps2)
    }

    /// Lateral acceleration actually allowed: the tighter of the bank and magnitude limits.
    #[must_use]
    pub fn effective_lateral_accel_max_mps2(&self) -> f64 {
        self.lateral_accel_max_mps2().min(self.accel_magnitude_max_mps2())
    }

    /// Largest turn rate at `speed_mps`, rad/s (coordinated turn `ω = g·tan φ / v`).
    #[must_use]
    pub fn turn_rate_max_radps(&self, speed_mps: f64) -> f64 {
        self.lateral_accel_max_mps2() / speed_mps.max(1e-9)
    }

    /// Tightest turn radius at `speed_mps` under every limit, m.
    #[must_use]
    pub fn min_turn_radius_m(&self, speed_mps: f64) -> f64 {
        speed_mps * speed_mps / self.effective_lateral_accel_max_mps2()
    }

    /// Middle of the speed range, m/s.
    #[must_use]
    pub fn mid_speed_mps(&self) -> f64 {
        0.5 * (self.speed_min_mps + self.speed_max_mps)
    }
}

/// Vertical limits of the vehicle and of the airspace it may use, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalLimits {
    /// Largest climb rate, m/s (> 0).
    pub climb_max_mps: f64,
    /// Largest descent rate, m/s (≤ 0: a descent is a negative vertical speed).
    pub descent_max_mps: f64,
    /// Least height above the terrain anywhere on the path, m.
    pub min_clearance_m: f64,
    /// Highest altitude, m above mean sea level.
    pub ceiling_m: f64,
}

impl Default for VerticalLimits {
    /// The documented defaults: ±5 m/s, 100 m above the ground, 5000 m.
    fn default() -> Self {
        Self { climb_max_mps: 5.0, descent_max_mps: -5.0, min_clearance_m: 100.0, ceiling_m: 5_000.0 }
    }
}

/// Position and velocity of the UAV (paper eqs. 1–2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleState {
    /// Position in the plane, m.
    pub position_m: Vec2,
    /// Velocity in the plane, m/s.
    pub velocity_mps: Vec2,
    /// Altitude, m above mean sea level.
    pub altitude_m: f64,
    /// Vertical speed, m/s (positive up).
    pub climb_mps: f64,
}

impl VehicleState {
    /// Level state from position, heading (rad, 0 = east, counter-clockwise) and speed (m/s),
    /// at altitude 0.
    #[must_use]
    pub fn new(position_m: Vec2, heading_rad: f64, speed_mps: f64) -> Self {
        Self { position_m, velocity_mps: speed_mps * heading_unit(heading_rad), altitude_m: 0.0, climb_mps: 0.0 }
    }

    /// State in the plane at `position_m` with `velocity_mps`, at `altitude_m` climbing at
    /// `climb_mps`.
    #[must_use]
    pub fn at(position_m: Vec2, velocity_mps: Vec2, altitude_m: f64, climb_mps: f64) -> Self {
        Self { position_m, velocity_mps, altitude_m, climb_mps }
    }

    /// The same state at another altitude and vertical speed.
    #[must_use]
    pub fn with_altitude(self, altitude_m: f64, climb_mps: f64) -> Self {
        Self { altitude_m, climb_mps, ..self }
    }

    /// Speed, m/s.
    #[must_use]
    pub fn speed_mps(&self) -> f64 {
        self.velocity_mps.length()
    }

    /// Heading η, rad.
    #[must_use]
    pub fn heading_rad(&self) -> f64 {
        heading_of(self.velocity_mps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{deg_to_rad, kmh_to_mps};
    use approx::assert_relative_eq;

    fn paper() -> VehicleLimits {
        VehicleLimits {
            speed_min_mps: kmh_to_mps(100.0),
            speed_max_mps: kmh_to_mps(150.0),
            accel_min_mps2: -5.0,
            accel_max_mps2: 5.0,
            max_bank_rad: deg_to_rad(30.0),
        }
    }

    #[test]
    fn coordinated_turn_limit() {
        let l = paper();
        assert_relative_eq!(l.lateral_accel_max_mps2(), 9.80665 * 30f64.to_radians().tan());
        let v = kmh_to_mps(125.0);
        assert_relative_eq!(l.turn_rate_max_radps(v), l.lateral_accel_max_mps2() / v);
        // with ±5 m/s² the magnitude bound (5) is tighter than the bank bound (5.66)
        assert_relative_eq!(l.effective_lateral_accel_max_mps2(), 5.0);
        assert_relative_eq!(l.min_turn_radius_m(v), v * v / 5.0);
    }

    #[test]
    fn state_heading_and_speed() {
        let s = VehicleState::new(Vec2::ZERO, deg_to_rad(45.0), 10.0);
        assert_relative_eq!(s.speed_mps(), 10.0);
        assert_relative_eq!(s.heading_rad(), deg_to_rad(45.0));
        assert_relative_eq!(s.velocity_mps.x, s.velocity_mps.y);
    }
}
